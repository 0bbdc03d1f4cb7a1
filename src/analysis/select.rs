//! The single Young's modulus and Poisson's ratio of a test, where one number is wanted (a
//! calibration target, a fidelity metric): the first method available in order of preference.

use crate::analysis::result::{ModulusMethod, TestResult};

/// Modulus methods in order of preference.
pub const PREFERRED_METHODS: [ModulusMethod; 3] = [
    ModulusMethod::LinearAuto,
    ModulusMethod::Tangent50,
    ModulusMethod::Secant50,
];

/// The test's Young's modulus by the first preferred method available, Pa.
pub fn youngs_modulus(t: &TestResult) -> Option<f64> {
    PREFERRED_METHODS.iter().find_map(|m| {
        t.youngs_modulus
            .iter()
            .find(|x| x.method == *m)
            .map(|x| x.value_pa)
    })
}

/// The test's Poisson's ratio by the first preferred method available.
pub fn poisson_ratio(t: &TestResult) -> Option<f64> {
    PREFERRED_METHODS.iter().find_map(|m| {
        t.poisson_ratio
            .iter()
            .find(|x| x.method == *m)
            .map(|x| x.value)
    })
}

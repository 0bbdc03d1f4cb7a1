//! Unload-reload loops before the peak: where they are, the monotonic loading branch without
//! them, and their unloading moduli.

use crate::analysis::regression::LinearFit;
use crate::analysis::result::{Curve, Modulus, ModulusMethod, Window, WindowBasis};

/// A drop below the running maximum of this fraction of peak starts an unloading branch.
const LOOP_DROP: f64 = 0.1;

/// One unload-reload loop: turning point, bottom, and where the reload regains the top.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Loop {
    top: usize,
    bottom: usize,
    regained: usize,
}

/// Finds the unload-reload loops before the peak in one pass: a drop of 10 % of peak below
/// the running maximum, closed where the reload exceeds that maximum (it must, the peak
/// being the global maximum).
pub(crate) fn find_loops(q: &[f64], ea: &[f64], peak_idx: usize, qp: f64) -> Vec<Loop> {
    let drop = LOOP_DROP * qp;
    let mut loops = Vec::new();
    let mut top = 0;
    let mut i = 0;
    while i < peak_idx {
        i += 1;
        if q[i] >= q[top] {
            top = i;
            continue;
        }
        // A drop without strain recovery is noise or softening, not an unloading.
        if q[top] - q[i] < drop || ea[i] >= ea[top] {
            continue;
        }
        // Unloading: the bottom is the minimum before the reload exceeds the turning point.
        let mut bottom = i;
        let mut j = i;
        while j < peak_idx && q[j] <= q[top] {
            if q[j] < q[bottom] {
                bottom = j;
            }
            j += 1;
        }
        loops.push(Loop {
            top,
            bottom,
            regained: j,
        });
        top = j;
        i = j;
    }
    loops
}

/// Indices of the monotonic loading branch up to the peak, loops cut out.
pub(crate) fn loading_branch(peak_idx: usize, loops: &[Loop]) -> Vec<usize> {
    let mut rows = Vec::with_capacity(peak_idx + 1);
    let mut next = 0;
    for lp in loops {
        rows.extend(next..=lp.top);
        next = lp.regained;
    }
    rows.extend(next..=peak_idx);
    rows
}

/// The unloading modulus of each unload-reload loop (a warning for a loop without a positive
/// unloading slope).
pub(crate) fn unloading_moduli(
    curve: &Curve,
    loops: &[Loop],
    warnings: &mut Vec<String>,
) -> Vec<Modulus> {
    let q = &curve.deviator_stress_pa;
    let ea = &curve.axial_strain;
    let mut unloading_moduli = Vec::new();
    for lp in loops {
        let (x, y) = (&ea[lp.top..=lp.bottom], &q[lp.top..=lp.bottom]);
        match LinearFit::fit(x, y).filter(|f| f.slope > 0.0) {
            Some(fit) => unloading_moduli.push(Modulus {
                method: ModulusMethod::Unloading,
                window: Window {
                    basis: WindowBasis::SampleIndex,
                    lower: lp.top as f64,
                    upper: lp.bottom as f64,
                },
                value_pa: fit.slope,
            }),
            None => warnings.push(format!(
                "unload-reload loop at samples {}-{}: no positive unloading slope",
                lp.top, lp.bottom
            )),
        }
    }
    unloading_moduli
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loops_are_found_and_cut_from_the_loading_branch() {
        // 0..10 up, 10..6 down, 6..10 up, then on to the peak 20.
        let q = [0.0, 5.0, 10.0, 8.0, 6.0, 8.0, 10.0, 15.0, 20.0];
        let ea = [0.0, 1.0, 2.0, 1.9, 1.8, 1.9, 2.0, 3.0, 4.0];
        let loops = find_loops(&q, &ea, 8, 20.0);
        // The same stress drop at rising strain (noise, softening) is no loop.
        let rising: Vec<f64> = (0..9).map(f64::from).collect();
        assert!(find_loops(&q, &rising, 8, 20.0).is_empty());
        assert_eq!(
            loops,
            vec![Loop {
                top: 2,
                bottom: 4,
                regained: 7
            }]
        );
        // The reload is left out until it exceeds the turning point.
        assert_eq!(loading_branch(8, &loops), vec![0, 1, 2, 7, 8]);
    }
}

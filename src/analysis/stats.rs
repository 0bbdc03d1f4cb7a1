//! Mean, scatter and standard error of repeated measurements (packings of one point).

/// Mean, sample standard deviation and count of a set of values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stat {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n - 1); `None` for a single value.
    pub sd: Option<f64>,
    /// Number of values.
    pub n: usize,
}

impl Stat {
    /// The statistic of `values`; `None` when there are none.
    pub fn of(values: &[f64]) -> Option<Stat> {
        let n = values.len();
        if n == 0 {
            return None;
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let sd = (n > 1).then(|| {
            (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        });
        Some(Stat { mean, sd, n })
    }

    /// Standard error of the mean, sd / sqrt(n); `None` for a single value.
    pub fn se(&self) -> Option<f64> {
        self.sd.map(|sd| sd / (self.n as f64).sqrt())
    }
}

/// The median of a non-empty slice (the mean of the two middle values for an even count).
pub fn median(values: &[f64]) -> f64 {
    let mut s = values.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// The sample noise of `q` (standard deviation): 1.4826 MAD of its second differences over
/// sqrt(6) (a second difference of white noise has variance 6 sigma^2; the MAD ignores the
/// few differences at the curve's kinks and the slope's change).
pub fn noise_sd(q: &[f64]) -> f64 {
    if q.len() < 5 {
        return 0.0;
    }
    let d2: Vec<f64> = q.windows(3).map(|w| w[2] - 2.0 * w[1] + w[0]).collect();
    let centre = median(&d2);
    let deviations: Vec<f64> = d2.iter().map(|d| (d - centre).abs()).collect();
    1.4826 * median(&deviations) / 6f64.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_sd_and_standard_error_of_a_known_set() {
        let s = Stat::of(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).unwrap();
        assert_eq!(s.mean, 5.0);
        // Sum of squared deviations 32 over n - 1 = 7.
        assert!((s.sd.unwrap() - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
        assert!((s.se().unwrap() - (32.0f64 / 7.0).sqrt() / 8f64.sqrt()).abs() < 1e-12);
        assert_eq!(Stat::of(&[3.0]).unwrap().se(), None);
        assert_eq!(Stat::of(&[]), None);
    }
}

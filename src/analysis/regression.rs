//! Ordinary least squares of a straight line with its standard errors, confidence intervals
//! (Student t) and confidence band: the statistics behind the envelope fits and the figures.

/// A fitted line `y = intercept + slope * x` with its statistics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearFit {
    /// Intercept of the line (same unit as y).
    pub intercept: f64,
    /// Slope of the line (unit of y per unit of x).
    pub slope: f64,
    /// Number of points fitted.
    pub n: usize,
    /// Mean of x.
    pub x_mean: f64,
    /// Sum of squared deviations of x from its mean.
    pub sxx: f64,
    /// Residual standard deviation sqrt(SSE/(n-2)); 0 for two points.
    pub residual_sd: f64,
    /// Coefficient of determination (1 when y is constant and fitted exactly).
    pub r2: f64,
}

impl LinearFit {
    /// Fits y on x by least squares. `None` with fewer than two points, non-finite input or
    /// when all x are equal (the slope is then undefined).
    pub fn fit(x: &[f64], y: &[f64]) -> Option<LinearFit> {
        let n = x.len();
        if n < 2 || y.len() != n || x.iter().chain(y).any(|v| !v.is_finite()) {
            return None;
        }
        let nf = n as f64;
        let x_mean = x.iter().sum::<f64>() / nf;
        let y_mean = y.iter().sum::<f64>() / nf;
        let sxx: f64 = x.iter().map(|xi| (xi - x_mean).powi(2)).sum();
        let sxy: f64 = x
            .iter()
            .zip(y)
            .map(|(xi, yi)| (xi - x_mean) * (yi - y_mean))
            .sum();
        let syy: f64 = y.iter().map(|yi| (yi - y_mean).powi(2)).sum();
        let x_scale = x
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()))
            .max(f64::MIN_POSITIVE);
        if sxx <= (1e-12 * x_scale).powi(2) * nf {
            return None;
        }
        let slope = sxy / sxx;
        let intercept = y_mean - slope * x_mean;
        let sse: f64 = x
            .iter()
            .zip(y)
            .map(|(xi, yi)| (yi - intercept - slope * xi).powi(2))
            .sum::<f64>()
            .max(0.0);
        let residual_sd = if n > 2 {
            (sse / (nf - 2.0)).sqrt()
        } else {
            0.0
        };
        let r2 = if syy > 0.0 {
            (1.0 - sse / syy).clamp(0.0, 1.0)
        } else {
            1.0
        };
        Some(LinearFit {
            intercept,
            slope,
            n,
            x_mean,
            sxx,
            residual_sd,
            r2,
        })
    }

    /// Standard error of the slope; `None` with fewer than three points.
    pub fn slope_se(&self) -> Option<f64> {
        (self.n > 2).then(|| self.residual_sd / self.sxx.sqrt())
    }

    /// Standard error of the intercept; `None` with fewer than three points.
    pub fn intercept_se(&self) -> Option<f64> {
        (self.n > 2).then(|| {
            self.residual_sd * (1.0 / self.n as f64 + self.x_mean.powi(2) / self.sxx).sqrt()
        })
    }

    /// Two-sided 95 % confidence interval of the slope, `[low, high]`.
    pub fn slope_ci95(&self) -> Option<[f64; 2]> {
        let half = student_t_975(self.n.checked_sub(2)?)? * self.slope_se()?;
        Some([self.slope - half, self.slope + half])
    }

    /// Two-sided 95 % confidence interval of the intercept, `[low, high]`.
    pub fn intercept_ci95(&self) -> Option<[f64; 2]> {
        let half = student_t_975(self.n.checked_sub(2)?)? * self.intercept_se()?;
        Some([self.intercept - half, self.intercept + half])
    }

    /// The fitted value at `x`.
    pub fn predict(&self, x: f64) -> f64 {
        self.intercept + self.slope * x
    }

    /// 95 % confidence band of the mean response at `x`, `[low, high]`; `None` with fewer
    /// than three points.
    pub fn band95(&self, x: f64) -> Option<[f64; 2]> {
        let t = student_t_975(self.n.checked_sub(2)?)?;
        let se =
            self.residual_sd * (1.0 / self.n as f64 + (x - self.x_mean).powi(2) / self.sxx).sqrt();
        let y = self.predict(x);
        Some([y - t * se, y + t * se])
    }
}

/// The 97.5 % quantile of Student's t distribution with `dof` degrees of freedom (two-sided
/// 95 %). Exact table values to 3 decimals for 1-30, then the Cornish-Fisher expansion,
/// which is within 1e-3 of the exact quantile there. `None` for zero degrees of freedom.
pub fn student_t_975(dof: usize) -> Option<f64> {
    const TABLE: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match dof {
        0 => None,
        1..=30 => Some(TABLE[dof - 1]),
        _ => {
            let z: f64 = 1.959_963_984_540_054;
            let v = dof as f64;
            let g1 = (z.powi(3) + z) / 4.0;
            let g2 = (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / 96.0;
            let g3 = (3.0 * z.powi(7) + 19.0 * z.powi(5) + 17.0 * z.powi(3) - 15.0 * z) / 384.0;
            Some(z + g1 / v + g2 / v.powi(2) + g3 / v.powi(3))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_line_is_recovered_with_zero_scatter() {
        let x = [1.0, 2.0, 3.0, 4.0];
        let y: Vec<f64> = x.iter().map(|v| 3.0 + 2.0 * v).collect();
        let fit = LinearFit::fit(&x, &y).unwrap();
        assert!((fit.slope - 2.0).abs() < 1e-14 && (fit.intercept - 3.0).abs() < 1e-13);
        assert!((fit.r2 - 1.0).abs() < 1e-14);
        assert!(fit.slope_se().unwrap() < 1e-12);
    }

    #[test]
    fn standard_errors_match_a_hand_calculation() {
        // x = 0,1,2; y = 0,2,1: slope 0.5, intercept 0.5, SSE = 1.5, s = sqrt(1.5),
        // Sxx = 2, se(slope) = s/sqrt(2), se(intercept) = s*sqrt(1/3 + 1/2).
        let fit = LinearFit::fit(&[0.0, 1.0, 2.0], &[0.0, 2.0, 1.0]).unwrap();
        let s = 1.5f64.sqrt();
        assert!((fit.slope - 0.5).abs() < 1e-15 && (fit.intercept - 0.5).abs() < 1e-15);
        assert!((fit.slope_se().unwrap() - s / 2f64.sqrt()).abs() < 1e-14);
        assert!((fit.intercept_se().unwrap() - s * (1.0 / 3.0 + 0.5f64).sqrt()).abs() < 1e-14);
        let ci = fit.slope_ci95().unwrap();
        assert!((ci[1] - ci[0] - 2.0 * 12.706 * s / 2f64.sqrt()).abs() < 1e-12);
        // At the mean of x, the band half-width is t * s / sqrt(n).
        let band = fit.band95(1.0).unwrap();
        assert!((band[1] - band[0] - 2.0 * 12.706 * s / 3f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn degenerate_inputs_give_none() {
        assert!(LinearFit::fit(&[1.0], &[2.0]).is_none());
        assert!(LinearFit::fit(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]).is_none());
        assert!(LinearFit::fit(&[1.0, f64::NAN], &[1.0, 2.0]).is_none());
        let two = LinearFit::fit(&[1.0, 2.0], &[1.0, 3.0]).unwrap();
        assert!(two.slope_ci95().is_none() && two.band95(1.5).is_none());
    }

    #[test]
    fn t_quantiles_join_smoothly() {
        assert!((student_t_975(30).unwrap() - 2.042).abs() < 1e-3);
        // Exact values: t(0.975, 40) = 2.0211, t(0.975, 120) = 1.9799.
        assert!((student_t_975(40).unwrap() - 2.0211).abs() < 1e-3);
        assert!((student_t_975(120).unwrap() - 1.9799).abs() < 1e-3);
        assert!(student_t_975(0).is_none());
    }
}

//! Boundary laws of the triaxial scene, as pure functions: the flexible membrane's pressure
//! forces (seed eq. 14-17), the confining-wall servo (PFC4 / Potyondy & Cundall 2004 gain) and
//! the platen velocity (seed eq. 17) with its smooth start.

use std::f64::consts::PI;

/// Seed eq. 14: the inward force on a membrane particle of radius `radius_m`,
/// `F = (P + sigma_bp) * 2 sqrt(3) r^2` (the particle's hexagonal tributary area), N.
pub fn membrane_force(pressure_pa: f64, correction_pa: f64, radius_m: f64) -> f64 {
    (pressure_pa + correction_pa) * 2.0 * 3f64.sqrt() * radius_m * radius_m
}

/// Seed eq. 16-17: the x and y components of a radially inward force of magnitude `force`
/// on a particle at (x, y) from the specimen axis. Zero on the axis itself.
pub fn radially_inward(x: f64, y: f64, force: f64) -> (f64, f64) {
    let r = x.hypot(y);
    if r == 0.0 {
        (0.0, 0.0)
    } else {
        (-x * force / r, -y * force / r)
    }
}

/// Servo gain of Potyondy & Cundall (2004): the wall velocity per unit stress error,
/// `G = alpha A / (k_sum dt)`, with `k_sum` the summed normal stiffness of the wall's contacts
/// (k_n^w N_c) and `alpha` (< 1, typically 0.5) the relaxation factor, m/(s Pa).
/// Returns 0 when the wall touches nothing (then the servo has no stiffness to act on).
pub fn servo_gain(
    relaxation: f64,
    area_m2: f64,
    contact_stiffness_sum: f64,
    timestep_s: f64,
) -> f64 {
    if contact_stiffness_sum > 0.0 {
        relaxation * area_m2 / (contact_stiffness_sum * timestep_s)
    } else {
        0.0
    }
}

/// The confining wall's radial velocity (outward positive), m/s: `G (sigma_measured -
/// sigma_target)`, clamped to `max_speed`. A wall that pushes harder than the target moves out.
pub fn servo_velocity(gain: f64, measured_pa: f64, target_pa: f64, max_speed: f64) -> f64 {
    (gain * (measured_pa - target_pa)).clamp(-max_speed, max_speed)
}

/// The radial stress a cylindrical wall of radius `radius_m` and height `height_m` carries
/// when its contacts push outward with the total radial force `radial_force_n`, Pa.
pub fn cylinder_stress(radial_force_n: f64, radius_m: f64, height_m: f64) -> f64 {
    radial_force_n / (2.0 * PI * radius_m * height_m)
}

/// Seed eq. 17 with a smooth start: each platen's speed `v0 = L0 strain_rate / 2`, reached
/// through a half-cosine ramp over `ramp_s` seconds, m/s.
pub fn platen_speed(initial_length_m: f64, strain_rate: f64, time_s: f64, ramp_s: f64) -> f64 {
    let full = 0.5 * initial_length_m * strain_rate;
    if ramp_s <= 0.0 || time_s >= ramp_s {
        full
    } else {
        full * 0.5 * (1.0 - (PI * time_s.max(0.0) / ramp_s).cos())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn membrane_force_is_pressure_times_hexagon_area() {
        // A hexagon inscribing a circle of radius r has area 2 sqrt(3) r^2.
        let r = 6e-4;
        let hexagon = 6.0 * r * r / 3f64.sqrt();
        assert!((membrane_force(2e6, 0.0, r) - 2e6 * hexagon).abs() < 1e-9);
        let (fx, fy) = radially_inward(3.0, 4.0, 10.0);
        assert!((fx + 6.0).abs() < 1e-12 && (fy + 8.0).abs() < 1e-12);
        assert_eq!(radially_inward(0.0, 0.0, 10.0), (0.0, 0.0));
    }

    #[test]
    fn servo_step_halves_the_error_at_relaxation_one_half() {
        // With k_sum = k N_c, one step of the gain velocity changes the wall stress by
        // k_sum * v * dt / A = alpha * error: the error shrinks by the factor (1 - alpha).
        let (alpha, area, k_sum, dt) = (0.5, 1e-3, 4e7, 1e-7);
        let g = servo_gain(alpha, area, k_sum, dt);
        let error = 1e5;
        let v = servo_velocity(g, 2e6 + error, 2e6, f64::INFINITY);
        let stress_change = k_sum * v * dt / area;
        assert!((stress_change - alpha * error).abs() < 1e-6 * error);
        assert_eq!(servo_velocity(g, 3e6, 2e6, 0.1), 0.1);
        assert_eq!(servo_gain(0.5, area, 0.0, dt), 0.0);
    }

    #[test]
    fn platen_speed_matches_eq_17_after_the_ramp() {
        // L0 = 2 in, rate 0.1/s: v0 = 0.5 * 0.0508 * 0.1 = 2.54 mm/s (6 in/min for both platens).
        let v0 = platen_speed(0.0508, 0.1, 1.0, 0.01);
        assert!((v0 - 2.54e-3).abs() < 1e-15);
        assert_eq!(platen_speed(0.0508, 0.1, 0.0, 0.01), 0.0);
        assert!((platen_speed(0.0508, 0.1, 0.005, 0.01) - 0.5 * v0).abs() < 1e-15);
        assert!(
            (v0 / 0.0254 * 60.0 - 6.0).abs() < 1e-12,
            "seed: 6 in/min per platen"
        );
    }

    #[test]
    fn cylinder_stress_is_force_over_lateral_area() {
        let s = cylinder_stress(2.0 * PI * 0.0127 * 0.0508 * 2e6, 0.0127, 0.0508);
        assert!((s - 2e6).abs() < 1e-6);
    }
}

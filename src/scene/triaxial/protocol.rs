//! The test protocol on an assembled world: isotropic consolidation to the confining stress
//! (platens and lateral boundary servo-controlled), then shearing with the platens moving
//! toward each other at v = L0 rate / 2 each (seed eq. 17, half-cosine start) while the
//! lateral boundary holds the confinement: the servo cylinder (displacement boundary) or the
//! membrane forces of seed eq. 14-17 on the ring particles (stress boundary).
//!
//! Measured every `output.curve_every` steps: axial stress (mean platen force over the
//! current area), axial strain (platen displacement over L0), radial strain (wall radius, or
//! the mean radial position of the ring particles), the confinement applied, crack counts,
//! the inertial number and the unbalanced-force ratio.

use super::assemble::Assembly;
use super::boundary::{
    cylinder_stress, membrane_force, platen_speed, radially_inward, servo_gain, servo_velocity,
};
use super::measure::{inertial_number, unbalanced_ratio};
use super::spec::TriaxialSpec;
use crate::analysis::reduce::seed_eq15_membrane_correction_pa;
use crate::dem::{CrackKind, Linear, Vec3, WallId, WallShape, World};
use crate::error::{Error, Result};
use crate::progress::Observer;
use std::f64::consts::PI;

/// One measurement during shearing (SI, compression positive).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time since the start of shearing, s.
    pub time_s: f64,
    /// Axial strain, fraction (shortening positive).
    pub axial_strain: f64,
    /// Platen shortening of the specimen, m.
    pub axial_displacement_m: f64,
    /// Mean platen force, N.
    pub axial_force_n: f64,
    /// Axial stress sigma1, Pa.
    pub axial_stress_pa: f64,
    /// Confinement applied: measured wall stress (servo) or P + sigma_bp (membrane), Pa.
    pub confining_pa: f64,
    /// Radial strain, fraction (extension negative).
    pub radial_strain: f64,
    /// Volume decrease of the specimen, m^3.
    pub volume_change_m3: f64,
    /// Tensile cracks so far.
    pub tensile_cracks: usize,
    /// Shear cracks so far.
    pub shear_cracks: usize,
    /// Inertial number at this sample.
    pub inertial_number: f64,
    /// Unbalanced-force ratio at this sample.
    pub unbalanced_ratio: f64,
    /// Steps since the start of shearing.
    pub step: u64,
}

/// What the protocol produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Shear-stage samples.
    pub samples: Vec<Sample>,
    /// Steps of the consolidation stage.
    pub consolidation_steps: u64,
    /// Steps of the shear stage.
    pub shear_steps: u64,
    /// Bonds broken during consolidation.
    pub consolidation_cracks: usize,
    /// RMS of (confinement applied - target) / target over shearing after 0.1 % strain
    /// (`None` for a zero target).
    pub rms_relative_error: Option<f64>,
    /// Mean confinement applied over the same window, Pa.
    pub mean_confining_pa: f64,
    /// Membrane: the total membrane force over the lateral area at the end, Pa.
    pub membrane_effective_pa: Option<f64>,
    /// Specimen height at the start of shearing, m.
    pub initial_height_m: f64,
    /// What the shear stage warns of (walls too soft for the peak load).
    pub warnings: Vec<String>,
}

/// A post-peak drop only stops the test this much strain past the peak (early fluctuations of
/// a small deviator are not a failure).
const POST_PEAK_STRAIN: f64 = 5e-3;
/// Strain from which the servo error is counted (the issue: after the first 0.1 %).
const ERROR_FROM_STRAIN: f64 = 1e-3;
/// Nominal strain over which the platens ramp up (half-cosine).
const RAMP_STRAIN: f64 = 2e-4;
/// Servo speed limit per step as a fraction of the smallest radius.
const SERVO_STEP_LIMIT: f64 = 5e-4;
/// Deepest ball-wall overlap accepted, as a fraction of the ball's radius: beyond it the
/// ball's centre is within half a radius of the wall, the walls no longer bound the specimen
/// and the stresses and strains measured at them mean nothing (at the seed's W_stiff the
/// consolidation overlaps are 0.03 r at 300 psi on a 300-ball specimen, so about 0.1 r at
/// 1000 psi, and smaller with smaller balls).
const WALL_OVERLAP_LIMIT: f64 = 0.5;
/// Consecutive steps at the speed limit that mean the servo cannot reach its target.
const SATURATION_STEPS: u64 = 4000;
/// Consolidation: the stresses must be within this relative error, checked every
/// `CHECK_EVERY` steps, `CHECKS_OK` times in a row, with the unbalanced ratio below `UNBALANCED_OK`.
const CONSOLIDATION_TOLERANCE: f64 = 5e-3;
const CHECK_EVERY: u64 = 20;
const CHECKS_OK: usize = 5;
const UNBALANCED_OK: f64 = 1e-2;
/// Consolidation step limit.
const CONSOLIDATION_LIMIT: u64 = 200_000;
/// The unit of the shear stage's progress.
const STRAIN_UNIT: &str = "1e-5 axial strain";

/// The lateral boundary's state.
enum Lateral {
    Servo {
        wall: WallId,
    },
    Membrane {
        ring: Vec<usize>,
        /// Mean radial centre position of the ring at the start of shearing, m.
        rho0: f64,
    },
}

struct Test<'a> {
    world: World<Linear>,
    spec: &'a TriaxialSpec,
    /// The bottom and top platens.
    platens: [WallId; 2],
    lateral: Lateral,
    /// Specimen radius the area refers to at rho0 (membrane) or the initial wall radius, m.
    radius0: f64,
    v_max: f64,
    saturated: u64,
}

fn height(world: &World<Linear>, [bottom, top]: [WallId; 2]) -> f64 {
    let z = |w: WallId| match world.wall(w).shape {
        WallShape::Plane { point, .. } => point.z,
        WallShape::Cylinder { .. } => 0.0,
    };
    z(top) - z(bottom)
}

fn wall_radius(world: &World<Linear>, wall: WallId) -> f64 {
    match world.wall(wall).shape {
        WallShape::Cylinder { radius, .. } => radius,
        WallShape::Plane { .. } => 0.0,
    }
}

fn mean_rho(world: &World<Linear>, ring: &[usize]) -> f64 {
    let p = &world.particles.pos;
    ring.iter().map(|&q| p[q].x.hypot(p[q].y)).sum::<f64>() / ring.len().max(1) as f64
}

impl Test<'_> {
    /// Platen gap, m.
    fn height(&self) -> f64 {
        height(&self.world, self.platens)
    }

    /// Current specimen radius, m.
    fn radius(&self) -> f64 {
        match &self.lateral {
            Lateral::Servo { wall } => wall_radius(&self.world, *wall),
            Lateral::Membrane { ring, rho0 } => self.radius0 * mean_rho(&self.world, ring) / rho0,
        }
    }

    fn axial_force(&self) -> f64 {
        let [bottom, top] = self.platens;
        0.5 * (self.world.wall(bottom).force.z.abs() + self.world.wall(top).force.z.abs())
    }

    fn axial_stress(&self) -> f64 {
        let r = self.radius();
        self.axial_force() / (PI * r * r)
    }

    /// Confinement applied at axial strain `strain`, Pa.
    fn confining(&self, strain: f64) -> f64 {
        match &self.lateral {
            Lateral::Servo { wall } => cylinder_stress(
                self.world.wall(*wall).radial_force,
                wall_radius(&self.world, *wall),
                self.height(),
            ),
            Lateral::Membrane { .. } => {
                self.spec.confining_pa
                    + seed_eq15_membrane_correction_pa(2.0 * self.radius(), strain)
            }
        }
    }

    /// Sets the lateral boundary for the next step: the servo velocity, or the membrane forces.
    fn control_lateral(&mut self, strain: f64) -> Result<()> {
        let target = self.spec.confining_pa;
        match &self.lateral {
            &Lateral::Servo { wall } => {
                let measured = self.confining(strain);
                let (r, h) = (wall_radius(&self.world, wall), self.height());
                let w = self.world.wall(wall);
                let gain = servo_gain(
                    self.spec.numerics.servo_relaxation,
                    2.0 * PI * r * h,
                    w.stiffness_sum,
                    self.world.timestep(),
                );
                let v = servo_velocity(gain, measured, target, self.v_max);
                self.world.wall_mut(wall).radial_velocity = v;
                self.check_saturation(v, "lateral", measured, target)?;
                if r < 0.5 * self.radius0 || r > 2.0 * self.radius0 {
                    return Err(Error::Numerical {
                        message: format!(
                            "the servo of wall `lateral` diverges: its radius is {r:e} m (initially {:e} m) with the wall stress at {measured:e} Pa against a target of {target:e} Pa",
                            self.radius0
                        ),
                    });
                }
            }
            Lateral::Membrane { ring, .. } => {
                let correction = seed_eq15_membrane_correction_pa(2.0 * self.radius(), strain);
                let p = &mut self.world.particles;
                for &q in ring {
                    let f = membrane_force(target, correction, p.radius[q]);
                    let (fx, fy) = radially_inward(p.pos[q].x, p.pos[q].y, f);
                    p.ext_force[q] = Vec3::new(fx, fy, 0.0);
                }
            }
        }
        Ok(())
    }

    /// Says so when a ball sinks deeper than [`WALL_OVERLAP_LIMIT`] of its radius into a wall
    /// (walls too soft for the load), `when` naming the stage: an error after consolidation
    /// (the confinement alone is too much), a warning during shearing (a calibration trial
    /// with a high peak still gets its curve).
    fn deep_wall_overlap(&self, when: &str) -> Option<String> {
        let p = &self.world.particles;
        let deepest = self
            .world
            .wall_contacts
            .states
            .iter()
            .map(|c| (c.overlap / p.radius[c.i as usize], c))
            .max_by(|a, b| a.0.total_cmp(&b.0));
        match deepest {
            Some((depth, c)) if depth > WALL_OVERLAP_LIMIT => Some(format!(
                "{:e} N/m is too soft for the load: particle {} sinks {:.0} % of its radius into wall `{}` {when} (at most {:.0} % is accepted); raise walls.kn",
                self.spec.wall_kn,
                p.id[c.i as usize],
                100.0 * depth,
                self.world.walls()[c.j as usize].name,
                100.0 * WALL_OVERLAP_LIMIT
            )),
            _ => None,
        }
    }

    fn check_saturation(&mut self, v: f64, wall: &str, measured: f64, target: f64) -> Result<()> {
        if v.abs() >= self.v_max {
            self.saturated += 1;
        } else {
            self.saturated = 0;
        }
        if self.saturated >= SATURATION_STEPS {
            return Err(Error::Numerical {
                message: format!(
                    "the servo of wall `{wall}` saturates: {SATURATION_STEPS} steps at its speed limit {:e} m/s with the wall stress at {measured:e} Pa against a target of {target:e} Pa (the confining stress cannot be reached)",
                    self.v_max
                ),
            });
        }
        Ok(())
    }

    /// Servo-controls both platens to `target` (Pa) for the next step.
    fn control_platens(&mut self, target: f64) {
        let r = self.radius();
        let area = PI * r * r;
        let [bottom, top] = self.platens;
        for (w, sign) in [(bottom, -1.0), (top, 1.0)] {
            let wall = self.world.wall(w);
            let measured = wall.force.z.abs() / area;
            let gain = servo_gain(
                self.spec.numerics.servo_relaxation,
                area,
                wall.stiffness_sum,
                self.world.timestep(),
            );
            let v = servo_velocity(gain, measured, target, self.v_max);
            self.world.wall_mut(w).velocity = Vec3::new(0.0, 0.0, sign * v);
        }
    }

    fn consolidate(&mut self) -> Result<u64> {
        let target = self.spec.confining_pa;
        // A UCS test still seats the platens at the genesis stress.
        let axial_target = if target > 0.0 {
            target
        } else {
            self.spec.numerics.genesis_stress_pa
        };
        let tol = |measured: f64, goal: f64| {
            (measured - goal).abs() <= CONSOLIDATION_TOLERANCE * goal.max(1e3)
        };
        let mut ok = 0;
        let start = self.world.step_count;
        while self.world.step_count - start < CONSOLIDATION_LIMIT {
            self.control_lateral(0.0)?;
            self.control_platens(axial_target);
            self.world.step()?;
            if self.world.step_count.is_multiple_of(CHECK_EVERY) {
                let good = tol(self.confining(0.0), target)
                    && tol(self.axial_stress(), axial_target)
                    && unbalanced_ratio(&self.world) < UNBALANCED_OK;
                ok = if good { ok + 1 } else { 0 };
                if ok >= CHECKS_OK {
                    for w in self.platens {
                        self.world.wall_mut(w).velocity = Vec3::zeros();
                    }
                    return Ok(self.world.step_count - start);
                }
            }
        }
        Err(Error::Numerical {
            message: format!(
                "consolidation did not converge in {CONSOLIDATION_LIMIT} steps: lateral stress {:e} Pa and axial stress {:e} Pa against a target of {target:e} Pa (wall `lateral` / platens `top`, `bottom`)",
                self.confining(0.0),
                self.axial_stress()
            ),
        })
    }
}

/// A hook called at the start of shearing (step 0) and every `output.vtk_every` steps of it.
pub type Snapshot<'a> = dyn FnMut(&World<Linear>, u64, &[Vec3]) -> Result<()> + Send + 'a;

/// Consolidates and shears `assembly`, reporting the axial strain reached (in units of 1e-5)
/// to `observer`.
pub fn run(
    spec: &TriaxialSpec,
    assembly: Assembly,
    observer: &dyn Observer,
    snapshot: &mut Snapshot,
) -> Result<(Run, World<Linear>)> {
    let Assembly {
        mut world,
        platens,
        lateral_wall,
        ring,
        ..
    } = assembly;
    world.prepare()?;
    let v_max = SERVO_STEP_LIMIT * spec.radius_range_m.0 / world.timestep();
    let lateral = match lateral_wall {
        Some(wall) => Lateral::Servo { wall },
        None => {
            let rho0 = mean_rho(&world, &ring);
            Lateral::Membrane { ring, rho0 }
        }
    };
    let mut test = Test {
        world,
        spec,
        platens,
        lateral,
        radius0: 0.5 * spec.diameter_m,
        v_max,
        saturated: 0,
    };
    let consolidation_steps = test.consolidate()?;
    if let Some(deep) = test.deep_wall_overlap("after consolidation") {
        return Err(Error::parameter("walls.kn", deep));
    }
    let mut wall_warning = None;
    let consolidation_cracks = test.world.cracks.len();
    test.saturated = 0;
    // Shearing starts from the consolidated state.
    let l0 = test.height();
    let r_start = test.radius();
    if let Lateral::Membrane { ring, rho0 } = &mut test.lateral {
        *rho0 = mean_rho(&test.world, ring);
        test.radius0 = r_start;
    }
    let v0 = l0 * r_start * r_start;
    let start_pos = test.world.particles.pos.clone();
    let (t0, s0) = (test.world.time, test.world.step_count);
    let d_mean =
        2.0 * test.world.particles.radius.iter().sum::<f64>() / test.world.particles.len() as f64;
    let p = &test.world.particles;
    let volume: f64 = p
        .radius
        .iter()
        .map(|&r| crate::dem::math::sphere_volume(r))
        .sum();
    let rho_inertial = p.inertial_mass.iter().sum::<f64>() / volume;
    let ramp_s = RAMP_STRAIN / spec.strain_rate;
    let target = spec.confining_pa;
    observer.start((spec.axial_strain_limit * 1e5).ceil() as u64, STRAIN_UNIT);
    let mut samples = Vec::new();
    let (mut err2, mut err_n, mut conf_sum) = (0.0, 0u64, 0.0);
    let (mut q_peak, mut strain_at_peak) = (f64::NEG_INFINITY, 0.0);
    let vtk_every = spec.output.vtk_every as u64;
    snapshot(&test.world, 0, &start_pos)?;
    loop {
        let step = test.world.step_count - s0;
        let t = test.world.time - t0;
        let v = platen_speed(l0, spec.strain_rate, t, ramp_s);
        test.world.wall_mut(platens[0]).velocity = Vec3::new(0.0, 0.0, v);
        test.world.wall_mut(platens[1]).velocity = Vec3::new(0.0, 0.0, -v);
        let strain = (l0 - test.height()) / l0;
        test.control_lateral(strain)?;
        test.world.step()?;
        let step = step + 1;
        let strain = (l0 - test.height()) / l0;
        let confining = test.confining(strain);
        if strain > ERROR_FROM_STRAIN {
            if target > 0.0 {
                err2 += ((confining - target) / target).powi(2);
            }
            conf_sum += confining;
            err_n += 1;
        }
        if vtk_every > 0 && step.is_multiple_of(vtk_every) {
            snapshot(&test.world, step, &start_pos)?;
        }
        let done = strain >= spec.axial_strain_limit;
        if step.is_multiple_of(spec.output.curve_every as u64) || done {
            if wall_warning.is_none() {
                wall_warning = test
                    .deep_wall_overlap(&format!("at {:.3} % axial strain", 100.0 * strain))
                    .map(|deep| format!("walls.kn: {deep}"));
            }
            let sigma1 = test.axial_stress();
            let r = test.radius();
            let h = test.height();
            let cracks = |k: CrackKind| test.world.cracks.iter().filter(|c| c.kind == k).count();
            let rate = 2.0 * v / h;
            let mean_stress = (sigma1 + 2.0 * confining) / 3.0;
            let sample = Sample {
                time_s: test.world.time - t0,
                axial_strain: strain,
                axial_displacement_m: l0 - h,
                axial_force_n: test.axial_force(),
                axial_stress_pa: sigma1,
                confining_pa: confining,
                radial_strain: (r_start - r) / r_start,
                volume_change_m3: PI * (v0 - h * r * r),
                tensile_cracks: cracks(CrackKind::Tensile),
                shear_cracks: cracks(CrackKind::Shear),
                inertial_number: inertial_number(rate, d_mean, rho_inertial, mean_stress),
                unbalanced_ratio: unbalanced_ratio(&test.world),
                step,
            };
            samples.push(sample);
            let q = sigma1 - confining;
            if q > q_peak {
                (q_peak, strain_at_peak) = (q, strain);
            }
            observer.advance((strain.max(0.0) * 1e5) as u64, "");
            let dropped = spec.post_peak_drop.is_some_and(|d| {
                q_peak > 0.0
                    && q < (1.0 - d) * q_peak
                    && strain >= strain_at_peak + POST_PEAK_STRAIN
            });
            if done || dropped {
                break;
            }
        }
    }
    observer.finish("");
    let membrane_effective_pa = match &test.lateral {
        Lateral::Membrane { ring, .. } => {
            let total: f64 = ring
                .iter()
                .map(|&q| test.world.particles.ext_force[q].norm())
                .sum();
            let r = test.radius();
            Some(total / (2.0 * PI * r * test.height()))
        }
        Lateral::Servo { .. } => None,
    };
    let run = Run {
        shear_steps: test.world.step_count - s0,
        consolidation_steps,
        consolidation_cracks,
        rms_relative_error: (target > 0.0 && err_n > 0).then(|| (err2 / err_n as f64).sqrt()),
        mean_confining_pa: if err_n > 0 {
            conf_sum / err_n as f64
        } else {
            target
        },
        membrane_effective_pa,
        initial_height_m: l0,
        samples,
        warnings: wall_warning.into_iter().collect(),
    };
    Ok((run, test.world))
}

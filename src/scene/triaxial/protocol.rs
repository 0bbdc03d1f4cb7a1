//! The test protocol on an assembled world: isotropic consolidation to the confining stress
//! (platens and lateral boundary servo-controlled), then shearing with the platens moving
//! toward each other at v = L0 rate / 2 each (source study eq. 17, half-cosine start) while the
//! lateral boundary holds the confinement: the servo cylinder (displacement boundary) or the
//! membrane forces of source study eq. 14-17 on the ring particles (stress boundary).
//!
//! Measured every `output.curve_every` steps at the scene's rate (the rate follows the
//! specimen with `loading.adaptive_rate`, [`super::rate`]): axial stress (mean platen force
//! over the current area), axial strain (platen displacement over L0), radial strain (wall
//! radius, or the mean radial position of the ring particles), the confinement applied, crack
//! counts, the inertial number, the unbalanced-force ratio and the strain rate.

use super::assemble::Assembly;
use super::boundary::{Boundary, Lateral, Membrane, Platens, ServoWall, Specimen, Stage};
use super::measure::{ConfinementStats, PeakTracker, inertial_number, unbalanced_ratio};
use super::output::{Frame, Moment, State};
use super::rate::{RateHistory, RateSchedule};
use super::spec::TriaxialSpec;
use crate::dem::{ContactLaw, CrackKind, Vec3, World};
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
    /// Axial strain rate the platens were set to for this step, 1/s.
    pub strain_rate: f64,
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
    /// Where the adaptive loading rate changed.
    pub rate_history: RateHistory,
}

/// Strain from which the confinement error is counted (the servo is held to it after the
/// first 0.1 %).
const ERROR_FROM_STRAIN: f64 = 1e-3;
/// Nominal strain over which the platens ramp up (half-cosine).
const RAMP_STRAIN: f64 = 2e-4;
/// Servo speed limit per step as a fraction of the smallest radius.
const SERVO_STEP_LIMIT: f64 = 5e-4;
/// Deepest ball-wall overlap accepted, as a fraction of the ball's radius: beyond it the
/// ball's centre is within half a radius of the wall, the walls no longer bound the specimen
/// and the stresses and strains measured at them mean nothing (at the source study's W_stiff the
/// consolidation overlaps are 0.03 r at 300 psi on a 300-ball specimen, so about 0.1 r at
/// 1000 psi, and smaller with smaller balls).
const WALL_OVERLAP_LIMIT: f64 = 0.5;
/// Consolidation: the stresses must be within this relative error, checked every
/// `CHECK_EVERY` steps, `CHECKS_OK` times in a row, with the unbalanced ratio below `UNBALANCED_OK`.
const CONSOLIDATION_TOLERANCE: f64 = 5e-3;
const CHECK_EVERY: u64 = 20;
const CHECKS_OK: usize = 5;
const UNBALANCED_OK: f64 = 1e-2;
/// Consolidation step limit.
const CONSOLIDATION_LIMIT: u64 = 200_000;
/// The shear stage's progress counts axial strain in units of this.
const STRAIN_STEP: f64 = 1e-5;

/// With `output.vtk_every`, a hook called with the state at the start of shearing (step 0),
/// every `output.vtk_every` steps of it, at the sample of the largest deviator (the state
/// kept when it was reached) and at the end; the peak and the end come after the run, and
/// may fall on a step already shown.
pub type Snapshot<'a> = dyn FnMut(&Frame) -> Result<()> + Send + 'a;

/// The world and its boundaries.
struct Test<'a, L: ContactLaw> {
    world: World<L>,
    spec: &'a TriaxialSpec,
    platens: Platens,
    lateral: Box<dyn Lateral<L>>,
    rate: RateSchedule,
}

/// The state shearing starts from, which strains and volume changes refer to.
struct Reference {
    /// Platen gap, m.
    l0: f64,
    /// Specimen radius, m.
    r_start: f64,
    /// `l0 r_start^2`, m^3.
    v0: f64,
    start_pos: Vec<Vec3>,
    t0: f64,
    s0: u64,
    /// Cracks before shearing.
    cracks0: usize,
    /// Mean particle diameter, m.
    d_mean: f64,
    /// Inertial (possibly scaled) density of the particles, kg/m^3.
    rho_inertial: f64,
}

/// The shear stage's samples and statistics.
struct Shear {
    samples: Vec<Sample>,
    stats: ConfinementStats,
    wall_warning: Option<String>,
    peak: PeakTracker,
    /// With snapshots: the state at the largest deviator so far.
    peak_state: Option<State>,
}

impl Shear {
    /// The progress note: the last sample and the peak so far.
    fn status(&self, spec: &TriaxialSpec) -> String {
        self.samples.last().map_or(String::new(), |last| {
            super::output::shear_status(last, spec.axial_strain_limit, self.peak.q_peak)
        })
    }
}

impl<'a, L: ContactLaw> Test<'a, L> {
    fn new(spec: &'a TriaxialSpec, assembly: Assembly<L>) -> Result<Self> {
        let Assembly {
            mut world,
            platens,
            lateral_wall,
            ring,
            ..
        } = assembly;
        world.prepare()?;
        let v_max = SERVO_STEP_LIMIT * spec.radius_range_m.0 / world.timestep();
        let relaxation = spec.numerics.servo_relaxation;
        let radius0 = 0.5 * spec.diameter_m;
        let target = spec.confining_pa;
        let lateral: Box<dyn Lateral<L>> = match lateral_wall {
            Some(wall) => Box::new(ServoWall::new(wall, radius0, target, relaxation, v_max)),
            None => Box::new(Membrane::new(&world, ring, radius0, target)),
        };
        // A UCS test still seats the platens at the genesis stress.
        let axial_target = if target > 0.0 {
            target
        } else {
            spec.numerics.genesis_stress_pa
        };
        // Damage is sensed by broken bonds, so only where every material is bonded.
        let bonded = spec.materials.iter().all(|m| m.parallel_bond.is_some());
        let bonds = if bonded {
            world.bonds.len() + world.contact_bonds.len()
        } else {
            0
        };
        let rate = RateSchedule::new(spec.adaptive_rate, spec.strain_rate, bonds);
        let platens = Platens::new(
            platens,
            axial_target,
            relaxation,
            v_max,
            spec.strain_rate,
            RAMP_STRAIN / spec.strain_rate,
        );
        Ok(Test {
            world,
            spec,
            platens,
            lateral,
            rate,
        })
    }

    fn specimen(&self, axial_strain: f64) -> Specimen {
        Specimen {
            height_m: self.platens.height_m(&self.world),
            radius_m: self.lateral.radius_m(&self.world),
            axial_strain,
        }
    }

    /// Confinement applied at axial strain `strain`, Pa.
    fn confining(&self, strain: f64) -> f64 {
        self.lateral
            .delivered_pa(&self.world, &self.specimen(strain))
    }

    fn axial_stress(&self) -> f64 {
        self.platens.delivered_pa(&self.world, &self.specimen(0.0))
    }

    /// Sets the boundaries for the next step.
    fn control(&mut self, strain: f64, stage: Stage) -> Result<()> {
        let specimen = self.specimen(strain);
        self.lateral.control(&mut self.world, &specimen, stage)?;
        self.platens.control(&mut self.world, &specimen, stage)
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

    /// Consolidates to the targets, reporting the steps taken to `observer`.
    fn consolidate(&mut self, observer: &dyn Observer) -> Result<u64> {
        let target = self.spec.confining_pa;
        let axial_target = self.platens.target_pa();
        let tol = |measured: f64, goal: f64| {
            (measured - goal).abs() <= CONSOLIDATION_TOLERANCE * goal.max(1e3)
        };
        observer.start(0, "consolidation");
        let mut ok = 0;
        let start = self.world.step_count;
        while self.world.step_count - start < CONSOLIDATION_LIMIT {
            self.control(0.0, Stage::Consolidation)?;
            self.world.step()?;
            if self.world.step_count.is_multiple_of(CHECK_EVERY) {
                let (lateral, axial) = (self.confining(0.0), self.axial_stress());
                let good = tol(lateral, target)
                    && tol(axial, axial_target)
                    && unbalanced_ratio(&self.world) < UNBALANCED_OK;
                ok = if good { ok + 1 } else { 0 };
                let steps = self.world.step_count - start;
                if ok >= CHECKS_OK {
                    observer.finish(&format!("{steps} steps"));
                    return Ok(steps);
                }
                let status = super::output::consolidation_status(
                    steps,
                    (lateral, target),
                    (axial, axial_target),
                );
                observer.advance(steps, &status);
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

    /// Ends consolidation: the boundaries and the measurements refer to the present state.
    fn start_shearing(&mut self) -> Reference {
        let l0 = self.platens.height_m(&self.world);
        let r_start = self.lateral.radius_m(&self.world);
        self.lateral.start_shearing(&mut self.world);
        self.platens.start_shearing(&mut self.world);
        let p = &self.world.particles;
        let volume: f64 = p
            .radius
            .iter()
            .map(|&r| crate::dem::math::sphere_volume(r))
            .sum();
        Reference {
            l0,
            r_start,
            v0: l0 * r_start * r_start,
            start_pos: p.pos.clone(),
            t0: self.world.time,
            s0: self.world.step_count,
            cracks0: self.world.cracks.len(),
            d_mean: 2.0 * p.radius.iter().sum::<f64>() / p.len() as f64,
            rho_inertial: p.inertial_mass.iter().sum::<f64>() / volume,
        }
    }

    /// The state of the specimen now, `step` steps into shearing.
    fn state(&self, step: u64, refs: &Reference) -> State {
        State::of(&self.world, step, self.world.time - refs.t0)
    }

    /// Shows `state` to `snapshot` as the `moment` of the run.
    fn snap(
        &self,
        state: &State,
        refs: &Reference,
        moment: Moment,
        snapshot: &mut Snapshot,
    ) -> Result<()> {
        snapshot(&Frame {
            state,
            moment,
            particles: &self.world.particles,
            bonds: &self.world.bonds,
            cracks: &self.world.cracks,
            start: &refs.start_pos,
            shear_start: (refs.s0, refs.t0),
        })
    }

    fn strain(&self, l0: f64) -> f64 {
        (l0 - self.platens.height_m(&self.world)) / l0
    }

    /// The measurement after a step of shearing.
    fn sample(&self, refs: &Reference, strain: f64, confining: f64, step: u64) -> Sample {
        let sigma1 = self.axial_stress();
        let r = self.lateral.radius_m(&self.world);
        let h = self.platens.height_m(&self.world);
        let cracks = |k: CrackKind| self.world.cracks.iter().filter(|c| c.kind == k).count();
        let rate = 2.0 * self.platens.speed() / h;
        let mean_stress = (sigma1 + 2.0 * confining) / 3.0;
        Sample {
            time_s: self.world.time - refs.t0,
            axial_strain: strain,
            axial_displacement_m: refs.l0 - h,
            axial_force_n: self.platens.axial_force_n(&self.world),
            axial_stress_pa: sigma1,
            confining_pa: confining,
            radial_strain: (refs.r_start - r) / refs.r_start,
            volume_change_m3: PI * (refs.v0 - h * r * r),
            tensile_cracks: cracks(CrackKind::Tensile),
            shear_cracks: cracks(CrackKind::Shear),
            inertial_number: inertial_number(rate, refs.d_mean, refs.rho_inertial, mean_stress),
            unbalanced_ratio: unbalanced_ratio(&self.world),
            step,
            strain_rate: self.platens.strain_rate(),
        }
    }

    /// One step of shearing: the boundaries set for it at the schedule's rate, then the
    /// world stepped. Returns the step's rate over the scene's.
    fn shear_step(&mut self, refs: &Reference) -> Result<f64> {
        let time_s = self.world.time - refs.t0;
        let strain = self.strain(refs.l0);
        let rate = self.rate.rate(strain);
        self.platens.set_strain_rate(rate);
        let rate_factor = rate / self.spec.strain_rate;
        self.control(
            strain,
            Stage::Shear {
                time_s,
                rate_factor,
            },
        )?;
        self.world.step()?;
        Ok(rate_factor)
    }

    /// Consolidates and checks the walls held the specimen.
    fn consolidated(&mut self, observer: &dyn Observer) -> Result<u64> {
        let steps = self.consolidate(observer)?;
        if let Some(deep) = self.deep_wall_overlap("after consolidation") {
            return Err(Error::parameter("walls.kn", deep));
        }
        Ok(steps)
    }

    /// Shears to the strain limit or the post-peak drop, sampling every `output.curve_every`
    /// steps at the scene's rate (as often in strain at a faster adaptive rate); reports the
    /// axial strain reached (in units of [`STRAIN_STEP`]) to `observer`, whose bar ends full
    /// whichever way the test ends.
    fn shear(
        &mut self,
        refs: &Reference,
        observer: &dyn Observer,
        snapshot: &mut Snapshot,
    ) -> Result<Shear> {
        let spec = self.spec;
        let total = (spec.axial_strain_limit / STRAIN_STEP).ceil() as u64;
        observer.start(total, "shearing");
        let mut shear = Shear {
            samples: Vec::new(),
            stats: ConfinementStats::default(),
            wall_warning: None,
            peak: PeakTracker::new(),
            peak_state: None,
        };
        let vtk_every = spec.output.vtk_every as u64;
        if vtk_every > 0 {
            self.snap(&self.state(0, refs), refs, Moment::Start, snapshot)?;
        }
        // Samples are spaced in platen travel: every `curve_every` steps at the scene's rate,
        // more often while the adaptive rate is faster.
        let (curve_every, mut travel) = (spec.output.curve_every as f64, 0.0);
        let stop = loop {
            travel += self.shear_step(refs)?;
            let step = self.world.step_count - refs.s0;
            let strain = self.strain(refs.l0);
            let confining = self.confining(strain);
            if strain > ERROR_FROM_STRAIN {
                shear.stats.add(confining, spec.confining_pa);
            }
            if vtk_every > 0 && step.is_multiple_of(vtk_every) {
                self.snap(&self.state(step, refs), refs, Moment::Every, snapshot)?;
            }
            let limit = strain >= spec.axial_strain_limit;
            let due = travel >= curve_every * (1.0 - 1e-12);
            if due {
                travel -= curve_every;
            }
            if due || limit {
                let dropped = self.take_sample(&mut shear, refs, (strain, confining, step));
                let cracks = self.world.cracks.len() - refs.cracks0;
                let q = shear
                    .samples
                    .last()
                    .map_or(0.0, |s| s.axial_stress_pa - confining);
                self.rate.update(strain, cracks, q, shear.peak.q_peak);
                let done = ((strain.max(0.0) / STRAIN_STEP) as u64).min(total);
                observer.advance(done, &shear.status(spec));
                match (limit, dropped) {
                    (true, _) => break None,
                    (false, true) => break Some(strain),
                    _ => {}
                }
            }
        };
        if vtk_every > 0 {
            if let Some(peak) = &shear.peak_state {
                self.snap(peak, refs, Moment::Peak, snapshot)?;
            }
            let step = self.world.step_count - refs.s0;
            self.snap(&self.state(step, refs), refs, Moment::End, snapshot)?;
        }
        observer.advance(total, &shear.status(spec));
        let peak = (shear.peak.q_peak, shear.peak.strain_at_peak);
        observer.finish(&super::output::shear_note(spec, stop, peak));
        Ok(shear)
    }

    /// Records the sample at (strain, confinement in Pa, step), keeping the state at a new
    /// peak when snapshots are taken; true once the post-peak drop ends the test.
    fn take_sample(&self, shear: &mut Shear, refs: &Reference, at: (f64, f64, u64)) -> bool {
        let (strain, confining, step) = at;
        let spec = self.spec;
        if shear.wall_warning.is_none() {
            shear.wall_warning = self
                .deep_wall_overlap(&format!("at {:.3} % axial strain", 100.0 * strain))
                .map(|deep| format!("walls.kn: {deep}"));
        }
        let sample = self.sample(refs, strain, confining, step);
        shear.samples.push(sample);
        let q = sample.axial_stress_pa - confining;
        if shear.peak.take(q, strain) && spec.output.vtk_every > 0 {
            shear.peak_state = Some(self.state(step, refs));
        }
        spec.post_peak_drop
            .is_some_and(|drop| shear.peak.dropped(q, strain, drop, spec.post_peak_strain))
    }
}

/// Consolidates and shears `assembly`, reporting each stage to `observer` as a task:
/// `consolidation` (steps, of unknown number) and `shearing` (axial strain, in units of
/// 1e-5, up to the strain limit).
pub fn run<L: ContactLaw>(
    spec: &TriaxialSpec,
    assembly: Assembly<L>,
    observer: &dyn Observer,
    snapshot: &mut Snapshot,
) -> Result<(Run, World<L>)> {
    let mut test = Test::new(spec, assembly)?;
    let consolidation_steps = test.consolidated(observer)?;
    let consolidation_cracks = test.world.cracks.len();
    let refs = test.start_shearing();
    let shear = test.shear(&refs, observer, snapshot)?;
    let membrane_effective_pa = test
        .lateral
        .membrane_effective_pa(&test.world, &test.specimen(0.0));
    let target = spec.confining_pa;
    let run = Run {
        shear_steps: test.world.step_count - refs.s0,
        consolidation_steps,
        consolidation_cracks,
        rms_relative_error: shear.stats.rms_relative_error(target),
        mean_confining_pa: shear.stats.mean(target),
        membrane_effective_pa,
        initial_height_m: refs.l0,
        samples: shear.samples,
        warnings: shear.wall_warning.into_iter().collect(),
        rate_history: test.rate.history().clone(),
    };
    Ok((run, test.world))
}

/// A consolidated test that its caller shears one step at a time, with no sampling (the
/// engine benchmark times these steps).
pub struct Shearing<'a, L: ContactLaw> {
    test: Test<'a, L>,
    refs: Reference,
}

impl<'a, L: ContactLaw> Shearing<'a, L> {
    /// Consolidates `assembly` as [`run`] does, reporting to `observer`, and starts shearing.
    pub fn start(
        spec: &'a TriaxialSpec,
        assembly: Assembly<L>,
        observer: &dyn Observer,
    ) -> Result<Self> {
        let mut test = Test::new(spec, assembly)?;
        test.consolidated(observer)?;
        let refs = test.start_shearing();
        Ok(Shearing { test, refs })
    }

    /// One step of shearing.
    pub fn step(&mut self) -> Result<()> {
        self.test.shear_step(&self.refs).map(|_| ())
    }

    /// The world.
    pub fn world(&self) -> &World<L> {
        &self.test.world
    }

    /// Whether the world may update contacts in SIMD lanes (`Params::simd`).
    pub fn set_simd(&mut self, simd: bool) {
        self.test.world.params.simd = simd;
    }

    /// Axial strain since the start of shearing.
    pub fn axial_strain(&self) -> f64 {
        self.test.strain(self.refs.l0)
    }

    /// The confinement applied now, Pa.
    pub fn confining_pa(&self) -> f64 {
        self.test.confining(self.axial_strain())
    }
}

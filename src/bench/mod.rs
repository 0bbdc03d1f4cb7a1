//! Throughput benchmark of the DEM engine on a triaxial scene (`triax bench`, see
//! `docs/bench.md`), built by the scene code: the bench scene is a triaxial spec
//! ([`spec`]: `n` balls of Table 4.3-like sand or Table 4.2 hydrostone in a cylinder of
//! height twice its diameter at a solid fraction of about 0.6), its packing from the scene's
//! genesis, assembled and consolidated to 300 psi by the scene's boundary controllers
//! (platens and servo wall), then sheared by them at 1/s. Only the shearing steps are timed.

use crate::dem::team::Team;
use crate::dem::{Linear, TimestepMode};
use crate::error::{Error, Result};
use crate::progress::Observer;
use crate::scene::packing::Packing;
use crate::scene::triaxial::assemble::{assemble, check_packing};
use crate::scene::triaxial::protocol::Shearing;
use crate::scene::triaxial::spec::{TimestepEstimate, TriaxialSpec};
use crate::scene::triaxial::{genesis, genesis_input, read_scene};
use std::f64::consts::PI;
use std::path::Path;
use std::time::Instant;

/// 300 psi in Pa (the peers' confinement).
pub const CONFINEMENT: f64 = 300.0 * crate::units::PSI;
/// The peers' fixed timestep for the sand scene in s.
pub const SAND_TIMESTEP: f64 = 2.82e-7;
/// Smallest and largest ball radius in m.
pub const RADIUS_RANGE: (f64, f64) = (0.5e-3, 0.75e-3);
/// Axial strain rate of the shearing phase in 1/s (the peers' 1 /s).
pub const STRAIN_RATE: f64 = 1.0;

/// Which material the bench scene is made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BenchScene {
    /// Table 4.3-like sand: linear springs, contact kn 1.3e6 N/m, kn/ks 3.5, friction 1.5.
    Sand,
    /// Table 4.2 hydrostone: the sand packing with parallel bonds at every contact.
    Hydrostone,
}

impl BenchScene {
    /// The scene's name on the command line (`sand`, `hydrostone`).
    pub fn name(self) -> &'static str {
        match self {
            BenchScene::Sand => "sand",
            BenchScene::Hydrostone => "hydrostone",
        }
    }
}

impl std::str::FromStr for BenchScene {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "sand" => Ok(BenchScene::Sand),
            "hydrostone" => Ok(BenchScene::Hydrostone),
            other => Err(Error::parameter(
                "--scene",
                format!("`{other}` is not a scene (sand or hydrostone)"),
            )),
        }
    }
}

/// What one bench run measured.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchReport {
    /// Scene name (`sand` or `hydrostone`).
    pub scene: String,
    /// Number of balls.
    pub particles: usize,
    /// Worker threads.
    pub threads: usize,
    /// Timed (shearing) steps.
    pub steps: u64,
    /// Which critical timestep the safety factor multiplied (`per_ball`, `network`; the sand
    /// with `per_ball` runs at the peers' fixed step).
    pub timestep_estimate: TimestepEstimate,
    /// Timestep in s (at the end).
    pub timestep_s: f64,
    /// Simulated time per wall-clock second of the timed steps (s/s): the rate at which a
    /// test advances, which a larger timestep raises at the same cost per step.
    pub simulated_s_per_s: f64,
    /// Wall-clock time of genesis (or reading the packing file), consolidation and bonding in
    /// s (not timed below).
    pub build_s: f64,
    /// Wall-clock time of the timed steps in s.
    pub run_s: f64,
    /// CPU time of the process (all threads, user + system) during the timed steps in s;
    /// on a loaded machine `particles * steps / cpu_s` is steadier than the wall-clock rate
    /// for one thread.
    pub cpu_s: f64,
    /// Timed steps per second (1/s).
    pub steps_per_s: f64,
    /// Balls times steps per second (1/s).
    pub particle_steps_per_s: f64,
    /// Ball-ball contacts (touching or bonded) times two over balls, at the end.
    pub contacts_per_particle: f64,
    /// Share (0 to 1) of the contacts updated in the last timed step that went through the
    /// SIMD lanes (0 with `--no-simd` or without AVX2).
    pub lane_share: f64,
    /// Intact parallel bonds at the end.
    pub bonds: usize,
    /// Bytes held by the engine's arrays per ball (lengths, not capacities) in B.
    pub engine_bytes_per_particle: f64,
    /// Peak resident set size of the process (VmHWM) in B; 0 where /proc is missing.
    pub peak_rss_bytes: u64,
    /// The engine's array bytes times timed steps per second (B/s): the traffic if every
    /// array were touched once per step (the passes touch the contact arrays at least once).
    pub engine_bytes_per_s: f64,
    /// What the host streams on the same threads through a buffer as large as the
    /// engine's arrays (B/s, read plus write, measured right after the timed steps; see
    /// [`stream_bytes_per_s`]). Where the engine's rate falls as the scene grows while
    /// `engine_bytes_per_s` nears this, the passes are bound by memory traffic.
    pub stream_bytes_per_s: f64,
    /// Axial strain reached at the end of shearing (dimensionless, compression positive).
    pub axial_strain: f64,
    /// Lateral (cylinder) stress at the end in Pa.
    pub lateral_stress: f64,
}

/// Cylinder radius (m) holding `n` balls at solid fraction about 0.6 with height 2 x diameter.
fn cylinder_radius(n: usize) -> f64 {
    let (a, b) = RADIUS_RANGE;
    let mean_r3 = (b.powi(4) - a.powi(4)) / (4.0 * (b - a));
    let solids = n as f64 * 4.0 / 3.0 * PI * mean_r3;
    (solids / 0.6 / (4.0 * PI)).cbrt()
}

/// The bench scene of `n` balls packed with `seed`, as a triaxial spec: linear springs (ball
/// stiffness twice the peers' contact stiffness, two springs in series), walls as stiff as
/// the balls and frictionless, confined at [`CONFINEMENT`] by the servo wall and sheared at
/// [`STRAIN_RATE`]; the hydrostone bonded by Table 4.2 parallel bonds.
pub fn spec(scene: BenchScene, n: usize, seed: u64) -> Result<TriaxialSpec> {
    if n < 50 {
        return Err(Error::parameter(
            "--particles",
            format!("need at least 50, got {n}"),
        ));
    }
    let radius = cylinder_radius(n);
    let (name, kn, friction, bond) = match scene {
        BenchScene::Sand => (scene.name(), 2.6e6, 1.5, ""),
        BenchScene::Hydrostone => (
            scene.name(),
            2e7,
            0.56,
            "[materials.hydrostone.parallel_bond]\nkn = 6.56e12\nkn_over_ks = 3.5\nradius_multiplier = 0.85\nnormal_strength = 4e7\nshear_strength = 4e7\n",
        ),
    };
    let (r_min, r_max) = RADIUS_RANGE;
    let text = format!(
        "kind = \"triaxial\"\n[specimen]\ndiameter = {:e}\nheight = {:e}\nradius_min = {r_min:e}\nradius_max = {r_max:e}\nparticles = {n}\nseed = {seed}\nmaterial = \"{name}\"\n[materials.{name}]\nkn = {kn:e}\nkn_over_ks = 3.5\nfriction = {friction:e}\n{bond}[walls]\nkn = {kn:e}\n[loading]\nconfining = {CONFINEMENT:e}\nstrain_rate = {STRAIN_RATE:e}\n",
        2.0 * radius,
        4.0 * radius,
    );
    read_scene(Path::new("bench.toml"), &text)
}

/// The packing of `spec`: read from `file` if it exists, else made by the scene's genesis
/// and, with a `file`, written there for the next run. The file's first line names the
/// scene, ball count, seed and genesis input it was made for; a file made for others, or
/// holding another number of balls, is refused.
fn packing(
    scene: BenchScene,
    spec: &TriaxialSpec,
    file: Option<&Path>,
    observer: &dyn Observer,
) -> Result<Packing> {
    let input = genesis_input(spec);
    let header = format!(
        "# triax bench packing: scene {}, {} particles, seed {}, genesis input {}",
        scene.name(),
        spec.particles,
        spec.seed,
        genesis::input_fingerprint(&input)
    );
    let refuse = |file: &Path, why: String| {
        Error::parameter("--packing", format!("{}: {why}", file.display()))
    };
    if let Some(file) = file.filter(|f| f.exists()) {
        let text = std::fs::read_to_string(file).map_err(|e| Error::io(file, e))?;
        let first = text.lines().next().unwrap_or("");
        if first != header {
            return Err(refuse(
                file,
                format!(
                    "line 1 is `{first}`, not `{header}`: the file was made for another bench scene, size or genesis"
                ),
            ));
        }
        let packing = crate::scene::packing::parse(file, &text)?;
        if packing.radii.len() != spec.particles {
            return Err(refuse(
                file,
                format!("{} balls, not {}", packing.radii.len(), spec.particles),
            ));
        }
        check_packing(spec, &packing, &file.display().to_string())?;
        return Ok(packing);
    }
    if let Some(file) = file {
        // Found out before genesis, not minutes after it.
        let folder = file.parent().filter(|d| !d.as_os_str().is_empty());
        if folder.is_some_and(|d| !d.is_dir()) {
            return Err(refuse(file, "its folder does not exist".into()));
        }
    }
    let packing = genesis::generate(&input, observer)?.0;
    if let Some(file) = file {
        let text = format!("{header}\n{}", crate::scene::packing::text(&packing));
        crate::atomic::write_atomically(file, &text)?;
    }
    Ok(packing)
}

/// Packs (scene genesis, or the packing `file`, see [`packing`]), assembles (the balls in
/// cell order, as in every triaxial test) and consolidates `spec`; the sand at the peers'
/// fixed timestep [`SAND_TIMESTEP`]. The packing and consolidation phases are reported to
/// `observer`.
pub fn build<'a>(
    scene: BenchScene,
    spec: &'a TriaxialSpec,
    file: Option<&Path>,
    observer: &dyn Observer,
) -> Result<Shearing<'a, Linear>> {
    let from_file = file.is_some_and(Path::exists);
    observer.start(0, if from_file { "packing" } else { "genesis" });
    let packing = packing(scene, spec, file, observer)?;
    observer.finish(&format!("{} particles", packing.radii.len()));
    let mut assembly = assemble::<Linear>(spec, &packing)?;
    if scene == BenchScene::Sand && spec.numerics.timestep == TimestepEstimate::PerBall {
        assembly.world.params.timestep = TimestepMode::Unchecked { dt: SAND_TIMESTEP };
        assembly.world.invalidate_neighbors();
    }
    Shearing::start(spec, assembly, observer)
}

/// Peak resident set size (VmHWM of /proc/self/status) in B, 0 if unavailable.
pub fn peak_rss_bytes() -> u64 {
    let Ok(text) = std::fs::read_to_string("/proc/self/status") else {
        return 0;
    };
    text.lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        .map_or(0, |kb| kb * 1024)
}

/// CPU time (user + system, all threads) of this process in s from /proc/self/stat
/// (clock ticks of 1/100 s); 0 where unavailable.
pub fn process_cpu_s() -> f64 {
    let Ok(text) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let Some(rest) = text.rsplit_once(')').map(|(_, r)| r) else {
        return 0.0;
    };
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |k: usize| f.get(k).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

/// Bytes per second (read plus write) that a team of `threads` threads (as the engine's
/// passes run on) moves through a buffer of `bytes` (at least 8 KiB) when each f64 is read,
/// scaled and written back once per sweep, as STREAM's scale kernel: the memory (or cache)
/// bandwidth at that size. The buffer is shared out in 128 KiB chunks (so one of 128 KiB or
/// less runs on one thread). At least 3 sweeps and 0.3 s after one untimed sweep (page
/// faults).
pub fn stream_bytes_per_s(bytes: usize, threads: usize) -> f64 {
    let team = Team::new(threads);
    let mut buf = vec![1.0f64; (bytes / 8).max(1024)];
    let sweep = |buf: &mut [f64]| {
        team.map(buf.chunks_mut(1 << 14).collect(), |_, c| {
            c.iter_mut().for_each(|x| *x = *x * 0.999_999 + 1e-9)
        });
    };
    sweep(&mut buf);
    let t0 = Instant::now();
    let mut sweeps = 0u32;
    while sweeps < 3 || t0.elapsed().as_secs_f64() < 0.3 {
        sweep(std::hint::black_box(&mut buf));
        sweeps += 1;
    }
    16.0 * buf.len() as f64 * f64::from(sweeps) / t0.elapsed().as_secs_f64()
}

/// Builds the scene of `n` balls with the timestep `estimate`, then times `steps` shearing
/// steps, on the caller's rayon pool (its size is the report's `threads`); `simd`: whether
/// contacts may be updated in SIMD lanes (world parameter `simd`; results are the same to
/// the bit either way). The phases (genesis or the packing file, consolidation, the timed
/// steps) are reported to `observer`.
pub fn run(
    scene: BenchScene,
    n: usize,
    steps: u64,
    (estimate, simd): (TimestepEstimate, bool),
    packing_file: Option<&Path>,
    observer: &dyn Observer,
) -> Result<BenchReport> {
    let t0 = Instant::now();
    let mut spec = spec(scene, n, 1)?;
    spec.numerics.timestep = estimate;
    let mut b = build(scene, &spec, packing_file, observer)?;
    b.set_simd(simd);
    let build_s = t0.elapsed().as_secs_f64();
    observer.start(steps, "timed steps");
    let (t1, c1, time0) = (Instant::now(), process_cpu_s(), b.world().time);
    timed_steps(&mut b, steps, observer)?;
    let run_s = t1.elapsed().as_secs_f64().max(1e-9);
    let cpu_s = process_cpu_s() - c1;
    observer.finish(&format!(
        "{:.3e} particle-steps/s",
        (n as u64 * steps) as f64 / run_s
    ));
    let threads = rayon::current_num_threads();
    let timed = Timed {
        steps,
        build_s,
        run_s,
        cpu_s,
        simulated_s: b.world().time - time0,
    };
    Ok(report(scene, &b, threads, estimate, timed))
}

/// The timed steps of a bench run, reported to `observer` about a hundred times (so that
/// it costs nothing measurable). Kept out of line: `benches/instructions.sh` counts the
/// instructions of this function alone.
#[inline(never)]
fn timed_steps(b: &mut Shearing<Linear>, steps: u64, observer: &dyn Observer) -> Result<()> {
    let every = (steps / 100).max(1);
    for k in 1..=steps {
        b.step()?;
        if k % every == 0 || k == steps {
            observer.advance(k, "");
        }
    }
    Ok(())
}

/// What the timed part of a bench run took.
struct Timed {
    steps: u64,
    build_s: f64,
    run_s: f64,
    cpu_s: f64,
    simulated_s: f64,
}

/// The report of the timed steps of `b` on `threads` threads.
fn report(
    scene: BenchScene,
    b: &Shearing<Linear>,
    threads: usize,
    timestep_estimate: TimestepEstimate,
    timed: Timed,
) -> BenchReport {
    let Timed {
        steps,
        build_s,
        run_s,
        cpu_s,
        simulated_s,
    } = timed;
    let w = b.world();
    let n = w.particles.len();
    let active = w
        .contacts
        .states
        .iter()
        .filter(|c| c.overlap > 0.0)
        .count()
        .max(w.intact_bond_count());
    BenchReport {
        scene: scene.name().into(),
        particles: n,
        threads,
        steps,
        timestep_estimate,
        timestep_s: w.timestep(),
        simulated_s_per_s: simulated_s / run_s,
        build_s,
        run_s,
        cpu_s,
        steps_per_s: steps as f64 / run_s,
        particle_steps_per_s: (n as u64 * steps) as f64 / run_s,
        contacts_per_particle: 2.0 * active as f64 / n as f64,
        lane_share: w.lane_share(),
        bonds: w.intact_bond_count(),
        engine_bytes_per_particle: w.memory_bytes() as f64 / n as f64,
        peak_rss_bytes: peak_rss_bytes(),
        engine_bytes_per_s: w.memory_bytes() as f64 * steps as f64 / run_s,
        stream_bytes_per_s: stream_bytes_per_s(w.memory_bytes(), threads),
        axial_strain: b.axial_strain(),
        lateral_stress: b.confining_pa(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn consolidated_sand_is_dense_and_near_the_confinement() {
        let spec = spec(BenchScene::Sand, 600, 3).unwrap();
        let b = build(BenchScene::Sand, &spec, None, &crate::progress::Silent).unwrap();
        let active = b
            .world()
            .contacts
            .states
            .iter()
            .filter(|c| c.overlap > 0.0)
            .count();
        let z = 2.0 * active as f64 / 600.0;
        // A frictional dense packing sits between 4 (isostatic at infinite friction) and
        // 6 contacts per ball; small samples lose some at the walls, so 3-7 brackets it.
        assert!((3.0..7.0).contains(&z), "contacts per particle {z}");
        let s = b.confining_pa();
        // Consolidation ends with the stresses within 0.5 % of their targets.
        assert!((s / CONFINEMENT - 1.0).abs() < 5e-3, "lateral {s} Pa");
    }

    #[test]
    fn bad_arguments_are_named() {
        assert!("clay".parse::<BenchScene>().is_err());
        let silent = &crate::progress::Silent;
        assert!(
            run(
                BenchScene::Sand,
                10,
                1,
                (TimestepEstimate::PerBall, true),
                None,
                silent
            )
            .is_err()
        );
    }

    #[test]
    fn every_phase_is_reported_and_the_timed_steps_counted_to_the_end() {
        let recorder = crate::progress::Recorder::default();
        // 350 steps: reported every 3, so the last report is the closing one.
        let r = run(
            BenchScene::Sand,
            200,
            350,
            (TimestepEstimate::PerBall, true),
            None,
            &recorder,
        )
        .unwrap();
        let events = recorder.into_events();
        let texts = |kind: &str| -> Vec<String> {
            let of_kind = events.iter().filter(|e| e.0 == kind);
            of_kind.map(|e| e.2.clone()).collect()
        };
        let (started, notes) = (texts("start"), texts("advance"));
        assert_eq!(started, ["genesis", "consolidation", "timed steps"]);
        let last = events.iter().rev().find(|e| e.0 == "advance").map(|e| e.1);
        assert_eq!(last, Some(350));
        assert_eq!(r.steps, 350);
        // Genesis reports its stages: every expansion stage (k/n, k = 1..=n), then the stress
        // corrections.
        let stages: Vec<&str> = notes
            .iter()
            .filter_map(|n| n.strip_prefix("expansion "))
            .collect();
        let numbered: Vec<String> = (1..=stages.len())
            .map(|k| format!("{k}/{}", stages.len()))
            .collect();
        assert!(stages.len() > 1 && stages == numbered, "{notes:?}");
        let stress = notes.iter().position(|n| n.starts_with("stress "));
        assert!(stress.is_some_and(|k| k >= stages.len()), "{notes:?}");
    }
}

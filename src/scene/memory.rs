//! The memory a scene's particles need, estimated before anything is allocated and refused
//! with the estimate when the machine does not have it (an allocation failure would abort the
//! process instead of reporting an error).

use crate::error::{Error, Result};

/// Estimated bytes per particle of a triaxial test: its state, contacts with their history,
/// bonds, neighbour cells and the pipeline's tables. Measured: 2.8 KB per particle between
/// 15000 and 60000 unbonded balls (`triax bench --scene sand`, peak resident set), rounded up
/// for the bonds of a bonded material.
pub const BYTES_PER_PARTICLE: f64 = 4096.0;

/// Checks that `particles` (the value of parameter `field`) fit in memory: at most
/// `u32::MAX` (particle ids are 32-bit) and, where the machine says how much memory is
/// available (`MemAvailable` of `/proc/meminfo`), no more than that.
pub fn check_particles(field: &str, particles: usize) -> Result<()> {
    if particles > u32::MAX as usize {
        return Err(Error::parameter(
            field,
            format!(
                "{particles} particles is more than the {} a scene can index",
                u32::MAX
            ),
        ));
    }
    let need = particles as f64 * BYTES_PER_PARTICLE;
    match available_bytes() {
        Some(available) if need > available => Err(Error::parameter(
            field,
            format!(
                "{particles} particles need about {} of memory ({} KB each); this machine has {} available",
                gib(need),
                BYTES_PER_PARTICLE / 1024.0,
                gib(available)
            ),
        )),
        _ => Ok(()),
    }
}

fn gib(bytes: f64) -> String {
    format!("{:.3} GiB", bytes / (1024.0 * 1024.0 * 1024.0))
}

/// Available memory in bytes from `/proc/meminfo`, where the system has one.
fn available_bytes() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trillion_particles_are_refused_with_the_estimate_and_a_small_scene_passes() {
        let e = check_particles("specimen.particles", 1_000_000_000_000).unwrap_err();
        assert!(e.to_string().contains("specimen.particles"), "{e}");
        let e = check_particles("specimen.particles", 2_000_000_000)
            .unwrap_err()
            .to_string();
        if available_bytes().is_some() {
            // 2e9 particles need about 7.6 TiB: no machine this runs on has that.
            assert!(e.contains("7629.395 GiB") && e.contains("available"), "{e}");
        }
        check_particles("specimen.particles", 15102).unwrap();
    }
}

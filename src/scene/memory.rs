//! The memory a scene's particles need, estimated before anything is allocated and refused
//! with the estimate when the machine does not have it ([`crate::memory`]).

use crate::error::{Error, Result};
use crate::memory::{gib, shortfall};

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
    match shortfall(need) {
        Some(available) => Err(Error::parameter(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::memory::available_bytes;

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

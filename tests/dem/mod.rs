//! Integration tests of `triax::dem`: every case against an analytic answer.
//! Chung & Ooi (2011) impact benchmarks, parallel-bond closed forms and objectivity, energy
//! conservation and balance, chain dispersion and the stability limit, the network timestep,
//! determinism.

mod bonds;
mod chain;
mod chung_ooi;
mod density;
mod determinism;
mod energy;
mod impact;
mod interface;
mod network_timestep;
mod scene;

/// A wall surface of normal and shear stiffness `kn` (N/m) and friction `mu`, linear law.
pub fn wall_surface(kn: f64, mu: f64) -> triax::dem::Surface {
    triax::dem::Surface {
        kn,
        ks: kn,
        friction: mu,
        shear_modulus: None,
        poisson: None,
        normal_damping: 0.0,
    }
}

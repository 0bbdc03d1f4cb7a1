//! Radius ratio 10 in one packing: the cell grid (cells sized by the largest ball) must still
//! list every pair within the skin. The candidate list equals the brute-force O(n^2) list
//! exactly, and in a moving, colliding packing every touching pair is among the world's
//! contacts at every step (the Verlet guarantee).

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::collections::BTreeSet;
use triax::dem::neighbors::candidate_pairs;
use triax::dem::team::Team;
use triax::dem::{Linear, Material, Params, Vec3, World};

const R_MIN: f64 = 2.5e-4;
const RATIO: f64 = 10.0;
const SIDE: f64 = 0.012;

/// Non-overlapping balls in the cube [0, SIDE]^3 (seeded random sequential placement): 6
/// of radius 10 R_MIN, then up to 600 of R_MIN to 3 R_MIN.
fn placement(seed: u64) -> (Vec<Vec3>, Vec<f64>) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let (mut pos, mut rad): (Vec<Vec3>, Vec<f64>) = (Vec::new(), Vec::new());
    for k in 0..20_000 {
        if rad.len() == 606 {
            break;
        }
        let r = if rad.len() < 6 {
            RATIO * R_MIN
        } else {
            rng.random_range(R_MIN..3.0 * R_MIN)
        };
        let x = Vec3::from_fn(|_, _| rng.random_range(r..SIDE - r));
        if pos.iter().zip(&rad).all(|(p, q)| (p - x).norm() > r + q) {
            pos.push(x);
            rad.push(r);
        }
        assert!(k < 19_999, "placement stalled at {} balls", rad.len());
    }
    (pos, rad)
}

fn brute_force(pos: &[Vec3], rad: &[f64], skin: f64) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for i in 0..pos.len() {
        for j in i + 1..pos.len() {
            let reach = rad[i] + rad[j] + skin;
            if (pos[j] - pos[i]).norm_squared() < reach * reach {
                out.push((i as u32, j as u32));
            }
        }
    }
    out
}

#[test]
fn candidate_pairs_equal_brute_force_at_radius_ratio_10() {
    let (pos, rad) = placement(5);
    let max = rad.iter().copied().fold(0.0, f64::max);
    let min = rad.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(max / min > 0.95 * RATIO, "ratio {}", max / min);
    for skin in [0.2 * R_MIN, 2.0 * R_MIN, 10.0 * R_MIN] {
        let want = brute_force(&pos, &rad, skin);
        assert!(!want.is_empty());
        assert_eq!(
            candidate_pairs(&Team::new(2), &pos, &rad, skin),
            want,
            "skin {skin:e}"
        );
    }
}

#[test]
fn colliding_packing_at_radius_ratio_10_never_misses_a_contact() {
    let (pos, rad) = placement(6);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let mat = Material::linear("m", 2650.0, 1e5, 1e5, 0.3);
    let params = Params {
        local_damping: 0.0,
        ..Params::default()
    };
    let mut w: World<Linear> = World::new(vec![mat], params).unwrap();
    for (p, r) in pos.iter().zip(&rad) {
        let q = w.add_particle(*p, *r, 0).unwrap();
        w.particles.vel[q] = Vec3::from_fn(|_, _| rng.random_range(-2.0..2.0));
    }
    let mut touched = BTreeSet::new();
    for _ in 0..3000 {
        w.step().unwrap();
        let keys: BTreeSet<(u32, u32)> = w.contacts.states.iter().map(|c| (c.i, c.j)).collect();
        let p = &w.particles;
        for pair in brute_force(&p.pos, &p.radius, 0.0) {
            assert!(
                keys.contains(&pair),
                "touching pair {pair:?} missing at step {}",
                w.step_count
            );
            touched.insert(pair);
        }
    }
    super::assert_state_finite(&w);
    // The check means something only if balls of both sizes collided.
    let big = |q: u32| q < 6;
    assert!(
        touched.iter().any(|&(i, j)| big(i) && !big(j)),
        "no big-small contact"
    );
    assert!(touched.len() > 100, "only {} pairs touched", touched.len());
}

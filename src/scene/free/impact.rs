//! The contacts of a free scene, watched after every step: the largest overlap and elastic
//! normal force of any contact over the run, and the first contact to close between bodies
//! neither bonded nor touching at the start, followed until it opens again (its duration, the normal closing
//! and separation speeds of its two bodies and their ratio, the coefficient of restitution):
//! the derived quantities of the classic impact tests.

use crate::dem::law::ContactState;
use crate::dem::{ContactLaw, Vec3, World};
use crate::scene::output::{FirstContact, Impact};
use std::collections::HashSet;

/// The two bodies of a contact: balls `i` and `j`, or ball `i` and wall `j` (world indices).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct Pair {
    i: u32,
    j: u32,
    wall: bool,
}

/// The first contact, from the step it closed.
#[derive(Debug, Clone, Copy)]
struct First {
    pair: Pair,
    /// Simulated time at the end of the step in which it closed, s.
    start_s: f64,
    /// Normal closing speed then, m/s.
    approach_m_s: f64,
    /// Contact normal at its last step closed.
    normal: Vec3,
    /// Time at the end of the step in which it opened (s) and the separation speed (m/s).
    end: Option<(f64, f64)>,
}

/// Watches the contacts of a run.
#[derive(Debug)]
pub struct Watch {
    max_overlap_m: f64,
    max_force_n: f64,
    first: Option<First>,
    /// The pairs bonded or touching at the start, which do not count as impacts.
    excluded: HashSet<Pair>,
    /// Whether a step has been watched.
    stepped: bool,
}

impl Watch {
    /// A watch over the contacts of `world` (its bonds taken now, the pairs touching at the
    /// start from the first step).
    pub fn new<L: ContactLaw>(world: &World<L>) -> Self {
        let parallel = world.bonds.iter().map(|b| pair(b.i, b.j, false));
        let balls = world.contacts.states.iter().map(|c| (c, false));
        let walls = world.wall_contacts.states.iter().map(|c| (c, true));
        let contact = balls
            .chain(walls)
            .filter(|(c, _)| c.bond.is_some())
            .map(|(c, wall)| pair(c.i, c.j, wall));
        Watch {
            max_overlap_m: 0.0,
            max_force_n: 0.0,
            first: None,
            excluded: parallel.chain(contact).collect(),
            stepped: false,
        }
    }

    /// Takes the contacts of `world` after a step (the first step's contact pass sees the
    /// initial positions: what touches then touched at the start).
    pub fn observe<L: ContactLaw>(&mut self, world: &World<L>) {
        let at_start = !std::mem::replace(&mut self.stepped, true);
        let balls = world.contacts.states.iter().map(|c| (c, false));
        let walls = world.wall_contacts.states.iter().map(|c| (c, true));
        let mut closing = None;
        let mut followed = None;
        for (c, wall) in balls.chain(walls).filter(|(c, _)| c.overlap > 0.0) {
            self.max_overlap_m = self.max_overlap_m.max(c.overlap);
            let force = if wall {
                world.wall_contact_normal_force(c)
            } else {
                world.contact_normal_force(c)
            };
            self.max_force_n = self.max_force_n.max(force);
            let pair = pair(c.i, c.j, wall);
            if at_start {
                self.excluded.insert(pair);
                continue;
            }
            match &self.first {
                None if closing.is_none() && !self.excluded.contains(&pair) => {
                    closing = Some((pair, *c));
                }
                Some(f) if f.end.is_none() && f.pair == pair => followed = Some(*c),
                _ => {}
            }
        }
        match (&mut self.first, closing, followed) {
            (None, Some((pair, c)), _) => {
                self.first = Some(First {
                    pair,
                    start_s: world.time,
                    approach_m_s: closing_speed(world, pair, toward_j(pair, &c)),
                    normal: toward_j(pair, &c),
                    end: None,
                });
            }
            (Some(f), _, Some(c)) if f.end.is_none() => f.normal = toward_j(f.pair, &c),
            (Some(f), _, None) if f.end.is_none() => {
                f.end = Some((world.time, -closing_speed(world, f.pair, f.normal)));
            }
            _ => {}
        }
    }

    /// What the run's contacts did, the bodies named as in the outputs (particle ids, wall
    /// names).
    pub fn finish<L: ContactLaw>(&self, world: &World<L>) -> Impact {
        let first_contact = self.first.map(|f| {
            let ids = &world.particles.id;
            let (particles, wall) = match f.pair.wall {
                true => (
                    vec![ids[f.pair.i as usize]],
                    Some(world.walls()[f.pair.j as usize].name.clone()),
                ),
                false => (vec![ids[f.pair.i as usize], ids[f.pair.j as usize]], None),
            };
            FirstContact {
                particles,
                wall,
                start_time_s: f.start_s,
                contact_duration_s: f.end.map(|(t, _)| t - f.start_s),
                impact_speed_m_s: f.approach_m_s,
                rebound_speed_m_s: f.end.map(|(_, v)| v),
                restitution_coefficient: f
                    .end
                    .filter(|&(_, v)| v > 0.0 && f.approach_m_s > 0.0)
                    .map(|(_, v)| v / f.approach_m_s),
            }
        });
        Impact {
            max_overlap_m: self.max_overlap_m,
            max_contact_force_n: self.max_force_n,
            first_contact,
        }
    }
}

/// The pair of bodies `i` and `j` (a wall if `wall`), ball pairs in index order.
fn pair(i: u32, j: u32, wall: bool) -> Pair {
    match wall {
        true => Pair { i, j, wall },
        false => Pair {
            i: i.min(j),
            j: i.max(j),
            wall,
        },
    }
}

/// The normal of contact `c` of `pair`, from its body `i` to its body `j`.
fn toward_j(pair: Pair, c: &ContactState) -> Vec3 {
    if c.i == pair.i { c.normal } else { -c.normal }
}

/// The speed at which the bodies of `pair` approach along `normal` (from ball `i` to the
/// other body), m/s; negative when they separate.
fn closing_speed<L: ContactLaw>(world: &World<L>, pair: Pair, normal: Vec3) -> f64 {
    let v = &world.particles.vel;
    let other = match pair.wall {
        true => world.walls()[pair.j as usize].surface_velocity(normal),
        false => v[pair.j as usize],
    };
    (v[pair.i as usize] - other).dot(&normal)
}

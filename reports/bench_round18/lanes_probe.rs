//! A probe of lever 1 (the contact law in SIMD lanes across contacts), outside the engine.
//! It runs one linear contact law (PFC 4.0: normal force from the overlap, incremental shear
//! force rotated with the contact plane, Coulomb slip; no dashpot, no bonds) over the
//! candidate pairs of a real packing, in two layouts:
//! - `scalar`: contact records as structs (as the engine stores them), one slot at a time,
//!   slots that carry no force skipped;
//! - `lanes`: contact records as separate arrays (one per component), eight slots at a time
//!   in eight lanes (AVX-512), the particles gathered by index, slots without force masked.
//! Both evaluate the same generic formulas, so every lane performs the IEEE-754 operations of
//! the scalar path in the same order: the probe checks that the forces, moments and contact
//! states agree to the bit, and prints ns per slot of each.
//!
//! Build and run (no dependencies):
//!   rustc --edition 2021 -C opt-level=3 -C debuginfo=0 lanes_probe.rs -o /tmp/lanes_probe
//!   /tmp/lanes_probe PACKING [STEPS] [ROUNDS]
//! PACKING is a triax packing file (`x_m y_m z_m r_m` per line, `#` comments), for example
//! the one `triax bench --scene sand --particles 15000` writes to target/bench_packings.

use std::ops::{Add, Div, Mul, Neg, Sub};
use std::time::Instant;

/// What the law needs of a number: f64 (one slot) or F64x8 (eight slots).
trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    type Mask: Copy;
    fn splat(x: f64) -> Self;
    fn sqrt(self) -> Self;
    fn max(self, o: Self) -> Self;
    fn gt(self, o: Self) -> Self::Mask;
    fn le(self, o: Self) -> Self::Mask;
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        if self > o {
            self
        } else {
            o
        }
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn le(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
}

const W: usize = 8;

#[derive(Clone, Copy)]
#[repr(align(64))]
struct F64x8([f64; W]);

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for F64x8 {
            type Output = F64x8;
            #[inline(always)]
            fn $f(self, o: F64x8) -> F64x8 {
                let mut r = [0.0; W];
                for l in 0..W {
                    r[l] = self.0[l] $op o.0[l];
                }
                F64x8(r)
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl Neg for F64x8 {
    type Output = F64x8;
    #[inline(always)]
    fn neg(self) -> F64x8 {
        let mut r = [0.0; W];
        for l in 0..W {
            r[l] = -self.0[l];
        }
        F64x8(r)
    }
}

impl Real for F64x8 {
    type Mask = [bool; W];
    #[inline(always)]
    fn splat(x: f64) -> Self {
        F64x8([x; W])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let mut r = [0.0; W];
        for l in 0..W {
            r[l] = self.0[l].sqrt();
        }
        F64x8(r)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        let mut r = [0.0; W];
        for l in 0..W {
            r[l] = if self.0[l] > o.0[l] {
                self.0[l]
            } else {
                o.0[l]
            };
        }
        F64x8(r)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> [bool; W] {
        let mut r = [false; W];
        for l in 0..W {
            r[l] = self.0[l] > o.0[l];
        }
        r
    }
    #[inline(always)]
    fn le(self, o: Self) -> [bool; W] {
        let mut r = [false; W];
        for l in 0..W {
            r[l] = self.0[l] <= o.0[l];
        }
        r
    }
    #[inline(always)]
    fn select(m: [bool; W], a: Self, b: Self) -> Self {
        let mut r = [0.0; W];
        for l in 0..W {
            r[l] = if m[l] { a.0[l] } else { b.0[l] };
        }
        F64x8(r)
    }
}

#[derive(Clone, Copy)]
struct V<T>([T; 3]);

impl<T: Real> V<T> {
    #[inline(always)]
    fn dot(self, o: Self) -> T {
        self.0[0] * o.0[0] + self.0[1] * o.0[1] + self.0[2] * o.0[2]
    }
    #[inline(always)]
    fn cross(self, o: Self) -> Self {
        let (a, b) = (self.0, o.0);
        V([
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ])
    }
    #[inline(always)]
    fn scale(self, s: T) -> Self {
        V([self.0[0] * s, self.0[1] * s, self.0[2] * s])
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        V([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
    #[inline(always)]
    fn select(m: T::Mask, a: Self, b: Self) -> Self {
        V([
            T::select(m, a.0[0], b.0[0]),
            T::select(m, a.0[1], b.0[1]),
            T::select(m, a.0[2], b.0[2]),
        ])
    }
}

/// The inputs of one slot (or eight) and what the law makes of them.
struct Slot<T: Real> {
    pa: V<T>,
    pb: V<T>,
    va: V<T>,
    vb: V<T>,
    wa: V<T>,
    wb: V<T>,
    ra: T,
    rb: T,
    normal: V<T>,
    shear: V<T>,
}

struct Out<T: Real> {
    force: V<T>,
    torque_a: V<T>,
    torque_b: V<T>,
    normal: V<T>,
    shear: V<T>,
    overlap: T,
}

const KN: f64 = 1.0e5;
const KS: f64 = 1.0e5;
const MU: f64 = 0.5;

#[inline(always)]
fn law<T: Real>(s: &Slot<T>, dt: f64) -> Out<T> {
    let zero = T::splat(0.0);
    let d = s.pb.sub(s.pa);
    let dist = d.dot(d).sqrt();
    let reach = s.ra + s.rb;
    let n = d.div_by(dist);
    let overlap = reach - dist;
    let arm_a = n.scale(s.ra - T::splat(0.5) * overlap);
    let arm_b = arm_a.sub(d);
    let rel = s.vb.add(s.wb.cross(arm_b)).sub(s.va.add(s.wa.cross(arm_a)));
    let twist = T::splat(0.5) * s.wa.add(s.wb).dot(n);
    // Frame rotation from the old normal (Rodrigues), then the Cayley turn about n.
    let c = s.normal.cross(n);
    let sdot = s.normal.dot(n);
    let t = T::splat(0.5) * (twist * T::splat(dt));
    let inv = T::splat(1.0) / (T::splat(1.0) + t * t);
    let inv_1ps = T::splat(1.0) / (T::splat(1.0) + sdot);
    let cos = (T::splat(1.0) - t * t) * inv;
    let sin = T::splat(2.0) * t * inv;
    let f = s.shear;
    let g = f
        .scale(sdot)
        .add(c.cross(f))
        .add(c.scale(c.dot(f) * inv_1ps));
    let fs_old = g.scale(cos).add(n.cross(g).scale(sin));
    let vn = rel.dot(n);
    let vs = rel.sub(n.scale(vn));
    let fn_el = T::splat(KN) * overlap;
    let trial = fs_old.sub(vs.scale(T::splat(KS * dt)));
    let f_max = T::splat(MU) * fn_el.max(zero);
    let mag2 = trial.dot(trial);
    let slips = mag2.gt(f_max * f_max);
    let fs = V::select(slips, trial.scale(f_max / mag2.sqrt()), trial);
    let apart = overlap.le(zero);
    let fs = V::select(apart, V([zero; 3]), fs);
    let fn_el = T::select(apart, zero, fn_el);
    let force = n.scale(fn_el).add(fs);
    Out {
        force,
        torque_a: arm_a.cross(V([-force.0[0], -force.0[1], -force.0[2]])),
        torque_b: arm_b.cross(force),
        normal: n,
        shear: fs,
        overlap,
    }
}

impl<T: Real> V<T> {
    #[inline(always)]
    fn div_by(self, s: T) -> Self {
        V([self.0[0] / s, self.0[1] / s, self.0[2] / s])
    }
}

/// Whether a slot carries force: touching at the last update or now.
#[inline(always)]
fn touching(pa: [f64; 3], pb: [f64; 3], ra: f64, rb: f64, overlap: f64) -> bool {
    let d = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]];
    let reach = ra + rb;
    overlap > 0.0 || d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < reach * reach
}

struct Particles {
    pos: Vec<[f64; 3]>,
    vel: Vec<[f64; 3]>,
    spin: Vec<[f64; 3]>,
    radius: Vec<f64>,
}

/// A contact record as the engine stores it (one struct per slot).
#[derive(Clone, Copy, PartialEq, Debug)]
struct State {
    i: u32,
    j: u32,
    normal: [f64; 3],
    shear: [f64; 3],
    overlap: f64,
}

#[derive(Clone, Copy, PartialEq, Debug, Default)]
struct Rec {
    force: [f64; 3],
    torque: [f64; 3],
}

/// The same records, one array per component.
#[derive(Clone, PartialEq, Debug)]
struct Soa {
    i: Vec<u32>,
    j: Vec<u32>,
    normal: [Vec<f64>; 3],
    shear: [Vec<f64>; 3],
    overlap: Vec<f64>,
    force: [Vec<f64>; 3],
    torque: [Vec<f64>; 3],
}

#[inline(always)]
fn sub_assign(a: &mut [f64; 3], b: [f64; 3]) {
    for k in 0..3 {
        a[k] = a[k] - b[k];
    }
}

#[inline(always)]
fn add_assign(a: &mut [f64; 3], b: [f64; 3]) {
    for k in 0..3 {
        a[k] = a[k] + b[k];
    }
}

/// One pass over the slots as structs, one at a time; A's share summed in slot order.
fn scalar_pass(
    p: &Particles,
    st: &mut [State],
    rec: &mut [Rec],
    sums: &mut [[[f64; 3]; 2]],
    dt: f64,
) {
    for (s, r) in st.iter_mut().zip(rec.iter_mut()) {
        let (i, j) = (s.i as usize, s.j as usize);
        if !touching(p.pos[i], p.pos[j], p.radius[i], p.radius[j], s.overlap) {
            continue;
        }
        let slot = Slot {
            pa: V(p.pos[i]),
            pb: V(p.pos[j]),
            va: V(p.vel[i]),
            vb: V(p.vel[j]),
            wa: V(p.spin[i]),
            wb: V(p.spin[j]),
            ra: p.radius[i],
            rb: p.radius[j],
            normal: V(s.normal),
            shear: V(s.shear),
        };
        let o = law(&slot, dt);
        s.normal = o.normal.0;
        s.shear = o.shear.0;
        s.overlap = o.overlap;
        *r = Rec {
            force: o.force.0,
            torque: o.torque_b.0,
        };
        sub_assign(&mut sums[i][0], o.force.0);
        add_assign(&mut sums[i][1], o.torque_a.0);
    }
}

/// Slots per batch of the lanes pass: their touching test first, then the law over the
/// slots that carry force, eight at a time.
const BATCH: usize = 64;

#[inline(always)]
fn gather(src: &[[f64; 3]], idx: &[usize; W]) -> V<F64x8> {
    let mut r = [[0.0; W]; 3];
    for l in 0..W {
        let v = src[idx[l]];
        for k in 0..3 {
            r[k][l] = v[k];
        }
    }
    V([F64x8(r[0]), F64x8(r[1]), F64x8(r[2])])
}

#[inline(always)]
fn gather1(src: &[f64], idx: &[usize; W]) -> F64x8 {
    let mut r = [0.0; W];
    for l in 0..W {
        r[l] = src[idx[l]];
    }
    F64x8(r)
}

#[inline(always)]
fn gather3(src: &[Vec<f64>; 3], idx: &[usize; W]) -> V<F64x8> {
    V([
        gather1(&src[0], idx),
        gather1(&src[1], idx),
        gather1(&src[2], idx),
    ])
}

/// The inputs of the slots `slot` (particles `ia`, `ja`), one per lane.
#[inline(always)]
fn gather_slots(
    p: &Particles,
    s: &Soa,
    ia: &[usize; W],
    ja: &[usize; W],
    slot: &[usize; W],
) -> Slot<F64x8> {
    Slot {
        pa: gather(&p.pos, ia),
        pb: gather(&p.pos, ja),
        va: gather(&p.vel, ia),
        vb: gather(&p.vel, ja),
        wa: gather(&p.spin, ia),
        wb: gather(&p.spin, ja),
        ra: gather1(&p.radius, ia),
        rb: gather1(&p.radius, ja),
        normal: gather3(&s.normal, slot),
        shear: gather3(&s.shear, slot),
    }
}

/// Stores lane `l` of the outcome `o` into slot `k`'s records.
#[inline(always)]
fn store(s: &mut Soa, o: &Out<F64x8>, k: usize, l: usize) {
    for c in 0..3 {
        s.normal[c][k] = o.normal.0[c].0[l];
        s.shear[c][k] = o.shear.0[c].0[l];
        s.force[c][k] = o.force.0[c].0[l];
        s.torque[c][k] = o.torque_b.0[c].0[l];
    }
    s.overlap[k] = o.overlap.0[l];
}

/// Adds lane `l`'s share of A to A's sums (force, moment).
#[inline(always)]
fn add_to_a(sums: &mut [[f64; 3]; 2], o: &Out<F64x8>, l: usize) {
    let f = [o.force.0[0].0[l], o.force.0[1].0[l], o.force.0[2].0[l]];
    let t = [
        o.torque_a.0[0].0[l],
        o.torque_a.0[1].0[l],
        o.torque_a.0[2].0[l],
    ];
    sub_assign(&mut sums[0], f);
    add_assign(&mut sums[1], t);
}

#[inline(always)]
fn lanes_pass_body(p: &Particles, s: &mut Soa, sums: &mut [[[f64; 3]; 2]], dt: f64) {
    let m = s.i.len();
    let mut live = [0usize; BATCH + W];
    for base in (0..m).step_by(BATCH) {
        let end = (base + BATCH).min(m);
        let mut count = 0;
        for k in base..end {
            let (i, j) = (s.i[k] as usize, s.j[k] as usize);
            live[count] = k;
            count += usize::from(touching(
                p.pos[i],
                p.pos[j],
                p.radius[i],
                p.radius[j],
                s.overlap[k],
            ));
        }
        for g in (0..count).step_by(W) {
            let lanes = (count - g).min(W);
            // Lanes past the live slots repeat the last one; their results are not stored.
            let (mut slot, mut ia, mut ja) = ([0usize; W], [0usize; W], [0usize; W]);
            for l in 0..W {
                slot[l] = live[g + l.min(lanes - 1)];
                ia[l] = s.i[slot[l]] as usize;
                ja[l] = s.j[slot[l]] as usize;
            }
            let input = gather_slots(p, s, &ia, &ja, &slot);
            let o = law(&input, dt);
            for l in 0..lanes {
                store(s, &o, slot[l], l);
                add_to_a(&mut sums[ia[l]], &o, l);
            }
        }
    }
}

/// `$body` compiled for AVX-512 (`$wide`) and for AVX2 (`$narrow`).
macro_rules! compiled_for {
    ($body:ident, $wide:ident, $narrow:ident) => {
        #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
        unsafe fn $wide(p: &Particles, s: &mut Soa, sums: &mut [[[f64; 3]; 2]], dt: f64) {
            $body(p, s, sums, dt)
        }

        #[target_feature(enable = "avx2")]
        unsafe fn $narrow(p: &Particles, s: &mut Soa, sums: &mut [[[f64; 3]; 2]], dt: f64) {
            $body(p, s, sums, dt)
        }
    };
}
compiled_for!(lanes_pass_body, lanes_pass_avx512, lanes_pass_avx2);
compiled_for!(dense_pass_body, dense_pass_avx512, dense_pass_avx2);

fn lanes_pass_sse2(p: &Particles, s: &mut Soa, sums: &mut [[[f64; 3]; 2]], dt: f64) {
    lanes_pass_body(p, s, sums, dt)
}

/// The law over eight consecutive slots at a time, contact records loaded and stored as
/// vectors; lanes whose slot carries no force keep their record.
#[inline(always)]
fn dense_pass_body(p: &Particles, s: &mut Soa, sums: &mut [[[f64; 3]; 2]], dt: f64) {
    let m = s.i.len();
    for base in (0..m).step_by(W) {
        let lanes = (m - base).min(W);
        let (mut slot, mut ia, mut ja) = ([0usize; W], [0usize; W], [0usize; W]);
        let mut live = [false; W];
        for l in 0..W {
            slot[l] = base + l.min(lanes - 1);
            ia[l] = s.i[slot[l]] as usize;
            ja[l] = s.j[slot[l]] as usize;
        }
        let mut any = false;
        for l in 0..lanes {
            let (i, j) = (ia[l], ja[l]);
            live[l] = touching(
                p.pos[i],
                p.pos[j],
                p.radius[i],
                p.radius[j],
                s.overlap[slot[l]],
            );
            any |= live[l];
        }
        if !any {
            continue;
        }
        let input = gather_slots(p, s, &ia, &ja, &slot);
        let o = law(&input, dt);
        if lanes == W {
            let keep = |dst: &mut [f64], new: F64x8| {
                let old = &mut dst[base..base + W];
                for l in 0..W {
                    old[l] = if live[l] { new.0[l] } else { old[l] };
                }
            };
            for c in 0..3 {
                keep(&mut s.normal[c], o.normal.0[c]);
                keep(&mut s.shear[c], o.shear.0[c]);
                keep(&mut s.force[c], o.force.0[c]);
                keep(&mut s.torque[c], o.torque_b.0[c]);
            }
            keep(&mut s.overlap, o.overlap);
        } else {
            for l in (0..lanes).filter(|&l| live[l]) {
                store(s, &o, slot[l], l);
            }
        }
        for l in (0..lanes).filter(|&l| live[l]) {
            add_to_a(&mut sums[ia[l]], &o, l);
        }
    }
}

/// Deterministic numbers in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

fn read_packing(path: &str) -> (Vec<[f64; 3]>, Vec<f64>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let (mut pos, mut radius) = (Vec::new(), Vec::new());
    for (n, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|x| {
                x.parse()
                    .unwrap_or_else(|_| panic!("{path}:{}: not a number: {x}", n + 1))
            })
            .collect();
        assert!(v.len() == 4, "{path}:{}: want x y z r", n + 1);
        pos.push([v[0], v[1], v[2]]);
        radius.push(v[3]);
    }
    (pos, radius)
}

/// Particles renumbered in cell order (x fastest) and the candidate pairs (i < j, gap below
/// `skin`), sorted, as the engine lists them.
fn build(
    pos: Vec<[f64; 3]>,
    radius: Vec<f64>,
    skin: f64,
) -> (Vec<[f64; 3]>, Vec<f64>, Vec<(u32, u32)>) {
    let n = pos.len();
    let r_max = radius.iter().cloned().fold(0.0, f64::max);
    let h = 2.0 * r_max + skin;
    let lo = [0, 1, 2].map(|k| pos.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min));
    let dims = [0, 1, 2].map(|k| {
        ((pos.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max) - lo[k]) / h) as i64 + 1
    });
    let cell =
        |p: &[f64; 3]| [0, 1, 2].map(|k| (((p[k] - lo[k]) / h) as i64).clamp(0, dims[k] - 1));
    let index = |c: [i64; 3]| ((c[2] * dims[1] + c[1]) * dims[0] + c[0]) as usize;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&q| index(cell(&pos[q])));
    let pos: Vec<_> = order.iter().map(|&q| pos[q]).collect();
    let radius: Vec<_> = order.iter().map(|&q| radius[q]).collect();
    let ncell = (dims[0] * dims[1] * dims[2]) as usize;
    let mut members = vec![Vec::new(); ncell];
    for q in 0..n {
        members[index(cell(&pos[q]))].push(q);
    }
    let mut pairs = Vec::new();
    for i in 0..n {
        let c = cell(&pos[i]);
        let mut mine = Vec::new();
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let nc = [c[0] + dx, c[1] + dy, c[2] + dz];
                    if (0..3).any(|k| nc[k] < 0 || nc[k] >= dims[k]) {
                        continue;
                    }
                    for &j in &members[index(nc)] {
                        let d = [0, 1, 2].map(|k| pos[j][k] - pos[i][k]);
                        let reach = radius[i] + radius[j] + skin;
                        if j > i && d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < reach * reach {
                            mine.push(j as u32);
                        }
                    }
                }
            }
        }
        mine.sort_unstable();
        pairs.extend(mine.into_iter().map(|j| (i as u32, j)));
    }
    (pos, radius, pairs)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .expect("usage: lanes_probe PACKING [STEPS] [ROUNDS]");
    let steps: usize = args.get(2).map_or(200, |s| s.parse().expect("STEPS"));
    let rounds: usize = args.get(3).map_or(5, |s| s.parse().expect("ROUNDS"));
    let (pos, radius) = read_packing(path);
    let r_min = radius.iter().cloned().fold(f64::INFINITY, f64::min);
    let (pos, radius, pairs) = build(pos, radius, 0.2 * r_min);
    let n = pos.len();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let vel: Vec<[f64; 3]> = (0..n)
        .map(|_| [0, 1, 2].map(|_| 1e-3 * rng.next()))
        .collect();
    let spin: Vec<[f64; 3]> = (0..n)
        .map(|_| [0, 1, 2].map(|_| 1.0 * rng.next()))
        .collect();
    let p = Particles {
        pos,
        vel,
        spin,
        radius,
    };
    let dt = 1e-7;
    let fresh: Vec<State> = pairs
        .iter()
        .map(|&(i, j)| State {
            i,
            j,
            normal: [0.0; 3],
            shear: [0.0; 3],
            overlap: f64::NEG_INFINITY,
        })
        .collect();
    let m = fresh.len();
    let to_soa = |st: &[State]| Soa {
        i: st.iter().map(|s| s.i).collect(),
        j: st.iter().map(|s| s.j).collect(),
        normal: [0, 1, 2].map(|k| st.iter().map(|s| s.normal[k]).collect()),
        shear: [0, 1, 2].map(|k| st.iter().map(|s| s.shear[k]).collect()),
        overlap: st.iter().map(|s| s.overlap).collect(),
        force: [0, 1, 2].map(|_| vec![0.0; st.len()]),
        torque: [0, 1, 2].map(|_| vec![0.0; st.len()]),
    };
    let live = fresh
        .iter()
        .filter(|s| {
            let (i, j) = (s.i as usize, s.j as usize);
            touching(p.pos[i], p.pos[j], p.radius[i], p.radius[j], s.overlap)
        })
        .count();
    println!(
        "{n} balls, {m} slots ({:.2} per ball), {live} carrying force ({:.1} %)",
        m as f64 / n as f64,
        100.0 * live as f64 / m as f64
    );
    let avx512 = is_x86_feature_detected!("avx512f")
        && is_x86_feature_detected!("avx512dq")
        && is_x86_feature_detected!("avx512vl")
        && is_x86_feature_detected!("fma");
    let avx2 = is_x86_feature_detected!("avx2");
    let variants: Vec<&str> = ["scalar", "lanes_sse2"]
        .into_iter()
        .chain(avx2.then_some("lanes_avx2"))
        .chain(avx512.then_some("lanes_avx512"))
        .chain(avx2.then_some("dense_avx2"))
        .chain(avx512.then_some("dense_avx512"))
        .collect();
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); variants.len()];
    let mut reference: Option<(Vec<State>, Vec<Rec>, Vec<[[f64; 3]; 2]>)> = None;
    for _ in 0..rounds {
        for (v, name) in variants.iter().enumerate() {
            let mut st = fresh.clone();
            let mut rec = vec![Rec::default(); m];
            let mut soa = to_soa(&fresh);
            let mut sums = vec![[[0.0; 3]; 2]; n];
            let t0 = Instant::now();
            for _ in 0..steps {
                for s in sums.iter_mut() {
                    *s = [[0.0; 3]; 2];
                }
                match *name {
                    "scalar" => scalar_pass(&p, &mut st, &mut rec, &mut sums, dt),
                    "lanes_sse2" => lanes_pass_sse2(&p, &mut soa, &mut sums, dt),
                    // Safety: the CPU has the features (checked above).
                    "lanes_avx2" => unsafe { lanes_pass_avx2(&p, &mut soa, &mut sums, dt) },
                    "lanes_avx512" => unsafe { lanes_pass_avx512(&p, &mut soa, &mut sums, dt) },
                    "dense_avx2" => unsafe { dense_pass_avx2(&p, &mut soa, &mut sums, dt) },
                    _ => unsafe { dense_pass_avx512(&p, &mut soa, &mut sums, dt) },
                }
            }
            times[v].push(t0.elapsed().as_secs_f64() * 1e9 / (steps * m) as f64);
            if *name != "scalar" {
                for (k, s) in st.iter_mut().enumerate() {
                    s.normal = [0, 1, 2].map(|c| soa.normal[c][k]);
                    s.shear = [0, 1, 2].map(|c| soa.shear[c][k]);
                    s.overlap = soa.overlap[k];
                    rec[k] = Rec {
                        force: [0, 1, 2].map(|c| soa.force[c][k]),
                        torque: [0, 1, 2].map(|c| soa.torque[c][k]),
                    };
                }
            }
            let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            let flat = |st: &[State], rec: &[Rec], sums: &[[[f64; 3]; 2]]| {
                let mut all = Vec::new();
                for s in st {
                    all.extend(s.normal);
                    all.extend(s.shear);
                    all.push(s.overlap);
                }
                for r in rec {
                    all.extend(r.force);
                    all.extend(r.torque);
                }
                for s in sums {
                    all.extend(s[0]);
                    all.extend(s[1]);
                }
                bits(&all)
            };
            match &reference {
                None => reference = Some((st, rec, sums)),
                Some((a, b, c)) => assert!(
                    flat(a, b, c) == flat(&st, &rec, &sums),
                    "{name}: results differ from the scalar pass"
                ),
            }
        }
    }
    let base = median(times[0].clone());
    let fastest = |v: &[f64]| v.iter().cloned().fold(f64::INFINITY, f64::min);
    let base_min = fastest(&times[0]);
    println!("{steps} passes, {rounds} rounds (ns per slot; the results agree to the bit):");
    println!(
        "  variant        median  fastest  per live slot (median)  scalar/this (median, fastest)"
    );
    for (v, name) in variants.iter().enumerate() {
        let (t, f) = (median(times[v].clone()), fastest(&times[v]));
        println!(
            "  {name:13} {t:7.3} {f:8.3} {:12.3} {:17.3} {:7.3}",
            t * m as f64 / live as f64,
            base / t,
            base_min / f
        );
    }
}

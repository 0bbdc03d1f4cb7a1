//! The lane numbers: four f64 ([`X4`]), four 3-vectors ([`V4`]) and four masks ([`M4`]),
//! with element-wise loops over the lane index that compile to one vector instruction each
//! inside a function with AVX2 enabled. The operations are IEEE-754's and nalgebra's, in
//! nalgebra's order.
#![allow(clippy::needless_range_loop)]

use super::WIDTH;
use crate::dem::math::Vec3;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Four f64, one per lane.
#[derive(Clone, Copy, Default)]
#[repr(align(32))]
pub(super) struct X4(pub(super) [f64; WIDTH]);

/// Four lane masks.
pub(super) type M4 = [bool; WIDTH];

macro_rules! lane_op {
    ($trait:ident, $f:ident, $op:tt) => {
        impl $trait for X4 {
            type Output = X4;
            #[inline(always)]
            fn $f(self, o: X4) -> X4 {
                let mut r = [0.0; WIDTH];
                for l in 0..WIDTH {
                    r[l] = self.0[l] $op o.0[l];
                }
                X4(r)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl X4 {
    #[inline(always)]
    pub(super) fn splat(x: f64) -> X4 {
        X4([x; WIDTH])
    }

    /// `src[k]` for the four lanes' `k`.
    #[inline(always)]
    pub(super) fn gather(src: &[f64], k: [usize; WIDTH]) -> X4 {
        let mut r = [0.0; WIDTH];
        for l in 0..WIDTH {
            r[l] = src[k[l]];
        }
        X4(r)
    }

    #[inline(always)]
    pub(super) fn sqrt(self) -> X4 {
        let mut r = [0.0; WIDTH];
        for l in 0..WIDTH {
            r[l] = self.0[l].sqrt();
        }
        X4(r)
    }

    /// `f64::abs` per lane.
    #[inline(always)]
    pub(super) fn abs(self) -> X4 {
        let mut r = [0.0; WIDTH];
        for l in 0..WIDTH {
            r[l] = self.0[l].abs();
        }
        X4(r)
    }

    /// `f64::max` per lane.
    #[inline(always)]
    pub(super) fn max(self, o: X4) -> X4 {
        let mut r = [0.0; WIDTH];
        for l in 0..WIDTH {
            r[l] = self.0[l].max(o.0[l]);
        }
        X4(r)
    }

    #[inline(always)]
    pub(super) fn gt(self, o: X4) -> M4 {
        let mut r = [false; WIDTH];
        for l in 0..WIDTH {
            r[l] = self.0[l] > o.0[l];
        }
        r
    }

    #[inline(always)]
    pub(super) fn ge(self, o: X4) -> M4 {
        let mut r = [false; WIDTH];
        for l in 0..WIDTH {
            r[l] = self.0[l] >= o.0[l];
        }
        r
    }

    #[inline(always)]
    pub(super) fn le(self, o: X4) -> M4 {
        let mut r = [false; WIDTH];
        for l in 0..WIDTH {
            r[l] = self.0[l] <= o.0[l];
        }
        r
    }

    #[inline(always)]
    pub(super) fn select(m: M4, a: X4, b: X4) -> X4 {
        let mut r = [0.0; WIDTH];
        for l in 0..WIDTH {
            r[l] = if m[l] { a.0[l] } else { b.0[l] };
        }
        X4(r)
    }
}

/// Lane by lane, `a || b`.
#[inline(always)]
pub(super) fn either(a: M4, b: M4) -> M4 {
    let mut r = [false; WIDTH];
    for l in 0..WIDTH {
        r[l] = a[l] || b[l];
    }
    r
}

/// Four 3-vectors, one per lane; the operations are nalgebra's, in its order.
#[derive(Clone, Copy, Default)]
pub(super) struct V4 {
    pub(super) x: X4,
    pub(super) y: X4,
    pub(super) z: X4,
}

impl V4 {
    #[inline(always)]
    pub(super) fn splat(v: Vec3) -> V4 {
        V4 {
            x: X4::splat(v.x),
            y: X4::splat(v.y),
            z: X4::splat(v.z),
        }
    }

    /// `src[k]` for the four lanes' `k`.
    #[inline(always)]
    pub(super) fn gather(src: &[Vec3], k: [usize; WIDTH]) -> V4 {
        V4::gather_with(src, k, |v| *v)
    }

    /// `f(&src[k])` for the four lanes' `k`.
    #[inline(always)]
    pub(super) fn gather_with<T>(src: &[T], k: [usize; WIDTH], f: impl Fn(&T) -> Vec3) -> V4 {
        let mut r = [[0.0; WIDTH]; 3];
        for l in 0..WIDTH {
            let v = f(&src[k[l]]);
            (r[0][l], r[1][l], r[2][l]) = (v.x, v.y, v.z);
        }
        V4 {
            x: X4(r[0]),
            y: X4(r[1]),
            z: X4(r[2]),
        }
    }

    /// Sets lane `l` to `v`.
    #[inline(always)]
    pub(super) fn set(&mut self, l: usize, v: Vec3) {
        (self.x.0[l], self.y.0[l], self.z.0[l]) = (v.x, v.y, v.z);
    }

    #[inline(always)]
    pub(super) fn get(&self, l: usize) -> Vec3 {
        Vec3::new(self.x.0[l], self.y.0[l], self.z.0[l])
    }

    /// nalgebra's dot product of 3-vectors: `(x x' + y y') + z z'`.
    #[inline(always)]
    pub(super) fn dot(self, o: V4) -> X4 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    #[inline(always)]
    pub(super) fn cross(self, o: V4) -> V4 {
        V4 {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }

    #[inline(always)]
    pub(super) fn select(m: M4, a: V4, b: V4) -> V4 {
        V4 {
            x: X4::select(m, a.x, b.x),
            y: X4::select(m, a.y, b.y),
            z: X4::select(m, a.z, b.z),
        }
    }
}

macro_rules! vector_op {
    ($trait:ident, $f:ident, $op:tt) => {
        impl $trait for V4 {
            type Output = V4;
            #[inline(always)]
            fn $f(self, o: V4) -> V4 {
                V4 { x: self.x $op o.x, y: self.y $op o.y, z: self.z $op o.z }
            }
        }
    };
}
vector_op!(Add, add, +);
vector_op!(Sub, sub, -);

macro_rules! scalar_op {
    ($trait:ident, $f:ident, $op:tt) => {
        impl $trait<X4> for V4 {
            type Output = V4;
            #[inline(always)]
            fn $f(self, s: X4) -> V4 {
                V4 { x: self.x $op s, y: self.y $op s, z: self.z $op s }
            }
        }
    };
}
scalar_op!(Mul, mul, *);
scalar_op!(Div, div, /);

impl Neg for X4 {
    type Output = X4;
    #[inline(always)]
    fn neg(self) -> X4 {
        let mut r = [0.0; WIDTH];
        for l in 0..WIDTH {
            r[l] = -self.0[l];
        }
        X4(r)
    }
}

impl Neg for V4 {
    type Output = V4;
    #[inline(always)]
    fn neg(self) -> V4 {
        V4 {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

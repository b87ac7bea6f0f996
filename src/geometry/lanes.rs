//! `L` f64 values side by side, for the annealing's proposals evaluated together: each
//! operation is the scalar one lane by lane (the same IEEE result, so a walk does not
//! depend on how many proposals it evaluates at a time), laid out so the compiler can
//! use vector instructions.

use std::ops::{Add, Mul, Neg, Sub};

#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(align(16))]
pub struct Lanes<const L: usize>(pub [f64; L]);

impl<const L: usize> Lanes<L> {
    #[inline(always)]
    pub fn splat(x: f64) -> Self {
        Lanes([x; L])
    }

    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Lanes(std::array::from_fn(f))
    }

    #[inline(always)]
    pub fn max(self, x: f64) -> Self {
        Lanes(self.0.map(|v| v.max(x)))
    }
}

macro_rules! lane_op {
    ($trait:ident, $method:ident, $op:tt, $assign:tt) => {
        impl<const L: usize> $trait for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: Self) -> Self {
                let mut out = self.0;
                for (o, b) in out.iter_mut().zip(other.0) {
                    *o $assign b;
                }
                Lanes(out)
            }
        }

        impl<const L: usize> $trait<f64> for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: f64) -> Self {
                self $op Lanes::splat(other)
            }
        }

        impl<const L: usize> $trait<Lanes<L>> for f64 {
            type Output = Lanes<L>;
            #[inline(always)]
            fn $method(self, other: Lanes<L>) -> Lanes<L> {
                Lanes::splat(self) $op other
            }
        }
    };
}

lane_op!(Add, add, +, +=);
lane_op!(Sub, sub, -, -=);
lane_op!(Mul, mul, *, *=);

impl<const L: usize> Neg for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Lanes(self.0.map(|v| -v))
    }
}

/// A 3x3 matrix of lanes, by rows.
pub type Rows<const L: usize> = [[Lanes<L>; 3]; 3];

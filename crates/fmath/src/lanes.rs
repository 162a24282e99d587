//! [`Lanes<K>`]: `2 K` numbers held as `K` two-lane vectors (`wide::f64x2`: one SSE2
//! register on x86-64, one NEON register on aarch64, a plain pair elsewhere), each operation
//! applied to every vector in turn.
//!
//! Why `K` vectors in lockstep rather than one vector per call: a chain of dependent `sqrt`,
//! `exp` and divisions (a bristle step, about 260 cycles) keeps an out-of-order core busy
//! only if several independent chains are interleaved finely in the instruction stream; a
//! loop over vectors puts one chain after the other, and the reorder window (a few hundred
//! instructions) does not reach from one to the next. With the `K` vectors of one value next
//! to each other, every stage of the chain issues `K` independent instructions.
//!
//! Every operation is the IEEE 754 operation on each lane (packed `+ - * / sqrt` are
//! correctly rounded like their scalar forms, comparisons and selections are exact), so a
//! computation written once on `Lanes` gives on each lane the bits of the same computation
//! written on `f64` (a NaN result is a NaN in both; its sign and payload, which IEEE 754
//! leaves open, may differ: a compiler may swap the operands of `+` and `*`).

use core::ops::{Add, BitOr, Div, Mul, Neg, Sub};

use wide::f64x2;

use crate::exp::exp_x2;

/// `2 K` `f64` lanes as `K` two-lane vectors (module docs). Masks (the results of the
/// comparisons) are lanes with every bit set (true) or clear (false).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lanes<const K: usize>(pub [f64x2; K]);

impl<const K: usize> Lanes<K> {
    /// Number of lanes, `2 K`.
    pub const WIDTH: usize = 2 * K;

    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        Self([f64x2::splat(v); K])
    }

    /// Lane `i` is `f(i)`.
    #[inline(always)]
    pub fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        let mut out = Self::splat(0.0);
        for (k, v) in out.0.iter_mut().enumerate() {
            *v = f64x2::new([f(2 * k), f(2 * k + 1)]);
        }
        out
    }

    /// Lane `i` (`i < WIDTH`; 0.0 beyond).
    #[inline(always)]
    pub fn lane(&self, i: usize) -> f64 {
        self.0.get(i / 2).map_or(0.0, |v| v.to_array()[i % 2])
    }

    /// Sets lane `i` to `v` (`i < WIDTH`; nothing beyond).
    #[inline(always)]
    pub fn set_lane(&mut self, i: usize, v: f64) {
        if let Some(pair) = self.0.get_mut(i / 2) {
            let mut a = pair.to_array();
            a[i % 2] = v;
            *pair = f64x2::new(a);
        }
    }

    /// Writes the lanes into `out` (as many as fit).
    #[inline(always)]
    pub fn write_to(&self, out: &mut [f64]) {
        for (pair, v) in out.chunks_mut(2).zip(self.0.iter()) {
            for (o, x) in pair.iter_mut().zip(v.to_array()) {
                *o = x;
            }
        }
    }

    // plain loops over the vectors rather than `array::map` / `from_fn`, which the compiler
    // does not always inline for arrays of vectors (a call per operation, the values through
    // memory)
    #[inline(always)]
    fn map(mut self, f: impl Fn(f64x2) -> f64x2) -> Self {
        for v in self.0.iter_mut() {
            *v = f(*v);
        }
        self
    }

    #[inline(always)]
    fn zip(mut self, other: Self, f: impl Fn(f64x2, f64x2) -> f64x2) -> Self {
        for (v, o) in self.0.iter_mut().zip(other.0.iter()) {
            *v = f(*v, *o);
        }
        self
    }

    /// Correctly rounded square root of each lane.
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        self.map(f64x2::sqrt)
    }

    /// `|x|` of each lane (the sign bit cleared).
    #[inline(always)]
    pub fn abs(self) -> Self {
        self.map(f64x2::abs)
    }

    /// `e^x` of each lane, bit-identical to [`crate::exp()`].
    #[inline(always)]
    pub fn exp(self) -> Self {
        self.map(exp_x2)
    }

    /// Mask of `self == other`.
    #[inline(always)]
    pub fn simd_eq(self, other: Self) -> Self {
        self.zip(other, |a, b| a.simd_eq(b))
    }

    /// Mask of `self < other`.
    #[inline(always)]
    pub fn simd_lt(self, other: Self) -> Self {
        self.zip(other, |a, b| a.simd_lt(b))
    }

    /// Mask of `self > other`.
    #[inline(always)]
    pub fn simd_gt(self, other: Self) -> Self {
        self.zip(other, |a, b| a.simd_gt(b))
    }

    /// Mask of the NaN lanes.
    #[inline(always)]
    pub fn is_nan(self) -> Self {
        self.map(f64x2::is_nan)
    }

    /// For a mask `self`: `if_true` where it is set, `if_false` elsewhere (bit selection).
    #[inline(always)]
    pub fn select(self, if_true: Self, mut if_false: Self) -> Self {
        for ((f, t), m) in if_false
            .0
            .iter_mut()
            .zip(if_true.0.iter())
            .zip(self.0.iter())
        {
            *f = m.select(*t, *f);
        }
        if_false
    }

    /// For a mask `self`: bit `i` set where lane `i` is.
    #[inline(always)]
    pub fn to_bitmask(self) -> u64 {
        // one bit per lane in a u64 (callers test bits with `1 << lane`)
        const { assert!(K <= 32, "at most 64 lanes") };
        self.0
            .iter()
            .enumerate()
            .fold(0, |m, (k, v)| m | (u64::from(v.to_bitmask()) << (2 * k)))
    }
}

macro_rules! lane_op {
    ($Op:ident, $op:ident) => {
        impl<const K: usize> $Op for Lanes<K> {
            type Output = Self;
            #[inline(always)]
            fn $op(self, rhs: Self) -> Self {
                self.zip(rhs, |a, b| a.$op(b))
            }
        }
    };
}
lane_op!(Add, add);
lane_op!(Sub, sub);
lane_op!(Mul, mul);
lane_op!(Div, div);
lane_op!(BitOr, bitor);

impl<const K: usize> Neg for Lanes<K> {
    type Output = Self;
    /// The sign bit flipped, as scalar negation.
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|a| -a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_round_trip_and_masks() {
        let x = Lanes::<3>::from_fn(|i| i as f64 - 2.5);
        let mut out = [0.0; 6];
        x.write_to(&mut out);
        assert_eq!(out, [-2.5, -1.5, -0.5, 0.5, 1.5, 2.5]);
        assert_eq!(x.lane(4), 1.5);
        assert_eq!(x.lane(6), 0.0);
        let mut y = x;
        y.set_lane(3, 9.0);
        y.set_lane(6, 9.0);
        y.write_to(&mut out);
        assert_eq!(out, [-2.5, -1.5, -0.5, 9.0, 1.5, 2.5]);
        assert_eq!(x.simd_lt(Lanes::splat(0.0)).to_bitmask(), 0b000111);
        assert_eq!(x.simd_gt(Lanes::splat(1.0)).to_bitmask(), 0b110000);
        assert_eq!(x.abs().simd_eq(Lanes::splat(0.5)).to_bitmask(), 0b001100);
        let sel = x.simd_lt(Lanes::splat(0.0)).select(Lanes::splat(0.0), x);
        sel.write_to(&mut out);
        assert_eq!(out, [0.0, 0.0, 0.0, 0.5, 1.5, 2.5]);
        let nan = Lanes::<1>::from_fn(|i| if i == 0 { f64::NAN } else { 1.0 });
        assert_eq!(nan.is_nan().to_bitmask(), 0b01);
        assert_eq!(
            (-Lanes::<1>::splat(0.0)).lane(1).to_bits(),
            (-0.0f64).to_bits()
        );
    }

    #[test]
    fn arithmetic_is_the_scalar_arithmetic_on_each_lane() {
        let a = Lanes::<2>::from_fn(|i| 0.1 + 0.7 * i as f64);
        let b = Lanes::<2>::from_fn(|i| 3.3 - 1.1 * i as f64);
        let r = ((a + b) * a - b / a).sqrt();
        for i in 0..4 {
            let (x, y) = (a.lane(i), b.lane(i));
            assert_eq!(
                r.lane(i).to_bits(),
                libm::sqrt((x + y) * x - y / x).to_bits()
            );
        }
    }
}

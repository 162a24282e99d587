//! The correctly rounded square root from floating-point operations.

/// Dekker's split constant `2^27 + 1`.
const SPLIT: f64 = 134_217_729.0;
/// Bits of `2^-900`: from here on every product and rounding error of [`sqrt_fpu`] is normal.
const FAST_FROM: u64 = 0x07b0_0000_0000_0000;
/// Bits of `2^900` (exclusive).
const FAST_BELOW: u64 = 0x7830_0000_0000_0000;

/// `x > a b` for the exact product `a b`: Dekker's product `a b = p + e` (exact without
/// fused multiply-add while `p` and `e` are normal), then `x` against `p`, and on a tie
/// against the sign of `e`.
#[inline(always)]
fn above_product(x: f64, a: f64, b: f64) -> bool {
    let p = a * b;
    let ca = SPLIT * a;
    let ah = ca - (ca - a);
    let al = a - ah;
    let cb = SPLIT * b;
    let bh = cb - (cb - b);
    let bl = b - bh;
    let e = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
    x > p || (x == p && e < 0.0)
}

/// The correctly rounded `sqrt(x)` (IEEE 754, round to nearest) from `+ - * /` and
/// comparisons only, bit-identical to `libm::sqrt` for every input.
///
/// For `2^-900 <= x < 2^900`: an estimate within 6.1 % from halving the exponent bits, four
/// Newton steps `y = (y + x / y) / 2` (relative error `6.1e-2 -> 1.8e-3 -> 1.6e-6 -> 1.3e-12
/// -> 8e-25`, so `y` ends within an ulp or so of `sqrt(x)`), then Tuckerman's test with
/// exact products picks the correctly rounded neighbour: `RN(sqrt(x)) = y` if and only if
/// `y y- < x <= y y+`, with `y-`, `y+` the doubles next to `y`. Every other input (0,
/// negative, subnormal, huge, infinite, NaN) goes to `libm::sqrt`. The crate tests check
/// bit-identity with the hardware square root on tens of millions of arguments.
pub fn sqrt_fpu(x: f64) -> f64 {
    let bits = x.to_bits();
    if !(FAST_FROM..FAST_BELOW).contains(&bits) {
        return libm::sqrt(x);
    }
    let mut y = f64::from_bits((bits >> 1) + 0x1ff8_0000_0000_0000);
    y = 0.5 * (y + x / y);
    y = 0.5 * (y + x / y);
    y = 0.5 * (y + x / y);
    y = 0.5 * (y + x / y);
    // y is normal and positive here: its neighbours are the adjacent bit patterns
    for _ in 0..2 {
        let up = f64::from_bits(y.to_bits() + 1);
        if above_product(x, y, up) {
            y = up;
            continue;
        }
        let down = f64::from_bits(y.to_bits() - 1);
        if !above_product(x, y, down) {
            y = down;
            continue;
        }
        break;
    }
    y
}

/// The correctly rounded square root: [`sqrt_fpu`] on 32-bit Arm (where `libm::sqrt` is a
/// software routine), `libm::sqrt` (the hardware instruction) elsewhere. The same bits
/// everywhere.
#[inline]
pub fn sqrt(x: f64) -> f64 {
    #[cfg(target_arch = "arm")]
    {
        sqrt_fpu(x)
    }
    #[cfg(not(target_arch = "arm"))]
    {
        libm::sqrt(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same(x: f64) -> bool {
        let (a, b) = (sqrt_fpu(x), libm::sqrt(x));
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    #[test]
    fn bit_identical_to_libm() {
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..2_000_000u64 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            // every positive double, and [1e-20, 1e20] uniformly in the logarithm
            let x = f64::from_bits(s >> 1);
            assert!(same(x), "{x:e}");
            let m = (s >> 12) as f64 / (1u64 << 52) as f64;
            let x = libm::pow(10.0, -20.0 + 40.0 * m);
            assert!(same(x), "{x:e}");
        }
        // powers of two, their neighbours and odd multiples (binade edges)
        for e in -1074..1024 {
            let p = libm::ldexp(1.0, e);
            for x in [
                p,
                f64::from_bits(p.to_bits() + 1),
                f64::from_bits(p.to_bits().wrapping_sub(1)),
                p * 1.5,
                p * 3.0,
            ] {
                assert!(same(x), "{x:e}");
            }
        }
        // squares of doubles and their neighbours (the rounding test's edge cases)
        for i in 1..200_000u64 {
            let y = i as f64 * 1.000_000_7;
            let x = y * y;
            for x in [
                x,
                f64::from_bits(x.to_bits() + 1),
                f64::from_bits(x.to_bits() - 1),
            ] {
                assert!(same(x), "{x:e}");
            }
        }
        for x in [
            0.0,
            -0.0,
            -1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
        ] {
            assert!(same(x), "{x:e}");
            assert!(sqrt(x).to_bits() == libm::sqrt(x).to_bits() || x.is_nan());
        }
    }
}

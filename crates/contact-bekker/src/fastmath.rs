//! Elementary functions for the stress integrals, evaluated by their
//! textbook series after the classical range reductions, over fixed-size
//! arrays of quadrature nodes at a time: each series is evaluated
//! coefficient by coefficient across all the lanes (Horner's rule per lane,
//! the lanes interleaved), so the compiler vectorises the lanes and the
//! processor overlaps the independent multiply–add chains instead of waiting
//! on one (the C library's calls were 11–40 ns each on this project's
//! machine and dominated the cost of a Wong–Reece evaluation). No tables, no
//! branches inside the loops.
//!
//! Error bounds (truncation of the series; rounding adds a few units in the
//! last place, test `fastmath_agrees_with_the_c_library`, 10⁶ points each,
//! asserts ≤ 1e-13), far below the 1e-4 quadrature tolerance:
//!
//! * `sin`, `cos` on `|x| ≤ π/2` (every contact angle: `θf ≤ π/2`,
//!   `θr < θf`): Taylor series (Abramowitz & Stegun 4.3.65, 4.3.66) to
//!   `x¹⁷` and `x¹⁸`; the alternating series' remainder is below its first
//!   omitted term, `(π/2)¹⁹/19! = 4.3e-14` and `(π/2)²⁰/20! = 3.4e-15`
//!   (absolute).
//! * `exp`: Cody & Waite (1980, *Software Manual for the Elementary
//!   Functions*, ch. 6) reduction `x = k·ln 2 + r`, `|r| ≤ ln 2 / 2`, with
//!   `ln 2` split in two parts, Taylor series of `e^r` (A&S 4.2.1) to `r¹¹`:
//!   the Lagrange remainder relative to `e^r` is at most
//!   `e^(2|r|)|r|¹²/12! ≤ 1.3e-14`; scaling by `2^k` through the exponent
//!   bits; arguments below −708 are taken as −708 (`e^−708 ≈ 3e-308`, zero
//!   for every use here).
//! * `ln`: `x = m·2^e` with `m ∈ [√½, √2)`, `ln m = 2 atanh t`,
//!   `t = (m − 1)/(m + 1)`, `|t| ≤ 0.1716`, by its series (A&S 4.1.27) to
//!   `t¹⁵`: the omitted terms sum to at most `t¹⁶/(17(1 − t²)) = 3.4e-14`
//!   of `atanh t`; arguments below 1e-300 are taken as 1e-300.
//! * `pow(x, n) = e^(n ln x)`: relative error ≈ `|n ln x|·3.4e-14` plus the
//!   exponential's, ≤ 1e-12 for the `|n ln x| ≤ 25` of the stress laws.

const SIN: [f64; 9] = [
    1.0,
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5_040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
    1.0 / 355_687_428_096_000.0,
];
const COS: [f64; 10] = [
    1.0,
    -0.5,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
    -1.0 / 6_402_373_705_728_000.0,
];
const EXP: [f64; 12] = [
    1.0,
    1.0,
    0.5,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5_040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
];
/// `ln 2` in two parts (Cody & Waite): the high part has 32 significant
/// bits, so `k·LN2_HI` is exact for the `|k| ≤ 1100` used here.
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
/// 1.5·2⁵²: adding and subtracting it rounds a double of magnitude < 2⁵¹ to
/// an integer (round half to even).
const ROUND: f64 = 6_755_399_441_055_744.0;
/// The bit pattern of [`ROUND`]; `ROUND + k` has the pattern `ROUND_BITS + k`
/// for `|k| < 2⁵¹`.
const ROUND_BITS: u64 = 0x4338_0000_0000_0000;
/// `2⁵²` and its bit pattern: `from_bits(TWO52_BITS | m) = 2⁵² + m` for an
/// integer `m < 2⁵²`.
const TWO52: f64 = 4_503_599_627_370_496.0;
const TWO52_BITS: u64 = 0x4330_0000_0000_0000;
/// `1/(2k + 1)`, k = 0..=7: the atanh series `Σ t^(2k)/(2k + 1)`.
const ATANH: [f64; 8] = [
    1.0,
    1.0 / 3.0,
    1.0 / 5.0,
    1.0 / 7.0,
    1.0 / 9.0,
    1.0 / 11.0,
    1.0 / 13.0,
    1.0 / 15.0,
];

/// `Σ c[k]·x^k` in every lane, coefficient-outer so the lanes' chains
/// interleave.
#[inline(always)]
fn horner<const L: usize>(x: &[f64; L], c: &[f64]) -> [f64; L] {
    let (last, rest) = c.split_last().unwrap_or((&0.0, &[]));
    let mut p = [*last; L];
    for &k in rest.iter().rev() {
        for (p, x) in p.iter_mut().zip(x) {
            *p = *p * x + k;
        }
    }
    p
}

/// `(sin x, cos x)` lane by lane, for `|x| ≤ π/2`.
#[inline(always)]
pub(crate) fn sin_cos<const L: usize>(x: &[f64; L]) -> ([f64; L], [f64; L]) {
    let x2 = x.map(|x| x * x);
    let mut s = horner(&x2, &SIN);
    for (s, x) in s.iter_mut().zip(x) {
        *s *= x;
    }
    (s, horner(&x2, &COS))
}

/// `e^x` lane by lane, for `x ≤ 700`.
///
/// Only float and 64-bit integer additions, multiplications and shifts (no
/// float–integer conversion instruction, which SSE2 lacks for 64-bit
/// integers), so it vectorises: `k` is read from the low bits of
/// `x·log₂e + 1.5·2⁵²`, whose bit pattern is `ROUND_BITS + k`.
#[inline(always)]
pub(crate) fn exp<const L: usize>(x: &[f64; L]) -> [f64; L] {
    let x = x.map(|x| x.max(-708.0));
    let shifted = x.map(|x| x * std::f64::consts::LOG2_E + ROUND);
    let mut r = [0.0; L];
    for i in 0..L {
        let k = shifted[i] - ROUND;
        r[i] = (x[i] - k * LN2_HI) - k * LN2_LO;
    }
    let mut p = horner(&r, &EXP);
    for (p, s) in p.iter_mut().zip(shifted) {
        // (k + 1023) << 52 is 2^k; the shift drops the bits above the exponent
        *p *= f64::from_bits(s.to_bits().wrapping_sub(ROUND_BITS - 1023) << 52);
    }
    p
}

/// `ln x` lane by lane, for `x > 0` (`x < 1e-300` taken as 1e-300).
///
/// Vectorisable like [`exp`]: the exponent field becomes a float by
/// placing it in the mantissa of `2⁵²` and subtracting `2⁵²`.
#[inline(always)]
pub(crate) fn ln<const L: usize>(x: &[f64; L]) -> [f64; L] {
    let (mut ef, mut t) = ([0.0; L], [0.0; L]);
    for i in 0..L {
        let bits = x[i].max(1e-300).to_bits();
        let e = f64::from_bits(TWO52_BITS | (bits >> 52)) - (TWO52 + 1023.0);
        let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
        let big = m > std::f64::consts::SQRT_2;
        let m = if big { 0.5 * m } else { m };
        ef[i] = if big { e + 1.0 } else { e };
        t[i] = (m - 1.0) / (m + 1.0);
    }
    let t2 = t.map(|t| t * t);
    let a = horner(&t2, &ATANH);
    // ln x = e·ln 2 + 2t(1 + t²/3 + t⁴/5 + … + t¹⁴/15)
    let mut y = [0.0; L];
    for i in 0..L {
        y[i] = ef[i] * LN2_HI + (2.0 * t[i] * a[i] + ef[i] * LN2_LO);
    }
    y
}

/// `x^n = e^(n ln x)` lane by lane for `x > 0`, `0` for `x ≤ 0`.
#[inline(always)]
pub(crate) fn pow<const L: usize>(x: &[f64; L], n: f64) -> [f64; L] {
    let l = ln(x);
    let mut y = exp(&l.map(|l| n * l));
    for (y, x) in y.iter_mut().zip(x) {
        if *x <= 0.0 {
            *y = 0.0;
        }
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the C library (an independent implementation) over the
    /// ranges the model uses, on 10⁶ points each, in blocks of 4 lanes:
    /// within the bounds of the module docs (1e-13).
    #[test]
    fn fastmath_agrees_with_the_c_library() {
        let half_pi = std::f64::consts::FRAC_PI_2;
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        let (mut ws, mut wc, mut we, mut wl, mut wp) =
            (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
        let points = 1_000_000;
        for i in (0..points).step_by(4) {
            let f: [f64; 4] =
                std::array::from_fn(|l| f64::from(i + l as u32) / f64::from(points - 1));
            let x = f.map(|f| half_pi * (2.0 * f - 1.0));
            let (s, c) = sin_cos(&x);
            let y = f.map(|f| -708.0 * f + 700.0 * (1.0 - f));
            let e = exp(&y);
            let z = f.map(|f| 10f64.powf(-300.0 * f + 300.0 * (1.0 - f)));
            let lz = ln(&z);
            let d = f.map(|f| 10f64.powf(-12.0 * f));
            for l in 0..4 {
                // absolute for sin and cos (values ≤ 1, used in O(1) sums)
                ws = ws.max((s[l] - x[l].sin()).abs());
                wc = wc.max((c[l] - x[l].cos()).abs());
                we = we.max(rel(e[l], y[l].exp()));
                // relative to max(|ln z|, 1): absolute near z = 1
                wl = wl.max((lz[l] - z[l].ln()).abs() / z[l].ln().abs().max(1.0));
            }
            for n in [0.11, 0.7, 1.1, 3.6] {
                let p = pow(&d, n);
                for l in 0..4 {
                    // the stress laws' |n ln x| ≤ 25 (module docs): 1e-12
                    wp = wp.max(rel(p[l], d[l].powf(n)));
                }
            }
        }
        assert!(ws < 1e-13 && wc < 1e-13, "sin {ws:e} cos {wc:e}");
        assert!(we < 1e-13, "exp {we:e}");
        assert!(wl < 1e-13, "ln {wl:e}");
        assert!(wp < 1e-12, "pow {wp:e}");
        assert!(exp(&[-1e9])[0] < 1e-307);
        assert_eq!(pow(&[0.0, -1.0], 0.5), [0.0, 0.0]);
    }
}

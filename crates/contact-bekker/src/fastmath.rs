//! Elementary functions for the stress integrals, evaluated by their
//! textbook series after the classical range reductions, over short arrays
//! of quadrature nodes at a time: branch-free polynomial loops that the
//! compiler vectorises and the processor overlaps (the C library's calls
//! were 11–40 ns each on this project's machine and dominated the cost of a
//! Wong–Reece evaluation). Each is accurate to a few units in the last place
//! on the range the model uses (test `fastmath_agrees_with_the_c_library`),
//! far below the 1e-4 quadrature tolerance; no tables.
//!
//! * `sin`, `cos` on `|x| ≤ π/2` (every contact angle: `θf ≤ π/2`,
//!   `θr < θf`): Taylor series (Abramowitz & Stegun 4.3.65, 4.3.66) to
//!   `x¹⁹` and `x²⁰`, truncation error below `(π/2)²¹/21! = 2.6e-16`.
//! * `exp`: Cody & Waite (1980, *Software Manual for the Elementary
//!   Functions*, ch. 6) reduction `x = k·ln 2 + r`, `|r| ≤ ln 2 / 2`, with
//!   `ln 2` split in two parts, Taylor series of `e^r` (A&S 4.2.1) to `r¹³`
//!   (truncation < 1e-17), scaling by `2^k` through the exponent bits;
//!   arguments below −708 are taken as −708 (`e^−708 ≈ 3e-308`, zero for
//!   every use here).
//! * `ln`: `x = m·2^e` with `m ∈ [√½, √2)`, `ln m = 2 atanh((m − 1)/(m + 1))`
//!   by its series (A&S 4.1.27) to the 21st power (truncation < 1e-17);
//!   arguments below 1e-300 are taken as 1e-300.

const SIN: [f64; 10] = [
    1.0,
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5_040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
    1.0 / 355_687_428_096_000.0,
    -1.0 / 121_645_100_408_832_000.0,
];
const COS: [f64; 11] = [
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
    1.0 / 2_432_902_008_176_640_000.0,
];
const EXP: [f64; 14] = [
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
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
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
/// `1/(2k + 1)`, k = 0..=10: the atanh series `Σ t^(2k)/(2k + 1)`.
const ATANH: [f64; 11] = [
    1.0,
    1.0 / 3.0,
    1.0 / 5.0,
    1.0 / 7.0,
    1.0 / 9.0,
    1.0 / 11.0,
    1.0 / 13.0,
    1.0 / 15.0,
    1.0 / 17.0,
    1.0 / 19.0,
    1.0 / 21.0,
];

#[inline(always)]
fn horner(x: f64, c: &[f64]) -> f64 {
    c.iter().rev().fold(0.0, |p, &k| p * x + k)
}

/// `(sin x, cos x)` for `|x| ≤ π/2`.
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    let x2 = x * x;
    (x * horner(x2, &SIN), horner(x2, &COS))
}

/// `e^x` for `x ≤ 700`.
///
/// Only float and 64-bit integer additions, multiplications and shifts (no
/// float–integer conversion instruction, which SSE2 lacks for 64-bit
/// integers), so loops of it vectorise: `k` is read from the low bits of
/// `x·log₂e + 1.5·2⁵²`, whose bit pattern is `ROUND_BITS + k`.
#[inline(always)]
pub(crate) fn exp(x: f64) -> f64 {
    let x = x.max(-708.0);
    let shifted = x * std::f64::consts::LOG2_E + ROUND;
    let k = shifted - ROUND;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    // (k + 1023) << 52 is 2^k; the shift drops the bits above the exponent
    let scale = f64::from_bits(shifted.to_bits().wrapping_sub(ROUND_BITS - 1023) << 52);
    horner(r, &EXP) * scale
}

/// `ln x` for `x > 0` (`x < 1e-300` taken as 1e-300).
///
/// Vectorisable like [`exp`]: the exponent field becomes a float by
/// placing it in the mantissa of `2⁵²` and subtracting `2⁵²`.
#[inline(always)]
pub(crate) fn ln(x: f64) -> f64 {
    let x = x.max(1e-300);
    let bits = x.to_bits();
    let e = f64::from_bits(TWO52_BITS | (bits >> 52)) - (TWO52 + 1023.0);
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    let big = m > std::f64::consts::SQRT_2;
    let m = if big { 0.5 * m } else { m };
    let ef = if big { e + 1.0 } else { e };
    let t = (m - 1.0) / (m + 1.0);
    let t2 = t * t;
    // atanh t = t(1 + t²/3 + t⁴/5 + … + t²⁰/21)
    ef * LN2_HI + (2.0 * t * horner(t2, &ATANH) + ef * LN2_LO)
}

/// `x^n = e^(n ln x)` for `x > 0`, `0` for `x ≤ 0`.
#[inline(always)]
pub(crate) fn pow(x: f64, n: f64) -> f64 {
    let y = exp(n * ln(x));
    if x > 0.0 { y } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the C library (an independent implementation) over the
    /// ranges the model uses, on 20 001 points each.
    #[test]
    fn fastmath_agrees_with_the_c_library() {
        let eps = f64::EPSILON;
        let half_pi = std::f64::consts::FRAC_PI_2;
        let rel = |a: f64, b: f64| (a - b).abs() / (b.abs() * eps);
        let (mut ws, mut wc, mut we, mut wl, mut wp) =
            (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
        for i in 0..=20_000 {
            let f = f64::from(i) / 20_000.0;
            let x = half_pi * (2.0 * f - 1.0);
            let (s, c) = sin_cos(x);
            // absolute, in units of ε (values ≤ 1, used in O(1) sums)
            ws = ws.max((s - x.sin()).abs() / eps);
            wc = wc.max((c - x.cos()).abs() / eps);
            let y = -708.0 * f + 700.0 * (1.0 - f);
            we = we.max(rel(exp(y), y.exp()));
            let z = 10f64.powf(-300.0 * f + 300.0 * (1.0 - f));
            wl = wl.max((ln(z) - z.ln()).abs() / (eps * z.ln().abs().max(1.0)));
            let d = 10f64.powf(-16.0 * f);
            for n in [0.11, 0.7, 1.1, 3.6] {
                wp = wp.max(rel(pow(d, n), d.powf(n)) / (n * d.ln()).abs().max(1.0));
            }
        }
        assert!(ws < 4.0 && wc < 4.0, "sin {ws} cos {wc} ε");
        assert!(we < 4.0, "exp {we} ulp");
        assert!(wl < 4.0, "ln {wl} ε");
        assert!(wp < 8.0, "pow {wp} ulp per unit of |n ln x|");
        assert!(exp(-1e9) < 1e-307);
        assert_eq!(pow(0.0, 0.5), 0.0);
    }
}

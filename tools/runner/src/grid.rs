//! The communication time grid without floating-point noise.
//!
//! A fixed step `h` from `start` gives the grid `t_k = start + k·h`. Computed
//! in binary floating point, `3 × 0.1` is `0.30000000000000004`; the runner
//! instead reads `start` and `h` as the decimal numbers they were written as
//! (the shortest representation that round-trips, which is what a user typed),
//! computes `start + k·h` exactly in integer arithmetic from the integer step
//! index `k`, and rounds that exact decimal once to the nearest `f64`. So
//! `t_3` for `h = 0.1` is the double nearest to 0.3, is printed as `0.3`, and
//! is the very time passed to `fmi2DoStep`. When the decimals do not fit the
//! integer arithmetic (more than about 38 significant digits between start
//! and step), the grid falls back to `start + (k as f64) * h`.

/// Exactly representable powers of ten (10^0 ..= 10^22).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// A decimal number `mantissa · 10^-scale`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Decimal {
    /// The digits as an integer.
    pub mantissa: i128,
    /// Number of decimals.
    pub scale: u32,
}

impl Decimal {
    /// The decimal the shortest round-trip representation of `x` denotes
    /// (`0.1` for the double nearest to 0.1); None for non-finite values and
    /// for digits that do not fit an `i128`.
    pub fn from_f64(x: f64) -> Option<Self> {
        if !x.is_finite() {
            return None;
        }
        // `Display` for f64 prints the shortest round-trip digits, never in
        // exponent form.
        let text = x.to_string();
        let (int, frac) = text.split_once('.').unwrap_or((&text, ""));
        let scale = u32::try_from(frac.len()).ok()?;
        let mantissa = format!("{int}{frac}").parse::<i128>().ok()?;
        Some(Self { mantissa, scale })
    }

    /// The same number with `scale` decimals (`scale >= self.scale`).
    pub fn rescale(self, scale: u32) -> Option<Self> {
        let factor = 10i128.checked_pow(scale.checked_sub(self.scale)?)?;
        Some(Self {
            mantissa: self.mantissa.checked_mul(factor)?,
            scale,
        })
    }

    /// The nearest `f64` (correctly rounded).
    pub fn to_f64(self) -> f64 {
        let m = self.mantissa;
        if m.unsigned_abs() <= 1u128 << 53
            && let Some(&p) = POW10.get(self.scale as usize)
        {
            // Both operands are exact doubles, so the one IEEE division rounds
            // correctly.
            return m as f64 / p;
        }
        format!("{m}e-{}", self.scale)
            .parse::<f64>()
            .unwrap_or(f64::NAN)
    }
}

/// Sums of decimals on a common scale: `start + Σ steps`, exactly.
#[derive(Debug, Clone)]
pub struct DecimalGrid {
    start: i128,
    steps: Vec<i128>,
    scale: u32,
}

impl DecimalGrid {
    /// A grid from `start` with the given step sizes; None when a value is
    /// not finite or the common scale overflows the integer arithmetic.
    pub fn new(start: f64, steps: &[f64]) -> Option<Self> {
        let start = Decimal::from_f64(start)?;
        let steps = steps
            .iter()
            .map(|&h| Decimal::from_f64(h))
            .collect::<Option<Vec<_>>>()?;
        let scale = steps.iter().map(|d| d.scale).fold(start.scale, u32::max);
        let start = start.rescale(scale)?.mantissa;
        let steps = steps
            .into_iter()
            .map(|d| d.rescale(scale).map(|d| d.mantissa))
            .collect::<Option<Vec<_>>>()?;
        Some(Self {
            start,
            steps,
            scale,
        })
    }

    /// `start + k · steps[i]` rounded once to the nearest double.
    pub fn fixed_point(&self, i: usize, k: u64) -> Option<f64> {
        let n = self
            .steps
            .get(i)?
            .checked_mul(i128::from(k))?
            .checked_add(self.start)?;
        Some(self.value(n))
    }

    /// The exact mantissa of `start`, to accumulate steps on.
    pub fn start_mantissa(&self) -> i128 {
        self.start
    }

    /// The exact mantissa of step `i`.
    pub fn step_mantissa(&self, i: usize) -> Option<i128> {
        self.steps.get(i).copied()
    }

    /// A mantissa on the grid's scale as the nearest double.
    pub fn value(&self, mantissa: i128) -> f64 {
        Decimal {
            mantissa,
            scale: self.scale,
        }
        .to_f64()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortest_digits_of_doubles() {
        let d = |x| Decimal::from_f64(x).unwrap();
        assert_eq!(
            d(0.1),
            Decimal {
                mantissa: 1,
                scale: 1
            }
        );
        assert_eq!(
            d(-2.5e-3),
            Decimal {
                mantissa: -25,
                scale: 4
            }
        );
        assert_eq!(
            d(12.0),
            Decimal {
                mantissa: 12,
                scale: 0
            }
        );
        assert_eq!(
            d(1e-5),
            Decimal {
                mantissa: 1,
                scale: 5
            }
        );
        assert_eq!(Decimal::from_f64(f64::NAN), None);
        assert_eq!(Decimal::from_f64(1e300), None, "does not fit i128");
    }

    #[test]
    fn multiples_of_a_tenth_are_the_nearest_doubles() {
        let g = DecimalGrid::new(0.0, &[0.1]).unwrap();
        for k in 0..=1000u64 {
            let t = g.fixed_point(0, k).unwrap();
            // Independent: the nearest double to k/10 is what Rust's parser
            // gives for the decimal text.
            let expect: f64 = format!("{}.{}", k / 10, k % 10).parse().unwrap();
            assert_eq!(t, expect, "k = {k}");
        }
        assert_eq!(g.fixed_point(0, 3).unwrap().to_string(), "0.3");
        assert_ne!(3.0 * 0.1, 0.3, "the float product is the noisy one");
    }

    #[test]
    fn slow_path_matches_parser_for_long_digits() {
        // 2^53 + 1 does not take the fast path.
        let d = Decimal {
            mantissa: (1i128 << 53) + 1,
            scale: 3,
        };
        assert_eq!(d.to_f64(), "9007199254740.993".parse::<f64>().unwrap());
        let g = DecimalGrid::new(1.0 / 3.0, &[1.0 / 3.0]).unwrap();
        assert!((g.fixed_point(0, 2).unwrap() - 1.0).abs() < 1e-15);
    }
}

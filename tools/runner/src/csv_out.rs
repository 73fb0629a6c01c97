//! Fast CSV output of the result table, byte for byte what the `csv` crate
//! writes for the cells `format!("{v}")` of every value (the format the
//! runner has always written: shortest round-trip digits in positional
//! notation).
//!
//! The cost of writing ~100 Real outputs per step used to be about that of a
//! rover's physics: Rust's `Display` for `f64` (Grisu with a Dragon4
//! fallback), a `String` per cell and the `csv` crate's quoting checks. Here
//! the shortest digits come from Żmij (Victor Zverovich's algorithm after
//! Schubfach, R. Giulietti, "The Schubfach way to render doubles", 2020, via
//! the `zmij` crate, which prints what Ryū prints: Ulf Adams, "Ryū: fast
//! float-to-string conversion", PLDI 2018), are rewritten into `Display`'s
//! positional form in a reused line buffer, and whole lines go through one
//! `BufWriter`. Integers (a quarter of a rover row: flags, zeros) skip the
//! digit search, and a cell whose value has the same bits as in the previous
//! row copies that row's bytes (another quarter: constants, parameters).
//! Numbers never need CSV quoting; the header still goes through the `csv`
//! crate, once, so names with commas or quotes are quoted as before.

use std::io::{self, Write};

/// 2^53: every integer below it in magnitude is a double, exactly.
const EXACT_INTEGERS: f64 = 9_007_199_254_740_992.0;

/// Appends `v` to `out` exactly as `format!("{v}")` writes it: the shortest
/// digits that round-trip to `v`, positional notation, never an exponent
/// (`1e-7` is `0.0000001`, `1e20` is `100000000000000000000`), no `.0` on
/// integers, `-0` for negative zero, `NaN`, `inf`, `-inf`.
///
/// An integer below 2^53 in magnitude is its own shortest form (its
/// neighbours are at most 1 apart, so no shorter digit string reads back as
/// it) and is written as an integer. Otherwise Żmij and Rust's `Display`
/// both produce the shortest digit string that reads back as `v` and, among
/// those, the one closest to `v`; the notation differs (Żmij writes `1e-7`,
/// `1.5e+22`), and that is rewritten here. They differ in one more place:
/// when `v` lies exactly halfway between the two closest shortest candidates
/// (1500000000000000.25 between …0.2 and …0.3), Żmij rounds the last digit to
/// even, `Display` up. Such a tie needs `v`'s exact decimal expansion to be
/// only one digit longer than the shortest (at most 18 significant digits,
/// see [`may_tie`]), which the values a simulation writes almost never are;
/// those few go through `Display` itself. The unit tests check the bytes
/// against `format!` on special values, every power of ten and two with
/// neighbours, integers, tie candidates and a million random bit patterns.
pub fn push_f64(out: &mut Vec<u8>, v: f64) {
    // (NaN and ±inf fail the first test)
    if v.abs() < EXACT_INTEGERS {
        let i = v as i64;
        if i as f64 == v {
            if i == 0 && v.is_sign_negative() {
                out.push(b'-');
            }
            push_integer(out, i);
            return;
        }
    } else if !v.is_finite() {
        out.extend_from_slice(if v.is_nan() {
            b"NaN"
        } else if v > 0.0 {
            b"inf"
        } else {
            b"-inf"
        });
        return;
    }
    if may_tie(v) {
        use std::io::Write as _;
        // Writing into a Vec cannot fail.
        let _ = write!(out, "{v}");
        return;
    }
    // Żmij's shortest digits (safe API: a stack buffer); its positional
    // forms `dd.ddd`, `0.000ddd` (with a sign) are Display's.
    let mut buffer = zmij::Buffer::new();
    let s = buffer.format_finite(v).as_bytes();
    // An exponent is `e`, an optional sign and at most three digits: look
    // for the `e` among the last five bytes only.
    let tail = s.len().saturating_sub(5);
    let Some(e) = s[tail..].iter().rposition(|&b| b == b'e').map(|k| tail + k) else {
        out.extend_from_slice(s.strip_suffix(b".0").unwrap_or(s));
        return;
    };
    // The exponential form: `[-]d[.ddd]e[+-]NN`, value d.ddd × 10^NN.
    let (mantissa, exponent) = (&s[..e], &s[e + 1..]);
    let (negative, mantissa) = match mantissa.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, mantissa),
    };
    let (exp_negative, exp_digits) = match exponent.split_first() {
        Some((b'-', rest)) => (true, rest),
        Some((b'+', rest)) => (false, rest),
        _ => (false, exponent),
    };
    let magnitude = exp_digits
        .iter()
        .fold(0i32, |acc, &d| acc * 10 + i32::from(d - b'0'));
    let exp10 = if exp_negative { -magnitude } else { magnitude };
    // the digits: the leading one, then those after the point (if any)
    let (lead, rest) = mantissa.split_at(1);
    let rest = rest.get(1..).unwrap_or_default();
    let n = 1 + rest.len();
    // Number of digits before the decimal point (value = 0.digits × 10^point).
    let point = exp10 + 1;
    if negative {
        out.push(b'-');
    }
    if point <= 0 {
        out.extend_from_slice(b"0.");
        out.resize(out.len() + point.unsigned_abs() as usize, b'0');
        out.extend_from_slice(lead);
        out.extend_from_slice(rest);
    } else if point as usize >= n {
        out.extend_from_slice(lead);
        out.extend_from_slice(rest);
        out.resize(out.len() + (point as usize - n), b'0');
    } else {
        // (Żmij writes 1 ≤ |v| < 10^16 positionally: kept for completeness)
        let (int, frac) = rest.split_at(point as usize - 1);
        out.extend_from_slice(lead);
        out.extend_from_slice(int);
        out.push(b'.');
        out.extend_from_slice(frac);
    }
}

/// Appends the decimal digits of `i` (with a `-` when negative).
fn push_integer(out: &mut Vec<u8>, i: i64) {
    if i < 0 {
        out.push(b'-');
    }
    let mut m = i.unsigned_abs();
    let mut digits = [0u8; 20];
    let mut at = digits.len();
    loop {
        at -= 1;
        digits[at] = b'0' + (m % 10) as u8;
        m /= 10;
        if m == 0 {
            break;
        }
    }
    out.extend_from_slice(&digits[at..]);
}

/// 5^k for k = 0..=25 (the exact decimal expansions [`may_tie`] looks at).
const POW5: [u128; 26] = {
    let mut p = [1u128; 26];
    let mut k = 1;
    while k < 26 {
        p[k] = p[k - 1] * 5;
        k += 1;
    }
    p
};

/// Whether the shortest round-trip digits of the finite `v` could be a tie
/// (`v` exactly halfway between two shortest candidates), where Żmij (as Ryū)
/// and `Display` round differently.
///
/// `v = m·2^e` with `m` odd. A tie needs the exact decimal expansion of `v`
/// to end one digit (a 5) after the shortest, which has at most 17
/// significant digits: at most 18 exact significant digits. Integers below
/// 2^53 are exact in their shortest form (their rounding interval is at most
/// ±0.5), so never tie. For `e < 0` the expansion is `m·5^k / 10^k` (`k =
/// −e`) with `digits(m·5^k)` significant digits, under 18 only for `k ≤ 25`;
/// large integers (`e > 0`, `|v| ≥ 2^53`) are rare in results and all go
/// through `Display`.
pub fn may_tie(v: f64) -> bool {
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1u64 << 52) - 1);
    let (m, e) = match biased {
        0 if fraction == 0 => return false,
        0 => (fraction, -1074),
        _ => (fraction | (1u64 << 52), biased - 1075),
    };
    let zeros = m.trailing_zeros();
    let (m, e) = (m >> zeros, e + zeros as i32);
    if e >= 0 {
        return e > 0 && v.abs() >= EXACT_INTEGERS;
    }
    let k = e.unsigned_abs() as usize;
    k < POW5.len() && u128::from(m) * POW5[k] < 1_000_000_000_000_000_000
}

/// The header line as the `csv` crate writes it (quoting names that need it).
fn header_bytes(columns: &[String]) -> io::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(columns).map_err(io::Error::other)?;
    w.into_inner().map_err(|e| io::Error::other(e.to_string()))
}

/// One cell of the previous row: the value's bits and where its bytes are.
#[derive(Debug, Clone, Copy)]
struct Cell {
    bits: u64,
    start: u32,
    end: u32,
}

/// Writes a numeric table as CSV, one line per [`CsvRows::row`], through a
/// 64 KiB buffer; [`CsvRows::finish`] flushes. Same bytes as the `csv`
/// crate writing the header and then `format!("{v}")` of every cell.
pub struct CsvRows<W: Write> {
    out: io::BufWriter<W>,
    line: Vec<u8>,
    /// The previous line and its cells: a value with the same bits in the
    /// same column copies its bytes (the same value prints the same).
    previous: Vec<u8>,
    cells: Vec<Cell>,
}

impl<W: Write> CsvRows<W> {
    /// Starts the table: writes the header row.
    pub fn new(writer: W, columns: &[String]) -> io::Result<Self> {
        let mut out = io::BufWriter::with_capacity(1 << 16, writer);
        out.write_all(&header_bytes(columns)?)?;
        let capacity = 32 * columns.len() + 1;
        Ok(Self {
            out,
            line: Vec::with_capacity(capacity),
            previous: Vec::with_capacity(capacity),
            cells: Vec::with_capacity(columns.len()),
        })
    }

    /// Writes one row of numbers.
    pub fn row(&mut self, values: &[f64]) -> io::Result<()> {
        self.line.clear();
        // a row of another width than the last one starts afresh
        if self.cells.len() != values.len() {
            self.cells.clear();
            self.cells.resize(
                values.len(),
                Cell {
                    bits: 0,
                    start: 0,
                    end: 0,
                },
            );
            // (no cell of `previous` is valid: make every bits test fail)
            for (c, v) in self.cells.iter_mut().zip(values) {
                c.bits = !v.to_bits();
            }
        }
        for (i, (cell, &v)) in self.cells.iter_mut().zip(values).enumerate() {
            if i > 0 {
                self.line.push(b',');
            }
            let start = self.line.len();
            let bits = v.to_bits();
            if bits == cell.bits {
                self.line
                    .extend_from_slice(&self.previous[cell.start as usize..cell.end as usize]);
            } else {
                push_f64(&mut self.line, v);
            }
            *cell = Cell {
                bits,
                start: start as u32,
                end: self.line.len() as u32,
            };
        }
        self.line.push(b'\n');
        self.out.write_all(&self.line)?;
        std::mem::swap(&mut self.line, &mut self.previous);
        Ok(())
    }

    /// Flushes the buffer into the writer (and flushes the writer).
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }

    /// Flushes everything written and returns the writer.
    pub fn finish(self) -> io::Result<W> {
        self.out
            .into_inner()
            .map_err(io::IntoInnerError::into_error)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ours(v: f64) -> String {
        let mut out = Vec::new();
        push_f64(&mut out, v);
        String::from_utf8(out).unwrap()
    }

    fn check(v: f64) {
        assert_eq!(ours(v), format!("{v}"), "bits {:#018x}", v.to_bits());
    }

    fn check_around(v: f64) {
        for w in [
            v,
            v.next_up(),
            v.next_down(),
            -v,
            -v.next_up(),
            -v.next_down(),
        ] {
            check(w);
        }
    }

    #[test]
    fn special_values_match_display() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.3,
            0.1 + 0.2,
            1.0 / 3.0,
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            f64::EPSILON,
            5e-324,
            -5e-324,
            9007199254740992.0,
            9007199254740993.0,
            123456789012345680.0,
            1e-5,
            1e-6,
            1e-7,
            1e15,
            1e16,
            1e17,
            1e21,
            1e22,
            1e23,
        ] {
            check(v);
        }
    }

    #[test]
    fn powers_of_ten_and_two_with_neighbours_match_display() {
        for e in -323..=308 {
            check_around(format!("1e{e}").parse().unwrap());
            check_around(format!("9.999999999999999e{e}").parse().unwrap());
            check_around(format!("1.5e{e}").parse().unwrap());
        }
        for e in -1074..=1023 {
            check_around(2f64.powi(e));
        }
        for i in -100_000i64..=100_000 {
            check(i as f64);
            check(i as f64 / 1000.0);
        }
    }

    #[test]
    fn exact_ties_round_as_display_does() {
        // 1500000000000000.25 lies halfway between …0.2 and …0.3: Display
        // rounds up, Ryū to even.
        let v = f64::from_bits(0x4315_50f7_dca7_0001);
        assert_eq!(v, 1.5e15 + 0.25);
        assert!(may_tie(v));
        check(v);
        // Values with few significant bits at every scale: k / 2^j.
        for j in 0..60 {
            for k in 1..2000u64 {
                let scale = 2f64.powi(-j);
                check_around(k as f64 * scale);
                check_around(k as f64 * scale * 1e15);
                check_around((k as f64 + 0.25) * 2f64.powi(50 - j));
            }
        }
        // Typical results (7 random digits of fraction) never need Display.
        assert!(!may_tie(0.123_456_7));
        assert!(!may_tie(1.0 / 3.0));
        assert!(!may_tie(17.0));
    }

    #[test]
    fn random_bit_patterns_and_simulation_like_values_match_display() {
        // xorshift64* (Vigna 2016): deterministic, no dependency.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            state.wrapping_mul(0x2545_f491_4f6c_dd1d)
        };
        for _ in 0..1_000_000 {
            let bits = next();
            check(f64::from_bits(bits));
            // Values of the size a simulation writes: |v| in 1e-6 .. 1e4.
            let unit = (bits >> 11) as f64 / (1u64 << 53) as f64;
            let scale = 10f64.powi((bits % 11) as i32 - 6);
            check((unit - 0.5) * scale);
        }
    }

    /// The table as the runner wrote it before: the `csv` crate with one
    /// `to_string()` per cell.
    fn old_table(columns: &[String], rows: &[Vec<f64>]) -> Vec<u8> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(columns).unwrap();
        for row in rows {
            w.write_record(row.iter().map(|v| v.to_string())).unwrap();
        }
        w.into_inner().unwrap()
    }

    #[test]
    fn repeated_cells_print_as_display_whatever_the_row_before() {
        // Cells equal to the previous row's (copied bytes) next to cells
        // that differ only in the sign of zero, in the NaN payload or in the
        // last bit, constant columns, and rows of another width (the copy
        // must not outlive a change of width).
        let columns: Vec<String> = (0..6).map(|j| format!("c{j}")).collect();
        let nan2 = f64::from_bits(f64::NAN.to_bits() ^ 1);
        let mut rows: Vec<Vec<f64>> = Vec::new();
        for k in 0..300 {
            let t = f64::from(k) * 0.01;
            let flip = if k % 2 == 0 { 0.0 } else { -0.0 };
            let nan = if k % 3 == 0 { f64::NAN } else { nan2 };
            let x = if k % 5 < 3 { 0.1 } else { 0.1f64.next_up() };
            rows.push(vec![t, flip, nan, x, 1e-7, 0.6000000000000001]);
            if k % 50 == 49 {
                rows.push(vec![t, 1e-7, x]);
                rows.push(vec![x]);
            }
        }
        let mut w = CsvRows::new(Vec::new(), &columns).unwrap();
        for row in &rows {
            w.row(row).unwrap();
        }
        let ours = String::from_utf8(w.finish().unwrap()).unwrap();
        let mut expected = String::from_utf8(header_bytes(&columns).unwrap()).unwrap();
        for row in &rows {
            let cells: Vec<String> = row.iter().map(|v| format!("{v}")).collect();
            expected.push_str(&cells.join(","));
            expected.push('\n');
        }
        assert_eq!(ours, expected);
    }

    #[test]
    fn table_bytes_equal_the_csv_crate_with_display() {
        let columns: Vec<String> = ["time", "x", "a,b", "say \"hi\"", "wheel.left_front.z"]
            .iter()
            .map(|s| (*s).to_owned())
            .collect();
        let rows: Vec<Vec<f64>> = (0..2000)
            .map(|k| {
                let t = f64::from(k) * 0.01;
                vec![
                    t,
                    t.sin() * 1e-7,
                    -t * 1e9,
                    f64::from(k % 3),
                    1.0 / (t + 0.3),
                ]
            })
            .chain([vec![f64::NAN, f64::INFINITY, -0.0, 0.0, f64::MIN_POSITIVE]])
            .collect();
        let mut w = CsvRows::new(Vec::new(), &columns).unwrap();
        for row in &rows {
            w.row(row).unwrap();
        }
        let ours = w.finish().unwrap();
        assert_eq!(
            String::from_utf8(ours).unwrap(),
            String::from_utf8(old_table(&columns, &rows)).unwrap()
        );
    }
}

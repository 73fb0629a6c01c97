//! Communication step schedules: fixed, a list of step sizes, or a list of
//! communication points, always landing exactly on the stop time.

use std::path::Path;

use crate::error::{Error, Result};
use crate::grid::DecimalGrid;

/// Upper bound on the number of communication steps of one simulation.
pub const MAX_STEPS: usize = 50_000_000;

/// How the communication points are chosen.
#[derive(Debug, Clone, PartialEq)]
pub enum StepSchedule {
    /// A fixed step `h`; the last step is shortened to land on the stop time.
    Fixed(f64),
    /// Successive step sizes; the last size repeats until the stop time, and
    /// the last step is shortened to land on it.
    Sizes(Vec<f64>),
    /// Absolute communication points after the start time (strictly
    /// increasing); points past the stop time are dropped and the stop time is
    /// appended when missing.
    Points(Vec<f64>),
}

/// Relative tolerance (of the step size) below which a remainder before the
/// stop time is merged into the previous step instead of making a sliver step.
const SLIVER: f64 = 1e-9;

impl StepSchedule {
    /// Reads numbers from a file: one or more per line, separated by
    /// whitespace, commas or semicolons; `#` starts a comment.
    pub fn read_numbers(path: &Path) -> Result<Vec<f64>> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            action: "reading",
            path: path.to_path_buf(),
            source,
        })?;
        parse_numbers(&text).map_err(|m| Error::Options(format!("{}: {m}", path.display())))
    }

    /// Whether the schedule makes steps of different sizes.
    pub fn is_variable(&self) -> bool {
        !matches!(self, Self::Fixed(_))
    }

    /// The end time of each communication step from `start` to `stop`; the
    /// last element is exactly `stop`.
    pub fn communication_points(&self, start: f64, stop: f64) -> Result<Vec<f64>> {
        if !(start.is_finite() && stop.is_finite()) || stop <= start {
            return Err(Error::Options(format!(
                "stop time {stop} must be finite and greater than start time {start}"
            )));
        }
        let mut points = Vec::new();
        let too_many = || {
            Error::Options(format!(
                "more than {MAX_STEPS} communication steps from {start} to {stop}"
            ))
        };
        match self {
            Self::Fixed(h) => {
                check_step(*h)?;
                let grid = DecimalGrid::new(start, &[*h]);
                let mut k: u64 = 1;
                loop {
                    // From the integer step index, never accumulated: exact
                    // decimal start + k·h rounded once (see `grid`).
                    let t = grid
                        .as_ref()
                        .and_then(|g| g.fixed_point(0, k))
                        .unwrap_or_else(|| start + (k as f64) * h);
                    if t >= stop - SLIVER * h {
                        points.push(stop);
                        break;
                    }
                    points.push(t);
                    if points.len() > MAX_STEPS {
                        return Err(too_many());
                    }
                    k += 1;
                }
            }
            Self::Sizes(sizes) => {
                if sizes.is_empty() {
                    return Err(Error::Options("the list of step sizes is empty".to_owned()));
                }
                for &h in sizes {
                    check_step(h)?;
                }
                // Exact decimal running sum when the digits allow, else floats.
                let grid = DecimalGrid::new(start, sizes);
                let mut exact = grid.as_ref().map(DecimalGrid::start_mantissa);
                let mut t = start;
                let mut k = 0usize;
                loop {
                    let i = k.min(sizes.len() - 1);
                    let h = sizes[i];
                    k += 1;
                    exact = match (&grid, exact) {
                        (Some(g), Some(n)) => g.step_mantissa(i).and_then(|m| n.checked_add(m)),
                        _ => None,
                    };
                    let next = match (&grid, exact) {
                        (Some(g), Some(n)) => g.value(n),
                        _ => t + h,
                    };
                    if next >= stop - SLIVER * h {
                        points.push(stop);
                        break;
                    }
                    points.push(next);
                    t = next;
                    if points.len() > MAX_STEPS {
                        return Err(too_many());
                    }
                }
            }
            Self::Points(list) => {
                let mut prev = start;
                for &p in list {
                    if !p.is_finite() {
                        return Err(Error::Options(format!(
                            "communication point {p} is not finite"
                        )));
                    }
                    if p <= prev {
                        return Err(Error::Options(format!(
                            "communication point {p} is not after the previous point {prev}"
                        )));
                    }
                    if p >= stop {
                        break;
                    }
                    points.push(p);
                    prev = p;
                }
                points.push(stop);
                if points.len() > MAX_STEPS {
                    return Err(too_many());
                }
            }
        }
        Ok(points)
    }
}

fn check_step(h: f64) -> Result<()> {
    if h.is_finite() && h > 0.0 {
        Ok(())
    } else {
        Err(Error::Options(format!(
            "step size {h} must be positive and finite"
        )))
    }
}

/// Parses whitespace/comma/semicolon separated numbers; `#` starts a comment.
pub fn parse_numbers(text: &str) -> std::result::Result<Vec<f64>, String> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("");
        for tok in line
            .split(|c: char| c.is_whitespace() || c == ',' || c == ';')
            .filter(|t| !t.is_empty())
        {
            let v = tok
                .parse::<f64>()
                .map_err(|_| format!("line {}: '{tok}' is not a number", n + 1))?;
            out.push(v);
        }
    }
    if out.is_empty() {
        return Err("no numbers found".to_owned());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_step_lands_on_stop_with_shortened_last_step() {
        let p = StepSchedule::Fixed(0.3)
            .communication_points(0.0, 1.0)
            .unwrap();
        assert_eq!(p.len(), 4);
        approx::assert_relative_eq!(p[2], 0.9, epsilon = 1e-15);
        assert_eq!(*p.last().unwrap(), 1.0);
    }

    #[test]
    fn fixed_step_without_sliver_or_drift() {
        let p = StepSchedule::Fixed(0.1)
            .communication_points(0.0, 1.0)
            .unwrap();
        assert_eq!(p.len(), 10);
        assert_eq!(p[9], 1.0);
        let text: Vec<String> = p.iter().map(f64::to_string).collect();
        assert_eq!(
            text,
            [
                "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1"
            ]
        );
        let p = StepSchedule::Fixed(1e-3)
            .communication_points(2.0, 12.0)
            .unwrap();
        assert_eq!(p.len(), 10_000);
        assert_eq!(*p.last().unwrap(), 12.0);
        for w in p.windows(2) {
            approx::assert_relative_eq!(w[1] - w[0], 1e-3, max_relative = 1e-6);
        }
    }

    #[test]
    fn sizes_repeat_last_and_land_on_stop() {
        let p = StepSchedule::Sizes(vec![0.1, 0.2, 0.5])
            .communication_points(0.0, 1.5)
            .unwrap();
        let expect = [0.1, 0.3, 0.8, 1.3, 1.5];
        assert_eq!(p.len(), expect.len());
        assert_eq!(p, expect, "exact decimal sums, no float noise");
    }

    #[test]
    fn points_drop_beyond_stop_and_append_stop() {
        let s = StepSchedule::Points(vec![0.5, 1.0, 2.5, 4.0]);
        assert_eq!(
            s.communication_points(0.0, 3.0).unwrap(),
            vec![0.5, 1.0, 2.5, 3.0]
        );
        assert_eq!(
            s.communication_points(0.0, 4.0).unwrap(),
            vec![0.5, 1.0, 2.5, 4.0]
        );
    }

    #[test]
    fn bad_schedules_are_rejected() {
        assert!(
            StepSchedule::Fixed(0.0)
                .communication_points(0.0, 1.0)
                .is_err()
        );
        assert!(
            StepSchedule::Fixed(-1.0)
                .communication_points(0.0, 1.0)
                .is_err()
        );
        assert!(
            StepSchedule::Fixed(0.1)
                .communication_points(1.0, 1.0)
                .is_err()
        );
        assert!(
            StepSchedule::Sizes(vec![])
                .communication_points(0.0, 1.0)
                .is_err()
        );
        let err = StepSchedule::Points(vec![0.5, 0.4])
            .communication_points(0.0, 1.0)
            .unwrap_err();
        assert!(err.to_string().contains("0.4"), "{err}");
        assert!(
            StepSchedule::Fixed(1e-12)
                .communication_points(0.0, 1e3)
                .is_err()
        );
    }

    #[test]
    fn numbers_file_format() {
        assert_eq!(
            parse_numbers("# sizes\n0.1, 0.2\n0.3 # last\n").unwrap(),
            vec![0.1, 0.2, 0.3]
        );
        let err = parse_numbers("0.1\nx\n").unwrap_err();
        assert!(err.contains("line 2") && err.contains("'x'"), "{err}");
        assert!(parse_numbers("# nothing\n").is_err());
    }
}

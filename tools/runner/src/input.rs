//! Input tables: time series read from CSV, interpolated per input variable.

use std::path::Path;

use crate::error::{Error, Result};

/// How an input column is evaluated between its samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Linear interpolation (continuous Real inputs).
    Linear,
    /// Hold the previous sample (discrete, Integer, Boolean, Enumeration inputs).
    Hold,
}

/// A table of input signals: a `time` column and one column per variable.
///
/// Before the first sample the first value holds, after the last the last.
/// Repeated time values make a jump: at exactly that time the later row wins.
#[derive(Debug, Clone, PartialEq)]
pub struct InputTable {
    source: String,
    columns: Vec<String>,
    times: Vec<f64>,
    values: Vec<Vec<f64>>,
}

fn parse_cell(text: &str) -> Option<f64> {
    match text.trim() {
        "true" => Some(1.0),
        "false" => Some(0.0),
        t => t.parse::<f64>().ok(),
    }
}

impl InputTable {
    /// Builds a table from columns. `values[c][i]` is column `c` at `times[i]`.
    pub fn new(
        source: &str,
        columns: Vec<String>,
        times: Vec<f64>,
        values: Vec<Vec<f64>>,
    ) -> Result<Self> {
        let err = |message: String| Error::Input {
            source_name: source.to_owned(),
            message,
        };
        if times.is_empty() {
            return Err(err("the table has no rows".to_owned()));
        }
        if columns.len() != values.len() {
            return Err(err(format!(
                "{} column names but {} value columns",
                columns.len(),
                values.len()
            )));
        }
        for (c, col) in columns.iter().zip(&values) {
            if col.len() != times.len() {
                return Err(err(format!(
                    "column '{c}' has {} values for {} times",
                    col.len(),
                    times.len()
                )));
            }
        }
        if let Some(t) = times.iter().find(|t| !t.is_finite()) {
            return Err(err(format!("time {t} is not finite")));
        }
        for (i, w) in times.windows(2).enumerate() {
            if w[1] < w[0] {
                return Err(err(format!(
                    "time {} on data row {} is before the previous time {}",
                    w[1],
                    i + 2,
                    w[0]
                )));
            }
        }
        Ok(Self {
            source: source.to_owned(),
            columns,
            times,
            values,
        })
    }

    /// Reads a CSV file whose first column is `time`.
    pub fn from_csv_path(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            action: "reading",
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_csv_str(&text, &path.display().to_string())
    }

    /// Parses CSV text whose first column is `time` (cells: numbers, `true`, `false`).
    pub fn from_csv_str(text: &str, source: &str) -> Result<Self> {
        let err = |message: String| Error::Input {
            source_name: source.to_owned(),
            message,
        };
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let headers = reader
            .headers()
            .map_err(|e| err(format!("cannot read the header: {e}")))?
            .clone();
        let names: Vec<String> = headers.iter().map(str::to_owned).collect();
        if names.first().map(String::as_str) != Some("time") {
            return Err(err(format!(
                "the first column must be 'time', found '{}'",
                names.first().cloned().unwrap_or_default()
            )));
        }
        let columns: Vec<String> = names[1..].to_vec();
        let mut times = Vec::new();
        let mut values = vec![Vec::new(); columns.len()];
        for (row, record) in reader.records().enumerate() {
            let record = record.map_err(|e| err(format!("data row {}: {e}", row + 1)))?;
            if record.len() != names.len() {
                return Err(err(format!(
                    "data row {} has {} cells, the header has {}",
                    row + 1,
                    record.len(),
                    names.len()
                )));
            }
            for (c, cell) in record.iter().enumerate() {
                let v = parse_cell(cell).ok_or_else(|| {
                    err(format!(
                        "data row {}, column '{}': '{cell}' is not a number",
                        row + 1,
                        names[c]
                    ))
                })?;
                if c == 0 {
                    times.push(v);
                } else {
                    values[c - 1].push(v);
                }
            }
        }
        Self::new(source, columns, times, values)
    }

    /// Where the table came from (file name or a caller-given label).
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The value column names (without `time`).
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// The sample times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Column `column` evaluated at time `t`.
    pub fn value_at(&self, column: usize, t: f64, mode: Interpolation) -> f64 {
        let Some(v) = self.values.get(column) else {
            return f64::NAN;
        };
        let n = self.times.len();
        // Index of the first sample strictly after t.
        let i = self.times.partition_point(|&x| x <= t);
        if i == 0 {
            return v[0];
        }
        if i == n {
            return v[n - 1];
        }
        match mode {
            Interpolation::Hold => v[i - 1],
            Interpolation::Linear => {
                let (t0, t1) = (self.times[i - 1], self.times[i]);
                let (v0, v1) = (v[i - 1], v[i]);
                if t1 == t0 {
                    v1
                } else {
                    v0 + (v1 - v0) * (t - t0) / (t1 - t0)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CSV: &str =
        "time, u, on\n0, 0, false\n1, 10, true\n2, 10, true\n2, -4, false\n3, 0, true\n";

    #[test]
    fn linear_interpolation_and_extrapolation_by_holding_ends() {
        let t = InputTable::from_csv_str(CSV, "test").unwrap();
        assert_eq!(t.columns(), ["u", "on"]);
        let u = |x| t.value_at(0, x, Interpolation::Linear);
        assert_eq!(u(-1.0), 0.0);
        assert_eq!(u(0.25), 2.5);
        assert_eq!(u(1.5), 10.0);
        assert_eq!(
            u(2.0),
            -4.0,
            "a repeated time is a jump: the later row wins"
        );
        assert_eq!(u(2.5), -2.0);
        assert_eq!(u(7.0), 0.0);
    }

    #[test]
    fn hold_previous_sample() {
        let t = InputTable::from_csv_str(CSV, "test").unwrap();
        let on = |x| t.value_at(1, x, Interpolation::Hold);
        assert_eq!(on(0.0), 0.0);
        assert_eq!(on(0.999), 0.0);
        assert_eq!(on(1.0), 1.0);
        assert_eq!(on(2.0), 0.0);
        assert_eq!(on(2.9), 0.0);
        assert_eq!(on(3.5), 1.0);
    }

    #[test]
    fn malformed_tables_are_rejected_with_location() {
        let e = InputTable::from_csv_str("t,u\n0,1\n", "in.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("in.csv") && e.contains("'time'"), "{e}");
        let e = InputTable::from_csv_str("time,u\n0,1\n1,abc\n", "in.csv")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("row 2") && e.contains("'u'") && e.contains("abc"),
            "{e}"
        );
        let e = InputTable::from_csv_str("time,u\n1,1\n0,1\n", "x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("before"), "{e}");
        assert!(InputTable::from_csv_str("time,u\n", "x").is_err());
    }
}

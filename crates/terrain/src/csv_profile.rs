//! Piecewise-linear profiles from CSV text (`x,z` per line, metres).

use crate::{Profile, TerrainError};

/// Parses CSV text with two columns `x,z` (m) into a [`Profile::Piecewise`].
///
/// Blank lines and lines starting with `#` are skipped; a first non-comment
/// line that is not numeric is taken as a header. `x` must be strictly
/// increasing. Errors carry the 1-based line number.
pub fn parse_profile_csv(text: &str) -> Result<Profile, TerrainError> {
    let mut xs = Vec::new();
    let mut zs = Vec::new();
    let mut seen_data_or_header = false;
    for (index, raw) in text.lines().enumerate() {
        let line_no = index + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let parsed: Vec<Result<f64, _>> = fields.iter().map(|f| f.parse::<f64>()).collect();
        if !seen_data_or_header && parsed.iter().all(|p| p.is_err()) {
            seen_data_or_header = true; // header line
            continue;
        }
        seen_data_or_header = true;
        if fields.len() != 2 {
            return Err(TerrainError::Csv {
                line: line_no,
                message: format!("expected 2 columns x,z, found {}", fields.len()),
            });
        }
        let mut values = [0.0; 2];
        for (k, (p, name)) in parsed.into_iter().zip(["x", "z"]).enumerate() {
            let v = p.map_err(|_| TerrainError::Csv {
                line: line_no,
                message: format!("{name} = '{}' is not a number", fields[k]),
            })?;
            if !v.is_finite() {
                return Err(TerrainError::Csv {
                    line: line_no,
                    message: format!("{name} = {v} is not finite"),
                });
            }
            values[k] = v;
        }
        if let Some(&last) = xs.last()
            && values[0] <= last
        {
            return Err(TerrainError::Csv {
                line: line_no,
                message: format!(
                    "x = {} does not increase (previous x = {last}); x must be strictly increasing",
                    values[0]
                ),
            });
        }
        xs.push(values[0]);
        zs.push(values[1]);
    }
    if xs.len() < 2 {
        return Err(TerrainError::Csv {
            line: text.lines().count().max(1),
            message: format!("a profile needs at least 2 points, found {}", xs.len()),
        });
    }
    Profile::piecewise(xs, zs)
}

/// Reads a CSV profile file and parses it with [`parse_profile_csv`]. The
/// only function of this crate that touches the file system.
pub fn read_profile_csv(path: &std::path::Path) -> Result<Profile, TerrainError> {
    let text = std::fs::read_to_string(path).map_err(|e| TerrainError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    parse_profile_csv(&text)
}

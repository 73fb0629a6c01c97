//! Ground height fields for the vehicle models (2.5D: `z = g(x, y)`).
//!
//! # Coordinates and conventions
//! World frame: `x` forward (the direction the test scenarios drive), `y` to
//! the left, `z` up; metres. A [`Terrain`] answers the height `g(x, y)` of the
//! undeformed ground and its gradient `(∂g/∂x, ∂g/∂y)`; the outward unit normal
//! follows from the gradient, `n = (−g_x, −g_y, 1)/√(1 + g_x² + g_y²)`
//! ([`normal_from_gradient`]). Angles are radians.
//!
//! # Profiles
//! [`Profile`] is a closed set of analytic profiles used by the scenarios of the
//! seeds (all `z = g(x)` except [`Profile::Split`], which puts different
//! profiles on the left (`y ≥ 0`) and right (`y < 0`) side):
//! * flat ground, a constant slope starting at `x0`;
//! * a single step (seed 002 §7.5.2: 7 cm) and a vertical wall (seed 002
//!   §6.5.1). A height field cannot hold a vertical face, so both are a linear
//!   ramp of horizontal width `edge_width` (default 1 mm, i.e. 89.4° for a 7 cm
//!   step). Vehicles that look for the *closest* point of the ground to a wheel
//!   centre (the rover does) then find the face and a horizontal normal, which is
//!   what a wheel pressing against a wall needs;
//! * a smooth round bump (seed 004 §3 EXP-3 and §5 Fig. 11: a single round
//!   rock), `z = h·(1 + cos(2π(x − xc)/L))/2` for `|x − xc| < L/2` — continuous
//!   slope, peak height `h`, base length `L`;
//! * a sinusoid `z = A·sin(2πx/λ)`;
//! * an increasing slope (seed 004 §3 EXP-1, Fig. 8: "a smooth but gradually
//!   increasing slope"): inclination `θ(x) = k·(x − x0)` for `x ≥ x0`, capped at
//!   `θmax < π/2`, so `z = −ln(cos(k(x − x0)))/k` up to the cap and a straight
//!   continuation beyond it;
//! * a piecewise-linear profile `z = g(x)` read from CSV text (columns `x,z`,
//!   strictly increasing `x`, constant extrapolation beyond the ends);
//! * a left/right split (seed 002 §7.5.1: a one-sided obstacle).
//!
//! # Maps, rocks and soils
//! * [`HeightMap`]: the ground on a regular grid (2.5D), interpolated with
//!   Keys' cubic convolution (C¹: continuous normals), edge heights
//!   continued outside the map; see its module docs;
//! * [`RockField`] and [`WithRocks`]: seeded random rocks with the
//!   size–frequency of Golombek & Rapp (1997) as smooth domes on any ground;
//! * [`SoilMap`]: a grid of soil ids, nearest-node lookup;
//! * files: the CSV grid format ([`parse_grid_csv`], [`format_grid_csv`]),
//!   8/16-bit grey PNGs and GeoTIFF DEMs ([`read_height_map`],
//!   [`read_soil_map`], placed and scaled by [`MapOptions`]).
//!
//! [`Terrain::varies_across_wheel`] tells a vehicle whether the ground can
//! change across a wheel's width (maps, rocks: yes; profiles: no), so that
//! its contact search can stay a single centre section on profiles.
//!
//! Parameters are validated ([`Profile::validate`], and every constructor);
//! a refused value is reported as a [`TerrainError`] naming it, its value and
//! the allowed range, a refused file with its name and line/column (CSV),
//! rule (PNG) or tag (GeoTIFF). Nothing here does I/O except the thin
//! readers [`read_profile_csv`], [`read_height_map`] and [`read_soil_map`].
#![forbid(unsafe_code)]

mod csv_profile;
mod grid;
mod height_map;
mod images;
mod profile;
mod rocks;
mod soil_map;

pub use csv_profile::{parse_profile_csv, read_profile_csv};
pub use grid::{Grid, format_grid_csv, parse_grid_csv};
pub use height_map::HeightMap;
pub use images::{MapOptions, read_height_map, read_soil_map};
pub use profile::{DEFAULT_EDGE_WIDTH, Profile};
pub use rocks::{Rock, RockField, RockFieldParams, WithRocks, golombek_rapp_area, golombek_rapp_q};
pub use soil_map::SoilMap;

use std::fmt::Debug;

/// A ground height field `z = g(x, y)` (SI units, world frame).
pub trait Terrain: Send + Sync + Debug {
    /// Height of the undeformed ground at `(x, y)`, m.
    fn height(&self, x: f64, y: f64) -> f64;

    /// Gradient `(∂g/∂x, ∂g/∂y)` at `(x, y)`, dimensionless.
    fn gradient(&self, x: f64, y: f64) -> (f64, f64);

    /// `(height(x, y), gradient(x, y))`, the same values bit for bit; a
    /// terrain that can evaluate both at once (a [`HeightMap`]: one cell
    /// lookup and one stencil) overrides it.
    fn height_and_gradient(&self, x: f64, y: f64) -> (f64, (f64, f64)) {
        (self.height(x, y), self.gradient(x, y))
    }

    /// Outward unit normal at `(x, y)`, from the gradient.
    fn normal(&self, x: f64, y: f64) -> [f64; 3] {
        let (gx, gy) = self.gradient(x, y);
        normal_from_gradient(gx, gy)
    }

    /// `Some(h)` if the ground is the horizontal plane `z = h` everywhere,
    /// so that a contact search may skip sampling (a fast path only: `None`,
    /// the default, is always correct and means "not known to be flat").
    fn flat_height(&self) -> Option<f64> {
        None
    }

    /// Whether the height may change across a wheel's width (along `y` in
    /// the wheel's frame), so that a contact search must look at more than
    /// the wheel's centre section. `true`, the default, is always correct;
    /// [`Profile`] answers `false` (its profiles depend on `x` only, and a
    /// [`Profile::Split`] changes side only at `y = 0`, which the vehicles'
    /// centre-section search has always handled), so that search stays
    /// bit-identical on profiles.
    fn varies_across_wheel(&self) -> bool {
        true
    }

    /// Bounds of the ground over the rectangle `[x0, x1] × [y0, y1]`
    /// (m), if the terrain can give them cheaply: a contact search uses them
    /// to prove that a section of the ground has a single closest point and
    /// skip sampling it. `None`, the default, is always correct ("no bounds
    /// known"); [`HeightMap`] answers for rectangles on the map.
    fn bounds_in(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> Option<GroundBounds> {
        let _ = (x0, y0, x1, y1);
        None
    }

    /// `(g, ∇g, g_ss)` at `(x, y)`: the height and gradient (as
    /// [`Terrain::height_and_gradient`]) and the second derivative
    /// `g_ss = dᵀ (∇²g) d` along the horizontal unit direction `d = (dx, dy)`,
    /// if the terrain has it in closed form, so that a contact search can
    /// solve for a closest point by Newton's method instead of sampling.
    /// `None`, the default, is always correct ("not available");
    /// [`Profile`] answers for a plane and a sinusoid, the profiles whose
    /// bounds ([`Terrain::bounds_in`]) can prove a single closest point.
    fn height_with_curvature(
        &self,
        x: f64,
        y: f64,
        dx: f64,
        dy: f64,
    ) -> Option<(f64, (f64, f64), f64)> {
        let _ = (x, y, dx, dy);
        None
    }
}

/// Rigorous bounds of a height field `g` over a region ([`Terrain::bounds_in`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundBounds {
    /// At most the smallest height in the region, m.
    pub z_min: f64,
    /// At least the largest height in the region, m.
    pub z_max: f64,
    /// At least the largest gradient magnitude `|∇g|` in the region.
    pub slope_max: f64,
    /// At least the largest second derivative `|d²g/ds²|` along any
    /// horizontal line (unit speed) through the region, 1/m.
    pub curvature_max: f64,
}

/// Outward unit normal `(−g_x, −g_y, 1)/√(1 + g_x² + g_y²)` of a height field
/// with gradient `(g_x, g_y)`.
pub fn normal_from_gradient(gx: f64, gy: f64) -> [f64; 3] {
    let norm = (1.0 + gx * gx + gy * gy).sqrt();
    [-gx / norm, -gy / norm, 1.0 / norm]
}

/// A terrain parameter or data file that is not physical or not readable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TerrainError {
    /// A parameter outside its allowed range.
    #[error("terrain parameter {name} = {value} is out of range: {rule}")]
    Parameter {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        rule: &'static str,
    },
    /// A malformed line of a CSV profile.
    #[error("profile CSV line {line}: {message}")]
    Csv {
        /// 1-based line number in the text.
        line: usize,
        /// What is wrong with it.
        message: String,
    },
    /// A terrain file (CSV profile, map) could not be read.
    #[error("cannot read terrain file '{path}': {message}")]
    Io {
        /// Path given.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// A malformed cell of a CSV grid (height map, soil map).
    #[error("{file}: line {line}, column {column}: {message}")]
    Grid {
        /// File name, `(text)` when parsed from text.
        file: String,
        /// 1-based line number.
        line: usize,
        /// 1-based column (field) number; 0 when the whole line is wrong.
        column: usize,
        /// What is wrong and the rule.
        message: String,
    },
    /// A PNG or TIFF image that cannot be used as a map.
    #[error("{file}: {message}")]
    Image {
        /// File name.
        file: String,
        /// What is wrong and the rule.
        message: String,
    },
    /// A GeoTIFF tag that is missing or holds a value that cannot be used.
    #[error("{file}: GeoTIFF tag {tag} ({tag_name}): {message}")]
    Tag {
        /// File name.
        file: String,
        /// TIFF tag number.
        tag: u16,
        /// Its name in the GeoTIFF specification.
        tag_name: &'static str,
        /// What is wrong (value and rule).
        message: String,
    },
}

impl TerrainError {
    /// The same error with the file name `file` filled in (the `parse_*`
    /// functions work on text and name the file `(text)`).
    pub fn in_file(self, file: &str) -> Self {
        match self {
            TerrainError::Grid {
                line,
                column,
                message,
                ..
            } => TerrainError::Grid {
                file: file.to_string(),
                line,
                column,
                message,
            },
            TerrainError::Image { message, .. } => TerrainError::Image {
                file: file.to_string(),
                message,
            },
            TerrainError::Tag {
                tag,
                tag_name,
                message,
                ..
            } => TerrainError::Tag {
                file: file.to_string(),
                tag,
                tag_name,
                message,
            },
            other => other,
        }
    }
}

/// Checks `value` is finite and satisfies `ok`, else a [`TerrainError::Parameter`].
pub(crate) fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    rule: &'static str,
) -> Result<(), TerrainError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(TerrainError::Parameter { name, value, rule })
    }
}

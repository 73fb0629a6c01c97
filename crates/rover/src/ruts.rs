//! The rut memory: what the ground remembers of the wheels that passed.
//!
//! A grid of square cells of side `cell` (m), aligned with the world axes
//! with a cell corner at the origin (cell `(i, j)` covers
//! `[i·cell, (i+1)·cell) × [j·cell, (j+1)·cell)`), holding in each cell the
//! largest sinkage the ground there has carried, m below the undeformed
//! surface (0 = virgin soil). It is what Wong's repetitive-loading law
//! needs (the soil under a second pass has been loaded to that sinkage
//! before; `contact::SoilMemory`).
//!
//! Storage is sparse: the grid is cut into tiles of `TILE × TILE` cells
//! (16 × 16, 0.32 m square at the default 2 cm), allocated where a wheel
//! first writes, kept sorted by `(j, i)` and found by binary search. A tile
//! is held through an `Arc`, so that cloning the memory (the FMI layer
//! copies the state before every communication step) copies pointers, and a
//! write clones only the tiles it touches that are still shared
//! (`Arc::make_mut`, copy on write). Depths are `f32` (1 µm resolution or
//! better below 8 m); the memory is part of [`crate::RoverState`], so
//! get/set/serialize state round-trip bit for bit.
//!
//! **Writing** ([`RutMemory::press`]): after every accepted internal step,
//! each wheel in contact marks the strip its width covers at its lowest
//! point (the line across the wheel through the deepest contact point, from
//! one edge of the tread to the other, sampled every half cell) with its
//! sinkage: each cell keeps the maximum of what it held and the new value.
//! The wheel moves far less than a cell per internal step (MER at 2 ms and
//! 5 cm/s: 0.1 mm), so the strips of successive steps cover the track
//! without gaps.
//!
//! **Reading** ([`RutMemory::depth_at`]): bilinear between the cell
//! centres (continuous in position, so that the contact force does not
//! jump where a wheel crosses a cell edge); cells never written read 0.
//! The contact law of a moving wheel is given the memory under it read
//! 2.5 cells ahead of its lowest point along its travel, clear of the strip
//! it pressed itself (`Rover::rut_reading` in `model.rs` says why); the
//! `rut_depth` output reads at the point.
#![allow(clippy::cast_possible_truncation)]

use std::sync::Arc;

use serde::{Deserialize, Serialize};

/// Cells per tile side.
pub const TILE: usize = 16;
const TILE_I: i64 = TILE as i64;

/// Largest `|x|`, `|y|` the rut grid accepts, m (cell indices stay far
/// inside `i32`; beyond it a wheel leaves no rut).
const MAX_COORD: f64 = 1e6;

/// One allocated tile of the rut grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RutTile {
    /// Tile column (`floor(x / (TILE·cell))`).
    pub i: i32,
    /// Tile row (`floor(y / (TILE·cell))`).
    pub j: i32,
    /// Largest sinkage carried per cell, m, row-major (`TILE` cells along x
    /// per row, rows increasing in y).
    #[serde(with = "shared_cells")]
    pub depth: Arc<Vec<f32>>,
}

/// Serde for the shared cell arrays: the values, as a sequence (the `Arc`
/// is a sharing detail, not data).
mod shared_cells {
    use std::sync::Arc;

    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &Arc<Vec<f32>>, s: S) -> Result<S::Ok, S::Error> {
        v.as_slice().serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Arc<Vec<f32>>, D::Error> {
        let v = Vec::<f32>::deserialize(d)?;
        if v.len() != super::TILE * super::TILE {
            return Err(serde::de::Error::invalid_length(
                v.len(),
                &"a rut tile of TILE x TILE = 256 cells",
            ));
        }
        Ok(Arc::new(v))
    }
}

/// The rut memory of a rover run (see the module docs). Empty and with
/// `cell = 0` when ruts are off.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RutMemory {
    /// Cell side, m (0: ruts off).
    pub cell: f64,
    /// Allocated tiles, sorted by `(j, i)`.
    pub tiles: Vec<RutTile>,
}

impl RutMemory {
    /// An empty memory of cell side `cell` (m, > 0).
    pub fn new(cell: f64) -> RutMemory {
        RutMemory {
            cell,
            tiles: Vec::new(),
        }
    }

    /// Whether the memory records anything (`cell > 0`).
    pub fn is_on(&self) -> bool {
        self.cell > 0.0
    }

    /// Bytes held by the allocated tiles (their depth arrays and records).
    pub fn bytes(&self) -> usize {
        self.tiles.len() * (TILE * TILE * std::mem::size_of::<f32>() + size_of::<RutTile>())
    }

    fn find(&self, i: i32, j: i32) -> Result<usize, usize> {
        self.tiles.binary_search_by(|t| (t.j, t.i).cmp(&(j, i)))
    }

    /// The stored depth of cell `(ci, cj)`, m (0 if never written).
    pub fn cell_depth(&self, ci: i64, cj: i64) -> f64 {
        let (ti, tj) = (ci.div_euclid(TILE_I), cj.div_euclid(TILE_I));
        let (Ok(ti), Ok(tj)) = (i32::try_from(ti), i32::try_from(tj)) else {
            return 0.0;
        };
        match self.find(ti, tj) {
            Ok(k) => {
                let (li, lj) = (ci.rem_euclid(TILE_I), cj.rem_euclid(TILE_I));
                f64::from(self.tiles[k].depth[(lj * TILE_I + li) as usize])
            }
            Err(_) => 0.0,
        }
    }

    /// Index of the cell holding `(x, y)`; `None` off the grid or with
    /// ruts off.
    pub fn cell_of(&self, x: f64, y: f64) -> Option<(i64, i64)> {
        if !(self.is_on() && x.abs() < MAX_COORD && y.abs() < MAX_COORD) {
            return None;
        }
        Some((
            (x / self.cell).floor() as i64,
            (y / self.cell).floor() as i64,
        ))
    }

    /// The remembered depth at `(x, y)`, m: bilinear between the centres
    /// of the four nearest cells (0 with ruts off or far off the grid).
    pub fn depth_at(&self, x: f64, y: f64) -> f64 {
        if !self.is_on() || self.tiles.is_empty() || !(x.abs() < MAX_COORD && y.abs() < MAX_COORD) {
            return 0.0;
        }
        let u = x / self.cell - 0.5;
        let v = y / self.cell - 0.5;
        let (i0, j0) = (u.floor(), v.floor());
        let (fu, fv) = (u - i0, v - j0);
        let (i0, j0) = (i0 as i64, j0 as i64);
        let (li, lj) = (i0.rem_euclid(TILE_I), j0.rem_euclid(TILE_I));
        let (d00, d10, d01, d11) = if li + 1 < TILE_I && lj + 1 < TILE_I {
            // the four cells in one tile (all but 31 of its 256 positions):
            // one tile search instead of four, the same values
            let tile = i32::try_from(i0.div_euclid(TILE_I))
                .ok()
                .zip(i32::try_from(j0.div_euclid(TILE_I)).ok())
                .and_then(|(ti, tj)| self.find(ti, tj).ok());
            match tile {
                Some(k) => {
                    let d = &self.tiles[k].depth;
                    let at = |a: i64, b: i64| f64::from(d[((lj + b) * TILE_I + li + a) as usize]);
                    (at(0, 0), at(1, 0), at(0, 1), at(1, 1))
                }
                None => (0.0, 0.0, 0.0, 0.0),
            }
        } else {
            (
                self.cell_depth(i0, j0),
                self.cell_depth(i0 + 1, j0),
                self.cell_depth(i0, j0 + 1),
                self.cell_depth(i0 + 1, j0 + 1),
            )
        };
        (d00 * (1.0 - fu) + d10 * fu) * (1.0 - fv) + (d01 * (1.0 - fu) + d11 * fu) * fv
    }

    /// Raises cell `(ci, cj)` to at least `depth` (m), allocating its tile.
    pub fn raise_cell(&mut self, ci: i64, cj: i64, depth: f64) {
        self.raise_cell_near(ci, cj, depth, &mut None);
    }

    /// [`RutMemory::raise_cell`], with `near` the last tile written
    /// (`(i, j, index)`), so that successive cells of a strip in the same
    /// tile skip its search.
    fn raise_cell_near(
        &mut self,
        ci: i64,
        cj: i64,
        depth: f64,
        near: &mut Option<(i32, i32, usize)>,
    ) {
        let (ti, tj) = (ci.div_euclid(TILE_I), cj.div_euclid(TILE_I));
        let (Ok(ti), Ok(tj)) = (i32::try_from(ti), i32::try_from(tj)) else {
            return;
        };
        let k = match *near {
            Some((i, j, k)) if (i, j) == (ti, tj) => k,
            _ => match self.find(ti, tj) {
                Ok(k) => k,
                Err(k) => {
                    self.tiles.insert(
                        k,
                        RutTile {
                            i: ti,
                            j: tj,
                            depth: Arc::new(vec![0.0; TILE * TILE]),
                        },
                    );
                    k
                }
            },
        };
        *near = Some((ti, tj, k));
        let (li, lj) = (ci.rem_euclid(TILE_I), cj.rem_euclid(TILE_I));
        let slot = (lj * TILE_I + li) as usize;
        let d = depth as f32;
        if self.tiles[k].depth[slot] < d {
            Arc::make_mut(&mut self.tiles[k].depth)[slot] = d;
        }
    }

    /// Marks the strip from `(x, y) − (b/2)·(lx, ly)` to
    /// `(x, y) + (b/2)·(lx, ly)` (`(lx, ly)` the unit horizontal axle
    /// direction, `b` the wheel width) with `depth` (m): every cell the
    /// strip crosses (sampled every half cell) keeps the larger of its value
    /// and `depth`. Non-positive or non-finite depths write nothing.
    pub fn press(&mut self, x: f64, y: f64, lateral: [f64; 2], width: f64, depth: f64) {
        if !(self.is_on() && depth.is_finite() && depth > 0.0) {
            return;
        }
        let n = ((width / (0.5 * self.cell)).ceil() as usize).max(1);
        let mut last = None;
        // the tile last written (a strip crosses one or two tiles)
        let mut near = None;
        for k in 0..=n {
            let o = -0.5 * width + width * k as f64 / n as f64;
            let Some(c) = self.cell_of(x + o * lateral[0], y + o * lateral[1]) else {
                continue;
            };
            if last != Some(c) {
                self.raise_cell_near(c.0, c.1, depth, &mut near);
                last = Some(c);
            }
        }
    }

    /// The dense grid of the written part: `(x0, y0, nx, ny, depth)` with
    /// cell centres at `x0 + i·cell`, `y0 + j·cell` and `depth[j·nx + i]`
    /// (m), over the bounding box of the allocated tiles; `None` if nothing
    /// was written.
    pub fn dense(&self) -> Option<(f64, f64, usize, usize, Vec<f64>)> {
        let (imin, imax) = self.tiles.iter().fold(None, |acc: Option<(i32, i32)>, t| {
            Some(acc.map_or((t.i, t.i), |(a, b)| (a.min(t.i), b.max(t.i))))
        })?;
        let jmin = self.tiles.first()?.j;
        let jmax = self.tiles.last()?.j;
        let nx = (i64::from(imax - imin) + 1) as usize * TILE;
        let ny = (i64::from(jmax - jmin) + 1) as usize * TILE;
        let ci0 = i64::from(imin) * TILE_I;
        let cj0 = i64::from(jmin) * TILE_I;
        let mut z = vec![0.0; nx * ny];
        for t in &self.tiles {
            let oi = (i64::from(t.i) * TILE_I - ci0) as usize;
            let oj = (i64::from(t.j) * TILE_I - cj0) as usize;
            for lj in 0..TILE {
                for li in 0..TILE {
                    z[(oj + lj) * nx + oi + li] = f64::from(t.depth[lj * TILE + li]);
                }
            }
        }
        Some((
            (ci0 as f64 + 0.5) * self.cell,
            (cj0 as f64 + 0.5) * self.cell,
            nx,
            ny,
            z,
        ))
    }

    /// The largest depth anywhere, m.
    pub fn max_depth(&self) -> f64 {
        self.tiles
            .iter()
            .flat_map(|t| t.depth.iter())
            .fold(0.0f64, |m, &d| m.max(f64::from(d)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pressed_strip_covers_the_wheel_width_and_keeps_the_maximum() {
        let mut m = RutMemory::new(0.02);
        m.press(1.0, 0.505, [0.0, 1.0], 0.16, 0.01);
        // y = 0.425 .. 0.585 at x = 1.0: cells 21..=29 of column 50
        let col = 50;
        let written: Vec<i64> = (15..35).filter(|&j| m.cell_depth(col, j) > 0.0).collect();
        assert_eq!(written, (21..=29).collect::<Vec<_>>(), "{written:?}");
        m.press(1.0, 0.505, [0.0, 1.0], 0.16, 0.005);
        assert_eq!(
            m.cell_depth(col, 25),
            f64::from(0.01f32),
            "a shallower pass keeps the rut"
        );
        m.press(1.0, 0.505, [0.0, 1.0], 0.16, 0.02);
        assert_eq!(m.cell_depth(col, 25), f64::from(0.02f32));
        // bilinear reading: at a cell centre the cell's value, halfway to
        // an unwritten neighbour half of it
        assert!((m.depth_at(1.01, 0.51) - f64::from(0.02f32)).abs() < 1e-12);
        assert!((m.depth_at(1.02, 0.51) - 0.5 * f64::from(0.02f32)).abs() < 1e-9);
        assert_eq!(m.depth_at(5.0, 5.0), 0.0);
        // cells 50, 21..29: one tile (3, 1)
        assert_eq!(m.tiles.len(), 1);
        assert_eq!((m.tiles[0].i, m.tiles[0].j), (3, 1));
    }

    #[test]
    fn negative_coordinates_and_the_dense_grid_agree_with_the_cells() {
        let mut m = RutMemory::new(0.05);
        m.raise_cell(-1, -1, 0.03);
        m.raise_cell(20, 3, 0.01);
        let (x0, y0, nx, ny, z) = m.dense().unwrap();
        // tiles (-1, -1) and (1, 0): 3 x 2 tiles
        assert_eq!((nx, ny), (3 * TILE, 2 * TILE));
        assert!((x0 - (-16.0 + 0.5) * 0.05).abs() < 1e-12);
        assert!((y0 - (-16.0 + 0.5) * 0.05).abs() < 1e-12);
        let at = |ci: i64, cj: i64| z[((cj + 16) as usize) * nx + (ci + 16) as usize];
        assert_eq!(at(-1, -1), f64::from(0.03f32));
        assert_eq!(at(20, 3), f64::from(0.01f32));
        assert_eq!(m.max_depth(), f64::from(0.03f32));
        assert_eq!(z.iter().filter(|&&d| d > 0.0).count(), 2);
        assert_eq!(m.bytes(), 2 * (TILE * TILE * 4 + size_of::<RutTile>()));
    }

    #[test]
    fn a_clone_shares_tiles_until_one_is_written() {
        let mut a = RutMemory::new(0.02);
        a.press(0.0, 0.0, [0.0, 1.0], 0.1, 0.01);
        let b = a.clone();
        assert!(Arc::ptr_eq(&a.tiles[0].depth, &b.tiles[0].depth));
        a.press(0.0, 0.0, [0.0, 1.0], 0.1, 0.02);
        assert!(!Arc::ptr_eq(&a.tiles[0].depth, &b.tiles[0].depth));
        assert_eq!(b.cell_depth(0, 0), f64::from(0.01f32));
        assert_eq!(a.cell_depth(0, 0), f64::from(0.02f32));
    }
}

//! A height map: the ground on a regular grid, interpolated C¹.
//!
//! # Interpolation
//! Keys' cubic convolution (R. G. Keys, "Cubic convolution interpolation
//! for digital image processing", IEEE Trans. ASSP 29(6), 1153–1160, 1981)
//! with his parameter `a = −1/2`, applied in `x` and `y` (tensor product):
//! on a cell, with `t ∈ [0, 1)` the position in the cell and `p₋₁ … p₂` four
//! nodes in a row,
//!
//! `g(t) = ½[2p₀ + (p₁ − p₋₁)t + (2p₋₁ − 5p₀ + 4p₁ − p₂)t² + (3p₀ − p₋₁ − 3p₁ + p₂)t³]`
//!
//! (on a uniform grid this is the Catmull–Rom spline). Why
//! this one: it interpolates the nodes, its kernel is C¹ so heights *and*
//! gradients are continuous across cell edges (bilinear interpolation has
//! gradient jumps at every edge, which the rover's implicit integrator and
//! contact Jacobians see as kinks in the normal), it reproduces polynomials
//! up to degree 2 exactly (Keys: third-order accurate), and it needs
//! only the 4 × 4 neighbouring nodes, so [`Terrain::height`] and
//! [`Terrain::gradient`] cost O(1): 16 multiply–adds after the cell lookup.
//! At the map's edges the missing outer nodes are Keys' boundary condition,
//! `p₋₁ = 3p₀ − 3p₁ + p₂` (and the mirror at the far edge),
//! which keeps the quadratic reproduction up to the edge; a map only 2
//! nodes wide uses the linear `p₋₁ = 2p₀ − p₁`. These outer nodes are
//! computed once, at construction, into a padded copy of the grid.
//!
//! # Bounds ([`Terrain::bounds_in`])
//! For rectangles on the map, rigorous bounds of the interpolant are read
//! from per-block summaries of the nodes (blocks of [`BLOCK`] × [`BLOCK`]
//! cells, over the nodes of their cells' 4 × 4 stencils), from the Keys
//! weights: `Σ|wᵢ(t)| ≤ 5/4`, so the tensor-product weights' negative part
//! sums to at most `((5/4)² − 1)/2 = 9/32` and the height lies within
//! `[m − (9/32)(M − m), M + (9/32)(M − m)]` of the nodes' range `[m, M]`;
//! `g'(t) = Σ w'ᵢ pᵢ` is a combination of the first differences with
//! coefficients of absolute sum at most 3/2, `g''(t)` of the second
//! differences with at most 3 (`|2 − 3t| + |3t − 1|`), and the mixed
//! derivative of the mixed differences with at most `(3/2)²` (the
//! constants are maxima over `t ∈ [0, 1]` of the weights' derivatives
//! above). So `|∂g/∂x| ≤ (5/4)(3/2)·Dx/cell`, `|∂²g/∂x²| ≤ (5/4)·3·D2x/cell²`,
//! `|∂²g/∂x∂y| ≤ (3/2)²·Dxy/cell²`, with `Dx`, `D2x`, `Dxy` the largest first,
//! second and mixed node differences of the block; along a horizontal unit
//! direction `d²g/ds² ≤ |gxx| + |gyy| + |gxy|`. 32 bytes per block (64
//! cells): 0.5 byte per node.
//!
//! # Out of the map
//! Outside `x_range() × y_range()` the height is that of the nearest point
//! of the map's edge (the coordinates are clamped: the edge heights
//! continue outward), and the gradient component across the edge is zero
//! (the along-edge component continues). The height is thus continuous
//! everywhere; the gradient jumps at the edge where the map is not level
//! across it. [`HeightMap::contains`] tells whether a point is on the map,
//! so a caller that must not leave it can check.

use std::fmt;

use crate::grid::Lattice;
use crate::{Grid, GroundBounds, Terrain, TerrainError, check};

/// The ground on a regular square grid: `z[j*nx + i]` at
/// `(x0 + i·cell, y0 + j·cell)`, interpolated with Keys' cubic convolution
/// (module docs).
#[derive(Clone)]
pub struct HeightMap {
    at: Lattice,
    /// `(nx + 2) × (ny + 2)` nodes: the map with one ring of outer nodes
    /// (Keys' boundary condition), row by row.
    padded: Vec<f64>,
    /// Per block of `BLOCK × BLOCK` cells, row by row: the interpolant's
    /// bounds `[z_min, z_max, slope_max, curvature_max]` (module docs).
    blocks: Vec<[f64; 4]>,
    /// Blocks along x.
    blocks_x: usize,
    /// Padded row width, `nx + 2`.
    w: usize,
    /// `(nx − 1, ny − 1)` as f64: the far edges in node units.
    last: (f64, f64),
}

/// Cells per side of a bounds block (module docs, "Bounds").
const BLOCK: usize = 8;

/// The bounds of the interpolant on the cells whose stencils use the padded
/// nodes `[i0, i1] × [j0, j1]` (row width `w`; module docs, "Bounds").
fn block_bounds(
    padded: &[f64],
    w: usize,
    (i0, i1): (usize, usize),
    (j0, j1): (usize, usize),
    inv_cell: f64,
) -> [f64; 4] {
    let at = |i: usize, j: usize| padded[j * w + i];
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut dx, mut dy, mut d2x, mut d2y, mut dxy) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for j in j0..=j1 {
        for i in i0..=i1 {
            let p = at(i, j);
            lo = lo.min(p);
            hi = hi.max(p);
            if i < i1 {
                dx = dx.max((at(i + 1, j) - p).abs());
                if j < j1 {
                    dxy = dxy.max((at(i + 1, j + 1) - at(i + 1, j) - at(i, j + 1) + p).abs());
                }
            }
            if j < j1 {
                dy = dy.max((at(i, j + 1) - p).abs());
            }
            if i + 1 < i1 {
                d2x = d2x.max((at(i + 2, j) - 2.0 * at(i + 1, j) + p).abs());
            }
            if j + 1 < j1 {
                d2y = d2y.max((at(i, j + 2) - 2.0 * at(i, j + 1) + p).abs());
            }
        }
    }
    // the weights' constants (module docs), and a relative margin of 1e-9
    // for rounding
    let over = 9.0 / 32.0 * (hi - lo);
    let margin = 1.0 + 1e-9;
    let gx = 1.25 * 1.5 * dx * inv_cell;
    let gy = 1.25 * 1.5 * dy * inv_cell;
    let k = (1.25 * 3.0 * (d2x + d2y) + 2.25 * dxy) * inv_cell * inv_cell;
    let slack = 1e-9 * (1.0 + lo.abs().max(hi.abs()));
    [
        lo - over * margin - slack,
        hi + over * margin + slack,
        gx.hypot(gy) * margin,
        k * margin,
    ]
}

impl fmt::Debug for HeightMap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("HeightMap")
            .field("nodes", &self.at)
            .finish_non_exhaustive()
    }
}

/// Largest number of nodes a map may have (2²⁸ ≈ 268 M, 2 GiB of f64).
const MAX_NODES: usize = 1 << 28;

/// The outer node beyond `p0` (with `p1`, `p2` further in): Keys' boundary
/// condition, or linear when only 2 nodes exist.
fn outer(p0: f64, p1: f64, p2: Option<f64>) -> f64 {
    match p2 {
        Some(p2) => 3.0 * p0 - 3.0 * p1 + p2,
        None => 2.0 * p0 - p1,
    }
}

/// Keys' weights (a = −1/2) of `p₋₁ … p₂` at `t`, and their derivatives in `t`.
#[inline(always)]
fn weights(t: f64) -> ([f64; 4], [f64; 4]) {
    let t2 = t * t;
    (
        weights_only(t),
        [
            0.5 * (-1.0 + 4.0 * t - 3.0 * t2),
            0.5 * (-10.0 * t + 9.0 * t2),
            0.5 * (1.0 + 8.0 * t - 9.0 * t2),
            0.5 * (3.0 * t2 - 2.0 * t),
        ],
    )
}

#[inline(always)]
fn weights_only(t: f64) -> [f64; 4] {
    let t2 = t * t;
    let t3 = t2 * t;
    [
        0.5 * (-t + 2.0 * t2 - t3),
        0.5 * (2.0 - 5.0 * t2 + 3.0 * t3),
        0.5 * (t + 4.0 * t2 - 3.0 * t3),
        0.5 * (t3 - t2),
    ]
}

impl HeightMap {
    /// A map of `nx × ny` nodes (each ≥ 2) spaced `cell` (m, > 0), node
    /// `(i, j)` at `(x0 + i·cell, y0 + j·cell)` with height `z[j*nx + i]`
    /// (m, finite).
    pub fn new(
        x0: f64,
        y0: f64,
        cell: f64,
        nx: usize,
        ny: usize,
        z: Vec<f64>,
    ) -> Result<Self, TerrainError> {
        let at = Lattice::new(
            &["map x0", "map y0", "map cell", "map nx", "map ny"],
            (x0, y0, cell),
            (nx, ny),
            2,
        )?;
        check(
            "map nodes (nx * ny)",
            (nx as f64) * (ny as f64),
            nx.checked_mul(ny).is_some_and(|n| n <= MAX_NODES),
            "<= 2^28 nodes",
        )?;
        if z.len() != nx * ny {
            return Err(TerrainError::Parameter {
                name: "map z (number of heights)",
                value: z.len() as f64,
                rule: "nx * ny heights",
            });
        }
        for &v in &z {
            check("map z", v, true, "finite")?;
        }
        let w = nx + 2;
        let mut padded = vec![0.0; w * (ny + 2)];
        for j in 0..ny {
            let row = &z[j * nx..(j + 1) * nx];
            let p = &mut padded[(j + 1) * w..(j + 2) * w];
            p[1..=nx].copy_from_slice(row);
            p[0] = outer(row[0], row[1], row.get(2).copied());
            p[nx + 1] = outer(row[nx - 1], row[nx - 2], nx.checked_sub(3).map(|k| row[k]));
        }
        // Outer rows (including the corners) from the padded columns.
        for i in 0..w {
            let at = |j: usize| padded[j * w + i];
            let below = outer(at(1), at(2), (ny >= 3).then(|| at(3)));
            let above = outer(at(ny), at(ny - 1), (ny >= 3).then(|| at(ny - 2)));
            padded[i] = below;
            padded[(ny + 1) * w + i] = above;
        }
        // bounds per block: block (bx, by) holds cells i in
        // [BLOCK·bx, BLOCK·bx + BLOCK) (cells 0 ..= nx − 2), whose stencils
        // use the padded nodes i ..= i + 3
        let cells_x = nx - 1;
        let cells_y = ny - 1;
        let blocks_x = cells_x.div_ceil(BLOCK);
        let blocks_y = cells_y.div_ceil(BLOCK);
        let mut blocks = Vec::with_capacity(blocks_x * blocks_y);
        for by in 0..blocks_y {
            for bx in 0..blocks_x {
                let ci1 = (BLOCK * bx + BLOCK).min(cells_x) - 1;
                let cj1 = (BLOCK * by + BLOCK).min(cells_y) - 1;
                blocks.push(block_bounds(
                    &padded,
                    w,
                    (BLOCK * bx, ci1 + 3),
                    (BLOCK * by, cj1 + 3),
                    at.inv_cell,
                ));
            }
        }
        Ok(Self {
            at,
            padded,
            blocks,
            blocks_x,
            w,
            last: ((nx - 1) as f64, (ny - 1) as f64),
        })
    }

    /// The map of a [`Grid`] (its values are heights, m).
    pub fn from_grid(grid: Grid) -> Result<Self, TerrainError> {
        Self::new(grid.x0, grid.y0, grid.cell, grid.nx, grid.ny, grid.values)
    }

    /// Whether `(x, y)` lies on the map (edges included).
    pub fn contains(&self, x: f64, y: f64) -> bool {
        let (xa, xb) = self.x_range();
        let (ya, yb) = self.y_range();
        (xa..=xb).contains(&x) && (ya..=yb).contains(&y)
    }

    /// `(x of the first column, x of the last column)`, m.
    pub fn x_range(&self) -> (f64, f64) {
        self.at.node_x_range()
    }

    /// `(y of the first row, y of the last row)`, m.
    pub fn y_range(&self) -> (f64, f64) {
        self.at.node_y_range()
    }

    /// Node spacing, m.
    pub fn cell(&self) -> f64 {
        self.at.cell
    }

    /// Number of nodes along `x`.
    pub fn nx(&self) -> usize {
        self.at.nx
    }

    /// Number of nodes along `y`.
    pub fn ny(&self) -> usize {
        self.at.ny
    }

    /// Height of node `(i, j)`, m (`i < nx`, `j < ny`).
    pub fn node(&self, i: usize, j: usize) -> f64 {
        assert!(
            i < self.at.nx && j < self.at.ny,
            "node ({i}, {j}) outside the map"
        );
        self.padded[(j + 1) * (self.at.nx + 2) + i + 1]
    }

    /// The map as a [`Grid`] of its node heights.
    pub fn to_grid(&self) -> Grid {
        let mut values = Vec::with_capacity(self.at.nx * self.at.ny);
        for j in 0..self.at.ny {
            let start = (j + 1) * (self.at.nx + 2) + 1;
            values.extend_from_slice(&self.padded[start..start + self.at.nx]);
        }
        Grid {
            x0: self.at.x0,
            y0: self.at.y0,
            cell: self.at.cell,
            nx: self.at.nx,
            ny: self.at.ny,
            values,
        }
    }

    /// Bytes of heap memory the map holds.
    pub fn heap_bytes(&self) -> usize {
        self.padded.capacity() * std::mem::size_of::<f64>()
            + self.blocks.capacity() * std::mem::size_of::<[f64; 4]>()
    }

    /// Cell index and position in the cell along one axis, with the clamp
    /// to the map: `(index of p₀, t, inside)`; `inside` is false where the
    /// coordinate was clamped (the derivative across the edge is then zero).
    /// `u` is in node units from the first node, `last = n − 1` (as f64).
    #[inline(always)]
    fn locate(u: f64, last: f64, n: usize) -> (usize, f64, bool) {
        if u >= 0.0 && u < last {
            // floor: 0 <= u < n − 1 < 2^28, so the conversion is exact and
            // i64 converts in one instruction each way (usize does not)
            let i = u as i64;
            (i as usize, u - i as f64, true)
        } else if u >= last {
            // On or beyond the far edge: the last cell at t = 1 is the last
            // node; use cell n - 2 with t = 1.
            (n - 2, 1.0, u == last)
        } else if u.is_nan() {
            (0, f64::NAN, true)
        } else {
            (0, 0.0, false)
        }
    }

    /// The cell of `(x, y)`: `(i, tx, inside x)`, `(j, ty, inside y)`.
    #[inline(always)]
    fn cell_of(&self, x: f64, y: f64) -> ((usize, f64, bool), (usize, f64, bool)) {
        (
            Self::locate((x - self.at.x0) * self.at.inv_cell, self.last.0, self.at.nx),
            Self::locate((y - self.at.y0) * self.at.inv_cell, self.last.1, self.at.ny),
        )
    }

    /// The 4 × 4 padded nodes of the stencil of cell `(i, j)`: row `b` is
    /// nodes `(i − 1 … i + 2, j − 1 + b)`, read from one slice of the grid.
    #[inline(always)]
    fn stencil(&self, i: usize, j: usize) -> [[f64; 4]; 4] {
        let w = self.w;
        // padded index of node (i - 1 + a, j - 1 + b) is (j + b) * w + i + a
        let start = j * w + i;
        let p = &self.padded[start..start + 3 * w + 4];
        let row = |b: usize| -> [f64; 4] {
            let r = &p[b * w..b * w + 4];
            [r[0], r[1], r[2], r[3]]
        };
        [row(0), row(1), row(2), row(3)]
    }
}

/// `Σ wₐ rₐ`, left to right (the order every evaluation below keeps, so
/// that height, gradient and both together agree bit for bit).
#[inline(always)]
fn along(w: &[f64; 4], r: &[f64; 4]) -> f64 {
    w[0] * r[0] + w[1] * r[1] + w[2] * r[2] + w[3] * r[3]
}

impl Terrain for HeightMap {
    /// The bounds over a rectangle on the map (module docs, "Bounds");
    /// `None` for a rectangle not entirely on it (beyond the edges the
    /// clamped heights are not the interpolant) or not finite.
    fn bounds_in(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> Option<GroundBounds> {
        if !(x0 <= x1 && y0 <= y1 && self.contains(x0, y0) && self.contains(x1, y1)) {
            return None;
        }
        let cell_of = |v: f64, o: f64, n: usize| {
            // the cell holding v (the last cell for the far edge)
            (((v - o) * self.at.inv_cell) as usize).min(n - 2)
        };
        let (i0, i1) = (
            cell_of(x0, self.at.x0, self.at.nx) / BLOCK,
            cell_of(x1, self.at.x0, self.at.nx) / BLOCK,
        );
        let (j0, j1) = (
            cell_of(y0, self.at.y0, self.at.ny) / BLOCK,
            cell_of(y1, self.at.y0, self.at.ny) / BLOCK,
        );
        let mut b = [f64::INFINITY, f64::NEG_INFINITY, 0.0f64, 0.0f64];
        for j in j0..=j1 {
            for q in &self.blocks[j * self.blocks_x + i0..=j * self.blocks_x + i1] {
                b = [
                    b[0].min(q[0]),
                    b[1].max(q[1]),
                    b[2].max(q[2]),
                    b[3].max(q[3]),
                ];
            }
        }
        Some(GroundBounds {
            z_min: b[0],
            z_max: b[1],
            slope_max: b[2],
            curvature_max: b[3],
        })
    }

    fn height(&self, x: f64, y: f64) -> f64 {
        let ((i, tx, _), (j, ty, _)) = self.cell_of(x, y);
        let wx = weights_only(tx);
        let wy = weights_only(ty);
        let s = self.stencil(i, j);
        let mut h = 0.0;
        for b in 0..4 {
            h += wy[b] * along(&wx, &s[b]);
        }
        h
    }

    fn gradient(&self, x: f64, y: f64) -> (f64, f64) {
        self.height_and_gradient(x, y).1
    }

    /// Both from one stencil, bit for bit [`Terrain::height`] and
    /// [`Terrain::gradient`] (the same sums in the same order).
    fn height_and_gradient(&self, x: f64, y: f64) -> (f64, (f64, f64)) {
        let ((i, tx, in_x), (j, ty, in_y)) = self.cell_of(x, y);
        let (wx, dx) = weights(tx);
        let (wy, dy) = weights(ty);
        let s = self.stencil(i, j);
        let (mut h, mut gx, mut gy) = (0.0, 0.0, 0.0);
        for b in 0..4 {
            let a = along(&wx, &s[b]);
            h += wy[b] * a;
            gx += wy[b] * along(&dx, &s[b]);
            gy += dy[b] * a;
        }
        (
            h,
            (
                if in_x { gx * self.at.inv_cell } else { 0.0 },
                if in_y { gy * self.at.inv_cell } else { 0.0 },
            ),
        )
    }
}

//! The map's look-ups (`height`, `gradient`, `height_and_gradient`)
//! against the former code path, rebuilt here from the module docs'
//! formulas on the nodes (`HeightMap::node`, the Keys boundary nodes
//! computed on demand, not from the map's padded copy): the same values bit
//! for bit, on the map, on its edges and corners, outside it and at NaN,
//! and on maps 2 and 3 nodes wide (the linear and Keys boundary rules).

use terrain::{HeightMap, Terrain};

/// The former evaluation: nodes with their outer ring computed on demand,
/// the cell by `floor` through `usize`, the weights and sums written out.
struct Former<'a> {
    m: &'a HeightMap,
    x0: f64,
    y0: f64,
    inv_cell: f64,
}

fn outer(p0: f64, p1: f64, p2: Option<f64>) -> f64 {
    match p2 {
        Some(p2) => 3.0 * p0 - 3.0 * p1 + p2,
        None => 2.0 * p0 - p1,
    }
}

impl Former<'_> {
    fn new(m: &HeightMap) -> Former<'_> {
        Former {
            m,
            x0: m.x_range().0,
            y0: m.y_range().0,
            inv_cell: 1.0 / m.cell(),
        }
    }

    /// Node `(i, j)`, `i` in `−1 ..= nx`, `j` in `−1 ..= ny`: columns
    /// first (Keys' rule along each row), then the outer rows from them.
    fn p(&self, i: isize, j: isize) -> f64 {
        let (nx, ny) = (self.m.nx() as isize, self.m.ny() as isize);
        let col = |i: isize, j: isize| -> f64 {
            let z = |k: isize| self.m.node(k as usize, j as usize);
            if i < 0 {
                outer(z(0), z(1), (nx >= 3).then(|| z(2)))
            } else if i >= nx {
                outer(z(nx - 1), z(nx - 2), (nx >= 3).then(|| z(nx - 3)))
            } else {
                z(i)
            }
        };
        if j < 0 {
            outer(col(i, 0), col(i, 1), (ny >= 3).then(|| col(i, 2)))
        } else if j >= ny {
            outer(
                col(i, ny - 1),
                col(i, ny - 2),
                (ny >= 3).then(|| col(i, ny - 3)),
            )
        } else {
            col(i, j)
        }
    }

    fn locate(u: f64, n: usize) -> (usize, f64, bool) {
        let last = (n - 1) as f64;
        if u >= 0.0 && u < last {
            let i = u.floor() as usize;
            (i, u - i as f64, true)
        } else if u >= last {
            (n - 2, 1.0, u == last)
        } else if u.is_nan() {
            (0, f64::NAN, true)
        } else {
            (0, 0.0, false)
        }
    }

    fn w(t: f64) -> [f64; 4] {
        let (t2, t3) = (t * t, t * t * t);
        [
            0.5 * (-t + 2.0 * t2 - t3),
            0.5 * (2.0 - 5.0 * t2 + 3.0 * t3),
            0.5 * (t + 4.0 * t2 - 3.0 * t3),
            0.5 * (t3 - t2),
        ]
    }

    fn dw(t: f64) -> [f64; 4] {
        let t2 = t * t;
        [
            0.5 * (-1.0 + 4.0 * t - 3.0 * t2),
            0.5 * (-10.0 * t + 9.0 * t2),
            0.5 * (1.0 + 8.0 * t - 9.0 * t2),
            0.5 * (3.0 * t2 - 2.0 * t),
        ]
    }

    /// `(h, gx, gy)`.
    fn eval(&self, x: f64, y: f64) -> (f64, f64, f64) {
        let (i, tx, in_x) = Self::locate((x - self.x0) * self.inv_cell, self.m.nx());
        let (j, ty, in_y) = Self::locate((y - self.y0) * self.inv_cell, self.m.ny());
        let (wx, dx, wy, dy) = (Self::w(tx), Self::dw(tx), Self::w(ty), Self::dw(ty));
        let (mut h, mut gx, mut gy) = (0.0, 0.0, 0.0);
        for b in 0..4 {
            let r: Vec<f64> = (0..4)
                .map(|a| self.p(i as isize - 1 + a, j as isize - 1 + b as isize))
                .collect();
            let along = wx[0] * r[0] + wx[1] * r[1] + wx[2] * r[2] + wx[3] * r[3];
            let deriv = dx[0] * r[0] + dx[1] * r[1] + dx[2] * r[2] + dx[3] * r[3];
            h += wy[b] * along;
            gx += wy[b] * deriv;
            gy += dy[b] * along;
        }
        (
            h,
            if in_x { gx * self.inv_cell } else { 0.0 },
            if in_y { gy * self.inv_cell } else { 0.0 },
        )
    }
}

fn rough(nx: usize, ny: usize, cell: f64) -> HeightMap {
    let mut seed = 0x1234_5678_9abc_def1_u64;
    let z = (0..nx * ny)
        .map(|k| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let (x, y) = ((k % nx) as f64 * cell, (k / nx) as f64 * cell);
            0.05 * (x / 0.3).sin() * (y / 0.2).cos() + (seed % 1000) as f64 * 1e-5
        })
        .collect();
    HeightMap::new(-0.37, 1.13, cell, nx, ny, z).unwrap()
}

/// Bit patterns of `(h, gx, gy)`, so that NaN compares equal to NaN.
fn bits((h, gx, gy): (f64, f64, f64)) -> [u64; 3] {
    [h.to_bits(), gx.to_bits(), gy.to_bits()]
}

fn check_map(m: &HeightMap) -> usize {
    let former = Former::new(m);
    let (xa, xb) = m.x_range();
    let (ya, yb) = m.y_range();
    let mut points = Vec::new();
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    for _ in 0..4000 {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
        let v = ((seed >> 3) & 0xff_ffff) as f64 / 16_777_216.0;
        // a margin of 10 % outside every edge
        points.push((
            xa - 0.1 * (xb - xa) + 1.2 * (xb - xa) * u,
            ya - 0.1 * (yb - ya) + 1.2 * (yb - ya) * v,
        ));
    }
    // the edges, corners, node lines and NaN
    for &x in &[
        xa,
        xb,
        0.5 * (xa + xb),
        xa + m.cell(),
        xb - m.cell(),
        f64::NAN,
    ] {
        for &y in &[
            ya,
            yb,
            0.5 * (ya + yb),
            ya + 3.0 * m.cell(),
            yb - 1e-12,
            f64::NAN,
        ] {
            points.push((x, y));
        }
    }
    let mut compared = 0;
    for (x, y) in points {
        let expected = bits(former.eval(x, y));
        let (gx, gy) = m.gradient(x, y);
        let (h2, (gx2, gy2)) = m.height_and_gradient(x, y);
        assert_eq!(bits((m.height(x, y), gx, gy)), expected, "at ({x}, {y})");
        assert_eq!(bits((h2, gx2, gy2)), expected, "together at ({x}, {y})");
        compared += 1;
    }
    compared
}

#[test]
fn the_look_ups_are_the_former_code_paths_bit_for_bit() {
    let mut compared = 0;
    for (nx, ny, cell) in [(61, 37, 0.02), (2, 5, 0.1), (3, 2, 0.05), (2, 2, 1.0)] {
        compared += check_map(&rough(nx, ny, cell));
    }
    assert_eq!(compared, 4 * (4000 + 36));
}

//! `Terrain::bounds_in` of a height map against the interpolant itself,
//! sampled densely (an independent computation: heights, gradients and
//! second derivatives along lines from `height`/`gradient`, not from the
//! block summaries).

use terrain::{HeightMap, Terrain};

/// A rough map: two undulations, a ripple, a sharp bump and a
/// deterministic pseudo-random node noise.
fn map() -> HeightMap {
    let (nx, ny, cell) = (97, 41, 0.02);
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let z = (0..nx * ny)
        .map(|k| {
            let (x, y) = ((k % nx) as f64 * cell, (k / nx) as f64 * cell);
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let noise = (seed % 1000) as f64 * 1e-6;
            0.03 * (x / 0.5).sin() * (y / 0.3).cos()
                + 0.01 * (x / 0.11).sin()
                + 0.02 * (-((x - 1.0).powi(2) + (y - 0.4).powi(2)) / 0.002).exp()
                + noise
        })
        .collect();
    HeightMap::new(-0.3, 0.1, cell, nx, ny, z).unwrap()
}

#[test]
fn the_bounds_hold_for_the_interpolant_on_every_rectangle_sampled() {
    let m = map();
    let mut checked = 0;
    for (x0, y0, wx, wy) in [
        (-0.3, 0.1, 0.4, 0.3),
        (0.5, 0.3, 0.41, 0.25),
        (0.93, 0.31, 0.2, 0.2),
        (1.2, 0.5, 0.38, 0.3),
        (-0.25, 0.6, 1.85, 0.2),
        (0.71, 0.13, 0.02, 0.01),
    ] {
        let (x1, y1) = (x0 + wx, y0 + wy);
        let b = m.bounds_in(x0, y0, x1, y1).expect("a rectangle on the map");
        assert!(b.z_min <= b.z_max && b.slope_max >= 0.0 && b.curvature_max >= 0.0);
        let n = 60;
        let h = 1e-5;
        let (mut z_lo, mut z_hi, mut g_hi, mut k_hi) =
            (f64::INFINITY, f64::NEG_INFINITY, 0.0f64, 0.0f64);
        for a in 0..=n {
            for c in 0..=n {
                let x = x0 + wx * a as f64 / n as f64;
                let y = y0 + wy * c as f64 / n as f64;
                let z = m.height(x, y);
                z_lo = z_lo.min(z);
                z_hi = z_hi.max(z);
                let (gx, gy) = m.gradient(x, y);
                g_hi = g_hi.max(gx.hypot(gy));
                // second derivative along four directions, central
                // differences of the gradient (inside the rectangle)
                for phi in [0.0f64, 0.7, 1.6, 2.4] {
                    let (dx, dy) = (phi.cos(), phi.sin());
                    let (xa, ya, xb, yb) = (x - h * dx, y - h * dy, x + h * dx, y + h * dy);
                    if !(m.contains(xa, ya) && m.contains(xb, yb)) {
                        continue;
                    }
                    let (ga, gb) = (m.gradient(xa, ya), m.gradient(xb, yb));
                    let dd = ((gb.0 - ga.0) * dx + (gb.1 - ga.1) * dy) / (2.0 * h);
                    k_hi = k_hi.max(dd.abs());
                }
                checked += 1;
            }
        }
        assert!(
            b.z_min <= z_lo && z_hi <= b.z_max,
            "{b:?} vs [{z_lo}, {z_hi}]"
        );
        assert!(g_hi <= b.slope_max, "{b:?} vs slope {g_hi}");
        // the finite difference straddles cell edges (the second derivative
        // jumps there): 1 % allowance for it
        assert!(k_hi <= 1.01 * b.curvature_max, "{b:?} vs curvature {k_hi}");
        // and the bounds are not vacuous: within the map's whole node range
        // widened by the overshoot allowance (blocks are 16 cm here, so a
        // small rectangle gets its block's bounds)
        let g = m.to_grid();
        let (lo, hi) = g
            .values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), &v| {
                (a.min(v), c.max(v))
            });
        assert!(
            b.z_min >= lo - 0.3 * (hi - lo) && b.z_max <= hi + 0.3 * (hi - lo),
            "{b:?}"
        );
    }
    assert_eq!(checked, 6 * 61 * 61);
    // off the map: no bounds
    assert!(m.bounds_in(-0.31, 0.2, 0.0, 0.3).is_none());
    assert!(m.bounds_in(0.0, 0.2, 0.0, 0.95).is_none());
    assert!(m.bounds_in(0.0, 0.2, f64::NAN, 0.3).is_none());
}

/// A sinusoid's bounds (`|A|`, `|A| k`, `|A| k²`) hold for its own heights,
/// gradients and second differences of its heights along lines at several
/// angles, sampled over two wavelengths (the closed form's extremes are
/// reached there: the bounds are tight, to 1e-6 in height and slope and
/// 1e-4 in curvature), and no bounds come from
/// a profile with edges or an empty rectangle.
#[test]
fn a_sinusoids_bounds_hold_and_are_tight() {
    use terrain::Profile;
    for (a, wl) in [(0.02, 1.0), (0.05, 1.0), (0.02, 0.3), (0.001, 5.0)] {
        let p = Profile::sinusoid(a, wl).unwrap();
        let b = p
            .bounds_in(-0.4, -0.2, 0.4, 0.3)
            .expect("a sinusoid has bounds");
        let (mut z_hi, mut g_hi, mut k_hi) = (0.0f64, 0.0f64, 0.0f64);
        let n = 4000;
        let dh = wl * 1e-4;
        for i in 0..=n {
            let x = -wl + 2.0 * wl * i as f64 / n as f64;
            for (phi, y) in [(0.0f64, 0.0), (0.5, 0.1), (1.2, -0.2)] {
                let z = p.height(x, y);
                assert!(b.z_min <= z && z <= b.z_max, "{b:?} vs z {z}");
                z_hi = z_hi.max(z.abs());
                let (gx, gy) = p.gradient(x, y);
                g_hi = g_hi.max(gx.hypot(gy));
                let (dx, dy) = (phi.cos() * dh, phi.sin() * dh);
                let dd =
                    (p.height(x + dx, y + dy) - 2.0 * z + p.height(x - dx, y - dy)) / (dh * dh);
                k_hi = k_hi.max(dd.abs());
            }
        }
        assert!(
            g_hi <= b.slope_max && k_hi <= b.curvature_max,
            "{b:?} vs {g_hi}, {k_hi}"
        );
        let k = 2.0 * std::f64::consts::PI / wl;
        assert!((z_hi - a).abs() <= 1e-6 * a && (g_hi - a * k).abs() <= 1e-6 * a * k);
        assert!(
            (k_hi - a * k * k).abs() <= 1e-4 * a * k * k,
            "{k_hi} vs {}",
            a * k * k
        );
    }
    assert!(
        Profile::step(0.1, 1.0)
            .unwrap()
            .bounds_in(0.0, 0.0, 1.0, 1.0)
            .is_none()
    );
    assert!(
        Profile::slope(0.1, 0.0)
            .unwrap()
            .bounds_in(0.0, 0.0, 1.0, 1.0)
            .is_none()
    );
    let s = Profile::sinusoid(0.02, 1.0).unwrap();
    assert!(s.bounds_in(1.0, 0.0, 0.0, 1.0).is_none());
    assert!(s.bounds_in(0.0, 0.0, f64::NAN, 1.0).is_none());
    let flat = Profile::flat(0.3)
        .unwrap()
        .bounds_in(0.0, 0.0, 1.0, 1.0)
        .unwrap();
    assert_eq!(
        (flat.z_min, flat.z_max, flat.slope_max, flat.curvature_max),
        (0.3, 0.3, 0.0, 0.0)
    );
}

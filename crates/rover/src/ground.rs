//! Wheel–terrain contact geometry.
//!
//! The wheel is a disc of radius `r`. Its contact with a height field is
//! sought in the vertical section through the wheel centre `c` along the
//! wheel's horizontal heading `ĥ`: the section curve `s ↦ (s, g(c + s ĥ) − c_z)`,
//! `|s| ≤ r`. A contact is a local minimum of the distance `d(s)` from the
//! centre to that curve with `d < r`; its penetration is `(r − d)·(n·n_p)` (the normal penetration of an
//! upright disc into the local tangent plane, `n_p` the in-plane normal), its point
//! `P` the closest point, and its normal the direction from `P` to the centre,
//! completed by the terrain's lateral slope at `P` (so lateral slopes tilt the
//! normal as the gradient says). This *closest point* search (instead of
//! "lowest point below the axle") finds the face of a step or a wall in front
//! of the wheel (seed 002 §6.5.1, §7.5.2) and the flank of a rock (seed 004
//! Fig. 11), giving the seed-000 contact angle `α = atan2(−n·ĥ, n_z)`: zero on
//! flat ground, positive while climbing, negative while descending.
//!
//! The distance is sampled at 17 points over `[−r, r]`; every sampled local
//! minimum closer than `r` is refined by golden-section search on its
//! neighbouring interval, and so is every sample interval across which the
//! ground is steeper than 45° (a wall or step face between two samples: the
//! distance is unimodal across such a face, so the search finds it). At most two contacts are kept (the deepest), so a
//! wheel in the corner between floor and wall touches both. Limits: the wheel
//! is treated as upright for the search (camber from chassis roll is ignored
//! in the geometry; the forces still act in 3D), and features narrower than
//! `2r/16` that lie between samples can be missed unless they are the closest
//! point near a sample.

use nalgebra::Vector3;
use terrain::Terrain;

type V3 = Vector3<f64>;

const SAMPLES: usize = 17;
const GOLDEN_ITERATIONS: usize = 22;

/// One contact of a wheel with the ground (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GroundContact {
    /// Closest ground point.
    pub point: V3,
    /// Unit ground normal (out of the ground).
    pub normal: V3,
    /// Penetration `r − d`, m (> 0).
    pub depth: f64,
    /// Horizontal heading used for the section.
    pub heading: V3,
}

fn dist2(terrain: &dyn Terrain, c: &V3, h: &V3, s: f64) -> f64 {
    let z = terrain.height(c.x + s * h.x, c.y + s * h.y) - c.z;
    s * s + z * z
}

/// Contacts of a wheel with centre `c` and forward direction `forward` (world).
pub(crate) fn find_contacts(
    terrain: &dyn Terrain,
    c: &V3,
    forward: &V3,
    radius: f64,
) -> ([Option<GroundContact>; 2], usize) {
    let mut h = V3::new(forward.x, forward.y, 0.0);
    let hn = h.norm();
    if hn < 1e-9 {
        h = V3::x();
    } else {
        h /= hn;
    }
    // quick rejection: the whole section is farther than r below the centre
    let ds = 2.0 * radius / (SAMPLES - 1) as f64;
    let mut d2 = [0.0; SAMPLES];
    for (k, d) in d2.iter_mut().enumerate() {
        let s = -radius + ds * k as f64;
        *d = dist2(terrain, c, &h, s);
    }
    let r2 = radius * radius;
    let mut found: [Option<GroundContact>; 2] = [None, None];
    let mut n_found = 0;
    // candidate brackets: around every sampled local minimum, and every
    // interval across which the ground rises or falls steeper than 45 deg
    // (the face of a wall or step, which the samples may straddle)
    let mut brackets = [(0.0, 0.0); 2 * SAMPLES];
    let mut n_br = 0;
    for k in 0..SAMPLES {
        let left = if k > 0 { d2[k - 1] } else { f64::INFINITY };
        let right = if k + 1 < SAMPLES {
            d2[k + 1]
        } else {
            f64::INFINITY
        };
        // a local minimum of the samples (ties resolved to the first); the
        // true minimum may be below r even if the sample is not, by at most ds
        if d2[k] < left && d2[k] <= right && d2[k].sqrt() <= radius + ds {
            let a = -radius + ds * (k as f64 - 1.0).max(0.0);
            let b = -radius + ds * ((k + 1).min(SAMPLES - 1) as f64);
            brackets[n_br] = (a, b);
            n_br += 1;
        }
        if k + 1 < SAMPLES {
            let (sa, sb) = (-radius + ds * k as f64, -radius + ds * (k + 1) as f64);
            let za = terrain.height(c.x + sa * h.x, c.y + sa * h.y);
            let zb = terrain.height(c.x + sb * h.x, c.y + sb * h.y);
            let (lo, hi) = (za.min(zb), za.max(zb));
            // steep, and the face spans heights within r of the centre
            if hi - lo > ds && hi > c.z - radius && lo < c.z + radius {
                brackets[n_br] = (sa, sb);
                n_br += 1;
            }
        }
    }
    for &(a0, b0) in brackets.iter().take(n_br) {
        let mut a = a0;
        let mut b = b0;
        let inv_phi = 0.618_033_988_749_894_9;
        let mut x1 = b - inv_phi * (b - a);
        let mut x2 = a + inv_phi * (b - a);
        let mut f1 = dist2(terrain, c, &h, x1);
        let mut f2 = dist2(terrain, c, &h, x2);
        for _ in 0..GOLDEN_ITERATIONS {
            if f1 < f2 {
                b = x2;
                x2 = x1;
                f2 = f1;
                x1 = b - inv_phi * (b - a);
                f1 = dist2(terrain, c, &h, x1);
            } else {
                a = x1;
                x1 = x2;
                f1 = f2;
                x2 = a + inv_phi * (b - a);
                f2 = dist2(terrain, c, &h, x2);
            }
        }
        let (s, f) = if f1 < f2 { (x1, f1) } else { (x2, f2) };
        if f >= r2 {
            continue;
        }
        let d = f.sqrt();
        let px = c.x + s * h.x;
        let py = c.y + s * h.y;
        let pz = terrain.height(px, py);
        let point = V3::new(px, py, pz);
        let to_c = c - point;
        let n_geo = if d > 1e-12 { to_c / d } else { V3::z() };
        // lateral slope from the gradient
        let (gx, gy) = terrain.gradient(px, py);
        let lat = V3::new(-h.y, h.x, 0.0);
        let g_lat = gx * lat.x + gy * lat.y;
        let n_h = n_geo.dot(&h);
        let n_z = n_geo.z;
        let normal = (h * n_h + lat * (-n_z * g_lat) + V3::z() * n_z).normalize();
        // normal penetration of an upright disc: the in-plane gap times the
        // cosine between the surface normal and its in-plane part (exact for
        // a plane), so the force k·depth·n derives from ½k·depth²
        let depth = (radius - d) * normal.dot(&n_geo).max(0.0);
        if depth <= 0.0 {
            continue;
        }
        let contact = GroundContact {
            point,
            normal,
            depth,
            heading: h,
        };
        // merge near-duplicates (keep the deeper), else keep the two deepest
        let near = (0..n_found)
            .find(|&j| found[j].is_some_and(|g| (g.point - point).norm() < 0.05 * radius));
        if let Some(j) = near {
            if found[j].is_some_and(|g| g.depth < contact.depth) {
                found[j] = Some(contact);
            }
        } else if n_found < 2 {
            found[n_found] = Some(contact);
            n_found += 1;
        } else {
            let depth = |j: usize| found[j].map_or(0.0, |g| g.depth);
            let weakest = if depth(0) < depth(1) { 0 } else { 1 };
            if depth(weakest) < contact.depth {
                found[weakest] = Some(contact);
            }
        }
    }
    // order: deepest first
    if n_found == 2 && found[0].map_or(0.0, |g| g.depth) < found[1].map_or(0.0, |g| g.depth) {
        found.swap(0, 1);
    }
    (found, n_found)
}

#[cfg(test)]
mod tests {
    use super::*;
    use terrain::Profile;

    #[test]
    fn wheel_on_flat_ground_touches_straight_below_with_a_vertical_normal() {
        let t = Profile::flat(0.0).unwrap();
        let (c, n) = find_contacts(&t, &V3::new(0.3, 0.1, 0.099), &V3::x(), 0.1);
        assert_eq!(n, 1);
        let g = c[0].unwrap();
        assert!((g.depth - 0.001).abs() < 1e-9, "{g:?}");
        assert!((g.normal - V3::z()).norm() < 1e-9);
        assert!((g.point - V3::new(0.3, 0.1, 0.0)).norm() < 1e-6);
    }

    #[test]
    fn wheel_against_a_wall_finds_the_face_with_a_horizontal_normal() {
        let t = Profile::wall(3.0, 2.0).unwrap();
        // wheel centre 0.249 m from the face top edge: 1 mm into the wall, on the floor
        let (c, n) = find_contacts(&t, &V3::new(1.751, 0.0, 0.2495), &V3::x(), 0.25);
        println!("{c:?}");
        assert_eq!(n, 2);
        let wall = c
            .iter()
            .flatten()
            .find(|g| g.normal.x < -0.99)
            .expect("a wall contact");
        assert!(wall.depth > 0.0 && wall.depth < 2e-3, "{wall:?}");
        let floor = c
            .iter()
            .flatten()
            .find(|g| g.normal.z > 0.99)
            .expect("a floor contact");
        assert!((floor.depth - 5e-4).abs() < 1e-6, "{floor:?}");
    }

    #[test]
    fn wheel_at_a_step_edge_touches_the_edge_with_a_tilted_normal() {
        let t = Profile::step(0.07, 1.0).unwrap();
        // centre 0.2 m before the step edge, on the floor
        let (c, n) = find_contacts(&t, &V3::new(0.8, 0.0, 0.25), &V3::x(), 0.25);
        assert!(n >= 1);
        let edge = c
            .iter()
            .flatten()
            .find(|g| g.point.z > 0.0)
            .expect("edge contact");
        // contact angle atan2(-n_x, n_z) > 0: climbing
        assert!((-edge.normal.x).atan2(edge.normal.z) > 0.5);
    }
}

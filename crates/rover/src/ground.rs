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
//! On a terrain that reports itself a horizontal plane
//! (`Terrain::flat_height`) the closest point is straight below the centre
//! and is taken directly (the sampled search converges to it; a test checks
//! the two agree). Where the terrain's bounds prove one closest point
//! ([`single_minimum`], a gentle sinusoid) and it has its curvature in closed
//! form (`Terrain::height_with_curvature`: a sinusoid), Newton's method
//! solves for that point (`newton_closest`, 3.6 evaluations per wheel on
//! average on MER's 2 cm sinusoid,
//! within 2.3e-11 m of the exact point where the sampled search below is
//! within 2.1e-6 m and 5.7e-9 m in depth, as the unit test prints it; it
//! asserts Newton's point within `2·10⁻¹⁰ r`; since the fourteenth pass of
//! issue 10). Otherwise the distance is sampled at 17 points over `[−r, r]`
//! (where the bounds prove one closest point without a curvature, as on a
//! height map, a descent from the centre sample takes only the samples down to
//! the smallest, with the same result bit for bit). Every sampled local
//! minimum on a smooth stretch is refined by two parabolic-interpolation
//! steps (golden-section search at the ends of the section). Every sample
//! interval across which the ground is steeper than 45° is a *face* (wall,
//! step): it is treated as vertical at its mid-height crossing, found by
//! bisection, and its closest point is at the centre's height clamped to the
//! face's extent (the top edge when the centre is above it). The face's true
//! slope within the interval (the 1 mm ramp of `terrain::Profile::Wall`) is
//! thus ignored; faces narrower than the interval are still found.
//! At most two contacts are kept (the deepest), so a
//! wheel in the corner between floor and wall touches both. Limits: the wheel
//! is treated as upright for the search (camber from chassis roll is ignored
//! in the geometry; the forces still act in 3D), and features narrower than
//! `2r/16` that lie between samples can be missed unless they are the closest
//! point near a sample.
//!
//! # Across the wheel (maps, rocks)
//! On a terrain that varies across the wheel
//! (`Terrain::varies_across_wheel`: height maps, rock fields) the wheel is a
//! cylinder of width `b`: the same section search runs in
//! [`LATERAL_SECTIONS`] parallel sections at lateral offsets `o` evenly
//! spread over `[−b/2, b/2]` (the edges included: on a plane, the deepest
//! point of a cylinder is on an edge, so a lateral slope is exact). Where
//! two or more sections touch within `LEVEL_BAND` (2 mm, assumed) of the
//! deepest (level ground across the tread, a lateral slope shallower than
//! the band over the width, a wide rock) the contact is the section at the
//! centroid `o* = Σ o_k w_k / Σ w_k`, `w_k = max(p_k − (p_max − LEVEL_BAND), 0)`
//! (`p_k` the section's penetration along its disc):
//! the centre on level ground (the same contact as the centre section of a
//! profile), moving continuously towards the lower edge as the ground
//! tilts, so that the contact point does not jump between the edges; a rock
//! under part of the tread on soft soil (every section centimetres deep)
//! stands out of the band and is not averaged away. Where one section is in
//! the band, or none touches, the section with
//! the deepest contact gives the wheel's contacts (up to two, e.g. a rock
//! and the floor in that section). Where the deepest section is
//! inside the tread and its neighbours are shallower (a rock under the
//! tread, off-centre), the parabola through the three penetrations locates
//! the deepest lateral offset and one more section is searched there (taken
//! if deeper). The contact point is then off-centre by `o` along the axle,
//! so the forces applied there have the moment `o × F` about the heading
//! (the rover applies them at the point). The normal is that of the
//! section's disc, completed by the lateral gradient at the point as above
//! (on a plane: the plane's normal). Sections are `b/(LATERAL_SECTIONS − 1)`
//! apart (4 cm on MER): a feature narrower than that lying between two
//! sections can be missed. Terrains that do not vary across the wheel
//! (every `terrain::Profile`) keep the single centre section, bit for bit.

use nalgebra::Vector3;
use terrain::Terrain;

type V3 = Vector3<f64>;

const SAMPLES: usize = 17;
const GOLDEN_ITERATIONS: usize = 22;
const BISECTIONS: usize = 30;
/// Depth band of the sections that share a contact across the tread, m
/// (see `across_the_wheel`): sections within it of the deepest form the
/// centroid, a section deeper than the rest by more is a feature (rock)
/// under part of the tread. 2 mm is assumed (well below rut and rock
/// heights, above the height-map interpolation noise of a level map).
const LEVEL_BAND: f64 = 0.002;
/// Parallel sections across the tread on terrains that vary across the
/// wheel (see the module docs).
pub(crate) const LATERAL_SECTIONS: usize = 5;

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
    /// Lateral offset of the section from the wheel centre, m, along
    /// `(−heading_y, heading_x, 0)` (to the wheel's left); 0 on profiles.
    pub lateral: f64,
}

fn dist2(terrain: &dyn Terrain, c: &V3, h: &V3, s: f64) -> f64 {
    let z = terrain.height(c.x + s * h.x, c.y + s * h.y) - c.z;
    s * s + z * z
}

/// Golden-section minimum of `d²(s)` on `[a, b]`.
fn golden(terrain: &dyn Terrain, c: &V3, h: &V3, mut a: f64, mut b: f64) -> (f64, f64) {
    let inv_phi = 0.618_033_988_749_894_9;
    let mut x1 = b - inv_phi * (b - a);
    let mut x2 = a + inv_phi * (b - a);
    let mut f1 = dist2(terrain, c, h, x1);
    let mut f2 = dist2(terrain, c, h, x2);
    for _ in 0..GOLDEN_ITERATIONS {
        if f1 < f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - inv_phi * (b - a);
            f1 = dist2(terrain, c, h, x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + inv_phi * (b - a);
            f2 = dist2(terrain, c, h, x2);
        }
    }
    if f1 < f2 { (x1, f1) } else { (x2, f2) }
}

/// Contacts of a wheel with centre `c`, forward direction `forward` (world),
/// radius and width (see the module docs).
pub(crate) fn find_contacts(
    terrain: &dyn Terrain,
    c: &V3,
    forward: &V3,
    radius: f64,
    width: f64,
) -> ([Option<GroundContact>; 2], usize) {
    let mut h = V3::new(forward.x, forward.y, 0.0);
    let hn = h.norm();
    if hn < 1e-9 {
        h = V3::x();
    } else {
        h /= hn;
    }
    let mut kept = Kept::NONE;
    match terrain.flat_height() {
        // a horizontal plane: the closest point of the section is straight
        // below the centre, the one candidate (what the sampled search
        // converges to there, to rounding)
        Some(height) => kept.offer(terrain, c, &h, radius, Candidate::at(0.0, height - c.z)),
        None if terrain.varies_across_wheel() => {
            return across_the_wheel(terrain, c, &h, radius, width);
        }
        None => {
            // one closest point proved (a gentle sinusoid, [`single_minimum`]):
            // solved for by Newton's method where the terrain has its
            // curvature ([`newton_closest`]), else a descent to it from below
            // the centre (the full scan's contacts bit for bit with a third of
            // its height evaluations)
            let single = single_minimum(terrain, c, &h, radius, width);
            if let Some(q) = single
                .then(|| newton_closest(terrain, c, &h, radius))
                .flatten()
            {
                kept.offer(terrain, c, &h, radius, q);
                return kept.result();
            }
            let mut walk = single.then_some(SAMPLES / 2);
            section_scan(terrain, c, &h, radius, walk.as_mut(), &mut |q| {
                kept.offer(terrain, c, &h, radius, q);
            });
        }
    }
    kept.result()
}

/// Parabolic refinements of the lateral offset (module docs).
const LATERAL_REFINEMENTS: usize = 2;

/// The vertex of the parabola through three points `(o, p)` (increasing
/// `o`), if it is a maximum strictly inside them that promises at least
/// 0.1 µm more than the highest point (none on a plane: `p` linear in `o`).
fn parabola_vertex(pts: &[(f64, f64); 3]) -> Option<f64> {
    let [(x0, y0), (x1, y1), (x2, y2)] = *pts;
    if !(y0.is_finite() && y1.is_finite() && y2.is_finite()) {
        return None;
    }
    // divided differences
    let d01 = (y1 - y0) / (x1 - x0);
    let d12 = (y2 - y1) / (x2 - x1);
    let a = (d12 - d01) / (x2 - x0);
    if a.is_nan() || a >= 0.0 {
        return None;
    }
    let v = 0.5 * (x0 + x1) - d01 / (2.0 * a);
    let peak = y1 + d01 * (v - x1) + a * (v - x0) * (v - x1);
    let top = y0.max(y1).max(y2);
    (v > x0 && v < x2 && (v - x1).abs() > 1e-6 * (x2 - x0) && peak - top > 1e-7).then_some(v)
}

/// The contacts of one section at lateral offset `o` (into `out`) and its
/// deepest signed penetration (`−∞` when no candidate).
fn offset_section(
    terrain: &dyn Terrain,
    c: &V3,
    h: &V3,
    radius: f64,
    o: f64,
    walk: &mut Option<usize>,
    out: &mut Kept,
) -> f64 {
    let lat = V3::new(-h.y, h.x, 0.0);
    let co = c + lat * o;
    *out = Kept::NONE;
    // the signed penetration of the best candidate or sample (also when it
    // does not touch), for the lateral refinement
    let mut reach = f64::NEG_INFINITY;
    let min_d2 = section_scan(terrain, &co, h, radius, walk.as_mut(), &mut |q| {
        reach = reach.max(radius - (q.s * q.s + q.z * q.z).sqrt());
        out.offer(terrain, &co, h, radius, q);
    });
    out.finish();
    for g in out.found.iter_mut().flatten() {
        g.lateral = o;
    }
    // (the maximum is that of the values whatever their order: none is
    // −0 or NaN but where all are)
    let mut best = (radius - min_d2.sqrt()).max(reach);
    if let Some(g) = out.found[0] {
        best = best.max(g.depth);
    }
    best
}

/// The search across the tread (module docs, "Across the wheel").
fn across_the_wheel(
    terrain: &dyn Terrain,
    c: &V3,
    h: &V3,
    radius: f64,
    width: f64,
) -> ([Option<GroundContact>; 2], usize) {
    let step = width / (LATERAL_SECTIONS - 1) as f64;
    // every section has a single closest point (proved from the terrain's
    // bounds): descend to it from the previous section's, starting below
    // the centre
    let mut walk = single_minimum(terrain, c, h, radius, width).then_some(SAMPLES / 2);
    let mut pen = [f64::NEG_INFINITY; LATERAL_SECTIONS];
    // the sections' contacts: the five, then the centroid's or the edge
    // midpoint's, then the lateral refinements'; `best` the deepest's slot
    let mut sections = [Kept::NONE; LATERAL_SECTIONS + 1 + LATERAL_REFINEMENTS];
    let mut best: Option<usize> = None;
    let mut best_depth = f64::NEG_INFINITY;
    // the sections' depths (for the centroid below)
    let mut depth = [0.0; LATERAL_SECTIONS];
    for (k, pk) in pen.iter_mut().enumerate() {
        let o = -0.5 * width + step * k as f64;
        *pk = offset_section(terrain, c, h, radius, o, &mut walk, &mut sections[k]);
        let (found, n) = (sections[k].found, sections[k].n);
        let d = found[0].map_or(f64::NEG_INFINITY, |g| g.depth);
        if n > 0 {
            depth[k] = d.max(0.0);
        }
        if n > 0 && d > best_depth {
            best = Some(k);
            best_depth = d;
        }
    }
    let result =
        |sections: &[Kept], best: Option<usize>| best.map_or(Kept::NONE, |k| sections[k]).result();
    let extra = LATERAL_SECTIONS;
    // several sections touch within LEVEL_BAND of the deepest (level ground
    // across the tread, or a slope shallower than the band over the width):
    // the contact is at the centroid of those sections weighted by how far
    // each reaches into the band, `max(d_k − (d_max − LEVEL_BAND), 0)` (the
    // centre on level ground, moving continuously towards the lower edge as
    // the ground tilts), with that section's own contacts. Weighting by the
    // band, not by the whole depth, keeps a rock under part of the tread from
    // being averaged away on soft soil, where every section is already
    // centimetres deep (review D21): the rock's section alone is in the band
    // and the single-section search below takes it.
    // (the band is taken on each section's penetration `pen` along its
    // disc, not on the contact depth, which the lateral slope at the point
    // reduces: on a rock's flank the contact depth is smaller than the
    // floor's although the rock stands higher)
    let mut weight = [0.0; LATERAL_SECTIONS];
    let top = (0..LATERAL_SECTIONS)
        .filter(|&k| depth[k] > 0.0)
        .map(|k| pen[k])
        .fold(f64::NEG_INFINITY, f64::max);
    for k in 0..LATERAL_SECTIONS {
        if depth[k] > 0.0 {
            weight[k] = (pen[k] - (top - LEVEL_BAND)).max(0.0);
        }
    }
    let touching = weight.iter().filter(|&&w| w > 0.0).count();
    if touching >= 2 {
        let total: f64 = weight.iter().sum();
        let centroid = (0..LATERAL_SECTIONS)
            .map(|k| (-0.5 * width + step * k as f64) * weight[k])
            .sum::<f64>()
            / total;
        let near = (0..LATERAL_SECTIONS)
            .find(|&k| (centroid - (-0.5 * width + step * k as f64)).abs() <= 1e-9 * width);
        return match near {
            Some(k) => sections[k].result(),
            None => {
                offset_section(
                    terrain,
                    c,
                    h,
                    radius,
                    centroid,
                    &mut walk,
                    &mut sections[extra],
                );
                if sections[extra].n > 0 {
                    sections[extra].result()
                } else {
                    result(&sections, best)
                }
            }
        };
    }
    // the refinement follows the signed penetration, so that a rock
    // between two sections that touch neither is still found
    let best_k = (0..LATERAL_SECTIONS).fold(0, |b, k| if pen[k] > pen[b] { k } else { b });
    // a maximum inside the tread: the vertex of the parabola through the
    // deepest section and its neighbours, searched (kept if deeper), then
    // once more with the new point and its neighbours
    {
        let at = |k: usize| (-0.5 * width + step * k as f64, pen[k]);
        let last = LATERAL_SECTIONS - 1;
        let mut pts = if best_k > 0 && best_k < last {
            [at(best_k - 1), at(best_k), at(best_k + 1)]
        } else {
            // deepest at an edge: on a plane (penetration linear across the
            // tread, second difference below 0.1 µm) that is exact;
            // otherwise the maximum may lie between the edge and its
            // neighbour (a rock near the edge): bracket it with their
            // midpoint
            let (e, nb, nb2) = if best_k == 0 {
                (0, 1, 2)
            } else {
                (last, last - 1, last - 2)
            };
            let second = pen[e] - 2.0 * pen[nb] + pen[nb2];
            if !(second.is_finite() && second.abs() > 1e-7) {
                return result(&sections, best);
            }
            let om = 0.5 * (at(e).0 + at(nb).0);
            let pm = offset_section(terrain, c, h, radius, om, &mut walk, &mut sections[extra]);
            let (found, n) = (sections[extra].found, sections[extra].n);
            if n > 0 && found[0].is_some_and(|g| g.depth > best_depth) {
                best_depth = found[0].map_or(best_depth, |g| g.depth);
                best = Some(extra);
            }
            if best_k == 0 {
                [at(0), (om, pm), at(1)]
            } else {
                [at(last - 1), (om, pm), at(last)]
            }
        };
        for r in 0..LATERAL_REFINEMENTS {
            let Some(o) = parabola_vertex(&pts) else {
                break;
            };
            let slot = extra + 1 + r;
            let p = offset_section(terrain, c, h, radius, o, &mut walk, &mut sections[slot]);
            let (found, n) = (sections[slot].found, sections[slot].n);
            if n > 0 && found[0].is_some_and(|g| g.depth > best_depth) {
                best_depth = found[0].map_or(best_depth, |g| g.depth);
                best = Some(slot);
            }
            // the new point becomes the middle if it is deeper than the
            // middle one (the bracket shrinks to its neighbours), else it
            // replaces the outer point on its side
            if p > pts[1].1 {
                if o > pts[1].0 {
                    pts = [pts[1], (o, p), pts[2]];
                } else {
                    pts = [pts[0], (o, p), pts[1]];
                }
            } else if o > pts[1].0 {
                pts[2] = (o, p);
            } else {
                pts[0] = (o, p);
            }
        }
    }
    result(&sections, best)
}

/// Largest `|g − c_z|·|g''|` (along the section) for which
/// [`single_minimum`] holds a section's `d²` convex: then
/// `(d²)'' = 2(1 + g'² + (g − c_z)g'') ≥ 1`, so the sampled `d²` is convex
/// with second differences of at least `ds²` (≈ 2.4·10⁻⁴ m² on MER), far
/// above rounding.
const CONVEX_MARGIN: f64 = 0.5;
/// Largest slope for [`single_minimum`]: below 1 no sample interval is a
/// face (`|Δz| ≤ slope·ds < ds`).
const SLOPE_MARGIN: f64 = 0.5;

/// Whether every section of the wheel (lateral offsets within `±b/2`, all
/// of `|s| ≤ r`) provably has one closest point and no face, from the
/// terrain's bounds over the wheel's footprint ([`Terrain::bounds_in`]):
/// the ground's slope below [`SLOPE_MARGIN`] (no sample interval steeper
/// than 45°) and `max|g − c_z|·max|g''| ≤` [`CONVEX_MARGIN`], so the squared
/// distance `d²(s) = s² + (g(s) − c_z)²` is convex along every section (its
/// second derivative `2(1 + g'² + (g − c_z)g'')`, by differentiating it
/// twice). The full scan's candidates are then
/// its one sampled local minimum and nothing else, which a descent finds
/// (`section_scan`); the contacts are the same, bit for bit (unit test).
/// `false` (the full scan) when the terrain gives no bounds (profiles other
/// than a plane or a sinusoid, rock fields, off the map) or they do not prove it (rough ground, a wheel far
/// above the ground where `|g − c_z|` is large).
fn single_minimum(terrain: &dyn Terrain, c: &V3, h: &V3, radius: f64, width: f64) -> bool {
    // the footprint: the centre ± r along the heading and ± b/2 across,
    // bounded by its axis-aligned box (with 1 mm to spare)
    let lat = V3::new(-h.y, h.x, 0.0);
    let ex = radius * h.x.abs() + 0.5 * width * lat.x.abs() + 1e-3;
    let ey = radius * h.y.abs() + 0.5 * width * lat.y.abs() + 1e-3;
    let Some(b) = terrain.bounds_in(c.x - ex, c.y - ey, c.x + ex, c.y + ey) else {
        return false;
    };
    let reach = (c.z - b.z_min).max(b.z_max - c.z);
    b.slope_max < SLOPE_MARGIN && reach * b.curvature_max <= CONVEX_MARGIN
}

/// Newton iterations of [`newton_closest`] before it gives up (to the
/// sampled search): from `s = 0` it takes 3.6 on average on MER's 2 cm
/// sinusoid.
const NEWTON_ITERATIONS: usize = 8;
/// [`newton_closest`] stops at the iterate whose Newton step is at most this
/// fraction of the radius (0.025 nm on MER): with quadratic convergence the
/// iterate is then that close to the closest point (the sampled search's
/// two parabolic refinements are within ≈ 10⁻⁹ m of it, unit test).
const NEWTON_TOLERANCE: f64 = 1e-10;

/// The closest point of a section that [`single_minimum`] proved to have
/// one, by Newton's method on `½ (d²)'(s) = s + (g − c_z) g_s = 0`, where
/// `g_s`, `g_ss` are the ground's slope and curvature along the heading
/// ([`Terrain::height_with_curvature`]); its derivative
/// `1 + g_s² + (g − c_z) g_ss` is at least `1 −` [`CONVEX_MARGIN`] there.
/// From `s = 0` (below the centre), each iterate clamped to `|s| ≤ r`; the
/// candidate is the first iterate whose step is below [`NEWTON_TOLERANCE`]`·r`,
/// with the height and gradient evaluated there. `None` (the sampled search
/// takes over) when the terrain has no curvature, a value is not finite, or
/// it did not converge in [`NEWTON_ITERATIONS`] (a closest point beyond the
/// section's ends).
fn newton_closest(terrain: &dyn Terrain, c: &V3, h: &V3, radius: f64) -> Option<Candidate> {
    let mut s = 0.0;
    for _ in 0..NEWTON_ITERATIONS {
        let (z, grad, g_ss) =
            terrain.height_with_curvature(c.x + s * h.x, c.y + s * h.y, h.x, h.y)?;
        let zr = z - c.z;
        let g_s = grad.0 * h.x + grad.1 * h.y;
        let step = (s + zr * g_s) / (1.0 + g_s * g_s + zr * g_ss);
        if !step.is_finite() {
            return None;
        }
        if step.abs() <= NEWTON_TOLERANCE * radius {
            return Some(Candidate {
                s,
                z: zr,
                grad: Some(grad),
            });
        }
        s = (s - step).clamp(-radius, radius);
    }
    None
}

/// A candidate closest point of a section: `s` along the heading, `z` the
/// ground's height above the centre (`g − c_z`), and the ground's
/// gradient there if the search already evaluated it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Candidate {
    s: f64,
    z: f64,
    grad: Option<(f64, f64)>,
}

impl Candidate {
    /// At `(s, z)`, its gradient not known.
    const fn at(s: f64, z: f64) -> Candidate {
        Candidate { s, z, grad: None }
    }
}

/// Candidate closest points `(s, z − c_z)` of the section through `c` along
/// the horizontal heading `h` (see the module docs): refined local minima of
/// the sampled distance and faces (the full scan, in the order
/// [`section_scan`] gives them).
#[cfg(test)]
fn section_candidates(terrain: &dyn Terrain, c: &V3, h: &V3, radius: f64) -> Vec<Candidate> {
    let mut cand = Vec::new();
    section_scan(terrain, c, h, radius, None, &mut |q| cand.push(q));
    cand
}

/// The candidate closest points of a section (see `section_candidates`),
/// each handed to `sink` in turn, and the smallest sampled squared
/// distance. With `walk` (a section proved to have one closest point, see
/// [`single_minimum`]) only the samples from `walk.start` down to the
/// smallest one and its neighbours are taken; the others are NaN, which no
/// comparison below selects, so the candidates are those of the full scan.
fn section_scan(
    terrain: &dyn Terrain,
    c: &V3,
    h: &V3,
    radius: f64,
    walk: Option<&mut usize>,
    sink: &mut impl FnMut(Candidate),
) -> f64 {
    let h = *h;
    let ds = 2.0 * radius / (SAMPLES - 1) as f64;
    let s_of = |k: usize| -radius + ds * k as f64;
    let mut z = [f64::NAN; SAMPLES];
    let mut d2 = [f64::NAN; SAMPLES];
    let sample = |k: usize, z: &mut [f64; SAMPLES], d2: &mut [f64; SAMPLES]| {
        if d2[k].is_nan() {
            let s = s_of(k);
            z[k] = terrain.height(c.x + s * h.x, c.y + s * h.y) - c.z;
            d2[k] = s * s + z[k] * z[k];
        }
        d2[k]
    };
    // the samples that can give a candidate: all, or after a descent its
    // minimum alone (the others fail the tests below, module docs)
    let mut scan = 0..SAMPLES;
    match walk {
        // the sampled d² is convex: its one local minimum (`d2[k] < left`,
        // `d2[k] <= right`, the full scan's test) is reached by descending
        // from any sample; the start is the previous section's minimum
        Some(start) => {
            let mut k = (*start).min(SAMPLES - 1);
            loop {
                let here = sample(k, &mut z, &mut d2);
                if k > 0 && sample(k - 1, &mut z, &mut d2) <= here {
                    k -= 1;
                } else if k + 1 < SAMPLES && sample(k + 1, &mut z, &mut d2) < here {
                    k += 1;
                } else {
                    break;
                }
            }
            *start = k;
            scan = k..k + 1;
        }
        None => {
            for k in 0..SAMPLES {
                sample(k, &mut z, &mut d2);
            }
        }
    }
    // intervals across which the ground is steeper than 45 deg: a face
    let steep = |k: usize| k + 1 < SAMPLES && (z[k + 1] - z[k]).abs() > ds;
    // candidates (s, z − c_z) in the section plane
    for k in scan {
        // smooth local minimum of the samples, refined by golden section
        let left = if k > 0 { d2[k - 1] } else { f64::INFINITY };
        let right = if k + 1 < SAMPLES {
            d2[k + 1]
        } else {
            f64::INFINITY
        };
        let smooth = !(steep(k) || (k > 0 && steep(k - 1)));
        if smooth && d2[k] < left && d2[k] <= right && d2[k].sqrt() <= radius + ds {
            let a = s_of(k.saturating_sub(1));
            let b = s_of((k + 1).min(SAMPLES - 1));
            let sm = if k > 0 && k + 1 < SAMPLES {
                // interior minimum of a smooth section: two parabolic steps
                // (vertex of the parabola through the samples, then through
                // three points ds/16 apart around it)
                let vertex = |s0: f64, hs: f64, f0: f64, f1: f64, f2: f64| {
                    let den = f0 - 2.0 * f1 + f2;
                    if den > 0.0 {
                        s0 + 0.5 * hs * (f0 - f2) / den
                    } else {
                        s0
                    }
                };
                let s1 = vertex(s_of(k), ds, d2[k - 1], d2[k], d2[k + 1]).clamp(a, b);
                let hs = ds / 16.0;
                let s2 = vertex(
                    s1,
                    hs,
                    dist2(terrain, c, &h, s1 - hs),
                    dist2(terrain, c, &h, s1),
                    dist2(terrain, c, &h, s1 + hs),
                );
                s2.clamp(s1 - hs, s1 + hs)
            } else {
                golden(terrain, c, &h, a, b).0
            };
            // the height and, for the contact's normal, the gradient there
            // (`keep_contacts` evaluates it at this same point)
            let (zm, grad) = terrain.height_and_gradient(c.x + sm * h.x, c.y + sm * h.y);
            sink(Candidate {
                s: sm,
                z: zm - c.z,
                grad: Some(grad),
            });
        }
        // a face: treated as vertical at its mid-height crossing, located by
        // bisection; the closest point is at the centre's height, clamped to
        // the face's extent (the top or bottom corner otherwise)
        if steep(k) {
            let (lo, hi) = (z[k].min(z[k + 1]), z[k].max(z[k + 1]));
            let mid = 0.5 * (lo + hi);
            let rising = z[k + 1] > z[k];
            let (mut a, mut b) = (s_of(k), s_of(k + 1));
            for _ in 0..BISECTIONS {
                let m = 0.5 * (a + b);
                let zm = terrain.height(c.x + m * h.x, c.y + m * h.y) - c.z;
                if (zm < mid) == rising {
                    a = m;
                } else {
                    b = m;
                }
            }
            let sf = 0.5 * (a + b);
            sink(Candidate::at(sf, 0.0f64.clamp(lo, hi)));
        }
    }
    d2.iter().fold(f64::INFINITY, |m, &v| m.min(v))
}

/// The contacts kept from a section's candidates as they come: closer
/// than `radius`, near-duplicates merged, at most the two deepest, deepest
/// first once [`Kept::finish`]ed.
#[derive(Debug, Clone, Copy)]
struct Kept {
    found: [Option<GroundContact>; 2],
    n: usize,
}

impl Kept {
    const NONE: Kept = Kept {
        found: [None, None],
        n: 0,
    };

    /// Takes candidate `q` (`(s, z − c_z)` in the section through `c`
    /// along `h`) if it touches.
    fn offer(&mut self, terrain: &dyn Terrain, c: &V3, h: &V3, radius: f64, q: Candidate) {
        let h = *h;
        let r2 = radius * radius;
        let Candidate { s, z: zr, grad } = q;
        let f = s * s + zr * zr;
        if f >= r2 {
            return;
        }
        let d = f.sqrt();
        let px = c.x + s * h.x;
        let py = c.y + s * h.y;
        let pz = c.z + zr;
        let point = V3::new(px, py, pz);
        let to_c = c - point;
        let n_geo = if d > 1e-12 { to_c / d } else { V3::z() };
        // lateral slope from the gradient (the search's, at this point, if
        // it evaluated it)
        let (gx, gy) = grad.unwrap_or_else(|| terrain.gradient(px, py));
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
            return;
        }
        let contact = GroundContact {
            point,
            normal,
            depth,
            heading: h,
            lateral: 0.0,
        };
        let found = &mut self.found;
        // merge near-duplicates (keep the deeper), else keep the two deepest
        let near = (0..self.n)
            .find(|&j| found[j].is_some_and(|g| (g.point - point).norm() < 0.05 * radius));
        if let Some(j) = near {
            if found[j].is_some_and(|g| g.depth < contact.depth) {
                found[j] = Some(contact);
            }
        } else if self.n < 2 {
            found[self.n] = Some(contact);
            self.n += 1;
        } else {
            let depth = |j: usize| found[j].map_or(0.0, |g| g.depth);
            let weakest = if depth(0) < depth(1) { 0 } else { 1 };
            if depth(weakest) < contact.depth {
                found[weakest] = Some(contact);
            }
        }
    }

    /// Puts the deepest first.
    fn finish(&mut self) {
        let found = &mut self.found;
        if self.n == 2 && found[0].map_or(0.0, |g| g.depth) < found[1].map_or(0.0, |g| g.depth) {
            found.swap(0, 1);
        }
    }

    /// The contacts, deepest first.
    fn result(mut self) -> ([Option<GroundContact>; 2], usize) {
        self.finish();
        (self.found, self.n)
    }
}

/// The contacts among the candidates `cand` ([`Kept`]).
#[cfg(test)]
fn keep_contacts(
    terrain: &dyn Terrain,
    c: &V3,
    h: &V3,
    radius: f64,
    cand: &[Candidate],
) -> ([Option<GroundContact>; 2], usize) {
    let mut kept = Kept::NONE;
    for &q in cand {
        kept.offer(terrain, c, h, radius, q);
    }
    kept.result()
}

#[cfg(test)]
mod tests {
    use super::*;
    use terrain::Profile;

    /// The plane `z = a x + b y + z0`, varying across the wheel.
    #[derive(Debug)]
    struct Plane {
        a: f64,
        b: f64,
        z0: f64,
    }

    impl Terrain for Plane {
        fn height(&self, x: f64, y: f64) -> f64 {
            self.a * x + self.b * y + self.z0
        }
        fn gradient(&self, _x: f64, _y: f64) -> (f64, f64) {
            (self.a, self.b)
        }
    }

    /// A round rock `z = h cos²(π ρ / 2R)` (ρ < R, ρ the distance from
    /// `(xr, yr)`) on flat ground at 0.
    #[derive(Debug)]
    struct Rock {
        xr: f64,
        yr: f64,
        h: f64,
        radius: f64,
    }

    impl Terrain for Rock {
        fn height(&self, x: f64, y: f64) -> f64 {
            let rho = (x - self.xr).hypot(y - self.yr);
            if rho >= self.radius {
                0.0
            } else {
                let c = (std::f64::consts::FRAC_PI_2 * rho / self.radius).cos();
                self.h * c * c
            }
        }
        fn gradient(&self, x: f64, y: f64) -> (f64, f64) {
            let (dx, dy) = (x - self.xr, y - self.yr);
            let rho = dx.hypot(dy);
            if rho >= self.radius || rho < 1e-15 {
                return (0.0, 0.0);
            }
            let k = std::f64::consts::FRAC_PI_2 / self.radius;
            // d/dρ h cos²(kρ) = −h k sin(2kρ)
            let g = -self.h * k * (2.0 * k * rho).sin();
            (g * dx / rho, g * dy / rho)
        }
    }

    /// The cylinder (radius r, width w) over a tilted plane against the
    /// closed form: the deepest point is on the lower edge of the tread,
    /// `o = −sign(n·l)·w/2` (`l` the axle), the penetration
    /// `r|n_p| + (w/2)|n·l| − dist(c, plane)` (`n_p = n − (n·l)l`, the
    /// normal's part in the wheel plane), the contact point the foot of the
    /// perpendicular from the edge centre to the section line,
    /// `c_o − (dist_o/|n_p|²)·n_p`, and the normal the plane's.
    #[test]
    fn on_a_tilted_plane_the_tread_edge_touches_at_the_closed_form_point() {
        let (r, w) = (0.125, 0.16);
        let mut checked = 0;
        for (a, b, yaw) in [
            (0.0, 0.2, 0.0),
            (0.1, -0.25, 0.3),
            (-0.2, 0.15, -2.0),
            (0.3, 0.0, 1.2),
        ] {
            let t = Plane { a, b, z0: 0.05 };
            let norm = (1.0 + a * a + b * b).sqrt();
            let n = V3::new(-a, -b, 1.0) / norm;
            let h = V3::new(f64::cos(yaw), f64::sin(yaw), 0.0);
            let l = V3::new(-h.y, h.x, 0.0);
            let c0 = V3::new(0.7, -0.3, 0.0);
            let dist_of = |p: &V3| (p.z - a * p.x - b * p.y - 0.05) / norm;
            let n_p = n - l * n.dot(&l);
            // centre height for 2 mm of penetration
            let pen = 0.002;
            let c = V3::new(
                c0.x,
                c0.y,
                a * c0.x
                    + b * c0.y
                    + 0.05
                    + (r * n_p.norm() + 0.5 * w * n.dot(&l).abs() - pen) * norm,
            );
            let (found, k) = find_contacts(&t, &c, &h, r, w);
            assert_eq!(k, 1, "one contact on a plane");
            let g = found[0].unwrap();
            let o = -n.dot(&l).signum() * 0.5 * w;
            assert_eq!(g.lateral, o, "the lower edge");
            let expected_depth = r * n_p.norm() + 0.5 * w * n.dot(&l).abs() - dist_of(&c);
            assert!((expected_depth - pen).abs() < 1e-12);
            assert!(
                (g.depth - expected_depth).abs() < 1e-9,
                "{} vs {expected_depth}",
                g.depth
            );
            let co = c + l * g.lateral;
            let foot = co - n_p * (dist_of(&co) / n_p.norm_squared());
            assert!((g.point - foot).norm() < 1e-9, "{:?} vs {foot:?}", g.point);
            assert!((g.normal - n).norm() < 1e-9, "{:?} vs {n:?}", g.normal);
            checked += 1;
        }
        assert_eq!(checked, 4);
    }

    /// On a map that is level across the tread (flat, or a profile
    /// repeated along y) the contact is the centre section's: lateral
    /// offset 0 and the same point, normal and depth as the profile it
    /// repeats (to the map's interpolation error), not a tread edge.
    #[test]
    fn on_a_map_level_across_the_tread_the_contact_is_at_the_centre() {
        let (r, w) = (0.125, 0.16);
        let (cell, nx, ny) = (0.02, 301, 41);
        let profile = Profile::sinusoid(0.02, 1.0).unwrap();
        let z: Vec<f64> = (0..nx * ny)
            .map(|k| profile.height(-1.0 + (k % nx) as f64 * cell, 0.0))
            .collect();
        let map = terrain::HeightMap::new(-1.0, -0.4, cell, nx, ny, z).unwrap();
        let flat = terrain::HeightMap::new(-1.0, -0.4, cell, nx, ny, vec![0.03; nx * ny]).unwrap();
        let mut compared = 0;
        for (x, yaw) in [(0.3, 0.0), (1.1, 0.0), (2.05, 0.2), (0.77, -0.4)] {
            let h = V3::new(f64::cos(yaw), f64::sin(yaw), 0.0);
            let c = V3::new(x, 0.05, profile.height(x, 0.0) + r - 0.002);
            let (m, n_m) = find_contacts(&map, &c, &h, r, w);
            let (p, n_p) = find_contacts(&profile, &c, &h, r, w);
            assert_eq!((n_m, n_p), (1, 1));
            let (m, p) = (m[0].unwrap(), p[0].unwrap());
            if yaw == 0.0 {
                assert!(m.lateral.abs() <= 1e-9 * w, "{m:?}");
                assert!((m.point - p.point).norm() < 1e-4, "{m:?} {p:?}");
                assert!((m.depth - p.depth).abs() < 1e-5, "{m:?} {p:?}");
                assert!((m.normal - p.normal).norm() < 1e-3, "{m:?} {p:?}");
            } else {
                // heading across the waves: the ground varies across the
                // tread; the contact stays inside it
                assert!(m.lateral.abs() <= 0.5 * w);
            }
            let cf = V3::new(x, 0.05, 0.03 + r - 0.002);
            let (f, n_f) = find_contacts(&flat, &cf, &h, r, w);
            assert_eq!(n_f, 1);
            let f = f[0].unwrap();
            assert!(f.lateral.abs() <= 1e-9 * w, "{f:?}");
            assert!((f.depth - 0.002).abs() < 1e-12 && (f.normal - V3::z()).norm() < 1e-12);
            assert!((f.point - V3::new(x, 0.05, 0.03)).norm() < 1e-9, "{f:?}");
            compared += 1;
        }
        assert_eq!(compared, 4);
    }

    /// A rock under the tread, off-centre: the deepest lateral offset of a
    /// horizontal cylinder over a round rock is the rock's own (the
    /// penetration is symmetric about it), and the contact point lies on
    /// the rock's crest line there. Found to within 2 mm of the 16 cm
    /// tread (five sections 4 cm apart and one parabolic refinement).
    #[test]
    fn an_off_centre_rock_is_touched_at_its_lateral_position() {
        let (r, w) = (0.125, 0.16);
        for off in [0.05, -0.03, 0.072, 0.012] {
            let t = Rock {
                xr: 1.0,
                yr: 0.2 + off,
                h: 0.04,
                radius: 0.06,
            };
            // wheel over the rock's crest, 3 mm into it
            let c = V3::new(1.0, 0.2, 0.04 + r - 0.003);
            let (found, k) = find_contacts(&t, &c, &V3::x(), r, w);
            assert!(k >= 1);
            let g = found[0].unwrap();
            assert!(
                (g.lateral - off).abs() < 2e-3,
                "offset {off}: found {}",
                g.lateral
            );
            assert!((g.point.y - (0.2 + g.lateral)).abs() < 1e-12);
            assert!(g.depth > 0.0029 && g.depth <= 0.003 + 1e-9, "{}", g.depth);
            // on the centre line the rock is lower: the centre section alone
            // would see less penetration
            let cand = section_candidates(&t, &c, &V3::x(), r);
            let d_centre = cand
                .iter()
                .map(|q| r - q.s.hypot(q.z))
                .fold(f64::NEG_INFINITY, f64::max);
            if off.abs() > 0.02 {
                assert!(d_centre < g.depth - 1e-4, "{d_centre} vs {}", g.depth);
            }
        }
    }

    /// On soft soil every section of the tread is centimetres deep; a rock
    /// under part of it must still be where the contact is (review D21: a
    /// centroid weighted by the whole depth put it 2.3 cm from the rock, on
    /// the floor). Wheel 20 mm into the floor, a 20 mm rock under the outer
    /// part of the tread: the contact is on the rock, deeper than the floor.
    #[test]
    fn a_rock_under_part_of_a_deeply_sunk_tread_is_not_averaged_away() {
        let (r, w) = (0.125, 0.16);
        for off in [0.06, -0.05, 0.075] {
            let t = Rock {
                xr: 1.0,
                yr: off,
                h: 0.02,
                radius: 0.03,
            };
            let c = V3::new(1.0, 0.0, r - 0.020);
            let (found, k) = find_contacts(&t, &c, &V3::x(), r, w);
            assert!(k >= 1);
            let g = found[0].unwrap();
            // on the rock: within a quarter of the section spacing (4 cm) of
            // its crest (a rock narrower than the spacing between two
            // sections is located only to the nearer section: the module
            // docs' limit), and deeper than the 20 mm of the floor (the depth is
            // along the local normal, which the rock's flank tilts)
            assert!(
                (g.lateral - off).abs() <= 0.011,
                "offset {off}: contact at {}",
                g.lateral
            );
            assert!(g.depth > 0.02 && g.depth <= 0.040 + 1e-9, "{}", g.depth);
            assert!(
                g.point.z > 0.01,
                "on the rock, not the floor: {:?}",
                g.point
            );
        }
    }

    /// A terrain that forwards another's heights, gradients and whether it
    /// varies across the wheel, and its bounds only if `bounds`; never a
    /// curvature. Without bounds: the full 17-sample scan of every section
    /// (the centre section's alone for a profile); with them: the descent
    /// instead of Newton's method where they prove one closest point.
    #[derive(Debug)]
    struct Forward<'a> {
        inner: &'a dyn Terrain,
        bounds: bool,
    }

    fn no_bounds(inner: &dyn Terrain) -> Forward<'_> {
        Forward {
            inner,
            bounds: false,
        }
    }

    fn no_curvature(inner: &dyn Terrain) -> Forward<'_> {
        Forward {
            inner,
            bounds: true,
        }
    }

    impl Terrain for Forward<'_> {
        fn height(&self, x: f64, y: f64) -> f64 {
            self.inner.height(x, y)
        }
        fn gradient(&self, x: f64, y: f64) -> (f64, f64) {
            self.inner.gradient(x, y)
        }
        fn varies_across_wheel(&self) -> bool {
            self.inner.varies_across_wheel()
        }
        fn bounds_in(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> Option<terrain::GroundBounds> {
            if self.bounds {
                self.inner.bounds_in(x0, y0, x1, y1)
            } else {
                None
            }
        }
    }

    /// The wheel positions, headings and sinkages of the sinusoid tests:
    /// `(amplitude, wavelength, radius, centre, heading)`.
    fn sinusoid_cases() -> Vec<(f64, f64, f64, V3, V3)> {
        let mut out = Vec::new();
        for (amp, wl) in [
            (0.02, 1.0),
            (0.05, 1.0),
            (0.02, 0.3),
            (0.03, 0.7),
            (0.01, 2.5),
        ] {
            let ground = terrain::Profile::sinusoid(amp, wl).unwrap();
            for r in [0.09, 0.125, 0.25] {
                for k in 0..200 {
                    let x = -1.0 + 4.0 * ((k * 37) % 200) as f64 / 200.0;
                    let y = -0.5 + ((k * 91) % 200) as f64 / 200.0;
                    let yaw = -3.0 + 6.0 * ((k * 13) % 200) as f64 / 200.0;
                    let sink = [0.002, 0.02, 0.05, -0.01, 0.0][k % 5];
                    let c = V3::new(x, y, ground.height(x, y) + r - sink);
                    out.push((amp, wl, r, c, V3::new(yaw.cos(), yaw.sin(), 0.0)));
                }
            }
        }
        out
    }

    /// Where the sinusoid's bounds prove one closest point, Newton's method
    /// ([`newton_closest`]) finds it to within `2·NEWTON_TOLERANCE·r`
    /// (5e-11 m on MER) of the exact one
    /// (the root of `s + (g − c_z) g_s`, bisected to the last bit with the
    /// sinusoid's derivatives written out here), with the depth within
    /// 1e-13 m and the normal within 1e-9 of the exact point's; the sampled
    /// search (the full scan) is within 1e-4 m of it and its depth within
    /// 1e-7 m (the worst printed). Where
    /// the bounds refuse, the full scan's contacts, bit for bit.
    #[test]
    fn on_sinusoids_newtons_closest_point_is_the_exact_one() {
        let w = 0.16;
        let (mut newton, mut scanned) = (0, 0);
        let (mut worst_newton, mut worst_scan, mut worst_normal) = (0.0f64, 0.0f64, 0.0f64);
        let mut worst_scan_depth = 0.0f64;
        for (amp, wl, r, c, h) in sinusoid_cases() {
            let ground = terrain::Profile::sinusoid(amp, wl).unwrap();
            let full = no_bounds(&ground);
            let a = find_contacts(&ground, &c, &h, r, w);
            let b = find_contacts(&full, &c, &h, r, w);
            if !single_minimum(&ground, &c, &h, r, w) {
                assert_eq!(a, b, "A {amp} λ {wl} r {r} at {c:?} heading {h:?}");
                scanned += 1;
                continue;
            }
            newton += 1;
            // the exact closest point: f(s) = s + (g − c_z) g_s increases
            // (d² is convex), bisected until the bracket cannot shrink
            let k = 2.0 * std::f64::consts::PI / wl;
            let f = |s: f64| {
                let x = c.x + s * h.x;
                let g = amp * (k * x).sin();
                let g_s = amp * k * (k * x).cos() * h.x;
                s + (g - c.z) * g_s
            };
            let (mut lo, mut hi) = (-r, r);
            assert!(f(lo) < 0.0 && f(hi) > 0.0);
            loop {
                let m = 0.5 * (lo + hi);
                if m <= lo || m >= hi {
                    break;
                }
                if f(m) < 0.0 {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            let s = lo;
            let p = V3::new(
                c.x + s * h.x,
                c.y + s * h.y,
                ground.height(c.x + s * h.x, 0.0),
            );
            let d = (c - p).norm();
            assert_eq!(a.1, usize::from(d < r), "A {amp} λ {wl} r {r} at {c:?}");
            assert_eq!(a.1, b.1);
            if let (Some(ga), Some(gb)) = (a.0[0], b.0[0]) {
                let (en, es) = ((ga.point - p).norm(), (gb.point - p).norm());
                // (the iterate's distance is about its last step, at most
                // NEWTON_TOLERANCE·r)
                assert!(
                    en <= 2.0 * NEWTON_TOLERANCE * r,
                    "Newton {en:e} m from the closest point at {c:?}"
                );
                assert!(
                    es <= 1e-4,
                    "the scan {es:e} m from the closest point at {c:?}"
                );
                let exact = {
                    let mut t = Kept::NONE;
                    t.offer(&ground, &c, &h, r, Candidate::at(s, p.z - c.z));
                    t.result().0[0].expect("touches")
                };
                assert!(
                    (ga.depth - exact.depth).abs() <= 1e-13,
                    "{} {}",
                    ga.depth,
                    exact.depth
                );
                assert!(
                    (gb.depth - exact.depth).abs() <= 1e-7,
                    "{} {}",
                    gb.depth,
                    exact.depth
                );
                worst_scan_depth = worst_scan_depth.max((gb.depth - exact.depth).abs());
                let dn = (ga.normal - exact.normal).norm();
                assert!(
                    dn <= 1e-9,
                    "Newton's normal {dn:e} from the exact one at {c:?}"
                );
                worst_normal = worst_normal.max(dn);
                worst_newton = worst_newton.max(en);
                worst_scan = worst_scan.max(es);
            }
        }
        println!(
            "{newton} sections by Newton's method (largest distance from the closest point {worst_newton:.1e} m, \
             of the normal {worst_normal:.1e}), the sampled search {worst_scan:.1e} m (its depth {worst_scan_depth:.1e} m); \
             {scanned} refused by the bounds (full scan)"
        );
        assert!(
            newton > 2000 && scanned > 200,
            "Newton {newton}, scan {scanned}"
        );
    }

    /// On sinusoids (the benchmarks' and seeds' bumpy grounds and steeper
    /// ones) the descent of the centre section, where the sinusoid's bounds
    /// prove one closest point, gives the full scan's contacts bit for bit
    /// at many positions, headings and sinkages (the descent counted), and
    /// the bounds refuse it where the ground curves too much for the wheel
    /// (the Tohoku's 2 cm / 0.3 m sinusoid: `reach·A k²` above the margin).
    /// (A terrain without curvature: with it, Newton's method, the test
    /// above.)
    #[test]
    fn on_sinusoids_the_descent_gives_the_full_scans_contacts_bit_for_bit() {
        let w = 0.16;
        let (mut compared, mut walked, mut refused) = (0, 0, 0);
        for (amp, wl, r, c, h) in sinusoid_cases() {
            let ground = terrain::Profile::sinusoid(amp, wl).unwrap();
            if single_minimum(&ground, &c, &h, r, w) {
                walked += 1;
            } else {
                refused += 1;
            }
            let a = find_contacts(&no_curvature(&ground), &c, &h, r, w);
            let b = find_contacts(&no_bounds(&ground), &c, &h, r, w);
            assert_eq!(a, b, "A {amp} λ {wl} r {r} at {c:?} heading {h:?}");
            compared += 1;
        }
        assert_eq!(compared, 5 * 3 * 200);
        assert!(
            walked > 2000 && refused > 200,
            "descent {walked}, scan {refused}"
        );
        let tohoku = terrain::Profile::sinusoid(0.02, 0.3).unwrap();
        let c = V3::new(0.1, 0.0, tohoku.height(0.1, 0.0) + 0.09 - 0.01);
        assert!(!single_minimum(&tohoku, &c, &V3::x(), 0.09, w));
    }

    /// The descent to the single closest point ([`single_minimum`]) gives
    /// the full scan's contacts bit for bit, on an undulating, rippled map
    /// with node noise, at many positions, headings and sinkages (the
    /// descent taken at most of them: counted), and the bounds refuse it
    /// where the ground is too rough or the wheel too high.
    #[test]
    fn the_descent_gives_the_full_scans_contacts_bit_for_bit() {
        let (r, w) = (0.125, 0.16);
        let (cell, nx, ny) = (0.02, 201, 101);
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let z: Vec<f64> = (0..nx * ny)
            .map(|k| {
                let (x, y) = ((k % nx) as f64 * cell, (k / nx) as f64 * cell);
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                0.03 * (x / 0.48).sin() * (y / 0.32).cos()
                    + 0.005 * (x / 0.2 + y / 0.4).sin()
                    + (seed % 100) as f64 * 1e-7
            })
            .collect();
        let map = terrain::HeightMap::new(0.0, 0.0, cell, nx, ny, z).unwrap();
        let full = no_bounds(&map);
        let (mut compared, mut walked) = (0, 0);
        for k in 0..400 {
            let x = 0.4 + 3.2 * ((k * 37) % 400) as f64 / 400.0;
            let y = 0.4 + 1.2 * ((k * 91) % 400) as f64 / 400.0;
            let yaw = -3.0 + 6.0 * ((k * 13) % 400) as f64 / 400.0;
            let sink = [0.002, 0.02, 0.05, -0.01][k % 4];
            let c = V3::new(x, y, map.height(x, y) + r - sink);
            let h = V3::new(yaw.cos(), yaw.sin(), 0.0);
            if single_minimum(&map, &c, &h, r, w) {
                walked += 1;
            }
            let a = find_contacts(&map, &c, &h, r, w);
            let b = find_contacts(&full, &c, &h, r, w);
            assert_eq!(a, b, "at {c:?} heading {yaw}");
            compared += 1;
        }
        assert_eq!(compared, 400);
        assert!(walked > 300, "descent taken {walked} times of 400");
        // rough ground: a 2 cm bump every 4 cm curves far more than 4 / m
        let rough: Vec<f64> = (0..41 * 41).map(|k| 0.02 * ((k % 2) as f64)).collect();
        let rough = terrain::HeightMap::new(0.0, 0.0, cell, 41, 41, rough).unwrap();
        let c = V3::new(0.4, 0.4, r - 0.01);
        assert!(!single_minimum(&rough, &c, &V3::x(), r, w));
        // off the map: no bounds, the full scan
        let c = V3::new(0.05, 0.4, map.height(0.05, 0.4) + r - 0.01);
        assert!(!single_minimum(&map, &c, &V3::x(), r, w));
    }

    /// Rocks on the undulating map and on flat ground: where no rock
    /// stands on the wheel's footprint the search descends (the ground is
    /// the base there, `WithRocks::bounds_in`), elsewhere it scans; the
    /// contacts are the full scan's bit for bit either way, at positions
    /// on, beside and between the rocks (both counted).
    #[test]
    fn on_rock_fields_the_descent_gives_the_full_scans_contacts_bit_for_bit() {
        let (r, w) = (0.125, 0.16);
        let (cell, nx, ny) = (0.02, 201, 101);
        let z: Vec<f64> = (0..nx * ny)
            .map(|k| {
                let (x, y) = ((k % nx) as f64 * cell, (k / nx) as f64 * cell);
                0.03 * (x / 0.48).sin() * (y / 0.32).cos() + 0.005 * (x / 0.2 + y / 0.4).sin()
            })
            .collect();
        let rocks = || {
            terrain::RockField::generate(&terrain::RockFieldParams {
                k: 0.1,
                x_min: 0.0,
                x_max: 4.0,
                y_min: 0.0,
                y_max: 2.0,
                ..Default::default()
            })
            .unwrap()
        };
        let map = terrain::HeightMap::new(0.0, 0.0, cell, nx, ny, z).unwrap();
        let on_map = terrain::WithRocks::new(Box::new(map), rocks());
        let on_flat = terrain::WithRocks::new(Box::new(Profile::flat(0.02).unwrap()), rocks());
        assert!(on_map.rocks().rocks().len() > 20);
        for ground in [&on_map as &dyn Terrain, &on_flat] {
            let full = no_bounds(ground);
            let (mut walked, mut scanned, mut on_rock) = (0, 0, 0);
            for k in 0..400 {
                let x = 0.4 + 3.2 * ((k * 37) % 400) as f64 / 400.0;
                let y = 0.4 + 1.2 * ((k * 91) % 400) as f64 / 400.0;
                let yaw = -3.0 + 6.0 * ((k * 13) % 400) as f64 / 400.0;
                let sink = [0.002, 0.02, 0.05, -0.01][k % 4];
                let c = V3::new(x, y, ground.height(x, y) + r - sink);
                let h = V3::new(yaw.cos(), yaw.sin(), 0.0);
                if single_minimum(ground, &c, &h, r, w) {
                    walked += 1;
                } else {
                    scanned += 1;
                }
                let a = find_contacts(ground, &c, &h, r, w);
                if a.0[0].is_some_and(|g| on_flat.rocks().rock_height(g.point.x, g.point.y) > 0.0) {
                    on_rock += 1;
                }
                let b = find_contacts(&full, &c, &h, r, w);
                assert_eq!(a, b, "at {c:?} heading {yaw}");
            }
            assert!(
                walked > 100 && scanned > 40,
                "{walked} descents, {scanned} scans"
            );
            assert!(on_rock > 20, "{on_rock} contacts on rocks");
        }
    }

    #[test]
    fn wheel_on_flat_ground_touches_straight_below_with_a_vertical_normal() {
        let t = Profile::flat(0.0).unwrap();
        let (c, n) = find_contacts(&t, &V3::new(0.3, 0.1, 0.099), &V3::x(), 0.1, 0.05);
        assert_eq!(n, 1);
        let g = c[0].unwrap();
        assert!((g.depth - 0.001).abs() < 1e-9, "{g:?}");
        assert!((g.normal - V3::z()).norm() < 1e-5);
        assert!((g.point - V3::new(0.3, 0.1, 0.0)).norm() < 1e-6);
    }

    /// The flat-ground fast path against the sampled search it replaces
    /// (run on the same plane): same contact point, normal and depth, for
    /// centres above, touching and below the surface and any heading.
    #[test]
    fn the_flat_fast_path_agrees_with_the_sampled_search() {
        let t = Profile::flat(0.3).unwrap();
        assert_eq!(t.flat_height(), Some(0.3));
        let r = 0.25;
        let mut compared = 0;
        for (cz, heading) in [
            (0.549, V3::x()),
            (0.5499, V3::new(0.6, -0.8, 0.0)),
            (0.45, V3::new(-1.0, 0.2, 0.3)),
            (0.31, V3::new(0.0, 1.0, -0.5)),
            (0.56, V3::x()),
        ] {
            let c = V3::new(1.7, -0.4, cz);
            let (fast, n_fast) = find_contacts(&t, &c, &heading, r, 0.1);
            let h = V3::new(heading.x, heading.y, 0.0).normalize();
            let cand = section_candidates(&t, &c, &h, r);
            let (slow, n_slow) = keep_contacts(&t, &c, &h, r, &cand);
            assert_eq!(n_fast, n_slow, "centre height {cz}");
            for (a, b) in fast.iter().zip(&slow).take(n_fast) {
                let (a, b) = (a.unwrap(), b.unwrap());
                assert!((a.point - b.point).norm() < 1e-12, "{a:?} {b:?}");
                assert!((a.normal - b.normal).norm() < 1e-12, "{a:?} {b:?}");
                assert!((a.depth - b.depth).abs() < 1e-12, "{a:?} {b:?}");
                assert!((a.heading - b.heading).norm() < 1e-15);
                compared += 1;
            }
        }
        assert_eq!(
            compared, 4,
            "the 0.56 m centre is off the ground, the others touch"
        );
    }

    #[test]
    fn wheel_against_a_wall_finds_the_face_with_a_horizontal_normal() {
        let t = Profile::wall(3.0, 2.0).unwrap();
        // wheel centre 0.249 m from the face top edge: 1 mm into the wall, on the floor
        let (c, n) = find_contacts(&t, &V3::new(1.751, 0.0, 0.2495), &V3::x(), 0.25, 0.1);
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
        // centre 0.17 m before the step edge, on the floor: touches the edge
        let (c, n) = find_contacts(&t, &V3::new(0.83, 0.0, 0.2499), &V3::x(), 0.25, 0.1);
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

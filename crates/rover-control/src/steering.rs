//! Path following: pure pursuit on a waypoint polyline and Ackermann corner
//! steering (seed 003 eq. 1).
//!
//! **Seed 003 eq. 1** (Alexa et al. 2023, Fig. 3, Ackermann steering of a
//! four-wheeled vehicle with a steered front axle): `S = √(R² − (L/2)²) − W`,
//! `δ_L = atan(L/S)`, `δ_R = atan(L/(B+S))`. The figure itself is not in the
//! seed text; our reading, the one consistent with the formulas: `O` is the
//! instantaneous centre of rotation, `L` the wheelbase (unsteered to steered
//! axle), `B` the track width, `R` the distance from `O` to the vehicle's
//! reference point at mid-wheelbase (hence `√(R² − (L/2)²)` is the distance
//! from `O` to the vehicle's centre line along the unsteered axle), `W = B/2`
//! (so `S` is the distance from `O` to the inner wheel), `δ_L` the inner
//! (here left, turning left) and `δ_R` the outer wheel's angle. The seed's
//! nomenclature table contradicts this reading: it labels `δ_L, δ_R`
//! "External/internal" wheel headings and `W` the vehicle weight `m·g`.
//! Both labels contradict eq. 1's geometry: `atan(L/S) > atan(L/(B+S))`
//! makes `δ_L` the larger, inner angle, and `√(R² − (L/2)²) − W` needs `W`
//! to be a length.
//!
//! **Corner-steered rover** (MER-style: front and rear corner wheels steer,
//! the middle wheels do not): `O` lies on the middle axle line, at `R₀ = 1/κ`
//! from the rover's centre line. Each steered axle is the front axle of
//! eq. 1 with its own wheelbase (`L_f` from the middle to the front axle,
//! `L_r` from the middle to the rear axle, the rear wheels steering the other
//! way) and `R = √(R₀² + (L/2)²)` so that eq. 1's `√(R² − (L/2)²)` is `R₀`.
//! Straight (`κ = 0`) gives zero steering.
//!
//! **Pure pursuit** (Coulter, *Implementation of the Pure Pursuit Path
//! Tracking Algorithm*, CMU-RI-TR-92-01, 1992): the goal point is the point
//! of the path one look-ahead distance (arc length) beyond the vehicle's
//! projection on it; with the goal at lateral offset `y_g` in the vehicle
//! frame and distance `d`, the commanded curvature is `κ = 2 y_g / d²` (the
//! circle through the vehicle, tangent to its heading, through the goal).

/// Seed 003 eq. 1: `(δ_L, δ_R)` for `R`, `L`, `W`, `B` (m).
pub fn ackermann_eq1(r: f64, l: f64, w: f64, b: f64) -> (f64, f64) {
    let s = (r * r - 0.25 * l * l).sqrt() - w;
    ((l / s).atan(), (l / (b + s)).atan())
}

/// Geometry of the steered rover in the frame of its reference point (the
/// middle axle's centre, x forward, y left), m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteerGeometry {
    /// Front axle ahead of the middle axle, `L_f > 0`.
    pub front: f64,
    /// Rear axle behind the middle axle, `L_r > 0`.
    pub rear: f64,
    /// Track width `B`.
    pub track: f64,
}

impl SteerGeometry {
    /// Largest curvature whose inner corner wheel stays within `max_angle`.
    pub fn max_curvature(&self, max_angle: f64) -> f64 {
        let l = self.front.max(self.rear);
        1.0 / (0.5 * self.track + l / max_angle.tan())
    }

    /// Corner steering angles `[left_front, left_rear, right_front,
    /// right_rear]` (rad, positive turning the wheel's heading left) for the
    /// curvature `kappa` (1/m, positive turning left), which must satisfy
    /// `|κ| < 2/B`.
    pub fn corner_angles(&self, kappa: f64) -> [f64; 4] {
        if kappa == 0.0 {
            return [0.0; 4];
        }
        let r0 = 1.0 / kappa.abs();
        let (b, w) = (self.track, 0.5 * self.track);
        let axle = |l: f64| ackermann_eq1((r0 * r0 + 0.25 * l * l).sqrt(), l, w, b);
        let (f_in, f_out) = axle(self.front);
        let (r_in, r_out) = axle(self.rear);
        if kappa > 0.0 {
            // left turn: the left wheels are inner
            [f_in, -r_in, f_out, -r_out]
        } else {
            [-f_out, r_out, -f_in, r_in]
        }
    }
}

/// Pure-pursuit curvature (1/m) from the pose `(x, y, yaw)` to `goal`.
pub fn pursuit_curvature(x: f64, y: f64, yaw: f64, goal: [f64; 2]) -> f64 {
    let (dx, dy) = (goal[0] - x, goal[1] - y);
    let d2 = dx * dx + dy * dy;
    if d2 < 1e-12 {
        return 0.0;
    }
    let lateral = -yaw.sin() * dx + yaw.cos() * dy;
    2.0 * lateral / d2
}

/// A polyline path through waypoints (at least two, consecutive ones
/// distinct).
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    points: Vec<[f64; 2]>,
    /// Arc length at each point.
    arc: Vec<f64>,
}

/// Where a point projects on a [`Path`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// Segment index.
    pub segment: usize,
    /// Arc length of the projection, m.
    pub arc: f64,
    /// Distance from the point to its projection (cross-track error), m.
    pub distance: f64,
}

impl Path {
    /// The path through `points`; `None` with fewer than two points or a
    /// zero-length segment.
    pub fn new(points: Vec<[f64; 2]>) -> Option<Path> {
        if points.len() < 2 {
            return None;
        }
        let mut arc = vec![0.0];
        for w in points.windows(2) {
            let l = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            if l <= 0.0 {
                return None;
            }
            arc.push(arc.last().copied().unwrap_or(0.0) + l);
        }
        Some(Path { points, arc })
    }

    /// Total length, m.
    pub fn length(&self) -> f64 {
        self.arc.last().copied().unwrap_or(0.0)
    }

    /// The last waypoint.
    pub fn end(&self) -> [f64; 2] {
        self.points[self.points.len() - 1]
    }

    /// Closest point of the segments `from..` (the vehicle does not go back
    /// along the path: a course that crosses itself is followed in order).
    pub fn project(&self, p: [f64; 2], from: usize) -> Projection {
        let mut best = Projection {
            segment: from,
            arc: self.arc[from],
            distance: f64::INFINITY,
        };
        for k in from.min(self.points.len() - 2)..self.points.len() - 1 {
            let (a, b) = (self.points[k], self.points[k + 1]);
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            let len2 = ex * ex + ey * ey;
            let u = (((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / len2).clamp(0.0, 1.0);
            let (qx, qy) = (a[0] + u * ex, a[1] + u * ey);
            let dist = (p[0] - qx).hypot(p[1] - qy);
            if dist < best.distance {
                best = Projection {
                    segment: k,
                    arc: self.arc[k] + u * len2.sqrt(),
                    distance: dist,
                };
            }
        }
        best
    }

    /// The point at arc length `s` (clamped to the path).
    pub fn point_at(&self, s: f64) -> [f64; 2] {
        let s = s.clamp(0.0, self.length());
        let k = self
            .arc
            .windows(2)
            .position(|w| s <= w[1])
            .unwrap_or(self.points.len() - 2);
        let (a, b) = (self.points[k], self.points[k + 1]);
        let u = (s - self.arc[k]) / (self.arc[k + 1] - self.arc[k]);
        [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn eq1_by_hand() {
        // R = 5, L = 1.4, W = 0.6, B = 1.2: S = sqrt(25 - 0.49) - 0.6
        let s = (25.0f64 - 0.49).sqrt() - 0.6;
        let (dl, dr) = ackermann_eq1(5.0, 1.4, 0.6, 1.2);
        assert_relative_eq!(dl, (1.4 / s).atan(), max_relative = 1e-14);
        assert_relative_eq!(dr, (1.4 / (1.2 + s)).atan(), max_relative = 1e-14);
        assert!(dl > dr);
    }

    #[test]
    fn corner_wheels_point_perpendicular_to_the_line_to_the_icr() {
        // independent check of the mapping: every steered wheel's heading is
        // perpendicular to the vector from O = (0, 1/kappa) to the wheel.
        let g = SteerGeometry {
            front: 0.7,
            rear: 0.6,
            track: 1.2,
        };
        for kappa in [0.3, -0.3, 0.05, -1.2] {
            let d = g.corner_angles(kappa);
            let wheels = [
                (d[0], [0.7, 0.6]),
                (d[1], [-0.6, 0.6]),
                (d[2], [0.7, -0.6]),
                (d[3], [-0.6, -0.6]),
            ];
            for (delta, p) in wheels {
                let (ox, oy) = (p[0], p[1] - 1.0 / kappa);
                let dot = delta.cos() * ox + delta.sin() * oy;
                assert!(dot.abs() < 1e-12, "kappa {kappa}: {delta} at {p:?}");
                assert!(delta.abs() < std::f64::consts::FRAC_PI_2);
            }
            // turning left: front wheels left, rear wheels right
            assert_eq!(d[0].signum(), kappa.signum());
            assert_eq!(d[1].signum(), -kappa.signum());
        }
        assert_eq!(g.corner_angles(0.0), [0.0; 4]);
        // the curvature limit puts the inner wheel at the limit angle
        let k = g.max_curvature(0.6);
        assert_relative_eq!(g.corner_angles(k)[0], 0.6, max_relative = 1e-12);
    }

    #[test]
    fn pursuit_of_a_point_on_a_circle_gives_its_curvature() {
        // vehicle at the origin heading +x; circle of radius R centred at
        // (0, R) is tangent there; any point of it gives kappa = 1/R
        for r in [2.0f64, 7.5, -3.0] {
            for phi in [0.1f64, 0.5, 1.0, 2.5] {
                let goal = [r.abs() * phi.sin(), r - r * phi.cos()];
                assert_relative_eq!(
                    pursuit_curvature(0.0, 0.0, 0.0, goal),
                    1.0 / r,
                    max_relative = 1e-12
                );
            }
        }
        // rotated pose
        let (yaw, r) = (0.8f64, 4.0);
        let c = [-r * yaw.sin(), r * yaw.cos()];
        let goal = [
            c[0] + r * (yaw + 0.4 - std::f64::consts::FRAC_PI_2).cos(),
            c[1] + r * (yaw + 0.4 - std::f64::consts::FRAC_PI_2).sin(),
        ];
        assert_relative_eq!(
            pursuit_curvature(0.0, 0.0, yaw, goal),
            1.0 / r,
            max_relative = 1e-12
        );
        // straight ahead: zero
        assert_eq!(pursuit_curvature(1.0, 2.0, 0.0, [5.0, 2.0]), 0.0);
    }

    #[test]
    fn path_projection_and_arc_length() {
        let p = Path::new(vec![[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]]).unwrap();
        assert_eq!(p.length(), 7.0);
        let q = p.project([1.0, 0.5], 0);
        assert_eq!((q.segment, q.arc, q.distance), (0, 1.0, 0.5));
        let q = p.project([3.5, 2.0], 0);
        assert_eq!((q.segment, q.arc, q.distance), (1, 5.0, 0.5));
        assert_eq!(p.point_at(4.0), [3.0, 1.0]);
        assert_eq!(p.point_at(100.0), [3.0, 4.0]);
        assert!(Path::new(vec![[0.0, 0.0]]).is_none());
        assert!(Path::new(vec![[0.0, 0.0], [0.0, 0.0]]).is_none());
    }
}

//! Quasi-static normal force distribution of seed 000 ("Force analysis →
//! Normal Forces"), for one side of the rover on flat ground.

use crate::kin::Geom;
use crate::params::RoverParams;

/// Seed 000's quasi-static normal forces `[N1, N2, N3]` of one side, N:
/// `N1 = mg|bx|/(|ax|+|bx|)`, `NB = mg|ax|/(|ax|+|bx|)`,
/// `N2 = NB|dx|/(|cx|+|dx|)`, `N3 = NB|cx|/(|cx|+|dx|)`, with `mg` half the
/// rover's weight acting at the rocker pivot, massless links, flat ground
/// (all contact angles zero, so the contact points lie under the wheel
/// centres), and `ax`, `bx` the horizontal distances from the rocker pivot to
/// the rocker wheel and the bogie pivot, `cx`, `dx` from the bogie pivot to
/// the bogie wheels, all in the level pose.
///
/// Order of the result: `N1` rocker wheel, `N2` the bogie wheel nearer the
/// rocker pivot (the middle wheel), `N3` the outer bogie wheel.
pub fn quasi_static_normal_forces(params: &RoverParams) -> [f64; 3] {
    let geo = Geom::new(params);
    let s = &geo.sides[0];
    let mg = 0.5 * params.total_mass() * params.gravity;
    let ax = s.rocker_wheel.x.abs();
    let bx = s.bogie_pivot.x.abs();
    let n1 = mg * bx / (ax + bx);
    let nb = mg * ax / (ax + bx);
    // bogie wheels: [front arm, rear arm]; the middle wheel is the arm that
    // points back towards the rocker pivot
    let toward = if geo.rocker_wheel_front { 0 } else { 1 };
    let cx = s.bogie_wheels[toward].x.abs();
    let dx = s.bogie_wheels[1 - toward].x.abs();
    let n2 = nb * dx / (cx + dx);
    let n3 = nb * cx / (cx + dx);
    [n1, n2, n3]
}

/// Exact static normal forces `[front, middle, rear]` of the left side on
/// flat ground, N, including the weights of every link and wheel at their
/// level-pose positions (the seed-000 lever rule extended to massive links;
/// it reduces to [`quasi_static_normal_forces`] when the links and wheels are
/// massless and the chassis centre of mass is above the rocker pivot).
///
/// Derivation: the ideal differential makes the two rockers share the
/// chassis' pitching moment equally, so half the chassis weight acts on each
/// rocker at the chassis centre of mass. Moments of the rocker about the
/// bogie pivot give the rocker wheel's load; vertical balance the load
/// passed to the bogie; moments of the bogie about one wheel the other.
pub fn static_normal_forces(params: &RoverParams) -> [f64; 3] {
    let geo = Geom::new(params);
    let s = &geo.sides[0];
    let g = params.gravity;
    let p = s.pivot.x;
    let x1 = p + s.rocker_wheel.x;
    let xb = p + s.bogie_pivot.x;
    let w_c = 0.5 * params.chassis.mass * g;
    let w_r = params.rocker.mass * g;
    let w_w = params.wheel.mass * g;
    let w_b = params.bogie.mass * g;
    let x_rc = p + s.rocker_com.x;
    // rocker: loads at chassis CoM (x = 0), rocker CoM, rocker wheel
    let loads = [(w_c, 0.0), (w_r, x_rc), (w_w, x1)];
    let total: f64 = loads.iter().map(|l| l.0).sum();
    let moment: f64 = loads.iter().map(|l| l.0 * (l.1 - xb)).sum();
    let n1 = moment / (x1 - xb);
    let pb = total - n1;
    // bogie: pivot load, bogie CoM, two wheels
    let xf = xb + s.bogie_wheels[0].x;
    let xr = xb + s.bogie_wheels[1].x;
    let x_bc = xb + s.bogie_com.x;
    let loads = [(pb, xb), (w_b, x_bc), (w_w, xf), (w_w, xr)];
    let total: f64 = loads.iter().map(|l| l.0).sum();
    let moment: f64 = loads.iter().map(|l| l.0 * (l.1 - xr)).sum();
    let nf = moment / (xf - xr);
    let nr = total - nf;
    if geo.rocker_wheel_front {
        [n1, nf, nr]
    } else {
        [nf, nr, n1]
    }
}

//! Static equilibrium at rest: the initial condition of
//! [`Rover::initial_state`], found by a static solve instead of simulating
//! until the rover settles.
//!
//! # The problem
//! The rover stands still on `z = g(x, y)` with its chassis centre of mass at
//! the given `x`, `y` and heading `yaw`. The unknowns are the chassis height
//! `z`, roll `φ`, pitch `θ` (Tait–Bryan z-y-x, as the outputs), the
//! differential angle `δ` (fixed at 0 with `differential = "locked"`) and the
//! two bogie angles `β_L`, `β_R`. The equations are the generalized-force rows
//! of those coordinates (the principle of virtual work; `x`, `y` and `yaw` are
//! held, so their rows carry the holding reaction and are not equations):
//!
//! * `F·e_z = 0` (vertical force on the chassis coordinates),
//! * `M·(R_z(ψ) e_y) = 0` and `M·(R e_x) = 0` (moments about the pitch and
//!   roll axes of the z-y-x angles, `M` about the chassis centre of mass),
//! * `Q_δ = 0`, `Q_βL = 0`, `Q_βR = 0` (the joint rows of the dynamics),
//!
//! where the forces are gravity and the contact normal forces with the
//! tangential contact forces off, exactly as the former settling evaluated
//! them (the contact law sees the wheel at rest: zero tangential velocity,
//! spin and penetration rate; on soil its normal force at the solved sinkage
//! carries the wheel's load: the sinkage balance of seed 000's quasi-static
//! problem). This is seed 000's quasi-static force and moment balance ("Force
//! analysis"), solved in 3D for the compliant contact: each wheel rests at
//! the penetration where its contact law carries its share of the weight.
//!
//! # The method
//! 1. *First guess* (kinematics of seed 000, inverse problem): each wheel's
//!    load is the flat-ground static split
//!    ([`crate::static_normal_forces`], the seed-000 lever rule with link
//!    weights), its target penetration the one at which the contact law's
//!    normal force at rest equals that load (bracketing and bisection on the
//!    law, which is monotone in the penetration); a Gauss–Newton solve of the
//!    pose puts every wheel at its target penetration (least squares with a
//!    locked differential: six wheels, five unknowns).
//! 2. *Force balance*: damped Newton on the six (five) equations above,
//!    scaled by the weight `W` and a length `L` (the largest horizontal
//!    distance of a wheel from the centre of mass), with a forward-difference
//!    Jacobian and a backtracking line search on `½‖r‖²` (Dennis & Schnabel,
//!    *Numerical Methods for Unconstrained Optimization and Nonlinear
//!    Equations*, SIAM 1996, §6.3, Algorithm A6.3.1); the linear systems are
//!    solved by SVD (a singular direction, e.g. a bogie whose wheel hangs
//!    over a hole, gets no step). Converged when every scaled residual is
//!    below [`TOLERANCE`].
//!
//! Wheels the terrain does not reach stay off the ground if the rest can
//! carry the rover; if no equilibrium is found (no convergence in
//! [`MAX_ITERATIONS`], a tilt beyond `limits.max_tilt`, suspension angles
//! beyond ±π/2, a penetration reaching the wheel radius: contacts too soft
//! for the weight), the result is [`RoverError::NoEquilibrium`], never a
//! silently unbalanced state.

use contact::{ContactInput, Support};
use nalgebra::{DMatrix, DVector, UnitQuaternion};

use crate::kin::{I_BOGIE, I_DELTA, NDOF};
use crate::model::{Rover, RoverInput, RoverState};
use crate::params::Differential;
use crate::{RoverError, static_normal_forces};

/// Convergence bound on every scaled residual: force rows `|r|/W`, moment
/// rows `|r|/(W L)` (1e-7: for MER 0.18 mN against a weight of 1.8 kN). The
/// iteration goes on to [`TARGET`] while the line search still reduces the
/// residual, and accepts a point below `TOLERANCE` where it stalls: the
/// contact search's golden-section and bisection refinements leave the
/// forces with a noise floor near 1e-8 W at a seam or an edge.
pub const TOLERANCE: f64 = 1e-7;
/// Residual the iteration aims at (below it, it stops at once).
pub const TARGET: f64 = 1e-10;
/// Newton iterations of each stage at most.
pub const MAX_ITERATIONS: usize = 60;

/// What the static solve needs from the dynamics at one pose at rest.
pub(crate) struct StaticForces {
    /// Generalized forces in the velocity coordinates (chassis-frame force
    /// and moment, joint rows): gravity and the contact normal forces.
    pub force: [f64; NDOF],
    /// Deepest penetration of each wheel's contacts, m (`None`: no contact).
    pub depth: [Option<f64>; 6],
    /// Normal force of each wheel (sum over its contacts), N.
    pub normal: [f64; 6],
}

/// The outcome of [`Rover::initial_state`]'s solve (for tests and benches).
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// The state at rest.
    pub state: RoverState,
    /// Scaled residuals at the solution (see the module docs), dimensionless.
    pub residual: Vec<f64>,
    /// Newton iterations of the force balance.
    pub iterations: usize,
    /// Residual evaluations in all (both stages, with the Jacobians).
    pub evaluations: usize,
    /// Normal force of each wheel at the solution, N.
    pub normal_force: [f64; 6],
}

struct Problem<'a> {
    rover: &'a Rover,
    x: f64,
    y: f64,
    yaw: f64,
    locked: bool,
    weight: f64,
    length: f64,
    evaluations: usize,
}

impl Problem<'_> {
    /// Unknowns: `[z, roll, pitch, β_L, β_R]` plus `δ` unless locked.
    fn n(&self) -> usize {
        if self.locked { 5 } else { 6 }
    }

    fn state(&self, q: &[f64]) -> RoverState {
        let rot = UnitQuaternion::from_euler_angles(q[1], q[2], self.yaw);
        let delta = if self.locked { 0.0 } else { q[5] };
        RoverState::at_rest(
            [self.x, self.y, q[0]],
            [rot.w, rot.i, rot.j, rot.k],
            delta,
            [q[3], q[4]],
        )
    }

    fn forces(&mut self, q: &[f64]) -> Result<StaticForces, RoverError> {
        self.evaluations += 1;
        self.rover.static_forces(&self.state(q))
    }

    /// Scaled force-balance residual (module docs).
    fn balance(&mut self, q: &[f64]) -> Result<(Vec<f64>, StaticForces), RoverError> {
        let sf = self.forces(q)?;
        let rot = UnitQuaternion::from_euler_angles(q[1], q[2], self.yaw);
        let f = &sf.force;
        let f_w = rot * nalgebra::Vector3::new(f[0], f[1], f[2]);
        let m_w = rot * nalgebra::Vector3::new(f[3], f[4], f[5]);
        let pitch_axis =
            UnitQuaternion::from_euler_angles(0.0, 0.0, self.yaw) * nalgebra::Vector3::y();
        let wl = self.weight * self.length;
        let mut r = vec![
            f_w.z / self.weight,
            m_w.dot(&pitch_axis) / wl,
            f[3] / wl,
            f[I_BOGIE] / wl,
            f[I_BOGIE + 1] / wl,
        ];
        if !self.locked {
            r.push(f[I_DELTA] / wl);
        }
        Ok((r, sf))
    }

    /// Penetration residual of the first guess: each wheel's depth minus its
    /// target (a wheel without contact: minus its vertical clearance).
    fn placement(&mut self, q: &[f64], target: &[f64; 6]) -> Result<Vec<f64>, RoverError> {
        let sf = self.forces(q)?;
        let st = self.state(q);
        let r = self.rover.params().geometry.wheel_radius;
        let centres = self.rover.wheel_centres(&st, &RoverInput::default());
        Ok((0..6)
            .map(|i| {
                let d = sf.depth[i].unwrap_or_else(|| {
                    let c = centres[i];
                    self.rover.terrain().height(c[0], c[1]) + r - c[2]
                });
                (d - target[i]) / self.length
            })
            .collect())
    }

    fn fail(&self) -> RoverError {
        RoverError::NoEquilibrium {
            x: self.x,
            y: self.y,
        }
    }
}

/// Forward-difference Jacobian of `f` at `q` (value `r0`), steps `h`.
fn jacobian<F>(f: &mut F, q: &[f64], r0: &[f64], h: &[f64]) -> Result<DMatrix<f64>, RoverError>
where
    F: FnMut(&[f64]) -> Result<Vec<f64>, RoverError>,
{
    let mut jac = DMatrix::zeros(r0.len(), q.len());
    let mut qp = q.to_vec();
    for j in 0..q.len() {
        qp[j] = q[j] + h[j];
        let rp = f(&qp)?;
        for i in 0..r0.len() {
            jac[(i, j)] = (rp[i] - r0[i]) / h[j];
        }
        qp[j] = q[j];
    }
    Ok(jac)
}

/// The (Gauss–)Newton step `−J⁺ r` (SVD pseudo-inverse: no step along a
/// singular direction).
fn gauss_newton_step(jac: DMatrix<f64>, r: &[f64]) -> Option<Vec<f64>> {
    let svd = jac.svd(true, true);
    let smax = svd.singular_values.max();
    let dq = svd
        .solve(&(-DVector::from_column_slice(r)), 1e-12 * smax)
        .ok()?;
    Some(dq.iter().copied().collect())
}

/// Backtracking from `alpha` along `dq`, halving up to 30 times, to the first
/// admissible point with `‖r‖² ≤ (1 − c α) φ0`.
fn backtrack<F>(
    f: &mut F,
    q: &[f64],
    dq: &[f64],
    mut alpha: f64,
    c: f64,
    phi0: f64,
    check: &dyn Fn(&[f64]) -> Result<(), RoverError>,
) -> Result<Option<Point>, RoverError>
where
    F: FnMut(&[f64]) -> Result<Vec<f64>, RoverError>,
{
    for _ in 0..30 {
        let qn: Vec<f64> = q.iter().zip(dq).map(|(a, d)| a + alpha * d).collect();
        if check(&qn).is_ok() {
            let rn = f(&qn)?;
            if norm2(&rn) <= (1.0 - c * alpha) * phi0 {
                return Ok(Some((qn, rn)));
            }
        }
        alpha *= 0.5;
    }
    Ok(None)
}

/// Unknowns and residual there.
type Point = (Vec<f64>, Vec<f64>);

/// A converged solve: unknowns, residual, iterations.
type Solved = (Vec<f64>, Vec<f64>, usize);

fn norm2(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// Damped Newton with backtracking on `½‖r‖²` (Dennis & Schnabel §6.3),
/// steps bounded per unknown by `limit` (a trust region, so that no step
/// drops a wheel through the ground, where the contact search loses it):
/// returns the solution, its residual and the iterations once the max norm
/// is below [`TARGET`], or below `tol` where the line search stalls; `None`
/// otherwise.
fn newton<F>(
    f: &mut F,
    mut q: Vec<f64>,
    h: &[f64],
    limit: &[f64],
    tol: f64,
    check: &dyn Fn(&[f64]) -> Result<(), RoverError>,
) -> Result<Option<Solved>, RoverError>
where
    F: FnMut(&[f64]) -> Result<Vec<f64>, RoverError>,
{
    let inf = |r: &[f64]| r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut r = f(&q)?;
    for it in 0..MAX_ITERATIONS {
        if inf(&r) <= TARGET {
            return Ok(Some((q, r, it)));
        }
        let jac = jacobian(f, &q, &r, h)?;
        let Some(dq) = gauss_newton_step(jac, &r) else {
            return Ok(None);
        };
        let shrink = dq
            .iter()
            .zip(limit)
            .fold(1.0f64, |m, (v, l)| m.min(l / v.abs().max(1e-300)));
        // Armijo condition with the Newton model slope −2φ0
        let Some((qn, rn)) = backtrack(f, &q, &dq, shrink, 1e-4, norm2(&r), check)? else {
            break;
        };
        q = qn;
        r = rn;
    }
    if inf(&r) <= tol {
        return Ok(Some((q, r, MAX_ITERATIONS)));
    }
    Ok(None)
}

/// Penetration at which the contact law at rest carries `load`, m; the law
/// is `model` (the one of the wheel's soil or its own, at its start).
fn depth_for_load(
    rover: &Rover,
    model: &dyn contact::ContactModel,
    load: f64,
) -> Result<Option<f64>, RoverError> {
    let p = rover.params();
    let radius = p.geometry.wheel_radius;
    // a contact law that fails (a plugin's error, a non-finite output) is
    // that error, with its message, not "no equilibrium"
    let fn_at = |depth: f64| -> Result<f64, RoverError> {
        let ci = ContactInput {
            radius,
            width: p.geometry.wheel_width,
            omega: 0.0,
            v_x: 0.0,
            v_y: 0.0,
            support: Support::Penetration { depth, rate: 0.0 },
        };
        let out = model.evaluate(&ci)?.check_finite(model.name())?;
        Ok(out.normal_force)
    };
    if load <= 0.0 {
        return Ok(Some(0.0));
    }
    let mut hi = (load / p.contact.stiffness).clamp(1e-9 * radius, radius);
    let mut lo = 0.0;
    while fn_at(hi)? < load {
        if hi >= radius {
            return Ok(None);
        }
        lo = hi;
        hi = (2.0 * hi).min(radius);
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if fn_at(mid)? < load {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-12 * radius {
            break;
        }
    }
    Ok(Some(0.5 * (lo + hi)))
}

/// The static solve of the module docs.
pub(crate) fn solve(rover: &Rover, x: f64, y: f64, yaw: f64) -> Result<Equilibrium, RoverError> {
    let p = rover.params();
    let radius = p.geometry.wheel_radius;
    let mut pb = Problem {
        rover,
        x,
        y,
        yaw,
        locked: p.differential == Differential::Locked,
        weight: p.total_mass() * p.gravity,
        length: 1.0,
        evaluations: 0,
    };
    let n = pb.n();
    // level pose, the highest ground point under a wheel centre touched
    let mut q0 = vec![0.0; n];
    let level = pb.state(&q0);
    let centres = rover.wheel_centres(&level, &RoverInput::default());
    let mut z = f64::NEG_INFINITY;
    let mut length: f64 = radius;
    for c in &centres {
        z = z.max(rover.terrain().height(c[0], c[1]) + radius - c[2]);
        length = length.max((c[0] - x).hypot(c[1] - y));
    }
    if !z.is_finite() {
        return Err(pb.fail());
    }
    q0[0] = z;
    pb.length = length;
    // stage 1: every wheel at the penetration that carries its static load
    let split = static_normal_forces(p);
    let mut target = [0.0; 6];
    for i in 0..6 {
        // a wheel cannot carry its load within the wheel radius: too soft
        // the law of this wheel: its own, or its soil's under its centre
        let model = rover.contact_model_at(i, centres[i][0], centres[i][1]);
        target[i] =
            depth_for_load(rover, model, split[i % 3].max(0.0))?.ok_or_else(|| pb.fail())?;
    }
    let d_scale = target
        .iter()
        .fold(0.0f64, |m, d| m.max(*d))
        .max(1e-6 * radius);
    let mut h = vec![1e-3 * d_scale / length; n];
    h[0] = 1e-3 * d_scale;
    let check = |q: &[f64]| -> Result<(), RoverError> {
        let tilt = p.limits.max_tilt;
        let joints = q[3..].iter().all(|a| a.abs() < std::f64::consts::FRAC_PI_2);
        if q.iter().all(|v| v.is_finite()) && q[1].abs() < tilt && q[2].abs() < tilt && joints {
            Ok(())
        } else {
            Err(RoverError::NoEquilibrium { x, y })
        }
    };
    // Gauss–Newton (least squares when locked: six wheels, five unknowns)
    let guess = gauss_newton_best(
        &mut pb,
        q0.clone(),
        &target,
        &h,
        1e-2 * d_scale / length,
        &check,
    )?
    .unwrap_or(q0);
    // stage 2: force and moment balance
    let mut limit = vec![0.2 * radius / length; n];
    limit[0] = 0.2 * radius;
    let mut bal = |q: &[f64]| pb.balance(q).map(|(r, _)| r);
    let (q, residual, iterations) = newton(&mut bal, guess, &h, &limit, TOLERANCE, &check)?
        .ok_or(RoverError::NoEquilibrium { x, y })?;
    check(&q)?;
    let (_, sf) = pb.balance(&q)?;
    if sf.depth.iter().flatten().any(|d| *d >= radius) {
        return Err(pb.fail());
    }
    Ok(Equilibrium {
        state: pb.state(&q),
        residual,
        iterations,
        evaluations: pb.evaluations,
        normal_force: sf.normal,
    })
}

/// Gauss–Newton on the (overdetermined) placement residual, returning the
/// point of least `‖r‖` met in a few iterations.
fn gauss_newton_best(
    pb: &mut Problem<'_>,
    mut q: Vec<f64>,
    target: &[f64; 6],
    h: &[f64],
    tol: f64,
    check: &dyn Fn(&[f64]) -> Result<(), RoverError>,
) -> Result<Option<Vec<f64>>, RoverError> {
    let mut place = |q: &[f64]| pb.placement(q, target);
    let mut r = place(&q)?;
    let mut best = None;
    for _ in 0..8 {
        let jac = jacobian(&mut place, &q, &r, h)?;
        let Some(dq) = gauss_newton_step(jac, &r) else {
            break;
        };
        // halve the step until it reduces the residual
        let step = backtrack(&mut place, &q, &dq, 1.0, 0.0, norm2(&r), check)?;
        let Some((qn, rn)) = step else { break };
        // a first guess: depths to 1 % of the largest target, or (least
        // squares) less than 10 % progress
        let done = rn.iter().all(|v| v.abs() <= tol) || norm2(&rn) > 0.9 * norm2(&r);
        q = qn;
        r = rn;
        best = Some(q.clone());
        if done {
            break;
        }
    }
    Ok(best)
}

//! # wall_climb FMU
//!
//! The planar wall-climb analysis of the ED4060 multi-terrain vehicle
//! (seed 002 §6.5.1–6.5.2, [`rover::wall_climb`]): wheel 1 against a vertical
//! wall, wheels 2 and 3 on the floor, all rolling without slip — six
//! constraints leave one degree of freedom θ (the angle of link 1). The
//! reduced Lagrange equation is integrated with the adaptive Dormand–Prince
//! 5(4) method of [`rover::ode`] (tolerances `numerics.rtol`,
//! `numerics.atol`, steps of at most `integration_step`, clipped to land on
//! every communication point; the proposed step carries over from one call
//! to the next and is part of the FMU state); the Lagrange multipliers λ1
//! (wall force on wheel 1), λ2, λ3 (floor forces on wheels 2 and 3) and the
//! rolling forces μ1..3 are outputs. When λ1 turns negative wheel 1 leaves
//! the wall, the constraints no longer hold and the analysis ends: the zero
//! of λ1 is located on the integrator's dense output, the step returns
//! fmi2Discard there and `leave_time` holds its time (seed: 2.73 s).
//!
//! The wheel torques are inputs (defaults: the seed's T_u = 280 N·m,
//! T_v = T_w = 50 N·m per wheel pair); every other number of the seed's
//! parameter script is a parameter.

use std::sync::OnceLock;

use fmi2::{
    Causality::*, Environment, Model, ModelDescription, ModelError, ModelInfo, Values, Variable,
};
use rover::ode;
use rover::wall_climb::{self, WallClimbParams};
use serde::{Deserialize, Serialize};

/// Value references (positions in the table).
pub mod vr {
    #![allow(missing_docs)]
    pub const G: u32 = 0;
    pub const M_BOX: u32 = 1;
    pub const I_BOX: u32 = 2;
    pub const L1: u32 = 3;
    pub const L2: u32 = 4;
    pub const L3: u32 = 5;
    pub const R: u32 = 6;
    pub const GAMMA: u32 = 7;
    pub const DELTA: u32 = 8;
    pub const M1: u32 = 9;
    pub const M2: u32 = 10;
    pub const M3: u32 = 11;
    pub const MW: u32 = 12;
    pub const THETA0: u32 = 13;
    pub const DT: u32 = 14;
    pub const T_U: u32 = 15;
    pub const T_V: u32 = 16;
    pub const T_W: u32 = 17;
    pub const THETA: u32 = 18;
    pub const THETA_DOT: u32 = 19;
    pub const WHEEL1_HEIGHT: u32 = 20;
    pub const LAMBDA1: u32 = 21;
    pub const LAMBDA2: u32 = 22;
    pub const LAMBDA3: u32 = 23;
    pub const MU1: u32 = 24;
    pub const MU2: u32 = 25;
    pub const MU3: u32 = 26;
    pub const ENERGY: u32 = 27;
    pub const DRIVE_WORK: u32 = 28;
    pub const LEAVE_TIME: u32 = 29;
    pub const ON_WALL: u32 = 30;
    pub const RTOL: u32 = 31;
    pub const ATOL: u32 = 32;
}

/// Smallest allowed largest step, s: one call may take at most
/// [`WORK_BUDGET`] steps.
const MIN_STEP: f64 = 1e-6;
/// Largest allowed largest step, s (the step-size control decides below it).
const MAX_STEP: f64 = 1.0;
/// Default largest step, s.
const DEFAULT_STEP: f64 = 0.1;
/// Integrator steps (accepted or rejected) one fmi2DoStep may take: about
/// 0.15 s of work (a Dormand–Prince step of the reduced equation, six
/// evaluations of θ̈ and one of λ1, costs about 3 us: a 10 ms step at
/// `integration_step` = 1 us, 10 000 steps, takes 28 ms).
const WORK_BUDGET: u64 = 50_000;

fn description() -> ModelDescription {
    use vr::*;
    let s = WallClimbParams::seed_002();
    // Physical ranges (declared and enforced, FMI min/max are inclusive):
    // lengths 1 cm .. 10 m, masses 1 g .. 10 t, inertia 1e-6 .. 1e5 kg m^2,
    // g 0.1 (small moons) .. 100 m/s^2 (10 g), angles strictly between 0
    // and pi (a link pair that folds flat has no wall-climb pose).
    let p = |vr, name, unit, start, (lo, hi): (f64, f64), desc| {
        Variable::real(vr, name, Parameter, unit, start)
            .range(lo, hi)
            .describe(desc)
    };
    const LENGTH: (f64, f64) = (0.01, 10.0);
    const MASS: (f64, f64) = (1e-3, 1e4);
    const ANGLE: (f64, f64) = (0.01, std::f64::consts::PI - 0.01);
    // The torques are inputs without a declared range (any finite torque is
    // a climb to analyse); one so large that the state overflows ends the
    // run with fmi2Discard, and no non-finite output is ever handed out.
    let torque =
        |vr, name, start, desc| Variable::real(vr, name, Input, "N.m", start).describe(desc);
    let ins = [T_U, T_V, T_W];
    let out = |vr, name, unit, desc| {
        Variable::real(vr, name, Output, unit, 0.0)
            .describe(desc)
            .depends_on(&ins)
    };
    let theta0 = s.start_angle().map_or(std::f64::consts::FRAC_PI_4, |a| {
        a.max(std::f64::consts::FRAC_PI_4)
    });
    let vars = vec![
        p(G, "g", "m/s2", s.g, (0.1, 100.0), "Gravitational acceleration (seed 002 section 6.5.2: g = 10)"),
        p(M_BOX, "m_box", "kg", s.m_box, MASS, "Box (chassis) mass M (seed: 40 kg)"),
        p(I_BOX, "i_box", "kg.m2", s.i_box, (1e-6, 1e5), "Box moment of inertia I = M (l_1^2 + l_2^2)/12"),
        p(L1, "l_1", "m", s.l1, LENGTH, "HALF length of link 1, the rocker arm to wheel 1 (seed: 0.75 m)"),
        p(L2, "l_2", "m", s.l2, LENGTH, "HALF length of link 2, the rocker arm to the bogie (seed: 0.375 m)"),
        p(L3, "l_3", "m", s.l3, LENGTH, "HALF length of the bogie links 3 and 4 (seed: 0.375 m)"),
        p(R, "r", "m", s.r, LENGTH, "Wheel radius (seed: (0.2575 + 0.2425)/2 m)"),
        p(GAMMA, "gamma", "rad", s.gamma, ANGLE, "Angle between links 1 and 2 (seed: pi/2)").display("deg"),
        p(DELTA, "delta", "rad", s.delta, ANGLE, "Angle between the bogie links 3 and 4 (seed: pi/2)").display("deg"),
        p(M1, "m_1", "kg", s.m1, MASS, "Mass of one link 1: aluminium tube, 2700 kg/m3 * 2 l_1 * pi (0.06^2 - 0.04^2)"),
        p(M2, "m_2", "kg", s.m2, MASS, "Mass of one link 2 (same tube)"),
        p(M3, "m_3", "kg", s.m3, MASS, "Mass of one bogie link (same tube)"),
        p(MW, "m_w", "kg", s.mw, MASS, "Mass of one wheel: aluminium ring 2700 * pi (r1^2 - r2^2) * 0.5 m"),
        p(THETA0, "theta_0", "rad", theta0, (0.01, std::f64::consts::FRAC_PI_2), "Initial angle of link 1 (from rest); seed: pi/4").display("deg"),
        p(DT, "integration_step", "s", DEFAULT_STEP, (MIN_STEP, MAX_STEP), "Largest step of the adaptive Dormand-Prince 5(4) integrator of the reduced equation (the step-size control of numerics.rtol/atol picks the step below it; steps are clipped at communication points): at least 1e-6 s, so that a 10 ms communication step is at most 1e4 steps; one call may take at most 5e4"),
        torque(T_U, "torque_u", s.t_u, "Drive torque of the wheel-1 pair T_u (seed: 280 N.m)"),
        torque(T_V, "torque_v", s.t_v, "Drive torque of the wheel-2 pair T_v (seed: 50 N.m)"),
        torque(T_W, "torque_w", s.t_w, "Drive torque of the wheel-3 pair T_w (seed: 50 N.m)"),
        out(THETA, "theta", "rad", "Angle of link 1").display("deg"),
        out(THETA_DOT, "theta_dot", "rad/s", "Rate of the angle of link 1"),
        out(WHEEL1_HEIGHT, "wheel1_height", "m", "Height of wheel 1's centre climbing the wall"),
        out(LAMBDA1, "lambda_1", "N", "Lagrange multiplier lambda1: normal force of the wall on wheel 1 (positive pushing it off the wall)"),
        out(LAMBDA2, "lambda_2", "N", "Lagrange multiplier lambda2: normal force of the floor on wheel 2"),
        out(LAMBDA3, "lambda_3", "N", "Lagrange multiplier lambda3: normal force of the floor on wheel 3"),
        out(MU1, "mu_1", "N", "Rolling-constraint (friction) force on wheel 1"),
        out(MU2, "mu_2", "N", "Rolling-constraint (friction) force on wheel 2"),
        out(MU3, "mu_3", "N", "Rolling-constraint (friction) force on wheel 3"),
        out(ENERGY, "energy", "J", "Kinetic plus potential energy"),
        out(DRIVE_WORK, "drive_work", "J", "Work done by the motors since the start (equals the energy gain)"),
        Variable::real(LEAVE_TIME, "leave_time", Output, "s", 0.0).describe("Time at which wheel 1 left the wall (lambda1 crossed zero, interpolated); 0 while on the wall"),
        Variable::boolean(ON_WALL, "on_wall", Output, true).describe("Whether wheel 1 is still against the wall"),
        p(RTOL, "numerics.rtol", "1", DEFAULT_RTOL, (1e-12, 1e-2), "Relative tolerance of the adaptive integrator (per step, of the larger of |theta|, |theta_dot| at its ends; Hairer-Norsett-Wanner I section II.4)"),
        p(ATOL, "numerics.atol", "1", DEFAULT_ATOL, (1e-14, 1e-2), "Absolute tolerance of the adaptive integrator, in rad for theta and rad/s for theta_dot"),
    ];
    ModelDescription::new(
        ModelInfo {
            model_name: "ED4060WallClimb",
            model_identifier: "wall_climb",
            description: "Planar wall climb of the ED4060 rocker-bogie vehicle with Lagrange multipliers (seed 002 section 6.5): normal forces on the three wheels until wheel 1 leaves the wall",
            version: env!("CARGO_PKG_VERSION"),
            author: "rover-fmu",
            start_time: 0.0,
            stop_time: 3.0,
            step_size: 0.01,
        },
        vec![],
        vars,
    )
    .unwrap_or_else(|e| panic!("wall_climb variable table is invalid: {e}"))
}

/// Default `numerics.rtol`.
const DEFAULT_RTOL: f64 = 1e-8;
/// Default `numerics.atol`, rad and rad/s.
const DEFAULT_ATOL: f64 = 1e-8;

/// The wall-climb model: the seed's parameters, torques read per step.
pub struct WallClimb {
    params: WallClimbParams,
    ode: ode::Config,
}

/// θ, θ̇, the time, the drive work, the leave time and the integrator's
/// proposed next step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClimbState {
    time: f64,
    theta: f64,
    theta_dot: f64,
    drive_work: f64,
    leave_time: Option<f64>,
    /// Step the integrator proposed at the end of the last call (None: the
    /// first call picks its starting step).
    h_next: Option<f64>,
}

impl WallClimb {
    fn with_torques(&self, values: &Values) -> WallClimbParams {
        WallClimbParams {
            t_u: values.real(vr::T_U),
            t_v: values.real(vr::T_V),
            t_w: values.real(vr::T_W),
            ..self.params.clone()
        }
    }
}

impl Model for WallClimb {
    type State = ClimbState;

    fn description() -> &'static ModelDescription {
        static D: OnceLock<ModelDescription> = OnceLock::new();
        D.get_or_init(description)
    }

    fn build(values: &Values, _env: &Environment) -> Result<Self, ModelError> {
        use vr::*;
        let r = |v| values.real(v);
        let params = WallClimbParams {
            g: r(G),
            t_u: r(T_U),
            t_v: r(T_V),
            t_w: r(T_W),
            m_box: r(M_BOX),
            i_box: r(I_BOX),
            l1: r(L1),
            l2: r(L2),
            l3: r(L3),
            r: r(R),
            gamma: r(GAMMA),
            delta: r(DELTA),
            m1: r(M1),
            m2: r(M2),
            m3: r(M3),
            mw: r(MW),
        };
        // integration_step's range [MIN_STEP, MAX_STEP] is declared and
        // enforced at set time by the FMI layer.
        let ode = ode::Config {
            rtol: r(RTOL),
            atol: r(ATOL),
            h_max: r(DT),
            max_steps: WORK_BUDGET,
        };
        Ok(WallClimb { params, ode })
    }

    fn initial_state(&self, values: &Values, start_time: f64) -> Result<ClimbState, ModelError> {
        let theta = values.real(vr::THETA0);
        let p = self.with_torques(values);
        let lambda = p.multipliers(theta, 0.0);
        if !(lambda[1] > 0.0 && lambda[2] > 0.0) {
            return Err(ModelError::Invalid(format!(
                "theta_0 = {theta} rad is not a valid start: the floor does not carry wheels 2 and 3 (lambda2 = {} N, lambda3 = {} N)",
                lambda[1], lambda[2]
            )));
        }
        Ok(ClimbState {
            time: start_time,
            theta,
            theta_dot: 0.0,
            drive_work: 0.0,
            leave_time: None,
            h_next: None,
        })
    }

    fn do_step(
        &self,
        s: &mut ClimbState,
        values: &Values,
        time: f64,
        h: f64,
    ) -> Result<(), ModelError> {
        if s.leave_time.is_some() {
            return Err(ModelError::Discard(
                "wheel 1 has left the wall; the wall-climb constraints no longer hold".into(),
            ));
        }
        let p = self.with_torques(values);
        // the fewest steps the largest step allows, against the budget
        fmi2::internal_steps(
            &format!("a communication step of {h} s"),
            h,
            self.ode.h_max,
            "integration_step",
            WORK_BUDGET,
        )?;
        let theta_start = s.theta;
        let run = wall_climb::advance(
            &p,
            time,
            [s.theta, s.theta_dot],
            time + h,
            s.h_next,
            &self.ode,
        )
        .map_err(|e| match e {
            ode::OdeError::StepSizeUnderflow { t, h } => ModelError::Discard(format!(
                "the wall-climb integrator's step fell to {h:e} s at t = {t} s (the state or theta'' became non-finite, e.g. a torque far too large for the vehicle)"
            )),
            ode::OdeError::Budget { t, steps } => ModelError::Discard(format!(
                "a communication step of {h} s needs more than the work budget of {steps} integrator steps per call (reached t = {t} s): loosen numerics.rtol / numerics.atol or make the communication step shorter"
            )),
        })?;
        s.theta = run.y[0];
        s.theta_dot = run.y[1];
        s.drive_work += p.drive_work(theta_start, s.theta);
        s.time = run.t;
        s.h_next = Some(run.h_next);
        if let Some(ev) = run.event {
            s.leave_time = Some(ev.t);
            return Err(ModelError::EndedEarly {
                message: format!(
                    "wheel 1 leaves the wall at t = {:.4} s (lambda1 crossed zero, located on the dense output; this call: {} evaluations of theta'', {} steps, {} rejected); seed 002 reports 2.73 s",
                    ev.t, run.evaluations, run.accepted, run.rejected
                ),
                time: ev.t,
            });
        }
        Ok(())
    }

    fn outputs(&self, s: &ClimbState, values: &mut Values) -> Result<(), ModelError> {
        use vr::*;
        let p = self.with_torques(values);
        let l = p.multipliers(s.theta, s.theta_dot);
        for (vr, x) in [
            (THETA, s.theta),
            (THETA_DOT, s.theta_dot),
            (WHEEL1_HEIGHT, p.wheel1_height(s.theta)),
            (LAMBDA1, l[0]),
            (LAMBDA2, l[1]),
            (LAMBDA3, l[2]),
            (MU1, l[3]),
            (MU2, l[4]),
            (MU3, l[5]),
            (ENERGY, p.energy(s.theta, s.theta_dot)),
            (DRIVE_WORK, s.drive_work),
            (LEAVE_TIME, s.leave_time.unwrap_or(0.0)),
        ] {
            values.set_real(vr, x);
        }
        values.set_boolean(ON_WALL, s.leave_time.is_none());
        Ok(())
    }
}

fmi2::export_fmu!(crate::WallClimb);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variable_table_is_valid() {
        assert!(
            WallClimb::description()
                .xml()
                .contains("modelIdentifier=\"wall_climb\"")
        );
    }
}

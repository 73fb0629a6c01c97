//! Six-wheeled rocker-bogie rover dynamics in 3D, with pluggable tire–soil
//! contact (`contact::ContactModel`) on any `terrain::Terrain`.
//!
//! # Model
//! Eleven rigid bodies: the chassis (with the differential), two rockers, two
//! bogies and six wheels. Reduced (joint) coordinates, 15 degrees of freedom:
//! * chassis centre-of-mass position `p` (world) and attitude, a unit
//!   quaternion (chassis → world); velocities `v_c`, `ω_b` in chassis axes;
//! * the differential angle `δ`: the left rocker turns `+δ`, the right rocker
//!   `−δ` relative to the chassis about its `+y` axis (seed 002 §5: "relative
//!   to the body, when one rocker goes up, the other rocker goes down …
//!   the body angle is halfway between the angles of the two rockers"; the
//!   same symmetric coupling as seed 004 §3 Fig. 9); the chassis pitch is thus
//!   the mean of the two rocker pitches by construction;
//! * the bogie angles `β_L`, `β_R` relative to the rockers (about `+y`);
//! * six wheel spin angles relative to their carriers (positive rolling forward).
//!
//! Frames: world `x` forward, `y` left, `z` up; chassis frame at the chassis
//! centre of mass, same axes in the level pose. Geometry follows seed 000
//! "Kinematics" (`l1`, `lb`, `γ` of the rocker, `l2`, `β` of the bogie, see
//! [`params::Geometry`]). Corner wheels (left/right front and rear) steer about
//! their carrier's `z` axis through the wheel centre; steering angles are
//! prescribed inputs (kinematic, their rate's inertial effect is neglected).
//!
//! # Equations of motion
//! With body Jacobians `J_k(q)` (centre-of-mass velocity and angular velocity
//! of body `k` in chassis axes as linear maps of `u`, module `kin`),
//! `M(q) = Σ_k J_kᵀ diag(m_k 1, I_k) J_k` and
//! `M u̇ = Σ_k J_kᵀ [m_k(g − a⁰_k); −(I_k α⁰_k + ω_k × I_k ω_k)] + Q_joint + Q_motor + Q_contact`,
//! where `a⁰`, `α⁰` are the velocity-product accelerations (`J̇u`, computed
//! analytically from the revolute chain, see `kin`). This is the projection of
//! the Newton–Euler equations of every body onto the joint coordinates
//! (Kane's / Lagrange's equations for a tree: seed 002 §6.1 in reduced form,
//! without multipliers). Joint damping acts on `δ̇`, `β̇`, the spin rates;
//! the motor torque acts on the spin coordinate (reaction on the carrier is
//! implicit in the relative coordinate).
//!
//! # Contact
//! For every wheel the closest point of the ground in the wheel's vertical
//! heading plane is found (module `ground`; handles steps, bumps and walls,
//! up to two contacts per wheel). The contact frame has `z` = ground normal,
//! `x = axle × z` normalized (the rolling direction in the wheel's plane:
//! forward on the floor, upward against a wall ahead), `y = z × x`; the wheel
//! centre's velocity in it, the spin rate and the penetration and its rate go
//! into [`contact::ContactInput`] with [`contact::Support::Penetration`]. The
//! returned forces act at the contact point; the moment about the axle is
//! replaced by the model's resistance torque (which already contains the
//! moment of the tangential stresses about the axle). A wheel whose
//! penetration is ≤ 0, or whose model returns zero normal force, is off the
//! ground: there is no adhesion (genuine loss of contact).
//!
//! # Numerics
//! Linearly implicit (semi-implicit) Euler with a fixed internal step
//! `≤ numerics.max_step`:
//! `(M − hC − h²K) Δu = h (f + h K u)`, `u⁺ = u + Δu`, `q⁺ = q ⊕ h u⁺`,
//! where `f` is the generalized force, `C = ∂f/∂u` (contact damping and
//! friction, joint damping, speed-controller gain) and `K = ∂f/∂q` restricted
//! to the contact penetration stiffness, both from finite differences of the
//! contact model in its inputs (so any model works, stiff or not). This is
//! L-stable for the stiff contact modes (Kw up to 1e6 N/m, Dw up to 1e4 N·s/m,
//! seed 002 §7) at steps of a millisecond, first-order accurate, and
//! deterministic. A communication step `H` is split into `ceil(H/max_step)`
//! equal internal steps; every dynamic variable (including controller
//! integrals and time) lives in [`RoverState`], so restoring a cloned state
//! continues bit-identically.
//!
//! # Validation against the seeds (tests/)
//! * Flat ground at rest: normal forces equal the lever rule of seed 000
//!   ("Normal Forces") to < 0.1 % once link and wheel weights are included
//!   ([`static_normal_forces`]), and the seed's own formula
//!   ([`quasi_static_normal_forces`]) to < 0.1 % with massless links.
//! * Seed 002 §6.5.2 wall climb ([`wall_climb`]): wheel 1 leaves the wall at
//!   2.734 s (seed: 2.73 s). The 3D compliant model with the same geometry,
//!   masses and torques jams in the wall–floor corner at 140 N·m per rocker
//!   wheel (wheel 1 also stands on the floor, whose friction takes part of
//!   the torque; the planar analysis has no floor constraint on wheel 1) and
//!   climbs at 150 N·m, leaving the wall at 1.28 s.
//! * Seed 002 §7.5.2 7 cm step (arrival speed 1.5 m/s assumed): impact
//!   peaks front > middle > rear; §7.5.1 one-sided obstacle: rockers turn
//!   opposite, chassis roll about a third of a rigid body's.
//! * Seed 004 §5 Fig. 11 bump: front wheel pushed back while climbing,
//!   middle wheel pushed forward while the rear climbs; wheels leave the
//!   ground at higher speed or lunar gravity; §3 EXP-1 increasing slope: the
//!   rover stalls where the load-weighted contact slope reaches atan μ and the
//!   slip (seed 004 convention) tends to −1.
//!
//! # Performance and the internal step
//! One simulated second of the Tohoku rover with the Pacejka model costs
//! about 9–12 ms at the default 1 ms internal step on the (shared) build
//! machine, i.e. ~80–100× real time; 1.5 ms gives ~130×. The 2 ms step is
//! ~2× faster than 1 ms but not robust with the stiff low-speed Pacejka slip
//! law (a 20 s run on a sinusoid tipped over), so the parameter files keep
//! 1 ms. The 200× target is not reached at 1 ms.
//!
//! # Use
//! ```text
//! let params = RoverParams::from_toml_str(include_str!("../../../models/rover/tohoku.toml"))?;
//! let rover = Rover::new(params, Box::new(my_contact_model), Box::new(Profile::flat(0.0)?))?;
//! let mut state = rover.initial_state(0.0, 0.0, 0.0)?;
//! rover.step(&mut state, &RoverInput::default(), 0.01)?;
//! let out = rover.outputs(&state, &RoverInput::default())?;
//! ```
#![forbid(unsafe_code)]

mod ground;
mod kin;
mod model;
pub mod params;
mod statics;
pub mod wall_climb;

pub use kin::{I_BOGIE, I_DELTA, I_SPIN, NDOF};
pub use model::{
    JacobianCache, Rover, RoverInput, RoverOutputs, RoverState, STEERED_WHEELS, WHEEL_NAMES,
    WheelOutput,
};
pub use params::{DriveMode, RockerWheel, RoverParams};
pub use statics::{quasi_static_normal_forces, static_normal_forces};

/// Why a rover operation failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RoverError {
    /// |roll| or |pitch| exceeded `limits.max_tilt`.
    #[error("rover tipped over at t = {time} s (roll {roll} rad, pitch {pitch} rad)")]
    TippedOver {
        /// Time of the step that tipped, s.
        time: f64,
        /// Roll, rad.
        roll: f64,
        /// Pitch, rad.
        pitch: f64,
    },
    /// A state variable became NaN or infinite.
    #[error("non-finite {what} at t = {time} s")]
    NonFinite {
        /// Time of the last good state, s.
        time: f64,
        /// What became non-finite.
        what: String,
    },
    /// A parameter is outside its physical range.
    #[error("rover parameter {name} = {value} is out of range: {rule}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        rule: &'static str,
    },
    /// An input is unusable.
    #[error("rover input {name} = {value} is invalid: {rule}")]
    InvalidInput {
        /// Input name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The rule it broke.
        rule: &'static str,
    },
    /// A communication step that is not finite and positive.
    #[error("invalid step size h = {h} s (must be finite and > 0)")]
    InvalidStep {
        /// The step given.
        h: f64,
    },
    /// The parameter text is not valid TOML for [`RoverParams`].
    #[error("rover parameter file: {0}")]
    Toml(String),
    /// The contact model failed.
    #[error(transparent)]
    Contact(#[from] contact::ContactError),
    /// The initial placement did not settle.
    #[error("no static equilibrium found for the rover placed at x = {x} m, y = {y} m")]
    NoEquilibrium {
        /// Requested x, m.
        x: f64,
        /// Requested y, m.
        y: f64,
    },
}

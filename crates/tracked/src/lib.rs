//! Track–terrain mechanics and a planar two-track skid-steered vehicle,
//! after seed 003 (Alexa et al., *Mathematics* 2023, 11, 3735, §5).
//!
//! # Model
//! * **Compaction resistance** (eq. 21, Bekker): a track of contact length l
//!   and width b carrying W sinks `z0 = (p/k)^(1/n)`, p = W/(b·l),
//!   k = kc/b + kphi, and meets `Rc = b·k·z0^(n+1)/(n+1)`
//!   ([`compaction_resistance`]).
//! * **Thrust** (eq. 21, Janosi–Hanamoto): at slip i the shear displacement
//!   grows linearly from the front, j = i·x, and the thrust is
//!   `F = (A·c + W·tan φ)·[1 − K/(i·l)·(1 − e^(−i·l/K))]`
//!   ([`janosi_hanamoto_thrust`], with the i → 0 limit by series).
//! * **Steady turning, closed form** (eqs. 22, 23, 35): outer/inner thrusts
//!   with load transfer, centrifugal term and the shift s0 of the turning
//!   centre ([`turning_thrusts`], [`turning_centre_shift`]), resisting moment
//!   ([`turning_resisting_moment`]) and the transverse coefficient μt
//!   ([`transverse_resistance_coefficient`]). μr from Rc or the cone index
//!   ([`longitudinal_resistance_coefficient`],
//!   [`longitudinal_resistance_coefficient_cone_index`]).
//! * **Shear-displacement field** (eqs. 24–33): for any hull twist and belt
//!   speed, the shear displacement and sliding direction at every point of
//!   each contact patch, integrated by Gauss–Legendre quadrature into
//!   longitudinal and lateral forces and yaw moments ([`track_shear_forces`]).
//! * **Vehicle** ([`TrackedVehicle`]): rigid hull in planar motion driven by
//!   the shear-field forces of both tracks plus compaction resistance;
//!   sprocket speed or torque inputs; immutable model + plain-data
//!   [`TrackedState`]; [`TrackedVehicle::step`] integrates with a linearly
//!   implicit Euler sub-step.
//! * **Steady states**: [`straight_line_steady_state`] (closed forms) and
//!   [`steady_turn`] (shear-field model solved for the sprocket speeds).
//!
//! # Coordinates and conventions (SI units)
//! Ground frame X, Y, heading ψ counter-clockwise. Body frame at the CG:
//! x forward, y left, z up; u, v body-frame velocities, r = ψ̇. The left track
//! centreline is at y = +B/2, the right at −B/2; the contact patches are
//! centred at x = −C_y (the CG is C_y ahead of the patch centre). Belt speed
//! V_t = r_s·ω is positive when the ground run moves rearwards (driving
//! forward). Slip i = (V_t − u_t)/max(|V_t|, |u_t|) (drive-positive, seed
//! 003's track slip; contact::slip_ratio_drive_positive). Forces are those
//! of the ground on the vehicle. No I/O, nothing knows about FMI.
//!
//! # Deviations from the printed seed
//! Typos in eqs. 21, 22, 23, 26, 32, 33 are corrected; each function
//! documents what was implemented and why. Two modelling choices go beyond
//! the seed: the shear-displacement field is written for any planar twist
//! (it reduces to eqs. 24–26 in a steady turn), with the contact time
//! `x′/max(|V_t|, |u_p|)` so that a braking track uses Wong's ground-point
//! form; and the stress direction is regularised where the sliding velocity
//! vanishes ([`DIRECTION_BLEND`]). Not modelled: longitudinal load
//! transfer, lateral CG offset C_x, track internal resistance, bulldozing,
//! slope.
#![forbid(unsafe_code)]

mod error;
mod params;
mod shear;
mod steady;
mod terra;
mod vehicle;

pub use error::TrackedError;
pub use params::{DriveMode, TrackedParams};
pub use shear::{
    DIRECTION_BLEND, PatchQuadrature, TrackMotion, TrackPatch, TrackShearForces, gauss_legendre,
    track_shear_forces,
};
pub use steady::{SteadyTurn, StraightLineSteadyState, steady_turn, straight_line_steady_state};
pub use terra::{
    compaction_resistance, janosi_hanamoto_thrust, longitudinal_resistance_coefficient,
    longitudinal_resistance_coefficient_cone_index, shear_development_factor, track_sinkage,
    transverse_resistance_coefficient, turning_centre_shift, turning_resisting_moment,
    turning_thrusts,
};
pub use vehicle::{
    JACOBIAN_REFRESH, MAX_SUBSTEPS_PER_STEP, RADIUS_LIMIT, SPEED_LIMIT_BAND, TrackOutputs,
    TrackedInput, TrackedOutputs, TrackedState, TrackedVehicle,
};

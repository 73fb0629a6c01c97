//! The configured rover, its state, inputs, outputs and the integrator.

use contact::{
    ContactInput, ContactModel, ContactOutput, ContactPartials, Support, slip_ratio_drive_negative,
    slip_ratio_drive_positive,
};
use nalgebra::{Matrix3, Quaternion, SMatrix, SVector, UnitQuaternion};
use std::cell::{Cell, Ref, RefCell};
use std::sync::{Arc, Mutex};

use serde::{Deserialize, Serialize};
use terrain::Terrain;

use crate::RoverError;
use crate::ground::{GroundContact, find_contacts};
use crate::kin::{self, BodyState, Config, Geom, I_BOGIE, I_DELTA, I_SPIN, NDOF, V3, WheelFrame};
use crate::params::{Differential, DriveMode, RoverParams};
use crate::ruts::RutMemory;

type MatN = SMatrix<f64, NDOF, NDOF>;
type VecN = SVector<f64, NDOF>;

/// Wheel order used by every per-wheel array: left front, left middle, left
/// rear, right front, right middle, right rear.
pub const WHEEL_NAMES: [&str; 6] = [
    "left_front",
    "left_middle",
    "left_rear",
    "right_front",
    "right_middle",
    "right_rear",
];

/// Wheels that steer (MER-style corner wheels), in the order of
/// [`RoverInput::steering`]: left front, left rear, right front, right rear.
pub const STEERED_WHEELS: [usize; 4] = [0, 2, 3, 5];

/// Inputs held constant over a communication step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RoverInput {
    /// Per wheel (order [`WHEEL_NAMES`]): motor torque in N·m
    /// ([`DriveMode::Torque`]) or commanded spin rate in rad/s
    /// ([`DriveMode::Speed`]). Positive drives forward.
    pub wheel: [f64; 6],
    /// Steering angles of the corner wheels, rad, positive turning the wheel's
    /// heading to the left (about the carrier's `+z`); order [`STEERED_WHEELS`].
    pub steering: [f64; 4],
}

/// Every dynamic variable of the rover (plain data; cloning and restoring it
/// continues bit-identically).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoverState {
    /// Simulation time, s.
    pub time: f64,
    /// Chassis centre of mass, world frame, m.
    pub position: [f64; 3],
    /// Chassis attitude, unit quaternion `[w, x, y, z]` (chassis → world).
    pub orientation: [f64; 4],
    /// Differential angle δ, rad (left rocker `+δ`, right `−δ` about chassis `+y`).
    pub differential: f64,
    /// Bogie angles relative to their rockers `[left, right]`, rad.
    pub bogie: [f64; 2],
    /// Wheel spin angles, rad.
    pub spin_angle: [f64; 6],
    /// Generalized velocities `[v_c (3, chassis frame, m/s), ω_b (3, chassis
    /// frame, rad/s), δ̇, β̇_L, β̇_R, ω_1..6]`.
    pub velocity: [f64; NDOF],
    /// Integral of the speed error of each wheel's PI controller, rad.
    pub motor_integral: [f64; 6],
    /// The contact Jacobian reused by the integrator (empty after
    /// [`Rover::initial_state`]; see the crate docs, "Numerics"). Part of the
    /// state so that a restored state continues bit-identically.
    #[serde(default)]
    pub jacobian: JacobianCache,
    /// The rut memory (largest sinkage carried per cell of the ground;
    /// empty and off unless the rover was built [`Rover::with_ruts`]).
    /// Updated after every accepted internal step; see [`crate::ruts`].
    #[serde(default)]
    pub ruts: RutMemory,
}

/// Numbers shared between copies of a state until one of them replaces
/// them: the kept contact Jacobian and iteration matrix (2–3 × 15² numbers)
/// change every few internal steps, the state is copied at every
/// communication step (the FMI layer's spare state, the outputs' evaluation
/// key), so a copy shares them (a reference count) instead of copying them.
/// A new value replaces the whole vector: written in place only when no
/// other state shares it (`Shared::set`), so a copy never sees a change.
/// Serialized as the plain sequence of numbers (the sharing is not data).
/// (`None` is empty: no allocation for the empty vectors of every
/// candidate state.)
#[derive(Debug, Clone, Default)]
pub struct Shared(Option<Arc<Vec<f64>>>);

impl Shared {
    /// The numbers, to change (copied first if another state shares them).
    pub fn make_mut(&mut self) -> &mut Vec<f64> {
        Arc::make_mut(self.0.get_or_insert_with(Default::default))
    }

    /// Replaces the numbers by `v`: in place if no other state shares them
    /// (no allocation), else in a vector of its own.
    fn set(&mut self, v: &[f64]) {
        match self.0.as_mut().and_then(Arc::get_mut) {
            Some(own) => {
                own.clear();
                own.extend_from_slice(v);
            }
            None => *self = Shared::from(v),
        }
    }

    /// Empties it (without freeing a vector no other state shares).
    fn clear(&mut self) {
        self.set(&[]);
    }

    /// Whether `self` and `other` hold the same numbers bit for bit (the same
    /// vector, or equal bits).
    fn same_bits(&self, other: &Shared) -> bool {
        match (&self.0, &other.0) {
            (Some(a), Some(b)) if Arc::ptr_eq(a, b) => true,
            _ => same_f64_bits(self, other),
        }
    }
}

impl std::ops::Deref for Shared {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        self.0.as_deref().map_or(&[], Vec::as_slice)
    }
}

impl PartialEq for Shared {
    fn eq(&self, other: &Shared) -> bool {
        **self == **other
    }
}

impl From<&[f64]> for Shared {
    fn from(v: &[f64]) -> Shared {
        Shared((!v.is_empty()).then(|| Arc::new(v.to_vec())))
    }
}

impl Serialize for Shared {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        (**self).serialize(s)
    }
}

impl<'de> Deserialize<'de> for Shared {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Shared, D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        Ok(Shared((!v.is_empty()).then(|| Arc::new(v))))
    }
}

/// The contact part of the integrator's Jacobian, `∂f/∂u` and `∂f/∂q`
/// (mapped onto `u`), kept between internal steps (simplified Newton).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JacobianCache {
    /// Contact damping `∂f/∂u`, `NDOF × NDOF`, column-major (row-major
    /// when `transposed`); empty: none yet, or the step-size control with
    /// `numerics.jacobian_reuse = 1`, which forms a fresh one at every step
    /// and keeps none.
    pub damping: Shared,
    /// Contact stiffness `∂f/∂q`, column-major `NDOF × NDOF` (empty with
    /// `damping`).
    pub stiffness: Shared,
    /// Internal steps taken with it so far.
    pub age: u32,
    /// Which contacts (bit `2·wheel + slot`) were active when it was formed.
    pub pattern: u32,
    /// Normal force of each contact (index `2·wheel + slot`) then, N.
    pub normal_force: Vec<f64>,
    /// Slip speed scale `max(|rω|, |v_x|)` of each contact then, m/s.
    pub speed: Vec<f64>,
    /// Contact normal of each contact then, in the chassis frame (index
    /// `3·(2·wheel + slot) + axis`; empty: not checked).
    #[serde(default)]
    pub normal: Vec<f64>,
    /// Whether `damping` and `stiffness` are stored row-major (the
    /// transposes, as the controlled step keeps them) instead of
    /// column-major.
    #[serde(default)]
    pub transposed: bool,
    /// The step-size control's memory (with `numerics.rtol > 0`).
    #[serde(default)]
    pub control: StepControl,
    /// The iteration matrix the controlled step last formed with this
    /// Jacobian, reused with it while it still holds (crate docs,
    /// "Step-size control"; empty: none).
    #[serde(default)]
    pub iteration: KeptIteration,
}

/// The iteration matrix `A = M − h (D + C) − h² K` of a controlled step
/// with a kept contact Jacobian `C`, `K` and what it was formed from; the
/// steps that reuse the Jacobian reuse `A` (and its factorization) while
/// `h`, `D` and the joint coordinates that `M` depends on still equal
/// these (`numerics.iteration_joint_tolerance`). Part of [`RoverState`] (inside
/// [`JacobianCache`]) so that a restored state continues bit-identically.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct KeptIteration {
    /// `A`, column-major `NDOF × NDOF` (empty: none).
    pub matrix: Shared,
    /// The `M` in it, column-major `NDOF × NDOF`: the steps that reuse `A`
    /// weight their error estimate with it (crate docs, "Step-size
    /// control"), so they form no mass matrix of their own (empty: none;
    /// `A` is then not reused).
    #[serde(default)]
    pub mass: Shared,
    /// The joint coordinates of the `M` in it: differential, bogies
    /// `[δ, β_L, β_R]`, rad.
    pub joints: [f64; 3],
    /// The steering angles of the `M` in it (the input's, per wheel), rad.
    pub steer: [f64; 6],
    /// The joint and motor damping `D` in it (the diagonal).
    pub damping: [f64; NDOF],
    /// The step `h` it was formed for, s.
    pub step: f64,
}

/// What the step-size control carries from one internal step to the next
/// (crate docs, "Step-size control"); part of [`RoverState`] (inside
/// [`JacobianCache`]) so that a restored state continues bit-identically.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct StepControl {
    /// Proposed next internal step, s (0: none yet, start at
    /// `numerics.event_step`).
    pub next_step: f64,
    /// `Δu / h` of the last accepted internal step (generalized
    /// accelerations, m/s² and rad/s²), valid when `has_accel`.
    pub accel: [f64; NDOF],
    /// Whether `accel` and `pattern` hold the last accepted step's values.
    pub has_accel: bool,
    /// Active contacts (bit `2·wheel + slot`) of the last accepted step.
    pub pattern: u32,
    /// Internal steps accepted so far (fixed or controlled).
    pub accepted: u64,
    /// Internal steps rejected by the error control so far.
    pub rejected: u64,
    /// Size of the last accepted controlled step, s (0: none yet); the
    /// spacing of the acceleration difference in the error estimate and the
    /// `h_n / h_{n−1}` of the predictive controller.
    #[serde(default)]
    pub last_step: f64,
    /// Error norm of the last accepted controlled step (0: none, or a step
    /// accepted without an estimate); the `err_n` of the predictive
    /// controller.
    #[serde(default)]
    pub last_err: f64,
    /// Controlled steps restarted at `numerics.event_step` without an error
    /// estimate because the active-contact pattern changed (first step
    /// included).
    #[serde(default)]
    pub restarts: u64,
    /// With `numerics.load_tolerance > 0`, the ground geometry at the start
    /// of the last accepted controlled step, for the next step's curvature
    /// estimate (flattened: the 12 contacts' world normals,
    /// index `2·wheel + slot`, zero where none, then the 6 wheels' world
    /// centres, m); empty otherwise (so that the default path copies
    /// nothing more per state).
    #[serde(default)]
    pub step_geometry: Vec<f64>,
}

/// Every contact's world ground normal (index `2·wheel + slot`, zero where
/// none) and every wheel's world centre at one state (the curvature limit,
/// [`StepControl::step_geometry`]).
type StepGeometry = ([[f64; 3]; 12], [[f64; 3]; 6]);

/// Where the wheel centres start in [`StepControl::step_geometry`] (after
/// the 12 normals), and its length: a [`StepGeometry`] flattened.
const STEP_CENTRES: usize = 12 * 3;
const STEP_GEOMETRY_LEN: usize = STEP_CENTRES + 6 * 3;

/// Per-wheel outputs.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct WheelOutput {
    /// Normal force of the (deepest) contact, N.
    pub normal_force: f64,
    /// Normal force of a second simultaneous contact (wheel in a corner), N.
    pub normal_force_secondary: f64,
    /// Contact angle of the second contact, rad (0 when there is none).
    pub contact_angle_secondary: f64,
    /// Longitudinal force on the wheel (positive = traction), N.
    pub longitudinal_force: f64,
    /// Lateral force on the wheel, N.
    pub lateral_force: f64,
    /// Resistance torque about the axle, N·m (sum over the wheel's contacts).
    pub resistance_torque: f64,
    /// Slip ratio, seed 000 convention (positive driving).
    pub slip_drive_positive: f64,
    /// Slip ratio, seed 004 convention (negative driving).
    pub slip_drive_negative: f64,
    /// Contact angle (seed 000), rad: 0 on flat ground, > 0 climbing.
    pub contact_angle: f64,
    /// Whether the ground carries the wheel (normal force > 0).
    pub in_contact: bool,
    /// Sinkage reported by the contact model, m.
    pub sinkage: f64,
    /// Geometric penetration of the rigid wheel into the ground, m.
    pub penetration: f64,
    /// Wheel spin rate relative to its carrier, rad/s.
    pub spin_rate: f64,
    /// Motor torque applied, N·m.
    pub motor_torque: f64,
    /// Wheel centre, world frame, m (from the body kinematics that place the
    /// wheel on the ground: chassis pose, differential, bogie, steering).
    pub centre: [f64; 3],
    /// Rut depth under the wheel, m: what the rut memory holds (largest
    /// sinkage carried) under its deepest contact point, or under its
    /// centre when it is off the ground; 0 with ruts off.
    #[serde(default)]
    pub rut_depth: f64,
}

/// Outputs of the rover at one instant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoverOutputs {
    /// Time, s.
    pub time: f64,
    /// Chassis centre of mass, world, m.
    pub position: [f64; 3],
    /// Roll (about world-aligned `x` after yaw and pitch), rad; Tait–Bryan
    /// z-y-x angles, `x` forward, `y` left, `z` up.
    pub roll: f64,
    /// Pitch, rad (rotation about `+y` left: positive = nose down).
    pub pitch: f64,
    /// Yaw, rad (positive turning left).
    pub yaw: f64,
    /// Chassis centre-of-mass velocity, world frame, m/s.
    pub velocity: [f64; 3],
    /// Chassis angular velocity, chassis frame, rad/s.
    pub angular_velocity: [f64; 3],
    /// Rocker angles relative to the chassis `[left, right] = [δ, −δ]`, rad.
    pub rocker: [f64; 2],
    /// Bogie angles relative to the rockers `[left, right]`, rad.
    pub bogie: [f64; 2],
    /// Differential angle δ, rad.
    pub differential: f64,
    /// Pitch of each rocker in the world `[left, right]`, rad (same convention
    /// as `pitch`); the differential keeps `pitch` at their mean (seed 002 §5).
    pub rocker_pitch_world: [f64; 2],
    /// Per wheel, order [`WHEEL_NAMES`].
    pub wheels: [WheelOutput; 6],
    /// Total drive power `Σ τ_i ω_i`, W.
    pub drive_power: f64,
    /// Kinetic energy `½uᵀMu`, J.
    pub kinetic_energy: f64,
    /// Gravitational potential energy `Σ m g z`, J.
    pub potential_energy: f64,
    /// Elastic energy of the contact springs `Σ ½ Kw d²` with
    /// `contact.stiffness`, J, for the spring–damper normal laws (coulomb,
    /// pacejka, yoshida: `Fn = Kw d + Dw ḋ`, where it is exact). Zero under
    /// any other law (bekker_wong: the soil reaction is the Bekker/Wong–Reece
    /// pressure–sinkage law, no elastic energy is modelled; a plugin: its
    /// normal law is unknown), so `total_energy` then omits the contact.
    pub elastic_energy: f64,
    /// Sum of the three energies, J.
    pub total_energy: f64,
}

/// The configured rover: parameters, contact model and terrain (immutable).
#[derive(Debug)]
pub struct Rover {
    params: RoverParams,
    contact: Box<dyn ContactModel>,
    terrain: Box<dyn Terrain>,
    geo: Geom,
    /// Whether the contact law's normal force is the linear spring–damper
    /// `Kw·d + Dw·ḋ` with `contact.stiffness` (seed 004 eq. 3, seed 002 §7):
    /// only then does `½·Kw·d²` measure stored energy (see
    /// [`Rover::with_spring_contact`]).
    spring_contact: bool,
    /// Further contact models (index `k ≥ 1` of [`Rover::model`] is
    /// `extra_models[k − 1]`; index 0 is `contact`): the soil map's and the
    /// per-wheel overrides'.
    extra_models: Vec<Box<dyn ContactModel>>,
    /// Soil ids over the map, if the soil varies ([`Rover::with_soil_map`]).
    soil_map: Option<Box<dyn SoilIds>>,
    /// Model index per soil id (id 0 → 0, the default model).
    soil_model: Vec<usize>,
    /// Per-wheel override of the model index.
    wheel_model: [Option<usize>; 6],
    /// Rut cell side, m (0: no ruts; [`Rover::with_ruts`]).
    rut_cell: f64,
    /// The last evaluation made for [`Rover::outputs`], kept for the next
    /// internal step (see [`EvalCache`]).
    eval_cache: Mutex<EvalCache>,
    /// Scratch evaluation of [`Rover::step`], kept between calls so that a
    /// communication step does not zero a fresh one (its contents on entry
    /// never matter: every internal step evaluates into it first).
    scratch: Scratch,
    /// The last kept iteration matrix factored, with the matrix (a pure
    /// cache keyed by its bits, [`Rover::kept_lu`]).
    lu_cache: LuCache,
}

/// [`Rover::step`]'s scratch evaluation (see the field).
struct Scratch(Mutex<Box<Evaluation>>);

/// See [`Rover::kept_lu`].
struct LuCache(Mutex<Option<(MatN, IterationLu)>>);

/// A step's factored iteration matrix: its own (in a slot of the caller's,
/// so that the 1.6 kB factorization is neither copied nor moved with the
/// step's results), or the rover's cached one (held locked while the step
/// uses it, [`Rover::kept_lu`]).
enum LuRef<'a> {
    Own(&'a IterationLu),
    Cached(std::sync::MutexGuard<'a, Option<(MatN, IterationLu)>>),
}

impl std::ops::Deref for LuRef<'_> {
    type Target = IterationLu;
    fn deref(&self) -> &IterationLu {
        match self {
            LuRef::Own(lu) => lu,
            // (`kept_lu` hands out a guard only with the cache filled)
            LuRef::Cached(guard) => match guard.as_ref() {
                Some((_, lu)) => lu,
                None => unreachable!("a cached LU reference to an empty cache"),
            },
        }
    }
}

impl std::fmt::Debug for LuCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("LuCache")
    }
}

impl std::fmt::Debug for Scratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Scratch")
    }
}

/// Distance, in rut cells, ahead of a moving wheel's lowest point along its
/// travel at which the memory `under` it is read ([`Rover::rut_reading`]:
/// clear of the strip the wheel itself pressed at its last accepted step).
const RUT_UNDER_LEAD: f64 = 2.5;

/// Longitudinal speed band, m/s, over which the reading of the memory under
/// a wheel moves from the point itself (at rest) to [`RUT_UNDER_LEAD`] cells
/// ahead ([`Rover::rut_reading`]). Assumed: 5 mm/s, far below rover driving
/// speeds (MER 5 cm/s and up); a wheel that slow crosses a 2 cm cell in 4 s.
const RUT_TRAVEL_BLEND_SPEED: f64 = 0.005;

/// The contact law's view of a rut reading.
fn soil_memory(r: &RutReading) -> contact::SoilMemory {
    contact::SoilMemory {
        under: r.under,
        ahead: r.ahead,
        behind: r.behind,
    }
}

impl SoilIds for terrain::SoilMap {
    fn id_at(&self, x: f64, y: f64) -> usize {
        terrain::SoilMap::id_at(self, x, y)
    }
    fn max_id(&self) -> usize {
        terrain::SoilMap::max_id(self)
    }
}

/// A map of soil ids over the ground plane, as the rover reads it (one
/// contact model per id, [`Rover::with_soil_map`]); implemented for
/// `terrain::SoilMap`.
pub trait SoilIds: Send + Sync + std::fmt::Debug {
    /// The soil id at `(x, y)` (world, m).
    fn id_at(&self, x: f64, y: f64) -> usize;
    /// The largest id anywhere on the map.
    fn max_id(&self) -> usize;
}

/// What the rut memory holds around one contact, m (largest sinkage
/// carried): under the contact point, and ahead of / behind it along the
/// wheel's heading at the entry distance (see [`Rover::rut_reading`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct RutReading {
    /// Under the contact point.
    pub under: f64,
    /// Ahead of it (along the heading).
    pub ahead: f64,
    /// Behind it.
    pub behind: f64,
}

/// A soft pin and extra damping used while settling the initial condition.
#[derive(Debug, Clone, Copy)]
struct Settle {
    target: [f64; 2],
    yaw: f64,
    /// Mass-proportional damping rate, 1/s.
    alpha: f64,
    /// Pin natural frequency, rad/s.
    omega: f64,
}

/// One contact, evaluated.
#[derive(Debug, Clone, Copy)]
struct EvalContact {
    ground: GroundContact,
    out: ContactOutput,
    v_x: f64,
}

/// Everything the integrator and the outputs need at one state.
struct Evaluation {
    /// Mass and centre (chassis frame) of every body, for the potential energy.
    body_mass_centre: [(f64, V3); 11],
    /// The mass matrix, formed in place from `bodies` when first asked for
    /// ([`Evaluation::mass`]; `mass_formed` says whether it is): a
    /// controlled step that solves with its kept iteration matrix needs
    /// none (its error estimate takes the mass matrix kept with it,
    /// [`KeptIteration::mass`]).
    mass: RefCell<MatN>,
    mass_formed: Cell<bool>,
    /// Generalized applied forces minus velocity-product inertial forces.
    force: VecN,
    /// ∂force/∂u of the joints and motors (a diagonal, always fresh).
    damping: VecN,
    /// The transpose of ∂force/∂u of the contacts (formed here when
    /// `refreshed`; otherwise whatever an earlier evaluation left, never
    /// read: the step takes the state's kept Jacobian then). Transposed so
    /// that a row of the Jacobian is contiguous in the column-major storage:
    /// a contact adds a row's six chassis columns as one run
    /// ([`Rover::contact_jacobian`]).
    contact_damping_t: MatN,
    /// Whether the contact Jacobian was formed at this evaluation.
    refreshed: bool,
    /// Contact pattern, normal forces and speed scales (see [`JacobianCache`]).
    pattern: u32,
    normal_force: [f64; 12],
    speed: [f64; 12],
    normal: [[f64; 3]; 12],
    /// The transpose of ∂force/∂q mapped onto u (contact penetration
    /// stiffness; formed here when `refreshed`, like `contact_damping_t`).
    stiffness_t: MatN,
    contacts: [[Option<EvalContact>; 2]; 6],
    motor: [f64; 6],
    motor_saturated: [bool; 6],
    rotation: Matrix3<f64>,
    /// Wheel centres, chassis frame (from the same body kinematics).
    wheel_centre: [V3; 6],
    /// Scratch: the bodies and wheel frames of the kinematics.
    bodies: [BodyState; 11],
    wheels: [WheelFrame; 6],
}

impl Evaluation {
    /// An evaluation to be filled by [`Rover::evaluate_into`] (zero Jacobians).
    fn empty() -> Evaluation {
        Evaluation {
            body_mass_centre: [(0.0, V3::zeros()); 11],
            mass: RefCell::new(MatN::zeros()),
            mass_formed: Cell::new(false),
            force: VecN::zeros(),
            damping: VecN::zeros(),
            contact_damping_t: MatN::zeros(),
            refreshed: false,
            pattern: 0,
            normal_force: [0.0; 12],
            speed: [0.0; 12],
            normal: [[0.0; 3]; 12],
            stiffness_t: MatN::zeros(),
            contacts: [[None; 2]; 6],
            motor: [0.0; 6],
            motor_saturated: [false; 6],
            rotation: Matrix3::zeros(),
            wheel_centre: [V3::zeros(); 6],
            bodies: [BodyState::ZERO; 11],
            wheels: [WheelFrame::ZERO; 6],
        }
    }

    /// The mass matrix at this evaluation's state ([`mass_matrix_into`] of
    /// its bodies), formed once.
    fn mass(&self) -> Ref<'_, MatN> {
        if !self.mass_formed.get() {
            mass_matrix_into(&self.bodies, &mut self.mass.borrow_mut());
            self.mass_formed.set(true);
        }
        self.mass.borrow()
    }
}

/// The mass matrix `M = Σ_k J_kᵀ diag(m_k 1, I_k) J_k` of the bodies (crate
/// docs), with the block of the six chassis columns, common to every body
/// (`J_k = [1, −[r_k×]; 0, 1]` there), summed first as the composite rigid
/// body about the chassis centre: `[Σm 1, −[c×]; [c×], Σ(I_k + m_k(|r_k|² 1 −
/// r_k r_kᵀ))]`, `c = Σ m_k r_k` (the parallel-axis theorem; Featherstone,
/// *Rigid Body Dynamics Algorithms*, 2008, §2.13 and the composite-rigid-body
/// algorithm of §6.2). Only the joint columns of each body (differential,
/// bogie, spin) are then formed pair by pair. Symmetric bit for bit (the
/// lower triangle is the mirrored upper one). Written into `upper`.
fn mass_matrix_into(bodies: &[BodyState; 11], upper: &mut MatN) {
    // upper triangle (a body's Jacobian columns are in increasing index
    // order), mirrored below
    // (the storage slice: nalgebra's `fill` walks the strided iterator)
    upper.as_mut_slice().fill(0.0);
    let mut m_total = 0.0;
    let mut first_moment = V3::zeros();
    let mut rot_inertia = Matrix3::zeros();
    for b in bodies {
        let j = &b.jac;
        let im = b.inertia;
        let r = b.r;
        m_total += b.mass;
        first_moment += r * b.mass;
        rot_inertia +=
            im + (Matrix3::from_diagonal_element(r.norm_squared()) - r * r.transpose()) * b.mass;
        // the joint columns (after the six chassis columns of `base`)
        for a in 6..j.n {
            let ia = j.idx[a];
            let lin_a = j.lin[a] * b.mass;
            let ang_a = im * j.ang[a];
            // against the chassis columns: e_k·(m l) and (e_k×r)·(m l) + e_k·(I a)
            let rot_col = r.cross(&lin_a) + ang_a;
            for k in 0..3 {
                upper[(k, ia)] += lin_a[k];
                upper[(3 + k, ia)] += rot_col[k];
            }
            for c in a..j.n {
                upper[(ia, j.idx[c])] += lin_a.dot(&j.lin[c]) + ang_a.dot(&j.ang[c]);
            }
        }
    }
    // the chassis block: m 1, −[c×] (column j of −[c×] is e_j × c), Θ
    let c = first_moment;
    let cross_cols = [[0.0, -c.z, c.y], [c.z, 0.0, -c.x], [-c.y, c.x, 0.0]];
    for k in 0..3 {
        upper[(k, k)] = m_total;
        for jc in 0..3 {
            upper[(k, 3 + jc)] = cross_cols[jc][k];
            if jc >= k {
                upper[(3 + k, 3 + jc)] = rot_inertia[(k, jc)];
            }
        }
    }
    // mirror the upper triangle below (column-major storage: (r, c) at
    // c·NDOF + r)
    let m = upper.as_mut_slice();
    for c in 0..NDOF {
        for r in c + 1..NDOF {
            m[c * NDOF + r] = m[r * NDOF + c];
        }
    }
}

/// The kinetic energy `½ uᵀ M u` as `Σ_k ½ (m_k |v_k|² + ω_kᵀ I_k ω_k)` of the
/// bodies' velocities `v_k = J_lin u` and angular velocities `ω_k` (the
/// kinematics' `ω_b + Ω_rel`, which is `J_ang u`) at the `u` the bodies
/// were formed with: the same sum as the mass matrix's, without forming it.
fn kinetic_energy(bodies: &[BodyState; 11], u: &[f64; NDOF]) -> f64 {
    bodies
        .iter()
        .map(|b| {
            let v = b.jac.lin_vel(u);
            0.5 * (b.mass * v.norm_squared() + b.omega.dot(&(b.inertia * b.omega)))
        })
        .sum()
}

/// The evaluation [`Rover::outputs`] made, with the state and input it was
/// made at: the outputs after a communication step need the evaluation at
/// its end state, which is exactly the evaluation the next communication
/// step starts with (same state, same Jacobian-reuse decision) when the
/// input did not change. The next internal step takes it from here instead
/// of evaluating again, so a step with outputs costs one evaluation per
/// internal step, as a step without them.
///
/// Keyed by content, never by trust: the next step uses it only if its
/// state and input equal the key bit for bit (every `f64` compared by its
/// bits, the state's Jacobian cache and step control included), so a state
/// restored by fmi2SetFMUstate or deserialized, a changed input or a second
/// state stepped with the same [`Rover`] simply misses and evaluates. The
/// evaluation is a pure function of the rover, the state and the input, so
/// a hit gives the same numbers a fresh evaluation gives.
struct EvalCache {
    /// Whether `ev` holds the evaluation at `key`.
    valid: bool,
    /// Whether `ev` was made with `Jac::Fresh` (else `Jac::Reuse` of the
    /// key state's Jacobian): only a step making the same request takes it.
    fresh: bool,
    /// The state and input `ev` was made at (kept, and copied into, once
    /// there is one: no allocation per step).
    key: Option<(RoverState, RoverInput)>,
    /// (boxed: a hit hands it to the step by swapping pointers)
    ev: Box<Evaluation>,
}

impl std::fmt::Debug for EvalCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EvalCache")
            .field("valid", &self.valid)
            .field("time", &self.key.as_ref().map(|(s, _)| s.time))
            .finish_non_exhaustive()
    }
}

impl EvalCache {
    fn empty() -> EvalCache {
        EvalCache {
            valid: false,
            fresh: false,
            key: None,
            ev: Box::new(Evaluation::empty()),
        }
    }

    /// Whether the cache holds the evaluation at `state`, `input`.
    fn holds(&self, state: &RoverState, input: &RoverInput) -> bool {
        match &self.key {
            Some((s, i)) => self.valid && same_input(i, input) && s.same_bits(state),
            None => false,
        }
    }

    /// Records that `ev` now holds the evaluation at `state`, `input`.
    fn set_key(&mut self, state: &RoverState, input: &RoverInput) {
        match &mut self.key {
            Some((s, i)) => {
                s.copy_from(state);
                *i = *input;
            }
            None => self.key = Some((state.clone(), *input)),
        }
        self.valid = true;
    }
}

/// Bitwise equality of two `f64` slices (`-0` differs from `0`, a NaN
/// equals the same NaN): what makes two evaluations' inputs the same.
fn same_f64_bits(a: &[f64], b: &[f64]) -> bool {
    // the bits as integers: slice equality of `u64` is one `memcmp`
    bytemuck::cast_slice::<f64, u64>(a) == bytemuck::cast_slice::<f64, u64>(b)
}

fn same_input(a: &RoverInput, b: &RoverInput) -> bool {
    let RoverInput { wheel, steering } = a;
    same_f64_bits(wheel, &b.wheel) && same_f64_bits(steering, &b.steering)
}

impl RoverState {
    /// The rover at rest at t = 0 in the pose `position`, `orientation`
    /// (unit quaternion `[w, i, j, k]`), `differential`, `bogie`: spin
    /// angles, velocities and motor integrals zero, an empty Jacobian cache
    /// and rut memory (nothing allocated).
    pub(crate) fn at_rest(
        position: [f64; 3],
        orientation: [f64; 4],
        differential: f64,
        bogie: [f64; 2],
    ) -> RoverState {
        RoverState {
            time: 0.0,
            position,
            orientation,
            differential,
            bogie,
            spin_angle: [0.0; 6],
            velocity: [0.0; NDOF],
            motor_integral: [0.0; 6],
            jacobian: JacobianCache::default(),
            ruts: RutMemory::default(),
        }
    }

    /// A state to hold a step's candidate motion ([`Rover::advance`]).
    fn motion_scratch() -> RoverState {
        RoverState::at_rest([0.0; 3], [1.0, 0.0, 0.0, 0.0], 0.0, [0.0; 2])
    }

    /// Takes the motion of `next` (time, coordinates, velocities, motor
    /// integrals), keeping this state's Jacobian cache and rut memory (a
    /// step's candidate starts from its state's motion, and is committed
    /// back the same way).
    fn take_motion(&mut self, next: &RoverState) {
        self.time = next.time;
        self.position = next.position;
        self.orientation = next.orientation;
        self.differential = next.differential;
        self.bogie = next.bogie;
        self.spin_angle = next.spin_angle;
        self.velocity = next.velocity;
        self.motor_integral = next.motor_integral;
    }

    /// Makes `self` a copy of `src` (equal to `src.clone()`), reusing the
    /// Jacobian's vectors instead of allocating new ones. Every field is
    /// named (no `..`), so a field added to [`RoverState`] does not compile
    /// until it is copied here (and compared in [`RoverState::same_bits`]).
    pub fn copy_from(&mut self, src: &RoverState) {
        let RoverState {
            time,
            position,
            orientation,
            differential,
            bogie,
            spin_angle,
            velocity,
            motor_integral,
            jacobian,
            ruts,
        } = src;
        self.time = *time;
        self.position = *position;
        self.orientation = *orientation;
        self.differential = *differential;
        self.bogie = *bogie;
        self.spin_angle = *spin_angle;
        self.velocity = *velocity;
        self.motor_integral = *motor_integral;
        let JacobianCache {
            damping,
            stiffness,
            age,
            pattern,
            normal_force,
            speed,
            normal,
            transposed,
            control,
            iteration,
        } = jacobian;
        let j = &mut self.jacobian;
        // (the matrices shared, `Shared`: reference counts)
        j.damping.clone_from(damping);
        j.stiffness.clone_from(stiffness);
        j.age = *age;
        j.pattern = *pattern;
        j.normal_force.clone_from(normal_force);
        j.speed.clone_from(speed);
        j.normal.clone_from(normal);
        j.transposed = *transposed;
        j.control = control.clone();
        let KeptIteration {
            matrix,
            mass,
            joints,
            steer,
            damping,
            step,
        } = iteration;
        let i = &mut j.iteration;
        i.matrix.clone_from(matrix);
        i.mass.clone_from(mass);
        i.joints = *joints;
        i.steer = *steer;
        i.damping = *damping;
        i.step = *step;
        // the rut tiles are shared (`Arc`) until written: this copies pointers
        self.ruts.clone_from(ruts);
    }

    /// Whether `self` and `other` are the same state bit for bit (every
    /// `f64` by its bits; unlike `==`, `-0 ≠ 0`). Cheapest differences
    /// first: two states of one run differ in `time`.
    pub fn same_bits(&self, other: &RoverState) -> bool {
        let RoverState {
            time,
            position,
            orientation,
            differential,
            bogie,
            spin_angle,
            velocity,
            motor_integral,
            jacobian,
            ruts,
        } = self;
        let JacobianCache {
            damping,
            stiffness,
            age,
            pattern,
            normal_force,
            speed,
            normal,
            transposed,
            control,
            iteration,
        } = jacobian;
        let KeptIteration {
            matrix,
            mass,
            joints,
            steer,
            damping: iteration_damping,
            step,
        } = iteration;
        let StepControl {
            next_step,
            accel,
            has_accel,
            pattern: control_pattern,
            accepted,
            rejected,
            last_step,
            last_err,
            restarts,
            step_geometry,
        } = control;
        let o = &other.jacobian;
        let oc = &o.control;
        time.to_bits() == other.time.to_bits()
            && same_f64_bits(velocity, &other.velocity)
            && same_f64_bits(position, &other.position)
            && same_f64_bits(orientation, &other.orientation)
            && differential.to_bits() == other.differential.to_bits()
            && same_f64_bits(bogie, &other.bogie)
            && same_f64_bits(spin_angle, &other.spin_angle)
            && same_f64_bits(motor_integral, &other.motor_integral)
            && *age == o.age
            && *pattern == o.pattern
            && same_f64_bits(normal_force, &o.normal_force)
            && same_f64_bits(speed, &o.speed)
            && same_f64_bits(normal, &o.normal)
            && *transposed == o.transposed
            && next_step.to_bits() == oc.next_step.to_bits()
            && same_f64_bits(accel, &oc.accel)
            && *has_accel == oc.has_accel
            && *control_pattern == oc.pattern
            && *accepted == oc.accepted
            && *rejected == oc.rejected
            && last_step.to_bits() == oc.last_step.to_bits()
            && last_err.to_bits() == oc.last_err.to_bits()
            && *restarts == oc.restarts
            && same_f64_bits(step_geometry, &oc.step_geometry)
            && damping.same_bits(&o.damping)
            && stiffness.same_bits(&o.stiffness)
            && step.to_bits() == o.iteration.step.to_bits()
            && same_f64_bits(iteration_damping, &o.iteration.damping)
            && same_f64_bits(joints, &o.iteration.joints)
            && same_f64_bits(steer, &o.iteration.steer)
            && matrix.same_bits(&o.iteration.matrix)
            && mass.same_bits(&o.iteration.mass)
            && same_rut_bits(ruts, &other.ruts)
    }
}

/// Whether two rut memories hold the same cells bit for bit (shared tiles,
/// the usual case after a copy, by pointer).
fn same_rut_bits(a: &RutMemory, b: &RutMemory) -> bool {
    a.cell.to_bits() == b.cell.to_bits()
        && a.tiles.len() == b.tiles.len()
        && a.tiles.iter().zip(&b.tiles).all(|(x, y)| {
            x.i == y.i
                && x.j == y.j
                && (std::sync::Arc::ptr_eq(&x.depth, &y.depth)
                    || x.depth
                        .iter()
                        .zip(y.depth.iter())
                        .all(|(p, q)| p.to_bits() == q.to_bits()))
        })
}

/// Which contact Jacobian an evaluation forms.
#[derive(Clone, Copy)]
enum Jac<'a> {
    /// None (outputs only).
    No,
    /// Always a fresh one.
    Fresh,
    /// A fresh one only if this cache may no longer be used.
    Reuse(&'a JacobianCache),
}

/// What the finite differences of one contact need.
#[derive(Clone, Copy)]
struct PendingJac {
    wheel: usize,
    body: usize,
    /// Contact model index ([`Rover::model`]) and the rut memory read.
    model: usize,
    rut: Option<RutReading>,
    /// Contact-law inputs `(v_x, v_y, ω, −ḋ)` (see `evaluate`).
    s_in: [f64; 4],
    depth: f64,
    /// The law's answer at `s_in`, `depth`.
    out: ContactOutput,
    /// The contact point relative to the wheel centre and the axle
    /// (chassis frame): the generalized forces of a wrench follow from
    /// them ([`wrench_columns`]).
    arm: V3,
    axle: V3,
    /// Contact axes `t_x`, `t_y`, `n` in the chassis frame.
    dirs: [V3; 3],
}

/// Every body Jacobian's six chassis columns come first (`kin::BodyJac`).
const CHASSIS: usize = kin::CHASSIS_COLUMNS;

/// The rows of `B` (4×15, `s = B u`: a contact's `(v_x, v_y, ω, −ḋ)` from
/// the velocities) on the wheel Jacobian's non-zero columns (column `c`
/// here is column `jac.idx[c]`, zero past `jac.n`), and how many leading
/// columns are the chassis columns 0..6 (6, or 0 for a Jacobian without
/// that structure). Those six come from their structure, `t·e_k = t_k` and
/// `t·(e_k × r) = (r × t)_k`: nalgebra's `(a + b) + c` dot of those columns
/// has the same non-zero products and sums, and the `0.0 +` (`0.0 −`)
/// makes a zero +0 either way, so the rows equal the dot products' bit for
/// bit (tested).
#[inline]
fn b_rows_into(
    jac: &kin::BodyJac,
    dirs: &[V3; 3],
    wheel: usize,
    b_rows: &mut [[f64; kin::MAX_COLUMNS]; 4],
) -> usize {
    let [t_x, t_y, n_c] = *dirs;
    let n = jac.n;
    let idx = &jac.idx[..n];
    let run = if idx.len() >= CHASSIS && (0..CHASSIS).all(|k| idx[k] == k) {
        CHASSIS
    } else {
        0
    };
    *b_rows = [[0.0; kin::MAX_COLUMNS]; 4];
    if run == CHASSIS {
        let (r_tx, r_ty, r_n) = (jac.r.cross(&t_x), jac.r.cross(&t_y), jac.r.cross(&n_c));
        for k in 0..3 {
            b_rows[0][k] = 0.0 + t_x[k];
            b_rows[1][k] = 0.0 + t_y[k];
            b_rows[3][k] = 0.0 - n_c[k];
            b_rows[0][3 + k] = 0.0 + r_tx[k];
            b_rows[1][3 + k] = 0.0 + r_ty[k];
            b_rows[3][3 + k] = 0.0 - r_n[k];
        }
    }
    for c in run..n {
        // (`0.0 +`, `0.0 −`: the sums the dense rows were, signed zeros alike)
        b_rows[0][c] = 0.0 + t_x.dot(&jac.lin[c]);
        b_rows[1][c] = 0.0 + t_y.dot(&jac.lin[c]);
        b_rows[2][c] = if idx[c] == I_SPIN + wheel { 1.0 } else { 0.0 };
        b_rows[3][c] = 0.0 - n_c.dot(&jac.lin[c]);
    }
    run
}

/// `m` without its component along the unit vector `axle`.
#[inline]
fn perp_to(m: &V3, axle: &V3) -> V3 {
    m - axle * m.dot(axle)
}

/// A contact's wrench on its wheel body at the wheel centre (chassis axes)
/// from the components `w = (Fx, Fy, Fn, Mres)` along the contact axes
/// `dirs = (t_x, t_y, n)`: the force `Fx t_x + Fy t_y + Fn n` and the
/// moment of that force at `arm` (the contact point from the centre)
/// without its axle component, minus `Mres` about the axle.
#[inline]
fn contact_wrench(dirs: &[V3; 3], arm: &V3, axle: &V3, w: &[f64; 4]) -> (V3, V3) {
    let force = dirs[0] * w[0] + dirs[1] * w[1] + dirs[2] * w[2];
    let moment = perp_to(&arm.cross(&force), axle) - axle * w[3];
    (force, moment)
}

/// The generalized force columns `G` (15×4) of a contact's wrench
/// components `w = (Fx, Fy, Fn, Mres)` on the wheel Jacobian's columns
/// (entry `[k][c]` is row `jac.idx[c]` of column `k`; the other rows are
/// zero): `Jᵀ (e, (arm × e)⊥)` for the contact axes `e = t_x, t_y, n` and
/// `Jᵀ (0, −axle)` for the resistance torque. The tests' independent form:
/// the evaluation forms their combinations directly ([`wrench_columns`]).
#[cfg(test)]
fn contact_g_columns(pj: &PendingJac, jac: &kin::BodyJac) -> [[f64; kin::MAX_COLUMNS]; 4] {
    let mut g = [[0.0; kin::MAX_COLUMNS]; 4];
    for (k, e) in pj.dirs.iter().enumerate() {
        jac.transpose_columns(e, &perp_to(&pj.arm.cross(e), &pj.axle), &mut g[k]);
    }
    jac.transpose_columns(&V3::zeros(), &(-pj.axle), &mut g[3]);
    g
}

/// `Jᵀ` of the wrench of the components `w = (Fx, Fy, Fn, Mres)`
/// ([`contact_wrench`]) on the wheel Jacobian's columns (entry `c` is row
/// `jac.idx[c]`, zero past `jac.n`): `Σ_k G_k w_k` of the generalized force
/// columns (`contact_g_columns`) by linearity.
#[inline]
fn wrench_columns(pj: &PendingJac, jac: &kin::BodyJac, w: &[f64; 4]) -> [f64; kin::MAX_COLUMNS] {
    let (force, moment) = contact_wrench(&pj.dirs, &pj.arm, &pj.axle, w);
    let mut out = [0.0; kin::MAX_COLUMNS];
    jac.transpose_columns(&force, &moment, &mut out);
    out
}

/// `(Fx, Fy, Fn, Mres)` of a contact output.
fn wrench(o: &ContactOutput) -> [f64; 4] {
    [
        o.longitudinal_force,
        o.lateral_force,
        o.normal_force,
        o.resistance_torque,
    ]
}

impl Rover {
    /// The contact-law input at `(v_x, v_y, ω, −ḋ) = s` and `depth`.
    fn contact_input(&self, s: &[f64; 4], depth: f64) -> ContactInput {
        ContactInput {
            radius: self.params.geometry.wheel_radius,
            width: self.params.geometry.wheel_width,
            omega: s[2],
            v_x: s[0],
            v_y: s[1],
            support: Support::Penetration { depth, rate: s[3] },
        }
    }

    /// The contact law at `(v_x, v_y, ω, −ḋ) = s` and `depth`; `checked`
    /// verifies finiteness (the main evaluation; a NaN in a finite-difference
    /// probe surfaces as a non-finite state); `settling` drops the
    /// tangential forces.
    ///
    /// `model` is the index of the contact model ([`Rover::model`]); with a
    /// rut reading (ruts on) a model that has memory is given it
    /// ([`Rover::evaluate_model`]), any other model ignores it. With
    /// `partials`, the law's partials for the contact Jacobian are written
    /// there from the same call ([`ContactModel::evaluate_with_partials`]:
    /// the two calls' results bit for bit, cheaper for a law whose partials
    /// compute the answer on the way).
    #[allow(clippy::too_many_arguments)]
    fn eval_contact(
        &self,
        model: usize,
        rut: Option<&RutReading>,
        s: &[f64; 4],
        depth: f64,
        checked: bool,
        settling: bool,
        partials: Option<&mut Option<ContactPartials>>,
    ) -> Result<ContactOutput, RoverError> {
        let ci = self.contact_input(s, depth);
        let law = self.model(model);
        let mut out = if let Some(slot) = partials {
            let memory = rut.map(soil_memory);
            match law.evaluate_with_partials(&ci, memory.as_ref()) {
                Ok((out, p)) => {
                    *slot = Some(p);
                    out
                }
                Err(e) => return Err(RoverError::Contact(e)),
            }
        } else {
            Self::evaluate_model(law, &ci, rut).map_err(RoverError::Contact)?
        };
        if checked {
            out = out.check_finite(law.name()).map_err(RoverError::Contact)?;
        }
        if settling {
            out.longitudinal_force = 0.0;
            out.lateral_force = 0.0;
            out.resistance_torque = 0.0;
        }
        Ok(out)
    }

    /// Whether `cache` has the shape of a kept Jacobian and is younger than
    /// `numerics.jacobian_reuse` steps.
    fn cache_usable(&self, cache: &JacobianCache) -> bool {
        cache.damping.len() == NDOF * NDOF
            && cache.stiffness.len() == NDOF * NDOF
            && cache.normal_force.len() == 12
            && cache.speed.len() == 12
            && cache.age < self.params.numerics.jacobian_reuse
    }

    /// Whether contact `c` (of a usable `cache`) still has the slip speed
    /// scale (within `numerics.jacobian_tolerance`) and, where the cache
    /// kept it, the contact normal (within `numerics.jacobian_angle`) it had
    /// when the Jacobian was formed: what is known before its law is
    /// evaluated.
    fn contact_frame_kept(
        &self,
        cache: &JacobianCache,
        c: usize,
        speed: f64,
        normal: &[f64; 3],
        cos_tol: f64,
    ) -> bool {
        let tol = self.params.numerics.jacobian_tolerance;
        if cache.pattern & (1 << c) == 0
            || (speed - cache.speed[c]).abs() > tol * cache.speed[c].max(1e-3)
        {
            return false;
        }
        if cache.normal.len() == 36 {
            let n0 = &cache.normal[3 * c..3 * c + 3];
            if n0[0] * normal[0] + n0[1] * normal[1] + n0[2] * normal[2] < cos_tol {
                return false;
            }
        }
        true
    }

    /// Whether `cache` may serve one more internal step: it exists, is
    /// younger than `numerics.jacobian_reuse` steps, the same contacts are
    /// active, and no normal force or slip speed scale moved by more than
    /// `numerics.jacobian_tolerance` (relative) since it was formed.
    fn cache_still_valid(
        &self,
        cache: &JacobianCache,
        pattern: u32,
        normal_force: &[f64; 12],
        speed: &[f64; 12],
        normal: &[[f64; 3]; 12],
        cos_tol: f64,
    ) -> bool {
        let nm = &self.params.numerics;
        if !self.cache_usable(cache) || cache.pattern != pattern {
            return false;
        }
        let tol = nm.jacobian_tolerance;
        if (0..12)
            .filter(|c| pattern & (1 << c) != 0)
            .any(|c| !self.contact_frame_kept(cache, c, speed[c], &normal[c], cos_tol))
        {
            return false;
        }
        // speeds below 1 mm/s: the slip laws' regularisation scale
        (0..12).filter(|c| pattern & (1 << c) != 0).all(|c| {
            (normal_force[c] - cache.normal_force[c]).abs() <= tol * cache.normal_force[c].abs()
                && (speed[c] - cache.speed[c]).abs() <= tol * cache.speed[c].max(1e-3)
        })
    }

    /// Adds one contact's `G (∂w/∂s) B` to `damping_t` and `G (∂w/∂d) b_d`
    /// to `stiffness_t` (both transposed, see [`Evaluation`]), `∂w/∂·` from
    /// the law's [`ContactModel::partials`] (analytic for the laws that have
    /// them, else forward differences).
    /// While settling only the normal force acts and only its rate and depth
    /// partials are formed (forward differences, as the tangential forces
    /// are switched off).
    fn contact_jacobian(
        &self,
        pj: &PendingJac,
        made: Option<&ContactPartials>,
        jac: &kin::BodyJac,
        settling: bool,
        damping_t: &mut MatN,
        stiffness_t: &mut MatN,
    ) -> Result<(), RoverError> {
        // B (4×15, s = B u) on the wheel Jacobian's non-zero columns only
        // (distinct, `jac.idx[..n]`): column `c` here is column `idx[c]`
        let idx = &jac.idx[..jac.n];
        let mut b_rows = [[0.0; kin::MAX_COLUMNS]; 4];
        let run = b_rows_into(jac, &pj.dirs, pj.wheel, &mut b_rows);
        let partials = match made {
            // (the evaluation makes none while settling)
            Some(p) => *p,
            None => {
                let ci = self.contact_input(&pj.s_in, pj.depth);
                let law = self.model(pj.model);
                let memory = pj.rut.as_ref().map(soil_memory);
                if settling {
                    let mut d = contact::forward_difference_partials(
                        law,
                        &ci,
                        memory.as_ref(),
                        &pj.out,
                        false,
                    )
                    .map_err(RoverError::Contact)?;
                    // the tangential forces and the torque are off while settling
                    for m in [0, 1, 3] {
                        d.d_slip[m] = [0.0; 4];
                        d.d_depth[m] = 0.0;
                    }
                    d
                } else {
                    law.partials(&ci, memory.as_ref(), &pj.out)
                        .map_err(RoverError::Contact)?
                }
            }
        };
        let (dw_ds, dw_dd) = (&partials.d_slip, &partials.d_depth);
        // G (∂w/∂s) B and G (∂w/∂d) b_d on those columns, added in place
        // into the transposes (entry (r, c) of the Jacobian at r·NDOF + c:
        // a row contiguous), the chassis columns as one run of a row.
        // G's columns are those of the wrench components (`contact_g_columns`),
        // so by linearity column k of G (∂w/∂s) is Jᵀ of the wrench of
        // column k of ∂w/∂s, and G ∂w/∂d Jᵀ of the wrench of ∂w/∂d
        // (`wrench_columns`): five small products instead of G's four
        // columns and the per-column sums over them
        let mut gd = [[0.0; kin::MAX_COLUMNS]; 4];
        for (k, gd_k) in gd.iter_mut().enumerate() {
            let d_k = [dw_ds[0][k], dw_ds[1][k], dw_ds[2][k], dw_ds[3][k]];
            *gd_k = wrench_columns(pj, jac, &d_k);
        }
        let g_dd = wrench_columns(pj, jac, dw_dd);
        // row 2 of B (ω) is the unit row of the wheel's spin column: its
        // term is added there alone
        let spin = I_SPIN + pj.wheel;
        let has_spin = idx.contains(&spin);
        let (damp, stiff) = (damping_t.as_mut_slice(), stiffness_t.as_mut_slice());
        for (c, &ia) in idx.iter().enumerate() {
            let gk = g_dd[c];
            // row ia of G (∂w/∂s) B but the ω term (over all MAX_COLUMNS
            // lanes, zero past n: one vector loop per row of B)
            let mut row = [0.0; kin::MAX_COLUMNS];
            for k in [0, 1, 3] {
                let g = gd[k][c];
                for (v, bc) in row.iter_mut().zip(&b_rows[k]) {
                    *v += g * bc;
                }
            }
            let (d_row, s_row) = (
                &mut damp[ia * NDOF..(ia + 1) * NDOF],
                &mut stiff[ia * NDOF..(ia + 1) * NDOF],
            );
            if run == CHASSIS {
                for k in 0..CHASSIS {
                    d_row[k] += row[k];
                    s_row[k] += gk * b_rows[3][k];
                }
            }
            for ((&ic, v), b3) in idx[run..].iter().zip(&row[run..]).zip(&b_rows[3][run..]) {
                d_row[ic] += v;
                s_row[ic] += gk * b3;
            }
            if has_spin {
                d_row[spin] += gd[2][c];
            }
        }
        Ok(())
    }
}

/// The rover's scratch evaluation if its lock was free, else a fresh one
/// made in `own`.
fn scratch_of<'a>(
    guard: &'a mut Option<std::sync::MutexGuard<'_, Box<Evaluation>>>,
    own: &'a mut Option<Box<Evaluation>>,
) -> &'a mut Box<Evaluation> {
    match guard {
        Some(g) => g,
        None => own.insert(Box::new(Evaluation::empty())),
    }
}

/// Number of body (non-spin) coordinates: chassis, differential, bogies.
const NBODY: usize = I_SPIN;
/// Number of spin coordinates (one per wheel).
const NSPIN: usize = NDOF - NBODY;

/// The iteration matrix `A` factored for [`IterationLu::solve`]: the step
/// and its error estimate solve with the same `A` (crate docs, "Step-size
/// control"), so it is factored once.
///
/// The six spin unknowns are eliminated first: a spin row couples only to
/// its own wheel body's coordinates (its mass-matrix row is the wheel's
/// spin-axis inertia times the wheel Jacobian, and the motor, joint damping
/// and contact derivatives of a wheel's spin touch only that wheel), so the
/// spin–spin block `D` is diagonal and `x_b` solves the 9×9 Schur complement
/// `(A_bb − A_bs D⁻¹ A_sb) x_b = b_b − A_bs D⁻¹ b_s` (LU with partial
/// pivoting), then `x_s = D⁻¹ (b_s − A_sb x_b)` (Golub & Van Loan, *Matrix
/// Computations*, 4th ed., §3.2.10, block LU). If the spin block is not
/// diagonal or a pivot `D_ii` is not a normal number, the full 15×15 LU
/// solves it.
// (the common variant inline: no allocation per step; the rare full LU boxed)
#[allow(clippy::large_enum_variant)]
#[derive(Clone)]
enum IterationLu {
    /// The block elimination: `L = A_bs D⁻¹` (column by column, the
    /// multipliers of the elimination), `A_sb`, `D⁻¹` and the LU of the
    /// Schur complement.
    Block {
        l_bs: SMatrix<f64, NBODY, NSPIN>,
        a_sb: SMatrix<f64, NSPIN, NBODY>,
        d_inv: [f64; NSPIN],
        schur: nalgebra::linalg::LU<f64, nalgebra::Const<NBODY>, nalgebra::Const<NBODY>>,
    },
    /// The full LU (no diagonal spin block).
    Full(Box<nalgebra::linalg::LU<f64, nalgebra::Const<NDOF>, nalgebra::Const<NDOF>>>),
}

impl IterationLu {
    // (inlined into the step's `velocity_change`, where it was measured to
    // save ≈ 600 instructions per step over a call returning 1.6 kB)
    #[inline(always)]
    fn new(a: &MatN) -> Self {
        let mut d_inv = [0.0; NSPIN];
        for i in 0..NSPIN {
            for j in 0..NSPIN {
                if i != j && a[(NBODY + i, NBODY + j)] != 0.0 {
                    return Self::Full(Box::new(a.lu()));
                }
            }
            let d = a[(NBODY + i, NBODY + i)];
            if !d.is_normal() {
                return Self::Full(Box::new(a.lu()));
            }
            d_inv[i] = 1.0 / d;
        }
        let mut s = SMatrix::<f64, NBODY, NBODY>::from_fn(|r, c| a[(r, c)]);
        let mut l_bs = SMatrix::<f64, NBODY, NSPIN>::zeros();
        for (i, di) in d_inv.iter().enumerate() {
            let k = NBODY + i;
            // column k of A_bs times D⁻¹ (a row whose factor is 0 is left
            // alone: subtracting the +0 below is exact, where 0·a might be
            // −0 or NaN), and row k of A_sb; column by column, contiguous
            // (a plain loop: `array::from_fn`'s closure is left to the
            // inliner, which has called it element by element)
            let mut l = [0.0; NBODY];
            for (r, lr) in l.iter_mut().enumerate() {
                *lr = a[(r, k)] * di;
            }
            l_bs.column_mut(i).copy_from_slice(&l);
            for c in 0..NBODY {
                let akc = a[(k, c)];
                for (sr, &lr) in s.column_mut(c).iter_mut().zip(&l) {
                    *sr -= if lr != 0.0 { lr * akc } else { 0.0 };
                }
            }
        }
        Self::Block {
            l_bs,
            a_sb: SMatrix::from_fn(|r, c| a[(NBODY + r, c)]),
            d_inv,
            schur: s.lu(),
        }
    }

    /// `x` with `A x = b`; `None`: `A` is singular.
    fn solve(&self, b: &VecN) -> Option<VecN> {
        let (l_bs, a_sb, d_inv, schur) = match self {
            Self::Full(lu) => return lu.solve(b),
            Self::Block {
                l_bs,
                a_sb,
                d_inv,
                schur,
            } => (l_bs, a_sb, d_inv, schur),
        };
        // the right-hand side of the Schur complement, the same
        // eliminations (in the same order) as its matrix
        let mut rhs = SVector::<f64, NBODY>::from_fn(|r, _| b[r]);
        for i in 0..NSPIN {
            let bk = b[NBODY + i];
            // (a zero multiplier subtracts +0, which leaves every value as
            // skipping it would, −0 included; branch-free, as the matrix's)
            for (rr, &l) in rhs.iter_mut().zip(l_bs.column(i).iter()) {
                *rr -= if l != 0.0 { l * bk } else { 0.0 };
            }
        }
        let xb = schur.solve(&rhs)?;
        let mut x = VecN::zeros();
        for r in 0..NBODY {
            x[r] = xb[r];
        }
        for (i, di) in d_inv.iter().enumerate() {
            let k = NBODY + i;
            let mut v = b[k];
            for c in 0..NBODY {
                v -= a_sb[(i, c)] * xb[c];
            }
            x[k] = v * di;
        }
        Some(x)
    }
}

/// Where a step's iteration matrix `A` came from ([`Rover::velocity_change`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Iteration {
    /// The state's kept `A` ([`KeptIteration`], with its mass matrix).
    Kept,
    /// Formed at this step from the evaluation's mass matrix, for the state
    /// to keep if the step is accepted ([`Rover::keep_iteration`]).
    FormedToKeep,
    /// Formed at this step, not to be kept.
    Formed,
}

/// Whether every joint coordinate of `now` is within `tol` of `then`'s (a
/// NaN is not).
fn joints_within(now: &[f64; 3], then: &[f64; 3], tol: f64) -> bool {
    now.iter().zip(then).all(|(a, b)| (a - b).abs() <= tol)
}

/// Solves `A x = b` for the iteration matrix `A` ([`IterationLu`]).
/// `None`: singular.
#[cfg(test)]
fn solve_iteration(a: &MatN, b: &VecN) -> Option<VecN> {
    IterationLu::new(a).solve(b)
}

/// The pitch of `q`'s roll–pitch–yaw angles, the `.1` of
/// `q.euler_angles()` bit for bit (nalgebra's `Rotation3::euler_angles`:
/// `−asin R₂₀`, `±π/2` at the poles) without the roll and yaw it also
/// computes (two `atan2`, a `cos`, four divisions). The tests' reference
/// (the outputs use [`pitch_of_r20`] directly).
#[cfg(test)]
fn pitch_of(q: &UnitQuaternion<f64>) -> f64 {
    pitch_of_r20(q.to_rotation_matrix()[(2, 0)])
}

/// The pitch from the rotation matrix' `R₂₀` (see [`pitch_of`]).
fn pitch_of_r20(r20: f64) -> f64 {
    if r20.abs() < 1.0 {
        -r20.asin()
    } else if r20 <= -1.0 {
        std::f64::consts::FRAC_PI_2
    } else {
        -std::f64::consts::FRAC_PI_2
    }
}

/// The world pitch of the left and right rockers (rotated by `+δ` and `−δ`
/// about the chassis y axis) of a chassis with rotation matrix `rot`: the
/// pitch (`pitch_of`) of `R R_y(±δ)`, whose `R₂₀` is
/// `R₂₀ cos δ ∓ R₂₂ sin δ` (`R_y(θ)` has `−sin θ` at (2, 0) and `cos θ` at
/// (2, 2)): one `sin_cos` instead of two quaternions and their products.
fn rocker_pitches(rot: &Matrix3<f64>, delta: f64) -> [f64; 2] {
    let (s, c) = delta.sin_cos();
    let (r20, r22) = (rot[(2, 0)], rot[(2, 2)]);
    [
        pitch_of_r20(r20 * c - r22 * s),
        pitch_of_r20(r20 * c + r22 * s),
    ]
}

/// The roll and pitch of `q`'s roll–pitch–yaw angles, those of
/// `q.euler_angles()` bit for bit (the same branches and operations) without
/// the yaw (an `atan2`, two divisions).
fn roll_pitch_of(q: &UnitQuaternion<f64>) -> (f64, f64) {
    let r = q.to_rotation_matrix();
    let r20 = r[(2, 0)];
    let pitch = pitch_of_r20(r20);
    let roll = if r20.abs() < 1.0 {
        let c = pitch.cos();
        (r[(2, 1)] / c).atan2(r[(2, 2)] / c)
    } else if r20 <= -1.0 {
        r[(0, 1)].atan2(r[(0, 2)])
    } else {
        -r[(0, 1)].atan2(-r[(0, 2)])
    };
    (roll, pitch)
}

fn quat(o: &[f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(o[0], o[1], o[2], o[3]))
}

impl Rover {
    /// Builds a rover after validating the parameters.
    pub fn new(
        params: RoverParams,
        contact: Box<dyn ContactModel>,
        terrain: Box<dyn Terrain>,
    ) -> Result<Rover, RoverError> {
        params.validate()?;
        let geo = Geom::new(&params);
        Ok(Rover {
            params,
            contact,
            terrain,
            geo,
            spring_contact: true,
            extra_models: Vec::new(),
            soil_map: None,
            soil_model: Vec::new(),
            wheel_model: [None; 6],
            rut_cell: 0.0,
            eval_cache: Mutex::new(EvalCache::empty()),
            scratch: Scratch(Mutex::new(Box::new(Evaluation::empty()))),
            lu_cache: LuCache(Mutex::new(None)),
        })
    }

    /// A soil per region: `map` gives the soil id at each point of the
    /// ground and `models[k − 1]` is the contact model of id `k ≥ 1`; id 0
    /// keeps the rover's own model. A wheel's model is the one of the soil
    /// id at its contact point (looked up at every evaluation), unless the
    /// wheel has its own ([`Rover::with_wheel_contact`]).
    ///
    /// # Errors
    /// [`RoverError::InvalidParameter`] (`soil_map`) when the map holds an
    /// id without a model.
    pub fn with_soil_map(
        mut self,
        map: Box<dyn SoilIds>,
        models: Vec<Box<dyn ContactModel>>,
    ) -> Result<Rover, RoverError> {
        let max_id = map.max_id();
        if max_id > models.len() {
            return Err(RoverError::InvalidParameter {
                name: "soil_map",
                value: max_id as f64,
                rule: "every soil id of the map needs a contact model (ids 1.. one per model given, id 0 the rover's own)",
            });
        }
        let mut soil_model = vec![0];
        for m in models {
            self.extra_models.push(m);
            soil_model.push(self.extra_models.len());
        }
        self.soil_model = soil_model;
        self.soil_map = Some(map);
        Ok(self)
    }

    /// Wheel `wheel` (order [`WHEEL_NAMES`]) uses `model` wherever it is,
    /// regardless of the soil map (e.g. a contact plugin on one wheel).
    ///
    /// # Errors
    /// [`RoverError::InvalidParameter`] for a wheel index above 5.
    pub fn with_wheel_contact(
        mut self,
        wheel: usize,
        model: Box<dyn ContactModel>,
    ) -> Result<Rover, RoverError> {
        if wheel >= 6 {
            return Err(RoverError::InvalidParameter {
                name: "wheel",
                value: wheel as f64,
                rule: "wheel index 0..=5 (order WHEEL_NAMES)",
            });
        }
        self.extra_models.push(model);
        self.wheel_model[wheel] = Some(self.extra_models.len());
        Ok(self)
    }

    /// Ruts: the ground remembers the largest sinkage each wheel left, on a
    /// grid of cell side `cell` (m, 1 mm .. 1 m; [`crate::ruts`]). The
    /// memory is part of [`RoverState`] (from [`Rover::initial_state`] on),
    /// updated after every accepted internal step, and read at every
    /// contact to give the contact law its [`contact::SoilMemory`].
    ///
    /// # Errors
    /// [`RoverError::InvalidParameter`] (`rut_cell`) outside 1 mm .. 1 m.
    pub fn with_ruts(mut self, cell: f64) -> Result<Rover, RoverError> {
        if !(cell.is_finite() && (1e-3..=1.0).contains(&cell)) {
            return Err(RoverError::InvalidParameter {
                name: "rut_cell",
                value: cell,
                rule: "1e-3 <= rut_cell <= 1 m",
            });
        }
        self.rut_cell = cell;
        Ok(self)
    }

    /// The rut cell side, m (0: no ruts).
    pub fn rut_cell(&self) -> f64 {
        self.rut_cell
    }

    /// Contact model `k`: 0 the rover's own, `k ≥ 1` a soil map's or an
    /// override's.
    fn model(&self, k: usize) -> &dyn ContactModel {
        if k == 0 {
            self.contact.as_ref()
        } else {
            self.extra_models[k - 1].as_ref()
        }
    }

    /// Index of the model of wheel `wheel` touching the ground at `(x, y)`.
    fn model_index(&self, wheel: usize, x: f64, y: f64) -> usize {
        if let Some(k) = self.wheel_model[wheel] {
            return k;
        }
        match &self.soil_map {
            Some(map) => self.soil_model.get(map.id_at(x, y)).copied().unwrap_or(0),
            None => 0,
        }
    }

    /// The contact model wheel `wheel` uses at `(x, y)` (world, m).
    pub fn contact_model_at(&self, wheel: usize, x: f64, y: f64) -> &dyn ContactModel {
        self.model(self.model_index(wheel.min(5), x, y))
    }

    /// The law's answer, with the rut memory when there is one and the law
    /// remembers (`has_memory`), else the memoryless `evaluate`.
    fn evaluate_model(
        law: &dyn ContactModel,
        ci: &ContactInput,
        rut: Option<&RutReading>,
    ) -> Result<ContactOutput, contact::ContactError> {
        match rut {
            Some(r) if law.has_memory() => law.evaluate_with_memory(ci, &soil_memory(r)),
            _ => law.evaluate(ci),
        }
    }

    /// What the rut memory holds around contact `gc` (`v_x` its longitudinal
    /// speed, m/s): at the entry distance `L = max(r sin θe, 2·cell)` ahead
    /// of and behind its point along the heading (`θe = acos(1 − depth/r)`,
    /// the entry angle of the penetrating wheel), and, as the memory
    /// `under` the point, what earlier passes left there: read
    /// [`RUT_UNDER_LEAD`] cells ahead of the point along the direction of
    /// travel (`sign(v_x)`, blended linearly across
    /// `|v_x| <` [`RUT_TRAVEL_BLEND_SPEED`] to the point itself for a wheel
    /// at rest).
    ///
    /// Why not at the point: a rolling wheel's front arc loads the ground
    /// under its lowest point monotonically up to the sinkage it carries
    /// there (virgin loading, Wong's law: nothing to remember from this
    /// pass), but the grid holds the strips pressed at the accepted steps
    /// cell by cell, and the bilinear reading at the point mixes the cell the
    /// wheel has just pressed with the unpressed one ahead: over each cell it
    /// read the wheel's own fresh rut at full depth, then `z → z/2`, then
    /// jumped back to `z` when the next cell was first pressed (a sawtooth of
    /// the cell's length; mean `7/8·z`). Where the sinkage sat below that own
    /// reading the law took Wong's reloading line (nearly rigid: `p_u/k_u` is
    /// microns on sand), so the wheel rode on its own imprint in one half of
    /// each cell and not in the other, and the force jumped at every cell
    /// edge: the step-size control rejected those steps (MER, map + ruts,
    /// `examples/rut_control.rs`: 136 of 3 412 steps). `L ≥ 2 cells` and
    /// the lead keep the wheel's own fresh strip (the cells its lowest-point
    /// line crosses, centres within `½·cell·(|h_x| + |h_y|)` of that line)
    /// out of the bilinear stencils (centres within one cell per axis of the
    /// reading point) for every heading: `2.5 > 1.5·√2`. A wheel at rest
    /// reads its own imprint at the point (Wong's unloading when it lifts).
    /// Our modelling choice, from the continuous picture above.
    fn rut_reading(&self, ruts: &RutMemory, gc: &GroundContact, v_x: f64) -> RutReading {
        let r = self.params.geometry.wheel_radius;
        let cos_e = (1.0 - gc.depth / r).clamp(-1.0, 1.0);
        let l = (r * (1.0 - cos_e * cos_e).sqrt()).max(2.0 * ruts.cell);
        let p = gc.point;
        let h = gc.heading;
        let lead = RUT_UNDER_LEAD * ruts.cell * (v_x / RUT_TRAVEL_BLEND_SPEED).clamp(-1.0, 1.0);
        RutReading {
            under: ruts.depth_at(p.x + lead * h.x, p.y + lead * h.y),
            ahead: ruts.depth_at(p.x + l * h.x, p.y + l * h.y),
            behind: ruts.depth_at(p.x - l * h.x, p.y - l * h.y),
        }
    }

    /// Declares whether the contact law's normal force is the linear
    /// spring–damper `Kw·d + Dw·ḋ` with `contact.stiffness` (the default,
    /// `true`). With `false` (a soil law such as Bekker/Wong–Reece, or a law
    /// of unknown form) the elastic energy output is zero: no stored contact
    /// energy is modelled, and `½·Kw·d²` would not be it.
    #[must_use]
    pub fn with_spring_contact(mut self, spring: bool) -> Rover {
        self.spring_contact = spring;
        self
    }

    /// The parameters.
    pub fn params(&self) -> &RoverParams {
        &self.params
    }

    /// The terrain.
    pub fn terrain(&self) -> &dyn Terrain {
        self.terrain.as_ref()
    }

    /// The contact model.
    pub fn contact_model(&self) -> &dyn ContactModel {
        self.contact.as_ref()
    }

    fn steer6(input: &RoverInput) -> [f64; 6] {
        let mut s = [0.0; 6];
        for (k, &w) in STEERED_WHEELS.iter().enumerate() {
            s[w] = input.steering[k];
        }
        s
    }

    fn check_input(&self, input: &RoverInput) -> Result<(), RoverError> {
        for (i, v) in input.wheel.iter().enumerate() {
            if !v.is_finite() {
                return Err(RoverError::InvalidInput {
                    name: WHEEL_NAMES[i],
                    value: *v,
                    rule: "wheel input must be finite",
                });
            }
        }
        for v in input.steering {
            if !(v.is_finite() && v.abs() <= std::f64::consts::FRAC_PI_2) {
                return Err(RoverError::InvalidInput {
                    name: "steering",
                    value: v,
                    rule: "|steering| <= pi/2 rad",
                });
            }
        }
        Ok(())
    }

    /// Everything at `st` (see [`Evaluation`]), freshly allocated.
    fn evaluate(
        &self,
        st: &RoverState,
        input: &RoverInput,
        jac_req: Jac<'_>,
        settle: Option<&Settle>,
    ) -> Result<Box<Evaluation>, RoverError> {
        let mut ev = Box::new(Evaluation::empty());
        self.evaluate_into(st, input, jac_req, settle, &mut ev)?;
        Ok(ev)
    }

    /// [`Rover::evaluate_into`] for an internal step, taking the
    /// evaluation [`Rover::outputs`] made at this very state and input when
    /// there is one ([`EvalCache`]): the same numbers, evaluated once. The
    /// cached evaluation is handed over (the two boxes swapped, the cache
    /// emptied), not copied: the step leaves this state, and the outputs at
    /// the next one evaluate into the cache afresh.
    fn evaluate_step(
        &self,
        st: &RoverState,
        input: &RoverInput,
        jac_req: Jac<'_>,
        settle: Option<&Settle>,
        ev: &mut Box<Evaluation>,
    ) -> Result<(), RoverError> {
        // (the outputs evaluate with `step_jac_request`, the request of
        // every internal step that is not settling: a hit needs the same)
        if settle.is_none()
            && !matches!(jac_req, Jac::No)
            && let Ok(mut cache) = self.eval_cache.try_lock()
            && cache.holds(st, input)
            && cache.fresh == matches!(jac_req, Jac::Fresh)
        {
            std::mem::swap(ev, &mut cache.ev);
            cache.valid = false;
            return Ok(());
        }
        self.evaluate_into(st, input, jac_req, settle, ev)
    }

    /// The contact-Jacobian request of an internal step from `st` (not
    /// settling), the one the outputs' evaluation makes too so that the
    /// next step can take it ([`EvalCache`]): reuse the state's Jacobian
    /// while [`Rover::cache_still_valid`] allows it (with the step-size
    /// control only while its proposal is at least
    /// `min(numerics.max_step,` [`REUSE_STEP`]`)` and `jacobian_reuse > 1`).
    /// The one place that decides it for `internal_step`, `step_controlled`
    /// and `outputs`.
    fn step_jac_request<'a>(&self, st: &'a RoverState) -> Jac<'a> {
        let nm = &self.params.numerics;
        let reuse = if nm.rtol > 0.0 {
            nm.jacobian_reuse > 1 && st.jacobian.control.next_step >= nm.max_step.min(REUSE_STEP)
        } else {
            true
        };
        if reuse {
            Jac::Reuse(&st.jacobian)
        } else {
            Jac::Fresh
        }
    }

    /// Whether states keep the contact Jacobian for later steps: fixed steps
    /// (`numerics.rtol = 0`) always; the error-controlled step with
    /// `jacobian_reuse > 1` (with 1 it forms a fresh one at every step, and
    /// its states keep none, [`Rover::commit`]).
    fn reuses_jacobian(&self) -> bool {
        self.params.numerics.rtol <= 0.0 || self.params.numerics.jacobian_reuse > 1
    }

    /// Fills `ev` with everything at `st`. The contact Jacobians
    /// (`contact_damping_t`, `stiffness_t`) are written only when `ev.refreshed`
    /// and otherwise keep whatever `ev` held (zero for
    /// [`Evaluation::empty`]).
    ///
    /// Mass matrix: `M = Σ_k J_kᵀ diag(m_k 1, I_k) J_k` (crate docs), with
    /// the block of the six chassis columns, common to every body
    /// (`J_k = [1, −[r_k×]; 0, 1]` there), summed first as the composite
    /// rigid body about the chassis centre: `[Σm 1, −[c×]; [c×], Σ(I_k +
    /// m_k(|r_k|² 1 − r_k r_kᵀ))]`, `c = Σ m_k r_k` (the parallel-axis
    /// theorem; Featherstone, *Rigid Body Dynamics Algorithms*, 2008, §2.13
    /// and the composite-rigid-body algorithm of §6.2). Only the joint
    /// columns of each body (differential, bogie, spin) are then formed
    /// pair by pair.
    fn evaluate_into(
        &self,
        st: &RoverState,
        input: &RoverInput,
        jac_req: Jac<'_>,
        settle: Option<&Settle>,
        ev: &mut Evaluation,
    ) -> Result<(), RoverError> {
        let p = &self.params;
        let u = &st.velocity;
        let steer = Self::steer6(input);
        let cfg = Config {
            delta: st.differential,
            bogie: st.bogie,
            steer,
            u,
        };
        kin::bodies_into(p, &self.geo, &cfg, &mut ev.bodies, &mut ev.wheels);
        let (bodies, wheels) = (&ev.bodies, &ev.wheels);
        let q = quat(&st.orientation);
        let rot = *q.to_rotation_matrix().matrix();
        let rot_t = rot.transpose();
        let pos = V3::new(st.position[0], st.position[1], st.position[2]);
        let g_c = rot_t * V3::new(0.0, 0.0, -p.gravity);

        // the mass matrix is formed when asked for (`Evaluation::mass`)
        ev.mass_formed.set(false);
        let mut f = [0.0; NDOF];
        for b in bodies {
            // gravity minus velocity-product inertial forces
            let force = b.mass * (g_c - b.a0);
            let moment = -(b.inertia * b.alpha0 + b.omega.cross(&(b.inertia * b.omega)));
            b.jac.add_transpose(&force, &moment, &mut f);
        }
        let mut damping = VecN::zeros();
        // joint damping
        let d = &p.damping;
        f[I_DELTA] -= d.differential * u[I_DELTA];
        damping[I_DELTA] -= d.differential;
        for s in 0..2 {
            f[I_BOGIE + s] -= d.bogie * u[I_BOGIE + s];
            damping[I_BOGIE + s] -= d.bogie;
        }
        // motors
        let mut motor = [0.0; 6];
        let mut motor_saturated = [false; 6];
        let tau_max = p.motor.torque_limit;
        for i in 0..6 {
            let w = u[I_SPIN + i];
            f[I_SPIN + i] -= d.wheel * w;
            damping[I_SPIN + i] -= d.wheel;
            if settle.is_some() {
                continue;
            }
            let (tau, dtau_dw) = match p.motor.mode {
                DriveMode::Torque => (input.wheel[i], 0.0),
                DriveMode::Speed => {
                    let e = input.wheel[i] - w;
                    (
                        p.motor.kp * e + p.motor.ki * st.motor_integral[i],
                        -p.motor.kp,
                    )
                }
            };
            if tau.abs() > tau_max {
                motor[i] = tau.signum() * tau_max;
                motor_saturated[i] = true;
            } else {
                motor[i] = tau;
                damping[I_SPIN + i] += dtau_dw;
            }
            f[I_SPIN + i] += motor[i];
        }
        // contacts: forces first (every contact), then, if the Jacobian is to
        // be formed at this state, its finite differences
        let radius = p.geometry.wheel_radius;
        let contacts = &mut ev.contacts;
        *contacts = [[None; 2]; 6];
        let mut pending: [Option<PendingJac>; 12] = [None; 12];
        // the contacts' partials when the answer came with them (written in
        // place: kept out of `PendingJac`, which is moved)
        let mut partials_of: [Option<ContactPartials>; 12] = [None; 12];
        let mut pattern = 0u32;
        let mut normal_force = [0.0; 12];
        let mut speed = [0.0; 12];
        let mut normal_c = [[0.0; 3]; 12];
        let cos_tol = p.numerics.jacobian_angle.cos();
        let mut refreshing = match jac_req {
            Jac::Fresh => true,
            Jac::No => false,
            Jac::Reuse(cache) => !self.cache_usable(cache),
        };
        for (i, wf) in wheels.iter().enumerate() {
            let centre_w = pos + rot * wf.centre;
            let forward_w = rot * wf.forward;
            let (found, n) = find_contacts(
                self.terrain.as_ref(),
                &centre_w,
                &forward_w,
                radius,
                p.geometry.wheel_width,
            );
            let jac = &bodies[wf.body].jac;
            let v_centre = jac.lin_vel(u);
            let omega = u[I_SPIN + i];
            for (slot, gc) in found.iter().take(n).enumerate() {
                let Some(gc) = gc else { continue };
                let n_c = rot_t * gc.normal;
                // rolling direction at this contact: axle × normal (forward
                // on the floor, upward against a wall in front)
                let mut t_x = wf.axle.cross(&n_c);
                let tn = t_x.norm();
                if tn < 1e-9 {
                    // normal along the axle (wheel on its side): no rolling contact
                    continue;
                }
                t_x /= tn;
                let t_y = n_c.cross(&t_x);
                // while settling the tangential forces are off, and the
                // contact sees the wheel at rest tangentially: a slip-
                // dependent normal-stress distribution (Wong–Reece θm)
                // would otherwise switch with the sign of the residual
                // creep speed and the settling would never come to rest
                let s_in = if settle.is_some() {
                    [0.0, 0.0, 0.0, -n_c.dot(&v_centre)]
                } else {
                    [
                        t_x.dot(&v_centre),
                        t_y.dot(&v_centre),
                        omega,
                        -n_c.dot(&v_centre),
                    ]
                };
                let model = self.model_index(i, gc.point.x, gc.point.y);
                let rut = st
                    .ruts
                    .is_on()
                    .then(|| self.rut_reading(&st.ruts, gc, s_in[0]));
                // a fresh Jacobian needs every contact's partials: from the
                // same call as the answer where the law computes them on the way
                let c = 2 * i + slot;
                let speed_c = (radius * omega).abs().max(s_in[0].abs());
                // a reused Jacobian that this contact already invalidates
                // (or an earlier one did): its partials from the same call
                if let Jac::Reuse(cache) = jac_req
                    && !refreshing
                    && !self.contact_frame_kept(cache, c, speed_c, &[n_c.x, n_c.y, n_c.z], cos_tol)
                {
                    refreshing = true;
                }
                let out = self.eval_contact(
                    model,
                    rut.as_ref(),
                    &s_in,
                    gc.depth,
                    true,
                    settle.is_some(),
                    (refreshing && settle.is_none() && self.model(model).shares_partials_work())
                        .then_some(&mut partials_of[c]),
                )?;
                contacts[i][slot] = Some(EvalContact {
                    ground: *gc,
                    out,
                    v_x: s_in[0],
                });
                if out.normal_force <= 0.0 && matches!(jac_req, Jac::No) {
                    continue;
                }
                if out.normal_force > 0.0 {
                    pattern |= 1 << c;
                }
                normal_force[c] = out.normal_force;
                speed[c] = speed_c;
                normal_c[c] = [n_c.x, n_c.y, n_c.z];
                // the contact's wrench on the wheel body at its centre (chassis
                // axes): force F = Fx t_x + Fy t_y + Fn n, moment the force's
                // about the centre without its axle component (about the axle
                // the law's resistance torque acts instead: −Mres along the
                // axle), added as Jᵀ (F, M). The
                // generalized force columns G (15×4) of the four components,
                // which a contact Jacobian needs, are formed only when one is
                // (`contact_jacobian`); f = Σ G_k w_k is this sum by linearity.
                let arm = rot_t * (gc.point - centre_w);
                let axle = wf.axle;
                let (force, moment) = contact_wrench(&[t_x, t_y, n_c], &arm, &axle, &wrench(&out));
                jac.add_transpose(&force, &moment, &mut f);
                if !matches!(jac_req, Jac::No) {
                    pending[c] = Some(PendingJac {
                        wheel: i,
                        body: wf.body,
                        model,
                        rut,
                        s_in,
                        depth: gc.depth,
                        out,
                        arm,
                        axle,
                        dirs: [t_x, t_y, n_c],
                    });
                }
            }
        }
        let refreshed = match jac_req {
            Jac::No => false,
            Jac::Fresh => true,
            Jac::Reuse(cache) => {
                !self.cache_still_valid(cache, pattern, &normal_force, &speed, &normal_c, cos_tol)
            }
        };
        if refreshed {
            ev.contact_damping_t.as_mut_slice().fill(0.0);
            ev.stiffness_t.as_mut_slice().fill(0.0);
            for (pj, partials) in pending.iter().zip(&partials_of) {
                let Some(pj) = pj else { continue };
                self.contact_jacobian(
                    pj,
                    partials.as_ref(),
                    &bodies[pj.body].jac,
                    settle.is_some(),
                    &mut ev.contact_damping_t,
                    &mut ev.stiffness_t,
                )?;
            }
        }
        // settling pin: explicit soft springs on world x, y and yaw; the
        // settling damping (mass-proportional, implicit) damps them
        if let Some(s) = settle {
            let k_lin = p.total_mass() * s.omega * s.omega;
            let f_w = V3::new(
                -k_lin * (pos.x - s.target[0]),
                -k_lin * (pos.y - s.target[1]),
                0.0,
            );
            let izz = ev.mass()[(5, 5)].max(1e-9);
            let (_, _, yaw) = q.euler_angles();
            let dyaw = (yaw - s.yaw + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
                - std::f64::consts::PI;
            let tz = -izz * s.omega * s.omega * dyaw;
            let fc = rot_t * f_w;
            let tc = rot_t * V3::new(0.0, 0.0, tz);
            for k in 0..3 {
                f[k] += fc[k];
                f[3 + k] += tc[k];
            }
        }
        ev.body_mass_centre = std::array::from_fn(|k| (bodies[k].mass, bodies[k].r));
        ev.force = VecN::from_column_slice(&f);
        ev.damping = damping;
        ev.refreshed = refreshed;
        ev.pattern = pattern;
        ev.normal_force = normal_force;
        ev.speed = speed;
        ev.normal = normal_c;
        ev.motor = motor;
        ev.motor_saturated = motor_saturated;
        ev.rotation = rot;
        ev.wheel_centre = std::array::from_fn(|i| wheels[i].centre);
        Ok(())
    }

    /// One fixed internal step `h` of the linearly implicit Euler method (see
    /// crate docs); `ev` is scratch space (its contents on entry do not
    /// matter).
    fn internal_step(
        &self,
        st: &mut RoverState,
        input: &RoverInput,
        h: f64,
        t_new: f64,
        settle: Option<&Settle>,
        ev: &mut Box<Evaluation>,
    ) -> Result<(), RoverError> {
        let req = if settle.is_some() {
            Jac::Fresh
        } else {
            self.step_jac_request(st)
        };
        self.evaluate_step(st, input, req, settle, ev)?;
        let mut a = MatN::zeros();
        let mut next = RoverState::motion_scratch();
        let mut slot = None;
        let (du, lu, formed) = self.advance(
            st, input, h, t_new, settle, ev, &mut a, &mut next, &mut slot,
        )?;
        check_state_finite(&next)?;
        if settle.is_none() {
            self.check_tilt(&next)?;
        }
        if formed == Iteration::FormedToKeep {
            self.keep_iteration(st, &next, input, &a, &lu, h, ev);
        }
        drop(lu);
        self.commit(st, &next, &du, h, settle, ev);
        Ok(())
    }

    /// The candidate motion one linearly implicit Euler step `h` after `st`
    /// (evaluated in `ev`) written into `next` (its time, coordinates,
    /// velocities and motor integrals; its Jacobian cache and rut memory are
    /// left alone: [`Rover::commit`] carries the state's own over), with the
    /// step's `Δu` and factored iteration matrix `A = M − h (D + C) − h² K`.
    /// Nothing is committed; the candidate is not checked for finiteness or
    /// tip-over.
    #[allow(clippy::too_many_arguments)]
    fn advance<'s>(
        &'s self,
        st: &RoverState,
        input: &RoverInput,
        h: f64,
        t_new: f64,
        settle: Option<&Settle>,
        ev: &Evaluation,
        formed: &mut MatN,
        next: &mut RoverState,
        slot: &'s mut Option<IterationLu>,
    ) -> Result<(VecN, LuRef<'s>, Iteration), RoverError> {
        let (du, lu, made) =
            self.velocity_change(st, input, h, settle, ev, ev.refreshed, formed, slot)?;
        let u = VecN::from_column_slice(&st.velocity);
        let u_new = u + du;
        next.take_motion(st);
        next.time = t_new;
        for k in 0..NDOF {
            next.velocity[k] = u_new[k];
        }
        let v_w = ev.rotation * V3::new(u_new[0], u_new[1], u_new[2]);
        for k in 0..3 {
            next.position[k] += h * v_w[k];
        }
        let w = V3::new(u_new[3], u_new[4], u_new[5]);
        let q = quat(&st.orientation) * UnitQuaternion::from_scaled_axis(w * h);
        next.orientation = [q.w, q.i, q.j, q.k];
        next.differential += h * u_new[I_DELTA];
        for s in 0..2 {
            next.bogie[s] += h * u_new[I_BOGIE + s];
        }
        for i in 0..6 {
            next.spin_angle[i] += h * u_new[I_SPIN + i];
            if settle.is_none()
                && self.params.motor.mode == DriveMode::Speed
                && !ev.motor_saturated[i]
            {
                next.motor_integral[i] += h * (input.wheel[i] - u_new[I_SPIN + i]);
            }
        }
        Ok((du, lu, made))
    }

    /// `Δu` of the linearly implicit Euler step `h` from `st` (evaluated in
    /// `ev`) and the factored iteration matrix `A = M − h (D + C) − h² K`,
    /// with the evaluation's fresh contact Jacobian (`fresh`) or the one the
    /// state keeps. With a kept Jacobian the controlled step also takes the
    /// state's kept `A` while it holds ([`Rover::kept_iteration_holds`]);
    /// else `A` is formed in `a` (with the evaluation's mass matrix). The
    /// third value says which, and whether the state should keep a formed
    /// one ([`Rover::keep_iteration`]).
    #[allow(clippy::too_many_arguments)]
    fn velocity_change<'s>(
        &'s self,
        st: &RoverState,
        input: &RoverInput,
        h: f64,
        settle: Option<&Settle>,
        ev: &Evaluation,
        fresh: bool,
        a: &mut MatN,
        slot: &'s mut Option<IterationLu>,
    ) -> Result<(VecN, LuRef<'s>, Iteration), RoverError> {
        let u = VecN::from_column_slice(&st.velocity);
        // the contact Jacobian: fresh (the evaluation's transposes), or the
        // cached one (column-major; `cache_still_valid` checked it to be
        // NDOF × NDOF)
        let (c_damp, c_stiff, transposed): (&[f64], &[f64], bool) = if fresh {
            (
                ev.contact_damping_t.as_slice(),
                ev.stiffness_t.as_slice(),
                true,
            )
        } else {
            (
                &st.jacobian.damping,
                &st.jacobian.stiffness,
                st.jacobian.transposed,
            )
        };
        let h2 = h * h;
        // b = h (f + h K u), (K u)_r summed over the columns in order
        let mut ku = VecN::zeros();
        if transposed {
            // (K row by row in this storage; the 15 sums kept side by side,
            // each still over the columns in order: independent additions
            // instead of one chain per row)
            // (`cache_still_valid` checked the kept one's size; a wrong
            // one is an error, not a panic)
            let Ok(k_rows) = <&[f64; NDOF * NDOF]>::try_from(c_stiff) else {
                return Err(RoverError::NonFinite {
                    time: st.time,
                    what: format!("contact stiffness of {} entries", c_stiff.len()),
                });
            };
            for (c, uc) in u.iter().enumerate() {
                for (r, kr) in ku.iter_mut().enumerate() {
                    *kr += k_rows[r * NDOF + c] * uc;
                }
            }
        } else {
            for (col, uc) in c_stiff.chunks_exact(NDOF).zip(u.iter()) {
                for (kr, kc) in ku.iter_mut().zip(col) {
                    *kr += kc * uc;
                }
            }
        }
        let mut b = (ev.force + ku * h) * h;
        if let Some(s) = settle {
            b -= *ev.mass() * u * (h * s.alpha);
        }
        if self.params.differential == Differential::Locked {
            b[I_DELTA] = -u[I_DELTA];
        }
        let singular = || RoverError::NonFinite {
            time: st.time,
            what: "singular iteration matrix".into(),
        };
        // the kept iteration matrix (controlled steps only, `keeps_iteration`)
        let keep = settle.is_none() && self.keeps_iteration();
        if keep && !fresh && self.kept_iteration_holds(&st.jacobian.iteration, st, input, h, ev) {
            let lu = self.kept_lu(&st.jacobian.iteration.matrix, slot);
            let du = lu.solve(&b).ok_or_else(singular)?;
            return Ok((du, lu, Iteration::Kept));
        }
        let mass = ev.mass();
        // A = M − h (D + C) − h² K, D the diagonal joint and motor damping;
        // from the transposes Aᵀ = M − h Cᵀ − h² Kᵀ (M is symmetric bit for
        // bit: its lower triangle is the mirrored upper one), transposed
        // (as fixed-size arrays, one indexed loop without bounds checks;
        // `cache_still_valid` checked the kept Jacobian's size, a wrong one
        // is an error, not a panic)
        let (Ok(c_damp), Ok(c_stiff)) = (
            <&[f64; NDOF * NDOF]>::try_from(c_damp),
            <&[f64; NDOF * NDOF]>::try_from(c_stiff),
        ) else {
            return Err(RoverError::NonFinite {
                time: st.time,
                what: format!("contact Jacobian of {} entries", c_damp.len()),
            });
        };
        let (m, a_s) = (mass.as_slice(), a.as_mut_slice());
        for k in 0..NDOF * NDOF {
            a_s[k] = m[k] - c_damp[k] * h - c_stiff[k] * h2;
        }
        if transposed {
            a.transpose_mut();
        }
        for r in 0..NDOF {
            let i = r * NDOF + r;
            a[(r, r)] = mass[(r, r)] - (ev.damping[r] + c_damp[i]) * h - c_stiff[i] * h2;
        }
        if let Some(s) = settle {
            *a += *mass * (h * s.alpha);
        }
        if self.params.differential == Differential::Locked {
            // Rockers locked to the chassis: the differential equation (which
            // would carry the unknown locking torque) is replaced by the
            // constraint δ̇⁺ = 0 (b above); the other rows keep their δ
            // column with the now known Δδ̇ (the exact constrained linear
            // solve).
            for k in 0..NDOF {
                a[(I_DELTA, k)] = 0.0;
            }
            a[(I_DELTA, I_DELTA)] = 1.0;
        }
        let lu: &IterationLu = slot.insert(IterationLu::new(a));
        let du = lu.solve(&b).ok_or_else(singular)?;
        let made = if keep {
            Iteration::FormedToKeep
        } else {
            Iteration::Formed
        };
        Ok((du, LuRef::Own(lu), made))
    }

    /// Whether the controlled step keeps its iteration matrix with a kept
    /// contact Jacobian ([`KeptIteration`]): `numerics.rtol > 0`,
    /// `jacobian_reuse > 1` and `iteration_joint_tolerance > 0`.
    fn keeps_iteration(&self) -> bool {
        let nm = &self.params.numerics;
        nm.rtol > 0.0 && self.reuses_jacobian() && nm.iteration_joint_tolerance > 0.0
    }

    /// Whether the kept iteration matrix `kept` is the one a step `h` from
    /// `st` with `input` (evaluated in `ev`, with the same kept contact
    /// Jacobian) would form: the same `D` and steering bit for bit (a motor
    /// that saturates changes `D`), `h` within 1e-12 relative (the steps
    /// over a communication step are equal up to round-off of `t_end − t`),
    /// and the joint coordinates within `numerics.iteration_joint_tolerance`.
    fn kept_iteration_holds(
        &self,
        kept: &KeptIteration,
        st: &RoverState,
        input: &RoverInput,
        h: f64,
        ev: &Evaluation,
    ) -> bool {
        self.kept_configuration_holds(kept, st, input)
            && (h - kept.step).abs() <= 1e-12 * kept.step
            && same_f64_bits(&kept.damping, ev.damping.as_slice())
    }

    /// The conditions of [`Rover::kept_iteration_holds`] known before a
    /// step: a kept `A` (and its `M`), the joint coordinates within
    /// `numerics.iteration_joint_tolerance` and the same steering.
    fn kept_configuration_holds(
        &self,
        kept: &KeptIteration,
        st: &RoverState,
        input: &RoverInput,
    ) -> bool {
        kept.matrix.len() == NDOF * NDOF
            && kept.mass.len() == NDOF * NDOF
            && joints_within(
                &[st.differential, st.bogie[0], st.bogie[1]],
                &kept.joints,
                self.params.numerics.iteration_joint_tolerance,
            )
            && same_f64_bits(&kept.steer, &Self::steer6(input))
    }

    /// The factorization of the kept iteration matrix `a` (column-major):
    /// the rover's cached one if it is of the same matrix bit for bit, else
    /// made (and cached for the next step). A pure cache: the same matrix
    /// gives the same factorization. The cache stays locked while the
    /// reference lives (another thread, or a second call before it is
    /// dropped, factors apart, into `slot`).
    fn kept_lu<'s>(&'s self, a: &[f64], slot: &'s mut Option<IterationLu>) -> LuRef<'s> {
        if let Ok(mut guard) = self.lu_cache.0.try_lock() {
            let hit = matches!(guard.as_ref(), Some((key, _)) if same_f64_bits(key.as_slice(), a));
            if !hit {
                let m = MatN::from_column_slice(a);
                let lu = IterationLu::new(&m);
                *guard = Some((m, lu));
            }
            return LuRef::Cached(guard);
        }
        LuRef::Own(slot.insert(IterationLu::new(&MatN::from_column_slice(a))))
    }

    /// Caches `lu`, the factorization of `a`, for [`Rover::kept_lu`]: the
    /// step that formed a kept iteration matrix hands its factorization
    /// over, so the next step does not factor the same matrix again (a
    /// locked cache is left alone).
    fn cache_lu(&self, a: &MatN, lu: &IterationLu) {
        if let Ok(mut guard) = self.lu_cache.0.try_lock() {
            match guard.as_mut() {
                Some((key, kept)) => {
                    key.copy_from(a);
                    kept.clone_from(lu);
                }
                None => *guard = Some((*a, lu.clone())),
            }
        }
    }

    /// The ground geometry of `ev` (at `st`) the curvature estimate compares
    /// across a step: every contact's world normal and every wheel's world
    /// centre.
    fn step_geometry(st: &RoverState, ev: &Evaluation) -> StepGeometry {
        let pos = V3::new(st.position[0], st.position[1], st.position[2]);
        let mut normal = [[0.0; 3]; 12];
        for (i, pair) in ev.contacts.iter().enumerate() {
            for (slot, c) in pair.iter().enumerate() {
                if let Some(c) = c {
                    let n = c.ground.normal;
                    normal[2 * i + slot] = [n.x, n.y, n.z];
                }
            }
        }
        let centre = std::array::from_fn(|i| {
            let c = pos + ev.rotation * ev.wheel_centre[i];
            [c.x, c.y, c.z]
        });
        (normal, centre)
    }

    /// The curvature defect of the last accepted step, as a share of the
    /// penetration: for every contact active at both ends, `½ θ |Δc_t|`
    /// (θ the angle its ground normal turned, `Δc_t` the wheel centre's
    /// displacement along the ground), the depth the step's linearization
    /// (flat ground along the normal at its start) missed, divided by the
    /// larger of its penetration and the mean penetration. The largest.
    /// `now` is [`Rover::step_geometry`] of `st` and `ev`.
    fn curvature_defect(&self, st: &RoverState, ev: &Evaluation, now: &StepGeometry) -> f64 {
        let ctl = &st.jacobian.control;
        let then = &ctl.step_geometry;
        if then.len() != STEP_GEOMETRY_LEN {
            return 0.0;
        }
        let (normal, centre) = now;
        let mut sum = 0.0;
        let mut n = 0.0;
        for pair in &ev.contacts {
            for c in pair.iter().flatten() {
                sum += c.ground.depth;
                n += 1.0;
            }
        }
        if n == 0.0 {
            return 0.0;
        }
        let mean = sum / n;
        let mut worst: f64 = 0.0;
        for (i, pair) in ev.contacts.iter().enumerate() {
            for (slot, c) in pair.iter().enumerate() {
                let Some(c) = c else { continue };
                let k = 2 * i + slot;
                if ctl.pattern & (1 << k) == 0 {
                    continue;
                }
                let n0 = V3::from_column_slice(&then[3 * k..3 * k + 3]);
                let n1 = V3::from(normal[k]);
                let theta = (n1 - n0).norm();
                let c0 =
                    V3::from_column_slice(&then[STEP_CENTRES + 3 * i..STEP_CENTRES + 3 * i + 3]);
                let dc = V3::from(centre[i]) - c0;
                let dct = (dc - n1 * dc.dot(&n1)).norm();
                let defect = 0.5 * theta * dct;
                worst = worst.max(defect / c.ground.depth.max(mean));
            }
        }
        worst
    }

    /// `TippedOver` if `next` exceeds `limits.max_tilt` in roll or pitch.
    fn check_tilt(&self, next: &RoverState) -> Result<(), RoverError> {
        let (roll, pitch) = roll_pitch_of(&quat(&next.orientation));
        if roll.abs() > self.params.limits.max_tilt || pitch.abs() > self.params.limits.max_tilt {
            return Err(RoverError::TippedOver {
                time: next.time,
                roll,
                pitch,
            });
        }
        Ok(())
    }

    /// Makes the candidate `next` (step `h`, velocity change `du`) the state,
    /// carrying the contact Jacobian and the step control along.
    fn commit(
        &self,
        st: &mut RoverState,
        next: &RoverState,
        du: &VecN,
        h: f64,
        settle: Option<&Settle>,
        ev: &Evaluation,
    ) {
        // the motion is the candidate's; the Jacobian cache and the rut
        // memory are the state's own, carried over and updated here
        st.take_motion(next);
        if settle.is_none() && st.ruts.is_on() {
            self.press_ruts(&mut st.ruts, ev, h);
        }
        let cache = &mut st.jacobian;
        if settle.is_some() {
            *cache = JacobianCache::default();
        } else {
            if ev.refreshed {
                cache.damping.clear();
                cache.stiffness.clear();
                // (a kept one only where a step may reuse it: under the
                // step-size control with jacobian_reuse = 1 none, which
                // spares copying 2·15² numbers per step; fixed steps keep it
                // column-major, the evaluation's transposes transposed back)
                // (the controlled step keeps the transposes as they are,
                // `transposed`: a plain copy)
                let controlled = self.params.numerics.rtol > 0.0;
                if self.reuses_jacobian() {
                    for (to, from) in [
                        (&mut cache.damping, &ev.contact_damping_t),
                        (&mut cache.stiffness, &ev.stiffness_t),
                    ] {
                        if controlled {
                            to.set(from.as_slice());
                        } else {
                            to.set(from.transpose().as_slice());
                        }
                    }
                }
                cache.transposed = controlled;
                cache.normal_force.clear();
                cache.normal_force.extend_from_slice(&ev.normal_force);
                cache.speed.clear();
                cache.speed.extend_from_slice(&ev.speed);
                cache.normal.clear();
                if controlled && self.reuses_jacobian() {
                    cache.normal.extend(ev.normal.iter().flatten());
                }
                cache.pattern = ev.pattern;
                cache.age = 1;
            } else {
                cache.age += 1;
            }
            let ctl = &mut cache.control;
            for (a, d) in ctl.accel.iter_mut().zip(du.iter()) {
                *a = d / h;
            }
            ctl.has_accel = true;
            ctl.pattern = ev.pattern;
            ctl.accepted += 1;
        }
    }

    /// For an accepted step `h` from `st` to `next` with `input` (evaluated
    /// in `ev`) that formed the iteration matrix `a` to keep
    /// ([`Rover::velocity_change`]), before it is committed (which carries
    /// the kept Jacobian over): `a` becomes the state's kept one, with the
    /// joint coordinates, steering, `D` and `h` in it. If the joints moved
    /// by more than `numerics.iteration_joint_tolerance` over this step, the next step
    /// (from `next`) could not reuse it: nothing is kept (copying it would
    /// be wasted), and the kept one of an earlier step is dropped, so that a
    /// kept `A` is always one of the kept contact Jacobian. (A step that
    /// reused the kept one does not come here.)
    #[allow(clippy::too_many_arguments)]
    fn keep_iteration(
        &self,
        st: &mut RoverState,
        next: &RoverState,
        input: &RoverInput,
        a: &MatN,
        lu: &IterationLu,
        h: f64,
        ev: &Evaluation,
    ) {
        let joints = [st.differential, st.bogie[0], st.bogie[1]];
        let kept = &mut st.jacobian.iteration;
        kept.matrix.clear();
        kept.mass.clear();
        // (the same comparison `kept_iteration_holds` makes from `next`)
        if !joints_within(
            &[next.differential, next.bogie[0], next.bogie[1]],
            &joints,
            self.params.numerics.iteration_joint_tolerance,
        ) {
            return;
        }
        kept.matrix.set(a.as_slice());
        kept.mass.set(ev.mass().as_slice());
        self.cache_lu(a, lu);
        kept.joints = joints;
        kept.steer = Self::steer6(input);
        kept.damping.copy_from_slice(ev.damping.as_slice());
        kept.step = h;
    }

    /// The rut update of an accepted step `h` from the contacts of its
    /// evaluation `ev` (the contacts that acted over the step): every wheel
    /// whose deepest contact carries load presses, to the sinkage its law
    /// reports ([`RutMemory::press`]; 0 on rigid ground: no rut), the strips
    /// its width covers across the heading along the way its lowest point
    /// travelled over the step — from the contact point to `v_x·h` further
    /// along the heading, strips at most half a cell apart. The ground the
    /// lowest point swept carried that sinkage; pressing the start point
    /// only would leave the memory under a moving wheel one step behind it,
    /// by more the longer the step (the step-size control's 10 ms: 2.5 mm
    /// at MER's 0.25 m/s).
    fn press_ruts(&self, ruts: &mut RutMemory, ev: &Evaluation, h: f64) {
        let b = self.params.geometry.wheel_width;
        let half_cell = 0.5 * ruts.cell;
        for cs in &ev.contacts {
            let Some(c) = cs[0] else { continue };
            if c.out.normal_force <= 0.0 {
                continue;
            }
            let g = &c.ground;
            let lat = [-g.heading.y, g.heading.x];
            // the strip is centred on the wheel, the point may be off-centre
            let (x, y) = (
                g.point.x - g.lateral * lat[0],
                g.point.y - g.lateral * lat[1],
            );
            let travel = c.v_x * h;
            let travel = if travel.is_finite() { travel } else { 0.0 };
            // (a finite step is far below 1000 half cells; the cap only
            // bounds the loop)
            let n = (travel.abs() / half_cell).ceil().clamp(1.0, 1e3) as usize;
            for k in 0..=n {
                let t = travel * k as f64 / n as f64;
                ruts.press(
                    x + t * g.heading.x,
                    y + t * g.heading.y,
                    lat,
                    b,
                    c.out.sinkage,
                );
            }
        }
    }

    /// The weighted RMS norm (Hairer, Nørsett & Wanner, *Solving ODEs I*,
    /// §II.4, eq. (4.11)) of the local error estimate of the step `du`, `h`
    /// from `st`, with iteration matrix `a` (see the crate docs, "Step-size
    /// control"). The local error of the Euler step is `½ h² u̇'`; `u̇'` is
    /// the divided difference of the accelerations `a_k = Δu / h` of this
    /// step and `a_{k−1}` of the previous one, `(a_k − a_{k−1}) / (½ (h +
    /// h_{k−1}))`, so `e = h / (h + h_{k−1}) · (Δu − h a_{k−1})` (= `½ (Δu −
    /// h a_{k−1})` for equal steps, and still `O(h²)` when `h ≪ h_{k−1}`
    /// after a rejection). It is filtered by `A⁻¹M = (1 − h M⁻¹(C +
    /// hK))⁻¹` so that the stiff contact modes the implicit step damps do
    /// not count (Hairer & Wanner, *Solving ODEs II*, §IV.8, the filtered
    /// estimate `(I − hγJ)⁻¹ err`). `mass_times` is `e ↦ M e` with the `M`
    /// of the step's `A` (its own, or the kept one's, read in place).
    fn error_norm(
        &self,
        st: &RoverState,
        du: &VecN,
        h: f64,
        a: &IterationLu,
        mass_times: impl Fn(&VecN) -> VecN,
    ) -> f64 {
        let nm = &self.params.numerics;
        let ctl = &st.jacobian.control;
        let prev = &ctl.accel;
        let h_prev = if ctl.last_step > 0.0 {
            ctl.last_step
        } else {
            h
        };
        let w = h / (h + h_prev);
        let e = VecN::from_fn(|k, _| w * (du[k] - h * prev[k]));
        let mut me = mass_times(&e);
        if self.params.differential == Differential::Locked {
            me[I_DELTA] = 0.0;
        }
        let Some(ef) = a.solve(&me) else {
            return f64::INFINITY;
        };
        let mut sum = 0.0;
        for k in 0..NDOF {
            let atol = match k {
                0..=2 => nm.atol_linear,
                3..=5 => nm.atol_angular,
                _ if k < I_SPIN => nm.atol_joint,
                _ => nm.atol_spin,
            };
            let u0 = st.velocity[k].abs();
            let u1 = (st.velocity[k] + du[k]).abs();
            let sc = atol + nm.rtol * u0.max(u1);
            let r = ef[k] / sc;
            sum += r * r;
        }
        let n = (sum / NDOF as f64).sqrt();
        if n.is_nan() { f64::INFINITY } else { n }
    }

    /// Advances `state` by the communication step `h` (s) with `input` held
    /// constant. Fixed steps (`numerics.rtol = 0`): `ceil(h / max_step)`
    /// equal internal steps. Error control (`rtol > 0`): steps chosen by the
    /// control (crate docs, "Step-size control"), the last one ending
    /// exactly at `t + h`. On error the state is left at the last internal
    /// step that succeeded.
    pub fn step(
        &self,
        state: &mut RoverState,
        input: &RoverInput,
        h: f64,
    ) -> Result<(), RoverError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(RoverError::InvalidStep { h });
        }
        self.check_input(input)?;
        if self.params.numerics.rtol > 0.0 {
            return self.step_controlled(state, input, h);
        }
        let n = (h / self.params.numerics.max_step - 1e-9).ceil().max(1.0) as usize;
        let dt = h / n as f64;
        let t0 = state.time;
        // (another thread stepping with this rover: a scratch of its own)
        let mut guard = self.scratch.0.try_lock().ok();
        let mut own = None;
        let ev = scratch_of(&mut guard, &mut own);
        for k in 0..n {
            let t_new = if k + 1 == n {
                t0 + h
            } else {
                t0 + dt * (k + 1) as f64
            };
            self.internal_step(state, input, dt, t_new, None, ev)?;
        }
        Ok(())
    }

    /// The error-controlled communication step (see [`Rover::step`]).
    fn step_controlled(
        &self,
        st: &mut RoverState,
        input: &RoverInput,
        hc: f64,
    ) -> Result<(), RoverError> {
        let nm = &self.params.numerics;
        let t_end = st.time + hc;
        let h_max = nm.max_step;
        let h_event = nm.event_step.min(h_max);
        let h_min = nm.min_step.min(h_event);
        let mut guard = self.scratch.0.try_lock().ok();
        let mut own = None;
        let ev = scratch_of(&mut guard, &mut own);
        // the iteration matrix a step formed (kept if it is accepted), and
        // the candidate motion
        let mut iteration = MatN::zeros();
        let mut next = RoverState::motion_scratch();
        let mut lu_slot = None;
        while st.time < t_end {
            let remaining = t_end - st.time;
            // the contact Jacobian: reused while the control runs at
            // max_step and the contact frames hold (`step_jac_request`,
            // `cache_still_valid`; crate docs, "Step-size control")
            self.evaluate_step(st, input, self.step_jac_request(st), None, ev)?;
            let ctl = &st.jacobian.control;
            // first step, or the set of active contacts changed: the previous
            // acceleration belongs to other dynamics; restart at event_step
            let restart = !ctl.has_accel || ctl.pattern != ev.pattern;
            let mut h_want = if ctl.next_step > 0.0 {
                ctl.next_step
            } else {
                h_event
            };
            if restart {
                h_want = h_want.min(h_event);
            }
            // the ground's curvature over the last step (opt-in,
            // `numerics.load_tolerance`; crate docs, "Steps past 10 ms")
            // (this state's geometry, kept for the next step if this one
            // is accepted)
            let load_tol = nm.load_tolerance;
            let geometry = (load_tol > 0.0).then(|| Self::step_geometry(st, ev));
            if let Some(now) = &geometry
                && !restart
                && ctl.last_step > 0.0
            {
                let r = self.curvature_defect(st, ev, now);
                if r > 0.0 {
                    h_want = h_want.min(STEP_SAFETY * ctl.last_step * (load_tol / r).sqrt());
                }
            }
            h_want = h_want.clamp(h_min, h_max);
            let mut rejected = false;
            let mut retried_fresh = false;
            loop {
                // equal steps over what remains of the communication step
                let n = (remaining / h_want - 1e-9).ceil().max(1.0);
                let h = remaining / n;
                let t_new = if n == 1.0 { t_end } else { st.time + h };
                let (du, a, formed) = self.advance(
                    st,
                    input,
                    h,
                    t_new,
                    None,
                    ev,
                    &mut iteration,
                    &mut next,
                    &mut lu_slot,
                )?;
                let err = if check_state_finite(&next).is_err() {
                    f64::INFINITY
                } else if restart {
                    0.0
                } else if ev.refreshed
                    // a refresh after a reused Jacobian: the estimate from
                    // the `Δu` of the Jacobian the previous steps used, whose
                    // accelerations it is compared with (crate docs,
                    // "Step-size control")
                    && st.jacobian.age >= 2
                    && !retried_fresh
                    && st.jacobian.damping.len() == NDOF * NDOF
                {
                    // (the iteration matrix of this estimate is not kept)
                    let mut a_kept = MatN::zeros();
                    let mut slot_kept = None;
                    match self.velocity_change(
                        st,
                        input,
                        h,
                        None,
                        ev,
                        false,
                        &mut a_kept,
                        &mut slot_kept,
                    ) {
                        Ok((du_kept, ..)) => {
                            let mass = ev.mass();
                            self.error_norm(st, &du_kept, h, &a, |e| *mass * e)
                        }
                        Err(_) => f64::INFINITY,
                    }
                } else if formed == Iteration::Kept {
                    // the mass matrix of the kept iteration matrix (the joints
                    // within `iteration_joint_tolerance` of this state's)
                    // (`kept_iteration_holds` checked its size; read in place)
                    let kept = nalgebra::SMatrixView::<f64, NDOF, NDOF>::from_slice_generic(
                        &st.jacobian.iteration.mass,
                        nalgebra::Const,
                        nalgebra::Const,
                    );
                    self.error_norm(st, &du, h, &a, |e| kept * e)
                } else {
                    let mass = ev.mass();
                    self.error_norm(st, &du, h, &a, |e| *mass * e)
                };
                if err <= 1.0 {
                    // (`next` is finite: a non-finite one has err = ∞)
                    self.check_tilt(&next)?;
                    let proposal = if restart {
                        h
                    } else {
                        h * accepted_step_factor(err, h, &st.jacobian.control, rejected)
                    };
                    if formed == Iteration::FormedToKeep {
                        self.keep_iteration(st, &next, input, &iteration, &a, h, ev);
                    }
                    drop(a);
                    self.commit(st, &next, &du, h, None, ev);
                    if let Some((normal, centre)) = geometry {
                        let kept = &mut st.jacobian.control.step_geometry;
                        kept.clear();
                        kept.extend(normal.iter().chain(centre.iter()).flatten());
                    }
                    let ctl = &mut st.jacobian.control;
                    ctl.next_step = proposal.clamp(h_min, h_max);
                    ctl.last_step = h;
                    ctl.last_err = if restart { 0.0 } else { err };
                    ctl.restarts += u64::from(restart);
                    break;
                }
                st.jacobian.control.rejected += 1;
                if !ev.refreshed {
                    // rejected with a reused Jacobian: the same step again
                    // with a fresh one
                    self.evaluate_into(st, input, Jac::Fresh, None, ev)?;
                    retried_fresh = true;
                    continue;
                }
                let h_new = if err.is_finite() {
                    h * (STEP_SAFETY / err.sqrt()).clamp(STEP_FAC_MIN, 1.0)
                } else {
                    h * STEP_FAC_MIN
                };
                if h <= h_min * (1.0 + 1e-9) {
                    check_state_finite(&next)?;
                    return Err(RoverError::StepTooSmall {
                        time: st.time,
                        h: h_new,
                        min_step: h_min,
                    });
                }
                h_want = h_new.max(h_min);
                rejected = true;
            }
        }
        Ok(())
    }
    /// Outputs at `state` with `input` (the motor torques depend on it).
    ///
    /// The evaluation they need is the one the next internal step from
    /// `state` with `input` starts with: it is made as that step would make
    /// it (the contact Jacobian formed if the state's may not serve that
    /// step) and kept for it (a private cache inside the [`Rover`]), so outputs after every
    /// communication step cost no evaluation of their own. Outputs asked
    /// twice at one state are evaluated once.
    pub fn outputs(
        &self,
        state: &RoverState,
        input: &RoverInput,
    ) -> Result<RoverOutputs, RoverError> {
        self.check_input(input)?;
        // (another thread holding the cache: evaluate apart, keep nothing)
        if let Ok(mut guard) = self.eval_cache.try_lock() {
            let cache = &mut *guard;
            if !cache.holds(state, input) {
                cache.valid = false;
                let req = self.step_jac_request(state);
                let fresh = matches!(req, Jac::Fresh);
                let made = self.evaluate_into(state, input, req, None, &mut cache.ev);
                if made.is_ok() {
                    cache.set_key(state, input);
                    cache.fresh = fresh;
                }
            }
            if cache.valid {
                let mass_anyway = self.next_step_forms_mass(state, input, &cache.ev);
                return Ok(self.outputs_of(state, &cache.ev, mass_anyway));
            }
        }
        // the step's evaluation failed (e.g. forming the Jacobian): the
        // outputs alone, or the error that stops them
        let ev = self.evaluate(state, input, Jac::No, None)?;
        Ok(self.outputs_of(state, &ev, false))
    }

    /// Whether the next internal step from `state` with `input`, which
    /// takes the evaluation `ev` made for it, is to form its iteration
    /// matrix, and with it the mass matrix: with a fresh contact Jacobian,
    /// or when the state's kept iteration matrix cannot hold
    /// ([`Rover::kept_configuration_holds`]: none kept, the joints moved
    /// beyond `numerics.iteration_joint_tolerance`, other steering). A guess
    /// that decides only how the outputs' kinetic energy is summed: a step
    /// that needs the mass matrix forms it either way.
    fn next_step_forms_mass(
        &self,
        state: &RoverState,
        input: &RoverInput,
        ev: &Evaluation,
    ) -> bool {
        ev.refreshed
            || !self.keeps_iteration()
            || !self.kept_configuration_holds(&state.jacobian.iteration, state, input)
    }

    /// The outputs at `state` from its evaluation `ev`, the kinetic energy
    /// with the mass matrix if `mass_anyway` (formed if need be) or if `ev`
    /// has it, else from the bodies' velocities.
    fn outputs_of(&self, state: &RoverState, ev: &Evaluation, mass_anyway: bool) -> RoverOutputs {
        let p = &self.params;
        let u = &state.velocity;
        // (`ev.rotation` is the state's quaternion as a matrix: the angles
        // of `quat(..).euler_angles()` bit for bit)
        let (roll, pitch, yaw) =
            nalgebra::Rotation3::from_matrix_unchecked(ev.rotation).euler_angles();
        let v_w = ev.rotation * V3::new(u[0], u[1], u[2]);
        let r = p.geometry.wheel_radius;
        let mut wheels = [WheelOutput::default(); 6];
        let pos = V3::new(state.position[0], state.position[1], state.position[2]);
        for (w, c) in wheels.iter_mut().zip(&ev.wheel_centre) {
            // as `wheel_centres` (same kinematics, same rotation)
            let c = pos + ev.rotation * c;
            w.centre = [c.x, c.y, c.z];
        }
        let mut elastic = 0.0;
        let mut drive_power = 0.0;
        for i in 0..6 {
            let w = u[I_SPIN + i];
            let wo = &mut wheels[i];
            wo.spin_rate = w;
            wo.motor_torque = ev.motor[i];
            drive_power += ev.motor[i] * w;
            if self.spring_contact {
                for c in ev.contacts[i].iter().flatten() {
                    elastic += 0.5 * p.contact.stiffness * c.ground.depth * c.ground.depth;
                }
            }
            // (at the point itself: the law's `under` is read ahead of a
            // moving wheel, `rut_reading`)
            wo.rut_depth = match ev.contacts[i][0] {
                Some(c) => state.ruts.depth_at(c.ground.point.x, c.ground.point.y),
                None => state.ruts.depth_at(wo.centre[0], wo.centre[1]),
            };
            if let Some(c) = ev.contacts[i][0] {
                wo.normal_force = c.out.normal_force;
                wo.longitudinal_force = c.out.longitudinal_force;
                wo.lateral_force = c.out.lateral_force;
                wo.resistance_torque = c.out.resistance_torque;
                wo.sinkage = c.out.sinkage;
                wo.penetration = c.ground.depth;
                wo.in_contact = c.out.normal_force > 0.0;
                let n = c.ground.normal;
                wo.contact_angle = (-n.dot(&c.ground.heading)).atan2(n.z);
                wo.slip_drive_positive = slip_ratio_drive_positive(r * w, c.v_x);
                wo.slip_drive_negative = slip_ratio_drive_negative(r * w, c.v_x);
            }
            if let Some(c) = ev.contacts[i][1] {
                wo.normal_force_secondary = c.out.normal_force;
                wo.resistance_torque += c.out.resistance_torque;
                let n = c.ground.normal;
                wo.contact_angle_secondary = (-n.dot(&c.ground.heading)).atan2(n.z);
                wo.in_contact |= c.out.normal_force > 0.0;
            }
        }
        // ½ uᵀ M u: with the mass matrix when the next step is to form it
        // anyway (`next_step_forms_mass`; the step takes this evaluation,
        // `EvalCache`), else from the bodies' velocities without forming it
        // (equal up to round-off)
        let kinetic = if mass_anyway || ev.mass_formed.get() {
            let uv = VecN::from_column_slice(u);
            0.5 * uv.dot(&(*ev.mass() * uv))
        } else {
            kinetic_energy(&ev.bodies, u)
        };
        let potential: f64 = ev
            .body_mass_centre
            .iter()
            .map(|(m, r)| m * p.gravity * (pos + ev.rotation * r).z)
            .sum();
        RoverOutputs {
            time: state.time,
            position: state.position,
            roll,
            pitch,
            yaw,
            velocity: [v_w.x, v_w.y, v_w.z],
            angular_velocity: [u[3], u[4], u[5]],
            rocker: [state.differential, -state.differential],
            bogie: state.bogie,
            differential: state.differential,
            rocker_pitch_world: rocker_pitches(&ev.rotation, state.differential),
            wheels,
            drive_power,
            kinetic_energy: kinetic,
            potential_energy: potential,
            elastic_energy: elastic,
            total_energy: kinetic + potential + elastic,
        }
    }

    /// World positions of the six wheel centres at `state` (steering as given).
    pub fn wheel_centres(&self, state: &RoverState, input: &RoverInput) -> [[f64; 3]; 6] {
        let u = [0.0; NDOF];
        let cfg = Config {
            delta: state.differential,
            bogie: state.bogie,
            steer: Self::steer6(input),
            u: &u,
        };
        let (_, wheels) = kin::bodies(&self.params, &self.geo, &cfg);
        let rot = quat(&state.orientation).to_rotation_matrix();
        let pos = V3::new(state.position[0], state.position[1], state.position[2]);
        std::array::from_fn(|i| {
            let c = pos + rot * wheels[i].centre;
            [c.x, c.y, c.z]
        })
    }

    /// Places the rover at rest on the terrain at `(x, y)` with heading `yaw`
    /// (rad), in static equilibrium: the static solve of
    /// [`crate::equilibrium`] (chassis height, roll, pitch, differential and
    /// bogie angles such that gravity and the contact normal forces balance,
    /// the tangential contact forces off; `x`, `y`, `yaw` as given). The
    /// result has zero velocities, zero controller integrals and time 0.
    ///
    /// # Errors
    /// [`RoverError::InvalidInput`] for a non-finite position or heading;
    /// [`RoverError::NoEquilibrium`] if the solve finds no equilibrium (see
    /// [`crate::equilibrium`]); contact-model errors.
    ///
    /// With ruts ([`Rover::with_ruts`]) the state carries an empty rut
    /// memory (virgin ground): the wheels' static sinkage is pressed in at
    /// the first step.
    pub fn initial_state(&self, x: f64, y: f64, yaw: f64) -> Result<RoverState, RoverError> {
        let mut state = self.static_equilibrium(x, y, yaw)?.state;
        if self.rut_cell > 0.0 {
            state.ruts = RutMemory::new(self.rut_cell);
        }
        Ok(state)
    }

    /// [`Rover::initial_state`] with the solver's record (residual,
    /// iterations, normal forces).
    ///
    /// # Errors
    /// As [`Rover::initial_state`].
    pub fn static_equilibrium(
        &self,
        x: f64,
        y: f64,
        yaw: f64,
    ) -> Result<crate::equilibrium::Equilibrium, RoverError> {
        check_start(x, y, yaw)?;
        crate::equilibrium::solve(self, x, y, yaw)
    }

    /// The static solve's only access to the dynamics: generalized forces at
    /// `st` at rest (zero velocities) with the tangential contact forces off
    /// and the contact law seeing the wheel at rest, as in
    /// [`Rover::settle_dynamically`] (a zero-stiffness pin, so no pin force).
    pub(crate) fn static_forces(
        &self,
        st: &RoverState,
    ) -> Result<crate::equilibrium::StaticForces, RoverError> {
        let settle = Settle {
            target: [st.position[0], st.position[1]],
            yaw: 0.0,
            alpha: 0.0,
            omega: 0.0,
        };
        let ev = self.evaluate(st, &RoverInput::default(), Jac::No, Some(&settle))?;
        let mut depth = [None; 6];
        let mut normal = [0.0; 6];
        for (i, cs) in ev.contacts.iter().enumerate() {
            for c in cs.iter().flatten() {
                depth[i] = Some(depth[i].map_or(c.ground.depth, |d: f64| d.max(c.ground.depth)));
                normal[i] += c.out.normal_force;
            }
        }
        Ok(crate::equilibrium::StaticForces {
            force: std::array::from_fn(|k| ev.force[k]),
            depth,
            normal,
        })
    }

    /// The former initialization, kept as the reference the static solve is
    /// tested against (`tests/equilibrium.rs`), not used by
    /// [`Rover::initial_state`]: places the rover at rest by simulating.
    ///
    /// Procedure: zero suspension angles and roll/pitch, chassis height such
    /// that the highest ground point under a wheel centre is touched; then the
    /// dynamics run with the tangential contact forces switched off (so no
    /// friction pre-stress is locked in, and the contact model sees zero
    /// tangential velocity and spin, see the crate docs), the chassis held in
    /// `x`, `y`, yaw by a soft pin (2 rad/s, undamped) and mass-proportional
    /// damping (8 1/s), with fixed steps of `numerics.max_step` (at most
    /// 1 ms when the parameter file uses the step-size control), until every
    /// velocity is below 1e-7 (m/s, rad/s), or, after 20 s, below 1e-5 (at
    /// most 30 s of simulated time). The second bound is the noise floor of
    /// a kink of the ground under a wheel: on the split profile's seam the
    /// Tohoku's settling decays to ≈ 1e-6 and wanders there (the closest
    /// point jumps across the kink), so it reached 1e-7 only by chance (at
    /// 24.6 s of the 30, and not at all after a round-off change of the
    /// contact Jacobian in the sixteenth pass of issue 10). The result has
    /// zero velocities, zero controller integrals and time 0.
    pub fn settle_dynamically(&self, x: f64, y: f64, yaw: f64) -> Result<RoverState, RoverError> {
        check_start(x, y, yaw)?;
        let q = UnitQuaternion::from_euler_angles(0.0, 0.0, yaw);
        let mut st = RoverState::at_rest([x, y, 0.0], [q.w, q.i, q.j, q.k], 0.0, [0.0; 2]);
        let input = RoverInput::default();
        let r = self.params.geometry.wheel_radius;
        let mut z = f64::NEG_INFINITY;
        for c in self.wheel_centres(&st, &input) {
            z = z.max(self.terrain.height(c[0], c[1]) + r - c[2]);
        }
        st.position[2] = z;
        let settle = Settle {
            target: [x, y],
            yaw,
            alpha: 8.0,
            omega: 2.0,
        };
        // fixed steps: those of the parameter file, or at most 1 ms when it
        // uses the step-size control (a fixed 10 ms step does not settle the
        // light Tohoku wheels on their stiff contacts)
        let nm = &self.params.numerics;
        let h = if nm.rtol > 0.0 {
            nm.max_step.min(1e-3)
        } else {
            nm.max_step
        };
        let max_steps = (30.0 / h) as usize;
        let min_steps = (0.5 / h) as usize;
        // past 20 s the noise floor of a kinked ground is accepted (doc above)
        let floor_steps = (20.0 / h) as usize;
        let mut ev = Box::new(Evaluation::empty());
        for k in 0..max_steps {
            self.internal_step(&mut st, &input, h, 0.0, Some(&settle), &mut ev)?;
            let vmax = st.velocity.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if k > min_steps && (vmax < 1e-7 || (k >= floor_steps && vmax < 1e-5)) {
                st.velocity = [0.0; NDOF];
                st.time = 0.0;
                return Ok(st);
            }
        }
        Err(RoverError::NoEquilibrium { x, y })
    }
}

/// The start position and heading of [`Rover::initial_state`] must be finite.
fn check_start(x: f64, y: f64, yaw: f64) -> Result<(), RoverError> {
    for (name, v) in [("x", x), ("y", y), ("yaw", yaw)] {
        if !v.is_finite() {
            return Err(RoverError::InvalidInput {
                name,
                value: v,
                rule: "initial position must be finite",
            });
        }
    }
    Ok(())
}

fn check_state_finite(s: &RoverState) -> Result<(), RoverError> {
    let bad = |what: &str| {
        Err(RoverError::NonFinite {
            time: s.time,
            what: what.to_owned(),
        })
    };
    if s.position.iter().any(|v| !v.is_finite()) {
        return bad("chassis position");
    }
    if s.orientation.iter().any(|v| !v.is_finite()) {
        return bad("chassis orientation");
    }
    if !s.differential.is_finite() || s.bogie.iter().any(|v| !v.is_finite()) {
        return bad("suspension angles");
    }
    if s.velocity.iter().any(|v| !v.is_finite()) {
        return bad("velocities");
    }
    if s.spin_angle
        .iter()
        .chain(&s.motor_integral)
        .any(|v| !v.is_finite())
    {
        return bad("wheel spin angles or motor integrals");
    }
    Ok(())
}

/// The proposal of the step-size control at or above which the contact
/// Jacobian may be reused (with `numerics.max_step` if smaller), s: the
/// error does not limit such a step. It is the presets' `max_step`, so for
/// every `max_step ≤ 10 ms` the rule is "the proposal is `max_step`", as
/// before `max_step` could exceed 10 ms (bit for bit). Above (up to
/// [`crate::MAX_CONTROLLED_STEP`]) a proposal capped at `max_step` would
/// rarely be reached where the communication step is shorter than
/// `max_step` (each internal step ends at the call, and a proposal at most
/// doubles the step just taken): a 10 ms call with `max_step` 50 ms formed
/// a fresh Jacobian at every step, +70 % instructions on the flat.
const REUSE_STEP: f64 = 0.01;

/// Safety factor of the step-size control (Hairer, Nørsett & Wanner,
/// *Solving ODEs I*, §II.4, eq. (4.13): `fac = 0.9`).
const STEP_SAFETY: f64 = 0.9;
/// Smallest ratio new / old step (eq. (4.13)'s `facmin`).
const STEP_FAC_MIN: f64 = 0.2;
/// Largest ratio new / old step after an accepted step (eq. (4.13)'s
/// `facmax`; 1 right after a rejection).
const STEP_FAC_MAX: f64 = 2.0;

/// The ratio next / current step after a step `h` accepted with error norm
/// `err` (the estimate is `O(h²)`: exponent 1/2). The standard proposal
/// `0.9 / √err` (Hairer, Nørsett & Wanner I, §II.4, eq. (4.13)), and, when
/// the previous step was accepted with an estimate too, the smaller of it
/// and Gustafsson's predictive controller (Gustafsson 1994, *ACM TOMS*
/// 20(4), 496–517; Hairer & Wanner, *Solving ODEs II*, 2nd ed., §IV.8,
/// "Step size selection", the predictive controller, there with the
/// exponent 1/4 of RADAU5's error, here 1/2):
/// `0.9 · (h / h_{n−1}) · √err_{n−1} / err`, which reads the trend of the
/// error from two steps and so does not grow into the next rejection when
/// the error rises. Bounded to `[0.2, 2]`, and to `[0.2, 1]` right after a
/// rejection (no growth from a step that needed a retry).
fn accepted_step_factor(err: f64, h: f64, prev: &StepControl, rejected: bool) -> f64 {
    let fac_max = if rejected { 1.0 } else { STEP_FAC_MAX };
    if err <= 0.0 {
        return fac_max;
    }
    let mut fac = STEP_SAFETY / err.sqrt();
    if !rejected && prev.last_err > 0.0 && prev.last_step > 0.0 {
        let gus = STEP_SAFETY * (h / prev.last_step) * prev.last_err.sqrt() / err;
        fac = fac.min(gus);
    }
    fac.clamp(STEP_FAC_MIN, fac_max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `pitch_of` and `roll_pitch_of` are the angles of `euler_angles` bit
    /// for bit, poles and their neighbours included.
    #[test]
    fn pitch_of_and_roll_pitch_of_are_the_angles_of_euler_angles() {
        let mut rng = crate::kin::TestRng(0x9e37_79b9_7f4a_7c15);
        let mut qs: Vec<UnitQuaternion<f64>> = (0..20_000)
            .map(|_| {
                UnitQuaternion::from_euler_angles(
                    rng.uniform(-3.2, 3.2),
                    rng.uniform(-1.6, 1.6),
                    rng.uniform(-3.2, 3.2),
                )
            })
            .collect();
        for p in [std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2] {
            for d in [0.0, 1e-9, -1e-9, 1e-16, -1e-16] {
                qs.push(UnitQuaternion::from_euler_angles(0.3, p + d, -0.7));
            }
        }
        for q in &qs {
            let (roll, pitch, _) = q.euler_angles();
            assert_eq!(pitch_of(q).to_bits(), pitch.to_bits(), "{q:?}");
            let (r, p) = roll_pitch_of(q);
            assert_eq!(
                (r.to_bits(), p.to_bits()),
                (roll.to_bits(), pitch.to_bits()),
                "{q:?}"
            );
        }
    }

    /// `rocker_pitches` against the pitch of the composed rotation
    /// `q · R_y(±δ)` (two quaternions, as the outputs formed it before),
    /// over orientations of every roll, pitch and yaw and rocker angles up
    /// to ±0.6 rad: their `sin` (`−R₂₀`) to 1e-15, so the angles to
    /// 1e-15 / cos(pitch) (`asin`'s condition near the poles).
    #[test]
    fn the_rocker_pitches_are_those_of_the_composed_rotations() {
        let mut rng = crate::kin::TestRng(0x2545_f491_4f6c_dd1d);
        for _ in 0..20_000 {
            let q = UnitQuaternion::from_euler_angles(
                rng.uniform(-3.2, 3.2),
                rng.uniform(-1.4, 1.4),
                rng.uniform(-3.2, 3.2),
            );
            let delta = rng.uniform(-0.6, 0.6);
            let got = rocker_pitches(q.to_rotation_matrix().matrix(), delta);
            for (g, sgn) in got.iter().zip([1.0, -1.0]) {
                let composed = q * UnitQuaternion::from_euler_angles(0.0, sgn * delta, 0.0);
                let want = composed.euler_angles().1;
                assert!(
                    (g - want).abs() <= 1e-15 / want.cos(),
                    "{q:?}, δ {delta}: {g} vs {want}"
                );
            }
        }
    }

    /// The step ratio after an accepted step against the closed forms
    /// `0.9/√err` and `0.9 (h/h_prev) √err_prev / err`, the smaller one,
    /// bounded to [0.2, 2] ([0.2, 1] after a rejection).
    #[test]
    fn accepted_step_factor_is_the_smaller_of_the_standard_and_predictive_proposals() {
        let prev = |h: f64, e: f64| StepControl {
            last_step: h,
            last_err: e,
            ..StepControl::default()
        };
        // standard 0.9/0.5 = 1.8 < predictive 0.9·2·√0.5/0.25 = 5.09
        let f = accepted_step_factor(0.25, 2e-3, &prev(1e-3, 0.5), false);
        assert!((f - 1.8).abs() < 1e-12, "{f}");
        // rising error: predictive 0.9·√0.1/0.5 = 0.5692 < standard 1.2728
        let f = accepted_step_factor(0.5, 1e-3, &prev(1e-3, 0.1), false);
        assert!((f - 0.9 * 0.1f64.sqrt() / 0.5).abs() < 1e-12, "{f}");
        // no previous estimate: the standard proposal alone
        let f = accepted_step_factor(0.5, 1e-3, &prev(1e-3, 0.0), false);
        assert!((f - 0.9 / 0.5f64.sqrt()).abs() < 1e-12, "{f}");
        // bounds: growth 2, after a rejection 1, shrink 0.2
        assert_eq!(
            accepted_step_factor(1e-6, 1e-3, &prev(1e-3, 1e-6), false),
            2.0
        );
        assert_eq!(
            accepted_step_factor(1e-6, 1e-3, &prev(1e-3, 1e-6), true),
            1.0
        );
        assert_eq!(accepted_step_factor(0.0, 1e-3, &prev(0.0, 0.0), false), 2.0);
        assert_eq!(
            accepted_step_factor(1.0, 1e-3, &prev(1e-2, 1e-4), false),
            0.2
        );
    }

    /// The MER rover of `models/rover/mer.toml`.
    fn mer(contact: Box<dyn ContactModel>, ground: terrain::Profile) -> Rover {
        let text = include_str!("../../../models/rover/mer.toml");
        let p = RoverParams::from_toml_str(text).unwrap();
        Rover::new(p, contact, Box::new(ground)).unwrap()
    }

    /// Calls `check(uniform, wheel, frame, jacobian)` for every wheel of 200
    /// posed MER rovers (`kin::posed_mer`), drawing from the test's
    /// generator seeded with `seed`; returns how many wheels it checked.
    fn for_posed_wheels(
        seed: u64,
        mut check: impl FnMut(&mut dyn FnMut(f64, f64) -> f64, usize, &kin::WheelFrame, &kin::BodyJac),
    ) -> usize {
        let mut rng = kin::TestRng(seed);
        let mut uniform = |lo: f64, hi: f64| rng.uniform(lo, hi);
        let mut checked = 0;
        for _ in 0..200 {
            let (bodies, wheels) = kin::posed_mer(&mut uniform);
            for (wheel, wf) in wheels.iter().enumerate() {
                check(&mut uniform, wheel, wf, &bodies[wf.body].jac);
                checked += 1;
            }
        }
        checked
    }

    /// The contact axes `(t_x, t_y, n)` of a wheel with axle `axle` at the
    /// unit normal `n` (as the evaluation forms them).
    fn contact_axes(axle: &V3, n: V3) -> [V3; 3] {
        let t_x = axle.cross(&n).normalize();
        [t_x, n.cross(&t_x), n]
    }

    /// A contact's generalized force as `Jᵀ` of its total wrench
    /// (`contact_wrench`, as the evaluation adds it) equals the sum `Σ_k G_k w_k` of the generalized force
    /// columns of its four components (`contact_g_columns`; the contact
    /// Jacobian forms `G ∂w/∂s` and `G ∂w/∂d` the first way too,
    /// `wrench_columns`, so this checks it as well) to round-off, and is zero off the wheel
    /// Jacobian's columns, for every wheel of posed rovers, contact frames
    /// and points of every direction and wrenches of every sign.
    #[test]
    fn the_total_wrench_gives_the_sum_of_the_component_columns() {
        let checked = for_posed_wheels(0xD1B5_4A32_D192_ED03, |uniform, wheel, wf, jac| {
            let n_c = V3::new(uniform(-0.5, 0.5), uniform(-0.5, 0.5), 1.0).normalize();
            let dirs = contact_axes(&wf.axle, n_c);
            let arm = V3::new(
                uniform(-0.1, 0.1),
                uniform(-0.08, 0.08),
                uniform(-0.13, -0.1),
            );
            let w = [
                uniform(-80.0, 80.0),
                uniform(-30.0, 30.0),
                uniform(0.0, 400.0),
                uniform(-5.0, 5.0),
            ];
            // as the evaluation adds it
            let mut total = [0.0; NDOF];
            let (force, moment) = contact_wrench(&dirs, &arm, &wf.axle, &w);
            jac.add_transpose(&force, &moment, &mut total);
            // Σ_k G_k w_k from the columns
            let pj = PendingJac {
                wheel,
                body: wf.body,
                model: 0,
                rut: None,
                s_in: [0.0; 4],
                depth: 0.0,
                out: ContactOutput::on_rigid_ground(w[2], w[0], w[1], 0.125),
                arm,
                axle: wf.axle,
                dirs,
            };
            let g = contact_g_columns(&pj, jac);
            let mut summed = [0.0; NDOF];
            for (c, &ia) in jac.idx[..jac.n].iter().enumerate() {
                summed[ia] = (0..4).map(|k| g[k][c] * w[k]).sum::<f64>();
            }
            let scale = w.iter().map(|x| x.abs()).fold(0.0, f64::max);
            for (r, (a, b)) in total.iter().zip(&summed).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-13 * scale,
                    "wheel {wheel}, row {r}: {a} vs {b}"
                );
                if !jac.idx[..jac.n].contains(&r) {
                    assert_eq!(*a, 0.0, "row {r} off the wheel's columns");
                }
            }
        });
        assert_eq!(checked, 200 * 6);
    }

    /// `b_rows_into` from the chassis columns' structure gives the plain
    /// rows `0 + t·lin_c`, `[idx_c = spin]`, `0 − n·lin_c` bit for bit, for
    /// every body of posed rovers and contact frames of every direction.
    #[test]
    #[allow(clippy::needless_range_loop)]
    fn the_contact_rows_from_the_structure_equal_the_dot_products() {
        let mut structured = 0;
        let checked = for_posed_wheels(0x9E37_79B9_7F4A_7C15, |uniform, wheel, wf, jac| {
            // a contact frame: a tilted normal (exact axes too: zeros)
            let n_c = if structured % 5 == 0 {
                V3::z()
            } else {
                V3::new(uniform(-0.5, 0.5), uniform(-0.5, 0.5), 1.0).normalize()
            };
            let dirs = contact_axes(&wf.axle, n_c);
            let mut rows = [[f64::NAN; kin::MAX_COLUMNS]; 4];
            let run = b_rows_into(jac, &dirs, wheel, &mut rows);
            assert_eq!(run, CHASSIS);
            for c in 0..kin::MAX_COLUMNS {
                let plain = if c < jac.n {
                    [
                        0.0 + dirs[0].dot(&jac.column(c).0),
                        0.0 + dirs[1].dot(&jac.column(c).0),
                        if jac.idx[c] == I_SPIN + wheel {
                            1.0
                        } else {
                            0.0
                        },
                        0.0 - dirs[2].dot(&jac.column(c).0),
                    ]
                } else {
                    [0.0; 4]
                };
                for k in 0..4 {
                    assert_eq!(
                        rows[k][c].to_bits(),
                        plain[k].to_bits(),
                        "row {k}, column {c}"
                    );
                }
            }
            structured += 1;
        });
        assert_eq!((checked, structured), (1200, 1200));
    }

    /// `rover` at rest where the static solve puts it at the origin (on the
    /// tests' 5 cm sinusoid: every wheel loaded), with the velocities
    /// `(index, value)` of `set` and wheel spins `a + b·k`, a speed command,
    /// and its evaluation with a fresh contact Jacobian (checked to have
    /// every wheel in contact).
    fn rolling_on_every_wheel(
        rover: &Rover,
        set: &[(usize, f64)],
        (a, b): (f64, f64),
    ) -> (RoverState, RoverInput, Box<Evaluation>) {
        let mut st = rover.initial_state(0.0, 0.0, 0.0).unwrap();
        for &(i, v) in set {
            st.velocity[i] = v;
        }
        for (k, w) in st.velocity[I_SPIN..].iter_mut().enumerate() {
            *w = a + b * k as f64;
        }
        let input = RoverInput {
            wheel: [2.0, 1.5, 2.5, 1.0, 2.0, 3.0],
            steering: [0.0; 4],
        };
        let ev = rover.evaluate(&st, &input, Jac::Fresh, None).unwrap();
        assert!(
            ev.refreshed && ev.pattern.count_ones() >= 6,
            "{:b} {:?}",
            ev.pattern,
            ev.normal_force
        );
        (st, input, ev)
    }

    /// The contact Jacobian `C = G (∂w/∂s) B` (`contact_damping_t`,
    /// transposed) against central differences of the generalized contact
    /// force in the 15 velocities: the force with the ground minus the same
    /// state's force with the ground 10 m below (the inertial velocity
    /// products and the motors cancel), for a MER rover rolling with slip,
    /// side slip and yaw on Pacejka over a sinusoid (every wheel loaded;
    /// away from the slip law's kinks), to 1e-6 of the largest entry.
    #[test]
    fn the_contact_damping_is_the_velocity_derivative_of_the_contact_force() {
        let pacejka = || {
            Box::new(
                contact_pacejka::Pacejka::new(contact_pacejka::PacejkaParams::default()).unwrap(),
            )
        };
        let ground = mer(pacejka(), terrain::Profile::sinusoid(0.05, 1.0).unwrap());
        let air = mer(pacejka(), terrain::Profile::flat(-10.0).unwrap());
        // (and the differential turning)
        let (st, input, ev) = rolling_on_every_wheel(
            &ground,
            &[(0, 0.05), (1, 0.01), (5, 0.02), (6, 0.002)],
            (0.8, 0.1),
        );
        let contact_force = |u: &[f64; NDOF]| {
            let probe = RoverState {
                velocity: *u,
                ..st.clone()
            };
            let with = ground
                .evaluate(&probe, &input, Jac::No, None)
                .unwrap()
                .force;
            let without = air.evaluate(&probe, &input, Jac::No, None).unwrap().force;
            with - without
        };
        let scale = ev.contact_damping_t.amax();
        assert!(scale > 0.0);
        for j in 0..NDOF {
            let e = 1e-7;
            let (mut up, mut down) = (st.velocity, st.velocity);
            up[j] += e;
            down[j] -= e;
            let column = (contact_force(&up) - contact_force(&down)) / (2.0 * e);
            for r in 0..NDOF {
                let c = ev.contact_damping_t[(j, r)];
                assert!(
                    (c - column[r]).abs() <= 1e-6 * scale,
                    "∂f_{r}/∂u_{j}: Jacobian {c}, central difference {} (largest entry {scale})",
                    column[r]
                );
            }
        }
    }

    /// The block elimination of the spin unknowns against nalgebra's full
    /// 15×15 LU, on the iteration matrix of a moving MER rover on the ground
    /// (fresh contact Jacobian): the spin block is diagonal (so the block
    /// path is the one taken) and both solutions agree to 1e-10.
    #[test]
    fn the_block_solve_of_the_iteration_matrix_matches_the_full_lu() {
        let contact = contact_pacejka::Pacejka::new(contact_pacejka::PacejkaParams::default());
        let rover = mer(
            Box::new(contact.unwrap()),
            terrain::Profile::sinusoid(0.05, 1.0).unwrap(),
        );
        // rolling forward with some slip, a slow yaw
        let (_, _, ev) = rolling_on_every_wheel(&rover, &[(0, 0.05), (5, 0.01)], (0.3, 0.05));
        let h = 2e-3;
        let mass = *ev.mass();
        let a = MatN::from_fn(|r, c| {
            let d = if r == c { ev.damping[r] } else { 0.0 };
            mass[(r, c)] - (d + ev.contact_damping_t[(c, r)]) * h - ev.stiffness_t[(c, r)] * h * h
        });
        for i in NBODY..NDOF {
            assert!(a[(i, i)] > 0.0);
            for j in NBODY..NDOF {
                assert!(i == j || a[(i, j)] == 0.0, "A[{i},{j}] = {}", a[(i, j)]);
            }
            // and the spin rows do couple to the body coordinates
            assert!((0..NBODY).any(|c| a[(i, c)] != 0.0));
        }
        let b = VecN::from_fn(|r, _| (r as f64 * 0.7).sin() * 10.0);
        let block = solve_iteration(&a, &b).unwrap();
        let full = a.lu().solve(&b).unwrap();
        let err = (block - full).amax();
        assert!(
            err <= 1e-10 * full.amax(),
            "max |Δx| = {err:e} of {}",
            full.amax()
        );
    }

    /// `curvature_defect`'s estimate `½ θ |Δc_t|` against the penetration a
    /// step's linearization misses, from the ground itself: MER on the
    /// 2 cm / 1 m sinusoid, pressed 5 mm into it (every contact stays
    /// active) and moved by `Δx` along x, the travel of 20 / 50 / 100 ms
    /// steps at 0.25 m/s. Per contact the exact miss is its depth at the
    /// moved state minus the first-order prediction from the start,
    /// `d₀ − n₀·Δc` (the ground plane at the start's contact point): the
    /// worst share of the penetration agrees with the estimate to 3 %
    /// (measured 0.2–1.1 %), and both grow as `Δx²`.
    #[test]
    fn the_curvature_defect_is_the_penetration_the_linearization_misses() {
        let contact = contact_pacejka::Pacejka::new(contact_pacejka::PacejkaParams::default());
        let rover = mer(
            Box::new(contact.unwrap()),
            terrain::Profile::sinusoid(0.02, 1.0).unwrap(),
        );
        let input = RoverInput::default();
        let mut st0 = rover.initial_state(0.3, 0.0, 0.0).unwrap();
        st0.position[2] -= 0.005;
        let ev0 = rover.evaluate(&st0, &input, Jac::No, None).unwrap();
        assert_eq!(ev0.pattern.count_ones(), 6, "{:b}", ev0.pattern);
        let (normal0, centre0) = Rover::step_geometry(&st0, &ev0);
        let mut ratios = vec![];
        for dx in [0.005, 0.0125, 0.025] {
            let mut st1 = st0.clone();
            st1.position[0] += dx;
            let ev1 = rover.evaluate(&st1, &input, Jac::No, None).unwrap();
            assert_eq!(ev1.pattern, ev0.pattern);
            let (_, centre1) = Rover::step_geometry(&st1, &ev1);
            let depths: Vec<f64> = ev1
                .contacts
                .iter()
                .flatten()
                .flatten()
                .map(|c| c.ground.depth)
                .collect();
            let mean = depths.iter().sum::<f64>() / depths.len() as f64;
            let mut exact: f64 = 0.0;
            for (i, pair) in ev1.contacts.iter().enumerate() {
                let (Some(c1), Some(c0)) = (&pair[0], &ev0.contacts[i][0]) else {
                    panic!("wheel {i} lost its contact");
                };
                let n0 = V3::from(normal0[2 * i]);
                let dc = V3::from(centre1[i]) - V3::from(centre0[i]);
                let predicted = c0.ground.depth - n0.dot(&dc);
                exact = exact.max((c1.ground.depth - predicted).abs() / c1.ground.depth.max(mean));
            }
            let ctl = &mut st1.jacobian.control;
            ctl.step_geometry = normal0
                .iter()
                .chain(centre0.iter())
                .flatten()
                .copied()
                .collect();
            ctl.pattern = ev0.pattern;
            let now = Rover::step_geometry(&st1, &ev1);
            let estimate = rover.curvature_defect(&st1, &ev1, &now);
            println!("dx {dx}: exact {exact:.4e}, estimate {estimate:.4e}");
            assert!(
                exact > 1e-4,
                "dx {dx}: the ground is curved under the wheels: {exact}"
            );
            assert!(
                (estimate - exact).abs() <= 0.03 * exact,
                "dx {dx}: estimate {estimate:e}, exact {exact:e}"
            );
            ratios.push(estimate);
        }
        // ∝ Δx²: 2.5² and 5² times the first
        assert!(
            (ratios[1] / ratios[0] / 6.25 - 1.0).abs() < 0.1,
            "{ratios:?}"
        );
        assert!(
            (ratios[2] / ratios[0] / 25.0 - 1.0).abs() < 0.1,
            "{ratios:?}"
        );
    }

    /// The composite-body assembly of `M` against the definition
    /// `Σ_k J_kᵀ diag(m_k 1, I_k) J_k` summed densely over every body's full
    /// Jacobian, in a pose with every joint deflected and the wheels steered.
    #[test]
    fn the_mass_matrix_is_the_sum_of_the_body_jacobian_products() {
        let contact = contact_coulomb::Coulomb::new(contact_coulomb::CoulombParams::default());
        let rover = mer(
            Box::new(contact.unwrap()),
            terrain::Profile::flat(-10.0).unwrap(),
        );
        let p = rover.params().clone();
        let input = RoverInput {
            wheel: [0.0; 6],
            steering: [0.3, -0.2, 0.1, 0.4],
        };
        let q = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.7);
        let st = RoverState {
            velocity: std::array::from_fn(|k| 0.1 * k as f64 - 0.5),
            ..RoverState::at_rest([0.0, 0.0, 1.0], [q.w, q.i, q.j, q.k], 0.15, [-0.3, 0.25])
        };
        let ev = rover.evaluate(&st, &input, Jac::No, None).unwrap();
        let cfg = Config {
            delta: st.differential,
            bogie: st.bogie,
            steer: Rover::steer6(&input),
            u: &st.velocity,
        };
        let (bodies, _) = kin::bodies(&p, &Geom::new(&p), &cfg);
        let mut dense = MatN::zeros();
        for b in &bodies {
            let mut jl = SMatrix::<f64, 3, NDOF>::zeros();
            let mut ja = SMatrix::<f64, 3, NDOF>::zeros();
            for k in 0..b.jac.n {
                let (lin, ang) = b.jac.column(k);
                for r in 0..3 {
                    jl[(r, b.jac.idx[k])] += lin[r];
                    ja[(r, b.jac.idx[k])] += ang[r];
                }
            }
            dense += jl.transpose() * jl * b.mass + ja.transpose() * b.inertia * ja;
        }
        let scale = dense.amax();
        let mass = *ev.mass();
        let err = (mass - dense).amax();
        assert!(err <= 1e-12 * scale, "max |ΔM| = {err:e} of {scale}");
        assert!(mass[(0, 0)] > 0.0 && (mass - mass.transpose()).amax() == 0.0);
        // the kinetic energy from the bodies' velocities (the outputs' when
        // the mass matrix is not formed) is ½ uᵀ M u of the dense M
        let u = VecN::from_column_slice(&st.velocity);
        let dense_ke = 0.5 * u.dot(&(dense * u));
        let ke = kinetic_energy(&ev.bodies, &st.velocity);
        assert!(
            dense_ke > 1.0,
            "{dense_ke} J: the test moves every coordinate"
        );
        assert!(
            (ke - dense_ke).abs() <= 1e-13 * dense_ke,
            "{ke} vs {dense_ke} J"
        );
    }

    /// A controlled step that reuses its kept iteration matrix weights its
    /// error estimate with the mass matrix kept with it: that matrix is the
    /// one of the kept joint angles and steering, bit for bit (a state at
    /// rest there, evaluated afresh), and the run reuses it on most of its
    /// steps on flat ground (so that the kept matrix is what those steps
    /// read; the run with the mass matrix formed at every step is
    /// bit-identical, `examples/rtf.rs` with `RTF_EXACT=1`).
    #[test]
    fn the_kept_mass_matrix_is_that_of_the_kept_joint_angles() {
        let contact = contact_pacejka::Pacejka::new(contact_pacejka::PacejkaParams::default());
        let rover = mer(
            Box::new(contact.unwrap()),
            terrain::Profile::flat(0.0).unwrap(),
        );
        let mut st = rover.initial_state(0.0, 0.0, 0.0).unwrap();
        let input = RoverInput {
            wheel: [1.0; 6],
            steering: [0.0; 4],
        };
        let (mut kept_steps, mut checked) = (0, 0);
        for _ in 0..300 {
            let before = st.jacobian.iteration.matrix.clone();
            rover.step(&mut st, &input, 0.01).unwrap();
            let kept = &st.jacobian.iteration;
            if kept.matrix.is_empty() {
                continue;
            }
            kept_steps += usize::from(kept.matrix.same_bits(&before));
            assert_eq!(kept.mass.len(), NDOF * NDOF);
            let [delta, bl, br] = kept.joints;
            let at = RoverState::at_rest(st.position, st.orientation, delta, [bl, br]);
            let steer = RoverInput {
                wheel: [0.0; 6],
                steering: [kept.steer[0], kept.steer[2], kept.steer[3], kept.steer[5]],
            };
            assert_eq!(Rover::steer6(&steer), kept.steer);
            let ev = rover.evaluate(&at, &steer, Jac::No, None).unwrap();
            assert!(
                same_f64_bits(ev.mass().as_slice(), &kept.mass),
                "step {checked}"
            );
            checked += 1;
        }
        assert!(
            checked > 200 && kept_steps > 150,
            "{checked} states kept A, {kept_steps} steps reused it"
        );
    }
}

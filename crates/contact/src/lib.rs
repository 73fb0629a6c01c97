//! The contact interface between a vehicle and the ground.
//!
//! A vehicle model (wheel rig, rover, tracked vehicle) describes what one wheel
//! is doing relative to the ground — [`ContactInput`] — and a contact model
//! answers with the forces the ground exerts on that wheel — [`ContactOutput`].
//! Contact models live in their own crates (`contact-coulomb`,
//! `contact-pacejka`, `contact-yoshida`, `contact-bekker`, plugins) and implement
//! [`ContactModel`]; vehicles hold a `Box<dyn ContactModel>` and never know
//! which one they drive on.
//!
//! # Frames and signs (SI units throughout)
//! The *contact frame* sits at the contact point: `x` forward along the ground
//! tangent in the wheel's heading plane, `z` along the ground normal pointing
//! out of the ground, `y = z × x` (to the left).
//! * `v_x`, `v_y` — velocity of the wheel centre in that frame, m/s.
//! * `omega` — wheel spin rate, rad/s, positive when the wheel rolls forward
//!   (circumferential speed `r·omega` along `+x`).
//! * Forces are those the ground exerts **on the wheel**: `normal_force ≥ 0`
//!   along `+z`, `longitudinal_force` along `+x` (positive = traction, the
//!   drawbar pull of a test rig), `lateral_force` along `+y`.
//! * `resistance_torque` is the moment of the contact stresses about the axle,
//!   positive when it opposes a positive `omega`; in steady state it equals the
//!   driving torque the motor must supply.
//!
//! # Slip
//! The two seeds define the longitudinal slip ratio with opposite signs; both
//! are provided here, once: [`slip_ratio_drive_positive`] (seed 000, Sapienza:
//! positive when accelerating) and [`slip_ratio_drive_negative`] (seed 004,
//! Yoshida et al. eq. 1: negative when accelerating).
#![forbid(unsafe_code)]

use serde::{Deserialize, Serialize};

mod partials;
pub mod quadrature;
mod slip;
mod soil;

pub use partials::{ContactPartials, forward_difference_partials};
pub use slip::{
    SLIP_VELOCITY_FLOOR, slip_angle, slip_ratio_drive_negative, slip_ratio_drive_positive,
};
pub use soil::{Soil, SoilError};

/// How the wheel is held against the ground.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Support {
    /// The vehicle dynamics give the geometric penetration of the rigid wheel
    /// profile into the undeformed ground (m, ≥ 0 means touching) and its rate
    /// (m/s, positive when the wheel moves into the ground). The contact model
    /// computes the normal force from it (compliance or soil pressure).
    Penetration {
        /// Penetration depth, m (negative: the wheel is above the ground).
        depth: f64,
        /// Penetration rate, m/s (positive: moving into the ground).
        rate: f64,
    },
    /// A test rig imposes the vertical load, N (≥ 0). The contact model finds
    /// the sinkage at which the ground carries it (zero on rigid ground).
    Load(f64),
}

/// What one wheel is doing relative to the ground, in the contact frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactInput {
    /// Wheel radius, m (> 0).
    pub radius: f64,
    /// Wheel width, m (> 0).
    pub width: f64,
    /// Wheel spin rate, rad/s, positive rolling forward.
    pub omega: f64,
    /// Longitudinal velocity of the wheel centre, m/s.
    pub v_x: f64,
    /// Lateral velocity of the wheel centre, m/s.
    pub v_y: f64,
    /// Penetration (vehicle dynamics) or imposed load (test rig).
    pub support: Support,
}

/// The forces and geometry of one wheel's contact. All values SI.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ContactOutput {
    /// Normal force on the wheel, N, never negative.
    pub normal_force: f64,
    /// Longitudinal force on the wheel, N (positive = traction / drawbar pull).
    pub longitudinal_force: f64,
    /// Lateral force on the wheel, N (along contact-frame `+y`).
    pub lateral_force: f64,
    /// Moment of the contact stresses about the axle, N·m, positive opposing
    /// a positive spin rate.
    pub resistance_torque: f64,
    /// Sinkage of the wheel below the undeformed surface, m (0 on rigid ground).
    pub sinkage: f64,
    /// Entry (front) contact angle from the vertical, rad (0 on rigid ground).
    pub entry_angle: f64,
    /// Exit (rear) contact angle from the vertical, rad (0 on rigid ground).
    pub exit_angle: f64,
}

impl ContactOutput {
    /// No contact: every force zero.
    pub const NONE: ContactOutput = ContactOutput {
        normal_force: 0.0,
        longitudinal_force: 0.0,
        lateral_force: 0.0,
        resistance_torque: 0.0,
        sinkage: 0.0,
        entry_angle: 0.0,
        exit_angle: 0.0,
    };

    /// The answer of a rigid-ground law: forces at the contact point, the
    /// tangential force's moment about the axle (lever arm = radius) as the
    /// resistance torque, no sinkage and no contact arc.
    pub fn on_rigid_ground(
        normal_force: f64,
        longitudinal_force: f64,
        lateral_force: f64,
        radius: f64,
    ) -> Self {
        ContactOutput {
            normal_force,
            longitudinal_force,
            lateral_force,
            resistance_torque: longitudinal_force * radius,
            ..ContactOutput::NONE
        }
    }

    /// The bit patterns of every field (`f64::to_bits`, in declaration
    /// order): what "the same answer bit for bit" compares (`-0 ≠ 0`).
    pub fn to_bits(&self) -> [u64; 7] {
        [
            self.normal_force,
            self.longitudinal_force,
            self.lateral_force,
            self.resistance_torque,
            self.sinkage,
            self.entry_angle,
            self.exit_angle,
        ]
        .map(f64::to_bits)
    }

    /// `Ok(self)` when every field is finite, otherwise an error naming the
    /// first non-finite field. Vehicles call it on every answer of a model
    /// they do not control (plugins), models call it before returning.
    #[inline]
    pub fn check_finite(self, model: &str) -> Result<Self, ContactError> {
        // the common case without a branch per field (`0·x` is ±0 for a
        // finite `x`, NaN otherwise); the loop below names the culprit
        let zero = 0.0 * self.normal_force
            + 0.0 * self.longitudinal_force
            + 0.0 * self.lateral_force
            + 0.0 * self.resistance_torque
            + (0.0 * self.sinkage + 0.0 * self.entry_angle + 0.0 * self.exit_angle);
        if zero == 0.0 {
            return Ok(self);
        }
        let fields = [
            ("normal_force", self.normal_force),
            ("longitudinal_force", self.longitudinal_force),
            ("lateral_force", self.lateral_force),
            ("resistance_torque", self.resistance_torque),
            ("sinkage", self.sinkage),
            ("entry_angle", self.entry_angle),
            ("exit_angle", self.exit_angle),
        ];
        for (name, value) in fields {
            if !value.is_finite() {
                return Err(ContactError::NonFinite {
                    model: model.to_owned(),
                    quantity: name,
                    value,
                });
            }
        }
        Ok(self)
    }
}

/// Why a contact evaluation failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContactError {
    /// A model produced a NaN or infinite value.
    #[error("contact model '{model}' returned a non-finite {quantity} ({value})")]
    NonFinite {
        /// Model name.
        model: String,
        /// Name of the offending output.
        quantity: &'static str,
        /// The value it returned.
        value: f64,
    },
    /// The input itself is unusable (non-finite, non-positive radius, …).
    #[error("invalid contact input: {name} = {value} ({rule})")]
    InvalidInput {
        /// Input name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The rule it broke.
        rule: &'static str,
    },
    /// No sinkage carries the imposed load (the wheel would sink past its axle).
    #[error(
        "no static equilibrium: the soil cannot carry a load of {load} N on this wheel ({detail})"
    )]
    NoEquilibrium {
        /// Imposed load, N.
        load: f64,
        /// What went wrong.
        detail: String,
    },
    /// A third-party model reported a failure.
    #[error("contact plugin '{model}' failed: {message}")]
    Plugin {
        /// Plugin name.
        model: String,
        /// Its message.
        message: String,
    },
}

/// What the ground under one contact remembers of the loads it has carried
/// (plastic memory: a rut). Depths in m, measured down from the
/// **undeformed** surface, ≥ 0; `0` is virgin soil. All zero
/// ([`SoilMemory::VIRGIN`]) is the memoryless law, bit for bit.
///
/// A vehicle that keeps a rut record stores, per patch of ground, the
/// largest sinkage a wheel's **lowest point** reached over it (the rut
/// floor) and fills one `SoilMemory` per wheel and evaluation from it:
/// * `under` — the record under the wheel's lowest point. It includes this
///   wheel's own earlier sinkage there, which is what makes unloading plastic
///   (a wheel that lifts and comes back reloads its own imprint).
/// * `ahead` / `behind` — the record of the ground the front (contact-frame
///   `+x`) / rear half of the arc runs into: sample it clear of the patch
///   under the lowest point, e.g. at `x = ±max(½·r·sin θf, one rut cell)`
///   along the heading (`θf` the entry angle of the last evaluation), so that
///   a wheel in virgin soil does not read the rut it is writing as a rut in
///   front of it.
///
/// The law reads, on the leading side of the arc, the memory of the ground at
/// angle `θ` as `max(lead, under − r(1 − cos θ))` (`lead` = `ahead`, or
/// `behind` when the rear edge leads): the floor of an earlier rut, or the
/// wheel's own imprint. How the ground responds to reloading (rebound,
/// reloading stiffness) is the contact law's business (Bekker/Wong–Reece:
/// Wong's repetitive-loading law, `contact-bekker`), not the vehicle's.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SoilMemory {
    /// Largest sinkage the ground under the wheel's lowest point has carried,
    /// m from the undeformed surface (≥ 0, 0 = virgin).
    pub under: f64,
    /// Largest sinkage (rut floor) of the ground ahead of the lowest point
    /// (contact frame `+x`), m from the undeformed surface (≥ 0, 0 = virgin).
    pub ahead: f64,
    /// Largest sinkage (rut floor) of the ground behind the lowest point
    /// (contact frame `−x`), m from the undeformed surface (≥ 0, 0 = virgin).
    pub behind: f64,
}

impl SoilMemory {
    /// Virgin soil on both sides: no memory.
    pub const VIRGIN: SoilMemory = SoilMemory {
        under: 0.0,
        ahead: 0.0,
        behind: 0.0,
    };

    /// The same remembered sinkage `z` (m) everywhere: a wheel in a rut of
    /// uniform depth `z`, e.g. the single-wheel rig's pass n in the rut of
    /// the pass before.
    pub const fn uniform(z: f64) -> SoilMemory {
        SoilMemory {
            under: z,
            ahead: z,
            behind: z,
        }
    }

    /// The largest sinkage the ground under the contact has carried, m.
    pub fn max_sinkage(&self) -> f64 {
        self.under.max(self.ahead).max(self.behind)
    }

    /// `true` when nothing is remembered (`under = ahead = behind = 0`).
    pub fn is_virgin(&self) -> bool {
        self.under == 0.0 && self.ahead == 0.0 && self.behind == 0.0
    }

    /// Checks both depths are finite and ≥ 0 (the error names the side).
    pub fn validate(&self) -> Result<(), ContactError> {
        for (name, value) in [
            ("soil memory under", self.under),
            ("soil memory ahead", self.ahead),
            ("soil memory behind", self.behind),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ContactError::InvalidInput {
                    name,
                    value,
                    rule: "must be finite and >= 0 m (depth below the undeformed surface)",
                });
            }
        }
        Ok(())
    }
}

/// A tire–soil (or tire–road) contact law.
///
/// Implementations are immutable once built (all configuration — friction
/// coefficients, soil — is fixed at construction), so one instance can serve
/// every wheel of a vehicle and may be shared between threads.
pub trait ContactModel: Send + Sync + std::fmt::Debug {
    /// Short identifier, used in log and error messages.
    fn name(&self) -> &str;

    /// Forces on one wheel. Must return finite values or an error, never panic.
    fn evaluate(&self, input: &ContactInput) -> Result<ContactOutput, ContactError>;

    /// Forces on one wheel on ground that remembers earlier loads
    /// ([`SoilMemory`]: a rut). The sinkage in [`ContactInput::support`]
    /// and [`ContactOutput::sinkage`] stays measured from the undeformed
    /// surface. The default ignores the memory and calls
    /// [`ContactModel::evaluate`] (rigid-ground laws, plugins: their C ABI
    /// carries no memory); laws with a reloading response override it and
    /// return `true` from [`ContactModel::has_memory`].
    fn evaluate_with_memory(
        &self,
        input: &ContactInput,
        memory: &SoilMemory,
    ) -> Result<ContactOutput, ContactError> {
        let _ = memory;
        self.evaluate(input)
    }

    /// `true` when [`ContactModel::evaluate_with_memory`] reads the memory
    /// (so a vehicle need keep a rut record only for such laws).
    fn has_memory(&self) -> bool {
        false
    }

    /// The partial derivatives of the wrench `(Fx, Fy, Fn, Mres)` at
    /// `input` ([`Support::Penetration`]) with respect to `(v_x, v_y, ω,
    /// rate)` and the depth, for a vehicle's implicit integrator; `at` is
    /// this law's answer at `input` (with `memory`, which a law that
    /// [`ContactModel::has_memory`] reads). The default differences the law
    /// forward ([`forward_difference_partials`]); laws with a closed form
    /// override it with the analytic partials (which must agree with the
    /// differences to their truncation error).
    fn partials(
        &self,
        input: &ContactInput,
        memory: Option<&SoilMemory>,
        at: &ContactOutput,
    ) -> Result<ContactPartials, ContactError> {
        forward_difference_partials(self, input, memory, at, true)
    }

    /// The answer at `input` and its [`ContactModel::partials`] together,
    /// for a vehicle that needs both at every step (an implicit integrator
    /// forming its contact Jacobian afresh). `memory` is read as by
    /// [`ContactModel::evaluate_with_memory`] when the law
    /// [`ContactModel::has_memory`], else [`ContactModel::evaluate`] answers.
    /// The result must be those two calls' results bit for bit; the default
    /// makes the two calls, and a law whose partials already compute the
    /// answer on the way (Bekker–Wong's quadrature pass with tangents)
    /// overrides it to compute it once.
    fn evaluate_with_partials(
        &self,
        input: &ContactInput,
        memory: Option<&SoilMemory>,
    ) -> Result<(ContactOutput, ContactPartials), ContactError> {
        evaluate_then_partials(self, input, memory)
    }

    /// `true` when [`ContactModel::evaluate_with_partials`] costs less than
    /// the two calls it replaces (a law that overrides it to share work), so
    /// that a vehicle should ask for both at once; the default `false` keeps
    /// the two calls (the combined default only adds a copy of the result).
    fn shares_partials_work(&self) -> bool {
        false
    }
}

/// The default [`ContactModel::evaluate_with_partials`]: the answer
/// ([`ContactModel::evaluate_with_memory`] when the law
/// [`ContactModel::has_memory`] and `memory` is given, else
/// [`ContactModel::evaluate`]), then [`ContactModel::partials`] at it.
pub fn evaluate_then_partials<M: ContactModel + ?Sized>(
    law: &M,
    input: &ContactInput,
    memory: Option<&SoilMemory>,
) -> Result<(ContactOutput, ContactPartials), ContactError> {
    let out = match memory {
        Some(m) if law.has_memory() => law.evaluate_with_memory(input, m)?,
        _ => law.evaluate(input)?,
    };
    let partials = law.partials(input, memory, &out)?;
    Ok((out, partials))
}

impl ContactInput {
    /// Checks that every field is finite and the geometry is positive.
    pub fn validate(&self) -> Result<(), ContactError> {
        // the common case without a branch per field (`0·x` is ±0 for a
        // finite `x`, NaN otherwise); the checks below name the culprit
        let (a, b, load_ok) = match self.support {
            Support::Penetration { depth, rate } => (depth, rate, true),
            Support::Load(load) => (load, 0.0, load >= 0.0),
        };
        let zero = (0.0 * self.omega + 0.0 * self.v_x + 0.0 * self.v_y)
            + (0.0 * self.radius + 0.0 * self.width)
            + (0.0 * a + 0.0 * b);
        if zero == 0.0 && self.radius > 0.0 && self.width > 0.0 && load_ok {
            return Ok(());
        }
        let finite = |name: &'static str, value: f64| {
            if value.is_finite() {
                Ok(())
            } else {
                Err(ContactError::InvalidInput {
                    name,
                    value,
                    rule: "must be finite",
                })
            }
        };
        finite("omega", self.omega)?;
        finite("v_x", self.v_x)?;
        finite("v_y", self.v_y)?;
        for (name, value) in [("radius", self.radius), ("width", self.width)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ContactError::InvalidInput {
                    name,
                    value,
                    rule: "must be finite and > 0",
                });
            }
        }
        match self.support {
            Support::Penetration { depth, rate } => {
                finite("penetration depth", depth)?;
                finite("penetration rate", rate)
            }
            Support::Load(load) => {
                if load.is_finite() && load >= 0.0 {
                    Ok(())
                } else {
                    Err(ContactError::InvalidInput {
                        name: "load",
                        value: load,
                        rule: "must be finite and >= 0",
                    })
                }
            }
        }
    }

    /// Seed-000 slip ratio of this wheel (positive when driving).
    pub fn slip_drive_positive(&self) -> f64 {
        slip_ratio_drive_positive(self.radius * self.omega, self.v_x)
    }
}

/// A contact-model parameter outside its allowed range. Shared by every
/// contact law so that their messages read the same.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{model} contact parameter {name} = {value} is out of range: {rule}")]
pub struct ParamError {
    /// The model the parameter belongs to ("Coulomb", "Pacejka", …).
    pub model: &'static str,
    /// Parameter name.
    pub name: String,
    /// Its value.
    pub value: f64,
    /// The allowed range.
    pub rule: &'static str,
}

impl ParamError {
    /// `Ok` when `value` is finite and `ok` holds, otherwise the error.
    pub fn check(
        model: &'static str,
        name: &str,
        value: f64,
        ok: bool,
        rule: &'static str,
    ) -> Result<(), ParamError> {
        if value.is_finite() && ok {
            Ok(())
        } else {
            Err(ParamError {
                model,
                name: name.to_owned(),
                value,
                rule,
            })
        }
    }
}

/// Linear spring–damper normal compliance of a rigid-ground contact,
/// seed 004 eq. (3): `fn = −Kw·h − Dw·ḣ` with `h` the (negative) deformation.
/// Here the penetration `depth = −h` is positive, so `fn = Kw·depth + Dw·rate`,
/// clipped at zero so the ground never pulls the wheel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NormalCompliance {
    /// Contact stiffness Kw, N/m (> 0).
    pub stiffness: f64,
    /// Contact damping Dw, N·s/m (≥ 0).
    pub damping: f64,
}

impl NormalCompliance {
    /// Normal force for the given support. Under an imposed load the ground
    /// is rigid and carries it; under a penetration the spring–damper acts
    /// while the wheel touches and never pulls.
    pub fn normal_force(&self, support: Support) -> f64 {
        match support {
            Support::Load(load) => load,
            Support::Penetration { depth, rate } => {
                if depth <= 0.0 {
                    0.0
                } else {
                    (self.stiffness * depth + self.damping * rate).max(0.0)
                }
            }
        }
    }

    /// Checks stiffness > 0 and damping ≥ 0, naming `model` in the error.
    pub fn validate(&self, model: &'static str) -> Result<(), ParamError> {
        ParamError::check(
            model,
            "compliance.stiffness",
            self.stiffness,
            self.stiffness > 0.0,
            "finite and > 0 N/m",
        )?;
        ParamError::check(
            model,
            "compliance.damping",
            self.damping,
            self.damping >= 0.0,
            "finite and >= 0 N*s/m",
        )
    }
}

impl Default for NormalCompliance {
    /// Kw = 1e6 N/m, Dw = 1e4 N·s/m: the values seed 002 (ED4060, §7) used in
    /// its Simscape spring–damper contact.
    fn default() -> Self {
        NormalCompliance {
            stiffness: 1.0e6,
            damping: 1.0e4,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compliance_never_pulls() {
        let c = NormalCompliance::default();
        let f = c.normal_force(Support::Penetration {
            depth: 1e-4,
            rate: -1.0,
        });
        assert_eq!(f, 0.0);
        let f = c.normal_force(Support::Penetration {
            depth: -1e-3,
            rate: 1.0,
        });
        assert_eq!(f, 0.0);
        let f = c.normal_force(Support::Penetration {
            depth: 1e-3,
            rate: 0.0,
        });
        approx::assert_relative_eq!(f, 1000.0);
    }

    #[test]
    fn non_finite_outputs_are_named() {
        let out = ContactOutput {
            lateral_force: f64::NAN,
            ..ContactOutput::NONE
        };
        let err = out.check_finite("test").unwrap_err();
        assert!(err.to_string().contains("lateral_force"), "{err}");
    }

    /// The branch-free fast paths of `check_finite` (outputs, partials) and
    /// `ContactInput::validate` let nothing through: each field made NaN,
    /// +∞ or −∞ in turn, and each sign rule broken, is an error naming that
    /// field, while the finite (and −0) values pass.
    #[test]
    fn every_non_finite_or_out_of_range_field_is_caught() {
        let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        let names = [
            "normal_force",
            "longitudinal_force",
            "lateral_force",
            "resistance_torque",
            "sinkage",
            "entry_angle",
            "exit_angle",
        ];
        let ok = ContactOutput {
            sinkage: -0.0,
            ..ContactOutput::on_rigid_ground(100.0, -3.0, 2.0, 0.1)
        };
        assert!(ok.check_finite("test").is_ok());
        for (k, name) in names.iter().enumerate() {
            for x in bad {
                let mut out = ok;
                *[
                    &mut out.normal_force,
                    &mut out.longitudinal_force,
                    &mut out.lateral_force,
                    &mut out.resistance_torque,
                    &mut out.sinkage,
                    &mut out.entry_angle,
                    &mut out.exit_angle,
                ][k] = x;
                let err = out.check_finite("test").unwrap_err();
                assert!(err.to_string().contains(name), "{name} = {x}: {err}");
            }
        }
        let partials = ContactPartials {
            d_slip: std::array::from_fn(|m| std::array::from_fn(|k| (4 * m + k) as f64 - 7.5)),
            d_depth: [1e5, -0.0, 3.0, -2.0],
        };
        assert!(partials.check_finite("test").is_ok());
        for i in 0..20 {
            for x in bad {
                let mut p = partials;
                if i < 16 {
                    p.d_slip[i / 4][i % 4] = x;
                } else {
                    p.d_depth[i - 16] = x;
                }
                assert!(p.check_finite("test").is_err(), "entry {i} = {x}");
            }
        }
        let pen = turning_wheel(Support::Penetration {
            depth: 0.01,
            rate: -0.0,
        });
        let load = turning_wheel(Support::Load(0.0));
        assert!(pen.validate().is_ok() && load.validate().is_ok());
        let named = |input: ContactInput, name: &str| {
            let err = input.validate().unwrap_err();
            assert!(err.to_string().contains(name), "{name}: {err}");
        };
        for x in bad {
            named(ContactInput { omega: x, ..pen }, "omega");
            named(ContactInput { v_x: x, ..pen }, "v_x");
            named(ContactInput { v_y: x, ..pen }, "v_y");
            named(ContactInput { radius: x, ..pen }, "radius");
            named(ContactInput { width: x, ..pen }, "width");
            let depth = Support::Penetration {
                depth: x,
                rate: 0.0,
            };
            named(
                ContactInput {
                    support: depth,
                    ..pen
                },
                "penetration depth",
            );
            let rate = Support::Penetration {
                depth: 0.0,
                rate: x,
            };
            named(
                ContactInput {
                    support: rate,
                    ..pen
                },
                "penetration rate",
            );
            named(
                ContactInput {
                    support: Support::Load(x),
                    ..load
                },
                "load",
            );
        }
        for x in [0.0, -0.0, -1e-3] {
            named(ContactInput { radius: x, ..pen }, "radius");
            named(ContactInput { width: x, ..pen }, "width");
        }
        named(
            ContactInput {
                support: Support::Load(-1.0),
                ..load
            },
            "load",
        );
    }

    #[derive(Debug)]
    struct Forgetful;
    impl ContactModel for Forgetful {
        fn name(&self) -> &str {
            "forgetful"
        }
        fn evaluate(&self, input: &ContactInput) -> Result<ContactOutput, ContactError> {
            Ok(ContactOutput::on_rigid_ground(input.omega, 0.0, 0.0, 1.0))
        }
    }

    /// A wheel of radius 0.1 m turning at 3 rad/s and moving at 0.1 m/s.
    fn turning_wheel(support: Support) -> ContactInput {
        ContactInput {
            radius: 0.1,
            width: 0.05,
            omega: 3.0,
            v_x: 0.1,
            v_y: 0.0,
            support,
        }
    }

    /// The default `evaluate_with_partials` is `evaluate` and `partials`
    /// (forward differences here), and says it shares no work.
    #[test]
    fn the_default_evaluate_with_partials_makes_the_two_calls() {
        let input = turning_wheel(Support::Penetration {
            depth: 0.01,
            rate: 0.0,
        });
        let m = Forgetful;
        assert!(!m.shares_partials_work());
        let (out, p) = m.evaluate_with_partials(&input, None).unwrap();
        let alone = m.evaluate(&input).unwrap();
        assert_eq!(out, alone);
        assert_eq!(p, m.partials(&input, None, &alone).unwrap());
        // Forgetful's Fn = ω: ∂Fn/∂ω = 1 (forward difference), the rest 0
        assert!((p.d_slip[2][2] - 1.0).abs() < 1e-6, "{:?}", p.d_slip);
        let deep = SoilMemory::uniform(0.05);
        assert_eq!(
            m.evaluate_with_partials(&input, Some(&deep)).unwrap().0,
            alone
        );
    }

    #[test]
    fn the_default_memory_methods_ignore_the_memory() {
        let input = turning_wheel(Support::Load(10.0));
        let m = Forgetful;
        assert!(!m.has_memory());
        let deep = SoilMemory::uniform(0.05);
        assert_eq!(
            m.evaluate_with_memory(&input, &deep).unwrap(),
            m.evaluate(&input).unwrap()
        );
        assert_eq!(deep.max_sinkage(), 0.05);
        assert!(SoilMemory::VIRGIN.is_virgin() && !deep.is_virgin());
        assert_eq!(SoilMemory::default(), SoilMemory::VIRGIN);
        let bad = SoilMemory {
            behind: -1e-3,
            ..SoilMemory::VIRGIN
        };
        let e = bad.validate().unwrap_err().to_string();
        assert!(
            e.contains("soil memory behind") && e.contains("-0.001"),
            "{e}"
        );
        assert!(deep.validate().is_ok());
    }

    #[test]
    fn invalid_inputs_are_refused() {
        let mut input = ContactInput {
            radius: 0.1,
            width: 0.05,
            omega: 1.0,
            v_x: 0.1,
            v_y: 0.0,
            support: Support::Load(10.0),
        };
        assert!(input.validate().is_ok());
        input.radius = 0.0;
        assert!(input.validate().is_err());
        input.radius = 0.1;
        input.support = Support::Load(-1.0);
        assert!(input.validate().is_err());
    }
}

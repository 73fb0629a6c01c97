//! # Adapters shared by the vehicle FMUs
//!
//! Between the FMI layer (which knows variables, not wheels) and the physics
//! (which knows wheels, not variables) sits one thin adapter per FMU. The
//! parts every vehicle FMU shares live here: the block of parameters that
//! chooses and configures the contact model, so that the wheel rig, the
//! rover and the tracked vehicle expose the same names, units and
//! descriptions and read them the same way.
#![forbid(unsafe_code)]

use contact::NormalCompliance;
use contact_registry::{ContactChoice, ContactConfig};
use fmi2::{Causality, EnumItem, EnumType, ModelError, ValueRef, Values, Variable};

/// Name of the Enumeration type that selects the contact law.
pub const CONTACT_ENUM: &str = "ContactModel";

/// The contact parameters of a vehicle FMU, appended to its table at `base`.
#[derive(Debug, Clone, Copy)]
pub struct ContactBlock {
    /// Value reference of the first variable of the block.
    pub base: ValueRef,
}

// Offsets inside the block.
const MODEL: u32 = 0;
const STIFFNESS: u32 = 1;
const DAMPING: u32 = 2;
const MU: u32 = 3;
const V_REG: u32 = 4;
const PAC_LONG: u32 = 5; // B, C, D, E
const PAC_LAT: u32 = 9; // By, Cy, Dy, Ey
const COUNT: u32 = 13;

impl ContactBlock {
    /// Number of variables in the block.
    pub const LEN: u32 = COUNT;

    /// The value reference of the contact-model selector.
    pub fn model_vr(&self) -> ValueRef {
        self.base + MODEL
    }

    /// The Enumeration types the block uses.
    pub fn enums() -> Vec<EnumType> {
        vec![EnumType {
            name: CONTACT_ENUM,
            description: "Tire-soil contact law, swappable per experiment without rebuilding",
            items: ContactChoice::ALL
                .iter()
                .map(|(c, name, description)| EnumItem {
                    name,
                    value: *c as i32,
                    description,
                })
                .collect(),
        }]
    }

    /// The variables, with `defaults` as start values.
    pub fn variables(&self, defaults: &ContactConfig) -> Vec<Variable> {
        use Causality::Parameter;
        let b = self.base;
        let mf = |offset: u32, coeffs: [f64; 4], lateral: bool| -> Vec<Variable> {
            const NAMES: [[&str; 4]; 2] = [
                [
                    "contact.pacejka.B",
                    "contact.pacejka.C",
                    "contact.pacejka.D",
                    "contact.pacejka.E",
                ],
                [
                    "contact.pacejka.By",
                    "contact.pacejka.Cy",
                    "contact.pacejka.Dy",
                    "contact.pacejka.Ey",
                ],
            ];
            const DESC: [[&str; 4]; 2] = [
                [
                    "Magic formula stiffness factor B of Fx/Fn against the slip ratio (seed 000 sign); default: dry tarmac preset",
                    "Magic formula shape factor C (longitudinal)",
                    "Magic formula peak factor D = peak Fx/Fn (longitudinal)",
                    "Magic formula curvature factor E (longitudinal)",
                ],
                [
                    "Magic formula stiffness factor By of -Fy/Fn against the slip angle (per rad)",
                    "Magic formula shape factor Cy (lateral)",
                    "Magic formula peak factor Dy = peak |Fy|/Fn (lateral)",
                    "Magic formula curvature factor Ey (lateral)",
                ],
            ];
            let l = usize::from(lateral);
            (0..4)
                .map(|i| {
                    let v = Variable::real(
                        b + offset + i as u32,
                        NAMES[l][i],
                        Parameter,
                        "1",
                        coeffs[i],
                    )
                    .tunable()
                    .describe(DESC[l][i]);
                    if i == 3 { v } else { v.min(0.0) }
                })
                .collect()
        };
        let p = &defaults.pacejka;
        let mut vars = vec![
            Variable::enumeration(b + MODEL, "contact.model", Parameter, CONTACT_ENUM, defaults.choice as i32)
                .describe("Contact law of every wheel: coulomb, pacejka (the rest of contact.* configures them)"),
            Variable::real(b + STIFFNESS, "contact.stiffness", Parameter, "N/m", defaults.compliance.stiffness)
                .min(0.0)
                .describe("Normal contact stiffness Kw of the rigid-ground laws, fn = Kw*h + Dw*dh/dt (seed 004 eq. 3); 1e6 N/m as in seed 002's Simscape runs"),
            Variable::real(b + DAMPING, "contact.damping", Parameter, "N.s/m", defaults.compliance.damping)
                .min(0.0)
                .describe("Normal contact damping Dw of the rigid-ground laws (seed 004 eq. 3); 1e4 N.s/m as in seed 002"),
            Variable::real(b + MU, "contact.coulomb.friction", Parameter, "1", defaults.coulomb.friction)
                .min(0.0)
                .tunable()
                .describe("Coulomb friction coefficient mu; 0.3 as in seed 002's Simscape model"),
            Variable::real(b + V_REG, "contact.coulomb.regularisation_velocity", Parameter, "m/s", defaults.coulomb.regularisation_velocity)
                .min(1e-9)
                .tunable()
                .describe("Sliding speed at which Coulomb friction reaches tanh(1) = 76 % of mu*Fn"),
        ];
        let lon = p.longitudinal;
        let lat = p.lateral;
        vars.extend(mf(PAC_LONG, [lon.b, lon.c, lon.d, lon.e], false));
        vars.extend(mf(PAC_LAT, [lat.b, lat.c, lat.d, lat.e], true));
        debug_assert_eq!(vars.len() as u32, COUNT);
        vars
    }

    /// Reads the block back into a configuration (the physics crates
    /// validate the values when the model is built).
    pub fn read(&self, values: &Values) -> Result<ContactConfig, ModelError> {
        let b = self.base;
        let r = |o: u32| values.real(b + o);
        let choice_value = values.integer(b + MODEL);
        let choice = ContactChoice::from_value(choice_value).ok_or_else(|| {
            ModelError::out_of_range("contact.model", choice_value, "not a ContactModel item")
        })?;
        let mut config = ContactConfig {
            choice,
            compliance: NormalCompliance {
                stiffness: r(STIFFNESS),
                damping: r(DAMPING),
            },
            ..ContactConfig::default()
        };
        config.coulomb.friction = r(MU);
        config.coulomb.regularisation_velocity = r(V_REG);
        let mf = |o: u32| contact_pacejka_coefficients(r(o), r(o + 1), r(o + 2), r(o + 3));
        config.pacejka.longitudinal = mf(PAC_LONG);
        config.pacejka.lateral = mf(PAC_LAT);
        Ok(config)
    }

    /// Builds the configured contact model, as a model error naming the
    /// offending parameter.
    pub fn build(&self, values: &Values) -> Result<Box<dyn contact::ContactModel>, ModelError> {
        let config = self.read(values)?;
        contact_registry::build(&config).map_err(|e| ModelError::Invalid(e.0))
    }
}

fn contact_pacejka_coefficients(b: f64, c: f64, d: f64, e: f64) -> contact_registry::MagicFormula {
    contact_registry::MagicFormula { b, c, d, e }
}

//! # Adapters shared by the vehicle FMUs
//!
//! Between the FMI layer (which knows variables, not wheels) and the physics
//! (which knows wheels, not variables) sits one thin adapter per FMU. What
//! every vehicle FMU shares lives here: the block of parameters that chooses
//! and configures the contact model and the soil, so that the wheel rig, the
//! rover and the tracked vehicle expose the same names, units and
//! descriptions and read them the same way.
//!
//! ## Soil: choose by name, override any single parameter
//! `soil.name` picks an entry of the soil library (`models/soils.toml`). Each
//! `soil.*` parameter overrides the library value only when the host sets it;
//! the values actually used are reported in the calculated parameters
//! `soil.used.*`.
#![forbid(unsafe_code)]

use std::path::{Path, PathBuf};

use contact::Soil;
use contact_registry::{ContactChoice, ContactConfig, PluginConfig};
use fmi2::{Causality, EnumItem, EnumType, Environment, ModelError, ValueRef, Values, Variable};

/// Name of the Enumeration type that selects the contact law.
pub const CONTACT_ENUM: &str = "ContactModel";
/// Name of the Enumeration type that selects a library soil.
pub const SOIL_ENUM: &str = "Soil";
/// Number of plugin parameters an FMU can pass to a plugin.
pub const PLUGIN_PARAMETERS: usize = 8;

/// One Real parameter of the block and where it lives in a [`ContactConfig`].
struct RealParam {
    name: &'static str,
    unit: &'static str,
    description: &'static str,
    min: Option<f64>,
    get: fn(&ContactConfig) -> f64,
    set: fn(&mut ContactConfig, f64),
}

macro_rules! real {
    ($name:literal, $unit:literal, $min:expr, $desc:literal, |$c:ident| $field:expr) => {
        RealParam {
            name: $name,
            unit: $unit,
            description: $desc,
            min: $min,
            get: |$c: &ContactConfig| $field,
            set: |$c: &mut ContactConfig, x: f64| $field = x,
        }
    };
}

const CONTACT_REALS: &[RealParam] = &[
    real!(
        "contact.stiffness",
        "N/m",
        Some(0.0),
        "Normal contact stiffness Kw of the rigid-ground laws, fn = Kw*h + Dw*dh/dt (seed 004 eq. 3); 1e6 N/m as in seed 002's Simscape runs",
        |c| c.compliance.stiffness
    ),
    real!(
        "contact.damping",
        "N.s/m",
        Some(0.0),
        "Normal contact damping Dw of the rigid-ground laws (seed 004 eq. 3); 1e4 N.s/m as in seed 002",
        |c| c.compliance.damping
    ),
    real!(
        "contact.coulomb.friction",
        "1",
        Some(0.0),
        "Coulomb friction coefficient mu; 0.3 as in seed 002's Simscape model",
        |c| c.coulomb.friction
    ),
    real!(
        "contact.coulomb.regularisation_velocity",
        "m/s",
        Some(1e-9),
        "Sliding speed at which Coulomb friction reaches tanh(1) = 76 % of mu*Fn",
        |c| c.coulomb.regularisation_velocity
    ),
    real!(
        "contact.pacejka.B",
        "1",
        Some(0.0),
        "Magic formula (seed 000) stiffness factor B of Fx/Fn against the slip ratio; default dry tarmac (Simscape Tire-Road Interaction preset)",
        |c| c.pacejka.longitudinal.b
    ),
    real!(
        "contact.pacejka.C",
        "1",
        Some(0.0),
        "Magic formula shape factor C (longitudinal)",
        |c| c.pacejka.longitudinal.c
    ),
    real!(
        "contact.pacejka.D",
        "1",
        Some(0.0),
        "Magic formula peak factor D = peak Fx/Fn (longitudinal)",
        |c| c.pacejka.longitudinal.d
    ),
    real!(
        "contact.pacejka.E",
        "1",
        None,
        "Magic formula curvature factor E (longitudinal)",
        |c| c.pacejka.longitudinal.e
    ),
    real!(
        "contact.pacejka.By",
        "1",
        Some(0.0),
        "Magic formula stiffness factor By of -Fy/Fn against the slip angle in rad (lateral; defaults equal the longitudinal preset, an isotropic assumption)",
        |c| c.pacejka.lateral.b
    ),
    real!(
        "contact.pacejka.Cy",
        "1",
        Some(0.0),
        "Magic formula shape factor Cy (lateral)",
        |c| c.pacejka.lateral.c
    ),
    real!(
        "contact.pacejka.Dy",
        "1",
        Some(0.0),
        "Magic formula peak factor Dy = peak |Fy|/Fn (lateral)",
        |c| c.pacejka.lateral.d
    ),
    real!(
        "contact.pacejka.Ey",
        "1",
        None,
        "Magic formula curvature factor Ey (lateral)",
        |c| c.pacejka.lateral.e
    ),
    real!(
        "contact.yoshida.a1",
        "1",
        Some(0.0),
        "Yoshida load-traction factor f(s) = -(a1*s + a2*s*|s|), s the seed 004 slip ratio (negative when driving); default shaped like seed 004 Fig. 10",
        |c| c.yoshida.a1
    ),
    real!(
        "contact.yoshida.a2",
        "1",
        None,
        "Quadratic coefficient a2 of the Yoshida load-traction factor (a1 + a2 >= 0)",
        |c| c.yoshida.a2
    ),
    real!(
        "contact.yoshida.lateral_friction",
        "1",
        Some(0.0),
        "Lateral friction coefficient of the Yoshida law (not in seed 004; 0.3 as seed 002)",
        |c| c.yoshida.lateral_friction
    ),
    real!(
        "contact.yoshida.lateral_regularisation_velocity",
        "m/s",
        Some(1e-9),
        "Side-slip speed at which the Yoshida lateral force reaches 76 % of its limit",
        |c| c.yoshida.lateral_regularisation_velocity
    ),
    real!(
        "contact.bekker.damping",
        "N.s/m",
        Some(0.0),
        "Damping added to the Bekker-Wong normal force under penetration (keeps vehicle dynamics damped)",
        |c| c.bekker.damping
    ),
];

const SOIL_REALS: &[RealParam] = &[
    real!(
        "soil.n",
        "1",
        Some(0.0),
        "Bekker sinkage exponent n; overrides the chosen library soil when set",
        |c| c.soil.n
    ),
    real!(
        "soil.kc",
        "N/m^(n+1)",
        None,
        "Bekker cohesive modulus kc; overrides the chosen library soil when set",
        |c| c.soil.kc
    ),
    real!(
        "soil.kphi",
        "N/m^(n+2)",
        None,
        "Bekker frictional modulus kphi; overrides the chosen library soil when set",
        |c| c.soil.kphi
    ),
    real!(
        "soil.cohesion",
        "Pa",
        Some(0.0),
        "Mohr-Coulomb cohesion c; overrides the chosen library soil when set",
        |c| c.soil.cohesion
    ),
    real!(
        "soil.friction_angle",
        "rad",
        Some(0.0),
        "Mohr-Coulomb internal friction angle phi; overrides the chosen library soil when set",
        |c| c.soil.friction_angle
    ),
    real!(
        "soil.shear_modulus",
        "m",
        Some(0.0),
        "Janosi-Hanamoto shear deformation modulus K; overrides the chosen library soil when set",
        |c| c.soil.shear_modulus
    ),
    real!(
        "soil.a0",
        "1",
        Some(0.0),
        "Wong-Reece coefficient a0 of the angle of maximum stress; overrides the chosen library soil when set",
        |c| c.soil.a0
    ),
    real!(
        "soil.a1",
        "1",
        None,
        "Wong-Reece coefficient a1 of the angle of maximum stress; overrides the chosen library soil when set",
        |c| c.soil.a1
    ),
    real!(
        "soil.rear_angle_ratio",
        "1",
        Some(0.0),
        "Exit angle as a fraction of the entry angle; overrides the chosen library soil when set",
        |c| c.soil.rear_angle_ratio
    ),
];

// Fixed-position variables at the start of the block.
const MODEL: u32 = 0;
const SOIL_NAME: u32 = 1;
const QUADRATURE: u32 = 2;
const PLUGIN_PATH: u32 = 3;
const PLUGIN_COUNT: u32 = 4;
const PLUGIN_P: u32 = 5;
const CONTACT_REAL: u32 = PLUGIN_P + PLUGIN_PARAMETERS as u32;
const SOIL_REAL: u32 = CONTACT_REAL + CONTACT_REALS.len() as u32;
const SOIL_USED: u32 = SOIL_REAL + SOIL_REALS.len() as u32;
const COUNT: u32 = SOIL_USED + SOIL_REALS.len() as u32;

/// The contact and soil parameters of a vehicle FMU, appended to its table
/// at `base`.
#[derive(Debug, Clone, Copy)]
pub struct ContactBlock {
    /// Value reference of the first variable of the block.
    pub base: ValueRef,
}

/// What [`ContactBlock::build`] gives the vehicle.
#[derive(Debug)]
pub struct BuiltContact {
    /// The contact model for every wheel.
    pub model: Box<dyn contact::ContactModel>,
    /// The configuration it was built from (the soil actually used included).
    pub config: ContactConfig,
}

fn library_soil(index: i32) -> Option<&'static soil::NamedSoil> {
    usize::try_from(index - 1)
        .ok()
        .and_then(|i| soil::library().get(i))
}

impl ContactBlock {
    /// Number of variables in the block.
    pub const LEN: u32 = COUNT;

    /// The value reference of the contact-model selector.
    pub fn model_vr(&self) -> ValueRef {
        self.base + MODEL
    }

    /// The Enumeration types the block uses.
    pub fn enums() -> Vec<EnumType> {
        vec![
            EnumType {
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
            },
            EnumType {
                name: SOIL_ENUM,
                description: "Soil of the soil library (models/soils.toml)",
                items: soil::library()
                    .iter()
                    .enumerate()
                    .map(|(i, s)| EnumItem {
                        name: Box::leak(s.key.clone().into_boxed_str()),
                        value: i as i32 + 1,
                        description: Box::leak(
                            format!("{} ({})", s.name, s.source).into_boxed_str(),
                        ),
                    })
                    .collect(),
            },
        ]
    }

    /// The variables, with `defaults` as start values (`defaults.soil` is
    /// ignored: the soil defaults are those of `default_soil`, a library key).
    pub fn variables(&self, defaults: &ContactConfig, default_soil: &str) -> Vec<Variable> {
        use Causality::{CalculatedParameter, Parameter};
        let b = self.base;
        let soil_index = soil::index_of(default_soil)
            .unwrap_or_else(|| panic!("'{default_soil}' is not in the soil library"));
        let soil_defaults = ContactConfig {
            soil: soil::library()[soil_index].soil,
            ..defaults.clone()
        };
        let mut vars = vec![
            Variable::enumeration(b + MODEL, "contact.model", Parameter, CONTACT_ENUM, defaults.choice as i32)
                .describe("Contact law of every wheel: coulomb, pacejka, yoshida, bekker_wong or plugin (contact.* and soil.* configure them)"),
            Variable::enumeration(b + SOIL_NAME, "soil.name", Parameter, SOIL_ENUM, soil_index as i32 + 1)
                .describe("Soil of the terramechanics models, from the soil library; single soil.* parameters override it when set"),
            Variable::integer(b + QUADRATURE, "contact.bekker.quadrature_order", Parameter, defaults.bekker.quadrature_order as i32)
                .int_range(2, 64)
                .describe("Gauss-Legendre points per stress region of the Wong-Reece contact arc (12 converges to 1e-4 for n >= 0.7)"),
            Variable::string(b + PLUGIN_PATH, "contact.plugin.path", Parameter, "")
                .describe("Contact plugin shared library: an absolute path, or a path relative to the FMU's resources/ directory"),
            Variable::integer(b + PLUGIN_COUNT, "contact.plugin.parameter_count", Parameter, 0)
                .int_range(0, PLUGIN_PARAMETERS as i32)
                .describe("How many of contact.plugin.p1..p8 are passed to the plugin's create function"),
        ];
        const P_NAMES: [&str; PLUGIN_PARAMETERS] = [
            "contact.plugin.p1",
            "contact.plugin.p2",
            "contact.plugin.p3",
            "contact.plugin.p4",
            "contact.plugin.p5",
            "contact.plugin.p6",
            "contact.plugin.p7",
            "contact.plugin.p8",
        ];
        for (i, name) in P_NAMES.iter().enumerate() {
            let start = defaults.plugin.parameters.get(i).copied().unwrap_or(0.0);
            vars.push(
                Variable::real(b + PLUGIN_P + i as u32, name, Parameter, "1", start).describe(
                    "Parameter passed to the contact plugin (meaning defined by the plugin)",
                ),
            );
        }
        let push_reals =
            |vars: &mut Vec<Variable>, base: u32, list: &[RealParam], cfg: &ContactConfig| {
                for (i, p) in list.iter().enumerate() {
                    let mut v =
                        Variable::real(base + i as u32, p.name, Parameter, p.unit, (p.get)(cfg))
                            .describe(p.description);
                    if let Some(m) = p.min {
                        v = v.min(m);
                    }
                    if p.unit == "rad" {
                        v = v.display("deg");
                    }
                    vars.push(v);
                }
            };
        push_reals(&mut vars, b + CONTACT_REAL, CONTACT_REALS, defaults);
        push_reals(&mut vars, b + SOIL_REAL, SOIL_REALS, &soil_defaults);
        const USED: [&str; 9] = [
            "soil.used.n",
            "soil.used.kc",
            "soil.used.kphi",
            "soil.used.cohesion",
            "soil.used.friction_angle",
            "soil.used.shear_modulus",
            "soil.used.a0",
            "soil.used.a1",
            "soil.used.rear_angle_ratio",
        ];
        for (i, (p, name)) in SOIL_REALS.iter().zip(USED).enumerate() {
            let mut v = Variable::real(b + SOIL_USED + i as u32, name, CalculatedParameter, p.unit, (p.get)(&soil_defaults))
                .describe("Soil parameter actually used: the library value of soil.name, or the override when one was set");
            if p.unit == "rad" {
                v = v.display("deg");
            }
            vars.push(v);
        }
        debug_assert_eq!(vars.len() as u32, COUNT);
        vars
    }

    /// Reads the block into a configuration; plugin paths are resolved
    /// against the FMU's resources directory.
    pub fn read(&self, values: &Values, env: &Environment) -> Result<ContactConfig, ModelError> {
        let b = self.base;
        let choice_value = values.integer(b + MODEL);
        let choice = ContactChoice::from_value(choice_value).ok_or_else(|| {
            ModelError::out_of_range("contact.model", choice_value, "not a ContactModel item")
        })?;
        let soil_value = values.integer(b + SOIL_NAME);
        let named = library_soil(soil_value)
            .ok_or_else(|| ModelError::out_of_range("soil.name", soil_value, "not a Soil item"))?;
        let mut config = ContactConfig {
            choice,
            soil: named.soil,
            ..ContactConfig::default()
        };
        for (i, p) in CONTACT_REALS.iter().enumerate() {
            (p.set)(&mut config, values.real(b + CONTACT_REAL + i as u32));
        }
        for (i, p) in SOIL_REALS.iter().enumerate() {
            let vr = b + SOIL_REAL + i as u32;
            if values.is_set_by_host(vr) {
                (p.set)(&mut config, values.real(vr));
            }
        }
        config.bekker.quadrature_order =
            usize::try_from(values.integer(b + QUADRATURE)).unwrap_or(0);
        let count = usize::try_from(values.integer(b + PLUGIN_COUNT))
            .unwrap_or(0)
            .min(PLUGIN_PARAMETERS);
        let path = values.string(b + PLUGIN_PATH);
        config.plugin = PluginConfig {
            path: resolve(path, env.resource_dir.as_deref()),
            parameters: (0..count)
                .map(|i| values.real(b + PLUGIN_P + i as u32))
                .collect(),
        };
        Ok(config)
    }

    /// Reads the block and builds the contact model; errors name the parameter.
    pub fn build(&self, values: &Values, env: &Environment) -> Result<BuiltContact, ModelError> {
        let config = self.read(values, env)?;
        let model = contact_registry::build(&config).map_err(|e| ModelError::Invalid(e.0))?;
        Ok(BuiltContact { model, config })
    }

    /// Writes the calculated parameters (`soil.used.*`).
    pub fn write_calculated(&self, values: &mut Values, config: &ContactConfig) {
        for (i, p) in SOIL_REALS.iter().enumerate() {
            values.set_real(self.base + SOIL_USED + i as u32, (p.get)(config));
        }
    }
}

fn resolve(path: &str, resources: Option<&Path>) -> PathBuf {
    let p = Path::new(path);
    if path.is_empty() || p.is_absolute() {
        p.to_path_buf()
    } else {
        match resources {
            Some(dir) => dir.join(p),
            None => p.to_path_buf(),
        }
    }
}

/// The soil of a library key (for vehicles that take a soil directly).
pub fn library_soil_by_key(key: &str) -> Option<Soil> {
    soil::by_key(key).map(|s| s.soil)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_plugin_paths_resolve_against_resources() {
        assert_eq!(
            resolve("libx.so", Some(Path::new("/fmu/resources"))),
            PathBuf::from("/fmu/resources/libx.so")
        );
        assert_eq!(
            resolve("/abs/libx.so", Some(Path::new("/fmu/resources"))),
            PathBuf::from("/abs/libx.so")
        );
        assert_eq!(resolve("", Some(Path::new("/r"))), PathBuf::from(""));
    }

    #[test]
    fn every_library_soil_is_an_enumeration_item() {
        let e = &ContactBlock::enums()[1];
        assert_eq!(e.items.len(), soil::library().len());
        assert_eq!(e.items[0].name, "dry_sand");
    }
}

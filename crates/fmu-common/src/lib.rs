//! # Adapters shared by the vehicle FMUs
//!
//! Between the FMI layer (which knows variables, not wheels) and the physics
//! (which knows wheels, not variables) sits one thin adapter per FMU. What
//! every vehicle FMU shares lives here: the block of parameters that chooses
//! and configures the contact model and the soil, so that the wheel rig, the
//! rover and the tracked vehicle expose the same names, units and
//! descriptions and read them the same way.
//!
//! [`ContactBlock`] (`contact.*`) chooses and configures the contact law;
//! [`SoilBlock`] (`soil.*`) the soil it runs on. The tracked vehicle, whose
//! track–terrain model is fixed (seed 003 §5), takes only the soil block.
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

// Contact block: fixed-position variables first, then the Reals.
const MODEL: u32 = 0;
const QUADRATURE: u32 = 1;
const PLUGIN_PATH: u32 = 2;
const PLUGIN_COUNT: u32 = 3;
const PLUGIN_P: u32 = 4;
const CONTACT_REAL: u32 = PLUGIN_P + PLUGIN_PARAMETERS as u32;
const CONTACT_COUNT: u32 = CONTACT_REAL + CONTACT_REALS.len() as u32;

// Soil block.
const SOIL_NAME: u32 = 0;
const SOIL_REAL: u32 = 1;
const SOIL_USED: u32 = SOIL_REAL + SOIL_REALS.len() as u32;
const SOIL_COUNT: u32 = SOIL_USED + SOIL_REALS.len() as u32;

/// The soil parameters of a vehicle FMU, appended to its table at `base`:
/// `soil.name`, the `soil.*` overrides and the `soil.used.*` values.
#[derive(Debug, Clone, Copy)]
pub struct SoilBlock {
    /// Value reference of the first variable of the block.
    pub base: ValueRef,
}

/// The contact-law parameters of a vehicle FMU (`contact.*`), appended to
/// its table at `base`. The soil of the terramechanics law comes from a
/// [`SoilBlock`].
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

fn push_reals(
    vars: &mut Vec<Variable>,
    base: u32,
    list: &[RealParam],
    cfg: &ContactConfig,
    causality: Causality,
    names: Option<&[&'static str]>,
    description: Option<&'static str>,
) {
    for (i, p) in list.iter().enumerate() {
        let name = names.map_or(p.name, |n| n[i]);
        let mut v = Variable::real(base + i as u32, name, causality, p.unit, (p.get)(cfg))
            .describe(description.unwrap_or(p.description));
        if let (Some(m), Causality::Parameter) = (p.min, causality) {
            v = v.min(m);
        }
        if p.unit == "rad" {
            v = v.display("deg");
        }
        vars.push(v);
    }
}

impl SoilBlock {
    /// Number of variables in the block.
    pub const LEN: u32 = SOIL_COUNT;

    /// The Enumeration type of the soil library.
    pub fn enums() -> Vec<EnumType> {
        vec![EnumType {
            name: SOIL_ENUM,
            description: "Soil of the soil library (models/soils.toml)",
            items: soil::library()
                .iter()
                .enumerate()
                .map(|(i, s)| EnumItem {
                    // The description is built once per process (OnceLock'd
                    // by every FMU); EnumItem holds 'static text.
                    name: Box::leak(s.key.clone().into_boxed_str()),
                    value: i as i32 + 1,
                    description: Box::leak(format!("{} ({})", s.name, s.source).into_boxed_str()),
                })
                .collect(),
        }]
    }

    /// The variables, with the library soil `default_soil` (a key) as default.
    pub fn variables(&self, default_soil: &str) -> Vec<Variable> {
        use Causality::{CalculatedParameter, Parameter};
        let index = soil::index_of(default_soil)
            .unwrap_or_else(|| panic!("'{default_soil}' is not in the soil library"));
        let defaults = ContactConfig {
            soil: soil::library()[index].soil,
            ..ContactConfig::default()
        };
        let mut vars = vec![Variable::enumeration(self.base + SOIL_NAME, "soil.name", Parameter, SOIL_ENUM, index as i32 + 1)
            .describe("Soil of the terramechanics models, from the soil library; single soil.* parameters override it when set")];
        push_reals(
            &mut vars,
            self.base + SOIL_REAL,
            SOIL_REALS,
            &defaults,
            Parameter,
            None,
            None,
        );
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
        push_reals(
            &mut vars,
            self.base + SOIL_USED,
            SOIL_REALS,
            &defaults,
            CalculatedParameter,
            Some(&USED),
            Some(
                "Soil parameter actually used: the library value of soil.name, or the override when one was set",
            ),
        );
        debug_assert_eq!(vars.len() as u32, SOIL_COUNT);
        vars
    }

    /// The soil: the library entry of `soil.name` with every `soil.*`
    /// parameter the host set applied on top.
    pub fn read(&self, values: &Values) -> Result<Soil, ModelError> {
        let index = values.integer(self.base + SOIL_NAME);
        let named = library_soil(index)
            .ok_or_else(|| ModelError::out_of_range("soil.name", index, "not a Soil item"))?;
        let mut config = ContactConfig {
            soil: named.soil,
            ..ContactConfig::default()
        };
        for (i, p) in SOIL_REALS.iter().enumerate() {
            let vr = self.base + SOIL_REAL + i as u32;
            if values.is_set_by_host(vr) {
                (p.set)(&mut config, values.real(vr));
            }
        }
        config
            .soil
            .validate()
            .map_err(|e| ModelError::Invalid(format!("soil.{e}")))?;
        Ok(config.soil)
    }

    /// Writes the calculated parameters `soil.used.*`.
    pub fn write_calculated(&self, values: &mut Values, soil: &Soil) {
        let config = ContactConfig {
            soil: *soil,
            ..ContactConfig::default()
        };
        for (i, p) in SOIL_REALS.iter().enumerate() {
            values.set_real(self.base + SOIL_USED + i as u32, (p.get)(&config));
        }
    }
}

impl ContactBlock {
    /// Number of variables in the block.
    pub const LEN: u32 = CONTACT_COUNT;

    /// The value reference of the contact-model selector.
    pub fn model_vr(&self) -> ValueRef {
        self.base + MODEL
    }

    /// The Enumeration type of the contact laws.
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

    /// The variables, with `defaults` as start values (`defaults.soil` is
    /// not used: the soil is a [`SoilBlock`]).
    pub fn variables(&self, defaults: &ContactConfig) -> Vec<Variable> {
        use Causality::Parameter;
        let b = self.base;
        let mut vars = vec![
            Variable::enumeration(b + MODEL, "contact.model", Parameter, CONTACT_ENUM, defaults.choice as i32)
                .describe("Contact law of every wheel: coulomb, pacejka, yoshida, bekker_wong (on soil.*) or plugin; contact.* configures them"),
            Variable::integer(b + QUADRATURE, "contact.bekker.quadrature_order", Parameter, defaults.bekker.quadrature_order as i32)
                .int_range(2, 64)
                .describe("Gauss-Legendre points per stress region of the Wong-Reece contact arc (12 converges to 1e-4 for n >= 0.7)"),
            Variable::string(b + PLUGIN_PATH, "contact.plugin.path", Parameter, &defaults.plugin.path.to_string_lossy())
                .describe("Contact plugin shared library: an absolute path, or a path relative to the FMU's resources/ directory"),
            Variable::integer(b + PLUGIN_COUNT, "contact.plugin.parameter_count", Parameter, defaults.plugin.parameters.len() as i32)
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
        push_reals(
            &mut vars,
            b + CONTACT_REAL,
            CONTACT_REALS,
            defaults,
            Parameter,
            None,
            None,
        );
        debug_assert_eq!(vars.len() as u32, CONTACT_COUNT);
        vars
    }

    /// Reads the block into a configuration on `soil`; plugin paths are
    /// resolved against the FMU's resources directory.
    pub fn read(
        &self,
        values: &Values,
        env: &Environment,
        soil: Soil,
    ) -> Result<ContactConfig, ModelError> {
        let b = self.base;
        let choice_value = values.integer(b + MODEL);
        let choice = ContactChoice::from_value(choice_value).ok_or_else(|| {
            ModelError::out_of_range("contact.model", choice_value, "not a ContactModel item")
        })?;
        let mut config = ContactConfig {
            choice,
            soil,
            ..ContactConfig::default()
        };
        for (i, p) in CONTACT_REALS.iter().enumerate() {
            (p.set)(&mut config, values.real(b + CONTACT_REAL + i as u32));
        }
        config.bekker.quadrature_order =
            usize::try_from(values.integer(b + QUADRATURE)).unwrap_or(0);
        let count = usize::try_from(values.integer(b + PLUGIN_COUNT))
            .unwrap_or(0)
            .min(PLUGIN_PARAMETERS);
        config.plugin = PluginConfig {
            path: resolve(values.string(b + PLUGIN_PATH), env.resource_dir.as_deref()),
            parameters: (0..count)
                .map(|i| values.real(b + PLUGIN_P + i as u32))
                .collect(),
        };
        Ok(config)
    }

    /// Reads the block and builds the contact model on `soil`; errors name
    /// the parameter.
    pub fn build(
        &self,
        values: &Values,
        env: &Environment,
        soil: Soil,
    ) -> Result<BuiltContact, ModelError> {
        let config = self.read(values, env, soil)?;
        let model = contact_registry::build(&config).map_err(|e| ModelError::Invalid(e.0))?;
        Ok(BuiltContact { model, config })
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
        let e = &SoilBlock::enums()[0];
        assert_eq!(e.items.len(), soil::library().len());
        assert_eq!(e.items[0].name, "dry_sand");
    }
}

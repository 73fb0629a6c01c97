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
//! [`TerrainBlock`] (`terrain.*`, the [`terrain`](mod@terrain) module) is the
//! ground profile of the rover FMUs and `rover_quasi_static`.
//!
//! ## Soil: a library soil, or `custom` with every `soil.*` value as given
//! `soil.name` picks an entry of the soil library (`models/soils.toml`,
//! items 1..) or the item `custom` (0). A library soil is used exactly as the
//! library gives it; the `soil.*` parameters are read only under `custom`
//! (their start values are the FMU's default library soil, so `custom` at
//! the start values is that soil). No meaning depends on whether the host
//! wrote a value — hosts that write every start value before initialization
//! (FMI 2.0 allows it; Modelica and Simulink importers do) get exactly the
//! soil they chose. The values actually used are reported in the calculated
//! parameters `soil.used.*`; a `soil.*` value that differs from its start
//! while a library soil is chosen is ignored with a logged warning
//! ([`SoilBlock::notices`]).
//!
//! ## Contact plugins: declared parameters in eight slots
//! Under `contact.model = plugin`, `contact.plugin.path` names the library
//! (a platform-neutral name such as `contact_plugin_example` works on every
//! platform) and the slots `contact.plugin.p1..p8` carry the parameters the
//! plugin declares through its ABI: all 0 selects the plugin's declared
//! defaults, otherwise each declared slot is passed as given, range-checked,
//! and undeclared slots must be 0 (the [`plugin`] module).
#![forbid(unsafe_code)]

use contact::Soil;
use contact_registry::{ContactChoice, ContactConfig, PluginConfig};
use fmi2::{Causality, EnumItem, EnumType, Environment, ModelError, ValueRef, Values, Variable};

/// Name of the Enumeration type that selects the contact law.
pub const CONTACT_ENUM: &str = "ContactModel";
/// Name of the Enumeration type that selects a library soil.
pub const SOIL_ENUM: &str = "Soil";
/// Item value of `soil.name` that uses the `soil.*` parameters as given.
pub const CUSTOM_SOIL: i32 = 0;
pub mod plugin;
pub mod terrain;
pub use self::terrain::{ProfileItem, TerrainBlock, resolve_path};
pub use plugin::{DEFAULT_PLUGIN, PLUGIN_PARAMETERS, PluginSetup, SLOT_NAMES};

/// One Real parameter of the block and where it lives in a [`ContactConfig`].
struct RealParam {
    name: &'static str,
    unit: &'static str,
    description: &'static str,
    /// Declared and enforced range (inclusive), see above `CONTACT_REALS`.
    range: (f64, f64),
    get: fn(&ContactConfig) -> f64,
    set: fn(&mut ContactConfig, f64),
}

macro_rules! real {
    ($name:literal, $unit:literal, $range:expr, $desc:literal, |$c:ident| $field:expr) => {
        RealParam {
            name: $name,
            unit: $unit,
            description: $desc,
            range: $range,
            get: |$c: &ContactConfig| $field,
            set: |$c: &mut ContactConfig, x: f64| $field = x,
        }
    };
}

// The ranges of the contact and soil parameters, declared in the XML and
// enforced at set time, are the rules the contact laws apply (FMI min/max
// are inclusive, so "> 0" becomes the smallest physical value): Pacejka
// 0 < B <= 100, 0 < C <= 2.5, 0 <= D <= 5, -10 <= E <= 1; Coulomb and
// Yoshida friction <= 10; stiffness 1e3 .. 1e9 N/m (below 1e3 N/m no wheel
// of a vehicle is carried) and damping <= 1e7 N s/m; Bekker 0.05 <= n <= 2.5
// (the closed-form sinkage needs n < 3; measured soils lie in 0.1 .. 1.6),
// |kc| <= 1e7, 0 <= kphi <= 1e9, cohesion <= 1 MPa, friction angle <= 1.5 rad
// (the law needs < pi/2), 0.1 mm <= K <= 1 m, 0 <= a0 <= 1, |a1| <= 1, a
// rear-angle ratio below 1 and a slip-sinkage coefficient 0 <= n1 <= 2
// (contact_bekker::MAX_SLIP_SINKAGE_N1). Measured soils (Wong's table) lie well inside.

const CONTACT_REALS: &[RealParam] = &[
    real!(
        "contact.stiffness",
        "N/m",
        (1e3, 1e9),
        "Normal contact stiffness Kw of the rigid-ground laws, fn = Kw*h + Dw*dh/dt (seed 004 eq. 3); 1e6 N/m as in seed 002's Simscape runs",
        |c| c.compliance.stiffness
    ),
    real!(
        "contact.damping",
        "N.s/m",
        (0.0, 1e7),
        "Normal contact damping Dw of the rigid-ground laws (seed 004 eq. 3); 1e4 N.s/m as in seed 002",
        |c| c.compliance.damping
    ),
    real!(
        "contact.coulomb.friction",
        "1",
        (0.0, 10.0),
        "Coulomb friction coefficient mu; 0.3 as in seed 002's Simscape model",
        |c| c.coulomb.friction
    ),
    real!(
        "contact.coulomb.regularisation_velocity",
        "m/s",
        (1e-6, 10.0),
        "Sliding speed at which Coulomb friction reaches tanh(1) = 76 % of mu*Fn",
        |c| c.coulomb.regularisation_velocity
    ),
    real!(
        "contact.pacejka.B",
        "1",
        (1e-3, 100.0),
        "Magic formula (seed 000) stiffness factor B of Fx/Fn against the slip ratio; default dry tarmac (Simscape Tire-Road Interaction preset)",
        |c| c.pacejka.longitudinal.b
    ),
    real!(
        "contact.pacejka.C",
        "1",
        (1e-3, 2.5),
        "Magic formula shape factor C (longitudinal)",
        |c| c.pacejka.longitudinal.c
    ),
    real!(
        "contact.pacejka.D",
        "1",
        (0.0, 5.0),
        "Magic formula peak factor D = peak Fx/Fn (longitudinal)",
        |c| c.pacejka.longitudinal.d
    ),
    real!(
        "contact.pacejka.E",
        "1",
        (-10.0, 1.0),
        "Magic formula curvature factor E (longitudinal)",
        |c| c.pacejka.longitudinal.e
    ),
    real!(
        "contact.pacejka.By",
        "1",
        (1e-3, 100.0),
        "Magic formula stiffness factor By of -Fy/Fn against the slip angle in rad (lateral; defaults equal the longitudinal preset, an isotropic assumption)",
        |c| c.pacejka.lateral.b
    ),
    real!(
        "contact.pacejka.Cy",
        "1",
        (1e-3, 2.5),
        "Magic formula shape factor Cy (lateral)",
        |c| c.pacejka.lateral.c
    ),
    real!(
        "contact.pacejka.Dy",
        "1",
        (0.0, 5.0),
        "Magic formula peak factor Dy = peak |Fy|/Fn (lateral)",
        |c| c.pacejka.lateral.d
    ),
    real!(
        "contact.pacejka.Ey",
        "1",
        (-10.0, 1.0),
        "Magic formula curvature factor Ey (lateral)",
        |c| c.pacejka.lateral.e
    ),
    real!(
        "contact.yoshida.a1",
        "1",
        (0.0, 10.0),
        "Yoshida load-traction factor f(s) = -(a1*s + a2*s*|s|), s the seed 004 slip ratio (negative when driving); default 0.44 chosen, not fitted: seed 004 Fig. 10's points are not in its text (see contact-yoshida docs)",
        |c| c.yoshida.a1
    ),
    real!(
        "contact.yoshida.a2",
        "1",
        (-10.0, 10.0),
        "Quadratic coefficient a2 of the Yoshida load-traction factor (a1 + a2 >= 0)",
        |c| c.yoshida.a2
    ),
    real!(
        "contact.yoshida.lateral_friction",
        "1",
        (0.0, 10.0),
        "Lateral friction coefficient of the Yoshida law (not in seed 004; 0.3 as seed 002)",
        |c| c.yoshida.lateral_friction
    ),
    real!(
        "contact.yoshida.lateral_regularisation_velocity",
        "m/s",
        (1e-6, 10.0),
        "Side-slip speed at which the Yoshida lateral force reaches 76 % of its limit",
        |c| c.yoshida.lateral_regularisation_velocity
    ),
    real!(
        "contact.bekker.damping",
        "N.s/m",
        (0.0, 1e7),
        "Damping added to the Bekker-Wong normal force under penetration (keeps vehicle dynamics damped)",
        |c| c.bekker.damping
    ),
    real!(
        "contact.bekker.n1",
        "1",
        (0.0, 2.0),
        "Slip-sinkage coefficient n1 of the Bekker-Wong law: the sinkage exponent is n = soil n + n1*|slip| (Ding et al. 2010, 2011); 0 = standard Wong-Reece model without slip-sinkage",
        |c| c.bekker.slip_sinkage_n1
    ),
];

const SOIL_REALS: &[RealParam] = &[
    real!(
        "soil.n",
        "1",
        (0.05, 2.5),
        "Bekker sinkage exponent n; read when soil.name = custom",
        |c| c.soil.n
    ),
    real!(
        "soil.kc",
        "N/m^(n+1)",
        (-1e7, 1e7),
        "Bekker cohesive modulus kc; read when soil.name = custom",
        |c| c.soil.kc
    ),
    real!(
        "soil.kphi",
        "N/m^(n+2)",
        (0.0, 1e9),
        "Bekker frictional modulus kphi; read when soil.name = custom",
        |c| c.soil.kphi
    ),
    real!(
        "soil.cohesion",
        "Pa",
        (0.0, 1e6),
        "Mohr-Coulomb cohesion c; read when soil.name = custom",
        |c| c.soil.cohesion
    ),
    real!(
        "soil.friction_angle",
        "rad",
        (0.0, 1.5),
        "Mohr-Coulomb internal friction angle phi; read when soil.name = custom",
        |c| c.soil.friction_angle
    ),
    real!(
        "soil.shear_modulus",
        "m",
        (1e-4, 1.0),
        "Janosi-Hanamoto shear deformation modulus K; read when soil.name = custom",
        |c| c.soil.shear_modulus
    ),
    real!(
        "soil.a0",
        "1",
        (0.0, 1.0),
        "Wong-Reece coefficient a0 of the angle of maximum stress; read when soil.name = custom",
        |c| c.soil.a0
    ),
    real!(
        "soil.a1",
        "1",
        (-1.0, 1.0),
        "Wong-Reece coefficient a1 of the angle of maximum stress; read when soil.name = custom",
        |c| c.soil.a1
    ),
    real!(
        "soil.rear_angle_ratio",
        "1",
        (0.0, 0.99),
        "Exit angle as a fraction of the entry angle; read when soil.name = custom",
        |c| c.soil.rear_angle_ratio
    ),
    real!(
        "soil.reload_k0",
        "N/m3",
        (0.0, 1e12),
        "Wong's repetitive loading: unloading-reloading stiffness k_u = k0 + A_u*z_u of ground that has carried the sinkage z_u, term k0 (read by the Bekker-Wong law only where the ground remembers a load: ruts, rig.passes > 1); read when soil.name = custom",
        |c| c.soil.reload_k0
    ),
    real!(
        "soil.reload_au",
        "N/m4",
        (0.0, 1e13),
        "Wong's repetitive loading: growth A_u of the unloading-reloading stiffness k_u = k0 + A_u*z_u with the remembered sinkage z_u (k0 + A_u > 0); read when soil.name = custom",
        |c| c.soil.reload_au
    ),
];

// Contact block: fixed-position variables first, then the Reals.
const MODEL: u32 = 0;
const QUADRATURE: u32 = 1;
const PLUGIN_PATH: u32 = 2;
const PLUGIN_P: u32 = 3;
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
    /// Informational messages for the host's log (fmi2OK, logEvents): the
    /// contact plugin's slot table under `contact.model = plugin`.
    pub events: Vec<String>,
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
        if causality == Causality::Parameter {
            v = v.range(p.range.0, p.range.1);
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
            description: "Soil of the soil library (models/soils.toml), or custom",
            items: std::iter::once(EnumItem {
                name: "custom",
                value: CUSTOM_SOIL,
                description: "The soil.* parameters as given (their start values are the FMU's default library soil)",
            })
            .chain(soil::library().iter().enumerate().map(|(i, s)| EnumItem {
                // The description is built once per process (OnceLock'd by
                // every FMU); EnumItem holds 'static text.
                name: Box::leak(s.key.clone().into_boxed_str()),
                value: i as i32 + 1,
                description: Box::leak(format!("{} ({})", s.name, s.source).into_boxed_str()),
            }))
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
            .describe("Soil of the terramechanics models: a library soil, used as the library gives it, or custom (0), which uses the soil.* parameters as given")];
        push_reals(
            &mut vars,
            self.base + SOIL_REAL,
            SOIL_REALS,
            &defaults,
            Parameter,
            None,
            None,
        );
        const USED: [&str; 11] = [
            "soil.used.n",
            "soil.used.kc",
            "soil.used.kphi",
            "soil.used.cohesion",
            "soil.used.friction_angle",
            "soil.used.shear_modulus",
            "soil.used.a0",
            "soil.used.a1",
            "soil.used.rear_angle_ratio",
            "soil.used.reload_k0",
            "soil.used.reload_au",
        ];
        push_reals(
            &mut vars,
            self.base + SOIL_USED,
            SOIL_REALS,
            &defaults,
            CalculatedParameter,
            Some(&USED),
            Some(
                "Soil parameter actually used: the library value of soil.name, or the soil.* value under custom",
            ),
        );
        debug_assert_eq!(vars.len() as u32, SOIL_COUNT);
        vars
    }

    /// The soil: the library entry of `soil.name` as the library gives it,
    /// or, under `custom`, the `soil.*` parameters as given.
    pub fn read(&self, values: &Values) -> Result<Soil, ModelError> {
        let index = values.integer(self.base + SOIL_NAME);
        let mut config = ContactConfig::default();
        if index == CUSTOM_SOIL {
            for (i, p) in SOIL_REALS.iter().enumerate() {
                (p.set)(&mut config, values.real(self.base + SOIL_REAL + i as u32));
            }
        } else {
            config.soil = library_soil(index)
                .ok_or_else(|| ModelError::out_of_range("soil.name", index, "not a Soil item"))?
                .soil;
        }
        config
            .soil
            .validate()
            .map_err(|e| ModelError::Invalid(format!("soil.{e}")))?;
        Ok(config.soil)
    }

    /// The value references of the block's parameters (`soil.name` and the
    /// `soil.*` values; not the calculated `soil.used.*`).
    pub fn inputs(&self) -> std::ops::Range<ValueRef> {
        self.base + SOIL_NAME..self.base + SOIL_USED
    }

    /// Warnings for settings that have no effect: a `soil.*` value that
    /// differs from its declared start while `soil.name` is a library soil.
    /// Value-based, so a host that writes every start value gets none.
    pub fn notices(&self, values: &Values, description: &fmi2::ModelDescription) -> Vec<String> {
        let index = values.integer(self.base + SOIL_NAME);
        if index == CUSTOM_SOIL {
            return Vec::new();
        }
        let name = library_soil(index).map_or("?", |s| s.key.as_str());
        changed_from_start(values, description, self.base + SOIL_REAL, SOIL_REALS.len())
            .into_iter()
            .map(|(var, x)| {
                format!(
                    "{var} = {x} is ignored: soil.name = {name} ({index}) is a library soil, used as the library gives it; choose soil.name = custom ({CUSTOM_SOIL}) to use the soil.* parameters"
                )
            })
            .collect()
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

    /// The value references of the block's variables.
    pub fn vrs(&self) -> std::ops::Range<ValueRef> {
        self.base..self.base + CONTACT_COUNT
    }

    /// Warnings for settings that have no effect under the chosen contact
    /// law: every `contact.*` variable whose value differs from its declared
    /// start but which the law does not read ([`reads`]), and, when `soil` is
    /// given, the soil (a `soil.name` or `soil.*` value differing from its
    /// start) under a rigid-ground law. Value-based: writing every start
    /// value gives no warning.
    pub fn notices(
        &self,
        values: &Values,
        description: &fmi2::ModelDescription,
        soil: Option<&SoilBlock>,
    ) -> Vec<String> {
        let value = values.integer(self.base + MODEL);
        let Some(choice) = ContactChoice::from_value(value) else {
            return Vec::new();
        };
        let law = choice_name(choice);
        let mut out: Vec<String> = self
            .vrs()
            .filter_map(|vr| description.variable(vr))
            .filter(|var| !reads(choice, var.name) && !values.holds(var.vr, &var.start))
            .map(|var| {
                format!(
                    "{} = {} is ignored: contact.model = {law} ({value}) does not read it",
                    var.name,
                    show(values.get(var.vr).as_ref())
                )
            })
            .collect();
        if let Some(soil) = soil
            && !reads(choice, "soil.name")
        {
            let changed = changed_from_start_in(values, description, soil.inputs());
            if !changed.is_empty() {
                out.push(format!(
                    "{} ignored: contact.model = {law} ({value}) runs on rigid ground and reads no soil; only bekker_wong ({}) uses soil.*",
                    changed.join(", "),
                    ContactChoice::BekkerWong as i32
                ));
            }
        }
        out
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
                .describe("Gauss-Legendre points per stress region of the Wong-Reece contact arc, in a variable graded towards the stress edges (default 6: within 1e-4 of W of a fine reference on every library soil; raise it for strong braking with sinkage past half the radius)"),
            Variable::string(b + PLUGIN_PATH, "contact.plugin.path", Parameter, &plugin_default_path(defaults))
                .describe("Contact plugin shared library (ABI v2, crates/contact-plugin/include/rover_contact.h): an absolute path, a path relative to the FMU's resources/, or a library name without prefix and suffix (contact_plugin_example = libcontact_plugin_example.so, contact_plugin_example.dll, libcontact_plugin_example.dylib in resources/)"),
        ];
        for (i, name) in SLOT_NAMES.iter().enumerate() {
            vars.push(
                Variable::real(b + PLUGIN_P + i as u32, name, Parameter, "1", 0.0).describe(
                    "Contact plugin parameter slot: slot pK is the plugin's declared parameter K-1 (name, unit and range are declared by the plugin and logged at initialization); if every slot is 0 the plugin runs on its declared defaults, otherwise each declared slot is passed as given and undeclared slots must be 0",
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

    /// Reads the block into a configuration on `soil`. Under
    /// `contact.model = plugin` the plugin is opened and the slots are
    /// mapped to its declared parameters and checked ([`ContactBlock::plugin`]).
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
        config.plugin = match self.plugin(values, env, choice)? {
            Some(setup) => setup.config,
            None => PluginConfig::default(),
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
        let events = self
            .plugin(values, env, config.choice)?
            .map(|setup| setup.table)
            .into_iter()
            .collect();
        Ok(BuiltContact {
            model,
            config,
            events,
        })
    }

    /// Under `contact.model = plugin`: the plugin `contact.plugin.path`
    /// names and the declared parameters the slots give it, checked
    /// ([`plugin`](crate::plugin) module docs); `None` under another law.
    pub fn plugin(
        &self,
        values: &Values,
        env: &Environment,
        choice: ContactChoice,
    ) -> Result<Option<PluginSetup>, ModelError> {
        if choice != ContactChoice::Plugin {
            return Ok(None);
        }
        let slots: [f64; PLUGIN_PARAMETERS] =
            std::array::from_fn(|k| values.real(self.base + PLUGIN_P + k as u32));
        plugin::configure(
            values.string(self.base + PLUGIN_PATH),
            env.resource_dir.as_deref(),
            &slots,
        )
        .map(Some)
    }
}

/// Every warning of [`ContactBlock::notices`] and [`SoilBlock::notices`] for
/// an FMU with these blocks (the soil block's own warnings only when the
/// chosen law reads the soil, or when there is no contact block, as in the
/// tracked vehicle).
pub fn notices(
    values: &Values,
    description: &fmi2::ModelDescription,
    contact: Option<&ContactBlock>,
    soil: Option<&SoilBlock>,
) -> Vec<String> {
    let mut out = contact.map_or_else(Vec::new, |c| c.notices(values, description, soil));
    let soil_read = contact.is_none_or(|c| {
        ContactChoice::from_value(values.integer(c.model_vr()))
            .is_some_and(|choice| reads(choice, "soil.name"))
    });
    if soil_read && let Some(s) = soil {
        out.extend(s.notices(values, description));
    }
    out
}

/// An Enumeration type whose items are `items` (name, description) with the
/// values 1, 2, ... in order.
pub fn enum_type(
    name: &'static str,
    description: &'static str,
    items: &[(&'static str, &'static str)],
) -> EnumType {
    EnumType {
        name,
        description,
        items: items
            .iter()
            .enumerate()
            .map(|(i, (name, description))| EnumItem {
                name,
                value: i as i32 + 1,
                description,
            })
            .collect(),
    }
}

/// `name = value` of every variable in `vrs` whose value differs from its
/// declared start (for warnings about settings that have no effect).
pub fn changed_from_start_in(
    values: &Values,
    description: &fmi2::ModelDescription,
    vrs: std::ops::Range<ValueRef>,
) -> Vec<String> {
    vrs.filter_map(|vr| description.variable(vr))
        .filter(|var| !values.holds(var.vr, &var.start))
        .map(|var| format!("{} = {}", var.name, show(values.get(var.vr).as_ref())))
        .collect()
}

/// Whether the contact law `choice` reads the parameter `name` (a
/// `contact.*` or `soil.*` name). The one place that says which settings
/// each law uses; the README's table lists the same.
pub fn reads(choice: ContactChoice, name: &str) -> bool {
    use ContactChoice::*;
    let rigid = matches!(choice, Coulomb | Pacejka | Yoshida);
    match name {
        "contact.model" => true,
        "contact.stiffness" | "contact.damping" => rigid,
        _ if name.starts_with("contact.coulomb.") => choice == Coulomb,
        _ if name.starts_with("contact.pacejka.") => choice == Pacejka,
        _ if name.starts_with("contact.yoshida.") => choice == Yoshida,
        _ if name.starts_with("contact.bekker.") => choice == BekkerWong,
        _ if name.starts_with("contact.plugin.") => choice == Plugin,
        _ if name.starts_with("soil.") => choice == BekkerWong,
        _ => true,
    }
}

fn choice_name(choice: ContactChoice) -> &'static str {
    ContactChoice::ALL
        .iter()
        .find(|(c, _, _)| *c == choice)
        .map_or("?", |(_, n, _)| n)
}

fn show(value: Option<&fmi2::Value>) -> String {
    match value {
        Some(fmi2::Value::Real(x)) => x.to_string(),
        Some(fmi2::Value::Integer(x)) => x.to_string(),
        Some(fmi2::Value::Boolean(x)) => x.to_string(),
        Some(fmi2::Value::String(x)) => format!("\"{x}\""),
        None => "?".into(),
    }
}

/// The Real parameters `base .. base + len` whose value differs from the
/// declared start, with their names and values.
fn changed_from_start(
    values: &Values,
    description: &fmi2::ModelDescription,
    base: ValueRef,
    len: usize,
) -> Vec<(&'static str, f64)> {
    (base..base + len as u32)
        .filter_map(|vr| {
            let var = description.variable(vr)?;
            let x = values.real(vr);
            match var.start {
                fmi2::Value::Real(start) if start.to_bits() != x.to_bits() => Some((var.name, x)),
                _ => None,
            }
        })
        .collect()
}

fn plugin_default_path(defaults: &ContactConfig) -> String {
    if defaults.plugin.path.as_os_str().is_empty() {
        DEFAULT_PLUGIN.to_owned()
    } else {
        defaults.plugin.path.to_string_lossy().into_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_library_soil_is_an_enumeration_item() {
        let e = &SoilBlock::enums()[0];
        assert_eq!(e.items.len(), soil::library().len() + 1);
        assert_eq!(e.items[0].name, "custom");
        assert_eq!(e.items[1].name, "dry_sand");
    }
}

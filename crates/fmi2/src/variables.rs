//! The variable table: one list per model that drives get/set dispatch, the
//! generated modelDescription.xml and the documentation page.

use serde::{Deserialize, Serialize};

/// Value reference of a variable. In this layer value references are the
/// variable's position in the table (0, 1, 2, …), checked by
/// [`crate::ModelDescription::new`].
pub type ValueRef = u32;

/// FMI 2.0 causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set by the user before or (tunable) during the simulation.
    Parameter,
    /// Computed from parameters during initialization.
    CalculatedParameter,
    /// Set by the master at every communication point.
    Input,
    /// Computed by the FMU.
    Output,
    /// Internal value made visible for inspection.
    Local,
}

/// FMI 2.0 variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Never changes.
    Constant,
    /// Fixed after initialization.
    Fixed,
    /// May change between communication steps (parameters).
    Tunable,
    /// Changes only at communication points (discrete inputs/outputs).
    Discrete,
    /// Changes continuously.
    Continuous,
}

/// The type of a variable, with its type-specific attributes.
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    /// fmi2Real with unit, optional display unit and range.
    Real {
        /// Unit name; must be one of [`crate::units::UNITS`].
        unit: &'static str,
        /// Display unit (e.g. "deg" for a "rad" variable), declared with its unit.
        display_unit: Option<&'static str>,
        /// Minimum allowed value.
        min: Option<f64>,
        /// Maximum allowed value.
        max: Option<f64>,
    },
    /// fmi2Integer with range.
    Integer {
        /// Minimum allowed value.
        min: Option<i32>,
        /// Maximum allowed value.
        max: Option<i32>,
    },
    /// fmi2Boolean.
    Boolean,
    /// fmi2String.
    String,
    /// An Enumeration declared in TypeDefinitions (set/get as fmi2Integer).
    Enumeration {
        /// Name of the [`EnumType`].
        type_name: &'static str,
    },
}

/// A start value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Value {
    /// fmi2Real.
    Real(f64),
    /// fmi2Integer or an Enumeration.
    Integer(i32),
    /// fmi2Boolean.
    Boolean(bool),
    /// fmi2String.
    String(String),
}

/// One scalar variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Value reference (= position in the table).
    pub vr: ValueRef,
    /// Structured name, e.g. `wheel.radius`.
    pub name: &'static str,
    /// What the variable means, with its sign convention and source.
    pub description: &'static str,
    /// FMI causality.
    pub causality: Causality,
    /// FMI variability.
    pub variability: Variability,
    /// Type and type-specific attributes.
    pub kind: Kind,
    /// Start value (required for parameters and inputs; outputs get one too,
    /// used only until the first computation).
    pub start: Value,
    /// Inputs an output depends on directly (direct feedthrough). Outputs only.
    pub depends_on: Vec<ValueRef>,
}

impl Variable {
    fn new(
        vr: ValueRef,
        name: &'static str,
        causality: Causality,
        kind: Kind,
        start: Value,
    ) -> Self {
        let variability = match (&causality, &kind) {
            (Causality::Parameter | Causality::CalculatedParameter, _) => Variability::Fixed,
            (_, Kind::Real { .. }) => Variability::Continuous,
            _ => Variability::Discrete,
        };
        Variable {
            vr,
            name,
            description: "",
            causality,
            variability,
            kind,
            start,
            depends_on: Vec::new(),
        }
    }

    /// A Real variable with a unit.
    pub fn real(
        vr: ValueRef,
        name: &'static str,
        causality: Causality,
        unit: &'static str,
        start: f64,
    ) -> Self {
        Self::new(
            vr,
            name,
            causality,
            Kind::Real {
                unit,
                display_unit: None,
                min: None,
                max: None,
            },
            Value::Real(start),
        )
    }

    /// An Integer variable.
    pub fn integer(vr: ValueRef, name: &'static str, causality: Causality, start: i32) -> Self {
        Self::new(
            vr,
            name,
            causality,
            Kind::Integer {
                min: None,
                max: None,
            },
            Value::Integer(start),
        )
    }

    /// A Boolean variable.
    pub fn boolean(vr: ValueRef, name: &'static str, causality: Causality, start: bool) -> Self {
        Self::new(vr, name, causality, Kind::Boolean, Value::Boolean(start))
    }

    /// A String variable.
    pub fn string(vr: ValueRef, name: &'static str, causality: Causality, start: &str) -> Self {
        Self::new(
            vr,
            name,
            causality,
            Kind::String,
            Value::String(start.to_owned()),
        )
    }

    /// An Enumeration variable of a declared [`EnumType`]; `start` is an item value.
    pub fn enumeration(
        vr: ValueRef,
        name: &'static str,
        causality: Causality,
        type_name: &'static str,
        start: i32,
    ) -> Self {
        Self::new(
            vr,
            name,
            causality,
            Kind::Enumeration { type_name },
            Value::Integer(start),
        )
    }

    /// Sets the description.
    pub fn describe(mut self, description: &'static str) -> Self {
        self.description = description;
        self
    }

    /// Sets the variability (default: parameters fixed, Real signals
    /// continuous, other signals discrete).
    pub fn variability(mut self, variability: Variability) -> Self {
        self.variability = variability;
        self
    }

    /// Makes a parameter tunable (settable between communication steps).
    pub fn tunable(self) -> Self {
        self.variability(Variability::Tunable)
    }

    /// Sets the allowed range of a Real (both bounds inclusive).
    pub fn range(mut self, lo: f64, hi: f64) -> Self {
        if let Kind::Real { min, max, .. } = &mut self.kind {
            *min = Some(lo);
            *max = Some(hi);
        }
        self
    }

    /// Sets the minimum of a Real.
    pub fn min(mut self, lo: f64) -> Self {
        if let Kind::Real { min, .. } = &mut self.kind {
            *min = Some(lo);
        }
        self
    }

    /// Sets the maximum of a Real.
    pub fn max(mut self, hi: f64) -> Self {
        if let Kind::Real { max, .. } = &mut self.kind {
            *max = Some(hi);
        }
        self
    }

    /// Sets the range of an Integer.
    pub fn int_range(mut self, lo: i32, hi: i32) -> Self {
        if let Kind::Integer { min, max } = &mut self.kind {
            *min = Some(lo);
            *max = Some(hi);
        }
        self
    }

    /// Sets the display unit of a Real (e.g. "deg").
    pub fn display(mut self, unit: &'static str) -> Self {
        if let Kind::Real { display_unit, .. } = &mut self.kind {
            *display_unit = Some(unit);
        }
        self
    }

    /// Declares the inputs an output depends on directly.
    pub fn depends_on(mut self, inputs: &[ValueRef]) -> Self {
        self.depends_on = inputs.to_vec();
        self
    }

    /// The FMI type name of this variable's storage ("Real", "Integer", …).
    pub fn type_name(&self) -> &'static str {
        match self.kind {
            Kind::Real { .. } => "Real",
            Kind::Integer { .. } => "Integer",
            Kind::Boolean => "Boolean",
            Kind::String => "String",
            Kind::Enumeration { .. } => "Enumeration",
        }
    }
}

/// One item of an Enumeration.
#[derive(Debug, Clone, PartialEq)]
pub struct EnumItem {
    /// Item name (an identifier).
    pub name: &'static str,
    /// Item value (as set through fmi2SetInteger).
    pub value: i32,
    /// What the item means.
    pub description: &'static str,
}

/// An Enumeration type for TypeDefinitions.
#[derive(Debug, Clone, PartialEq)]
pub struct EnumType {
    /// Type name.
    pub name: &'static str,
    /// What the type chooses.
    pub description: &'static str,
    /// The items.
    pub items: Vec<EnumItem>,
}

impl EnumType {
    /// Whether `value` is one of the items.
    pub fn contains(&self, value: i32) -> bool {
        self.items.iter().any(|i| i.value == value)
    }
}

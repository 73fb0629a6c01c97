//! Typed FMI 2.0 `modelDescription.xml`, parsed with quick-xml.
//!
//! [`ModelDescription::parse`] reads the XML text into plain Rust structs.
//! Attribute values that depend on the variable type (`start`, `min`, `max`,
//! `nominal`) are kept as the text of the XML; [`crate::value`] turns them into
//! typed values. Annotations (`<VendorAnnotations>`, `<Annotations>`) are skipped.

use std::collections::HashMap;

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

use crate::error::{Error, Result};

/// The root element `<fmiModelDescription>` and everything below it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelDescription {
    /// `fmiVersion`, e.g. "2.0".
    pub fmi_version: String,
    /// `modelName`.
    pub model_name: String,
    /// `guid`.
    pub guid: String,
    /// `description`.
    pub description: Option<String>,
    /// `author`.
    pub author: Option<String>,
    /// `version` (of the model).
    pub version: Option<String>,
    /// `copyright`.
    pub copyright: Option<String>,
    /// `license`.
    pub license: Option<String>,
    /// `generationTool`.
    pub generation_tool: Option<String>,
    /// `generationDateAndTime`.
    pub generation_date_and_time: Option<String>,
    /// `variableNamingConvention` ("flat" when absent).
    pub variable_naming_convention: Option<String>,
    /// `numberOfEventIndicators`.
    pub number_of_event_indicators: Option<u32>,
    /// `<CoSimulation>`, when present.
    pub co_simulation: Option<CoSimulation>,
    /// `modelIdentifier` of `<ModelExchange>`, when present.
    pub model_exchange_identifier: Option<String>,
    /// `<UnitDefinitions>`.
    pub unit_definitions: Vec<Unit>,
    /// `<TypeDefinitions>`.
    pub type_definitions: Vec<SimpleType>,
    /// `<LogCategories>`.
    pub log_categories: Vec<LogCategory>,
    /// `<DefaultExperiment>`, when present.
    pub default_experiment: Option<DefaultExperiment>,
    /// `<ModelVariables>` in document order (index `i` is the 1-based index `i + 1`).
    pub model_variables: Vec<ScalarVariable>,
    /// `<ModelStructure>`.
    pub model_structure: ModelStructure,
}

/// The `<CoSimulation>` element: identifier and capability flags.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CoSimulation {
    /// `modelIdentifier`: the shared library's base name.
    pub model_identifier: String,
    /// `needsExecutionTool`.
    pub needs_execution_tool: bool,
    /// `canHandleVariableCommunicationStepSize`.
    pub can_handle_variable_communication_step_size: bool,
    /// `canInterpolateInputs`.
    pub can_interpolate_inputs: bool,
    /// `maxOutputDerivativeOrder`.
    pub max_output_derivative_order: u32,
    /// `canRunAsynchronuously` (sic, as in the standard).
    pub can_run_asynchronuously: bool,
    /// `canBeInstantiatedOnlyOncePerProcess`.
    pub can_be_instantiated_only_once_per_process: bool,
    /// `canNotUseMemoryManagementFunctions`.
    pub can_not_use_memory_management_functions: bool,
    /// `canGetAndSetFMUstate`.
    pub can_get_and_set_fmu_state: bool,
    /// `canSerializeFMUstate`.
    pub can_serialize_fmu_state: bool,
    /// `providesDirectionalDerivative`.
    pub provides_directional_derivative: bool,
}

/// `<DefaultExperiment>`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DefaultExperiment {
    /// `startTime`.
    pub start_time: Option<f64>,
    /// `stopTime`.
    pub stop_time: Option<f64>,
    /// `tolerance`.
    pub tolerance: Option<f64>,
    /// `stepSize`.
    pub step_size: Option<f64>,
}

/// A `<Unit>` of `<UnitDefinitions>`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Unit {
    /// `name`, e.g. "m/s".
    pub name: String,
    /// `<BaseUnit>`, when given.
    pub base_unit: Option<BaseUnit>,
    /// `<DisplayUnit>` children.
    pub display_units: Vec<DisplayUnit>,
}

/// `<BaseUnit>`: exponents of the SI base units, factor and offset.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseUnit {
    /// Exponent of kilogram.
    pub kg: i32,
    /// Exponent of metre.
    pub m: i32,
    /// Exponent of second.
    pub s: i32,
    /// Exponent of ampere.
    pub a: i32,
    /// Exponent of kelvin.
    pub k: i32,
    /// Exponent of mole.
    pub mol: i32,
    /// Exponent of candela.
    pub cd: i32,
    /// Exponent of radian.
    pub rad: i32,
    /// `factor` (default 1).
    pub factor: f64,
    /// `offset` (default 0).
    pub offset: f64,
}

/// `<DisplayUnit>`.
#[derive(Debug, Clone, PartialEq)]
pub struct DisplayUnit {
    /// `name`.
    pub name: String,
    /// `factor` (default 1).
    pub factor: f64,
    /// `offset` (default 0).
    pub offset: f64,
}

/// A `<SimpleType>` of `<TypeDefinitions>`.
#[derive(Debug, Clone, PartialEq)]
pub struct SimpleType {
    /// `name`.
    pub name: String,
    /// `description`.
    pub description: Option<String>,
    /// The type element and its attributes.
    pub kind: SimpleTypeKind,
}

/// The type element inside a `<SimpleType>`.
#[derive(Debug, Clone, PartialEq)]
pub enum SimpleTypeKind {
    /// `<Real>`.
    Real {
        /// `quantity`.
        quantity: Option<String>,
        /// `unit`.
        unit: Option<String>,
        /// `displayUnit`.
        display_unit: Option<String>,
        /// `min`.
        min: Option<String>,
        /// `max`.
        max: Option<String>,
        /// `nominal`.
        nominal: Option<String>,
    },
    /// `<Integer>`.
    Integer {
        /// `quantity`.
        quantity: Option<String>,
        /// `min`.
        min: Option<String>,
        /// `max`.
        max: Option<String>,
    },
    /// `<Boolean>`.
    Boolean,
    /// `<String>`.
    String,
    /// `<Enumeration>` with its items.
    Enumeration {
        /// `quantity`.
        quantity: Option<String>,
        /// `<Item>` children.
        items: Vec<EnumerationItem>,
    },
}

/// An `<Item>` of an `<Enumeration>`.
#[derive(Debug, Clone, PartialEq)]
pub struct EnumerationItem {
    /// `name`.
    pub name: String,
    /// `value`.
    pub value: i32,
    /// `description`.
    pub description: Option<String>,
}

/// A `<Category>` of `<LogCategories>`.
#[derive(Debug, Clone, PartialEq)]
pub struct LogCategory {
    /// `name`.
    pub name: String,
    /// `description`.
    pub description: Option<String>,
}

/// The base type of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VariableType {
    /// fmi2Real (f64).
    Real,
    /// fmi2Integer (i32).
    Integer,
    /// fmi2Boolean.
    Boolean,
    /// fmi2String.
    String,
    /// An enumeration, exchanged as fmi2Integer.
    Enumeration,
}

impl VariableType {
    /// The element name in the XML ("Real", ...).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Real => "Real",
            Self::Integer => "Integer",
            Self::Boolean => "Boolean",
            Self::String => "String",
            Self::Enumeration => "Enumeration",
        }
    }
}

/// `causality` of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Causality {
    /// "parameter".
    Parameter,
    /// "calculatedParameter".
    CalculatedParameter,
    /// "input".
    Input,
    /// "output".
    Output,
    /// "local" (the default).
    #[default]
    Local,
    /// "independent".
    Independent,
}

impl Causality {
    /// The attribute text.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Parameter => "parameter",
            Self::CalculatedParameter => "calculatedParameter",
            Self::Input => "input",
            Self::Output => "output",
            Self::Local => "local",
            Self::Independent => "independent",
        }
    }
}

/// `variability` of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Variability {
    /// "constant".
    Constant,
    /// "fixed".
    Fixed,
    /// "tunable".
    Tunable,
    /// "discrete".
    Discrete,
    /// "continuous" (the default).
    #[default]
    Continuous,
}

impl Variability {
    /// The attribute text.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Constant => "constant",
            Self::Fixed => "fixed",
            Self::Tunable => "tunable",
            Self::Discrete => "discrete",
            Self::Continuous => "continuous",
        }
    }
}

/// `initial` of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Initial {
    /// "exact".
    Exact,
    /// "approx".
    Approx,
    /// "calculated".
    Calculated,
}

impl Initial {
    /// The attribute text.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Approx => "approx",
            Self::Calculated => "calculated",
        }
    }
}

/// A `<ScalarVariable>` with the attributes of its type element.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable {
    /// `name`.
    pub name: String,
    /// `valueReference`.
    pub value_reference: u32,
    /// `description`.
    pub description: Option<String>,
    /// `causality`.
    pub causality: Causality,
    /// `variability`.
    pub variability: Variability,
    /// `initial` as written (None when absent).
    pub initial: Option<Initial>,
    /// `canHandleMultipleSetPerTimeInstant`.
    pub can_handle_multiple_set_per_time_instant: Option<bool>,
    /// The type element (Real, Integer, Boolean, String, Enumeration).
    pub var_type: VariableType,
    /// `declaredType`.
    pub declared_type: Option<String>,
    /// `quantity`.
    pub quantity: Option<String>,
    /// `unit` (Real only).
    pub unit: Option<String>,
    /// `displayUnit` (Real only).
    pub display_unit: Option<String>,
    /// `relativeQuantity` (Real only).
    pub relative_quantity: bool,
    /// `start`, as written.
    pub start: Option<String>,
    /// `min`, as written.
    pub min: Option<String>,
    /// `max`, as written.
    pub max: Option<String>,
    /// `nominal`, as written (Real only).
    pub nominal: Option<String>,
    /// `unbounded` (Real only).
    pub unbounded: bool,
    /// `derivative`: 1-based index of the state this is the derivative of.
    pub derivative: Option<u32>,
    /// `reinit` (Real only).
    pub reinit: bool,
}

/// `<ModelStructure>`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelStructure {
    /// `<Outputs>`.
    pub outputs: Vec<Unknown>,
    /// `<Derivatives>`.
    pub derivatives: Vec<Unknown>,
    /// `<InitialUnknowns>`.
    pub initial_unknowns: Vec<Unknown>,
}

/// An `<Unknown>` of the model structure.
#[derive(Debug, Clone, PartialEq)]
pub struct Unknown {
    /// `index`: 1-based index into `ModelVariables`.
    pub index: u32,
    /// `dependencies` (None when the attribute is absent: depends on everything).
    pub dependencies: Option<Vec<u32>>,
    /// `dependenciesKind`, one per dependency.
    pub dependencies_kind: Option<Vec<String>>,
}

impl ModelDescription {
    /// Parses the text of a modelDescription.xml.
    pub fn parse(xml: &str) -> Result<Self> {
        Parser::new(xml).run()
    }

    /// The variable with this name.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.model_variables.iter().find(|v| v.name == name)
    }

    /// The variable with this 1-based index (as used by `<Unknown index=..>`).
    pub fn variable_by_index(&self, index: u32) -> Option<&ScalarVariable> {
        let i = usize::try_from(index).ok()?.checked_sub(1)?;
        self.model_variables.get(i)
    }

    /// The `<SimpleType>` a variable's `declaredType` names.
    pub fn declared_type(&self, variable: &ScalarVariable) -> Option<&SimpleType> {
        let name = variable.declared_type.as_deref()?;
        self.type_definitions.iter().find(|t| t.name == name)
    }

    /// The enumeration items of an Enumeration variable (empty for other types).
    pub fn enumeration_items(&self, variable: &ScalarVariable) -> &[EnumerationItem] {
        match self.declared_type(variable).map(|t| &t.kind) {
            Some(SimpleTypeKind::Enumeration { items, .. }) => items,
            _ => &[],
        }
    }

    /// The unit of a Real variable: its own `unit` or that of its declared type.
    pub fn unit_of<'a>(&'a self, variable: &'a ScalarVariable) -> Option<&'a str> {
        if let Some(u) = variable.unit.as_deref() {
            return Some(u);
        }
        match self.declared_type(variable).map(|t| &t.kind) {
            Some(SimpleTypeKind::Real { unit, .. }) => unit.as_deref(),
            _ => None,
        }
    }

    /// The variables listed in `<ModelStructure><Outputs>`, or (when that list is
    /// empty) every variable with causality output, in document order.
    pub fn outputs(&self) -> Vec<&ScalarVariable> {
        let listed: Vec<&ScalarVariable> = self
            .model_structure
            .outputs
            .iter()
            .filter_map(|u| self.variable_by_index(u.index))
            .collect();
        if listed.is_empty() {
            self.model_variables
                .iter()
                .filter(|v| v.causality == Causality::Output)
                .collect()
        } else {
            listed
        }
    }
}

type Attrs = HashMap<String, String>;

struct Parser<'x> {
    reader: Reader<&'x [u8]>,
    md: ModelDescription,
    stack: Vec<String>,
    skip_depth: usize,
    seen_root: bool,
    pending_type_missing: bool,
}

impl<'x> Parser<'x> {
    fn new(xml: &'x str) -> Self {
        let mut reader = Reader::from_str(xml);
        reader.config_mut().trim_text(true);
        Self {
            reader,
            md: ModelDescription::default(),
            stack: Vec::new(),
            skip_depth: 0,
            seen_root: false,
            pending_type_missing: false,
        }
    }

    fn err(&self, message: impl Into<String>) -> Error {
        Error::ModelDescription {
            message: message.into(),
            position: self.reader.buffer_position(),
        }
    }

    fn run(mut self) -> Result<ModelDescription> {
        loop {
            let event = self
                .reader
                .read_event()
                .map_err(|e| Error::ModelDescription {
                    message: format!("XML syntax error: {e}"),
                    position: self.reader.error_position(),
                })?;
            match event {
                Event::Start(e) => {
                    let name = e.local_name().as_ref().to_owned();
                    if self.skip_depth > 0 || name == "VendorAnnotations" || name == "Annotations" {
                        self.skip_depth += 1;
                    } else {
                        let attrs = self.attrs(&e)?;
                        self.element(&name, &attrs)?;
                    }
                    self.stack.push(name);
                }
                Event::Empty(e) => {
                    let name = e.local_name().as_ref().to_owned();
                    if self.skip_depth == 0 && name != "VendorAnnotations" && name != "Annotations"
                    {
                        let attrs = self.attrs(&e)?;
                        self.element(&name, &attrs)?;
                        self.stack.push(name);
                        self.end_element()?;
                    }
                }
                Event::End(_) => {
                    if self.skip_depth > 0 {
                        self.skip_depth -= 1;
                        self.stack.pop();
                    } else {
                        self.end_element()?;
                    }
                }
                Event::Eof => break,
                _ => {}
            }
        }
        if !self.seen_root {
            return Err(self.err("no <fmiModelDescription> root element"));
        }
        self.validate()?;
        Ok(self.md)
    }

    fn end_element(&mut self) -> Result<()> {
        let name = self.stack.pop().unwrap_or_default();
        if name == "ScalarVariable" && self.pending_type_missing {
            let var = self.md.model_variables.last().map(|v| v.name.clone());
            return Err(self.err(format!(
                "ScalarVariable '{}' has no type element (Real, Integer, Boolean, String or Enumeration)",
                var.unwrap_or_default()
            )));
        }
        Ok(())
    }

    fn attrs(&self, e: &BytesStart<'_>) -> Result<Attrs> {
        let mut out = Attrs::new();
        for a in e.attributes() {
            let a = a.map_err(|err| self.err(format!("bad attribute: {err}")))?;
            let key = a.key.local_name().as_ref().to_owned();
            let value = a
                .normalized_value(XmlVersion::Implicit1_0)
                .map_err(|err| self.err(format!("bad value of attribute '{key}': {err}")))?
                .into_owned();
            out.insert(key, value);
        }
        Ok(out)
    }

    fn parent(&self) -> &str {
        self.stack.last().map(String::as_str).unwrap_or("")
    }

    fn element(&mut self, name: &str, a: &Attrs) -> Result<()> {
        let pos = self.reader.buffer_position();
        let er = move |message: String| Error::ModelDescription {
            message,
            position: pos,
        };
        let parent = self.parent().to_owned();
        match (parent.as_str(), name) {
            ("", "fmiModelDescription") => {
                self.seen_root = true;
                let md = &mut self.md;
                md.fmi_version = req(a, "fmiVersion").map_err(er)?;
                md.model_name = req(a, "modelName").map_err(er)?;
                md.guid = req(a, "guid").map_err(er)?;
                md.description = opt(a, "description");
                md.author = opt(a, "author");
                md.version = opt(a, "version");
                md.copyright = opt(a, "copyright");
                md.license = opt(a, "license");
                md.generation_tool = opt(a, "generationTool");
                md.generation_date_and_time = opt(a, "generationDateAndTime");
                md.variable_naming_convention = opt(a, "variableNamingConvention");
                md.number_of_event_indicators =
                    num::<u32>(a, "numberOfEventIndicators").map_err(er)?;
            }
            ("", other) => {
                return Err(self.err(format!(
                    "root element is <{other}>, expected <fmiModelDescription>"
                )));
            }
            ("fmiModelDescription", "CoSimulation") => {
                let f = |k: &str| flag(a, k).map_err(er);
                let cs = CoSimulation {
                    model_identifier: req(a, "modelIdentifier").map_err(er)?,
                    needs_execution_tool: f("needsExecutionTool")?,
                    can_handle_variable_communication_step_size: f(
                        "canHandleVariableCommunicationStepSize",
                    )?,
                    can_interpolate_inputs: f("canInterpolateInputs")?,
                    max_output_derivative_order: num::<u32>(a, "maxOutputDerivativeOrder")
                        .map_err(er)?
                        .unwrap_or(0),
                    can_run_asynchronuously: f("canRunAsynchronuously")?,
                    can_be_instantiated_only_once_per_process: f(
                        "canBeInstantiatedOnlyOncePerProcess",
                    )?,
                    can_not_use_memory_management_functions: f(
                        "canNotUseMemoryManagementFunctions",
                    )?,
                    can_get_and_set_fmu_state: f("canGetAndSetFMUstate")?,
                    can_serialize_fmu_state: f("canSerializeFMUstate")?,
                    provides_directional_derivative: f("providesDirectionalDerivative")?,
                };
                self.md.co_simulation = Some(cs);
            }
            ("fmiModelDescription", "ModelExchange") => {
                self.md.model_exchange_identifier = Some(req(a, "modelIdentifier").map_err(er)?);
            }
            ("fmiModelDescription", "DefaultExperiment") => {
                let f = |k: &str| num::<f64>(a, k).map_err(er);
                self.md.default_experiment = Some(DefaultExperiment {
                    start_time: f("startTime")?,
                    stop_time: f("stopTime")?,
                    tolerance: f("tolerance")?,
                    step_size: f("stepSize")?,
                });
            }
            ("UnitDefinitions", "Unit") => {
                self.md.unit_definitions.push(Unit {
                    name: req(a, "name").map_err(er)?,
                    base_unit: None,
                    display_units: Vec::new(),
                });
            }
            ("Unit", "BaseUnit") => {
                let i = |k: &str| num::<i32>(a, k).map(|v| v.unwrap_or(0)).map_err(er);
                let base = BaseUnit {
                    kg: i("kg")?,
                    m: i("m")?,
                    s: i("s")?,
                    a: i("A")?,
                    k: i("K")?,
                    mol: i("mol")?,
                    cd: i("cd")?,
                    rad: i("rad")?,
                    factor: num::<f64>(a, "factor").map_err(er)?.unwrap_or(1.0),
                    offset: num::<f64>(a, "offset").map_err(er)?.unwrap_or(0.0),
                };
                if let Some(u) = self.md.unit_definitions.last_mut() {
                    u.base_unit = Some(base);
                }
            }
            ("Unit", "DisplayUnit") => {
                let du = DisplayUnit {
                    name: req(a, "name").map_err(er)?,
                    factor: num::<f64>(a, "factor").map_err(er)?.unwrap_or(1.0),
                    offset: num::<f64>(a, "offset").map_err(er)?.unwrap_or(0.0),
                };
                if let Some(u) = self.md.unit_definitions.last_mut() {
                    u.display_units.push(du);
                }
            }
            ("TypeDefinitions", "SimpleType") => {
                self.md.type_definitions.push(SimpleType {
                    name: req(a, "name").map_err(er)?,
                    description: opt(a, "description"),
                    kind: SimpleTypeKind::String,
                });
            }
            ("SimpleType", kind) => {
                let kind = match kind {
                    "Real" => SimpleTypeKind::Real {
                        quantity: opt(a, "quantity"),
                        unit: opt(a, "unit"),
                        display_unit: opt(a, "displayUnit"),
                        min: opt(a, "min"),
                        max: opt(a, "max"),
                        nominal: opt(a, "nominal"),
                    },
                    "Integer" => SimpleTypeKind::Integer {
                        quantity: opt(a, "quantity"),
                        min: opt(a, "min"),
                        max: opt(a, "max"),
                    },
                    "Boolean" => SimpleTypeKind::Boolean,
                    "String" => SimpleTypeKind::String,
                    "Enumeration" => SimpleTypeKind::Enumeration {
                        quantity: opt(a, "quantity"),
                        items: Vec::new(),
                    },
                    other => {
                        return Err(
                            self.err(format!("unknown type element <{other}> in SimpleType"))
                        );
                    }
                };
                if let Some(t) = self.md.type_definitions.last_mut() {
                    t.kind = kind;
                }
            }
            ("Enumeration", "Item") => {
                let item = EnumerationItem {
                    name: req(a, "name").map_err(er)?,
                    value: num::<i32>(a, "value")
                        .map_err(er)?
                        .ok_or_else(|| self.err("enumeration <Item> without 'value'"))?,
                    description: opt(a, "description"),
                };
                if let Some(SimpleType {
                    kind: SimpleTypeKind::Enumeration { items, .. },
                    ..
                }) = self.md.type_definitions.last_mut()
                {
                    items.push(item);
                }
            }
            ("LogCategories", "Category") => {
                self.md.log_categories.push(LogCategory {
                    name: req(a, "name").map_err(er)?,
                    description: opt(a, "description"),
                });
            }
            ("ModelVariables", "ScalarVariable") => {
                let name = req(a, "name").map_err(er)?;
                let vr = num::<u32>(a, "valueReference")
                    .map_err(|m| self.err(format!("variable '{name}': {m}")))?
                    .ok_or_else(|| self.err(format!("variable '{name}' has no valueReference")))?;
                let causality = match a.get("causality").map(String::as_str) {
                    None | Some("local") => Causality::Local,
                    Some("parameter") => Causality::Parameter,
                    Some("calculatedParameter") => Causality::CalculatedParameter,
                    Some("input") => Causality::Input,
                    Some("output") => Causality::Output,
                    Some("independent") => Causality::Independent,
                    Some(o) => {
                        return Err(self.err(format!("variable '{name}': unknown causality '{o}'")));
                    }
                };
                let variability = match a.get("variability").map(String::as_str) {
                    None | Some("continuous") => Variability::Continuous,
                    Some("constant") => Variability::Constant,
                    Some("fixed") => Variability::Fixed,
                    Some("tunable") => Variability::Tunable,
                    Some("discrete") => Variability::Discrete,
                    Some(o) => {
                        return Err(
                            self.err(format!("variable '{name}': unknown variability '{o}'"))
                        );
                    }
                };
                let initial = match a.get("initial").map(String::as_str) {
                    None => None,
                    Some("exact") => Some(Initial::Exact),
                    Some("approx") => Some(Initial::Approx),
                    Some("calculated") => Some(Initial::Calculated),
                    Some(o) => {
                        return Err(self.err(format!("variable '{name}': unknown initial '{o}'")));
                    }
                };
                let multi = match a.get("canHandleMultipleSetPerTimeInstant") {
                    None => None,
                    Some(_) => Some(flag(a, "canHandleMultipleSetPerTimeInstant").map_err(er)?),
                };
                self.md.model_variables.push(ScalarVariable {
                    name,
                    value_reference: vr,
                    description: opt(a, "description"),
                    causality,
                    variability,
                    initial,
                    can_handle_multiple_set_per_time_instant: multi,
                    var_type: VariableType::Real,
                    declared_type: None,
                    quantity: None,
                    unit: None,
                    display_unit: None,
                    relative_quantity: false,
                    start: None,
                    min: None,
                    max: None,
                    nominal: None,
                    unbounded: false,
                    derivative: None,
                    reinit: false,
                });
                self.pending_type_missing = true;
            }
            ("ScalarVariable", kind) => {
                let var_type = match kind {
                    "Real" => VariableType::Real,
                    "Integer" => VariableType::Integer,
                    "Boolean" => VariableType::Boolean,
                    "String" => VariableType::String,
                    "Enumeration" => VariableType::Enumeration,
                    other => {
                        return Err(
                            self.err(format!("unknown type element <{other}> in ScalarVariable"))
                        );
                    }
                };
                let derivative = num::<u32>(a, "derivative").map_err(er)?;
                let relative_quantity = flag(a, "relativeQuantity").map_err(er)?;
                let unbounded = flag(a, "unbounded").map_err(er)?;
                let reinit = flag(a, "reinit").map_err(er)?;
                if var_type == VariableType::Enumeration && !a.contains_key("declaredType") {
                    return Err(self.err("<Enumeration> variable without declaredType"));
                }
                if let Some(v) = self.md.model_variables.last_mut() {
                    v.var_type = var_type;
                    v.declared_type = opt(a, "declaredType");
                    v.quantity = opt(a, "quantity");
                    v.unit = opt(a, "unit");
                    v.display_unit = opt(a, "displayUnit");
                    v.relative_quantity = relative_quantity;
                    v.start = opt(a, "start");
                    v.min = opt(a, "min");
                    v.max = opt(a, "max");
                    v.nominal = opt(a, "nominal");
                    v.unbounded = unbounded;
                    v.derivative = derivative;
                    v.reinit = reinit;
                }
                self.pending_type_missing = false;
            }
            (list @ ("Outputs" | "Derivatives" | "InitialUnknowns"), "Unknown") => {
                let index = num::<u32>(a, "index")
                    .map_err(er)?
                    .ok_or_else(|| self.err("<Unknown> without 'index'"))?;
                let dependencies = match a.get("dependencies") {
                    None => None,
                    Some(text) => Some(
                        text.split_whitespace()
                            .map(|t| {
                                t.parse::<u32>().map_err(|_| {
                                    self.err(format!("bad index '{t}' in dependencies"))
                                })
                            })
                            .collect::<Result<Vec<u32>>>()?,
                    ),
                };
                let dependencies_kind = a
                    .get("dependenciesKind")
                    .map(|t| t.split_whitespace().map(str::to_owned).collect::<Vec<_>>());
                let u = Unknown {
                    index,
                    dependencies,
                    dependencies_kind,
                };
                let ms = &mut self.md.model_structure;
                match list {
                    "Outputs" => ms.outputs.push(u),
                    "Derivatives" => ms.derivatives.push(u),
                    _ => ms.initial_unknowns.push(u),
                }
            }
            _ => {}
        }
        Ok(())
    }

    fn validate(&self) -> Result<()> {
        let md = &self.md;
        if !md.fmi_version.starts_with("2.") {
            return Err(self.err(format!(
                "fmiVersion is '{}', only FMI 2.0 is supported",
                md.fmi_version
            )));
        }
        let n = md.model_variables.len();
        let lists = [
            ("Outputs", &md.model_structure.outputs),
            ("Derivatives", &md.model_structure.derivatives),
            ("InitialUnknowns", &md.model_structure.initial_unknowns),
        ];
        for (list, unknowns) in lists {
            for u in unknowns {
                let in_range = |i: u32| i >= 1 && (i as usize) <= n;
                if !in_range(u.index) {
                    return Err(self.err(format!(
                        "<{list}><Unknown index=\"{}\"> is outside 1..={n}",
                        u.index
                    )));
                }
                if let Some(bad) = u.dependencies.iter().flatten().find(|&&d| !in_range(d)) {
                    return Err(self.err(format!(
                        "<{list}><Unknown index=\"{}\"> depends on index {bad}, outside 1..={n}",
                        u.index
                    )));
                }
            }
        }
        let mut names = std::collections::HashSet::new();
        for v in &md.model_variables {
            if !names.insert(v.name.as_str()) {
                return Err(self.err(format!("duplicate variable name '{}'", v.name)));
            }
            if let Some(t) = &v.declared_type
                && !md.type_definitions.iter().any(|s| &s.name == t)
            {
                return Err(self.err(format!(
                    "variable '{}' has declaredType '{t}', which is not in TypeDefinitions",
                    v.name
                )));
            }
        }
        Ok(())
    }
}

fn req(a: &Attrs, key: &str) -> std::result::Result<String, String> {
    a.get(key)
        .cloned()
        .ok_or_else(|| format!("missing required attribute '{key}'"))
}

fn opt(a: &Attrs, key: &str) -> Option<String> {
    a.get(key).cloned()
}

fn flag(a: &Attrs, key: &str) -> std::result::Result<bool, String> {
    match a.get(key).map(|s| s.trim()) {
        None => Ok(false),
        Some("true" | "1") => Ok(true),
        Some("false" | "0") => Ok(false),
        Some(o) => Err(format!(
            "attribute '{key}' is '{o}', expected true or false"
        )),
    }
}

fn num<T: std::str::FromStr>(a: &Attrs, key: &str) -> std::result::Result<Option<T>, String> {
    match a.get(key) {
        None => Ok(None),
        Some(s) => s
            .trim()
            .parse::<T>()
            .map(Some)
            .map_err(|_| format!("attribute '{key}' has invalid value '{s}'")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FULL: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Full &amp; Complete" guid="{abc}"
    description="covers every element" author="me" version="1.2" generationTool="hand"
    variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="full_me"/>
  <CoSimulation modelIdentifier="full" canHandleVariableCommunicationStepSize="true"
      canGetAndSetFMUstate="true" canSerializeFMUstate="1" maxOutputDerivativeOrder="2"
      canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/><DisplayUnit name="rpm" factor="9.549296585513721"/></Unit>
    <Unit name="degC"><BaseUnit K="1" offset="273.15"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="AngularVelocity" description="spin"><Real quantity="AngularVelocity" unit="rad/s" min="-100" max="100"/></SimpleType>
    <SimpleType name="Count"><Integer min="0" max="10"/></SimpleType>
    <SimpleType name="Soil"><Enumeration><Item name="sand" value="1" description="dry sand"/><Item name="clay" value="2"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <LogCategories><Category name="logAll" description="everything"/><Category name="logEvents"/></LogCategories>
  <DefaultExperiment startTime="0.5" stopTime="10" tolerance="1e-6" stepSize="1e-3"/>
  <VendorAnnotations><Tool name="x"><ScalarVariable name="ghost" valueReference="99"><Real/></ScalarVariable></Tool></VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="omega" valueReference="1" causality="input" description="wheel speed &lt;in&gt;"><Real declaredType="AngularVelocity" start="1.5"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="2" causality="parameter" variability="fixed" initial="exact"><Integer declaredType="Count" start="3" min="1" max="5"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="3" causality="input" variability="discrete"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="tag" valueReference="4" causality="parameter" variability="tunable" initial="exact"><String start="hello"/></ScalarVariable>
    <ScalarVariable name="soil" valueReference="5" causality="parameter" variability="fixed"><Enumeration declaredType="Soil" start="2"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="6" causality="output" initial="approx"><Real unit="rad/s" start="0" nominal="2"/>
      <Annotations><Tool name="y"/></Annotations></ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="7" causality="local" initial="calculated"><Real derivative="7"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="8" causality="calculatedParameter" variability="tunable"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="7" dependencies="2 4" dependenciesKind="dependent discrete"/></Outputs>
    <Derivatives><Unknown index="8"/></Derivatives>
    <InitialUnknowns><Unknown index="7" dependencies=""/><Unknown index="9" dependencies="3"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn parses_every_element_kind() {
        let md = ModelDescription::parse(FULL).unwrap();
        assert_eq!(md.fmi_version, "2.0");
        assert_eq!(md.model_name, "Full & Complete");
        assert_eq!(md.guid, "{abc}");
        assert_eq!(md.description.as_deref(), Some("covers every element"));
        assert_eq!(md.author.as_deref(), Some("me"));
        assert_eq!(md.variable_naming_convention.as_deref(), Some("structured"));
        assert_eq!(md.model_exchange_identifier.as_deref(), Some("full_me"));
        let cs = md.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, "full");
        assert!(cs.can_handle_variable_communication_step_size);
        assert!(cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state);
        assert!(cs.can_not_use_memory_management_functions);
        assert!(!cs.can_interpolate_inputs && !cs.needs_execution_tool);
        assert_eq!(cs.max_output_derivative_order, 2);

        assert_eq!(md.unit_definitions.len(), 2);
        let rps = &md.unit_definitions[0];
        let base = rps.base_unit.as_ref().unwrap();
        assert_eq!((base.s, base.rad, base.m, base.factor), (-1, 1, 0, 1.0));
        assert_eq!(rps.display_units[0].name, "rpm");
        assert_eq!(
            md.unit_definitions[1].base_unit.as_ref().unwrap().offset,
            273.15
        );

        assert_eq!(md.type_definitions.len(), 3);
        assert!(matches!(&md.type_definitions[0].kind,
            SimpleTypeKind::Real { unit: Some(u), min: Some(lo), .. } if u == "rad/s" && lo == "-100"));
        assert!(
            matches!(&md.type_definitions[1].kind, SimpleTypeKind::Integer { max: Some(m), .. } if m == "10")
        );
        let SimpleTypeKind::Enumeration { items, .. } = &md.type_definitions[2].kind else {
            panic!("Soil is not an enumeration");
        };
        assert_eq!(items.len(), 2);
        assert_eq!((items[0].name.as_str(), items[0].value), ("sand", 1));
        assert_eq!(items[0].description.as_deref(), Some("dry sand"));

        assert_eq!(md.log_categories.len(), 2);
        assert_eq!(
            md.log_categories[0].description.as_deref(),
            Some("everything")
        );
        let de = md.default_experiment.unwrap();
        assert_eq!(
            (de.start_time, de.stop_time, de.tolerance, de.step_size),
            (Some(0.5), Some(10.0), Some(1e-6), Some(1e-3))
        );

        assert_eq!(
            md.model_variables.len(),
            9,
            "annotation content must be skipped"
        );
        let time = &md.model_variables[0];
        assert_eq!(
            (time.causality, time.variability),
            (Causality::Independent, Variability::Continuous)
        );
        let omega = md.variable("omega").unwrap();
        assert_eq!(omega.description.as_deref(), Some("wheel speed <in>"));
        assert_eq!(omega.declared_type.as_deref(), Some("AngularVelocity"));
        assert_eq!(md.unit_of(omega), Some("rad/s"));
        assert_eq!(omega.start.as_deref(), Some("1.5"));
        let n = md.variable("n").unwrap();
        assert_eq!(
            (n.var_type, n.initial),
            (VariableType::Integer, Some(Initial::Exact))
        );
        assert_eq!((n.min.as_deref(), n.max.as_deref()), (Some("1"), Some("5")));
        assert_eq!(md.variable("on").unwrap().var_type, VariableType::Boolean);
        assert_eq!(
            md.variable("on").unwrap().variability,
            Variability::Discrete
        );
        let tag = md.variable("tag").unwrap();
        assert_eq!(
            (tag.var_type, tag.variability),
            (VariableType::String, Variability::Tunable)
        );
        let soil = md.variable("soil").unwrap();
        assert_eq!(soil.var_type, VariableType::Enumeration);
        assert_eq!(md.enumeration_items(soil).len(), 2);
        let x = md.variable("x").unwrap();
        assert_eq!(
            (x.initial, x.nominal.as_deref()),
            (Some(Initial::Approx), Some("2"))
        );
        assert_eq!(md.variable("der(x)").unwrap().derivative, Some(7));
        assert_eq!(
            md.variable("k").unwrap().causality,
            Causality::CalculatedParameter
        );
        assert_eq!(md.variable("der(x)").unwrap().value_reference, 7);

        let ms = &md.model_structure;
        assert_eq!(ms.outputs.len(), 1);
        assert_eq!(ms.outputs[0].index, 7);
        assert_eq!(ms.outputs[0].dependencies.as_deref(), Some(&[2, 4][..]));
        assert_eq!(
            ms.outputs[0].dependencies_kind.as_ref().unwrap()[1],
            "discrete"
        );
        assert_eq!(ms.derivatives[0].dependencies, None);
        assert_eq!(ms.initial_unknowns.len(), 2);
        assert_eq!(
            ms.initial_unknowns[0].dependencies.as_deref(),
            Some(&[][..])
        );
        assert_eq!(
            md.outputs()
                .iter()
                .map(|v| v.name.as_str())
                .collect::<Vec<_>>(),
            ["x"]
        );
    }

    #[test]
    fn rejects_broken_descriptions_with_a_message() {
        let cases = [
            ("<notFmi/>", "expected <fmiModelDescription>"),
            (
                r#"<fmiModelDescription fmiVersion="2.0" guid="g"/>"#,
                "modelName",
            ),
            (
                r#"<fmiModelDescription fmiVersion="1.0" modelName="m" guid="g"/>"#,
                "only FMI 2.0",
            ),
            (
                r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g"><ModelVariables>
                <ScalarVariable name="a" valueReference="x"><Real/></ScalarVariable></ModelVariables></fmiModelDescription>"#,
                "variable 'a'",
            ),
            (
                r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g"><ModelVariables>
                <ScalarVariable name="a" valueReference="1"/></ModelVariables></fmiModelDescription>"#,
                "no type element",
            ),
            (
                r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g"><ModelVariables>
                <ScalarVariable name="a" valueReference="1" causality="sideways"><Real/></ScalarVariable></ModelVariables></fmiModelDescription>"#,
                "unknown causality 'sideways'",
            ),
            (
                r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g"><ModelVariables>
                <ScalarVariable name="a" valueReference="1"><Real/></ScalarVariable></ModelVariables>
                <ModelStructure><Outputs><Unknown index="2"/></Outputs></ModelStructure></fmiModelDescription>"#,
                "outside 1..=1",
            ),
            (
                r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g"><ModelVariables>
                <ScalarVariable name="a" valueReference="1"><Real declaredType="Nope"/></ScalarVariable></ModelVariables></fmiModelDescription>"#,
                "'Nope'",
            ),
            (
                r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g"><CoSimulation/></fmiModelDescription>"#,
                "modelIdentifier",
            ),
            (
                r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g"><broken"#,
                "XML",
            ),
            ("", "no <fmiModelDescription>"),
        ];
        for (xml, needle) in cases {
            let err = ModelDescription::parse(xml).expect_err(xml).to_string();
            assert!(err.contains(needle), "'{needle}' not in '{err}' for {xml}");
        }
    }
}

//! modelDescription.xml, generated from a [`ModelDescription`] with serde and
//! quick-xml. Nobody writes this file by hand.

use serde::Serialize;

use crate::description::{LOG_CATEGORIES, ModelDescription};
use crate::units;
use crate::variables::{Causality, EnumItem, Kind, Value, Variability};

/// The description of a switch in the XML: the table's text followed by its
/// items, `Items (Type): 1 = a, 2 = b`, the form tools parse to set a switch
/// by name.
pub fn switch_description(text: &str, type_name: &str, items: &[EnumItem]) -> String {
    let list: Vec<String> = items
        .iter()
        .map(|i| format!("{} = {}", i.value, i.name))
        .collect();
    format!("{text}. Items ({type_name}): {}", list.join(", "))
}

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct Root<'a> {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'a str,
    #[serde(rename = "@modelName")]
    model_name: &'a str,
    #[serde(rename = "@guid")]
    guid: &'a str,
    #[serde(rename = "@description")]
    description: &'a str,
    #[serde(rename = "@author")]
    author: &'a str,
    #[serde(rename = "@version")]
    version: &'a str,
    #[serde(rename = "@generationTool")]
    generation_tool: &'a str,
    #[serde(rename = "@variableNamingConvention")]
    naming: &'a str,
    #[serde(rename = "@numberOfEventIndicators")]
    event_indicators: u32,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation<'a>,
    #[serde(rename = "UnitDefinitions", skip_serializing_if = "Option::is_none")]
    unit_definitions: Option<UnitDefinitions>,
    #[serde(rename = "TypeDefinitions", skip_serializing_if = "Option::is_none")]
    type_definitions: Option<TypeDefinitions>,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

#[derive(Serialize)]
struct CoSimulation<'a> {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'a str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@canInterpolateInputs")]
    interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously")]
    asynchronous: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    no_memory_management: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    directional_derivative: bool,
}

#[derive(Serialize)]
struct UnitDefinitions {
    #[serde(rename = "Unit")]
    units: Vec<UnitXml>,
}

#[derive(Serialize)]
struct UnitXml {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "BaseUnit", skip_serializing_if = "Option::is_none")]
    base: Option<BaseUnit>,
    #[serde(rename = "DisplayUnit")]
    display: Vec<DisplayUnit>,
}

#[derive(Serialize)]
struct BaseUnit {
    #[serde(rename = "@kg", skip_serializing_if = "is_zero")]
    kg: i32,
    #[serde(rename = "@m", skip_serializing_if = "is_zero")]
    m: i32,
    #[serde(rename = "@s", skip_serializing_if = "is_zero")]
    s: i32,
    #[serde(rename = "@rad", skip_serializing_if = "is_zero")]
    rad: i32,
}

fn is_zero(x: &i32) -> bool {
    *x == 0
}

#[derive(Serialize)]
struct DisplayUnit {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@factor")]
    factor: f64,
}

#[derive(Serialize)]
struct TypeDefinitions {
    #[serde(rename = "SimpleType")]
    types: Vec<SimpleType>,
}

#[derive(Serialize)]
struct SimpleType {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@description")]
    description: String,
    #[serde(rename = "Enumeration")]
    enumeration: EnumerationType,
}

#[derive(Serialize)]
struct EnumerationType {
    #[serde(rename = "Item")]
    items: Vec<ItemXml>,
}

#[derive(Serialize)]
struct ItemXml {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@value")]
    value: i32,
    #[serde(rename = "@description")]
    description: String,
}

#[derive(Serialize)]
struct LogCategories {
    #[serde(rename = "Category")]
    categories: Vec<Category>,
}

#[derive(Serialize)]
struct Category {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@description")]
    description: String,
}

#[derive(Serialize)]
struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start: f64,
    #[serde(rename = "@stopTime")]
    stop: f64,
    #[serde(rename = "@stepSize")]
    step: f64,
}

#[derive(Serialize)]
struct ModelVariables {
    #[serde(rename = "ScalarVariable")]
    variables: Vec<ScalarVariable>,
}

#[derive(Serialize)]
struct ScalarVariable {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    vr: u32,
    #[serde(rename = "@description")]
    description: String,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<&'static str>,
    #[serde(rename = "Real", skip_serializing_if = "Option::is_none")]
    real: Option<RealXml>,
    #[serde(rename = "Integer", skip_serializing_if = "Option::is_none")]
    integer: Option<IntegerXml>,
    #[serde(rename = "Boolean", skip_serializing_if = "Option::is_none")]
    boolean: Option<StartOnly<bool>>,
    #[serde(rename = "String", skip_serializing_if = "Option::is_none")]
    string: Option<StartOnly<String>>,
}

#[derive(Serialize)]
struct RealXml {
    #[serde(rename = "@unit")]
    unit: String,
    #[serde(rename = "@displayUnit", skip_serializing_if = "Option::is_none")]
    display_unit: Option<String>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<f64>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<f64>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<f64>,
}

#[derive(Serialize)]
struct IntegerXml {
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<i32>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<i32>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<i32>,
}

#[derive(Serialize)]
struct StartOnly<T> {
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<T>,
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Outputs", skip_serializing_if = "Option::is_none")]
    outputs: Option<Unknowns>,
    #[serde(rename = "InitialUnknowns", skip_serializing_if = "Option::is_none")]
    initial_unknowns: Option<Unknowns>,
}

#[derive(Serialize)]
struct Unknowns {
    #[serde(rename = "Unknown")]
    unknowns: Vec<Unknown>,
}

#[derive(Serialize)]
struct Unknown {
    #[serde(rename = "@index")]
    index: usize,
    /// Absent when the unknown depends on every known (FMI 2.0 §2.2.8: "If
    /// not present, it must be assumed that the Unknown depends on all
    /// Knowns"): the same fact in a file that hosts parse about twice as
    /// fast (the rover's full lists were 62 of its 143 kB).
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    dependencies: Option<String>,
}

fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

/// Renders the XML with the given guid.
pub(crate) fn render(desc: &ModelDescription, guid: &str) -> Result<String, String> {
    let info = &desc.info;
    // Only the units the variables use are declared.
    let mut used: Vec<&'static str> = Vec::new();
    for v in &desc.variables {
        if let Kind::Real { unit, .. } = v.kind
            && !used.contains(&unit)
        {
            used.push(unit);
        }
    }
    let unit_definitions = (!used.is_empty()).then(|| UnitDefinitions {
        units: units::UNITS
            .iter()
            .filter(|u| used.contains(&u.name))
            .map(|u| UnitXml {
                name: u.name.to_owned(),
                base: u.base.map(|[kg, m, s, rad]| BaseUnit { kg, m, s, rad }),
                display: u
                    .display
                    .iter()
                    .map(|(name, factor)| DisplayUnit {
                        name: (*name).to_owned(),
                        factor: *factor,
                    })
                    .collect(),
            })
            .collect(),
    });
    let type_definitions = (!desc.enums.is_empty()).then(|| TypeDefinitions {
        types: desc
            .enums
            .iter()
            .map(|e| SimpleType {
                name: e.name.to_owned(),
                description: {
                    let users: Vec<&str> = desc
                        .variables
                        .iter()
                        .filter(|v| matches!(v.kind, Kind::Enumeration { type_name } if type_name == e.name))
                        .map(|v| v.name)
                        .collect();
                    format!(
                        "{}. Item names of the Integer switch {}",
                        e.description,
                        users.join(", ")
                    )
                },
                enumeration: EnumerationType {
                    items: e
                        .items
                        .iter()
                        .map(|i| ItemXml {
                            name: i.name.to_owned(),
                            value: i.value,
                            description: i.description.to_owned(),
                        })
                        .collect(),
                },
            })
            .collect(),
    });

    let variables = desc
        .variables
        .iter()
        .map(|v| {
            let has_start = matches!(v.causality, Causality::Parameter | Causality::Input);
            let initial = match v.causality {
                Causality::Parameter => Some("exact"),
                Causality::Input => None,
                Causality::Output | Causality::Local | Causality::CalculatedParameter => {
                    Some("calculated")
                }
            };
            let mut sv = ScalarVariable {
                name: v.name.to_owned(),
                vr: v.vr,
                description: v.description.to_owned(),
                causality: causality_name(v.causality),
                variability: variability_name(v.variability),
                initial,
                real: None,
                integer: None,
                boolean: None,
                string: None,
            };
            match (&v.kind, &v.start) {
                (
                    Kind::Real {
                        unit,
                        display_unit,
                        min,
                        max,
                    },
                    Value::Real(x),
                ) => {
                    sv.real = Some(RealXml {
                        unit: (*unit).to_owned(),
                        display_unit: display_unit.map(str::to_owned),
                        min: *min,
                        max: *max,
                        start: has_start.then_some(*x),
                    })
                }
                (Kind::Integer { min, max }, Value::Integer(x)) => {
                    sv.integer = Some(IntegerXml {
                        min: *min,
                        max: *max,
                        start: has_start.then_some(*x),
                    })
                }
                (Kind::Enumeration { type_name }, Value::Integer(x)) => {
                    // A switch is an Integer in the XML (libcosim and ecos
                    // refuse Enumeration variables); its items are in the
                    // description and in the (unreferenced) SimpleType of
                    // the same name, so names stay discoverable.
                    let items = desc.enum_type(type_name).map_or(&[][..], |e| &e.items[..]);
                    sv.description = switch_description(v.description, type_name, items);
                    sv.integer = Some(IntegerXml {
                        min: items.iter().map(|i| i.value).min(),
                        max: items.iter().map(|i| i.value).max(),
                        start: has_start.then_some(*x),
                    })
                }
                (Kind::Boolean, Value::Boolean(b)) => {
                    sv.boolean = Some(StartOnly {
                        start: has_start.then_some(*b),
                    })
                }
                (Kind::String, Value::String(s)) => {
                    sv.string = Some(StartOnly {
                        start: has_start.then(|| s.clone()),
                    })
                }
                _ => {}
            }
            sv
        })
        .collect();

    // ModelStructure. Indices are 1-based positions in ModelVariables.
    let index_list = |vrs: &mut dyn Iterator<Item = u32>| {
        vrs.map(|vr| (vr + 1).to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    // The knowns of the Outputs list (co-simulation: the inputs) and of the
    // InitialUnknowns list (the inputs and the parameters, all initial =
    // exact; no independent variable is declared), ascending.
    let inputs: Vec<u32> = desc
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Input)
        .map(|v| v.vr)
        .collect();
    let initial_knowns: Vec<u32> = desc
        .variables
        .iter()
        .filter(|v| matches!(v.causality, Causality::Input | Causality::Parameter))
        .map(|v| v.vr)
        .collect();
    // `None` (attribute left out) for a list of every known, else the list;
    // an empty list stays explicit (depends on nothing).
    let dependencies = |deps: &[u32], knowns: &[u32]| {
        let mut sorted = deps.to_vec();
        sorted.sort_unstable();
        sorted.dedup();
        (sorted.is_empty() || sorted != knowns).then(|| index_list(&mut sorted.into_iter()))
    };
    let parameters: Vec<u32> = desc
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .map(|v| v.vr)
        .collect();
    let outputs: Vec<Unknown> = desc
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| Unknown {
            index: v.vr as usize + 1,
            dependencies: dependencies(&v.depends_on, &inputs),
        })
        .collect();
    // Initial unknowns: outputs (initial = calculated) and calculated
    // parameters. At initialization they may depend on every parameter and on
    // their direct-feedthrough inputs.
    let initial_unknowns: Vec<Unknown> = desc
        .variables
        .iter()
        .filter(|v| {
            matches!(
                v.causality,
                Causality::Output | Causality::CalculatedParameter
            )
        })
        .map(|v| {
            let mut deps: Vec<u32> = parameters.clone();
            deps.extend(v.depends_on.iter().copied());
            deps.sort_unstable();
            deps.dedup();
            Unknown {
                index: v.vr as usize + 1,
                dependencies: dependencies(&deps, &initial_knowns),
            }
        })
        .collect();

    let root = Root {
        fmi_version: "2.0",
        model_name: info.model_name,
        guid,
        description: info.description,
        author: info.author,
        version: info.version,
        generation_tool: concat!("rover-fmu fmi2 layer ", env!("CARGO_PKG_VERSION")),
        naming: "structured",
        event_indicators: 0,
        co_simulation: CoSimulation {
            model_identifier: info.model_identifier,
            needs_execution_tool: false,
            variable_step: true,
            interpolate_inputs: false,
            max_output_derivative_order: 0,
            asynchronous: false,
            once_per_process: false,
            no_memory_management: true,
            get_set_state: true,
            serialize_state: true,
            directional_derivative: false,
        },
        unit_definitions,
        type_definitions,
        log_categories: LogCategories {
            categories: LOG_CATEGORIES
                .iter()
                .map(|(n, d)| Category {
                    name: (*n).to_owned(),
                    description: (*d).to_owned(),
                })
                .collect(),
        },
        default_experiment: DefaultExperiment {
            start: info.start_time,
            stop: info.stop_time,
            step: info.step_size,
        },
        model_variables: ModelVariables { variables },
        model_structure: ModelStructure {
            outputs: (!outputs.is_empty()).then_some(Unknowns { unknowns: outputs }),
            initial_unknowns: (!initial_unknowns.is_empty()).then_some(Unknowns {
                unknowns: initial_unknowns,
            }),
        },
    };
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let mut ser = quick_xml::se::Serializer::new(&mut out);
    ser.indent(' ', 2);
    root.serialize(ser)
        .map_err(|e| format!("XML generation failed: {e}"))?;
    out.push('\n');
    Ok(out)
}

#[cfg(test)]
mod tests {
    use crate::{Causality::*, ModelDescription, ModelInfo, Variable};

    /// The `<Unknown index="i" .../>` element of 1-based index `i` in the
    /// section `section` of the generated XML.
    fn unknown(xml: &str, section: &str, i: usize) -> String {
        let part = &xml[xml.find(&format!("<{section}>")).expect(section)..];
        let part = &part[..part.find(&format!("</{section}>")).expect(section)];
        let start = part
            .find(&format!("<Unknown index=\"{i}\""))
            .unwrap_or_else(|| panic!("no unknown {i} in {section}: {part}"));
        part[start..start + part[start..].find("/>").expect("element end") + 2].to_owned()
    }

    #[test]
    fn dependencies_on_every_known_are_left_out_and_others_listed() {
        let vars = vec![
            Variable::real(0, "p", Parameter, "m", 1.0).describe("a parameter"),
            Variable::real(1, "u1", Input, "m", 0.0).describe("first input"),
            Variable::real(2, "u2", Input, "m", 0.0).describe("second input"),
            // every input, given out of order: the attribute is left out
            Variable::real(3, "y_all", Output, "m", 0.0)
                .describe("depends on every input")
                .depends_on(&[2, 1]),
            Variable::real(4, "y_one", Output, "m", 0.0)
                .describe("depends on u2 only")
                .depends_on(&[2]),
            Variable::real(5, "y_none", Output, "m", 0.0).describe("no direct feedthrough"),
        ];
        let info = ModelInfo {
            model_name: "deps",
            model_identifier: "deps",
            description: "dependency lists",
            version: "1",
            author: "test",
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.1,
        };
        let desc = ModelDescription::new(info, Vec::new(), vars).expect("valid table");
        let xml = desc.xml();
        assert_eq!(unknown(xml, "Outputs", 4), r#"<Unknown index="4"/>"#);
        assert_eq!(
            unknown(xml, "Outputs", 5),
            r#"<Unknown index="5" dependencies="3"/>"#
        );
        assert_eq!(
            unknown(xml, "Outputs", 6),
            r#"<Unknown index="6" dependencies=""/>"#
        );
        // initialization: the knowns are the parameter and both inputs
        assert_eq!(
            unknown(xml, "InitialUnknowns", 4),
            r#"<Unknown index="4"/>"#
        );
        assert_eq!(
            unknown(xml, "InitialUnknowns", 5),
            r#"<Unknown index="5" dependencies="1 3"/>"#
        );
        assert_eq!(
            unknown(xml, "InitialUnknowns", 6),
            r#"<Unknown index="6" dependencies="1"/>"#
        );
    }
}

//! Model description: static facts about a model plus its variable table,
//! checked once, and the modelDescription.xml generated from them.

use crate::units;
use crate::variables::{Causality, EnumType, Kind, Value, ValueRef, Variability, Variable};

/// Static facts about a model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelInfo {
    /// `modelName` attribute.
    pub model_name: &'static str,
    /// `modelIdentifier`: the shared library's file stem.
    pub model_identifier: &'static str,
    /// One-paragraph description.
    pub description: &'static str,
    /// Model version.
    pub version: &'static str,
    /// Author.
    pub author: &'static str,
    /// Default experiment: start time, s.
    pub start_time: f64,
    /// Default experiment: stop time, s.
    pub stop_time: f64,
    /// Default experiment: communication step size, s.
    pub step_size: f64,
}

/// Log categories every FMU of this layer declares, with their meaning.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logStatusWarning",
        "Warnings: a call succeeded but something needs attention",
    ),
    (
        "logStatusDiscard",
        "The model cannot continue (e.g. tipped over, non-finite state)",
    ),
    (
        "logStatusError",
        "Rejected calls and invalid values: names the variable, value and rule",
    ),
    (
        "logStatusFatal",
        "Internal failures (a caught panic); the instance is unusable",
    ),
    (
        "logEvents",
        "Initialization, parameter changes and model events",
    ),
    ("logAll", "Every message"),
];

/// A checked model description: the single source of truth for the XML, the
/// documentation and get/set dispatch.
#[derive(Debug, Clone)]
pub struct ModelDescription {
    /// Static facts.
    pub info: ModelInfo,
    /// Enumeration types.
    pub enums: Vec<EnumType>,
    /// The variable table; `variables[i].vr == i`.
    pub variables: Vec<Variable>,
    guid: String,
    xml: String,
}

impl ModelDescription {
    /// Checks the table and generates the XML and the content-derived guid.
    ///
    /// Rules checked: value references equal positions; names unique and
    /// non-empty; every variable described; units declared; enumeration types
    /// exist and start values are items; start values have the variable's
    /// type, are finite and within range; output dependencies name inputs.
    pub fn new(
        info: ModelInfo,
        enums: Vec<EnumType>,
        variables: Vec<Variable>,
    ) -> Result<Self, String> {
        let mut names = std::collections::HashSet::new();
        for (i, v) in variables.iter().enumerate() {
            let at = |msg: String| format!("variable '{}' (vr {}): {msg}", v.name, v.vr);
            if v.vr as usize != i {
                return Err(at(format!("value reference must equal its position {i}")));
            }
            if v.name.is_empty() || !names.insert(v.name) {
                return Err(at("name empty or used twice".into()));
            }
            if v.description.is_empty() {
                return Err(at("has no description".into()));
            }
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
                    let u = units::find(unit)
                        .ok_or_else(|| at(format!("unit '{unit}' is not declared")))?;
                    if let Some(d) = display_unit
                        && !u.display.iter().any(|(n, _)| n == d)
                    {
                        return Err(at(format!(
                            "display unit '{d}' is not declared for '{unit}'"
                        )));
                    }
                    if !x.is_finite() {
                        return Err(at("start value is not finite".into()));
                    }
                    if min.is_some_and(|m| *x < m) || max.is_some_and(|m| *x > m) {
                        return Err(at(format!("start {x} outside [{min:?}, {max:?}]")));
                    }
                }
                (Kind::Integer { min, max }, Value::Integer(x)) => {
                    if min.is_some_and(|m| *x < m) || max.is_some_and(|m| *x > m) {
                        return Err(at(format!("start {x} outside [{min:?}, {max:?}]")));
                    }
                }
                (Kind::Enumeration { type_name }, Value::Integer(x)) => {
                    let e = enums.iter().find(|e| e.name == *type_name).ok_or_else(|| {
                        at(format!("enumeration type '{type_name}' is not declared"))
                    })?;
                    if !e.contains(*x) {
                        return Err(at(format!("start {x} is not an item of '{type_name}'")));
                    }
                }
                (Kind::Boolean, Value::Boolean(_)) | (Kind::String, Value::String(_)) => {}
                _ => return Err(at("start value has the wrong type".into())),
            }
            if v.causality != Causality::Output && !v.depends_on.is_empty() {
                return Err(at("only outputs declare dependencies".into()));
            }
            for d in &v.depends_on {
                let ok = variables
                    .get(*d as usize)
                    .is_some_and(|dv| dv.causality == Causality::Input);
                if !ok {
                    return Err(at(format!("dependency vr {d} is not an input")));
                }
            }
            let legal = match v.causality {
                Causality::Parameter | Causality::CalculatedParameter => {
                    matches!(v.variability, Variability::Fixed | Variability::Tunable)
                }
                Causality::Input | Causality::Output | Causality::Local => {
                    matches!(
                        v.variability,
                        Variability::Discrete | Variability::Continuous
                    )
                }
            };
            let continuous_non_real =
                v.variability == Variability::Continuous && !matches!(v.kind, Kind::Real { .. });
            if !legal || continuous_non_real {
                return Err(at(format!(
                    "causality {:?} with variability {:?} is not a legal combination",
                    v.causality, v.variability
                )));
            }
        }
        for e in &enums {
            if e.items.is_empty() {
                return Err(format!("enumeration '{}' has no items", e.name));
            }
            // Switches are Integer variables in the XML whose min/max span
            // the items: the span must hold nothing but items, so that the
            // declared range is the enforced one.
            let mut values: Vec<i32> = e.items.iter().map(|i| i.value).collect();
            values.sort_unstable();
            if values.windows(2).any(|w| w[1] != w[0] + 1) {
                return Err(format!(
                    "enumeration '{}' has non-contiguous item values {values:?}",
                    e.name
                ));
            }
        }
        let mut desc = ModelDescription {
            info,
            enums,
            variables,
            guid: String::new(),
            xml: String::new(),
        };
        // Rendered once: the guid is the hash of the text with a placeholder
        // in its place, then put into that one attribute (the root
        // element's, the first `guid="` of the text; any quote inside an
        // attribute value is escaped, so no other attribute can hold it).
        // Rendering twice cost ≈ 1.5 ms of every process's first
        // fmi2Instantiate (issue 10).
        let body = crate::xml::render(&desc, GUID_PLACEHOLDER)?;
        desc.guid = guid_from(&body);
        let attribute = format!("guid=\"{GUID_PLACEHOLDER}\"");
        desc.xml = body.replacen(&attribute, &format!("guid=\"{}\"", desc.guid), 1);
        Ok(desc)
    }

    /// The guid, derived from the XML content (it changes when anything in
    /// the description changes).
    pub fn guid(&self) -> &str {
        &self.guid
    }

    /// The generated modelDescription.xml.
    pub fn xml(&self) -> &str {
        &self.xml
    }

    /// The variable with this value reference.
    pub fn variable(&self, vr: ValueRef) -> Option<&Variable> {
        self.variables.get(vr as usize)
    }

    /// The variable with this name.
    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The enumeration type of this name.
    pub fn enum_type(&self, name: &str) -> Option<&EnumType> {
        self.enums.iter().find(|e| e.name == name)
    }
}

/// What the guid attribute holds while the text is hashed.
const GUID_PLACEHOLDER: &str = "{GUID}";

/// 128-bit FNV-1a of the text, formatted as a guid.
fn guid_from(text: &str) -> String {
    const PRIME: u128 = 0x0000000001000000000000000000013B;
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    for b in text.bytes() {
        h ^= u128::from(b);
        h = h.wrapping_mul(PRIME);
    }
    let x = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &x[0..8],
        &x[8..12],
        &x[12..16],
        &x[16..20],
        &x[20..32]
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::{Causality, Variable};

    #[test]
    fn xml_rendered_once_equals_a_render_with_its_guid_and_the_guid_hashes_the_placeholder_text() {
        let desc = ModelDescription::new(
            ModelInfo {
                model_name: "guid=\"{GUID}\" in a name",
                model_identifier: "m",
                description: "text with {GUID} inside",
                version: "1",
                author: "a",
                start_time: 0.0,
                stop_time: 1.0,
                step_size: 0.1,
            },
            Vec::new(),
            vec![
                Variable::real(0, "x", Causality::Parameter, "m", 1.0)
                    .describe("a length with guid=\"{GUID}\" in its description"),
            ],
        )
        .unwrap();
        let expected = crate::xml::render(&desc, desc.guid()).unwrap();
        assert_eq!(desc.xml(), expected);
        let body = crate::xml::render(&desc, GUID_PLACEHOLDER).unwrap();
        assert_eq!(desc.guid(), guid_from(&body));
        assert!(desc.xml().contains("{GUID}"), "other text is left alone");
        assert_eq!(desc.xml().matches(desc.guid()).count(), 1);
    }
}

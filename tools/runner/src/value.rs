//! Typed values, start-value parsing and by-name access to an instance.

use std::fmt;

use crate::error::{Error, Result};
use crate::ffi::{Instance, Status};
use crate::model_description::{ModelDescription, ScalarVariable, SimpleTypeKind, VariableType};

/// A value of one scalar variable.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// fmi2Real.
    Real(f64),
    /// fmi2Integer, also used for Enumeration variables.
    Integer(i32),
    /// fmi2Boolean.
    Boolean(bool),
    /// fmi2String.
    String(String),
}

impl Value {
    /// The value as a number for numeric result tables (booleans as 0/1);
    /// None for strings.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Self::Real(v) => Some(*v),
            Self::Integer(v) => Some(f64::from(*v)),
            Self::Boolean(b) => Some(if *b { 1.0 } else { 0.0 }),
            Self::String(_) => None,
        }
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Real(v) => write!(f, "{v}"),
            Self::Integer(v) => write!(f, "{v}"),
            Self::Boolean(b) => write!(f, "{b}"),
            Self::String(s) => f.write_str(s),
        }
    }
}

fn invalid(var: &ScalarVariable, text: &str, reason: impl Into<String>) -> Error {
    Error::InvalidValue {
        name: var.name.clone(),
        value: text.to_owned(),
        reason: reason.into(),
    }
}

/// The declared `[min, max]` of a Real or Integer variable (its own
/// attributes, else its declared type's); None for an absent bound.
pub fn declared_range(md: &ModelDescription, var: &ScalarVariable) -> (Option<f64>, Option<f64>) {
    let parse = |s: Option<&String>| s.and_then(|s| s.trim().parse::<f64>().ok());
    let (tmin, tmax) = match md.declared_type(var).map(|t| &t.kind) {
        Some(SimpleTypeKind::Real { min, max, .. } | SimpleTypeKind::Integer { min, max, .. }) => {
            (parse(min.as_ref()), parse(max.as_ref()))
        }
        _ => (None, None),
    };
    (
        parse(var.min.as_ref()).or(tmin),
        parse(var.max.as_ref()).or(tmax),
    )
}

fn check_range(md: &ModelDescription, var: &ScalarVariable, text: &str, v: f64) -> Result<()> {
    let (min, max) = declared_range(md, var);
    let fmt = |b: Option<f64>, inf: &str| b.map_or_else(|| inf.to_owned(), |b| b.to_string());
    let outside = v.is_nan() || min.is_some_and(|m| v < m) || max.is_some_and(|m| v > m);
    if outside {
        return Err(invalid(
            var,
            text,
            format!(
                "outside the declared range [{}, {}]",
                fmt(min, "-inf"),
                fmt(max, "inf")
            ),
        ));
    }
    Ok(())
}

/// Parses `text` according to the variable's type: Real as f64, Integer as
/// i32 or by the name of an item `N = name` its description lists, Boolean as `true`/`false`/`1`/`0`, String verbatim, Enumeration by
/// item name or item value.
pub fn parse_value(md: &ModelDescription, var: &ScalarVariable, text: &str) -> Result<Value> {
    let t = text.trim();
    match var.var_type {
        VariableType::Real => {
            let v = t
                .parse::<f64>()
                .map_err(|_| invalid(var, text, "expected a real number"))?;
            check_range(md, var, text, v)?;
            Ok(Value::Real(v))
        }
        VariableType::Integer => {
            let items = crate::names::integer_items(md, var);
            let listed = || {
                let l: Vec<String> = items.iter().map(|(v, n)| format!("{v} = {n}")).collect();
                l.join(", ")
            };
            let v = match t.parse::<i32>() {
                Ok(v) => v,
                Err(_) => match items.iter().find(|(_, n)| n == t) {
                    Some(&(v, _)) => v,
                    None if items.is_empty() => {
                        return Err(invalid(var, text, "expected a 32-bit integer"));
                    }
                    None => {
                        let names = items.iter().map(|(_, n)| n.as_str());
                        return Err(invalid(
                            var,
                            text,
                            format!(
                                "expected an integer or an item name ({}){}",
                                listed(),
                                crate::names::did_you_mean(&crate::names::closest(t, names, 3))
                            ),
                        ));
                    }
                },
            };
            check_range(md, var, text, f64::from(v)).map_err(|e| match e {
                Error::InvalidValue {
                    name,
                    value,
                    reason,
                } if !items.is_empty() => Error::InvalidValue {
                    name,
                    value,
                    reason: format!("{reason}; items: {}", listed()),
                },
                e => e,
            })?;
            Ok(Value::Integer(v))
        }
        VariableType::Boolean => match t {
            "true" | "1" => Ok(Value::Boolean(true)),
            "false" | "0" => Ok(Value::Boolean(false)),
            _ => Err(invalid(var, text, "expected true, false, 1 or 0")),
        },
        VariableType::String => Ok(Value::String(text.to_owned())),
        VariableType::Enumeration => {
            let items = md.enumeration_items(var);
            if let Some(item) = items.iter().find(|i| i.name == t) {
                return Ok(Value::Integer(item.value));
            }
            let names = || {
                items
                    .iter()
                    .map(|i| format!("{}={}", i.name, i.value))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            match t.parse::<i32>() {
                Ok(v) if items.is_empty() || items.iter().any(|i| i.value == v) => {
                    Ok(Value::Integer(v))
                }
                _ => Err(invalid(
                    var,
                    text,
                    format!(
                        "expected an enumeration item ({}){}",
                        names(),
                        crate::names::did_you_mean(&crate::names::closest(
                            t,
                            items.iter().map(|i| i.name.as_str()),
                            3
                        ))
                    ),
                )),
            }
        }
    }
}

impl Instance<'_> {
    fn variable(&self, name: &str) -> Result<ScalarVariable> {
        self.fmu().require_variable(name).cloned()
    }

    /// Sets one variable by name.
    pub fn set_value(&mut self, name: &str, value: &Value) -> Result<Status> {
        let var = self.variable(name)?;
        let vr = [var.value_reference];
        let mismatch = || Error::InvalidValue {
            name: name.to_owned(),
            value: value.to_string(),
            reason: format!("variable is of type {}", var.var_type.as_str()),
        };
        match (var.var_type, value) {
            (VariableType::Real, Value::Real(v)) => self.set_real(&vr, &[*v]),
            (VariableType::Real, Value::Integer(v)) => self.set_real(&vr, &[f64::from(*v)]),
            (VariableType::Integer | VariableType::Enumeration, Value::Integer(v)) => {
                self.set_integer(&vr, &[*v])
            }
            (VariableType::Boolean, Value::Boolean(b)) => self.set_boolean(&vr, &[*b]),
            (VariableType::String, Value::String(s)) => self.set_string(&vr, &[s.as_str()]),
            _ => Err(mismatch()),
        }
    }

    /// Parses `text` for the named variable (see [`parse_value`]) and sets it.
    pub fn set_from_str(&mut self, name: &str, text: &str) -> Result<Status> {
        let var = self.variable(name)?;
        let value = parse_value(self.fmu().model_description(), &var, text)?;
        self.set_value(name, &value)
    }

    /// Reads one variable by name.
    pub fn get_value(&mut self, name: &str) -> Result<Value> {
        let var = self.variable(name)?;
        let vr = [var.value_reference];
        let first = |n: usize| {
            if n == 0 {
                Err(Error::UnknownVariable {
                    name: name.to_owned(),
                    suggestions: Vec::new(),
                })
            } else {
                Ok(())
            }
        };
        Ok(match var.var_type {
            VariableType::Real => {
                let v = self.get_real(&vr)?;
                first(v.len())?;
                Value::Real(v[0])
            }
            VariableType::Integer | VariableType::Enumeration => {
                let v = self.get_integer(&vr)?;
                first(v.len())?;
                Value::Integer(v[0])
            }
            VariableType::Boolean => {
                let v = self.get_boolean(&vr)?;
                first(v.len())?;
                Value::Boolean(v[0])
            }
            VariableType::String => {
                let mut v = self.get_string(&vr)?;
                first(v.len())?;
                Value::String(v.swap_remove(0))
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g">
  <CoSimulation modelIdentifier="m"/>
  <TypeDefinitions>
    <SimpleType name="Mode"><Enumeration><Item name="off" value="0"/><Item name="fast" value="3"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="r" valueReference="0"><Real/></ScalarVariable>
    <ScalarVariable name="i" valueReference="1"><Integer/></ScalarVariable>
    <ScalarVariable name="b" valueReference="2"><Boolean/></ScalarVariable>
    <ScalarVariable name="s" valueReference="3"><String/></ScalarVariable>
    <ScalarVariable name="e" valueReference="4"><Enumeration declaredType="Mode"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#;

    fn parse(name: &str, text: &str) -> Result<Value> {
        let md = ModelDescription::parse(XML).unwrap();
        let var = md.variable(name).unwrap().clone();
        parse_value(&md, &var, text)
    }

    #[test]
    fn parses_each_type() {
        assert_eq!(parse("r", " 1.5e3 ").unwrap(), Value::Real(1500.0));
        assert_eq!(parse("i", "-7").unwrap(), Value::Integer(-7));
        assert_eq!(parse("b", "true").unwrap(), Value::Boolean(true));
        assert_eq!(parse("b", "0").unwrap(), Value::Boolean(false));
        assert_eq!(
            parse("s", " keep spaces ").unwrap(),
            Value::String(" keep spaces ".into())
        );
        assert_eq!(parse("e", "fast").unwrap(), Value::Integer(3));
        assert_eq!(parse("e", "0").unwrap(), Value::Integer(0));
    }

    #[test]
    fn rejects_bad_text_naming_the_variable() {
        for (name, text) in [
            ("r", "abc"),
            ("i", "1.5"),
            ("i", "99999999999"),
            ("b", "yes"),
            ("e", "slow"),
            ("e", "2"),
        ] {
            let err = parse(name, text).unwrap_err();
            let msg = err.to_string();
            assert!(msg.contains(&format!("'{name}'")), "{msg}");
            assert!(msg.contains(text), "{msg}");
        }
        let msg = parse("e", "slow").unwrap_err().to_string();
        assert!(msg.contains("fast=3"), "{msg}");
    }

    #[test]
    fn numeric_view() {
        assert_eq!(Value::Boolean(true).as_f64(), Some(1.0));
        assert_eq!(Value::Integer(4).as_f64(), Some(4.0));
        assert_eq!(Value::String("x".into()).as_f64(), None);
    }
}

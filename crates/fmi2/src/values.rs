//! The value store of one instance: the current value of every variable,
//! indexed by value reference.

use serde::{Deserialize, Serialize};

use crate::description::ModelDescription;
use crate::variables::{Value, ValueRef};

/// Current values of all variables of an instance. Models read parameters and
/// inputs from it and write outputs into it; the FMI layer does all checking
/// before a value lands here.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Values {
    values: Vec<Value>,
}

impl Values {
    /// The start values of a description.
    pub fn from_start(desc: &ModelDescription) -> Self {
        Values {
            values: desc.variables.iter().map(|v| v.start.clone()).collect(),
        }
    }

    /// Number of variables.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether there are no variables.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The raw value.
    pub fn get(&self, vr: ValueRef) -> Option<&Value> {
        self.values.get(vr as usize)
    }

    pub(crate) fn set(&mut self, vr: ValueRef, value: Value) {
        if let Some(slot) = self.values.get_mut(vr as usize) {
            *slot = value;
        }
    }

    /// A value set by the host through fmi2Set*. Stored like any other:
    /// the layer keeps no "was it set?" flag, so that a host writing every
    /// start value gets exactly what a host writing none gets.
    pub(crate) fn set_from_host(&mut self, vr: ValueRef, value: Value) {
        self.set(vr, value);
    }

    /// Makes `self` a copy of `src` without allocating when both hold the
    /// same variables (String values reuse their buffers): the layer keeps
    /// the last good values this way around every output computation, once
    /// per step, instead of cloning the whole store.
    pub(crate) fn copy_from(&mut self, src: &Values) {
        if self.values.len() != src.values.len() {
            self.values.clone_from(&src.values);
            return;
        }
        for (dst, s) in self.values.iter_mut().zip(&src.values) {
            match (dst, s) {
                (Value::String(d), Value::String(s)) => d.clone_from(s),
                (d, s) => *d = s.clone(),
            }
        }
    }

    /// A Real value. A value reference of another type reads as NaN, which
    /// the model's own table tests rule out.
    pub fn real(&self, vr: ValueRef) -> f64 {
        match self.get(vr) {
            Some(Value::Real(x)) => *x,
            _ => f64::NAN,
        }
    }

    /// An Integer or Enumeration value (0 for another type).
    pub fn integer(&self, vr: ValueRef) -> i32 {
        match self.get(vr) {
            Some(Value::Integer(x)) => *x,
            _ => 0,
        }
    }

    /// A Boolean value (false for another type).
    pub fn boolean(&self, vr: ValueRef) -> bool {
        matches!(self.get(vr), Some(Value::Boolean(true)))
    }

    /// A String value ("" for another type).
    pub fn string(&self, vr: ValueRef) -> &str {
        match self.get(vr) {
            Some(Value::String(s)) => s,
            _ => "",
        }
    }

    /// Writes a Real output.
    pub fn set_real(&mut self, vr: ValueRef, x: f64) {
        self.set(vr, Value::Real(x));
    }

    /// Writes an Integer output.
    pub fn set_integer(&mut self, vr: ValueRef, x: i32) {
        self.set(vr, Value::Integer(x));
    }

    /// Writes a String output.
    pub fn set_string(&mut self, vr: ValueRef, x: &str) {
        self.set(vr, Value::String(x.to_owned()));
    }

    /// Writes a Boolean output.
    pub fn set_boolean(&mut self, vr: ValueRef, x: bool) {
        self.set(vr, Value::Boolean(x));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn store(text: &str, x: f64) -> Values {
        Values {
            values: vec![
                Value::Real(x),
                Value::Integer(3),
                Value::Boolean(true),
                Value::String(text.to_owned()),
            ],
        }
    }

    #[test]
    fn copy_from_equals_a_clone_and_reuses_string_buffers() {
        let src = store("terrain/dem.csv", 1.5);
        let mut dst = store("a longer path that leaves room for the other one", -2.0);
        let buffer = match dst.get(3) {
            Some(Value::String(s)) => s.as_ptr(),
            _ => unreachable!(),
        };
        dst.copy_from(&src);
        assert_eq!(dst, src);
        match dst.get(3) {
            Some(Value::String(s)) => assert_eq!(s.as_ptr(), buffer, "the String was reallocated"),
            other => panic!("not a String: {other:?}"),
        }
        // a store of another shape becomes a plain copy
        let mut short = Values {
            values: vec![Value::Boolean(false)],
        };
        short.copy_from(&src);
        assert_eq!(short, src);
    }
}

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

    /// Copies the values of `slots` into `saved` (reusing its memory: no
    /// allocation once `saved` has held them, String buffers included).
    pub(crate) fn save(&self, slots: &[ValueRef], saved: &mut Vec<Value>) {
        saved.truncate(slots.len());
        for (i, &vr) in slots.iter().enumerate() {
            let v = &self.values[vr as usize];
            match saved.get_mut(i) {
                Some(Value::String(d)) if matches!(v, Value::String(_)) => {
                    if let Value::String(s) = v {
                        d.clone_from(s);
                    }
                }
                Some(d) => *d = v.clone(),
                None => saved.push(v.clone()),
            }
        }
    }

    /// Copies the Real values of `slots` into `saved` (reusing its memory).
    pub(crate) fn save_reals(&self, slots: &[ValueRef], saved: &mut Vec<f64>) {
        saved.clear();
        saved.extend(slots.iter().map(|&vr| self.real(vr)));
    }

    /// Puts back the Reals [`Values::save_reals`] saved for the same `slots`.
    pub(crate) fn restore_reals(&mut self, slots: &[ValueRef], saved: &[f64]) {
        for (&vr, &x) in slots.iter().zip(saved) {
            self.set_real(vr, x);
        }
    }

    /// Puts back the values [`Values::save`] saved for the same `slots`.
    pub(crate) fn restore(&mut self, slots: &[ValueRef], saved: &mut [Value]) {
        for (&vr, v) in slots.iter().zip(saved.iter_mut()) {
            std::mem::swap(&mut self.values[vr as usize], v);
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

    /// Writes a Real output (in place when the slot holds a Real: no drop
    /// of the former value, the common case of every output at every step).
    pub fn set_real(&mut self, vr: ValueRef, x: f64) {
        match self.values.get_mut(vr as usize) {
            Some(Value::Real(slot)) => *slot = x,
            Some(slot) => *slot = Value::Real(x),
            None => {}
        }
    }

    /// Writes an Integer output.
    pub fn set_integer(&mut self, vr: ValueRef, x: i32) {
        match self.values.get_mut(vr as usize) {
            Some(Value::Integer(slot)) => *slot = x,
            Some(slot) => *slot = Value::Integer(x),
            None => {}
        }
    }

    /// Writes a String output.
    pub fn set_string(&mut self, vr: ValueRef, x: &str) {
        self.set(vr, Value::String(x.to_owned()));
    }

    /// Writes a Boolean output.
    pub fn set_boolean(&mut self, vr: ValueRef, x: bool) {
        match self.values.get_mut(vr as usize) {
            Some(Value::Boolean(slot)) => *slot = x,
            Some(slot) => *slot = Value::Boolean(x),
            None => {}
        }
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
    fn typed_writes_replace_a_value_of_another_type_and_ignore_unknown_slots() {
        let mut v = store("a", 1.5);
        v.set_real(1, 2.5); // an Integer slot becomes a Real
        assert_eq!(v.get(1), Some(&Value::Real(2.5)));
        v.set_integer(3, 4); // a String slot becomes an Integer
        assert_eq!(v.get(3), Some(&Value::Integer(4)));
        v.set_boolean(0, false);
        assert_eq!(v.get(0), Some(&Value::Boolean(false)));
        v.set_real(9, 1.0); // beyond the table: nothing
        v.set_integer(9, 1);
        v.set_boolean(9, true);
        assert_eq!(v.len(), 4);
        v.set_real(1, -0.5); // in place
        v.set_integer(3, -7);
        v.set_boolean(0, true);
        assert_eq!(
            v.values,
            vec![
                Value::Boolean(true),
                Value::Real(-0.5),
                Value::Boolean(true),
                Value::Integer(-7)
            ]
        );
    }

    #[test]
    fn save_reals_and_restore_reals_put_back_the_saved_bits() {
        let mut v = store("x", -0.0);
        let slots = [0];
        let mut saved = vec![7.0, 8.0]; // a used buffer: cleared first
        v.save_reals(&slots, &mut saved);
        assert_eq!(saved.len(), 1);
        v.set_real(0, f64::INFINITY);
        v.restore_reals(&slots, &saved);
        assert_eq!(v.real(0).to_bits(), (-0.0f64).to_bits());
    }

    #[test]
    fn save_and_restore_put_back_exactly_the_saved_slots() {
        let original = store("terrain/dem.csv", 1.5);
        let mut v = original.clone();
        let slots = [0, 3];
        let mut saved = Vec::new();
        v.save(&slots, &mut saved);
        assert_eq!(
            saved,
            vec![Value::Real(1.5), Value::String("terrain/dem.csv".into())]
        );
        v.set_real(0, f64::NAN);
        v.set_string(3, "other");
        v.set_integer(1, 7); // not a saved slot: stays as written
        v.restore(&slots, &mut saved);
        assert_eq!(v.real(0), 1.5);
        assert_eq!(v.string(3), "terrain/dem.csv");
        assert_eq!(v.integer(1), 7);
        // saving again into the used buffer gives the current values
        let mut w = original.clone();
        w.set_real(0, -4.0);
        w.save(&slots, &mut saved);
        assert_eq!(saved[0], Value::Real(-4.0));
        assert_eq!(saved[1], Value::String("terrain/dem.csv".into()));
    }
}

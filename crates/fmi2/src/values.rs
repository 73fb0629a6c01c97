//! The value store of one instance: the current value of every variable,
//! indexed by value reference.
//!
//! The Reals are kept apart, densely, one `f64` per value reference (NaN at
//! the slots of the other types), and the other values beside them (`None`
//! at the Real slots): a step writes, saves and checks every Real output and
//! the host reads them, so they are plain numbers in one array (before the
//! fourteenth pass of issue 10 every value was a 32-byte [`Value`], and
//! those four passes over ~120 outputs cost ≈ 7 k instructions per
//! `rover_mer` step). A value serializes as the former `Vec<Value>`, so FMU
//! state blobs keep their shape.

use std::ops::Range;

use serde::{Deserialize, Serialize};

use crate::description::ModelDescription;
use crate::variables::{Value, ValueRef};

/// Current values of all variables of an instance. Models read parameters and
/// inputs from it and write outputs into it; the FMI layer does all checking
/// before a value lands here.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "Vec<Value>", into = "Vec<Value>")]
pub struct Values {
    /// The Real values by value reference; NaN at a slot of another type.
    reals: Vec<f64>,
    /// The values of the other types by value reference; `None` at a Real
    /// slot (whose value is in `reals`).
    others: Vec<Option<Value>>,
}

impl From<Vec<Value>> for Values {
    fn from(values: Vec<Value>) -> Values {
        let mut v = Values {
            reals: vec![f64::NAN; values.len()],
            others: vec![None; values.len()],
        };
        for (vr, x) in values.into_iter().enumerate() {
            v.put(vr, x);
        }
        v
    }
}

impl From<Values> for Vec<Value> {
    fn from(v: Values) -> Vec<Value> {
        (0..v.len()).map(|i| v.value_at(i)).collect()
    }
}

/// The value references `vrs` (ascending) as runs of consecutive ones.
pub(crate) fn runs_of(vrs: &[ValueRef]) -> Vec<Range<usize>> {
    let mut runs: Vec<Range<usize>> = Vec::new();
    for &vr in vrs {
        let i = vr as usize;
        match runs.last_mut() {
            Some(r) if r.end == i => r.end = i + 1,
            _ => runs.push(i..i + 1),
        }
    }
    runs
}

impl Values {
    /// The start values of a description.
    pub fn from_start(desc: &ModelDescription) -> Self {
        Values::from(
            desc.variables
                .iter()
                .map(|v| v.start.clone())
                .collect::<Vec<_>>(),
        )
    }

    /// Number of variables.
    pub fn len(&self) -> usize {
        self.reals.len()
    }

    /// Whether there are no variables.
    pub fn is_empty(&self) -> bool {
        self.reals.is_empty()
    }

    /// The value at index `i` (< len).
    fn value_at(&self, i: usize) -> Value {
        match &self.others[i] {
            Some(v) => v.clone(),
            None => Value::Real(self.reals[i]),
        }
    }

    /// Stores `value` at index `i` (< len), whatever the slot held.
    fn put(&mut self, i: usize, value: Value) {
        match value {
            Value::Real(x) => {
                self.reals[i] = x;
                self.others[i] = None;
            }
            other => {
                self.reals[i] = f64::NAN;
                self.others[i] = Some(other);
            }
        }
    }

    /// The value (a copy; a String is cloned).
    pub fn get(&self, vr: ValueRef) -> Option<Value> {
        let i = vr as usize;
        (i < self.len()).then(|| self.value_at(i))
    }

    /// `f` of the value at `vr` (< len), without the copy [`Values::get`]
    /// makes (a getter converting each value to the host's type).
    pub(crate) fn read_with<T>(&self, vr: ValueRef, f: impl Fn(&Value) -> T) -> Option<T> {
        let i = vr as usize;
        match self.others.get(i)? {
            Some(v) => Some(f(v)),
            None => Some(f(&Value::Real(self.reals[i]))),
        }
    }

    /// Whether the slot `vr` holds `value` (as `get(vr) == Some(value)`,
    /// without the copy).
    pub fn holds(&self, vr: ValueRef, value: &Value) -> bool {
        let i = vr as usize;
        match (self.others.get(i), value) {
            (Some(None), Value::Real(x)) => self.reals[i] == *x,
            (Some(Some(v)), value) => v == value,
            _ => false,
        }
    }

    pub(crate) fn set(&mut self, vr: ValueRef, value: Value) {
        let i = vr as usize;
        if i < self.len() {
            self.put(i, value);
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
            let k = vr as usize;
            match (saved.get_mut(i), &self.others[k]) {
                (Some(Value::String(d)), Some(Value::String(s))) => d.clone_from(s),
                (Some(d), _) => *d = self.value_at(k),
                (None, _) => saved.push(self.value_at(k)),
            }
        }
    }

    /// Copies the Reals of `runs` (contiguous value references, [`runs_of`])
    /// into `saved`, run after run (reusing its memory).
    pub(crate) fn save_real_runs(&self, runs: &[Range<usize>], saved: &mut Vec<f64>) {
        saved.clear();
        for r in runs {
            saved.extend_from_slice(&self.reals[r.clone()]);
        }
    }

    /// Puts back the Reals [`Values::save_real_runs`] saved for the same
    /// `runs` (Real slots again, whatever was written there since).
    pub(crate) fn restore_real_runs(&mut self, runs: &[Range<usize>], saved: &[f64]) {
        let mut k = 0;
        for r in runs {
            let n = r.len();
            self.reals[r.clone()].copy_from_slice(&saved[k..k + n]);
            self.others[r.clone()].fill(None);
            k += n;
        }
    }

    /// Whether every Real of `runs` is finite ([`all_finite`]).
    pub(crate) fn finite_runs(&self, runs: &[Range<usize>]) -> bool {
        runs.iter()
            .all(|r| self.reals.get(r.clone()).is_some_and(all_finite))
    }

    /// The `n` Real slots from `first` on as one slice to write, for a
    /// model writing a table of outputs with consecutive value references
    /// (slots of another type among them become Reals, as with
    /// [`Values::set_real`]); `None` if the range passes the last variable.
    pub fn reals_mut(&mut self, first: ValueRef, n: usize) -> Option<&mut [f64]> {
        let r = first as usize..(first as usize).checked_add(n)?;
        if r.end > self.len() {
            return None;
        }
        for o in &mut self.others[r.clone()] {
            if o.is_some() {
                *o = None;
            }
        }
        Some(&mut self.reals[r])
    }

    /// Puts back the values [`Values::save`] saved for the same `slots`.
    pub(crate) fn restore(&mut self, slots: &[ValueRef], saved: &mut [Value]) {
        for (&vr, v) in slots.iter().zip(saved.iter_mut()) {
            let k = vr as usize;
            match (&mut self.others[k], &mut *v) {
                // (a String back without a copy; the saved one takes the
                // current, as a swap)
                (Some(Value::String(s)), Value::String(d)) => std::mem::swap(s, d),
                (_, v) => self.put(k, v.clone()),
            }
        }
    }

    /// A Real value. A value reference of another type reads as NaN, which
    /// the model's own table tests rule out.
    #[inline]
    pub fn real(&self, vr: ValueRef) -> f64 {
        self.reals.get(vr as usize).copied().unwrap_or(f64::NAN)
    }

    /// The Real values of every slot by value reference (NaN at the other
    /// types'): what fmi2GetReal and the output checks read.
    #[inline]
    pub(crate) fn reals(&self) -> &[f64] {
        &self.reals
    }

    /// An Integer or Enumeration value (0 for another type).
    pub fn integer(&self, vr: ValueRef) -> i32 {
        match self.others.get(vr as usize) {
            Some(Some(Value::Integer(x))) => *x,
            _ => 0,
        }
    }

    /// A Boolean value (false for another type).
    pub fn boolean(&self, vr: ValueRef) -> bool {
        matches!(
            self.others.get(vr as usize),
            Some(Some(Value::Boolean(true)))
        )
    }

    /// A String value ("" for another type).
    pub fn string(&self, vr: ValueRef) -> &str {
        match self.others.get(vr as usize) {
            Some(Some(Value::String(s))) => s,
            _ => "",
        }
    }

    /// Writes a Real output (a plain store when the slot holds a Real: the
    /// common case of every output at every step).
    #[inline]
    pub fn set_real(&mut self, vr: ValueRef, x: f64) {
        let i = vr as usize;
        if let Some(slot) = self.reals.get_mut(i) {
            *slot = x;
            if self.others[i].is_some() {
                self.others[i] = None;
            }
        }
    }

    /// Writes an Integer output.
    pub fn set_integer(&mut self, vr: ValueRef, x: i32) {
        match self.others.get_mut(vr as usize) {
            Some(Some(Value::Integer(slot))) => *slot = x,
            Some(_) => self.set(vr, Value::Integer(x)),
            None => {}
        }
    }

    /// Writes a String output.
    pub fn set_string(&mut self, vr: ValueRef, x: &str) {
        self.set(vr, Value::String(x.to_owned()));
    }

    /// Writes a Boolean output.
    pub fn set_boolean(&mut self, vr: ValueRef, x: bool) {
        match self.others.get_mut(vr as usize) {
            Some(Some(Value::Boolean(slot))) => *slot = x,
            Some(_) => self.set(vr, Value::Boolean(x)),
            None => {}
        }
    }
}

/// Whether every value of `xs` is finite, without a branch per value: `0·x`
/// is ±0 for a finite `x` and NaN otherwise, summed in four independent
/// lanes (a sum of zeros is ±0, any NaN makes it NaN).
fn all_finite(xs: &[f64]) -> bool {
    let mut lanes = [0.0f64; 4];
    let mut chunks = xs.chunks_exact(4);
    for c in &mut chunks {
        for (l, x) in lanes.iter_mut().zip(c) {
            *l += 0.0 * x;
        }
    }
    let mut sum = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
    for x in chunks.remainder() {
        sum += 0.0 * x;
    }
    sum == 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn store(text: &str, x: f64) -> Values {
        Values::from(vec![
            Value::Real(x),
            Value::Integer(3),
            Value::Boolean(true),
            Value::String(text.to_owned()),
        ])
    }

    /// `read_with` hands `f` the value `get` returns, for every type of
    /// slot, and `None` past the last one.
    #[test]
    fn read_with_sees_what_get_returns() {
        let v = store("dem.csv", -0.25);
        for vr in 0..4 {
            assert_eq!(v.read_with(vr, |x| x.clone()), v.get(vr), "slot {vr}");
        }
        assert_eq!(v.read_with(4, |x| x.clone()), None);
    }

    /// `all_finite` (and so `finite_runs`) finds a NaN or ±∞ at every
    /// position of every length up to 13 (each lane and the remainder),
    /// and passes finite values of every size and sign, ±0 included.
    #[test]
    fn a_non_finite_value_is_found_wherever_it_is() {
        for n in 0..14 {
            let finite: Vec<f64> = (0..n)
                .map(|k| match k % 4 {
                    0 => -0.0,
                    1 => f64::MAX,
                    2 => -1e-300,
                    _ => 3.5,
                })
                .collect();
            assert!(all_finite(&finite), "{finite:?}");
            for k in 0..n {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    let mut xs = finite.clone();
                    xs[k] = bad;
                    assert!(!all_finite(&xs), "{bad} at {k} of {n}");
                }
            }
        }
        let v = Values::from(vec![
            Value::Real(1.0),
            Value::Real(f64::NAN),
            Value::Real(2.0),
        ]);
        assert!(v.finite_runs(&[0..1, 2..3]) && !v.finite_runs(&[0..1, 1..2]));
    }

    #[test]
    fn typed_writes_replace_a_value_of_another_type_and_ignore_unknown_slots() {
        let mut v = store("a", 1.5);
        v.set_real(1, 2.5); // an Integer slot becomes a Real
        assert_eq!(v.get(1), Some(Value::Real(2.5)));
        v.set_integer(3, 4); // a String slot becomes an Integer
        assert_eq!(v.get(3), Some(Value::Integer(4)));
        v.set_boolean(0, false);
        assert_eq!(v.get(0), Some(Value::Boolean(false)));
        v.set_real(9, 1.0); // beyond the table: nothing
        v.set_integer(9, 1);
        v.set_boolean(9, true);
        assert_eq!(v.len(), 4);
        v.set_real(1, -0.5); // in place
        v.set_integer(3, -7);
        v.set_boolean(0, true);
        assert_eq!(
            Vec::<Value>::from(v.clone()),
            vec![
                Value::Boolean(true),
                Value::Real(-0.5),
                Value::Boolean(true),
                Value::Integer(-7)
            ]
        );
    }

    #[test]
    fn real_runs_save_restore_and_check_the_saved_bits() {
        let mut v = Values::from(vec![
            Value::Real(-0.0),
            Value::Real(2.0),
            Value::Integer(1),
            Value::Real(3.0),
        ]);
        let runs = runs_of(&[0, 1, 3]);
        assert_eq!(runs, vec![0..2, 3..4]);
        let mut saved = vec![7.0, 8.0, 9.0, 10.0]; // a used buffer: cleared first
        v.save_real_runs(&runs, &mut saved);
        assert_eq!(saved.len(), 3);
        assert!(v.finite_runs(&runs));
        v.set_real(0, f64::INFINITY);
        assert!(!v.finite_runs(&runs));
        v.set_real(0, 1.0);
        v.set_integer(3, 5); // a model writing another type there
        v.set_real(1, f64::NAN);
        assert!(!v.finite_runs(&runs));
        v.restore_real_runs(&runs, &saved);
        assert_eq!(v.real(0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(v.real(1), 2.0);
        assert_eq!(v.get(3), Some(Value::Real(3.0)));
        assert_eq!(v.integer(2), 1);
        assert!(v.finite_runs(&runs));
        // an Integer slot reads as NaN, a slice write makes its slots Reals
        assert!(v.real(2).is_nan());
        let out = v.reals_mut(1, 2).expect("in range");
        out.copy_from_slice(&[4.0, 5.0]);
        assert_eq!(v.get(2), Some(Value::Real(5.0)));
        assert!(v.reals_mut(3, 2).is_none());
        assert!(v.reals_mut(u32::MAX, 2).is_none());
        // serialized as the list of values, and back
        let list = Vec::<Value>::from(v.clone());
        assert_eq!(list[2], Value::Real(5.0));
        assert_eq!(Values::from(list), v);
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

//! Partial derivatives of a contact law's wrench, for a vehicle's implicit
//! integrator (its contact Jacobian).

use crate::{ContactError, ContactInput, ContactModel, ContactOutput, SoilMemory, Support};

/// The partial derivatives of the contact wrench `w = (Fx, Fy, Fn, Mres)`
/// (longitudinal, lateral, normal force, resistance torque: the fields of
/// [`ContactOutput`]) at one [`ContactInput`] with
/// [`Support::Penetration`], in SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactPartials {
    /// `d_slip[m][k] = ∂w_m/∂s_k`, `s = (v_x, v_y, ω, rate)` (the
    /// penetration rate of [`Support::Penetration`]).
    pub d_slip: [[f64; 4]; 4],
    /// `d_depth[m] = ∂w_m/∂depth` (the penetration depth).
    pub d_depth: [f64; 4],
}

impl ContactPartials {
    /// The bit patterns of every partial (`f64::to_bits`): `d_slip` row by
    /// row, then `d_depth`; what "the same partials bit for bit" compares.
    pub fn to_bits(&self) -> [u64; 20] {
        let mut b = [0u64; 20];
        for (m, row) in self.d_slip.iter().enumerate() {
            for (k, v) in row.iter().enumerate() {
                b[4 * m + k] = v.to_bits();
            }
            b[16 + m] = self.d_depth[m].to_bits();
        }
        b
    }

    /// `Ok(self)` when every partial is finite, otherwise an error naming
    /// `model` (a law's analytic partials call it before returning).
    #[inline]
    pub fn check_finite(self, model: &str) -> Result<Self, ContactError> {
        // the common case without a branch per value: `0·x` is ±0 for a
        // finite `x`, NaN otherwise, so the sums are 0 iff all are finite
        // (four lanes side by side, one per slip column)
        let mut lanes = [0.0f64; 4];
        for row in self.d_slip.iter().chain([&self.d_depth]) {
            for (l, v) in lanes.iter_mut().zip(row) {
                *l += 0.0 * v;
            }
        }
        if lanes.iter().sum::<f64>() == 0.0 {
            return Ok(self);
        }
        match self
            .d_slip
            .iter()
            .flatten()
            .chain(&self.d_depth)
            .find(|v| !v.is_finite())
        {
            None => Ok(self),
            Some(&value) => Err(ContactError::NonFinite {
                model: model.to_owned(),
                quantity: "partials",
                value,
            }),
        }
    }
}

/// `(Fx, Fy, Fn, Mres)` of an output.
fn wrench(o: &ContactOutput) -> [f64; 4] {
    [
        o.longitudinal_force,
        o.lateral_force,
        o.normal_force,
        o.resistance_torque,
    ]
}

/// The law's answer at `input`, with `memory` when the law has memory.
fn answer(
    law: &(impl ContactModel + ?Sized),
    input: &ContactInput,
    memory: Option<&SoilMemory>,
) -> Result<ContactOutput, ContactError> {
    match memory {
        Some(m) if law.has_memory() => law.evaluate_with_memory(input, m),
        _ => law.evaluate(input),
    }
}

/// [`ContactPartials`] of `law` at `input` by forward differences (the
/// default of [`ContactModel::partials`]), `at` the law's answer at `input`
/// (with `memory`, read when the law [`ContactModel::has_memory`]). Steps:
/// `1e-7·(1 + |s_k|)` in each of `s = (v_x, v_y, ω, rate)` and `1e-9 +
/// 1e-6·depth` in the depth (one-sided differences, Nocedal & Wright,
/// *Numerical Optimization*, 2nd ed., §8.1, eq. (8.1)). With `slip =
/// false` only the rate and depth are differenced (the `v_x`, `v_y`, `ω`
/// columns stay zero). Under [`Support::Load`] the rate and depth
/// partials are zero (the load is imposed).
pub fn forward_difference_partials(
    law: &(impl ContactModel + ?Sized),
    input: &ContactInput,
    memory: Option<&SoilMemory>,
    at: &ContactOutput,
    slip: bool,
) -> Result<ContactPartials, ContactError> {
    let w = wrench(at);
    let mut p = ContactPartials::default();
    let (depth, rate) = match input.support {
        Support::Penetration { depth, rate } => (depth, rate),
        Support::Load(_) => (f64::NAN, f64::NAN),
    };
    let penetration = matches!(input.support, Support::Penetration { .. });
    let s = [input.v_x, input.v_y, input.omega, rate];
    let first = if slip { 0 } else { 3 };
    let last = if penetration { 4 } else { 3 };
    for (k, sk) in s.iter().enumerate().take(last).skip(first) {
        let h = 1e-7 * (1.0 + sk.abs());
        let mut probe = *input;
        match k {
            0 => probe.v_x += h,
            1 => probe.v_y += h,
            2 => probe.omega += h,
            _ => {
                probe.support = Support::Penetration {
                    depth,
                    rate: rate + h,
                }
            }
        }
        let w2 = wrench(&answer(law, &probe, memory)?);
        for m in 0..4 {
            p.d_slip[m][k] = (w2[m] - w[m]) / h;
        }
    }
    if penetration {
        let hd = 1e-9 + 1e-6 * depth;
        let probe = ContactInput {
            support: Support::Penetration {
                depth: depth + hd,
                rate,
            },
            ..*input
        };
        let w2 = wrench(&answer(law, &probe, memory)?);
        for m in 0..4 {
            p.d_depth[m] = (w2[m] - w[m]) / hd;
        }
    }
    Ok(p)
}

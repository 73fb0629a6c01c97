//! PID with output saturation and anti-windup by conditional integration.
//!
//! Law (seed 000, "Control law"): `u = Kp e + Ki ∫e dt + Kd de/dt`, in
//! discrete time with the step `h` of the caller:
//! `I_k = I_{k-1} + e_k h` (the integral includes the current error, as the
//! product's Python double-PID of `tools/demo/double_pid.py` does),
//! `D_k = (e_k − e_{k−1}) / h` (0 on the first call and for `h = 0`),
//! `u_k = Kp e_k + Ki I_k + Kd D_k`, output `clamp(u_k, −u_max, u_max)`.
//!
//! Anti-windup: conditional integration (also called clamping), Åström and
//! Hägglund, *Advanced PID Control*, ISA 2006, §3.5 "Integrator windup":
//! the integral is not updated on a step where the output with the updated
//! integral would be saturated and the error has the sign that drives it
//! further into saturation; on the step that reaches the limit it advances
//! only to the value that puts the output exactly on the limit. The integral
//! then stays there until the error reverses.

use serde::{Deserialize, Serialize};

/// Proportional, integral and derivative gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain, per second.
    pub ki: f64,
    /// Derivative gain, seconds.
    pub kd: f64,
}

/// The memory of one PID.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PidState {
    /// `∫e dt` so far.
    pub integral: f64,
    /// The previous error (for the derivative), `None` before the first call.
    pub last_error: Option<f64>,
}

/// One evaluation of a PID.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidOutput {
    /// `Kp e + Ki I + Kd D` before the saturation.
    pub unsaturated: f64,
    /// The output, saturated to `±limit`.
    pub output: f64,
    /// Whether the output is at its limit.
    pub saturated: bool,
    /// Whether the integral was updated on this call.
    pub integrated: bool,
}

/// A PID with a symmetric output limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid {
    /// The gains.
    pub gains: Gains,
    /// Output limit `u_max > 0` (`f64::INFINITY` for none).
    pub limit: f64,
}

impl Pid {
    /// Evaluates the PID for the error `e` over a step `h ≥ 0` and updates
    /// its memory. `hold` forbids the integral update (used by a cascade: the
    /// outer loop holds its integral while the inner loop is saturated).
    pub fn update(&self, s: &mut PidState, e: f64, h: f64, hold: bool) -> PidOutput {
        let Gains { kp, ki, kd } = self.gains;
        let derivative = match s.last_error {
            Some(last) if h > 0.0 => (e - last) / h,
            _ => 0.0,
        };
        let candidate = s.integral + e * h;
        let u_candidate = kp * e + ki * candidate + kd * derivative;
        let winds_up = u_candidate.abs() > self.limit && (ki * e) * u_candidate > 0.0;
        let integrated = !hold && !winds_up;
        if integrated {
            s.integral = candidate;
        } else if !hold && winds_up {
            // integrate only up to the value that puts the output on the limit
            let on_limit = (u_candidate.signum() * self.limit - kp * e - kd * derivative) / ki;
            if (on_limit - s.integral) * ki * e > 0.0 {
                s.integral = on_limit;
            }
        }
        s.last_error = Some(e);
        let unsaturated = kp * e + ki * s.integral + kd * derivative;
        let output = unsaturated.clamp(-self.limit, self.limit);
        PidOutput {
            unsaturated,
            output,
            saturated: unsaturated.abs() >= self.limit,
            integrated,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const G: Gains = Gains {
        kp: 2.0,
        ki: 0.5,
        kd: 0.1,
    };

    #[test]
    fn step_response_of_an_unsaturated_pid_is_the_discrete_closed_form() {
        // Constant error e from k = 0: u_k = Kp e + Ki (k+1) h e (+ 0 derivative).
        let pid = Pid {
            gains: G,
            limit: f64::INFINITY,
        };
        let (e, h) = (0.3, 0.01);
        let mut s = PidState::default();
        for k in 0..200 {
            let u = pid.update(&mut s, e, h, false);
            assert_relative_eq!(
                u.output,
                G.kp * e + G.ki * (k + 1) as f64 * h * e,
                max_relative = 1e-12
            );
            assert!(!u.saturated && u.integrated);
        }
    }

    #[test]
    fn derivative_is_the_backward_difference() {
        let pid = Pid {
            gains: Gains {
                kp: 0.0,
                ki: 0.0,
                kd: 0.1,
            },
            limit: f64::INFINITY,
        };
        let mut s = PidState::default();
        assert_eq!(pid.update(&mut s, 1.0, 0.01, false).output, 0.0);
        assert_relative_eq!(
            pid.update(&mut s, 1.5, 0.01, false).output,
            0.1 * 0.5 / 0.01,
            max_relative = 1e-12
        );
    }

    #[test]
    fn output_is_saturated_and_the_integral_stops_at_saturation() {
        // Kp e = 1 < limit 2: the integral grows until Kp e + Ki I would pass
        // the limit, then stays: Ki I <= limit - Kp e + Ki e h (the last
        // accepted update is at most one step past the crossing).
        let pid = Pid {
            gains: Gains {
                kp: 1.0,
                ki: 1.0,
                kd: 0.0,
            },
            limit: 2.0,
        };
        let (e, h) = (1.0, 0.01);
        let mut s = PidState::default();
        let mut held = 0;
        for _ in 0..1000 {
            let u = pid.update(&mut s, e, h, false);
            assert!(u.output <= 2.0);
            if !u.integrated {
                held += 1;
            }
        }
        // without anti-windup the integral would be 10 after 10 s; it stops
        // where Kp e + Ki I = limit: I = 1
        assert_relative_eq!(s.integral, 1.0, max_relative = 1e-12);
        assert_relative_eq!(
            pid.update(&mut s, e, h, false).output,
            2.0,
            max_relative = 1e-12
        );
        assert!(held > 900);
        // and the output leaves saturation as soon as the error reverses
        let u = pid.update(&mut s, -0.5, h, false);
        assert!(u.output < 2.0 && !u.saturated);
    }

    #[test]
    fn hold_freezes_the_integral() {
        let pid = Pid {
            gains: G,
            limit: f64::INFINITY,
        };
        let mut s = PidState::default();
        pid.update(&mut s, 1.0, 0.1, false);
        let before = s.integral;
        let u = pid.update(&mut s, 1.0, 0.1, true);
        assert_eq!(s.integral, before);
        assert!(!u.integrated);
    }
}

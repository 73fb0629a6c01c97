//! An adaptive explicit Runge–Kutta integrator for small non-stiff ODEs
//! `y' = f(t, y)`, `y ∈ ℝᴺ`: Dormand–Prince 5(4) with its continuous
//! (dense) output, step-size control and event location.
//!
//! * Method: the 7-stage FSAL pair of Dormand & Prince, "A family of
//!   embedded Runge–Kutta formulae", J. Comp. Appl. Math. 6 (1980) 19–26;
//!   coefficients as tabulated in Hairer, Nørsett & Wanner, *Solving Ordinary
//!   Differential Equations I* (2nd ed., 1993), §II.5 Table 5.2. The solution
//!   is advanced with the 5th-order weights (local extrapolation), the
//!   difference to the embedded 4th-order solution is the error estimate.
//! * Error norm and step-size control: Hairer–Nørsett–Wanner §II.4
//!   ("Automatic step size control"): `err = √(1/N Σ (eᵢ/scᵢ)²)`,
//!   `scᵢ = atol + rtol·max(|y0ᵢ|, |y1ᵢ|)`; a step is accepted when
//!   `err ≤ 1` and the next step is `h·min(facmax, max(facmin, 0.9·err^(−1/5)))`
//!   (no increase right after a rejection).
//! * Starting step: the algorithm of §II.4 ("Starting step size", p. 169).
//! * Dense output: the 4th-order continuous extension of Shampine (1986) for
//!   this pair, §II.6 ("Dense output", the coefficients `d1..d7` given there):
//!   `y(t0 + sh) = r0 + s(r1 + (1−s)(r2 + s(r3 + (1−s)r4)))` with `r0 = y0`,
//!   `r1 = y1 − y0`, `r2 = hk1 − r1`, `r3 = r1 − hk7 − r2`, `r4 = h Σ dⱼkⱼ`.
//!   One set of dense coefficients per step, no extra
//!   evaluation of `f`.
//! * Event location: a switching function `g(t, y, f)` whose sign change from
//!   `> 0` to `≤ 0` across an accepted step is located on the dense output by
//!   the Illinois variant of regula falsi (Dowell & Jarratt, BIT 11 (1971)
//!   168–174), as §II.6 "Event location" suggests; the integration stops at
//!   the located time (the state there is the dense output).
//!
//! The driver [`integrate`] lands exactly on `t_end` (the last step is
//! clipped; a step that would end within 1 % of `h` of `t_end` is stretched
//! to it, §II.4's `1.01` rule), and hands back the proposed next step so that
//! a caller that integrates in pieces (an FMU between communication points)
//! continues with the controller's step size.

/// Tolerances and limits of [`integrate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// Relative tolerance (of `max(|y0|, |y1|)` per component), > 0.
    pub rtol: f64,
    /// Absolute tolerance per component, > 0.
    pub atol: f64,
    /// Largest step, > 0.
    pub h_max: f64,
    /// Largest number of attempted steps one call may take.
    pub max_steps: u64,
}

/// Why [`integrate`] stopped before `t_end` without an event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OdeError {
    /// The controller asked for a step below round-off of `t` (the solution
    /// or `f` became non-finite, or the problem is too stiff for the method).
    StepSizeUnderflow {
        /// Time reached, s.
        t: f64,
        /// The step asked for.
        h: f64,
    },
    /// More than [`Config::max_steps`] attempted steps.
    Budget {
        /// Time reached.
        t: f64,
        /// Steps attempted.
        steps: u64,
    },
}

/// An event located by [`integrate`]: the switching function turned `≤ 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event<const N: usize> {
    /// Time of the event: the end of the final bracket, where `g ≤ 0`
    /// (within [`EVENT_TIME_TOL`] of the root).
    pub t: f64,
    /// State there (dense output).
    pub y: [f64; N],
}

/// Width, relative to the step, to which an event's bracket is narrowed.
pub const EVENT_TIME_TOL: f64 = 1e-12;

/// Outcome of [`integrate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run<const N: usize> {
    /// Time reached: `t_end`, or the event's time.
    pub t: f64,
    /// State at `t`.
    pub y: [f64; N],
    /// Step size proposed for the next call.
    pub h_next: f64,
    /// Evaluations of `f` (the event's root search included).
    pub evaluations: u64,
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Evaluations of the switching function.
    pub event_evaluations: u64,
    /// The event, if one was found (then `t` and `y` are its).
    pub event: Option<Event<N>>,
}

// Dormand–Prince 5(4) (Hairer–Nørsett–Wanner I, Table II.5.2): nodes,
// stage weights (row i: a_i1..a_i,i-1; row 7 = the 5th-order weights b,
// FSAL), b − b̂ for the error estimate, and Shampine's dense-output
// weights d (§II.6).
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
#[rustfmt::skip]
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
#[rustfmt::skip]
const E: [f64; 7] = [
    71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0,
];
#[rustfmt::skip]
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0, 0.0, 87487479700.0 / 32700410799.0, -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0, -1453857185.0 / 822651844.0, 69997945.0 / 29380423.0,
];

const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;

/// One attempted Dormand–Prince step from `(t0, y0)` with `k1 = f(t0, y0)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step<const N: usize> {
    /// Start time.
    pub t0: f64,
    /// Step size.
    pub h: f64,
    /// 5th-order solution at `t0 + h`.
    pub y1: [f64; N],
    /// `f(t0 + h, y1)` (the next step's `k1`).
    pub k7: [f64; N],
    /// Scaled error norm (accept when `≤ 1`; NaN when the stages are not finite).
    pub err: f64,
    /// Dense-output coefficients `y0, Δ, hk1 − Δ, Δ − hk7 − (hk1 − Δ), h Σ dⱼkⱼ`.
    rcont: [[f64; N]; 5],
}

impl<const N: usize> Step<N> {
    /// Attempts a step of size `h`; `f` is evaluated six times.
    pub fn attempt<F: FnMut(f64, &[f64; N]) -> [f64; N]>(
        f: &mut F,
        t0: f64,
        y0: &[f64; N],
        k1: &[f64; N],
        h: f64,
        cfg: &Config,
    ) -> Step<N> {
        let mut k = [[0.0; N]; 7];
        k[0] = *k1;
        let mut y1 = *y0;
        for i in 1..7 {
            let mut yi = *y0;
            for (n, v) in yi.iter_mut().enumerate() {
                let s: f64 = (0..i).map(|j| A[i][j] * k[j][n]).sum();
                *v += h * s;
            }
            k[i] = f(t0 + C[i] * h, &yi);
            if i == 6 {
                y1 = yi; // FSAL: the last stage is evaluated at the solution
            }
        }
        let dot = |w: &[f64; 7], n: usize| -> f64 { (0..7).map(|j| w[j] * k[j][n]).sum() };
        let mut sum = 0.0;
        let mut rcont = [[0.0; N]; 5];
        for i in 0..N {
            let e = h * dot(&E, i);
            let sc = cfg.atol + cfg.rtol * y0[i].abs().max(y1[i].abs());
            sum += (e / sc) * (e / sc);
            let dy = y1[i] - y0[i];
            let bspl = h * k1[i] - dy;
            rcont[0][i] = y0[i];
            rcont[1][i] = dy;
            rcont[2][i] = bspl;
            rcont[3][i] = dy - h * k[6][i] - bspl;
            rcont[4][i] = h * dot(&D, i);
        }
        let k7 = k[6];
        let err = (sum / N as f64).sqrt();
        let finite = y1.iter().chain(k7.iter()).all(|x| x.is_finite());
        Step {
            t0,
            h,
            y1,
            k7,
            err: if finite { err } else { f64::NAN },
            rcont,
        }
    }

    /// Dense output at `t` (4th order, meant for `t` in `[t0, t0 + h]`).
    pub fn dense(&self, t: f64) -> [f64; N] {
        let s = (t - self.t0) / self.h;
        let s1 = 1.0 - s;
        let r = &self.rcont;
        let mut y = [0.0; N];
        for (i, yi) in y.iter_mut().enumerate() {
            *yi = r[0][i] + s * (r[1][i] + s1 * (r[2][i] + s * (r[3][i] + s1 * r[4][i])));
        }
        y
    }
}

/// The weighted RMS norm of §II.4 eq. (4.11) with `scᵢ = atol + rtol|yᵢ|`.
fn norm<const N: usize>(v: &[f64; N], y: &[f64; N], cfg: &Config) -> f64 {
    let s: f64 = v
        .iter()
        .zip(y)
        .map(|(vi, yi)| {
            let q = vi / (cfg.atol + cfg.rtol * yi.abs());
            q * q
        })
        .sum();
    (s / N as f64).sqrt()
}

/// Starting step (Hairer–Nørsett–Wanner I, §II.4, p. 169, for order 5):
/// `h0 = 0.01‖y0‖/‖f0‖`, one explicit Euler step to estimate `‖y''‖`,
/// `h1 = (0.01/max(‖f0‖, ‖y''‖))^(1/5)`, `h = min(100 h0, h1, h_max)`.
/// Costs one evaluation of `f`.
pub fn initial_step<const N: usize, F: FnMut(f64, &[f64; N]) -> [f64; N]>(
    f: &mut F,
    t0: f64,
    y0: &[f64; N],
    f0: &[f64; N],
    cfg: &Config,
) -> f64 {
    let d0 = norm(y0, y0, cfg);
    let d1 = norm(f0, y0, cfg);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    }
    .min(cfg.h_max);
    let mut y1 = *y0;
    for (v, d) in y1.iter_mut().zip(f0) {
        *v += h0 * d;
    }
    let f1 = f(t0 + h0, &y1);
    let mut df = [0.0; N];
    for i in 0..N {
        df[i] = f1[i] - f0[i];
    }
    let d2 = norm(&df, y0, cfg) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    let h = (100.0 * h0).min(h1).min(cfg.h_max);
    if h.is_finite() && h > 0.0 { h } else { h0 }
}

/// Illinois regula falsi on `[a, b]` with `ga > 0 ≥ gb`: narrows the
/// bracket to `tol` (or 60 iterations) and returns its end where `g ≤ 0`
/// with the number of evaluations.
fn illinois<G: FnMut(f64) -> f64>(
    g: &mut G,
    mut a: f64,
    mut ga: f64,
    mut b: f64,
    mut gb: f64,
    tol: f64,
) -> (f64, u64) {
    let mut n = 0;
    let mut side = 0i8; // which end was kept last: -1 a, +1 b
    while (b - a).abs() > tol && n < 60 {
        let mut c = (a * gb - b * ga) / (gb - ga);
        if c.is_nan() || c <= a.min(b) || c >= a.max(b) {
            c = 0.5 * (a + b);
        }
        let gc = g(c);
        n += 1;
        if gc > 0.0 {
            a = c;
            ga = gc;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        } else {
            b = c;
            gb = gc;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        }
    }
    (b, n)
}

/// Integrates `y' = f(t, y)` from `(t0, y0)` to `t_end` (> `t0`), or until the
/// switching function `g(t, y, f(t, y))` turns from `> 0` to `≤ 0`.
///
/// `h_start` is the first step to try (`None`: [`initial_step`]); the run's
/// [`Run::h_next`] continues a piecewise integration.
pub fn integrate<const N: usize, F, G>(
    mut f: F,
    t0: f64,
    y0: [f64; N],
    t_end: f64,
    h_start: Option<f64>,
    cfg: &Config,
    mut g: Option<G>,
) -> Result<Run<N>, OdeError>
where
    F: FnMut(f64, &[f64; N]) -> [f64; N],
    G: FnMut(f64, &[f64; N], &[f64; N]) -> f64,
{
    let mut evals = 0u64;
    let mut counted = |t: f64, y: &[f64; N]| {
        evals += 1;
        f(t, y)
    };
    let (mut t, mut y) = (t0, y0);
    let mut k1 = counted(t, &y);
    let mut h = match h_start {
        Some(h) if h > 0.0 && h.is_finite() => h.min(cfg.h_max),
        _ => initial_step(&mut counted, t, &y, &k1, cfg),
    };
    let mut event_evals = 0u64;
    let mut g_prev = match g.as_mut() {
        Some(g) => {
            event_evals += 1;
            g(t, &y, &k1)
        }
        None => 0.0,
    };
    let (mut accepted, mut rejected) = (0u64, 0u64);
    let mut just_rejected = false;
    loop {
        let remaining = t_end - t;
        if remaining <= 0.0 {
            break;
        }
        if accepted + rejected >= cfg.max_steps {
            return Err(OdeError::Budget {
                t,
                steps: accepted + rejected,
            });
        }
        let proposed = h;
        let last = t + 1.01 * h >= t_end;
        let h_try = if last { remaining } else { h };
        if h_try.is_nan() || h_try <= (t.abs() * f64::EPSILON * 4.0).max(f64::MIN_POSITIVE) {
            return Err(OdeError::StepSizeUnderflow { t, h: h_try });
        }
        let step = Step::attempt(&mut counted, t, &y, &k1, h_try, cfg);
        if step.err.is_nan() {
            rejected += 1;
            just_rejected = true;
            h = h_try * FAC_MIN;
            continue;
        }
        let fac_raw = SAFETY * step.err.powf(-0.2);
        if step.err > 1.0 {
            rejected += 1;
            just_rejected = true;
            h = h_try * fac_raw.max(FAC_MIN);
            continue;
        }
        accepted += 1;
        let grow = if just_rejected { 1.0 } else { FAC_MAX };
        let h_new = (h_try * fac_raw.clamp(FAC_MIN, grow)).min(cfg.h_max);
        // a clipped last step says little about the step size: keep the
        // proposal unless its error estimate asks for less
        h = if last && h_try < proposed {
            proposed.min(h_try * fac_raw).max(h_new).min(cfg.h_max)
        } else {
            h_new
        };
        just_rejected = false;
        let t1 = if last { t_end } else { t + h_try };
        if let Some(gf) = g.as_mut() {
            event_evals += 1;
            let g1 = gf(t1, &step.y1, &step.k7);
            if g_prev > 0.0 && g1 <= 0.0 {
                let mut along = |tc: f64| {
                    let yc = step.dense(tc);
                    let fc = counted(tc, &yc);
                    gf(tc, &yc, &fc)
                };
                let tol = EVENT_TIME_TOL * h_try.max(t.abs());
                let (te, n) = illinois(&mut along, t, g_prev, t1, g1, tol);
                event_evals += n;
                let ye = if te == t1 { step.y1 } else { step.dense(te) };
                return Ok(Run {
                    t: te,
                    y: ye,
                    h_next: h,
                    evaluations: evals,
                    accepted,
                    rejected,
                    event_evaluations: event_evals,
                    event: Some(Event { t: te, y: ye }),
                });
            }
            g_prev = g1;
        }
        t = t1;
        y = step.y1;
        k1 = step.k7;
    }
    Ok(Run {
        t,
        y,
        h_next: h,
        evaluations: evals,
        accepted,
        rejected,
        event_evaluations: event_evals,
        event: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const CFG: Config = Config {
        rtol: 1e-8,
        atol: 1e-10,
        h_max: 10.0,
        max_steps: 100_000,
    };

    fn osc(_t: f64, y: &[f64; 2]) -> [f64; 2] {
        [y[1], -y[0]]
    }

    #[test]
    fn harmonic_oscillator_matches_the_closed_form_and_lands_on_t_end() {
        let r = integrate(
            osc,
            0.0,
            [1.0, 0.0],
            10.0,
            None,
            &CFG,
            None::<fn(f64, &[f64; 2], &[f64; 2]) -> f64>,
        )
        .unwrap();
        assert_eq!(r.t, 10.0);
        assert!((r.y[0] - 10f64.cos()).abs() < 1e-6, "{:?}", r.y);
        assert!((r.y[1] + 10f64.sin()).abs() < 1e-6, "{:?}", r.y);
        // far fewer steps than a fixed-step method needs at this accuracy
        assert!(r.accepted < 300, "{}", r.accepted);
    }

    #[test]
    fn the_local_error_is_fifth_order_and_the_dense_output_fourth() {
        // y' = y from y(0) = 1: one step of h, error of y1 ~ h^6, of the
        // dense output at mid-step ~ h^5 (halving h divides by 64 and 32).
        let f = |_t: f64, y: &[f64; 1]| [y[0]];
        let errs = |h: f64| {
            let mut ff = f;
            let s = Step::attempt(&mut ff, 0.0, &[1.0], &[1.0], h, &CFG);
            let mid = s.dense(0.5 * h)[0] - (0.5 * h).exp();
            ((s.y1[0] - h.exp()).abs(), mid.abs())
        };
        let (e1, d1) = errs(0.2);
        let (e2, d2) = errs(0.1);
        let (p_step, p_dense) = ((e1 / e2).log2(), (d1 / d2).log2());
        assert!((5.6..6.4).contains(&p_step), "step local order {p_step}");
        assert!((4.6..5.4).contains(&p_dense), "dense local order {p_dense}");
        // the dense output interpolates both ends
        let mut ff = f;
        let s = Step::attempt(&mut ff, 0.0, &[1.0], &[1.0], 0.3, &CFG);
        assert_eq!(s.dense(0.0)[0], 1.0);
        assert!((s.dense(0.3)[0] - s.y1[0]).abs() < 1e-15);
    }

    #[test]
    fn an_event_is_located_on_the_dense_output() {
        // y = cos t crosses zero at π/2, y' = -sin t
        let g = |_t: f64, y: &[f64; 2], _f: &[f64; 2]| y[0];
        let r = integrate(osc, 0.0, [1.0, 0.0], 10.0, None, &CFG, Some(g)).unwrap();
        let e = r.event.expect("the event");
        assert!((e.t - std::f64::consts::FRAC_PI_2).abs() < 1e-8, "{}", e.t);
        assert!(e.y[0] <= 0.0, "the event state is past the crossing");
        assert_eq!(r.t, e.t);
    }

    #[test]
    fn pieces_land_on_every_end_point_and_agree_with_one_run() {
        let one = integrate(
            osc,
            0.0,
            [1.0, 0.0],
            3.0,
            None,
            &CFG,
            None::<fn(f64, &[f64; 2], &[f64; 2]) -> f64>,
        )
        .unwrap();
        let (mut t, mut y, mut h) = (0.0, [1.0, 0.0], None);
        for k in 1..=300 {
            let te = k as f64 * 0.01;
            let r = integrate(
                osc,
                t,
                y,
                te,
                h,
                &CFG,
                None::<fn(f64, &[f64; 2], &[f64; 2]) -> f64>,
            )
            .unwrap();
            assert_eq!(r.t, te);
            (t, y, h) = (r.t, r.y, Some(r.h_next));
        }
        assert!((y[0] - one.y[0]).abs() < 1e-7 && (y[1] - one.y[1]).abs() < 1e-7);
    }

    #[test]
    fn a_non_finite_right_hand_side_ends_in_step_size_underflow() {
        let f = |_t: f64, y: &[f64; 1]| [if y[0] > 2.0 { f64::NAN } else { y[0] }];
        let r = integrate(
            f,
            0.0,
            [1.0],
            5.0,
            None,
            &CFG,
            None::<fn(f64, &[f64; 1], &[f64; 1]) -> f64>,
        );
        assert!(
            matches!(r, Err(OdeError::StepSizeUnderflow { .. })),
            "{r:?}"
        );
        let tight = Config {
            max_steps: 3,
            ..CFG
        };
        let r = integrate(
            osc,
            0.0,
            [1.0, 0.0],
            5.0,
            None,
            &tight,
            None::<fn(f64, &[f64; 2], &[f64; 2]) -> f64>,
        );
        assert!(matches!(r, Err(OdeError::Budget { steps: 3, .. })), "{r:?}");
    }
}

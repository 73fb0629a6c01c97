//! Pacejka's magic formula as a tire–road contact law.
//!
//! # Model
//! Seed 000 (Sapienza rocker-bogie slides, "Slip estimator and Pacejka's
//! magic formula") computes the traction of each wheel as `T = μ(σ)·N` with
//!
//! `μ(σ) = D·sin(C·atan(B·σ − E·(B·σ − atan(B·σ))))`
//!
//! and `σ` the seed-000 slip ratio, positive when driving
//! ([`contact::slip_ratio_drive_positive`]). This crate uses:
//! * **Longitudinal force** `Fx = μx(σ)·Fn` with the coefficients
//!   `B, C, D, E` of [`PacejkaParams::longitudinal`].
//! * **Lateral force** `Fy = −μy(α)·Fn` with the coefficients of
//!   [`PacejkaParams::lateral`] applied to the slip angle
//!   `α = atan2(v_y, |v_x|)` in radians ([`contact::slip_angle`]). The minus
//!   sign makes the force oppose the lateral sliding velocity `v_y`.
//! * **Combined slip (friction ellipse)** — each pure-slip force is bounded
//!   by its peak `|Fx| ≤ Dx·Fn`, `|Fy| ≤ Dy·Fn`. When both act, the force
//!   vector is kept inside the friction ellipse
//!   `(Fx/Dx)² + (Fy/Dy)² ≤ Fn²`: if `ρ = |(Fx/Dx, Fy/Dy)| > Fn`, both
//!   components are multiplied by `Fn/ρ`, which keeps the direction of the
//!   force and puts it on the ellipse. This simple scaling (rather than
//!   Pacejka's weighting functions, which need more coefficients than the
//!   seeds give) never changes a pure-slip answer and never lets the
//!   combined force exceed the available grip.
//! * **Normal force** — [`contact::NormalCompliance`] as in the Coulomb law:
//!   spring–damper (seed 004 eq. 3) under penetration, the imposed load on a
//!   rigid ground (sinkage 0) under [`contact::Support::Load`].
//! * **Resistance torque** `T = Fx·r` (positive opposes a positive spin).
//!
//! # Presets
//! [`Preset`] holds the longitudinal coefficients of the MATLAB/Simscape
//! *Tire-Road Interaction (Magic Formula)* block (dry tarmac, wet tarmac,
//! snow, ice), as reproduced in the project's design note
//! `TERRAMECHANICS-DATA.md`. The coefficients are the published data; the
//! dry-tarmac "sanity values" of that note (0.73562 / 0.95584 / 0.99918 at
//! slip 0.05 / 0.1 / 0.2) are the formula evaluated, not measurements — no
//! published force–slip values for these presets were found — and are
//! tested here as such. The source gives no lateral set: the presets use the same
//! coefficients laterally (an isotropic tire, slip angle in radians), which
//! is an assumption of this crate.
#![forbid(unsafe_code)]

pub use contact::ParamError;
use contact::{
    ContactError, ContactInput, ContactModel, ContactOutput, ContactPartials, NormalCompliance,
    SLIP_VELOCITY_FLOOR, SoilMemory, Support, slip_angle, slip_ratio_drive_positive,
};
use serde::{Deserialize, Serialize};

/// Coefficients of one magic-formula curve
/// `y(x) = D·sin(C·atan(B·x − E·(B·x − atan(B·x))))`, dimensionless
/// (`x` a slip ratio or a slip angle in rad, `y` a friction coefficient).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MagicFormula {
    /// Stiffness factor B, per unit of `x` (`0 < B ≤ 100`). The initial slope
    /// of the curve is `B·C·D`.
    pub b: f64,
    /// Shape factor C (`0 < C ≤ 2.5`). `C > 1` gives a peak followed by a
    /// decline to the sliding value `D·sin(C·π/2)`; `C ≤ 1` a curve rising
    /// monotonically to `D·sin(C·π/2)`.
    pub c: f64,
    /// Peak factor D, the peak friction coefficient (`0 ≤ D ≤ 5`).
    pub d: f64,
    /// Curvature factor E (`−10 ≤ E ≤ 1`); shapes the curve around the peak.
    /// `E ≤ 1` keeps the inner argument monotonic in `x`.
    pub e: f64,
}

fn check(name: &str, value: f64, ok: bool, rule: &'static str) -> Result<(), ParamError> {
    ParamError::check("Pacejka", name, value, ok, rule)
}

impl MagicFormula {
    /// Evaluates `D·sin(C·atan(B·x − E·(B·x − atan(B·x))))`.
    pub fn eval(&self, x: f64) -> f64 {
        let bx = self.b * x;
        let phi = bx - self.e * (bx - bx.atan());
        self.d * (self.c * phi.atan()).sin()
    }

    /// `y(x)` and its slope `dy/dx = D·cos(C·atan φ)·C/(1 + φ²)·B·(1 − E +
    /// E/(1 + (Bx)²))`, `φ = B·x − E·(B·x − atan(B·x))` (the derivative of
    /// [`MagicFormula::eval`] by the chain rule).
    pub fn eval_with_slope(&self, x: f64) -> (f64, f64) {
        let bx = self.b * x;
        let phi = bx - self.e * (bx - bx.atan());
        let dphi = self.b * (1.0 - self.e + self.e / (1.0 + bx * bx));
        let (s, c) = (self.c * phi.atan()).sin_cos();
        (self.d * s, self.d * c * self.c / (1.0 + phi * phi) * dphi)
    }

    /// The positive input at which the curve peaks (`y = D`), or `None` when
    /// `C ≤ 1` (no interior peak: the curve rises to its asymptote).
    ///
    /// The peak is where `C·atan(φ) = π/2`, i.e. `φ(x) = tan(π/(2C))`, with
    /// `φ(x) = B·x − E·(B·x − atan(B·x))` increasing in `x` for `E ≤ 1`; it
    /// is found by bisection to machine precision.
    pub fn peak_input(&self) -> Option<f64> {
        if self.c <= 1.0 || self.b <= 0.0 {
            return None;
        }
        let target = (std::f64::consts::FRAC_PI_2 / self.c).tan();
        let phi = |x: f64| {
            let bx = self.b * x;
            bx - self.e * (bx - bx.atan())
        };
        let mut hi = 1.0 / self.b;
        let mut steps = 0;
        while phi(hi) < target {
            hi *= 2.0;
            steps += 1;
            if steps > 200 {
                return None;
            }
        }
        let mut lo = 0.0;
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if phi(mid) < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(0.5 * (lo + hi))
    }

    /// Checks the coefficient ranges; `which` prefixes the names in errors.
    pub fn validate(&self, which: &str) -> Result<(), ParamError> {
        check(
            &format!("{which}.B"),
            self.b,
            self.b > 0.0 && self.b <= 100.0,
            "0 < B <= 100",
        )?;
        check(
            &format!("{which}.C"),
            self.c,
            self.c > 0.0 && self.c <= 2.5,
            "0 < C <= 2.5",
        )?;
        check(
            &format!("{which}.D"),
            self.d,
            (0.0..=5.0).contains(&self.d),
            "0 <= D <= 5",
        )?;
        check(
            &format!("{which}.E"),
            self.e,
            (-10.0..=1.0).contains(&self.e),
            "-10 <= E <= 1",
        )
    }
}

/// Road surfaces of the MATLAB/Simscape Tire-Road Interaction (Magic Formula)
/// block.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Preset {
    /// B = 10, C = 1.9, D = 1, E = 0.97.
    DryTarmac,
    /// B = 12, C = 2.3, D = 0.82, E = 1.
    WetTarmac,
    /// B = 5, C = 2, D = 0.3, E = 1.
    Snow,
    /// B = 4, C = 2, D = 0.1, E = 1.
    Ice,
}

impl Preset {
    /// Every preset, in declaration order.
    pub const ALL: [Preset; 4] = [
        Preset::DryTarmac,
        Preset::WetTarmac,
        Preset::Snow,
        Preset::Ice,
    ];

    /// The longitudinal magic-formula coefficients of this surface
    /// (MATLAB/Simscape Tire-Road Interaction presets, reproduced in
    /// TERRAMECHANICS-DATA.md).
    pub fn coefficients(self) -> MagicFormula {
        let (b, c, d, e) = match self {
            Preset::DryTarmac => (10.0, 1.9, 1.0, 0.97),
            Preset::WetTarmac => (12.0, 2.3, 0.82, 1.0),
            Preset::Snow => (5.0, 2.0, 0.3, 1.0),
            Preset::Ice => (4.0, 2.0, 0.1, 1.0),
        };
        MagicFormula { b, c, d, e }
    }

    /// Full parameters: the preset's coefficients longitudinally and
    /// laterally (isotropic assumption, see the crate docs) and the default
    /// normal compliance.
    pub fn params(self) -> PacejkaParams {
        let mf = self.coefficients();
        PacejkaParams {
            longitudinal: mf,
            lateral: mf,
            compliance: NormalCompliance::default(),
        }
    }
}

/// Parameters of the magic-formula contact law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PacejkaParams {
    /// Curve of `Fx/Fn` against the seed-000 slip ratio σ.
    pub longitudinal: MagicFormula,
    /// Curve of `−Fy/Fn` against the slip angle α (rad).
    pub lateral: MagicFormula,
    /// Normal spring–damper (seed 004 eq. 3). Default Kw = 1e6 N/m,
    /// Dw = 1e4 N·s/m.
    pub compliance: NormalCompliance,
}

impl Default for PacejkaParams {
    /// [`Preset::DryTarmac`].
    fn default() -> Self {
        Preset::DryTarmac.params()
    }
}

impl PacejkaParams {
    /// Checks every parameter against its allowed range.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.longitudinal.validate("longitudinal")?;
        self.lateral.validate("lateral")?;
        self.compliance.validate("Pacejka")
    }
}

/// The magic-formula contact model (see the crate documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Pacejka {
    params: PacejkaParams,
}

impl Pacejka {
    /// Builds the model after validating `params`.
    pub fn new(params: PacejkaParams) -> Result<Pacejka, ParamError> {
        params.validate()?;
        Ok(Pacejka { params })
    }

    /// The model for a preset surface.
    pub fn preset(preset: Preset) -> Pacejka {
        Pacejka {
            params: preset.params(),
        }
    }

    /// The (validated) parameters.
    pub fn params(&self) -> &PacejkaParams {
        &self.params
    }
}

impl ContactModel for Pacejka {
    fn name(&self) -> &str {
        "pacejka"
    }

    fn evaluate(&self, input: &ContactInput) -> Result<ContactOutput, ContactError> {
        input.validate()?;
        let p = &self.params;
        let normal_force = p.compliance.normal_force(input.support);
        let sigma = slip_ratio_drive_positive(input.radius * input.omega, input.v_x);
        let alpha = slip_angle(input.v_x, input.v_y);
        let mut fx = p.longitudinal.eval(sigma) * normal_force;
        let mut fy = -p.lateral.eval(alpha) * normal_force;
        // Friction ellipse: (Fx/Dx)² + (Fy/Dy)² ≤ Fn². A zero peak factor
        // means that component is identically zero and drops out.
        let nx = if p.longitudinal.d > 0.0 {
            fx / p.longitudinal.d
        } else {
            0.0
        };
        let ny = if p.lateral.d > 0.0 {
            fy / p.lateral.d
        } else {
            0.0
        };
        let rho = nx.hypot(ny);
        if rho > normal_force {
            let scale = normal_force / rho;
            fx *= scale;
            fy *= scale;
        }
        ContactOutput::on_rigid_ground(normal_force, fx, fy, input.radius).check_finite(self.name())
    }

    /// The analytic partials of [`Pacejka::evaluate`] (chain rule through
    /// the slip ratio, the slip angle, the magic formula and the friction
    /// ellipse; one-sided at the kinks of `max`, `clamp` and the ellipse
    /// switch, where forward differences take the branch of the state).
    /// `at` is not read: every quantity is recomputed from `input`.
    fn partials(
        &self,
        input: &ContactInput,
        _memory: Option<&SoilMemory>,
        _at: &ContactOutput,
    ) -> Result<ContactPartials, ContactError> {
        input.validate()?;
        let (_, partials) = self.answer_and_partials(input);
        partials.check_finite(self.name())
    }

    /// The answer and its partials from one pass: the partials compute the
    /// slip ratio, the slip angle, both magic-formula values and the
    /// ellipse's scaling on the way, so the answer costs a few
    /// multiplications more (no second evaluation of the four arctangents
    /// and two sines). The answer is [`Pacejka::evaluate`]'s bit for bit:
    /// the same operations in the same order (tested).
    fn evaluate_with_partials(
        &self,
        input: &ContactInput,
        _memory: Option<&SoilMemory>,
    ) -> Result<(ContactOutput, ContactPartials), ContactError> {
        input.validate()?;
        let (out, partials) = self.answer_and_partials(input);
        // (checked in place, then moved once)
        out.check_finite(self.name())?;
        partials.check_finite(self.name())?;
        Ok((out, partials))
    }

    fn shares_partials_work(&self) -> bool {
        true
    }
}

impl Pacejka {
    /// [`Pacejka::evaluate`]'s answer and its analytic partials at a
    /// validated `input`, unchecked for finiteness (the callers check).
    #[inline]
    fn answer_and_partials(&self, input: &ContactInput) -> (ContactOutput, ContactPartials) {
        let p = &self.params;
        let r = input.radius;
        // Fn = Kw·d + Dw·ḋ where positive (seed 004 eq. 3), else 0
        let normal_force = p.compliance.normal_force(input.support);
        // ∂Fn/∂(v_x, v_y, ω, rate), ∂Fn/∂depth
        let (dn_rate, dn_depth) = match input.support {
            Support::Penetration { .. } if normal_force > 0.0 => {
                (p.compliance.damping, p.compliance.stiffness)
            }
            _ => (0.0, 0.0),
        };
        let dn = [0.0, 0.0, 0.0, dn_rate];
        // σ = clamp((rω − v)/max(|rω|, |v|, v_floor), −1, 1)
        let r_omega = r * input.omega;
        let v = input.v_x;
        let num = r_omega - v;
        let den = r_omega.abs().max(v.abs()).max(SLIP_VELOCITY_FLOOR);
        let sigma_raw = num / den;
        let sigma = sigma_raw.clamp(-1.0, 1.0);
        // ∂den/∂v_x, ∂den/∂ω (the branch `max` took)
        let (dden_v, dden_w) = if den == r_omega.abs() && den > SLIP_VELOCITY_FLOOR {
            (0.0, r * r_omega.signum())
        } else if den == v.abs() && den > SLIP_VELOCITY_FLOOR {
            (v.signum(), 0.0)
        } else {
            (0.0, 0.0)
        };
        let clamped = sigma_raw.abs() > 1.0;
        let dsigma = if clamped {
            [0.0; 4]
        } else {
            [
                (-den - num * dden_v) / (den * den),
                0.0,
                (r * den - num * dden_w) / (den * den),
                0.0,
            ]
        };
        // α = atan2(v_y, X), X = max(|v_x|, v_floor)
        let x = v.abs().max(SLIP_VELOCITY_FLOOR);
        let vy = input.v_y;
        let alpha = slip_angle(v, vy);
        let q = x * x + vy * vy;
        let dx_dv = if v.abs() > SLIP_VELOCITY_FLOOR {
            v.signum()
        } else {
            0.0
        };
        let dalpha = [-vy / q * dx_dv, x / q, 0.0, 0.0];
        let (mu_x, dmu_x) = p.longitudinal.eval_with_slope(sigma);
        let (mu_y, dmu_y) = p.lateral.eval_with_slope(alpha);
        // unscaled: Fx = μx(σ)·Fn, Fy = −μy(α)·Fn
        let fx0 = mu_x * normal_force;
        let fy0 = -mu_y * normal_force;
        let mut d_fx: [f64; 4] =
            std::array::from_fn(|k| dmu_x * dsigma[k] * normal_force + mu_x * dn[k]);
        let mut d_fy: [f64; 4] =
            std::array::from_fn(|k| -(dmu_y * dalpha[k] * normal_force + mu_y * dn[k]));
        let mut d_fx_d = mu_x * dn_depth;
        let mut d_fy_d = -mu_y * dn_depth;
        // friction ellipse (see `evaluate`): when ρ = |(Fx/Dx, Fy/Dy)| > Fn,
        // Fx = Fx0·Fn/ρ, Fy = Fy0·Fn/ρ: ∂(F0·Fn/ρ) = (∂F0·Fn + F0·∂Fn)/ρ − F0·Fn·∂ρ/ρ²
        let (dxc, dyc) = (p.longitudinal.d, p.lateral.d);
        let nx = if dxc > 0.0 { fx0 / dxc } else { 0.0 };
        let ny = if dyc > 0.0 { fy0 / dyc } else { 0.0 };
        let rho = nx.hypot(ny);
        // the answer, as `evaluate` forms it
        let (mut fx, mut fy) = (fx0, fy0);
        if rho > normal_force {
            let scale = normal_force / rho;
            fx *= scale;
            fy *= scale;
            let (inv_x, inv_y) = (
                if dxc > 0.0 { 1.0 / dxc } else { 0.0 },
                if dyc > 0.0 { 1.0 / dyc } else { 0.0 },
            );
            // ∂ρ = (nx·∂nx + ny·∂ny)/ρ
            let drho = |dfx: f64, dfy: f64| (nx * dfx * inv_x + ny * dfy * inv_y) / rho;
            let scaled = |f0: f64, df0: f64, dnk: f64, drk: f64| {
                (df0 * normal_force + f0 * dnk) / rho - f0 * normal_force * drk / (rho * rho)
            };
            for k in 0..4 {
                let dr = drho(d_fx[k], d_fy[k]);
                let (a, b) = (
                    scaled(fx0, d_fx[k], dn[k], dr),
                    scaled(fy0, d_fy[k], dn[k], dr),
                );
                d_fx[k] = a;
                d_fy[k] = b;
            }
            let dr = drho(d_fx_d, d_fy_d);
            let (a, b) = (
                scaled(fx0, d_fx_d, dn_depth, dr),
                scaled(fy0, d_fy_d, dn_depth, dr),
            );
            d_fx_d = a;
            d_fy_d = b;
        }
        // Mres = Fx·r
        let partials = ContactPartials {
            d_slip: [d_fx, d_fy, dn, std::array::from_fn(|k| d_fx[k] * r)],
            d_depth: [d_fx_d, d_fy_d, dn_depth, d_fx_d * r],
        };
        (
            ContactOutput::on_rigid_ground(normal_force, fx, fy, r),
            partials,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use contact::Support;

    fn input(omega: f64, v_x: f64, v_y: f64, load: f64) -> ContactInput {
        ContactInput {
            radius: 0.1,
            width: 0.05,
            omega,
            v_x,
            v_y,
            support: Support::Load(load),
        }
    }

    /// The combined call's answer is `evaluate`'s and its partials are
    /// `partials`', bit for bit, over inputs that reach every branch: the
    /// slip clamp, the speed floor, the ellipse's scaling, a wheel off the
    /// ground and a rebounding one (normal force floored at 0), load and
    /// penetration support, every preset.
    #[test]
    fn the_combined_call_gives_evaluate_and_partials_bit_for_bit() {
        // xorshift64*: a fixed, reproducible spread of inputs
        let mut x = 0x9E37_79B9_7F4A_7C15_u64;
        let mut uniform = |lo: f64, hi: f64| {
            x ^= x >> 12;
            x ^= x << 25;
            x ^= x >> 27;
            let u = (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
            lo + (hi - lo) * u
        };
        let laws: Vec<Pacejka> = [
            Preset::DryTarmac,
            Preset::WetTarmac,
            Preset::Snow,
            Preset::Ice,
        ]
        .into_iter()
        .map(Pacejka::preset)
        .chain([Pacejka::new(PacejkaParams::default()).unwrap()])
        .collect();
        let (mut scaled, mut clamped, mut floored, mut off) = (0, 0, 0, 0);
        for k in 0..20_000 {
            let law = &laws[k % laws.len()];
            // speeds from creeping (below the 1 mm/s floor) to 2 m/s
            let speed = |u: &mut dyn FnMut(f64, f64) -> f64| {
                let v = 10f64.powf(u(-4.0, 0.3));
                if u(0.0, 1.0) < 0.5 { -v } else { v }
            };
            let v_x = speed(&mut uniform);
            let v_y = speed(&mut uniform) * uniform(0.0, 1.0);
            let omega = speed(&mut uniform) * 10.0;
            let support = if k % 3 == 0 {
                Support::Load(uniform(0.0, 500.0))
            } else {
                Support::Penetration {
                    depth: uniform(-1e-3, 5e-3),
                    rate: uniform(-0.5, 0.5),
                }
            };
            let ci = ContactInput {
                radius: uniform(0.05, 0.3),
                width: 0.1,
                omega,
                v_x,
                v_y,
                support,
            };
            let one = law.evaluate(&ci).unwrap();
            let two = law.partials(&ci, None, &one).unwrap();
            let (out, partials) = law.evaluate_with_partials(&ci, None).unwrap();
            assert_eq!(out.to_bits(), one.to_bits(), "answer at {ci:?}");
            assert_eq!(partials.to_bits(), two.to_bits(), "partials at {ci:?}");
            let p = law.params();
            let sigma = slip_ratio_drive_positive(ci.radius * ci.omega, ci.v_x);
            let unscaled = p.longitudinal.eval(sigma) * one.normal_force;
            scaled += usize::from(one.normal_force > 0.0 && unscaled != one.longitudinal_force);
            clamped += usize::from(sigma.abs() == 1.0);
            floored += usize::from(ci.v_x.abs() < SLIP_VELOCITY_FLOOR);
            off += usize::from(one.normal_force == 0.0);
        }
        // every branch was reached, often
        for (what, n) in [
            ("scaled", scaled),
            ("clamped", clamped),
            ("floored", floored),
            ("off", off),
        ] {
            assert!(n > 500, "{what}: {n}");
        }
    }

    #[test]
    fn dry_tarmac_gives_the_design_note_formula_evaluations() {
        let mf = Preset::DryTarmac.coefficients();
        assert_relative_eq!(mf.eval(0.05), 0.73562, epsilon = 1e-5);
        assert_relative_eq!(mf.eval(0.1), 0.95584, epsilon = 1e-5);
        assert_relative_eq!(mf.eval(0.2), 0.99918, epsilon = 1e-5);
    }

    #[test]
    fn magic_formula_is_odd_in_slip() {
        for preset in Preset::ALL {
            let mf = preset.coefficients();
            for i in 0..=100 {
                let x = i as f64 * 0.01;
                assert_eq!(mf.eval(-x), -mf.eval(x), "{preset:?} at {x}");
            }
        }
    }

    #[test]
    fn magic_formula_peaks_at_d_where_c_atan_phi_is_half_pi() {
        for preset in Preset::ALL {
            let mf = preset.coefficients();
            let x_peak = mf.peak_input().expect("C > 1 for every preset");
            assert_relative_eq!(mf.eval(x_peak), mf.d, epsilon = 1e-12);
            // a dense scan over [0, 1] finds nothing higher and its best point
            // lies next to the bisection's answer
            let (mut best_x, mut best_y) = (0.0, f64::MIN);
            for i in 0..=100_000 {
                let x = i as f64 * 1e-5;
                let y = mf.eval(x);
                if y > best_y {
                    (best_x, best_y) = (x, y);
                }
            }
            assert!(best_y <= mf.d + 1e-15);
            assert!(
                (best_x - x_peak).abs() < 2e-3,
                "{preset:?}: {best_x} vs {x_peak}"
            );
        }
        let monotone = MagicFormula {
            b: 10.0,
            c: 1.0,
            d: 1.0,
            e: 0.0,
        };
        assert_eq!(monotone.peak_input(), None);
    }

    #[test]
    fn initial_slope_is_b_c_d() {
        let mf = Preset::Snow.coefficients();
        let h = 1e-7;
        assert_relative_eq!(mf.eval(h) / h, mf.b * mf.c * mf.d, max_relative = 1e-6);
    }

    #[test]
    fn driving_wheel_is_pushed_forward_by_mu_of_sigma_times_load() {
        let m = Pacejka::preset(Preset::DryTarmac);
        // rω = 1.0, v = 0.9 → σ = 0.1 (seed 000, accelerating)
        let out = m.evaluate(&input(10.0, 0.9, 0.0, 200.0)).unwrap();
        assert_relative_eq!(out.longitudinal_force, 0.95584 * 200.0, epsilon = 2e-3);
        assert_relative_eq!(out.resistance_torque, out.longitudinal_force * 0.1);
        assert_eq!(out.lateral_force, 0.0);
        // braking: rω = 0.9, v = 1.0 → σ = −0.1
        let out = m.evaluate(&input(9.0, 1.0, 0.0, 200.0)).unwrap();
        assert_relative_eq!(out.longitudinal_force, -0.95584 * 200.0, epsilon = 2e-3);
    }

    #[test]
    fn lateral_force_opposes_lateral_sliding() {
        let m = Pacejka::preset(Preset::WetTarmac);
        let left = m.evaluate(&input(10.0, 1.0, 0.05, 100.0)).unwrap();
        let right = m.evaluate(&input(10.0, 1.0, -0.05, 100.0)).unwrap();
        assert!(left.lateral_force < 0.0);
        assert_eq!(right.lateral_force, -left.lateral_force);
        let alpha = 0.05f64.atan2(1.0);
        let mf = Preset::WetTarmac.coefficients();
        assert_relative_eq!(left.lateral_force, -mf.eval(alpha) * 100.0, epsilon = 1e-9);
    }

    #[test]
    fn combined_slip_stays_on_the_friction_ellipse() {
        let m = Pacejka::preset(Preset::Snow);
        let mf = Preset::Snow.coefficients();
        let fn_ = 300.0;
        // σ = 0.2 and α = atan(0.2): both near their peaks, sum exceeds grip
        let out = m.evaluate(&input(10.0, 0.8, 0.16, fn_)).unwrap();
        let ellipse = (out.longitudinal_force / mf.d).hypot(out.lateral_force / mf.d);
        assert_relative_eq!(ellipse, fn_, max_relative = 1e-12);
        // direction kept: ratio equals the pure-slip ratio
        let fx0 = mf.eval(0.2);
        let fy0 = -mf.eval(0.16f64.atan2(0.8));
        assert_relative_eq!(
            out.lateral_force / out.longitudinal_force,
            fy0 / fx0,
            max_relative = 1e-12
        );
    }

    #[test]
    fn pure_slip_is_never_scaled_by_the_ellipse() {
        let m = Pacejka::preset(Preset::Ice);
        let mf = Preset::Ice.coefficients();
        let x_peak = mf.peak_input().unwrap();
        // drive exactly at the peak slip: rω = 1, v = 1 − σ
        let out = m.evaluate(&input(10.0, 1.0 - x_peak, 0.0, 100.0)).unwrap();
        assert_relative_eq!(out.longitudinal_force, mf.d * 100.0, max_relative = 1e-12);
    }

    #[test]
    fn free_rolling_on_compliant_ground_gives_only_the_spring_damper_force() {
        let m = Pacejka::preset(Preset::DryTarmac);
        let out = m
            .evaluate(&ContactInput {
                support: Support::Penetration {
                    depth: 2e-3,
                    rate: -0.01,
                },
                ..input(10.0, 1.0, 0.0, 0.0)
            })
            .unwrap();
        assert_relative_eq!(out.normal_force, 1e6 * 2e-3 - 1e4 * 0.01);
        assert_eq!(out.longitudinal_force, 0.0);
        assert_eq!(out.sinkage, 0.0);
    }

    #[test]
    fn out_of_range_coefficients_are_refused_by_name() {
        let base = PacejkaParams::default();
        let with_long = |f: fn(&mut MagicFormula)| {
            let mut p = base;
            f(&mut p.longitudinal);
            p
        };
        let cases = [
            (with_long(|m| m.d = -0.1), "longitudinal.D"),
            (with_long(|m| m.c = 0.0), "longitudinal.C"),
            (with_long(|m| m.c = 2.6), "longitudinal.C"),
            (with_long(|m| m.b = -1.0), "longitudinal.B"),
            (with_long(|m| m.e = 1.5), "longitudinal.E"),
            (with_long(|m| m.b = f64::INFINITY), "longitudinal.B"),
            (
                PacejkaParams {
                    lateral: MagicFormula {
                        d: f64::NAN,
                        ..base.lateral
                    },
                    ..base
                },
                "lateral.D",
            ),
            (
                PacejkaParams {
                    compliance: NormalCompliance {
                        stiffness: 0.0,
                        damping: 1.0,
                    },
                    ..base
                },
                "compliance.stiffness",
            ),
        ];
        for (p, name) in cases {
            let err = Pacejka::new(p).unwrap_err();
            assert_eq!(err.name, name);
            let msg = err.to_string();
            assert!(msg.contains(name) && msg.contains("out of range"), "{msg}");
        }
        for preset in Preset::ALL {
            assert!(preset.params().validate().is_ok(), "{preset:?}");
        }
    }
}

//! The partial derivatives of the Bekker–Wong wrench (issue 12:
//! [`ContactModel::partials`], the contact Jacobian the rover's implicit
//! integrator forms at every internal step under the step-size control).
//!
//! The wrench of one directed evaluation depends on the five inputs
//! `(v_x, v_y, ω, rate, depth)` only through
//! * the sinkage `z = min(depth, r)`,
//! * the drive-positive slip `s` of the direction of travel (the angle of
//!   maximum stress `θm`, the travel ratio `ρ` of the shear displacement,
//!   the slip-sinkage exponent),
//! * the lateral ratio `l = |v_y|/max(|rω|, v_floor)` (the side shear),
//! * the damping term `damping·rate` of the normal force,
//!
//! and the forward and mirrored evaluations are blended by a lead weight
//! that depends on `v_x` and `ω` (crate docs, "Direction of travel", "Soil
//! memory"). So the partials are the chain rule through those few
//! quantities (ours): `∂s/∂v_x`, `∂s/∂ω` from the slip definition
//! (`contact::slip_ratio_drive_positive`), `∂l/∂v_y`, `∂l/∂ω`, the blend
//! `∂(a·f + c·b) = a·∂f + c·∂b + ½(f − b)·∂w`, and three partials of the
//! stress resultants `R(z, s, l)` (normal, drawbar, torque, lateral):
//!
//! * **virgin soil, arc not split** (the common case: every wheel off the
//!   ruts): differentiated exactly in the same quadrature pass (forward
//!   mode, three tangents). The graded rule's nodes `θ(u) = θf − (θf −
//!   θm)u²` and weights `(θf − θm)·2u·w` move with `θf(z)` and `θm(z, s)`,
//!   which is the Leibniz rule for the `z`-dependent limits applied to the
//!   discrete sum, so the result is the derivative of the computed
//!   resultants (not of the exact integrals): the differences of
//!   [`ContactModel::evaluate`] converge to it. With `dθf/dz =
//!   1/(r sin θf)` (from `cos θf = 1 − z/r`), the stress laws of Wong &
//!   Reece (1967) and Wong, *Theory of Ground Vehicles* (§2.2, §2.3)
//!   differentiate as `∂σ = σ(n·∂d/d + ln d·∂n)` for `σ = k·dⁿ` at the
//!   local depth `d = r(cos θ − cos θf)`, `∂τ = sgn(j)·tan φ·∂σ·(1 − E) +
//!   (c + σ tan φ)·E·∂j/K` for `τ = sgn(j)(c + σ tan φ)(1 − E)`, `E =
//!   e^(−|j|/K)`, `∂j = r(∂(θf − θ) − ∂ρ(sin θf − sin θ) − ρ(∂ sin θf −
//!   cos θ·∂θ))`, and the side shear alike (differentiation ours);
//! * **remembered ground** (Wong's reloading law, whose entry angle is a
//!   bisection root and whose arc is cut at the law's kinks) and **a split
//!   arc** (a braked wheel's shear sign change): forward differences of the
//!   resultants in `z`, `s` and `l` only (three stress integrals, against
//!   the five full evaluations, ten in the blend band, of
//!   [`contact::forward_difference_partials`]), steps as there.
//!
//! The same pass gives the answer itself
//! ([`ContactModel::evaluate_with_partials`], overridden here): its values
//! are the evaluation's resultants bit for bit (on virgin ground the graded
//! rule's lanes are computed by the same operations in the same order; on
//! remembered ground and a split arc the differences start from the
//! evaluation's kernel), so a vehicle that needs both at every step pays one
//! pass per direction instead of two.
//!
//! Kinks (one-sided, as forward differences of the state take them): the
//! `max(s, 0)` of `θm` and the `|s|` of the slip-sinkage exponent take the
//! driving side at `s = 0`; the clamps of the slip (`|s| = 1`), of the
//! `θm` factor (to `[0, 1]`), of the locked-wheel travel ratio, of the
//! slip denominators at the velocity floor and of the lead weight give
//! zero partials where they are active; `z = r` (sunk to the axle) zero
//! depth partials; an answer with no normal force (the wheel leaving the
//! soil faster than the damping allows) zero partials. Under an imposed
//! load the default (forward differences) is kept: the rover never asks.

use contact::{
    ContactError, ContactInput, ContactModel, ContactOutput, ContactPartials, SLIP_VELOCITY_FLOOR,
    SoilMemory, Support,
};

use crate::{
    Arc, BekkerWong, Block, Kinematics, LEADING_EDGE_SPIN_WEIGHT, LOCKED_WHEEL_FLOOR,
    MEMORY_LEAD_BLEND_DEPTH, NODES, PAIRS, TRAVEL_BLEND_VELOCITY, fastmath, graded_nodes,
};

/// The resultants `(normal, drawbar, torque, lateral)` and their partials
/// with respect to `(z, s, l)` (sinkage, slip, lateral ratio).
#[derive(Debug, Clone, Copy, Default)]
struct Tangents {
    value: [f64; 4],
    d: [[f64; 3]; 4],
    /// The arc's entry and exit angles (as [`crate::Resultants`]), rad.
    theta_f: f64,
    theta_r: f64,
}

/// How the arc's scalars move along each of the three directions
/// `(z, s, l)`.
#[derive(Debug, Clone, Copy)]
struct ArcTangents {
    theta_f: [f64; 3],
    sin_f: [f64; 3],
    cos_f: [f64; 3],
    theta_m: [f64; 3],
    theta_r: [f64; 3],
    rho: [f64; 3],
    n: [f64; 3],
    /// Of `jy_rate = r·l/Ky`.
    jy_rate: [f64; 3],
}

/// The wrench `(Fx, Fy, Fn, Mres)` of one evaluation and its partials
/// with respect to `(v_x, v_y, ω, rate, depth)`.
#[derive(Debug, Clone, Copy, Default)]
struct WrenchPartials {
    value: [f64; 4],
    d: [[f64; 5]; 4],
}

/// Sums over the lanes of one block.
fn total<const L: usize>(lanes: &[f64; L]) -> f64 {
    lanes.iter().sum()
}

impl Arc {
    /// The graded no-split integrals of [`Arc::graded`] (with the side
    /// shear always on, so that `∂/∂l` at `l = 0` is formed) and their
    /// tangents along `da`: `([value; 6], [[tangent; 6]; 3])` of the six
    /// integrals (∫σcos, ∫σsin, ∫τcos, ∫τsin, ∫τ, ∫τy).
    #[inline(always)]
    fn graded_tangents(&self, rule: &[Block], da: &ArcTangents) -> ([f64; 6], [[f64; 6]; 3]) {
        let (inv_kx, inv_ky) = (1.0 / self.kx, 1.0 / self.ky);
        let jy_rate = self.r * self.lateral_ratio * inv_ky;
        let front = self.theta_f - self.theta_m;
        let rear = self.theta_m + self.theta_r;
        let mut value = [0.0; 6];
        let mut tangent = [[0.0; 6]; 3];
        for blk in rule {
            let (theta, w) = graded_nodes(self.theta_f, front, rear, self.theta_r, blk);
            let (sin, cos) = fastmath::sin_cos(&theta);
            // the front nodes' local depths and stresses; the rear node of
            // the same u has the front node's equivalent angle (one σ)
            let mut depth = [0.0; PAIRS];
            for i in 0..PAIRS {
                depth[i] = self.r * (cos[i] - self.cos_f);
            }
            let (power, ln_depth) = if self.n == 1.0 {
                (depth.map(|d| d.max(0.0)), [0.0; PAIRS])
            } else {
                let l = fastmath::ln(&depth);
                let mut p = fastmath::exp(&l.map(|l| self.n * l));
                for (p, d) in p.iter_mut().zip(&depth) {
                    if *d <= 0.0 {
                        *p = 0.0;
                    }
                }
                (p, l)
            };
            let mut sigma = [0.0; NODES];
            for i in 0..PAIRS {
                sigma[i] = self.k * power[i];
                sigma[PAIRS + i] = sigma[i];
            }
            let arc = theta.map(|t| self.theta_f - t);
            let (mut j, mut shear_arg, mut side_arg) = ([0.0; NODES], [0.0; NODES], [0.0; NODES]);
            for i in 0..NODES {
                j[i] = self.r * (arc[i] - self.rho * (self.sin_f - sin[i]));
                shear_arg[i] = -j[i].abs() * inv_kx;
                side_arg[i] = -arc[i] * jy_rate;
            }
            let shear = fastmath::exp(&shear_arg);
            let side = fastmath::exp(&side_arg);
            let (mut strength, mut tau) = ([0.0; NODES], [0.0; NODES]);
            let mut sums = [[0.0; NODES]; 6];
            for i in 0..NODES {
                strength[i] = self.cohesion + sigma[i] * self.tan_phi;
                tau[i] = (strength[i] * (1.0 - shear[i])).copysign(j[i]);
                let ws = w[i] * sigma[i];
                let wt = w[i] * tau[i];
                sums[0][i] = ws * cos[i];
                sums[1][i] = ws * sin[i];
                sums[2][i] = wt * cos[i];
                sums[3][i] = wt * sin[i];
                sums[4][i] = wt;
                sums[5][i] = w[i] * strength[i] * (1.0 - side[i]);
            }
            for (v, s) in value.iter_mut().zip(&sums) {
                *v += total(s);
            }
            for (t, tangent) in tangent.iter_mut().enumerate() {
                let dfront = da.theta_f[t] - da.theta_m[t];
                let drear = da.theta_m[t] + da.theta_r[t];
                let (dtheta, dw) = graded_nodes(da.theta_f[t], dfront, drear, da.theta_r[t], blk);
                let mut dsigma = [0.0; NODES];
                for i in 0..PAIRS {
                    // ∂d = r(∂cos θ − ∂cos θf), ∂cos θ = −sin θ·∂θ
                    let dd = self.r * (-sin[i] * dtheta[i] - da.cos_f[t]);
                    let ds = if depth[i] <= 0.0 {
                        0.0
                    } else if self.n == 1.0 {
                        self.k * dd
                    } else {
                        sigma[i] * (self.n * dd / depth[i] + ln_depth[i] * da.n[t])
                    };
                    dsigma[i] = ds;
                    dsigma[PAIRS + i] = ds;
                }
                let mut d = [[0.0; NODES]; 6];
                for i in 0..NODES {
                    let dsin = cos[i] * dtheta[i];
                    let dcos = -sin[i] * dtheta[i];
                    let darc = da.theta_f[t] - dtheta[i];
                    let dj = self.r
                        * (darc
                            - da.rho[t] * (self.sin_f - sin[i])
                            - self.rho * (da.sin_f[t] - dsin));
                    let dstrength = self.tan_phi * dsigma[i];
                    let dtau = dstrength * (1.0 - shear[i]) * 1.0_f64.copysign(j[i])
                        + strength[i] * shear[i] * dj * inv_kx;
                    let dws = dw[i] * sigma[i] + w[i] * dsigma[i];
                    let dwt = dw[i] * tau[i] + w[i] * dtau;
                    let ws = w[i] * sigma[i];
                    let wt = w[i] * tau[i];
                    d[0][i] = dws * cos[i] + ws * dcos;
                    d[1][i] = dws * sin[i] + ws * dsin;
                    d[2][i] = dwt * cos[i] + wt * dcos;
                    d[3][i] = dwt * sin[i] + wt * dsin;
                    d[4][i] = dwt;
                    d[5][i] = (dw[i] * strength[i] + w[i] * dstrength) * (1.0 - side[i])
                        + w[i] * strength[i] * side[i] * (darc * jy_rate + arc[i] * da.jy_rate[t]);
                }
                for (v, s) in tangent.iter_mut().zip(&d) {
                    *v += total(s);
                }
            }
        }
        (value, tangent)
    }
}

impl BekkerWong {
    /// The analytic partials (module docs); `None` memory or virgin memory
    /// is the memoryless law.
    pub(crate) fn wrench_partials(
        &self,
        input: &ContactInput,
        memory: Option<&SoilMemory>,
    ) -> Result<ContactPartials, ContactError> {
        self.wrench_with_partials(input, memory).map(|(_, p)| p)
    }

    /// The answer under a penetration (that of
    /// [`ContactModel::evaluate_with_memory`], or of
    /// [`ContactModel::evaluate`] without memory, bit for bit: the same
    /// lead weight, the same directed answers from the same resultants,
    /// which the quadrature pass with tangents computes as the evaluation's
    /// own pass does, and the same blend) with the partials of
    /// [`BekkerWong::wrench_partials`], from one pass per direction.
    pub(crate) fn wrench_with_partials(
        &self,
        input: &ContactInput,
        memory: Option<&SoilMemory>,
    ) -> Result<(ContactOutput, ContactPartials), ContactError> {
        input.validate()?;
        if let Some(m) = memory {
            m.validate()?;
        }
        let memory = memory.filter(|m| !m.is_virgin());
        // the lead weight and its gradient over (v_x, v_y, ω, rate, depth)
        let heading = input.v_x + LEADING_EDGE_SPIN_WEIGHT * input.radius * input.omega;
        let raw = heading / TRAVEL_BLEND_VELOCITY;
        let tuned = raw.clamp(-1.0, 1.0);
        let mut dw = if raw.abs() < 1.0 {
            [
                1.0 / TRAVEL_BLEND_VELOCITY,
                0.0,
                LEADING_EDGE_SPIN_WEIGHT * input.radius / TRAVEL_BLEND_VELOCITY,
                0.0,
                0.0,
            ]
        } else {
            [0.0; 5]
        };
        let w = match memory {
            None => tuned,
            Some(m) => {
                let diff = m.behind - m.ahead;
                let decisive = (diff.abs() / MEMORY_LEAD_BLEND_DEPTH).min(1.0);
                let raw = decisive * diff.signum() + (1.0 - decisive) * tuned;
                if raw.abs() < 1.0 {
                    dw = dw.map(|d| (1.0 - decisive) * d);
                } else {
                    dw = [0.0; 5];
                }
                raw.clamp(-1.0, 1.0)
            }
        };
        let (answer, out) = if w >= 1.0 {
            self.directed_partials(input, false, memory)?
        } else if w <= -1.0 {
            self.directed_partials(input, true, memory)?
        } else {
            let (fo, f) = self.directed_partials(input, false, memory)?;
            let (bo, b) = self.directed_partials(input, true, memory)?;
            let (a, c) = (0.5 * (1.0 + w), 0.5 * (1.0 - w));
            let mut out = WrenchPartials::default();
            #[allow(clippy::needless_range_loop)] // m, k index the three tables alike
            for m in 0..4 {
                out.value[m] = a * f.value[m] + c * b.value[m];
                for k in 0..5 {
                    out.d[m][k] =
                        a * f.d[m][k] + c * b.d[m][k] + 0.5 * dw[k] * (f.value[m] - b.value[m]);
                }
            }
            (BekkerWong::blend(&fo, &bo, w), out)
        };
        let partials = ContactPartials {
            d_slip: out.d.map(|row| [row[0], row[1], row[2], row[3]]),
            d_depth: out.d.map(|row| row[4]),
        }
        .check_finite(self.name())?;
        Ok((answer.check_finite(self.name())?, partials))
    }

    /// One directed evaluation's answer (that of
    /// [`BekkerWong::evaluate_directed`] under a penetration), wrench and
    /// partials (the forward motion, or with `reverse` the mirrored one).
    fn directed_partials(
        &self,
        input: &ContactInput,
        reverse: bool,
        memory: Option<&SoilMemory>,
    ) -> Result<(ContactOutput, WrenchPartials), ContactError> {
        let Support::Penetration { depth, rate } = input.support else {
            return Ok((ContactOutput::NONE, WrenchPartials::default()));
        };
        if depth <= 0.0 {
            return Ok((ContactOutput::NONE, WrenchPartials::default()));
        }
        let r = input.radius;
        let b = input.width;
        let k = self.modulus(b)?;
        let dir = if reverse { -1.0 } else { 1.0 };
        let spin = r * input.omega;
        let (r_omega, v) = (dir * spin, dir * input.v_x);
        let slip = contact::slip_ratio_drive_positive(r_omega, v);
        // ∂s/∂(v_x, v_y, ω, rate, depth): s = clamp((rω − v)/den, −1, 1),
        // den = max(|rω|, |v|, v_floor), the branch the `max` took
        let num = r_omega - v;
        let den = r_omega.abs().max(v.abs()).max(SLIP_VELOCITY_FLOOR);
        let (dden_ro, dden_v) = if den == r_omega.abs() && den > SLIP_VELOCITY_FLOOR {
            (r_omega.signum(), 0.0)
        } else if den == v.abs() && den > SLIP_VELOCITY_FLOOR {
            (0.0, v.signum())
        } else {
            (0.0, 0.0)
        };
        let ds = if (num / den).abs() > 1.0 {
            [0.0; 5]
        } else {
            let ds_ro = (den - num * dden_ro) / (den * den);
            let ds_v = (-den - num * dden_v) / (den * den);
            [dir * ds_v, 0.0, dir * r * ds_ro, 0.0, 0.0]
        };
        // l = |v_y|/D, D = max(|rω|, v_floor)
        let floor_d = spin.abs().max(SLIP_VELOCITY_FLOOR);
        let lateral_ratio = input.v_y.abs() / floor_d;
        let dl_omega = if spin.abs() > SLIP_VELOCITY_FLOOR {
            -lateral_ratio / floor_d * r * spin.signum()
        } else {
            0.0
        };
        let kin = self.kinematics(slip, lateral_ratio, reverse, memory);
        let z = depth.min(r);
        let dz_depth = if depth < r { 1.0 } else { 0.0 };
        let t = self.resultant_tangents(z, r, b, k, kin, reverse, memory);
        let damping = self.params.damping;
        let answer = BekkerWong::directed_output(
            input,
            reverse,
            z,
            &crate::Resultants {
                normal: t.value[0],
                drawbar: t.value[1],
                torque: t.value[2],
                lateral: t.value[3],
                theta_f: t.theta_f,
                theta_r: t.theta_r,
            },
            damping * rate,
        );
        // (the answer's normal force: the resultant plus the damping, or 0
        // when that is not positive)
        let normal = answer.normal_force;
        if normal <= 0.0 {
            return Ok((answer, WrenchPartials::default()));
        }
        // ∂q/∂(inputs) of a resultant q through (z, s, l), l's v_y column
        // left out (Fy's alone depends on it, below)
        let grad = |q: usize| -> [f64; 5] {
            let [dz, dsl, dl] = t.d[q];
            [
                dsl * ds[0],
                0.0,
                dsl * ds[2] + dl * dl_omega,
                0.0,
                dz * dz_depth,
            ]
        };
        let sign_y = if input.v_y > 0.0 {
            -1.0
        } else if input.v_y < 0.0 {
            1.0
        } else {
            0.0
        };
        let mut dn = grad(0);
        dn[3] = damping;
        let mut dfy = grad(3).map(|d| sign_y * d);
        // Fy = −sgn(v_y)·L(|v_y|/D): ∂Fy/∂v_y = −L_l/D on both sides of 0
        dfy[1] = -t.d[3][2] / floor_d;
        Ok((
            answer,
            WrenchPartials {
                value: [
                    dir * t.value[1],
                    sign_y * t.value[3],
                    normal,
                    dir * t.value[2],
                ],
                d: [grad(1).map(|d| dir * d), dfy, dn, grad(2).map(|d| dir * d)],
            },
        ))
    }

    /// The resultants at sinkage `z` (`0 < z ≤ r`) and their partials in
    /// `(z, s, l)`: in the quadrature pass on virgin ground with an arc
    /// that is not split, by forward differences of the resultants
    /// otherwise (module docs).
    #[allow(clippy::too_many_arguments)]
    fn resultant_tangents(
        &self,
        z: f64,
        r: f64,
        b: f64,
        k: f64,
        kin: Kinematics,
        reverse: bool,
        memory: Option<&SoilMemory>,
    ) -> Tangents {
        let cos_v = (1.0 - z / r).clamp(-1.0, 1.0);
        // as `resultants_portable`: a lead that remembers nothing deeper
        // than the wheel is virgin soil
        let remembered = kin.memory.is_some_and(|l| l.floor > 0.0 || l.under > z);
        if !remembered {
            let arc = self.arc(r, k, cos_v, kin, None);
            if arc.split().is_none() {
                return self.analytic_tangents(&arc, b, kin);
            }
        }
        self.differenced_tangents(z, r, b, k, kin, reverse, memory)
    }

    /// The resultants at `z` and their forward differences in `(z, s, l)`.
    #[allow(clippy::too_many_arguments)]
    fn differenced_tangents(
        &self,
        z: f64,
        r: f64,
        b: f64,
        k: f64,
        kin: Kinematics,
        reverse: bool,
        memory: Option<&SoilMemory>,
    ) -> Tangents {
        let value = self.resultants(z, r, b, k, kin);
        let at = |res: &crate::Resultants| [res.normal, res.drawbar, res.torque, res.lateral];
        let w0 = at(&value);
        let mut out = Tangents {
            value: w0,
            theta_f: value.theta_f,
            theta_r: value.theta_r,
            ..Tangents::default()
        };
        let mut column = |col: usize, h: f64, res: crate::Resultants| {
            let w1 = at(&res);
            for q in 0..4 {
                out.d[q][col] = (w1[q] - w0[q]) / h;
            }
        };
        // steps of `contact::forward_difference_partials`, turned back at
        // the ends of the ranges (z ≤ r, |s| ≤ 1)
        let hz = 1e-9 + 1e-6 * z;
        let hz = if z + hz > r { -hz } else { hz };
        column(0, hz, self.resultants(z + hz, r, b, k, kin));
        let hs = 1e-7 * (1.0 + kin.slip.abs());
        let hs = if kin.slip + hs > 1.0 { -hs } else { hs };
        let moved = self.kinematics(kin.slip + hs, kin.lateral_ratio, reverse, memory);
        column(1, hs, self.resultants(z, r, b, k, moved));
        let hl = 1e-7 * (1.0 + kin.lateral_ratio);
        let wider = Kinematics {
            lateral_ratio: kin.lateral_ratio + hl,
            ..kin
        };
        column(2, hl, self.resultants(z, r, b, k, wider));
        out
    }

    /// The quadrature pass with tangents on virgin ground
    /// ([`Arc::graded_tangents`]), on an x86-64 processor with AVX2 the
    /// same code compiled for AVX2 (as [`BekkerWong::resultants`]).
    fn analytic_tangents(&self, arc: &Arc, b: f64, kin: Kinematics) -> Tangents {
        let soil = &self.params.soil;
        let r = arc.r;
        // cos θf = 1 − z/r: ∂θf/∂z = 1/(r sin θf), ∂ sin θf/∂z = cos θf/(r sin θf)
        let dtf_dz = 1.0 / (r * arc.sin_f);
        let s = kin.slip;
        let raw = soil.a0 + soil.a1 * s.max(0.0);
        let factor = raw.clamp(0.0, 1.0);
        let dfactor = if s >= 0.0 && raw > 0.0 && raw < 1.0 {
            soil.a1
        } else {
            0.0
        };
        let drho = if s >= 0.0 {
            -1.0
        } else if 1.0 + s > LOCKED_WHEEL_FLOOR {
            -1.0 / ((1.0 + s) * (1.0 + s))
        } else {
            0.0
        };
        let n1 = self.params.slip_sinkage_n1;
        let dn = if n1 == 0.0 { 0.0 } else { n1 * s.signum() };
        let da = ArcTangents {
            theta_f: [dtf_dz, 0.0, 0.0],
            sin_f: [arc.cos_f * dtf_dz, 0.0, 0.0],
            cos_f: [-1.0 / r, 0.0, 0.0],
            theta_m: [factor * dtf_dz, dfactor * arc.theta_f, 0.0],
            theta_r: [soil.rear_angle_ratio * dtf_dz, 0.0, 0.0],
            rho: [0.0, drho, 0.0],
            n: [0.0, dn, 0.0],
            jy_rate: [0.0, 0.0, r / arc.ky],
        };
        let (acc, d) = self.graded_tangents(arc, &da);
        let rb = r * b;
        let combine = |a: &[f64; 6]| {
            [
                rb * (a[0] + a[3]),
                rb * (a[2] - a[1]),
                r * rb * a[4],
                rb * a[5],
            ]
        };
        let value = combine(&acc);
        let dd = d.map(|a| combine(&a));
        Tangents {
            value,
            d: std::array::from_fn(|q| [dd[0][q], dd[1][q], dd[2][q]]),
            theta_f: arc.theta_f,
            theta_r: arc.theta_r,
        }
    }

    /// [`Arc::graded_tangents`] over this model's graded rule.
    fn graded_tangents(&self, arc: &Arc, da: &ArcTangents) -> ([f64; 6], [[f64; 6]; 3]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the function only needs AVX2, which the processor has
            // (checked just above).
            #[allow(unsafe_code)]
            return unsafe { self.graded_tangents_avx2(arc, da) };
        }
        arc.graded_tangents(&self.graded, da)
    }

    /// [`Arc::graded_tangents`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn graded_tangents_avx2(&self, arc: &Arc, da: &ArcTangents) -> ([f64; 6], [[f64; 6]; 3]) {
        arc.graded_tangents(&self.graded, da)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `evaluate_with_partials` is `evaluate` (or `evaluate_with_memory`)
    /// and `partials` bit for bit, on every path of the law: driving,
    /// braking (a split arc), sliding sideways, at rest and inside the
    /// travel blend (both directions), sunk to the axle, leaving the soil
    /// faster than the damping allows (no normal force), off the ground, on
    /// virgin, uniform and one-sided remembered ground, with and without
    /// slip-sinkage, under a penetration and an imposed load; and it fails
    /// where they fail.
    #[test]
    fn evaluate_with_partials_is_evaluate_and_partials_bit_for_bit() {
        let mut cases = 0;
        let mut blended = 0;
        // (slip-sinkage n1, rear angle ratio θr/θf)
        for (n1, rear) in [(0.0, 0.0), (0.5, 0.0), (0.0, 0.3)] {
            let defaults = crate::BekkerWongParams::default();
            let law = BekkerWong::new(crate::BekkerWongParams {
                slip_sinkage_n1: n1,
                soil: crate::Soil {
                    rear_angle_ratio: rear,
                    ..defaults.soil
                },
                ..defaults
            })
            .unwrap();
            let memories = [
                None,
                Some(SoilMemory::VIRGIN),
                Some(SoilMemory::uniform(0.02)),
                Some(SoilMemory {
                    under: 0.03,
                    ahead: 0.0,
                    behind: 0.03,
                }),
                Some(SoilMemory {
                    under: 0.001,
                    ahead: 0.04,
                    behind: 0.0,
                }),
            ];
            let supports = [
                Support::Penetration {
                    depth: 0.02,
                    rate: 0.0,
                },
                Support::Penetration {
                    depth: 0.05,
                    rate: 0.1,
                },
                Support::Penetration {
                    depth: 0.004,
                    rate: -2.0,
                },
                Support::Penetration {
                    depth: 0.3,
                    rate: 0.0,
                },
                Support::Penetration {
                    depth: -0.001,
                    rate: 0.0,
                },
                Support::Load(300.0),
            ];
            // (ω, v_x, v_y): driving, braking, reversing, side slip, at
            // rest, inside the blend band, locked and sliding
            let motions = [
                (2.0, 0.3, 0.0),
                (0.5, 0.4, 0.0),
                (-1.5, -0.2, 0.05),
                (1.0, 0.2, -0.1),
                (0.0, 0.0, 0.0),
                (0.02, 0.001, 0.0),
                (0.05, -0.004, 0.01),
                (0.0, 0.3, 0.0),
            ];
            for memory in &memories {
                for &support in &supports {
                    for &(omega, v_x, v_y) in &motions {
                        let input = ContactInput {
                            radius: 0.25,
                            width: 0.125,
                            omega,
                            v_x,
                            v_y,
                            support,
                        };
                        let m = memory.as_ref();
                        let both = law.evaluate_with_partials(&input, m).unwrap();
                        let out = match m {
                            Some(m) => law.evaluate_with_memory(&input, m).unwrap(),
                            None => law.evaluate(&input).unwrap(),
                        };
                        let p = law.partials(&input, m, &out).unwrap();
                        let case = format!(
                            "n1 {n1} θr/θf {rear} memory {memory:?} {support:?} ω {omega} v ({v_x}, {v_y})"
                        );
                        assert_eq!(both.0.to_bits(), out.to_bits(), "{case}: answer");
                        assert_eq!(both.1.to_bits(), p.to_bits(), "{case}: partials");
                        cases += 1;
                        let w = law.tuned_lead_weight(&input);
                        blended += usize::from(w > -1.0 && w < 1.0);
                    }
                }
            }
        }
        assert!(
            BekkerWong::new(crate::BekkerWongParams::default())
                .unwrap()
                .shares_partials_work()
        );
        assert_eq!(cases, 3 * 5 * 6 * 8);
        assert!(
            blended >= 3 * 5 * 6 * 3,
            "{blended} cases in the travel blend"
        );
        // invalid input and memory fail on both paths
        let law = BekkerWong::new(crate::BekkerWongParams::default()).unwrap();
        let bad = ContactInput {
            radius: 0.25,
            width: 0.125,
            omega: f64::NAN,
            v_x: 0.0,
            v_y: 0.0,
            support: Support::Penetration {
                depth: 0.01,
                rate: 0.0,
            },
        };
        assert!(law.evaluate_with_partials(&bad, None).is_err());
        let ok = ContactInput { omega: 1.0, ..bad };
        let bad_memory = SoilMemory {
            ahead: -1.0,
            ..SoilMemory::VIRGIN
        };
        assert!(law.evaluate_with_partials(&ok, Some(&bad_memory)).is_err());
        assert!(law.evaluate_with_memory(&ok, &bad_memory).is_err());
    }

    /// The quadrature pass's tangents against central differences of the
    /// resultants (`BekkerWong::resultants`, the evaluation's own kernel:
    /// an independent computation of the same derivatives), on virgin
    /// ground without a split, driving and braking, with and without side
    /// slip and slip-sinkage: within 1e-6 of each resultant's largest
    /// partial.
    #[test]
    fn analytic_tangents_equal_central_differences_of_the_resultants() {
        let mut worst = 0.0_f64;
        for n1 in [0.0, 0.5] {
            let law = BekkerWong::new(crate::BekkerWongParams {
                slip_sinkage_n1: n1,
                ..crate::BekkerWongParams::default()
            })
            .unwrap();
            let (r, b) = (0.25, 0.125);
            let k = law.params.soil.bekker_modulus(b);
            let res = |z: f64, slip: f64, l: f64| {
                let x = law.resultants(z, r, b, k, law.kinematics(slip, l, false, None));
                [x.normal, x.drawbar, x.torque, x.lateral]
            };
            for (z, slip, l) in [
                (0.025, 0.2, 0.0),
                (0.025, 0.6, 0.1),
                (0.075, 0.6, 0.1),
                (0.01, -0.3, 0.05),
                (0.004, 0.03, 0.3),
            ] {
                let kin = law.kinematics(slip, l, false, None);
                let arc = law.arc(r, k, 1.0 - z / r, kin, None);
                assert!(arc.split().is_none());
                let a = law.analytic_tangents(&arc, b, kin);
                let h = [1e-6 * z, 1e-6, 1e-6];
                let central: [[f64; 4]; 3] = std::array::from_fn(|t| {
                    let e = |sign: f64| {
                        let d = sign * h[t];
                        match t {
                            0 => res(z + d, slip, l),
                            1 => res(z, slip + d, l),
                            _ => res(z, slip, l + d),
                        }
                    };
                    if t == 2 && l == 0.0 {
                        // l = |v_y|/D ≥ 0: one-sided at 0 (truncation
                        // ½·h·L''/L' ≈ 2e-7 here)
                        let (p, m) = (res(z, slip, 1e-7), res(z, slip, 0.0));
                        return std::array::from_fn(|q| (p[q] - m[q]) / 1e-7);
                    }
                    let (p, m) = (e(1.0), e(-1.0));
                    std::array::from_fn(|q| (p[q] - m[q]) / (2.0 * h[t]))
                });
                let value = res(z, slip, l);
                for q in 0..4 {
                    let rel = (a.value[q] - value[q]).abs() / value[q].abs().max(1e-300);
                    assert!(rel < 1e-12, "value {q}: {} vs {}", a.value[q], value[q]);
                    let scale = (0..3).fold(1e-300_f64, |m, t| m.max(central[t][q].abs()));
                    #[allow(clippy::needless_range_loop)] // t indexes both tables
                    for t in 0..3 {
                        let e = (a.d[q][t] - central[t][q]).abs() / scale;
                        worst = worst.max(e);
                        assert!(
                            e < 1e-6,
                            "n1 {n1} z {z} s {slip} l {l}: resultant {q} direction {t}: \
                             {} vs central {}",
                            a.d[q][t],
                            central[t][q]
                        );
                    }
                }
            }
        }
        println!("worst {worst:e}");
    }
}

//! The ED4060 wall-climb analysis (seed 002 §6.3–6.5.2), reproduced.
//!
//! Planar rocker-bogie (both sides lumped: seed 002 §6.5's masses `M`, `2m_1`,
//! `2m_2`, `4m_3`, `6m_w` in the potential), generalized coordinates
//! `q = (x, y, θ, φ, u, v, w)` (§6.2): wheel 1 centre `(x, y)`, link 1
//! (length `2l_1`) at angle `θ`, the bogie link 3 at angle `φ`, wheel angles
//! `u, v, w` (counter-clockwise). Body positions are those of §6.3: link 1's
//! centre at `(x, y) + l_1 e(θ)`, the box `M` at `(x, y) + 2l_1 e(θ)`, link 2's
//! centre `l_2 e(γ+θ)` behind it, the bogie pivot `B` at `2l_2 e(γ+θ)` behind
//! it, links 3 and 4 and wheels 2 and 3 at `l_3`, `2l_3` along `e(φ)`,
//! `e(δ+φ)` from `B` (`e(a) = (cos a, sin a)`). Links are thin rods
//! (`I = m(2l)²/12`), wheels rings (`I = m r²`), the box has inertia `I` (§6.2).
//!
//! The six constraints of §6.5.1 (wheel 1 against the wall `x = r`, wheels 2
//! and 3 on the floor, pure rolling of all three) leave one degree of freedom,
//! `θ`, with `q(θ)` in closed form (§6.5.1: `x = r`, `φ = 3π/2 − δ/2`,
//! `y = r − 2l_1 sin θ + 2l_2 sin(γ+θ) + 2l_3 cos(δ/2)`, `u = (y − r)/r`, …).
//! With `L = ½m(θ)θ̇² − V(θ)`, `m(θ) = Σ m_i|∂p_i/∂θ|² + I_i(∂a_i/∂θ)²`, the
//! reduced equation is `m θ̈ + ½m′θ̇² = −V′ + Q_drive·q′` with the driving
//! forces of §6.5 `Q_drive = (0, 0, −T_u, −T_v − T_w, T_u, T_v, T_w)`. The
//! multipliers then follow from the seven unreduced equations
//! `Cqᵀλ = M q̈ + c − Q` (§6.5.1 "taking the terms containing the Lagrange
//! multipliers to the LHS"), solved in the least-squares sense (the system
//! is consistent on the manifold); `λ1` is the wall's normal force on wheel
//! 1 (positive pushing it away from the wall), `λ2`, `λ3` the floor's normal
//! forces on wheels 2 and 3, `μ1..3` the rolling (friction) forces.
//!
//! The derivatives `∂p/∂q`, `q′(θ)`, `q″(θ)` are in closed form (the body
//! centres are sums of `e(θ)`, `e(γ+θ)`, `e(φ)`, `e(δ+φ)` terms, see
//! `manifold`; a unit test checks them against central differences of the
//! positions). Time integration ([`advance`]): the adaptive Dormand–Prince
//! 5(4) pair of [`crate::ode`] with step-size control, the lift-off (λ1
//! turning `≤ 0`) located on its dense output by Illinois regula falsi;
//! [`simulate`] keeps the classical fixed-step RK4 as a reference.
//!
//! Validation (`tests/test_wall_climb.py`, through the FMU): the lift-off at
//! the seed's 2.73 s (±0.005 s, its rounding); λ1 against the seed's own
//! closed form of §6.5.1; λ1..3 and μ1..3 along the whole climb against an
//! independent Newton–Euler solution (whole-system force and moment balance,
//! the wheel spins and the bogie's moment about its free pivot) for the
//! seed's and a perturbed vehicle, to ~1e-10 N (with the finite differences
//! the derivatives had before issue 10: ~1e-3 N). Seed 002's Fig. 18 itself cannot be digitised: the
//! seed is a text extract without the image
//! (`fmu/wall_climb/data/seed002_fig18.csv` lists what its text states).

use nalgebra::{SMatrix, SVector};

use crate::ode;

/// Parameters of the planar wall climb, seed 002 §6.5.2 names (`l_1`, `l_2`,
/// `l_3` are HALF link lengths).
#[derive(Debug, Clone, PartialEq)]
pub struct WallClimbParams {
    /// Gravity, m/s².
    pub g: f64,
    /// Wheel-1 pair torque T_u, N·m.
    pub t_u: f64,
    /// Wheel-2 pair torque T_v, N·m.
    pub t_v: f64,
    /// Wheel-3 pair torque T_w, N·m.
    pub t_w: f64,
    /// Box mass M, kg.
    pub m_box: f64,
    /// Box moment of inertia I, kg·m².
    pub i_box: f64,
    /// Half length of link 1, m.
    pub l1: f64,
    /// Half length of link 2, m.
    pub l2: f64,
    /// Half length of the bogie links 3 and 4, m.
    pub l3: f64,
    /// Wheel radius, m.
    pub r: f64,
    /// Angle between links 1 and 2, rad.
    pub gamma: f64,
    /// Angle between links 3 and 4, rad.
    pub delta: f64,
    /// Mass of one link 1, kg.
    pub m1: f64,
    /// Mass of one link 2, kg.
    pub m2: f64,
    /// Mass of one bogie link, kg.
    pub m3: f64,
    /// Mass of one wheel, kg.
    pub mw: f64,
}

impl WallClimbParams {
    /// The §6.5.2 parameter script: g = 10, density 2700, T_u = 280,
    /// T_v = T_w = 50, M = 40, I = M(l_1² + l_2²)/12, l_1 = 0.75,
    /// l_2 = l_3 = 0.375, r = (0.2575 + 0.2425)/2, h = 0.5,
    /// area = π(0.06² − 0.04²), δ = γ = π/2, m_i = 2700·2l_i·area,
    /// m_w = 2700·π(r1² − r2²)·h.
    pub fn seed_002() -> WallClimbParams {
        let rho = 2700.0;
        let area = std::f64::consts::PI * (0.06f64.powi(2) - 0.04f64.powi(2));
        let (l1, l2, l3) = (0.75, 0.375, 0.375);
        let (r1, r2, h) = (0.2575f64, 0.2425f64, 0.5);
        let m_box = 40.0;
        WallClimbParams {
            g: 10.0,
            t_u: 280.0,
            t_v: 50.0,
            t_w: 50.0,
            m_box,
            i_box: m_box * (l1 * l1 + l2 * l2) / 12.0,
            l1,
            l2,
            l3,
            r: 0.5 * (r1 + r2),
            gamma: std::f64::consts::FRAC_PI_2,
            delta: std::f64::consts::FRAC_PI_2,
            m1: rho * 2.0 * l1 * area,
            m2: rho * 2.0 * l2 * area,
            m3: rho * 2.0 * l3 * area,
            mw: rho * std::f64::consts::PI * (r1 * r1 - r2 * r2) * h,
        }
    }
}

type Q7 = SVector<f64, 7>;

/// The configuration at θ on the constraint manifold with the θ-derivatives
/// of the body centres and of `q` ([`WallClimbParams::manifold`]).
struct Manifold {
    q: Q7,
    p: [[f64; 2]; 9],
    dp: [[f64; 2]; 9],
    ddp: [[f64; 2]; 9],
    dq: Q7,
    ddq: Q7,
}

/// One lumped body: mass, rotational inertia, and which angle it turns with.
struct BodyDef {
    mass: f64,
    inertia: f64,
    /// 2 = θ, 3 = φ, 4..6 = wheel angles u, v, w.
    angle_index: usize,
}

fn e(a: f64) -> [f64; 2] {
    [a.cos(), a.sin()]
}

impl WallClimbParams {
    fn bodies(&self) -> [BodyDef; 9] {
        let rod = |m: f64, l: f64| m * (2.0 * l) * (2.0 * l) / 12.0;
        let ring = self.mw * self.r * self.r;
        [
            BodyDef {
                mass: 2.0 * self.mw,
                inertia: 2.0 * ring,
                angle_index: 4,
            }, // wheel 1 pair
            BodyDef {
                mass: 2.0 * self.m1,
                inertia: 2.0 * rod(self.m1, self.l1),
                angle_index: 2,
            }, // links 1
            BodyDef {
                mass: self.m_box,
                inertia: self.i_box,
                angle_index: 2,
            }, // box
            BodyDef {
                mass: 2.0 * self.m2,
                inertia: 2.0 * rod(self.m2, self.l2),
                angle_index: 2,
            }, // links 2
            BodyDef {
                mass: 2.0 * self.m3,
                inertia: 2.0 * rod(self.m3, self.l3),
                angle_index: 3,
            }, // links 3
            BodyDef {
                mass: 2.0 * self.mw,
                inertia: 2.0 * ring,
                angle_index: 5,
            }, // wheel 2 pair
            BodyDef {
                mass: 2.0 * self.m3,
                inertia: 2.0 * rod(self.m3, self.l3),
                angle_index: 3,
            }, // links 4
            BodyDef {
                mass: 2.0 * self.mw,
                inertia: 2.0 * ring,
                angle_index: 6,
            }, // wheel 3 pair
            BodyDef {
                mass: 0.0,
                inertia: 0.0,
                angle_index: 2,
            }, // (bogie pivot, massless)
        ]
    }

    /// Centres of the bodies of [`Self::bodies`] at `q` (§6.3).
    fn positions(&self, q: &Q7) -> [[f64; 2]; 9] {
        let (x, y, th, ph) = (q[0], q[1], q[2], q[3]);
        let add = |a: [f64; 2], s: f64, b: [f64; 2]| [a[0] + s * b[0], a[1] + s * b[1]];
        let w1 = [x, y];
        let link1 = add(w1, self.l1, e(th));
        let bx = add(w1, 2.0 * self.l1, e(th));
        let link2 = add(bx, -self.l2, e(self.gamma + th));
        let b = add(bx, -2.0 * self.l2, e(self.gamma + th));
        let link3 = add(b, self.l3, e(ph));
        let w2 = add(b, 2.0 * self.l3, e(ph));
        let link4 = add(b, self.l3, e(self.delta + ph));
        let w3 = add(b, 2.0 * self.l3, e(self.delta + ph));
        [w1, link1, bx, link2, link3, w2, link4, w3, b]
    }

    /// The constrained configuration `q(θ)` of §6.5.1 (with `w2xi` the
    /// initial x of wheel 2, which only shifts `v` and `w`).
    fn q_of(&self, th: f64) -> Q7 {
        let (l1, l2, l3, r, g, d) = (self.l1, self.l2, self.l3, self.r, self.gamma, self.delta);
        let phi = 1.5 * std::f64::consts::PI - 0.5 * d;
        let y = r - 2.0 * l1 * th.sin() + 2.0 * l2 * (g + th).sin() + 2.0 * l3 * (0.5 * d).cos();
        let u = (y - r) / r;
        // rolling constraints: x_w2 + r v = const, x_w3 + r w = const (zero at θ = 0 reference)
        let mut q = Q7::from_column_slice(&[r, y, th, phi, u, 0.0, 0.0]);
        let p = self.positions(&q);
        q[5] = -p[5][0] / r;
        q[6] = -p[7][0] / r;
        q
    }

    /// Constraint Jacobian `∂C/∂q` (6×7) of §6.5.1.
    fn constraint_jacobian(&self, q: &Q7) -> SMatrix<f64, 6, 7> {
        let (th, ph) = (q[2], q[3]);
        let (l1, l2, l3, r, g, d) = (self.l1, self.l2, self.l3, self.r, self.gamma, self.delta);
        let dy_th = 2.0 * l1 * th.cos() - 2.0 * l2 * (g + th).cos();
        let dx_th = -2.0 * l1 * th.sin() + 2.0 * l2 * (g + th).sin();
        #[rustfmt::skip]
        let c = SMatrix::<f64, 6, 7>::from_row_slice(&[
            1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            0.0, 1.0, dy_th, 2.0 * l3 * ph.cos(), 0.0, 0.0, 0.0,
            0.0, 1.0, dy_th, 2.0 * l3 * (d + ph).cos(), 0.0, 0.0, 0.0,
            0.0, 1.0, 0.0, 0.0, -r, 0.0, 0.0,
            1.0, 0.0, dx_th, -2.0 * l3 * ph.sin(), 0.0, r, 0.0,
            1.0, 0.0, dx_th, -2.0 * l3 * (d + ph).sin(), 0.0, 0.0, r,
        ]);
        c
    }

    fn q_drive(&self) -> Q7 {
        Q7::from_column_slice(&[
            0.0,
            0.0,
            -self.t_u,
            -self.t_v - self.t_w,
            self.t_u,
            self.t_v,
            self.t_w,
        ])
    }

    /// Body positions, their first and second θ-derivatives along the
    /// constraint manifold, and `q′(θ)`, `q″(θ)`, in closed form.
    ///
    /// Every body centre of §6.3 is `(x, y) + a e(θ) + b e(γ+θ) + c e(φ) +
    /// d e(δ+φ)` with constant `a, b, c, d` (half lengths, [`Self::positions`]);
    /// on the manifold of §6.5.1 `x = r` and `φ` are constant and
    /// `y(θ) = r − 2l_1 sin θ + 2l_2 sin(γ+θ) + 2l_3 cos(δ/2)`, so with
    /// `e′(a) = (−sin a, cos a)`, `e″ = −e`:
    /// `p′ = (0, y′) + a e′(θ) + b e′(γ+θ)`, `p″ = (0, y″) − a e(θ) − b e(γ+θ)`,
    /// `y′ = −2l_1 cos θ + 2l_2 cos(γ+θ)`, `y″ = 2l_1 sin θ − 2l_2 sin(γ+θ)`;
    /// the wheel angles follow the rolling constraints: `u = (y − r)/r`,
    /// `v = −x_2/r`, `w = −x_3/r` (`x_2`, `x_3` the bogie wheels' centres).
    fn manifold(&self, th: f64) -> Manifold {
        let coeff = self.rotating_coefficients();
        let (s, c) = th.sin_cos();
        let (sg, cg) = (self.gamma + th).sin_cos();
        let q = self.q_of(th);
        let dy = -2.0 * self.l1 * c + 2.0 * self.l2 * cg;
        let ddy = 2.0 * self.l1 * s - 2.0 * self.l2 * sg;
        let mut dp = [[0.0; 2]; 9];
        let mut ddp = [[0.0; 2]; 9];
        for (k, [a, b, _, _]) in coeff.iter().enumerate() {
            dp[k] = [-a * s - b * sg, dy + a * c + b * cg];
            ddp[k] = [-a * c - b * cg, ddy - a * s - b * sg];
        }
        let r = self.r;
        let dq = Q7::from_column_slice(&[0.0, dy, 1.0, 0.0, dy / r, -dp[5][0] / r, -dp[7][0] / r]);
        let ddq =
            Q7::from_column_slice(&[0.0, ddy, 0.0, 0.0, ddy / r, -ddp[5][0] / r, -ddp[7][0] / r]);
        Manifold {
            q,
            p: self.positions(&q),
            dp,
            ddp,
            dq,
            ddq,
        }
    }

    /// `[a, b, c, d]` of every body of [`Self::bodies`]: its centre is
    /// `(x, y) + a e(θ) + b e(γ+θ) + c e(φ) + d e(δ+φ)` (§6.3, as in
    /// [`Self::positions`]).
    fn rotating_coefficients(&self) -> [[f64; 4]; 9] {
        let (l1, l2, l3) = (self.l1, self.l2, self.l3);
        let bogie = [2.0 * l1, -2.0 * l2];
        [
            [0.0, 0.0, 0.0, 0.0],                // wheel 1
            [l1, 0.0, 0.0, 0.0],                 // link 1
            [2.0 * l1, 0.0, 0.0, 0.0],           // box
            [2.0 * l1, -l2, 0.0, 0.0],           // link 2
            [bogie[0], bogie[1], l3, 0.0],       // link 3
            [bogie[0], bogie[1], 2.0 * l3, 0.0], // wheel 2
            [bogie[0], bogie[1], 0.0, l3],       // link 4
            [bogie[0], bogie[1], 0.0, 2.0 * l3], // wheel 3
            [bogie[0], bogie[1], 0.0, 0.0],      // bogie pivot
        ]
    }

    /// Reduced-equation terms at `θ`: effective mass, `½m′`, generalized force.
    fn reduced_on(&self, mf: &Manifold) -> (f64, f64, f64) {
        let (mut m, mut half_dm, mut force) = (0.0, 0.0, 0.0);
        for (k, b) in self.bodies().iter().enumerate() {
            let (dp, ddp) = (mf.dp[k], mf.ddp[k]);
            let da = mf.dq[b.angle_index];
            let dda = mf.ddq[b.angle_index];
            m += b.mass * (dp[0] * dp[0] + dp[1] * dp[1]) + b.inertia * da * da;
            half_dm += b.mass * (dp[0] * ddp[0] + dp[1] * ddp[1]) + b.inertia * da * dda;
            force -= b.mass * self.g * dp[1];
        }
        force += self.q_drive().dot(&mf.dq);
        (m, half_dm, force)
    }

    /// Reduced-equation terms at `θ`: effective mass, `½m′`, generalized force.
    fn reduced(&self, th: f64) -> (f64, f64, f64) {
        self.reduced_on(&self.manifold(th))
    }

    /// Kinetic plus potential energy at `(θ, θ̇)`, J (potential zero at y = 0).
    pub fn energy(&self, th: f64, th_dot: f64) -> f64 {
        let mf = self.manifold(th);
        let (m, _, _) = self.reduced_on(&mf);
        let p = mf.p;
        let v: f64 = self
            .bodies()
            .iter()
            .zip(p.iter())
            .map(|(b, pk)| b.mass * self.g * pk[1])
            .sum();
        0.5 * m * th_dot * th_dot + v
    }

    /// Work done by the motors between `θa` and `θb`, J:
    /// `Q_drive · (q(θb) − q(θa))` (constant torques).
    pub fn drive_work(&self, th_a: f64, th_b: f64) -> f64 {
        self.q_drive().dot(&(self.q_of(th_b) - self.q_of(th_a)))
    }

    /// Height of wheel 1's centre at `θ`, m (on the constraint manifold).
    pub fn wheel1_height(&self, th: f64) -> f64 {
        self.q_of(th)[1]
    }

    /// λ1 at `(θ, θ̇, θ̈)`: the switching function of the lift-off.
    pub fn lambda_1(&self, th: f64, th_dot: f64, th_ddot: f64) -> f64 {
        self.multipliers_on(&self.manifold(th), th_dot, th_ddot)[0]
    }

    /// θ̈ of the reduced equation.
    pub fn theta_ddot(&self, th: f64, th_dot: f64) -> f64 {
        let (m, half_dm, f) = self.reduced(th);
        (f - half_dm * th_dot * th_dot) / m
    }

    /// The multipliers `[λ1, λ2, λ3, μ1, μ2, μ3]` at `(θ, θ̇)`, N.
    pub fn multipliers(&self, th: f64, th_dot: f64) -> [f64; 6] {
        let mf = self.manifold(th);
        let (m, half_dm, f) = self.reduced_on(&mf);
        self.multipliers_on(&mf, th_dot, (f - half_dm * th_dot * th_dot) / m)
    }

    /// θ̈ and the multipliers at `(θ, θ̇)` (one evaluation of the geometry).
    pub fn theta_ddot_and_multipliers(&self, th: f64, th_dot: f64) -> (f64, [f64; 6]) {
        let mf = self.manifold(th);
        let (m, half_dm, f) = self.reduced_on(&mf);
        let th_dd = (f - half_dm * th_dot * th_dot) / m;
        (th_dd, self.multipliers_on(&mf, th_dot, th_dd))
    }

    /// The multipliers at `(θ, θ̇, θ̈)`: the seven unreduced equations
    /// `Cqᵀλ = M q̈ + c − Q` in the least-squares sense. The body
    /// Jacobians `∂p/∂(x, y, θ, φ)` are `(1, 0)`, `(0, 1)`,
    /// `a e′(θ) + b e′(γ+θ)`, `c e′(φ) + d e′(δ+φ)` ([`Self::manifold`]).
    fn multipliers_on(&self, mf: &Manifold, th_dot: f64, th_dd: f64) -> [f64; 6] {
        let q_acc = mf.dq * th_dd + mf.ddq * th_dot * th_dot;
        let (th, ph) = (mf.q[2], mf.q[3]);
        let (s, c) = th.sin_cos();
        let (sg, cg) = (self.gamma + th).sin_cos();
        let (sp, cp) = ph.sin_cos();
        let (sd, cd) = (self.delta + ph).sin_cos();
        // residual r = Σ J_iᵀ(m a_i) + J_aᵀ I α_i − Q_pot − Q_drive
        let mut res = -self.q_drive();
        let coeff = self.rotating_coefficients();
        for (k, b) in self.bodies().iter().enumerate() {
            let (dp, ddp) = (mf.dp[k], mf.ddp[k]);
            let acc = [
                dp[0] * th_dd + ddp[0] * th_dot * th_dot,
                dp[1] * th_dd + ddp[1] * th_dot * th_dot,
            ];
            let f = [b.mass * acc[0], b.mass * (acc[1] + self.g)]; // inertial force minus weight
            let [ca, cb, cc, cdd] = coeff[k];
            let j_th = [-ca * s - cb * sg, ca * c + cb * cg];
            let j_ph = [-cc * sp - cdd * sd, cc * cp + cdd * cd];
            res[0] += f[0];
            res[1] += f[1];
            res[2] += j_th[0] * f[0] + j_th[1] * f[1];
            res[3] += j_ph[0] * f[0] + j_ph[1] * f[1];
            res[b.angle_index] += b.inertia * q_acc[b.angle_index];
        }
        let ct = self.constraint_jacobian(&mf.q).transpose(); // 7×6
        let ata = ct.transpose() * ct;
        let atb = ct.transpose() * res;
        let lam = ata
            .lu()
            .solve(&atb)
            .unwrap_or_else(SVector::<f64, 6>::zeros);
        [lam[0], lam[1], lam[2], lam[3], lam[4], lam[5]]
    }

    /// θ at which wheel 1 starts the climb: touching the floor (`y = r`) and
    /// the wall, the bogie wheels on the floor. Bisection on
    /// `2l_1 sin θ − 2l_2 sin(γ+θ) = 2l_3 cos(δ/2)` over `(0, π/2)`.
    pub fn start_angle(&self) -> Option<f64> {
        let f = |th: f64| {
            2.0 * self.l1 * th.sin()
                - 2.0 * self.l2 * (self.gamma + th).sin()
                - 2.0 * self.l3 * (0.5 * self.delta).cos()
        };
        let (mut a, mut b) = (0.0f64, std::f64::consts::FRAC_PI_2);
        if f(a) * f(b) > 0.0 {
            return None;
        }
        for _ in 0..100 {
            let m = 0.5 * (a + b);
            if f(a) * f(m) <= 0.0 {
                b = m;
            } else {
                a = m;
            }
        }
        Some(0.5 * (a + b))
    }
}

/// Time history of the wall climb.
#[derive(Debug, Clone, PartialEq)]
pub struct WallClimbResult {
    /// Times, s.
    pub time: Vec<f64>,
    /// θ(t), rad.
    pub theta: Vec<f64>,
    /// θ̇(t), rad/s.
    pub theta_dot: Vec<f64>,
    /// Height of wheel 1's centre y(t), m.
    pub wheel1_height: Vec<f64>,
    /// `[λ1, λ2, λ3]`: wall force on wheel 1, floor forces on wheels 2 and 3, N.
    pub normal_forces: Vec<[f64; 3]>,
    /// First time at which λ1 changes sign (wheel 1 leaves the wall), s.
    pub leave_time: Option<f64>,
}

/// Integrates the reduced equation from rest at `theta0` with RK4 step `dt`
/// until wheel 1 leaves the wall (λ1 turns negative) or `t_end`.
pub fn simulate(p: &WallClimbParams, theta0: f64, dt: f64, t_end: f64) -> WallClimbResult {
    let mut res = WallClimbResult {
        time: vec![],
        theta: vec![],
        theta_dot: vec![],
        wheel1_height: vec![],
        normal_forces: vec![],
        leave_time: None,
    };
    let (mut th, mut w, mut t) = (theta0, 0.0f64, 0.0f64);
    let push = |res: &mut WallClimbResult, t: f64, th: f64, w: f64| {
        let l = p.multipliers(th, w);
        res.time.push(t);
        res.theta.push(th);
        res.theta_dot.push(w);
        res.wheel1_height.push(p.q_of(th)[1]);
        res.normal_forces.push([l[0], l[1], l[2]]);
        l[0]
    };
    let mut lam_prev = push(&mut res, t, th, w);
    let n = (t_end / dt).ceil() as usize;
    for _ in 0..n {
        let f = |th: f64, w: f64| (w, p.theta_ddot(th, w));
        let k1 = f(th, w);
        let k2 = f(th + 0.5 * dt * k1.0, w + 0.5 * dt * k1.1);
        let k3 = f(th + 0.5 * dt * k2.0, w + 0.5 * dt * k2.1);
        let k4 = f(th + dt * k3.0, w + dt * k3.1);
        th += dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        w += dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        t += dt;
        if !(th.is_finite() && w.is_finite()) {
            break;
        }
        let lam = push(&mut res, t, th, w);
        if lam_prev > 0.0 && lam <= 0.0 {
            // linear interpolation of the sign change
            res.leave_time = Some(t - dt * lam / (lam - lam_prev));
            break;
        }
        lam_prev = lam;
    }
    res
}

/// Advances the reduced equation `(θ, θ̇)' = (θ̇, θ̈(θ, θ̇))` from `(t0, y0)`
/// to `t_end` with the adaptive Dormand–Prince 5(4) integrator of
/// [`crate::ode`], stopping where λ1 turns from `> 0` to `≤ 0` (wheel 1
/// leaves the wall; located on the dense output): then [`ode::Run::event`]
/// holds the lift-off time and state.
pub fn advance(
    p: &WallClimbParams,
    t0: f64,
    y0: [f64; 2],
    t_end: f64,
    h_start: Option<f64>,
    cfg: &ode::Config,
) -> Result<ode::Run<2>, ode::OdeError> {
    ode::integrate(
        |_t, y: &[f64; 2]| [y[1], p.theta_ddot(y[0], y[1])],
        t0,
        y0,
        t_end,
        h_start,
        cfg,
        Some(|_t, y: &[f64; 2], f: &[f64; 2]| p.lambda_1(y[0], y[1], f[1])),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_derivatives_match_central_differences_of_the_positions() {
        let mut p = WallClimbParams::seed_002();
        p.gamma = 1.7;
        p.delta = 1.4;
        for th in [0.5, 0.8, 1.1] {
            let mf = p.manifold(th);
            let h = 1e-4;
            let (qm, q0, qp) = (p.q_of(th - h), p.q_of(th), p.q_of(th + h));
            let (pm, p0, pp) = (p.positions(&qm), p.positions(&q0), p.positions(&qp));
            for k in 0..9 {
                for i in 0..2 {
                    let d = (pp[k][i] - pm[k][i]) / (2.0 * h);
                    let dd = (pp[k][i] - 2.0 * p0[k][i] + pm[k][i]) / (h * h);
                    assert!((mf.dp[k][i] - d).abs() < 1e-7, "p' body {k}");
                    assert!((mf.ddp[k][i] - dd).abs() < 1e-5, "p'' body {k}");
                    assert_eq!(mf.p[k][i], p0[k][i]);
                }
            }
            for j in 0..7 {
                let d = (qp[j] - qm[j]) / (2.0 * h);
                let dd = (qp[j] - 2.0 * q0[j] + qm[j]) / (h * h);
                assert!((mf.dq[j] - d).abs() < 1e-7, "q' {j}");
                assert!((mf.ddq[j] - dd).abs() < 1e-5, "q'' {j}");
            }
            // the body Jacobians of multipliers_on against differences in x, y, θ, φ
            let coeff = p.rotating_coefficients();
            for (j, e) in [(2usize, 1e-6), (3, 1e-6)] {
                let (mut a, mut c) = (q0, q0);
                a[j] += e;
                c[j] -= e;
                let (pa, pc) = (p.positions(&a), p.positions(&c));
                for k in 0..9 {
                    let [ca, cb, cc, cd] = coeff[k];
                    let jac = if j == 2 {
                        [
                            -ca * th.sin() - cb * (p.gamma + th).sin(),
                            ca * th.cos() + cb * (p.gamma + th).cos(),
                        ]
                    } else {
                        let ph = q0[3];
                        [
                            -cc * ph.sin() - cd * (p.delta + ph).sin(),
                            cc * ph.cos() + cd * (p.delta + ph).cos(),
                        ]
                    };
                    for i in 0..2 {
                        assert!((jac[i] - (pa[k][i] - pc[k][i]) / (2.0 * e)).abs() < 1e-8);
                    }
                }
            }
        }
    }

    #[test]
    fn adaptive_lift_off_equals_fine_fixed_step_rk4_and_the_seed() {
        let p = WallClimbParams::seed_002();
        let th0 = p.start_angle().unwrap();
        let cfg = ode::Config {
            rtol: 1e-6,
            atol: 1e-6,
            h_max: 1.0,
            max_steps: 10_000,
        };
        let run = advance(&p, 0.0, [th0, 0.0], 10.0, None, &cfg).unwrap();
        let ev = run.event.expect("wheel 1 leaves the wall");
        let rk4 = simulate(&p, th0, 2.5e-4, 10.0).leave_time.unwrap();
        println!(
            "lift-off {:.6} s adaptive ({} evaluations, {} steps, {} rejected), {rk4:.6} s RK4 0.25 ms",
            ev.t, run.evaluations, run.accepted, run.rejected
        );
        assert!((ev.t - rk4).abs() < 1e-4, "{} vs {rk4}", ev.t);
        assert!((ev.t - 2.7343).abs() < 1e-3 && (ev.t - 2.73).abs() <= 0.005);
        // the event state is just past the crossing
        let l1 = p.multipliers(ev.y[0], ev.y[1])[0];
        assert!(l1 <= 0.0 && l1 > -1e-6, "{l1}");
        assert!(run.evaluations < 400, "{}", run.evaluations);
    }
}

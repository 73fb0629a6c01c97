//! Kinematics of the rocker-bogie: body poses, velocity Jacobians and the
//! velocity-product (Coriolis/centrifugal) accelerations, all in the chassis
//! frame.
//!
//! Generalized velocities `u` (15): `[v_c (3), ω_b (3), δ̇, β̇_L, β̇_R, ω_1..6]`,
//! where `v_c` is the chassis centre-of-mass velocity and `ω_b` the chassis
//! angular velocity, both in chassis coordinates; `δ` the differential angle
//! (left rocker `+δ`, right rocker `−δ` about the chassis `+y`, seed 002 §5);
//! `β_L`, `β_R` the bogie angles relative to their rockers (about `+y`);
//! `ω_i` the wheel spin rates relative to their carriers (about the axle,
//! positive rolling forward).
//!
//! For a point `r` of body `k` the chassis-frame velocity is `J_k u`; its
//! acceleration with `u̇ = 0` (the velocity-product term) is
//! `a⁰ = ω_b×v_c + ω_b×(ω_b×r) + 2ω_b×ṙ + r̈⁰`, with `ṙ`, `r̈⁰` the velocity and
//! velocity-product acceleration relative to the chassis (revolute chain about
//! parallel axes: `r̈⁰ = Ω_r×ṙ_B + Ω_b×(ṙ − ṙ_B)` on a bogie, `Ω_r×ṙ` on a
//! rocker). Body angular velocity `ω_k = ω_b + Ω_rel`, `α⁰ = ω_b×Ω_rel + Ω̇⁰_rel`
//! (`Ω̇⁰ = ω_i Ω_carrier×a` for a wheel's rotating axle `a`).

use nalgebra::{Matrix3, Vector3};

use crate::params::{Geometry, RockerWheel, RoverParams};

/// Number of generalized velocities.
pub const NDOF: usize = 15;
/// Index of the differential rate in `u`.
pub const I_DELTA: usize = 6;
/// Index of the left bogie rate (right is `I_BOGIE + 1`).
pub const I_BOGIE: usize = 7;
/// Index of the first wheel spin rate.
pub const I_SPIN: usize = 9;

pub(crate) type V3 = Vector3<f64>;

/// Rotation about `+y` by the angle whose `(sin, cos)` is `sc`, applied to `v`.
pub(crate) fn rot_y(sc: (f64, f64), v: V3) -> V3 {
    let (s, c) = sc;
    V3::new(c * v.x + s * v.z, v.y, -s * v.x + c * v.z)
}

fn rot_y_mat(sc: (f64, f64)) -> Matrix3<f64> {
    let (s, c) = sc;
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

fn rot_z_mat(a: f64) -> Matrix3<f64> {
    // (unsteered wheels, the common case: sin ±0 = ±0 and cos ±0 = 1 exactly,
    // without the libm call)
    let (s, c) = if a == 0.0 { (a, 1.0) } else { a.sin_cos() };
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Level-pose geometry of one side, derived from the parameters.
#[derive(Debug, Clone)]
pub(crate) struct SideGeometry {
    /// Rocker pivot in the chassis frame.
    pub pivot: V3,
    /// Rocker wheel centre relative to the pivot.
    pub rocker_wheel: V3,
    /// Bogie pivot relative to the rocker pivot.
    pub bogie_pivot: V3,
    /// Bogie wheel centres relative to the bogie pivot: `[front arm, rear arm]`.
    pub bogie_wheels: [V3; 2],
    /// Rocker and bogie centres of mass relative to their pivots.
    pub rocker_com: V3,
    /// Bogie centre of mass relative to the bogie pivot.
    pub bogie_com: V3,
}

/// Precomputed constant geometry.
#[derive(Debug, Clone)]
pub(crate) struct Geom {
    pub sides: [SideGeometry; 2],
    pub rocker_wheel_front: bool,
}

impl Geom {
    pub fn new(p: &RoverParams) -> Geom {
        let g = &p.geometry;
        let l = level_side(g);
        let xz = |v: [f64; 2]| V3::new(v[0], 0.0, v[1]);
        let side = |s: f64| SideGeometry {
            pivot: V3::new(g.pivot_x, s * 0.5 * g.track_width, g.pivot_z),
            rocker_wheel: xz(l.rocker_wheel),
            bogie_pivot: xz(l.bogie_pivot),
            bogie_wheels: [xz(l.bogie_front), xz(l.bogie_rear)],
            rocker_com: V3::new(p.rocker.com[0], 0.0, p.rocker.com[1]),
            bogie_com: V3::new(p.bogie.com[0], 0.0, p.bogie.com[1]),
        };
        Geom {
            sides: [side(1.0), side(-1.0)],
            rocker_wheel_front: l.sigma > 0.0,
        }
    }
}

/// Level-pose geometry of one rocker-bogie side in its plane, `[x, z]` in m
/// (x forward, z up), from [`Geometry`] with seed 000's names ("Kinematics":
/// `a`, `b` of the rocker, `c`, `d` of the bogie): each rocker arm makes
/// `γ/2` with the downward vertical, each bogie arm `β/2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevelSide {
    /// Direction of the rocker wheel from the rocker pivot: `+1` front
    /// ([`RockerWheel::Front`]), `−1` rear.
    pub sigma: f64,
    /// Rocker wheel centre relative to the rocker pivot.
    pub rocker_wheel: [f64; 2],
    /// Bogie pivot relative to the rocker pivot.
    pub bogie_pivot: [f64; 2],
    /// Front bogie wheel centre relative to the bogie pivot.
    pub bogie_front: [f64; 2],
    /// Rear bogie wheel centre relative to the bogie pivot.
    pub bogie_rear: [f64; 2],
}

/// The level pose of one side ([`LevelSide`]); the one place the rover
/// model and the quasi-static analysis take it from.
pub fn level_side(g: &Geometry) -> LevelSide {
    let sigma = match g.rocker_wheel {
        RockerWheel::Front => 1.0,
        RockerWheel::Rear => -1.0,
    };
    let (sg, cg) = (0.5 * g.gamma).sin_cos();
    let (sb, cb) = (0.5 * g.beta).sin_cos();
    LevelSide {
        sigma,
        rocker_wheel: [sigma * g.l1 * sg, -g.l1 * cg],
        bogie_pivot: [-sigma * g.lb * sg, -g.lb * cg],
        bogie_front: [g.l2 * sb, -g.l2 * cb],
        bogie_rear: [-g.l2 * sb, -g.l2 * cb],
    }
}

/// Side sign: left `+1`, right `−1`.
pub(crate) fn side_sign(side: usize) -> f64 {
    if side == 0 { 1.0 } else { -1.0 }
}

/// The most non-zero columns of a [`BodyJac`]: the six chassis columns, the
/// differential, a bogie, a spin and a spare.
pub(crate) const MAX_COLUMNS: usize = 10;
/// The chassis columns that start every [`BodyJac`].
pub(crate) const CHASSIS_COLUMNS: usize = 6;

/// A sparse 6×15 body Jacobian (rows: linear velocity of the body point,
/// angular velocity of the body, chassis coordinates).
///
/// Its first six columns are always the chassis columns at the body point
/// `r` (`lin = e_k, ang = 0` for k < 3, `lin = e_k × r, ang = e_k` for
/// k = 3..6): they are not stored (every product with them is formed from
/// `r`, [`BodyJac::column`] gives them), so `lin[..6]` and `ang[..6]` hold
/// NaN; only the joint columns, pushed after them, are.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BodyJac {
    pub idx: [usize; MAX_COLUMNS],
    pub lin: [V3; MAX_COLUMNS],
    pub ang: [V3; MAX_COLUMNS],
    pub n: usize,
    /// The body point of [`BodyJac::set_base`], which the chassis columns
    /// are formed from.
    pub r: V3,
}

/// The unstored chassis columns' placeholder: a read of one is NaN.
const UNSTORED: V3 = V3::new(f64::NAN, f64::NAN, f64::NAN);

impl BodyJac {
    const ZERO: BodyJac = BodyJac {
        idx: [0; MAX_COLUMNS],
        lin: [UNSTORED; MAX_COLUMNS],
        ang: [UNSTORED; MAX_COLUMNS],
        n: 0,
        r: V3::new(0.0, 0.0, 0.0),
    };

    /// Makes `self` the six chassis columns at the body point `r` (and no
    /// joint column yet), in place: only their indices and `r` are written
    /// (the columns come from `r`, see [`BodyJac`]); the joint columns past
    /// them keep what they held, which nothing reads (every use stops at
    /// `n`; a body of the kinematics pushes the same columns at every
    /// evaluation).
    fn set_base(&mut self, r: V3) {
        self.n = 6;
        self.r = r;
        self.idx[..CHASSIS_COLUMNS].copy_from_slice(&[0, 1, 2, 3, 4, 5]);
    }

    /// Column `k < n` as `(lin, ang)`: a chassis column (k < 6) from its
    /// structure (`e_k × r` as nalgebra's `cross` forms it), a joint column
    /// as stored. (The tests' reference: the evaluation forms every product
    /// with a chassis column from `r`.)
    #[cfg(test)]
    pub fn column(&self, k: usize) -> (V3, V3) {
        if k < 3 {
            (V3::ith(k, 1.0), V3::zeros())
        } else if k < CHASSIS_COLUMNS {
            let e = V3::ith(k - 3, 1.0);
            (e.cross(&self.r), e)
        } else {
            (self.lin[k], self.ang[k])
        }
    }

    fn push(&mut self, index: usize, lin: V3, ang: V3) {
        self.idx[self.n] = index;
        self.lin[self.n] = lin;
        self.ang[self.n] = ang;
        self.n += 1;
    }
    /// Linear velocity `J_lin u`.
    pub fn lin_vel(&self, u: &[f64; NDOF]) -> V3 {
        // The chassis columns from their structure (see `r`): `v_c + ω × r`,
        // the non-zero products of the plain sum `Σ_k lin_k u_idx[k]` added
        // in its order (`e_x × r = (0, −r_z, r_y)`, ...), so equal to it bit
        // for bit; only a zero's sign may differ.
        let r = &self.r;
        let mut v = V3::new(
            (u[0] + r.z * u[4]) - r.y * u[5],
            (u[1] - r.z * u[3]) + r.x * u[5],
            (u[2] + r.y * u[3]) - r.x * u[4],
        );
        for k in 6..self.n {
            v += self.lin[k] * u[self.idx[k]];
        }
        v
    }
    /// Adds `J_linᵀ f + J_angᵀ m` to `q`.
    pub fn add_transpose(&self, f: &V3, m: &V3, q: &mut [f64; NDOF]) {
        // The chassis columns from their structure (see `r`): `f` and
        // `r × f + m`. These are the products and sums of the dot products
        // `lin·f + ang·m` without the terms that are products with an exact
        // zero (nalgebra's 3-vector dot and cross are `(a + b) + c` and
        // `a·b − c·d`, so e.g. `(e_x × r)·f = (−r_z f_y) + r_y f_z`, which is
        // `(r × f)_x` bit for bit); only a zero's sign may differ.
        let rf = self.r.cross(f);
        for k in 0..3 {
            q[k] += f[k];
            q[3 + k] += rf[k] + m[k];
        }
        for k in 6..self.n {
            q[self.idx[k]] += self.lin[k].dot(f) + self.ang[k].dot(m);
        }
    }
    /// `J_linᵀ f + J_angᵀ m` on the Jacobian's columns: entry `c` is row
    /// `idx[c]` (the other rows are zero), the values [`BodyJac::add_transpose`]
    /// adds (the same arithmetic).
    pub fn transpose_columns(&self, f: &V3, m: &V3, out: &mut [f64; MAX_COLUMNS]) {
        let rf = self.r.cross(f);
        for k in 0..3 {
            out[k] = f[k];
            out[3 + k] = rf[k] + m[k];
        }
        let n = self.n;
        for ((o, lin), ang) in out[6..n]
            .iter_mut()
            .zip(&self.lin[6..n])
            .zip(&self.ang[6..n])
        {
            *o = lin.dot(f) + ang.dot(m);
        }
    }
}

/// One rigid body of the rover in the current configuration.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BodyState {
    /// Centre of mass (or wheel centre) in the chassis frame.
    pub r: V3,
    pub mass: f64,
    /// Inertia about the centre of mass, chassis coordinates.
    pub inertia: Matrix3<f64>,
    pub jac: BodyJac,
    /// Velocity-product acceleration of the centre, chassis coordinates.
    pub a0: V3,
    /// Angular velocity, chassis coordinates.
    pub omega: V3,
    /// Velocity-product angular acceleration.
    pub alpha0: V3,
}

impl BodyState {
    /// A placeholder (all zero), overwritten by [`bodies_into`].
    pub const ZERO: BodyState = BodyState {
        r: V3::new(0.0, 0.0, 0.0),
        mass: 0.0,
        inertia: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        jac: BodyJac::ZERO,
        a0: V3::new(0.0, 0.0, 0.0),
        omega: V3::new(0.0, 0.0, 0.0),
        alpha0: V3::new(0.0, 0.0, 0.0),
    };
}

/// Per-wheel geometry in the current configuration (chassis frame).
#[derive(Debug, Clone, Copy)]
pub(crate) struct WheelFrame {
    /// Wheel centre.
    pub centre: V3,
    /// Axle direction (positive spin about it rolls forward).
    pub axle: V3,
    /// Forward direction of the wheel (heading).
    pub forward: V3,
    /// Index of the wheel's body in the body list.
    pub body: usize,
}

impl WheelFrame {
    /// A placeholder, overwritten by [`bodies_into`].
    pub const ZERO: WheelFrame = WheelFrame {
        centre: V3::new(0.0, 0.0, 0.0),
        axle: V3::new(0.0, 0.0, 0.0),
        forward: V3::new(0.0, 0.0, 0.0),
        body: 0,
    };
}

/// Joint coordinates: differential, bogies, steering of the 6 wheels.
pub(crate) struct Config<'a> {
    pub delta: f64,
    pub bogie: [f64; 2],
    pub steer: [f64; 6],
    pub u: &'a [f64; NDOF],
}

/// Body index of wheel `i` (0..6) in the list built by [`bodies`].
pub(crate) const fn wheel_body(i: usize) -> usize {
    5 + i
}

/// All 11 bodies (chassis, rocker L/R, bogie L/R, wheels LF LM LR RF RM RR)
/// and the wheel frames.
pub(crate) fn bodies(
    p: &RoverParams,
    geo: &Geom,
    cfg: &Config,
) -> ([BodyState; 11], [WheelFrame; 6]) {
    let mut list = [BodyState::ZERO; 11];
    let mut wheels = [WheelFrame::ZERO; 6];
    bodies_into(p, geo, cfg, &mut list, &mut wheels);
    (list, wheels)
}

/// [`bodies`] written into `list` and `wheels` (every element overwritten;
/// the integrator's scratch space, so that no 8 kB array is moved per step).
pub(crate) fn bodies_into(
    p: &RoverParams,
    geo: &Geom,
    cfg: &Config,
    list: &mut [BodyState; 11],
    wheels: &mut [WheelFrame; 6],
) {
    let u = cfg.u;
    let v_c = V3::new(u[0], u[1], u[2]);
    let w_b = V3::new(u[3], u[4], u[5]);
    // (the same for every body)
    let w_v = w_b.cross(&v_c);
    let ey = V3::y();
    let diag = |i: [f64; 3]| Matrix3::from_diagonal(&V3::new(i[0], i[1], i[2]));
    // (every body is written in place, its Jacobian built in its slot: no
    // 600-byte Jacobian built and moved per body)
    #[allow(clippy::too_many_arguments)]
    let finish = |b: &mut BodyState,
                  r: V3,
                  rdot: V3,
                  rdd0: V3,
                  mass: f64,
                  inertia: Matrix3<f64>,
                  omega_rel: V3,
                  alpha_rel0: V3| {
        b.r = r;
        b.mass = mass;
        b.inertia = inertia;
        b.a0 = w_v + w_b.cross(&w_b.cross(&r)) + 2.0 * w_b.cross(&rdot) + rdd0;
        b.omega = w_b + omega_rel;
        b.alpha0 = w_b.cross(&omega_rel) + alpha_rel0;
    };
    let zero = V3::zeros();
    list[0].jac.set_base(zero);
    finish(
        &mut list[0],
        zero,
        zero,
        zero,
        p.chassis.mass,
        diag(p.chassis.inertia),
        zero,
        zero,
    );
    // the wheel is axisymmetric: diag(It, Is, It) = It 1 + (Is − It) e_y e_yᵀ
    // in its own axes, so about any axle direction a it is It 1 + (Is − It) a aᵀ
    let (i_t, i_s) = (p.wheel.transverse_inertia, p.wheel.spin_inertia);
    for side in 0..2 {
        let s = side_sign(side);
        let sg = &geo.sides[side];
        let phi = s * cfg.delta;
        let sc_r = phi.sin_cos();
        let phib = phi + cfg.bogie[side];
        let sc_b = phib.sin_cos();
        let om_r = ey * (s * u[I_DELTA]);
        let om_b = om_r + ey * u[I_BOGIE + side];
        let p_piv = sg.pivot;
        let b_piv = p_piv + rot_y(sc_r, sg.bogie_pivot);
        let b_dot = om_r.cross(&(b_piv - p_piv));
        let b_dd0 = om_r.cross(&b_dot);
        // Jacobian builders
        let rocker_jac = |j: &mut BodyJac, r: V3| {
            j.set_base(r);
            j.push(I_DELTA, (ey * s).cross(&(r - p_piv)), ey * s);
        };
        let bogie_jac = |j: &mut BodyJac, r: V3| {
            rocker_jac(j, r);
            j.push(I_BOGIE + side, ey.cross(&(r - b_piv)), ey);
        };
        let on_rocker = |r: V3| {
            let rd = om_r.cross(&(r - p_piv));
            (rd, om_r.cross(&rd))
        };
        let on_bogie = |r: V3| {
            let rd = b_dot + om_b.cross(&(r - b_piv));
            (rd, b_dd0 + om_b.cross(&(rd - b_dot)))
        };
        // rocker
        let rc = p_piv + rot_y(sc_r, sg.rocker_com);
        let (rd, rdd) = on_rocker(rc);
        let ri = rot_y_mat(sc_r) * diag(p.rocker.inertia) * rot_y_mat(sc_r).transpose();
        rocker_jac(&mut list[1 + side].jac, rc);
        finish(
            &mut list[1 + side],
            rc,
            rd,
            rdd,
            p.rocker.mass,
            ri,
            om_r,
            zero,
        );
        // bogie
        let bc = b_piv + rot_y(sc_b, sg.bogie_com);
        let (rd, rdd) = on_bogie(bc);
        let bi = rot_y_mat(sc_b) * diag(p.bogie.inertia) * rot_y_mat(sc_b).transpose();
        bogie_jac(&mut list[3 + side].jac, bc);
        finish(
            &mut list[3 + side],
            bc,
            rd,
            rdd,
            p.bogie.mass,
            bi,
            om_b,
            zero,
        );
        // wheels: k = 0 front, 1 middle, 2 rear
        for k in 0..3 {
            let i = 3 * side + k;
            let on_rocker_wheel =
                (k == 0 && geo.rocker_wheel_front) || (k == 2 && !geo.rocker_wheel_front);
            let body = &mut list[wheel_body(i)];
            let (centre, carrier_sc, om_c, (rd, rdd)) = if on_rocker_wheel {
                let c = p_piv + rot_y(sc_r, sg.rocker_wheel);
                rocker_jac(&mut body.jac, c);
                (c, sc_r, om_r, on_rocker(c))
            } else {
                let arm = if geo.rocker_wheel_front { k - 1 } else { k };
                let c = b_piv + rot_y(sc_b, sg.bogie_wheels[arm]);
                bogie_jac(&mut body.jac, c);
                (c, sc_b, om_b, on_bogie(c))
            };
            let rw = rot_y_mat(carrier_sc) * rot_z_mat(cfg.steer[i]);
            let axle = rw * ey;
            let forward = rw * V3::x();
            let spin = u[I_SPIN + i];
            body.jac.push(I_SPIN + i, zero, axle);
            let inertia =
                Matrix3::from_diagonal_element(i_t) + axle * axle.transpose() * (i_s - i_t);
            let omega_rel = om_c + axle * spin;
            let alpha_rel0 = om_c.cross(&axle) * spin;
            finish(
                body,
                centre,
                rd,
                rdd,
                p.wheel.mass,
                inertia,
                omega_rel,
                alpha_rel0,
            );
            wheels[i] = WheelFrame {
                centre,
                axle,
                forward,
                body: wheel_body(i),
            };
        }
    }
}

/// Tests' reproducible numbers (xorshift64).
#[cfg(test)]
pub(crate) struct TestRng(pub u64);

#[cfg(test)]
impl TestRng {
    /// A number uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let x = &mut self.0;
        *x ^= *x << 13;
        *x ^= *x >> 7;
        *x ^= *x << 17;
        lo + (hi - lo) * ((*x >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Tests' posed MER rover: its bodies and wheel frames at joint angles,
/// steering and velocities drawn from `uniform(lo, hi)`.
#[cfg(test)]
pub(crate) fn posed_mer(
    uniform: &mut dyn FnMut(f64, f64) -> f64,
) -> ([BodyState; 11], [WheelFrame; 6]) {
    let p = RoverParams::from_toml_str(include_str!("../../../models/rover/mer.toml")).unwrap();
    let geo = Geom::new(&p);
    let u: [f64; NDOF] = std::array::from_fn(|_| uniform(-2.0, 2.0));
    let cfg = Config {
        delta: uniform(-0.3, 0.3),
        bogie: [uniform(-0.4, 0.4), uniform(-0.4, 0.4)],
        steer: std::array::from_fn(|_| uniform(-0.5, 0.5)),
        u: &u,
    };
    bodies(&p, &geo, &cfg)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `add_transpose` from the chassis columns' structure equals the
    /// plain `Σ_k e_idx[k] (lin_k·f + ang_k·m)`, and `lin_vel` the plain
    /// `Σ_k lin_k u_idx[k]`, bit for bit (up to a zero's sign) for every
    /// body of posed rovers, and every Jacobian starts with the structure
    /// they rely on.
    #[test]
    fn add_transpose_and_lin_vel_from_the_structure_equal_the_plain_sums() {
        let mut rng = TestRng(0x2545_F491_4F6C_DD1D);
        let mut uniform = |lo: f64, hi: f64| rng.uniform(lo, hi);
        let mut compared = 0;
        for _ in 0..200 {
            let (bodies, _) = posed_mer(&mut uniform);
            for b in &bodies {
                let j = &b.jac;
                // the chassis columns' indices, and nothing stored for them
                for k in 0..CHASSIS_COLUMNS {
                    assert_eq!(j.idx[k], k);
                    assert!(j.lin[k].iter().chain(j.ang[k].iter()).all(|x| x.is_nan()));
                }
                let f = V3::new(uniform(-9.0, 9.0), uniform(-9.0, 9.0), uniform(-9.0, 9.0));
                let m = V3::new(uniform(-9.0, 9.0), uniform(-9.0, 9.0), uniform(-9.0, 9.0));
                let mut q = std::array::from_fn(|_| uniform(-1.0, 1.0));
                let mut plain = q;
                j.add_transpose(&f, &m, &mut q);
                for k in 0..j.n {
                    let (lin, ang) = j.column(k);
                    plain[j.idx[k]] += lin.dot(&f) + ang.dot(&m);
                }
                for (a, b) in q.iter().zip(&plain) {
                    assert!(
                        a.to_bits() == b.to_bits() || (*a == 0.0 && *b == 0.0),
                        "{a} vs {b}"
                    );
                }
                // lin_vel likewise against the plain Σ_k lin_k u_idx[k]
                let u: [f64; NDOF] = std::array::from_fn(|_| uniform(-3.0, 3.0));
                let mut plain_v = V3::zeros();
                for k in 0..j.n {
                    plain_v += j.column(k).0 * u[j.idx[k]];
                }
                let v = j.lin_vel(&u);
                for (a, b) in v.iter().zip(plain_v.iter()) {
                    assert!(
                        a.to_bits() == b.to_bits() || (*a == 0.0 && *b == 0.0),
                        "lin_vel {a} vs {b}"
                    );
                }
                compared += 1;
            }
        }
        assert_eq!(compared, 200 * 11);
    }

    /// Against the definition of the parameters: arm lengths `l1`, `lb`,
    /// `l2`, included angles `γ`, `β`, arms symmetric about the downward
    /// vertical, the rocker wheel on the side `rocker_wheel` names.
    #[test]
    fn the_level_side_has_the_arm_lengths_and_included_angles() {
        let text = include_str!("../../../models/rover/mer.toml");
        for rear in [false, true] {
            let mut g = RoverParams::from_toml_str(text).unwrap().geometry;
            if rear {
                g.rocker_wheel = RockerWheel::Rear;
            }
            let l = level_side(&g);
            let norm = |v: [f64; 2]| v[0].hypot(v[1]);
            let between = |u: [f64; 2], v: [f64; 2]| {
                ((u[0] * v[0] + u[1] * v[1]) / (norm(u) * norm(v))).acos()
            };
            assert!((norm(l.rocker_wheel) - g.l1).abs() < 1e-12);
            assert!((norm(l.bogie_pivot) - g.lb).abs() < 1e-12);
            assert!((norm(l.bogie_front) - g.l2).abs() < 1e-12);
            assert!((norm(l.bogie_rear) - g.l2).abs() < 1e-12);
            assert!((between(l.rocker_wheel, l.bogie_pivot) - g.gamma).abs() < 1e-9);
            assert!((between(l.bogie_front, l.bogie_rear) - g.beta).abs() < 1e-9);
            assert!(l.rocker_wheel[1] < 0.0 && l.bogie_pivot[1] < 0.0);
            assert_eq!(l.sigma, if rear { -1.0 } else { 1.0 });
            assert_eq!(l.rocker_wheel[0] > 0.0, !rear, "rocker wheel side");
            assert!(l.bogie_front[0] > 0.0 && l.bogie_rear[0] < 0.0);
        }
    }
}

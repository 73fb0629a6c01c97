//! Bekker / Wong–Reece rigid-wheel terramechanics contact model.
//!
//! A rigid wheel of radius `r` and width `b` sinks `z` into a deformable soil
//! (parameters [`contact::Soil`]). The soil pushes on the contact arc between
//! the exit angle `−θr` (behind bottom dead centre) and the entry angle `θf`
//! (in front), angles measured from the downward vertical through the axle,
//! positive towards the direction of travel.
//!
//! ```
//! use contact::{ContactInput, ContactModel, Support};
//! use contact_bekker::{BekkerWong, BekkerWongParams};
//!
//! // dry sand (Wong's table), a 0.25 m × 0.125 m wheel carrying 150 N at 30 % slip
//! let model = BekkerWong::new(BekkerWongParams::default())?;
//! let out = model.evaluate(&ContactInput {
//!     radius: 0.25,
//!     width: 0.125,
//!     omega: 0.4,  // rω = 0.1 m/s
//!     v_x: 0.07,   // s = (rω − v)/(rω) = 0.3
//!     v_y: 0.0,
//!     support: Support::Load(150.0),
//! })?;
//! approx::assert_relative_eq!(out.normal_force, 150.0, max_relative = 1e-6);
//! assert!(out.longitudinal_force > 0.0 && out.resistance_torque > 0.0);
//! assert!(out.sinkage > 0.0 && out.sinkage < 0.25);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Equations
//! * Bekker pressure–sinkage (Bekker 1969; Wong, *Theory of Ground
//!   Vehicles* §2.2; seed 003): `p = (kc/b + kphi)·z^n`.
//! * Contact angles: `θf = acos(1 − z/r)`, `θr = rear_angle_ratio·θf`.
//! * Angle of maximum stress (Wong & Reece 1967): `θm = (a0 + a1·s)·θf`, with
//!   `s` the seed-000 (drive-positive) slip ratio
//!   [`contact::slip_ratio_drive_positive`]. Wong–Reece fitted `a1` to driven
//!   wheels only, so for braking (`s < 0`) the slip in `θm` is taken as 0
//!   (`θm = a0·θf`); the factor `a0 + a1·s` is clamped to [0, 1].
//! * Normal stress (Wong & Reece 1967): front region `θm ≤ θ ≤ θf` is the
//!   Bekker pressure at the local sinkage `r(cos θ − cos θf)`,
//!   `σ1 = k·rⁿ(cos θ − cos θf)ⁿ`, `k = kc/b + kphi`; rear region
//!   `−θr ≤ θ ≤ θm` by the equivalent-angle mapping
//!   `σ2 = k·rⁿ(cos θe − cos θf)ⁿ`, `θe = θf − (θ + θr)/(θm + θr)·(θf − θm)`,
//!   so that `σ2(−θr) = 0` and `σ2(θm) = σ1(θm)`.
//! * Shear stress (Mohr–Coulomb strength with the Janosi–Hanamoto 1961
//!   deformation law): `τ = sgn(j)·(c + σ tan φ)(1 − e^(−|j|/K))`.
//! * Shear displacement, from integrating the tangential slip velocity
//!   `rω − v cos θ` over the contact time `dθ/ω` (Wong & Reece 1967):
//!   `j(θ) = r[(θf − θ) − ρ(sin θf − sin θ)]` with the travel ratio
//!   `ρ = v/(rω)`. For a driven wheel `ρ = 1 − s`, which is the formula of
//!   TERRAMECHANICS-DATA.md; for a braked wheel the seed-000 slip is
//!   `s = (rω − v)/v`, so `ρ = 1/(1 + s)` (floored denominator: a locked
//!   wheel has `j → ∞`, fully developed negative shear). `j < 0` (braking)
//!   gives a negative shear stress through `sgn(j)`.
//! * Forces on the wheel (Wong & Reece 1967):
//!   `W = r·b∫(σ cos θ + τ sin θ)dθ` (normal force),
//!   `DP = r·b∫(τ cos θ − σ sin θ)dθ` (drawbar pull, `longitudinal_force`),
//!   `T = r²·b∫τ dθ` (resistance torque), integrals over `[−θr, θf]`.
//! * Lateral force (Ishigami, Miwa, Nagatani & Yoshida 2007, J. Field
//!   Robotics 24(3), the side-shear part of their model; their bulldozing
//!   term on the wheel's side face is **not** included): lateral shear
//!   displacement `jy(θ) = r(1 − s)(θf − θ)·tan β` for a driven wheel with
//!   slip angle `β`, `τy = (c + σ tan φ)(1 − e^(−jy/Ky))`,
//!   `Fy = −sgn(v_y)·r·b∫τy dθ`, opposing the lateral velocity. Since
//!   `(1 − s)·tan β = (v_x/(rω))·(v_y/v_x) = v_y/(rω)`, it is evaluated as
//!   `jy = r(θf − θ)·|v_y|/|rω|` — the lateral velocity times the contact
//!   time `(θf − θ)/ω` — which is Ishigami's form when driving and also
//!   covers braking and a wheel spinning while sliding sideways (`v_x = 0`);
//!   `|rω|` is floored at [`contact::SLIP_VELOCITY_FLOOR`] so a locked wheel
//!   has fully developed lateral shear and standstill stays finite. `Ky`
//!   defaults to the soil's `K`. As in Ishigami's model, the longitudinal and lateral
//!   shear stresses are each limited by Mohr–Coulomb separately (not their
//!   vector sum).
//!
//! * Slip-sinkage (optional, off by default): the sinkage exponent of the
//!   pressure law grows with slip, `n = n0 + n1·|s|`, with `n0` the soil's
//!   `n` and `n1` = [`BekkerWongParams::slip_sinkage_n1`] (Ding, Gao, Deng &
//!   Tao 2010, "Wheel slip-sinkage and its prediction model of lunar rover",
//!   J. Cent. South Univ. Technol. 17: 129–135, who measured sinkages at
//!   s = 0.6 of 3–7 times the static sinkage and model it by a change of
//!   the exponent with slip; the linear form n0 + n1·s is the one attributed
//!   to Ding et al. 2011, J. Terramechanics 48: 27–45, whose text beyond the
//!   abstract was not reachable here).
//!   The exponent replaces `n` in `σ1`, `σ2` (and in the closed-form first
//!   guess of the sinkage search); `kc`, `kphi` keep their SI values (our
//!   reading: the sources reachable here, the abstracts, say only that the
//!   exponent changes with slip), so with `z` in metres (`z < 1 m`) a larger
//!   exponent means a lower pressure at the same sinkage and the wheel sinks
//!   deeper. The
//!   standard Wong–Reece model has no slip-sinkage: its sinkage changes with
//!   slip only through `θm` and the shear stresses. `|s|` is the seed-000
//!   slip of the evaluated direction of travel (braking slips count as their
//!   magnitude). `n1 = 0` takes `n` untouched: the results equal the model
//!   without the option (test `zero_slip_sinkage_matches_the_pre_option_model`,
//!   to 3e-5 since the quadrature changed in issue 10).
//!
//! # External validation
//! `tests/test_wheel_validation.py` compares the model, through the wheel_rig
//! FMU, with the measured drawbar pull, torque and sinkage of a smooth wheel
//! (Ding et al. 2011; points and their provenance in
//! `data/ding2011_smooth_wheel.csv`) on a stand-in soil, asserting the
//! misses as they are: the standard model has neither the measured
//! drawbar-pull saturation nor the measured slip-sinkage; the README's
//! validation section carries the numbers.
//!
//! # Supports
//! * [`Support::Penetration`]: the sinkage is the penetration depth (clamped
//!   at the radius — the model is not valid past the axle); the normal force
//!   is the stress integral plus `damping·rate` (N·s/m), which damps the stiff
//!   soil spring in vehicle dynamics. If that sum is ≤ 0 (the wheel leaves
//!   the soil faster than the damping allows) the output is zero force.
//! * [`Support::Load`]: the sinkage that carries the load is found by Brent's
//!   method on `z ∈ (0, r]` (the vertical force balance `W(z) = load` is
//!   bracketed by `W(0) = 0` and `W(r)`; a narrower first bracket around
//!   1.25× Bekker's closed-form sinkage saves a few iterations) — now the
//!   fall-back of a secant search on `ln z` (typically 3 stress integrals,
//!   the last root's resultants interpolated to ≤ 1e-8·W, see
//!   `equilibrium_sinkage`); if even `z = r` does not carry it,
//!   [`ContactError::NoEquilibrium`].
//!
//! # Direction of travel
//! The steady-state Wong–Reece distribution presumes a wheel advancing into
//! undisturbed soil: the soil is compacted at the leading edge. Which edge
//! leads is decided by the heading speed `u = v_x + κ·r·ω`
//! ([`LEADING_EDGE_SPIN_WEIGHT`] κ = 0.05): a wheel that spins forward while
//! it barely moves keeps the front edge of its rut leading (so a rover
//! stalled on a slope keeps its compaction resistance, and stalls where
//! seed 004 EXP-1 says), but once it slides backwards faster than 5 % of its
//! circumferential speed, or rolls backwards, the rear edge leads. For
//! `u < 0` the model is evaluated for the mirrored motion (`−ω`, `−v_x`) and
//! `longitudinal_force` and `resistance_torque` change sign; `entry_angle` is
//! then the angle at the leading (physically rear) edge. Across
//! `|u| <` [`TRAVEL_BLEND_VELOCITY`] the two evaluations are blended
//! linearly, so the resistance turns round smoothly and cancels for a wheel
//! at rest. (A real rut keeps a memory of the travel direction that this
//! memory-less law approximates; before this rule a wheel spinning forward
//! while sliding back was pushed further back by its own compaction
//! resistance, a runaway.)
//!
//! # Soil memory (Wong's repetitive loading)
//! [`ContactModel::evaluate_with_memory`] evaluates the wheel on ground that
//! remembers earlier loads ([`contact::SoilMemory`]: a rut). Wong (*Theory
//! of Ground Vehicles*, §2.4, and *Terramechanics and Off-Road Vehicles*,
//! 1989, ch. 2) describes the response of soil to repetitive normal loading
//! measured with plates: ground that has carried the sinkage `z_u` at the
//! pressure `p_u` unloads, and reloads, along a straight line
//! `p = p_u − k_u·(z_u − z)` with `k_u = k0 + A_u·z_u` (the soil's
//! `reload_k0`, `reload_au`), and follows the virgin Bekker curve again
//! beyond `z_u`. Applied here point by point over the leading half of the
//! contact arc:
//! * the memory of the ground at the front angle `θ` is
//!   `m(θ) = max(lead, under − r(1 − cos θ))` — the floor of an earlier rut
//!   (`lead` = the memory `ahead`, or `behind` when the rear edge leads) or
//!   the wheel's own imprint (`under`: the deepest sinkage under the lowest
//!   point);
//! * the normal stress at the local depth `d = r(cos θ − cos θv)`
//!   (`cos θv = 1 − z/r`, `z` the sinkage below the undeformed surface) is
//!   `k·dⁿ` where `d ≥ m` and `max(0, p_u − k_u(m − d))`, `p_u = k·mⁿ`,
//!   below it. `k_u` is floored at the secant `p_u/m` (ours): taken
//!   literally with `k0 = 0`, Wong's line would let lightly loaded ground
//!   (small `m`) rebound above the undeformed surface;
//! * the entry angle is the outermost front angle where that stress is
//!   positive — where the wheel meets the rebounded rut surface (bisection
//!   on `(0, θv]`) — and the Wong–Reece distribution is built on it as on
//!   virgin soil: `θm = (a0 + a1·s)·θe`, the rear stresses by the
//!   equivalent-angle mapping of the front ones, the shear displacement
//!   counted from `θe` (the shear history of earlier passes is not kept:
//!   our simplification).
//!
//! The same law serves both supports: under a penetration the stresses at
//! the given sinkage; under a load Brent's method on `W(z) = load` (the
//! log-secant of the virgin search needs `W > 0` everywhere, which a rut
//! denies below its rebounded surface). **Unloading is plastic**: a wheel
//! that lifts follows the reloading line of its own imprint, so over a
//! loading–unloading cycle the normal force does negative work on the wheel,
//! the hysteresis of Wong's law integrated over the contact (test
//! `loading_cycles_create_no_energy_and_dissipate_wongs_hysteresis`: within
//! 5e-6 of the closed form, later cycles on the reloading line give back
//! exactly what they took, the memoryless law gives everything back).
//! All-zero memory is the memoryless law bit for bit. The damping of the
//! penetration support still applies (it damps the vehicle dynamics).
//!
//! Leading edge with memory: the side that remembers the deeper rut is the
//! trailing one (`behind > ahead`: the front edge leads), blended with the
//! tuned rule over [`MEMORY_LEAD_BLEND_DEPTH`]; a uniform rut (the rig's
//! passes) leaves the decision to the tuned rule. In straight driving, the
//! wheel's own rut behind it, both agree at every slip (test
//! `memory_and_tuned_rule_agree_on_the_leading_edge_in_straight_driving`);
//! they differ for a wheel spinning forward while creeping back by less than
//! 5 % of `r·ω` once its rut lies ahead of it: the memory says the rear edge
//! compacts fresh soil, and wins. So the tuned rule is not dropped: it
//! still decides wherever the memory does not tell.
//!
//! Parameter values: `models/soils.toml` (`k0 = 0`, `A_u` = 503 000 kN/m⁴
//! for sandy, 109 000 kN/m⁴ for clayey soils, Wong's values quoted from his
//! table by soil type — assumed per soil, and not checked against the page,
//! which no tool here could reach).
//!
//! # Quadrature and its convergence study
//! The integrand has a kink at `θm` (the stress peak) and, for `n ≠ 1`, an
//! algebraic edge singularity `σ ∝ (θf − θ)ⁿ` at the entry and
//! `σ ∝ (θ + θr)ⁿ` at the exit, which limits plain Gauss–Legendre to
//! algebraic convergence `N^(−2(1+n))` (the rule used before issue 10,
//! 12 points per region). Each region is now integrated in a graded
//! variable that clusters the nodes at its stress edge (a polynomial
//! change of variable, Davis & Rabinowitz, *Methods of Numerical
//! Integration*, §2.12): `θ = θf − (θf − θm)u²` in front,
//! `θ = −θr + (θm + θr)u²` behind, `N`-point Gauss–Legendre on `u ∈ [0, 1]`
//! (`quadrature_order = N`). The edge term becomes `u^(2n+1)`, smooth
//! enough for `N^(−4(1+n))`, and the shear terms stay polynomial in `u`.
//! The rear law maps `θ` to its equivalent angle
//! `θe = θf − (θ + θr)/(θm + θr)·(θf − θm)`, which for the same `u` is the
//! front node's angle, so one normal stress serves both regions: `N` stress
//! and `2N` shear evaluations. A braked wheel sunk past `acos(1/ρ)` has a
//! shear displacement that changes sign inside the arc (a jump of `τ''` in
//! a layer of width `K/|j′|`); the region holding the sign change is split
//! there (Newton–bisection root) and its other part integrated by plain
//! Gauss–Legendre. The elementary functions are series evaluations
//! (module `fastmath`), written without float–integer conversions so that
//! loops of them vectorise on the baseline x86-64 (SSE2); the stress kernel
//! runs over one block of the default order's six node pairs (front and
//! rear node of the same `u`: 12 lanes), each series evaluated coefficient
//! by coefficient across the lanes, with one partial sum per lane, so no
//! loop carries a dependency between nodes and the lanes' multiply–add
//! chains interleave; on a processor with AVX2 the same code compiled for
//! AVX2 runs (bit-identical results). With `N = 6` one evaluation under a
//! given penetration is ≈ 1 800 instructions with AVX2, ≈ 2 550 without
//! (valgrind, the MER-class wheel of the `eval_cost` example; 4 650 with
//! the former 16-node batches and `N = 8`).
//!
//! Convergence (`cargo run --release -p contact-bekker --example
//! convergence_study`): wheel r = 0.25 m, b = 0.125 m, sinkage 0.02 m
//! (θf = 0.403 rad), slip 0.3, slip angle 0. Relative change of each force
//! when going from N to 2N (largest of |ΔW|/W, |ΔDP|/W, |ΔT|/(rW)); the
//! old Gauss–Legendre figures at N = 12 are in the last row:
//!
//! | N | sandy loam LLL 22 % (n 0.2) | heavy clay WES 40 % (n 0.11) | lean clay WES 32 % (n 0.15) | dry sand (n 1.1) | LETE sand (n 0.79) | lunar nominal (n 1.0) | sandy loam LLL 15 % (n 0.7) | heavy clay WES 25 % (n 0.13) |
//! |---|---|---|---|---|---|---|---|---|
//! | 4 | 1.3e-4 | 1.5e-4 | 1.5e-4 | 1.6e-5 | 3.1e-5 | 5.9e-6 | 3.9e-5 | 1.5e-4 |
//! | **6** | 2.1e-5 | 2.5e-5 | 2.5e-5 | 1.9e-7 | 1.1e-6 | 6.5e-9 | 1.6e-6 | 2.4e-5 |
//! | 8 | 5.7e-6 | 7.6e-6 | 7.2e-6 | 1.9e-8 | 1.5e-7 | 4.5e-12 | 2.5e-7 | 7.1e-6 |
//! | 12 | 8.9e-7 | 1.4e-6 | 1.2e-6 | 6.8e-10 | 9.2e-9 | 7.2e-16 | 1.7e-8 | 1.2e-6 |
//! | 16 | 2.3e-7 | 3.9e-7 | 3.4e-7 | 6.5e-11 | 1.2e-9 | 4.3e-16 | 2.6e-9 | 3.5e-7 |
//! | 24 | 3.5e-8 | 6.8e-8 | 5.4e-8 | 2.3e-12 | 7.2e-11 | 2.9e-16 | 1.7e-10 | 5.9e-8 |
//! | 32 | 9.0e-9 | 1.9e-8 | 1.5e-8 | 2.1e-13 | 9.5e-12 | 7.2e-16 | 2.5e-11 | 1.6e-8 |
//! | old Gauss–Legendre, 12 | — | — | — | 1.4e-6 | 1.1e-5 | 5.8e-16 | 2.1e-5 | 1.7e-4 |
//!
//! The default `N = 6` (since issue 10; it was 8) keeps every library soil
//! (the low-`n` clays included) within 1e-4 of an independent fine
//! reference (tanh-sinh; test
//! `fine_reference::default_quadrature_is_within_1e_4_of_a_fine_reference`:
//! 16 soils, slips −0.5…0.8, sinkages 2–20 % of r, two wheel sizes, side
//! slip). The worst case of that grid against the reference, by `N`:
//!
//! | N | 4 | 5 | **6** | 7 | 8 |
//! |---|---|---|---|---|---|
//! | driving and free rolling (s ≥ 0) | 2.9e-4 | 7.4e-5 | 2.9e-5 | 1.5e-5 | 8.6e-6 |
//! | braking (s = −0.2, −0.5) | 8.7e-4 | 1.1e-4 | 3.8e-5 | 1.8e-5 | 1.0e-5 |
//!
//! (the worst cases are the WES heavy clays, n = 0.11–0.13, and the
//! braked wheel's split arc). `N = 5` misses 1e-4 when braking, so 6 is the
//! smallest order that meets the tolerance with a margin (2.6×);
//! `forces_converge_when_the_quadrature_order_doubles` checks N against 2N,
//! and `tests/test_bench_wong_reece.py` checks the wheel_rig FMU against
//! the independent numpy integration of `tools/bench/wong_reece_vs_numpy.py`.
//! Grading by `u³` or `u⁴` instead of `u²` was tried: better from N = 8 on,
//! worse at N ≤ 6 (1.1e-4 and 4.8e-4 at N = 6). Outside that grid (strong
//! braking with sinkage past half the radius) the error can exceed 1e-4;
//! raise `quadrature_order` there.
//!
//! # Cross-check against Bekker's closed form
//! `cargo run --release -p contact-bekker --example rc_ratio`: r = 0.25 m,
//! b = 0.125 m, default parameters. `ratio s=0` is the Wong–Reece motion
//! resistance `−DP` at zero slip over [`bekker_compaction_resistance`];
//! `ratio towed` the same at the braking slip where the torque vanishes
//! (a towed wheel, Bekker's case).
//!
//! | soil | load N | z WR mm | z0 Bekker mm | ratio s=0 | towed slip | ratio towed |
//! |---|---|---|---|---|---|---|
//! | dry sand | 50 | 11.77 | 9.50 | 1.127 | −0.024 | 1.405 |
//! | dry sand | 150 | 23.44 | 18.88 | 0.952 | −0.049 | 1.425 |
//! | dry sand | 400 | 43.17 | 34.85 | 0.691 | −0.093 | 1.462 |
//! | LETE sand | 150 | 2.81 | 2.22 | 1.293 | −0.006 | 1.414 |
//! | lunar nominal | 50 | 12.68 | 10.14 | 0.995 | −0.027 | 1.423 |
//! | lunar nominal | 400 | 49.69 | 40.55 | 0.143 | −0.110 | 1.493 |
//! | Toyoura sand | 150 | 26.49 | 21.20 | 0.736 | −0.056 | 1.448 |
//!
//! At zero slip the Janosi shear displacement `j ≈ r(θf³ − θ³)/6` is not zero,
//! so a driving shear offsets part of the resistance (more at large θf and
//! φ); the towed wheel is the like-for-like comparison and sits a stable
//! 1.4–1.5 above Bekker: the Wong–Reece wheel sinks ≈ 24 % deeper (stress
//! peak ahead of bottom dead centre, exact chord) and `Rc ∝ z^(n+1)`. With
//! `a0 = a1 = 0` and no shear strength the model reproduces Bekker's rut
//! integral `b∫p dz` exactly (test
//! `motion_resistance_equals_bekker_rut_work_when_stress_peaks_at_bottom`).
// Two `unsafe` blocks: the AVX2 builds of the stress integrals, behind the
// processor check (`BekkerWong::resultants`, and the partials' pass in
// module `partials`).
#![deny(unsafe_code)]

use contact::{
    ContactError, ContactInput, ContactModel, ContactOutput, Soil, SoilError, SoilMemory, Support,
};
use serde::{Deserialize, Serialize};

mod closed_form;
mod fastmath;
mod partials;

pub use closed_form::{
    bekker_compaction_resistance, bekker_plate_sinkage, bekker_pressure, bekker_static_sinkage,
};
use contact::quadrature::GaussLegendre;

/// Speed band (m/s) over which the forward and the mirrored evaluation are
/// blended when the wheel's heading speed changes sign (see the crate docs).
/// 5 mm/s is far below rover driving speeds and wide enough to keep the
/// vehicle dynamics smooth through standstill.
pub const TRAVEL_BLEND_VELOCITY: f64 = 0.005;

/// Weight κ of the circumferential speed in the heading speed `v_x + κ·r·ω`
/// that decides the leading edge (see the crate docs). Dimensionless.
pub const LEADING_EDGE_SPIN_WEIGHT: f64 = 0.05;

/// Depth band (m) over which a difference between the memory behind and
/// ahead of the wheel (`behind − ahead`) takes over the decision of the
/// leading edge from the tuned rule (crate docs, "Soil memory"). Assumed:
/// 0.5 mm is far below the rut depths of rover wheels on soft soil
/// (centimetres) and wide enough that a rut starting under a wheel turns the
/// decision over smoothly.
pub const MEMORY_LEAD_BLEND_DEPTH: f64 = 5.0e-4;

/// Smallest accepted `quadrature_order` (points per sub-interval).
pub const MIN_QUADRATURE_ORDER: usize = 2;
/// Largest accepted `quadrature_order` (points per sub-interval).
pub const MAX_QUADRATURE_ORDER: usize = 64;
/// Default `quadrature_order`: the smallest order within 1e-4 of the fine
/// reference on every library soil, by the convergence study in the crate
/// docs ("Quadrature and its convergence study").
pub const DEFAULT_QUADRATURE_ORDER: usize = 6;

/// Largest accepted slip-sinkage coefficient `n1`: with `|s| ≤ 1` the
/// exponent grows by at most 2, which keeps `n0 + n1` inside the range of
/// measured soils (Wong's table: n 0.11–1.6) plus the largest published
/// slip effect we know of (Ding et al. 2010: sinkage ×3–7 at s = 0.6).
pub const MAX_SLIP_SINKAGE_N1: f64 = 2.0;

/// Floor of `1 + s` for braking slip `s → −1` (locked wheel), so the travel
/// ratio `ρ = 1/(1 + s)` stays finite; `j` is then ~1e9·r, i.e. the shear is
/// fully developed, which is the locked-wheel limit.
const LOCKED_WHEEL_FLOOR: f64 = 1.0e-9;

/// The sinkage search (load given) stops interpolating once the product of
/// its last two secant steps in `x = ln z`, `|Δ₁|·|Δ₂|`, is below this
/// (dimensionless): the resultants at the secant root are then the linear
/// interpolation in `x` between the last two iterates, whose error is
/// `½|R''|·|Δ₁|·|Δ₂|` (the interpolation remainder, e.g. Dahlquist &
/// Björck, *Numerical Methods*, §4.2); with `W ∝ e^((n+½)x)` (Bekker's
/// closed form) `|W''| = (n+½)²·W`, ≤ 17·W even for the largest exponent
/// the slip-sinkage option allows (3.6): about 1e-8·W, four orders of
/// magnitude below the 1e-4 of the quadrature (test
/// `load_given_resultants_equal_a_direct_evaluation_at_the_returned_sinkage`).
/// It saves the one stress integral the secant would spend going from a
/// 1e-6-accurate sinkage to a 1e-12-accurate one.
const INTERPOLATION_STEPS: f64 = 1e-9;

/// The same stop on ground with memory: the interpolation remainder
/// `½|R''|·|Δ₁|·|Δ₂|` estimated from the iterates (see
/// `BekkerWong::secant_sinkage`), relative to `W`: a tenth of the virgin
/// bound's 1e-8·W, because the estimate is not a bound (test
/// `load_given_in_a_rut_equals_a_direct_evaluation_at_the_returned_sinkage`
/// asserts 1e-8 and found 1.0e-9 at this setting, 7.5e-9 at 1e-8).
const MEMORY_INTERPOLATION_REMAINDER: f64 = 1e-9;

/// A parameter outside its allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// A soil parameter is non-physical.
    #[error(transparent)]
    Soil(#[from] SoilError),
    /// A model or geometry parameter is out of range.
    #[error("parameter {name} = {value} is out of range: {rule}")]
    OutOfRange {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        rule: &'static str,
    },
}

impl ParamError {
    /// `Ok` when `value` is finite and `ok` holds, else [`ParamError::OutOfRange`].
    fn check(name: &'static str, value: f64, ok: bool, rule: &'static str) -> Result<(), Self> {
        if value.is_finite() && ok {
            Ok(())
        } else {
            Err(ParamError::OutOfRange { name, value, rule })
        }
    }
}

/// Configuration of the [`BekkerWong`] model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BekkerWongParams {
    /// The soil (Bekker, Mohr–Coulomb, Janosi–Hanamoto, Wong–Reece), SI.
    pub soil: Soil,
    /// Damping added to the normal force under [`Support::Penetration`],
    /// N·s/m (≥ 0): `Fn = W(z) + damping·rate`. It plays the role of the
    /// soil's energy loss in fast vertical motion; raise it if a vehicle
    /// bounces on the soil spring, set 0 for the quasi-static model.
    /// Ignored under [`Support::Load`].
    pub damping: f64,
    /// Gauss–Legendre points on each of the two sub-arcs
    /// ([`MIN_QUADRATURE_ORDER`]..=[`MAX_QUADRATURE_ORDER`]); cost is linear
    /// in it. See the convergence study in the crate docs.
    pub quadrature_order: usize,
    /// Lateral shear deformation modulus `Ky`, m (> 0); `None` uses the
    /// soil's longitudinal `K` (`soil.shear_modulus`).
    pub lateral_shear_modulus: Option<f64>,
    /// Slip-sinkage coefficient `n1` (dimensionless, 0 ..=
    /// [`MAX_SLIP_SINKAGE_N1`]): the sinkage exponent used in the stresses is
    /// `n = n0 + n1·|s|` with `n0` the soil's `n` (Ding et al. 2011, see the
    /// crate docs, "Slip-sinkage"). 0 (the default) is the standard
    /// Wong–Reece model, bit for bit.
    #[serde(default)]
    pub slip_sinkage_n1: f64,
}

impl BekkerWongParams {
    /// Dry sand (Land Locomotion Laboratory) from Wong's terrain-value table
    /// (*Theory of Ground Vehicles*): n = 1.1, kc = 0.99 kN/m^(n+1),
    /// kphi = 1528.43 kN/m^(n+2), c = 1.04 kPa, φ = 28°, with the soil
    /// library's K = 0.025 m (loose sand) and Wong–Reece a0 = 0.40,
    /// a1 = 0.15, no rear angle. The same values as `soil::by_key("dry_sand")`
    /// (checked by a test).
    pub const DRY_SAND: Soil = Soil {
        n: 1.1,
        kc: 990.0,
        kphi: 1_528_430.0,
        cohesion: 1_040.0,
        friction_angle: 28.0 * std::f64::consts::PI / 180.0,
        shear_modulus: 0.025,
        a0: 0.40,
        a1: 0.15,
        rear_angle_ratio: 0.0,
        reload_k0: 0.0,
        reload_au: 5.03e8,
    };

    /// Parameters with this soil and the defaults for everything else.
    pub fn with_soil(soil: Soil) -> Self {
        BekkerWongParams {
            soil,
            ..Self::default()
        }
    }

    /// Checks every parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.soil.validate()?;
        ParamError::check("damping", self.damping, self.damping >= 0.0, ">= 0 N*s/m")?;
        let order = self.quadrature_order;
        if !(MIN_QUADRATURE_ORDER..=MAX_QUADRATURE_ORDER).contains(&order) {
            return Err(ParamError::OutOfRange {
                name: "quadrature_order",
                value: order as f64,
                rule: "2 <= quadrature_order <= 64",
            });
        }
        if let Some(ky) = self.lateral_shear_modulus {
            ParamError::check("lateral_shear_modulus", ky, ky > 0.0, "> 0 m")?;
        }
        let n1 = self.slip_sinkage_n1;
        ParamError::check(
            "slip_sinkage_n1",
            n1,
            (0.0..=MAX_SLIP_SINKAGE_N1).contains(&n1),
            "0 <= n1 <= 2 (dimensionless)",
        )?;
        Ok(())
    }
}

impl Default for BekkerWongParams {
    /// [`Self::DRY_SAND`], damping 200 N·s/m (about 10–20 % of critical for a
    /// 10–20 kg wheel load on the ~1e4–1e5 N/m sinkage stiffness of sand),
    /// [`DEFAULT_QUADRATURE_ORDER`], lateral `Ky = K`, no slip-sinkage
    /// (`n1 = 0`).
    fn default() -> Self {
        BekkerWongParams {
            soil: Self::DRY_SAND,
            damping: 200.0,
            quadrature_order: DEFAULT_QUADRATURE_ORDER,
            lateral_shear_modulus: None,
            slip_sinkage_n1: 0.0,
        }
    }
}

/// The stress resultants of one contact arc.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Resultants {
    /// Normal force, N.
    normal: f64,
    /// Drawbar pull, N.
    drawbar: f64,
    /// Resistance torque, N·m.
    torque: f64,
    /// Lateral force magnitude (before the sign of `v_y`), N.
    lateral: f64,
    /// Entry angle, rad.
    theta_f: f64,
    /// Exit angle, rad.
    theta_r: f64,
}

/// Kinematic state of the wheel that the stresses depend on.
#[derive(Debug, Clone, Copy)]
struct Kinematics {
    /// Drive-positive slip ratio (for θm).
    slip: f64,
    /// Travel ratio `ρ = v/(rω)` (for the shear displacements).
    travel_ratio: f64,
    /// `|v_y|/|rω|` (floored `|rω|`): lateral shear displacement per radian
    /// of contact arc per unit radius (dimensionless).
    lateral_ratio: f64,
    /// Sinkage exponent of the stresses, `n0 + n1·|s|` (the soil's `n` when
    /// `n1 = 0`).
    exponent: f64,
    /// What the ground on the leading side remembers (`None`: virgin soil,
    /// the memoryless law).
    memory: Option<Lead>,
}

/// The soil memory seen from the leading edge of one directed evaluation.
#[derive(Debug, Clone, Copy)]
struct Lead {
    /// Rut floor of the ground the leading half of the arc runs into, m.
    floor: f64,
    /// Largest sinkage carried under the lowest point, m.
    under: f64,
}

/// Wong's repetitive-loading law on one contact arc (crate docs, "Soil
/// memory"): the normal stress at a node from its local depth.
#[derive(Debug, Clone, Copy)]
struct ArcMemory {
    r: f64,
    /// Wheel sinkage below the undeformed surface, m.
    z: f64,
    /// `cos θv = 1 − z/r`: where the wheel cuts the undeformed surface.
    cos_v: f64,
    floor: f64,
    under: f64,
    k: f64,
    n: f64,
    k0: f64,
    au: f64,
}

impl ArcMemory {
    /// Normal stress at local depth `d` (m below the undeformed surface) of
    /// a point whose remembered sinkage is `max(floor, under − (z − d))`:
    /// Bekker `k·dⁿ` beyond the memory, Wong's reloading line
    /// `p_u − k_u·(m − d)` below it, never negative. `k_u` is floored at the
    /// secant `p_u/m`, so that the rebounded surface never rises above the
    /// undeformed one (Wong's `k0 + A_u·m` does for small `m` when `k0` is 0).
    #[inline]
    fn sigma(&self, d: f64) -> f64 {
        if d <= 0.0 {
            return 0.0;
        }
        let m = self.floor.max(self.under - (self.z - d));
        if d >= m {
            self.k * d.powf(self.n)
        } else {
            let p_u = self.k * m.powf(self.n);
            let k_u = (self.k0 + self.au * m).max(p_u / m);
            (p_u - k_u * (m - d)).max(0.0)
        }
    }

    /// Normal stresses at the nodes given their cosines (front law; the rear
    /// law passes its equivalent angles'): [`Self::sigma`] lane by lane, with
    /// both powers (`dⁿ` and `mⁿ`) by the vectorised series of `fastmath`
    /// instead of the C library's scalar `powf`.
    #[inline(always)]
    fn sigmas<const L: usize>(&self, cos: &[f64; L]) -> [f64; L] {
        let d = cos.map(|c| self.r * (c - self.cos_v));
        let mut m = [0.0; L];
        for i in 0..L {
            m[i] = self.floor.max(self.under - (self.z - d[i]));
        }
        let (pd, pm) = if self.n == 1.0 {
            (d.map(|d| d.max(0.0)), m.map(|m| m.max(0.0)))
        } else {
            (fastmath::pow(&d, self.n), fastmath::pow(&m, self.n))
        };
        let mut sigma = [0.0; L];
        for i in 0..L {
            let virgin = self.k * pd[i];
            let p_u = self.k * pm[i];
            let k_u = (self.k0 + self.au * m[i]).max(p_u / m[i]);
            let reload = (p_u - k_u * (m[i] - d[i])).max(0.0);
            sigma[i] = if d[i] <= 0.0 {
                0.0
            } else if d[i] >= m[i] {
                virgin
            } else {
                reload
            };
        }
        sigma
    }

    /// Cosines of the front angles where the stress law has a kink: the
    /// local depth equal to the rut floor (virgin beyond, reloading below)
    /// and where the floor gives way to the imprint (`d = floor + z − under`).
    fn kinks(&self) -> [f64; 2] {
        [
            self.cos_v + self.floor / self.r,
            self.cos_v + (self.floor + self.z - self.under) / self.r,
        ]
    }

    /// Cosine of the entry angle: the outermost front angle in `(0, θv]`
    /// where the ground still pushes (the wheel meets the rebounded rut
    /// surface there): in closed form where the rut floor governs there,
    /// otherwise by bisection to 2⁻⁵⁰·θv; `None` when even the lowest
    /// point carries nothing (the wheel is above the rebounded surface).
    /// Assumes the loaded part of the front arc is connected (it is for a
    /// flat rut floor and for the wheel's own imprint with `n ≥ 1`; for
    /// `n < 1` a loaded ring outside an unloaded centre needs a rebound
    /// `Δ = under − z` larger than `(k/A_u)·m^(n−1)` at the centre, metres
    /// for the library clays).
    fn entry_cos(&self) -> Option<f64> {
        let theta_v = self.cos_v.acos();
        let at = |t: f64| self.sigma(self.r * (t.cos() - self.cos_v));
        if theta_v.is_nan() || theta_v <= 0.0 || at(0.0) <= 0.0 {
            return None;
        }
        let edge = theta_v * (1.0 - 1e-9);
        if at(edge) > 0.0 {
            return Some(self.cos_v);
        }
        // closed form where the rut floor governs the boundary (a wheel in
        // an earlier rut): the depth at which the floor's reloading line
        // reaches zero, `floor − p_u/k_u`
        let f = self.floor;
        if f > 0.0 {
            let p_f = self.k * f.powf(self.n);
            let d_e = f - (p_f / (self.k0 + self.au * f)).min(f);
            if d_e > 0.0 && d_e < self.z && self.under - (self.z - d_e) <= f {
                return Some(self.cos_v + d_e / self.r);
            }
        }
        let (mut lo, mut hi) = (0.0, edge);
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            if at(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(lo.cos())
    }
}

/// The Bekker / Wong–Reece rigid-wheel model (see the crate docs).
#[derive(Debug, Clone)]
pub struct BekkerWong {
    params: BekkerWongParams,
    /// The substituted rule on `u ∈ [0, 1]` (crate docs, "Quadrature"),
    /// nodes `u²` and weights `2u·w/2`, in blocks of [`PAIRS`] (the last
    /// block padded with zero weights).
    graded: Vec<Block>,
    /// Plain Gauss–Legendre nodes and weights on `[0, 1]` in blocks of
    /// [`PIECE`], for the pieces of a split arc that touch no stress edge.
    plain: Vec<WideBlock>,
    /// The graded rule in blocks of [`PIECE`], for the split arc's pieces
    /// at a stress edge.
    graded_wide: Vec<WideBlock>,
    tan_phi: f64,
    lateral_k: f64,
}

/// Everything one stress evaluation needs, fixed for one sinkage.
#[derive(Debug, Clone, Copy)]
struct Arc {
    r: f64,
    theta_f: f64,
    sin_f: f64,
    cos_f: f64,
    theta_m: f64,
    theta_r: f64,
    /// `k = kc/b + kphi`.
    k: f64,
    n: f64,
    cohesion: f64,
    tan_phi: f64,
    kx: f64,
    ky: f64,
    rho: f64,
    lateral_ratio: f64,
    /// Wong's reloading law on this arc (`None`: virgin soil).
    memory: Option<ArcMemory>,
}

/// Node pairs (front node, rear node) per block of the no-split kernel: the
/// default order fills one block, so one evaluation is one pass over 12
/// lanes (6 SSE2 vectors of independent multiply–add chains).
const PAIRS: usize = DEFAULT_QUADRATURE_ORDER;
/// Nodes per block of the no-split kernel.
const NODES: usize = 2 * PAIRS;
/// Nodes per block of a split arc's pieces.
const PIECE: usize = DEFAULT_QUADRATURE_ORDER;

/// Nodes `s` and weights `w` of [`PAIRS`] node pairs on `[0, 1]`.
#[derive(Debug, Clone, Copy)]
struct Block {
    s: [f64; PAIRS],
    w: [f64; PAIRS],
}

/// Nodes `s` and weights `w` of [`PIECE`] nodes on `[0, 1]`.
#[derive(Debug, Clone, Copy)]
struct WideBlock {
    s: [f64; PIECE],
    w: [f64; PIECE],
}

/// Splits a rule on `[0, 1]` into blocks of `L` nodes, the last one padded
/// with weight-0 nodes at `s = ½` (finite stresses, no contribution).
fn blocks<const L: usize>(rule: &[(f64, f64)]) -> Vec<([f64; L], [f64; L])> {
    rule.chunks(L)
        .map(|c| {
            let (mut s, mut w) = ([0.5; L], [0.0; L]);
            for (i, &(si, wi)) in c.iter().enumerate() {
                (s[i], w[i]) = (si, wi);
            }
            (s, w)
        })
        .collect()
}

/// The graded no-split nodes and weights of one block (crate docs,
/// "Quadrature"): `θ = top − front·u²`, weight `front·2u·w` in front,
/// `θ = rear·u² − bottom`, weight `rear·2u·w` behind (`top = θf`, `front =
/// θf − θm`, `rear = θm + θr`, `bottom = θr`; the partials pass the same
/// map their tangents, since it is linear in them).
#[inline(always)]
fn graded_nodes(
    top: f64,
    front: f64,
    rear: f64,
    bottom: f64,
    blk: &Block,
) -> ([f64; NODES], [f64; NODES]) {
    let (mut theta, mut w) = ([0.0; NODES], [0.0; NODES]);
    for i in 0..PAIRS {
        theta[i] = top - front * blk.s[i];
        w[i] = front * blk.w[i];
        theta[PAIRS + i] = rear * blk.s[i] - bottom;
        w[PAIRS + i] = rear * blk.w[i];
    }
    (theta, w)
}

/// Six per-lane running sums (∫σcos, ∫σsin, ∫τcos, ∫τsin, ∫τ, ∫τy): one
/// partial sum per node position of a block, so the loops carry no
/// dependency between lanes and vectorise; added up once at the end.
type Sums = [[f64; NODES]; 6];

impl Arc {
    /// Normal stresses `k·(r(cos θ − cos θf))ⁿ` at the local depths given
    /// the cosines (the front law; the rear law passes its equivalent
    /// angles').
    #[inline(always)]
    fn sigmas<const L: usize>(&self, cos: &[f64; L]) -> [f64; L] {
        if let Some(memory) = &self.memory {
            return memory.sigmas(cos);
        }
        let depth = cos.map(|c| self.r * (c - self.cos_f));
        if self.n == 1.0 {
            depth.map(|d| self.k * d.max(0.0))
        } else {
            fastmath::pow(&depth, self.n).map(|p| self.k * p)
        }
    }

    /// Adds the weighted stresses at the nodes `theta` (sines, cosines,
    /// normal stresses, weights alongside) to the first `L` lanes of the six
    /// integrals; `LATERAL` selects the side-shear term.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn add<const L: usize, const LATERAL: bool>(
        &self,
        sums: &mut Sums,
        theta: &[f64; L],
        sin: &[f64; L],
        cos: &[f64; L],
        sigma: &[f64; L],
        w: &[f64; L],
    ) {
        let (inv_kx, inv_ky) = (1.0 / self.kx, 1.0 / self.ky);
        let jy_rate = self.r * self.lateral_ratio * inv_ky;
        let arc = theta.map(|t| self.theta_f - t);
        let mut j = [0.0; L];
        let mut shear_arg = [0.0; L];
        let mut side_arg = [0.0; L];
        for i in 0..L {
            j[i] = self.r * (arc[i] - self.rho * (self.sin_f - sin[i]));
            shear_arg[i] = -j[i].abs() * inv_kx;
            side_arg[i] = -arc[i] * jy_rate;
        }
        let shear = fastmath::exp(&shear_arg);
        let side = if LATERAL {
            fastmath::exp(&side_arg)
        } else {
            [1.0; L]
        };
        for i in 0..L {
            let strength = self.cohesion + sigma[i] * self.tan_phi;
            let tau = (strength * (1.0 - shear[i])).copysign(j[i]);
            let ws = w[i] * sigma[i];
            let wt = w[i] * tau;
            sums[0][i] += ws * cos[i];
            sums[1][i] += ws * sin[i];
            sums[2][i] += wt * cos[i];
            sums[3][i] += wt * sin[i];
            sums[4][i] += wt;
            if LATERAL {
                sums[5][i] += w[i] * strength * (1.0 - side[i]);
            }
        }
    }

    /// The no-split arc: `θ = θf − (θf − θm)u²` in front,
    /// `θ = −θr + (θm + θr)u²` behind; the same `u` gives the rear node's
    /// equivalent angle equal to the front node's angle, so one σ serves
    /// both.
    #[inline(always)]
    fn graded<const LATERAL: bool>(&self, rule: &[Block], sums: &mut Sums) {
        let front = self.theta_f - self.theta_m;
        let rear = self.theta_m + self.theta_r;
        for blk in rule {
            let (theta, w) = graded_nodes(self.theta_f, front, rear, self.theta_r, blk);
            let (sin, cos) = fastmath::sin_cos(&theta);
            let mut cos_front = [0.0; PAIRS];
            cos_front.copy_from_slice(&cos[..PAIRS]);
            let half = self.sigmas(&cos_front);
            let mut sigma = [0.0; NODES];
            sigma[..PAIRS].copy_from_slice(&half);
            sigma[PAIRS..].copy_from_slice(&half);
            self.add::<NODES, LATERAL>(sums, &theta, &sin, &cos, &sigma, &w);
        }
    }

    /// One piece `[lo, hi]` of a split arc by `rule` (graded towards `lo`
    /// or `hi` by the caller's choice of rule and direction); `rear` takes
    /// the rear law's normal stress at the equivalent angles.
    #[inline(always)]
    fn piece(
        &self,
        rule: &[WideBlock],
        lo: f64,
        hi: f64,
        from_hi: bool,
        rear: bool,
        sums: &mut Sums,
    ) {
        let len = hi - lo;
        if len <= 0.0 {
            return;
        }
        let span = self.theta_m + self.theta_r;
        for blk in rule {
            let (mut theta, mut w) = ([0.0; PIECE], [0.0; PIECE]);
            for i in 0..PIECE {
                theta[i] = if from_hi {
                    hi - len * blk.s[i]
                } else {
                    lo + len * blk.s[i]
                };
                w[i] = len * blk.w[i];
            }
            let (sin, cos) = fastmath::sin_cos(&theta);
            let sigma = if rear {
                let theta_e = theta.map(|t| {
                    self.theta_f - (t + self.theta_r) / span * (self.theta_f - self.theta_m)
                });
                self.sigmas(&fastmath::sin_cos(&theta_e).1)
            } else {
                self.sigmas(&cos)
            };
            if self.lateral_ratio > 0.0 {
                self.add::<PIECE, true>(sums, &theta, &sin, &cos, &sigma, &w);
            } else {
                self.add::<PIECE, false>(sums, &theta, &sin, &cos, &sigma, &w);
            }
        }
    }

    /// The shear sign change ([`Self::shear_sign_change`]) when it lies
    /// strictly inside one of the two regions (it splits that region).
    #[inline(always)]
    fn split(&self) -> Option<f64> {
        let (theta_f, theta_m, theta_r) = (self.theta_f, self.theta_m, self.theta_r);
        self.shear_sign_change()
            .filter(|t| (-theta_r < *t && *t < theta_m) || (theta_m < *t && *t < theta_f))
    }

    /// The angle in `(−θr, θf)` where the shear displacement `j` changes
    /// sign, if any. Only a braked wheel (`ρ > 1`) sunk past
    /// `θc = acos(1/ρ)` has one: `j(θf) = 0` and `j′ = r(ρ cos θ − 1)`, so `j`
    /// falls from `θc` to `θf` (positive just behind the entry) and rises on
    /// `(−θc, θc)`; the root is on that rising branch. There `τ` has a jump
    /// in its second derivative (`1 − e^(−|j|/K)` with the sign of `j`)
    /// inside a layer of width `K/|j′|`, which the quadrature must not
    /// straddle. Bisection safeguarded Newton to 1e-12 rad.
    fn shear_sign_change(&self) -> Option<f64> {
        if self.rho <= 1.0 {
            return None;
        }
        let theta_c = (1.0 / self.rho).acos();
        if self.theta_f <= theta_c {
            return None;
        }
        let g = |t: f64| (self.theta_f - t) - self.rho * (self.sin_f - t.sin());
        let mut lo = (-theta_c).max(-self.theta_r);
        let mut hi = theta_c;
        if g(lo) >= 0.0 {
            return None;
        }
        let mut t = 0.5 * (lo + hi);
        for _ in 0..60 {
            let (s, c) = t.sin_cos();
            let gt = (self.theta_f - t) - self.rho * (self.sin_f - s);
            if gt < 0.0 {
                lo = t;
            } else {
                hi = t;
            }
            let slope = self.rho * c - 1.0;
            let newton = t - gt / slope;
            let next = if slope > 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if (next - t).abs() <= 1e-12 || hi - lo <= 1e-12 {
                return Some(next);
            }
            t = next;
        }
        Some(0.5 * (lo + hi))
    }
}

impl BekkerWong {
    /// Builds the model; refuses non-physical parameters.
    pub fn new(params: BekkerWongParams) -> Result<Self, ParamError> {
        params.validate()?;
        let rule = GaussLegendre::new(params.quadrature_order);
        let unit = rule
            .nodes
            .iter()
            .zip(&rule.weights)
            .map(|(x, w)| (0.5 * (x + 1.0), 0.5 * w));
        let graded: Vec<(f64, f64)> = unit.clone().map(|(u, w)| (u * u, 2.0 * u * w)).collect();
        let plain: Vec<(f64, f64)> = unit.collect();
        Ok(BekkerWong {
            graded: blocks::<PAIRS>(&graded)
                .into_iter()
                .map(|(s, w)| Block { s, w })
                .collect(),
            graded_wide: blocks::<PIECE>(&graded)
                .into_iter()
                .map(|(s, w)| WideBlock { s, w })
                .collect(),
            plain: blocks::<PIECE>(&plain)
                .into_iter()
                .map(|(s, w)| WideBlock { s, w })
                .collect(),
            tan_phi: params.soil.friction_angle.tan(),
            lateral_k: params
                .lateral_shear_modulus
                .unwrap_or(params.soil.shear_modulus),
            params,
        })
    }

    /// The parameters it was built with.
    pub fn params(&self) -> &BekkerWongParams {
        &self.params
    }

    /// Stress resultants at sinkage `z` (0 < z ≤ r), by the graded rule of
    /// the crate docs ("Quadrature"). On an x86-64 processor with AVX2 the
    /// same code compiled for AVX2 runs (four lanes per register instead of
    /// SSE2's two, three-operand instructions): the same IEEE operations in
    /// the same order (Rust never contracts a multiply and an add into an
    /// FMA), so the results are bit for bit those of the baseline build.
    /// The virgin and the remembered ground are two compiled kernels (so
    /// that the memory's pieces do not weigh on the virgin kernel's register
    /// use).
    fn resultants(&self, z: f64, r: f64, b: f64, k: f64, kin: Kinematics) -> Resultants {
        let memory = kin.memory.is_some();
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: both functions only need AVX2, which the processor
            // has (checked just above).
            #[allow(unsafe_code)]
            return unsafe {
                if memory {
                    self.resultants_memory_avx2(z, r, b, k, kin)
                } else {
                    self.resultants_avx2(z, r, b, k, kin)
                }
            };
        }
        if memory {
            self.resultants_portable::<true>(z, r, b, k, kin)
        } else {
            self.resultants_portable::<false>(z, r, b, k, kin)
        }
    }

    /// [`Self::resultants_portable`] on virgin ground compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn resultants_avx2(&self, z: f64, r: f64, b: f64, k: f64, kin: Kinematics) -> Resultants {
        self.resultants_portable::<false>(z, r, b, k, kin)
    }

    /// [`Self::resultants_portable`] on remembered ground compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn resultants_memory_avx2(
        &self,
        z: f64,
        r: f64,
        b: f64,
        k: f64,
        kin: Kinematics,
    ) -> Resultants {
        self.resultants_portable::<true>(z, r, b, k, kin)
    }

    /// The stress resultants (see [`Self::resultants`]); `MEMORY` false
    /// ignores `kin.memory` (the caller's dispatch passes true whenever it
    /// is set).
    #[inline(always)]
    fn resultants_portable<const MEMORY: bool>(
        &self,
        z: f64,
        r: f64,
        b: f64,
        k: f64,
        kin: Kinematics,
    ) -> Resultants {
        let soil = &self.params.soil;
        let n = kin.exponent;
        let cos_v = (1.0 - z / r).clamp(-1.0, 1.0);
        // a leading side that remembers nothing deeper than the wheel now is
        // (virgin floor, own imprint not below the wheel: steady driving in
        // fresh soil) loads as virgin soil everywhere: the memoryless path
        let lead = if MEMORY {
            kin.memory.filter(|l| l.floor > 0.0 || l.under > z)
        } else {
            None
        };
        let (cos_f, memory) = match lead {
            None => (cos_v, None),
            Some(lead) => {
                let memory = ArcMemory {
                    r,
                    z,
                    cos_v,
                    floor: lead.floor,
                    under: lead.under,
                    k,
                    n,
                    k0: soil.reload_k0,
                    au: soil.reload_au,
                };
                match memory.entry_cos() {
                    Some(cos_e) => (cos_e, Some(memory)),
                    // above the rebounded surface: no contact
                    None => return Resultants::default(),
                }
            }
        };
        let arc = self.arc(r, k, cos_f, kin, memory);
        let (theta_f, theta_m, theta_r) = (arc.theta_f, arc.theta_m, arc.theta_r);
        let mut sums: Sums = [[0.0; NODES]; 6];
        let split = arc.split();
        match split {
            _ if MEMORY && arc.memory.is_some() => self.memory_pieces(&arc, split, &mut sums),
            None if arc.lateral_ratio > 0.0 => arc.graded::<true>(&self.graded, &mut sums),
            None => arc.graded::<false>(&self.graded, &mut sums),
            Some(t0) => {
                // graded towards the stress edge, plain on the pieces that
                // end at the sign change and θm
                let (g, p) = (&self.graded_wide, &self.plain);
                if t0 < theta_m {
                    arc.piece(g, -theta_r, t0, false, true, &mut sums);
                    arc.piece(p, t0, theta_m, false, true, &mut sums);
                    arc.piece(g, theta_m, theta_f, true, false, &mut sums);
                } else {
                    arc.piece(g, -theta_r, theta_m, false, true, &mut sums);
                    arc.piece(p, theta_m, t0, false, false, &mut sums);
                    arc.piece(g, t0, theta_f, true, false, &mut sums);
                }
            }
        }
        let acc = sums.map(|lanes| lanes.iter().sum::<f64>());
        let rb = r * b;
        Resultants {
            normal: rb * (acc[0] + acc[3]),
            drawbar: rb * (acc[2] - acc[1]),
            torque: r * rb * acc[4],
            lateral: rb * acc[5],
            theta_f,
            theta_r,
        }
    }

    /// The arc with entry cosine `cos_f` (the undeformed surface's `cos θv`
    /// on virgin soil, the rebounded rut surface's with `memory`).
    #[inline(always)]
    fn arc(&self, r: f64, k: f64, cos_f: f64, kin: Kinematics, memory: Option<ArcMemory>) -> Arc {
        let soil = &self.params.soil;
        let theta_f = cos_f.acos();
        let theta_r = soil.rear_angle_ratio * theta_f;
        let factor = (soil.a0 + soil.a1 * kin.slip.max(0.0)).clamp(0.0, 1.0);
        Arc {
            r,
            theta_f,
            // sin θf = √(1 − cos²θf) = √((z/r)(2 − z/r)), no cancellation
            sin_f: ((1.0 - cos_f) * (1.0 + cos_f)).max(0.0).sqrt(),
            cos_f,
            theta_m: factor * theta_f,
            theta_r,
            k,
            n: kin.exponent,
            cohesion: soil.cohesion,
            tan_phi: self.tan_phi,
            kx: soil.shear_modulus,
            ky: self.lateral_k,
            rho: kin.travel_ratio,
            lateral_ratio: kin.lateral_ratio,
            memory,
        }
    }

    /// The arc on remembered ground, in pieces: Wong's law has kinks inside
    /// the front arc where the local depth crosses the rut floor (virgin
    /// beyond, reloading below) and where the floor gives way to the
    /// wheel's imprint ([`ArcMemory::kinks`]); the rear law has them at the
    /// equivalent angles. Each piece is integrated by the graded rule when
    /// it ends at a stress edge (`θf`, `−θr`), by plain Gauss–Legendre
    /// otherwise; the shear sign change `t0` splits as in the virgin arc.
    #[inline(always)]
    fn memory_pieces(&self, arc: &Arc, t0: Option<f64>, sums: &mut Sums) {
        let (theta_f, theta_m, theta_r) = (arc.theta_f, arc.theta_m, arc.theta_r);
        // the two ends, at most two kinks and the sign change: fixed arrays
        // (no allocation in the vehicles' hot path), unused slots at the end
        let (mut front, mut rear) = ([theta_f; 5], [theta_m; 5]);
        front[0] = theta_m;
        rear[0] = -theta_r;
        let (mut nf, mut nr) = (2, 2);
        if let Some(memory) = &arc.memory {
            for cos_k in memory.kinks() {
                let t = cos_k.clamp(-1.0, 1.0).acos();
                if theta_m < t && t < theta_f {
                    front[nf] = t;
                    nf += 1;
                    // the rear angle whose equivalent angle is t
                    rear[nr] = -theta_r + (theta_f - t) / (theta_f - theta_m) * (theta_m + theta_r);
                    nr += 1;
                }
            }
        }
        if let Some(t) = t0 {
            if t < theta_m {
                rear[nr] = t;
                nr += 1;
            } else {
                front[nf] = t;
                nf += 1;
            }
        }
        for (list, is_rear) in [(&mut rear[..nr], true), (&mut front[..nf], false)] {
            list.sort_unstable_by(f64::total_cmp);
            for w in list.windows(2) {
                let (lo, hi) = (w[0], w[1]);
                let (rule, from_hi) = if !is_rear && hi == theta_f {
                    (&self.graded_wide, true)
                } else if is_rear && lo == -theta_r {
                    (&self.graded_wide, false)
                } else {
                    (&self.plain, false)
                };
                arc.piece(rule, lo, hi, from_hi, is_rear, sums);
            }
        }
    }

    /// Sinkage carrying `load` (N) and the resultants there.
    ///
    /// `W(z)` is close to a power law `z^(n+½)` (Bekker's closed form), so
    /// the search runs on `x = ln z` for `F(x) = ln W − ln load`, nearly
    /// linear: a first step from 1.25× Bekker's closed-form sinkage with the
    /// power-law slope `n + ½`, then secant steps (superlinear, Brent 1973
    /// ch. 3 on the secant method) kept inside the bracket found so far
    /// (bisection otherwise); once the last two steps are small enough
    /// ([`INTERPOLATION_STEPS`]) the next secant root is returned with the
    /// resultants interpolated linearly between the last two iterates
    /// instead of integrated once more. Typically 3 stress integrals. Anything
    /// unusual (a non-positive `W`, no convergence in 16 steps) falls back to
    /// Brent's method on `z ∈ (0, r]` ([`Self::equilibrium_sinkage_brent`]).
    /// Stops when `|W − load| ≤ 1e-10·load` or at the interpolated root.
    fn equilibrium_sinkage(
        &self,
        load: f64,
        r: f64,
        b: f64,
        k: f64,
        kin: Kinematics,
    ) -> Result<(f64, Resultants), ContactError> {
        if let Some(found) = self.secant_sinkage(load, r, b, k, kin, false) {
            return found;
        }
        let z = self.equilibrium_sinkage_brent(load, r, b, k, kin)?;
        Ok((z, self.resultants(z, r, b, k, kin)))
    }

    /// The secant search on `ln z` of [`Self::equilibrium_sinkage`]. `memory`
    /// selects the stopping rule of the interpolated root: false, Bekker's
    /// power law bounds the remainder ([`INTERPOLATION_STEPS`]); true (ground
    /// with memory, where the reloading line changes the law), the remainder
    /// `½|R''|·|Δ₁|·|Δ₂|` is estimated from the last three iterates
    /// (`R''/R = F'' + F'²` for `F = ln R`, `F'` the secant slope, `F''`
    /// twice the second divided difference) and must be ≤
    /// [`MEMORY_INTERPOLATION_REMAINDER`]. `None` when it needs the caller's
    /// fall-back (a non-positive `W` at an iterate, no bracket, no
    /// convergence in 16 steps).
    fn secant_sinkage(
        &self,
        load: f64,
        r: f64,
        b: f64,
        k: f64,
        kin: Kinematics,
        memory: bool,
    ) -> Option<Result<(f64, Resultants), ContactError>> {
        let eval = |z: f64| self.resultants(z, r, b, k, kin);
        let ftol = 1e-10 * load;
        let n = kin.exponent;
        let z_bekker =
            (3.0 * load / ((3.0 - n) * b * k * (2.0 * r).sqrt())).powf(2.0 / (2.0 * n + 1.0));
        let z_guess = (1.25 * z_bekker).min(r);
        let x_max = r.ln();
        let target = load.ln();
        if z_guess.is_finite() && z_guess > 0.0 {
            let mut x0 = z_guess.ln();
            let mut res0 = eval(z_guess);
            if (res0.normal - load).abs() <= ftol {
                return Some(Ok((z_guess, res0)));
            }
            if res0.normal > 0.0 {
                let mut f0 = res0.normal.ln() - target;
                // bracket on x: F(lo) < 0 < F(hi)
                let (mut lo, mut hi) = (f64::NEG_INFINITY, x_max);
                if f0 < 0.0 {
                    lo = x0;
                } else {
                    hi = x0;
                }
                let mut x1 = (x0 - f0 / (n + 0.5)).min(x_max);
                // the iterate before x0, for the curvature estimate
                let mut before: Option<(f64, f64)> = None;
                for _ in 0..16 {
                    if !(x1 > lo && x1 <= hi) {
                        break;
                    }
                    let z1 = x1.exp().min(r);
                    let res1 = eval(z1);
                    if (res1.normal - load).abs() <= ftol {
                        return Some(Ok((z1, res1)));
                    }
                    if res1.normal <= 0.0 || res1.normal.is_nan() {
                        break;
                    }
                    let f1 = res1.normal.ln() - target;
                    if f1 < 0.0 {
                        if x1 >= x_max {
                            return Some(Err(self.no_equilibrium(load, r, res1.normal)));
                        }
                        lo = x1;
                    } else {
                        hi = x1;
                    }
                    let secant = x1 - f1 * (x1 - x0) / (f1 - f0);
                    let is_secant = secant.is_finite() && secant > lo && secant < hi;
                    let next = if is_secant {
                        secant
                    } else if lo.is_finite() {
                        0.5 * (lo + hi)
                    } else {
                        x1 - f1 / (n + 0.5)
                    };
                    if (next - x1).abs() <= 1e-13 {
                        return Some(Ok((z1, res1)));
                    }
                    let steps = (next - x1).abs() * (next - x0).abs();
                    let close = if !memory {
                        steps <= INTERPOLATION_STEPS
                    } else if let Some((xb, fb)) = before {
                        let slope = (f1 - f0) / (x1 - x0);
                        let curvature = 2.0 * (slope - (f0 - fb) / (x0 - xb)) / (x1 - xb);
                        0.5 * (curvature.abs() + slope * slope) * steps
                            <= MEMORY_INTERPOLATION_REMAINDER
                    } else {
                        false
                    };
                    if is_secant && close {
                        // the secant root's resultants by linear interpolation
                        // in ln z between the last two iterates
                        let t = (next - x1) / (x1 - x0);
                        let lerp = |a: f64, b: f64| b + (b - a) * t;
                        let z = next.exp().min(r);
                        // virgin: the exact entry angle; memory: the entry
                        // angle on the rebounded rut surface, interpolated
                        let (theta_f, theta_r) = if memory {
                            (
                                lerp(res0.theta_f, res1.theta_f),
                                lerp(res0.theta_r, res1.theta_r),
                            )
                        } else {
                            let theta_f = (1.0 - z / r).clamp(-1.0, 1.0).acos();
                            (theta_f, self.params.soil.rear_angle_ratio * theta_f)
                        };
                        return Some(Ok((
                            z,
                            Resultants {
                                normal: lerp(res0.normal, res1.normal),
                                drawbar: lerp(res0.drawbar, res1.drawbar),
                                torque: lerp(res0.torque, res1.torque),
                                lateral: lerp(res0.lateral, res1.lateral),
                                theta_f,
                                theta_r,
                            },
                        )));
                    }
                    before = Some((x0, f0));
                    (x0, f0, x1, res0) = (x1, f1, next.min(x_max), res1);
                }
            }
        }
        None
    }

    fn no_equilibrium(&self, load: f64, r: f64, carried: f64) -> ContactError {
        ContactError::NoEquilibrium {
            load,
            detail: format!(
                "even a sinkage equal to the wheel radius ({r} m) carries only {carried:.6e} N"
            ),
        }
    }

    /// Sinkage carrying `load` on ground with memory. `W(z)` still rises
    /// monotonically with `z` (at a fixed front angle the local depth grows
    /// with `z` and the remembered sinkage does not change), so the secant
    /// search on `ln z` of [`Self::equilibrium_sinkage`] runs first, its
    /// final interpolation bounded by the curvature estimated from the
    /// iterates (Bekker's power law, which bounds it on virgin soil, does not
    /// hold on the reloading line); `|W − load| ≤ 1e-10·load` otherwise, the
    /// tolerance of the fall-back. Where it cannot (an iterate below
    /// the rebounded rut surface, `W = 0`, where the logarithm does not
    /// apply), Brent's method on `W(z) = load` over `[0, r]`, first bracketed
    /// by the deepest remembered sinkage when it carries more than the load.
    fn equilibrium_sinkage_with_memory(
        &self,
        load: f64,
        r: f64,
        b: f64,
        k: f64,
        kin: Kinematics,
    ) -> Result<(f64, Resultants), ContactError> {
        if let Some(found) = self.secant_sinkage(load, r, b, k, kin, true) {
            return found;
        }
        let f = |z: f64| self.resultants(z, r, b, k, kin).normal - load;
        let deepest = kin.memory.map_or(0.0, |m| m.floor.max(m.under)).min(r);
        let f_deepest = if deepest > 0.0 { f(deepest) } else { -load };
        let (lo, f_lo, hi, f_hi) = if f_deepest >= 0.0 {
            (0.0, -load, deepest, f_deepest)
        } else {
            let f_r = f(r);
            if f_r.is_nan() || f_r < 0.0 {
                return Err(self.no_equilibrium(load, r, f_r + load));
            }
            (deepest, f_deepest, r, f_r)
        };
        let z = brent(f, lo, f_lo, hi, f_hi, 1e-12 * r, 1e-10 * load).ok_or_else(|| {
            ContactError::NoEquilibrium {
                load,
                detail: "the sinkage search on remembered ground did not converge".to_owned(),
            }
        })?;
        Ok((z, self.resultants(z, r, b, k, kin)))
    }

    /// The fall-back sinkage search: Brent's method on `(0, r]` (the vertical
    /// force balance `W(z) = load` is bracketed by `W(0) = 0` and `W(r)`; a
    /// narrower first bracket around 1.25× Bekker's closed-form sinkage saves
    /// a few iterations).
    fn equilibrium_sinkage_brent(
        &self,
        load: f64,
        r: f64,
        b: f64,
        k: f64,
        kin: Kinematics,
    ) -> Result<f64, ContactError> {
        let f = |z: f64| self.resultants(z, r, b, k, kin).normal - load;
        let no_equilibrium = |carried: f64| self.no_equilibrium(load, r, carried);
        // Narrow first bracket around Bekker's closed-form sinkage scaled by
        // 1.25 (the Wong–Reece wheel sinks ≈ 1.2–1.35× deeper, see the crate
        // docs); it only speeds the search, the fall-backs keep it robust.
        let n = kin.exponent;
        let z_bekker =
            (3.0 * load / ((3.0 - n) * b * k * (2.0 * r).sqrt())).powf(2.0 / (2.0 * n + 1.0));
        let z_guess = 1.25 * z_bekker;
        let (lo, f_lo, hi, f_hi) = if z_guess.is_finite() && z_guess > 0.0 && z_guess < r {
            let f_guess = f(z_guess);
            if f_guess >= 0.0 {
                let z_lo = 0.85 * z_guess;
                let f_low = f(z_lo);
                if f_low <= 0.0 {
                    (z_lo, f_low, z_guess, f_guess)
                } else {
                    (0.0, -load, z_lo, f_low)
                }
            } else {
                let z_hi = (1.2 * z_guess).min(r);
                let f_high = f(z_hi);
                if f_high >= 0.0 {
                    (z_guess, f_guess, z_hi, f_high)
                } else {
                    let f_r = f(r);
                    if f_r.is_nan() || f_r < 0.0 {
                        return Err(no_equilibrium(f_r + load));
                    }
                    (z_hi, f_high, r, f_r)
                }
            }
        } else {
            let f_r = f(r);
            if f_r.is_nan() || f_r < 0.0 {
                return Err(no_equilibrium(f_r + load));
            }
            (0.0, -load, r, f_r)
        };
        brent(f, lo, f_lo, hi, f_hi, 1e-12 * r, 1e-10 * load).ok_or_else(|| {
            ContactError::NoEquilibrium {
                load,
                detail: "the sinkage search did not converge".to_owned(),
            }
        })
    }
}

/// Brent's root finder (Brent 1973, *Algorithms for Minimization without
/// Derivatives*, ch. 4) on a bracket `[a, b]` with `f(a)·f(b) ≤ 0`; stops when
/// the bracket is narrower than `xtol` or `|f| ≤ ftol`.
fn brent(
    f: impl Fn(f64) -> f64,
    mut a: f64,
    mut fa: f64,
    mut b: f64,
    mut fb: f64,
    xtol: f64,
    ftol: f64,
) -> Option<f64> {
    if fa == 0.0 {
        return Some(a);
    }
    if fb == 0.0 {
        return Some(b);
    }
    if fa * fb > 0.0 {
        return None;
    }
    let mut c = a;
    let mut fc = fa;
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if fb * fc > 0.0 {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb.abs() <= ftol {
            return Some(b);
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            // inverse quadratic interpolation, or secant when a == c
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qa = fa / fc;
                let rb = fb / fc;
                p = s * (2.0 * m * qa * (qa - rb) - (b - a) * (rb - 1.0));
                q = (qa - 1.0) * (rb - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
    }
    None
}

impl ContactModel for BekkerWong {
    fn name(&self) -> &str {
        "bekker-wong"
    }

    fn evaluate(&self, input: &ContactInput) -> Result<ContactOutput, ContactError> {
        input.validate()?;
        // The leading edge, where the soil is compacted, is on the side the
        // wheel heads for (crate docs, "Direction of travel").
        self.evaluate_blended(input, self.tuned_lead_weight(input), None)
    }

    /// Wong's repetitive loading on the leading side of the arc (crate docs,
    /// "Soil memory"); virgin memory is [`ContactModel::evaluate`], bit for
    /// bit.
    fn evaluate_with_memory(
        &self,
        input: &ContactInput,
        memory: &SoilMemory,
    ) -> Result<ContactOutput, ContactError> {
        input.validate()?;
        memory.validate()?;
        if memory.is_virgin() {
            return self.evaluate_blended(input, self.tuned_lead_weight(input), None);
        }
        self.evaluate_blended(input, self.memory_lead_weight(input, memory), Some(memory))
    }

    fn has_memory(&self) -> bool {
        true
    }

    /// The chain rule through the sinkage, the slip, the lateral ratio and
    /// the damping, with the stress resultants differentiated in the
    /// quadrature pass on virgin ground (module `partials`: exact
    /// derivatives of the computed wrench) and by differences of the
    /// resultants on remembered ground and a split arc. `at` is not read.
    /// Under [`Support::Load`] the default (forward differences).
    fn partials(
        &self,
        input: &ContactInput,
        memory: Option<&SoilMemory>,
        at: &ContactOutput,
    ) -> Result<contact::ContactPartials, ContactError> {
        match input.support {
            Support::Penetration { .. } => self.wrench_partials(input, memory),
            Support::Load(_) => contact::forward_difference_partials(self, input, memory, at, true),
        }
    }

    /// Under a penetration the answer comes out of the partials' quadrature
    /// pass (one pass per direction instead of two: the resultants it
    /// computes on the way are the evaluation's, bit for bit, tested);
    /// under an imposed load the two calls.
    fn evaluate_with_partials(
        &self,
        input: &ContactInput,
        memory: Option<&SoilMemory>,
    ) -> Result<(ContactOutput, contact::ContactPartials), ContactError> {
        match input.support {
            Support::Penetration { .. } => self.wrench_with_partials(input, memory),
            Support::Load(_) => contact::evaluate_then_partials(self, input, memory),
        }
    }

    fn shares_partials_work(&self) -> bool {
        true
    }
}

impl BekkerWong {
    /// Weight of the forward evaluation, in [−1, 1] (1: the front edge leads),
    /// from the tuned heading speed `v_x + κ·r·ω` (crate docs, "Direction of
    /// travel").
    fn tuned_lead_weight(&self, input: &ContactInput) -> f64 {
        let heading = input.v_x + LEADING_EDGE_SPIN_WEIGHT * input.radius * input.omega;
        (heading / TRAVEL_BLEND_VELOCITY).clamp(-1.0, 1.0)
    }

    /// Weight of the forward evaluation with memory: the side that
    /// remembers the deeper rut trails (`behind > ahead`: the front edge
    /// leads), over [`MEMORY_LEAD_BLEND_DEPTH`]; the tuned rule decides the
    /// rest (uniform memory: the tuned rule alone).
    pub fn memory_lead_weight(&self, input: &ContactInput, memory: &SoilMemory) -> f64 {
        let tuned = self.tuned_lead_weight(input);
        let diff = memory.behind - memory.ahead;
        let decisive = (diff.abs() / MEMORY_LEAD_BLEND_DEPTH).min(1.0);
        (decisive * diff.signum() + (1.0 - decisive) * tuned).clamp(-1.0, 1.0)
    }

    /// The forward (`w = 1`) and mirrored (`w = −1`) evaluations blended
    /// linearly in between.
    fn evaluate_blended(
        &self,
        input: &ContactInput,
        w: f64,
        memory: Option<&SoilMemory>,
    ) -> Result<ContactOutput, ContactError> {
        let out = if w >= 1.0 {
            self.evaluate_directed(input, false, memory)?
        } else if w <= -1.0 {
            self.evaluate_directed(input, true, memory)?
        } else {
            let f = self.evaluate_directed(input, false, memory)?;
            let b = self.evaluate_directed(input, true, memory)?;
            BekkerWong::blend(&f, &b, w)
        };
        out.check_finite(self.name())
    }

    /// The forward answer `f` and the mirrored one `b` blended with the
    /// forward weight `w` in (−1, 1): `½(1 + w)·f + ½(1 − w)·b`, field by field.
    fn blend(f: &ContactOutput, b: &ContactOutput, w: f64) -> ContactOutput {
        let (a, c) = (0.5 * (1.0 + w), 0.5 * (1.0 - w));
        let mix = |x: f64, y: f64| a * x + c * y;
        ContactOutput {
            normal_force: mix(f.normal_force, b.normal_force),
            longitudinal_force: mix(f.longitudinal_force, b.longitudinal_force),
            lateral_force: mix(f.lateral_force, b.lateral_force),
            resistance_torque: mix(f.resistance_torque, b.resistance_torque),
            sinkage: mix(f.sinkage, b.sinkage),
            entry_angle: mix(f.entry_angle, b.entry_angle),
            exit_angle: mix(f.exit_angle, b.exit_angle),
        }
    }
}

impl BekkerWong {
    /// `k = kc/b + kphi` of a wheel of width `b`, or the error when it is
    /// not positive.
    fn modulus(&self, b: f64) -> Result<f64, ContactError> {
        let k = self.params.soil.bekker_modulus(b);
        if k.is_nan() || k <= 0.0 {
            return Err(ContactError::InvalidInput {
                name: "width",
                value: b,
                rule: "kc/b + kphi must be > 0 for this soil (wheel too narrow for a negative kc)",
            });
        }
        Ok(k)
    }

    /// The kinematics of one directed evaluation at the drive-positive slip
    /// `slip` of its direction of travel (`reverse`: the mirrored motion).
    fn kinematics(
        &self,
        slip: f64,
        lateral_ratio: f64,
        reverse: bool,
        memory: Option<&SoilMemory>,
    ) -> Kinematics {
        let travel_ratio = if slip >= 0.0 {
            1.0 - slip
        } else {
            1.0 / (1.0 + slip).max(LOCKED_WHEEL_FLOOR)
        };
        let n1 = self.params.slip_sinkage_n1;
        Kinematics {
            slip,
            travel_ratio,
            lateral_ratio,
            // n1 = 0 takes the soil's n untouched (bit-identical results).
            exponent: if n1 == 0.0 {
                self.params.soil.n
            } else {
                self.params.soil.n + n1 * slip.abs()
            },
            // the leading side's rut floor: ahead when the front edge leads
            memory: memory.map(|m| Lead {
                floor: if reverse { m.behind } else { m.ahead },
                under: m.under,
            }),
        }
    }

    fn evaluate_directed(
        &self,
        input: &ContactInput,
        reverse: bool,
        memory: Option<&SoilMemory>,
    ) -> Result<ContactOutput, ContactError> {
        let r = input.radius;
        let b = input.width;
        let k = self.modulus(b)?;
        let r_omega = r * input.omega;
        let (r_omega, v_x) = if reverse {
            (-r_omega, -input.v_x)
        } else {
            (r_omega, input.v_x)
        };
        let slip = contact::slip_ratio_drive_positive(r_omega, v_x);
        let lateral_ratio = input.v_y.abs() / r_omega.abs().max(contact::SLIP_VELOCITY_FLOOR);
        let kin = self.kinematics(slip, lateral_ratio, reverse, memory);

        let (z, res, damping_force) = match input.support {
            Support::Penetration { depth, rate } => {
                if depth <= 0.0 {
                    return Ok(ContactOutput::NONE);
                }
                (depth.min(r), None, self.params.damping * rate)
            }
            Support::Load(load) => {
                if load == 0.0 {
                    return Ok(ContactOutput::NONE);
                }
                let (z, res) = if kin.memory.is_some() {
                    self.equilibrium_sinkage_with_memory(load, r, b, k, kin)?
                } else {
                    self.equilibrium_sinkage(load, r, b, k, kin)?
                };
                (z, Some(res), 0.0)
            }
        };
        let res = res.unwrap_or_else(|| self.resultants(z, r, b, k, kin));
        Ok(BekkerWong::directed_output(
            input,
            reverse,
            z,
            &res,
            damping_force,
        ))
    }

    /// One directed evaluation's answer from its resultants `res` at the
    /// sinkage `z` with the damping force `damping_force` added to the
    /// normal force (no forces when that sum is not positive).
    fn directed_output(
        input: &ContactInput,
        reverse: bool,
        z: f64,
        res: &Resultants,
        damping_force: f64,
    ) -> ContactOutput {
        let normal = res.normal + damping_force;
        if normal <= 0.0 {
            return ContactOutput {
                sinkage: z,
                entry_angle: res.theta_f,
                exit_angle: res.theta_r,
                ..ContactOutput::NONE
            };
        }
        let dir = if reverse { -1.0 } else { 1.0 };
        let lateral = if input.v_y > 0.0 {
            -res.lateral
        } else if input.v_y < 0.0 {
            res.lateral
        } else {
            0.0
        };
        ContactOutput {
            normal_force: normal,
            longitudinal_force: dir * res.drawbar,
            lateral_force: lateral,
            resistance_torque: dir * res.torque,
            sinkage: z,
            entry_angle: res.theta_f,
            exit_angle: res.theta_r,
        }
    }
}

#[cfg(test)]
mod memory_tests;
#[cfg(test)]
mod tests;

//! Six-wheeled rocker-bogie rover dynamics in 3D, with pluggable tire–soil
//! contact (`contact::ContactModel`) on any `terrain::Terrain`.
//!
//! # Model
//! Eleven rigid bodies: the chassis (with the differential), two rockers, two
//! bogies and six wheels. Reduced (joint) coordinates, 15 degrees of freedom:
//! * chassis centre-of-mass position `p` (world) and attitude, a unit
//!   quaternion (chassis → world); velocities `v_c`, `ω_b` in chassis axes;
//! * the differential angle `δ`: the left rocker turns `+δ`, the right rocker
//!   `−δ` relative to the chassis about its `+y` axis (seed 002 §5: "relative
//!   to the body, when one rocker goes up, the other rocker goes down …
//!   the body angle is halfway between the angles of the two rockers"; the
//!   same symmetric coupling as seed 004 §3 Fig. 9); the chassis pitch is thus
//!   the mean of the two rocker pitches by construction;
//! * the bogie angles `β_L`, `β_R` relative to the rockers (about `+y`);
//! * six wheel spin angles relative to their carriers (positive rolling forward).
//!
//! Frames: world `x` forward, `y` left, `z` up; chassis frame at the chassis
//! centre of mass, same axes in the level pose. Geometry follows seed 000
//! "Kinematics" (`l1`, `lb`, `γ` of the rocker, `l2`, `β` of the bogie, see
//! [`params::Geometry`]). Corner wheels (left/right front and rear) steer about
//! their carrier's `z` axis through the wheel centre; steering angles are
//! prescribed inputs (kinematic, their rate's inertial effect is neglected).
//!
//! # Equations of motion
//! With body Jacobians `J_k(q)` (centre-of-mass velocity and angular velocity
//! of body `k` in chassis axes as linear maps of `u`, module `kin`),
//! `M(q) = Σ_k J_kᵀ diag(m_k 1, I_k) J_k` and
//! `M u̇ = Σ_k J_kᵀ [m_k(g − a⁰_k); −(I_k α⁰_k + ω_k × I_k ω_k)] + Q_joint + Q_motor + Q_contact`,
//! where `a⁰`, `α⁰` are the velocity-product accelerations (`J̇u`, computed
//! analytically from the revolute chain, see `kin`). This is the projection of
//! the Newton–Euler equations of every body onto the joint coordinates
//! (Kane's / Lagrange's equations for a tree: seed 002 §6.1 in reduced form,
//! without multipliers). Joint damping acts on `δ̇`, `β̇`, the spin rates;
//! the motor torque acts on the spin coordinate (reaction on the carrier is
//! implicit in the relative coordinate).
//!
//! # Contact
//! For every wheel the closest point of the ground in the wheel's vertical
//! heading plane is found (module `ground`; handles steps, bumps and walls,
//! up to two contacts per wheel). The contact frame has `z` = ground normal,
//! `x = axle × z` normalized (the rolling direction in the wheel's plane:
//! forward on the floor, upward against a wall ahead), `y = z × x`; the wheel
//! centre's velocity in it, the spin rate and the penetration and its rate go
//! into [`contact::ContactInput`] with [`contact::Support::Penetration`]. The
//! returned forces act at the contact point; the moment about the axle is
//! replaced by the model's resistance torque (which already contains the
//! moment of the tangential stresses about the axle). A wheel whose
//! penetration is ≤ 0, or whose model returns zero normal force, is off the
//! ground: there is no adhesion (genuine loss of contact).
//!
//! # Numerics
//! Linearly implicit (semi-implicit) Euler with an internal step
//! `≤ numerics.max_step`, fixed or error-controlled (below):
//! `(M − hC − h²K) Δu = h (f + h K u)`, `u⁺ = u + Δu`, `q⁺ = q ⊕ h u⁺`,
//! where `f` is the generalized force, `C = ∂f/∂u` (contact damping and
//! friction, joint damping, speed-controller gain) and `K = ∂f/∂q` restricted
//! to the contact penetration stiffness, both from finite differences of the
//! contact model in its inputs (so any model works, stiff or not). This is
//! L-stable for the stiff contact modes (Kw up to 1e6 N/m, Dw up to 1e4 N·s/m,
//! seed 002 §7) at steps of a millisecond, first-order accurate, and
//! deterministic. With fixed steps a communication step `H` is split into `ceil(H/max_step)`
//! equal internal steps; every dynamic variable (including controller
//! integrals and time) lives in [`RoverState`], so restoring a cloned state
//! continues bit-identically.
//!
//! **Step-size control** (`numerics.rtol > 0`: the MER, Tohoku and ED4060
//! presets use rtol 1e-4 with `max_step` 10 ms — MER since the sixth pass of
//! issue 10, the other two since 17 Dec 2026, see "Presets' numerics" below;
//! the MTV preset and a parameter file without `rtol` keep the fixed steps,
//! `rtol = 0`).
//! The local error `½ h² u̇'` of the step is estimated without an extra force
//! evaluation from the accelerations `a_k = Δu_k / h_k` of this and the
//! previous step: `u̇' ≈ (a_k − a_{k−1}) / (½(h_k + h_{k−1}))`, so
//! `e = h_k / (h_k + h_{k−1}) · (Δu_k − h_k a_{k−1})` (`½(Δu_k − h_k a_{k−1})`
//! for equal steps; the divided difference keeps the estimate `O(h_k²)` when
//! a rejection makes `h_k ≪ h_{k−1}`, where the plain difference fell only
//! like `h_k h_{k−1}` and the control could shrink the step to `min_step`
//! without meeting the tolerance). It is filtered as `A⁻¹ M e` with the
//! step's own iteration matrix `A = M − h(C + hK)` (one more solve), so that
//! the stiff contact modes that the L-stable step damps do not count (the
//! filtered estimate `(I − hγJ)⁻¹ err` of Hairer & Wanner, *Solving ODEs II*,
//! §IV.8). Its weighted RMS norm over the 15 velocities (Hairer, Nørsett &
//! Wanner, *Solving ODEs I*, §II.4, eq. (4.11)), each scaled by
//! `atol + rtol·max(|u|, |u⁺|)` with `numerics.atol_linear` (chassis, m/s),
//! `atol_angular` (chassis, rad/s), `atol_joint` (differential, bogies) and
//! `atol_spin` (wheels), must be ≤ 1. The next step is `h · fac` with
//! `fac = 0.9 / √err` (exponent 1/2 for the order-1 method; §II.4, eq.
//! (4.13)) or, when the previous step was accepted with an estimate too, the
//! smaller of that and Gustafsson's predictive controller
//! `0.9 (h / h_{k−1}) √err_{k−1} / err` (Gustafsson 1994, *ACM TOMS* 20(4);
//! Hairer & Wanner II, §IV.8, "Step size selection", as RADAU5 uses it),
//! which follows the trend of the error instead of growing into the next
//! rejection; `fac` within [0.2, 2], within [0.2, 1] right after a
//! rejection. The controlled step reuses the contact Jacobian too (the
//! W-method of the next paragraph, same `numerics.jacobian_reuse` and
//! `jacobian_tolerance`), but only where that is safe, in three guards
//! added on 17 Dec 2026 (before, it formed a fresh one at every step: with a
//! plain reuse the estimate jumped at each refresh, and on MER's rough
//! robustness run, `examples/robustness.rs`, 6.25 cm / 1.25 m waves,
//! 4 rad/s, Pacejka, reuse 10 took 2.9 ms mean steps with 1 174 rejections,
//! a fresh one 6.1 ms
//! with 233):
//! - a Jacobian is reused only while the control runs at `numerics.max_step`
//!   (the proposal is the largest step: the error is not what limits it),
//!   or, for a `max_step` above 10 ms, while the proposal is at least 10 ms
//!   (`REUSE_STEP`: a call shorter than `max_step` caps the steps below
//!   it); a step the error limits forms a fresh one;
//! - a contact whose normal (in the chassis frame) turned by more than
//!   `numerics.jacobian_angle` since the refresh forces a fresh one (the
//!   Jacobian's force directions are the contact frame's: on a height field
//!   they turn as the wheel rolls, on flat ground they do not). The default,
//!   0.001 rad, is tuned: through a normal off by `δ` the normal contact
//!   stiffness `K_n` acts tangentially as `δ K_n`, which for the ED4060
//!   (`K_n` = 1e6 N/m) at `δ` = 3 mrad is as large as the gravity stiffness
//!   `m g κ` ≈ 2.6e3 N/m that rolls it back and forth in a 7.5 cm × 2 m
//!   trough: at 0.003 rad that free oscillation drifted 10.7 mm from the
//!   fixed 1 ms reference in 6 s against 2.9 mm with a fresh Jacobian; at
//!   0.001 rad 2.8 mm (`tests/step_control.rs`,
//!   `a_parked_rover_creeps_down_a_slope_as_with_a_fresh_jacobian`);
//! - at a refresh after a reused Jacobian the error estimate compares like
//!   with like: `Δu` is recomputed with the Jacobian the previous steps used
//!   (one more factorization at a refresh only), so the estimate does not
//!   jump with the Jacobian; and a step rejected with a reused Jacobian is
//!   tried again at the same `h` with a fresh one before the step shrinks.
//!
//! The kept Jacobian of the controlled step is stored transposed
//! (`JacobianCache::transposed`), as the evaluation forms it, with the
//! contact normals. Its matrices (and the kept iteration matrix below) are
//! [`Shared`] between copies of a state (a reference count; a refresh writes
//! them in place when no other copy holds them), since the FMI layer copies
//! the state at every communication step and they change only every few
//! steps: −3.3 % instructions per `fmi2DoStep` of MER Pacejka on flat ground,
//! bit for bit. Measured on `examples/rtf.rs` (instructions, valgrind,
//! 20 s): flat ground 16–31 % fewer instructions per simulated second for
//! every rover and law (MER Pacejka −21 %); on the height fields, where the
//! normals turn by more than `jacobian_angle` at nearly every step, +1.8 to
//! +2.5 % (keeping the Jacobian costs a copy), and −16 % for the Tohoku on
//! Bekker–Wong soil; the distances driven agree to the printed centimetre. `jacobian_reuse = 1` gives the
//! former controlled step bit for bit. A rejected step is recomputed from
//! the same evaluation (the state at the step's start does not depend on
//! `h`), so a rejection costs one solve. When the set of active contacts changes (touch-down, lift-off,
//! a second contact at a rock) the previous acceleration belongs to other
//! dynamics: the step restarts at `numerics.event_step` and is accepted
//! without an estimate, and the control grows it again from there. A step
//! the control would make smaller than `numerics.min_step` ends the run with
//! [`RoverError::StepTooSmall`] (no stall, no step silently accepted above
//! the tolerance). The remaining part of a
//! communication step is divided into equal steps no larger than the
//! proposal, the last one ending exactly on the grid; the proposal, the
//! previous acceleration, step and error and the counters are part of
//! [`RoverState`] ([`StepControl`] inside [`JacobianCache`]), so a restored
//! state continues bit-identically. Tip-over and finiteness are checked on
//! every accepted step (a non-finite candidate is rejected).
//!
//! **The kept iteration matrix** (since the thirteenth pass of issue 10).
//! While the controlled step reuses a contact Jacobian, its iteration
//! matrix `A = M − h(D + C) − h²K` changes only through `M`, `D` and `h`.
//! `M` (chassis frame) is a function of the differential and bogie angles
//! and the steering alone (`kin::Config`). So a step with the kept Jacobian
//! also reuses the `A` formed with it, and its LU factorization, when:
//! - `h` equals the step `A` was formed for (to 1e-12 relative: the steps
//!   over a communication step are equal up to the round-off of `t_end − t`);
//! - `D` (joint and motor damping; a saturating motor changes it) and the
//!   steering are the same bit for bit;
//! - the three joint angles moved by at most
//!   `numerics.iteration_joint_tolerance` (default 1e-6 rad) since.
//!
//! Then the step's own `A` differs from the kept one by `ΔM`, entry by entry
//! `O(Δθ)·√(M_ii M_jj)`, which perturbs `Δu` by a relative `O(Δθ)`: at
//! 1e-6 two orders below `rtol` = 1e-4. Like the reused `C` and `K` this
//! enters only through the iteration matrix (the forces `f` are the step's
//! own), so the step stays a W-method. The error estimate of a step that
//! reuses `A` is filtered with the `M` kept with it, `A⁻¹ M_kept e`
//! (seventeenth pass): the filter of the matrix the step solved with, whose
//! `M` differs from the step's own by the same `O(Δθ)`. Such a step forms
//! no mass matrix at all (the evaluation forms it only when asked for: the
//! iteration matrix, the settling, and the outputs' kinetic energy when the
//! next step is to form its iteration matrix anyway), and the outputs'
//! kinetic energy is then
//! `Σ_k ½ (m_k |v_k|² + ω_kᵀ I_k ω_k)` of the bodies' velocities, `½ uᵀ M u`
//! up to round-off. The kept `A`, its `M` and what they were formed from
//! are part of [`RoverState`]
//! ([`KeptIteration`] inside [`JacobianCache`]), so a restored state
//! continues bit-identically; the factorization is a cache in the
//! [`Rover`], keyed by `A`'s bits. A step whose joints moved by more than the
//! tolerance keeps no `A` (the next step could not use it), so on a height
//! field, where the bogies move at every step, nothing is copied.
//! `iteration_joint_tolerance = 0` forms `A` at every step (the former
//! controlled step, bit for bit). Measured (instructions, valgrind):
//! `examples/rtf.rs` (20 s) MER Pacejka flat −10 %, 5 cm sinusoid +0.7 %
//! (with the [`Shared`] matrices below −10.3 % and +1.5 %),
//! final positions within 2e-13 m of the former step in all 12 cases;
//! through `fmu-run` (the `fmi2DoStep` calls of 10 s) flat −3 to −7 % for
//! every rover and law but the Tohoku on dry sand (+0.8 %: it digs in and
//! its joints keep moving), the 2 cm sinusoid +0.9 to +1.1 % (nothing is
//! reused there; the cost of the bookkeeping and of code layout). The
//! tolerance is not tuned to a test: `tests/step_control.rs` compares it
//! with 0 over the bump (positions within 1.2e-14 m over 6 s, the error
//! against the fixed 0.25 ms reference unchanged) and on the parked creep
//! (identical: its joints move too fast for a reuse).
//!
//! **Jacobian reuse (simplified Newton, a W-method).** The contact part of
//! `C` and `K` (five extra contact-law evaluations per contact for the finite
//! differences, plus their assembly) is formed at most every
//! `numerics.jacobian_reuse` internal steps and reused in between; `M`, the
//! forces `f`, and the joint and motor terms of `C` are always fresh. A
//! linearly implicit Euler step with an approximate Jacobian is still
//! first-order consistent (the Jacobian only enters the `O(h²)` terms,
//! Hairer & Wanner, *Solving ODEs II*, §IV.7 on W-methods); what the
//! Jacobian buys is stability of the stiff modes, which holds while it stays
//! close to the true one. It is therefore refreshed early whenever the set of
//! active contacts changes (touch-down, lift-off, a second contact in a
//! corner) or any contact's normal force or slip speed scale
//! `max(|rω|, |v_x|)` (the scale of the slip laws' slopes, e.g. Pacejka's
//! `∂Fx/∂v ∝ Fn/max(rω, v)`) moved by more than `numerics.jacobian_tolerance`
//! (relative, default 20 %) since it was formed. The cache and its age are
//! part of [`RoverState`] ([`JacobianCache`]), so the schedule counts internal
//! steps, not communication steps: ten 1 ms calls and one 10 ms call still
//! give identical results, and a restored state continues bit-identically.
//! `jacobian_reuse = 1` is the former integrator (fresh Jacobian every step).
//! The parameter files use 5 (Tohoku, ED4060) and 10 (MER). Accuracy is
//! unchanged within what the tests resolve: the conservative-glide energy
//! drift is 0.59 % with reuse 5 against 0.56 % with a fresh Jacobian, the
//! 1 ms / 0.83 ms step difference of the bump run 2.6e-5 m against 2.4e-5 m.
//!
//! **Linear solve.** The step's 15×15 system is solved by eliminating the
//! six spin unknowns first (a wheel's spin row couples only to its own
//! body's coordinates, so the spin–spin block is diagonal) and an LU of the
//! 9×9 Schur complement; it falls back to the full LU if that structure is
//! ever absent (a unit test compares the two to 1e-10). Under the step-size
//! control the step and its filtered error estimate solve with the same
//! iteration matrix, which is factored once for both; the contact part of
//! `C` and `K` is assembled on each wheel Jacobian's non-zero columns (at
//! most ten) in vector loops; and a contact law whose partials compute its
//! answer on the way ([`contact::ContactModel::shares_partials_work`]:
//! Bekker–Wong, and Pacejka since the tenth pass) is asked for both in one call
//! ([`contact::ContactModel::evaluate_with_partials`]) when the Jacobian is
//! formed afresh. These changes (eighth pass of issue 10) leave every result
//! bit-identical (`examples/rtf.rs` with `RTF_EXACT=1`, every case, fixed
//! and controlled steps) and cut the instructions of a 20 s run
//! (`valgrind --tool=cachegrind`, start-up and static solve included) by
//! 6 % for MER on Pacejka (160.9 → 151.3 million), 11 % for MER on
//! Bekker–Wong over the sinusoid and 18 % for the Tohoku on Bekker–Wong.
//! Since the ninth pass, again bit for bit: under the step-size control the
//! state keeps no contact Jacobian ([`JacobianCache`]'s matrices stay empty:
//! every controlled step forms its own, so copying and comparing them was
//! waste); a step that finds the outputs' evaluation at its start takes it
//! by swapping two boxes instead of copying it; and the contact search
//! descends to the closest point on a sinusoid whose bounds prove it single
//! (module `ground`) instead of sampling all 17 points. A `fmi2DoStep` costs
//! 4–6 % fewer instructions on flat ground and 13–18 % fewer on the 2 cm /
//! 1 m sinusoid (every rover, Pacejka and Bekker–Wong; README, Benchmarks).
//! Since the tenth pass, bit for bit again: Pacejka gives its answer with
//! its analytic partials from one pass (`shares_partials_work`); a body
//! Jacobian's six chassis columns (`e_k`, `e_k × r` and `0`, `e_k`) are
//! applied from that structure in `add_transpose` (`f`, `r × f + m`: the
//! dot products' own non-zero products and sums); the contact Jacobians
//! are formed transposed, so that each contact row's six chassis columns
//! are one contiguous run, and the iteration matrix is assembled from the
//! transposes (`Aᵀ = M − h Cᵀ − h² Kᵀ`, `M` symmetric bit for bit); a
//! contact's `B` rows take the chassis columns from the same structure
//! (`t_k`, `(r × t)_k`); the Schur complement's rank-one updates run
//! column by column; and the bodies and their Jacobians are written in
//! place instead of being built and moved. A `fmi2DoStep` costs 15–17 %
//! fewer instructions on Pacejka and 9–13 % fewer on Bekker–Wong.
//! Since the fourteenth pass, on a sinusoid (where the bounds prove one
//! closest point and the terrain gives its curvature) the contact search
//! solves for the closest point by Newton's method instead of the descent
//! (module `ground`): more exact (2.3e-11 m against the descent's 2.1e-6 m
//! from the exact point) and 3.1 M fewer instructions per 10 s `fmu-run` of
//! MER on the 2 cm sinusoid (of 84.5 M; the rest of that pass' −9.7 % is the
//! FMI layer's dense value store); flat ground is unchanged bit for bit.
//! Since the fifteenth pass a contact's generalized force is `Jᵀ` of its
//! total wrench (one product per contact instead of four columns `G`
//! summed; the same force by linearity, its round-off differs by ≤ 1e-13
//! relative, `the_total_wrench_gives_the_sum_of_the_component_columns`),
//! the columns `G` are formed only with a contact Jacobian, and, bit for
//! bit: the step's candidate motion is written into a scratch state and
//! committed field by field, the kept iteration LU is used in place under
//! the cache's lock (a formed one is handed to the cache, so the same
//! matrix is not factored twice), a step's own LU lives in a slot of the
//! caller's, unsteered wheels skip `sin_cos` and `lin_vel` applies the
//! chassis columns' structure. A `fmi2DoStep` costs 12–15 % fewer
//! instructions on flat ground (MER Pacejka 50.6 → 43.3 M per 10 s) and
//! 3–8 % fewer on the 2 cm sinusoid, where the contact Jacobian is formed
//! at nearly every step anyway. Since the sixteenth pass the contact
//! Jacobian no longer forms the columns `G` either: column `k` of
//! `G (∂w/∂s)` is `Jᵀ` of the wrench of column `k` of `∂w/∂s` (and
//! `G ∂w/∂d` of `∂w/∂d`), the `ω` row of `B` is added at the spin column
//! alone (`the_contact_damping_is_the_velocity_derivative_of_the_contact_force`
//! checks the result against central differences of the contact force);
//! 1.4–2.4 % fewer instructions per `fmi2DoStep`, final positions within
//! 6e-13 m of the former step (README, "Issue 10, sixteenth pass").
//!
//! **Initialization** ([`Rover::initial_state`]) is a static solve, not a
//! simulation (module [`equilibrium`]): damped Newton on the generalized-force
//! rows of the chassis height, roll, pitch, δ (0 when locked) and the two
//! bogie angles at rest, `x`, `y`, yaw as given, gravity and the contact
//! normal forces with the tangential forces off — seed 000's quasi-static
//! force and moment balance in 3D, each wheel at the penetration (on soil:
//! the sinkage) where its contact law carries its load. It costs 17 to 45
//! force evaluations (0.5–7 ms in an FMU). The former dynamic settling is
//! kept as [`Rover::settle_dynamically`], the reference of
//! `tests/equilibrium.rs` (agreement < 1e-10 m, < 5e-9 rad on flat, sinusoid
//! and slope).
//!
//! **Settling** ([`Rover::settle_dynamically`]) forms a fresh Jacobian at every
//! step and, since the tangential forces are switched off there, passes the
//! contact model zero tangential velocity and spin (only the normal rate):
//! a model whose normal stress depends on the slip (Bekker–Wong: the angle of
//! maximum stress `θm = (a0 + a1 s)θf`) would otherwise see the seed-000 slip
//! jump between 0 and ±1 with the sign of a 1e-8 m/s creep speed, its normal
//! force chatter, and the rover never come to rest (the former
//! `NoEquilibrium` of the MER set on `mars_pathfinder`).
//!
//! # Validation against the seeds (tests/)
//! * Flat ground at rest: normal forces equal the lever rule of seed 000
//!   ("Normal Forces") to < 0.1 % once link and wheel weights are included
//!   ([`static_normal_forces`]), and the seed's own formula
//!   ([`quasi_static_normal_forces`]) to < 0.1 % with massless links.
//! * Seed 002 §6.5.2 wall climb ([`wall_climb`]): wheel 1 leaves the wall at
//!   2.734 s (seed: 2.73 s). The 3D compliant model with the same geometry,
//!   masses and torques jams in the wall–floor corner at 140 N·m per rocker
//!   wheel (wheel 1 also stands on the floor, whose friction takes part of
//!   the torque; the planar analysis has no floor constraint on wheel 1) and
//!   climbs at 150 N·m, leaving the wall at 1.28 s.
//! * Seed 002 §7.5 with the seed's stainless-steel MTV
//!   (`models/rover/mtv.toml` on the ED4060 FMU, g = 9.8): 7 cm step
//!   (arrival speed 1.5 m/s assumed) impact peaks front > middle > rear;
//!   §7.5.1 one-sided obstacle (0.23 m assumed): the mean load per wheel,
//!   1607 N, is the seed's 1569 N to 2.4 % (asserted 3 %), but the seed's
//!   424 N excess on the obstacle side does not reproduce (ours: equal sides
//!   within 1 %; documented deviation, `tests/test_rover.py`).
//!   The differential ([`Differential`], `differential = "locked"` for the
//!   comparison): rocker angles recovered from wheel-centre and pivot
//!   positions turn opposite; over the Tohoku one-sided bump locked rockers
//!   roll 0.063 rad against 0.044 rad (asserted > 1.3×) and lift wheels in
//!   451 against 50 samples (asserted > 3×).
//! * Seed 004 §5 Fig. 11 bump: front wheel pushed back while climbing,
//!   middle wheel pushed forward while the rear climbs; wheels leave the
//!   ground at higher speed or lunar gravity; §3 EXP-1 increasing slope: the
//!   rover stalls where the load-weighted contact slope reaches atan μ and the
//!   slip (seed 004 convention) tends to −1.
//! * Bekker–Wong soft soil (tests/soft_soil.rs, MER, dry sand, LETE sand,
//!   lunar nominal): at rest the normal forces are the static distribution
//!   and each wheel's sinkage is the one that carries its load alone; on
//!   flat dry sand the rover drives with a positive slip (0.36 at 2 rad/s);
//!   on the increasing slope it stalls where the load-weighted contact slope
//!   is 7.3° / 15.7° / 11.8°, against atan(DP/W) = 7.6° / 15.7° / 12.4° of
//!   one wheel under the per-wheel static load at slip 1, the seed-004 slip
//!   tending to −1. Limitation (of the contact model, not handled here): the
//!   Tohoku test bed's 4 cm wide wheels sink 18–20 mm (0.4 r) in dry sand
//!   and lunar soil, where the Wong–Reece drawbar pull is negative at every
//!   slip; as the model's compaction resistance acts towards −x whatever the
//!   direction of travel, that rover is pushed backwards there: commanded
//!   at 2 rad/s on flat dry sand it creeps back 7.0 mm in 5 s, its wheels
//!   turning (`tests/test_rover.py`, asserted −20 .. −2 mm).
//!
//! # Performance and the internal step
//! Real-time factors (simulated s per wall-clock s, one core of the shared
//! build machine, so ±20 %; 10 ms communication steps, 20 s runs of
//! `examples/rtf.rs`, Tohoku at 4 rad/s, MER at 2 rad/s; Bekker–Wong on dry
//! sand):
//!
//! | case | before (1 ms, fresh Jacobian) | now (parameter files) |
//! |---|---|---|
//! | Tohoku, Pacejka, flat / sinusoid | 97 / 89 | 151 / 119 (1 ms, reuse 5) |
//! | Tohoku, Coulomb, flat / sinusoid | 119 / 96 | 157 / 121 (1 ms, reuse 5) |
//! | Tohoku, Bekker–Wong, flat / sinusoid | 18 / 19 | 25 / 46 (1 ms, reuse 5) |
//! | MER, Pacejka, flat / sinusoid | 100 / 86 | 319 / 254 (2 ms, reuse 10) |
//! | MER, Coulomb, flat / sinusoid | 110 / 97 | 333 / 265 (2 ms, reuse 10) |
//! | MER, Bekker–Wong, flat / sinusoid | 20 / 19 | 122 / 110 (2 ms, reuse 10) |
//!
//! The criterion bench (`benches/rover.rs`, wall time per simulated second)
//! agrees: Tohoku on the sinusoid 10.6 → 8.0 ms, MER on the sinusoid
//! 11.6 ms (1 ms, fresh) → 4.3 ms (2 ms, reuse 10), MER on flat dry sand
//! 10.8 ms at 2 ms. The remaining cost per step is mostly the contact
//! search (the terrain's height at ~20 points per wheel), the kinematics and
//! mass matrix, and one contact-law evaluation per wheel.
//!
//! **Issue 10** (per-step cost and the MER step): the mass matrix sums the
//! block of the six chassis columns as one composite rigid body about the
//! chassis centre (`Σm`, first moment, parallel-axis inertia; Featherstone,
//! *Rigid Body Dynamics Algorithms*, 2008, §2.13, §6.2) and forms only the
//! joint columns body by body (checked against the dense `Σ JᵀMJ` in
//! `model::tests`); the evaluation lives in one scratch buffer per
//! communication step (no allocation, the cached contact Jacobian read in
//! place, the joint damping kept as a diagonal), and `outputs` takes the
//! wheel centres from its own evaluation instead of a second kinematics
//! pass. Same step: MER Pacejka flat 90 → 104, Tohoku Pacejka flat
//! 53 → 60 (`examples/rtf.rs`, medians of 5 interleaved runs on the loaded
//! 2-core machine).
//!
//! MER stays at 2 ms. 5 ms (two internal steps per 10 ms call, 2.5× faster)
//! was tried and is not the default: the dynamic rover over seed 000's 7 cm
//! rock then differs from the quasi-static analysis by 12 mrad in contact
//! angle and 3.3 mrad in roll (`tests/test_quasi_static.py` asserts 6 and
//! 3 mrad, met at 2 ms); set `numerics.max_step = 0.005` for speed at that
//! accuracy. For the robustness of 5 ms,
//! `examples/robustness.rs` (72 runs of 40 s on split sinusoids, of which
//! 60 place, 0.6–5 rad/s, with and without steering) has no tip-over with
//! Pacejka or Coulomb at 5 ms and reuse 10; the distances driven agree with
//! the 1 ms runs to 0.027 m on average (Coulomb 0.013 m), at most 0.66 m of
//! 19 m in the fastest run on 6 cm / 0.5 m waves (Coulomb at most 0.12 m;
//! at 2 ms: mean 0.006 m, at most 0.21 m). At 5 ms that run is sensitive to
//! rounding: the same run differs by 1.1 m between two builds whose mass
//! matrices differ only in summation order (at 1 ms by 0.03 m), so its
//! 0.66 m is trajectory sensitivity more than step error. 10 ms tips over in
//! 7 of the Pacejka runs. Tohoku stays at 1 ms: on the same
//! sweep (scaled to its size) its Pacejka runs tip over in 6 of 48 runs
//! already at 1 ms with a fresh Jacobian (8 with reuse 5, 14 at 2 ms;
//! Coulomb: 1 at 2 ms). The traced failure (5 mm / 0.5 m split sinusoid,
//! 4 rad/s, 1 ms, fresh Jacobian): the rover drifted until its left wheels
//! ran along the `y = 0` seam of the split terrain (a step of a few mm),
//! the closest-point search found a 30° second contact on the step edge, a
//! middle wheel was thrown off and touched down again 2.4 mm deep (270 N);
//! with dry-tarmac friction saturated past the peak of the magic formula the
//! finite-difference Jacobian gives the 0.25 kg wheel's spin no implicit
//! damping, and `h r μ N / I ≈ 47 rad/s` per 1 ms step makes the spin
//! diverge. On seam-free sinusoids (27 runs) 1 ms and 2 ms fail alike, only
//! on 3 cm / 0.2 m waves (43° slopes), as does the former integrator. So the
//! 200× target is met for MER but not for the Tohoku test bed (~120–150×);
//! making the light-wheel spin mode implicit for saturated friction (e.g. a
//! dissipative bound on the friction Jacobian) is the open item.
//!
//! **Presets' numerics (17 Dec 2026).** The history above is of fixed
//! steps. The error-controlled step (rtol 1e-4, `max_step` 10 ms, atol as
//! MER's, `min_step` 1e-7) is now the default of the Tohoku and ED4060
//! presets too. `examples/robustness.rs` (72 split-sinusoid cases of 40 s,
//! speed mode; the Tohoku places on 66 of them on rigid ground) tips over
//! about as often as fixed 1 ms (Tohoku 17 → 12 runs in total, ED4060
//! 2 → 3): Tohoku Pacejka 12 → 6, Coulomb 1 → 2, Bekker–Wong 4 → 4 (the same runs, within
//! 0.03 s); ED4060 0 → 1, 1 → 2, 1 → 0 (the extra ones in its most violent
//! case, 12.5 cm / 1.5 m waves at 3.6 rad/s with steering). At the 1e-6
//! default of `min_step` two Tohoku runs that tip over at 1 ms ended with
//! [`RoverError::StepTooSmall`] on the way down instead; at 1e-7 they tip
//! over like the fixed step. The accuracy cost over a bump
//! (`tests/step_control.rs`, against fixed 0.25 ms): position 1.2e-4 m
//! (Tohoku; fixed 1 ms 7.6e-5) and 1.6e-3 m (ED4060; 2.3e-4), the pitch rate
//! at the instant the pitching stops against the bump placed only to within
//! the controlled step; every seed scenario of `tests/` passes at its
//! tolerance. Fixed 1 ms stays available (`rtol = 0`, `max_step = 0.001`).
//! The runner is 3–5× faster with it (Tohoku Pacejka flat 94× → 445–510×,
//! Bekker–Wong dry sand 60× → 265–350×, one VM, 17 Dec 2026).
//!
//! **Steps past 10 ms (18 Dec 2026).** Under the step-size control
//! `numerics.max_step` may be up to 0.1 s ([`MAX_CONTROLLED_STEP`]; with
//! fixed steps it stays at most 10 ms, [`MAX_FIXED_STEP`], and the presets
//! keep 10 ms). An internal step never crosses a communication point, so a
//! larger bound matters only at communication steps above 10 ms: there the
//! control grows its steps as far as its estimate lets it. At calls of
//! 10 ms or less every `max_step ≥ 10 ms` gives the same run bit for bit
//! (the Jacobian is reused while the proposal is at least 10 ms,
//! `REUSE_STEP`). Measured on MER from rest at 2 rad/s, 100 ms calls,
//! `max_step` 50 / 100 ms against 10 ms (`tests/step_control.rs`,
//! `tests/test_long_steps.py`; model output):
//! - flat: 294 / 202 internal steps in 10 s against 1069, most of them in
//!   the first second while the wheels spin up (from 2 s on one step per
//!   call); the distance within 0.03 % of fixed 1 ms steps (asserted), the six wheel
//!   loads within 3.7 % of the mean wheel load as with 10 ms (their largest
//!   difference falls in the first 0.1 s); 3.4× fewer instructions per run
//!   through the FMU at 100 ms (33.0 → 9.7 M);
//! - 2 cm / 1 m sinusoid: 301 / 253 steps against 1071, the distance within
//!   0.011 %, the pitch rate 1.3e-3 / 3.1e-3 rad/s off; but the wheel loads
//!   shift: 4.6 % at 20 ms, 16 % at 50 ms, 57 % at 100 ms of the mean wheel
//!   load (3.7 % at 10 ms). The load sharing between the wheels lags the
//!   waves, an error in the stiff contact modes that the estimate's filter
//!   `A⁻¹ M e` leaves out by design (tightening `rtol` to 1e-6 does not
//!   change it): past 20 ms, use it on smooth ground or for the chassis
//!   motion only, or turn on the curvature limit (below);
//! - the robustness sweep (`examples/robustness.rs` with
//!   `ROBUSTNESS_CALL=0.1`, 9 × 72 runs of 40 s): tip-overs
//!   (Pacejka / Coulomb / Bekker–Wong) MER 0/0/0 at every bound, Tohoku
//!   7/3/4 (50 ms) and 6/4/4 (100 ms) against 7/2/4 at 10 ms with the same
//!   calls and 6/3/4 at 10 ms calls, ED4060 0/2/0 and 0/3/0 against 0/3/0;
//!   every failure a tip-over of a steered run on the roughest waves.
//!
//! **The curvature limit, `numerics.load_tolerance` (18 Dec 2026, off by
//! default).** Why the loads shift on the waves: the step is linear in the
//! coordinates, so it moves each wheel as if the ground were the plane
//! tangent at the step's start, and misses the penetration the ground's
//! curvature adds over the step, `½ θ |Δc_t|` to second order (θ the angle
//! the contact's ground normal turns, `Δc_t` the wheel centre's travel along
//! the ground; the distance from a curved surface has the curvature of its
//! offset `κ / (1 + κD)` across the surface, and θ = `κ |Δc_t| / (1 + κD)`).
//! The compliance's stiffness turns that miss into a load error at every
//! step's end, about `k ½ θ |Δc_t|`: on the 2 cm / 1 m sinusoid at 0.25 m/s,
//! up to 0.24 mm at 100 ms steps, 44 % of MER's 0.54 mm static compression
//! (107 N per wheel at 2·10⁵ N/m; the 57 % above), `∝ h²`: 11 % at 50 ms
//! (measured 16 %). The estimate `½ θ |Δc_t|` of the
//! last accepted step, divided by the larger of the contact's penetration
//! and the mean penetration, is known at the next step's start from the two
//! evaluations' normals and wheel centres (kept in
//! [`StepControl::step_geometry`], empty while the limit is off); with
//! `load_tolerance > 0` the control caps the next step at
//! `0.9 h √(tol / defect)`. It limits the steps that follow, not the one that
//! found the miss. Checked against the miss computed from the ground itself
//! (the depth at the moved state minus the tangent-plane prediction): within
//! 0.2–1.1 % at 5–25 mm of travel (unit test
//! `the_curvature_defect_is_the_penetration_the_linearization_misses`).
//! Measured at 100 ms calls, `max_step` 100 ms (MER from rest, 2 rad/s;
//! `examples/load_tolerance.rs`, `tests/step_control.rs`,
//! `tests/test_long_steps.py`; model output):
//! - 2 cm / 1 m sinusoid, tolerance 0.02: the wheel loads within 3.4–3.7 % of
//!   fixed 1 ms steps (57 % without it; 3.7 % at the 10 ms bound) in 652–667
//!   internal steps (1071–1083 at the 10 ms bound); 0.05: 6.6–6.8 % in
//!   495–510 steps;
//! - flat ground: no curvature, the run is bit for bit the one without it;
//! - the shipped 2 cm map (bilinear cells; Pacejka, 20 s at 2 rad/s): wheel
//!   loads off fixed 1 ms steps by at most / at the 95th percentile 81 / 21 %
//!   without the limit, 54 / 3.8 % with 0.02 (the 10 ms bound: 31 / 1.8 %);
//!   between cells the normal turns at a kink, where the miss grows with the
//!   step rather than its square, so the limit holds less well there;
//! - the robustness sweep at 100 ms calls (`ROBUSTNESS_LOAD_TOLERANCE=0.02`):
//!   tip-overs (Pacejka / Coulomb / Bekker–Wong) MER 0/0/0, Tohoku 5/2/4,
//!   ED4060 0/2/0, against 0/0/0, 6/4/4 and 0/3/0 without it.
//!
//! It stays off by default: at the presets' 10 ms bound it would change, and
//! slow, the runs on short, steep waves, where the wheels hop and no
//! pointwise load comparison with a fine run holds anyway. The Tohoku on the
//! 2 cm / 0.3 m sinusoid at 4 rad/s and 10 ms calls, tolerance 0.05: 18 %
//! (Pacejka) and 16 % (Coulomb) more steps; its loads differ from fixed 1 ms
//! steps by 262 % and 26 % without the limit, 306 % and 24 % with it. The
//! robustness sweep at 0.05 (Pacejka): MER 0 tip-overs as without, the mean
//! step 4.40 → 4.26 ms; ED4060 0 as without, 4.04 → 3.75 ms; Tohoku 7
//! against 6, 1.42 → 1.37 ms. On the MER and ED4060 presets' other rtf
//! cases (flat, 5 cm / 1 m sinusoid) it does not bind at 10 ms: the same
//! runs bit for bit.
//!
//! # Use
//! ```text
//! let params = RoverParams::from_toml_str(include_str!("../../../models/rover/tohoku.toml"))?;
//! let rover = Rover::new(params, Box::new(my_contact_model), Box::new(Profile::flat(0.0)?))?;
//! let mut state = rover.initial_state(0.0, 0.0, 0.0)?;
//! rover.step(&mut state, &RoverInput::default(), 0.01)?;
//! let out = rover.outputs(&state, &RoverInput::default())?;
//! ```
#![forbid(unsafe_code)]

pub mod equilibrium;
mod ground;
mod kin;
mod model;
pub mod ode;
pub mod params;
pub mod ruts;
mod statics;
pub mod wall_climb;

pub use kin::{I_BOGIE, I_DELTA, I_SPIN, LevelSide, NDOF, level_side};
pub use model::{
    JacobianCache, KeptIteration, Rover, RoverInput, RoverOutputs, RoverState, STEERED_WHEELS,
    Shared, SoilIds, StepControl, WHEEL_NAMES, WheelOutput,
};
pub use params::{
    Differential, DriveMode, MAX_CONTROLLED_STEP, MAX_FIXED_STEP, RockerWheel, RoverParams,
};
pub use ruts::{RutMemory, RutTile, TILE as RUT_TILE};
pub use statics::{quasi_static_normal_forces, static_normal_forces};

/// Why a rover operation failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RoverError {
    /// |roll| or |pitch| exceeded `limits.max_tilt`.
    #[error("rover tipped over at t = {time} s (roll {roll} rad, pitch {pitch} rad)")]
    TippedOver {
        /// Time of the step that tipped, s.
        time: f64,
        /// Roll, rad.
        roll: f64,
        /// Pitch, rad.
        pitch: f64,
    },
    /// A state variable became NaN or infinite.
    #[error("non-finite {what} at t = {time} s")]
    NonFinite {
        /// Time of the last good state, s.
        time: f64,
        /// What became non-finite.
        what: String,
    },
    /// A parameter is outside its physical range.
    #[error("rover parameter {name} = {value} is out of range: {rule}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        rule: &'static str,
    },
    /// An input is unusable.
    #[error("rover input {name} = {value} is invalid: {rule}")]
    InvalidInput {
        /// Input name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The rule it broke.
        rule: &'static str,
    },
    /// A communication step that is not finite and positive.
    #[error("invalid step size h = {h} s (must be finite and > 0)")]
    InvalidStep {
        /// The step given.
        h: f64,
    },
    /// The step-size control asked for a step below `numerics.min_step`.
    #[error(
        "internal step size {h} s below numerics.min_step = {min_step} s at t = {time} s (the error control cannot meet its tolerances; raise numerics.rtol / atol_* or lower min_step)"
    )]
    StepTooSmall {
        /// Time of the last accepted state, s.
        time: f64,
        /// The step the control asked for, s.
        h: f64,
        /// `numerics.min_step`, s.
        min_step: f64,
    },
    /// The parameter text is not valid TOML for [`RoverParams`].
    #[error("rover parameter file: {0}")]
    Toml(String),
    /// The contact model failed.
    #[error(transparent)]
    Contact(#[from] contact::ContactError),
    /// No static equilibrium was found for the initial placement.
    #[error("no static equilibrium found for the rover placed at x = {x} m, y = {y} m")]
    NoEquilibrium {
        /// Requested x, m.
        x: f64,
        /// Requested y, m.
        y: f64,
    },
}

//! Allocation of the traction force `T` (seed 000, "Force analysis") to the
//! six wheel torques.
//!
//! Seed 000's partial dynamic model has the wheels' traction along `x` as
//! `Σ (τ_i / r) cos α_i` (α_i the contact angles, `T_i = τ_i / r` assuming no
//! slip). We take the minimum-norm torques meeting `Σ (τ_i/r) cos α_i = T`:
//! `τ_i = r T cos α_i / Σ_j cos² α_j` (the Moore–Penrose solution of one
//! linear equation). On flat ground (`α_i = 0`) this is the equal split
//! `τ_i = T r / 6` of the product's Python double-PID. Each torque is then
//! saturated to `|τ_i| ≤ τ_sat,i` (seed 000: `|r T_i| ≤ τ_sat`); the shortfall
//! of the saturated sum is reported by the feasibility check, not
//! redistributed.

/// Minimum-norm wheel torques for the traction `t_x` (N) with wheel radius
/// `r` (m) and contact angles `alpha` (rad).
pub fn allocate(t_x: f64, r: f64, alpha: &[f64; 6]) -> [f64; 6] {
    let c = alpha.map(f64::cos);
    let s: f64 = c.iter().map(|c| c * c).sum();
    if s < 1e-9 {
        // every contact normal horizontal: no torque gives traction along x
        return [0.0; 6];
    }
    c.map(|ci| r * t_x * ci / s)
}

/// The traction along `x` of the torques `tau`: `Σ (τ_i / r) cos α_i`.
pub fn traction_of(tau: &[f64; 6], r: f64, alpha: &[f64; 6]) -> f64 {
    tau.iter().zip(alpha).map(|(t, a)| t / r * a.cos()).sum()
}

/// Each torque saturated to `±limit_i`.
pub fn saturate(tau: &[f64; 6], limit: &[f64; 6]) -> [f64; 6] {
    std::array::from_fn(|i| tau[i].clamp(-limit[i], limit[i]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn flat_ground_is_the_equal_split() {
        let tau = allocate(120.0, 0.125, &[0.0; 6]);
        for t in tau {
            assert_relative_eq!(t, 120.0 * 0.125 / 6.0, max_relative = 1e-12);
        }
    }

    #[test]
    fn contact_angles_give_the_minimum_norm_split_that_meets_the_sum() {
        let alpha = [0.3, -0.1, 0.0, 0.5, 0.2, -0.4];
        let (t, r) = (80.0, 0.2);
        let tau = allocate(t, r, &alpha);
        assert_relative_eq!(traction_of(&tau, r, &alpha), t, max_relative = 1e-12);
        // minimum norm: any other solution tau + n with n in the null space
        // of the constraint (n . cos alpha = 0) is longer
        let c = alpha.map(f64::cos);
        let n = [c[1], -c[0], 0.0, 0.0, 0.0, 0.0];
        let norm = |v: &[f64; 6]| v.iter().map(|x| x * x).sum::<f64>();
        for eps in [-0.5, 0.1, 2.0] {
            let other: [f64; 6] = std::array::from_fn(|i| tau[i] + eps * n[i]);
            assert_relative_eq!(traction_of(&other, r, &alpha), t, max_relative = 1e-12);
            assert!(norm(&other) > norm(&tau));
        }
    }

    #[test]
    fn saturation_clips_each_wheel() {
        let tau = saturate(&[50.0, -50.0, 10.0, 0.0, 39.0, -41.0], &[40.0; 6]);
        assert_eq!(tau, [40.0, -40.0, 10.0, 0.0, 39.0, -40.0]);
    }
}

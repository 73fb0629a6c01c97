//! The trapezoidal move of seed 000 ("Operating modes and simulations": a
//! position move with bounded speed and acceleration): accelerate at `a` to
//! `v_max`, cruise, decelerate at `a` to rest at the distance `d`; a
//! triangle when `d < v_max² / a`. A negative distance moves backwards
//! (mirror image).

/// Position and velocity reference `(x_ref, v_ref)` at time `t ≥ 0` after
/// the start, for the distance `d` (m), top speed `v_max > 0` (m/s) and
/// acceleration `accel > 0` (m/s²).
pub fn trapezoid(t: f64, d: f64, v_max: f64, accel: f64) -> (f64, f64) {
    let sign = if d < 0.0 { -1.0 } else { 1.0 };
    let d = d.abs();
    let (t_acc, v_top) = {
        let t_acc = v_max / accel;
        if accel * t_acc * t_acc > d {
            let t_acc = (d / accel).sqrt();
            (t_acc, accel * t_acc)
        } else {
            (t_acc, v_max)
        }
    };
    let d_acc = 0.5 * accel * t_acc * t_acc;
    let t_cruise = if v_top > 0.0 {
        (d - 2.0 * d_acc) / v_top
    } else {
        0.0
    };
    let t_end = 2.0 * t_acc + t_cruise;
    let t = t.max(0.0);
    let (x, v) = if t < t_acc {
        (0.5 * accel * t * t, accel * t)
    } else if t < t_acc + t_cruise {
        (d_acc + v_top * (t - t_acc), v_top)
    } else if t < t_end {
        let r = t_end - t;
        (d - 0.5 * accel * r * r, accel * r)
    } else {
        (d, 0.0)
    };
    (sign * x, sign * v)
}

/// Duration of the move of [`trapezoid`], s.
pub fn trapezoid_duration(d: f64, v_max: f64, accel: f64) -> f64 {
    let d = d.abs();
    let t_acc = v_max / accel;
    if accel * t_acc * t_acc > d {
        2.0 * (d / accel).sqrt()
    } else {
        2.0 * t_acc + (d - accel * t_acc * t_acc) / v_max
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn the_default_move_has_the_closed_form_phases() {
        // 5 m at 0.3 m/s, 0.2 m/s^2: 1.5 s ramps of 0.225 m, 4.55 m cruise.
        let (d, v, a) = (5.0, 0.3, 0.2);
        let t_end = 1.5 * 2.0 + 4.55 / 0.3;
        assert_relative_eq!(trapezoid_duration(d, v, a), t_end, max_relative = 1e-12);
        assert_relative_eq!(trapezoid(1.0, d, v, a).0, 0.1, max_relative = 1e-12);
        assert_relative_eq!(trapezoid(1.5, d, v, a).1, 0.3, max_relative = 1e-12);
        assert_relative_eq!(
            trapezoid(10.0, d, v, a).0,
            0.225 + 0.3 * 8.5,
            max_relative = 1e-12
        );
        assert_eq!(trapezoid(t_end + 1.0, d, v, a), (5.0, 0.0));
        assert_relative_eq!(
            trapezoid(t_end - 0.5, d, v, a).0,
            5.0 - 0.1 * 0.25,
            max_relative = 1e-12
        );
    }

    #[test]
    fn a_short_move_is_a_triangle_and_a_negative_one_goes_back() {
        let (x, v) = trapezoid(1.0, 0.2, 0.3, 0.2);
        assert_relative_eq!(x, 0.1, max_relative = 1e-12);
        assert_relative_eq!(v, 0.2, max_relative = 1e-12); // the peak of the triangle
        assert_eq!(trapezoid(3.0, -0.2, 0.3, 0.2), (-0.2, -0.0));
    }
}

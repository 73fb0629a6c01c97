//! Profile equations against closed forms, and parameter validation.

use approx::assert_relative_eq;
use terrain::{Profile, Terrain, TerrainError, normal_from_gradient, parse_profile_csv};

/// Central-difference slope, to check analytic gradients.
fn fd_slope(t: &dyn Terrain, x: f64, y: f64) -> f64 {
    let h = 1e-6;
    (t.height(x + h, y) - t.height(x - h, y)) / (2.0 * h)
}

#[test]
fn slope_height_is_tan_angle_times_distance() {
    let p = Profile::slope(20f64.to_radians(), 1.0).unwrap();
    assert_eq!(p.height(0.5, 0.0), 0.0);
    assert_relative_eq!(
        p.height(3.0, 0.0),
        2.0 * 20f64.to_radians().tan(),
        epsilon = 1e-12
    );
    let n = p.normal(3.0, 0.0);
    // normal tilted back by the slope angle
    assert_relative_eq!(n[2], 20f64.to_radians().cos(), epsilon = 1e-12);
    assert_relative_eq!(n[0], -20f64.to_radians().sin(), epsilon = 1e-12);
}

#[test]
fn step_reaches_its_height_within_the_edge_width() {
    let p = Profile::step(0.07, 2.0).unwrap();
    assert_eq!(p.height(1.998, 0.3), 0.0);
    assert_eq!(p.height(2.0, 0.3), 0.07);
    assert_relative_eq!(p.height(1.9995, 0.3), 0.035, epsilon = 1e-12);
    // the face is steeper than 89 degrees
    assert!(p.gradient(1.9995, 0.0).0.atan() > 89f64.to_radians());
}

#[test]
fn wall_face_normal_is_nearly_horizontal() {
    let p = Profile::wall(3.0, 0.0).unwrap();
    let n = p.normal(-0.0005, 0.0);
    assert!(n[0] < -0.9999 && n[2] < 1e-3, "{n:?}");
}

#[test]
fn bump_peaks_at_its_height_and_has_continuous_slope() {
    let p = Profile::bump(0.045, 0.2, 1.0).unwrap();
    assert_relative_eq!(p.height(1.0, 0.0), 0.045, epsilon = 1e-15);
    assert_eq!(p.height(0.89, 0.0), 0.0);
    assert_eq!(p.gradient(0.89, 0.0).0.abs(), 0.0);
    // at the base the slope vanishes continuously
    assert!(p.gradient(0.9 + 1e-9, 0.0).0.abs() < 1e-6);
    for x in [0.93, 0.97, 1.02, 1.07] {
        assert_relative_eq!(p.gradient(x, 0.0).0, fd_slope(&p, x, 0.0), epsilon = 1e-6);
    }
    // rising before the crest, falling after it
    assert!(p.gradient(0.95, 0.0).0 > 0.0 && p.gradient(1.05, 0.0).0 < 0.0);
}

#[test]
fn sinusoid_matches_its_closed_form() {
    let p = Profile::sinusoid(0.02, 0.5).unwrap();
    assert_relative_eq!(p.height(0.125, 0.0), 0.02, epsilon = 1e-15);
    assert_relative_eq!(
        p.gradient(0.0, 0.0).0,
        0.02 * 2.0 * std::f64::consts::PI / 0.5,
        epsilon = 1e-12
    );
}

#[test]
fn increasing_slope_inclination_grows_linearly_then_caps() {
    let rate = 0.5; // rad/m
    let p = Profile::increasing_slope(1.0, rate, 30f64.to_radians()).unwrap();
    assert_eq!(p.height(0.89, 0.0), 0.0);
    for s in [0.1, 0.5, 1.0] {
        let angle = p.gradient(1.0 + s, 0.0).0.atan();
        assert_relative_eq!(angle, rate * s, epsilon = 1e-12);
        assert_relative_eq!(
            p.gradient(1.0 + s, 0.0).0,
            fd_slope(&p, 1.0 + s, 0.0),
            epsilon = 1e-6
        );
    }
    // cap reached at s = 30deg / 0.5 = 1.047 m
    assert_relative_eq!(
        p.gradient(3.0, 0.0).0.atan(),
        30f64.to_radians(),
        epsilon = 1e-12
    );
    // height continuous across the cap
    let s_cap = 30f64.to_radians() / rate;
    assert_relative_eq!(
        p.height(1.0 + s_cap - 1e-9, 0.0),
        p.height(1.0 + s_cap + 1e-9, 0.0),
        epsilon = 1e-8
    );
}

#[test]
fn split_gives_each_side_its_own_profile() {
    let p = Profile::split(
        Profile::bump(0.1, 0.4, 1.0).unwrap(),
        Profile::flat(0.0).unwrap(),
    )
    .unwrap();
    assert_relative_eq!(p.height(1.0, 0.5), 0.1);
    assert_eq!(p.height(1.0, -0.5), 0.0);
}

#[test]
fn normal_is_unit_and_perpendicular_to_the_surface() {
    let n = normal_from_gradient(0.3, -0.2);
    assert_relative_eq!(
        n[0] * n[0] + n[1] * n[1] + n[2] * n[2],
        1.0,
        epsilon = 1e-15
    );
    // tangent vectors (1,0,gx) and (0,1,gy) are perpendicular to n
    assert_relative_eq!(n[0] + 0.3 * n[2], 0.0, epsilon = 1e-15);
    assert_relative_eq!(n[1] - 0.2 * n[2], 0.0, epsilon = 1e-15);
}

#[test]
fn csv_profile_interpolates_linearly_and_extrapolates_flat() {
    let text = "# a ramp\nx,z\n0.0, 0.0\n1.0, 0.1\n2.0, 0.1\n";
    let p = parse_profile_csv(text).unwrap();
    assert_relative_eq!(p.height(0.5, 0.0), 0.05, epsilon = 1e-15);
    assert_relative_eq!(p.gradient(0.5, 0.0).0, 0.1, epsilon = 1e-15);
    assert_eq!(p.height(-1.0, 0.0), 0.0);
    assert_eq!(p.height(5.0, 0.0), 0.1);
}

#[test]
fn csv_errors_name_the_line() {
    let err = parse_profile_csv("x,z\n0,0\n1,0.1\n1,0.2\n").unwrap_err();
    assert!(matches!(err, TerrainError::Csv { line: 4, .. }), "{err}");
    assert!(err.to_string().contains("strictly increasing"), "{err}");
    let err = parse_profile_csv("0,0\n1,abc\n").unwrap_err();
    assert!(matches!(err, TerrainError::Csv { line: 2, .. }), "{err}");
    assert!(err.to_string().contains("'abc'"), "{err}");
    let err = parse_profile_csv("0,0,3\n").unwrap_err();
    assert!(matches!(err, TerrainError::Csv { line: 1, .. }), "{err}");
    assert!(parse_profile_csv("x,z\n0,0\n").is_err());
}

#[test]
fn non_physical_parameters_are_refused_with_name_value_and_range() {
    let err = Profile::slope(2.0, 0.0).unwrap_err();
    assert!(err.to_string().contains("angle = 2"), "{err}");
    assert!(err.to_string().contains("pi/2"), "{err}");
    assert!(Profile::bump(-0.1, 0.2, 0.0).is_err());
    assert!(Profile::bump(0.1, 0.0, 0.0).is_err());
    assert!(Profile::wall(0.0, 0.0).is_err());
    assert!(Profile::sinusoid(0.1, 0.0).is_err());
    assert!(Profile::increasing_slope(0.0, 0.1, 1.6).is_err());
    assert!(Profile::step(f64::NAN, 0.0).is_err());
    assert!(Profile::piecewise(vec![0.0, 0.0], vec![0.0, 1.0]).is_err());
}

#[test]
fn profiles_deserialize_from_toml() {
    let p: Profile = toml::from_str("kind = \"step\"\nheight = 0.07\nx = 1.5\n").unwrap();
    p.validate().unwrap();
    assert_eq!(p, Profile::step(0.07, 1.5).unwrap());
}

#[test]
fn height_fast_path_agrees_with_the_slope_evaluation() {
    // the height-only path and the height+slope path give the same height
    let profiles = [
        Profile::sinusoid(0.02, 0.3).unwrap(),
        Profile::bump(0.05, 0.2, 1.0).unwrap(),
        Profile::split(
            Profile::sinusoid(0.01, 0.5).unwrap(),
            Profile::bump(0.05, 0.2, 1.0).unwrap(),
        )
        .unwrap(),
    ];
    for p in &profiles {
        for i in 0..200 {
            let x = 0.8 + 0.002 * i as f64;
            for y in [-0.2, 0.2] {
                let h = p.height(x, y);
                // integrate the slope from x - 1e-6 to x: consistent to O(h^2)
                let h_prev = p.height(x - 1e-6, y);
                assert!(
                    (h - h_prev - 1e-6 * p.gradient(x, y).0).abs() < 1e-9,
                    "{p:?} at {x}"
                );
            }
        }
    }
}

/// `flat_height` (the contact search's fast path) claims a plane only where
/// the height and gradient say so: flat ground and a split of two equal flat
/// sides; every other profile, and unequal flat sides, answer `None`.
#[test]
fn flat_height_is_claimed_only_by_horizontal_planes() {
    let flat = Profile::flat(-0.2).unwrap();
    let split_equal = Profile::split(flat.clone(), Profile::flat(-0.2).unwrap()).unwrap();
    for t in [&flat, &split_equal] {
        assert_eq!(t.flat_height(), Some(-0.2));
        for k in 0..50 {
            let (x, y) = (k as f64 * 0.37 - 9.0, k as f64 * 0.11 - 2.5);
            assert_eq!(t.height(x, y), -0.2);
            assert_eq!(t.gradient(x, y), (0.0, 0.0));
            assert_eq!(fd_slope(t, x, y), 0.0);
        }
    }
    let not_flat = [
        Profile::split(flat.clone(), Profile::flat(0.1).unwrap()).unwrap(),
        Profile::sinusoid(0.02, 0.3).unwrap(),
        Profile::slope(0.1, 1.0).unwrap(),
        Profile::step(0.07, 1.0).unwrap(),
        Profile::bump(0.07, 0.5, 1.0).unwrap(),
    ];
    for t in &not_flat {
        assert_eq!(t.flat_height(), None, "{t:?}");
    }
}

/// `Profile::height_and_gradient` (one evaluation of the profile) gives
/// `height` and `gradient` bit for bit, for every kind of profile, at the
/// pieces' ends and between, on both sides of a split, and at NaN.
#[test]
fn a_profiles_height_and_gradient_are_height_and_gradient_bit_for_bit() {
    use terrain::{Profile, Terrain};
    let profiles = [
        Profile::flat(0.3).unwrap(),
        Profile::slope(0.2, 1.0).unwrap(),
        Profile::step(0.1, 2.0).unwrap(),
        Profile::wall(0.5, 2.0).unwrap(),
        Profile::bump(0.07, 0.4, 1.5).unwrap(),
        Profile::sinusoid(0.02, 1.0).unwrap(),
        Profile::sinusoid(0.05, 0.3).unwrap(),
        Profile::increasing_slope(0.5, 0.3, 0.4).unwrap(),
        Profile::piecewise(vec![0.0, 1.0, 2.5], vec![0.0, 0.2, -0.1]).unwrap(),
        Profile::split(
            Profile::sinusoid(0.03, 0.7).unwrap(),
            Profile::bump(0.05, 0.5, 1.0).unwrap(),
        )
        .unwrap(),
    ];
    let mut n = 0;
    for p in &profiles {
        let xs =
            (0..4001)
                .map(|i| -3.0 + 0.00173 * i as f64)
                .chain([1.0, 1.3, 1.7, 2.0, 2.5, f64::NAN]);
        for x in xs {
            for y in [-0.4, 0.0, 0.25] {
                let (z, (gx, gy)) = p.height_and_gradient(x, y);
                let (gx2, gy2) = p.gradient(x, y);
                assert_eq!(
                    [z.to_bits(), gx.to_bits(), gy.to_bits()],
                    [p.height(x, y).to_bits(), gx2.to_bits(), gy2.to_bits()],
                    "{p:?} at ({x}, {y})"
                );
                n += 1;
            }
        }
    }
    assert_eq!(n, 10 * 4007 * 3);
}

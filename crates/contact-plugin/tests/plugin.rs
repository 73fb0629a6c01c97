//! Loads real shared libraries through the C ABI.
//!
//! * The Rust example plugin (`crates/contact-plugin-example`) is built by
//!   the test itself with the cargo that runs the tests, in the same profile,
//!   into a separate target directory (`<target>/contact-plugin-tests`), so
//!   the nested build never waits on the lock of the outer `cargo test`.
//! * The C example (`c-example/linear_slip_rr.c`) and the fixtures
//!   (`tests/fixture_plugin.c`: layouts and bad plugins; `tests/fixture_faulty.c`:
//!   bad output on demand) are compiled with the C compiler (`$CC`, default
//!   `cc`) against `include/rover_contact.h`, which also proves the header
//!   is valid C99 (`-Wall -Wextra -Werror -pedantic`).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use approx::assert_relative_eq;
use contact::{ContactError, ContactInput, ContactModel, ContactOutput, Support};
use contact_plugin::{
    ABI_VERSION, PluginContact, PluginError, PluginLibrary, library_file_name, resolve_library,
};

fn manifest_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `target/<profile>` of the running test executable (`…/<profile>/deps/x`).
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("current_exe");
    exe.parent()
        .and_then(Path::parent)
        .expect("test executable lives in <target>/<profile>/deps")
        .to_path_buf()
}

/// Builds (once per test run) and returns the example plugin's path.
fn example_plugin() -> &'static Path {
    static PATH: OnceLock<PathBuf> = OnceLock::new();
    PATH.get_or_init(|| {
        let profile_dir = profile_dir();
        let profile = match profile_dir.file_name().and_then(|n| n.to_str()) {
            Some("debug") => "dev".to_owned(),
            Some(other) => other.to_owned(),
            None => panic!("cannot tell the profile from {}", profile_dir.display()),
        };
        let target = profile_dir
            .parent()
            .expect("<target>/<profile>")
            .join("contact-plugin-tests");
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
        let status = Command::new(cargo)
            .current_dir(manifest_dir())
            .args([
                "build",
                "-p",
                "contact-plugin-example",
                "--profile",
                &profile,
            ])
            .arg("--target-dir")
            .arg(&target)
            .status()
            .expect("run cargo build for the example plugin");
        assert!(status.success(), "building contact-plugin-example failed");
        let dir = target.join(profile_dir.file_name().unwrap());
        let file = format!(
            "{}contact_plugin_example{}",
            std::env::consts::DLL_PREFIX,
            std::env::consts::DLL_SUFFIX
        );
        let path = dir.join(file);
        assert!(path.is_file(), "{} was not produced", path.display());
        path
    })
}

/// Compiles `source` (relative to the crate) with the given `-D` flags
/// into `dir` as the library `name`.
fn compile_c(dir: &Path, name: &str, source: &str, defines: &[&str]) -> PathBuf {
    let out = dir.join(library_file_name(name));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_owned());
    let mut cmd = Command::new(&cc);
    cmd.args([
        "-std=c99",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-pedantic",
        "-shared",
        "-fPIC",
    ])
    .arg("-I")
    .arg(manifest_dir().join("include"))
    .arg(manifest_dir().join(source))
    .arg("-lm")
    .arg("-o")
    .arg(&out);
    for d in defines {
        cmd.arg(format!("-D{d}"));
    }
    let status = cmd
        .status()
        .unwrap_or_else(|e| panic!("cannot run the C compiler '{cc}': {e}"));
    assert!(
        status.success(),
        "compiling {source} with {defines:?} failed"
    );
    out
}

/// The layout/bad-plugin fixture with the given `-D` flags.
fn c_plugin(dir: &Path, name: &str, defines: &[&str]) -> PathBuf {
    compile_c(dir, name, "tests/fixture_plugin.c", defines)
}

/// The C example plugin, built once per test run.
fn c_example() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    static PATH: OnceLock<PathBuf> = OnceLock::new();
    PATH.get_or_init(|| {
        let dir = DIR.get_or_init(|| tempfile::tempdir().unwrap());
        compile_c(
            dir.path(),
            "contact_plugin_c_example",
            "c-example/linear_slip_rr.c",
            &[],
        )
    })
}

/// The faulty-output fixture, built once per test run.
fn faulty() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    static PATH: OnceLock<PathBuf> = OnceLock::new();
    PATH.get_or_init(|| {
        let dir = DIR.get_or_init(|| tempfile::tempdir().unwrap());
        compile_c(dir.path(), "faulty", "tests/fixture_faulty.c", &[])
    })
}

/// Kw, Dw, Cσ, Cα, μ of the example plugin (not its defaults).
const EXAMPLE: [f64; 5] = [1.0e5, 1.0e3, 5.0, 4.0, 0.6];

fn wheel(omega: f64, v_x: f64, v_y: f64, support: Support) -> ContactInput {
    ContactInput {
        radius: 0.1,
        width: 0.05,
        omega,
        v_x,
        v_y,
        support,
    }
}

#[test]
fn example_plugin_follows_the_linear_slip_law() {
    let model = PluginContact::load(example_plugin(), &EXAMPLE).unwrap();
    assert_eq!(model.name(), "linear-slip");
    // rω = 1.0, v = 0.98 → σ = 0.02 → Fx = Fn·5·0.02
    let out = model
        .evaluate(&wheel(10.0, 0.98, 0.01, Support::Load(100.0)))
        .unwrap();
    assert_eq!(out.normal_force, 100.0);
    assert_relative_eq!(out.longitudinal_force, 100.0 * 5.0 * 0.02, epsilon = 1e-9);
    assert_relative_eq!(
        out.resistance_torque,
        out.longitudinal_force * 0.1,
        epsilon = 1e-12
    );
    let alpha = 0.01f64.atan2(0.98);
    assert_relative_eq!(out.lateral_force, -100.0 * 4.0 * alpha, epsilon = 1e-9);
    assert_eq!(out.sinkage, 0.0);
}

#[test]
fn example_plugin_traction_saturates_at_the_friction_limit() {
    let model = PluginContact::load(example_plugin(), &EXAMPLE).unwrap();
    // σ = 0.5: 5·0.5 = 2.5 > μ = 0.6
    let out = model
        .evaluate(&wheel(10.0, 0.5, 0.0, Support::Load(100.0)))
        .unwrap();
    assert_relative_eq!(out.longitudinal_force, 60.0, epsilon = 1e-12);
    let out = model
        .evaluate(&wheel(0.0, 0.5, 0.0, Support::Load(100.0)))
        .unwrap();
    assert_relative_eq!(out.longitudinal_force, -60.0, epsilon = 1e-12);
}

#[test]
fn example_plugin_normal_force_is_a_spring_damper() {
    let model = PluginContact::load(example_plugin(), &EXAMPLE).unwrap();
    let out = model
        .evaluate(&wheel(
            0.0,
            0.0,
            0.0,
            Support::Penetration {
                depth: 1e-3,
                rate: 0.01,
            },
        ))
        .unwrap();
    assert_relative_eq!(out.normal_force, 1e5 * 1e-3 + 1e3 * 0.01, epsilon = 1e-9);
    let above = model
        .evaluate(&wheel(
            0.0,
            1.0,
            0.0,
            Support::Penetration {
                depth: -1e-3,
                rate: 0.0,
            },
        ))
        .unwrap();
    assert_eq!(above.normal_force, 0.0);
    assert_eq!(above.longitudinal_force, 0.0);
}

#[test]
fn plugin_model_is_shareable_between_threads() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<PluginContact>();
    let model = PluginContact::load(example_plugin(), &EXAMPLE).unwrap();
    let boxed: Box<dyn ContactModel> = Box::new(model);
    let input = wheel(10.0, 0.98, 0.0, Support::Load(50.0));
    let expected = boxed.evaluate(&input).unwrap();
    std::thread::scope(|s| {
        for _ in 0..4 {
            s.spawn(|| {
                for _ in 0..1000 {
                    assert_eq!(boxed.evaluate(&input).unwrap(), expected);
                }
            });
        }
    });
}

#[test]
fn the_host_refuses_values_outside_the_declared_ranges_before_create() {
    let mut bad = EXAMPLE;
    bad[0] = -1.0;
    bad[4] = 11.0;
    let err = PluginContact::load(example_plugin(), &bad).unwrap_err();
    let PluginError::BadParameters { model, message, .. } = &err else {
        panic!("expected BadParameters, got {err}");
    };
    assert_eq!(model, "linear-slip");
    assert_eq!(
        message,
        "parameter 0, normal_stiffness [N/m] = -1 is outside the declared range [1, 1000000000] \
         (the plugin's default is 200000); parameter 4, friction [1] = 11 is outside the declared \
         range [0, 10] (the plugin's default is 0.6)"
    );
    let err = PluginContact::load(example_plugin(), &[1.0e5, f64::NAN, 5.0, 4.0, 0.6]).unwrap_err();
    assert!(
        err.to_string().contains("normal_damping [N.s/m] = NaN"),
        "{err}"
    );
}

#[test]
fn the_host_refuses_a_wrong_number_of_parameters_naming_the_declared_ones() {
    for n in [0, 4, 6] {
        let err = PluginContact::load(example_plugin(), &vec![1.0; n]).unwrap_err();
        assert_eq!(
            err.to_string(),
            format!(
                "contact plugin 'linear-slip' ('{}'): it declares 5 parameters (normal_stiffness, \
                 normal_damping, slip_stiffness, cornering_stiffness, friction), {n} were given",
                example_plugin().display()
            )
        );
    }
}

#[test]
fn both_examples_declare_the_same_five_parameters_and_the_c_one_adds_rolling_resistance() {
    let rust = PluginLibrary::open(example_plugin()).unwrap();
    let c = PluginLibrary::open(c_example()).unwrap();
    assert_eq!(rust.name(), "linear-slip");
    assert_eq!(c.name(), "linear-slip-rr");
    assert_eq!(rust.parameters().len(), 5);
    assert_eq!(c.parameters().len(), 6);
    // Two independent declarations (Rust consts, C static table) agree.
    assert_eq!(rust.parameters(), &c.parameters()[..5]);
    let rr = &c.parameters()[5];
    assert_eq!(
        (rr.name.as_str(), rr.unit.as_str()),
        ("rolling_resistance", "1")
    );
    assert_eq!((rr.default, rr.min, rr.max), (0.02, 0.0, 1.0));
    for p in rust.parameters() {
        assert!(p.accepts(p.default) && p.min <= p.max, "{p:?}");
        assert!(!p.description.is_empty(), "{p:?}");
    }
    // Each runs on its own declared defaults.
    let defaults = rust.defaults();
    assert_eq!(defaults, [2.0e5, 2.0e3, 5.0, 5.0, 0.6]);
    rust.instantiate(&defaults).unwrap();
    let cd = c.defaults();
    c.instantiate(&cd).unwrap();
}

/// Inputs over driving, braking, sliding backwards, side slip and both
/// support modes.
fn input_grid() -> Vec<ContactInput> {
    let mut grid = Vec::new();
    for omega in [-8.0, -0.3, 0.0, 0.05, 2.0, 9.5, 30.0] {
        for v_x in [-0.7, -0.01, 0.0, 0.2, 0.95, 2.5] {
            for v_y in [-0.2, 0.0, 0.03] {
                for support in [
                    Support::Load(87.5),
                    Support::Penetration {
                        depth: 8e-4,
                        rate: -0.01,
                    },
                    Support::Penetration {
                        depth: 2e-3,
                        rate: 0.05,
                    },
                ] {
                    grid.push(ContactInput {
                        radius: 0.13,
                        width: 0.16,
                        omega,
                        v_x,
                        v_y,
                        support,
                    });
                }
            }
        }
    }
    grid
}

#[test]
fn the_c_example_is_the_rust_law_plus_a_rolling_resistance_moment() {
    let rust = PluginContact::load(example_plugin(), &EXAMPLE).unwrap();
    let without = PluginContact::load(c_example(), &[EXAMPLE.as_slice(), &[0.0]].concat()).unwrap();
    let c_rr = 0.05;
    let with = PluginContact::load(c_example(), &[EXAMPLE.as_slice(), &[c_rr]].concat()).unwrap();
    for input in input_grid() {
        let r = rust.evaluate(&input).unwrap();
        let a = without.evaluate(&input).unwrap();
        let b = with.evaluate(&input).unwrap();
        for (x, y) in [
            (r.normal_force, a.normal_force),
            (r.longitudinal_force, a.longitudinal_force),
            (r.lateral_force, a.lateral_force),
            (r.resistance_torque, a.resistance_torque),
        ] {
            assert_relative_eq!(x, y, epsilon = 1e-12, max_relative = 1e-12);
        }
        let rolling =
            c_rr * b.normal_force * input.radius * (input.radius * input.omega / 0.01).tanh();
        assert_relative_eq!(
            b.resistance_torque,
            b.longitudinal_force * input.radius + rolling,
            epsilon = 1e-12,
            max_relative = 1e-12
        );
        assert_eq!(b.longitudinal_force, a.longitudinal_force);
    }
}

/// The power the wheel and vehicle put into the contact (header section 2).
fn contact_power(input: &ContactInput, out: &ContactOutput) -> f64 {
    out.resistance_torque * input.omega
        - out.longitudinal_force * input.v_x
        - out.lateral_force * input.v_y
}

#[test]
fn every_good_plugin_is_passive_and_the_torque_rule_breaker_is_not() {
    let good: [(&str, PluginContact); 3] = [
        (
            "rust example",
            PluginContact::load(example_plugin(), &EXAMPLE).unwrap(),
        ),
        (
            "c example",
            PluginContact::load(c_example(), &[EXAMPLE.as_slice(), &[0.03]].concat()).unwrap(),
        ),
        (
            "faulty fixture, fault 0",
            PluginContact::load(faulty(), &[2e5, 2e3, 0.5, 0.0, 0.0]).unwrap(),
        ),
    ];
    for (label, model) in &good {
        for input in input_grid() {
            let out = model.evaluate(&input).unwrap();
            let p = contact_power(&input, &out);
            assert!(
                p >= -1e-9,
                "{label}: contact power {p} W < 0 at {input:?} -> {out:?}"
            );
        }
    }
    // Fault 3 omits Fx*r: the same check must catch it.
    let breaker = PluginContact::load(faulty(), &[2e5, 2e3, 0.5, 3.0, 0.0]).unwrap();
    let worst = input_grid()
        .iter()
        .map(|i| contact_power(i, &breaker.evaluate(i).unwrap()))
        .fold(f64::INFINITY, f64::min);
    assert!(
        worst < -10.0,
        "the torque-rule breaker looks passive: {worst} W"
    );
}

#[test]
fn bad_output_from_a_plugin_is_a_plugin_error_naming_the_field() {
    let input = wheel(10.0, 0.98, 0.0, Support::Load(100.0));
    for (fault, words) in [
        (1.0, "returned a non-finite longitudinal_force (NaN)"),
        (
            2.0,
            "returned a negative normal_force (-101); it must be >= 0",
        ),
        (
            4.0,
            "rover_contact_evaluate returned 1: fault 4 requested at r*omega = 1 m/s",
        ),
    ] {
        let model = PluginContact::load(faulty(), &[2e5, 2e3, 0.5, fault, 0.0]).unwrap();
        let err = model.evaluate(&input).unwrap_err();
        let ContactError::Plugin { model, message } = &err else {
            panic!("fault {fault}: expected ContactError::Plugin, got {err}");
        };
        assert_eq!(model, "faulty-coulomb");
        assert!(message.contains(words), "fault {fault}: {message}");
        assert!(
            err.to_string()
                .starts_with("contact plugin 'faulty-coulomb' failed: "),
            "{err}"
        );
    }
    // Below fault_speed the fault is dormant: the law itself.
    let model = PluginContact::load(faulty(), &[2e5, 2e3, 0.5, 1.0, 5.0]).unwrap();
    let out = model.evaluate(&input).unwrap();
    assert_relative_eq!(
        out.longitudinal_force,
        0.5 * 100.0 * (0.02f64 / 0.01).tanh(),
        epsilon = 1e-12
    );
}

#[test]
fn invalid_input_never_reaches_the_plugin() {
    let model = PluginContact::load(example_plugin(), &EXAMPLE).unwrap();
    let err = model
        .evaluate(&wheel(f64::NAN, 0.0, 0.0, Support::Load(1.0)))
        .unwrap_err();
    assert!(
        matches!(err, ContactError::InvalidInput { name: "omega", .. }),
        "{err}"
    );
}

#[test]
fn missing_file_is_reported_with_its_path() {
    let path = Path::new("/nonexistent/librover_nothing.so");
    let err = PluginContact::load(path, &[]).unwrap_err();
    assert_eq!(
        err,
        PluginError::NotFound {
            path: path.to_path_buf()
        }
    );
    assert!(
        err.to_string().contains("/nonexistent/librover_nothing.so"),
        "{err}"
    );
}

#[test]
fn a_file_that_is_not_a_library_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("libfake.so");
    std::fs::write(&path, "this is not an ELF file\n").unwrap();
    let err = PluginContact::load(&path, &[]).unwrap_err();
    assert!(matches!(err, PluginError::NotALibrary { .. }), "{err}");
    assert!(err.to_string().contains("libfake.so"), "{err}");
}

#[test]
fn c_plugin_sees_every_input_field_and_returns_every_output_field() {
    let dir = tempfile::tempdir().unwrap();
    let path = c_plugin(dir.path(), "fixture_ok", &[]);
    let model = PluginContact::load(&path, &[0.25, 1.0]).unwrap();
    assert_eq!(model.name(), "c-fixture");
    let input = ContactInput {
        radius: 0.25,
        width: 0.125,
        omega: 3.5,
        v_x: 0.75,
        v_y: -0.0625,
        support: Support::Penetration {
            depth: 0.002,
            rate: 0.5,
        },
    };
    let out = model.evaluate(&input).unwrap();
    assert_relative_eq!(out.normal_force, 3.0, epsilon = 1e-12); // 1000·depth + offset
    assert_eq!(out.longitudinal_force, 3.5);
    assert_eq!(out.lateral_force, -0.0625);
    assert_eq!(out.resistance_torque, 25.25); // 100·radius + gain
    assert_eq!(out.sinkage, 0.125);
    assert_eq!(out.entry_angle, 0.75);
    assert_eq!(out.exit_angle, 0.5); // rate + 10·mode(0) + 100·reserved(0)
    let out = model
        .evaluate(&ContactInput {
            support: Support::Load(42.0),
            ..input
        })
        .unwrap();
    assert_eq!(out.normal_force, 43.0);
    assert_eq!(out.exit_angle, 10.0); // mode 1, depth and rate zeroed
}

#[test]
fn missing_symbol_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let path = c_plugin(dir.path(), "fixture_noeval", &["OMIT_EVALUATE"]);
    let err = PluginContact::load(&path, &[0.5, 1.0]).unwrap_err();
    assert!(
        matches!(
            err,
            PluginError::MissingSymbol {
                symbol: "rover_contact_evaluate",
                ..
            }
        ),
        "{err}"
    );
    assert!(
        err.to_string().contains("'rover_contact_evaluate'"),
        "{err}"
    );
}

#[test]
fn abi_version_mismatch_reports_found_and_expected() {
    let dir = tempfile::tempdir().unwrap();
    let path = c_plugin(dir.path(), "fixture_v7", &["ABI=7u"]);
    let err = PluginContact::load(&path, &[0.5, 1.0]).unwrap_err();
    assert_eq!(
        err,
        PluginError::VersionMismatch {
            path: path.clone(),
            found: 7,
            expected: ABI_VERSION
        }
    );
    let msg = err.to_string();
    assert!(
        msg.contains("version 7") && msg.contains("version 2"),
        "{msg}"
    );
}

#[test]
fn a_version_1_plugin_is_refused_with_a_message_naming_the_versions() {
    let dir = tempfile::tempdir().unwrap();
    let path = c_plugin(dir.path(), "fixture_v1", &["ABI=1u", "OMIT_INFO"]);
    let err = PluginLibrary::open(&path).unwrap_err();
    assert!(
        matches!(
            err,
            PluginError::VersionMismatch {
                found: 1,
                expected: 2,
                ..
            }
        ),
        "{err}"
    );
    let msg = err.to_string();
    assert!(
        msg.contains("implements ABI version 1, this host expects version 2")
            && msg.contains("do not declare their parameters")
            && msg.contains("rover_contact_parameter_info"),
        "{msg}"
    );
}

#[test]
fn missing_declaration_symbol_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let path = c_plugin(dir.path(), "fixture_noinfo", &["OMIT_INFO"]);
    let err = PluginLibrary::open(&path).unwrap_err();
    assert!(
        matches!(
            err,
            PluginError::MissingSymbol {
                symbol: "rover_contact_parameter_info",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn inconsistent_declarations_are_refused_naming_the_index() {
    let dir = tempfile::tempdir().unwrap();
    for (k, words) in [
        (
            1,
            "'offset' has the default 1, which is not finite or outside its range [2, 3]",
        ),
        (2, "its name is NULL or not UTF-8"),
        (3, "the name 'gain' is declared twice"),
        (
            4,
            "'offset' has the range [1, -1]: min and max must be numbers with min <= max",
        ),
        (5, "rover_contact_parameter_info returned 1"),
        (6, "name 'two words' is not an identifier"),
    ] {
        let define = format!("BAD_DECL={k}");
        let path = c_plugin(dir.path(), &format!("fixture_decl{k}"), &[&define]);
        let err = PluginLibrary::open(&path).unwrap_err();
        assert!(
            matches!(err, PluginError::BadDeclaration { index: Some(1), .. }),
            "BAD_DECL={k}: {err}"
        );
        let msg = err.to_string();
        assert!(
            msg.contains("parameter declaration 1: ") && msg.contains(words),
            "BAD_DECL={k}: {msg}"
        );
    }
    let path = c_plugin(dir.path(), "fixture_many", &["COUNT=9u"]);
    let err = PluginLibrary::open(&path).unwrap_err();
    assert!(
        err.to_string()
            .contains("rover_contact_parameter_count returned 9; at most 8 parameters are allowed"),
        "{err}"
    );
}

#[test]
fn an_unbounded_declaration_accepts_any_finite_value() {
    let dir = tempfile::tempdir().unwrap();
    let path = c_plugin(dir.path(), "fixture_unbounded", &[]);
    let lib = PluginLibrary::open(&path).unwrap();
    let offset = &lib.parameters()[1];
    assert_eq!((offset.min, offset.max), (f64::NEG_INFINITY, f64::INFINITY));
    assert!(offset.accepts(-1e300) && !offset.accepts(f64::INFINITY));
    let model = lib.instantiate(&[1.0, -1e3]).unwrap();
    let err = model
        .evaluate(&wheel(1.0, 0.1, 0.0, Support::Load(10.0)))
        .unwrap_err();
    assert!(
        err.to_string().contains("negative normal_force (-990)"),
        "{err}"
    );
}

#[test]
fn platform_neutral_names_resolve_to_this_platform_s_file_name() {
    let res = Path::new("/fmu/resources");
    let expected = if cfg!(windows) {
        "my_model.dll"
    } else if cfg!(target_os = "macos") {
        "libmy_model.dylib"
    } else {
        "libmy_model.so"
    };
    assert_eq!(resolve_library("my_model", Some(res)), res.join(expected));
    assert_eq!(resolve_library("my_model", None), PathBuf::from(expected));
    // File names and paths are used as given.
    assert_eq!(resolve_library("libx.so", Some(res)), res.join("libx.so"));
    assert_eq!(resolve_library("sub/x", Some(res)), res.join("sub/x"));
    assert_eq!(
        resolve_library("/abs/libx.so", Some(res)),
        PathBuf::from("/abs/libx.so")
    );
    assert_eq!(resolve_library("", Some(res)), PathBuf::new());
}

#[test]
fn c_plugin_create_failure_carries_its_message() {
    let dir = tempfile::tempdir().unwrap();
    let path = c_plugin(dir.path(), "fixture_refuse", &["CREATE_FAILS"]);
    let err = PluginContact::load(&path, &[0.75, -3.0]).unwrap_err();
    let PluginError::CreateFailed { model, message, .. } = &err else {
        panic!("expected CreateFailed, got {err}");
    };
    assert_eq!(model, "c-fixture");
    assert_eq!(message, "fixture refuses: gain = 0.75 with offset = -3");
}

#[test]
fn negative_normal_force_from_a_plugin_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = c_plugin(dir.path(), "fixture_neg", &["NEG_NORMAL"]);
    let model = PluginContact::load(&path, &[0.5, 1.0]).unwrap();
    let err = model
        .evaluate(&wheel(1.0, 0.1, 0.0, Support::Load(10.0)))
        .unwrap_err();
    assert!(matches!(err, ContactError::Plugin { .. }), "{err}");
    assert!(err.to_string().contains("negative normal_force"), "{err}");
}

#[test]
fn dropping_the_model_destroys_the_instance_exactly_once() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("destroy.log");
    let define = format!("DESTROY_LOG=\"{}\"", log.display());
    let path = c_plugin(dir.path(), "fixture_log", &[&define]);
    let model = PluginContact::load(&path, &[0.5, 1.0]).unwrap();
    model
        .evaluate(&wheel(1.0, 0.1, 0.0, Support::Load(10.0)))
        .unwrap();
    assert!(!log.exists(), "destroyed before drop");
    drop(model);
    assert_eq!(std::fs::read_to_string(&log).unwrap(), "destroy\n");
}

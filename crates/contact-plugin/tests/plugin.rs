//! Loads real shared libraries through the C ABI.
//!
//! * The Rust example plugin (`crates/contact-plugin-example`) is built by
//!   the test itself with the cargo that runs the tests, in the same profile,
//!   into a separate target directory (`<target>/contact-plugin-tests`), so
//!   the nested build never waits on the lock of the outer `cargo test`.
//! * Bad plugins are compiled from `tests/fixture_plugin.c` with the C
//!   compiler (`$CC`, default `cc`) against `include/rover_contact.h`, which
//!   also proves the header is valid C99 (`-Wall -Wextra -Werror -pedantic`).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use approx::assert_relative_eq;
use contact::{ContactError, ContactInput, ContactModel, Support};
use contact_plugin::{ABI_VERSION, PluginContact, PluginError};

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

/// Compiles the C fixture with the given `-D` flags into `dir`.
fn c_plugin(dir: &Path, name: &str, defines: &[&str]) -> PathBuf {
    let out = dir.join(format!(
        "{}{name}{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    ));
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
    .arg(manifest_dir().join("tests/fixture_plugin.c"))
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
        "compiling the C fixture with {defines:?} failed"
    );
    out
}

/// Kw, Dw, Cσ, Cα, μ of the example plugin.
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
fn example_plugin_refuses_bad_parameters_with_its_message() {
    let mut bad = EXAMPLE;
    bad[0] = -1.0;
    let err = PluginContact::load(example_plugin(), &bad).unwrap_err();
    let PluginError::CreateFailed { model, message, .. } = &err else {
        panic!("expected CreateFailed, got {err}");
    };
    assert_eq!(model, "linear-slip");
    assert!(
        message.contains("normal stiffness") && message.contains("-1"),
        "{message}"
    );
    assert!(err.to_string().contains("refused its parameters"), "{err}");

    let err = PluginContact::load(example_plugin(), &[]).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("5 or 6 parameters") && msg.contains("got 0"),
        "{msg}"
    );
}

#[test]
fn non_finite_plugin_output_is_refused_by_name() {
    let params = [EXAMPLE.as_slice(), &[1.0]].concat();
    let model = PluginContact::load(example_plugin(), &params).unwrap();
    let err = model
        .evaluate(&wheel(10.0, 0.98, 0.0, Support::Load(100.0)))
        .unwrap_err();
    assert!(
        matches!(
            err,
            ContactError::NonFinite {
                quantity: "longitudinal_force",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn plugin_error_status_becomes_a_contact_error_with_its_message() {
    let params = [EXAMPLE.as_slice(), &[2.0]].concat();
    let model = PluginContact::load(example_plugin(), &params).unwrap();
    let err = model
        .evaluate(&wheel(10.0, 0.98, 0.0, Support::Load(100.0)))
        .unwrap_err();
    let ContactError::Plugin { model, message } = &err else {
        panic!("expected ContactError::Plugin, got {err}");
    };
    assert_eq!(model, "linear-slip");
    assert!(
        message.contains("returned 1") && message.contains("failure requested"),
        "{message}"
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
    let model = PluginContact::load(&path, &[]).unwrap();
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
    assert_relative_eq!(out.normal_force, 2.0, epsilon = 1e-12);
    assert_eq!(out.longitudinal_force, 3.5);
    assert_eq!(out.lateral_force, -0.0625);
    assert_eq!(out.resistance_torque, 25.0);
    assert_eq!(out.sinkage, 0.125);
    assert_eq!(out.entry_angle, 0.75);
    assert_eq!(out.exit_angle, 0.5); // rate + 10·mode(0) + 100·reserved(0)
    let out = model
        .evaluate(&ContactInput {
            support: Support::Load(42.0),
            ..input
        })
        .unwrap();
    assert_eq!(out.normal_force, 42.0);
    assert_eq!(out.exit_angle, 10.0); // mode 1, depth and rate zeroed
}

#[test]
fn missing_symbol_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let path = c_plugin(dir.path(), "fixture_noeval", &["OMIT_EVALUATE"]);
    let err = PluginContact::load(&path, &[]).unwrap_err();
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
    let err = PluginContact::load(&path, &[]).unwrap_err();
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
        msg.contains("version 7") && msg.contains("version 1"),
        "{msg}"
    );
}

#[test]
fn c_plugin_create_failure_carries_its_message() {
    let dir = tempfile::tempdir().unwrap();
    let path = c_plugin(dir.path(), "fixture_refuse", &["CREATE_FAILS"]);
    let err = PluginContact::load(&path, &[-3.0]).unwrap_err();
    let PluginError::CreateFailed { model, message, .. } = &err else {
        panic!("expected CreateFailed, got {err}");
    };
    assert_eq!(model, "c-fixture");
    assert_eq!(message, "fixture refuses: parameter 0 = -3 must be > 0");
}

#[test]
fn negative_normal_force_from_a_plugin_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = c_plugin(dir.path(), "fixture_neg", &["NEG_NORMAL"]);
    let model = PluginContact::load(&path, &[]).unwrap();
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
    let model = PluginContact::load(&path, &[]).unwrap();
    model
        .evaluate(&wheel(1.0, 0.1, 0.0, Support::Load(10.0)))
        .unwrap();
    assert!(!log.exists(), "destroyed before drop");
    drop(model);
    assert_eq!(std::fs::read_to_string(&log).unwrap(), "destroy\n");
}

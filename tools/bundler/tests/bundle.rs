//! End-to-end test of the bundler on a fixture workspace whose "FMU crate"
//! library is the runner's C oscillator plus an exported
//! `fmi2rs_model_description`; the resulting .fmu is then loaded and
//! simulated with fmu-runner.

use std::ffi::OsString;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

use fmu_bundler::{BundleError, FmuCrate, Platform, Workspace, bundle_fmu, discover_fmu_crates};
use fmu_runner::{Fmu, SimulationOptions, simulate};

const RUNNER_FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../runner/tests/fixtures");

fn gcc(sources: &[PathBuf], out: &Path) {
    let status = Command::new("gcc")
        .args(["-shared", "-fPIC", "-O2", "-fvisibility=hidden"])
        .args(sources)
        .arg("-o")
        .arg(out)
        .arg("-lm")
        .status()
        .expect("gcc must be installed");
    assert!(status.success(), "gcc failed for {}", out.display());
}

fn c_string_literal(text: &str) -> String {
    let mut s = String::from("\"");
    for ch in text.chars() {
        match ch {
            '"' => s.push_str("\\\""),
            '\\' => s.push_str("\\\\"),
            '\n' => s.push_str("\\n\"\n\""),
            c => s.push(c),
        }
    }
    s.push('"');
    s
}

/// A fixture workspace: fmu/oscillator with resources and bundle.toml,
/// models/ extras, and prebuilt release libraries.
fn fixture_workspace() -> (tempfile::TempDir, Workspace) {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    let krate = r.join("fmu/oscillator");
    std::fs::create_dir_all(krate.join("resources/sub")).unwrap();
    std::fs::write(
        krate.join("Cargo.toml"),
        "[package]\nname = \"oscillator\"\n",
    )
    .unwrap();
    std::fs::write(
        krate.join("bundle.toml"),
        "[resources]\nextra = [\"models/params.toml\", \"models/soils\"]\ncdylibs = [\"plugin-x\"]\n",
    )
    .unwrap();
    std::fs::write(krate.join("resources/readme.txt"), "read me").unwrap();
    std::fs::write(krate.join("resources/sub/deep.txt"), "deep").unwrap();
    std::fs::create_dir_all(r.join("models/soils")).unwrap();
    std::fs::write(r.join("models/params.toml"), "k = 4.0\n").unwrap();
    std::fs::write(r.join("models/soils/sand.toml"), "phi = 30\n").unwrap();

    let release = r.join("target/release");
    std::fs::create_dir_all(&release).unwrap();
    let xml = std::fs::read_to_string(Path::new(RUNNER_FIXTURES).join("oscillator.xml")).unwrap();
    let desc = r.join("desc.c");
    std::fs::write(
        &desc,
        format!(
            "__attribute__((visibility(\"default\"))) const char *fmi2rs_model_description(void) {{ return {}; }}\n",
            c_string_literal(&xml)
        ),
    )
    .unwrap();
    gcc(
        &[Path::new(RUNNER_FIXTURES).join("oscillator.c"), desc],
        &release.join("liboscillator.so"),
    );
    let plugin = r.join("plugin.c");
    std::fs::write(
        &plugin,
        "__attribute__((visibility(\"default\"))) int plugin_x(void) { return 42; }\n",
    )
    .unwrap();
    gcc(&[plugin], &release.join("libplugin_x.so"));

    let ws = Workspace {
        root: r.to_path_buf(),
        target_dir: r.join("target"),
        cargo: OsString::from("false"),
    };
    (root, ws)
}

#[test]
fn bundles_a_loadable_fmu_with_docs_and_resources() {
    let (root, ws) = fixture_workspace();
    let crates = discover_fmu_crates(&ws.root).unwrap();
    assert_eq!(crates.len(), 1);
    let out = root.path().join("target/fmu");
    let summary = bundle_fmu(&ws, &crates[0], Platform::Linux64, &out).unwrap();
    assert_eq!(summary.path, out.join("oscillator.fmu"));
    assert_eq!(summary.variables, 12);
    assert_eq!(summary.model_identifier, "oscillator");
    assert_eq!(
        summary.size,
        std::fs::metadata(&summary.path).unwrap().len()
    );
    assert_eq!(
        summary.entries,
        [
            "binaries/linux64/oscillator.so",
            "documentation/index.html",
            "modelDescription.xml",
            "resources/libplugin_x.so",
            "resources/params.toml",
            "resources/readme.txt",
            "resources/soils/sand.toml",
            "resources/sub/deep.txt",
        ]
    );

    let mut zip = zip::ZipArchive::new(std::fs::File::open(&summary.path).unwrap()).unwrap();
    let mut html = String::new();
    zip.by_name("documentation/index.html")
        .unwrap()
        .read_to_string(&mut html)
        .unwrap();
    assert!(html.contains("<h1>Oscillator</h1>"));
    assert!(html.contains("<td>1 = rk4, 2 = euler</td>"), "{html}");
    assert!(html.contains("<code>x_limit</code>"));

    // The result is a working FMU for the importer.
    let fmu = Fmu::from_file(&summary.path).unwrap();
    let r = simulate(
        &fmu,
        &SimulationOptions {
            stop_time: Some(0.5),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(r.rows.last().unwrap()[0], 0.5);
    assert!(
        Path::new(fmu.directory())
            .join("resources/soils/sand.toml")
            .is_file()
    );
}

#[test]
fn model_identifier_must_match_the_crate() {
    let (root, ws) = fixture_workspace();
    let release = ws.release_dir();
    std::fs::copy(
        release.join("liboscillator.so"),
        release.join("libother.so"),
    )
    .unwrap();
    let krate = FmuCrate {
        package: "other".into(),
        lib_name: "other".into(),
        dir: root.path().join("fmu/other"),
        config: Default::default(),
    };
    let err = bundle_fmu(&ws, &krate, Platform::Linux64, root.path()).unwrap_err();
    assert!(matches!(err, BundleError::ModelDescription { .. }), "{err}");
    assert!(
        err.to_string().contains("'oscillator', expected 'other'"),
        "{err}"
    );
}

#[test]
fn missing_library_symbol_and_artifacts_are_reported() {
    let (root, ws) = fixture_workspace();
    let release = ws.release_dir();
    std::fs::copy(release.join("libplugin_x.so"), release.join("libnodesc.so")).unwrap();
    let mut krate = FmuCrate {
        package: "nodesc".into(),
        lib_name: "nodesc".into(),
        dir: root.path().join("fmu/nodesc"),
        config: Default::default(),
    };
    let err = bundle_fmu(&ws, &krate, Platform::Linux64, root.path())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("fmi2rs_model_description") && err.contains("libnodesc.so"),
        "{err}"
    );

    krate.lib_name = "absent".into();
    let err = bundle_fmu(&ws, &krate, Platform::Linux64, root.path())
        .unwrap_err()
        .to_string();
    assert!(err.contains("libabsent.so"), "{err}");

    let err = bundle_fmu(&ws, &krate, Platform::Win64, root.path())
        .unwrap_err()
        .to_string();
    assert!(err.contains("not implemented"), "{err}");
}

#[test]
fn cli_bundles_without_building_and_prints_summary() {
    let (root, ws) = fixture_workspace();
    let out = root.path().join("outdir");
    let run = Command::new(env!("CARGO_BIN_EXE_fmu-bundle"))
        .args(["--no-build", "--workspace"])
        .arg(&ws.root)
        .arg("--out")
        .arg(&out)
        .arg("oscillator")
        .env("CARGO_TARGET_DIR", &ws.target_dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(
        stdout.contains("oscillator.fmu (") && stdout.contains("12 variables"),
        "{stdout}"
    );
    assert!(out.join("oscillator.fmu").is_file());

    let bad = Command::new(env!("CARGO_BIN_EXE_fmu-bundle"))
        .args(["--no-build", "--workspace"])
        .arg(&ws.root)
        .arg("tank")
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("'tank'"));
}

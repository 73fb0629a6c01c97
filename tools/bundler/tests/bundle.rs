//! End-to-end test of the bundler on a fixture workspace whose "FMU crate"
//! library is the runner's C oscillator plus an exported
//! `fmi2rs_model_description`, built for linux64 with gcc and for win64 with
//! mingw-w64 (x86_64-w64-mingw32-gcc, installed by tools/env.sh); the
//! resulting .fmu is then loaded and simulated with fmu-runner.

use std::ffi::OsString;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

use fmu_bundler::pe::read_pe;
use fmu_bundler::{
    BundleError, FMI2_FUNCTIONS, FmuCrate, Platform, Workspace, bundle_fmu, discover_fmu_crates,
};
use fmu_runner::{Fmu, SimulationOptions, simulate};

const RUNNER_FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../runner/tests/fixtures");

const MINGW: &str = "x86_64-w64-mingw32-gcc";
const BOTH: [Platform; 2] = [Platform::Linux64, Platform::Win64];

fn compile(compiler: &str, flags: &[&str], sources: &[PathBuf], out: &Path) {
    let status = Command::new(compiler)
        .args(["-shared", "-O2"])
        .args(flags)
        .args(sources)
        .arg("-o")
        .arg(out)
        .status()
        .unwrap_or_else(|e| panic!("{compiler} must be installed (tools/env.sh): {e}"));
    assert!(status.success(), "{compiler} failed for {}", out.display());
}

fn gcc(sources: &[PathBuf], out: &Path) {
    compile(
        "gcc",
        &["-fPIC", "-fvisibility=hidden", "-lm"],
        sources,
        out,
    );
}

/// A win64 DLL; mingw exports every global function when none is marked
/// dllexport.
fn mingw(flags: &[&str], sources: &[PathBuf], out: &Path) {
    compile(MINGW, flags, sources, out);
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

/// The number of `<ScalarVariable` elements of the fixture's XML, counted
/// independently of the bundler's parser.
fn fixture_variable_count() -> usize {
    std::fs::read_to_string(Path::new(RUNNER_FIXTURES).join("oscillator.xml"))
        .unwrap()
        .matches("<ScalarVariable")
        .count()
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
        &[
            Path::new(RUNNER_FIXTURES).join("oscillator.c"),
            desc.clone(),
        ],
        &release.join("liboscillator.so"),
    );
    let plugin = r.join("plugin.c");
    std::fs::write(
        &plugin,
        "__attribute__((visibility(\"default\"))) int plugin_x(void) { return 42; }\n",
    )
    .unwrap();
    gcc(
        std::slice::from_ref(&plugin),
        &release.join("libplugin_x.so"),
    );
    let win = r.join("target/x86_64-pc-windows-gnu/release");
    std::fs::create_dir_all(&win).unwrap();
    mingw(
        &[],
        &[Path::new(RUNNER_FIXTURES).join("oscillator.c"), desc],
        &win.join("oscillator.dll"),
    );
    mingw(&[], &[plugin], &win.join("plugin_x.dll"));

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
    let summary = bundle_fmu(&ws, &crates[0], &BOTH, &out).unwrap();
    assert_eq!(summary.path, out.join("oscillator.fmu"));
    assert_eq!(summary.variables, fixture_variable_count());
    assert_eq!(summary.model_identifier, "oscillator");
    assert_eq!(
        summary.size,
        std::fs::metadata(&summary.path).unwrap().len()
    );
    assert_eq!(
        summary.entries,
        [
            "binaries/linux64/oscillator.so",
            "binaries/win64/oscillator.dll",
            "documentation/index.html",
            "modelDescription.xml",
            "resources/libplugin_x.so",
            "resources/params.toml",
            "resources/plugin_x.dll",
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
    // The win64 entries are the mingw builds, byte for byte.
    for (entry, file) in [
        ("binaries/win64/oscillator.dll", "oscillator.dll"),
        ("resources/plugin_x.dll", "plugin_x.dll"),
    ] {
        let mut bytes = Vec::new();
        zip.by_name(entry).unwrap().read_to_end(&mut bytes).unwrap();
        assert_eq!(
            bytes,
            std::fs::read(ws.release_dir_for(Platform::Win64).join(file)).unwrap(),
            "{entry}"
        );
    }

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
    let err = bundle_fmu(&ws, &krate, &BOTH, root.path()).unwrap_err();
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
    let err = bundle_fmu(&ws, &krate, &BOTH, root.path())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("fmi2rs_model_description") && err.contains("libnodesc.so"),
        "{err}"
    );

    krate.lib_name = "absent".into();
    let err = bundle_fmu(&ws, &krate, &BOTH, root.path())
        .unwrap_err()
        .to_string();
    assert!(err.contains("libabsent.so"), "{err}");

    // The linux64 library exists but the win64 DLL was never built.
    krate.lib_name = "oscillator".into();
    std::fs::remove_file(ws.release_dir_for(Platform::Win64).join("oscillator.dll")).unwrap();
    let err = bundle_fmu(&ws, &krate, &BOTH, root.path())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("win64 library of FMU crate nodesc")
            && err.contains("x86_64-pc-windows-gnu/release/oscillator.dll"),
        "{err}"
    );

    let err = bundle_fmu(&ws, &krate, &[Platform::Darwin64], root.path())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("darwin64") && err.contains("not implemented"),
        "{err}"
    );
    let err = bundle_fmu(&ws, &krate, &[Platform::Win64], root.path())
        .unwrap_err()
        .to_string();
    assert!(err.contains("do not include the host"), "{err}");
}

/// The oscillator without fmi2DoStep, for both platforms.
fn build_without_do_step(ws: &Workspace) {
    let desc = ws.root.join("desc.c");
    let src = Path::new(RUNNER_FIXTURES).join("oscillator.c");
    compile(
        "gcc",
        &["-fPIC", "-fvisibility=hidden", "-DOMIT_DO_STEP", "-lm"],
        &[src.clone(), desc.clone()],
        &ws.release_dir().join("liboscillator.so"),
    );
    mingw(
        &["-DOMIT_DO_STEP"],
        &[src, desc],
        &ws.release_dir_for(Platform::Win64).join("oscillator.dll"),
    );
}

#[test]
fn a_library_missing_an_fmi2_export_is_refused_on_both_platforms() {
    let (root, ws) = fixture_workspace();
    let crates = discover_fmu_crates(&ws.root).unwrap();
    build_without_do_step(&ws);
    let out = root.path().join("out");
    for platforms in [&BOTH[..1], &BOTH[..]] {
        if platforms.len() == 2 {
            // A good linux64 library, a win64 DLL missing fmi2DoStep.
            let (_good_root, good) = fixture_workspace();
            std::fs::copy(
                good.release_dir().join("liboscillator.so"),
                ws.release_dir().join("liboscillator.so"),
            )
            .unwrap();
        }
        let err = bundle_fmu(&ws, &crates[0], platforms, &out)
            .unwrap_err()
            .to_string();
        let lib = if platforms.len() == 2 {
            "oscillator.dll"
        } else {
            "liboscillator.so"
        };
        assert!(
            err.contains(lib)
                && err.contains("does not export 1 of the 34 FMI 2.0 functions: fmi2DoStep"),
            "{err}"
        );
    }
    assert!(!out.join("oscillator.fmu").exists());
}

/// The export names read by the bundler's PE parser are the ones binutils'
/// objdump lists for the same DLL.
#[test]
fn pe_exports_agree_with_objdump() {
    let (_root, ws) = fixture_workspace();
    let dll = ws.release_dir_for(Platform::Win64).join("oscillator.dll");
    let info = read_pe(&std::fs::read(&dll).unwrap()).unwrap();
    let dump = Command::new("x86_64-w64-mingw32-objdump")
        .arg("-p")
        .arg(&dll)
        .output()
        .expect("x86_64-w64-mingw32-objdump must be installed (tools/env.sh)");
    assert!(dump.status.success());
    let text = String::from_utf8_lossy(&dump.stdout);
    let table = text
        .split("[Ordinal/Name Pointer] Table")
        .nth(1)
        .expect("objdump lists an export name table");
    let objdump_names: Vec<&str> = table
        .lines()
        .skip(1)
        .take_while(|l| l.trim_start().starts_with('['))
        .filter_map(|l| l.split(']').nth(1).map(str::trim))
        .collect();
    assert_eq!(info.exports, objdump_names);
    for f in FMI2_FUNCTIONS {
        assert!(info.exports.iter().any(|e| e == f), "{f}");
    }
    assert!(info.is_dll);
    let exe = read_pe(&std::fs::read(std::env::current_exe().unwrap()).unwrap_or_default());
    assert!(exe.is_err(), "an ELF test binary is not a PE file");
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
        .env_remove("FMU_BUNDLE_NO_WIN64")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(
        stdout.contains("oscillator.fmu (")
            && stdout.contains(&format!("{} variables", fixture_variable_count())),
        "{stdout}"
    );
    assert!(out.join("oscillator.fmu").is_file());
    assert!(stdout.contains("linux64 + win64"), "{stdout}");
    let zip = zip::ZipArchive::new(std::fs::File::open(out.join("oscillator.fmu")).unwrap());
    assert!(
        zip.unwrap()
            .index_for_name("binaries/win64/oscillator.dll")
            .is_some()
    );

    // Explicit opt-out, by flag or environment: linux64 only.
    for (flag, env) in [("--no-win64", "0"), ("--all", "1")] {
        let run = Command::new(env!("CARGO_BIN_EXE_fmu-bundle"))
            .args(["--no-build", flag, "--workspace"])
            .arg(&ws.root)
            .arg("--out")
            .arg(root.path().join(flag))
            .env("CARGO_TARGET_DIR", &ws.target_dir)
            .env("FMU_BUNDLE_NO_WIN64", env)
            .output()
            .unwrap();
        assert!(run.status.success(), "{flag}");
        assert!(String::from_utf8_lossy(&run.stderr).contains("win64 skipped"));
        let fmu = root.path().join(flag).join("oscillator.fmu");
        let zip = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
        let names: Vec<String> = zip.file_names().map(|n| n.unwrap().into_owned()).collect();
        assert!(
            !names
                .iter()
                .any(|n| n.contains("win64") || n.ends_with(".dll")),
            "{names:?}"
        );
    }
    let bad_env = Command::new(env!("CARGO_BIN_EXE_fmu-bundle"))
        .args(["--no-build", "--workspace"])
        .arg(&ws.root)
        .env("FMU_BUNDLE_NO_WIN64", "yes")
        .output()
        .unwrap();
    assert!(!bad_env.status.success());
    let stderr = String::from_utf8_lossy(&bad_env.stderr);
    assert!(stderr.contains("FMU_BUNDLE_NO_WIN64 is 'yes'"), "{stderr}");

    let bad = Command::new(env!("CARGO_BIN_EXE_fmu-bundle"))
        .args(["--no-build", "--workspace"])
        .arg(&ws.root)
        .arg("tank")
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("'tank'"));
}

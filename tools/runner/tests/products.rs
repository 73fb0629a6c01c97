//! `fmu-run` on the product's own wheel_rig FMU (bundled by tools/test.sh
//! before the cargo tests, into `target/fmu/` or `$CARGO_TARGET_DIR/fmu/`):
//! a switch set by item name and by number, the clean time grid, and the exit
//! code when the FMU refuses to initialize.

use std::path::PathBuf;
use std::process::Command;

fn wheel_rig() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target"));
    let p = target.join("fmu").join("wheel_rig.fmu");
    assert!(
        p.exists(),
        "{} is missing: run `cargo run --release -p fmu-bundler -- --all` first",
        p.display()
    );
    p
}

fn fmu_run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_fmu-run"))
        .arg(wheel_rig())
        .args(args)
        .output()
        .expect("run fmu-run");
    (
        out.status.code().expect("exit code"),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn contact_model_by_name_equals_by_number_and_gives_the_published_value() {
    let run = |model: &str| {
        let (code, csv, err) = fmu_run(&[
            "--set",
            &format!("contact.model={model}"),
            "--set",
            "cmd.slip=0.2",
            "--stop",
            "0.05",
            "--step",
            "0.01",
            "--outputs",
            "drawbar_pull_coefficient",
            "--quiet",
        ]);
        assert_eq!(code, 0, "{err}");
        csv
    };
    let by_name = run("pacejka");
    assert_eq!(by_name, run("2"));
    let lines: Vec<&str> = by_name.lines().collect();
    let times: Vec<&str> = lines[1..]
        .iter()
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(times, ["0", "0.01", "0.02", "0.03", "0.04", "0.05"]);
    // Magic formula with the dry-tarmac preset (B 10, C 1.9, D 1, E 0.97,
    // the FMU's defaults) at slip 0.2: D sin(C atan(B s - E (B s - atan B s))).
    let (b, c, d, e, s) = (10.0f64, 1.9, 1.0, 0.97, 0.2);
    let expect = d * (c * (b * s - e * (b * s - (b * s).atan())).atan()).sin();
    let dp: f64 = lines
        .last()
        .unwrap()
        .split(',')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert!((dp - expect).abs() < 1e-9, "{dp} vs {expect}");
}

#[test]
fn a_soil_that_cannot_carry_the_load_is_an_fmu_error_exit_code() {
    let (code, csv, err) = fmu_run(&[
        "--set",
        "contact.model=bekker_wong",
        "--set",
        "soil.name=snow_us",
        "--set",
        "rig.load=1e5",
        "--stop",
        "0.1",
    ]);
    // fmi2Error at initialization (FMI 2.0 ties fmi2Discard to stepping).
    assert_eq!(code, 2, "{err}");
    assert!(csv.is_empty(), "no rows without initialization: {csv}");
    assert!(
        err.contains("fmu-run: error: fmi2ExitInitializationMode returned fmi2Error"),
        "{err}"
    );
    assert!(
        err.contains("last FMU message: [wheel_rig] fmi2Error") && err.contains("100000 N"),
        "{err}"
    );
}

#[test]
fn misspelled_soil_parameter_is_suggested() {
    let (code, _, err) = fmu_run(&["--set", "cohesion=300"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("did you mean 'soil.cohesion' or 'soil.used.cohesion'?"),
        "{err}"
    );
    let (code, _, err) = fmu_run(&["--set", "soil.name=lunar_nominl"]);
    assert_eq!(code, 1);
    assert!(err.contains("did you mean 'lunar_nominal'?"), "{err}");
}

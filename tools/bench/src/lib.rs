//! Helpers shared by the benchmarks: open a bundled FMU of the workspace and
//! bring an instance to the first communication point.
//!
//! The benches need the FMUs built first
//! (`cargo run --release -p fmu-bundler -- --all`).

#![forbid(unsafe_code)]

use std::path::PathBuf;

use fmu_runner::{Fmu, Instance, InstanceOptions};

/// `target/fmu/<identifier>.fmu` of this workspace (or of `CARGO_TARGET_DIR`).
pub fn fmu_path(identifier: &str) -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target"));
    let p = target.join("fmu").join(format!("{identifier}.fmu"));
    assert!(
        p.exists(),
        "{} is missing: run `cargo run --release -p fmu-bundler -- --all` first",
        p.display()
    );
    p
}

/// Loads a bundled FMU.
pub fn load(identifier: &str) -> Fmu {
    Fmu::from_file(fmu_path(identifier)).unwrap_or_else(|e| panic!("cannot load {identifier}: {e}"))
}

/// Value reference of a variable by name.
pub fn vr(fmu: &Fmu, name: &str) -> u32 {
    fmu.variable(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

/// Value references of every Real output.
pub fn real_outputs(fmu: &Fmu) -> Vec<u32> {
    fmu.model_description()
        .outputs()
        .into_iter()
        .filter(|v| v.var_type == fmu_runner::model_description::VariableType::Real)
        .map(|v| v.value_reference)
        .collect()
}

/// An instance with the given Integer/Enumeration start values, initialized
/// at t = 0.
pub fn initialized<'a>(fmu: &'a Fmu, integers: &[(&str, i32)]) -> Instance<'a> {
    initialized_with(fmu, integers, &[])
}

/// [`initialized`] with Real start values as well.
pub fn initialized_with<'a>(
    fmu: &'a Fmu,
    integers: &[(&str, i32)],
    reals: &[(&str, f64)],
) -> Instance<'a> {
    let mut inst = fmu
        .instantiate("bench", &InstanceOptions::default())
        .expect("instantiate");
    for (name, value) in integers {
        inst.set_integer(&[vr(fmu, name)], &[*value])
            .expect("start value");
    }
    for (name, value) in reals {
        inst.set_real(&[vr(fmu, name)], &[*value])
            .expect("start value");
    }
    inst.setup_experiment(None, 0.0, None).expect("setup");
    inst.enter_initialization_mode().expect("enter init");
    inst.exit_initialization_mode().expect("exit init");
    inst
}

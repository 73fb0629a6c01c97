//! Shared by the integration tests: builds the C fixture FMU and gives the
//! closed-form oscillator solution to compare against.

#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use fmu_runner::Fmu;

/// The fixture sources.
pub const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures");

/// Compiles the fixture and zips it into `<dir>/oscillator.fmu`.
pub fn build_fmu(dir: &Path, extra_cflags: &[&str]) -> PathBuf {
    let so = dir.join("oscillator.so");
    let out = Command::new("gcc")
        .args([
            "-shared",
            "-fPIC",
            "-O2",
            "-fvisibility=hidden",
            "-Wall",
            "-Werror",
        ])
        .args(extra_cflags)
        .arg(Path::new(FIXTURES).join("oscillator.c"))
        .arg("-o")
        .arg(&so)
        .arg("-lm")
        .output()
        .expect("gcc must be installed to build the test FMU");
    assert!(
        out.status.success(),
        "gcc failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let fmu_path = dir.join("oscillator.fmu");
    let file = std::fs::File::create(&fmu_path).unwrap();
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let xml = std::fs::read(Path::new(FIXTURES).join("oscillator.xml")).unwrap();
    zip.start_file("modelDescription.xml", opts).unwrap();
    zip.write_all(&xml).unwrap();
    zip.start_file("binaries/linux64/oscillator.so", opts)
        .unwrap();
    zip.write_all(&std::fs::read(&so).unwrap()).unwrap();
    zip.start_file("resources/data.txt", opts).unwrap();
    zip.write_all(b"resource file\n").unwrap();
    zip.finish().unwrap();
    fmu_path
}

pub fn fixture() -> (tempfile::TempDir, Fmu) {
    let dir = tempfile::tempdir().unwrap();
    let path = build_fmu(dir.path(), &[]);
    let fmu = Fmu::from_file(&path).unwrap();
    (dir, fmu)
}

/// Closed-form solution of x'' + c x' + k x = f, x(0) = x0, x'(0) = v0 (underdamped).
pub fn closed_form(t: f64, k: f64, c: f64, x0: f64, v0: f64, f: f64) -> f64 {
    let w0 = k.sqrt();
    let zeta = c / (2.0 * w0);
    let wd = w0 * (1.0 - zeta * zeta).sqrt();
    let xe = f / k;
    let a = x0 - xe;
    xe + (-zeta * w0 * t).exp() * (a * (wd * t).cos() + (v0 + zeta * w0 * a) / wd * (wd * t).sin())
}

//! `fmu-bundle`: build and package every FMU of the workspace.
//!
//! ```text
//! cargo run -p fmu-bundler --release -- [--all | <fmu-crate>...] [--out target/fmu]
//!                                       [--workspace DIR] [--no-build] [--no-win64]
//! ```

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Parser;
use fmu_bundler::{Platform, Workspace, bundle_fmu, packages_to_build, select};

/// The environment variable that, set to `1`, has the same effect as `--no-win64`.
const NO_WIN64_ENV: &str = "FMU_BUNDLE_NO_WIN64";

/// Build the workspace's FMU crates (fmu/*) and write FMI 2.0 .fmu archives
/// with linux64 and win64 binaries.
#[derive(Parser, Debug)]
#[command(name = "fmu-bundle", version)]
struct Cli {
    /// Bundle every FMU crate under fmu/ (the default when no crate is named).
    #[arg(long, conflicts_with = "crates")]
    all: bool,
    /// FMU crates to bundle (package or library names).
    crates: Vec<String>,
    /// Output directory (default: <workspace>/target/fmu).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Workspace root (default: the workspace this tool was built in).
    #[arg(long)]
    workspace: Option<PathBuf>,
    /// Do not run cargo build; package the existing release artifacts.
    #[arg(long)]
    no_build: bool,
    /// Explicit opt-out: bundle the host platform (linux64) only, without
    /// the cross-compiled win64 DLLs (also FMU_BUNDLE_NO_WIN64=1).
    #[arg(long)]
    no_win64: bool,
}

fn no_win64_from_env() -> Result<bool> {
    match std::env::var(NO_WIN64_ENV) {
        Err(_) => Ok(false),
        Ok(v) if v.is_empty() || v == "0" => Ok(false),
        Ok(v) if v == "1" => Ok(true),
        Ok(v) => anyhow::bail!("{NO_WIN64_ENV} is '{v}'; allowed: 1 (skip win64) or 0/unset"),
    }
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    let host = Platform::host()?;
    let mut platforms = vec![host];
    if cli.no_win64 || no_win64_from_env()? {
        eprintln!("fmu-bundle: win64 skipped on request (--no-win64 or {NO_WIN64_ENV}=1)");
    } else if host != Platform::Win64 {
        platforms.push(Platform::Win64);
    }
    let ws = Workspace::from_env(cli.workspace.clone())?;
    let crates = ws.fmu_crates()?;
    let names = if cli.all {
        Vec::new()
    } else {
        cli.crates.clone()
    };
    let selected: Vec<_> = select(&crates, &names)?.into_iter().cloned().collect();
    if selected.is_empty() {
        eprintln!("fmu-bundle: no FMU crates under {}/fmu", ws.root.display());
        return Ok(());
    }
    if !cli.no_build {
        let packages = packages_to_build(&selected);
        for &platform in &platforms {
            ws.build_release(platform, &packages)?;
        }
    }
    let out = cli.out.clone().unwrap_or_else(|| ws.target_dir.join("fmu"));
    let dirs: Vec<_> = platforms.iter().map(|p| p.binaries_dir()).collect();
    for krate in &selected {
        let summary = bundle_fmu(&ws, krate, &platforms, &out)
            .with_context(|| format!("bundling {}", krate.package))?;
        println!(
            "fmu-bundle: {} ({} bytes, {} variables, {})",
            summary.path.display(),
            summary.size,
            summary.variables,
            dirs.join(" + ")
        );
    }
    Ok(())
}

//! `fmu-bundle`: build and package every FMU of the workspace.
//!
//! ```text
//! cargo run -p fmu-bundler --release -- [--all | <fmu-crate>...] [--out target/fmu]
//!                                       [--workspace DIR] [--no-build]
//! ```

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Parser;
use fmu_bundler::{Platform, Workspace, bundle_fmu, packages_to_build, select};

/// Build the workspace's FMU crates (fmu/*) and write FMI 2.0 .fmu archives.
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
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    let platform = Platform::host()?;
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
        ws.build_release(&packages_to_build(&selected))?;
    }
    let out = cli.out.clone().unwrap_or_else(|| ws.target_dir.join("fmu"));
    for krate in &selected {
        let summary = bundle_fmu(&ws, krate, platform, &out)
            .with_context(|| format!("bundling {}", krate.package))?;
        println!(
            "fmu-bundle: {} ({} bytes, {} variables)",
            summary.path.display(),
            summary.size,
            summary.variables
        );
    }
    Ok(())
}

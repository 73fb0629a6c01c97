//! `fmu-run`: simulate an FMI 2.0 Co-Simulation FMU from the command line.
//!
//! ```text
//! fmu-run model.fmu [--start T] [--stop T] [--step H | --steps-file F | --points-file F]
//!         [--set name=value ...] [--input in.csv] [--output out.csv]
//!         [--outputs a,b,c] [--quiet] [--log]
//! ```
//! Without `--output` the result CSV goes to stdout. The real-time factor is
//! printed to stderr at the end (unless `--quiet`).

use std::cell::Cell;
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use clap::Parser;
use fmu_runner::{
    Fmu, InputTable, LogMessage, SimulationOptions, Status, StepSchedule, StopReason, simulate,
};

/// Simulate an FMI 2.0 Co-Simulation FMU (linux64) and write the outputs as CSV.
#[derive(Parser, Debug)]
#[command(name = "fmu-run", version)]
struct Cli {
    /// The .fmu file.
    fmu: PathBuf,
    /// Start time [s] (default: DefaultExperiment startTime, else 0).
    #[arg(long)]
    start: Option<f64>,
    /// Stop time [s] (default: DefaultExperiment stopTime, else start + 1).
    #[arg(long)]
    stop: Option<f64>,
    /// Fixed communication step [s] (default: DefaultExperiment stepSize, else span/500).
    #[arg(long, conflicts_with_all = ["steps_file", "points_file"])]
    step: Option<f64>,
    /// File of successive step sizes (numbers separated by whitespace/commas, `#` comments).
    #[arg(long, conflicts_with = "points_file")]
    steps_file: Option<PathBuf>,
    /// File of absolute communication points.
    #[arg(long)]
    points_file: Option<PathBuf>,
    /// Start value `name=value` (repeatable); enumerations by item name or number.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Input table CSV: first column `time`, others named after input variables.
    #[arg(long)]
    input: Option<PathBuf>,
    /// Result CSV file (default: stdout).
    #[arg(long)]
    output: Option<PathBuf>,
    /// Comma-separated variables to record (default: all outputs).
    #[arg(long, value_delimiter = ',')]
    outputs: Option<Vec<String>>,
    /// No progress, no summary, only FMU messages of status warning or worse.
    #[arg(long)]
    quiet: bool,
    /// Turn FMU debug logging on (loggingOn, all categories).
    #[arg(long)]
    log: bool,
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    let fmu = Fmu::from_file(&cli.fmu).with_context(|| format!("loading {}", cli.fmu.display()))?;

    let step = if let Some(h) = cli.step {
        Some(StepSchedule::Fixed(h))
    } else if let Some(f) = &cli.steps_file {
        Some(StepSchedule::Sizes(StepSchedule::read_numbers(f)?))
    } else if let Some(f) = &cli.points_file {
        Some(StepSchedule::Points(StepSchedule::read_numbers(f)?))
    } else {
        None
    };
    let mut start_values = Vec::new();
    for s in &cli.set {
        let Some((name, value)) = s.split_once('=') else {
            bail!("--set '{s}': expected NAME=VALUE");
        };
        start_values.push((name.trim().to_owned(), value.to_owned()));
    }
    let input = cli
        .input
        .as_deref()
        .map(InputTable::from_csv_path)
        .transpose()?;

    let quiet = cli.quiet;
    let last_decile = Cell::new(0u32);
    let started = std::time::Instant::now();
    let progress = move |p: &fmu_runner::Progress| {
        // Report every 10 % of the time span, only for runs longer than a second.
        let decile = (p.fraction * 10.0).floor() as u32;
        if decile > last_decile.get() {
            last_decile.set(decile);
            if started.elapsed().as_secs_f64() > 1.0 {
                eprintln!("fmu-run: t = {:.6} s ({:.0} %)", p.time, p.fraction * 100.0);
            }
        }
    };
    let log_sink = Arc::new(move |m: &LogMessage| {
        if !quiet || !matches!(m.status, Status::Ok) {
            eprintln!("{m}");
        }
    });
    let options = SimulationOptions {
        start_time: cli.start,
        stop_time: cli.stop,
        step,
        start_values,
        input,
        outputs: cli.outputs.clone(),
        progress: if quiet {
            None
        } else {
            Some(Box::new(progress))
        },
        log_sink: Some(log_sink),
        logging_on: cli.log,
        ..SimulationOptions::default()
    };
    let result = simulate(&fmu, &options)?;
    match &cli.output {
        Some(path) => result.write_csv(path)?,
        None => result
            .write_csv_to(std::io::stdout().lock())
            .context("writing CSV to stdout")?,
    }
    if !quiet {
        if let StopReason::Discarded {
            at,
            last_successful_time,
            ..
        } = &result.stop_reason
        {
            eprintln!(
                "fmu-run: stopped early: step from t = {at} discarded (last successful time {})",
                last_successful_time.map_or_else(|| "unknown".to_owned(), |t| t.to_string())
            );
        }
        eprintln!(
            "fmu-run: {} steps, t = {} .. {} s, wall time {:.3} s, real-time factor {:.3}",
            result.steps,
            result.start_time,
            result.end_time,
            result.wall_time.as_secs_f64(),
            result.real_time_factor()
        );
    }
    Ok(())
}

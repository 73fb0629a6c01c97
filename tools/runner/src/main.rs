//! `fmu-run`: simulate an FMI 2.0 Co-Simulation FMU from the command line.
//!
//! ```text
//! fmu-run model.fmu [--start T] [--stop T] [--step H | --steps-file F | --points-file F]
//!         [--set name=value ...] [--input in.csv] [--output out.csv]
//!         [--outputs a,b,c] [--output-interval K] [--quiet] [--log]
//! ```
//! Without `--output` the result CSV goes to stdout, streamed while stepping.
//! At the end (unless `--quiet`) stderr gets the stepping real-time factor
//! and the wall time of each phase (load, initialization, stepping, total).
//! Exit codes: see [`EXIT_CODES`].

use std::cell::Cell;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, anyhow};
use clap::Parser;
use fmu_runner::{
    Fmu, InputTable, LogMessage, SimulationOptions, SimulationResult, Status, StepSchedule,
    StopReason, simulate_partial_csv,
};

/// The run reached the stop time.
const EXIT_COMPLETED: u8 = 0;
/// Usage or user error: bad arguments, unreadable or invalid files, an FMU
/// that cannot be loaded, an unknown variable, a bad or refused start value.
const EXIT_USER: u8 = 1;
/// The FMU answered fmi2Error, fmi2Fatal or fmi2Pending (or fmi2Instantiate
/// returned NULL) during instantiation, initialization, a step or termination.
const EXIT_FMU_ERROR: u8 = 2;
/// The run stopped before the stop time: the FMU answered fmi2Discard.
const EXIT_STOPPED_EARLY: u8 = 3;

/// The exit codes as printed by `--help`.
const EXIT_CODES: &str = "\
Exit codes:
  0  the run reached the stop time
  1  usage or user error: bad arguments, unreadable files, an FMU that cannot be
     loaded, an unknown variable (with suggestions), a bad or refused start value
  2  the FMU answered fmi2Error or fmi2Fatal (or fmi2Pending, or fmi2Instantiate
     returned NULL); the CSV holds the rows up to the failed step
  3  the run stopped early: the FMU answered fmi2Discard; the CSV ends at the
     last successful time
For 2 and 3 the time reached and the FMU's last message are printed on stderr.

Time column: t_k = start + k*h from the integer step index k, computed exactly
in decimal from the digits of start and h and rounded once (0.3, never
0.30000000000000004); the last row is the stop time.

Inputs (--input): before each step [t, t+h) every input is set to the table's
value at t, the step's start (continuous Reals interpolated linearly between
samples, all other inputs hold the last sample at or before t); the FMU sees
that value constant over the step. Before the first sample the first row
holds, after the last the last; at a repeated time the later row wins.";

/// Simulate an FMI 2.0 Co-Simulation FMU (linux64) and write the outputs as CSV.
#[derive(Parser, Debug)]
#[command(name = "fmu-run", version, allow_negative_numbers = true, after_help = EXIT_CODES)]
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
    /// Start value `name=value` (repeatable); enumerations and Integer switches
    /// by number or item name.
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
    /// Write a row every K communication steps (default 1: every step); the
    /// start row and the last row are always written.
    #[arg(long, value_name = "K", value_parser = parse_interval)]
    output_interval: Option<std::num::NonZeroUsize>,
    /// No progress, no summary, only FMU messages of status warning or worse.
    #[arg(long)]
    quiet: bool,
    /// Turn FMU debug logging on (loggingOn, all categories).
    #[arg(long)]
    log: bool,
    /// Where the CSV is formatted: `thread` (a writer thread beside the
    /// stepping, which overlaps the two when a core is free) or `inline`
    /// (on the stepping thread: one core per run, for as many runs at once
    /// as cores). The bytes are the same.
    #[arg(long, value_enum, default_value_t = CsvWriter::Thread)]
    csv_writer: CsvWriter,
}

/// `--csv-writer`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum CsvWriter {
    /// A writer thread of its own.
    Thread,
    /// The stepping thread.
    Inline,
}

/// `--output-interval K`: a whole number of communication steps, at least 1.
fn parse_interval(text: &str) -> Result<std::num::NonZeroUsize, String> {
    text.trim()
        .parse::<usize>()
        .ok()
        .and_then(std::num::NonZeroUsize::new)
        .ok_or_else(|| {
            format!("'{text}' is not allowed: a whole number of communication steps, at least 1")
        })
}

/// The last messages the FMU itself sent (not the runner's notes).
#[derive(Default)]
struct LastMessages {
    any: Option<LogMessage>,
    not_ok: Option<LogMessage>,
}

impl LastMessages {
    /// The last message of status warning or worse, else the last message.
    fn describe(&self) -> String {
        self.not_ok.as_ref().or(self.any.as_ref()).map_or_else(
            || "none (the FMU logged nothing; --log turns its debug logging on)".to_owned(),
            ToString::to_string,
        )
    }
}

/// Why `run` did not produce a result.
struct Failure {
    error: anyhow::Error,
    /// The start time, once the FMU is loaded (a failure before the first step).
    start: Option<f64>,
}

impl<E: Into<anyhow::Error>> From<E> for Failure {
    fn from(e: E) -> Self {
        Self {
            error: e.into(),
            start: None,
        }
    }
}

/// The exit code of an error: FMU statuses are 2 or 3, everything else 1.
fn exit_code(error: &anyhow::Error) -> u8 {
    match error.downcast_ref::<fmu_runner::Error>() {
        Some(fmu_runner::Error::Status { .. } | fmu_runner::Error::InstantiateFailed { .. }) => {
            EXIT_FMU_ERROR
        }
        Some(fmu_runner::Error::Discard { .. }) => EXIT_STOPPED_EARLY,
        _ => EXIT_USER,
    }
}

fn schedule(cli: &Cli) -> Result<Option<StepSchedule>> {
    Ok(if let Some(h) = cli.step {
        Some(StepSchedule::Fixed(h))
    } else if let Some(f) = &cli.steps_file {
        Some(StepSchedule::Sizes(StepSchedule::read_numbers(f)?))
    } else if let Some(f) = &cli.points_file {
        Some(StepSchedule::Points(StepSchedule::read_numbers(f)?))
    } else {
        None
    })
}

/// A finished run and the wall time of loading the FMU (unzip, parse, dlopen).
struct Run {
    result: SimulationResult,
    load_time: Duration,
}

fn run(cli: &Cli, last: &Arc<Mutex<LastMessages>>) -> Result<Run, Failure> {
    let load_start = Instant::now();
    let fmu = Fmu::from_file(&cli.fmu).with_context(|| format!("loading {}", cli.fmu.display()))?;
    let load_time = load_start.elapsed();
    let step = schedule(cli)?;
    let mut start_values = Vec::new();
    for s in &cli.set {
        let Some((name, value)) = s.split_once('=') else {
            return Err(anyhow!("--set '{s}': expected NAME=VALUE").into());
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
    let started = Instant::now();
    let progress = move |p: &fmu_runner::Progress| {
        // Report every 10 % of the time span, only for runs longer than a second.
        let decile = (p.fraction * 10.0).floor() as u32;
        if decile > last_decile.get() {
            last_decile.set(decile);
            if started.elapsed().as_secs_f64() > 1.0 {
                eprintln!("fmu-run: t = {} s ({:.0} %)", p.time, p.fraction * 100.0);
            }
        }
    };
    let store = last.clone();
    let log_sink = Arc::new(move |m: &LogMessage| {
        if m.category != "fmu-runner"
            && let Ok(mut last) = store.lock()
        {
            if m.status != Status::Ok {
                last.not_ok = Some(m.clone());
            }
            last.any = Some(m.clone());
        }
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
        output_interval: cli.output_interval,
        progress: if quiet {
            None
        } else {
            Some(Box::new(progress))
        },
        log_sink: Some(log_sink),
        logging_on: cli.log,
        csv_inline: cli.csv_writer == CsvWriter::Inline,
        ..SimulationOptions::default()
    };
    let start = cli
        .start
        .or_else(|| fmu.model_description().default_experiment?.start_time)
        .unwrap_or(0.0);
    let failure = |e: fmu_runner::Error| Failure {
        error: e.into(),
        start: Some(start),
    };
    // The CSV is streamed while stepping; the file is created only once
    // initialization has succeeded.
    let result = match &cli.output {
        Some(path) => {
            let file = LazyFile {
                path: path.clone(),
                file: None,
            };
            simulate_partial_csv(&fmu, &options, file, path).map_err(failure)?
        }
        None => simulate_partial_csv(
            &fmu,
            &options,
            // the writer thread takes it (a lock cannot move threads);
            // its 64 KiB buffer makes the writes whole blocks anyway
            std::io::stdout(),
            Path::new("<stdout>"),
        )
        .map_err(failure)?,
    };
    Ok(Run { result, load_time })
}

/// A file created at the first write (so a run that fails in initialization
/// leaves no CSV behind, as before streaming).
struct LazyFile {
    path: PathBuf,
    file: Option<std::fs::File>,
}

impl LazyFile {
    fn file(&mut self) -> std::io::Result<&mut std::fs::File> {
        if self.file.is_none() {
            let f = std::fs::File::create(&self.path).map_err(|e| {
                std::io::Error::new(e.kind(), format!("creating {}: {e}", self.path.display()))
            })?;
            self.file = Some(f);
        }
        Ok(self.file.as_mut().expect("just created"))
    }
}

impl Write for LazyFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file()?.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match &mut self.file {
            Some(f) => f.flush(),
            None => Ok(()),
        }
    }
}

/// The end-of-run summary: the stepping real-time factor, then the wall time
/// of each phase.
fn summary(run: &Run, total: Duration) -> String {
    let r = &run.result;
    format!(
        "fmu-run: {} steps, t = {} .. {} s, real-time factor {:.3} (stepping; {:.3} over the total wall time)\n\
         fmu-run: wall time: load {:.6} s, initialization {:.6} s, stepping {:.6} s, total {:.6} s",
        r.steps,
        r.start_time,
        r.end_time,
        r.stepping_real_time_factor(),
        (r.end_time - r.start_time) / total.as_secs_f64(),
        run.load_time.as_secs_f64(),
        r.init_time.as_secs_f64(),
        r.stepping_time.as_secs_f64(),
        total.as_secs_f64(),
    )
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // --help and --version print to stdout and succeed; usage errors
            // print clap's message (no backtrace) and exit 1, not clap's 2.
            let code = if e.use_stderr() {
                EXIT_USER
            } else {
                EXIT_COMPLETED
            };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let last = Arc::new(Mutex::new(LastMessages::default()));
    let last_message = || last.lock().map(|l| l.describe()).unwrap_or_default();
    let total_start = Instant::now();
    match run(&cli, &last) {
        Ok(run) => {
            let total = total_start.elapsed();
            let result = &run.result;
            let code = match &result.stop_reason {
                StopReason::Completed => EXIT_COMPLETED,
                StopReason::Discarded {
                    at,
                    last_successful_time,
                    terminated,
                } => {
                    eprintln!(
                        "fmu-run: stopped early at t = {at} s: fmi2DoStep discarded the step \
                         (last successful time {}, terminated {})",
                        last_successful_time
                            .map_or_else(|| "unknown".to_owned(), |t| t.to_string()),
                        terminated.map_or_else(|| "unknown".to_owned(), |t| t.to_string()),
                    );
                    EXIT_STOPPED_EARLY
                }
                StopReason::Failed {
                    at,
                    function,
                    status,
                } => {
                    eprintln!("fmu-run: error: {function} returned {status} at t = {at} s");
                    if *status == Status::Discard {
                        EXIT_STOPPED_EARLY
                    } else {
                        EXIT_FMU_ERROR
                    }
                }
            };
            if code != EXIT_COMPLETED {
                eprintln!(
                    "fmu-run: time reached: {} s; last FMU message: {}",
                    result.end_time,
                    last_message()
                );
            }
            if !cli.quiet {
                eprintln!("{}", summary(&run, total));
            }
            ExitCode::from(code)
        }
        Err(Failure { error, start }) => {
            // `{:#}` prints the context chain on one line; never Debug, which
            // would add a backtrace under RUST_BACKTRACE=1.
            eprintln!("fmu-run: error: {error:#}");
            let code = exit_code(&error);
            if code != EXIT_USER {
                let reached =
                    start.map_or_else(|| "unknown".to_owned(), |t| format!("{t} s (the start)"));
                eprintln!(
                    "fmu-run: time reached: {reached}, initialization did not complete; last FMU message: {}",
                    last_message()
                );
            }
            ExitCode::from(code)
        }
    }
}

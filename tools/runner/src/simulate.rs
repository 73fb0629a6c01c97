//! A complete Co-Simulation run: start values, input table, stepping,
//! recording, early stop on fmi2Discard, wall time and real-time factor.

use std::io::Write;
use std::path::Path;
use std::time::{Duration, Instant};

use crate::csv_out::CsvRows;
use crate::error::{Error, Result};
use crate::ffi::{Instance, InstanceOptions, LogSink, Status, stderr_sink};
use crate::fmu::Fmu;
use crate::input::{InputTable, Interpolation};
use crate::model_description::{Causality, Variability, VariableType};
use crate::schedule::StepSchedule;

/// Default number of steps when neither the caller nor the DefaultExperiment
/// gives a step size.
pub const DEFAULT_STEPS: u32 = 500;

/// Progress of a running simulation, reported after each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Simulation time reached.
    pub time: f64,
    /// Start time of the run.
    pub start: f64,
    /// Stop time of the run.
    pub stop: f64,
    /// Fraction of the time span done, 0..=1.
    pub fraction: f64,
    /// Steps done.
    pub steps: usize,
}

/// A progress callback.
pub type ProgressFn = Box<dyn Fn(&Progress)>;

/// Options of [`simulate`]. `Default` runs the DefaultExperiment with all outputs.
#[derive(Default)]
pub struct SimulationOptions {
    /// Start time (default: DefaultExperiment startTime, else 0).
    pub start_time: Option<f64>,
    /// Stop time (default: DefaultExperiment stopTime, else start + 1).
    pub stop_time: Option<f64>,
    /// Tolerance passed to fmi2SetupExperiment (default: DefaultExperiment tolerance).
    pub tolerance: Option<f64>,
    /// Communication steps (default: DefaultExperiment stepSize, else
    /// span / [`DEFAULT_STEPS`]).
    pub step: Option<StepSchedule>,
    /// Start values as (variable name, text), set before initialization.
    pub start_values: Vec<(String, String)>,
    /// Input signals, set before every step.
    pub input: Option<InputTable>,
    /// Variables to record (default: all outputs).
    pub outputs: Option<Vec<String>>,
    /// Record a row every this many communication steps (default: every
    /// step). The start row and the row of the last point reached are
    /// always recorded; the steps in between are not read at all.
    pub output_interval: Option<std::num::NonZeroUsize>,
    /// Called after every step.
    pub progress: Option<ProgressFn>,
    /// Where FMU log messages go (default: stderr).
    pub log_sink: Option<LogSink>,
    /// `loggingOn` for fmi2Instantiate and fmi2SetDebugLogging.
    pub logging_on: bool,
    /// Instance name (default: the model identifier).
    pub instance_name: Option<String>,
    /// [`simulate_partial_csv`] formats and writes the CSV on the stepping
    /// thread instead of a writer thread of its own: one core per run, for
    /// running as many runs at once as there are cores (default: the writer
    /// thread, which overlaps the formatting with the stepping when a core
    /// is free). The bytes are the same.
    pub csv_inline: bool,
}

/// Why a simulation ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StopReason {
    /// The stop time was reached.
    Completed,
    /// fmi2DoStep returned fmi2Discard: the run stopped early.
    Discarded {
        /// Communication point of the discarded step.
        at: f64,
        /// fmi2GetRealStatus(fmi2LastSuccessfulTime), when available.
        last_successful_time: Option<f64>,
        /// fmi2GetBooleanStatus(fmi2Terminated), when available.
        terminated: Option<bool>,
    },
    /// An fmi2 function answered fmi2Error, fmi2Fatal or fmi2Pending after
    /// initialization (from [`simulate_partial`] only; [`simulate`] turns
    /// this into [`Error::Status`]). The rows end at `at`.
    Failed {
        /// Communication point reached (start of the failed step).
        at: f64,
        /// The fmi2 function that failed.
        function: &'static str,
        /// What it returned.
        status: Status,
    },
}

/// The recorded result of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationResult {
    /// Column names: `time`, then the recorded variables.
    pub columns: Vec<String>,
    /// One row per communication point (the start included), same order as `columns`.
    pub rows: Vec<Vec<f64>>,
    /// Why the run ended.
    pub stop_reason: StopReason,
    /// Start time.
    pub start_time: f64,
    /// Last simulated time reached.
    pub end_time: f64,
    /// Communication steps done.
    pub steps: usize,
    /// Wall-clock time of initialization plus stepping (fmi2Instantiate to
    /// fmi2FreeInstance).
    pub wall_time: Duration,
    /// Wall-clock time of fmi2Instantiate, fmi2SetupExperiment, the start
    /// values, the inputs at the start and fmi2Enter/ExitInitializationMode.
    pub init_time: Duration,
    /// Wall-clock time of the stepping loop: every fmi2DoStep with its input
    /// setting, reading the outputs at each communication point (the start
    /// included) and, for [`simulate_partial_csv`], writing them.
    pub stepping_time: Duration,
}

impl SimulationResult {
    /// Simulated seconds per wall-clock second of the whole run
    /// ([`SimulationResult::wall_time`], initialization included).
    pub fn real_time_factor(&self) -> f64 {
        ratio(self.end_time - self.start_time, self.wall_time)
    }

    /// Simulated seconds per wall-clock second of the stepping loop
    /// ([`SimulationResult::stepping_time`]): the real-time factor of the
    /// simulation proper, initialization excluded.
    pub fn stepping_real_time_factor(&self) -> f64 {
        ratio(self.end_time - self.start_time, self.stepping_time)
    }

    /// The index of a column.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// A whole column by name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.column_index(name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }

    /// Writes the table as CSV (header row, then one row per time; numbers in
    /// shortest round-trip positional form, see [`crate::csv_out`]).
    pub fn write_csv_to<W: Write>(&self, writer: W) -> std::result::Result<(), csv::Error> {
        let mut w = CsvRows::new(writer, &self.columns)?;
        for row in &self.rows {
            w.row(row)?;
        }
        w.finish()?;
        Ok(())
    }

    /// Writes the table as a CSV file.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let file = std::fs::File::create(path).map_err(|source| Error::Io {
            action: "creating",
            path: path.to_path_buf(),
            source,
        })?;
        self.write_csv_to(std::io::BufWriter::new(file))
            .map_err(|source| Error::Csv {
                path: path.to_path_buf(),
                source,
            })
    }
}

fn ratio(simulated: f64, wall: Duration) -> f64 {
    let wall = wall.as_secs_f64();
    if wall > 0.0 {
        simulated / wall
    } else {
        f64::INFINITY
    }
}

/// Value references of the recorded variables, grouped by type, with the
/// buffers one row is read into (reused: no allocation per row for Reals).
struct Recorder {
    real_cols: Vec<usize>,
    real_vrs: Vec<u32>,
    real_values: Vec<f64>,
    int_cols: Vec<usize>,
    int_vrs: Vec<u32>,
    int_values: Vec<i32>,
    bool_cols: Vec<usize>,
    bool_vrs: Vec<u32>,
    bool_values: Vec<std::ffi::c_int>,
    /// Where the Reals start in the row when they are one run of columns:
    /// then fmi2GetReal writes straight into the row.
    real_run: Option<usize>,
    /// Otherwise the runs of consecutive columns the Reals fill (Booleans
    /// between them, as a rover's wheel table has): `(first column, first
    /// index in real_values, length)`, each copied as a slice.
    real_runs: Vec<(usize, usize, usize)>,
    row: Vec<f64>,
}

impl Recorder {
    /// Reads the recorded variables at `time` into [`Recorder::row`]'s buffer.
    fn read(&mut self, inst: &mut Instance<'_>, time: f64) -> Result<&[f64]> {
        self.row[0] = time;
        if let Some(first) = self.real_run {
            let n = self.real_vrs.len();
            inst.get_real_into(&self.real_vrs, &mut self.row[first + 1..first + 1 + n])?;
        } else if !self.real_vrs.is_empty() {
            inst.get_real_into(&self.real_vrs, &mut self.real_values)?;
            for &(col, k, n) in &self.real_runs {
                self.row[col + 1..col + 1 + n].copy_from_slice(&self.real_values[k..k + n]);
            }
        }
        if !self.int_vrs.is_empty() {
            inst.get_integer_into(&self.int_vrs, &mut self.int_values)?;
            for (&col, &v) in self.int_cols.iter().zip(&self.int_values) {
                self.row[col + 1] = f64::from(v);
            }
        }
        if !self.bool_vrs.is_empty() {
            inst.get_boolean_into(&self.bool_vrs, &mut self.bool_values)?;
            for (&col, &v) in self.bool_cols.iter().zip(&self.bool_values) {
                self.row[col + 1] = if v != 0 { 1.0 } else { 0.0 };
            }
        }
        Ok(&self.row)
    }
}

/// Where the rows of a run go: kept in memory, or streamed as CSV.
trait RowSink {
    fn push(&mut self, row: &[f64]) -> Result<()>;
    /// Called once after the last row.
    fn flush(&mut self) -> Result<()> {
        Ok(())
    }
}

impl RowSink for Vec<Vec<f64>> {
    fn push(&mut self, row: &[f64]) -> Result<()> {
        Vec::push(self, row.to_vec());
        Ok(())
    }
}

/// An input column bound to a variable.
struct BoundInput {
    column: usize,
    vr: u32,
    var_type: VariableType,
    mode: Interpolation,
}

fn bind_inputs(fmu: &Fmu, table: &InputTable) -> Result<Vec<BoundInput>> {
    let err = |message: String| Error::Input {
        source_name: table.source().to_owned(),
        message,
    };
    let mut out = Vec::new();
    for (column, name) in table.columns().iter().enumerate() {
        let var = fmu.variable(name).ok_or_else(|| {
            err(format!(
                "column '{name}' names no variable of the model{}",
                crate::names::did_you_mean(&crate::names::similar_variables(
                    fmu.model_description(),
                    name
                ))
            ))
        })?;
        let settable = var.causality == Causality::Input
            || (var.causality == Causality::Parameter && var.variability == Variability::Tunable);
        if !settable {
            return Err(err(format!(
                "column '{name}': variable has causality {}, expected input (or tunable parameter)",
                var.causality.as_str()
            )));
        }
        if var.var_type == VariableType::String {
            return Err(err(format!(
                "column '{name}': String inputs cannot come from a numeric table"
            )));
        }
        let mode =
            if var.var_type == VariableType::Real && var.variability == Variability::Continuous {
                Interpolation::Linear
            } else {
                Interpolation::Hold
            };
        out.push(BoundInput {
            column,
            vr: var.value_reference,
            var_type: var.var_type,
            mode,
        });
    }
    Ok(out)
}

fn apply_inputs(
    inst: &mut Instance<'_>,
    table: &InputTable,
    inputs: &[BoundInput],
    t: f64,
) -> Result<()> {
    for b in inputs {
        let v = table.value_at(b.column, t, b.mode);
        match b.var_type {
            VariableType::Real => inst.set_real(&[b.vr], &[v])?,
            VariableType::Integer | VariableType::Enumeration => {
                inst.set_integer(&[b.vr], &[v.round() as i32])?
            }
            VariableType::Boolean => inst.set_boolean(&[b.vr], &[v != 0.0])?,
            VariableType::String => Status::Ok,
        };
    }
    Ok(())
}

fn recorder(fmu: &Fmu, names: &[String]) -> Result<Recorder> {
    let mut r = Recorder {
        real_cols: Vec::new(),
        real_vrs: Vec::new(),
        real_values: Vec::new(),
        int_cols: Vec::new(),
        int_vrs: Vec::new(),
        int_values: Vec::new(),
        bool_cols: Vec::new(),
        bool_vrs: Vec::new(),
        bool_values: Vec::new(),
        real_run: None,
        real_runs: Vec::new(),
        row: vec![0.0; names.len() + 1],
    };
    for (col, name) in names.iter().enumerate() {
        let var = fmu.require_variable(name)?;
        let vr = var.value_reference;
        match var.var_type {
            VariableType::Real => {
                r.real_cols.push(col);
                r.real_vrs.push(vr);
            }
            VariableType::Integer | VariableType::Enumeration => {
                r.int_cols.push(col);
                r.int_vrs.push(vr);
            }
            VariableType::Boolean => {
                r.bool_cols.push(col);
                r.bool_vrs.push(vr);
            }
            VariableType::String => {
                return Err(Error::InvalidValue {
                    name: name.clone(),
                    value: String::new(),
                    reason: "String variables cannot be recorded in the numeric result".to_owned(),
                });
            }
        }
    }
    r.real_values = vec![0.0; r.real_vrs.len()];
    r.real_run = r.real_cols.first().copied().filter(|&first| {
        r.real_cols
            .iter()
            .enumerate()
            .all(|(k, &col)| col == first + k)
    });
    for (k, &col) in r.real_cols.iter().enumerate() {
        match r.real_runs.last_mut() {
            Some((first, _, n)) if *first + *n == col => *n += 1,
            _ => r.real_runs.push((col, k, 1)),
        }
    }
    r.int_values = vec![0; r.int_vrs.len()];
    r.bool_values = vec![0; r.bool_vrs.len()];
    Ok(r)
}

/// Runs a complete simulation of `fmu` and records the selected variables.
///
/// A step the FMU discards ends the run early with
/// [`StopReason::Discarded`]; an fmi2Error, fmi2Fatal or fmi2Pending anywhere
/// is an [`Error::Status`].
pub fn simulate(fmu: &Fmu, options: &SimulationOptions) -> Result<SimulationResult> {
    let result = simulate_partial(fmu, options)?;
    match result.stop_reason {
        StopReason::Failed {
            function,
            status: Status::Discard,
            ..
        } => Err(Error::Discard { function }),
        StopReason::Failed {
            function, status, ..
        } => Err(Error::Status { function, status }),
        _ => Ok(result),
    }
}

/// Like [`simulate`], but an FMU that fails after initialization (fmi2Error,
/// fmi2Fatal or fmi2Pending from fmi2DoStep, an input setter, fmi2Terminate)
/// gives the rows recorded so far with [`StopReason::Failed`] instead of an
/// error. Failures before the first step are still errors.
pub fn simulate_partial(fmu: &Fmu, options: &SimulationOptions) -> Result<SimulationResult> {
    let (mut result, rows) = run(fmu, options, |_, _| Ok(Vec::new()))?;
    result.rows = rows;
    Ok(result)
}

/// Like [`simulate_partial`], but streams the table as CSV into `writer`
/// while stepping instead of keeping it ([`SimulationResult::rows`] is
/// empty): the header once initialization has succeeded (nothing is written
/// when it fails), then a row per communication point, flushed before the
/// stepping clock stops, so [`SimulationResult::stepping_time`] includes the
/// writing. The bytes are those of [`SimulationResult::write_csv_to`].
/// `target` names the destination in write errors.
///
/// The formatting and writing run on a second thread ([`ThreadedCsv`]): the
/// stepping thread copies each row into a batch and hands full batches
/// over, so on a machine with a free core the CSV's cost (≈ 4–5 µs per row
/// of 121 numbers of a rover run, about half its stepping, 18 Dec 2026)
/// overlaps the FMU's stepping instead of adding to it. With
/// [`SimulationOptions::csv_inline`] the stepping thread writes each row
/// itself.
pub fn simulate_partial_csv<W: Write + Send>(
    fmu: &Fmu,
    options: &SimulationOptions,
    writer: W,
    target: &Path,
) -> Result<SimulationResult> {
    let io_error = |source| write_error(target, source);
    if options.csv_inline {
        let (result, _sink) = run(fmu, options, |columns, _| {
            Ok(InlineCsv {
                rows: CsvRows::new(writer, columns).map_err(io_error)?,
                target,
            })
        })?;
        return Ok(result);
    }
    std::thread::scope(|scope| {
        let (result, _sink) = run(fmu, options, |columns, expected_rows| {
            let rows = CsvRows::new(writer, columns).map_err(io_error)?;
            Ok(ThreadedCsv::start(
                scope,
                rows,
                columns.len(),
                expected_rows,
                target,
            ))
        })?;
        Ok(result)
    })
}

/// Values (rows × columns) per batch handed to the writer thread: large
/// enough that the hand-over (a channel send, a thread wake-up) is rare
/// against the stepping and formatting, small enough that a run's memory
/// stays a few batches (64 KiB each). By values, not rows: with batches of
/// 64 rows a run recording one output woke the writer every 64 steps, and
/// on this project's VM those wake-ups (a futex wake, an inter-processor
/// interrupt through the hypervisor) took 7 % of a `rover_mer` run's wall
/// time (`perf`, 17 Dec 2026).
const CSV_BATCH_VALUES: usize = 8192;
/// The fewest rows per batch (wide tables).
const CSV_BATCH_MIN_ROWS: usize = 64;
/// Batches in flight (filled and waiting for the writer) before the
/// stepping thread waits for it.
const CSV_BATCHES_IN_FLIGHT: usize = 4;
/// Near the end of a run a batch is handed over once it holds a quarter of
/// the rows still to come (at least [`CSV_TAIL_MIN_ROWS`]): the batches
/// shrink toward the last row, so the writer has a few rows left to format
/// when the stepping ends instead of a whole batch. Rows are streamed while
/// stepping and the stepping clock stops only once they are written: with
/// full batches to the end, the last one (67 rows of a rover's 121 columns,
/// ≈ 0.3–0.7 ms)
/// was formatted after the last step, 5–8 % of a 10 s `rover_mer` run's
/// stepping time (17 Dec 2026). A dozen more hand-overs per run.
const CSV_TAIL_MIN_ROWS: usize = 4;

/// A [`CsvRows`] writer on the stepping thread
/// ([`SimulationOptions::csv_inline`]).
struct InlineCsv<'p, W: Write> {
    rows: CsvRows<W>,
    target: &'p Path,
}

impl<W: Write> RowSink for InlineCsv<'_, W> {
    fn push(&mut self, row: &[f64]) -> Result<()> {
        self.rows.row(row).map_err(|e| write_error(self.target, e))
    }

    fn flush(&mut self) -> Result<()> {
        self.rows.flush().map_err(|e| write_error(self.target, e))
    }
}

/// A failure writing the CSV to `target`.
fn write_error(target: &Path, source: std::io::Error) -> Error {
    Error::Io {
        action: "writing",
        path: target.to_path_buf(),
        source,
    }
}

/// Whether a batch of `rows` rows (of at most `capacity_rows`) goes to the
/// writer now, `remaining` rows before the expected end of the run: when it
/// is full, or near the end once it holds a quarter of what remains
/// ([`CSV_TAIL_MIN_ROWS`] at least). (A run that ends early leaves its rows
/// for the flush.)
fn hand_over_due(rows: usize, capacity_rows: usize, remaining: usize) -> bool {
    rows >= capacity_rows.min((remaining / 4).max(CSV_TAIL_MIN_ROWS))
}

/// A [`CsvRows`] writer on its own (scoped) thread. Rows are copied into a
/// flat batch of whole rows ([`CSV_BATCH_VALUES`] values); a full batch goes to the writer
/// through a bounded channel and an empty one comes back for reuse, so
/// there is no allocation per row. The writer formats the rows in order:
/// the bytes are those of the same [`CsvRows`] called row by row. A write
/// error stops the writer; the stepping thread reports it at its next
/// hand-over or at [`RowSink::flush`].
struct ThreadedCsv<'scope, 'p, W: Write + Send + 'scope> {
    columns: usize,
    /// Values per batch ([`CSV_BATCH_VALUES`], whole rows).
    capacity: usize,
    /// Rows the run is expected to push in all (the sink shrinks its batches
    /// toward the end, [`CSV_TAIL_MIN_ROWS`]); rows pushed so far.
    expected_rows: usize,
    pushed_rows: usize,
    batch: Vec<f64>,
    full: Option<std::sync::mpsc::SyncSender<Vec<f64>>>,
    empty: std::sync::mpsc::Receiver<Vec<f64>>,
    writer: Option<std::thread::ScopedJoinHandle<'scope, std::io::Result<()>>>,
    target: &'p Path,
    _rows: std::marker::PhantomData<W>,
}

impl<'scope, 'p, W: Write + Send + 'scope> ThreadedCsv<'scope, 'p, W> {
    fn start<'env>(
        scope: &'scope std::thread::Scope<'scope, 'env>,
        mut rows: CsvRows<W>,
        columns: usize,
        expected_rows: usize,
        target: &'p Path,
    ) -> Self {
        let capacity = (CSV_BATCH_VALUES / columns.max(1)).max(CSV_BATCH_MIN_ROWS) * columns;
        let (full_tx, full_rx) = std::sync::mpsc::sync_channel::<Vec<f64>>(CSV_BATCHES_IN_FLIGHT);
        let (empty_tx, empty_rx) = std::sync::mpsc::channel::<Vec<f64>>();
        let writer = scope.spawn(move || -> std::io::Result<()> {
            for mut batch in full_rx {
                for row in batch.chunks_exact(columns) {
                    rows.row(row)?;
                }
                batch.clear();
                // the stepping thread may have finished: then nobody reuses it
                let _ = empty_tx.send(batch);
            }
            rows.flush()
        });
        Self {
            columns,
            capacity,
            expected_rows,
            pushed_rows: 0,
            batch: Vec::with_capacity(capacity),
            full: Some(full_tx),
            empty: empty_rx,
            writer: Some(writer),
            target,
            _rows: std::marker::PhantomData,
        }
    }

    fn error(&self, source: std::io::Error) -> Error {
        write_error(self.target, source)
    }

    /// Ends the writer thread and returns its result (a write error, or a
    /// panic reported as an error).
    fn join(&mut self) -> Result<()> {
        self.full = None;
        match self.writer.take().map(|h| h.join()) {
            None | Some(Ok(Ok(()))) => Ok(()),
            Some(Ok(Err(e))) => Err(self.error(e)),
            Some(Err(_)) => {
                Err(self.error(std::io::Error::other("the CSV writer thread panicked")))
            }
        }
    }

    /// Hands the current batch to the writer and takes an empty one.
    fn hand_over(&mut self) -> Result<()> {
        let next = self
            .empty
            .try_recv()
            .unwrap_or_else(|_| Vec::with_capacity(self.capacity));
        let batch = std::mem::replace(&mut self.batch, next);
        let sent = self.full.as_ref().is_some_and(|tx| tx.send(batch).is_ok());
        if sent {
            Ok(())
        } else {
            // the writer stopped: its error says why
            self.join()?;
            Err(self.error(std::io::Error::other("the CSV writer thread stopped")))
        }
    }
}

impl<'scope, W: Write + Send + 'scope> RowSink for ThreadedCsv<'scope, '_, W> {
    fn push(&mut self, row: &[f64]) -> Result<()> {
        debug_assert_eq!(row.len(), self.columns);
        self.batch.extend_from_slice(row);
        self.pushed_rows += 1;
        if hand_over_due(
            self.batch.len() / self.columns.max(1),
            self.capacity / self.columns.max(1),
            self.expected_rows.saturating_sub(self.pushed_rows),
        ) {
            self.hand_over()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        if !self.batch.is_empty() {
            self.hand_over()?;
        }
        self.join()
    }
}

impl<'scope, W: Write + Send + 'scope> Drop for ThreadedCsv<'scope, '_, W> {
    fn drop(&mut self) {
        // a run that ended in an error: stop the writer (the scope joins it)
        self.full = None;
    }
}

/// The run behind [`simulate_partial`] and [`simulate_partial_csv`]: the rows
/// go to the sink `make_sink` creates once initialization has succeeded
/// (given the columns and the number of rows a completed run records).
fn run<S: RowSink>(
    fmu: &Fmu,
    options: &SimulationOptions,
    make_sink: impl FnOnce(&[String], usize) -> Result<S>,
) -> Result<(SimulationResult, S)> {
    let md = fmu.model_description();
    let cs = md
        .co_simulation
        .as_ref()
        .ok_or_else(|| Error::NotCoSimulation {
            model: md.model_name.clone(),
        })?;
    let de = md.default_experiment.unwrap_or_default();
    let start = options.start_time.or(de.start_time).unwrap_or(0.0);
    let stop = options.stop_time.or(de.stop_time).unwrap_or(start + 1.0);
    let tolerance = options.tolerance.or(de.tolerance);
    let schedule = match (&options.step, de.step_size) {
        (Some(s), _) => s.clone(),
        (None, Some(h)) => StepSchedule::Fixed(h),
        (None, None) => StepSchedule::Fixed((stop - start) / f64::from(DEFAULT_STEPS)),
    };
    let points = schedule.communication_points(start, stop)?;

    let names: Vec<String> = match &options.outputs {
        Some(list) => list.clone(),
        None => md
            .outputs()
            .into_iter()
            .filter(|v| v.var_type != VariableType::String)
            .map(|v| v.name.clone())
            .collect(),
    };
    let mut rec = recorder(fmu, &names)?;
    let mut columns = vec!["time".to_owned()];
    columns.extend(names);
    let inputs = match &options.input {
        Some(table) => bind_inputs(fmu, table)?,
        None => Vec::new(),
    };
    for (name, _) in &options.start_values {
        fmu.require_variable(name)?;
    }

    let instance_options = InstanceOptions {
        visible: false,
        logging_on: options.logging_on,
        log_sink: options.log_sink.clone().unwrap_or_else(stderr_sink),
    };
    let name = options
        .instance_name
        .clone()
        .unwrap_or_else(|| cs.model_identifier.clone());
    let wall_start = Instant::now();
    let mut inst = fmu.instantiate(&name, &instance_options)?;

    if !cs.can_handle_variable_communication_step_size {
        let h0 = points[0] - start;
        let uneven = points
            .windows(2)
            .any(|w| ((w[1] - w[0]) - h0).abs() > 1e-9 * h0.abs());
        if uneven {
            inst.log(
                Status::Warning,
                "fmu-runner",
                "the FMU does not declare canHandleVariableCommunicationStepSize, but the schedule has steps of different sizes",
            );
        }
    }

    inst.setup_experiment(tolerance, start, Some(stop))?;
    for (var, text) in &options.start_values {
        inst.set_from_str(var, text).map_err(|e| match e {
            e @ (Error::InvalidValue { .. } | Error::UnknownVariable { .. }) => e,
            other => Error::InvalidValue {
                name: var.clone(),
                value: text.clone(),
                reason: format!("the FMU refused the start value: {other}"),
            },
        })?;
    }
    if let Some(table) = &options.input {
        apply_inputs(&mut inst, table, &inputs, start)?;
    }
    inst.enter_initialization_mode()?;
    inst.exit_initialization_mode()?;
    let init_time = wall_start.elapsed();

    let every = options
        .output_interval
        .map_or(1, std::num::NonZeroUsize::get);
    // rows of a run that completes: the start row, every `every`-th
    // communication point and the last one
    let expected_rows = 1 + points.len() / every + usize::from(!points.len().is_multiple_of(every));
    let mut sink = make_sink(&columns, expected_rows)?;
    let stepping_start = Instant::now();
    sink.push(rec.read(&mut inst, start)?)?;
    let mut t = start;
    let mut steps = 0usize;
    let mut stop_reason = StopReason::Completed;
    // whether the row at `t` is in the sink (a skipped row is written when
    // the run ends there)
    let mut recorded = true;
    let last_point = points.len();
    for &next in &points {
        let step = (|| {
            if let Some(table) = &options.input {
                apply_inputs(&mut inst, table, &inputs, t)?;
            }
            inst.do_step(t, next - t, true)
        })();
        match step {
            Ok(_) => {}
            Err(Error::Discard {
                function: "fmi2DoStep",
            }) => {
                let last = inst.last_successful_time();
                let terminated = inst.terminated();
                if let Some(lt) = last
                    && lt > t
                {
                    sink.push(rec.read(&mut inst, lt)?)?;
                    t = lt;
                } else if !recorded {
                    sink.push(rec.read(&mut inst, t)?)?;
                }
                stop_reason = StopReason::Discarded {
                    at: t,
                    last_successful_time: last,
                    terminated,
                };
                inst.log(
                    Status::Discard,
                    "fmu-runner",
                    &format!(
                        "fmi2DoStep discarded the step from t = {t}; stopping early (last successful time {})",
                        last.map_or_else(|| "unknown".to_owned(), |v| v.to_string())
                    ),
                );
                break;
            }
            Err(Error::Status { function, status }) => {
                // the row at `t` if the interval skipped it (FMI 2.0 allows
                // fmi2Get after fmi2Error for diagnosis; a refused read
                // leaves the rows as they are, the failure is what counts)
                if !recorded && let Ok(row) = rec.read(&mut inst, t) {
                    sink.push(row)?;
                }
                stop_reason = StopReason::Failed {
                    at: t,
                    function,
                    status,
                };
                break;
            }
            Err(Error::Discard { function }) => {
                stop_reason = StopReason::Failed {
                    at: t,
                    function,
                    status: Status::Discard,
                };
                break;
            }
            Err(e) => return Err(e),
        }
        t = next;
        steps += 1;
        recorded = steps.is_multiple_of(every) || steps == last_point;
        if recorded {
            sink.push(rec.read(&mut inst, t)?)?;
        }
        if let Some(progress) = &options.progress {
            progress(&Progress {
                time: t,
                start,
                stop,
                fraction: ((t - start) / (stop - start)).clamp(0.0, 1.0),
                steps,
            });
        }
    }
    sink.flush()?;
    let stepping_time = stepping_start.elapsed();
    // After a discard or an error the FMU may refuse to terminate (FMI 2.0
    // allows only fmi2FreeInstance after fmi2Error); that does not change the
    // result.
    match stop_reason {
        StopReason::Completed => match inst.terminate() {
            Ok(_) => {}
            Err(Error::Status { function, status }) => {
                stop_reason = StopReason::Failed {
                    at: t,
                    function,
                    status,
                };
            }
            Err(e) => return Err(e),
        },
        StopReason::Discarded { .. } => {
            let _ = inst.terminate();
        }
        StopReason::Failed { .. } => {}
    }
    drop(inst);
    let wall_time = wall_start.elapsed();

    Ok((
        SimulationResult {
            columns,
            rows: Vec::new(),
            stop_reason,
            start_time: start,
            end_time: t,
            steps,
            wall_time,
            init_time,
            stepping_time,
        },
        sink,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The batches a run of `expected` rows hands to the writer, by the
    /// rule of [`hand_over_due`] (what [`ThreadedCsv::push`] does), the last
    /// one the flush's.
    fn batches(expected: usize, capacity_rows: usize) -> Vec<usize> {
        let (mut out, mut rows) = (Vec::new(), 0);
        for pushed in 1..=expected {
            rows += 1;
            if hand_over_due(rows, capacity_rows, expected - pushed) {
                out.push(rows);
                rows = 0;
            }
        }
        if rows > 0 {
            out.push(rows);
        }
        out
    }

    /// Full batches while the end is far, then batches of a quarter of what
    /// remains: every row goes over once, none is larger than a batch, and
    /// the rows left to the writer when the stepping ends are at most
    /// [`CSV_TAIL_MIN_ROWS`] (a rover run: 1001 rows of 121 columns, 67 per
    /// batch; the old rule left it its 63-row last batch).
    #[test]
    fn batches_shrink_toward_the_end_of_the_run() {
        for (expected, cap) in [(1001, 67), (8001, 64), (3, 64), (64, 64), (100_000, 8192)] {
            let b = batches(expected, cap);
            assert_eq!(b.iter().sum::<usize>(), expected, "{expected} rows: {b:?}");
            assert!(b.iter().all(|&n| n <= cap), "{expected} rows: {b:?}");
            assert!(
                *b.last().unwrap() <= CSV_TAIL_MIN_ROWS,
                "{expected} rows: {b:?}"
            );
            // full while more than 4 batches remain after them
            let full = expected.saturating_sub(5 * cap) / cap;
            assert!(b[..full].iter().all(|&n| n == cap), "{b:?}");
            // hand-overs: the full batches and a geometric tail (each a
            // quarter of what remains: about log_{4/3} of a batch more)
            let tail = ((cap as f64).ln() / (4.0f64 / 3.0).ln()).ceil() as usize + 8;
            assert!(
                b.len() <= expected.div_ceil(cap) + tail,
                "{expected} rows: {} batches",
                b.len()
            );
        }
        assert_eq!(batches(1001, 67).len(), 28);
    }
}

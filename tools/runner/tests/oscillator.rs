//! End-to-end tests of the importer against a real FMI 2.0 CS FMU written in C
//! (tests/fixtures/oscillator.c), compiled with gcc and zipped by the test.

use std::io::Write;
use std::path::Path;
use std::process::Command;
use std::sync::{Arc, Mutex};

use fmu_runner::{
    Error, Fmu, InputTable, InstanceOptions, LogMessage, LogSink, SimulationOptions, Status,
    StepSchedule, StopReason, Value, simulate,
};

mod common;
use common::{FIXTURES, build_fmu, closed_form, fixture};

fn collecting_sink() -> (LogSink, Arc<Mutex<Vec<LogMessage>>>) {
    let store = Arc::new(Mutex::new(Vec::new()));
    let s = store.clone();
    let sink: LogSink = Arc::new(move |m: &LogMessage| s.lock().unwrap().push(m.clone()));
    (sink, store)
}

#[test]
fn free_oscillation_matches_closed_form() {
    let (_dir, fmu) = fixture();
    let md = fmu.model_description();
    assert_eq!(md.model_name, "Oscillator");
    assert_eq!(fmu.types_platform().as_deref(), Some("default"));
    assert_eq!(fmu.version().as_deref(), Some("2.0"));
    let result = simulate(&fmu, &SimulationOptions::default()).unwrap();
    assert_eq!(result.columns, ["time", "x", "v", "steps"]);
    assert_eq!(
        result.rows.len(),
        501,
        "0..5 s in 0.01 s steps plus the start row"
    );
    assert_eq!(result.stop_reason, StopReason::Completed);
    assert_eq!(result.end_time, 5.0);
    assert_eq!(result.steps, 500);
    for (i, row) in result.rows.iter().enumerate() {
        let expect = closed_form(row[0], 4.0, 0.4, 1.0, 0.0, 0.0);
        assert!(
            (row[1] - expect).abs() < 1e-9,
            "t={} x={} expected {expect}",
            row[0],
            row[1]
        );
        assert_eq!(row[3], i as f64, "step counter");
    }
    assert!(result.real_time_factor() > 0.0);
}

#[test]
fn start_values_and_constant_input_shift_the_equilibrium() {
    let (_dir, fmu) = fixture();
    let input = InputTable::from_csv_str("time,u,active\n0,2,true\n10,2,true\n", "const").unwrap();
    let options = SimulationOptions {
        stop_time: Some(3.0),
        step: Some(StepSchedule::Fixed(0.05)),
        start_values: vec![
            ("k".into(), "9".into()),
            ("x0".into(), "0.5".into()),
            ("v0".into(), "-1".into()),
            ("integrator".into(), "rk4".into()),
            ("label".into(), "my label".into()),
        ],
        input: Some(input),
        outputs: Some(vec![
            "x".into(),
            "k".into(),
            "integrator".into(),
            "active".into(),
        ]),
        ..Default::default()
    };
    let r = simulate(&fmu, &options).unwrap();
    assert_eq!(r.columns, ["time", "x", "k", "integrator", "active"]);
    assert_eq!(r.rows.len(), 61);
    for row in &r.rows {
        let expect = closed_form(row[0], 9.0, 0.4, 0.5, -1.0, 2.0);
        assert!(
            (row[1] - expect).abs() < 1e-9,
            "t={} x={} expected {expect}",
            row[0],
            row[1]
        );
        assert_eq!((row[2], row[3], row[4]), (9.0, 1.0, 1.0));
    }
}

#[test]
fn input_table_is_interpolated_linearly_for_reals_and_held_for_booleans() {
    let (_dir, fmu) = fixture();
    let input =
        InputTable::from_csv_str("time,u,active\n0,0,false\n1,10,true\n2,0,false\n", "ramp")
            .unwrap();
    let options = SimulationOptions {
        stop_time: Some(2.0),
        step: Some(StepSchedule::Fixed(0.125)),
        input: Some(input),
        outputs: Some(vec!["u".into(), "active".into()]),
        ..Default::default()
    };
    let r = simulate(&fmu, &options).unwrap();
    // Inputs are set before each step at its start time t_i; the row of
    // t_{i+1} shows them.
    for w in r.rows.windows(2) {
        let t_prev = w[0][0];
        let u_expect = if t_prev <= 1.0 {
            10.0 * t_prev
        } else {
            10.0 * (2.0 - t_prev)
        };
        let active_expect = if (1.0..2.0).contains(&t_prev) {
            1.0
        } else {
            0.0
        };
        assert!(
            (w[1][1] - u_expect).abs() < 1e-12,
            "u at {} = {}",
            w[1][0],
            w[1][1]
        );
        assert_eq!(w[1][2], active_expect, "active at {}", w[1][0]);
    }
}

#[test]
fn unknown_input_column_and_bad_start_values_are_errors() {
    let (_dir, fmu) = fixture();
    let input = InputTable::from_csv_str("time,torque\n0,1\n", "in.csv").unwrap();
    let err = simulate(
        &fmu,
        &SimulationOptions {
            input: Some(input),
            ..Default::default()
        },
    )
    .unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("in.csv") && msg.contains("'torque'"), "{msg}");

    let input = InputTable::from_csv_str("time,k\n0,1\n", "in.csv").unwrap();
    let msg = simulate(
        &fmu,
        &SimulationOptions {
            input: Some(input),
            ..Default::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(msg.contains("causality parameter"), "{msg}");

    let bad = |name: &str, value: &str| SimulationOptions {
        start_values: vec![(name.into(), value.into())],
        ..Default::default()
    };
    let msg = simulate(&fmu, &bad("integrator", "midpoint"))
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("'integrator'") && msg.contains("euler=2"),
        "{msg}"
    );
    let msg = simulate(&fmu, &bad("k", "stiff")).unwrap_err().to_string();
    assert!(msg.contains("'k'") && msg.contains("stiff"), "{msg}");
    assert!(matches!(
        simulate(&fmu, &bad("nope", "1")),
        Err(Error::UnknownVariable { .. })
    ));
    let msg = simulate(&fmu, &bad("steps", "3")).unwrap_err().to_string();
    assert!(msg.contains("'steps'") && msg.contains("refused"), "{msg}");
}

#[test]
fn euler_by_enumeration_name_differs_from_rk4() {
    let (_dir, fmu) = fixture();
    let euler = SimulationOptions {
        start_values: vec![("integrator".into(), "euler".into())],
        stop_time: Some(2.0),
        ..Default::default()
    };
    let r = simulate(&fmu, &euler).unwrap();
    let last = r.rows.last().unwrap();
    let err = (last[1] - closed_form(2.0, 4.0, 0.4, 1.0, 0.0, 0.0)).abs();
    assert!(err > 1e-5 && err < 0.05, "euler error {err}");
}

#[test]
fn variable_schedules_land_exactly_on_stop_time() {
    let (_dir, fmu) = fixture();
    for schedule in [
        StepSchedule::Sizes(vec![0.01, 0.02, 0.07]),
        StepSchedule::Points(vec![0.1, 0.15, 0.9, 1.2]),
        StepSchedule::Fixed(0.3),
    ] {
        let r = simulate(
            &fmu,
            &SimulationOptions {
                stop_time: Some(1.003),
                step: Some(schedule.clone()),
                ..Default::default()
            },
        )
        .unwrap();
        let last = r.rows.last().unwrap();
        assert_eq!(last[0], 1.003, "{schedule:?}");
        for row in &r.rows {
            let expect = closed_form(row[0], 4.0, 0.4, 1.0, 0.0, 0.0);
            assert!((row[1] - expect).abs() < 1e-9, "{schedule:?} t={}", row[0]);
        }
    }
}

#[test]
fn fmu_state_get_set_and_serialize_round_trip() {
    let (_dir, fmu) = fixture();
    let (sink, _) = collecting_sink();
    let options = InstanceOptions {
        log_sink: sink,
        ..Default::default()
    };
    let mut inst = fmu.instantiate("rt", &options).unwrap();
    inst.setup_experiment(None, 0.0, Some(3.0)).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.do_step(0.0, 1.0, false).unwrap();
    let x1 = inst.get_value("x").unwrap();
    let state = inst.get_state().unwrap();
    let bytes = inst.serialize_state(&state).unwrap();
    assert!(!bytes.is_empty());
    inst.do_step(1.0, 1.0, false).unwrap();
    let x2 = inst.get_value("x").unwrap();
    assert_ne!(x1, x2);
    assert_eq!(inst.get_value("steps").unwrap(), Value::Integer(2));

    inst.set_state(&state).unwrap();
    assert_eq!(inst.get_value("x").unwrap(), x1);
    assert_eq!(inst.get_value("steps").unwrap(), Value::Integer(1));
    inst.do_step(1.0, 1.0, false).unwrap();
    assert_eq!(
        inst.get_value("x").unwrap(),
        x2,
        "stepping again from the restored state"
    );

    let restored = inst.deserialize_state(&bytes).unwrap();
    inst.set_state(&restored).unwrap();
    assert_eq!(inst.get_value("x").unwrap(), x1);
    inst.update_state(&state).unwrap();
    inst.free_state(restored).unwrap();
    let err = inst
        .deserialize_state(&bytes[..bytes.len() - 1])
        .unwrap_err();
    assert!(
        matches!(
            err,
            Error::Status {
                function: "fmi2DeSerializeFMUstate",
                status: Status::Error
            }
        ),
        "{err}"
    );

    // A state of another instance is refused.
    let mut other = fmu.instantiate("other", &options).unwrap();
    let err = other.set_state(&state).unwrap_err();
    assert!(matches!(err, Error::ForeignState { .. }), "{err}");
    inst.free_state(state).unwrap();

    assert_eq!(
        inst.get_value("label").unwrap(),
        Value::String("oscillator".into())
    );
    assert_eq!(inst.get_value("active").unwrap(), Value::Boolean(true));
    inst.terminate().unwrap();
}

#[test]
fn variadic_logger_formats_messages_and_resource_uri_points_at_resources() {
    let (_dir, fmu) = fixture();
    let (sink, store) = collecting_sink();
    let options = InstanceOptions {
        log_sink: sink,
        logging_on: true,
        ..Default::default()
    };
    let inst = fmu.instantiate("logged", &options).unwrap();
    drop(inst);
    let messages = store.lock().unwrap();
    let m = messages
        .iter()
        .find(|m| m.category == "logEvents")
        .expect("the FMU logs its instantiation");
    assert_eq!(m.instance, "logged");
    assert_eq!(m.status, Status::Ok);
    let uri = fmu.resource_uri();
    assert_eq!(
        m.message,
        format!("instantiated logged (14 variables) with resources at {uri}")
    );
    assert!(
        uri.starts_with("file:///") && uri.ends_with("/resources/"),
        "{uri}"
    );
    let dir = uri.trim_start_matches("file://");
    assert!(Path::new(dir).join("data.txt").is_file(), "{dir}");
}

#[test]
fn warning_status_passes_through_and_is_logged() {
    let (_dir, fmu) = fixture();
    let (sink, store) = collecting_sink();
    let r = simulate(
        &fmu,
        &SimulationOptions {
            start_values: vec![("c".into(), "-0.1".into())],
            log_sink: Some(sink),
            stop_time: Some(1.0),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(r.stop_reason, StopReason::Completed);
    let messages = store.lock().unwrap();
    assert!(
        messages
            .iter()
            .any(|m| m.status == Status::Warning && m.message.contains("negative damping"))
    );
    assert!(
        messages
            .iter()
            .any(|m| m.message == "fmi2ExitInitializationMode returned fmi2Warning")
    );
}

#[test]
fn discard_stops_early_at_last_successful_time() {
    let (_dir, fmu) = fixture();
    let (sink, store) = collecting_sink();
    let input = InputTable::from_csv_str("time,u\n0,10\n", "push").unwrap();
    let r = simulate(
        &fmu,
        &SimulationOptions {
            start_values: vec![("x_limit".into(), "1.5".into())],
            input: Some(input),
            step: Some(StepSchedule::Fixed(0.1)),
            log_sink: Some(sink),
            ..Default::default()
        },
    )
    .unwrap();
    let StopReason::Discarded {
        last_successful_time: Some(t_last),
        terminated,
        ..
    } = r.stop_reason
    else {
        panic!("expected a discard, got {:?}", r.stop_reason);
    };
    assert_eq!(terminated, Some(true));
    assert!(t_last > 0.0 && t_last < 5.0, "{t_last}");
    assert_eq!(r.end_time, t_last);
    let last = r.rows.last().unwrap();
    assert_eq!(last[0], t_last);
    assert!(last[1] <= 1.5 && last[1] > 1.4, "x = {}", last[1]);
    assert!(
        store
            .lock()
            .unwrap()
            .iter()
            .any(|m| m.status == Status::Discard)
    );
}

#[test]
fn missing_required_symbol_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let path = build_fmu(dir.path(), &["-DOMIT_DO_STEP"]);
    let err = Fmu::from_file(&path).unwrap_err();
    match &err {
        Error::MissingSymbol { symbol, path } => {
            assert_eq!(symbol, "fmi2DoStep");
            assert!(
                path.ends_with("binaries/linux64/oscillator.so"),
                "{}",
                path.display()
            );
        }
        other => panic!("expected MissingSymbol, got {other}"),
    }
    assert!(err.to_string().contains("fmi2DoStep"));
}

#[test]
fn not_an_fmu_and_missing_binary_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let junk = dir.path().join("junk.fmu");
    std::fs::write(&junk, b"not a zip").unwrap();
    assert!(matches!(Fmu::from_file(&junk), Err(Error::Zip { .. })));
    assert!(matches!(
        Fmu::from_file(dir.path().join("absent.fmu")),
        Err(Error::Io { .. })
    ));

    let nobin = dir.path().join("nobin.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&nobin).unwrap());
    zip.start_file(
        "modelDescription.xml",
        zip::write::SimpleFileOptions::default(),
    )
    .unwrap();
    zip.write_all(&std::fs::read(Path::new(FIXTURES).join("oscillator.xml")).unwrap())
        .unwrap();
    zip.finish().unwrap();
    let err = Fmu::from_file(&nobin).unwrap_err();
    assert!(matches!(err, Error::MissingBinary { .. }), "{err}");
}

#[test]
fn result_csv_round_trips() {
    let (dir, fmu) = fixture();
    let r = simulate(
        &fmu,
        &SimulationOptions {
            stop_time: Some(0.1),
            ..Default::default()
        },
    )
    .unwrap();
    let out = dir.path().join("out.csv");
    r.write_csv(&out).unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time,x,v,steps"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows, r.rows);
}

#[test]
fn cli_runs_the_fmu_and_reports_real_time_factor() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_fmu(dir.path(), &[]);
    let out = dir.path().join("cli.csv");
    let steps = dir.path().join("steps.txt");
    std::fs::write(&steps, "# sizes\n0.1, 0.2\n").unwrap();
    let input = dir.path().join("in.csv");
    std::fs::write(&input, "time,u\n0,2\n").unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_fmu-run"))
        .arg(&fmu)
        .args(["--stop", "1", "--steps-file"])
        .arg(&steps)
        .args([
            "--set",
            "k=9",
            "--set",
            "integrator=rk4",
            "--outputs",
            "x,k",
            "--input",
        ])
        .arg(&input)
        .arg("--output")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    // The summary: the stepping real-time factor, then each phase's wall time.
    let number_after = |key: &str| -> f64 {
        let rest = &stderr[stderr
            .find(key)
            .unwrap_or_else(|| panic!("no '{key}' in {stderr}"))
            + key.len()..];
        let end = rest
            .find(|c: char| c != '.' && !c.is_ascii_digit())
            .unwrap();
        rest[..end].parse().unwrap()
    };
    let rtf = number_after("real-time factor ");
    let total_rtf = number_after("(stepping; ");
    let load = number_after("wall time: load ");
    let init = number_after(", initialization ");
    let stepping = number_after(", stepping ");
    let total = number_after(", total ");
    assert!(
        stderr.contains(&format!(
            "fmu-run: 6 steps, t = 0 .. 1 s, real-time factor {rtf:.3} (stepping; "
        )),
        "{stderr}"
    );
    // Printed to the microsecond: the phases add up to at most the total,
    // and the stepping factor is simulated time over stepping time.
    assert!(load + init + stepping <= total + 3e-6, "{stderr}");
    // rtf = 1 s / stepping time; both are rounded (rtf to 1e-3, the time to
    // 1e-6 s), which bounds |rtf·stepping − 1|.
    assert!(rtf >= total_rtf, "{stderr}");
    let rounding = 0.6e-6 * rtf + 0.6e-3 * stepping;
    assert!((rtf * stepping - 1.0).abs() <= rounding, "{stderr}");
    let text = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "time,x,k");
    // 0.1, 0.3, 0.5, 0.7, 0.9, 1.0 plus the start row.
    assert_eq!(lines.len(), 1 + 7);
    assert!(lines[7].starts_with("1,"), "{}", lines[7]);

    let bad = Command::new(env!("CARGO_BIN_EXE_fmu-run"))
        .arg(&fmu)
        .args(["--set", "nosuch=1"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("'nosuch'"));
}

/// The streamed CSV (formatted on the writer thread, in batches of 8192
/// values: whole rows, at least 64) is byte for byte the table written
/// afterwards from the rows kept in memory, over many batches and a partial
/// last one.
#[test]
fn streamed_csv_equals_the_table_written_from_memory() {
    let (_dir, fmu) = fixture();
    let options = SimulationOptions {
        stop_time: Some(100.0),
        step: Some(fmu_runner::StepSchedule::Fixed(0.0125)),
        ..Default::default()
    };
    let kept = fmu_runner::simulate_partial(&fmu, &options).unwrap();
    assert_eq!(kept.rows.len(), 8001);
    let per_batch = (8192 / kept.columns.len()).max(64);
    assert!(
        kept.rows.len() > 3 * per_batch && !kept.rows.len().is_multiple_of(per_batch),
        "{} rows of {} columns: several full batches of {per_batch} rows and a partial one",
        kept.rows.len(),
        kept.columns.len()
    );
    let mut expected = Vec::new();
    kept.write_csv_to(&mut expected).unwrap();
    let mut streamed = Vec::new();
    let r =
        fmu_runner::simulate_partial_csv(&fmu, &options, &mut streamed, Path::new("mem")).unwrap();
    assert_eq!(r.steps, 8000);
    assert!(r.rows.is_empty());
    assert_eq!(
        String::from_utf8(streamed).unwrap(),
        String::from_utf8(expected).unwrap()
    );
    // every 7th row (the batches shrink toward the expected last row, which
    // the interval moves), and the CSV written on the stepping thread
    // (`csv_inline`): the same again
    for (interval, inline) in [(7, false), (1, true), (7, true)] {
        let options = SimulationOptions {
            stop_time: Some(100.0),
            step: Some(fmu_runner::StepSchedule::Fixed(0.0125)),
            output_interval: std::num::NonZeroUsize::new(interval),
            csv_inline: inline,
            ..Default::default()
        };
        let kept = fmu_runner::simulate_partial(&fmu, &options).unwrap();
        assert_eq!(
            kept.rows.len(),
            1 + 8000 / interval + usize::from(8000 % interval != 0)
        );
        let mut expected = Vec::new();
        kept.write_csv_to(&mut expected).unwrap();
        let mut streamed = Vec::new();
        fmu_runner::simulate_partial_csv(&fmu, &options, &mut streamed, Path::new("mem")).unwrap();
        assert_eq!(
            String::from_utf8(streamed).unwrap(),
            String::from_utf8(expected).unwrap(),
            "output interval {interval}, inline {inline}"
        );
    }
}

/// A writer that fails after `left` bytes.
struct Failing {
    left: usize,
}

impl Write for Failing {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if buf.len() > self.left {
            return Err(std::io::Error::other("disk full (test)"));
        }
        self.left -= buf.len();
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// A write error on the writer thread comes back as the run's error, naming
/// the target and the cause; the same when the stepping thread writes
/// (`csv_inline`).
#[test]
fn a_write_error_on_the_writer_thread_is_the_runs_error() {
    let (_dir, fmu) = fixture();
    for inline in [false, true] {
        let options = SimulationOptions {
            stop_time: Some(100.0),
            step: Some(fmu_runner::StepSchedule::Fixed(0.01)),
            csv_inline: inline,
            ..Default::default()
        };
        let err = fmu_runner::simulate_partial_csv(
            &fmu,
            &options,
            Failing { left: 100_000 },
            Path::new("/full/out.csv"),
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("/full/out.csv"), "inline {inline}: {err}");
        assert!(err.contains("disk full (test)"), "inline {inline}: {err}");
    }
}

//! The `fmu-run` binary as a subprocess: exit codes, the time grid, error
//! messages without backtraces, "did you mean", Integer switches by item name
//! and the documented input timing, against the C fixture FMU.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::{build_fmu, closed_form};

struct Run {
    code: i32,
    stderr: String,
    stdout: String,
}

fn fmu_run(fmu: &Path, args: &[&str]) -> Run {
    run_with_env(fmu, args, &[])
}

fn run_with_env(fmu: &Path, args: &[&str], env: &[(&str, &str)]) -> Run {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_fmu-run"));
    cmd.arg(fmu).args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out: Output = cmd.output().expect("run fmu-run");
    Run {
        code: out.status.code().expect("fmu-run exited by a signal"),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
    }
}

/// Asserts the exit code and that stderr contains every part.
fn expect(r: &Run, code: i32, parts: &[&str]) {
    assert_eq!(r.code, code, "{}", r.stderr);
    for part in parts {
        assert!(
            r.stderr.contains(part),
            "missing {part:?} in:\n{}",
            r.stderr
        );
    }
}

fn fixture() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_fmu(dir.path(), &[]);
    (dir, fmu)
}

/// (time text, other columns parsed) of a CSV.
fn table(csv: &str) -> (Vec<String>, Vec<(String, Vec<f64>)>) {
    let mut lines = csv.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| {
            let mut cells = l.split(',');
            let t = cells.next().unwrap().to_owned();
            (t, cells.map(|c| c.parse().unwrap()).collect())
        })
        .collect();
    (header, rows)
}

#[test]
fn completed_run_exits_0_and_prints_the_time_grid_without_float_noise() {
    let (_dir, fmu) = fixture();
    let r = fmu_run(&fmu, &["--step", "0.1", "--stop", "1", "--outputs", "x"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let (header, rows) = table(&r.stdout);
    assert_eq!(header, ["time", "x"]);
    // Independent of the runner's arithmetic: k/10 written out by hand.
    let expect: Vec<String> = (0..=10)
        .map(|k: u32| match k {
            0 => "0".to_owned(),
            10 => "1".to_owned(),
            k => format!("0.{k}"),
        })
        .collect();
    let times: Vec<&str> = rows.iter().map(|(t, _)| t.as_str()).collect();
    assert_eq!(times, expect);
    assert!(!r.stdout.contains("0.30000000000000004"));
    for (t, v) in &rows {
        let t: f64 = t.parse().unwrap();
        assert!(
            (v[0] - closed_form(t, 4.0, 0.4, 1.0, 0.0, 0.0)).abs() < 1e-9,
            "t = {t}"
        );
    }

    // Start and step whose float products are noisy (0.2 + 3·0.3 =
    // 1.0999999999999999 in floats); the stop is off the grid, so the last,
    // shortened step ends on it.
    let r = fmu_run(
        &fmu,
        &[
            "--start",
            "0.2",
            "--step",
            "0.3",
            "--stop",
            "2.05",
            "--outputs",
            "x",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let (_, rows) = table(&r.stdout);
    let times: Vec<&str> = rows.iter().map(|(t, _)| t.as_str()).collect();
    assert_eq!(
        times,
        ["0.2", "0.5", "0.8", "1.1", "1.4", "1.7", "2", "2.05"]
    );
}

/// The fixture pushed by u = 10 past `x_limit` = 1.5 (it discards the step
/// that crosses it), 0.1 s steps, recording x into `out<tag>.csv` in `dir`.
fn push_past_the_limit(dir: &Path, fmu: &Path, tag: &str, extra: &[&str]) -> (Run, PathBuf) {
    let input = dir.join("push.csv");
    std::fs::write(&input, "time,u\n0,10\n").unwrap();
    let out = dir.join(format!("out{tag}.csv"));
    let mut args = vec![
        "--set",
        "x_limit=1.5",
        "--step",
        "0.1",
        "--quiet",
        "--outputs",
        "x",
        "--input",
        input.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    (fmu_run(fmu, &args), out)
}

#[test]
fn discard_exits_3_with_time_reached_and_the_fmus_message() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_fmu(dir.path(), &[]);
    let (r, out) = push_past_the_limit(dir.path(), &fmu, "", &[]);
    let (_, rows) = table(&std::fs::read_to_string(&out).unwrap());
    let (t_last, x_last) = rows.last().unwrap();
    expect(
        &r,
        3,
        &[
            "stopped early",
            "last FMU message: [oscillator] fmi2Discard [logStatusDiscard] x exceeds x_limit",
            &format!("time reached: {t_last} s"),
        ],
    );
    let t_last: f64 = t_last.parse().unwrap();
    // Closed form with u = 10 (x_eq = 2.5): the limit is crossed within the
    // next 1 ms internal substep after the last successful time.
    assert!(x_last[0] <= 1.5);
    assert!(closed_form(t_last, 4.0, 0.4, 1.0, 0.0, 10.0) <= 1.5 + 1e-9);
    assert!(closed_form(t_last + 1.001e-3, 4.0, 0.4, 1.0, 0.0, 10.0) > 1.5);
    assert!(t_last < 5.0, "stopped before the stop time 5");
}

#[test]
fn fmi2error_in_a_step_exits_2_and_keeps_the_rows_before_it() {
    let (_dir, fmu) = fixture();
    let r = fmu_run(
        &fmu,
        &[
            "--set",
            "error_time=0.35",
            "--step",
            "0.1",
            "--outputs",
            "x",
        ],
    );
    expect(
        &r,
        2,
        &[
            "fmu-run: error: fmi2DoStep returned fmi2Error at t = 0.3 s",
            "time reached: 0.3 s; last FMU message: [oscillator] fmi2Error [logStatusError] \
             the step from t = 0.3 to 0.4 passes error_time = 0.35",
        ],
    );
    let (_, rows) = table(&r.stdout);
    let times: Vec<&str> = rows.iter().map(|(t, _)| t.as_str()).collect();
    assert_eq!(times, ["0", "0.1", "0.2", "0.3"]);
    // with rows every 2 steps, the row at 0.3 (skipped by the interval) is
    // still written: the failure's time is where one looks
    let sparse = fmu_run(
        &fmu,
        &[
            "--set",
            "error_time=0.35",
            "--step",
            "0.1",
            "--outputs",
            "x",
            "--output-interval",
            "2",
        ],
    );
    assert_eq!(sparse.code, 2, "{}", sparse.stderr);
    let (_, sparse_rows) = table(&sparse.stdout);
    let times: Vec<&str> = sparse_rows.iter().map(|(t, _)| t.as_str()).collect();
    assert_eq!(times, ["0", "0.2", "0.3"]);
    assert_eq!(sparse_rows.last(), rows.last());
}

#[test]
fn fmi2error_in_initialization_exits_2_without_output() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_fmu(dir.path(), &[]);
    let out = dir.path().join("out.csv");
    let r = fmu_run(&fmu, &["--set", "k=-1", "--output", out.to_str().unwrap()]);
    expect(
        &r,
        2,
        &[
            "fmu-run: error: fmi2ExitInitializationMode returned fmi2Error",
            "time reached: 0 s (the start), initialization did not complete",
            "stiffness k = -1 is negative",
        ],
    );
    assert!(!out.exists());
}

#[test]
fn user_errors_exit_1_with_one_line_and_no_backtrace_even_with_rust_backtrace() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_fmu(dir.path(), &[]);
    let missing = dir.path().join("absent.fmu");
    // (file, arguments separated by spaces, expected message part)
    let cases = [
        (
            &fmu,
            "--set nosuch=1",
            "model has no variable named 'nosuch'",
        ),
        (&fmu, "--set k=stiff", "variable 'k': invalid value 'stiff'"),
        (&fmu, "--set k", "--set 'k': expected NAME=VALUE"),
        (
            &fmu,
            "--set scheme=7",
            "outside the declared range [0, 2]; items: 0 = from_integrator, 1 = rk4, 2 = euler",
        ),
        (&fmu, "--set steps=3", "the FMU refused the start value"),
        (&fmu, "--step -0.1", "step size -0.1 must be positive"),
        (
            &fmu,
            "--stop 0",
            "stop time 0 must be finite and greater than start time 0",
        ),
        (&missing, "", "absent.fmu"),
    ];
    for (path, args, expect) in cases {
        let args: Vec<&str> = args.split_whitespace().collect();
        for env in [
            &[][..],
            &[("RUST_BACKTRACE", "1")][..],
            &[("RUST_BACKTRACE", "full")][..],
        ] {
            let r = run_with_env(path, &args, env);
            assert_eq!(r.code, 1, "{args:?} {env:?}: {}", r.stderr);
            assert!(r.stderr.contains(expect), "{args:?}: {}", r.stderr);
            let lines: Vec<&str> = r.stderr.lines().collect();
            // The FMU's own refusal may precede the runner's line.
            let own: Vec<&&str> = lines
                .iter()
                .filter(|l| !l.starts_with("[oscillator]"))
                .collect();
            assert_eq!(
                own.len(),
                1,
                "{args:?} {env:?}: one line expected:\n{}",
                r.stderr
            );
            assert!(own[0].starts_with("fmu-run: error: "), "{}", r.stderr);
            for noise in [
                "backtrace",
                "Backtrace",
                "Caused by",
                "Error {",
                "panicked",
                "Stack",
            ] {
                assert!(!r.stderr.contains(noise), "{args:?} {env:?}: {}", r.stderr);
            }
        }
    }
}

#[test]
fn fmu_errors_print_no_backtrace_with_rust_backtrace() {
    let (_dir, fmu) = fixture();
    for args in [&["--set", "k=-1"][..], &["--set", "error_time=0.35"][..]] {
        let r = run_with_env(&fmu, args, &[("RUST_BACKTRACE", "1")]);
        assert_eq!(r.code, 2, "{}", r.stderr);
        for noise in ["backtrace", "Caused by", "Error {", "panicked", "Stack"] {
            assert!(!r.stderr.contains(noise), "{args:?}: {}", r.stderr);
        }
    }
}

#[test]
fn usage_errors_exit_1_and_help_lists_the_exit_codes() {
    let (_dir, fmu) = fixture();
    for args in [
        &["--bogus"][..],
        &["--step", "abc"][..],
        &["--step", "0.1", "--steps-file", "f"][..],
    ] {
        let r = run_with_env(&fmu, args, &[("RUST_BACKTRACE", "1")]);
        assert_eq!(r.code, 1, "{args:?}: {}", r.stderr);
        assert!(r.stderr.starts_with("error: "), "{}", r.stderr);
        assert!(!r.stderr.contains("backtrace"), "{}", r.stderr);
    }
    let out = Command::new(env!("CARGO_BIN_EXE_fmu-run"))
        .arg("--help")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let help = String::from_utf8_lossy(&out.stdout);
    for line in [
        "0  the run reached the stop time",
        "1  usage or user error",
        "2  the FMU answered fmi2Error",
        "3  the run stopped early",
    ] {
        assert!(help.contains(line), "{help}");
    }
    assert!(help.contains("value at t, the step's start"), "{help}");
}

#[test]
fn misspelled_names_get_suggestions() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_fmu(dir.path(), &[]);
    let input = dir.path().join("in.csv");
    std::fs::write(&input, "time,actve\n0,1\n").unwrap();
    let input = format!("--input {}", input.display());
    for (args, part) in [
        (
            "--set x_limt=2",
            "model has no variable named 'x_limt'; did you mean 'x_limit'?",
        ),
        ("--outputs x,stpes", "did you mean 'steps'?"),
        // Several candidates at the same distance, in name order.
        ("--set y0=1", "did you mean 'v0' or 'x0'?"),
        (
            &input,
            "column 'actve' names no variable of the model; did you mean 'active'?",
        ),
        ("--set integrator=eulr", "did you mean 'euler'?"),
    ] {
        let args: Vec<&str> = args.split_whitespace().collect();
        expect(&fmu_run(&fmu, &args), 1, &[part]);
    }
}

#[test]
fn integer_switch_by_item_name_or_number() {
    let (_dir, fmu) = fixture();
    let run = |set: &str| {
        let r = fmu_run(&fmu, &["--set", set, "--stop", "2", "--outputs", "x"]);
        assert_eq!(r.code, 0, "{set}: {}", r.stderr);
        r.stdout
    };
    let by_name = run("scheme=euler");
    assert_eq!(by_name, run("scheme=2"));
    assert_eq!(
        by_name,
        run("integrator=euler"),
        "the enumeration gives the same scheme"
    );
    assert_ne!(by_name, run("scheme=rk4"));
    expect(
        &fmu_run(&fmu, &["--set", "scheme=midpoint"]),
        1,
        &[
            "variable 'scheme': invalid value 'midpoint': expected an integer or an item name \
           (0 = from_integrator, 1 = rk4, 2 = euler)",
        ],
    );
}

#[test]
fn inputs_are_sampled_at_the_start_of_each_step() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_fmu(dir.path(), &[]);
    let input = dir.path().join("in.csv");
    // `active` (discrete Boolean) switches on at 0.9 = 3 × 0.3, a point the
    // float product 3 × 0.3 = 0.8999999999999999 would miss; `u` (continuous
    // Real) ramps linearly.
    std::fs::write(
        &input,
        "time,u,active\n0,0,false\n0.9,0,true\n1.5,15,true\n",
    )
    .unwrap();
    let r = fmu_run(
        &fmu,
        &[
            "--step",
            "0.3",
            "--stop",
            "1.8",
            "--input",
            input.to_str().unwrap(),
            "--outputs",
            "u,active",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let (_, rows) = table(&r.stdout);
    let times: Vec<&str> = rows.iter().map(|(t, _)| t.as_str()).collect();
    assert_eq!(times, ["0", "0.3", "0.6", "0.9", "1.2", "1.5", "1.8"]);
    // The row at t_{k+1} shows what the FMU saw over [t_k, t_{k+1}): the
    // table's value at t_k.
    let u_at = |t: f64| {
        if t <= 0.9 {
            0.0
        } else if t <= 1.5 {
            25.0 * (t - 0.9)
        } else {
            15.0
        }
    };
    for w in rows.windows(2) {
        let t_k: f64 = w[0].0.parse().unwrap();
        assert!(
            (w[1].1[0] - u_at(t_k)).abs() < 1e-12,
            "u over the step from {t_k}: {}",
            w[1].1[0]
        );
        let active = if t_k >= 0.9 { 1.0 } else { 0.0 };
        assert_eq!(w[1].1[1], active, "active over the step from {t_k}");
    }
    assert_eq!(
        rows[0].1,
        [0.0, 0.0],
        "the start row: the table at the start time"
    );
}

#[test]
fn output_interval_writes_every_kth_row_the_start_and_the_last() {
    let (_dir, fmu) = fixture();
    // 0 .. 1 s in 0.01 s steps: 100 steps; every 7th is steps 7, 14, .., 98,
    // then the last (100), and the start row
    let r = fmu_run(
        &fmu,
        &[
            "--step",
            "0.01",
            "--stop",
            "1",
            "--outputs",
            "x,steps",
            "--output-interval",
            "7",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let (header, rows) = table(&r.stdout);
    assert_eq!(header, ["time", "x", "steps"]);
    let mut steps_expected: Vec<u32> = (0..=100).step_by(7).collect();
    steps_expected.push(100);
    let counters: Vec<u32> = rows.iter().map(|(_, v)| v[1] as u32).collect();
    assert_eq!(
        counters, steps_expected,
        "the FMU's own step counter of each row"
    );
    for (t, v) in &rows {
        let t: f64 = t.parse().unwrap();
        assert!((t - 0.01 * v[1]).abs() < 1e-12, "time {t} at step {}", v[1]);
        assert!(
            (v[0] - closed_form(t, 4.0, 0.4, 1.0, 0.0, 0.0)).abs() < 1e-9,
            "t = {t}"
        );
    }
    // a stop time off the interval: the last row is still there
    let r = fmu_run(
        &fmu,
        &[
            "--step",
            "0.1",
            "--stop",
            "1",
            "--outputs",
            "x",
            "--output-interval",
            "4",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let times: Vec<String> = table(&r.stdout).1.into_iter().map(|(t, _)| t).collect();
    assert_eq!(times, ["0", "0.4", "0.8", "1"]);
    // interval 1 is the default table, byte for byte
    let every = fmu_run(
        &fmu,
        &["--step", "0.1", "--stop", "1", "--output-interval", "1"],
    );
    let default = fmu_run(&fmu, &["--step", "0.1", "--stop", "1"]);
    assert_eq!(every.stdout, default.stdout);
    for bad in ["0", "-3", "2.5", "many"] {
        let r = fmu_run(&fmu, &["--output-interval", bad]);
        expect(
            &r,
            1,
            &[
                "--output-interval",
                &format!(
                    "'{bad}' is not allowed: a whole number of communication steps, at least 1"
                ),
            ],
        );
    }
}

#[test]
fn output_interval_keeps_the_last_successful_row_of_a_discarded_run() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_fmu(dir.path(), &[]);
    let run = |interval: &str| {
        let (r, out) =
            push_past_the_limit(dir.path(), &fmu, interval, &["--output-interval", interval]);
        assert_eq!(r.code, 3, "{}", r.stderr);
        table(&std::fs::read_to_string(&out).unwrap()).1
    };
    let all = run("1");
    let sparse = run("1000");
    assert!(all.len() > 2);
    assert_eq!(
        sparse.len(),
        2,
        "the start row and the last one: {sparse:?}"
    );
    assert_eq!(sparse[0], all[0]);
    assert_eq!(sparse.last(), all.last());
}

/// `--csv-writer inline` (the stepping thread formats the rows) writes the
/// same bytes as the writer thread, to stdout and to a file; another value
/// is refused with the allowed ones.
#[test]
fn csv_writer_inline_writes_the_same_bytes_as_the_writer_thread() {
    let (dir, fmu) = fixture();
    let args = ["--step", "0.01", "--stop", "20"];
    let thread = fmu_run(&fmu, &args);
    assert_eq!(thread.code, 0, "{}", thread.stderr);
    let inline = fmu_run(&fmu, &[&args[..], &["--csv-writer", "inline"]].concat());
    assert_eq!(inline.code, 0, "{}", inline.stderr);
    assert_eq!(table(&thread.stdout).1.len(), 2001);
    assert_eq!(inline.stdout, thread.stdout);
    let file = dir.path().join("inline.csv");
    let to_file = fmu_run(
        &fmu,
        &[
            &args[..],
            &["--csv-writer", "inline", "--output", file.to_str().unwrap()],
        ]
        .concat(),
    );
    assert_eq!(to_file.code, 0, "{}", to_file.stderr);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), thread.stdout);
    let bad = fmu_run(&fmu, &[&args[..], &["--csv-writer", "both"]].concat());
    assert_ne!(bad.code, 0);
    assert!(
        bad.stderr.contains("thread") && bad.stderr.contains("inline"),
        "{}",
        bad.stderr
    );
}

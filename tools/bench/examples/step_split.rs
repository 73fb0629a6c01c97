//! Where one 10 ms communication step of `rover_mer` (Pacejka, flat ground,
//! speed mode, `cmd.speed.all` = 2 rad/s) goes, measured, not estimated:
//!
//! * **physics**: `Model::do_step` of the rover adapter in this process
//!   (the FMU's own code: reading the inputs, `Rover::step`);
//! * **outputs**: `Model::outputs` in this process (`Rover::outputs` and the
//!   mapping of its fields to the value store);
//! * **FMU call** set + fmi2DoStep through the bundled `rover_mer.fmu`
//!   (loaded with the runner's importer): physics + outputs + the FMI
//!   layer's bookkeeping, so **FMI layer** = FMU call − physics − outputs
//!   (a difference of medians of the same run);
//! * **get**: fmi2GetReal of every Real output (108) through the FMU;
//! * **CSV**: the runner's writer (`fmu_runner::csv_out::CsvRows`) formatting
//!   one row of time + 108 Reals into a buffer that is discarded.
//!
//! The in-process model and the FMU run the same scenario side by side, each
//! step timed part by part (`Instant`, ≈ 20 ns per reading); `--repeats`
//! blocks of `--steps` steps; per part the median of each block, printed as
//! the median (min–max) of the block medians. A benchmark, not a test.
//!
//! Without `--control` both sides run MER's default numerics (mer.toml
//! `[numerics]`: since the sixth pass of issue 10 the error-controlled step,
//! rtol 1e-4, max_step 10 ms). `--control` sets `numerics.rtol` = 1e-4 and
//! `numerics.max_step` = 10 ms explicitly (the same as the default now; kept
//! for comparing builds from before that change).
//!
//! `cargo run --release -p fmu-bench --example step_split -- [--steps 1000] [--repeats 5] [--control]`
//! (after `cargo run --release -p fmu-bundler -- rover_mer`).

use std::time::Instant;

use fmi2::{Environment, Model, Values};
use fmu_bench::{initialized_with, load, real_outputs, vr};
use fmu_runner::csv_out::CsvRows;
use rover_fmu::{ContactChoice, MerInProcess, RoverFmu};

type M = RoverFmu<MerInProcess>;

const H: f64 = 0.01;
const SPEED: f64 = 2.0;
/// `--control`: the step-size control's settings (name, value).
const CONTROL: [(&str, f64); 2] = [("numerics.rtol", 1e-4), ("numerics.max_step", 0.01)];
const PARTS: [&str; 5] = [
    "physics",
    "outputs",
    "FMU set+doStep",
    "FMU get (108)",
    "CSV row",
];

fn arg(name: &str, default: usize) -> usize {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .map(|v| v.parse().expect("a number"))
        .unwrap_or(default)
}

fn median(xs: &mut [f64]) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n % 2 == 1 {
        xs[n / 2]
    } else {
        0.5 * (xs[n / 2 - 1] + xs[n / 2])
    }
}

fn summary(xs: &[f64]) -> String {
    let mut s = xs.to_vec();
    let m = median(&mut s);
    format!("{:.2} ({:.2}–{:.2})", m, s[0], s[s.len() - 1])
}

fn main() {
    let steps = arg("--steps", 1000);
    let repeats = arg("--repeats", 5);
    let control = std::env::args().any(|a| a == "--control");
    let reals: &[(&str, f64)] = if control { &CONTROL } else { &[] };

    // in process: the adapter on its start values with the bench's settings
    let t_desc = Instant::now();
    let desc = M::description();
    let desc_ms = t_desc.elapsed().as_secs_f64() * 1e3;
    let by = |name: &str| desc.by_name(name).unwrap_or_else(|| panic!("no {name}")).vr;
    let mut values = Values::from_start(desc);
    values.set_integer(by("contact.model"), ContactChoice::Pacejka as i32);
    values.set_integer(by("terrain.profile"), 1);
    values.set_integer(by("motor.mode"), 2);
    values.set_real(by("cmd.speed.all"), SPEED);
    for (name, x) in reals {
        values.set_real(by(name), *x);
    }
    let model = M::build(&values, &Environment::default()).expect("build");
    let mut state = model.initial_state(&values, 0.0).expect("initial state");

    // through the FMU
    let fmu = load("rover_mer");
    let outs = real_outputs(&fmu);
    let speed = vr(&fmu, "cmd.speed.all");
    let mut inst = initialized_with(
        &fmu,
        &[
            ("contact.model", ContactChoice::Pacejka as i32),
            ("terrain.profile", 1),
            ("motor.mode", 2),
        ],
        reals,
    );
    let mut columns = vec!["time".to_string()];
    columns.extend(outs.iter().map(|v| format!("v{v}")));
    let mut csv = CsvRows::new(std::io::sink(), &columns).expect("csv");
    let mut row = vec![0.0; outs.len() + 1];

    let mut blocks: Vec<[f64; 5]> = Vec::new();
    let (mut t_in, mut t_fmu) = (0.0, 0.0);
    for _ in 0..repeats {
        let mut parts: [Vec<f64>; 5] = Default::default();
        for _ in 0..steps {
            let a = Instant::now();
            model.do_step(&mut state, &values, t_in, H).expect("step");
            let b = Instant::now();
            model.outputs(&state, &mut values).expect("outputs");
            let c = Instant::now();
            t_in += H;
            inst.set_real(&[speed], &[SPEED]).expect("set");
            inst.do_step(t_fmu, H, true).expect("doStep");
            let d = Instant::now();
            inst.get_real_into(&outs, &mut row[1..]).expect("get");
            let e = Instant::now();
            t_fmu += H;
            row[0] = t_fmu;
            csv.row(&row).expect("csv");
            let f = Instant::now();
            for (p, (x, y)) in parts
                .iter_mut()
                .zip([(a, b), (b, c), (c, d), (d, e), (e, f)])
            {
                p.push((y - x).as_secs_f64() * 1e6);
            }
        }
        let mut m = [0.0; 5];
        for (mi, p) in m.iter_mut().zip(parts.iter_mut()) {
            *mi = median(p);
        }
        blocks.push(m);
    }
    // same trajectory on both sides: the FMU and the in-process model agree
    let x_in = values.real(by("chassis.x"));
    let x_fmu = inst.get_real(&[vr(&fmu, "chassis.x")]).expect("x")[0];
    assert!(
        (x_in - x_fmu).abs() <= 1e-9 * x_in.abs().max(1.0),
        "the in-process model ({x_in} m) and the FMU ({x_fmu} m) drove apart"
    );

    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "rover_mer, Pacejka, flat, speed mode, 10 ms communication step, {}; {repeats} blocks of {steps} steps, \
         per part the median of each block: median (min–max) over blocks, µs per step; load average {}",
        if control {
            "step-size control (rtol 1e-4, max_step 10 ms)"
        } else {
            "MER's default numerics (mer.toml [numerics])"
        },
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    println!("| part | µs per 10 ms step | share of the total |");
    println!("|---|---|---|");
    let col = |i: usize| blocks.iter().map(|b| b[i]).collect::<Vec<_>>();
    let layer: Vec<f64> = blocks.iter().map(|b| b[2] - b[0] - b[1]).collect();
    let total: Vec<f64> = blocks.iter().map(|b| b[2] + b[3] + b[4]).collect();
    let mut tm = total.clone();
    let total_med = median(&mut tm);
    let share = |xs: &[f64]| {
        let mut s = xs.to_vec();
        format!("{:.1} %", 100.0 * median(&mut s) / total_med)
    };
    for (name, xs) in [
        (PARTS[0], col(0)),
        (PARTS[1], col(1)),
        ("FMI layer (FMU set+doStep − physics − outputs)", layer),
        (PARTS[3], col(3)),
        (PARTS[4], col(4)),
    ] {
        println!("| {name} | {} | {} |", summary(&xs), share(&xs));
    }
    println!(
        "| {} (physics + outputs + layer) | {} | {} |",
        PARTS[2],
        summary(&col(2)),
        share(&col(2))
    );
    println!(
        "| total (set+doStep + get + CSV) | {} | 100 % |",
        summary(&total)
    );
    println!(
        "stepping RTF from the total: {:.0}× (target through the runner: 1000×, i.e. 10 µs per step)",
        H * 1e6 / total_med
    );
    println!(
        "building the model description once per process (the first fmi2Instantiate does it): {desc_ms:.2} ms"
    );
    println!(
        "chassis.x after {:.1} s: {x_in:.6} m (in process) = {x_fmu:.6} m (FMU)",
        t_in
    );
}

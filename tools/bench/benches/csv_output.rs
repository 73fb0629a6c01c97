//! Cost of writing the result table of a rover run as CSV: 1001 rows of
//! `time` plus 108 Real outputs (the rover FMUs' default outputs), the old
//! way (the `csv` crate with one `to_string()` per cell, Rust's `Display`
//! digits) against the runner's `CsvRows` (Ryū digits, reused line buffer),
//! both into memory. The two give the same bytes (checked before timing).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use fmu_runner::csv_out::CsvRows;

const ROWS: usize = 1001;
const OUTPUTS: usize = 108;

/// Values of the magnitudes a rover run writes (positions, angles, forces,
/// energies), full double precision.
fn table() -> (Vec<String>, Vec<Vec<f64>>) {
    let columns = std::iter::once("time".to_owned())
        .chain((0..OUTPUTS).map(|j| format!("out{j}")))
        .collect();
    let rows = (0..ROWS)
        .map(|k| {
            let t = k as f64 * 0.01;
            std::iter::once(t)
                .chain((0..OUTPUTS).map(|j| {
                    let scale = 10f64.powi((j % 7) as i32 - 3);
                    scale * (t * (j as f64 + 1.0)).sin() + 1e-3 * j as f64
                }))
                .collect()
        })
        .collect();
    (columns, rows)
}

fn old(columns: &[String], rows: &[Vec<f64>]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(columns).expect("header");
    for row in rows {
        w.write_record(row.iter().map(|v| v.to_string()))
            .expect("row");
    }
    w.into_inner().expect("flush")
}

fn new(columns: &[String], rows: &[Vec<f64>]) -> Vec<u8> {
    let mut w = CsvRows::new(Vec::new(), columns).expect("header");
    for row in rows {
        w.row(row).expect("row");
    }
    w.finish().expect("flush")
}

fn csv_output(c: &mut Criterion) {
    let (columns, rows) = table();
    assert!(old(&columns, &rows) == new(&columns, &rows), "bytes differ");
    let mut group = c.benchmark_group("csv_1001_rows_x_109_columns");
    group.sample_size(20);
    group.bench_function("csv_crate_display", |b| {
        b.iter(|| black_box(old(&columns, &rows)))
    });
    group.bench_function("csv_rows_ryu", |b| {
        b.iter(|| black_box(new(&columns, &rows)))
    });
    group.finish();
}

criterion_group!(benches, csv_output);
criterion_main!(benches);

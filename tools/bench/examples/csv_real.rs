//! The runner's CSV writer on a real result table: reads a CSV written by
//! `fmu-run`, writes its rows again with `CsvRows` (checking the bytes are
//! the file's own) and times it, µs per row (median of `--repeats`).
//!
//! `cargo run --release -p fmu-bench --example csv_real -- FILE.csv [--repeats 20]`
use std::time::Instant;

use fmu_runner::csv_out::CsvRows;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).expect("usage: csv_real FILE.csv [--repeats N]");
    let repeats: usize = args
        .iter()
        .position(|a| a == "--repeats")
        .and_then(|i| args.get(i + 1))
        .map_or(20, |v| v.parse().expect("a number"));
    let text = std::fs::read(path).expect("read the CSV");
    let mut lines = text.split(|&b| b == b'\n').filter(|l| !l.is_empty());
    let header = lines.next().expect("a header");
    let columns: Vec<String> = std::str::from_utf8(header)
        .expect("utf-8")
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            std::str::from_utf8(l)
                .expect("utf-8")
                .split(',')
                .map(|c| c.parse::<f64>().expect("a number"))
                .collect()
        })
        .collect();
    let write = || {
        let mut w = CsvRows::new(Vec::with_capacity(text.len()), &columns).expect("header");
        for r in &rows {
            w.row(r).expect("row");
        }
        w.finish().expect("finish")
    };
    assert!(write() == text, "the bytes differ from the file's");
    let mut per_row: Vec<f64> = (0..repeats)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(write());
            t.elapsed().as_secs_f64() * 1e6 / rows.len() as f64
        })
        .collect();
    per_row.sort_by(f64::total_cmp);
    println!(
        "{} rows x {} columns: {:.2} us per row (min {:.2}, max {:.2}), same bytes as the file",
        rows.len(),
        columns.len(),
        per_row[per_row.len() / 2],
        per_row[0],
        per_row[per_row.len() - 1]
    );
}

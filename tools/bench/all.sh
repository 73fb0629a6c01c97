#!/usr/bin/env bash
# Every benchmark of issue 10 in one run, each printing its targets next to the
# measured value and the peer's (MuJoCo, scipy, numpy, the old figures), then
# one summary table "target | measured | peer | met" parsed from those tables
# (tools/bench/targets.py --from out/bench; out/bench/targets.txt):
#   bash tools/bench/all.sh            # after `bash tools/demo.sh` (FMUs built, .venv ready)
# Writes the printed tables to out/bench/<name>.txt as well. Benchmarks, not
# tests: timings depend on the machine and its load (the first line of each
# file says what the load average was).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$ROOT"
PY=.venv/bin/python
OUT=out/bench
mkdir -p "$OUT"
cargo build --release --quiet -p fmu-runner
run() {
  local name=$1; shift
  echo "== $name: $*"
  { echo "# $(date -u +%FT%TZ), load average $(cut -d' ' -f1-3 /proc/loadavg), $(nproc) cores: $*"; "$@"; } 2>&1 | tee "$OUT/$name.txt"
}
run contact_eval cargo bench --quiet -p contact-registry
run runner_rtf $PY tools/bench/runner_rtf.py --repeats 5
run rover_vs_mujoco $PY tools/bench/rover_vs_mujoco.py --repeats 5
run simulate_vs_loop $PY tools/bench/simulate_vs_loop.py --repeats 5
run wong_reece_vs_numpy $PY tools/bench/wong_reece_vs_numpy.py
run wall_climb_vs_scipy $PY tools/bench/wall_climb_vs_scipy.py --runs 7
run scaling $PY tools/bench/scaling.py --repeats 5
run step_split cargo run --release --quiet -p fmu-bench --example step_split -- --steps 1000 --repeats 5
# the runner's CSV writer on a real rover table (µs per row; the bytes checked against fmu-run's)
run csv_writer bash -c "target/release/fmu-run target/fmu/rover_mer.fmu --stop 10 --step 0.01 --set contact.model=pacejka --set motor.mode=speed --set cmd.speed.all=1 --quiet --output $OUT/csv_writer_input.csv && cargo run --release --quiet -p fmu-bench --example csv_real -- $OUT/csv_writer_input.csv --repeats 20"
run targets $PY tools/bench/targets.py --from "$OUT"
echo "tables in $OUT/"

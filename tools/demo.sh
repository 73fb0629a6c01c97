#!/usr/bin/env bash
# The main job: build every FMU and run the demo, which drives them through
# fmpy and writes CSV results and PNG plots to out/.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
bash tools/env.sh
cargo run --release --quiet -p fmu-bundler -- --all
.venv/bin/python tools/demo/run.py --out out "$@"

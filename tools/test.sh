#!/usr/bin/env bash
# The whole test suite: Rust unit and integration tests of every crate, the
# bundled FMUs through fmpy, libcosim (libcosimpy) and ecos (ecospy).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
bash tools/env.sh

echo "== formatting and lints =="
cargo fmt --all -- --check
cargo clippy --workspace --all-targets --quiet -- -D warnings

echo "== bundling every FMU (the Rust integration tests drive them too) =="
cargo run --release --quiet -p fmu-bundler -- --all

echo "== cargo test (workspace, release) =="
cargo test --workspace --release --quiet --no-fail-fast

echo "== pytest: FMUs through real importers and masters =="
.venv/bin/python -m pytest tests -q -rA --durations=10

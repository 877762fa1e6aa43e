#!/usr/bin/env bash
# Runs every test of the project: Rust (workspace tests in release, fmt,
# clippy, rustdoc's links, the no_std build) and, when the Python package exists, Python
# (a virtualenv with maturin, numpy and pytest, built from this checkout).
# Installs what it needs by itself. Used by .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never

step() { printf '\n==> %s\n' "$*"; }

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy -D warnings"
cargo clippy --workspace --all-targets -q -- -D warnings

step "cargo doc -D warnings (the public docs' links resolve)"
RUSTDOCFLAGS="-D warnings" cargo doc -q --workspace --no-deps

step "no_std build of softskin-core"
cargo build -q -p softskin-core --no-default-features
cargo build -q -p softskin-core --no-default-features --features serde
if rustup target list --installed 2>/dev/null | grep -qx thumbv7em-none-eabihf; then
  step "softskin-core for thumbv7em-none-eabihf"
  cargo build -q -p softskin-core --no-default-features --target thumbv7em-none-eabihf
else
  echo "(thumbv7em-none-eabihf not installed: embedded build check skipped)"
fi

step "cargo test (release: the grids and property tests are numerical)"
# CI runs the property tests on one fixed seed, so that a rare case found
# later never makes a submission flaky; a plain `cargo test` explores anew.
export PROPTEST_RNG_SEED=${PROPTEST_RNG_SEED:-20261214}
cargo test --workspace --release

step "the embedded-style loop (no allocation in the loop; exits non-zero otherwise)"
cargo run -q --release -p softskin-core --example embedded_loop

step "the Rust examples (examples/: mechanics, estimate, control, chain; each exits non-zero on an error)"
for e in sweep estimate control chain; do
  cargo run -q --release -p softskin --example "$e" >/dev/null
done

if [ -f python/pyproject.toml ]; then
  step "Python: virtualenv, wheel, pytest"
  VENV=${SOFTSKIN_VENV:-.venv}
  [ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
  "$VENV/bin/python" -m pip install -q --upgrade pip
  # numpy (runtime), pytest, mypy (stubtest), matplotlib (the plot tests),
  # mcap (reads the replay output in python/tests/test_replay_mcap.py)
  "$VENV/bin/python" -m pip install -q "maturin>=1.9.4,<2" numpy pytest mypy matplotlib mcap mcap-protobuf-support
  # felupe (and its scipy): the optional `spa` extra, the PneuNet FEM study
  # of python/tests/test_spa.py (skipped where it cannot be installed)
  "$VENV/bin/python" -m pip install -q "felupe>=11" || echo "(felupe not installed: the FEM tests will be skipped)"
  # one release build (python/pyproject.toml's [tool.maturin] profile), by the
  # venv's maturin, into the workspace's target/; always rebuilt and reinstalled
  "$VENV/bin/python" -m pip install -q --no-build-isolation --no-deps --force-reinstall ./python
  "$VENV/bin/python" -m pytest -q python/tests
fi

step "all tests passed"

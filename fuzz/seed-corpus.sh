#!/usr/bin/env bash
# Seeds fuzz/corpus/<target>/ from the fixtures (issue 13), for
#   cargo +nightly fuzz run <target> fuzz/corpus/<target>   (from fuzz/: corpus/<target>)
# - log_reader, replay: fixtures/logs/*.mcap, fixtures/crash/*.mcap and, when
#   the release `softskin` binary is built, two small logs with lz4 and with
#   uncompressed chunks (the fuzzer's mutations reach records inside those;
#   a zstd chunk only tests the CRC);
# - model_file: fixtures/presets/*.toml.
# Idempotent: files are named by content (sha1), so rerunning adds nothing.
set -euo pipefail
cd "$(dirname "$0")"
ROOT=..
add() { # add TARGET FILE
  local d=corpus/$1
  mkdir -p "$d"
  cp "$2" "$d/$(sha1sum "$2" | cut -c1-40)"
}
for f in "$ROOT"/fixtures/logs/*.mcap "$ROOT"/fixtures/crash/*.mcap; do
  add log_reader "$f"
  add replay "$f"
done
BIN=${SOFTSKIN_BIN:-${CARGO_TARGET_DIR:-$ROOT/target}/release/softskin}
if [ -x "$BIN" ]; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  for c in none lz4; do
    "$BIN" simulate --protocol sweep --steps 2 --compression "$c" -o "$tmp/sweep-$c.mcap" >/dev/null
    "$BIN" simulate --protocol spiral --samples 6 --compression "$c" -o "$tmp/spiral-$c.mcap" >/dev/null
    for f in "$tmp"/*-"$c".mcap; do add log_reader "$f"; add replay "$f"; done
  done
else
  echo "(no $BIN: build it with cargo build --release for the uncompressed seed logs)"
fi
for f in "$ROOT"/fixtures/presets/*.toml; do
  add model_file "$f"
done
for t in log_reader replay model_file; do
  echo "corpus/$t: $(ls "corpus/$t" | wc -l) files"
done

#!/usr/bin/env bash
# Seeds fuzz/corpus/<target>/ from the fixtures (issue 13), for
#   cargo +nightly fuzz run <target> fuzz/corpus/<target>   (from fuzz/: corpus/<target>)
# - log_reader, replay: fixtures/logs/*.mcap, fixtures/crash/*.mcap and, when
#   the release `softskin` binary is built, two small logs with lz4 and with
#   uncompressed chunks (the fuzzer's mutations reach records inside those;
#   a zstd chunk only tests the CRC);
# - model_file: fixtures/presets/*.toml;
# - input_decoder: hand-written messages of the four input schemas
#   (docs/log-format.md), with the forms decode.rs handles and declines.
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
mkdir -p corpus/input_decoder
i=0
while IFS= read -r line; do
  [ -n "$line" ] || continue
  i=$((i + 1))
  printf '%s' "$line" > "corpus/input_decoder/seed-$i"
done <<'JSON'
{"timestamp":{"sec":1,"nsec":500000000},"lengths":[0.0412,0.0408,0.0415,0.0411,0.0409,0.0413]}
{"timestamp":{"sec":1,"nsec":0},"lengths":[0.04,null,0.041],"valid":[true,false,true]}
{"lengths":[4.1e-2,4.08E-2,-0.0,1e0],"valid":null,"timestamp":{"nsec":7,"sec":4294967295}}
{"timestamp":{"sec":2,"nsec":0},"pressures":[0,12500.5,25000,1e4]}
{ "timestamp" : { "sec" : 3 , "nsec" : 1 } , "pressures" : [ ] , "extra" : {"a":[1,{"b":"\u00e9"}]} }
{"timestamp":{"sec":0,"nsec":0},"frame_id":"world","reference":[[0.0,0.0],[0.01,1.5707963267948966]],"positions":[[0.001,0.002,0.12],null]}
{"timestamp":{"sec":5,"nsec":5},"state":{"kx":1.5,"ky":-0.25,"lambda":1.01,"alpha_max":0.0}}
{"timestamp":{"sec":5,"nsec":5},"state":{"kx":1.5,"ky":-0.25,"lambda":1.01,"alpha_max":0.0},"state":{"kx":0,"ky":0,"lambda":1,"alpha_max":0}}
{"timestamp":[1,2],"pressures":[1]}
{"timestamp":{"sec":1.0,"nsec":0},"pressures":[1e400]}
{"timestamp":{"sec":1,"nsec":0},"frame_id":"w\"x","reference":[],"positions":[]}
JSON
for t in log_reader replay model_file input_decoder; do
  echo "corpus/$t: $(ls "corpus/$t" | wc -l) files"
done

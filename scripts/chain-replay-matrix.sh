#!/usr/bin/env bash
# The chain's replay against the open-loop prediction (docs/chains.md,
# "Logs: simulate and replay"): each chain preset's spiral (300 samples at
# 30 Hz, 0.1 mm noise, seed 7) with the truth = the model, a hidden 50 g
# payload and (arm2) a 20 % stiffer host; prints eq. 20 and the RMS
# curvature error of the estimate and of the prediction. Run from the
# repository root: bash scripts/chain-replay-matrix.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build -q --release -p softskin-cli
B=target/release/softskin
D=$(mktemp -d)
trap 'rm -rf "$D"' EXIT
for m in arm2-dragonskin10 arm3-mixed; do
  for case in model payload stiff; do
    case $case in
      model) set=();;
      payload) set=(--set payload.mass=0.05);;
      stiff) [ "$m" = arm3-mixed ] && continue; set=(--set "segments[*].model.body.youngs_modulus=259.2e3");;
    esac
    $B simulate --model $m --protocol spiral --noise 0.1 --seed 7 "${set[@]}" -o "$D/$m-$case.mcap" > /dev/null
    $B replay "$D/$m-$case.mcap" -o "$D/$m-$case.replay.mcap" --json 2> /dev/null | python3 -c "
import json, math, sys
v = json.load(sys.stdin)
c, m = v['chain'], v['markers']
rms = lambda a: math.sqrt(sum(e[0] ** 2 + e[1] ** 2 for e in a) / len(a))
e, p = rms(c['estimate_rms_error']), rms(c['predicted_rms_error'])
ee, pe = m['estimate']['overall'], m['predicted']['overall']
print(f'$m, truth $case: eq. 20 estimate {ee * 100:.2f} %, prediction {pe * 100:.2f} % ({ee / pe:.2f} x); '
      f'RMS curvature estimate {e:.4f}, prediction {p:.4f} 1/m; rejected {v[\"samples\"][\"rejected\"]}')
"
  done
done

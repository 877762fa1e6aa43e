"""Estimate the state from a sensor log and plot it against the markers.

Reads a bundled MCAP log with ``softskin.read_log`` (default: the sweep of
``fixtures/logs/parallel-dragonskin10-sweep.mcap``, made by ``softskin
simulate`` with 0.1 mm of noise on the sensor lengths and the markers):
the estimator turns the logged lengths (and pressures) into states, whose
markers are drawn against the tracked ones (Fig. 13 of seed 000) and scored
by eq. 20. The model is the log's own (its ``model.toml`` attachment).

Run: python python/examples/02_estimate.py [output.png] [log.mcap]
"""

import sys
from pathlib import Path

import numpy as np

import softskin

default = Path(__file__).resolve().parents[2] / "fixtures" / "logs" / "parallel-dragonskin10-sweep.mcap"
path = sys.argv[2] if len(sys.argv) > 2 else default
log = softskin.read_log(path)
for p in log["problems"]:
    print("problem:", p)
model = log["model"]
if model is None:
    sys.exit(f"{path}: the log has no model attachment")

sensors, markers = log["/skin/sensors"], log["/mocap/markers"]
pressures = log["/skin/pressures"]
# each sample takes the last pressures logged at or before it (zero-order hold)
held = np.searchsorted(pressures["time_ns"], sensors["time_ns"], side="right") - 1
P = pressures["pressures"][np.maximum(held, 0)]
L, V = sensors["lengths"], sensors["valid"]
X = markers["positions"]
print(f"{path}: {len(L)} samples of {model.n_sensors} sensors, {X.shape[1]} markers ({model.name})")

Q, C = softskin.estimate_batch(model, L, pressures=P, valid=V)
ok = np.isfinite(Q).all(axis=1)
points = model.top_points(Q[ok], markers["reference"])
# eq. 20 normalises by the paper's l_max of the experiment (Dragon Skin 10: 67 mm, seed 000 section 4.1.1)
travel = softskin.paper.load("seed000_max_travel")
presets = [str(p) for p in travel["preset"]]
experiment = model.name if model.name in presets else "parallel-dragonskin10"
l_max = float(travel["max_travel"][presets.index(experiment)]) * 1e-3
# the run's error: each tick's mean over its visible markers, then the mean over ticks
err, per_tick = softskin.tracking_error(points, X[ok], l_max)
sd = np.sqrt(np.diagonal(C[ok], axis1=1, axis2=2))
print(f"{ok.sum()} of {len(Q)} ticks estimated; error (eq. 20): {err:.1%}, worst tick {np.nanmax(per_tick):.1%}")
print(f"posterior sd of kx: median {np.median(sd[:, 0]):.3f} 1/m")

try:
    from softskin import plot
except ImportError:
    print('(pip install "softskin[plot]" for the figure)')
else:
    out = sys.argv[1] if len(sys.argv) > 1 else "estimate.png"
    fig = plot.top_view(X[ok], {"estimate": points}, radius=model.radius, preset=experiment,
                        title=f"Tracked vs estimated markers ({experiment})")
    fig.savefig(out, dpi=120)
    print("wrote", out)

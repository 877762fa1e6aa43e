"""Estimate the state from sensor lengths and plot it against the markers.

The log is simulated here (issue 4's MCAP logs are not bundled yet): the
model sweeps each actuator, its sensor lengths get 0.1 mm of noise and its
rim markers 1 mm; the estimator turns the noisy lengths (and the pressures)
back into states, whose markers are drawn against the "tracked" ones
(Fig. 13 of seed 000) and scored by eq. 20.

Run: python python/examples/02_estimate.py [output.png]
"""

import sys

import numpy as np

import softskin

model = softskin.Model.load("parallel-dragonskin10")
rng = np.random.default_rng(7)

pressures, lengths, tracked = [], [], []
for a in range(model.n_actuators):
    run = softskin.sweep(model, a, steps=10)
    pressures.append(run["pressures"])
    lengths.append(run["sensor_lengths"] + rng.normal(0.0, 1e-4, run["sensor_lengths"].shape))
    tracked.append(run["points"] + rng.normal(0.0, 1e-3, run["points"].shape))
P = np.concatenate(pressures)
L = np.concatenate(lengths)
X = np.concatenate(tracked)

Q, C = softskin.estimate_batch(model, L, pressures=P)
ok = np.isfinite(Q).all(axis=1)
points = model.top_points(Q[ok])
l_max = float(softskin.paper.load("seed000_max_travel")["max_travel"][1]) * 1e-3  # Dragon Skin 10, 67 mm
err = softskin.tracking_error(points, X[ok], l_max)
sd = np.sqrt(np.diagonal(C[ok], axis1=1, axis2=2))
print(f"{ok.sum()} of {len(Q)} ticks estimated; error (eq. 20): mean {err.mean():.1%}, max {err.max():.1%}")
print(f"posterior sd of kx: median {np.median(sd[:, 0]):.3f} 1/m")

try:
    from softskin import plot
except ImportError:
    print('(pip install "softskin[plot]" for the figure)')
else:
    out = sys.argv[1] if len(sys.argv) > 1 else "estimate.png"
    fig = plot.top_view(X[ok], {"estimate": points}, radius=model.radius, title="tracked vs estimated markers")
    fig.savefig(out, dpi=120)
    print("wrote", out)

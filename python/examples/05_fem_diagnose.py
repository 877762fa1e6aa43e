"""Diagnose on FEM data (issue 20, item 4): the FElupe solid (softskin.fem)
standing upright under gravity is the "robot"; each of its four paths is
pulled in turn, and its paths' lengths (the sensors) and rim markers, with
0.1 mm and 0.2 mm of noise, go through softskin.diagnose starting from a
model without gravity and from the lumped-gravity model.

    .venv/bin/python python/examples/05_fem_diagnose.py [--axial N] [--steps K]

Prints the FEM's wall time and each diagnosis's steps (effect named,
held-out eq. 20 error). The model is fem.tension_model's like-for-like
host (sensor forces, interface and plasticity off; a path's tension is
1e-3 N per Pa of its "pressure").
"""
import argparse
import time

import numpy as np

import softskin
from softskin import fem

PRESET = "parallel-dragonskin10"
T_MAX = 6.0  # N


def fem_data(model, steps, mesh, markers=8, seed=5):
    """Pressures (Pa), sensor lengths (m), markers (m) and marker refs of
    the FEM pulled path by path to T_MAX in `steps` steps, upright."""
    refs = model.rim_markers(markers)
    rng = np.random.default_rng(seed)
    P, S, M = [], [], []
    tensions = np.linspace(T_MAX / steps, T_MAX, steps)
    for k in range(model.n_paths):
        rows = np.zeros((steps, model.n_paths))
        rows[:, k] = tensions
        r = fem.solve(model, rows, gravity="model", markers=markers, mesh_settings=mesh)
        if not r.all_converged:
            raise RuntimeError(r.status)
        for i, s in enumerate(r.steps):
            p = np.zeros(model.n_actuators)
            p[k] = tensions[i] / fem.TENSION_PER_PASCAL
            P.append(p)
            S.append(s.path_lengths + 0.1e-3 * rng.standard_normal(model.n_paths))
            M.append(s.rim_markers + 0.2e-3 * rng.standard_normal(s.rim_markers.shape))
    return np.array(P), np.array(S), np.array(M), refs


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--axial", type=int, default=24, help="axial cells of the FEM mesh (default 24)")
    ap.add_argument("--steps", type=int, default=6, help="tension steps per path")
    a = ap.parse_args()
    model = softskin.Model.load(PRESET)
    t0 = time.time()
    P, S, M, refs = fem_data(model, a.steps, fem.MeshSettings(axial=a.axial))
    print(f"FEM: {len(P)} samples in {time.time() - t0:.0f} s")
    for label, gravity in [("no gravity", False), ("lumped gravity", True)]:
        start = fem.tension_model(model, 0, gravity=gravity)
        # every path gets the tension actuator (tension_model gives it to one)
        d = start.to_dict()
        for p in d["paths"]:
            p["actuator"] = {"coefficients": [0.0, fem.TENSION_PER_PASCAL, 0.0, 0.0, 0.0]}
        start = softskin.Model.from_dict(d)
        r = softskin.diagnose(
            model=start, pressures=P, sensors=S, markers=M, marker_refs=refs,
            marker_noise=0.2e-3, sensor_noise=0.1e-3, sensor_faults=False,
        )
        print(f"\nstarting from the model with {label}: named {r['named']}")
        for s in r["steps"]:
            print(f"  {str(s['effect']):12s} held-out eq. 20 {s['held_out_error']:.3f} %")
            for c in sorted(s.get("candidates", []), key=lambda c: c.get("held_out_error") or 1e9)[:4]:
                print(f"      candidate {c['effect']:12s} {c.get('held_out_error')}")
        print("  " + r["conclusion"])


if __name__ == "__main__":
    main()

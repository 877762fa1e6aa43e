"""Why the segment model bends and shortens more than the FEM at small loads
(issue 20; docs/validation.md, "The bonded ends").

The FEM's host is bonded to a clamped base and a rigid cap; the segment
model (seed 000) is a rod whose cross-sections deform freely. Near a bonded
face a nearly incompressible solid cannot contract or bulge sideways, so it
cannot stretch or shorten axially either: a boundary layer a fraction of a
radius long is much stiffer than the rest. If that is what the model lacks,
its excess is an end effect: a fixed length `dL` of the host that does not
bend or shorten as the rest does, so the relative excess falls as `dL / L`.
This script changes the length (and the radius) of parallel-dragonskin10's
host, keeps the mesh's cell length (about 2.1 mm along the axis, the fine
mesh of the validation study), and loads it in the small-strain range:

- bending: path 1 pulled at a tension that bends it about 10 deg (the
  bend scales as `T L / R^3`);
- compression: paths 1 and 3 at 1 N each.

For each it prints the FEM's value, the model's (compressibility on), the
model's excess in per cent and the `dL` it amounts to,
`dL = L (1 - fem / model)`.

Run (FElupe needed: ``pip install "softskin[spa]"``; about 3 min):

    python python/examples/end_effect_study.py
"""

from __future__ import annotations

import time

import numpy as np

import softskin
from softskin import fem

PRESET = "parallel-dragonskin10"
CELL = 0.1 / 48  # m, the fine mesh's cell length along the axis


def host(length: float, radius: float) -> softskin.Model:
    m = softskin.Model.load(PRESET)
    return m.with_set(f"body.length={length}").with_set(f"body.radius={radius}")


def mesh(length: float) -> fem.MeshSettings:
    return fem.MeshSettings(axial=max(8, round(length / CELL)))


def bending(length: float, radius: float) -> tuple[float, float]:
    """Tip rotation (deg), FEM and model, at about 10 deg of bend."""
    tension = 1.0 * (0.1 / length) * (radius / 0.015) ** 3
    r = fem.compare(host(length, radius), 0, [tension], mesh_settings=mesh(length))[0]
    return r.paper, r.model


def compression(length: float, radius: float) -> tuple[float, float]:
    """Shortening of the cylinder's top centre (mm), FEM and model, paths
    1 and 3 at 1 N each."""
    m = host(length, radius)
    rows = np.zeros((1, m.n_paths))
    rows[0, [0, 2]] = 1.0
    r = fem.solve(m, rows, mesh_settings=mesh(length))
    fem_mm = 1e3 * (length - np.asarray(r.cap_position)[-1][2])
    q = fem.model_solutions(fem.tension_model(m, [0, 2]), [0, 2], [1.0])[0].state
    return fem_mm, 1e3 * length * (1.0 - q[2])


def main() -> None:
    print("| load | L (mm) | R (mm) | FEM | model | model excess | dL (mm) | dL / R | wall (s) |")
    print("|---|---|---|---|---|---|---|---|---|")
    cases = [("bending (deg)", bending, L, 0.015) for L in (0.05, 0.1, 0.2)]
    cases += [("bending (deg)", bending, 0.1, R) for R in (0.010, 0.0075)]
    cases += [("compression (mm)", compression, L, 0.015) for L in (0.05, 0.1, 0.2)]
    for label, f, length, radius in cases:
        t0 = time.perf_counter()
        a, b = f(length, radius)
        dl = 1e3 * length * (1.0 - a / b)
        print(
            f"| {label} | {1e3 * length:.0f} | {1e3 * radius:.1f} | {a:.3f} | {b:.3f} | "
            f"{100 * (b / a - 1):+.2f} % | {dl:.2f} | {dl / (1e3 * radius):.2f} | "
            f"{time.perf_counter() - t0:.0f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()

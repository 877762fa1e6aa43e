"""Renders docs/spa/*.png: seed 001's Figs. 3-14 (where our FEM gives the
same quantity) and the bending angle vs pressure, in seed 001's setup
(softskin.spa.solve's defaults), on the finer mesh of docs/spa.md (3 mm
elements, 2 through each wall; about 10 min on 2 cores).

    .venv/bin/python docs/spa/figures.py
"""
from __future__ import annotations

import pathlib
from typing import Sequence

import matplotlib

matplotlib.use("Agg")

import softskin.spa as spa  # noqa: E402

OUT = pathlib.Path(__file__).resolve().parent
FINER = spa.FemSettings(element_size=0.003, wall_elements=2)


def render(results: Sequence[spa.PneuNetResult]) -> None:
    """Writes the figures of ``results`` (Dragon Skin 10 first, then 30)."""
    ds10, ds30 = results
    spa.plot_deformation(ds10).savefig(OUT / "fig3_ds10_deformation.png", dpi=110)
    spa.plot_deformation(ds30).savefig(OUT / "fig4_ds30_deformation.png", dpi=110)
    spa.plot_deformation_vs_pressure(results).savefig(OUT / "fig9_deformation_vs_pressure.png", dpi=110)
    spa.plot_stress_vs_pressure(results).savefig(OUT / "fig11_stress_vs_pressure.png", dpi=110)
    spa.plot_stress_strain(results).savefig(OUT / "fig13_stress_strain.png", dpi=110)
    spa.plot_strain_vs_pressure(results).savefig(OUT / "fig13_strain_vs_pressure.png", dpi=110)
    spa.plot_bending_angle_vs_pressure(results).savefig(OUT / "bending_angle_from_rest_vs_pressure.png", dpi=110)
    spa.plot_bending_angle_vs_pressure(results, reference="undeformed").savefig(
        OUT / "bending_angle_from_undeformed_vs_pressure.png", dpi=110)


if __name__ == "__main__":
    render([spa.solve(m, settings=FINER) for m in ("dragonskin10", "dragonskin30")])

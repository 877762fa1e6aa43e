"""Load a preset and sweep one actuator from 0 to the pressure limit.

Run: python python/examples/01_sweep.py [preset] [actuator (1-based)]
"""

import sys

import numpy as np

import softskin

name = sys.argv[1] if len(sys.argv) > 1 else "parallel-dragonskin10"
actuator = int(sys.argv[2]) - 1 if len(sys.argv) > 2 else 0

model = softskin.Model.load(name)
print(model)
print(f"presets: {', '.join(softskin.presets())}")

# the paper's protocol: this actuator alone, 0 -> P_max, each solve warm-started
run = softskin.sweep(model, actuator, steps=10)

print(f"\nactuator {actuator + 1} of {model.n_actuators}, P_max = {model.max_pressure / 1e3:.0f} kPa")
print("  P (kPa)   kx (1/m)   ky (1/m)   lambda   alpha (deg)   max marker travel (mm)")
for p, q, d in zip(run["pressures"][:, actuator], run["states"], run["travel"]):
    print(f"{p / 1e3:9.1f} {q[0]:10.3f} {q[1]:10.3f} {q[2]:8.4f} {np.degrees(q[3]):12.3f} {d.max() * 1e3:16.2f}")

# one solve in full: lengths and tensions
r = model.mechanics(run["pressures"][-1])
print(f"\nat P_max: converged={r.converged} after {r.iterations} iterations (residual {r.residual:.1e})")
print("sensor lengths (mm):", np.round(r.sensor_lengths * 1e3, 2))
print("path tensions (N):  ", np.round(r.tensions, 3))
for w in r.warnings:
    print("warning:", w)

"""An arm of two segments (issue 21, docs/chains.md): load the preset
arm2-dragonskin10 (hanging), ramp the lower segment's actuator 1 with the
upper one unactuated, and print each segment's state and the tip. Each
step starts from the last equilibrium. The Python twin of
examples/chain.rs.

Run: python python/examples/06_chain.py [chain preset or file]
"""

import sys

import numpy as np

import softskin

name = sys.argv[1] if len(sys.argv) > 1 else "arm2-dragonskin10"
arm = softskin.Chain.load(name)
p_max = arm.max_pressures[0]
print(f"{name}: {arm.n_segments} segments ({', '.join(arm.segment_names)})")
print("  P1 (kPa)  lower kx (1/m)  upper kx (1/m)  tip x (mm)  tip z (mm)  iterations")
warm = None
for k in range(6):
    p = [np.zeros(c) for c in arm.n_actuators]
    p[0][0] = p_max * k / 5
    r = arm.mechanics(p, warm=warm)
    s, tip = r["states"], r["tip_position"]
    print(
        f"  {p[0][0] / 1e3:8.1f}  {s[0, 0]:14.4f}  {s[-1, 0]:14.4f}"
        f"  {tip[0] * 1e3:10.2f}  {tip[2] * 1e3:10.2f}  {r['iterations']:10d}"
    )
    warm = s

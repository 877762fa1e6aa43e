"""An arm of two segments (issue 21, docs/chains.md): load the preset
arm2-dragonskin10 (hanging), ramp the lower segment's actuator 1 with the
upper one unactuated, and print each segment's state and the tip. Each
step starts from the last equilibrium. Then the controller: the pressures
of every segment that put the tip where the second step's was, then where
the last step's was (from the first command, warm). Last the estimator:
each step's sensor lengths alone (the pressures unknown), tick by tick,
the lower segment's kx and P1 estimated beside the truth. The Python twin
of examples/chain.rs.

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
tips = []
readings = []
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
    tips.append(tip)
    readings.append((r["sensor_lengths"], s[0, 0], p[0][0]))

# the controller: the tip where the second step's was, then the last's
ctl = softskin.ChainController(arm)
for tip in (tips[2], tips[5]):
    c = ctl.solve(tip=tip)
    kpa = " ".join("[" + ", ".join(f"{x / 1e3:.1f}" for x in p) + "]" for p in c["pressures"])
    print(
        f"  tip at x {tip[0] * 1e3:.2f} mm, z {tip[2] * 1e3:.2f} mm: reachable {c['reachable']},"
        f" error {c['error']:.1e},"
        f" {c['iterations']} iterations, pressures (kPa) {kpa}"
    )
    if not c["reachable"]:
        sys.exit("the controller missed a reachable tip")

# the estimator: the ramp's sensor lengths alone, tick by tick
est = softskin.ChainEstimator(arm)
print("  estimate from the sensors alone: lower kx (1/m) estimated / true, P1 (kPa) estimated / true")
for lengths, kx, p1 in readings:
    e = est.estimate(lengths)
    print(
        f"  {e['states'][0, 0]:10.4f} / {kx:8.4f}   {e['pressures'][0][0] / 1e3:7.1f} / {p1 / 1e3:6.1f}"
        f"   ({e['status']}, {e['iterations']} iterations)"
    )
    if abs(e["states"][0, 0] - kx) > 0.05:
        sys.exit("the estimate is off the truth")

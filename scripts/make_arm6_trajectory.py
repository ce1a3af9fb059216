#!/usr/bin/env python3
"""Writes robots/arm6_trajectory.csv: a point-to-point move of the 6-DoF arm.

Every joint follows the quintic rest-to-rest profile s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (τ = t/T) from its
start to its end position in T = 2 s: position, velocity and acceleration are continuous, and
velocity and acceleration are zero at both ends. The CSV carries the exact `.vel` and `.acc`
columns, so tribo does not differentiate. 101 samples every 20 ms.

Standard library only:  python3 scripts/make_arm6_trajectory.py
"""

import os

JOINTS = ["shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"]
START = [0.0, -0.4, 0.9, 0.0, 0.6, 0.0]
END = [1.8, -1.1, 1.6, 1.2, -0.5, 2.0]
T = 2.0
SAMPLES = 101


def quintic(tau):
    """s, ds/dτ, d²s/dτ² of the rest-to-rest quintic."""
    s = tau**3 * (10 - 15 * tau + 6 * tau**2)
    ds = 30 * tau**2 * (1 - tau) ** 2
    dds = 60 * tau * (1 - tau) * (1 - 2 * tau)
    return s, ds, dds


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = os.path.join(here, "..", "robots", "arm6_trajectory.csv")
    header = ["time"] + JOINTS + [j + ".vel" for j in JOINTS] + [j + ".acc" for j in JOINTS]
    lines = ["# arm6: quintic rest-to-rest move in 2 s (scripts/make_arm6_trajectory.py); SI units",
             ",".join(header)]
    for k in range(SAMPLES):
        t = T * k / (SAMPLES - 1)
        s, ds, dds = quintic(t / T)
        pos, vel, acc = [], [], []
        for a, b in zip(START, END):
            d = b - a
            pos.append(a + d * s)
            vel.append(d * ds / T)
            acc.append(d * dds / T**2)
        lines.append(",".join(repr(x) for x in [t] + pos + vel + acc))
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

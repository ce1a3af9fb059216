#!/usr/bin/env python3
"""Synthesise the gas pressure on the piston of the paper's slider-crank over one crank revolution.

The paper (Fig. 4) shows the piston pressure only as a plot, with its maximum, 65.8 kgf/cm^2.
This script builds a smooth, physically plausible curve with exactly that maximum and writes
robots/slider_crank_pressure.csv: columns `crank_angle_deg,pressure_Pa`, 0..360 deg in 1 deg steps,
gauge pressure (above atmospheric) in Pa, >= 0. Crank angle 0 is top dead centre (TDC), as in
robots/slider_crank.urdf; the cycle is two-stroke-like (firing at every TDC), so 0 and 360 deg are
the same state and the table is periodic.

Model (single-zone, crank angle theta in degrees, theta in [-180, 180], 0 = TDC):

  geometry   r = 0.0762 m (crank), l = 0.286 m (rod), A = 30 cm^2 (piston crown, bore 61.8 mm)
             s(theta) = r (1 - cos theta) + l - sqrt(l^2 - r^2 sin^2 theta)   (distance from TDC)
             V(theta) = Vc + A s(theta),  Vc = A 2r / (eps - 1),  compression ratio eps = 8
  motored    p_m(theta) = p0 (V(-180) / V(theta))^n,  polytropic n = 1.3, p0 = 101325 Pa at BDC
  combustion Wiebe burnt fraction x(theta) = 1 - exp(-a ((theta - theta_s) / dtheta)^(m + 1))
             for theta >= theta_s, a = 5, m = 2, start theta_s = -18 deg, duration dtheta = 40 deg;
             the heat Q enters the first law  dp/dtheta = -n p V'/V + (n - 1) Q x'/V,
             integrated by RK4 (0.01 deg steps) from BDC (-180 deg) at p0.
  blowdown   the exhaust opens at theta_e = 130 deg: p = p0 + (p_cyl - p0) cos^2(pi/2 (theta - theta_e)/50)
             for theta_e <= theta <= 180, so the pressure is back at p0 at BDC, where compression
             starts again: the curve is continuous over the revolution.
  peak       the equations are linear in Q, so Q is chosen such that the largest gauge pressure
             p - p0 on the 1 deg grid is exactly 65.8 kgf/cm^2 = 65.8 * 98066.5 Pa = 6452775.7 Pa;
             it falls at 13 deg after TDC (Q is about 1.44 kJ a cycle).

Run from the repository root: python3 scripts/make_pressure_trace.py  (Python 3 standard library).
"""

import math
import os

R, L = 0.0762, 0.286           # crank radius and rod length, m (paper, Table 1)
AREA = 30e-4                   # piston crown, m^2 (paper: 30 cm^2)
EPS, N = 8.0, 1.3              # compression ratio, polytropic exponent
P0 = 101325.0                  # pressure at BDC (intake), Pa absolute
WIEBE_A, WIEBE_M = 5.0, 2.0
THETA_S, DTHETA = -18.0, 40.0  # start and duration of combustion, deg
THETA_E = 130.0                # exhaust opening, deg after TDC
PEAK = 65.8 * 98066.5          # 65.8 kgf/cm^2 in Pa (gauge)
SUB = 100                      # RK4 steps per degree

VC = AREA * 2.0 * R / (EPS - 1.0)


def volume(theta_deg):
    """Cylinder volume V and dV/dtheta (per radian) at crank angle theta (deg, 0 = TDC)."""
    t = math.radians(theta_deg)
    root = math.sqrt(L * L - (R * math.sin(t)) ** 2)
    s = R * (1.0 - math.cos(t)) + L - root
    ds = R * math.sin(t) + R * R * math.sin(t) * math.cos(t) / root
    return VC + AREA * s, AREA * ds


def burn_rate(theta_deg):
    """dx/dtheta (per radian) of the Wiebe function."""
    if theta_deg <= THETA_S:
        return 0.0
    u = (theta_deg - THETA_S) / DTHETA
    m1 = WIEBE_M + 1.0
    return WIEBE_A * m1 * u ** WIEBE_M * math.exp(-WIEBE_A * u ** m1) / math.radians(DTHETA)


def unit_heat_response():
    """Pressure rise per joule of heat released, dp/dQ, at each whole degree from -180 to 180."""
    h = math.radians(1.0 / SUB)

    def f(theta_deg, u):
        v, dv = volume(theta_deg)
        return -N * u * dv / v + (N - 1.0) * burn_rate(theta_deg) / v

    out, u = [0.0], 0.0
    for k in range(360 * SUB):
        th = -180.0 + k / SUB
        d = 1.0 / SUB
        k1 = f(th, u)
        k2 = f(th + d / 2, u + h / 2 * k1)
        k3 = f(th + d / 2, u + h / 2 * k2)
        k4 = f(th + d, u + h * k3)
        u += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        if (k + 1) % SUB == 0:
            out.append(u)
    return out


def blowdown(theta_deg):
    """Weight of the in-cylinder excess over P0 while the exhaust is open."""
    if theta_deg <= THETA_E:
        return 1.0
    return math.cos(0.5 * math.pi * (theta_deg - THETA_E) / (180.0 - THETA_E)) ** 2


def main():
    thetas = list(range(-180, 181))
    v_bdc = volume(-180.0)[0]
    unit = unit_heat_response()
    # gauge(theta) = motored[i] + Q * heat[i], both already weighted by the blowdown.
    motored = [blowdown(t) * (P0 * (v_bdc / volume(t)[0]) ** N - P0) for t in thetas]
    heat = [blowdown(t) * u for t, u in zip(thetas, unit)]

    def peak(q):
        return max(m + q * u for m, u in zip(motored, heat))

    lo, hi = 0.0, 1.0
    while peak(hi) < PEAK:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if peak(mid) < PEAK else (lo, mid)
    i_max = max(range(len(thetas)), key=lambda i: motored[i] + hi * heat[i])
    q = (PEAK - motored[i_max]) / heat[i_max]
    gauge = {t: max(0.0, m + q * u) for t, m, u in zip(thetas, motored, heat)}
    assert abs(max(gauge.values()) - PEAK) < 1e-6, max(gauge.values())

    here = os.path.dirname(os.path.abspath(__file__))
    path = os.path.join(here, "..", "robots", "slider_crank_pressure.csv")
    with open(path, "w", newline="\n") as out:
        out.write("crank_angle_deg,pressure_Pa\n")
        for c in range(0, 361):
            t = c if c <= 180 else c - 360
            out.write(f"{c},{gauge[t]:.1f}\n")
    print(f"heat released Q = {q:.1f} J, peak {PEAK:.1f} Pa at {thetas[i_max]} deg after TDC,"
          f" motored peak {max(motored):.0f} Pa; wrote {os.path.normpath(path)}")


if __name__ == "__main__":
    main()

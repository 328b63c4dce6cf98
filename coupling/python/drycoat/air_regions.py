#!/usr/bin/python3
"""The radial regions Inner / Middle / Blade of the hybridizer from the air-velocity profile of
the field used (thesis ch. 4-5: "three zones: near the inner cylinder, middle, blade region",
separated by the air velocity; PHYSICS.md section 4, "Radial regions").

The thesis separates the regions by the air's speed but states no rule. drycoat's rule:
  u(r)   the field's speed |U| (lab frame, the frozen MRF field as solved) averaged over the
         circle of radius r on the plane z (n_theta points; points inside the rotor or outside
         the mesh left out), at n_r radii over the blade span [r_in, r_tip];
  f(r) = (u(r) - u_min) / (u_max - u_min) over that span;
  edges  the inner/middle edge where f first reaches 1/3 going outward from r_in, the
         middle/blade edge where it first reaches 2/3 (linear between the sampled radii).
So Inner is the slow third of the speed range, Blade its fast third. For a speed rising
linearly with r the edges are the thirds of the span; the measured profiles are not linear
and move them (PHYSICS.md: the full chamber's Blade region starts 8.6 mm further in).
A profile that is not rising throughout the span is taken as it is and flagged
(`rising: false`); one whose first sample is already past a third of the range leaves the
Inner region none of the span, and is refused.

Without an air field the scenes keep the thirds of the blade span.
"""
import math

import numpy as np


RULE = "air-speed profile: thirds of the range of the azimuthal-mean speed over the blade span"


def speed_profile(case, z, r_lo, r_hi, n_r=60, n_theta=180):
    """(r, u): the azimuthal mean of |U| at n_r radii in [r_lo, r_hi] on the plane z (NaN where no
    point of the circle lies in the mesh's air)."""
    from drycoat import straight_pipe
    r = np.linspace(r_lo, r_hi, n_r)
    th = 2 * math.pi * np.arange(n_theta) / n_theta
    pts = np.array([[rr * math.cos(t), rr * math.sin(t), z] for rr in r for t in th])
    U, valid = straight_pipe.sample_case(case, pts)
    speed = np.linalg.norm(U, axis=1).reshape(n_r, n_theta)
    valid = valid.reshape(n_r, n_theta)
    u = np.array([speed[i][valid[i]].mean() if valid[i].any() else np.nan for i in range(n_r)])
    return r, u


def edges_from_profile(r, u, fractions=(1 / 3, 2 / 3)):
    """(edges, u_min, u_max): the radii where f = (u - u_min)/(u_max - u_min) first reaches each
    fraction going outward (linear between samples; NaN samples skipped)."""
    ok = ~np.isnan(u)
    if ok.sum() < 2:
        raise ValueError("the air field has fewer than two sampled radii on the blade span")
    r, u = np.asarray(r)[ok], np.asarray(u)[ok]
    lo, hi = float(u.min()), float(u.max())
    if not hi > lo:
        raise ValueError("the air speed is uniform over the blade span: no regions can be told apart")
    f = (u - lo) / (hi - lo)
    out = []
    for q in fractions:
        k = int(np.argmax(f >= q))                 # first sample at or above q (exists: max f = 1)
        if k == 0:
            raise ValueError(f"the air speed at the inner end of the blade span ({u[0]:.3g} m/s) is already "
                             f"{f[0]:.2f} of the way from its slowest ({lo:.3g}) to its fastest ({hi:.3g} m/s): "
                             "the slow third (Inner) would hold none of the span")
        out.append(float(r[k - 1] + (q - f[k - 1]) / (f[k] - f[k - 1]) * (r[k] - r[k - 1])))
    return out, lo, hi


def radial_regions(case, z, r_in, r_tip, n_r=60, n_theta=180):
    """{rule, edges [inner/middle, middle/blade], u_min, u_max, profile_r, profile_u, plane_z}."""
    r, u = speed_profile(case, z, r_in, r_tip, n_r, n_theta)
    edges, lo, hi = edges_from_profile(r, u)
    ok = ~np.isnan(u)
    rising = bool(np.all(np.diff(u[ok]) >= 0))
    return {"rule": RULE, "edges": edges, "u_min": lo, "u_max": hi, "plane_z": z, "rising": rising,
            "profile_r": r.tolist(), "profile_u": [None if np.isnan(x) else float(x) for x in u]}

"""A seat on a shaken base: the small test problem of the controller tests.

States: travel ``δ = z − z_b`` [m], seat velocity ``v`` [m/s], base velocity ``v_b`` and its
rate (a second-order shaping filter driven by unit white noise ``noise_left``, so that
the base acceleration has no white-noise feedthrough). ``m v' = −k δ − c (v − v_b) + f``.
Outputs are named as on the bus (seat ``p1``); ``aw_p1`` is the *unweighted* acceleration
here (no Wk filter: the closed forms stay simple).
"""

from __future__ import annotations

import control as ct
import numpy as np

MASS, STIFFNESS, DAMPING = 90.0, 40_000.0, 220.0
BASE_OMEGA, BASE_ZETA, BASE_GAIN = 2 * np.pi * 3.0, 0.3, 0.05


def seat_on_base(*, mass: float = MASS, stiffness: float = STIFFNESS, damping: float = DAMPING,
                 aw_is_velocity: bool = False) -> ct.StateSpace:
    m, k, c = mass, stiffness, damping
    w, z, g = BASE_OMEGA, BASE_ZETA, BASE_GAIN
    # x = [δ, v, v_b, v_b']
    A = np.array([[0, 1, -1, 0],
                  [-k / m, -c / m, c / m, 0],
                  [0, 0, 0, 1],
                  [0, 0, -w * w, -2 * z * w]], float)
    B = np.array([[0, 0], [0, 1 / m], [0, 0], [g * w * w, 0]], float)  # noise_left, force_p1
    a_row = A[1]
    C = np.vstack([a_row if not aw_is_velocity else [0, 1, 0, 0], a_row, [1, 0, 0, 0], [0, 1, -1, 0],
                   [0, 0, 0, 1], [0, 1, 0, 0]])
    D = np.zeros((6, 2))
    D[1, 1] = 1 / m
    if not aw_is_velocity:
        D[0, 1] = 1 / m
    return ct.ss(A, B, C, D, inputs=["noise_left", "force_p1"],
                 outputs=["aw_p1", "a_p1", "travel_p1", "travel_rate_p1", "a_base_p1", "v_p1"],
                 states=["travel", "v", "v_base", "a_base"], name="seat_on_base")

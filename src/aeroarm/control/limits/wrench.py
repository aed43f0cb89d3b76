"""The generalised force as an affine function of nu_dot: u = M nu_dot + h, h = C nu + G + L s
(docs/controller.md#generalised-force-and-actuator-rows)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from aeroarm.conventions import BASE_ANGULAR, BASE_LINEAR, E3, Matrix, Vector


class AffineForce(NamedTuple):
    """u(nu_dot) = mass @ nu_dot + bias, with rotation R (base to world) for the base-force projections."""

    mass: Matrix
    bias: Vector
    rotation: Matrix

    def thrust_and_torque_map(self) -> Matrix:
        """P_B = [e3^T R^T S_f; S_tau] (4 x nv): [f_z; tau_b] = P_B u (paper eqs. thrust_expression, torque_expression)."""
        p = np.zeros((4, self.bias.size))
        p[0, BASE_LINEAR] = self.rotation @ E3
        p[1:4, BASE_ANGULAR] = np.eye(3)
        return p

    def rows(self, selector: Matrix) -> tuple[Matrix, Vector]:
        """(A, b) with selector @ u = A nu_dot + b."""
        return selector @ self.mass, selector @ self.bias


def box_rows(a: Matrix, b: Vector, lower: Vector | float, upper: Vector | float) -> tuple[Matrix, Vector]:
    """lower <= A x + b <= upper as G x <= h (a scalar bound holds for every row)."""
    return np.concatenate([a, -a]), np.concatenate([upper - b, b - lower])

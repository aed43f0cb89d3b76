"""SO(3) exp/log: the log of a stack of rotations inverts Exp, near zero and near pi included."""

from __future__ import annotations

import numpy as np

from aeroarm.conventions import so3_exp, so3_log


def test_so3_log_of_a_stack_inverts_exp() -> None:
    rng = np.random.default_rng(7)
    axes = rng.normal(size=(300, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.concatenate([rng.uniform(0.0, np.pi - 1e-3, 290), [0.0, 1e-12, 1e-9, 1e-6, np.pi - 1e-7,
                                                                   np.pi - 1e-9, np.pi, 0.5, 2.0, 3.0]])
    rotations = np.array([so3_exp(a * u) for a, u in zip(angles, axes)])
    logs = so3_log(rotations)
    assert logs.shape == (300, 3)
    for rotation, w, single in zip(rotations, logs, (so3_log(r) for r in rotations)):
        np.testing.assert_allclose(so3_exp(w), rotation, atol=1e-6)  # the near-pi branch is good to ~1e-7
        np.testing.assert_allclose(w, single, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(logs[:290], axis=1), angles[:290], atol=1e-9)

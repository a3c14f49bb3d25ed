"""Gravity of planar finger chains, for all fingers of a hand at once.

Joint i of a finger carries every link from i outward. With q = 0 straight and
horizontal, positive q lifting (DESIGN §3), and absolute link angles θ_j = Σ_{k≤j} q_k:

    τ_g,i = −g Σ_{j≥i} m_j (x_com,j − X_i)
    K_g[i,l] = −∂τ_g,i/∂q_l = −g Σ_{j≥p} m_j (z_com,j − Z_p),   p = max(i, l)

(X, Z: joint axis positions; rotating about joint l moves a point by dx = −(z − Z_l) dq.)
For one joint these are the single link's −m g l_c cos q and −m g l_c sin q.
"""

from __future__ import annotations

import numpy as np

__all__ = ['Chain']


class Chain:
    """Links of several planar fingers, joints flattened in hand order.

    Args:
        finger_of_joint: finger index of each joint (joints of a finger contiguous,
            proximal first).
        length_m, mass_kg, com_m: per joint, its link's.
        gravity_m_per_s2: g in each joint's plane of motion (one value, or one per joint:
            0 for a finger moving in a horizontal plane).
    """

    def __init__(self, finger_of_joint: np.ndarray, length_m: np.ndarray, mass_kg: np.ndarray,
                 com_m: np.ndarray, gravity_m_per_s2: float | np.ndarray = 9.81) -> None:
        f = np.asarray(finger_of_joint)
        n = f.size
        same = f[:, None] == f[None, :]
        order = np.arange(n)
        self._outward = same & (order[None, :] >= order[:, None])    # [i, j]: j ≥ i
        self._before = same & (order[None, :] < order[:, None])      # [i, k]: k < i
        self._upto = same & (order[None, :] <= order[:, None])       # [j, k]: k ≤ j
        self._pivot = np.maximum(order[:, None], order[None, :])     # p = max(i, l)
        self._same = same
        self.length_m = np.asarray(length_m, float)
        self.mass_kg = np.asarray(mass_kg, float)
        self.com_m = np.asarray(com_m, float)
        self.gravity_m_per_s2 = np.broadcast_to(np.asarray(gravity_m_per_s2, float), (n,))

    def _points(self, position_rad: np.ndarray):
        theta = self._upto @ position_rad
        c, s = np.cos(theta), np.sin(theta)
        axis_x, axis_z = self._before @ (self.length_m * c), self._before @ (self.length_m * s)
        return axis_x, axis_z, axis_x + self.com_m * c, axis_z + self.com_m * s

    def torque(self, position_rad: np.ndarray) -> np.ndarray:
        """τ_g per joint [N·m] (negative: pulls the finger down)."""
        axis_x, _, com_x, _ = self._points(np.asarray(position_rad, float))
        m = self.mass_kg
        return -self.gravity_m_per_s2 * (self._outward @ (m * com_x) - axis_x
                                         * (self._outward @ m))

    def stiffness(self, position_rad: np.ndarray) -> np.ndarray:
        """K_g [N·m/rad], N × N (symmetric; zero between fingers)."""
        _, axis_z, _, com_z = self._points(np.asarray(position_rad, float))
        m = self.mass_kg
        h = self._outward @ (m * com_z) - axis_z * (self._outward @ m)
        return np.where(self._same, -(self.gravity_m_per_s2 * h)[self._pivot], 0.0)

"""Gravity and inverse dynamics of planar finger chains, for all fingers of a hand at once.

Joint i of a finger carries every link from i outward. With q = 0 straight and
horizontal, positive q lifting (DESIGN §3), and absolute link angles θ_j = Σ_{k≤j} q_k:

    τ_g,i = −g Σ_{j≥i} m_j (x_com,j − X_i)
    K_g[i,l] = −∂τ_g,i/∂q_l = −g Σ_{j≥p} m_j (z_com,j − Z_p),   p = max(i, l)

(X, Z: joint axis positions; rotating about joint l moves a point by dx = −(z − Z_l) dq.)
For one joint these are the single link's −m g l_c cos q and −m g l_c sin q.

The torque that moves the chain along q(t) without gravity (what a trajectory feeds
forward), from the links' centre-of-mass accelerations a_j and angular ones α_j = Σ_{k≤j} q̈_k:

    τ_i = Σ_{j≥i} [ (p_j − P_i) × m_j a_j + I_c,j α_j ]

(p_j: centre of mass, P_i: axis i, × the planar cross product, I_c the central inertia):
M(q)·q̈ plus the velocity-product terms, exactly; for one joint I·q̈.
"""

from __future__ import annotations

import numpy as np

__all__ = ['Chain']

#: cos(θ − 0) and cos(θ − π/2) = sin θ: both from one call.
_COS_SIN = np.array([0.0, np.pi / 2]).reshape(2, 1, 1)


class Chain:
    """Links of several planar fingers, joints flattened in hand order.

    Args:
        finger_of_joint: finger index of each joint (joints of a finger contiguous,
            proximal first).
        length_m, mass_kg, com_m: per joint, its link's.
        gravity_m_per_s2: g in each joint's plane of motion (one value, or one per joint:
            0 for a finger moving in a horizontal plane).
        axis_inertia_kg_m2: per joint, its link's inertia about the joint axis (None: a
            uniform rod's).
    """

    def __init__(self, finger_of_joint: np.ndarray, length_m: np.ndarray, mass_kg: np.ndarray,
                 com_m: np.ndarray, gravity_m_per_s2: float | np.ndarray = 9.81,
                 axis_inertia_kg_m2: np.ndarray | None = None) -> None:
        f = np.asarray(finger_of_joint)
        n = f.size
        same = f[:, None] == f[None, :]
        order = np.arange(n)
        # As floats: a matrix product with a bool matrix takes numpy's slow casting loop.
        self._outward = (same & (order[None, :] >= order[:, None])).astype(float)  # j ≥ i
        self._before = (same & (order[None, :] < order[:, None])).astype(float)    # k < i
        self._upto = (same & (order[None, :] <= order[:, None])).astype(float)     # k ≤ j
        self._pivot = np.maximum(order[:, None], order[None, :])     # p = max(i, l)
        self._same = same
        self.length_m = np.asarray(length_m, float)
        self.mass_kg = np.asarray(mass_kg, float)
        self.com_m = np.asarray(com_m, float)
        self.gravity_m_per_s2 = np.full(n, 0.0) + np.asarray(gravity_m_per_s2, float)
        axis = self.mass_kg * (self.length_m ** 2 / 12.0 + self.com_m ** 2) \
            if axis_inertia_kg_m2 is None else np.asarray(axis_inertia_kg_m2, float)
        self.central_inertia_kg_m2 = axis - self.mass_kg * self.com_m ** 2
        # τ_g and the diagonal of K_g are linear in cos θ and sin θ, with one matrix:
        # G[i, k] = −g_i (Σ_j O_ij m_j B_jk L_k + O_ik m_k c_k − M_i B_ik L_k), O: j ≥ i,
        # B: k < i, M_i = Σ_j O_ij m_j (what `torque` and K_g's diagonal sum).
        mass = self._outward * self.mass_kg
        spread = (mass @ self._before) * self.length_m + mass * self.com_m \
            - (self._outward @ self.mass_kg)[:, None] * self._before * self.length_m
        self._gravity_t = (-self.gravity_m_per_s2[:, None] * spread).T.copy()
        self._upto_t = self._upto.T.copy()
        self._one_link_fingers = bool(np.array_equal(self._upto, np.eye(n)))

    def permuted(self, order: np.ndarray) -> Chain:
        """The same chain with its joints in another order (joint i of it is `order[i]` of
        this one): every per-joint array and joint-by-joint matrix reordered alike."""
        import copy
        out = copy.copy(self)
        for name, value in vars(self).items():
            if isinstance(value, np.ndarray):
                out.__dict__[name] = value[np.ix_(order, order)] if value.ndim == 2 else \
                    value[order]
        out._pivot = np.argsort(order)[out._pivot]        # it holds joint numbers too
        out._upto_t, out._gravity_t = self._upto_t[np.ix_(order, order)], \
            self._gravity_t[np.ix_(order, order)]
        return out

    def _points(self, position_rad: np.ndarray):
        """Axis and centre-of-mass coordinates; rows of a (samples, N) input are samples
        (hence the products from the right)."""
        theta = position_rad @ self._upto.T
        c, s = np.cos(theta), np.sin(theta)
        axis_x, axis_z = (self.length_m * c) @ self._before.T, \
            (self.length_m * s) @ self._before.T
        return axis_x, axis_z, axis_x + self.com_m * c, axis_z + self.com_m * s

    def torque(self, position_rad: np.ndarray) -> np.ndarray:
        """τ_g per joint [N·m] (negative: pulls the finger down); rows of a (samples, N)
        input are samples."""
        return self.gravity(position_rad)[0].reshape(np.shape(position_rad))

    def gravity(self, position_rad: np.ndarray, matrix: np.ndarray | None = None
                ) -> np.ndarray:
        """τ_g and the diagonal of K_g stacked, (2, samples, N) (what the solve needs, in
        four numpy calls), or each scaled per joint with a `scaled_gravity` matrix."""
        q = np.asarray(position_rad, float)
        theta = q if self._one_link_fingers else q @ self._upto_t      # (θ = q there)
        return np.cos(theta - _COS_SIN) @ (self._gravity_t if matrix is None else matrix)

    def scaled_gravity(self, torque_scale: np.ndarray, stiffness_scale: np.ndarray
                       ) -> np.ndarray:
        """`gravity`'s matrix with τ_g and K_g's diagonal multiplied by a factor per joint
        (folded in: the solve's units for free), (2, N, N)."""
        return np.stack([self._gravity_t * torque_scale, self._gravity_t * stiffness_scale])

    def stiffness(self, position_rad: np.ndarray) -> np.ndarray:
        """K_g [N·m/rad], N × N (symmetric; zero between fingers)."""
        _, axis_z, _, com_z = self._points(np.asarray(position_rad, float))
        m = self.mass_kg
        h = (m * com_z) @ self._outward.T - axis_z * (self._outward @ m)
        return np.where(self._same, -(self.gravity_m_per_s2 * h)[self._pivot], 0.0)

    def inverse_dynamics(self, position_rad: np.ndarray, velocity_rad_s: np.ndarray,
                         acceleration_rad_s2: np.ndarray) -> np.ndarray:
        """Joint torques [N·m] that give the chain these accelerations at this state, with
        no gravity (`torque` is gravity's) and no joint friction. Rows of a (samples, N)
        input are samples (a whole trajectory at once)."""
        q, qd, qdd = (np.atleast_2d(np.asarray(x, float)) for x in
                      (position_rad, velocity_rad_s, acceleration_rad_s2))
        theta, omega, alpha = q @ self._upto.T, qd @ self._upto.T, qdd @ self._upto.T
        c, s = np.cos(theta), np.sin(theta)
        # d²/dt² of r·(cos θ, sin θ): r·(−α sin θ − ω² cos θ, α cos θ − ω² sin θ).
        ax_seg = -alpha * s - omega ** 2 * c
        az_seg = alpha * c - omega ** 2 * s
        length, com = self.length_m, self.com_m
        axis_x, axis_z = (length * c) @ self._before.T, (length * s) @ self._before.T
        axis_ax, axis_az = (length * ax_seg) @ self._before.T, (length * az_seg) @ self._before.T
        com_x, com_z = axis_x + com * c, axis_z + com * s
        m = self.mass_kg
        fx, fz = m * (axis_ax + com * ax_seg), m * (axis_az + com * az_seg)
        # Σ_{j≥i} (p_j − P_i) × f_j = Σ_j (p_j × f_j) − P_i × Σ_j f_j, over j outward of i.
        own = com_x * fz - com_z * fx + self.central_inertia_kg_m2 * alpha
        out = self._outward.T
        torque = own @ out - (axis_x * (fz @ out) - axis_z * (fx @ out))
        return torque.reshape(np.shape(position_rad))

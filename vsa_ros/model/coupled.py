"""The hand's cable-coupled joints: forward model, stiffness matrix, inverse solve.

With N joints, 2N cables and the routing matrix R (2N × N, R[c, i] the signed moment arm
of cable c at joint i, `vsa_ros.description.description`):

    δ = R_M φ − R q        τ = Rᵀ T(δ) + τ_g(q)        K = Rᵀ diag(T'(δ)) R + K_g(q)

(the single joint is N = 1 with R = [+r_j, −r_j]ᵀ: DESIGN §3). A cable crosses only the
joints proximal to its own, so R is block lower-triangular by joint depth: the inverse
problem (q₀ and the diagonal of K → 2N motor angles) falls apart from the fingertip
inward. The distal joint's two cables solve its own balance, exactly the single joint's
problem; each more proximal joint then solves the same problem with the known tension
and stiffness the distal cables put on it (Σ R T and Σ R² T'). All fingers of one depth
are solved at once (`vsa_ros.model.solver.newton_arrays`); with N = 1 it is the single
joint's solve.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from vsa_ros.description.description import Description, PLANES
from vsa_ros.model.antagonistic import AntagonisticJoint
from vsa_ros.model.chain import Chain
from vsa_ros.model.errors import InfeasibleRequest, ModelError
from vsa_ros.model.solver import cable_stiffness_range, newton_arrays, solve_balance

__all__ = ['CoupledModel', 'CoupledForces', 'Setpoint', 'JointInfeasible']

#: A lever reading this little below 0 is a slack cable's lever at rest (pot noise; the
#: pots' valid band starts at -0.05 rad): the estimate reads it as 0 [rad].
LEVER_REST_BAND_RAD = 0.05
#: Up to this many balances of one curve are solved one by one (plain floats: 20 µs each)
#: rather than as arrays (whose numpy overhead costs ~0.4 ms a call).
_SCALAR_SOLVES = 4


class JointInfeasible(InfeasibleRequest):
    """A request one joint of the hand cannot meet; `joint` names it.

    The field is ``<joint>.<what>`` (e.g. ``index_pip.stiffness``)."""

    def __init__(self, joint: str, what: str, value: object, reason: str,
                 reachable: tuple[float, float] | None = None) -> None:
        self.joint, self.what = joint, what
        #: For a stiffness outside its band: the band there [N·m/rad].
        self.reachable = reachable
        super().__init__(f'{joint}.{what}', value, reason)


@dataclasses.dataclass(frozen=True)
class CoupledForces:
    """Forward model at one state (arrays over cables, joints; K is N × N).

    Attributes:
        deflection_m, tension_n, tension_slope_n_per_m: per cable δ, T, T'.
        cable_torque_nm: Rᵀ T per joint. gravity_torque_nm: τ_g per joint.
        stiffness_nm_per_rad: K, the full joint stiffness matrix (cables and gravity).
    """

    deflection_m: np.ndarray
    tension_n: np.ndarray
    tension_slope_n_per_m: np.ndarray
    cable_torque_nm: np.ndarray
    gravity_torque_nm: np.ndarray
    stiffness_nm_per_rad: np.ndarray


@dataclasses.dataclass(frozen=True)
class Setpoint:
    """A solved hand request.

    Attributes:
        motor_rad: 2N motor angles at the gearhead output, in cable order [rad].
        deflection_m, tension_n: per cable at q₀.
        position_rad, stiffness_nm_per_rad, external_torque_nm: the request (per joint).
        stiffness_matrix_nm_per_rad: K at the solution (its diagonal is the request).
    """

    motor_rad: np.ndarray
    deflection_m: np.ndarray
    tension_n: np.ndarray
    position_rad: np.ndarray
    stiffness_nm_per_rad: np.ndarray
    external_torque_nm: np.ndarray
    stiffness_matrix_nm_per_rad: np.ndarray

    @property
    def off_diagonal_nm_per_rad(self) -> np.ndarray:
        """K with its diagonal zeroed: the stiffness coupling the routing leaves."""
        k = self.stiffness_matrix_nm_per_rad
        return k - np.diag(np.diag(k))


class CoupledModel:
    """The hand's joints and cables as one model.

    Args:
        description: fingers, links and routing (`load_description`).
        joints: one single-joint model per hand joint (its mechanism curve, radius, limits:
            `vsa_ros.model.build.build_hand`), in `description.joint_names` order.
        gravity_m_per_s2: g for the chain.
    """

    def __init__(self, description: Description, joints: list[AntagonisticJoint],
                 gravity_m_per_s2: float = 9.81) -> None:
        names = description.joint_names
        if len(joints) != len(names):
            raise ModelError('joints', len(joints), f'need one per hand joint ({len(names)})')
        self.description = description
        self.joints = list(joints)
        self.gravity_m_per_s2 = gravity_m_per_s2
        self.joint_names = names
        self.cable_names = description.cable_names
        n = len(names)
        self.routing = np.zeros((2 * n, n))
        finger_of_joint, depth, offset = [], [], 0
        for f, finger in enumerate(description.fingers):
            m = len(finger.joints)
            self.routing[2 * offset:2 * (offset + m), offset:offset + m] = finger.routing
            finger_of_joint += [f] * m
            depth += list(range(m))
            offset += m
        # A joint's own cables wrap its pulley at its model's radius (a calibrated one may
        # differ from the description's); the idlers the other cables cross stay.
        own = np.arange(n)
        self.routing[2 * own, own] = [j.joint_radius_m for j in joints]
        self.routing[2 * own + 1, own] = [-j.joint_radius_m for j in joints]
        self.depth = np.array(depth)
        self.finger_of_joint = np.array(finger_of_joint)
        self.cable_joint = np.repeat(np.arange(n), 2)          # upper, lower per joint
        self.motor_radius_m = np.array([joints[j].motor_radius_m for j in self.cable_joint])
        self.limit_rad = np.array([j.joint_limit_rad for j in joints])
        self.max_deflection_m = np.array([joints[j].max_deflection_m
                                          for j in self.cable_joint])
        links = [j for f in description.fingers for j in f.joints]
        in_plane = [PLANES[f.plane] * gravity_m_per_s2 for f in description.fingers
                    for _ in f.joints]
        self.chain = Chain(self.finger_of_joint, [j.length_m for j in links],
                           [j.mass_kg for j in links], [j.com_m for j in links], in_plane,
                           [j.axis_inertia_kg_m2 for j in links])
        # Cables grouped by curve, so that each curve is evaluated once per call.
        groups: dict[int, list[int]] = {}
        for c, j in enumerate(self.cable_joint):
            groups.setdefault(id(joints[j].curve), []).append(c)
        self._curve_groups = [(joints[self.cable_joint[cs[0]]].curve, np.array(cs))
                              for cs in groups.values()]
        self._cable_group = np.zeros(2 * n, int)
        for g, (_, cables) in enumerate(self._curve_groups):
            self._cable_group[cables] = g
        self._routing_sq = self.routing ** 2
        self._own = np.zeros_like(self.routing, bool)
        self._own[np.arange(2 * n), self.cable_joint] = True
        # The solve's levels, distal first: (joints, their radii, their cables), once.
        self._levels = []
        for level in range(int(self.depth.max()), -1, -1):
            at = np.flatnonzero(self.depth == level)
            self._levels.append((at, np.array([self.joints[j].joint_radius_m for j in at]),
                                 np.concatenate([2 * at, 2 * at + 1])))
        self._groups = {int(at[0]): self._balance_groups(at) for at, _, _ in self._levels}

    @property
    def size(self) -> int:
        return len(self.joint_names)

    # -- forward --------------------------------------------------------------------------
    def deflections(self, motor_rad: np.ndarray, position_rad: np.ndarray) -> np.ndarray:
        """δ = R_M φ − R q [m] per cable."""
        return self.motor_radius_m * np.asarray(motor_rad, float) \
            - self.routing @ np.asarray(position_rad, float)

    def motor_angles(self, deflection_m: np.ndarray, position_rad: np.ndarray) -> np.ndarray:
        """φ for deflections at a joint position (inverse of `deflections`) [rad]."""
        return (np.asarray(deflection_m, float) + self.routing
                @ np.asarray(position_rad, float)) / self.motor_radius_m

    def tensions(self, deflection_m: np.ndarray, *, extrapolate: bool = True
                 ) -> tuple[np.ndarray, np.ndarray]:
        """(T [N], T' [N/m]) per cable: slack below 0; past the lever's travel the cable
        alone stretches (`extrapolate`) or a ModelError names the cable."""
        d = np.asarray(deflection_m, float)
        t, k = np.zeros_like(d), np.zeros_like(d)
        for curve, cables in self._curve_groups:
            try:
                t[cables] = curve.tension(d[cables], extrapolate=extrapolate)
                k[cables] = curve.stiffness(d[cables], extrapolate=extrapolate)
            except ModelError as exc:
                wrong = ~np.isfinite(d[cables]) | (d[cables] > curve.max_deflection_m)
                bad = cables[np.argmax(wrong)]
                raise ModelError(f'{self.cable_names[bad]}.deflection', exc.value,
                                 exc.reason) from exc
        return t, k

    def cable_tensions(self, deflection_m: np.ndarray) -> np.ndarray:
        """T [N] of every cable, fast and unchecked (the simulator's hot path): slack below
        0, past the lever's travel the cable alone stretching with the end slope."""
        d = np.asarray(deflection_m, float)
        if len(self._curve_groups) == 1:
            return self._curve_groups[0][0].tension_unchecked(d)
        out = np.empty_like(d)
        for curve, cables in self._curve_groups:
            out[cables] = curve.tension_unchecked(d[cables])
        return out

    def _values(self, cables: np.ndarray, deflection_m: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        """(T, T') of some cables at deflections within their travel (no checks)."""
        t, k = np.empty(cables.size), np.empty(cables.size)
        group = self._cable_group[cables]
        for g, (curve, _) in enumerate(self._curve_groups):
            mask = group == g
            if mask.any():
                t[mask], k[mask], _ = curve.values_array(deflection_m[mask])
        return t, k

    def lever_angles(self, deflection_m: np.ndarray) -> np.ndarray:
        """Lever angle per cable [rad] (what its potentiometer reads); 0 where slack."""
        d = np.asarray(deflection_m, float)
        out = np.zeros_like(d)
        for curve, cables in self._curve_groups:
            out[cables] = curve.lever_angle(d[cables], extrapolate=True)
        return out

    def deflections_from_levers(self, lever_rad: np.ndarray) -> np.ndarray:
        """δ per cable [m] from its lever angle (cable order).

        Raises:
            ModelError: a lever angle not finite or outside its travel (names the cable).
        """
        angles = np.asarray(lever_rad, float)
        d = np.empty_like(angles)
        for curve, cables in self._curve_groups:
            try:
                d[cables] = curve.deflection_from_lever_angle(angles[cables])
            except ModelError as exc:
                bad = cables[np.argmax(angles[cables] == exc.value)]
                raise ModelError(f'{self.cable_names[bad]}.lever_angle', exc.value,
                                 exc.reason) from exc
        return d

    def forces(self, motor_rad: np.ndarray, position_rad: np.ndarray) -> CoupledForces:
        """Forward model at motor angles and joint positions."""
        q = np.asarray(position_rad, float)
        d = self.deflections(motor_rad, q)
        t, k = self.tensions(d)
        return CoupledForces(d, t, k, self.routing.T @ t, self.chain.torque(q),
                          self.stiffness_matrix(k, q))

    def stiffness_matrix(self, tension_slope_n_per_m: np.ndarray, position_rad: np.ndarray,
                         chain_stiffness: np.ndarray | None = None) -> np.ndarray:
        """K = Rᵀ diag(T') R + K_g [N·m/rad] (K_g of the chain at q unless given)."""
        r = self.routing
        k_g = self.chain.stiffness(position_rad) if chain_stiffness is None else \
            chain_stiffness
        return r.T @ (np.asarray(tension_slope_n_per_m)[:, None] * r) + k_g

    def estimate(self, lever_rad: np.ndarray, position_rad: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The hand as a torque and stiffness sensor: (external torque per joint [N·m],
        K [N·m/rad], the half-width of the band each joint's friction leaves around its
        torque [N·m]) from every lever angle (cable order) and joint angle; a lever up to
        LEVER_REST_BAND_RAD below 0 is at rest (0).

        Raises:
            ModelError: a lever angle not finite or outside its travel (names the cable).
        """
        q = np.asarray(position_rad, float)
        levers = np.asarray(lever_rad, float).copy()
        levers[(levers < 0.0) & (levers >= -LEVER_REST_BAND_RAD)] = 0.0
        t, k = self.tensions(self.deflections_from_levers(levers), extrapolate=False)
        band = np.array([j.friction.band_nm(j.joint_radius_m, t[2 * i], t[2 * i + 1])
                         for i, j in enumerate(self.joints)])
        return -(self.routing.T @ t + self.chain.torque(q)), self.stiffness_matrix(k, q), band

    # -- inverse --------------------------------------------------------------------------
    def solve(self, position_rad, stiffness_nm_per_rad, external_torque_nm=0.0
              ) -> Setpoint:
        """Motor angles holding every joint at q₀ with the requested diagonal stiffness.

        Args:
            position_rad, stiffness_nm_per_rad: per joint (N each).
            external_torque_nm: known torque on each joint (N, or a scalar) [N·m].

        Raises:
            JointInfeasible: the first joint (distal first) whose request cannot be met, its
                field and value and why (with the range it could have).
            ModelError: inputs of the wrong size; a solve that did not converge.
        """
        n = self.size
        q = self._vector(position_rad, 'position')
        k = self._vector(stiffness_nm_per_rad, 'stiffness')
        tau = self._vector(np.broadcast_to(np.asarray(external_torque_nm, float), (n,)),
                           'external_torque')
        self._check(q, k)
        gravity = self.chain.torque(q)
        k_chain = self.chain.stiffness(q)
        k_gravity = np.diag(k_chain)
        deflection = np.zeros(2 * n)
        tension = np.zeros(2 * n)
        slope = np.zeros(2 * n)
        solved = np.zeros(2 * n, bool)
        for joints, radius, cables in self._levels:
            # What the already solved (distal) cables put on these joints.
            load = self.routing[:, joints].T @ np.where(solved, tension, 0.0)
            extra = self._routing_sq[:, joints].T @ np.where(solved, slope, 0.0)
            d = -(gravity[joints] + tau[joints] + load) / radius
            s = (k[joints] - k_gravity[joints] - extra) / radius ** 2
            d_u, d_l = self._solve_level(joints, d, s, q, k, extra, k_gravity)
            deflection[cables] = np.concatenate([d_u, d_l])
            solved[cables] = True
            tension[cables], slope[cables] = self._values(cables, deflection[cables])
        return Setpoint(self.motor_angles(deflection, q), deflection, tension, q, k, tau,
                            self.stiffness_matrix(slope, q, k_chain))

    def solve_samples(self, position_rad: np.ndarray, stiffness_nm_per_rad: np.ndarray,
                      external_torque_nm: np.ndarray | float = 0.0) -> np.ndarray:
        """`solve` for many requests at once (a trajectory's samples): (samples, N) each in,
        (samples, 2N) motor angles out [rad], a row of NaN where that sample has no answer
        (`solve` of that row says why). One vectorised Newton per depth level and curve
        over every sample; the few entries it leaves go through the scalar balance.

        Raises:
            ModelError: inputs of the wrong shape.
        """
        q = np.asarray(position_rad, float)
        k = np.asarray(stiffness_nm_per_rad, float)
        n = self.size
        if q.ndim != 2 or q.shape[1] != n or k.shape != q.shape:
            raise ModelError('position', q.shape, f'need (samples, {n}) positions and '
                             'stiffnesses')
        tau = np.broadcast_to(np.asarray(external_torque_nm, float), q.shape)
        bad = ~np.isfinite(q) | (np.abs(q) > self.limit_rad) | ~np.isfinite(k) | (k <= 0.0)
        failed = bad.any(axis=1)
        q_ok = np.where(bad, 0.0, q)
        gravity = self.chain.torque(q_ok)
        k_gravity = self.chain.stiffness_diagonal(q_ok)
        deflection = np.zeros((q.shape[0], 2 * n))
        tension = np.zeros_like(deflection)
        slope = np.zeros_like(deflection)
        for joints, r, cables in self._levels:
            # What the already solved (distal) cables put on these joints (0 where unsolved).
            load = tension @ self.routing[:, joints]
            extra = slope @ self._routing_sq[:, joints]
            d = -(gravity[:, joints] + tau[:, joints] + load) / r
            s = (k[:, joints] - k_gravity[:, joints] - extra) / r ** 2
            d_u, d_l, ok = self._balance_samples(joints, d, s)
            failed |= ~ok.all(axis=1)
            deflection[:, cables] = np.concatenate([d_u, d_l], axis=1)
            tension[:, cables], slope[:, cables] = self._values_samples(
                cables, deflection[:, cables])
        motors = (deflection + q_ok @ self.routing.T) / self.motor_radius_m
        motors[failed] = np.nan
        return motors

    def _balance_samples(self, joints: np.ndarray, d: np.ndarray, s: np.ndarray
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(δ_u, δ_l, solved) for the balances (D, S) of `joints` at every sample, joints
        sharing a curve and a travel at once; a safe 0 where there is no answer."""
        d_u, d_l = np.zeros_like(d), np.zeros_like(d)
        ok = np.ones(d.shape, bool)
        for model, idx in self._groups[int(joints[0])]:
            u, lo, done = newton_arrays(model, d[:, idx], s[:, idx])
            for row, col in zip(*np.nonzero(~done), strict=True):
                one = solve_balance(model, float(d[row, idx[col]]), float(s[row, idx[col]])) \
                    if np.isfinite(d[row, idx[col]]) and np.isfinite(s[row, idx[col]]) else None
                if one is None:
                    u[row, col] = lo[row, col] = 0.0
                    ok[row, idx[col]] = False
                else:
                    u[row, col], lo[row, col] = one
            d_u[:, idx], d_l[:, idx] = u, lo
        return d_u, d_l, ok

    def _balance_groups(self, joints: np.ndarray):
        """(a model, positions in `joints`) of the joints sharing a mechanism curve and a
        travel: the balance needs only those, so any member's model serves for all."""
        groups: dict[tuple[int, float], list[int]] = {}
        for i, j in enumerate(joints):
            model = self.joints[j]
            groups.setdefault((id(model.curve), model.max_deflection_m), []).append(i)
        return [(self.joints[joints[members[0]]], np.array(members))
                for members in groups.values()]

    def _values_samples(self, cables: np.ndarray, deflection_m: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray]:
        """(T, T') of some cables at (samples, cables) deflections within their travel."""
        t, k = np.empty_like(deflection_m), np.empty_like(deflection_m)
        group = self._cable_group[cables]
        for g, (curve, _) in enumerate(self._curve_groups):
            cols = np.flatnonzero(group == g)
            if cols.size:
                values = curve.values_array(deflection_m[:, cols].ravel())
                t[:, cols] = values[0].reshape(-1, cols.size)
                k[:, cols] = values[1].reshape(-1, cols.size)
        return t, k

    def _solve_level(self, joints: np.ndarray, d: np.ndarray, s: np.ndarray, q, k, extra,
                     k_gravity) -> tuple[np.ndarray, np.ndarray]:
        """Each joint's own two cables for its balance (D, S), joints sharing a mechanism
        curve at once; the few the vectorised Newton leaves go through the scalar solve."""
        d_u, d_l = np.zeros(joints.size), np.zeros(joints.size)
        for model, idx in self._groups[int(joints[0])]:
            if idx.size <= _SCALAR_SOLVES:      # a few: the scalar solve is faster
                u, lo = np.zeros(idx.size), np.zeros(idx.size)
                done = np.zeros(idx.size, bool)
            else:
                u, lo, done = newton_arrays(model, d[idx], s[idx])
            for m in np.flatnonzero(~done):
                i = idx[m]
                one = solve_balance(self.joints[joints[i]], float(d[i]), float(s[i]))
                if one is None:
                    raise self._why(int(joints[i]), float(d[i]), q, k, float(extra[i]),
                                    k_gravity)
                u[m], lo[m] = one
            d_u[idx], d_l[idx] = u, lo
        return d_u, d_l

    def _why(self, joint: int, d: float, q, k, extra: float, k_gravity) -> ModelError:
        name, model = self.joint_names[joint], self.joints[joint]
        t_max = float(model.curve.tension(model.max_deflection_m))
        if abs(d) > t_max:
            return JointInfeasible(name, 'position', float(q[joint]),
                                  f'holding it needs {abs(d):.4g} N of cable tension (the '
                                  f'chain, the load and the distal cables), more than the '
                                  f'{t_max:.4g} N at the lever-angle limit')
        low, high = cable_stiffness_range(model, d)
        low, high = low + extra + k_gravity[joint], high + extra + k_gravity[joint]
        if not low <= k[joint] <= high:
            distal = f' ({extra:.4g} of it from the distal cables crossing it)' \
                if extra > 0 else ''
            return JointInfeasible(name, 'stiffness', float(k[joint]),
                                  f'outside the reachable {low:.4g} ... {high:.4g} N*m/rad '
                                  f'at position {q[joint]:.4g} rad{distal}', (low, high))
        return ModelError(f'{name}.stiffness', float(k[joint]),
                          'the lever-curve solve did not converge')

    def _vector(self, values, what: str) -> np.ndarray:
        v = np.asarray(values, float)
        if v.shape != (self.size,):
            raise ModelError(what, v.shape, f'need {self.size} values, one per joint '
                             f'{self.joint_names}')
        return v

    def _check(self, q: np.ndarray, k: np.ndarray) -> None:
        bad = ~np.isfinite(q) | (np.abs(q) > self.limit_rad) | ~np.isfinite(k) | (k <= 0.0)
        if not bad.any():
            return
        i = int(np.flatnonzero(bad)[0])
        name = self.joint_names[i]
        if not math.isfinite(q[i]):
            raise JointInfeasible(name, 'position', float(q[i]), 'not a finite number')
        if abs(q[i]) > self.limit_rad[i]:
            raise JointInfeasible(name, 'position', float(q[i]), f'beyond the joint range '
                                 f'+-{self.limit_rad[i]:.4g} rad')
        if not math.isfinite(k[i]):
            raise JointInfeasible(name, 'stiffness', float(k[i]), 'not a finite number')
        raise JointInfeasible(name, 'stiffness', float(k[i]), 'must be > 0 N*m/rad')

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
and every sample of a request are solved at once (`vsa_ros.model.solver.balance`): one
code path for a setpoint (one sample), a trajectory (many) and the single joint (N = 1).
A request outside a joint's band is refused naming it and the band; `solve_within_reach`
instead clamps it strictly inside, as the commander does with setpoints.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from vsa_ros.description.description import Description
from vsa_ros.model.antagonistic import AntagonisticJoint
from vsa_ros.model.chain import Chain
from vsa_ros.model.errors import InfeasibleRequest, ModelError
from vsa_ros.model.solver import balance, band

__all__ = ['CoupledModel', 'CoupledForces', 'Setpoint', 'JointInfeasible', 'Clamp',
           'CLAMP_MARGIN']

#: A lever reading this little below 0 is a slack cable's lever at rest (pot noise; the
#: pots' valid band starts at -0.05 rad): the estimate reads it as 0 [rad].
LEVER_REST_BAND_RAD = 0.05
#: How far inside its band a clamped stiffness lands, relative to the edge it passed (a
#: setpoint, or a held column along a trajectory): a torque of rounding size does not
#: push it out.
CLAMP_MARGIN = 1e-7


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


@dataclasses.dataclass
class Setpoint:
    """A solved hand request.

    Attributes:
        motor_rad: 2N motor angles at the gearhead output, in cable order [rad].
        deflection_m, tension_n: per cable at q₀.
        position_rad, stiffness_nm_per_rad, external_torque_nm: the request (per joint).
        tension_slope_n_per_m: per cable T' at q₀.
        stiffness_matrix_nm_per_rad: K at the solution (its diagonal is the request),
            computed when first asked for.
    """

    motor_rad: np.ndarray
    deflection_m: np.ndarray
    tension_n: np.ndarray
    position_rad: np.ndarray
    stiffness_nm_per_rad: np.ndarray
    external_torque_nm: np.ndarray
    tension_slope_n_per_m: np.ndarray
    model: CoupledModel = dataclasses.field(repr=False, compare=False)

    @functools.cached_property
    def stiffness_matrix_nm_per_rad(self) -> np.ndarray:
        return self.model.stiffness_matrix(self.tension_slope_n_per_m, self.position_rad)

    @property
    def off_diagonal_nm_per_rad(self) -> np.ndarray:
        """K with its diagonal zeroed: the stiffness coupling the routing leaves."""
        k = self.stiffness_matrix_nm_per_rad
        return k - np.diag(np.diag(k))


@dataclasses.dataclass(frozen=True)
class Clamp:
    """A stiffness request moved into its joint's band (`solve_within_reach`)."""

    joint: str
    requested_nm_per_rad: float
    clamped_nm_per_rad: float
    reason: str


@dataclasses.dataclass(frozen=True)
class _Level:
    """Joints of one depth, in the solve's own order (`CoupledModel._solve_order`): their
    slice, r² of their radii, the routing's columns of them in the balance's units (times
    −1/r for D, squared and times 1/r² for S; None for the first level, which no solved
    cable crosses) and, per mechanism curve and travel among them, (curve, travel [m],
    their slice within the level, their upper and lower cables' slices)."""

    joints: slice
    radius_sq: np.ndarray
    routing_d: np.ndarray | None
    routing_s: np.ndarray | None
    groups: list


class CoupledModel:
    """The hand's joints and cables as one model.

    Args:
        description: fingers, links and routing (`load_description`).
        joints: one single-joint model per joint (its mechanism curve, radius, limits, its
            link's weight in its plane: `vsa_ros.model.build`), in
            `description.joint_names` order.
    """

    def __init__(self, description: Description, joints: list[AntagonisticJoint]) -> None:
        names = description.joint_names
        if len(joints) != len(names):
            raise ModelError('joints', len(joints), f'need one per hand joint ({len(names)})')
        self.description = description
        self.joints = list(joints)
        self.joint_names = names
        self.cable_names = description.cable_names
        n = self._size = len(names)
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
        self._limits = self.limit_rad.tolist()
        self.max_deflection_m = np.array([joints[j].max_deflection_m
                                          for j in self.cable_joint])
        links = [j for f in description.fingers for j in f.joints]
        in_plane = [j.link.gravity_m_per_s2 for j in joints]
        self.chain = Chain(self.finger_of_joint, [j.length_m for j in links],
                           [j.mass_kg for j in links], [j.com_m for j in links], in_plane,
                           [j.axis_inertia_kg_m2 for j in links])
        # Cables grouped by curve, so that each curve is evaluated once per call.
        groups: dict[int, list[int]] = {}
        for c, j in enumerate(self.cable_joint):
            groups.setdefault(id(joints[j].curve), []).append(c)
        self._curve_groups = [(joints[self.cable_joint[cs[0]]].curve, np.array(cs))
                              for cs in groups.values()]
        self._solve_order()
        self._no_torque = np.zeros(n)
        self._no_torque.flags.writeable = False

    def _solve_order(self) -> None:
        """The solve's own order of the joints: by depth (distal first), then mechanism
        curve and travel, so that every level and every group of balances is a slice. Its
        cables: every joint's upper one, then every lower one, in that order."""
        n = self.size
        keys = [(-int(self.depth[j]), id(m.curve), m.max_deflection_m)
                for j, m in enumerate(self.joints)]
        order = sorted(range(n), key=lambda j: keys[j])
        cables = np.array([2 * j for j in order] + [2 * j + 1 for j in order])
        self._order = np.array(order)
        self._in_order = bool(np.array_equal(cables, np.arange(2 * n)))
        self._cable_order = np.argsort(cables)            # internal -> cable order
        routing = self.routing[cables][:, order]
        self._routing_t = routing.T.copy()
        self._inverse_motor_radius = 1.0 / self.motor_radius_m[cables]
        self._chain = self.chain.permuted(self._order)
        # The balances' units (D = −τ/r [N], S = k/r² [N/m]) folded into what feeds them.
        radius = np.array([self.joints[j].joint_radius_m for j in order])
        self._minus_inverse_radius, self._inverse_radius_sq = -1.0 / radius, radius ** -2.0
        self._gravity_matrix = self._chain.scaled_gravity(-1.0 / radius, radius ** -2.0)
        self._levels = []
        start = 0
        while start < n:
            stop = start
            while stop < n and keys[order[stop]][0] == keys[order[start]][0]:
                stop += 1
            at = slice(start, stop)
            groups, first = [], start
            for i in range(start, stop + 1):
                if i == stop or keys[order[i]] != keys[order[first]]:
                    model = self.joints[order[first]]
                    whole = first == start and i == stop      # (no slicing then)
                    groups.append((model.curve, model.max_deflection_m,
                                   None if whole else slice(first - start, i - start),
                                   slice(first, i), slice(n + first, n + i)))
                    first = i
            r = radius[at]
            first_level = start == 0
            self._levels.append(_Level(at, r ** 2, None if first_level else
                                       routing[:, at] * (-1.0 / r), None if first_level
                                       else routing[:, at] ** 2 / r ** 2, groups))
            start = stop

    @property
    def size(self) -> int:
        return self._size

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
    def solve(self, position_rad, stiffness_nm_per_rad, external_torque_nm=0.0) -> Setpoint:
        """Motor angles holding every joint at q₀ with the requested diagonal stiffness.

        Args:
            position_rad, stiffness_nm_per_rad: per joint (N each).
            external_torque_nm: known torque on each joint (N, or a scalar) [N·m].

        Raises:
            JointInfeasible: the first joint (distal first) whose request cannot be met, its
                field and value and why (with the band it could have).
            ModelError: inputs of the wrong size.
        """
        q, k = self._requests(position_rad, stiffness_nm_per_rad)
        loaded = not (isinstance(external_torque_nm, (int, float)) and external_torque_nm == 0)
        tau = self._vector(np.broadcast_to(np.asarray(external_torque_nm, float),
                                           (self.size,)), 'external_torque') if loaded else None
        cables, failure = self._solve(q, k, tau)
        if failure is not None:
            raise self._why(*failure, q[0], k[0])
        return Setpoint(cables[3, 0], cables[0, 0], cables[1, 0], q[0], k[0],
                        tau[0] if loaded else self._no_torque, cables[2, 0], self)

    def solve_samples(self, position_rad: np.ndarray, stiffness_nm_per_rad: np.ndarray,
                      external_torque_nm: np.ndarray | float = 0.0) -> np.ndarray:
        """`solve` for many requests at once (a trajectory's samples): (samples, N) each in,
        (samples, 2N) motor angles out [rad], a row of NaN where that sample has no answer
        (`solve` of that row says why).

        Raises:
            ModelError: inputs of the wrong shape.
        """
        q = np.asarray(position_rad, float)
        k = np.asarray(stiffness_nm_per_rad, float)
        if q.ndim != 2 or q.shape[1] != self.size or k.shape != q.shape:
            raise ModelError('position', q.shape, f'need (samples, {self.size}) positions and '
                             'stiffnesses')
        tau = np.broadcast_to(np.asarray(external_torque_nm, float), q.shape)
        bad = ~(np.abs(q) <= self.limit_rad) | ~((k > 0.0) & (k < math.inf))
        valid = ~bad.any(axis=1)
        cables, ok = self._solve(np.where(bad, 0.0, q), np.where(bad, 1.0, k), tau, rows=True)
        motors = cables[3]
        motors[~(valid & ok)] = np.nan
        return motors

    def solve_within_reach(self, position_rad, stiffness_nm_per_rad, external_torque_nm=0.0,
                           clampable=None) -> tuple[Setpoint, list[Clamp]]:
        """`solve`, a stiffness outside its joint's band clamped strictly inside it
        (CLAMP_MARGIN from the edge) instead of refused, joint by joint as the solve meets
        them (a distal joint's stiffness moves the band of the joints it crosses).

        Args:
            clampable: per joint, whether its stiffness may be clamped (None: all).

        Raises:
            JointInfeasible: a request no stiffness clamp makes feasible (a position, a
                torque), or a stiffness that may not be clamped.
        """
        try:                                  # (most requests: one solve, no copies)
            return self.solve(position_rad, stiffness_nm_per_rad, external_torque_nm), []
        except JointInfeasible as exc:
            failure = exc
        k = self._vector(stiffness_nm_per_rad, 'stiffness')[0].copy()
        clamps: list[Clamp] = []
        for _ in range(2 * self.size + 1):
            j = self.joint_names.index(failure.joint)
            if failure.what != 'stiffness' or failure.reachable is None or \
                    (clampable is not None and not clampable[j]):
                raise failure
            low, high = failure.reachable
            clamped = min(max(k[j], low * (1 + CLAMP_MARGIN)), high * (1 - CLAMP_MARGIN))
            clamps.append(Clamp(failure.joint, float(k[j]), clamped, failure.reason))
            k[j] = clamped
            try:
                return self.solve(position_rad, k, external_torque_nm), clamps
            except JointInfeasible as exc:
                failure = exc
        return self.solve(position_rad, k, external_torque_nm), clamps

    def _solve(self, q: np.ndarray, k: np.ndarray, tau: np.ndarray, *, rows: bool = False):
        """The one solve: (samples, N) requests (finite, in range) -> deflections, tensions,
        slopes and motor angles per cable stacked (4, samples, 2N), and the first failure
        of the first sample, distal first: (joint, D, stiffness of the distal cables, of
        the chain), or None (`rows`: instead, per sample whether it solved)."""
        if not self._in_order:
            q, k = q[:, self._order], k[:, self._order]
            tau = None if tau is None else tau[:, self._order]
        # In the balances' units: D's parts times −1/r, S's times 1/r² (r: the joint's).
        gravity, k_gravity = self._chain.gravity(q, self._gravity_matrix)
        k = k * self._inverse_radius_sq
        if tau is not None:
            gravity = gravity + tau * self._minus_inverse_radius
        n, samples = self.size, q.shape[0]
        cables = np.zeros((4, samples, 2 * n))       # deflection, tension, slope, motor
        ok, failure = True, None
        for level in self._levels:
            at = level.joints
            # (d is gravity's own view: the levels' joints are apart, nothing reads it again)
            d, s = gravity[:, at], k[:, at] - k_gravity[:, at]
            if level.routing_d is not None:   # what the solved (distal) cables put on them
                d += cables[1] @ level.routing_d
                extra = cables[2] @ level.routing_s
                s -= extra
            for curve, limit, within, upper, lower in level.groups:
                solved = balance(curve, limit, d[:, within] if within else d,
                                 s[:, within] if within else s, cables, upper, lower)
                if solved is None:
                    continue
                ok = ok & solved.all(axis=1)
                if failure is None and not solved[0].all():
                    m = int(np.argmin(solved[0])) + (within.start if within else 0)
                    r2 = level.radius_sq[m]
                    failure = (int(self._order[at.start + m]), float(d[0, m]),
                               float(0.0 if level.routing_d is None else extra[0, m] * r2),
                               float(k_gravity[0, at.start + m] * r2))
        np.multiply(cables[0] + q @ self._routing_t, self._inverse_motor_radius, out=cables[3])
        if not self._in_order:
            cables = cables[:, :, self._cable_order]
        return cables, np.broadcast_to(ok, samples) if rows else failure

    def _why(self, joint: int, d: float, extra: float, k_gravity: float, q, k) -> ModelError:
        """Why a joint's balance has no answer: its torque, or its band."""
        name, model = self.joint_names[joint], self.joints[joint]
        span = band(model.curve, model.max_deflection_m, d)
        if span is None:
            t_max = float(model.curve.tension(model.max_deflection_m))
            return JointInfeasible(name, 'position', float(q[joint]),
                                   f'holding it needs {abs(d):.4g} N of cable tension (the '
                                   f'chain, the load and the distal cables), more than the '
                                   f'{t_max:.4g} N at the lever-angle limit')
        r2 = model.joint_radius_m ** 2
        low, high = (r2 * edge + extra + k_gravity for edge in span)
        low = max(low, 0.0)                    # (a stiffness is > 0: the band starts there)
        distal = f' ({extra:.4g} of it from the distal cables crossing it)' \
            if extra > 0 else ''
        return JointInfeasible(name, 'stiffness', float(k[joint]),
                               f'outside the reachable {low:.4g} ... {high:.4g} N*m/rad '
                               f'at position {q[joint]:.4g} rad{distal}', (low, high))

    def linear_range(self, setpoint: Setpoint) -> tuple[np.ndarray, np.ndarray]:
        """Per joint, the angles [rad] between which its own two cables stay taut and
        within the lever limit, the others held: there it is the antagonistic spring it
        was set to (thesis Eq. 4: |x − x_0| ≤ (x_R − x_L)/2 for the ideal model)."""
        d = setpoint.deflection_m
        d_u, d_l = d[0::2], d[1::2]
        r = self.routing[2 * np.arange(self.size), np.arange(self.size)]
        limit = self.max_deflection_m[0::2]
        return setpoint.position_rad - np.minimum(d_l, limit - d_u) / r, \
            setpoint.position_rad + np.minimum(d_u, limit - d_l) / r

    def stiffness_band(self, position_rad, stiffness_nm_per_rad, joint: str,
                       external_torque_nm=0.0) -> tuple[float, float]:
        """The band [N·m/rad] of one joint's stiffness with the others as requested.

        Raises:
            JointInfeasible: the others' requests or the position cannot be met.
        """
        k = self._vector(stiffness_nm_per_rad, 'stiffness')[0].copy()
        j = self.joint_names.index(joint)
        k[j] = 1e12                    # above any band: the solve says where it is (distal
        try:                           # first: the joints beyond it as asked)
            self.solve(position_rad, k, external_torque_nm)
        except JointInfeasible as exc:
            if exc.joint == joint and exc.reachable is not None:
                return exc.reachable
            raise
        raise ModelError(f'{joint}.stiffness', k[j], 'no band: every stiffness is reachable')

    def _vector(self, values, what: str) -> np.ndarray:
        """One value per joint, as a (1, N) row (one sample of `_solve`)."""
        v = np.asarray(values, float)
        if v.shape != (self.size,):
            raise ModelError(what, v.shape, f'need {self.size} values, one per joint '
                             f'{self.joint_names}')
        return v.reshape(1, -1)

    def _requests(self, position_rad, stiffness_nm_per_rad) -> tuple[np.ndarray, np.ndarray]:
        """One request's positions and stiffnesses as (1, N) rows, checked: a position
        beyond its range or a stiffness not > 0 is refused naming the joint."""
        try:
            both = np.asarray((position_rad, stiffness_nm_per_rad), float)
        except ValueError:                     # (of different lengths)
            both = np.zeros(0)
        if both.shape != (2, self.size):
            wrong, value = ('position', position_rad) \
                if np.shape(position_rad) != (self.size,) else ('stiffness', stiffness_nm_per_rad)
            raise ModelError(wrong, np.shape(value), f'need {self.size} values, one per joint '
                             f'{self.joint_names}')
        q, k = both.tolist()
        bad = [i for i, (a, b, limit) in enumerate(zip(q, k, self._limits, strict=True))
               if not (abs(a) <= limit and 0.0 < b < math.inf)]
        if not bad:
            return both[0:1], both[1:2]
        i = bad[0]
        name = self.joint_names[i]
        if not math.isfinite(q[i]):
            raise JointInfeasible(name, 'position', float(q[i]), 'not a finite number')
        if abs(q[i]) > self.limit_rad[i]:
            raise JointInfeasible(name, 'position', float(q[i]), f'beyond the joint range '
                                  f'+-{self.limit_rad[i]:.4g} rad')
        if not math.isfinite(k[i]):
            raise JointInfeasible(name, 'stiffness', float(k[i]), 'not a finite number')
        raise JointInfeasible(name, 'stiffness', float(k[i]), 'must be > 0 N*m/rad')

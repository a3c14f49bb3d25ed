"""The MuJoCo plant, for any description: MuJoCo for the links, cables and contacts; the
lever curves and the shared motor model (`sim.motors`) as the analytic joint has them.

Each step: the motors move toward their targets with the EPOS4-like profile (or follow a
streamed CSP demand), MuJoCo computes every cable's length L at the current pose, the
cable deflection is δ = R_M φ + (L − L₀) (L₀ at q = 0, R = −∂L/∂q), the mechanism curve
gives its tension T(δ) (slack below 0, the cable alone past the lever's travel), which is
applied as the tendon's force, and MuJoCo advances the links, the object and the
contacts. Lever angles (what the potentiometers read) follow from δ.
"""

from __future__ import annotations

from collections.abc import Generator

import numpy as np

from vsa_ros.description.mjcf import description_mjcf, OBJECT_BODY
from vsa_ros.model.coupled import CoupledModel
from vsa_ros.sim.motors import MotorParams, Motors
from vsa_ros.sim.plant_interface import Readout

__all__ = ['MujocoPlant', 'moment_arms']


def moment_arms(model, data) -> np.ndarray:
    """∂L/∂q of every tendon (ntendon × nv), dense, at the pose of the last forward."""
    import mujoco
    if data.ten_J.size == model.ntendon * model.nv:
        return np.array(data.ten_J).reshape(model.ntendon, model.nv)
    dense = np.zeros((model.ntendon, model.nv))
    mujoco.mju_sparse2dense(dense, data.ten_J, model.ten_J_rownnz, model.ten_J_rowadr,
                            model.ten_J_colind)
    return dense


class MujocoPlant:
    """The hand in MuJoCo, driven by motor targets.

    Args:
        hand: the coupled model (its description generates the MJCF; its curves give T).
        motors: EPOS4 profile and encoders (as the single joint's sim).
        with_object: put the object on its stand.
        substeps: MuJoCo steps per `step` (the description's timestep each).
    """

    def __init__(self, hand: CoupledModel, motors: MotorParams = MotorParams(), *,
                 with_object: bool = True, substeps: int = 1) -> None:
        import mujoco
        self._mujoco = mujoco
        self.hand = self.truth = hand
        self.substeps = int(substeps)
        self.model = mujoco.MjModel.from_xml_string(description_mjcf(hand.description,
                                                              with_object=with_object))
        self.data = mujoco.MjData(self.model)
        m = self.model
        n = hand.size
        self.joint_qpos = np.array([m.joint(name).qposadr[0] for name in hand.joint_names])
        self.joint_dof = np.array([m.joint(name).dofadr[0] for name in hand.joint_names])
        self.tendon = np.array([m.tendon(name).id for name in hand.cable_names])
        self.actuator = np.array([m.actuator(name).id for name in hand.cable_names])
        mujoco.mj_forward(m, self.data)
        self.rest_length_m = np.array(self.data.ten_length[self.tendon])    # at q = 0
        self.dt = m.opt.timestep * self.substeps
        self.motors = Motors(2 * n, motors)
        self._tension = np.zeros(2 * n)
        self._deflection = np.zeros(2 * n)
        self._object = m.body(OBJECT_BODY).id if with_object and hand.description.sim.object \
            else -1
        self._finger_geoms = self._geoms_by_finger()
        self._loads: tuple = (None, None)
        # Views into MjData (kept: building them costs more than the arithmetic); the
        # tendons and actuators are in cable order, so no fancy indexing on the hot path.
        ten_length, ctrl = self.data.ten_length, self.data.ctrl
        in_order = np.arange(2 * n)
        self._lengths = (lambda: ten_length) if np.array_equal(self.tendon, in_order) and \
            m.ntendon == 2 * n else (lambda: ten_length[self.tendon])
        if np.array_equal(self.actuator, in_order) and m.nu == 2 * n:
            self._set_ctrl = lambda values: ctrl.__setitem__(slice(None), values)
        else:
            self._set_ctrl = lambda values: ctrl.__setitem__(self.actuator, values)

    def _geoms_by_finger(self) -> list[set[int]]:
        m = self.model
        out = []
        roots = m.body_rootid[m.geom_bodyid]            # each geom's body under the world
        for finger in self.hand.description.fingers:
            base = m.body(f'{finger.name}_base').id
            out.append(set(np.flatnonzero(roots == base).tolist()))
        return out

    # -- state --------------------------------------------------------------------------
    def set_state(self, position_rad: np.ndarray, motor_rad: np.ndarray) -> None:
        """Place the joints and motors (at rest) and recompute the pose."""
        self.data.qpos[self.joint_qpos] = position_rad
        self.data.qvel[:] = 0.0
        self.motors.place(motor_rad)
        self._mujoco.mj_forward(self.model, self.data)

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    def step(self, target_rad: np.ndarray, *, target_velocity_rad_s: np.ndarray | None = None,
             command_age_s: float = 0.0, joint_torque_nm: np.ndarray | None = None,
             object_force_n: np.ndarray | None = None) -> None:
        """Advance by `dt`: motors toward `target_rad` (or streamed demands), cable forces,
        MuJoCo.

        Args:
            target_rad: motor targets per cable [rad at the output].
            target_velocity_rad_s: with a streamed (CSP) command, its motor velocities.
            command_age_s: age of that command at the start of the step.
            joint_torque_nm: external torque on each joint [N·m] (+ toward +q).
            object_force_n: external force on the object's centre (world x, y, z) [N].
        """
        self.motors.step(np.asarray(target_rad, float), self.dt,
                         target_velocity_rad_s=target_velocity_rad_s,
                         command_age_s=command_age_s)
        phi = self.motors.position_rad
        self._apply_loads(joint_torque_nm, object_force_n)
        mj, model, data = self._mujoco, self.model, self.data
        offset = self.hand.motor_radius_m * phi - self.rest_length_m
        for _ in range(self.substeps):
            mj.mj_step1(model, data)           # lengths at the current pose
            self._deflection = offset + self._lengths()
            self._tension = self.hand.cable_tensions(self._deflection)
            self._set_ctrl(self._tension)
            mj.mj_step2(model, data)

    def _apply_loads(self, joint_torque_nm, object_force_n) -> None:
        """External loads, written only when they change (MjData keeps them)."""
        loads = (None if joint_torque_nm is None else tuple(joint_torque_nm),
                 None if object_force_n is None else tuple(object_force_n))
        if loads == self._loads:
            return
        self._loads = loads
        data = self.data
        data.qfrc_applied[:] = 0.0
        if loads[0] is not None:
            data.qfrc_applied[self.joint_dof] = loads[0]
        data.xfrc_applied[:] = 0.0
        if loads[1] is not None and self._object >= 0:
            data.xfrc_applied[self._object, :3] = loads[1]

    # -- readout ------------------------------------------------------------------------
    def readout(self) -> Readout:
        data = self.data
        deflection = self.hand.motor_radius_m * self.motors.position_rad \
            + (data.ten_length[self.tendon] - self.rest_length_m)
        tension = self.hand.tensions(deflection)[0]
        obj = np.array(data.xpos[self._object]) if self._object >= 0 else np.zeros(0)
        return Readout(
            float(data.time), np.array(data.qpos[self.joint_qpos]),
            np.array(data.qvel[self.joint_dof]), self.motors.position_rad.copy(),
            self.motors.velocity_rad_s.copy(), deflection, tension,
            self.hand.lever_angles(deflection), obj, self.contact_forces())

    def contact_forces(self) -> np.ndarray:
        """Normal force [N] each finger presses on the object with (0 without one)."""
        out = np.zeros(len(self._finger_geoms))
        if self._object < 0:
            return out
        m, data, mj = self.model, self.data, self._mujoco
        force = np.zeros(6)
        for i in range(data.ncon):
            contact = data.contact[i]
            bodies = (m.geom_bodyid[contact.geom1], m.geom_bodyid[contact.geom2])
            if self._object not in bodies:
                continue
            other = contact.geom2 if bodies[0] == self._object else contact.geom1
            for f, geoms in enumerate(self._finger_geoms):
                if other in geoms:
                    mj.mj_contactForce(m, data, i, force)
                    out[f] += abs(force[0])
        return out

    def restoring_stiffness(self, displacement_rad: float = 1e-3) -> np.ndarray:
        """K [N·m/rad] from MuJoCo's own forces: each joint displaced by ±`displacement_rad`
        with the motors held, K[:, i] = −Δτ / (2·displacement), τ the generalized force of
        the cables (MuJoCo's tendon lengths and moment arms, the lever curves) and gravity.
        Static, on a copy of the state: a few milliseconds, the sim does not pause."""
        mj, model = self._mujoco, self.model
        data = mj.MjData(model)
        n = self.hand.size
        stiffness = np.zeros((n, n))

        def torque(q: np.ndarray) -> np.ndarray:
            data.qpos[:] = self.data.qpos
            data.qpos[self.joint_qpos] = q
            data.qvel[:] = 0.0
            mj.mj_forward(model, data)
            deflection = self.hand.motor_radius_m * self.motors.position_rad \
                + (data.ten_length[self.tendon] - self.rest_length_m)
            data.ctrl[self.actuator] = self.hand.cable_tensions(deflection)
            mj.mj_forward(model, data)
            return (data.qfrc_actuator - data.qfrc_bias)[self.joint_dof]

        q0 = np.array(self.data.qpos[self.joint_qpos])
        for i in range(n):
            step = np.zeros(n)
            step[i] = displacement_rad
            stiffness[:, i] = -(torque(q0 + step) - torque(q0 - step)) / (2 * displacement_rad)
        return stiffness

    def measure_stiffness(self, probe_nm: float = 0.005, max_settle_steps: int = 3000
                          ) -> np.ndarray:
        """K [N·m/rad] (joints × joints) as a tester would measure it: push each joint with
        ±`probe_nm`, motors held, let it settle (every joint slower than 1e-6 rad/s, or
        `max_settle_steps`), K = C⁻¹ with C[:, i] = Δq / (2·probe).

        Runs on copies of the model and the state with the joints' dry friction off (it
        would bias a small probe by its band); the running sim is not touched. In one go:
        `stiffness_probe` is the same in slices.
        """
        probe = self.stiffness_probe(probe_nm, max_settle_steps)
        while True:
            try:
                next(probe)
            except StopIteration as done:
                return done.value

    def stiffness_probe(self, probe_nm: float = 0.005, max_settle_steps: int = 3000,
                        slice_steps: int = 200) -> Generator[int, None, np.ndarray]:
        """`measure_stiffness` as a generator: it yields after every `slice_steps` probe
        steps (a node runs a slice per tick, so the sim goes on meanwhile) and returns K.
        The state probed is the one at the first `next`."""
        import copy
        mj = self._mujoco
        model = copy.deepcopy(self.model)
        model.dof_frictionloss[:] = 0.0
        qpos, motors = np.array(self.data.qpos), self.motors.position_rad.copy()
        offset = self.hand.motor_radius_m * motors - self.rest_length_m
        n = self.hand.size
        compliance = np.zeros((n, n))
        budget = slice_steps
        for i in range(n):
            ends = []
            for sign in (1.0, -1.0):
                data = mj.MjData(model)
                data.qpos[:] = qpos
                data.qfrc_applied[self.joint_dof[i]] = sign * probe_nm
                for step in range(max_settle_steps):
                    if step % 50 == 49 and np.abs(data.qvel).max() < 1e-6:
                        break
                    mj.mj_step1(model, data)
                    data.ctrl[self.actuator] = self.hand.cable_tensions(
                        offset + data.ten_length[self.tendon])
                    mj.mj_step2(model, data)
                    budget -= 1
                    if budget == 0:
                        yield i
                        budget = slice_steps
                ends.append(np.array(data.qpos[self.joint_qpos]))
            compliance[:, i] = (ends[0] - ends[1]) / (2.0 * probe_nm)
        return np.linalg.inv(compliance)

    def object_pose(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The object's position [m] and orientation (w, x, y, z), None without one."""
        if self._object < 0:
            return None
        return np.array(self.data.xpos[self._object]), np.array(self.data.xquat[self._object])

    def moment_arms(self) -> np.ndarray:
        """R measured by MuJoCo at the current pose: −∂L/∂q (cables × joints) [m]."""
        self._mujoco.mj_forward(self.model, self.data)
        return -moment_arms(self.model, self.data)[np.ix_(self.tendon, self.joint_dof)]

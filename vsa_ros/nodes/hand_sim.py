"""hand_sim: the simulated hand (MuJoCo): 18 EPOS4-like motors, nine lever pairs, the
fingers, the object, the potentiometers.

Thin over `vsa_ros.sim.mujoco_plant` (the physics) and `vsa_ros.hand` (the model).
Subscribes `motor_commands` (any subset of the hand's motor names: each finger's commands
may come from a publisher of their own), `sim/joint_torque` (JointState: effort = an
external torque on each named joint) and `sim/object_force` (Vector3, world frame, N).
`sim/excitation` (String, JSON as the single joint's sim_plant takes, with the `joint` it
acts on: a torque sine or step applied at the physics rate, the ground truth published at
every physics step while it runs: the dynamic experiments). Publishes `motor_states`
(encoder-quantised angles, velocities, cable torque at the motor), `joint_states` (every
joint and both of its levers, as the pots and their ADC read them: `<joint>`,
`<joint>_lever_upper`, `<joint>_lever_lower`), `sim/ground_truth`,
`sim/contact_forces` and `sim/object_pose`. In virtual_can the drives' positions move the
motors (`motor_source`) and the pots' volts go to the drives' analog inputs (`pot_sink`),
so joint_states come from the driver and hand_pots, as on hardware. Stiffness, measured
as on a bench (motors held, on a copy of the state so the sim goes on): the service
`sim/measure_stiffness` starts pushing each joint in turn with ±`stiffness_probe_nm` until
it settles and puts K = C⁻¹ on `sim/stiffness` when done (about a second, a slice per tick);
`sim/restoring_stiffness` displaces each joint by ±`stiffness_probe_rad` and answers at
once with K = −Δτ/Δq from MuJoCo's restoring torques, as JSON (also on `sim/stiffness`).
"""

from __future__ import annotations

from collections.abc import Callable
import json
import math

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped, Vector3
import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String
from std_srvs.srv import Trigger

from vsa_ros.description.params import HAND_SIM_PARAMS
from vsa_ros.model.build import build_true_model
from vsa_ros.nodes._convert import (
    joint_positions,
    joint_velocities,
    make_joint_state,
    MalformedMessage,
    matrix_message,
)
from vsa_ros.nodes._ros import (
    declare_parameters,
    main_for,
    publisher,
    subscription,
    TRUTH_DEPTH,
)
from vsa_ros.params import ParameterError
from vsa_ros.sensing.params import HAND_POT_OFFSET_V
from vsa_ros.sim.excitation import Excitation, ExcitationError, parse_excitation
from vsa_ros.sim.mujoco_plant import MujocoPlant
from vsa_ros.sim.params import build_motor_params

FAULT_PARAMS = ('fault.stall_motor', 'fault.drop_finger')


class HandSimNode(Node):
    """Args: `motor_source` (not a ROS parameter: `vsa-bringup hand virtual_can`): where
    the motors are, per hand motor [rad at the output], read once per tick — the
    VirtualEpos4s the epos4_driver talks CANopen to. The node then neither takes
    motor_commands nor publishes motor_states (the driver does); `pot_sink` takes the
    pots' volts and `load_sink` each cable's tension [N] (the drives' analog inputs and
    motor loads)."""

    def __init__(self, motor_source: Callable[[], np.ndarray] | None = None,
                 pot_sink: Callable[[dict[str, float]], None] | None = None,
                 load_sink: Callable[[np.ndarray], None] | None = None,
                 **kwargs) -> None:
        super().__init__('hand_sim', **kwargs)
        self._motor_source = motor_source
        self._pot_sink = pot_sink
        self._load_sink = load_sink
        v = declare_parameters(self, HAND_SIM_PARAMS, mutable=FAULT_PARAMS)
        self.hand = build_true_model(v)                 # the truth the physics runs
        motors = build_motor_params(v)
        self.plant = MujocoPlant(self.hand, motors, with_object=bool(v['with_object']))
        self.motor_names = self.hand.cable_names
        self.joint_names = self.hand.joint_names
        self._finger_names = [f.name for f in self.hand.description.fingers]
        self._check_faults(v)
        self._values = v
        self._apply_faults(v)
        self._targets = np.zeros(len(self.motor_names))
        self._target_velocity: np.ndarray | None = None
        self._joint_torque = np.zeros(len(self.joint_names))
        self._object_force = np.zeros(3)
        self.excitation: Excitation | None = None
        self._probe_rad = float(v['stiffness_probe_rad'])
        self._probe_nm = float(v['stiffness_probe_nm'])
        self._probe = None            # a running sim/measure_stiffness (a generator)
        self._rng = np.random.default_rng(int(v['seed']))
        self._gain = float(v['pot.volts_per_rad'])
        self._noise_v = float(v['pot.noise_std_v'])
        self._lsb_v = 5.0 / (2 ** int(v['pot.adc_bits']) - 1)
        counts = motors.encoder_counts_per_rev * motors.gear_ratio / (2 * math.pi)
        self._counts_per_rad = counts
        rate = float(v['publish_rate_hz'])
        self._steps_per_tick = max(1, round(1.0 / (rate * self.plant.dt)))
        self._sensed_names = self.hand.description.pot_channels

        self._motor_states = publisher(self, JointState, 'motor_states') \
            if motor_source is None else None
        self._joint_states = publisher(self, JointState, 'joint_states') \
            if pot_sink is None else None
        self._truth = publisher(self, JointState, 'sim/ground_truth', TRUTH_DEPTH)
        self._contacts = publisher(self, JointState, 'sim/contact_forces')
        self._object_pose = publisher(self, PoseStamped, 'sim/object_pose')
        self._stiffness = publisher(self, Float64MultiArray, 'sim/stiffness')
        self._clock_pub = publisher(self, ClockMsg, '/clock') if v['publish_clock'] else None
        if motor_source is None:
            subscription(self, JointState, 'motor_commands', self._on_commands)
        subscription(self, JointState, 'sim/joint_torque', self._on_joint_torque)
        subscription(self, Vector3, 'sim/object_force', self._on_object_force)
        subscription(self, String, 'sim/excitation', self._on_excitation)
        self.create_service(Trigger, 'sim/measure_stiffness', self._on_measure)
        self.create_service(Trigger, 'sim/restoring_stiffness', self._on_restoring)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._step_wall_s = self.plant.dt / float(v['realtime_factor'])  # a step, off /clock
        period = self._steps_per_tick * self._step_wall_s
        self.create_timer(period, self._on_tick, clock=Clock(clock_type=ClockType.STEADY_TIME))
        if pot_sink is not None:       # the analog inputs read the pots from power-on
            out = self.plant.readout()
            pot_sink(dict(zip(self._sensed_names, self._pot_volts(
                np.concatenate([out.lever_rad, out.position_rad])).tolist(), strict=True)))
        self.get_logger().info(
            f'hand of {len(self._finger_names)} fingers, {len(self.joint_names)} joints, '
            f'{len(self.motor_names)} motors ({self.hand.description.routing_name} routing) in '
            f'MuJoCo at {1 / self.plant.dt:.0f} Hz, publishing at {rate:.0f} Hz, '
            f'{v["realtime_factor"]}x real time'
            + (', driving /clock' if self._clock_pub else '')
            + ('' if v['with_object'] else ', no object')
            + (f'; the true mechanisms of {v["truth_file"]}' if v['truth_file'] else ''))

    # -- faults --------------------------------------------------------------------------
    def _check_faults(self, values) -> None:
        if values['fault.stall_motor'] not in ('', *self.motor_names):
            raise ParameterError('fault.stall_motor', values['fault.stall_motor'],
                                 f'not one of the motors {self.motor_names}')
        if values['fault.drop_finger'] not in ('', *self._finger_names):
            raise ParameterError('fault.drop_finger', values['fault.drop_finger'],
                                 f'not one of the fingers {self._finger_names}')

    def _apply_faults(self, values) -> None:
        stall = values['fault.stall_motor']
        self.plant.stalled[:] = [name == stall for name in self.motor_names]
        dropped = values['fault.drop_finger']
        self._silent_joints = {n for n in self.joint_names
                               if self.hand.description.finger_of(n) == dropped} \
            if dropped else set()

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        values = dict(self._values)
        for p in params:
            values[p.name] = p.value
        try:
            self._check_faults(values)
        except ParameterError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self._values = values
        self._apply_faults(values)
        self.get_logger().warning(f'fault switches now stall_motor='
                                  f'{values["fault.stall_motor"]!r}, drop_finger='
                                  f'{values["fault.drop_finger"]!r}')
        return SetParametersResult(successful=True)

    # -- inputs --------------------------------------------------------------------------
    def _on_commands(self, msg: JointState) -> None:
        names = [n for n in msg.name if n in self.motor_names]
        try:
            p = joint_positions(msg, names, finite=True)
            v = joint_velocities(msg, names)
        except MalformedMessage as exc:
            self.get_logger().warning(f'motor_commands rejected: {exc}; keeping targets')
            return
        unknown = [n for n in msg.name if n not in self.motor_names]
        if unknown:
            self.get_logger().warning(f'motor_commands name={unknown}: not motors of this '
                                      'hand; ignored', throttle_duration_sec=2.0)
        index = [self.motor_names.index(n) for n in names]
        self._targets[index] = [p[n] for n in names]
        if v is None:
            self._target_velocity = None
        else:
            if self._target_velocity is None:
                self._target_velocity = np.zeros(len(self.motor_names))
            self._target_velocity[index] = [v[n] for n in names]

    def _on_joint_torque(self, msg: JointState) -> None:
        names = list(msg.name)
        if len(msg.effort) != len(names) or not all(math.isfinite(e) for e in msg.effort):
            self.get_logger().warning(f'sim/joint_torque effort={list(msg.effort)} rejected: '
                                      f'one finite torque per name ({len(names)} names)')
            return
        unknown = [n for n in names if n not in self.joint_names]
        if unknown:
            self.get_logger().warning(f'sim/joint_torque name={unknown}: no such joints')
            return
        self._joint_torque[:] = 0.0
        for name, effort in zip(names, msg.effort, strict=True):
            self._joint_torque[self.joint_names.index(name)] = effort

    def _on_object_force(self, msg: Vector3) -> None:
        force = np.array([msg.x, msg.y, msg.z])
        if not np.all(np.isfinite(force)):
            self.get_logger().warning(f'sim/object_force={force.tolist()} rejected: not finite')
            return
        self._object_force = force

    def _on_excitation(self, msg: String) -> None:
        try:
            self.excitation = parse_excitation(msg.data, self.plant.time_s,
                                               joints=self.joint_names)
        except ExcitationError as exc:
            self.get_logger().warning(f'{exc}; ignored')
            return
        self.get_logger().info(f'excitation {self.excitation}')

    def _on_measure(self, request: Trigger.Request, response: Trigger.Response):
        if self._probe is not None:
            response.success, response.message = False, 'a stiffness probe is running already'
            return response
        self._probe = self.plant.stiffness_probe(self._probe_nm)
        response.success = True
        response.message = (f'pushing each joint with +-{self._probe_nm:g} N*m, motors held, '
                            'on a copy of the state: K on sim/stiffness when done')
        return response

    def _on_restoring(self, request: Trigger.Request, response: Trigger.Response):
        stiffness = self.plant.restoring_stiffness(self._probe_rad)
        self._stiffness.publish(matrix_message(stiffness, 'joint'))
        response.success = True
        response.message = json.dumps({'joints': self.joint_names,
                                       'probe_rad': self._probe_rad,
                                       'stiffness_nm_per_rad': stiffness.round(6).tolist()})
        return response

    def _advance_probe(self) -> None:
        try:
            next(self._probe)
        except StopIteration as done:
            self._probe = None
            self._stiffness.publish(matrix_message(done.value, 'joint'))
            self.get_logger().info('stiffness probe done: diagonal ' + ', '.join(
                f'{n} {k:.4g}' for n, k in zip(self.joint_names, np.diag(done.value),
                                              strict=True)) + ' N*m/rad')

    # -- the loop ------------------------------------------------------------------------
    def _on_tick(self) -> None:
        if self._motor_source is not None:         # the drives moved the motors
            self.plant.motor_rad = np.asarray(self._motor_source(), float)
            self.plant.motor_rad_s = np.zeros_like(self.plant.motor_rad)
            self._targets = self.plant.motor_rad
        excitation = self.excitation
        fast = excitation is not None and excitation.active(self.plant.time_s)
        n, now_s = self._steps_per_tick, self.get_clock().now().nanoseconds * 1e-9
        excited = self.joint_names.index(excitation.joint) if fast else -1
        for step in range(n):
            torque = self._joint_torque
            if fast:
                torque = torque.copy()
                torque[excited] += excitation.torque(self.plant.time_s)
            self.plant.step(self._targets, target_velocity_rad_s=self._target_velocity,
                            joint_torque_nm=torque, object_force_n=self._object_force)
            if fast:        # every physics step, stamped where it lies on the clock
                self._publish_truth(self._step_stamp(now_s, n - 1 - step),
                                    self.plant.readout(), torque)
        if excitation is not None and excitation.finished(self.plant.time_s):
            self.excitation = None
        if self._probe is not None:
            self._advance_probe()
        stamp = self._stamp()
        out = self.plant.readout()
        motor_names = self.motor_names
        silent = self._silent_joints
        live_m = [i for i, n in enumerate(motor_names) if n.rsplit('_', 1)[0] not in silent]
        if self._load_sink is not None:
            self._load_sink(out.tension_n)
        if self._motor_states is not None:
            encoder = np.round(out.motor_rad * self._counts_per_rad) / self._counts_per_rad
            torque_at_motor = out.tension_n * self.hand.motor_radius_m
            self._motor_states.publish(make_joint_state(
                stamp, [motor_names[i] for i in live_m], encoder[live_m],
                out.motor_rad_s[live_m], torque_at_motor[live_m]))
        volts = self._pot_volts(np.concatenate([out.lever_rad, out.position_rad]))
        live_s = [i for i, n in enumerate(self._sensed_names)
                  if n.rsplit('_lever', 1)[0] not in silent]
        if self._pot_sink is not None:          # the drives' analog inputs read them
            self._pot_sink({self._sensed_names[i]: float(volts[i]) for i in live_s})
        else:
            self._joint_states.publish(make_joint_state(
                stamp, [self._sensed_names[i] for i in live_s],
                (volts[live_s] - HAND_POT_OFFSET_V) / self._gain))
        if not fast:
            self._publish_truth(stamp, out, self._joint_torque)
        self._contacts.publish(make_joint_state(stamp, self._finger_names,
                                                np.zeros(len(self._finger_names)), (),
                                                out.contact_force_n))
        if out.object_xyz_m.size:
            pose = PoseStamped()
            pose.header.stamp, pose.header.frame_id = stamp, 'world'
            pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = \
                (float(c) for c in out.object_xyz_m)
            quat = self.plant.data.xquat[self.plant._object]
            pose.pose.orientation.w, pose.pose.orientation.x, pose.pose.orientation.y, \
                pose.pose.orientation.z = (float(c) for c in quat)
            self._object_pose.publish(pose)

    def _publish_truth(self, stamp, out, torque_nm: np.ndarray) -> None:
        """sim/ground_truth: joints and motors; effort = the applied joint torques, the
        cable tensions."""
        self._truth.publish(make_joint_state(
            stamp, [*self.joint_names, *self.motor_names],
            np.concatenate([out.position_rad, out.motor_rad]),
            np.concatenate([out.velocity_rad_s, out.motor_rad_s]),
            np.concatenate([torque_nm, out.tension_n])))

    def _step_stamp(self, now_s: float, steps_before_end: int):
        """The stamp of a physics step of this tick: its physics time when the node drives
        /clock, else spread back from now over the tick's wall period."""
        return _time_msg(self.plant.time_s if self._clock_pub is not None else
                         now_s - steps_before_end * self._step_wall_s)

    def _stamp(self):
        """Now: the physics' time when the node drives /clock (published here, before
        anything stamped with it), else the node's clock."""
        if self._clock_pub is None:
            return self.get_clock().now().to_msg()
        stamp = _time_msg(self.plant.time_s)
        self._clock_pub.publish(ClockMsg(clock=stamp))
        return stamp

    def _pot_volts(self, angles: np.ndarray) -> np.ndarray:
        """Angles as the pots (gain, 2.5 V at 0 rad) and a 12-bit 0-5 V ADC read them [V]."""
        volts = HAND_POT_OFFSET_V + self._gain * angles
        if self._noise_v > 0:
            volts = volts + self._rng.normal(0.0, self._noise_v, angles.size)
        return np.round(np.clip(volts, 0.0, 5.0) / self._lsb_v) * self._lsb_v


def _time_msg(t_s: float) -> Time:
    sec, nanosec = divmod(int(round(t_s * 1e9)), 1_000_000_000)
    return Time(sec=sec, nanosec=nanosec)


def main() -> None:
    main_for(HandSimNode)


if __name__ == '__main__':
    main()

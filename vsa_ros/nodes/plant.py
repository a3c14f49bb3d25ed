"""The plant node: stands in for the EPOS4 drives, motors, mechanisms, links and
potentiometers of any description, over the plant interface (`vsa_ros.sim.plant_interface`;
the plant from `vsa_ros.sim.plants`: ``analytic``, the single joint's own physics, or
``mujoco``, any description). `sim_plant` (the single joint's, config/sim.yaml) and
`hand_sim` (the hand's, config/hand_sim.yaml) are this node under their names.

Publishes what the hardware's nodes publish: `motor_states` (encoder-quantised angles,
velocities, the cable's torque at the motor) and the pots' volts on `pot_raw/<channel>`
(the pots node makes them joint_states, as on hardware; a channel nobody subscribes to is
not published, and `vsa-bringup`'s pots node beside it takes them in process); besides,
`sim/ground_truth` (every joint, lever and motor: angles, rates; effort the applied joint
torque, the cable tension [N], the torque at the motor), per joint `<joint>/sim/stiffness`
(its true K_ii each tick; the single joint's `sim/stiffness`), `sim/contact_forces` and
`sim/object_pose` (MuJoCo's object). Takes `motor_commands` (any subset of the motors),
per joint `<joint>/sim/external_torque` (Float64; the single joint's
`sim/external_torque`), `sim/joint_torque` (JointState: effort per named joint),
`sim/object_force` (Vector3 [N]) and `sim/excitation` (JSON: a torque sine or step the
plant applies at its physics rate on one joint, the ground truth then published at
every physics step). Services: `sim/measure_stiffness` (a bench's pushes, motors held, on
a copy of the state: K on `sim/stiffness_matrix` when done, a slice per tick) and
`sim/restoring_stiffness` (K from the plant's own forces at once, as JSON and on
`sim/stiffness_matrix`). Steps at its physics rate, publishes at `publish_rate_hz` of sim
time, `realtime_factor` times the wall; with `publish_clock` it drives /clock.

In virtual_can (`vsa-bringup ... virtual_can`) the emulated drives move the motors
(`motor_source`) and take the pots' volts and the cables' loads on their analog inputs
and shafts (`pot_sink`, `load_sink`): the driver then publishes motor_states and pot_raw.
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
from std_msgs.msg import Float64, Float64MultiArray, String
from std_srvs.srv import Trigger

from vsa_ros.description.params import description_of_values
from vsa_ros.nodes._convert import (
    joint_positions,
    joint_velocities,
    make_joint_state,
    MalformedMessage,
    matrix_message,
    stamp_s,
)
from vsa_ros.nodes._pot_outlet import PotOutlet
from vsa_ros.nodes._ros import declare_parameters, publisher, subscription, TRUTH_DEPTH
from vsa_ros.params import ParameterError
from vsa_ros.sensing.feed import VoltsFeed
from vsa_ros.sim.command_stream import CommandStream
from vsa_ros.sim.excitation import Excitation, ExcitationError, parse_excitation
from vsa_ros.sim.motors import quantise_encoder
from vsa_ros.sim.params import build_motor_params, FAULT_PARAMS, fault_specs, PLANT_PARAMS
from vsa_ros.sim.plants import build_plant, plant_specs

__all__ = ['PlantNode', 'SimPlantNode', 'HandSimNode']


class PlantNode(Node):
    """Args (not ROS parameters: `vsa-bringup ... virtual_can`): `motor_source`, where the
    emulated drives have the motors [rad at the output], read each tick (the node then
    takes no motor_commands and publishes no motor_states); `pot_sink`, the pots' volts
    by channel; `load_sink`, each cable's tension [N]; `volts_feed`, the pot front end in
    this process (without a `pot_sink`: pot_raw/<channel> then goes only to subscribers)."""

    #: Its name (the section of its parameter file) and the description it simulates when
    #: hand_file is ''.
    NAME, DEFAULT_DESCRIPTION = 'sim_plant', 'joint.yaml'

    def __init__(self, motor_source: Callable[[], np.ndarray] | None = None,
                 pot_sink: Callable[[dict[str, float]], None] | None = None,
                 load_sink: Callable[[np.ndarray], None] | None = None,
                 volts_feed: VoltsFeed | None = None, **kwargs) -> None:
        super().__init__(self.NAME, **kwargs)
        self._volts_feed = volts_feed
        v = declare_parameters(self, PLANT_PARAMS, mutable=FAULT_PARAMS)
        self.description = d = description_of_values(v, self.DEFAULT_DESCRIPTION)
        self.kind = v['plant'] or d.plant
        v.update(declare_parameters(self, plant_specs(self.kind, d), mutable=FAULT_PARAMS))
        built = build_plant(self.kind, d, v)
        self.plant, self.adc, self._values = built.plant, built.adc, v
        if built.model_error:
            self.get_logger().warning('the simulated mechanism differs from the believed one '
                                      f'(model error): {built.model_error}')
        self.joint_names, self.motor_names = d.joint_names, d.cable_names
        self._fingers = [f.name for f in d.fingers]
        self.channels = d.pot_channels
        self._sinks = (motor_source, pot_sink, load_sink)
        self._encoder = build_motor_params(v)
        self._apply_faults(v)
        self._commands = CommandStream(len(self.motor_names))
        self._torque = np.zeros(len(self.joint_names))
        self._object_force = np.zeros(3)
        self.excitation: Excitation | None = None
        self._probe = None                   # a running sim/measure_stiffness (a generator)
        self._steps_per_tick = max(1, round(1.0 / (float(v['publish_rate_hz'])
                                                   * self.plant.dt)))
        self._step_wall_s = self.plant.dt / float(v['realtime_factor'])
        self._clock_pub = publisher(self, ClockMsg, '/clock') if v['publish_clock'] else None
        self._pubs(motor_source is None, pot_sink is None)
        self._subs(motor_source is None)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.create_timer(self._steps_per_tick * self._step_wall_s, self._on_tick,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        if pot_sink is not None:             # the analog inputs read the pots from power-on
            pot_sink(dict(zip(self.channels, self._volts(self.plant.readout()).tolist(),
                              strict=True)))
        self.get_logger().info(
            f'{self.kind} plant of {d.source}: {len(self.joint_names)} joint(s), '
            f'{len(self.motor_names)} motors at {1 / self.plant.dt:.0f} Hz physics, '
            f'publishing at {v["publish_rate_hz"]:g} Hz, {v["realtime_factor"]}x real time'
            + (', driving /clock' if self._clock_pub else ''))

    def _pubs(self, motors: bool, pots: bool) -> None:
        d = self.description
        self._motor_states = publisher(self, JointState, 'motor_states') if motors else None
        self._pot_outlet = PotOutlet(self, self.channels, self._volts_feed) if pots else None
        self._truth = publisher(self, JointState, 'sim/ground_truth', TRUTH_DEPTH)
        self._truth_names = [*self.joint_names, *d.lever_names, *self.motor_names]
        self._stiffness = [publisher(self, Float64, d.joint_topic(j, 'sim/stiffness'))
                           for j in self.joint_names]
        self._matrix = publisher(self, Float64MultiArray, 'sim/stiffness_matrix')
        self._contacts = publisher(self, JointState, 'sim/contact_forces')
        self._object_pose = publisher(self, PoseStamped, 'sim/object_pose')

    def _subs(self, commands: bool) -> None:
        if commands:
            subscription(self, JointState, 'motor_commands', self._on_commands)
        for i, joint in enumerate(self.joint_names):
            subscription(self, Float64, self.description.joint_topic(joint, 'sim/external_torque'),
                         lambda msg, i=i: self._on_torque(i, msg.data))
        subscription(self, JointState, 'sim/joint_torque', self._on_joint_torque)
        subscription(self, Vector3, 'sim/object_force', self._on_object_force)
        subscription(self, String, 'sim/excitation', self._on_excitation)
        self.create_service(Trigger, 'sim/measure_stiffness', self._on_measure)
        self.create_service(Trigger, 'sim/restoring_stiffness', self._on_restoring)

    # -- faults --------------------------------------------------------------------------
    def _apply_faults(self, values) -> None:
        d = self.description
        self.plant.motors.stalled[:] = [n == values['fault.stall_motor'] for n in self.motor_names]
        self._frozen = np.array([ch == values['fault.freeze_pot'] for ch in self.channels])
        dropped = values['fault.drop_finger']
        self._live_motors = np.array([d.finger_of(n) != dropped for n in self.motor_names])
        self._live_pots = np.array([d.finger_of(ch) != dropped for ch in self.channels])
        self._motor_feedback = not values['fault.drop_motor_feedback']

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        values = dict(self._values)
        for p in params:
            values[p.name] = p.value
        try:
            for spec in fault_specs(self.description):
                spec.check(values[spec.name])
        except ParameterError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self._values = values
        self._apply_faults(values)
        self.get_logger().warning('fault switches now ' + ', '.join(
            f'{k}={values[k]!r}' for k in FAULT_PARAMS))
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
                                      'description; ignored', throttle_duration_sec=2.0)
        index = [self.motor_names.index(n) for n in names]
        made = stamp_s(msg.header.stamp) or self._now_s()
        self._commands.push(index, [p[n] for n in names],
                            None if v is None else [v[n] for n in names], made)

    def _on_torque(self, joint: int, torque_nm: float) -> None:
        if not math.isfinite(torque_nm):
            topic = self.description.joint_topic(self.joint_names[joint], 'sim/external_torque')
            self.get_logger().warning(f'{topic}={torque_nm!r} rejected: not finite')
            return
        self._torque[joint] = torque_nm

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
        self._torque[:] = 0.0
        for name, effort in zip(names, msg.effort, strict=True):
            self._torque[self.joint_names.index(name)] = effort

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
        probe = float(self._values['stiffness_probe_nm'])
        self._probe = self.plant.stiffness_probe(probe)
        response.success = True
        response.message = (f'pushing each joint with +-{probe:g} N*m, motors held, on a copy '
                            'of the state: K on sim/stiffness_matrix when done')
        return response

    def _on_restoring(self, request: Trigger.Request, response: Trigger.Response):
        displacement = float(self._values['stiffness_probe_rad'])
        stiffness = self.plant.restoring_stiffness(displacement)
        self._matrix.publish(matrix_message(stiffness, 'joint'))
        response.success = True
        response.message = json.dumps({'joints': self.joint_names,
                                       'probe_rad': displacement,
                                       'stiffness_nm_per_rad': stiffness.round(6).tolist()})
        return response

    def _advance_probe(self) -> None:
        try:
            next(self._probe)
        except StopIteration as done:
            self._probe = None
            self._matrix.publish(matrix_message(done.value, 'joint'))
            self.get_logger().info('stiffness probe done: diagonal ' + ', '.join(
                f'{n} {k:.4g}' for n, k in zip(self.joint_names, np.diag(done.value),
                                              strict=True)) + ' N*m/rad')

    # -- the loop ------------------------------------------------------------------------
    def _on_tick(self) -> None:
        motor_source, pot_sink, load_sink = self._sinks
        if motor_source is not None:               # the drives moved the motors
            self.plant.motors.place(motor_source())
        excitation, plant = self.excitation, self.plant
        fast = excitation is not None and excitation.active(plant.time_s)
        n, now_s = self._steps_per_tick, self._now_s()
        excited = self.joint_names.index(excitation.joint) if fast else -1
        truth_heard = fast and self._truth.get_subscription_count() > 0
        for step in range(n):
            torque = self._torque
            if fast:
                torque = torque.copy()
                torque[excited] += excitation.torque(plant.time_s)
            # Each step takes the newest command made at or before its own time, its age
            # for the velocity's extrapolation.
            begin = plant.time_s if self._clock_pub is not None else \
                now_s - (n - step) * self._step_wall_s
            target, velocity, age = (plant.motors.position_rad, None, 0.0) \
                if motor_source is not None else self._commands.at(begin)
            plant.step(target, target_velocity_rad_s=velocity, command_age_s=age * self._rate(),
                       joint_torque_nm=torque, object_force_n=self._object_force)
            if fast and truth_heard:   # every physics step, stamped where it lies
                self._publish_truth(self._step_stamp(now_s, n - 1 - step), plant.readout(),
                                    torque)
        if excitation is not None and excitation.finished(plant.time_s):
            self.excitation = None
        if self._probe is not None:
            self._advance_probe()
        self._publish(self._stamp(), plant.readout(), fast, pot_sink, load_sink)

    def _publish(self, stamp, out, fast: bool, pot_sink, load_sink) -> None:
        volts = self._volts(out)
        if load_sink is not None:
            load_sink(out.tension_n)
        live_volts = {ch: value for ch, value, live in
                      zip(self.channels, volts.tolist(), self._live_pots, strict=True) if live}
        if pot_sink is not None:                  # the drives' analog inputs read them
            pot_sink(live_volts)
        else:
            self._pot_outlet.put(live_volts)
        if self._motor_states is not None and self._motor_feedback:
            live = self._live_motors
            torque = out.tension_n * self.plant.truth.motor_radius_m
            self._motor_states.publish(make_joint_state(
                stamp, [n for n, ok in zip(self.motor_names, live, strict=True) if ok],
                quantise_encoder(out.motor_rad, self._encoder)[live], out.motor_rad_s[live],
                torque[live]))
        # The sim/ topics while anyone listens (a recorder, a probe, Foxglove): they are
        # the plant's truth for checking, not part of the control loop.
        if not fast and self._truth.get_subscription_count():
            self._publish_truth(stamp, out, self._torque)
        heard = [pub.get_subscription_count() > 0 for pub in self._stiffness]
        if any(heard):
            stiffness = out.stiffness_nm_per_rad if out.stiffness_nm_per_rad is not None \
                else np.diag(self.plant.truth.forces(out.motor_rad, out.position_rad)
                             .stiffness_nm_per_rad)
            for pub, k, wanted in zip(self._stiffness, stiffness.tolist(), heard, strict=True):
                if wanted:
                    pub.publish(Float64(data=k))
        pose = self.plant.object_pose()
        if pose is not None:                      # (no object: nothing to touch, no topic)
            self._contacts.publish(make_joint_state(stamp, self._fingers,
                                                    np.zeros(len(self._fingers)), (),
                                                    out.contact_force_n))
            msg = PoseStamped()
            msg.header.stamp, msg.header.frame_id = stamp, 'world'
            p, q = msg.pose.position, msg.pose.orientation
            p.x, p.y, p.z = (float(c) for c in pose[0])
            q.w, q.x, q.y, q.z = (float(c) for c in pose[1])
            self._object_pose.publish(msg)

    def _volts(self, out) -> np.ndarray:
        return self.adc.sample(np.concatenate([out.lever_rad, out.position_rad]), self._frozen)

    def _publish_truth(self, stamp, out, torque_nm: np.ndarray) -> None:
        """sim/ground_truth: joints, levers, motors; effort the applied joint torques, the
        cable tensions [N], the torque at each motor [N·m]."""
        self._truth.publish(make_joint_state(
            stamp, self._truth_names,
            np.concatenate([out.position_rad, out.lever_rad, out.motor_rad]),
            np.concatenate([out.velocity_rad_s, np.zeros(len(out.lever_rad)), out.motor_rad_s]),
            np.concatenate([torque_nm, out.tension_n,
                            out.tension_n * self.plant.truth.motor_radius_m])))

    # -- time ----------------------------------------------------------------------------
    def _now_s(self) -> float:
        return stamp_s(self._stamp(publish=False))

    def _rate(self) -> float:
        """Sim seconds per second of the stamps' clock (1 on /clock, the factor else)."""
        return 1.0 if self._clock_pub is not None else float(self._values['realtime_factor'])

    def _step_stamp(self, now_s: float, steps_before_end: int) -> Time:
        """The stamp of a physics step of this tick: its physics time when the node drives
        /clock, else spread back from now over the tick's wall period."""
        return _time_msg(self.plant.time_s if self._clock_pub is not None else
                         now_s - steps_before_end * self._step_wall_s)

    def _stamp(self, publish: bool = True) -> Time:
        """Now: the physics' time when the node drives /clock (published here, before
        anything stamped with it), else the node's clock."""
        if self._clock_pub is None:
            return self.get_clock().now().to_msg()
        stamp = _time_msg(self.plant.time_s)
        if publish:
            self._clock_pub.publish(ClockMsg(clock=stamp))
        return stamp


def _time_msg(t_s: float) -> Time:
    sec, nanosec = divmod(int(round(t_s * 1e9)), 1_000_000_000)
    return Time(sec=sec, nanosec=nanosec)


class SimPlantNode(PlantNode):
    """The single joint's plant (config/sim.yaml)."""


class HandSimNode(PlantNode):
    """The hand's plant (config/hand_sim.yaml, MuJoCo by default)."""

    NAME, DEFAULT_DESCRIPTION = 'hand_sim', 'hand.yaml'

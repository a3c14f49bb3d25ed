"""sim_plant: stands in for the EPOS4 drives, motors, mechanisms, joint and potentiometers.

Publishes exactly what the hardware nodes publish (motor_states, pot_raw/<channel>) plus
sim/ground_truth and sim/stiffness. `sim/excitation` (JSON) makes it apply a torque sine or
step itself, at its physics rate, publishing the ground truth at every physics step while
it runs (the dynamic experiments). Physics is `vsa_ros.sim.plant`, stepped at `step_s`;
messages go out at `publish_rate_hz` of simulated time, `realtime_factor` times faster
than the wall clock. With publish_clock the node also drives /clock (its own timer runs on
the steady clock so it never waits for itself).
"""

from __future__ import annotations

import math

from builtin_interfaces.msg import Time
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String

from vsa_ros.model.params import build_joint, MECHANISM_PARAMS
from vsa_ros.nodes._convert import (
    joint_positions,
    joint_velocities,
    make_joint_state,
    MalformedMessage,
    stamp_s,
)
from vsa_ros.nodes._ros import (
    declare_parameters,
    main_for,
    publisher,
    subscription,
    TRUTH_DEPTH,
)
from vsa_ros.params import ParameterError
from vsa_ros.sim.command_stream import CommandStream, MotorCommand
from vsa_ros.sim.excitation import Excitation, ExcitationError, parse_excitation
from vsa_ros.sim.params import (
    build_faults,
    build_plant,
    SIM_PARAMS,
    true_mechanism_values,
    TRUTH_PARAMS,
)
from vsa_ros.sim.plant import (
    MOTORS,
    PlantState,
    POT_CHANNELS,
    PotAdc,
    quantise_encoder,
    readout,
    step,
)

FAULT_PARAMS = ('fault.freeze_pot', 'fault.drop_motor_feedback', 'fault.stall_motor')


class SimPlantNode(Node):
    def __init__(self, **kwargs) -> None:
        super().__init__('sim_plant', **kwargs)
        self._values = declare_parameters(self, MECHANISM_PARAMS + SIM_PARAMS,
                                          mutable=FAULT_PARAMS)
        v = self._values
        # The plant runs the true mechanism: mechanism.yaml with the truth.* changes.
        self.params = build_plant(build_joint(true_mechanism_values(v, v)), v)
        changed = {s.name: v[s.name] for s in TRUTH_PARAMS if v[s.name] != s.default}
        if changed:
            self.get_logger().warning(
                'the simulated mechanism differs from the believed one (model error): '
                + ', '.join(f'{k}={val}' for k, val in changed.items()))
        self.faults = build_faults(v)
        self.state = PlantState()
        self.commands = CommandStream()
        self.external_torque_nm = 0.0
        self.excitation: Excitation | None = None
        self._adc = PotAdc(self.params.pots, seed=int(v['seed']))
        rate = float(v['publish_rate_hz'])
        self._steps_per_tick = max(1, round(1.0 / (rate * self.params.step_s)))
        self._publish_clock = bool(v['publish_clock'])

        self._motor_states = publisher(self, JointState, 'motor_states')
        self._pots = {ch: publisher(self, Float64, f'pot_raw/{ch}')
                      for ch in POT_CHANNELS}
        self._truth = publisher(self, JointState, 'sim/ground_truth', TRUTH_DEPTH)
        self._stiffness = publisher(self, Float64, 'sim/stiffness')
        self._clock_pub = publisher(self, ClockMsg, '/clock') \
            if self._publish_clock else None
        subscription(self, JointState, 'motor_commands', self._on_commands)
        subscription(self, Float64, 'sim/external_torque', self._on_torque)
        subscription(self, String, 'sim/excitation', self._on_excitation)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._realtime_factor = float(v['realtime_factor'])
        period = self._steps_per_tick * self.params.step_s / self._realtime_factor
        self.create_timer(period, self._on_tick, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(
            f'simulating at {1 / self.params.step_s:.0f} Hz physics, publishing at {rate:.0f} Hz, '
            f'{v["realtime_factor"]}x real time' + (', driving /clock' if self._clock_pub else ''))

    def _on_commands(self, msg: JointState) -> None:
        try:
            p = joint_positions(msg, MOTORS, finite=True)
            v = joint_velocities(msg, MOTORS)
        except MalformedMessage as exc:
            self.get_logger().warning(f'motor_commands rejected: {exc}; keeping targets')
            return
        made = stamp_s(msg.header.stamp) or stamp_s(self._stamp())
        self.commands.push(MotorCommand(
            (p['motor_upper'], p['motor_lower']),
            None if v is None else (v['motor_upper'], v['motor_lower']), made))

    def _on_torque(self, msg: Float64) -> None:
        if not math.isfinite(msg.data):
            self.get_logger().warning(f'sim/external_torque={msg.data!r} rejected: not finite')
            return
        self.external_torque_nm = msg.data

    def _on_excitation(self, msg: String) -> None:
        try:
            self.excitation = parse_excitation(msg.data, self.state.time_s)
        except ExcitationError as exc:
            self.get_logger().warning(f'{exc}; ignored')
            return
        self.get_logger().info(f'excitation {self.excitation}')

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        values = dict(self._values)
        for p in params:
            values[p.name] = p.value
        try:
            for spec in SIM_PARAMS:
                if spec.name in FAULT_PARAMS:
                    spec.check(values[spec.name])
        except ParameterError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self._values = values
        self.faults = build_faults(values)
        self.get_logger().warning(f'fault switches now {self.faults}')
        return SetParametersResult(successful=True)

    def _stamp(self):
        if self._publish_clock:
            sec = int(self.state.time_s)
            msg = ClockMsg()
            msg.clock.sec, msg.clock.nanosec = sec, int((self.state.time_s - sec) * 1e9)
            return msg.clock
        return self.get_clock().now().to_msg()

    def _sub_stamp(self, tick_s: float, steps_before_end: int):
        """The stamp of a physics step of the tick that ends at `tick_s` (one time for the
        whole tick, so the stamps stay in order from tick to tick)."""
        if self._publish_clock:
            return self._stamp()
        t = tick_s - steps_before_end * self.params.step_s / self._realtime_factor
        sec = math.floor(t)
        return Time(sec=int(sec), nanosec=int((t - sec) * 1e9))

    def _on_tick(self) -> None:
        fast = self.excitation is not None and self.excitation.active(self.state.time_s)
        n = self._steps_per_tick
        now_s = stamp_s(self._stamp())
        step_on_clock = self.params.step_s / (1.0 if self._publish_clock else
                                              self._realtime_factor)
        for j in range(n):
            torque = self.external_torque_nm + (self.excitation.torque(self.state.time_s)
                                                if fast else 0.0)
            # this step starts at now_s − (n − j) steps (sim time with publish_clock)
            begin = self.state.time_s if self._publish_clock else now_s - (n - j) * step_on_clock
            command, age = self.commands.at(begin)
            self.state = step(self.params, self.state, *command.positions, torque,
                              self.faults, target_velocities_rad_s=command.velocities,
                              command_age_s=age * (1.0 if self._publish_clock else
                                                   self._realtime_factor))
            if fast:        # the steps of this tick, spread over its period
                self._publish_truth(self._sub_stamp(now_s, n - 1 - j), torque)
        if self.excitation is not None and self.excitation.finished(self.state.time_s):
            self.excitation = None
        stamp = self._stamp()
        if self._clock_pub is not None:
            self._clock_pub.publish(ClockMsg(clock=stamp))
        s, truth = self.state, readout(self.params, self.state)
        motors = self.params.motors
        if not self.faults.drop_motor_feedback:
            r_m = self.params.joint.motor_radius_m
            self._motor_states.publish(make_joint_state(
                stamp, MOTORS,
                [quantise_encoder(s.motor_upper_rad, motors),
                 quantise_encoder(s.motor_lower_rad, motors)],
                [s.motor_upper_rad_s, s.motor_lower_rad_s],
                [truth.tension_upper_n * r_m, truth.tension_lower_n * r_m]))
        angles = {'lever_upper': truth.lever_upper_rad, 'lever_lower': truth.lever_lower_rad,
                  'finger_joint': s.position_rad}
        for ch, volts in self._adc.sample(angles, self.faults.freeze_pot).items():
            self._pots[ch].publish(Float64(data=volts))
        if not fast:
            self._publish_truth(stamp, self.external_torque_nm, truth)
        self._stiffness.publish(Float64(data=truth.stiffness_nm_per_rad))

    def _publish_truth(self, stamp, torque_nm: float, truth=None) -> None:
        """sim/ground_truth: joint, levers, motors; effort[0] = the applied external torque."""
        s = self.state
        truth = truth or readout(self.params, s)
        r_m = self.params.joint.motor_radius_m
        self._truth.publish(make_joint_state(
            stamp, ('finger_joint', 'lever_upper', 'lever_lower', *MOTORS),
            [s.position_rad, truth.lever_upper_rad, truth.lever_lower_rad, s.motor_upper_rad,
             s.motor_lower_rad],
            [s.velocity_rad_s, 0.0, 0.0, s.motor_upper_rad_s, s.motor_lower_rad_s],
            [torque_nm, truth.tension_upper_n, truth.tension_lower_n,
             truth.tension_upper_n * r_m, truth.tension_lower_n * r_m]))


def main() -> None:
    main_for(SimPlantNode)


if __name__ == '__main__':
    main()

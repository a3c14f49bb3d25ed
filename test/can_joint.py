"""For the tests: the joint on a virtual CAN bus, two VirtualEpos4 moving the motors and the
analytic plant's link physics doing the rest, in a thread of its own (what a test of the
driver alone runs against, without the plant node).

The drives' motor positions drive the sim's link physics at 1 kHz; the potentiometers are
wired to the drives' analog inputs (as on the bench: lever_upper and finger_joint on the
upper drive's AI1/AI2, lever_lower on the lower drive's AI1), so the epos4_driver publishes
pot_raw/<channel> from TPDOs exactly as it would on hardware; each cable's tension loads its
motor through pulley and gearhead, so the drives measure the current that holds it. No ROS.
"""

from __future__ import annotations

import threading
import time

import can
import numpy as np

from vsa_ros.epos4.motor_load import MotorLoad
from vsa_ros.epos4.virtual_drive import VirtualEpos4
from vsa_ros.pacing import wait_next
from vsa_ros.sensing.params import JOINT_POT_OFFSET_V, LEVER_POT_OFFSET_V, POT_VOLTS_PER_RAD
from vsa_ros.sim.plant import PlantParams, PlantState, readout, step_link
from vsa_ros.sim.pots import PotAdc

__all__ = ['VirtualCanJoint']


class VirtualCanJoint:
    """Args: channel of the python-can virtual bus, the plant, the two node ids;
    `lower_channel` when the lower drive is on another bus."""

    def __init__(self, channel: str, plant: PlantParams, *, upper_node: int = 1,
                 lower_node: int = 2, encoder_pulses: int = 512, gear_ratio: float = 150.0,
                 seed: int = 0, lower_channel: str | None = None,
                 gear_efficiency: float = 0.7) -> None:
        self.plant, self.gear_ratio = plant, gear_ratio
        self._load = MotorLoad(0.0, gear_ratio, gear_efficiency, plant.joint.motor_radius_m)
        self._buses = [can.Bus(interface='virtual', channel=c)
                       for c in (channel, lower_channel or channel)]
        self.upper = VirtualEpos4(self._buses[0], upper_node, encoder_pulses=encoder_pulses)
        self.lower = VirtualEpos4(self._buses[1], lower_node, encoder_pulses=encoder_pulses)
        self.state = PlantState()
        self.external_torque_nm = 0.0
        self._adc = PotAdc(('lever_upper', 'lever_lower', 'finger_joint'),
                           [POT_VOLTS_PER_RAD] * 3,
                           [LEVER_POT_OFFSET_V, LEVER_POT_OFFSET_V, JOINT_POT_OFFSET_V], seed=seed)
        self._running = False
        self._thread: threading.Thread | None = None
        self._lock = threading.Lock()

    def start(self) -> None:
        self.upper.start()
        self.lower.start()
        self._running = True
        self._thread = threading.Thread(target=self._run, name='can-joint', daemon=True)
        self._thread.start()

    def _run(self) -> None:
        dt, next_t, pot_every, k = self.plant.step_s, time.monotonic(), 5, 0
        while self._running:
            phi_u = self.upper.position_rad(self.gear_ratio)
            phi_l = self.lower.position_rad(self.gear_ratio)
            with self._lock:
                q, v = step_link(self.plant, self.state.position_rad, self.state.velocity_rad_s,
                                 phi_u, phi_l, self.external_torque_nm)
                self.state = PlantState(self.state.time_s + dt, q, v, phi_u, phi_l)
                state = self.state
            k += 1
            if k % pot_every == 0:           # ADC at 200 Hz
                truth = readout(self.plant, state)
                lever_u, lever_l, joint = self._adc.sample(np.array([
                    truth.lever_upper_rad, truth.lever_lower_rad, state.position_rad]))
                self.upper.set_analog_input(1, lever_u)
                self.upper.set_analog_input(2, joint)
                self.lower.set_analog_input(1, lever_l)
                self.upper.set_load(self._load.shaft_torque_nm(truth.tension_upper_n))
                self.lower.set_load(self._load.shaft_torque_nm(truth.tension_lower_n))
            next_t = wait_next(next_t, dt)

    def stop(self) -> None:
        self._running = False
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        self.upper.stop()
        self.lower.stop()
        for bus in self._buses:
            bus.shutdown()

"""The dynamic experiments of ``vsa-experiment`` (frequency-response, step-load, track).

On any joint of any description (``--description``, ``--joint``; the others held where
the commander has them). In simulation the plant applies the torque excitations itself
(``sim/excitation``: sines and steps on the joint at its 1 kHz physics rate, ground truth
at every step while one runs; the single joint's sim_plant and MuJoCo alike); with
``--hardware`` (a running joint, no sim topics) the excitation is the equilibrium
position, moved by ``joint_trajectory``, and the response is the measured joint_states
(at the pot rate: a resonance above half that rate cannot be seen). One bag per stiffness
(frequency-response, step-load) or per motion (track); each excitation is marked by an
``experiment/step`` record with its window. ``vsa-analyze`` reads them back.
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np

from vsa_ros.experiment.dynamic import (
    FrequencyProtocol,
    natural_frequency_hz,
    SHORT_FREQUENCY,
    SHORT_STEP,
    SHORT_TRACK,
    sine_frequencies,
    StepProtocol,
    TrackProtocol,
)

__all__ = ['add_parsers', 'COMMANDS']


def _floats(text: str) -> tuple[float, ...]:
    return tuple(float(x) for x in text.split(',') if x.strip())


def add_parsers(sub, common) -> None:
    fr = sub.add_parser('frequency-response', help='stepped sines at each stiffness: Bode, '
                        'natural frequency and damping')
    fr.add_argument('--stiffness', type=_floats, default=FrequencyProtocol.
                    stiffnesses_nm_per_rad, help='N*m/rad, comma separated')
    fr.add_argument('--frequencies', type=int, default=FrequencyProtocol.frequencies)
    fr.add_argument('--cycles', type=int, default=FrequencyProtocol.cycles)
    sl = sub.add_parser('step-load', help='a torque step at each stiffness: overshoot, '
                        'settling time, final deflection')
    sl.add_argument('--stiffness', type=_floats, default=StepProtocol.stiffnesses_nm_per_rad)
    sl.add_argument('--deflection-rad', type=float, default=StepProtocol.deflection_rad)
    tr = sub.add_parser('track', help='a position sine at a fixed stiffness and a stiffness '
                        'ramp at a fixed position: tracking error')
    tr.add_argument('--amplitude-rad', type=float, default=TrackProtocol.sine_amplitude_rad)
    tr.add_argument('--frequency-hz', type=float, default=TrackProtocol.sine_frequency_hz)
    tr.add_argument('--periods', type=int, default=TrackProtocol.sine_periods)
    tr.add_argument('--stiffness', type=float, default=TrackProtocol.sine_stiffness_nm_per_rad,
                    help='the stiffness the position sine runs at [N*m/rad]')
    tr.add_argument('--ramp-to', type=float, default=TrackProtocol.ramp_to_nm_per_rad,
                    help='where the stiffness ramp ends [N*m/rad]')
    for p in (fr, sl, tr):
        p.add_argument('--short', action='store_true', help='the short version (make test)')
        p.add_argument('--hardware', action='store_true',
                       help='a running real joint: position excitation, joint_states '
                            '(implies --connect)')
        p.add_argument('--hold-stiffness', type=float, metavar='K',
                       help='a joint of a description: first set the other joints of its '
                       'finger to K [N*m/rad] where they are (default: as the commander '
                       'holds them)')
        p.add_argument('--inertia', type=float,
                       help='link inertia to plan the frequencies [kg*m^2] (default: the '
                       "description's links beyond the joint; the single joint's 2e-5)")
        common(p)


def _excite(session, **spec) -> None:
    session.excite(json.dumps({**spec, 'joint': session.target.channels.joint}))


def _columns(session) -> tuple[str, str]:
    """The trajectory columns of the joint: its position and its stiffness."""
    joint = session.target.channels.joint
    return joint, f'{joint}_stiffness'


def _trajectory(session, times, columns, velocities=None) -> int:
    """Send a trajectory and wait until it has run; returns its id (raises if not)."""
    tid, states, message = session.client.run_trajectory(times, columns, velocities)
    if 'succeeded' not in states:
        raise RuntimeError(f'trajectory {tid}: {message}')
    return tid


def _frequency_response(args) -> int:
    from tqdm import tqdm

    from vsa_ros.cli.experiment_session import mark_step, recording
    protocol = SHORT_FREQUENCY if args.short else FrequencyProtocol(
        args.stiffness, args.frequencies, cycles=args.cycles)

    def body(session, bags):
        _hold(session, args.hold_stiffness)
        inertia = args.inertia or session.target.inertia_kg_m2(protocol.position_rad)
        for k in protocol.stiffnesses_nm_per_rad:
            fn = natural_frequency_hz(k, inertia)
            freqs = sine_frequencies(fn, protocol.frequencies)
            if args.hardware:        # the sensing rate bounds what can be seen
                freqs = freqs[freqs <= 20.0]
            meta = {'protocol': 'vsa-experiment frequency-response',
                    'stiffness_cmd_nm_per_rad': k, 'position_rad': protocol.position_rad,
                    'inertia_kg_m2': inertia,
                    'excitation': 'position' if args.hardware else 'torque'}
            with recording(session, f'freq_k{k:g}', meta, args.out,
                           ('joint_states', 'sim/ground_truth')) as rec:
                session.client.command(k, protocol.position_rad)
                for f in tqdm(freqs, desc=f'k={k:g}', unit='sine', disable=args.no_progress,
                              file=sys.stderr):
                    total = (protocol.settle_cycles + protocol.cycles) / f
                    start_ns = session.client.now_ns()    # the joint's clock
                    if args.hardware:
                        _position_sine(session, protocol, f, total)
                    else:
                        _excite(session, kind='sine', amplitude_nm=k * protocol.deflection_rad,
                                frequency_hz=float(f), duration_s=total)
                        session.client.sleep(total + 0.05)
                    window_start = start_ns + int(protocol.settle_cycles / f * 1e9)
                    mark_step(session, kind='sine', frequency_hz=float(f),
                              window_start_ns=window_start,
                              window_end_ns=start_ns + int(total * 1e9))
                    session.client.sleep(0.3)
            bags.append(rec.bag.path)
    return _with_session(args, body)


def _position_sine(session, protocol: FrequencyProtocol, f: float, total: float) -> None:
    dt = min(0.25 / f, 0.05)
    t = np.arange(1, int(total / dt) + 1) * dt
    a, w = protocol.deflection_rad, 2 * math.pi * f
    position, _ = _columns(session)
    _trajectory(session, t, {position: protocol.position_rad + a * np.sin(w * t)},
                {position: a * w * np.cos(w * t)})


def _step_load(args) -> int:
    from vsa_ros.cli.experiment_session import mark_step, recording
    protocol = SHORT_STEP if args.short else StepProtocol(args.stiffness, args.deflection_rad)

    def body(session, bags):
        coupling = _coupling(session, args.hold_stiffness)
        for k in protocol.stiffnesses_nm_per_rad:
            torque = k * protocol.deflection_rad
            meta = {'protocol': 'vsa-experiment step-load', 'stiffness_cmd_nm_per_rad': k,
                    'position_rad': protocol.position_rad, 'torque_nm': torque}
            if coupling is not None:            # the others give: what the load meets
                meta['stiffness_expected_nm_per_rad'] = coupling.met_nm_per_rad(
                    k, protocol.position_rad)
            with recording(session, f'step_k{k:g}', meta, args.out,
                           ('joint_states', 'sim/ground_truth')) as rec:
                session.client.command(k, protocol.position_rad)
                start_ns = session.client.now_ns() + int(0.2e9)
                if args.hardware:
                    input(f'Apply {torque * 1000:.1f} mN*m at once (drop a mass) and press '
                          'Enter as you do ')
                    start_ns = session.client.now_ns()
                else:
                    _excite(session, kind='step', amplitude_nm=torque,
                            duration_s=protocol.hold_s, delay_s=0.2)
                session.client.sleep(protocol.hold_s + 0.7)
                mark_step(session, kind='step', torque_nm=torque, step_ns=start_ns,
                          window_start_ns=start_ns - int(0.2e9),
                          window_end_ns=start_ns + int(protocol.hold_s * 1e9))
            bags.append(rec.bag.path)
    return _with_session(args, body)


def _track(args) -> int:
    from vsa_ros.cli.experiment_session import mark_step, recording
    protocol = SHORT_TRACK if args.short else TrackProtocol(
        args.amplitude_rad, args.frequency_hz, args.periods, args.stiffness,
        ramp_to_nm_per_rad=args.ramp_to)

    def body(session, bags):
        _hold(session, args.hold_stiffness)
        motions = (
            ('sine', protocol.sine_stiffness_nm_per_rad, 0.0, protocol.sine()),
            ('ramp', protocol.ramp_from_nm_per_rad, protocol.ramp_position_rad,
             protocol.ramp()))
        for name, k0, q0, (t, values, rates) in motions:
            meta = {'protocol': 'vsa-experiment track', 'motion': name,
                    'stiffness_start_nm_per_rad': k0, 'position_start_rad': q0}
            with recording(session, f'track_{name}', meta, args.out,
                           ('joint_states', 'trajectory_desired')) as rec:
                session.client.command(k0, q0)
                start_ns = session.client.now_ns()
                position, stiffness = _columns(session)
                if name == 'sine':
                    columns = {position: values, stiffness: np.full_like(t, k0)}
                    velocities = {position: rates, stiffness: np.zeros_like(t)}
                else:
                    columns = {position: np.full_like(t, q0), stiffness: values}
                    velocities = {position: np.zeros_like(t), stiffness: rates}
                _trajectory(session, t, columns, velocities)
                session.client.sleep(0.5)
                mark_step(session, kind=name, window_start_ns=start_ns,
                          window_end_ns=session.client.now_ns())
            bags.append(rec.bag.path)
    return _with_session(args, body)


def _coupling(session, hold_stiffness_nm_per_rad: float | None):
    """A coupled finger's joint, the others held where the commander has them (at
    --hold-stiffness first, if given; None: nothing couples)."""
    from vsa_ros.cli.experiment_session import held_setpoints
    held = held_setpoints(session, hold_stiffness_nm_per_rad)
    return session.target.coupling(held) if held else None


def _hold(session, stiffness_nm_per_rad: float | None) -> None:
    """--hold-stiffness: the other joints of the finger set to it first."""
    if stiffness_nm_per_rad is not None:
        from vsa_ros.cli.experiment_session import held_setpoints
        held_setpoints(session, stiffness_nm_per_rad)


def _with_session(args, body) -> int:
    """`run_with_session` with the excitation publisher; --hardware implies --connect."""
    from vsa_ros.cli.experiment_session import run_with_session
    if args.hardware:
        args.connect = True

    def prepared(session, bags):
        session.excite = session.client.text_publisher('sim/excitation')
        body(session, bags)
    return run_with_session(args, prepared, sim=not args.hardware)


COMMANDS = {'frequency-response': _frequency_response, 'step-load': _step_load,
            'track': _track}

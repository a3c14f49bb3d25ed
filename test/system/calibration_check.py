"""Does the commander hit its stiffness? Start the simulated joint with some parameter files
(a sim truth file, a calibrated.yaml), command settings, read the sim's true stiffness.

Used by bench_calibrate and the calibration system test; the answer a user wants after
``vsa-calibrate`` in simulation.
"""

from __future__ import annotations

from collections.abc import Sequence
import contextlib
from pathlib import Path
import tempfile
import time

__all__ = ['true_stiffness_errors_pct', 'hand_stiffness_errors_pct']


def true_stiffness_errors_pct(param_files: Sequence[Path],
                              settings: Sequence[tuple[float, float]],
                              namespace: str = 'calcheck') -> list[float]:
    """|true − commanded| / commanded [%] for each (stiffness N·m/rad, position rad).

    Raises:
        RuntimeError: the joint did not come up.
    """
    from vsa_ros.nodes.joint_client import JointClient
    with _bringup(['sim'], namespace, param_files, lambda context: JointClient(
            '/' + namespace.strip('/'), name='calibration_check', context=context)) as (
            client, why):
        if not client.wait_for_joint(30.0):
            raise RuntimeError(f'the simulated joint did not come up {why()}')
        errors = []
        for k, q in settings:
            client.command(k, q)
            time.sleep(0.5)
            errors.append(100.0 * abs(client.get('sim/stiffness') - k) / k)
        return errors


@contextlib.contextmanager
def _bringup(mode: list[str], namespace: str, param_files: Sequence[Path], make_client):
    """`vsa-bringup MODE... --namespace NS` with `param_files` in a process of its own and a
    client (`make_client(context)`) spun beside it; yields (client, why) where `why()`
    says how the bringup is and what it printed last, for an error. Both stopped after."""
    from vsa_ros.cli.bringup_child import BringupChild
    from vsa_ros.nodes.spinner import Spinner
    bringup = BringupChild([*mode, '--namespace', namespace], tempfile.TemporaryFile(mode='w+'),
                           param_files)
    spinner = Spinner(make_client)
    try:
        yield spinner.node, bringup.status
    finally:
        spinner.close()
        bringup.stop()


def hand_stiffness_errors_pct(description: Path, param_files: Sequence[Path],
                              setting: dict[str, tuple[float, float]],
                              namespace: str = 'handcheck') -> dict[str, float]:
    """Per joint |K_ii − commanded| / commanded [%]: the nodes of `description` in MuJoCo
    (`param_files` after the defaults: a truth_file makes the sim differ from what the
    commander believes), every joint set to `setting` (joint -> (stiffness N·m/rad,
    position rad)), then K as the sim measures it (sim/measure_stiffness).

    Raises:
        RuntimeError: the hand did not come up or settle, or the probe did not answer.
    """
    import numpy as np

    from vsa_ros.description.description import load_description
    from vsa_ros.nodes.hand_client import HandClient
    from vsa_ros.nodes.joint_client import NotSettled
    hand = load_description(description)
    names = hand.joint_names
    want = np.array([setting[n][1] for n in names])
    with _bringup([str(description), 'sim', '--no-object'], namespace, param_files,
                  lambda context: HandClient('/' + namespace.strip('/'),
                                             context=context)) as (client, why):
        if not client.wait_until(lambda: not np.isnan(client.positions(names)).any(), 30.0):
            raise RuntimeError(f'the hand did not come up {why()}')
        # Setpoints are idempotent: sent a few times (a new publisher's first message may
        # go before the commander has matched it). A hand whose model is wrong ends near,
        # not at, its positions: what counts is that it has come to rest.
        for _ in range(3):
            for n in names:
                client.publish(hand.joint_topic(n, 'stiffness_setpoint'), setting[n][0])
                client.publish(hand.joint_topic(n, 'position_setpoint'), setting[n][1])
            client.sleep(1.0)
        try:
            q = client.settle(20.0, 1.0, position=lambda: client.positions(names))
        except NotSettled as exc:
            raise RuntimeError(f'the hand did not come to rest: {exc}') from exc
        if np.abs(q - want).max() > 0.1:
            raise RuntimeError(f'the hand came to rest away from the setting: {q - want}')
        k = np.diag(client.measure_stiffness())
        return {n: float(100.0 * abs(k[i] - setting[n][0]) / setting[n][0])
                for i, n in enumerate(names)}

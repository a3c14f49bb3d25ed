"""Does the commander hit its stiffness? Start the simulated joint with some parameter files
(a sim truth file, a calibrated.yaml), command settings, read the sim's true stiffness.

Used by bench_calibrate and the calibration system test; the answer a user wants after
``vsa-calibrate`` in simulation.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import time

__all__ = ['true_stiffness_errors_pct']


def true_stiffness_errors_pct(param_files: Sequence[Path],
                              settings: Sequence[tuple[float, float]],
                              namespace: str = 'calcheck') -> list[float]:
    """|true − commanded| / commanded [%] for each (stiffness N·m/rad, position rad).

    Raises:
        RuntimeError: the joint did not come up.
    """
    from vsa_ros.nodes.joint_client import JointClient, Spinner
    args = [a for f in param_files for a in ('--params-file', str(f))]
    log = tempfile.TemporaryFile(mode='w+')       # the bringup's output, for a failure
    proc = subprocess.Popen([str(Path(sys.prefix) / 'bin/vsa-bringup'), 'sim', '--namespace',
                             namespace, '--ros-args', *args],
                            stdout=log, stderr=subprocess.STDOUT)
    spinner = Spinner(lambda context: JointClient('/' + namespace.strip('/'),
                                                  name='calibration_check', context=context))
    client = spinner.node
    try:
        if not client.wait_for_joint(30.0):
            log.seek(0)
            state = 'running' if proc.poll() is None else f'exited with {proc.returncode}'
            raise RuntimeError(f'the simulated joint did not come up (vsa-bringup {state}):\n'
                               + log.read()[-3000:])
        errors = []
        for k, q in settings:
            client.command(k, q)
            time.sleep(0.5)
            errors.append(100.0 * abs(client.get('sim/stiffness') - k) / k)
        return errors
    finally:
        spinner.close()
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)
        log.close()

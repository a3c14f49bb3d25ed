"""vsa-bringup virtual_can --record with its emulator process killed under it: the driver
names the bus that went away and holds the motors, the stack stays up and its diagnostics
say so; vsa-bringup starts the emulator again, the bus connects again by itself and
drives/clear_faults takes the drives back; the bag goes on throughout, and Ctrl-C still
stops it cleanly."""

from pathlib import Path
import re
import signal
import subprocess
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
import psutil
import rclpy
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import JointState
from spin_thread import SpinThread
from std_srvs.srv import Trigger

from vsa_ros.nodes._ros import events_executor

PREFIX = Path(sys.prefix)


def _wait(predicate, timeout_s):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return bool(predicate())


def test_a_dead_emulator_is_named_restarted_and_its_drives_taken_back_the_bag_whole(tmp_path):
    ns = 'emudeath'
    proc = subprocess.Popen([str(PREFIX / 'bin/vsa-bringup'), 'virtual_can', '--namespace',
                             ns, '--record', '--bag-dir', str(tmp_path)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(iter(proc.stdout.readline, '')),
                              daemon=True)
    reader.start()
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('death_probe', namespace=ns, context=context)
    states: list[float] = []
    driver_status: dict[str, tuple[int, str]] = {}

    def on_diagnostics(msg):
        for status in msg.status:
            if status.name.startswith(f'/{ns}/epos4_driver'):
                driver_status[status.name] = (int.from_bytes(status.level, 'little')
                                              if isinstance(status.level, bytes)
                                              else int(status.level), status.message)
    node.create_subscription(JointState, 'motor_states',
                             lambda m: states.append(time.monotonic()), 10)
    node.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 10)
    executor = events_executor(context)
    executor.add_node(node)
    spinner = SpinThread(executor)
    try:
        assert _wait(lambda: states, 60), ''.join(lines)
        found = [re.search(r'emulated in process (\d+)', line) for line in lines]
        pid = next(int(m.group(1)) for m in found if m)
        emulator = psutil.Process(pid)
        assert 'vsa_ros.sim.virtual_buses' in ' '.join(emulator.cmdline())
        # the recorder has the motors' states before the emulator goes
        assert _wait(lambda: any(f'recording /{ns}/motor_states' in line for line in lines),
                     30), ''.join(lines)
        count = len(states)
        assert _wait(lambda: len(states) > count + 5, 30)
        killed_at = time.time()
        emulator.kill()

        def gone():
            try:
                return emulator.status() == psutil.STATUS_ZOMBIE
            except psutil.NoSuchProcess:
                return True
        assert _wait(gone, 10)
        assert _wait(lambda: any('CAN emulator' in line and 'ended' in line for line in lines),
                     30), ''.join(lines)

        def named():
            return any('bus can0' in line and 'the emulator' in line and 'motors held' in line
                       for line in lines)
        assert _wait(named, 30), ''.join(lines)
        assert _wait(lambda: any(level == 2 for level, _ in driver_status.values()), 30), \
            driver_status
        # still up: the driver publishes its motors' states (held, their last known)
        count = len(states)
        assert _wait(lambda: len(states) > count + 5, 30)
        assert proc.poll() is None, ''.join(lines)
        # started again by vsa-bringup; the drives booted, taken back on request
        assert _wait(lambda: any(re.search(r'runs again in process (\d+)', line)
                                 for line in lines), 30), ''.join(lines)
        restarted_at = time.time()
        again = next(int(m.group(1)) for m in
                     (re.search(r'runs again in process (\d+)', line) for line in lines) if m)
        assert again != pid
        clear = node.create_client(Trigger, 'drives/clear_faults')
        assert clear.wait_for_service(timeout_sec=30)
        answers = []

        def ask():
            answers.append(None)
            clear.call_async(Trigger.Request()).add_done_callback(
                lambda f: answers.__setitem__(-1, f.result()))
        # (the bus connects again within half a second of the new emulator: asked until then)
        for _ in range(10):
            ask()
            assert _wait(lambda: answers[-1] is not None, 30)
            if answers[-1].success:
                break
            time.sleep(0.5)
        assert answers[-1].success, [a.message for a in answers]
        driver_status.clear()
        assert _wait(lambda: len(driver_status) >= 3 and
                     all(level == 0 for level, _ in driver_status.values()), 30), driver_status
        count = len(states)                  # (and some more recorded after it)
        assert _wait(lambda: len(states) > count + 5, 30)
    finally:
        spinner.stop()
        node.destroy_node()
        rclpy.shutdown(context=context)
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=60)
        reader.join(timeout=5)
    out = ''.join(lines)
    assert proc.returncode == 0, out
    assert 'Traceback' not in out, out
    # one bag, whole: the motors' states before the death, through the outage, after it
    (bag,) = [p.parent for p in tmp_path.rglob('metadata.yaml')]
    with AnyReader([bag]) as reader:
        topic = f'/{ns}/motor_states'
        stamps = [t * 1e-9 for c, t, _ in reader.messages(
            connections=[c for c in reader.connections if c.topic == topic])]
    assert stamps and stamps[0] < killed_at < restarted_at < stamps[-1], \
        (len(stamps), stamps[:1], stamps[-1:], killed_at, restarted_at)

"""foxglove_bridge as a process: a busy port is a clear start-up error; binding beyond
loopback is allowed but warned about; a stop is clean."""

from pathlib import Path
import signal
import socket
import subprocess
import sys
import time

PREFIX = Path(sys.prefix)
EXE = PREFIX / 'lib/vsa_ros/foxglove_bridge'


def test_busy_port_is_a_startup_error_naming_it():
    with socket.socket() as busy:
        busy.bind(('127.0.0.1', 0))
        busy.listen()
        port = busy.getsockname()[1]
        run = subprocess.run([str(EXE), '--ros-args', '-p', f'port:={port}'],
                             capture_output=True, text=True, timeout=60)
    assert run.returncode == 1, run.stderr
    assert f'parameter port={port}' in run.stderr and 'cannot serve' in run.stderr
    assert 'Traceback' not in run.stderr


def test_other_interface_is_warned_about_and_sigint_ends_it():
    proc = subprocess.Popen([str(EXE), '--ros-args', '-p', 'host:=0.0.0.0', '-p', 'port:=0',
                             '-r', '__ns:=/fgnode'],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = []
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        lines.append(line)
        if 'Foxglove WebSocket on' in line or not line:
            break
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=30)
    text = ''.join(lines) + out
    assert proc.returncode == 0, text
    assert "host='0.0.0.0': the joint can be watched and commanded by anyone" in text
    assert 'ws://0.0.0.0:' in text and 'server stopped' in text
    assert 'Traceback' not in text and 'Failed to publish log message' not in text

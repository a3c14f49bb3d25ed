"""A write that fails (disk full) stops the recording with an ERROR; the node stays up."""

import errno
import time

import rclpy
from rclpy.parameter import Parameter
from spin_thread import SpinThread
from std_msgs.msg import Float64

from vsa_ros.nodes._ros import events_executor
from vsa_ros.nodes.recorder import RecorderNode
from vsa_ros.recording import BagError


def test_disk_full_stops_recording_and_says_so(tmp_path, capfd):
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    recorder = RecorderNode(context=ctx, namespace='/full', parameter_overrides=[
        Parameter('output_dir', value=str(tmp_path)), Parameter('topics', value=['x'])])
    talker = rclpy.create_node('talker', namespace='/full', context=ctx)
    pub = talker.create_publisher(Float64, 'x', 10)
    written = []

    def full_disk(topic, stamp, data):
        if len(written) >= 5:
            raise BagError(f'{recorder.bag.path}: write to {topic} failed '
                           f'([Errno {errno.ENOSPC}] No space left on device)')
        written.append(data)
    recorder.bag.write = full_disk
    executor = events_executor(ctx)
    executor.add_node(recorder)
    spinner = SpinThread(executor)
    try:
        deadline = time.monotonic() + 10
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        for i in range(20):
            pub.publish(Float64(data=float(i)))
            time.sleep(0.01)
        deadline = time.monotonic() + 5
        while not recorder._error and time.monotonic() < deadline:
            time.sleep(0.05)
        assert 'No space left' in recorder._error and str(recorder.bag.path) in recorder._error
        assert len(written) == 5
        deadline = time.monotonic() + 5                   # it unsubscribed: no more writes
        while pub.get_subscription_count() > 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert pub.get_subscription_count() == 0
    finally:
        spinner.stop()
        recorder.shutdown()
        recorder.destroy_node()
        talker.destroy_node()
        rclpy.shutdown(context=ctx)
    assert 'recording stopped' in capfd.readouterr().err

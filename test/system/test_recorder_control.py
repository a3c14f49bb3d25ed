"""Recorder pause / resume / split over its std_srvs services, against real DDS."""

import threading
import time

import rclpy
from rclpy.parameter import Parameter
from rosbags.rosbag2 import Reader
from rosbags.typesys import get_typestore, Stores
from spin_thread import SpinThread
from std_msgs.msg import Float64
from std_srvs.srv import SetBool, Trigger

from vsa_ros.nodes._ros import events_executor
from vsa_ros.nodes.recorder import RecorderNode

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def _values(bag):
    with Reader(bag) as reader:
        return [TYPESTORE.deserialize_cdr(data, c.msgtype).data
                for c, _, data in reader.messages()
                if c.topic.endswith('torque_estimate')]


def _wait(predicate, timeout=10.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not predicate():
        time.sleep(0.01)
    return predicate()


def test_pause_records_nothing_and_a_split_loses_nothing(tmp_path):
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    talker = rclpy.create_node('talker', namespace='/recctl', context=ctx)
    pub = talker.create_publisher(Float64, 'torque_estimate', 1000)
    recorder = RecorderNode(context=ctx, namespace='/recctl', parameter_overrides=[
        Parameter('output_dir', value=str(tmp_path)), Parameter('experiment', value='ctl'),
        Parameter('topics', value=['torque_estimate']),
        Parameter('discovery_period_s', value=0.1)])
    executor = events_executor(ctx)
    for node in (recorder, talker):
        executor.add_node(node)
    spinner = SpinThread(executor)
    pause = talker.create_client(SetBool, 'recorder/pause')
    split = talker.create_client(Trigger, 'recorder/split')

    def call(client, request):
        assert client.wait_for_service(timeout_sec=5.0)
        future = client.call_async(request)
        assert _wait(future.done)
        return future.result()

    def recorded():
        return sum(recorder.bag.counts.values())
    try:
        assert _wait(lambda: pub.get_subscription_count() > 0)
        for i in range(50):                                     # 0 … 49 recorded
            pub.publish(Float64(data=float(i)))
        assert _wait(lambda: recorded() == 50)
        assert call(pause, SetBool.Request(data=True)).success
        for i in range(50, 80):                                 # 50 … 79 while paused
            pub.publish(Float64(data=float(i)))
        assert _wait(lambda: recorder.skipped_while_paused == 30)
        assert call(pause, SetBool.Request(data=False)).success
        first = recorder.bag.path
        sent = list(range(80, 480))                             # a stream through a split

        def stream():
            for i in sent:
                pub.publish(Float64(data=float(i)))
                time.sleep(0.001)
        sender = threading.Thread(target=stream)
        sender.start()
        time.sleep(0.15)
        answer = call(split, Trigger.Request())
        sender.join()
        assert answer.success, answer.message
        second = recorder.bag.path
        assert second != first and second.name.endswith('_ctl_part2')
        in_first = len(_values(first)) - 50                     # closed: readable now
        assert _wait(lambda: in_first + recorded() == len(sent))
    finally:
        spinner.stop()
        recorder.shutdown()
        recorder.destroy_node()
        talker.destroy_node()
        rclpy.shutdown(context=ctx)
    a, b = _values(first), _values(second)
    assert a[:50] == [float(i) for i in range(50)]              # before the pause
    assert not set(a) & {float(i) for i in range(50, 80)}       # nothing while paused
    assert a[50:] + b == [float(i) for i in sent]               # none lost, none twice
    assert a[50:] and b                                         # the split fell mid-stream

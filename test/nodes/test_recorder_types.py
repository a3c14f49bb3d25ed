"""A watcher subscribing with another type (vsa-ctl's single-joint guess of sim/stiffness
on a hand) makes the graph list two types for a topic: the recorder records what the
publishers send, and stays up."""

import time

import rclpy
from rclpy.parameter import Parameter
from spin_thread import SpinThread
from std_msgs.msg import Float64, Float64MultiArray

from vsa_ros.nodes._ros import events_executor
from vsa_ros.nodes.recorder import RecorderNode


def test_the_recorder_takes_the_publishers_type(tmp_path):
    ctx, other = rclpy.Context(), rclpy.Context()
    rclpy.init(context=ctx)
    rclpy.init(context=other)
    talker = rclpy.create_node('talker', namespace='/types', context=ctx)
    pub = talker.create_publisher(Float64MultiArray, 'sim/stiffness', 10)
    watcher = rclpy.create_node('watcher', namespace='/types', context=other)
    watcher.create_subscription(Float64, 'sim/stiffness', lambda m: None, 10)
    deadline = time.monotonic() + 10                  # the graph lists both types
    while time.monotonic() < deadline and len(dict(talker.get_topic_names_and_types()).get(
            '/types/sim/stiffness', [])) < 2:
        time.sleep(0.05)
    assert len(dict(talker.get_topic_names_and_types())['/types/sim/stiffness']) == 2
    recorder = RecorderNode(context=ctx, namespace='/types', parameter_overrides=[
        Parameter('output_dir', value=str(tmp_path)),
        Parameter('topics', value=['sim/stiffness'])])
    executor = events_executor(ctx)
    for node in (recorder, talker):
        executor.add_node(node)
    spinner = SpinThread(executor)
    try:
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and not recorder._types:
            pub.publish(Float64MultiArray(data=[1.0, 2.0]))
            time.sleep(0.05)
        assert recorder._types == {'/types/sim/stiffness': 'std_msgs/msg/Float64MultiArray'}
        assert not recorder._error
    finally:
        spinner.stop()
        recorder.shutdown()
        recorder.destroy_node()
        talker.destroy_node()
        watcher.destroy_node()
        rclpy.shutdown(context=ctx)
        rclpy.shutdown(context=other)

"""The shipped Foxglove layout is the generated one, and every plotted path exists."""

import json
from pathlib import Path
import re

import pytest

from vsa_ros.live.layout import joint_layout, layout_json, PLOTS, PUBLISH
from vsa_ros.live.schemas import TYPESTORE
from vsa_ros.recording.params import JOINT_TOPICS

SHIPPED = Path(__file__).resolve().parents[2] / 'config' / 'foxglove' / 'vsa_joint.json'
TOPIC_TYPES = {'stiffness_estimate': 'std_msgs/msg/Float64',
               'torque_estimate': 'std_msgs/msg/Float64',
               'torque_estimate_band': 'std_msgs/msg/Float64',
               'sim/stiffness': 'std_msgs/msg/Float64',
               'joint_states': 'sensor_msgs/msg/JointState',
               'trajectory_desired': 'sensor_msgs/msg/JointState',
               'sim/ground_truth': 'sensor_msgs/msg/JointState'}


def test_shipped_layout_is_current():
    assert SHIPPED.read_text(encoding='utf-8') == layout_json('vsa'), \
        'regenerate: python -m vsa_ros.live.layout > config/foxglove/vsa_joint.json'


def _field_kind(msgtype: str, path: str):
    """Walk `path` (``position[1]``, ``data``) through the type; the final field's kind."""
    name, index = re.fullmatch(r'(\w+)(\[\d+\])?', path).groups()
    fields = dict(TYPESTORE.fielddefs[msgtype][1])
    assert name in fields, f'{msgtype} has no field {name}'
    kind, detail = fields[name]
    if index:
        assert int(kind) in (3, 4), f'{msgtype}.{name} is not an array'
        kind, detail = detail[0]
    return int(kind), detail


@pytest.mark.parametrize('title', list(PLOTS))
def test_every_series_is_a_number_on_a_joint_topic(title):
    for _label, topic, path in PLOTS[title]:
        assert topic in JOINT_TOPICS
        kind, detail = _field_kind(TOPIC_TYPES[topic], path)
        assert kind == 1 and detail[0] == 'float64'


def test_layout_panels_and_namespace():
    text = joint_layout('hand/index_1').to_json()
    data = json.loads(text)
    panels = []

    def walk(node):
        if node.get('type') == 'panel':
            panels.append(node)
        for item in node.get('items', []):
            walk(item['content'])
    walk(data['content'])
    kinds = [p['panelType'] for p in panels]
    assert kinds.count('Plot') == len(PLOTS) and kinds.count('Publish') == len(PUBLISH)
    assert 'DiagnosticSummary' in kinds or any('Diagnostic' in k for k in kinds)
    assert '/hand/index_1/stiffness_estimate.data' in text
    assert '/hand/index_1/clear_faults' in text


DESCRIPTION_TYPES = {'trajectory_desired': 'sensor_msgs/msg/JointState',
                     'joint_states': 'sensor_msgs/msg/JointState',
                     'sim/ground_truth': 'sensor_msgs/msg/JointState'}


@pytest.mark.parametrize('name', ['finger', 'hand'])
def test_a_descriptions_shipped_layout_is_current_and_plots_its_own_topics(name):
    from vsa_ros.description.description import description_path, load_description
    from vsa_ros.description.topics import description_topics
    from vsa_ros.live.layout import description_layout, description_plots
    hand = load_description(description_path(name))
    shipped = SHIPPED.parent / f'{name}.json'
    assert shipped.read_text(encoding='utf-8') == layout_json(hand.namespace, hand), \
        f'regenerate: python -m vsa_ros.live.layout --description {name} > {shipped.name}'
    plots = description_plots(hand)
    assert len(plots) == 2 * len(hand.fingers)
    topics = set(description_topics(hand))
    plotted = set()
    for series in plots.values():
        for _label, topic, path in series:
            assert topic in topics, topic
            msgtype = DESCRIPTION_TYPES.get(topic, 'std_msgs/msg/Float64')
            kind, detail = _field_kind(msgtype, path)
            assert kind == 1 and detail[0] == 'float64'
            plotted.add((topic, path))
    n = len(hand.joint_names)
    for i, joint in enumerate(hand.joint_names):        # each joint: by its own index
        assert ('trajectory_desired', f'position[{n + i}]') in plotted
        assert ('joint_states', f'position[{hand.pot_channels.index(joint)}]') in plotted
        assert (hand.joint_topic(joint, 'stiffness_estimate'), 'data') in plotted
    text = description_layout(hand, 'lab/h2').to_json()
    assert '/lab/h2/joint_trajectory' in text and '/lab/h2/clear_faults' in text
    assert f'/lab/h2/{hand.joint_names[-1]}/stiffness_estimate.data' in text


def test_the_joint_description_gets_the_joints_layout():
    from vsa_ros.description.description import description_path, load_description
    from vsa_ros.live.layout import description_layout
    hand = load_description(description_path('joint'))
    assert description_layout(hand).to_json() == joint_layout('vsa').to_json()

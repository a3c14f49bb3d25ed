"""The Foxglove layouts: of one joint (config/foxglove/vsa_joint.json) and of any
description (config/foxglove/finger.json, hand.json), generated here.

The joint's: four plots (commanded vs estimated vs true stiffness; commanded vs measured vs
true position; torque estimate vs true torque; lever angles), the diagnostics panels, a
Publish panel per setpoint and a button for clear_faults. A description's: per finger, its
joints' stiffness and position; the diagnostics; a joint_trajectory Publish panel and
clear_faults. Both: a 3D panel of the robot (its URDF from `robot_description`, moved by
/tf: msg_docs/robot_description.md).
``python -m vsa_ros.live.layout [--description D] [--namespace NS]`` writes one.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys

import foxglove.layouts as fl

from vsa_ros.control.trajectory import STIFFNESS_SUFFIX
from vsa_ros.description.description import Description
from vsa_ros.description.urdf import ROOT_LINK

__all__ = ['PLOTS', 'PUBLISH', 'joint_layout', 'description_plots', 'description_layout',
           'layout_json']

#: Plot title -> series (label, topic relative to the namespace, message path).
#: Indices are those of msg_docs: joint_states [lever_upper, lever_lower, finger_joint],
#: trajectory_desired [finger_joint, finger_joint_stiffness], sim/ground_truth [finger_joint,
#: lever_upper, lever_lower, ...] with effort[0] the external torque.
PLOTS: dict[str, tuple[tuple[str, str, str], ...]] = {
    'Stiffness [N·m/rad]': (
        ('commanded', 'trajectory_desired', 'position[1]'),
        ('estimated', 'stiffness_estimate', 'data'),
        ('true (sim)', 'sim/stiffness', 'data')),
    'Joint position [rad]': (
        ('commanded', 'trajectory_desired', 'position[0]'),
        ('measured', 'joint_states', 'position[2]'),
        ('true (sim)', 'sim/ground_truth', 'position[0]')),
    'External torque [N·m]': (
        ('estimated', 'torque_estimate', 'data'),
        ('friction band (half-width)', 'torque_estimate_band', 'data'),
        ('true (sim)', 'sim/ground_truth', 'effort[0]')),
    'Lever angles [rad]': (
        ('upper', 'joint_states', 'position[0]'),
        ('lower', 'joint_states', 'position[1]')),
}

#: Publish panels: topic (relative), type, default JSON value.
PUBLISH = (('stiffness_setpoint', 'std_msgs/msg/Float64', '{"data": 0.3}'),
           ('position_setpoint', 'std_msgs/msg/Float64', '{"data": 0.2}'))


def _topic(namespace: str, relative: str) -> str:
    return f'/{namespace.strip("/")}/{relative}' if namespace.strip('/') else f'/{relative}'


def _plot(namespace: str, title: str, series) -> fl.SplitItem:
    return fl.SplitItem(content=fl.PlotPanel(title=title, config=fl.PlotConfig(
        paths=[fl.PlotSeries(value=f'{_topic(namespace, topic)}.{path}', label=label)
               for label, topic, path in series],
        show_legend=True, legend_display='top', time_window_mode='sliding',
        following_view_width=10.0)))


def _clear_faults(namespace: str) -> fl.SplitItem:
    return fl.SplitItem(content=fl.ServiceCallPanel(
        title='clear_faults', config=fl.ServiceCallConfig(
            service_name=_topic(namespace, 'clear_faults'), request_payload='{}',
            button_text='Clear faults')))


def _three_d(namespace: str) -> fl.SplitItem:
    """The robot in 3D: the URDF of `robot_description`, its links where /tf puts them."""
    return fl.SplitItem(proportion=3, content=fl.ThreeDeePanel(title='Robot', config=(
        fl.ThreeDeeConfig(follow_tf=ROOT_LINK, fixed_frame=ROOT_LINK, layers={
            'robot': fl.BaseRendererUrdfLayerSettings(
                label='robot_description', source_type='topic',
                topic=_topic(namespace, 'robot_description'), control_mode='transforms',
                display_mode='visual')}))))


def _arrange(plots: list[fl.SplitItem], controls: list[fl.SplitItem],
             namespace: str) -> fl.Layout:
    """Plots on the left; the robot in 3D, the diagnostics and the controls on the
    right."""
    side = [_three_d(namespace), fl.SplitItem(proportion=2, content=fl.DiagnosticsSummaryPanel(
        title='Diagnostics', config=fl.DiagnosticsSummaryConfig(
            topic_to_render='/diagnostics', sort_by_level=True))),
        fl.SplitItem(proportion=3, content=fl.SplitContainer(direction='column',
                                                             items=controls))]
    return fl.Layout(content=fl.SplitContainer(direction='row', items=[
        fl.SplitItem(proportion=3, content=fl.SplitContainer(direction='column', items=plots)),
        fl.SplitItem(proportion=1, content=fl.SplitContainer(direction='column',
                                                             items=side))]))


def joint_layout(namespace: str = 'vsa') -> fl.Layout:
    """The layout for the joint in `namespace`."""
    plots = [_plot(namespace, title, series) for title, series in PLOTS.items()]
    controls = [fl.SplitItem(content=fl.PublishPanel(
        title=f'{topic}', config=fl.PublishConfig(
            topic_name=_topic(namespace, topic), datatype=msgtype, value=value,
            button_text=f'Publish {topic}', advanced_view=True)))
        for topic, msgtype, value in PUBLISH]
    return _arrange(plots, controls + [_clear_faults(namespace)], namespace)


def description_plots(hand: Description) -> dict[str, list[tuple[str, str, str]]]:
    """Per finger: its joints' stiffness (commanded, estimated) and position (commanded,
    measured, true) as (label, topic relative to the namespace, message path). Indices
    are those of msg_docs/hand.md: trajectory_desired [joints, <joint>_stiffness ...],
    joint_states [pot channels], sim/ground_truth [joints, motors]."""
    names, channels = hand.joint_names, hand.pot_channels
    n = len(names)
    plots: dict[str, list[tuple[str, str, str]]] = {}
    for finger in hand.fingers:
        joints = [(j, names.index(j)) for j in finger.joint_names]
        plots[f'{finger.name}: stiffness [N·m/rad]'] = [s for j, i in joints for s in (
            (f'{j} commanded', 'trajectory_desired', f'position[{n + i}]'),
            (f'{j} estimated', hand.joint_topic(j, 'stiffness_estimate'), 'data'))]
        plots[f'{finger.name}: position [rad]'] = [s for j, i in joints for s in (
            (f'{j} commanded', 'trajectory_desired', f'position[{i}]'),
            (f'{j} measured', 'joint_states', f'position[{channels.index(j)}]'),
            (f'{j} true (sim)', 'sim/ground_truth', f'position[{i}]'))]
    return plots


def description_layout(hand: Description, namespace: str | None = None) -> fl.Layout:
    """The layout of a description's nodes in `namespace` (default: its own): the plots of
    `description_plots`, the diagnostics, a joint_trajectory Publish panel (every joint
    and its stiffness, to fill in) and clear_faults. A description whose joint has the
    namespace's own topics (the single joint's) gets `joint_layout`."""
    namespace = hand.namespace if namespace is None else namespace
    if not hand.labelled:
        return joint_layout(namespace)
    plots = [_plot(namespace, title, series)
             for title, series in description_plots(hand).items()]
    names = hand.joint_names
    template = {'joint_names': [*names, *(f'{j}{STIFFNESS_SUFFIX}' for j in names)],
                'points': [{'positions': [0.0] * len(names) + [0.5] * len(names),
                            'time_from_start': {'sec': 2, 'nanosec': 0}}]}
    publish = fl.SplitItem(content=fl.PublishPanel(
        title='joint_trajectory', config=fl.PublishConfig(
            topic_name=_topic(namespace, 'joint_trajectory'),
            datatype='trajectory_msgs/msg/JointTrajectory', value=json.dumps(template),
            button_text='Publish joint_trajectory', advanced_view=True)))
    return _arrange(plots, [publish, _clear_faults(namespace)], namespace)


def layout_file(hand: Description) -> str:
    """The shipped layout of a description, under config/foxglove/."""
    return f'{Path(hand.source).stem}.json' if hand.labelled else 'vsa_joint.json'


def layout_json(namespace: str = 'vsa', hand: Description | None = None) -> str:
    """The layout (of the joint, or of `hand`) as the indented JSON file Foxglove imports."""
    layout = joint_layout(namespace) if hand is None else description_layout(hand, namespace)
    return json.dumps(json.loads(layout.to_json()), indent=2, ensure_ascii=False) + '\n'


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description='write the Foxglove layout of a joint or '
                                     'of a description')
    parser.add_argument('--namespace', help="default: the description's (vsa for the joint)")
    parser.add_argument('--description', help='finger, hand or a description file')
    args = parser.parse_args(argv)
    hand = None
    if args.description:
        from vsa_ros.description.description import description_path, load_description
        hand = load_description(description_path(args.description))
    namespace = args.namespace if args.namespace is not None else \
        (hand.namespace if hand else 'vsa')
    sys.stdout.write(layout_json(namespace, hand))
    return 0


if __name__ == '__main__':
    sys.exit(main())

"""The Foxglove layout of one joint (config/foxglove/vsa_joint.json is its output).

Four plots (commanded vs estimated vs true stiffness; commanded vs measured vs true
position; torque estimate vs true torque; lever angles), the diagnostics panels, a Publish
panel per setpoint and a button for clear_faults. ``python -m vsa_ros.live.layout
--namespace NS`` writes the layout of a joint in another namespace.
"""

from __future__ import annotations

import argparse
import json
import sys

import foxglove.layouts as fl

__all__ = ['PLOTS', 'PUBLISH', 'joint_layout', 'layout_json']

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


def joint_layout(namespace: str = 'vsa') -> fl.Layout:
    """The layout for the joint in `namespace`."""
    plots = [fl.SplitItem(content=fl.PlotPanel(title=title, config=fl.PlotConfig(
        paths=[fl.PlotSeries(value=f'{_topic(namespace, topic)}.{path}', label=label)
               for label, topic, path in series],
        show_legend=True, legend_display='top', time_window_mode='sliding',
        following_view_width=10.0)))
        for title, series in PLOTS.items()]
    controls = [fl.SplitItem(content=fl.PublishPanel(
        title=f'{topic}', config=fl.PublishConfig(
            topic_name=_topic(namespace, topic), datatype=msgtype, value=value,
            button_text=f'Publish {topic}', advanced_view=True)))
        for topic, msgtype, value in PUBLISH]
    controls.append(fl.SplitItem(content=fl.ServiceCallPanel(
        title='clear_faults', config=fl.ServiceCallConfig(
            service_name=_topic(namespace, 'clear_faults'), request_payload='{}',
            button_text='Clear faults'))))
    side = [fl.SplitItem(proportion=2, content=fl.DiagnosticsSummaryPanel(
        title='Diagnostics', config=fl.DiagnosticsSummaryConfig(
            topic_to_render='/diagnostics', sort_by_level=True))),
        fl.SplitItem(proportion=3, content=fl.SplitContainer(direction='column',
                                                             items=controls))]
    return fl.Layout(content=fl.SplitContainer(direction='row', items=[
        fl.SplitItem(proportion=3, content=fl.SplitContainer(direction='column', items=plots)),
        fl.SplitItem(proportion=1, content=fl.SplitContainer(direction='column',
                                                             items=side))]))


def layout_json(namespace: str = 'vsa') -> str:
    """The layout as the indented JSON file Foxglove imports."""
    return json.dumps(json.loads(joint_layout(namespace).to_json()), indent=2,
                      ensure_ascii=False) + '\n'


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description='write the Foxglove layout of a joint')
    parser.add_argument('--namespace', default='vsa')
    args = parser.parse_args(argv)
    sys.stdout.write(layout_json(args.namespace))
    return 0


if __name__ == '__main__':
    sys.exit(main())

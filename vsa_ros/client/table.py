"""Text for ``vsa-ctl watch`` and ``vsa-ctl status`` from plain values."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
import math

__all__ = ['watch_table', 'description_table', 'status_lines', 'LEVELS']

LEVELS = {0: 'OK', 1: 'WARN', 2: 'ERROR', 3: 'STALE'}


def _number(value: object, digits: int = 4) -> str:
    if value is None:
        return '—'
    try:
        x = float(value)
    except (TypeError, ValueError):
        return str(value)
    return 'nan' if math.isnan(x) else f'{x:.{digits}f}'


def watch_table(namespace: str, values: Mapping[str, object]) -> str:
    """The live table: mode, setpoints, estimates, lever/joint angles, motor angles."""
    rows = [
        ('mode', values.get('mode', '—')),
        ('stiffness applied / estimated [N*m/rad]',
         f'{_number(values.get("stiffness_applied"))} / '
         f'{_number(values.get("stiffness_estimate"))}'),
        ('position applied / measured [rad]',
         f'{_number(values.get("position_applied"))} / {_number(values.get("finger_joint"))}'),
        ('torque estimate [N*m]', _number(values.get('torque_estimate'), 5)),
        ('lever upper / lower [rad]',
         f'{_number(values.get("lever_upper"))} / {_number(values.get("lever_lower"))}'),
        ('motor upper / lower [rad]',
         f'{_number(values.get("motor_upper"))} / {_number(values.get("motor_lower"))}'),
        ('trajectory', values.get('trajectory', '—')),
    ]
    width = max(len(r[0]) for r in rows)
    return '\n'.join([f'joint {namespace}'] + [f'  {k:<{width}}  {v}' for k, v in rows])


def description_table(namespace: str, description, values: Mapping[str, object]) -> str:
    """The live table of a description's nodes: a row per joint (measured position,
    stiffness and torque estimates, its levers), each finger's mode, the trajectory."""
    lines = [f'{namespace}: {len(description.joint_names)} joint(s) of '
             f'{description.source}',
             f'  {"joint":<14} {"position [rad]":>14} {"K est [N*m/rad]":>16} '
             f'{"torque est [N*m]":>17} {"levers [rad]":>16}']
    for finger in description.fingers:
        lines.append(f'  {finger.name}: {values.get(f"{finger.name}.mode") or "—"}')
        levers = finger.lever_names
        for i, joint in enumerate(finger.joint_names):
            upper, lower = levers[2 * i], levers[2 * i + 1]
            lines.append(
                f'  {joint:<14} {_number(values.get(joint)):>14} '
                f'{_number(values.get(f"{joint}.stiffness_estimate")):>16} '
                f'{_number(values.get(f"{joint}.torque_estimate"), 5):>17} '
                f'{_number(values.get(upper), 3):>7} / {_number(values.get(lower), 3)}')
    lines.append(f'  trajectory: {values.get("trajectory", "—")}')
    return '\n'.join(lines)


def status_lines(statuses: Iterable[tuple[str, int, str]]) -> tuple[list[str], int]:
    """One line per diagnostic status (name, level, message), worst level first; and the
    worst level (the exit code of ``vsa-ctl status``)."""
    items = sorted(statuses, key=lambda s: (-s[1], s[0]))
    lines = [f'{LEVELS.get(level, str(level)):5s} {name}: {message}'
             for name, level, message in items]
    return lines, max((s[1] for s in items), default=0)

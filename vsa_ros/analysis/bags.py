"""Read a recorded stiffness run back from its bag alone (rosbags Reader, no ROS)."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Reader
from rosbags.typesys import get_typestore, Stores
import yaml

__all__ = ['RunData', 'StepData', 'read_run', 'AnalysisError']

_TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


class AnalysisError(ValueError):
    """A bag that cannot be analysed (names the bag and what is missing)."""


@dataclasses.dataclass(frozen=True)
class StepData:
    """One load step: the hung load and the joint angle measured while it hung."""

    index: int
    mass_kg: float
    arm_m: float
    torque_nm: float
    position_rad: float          # mean joint_states finger_joint over the window
    position_std_rad: float
    samples: int


@dataclasses.dataclass(frozen=True)
class RunData:
    bag: Path
    settings: dict[str, str]
    steps: tuple[StepData, ...]

    def setting(self, key: str) -> float:
        try:
            return float(self.settings[key])
        except (KeyError, ValueError) as exc:
            raise AnalysisError(f'{self.bag}: metadata has no number {key!r}') from exc

    @property
    def deflections_rad(self) -> np.ndarray:
        q = np.array([s.position_rad for s in self.steps])
        return q - q[0]

    @property
    def torques_nm(self) -> np.ndarray:
        t = np.array([s.torque_nm for s in self.steps])
        return t - t[0]


def _custom_data(bag: Path) -> dict[str, str]:
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text(encoding='utf-8'))
    return dict(meta['rosbag2_bagfile_information'].get('custom_data') or {})


def read_run(bag: str | Path) -> RunData:
    """Settings, load steps and measured joint angles of one stiffness run.

    Raises:
        AnalysisError: no metadata, no experiment/step or joint_states messages.
    """
    bag = Path(bag)
    if not (bag / 'metadata.yaml').is_file():
        raise AnalysisError(f'{bag}: no metadata.yaml (an unclosed bag? try vsa-bag repair)')
    settings = _custom_data(bag)
    records, angles = [], []
    with Reader(bag) as reader:
        wanted = [c for c in reader.connections
                  if c.topic.endswith('/experiment/step') or c.topic.endswith('/joint_states')]
        for connection, stamp, data in reader.messages(connections=wanted):
            msg = _TYPESTORE.deserialize_cdr(data, connection.msgtype)
            if connection.topic.endswith('/experiment/step'):
                records.append(json.loads(msg.data))
            elif 'finger_joint' in msg.name:
                angles.append((stamp, msg.position[list(msg.name).index('finger_joint')]))
    if not records:
        raise AnalysisError(f'{bag}: no experiment/step messages (not a stiffness run)')
    if not angles:
        raise AnalysisError(f'{bag}: no joint_states messages')
    stamps = np.array([a[0] for a in angles])
    positions = np.array([a[1] for a in angles])
    steps = []
    for rec in sorted(records, key=lambda r: r['index']):
        window = (stamps >= rec['window_start_ns']) & (stamps <= rec['window_end_ns']) \
            & np.isfinite(positions)
        if not window.any():
            raise AnalysisError(f'{bag}: no valid joint angle during step {rec["index"]}')
        steps.append(StepData(rec['index'], rec['mass_kg'], rec['arm_m'], rec['torque_nm'],
                              float(positions[window].mean()), float(positions[window].std()),
                              int(window.sum())))
    return RunData(bag, settings, tuple(steps))

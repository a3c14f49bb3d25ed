"""Read a recorded stiffness run back from its bag alone (rosbags Reader, no ROS)."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Reader
from rosbags.typesys import get_typestore, Stores
import yaml

from vsa_ros.description.description import JointChannels

__all__ = ['RunData', 'StepData', 'read_run', 'AnalysisError', 'Series', 'DynamicRun',
           'read_dynamic_run', 'protocol_of']

_TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


class AnalysisError(ValueError):
    """A bag that cannot be analysed (names the bag and what is missing)."""


@dataclasses.dataclass(frozen=True)
class StepData:
    """One load step: the hung load and what was measured while it hung (means over the
    step's window; NaN where the bag has no such signal)."""

    index: int
    mass_kg: float
    arm_m: float
    torque_nm: float
    position_rad: float          # joint_states: the joint's angle (finger_joint)
    position_std_rad: float
    samples: int
    branch: str = 'loading'      # or 'unloading': the load shrank into this step
    lever_upper_rad: float = float('nan')     # joint_states
    lever_lower_rad: float = float('nan')
    motor_upper_rad: float = float('nan')     # motor_states (encoders)
    motor_lower_rad: float = float('nan')
    #: Every joint_states and motor_states name's mean over the window (a joint of a
    #: coupled description: the whole finger's state).
    state: dict[str, float] = dataclasses.field(default_factory=dict)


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


#: Signals averaged per load step (JointChannels fields: joint_states and motor_states
#: names), in StepData order.
_STEP_SIGNALS = ('joint', 'lever_upper', 'lever_lower', 'motor_upper', 'motor_lower')


#: The protocol a stiffness run's bag names (a bag without one is older: taken as one).
STIFFNESS_PROTOCOL = 'vsa-experiment stiffness'
#: The dynamic experiments' protocols.
DYNAMIC_PROTOCOLS = ('vsa-experiment frequency-response', 'vsa-experiment step-load',
                     'vsa-experiment track')
#: What every experiment/step record of a stiffness run has.
_STEP_KEYS = ('index', 'mass_kg', 'arm_m', 'torque_nm', 'window_start_ns', 'window_end_ns')


def _custom_data(bag: Path) -> dict[str, str]:
    """The settings a bag's metadata keeps.

    Raises:
        AnalysisError: no metadata.yaml, or one that is not rosbag2's.
    """
    if not (bag / 'metadata.yaml').is_file():
        raise AnalysisError(f'{bag}: no metadata.yaml: not a bag (or an unclosed one: try '
                            'vsa-bag repair)')
    try:
        meta = yaml.safe_load((bag / 'metadata.yaml').read_text(encoding='utf-8'))
        return dict(meta['rosbag2_bagfile_information'].get('custom_data') or {})
    except (yaml.YAMLError, UnicodeDecodeError, TypeError, KeyError, AttributeError) as exc:
        raise AnalysisError(f'{bag}: metadata.yaml is not a rosbag2 description '
                            f'({type(exc).__name__}: {exc})') from exc


def _messages(bag: Path, suffixes: tuple[str, ...]):
    """(topic, receipt stamp [ns], message) of the topics ending in `suffixes`.

    Raises:
        AnalysisError: a bag rosbags cannot read (empty, truncated, another format).
    """
    from rosbags.rosbag2 import ReaderError
    try:
        with Reader(bag) as reader:
            wanted = [c for c in reader.connections if c.topic.endswith(suffixes)]
            for connection, stamp, data in reader.messages(connections=wanted):
                yield connection.topic, stamp, _TYPESTORE.deserialize_cdr(data,
                                                                          connection.msgtype)
    except (ReaderError, OSError, ValueError, KeyError) as exc:
        raise AnalysisError(f'{bag}: cannot read it ({type(exc).__name__}: {exc}): empty, '
                            'truncated or not a rosbag2 bag (vsa-bag check says more)') from exc


def _record(bag: Path, text: str) -> dict:
    """One experiment/step record."""
    try:
        record = json.loads(text)
    except ValueError as exc:
        raise AnalysisError(f'{bag}: an experiment/step record is not JSON: {text[:60]!r}') \
            from exc
    if not isinstance(record, dict):
        raise AnalysisError(f'{bag}: an experiment/step record is not an object: {text[:60]!r}')
    return record


def protocol_of(bag: str | Path) -> str:
    """The `protocol` setting in a bag's metadata ('' when none or no bag)."""
    try:
        return _custom_data(Path(bag)).get('protocol', '')
    except AnalysisError:
        return ''


def read_run(bag: str | Path) -> RunData:
    """Settings, load steps and measured joint angles of one stiffness run.

    Raises:
        AnalysisError: not a readable bag, another experiment's (its protocol, or step
            records without a stiffness run's keys), no experiment/step or joint_states
            messages.
    """
    bag = Path(bag)
    settings = _custom_data(bag)
    protocol = settings.get('protocol', STIFFNESS_PROTOCOL)
    if protocol != STIFFNESS_PROTOCOL:
        raise AnalysisError(f'{bag}: a {protocol!r} run, not a stiffness run')
    channels = JointChannels.from_settings(settings)
    records: list[dict] = []
    columns: dict[str, list[tuple[int, float]]] = {}            # every name's samples
    for topic, stamp, msg in _messages(bag, ('/experiment/step', '/joint_states',
                                             '/motor_states')):
        if topic.endswith('/experiment/step'):
            records.append(_record(bag, msg.data))
            continue
        names = list(msg.name)
        if len(msg.position) == len(names):
            for name, value in zip(names, msg.position, strict=True):
                columns.setdefault(name, []).append((stamp, float(value)))
    if not records:
        raise AnalysisError(f'{bag}: no experiment/step messages (not a stiffness run)')
    missing = sorted({k for r in records for k in _STEP_KEYS if k not in r})
    if missing:
        raise AnalysisError(f'{bag}: experiment/step records without {missing}: not a '
                            'stiffness run')
    if not columns.get(channels.joint):
        raise AnalysisError(f'{bag}: no joint_states messages of {channels.joint}')
    series = {name: (np.array([r[0] for r in rows]), np.array([r[1] for r in rows]))
              for name, rows in columns.items()}
    steps = []
    for rec in sorted(records, key=lambda r: r['index']):
        means = {}
        for name, (stamps, values) in series.items():
            window = (stamps >= rec['window_start_ns']) & (stamps <= rec['window_end_ns']) \
                & np.isfinite(values)
            means[name] = (float(values[window].mean()) if window.any() else float('nan'),
                           float(values[window].std()) if window.any() else float('nan'),
                           int(window.sum()))
        q_mean, q_std, count = means[channels.joint]
        if count == 0:
            raise AnalysisError(f'{bag}: no valid joint angle during step {rec["index"]}')
        own = [means.get(getattr(channels, n), (float('nan'),))[0] for n in _STEP_SIGNALS[1:]]
        steps.append(StepData(rec['index'], rec['mass_kg'], rec['arm_m'], rec['torque_nm'],
                              q_mean, q_std, count, rec.get('branch', 'loading'), *own,
                              {name: m[0] for name, m in means.items()}))
    return RunData(bag, settings, tuple(steps))


@dataclasses.dataclass(frozen=True)
class Series:
    """Samples of one signal: times [s] (header stamps where the message has one, else
    the recording time) and values."""

    t_s: np.ndarray
    values: np.ndarray


@dataclasses.dataclass(frozen=True)
class DynamicRun:
    """A dynamic experiment's bag: settings, its experiment/step records, and signals."""

    bag: Path
    settings: dict[str, str]
    steps: tuple[dict, ...]
    signals: dict[str, Series]

    def setting(self, key: str) -> float:
        try:
            return float(self.settings[key])
        except (KeyError, ValueError) as exc:
            raise AnalysisError(f'{self.bag}: metadata has no number {key!r}') from exc

    def signal(self, name: str) -> Series:
        if name not in self.signals or not self.signals[name].t_s.size:
            raise AnalysisError(f'{self.bag}: no {name} samples')
        return self.signals[name]


def _signals(c: JointChannels) -> dict[str, tuple[str, str | None, str, bool]]:
    """signal name -> (topic suffix, joint name or None for Float64, field, timed by
    receipt), for the joint `c` names. Float64 has no header: its time is when the
    recorder got it. `k_desired_received` is the desired stiffness on that same time base,
    so that a recorder running behind (a busy machine) shifts both alike instead of
    skewing one against the other."""
    k = f'{c.joint}_stiffness'
    return {
        'q_truth': ('/sim/ground_truth', c.joint, 'position', False),
        'torque_applied': ('/sim/ground_truth', c.joint, 'effort', False),
        'q_measured': ('/joint_states', c.joint, 'position', False),
        'q_desired': ('/trajectory_desired', c.joint, 'position', False),
        'k_desired': ('/trajectory_desired', k, 'position', False),
        'k_desired_received': ('/trajectory_desired', k, 'position', True),
        'k_truth': ('/' + c.topic('sim/stiffness'), None, 'data', True),
        'k_estimate': ('/' + c.topic('stiffness_estimate'), None, 'data', True),
    }


def read_dynamic_run(bag: str | Path) -> DynamicRun:
    """Settings, step records and the signals (`_signals`) of one dynamic run.

    Raises:
        AnalysisError: no metadata or no experiment/step records.
    """
    bag = Path(bag)
    settings = _custom_data(bag)
    if settings.get('protocol') not in DYNAMIC_PROTOCOLS:
        raise AnalysisError(f'{bag}: a {settings.get("protocol", "stiffness")!r} run, not a '
                            'dynamic experiment')
    signals_of = _signals(JointChannels.from_settings(settings))
    records: list[dict] = []
    samples: dict[str, list[tuple[float, float]]] = {name: [] for name in signals_of}
    suffixes = tuple({s[0] for s in signals_of.values()} | {'/experiment/step'})
    for topic, stamp, msg in _messages(bag, suffixes):
        if topic.endswith('/experiment/step'):
            records.append(_record(bag, msg.data))
            continue
        for name, (suffix, joint, field, by_receipt) in signals_of.items():
            if not topic.endswith(suffix):
                continue
            if joint is None:
                samples[name].append((stamp * 1e-9, float(msg.data)))
                continue
            names, values = list(msg.name), getattr(msg, field)
            if joint in names and len(values) == len(names):
                t = stamp * 1e-9 if by_receipt else \
                    msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
                samples[name].append((t, float(values[names.index(joint)])))
    if not records:
        raise AnalysisError(f'{bag}: no experiment/step messages')
    signals = {}
    for name, rows in samples.items():
        rows.sort()
        arr = np.array(rows, float).reshape(-1, 2)
        signals[name] = Series(arr[:, 0], arr[:, 1])
    return DynamicRun(bag, settings, tuple(records), signals)

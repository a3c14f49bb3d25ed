"""A copy of a description in which some joints have mechanisms (and radii) of their own:
a perturbed truth for the sim, or a calibrated description for the commander. No ROS."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import yaml

from vsa_ros.description.description import description_path, load_description, mechanism_file

__all__ = ['write_variant']


def write_variant(out: Path, description: str | Path,
                  joints: Mapping[str, Mapping[str, float]]) -> Path:
    """`out`: `description` with each joint of `joints` given a mechanism file of its own
    beside it (`<out stem>_<joint>.yaml`: its mechanism file with the dotted values given,
    e.g. ``scale.spring_rate_n_per_mm``) and, with ``joint.radius_m``, its radius. The
    other mechanisms are referenced where they are. Returns `out`.

    Raises:
        ValueError: a joint the description does not have.
    """
    source = description_path(description)
    hand = load_description(source)
    raw = yaml.safe_load(source.read_text(encoding='utf-8'))
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    entries = {name: (spec, raw['fingers'][finger.name]['joints'][i])
               for finger in hand.fingers
               for i, (spec, name) in enumerate(zip(finger.joints, finger.joint_names,
                                                    strict=True))}
    raw['mechanisms'] = {name: str(mechanism_file(hand, name)) for name in hand.mechanisms}
    for joint, values in joints.items():
        if joint not in entries:
            raise ValueError(f'{joint!r} is not a joint of {source} ({list(entries)})')
        spec, entry = entries[joint]
        mechanism = yaml.safe_load(Path(raw['mechanisms'][spec.mechanism]).read_text(
            encoding='utf-8'))
        params = next(iter(mechanism.values()))['ros__parameters']
        for key, value in values.items():
            if key == 'joint.radius_m':
                entry['radius_m'] = float(value)
                continue
            group, _, name = key.partition('.')
            params.setdefault(group, {})[name] = float(value)
        path = out.with_name(f'{out.stem}_{joint}.yaml')
        path.write_text(yaml.safe_dump(mechanism), encoding='utf-8')
        raw['mechanisms'][path.stem] = str(path.resolve())
        entry['mechanism'] = path.stem
    out.write_text(yaml.safe_dump(raw, sort_keys=False), encoding='utf-8')
    return out

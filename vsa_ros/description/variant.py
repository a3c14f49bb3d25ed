"""A copy of a description in which some joints have mechanisms (and radii) of their own:
a perturbed truth for the sim, or a calibrated description for the commander. No ROS."""

from __future__ import annotations

from collections.abc import Mapping
import copy
from pathlib import Path

from vsa_ros.description.description import description_path, load_description, mechanism_file
from vsa_ros.yaml_files import round_trip_load, round_trip_write

__all__ = ['write_variant']


def write_variant(out: Path, description: str | Path,
                  joints: Mapping[str, Mapping[str, float]]) -> Path:
    """`out`: `description` with each joint of `joints` given a mechanism file of its own
    beside it (`<out stem>_<joint>.yaml`: its mechanism file with the dotted values given,
    e.g. ``scale.spring_rate_n_per_mm``) and, with ``joint.radius_m``, its radius. The
    other mechanisms are referenced where they are. Both files keep the comments and the
    order of the ones they copy (a person keeps them). Returns `out`.

    Raises:
        ValueError: a joint the description does not have.
    """
    source = description_path(description)
    hand = load_description(source)
    raw = round_trip_load(source)
    for finger in raw['fingers'].values():   # a joint list shared by an alias (&, *): each
        finger['joints'] = copy.deepcopy(finger['joints'])  # finger's own, as it changes
    out = Path(out)
    entries = {name: (spec, raw['fingers'][finger.name]['joints'][i])
               for finger in hand.fingers
               for i, (spec, name) in enumerate(zip(finger.joints, finger.joint_names,
                                                    strict=True))}
    for name in hand.mechanisms:
        raw['mechanisms'][name] = str(mechanism_file(hand, name))
    loaded: dict = {}
    for joint, values in joints.items():
        if joint not in entries:
            raise ValueError(f'{joint!r} is not a joint of {source} ({list(entries)})')
        spec, entry = entries[joint]
        source_file = Path(raw['mechanisms'][spec.mechanism])
        if source_file not in loaded:
            loaded[source_file] = round_trip_load(source_file)
        mechanism = copy.deepcopy(loaded[source_file])
        params = next(iter(mechanism.values()))['ros__parameters']
        for key, value in values.items():
            if key == 'joint.radius_m':
                entry['radius_m'] = float(value)
                continue
            group, _, name = key.partition('.')
            params.setdefault(group, {})[name] = float(value)
        path = round_trip_write(mechanism, out.with_name(f'{out.stem}_{joint}.yaml'),
                                f'{joint} of {out.name}: {", ".join(values)} changed')
        raw['mechanisms'][path.stem] = str(path.resolve())
        entry['mechanism'] = path.stem
    return round_trip_write(raw, out, f'{source} with the mechanisms of '
                            f'{", ".join(joints) or "none"} of their own')

"""Parameter files that make the simulated joint differ from what is believed (model error).

`write_truth_files` writes a true mechanism file (config/mechanism.yaml changed by amounts
a user would meet) and a sim_plant parameter file pointing at it, with the true friction.
Pass the latter with ``--params-file`` (vsa-bringup) or ``--params`` (vsa-experiment): the
plant then runs the changed mechanism while the commander and the analysis keep believing
mechanism.yaml (or whatever calibrated.yaml is loaded after it). No ROS.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from vsa_ros.paths import config_file

__all__ = ['write_truth_files', 'write_truth_description']


def write_truth_files(directory: Path, *, spring_rate_scale: float = 1.0,
                      pretension_offset_mm: float = 0.0, joint_radius_scale: float = 1.0,
                      cable_constant_scale: float = 1.0, coulomb_nm: float | None = None,
                      tension_ratio: float | None = None) -> Path:
    """(true_mechanism.yaml, sim_truth.yaml) in `directory`; returns sim_truth.yaml."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    mechanism = yaml.safe_load(config_file('mechanism.yaml').read_text(encoding='utf-8'))
    p = mechanism['/**']['ros__parameters']
    p['scale']['spring_rate_n_per_mm'] *= spring_rate_scale
    p['mechanism']['pretension'] += pretension_offset_mm / p['scale']['unit_length_mm']
    p['mechanism']['cable_constant'] *= cable_constant_scale
    p['joint']['radius_m'] *= joint_radius_scale
    true_mechanism = directory / 'true_mechanism.yaml'
    true_mechanism.write_text(yaml.safe_dump(mechanism), encoding='utf-8')
    sim: dict = {'truth_file': str(true_mechanism)}
    dynamics = {k: v for k, v in (('coulomb_nm', coulomb_nm), ('slot_friction', tension_ratio))
                if v is not None}
    if dynamics:
        sim['dynamics'] = dynamics
    path = directory / 'sim_truth.yaml'
    path.write_text(yaml.safe_dump({'/**/sim_plant': {'ros__parameters': sim}}),
                    encoding='utf-8')
    return path


def write_truth_description(directory: Path, description: str | Path = 'hand',
                            changes: dict[str, dict[str, float]] | None = None) -> Path:
    """A true copy of a description (for hand_sim's `truth_file`): each joint named in
    `changes` gets a mechanism file of its own, its spring rate, cable constant and joint
    radius scaled and its pretension moved, as `write_truth_files` does for the single
    joint (keys: spring_rate_scale, pretension_offset_mm, cable_constant_scale,
    joint_radius_scale). Returns the description file, written in `directory`.

    Raises:
        ValueError: a joint or key it does not have.
    """
    from vsa_ros.description.description import description_path
    from vsa_ros.description.variant import write_variant
    from vsa_ros.model.build import model_from_file
    keys = {'spring_rate_scale', 'pretension_offset_mm', 'cable_constant_scale',
            'joint_radius_scale'}
    hand = model_from_file(description_path(description))
    values = {}
    for joint, change in (changes or {}).items():
        if joint not in hand.joint_names:
            raise ValueError(f'changes: {joint!r} is not a joint of {description} '
                             f'({hand.joint_names})')
        if set(change) - keys:
            raise ValueError(f'changes.{joint}: {sorted(set(change) - keys)} unknown '
                             f'(known: {sorted(keys)})')
        model = hand.joints[hand.joint_names.index(joint)]
        scale = model.curve.scale
        geometry = model.curve.geometry
        values[joint] = {
            'scale.spring_rate_n_per_mm': scale.spring_rate_n_per_mm
            * change.get('spring_rate_scale', 1.0),
            'mechanism.pretension': geometry.pretension
            + change.get('pretension_offset_mm', 0.0) / scale.unit_length_mm,
            'mechanism.cable_constant': geometry.cable_constant
            * change.get('cable_constant_scale', 1.0),
            'joint.radius_m': model.joint_radius_m * change.get('joint_radius_scale', 1.0)}
    stem = description_path(description).stem
    return write_variant(Path(directory) / f'true_{stem}.yaml', description, values)

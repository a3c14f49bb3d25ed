"""calibrated.yaml: the fitted keys only, as a ROS parameter file loaded after mechanism.yaml
(``--params-file config/mechanism.yaml --params-file calibrated.yaml``), each value with a
comment giving its uncertainty. Potentiometer offsets go into the pot_sensor section as
corrected two-point calibrations (angle_a_rad, angle_b_rad of its pot_sensor.yaml).
"""

from __future__ import annotations

from pathlib import Path

import yaml

from vsa_ros.calibration.fit import Calibration

__all__ = ['overlay_text', 'write_overlay', 'json_summary', 'float_literal']

_POT_CHANNELS = ('lever_upper', 'lever_lower', 'finger_joint')


def float_literal(value: float) -> str:
    """`value` to 6 significant digits as a literal that stays a float for ROS and for
    PyYAML alike: ``1.0`` (``1`` would be an INTEGER, which a DOUBLE parameter refuses),
    ``1.0e-07`` (PyYAML reads ``1e-07`` as a string)."""
    text = f'{float(value):.6g}'
    if not any(c in text for c in '.ein'):         # e: exponent; i, n: inf, nan
        return text + '.0'
    mantissa, e, exponent = text.partition('e')
    if e and '.' not in mantissa:
        return f'{mantissa}.0e{exponent}'
    return text


def _pot_calibration(path: Path) -> dict[str, dict[str, float]]:
    data = yaml.safe_load(Path(path).read_text(encoding='utf-8')) or {}
    for block in data.values():
        params = (block or {}).get('ros__parameters') or {}
        if all(ch in params for ch in _POT_CHANNELS):
            return {ch: params[ch] for ch in _POT_CHANNELS}
    raise ValueError(f'{path}: no pot_sensor channels {list(_POT_CHANNELS)}')


def overlay_text(cal: Calibration, sources: str, pot_sensor_yaml: Path | None = None) -> str:
    """The overlay file's text (YAML with comments)."""
    groups: dict[str, list[str]] = {}
    for key, (value, std) in cal.fitted.items():
        if key.startswith('pot.'):
            continue
        group, name = key.split('.', 1)
        boot = cal.bootstrap_std.get(key, float('nan'))
        note = f'  # +- {cal.sigma[key]:.3g} (1 sigma; Jacobian {std:.3g}' + (
            f', bootstrap {boot:.3g})' if boot == boot else ')')
        groups.setdefault(group, []).append(f'      {name}: {float_literal(value)}{note}')
    for key, value in cal.at_bound.items():
        group, name = key.split('.', 1)
        groups.setdefault(group, []).append(f'      {name}: {float_literal(value)}  # at the '
                                            'bound of its range: the data want it there')
    lines = ['# vsa-calibrate: fitted to ' + sources,
             '# Load after mechanism.yaml: --params-file config/mechanism.yaml '
             '--params-file calibrated.yaml',
             f'# RMS torque residual {cal.rms_before.get("torque", float("nan")):.3g} -> '
             f'{cal.rms_after.get("torque", float("nan")):.3g} N*m',
             '# Not identifiable from these runs (left as they were): '
             + (', '.join(sorted(cal.unidentifiable)) or 'none'),
             '/**:', '  ros__parameters:']
    for group, entries in groups.items():
        lines.append(f'    {group}:')
        lines += entries
    offsets = {k: v for k, v in cal.fitted.items() if k.startswith('pot.')}
    if offsets and pot_sensor_yaml is not None:
        current = _pot_calibration(pot_sensor_yaml)
        lines += ['/**/pot_sensor:', '  ros__parameters:']
        for ch in _POT_CHANNELS:
            key = f'pot.{ch}_offset_rad'
            if key not in offsets:
                continue
            offset, std = offsets[key]
            a = float(current[ch]['angle_a_rad']) - offset
            b = float(current[ch]['angle_b_rad']) - offset
            lines.append(f'    {ch}: {{angle_a_rad: {float_literal(a)}, '
                         f'angle_b_rad: {float_literal(b)}}}'
                         f'  # offset {offset:+.4g} +- {std:.2g} rad removed')
    return '\n'.join(lines) + '\n'


def write_overlay(cal: Calibration, path: Path, sources: str,
                  pot_sensor_yaml: Path | None = None) -> Path:
    path = Path(path)
    path.write_text(overlay_text(cal, sources, pot_sensor_yaml), encoding='utf-8')
    return path


def json_summary(cal: Calibration) -> dict[str, object]:
    """The ``--json`` object: {key: {value, std (`Calibration.sigma`), std_jacobian,
    std_bootstrap}}, RMS torque residuals, unidentifiable, at_bound {key: value}."""
    out: dict[str, object] = {
        k: {'value': v, 'std': cal.sigma[k], 'std_jacobian': s,
            'std_bootstrap': cal.bootstrap_std.get(k, float('nan'))}
        for k, (v, s) in cal.fitted.items()}
    out['rms_residual_before'] = cal.rms_before.get('torque', float('nan'))
    out['rms_residual_after'] = cal.rms_after.get('torque', float('nan'))
    out['unidentifiable'] = sorted(cal.unidentifiable)
    out['at_bound'] = dict(cal.at_bound)
    return out

"""ADC sources that need no ROS: Linux IIO sysfs channels."""

from __future__ import annotations

from pathlib import Path

__all__ = ['IioChannel', 'SensorReadError']


class SensorReadError(OSError):
    """An ADC channel could not be read (names the file)."""


class IioChannel:
    """One Linux IIO voltage channel: ``in_voltage<N>_raw`` × scale [mV/count] / 1000.

    Args:
        device_dir: e.g. ``/sys/bus/iio/devices/iio:device0``.
        index: the N of ``in_voltage<N>_raw``.

    The scale is read from ``in_voltage<N>_scale`` or, failing that, the shared
    ``in_voltage_scale`` (the kernel's IIO ABI gives it in millivolts per count).
    """

    def __init__(self, device_dir: str | Path, index: int) -> None:
        self._raw = Path(device_dir) / f'in_voltage{index}_raw'
        own = Path(device_dir) / f'in_voltage{index}_scale'
        scale_file = own if own.exists() else Path(device_dir) / 'in_voltage_scale'
        self._scale_mv = float(self._read(scale_file))

    def read(self) -> float:
        """One reading in volts.

        Raises:
            SensorReadError: the file is missing or does not hold a number.
        """
        return float(self._read(self._raw)) * self._scale_mv / 1000.0

    @staticmethod
    def _read(path: Path) -> str:
        try:
            text = path.read_text(encoding='ascii').strip()
            float(text)
            return text
        except (OSError, ValueError) as exc:
            raise SensorReadError(f'{path}: cannot read an ADC value ({exc})') from exc

"""Where the package's shared files (config, msg_docs) are, installed or in a checkout."""

from __future__ import annotations

import os
from pathlib import Path
import sys

__all__ = ['share_dir', 'config_file']

PACKAGE = 'vsa_ros'


def share_dir() -> Path:
    """``share/vsa_ros`` of the install (ament index first), else the source checkout."""
    for prefix in [*filter(None, os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep)),
                   sys.prefix]:
        candidate = Path(prefix) / 'share' / PACKAGE
        if (candidate / 'config').is_dir():
            return candidate
    return Path(__file__).resolve().parents[1]


def config_file(name: str) -> Path:
    """A file under config/ (e.g. ``mechanism.yaml``).

    Raises:
        FileNotFoundError: it is not there.
    """
    path = share_dir() / 'config' / name
    if not path.is_file():
        raise FileNotFoundError(f'{path}: no such configuration file')
    return path

"""Which description a node builds from (`hand_file`, `routing`): every description node
declares these first."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from vsa_ros.params import ParameterError, ParamSpec, Value

__all__ = ['DESCRIPTION_PARAMS', 'hand_file_values', 'description_of_values']

#: The description and its routing (msg_docs/hand.md).
DESCRIPTION_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec('hand_file', '', "the description ('': the node's own, config/joint.yaml or "
              "config/hand.yaml)"),
    ParamSpec('routing', '', "cable routing of hand_file to use ('': the file's own)"),
)


def hand_file_values(values: Mapping[str, Value], default: str = 'hand.yaml'
                     ) -> tuple[Path, str]:
    """(description path, routing) of DESCRIPTION_PARAMS values (hand_file '': `default` of
    the installed config/).

    Raises:
        ParameterError: hand_file does not exist.
    """
    from vsa_ros.paths import config_file
    name = str(values['hand_file'])
    path = Path(name) if name else config_file(default)
    if not path.is_file():
        raise ParameterError('hand_file', name, 'no such file')
    return path, str(values['routing'])


def description_of_values(values: Mapping[str, Value], default: str = 'hand.yaml'):
    """The description of DESCRIPTION_PARAMS values (hand_file '': `default` in config/).

    Raises:
        ParameterError: naming hand_file/routing and the entry that is wrong.
    """
    from vsa_ros.description.description import load_description
    from vsa_ros.model.errors import ModelError
    path, routing = hand_file_values(values, default)
    try:
        return load_description(path, routing)
    except ModelError as exc:
        name = 'routing' if exc.field == 'routing' else 'hand_file'
        raise ParameterError(name, values[name] or str(path), str(exc)) from exc

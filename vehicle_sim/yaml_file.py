"""Reading the YAML files users write (scenarios, vehicle params files): strict, pure.

``yaml.safe_load`` silently keeps the last of two equal keys and a file that is not UTF-8 raises
UnicodeDecodeError; here both are errors of the caller's type naming the file (and the line).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from yaml.constructor import ConstructorError
from yaml.nodes import MappingNode

from .errors import VehicleSimError
from .input_files import regular_file


class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that refuses a key appearing twice in one mapping."""

    # PyYAML calls it with deep positional: the override keeps its signature.
    def construct_mapping(self, node: MappingNode, deep: bool = False) -> dict[Any, Any]:  # noqa: FBT001, FBT002
        first_line: dict[Any, int] = {}
        for key_node, _ in node.value:
            if key_node.tag == 'tag:yaml.org,2002:merge':
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                if key in first_line:
                    mark = key_node.start_mark
                    raise ConstructorError(
                        problem=f'duplicate key {key!r} at line {mark.line + 1}, column '
                        f'{mark.column + 1} (first on line {first_line[key]}); each key may '
                        'appear once'
                    )
                first_line[key] = key_node.start_mark.line + 1
            except TypeError:
                continue  # an unhashable key: SafeLoader reports it
        return super().construct_mapping(node, deep=deep)


def read_yaml(path: Path, error: type[VehicleSimError], what: str) -> Any:
    """The YAML document in ``path``; ``error('<path>: cannot read <what>: ...')`` otherwise.

    Args:
        path: The file.
        error: The error type raised.
        what: What the file is, named in the message.

    Returns:
        The document.

    Raises:
        VehicleSimError: The file cannot be read or parsed (as ``error``)."""
    try:
        text = regular_file(path, error, what).read_bytes().decode('utf-8')
        return yaml.load(text, Loader=_UniqueKeyLoader)
    except UnicodeDecodeError as err:
        raise error(
            f'{path}: cannot read {what}: not UTF-8 text (byte {err.start}: {err.reason})'
        ) from err
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark
        where = f' at line {mark.line + 1}, column {mark.column + 1}' if mark else ''
        context = f'{err.context}: ' if err.context else ''
        raise error(f'{path}: cannot read {what}: {context}{err.problem}{where}') from err
    except (OSError, yaml.YAMLError) as err:
        raise error(f'{path}: cannot read {what}: {err}') from err

"""Reading the YAML files users write (scenarios, vehicle params files): strict, pure.

``yaml.safe_load`` silently keeps the last of two equal keys and a file that is not UTF-8 raises
UnicodeDecodeError; here both are errors of the caller's type naming the file (and the line).

It also bounds what a hostile file can cost before anything reads it: its size
(:data:`MAX_YAML_BYTES`), its nesting (:data:`MAX_YAML_DEPTH`: PyYAML composes a document
recursively, so a deep one would end in a RecursionError) and what its aliases expand to
(:data:`MAX_ALIAS_NODES`: ``*a`` shares the anchored node, so nine aliases of nine aliases ...
read as 9^9 elements in a 1 kB file, and whatever walks or prints the document takes that long).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml
from yaml.composer import Composer, ComposerError
from yaml.constructor import ConstructorError, SafeConstructor
from yaml.events import AliasEvent
from yaml.nodes import MappingNode, Node, SequenceNode
from yaml.resolver import Resolver

from .errors import VehicleSimError, shown
from .input_files import regular_file

# Largest file read [bytes]: PyYAML parses about 1 MB/s here, so 4 MiB is a few seconds; a
# scenario of the most events allowed (scenario.MAX_EVENTS) is under 1 MiB.
MAX_YAML_BYTES = 4 * 1024 * 1024
# Deepest nesting [levels] (the shipped files nest 7); far below Python's recursion limit, as
# the composer and every reader walking the document recurse once or twice per level.
MAX_YAML_DEPTH = 50
# Most nodes all aliases of a file may expand to, together: room for anchors of repeated event
# or controller settings; 9^9 is far beyond.
MAX_ALIAS_NODES = 10_000
_TOO_DEEP = f'nested deeper than {MAX_YAML_DEPTH} levels (the most allowed)'
# libyaml's own bound (1000 levels), met while it scans ahead of the composer's depth check
_LIBYAML_TOO_DEEP = 'exceeded maximum nesting depth'


if TYPE_CHECKING:  # what the composer and constructor below see, either way
    _Events = yaml.SafeLoader
elif yaml.__with_libyaml__:  # libyaml's scanner and parser (the events): 5-10x PyYAML's
    from yaml._yaml import CParser

    class _Events(Composer, CParser, SafeConstructor, Resolver):
        """PyYAML's composer and safe constructor over libyaml's events (PyYAML's composer,
        earlier in the MRO than CParser's own, keeps the bounds checks below)."""

        def __init__(self, stream: str) -> None:
            CParser.__init__(self, stream)
            Composer.__init__(self)
            SafeConstructor.__init__(self)
            Resolver.__init__(self)

else:  # a PyYAML built without libyaml
    _Events = yaml.SafeLoader


class _UniqueKeyLoader(_Events):
    """SafeLoader that refuses a key appearing twice in one mapping, nesting deeper than
    MAX_YAML_DEPTH, recursive aliases and aliases expanding past MAX_ALIAS_NODES."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0  # nodes being composed, the current one included
        self._alias_nodes = 0  # nodes the aliases so far expand to
        self._shapes: dict[int, tuple[int, int]] = {}  # id(node): (nodes, depth) expanded

    def compose_node(self, parent: Node | None, index: Any) -> Node:
        """The next node; the bounds checked before composing (and recursing into) it."""
        if self.check_event(AliasEvent):
            mark = self.peek_event().start_mark
            node = super().compose_node(parent, index)
            shape = self._shapes.get(id(node))
            if shape is None:  # its anchor is still being composed: the alias is inside it
                raise ComposerError(None, None, 'an alias inside its own anchor', mark)
            self._alias_nodes += shape[0]
            if self._alias_nodes > MAX_ALIAS_NODES:
                raise ComposerError(
                    None,
                    None,
                    f'aliases expand to more than {MAX_ALIAS_NODES} nodes (the most allowed)',
                    mark,
                )
            self._check_depth(self._depth + shape[1], mark)
            return node
        self._check_depth(self._depth + 1, self.peek_event().start_mark)
        self._depth += 1
        node = super().compose_node(parent, index)
        self._depth -= 1
        children: list[Node] = []
        if isinstance(node, SequenceNode):
            children = node.value
        elif isinstance(node, MappingNode):
            children = [child for pair in node.value for child in pair]
        shapes = [self._shapes[id(child)] for child in children]
        self._shapes[id(node)] = (
            1 + sum(n for n, _ in shapes),
            1 + max((d for _, d in shapes), default=0),
        )
        return node

    @staticmethod
    def _check_depth(depth: int, mark: Any) -> None:
        if depth > MAX_YAML_DEPTH:
            raise ComposerError(None, None, _TOO_DEEP, mark)

    def construct_object(self, node: Node, deep: bool = False) -> Any:  # noqa: FBT001, FBT002
        """The node's value; a value Python refuses (an integer of over 4300 digits, a date
        of month 13) is an error at its line."""
        try:
            return super().construct_object(node, deep=deep)
        except ValueError as err:
            problem = str(err)
            if node.tag == 'tag:yaml.org,2002:int':  # not Python's advice to raise the limit
                limit = sys.get_int_max_str_digits()
                problem = f'integer {shown(node.value)} has over {limit} digits'
            raise ConstructorError(None, None, problem, node.start_mark) from err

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
    return parse_yaml(read_text(path, error, what), error, f'{path}: cannot read {what}')


def read_text(path: Path, error: type[VehicleSimError], what: str) -> str:
    """The text of the YAML file ``path`` (a regular file, at most :data:`MAX_YAML_BYTES`,
    UTF-8), not parsed; ``error('<path>: cannot read <what>: ...')`` otherwise.

    Args:
        path: The file.
        error: The error type raised.
        what: What the file is, named in the message.

    Returns:
        Its text.

    Raises:
        VehicleSimError: The file cannot be read (as ``error``)."""
    try:
        with regular_file(path, error, what).open('rb') as fh:
            raw = fh.read(MAX_YAML_BYTES + 1)
        if len(raw) > MAX_YAML_BYTES:
            raise error(
                f'{path}: cannot read {what}: larger than {MAX_YAML_BYTES} bytes '
                f'({MAX_YAML_BYTES // 1024 // 1024} MiB, the most allowed)'
            )
        text = raw.decode('utf-8')
    except UnicodeDecodeError as err:
        raise error(
            f'{path}: cannot read {what}: not UTF-8 text (byte {err.start}: {err.reason})'
        ) from err
    except OSError as err:
        raise error(f'{path}: cannot read {what}: {err}') from err
    return text


def parse_yaml(text: str, error: type[VehicleSimError], where: str) -> Any:
    """The YAML document ``text`` within the bounds (size, depth, aliases, unique keys) a
    file's gets; ``error('<where>: ...')`` otherwise (text from a bag or a run record is as
    untrusted as a file: a 600-level nesting in metadata.yaml raised RecursionError).

    Args:
        text: The document.
        error: The error type raised.
        where: What and where it is, the start of the message.

    Returns:
        The document.

    Raises:
        VehicleSimError: Too large or not parsable (as ``error``)."""
    if len(text) > MAX_YAML_BYTES:
        raise error(
            f'{where}: larger than {MAX_YAML_BYTES} bytes '
            f'({MAX_YAML_BYTES // 1024 // 1024} MiB, the most allowed)'
        )
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark
        at = f' at line {mark.line + 1}, column {mark.column + 1}' if mark else ''
        context = f'{err.context}: ' if err.context else ''
        if err.problem == _LIBYAML_TOO_DEEP:
            context, err.problem = '', _TOO_DEEP
        raise error(f'{where}: {context}{err.problem}{at}') from err
    except yaml.YAMLError as err:
        raise error(f'{where}: {err}') from err

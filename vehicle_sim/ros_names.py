"""ROS's rule for a node name, checked without ROS (the scenario, the chassis parameters and
the command line all check names against it before a node is created)."""

from __future__ import annotations

import re

# A node name as ROS accepts it (rmw_validate_node_name): ASCII letters, digits and '_', not
# starting with a digit.
NODE_NAME = re.compile(r'[A-Za-z_][A-Za-z0-9_]*')
# Longest node name [characters]. rmw allows 255, but the node's own services must be valid
# names too, at most 247 characters (rmw's RMW_TOPIC_MAX_NAME_LENGTH): the longest,
# /<name>/set_parameters_atomically, leaves 247 - 2 - 25 = 220 in the root namespace.
MAX_NODE_NAME_LENGTH = 220
NODE_NAME_RULE = (
    f'1 to {MAX_NODE_NAME_LENGTH} ASCII letters, digits or "_", not starting with a digit'
)


def node_name_problem(name: object) -> str:
    """Why ROS would refuse ``name`` as a node name ('' if it would not)."""
    if not isinstance(name, str) or not NODE_NAME.fullmatch(name):
        return "must be a ROS node name: ASCII letters, digits and '_', not starting with a digit"
    if len(name) > MAX_NODE_NAME_LENGTH:
        return f'must be a ROS node name of at most {MAX_NODE_NAME_LENGTH} characters'
    return ''


def is_node_name(name: object) -> bool:
    """Whether ROS accepts ``name`` as a node name (:data:`NODE_NAME_RULE`)."""
    return node_name_problem(name) == ''

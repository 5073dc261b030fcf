"""Live ROS 2 vehicle-dynamics simulation (physics core, nodes, recorder, analysis)."""

import xml.etree.ElementTree as ET
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

UNKNOWN_VERSION = '0+unknown'


def _version() -> str:
    """The installed distribution's version (pip, editable or colcon: package.xml's, which
    setup.py reads); from the source tree's package.xml when not installed."""
    try:
        return version('vehicle_sim')
    except PackageNotFoundError:
        package_xml = Path(__file__).resolve().parents[1] / 'package.xml'
        try:
            return ET.parse(package_xml).findtext('version') or UNKNOWN_VERSION
        except (OSError, ET.ParseError):
            return UNKNOWN_VERSION


__version__ = _version()

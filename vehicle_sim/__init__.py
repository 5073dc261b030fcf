"""Live ROS 2 vehicle-dynamics simulation (physics core, nodes, recorder, analysis)."""

from pathlib import Path

UNKNOWN_VERSION = '0+unknown'


def _version() -> str:
    """The installed distribution's version (pip, editable or colcon: package.xml's, which
    setup.py reads); from the source tree's package.xml when not installed."""
    import xml.etree.ElementTree as ET
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version('vehicle_sim')
    except PackageNotFoundError:
        package_xml = Path(__file__).resolve().parents[1] / 'package.xml'
        try:
            return ET.parse(package_xml).findtext('version') or UNKNOWN_VERSION
        except (OSError, ET.ParseError):
            return UNKNOWN_VERSION


def __getattr__(name: str) -> str:
    """``__version__``, found on first use: finding the distribution costs every process that
    imports the package (the CLI's ``--help`` among them) tens of ms otherwise."""
    if name != '__version__':
        raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
    globals()['__version__'] = found = _version()
    return found

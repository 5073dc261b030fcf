"""The version is written once, in package.xml: setup.py, the installed distribution,
``vehicle_sim.__version__`` and CHANGELOG.rst's newest entry agree with it."""

from __future__ import annotations

import importlib.metadata
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

import vehicle_sim

# A catkin_generate_changelog heading: '0.1.0 (2026-12-24)' over a line of dashes.
HEADING = re.compile(r'^(\d+\.\d+\.\d+) \((\d{4}-\d{2}-\d{2})\)\n(-+)$', re.M)


@pytest.fixture(scope='module')
def version(repo_root: Path) -> str:
    """package.xml's version."""
    text = ET.parse(repo_root / 'package.xml').findtext('version')
    assert text is not None and re.fullmatch(r'\d+\.\d+\.\d+', text), text
    return text


def test_setup_py_reads_package_xml(repo_root: Path, version: str) -> None:
    result = subprocess.run(
        [sys.executable, 'setup.py', '--version'],
        cwd=repo_root,
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    assert result.stdout.split()[-1] == version
    assert 'version=VERSION' in (repo_root / 'setup.py').read_text()


def test_installed_and_package_versions_are_package_xml_s(version: str) -> None:
    assert importlib.metadata.version('vehicle_sim') == version
    assert vehicle_sim.__version__ == version


def test_not_installed_the_version_is_the_source_tree_s(
    monkeypatch: pytest.MonkeyPatch, version: str
) -> None:
    def not_installed(name: str) -> str:
        raise importlib.metadata.PackageNotFoundError(name)

    monkeypatch.setattr(importlib.metadata, 'version', not_installed)  # _version imports it
    assert vehicle_sim._version() == version


def test_changelog_s_newest_entry_is_the_version(repo_root: Path, version: str) -> None:
    text = (repo_root / 'CHANGELOG.rst').read_text()
    title = 'Changelog for package vehicle_sim'
    assert text.startswith(f'{"^" * len(title)}\n{title}\n{"^" * len(title)}\n\n')
    headings = HEADING.findall(text)
    assert headings, 'no "X.Y.Z (YYYY-MM-DD)" heading'
    assert headings[0][0] == version
    assert all(len(dashes) == len(f'{v} ({d})') for v, d, dashes in headings)
    assert [h[1] for h in headings] == sorted((h[1] for h in headings), reverse=True)

"""The documentation: a short README whose links resolve, and a site that builds clean.

The site (``docs/``, Sphinx with MyST Markdown) is built as ``sphinx-build -W --keep-going -n``:
every warning is an error, and nitpicky, so a broken cross-reference (a MyST link to a missing
page or heading, an unknown Python object) fails the build. The built interface reference is
then compared with the tables the extension renders from the code.
"""

from __future__ import annotations

import html
import re
import subprocess
import sys
from pathlib import Path

import docs_site
import pytest
from tree_facts import LAYERS, modules

REPO = docs_site.REPO
README = REPO / 'README.md'
MAX_README_BYTES = 10_240
LINK = re.compile(r'\]\(([^)\s]+)\)')


def anchors(page: Path) -> set[str]:
    """GitHub's (and MyST's) heading anchors of a Markdown page."""
    found = set()
    for line in page.read_text().splitlines():
        if line.startswith('#'):
            title = line.lstrip('#').strip().lower().replace('`', '')
            found.add(re.sub(r'[^\w\- ]', '', title).replace(' ', '-'))
    return found


def test_the_readme_stays_short() -> None:
    assert len(README.read_bytes()) <= MAX_README_BYTES


def test_the_readmes_relative_links_point_at_what_exists() -> None:
    targets = [t for t in LINK.findall(README.read_text()) if not re.match(r'\w+://', t)]
    assert targets, 'the README links to no file'
    broken = []
    for target in targets:
        path, _, anchor = target.partition('#')
        file = REPO / path
        if not file.exists() or (anchor and anchor not in anchors(file)):
            broken.append(target)
    assert broken == []


def test_the_anchor_rule_finds_headings() -> None:
    assert 'test-tiers' in anchors(REPO / 'docs' / 'DEVELOPING.md')
    assert 'where-ros2-comes-from' in anchors(REPO / 'docs' / 'guide' / 'ros2.md')


def test_every_rendered_table_is_on_a_page() -> None:
    used = [name for page in (REPO / 'docs').rglob('*.md') for name in docs_site.tables_on(page)]
    assert sorted(used) == sorted(docs_site.extension().TABLES)


def test_every_layer_is_on_the_architecture_page() -> None:
    page = (REPO / 'docs' / 'architecture.md').read_text()
    names = [name.removeprefix('vehicle_sim.') for layer in LAYERS for name in layer[1:]]
    missing = [
        n for n in names if f'`{n}`' not in page and f'`{n.replace(".", "/")}/`' not in page
    ]
    assert missing == []


def test_the_api_reference_covers_every_public_module() -> None:
    public = sorted(
        name for name in modules(REPO) if not any(part.startswith('_') for part in name.split('.'))
    )
    assert docs_site.extension().api_modules() == public


def test_rosdoc2_finds_the_site() -> None:
    """rosdoc2 reads only the config package.xml exports; that config names docs/."""
    import xml.etree.ElementTree as ET

    import yaml

    exported = ET.parse(REPO / 'package.xml').findtext('export/rosdoc2')
    assert exported == 'rosdoc2.yaml'
    settings = list(yaml.safe_load_all((REPO / exported).read_text()))[1]
    (builder,) = settings['builders']
    assert (REPO / builder['sphinx']['sphinx_sourcedir'] / 'conf.py').is_file()


def test_the_site_code_is_typed() -> None:
    files = ['docs/conf.py', 'docs/_ext/vsim_docs.py']
    result = subprocess.run(
        [sys.executable, '-m', 'mypy', '--strict', '--follow-imports=silent', *files],
        cwd=REPO, capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert result.returncode == 0, result.stdout + result.stderr


@pytest.fixture(scope='module')
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The site built into a temporary folder, warnings as errors; its HTML folder."""
    out = tmp_path_factory.mktemp('site')
    result = subprocess.run(
        [sys.executable, '-m', 'sphinx', '-W', '--keep-going', '-n', '-q', '-b', 'html',
         '-d', str(out / 'doctrees'), str(REPO / 'docs'), str(out / 'html')],
        cwd=REPO, capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert result.returncode == 0, result.stdout + result.stderr
    return out / 'html'


def html_tables(page: Path) -> list[list[tuple[str, ...]]]:
    """The body rows of each vsim table of a built page, as cell texts."""
    text = page.read_text()
    tables = re.findall(r'<table class="[^"]*vsim-table[^"]*">(.*?)</table>', text, re.S)
    cell = re.compile(r'<td[^>]*>(.*?)</td>', re.S)

    def plain(fragment: str) -> str:
        return ' '.join(html.unescape(re.sub(r'<[^>]+>', '', fragment)).split())

    return [
        [
            tuple(plain(c) for c in cell.findall(row))
            for row in re.findall(r'<tr[^>]*>(.*?)</tr>', body, re.S)
        ]
        for body in (t.split('<tbody>', 1)[1] for t in tables)
    ]


@pytest.mark.slow
def test_the_built_interface_reference_shows_the_code_tables(site: Path) -> None:
    shown = html_tables(site / 'interfaces.html')
    expected = [docs_site.rendered(name) for name in docs_site.tables_on()]
    flat = [[tuple(' '.join(c.split()) for c in row) for row in table] for table in expected]
    assert shown == flat


@pytest.mark.slow
def test_the_built_api_reference_has_every_module(site: Path) -> None:
    text = (site / 'api.html').read_text()
    missing = [m for m in docs_site.extension().api_modules() if f'id="module-{m}"' not in text]
    assert missing == []


@pytest.mark.slow
def test_no_internal_link_of_the_built_site_is_broken(site: Path) -> None:
    broken = []
    for page in site.rglob('*.html'):
        for target in re.findall(r'href="([^"#?]+)[^"]*"', page.read_text()):
            if not re.match(r'\w+:', target) and not (page.parent / target).exists():
                broken.append(f'{page.relative_to(site)} -> {target}')
    assert broken == []


@pytest.mark.slow
def test_the_equations_render_without_network(site: Path) -> None:
    """The physics page loads MathJax from the site itself, not from a CDN."""
    scripts = re.findall(r'<script[^>]*src="([^"]+)"', (site / 'physics.html').read_text())
    mathjax = [s for s in scripts if 'mathjax' in s.lower()]
    assert mathjax, scripts
    assert [s for s in mathjax if re.match(r'\w+:|//', s)] == []
    assert all((site / s.split('?')[0]).is_file() for s in mathjax)

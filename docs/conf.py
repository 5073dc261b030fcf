"""Sphinx configuration of the vehicle_sim documentation (MyST Markdown, autodoc, napoleon).

Build: ``./vsim python -m sphinx -W --keep-going -n docs out/docs`` (``test/test_docs.py`` does
it in a temporary folder). rosdoc2 runs this file too (``rosdoc2.yaml`` points it at ``docs/``):
paths are taken from this file's location, not from the working directory.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE / '_ext'), str(HERE.parent)]

project = 'vehicle_sim'
author = 'vehicle_sim developers'
copyright = '2026, vehicle_sim developers'

extensions = [
    'myst_parser',
    'sphinx.ext.autodoc',
    'sphinx.ext.napoleon',
    'sphinx.ext.mathjax',
    'vsim_docs',
]
# MathJax ships with the site (the sphinx-mathjax-offline wheel, in requirements-test.txt), so
# the equations render without network; where the package is missing (a rosdoc2 run on the
# buildfarm), Sphinx's default CDN copy is used.
if importlib.util.find_spec('sphinx-mathjax-offline') is not None:
    extensions.append('sphinx-mathjax-offline')
source_suffix = {'.md': 'markdown'}
root_doc = 'index'
exclude_patterns = ['_build']
myst_enable_extensions = ['dollarmath', 'amsmath']
myst_heading_anchors = 3
# Quotes stay as typed: "" is an empty parameter value, not a pair of typographic quotes.
smartquotes = False

napoleon_google_docstring = True
napoleon_numpy_docstring = False
autodoc_default_options = {'members': True, 'undoc-members': True, 'show-inheritance': True}
autodoc_member_order = 'bysource'
autodoc_typehints = 'signature'
# Nitpicky (-n): the pages' links and anchors, and every fully qualified reference to the
# package's objects (``vehicle_sim.x.y``), must resolve. Not resolved, so not checked: names
# outside the package (third-party and standard-library types: intersphinx would fetch their
# inventories over the network, which the build must not need) and the docstrings' unqualified
# names of module constants, which autodoc does not document (it documents module data only
# with a doc comment).
nitpicky = True
nitpick_ignore_regex = [(r'py:.*', r'(?!vehicle_sim\.|scenario_player\.).*')]
# A TypeVar: autodoc documents no TypeVar, so the annotations naming it cannot link.
nitpick_ignore = [
    ('py:class', 'vehicle_sim.physics.tyre_models.P'),
    ('py:obj', 'vehicle_sim.physics.tyre_models.P'),
]
# A short name in an annotation (``type[P]``) also matches the attributes named ``type``.
suppress_warnings = ['ref.python']

html_theme = 'alabaster'
html_title = 'vehicle_sim'

## rosdoc2 configuration: the Sphinx project is in docs/ (rosdoc2's default is doc/).
type: 'rosdoc2 config'
version: 1
---
settings:
  # docs/api.md documents the Python API itself (autodoc); no sphinx-apidoc run on top.
  always_run_sphinx_apidoc: false
builders:
  - sphinx: {
      name: 'vehicle_sim',
      sphinx_sourcedir: 'docs/',
      output_dir: ''
    }

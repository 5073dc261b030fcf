## rosdoc2 configuration: the Sphinx project is docs/ (rosdoc2's default is doc/); package.xml
## exports this file (<export><rosdoc2>rosdoc2.yaml</rosdoc2></export>), as rosdoc2 requires.
type: 'rosdoc2 config'
version: 1
---
settings:
  generate_package_index: true
  python_source: 'vehicle_sim'
builders:
  - sphinx: {
      name: 'vehicle_sim',
      sphinx_sourcedir: 'docs/',
      output_dir: ''
    }

# Software of every rule: Python and this repository's package (with --sdm conda).
channels:
  - conda-forge
dependencies:
  - python>=3.11
  - pip
  - pip:
      - -e ../..

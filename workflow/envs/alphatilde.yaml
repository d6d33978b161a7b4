# Software of every rule, for `snakemake --sdm conda`: the Python stack of pyproject.toml,
# LAMMPS from its PyPI wheel (GRANULAR package, MPICH) and Snakemake (the rules' scripts
# need it). The `analysis` package itself comes from this repository (common.smk puts it
# on PYTHONPATH). LIGGGHTS 3.8 is on no conda channel: LIGGGHTS cases use the system's
# `liggghts` executable (Debian/Ubuntu package `liggghts`).
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - pip
  - pip:
      - numpy>=1.26
      - scipy>=1.11
      - pandas>=2.1
      - matplotlib>=3.8
      - jinja2>=3.1
      - pyyaml>=6
      - lammps[mpi]>=2024.8
      - snakemake>=8.20

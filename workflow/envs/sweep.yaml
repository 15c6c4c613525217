# Software of every rule (used with `snakemake --sdm conda`); the engine is this repository.
channels:
  - conda-forge
dependencies:
  - python>=3.10
  - numpy
  - numba
  - xarray
  - netcdf4
  - pandas
  - matplotlib
  - scipy
  - tqdm
  - pymbar
  - pip
  - pip:
      - -e ../..

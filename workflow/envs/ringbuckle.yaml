# Software environment of every rule, for `snakemake --use-conda` (optional: the
# README's route is a plain venv with `pip install -r environment.txt`, which
# pins the same versions). The package itself is installed from this checkout.
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - pip
  - pip:
      - numpy==2.4.6
      - scipy==1.17.1
      - matplotlib==3.11.2
      - pandas==3.1.2
      - pyyaml==6.0.4
      - numba==0.68.1
      - llvmlite==0.50.0
      - -e ../..

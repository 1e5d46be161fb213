"""Root pytest configuration: this process, its process pools and the notebook kernels started
by nbval all get one BLAS thread, which makes every rounding, and so the notebooks' numbers and
the pooled sweeps, identical to the committed ones whatever the load and the core count
(see pinsym._env.DETERMINISTIC_ENV).

The variables are set before anything imports numpy (importing pinsym would), because OpenBLAS
reads them once, when it is loaded.
"""

import os

_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
        "MPLBACKEND": "Agg", "PYTHONHASHSEED": "0"}
os.environ.update(_ENV)

from pinsym._env import DETERMINISTIC_ENV  # noqa: E402  (after the environment is set)

if DETERMINISTIC_ENV != _ENV:  # one source of truth: keep the literal above in step
    raise RuntimeError(f"conftest.py: environment {_ENV} differs from pinsym._env.DETERMINISTIC_ENV")

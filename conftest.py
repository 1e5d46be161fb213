"""Root pytest configuration: the notebook kernels started by nbval inherit this environment.

One BLAS thread makes the notebooks' numbers identical to those committed, whatever the load
(see pinsym.reproduce.DETERMINISTIC_ENV).
"""

from pinsym.reproduce import deterministic_environment

deterministic_environment()

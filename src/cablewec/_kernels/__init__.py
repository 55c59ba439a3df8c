"""Compiled kernels (numba ``@njit``) behind the validated public wrappers.

Nothing here validates its input: the callers in :mod:`cablewec.solvers.engine` and
:mod:`cablewec.extremes` do. Tolerances are handed to the compiled code as arguments (never read
as numba globals), so a change in :mod:`cablewec.tolerances` never meets a stale compiled cache.

* :mod:`.geometry` -- the wrench matrix ``W = [S w_e]`` (Eq. 1-2) of a pose, built in compiled
  code (the fast path; :func:`cablewec.wrench_matrix.wrench_matrix` stays the reference).
* :mod:`.zonotope` -- facets of the available wrench set (a zonotope) by hyperplane shifting, and
  the WEC of all-else-fixed queries (Eq. 4-5) as ray shooting, each answer certified.
* :mod:`.tiny_lp` -- a dense bounded-variable simplex for the tiny LPs of Eq. 7.

Threads: numba's OpenMP layer spins while it waits at the end of a parallel region; on a machine
whose cores are busy with other work that turns a 1 ms batch into 15 ms. Unless the user set it,
``OMP_WAIT_POLICY`` defaults to ``PASSIVE`` here (read once, when the OpenMP runtime starts).
"""

import os

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

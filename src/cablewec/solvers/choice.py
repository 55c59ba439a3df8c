"""Which solver answers a job: the names every public function takes, and the one routing rule.

* ``"highs"`` -- the reference (:mod:`cablewec.solvers.highs`): one HiGHS LP per pose and
  direction.
* ``"engine"`` -- the exact fast engine (:mod:`cablewec.solvers.engine`) for every case, HiGHS
  only for the cases it cannot certify (marked in the result's ``solver``).
* ``"auto"`` (the default) -- ``"engine"``, except for a *small job*: at most
  :data:`SMALL_JOB_LPS` LPs in all (one pose and one direction is one LP), which HiGHS answers
  whole, unless the job loads the compiled code anyway (a sweep's exact minimum over all
  directions). The engine's compiled code costs about 1.4 s to load in a fresh process (numba's
  start-up) and more to compile on first use, while HiGHS answers an LP in 2-4 ms: below the
  threshold the reference answers sooner, and the answer is the reference's own.

The rule depends on the size of the job only (never on chance or on what is compiled), so the
same command gives the same bytes on every run. A job decides once, for all its chunks
(:func:`resolve` at the public function, the resolved name passed down).
"""

from __future__ import annotations

from ..errors import CablewecError

SOLVER_NAMES = ("auto", "engine", "highs")

#: Jobs of at most this many LPs go to HiGHS under ``solver="auto"`` (about 0.4-0.8 s of HiGHS,
#: less than the 1.4 s the engine needs to start in a fresh process; measured by
#: ``benchmarks/bench_startup.py``).
SMALL_JOB_LPS = 200


def check_solver(solver: str) -> None:
    """Refuse a solver name that is not one of :data:`SOLVER_NAMES`."""
    if not isinstance(solver, str) or solver not in SOLVER_NAMES:
        raise CablewecError(f"solver must be one of {', '.join(SOLVER_NAMES)}, got {solver!r}",
                            field="solver")


def resolve(solver: str, lps: int, *, compiled_anyway: bool = False) -> str:
    """``"engine"`` or ``"highs"``: who answers a job of ``lps`` LPs asked with ``solver``.

    ``compiled_anyway``: the job loads the compiled code whoever answers its LPs (then a small
    job gains nothing from HiGHS).

    >>> resolve("auto", 1), resolve("auto", 10**6), resolve("engine", 1), resolve("highs", 10**6)
    ('highs', 'engine', 'engine', 'highs')
    >>> resolve("auto", 1, compiled_anyway=True)
    'engine'
    """
    check_solver(solver)
    if solver == "auto":
        return "highs" if lps <= SMALL_JOB_LPS and not compiled_anyway else "engine"
    return solver

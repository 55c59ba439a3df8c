"""Which solver answers a job: the names every public function takes, and the one routing rule.

* ``"highs"`` -- the reference (:mod:`cablewec.solvers.highs`): one HiGHS LP per pose and
  direction.
* ``"engine"`` -- the exact fast engine (:mod:`cablewec.solvers.engine`) for every case, HiGHS
  only for the cases it cannot certify (marked in the result's ``solver``).
* ``"auto"`` (the default) -- ``"engine"``, except for a *small job*: at most
  :data:`SMALL_JOB_LPS` LPs in all (one pose and one direction is one LP), which HiGHS answers
  whole, unless the job loads the compiled code anyway (a sweep's exact minimum over all
  directions). The engine's compiled code takes time to load in a fresh process (numba's
  start-up) and more to compile on first use, while HiGHS answers an LP in under a millisecond:
  below the threshold the reference answers sooner, and the answer is the reference's own. The
  threshold is a measured break-even, ``cablewec wec`` and small maps timed as real processes
  with ``--solver highs`` and ``--solver engine``: ``docs/small_jobs.md`` gives the numbers and
  the command that reproduces them (``python benchmarks/bench_small_jobs.py``).

The rule depends on the size of the job only (never on chance or on what is compiled), so the
same command gives the same bytes on every run. A job decides once, for all its chunks
(:func:`resolve` at the public function, the resolved name passed down).
"""

from __future__ import annotations

from cablewec._base.errors import CablewecError

SOLVER_NAMES = ("auto", "engine", "highs")

#: Jobs of at most this many LPs go to HiGHS under ``solver="auto"``: the largest job size at
#: which HiGHS was at least as fast as the engine, as real processes, for every robot and query
#: measured (the break-even was 470-590 LPs; ``docs/small_jobs.md``,
#: ``benchmarks/bench_small_jobs.py``).
SMALL_JOB_LPS = 400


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

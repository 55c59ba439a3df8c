"""Input fuzzing at scale: generated robot files and command lines through the real CLI.

The generators and checks are those of ``tests/fuzzing.py`` (hypothesis strategies;
``tests/test_fuzz.py`` runs a seeded sample of them), here run for as many cases as asked, with a
seed of your choice, and tallied (:func:`fuzzing.drive`) instead of stopping at the first
failure::

    python scripts/fuzz.py [--files 2000] [--commands 3000] [--scales 100] [--seed 0]

Each case runs ``cablewec.cli.main`` in-process (what a shell runs, without the process start):

* ``files``: a generated robot file (valid, or broken one or two things at a time; truncated,
  not UTF-8, byte garbage, a BOM; 2 to 16 cables) evaluated by ``cablewec wec --json`` at one of
  a pool of good and bad poses. It must print a result (exit 0) or one ``cablewec: error:`` line
  (exit 2); a printed result must equal an independent solve in status and value:
  ``tests/oracles.py``'s own wrench matrix and LP (``query_wec``: ``scipy.optimize.linprog``),
  none of cablewec's code. A result the engine handed to HiGHS (``"solver": "highs"``) is checked
  the same way but tallied apart (``handed``, with its own mismatches), not as the engine's and
  not in the exit status.
* ``commands``: a generated command line for every command (``wec``, ``map``, ``sweep``,
  ``workspace``, ``plot ...``, ``compare``) from pools of good and bad values: exit 0 or one
  error line, ``--json`` output parses.
* ``scales``: the same robot in m and in mm or km: equal force WEC, torque WEC scaled by the
  length unit, each equal to the independent solve.

A *crash* is anything else: an exception escaping ``main``, a traceback or a warning on stderr,
an exit status other than 0 / 2, more than one error line, a call running past 30 s (a hang).
A *mismatch* is a printed number or status that differs from the independent solve. Printed:
cases, evaluated, refused, crashes, mismatches, per kind, with the first examples. Exit status 1
when anything crashed or mismatched.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter

import _paths  # noqa: F401  (the repository root on sys.path: scripts/_paths.py says why)

from cablewec.solvers import choice
from tests.fuzzing import drive

# the fuzzed commands check the engine's numbers against HiGHS: "auto" must not send their small
# jobs to HiGHS itself (as the suite does, tests/conftest.py)
choice.SMALL_JOB_LPS = 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--files", type=int, default=2000, help="generated robot files")
    ap.add_argument("--commands", type=int, default=3000, help="generated command lines")
    ap.add_argument("--scales", type=int, default=100, help="mm / m / km robot pairs")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    total: Counter = Counter()
    shown: list = []
    lines = []
    for kind, count in (("files", args.files), ("commands", args.commands),
                        ("scales", args.scales)):
        if count <= 0:
            continue
        tally, examples = drive(kind, count, args.seed, not args.no_progress)
        total.update(tally)
        shown += examples
        lines.append(f"  {kind:9s} cases {tally['cases']:6d}  evaluated {tally['evaluated']:6d}  "
                     f"handed to HiGHS {tally['handed']:5d}  refused {tally['refused']:6d}  "
                     f"crashes {tally['crashes']:4d}  mismatches {tally['mismatches']:4d}")
    print(f"fuzz, seed {args.seed}: {total['cases']} cases in {time.perf_counter() - t0:.1f} s")
    print(f"crashes (exceptions, tracebacks, warnings, other exit statuses, hangs): "
          f"{total['crashes']}")
    print(f"mismatches with the independent solve: {total['mismatches']}")
    print(f"handed to HiGHS by the engine (not counted above): {total['handed']} evaluated, "
          f"{total['handed_mismatches']} mismatches with the independent solve")
    print("per kind:")
    print("\n".join(lines))
    for e in shown:
        print("  example:", json.dumps(e))
    return 1 if total["crashes"] or total["mismatches"] else 0


if __name__ == "__main__":
    sys.exit(main())

"""Input fuzzing at scale: generated robot files and command lines through the real CLI.

The generators are those of ``tests/test_fuzz.py`` (hypothesis strategies; the suite runs a
seeded sample of them), here run for as many cases as asked, with a seed of your choice, and
tallied instead of stopping at the first failure::

    python scripts/fuzz.py [--files 2000] [--commands 3000] [--scales 100] [--seed 0]

Each case runs ``cablewec.cli.main`` in-process (what a shell runs, without the process start):

* ``files``: a generated robot file (valid, or broken one or two things at a time; truncated,
  not UTF-8, byte garbage, a BOM; 2 to 16 cables) evaluated by ``cablewec wec --json`` at one of
  a pool of good and bad poses. It must print a result (exit 0) or one ``cablewec: error:`` line
  (exit 2); a printed result must equal an independent HiGHS solve (``wrench_matrix`` +
  ``solve_frame_lp``) in status and value.
* ``commands``: a generated command line for every command (``wec``, ``map``, ``sweep``,
  ``workspace``, ``plot ...``, ``compare``) from pools of good and bad values: exit 0 or one
  error line, ``--json`` output parses.
* ``scales``: the same robot in m and in mm or km: equal force WEC, torque WEC scaled by the
  length unit, each equal to HiGHS.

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
import tempfile
import time
import traceback
from collections import Counter
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))

import numpy as np  # noqa: E402
from hypothesis import HealthCheck, Phase, given, settings  # noqa: E402
from hypothesis import seed as hypothesis_seed  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import test_fuzz as tf  # noqa: E402  (the generators and the contract checks of the suite)

MAX_EXAMPLES_SHOWN = 10


class Mismatch(Exception):
    """A printed number or status that differs from the independent solve."""


class ContractViolation(Exception):
    """Output a shell user must never see (see the module docstring): a crash."""


_run_checked = tf.run_checked


def _run_checked_strict(args):
    try:
        return _run_checked(args)
    except AssertionError as e:
        raise ContractViolation(str(e)) from None


# the suite's contract check, raising ContractViolation: every AssertionError left is a mismatch
tf.run_checked = _run_checked_strict


def case_file(tmp: Path, case) -> str:
    (data, planar, m), pose_i = case
    path = tmp / "robot.toml"
    path.write_bytes(data)
    poses = tf.POSES_PLANAR if planar else tf.POSES_SPATIAL
    pose = poses[pose_i % len(poses)]
    free = tf.under_actuated_free(planar, m)
    rc, out, _ = tf.run_checked(["wec", path, "--pose", pose, *free, "--json"])
    if rc == 2:
        return "refused"
    got = json.loads(out)
    st_ref, v_ref = tf.reference_value(path, pose, free=free[1::2])
    if got["status"] != tf.STATUSES[st_ref].value:
        raise Mismatch(f"status {got['status']} vs HiGHS {tf.STATUSES[st_ref].value}")
    if st_ref == tf.OPTIMAL:
        scale = float(np.sum(np.abs(got["tensions"]))) + 1.0
        if not tf.agree(got["value"], v_ref, scale):
            raise Mismatch(f"value {got['value']!r} vs HiGHS {v_ref!r}")
    return "evaluated"


def case_command(tmp: Path, args) -> str:
    args = tf._materialise(args, tmp)
    rc, out, _ = tf.run_checked(args)
    if rc == 0 and "--json" in args:
        json.loads(out)
    try:
        tf.assert_inputs_intact(tmp, args)
    except AssertionError as e:
        raise ContractViolation(f"an input was overwritten: {e}") from None
    return "evaluated" if rc == 0 else "refused"


def case_scale(tmp: Path, case) -> str:
    seed, planar, m, torque, unit = case
    try:
        tf.test_scale_invariance_mm_m_km.hypothesis.inner_test(tmp, seed, planar, m, torque,
                                                               unit)
    except AssertionError as e:
        raise Mismatch(f"mm / m / km or HiGHS: {str(e)[:300]}") from None
    return "evaluated"


KINDS = {
    "files": (st.tuples(tf.robot_files(), st.integers(0, 20)), case_file),
    "commands": (tf.command_lines(), case_command),
    "scales": (st.tuples(st.integers(0, 2**32 - 1), st.booleans(), st.integers(2, 16),
                         st.booleans(), st.sampled_from(["mm", "km"])), case_scale),
}


def drive(kind: str, count: int, seed: int, progress: bool) -> tuple[Counter, list]:
    """Run ``count`` generated cases of ``kind``; tallies and the first failing examples."""
    strategy, body = KINDS[kind]
    tally: Counter = Counter()
    examples: list = []

    @hypothesis_seed(seed)
    @settings(max_examples=count, deadline=None, database=None, phases=[Phase.generate],
              suppress_health_check=list(HealthCheck))
    @given(case=strategy)
    def run(case):
        tally["cases"] += 1
        with tempfile.TemporaryDirectory() as d:
            try:
                tally[body(Path(d), case)] += 1
            except KeyboardInterrupt:
                raise
            except Mismatch as e:
                tally["mismatches"] += 1
                if len(examples) < MAX_EXAMPLES_SHOWN:
                    examples.append({"kind": kind, "mismatch": str(e), "case": repr(case)[:400]})
            except BaseException:  # noqa: BLE001 -- any escape is a finding
                tally["crashes"] += 1
                if len(examples) < MAX_EXAMPLES_SHOWN:
                    examples.append({"kind": kind, "crash": traceback.format_exc(-2)[-1500:],
                                     "case": repr(case)[:400]})
        if progress and tally["cases"] % 50 == 0:
            print(f"\r{kind}: {tally['cases']}/{count}", end="", file=sys.stderr, flush=True)

    run()
    if progress:
        print(file=sys.stderr)
    return tally, examples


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
                     f"refused {tally['refused']:6d}  crashes {tally['crashes']:4d}  "
                     f"mismatches {tally['mismatches']:4d}")
    print(f"fuzz, seed {args.seed}: {total['cases']} cases in {time.perf_counter() - t0:.1f} s")
    print(f"crashes (exceptions, tracebacks, warnings, other exit statuses, hangs): "
          f"{total['crashes']}")
    print(f"mismatches with the independent HiGHS solve: {total['mismatches']}")
    print("per kind:")
    print("\n".join(lines))
    for e in shown:
        print("  example:", json.dumps(e))
    return 1 if total["crashes"] or total["mismatches"] else 0


if __name__ == "__main__":
    sys.exit(main())

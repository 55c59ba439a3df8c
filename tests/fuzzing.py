"""Input fuzzing support, shared by ``tests/test_fuzz.py`` (a seeded sample) and
``scripts/fuzz.py`` (the same generators at scale, tallied): the in-process CLI runner and its
contract check, robot files as TOML text (valid, and broken one or two things at a time),
command lines for every command from pools of good and bad values (hypothesis strategies), an
independent answer to compare printed numbers with (``tests/oracles.py``'s wrench matrix and LP,
:func:`reference_value`), and the per-case checks. A result the engine handed to HiGHS (its
``solver`` is ``"highs"``) is checked the same way but tallied apart (``handed``).

The contract: every input either evaluates (exit 0; stderr only ``cablewec: note:`` lines) or is
refused with ONE line on stderr starting ``cablewec: error:`` and exit status 2 -- never a
traceback, a warning, a hang, or a half-written output. A breach raises
:class:`ContractViolation`, a printed number or status that differs from the independent solve
:class:`Mismatch` (both are ``AssertionError``: a test fails on either).
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import signal
import sys
import tempfile
import traceback
import warnings
from collections import Counter
from pathlib import Path

import matplotlib
import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import seed as hypothesis_seed
from hypothesis import strategies as st

from cablewec._base import tolerances as tol
from cablewec.cli import main
from cablewec.evaluation.result import INFEASIBLE, INVALID_POSE, OPTIMAL, SOLVER_ERROR, STATUSES
from cablewec.io.robot_file import load_robot
from cablewec.model.pose import parse_pose
from cablewec.model.query import make_query
from tests.cases import EXAMPLES, ROOT
from tests.oracles import query_wec

matplotlib.use("Agg")  # figures are written, never shown (as under tests/conftest.py)

_FUZZ = dict(derandomize=True, deadline=None, database=None,
             suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                                    HealthCheck.data_too_large])


def fuzz(max_examples: int):
    """Seeded (derandomized) hypothesis settings with a bounded number of examples."""
    return settings(max_examples=max_examples, **_FUZZ)


#: A single CLI call taking longer than this is a hang.
CALL_TIMEOUT_S = 30


# ---------------------------------------------------------------------------------------------
# running the CLI in-process and checking the contract


class Hang(Exception):
    pass


class ContractViolation(AssertionError):
    """Output a shell user must never see: an exception or a warning escaping ``main``, a
    traceback, an exit status other than 0 / 2, more than one error line, an input overwritten."""


class Mismatch(AssertionError):
    """A printed number or status that differs from the independent solve."""


class HandedMismatch(Mismatch):
    """A :class:`Mismatch` of a result the engine handed to HiGHS (``"solver": "highs"``):
    cablewec's reference against the oracle, tallied apart by :func:`drive`."""


def _alarm(signum, frame):
    raise Hang(f"a cablewec call took more than {CALL_TIMEOUT_S} s")


def cli(args: list[str]) -> tuple[int, str, str]:
    """``cablewec.cli.main(args)`` in-process: (exit status, stdout, stderr). Any exception
    escaping ``main``, and any warning (which a shell would see as extra stderr lines), fails the
    test; so does a call running longer than CALL_TIMEOUT_S."""
    out, err = io.StringIO(), io.StringIO()
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(CALL_TIMEOUT_S)
    try:
        with warnings.catch_warnings(record=True) as caught, contextlib.redirect_stdout(out), \
                contextlib.redirect_stderr(err):
            warnings.simplefilter("always")
            try:
                rc = main([str(a) for a in args])
            except BaseException as e:  # noqa: BLE001 -- nothing may escape main
                pytest.fail(f"cablewec {' '.join(map(str, args))!r} raised "
                            f"{type(e).__name__}: {e}\n{traceback.format_exc()}")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    shown = [w for w in caught if not issubclass(w.category, (DeprecationWarning,
                                                              PendingDeprecationWarning))]
    if shown:
        raise ContractViolation(f"cablewec {' '.join(map(str, args))!r} warned: "
                                f"{[str(w.message) for w in shown]}")
    return rc, out.getvalue(), err.getvalue()


def assert_contract(args, rc: int, out: str, err: str) -> None:
    """Exit 0 (stderr: only ``cablewec: note:`` lines) or exit 2 with one ``cablewec: error:``
    line; no traceback anywhere."""
    what = f"cablewec {' '.join(map(str, args))!r}: rc {rc}, stderr {err!r}"
    lines = err.splitlines()
    if rc == 2:
        ok = (len(lines) == 1 and err.endswith("\n") and lines[0].startswith("cablewec: error: ")
              and len(lines[0]) > len("cablewec: error: ") + 5)
    else:
        ok = (rc == 0 and all(ln.startswith("cablewec: note: ") for ln in lines)
              and bool(out.strip()))
    if not ok or "Traceback" in err or "Traceback" in out:
        raise ContractViolation(what)


def run_checked(args) -> tuple[int, str, str]:
    rc, out, err = cli(args)
    assert_contract(args, rc, out, err)
    return rc, out, err


# ---------------------------------------------------------------------------------------------
# TOML text


def toml_value(v) -> str:
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(float(v))
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + "}"
    return "[" + ", ".join(toml_value(x) for x in v) + "]"


def toml_text(doc: dict) -> str:
    """A robot-file dict as TOML: scalars first, then tables, then [[cable]] entries."""
    lines = []
    for k, v in doc.items():
        if not isinstance(v, dict) and k != "cable":
            lines.append(f"{k} = {toml_value(v)}")
    for k, v in doc.items():
        if isinstance(v, dict):
            lines.append(f"\n[{k}]")
            lines.extend(f"{kk} = {toml_value(vv)}" for kk, vv in v.items())
    cables = doc.get("cable")
    if isinstance(cables, list) and all(isinstance(c, dict) for c in cables):
        for c in cables:
            lines.append("\n[[cable]]")
            lines.extend(f"{kk} = {toml_value(vv)}" for kk, vv in c.items())
    elif "cable" in doc:
        lines.insert(0, f"cable = {toml_value(cables)}")
    return "\n".join(lines) + "\n"


def generic_robot(rng: np.random.Generator, planar: bool, m: int, *, scale: float = 1.0,
                  gravity: bool = False) -> dict:
    """A generic robot-file dict: anchors around the workspace, a small platform."""
    k = 2 if planar else 3
    if planar:
        phi = np.sort(rng.uniform(0, 2 * np.pi, m)) + rng.uniform(0, 0.2, m)
        anchors = 1.5 * np.column_stack([np.cos(phi), np.sin(phi)])
    else:
        v = rng.normal(size=(m, k))
        anchors = 1.5 * v / np.linalg.norm(v, axis=1, keepdims=True)
    attach = rng.uniform(-0.3, 0.3, (m, k))
    doc = {"name": f"fuzz {m}", "model": "planar" if planar else "spatial"}
    if planar:
        doc["plane"] = "xz" if gravity else "xy"
    doc["platform"] = {"mass": float(rng.uniform(0.5, 3)) if gravity else 0.0}
    doc["tension"] = {"min": float(rng.uniform(0, 2)), "max": float(rng.uniform(30, 100))}
    doc["cable"] = [{"anchor": (scale * a).tolist(), "attachment": (scale * b).tolist()}
                    for a, b in zip(anchors, attach, strict=True)]
    return doc


BAD_NUMBERS = [math.nan, math.inf, -math.inf, 1e13, -1e300, 1e308, "1.0", "x", True, [1.0],
               {"a": 1}, []]
ODD_NUMBERS = [0.0, -0.0, 5e-324, 1e-300, 1e-9, 1e12, -1e12, 3, -7]


def mutate(draw, doc: dict) -> dict:
    """Break (or stress) one or two things of a valid robot-file dict."""
    doc = json.loads(json.dumps(doc))
    planar = doc["model"] == "planar"
    cables = doc["cable"]
    k = 2 if planar else 3
    for _ in range(draw(st.integers(1, 2))):
        what = draw(st.sampled_from([
            "bad_anchor", "bad_attachment", "odd_value", "vector_length", "bad_tension",
            "tension_order", "negative_tension", "bad_mass", "bad_gravity", "bad_model",
            "bad_plane", "drop_key", "unknown_key", "duplicate_cable", "collinear",
            "coplanar", "coincident", "few_cables", "ext_wrench", "cable_tension", "name",
            "cable_not_table", "bad_pulley"]))
        i = draw(st.integers(0, len(cables) - 1)) if cables else 0
        j = draw(st.integers(0, k - 1))
        if what in ("bad_anchor", "bad_attachment") and cables:
            key = "anchor" if what == "bad_anchor" else "attachment"
            cables[i][key][j] = draw(st.sampled_from(BAD_NUMBERS))
        elif what == "odd_value" and cables:
            cables[i][draw(st.sampled_from(["anchor", "attachment"]))][j] = draw(
                st.sampled_from(ODD_NUMBERS))
        elif what == "vector_length" and cables:
            key = draw(st.sampled_from(["anchor", "attachment"]))
            cables[i][key] = cables[i][key][:-1] if draw(st.booleans()) else cables[i][key] + [0]
        elif what == "bad_tension":
            doc.setdefault("tension", {})[draw(st.sampled_from(["min", "max"]))] = draw(
                st.sampled_from(BAD_NUMBERS + ODD_NUMBERS))
        elif what == "tension_order" and {"min", "max"} <= set(doc.get("tension", {})):
            doc["tension"] = {"min": doc["tension"]["max"], "max": doc["tension"]["min"]}
        elif what == "negative_tension":
            doc.setdefault("tension", {})["min"] = -1.0
        elif what == "bad_mass":
            doc.setdefault("platform", {})["mass"] = draw(
                st.sampled_from(BAD_NUMBERS + [-1.0, 1e12]))
        elif what == "bad_gravity":
            doc["gravity"] = draw(st.sampled_from(BAD_NUMBERS + [-9.81, 0.0, 1e12]))
        elif what == "bad_model":
            doc["model"] = draw(st.sampled_from(["planer", "Spatial", "", 3, ["planar"]]))
        elif what == "bad_plane":
            if draw(st.booleans()):
                doc["plane"] = draw(st.sampled_from(["zx", "XY", "", 1]))
            else:
                doc.pop("plane", None)
                if not planar:
                    doc["plane"] = "xy"
        elif what == "drop_key":
            where = draw(st.sampled_from(["model", "tension", "cable", "anchor", "attachment",
                                          "min"]))
            if where in ("anchor", "attachment") and cables:
                cables[i].pop(where, None)
            elif where == "min":
                doc.get("tension", {}).pop("min", None)
            else:
                doc.pop(where, None)
        elif what == "unknown_key":
            target = draw(st.sampled_from(["top", "platform", "tension", "cable"]))
            name = draw(st.sampled_from(["anchr", "mas", "tensions", "colour", "max_tension"]))
            if target == "top":
                doc[name] = 1
            elif target == "cable" and cables:
                cables[i][name] = 1
            elif target in doc and isinstance(doc[target], dict):
                doc[target][name] = 1
        elif what == "duplicate_cable" and cables:
            cables.append(json.loads(json.dumps(cables[i])))
        elif what == "collinear" and cables:
            d = np.array(cables[0]["anchor"], float)
            with np.errstate(invalid="ignore", over="ignore"):  # d may hold an inf put there
                for c in cables:
                    c["anchor"] = (float(draw(st.floats(-2, 2))) * d).tolist()
        elif what == "coplanar" and cables:
            for c in cables:
                c["anchor"][-1] = 1.0
        elif what == "coincident" and cables:
            for c in cables:
                c["attachment"] = [0.0] * k
        elif what == "few_cables":
            doc["cable"] = cables = cables[: draw(st.integers(0, 1))]
        elif what == "ext_wrench":
            n = 3 if planar else 6
            doc.setdefault("platform", {})["external_wrench"] = draw(st.sampled_from(
                [[0.0] * n, [0.0] * (n - 1), [1.0] * n, [math.nan] * n, "none"]))
        elif what == "cable_tension" and cables:
            cables[i]["tension"] = draw(st.sampled_from(
                [[1.0, 5.0], [5.0, 1.0], [-1.0, 2.0], [1.0], [1.0, math.inf], "1:5"]))
        elif what == "name":
            doc["name"] = draw(st.sampled_from(["[planar, plane xy]", "é ü ∑", "", 5,
                                                "line\\nbreak"]))
        elif what == "bad_pulley" and cables:
            cables[i]["pulley"] = draw(st.sampled_from([
                {"radius": 0.05, "axis": [0.0] * k}, {"radius": -0.05, "axis": [1.0] * k},
                {"radius": math.nan, "axis": [1.0] * k}, {"radius": 0.05, "axis": [1.0] * (k + 1)},
                {"radius": 0.05, "axis": [math.inf] + [0.0] * (k - 1)}, {"radius": 0.05},
                {"radius": 0.05, "axis": [1.0] * k, "wheel": 1},
                {"radius": 1e13, "axis": [1.0] * k}, 0.05]))
        elif what == "cable_not_table":
            doc["cable"] = cables = []
            doc["cable"] = draw(st.sampled_from([3, "cable", [1, 2]]))
            return doc
    return doc


@st.composite
def robot_files(draw):
    """(file bytes, planar?, cables) -- valid robots and broken ones, 2 to 16 cables."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    planar = draw(st.booleans())
    m = draw(st.integers(2, 16))
    doc = generic_robot(rng, planar, m, gravity=draw(st.booleans()) and planar)
    if draw(st.integers(0, 3)) == 0:  # swivel pulleys on some cables (docs/pulleys.md)
        for c in doc["cable"]:
            if draw(st.booleans()):
                c["pulley"] = {"radius": draw(st.sampled_from([0.0, 0.01, 0.05, 0.3])),
                               "axis": [float(x) for x in rng.normal(size=2 if planar else 3)]}
    if draw(st.integers(0, 4)) > 0:
        doc = mutate(draw, doc)
    data = toml_text(doc).encode()
    damage = draw(st.sampled_from(["none"] * 6 + ["truncate", "latin1", "garbage", "bom",
                                                  "nested", "control"]))
    if damage == "truncate":
        data = data[: draw(st.integers(0, max(0, len(data) - 1)))]
    elif damage == "latin1":
        cut = draw(st.integers(0, len(data)))
        data = data[:cut] + "# café\n".encode("latin-1") + data[cut:]
    elif damage == "garbage":
        cut = draw(st.integers(0, len(data)))
        data = data[:cut] + bytes(draw(st.lists(st.integers(0, 255), min_size=1,
                                                max_size=4))) + data[cut:]
    elif damage == "bom":
        data = b"\xef\xbb\xbf" + data
    elif damage == "nested":  # an array nested deeper than the parser's recursion (issue 9)
        depth = draw(st.sampled_from([50, 500, 5000]))
        data = data + f"deep = {'[' * depth}{']' * depth}\n".encode()
    elif damage == "control":  # a name that would send ESC / BEL to the terminal
        escape = draw(st.sampled_from(["\\u001b[31m", "\\u0007", "\\u0000"]))
        rest = b"\n".join(ln for ln in data.split(b"\n") if not ln.startswith(b"name"))
        data = f'name = "x{escape}"\n'.encode() + rest
    return data, planar, m


POSES_PLANAR = ["0,0", "-0.2,0.2", "0.1,-0.3,15", "0,0,0,0", "nan,0", "a,b", "", "1e13,0",
                "0.2", "0,0,", "1e-300,1e-300"]
POSES_SPATIAL = ["0,0,0", "0.2,0.4,0", "0.1,0,0,5,-5,10", "0,0", "0,0,0,0,0,0,0", "inf,0,0",
                 "x,y,z", ""]


#: :func:`tests.oracles.query_wec`'s statuses as cablewec's codes.
_ORACLE_CODES = {"optimal": OPTIMAL, "infeasible": INFEASIBLE, "invalid_pose": INVALID_POSE,
                 "error": SOLVER_ERROR}


def reference_value(path: Path, pose_text: str, **query) -> tuple[int, float]:
    """An independent answer: the robot file read by ``load_robot`` (the pose by
    ``parse_pose``), then ``tests/oracles.py``'s own wrench matrix and LP
    (:func:`tests.oracles.query_wec`, ``scipy.optimize.linprog``) -- neither cablewec's W nor
    its solvers are involved. A status code and a value."""
    robot = load_robot(path)
    q = make_query(robot, **query)
    st_, val, _ = query_wec(robot, parse_pose(robot, pose_text)[0], q.frame, q)
    return _ORACLE_CODES[st_], val


def under_actuated_free(planar: bool, m: int, objective_index: int = 0) -> list[str]:
    """``--free`` options that leave at most m - 1 components fixed (k <= min(n-1, m-1))."""
    names = ("f_d", "f_o", "t") if planar else ("f_d", "f_o1", "f_o2", "t_d", "t_o1", "t_o2")
    others = [nm for j, nm in enumerate(names) if j != objective_index]
    out = []
    for nm in others[max(m - 1, 0):]:
        out += ["--free", nm]
    return out


def agree(a: float, b: float, scale: float) -> bool:
    allowed = max(tol.AGREEMENT_ATOL, tol.AGREEMENT_SCALE_RTOL * scale,
                  tol.AGREEMENT_RTOL * max(abs(a), abs(b)))
    return abs(a - b) <= allowed


# ---------------------------------------------------------------------------------------------
# generated command lines, every command


CROSSED = str(EXAMPLES / "planar_crossed.toml")
SUSP = str(EXAMPLES / "suspended_4.toml")
SPATIAL = str(EXAMPLES / "spatial_8.toml")

VALUES = {
    "--pose": ["0,0", "-0.2,0.2", "0.2,0.4,0", "0,0,0,5,-5,10", "nan,0", "1e13,0", "a", "",
               "0,0,0,0", "1_0,0", "0x1,0", "0,0,90", "0,0,0,90,-90,180"],
    "--direction": ["+x", "-y", "30", "1,1", "1,0,0", "rz:-90", "rz:-90,rx:30", "+z", "0,0",
                    "nan", "+w", "rq:3", "1,0,0,0,1,0,0,0,2", "1e308,1e308", "1,2,3,4",
                    "rz:1e300", "3_0", "90", "-270"],
    "--fix": ["f_o=0", "f_o1=1", "t=0.5", "t_d=-1", "f_x=0", "f_o=nan", "f_o", "=1",
              "f_o=1e13", "f_o=1e300", "f_d=1", "f_o=1_0"],
    "--bound": ["f_o=0:5", "f_o1=-1:", "t=:1", "t_o2=-inf:inf", "f_o=5:0", "f_o=inf:inf",
                "f_o=a:b", "f_o=1", "f_q=0:1", "f_o=1:1"],
    "--free": ["t", "f_o", "t_o1", "f_d", "", "torque"],
    "--tension": ["1:50", "0:100", "5:1", "-1:5", ":", "1e13:1e14", "0:1e308", "a:b", "3"],
    "--external-wrench": ["0,0,1", "0,0,0,0,0,1", "1,2", "a,b,c", "nan,0,0", "1e13,0,0"],
    "--solver": ["auto", "engine", "highs", "glpk"],
    "--grid": ["x=-0.5:0.5:3", "y=-0.5:0.5:2", "z=0:0.5:2", "angle=0:30:2", "x=0:1:0",
               "x=0:1:-3", "x=0:1:2.5", "x=0:1", "q=0:1:3", "x=nan:1:3", "x=0:1e308:3", "",
               "x=1:0:3", "rz=0:90:2", "x=-1:1_0:3", "x=0:1:1_0"],
    "--step": ["90", "30", "0", "-1", "7", "nan", "inf", "1e-300", "x"],
    "--directions": ["5", "0", "-1", "100000000000", "x"],
    "--count": ["3", "1", "0", "-4", "x"],
    "--slices": ["1", "2", "0"],
    "--kind": ["sew", "sfw", "swf"],
    "--workspace": ["sew", "sfw", "grid", "foo"],
    "--index": ["min", "tf", "isotropy", "max", "all", "foo"],
    "--method": ["auto", "exact", "sweep", "foo"],
    "--style": ["3d", "panels", "flat"],
    "--chunk": ["2", "0", "-5"],
    "--out": ["OUT.csv", "OUT.npz", "OUT.xyz", "/nonexistent/dir/x.csv", "OUTDIR",
              "/nonexistent/dir/x.png", "OUT.gif", "OUT.png", "ROBOTCOPY", "ROBOTLINK"],
}
FLAGS = ["--torque", "--json", "--resume", "--bogus-flag"]
COMMANDS = {
    "wec": (["ROBOT"], ["--pose"], ["--direction", "--fix", "--bound", "--free", "--tension",
                                    "--external-wrench", "--solver", "--out"]),
    "map": (["ROBOT"], ["--grid"], ["--pose", "--direction", "--fix", "--bound", "--free",
                                    "--tension", "--solver", "--out", "--chunk"]),
    "sweep": (["ROBOT"], ["--pose"], ["--step", "--directions", "--fix", "--bound", "--free",
                                      "--tension", "--solver", "--out"]),
    "workspace": (["ROBOT"], ["--count"], ["--kind", "--grid", "--slices", "--pose",
                                           "--tension", "--external-wrench", "--out"]),
    "plot point": (["ROBOT"], ["--pose"], ["--direction", "--fix", "--bound", "--workspace",
                                           "--count", "--out"]),
    "plot map": (["ROBOT"], ["--count"], ["--grid", "--workspace", "--direction", "--fix",
                                          "--bound", "--style", "--out"]),
    "plot polar": (["ROBOT"], ["--pose"], ["--step", "--directions", "--fix", "--bound",
                                           "--out"]),
    "plot index": (["ROBOT"], ["--count"], ["--index", "--method", "--step", "--workspace",
                                            "--grid", "--out"]),
    "compare": (["ROBOT", "ROBOT2"], ["--count"], ["--workspace", "--direction", "--fix",
                                                   "--bound", "--grid", "--out"]),
}
ROBOTS = [CROSSED, SUSP, SPATIAL, str(EXAMPLES / "suspended_2.toml"), "/nonexistent.toml",
          "BADFILE", str(ROOT), "ROBOTCOPY"]


@st.composite
def command_lines(draw):
    name = draw(st.sampled_from(sorted(COMMANDS)))
    positional, required, optional = COMMANDS[name]
    args = name.split()
    for p in positional:
        args.append(draw(st.sampled_from(ROBOTS if p == "ROBOT" else [CROSSED, SUSP,
                                                                     SPATIAL])))
    for opt in required:
        if draw(st.integers(0, 9)) > 0:  # mostly present
            args += [opt, draw(st.sampled_from(VALUES[opt]))]
    for opt in draw(st.lists(st.sampled_from(optional), max_size=4)):
        args += [opt, draw(st.sampled_from(VALUES[opt]))]
    for flag in draw(st.lists(st.sampled_from(FLAGS), max_size=2, unique=True)):
        args.append(flag)
    return args


def materialise(args, tmp: Path) -> list[str]:
    bad = tmp / "bad.toml"
    if not bad.exists():
        bad.write_bytes(b"model = 'planar'\nplane = 'xy'\n[[cable]]\nanchor = [1, \xff]\n")
        (tmp / "outdir").mkdir()
    copy = tmp / "robot.csv"  # an input that --out may name, directly or through a link
    copy.write_bytes(Path(CROSSED).read_bytes())
    link = tmp / "link.csv"
    if not link.is_symlink():
        link.symlink_to(copy)
    out = []
    for a in args:
        a = str(a)
        if a == "BADFILE":
            a = str(bad)
        elif a == "ROBOTCOPY":
            a = str(copy)
        elif a == "ROBOTLINK":
            a = str(link)
        elif a.startswith("OUT."):
            a = str(tmp / ("o" + a[3:]))
        elif a == "OUTDIR":
            a = str(tmp / "outdir")
        out.append(a)
    # small grids only: every default grid is replaced by 3 points per axis
    if ("--count" not in out and out[0] in ("workspace", "compare")) or out[:2] in (
            ["plot", "map"], ["plot", "index"]) and "--count" not in out:
        out += ["--count", "3"]
    return out


def assert_inputs_intact(tmp: Path, args) -> None:
    """No command may write over one of its inputs (issue 9): the robot copy is unchanged."""
    if (tmp / "robot.csv").read_bytes() != Path(CROSSED).read_bytes():
        raise ContractViolation(f"an input was overwritten: {args}")


# ---------------------------------------------------------------------------------------------
# one case of each kind: "evaluated" or "refused", or ContractViolation / Mismatch


def check_robot_file(tmp: Path, case, pose_i: int, json_out: bool = True) -> str:
    """A generated robot file (:func:`robot_files`) evaluated by ``cablewec wec`` at one of the
    pool's poses: a printed result must equal :func:`reference_value` in status and value."""
    data, planar, m = case
    path = tmp / "robot.toml"
    path.write_bytes(data)
    poses = POSES_PLANAR if planar else POSES_SPATIAL
    pose = poses[pose_i % len(poses)]
    free = under_actuated_free(planar, m)
    rc, out, _ = run_checked(["wec", path, "--pose", pose, *free]
                             + (["--json"] if json_out else []))
    if rc == 2:
        return "refused"
    if not json_out:
        assert "WEC" in out, out
        return "evaluated"
    got = json.loads(out)
    # a result the engine handed to HiGHS is cablewec's reference, not the engine: tallied apart
    who = "handed" if got.get("solver") == "highs" else "evaluated"
    error = HandedMismatch if who == "handed" else Mismatch
    st_ref, v_ref = reference_value(path, pose, free=free[1::2])
    if got["status"] != STATUSES[st_ref].value:
        raise error(f"status {got['status']} vs the oracle {STATUSES[st_ref].value} ({who})")
    if st_ref == OPTIMAL:
        scale = float(np.sum(np.abs(got["tensions"]))) + 1.0
        if not agree(got["value"], v_ref, scale):
            raise error(f"value {got['value']!r} vs the oracle {v_ref!r} ({who})")
    return who


def check_command(tmp: Path, args) -> str:
    """A generated command line (:func:`command_lines`): the contract, ``--json`` output parses,
    no input overwritten."""
    args = materialise(args, tmp)
    rc, out, _ = run_checked(args)
    if rc == 0 and "--json" in args:
        json.loads(out)  # --json prints one JSON object
    assert_inputs_intact(tmp, args)
    return "evaluated" if rc == 0 else "refused"


def check_scale_invariance(tmp: Path, seed: int, planar: bool, m: int, torque: bool,
                           unit: str) -> str:
    """The same robot in metres and in mm / km (coordinates and pose x 1e-3 / 1e3): a force WEC
    is unchanged, a torque WEC scales with the length, both equal the oracle
    (:func:`reference_value`) at their scale; ``"handed"`` if the engine handed either to HiGHS."""
    rng = np.random.default_rng(seed)
    k = 1e-3 if unit == "mm" else 1e3
    base = generic_robot(rng, planar, m, gravity=planar and bool(rng.random() < 0.5))
    scaled = json.loads(json.dumps(base))
    for c in scaled["cable"]:
        c["anchor"] = [k * x for x in c["anchor"]]
        c["attachment"] = [k * x for x in c["attachment"]]
    p1 = tmp / "m.toml"
    p2 = tmp / f"{unit}.toml"
    p1.write_text(toml_text(base))
    p2.write_text(toml_text(scaled))
    dim = 2 if planar else 3
    pos = rng.uniform(-0.3, 0.3, dim)
    ang = rng.uniform(-10, 10, 1 if planar else 3)
    pose1 = ",".join(repr(float(v)) for v in [*pos, *ang])
    pose2 = ",".join(repr(float(v)) for v in [*(k * pos), *ang])
    g = (2 if planar else 3) if torque else 0
    opts = under_actuated_free(planar, m, g)
    free = opts[1::2]
    extra = (["--torque"] if torque else []) + opts
    r1 = run_checked(["wec", p1, "--pose", pose1, "--json", *extra])
    r2 = run_checked(["wec", p2, "--pose", pose2, "--json", *extra])
    assert r1[0] == r2[0] == 0
    a, b = json.loads(r1[1]), json.loads(r2[1])
    assert a["status"] == b["status"]
    query = dict(objective="torque" if torque else "force", free=free)
    for path, pose, res in ((p1, pose1, a), (p2, pose2, b)):
        st_ref, v_ref = reference_value(path, pose, **query)
        assert res["status"] == STATUSES[st_ref].value
        if st_ref == OPTIMAL:
            assert agree(res["value"], v_ref, float(np.sum(res["tensions"])) + 1.0)
    if a["status"] == "optimal":
        want = a["value"] * (k if torque else 1.0)
        assert agree(b["value"], want, (float(np.sum(b["tensions"])) + 1.0) * max(k, 1.0)), (
            a["value"], b["value"], k)
    return "handed" if "highs" in (a.get("solver"), b.get("solver")) else "evaluated"


# ---------------------------------------------------------------------------------------------
# many cases, tallied (scripts/fuzz.py)


def _scale_case(tmp: Path, case) -> str:
    try:
        return check_scale_invariance(tmp, *case)
    except ContractViolation:
        raise
    except AssertionError as e:
        raise Mismatch(f"mm / m / km or HiGHS: {str(e)[:300]}") from None


#: What ``drive`` runs: a strategy of cases and the check of one case.
KINDS = {
    "files": (st.tuples(robot_files(), st.integers(0, 20)),
              lambda tmp, case: check_robot_file(tmp, *case)),
    "commands": (command_lines(), check_command),
    "scales": (st.tuples(st.integers(0, 2**32 - 1), st.booleans(), st.integers(2, 16),
                         st.booleans(), st.sampled_from(["mm", "km"])), _scale_case),
}
MAX_EXAMPLES_SHOWN = 10


def drive(kind: str, count: int, seed: int, progress: bool) -> tuple[Counter, list]:
    """Run ``count`` generated cases of ``kind``; tallies and the first failing examples. A
    :class:`Mismatch` is a mismatch (a :class:`HandedMismatch`: ``handed_mismatches``, apart);
    anything else escaping a check (a contract violation, an exception, a hang) is a crash."""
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
            except HandedMismatch as e:
                tally["handed_mismatches"] += 1
                if len(examples) < MAX_EXAMPLES_SHOWN:
                    examples.append({"kind": kind, "handed_mismatch": str(e),
                                     "case": repr(case)[:400]})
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

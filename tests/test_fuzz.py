"""Input fuzzing (issue 5): hand-written robot files, CAD exports and broken command lines.

Every input either evaluates or is refused with ONE line on stderr starting ``cablewec: error:``
and exit status 2 -- never a traceback, a warning, a hang, or a half-written output. Robot files
are generated as TOML text (valid, and broken one thing at a time: non-numeric and non-finite
values, huge and tiny numbers, wrong vector lengths, unknown and missing keys, duplicate cables,
coplanar / collinear anchors, coincident attachment points, 2 to 16 cables, truncated and
non-UTF-8 files); command lines are generated for every command from pools of good and bad
values. Valid files are also checked for the number printed: it must equal an independent HiGHS
solve of Eq. 7 (``wrench_matrix`` + ``solve_frame_lp``, not the engine), and be invariant under a
change of length unit (mm, m, km).

Seeded: hypothesis runs derandomized with bounded example counts; a few real subprocesses check
what a shell sees.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import signal
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cablewec import tolerances as tol
from cablewec.cli import main
from cablewec.io.robot_file import load_robot
from cablewec.pose import parse_pose
from cablewec.query import make_query, rotate_rows
from cablewec.result import OPTIMAL, STATUSES
from cablewec.solvers.highs import solve_frame_lp
from cablewec.wrench_matrix import wrench_matrix
from conftest import EXAMPLES, ROOT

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
                import traceback

                pytest.fail(f"cablewec {' '.join(map(str, args))!r} raised "
                            f"{type(e).__name__}: {e}\n{traceback.format_exc()}")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    shown = [w for w in caught if not issubclass(w.category, (DeprecationWarning,
                                                              PendingDeprecationWarning))]
    assert not shown, (f"cablewec {' '.join(map(str, args))!r} warned: "
                       f"{[str(w.message) for w in shown]}")
    return rc, out.getvalue(), err.getvalue()


def assert_contract(args, rc: int, out: str, err: str) -> None:
    """Exit 0 (stderr: only ``cablewec: note:`` lines) or exit 2 with one ``cablewec: error:``
    line; no traceback anywhere."""
    what = f"cablewec {' '.join(map(str, args))!r}: rc {rc}, stderr {err!r}"
    assert "Traceback" not in err and "Traceback" not in out, what
    lines = err.splitlines()
    if rc == 2:
        assert len(lines) == 1 and err.endswith("\n"), what
        assert lines[0].startswith("cablewec: error: "), what
        assert len(lines[0]) > len("cablewec: error: ") + 5, what
    else:
        assert rc == 0, what
        assert all(ln.startswith("cablewec: note: ") for ln in lines), what
        assert out.strip(), what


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
            "cable_not_table"]))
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
                doc["plane"] = draw(st.sampled_from(["yz", "XY", "", 1]))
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


def reference_value(path: Path, pose_text: str, **query) -> tuple[int, float]:
    """An independent answer: the robot file read by ``load_robot``, W from ``wrench_matrix``,
    one HiGHS LP (``solve_frame_lp``) -- the engine is not involved."""
    robot = load_robot(path)
    q = make_query(robot, **query)
    W = wrench_matrix(robot, parse_pose(robot, pose_text), extra_wrench=q.extra_wrench)[0]
    st_, val, _ = solve_frame_lp(rotate_rows(q.frame, W), q.kind, q.lo, q.hi, q.t_min, q.t_max)
    return st_, val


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
# generated robot files


@fuzz(400)
@given(case=robot_files(), pose_i=st.integers(0, 20), json_out=st.booleans())
def test_generated_robot_files_evaluate_or_one_line_refusal(tmp_path, case, pose_i, json_out):
    data, planar, m = case
    path = tmp_path / "robot.toml"
    path.write_bytes(data)
    poses = POSES_PLANAR if planar else POSES_SPATIAL
    pose = poses[pose_i % len(poses)]
    free = under_actuated_free(planar, m)
    args = ["wec", path, "--pose", pose, *free] + (["--json"] if json_out else [])
    rc, out, err = run_checked(args)
    if rc == 2:
        return
    if not json_out:
        assert "WEC" in out
        return
    got = json.loads(out)
    st_ref, v_ref = reference_value(path, pose, free=free[1::2])
    assert got["status"] == STATUSES[st_ref].value, (got["status"], st_ref, data)
    if st_ref == OPTIMAL:
        scale = float(np.sum(np.abs(got["tensions"]))) + 1.0
        assert agree(got["value"], v_ref, scale), (got["value"], v_ref, data)


@fuzz(40)
@given(seed=st.integers(0, 2**32 - 1), planar=st.booleans(), m=st.integers(2, 16),
       torque=st.booleans(), unit=st.sampled_from(["mm", "km"]))
def test_scale_invariance_mm_m_km(tmp_path, seed, planar, m, torque, unit):
    """The same robot in metres and in mm / km (coordinates and pose x 1e-3 / 1e3): a force WEC
    is unchanged, a torque WEC scales with the length, both equal HiGHS at their scale."""
    rng = np.random.default_rng(seed)
    k = 1e-3 if unit == "mm" else 1e3
    base = generic_robot(rng, planar, m, gravity=planar and bool(rng.random() < 0.5))
    scaled = json.loads(json.dumps(base))
    for c in scaled["cable"]:
        c["anchor"] = [k * x for x in c["anchor"]]
        c["attachment"] = [k * x for x in c["attachment"]]
    p1 = tmp_path / "m.toml"
    p2 = tmp_path / f"{unit}.toml"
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
    "--solver": ["auto", "highs", "glpk"],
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


def _materialise(args, tmp: Path) -> list[str]:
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


@fuzz(600)
@given(args=command_lines())
def test_generated_command_lines_every_command(tmp_path, args):
    args = _materialise(args, tmp_path)
    rc, out, err = run_checked(args)
    if rc == 0 and "--json" in args:
        json.loads(out)  # --json prints one JSON object
    assert_inputs_intact(tmp_path, args)


def assert_inputs_intact(tmp: Path, args) -> None:
    """No command may write over one of its inputs (issue 9): the robot copy is unchanged."""
    assert (tmp / "robot.csv").read_bytes() == Path(CROSSED).read_bytes(), args


# ---------------------------------------------------------------------------------------------
# the list, case by case


def _file(tmp_path: Path, text: str | bytes, name="r.toml") -> str:
    p = tmp_path / name
    p.write_bytes(text if isinstance(text, bytes) else text.encode())
    return str(p)


PLANAR_OK = toml_text({"model": "planar", "plane": "xy", "tension": {"min": 1.0, "max": 50.0},
                       "cable": [{"anchor": [-1.0, -1.0], "attachment": [0.0, 0.0]},
                                 {"anchor": [1.0, -1.0], "attachment": [0.0, 0.0]},
                                 {"anchor": [0.0, 1.0], "attachment": [0.0, 0.0]}]})

BROKEN_FILES = [
    ("nan anchor", PLANAR_OK.replace("[-1.0, -1.0]", "[nan, -1.0]"), "cable[1].anchor"),
    ("inf attachment", PLANAR_OK.replace("[0.0, 0.0]", "[inf, 0.0]", 1), "cable[1].attachment"),
    ("-inf tension", PLANAR_OK.replace("max = 50.0", "max = -inf"), "tension.max"),
    ("nan tension", PLANAR_OK.replace("min = 1.0", "min = nan"), "tension.min"),
    ("huge coordinate", PLANAR_OK.replace("[1.0, -1.0]", "[1e300, -1.0]"), "cable[2].anchor"),
    ("text number", PLANAR_OK.replace("[0.0, 1.0]", "[\"zero\", 1.0]"), "cable[3].anchor"),
    ("bool number", PLANAR_OK.replace("min = 1.0", "min = true"), "tension.min"),
    ("3-vector in planar", PLANAR_OK.replace("[0.0, 1.0]", "[0.0, 1.0, 2.0]"), "cable[3].anchor"),
    ("one cable", PLANAR_OK.split("[[cable]]")[0] + "[[cable]]" + PLANAR_OK.split("[[cable]]")[1],
     "cable"),
    ("no cables", PLANAR_OK.split("[[cable]]")[0], "cable"),
    ("truncated", PLANAR_OK[: PLANAR_OK.rindex("anchor") + 9], "not valid TOML"),
    ("truncated mid-key", PLANAR_OK[:25], "not valid TOML"),
    ("empty", "", "model"),
    ("non-UTF-8", PLANAR_OK.encode()[:10] + b"\xff\xfe" + PLANAR_OK.encode()[10:], "UTF-8"),
    ("latin-1 comment", "# r\xe9sum\xe9\n".encode("latin-1") + PLANAR_OK.encode(), "UTF-8"),
    ("misspelt key", PLANAR_OK.replace("attachment", "attachement", 1), "did you mean"),
    ("model typo", PLANAR_OK.replace('"planar"', '"planer"'), "model"),
    ("plane missing", PLANAR_OK.replace('plane = "xy"\n', ""), "plane"),
    ("min > max", PLANAR_OK.replace("min = 1.0", "min = 80.0"), "tension"),
    ("negative min", PLANAR_OK.replace("min = 1.0", "min = -1.0"), "tension.min"),
    ("negative mass", PLANAR_OK + "\n[platform]\nmass = -2.0\n", "platform"),
]


@pytest.mark.parametrize("label, text, needle", BROKEN_FILES, ids=[c[0] for c in BROKEN_FILES])
def test_broken_files_one_line_naming_file_and_field(tmp_path, label, text, needle):
    path = _file(tmp_path, text)
    for cmd in (["wec", path, "--pose", "0,0"], ["map", path, "-g", "x=0:0.1:2"],
                ["sweep", path, "--pose", "0,0", "--step", "90"]):
        rc, out, err = run_checked(cmd)
        assert rc == 2 and out == ""
        assert "r.toml" in err and needle in err, err


GEOMETRY_FILES = {
    # duplicate cables, collinear and coplanar anchors, coincident attachment points: legal
    # robots, evaluated (often infeasible or singular) -- never a crash
    "duplicate cables": PLANAR_OK + "\n[[cable]]\nanchor = [0.0, 1.0]\nattachment = [0.0, 0.0]\n",
    "collinear anchors": toml_text({
        "model": "planar", "plane": "xy", "tension": {"min": 0.0, "max": 10.0},
        "cable": [{"anchor": [x, 0.0], "attachment": [0.0, 0.0]} for x in (-2.0, -1.0, 1.5)]}),
    "coplanar anchors spatial": toml_text({
        "model": "spatial", "tension": {"min": 0.5, "max": 10.0},
        "cable": [{"anchor": [math.cos(a), math.sin(a), 1.0], "attachment": [0.0, 0.0, 0.0]}
                  for a in np.linspace(0, 2 * np.pi, 7)[:-1]]}),
    "coincident attachments": toml_text({
        "model": "spatial", "tension": {"min": 0.5, "max": 10.0},
        "cable": [{"anchor": list(v), "attachment": [0.1, 0.1, 0.1]}
                  for v in np.vstack([np.eye(3), -np.eye(3), [[1, 1, 1], [-1, -1, 1]]])]}),
    "16 cables": toml_text(generic_robot(np.random.default_rng(16), False, 16)),
    "2 cables spatial": toml_text(generic_robot(np.random.default_rng(2), False, 2)),
}


@pytest.mark.parametrize("label", sorted(GEOMETRY_FILES))
def test_degenerate_but_legal_geometry_evaluates(tmp_path, label):
    path = _file(tmp_path, GEOMETRY_FILES[label])
    planar = '"planar"' in GEOMETRY_FILES[label]
    pose = "0,0" if planar else "0,0,0"
    free = [] if "2 cables" not in label else ["--free", "f_o1", "--free", "f_o2", "--free",
                                               "t_d", "--free", "t_o1"]
    rc, out, _ = run_checked(["wec", path, "--pose", pose, "--json", *free])
    assert rc == 0
    got = json.loads(out)
    query = {"free": [f for f in free if f != "--free"]}
    st_ref, v_ref = reference_value(Path(path), pose, **query)
    assert got["status"] == STATUSES[st_ref].value
    if st_ref == OPTIMAL:
        assert agree(got["value"], v_ref, float(np.sum(got["tensions"])) + 1.0)
    # and a small map and a sweep over the same robot
    grid = ["-g", "x=-0.3:0.3:3", "-g", "y=-0.3:0.3:3"]
    run_checked(["map", path, *grid, *free])
    run_checked(["sweep", path, "--pose", pose, *(["--step", "45"] if planar else
                                                  ["--directions", "7"]), *free])


BROKEN_ARGS = [
    ("grid count 0", ["map", CROSSED, "--grid", "x=0:1:0"], "COUNT"),
    ("grid count negative", ["map", CROSSED, "--grid", "x=0:1:-4"], "COUNT"),
    ("grid count not integer", ["map", CROSSED, "--grid", "x=0:1:2.5"], "COUNT"),
    ("grid count 0 workspace", ["workspace", CROSSED, "--grid", "x=0:1:0"], "COUNT"),
    ("grid count 0 plot map", ["plot", "map", CROSSED, "--grid", "y=0:1:0"], "COUNT"),
    ("grid count 0 compare", ["compare", CROSSED, "--grid", "x=0:1:0"], "COUNT"),
    ("grid count 0 plot index", ["plot", "index", CROSSED, "--grid", "x=0:1:0"], "COUNT"),
    ("grid unknown axis", ["map", CROSSED, "--grid", "z=0:1:3"], "unknown axis"),
    ("grid too large", ["map", CROSSED, "-g", "x=0:1:100000", "-g", "y=0:1:100000"], "points"),
    ("component fix", ["wec", CROSSED, "--pose", "0,0", "--fix", "f_z=1"], "unknown component"),
    ("component bound", ["wec", SPATIAL, "--pose", "0,0,0", "--bound", "torque=0:1"],
     "unknown component"),
    ("component free", ["sweep", CROSSED, "--pose", "0,0", "--free", "f_o2"],
     "unknown component"),
    ("component map", ["map", SUSP, "-g", "x=0:1:2", "--bound", "f_z=0:5"], "unknown component"),
    ("objective fixed", ["wec", CROSSED, "--pose", "0,0", "--fix", "f_d=1"], "objective"),
    ("bound empty", ["wec", CROSSED, "--pose", "0,0", "--bound", "f_o=inf:inf"], "admit no value"),
    ("too many fixed", ["wec", str(EXAMPLES / "suspended_2.toml"), "--pose", "0,0"],
     "min(n-1, m-1)"),
    ("direction zero", ["wec", CROSSED, "--pose", "0,0", "-d", "0,0"], "non-zero"),
    ("direction nan", ["wec", SPATIAL, "--pose", "0,0,0", "-d", "nan,0,1"], "finite"),
    ("direction normal", ["wec", CROSSED, "--pose", "0,0", "-d", "+z"], "normal to the plane"),
    ("direction word", ["wec", CROSSED, "--pose", "0,0", "-d", "north"], "direction"),
    ("direction not rotation", ["wec", SPATIAL, "--pose", "0,0,0", "-d", "1,0,0,0,1,0,0,0,2"],
     "rotation"),
    ("direction 4 numbers", ["wec", SPATIAL, "--pose", "0,0,0", "-d", "1,0,0,0"], "direction"),
    ("direction bad axis", ["wec", SPATIAL, "--pose", "0,0,0", "-d", "rw:30"], "rotation"),
    ("direction map", ["map", CROSSED, "-g", "x=0:1:2", "-d", "+q"], "direction"),
    ("pose nan", ["wec", CROSSED, "--pose", "nan,0"], "finite"),
    ("pose huge", ["sweep", CROSSED, "--pose", "1e300,0"], "magnitude"),
    ("pose zero-length cable", ["wec", CROSSED, "--pose", "1.2,-0.9"], "zero-length"),
    ("tension order", ["workspace", CROSSED, "--tension", "50:5", "--count", "3"], "tension"),
    ("tension huge", ["wec", CROSSED, "--pose", "0,0", "--tension", "0:1e308"], "magnitude"),
    ("step zero", ["sweep", CROSSED, "--pose", "0,0", "--step", "0"], "step"),
    ("step not dividing", ["plot", "polar", CROSSED, "--pose", "0,0", "--step", "7"], "divide"),
    ("directions zero", ["sweep", SPATIAL, "--pose", "0,0,0", "--directions", "0"],
     "directions"),
    ("workspace kind", ["workspace", CROSSED, "--kind", "swe"], "sew"),
    ("plot index spatial", ["plot", "index", SPATIAL], "planar"),
    ("plot index name", ["plot", "index", CROSSED, "--index", "iso"], "index"),
    ("plot map style", ["plot", "map", CROSSED, "--style", "flat", "--count", "3"], "style"),
    ("plot point outline spatial", ["plot", "point", SPATIAL, "--pose", "0,0,0", "-w", "sew"],
     "planar"),
    ("plot unknown", ["plot", "pie", CROSSED], "No such command"),
    ("compare models", ["compare", CROSSED, SPATIAL], "cannot compare"),
    ("compare planes", ["compare", CROSSED, SUSP], "cannot compare"),
    ("compare missing file", ["compare", CROSSED, "/nonexistent/r.toml"], "no such file"),
    ("output suffix", ["map", CROSSED, "-g", "x=0:1:2", "--out", "x.xls"], "format"),
    ("output dir missing", ["sweep", CROSSED, "--pose", "0,0", "--out", "/no/such/dir/a.csv"],
     "does not exist"),
    ("figure suffix", ["plot", "polar", CROSSED, "--pose", "0,0", "-o", "a.gif"], "format"),
    ("solver", ["wec", CROSSED, "--pose", "0,0", "--solver", "cplex"], "solver"),
    ("missing pose", ["wec", CROSSED], "--pose"),
    ("unknown option", ["map", CROSSED, "-g", "x=0:1:2", "--colour", "red"], "No such option"),
    ("unknown command", ["wecc", CROSSED], "No such command"),
    ("robot is a directory", ["wec", str(ROOT), "--pose", "0,0"], "directory"),
    ("paper output dir missing", ["paper", "--out", "/no/such/dir/figs"], "does not exist"),
]


@pytest.mark.parametrize("label, args, needle", BROKEN_ARGS, ids=[c[0] for c in BROKEN_ARGS])
def test_broken_arguments_every_command(label, args, needle):
    rc, out, err = run_checked(args)
    assert rc == 2, err
    assert needle in err, err


def test_refusal_leaves_existing_outputs_intact(tmp_path):
    """Nothing already written is lost or half-written: an existing output survives every
    refusal byte for byte, and no temporary file is left behind."""
    precious = tmp_path / "out.csv"
    precious.write_bytes(b"precious,data\n1,2\n")
    fig = tmp_path / "fig.png"
    fig.write_bytes(b"not really a png")
    refusals = [
        ["map", CROSSED, "-g", "x=0:1:0", "--out", precious],
        ["map", CROSSED, "-g", "x=0:1:3", "--fix", "f_q=0", "--out", precious],
        ["map", _file(tmp_path, b"\xff", "bad.toml"), "-g", "x=0:1:3", "--out", precious],
        ["sweep", CROSSED, "--pose", "nan,0", "--out", precious],
        ["plot", "map", CROSSED, "--count", "3", "-o", precious, "-o", "/no/dir/f.png"],
        ["plot", "map", CROSSED, "--count", "3", "-o", fig, "-o", tmp_path / "x.bad"],
        ["workspace", CROSSED, "--kind", "xyz", "-o", fig, "-o", precious],
        ["compare", CROSSED, SPATIAL, "-o", precious],
    ]
    for args in refusals:
        rc, _, err = run_checked(args)
        assert rc == 2, err
        assert precious.read_bytes() == b"precious,data\n1,2\n"
        assert fig.read_bytes() == b"not really a png"
        assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml", "fig.png", "out.csv"]


def test_out_of_memory_is_one_line(monkeypatch):
    """A grid too large for the machine: one line and exit 2, not a MemoryError traceback."""
    import cablewec.analyses.wec_map as wec_map_mod

    def no_memory(*args, **kwargs):
        raise MemoryError("simulated")

    monkeypatch.setattr(wec_map_mod, "wec_map", no_memory)
    rc, out, err = run_checked(["map", CROSSED, "-g", "x=0:1:3"])
    assert rc == 2 and "out of memory" in err


# ---------------------------------------------------------------------------------------------
# known bugs in modules this file's author may not edit (tracked, strict)


@pytest.mark.parametrize("workspace", ["sew", "sfw"])
def test_plot_index_empty_workspace(workspace):
    """``cablewec plot index examples/suspended_4.toml`` (its SEW is empty): was a traceback."""
    rc, out, err = run_checked(["plot", "index", SUSP, "-w", workspace, "--count", "3"])
    assert rc == 0


# ---------------------------------------------------------------------------------------------
# what a shell sees: real processes


SUBPROCESS_CASES = [
    (["wec", "BAD_UTF8", "--pose", "0,0"], "UTF-8"),
    (["wec", "TRUNCATED", "--pose", "0,0"], "not valid TOML"),
    (["wec", "HUGE", "--pose", "0,0"], "magnitude"),
    (["map", CROSSED, "--grid", "x=0:1:0"], "COUNT"),
    (["compare", CROSSED, SPATIAL, "--count", "3"], "cannot compare"),
]


@pytest.mark.parametrize("args, needle", SUBPROCESS_CASES, ids=[c[0][0] + ":" + c[1]
                                                                 for c in SUBPROCESS_CASES])
def test_real_process_one_line_exit_2(tmp_path, args, needle):
    files = {"BAD_UTF8": PLANAR_OK.encode().replace(b"planar", b"pl\xe4nar"),
             "TRUNCATED": PLANAR_OK.encode()[:-12],
             "HUGE": PLANAR_OK.replace("[0.0, 1.0]", "[0.0, 1e300]").encode()}
    argv = [str(_file(tmp_path, files[a], a + ".toml")) if a in files else a for a in args]
    proc = subprocess.run([sys.executable, "-m", "cablewec.cli", *argv], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("cablewec: error: "), \
        proc.stderr
    assert needle in proc.stderr and "Traceback" not in proc.stderr


def test_real_process_degenerate_robot_evaluates_quietly(tmp_path):
    """A legal but degenerate robot (collinear anchors, point platform) in a real process: exit
    0, nothing on stderr (no numpy warnings), a number or an honest status on stdout."""
    path = _file(tmp_path, GEOMETRY_FILES["collinear anchors"])
    proc = subprocess.run([sys.executable, "-m", "cablewec.cli", "map", path, "-g",
                           "x=-0.5:0.5:5", "-g", "y=-0.5:0.5:5", "--json"], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    d = json.loads(proc.stdout)
    assert d["count"] == 25


# ---------------------------------------------------------------------------------------------
# scripts/fuzz.py: the same generators at scale, tallied


def _fuzz_script():
    import importlib.util

    spec = importlib.util.spec_from_file_location("fuzz_script", ROOT / "scripts" / "fuzz.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_fuzz_script_tallies_and_catches_planted_failures(monkeypatch):
    fz = _fuzz_script()
    try:
        tally, examples = fz.drive("files", 30, 7, False)
        assert tally["cases"] == 30 and tally["crashes"] == tally["mismatches"] == 0
        assert tally["evaluated"] > 0 and tally["refused"] > 0
        assert tally["evaluated"] + tally["refused"] == 30 and not examples
        # a wrong reference number is a mismatch; an exception escaping main is a crash
        monkeypatch.setattr(sys.modules[__name__], "reference_value",
                            lambda *a, **k: (OPTIMAL, 1e6))
        tally, examples = fz.drive("files", 30, 7, False)
        assert tally["mismatches"] > 0 and examples and "mismatch" in examples[0]
        monkeypatch.undo()
        import cablewec.cli as cli_mod

        def boom(argv):
            raise RuntimeError("planted")

        monkeypatch.setattr(sys.modules[__name__], "main", boom)
        tally, examples = fz.drive("commands", 10, 7, False)
        assert tally["crashes"] == 10 and "planted" in examples[0]["crash"]
        assert cli_mod.main is not boom
    finally:
        fz.tf.run_checked = fz._run_checked  # the script patched the contract check

"""The Python API's arguments (issue 22, item 5): a value of the wrong type is one
:class:`~cablewec._base.errors.CablewecError` line naming the parameter, never a ``TypeError`` from
pathlib, a comparison or numpy; and the natural forms are taken (an array of poses, one name as
``vary``).

The hostile run calls every public function of ``cablewec`` (and the results' ``plot`` /
``to_xarray`` / ``to_pandas`` / ``outline`` options) with wrong values for every parameter, one
at a time and then several at once (seeded): each call works or raises CablewecError.
"""

from __future__ import annotations

import inspect
import random
import warnings

import matplotlib.pyplot as plt
import numpy as np
import pytest

import cablewec as cw
from cablewec._base.errors import CablewecError
from tests.cases import EXAMPLES

CROSSED = EXAMPLES / "planar_crossed.toml"
STRAIGHT = EXAMPLES / "planar_straight.toml"
SPATIAL = EXAMPLES / "spatial_8.toml"
TOPOLOGY = EXAMPLES / "tasks" / "planar_topology.toml"
CASPR = EXAMPLES.parent / "tests" / "data" / "caspr"

BAD = [None, "a", "", 5, 1.5, True, -1, [], {}, (1, 2, 3), np.zeros((2, 7)), np.array([np.nan]),
       float("nan"), float("inf"), object(), "\uff11", b"x"]

TASK = """\
name = "tiny"
robot_kind = "planar"

[region]
grid = { x = [-0.1, 0.1, 2], y = [-0.1, 0.1, 2] }

[[requirement]]
name = "push"
directions = "+x"
min = 1.0

[design]
vary = ["topology"]
t_max = [10.0, 400.0]
"""

G = {"x": (-0.5, 0.5, 2), "y": (-0.5, 0.5, 2)}


@pytest.fixture(scope="module")
def setting(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("api_validation")
    (tmp / "task.toml").write_text(TASK)
    r = cw.load_robot(CROSSED)
    rs = cw.load_robot(STRAIGHT)
    return {"tmp": tmp, "task": tmp / "task.toml", "r": r, "rs": rs, "q": cw.make_query(r),
            "wres": cw.wec(r, [0, 0]), "wsres": cw.workspace(r, G),
            "lmap": cw.map(r, G, lose=1), "mres": cw.map(r, G), "cres": cw.compare([r, rs], G),
            "sres": cw.sweep(r, [0, 0], step=90)}


def calls(s) -> dict:
    """name -> (function, positional args, keywords, the parameters to try wrong values in)."""
    r, rs = s["r"], s["rs"]
    robot_dict = {"model": "planar", "plane": "xy", "tension": {"min": 1.0, "max": 2.0},
                  "cable": [{"anchor": [1.0, 0.0], "attachment": [0.0, 0.0]},
                            {"anchor": [-1.0, 0.5], "attachment": [0.0, 0.0]},
                            {"anchor": [-1.0, -0.5], "attachment": [0.0, 0.0]}]}
    query_kw = ["direction", "torque", "fix", "bound", "free", "tension", "external_wrench"]
    return {
        "wec": (cw.wec, (r, [0, 0]), {}, ["robot", "pose", "query", *query_kw, "solver",
                                          "degrees", "lose"]),
        "map": (cw.map, (r, G), {}, ["robot", "grid", "query", "pose", "euler", "workspace",
                                     "count", "slices", *query_kw, "solver", "degrees",
                                     "progress", "lose"]),
        "map poses": (cw.map, (r,), {"poses": [[0, 0]]}, ["poses", "pose", "euler", "degrees"]),
        "sweep": (cw.sweep, (r, [0, 0]), {"step": 90}, ["robot", "pose", "query", "step",
                                                       "directions", *query_kw[1:], "solver",
                                                       "exact", "degrees", "progress", "lose"]),
        "workspace": (cw.workspace, (r, G), {}, ["robot", "grid", "kind", "pose", "euler",
                                                 "count", "slices", "tension",
                                                 "external_wrench", "solver", "degrees",
                                                 "progress"]),
        "workspace poses": (cw.workspace, (r,), {"poses": [[0, 0]]}, ["poses", "pose"]),
        "compare": (cw.compare, ([r, rs], G), {}, ["robots", "grid", "pose", "euler",
                                                   "workspace", "count", *query_kw, "solver",
                                                   "degrees", "progress"]),
        "compare poses": (cw.compare, ([r, rs],), {"poses": [[0, 0]]}, ["poses"]),
        "check": (cw.check, (r, s["task"]), {}, ["robot", "task", "lose", "solver", "progress"]),
        "optimise": (cw.optimise, (rs, s["task"]), {}, ["robot", "task", "vary", "objective",
                                                        "lose", "method", "budget", "seed",
                                                        "solver", "runner", "progress"]),
        "evaluate": (cw.evaluate, (r, np.zeros((1, 3)), s["q"]), {},
                     ["robot", "poses", "query", "directions", "solver", "tensions",
                      "chunk_size", "progress", "lose"]),
        "load_robot": (cw.load_robot, (CROSSED,), {}, ["path"]),
        "load_task": (cw.load_task, (s["task"],), {}, ["path"]),
        "make_query": (cw.make_query, (r,), {}, ["robot", "objective", "direction", "fix",
                                                 "bound", "free", "tension", "extra_wrench"]),
        "parse_grid": (cw.parse_grid, (r, ["x=0:1:2"]), {}, ["robot", "specs", "base_pose"]),
        "parse_pose": (cw.parse_pose, (r, "0,0"), {}, ["robot", "text", "euler", "quat"]),
        "structure_matrix": (cw.structure_matrix, (r, np.zeros((1, 3))), {},
                             ["robot", "poses", "strict"]),
        "wrench_matrix": (cw.wrench_matrix, (r, np.zeros((1, 3))), {},
                          ["robot", "poses", "extra_wrench", "strict"]),
        "write_robot": (cw.write_robot, (r, "out.toml"), {}, ["robot", "path", "header"]),
        "write_caspr": (cw.write_caspr, (r, "caspr_out"), {}, ["robot", "out_dir", "name",
                                                               "pose"]),
        "read_caspr": (cw.read_caspr, (CASPR / "CoGiRo_bodies.xml", CASPR / "CoGiRo_cables.xml"),
                       {}, ["bodies", "cables", "cable_set", "name"]),
        "robot_from_dict": (cw.robot_from_dict, (robot_dict,), {}, ["data", "source"]),
        "Robot": (cw.Robot, (), {"model": "planar", "plane": "xy",
                                 "anchors": [[-1, -1], [1, -1], [1, 1], [-1, 1]],
                                 "attachments": [[0, 0]] * 4, "t_min": 1, "t_max": 10},
                  ["model", "anchors", "attachments", "t_min", "t_max", "plane", "mass",
                   "gravity", "external_wrench", "name", "com", "wrench_point", "named_poses",
                   "pulley_radius", "pulley_axis"]),
        "WecResult.plot": (s["wres"].plot, (), {}, ["workspace"]),
        "WecMap.plot": (s["lmap"].plot, (), {}, ["style"]),
        "Workspace.outline": (s["wsres"].outline, (), {}, ["index"]),
        "WorkspaceMap.to_xarray": (s["mres"].to_xarray, (), {}, ["labels"]),
        "Workspace.to_xarray": (s["wsres"].to_xarray, (), {}, ["labels"]),
        "WecSweep.to_xarray": (s["sres"].to_xarray, (), {}, ["labels"]),
        "Comparison.to_xarray": (s["cres"].to_xarray, (), {}, ["labels"]),
        "Comparison.to_pandas": (s["cres"].to_pandas, (), {}, ["table"]),
    }


def public_functions() -> set[str]:
    return {n for n in cw.__all__ if inspect.isfunction(getattr(cw, n))}


def test_every_public_function_is_tried(setting):
    tried = {n for n in calls(setting) if n in cw.__all__}
    assert public_functions() <= tried, public_functions() - tried


def call_with(f, args, kw, sig, values: dict):
    a, k = list(args), dict(kw)
    names = list(sig.parameters) if sig is not None else []
    for p, v in values.items():
        if p in names and names.index(p) < len(a):
            a[names.index(p)] = v
        else:
            k[p] = v
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return f(*a, **k)


def outcome(f, args, kw, sig, values: dict) -> str | None:
    """None if the call works or raises CablewecError (with a one-line message), else what
    went wrong."""
    try:
        call_with(f, args, kw, sig, values)
    except CablewecError as e:
        if "\n" in str(e):
            return f"a message of several lines: {str(e)!r}"
    except Exception as e:  # noqa: BLE001 -- the point of the test
        return f"{type(e).__name__}: {str(e)[:120]}"
    finally:
        plt.close("all")
    return None


@pytest.mark.parametrize("name", ["wec", "map", "map poses", "sweep", "workspace",
                                  "workspace poses", "compare", "compare poses", "check",
                                  "optimise", "evaluate", "load_robot", "load_task",
                                  "make_query", "parse_grid", "parse_pose", "structure_matrix",
                                  "wrench_matrix", "write_robot", "write_caspr", "read_caspr",
                                  "robot_from_dict", "Robot", "WecResult.plot", "WecMap.plot",
                                  "Workspace.outline", "WorkspaceMap.to_xarray",
                                  "Workspace.to_xarray", "WecSweep.to_xarray",
                                  "Comparison.to_xarray", "Comparison.to_pandas"])
def test_wrong_values_for_every_parameter(setting, tmp_path, monkeypatch, name):
    monkeypatch.chdir(tmp_path)  # the writers' relative paths ("a", "out.toml") land here
    f, args, kw, params = calls(setting)[name]
    try:
        sig = inspect.signature(f)
    except (TypeError, ValueError):
        sig = None
    assert outcome(f, args, kw, sig, {}) is None, f"the base call of {name} fails"
    problems = []
    for p in params:
        for v in BAD:
            why = outcome(f, args, kw, sig, {p: v})
            if why:
                problems.append(f"{name}({p}={v!r:.20}): {why}")
    assert problems == [], "\n".join(problems)


@pytest.mark.parametrize("name", ["wec", "map", "sweep", "optimise", "make_query", "evaluate"])
def test_wrong_values_for_several_parameters_at_once(setting, tmp_path, monkeypatch, name):
    """Seeded: 40 calls, each with 2 or 3 parameters wrong at once."""
    monkeypatch.chdir(tmp_path)
    f, args, kw, params = calls(setting)[name]
    sig = inspect.signature(f)
    rng = random.Random(22)
    problems = []
    for _ in range(40):
        chosen = rng.sample(params, rng.choice((2, 3)))
        values = {p: rng.choice(BAD) for p in chosen}
        why = outcome(f, args, kw, sig, values)
        if why:
            problems.append(f"{name}({values!r:.80}): {why}")
    assert problems == [], "\n".join(problems)


# -- the issue's cases ---------------------------------------------------------------------------
def test_the_issues_type_errors_are_one_line_naming_the_parameter():
    cases = [
        (lambda: cw.optimise(STRAIGHT, TOPOLOGY, seed="a"), "seed"),
        (lambda: cw.map(CROSSED, G, progress=5), "progress"),
        (lambda: cw.map(CROSSED, G, count=True), "count"),
        (lambda: cw.optimise(STRAIGHT, TOPOLOGY, budget=2.5), "budget"),
        (lambda: cw.wec(CROSSED, [0, 0], lose=True), "lose"),
        (lambda: cw.wec(CROSSED, [0, 0], torque="yes"), "torque"),
        (lambda: cw.sweep(CROSSED, [0, 0], progress=True), "progress"),
        (lambda: cw.wec(CROSSED, [0, 0], free=5), "free"),
        (lambda: cw.wec(CROSSED, [0, 0], fix=5), "fix"),
        (lambda: cw.wec(CROSSED, [0, 0], bound={"f_o": 5}), "bound"),
    ]
    for call, field in cases:
        with pytest.raises(CablewecError) as e:
            call()
        assert e.value.field == field and "\n" not in str(e.value), (field, str(e.value))


def test_one_name_is_one_design_variable():
    """``vary="topology"`` is the variable topology (it said: unknown design variable 't')."""
    one = cw.optimise(STRAIGHT, TOPOLOGY, vary="topology")
    listed = cw.optimise(STRAIGHT, TOPOLOGY, vary=["topology"])
    assert one.best_candidate.order == listed.best_candidate.order
    assert one.to_dict()["best"] == listed.to_dict()["best"]
    with pytest.raises(CablewecError, match="unknown design variable 'topologyy'"):
        cw.optimise(STRAIGHT, TOPOLOGY, vary="topologyy")
    with pytest.raises(CablewecError) as e:
        cw.optimise(STRAIGHT, TOPOLOGY, vary=["topology", 3])
    assert e.value.field == "vary"


def test_a_single_free_name_is_one_component():
    a = cw.wec(SPATIAL, [0.2, 0.4, 0], direction="+z", free="t_d")
    b = cw.wec(SPATIAL, [0.2, 0.4, 0], direction="+z", free=["t_d"])
    assert a.value == b.value


# -- poses as an array ---------------------------------------------------------------------------
def write_csv(path, names, rows):
    path.write_text(",".join(names) + "\n" + "".join(",".join(repr(float(v)) for v in row) + "\n"
                                                     for row in rows))
    return path


def same_map(a, b):
    np.testing.assert_array_equal(a.values, b.values)
    np.testing.assert_array_equal(a.status, b.status)
    ca, cb = a.grid.coordinates(), b.grid.coordinates()
    assert ca.keys() == cb.keys()
    for k in ca:
        np.testing.assert_array_equal(ca[k], cb[k])


def test_poses_array_equals_the_same_poses_in_a_file(tmp_path):
    rows = [[-0.2, 0.2, 0.0], [0.1, -0.3, 30.0], [0.0, 0.0, -45.0]]
    f = write_csv(tmp_path / "p.csv", ["x", "y", "angle"], rows)
    from_file = cw.map(CROSSED, poses=f, direction="+y")
    same_map(cw.map(CROSSED, poses=np.array(rows), direction="+y"), from_file)
    same_map(cw.map(CROSSED, poses=rows, direction="+y"), from_file)  # a list of lists
    # radians with degrees=False, as every angle given as a number
    rad = np.array(rows)
    rad[:, 2] = np.radians(rad[:, 2])
    same_map(cw.map(CROSSED, poses=rad, direction="+y", degrees=False), from_file)
    # the issue's own call: zeros (P, pose_dim)
    z = cw.map(CROSSED, poses=np.zeros((3, 3)))
    assert z.values.shape == (3,) and np.all(z.values == z.values[0])


def test_poses_array_of_positions_takes_the_orientation_from_pose(tmp_path):
    rows = [[-0.2, 0.2], [0.1, -0.3]]
    f = write_csv(tmp_path / "p.csv", ["x", "y"], rows)
    same_map(cw.map(CROSSED, poses=rows, pose=[0, 0, 15]),
             cw.map(CROSSED, poses=f, pose=[0, 0, 15]))


def test_spatial_poses_array_in_another_euler_convention(tmp_path):
    rows = [[0.2, 0.4, 0.0, 10.0, -20.0, 30.0], [0.0, 0.1, 0.2, 0.0, 0.0, 90.0]]
    f = write_csv(tmp_path / "p.csv", ["x", "y", "z", "rx", "ry", "rz"], rows)
    for euler in (None, "XYZ"):
        same_map(cw.map(SPATIAL, poses=rows, euler=euler, direction="+z"),
                 cw.map(SPATIAL, poses=f, euler=euler, direction="+z"))


def test_poses_array_for_workspace_and_compare(tmp_path):
    rows = [[-0.2, 0.2, 0.0], [0.9, 0.9, 0.0]]
    f = write_csv(tmp_path / "p.csv", ["x", "y", "angle"], rows)
    ws_a, ws_f = cw.workspace(CROSSED, poses=rows), cw.workspace(CROSSED, poses=f)
    np.testing.assert_array_equal(ws_a.mask, ws_f.mask)
    ca = cw.compare([CROSSED, STRAIGHT], poses=rows)
    cf = cw.compare([CROSSED, STRAIGHT], poses=f)
    for a, b in zip(ca.maps, cf.maps, strict=True):
        same_map(a, b)


@pytest.mark.parametrize("poses, match", [
    (np.zeros((3, 5)), r"shape \(P, 3\)"),
    (np.zeros((0, 3)), r"shape \(P, 3\)"),
    (np.zeros((2, 3, 1)), r"shape \(P, 3\)"),
    ([[0, 0], [0]], "numbers"),
    ([[0, np.nan]], "numbers"),
    ([[0, np.inf]], "numbers"),
    ([[True, False]], "numbers"),
    ([[0, 1e13]], "at most"),
    (5, "path of"),
])
def test_bad_poses_arrays_are_one_line(poses, match):
    with pytest.raises(CablewecError, match=match) as e:
        cw.map(CROSSED, poses=poses)
    assert e.value.field == "poses" and "\n" not in str(e.value)

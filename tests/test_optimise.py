"""Layout search (cablewec.model.design, analyses.layout_score, analyses.optimise, the CLI)."""

from __future__ import annotations

import dataclasses
import itertools
import json
import math

import numpy as np
import pytest

from cablewec._base.errors import CablewecError
from cablewec.analyses.check import check, region_poses
from cablewec.analyses.layout_score import LayoutScorer
from cablewec.analyses.optimise import optimise
from cablewec.cli import main
from cablewec.evaluation.result import OPTIMAL
from cablewec.evaluation.runs import Checkpoint
from cablewec.io.robot_file import load_robot
from cablewec.io.task_file import load_task, task_from_dict
from tests.cases import EXAMPLES
from tests.oracles import close, independent_W, primal_wec

TASKS = EXAMPLES / "tasks"


def planar_task(requirements, design=None, grid=None):
    d = {"robot_kind": "planar",
         "region": {"grid": grid or {"x": [-0.4, 0.4, 5], "y": [-0.4, 0.4, 5]}},
         "requirement": requirements}
    if design is not None:
        d["design"] = design
    return task_from_dict(d, source="t.toml")


def suspended_task(budget=200, grid=None):
    t = load_task(TASKS / "suspended_anchors.toml")
    d = {"robot_kind": "planar",
         "region": {"grid": grid or {"x": [-0.4, 0.4, 3], "z": [-0.6, -0.2, 3]}},
         "requirement": [
             {"name": "push +x", "directions": "+x", "min": 10.0,
              "bound": {"f_o": [0.0, 5.0]}},
             {"name": "push -x", "directions": "-x", "min": 10.0,
              "bound": {"f_o": [-5.0, 0.0]}}],
         "design": {"vary": ["anchors"], "anchor_offset": {"x": [-0.4, 0.4], "z": [-0.2, 0.2]},
                    "budget": budget, "seed": 3}}
    assert t.design.anchors.offset == {"x": (-0.4, 0.4), "z": (-0.2, 0.2)}
    return task_from_dict(d, source="t.toml")


# -- the design space ----------------------------------------------------------------------------
def test_design_space_by_hand():
    r = load_robot(EXAMPLES / "suspended_3a.toml")  # anchors (-1, 1), (-1, 1), (1, 1) in xz
    t = task_from_dict({"robot_kind": "planar", "region": {"grid": {"x": [0, 0, 1]}},
                        "requirement": [{"name": "a", "directions": "+x", "min": 1.0}],
                        "design": {"vary": ["anchors"],
                                   "anchor_offset": {"x": [-0.5, 0.5]}}}, source="t.toml")
    sp = t.design.resolve(r)
    assert sp.dimension == 3                       # z is not varied: its box is one value
    assert sp.coordinate_names(r) == ["a1_x", "a2_x", "a3_x"]
    assert np.allclose(sp.encode(r), 0.5)
    moved = sp.decode(r, [0.0, 1.0, 0.25])
    assert moved.anchors.tolist() == [[-1.5, 1.0], [-0.5, 1.0], [0.75, 1.0]]
    assert moved.attachments.tolist() == r.attachments.tolist()
    assert np.allclose(sp.encode(moved), [0.0, 1.0, 0.25])
    assert task_from_dict({**_base(), "design": {"vary": "topology"}},
                          source="t").design.vary == ("topology",)
    # absolute boxes, one for all
    t2 = task_from_dict({**_base(), "design": {"vary": ["anchors"],
                                              "anchor_box": {"x": [-2.0, 2.0]}}}, source="t")
    assert t2.design.resolve(r).anchor_bounds[:, 0].tolist() == [[-2.0, 2.0]] * 3


def _base():
    return {"robot_kind": "planar", "region": {"grid": {"x": [0, 0, 1]}},
            "requirement": [{"name": "a", "directions": "+x", "min": 1.0}]}


@pytest.mark.parametrize("design, field", [
    ({"vary": ["anchor"]}, "design.vary"),
    ({"vary": ["anchors"]}, "design.anchor_offset"),
    ({"vary": ["anchors"], "anchor_offset": {"y": [0, 1]}}, "design.anchor_offset.y"),
    ({"vary": ["anchors"], "anchor_offset": {"x": [1, 0]}}, "design.anchor_offset.x"),
    ({"vary": ["anchors"], "anchor_box": {"x": [0, 2]}}, "design.anchor_box.x"),
    ({"vary": ["t_max"]}, "design.t_max"),
    ({"vary": ["t_max"], "t_max": [1.0, 50.0]}, "design.t_max"),  # below t_min = 5
    ({"vary": ["topology"], "objective": "best"}, "design.objective"),
    ({"vary": ["topology"], "colour": 1}, "design.colour"),
    ({"vary": ["topology"], "seed": -1}, "design.seed"),
    ({"vary": ["topology"], "lose": 5}, "design.lose"),
    ({"vary": ["anchors"], "anchor_offset": {"x": [0.1, 0.3]}}, "design.anchor_offset.x"),
])
def test_design_errors(design, field):
    r = load_robot(EXAMPLES / "suspended_3a.toml")
    with pytest.raises(CablewecError) as e:
        task_from_dict({**_base(), "design": design}, source="t.toml").design.resolve(r)
    assert e.value.field == field


# -- the score -----------------------------------------------------------------------------------
@pytest.mark.parametrize("objective", ["margin", "capable"])
def test_bound_is_an_upper_bound(objective):
    rng = np.random.default_rng(77)
    r = load_robot(EXAMPLES / "suspended_4.toml")
    t = load_task(TASKS / "suspended_push.toml")
    sc = LayoutScorer(t, region_poses(r, t).poses, objective=objective)
    full = sc.score(r)
    res = check(r, t)
    assert full.worst_margin == float(np.min(res.worst_margin))
    assert full.capable_fraction == res.capable_fraction
    for _ in range(6):
        pts = rng.choice(sc.N, size=int(rng.integers(1, 12)), replace=False)
        b, _ = sc.bound(r, pts)
        assert b.score >= full.score and not b.complete
    worst, _ = sc.bound(r, [full.worst_point])
    if objective == "margin":
        assert worst.score == full.score  # the worst point alone attains it


# -- topology ------------------------------------------------------------------------------------
def test_planar_topology_exact_and_at_least_crossed():
    straight = load_robot(EXAMPLES / "planar_straight.toml")
    crossed = load_robot(EXAMPLES / "planar_crossed.toml")
    t = planar_task([{"name": "turn", "objective": "torque", "directions": "all", "min": 2.0}],
                    {"vary": ["topology"]})
    res = optimise(straight, t, t.design.resolve(straight))
    assert res.topologies["count"] == 24 and res.topologies["exhaustive"]
    assert res.topologies["pruned"] > 0
    # brute force: every permutation scored everywhere, ties to the first
    sc = LayoutScorer(t, region_poses(straight, t).poses, objective="margin")
    scores = [sc.score(straight.with_anchor_order(p)).score
              for p in itertools.permutations(range(4))]
    first_best = int(np.argmax(scores))
    assert res.best_candidate.order == list(itertools.permutations(range(4)))[first_best]
    assert res.best_score == scores[first_best]
    assert res.best_score >= sc.score(crossed).score
    assert res.best_score > res.start_score


# -- anchors: a suspended robot; independent HiGHS values of the best ----------------------------
def test_suspended_anchors_beat_start_and_random():
    r = load_robot(EXAMPLES / "suspended_3a.toml")
    t = suspended_task()
    sp = t.design.resolve(r)
    res = optimise(r, t, sp)
    sc = LayoutScorer(t, region_poses(r, t).poses, objective="margin")
    rng = np.random.default_rng(2024)
    randoms = max(sc.score(sp.decode(r, rng.uniform(0, 1, sp.dimension))).score
                  for _ in range(200))
    assert res.best_score > res.start_score
    assert res.best_score > randoms
    assert np.all(res.best.anchors >= sp.anchor_bounds[..., 0] - 1e-12)
    assert np.all(res.best.anchors <= sp.anchor_bounds[..., 1] + 1e-12)
    # every number reported for the best layout equals an independent HiGHS evaluation
    d = res.to_dict()["best"]
    best = res.best
    reg = res.best_check.region
    rows = {"+x": ([1.0, 0.0], [0.0, 1.0, 0.0], 0.0, 5.0),
            "-x": ([-1.0, 0.0], [0.0, -1.0, 0.0], -5.0, 0.0)}
    mins = []
    for req, rep in zip(res.best_check.requirements, d["requirements"], strict=True):
        e, o, lo, hi = rows[req.requirement.directions[0]]
        want = []
        for i in range(reg.size):
            W = independent_W(best, reg.poses[i, 0])
            v = primal_wec(W[:, :-1], W[:, -1], e, best.t_min, best.t_max,
                           fix=[([0.0, 0.0, 1.0], 0.0)], bound=[(o, lo, hi)])
            want.append(-math.inf if v is None else v)
            if v is None:
                assert req.status[i] != OPTIMAL
            else:
                assert req.status[i] == OPTIMAL and close(req.values[i], v)
        if rep["min_value"] is not None:
            assert close(rep["min_value"], min(want))
        mins.append((np.array(want) - 10.0) / 10.0)
    worst = np.min(np.stack(mins), axis=0)
    assert close(d["worst_margin"], float(np.min(worst)))
    assert d["capable_fraction"] == float(np.mean(worst >= 0))


# -- t_max sizing --------------------------------------------------------------------------------
def test_t_max_sized_by_bisection():
    r = load_robot(EXAMPLES / "planar_crossed.toml")
    t = planar_task([{"name": "any", "directions": "all", "min": 40.0}],
                    {"vary": ["t_max"], "t_max": [10.0, 400.0]})
    res = optimise(r, t, t.design.resolve(r))
    s = res.t_max_sizing
    assert s["status"] == "sized"
    tm = s["t_max"]
    assert res.best.t_max.tolist() == [tm] * r.m
    assert check(res.best, t).verdict == "pass"
    assert check(r.with_tension(t_max=tm * (1 - 2e-6)), t).verdict == "fail"
    assert res.best_check.verdict == "pass"
    # its figures draw headless: the bisection alone, and the start vs best
    from cablewec.plots.figures import make_figure
    from cablewec.plots.optimise import draw_convergence, draw_start_vs_best

    conv = make_figure(lambda fig: draw_convergence(fig, res))
    assert len(conv.axes) == 1 and conv.axes[0].get_xlabel() == "bisection step"
    both = make_figure(lambda fig: draw_start_vs_best(fig, res))
    assert len(both.axes) == 3  # two maps and the colour bar


def test_start_vs_best_keeps_one_extent_without_a_word(caplog):
    """Both planar panels get one extent; matplotlib keeps it (equal aspect by the axes' box)
    instead of moving a limit again and logging "Ignoring fixed y limits" on stderr."""
    import logging

    from cablewec.plots.figures import make_figure
    from cablewec.plots.optimise import draw_start_vs_best

    r = load_robot(EXAMPLES / "suspended_3a.toml")
    t = suspended_task(budget=20)
    res = optimise(r, t, t.design.resolve(r))
    with caplog.at_level(logging.WARNING, logger="matplotlib"):
        fig = make_figure(lambda fig: draw_start_vs_best(fig, res))
    assert not [rec for rec in caplog.records if rec.name.startswith("matplotlib")]
    maps = [a for a in fig.axes if a.get_xlabel() == "x (m)"]
    assert len(maps) == 2
    assert maps[0].get_xlim() == maps[1].get_xlim() and maps[0].get_ylim() == maps[1].get_ylim()


# -- resume --------------------------------------------------------------------------------------
def test_interrupted_search_resumes_to_the_same_result(tmp_path):
    r = load_robot(EXAMPLES / "suspended_3a.toml")
    t = suspended_task(budget=40)
    sp = t.design.resolve(r)
    whole = optimise(r, t, sp)
    out = tmp_path / "best.toml"
    keys = {"analysis": "test"}
    ck = Checkpoint.open(out, inputs=keys, total=500, chunk_size=1, default_chunk=1)
    calls = []

    def stop(done, total):
        calls.append(done)
        if len(calls) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        optimise(r, t, sp, checkpoint=ck, progress=stop)
    ck.release()
    ck = Checkpoint.open(out, inputs=keys, total=500, chunk_size=1, default_chunk=1)
    again = optimise(r, t, sp, checkpoint=ck)
    ck.remove()
    assert again.resumed_batches == 3
    for k, v in whole.history.items():
        assert np.array_equal(v, again.history[k], equal_nan=v.dtype.kind == "f"), k
    assert again.best.anchors.tolist() == whole.best.anchors.tolist()


# -- the command ---------------------------------------------------------------------------------
def test_cli_writes_everything(capsys, tmp_path):
    out = tmp_path / "best.toml"
    code = main(["optimise", str(EXAMPLES / "planar_straight.toml"),
                 str(TASKS / "planar_topology.toml"), "--out", str(out), "--json",
                 "--no-progress"])
    assert code in (0, None)
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "improved" and d["topologies"]["count"] == 24
    for suffix in (".toml", ".history.csv", ".convergence.png", ".compare.png"):
        assert (tmp_path / f"best{suffix}").stat().st_size > 0
    best = load_robot(out)
    assert best.anchors.tolist() == d["best"]["anchors"]
    again = check(best, load_task(TASKS / "planar_topology.toml"))
    assert float(np.min(again.worst_margin)) == d["best"]["worst_margin"]
    lines = (tmp_path / "best.history.csv").read_text().splitlines()
    assert lines[0].startswith("eval,stage,anchor_order") and len(lines) == 25


def test_cli_json_where_a_layout_is_infeasible_somewhere(capsys, tmp_path):
    code = main(["optimise", str(EXAMPLES / "planar_straight.toml"),
                 str(TASKS / "planar_topology.toml"), "--lose", "1", "--json", "--no-progress",
                 "--out", str(tmp_path / "b.toml")])
    d = json.loads(capsys.readouterr().out)
    assert code in (0, None) and d["start"]["worst_margin"] is None  # -inf: null, not a crash
    assert d["start"]["requirements"][0]["min_value"] is None


@pytest.mark.parametrize("args, needle", [
    (["--vary", "wings"], "--vary"),
    (["--objective", "fast"], "--objective"),
    (["--out", "best.csv"], "toml"),
    (["--budget", "0"], "budget"),
])
def test_cli_bad_input(capsys, tmp_path, args, needle, monkeypatch):
    monkeypatch.chdir(tmp_path)
    base = ["optimise", str(EXAMPLES / "planar_straight.toml"),
            str(TASKS / "planar_topology.toml")]
    if "--out" not in args:
        base += ["--out", "best.toml"]
    code = main(base + args)
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and needle in err
    assert not list(tmp_path.iterdir())


def test_differential_evolution_within_budget():
    r = load_robot(EXAMPLES / "suspended_3a.toml")
    t = suspended_task(budget=60)
    res = optimise(r, t, dataclasses.replace(t.design, method="de").resolve(r))
    stages = res.history["stage"]
    assert 0 < np.sum(stages == "layout") <= 60
    assert res.best_score >= res.start_score
    assert res.best_score == np.max(res.history["score"])


def test_attachments_in_their_boxes():
    r = load_robot(EXAMPLES / "planar_straight.toml")
    t = planar_task([{"name": "turn", "objective": "torque", "directions": "all", "min": 2.0}],
                    {"vary": ["attachments"], "attachment_offset": {"x": [-0.1, 0.1],
                                                                    "y": [-0.05, 0.05]},
                     "budget": 40, "seed": 1})
    sp = t.design.resolve(r)
    res = optimise(r, t, sp)
    assert sp.dimension == 8 and res.best.anchors.tolist() == r.anchors.tolist()
    assert np.all(np.abs(res.best.attachments[:, 0] - r.attachments[:, 0]) <= 0.1 + 1e-12)
    assert np.all(np.abs(res.best.attachments[:, 1] - r.attachments[:, 1]) <= 0.05 + 1e-12)
    assert res.best_score >= res.start_score
    assert res.evaluations <= 41


def test_topology_searched_beyond_the_exhaustive_limit():
    import dataclasses as dc

    base = load_robot(EXAMPLES / "planar_crossed.toml")
    angles = np.radians(np.arange(9) * 40.0)
    r = dc.replace(base, anchors=np.c_[np.cos(angles), np.sin(angles)] * 1.2,
                   attachments=np.c_[np.cos(angles[::-1]), np.sin(angles[::-1])] * 0.1,
                   t_min=np.full(9, 5.0), t_max=np.full(9, 100.0))
    t = planar_task([{"name": "turn", "objective": "torque", "directions": "all", "min": 1.0}],
                    {"vary": ["topology"], "budget": 30, "seed": 4},
                    grid={"x": [-0.2, 0.2, 2], "y": [-0.2, 0.2, 2]})
    res = optimise(r, t, t.design.resolve(r))
    assert math.factorial(9) > 100_000 and not res.topologies["exhaustive"]
    assert 1 < res.evaluations <= 1 + 30 + 36
    assert res.best_score == np.max(res.history["score"]) >= res.start_score
    again = optimise(r, t, t.design.resolve(r))  # seeded: the same search
    assert np.array_equal(again.history["anchor_order"], res.history["anchor_order"])

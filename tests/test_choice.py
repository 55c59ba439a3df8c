"""Who answers a job (solvers/choice.py): ``"auto"`` sends a job of at most ``SMALL_JOB_LPS`` LPs to
HiGHS whole and a larger one to the engine, decided once per job (never per chunk); ``"engine"``
and ``"highs"`` are obeyed at every size; the answers of the two routes agree to 1e-9.

These tests are marked ``routing``: they see the shipped threshold (the rest of the suite sends
every job to the engine, tests/conftest.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cablewec import evaluate, load_robot, make_query
from cablewec._base.errors import CablewecError
from cablewec.analyses.grid import parse_grid
from cablewec.analyses.sweep import wec_sweep
from cablewec.analyses.wec_map import wec_map
from cablewec.analyses.workspace import membership
from cablewec.cli import main
from cablewec.evaluation.result import BY_ENGINE, BY_HIGHS, OPTIMAL
from cablewec.solvers import choice
from tests.cases import EXAMPLES, random_poses

pytestmark = pytest.mark.routing


def test_resolve_by_size_only():
    n = choice.SMALL_JOB_LPS
    assert choice.resolve("auto", 1) == "highs"
    assert choice.resolve("auto", n) == "highs"
    assert choice.resolve("auto", n + 1) == "engine"
    for lps in (1, n, n + 1, 10**9):
        assert choice.resolve("engine", lps) == "engine"
        assert choice.resolve("highs", lps) == "highs"


def test_unknown_solver_is_refused():
    with pytest.raises(CablewecError) as e:
        choice.resolve("glpk", 1)
    assert e.value.field == "solver" and "auto, engine, highs" in e.value.message


def test_boundary_and_agreement(monkeypatch):
    """At the threshold HiGHS answers every case, one LP above it the engine does, and the two
    give the same numbers (the engine certified, the reference's own)."""
    monkeypatch.setattr(choice, "SMALL_JOB_LPS", 12)
    r = load_robot(EXAMPLES / "planar_crossed.toml")
    q = make_query(r, direction="+x")
    poses = random_poses(np.random.default_rng(4), r, 13, tilt=0.3)
    small = evaluate(r, poses[:12], q)
    assert np.all(small.solver == BY_HIGHS)
    big = evaluate(r, poses, q)
    assert np.all(big.solver == BY_ENGINE)
    forced = evaluate(r, poses[:12], q, solver="engine")
    assert np.all(forced.solver == BY_ENGINE)
    ok = small.status == OPTIMAL
    assert ok.sum() > 6 and np.array_equal(small.status, forced.status)
    a, b = small.values[ok], forced.values[ok]
    assert np.all(np.abs(a - b) <= 1e-9 * np.maximum(1.0, np.abs(a)))


def test_a_map_decides_once_not_per_chunk(monkeypatch):
    """A 13-pose map in chunks of 5: its last chunk of 3 poses is not a job of its own."""
    monkeypatch.setattr(choice, "SMALL_JOB_LPS", 12)
    r = load_robot(EXAMPLES / "planar_crossed.toml")
    q = make_query(r, direction="+x")
    m13 = wec_map(r, parse_grid(r, ["x=-0.5:0.5:13", "y=0:0:1"]), q, chunk_size=5)
    assert np.all(m13.batch.solver == BY_ENGINE)
    m12 = wec_map(r, parse_grid(r, ["x=-0.5:0.5:12", "y=0:0:1"]), q, chunk_size=5)
    assert np.all(m12.batch.solver == BY_HIGHS)


def test_sweep_and_workspace_route_by_their_size(monkeypatch):
    monkeypatch.setattr(choice, "SMALL_JOB_LPS", 40)
    r = load_robot(EXAMPLES / "planar_crossed.toml")
    q = make_query(r)
    assert np.all(wec_sweep(r, [0.1, 0.2, 0.0], q, step_deg=10, exact=False).batch.solver
                  == BY_HIGHS)  # 36 directions
    assert np.all(wec_sweep(r, [0.1, 0.2, 0.0], q, step_deg=5, exact=False).batch.solver
                  == BY_ENGINE)  # 72 directions
    s = load_robot(EXAMPLES / "suspended_2.toml")
    poses = random_poses(np.random.default_rng(1), s, 30, tilt=0.0)
    few = membership(s, poses, kind="sfw")
    many = membership(s, np.repeat(poses, 2, axis=0), kind="sfw")
    assert np.all(few.solver == BY_HIGHS)
    assert np.array_equal(np.repeat(few.inside, 2), many.inside)


def _wec_json(capsys, *extra):
    rc = main(["wec", str(EXAMPLES / "spatial_8.toml"), "--pose", "0.2,0.4,0", "--direction",
               "+z", "--json", *extra])
    out, err = capsys.readouterr()
    assert rc == 0, err
    return json.loads(out)


def test_cli_wec_says_who_answered(capsys):
    """`cablewec wec` (one LP) is answered by HiGHS and says so; `--solver engine` by the engine,
    with the same value to 1e-9."""
    h = _wec_json(capsys)
    e = _wec_json(capsys, "--solver", "engine")
    assert h["solver"] == "highs" and e["solver"] == "engine"
    assert h["status"] == e["status"] == "optimal"
    assert abs(h["value"] - e["value"]) <= 1e-9 * max(1.0, abs(h["value"]))


def test_a_sweep_with_its_exact_minimum_stays_on_the_engine(monkeypatch):
    """The exact minimum over all directions loads the compiled code anyway: its small sweep is
    the engine's too (HiGHS would only add its own start-up)."""
    monkeypatch.setattr(choice, "SMALL_JOB_LPS", 40)
    r = load_robot(EXAMPLES / "planar_crossed.toml")
    s = wec_sweep(r, [0.1, 0.2, 0.0], make_query(r), step_deg=10)
    assert s.exact_min is not None and np.all(s.batch.solver == BY_ENGINE)
    assert choice.resolve("auto", 1, compiled_anyway=True) == "engine"
    assert choice.resolve("highs", 1, compiled_anyway=True) == "highs"

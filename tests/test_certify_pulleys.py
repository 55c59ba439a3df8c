"""certify on robots with swivel pulleys (issue 22, item 1): the interval enclosure of the pulley
kinematics holds the engine's cable vectors at random poses of random boxes; proven and refuted
boxes hold under sampling (the engine and HiGHS) on the shipped spatial pulley robot and on a
planar robot with large pulleys; the issue's counterexample pose is never in a proven box; the
point model in place of the pulleys (the bug) is caught by the same sampling; and the features
an analysis covers are checked in one place (cablewec.model.features)."""

import dataclasses

import numpy as np
import pytest

from cablewec import load_robot, make_query
from cablewec._base.errors import CablewecError
from cablewec.analyses import box_enclosures as BE
from cablewec.analyses.certify import Verdict, certify, parse_region
from cablewec.evaluation.evaluate import evaluate
from cablewec.evaluation.result import OPTIMAL
from cablewec.model import features as F
from cablewec.model.pose import embed, orientation
from cablewec.model.robot import Robot
from cablewec.model.wrench_matrix import pulley_state
from tests.cases import EXAMPLES
from tests.test_certify import violations

PULLEYS = EXAMPLES / "spatial_8_pulleys.toml"
RNG = np.random.default_rng(22)


def _planar_pulleys(radius=0.4):
    """The crossed planar robot with wheels of radius ``radius`` at every anchor, each cable
    arriving from outside the frame along the frame's side."""
    r = load_robot(EXAMPLES / "planar_crossed.toml")
    axes = [[1, 0], [0, 1], [-1, 0], [0, -1]]
    return Robot(model="planar", plane=r.plane, anchors=r.anchors, attachments=r.attachments,
                 t_min=r.t_min, t_max=r.t_max, mass=r.mass, name="crossed, pulleys",
                 pulley_radius=[radius] * 4, pulley_axis=axes)


def _engine_vectors(robot, poses_rad):
    """``C_i - b_i`` ``(P, m, 3)`` from the engine's pulley kinematics (the independent path)."""
    Q = orientation(robot, poses_rad)
    b = embed(robot, robot.attachments - robot.wrench_point)
    from cablewec.model.pose import wrench_point_position

    pts = wrench_point_position(robot, poses_rad)[:, None, :] + np.einsum("pij,mj->pmi", Q, b)
    g = pulley_state(robot, poses_rad, pts)
    return g.leaving - pts


@pytest.mark.parametrize("which", ["spatial", "planar"])
def test_pulley_enclosure_holds_engine_vectors(which):
    robot = load_robot(PULLEYS) if which == "spatial" else _planar_pulleys()
    rng = np.random.default_rng(7)
    B = 300
    d = robot.dim
    centre = rng.uniform(-0.7, 0.7, size=(B, robot.pose_dim))
    centre[:, d:] = rng.uniform(-8, 8, size=(B, robot.pose_dim - d))
    half = np.concatenate([rng.uniform(0, 0.05, (B, d)),
                           rng.uniform(0, 2, (B, robot.pose_dim - d))], axis=1)
    lo, hi = centre - half, centre + half
    rows = BE.frame_matrices(robot, np.eye(robot.n), lo, hi)
    checked = 0
    for _ in range(20):
        t = rng.random(lo.shape)
        corner = rng.random(lo.shape) < 0.3
        t[corner] = np.round(t[corner])  # faces and corners of the boxes too
        p = lo + t * (hi - lo)
        p[:, d:] = np.radians(p[:, d:])
        vec = _engine_vectors(robot, p)
        ok = np.isfinite(rows.v.lo) & np.isfinite(vec)
        assert np.all(rows.v.lo[ok] <= vec[ok]) and np.all(vec[ok] <= rows.v.hi[ok])
        u = vec / np.linalg.norm(vec, axis=-1, keepdims=True)
        okk = np.isfinite(rows.u.lo) & np.isfinite(u)
        assert np.all(rows.u.lo[okk] <= u[okk]) and np.all(u[okk] <= rows.u.hi[okk])
        checked += int(ok.sum())
    assert checked > 0.5 * 20 * B * robot.m * 3  # most boxes are enclosed, not NaN


def test_spatial_pulley_boxes_hold_under_sampling():
    """The issue's run: 84 % 'proven' before (against 22 % sampled), with a pose of WEC -1.817 N
    inside a proven box."""
    robot = load_robot(PULLEYS)
    query = make_query(robot, direction="+z")
    region = parse_region(robot, ["x=0.45:0.55", "y=-0.65:-0.55", "z=-0.65:-0.55"])
    res = certify(robot, region=region, query=query, min_value=2.0, depth=15)
    c = res.counts()
    assert c["proven"] > 0 and c["refuted"] > 0, c
    frac = res.measures()["proven"] / region.measure
    assert frac < 0.2  # the sampled fraction with WEC >= 2 is 16 % (84 % 'proven' before)
    bad = violations(robot, query, res, 2 * 10**5, rng=RNG, highs=1000)
    assert bad == {"proven": (0, 0), "refuted": (0, 0)}, bad
    x = np.array([0.47149, -0.59980, -0.62803])
    inside = np.all((res.lo <= x) & (x <= res.hi), axis=1)
    assert not np.any(res.verdict[inside] == Verdict.PROVEN)
    wec = evaluate(robot, np.r_[x, 0, 0, 0][None], query, solver="highs")
    assert wec.values[0, 0] < 2.0


def test_planar_pulley_boxes_hold_under_sampling():
    robot = _planar_pulleys(0.4)
    query = make_query(robot, direction="+x")
    region = parse_region(robot, ["x=-0.6:0.6", "y=-0.6:0.6"])
    res = certify(robot, region=region, query=query, min_value=25.0, depth=14)
    c = res.counts()
    assert c["proven"] > 0 and c["refuted"] > 0, c
    bad = violations(robot, query, res, 2 * 10**5, rng=RNG, highs=1000)
    assert bad == {"proven": (0, 0), "refuted": (0, 0)}, bad
    # a box whose centre has WEC above the bound is never refuted
    ctr = 0.5 * (res.lo + res.hi)
    pc = np.c_[ctr, np.zeros(len(ctr))]
    val = evaluate(robot, pc, query, solver="engine")
    good = (val.status[:, 0] == OPTIMAL) & (val.values[:, 0] > 25.0 + 1e-9)
    assert not np.any(good & (res.verdict == Verdict.REFUTED))


def test_point_model_in_place_of_pulleys_is_caught(monkeypatch):
    """The bug: the enclosures ignored the pulleys. Planted back, the sampling sees wrong
    verdicts (so the tests above can fail)."""
    monkeypatch.setattr(BE, "pulley_cable_vectors", lambda robot, v, min_length: v)
    robot = _planar_pulleys(0.4)
    query = make_query(robot, direction="+x")
    region = parse_region(robot, ["x=-0.6:0.6", "y=-0.6:0.6"])
    res = certify(robot, region=region, query=query, min_value=25.0, depth=12)
    bad = violations(robot, query, res, 10**5, rng=np.random.default_rng(3))
    assert bad["proven"][0] + bad["refuted"][0] > 0, bad


# -- the features an analysis covers, checked in one place ----------------------------------------

def test_every_robot_field_is_base_or_a_feature():
    """A new Robot field must be declared: base model, or a feature the analyses with their own
    geometry check (so that none of them answers for a robot it does not model)."""
    in_features = {f for feat in F.FEATURES.values() for f in feat.robot_fields}
    names = {f.name for f in dataclasses.fields(Robot)}
    assert names == F.BASE_FIELDS | in_features, names ^ (F.BASE_FIELDS | in_features)


def test_robot_features_and_refusal():
    plain = load_robot(EXAMPLES / "spatial_8.toml")
    assert F.robot_features(plain) == frozenset()
    pul = load_robot(PULLEYS)
    assert "pulleys" in F.robot_features(pul)
    with pytest.raises(CablewecError) as e:
        F.require_features(pul, F.ALL - {"pulleys"}, analysis="this analysis")
    assert "cable.pulley" in str(e.value) and "spatial_8_pulleys.toml" in str(e.value)
    F.require_features(pul, F.ALL, analysis="certify")
    with pytest.raises(ValueError):
        F.require_features(pul, frozenset({"no such"}), analysis="x")


def test_certify_refuses_an_uncovered_feature(monkeypatch):
    from cablewec.analyses import certify as C

    monkeypatch.setattr(BE, "SUPPORTED", F.ALL - {"pulleys"})
    robot = load_robot(PULLEYS)
    query = make_query(robot, direction="+z")
    region = parse_region(robot, ["x=0.45:0.55", "y=-0.65:-0.55", "z=-0.65:-0.55"])
    with pytest.raises(CablewecError, match="pulley"):
        C.certify(robot, region=region, query=query, min_value=2.0, depth=2)


def test_caspr_export_refuses_pulleys_through_the_one_check():
    from cablewec.io import caspr

    assert caspr.EXPORT_SUPPORTED == F.ALL - {"pulleys"}
    with pytest.raises(CablewecError, match="CASPR export") as e:
        caspr.caspr_documents(load_robot(PULLEYS))
    assert e.value.field == "cable.pulley"

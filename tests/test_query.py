"""The WEC query of Eq. 4-7 (query.py): roles of the components, the rule k <= min(n-1, m-1),
the objective that cannot be constrained, component names, tension and wrench overrides."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cablewec._base.errors import CablewecError
from cablewec.model.direction import spatial_frames
from cablewec.model.pose import rot_z
from cablewec.model.query import Kind, frame_rows, make_query, query_direction
from cablewec.model.robot import Robot

F, B, R, O = Kind.FIXED, Kind.BOUNDED, Kind.FREE, Kind.OBJECTIVE


def spatial(m=8):
    rng = np.random.default_rng(20)
    return Robot(model="spatial", anchors=rng.uniform(-1, 1, (m, 3)),
                 attachments=rng.uniform(-0.1, 0.1, (m, 3)), t_min=0.5, t_max=10)


def planar(m=4, plane="xy"):
    rng = np.random.default_rng(21)
    return Robot(model="planar", plane=plane, anchors=rng.uniform(-1, 1, (m, 2)),
                 attachments=rng.uniform(-0.1, 0.1, (m, 2)), t_min=5, t_max=100)


def test_default_is_the_papers_form():
    q = make_query(spatial(), direction="-y")
    assert q.kind.tolist() == [O, F, F, F, F, F]
    assert q.k == 5 and q.all_fixed and q.objective_index == 0 and q.unit == "N"
    np.testing.assert_array_equal(q.lo[1:], 0)
    np.testing.assert_array_equal(q.hi[1:], 0)
    assert math.isnan(q.lo[0]) and math.isnan(q.hi[0])
    np.testing.assert_array_equal(query_direction(spatial(), q), [0, -1, 0])
    np.testing.assert_array_equal(q.t_min, [0.5] * 8)
    np.testing.assert_array_equal(q.extra_wrench, np.zeros(6))


def test_torque_objective_index():
    qs = make_query(spatial(), objective="torque", direction="-y")
    assert qs.objective_index == 3 and qs.kind.tolist() == [F, F, F, O, F, F]
    assert qs.unit == "N·m"
    qp = make_query(planar(), objective="torque")
    assert qp.objective_index == 2 and qp.names == ("f_d", "f_o", "t")


def test_fixed_bounded_free_roles():
    q = make_query(spatial(), fix={"f_o1": 2.5}, bound={"t_d": (-1, 1), "f_o2": (0, math.inf),
                                                        "t_o2": (-math.inf, math.inf)},
                   free=["t_o1"])
    assert q.kind.tolist() == [O, F, B, B, R, R]  # a bound with both sides infinite is free
    assert q.k == 1 and not q.all_fixed
    assert (q.lo[1], q.hi[1]) == (2.5, 2.5)
    assert (q.lo[2], q.hi[2]) == (0.0, math.inf)
    assert (q.lo[3], q.hi[3]) == (-1.0, 1.0)
    assert all(math.isnan(q.lo[j]) for j in (0, 4, 5))
    d = q.to_dict()
    assert d["components"] == {"f_d": "objective", "f_o1": {"fixed": 2.5},
                               "f_o2": {"bounded": [0.0, None]}, "t_d": {"bounded": [-1.0, 1.0]},
                               "t_o1": "free", "t_o2": "free"}


def test_free_accepts_one_name():
    assert make_query(planar(), free="t").kind.tolist() == [O, F, R]


def test_arrays_are_read_only():
    q = make_query(planar())
    for a in (q.frame, q.kind, q.lo, q.hi, q.t_min, q.t_max, q.extra_wrench):
        with pytest.raises(ValueError):
            a[0] = 1


# -- k <= min(n - 1, m - 1) ---------------------------------------------------------------------

@pytest.mark.parametrize("robot, kw, kmax", [
    (planar(2, "xz"), {}, 1),  # the 2-cable suspended robot: default fixes 2 > 1
    (spatial(3), {}, 2),  # Eq. 6's robot, 6 dofs and 3 cables
    (spatial(3), {"fix": {"f_o1": 0, "f_o2": 0, "t_d": 0}, "free": ["t_o1", "t_o2"]}, 2),
    (spatial(5), {}, 4),
])
def test_k_rule_refused_with_explanation(robot, kw, kmax):
    with pytest.raises(CablewecError) as ei:
        make_query(robot, **kw)
    msg = str(ei.value)
    assert f"min(n-1, m-1) = {kmax}" in msg and f"m={robot.m}" in msg
    assert "--bound" in msg and "--free" in msg and "\n" not in msg


def test_k_rule_accepts_bounded_instead():
    # the paper's Eq. 9 on the 2-cable robot: torque fixed, f_z bounded
    q = make_query(planar(2, "xz"), direction="+x", bound={"f_o": (0, 5)})
    assert q.k == 1 and q.kind.tolist() == [O, B, F]
    # Eq. 6: 2 force components fixed, the torques bounded
    q = make_query(spatial(3), bound={n: (-1, 1) for n in ("t_d", "t_o1", "t_o2")})
    assert q.k == 2 and q.kind.tolist() == [O, F, F, B, B, B]
    # fully constrained: 5 = min(5, 7) fixed is allowed
    assert make_query(spatial(8)).k == 5
    assert make_query(spatial(6)).k == 5
    assert make_query(spatial(5), free=["t_o2"]).k == 4  # = min(5, 4)


# -- refusals -----------------------------------------------------------------------------------

@pytest.mark.parametrize("kw, field, match", [
    (dict(objective="power"), "objective", "'force' or 'torque'"),
    (dict(fix={"f_d": 1}), "fix", "objective of this query; it cannot also be fixed"),
    (dict(bound={"f_d": (0, 1)}), "bound", "cannot also be bounded"),
    (dict(free=["f_d"]), "free", "cannot also be free"),
    (dict(objective="torque", fix={"t": 0}), "fix", "objective"),
    (dict(fix={"f_x": 1}), "fix", "did you mean 'f_o'"),
    (dict(bound={"torque": (0, 1)}), "bound", "unknown component 'torque'"),
    (dict(free=["fo"]), "free", "did you mean 'f_o'"),
    (dict(fix={"f_o": 0}, free=["f_o"]), "free", "given twice"),
    (dict(fix={"f_o": math.nan}), "fix", "finite"),
    (dict(fix={"f_o": "a"}), "fix", "must be a number"),
    (dict(bound={"f_o": (2, 1)}), "bound", "lower 2.0 > upper 1.0"),
    (dict(bound={"f_o": (1, 1)}), "bound", "use --fix f_o=1.0"),
    (dict(bound={"f_o": (math.nan, 1)}), "bound", "numbers"),
    (dict(tension=(-1, 5)), "tension", ">= 0"),
    (dict(tension=(6, 5)), "tension", "min > max"),
    (dict(tension=(0, math.inf)), "tension", "finite"),
    (dict(tension=([1, 2], 5)), "tension", "one per cable"),
    (dict(extra_wrench=[1, 2]), "extra_wrench", "3 components"),
    (dict(extra_wrench=[1, math.inf, 2]), "extra_wrench", "finite"),
    (dict(direction="+z"), "direction", "normal to the plane"),
    (dict(direction=[1, 0, 0]), "direction", "2 components"),
    (dict(direction=np.diag([1.0, 1.0, 2.0])), "direction", "direction frame"),
    (dict(direction=[[1, 2], [3]]), "direction", "cannot read"),
])
def test_refusals(kw, field, match):
    with pytest.raises(CablewecError, match=match) as ei:
        make_query(planar(), **kw)
    assert ei.value.field == field
    assert "\n" not in str(ei.value)


def test_spatial_rotation_must_be_a_rotation():
    with pytest.raises(CablewecError, match="direction frame"):
        make_query(spatial(), direction=np.diag([1.0, 1.0, -1.0]))


def test_unknown_component_lists_valid_names():
    with pytest.raises(CablewecError, match="components: f_d f_o1 f_o2 t_d t_o1 t_o2"):
        make_query(spatial(), fix={"zz": 0})


# -- directions, tensions, wrench ---------------------------------------------------------------

def test_direction_forms_agree():
    rs = spatial()
    T = spatial_frames(rot_z(-math.pi / 2))[0]
    for d in ("-y", "rz:-90", "0,-1,0", np.array([0, -3.0, 0]), T, rot_z(-math.pi / 2)):
        np.testing.assert_allclose(make_query(rs, direction=d).frame, T, atol=1e-15)
    rp = planar()
    for d in ("+y", "90", "0,1", [0, 2.0]):
        np.testing.assert_allclose(make_query(rp, direction=d).frame[:2, 0], [0, 1], atol=1e-15)


def test_tension_override_and_extra_wrench():
    q = make_query(planar(), tension=([0, 1, 2, 3], 50), extra_wrench=[1, 2, 3])
    np.testing.assert_array_equal(q.t_min, [0, 1, 2, 3])
    np.testing.assert_array_equal(q.t_max, [50] * 4)
    np.testing.assert_array_equal(q.extra_wrench, [1, 2, 3])
    d = q.to_dict()
    assert d["tension_max"] == [50.0] * 4 and d["extra_wrench"] == [1.0, 2.0, 3.0]


def test_to_dict_has_no_negative_zero():
    d = make_query(spatial(), direction="-y", objective="torque").to_dict()
    flat = [x for row in d["frame"] for x in row] + d["direction"]
    assert all(math.copysign(1, x) > 0 for x in flat if x == 0)
    assert d["direction"] == [0.0, -1.0, 0.0]


def test_with_frame():
    q = make_query(spatial(), fix={"f_o1": 1})
    T = spatial_frames(rot_z(0.4))[0]
    q2 = q.with_frame(T)
    np.testing.assert_array_equal(q2.frame, T)
    np.testing.assert_array_equal(q2.kind, q.kind)
    np.testing.assert_array_equal(q2.lo, q.lo)


def test_frame_rows_are_frame_components():
    """frame_rows(W) @ [tau; 1] equals T.T @ (W @ [tau; 1]): the components of Eq. 3."""
    rng = np.random.default_rng(22)
    W = rng.normal(size=(4, 6, 9))
    q = make_query(spatial(), direction=rng.normal(size=3))
    M = frame_rows(W, q)
    assert M.shape == (4, 6, 9)
    for p in range(4):
        x = np.append(rng.uniform(size=8), 1.0)
        np.testing.assert_allclose(M[p] @ x, q.frame.T @ (W[p] @ x), atol=1e-12)
        # force and torque components rotate separately (Eq. 3: blockdiag(R, R))
        np.testing.assert_allclose(M[p, :3] @ x, q.frame[:3, :3].T @ (W[p, :3] @ x), atol=1e-12)

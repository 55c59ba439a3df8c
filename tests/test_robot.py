"""The Robot model (robot.py): validation, sizes and names, immutability, copies."""

from __future__ import annotations

import numpy as np
import pytest

from cablewec._base.errors import CablewecError
from cablewec.model.robot import Robot


def planar(**kw):
    base = dict(model="planar", plane="xy", anchors=[[-1, 0], [1, 0], [0, 1]],
                attachments=[[0, 0], [0.1, 0], [0, 0.1]], t_min=1, t_max=10)
    base.update(kw)
    return Robot(**base)


def spatial(**kw):
    base = dict(model="spatial", anchors=np.eye(3) * 2, attachments=np.eye(3) * 0.1,
                t_min=[0, 1, 2], t_max=[5, 6, 7], mass=0.5)
    base.update(kw)
    return Robot(**base)


def test_sizes_and_names():
    r = planar()
    assert (r.n, r.m, r.dim, r.pose_dim, r.planar) == (3, 3, 2, 3, True)
    assert r.axis_names == ("x", "y") and r.pose_names == ("x", "y", "angle")
    rz = planar(plane="xz")
    assert rz.axis_names == ("x", "z") and rz.pose_names == ("x", "z", "angle")
    s = spatial()
    assert (s.n, s.m, s.dim, s.pose_dim, s.planar) == (6, 3, 3, 6, False)
    assert s.pose_names == ("x", "y", "z", "rx", "ry", "rz")


def test_tension_broadcast_and_defaults():
    r = planar()
    np.testing.assert_array_equal(r.t_min, [1, 1, 1])
    np.testing.assert_array_equal(r.t_max, [10, 10, 10])
    np.testing.assert_array_equal(r.external_wrench, [0, 0, 0])
    assert r.mass == 0.0 and r.gravity == 9.81
    s = spatial()
    np.testing.assert_array_equal(s.t_min, [0, 1, 2])
    assert s.external_wrench.shape == (6,)


def test_immutable():
    r = planar()
    with pytest.raises(ValueError):
        r.anchors[0, 0] = 5.0
    with pytest.raises(ValueError):
        r.t_max[0] = 5.0
    with pytest.raises(AttributeError):
        r.mass = 3.0  # frozen dataclass


def test_input_arrays_are_copied():
    anchors = np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    r = planar(anchors=anchors)
    anchors[0, 0] = 99.0
    assert r.anchors[0, 0] == -1.0


def test_with_tension_and_to_dict():
    r = planar(mass=2.0, plane="xz", name="n")
    r2 = r.with_tension(t_min=[0, 1, 2], t_max=20)
    np.testing.assert_array_equal(r2.t_min, [0, 1, 2])
    np.testing.assert_array_equal(r2.t_max, [20, 20, 20])
    assert (r2.mass, r2.plane, r2.name) == (2.0, "xz", "n")
    np.testing.assert_array_equal(r2.anchors, r.anchors)
    d = r.to_dict()
    assert d["model"] == "planar" and d["plane"] == "xz" and d["mass"] == 2.0
    assert d["cables"][1] == {"anchor": [1.0, 0.0], "attachment": [0.1, 0.0],
                              "tension": [1.0, 10.0]}
    assert "plane" not in spatial().to_dict()


def test_length_scale():
    assert planar().length_scale == 1.0
    assert spatial().length_scale == 2.0


@pytest.mark.parametrize("kw, field", [
    (dict(model="planer"), "model"),
    (dict(plane=None), "plane"),
    (dict(plane="zx"), "plane"),
    (dict(anchors=[[0, 0, 0]] * 3), "cable.anchor"),
    (dict(attachments=[[0, 0]] * 2), "cable.attachment"),
    (dict(anchors=[[0, 0]], attachments=[[0, 0]]), "cable"),
    (dict(anchors=[[np.nan, 0], [1, 0], [0, 1]]), "cable.anchor"),
    (dict(attachments=[[np.inf, 0], [1, 0], [0, 1]]), "cable.attachment"),
    (dict(anchors=[["a", 0], [1, 0], [0, 1]]), "cable.anchor"),
    (dict(t_min=-1), "tension.min"),
    (dict(t_min=[1, 2, 30]), "tension"),
    (dict(t_min=[1, 2]), "tension.min"),
    (dict(t_max=[[1, 2, 3]]), "tension.max"),
    (dict(t_max=np.inf), "tension"),
    (dict(mass=-1), "platform.mass"),
    (dict(mass=np.nan), "platform.mass"),
    (dict(mass="heavy"), "platform.mass"),
    (dict(gravity=np.inf), "gravity"),
    (dict(gravity=-9.81), "gravity"),
    (dict(external_wrench=[1, 2]), "platform.external_wrench"),
    (dict(external_wrench=[1, np.nan, 2]), "platform.external_wrench"),
])
def test_planar_validation(kw, field):
    with pytest.raises(CablewecError) as ei:
        planar(source="r.toml", **kw)
    assert ei.value.field == field
    msg = str(ei.value)
    assert msg.startswith(f"r.toml: field '{field}': ") and "\n" not in msg


def test_spatial_with_plane_and_wrong_vectors():
    with pytest.raises(CablewecError, match="only planar robots have a plane"):
        spatial(plane="xy")
    with pytest.raises(CablewecError, match=r"shape \(m, 3\)"):
        spatial(anchors=[[1, 0], [0, 1], [1, 1]])
    with pytest.raises(CablewecError, match="6 components"):
        spatial(external_wrench=[0, 0, 0])

"""CASPR model files in and out (io/caspr.py, cli/caspr_cmd.py, io/robot_toml.py; issue 12 item 1).

The fixtures in tests/data/caspr/ are written for these tests in CASPR's schema with the numbers of
CASPR's model files (each names its source file and commit). Checked here:

* the import of eight CASPR robots against the robot files converted from the same CASPR files by
  hand (examples/*.toml): the wrench matrices at home and at seeded random poses, to 1e-12;
* the WEC at home of those and two more (ACROBOT, IPAnema 2) against an LP built here from the
  XML's own numbers with CASPR's meaning (attachments in the joint frame, or from the centre of
  mass; rotations ``Rx Ry Rz`` from scipy), solved by scipy's linprog (HiGHS), to 1e-9;
* CASPR's planar rotations and parent offsets, and references to the centre of mass;
* round trips: robot -> CASPR files -> robot, and import -> robot file -> robot, the same numbers;
* bad input: one line on stderr naming the file and the element, exit status 2, nothing written.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial.transform import Rotation

from cablewec.cli import main
from cablewec.evaluation.evaluate import wec
from cablewec.io.caspr import read_caspr, write_caspr
from cablewec.io.robot_file import load_robot
from cablewec.io.robot_toml import robot_to_toml, write_robot
from cablewec.model.pose import orientation
from cablewec.model.query import make_query
from cablewec.model.robot import Robot
from cablewec.model.wrench_matrix import wrench_matrix
from tests.cases import EXAMPLES, ROOT

DATA = ROOT / "tests" / "data" / "caspr"
#: fixture stem -> the hand-converted example file of the same CASPR robot
ROBOTS = {
    "CoGiRo": "cogiro",
    "KNTU_planar": "kntu_planar",
    "CAROCA": "caroca",
    "NIST_RoboCrane": "nist_robocrane",
    "IPAnema_1": "ipanema_1",
    "SEGESTA": "segesta",
    "FAST": "fast",
    "The_Cable_Robot_Simulator": "mpi_cable_robot_simulator",
}
#: CASPR robots without a hand conversion: checked against the independent LP only
UNCONVERTED = ("ACROBOT", "IPAnema_2")


def _files(stem):
    return DATA / f"{stem}_bodies.xml", DATA / f"{stem}_cables.xml"


def run(capsys, *args):
    rc = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return rc, out, err


def _close(a, b, rtol=1e-9, atol=1e-9):
    return abs(a - b) <= max(atol, rtol * max(abs(a), abs(b)))


# -- an independent reading of the XML and an independent LP ------------------------------------
def _vec(text):
    return np.array([float(t) for t in text.split()])


def _raw(bodies, cables, cable_set="original"):
    """The numbers of the two files as CASPR means them, read with ElementTree directly."""
    link = ET.parse(bodies).getroot().iter("link_rigid").__next__()
    joint = link.find("joint")
    phys = link.find("physical")
    parent = link.find("parent")
    com = _vec(phys.find("com_location").text)
    cs = [s for s in ET.parse(cables).getroot().iter("cable_set") if s.get("id") == cable_set][0]
    anchors, points, lo, hi = [], [], [], []
    for c in cs.iter("cable_ideal"):
        ends = {int(a.find("link").text): _vec(a.find("location").text)
                for a in c.iter("attachment")}
        anchors.append(ends[0])
        points.append(ends[1] + (com if c.get("attachment_reference") == "com" else 0.0))
        lo.append(float(c.find("properties/force_min").text))
        hi.append(float(c.find("properties/force_max").text))
    loc = parent.find("location") if parent is not None else None
    return dict(joint=joint.get("type"), q=_vec(joint.get("q_initial")),
                offset=np.zeros(3) if loc is None else _vec(loc.text),
                mass=float(phys.find("mass").text), com=com, anchors=np.array(anchors),
                points=np.array(points), lo=np.array(lo), hi=np.array(hi))


_PLANAR = {  # joint -> (world axes of q's two coordinates, rotation axis) as CASPR defines them
    "PLANAR_XY": ((0, 1), "z"),
    "PLANAR_XZ": ((0, 2), "y"),
    "PLANAR_YZ": ((1, 2), "x"),
}


def _caspr_pose(raw):
    """World position of the joint frame and its rotation at q_initial, CASPR's definitions."""
    q = raw["q"]
    if raw["joint"] == "SPATIAL_EULER_XYZ":
        R = Rotation.from_euler("XYZ", q[3:]).as_matrix()  # intrinsic: Rx(a) Ry(b) Rz(c)
        return raw["offset"] + q[:3], R
    (i, j), axis = _PLANAR[raw["joint"]]
    p = raw["offset"].copy()
    p[i] += q[0]
    p[j] += q[1]
    return p, Rotation.from_euler(axis, q[2]).as_matrix()


def _independent_wec(raw, d_world, g=9.81):
    """max f such that the cables' wrench plus the weight is f along d_world (a world unit
    vector), every other force and torque (about the centre of mass) zero; None if infeasible.
    Planar robots keep the plane's force components and the torque about its normal."""
    p, R = _caspr_pose(raw)
    c = p + R @ raw["com"]
    cols = []
    for a, b in zip(raw["anchors"], raw["points"], strict=True):
        bw = p + R @ b
        u = (a - bw) / np.linalg.norm(a - bw)
        cols.append(np.concatenate([u, np.cross(bw - c, u)]))
    S = np.array(cols).T
    we = np.array([0, 0, -raw["mass"] * g, 0, 0, 0], float)
    target = np.concatenate([d_world, np.zeros(3)])
    if raw["joint"] != "SPATIAL_EULER_XYZ":
        (i, j), axis = _PLANAR[raw["joint"]]
        rows = [i, j, 3 + "xyz".index(axis)]
        S, we, target = S[rows], we[rows], target[rows]
    m = S.shape[1]
    res = linprog(np.r_[np.zeros(m), -1.0], A_eq=np.c_[S, -target], b_eq=-we,
                  bounds=[*zip(raw["lo"], raw["hi"], strict=True), (None, None)],
                  method="highs")
    return -res.fun if res.status == 0 else None


# -- the seven robots against their hand conversions ---------------------------------------------
@pytest.mark.parametrize("stem", ROBOTS)
def test_import_equals_hand_conversion(stem):
    model = read_caspr(*_files(stem))
    ref = load_robot(EXAMPLES / f"{ROBOTS[stem]}.toml")
    r = model.robot
    assert (r.model, r.plane, r.m) == (ref.model, ref.plane, ref.m)
    assert model.cable_set == "original" and model.joint_type.startswith(
        "PLANAR" if r.planar else "SPATIAL")
    np.testing.assert_array_equal(r.t_min, ref.t_min)
    np.testing.assert_array_equal(r.t_max, ref.t_max)
    assert r.mass == ref.mass and r.gravity == ref.gravity
    np.testing.assert_array_equal(model.home, ref.named_poses["home"])
    rng = np.random.default_rng(12)
    home = ref.named_poses["home"]
    poses = [home]
    for _ in range(5):  # near home: positions within 10 % of the frame, angles within 25 deg
        p = home.copy()
        p[: r.dim] += rng.uniform(-0.1, 0.1, r.dim) * r.length_scale
        p[r.dim:] += np.radians(rng.uniform(-25, 25, r.pose_dim - r.dim))
        poses.append(p)
    W = wrench_matrix(r, np.array(poses))
    W_ref = wrench_matrix(ref, np.array(poses))
    assert np.all(np.abs(W - W_ref) <= 1e-12 * np.maximum(1.0, np.abs(W_ref)))


@pytest.mark.parametrize("stem", [*ROBOTS, *UNCONVERTED])
@pytest.mark.parametrize("axis", ["x", "vertical"])
def test_wec_at_home_equals_independent_lp(stem, axis):
    bodies, cables = _files(stem)
    model = read_caspr(bodies, cables)
    raw = _raw(bodies, cables)
    r = model.robot
    if axis == "x":
        d_world, direction = np.array([1.0, 0, 0]), "+x"
    elif r.planar and r.plane == "xy":
        d_world, direction = np.array([0, 1.0, 0]), "+y"
    else:
        d_world, direction = np.array([0, 0, 1.0]), "+z"
    expect = _independent_wec(raw, d_world)
    res = wec(r, model.home, make_query(r, direction=direction), solver="auto")
    if expect is None:
        assert res.value is None and res.status.value == "infeasible", (stem, res)
    else:
        assert res.value is not None and _close(res.value, expect), (stem, res.value, expect)


# -- CASPR's conventions, on fixtures written here -----------------------------------------------
def _bodies_xml(joint="SPATIAL_EULER_XYZ", q="0 0 1 0 0 0", mass="2.0", com="0 0 0",
                parent="<parent><num>0</num><location>0 0 0</location></parent>", links=None):
    link = (f'<link_rigid num="1" name="box"><joint type="{joint}" q_initial="{q}"/>'
            f'<physical><mass>{mass}</mass><com_location>{com}</com_location></physical>'
            f'{parent}</link_rigid>')
    return f"<bodies_system><links>{links if links is not None else link}</links></bodies_system>"


def _cable(a, b, ref="joint", lo="1", hi="50", name="c"):
    return (f'<cable_ideal name="{name}" attachment_reference="{ref}"><properties>'
            f'<force_min>{lo}</force_min><force_max>{hi}</force_max></properties><attachments>'
            f'<attachment><link>0</link><location>{a}</location></attachment>'
            f'<attachment><link>1</link><location>{b}</location></attachment>'
            f'</attachments></cable_ideal>')


#: a spatial cube robot: 8 anchors, 8 platform points (box 0.4 x 0.3 x 0.2)
_CUBE = [(f"{sx * 2} {sy * 2} {sz * 2}", f"{sx * 0.2} {sy * 0.15} {sz * 0.1}")
         for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]


def _cables_xml(cables=None, default="original", extra="", lo="1", hi="50"):
    body = "".join(cables) if cables is not None else "".join(
        _cable(a, b, ref="com" if i % 2 else "joint", name=f"c{i + 1}", lo=lo, hi=hi)
        for i, (a, b) in enumerate(_CUBE))
    return (f'<cables default_cable_set="{default}"><cable_set id="original">{body}</cable_set>'
            f'{extra}</cables>')


def _write(tmp_path, bodies=None, cables=None):
    b, c = tmp_path / "t_bodies.xml", tmp_path / "t_cables.xml"
    b.write_text(bodies if bodies is not None else _bodies_xml())
    c.write_text(cables if cables is not None else _cables_xml())
    return b, c


def test_com_reference_parent_offset_and_euler_xyz(tmp_path):
    """attachment_reference com adds com_location; the parent location moves the pose; CASPR's
    angles (Rx Ry Rz) become cablewec's; the WEC equals the LP built from CASPR's meaning."""
    parent = "<parent><num>0</num><location>0.2 0.1 -0.1</location></parent>"
    for angles, check_wec in (("0.4 -0.3 0.7", False), ("0.05 -0.03 0.02", True)):
        b, c = _write(tmp_path, _bodies_xml(q=f"0.1 -0.2 0.3 {angles}", com="0.05 -0.02 0.03",
                                            parent=parent), _cables_xml(lo="0.1", hi="500"))
        model = read_caspr(b, c)
        raw = _raw(b, c)
        r = model.robot
        np.testing.assert_array_equal(r.attachments, raw["points"])
        assert not np.array_equal(r.attachments[1], _vec(_CUBE[1][1]))  # moved by the com
        p, R = _caspr_pose(raw)
        np.testing.assert_allclose(model.home[:3], p, rtol=0, atol=1e-15)
        np.testing.assert_allclose(orientation(r, model.home[None])[0], R, rtol=0, atol=1e-14)
        header = "\n".join(model.header())
        assert "com_location + location" in header and "parent location (0.2 0.1 -0.1)" in header
        if not check_wec:  # (the cube robot cannot hold the platform turned that far)
            continue
        for d in ([1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]):
            expect = _independent_wec(raw, np.array(d))
            res = wec(r, model.home, make_query(r, direction=d), solver="auto")
            assert expect is not None and _close(res.value, expect), (d, res.value, expect)


@pytest.mark.parametrize("joint,plane", [("PLANAR_XY", "xy"), ("PLANAR_XZ", "xz"),
                                         ("PLANAR_YZ", "yz")])
def test_planar_joints(tmp_path, joint, plane):
    """CASPR's planar joints are cablewec's planes, with the same angle; the WEC along the plane's
    first axis equals the LP built from CASPR's rotation (the mass acts unless the plane is
    horizontal)."""
    (i, j), _ = _PLANAR[joint]

    def pt(u, v):
        x = [0.0, 0.0, 0.0]
        x[i], x[j] = u, v
        return " ".join(map(str, x))

    cables = [_cable(pt(-1, 1), pt(-0.2, 0.1), hi="500"), _cable(pt(1, 1), pt(0.2, 0.1), hi="500"),
              _cable(pt(1, -1), pt(0.2, -0.1), ref="com", hi="500"),
              _cable(pt(-1, -1), pt(-0.2, -0.1), hi="500")]
    b, c = _write(tmp_path, _bodies_xml(joint=joint, q="0.1 0.05 0.1", com=pt(0.02, -0.01)),
                  _cables_xml(cables))
    model = read_caspr(b, c)
    r = model.robot
    assert (r.model, r.plane) == ("planar", plane)
    raw = _raw(b, c)
    p, R = _caspr_pose(raw)
    np.testing.assert_allclose(orientation(r, model.home[None])[0], R, atol=1e-15)
    d = np.zeros(3)
    d[i] = 1.0
    expect = _independent_wec(raw, d)
    res = wec(r, model.home, make_query(r, direction="+" + "xyz"[i]), solver="auto")
    assert expect is not None and _close(res.value, expect)


def test_cable_set_choice_and_names():
    model = read_caspr(*_files("IPAnema_1"), cable_set="IROS_CASPR_2016")
    assert model.cable_set == "IROS_CASPR_2016"
    assert model.cable_sets == ("original", "IROS_CASPR_2016")
    raw = _raw(*_files("IPAnema_1"), cable_set="IROS_CASPR_2016")
    np.testing.assert_array_equal(model.robot.anchors, raw["anchors"])
    np.testing.assert_array_equal(model.robot.t_max, raw["hi"])
    assert model.robot.name == "IPAnema 1 (Fraunhofer IPA)"
    assert read_caspr(*_files("KNTU_planar")).robot.name == "KNTU_planar"  # link "Link 1"
    assert read_caspr(*_files("FAST"), name="feed cabin").robot.name == "feed cabin"


# -- round trips ---------------------------------------------------------------------------------
def _same_geometry(a: Robot, b: Robot):
    assert (a.model, a.plane, a.m, a.mass) == (b.model, b.plane, b.m, b.mass)
    for attr in ("anchors", "attachments", "t_min", "t_max", "com", "wrench_point"):
        np.testing.assert_array_equal(getattr(a, attr), getattr(b, attr), err_msg=attr)


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.stem)
def test_round_trip_robot_caspr_robot(tmp_path, path):
    robot = load_robot(path)
    if "home" not in robot.named_poses:  # give it one with every angle non-zero
        home = np.zeros(robot.pose_dim)
        home[robot.dim:] = np.radians([17.0, -23.0, 41.0][: robot.pose_dim - robot.dim])
        robot = Robot(model=robot.model, plane=robot.plane, anchors=robot.anchors,
                      attachments=robot.attachments, t_min=robot.t_min, t_max=robot.t_max,
                      mass=robot.mass, gravity=robot.gravity, name=robot.name, com=robot.com,
                      named_poses={"home": home})
    res = write_caspr(robot, tmp_path / "out")
    assert [p.name for p in res.paths] == [f"{res.models_list_entry.split(',')[0]}_{k}.xml"
                                           for k in ("bodies", "cables", "trajectories")]
    back = read_caspr(res.paths[0], res.paths[1])
    _same_geometry(robot, back.robot)
    home = robot.named_poses["home"]
    Q, Q_back = (orientation(x, h[None])[0] for x, h in ((robot, home), (back.robot, back.home)))
    np.testing.assert_allclose(Q_back, Q, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(back.home[: robot.dim], home[: robot.dim])
    W = wrench_matrix(robot, home[None])
    W_back = wrench_matrix(back.robot, back.home[None])
    assert np.all(np.abs(W_back - W) <= 1e-12 * np.maximum(1.0, np.abs(W)))


@pytest.mark.parametrize("stem", ROBOTS)
def test_round_trip_import_robot_file(tmp_path, stem):
    """The robot file written reads back to the imported robot, number for number."""
    model = read_caspr(*_files(stem))
    back = load_robot(write_robot(model.robot, tmp_path / "r.toml", header=model.header()))
    _same_geometry(model.robot, back)
    assert back.name == model.robot.name and back.gravity == model.robot.gravity
    np.testing.assert_array_equal(back.named_poses["home"], model.home)


def test_robot_file_writer_exact_for_awkward_numbers():
    home = np.array([0.1, 0.2, 0.3, 0.1234567891, -2.9, 1e-7])
    r = Robot(model="spatial", anchors=[[1 / 3, 2e-9, 7e11], [-1.0, 0.5, 3.0]],
              attachments=[[0.1, 0.2, 0.30000000000000004], [0.0, -0.0, 1e-300]],
              t_min=[0.0, 1.5], t_max=[10.0, 2.5], mass=3.3, gravity=9.80665,
              external_wrench=[1, 2, 3, 4, 5, 6], name='say "hi" \\ there', com=[0.1, 0, 0],
              wrench_point=[0, 0, 0.2], named_poses={"home": home, "two words": home[:3]})
    import tomllib

    from cablewec.io.robot_file import robot_from_dict

    back = robot_from_dict(tomllib.loads(robot_to_toml(r, header=["a", "b\x1b"])))
    _same_geometry(r, back)
    np.testing.assert_array_equal(back.external_wrench, r.external_wrench)
    assert back.name == r.name and back.gravity == r.gravity
    for k in r.named_poses:
        np.testing.assert_array_equal(back.named_poses[k], r.named_poses[k])


# -- the command line ----------------------------------------------------------------------------
def test_cli_import_then_wec_and_export(capsys, tmp_path):
    out = tmp_path / "cogiro.toml"
    rc, so, err = run(capsys, "import", "caspr", *_files("CoGiRo"), "--out", out)
    assert rc == 0 and err == "" and str(out) in so
    text = out.read_text()
    assert "CoGiRo_bodies.xml" in text and "CoGiRo_cables.xml" in text
    assert "cable set 'original'" in text and text.startswith("# Imported from CASPR")
    robot = load_robot(out)
    ref = load_robot(EXAMPLES / "cogiro.toml")
    _same_geometry(robot, ref)
    rc, so, err = run(capsys, "wec", out, "--pose", "home", "--direction", "+z", "--json")
    assert rc == 0
    import json

    value = json.loads(so)["value"]
    expect = _independent_wec(_raw(*_files("CoGiRo")), np.array([0, 0, 1.0]))
    assert _close(value, expect)
    rc, so, err = run(capsys, "export", "caspr", out, "--out", tmp_path / "caspr")
    assert rc == 0 and err == ""
    assert "CoGiRo,/SCDM/spatial_manipulators/CoGiRo/,CoGiRo_bodies.xml" in so
    names = sorted(p.name for p in (tmp_path / "caspr").iterdir())
    assert names == ["CoGiRo_bodies.xml", "CoGiRo_cables.xml", "CoGiRo_trajectories.xml"]
    again = tmp_path / "again.toml"
    rc, so, err = run(capsys, "import", "caspr", tmp_path / "caspr" / "CoGiRo_bodies.xml",
                      tmp_path / "caspr" / "CoGiRo_cables.xml", "--out", again)
    assert rc == 0
    body = [ln for ln in text.splitlines() if not ln.startswith("#")]
    assert [ln for ln in again.read_text().splitlines() if not ln.startswith("#")] == body


_ENTITY = ('<?xml version="1.0"?><!DOCTYPE cables [<!ENTITY a "aaaaaaaaaa">'
           '<!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;">]><cables>&b;</cables>')
_TWO_LINKS = _bodies_xml(links='<link_rigid num="1" name="a"/><link_rigid num="2" name="b"/>')
_SPRING = _cables_xml([_cable("1 0 0", "0 0 0"), '<cable_linear_spring name="s"/>'])
_PULLEY = _cables_xml([_cable("1 0 0", "0 0 0"), '<cable_ideal name="p" attachment_reference='
                       '"joint"><properties><force_min>0</force_min><force_max>1</force_max>'
                       '</properties><attachments><base_rotating_pulley/></attachments>'
                       '</cable_ideal>'])

BAD = [  # (bodies, cables, extra args, file blamed, text expected in the message)
    ("<bodies_system><links>", None, (), "bodies", "not well-formed XML"),
    (None, "<cables><cable_set id='original'>", (), "cables", "not well-formed XML"),
    (None, _ENTITY, (), "cables", "declares XML entities"),
    (None, '<!DOCTYPE cables [<!ENTITY e SYSTEM "file:///etc/passwd">]><cables>&e;</cables>', (),
     "cables", "declares XML entities"),  # an external entity: never opened
    (None, '<!DOCTYPE cables [<!ENTITY % p SYSTEM "http://example.com/x.dtd"> %p;]><cables/>',
     (), "cables", "declares XML entities"),  # a parameter entity: never fetched
    ("<robot/>", None, (), "bodies", "not a CASPR bodies file"),
    (None, "<robot/>", (), "cables", "not a CASPR cables file"),
    ("<bodies_system/>", None, (), "bodies", "missing element <links>"),
    (_bodies_xml(joint="SPATIAL_EULER_ZYX"), None, (), "bodies", "unknown joint type"),
    (_bodies_xml(joint="S_EULER_XYZ"), None, (), "bodies", "spherical joint"),
    (_bodies_xml(joint="T_XYZ"), None, (), "bodies", "translational joint"),
    (_bodies_xml().replace(' type="SPATIAL_EULER_XYZ"', ""), None, (), "bodies",
     "missing attribute type"),
    (_TWO_LINKS, None, (), "bodies", "multi-link body"),
    (_bodies_xml().replace("<mass>2.0</mass>", ""), None, (), "bodies", "missing element <mass>"),
    (_bodies_xml(mass="NaN"), None, (), "bodies", "finite"),
    (_bodies_xml(mass="-1"), None, (), "bodies", "mass must be >= 0"),
    (_bodies_xml(com="0 0"), None, (), "bodies", "expected 3 numbers"),
    (_bodies_xml(q="0 0 1 0 0"), None, (), "bodies", "expected 6 numbers"),
    (_bodies_xml(q="0 0 1_0 0 0 0"), None, (), "bodies", "expected numbers"),
    (_bodies_xml(com="0 0 inf"), None, (), "bodies", "finite"),
    (_bodies_xml(joint="PLANAR_XY", q="0 0 0"), None, (), "cables", "lie in its plane"),
    (None, _cables_xml([_cable("1 nan 0", "0 0 0"), _cable("-1 0 0", "0 0 0")]), (),
     "cables", "finite"),
    (None, _cables_xml([_cable("1 0 0", "0 0 0", lo="5", hi="1"), _cable("-1 0 0", "0 0 0")]),
     (), "cables", "force_min 5.0 > force_max 1.0"),
    (None, _cables_xml([_cable("1 0 0", "0 0 0", ref="tip"), _cable("-1 0 0", "0 0 0")]), (),
     "cables", "expected com or joint"),
    (None, _cables_xml([_cable("1 0 0", "0 0 0").replace("<link>1</link>", "<link>2</link>"),
                        _cable("-1 0 0", "0 0 0")]), (), "cables", "link 2 does not exist"),
    (None, _cables_xml([_cable("1 0 0", "0 0 0")]), (), "cables", "at least 2 cables"),
    (None, _SPRING, (), "cables", "<cable_linear_spring> is not an ideal"),
    (None, _PULLEY, (), "cables", "<base_rotating_pulley> is not a point attachment"),
    (None, _cables_xml(default="other"), (), "cables", "no cable set 'other'"),
    (None, None, ("--cable-set", "nope"), "cables", "--cable-set"),
]


@pytest.mark.parametrize("bodies,cables,extra,blamed,expected", BAD,
                         ids=[f"{i}-{case[-1][:30]}" for i, case in enumerate(BAD)])
def test_cli_import_bad_input(capsys, tmp_path, bodies, cables, extra, blamed, expected):
    b, c = _write(tmp_path, bodies, cables)
    out = tmp_path / "robot.toml"
    out.write_text("kept\n")
    rc, so, err = run(capsys, "import", "caspr", b, c, "--out", out, *extra)
    assert rc == 2, (so, err)
    assert err.count("\n") == 1 and err.startswith("cablewec: error: "), err
    assert "Traceback" not in err
    assert str(b if blamed == "bodies" else c) in err, err
    assert expected in err, err
    assert out.read_text() == "kept\n"  # nothing half-written, nothing replaced
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([b.name, c.name, out.name])


@pytest.mark.parametrize("args,expected", [
    (("import", "caspr", "missing_bodies.xml", DATA / "FAST_cables.xml", "--out", "x.toml"),
     "missing_bodies.xml: no such file"),
    (("import", "caspr", *_files("FAST"), "--out", "x.csv"), "unknown robot file format"),
    (("import", "caspr", *_files("FAST"), "--out", "nowhere/x.toml"), "does not exist"),
    (("export", "caspr", EXAMPLES / "cogiro.toml", "--out", "out", "--pose", "nowhere"),
     "no pose named 'nowhere'"),
    (("export", "caspr", EXAMPLES / "cogiro.toml", "--out", EXAMPLES / "cogiro.toml"),
     "is not a directory"),
])
def test_cli_bad_paths_and_options(capsys, tmp_path, monkeypatch, args, expected):
    monkeypatch.chdir(tmp_path)
    rc, so, err = run(capsys, *args)
    assert rc == 2 and err.count("\n") == 1 and expected in err, err
    assert list(tmp_path.iterdir()) == []


def test_export_refuses_what_caspr_cannot_hold(capsys, tmp_path):
    src = (EXAMPLES / "cogiro.toml").read_text()
    for key, line, field in (("external", "external_wrench = [0, 0, 0, 1, 0, 0]",
                              "platform.external_wrench"),
                             ("point", "wrench_point = [0.0, 0.0, 0.5]", "platform.wrench_point")):
        f = tmp_path / f"{key}.toml"
        f.write_text(src.replace("[platform]\n", f"[platform]\n{line}\n"))
        rc, so, err = run(capsys, "export", "caspr", f, "--out", tmp_path / key)
        assert rc == 2 and err.count("\n") == 1 and str(f) in err and field in err, err
        assert not (tmp_path / key).exists()
    f = tmp_path / "g.toml"
    f.write_text(src.replace("gravity = 9.81", "gravity = 1.62"))
    rc, so, err = run(capsys, "export", "caspr", f, "--out", tmp_path / "g")
    assert rc == 2 and "gravity" in err


def test_import_accepts_the_doctype_caspr_writes(tmp_path):
    """CASPR's own files reference a DTD (never opened) or declare the cable_set id attribute
    inline; both read."""
    dt = '<!DOCTYPE cables [\n  <!ATTLIST cable_set id ID #REQUIRED>\n]>\n'
    b, c = _write(tmp_path, cables=dt + _cables_xml())
    assert read_caspr(b, c).robot.m == 8
    c.write_text('<!DOCTYPE cables SYSTEM "../../nowhere/cables.dtd">' + _cables_xml())
    assert read_caspr(b, c).robot.m == 8


def test_angles_survive_the_caspr_convention():
    """A spatial home pose with every angle non-zero: CASPR's q_initial angles written are those
    of Rx Ry Rz (scipy's intrinsic XYZ) of the same rotation."""
    from cablewec.io.caspr import caspr_documents

    base = load_robot(EXAMPLES / "spatial_8.toml")
    home = np.array([0.1, -0.2, 0.05, *np.radians([10.0, -35.0, 120.0])])
    r = Robot(model="spatial", anchors=base.anchors, attachments=base.attachments,
              t_min=base.t_min, t_max=base.t_max, mass=base.mass, name="s8",
              named_poses={"home": home})
    docs = caspr_documents(r)
    q = _vec(ET.fromstring(docs["s8_bodies.xml"]).find(".//joint").get("q_initial"))
    np.testing.assert_array_equal(q[:3], home[:3])
    R = Rotation.from_euler("XYZ", q[3:]).as_matrix()
    np.testing.assert_allclose(R, orientation(r, home[None])[0], rtol=0, atol=1e-15)
    assert math.isclose(q[3], math.atan2(-R[1, 2], R[2, 2]), abs_tol=1e-15)


def test_docs_worked_example_runs(capsys, tmp_path, monkeypatch):
    """docs/caspr.md's first example, as written, from a copy of the repository's examples."""
    import shlex
    import shutil

    text = (ROOT / "docs" / "caspr.md").read_text()
    block = text.split("## A worked example", 1)[1].split("```bash\n", 1)[1].split("```", 1)[0]
    cmds = [shlex.split(ln) for ln in block.splitlines() if ln.startswith("cablewec ")]
    assert [c[1] for c in cmds] == ["export", "import", "wec"]
    (tmp_path / "examples").mkdir()
    shutil.copy(EXAMPLES / "cogiro.toml", tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    for c in cmds:
        rc, so, err = run(capsys, *c[1:])
        assert rc == 0 and err == "", (c, err)
    assert "10921.9534 N" in so and "10921.9534 N" in text


@pytest.mark.parametrize("command", ["import", "export"])
def test_help_is_legible_and_its_examples_run(capsys, tmp_path, monkeypatch, command):
    """Each help fits 80 columns; its examples run (from a directory holding the fixtures and a
    copy of examples/)."""
    import shlex
    import shutil

    monkeypatch.setenv("COLUMNS", "80")
    rc, out, err = run(capsys, command, "caspr", "--help")
    assert rc == 0 and err == "" and "Examples:" in out
    assert max(len(ln) for ln in out.splitlines()) <= 80
    text = out.split("Examples:", 1)[1].split("Arguments:", 1)[0].replace("\\\n", " ")
    cmds = [shlex.split(ln) for ln in text.splitlines() if ln.strip().startswith("cablewec ")]
    assert len(cmds) >= 2
    for stem in ("CoGiRo", "CAROCA"):
        for f in _files(stem):
            shutil.copy(f, tmp_path)
    shutil.copytree(EXAMPLES, tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    for c in cmds:
        rc, so, err = run(capsys, *c[1:])
        assert rc == 0 and err == "", (c, err)

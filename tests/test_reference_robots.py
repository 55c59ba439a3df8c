"""The reference robots in examples/ (issue 12 item 5): each file loads, names its source in its
header and has a ``home`` pose; its WEC at home along +z (planar xy: +y) and +x, through
``cablewec.evaluation.evaluate.wec(..., solver="highs")``, equals an LP built here from the file's
own numbers
with scipy's linprog, and equals the table of docs/reference_robots.md to the digits printed."""

from __future__ import annotations

import math
import re
import tomllib

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial.transform import Rotation

from cablewec.evaluation.evaluate import wec
from cablewec.io.robot_file import load_robot
from cablewec.model.query import make_query
from tests.cases import EXAMPLES, ROOT

# file stem -> (the "vertical" direction of the table: +z, or +y for a robot in plane xy)
REFERENCE = {
    "ipanema_1": "+z",
    "cogiro": "+z",
    "caroca": "+z",
    "nist_robocrane": "+z",
    "segesta": "+z",
    "mpi_cable_robot_simulator": "+z",
    "fast": "+z",
    "kntu_planar": "+y",
}
AXES = {"+x": 0, "+y": 1, "+z": 2}


def _raw(stem: str) -> dict:
    return tomllib.loads((EXAMPLES / f"{stem}.toml").read_text())


def _independent_wec(raw: dict, direction: str) -> float | None:
    """max f such that the cables (tensions within bounds) plus the weight give the wrench f*d
    (every other force and every torque about the COM zero); None if infeasible."""
    planar = raw["model"] == "planar"
    g = raw.get("gravity", 9.81)
    plat = raw.get("platform", {})
    mass = plat.get("mass", 0.0)
    home = raw["poses"]["home"]
    k = 2 if planar else 3
    com = np.array(plat.get("com", [0.0] * k), dtype=float)
    p = np.array(home[:k], dtype=float)
    if planar:
        th = math.radians(home[2]) if len(home) > 2 else 0.0
        R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    else:  # cablewec: R = Rz(rz) Ry(ry) Rx(rx), i.e. intrinsic Z-Y'-X''
        ang = list(home[3:]) + [0.0] * (6 - len(home))
        R = Rotation.from_euler("ZYX", [ang[2], ang[1], ang[0]], degrees=True).as_matrix()
    n = 3 if planar else 6
    cols, bounds = [], []
    for c in raw["cable"]:
        a = np.array(c["anchor"], dtype=float)
        b = np.array(c["attachment"], dtype=float)
        v = a - (p + R @ b)
        u = v / np.linalg.norm(v)
        r = R @ (b - com)
        t = [r[0] * u[1] - r[1] * u[0]] if planar else list(np.cross(r, u))
        cols.append([*u, *t])
        lo, hi = c["tension"] if "tension" in c else (raw["tension"]["min"], raw["tension"]["max"])
        bounds.append((lo, hi))
    S = np.array(cols).T
    weight = np.zeros(n)
    if not (planar and raw["plane"] == "xy"):
        if planar:  # the plane's second axis is world z (planes xz, yz)
            weight[1] = -mass * g
        else:
            weight[2] = -mass * g
    e = np.zeros(n)
    e[AXES[direction]] = 1.0
    m = S.shape[1]
    # variables [tau; f]: S tau + weight = f e, maximise f
    A = np.hstack([S, -e[:, None]])
    cost = np.zeros(m + 1)
    cost[-1] = -1.0
    res = linprog(cost, A_eq=A, b_eq=-weight, bounds=[*bounds, (None, None)], method="highs")
    if res.status == 2:
        return None
    assert res.status == 0, res.message
    return float(res.x[-1])


def _readme_table() -> dict[str, tuple[str, str]]:
    sec = (ROOT / "docs" / "reference_robots.md").read_text()
    rows = {}
    for line in sec.splitlines():
        hit = re.search(r"\((?:\.\./)?examples/(\w+)\.toml\)", line)
        if line.startswith("|") and hit:
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            rows[hit.group(1)] = (cells[-2], cells[-1])
    return rows


def _printed(value: float | None, cell: str) -> bool:
    if value is None:
        return cell.startswith("infeasible")
    num = re.match(r"[-\d.,]+", cell).group(0).replace(",", "")
    decimals = len(num.split(".")[1]) if "." in num else 0
    return f"{value:.{decimals}f}" == num


@pytest.mark.parametrize("stem", sorted(REFERENCE))
def test_file_loads_with_source_and_home(stem):
    path = EXAMPLES / f"{stem}.toml"
    text = path.read_text()
    header = text.split("\nname =", 1)[0]
    assert re.search(r"^# Source: ", header, re.M), "no source line in the header"
    assert "darwinlau/CASPR" in header and "data/model_config/models/" in header
    r = load_robot(path)
    assert "home" in r.named_poses
    raw = _raw(stem)
    assert r.m == len(raw["cable"])
    np.testing.assert_array_equal(r.attachments, [c["attachment"] for c in raw["cable"]])


@pytest.mark.parametrize("stem", sorted(REFERENCE))
def test_wec_at_home_matches_independent_lp_and_readme(stem):
    r = load_robot(EXAMPLES / f"{stem}.toml")
    raw = _raw(stem)
    table = _readme_table()
    assert stem in table, "robot missing from docs/reference_robots.md"
    for direction, cell in zip((REFERENCE[stem], "+x"), table[stem], strict=True):
        res = wec(r, r.named_poses["home"], make_query(r, direction=direction), solver="highs")
        ref = _independent_wec(raw, direction)
        if ref is None:
            assert res.status == "infeasible", (direction, res.status)
            assert res.value is None
        else:
            assert res.status == "optimal", (direction, res.status)
            assert res.value == pytest.approx(ref, rel=1e-9, abs=0.0), direction
        assert _printed(res.value, cell), (direction, res.value, cell)


def test_readme_lists_exactly_the_reference_robots():
    assert set(_readme_table()) == set(REFERENCE)

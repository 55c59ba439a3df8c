"""cablewec certify: proven / refuted boxes checked against sampling (the engine on 10^5..10^6
random poses inside them, HiGHS on a subsample), a planted error that the sampling test catches,
the exact tension box, the CLI (--json is to_dict(), --out files, bad input one line, exit 2)."""

import json

import numpy as np
import pytest

from cablewec import load_robot, make_query
from cablewec.analyses import certify as C
from cablewec.analyses.certify import Verdict, certify, parse_region
from cablewec.cli import main
from cablewec.evaluation.evaluate import evaluate
from cablewec.evaluation.result import OPTIMAL
from tests.cases import EXAMPLES

CROSSED = EXAMPLES / "planar_crossed.toml"
SPATIAL = EXAMPLES / "spatial_8.toml"
RNG = np.random.default_rng(14)


def _sample_boxes(res, idx, count, rng):
    """``count`` random poses spread over boxes ``idx`` (by measure), radians."""
    vol = np.prod(res.hi[idx] - res.lo[idx], axis=1)
    pick = rng.choice(idx, size=count, p=vol / vol.sum())
    t = rng.random((count, res.lo.shape[1]))
    pts = res.lo[pick] + t * (res.hi[pick] - res.lo[pick])
    plo, _ = res.region.pose_boxes(pts, pts)
    dim = res.region.dim
    plo[:, dim:] = np.radians(plo[:, dim:])
    return plo


def violations(robot, query, res, count, *, rng, highs=0):
    """Poses inside proven boxes with WEC < v, and inside refuted ones with WEC >= v, counted
    by the engine on ``count`` poses of each kind (and by HiGHS on ``highs`` of them)."""
    v = res.min_value
    tol = 1e-9 * max(1.0, abs(v))  # the tool's exactness: values agree with HiGHS to 1e-9
    out = {}
    for code, name in ((Verdict.PROVEN, "proven"), (Verdict.REFUTED, "refuted")):
        idx = np.flatnonzero(res.verdict == code)
        if idx.size == 0:
            out[name] = (0, 0)
            continue
        poses = _sample_boxes(res, idx, count, rng)
        counts = []
        for solver, P in (("engine", poses), ("highs", poses[:highs])):
            if P.shape[0] == 0:
                counts.append(0)
                continue
            b = evaluate(robot, P, query, solver=solver)
            val = np.where(b.status[:, 0] == OPTIMAL, b.values[:, 0], -np.inf)
            bad = val < v - tol if code == Verdict.PROVEN else val >= v + tol
            counts.append(int(bad.sum()))
        out[name] = tuple(counts)
    return out


@pytest.fixture(scope="module")
def crossed():
    robot = load_robot(CROSSED)
    query = make_query(robot, direction="+x")
    region = parse_region(robot, ["x=-1:1", "y=-1:1"])
    return robot, query, region


def test_planar_boxes_hold_under_sampling(crossed):
    robot, query, region = crossed
    res = certify(robot, region=region, query=query, min_value=100.0, depth=16)
    m = res.measures()
    assert m["proven"] > 1.3 and m["refuted"] > 2.2  # the map: 1.52 m^2 with WEC >= 100
    assert abs(sum(m.values()) - region.measure) < 1e-12
    bad = violations(robot, query, res, 10**6, rng=RNG, highs=3000)
    assert bad == {"proven": (0, 0), "refuted": (0, 0)}, bad


def test_planted_error_is_caught(crossed, monkeypatch):
    """An enclosure made 1% too tight (the support of the available wrench set 1% too high)
    proves boxes that are not: the sampling test above must see it."""
    robot, query, region = crossed
    monkeypatch.setattr(C.box_facets, "PLANTED_ERROR", 0.01)
    res = certify(robot, region=region, query=query, min_value=100.0, depth=16)
    bad = violations(robot, query, res, 10**6, rng=np.random.default_rng(1))
    assert bad["proven"][0] > 0


@pytest.mark.parametrize("specs, depth, kinds", [
    (["x=-0.4:0.4", "y=-0.4:0.4", "z=-0.8:0.8"], 11, ("proven", "refuted")),
    (["x=-0.4:0.4", "y=-0.4:0.4", "z=-0.8:-0.4", "rz=-5:5"], 11, ("proven",)),
])
def test_spatial_and_orientation_boxes_hold_under_sampling(specs, depth, kinds):
    robot = load_robot(SPATIAL)
    query = make_query(robot, direction="+z")
    region = parse_region(robot, specs)
    res = certify(robot, region=region, query=query, min_value=5.0, depth=depth)
    assert all(res.counts()[k] > 0 for k in kinds), res.counts()
    bad = violations(robot, query, res, 2 * 10**5, rng=RNG, highs=1000)
    assert bad == {"proven": (0, 0), "refuted": (0, 0)}, bad


def test_vertical_robot_with_fixed_value_and_weight_lever():
    """Plane xz with gravity, a fixed component other than 0, a centre of mass off the wrench
    point (w_e depends on the angle) and an angle range."""
    from cablewec.model.robot import Robot

    robot = Robot(model="planar", plane="xz", anchors=[[-1, 1], [1, 1], [-1, -1], [1, -1]],
                  attachments=[[-0.2, 0.1], [0.2, 0.1], [-0.2, -0.1], [0.2, -0.1]],
                  t_min=5, t_max=100, mass=5, com=[0.05, 0.02])
    query = make_query(robot, direction="+x", fix={"t": 1.5})
    region = parse_region(robot, ["x=-0.6:0.6", "z=-0.6:0.6", "angle=-10:10"])
    res = certify(robot, region=region, query=query, min_value=60.0, depth=12)
    assert res.counts()["proven"] > 0 and res.counts()["refuted"] > 0
    bad = violations(robot, query, res, 2 * 10**5, rng=RNG, highs=500)
    assert bad == {"proven": (0, 0), "refuted": (0, 0)}, bad


def test_rank_deficient_everywhere_is_never_proven():
    """Every cable through the platform's origin: the torque row of S is 0 at every pose, the
    available wrench set is flat (rank 2). Its WEC with t fixed at 0 exists, but the facet test
    cannot prove it (G_c has rank 2, no facet with a positive support): undecided, never a
    wrong verdict; refuted boxes still hold."""
    from cablewec.model.robot import Robot

    robot = Robot(model="planar", plane="xy", anchors=[[-1, 0], [1, 0], [0, 1], [0, -1]],
                  attachments=[[0, 0]] * 4, t_min=1, t_max=10)
    query = make_query(robot, direction="+x")
    region = parse_region(robot, ["x=-0.5:0.5", "y=-0.5:0.5"])
    res = certify(robot, region=region, query=query, min_value=5.0, depth=8)
    assert res.counts()["proven"] == 0
    bad = violations(robot, query, res, 10**5, rng=RNG, highs=300)
    assert bad == {"proven": (0, 0), "refuted": (0, 0)}


def test_zero_length_cable_box_is_undecided():
    """A box holding a pose where a cable has zero length (the direction is undefined)."""
    robot = load_robot(CROSSED)
    query = make_query(robot, direction="+x")
    p = C._problem(robot, query, 1.0)
    # cable 1: anchor (-1, -1), attachment (0.2, -0.1): zero length at p = (-1.2, -0.9)
    v = C.box_verdicts(p, np.array([[-1.21, -0.91, 0.0]]), np.array([[-1.19, -0.89, 0.0]]))
    assert v.tolist() == [Verdict.UNDECIDED]


def test_exact_halves():
    lo = np.array([5.0, 0.1, 0.0, 1.0])
    hi = np.array([100.0, 0.7, 3.0, 1.0])
    from fractions import Fraction as Fr

    mid, h_in, h_out = C._exact_halves(lo, hi)
    for i in range(4):
        assert Fr(mid[i]) - Fr(h_in[i]) >= Fr(lo[i]) and Fr(mid[i]) + Fr(h_in[i]) <= Fr(hi[i])
        assert Fr(mid[i]) - Fr(h_out[i]) <= Fr(lo[i]) and Fr(mid[i]) + Fr(h_out[i]) >= Fr(hi[i])


def test_facet_normals_are_orthogonal():
    G = RNG.normal(size=(3, 6, 8))
    subsets = C.facet_subsets(8, 6)
    nu = C.facet_normals(G, subsets)
    mid = nu.mid()
    for b in range(3):
        for j, J in enumerate(subsets):
            dots = mid[b, j] @ G[b][:, J]
            assert np.all(np.abs(dots) <= 1e-12 * np.linalg.norm(mid[b, j]) * 10)
            assert np.all(nu.hi[b, j] - nu.lo[b, j] <= 1e-11 * max(1.0, np.abs(mid[b, j]).max()))
    # the enclosure holds the exact minors (rational arithmetic on a few of them)
    from fractions import Fraction

    def det(rows):
        if len(rows) == 1:
            return rows[0][0]
        return sum((-1) ** i * rows[i][0] * det([r[1:] for k, r in enumerate(rows) if k != i])
                   for i in range(len(rows)))

    for j in (0, 17, 55):
        Mq = [[Fraction(float(x)) for x in row] for row in G[0][:, subsets[j]]]
        for k in range(6):
            exact = (-1) ** k * det([r for i, r in enumerate(Mq) if i != k])
            assert Fraction(float(nu.lo[0, j, k])) <= exact <= Fraction(float(nu.hi[0, j, k]))


def test_result_to_dict_and_boxes(crossed):
    robot, query, region = crossed
    res = certify(robot, region=region, query=query, min_value=100.0, depth=6, samples=21)
    d = res.to_dict()
    assert d["axes"] == ["x", "y"] and d["measure_unit"] == "m^2"
    assert set(d["measures"]) == {"proven", "refuted", "undecided"}
    assert d["sampled"]["points"] == 441
    # the sampled fraction is an independent HiGHS count on the same grid
    g = res.sample_grid
    b = evaluate(robot, g.poses(), query, solver="highs")
    hits = np.sum((b.status[:, 0] == OPTIMAL) & (b.values[:, 0] >= 100.0))
    assert d["sampled"]["at_least"] == hits
    boxes = res.boxes()
    assert {"lo", "hi", "verdict"} <= set(boxes["boxes"][0])
    assert len(boxes["boxes"]) == res.lo.shape[0]


def _run(capsys, args):
    rc = main(args)
    out, err = capsys.readouterr()
    return rc, out, err


def test_cli_json_and_outputs(capsys, tmp_path, crossed):
    robot, query, region = crossed
    j, c, png = tmp_path / "b.json", tmp_path / "b.csv", tmp_path / "b.png"
    rc, out, err = _run(capsys, ["certify", str(CROSSED), "-g", "x=-1:1", "-g", "y=-1:1",
                                 "--direction", "+x", "--min", "100", "--depth", "8",
                                 "--samples", "21", "--json", "--no-progress", "-o", str(j),
                                 "-o", str(c), "-o", str(png)])
    assert rc == 0, err
    d = json.loads(out)
    lib = certify(robot, region=region, query=query, min_value=100.0, depth=8, samples=21)
    assert d["measures"] == lib.to_dict()["measures"]
    boxes = json.loads(j.read_text())
    assert boxes["axes"] == ["x", "y"]
    assert {b["verdict"] for b in boxes["boxes"]} <= {"proven", "refuted", "undecided"}
    area = sum(np.prod(np.subtract(b["hi"], b["lo"])) for b in boxes["boxes"]
               if b["verdict"] == "proven")
    assert abs(area - d["measures"]["proven"]) < 1e-12
    assert c.read_text().startswith("x_lo,x_hi,y_lo,y_hi,verdict")
    assert png.stat().st_size > 1000


@pytest.mark.parametrize("args, needle", [
    (["-g", "x=-1:1:5", "--min", "1"], "--grid"),
    (["-g", "q=-1:1", "--min", "1"], "unknown axis"),
    (["-g", "x=1:-1", "--min", "1"], "LO must be below HI"),
    (["-g", "x=-1:1", "-g", "x=0:1", "--min", "1"], "twice"),
    (["-g", "x=-1:1", "--min", "nan"], "--min"),
    (["-g", "x=-1:1", "--min", "1", "--tolerance", "-1"], "--tolerance"),
    (["-g", "x=-1:1", "--min", "1", "--samples", "1"], "--samples"),
    (["-g", "x=-1:1", "--min", "1", "-o", "boxes.txt"], "unknown output format"),
    (["-g", "x=-1:1", "-g", "y=-1:1", "--min", "1", "--fix", "f_o=1", "--fix", "t=0"],
     None),
    (["--min", "1"], "at least one"),
])
def test_cli_bad_input_one_line(capsys, tmp_path, args, needle):
    rc, out, err = _run(capsys, ["certify", str(CROSSED), "--no-progress", "--depth", "2",
                                 "--samples", "0", *args])
    if needle is None:  # a valid variant (fixed values other than 0) for contrast
        assert rc == 0, err
        return
    assert rc == 2, (out, err)
    assert err.count("\n") == 1 and "Traceback" not in err and needle in err, err


def test_cli_refuses_uncovered_query(capsys):
    rc, out, err = _run(capsys, ["certify", str(CROSSED), "-g", "x=-1:1", "--min", "1",
                                 "--direction", "+x", "--no-progress"])
    assert rc == 0, err
    from cablewec._base.errors import CablewecError

    robot = load_robot(CROSSED)
    with pytest.raises(CablewecError, match="paper-default"):
        certify(robot, region=parse_region(robot, ["x=-1:1"]),
                query=make_query(robot, direction="+x", free=["t"]), min_value=1.0)


@pytest.mark.parametrize("robot_file, direction, v, half, turn", [
    (CROSSED, "+x", 100.0, 0.02, 0.0), (SPATIAL, "+z", 5.0, 0.01, 0.0),
    (CROSSED, "+x", 100.0, 0.02, 2.0), (SPATIAL, "+z", 5.0, 0.01, 0.5)])
def test_tension_enclosure_holds_the_solved_tensions(robot_file, direction, v, half, turn):
    """The tension test (analyses/tension_proof.py) against the tool's own frame rows at random
    poses of each box: the affine tensions ``t(p) = tau_c + K (p - p_c)`` lie in their
    enclosure, the residual ``y - A(p) t(p)`` in its mean-value enclosure, and where the box is
    proven, HiGHS finds the correction ``|c| <= h`` with ``A(p) c = r(p)``."""
    from scipy.optimize import linprog

    from cablewec.analyses import tension_proof as TP
    from cablewec.analyses.box_enclosures import frame_matrices
    from cablewec.model.query import frame_rows
    from cablewec.model.wrench_matrix import wrench_matrix

    robot = load_robot(robot_file)
    query = make_query(robot, direction=direction)
    p = C._problem(robot, query, v)
    rng = np.random.default_rng(5)
    B, d = 60, robot.dim
    c = rng.uniform(-0.6, 0.6, (B, d))
    lo = np.zeros((B, robot.pose_dim))
    hi = np.zeros((B, robot.pose_dim))
    lo[:, :d], hi[:, :d] = c - half, c + half
    lo[:, -1], hi[:, -1] = -turn, turn  # the planar angle / rz, degrees
    rows = frame_matrices(robot, query.frame, lo, hi)
    proven = C._tension_test(p, rows, lo, hi, np.ones(B, bool))
    L = TP._last
    cols = list(range(d)) + ([robot.pose_dim - 1] if turn else [])
    checked = solved = 0
    for j, b in enumerate(L["idx"]):
        pts = lo[b] + rng.random((50, robot.pose_dim)) * (hi[b] - lo[b])
        pc = 0.5 * lo[b] + 0.5 * hi[b]
        t = L["tau_c"][j] + (pts[:, cols] - pc[cols]) @ L["K"][j].T  # (50, m)
        pts[:, d:] = np.radians(pts[:, d:])
        M = frame_rows(wrench_matrix(robot, pts), query)
        A, bb = M[:, :, :-1], M[:, :, -1]
        y = np.zeros(robot.n)
        y[query.objective_index] = v
        r = y[None] - bb - np.einsum("pnm,pm->pn", A, t)
        T, R = L["T"], L["r"]
        ts, rs = 1e-9 * (1 + np.abs(t)), 1e-9 * (1 + np.abs(r))
        assert np.all(t >= T.lo[j] - ts) and np.all(t <= T.hi[j] + ts), b
        assert np.all(r >= R.lo[j] - rs) and np.all(r <= R.hi[j] + rs), b
        checked += 1
        if proven[b]:
            h = L["h"][j]
            for k in range(5):
                res = linprog(np.zeros(robot.m), A_eq=A[k], b_eq=r[k],
                              bounds=list(zip(-h, h, strict=True)), method="highs")
                assert res.status == 0, (b, k)
                solved += 1
    assert checked > B // 3 and solved > 0, (checked, solved)


def _random_boxes(robot_file, direction, *, seed, spread, half, turn, count=40):
    """``count`` seeded boxes (positions within +-``spread``, half-width ``half``; the last
    angle within +-``turn`` degrees) and what the derivative tests need of them: the robot, its
    query, the generator, the boxes' ends and centres, their frame-row enclosures and the
    centres', the enclosed derivatives, the varied coordinates and their offsets."""
    from cablewec.analyses import tension_proof as TP
    from cablewec.analyses.box_enclosures import frame_matrices
    from cablewec.model.robot import PLANE_AXES

    robot = load_robot(robot_file)
    query = make_query(robot, direction=direction)
    rng = np.random.default_rng(seed)
    d = robot.dim
    c = rng.uniform(-spread, spread, (count, d))
    lo, hi = np.zeros((count, robot.pose_dim)), np.zeros((count, robot.pose_dim))
    lo[:, :d], hi[:, :d] = c - half, c + half
    lo[:, -1], hi[:, -1] = -turn, turn
    pc = 0.5 * lo + 0.5 * hi
    rows = frame_matrices(robot, query.frame, lo, hi)
    centre = frame_matrices(robot, query.frame, pc, pc)
    axes = [PLANE_AXES[robot.plane][j] for j in range(2)] if robot.planar else [0, 1, 2]
    rot = PLANE_AXES[robot.plane][2] if robot.planar else 2
    dAs = TP.frame_derivatives(robot, query.frame, rows, axes, rot)
    cols = list(range(d)) + [robot.pose_dim - 1]
    delta = C.Interval(lo[:, cols], hi[:, cols]) - C.Interval(pc[:, cols])
    return robot, query, rng, lo, hi, pc, rows, centre, dAs, cols, delta


@pytest.mark.parametrize("robot_file, direction, half, turn", [
    (CROSSED, "+x", 0.05, 3.0), (SPATIAL, "+z", 0.03, 2.0)])
def test_affine_enclosures_hold_for_random_gains(robot_file, direction, half, turn):
    """``affine_enclosures`` for random centre tensions and gains K (not the first-order ones,
    so the residual has a first-order part): the residual ``y - A(p) t(p)`` at random poses lies
    in the enclosure. Dropping the ``A K`` term of the derivative makes this fail."""
    from cablewec.analyses import tension_proof as TP
    from cablewec.model.query import frame_rows
    from cablewec.model.wrench_matrix import wrench_matrix

    robot, query, rng, lo, hi, pc, rows, centre, dAs, cols, delta = _random_boxes(
        robot_file, direction, seed=9, spread=0.6, half=half, turn=turn)
    B, d, m = lo.shape[0], robot.dim, robot.m
    y = C.Interval(rng.normal(size=(B, robot.n))) - rows.b
    tau_c = rng.uniform(1.0, 9.0, (B, m))
    K = rng.normal(scale=20.0, size=(B, m, len(cols)))
    K[..., -1] *= 0.05  # per degree
    T, R = TP.affine_enclosures(rows.A, centre.A, dAs, y, delta, tau_c, K)
    pts = lo[:, None] + rng.random((B, 40, robot.pose_dim)) * (hi - lo)[:, None]
    t = tau_c[:, None] + np.einsum("bmk,bpk->bpm", K, pts[..., cols] - pc[:, None, cols])
    rad = pts.copy()
    rad[..., d:] = np.radians(rad[..., d:])
    M = frame_rows(wrench_matrix(robot, rad.reshape(-1, robot.pose_dim)), query)
    A, bb = M[:, :, :-1].reshape(B, 40, robot.n, m), M[:, :, -1].reshape(B, 40, robot.n)
    r = y.mid()[:, None] + rows.b.mid()[:, None] - bb - np.einsum("bpnm,bpm->bpn", A, t)
    tol_r = 1e-9 * (1 + np.abs(r))
    assert np.all(r >= R.lo[:, None] - tol_r) and np.all(r <= R.hi[:, None] + tol_r)
    assert np.all(t >= T.lo[:, None] - 1e-9) and np.all(t <= T.hi[:, None] + 1e-9)


@pytest.mark.parametrize("robot_file, direction, v, half, turn", [
    (CROSSED, "+x", 100.0, 0.05, 3.0), (SPATIAL, "+z", 5.0, 0.03, 2.0)])
def test_dual_refutation_enclosures_and_highs(robot_file, direction, v, half, turn):
    """The dual refutation: ``dual_enclosures`` for random ``nu_c``, N, tau* hold
    ``nu(p) . A_i(p)`` and ``nu(p) . (y - A(p) tau*)`` computed from the tool's frame rows at
    random poses (dropping the ``N . A`` term makes this fail); boxes it refutes have WEC < v
    (or are infeasible) at random poses, by HiGHS."""
    from cablewec.analyses import tension_proof as TP
    from cablewec.analyses.box_enclosures import frame_matrices
    from cablewec.model.query import frame_rows
    from cablewec.model.wrench_matrix import wrench_matrix

    robot, query, rng, lo, hi, pc, rows, centre, dAs, cols, delta = _random_boxes(
        robot_file, direction, seed=11, spread=0.7, half=half, turn=turn)
    B, d, m, n = lo.shape[0], robot.dim, robot.m, robot.n
    y = C.Interval(rng.normal(size=(B, n))) - rows.b
    nc = rng.normal(size=(B, n))
    N = rng.normal(scale=3.0, size=(B, n, len(cols)))
    N[..., -1] *= 0.05  # per degree
    tstar = rng.uniform(0.0, 10.0, (B, m))
    R, psi = TP.dual_enclosures(rows.A, centre.A, dAs, y, delta, nc, N, tstar)
    pts = lo[:, None] + rng.random((B, 40, robot.pose_dim)) * (hi - lo)[:, None]
    nu = nc[:, None] + np.einsum("bnk,bpk->bpn", N, pts[..., cols] - pc[:, None, cols])
    rad = pts.copy()
    rad[..., d:] = np.radians(rad[..., d:])
    M = frame_rows(wrench_matrix(robot, rad.reshape(-1, robot.pose_dim)), query)
    A, bb = M[:, :, :-1].reshape(B, 40, n, m), M[:, :, -1].reshape(B, 40, n)
    r_true = np.einsum("bpn,bpnm->bpm", nu, A)
    yy = y.mid()[:, None] + rows.b.mid()[:, None] - bb
    psi_true = np.einsum("bpn,bpn->bp", nu, yy - np.einsum("bpnm,bm->bpn", A, tstar))
    tr, tp = 1e-9 * (1 + np.abs(r_true)), 1e-9 * (1 + np.abs(psi_true))
    assert np.all(r_true >= R.lo[:, None] - tr) and np.all(r_true <= R.hi[:, None] + tr)
    assert np.all(psi_true >= psi.lo[:, None] - tp) and np.all(psi_true <= psi.hi[:, None] + tp)
    # refuted boxes, by HiGHS (a whole region's undecided boxes at a middle depth)
    region = parse_region(robot, [f"{a}=-0.9:0.9" for a in robot.pose_names[:d]])
    p = C._problem(robot, query, v)
    boxes = []
    for lvl in range(7 if robot.planar else 9):
        lo_b = region.lo + (region.hi - region.lo) * rng.random((120, d)) * 0.95
        boxes.append((lo_b, lo_b + (region.hi - region.lo) / 2 ** (lvl / d + 1)))
    lo_b = np.concatenate([b[0] for b in boxes])
    hi_b = np.concatenate([b[1] for b in boxes])
    plo, phi = region.pose_boxes(lo_b, hi_b)
    rows = frame_matrices(robot, query.frame, plo, phi)
    Gc = (rows.A * C.Interval(p.h_in)).mid()
    nuJ = C.facet_normals(Gc, p.subsets).mid()
    ref = C._derivative_tests(p, rows, plo, phi, np.zeros(len(plo), bool),
                              np.ones(len(plo), bool), nuJ)[1]
    idx = np.flatnonzero(ref)
    assert idx.size > 20, idx.size
    idx = idx[:60]
    t = rng.random((idx.size, 10, d))
    P = np.zeros((idx.size * 10, robot.pose_dim))
    P[:, :d] = (plo[idx, None, :d] + t * (phi[idx, None, :d] - plo[idx, None, :d])).reshape(-1, d)
    res = evaluate(robot, P, query, solver="highs")
    val = np.where(res.status[:, 0] == OPTIMAL, res.values[:, 0], -np.inf)
    assert np.all(val < v + 1e-9 * v), val.max()


def test_zonotope_contains_by_hand():
    """The zonotope test of the tension test at point poses of the planar crossed robot, where
    ``A`` is exact: 0 and half of a point of ``G [-1, 1]^m`` are inside; the support point
    ``G sign(G^T w)`` scaled by 1.01 is outside (its distance along w exceeds the support)."""
    from cablewec.analyses import tension_proof as TP
    from cablewec.analyses.box_enclosures import frame_matrices

    robot = load_robot(CROSSED)
    query = make_query(robot, direction="+x")
    rng = np.random.default_rng(3)
    P = np.zeros((6, robot.pose_dim))
    P[:, :2] = rng.uniform(-0.5, 0.5, (6, 2))
    rows = frame_matrices(robot, query.frame, P, P)
    h = rng.uniform(0.5, 2.0, (6, robot.m))
    G = rows.A.mid() * h[:, None, :]
    s = rng.uniform(-1, 1, (6, robot.m))
    w = rng.normal(size=(6, robot.n))
    support = np.einsum("bnm,bm->bn", G, np.sign(np.einsum("bnm,bn->bm", G, w)))
    cases = [(np.zeros((6, robot.n)), True), (0.5 * np.einsum("bnm,bm->bn", G, s), True),
             (1.01 * support, False)]
    for r, inside in cases:
        got = TP.zonotope_contains(robot, query.frame, rows, h, C.Interval(r))
        assert np.all(got == inside), (got, inside)


def test_torque_objective_boxes_hold_under_sampling():
    """The torque objective (planar t, every force component fixed at 0)."""
    robot = load_robot(CROSSED)
    query = make_query(robot, objective="torque")
    region = parse_region(robot, ["x=-0.8:0.8", "y=-0.8:0.8"])
    # the sampled torque WEC spans about 0..20 N m here: a level through the middle
    res = certify(robot, region=region, query=query, min_value=8.0, depth=12)
    assert res.counts()["proven"] > 0 and res.counts()["refuted"] > 0, res.counts()
    bad = violations(robot, query, res, 2 * 10**5, rng=RNG, highs=500)
    assert bad == {"proven": (0, 0), "refuted": (0, 0)}, bad


@pytest.mark.parametrize("robot_file, direction", [(CROSSED, "+x"), (SPATIAL, "+z")])
def test_frame_derivatives_enclose_finite_differences(robot_file, direction):
    """dA/dp_k and dA/dtheta of the tension test at point boxes against central differences of
    the tool's frame rows."""
    from cablewec.analyses.box_enclosures import frame_matrices
    from cablewec.analyses.tension_proof import frame_derivatives
    from cablewec.model.query import frame_rows
    from cablewec.model.robot import PLANE_AXES
    from cablewec.model.wrench_matrix import wrench_matrix

    robot = load_robot(robot_file)
    query = make_query(robot, direction=direction)
    rng = np.random.default_rng(8)
    d = robot.dim
    poses = np.zeros((20, robot.pose_dim))
    poses[:, :d] = rng.uniform(-0.6, 0.6, (20, d))
    poses[:, -1] = rng.uniform(-20, 20, 20)  # degrees
    rows = frame_matrices(robot, query.frame, poses, poses)
    axes = [PLANE_AXES[robot.plane][j] for j in range(2)] if robot.planar else [0, 1, 2]
    rot = PLANE_AXES[robot.plane][2] if robot.planar else 2
    dAs = frame_derivatives(robot, query.frame, rows, axes, rot)
    h = 1e-6
    for k, col in enumerate(list(range(d)) + [robot.pose_dim - 1]):
        up_, dn = poses.copy(), poses.copy()
        up_[:, col] += h
        dn[:, col] -= h
        for q_ in (up_, dn):
            q_[:, d:] = np.radians(q_[:, d:])
        fd = (frame_rows(wrench_matrix(robot, up_), query)[:, :, :-1]
              - frame_rows(wrench_matrix(robot, dn), query)[:, :, :-1]) / (2 * h)
        tol = 1e-6 * (1 + np.abs(fd))
        assert np.all(fd >= dAs[k].lo - tol) and np.all(fd <= dAs[k].hi + tol), k


# -- the refinement's limits (issue 22, items 7 and 8) --------------------------------------------

def test_default_refines_until_one_percent_undecided(crossed):
    """The default (no depth, no tolerance) refines until the undecided boxes measure at most 1 %
    of the region, and says so; the fixed depth 12 of before left 5.7 %.undecided."""
    robot, query, region = crossed
    res = certify(robot, region=region, query=query, min_value=100.0)
    m = res.measures()
    assert m["undecided"] <= 0.01 * region.measure
    assert res.stopped.startswith("undecided below 1%") and res.to_dict()["stopped"] == res.stopped
    old = certify(robot, region=region, query=query, min_value=100.0, depth=12)
    assert old.measures()["undecided"] > 0.05 * region.measure and old.stopped == "depth 12"


def test_time_limit_stops_before_a_level_would_pass_it(crossed):
    robot, query, region = crossed
    res = certify(robot, region=region, query=query, min_value=100.0, undecided_target=0.0,
                  time_limit=0.05)
    assert res.stopped.startswith("time limit 0.05 s")
    assert res.seconds < 2.0 and res.measures()["undecided"] > 0


@pytest.mark.parametrize("tolerance, needle", [(1e-300, "floating-point resolution"),
                                               (1e-12, "needs 82 bisections")])
def test_tolerance_past_the_resolution_or_depth_is_refused(crossed, tolerance, needle):
    robot, query, region = crossed
    from cablewec._base.errors import CablewecError

    with pytest.raises(CablewecError, match=needle):
        certify(robot, region=region, query=query, min_value=100.0, tolerance=tolerance)
    # the smallest tolerance the message offers is accepted, and its depth is what it takes
    assert C.bisections_for(region, C.smallest_tolerance(region)) <= C.MAX_DEPTH
    res = certify(robot, region=region, query=query, min_value=100.0, tolerance=0.5)
    assert res.depth <= C.bisections_for(region, 0.5) == 4


def test_cli_tolerance_refused_one_line(capsys):
    code, out, err = _run(capsys, ["certify", str(CROSSED), "-g", "x=-1:1", "-g", "y=-1:1",
                                   "--direction", "+x", "--min", "100", "--tolerance", "1e-300"])
    assert code == 2 and err.count("\n") == 1 and "--tolerance" in err and out == ""


def test_a_tolerance_run_says_the_tolerance_stopped_it(crossed):
    robot, query, region = crossed
    res = certify(robot, region=region, query=query, min_value=100.0, tolerance=1e300)
    assert res.depth == 0 and res.stopped.startswith("tolerance"), res.stopped
    res = certify(robot, region=region, query=query, min_value=100.0, depth=0)
    assert res.stopped == "depth 0"

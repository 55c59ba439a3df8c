"""Smoke test: the paper's crossed robot at P, HiGHS against an independent vertex enumeration."""

import itertools

import numpy as np

from cablewec import load_robot, make_query, structure_matrix, wec
from tests.cases import EXAMPLES


def brute_force_wec(S, t_min, t_max, e):
    """Max e.w over w = S tau with the other components 0, by enumerating LP vertices (m=4, n=3).

    A vertex of {tau: P S tau = 0, t_min <= tau <= t_max} (P projects out the objective) has
    m - (n - 1) = 2 tensions at bounds... here n-1 = 2 equality rows, so at a vertex at least 2 of
    4 tensions sit at a bound; solve for the other 2.
    """
    n, m = S.shape
    others = [j for j in range(n) if j != e]
    A = S[others]
    best = -np.inf
    for free in itertools.combinations(range(m), len(others)):
        fixed = [i for i in range(m) if i not in free]
        for bounds in itertools.product(*[(t_min[i], t_max[i]) for i in fixed]):
            tau = np.zeros(m)
            tau[fixed] = bounds
            Af = A[:, list(free)]
            if abs(np.linalg.det(Af)) < 1e-12:
                continue
            tau[list(free)] = np.linalg.solve(Af, -A[:, fixed] @ tau[fixed])
            if np.all(tau >= t_min - 1e-9) and np.all(tau <= t_max + 1e-9):
                best = max(best, S[e] @ tau)
    return best


def test_crossed_robot_at_p_matches_vertex_enumeration():
    robot = load_robot(EXAMPLES / "planar_crossed.toml")
    pose = np.array([-0.2, 0.2, 0.0])
    S = structure_matrix(robot, pose)[0]
    expected = brute_force_wec(S, robot.t_min, robot.t_max, 0)
    res = wec(robot, pose, make_query(robot, direction="+x"), solver="highs")
    assert res.status.value == "optimal"
    assert abs(res.value - expected) <= 1e-9 * abs(expected)


def test_version(capsys):
    from importlib.metadata import version

    from cablewec.cli import main

    assert main(["--version"]) == 0
    assert capsys.readouterr().out == f"cablewec {version('cablewec')}\n"

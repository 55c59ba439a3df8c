"""Every figure of the paper's section 3 regenerated from the shipped example robots
(``examples/``): the figure list, the paper's captions, the queries, and the checks of what the
text says each figure shows. An application: it sits above :mod:`cablewec.analyses` and
:mod:`cablewec.plots` and draws on both.

:func:`regenerate` writes, into one directory, a PNG per (sub)figure -- 3a-d, 4a-d, 6a-d, 8a-c --
beside the CSV data behind it, and ``index.md`` listing each figure with the paper's caption, the
query used (as the equivalent command), and the numbers behind the paper's statements about it,
saying where they agree and where they do not.

Queries (paper section 3): 3.1 -- WEC_x^f, WEC_y^f, WEC_z^t, every other component fixed at 0, at
P(-0.2, 0.2) and over the SEW; Fig. 4 on the crossed robot at P(-0.3, -0.3), 1 degree resolution,
and the direction-free indices over its SEW. 3.2 -- Eq. 9 (maximise f_x, torque fixed at 0,
0 <= f_z <= 5 N), at P(-0.2, 0.2) and over the SFW inside the box with vertices at A(-1, 1) and
B(1, 1). 3.3 -- WEC along -y (R = Rz(-90)), along +z and the torque about -y at P(0.2, 0.4, 0) and
over the SEW on horizontal slices.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cablewec._base.atomic import atomic_write_bytes, output_transaction, write_failed
from cablewec._base.errors import CablewecError
from cablewec.analyses.compare import compare, point_columns, workspace_map
from cablewec.analyses.indices import index_maps
from cablewec.analyses.sweep import wec_sweep
from cablewec.analyses.workspace import default_grid, workspace
from cablewec.evaluation.evaluate import wec
from cablewec.io.output import write_table
from cablewec.io.robot_file import load_robot
from cablewec.model.query import make_query
from cablewec.model.robot import Robot
from cablewec.model.wrench_matrix import structure_matrix
from cablewec.plots import save_figure
from cablewec.plots.figures import finish
from cablewec.plots.indices import plot_index_map
from cablewec.plots.labels import query_text, wec_label, wec_symbol
from cablewec.plots.maps import nice_levels, plot_comparison, plot_map
from cablewec.plots.point import force_scale, plot_point
from cablewec.plots.polar import plot_polar

CAPTIONS = {
    "3": ("Wrench Exertion Capability (WEC) comparison for the two redundant cable robots "
          "sketched in Figure 2 in terms of analysis at point P (a), WEC_x^f (b), WEC_y^f (c) "
          "and WEC_z^t (d)."),
    "4": ("Scale representation of the maximum force that can be exerted along any direction "
          "at a point P (a); minimum guaranteed force (b); isotropy evaluation (c) and Tension "
          "Factor (d)."),
    "6": ("WEC_x^f (a-d) for each of the different topologies of cable suspended robots "
          "presented in Figure 5. WEC_x^f are either computed at a single point P (plots on the "
          "left) or throughout the statically feasible workspace (SFW) (plots on the right)."),
    "8": ("WEC_{-y}^f (a) WEC_z^f (b) and WEC_{-y}^t (c) of the spatial cable robot presented in "
          "Figure 7. WEC are either computed at a single point P (plots on the left) or "
          "throughout the static equilibrium workspace (SEW) (plots on the right)."),
}


@dataclass(frozen=True)
class FigureSpec:
    """One (sub)figure of the paper: what it shows and how it is computed."""

    key: str
    panel: str
    robots: tuple[str, ...]
    command: str

    @property
    def caption(self) -> str:
        return CAPTIONS[self.key[0]]


S31 = ("planar_straight", "planar_crossed")
S32 = ("suspended_2", "suspended_3a", "suspended_3b", "suspended_4")
EQ9 = {"direction": "+x", "bound": {"f_o": (0.0, 5.0)}}
Q31 = {"3b": {"direction": "+x"}, "3c": {"direction": "+y"}, "3d": {"objective": "torque"}}
Q33 = {"8a": {"direction": "rz:-90"}, "8b": {"direction": "+z"},
       "8c": {"direction": "-y", "objective": "torque"}}
P31 = (-0.2, 0.2)
P4 = (-0.3, -0.3)
P32 = (-0.2, 0.2)
P33 = (0.2, 0.4, 0.0)

SUS_MAP = ("cablewec plot point examples/{r}.toml --pose -0.2,0.2 --bound f_o=0:5 -w sfw "
           "--count {{n}} -o fig{k}_point.png; cablewec plot map examples/{r}.toml -w sfw "
           "--bound f_o=0:5 -g x=-1:1:{{n}} -g z=-1:1:{{n}} -o fig{k}_map.png")
SPATIAL_CMD = ("cablewec plot point examples/spatial_8.toml --pose 0.2,0.4,0 {q} "
               "-o fig{k}_point.png; cablewec plot map examples/spatial_8.toml {q} -w sew "
               "--count {{ns}} --slices 3 --style panels -o fig{k}_map.png")
PLANAR_PAIR = "examples/planar_straight.toml examples/planar_crossed.toml"

#: Each figure's ``command``: shell commands (separated by ``; ``) that draw it, runnable as
#: written from the repository's root (``{n}``, ``{ns}``: the grid sizes of the run).
FIGURES = (
    FigureSpec("3a", "analysis at point P(-0.2, 0.2): WEC_x^f of both robots", S31,
               "cablewec plot point examples/planar_straight.toml --pose -0.2,0.2 "
               "--direction +x -w sew --count {n} -o fig3a_straight.png; "
               "cablewec plot point examples/planar_crossed.toml --pose -0.2,0.2 "
               "--direction +x -w sew --count {n} -o fig3a_crossed.png"),
    FigureSpec("3b", "WEC_x^f over the SEW", S31,
               f"cablewec compare {PLANAR_PAIR} --direction +x -w sew --count {{n}} "
               "-o fig3b.png"),
    FigureSpec("3c", "WEC_y^f over the SEW", S31,
               f"cablewec compare {PLANAR_PAIR} --direction +y -w sew --count {{n}} "
               "-o fig3c.png"),
    FigureSpec("3d", "WEC_z^t over the SEW", S31,
               f"cablewec compare {PLANAR_PAIR} --torque -w sew --count {{n}} -o fig3d.png"),
    FigureSpec("4a", "WEC_d^f along every direction (1 degree) at P(-0.3, -0.3), crossed robot",
               ("planar_crossed",),
               "cablewec plot polar examples/planar_crossed.toml --pose -0.3,-0.3 --step 1 "
               "-o fig4a.png"),
    FigureSpec("4b", "minimum guaranteed force over the SEW, crossed robot", ("planar_crossed",),
               "cablewec plot index examples/planar_crossed.toml -i min -w sew --count {n} "
               "-o fig4b.png"),
    FigureSpec("4c", "isotropy (min / max WEC over directions) over the SEW, crossed robot",
               ("planar_crossed",),
               "cablewec plot index examples/planar_crossed.toml -i isotropy -w sew "
               "--count {n} -o fig4c.png"),
    FigureSpec("4d", "Tension Factor over the SEW, crossed robot", ("planar_crossed",),
               "cablewec plot index examples/planar_crossed.toml -i tf -w sew --count {n} "
               "-o fig4d.png"),
    FigureSpec("6a", "2 cables (Fig. 5a): Eq. 9 at P(-0.2, 0.2) and over the SFW",
               ("suspended_2",), SUS_MAP.format(r="suspended_2", k="6a")),
    FigureSpec("6b", "3 cables, two at A (Fig. 5b): Eq. 9 at P and over the SFW",
               ("suspended_3a",), SUS_MAP.format(r="suspended_3a", k="6b")),
    FigureSpec("6c", "3 cables, two at B (Fig. 5c): Eq. 9 at P and over the SFW",
               ("suspended_3b",), SUS_MAP.format(r="suspended_3b", k="6c")),
    FigureSpec("6d", "4 cables (Fig. 5d): Eq. 9 at P and over the SFW", ("suspended_4",),
               SUS_MAP.format(r="suspended_4", k="6d")),
    FigureSpec("8a", "WEC_{-y}^f (R = Rz(-90)) at P(0.2, 0.4, 0) and over the SEW slices",
               ("spatial_8",), SPATIAL_CMD.format(q="-d rz:-90", k="8a")),
    FigureSpec("8b", "WEC_z^f at P(0.2, 0.4, 0) and over the SEW slices", ("spatial_8",),
               SPATIAL_CMD.format(q="-d +z", k="8b")),
    FigureSpec("8c", "WEC_{-y}^t at P(0.2, 0.4, 0) and over the SEW slices", ("spatial_8",),
               SPATIAL_CMD.format(q="-d -y --torque", k="8c")),
)
FIGURE_KEYS = tuple(f.key for f in FIGURES)


@dataclass(frozen=True)
class Check:
    """A statement of the paper about a figure, and what the regenerated data say."""

    claim: str
    found: str
    agrees: bool | None  # None: nothing to decide (numbers reported only)

    def to_dict(self) -> dict:
        return {"claim": self.claim, "found": self.found, "agrees": self.agrees}


@dataclass(frozen=True)
class FigureResult:
    """One regenerated (sub)figure."""

    key: str
    panel: str
    caption: str
    command: str
    png: str
    data: tuple[str, ...]
    numbers: dict
    checks: tuple[Check, ...] = ()
    seconds: float = 0.0

    def to_dict(self) -> dict:
        return {"key": self.key, "panel": self.panel, "caption": self.caption,
                "command": self.command, "png": self.png, "data": list(self.data),
                "numbers": self.numbers, "checks": [c.to_dict() for c in self.checks],
                "seconds": float(self.seconds)}


@dataclass(frozen=True)
class PaperRun:
    """The output of :func:`regenerate`."""

    out_dir: str
    index: str
    grid: int
    spatial_grid: int
    figures: tuple[FigureResult, ...]
    seconds: float
    notes: tuple[str, ...] = field(default=())

    @property
    def disagreements(self) -> list[tuple[str, Check]]:
        return [(f.key, c) for f in self.figures for c in f.checks if c.agrees is False]

    def to_dict(self) -> dict:
        return {"out_dir": self.out_dir, "index": self.index, "grid": self.grid,
                "spatial_grid": self.spatial_grid,
                "figures": [f.to_dict() for f in self.figures],
                "disagreements": [{"figure": k, **c.to_dict()} for k, c in self.disagreements],
                "notes": list(self.notes), "seconds": float(self.seconds)}


# -- helpers ------------------------------------------------------------------------------------
def examples_dir(path=None) -> Path:
    """The directory of the example robots: ``path``, else ``./examples``, else the repository's
    ``examples/`` next to the package source."""
    cands = [Path(path)] if path is not None else [
        Path("examples"), Path(__file__).resolve().parents[2] / "examples"]
    for c in cands:
        if (c / "planar_crossed.toml").is_file():
            return c
    where = ", ".join(str(c) for c in cands)
    raise CablewecError(f"cannot find the example robots (planar_crossed.toml ...) in {where}",
                        field="examples")


def _num(v) -> float | None:
    return None if v is None or not np.isfinite(v) else float(v)


def _stats(v: np.ndarray) -> dict:
    v = np.asarray(v, float)
    v = v[np.isfinite(v)]
    if not v.size:
        return {"min": None, "mean": None, "max": None}
    return {"min": float(v.min()), "mean": float(v.mean()), "max": float(v.max())}


def _g(v, unit="") -> str:
    return "none" if v is None else f"{v:.4g}{(' ' + unit) if unit else ''}"


class _Figures:
    """Creates figures and writes them with their data; collects results."""

    def __init__(self, out: Path, n: int, ns: int, solver: str, progress, total: int):
        self.out, self.n, self.ns, self.solver = out, n, ns, solver
        self.progress, self.total, self.done = progress, total, 0
        self.results: list[FigureResult] = []

    def tick(self):
        self.done += 1
        if self.progress is not None:
            self.progress(self.done, self.total)

    def save(self, spec: FigureSpec, fig, tables: dict[str, dict], numbers: dict,
             checks: list[Check], t0: float) -> None:
        import matplotlib.pyplot as plt

        png = self.out / f"fig{spec.key}.png"
        finish(fig)
        save_figure(fig, png, dpi=110)
        plt.close(fig)
        data = []
        for suffix, cols in tables.items():
            path = self.out / f"fig{spec.key}{suffix}.csv"
            write_table(path, cols)
            data.append(path.name)
        self.results.append(FigureResult(
            key=spec.key, panel=spec.panel, caption=spec.caption,
            command=spec.command.format(n=self.n, ns=self.ns), png=png.name, data=tuple(data),
            numbers=numbers, checks=tuple(checks), seconds=time.perf_counter() - t0))
        self.tick()


def _spec(key: str) -> FigureSpec:
    return next(f for f in FIGURES if f.key == key)


def _inside_frame_area(robot: Robot, ws) -> float:
    """Area of the workspace's member points whose platform (attachment box) lies inside the
    frame's anchor box."""
    a = np.asarray(robot.anchors, float)
    half = np.abs(np.asarray(robot.attachments, float)).max(axis=0)
    g = ws.grid
    X, Y = np.meshgrid(g.axes[0], g.axes[1], indexing="ij")
    ok = ((X - half[0] >= a[:, 0].min() - 1e-12) & (X + half[0] <= a[:, 0].max() + 1e-12)
          & (Y - half[1] >= a[:, 1].min() - 1e-12) & (Y + half[1] <= a[:, 1].max() + 1e-12))
    return float(np.sum(ws.mask & ok)) * ws.cell


# -- section 3.1 ---------------------------------------------------------------------------------
def _fig3(F: _Figures, robots: dict[str, Robot]) -> None:
    import matplotlib.pyplot as plt

    rs = [robots[k] for k in S31]
    t0 = time.perf_counter()
    # 3a: point figures, one force scale
    pose = np.array([*P31, 0.0])
    q = {k: make_query(robots[k], direction="+x") for k in S31}
    res = {k: wec(robots[k], pose, q[k], solver=F.solver) for k in S31}
    sews = {k: workspace(robots[k], default_grid(robots[k], count=F.n), solver=F.solver)
            for k in S31}
    scale = min(force_scale(robots[k], res[k], np.zeros(2)) for k in S31)
    fig, axs = plt.subplots(1, 2, figsize=(11, 5.4))
    for ax, k in zip(axs, S31, strict=True):
        plot_point(robots[k], pose, q[k], result=res[k], ax=ax, outlines=sews[k], scale=scale)
    cols = {}
    parts = [point_columns(robots[k], res[k], q[k]) for k in S31]
    cols["robot"] = np.concatenate([np.full(robots[k].m, i + 1) for i, k in enumerate(S31)])
    for c in parts[0]:
        cols[c] = np.concatenate([p[c] for p in parts])
    nums = {f"wec_x_at_P_{k}": res[k].value for k in S31}
    nums.update({f"tensions_{k}": res[k].tensions.tolist() for k in S31})
    nums.update({f"sew_area_{k}": sews[k].size for k in S31})
    inner = {k: _inside_frame_area(robots[k], sews[k]) for k in S31}
    nums.update({f"sew_area_platform_inside_frame_{k}": inner[k] for k in S31})
    F.save(_spec("3a"), fig, {"": cols}, nums,
           [Check("the crossed robot has the wider SEW",
                  f"SEW area (wrench closure, {F.n}x{F.n} grid over the frame): straight "
                  f"{sews['planar_straight'].size:.4g} m^2, crossed "
                  f"{sews['planar_crossed'].size:.4g} m^2 (the crossed SEW reaches the frame's "
                  f"sides; counting only poses with the platform inside the frame: "
                  f"{inner['planar_straight']:.4g} vs {inner['planar_crossed']:.4g} m^2)",
                  sews["planar_crossed"].size > sews["planar_straight"].size
                  and inner["planar_crossed"] >= inner["planar_straight"])], t0)
    # 3b-d: maps over the SEW, one colour scale per figure
    for key, qspec in Q31.items():
        t0 = time.perf_counter()
        comp = compare(rs, query=qspec, count=F.n, workspace_kind="sew", solver=F.solver)
        fig, axs = plt.subplots(1, 2, figsize=(11, 5.4))
        plot_comparison(comp, axes=list(axs))
        rows = comp.rows()
        st, cr = rows[0], rows[1]
        lo, hi = comp.value_range()
        top = 0.75 * hi
        high = [float(np.sum(m.values[m.workspace.mask] >= top)) * m.workspace.cell
                for m in comp.maps]
        nums = {"straight": st, "crossed": cr, "colour_range": [lo, hi],
                "area_wec_ge_75pct_of_max": {"straight": high[0], "crossed": high[1]}}
        negs = [int(np.sum(mm.values[mm.workspace.mask] < 0)) for mm in comp.maps]
        checks = [Check("the crossed robot has the wider SEW",
                        f"SEW {st['workspace_size']:.4g} vs {cr['workspace_size']:.4g} m^2 "
                        f"(WEC < 0 -- not even equilibrium within 5..100 N -- at {negs[0]} / "
                        f"{negs[1]} SEW points near its boundary)",
                        cr["workspace_size"] > st["workspace_size"])]
        if key in ("3b", "3c"):
            ratio = cr["wec_max"] / st["wec_max"]
            checks.append(Check(
                "the crossed robot exerts high forces in a wider subset of the SEW",
                f"area where the WEC >= 75% of the common maximum ({top:.4g} N): straight "
                f"{high[0]:.3g} m^2, crossed {high[1]:.3g} m^2", high[1] > high[0]))
            checks.append(Check(
                "no significant difference in the very maximum forces",
                f"max straight {st['wec_max']:.4g} N, crossed {cr['wec_max']:.4g} N (ratio "
                f"{ratio:.3f})", abs(ratio - 1) < 0.2))
        else:
            ratio = cr["wec_max"] / st["wec_max"]
            checks.append(Check(
                "the crossed robot's cables can exert much higher torques",
                f"max straight {st['wec_max']:.4g} N·m, crossed {cr['wec_max']:.4g} N·m (ratio "
                f"{ratio:.3g}); mean {st['wec_mean']:.4g} vs {cr['wec_mean']:.4g} N·m",
                ratio > 1.5))
        F.save(_spec(key), fig, {"": comp.columns()}, nums, checks, t0)


def _fig4(F: _Figures, robots: dict[str, Robot]) -> None:
    import matplotlib.pyplot as plt

    r = robots["planar_crossed"]
    t0 = time.perf_counter()
    sw = wec_sweep(r, np.array([*P4, 0.0]), make_query(r), step_deg=1.0, solver=F.solver)
    fig, ax = plt.subplots(figsize=(6.4, 6.0))
    plot_polar(sw, ax=ax)
    d = sw.to_dict()
    nums = {"sampled_min": d["sampled_min"], "sampled_max": d["sampled_max"],
            "exact_min": d["exact_min"], "directions": d["directions"]}
    checks = [Check("a polygon of 360 WEC_d^f computations, max and min marked",
                    f"max {_g(d['sampled_max']['value'], 'N')} at "
                    f"{d['sampled_max']['angle_deg']:g} deg, min "
                    f"{_g(d['sampled_min']['value'], 'N')} at {d['sampled_min']['angle_deg']:g} "
                    f"deg" + (f"; exact min over all directions "
                              f"{_g(d['exact_min']['value'], 'N')}" if d['exact_min'] else ""),
                    None)]
    F.save(_spec("4a"), fig, {"": sw.columns()}, nums, checks, t0)
    t0 = time.perf_counter()
    ws = workspace(r, default_grid(r, count=F.n), solver=F.solver)
    im = index_maps(r, ws, solver=F.solver)
    tf_ok = np.isfinite(im.tf) & np.isfinite(im.isotropy)
    iso, tf = im.isotropy[tf_ok], im.tf[tf_ok]
    corr = float(np.corrcoef(iso, tf)[0, 1]) if iso.size > 2 else None
    base = dict(im.workspace.grid.coordinates())
    base["in_workspace"] = ws.mask.ravel().copy()
    g = ws.grid

    def argmax_xy(v):
        if not np.isfinite(v).any():
            return None
        i, j = np.unravel_index(np.nanargmax(v), v.shape)
        return [float(g.axes[0][i]), float(g.axes[1][j])]

    summary = im.to_dict()
    for key, which, col, values in (("4b", "min", "min_wec", im.min_value),
                                    ("4c", "isotropy", "isotropy", im.isotropy),
                                    ("4d", "tf", "tension_factor", im.tf)):
        fig, ax = plt.subplots(figsize=(6.4, 6.0))
        plot_index_map(im, which, robot=r, ax=ax)
        cols = dict(base)
        cols[col] = values.ravel().copy()
        if key == "4c":
            cols["min_wec"] = im.min_value.ravel().copy()
            cols["max_wec"] = im.max_value.ravel().copy()
        st = _stats(values[ws.mask])
        ok = np.isfinite(values) & ws.mask
        nums = {"stats_over_sew": st, "defined_points": int(ok.sum()),
                "sew_points": int(ws.mask.sum()), "argmax": argmax_xy(values),
                "method": summary["method"]}
        checks = []
        undefined = int(ws.mask.sum() - ok.sum())
        if key == "4b":
            checks.append(Check(
                "a minimum force guaranteed in every direction at each SEW point",
                f"{_g(st['min'], 'N')} .. {_g(st['max'], 'N')} over the SEW (method "
                f"{summary['method']}); {undefined} SEW points where some direction is "
                f"infeasible with 5..100 N (no force guaranteed, left blank)", None))
        elif key == "4c":
            checks.append(Check(
                "isotropy = min / max exertable force at each point",
                f"{_g(st['min'])} .. {_g(st['max'])}, highest at {argmax_xy(values)}", None))
        else:
            cell = ws.cell
            half_iso = float(np.sum(im.isotropy >= 0.5 * np.nanmax(im.isotropy))) * cell
            half_tf = float(np.sum(im.tf >= 0.5 * np.nanmax(im.tf))) * cell
            checks.append(Check(
                "subplots (c) and (d) provide different indications in terms of isotropy",
                f"TF (d) {_g(st['min'])} .. {_g(st['max'])}, highest at {argmax_xy(values)}; "
                f"isotropy (c) {_g(_stats(iso)['min'])} .. {_g(_stats(iso)['max'])}, highest "
                f"at {argmax_xy(im.isotropy)}; area above half its own maximum: (c) "
                f"{half_iso:.3g} m^2, (d) {half_tf:.3g} m^2; Pearson correlation of (c) and (d) "
                f"over the {int(tf_ok.sum())} SEW points where both are defined: {_g(corr)}"
                + (" -- the two rank the SEW points alike and differ mainly in scale"
                   if corr is not None and corr >= 0.9 else ""),
                None if corr is None else bool(corr < 0.9)))
        F.save(_spec(key), fig, {"": cols}, nums, checks, t0)
        t0 = time.perf_counter()


# -- section 3.2 ---------------------------------------------------------------------------------
def _fig6(F: _Figures, robots: dict[str, Robot]) -> None:
    import matplotlib.pyplot as plt

    rs = [robots[k] for k in S32]
    t0 = time.perf_counter()
    comp = compare(rs, query=EQ9, grid=[f"x=-1:1:{F.n}", f"z=-1:1:{F.n}"],
                   workspace_kind="sfw", solver=F.solver)
    lo, hi = comp.value_range()
    levels = nice_levels(lo, hi)
    pose = np.array([*P32, 0.0])
    qs = [make_query(r, **EQ9) for r in rs]
    res = [wec(r, pose, q, solver=F.solver) for r, q in zip(rs, qs, strict=True)]
    we = np.array([0.0, -rs[0].mass * rs[0].gravity])
    scale = min(force_scale(r, x, we) for r, x in zip(rs, res, strict=True))
    masks = [m.workspace.mask for m in comp.maps]
    sizes = [m.workspace.size for m in comp.maps]
    rows = comp.rows()
    shared = time.perf_counter() - t0
    labels = ("6a", "6b", "6c", "6d")
    for i, key in enumerate(labels):
        t0 = time.perf_counter()
        r, q, x, m = rs[i], qs[i], res[i], comp.maps[i]
        fig, axs = plt.subplots(1, 2, figsize=(11.5, 5.4))
        plot_point(r, pose, q, result=x, ax=axs[0], outlines=m.workspace, scale=scale,
                   title=f"{r.name}: {wec_symbol(r, q)} (Eq. 9) at P(-0.2, 0.2)\n"
                         f"{query_text(q)}")
        axs[0].set_aspect("equal", adjustable="box")
        axs[0].set_xlim(-1.1, 1.1)
        axs[0].set_ylim(-1.1, 1.15)
        plot_map(m, ax=axs[1], levels=levels, vmin=lo, vmax=hi,
                 title=f"{r.name}: {wec_label(r, q)} over the SFW (Eq. 9)\n"
                       f"colour scale shared by Fig. 6a-d")
        axs[1].set_xlim(-1.05, 1.05)
        axs[1].set_ylim(-1.05, 1.05)
        row = rows[i]
        v = m.values[m.workspace.mask]
        positive = int(np.sum(v > 1e-6 * max(hi, 1.0)))
        nums = {"wec_at_P": x.value, "status_at_P": x.status.value, "tensions_at_P":
                None if x.tensions is None else x.tensions.tolist(), "map": row,
                "positive_points": positive, "colour_range": [lo, hi]}
        checks = []
        if key == "6a":
            where = np.argwhere(m.workspace.mask & (np.nan_to_num(m.values) > 1e-6 * hi))
            pts = [[float(m.grid.axes[0][a]), float(m.grid.axes[1][b])] for a, b in where]
            xs = sorted({float(m.grid.axes[0][a]) for a, _ in np.argwhere(m.workspace.mask)})
            why = ""
            if pts:
                S = structure_matrix(r, np.array([[*pts[0], 0.0]]))[0]
                if np.max(np.abs(S[2])) < 1e-9:
                    why = (" -- there both cables point at the centre of mass (torque row of S "
                           f"{np.max(np.abs(S[2])):.1e}), so the torque constraint is void")
            checks.append(Check(
                "the underactuated robot has a solution of Eq. 9 at just one point of its SFW",
                f"SFW = {row['workspace_points']} grid points at x = "
                f"{', '.join(f'{v:g}' for v in xs)}; the WEC is > 0 at {positive} of them "
                f"({pts}: {_g(_stats(v)['max'], 'N')}){why}; elsewhere it is "
                f"{_g(_stats(v[v <= 1e-6 * hi])['max'])} N at most", positive <= 2))
        if key == "6b":
            half = 0.5 * hi
            a_b = float(np.sum(comp.maps[1].values >= half)) * m.workspace.cell
            a_c = float(np.sum(comp.maps[2].values >= half)) * m.workspace.cell
            checks.append(Check(
                "the layout of (b) is preferable: WEC_x^f high in a wider region",
                f"area with WEC >= {half:.3g} N (half the common max): (b) {a_b:.3g} m^2, (c) "
                f"{a_c:.3g} m^2; mean over the SFW (b) {_g(rows[1]['wec_mean'], 'N')}, (c) "
                f"{_g(rows[2]['wec_mean'], 'N')}", a_b > a_c))
        if key == "6c":
            ov = int(np.sum(masks[1] & masks[2]))
            checks.append(Check(
                "the SFWs of (b) and (c) are basically symmetrical about the z axis and not "
                "overlapped",
                f"mirror images: {bool(np.array_equal(masks[1], masks[2][::-1]))}; overlap "
                f"{ov} of {int(masks[1].sum())} points "
                f"({ov / max(int(masks[1].sum()), 1):.0%})",
                ov / max(int(masks[1].sum()), 1) < 0.1))
        if key == "6d":
            means = [rw["wec_mean"] for rw in rows]
            maxes = [rw["wec_max"] for rw in rows]
            note = ""
            if maxes[3] < max(maxes[1], maxes[2]):
                note = (" -- its very maximum is slightly below a 3-cable robot's (plausibly "
                        "because the fourth cable must keep at least its minimum tension)")
            checks.append(Check(
                "the fourth cable extends the SFW and improves the WEC within it",
                f"SFW area 2 / 3a / 3b / 4 cables: {' / '.join(f'{x:.3g}' for x in sizes)} "
                f"m^2; mean WEC over the SFW {' / '.join(_g(x) for x in means)} N; max "
                f"{' / '.join(_g(x) for x in maxes)} N{note}",
                sizes[3] > max(sizes[1], sizes[2]) and means[3] > max(means[1], means[2])))
        F.save(_spec(key), fig, {"": m.columns(), "_point": point_columns(r, x, q)}, nums, checks,
               t0 - (shared if i == 0 else 0.0))


# -- section 3.3 ---------------------------------------------------------------------------------
def _fig8(F: _Figures, robots: dict[str, Robot]) -> None:
    import matplotlib.pyplot as plt

    r = robots["spatial_8"]
    t0 = time.perf_counter()
    ws = workspace(r, default_grid(r, count=F.ns, slices=3), solver=F.solver)
    shared = time.perf_counter() - t0
    pose = np.array([*P33, 0.0, 0.0, 0.0])
    for i, (key, qspec) in enumerate(Q33.items()):
        t0 = time.perf_counter()
        q = make_query(r, **qspec)
        x = wec(r, pose, q, solver=F.solver)
        wm = workspace_map(r, q, ws, solver=F.solver)
        name = wec_label(r, q)
        k = ws.mask.shape[2]
        fig = plt.figure(figsize=(5.2 + 4.0 * k, 5.2))
        gs = fig.add_gridspec(1, k + 1, width_ratios=[1.35] + [1.0] * k)
        a0 = fig.add_subplot(gs[0, 0], projection="3d")
        plot_point(r, pose, q, result=x, ax=a0)
        panels = [fig.add_subplot(gs[0, j + 1]) for j in range(k)]
        plot_map(wm, ax=panels, style="panels")
        for j, a in enumerate(panels):
            a.set_title(f"{name} over the SEW, z = {ws.grid.axes[2][j]:g}", fontsize=9)
        d = wm.to_dict()
        per_slice = [_stats(wm.values[:, :, k][ws.mask[:, :, k]])
                     for k in range(ws.mask.shape[2])]
        nums = {"wec_at_P": x.value, "tensions_at_P": None if x.tensions is None
                else x.tensions.tolist(), "map": d, "per_slice": per_slice,
                "slice_areas": ws.slice_sizes()}
        neg = int(np.sum(wm.values[ws.mask] < 0))
        checks = [Check(
            "the WEC at P and over representative horizontal slices of the SEW",
            f"at P {_g(x.value, x.unit)}; over the SEW {_g(d['wec']['min'])} .. "
            f"{_g(d['wec']['max'])} {x.unit}: {d['feasible']} of {d['workspace_points']} SEW "
            f"points feasible within 0.5..10 N, {neg} of them negative (the platform cannot "
            f"even be held against gravity with the other components at 0: outside the SFW); "
            f"SEW slice areas {', '.join(f'{a:.3g}' for a in ws.slice_sizes())} m^2", None)]
        F.save(_spec(key), fig, {"": wm.columns(), "_point": point_columns(r, x, q)}, nums,
               checks, t0 - (shared if i == 0 else 0.0))


# -- the run -------------------------------------------------------------------------------------
def regenerate(out_dir, *, examples=None, grid: int = 101, spatial_grid: int | None = None,
               solver: str = "auto", only: tuple[str, ...] | None = None,
               progress: Callable[[int, int], None] | None = None) -> PaperRun:
    """Regenerate the figures of the paper's section 3 into ``out_dir``.

    Parameters
    ----------
    out_dir : str or Path
        Existing directory (created if its parent exists). Files ``figKEY.png``,
        ``figKEY.csv`` (and ``figKEY_point.csv`` for 6 and 8) and ``index.md`` are written
        atomically; other files there are left alone.
    examples : str or Path, optional
        Directory of the example robots (default: ``./examples`` or the repository's).
    grid : int
        Points per axis of the planar grids (the frame box for 3.1, ``x, z in [-1, 1]`` for
        3.2).
    spatial_grid : int, optional
        Points per axis (x, y) of the spatial slices (3 slices, z = -0.5, 0, 0.5); default
        ``min(grid, 61)``.
    solver : {"auto", "engine", "highs"}
    only : tuple of str, optional
        Figure groups to regenerate, e.g. ``("3", "6")`` (default all: 3, 4, 6, 8).
    progress : callable(done, total), optional
        Called after each figure.

    Returns
    -------
    PaperRun
    """
    import matplotlib

    matplotlib.use("Agg")
    if int(grid) < 5:
        raise CablewecError(f"--grid must be at least 5 points per axis, got {grid}",
                            field="grid")
    out = Path(out_dir)
    created = not out.exists()
    if created:
        if not out.parent.is_dir():
            raise CablewecError(f"directory {str(out.parent)!r} does not exist",
                                source=str(out))
        try:
            out.mkdir()
        except OSError as e:
            raise write_failed(out, e) from None
    if not out.is_dir():
        raise CablewecError("is not a directory", source=str(out))
    try:
        # every figure, table and index.md, all or none: a run refused or failing half-way
        # replaces nothing, and leaves no directory it created
        with output_transaction():
            return _regenerate(out, examples, grid, spatial_grid, solver, only, progress)
    except BaseException:
        if created:
            with contextlib.suppress(OSError):
                out.rmdir()  # only if empty
        raise


def _regenerate(out: Path, examples, grid, spatial_grid, solver, only, progress) -> PaperRun:
    ex = examples_dir(examples)
    names = sorted(set(S31) | set(S32) | {"spatial_8"})
    robots = {k: load_robot(ex / f"{k}.toml") for k in names}
    groups = ("3", "4", "6", "8") if not only else tuple(only)
    bad = [g for g in groups if g not in ("3", "4", "6", "8")]
    if bad:
        raise CablewecError(f"unknown figure group {bad[0]!r} (groups: 3, 4, 6, 8)",
                            field="only")
    ns = int(spatial_grid) if spatial_grid is not None else min(int(grid), 61)
    total = sum(1 for f in FIGURES if f.key[0] in groups)
    t0 = time.perf_counter()
    F = _Figures(out, int(grid), ns, solver, progress, total)
    for g, fn in (("3", _fig3), ("4", _fig4), ("6", _fig6), ("8", _fig8)):
        if g in groups:
            fn(F, robots)
    order = {k: i for i, k in enumerate(FIGURE_KEYS)}
    figs = tuple(sorted(F.results, key=lambda f: order[f.key]))
    notes = (
        "SEW = wrench closure (rank S = n and a strictly positive self-stress S tau = 0, no "
        "tension bounds, no external wrench); SFW = equilibrium S tau + w_e = 0 with tensions "
        "within bounds. See docs/analyses.md.",
        "Workspace sizes are grid estimates (member points x cell); membership is exact.",
        "Maps are evaluated only inside the workspace; blank = outside, or no tensions within "
        "bounds meet the query there (status infeasible).",
    )
    run = PaperRun(out_dir=str(out), index=str(out / "index.md"), grid=int(grid),
                   spatial_grid=ns, figures=figs, seconds=time.perf_counter() - t0,
                   notes=notes)
    write_index(run, ex)
    return run


def write_index(run: PaperRun, examples: Path) -> Path:
    """Write ``index.md``: each figure, the paper's caption, the command, the checks."""
    lines = ["# Boschetti & Trevisani (Robotics 2018) section 3, regenerated by cablewec", "",
             f"Grid: {run.grid} points per axis (spatial slices: {run.spatial_grid} per axis, 3 "
             f"slices). Robots: `{examples}/*.toml`. Total {run.seconds:.1f} s.", ""]
    lines += [f"- {n}" for n in run.notes]
    dis = run.disagreements
    lines += ["", "## Where the regenerated figures disagree with the paper's text", ""]
    if dis:
        lines += [f"- Fig. {k}: *{c.claim}* -- {c.found}" for k, c in dis]
    else:
        lines.append("- none: every checked statement holds.")
    current = None
    for f in run.figures:
        if f.key[0] != current:
            current = f.key[0]
            lines += ["", f"## Figure {current}", "", f"> {f.caption}", ""]
        lines += [f"### Fig. {f.key}: {f.panel}", "", f"![Fig. {f.key}]({f.png})", "",
                  "Query / commands (run from the repository's root):", "",
                  *[f"    {c}" for c in f.command.split("; ")], "",
                  "Data: " + ", ".join(f"[{d}]({d})" for d in f.data), ""]
        for c in f.checks:
            mark = {True: "agrees", False: "**disagrees**", None: "reported"}[c.agrees]
            lines.append(f"- {c.claim}: {c.found} ({mark})")
        lines.append("")
    path = Path(run.index)
    atomic_write_bytes(path, ("\n".join(lines) + "\n").encode("utf-8"))
    return path

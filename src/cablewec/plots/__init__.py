"""Figures of paper section 3 (matplotlib; import with the Agg backend for headless use).

* :mod:`.robot_sketch` -- the frame, cables and platform drawn to scale (2-D planar, 3-D spatial);
* :mod:`.point` -- the point figure (Fig. 3a, 6 left, 8 left): tensions and the WEC as arrows;
* :mod:`.maps` -- WEC maps over a workspace as labelled isolines (Fig. 3b-d, 6 right, 8 right);
* :mod:`.polar` -- the WEC along every direction at a point (Fig. 4a);
* :mod:`.indices` -- minimum guaranteed force, isotropy and Tension Factor maps (Fig. 4b-d).

Every plotting function draws on the axes it is given (or on new ones) and returns them;
:func:`save_figure` writes a figure atomically, PNG / SVG / PDF by the file's suffix.
"""

from __future__ import annotations

from pathlib import Path

FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


def check_figure_path(path) -> Path:
    """Validate a figure path before long work: a known suffix and an existing directory
    (:func:`cablewec.io.output.check_outputs`)."""
    from cablewec.io.output import check_outputs

    (target,) = check_outputs([path], suffixes=FIGURE_SUFFIXES, what="figure")
    return target


def save_figure(fig, path, *, dpi: int = 120) -> Path:
    """Write ``fig`` to ``path`` (format by suffix) atomically; returns the path.

    The image goes to a temporary file beside the target and replaces it only when complete
    (:func:`cablewec.io.output.atomic_path`). PNG and SVG carry no timestamp (deterministic).
    """
    from cablewec._base.atomic import atomic_path

    target = check_figure_path(path)
    suffix = target.suffix.lower()
    meta = {"png": {"Software": None}, "svg": {"Date": None}, "pdf": {"CreationDate": None,
                                                                     "ModDate": None}}
    with atomic_path(target) as tmp:
        kwargs = {"metadata": meta[suffix[1:]]}
        if suffix == ".svg":
            import matplotlib

            with matplotlib.rc_context({"svg.hashsalt": "cablewec"}):
                fig.savefig(tmp, format="svg", **kwargs)
        else:
            fig.savefig(tmp, format=suffix[1:], dpi=dpi, **kwargs)
    return target

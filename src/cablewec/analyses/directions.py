"""Direction sets for WEC sweeps (paper Fig. 4: the WEC along every planar direction).

* planar: :func:`step_directions`, the angles ``0, step, 2 step, ... < 360`` degrees, measured
  from ``+p`` toward ``+q`` in the plane (the convention of :mod:`cablewec.model.direction`);
* spatial: :func:`sphere_directions`, N unit vectors spread evenly over the sphere by the
  Fibonacci (golden-angle) lattice, deterministic.
"""

from __future__ import annotations

import math

import numpy as np

from cablewec._base import tolerances as tol
from cablewec._base.errors import CablewecError

#: Largest number of directions of a sweep.
MAX_DIRECTIONS = 10**7


def step_directions(step_deg: float) -> np.ndarray:
    """Planar direction angles ``k * step``, ``k = 0 .. 360/step - 1``, degrees, shape ``(D,)``.

    Parameters
    ----------
    step_deg : float
        Angular step in degrees, ``0 < step <= 360``, dividing 360 (to within
        :data:`cablewec._base.tolerances.ANGLE_STEP_RTOL`).

    Examples
    --------
    >>> step_directions(90).tolist()
    [0.0, 90.0, 180.0, 270.0]
    """
    try:
        step = float(step_deg)
    except (TypeError, ValueError):
        raise CablewecError(f"the angle step must be a number, got {step_deg!r}",
                            field="step_deg") from None
    if not math.isfinite(step) or step <= 0 or step > 360:
        raise CablewecError(f"the angle step must be > 0 and <= 360 degrees, got {step_deg}",
                            field="step_deg")
    ratio = 360.0 / step
    count = round(ratio)
    if abs(ratio - count) > tol.ANGLE_STEP_RTOL * ratio:
        raise CablewecError(f"the angle step {step:g} does not divide 360 degrees (360/step = "
                            f"{ratio:.6g}); use e.g. {360 / max(count, 1):.6g}", field="step_deg")
    if count > MAX_DIRECTIONS:
        raise CablewecError(f"the angle step {step:g} gives {count:.3g} directions, more than "
                            f"{MAX_DIRECTIONS}", field="step_deg")
    return np.arange(count) * (360.0 / count)


def sphere_directions(count: int) -> np.ndarray:
    """``count`` unit vectors spread evenly over the sphere, shape ``(count, 3)``.

    Fibonacci lattice: ``z_k = 1 - (2k + 1)/N``, azimuth ``k * pi (3 - sqrt 5)`` (the golden
    angle), ``k = 0 .. N-1``. Deterministic; every direction is in the open upper or lower
    hemisphere band, none exactly on a pole.

    Examples
    --------
    >>> d = sphere_directions(100)
    >>> d.shape, bool(np.allclose(np.linalg.norm(d, axis=1), 1)), bool(abs(d.mean(0)).max() < 0.02)
    ((100, 3), True, True)
    """
    if isinstance(count, bool) or not isinstance(count, int | np.integer):
        raise CablewecError(f"the number of directions must be an integer, got {count!r}",
                            field="count")
    n = int(count)
    if n <= 0 or n > MAX_DIRECTIONS:
        raise CablewecError(f"the number of directions must be between 1 and {MAX_DIRECTIONS}, "
                            f"got {n}", field="count")
    k = np.arange(n, dtype=float)
    z = 1.0 - (2.0 * k + 1.0) / n
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    phi = k * (math.pi * (3.0 - math.sqrt(5.0)))
    out = np.column_stack([r * np.cos(phi), r * np.sin(phi), z])
    return out / np.linalg.norm(out, axis=1, keepdims=True)

"""Every numerical tolerance of cablewec, in one place.

The engine and the analyses import their thresholds from here; nothing else hard-codes a tolerance.
"""

from __future__ import annotations

#: Agreement required between any engine and the HiGHS reference: relative ...
AGREEMENT_RTOL = 1e-9
#: ... and absolute, for values near zero (in N or N·m).
AGREEMENT_ATOL = 1e-9
#: ... but never below this fraction of the pose's wrench scale (max_i |s_i| t_max,i + |w_e| +
#: |fixed values|): for tensions of 1e6 N, 1e-9 N is below the rounding of the LP's own data
#: (scripts/adversarial.py: values near 0 differed by 1e-9..2e-6 N, 1e-15..1e-12 of the scale).
AGREEMENT_SCALE_RTOL = 1e-12
#: Worst cases (the lost cable set, the direction or orientation of a requirement) keep the first
#: candidate, in their documented order, whose value is within this of the smallest: relative ...
WORST_TIE_RTOL = AGREEMENT_RTOL
#: ... and absolute (N or N·m). Values that equal within the agreement tolerance are the same
#: number to the solvers (the engine and HiGHS may order them differently by a few ulps), so the
#: set reported does not depend on who answered.
WORST_TIE_ATOL = AGREEMENT_ATOL
#: A status disagreement is a knife-edge when the query's constraints can be met to within this
#: fraction of each row's scale (scripts/adversarial.py classifies disagreements with it).
KNIFE_EDGE_RTOL = 1e-9

#: A cable shorter than this (relative to the robot's length scale) has its attachment point on
#: its anchor: its direction u_i is undefined and the pose is invalid. Not smaller: u_i is the
#: difference of points of the robot's size divided by the length, so its rounding error is about
#: 1e-16 * scale / length -- at 1e-9 of the scale the WEC was only good to 4e-7, at 1e-11 to 3e-2
#: (scripts/adversarial.py); at 1e-6 to 2e-10.
ZERO_CABLE_LENGTH_RTOL = 1e-6

#: Largest magnitude accepted for a number a person gives (coordinates in m, angles in degrees,
#: tensions and wrench components in N or N·m, mass in kg, gravity in m/s^2). Beyond it the
#: products the solvers form approach HiGHS's infinity (1e20) and overflow (1e308): a tension of
#: 1e308 N crashed the engine, 1e300 m anchors printed overflow warnings and a WEC of 0.
MAX_INPUT_MAGNITUDE = 1e12

#: Largest number of facet pairs of the available wrench set, C(m', n - 1) for m' cables with a
#: tension range, that the exact engine enumerates (its zonotope path, the exact extremes over
#: all directions): about 100 bytes each per thread. Past it (spatial robots from 46 cables,
#: C(46, 5) = 1.37e6) all-fixed queries go to the tiny-LP simplex alone (HiGHS for what it
#: cannot certify), and the exact extremes are refused with this reason: 200 cables would need
#: C(200, 5) = 2.5e9 facets, hundreds of GB (issue 9).
MAX_FACETS = 10**6

#: Largest number of lost cable sets, C(m, K), a cable-failure study (``--lose K``) evaluates:
#: each set is a whole evaluation of the job, so 1000 sets is 1000 times the intact robot's
#: time (C(45, 2) = 990; 200 cables would be C(200, 2) = 19900 evaluations).
MAX_LOST_SETS = 1000

#: Singular values of the structure matrix below this fraction of the largest one count as zero
#: when the rank of S is reported (rank S < n is a singular pose).
RANK_RTOL = 1e-10

#: Options handed to HiGHS for the reference solver: its tightest feasibility tolerances, so that
#: the reference value is a vertex value correct to far better than AGREEMENT_RTOL.
HIGHS_OPTIONS = {
    "primal_feasibility_tolerance": 1e-10,
    "dual_feasibility_tolerance": 1e-10,
    "presolve": True,
}

#: The reference hands HiGHS the tensions in a unit (a power of two, exact) that brings the largest
#: tension bound into [R / 2, R), R the first of these; when HiGHS gives up (numerical trouble,
#: no verdict) the next R is tried. HiGHS's feasibility tolerances above are absolute: on tensions
#: of 1e6 N, 1e-10 is below the rounding of the data (faces met to 1e-15 relative were reported
#: infeasible, or not solved), while on tensions scaled to 1 it lets near-zero answers drift by
#: 1e-10 of the largest tension (1e-4 N at 1e6 N: 78 disagreements in 1e5 adversarial cases).
#: At 2**13 the tolerance is 1.2e-14 .. 2.4e-14 of the largest tension: above the rounding of a
#: row of 16 cables (about 16 x 2**-53 = 1.8e-15), far below the 1e-9 agreement tolerance.
HIGHS_TENSION_RANGES = (2.0**13, 1.0)

#: An optimum HiGHS reports is accepted by the reference only if its tensions meet their bounds,
#: and the fixed and bounded components their values, to this fraction of the largest tension
#: (rows: of the row's reach); otherwise that solve counts as a failure (the next unit is tried,
#: then SOLVER_ERROR). HiGHS has returned "optimal" tensions 2.9e-9 of t_max below t_min.
REFERENCE_PRIMAL_RTOL = 1e-9

#: A tension vector is accepted as satisfying an equality/bound in checks of solver output when
#: the residual is below this, relative to the tension scale (max |tau_max|).
FEASIBILITY_RTOL = 1e-7

#: Direction-frame rule (direction.py): a spatial direction d with |d_z| above this (within about
#: 2.6 degrees of the vertical) takes world +x, not +z, as the reference axis for o1, o2.
DIRECTION_VERTICAL_COS = 0.999

#: Planar sweeps (analyses/directions.py): a step in degrees divides 360 when 360/step is within
#: this relative distance of an integer (so 0.1 is accepted although 360/0.1 is not exactly 3600).
ANGLE_STEP_RTOL = 1e-9

#: Static Equilibrium Workspace (analyses/workspace.py): a pose is in the SEW (wrench closure) when
#: S has full rank and the largest tension factor of a self-stress S z = 0, 0 <= z <= 1, exceeds
#: this (dimensionless; 0 on the SEW's boundary).
SEW_TF_MIN = 1e-9
#: SEW by the engine (m > n + 2, analyses/workspace.py): a pose is inside when the engine
#: certifies TF >= SEW_TF_INSIDE (tensions in [SEW_TF_INSIDE, 1] balance w_e = 0: at a bound this
#: far above the engine's 1e-9 band of borderline cases a pose outside the SEW is a clear
#: infeasibility, not a case for HiGHS) ...
SEW_TF_INSIDE = 1e-6
#: ... outside when a facet normal certifies TF <= SEW_TF_OUTSIDE; a pose in between (TF within
#: [1e-10, 1e-6], or a certificate that failed) goes to the HiGHS TF LP. So the engine agrees
#: with HiGHS whenever HiGHS's TF is within 0.9 SEW_TF_MIN of the exact one (its feasibility
#: tolerance is 1e-10 of the tensions).
SEW_TF_OUTSIDE = 1e-10
#: ... inside is certified when both all-fixed WEC values (tensions in [SEW_TF_INSIDE, 1],
#: w_e = 0) exceed this fraction of the pose's wrench scale sum_i |s_i|: ten times the engine's
#: agreement tolerance, so that the exact values are positive.
SEW_WEC_MARGIN_RTOL = 1e-8
#: Statically Feasible Workspace (analyses/workspace.py), engine route: a pose is in the SFW when
#: the all-fixed WEC along +d and along -d are both >= -SFW_ATOL_RTOL * (largest tension bound),
#: i.e. 0 lies in the interval of achievable values (0 on the SFW's boundary).
SFW_ATOL_RTOL = 1e-9

# -- tiny-LP simplex kernel (_kernels/tiny_lp.py). It works on a copy of Eq. 7 scaled by powers
# of two (tensions by max t_max, each row and the objective by its largest coefficient), so the
# values below are relative to O(1) data.

#: Smallest tableau entry accepted as a pivot in the ratio test.
TINY_LP_PIVOT_TOL = 1e-9
#: A reduced cost must exceed this (scaled objective) for its column to enter the basis.
TINY_LP_PRICE_TOL = 1e-14
#: Harris ratio-test tolerance: bound violation a pivot may leave behind before certification.
TINY_LP_HARRIS_TOL = 1e-14
#: Phase 1 stops as feasible when the sum of the artificial variables is below this.
TINY_LP_PHASE1_TOL = 1e-13
#: Certificate of an optimum: basic values recomputed by LU must meet their bounds to this,
#: relative to max(1, |bound|).
TINY_LP_PRIMAL_RTOL = 1e-13
#: Certificate of an optimum: the dual bound may exceed the value found by at most this, relative
#: to max(1, |scaled value|); it bounds how far the value can be from the true maximum.
TINY_LP_GAP_RTOL = 1e-12
#: Certificate of an optimum: largest accepted 1-norm condition number of the (scaled) basis.
TINY_LP_COND_MAX = 1e8
#: Certificate of infeasibility: the Farkas combination must stay away from zero by this,
#: relative to its scale -- infeasible even if every bound were relaxed by this fraction. Between
#: this and TINY_LP_PHASE1_TOL a case is borderline and handed to HiGHS.
TINY_LP_INFEAS_RTOL = 1e-7
#: Pivot limit per LP, per column of the tableau (a numerical failure if reached).
TINY_LP_MAX_PIVOTS_PER_COLUMN = 10
#: Consecutive degenerate pivots after which the simplex switches to Bland's rule.
TINY_LP_DEGENERATE_PIVOTS_BEFORE_BLAND = 20

#: Angles within this many units in the last place of a multiple of 90 degrees (pi/2 rad) take
#: the exact cosine and sine 0, +-1 (pose.cos_sin): radians(90) has the cosine 6.1e-17, which a
#: singular robot's LP read as a binding constraint (issue 9).
ANGLE_SNAP_ULPS = 4.0
#: A quaternion (``--quat``, a poses file's qw,qx,qy,qz) of norm at most this is refused as zero:
#: it has no direction to normalise (it is dimensionless; 1e-12 keeps every normalised component
#: good to about 1e-4 even for inputs rounded to 1e-16).
QUATERNION_MIN_NORM = 1e-12
#: An entry of the frame rows ``T.T @ W`` (Eq. 3) no larger than this multiple of its rounding
#: bound ``eps * sum_j |T_ji| |W_jk|`` is an exact zero of the geometry (a cable along d has no
#: component along o, not 1e-17): it is set to 0, in query.frame_rows and in the compiled frame
#: rows alike, so that a row that is zero for every tension stays an exact ``0 = v`` equation
#: (feasible iff its right-hand side is 0) instead of being scaled up into a binding constraint.
FRAME_ROW_NOISE_ULPS = 16.0

#: A rotation matrix or direction frame given by a user (direction.py, query.py) is accepted when
#: ``R.T @ R`` equals the identity to this (absolute), and refused otherwise.
ROTATION_ATOL = 1e-9

# -- exact fast engine (solvers/engine.py, _kernels/zonotope.py) and extremes (extremes.py).
# "wscale" below is the wrench scale of a pose: sum_i |s_i| max(|t_min_i|, |t_max_i|) + |w_e| +
# |fixed values|, in N (N·m), defined once by cablewec._kernels.facets.wrench_scale (callable
# from Python as wrench_scale_from_python).

#: A (n-1)-subset of columns of S whose normal has quality (sine of the angle between the two
#: columns, planar; last/first pivot of complete-pivoting elimination, spatial) below this is
#: treated as dependent and gives no facet. Dropping a facet never makes an answer wrong (every
#: answer is certified), it can only send a case to HiGHS.
ENGINE_NORMAL_RTOL = 1e-12
#: Certificate of an optimum: the facet's tensions must reproduce the wrench w0 + t_max e to
#: within this fraction of wscale (2-norm of the residual).
ENGINE_CERT_RTOL = 1e-12
#: Feasibility band: when the lowest upper end and the highest lower end of the feasible interval
#: of t are closer than this fraction of wscale (divided by the cosines |c.e| of the two facets),
#: or the line runs parallel to a facet within it, the case is borderline and handed to HiGHS.
ENGINE_MARGIN_RTOL = 1e-9
#: A supporting facet at a grazing angle to the direction (|c.e| below this, |c| = 1) makes the
#: value ill-conditioned: the case is handed to HiGHS.
ENGINE_GRAZING_COS = 1e-6
#: Tensions recovered from a facet may leave their bounds by this fraction of max t_max (then they
#: are clipped and the certificate's residual check decides).
ENGINE_TENSION_RTOL = 1e-10
#: Extremes over all directions (extremes.py): the origin counts as on the boundary of the
#: section when a facet plane passes within this fraction of wscale of it (the minimum is then 0;
#: farther outside, the origin is outside and the status is infeasible).
EXTREMES_BOUNDARY_RTOL = 1e-12
#: The minimum over all directions needs every facet normal accurate: a pose with a column subset
#: of quality between ENGINE_NORMAL_RTOL and this is ill-conditioned and gets solver_error.
EXTREMES_NORMAL_RTOL = 1e-6
#: Z counts as flat (rank S < n: the reduced path in the range of S answers) when its largest
#: width across a facet is below this fraction of wscale.
EXTREMES_FLAT_RTOL = 1e-9
#: Reduced path: singular values of S between RANK_RTOL and this fraction of the largest make the
#: rank ambiguous (solver_error).
EXTREMES_RANK_RTOL = 1e-7

# -- tiny-LP certificate, degenerate inputs (issue 5, adversarial cases).

#: A constrained row whose largest coefficient is below this fraction of the largest coefficient
#: of the LP (objective and constraint rows) is numerically a ``0 = b`` equation: the tiny LP
#: does not certify it (HiGHS answers).
TINY_LP_ROW_RTOL = 1e-6
#: Knife-edge guard: at an optimum, a basic variable (scaled) within this of a bound of its box
#: (relative to max(1, |bound|)) but not at it is a vertex decided by rounding: HiGHS answers.
TINY_LP_KNIFE_RTOL = 1e-9
#: ... and above this: exact degeneracy (a basic variable at its bound to the last bits, common
#: in ordinary underactuated cases) is certified as before.
TINY_LP_KNIFE_FLOOR = 1e-15

# -- input files (issue 22).

#: Largest input file cablewec reads (robot and task TOML, poses CSV, CASPR XML), in bytes. The
#: biggest real one is the CASPR model of a many-cable robot, a few hundred kB; a poses CSV of
#: 10^6 spatial poses is about 60 MB. Past it the file is refused before more is read (never more
#: than this plus one byte): /dev/zero, a FIFO or a huge sparse file once read until the kernel
#: killed the process.
MAX_INPUT_BYTES = 64 * 2**20

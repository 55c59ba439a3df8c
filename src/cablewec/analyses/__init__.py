"""Analyses of paper section 3 built on the batched WEC (:func:`cablewec.evaluate`).

* :mod:`.grid` -- regular grids of poses (``AXIS=START:STOP:COUNT``);
* :mod:`.directions` -- planar angle steps and evenly spread spatial directions;
* :mod:`.wec_map` -- the WEC over a grid of poses (paper Fig. 3, 6, 8);
* :mod:`.sweep` -- the WEC over all directions at one pose (paper Fig. 4a, polar plots);
* :mod:`.workspace` -- Static Equilibrium and Statically Feasible Workspaces (SEW, SFW);
* :mod:`.indices` -- minimum guaranteed force, maximum over directions, isotropy (Fig. 4b-c);
* :mod:`.tension_factor` -- the Tension Factor of Pham et al. 2009 (Fig. 4d);
* :mod:`.compare` -- several robots under one query, on one scale (Fig. 3, 6);
* :mod:`.paper` -- the list of the paper's figures, their captions and queries, regenerated.
"""

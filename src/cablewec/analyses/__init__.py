"""Analyses of paper section 3 built on the batched WEC (:func:`cablewec.evaluate`).

Among them:

* :mod:`.grid` -- regular grids of poses (``AXIS=START:STOP:COUNT``);
* :mod:`.directions` -- planar angle steps and evenly spread spatial directions;
* :mod:`.wec_map` -- the WEC over a grid of poses (paper Fig. 3, 5, 7);
* :mod:`.sweep` -- the WEC over all directions at one pose (paper Fig. 4, polar plots);

plus the workspaces, direction-free indices and comparisons in their own modules.
"""

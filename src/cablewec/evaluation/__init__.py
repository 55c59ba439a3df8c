"""Evaluation: the WEC of a query at many poses (solvers behind one call), its results,
the runners that spread the work, checkpoints."""

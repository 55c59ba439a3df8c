"""Solvers of the WEC LP (Eq. 7): the HiGHS reference and the exact fast engine."""

"""The base of the pipeline: errors, numbers, tolerances, status codes, argument checks,
atomic writes. Imports nothing else of cablewec."""

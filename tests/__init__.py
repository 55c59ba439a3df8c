"""The test suite, a package so that its shared support modules (``tests.cases``,
``tests.oracles``, ``tests.fuzzing``, ``tests.adversarial_cases``, ``tests.adversarial_check``) have
one importable name for the tests, ``scripts/`` and ``benchmarks/`` alike (pytest puts the
repository root on ``sys.path`` for a test package; the scripts do it in ``scripts/_paths.py``)."""

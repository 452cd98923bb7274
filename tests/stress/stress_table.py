"""Rows of the stress suite's table (filled by test_stress.py, printed by conftest.py)."""

RESULTS: list[dict] = []

"""Hypothesis profiles of the test suite.

``reproducible`` (the default, also in CI): examples are derived from each
test's name, so a run passes or fails the same way on every machine, and a CI
failure can be replayed. ``explore`` draws fresh random examples on each run,
for hunting new bugs: ``HYPOTHESIS_PROFILE=explore pytest -m slow tests/test_hostile_*.py``.
A bug found that way is pinned with an ``@example`` before it is fixed.
"""

import os

from hypothesis import settings

settings.register_profile("reproducible", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "reproducible"))

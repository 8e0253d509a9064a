"""Session-wide test setup: an isolated data dir so tests never touch the user's files."""

from __future__ import annotations

import os
import tempfile

_DATA_DIR = tempfile.mkdtemp(prefix="quizgen-test-data-")
os.environ.setdefault("QUIZGEN_DATA_DIR", _DATA_DIR)
# a limited worker that runs out of time prints where it was (shown with a failing test)
os.environ.setdefault("QUIZGEN_WORKER_TRACEBACK", "1")

# CI runs property tests with a fixed derivation of examples, so a red run is reproducible
# and never depends on luck; locally the random search keeps looking for new failures.
from hypothesis import settings as _hyp_settings  # noqa: E402

_hyp_settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI", "").lower() == "true":
    _hyp_settings.load_profile("ci")

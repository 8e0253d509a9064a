"""Session-wide test setup: an isolated data dir so tests never touch the user's files."""

from __future__ import annotations

import os
import tempfile

_DATA_DIR = tempfile.mkdtemp(prefix="quizgen-test-data-")
os.environ.setdefault("QUIZGEN_DATA_DIR", _DATA_DIR)

"""QTI 3.0 import: the QTI 2.x reader (it reads ``qti-`` names too), registered as qti30."""

from __future__ import annotations

from quizgen.importers.qti21 import Qti2Importer
from quizgen.importers.registry import register

IMPORTER = register(Qti2Importer("qti30", "IMS QTI 3.0 item or package (zip/folder)"))

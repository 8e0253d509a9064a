"""QTI 2.1 round trip: export → import gives back everything the format holds (300 items)."""

from __future__ import annotations

import io
import itertools

from hypothesis import HealthCheck, given, settings
from tests.fixtures.export_items import as_scored
from tests.property.qti_strategies import KINDS, item_batch
from tests.qti_support import VALIDATE_PY, assert_zip_valid, semantic

from quizgen.exporters.base import ExportOptions
from quizgen.exporters.registry import get_exporter
from quizgen.importers.registry import get_importer

FORMAT = "qti21"
_counter = itertools.count()


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.data_too_large])
@given(item_batch(tuple(KINDS), size=10))
def test_roundtrip(items: list) -> None:
    buf = io.BytesIO()
    get_exporter(FORMAT).export(items, buf, ExportOptions())
    data = buf.getvalue()
    if next(_counter) % 10 == 0 and VALIDATE_PY.is_file():  # schema check on a sample
        assert_zip_valid(data)
    result = get_importer(FORMAT).read(data, filename="roundtrip.zip")
    assert not result.errors, result.problems
    assert [i.id for i in result.items] == [i.id for i in items]
    for original, back in zip(items, result.items, strict=True):
        assert semantic(back, FORMAT) == semantic(as_scored(original, bounds=True), FORMAT)

"""Contract every registered exporter keeps (quizgen's own formats and the QTI family).

* every item is either written or named in a warning — never silently dropped;
* an item type outside ``capabilities.types`` is skipped *with* a warning;
* output is deterministic (same items → same bytes);
* ``strict=True`` raises ``ExportError`` exactly when the lenient run warns.
"""

from __future__ import annotations

import pytest
from tests.fixtures.export_items import ALL_ITEMS, export_bytes

from quizgen.errors import ExportError
from quizgen.exporters.base import ALL_TYPES, ExportReport
from quizgen.exporters.registry import exporter_names, get_exporter

FORMATS = exporter_names()


def test_registry_has_the_issue_formats() -> None:
    mine = {"moodle-xml", "gift", "aiken", "blackboard", "json"}
    assert mine <= set(FORMATS)


@pytest.mark.parametrize("fmt", FORMATS)
def test_capabilities_are_well_formed(fmt: str) -> None:
    exp = get_exporter(fmt)
    caps = exp.capabilities
    assert caps.types and caps.types <= ALL_TYPES
    assert caps.math in ("tex", "mathml", "image", "none")
    assert exp.extension.startswith(".") and exp.media_type
    assert set(caps.as_dict()) >= {"types", "partial_credit", "feedback", "math", "figures"}


@pytest.mark.parametrize("fmt", FORMATS)
def test_no_silent_drops(fmt: str) -> None:
    _, empty_report = export_bytes(fmt, [])
    empty, _ = export_bytes(fmt, [])
    assert isinstance(empty_report, ExportReport) and empty_report.items_written == 0
    caps = get_exporter(fmt).capabilities
    for item in ALL_ITEMS:
        data, report = export_bytes(fmt, [item])
        assert isinstance(report, ExportReport)
        assert report.items_written + report.items_skipped == 1, item.id
        named = {w.item_id for w in report.warnings}
        if report.items_skipped:
            assert item.id in named, f"{fmt}: {item.id} skipped without a warning"
        else:
            assert data != empty, f"{fmt}: {item.id} counted as written but output unchanged"
        if item.type not in caps.types:
            assert report.items_skipped == 1 and item.id in named, (fmt, item.id)
        for w in report.warnings:
            assert w.item_id == item.id and w.feature and w.message


@pytest.mark.parametrize("fmt", FORMATS)
def test_whole_fixture_set_counts_add_up(fmt: str) -> None:
    _, report = export_bytes(fmt, ALL_ITEMS)
    assert isinstance(report, ExportReport)
    assert report.items_written + report.items_skipped == len(ALL_ITEMS)


@pytest.mark.parametrize("fmt", FORMATS)
def test_deterministic(fmt: str) -> None:
    first, _ = export_bytes(fmt, ALL_ITEMS)
    second, _ = export_bytes(fmt, list(ALL_ITEMS))
    assert first == second


@pytest.mark.parametrize("fmt", FORMATS)
def test_strict_raises_exactly_on_warnings(fmt: str) -> None:
    for batch in ([i] for i in ALL_ITEMS):
        _, report = export_bytes(fmt, batch)
        assert isinstance(report, ExportReport)
        if report.warnings:
            with pytest.raises(ExportError):
                export_bytes(fmt, batch, strict=True)
        else:
            _, strict_report = export_bytes(fmt, batch, strict=True)
            assert isinstance(strict_report, ExportReport) and not strict_report.warnings

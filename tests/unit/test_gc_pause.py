"""Imports and exports pause the garbage collector; overlapping pauses and errors restore it
exactly; exports leave no garbage that only the collector could free."""

from __future__ import annotations

import gc
import io
import threading
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from tests.fixtures.export_items import ALL_ITEMS

from quizgen.domain import Item
from quizgen.exporters.base import ExportOptions
from quizgen.exporters.registry import exporter_names, get_exporter
from quizgen.gc_pause import gc_paused
from quizgen.generators.registry import generate_variants


@pytest.fixture(autouse=True)
def _collector_on() -> object:
    was = gc.isenabled()
    gc.enable()
    yield None
    if not was:
        gc.disable()


def test_pause_nests_and_survives_errors() -> None:
    with gc_paused():
        assert not gc.isenabled()
        with gc_paused():
            assert not gc.isenabled()
        assert not gc.isenabled()  # the outer pause still holds
    assert gc.isenabled()
    with pytest.raises(RuntimeError), gc_paused():
        raise RuntimeError("boom")
    assert gc.isenabled()


def test_a_collector_switched_off_stays_off() -> None:
    gc.disable()
    with gc_paused():
        pass
    assert not gc.isenabled()


def test_overlapping_pauses_in_threads() -> None:
    inside, release = threading.Barrier(3), threading.Event()

    def work() -> None:
        with gc_paused():
            inside.wait()
            release.wait()

    threads = [threading.Thread(target=work) for _ in range(2)]
    for t in threads:
        t.start()
    inside.wait()
    assert not gc.isenabled()
    release.set()
    for t in threads:
        t.join()
    assert gc.isenabled()


def test_decorator_form() -> None:
    @gc_paused()
    def read() -> bool:
        return gc.isenabled()

    assert read() is False and read() is False
    assert gc.isenabled()


def _cyclic_garbage_of(run: Callable[[], object]) -> list[str]:
    """Types of the objects only the cyclic collector could free after ``run()``."""
    gc.collect()
    was = gc.get_debug()
    gc.disable()
    gc.set_debug(gc.DEBUG_SAVEALL)
    try:
        run()
        gc.collect()
        found = sorted({type(o).__qualname__ for o in gc.garbage})
    finally:
        gc.set_debug(was)
        gc.garbage.clear()
        gc.enable()
    return found


@pytest.mark.parametrize("fmt", exporter_names())
def test_exports_leave_no_cyclic_garbage(fmt: str) -> None:
    """Exports pause the collector, so whatever they leave in reference cycles would pile up
    until the export ends: they must leave none (recursive nested functions did, one cycle
    per rendered text)."""
    items = [*ALL_ITEMS, *generate_variants("atwood.acceleration", 3, 5, "numeric")]
    exporter = get_exporter(fmt)
    exporter.export(items, io.BytesIO(), ExportOptions())  # first use: lazy imports, caches
    assert _cyclic_garbage_of(lambda: exporter.export(items, io.BytesIO(), ExportOptions())) == []


def test_exports_pause_the_collector() -> None:
    seen: list[bool] = []

    def items() -> Iterator[Item]:
        seen.append(gc.isenabled())
        yield from ALL_ITEMS[:2]

    get_exporter("moodle-xml").export(items(), io.BytesIO(), ExportOptions())
    assert seen == [False] and gc.isenabled()


@pytest.mark.parametrize("fmt", ["aiken", "gift", "json"])
def test_imports_leave_no_cyclic_garbage(fmt: str) -> None:
    """Imports pause the collector too: reading a file leaves nothing in reference cycles."""
    from quizgen.importers.registry import get_importer

    out = io.BytesIO()
    get_exporter(fmt).export([*ALL_ITEMS, *generate_variants("atwood.acceleration", 3, 5,
                                                             "numeric")], out, ExportOptions())
    importer = get_importer(fmt)
    importer.read(out.getvalue(), filename=f"x.{fmt}")
    assert _cyclic_garbage_of(lambda: importer.read(out.getvalue(), filename=f"x.{fmt}")) == []


def test_aiken_import_pauses_the_collector(monkeypatch: pytest.MonkeyPatch) -> None:
    from quizgen.importers import aiken

    seen: list[bool] = []
    convert = aiken.plain_to_markdown

    def spy(text: str) -> str:
        seen.append(gc.isenabled())
        return convert(text)

    monkeypatch.setattr(aiken, "plain_to_markdown", spy)
    aiken.AikenImporter().read(b"Q?\nA. x\nB. y\nANSWER: A\n", filename="q.txt")
    assert seen and not any(seen) and gc.isenabled()


def test_import_command_pauses_the_collector_until_its_items_are_freed(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """``quizgen import … --into`` holds one pause from the read to the store: the items
    read are stored with the collector off, and it is back on once the command returns."""
    import weakref

    from typer.testing import CliRunner

    from quizgen.bank import service
    from quizgen.cli import app

    source = tmp_path / "q.txt"
    source.write_text("Q?\nA. x\nB. y\nANSWER: A\n")
    seen: list[tuple[bool, int]] = []
    alive: list[weakref.ref[Item]] = []

    def store(bank: str, items: list[Item]) -> str:
        seen.append((gc.isenabled(), len(items)))
        alive.extend(weakref.ref(i) for i in items)
        return "stored"

    monkeypatch.setattr(service, "import_into", store)
    res = CliRunner().invoke(app, ["import", "aiken", str(source), "--into", "bank"])
    assert res.exit_code == 0, res.output
    assert seen == [(False, 1)]
    assert gc.isenabled()
    assert alive and all(r() is None for r in alive)  # freed when the command returned

"""Benchmark of scanning: answer sheets per second per core, PDF rasterisation included.

Run::

    python benchmarks/scan.py              # 40 sheets at 150 and at 300 dpi
    python benchmarks/scan.py --sheets 100 --json

The input is what a sheet-feed scanner writes: one multi-page PDF per resolution, each page a
JPEG of a filled, slightly rotated and noisy sheet (made by the tests' scan simulator, four
different copies). Timed per page: rasterising it with pypdfium2 at the scan's dpi, then
locating, identifying and reading it (``quizgen.scan.page.read_page``); and the whole batch
(``scan_batch``: the same plus responses, review list, crops and cache on disk). OpenCV runs on
one thread, so CPU seconds are one core's; "per core" figures are sheets / CPU second of this
process. Target (issue 14): ≥ 10 sheets/s per core at 150 dpi.
"""

from __future__ import annotations

import argparse
import io
import json
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))


def _scans_pdf(path: Path, dpi: int, n: int, manifest: Any) -> None:
    import numpy as np
    from PIL import Image
    from tests.scan_sim import degrade, fill_page

    from quizgen.sheets.layout import layout_copy

    rng = np.random.default_rng(dpi)
    layouts = [layout_copy(manifest.paper_id, manifest.title, c) for c in manifest.copies]
    images = []
    for k in range(n):
        sheet = fill_page(layouts[k % len(layouts)], 1, dpi, rng)
        img, _ = degrade(sheet.image, rng)
        buf = io.BytesIO()
        Image.fromarray(img).save(buf, "JPEG", quality=75)
        images.append(Image.open(io.BytesIO(buf.getvalue())))
    images[0].save(path, "PDF", save_all=True, append_images=images[1:], resolution=dpi)


def _run(dpi: int, n: int, root: Path, manifest: Any) -> dict[str, Any]:
    from quizgen.scan.batch import scan_batch
    from quizgen.scan.page import copy_layouts, read_page
    from quizgen.scan.sources import pages

    pdf = root / f"scans-{dpi}.pdf"
    _scans_pdf(pdf, dpi, n, manifest)
    layout_of = copy_layouts(manifest.paper_id, manifest.title,
                             {c.copy_id: c for c in manifest.copies})
    raster_cpu = read_cpu = 0.0
    wall = time.perf_counter()
    cpu = time.process_time()
    ok = 0
    it = iter(pages(pdf, dpi=dpi))
    while True:
        t = time.process_time()
        page = next(it, None)
        raster_cpu += time.process_time() - t
        if page is None:
            break
        t = time.process_time()
        assert page.image is not None
        ok += read_page(page.source, page.image, manifest.paper_id, layout_of).status == "ok"
        read_cpu += time.process_time() - t
    cpu = time.process_time() - cpu
    wall = time.perf_counter() - wall
    t_cpu, t_wall = time.process_time(), time.perf_counter()
    scan_batch([pdf], root / "manifest.json", root / f"results-{dpi}", dpi=dpi)
    batch_cpu, batch_wall = time.process_time() - t_cpu, time.perf_counter() - t_wall
    return {
        "dpi": dpi, "sheets": n, "read_ok": ok,
        "sheets_per_s_per_core": round(n / cpu, 1),
        "rasterise_ms_per_sheet": round(1000 * raster_cpu / n, 1),
        "read_ms_per_sheet": round(1000 * read_cpu / n, 1),
        "sheets_per_s_wall": round(n / wall, 1),
        "batch_sheets_per_s_per_core": round(n / batch_cpu, 1),
        "batch_sheets_per_s_wall": round(n / batch_wall, 1),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sheets", type=int, default=40)
    ap.add_argument("--dpi", type=int, nargs="*", default=[150, 300])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    import cv2

    cv2.setNumThreads(1)
    from tests.sheet_fixtures import sample_manifest

    manifest = sample_manifest(4)
    with tempfile.TemporaryDirectory(prefix="quizgen-scan-bench-") as tmp:
        root = Path(tmp)
        (root / "manifest.json").write_text(manifest.model_dump_json())
        rows = [_run(d, args.sheets, root, manifest) for d in args.dpi]
    if args.json:
        json.dump({"scan": rows}, sys.stdout, indent=2)
        sys.stdout.write("\n")
        return
    print(f"{'dpi':>4} {'sheets':>6} {'per core/s':>10} {'raster ms':>9} {'read ms':>8} "
          f"{'wall/s':>7} {'batch/core/s':>12} {'batch wall/s':>12}")
    for r in rows:
        print(f"{r['dpi']:>4} {r['sheets']:>6} {r['sheets_per_s_per_core']:>10} "
              f"{r['rasterise_ms_per_sheet']:>9} {r['read_ms_per_sheet']:>8} "
              f"{r['sheets_per_s_wall']:>7} {r['batch_sheets_per_s_per_core']:>12} "
              f"{r['batch_sheets_per_s_wall']:>12}")
    print("target: >= 10 sheets/s per core at 150 dpi (rasterisation included)")


if __name__ == "__main__":
    main()

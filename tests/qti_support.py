"""Schema validation for QTI tests through ``shared/schemas/validate.py`` (loaded in-process).

The script is loaded once per session so each schema compiles once (QTI 3.0 takes seconds).
``check_files`` returns ``{name: (status, errors)}`` with status ``ok | invalid | skip``,
exactly what ``python validate.py FILE_OR_ZIP`` prints.
"""

from __future__ import annotations

import importlib.util
import io
import sys
import zipfile
from functools import lru_cache
from types import ModuleType
from typing import Any

from tests.support import SHARED, require

VALIDATE_PY = SHARED / "schemas" / "validate.py"


@lru_cache(maxsize=1)
def _module() -> tuple[ModuleType, Any]:
    spec = importlib.util.spec_from_file_location("quizgen_shared_validate", VALIDATE_PY)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod, mod.Validators()


def need_validator() -> None:
    require(VALIDATE_PY.is_file(), f"schema validator not found at {VALIDATE_PY}")


def check_bytes(name: str, data: bytes) -> tuple[str, list[Any]]:
    mod, validators = _module()
    res = mod.check_bytes(name, data, validators, 20)
    return res.status, res.errors


def check_zip(data: bytes) -> dict[str, tuple[str, list[Any]]]:
    """Every ``.xml``/``.qti`` member of a zip, as validate.py checks a zip argument."""
    out: dict[str, tuple[str, list[Any]]] = {}
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        for info in zf.infolist():
            if info.is_dir() or not info.filename.lower().endswith((".xml", ".qti")):
                continue
            out[info.filename] = check_bytes(info.filename, zf.read(info))
    return out


def assert_zip_valid(data: bytes, *, may_skip: tuple[str, ...] = ()) -> dict[str, str]:
    """All XML members OK; only members whose basename is in ``may_skip`` may be SKIP."""
    results = check_zip(data)
    assert results, "no XML members in the package"
    bad = {}
    for name, (status, errors) in results.items():
        base = name.rsplit("/", 1)[-1]
        if status == "ok" or (status == "skip" and base in may_skip):
            continue
        bad[name] = (status, errors[:5])
    assert not bad, f"schema check failed: {bad}"
    return {n: s for n, (s, _) in results.items()}

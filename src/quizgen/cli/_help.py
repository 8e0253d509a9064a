"""Help-screen rendering: flags are shown without a value type.

Typer's rich help prints every option's type, so an on/off flag such as ``--json`` reads
``--json <bool>`` as if it took a value (``--json true``), which it does not.
"""

from __future__ import annotations

from typing import Any

from typer.core import TyperOption

_original = TyperOption.display_type_rich


def _display_type_rich(self: TyperOption, ctx: Any) -> str | None:
    if self.is_flag or self.count:
        return None
    return _original(self, ctx)


def install() -> None:
    """Apply the rendering rule (idempotent)."""
    TyperOption.display_type_rich = _display_type_rich  # type: ignore[method-assign]

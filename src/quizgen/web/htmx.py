"""What an htmx request says about itself (htmx sends ``HX-Target`` as ``tag#id``)."""

from __future__ import annotations

from starlette.requests import Request


def targets(request: Request, element_id: str) -> bool:
    """Whether ``request`` is htmx's, swapping into the element with ``element_id``."""
    if request.headers.get("hx-request") != "true":
        return False
    target = request.headers.get("hx-target", "")
    return target == element_id or target.endswith("#" + element_id)

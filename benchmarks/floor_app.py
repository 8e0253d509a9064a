"""The machine's floor for ``benchmarks/api.py``: an ASGI app that answers every request with
the same bytes (as many as a search page, from ``FLOOR_BYTES``), served by the same uvicorn
and loaded by the same ``wrk`` as the real routes. Whatever latency it shows is the machine's
and the load generator's, not quizgen's."""

from __future__ import annotations

import os
from typing import Any

BODY = b'{"floor":"' + b"x" * max(0, int(os.environ.get("FLOOR_BYTES", "12000")) - 13) + b'"}'
HEADERS = [(b"content-type", b"application/json"), (b"content-length", str(len(BODY)).encode())]


async def app(scope: dict[str, Any], receive: Any, send: Any) -> None:
    if scope["type"] != "http":
        return
    await send({"type": "http.response.start", "status": 200, "headers": HEADERS})
    await send({"type": "http.response.body", "body": BODY})

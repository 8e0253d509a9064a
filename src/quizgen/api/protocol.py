"""uvicorn's HTTP protocols with a deadline for a request's headers.

uvicorn times out idle keep-alive connections, but not a client that opens a connection and
sends its request line and headers a byte at a time (or nothing at all): each byte resets
nothing and the connection is held for ever. Here the headers of every request must be
complete within ``QUIZGEN_HEADER_TIMEOUT_SECONDS`` of the connection opening (or of the
previous response), or the connection is answered 408 and closed. Slow bodies are cut off
by :class:`quizgen.api.guard.RequestGuardMiddleware`.

``quizgen serve`` passes these classes to uvicorn (``http=``).
"""

from __future__ import annotations

import asyncio
from typing import Any

from uvicorn.protocols.http.h11_impl import H11Protocol

_RESPONSE = (b"HTTP/1.1 408 Request Timeout\r\ncontent-type: text/plain\r\n"
             b"connection: close\r\ncontent-length: 27\r\n\r\nrequest headers too slow.\r\n")


def _header_timeout() -> float:
    from quizgen.settings import get_settings

    return get_settings().header_timeout_seconds


class _HeaderDeadline:
    """Mixed into a uvicorn protocol: arm at connection/response end, disarm at headers."""

    transport: asyncio.Transport
    loop: asyncio.AbstractEventLoop
    _header_timer: asyncio.TimerHandle | None = None

    def _arm(self) -> None:
        self._disarm()
        self._header_timer = self.loop.call_later(_header_timeout(), self._headers_too_slow)

    def _disarm(self) -> None:
        if self._header_timer is not None:
            self._header_timer.cancel()
            self._header_timer = None

    def _headers_too_slow(self) -> None:
        self._header_timer = None
        if not self.transport.is_closing():
            self.transport.write(_RESPONSE)
            self.transport.close()


class TimedH11Protocol(_HeaderDeadline, H11Protocol):
    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        super().connection_made(transport)
        self._arm()

    def connection_lost(self, exc: Exception | None) -> None:
        self._disarm()
        super().connection_lost(exc)

    def handle_events(self) -> None:
        cycle = self.cycle
        super().handle_events()
        if self.cycle is not cycle:  # a request's headers arrived: it has a cycle now
            self._disarm()

    def on_response_complete(self) -> None:
        super().on_response_complete()
        if not self.transport.is_closing() and (self.cycle is None
                                                 or self.cycle.response_complete):
            self._arm()


def _httptools_class() -> Any:
    try:
        from uvicorn.protocols.http.httptools_impl import HttpToolsProtocol
    except ImportError:  # httptools is optional
        return None

    class TimedHttpToolsProtocol(_HeaderDeadline, HttpToolsProtocol):
        def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
            super().connection_made(transport)
            self._arm()

        def connection_lost(self, exc: Exception | None) -> None:
            self._disarm()
            super().connection_lost(exc)

        def on_headers_complete(self) -> None:
            self._disarm()
            super().on_headers_complete()

        def on_response_complete(self) -> None:
            pipelined = bool(self.pipeline)
            super().on_response_complete()
            if not pipelined and not self.transport.is_closing():
                self._arm()

    return TimedHttpToolsProtocol


TimedHttpToolsProtocol = _httptools_class()
HTTP_PROTOCOL = (f"{__name__}:TimedHttpToolsProtocol" if TimedHttpToolsProtocol is not None
                 else f"{__name__}:TimedH11Protocol")

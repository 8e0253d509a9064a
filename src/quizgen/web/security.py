"""What every page gets from the edge: a Content-Security-Policy with a fresh nonce, and CSRF
checks on every form.

CSRF is starlette-csrf's double-submit cookie: a signed random token in a cookie, and the
same token sent with each unsafe request. The library reads the token from a header only
(htmx can send one); pages must also work without JavaScript, so :class:`FormCSRFMiddleware`
also accepts the token as the ``csrftoken`` field of a urlencoded or multipart form, and
mints the token *before* the page is rendered, so the first page a browser sees already
carries a token that matches the cookie set with it.
"""

from __future__ import annotations

import functools
import http.cookies
import re
import secrets
from urllib.parse import parse_qs

from starlette.datastructures import MutableHeaders
from starlette.requests import Request
from starlette.responses import HTMLResponse, Response
from starlette.types import ASGIApp, Message, Receive, Scope, Send
from starlette_csrf.middleware import CSRFMiddleware

NONCE_KEY = "quizgen.csp_nonce"
CSRF_KEY = "quizgen.csrf_token"
CSRF_FIELD = "csrftoken"
CSRF_COOKIE = "quizgen_csrf"
CSRF_HEADER = "x-csrftoken"

#: Paths that are the API's, not pages: no page policy, no CSRF (the API takes no cookies).
API_PATHS = re.compile(r"^/(v1(/|$)|docs(/|$)|openapi\.json$|healthz$)")


def is_page(path: str) -> bool:
    return API_PATHS.match(path) is None


def policy(nonce: str) -> str:
    """No inline script or style, no plug-ins, no framing; scripts only with this nonce."""
    return "; ".join((
        "default-src 'none'",
        f"script-src 'nonce-{nonce}'",
        "style-src 'self'",
        "img-src 'self' data:",
        "font-src 'self'",
        "connect-src 'self'",
        "form-action 'self'",
        "frame-ancestors 'none'",
        "base-uri 'none'",
        "object-src 'none'",
    ))


class PageSecurityMiddleware:
    """Adds a nonce to the scope and the page headers to every response outside the API."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or not is_page(scope["path"]):
            await self.app(scope, receive, send)
            return
        nonce = secrets.token_urlsafe(18)
        scope[NONCE_KEY] = nonce
        static = scope["path"].startswith("/static/")

        async def send_with_headers(message: Message) -> None:
            if message["type"] == "http.response.start":
                headers = MutableHeaders(scope=message)
                headers["Content-Security-Policy"] = policy(nonce)
                headers["X-Content-Type-Options"] = "nosniff"
                headers["Referrer-Policy"] = "same-origin"
                headers["X-Frame-Options"] = "DENY"
                if not static:  # pages hold per-user data and tokens; static files do not
                    headers.setdefault("Cache-Control", "no-store")
            await send(message)

        await self.app(scope, receive, send_with_headers)


FORM_TYPES = ("application/x-www-form-urlencoded", "multipart/form-data")


class FormCSRFMiddleware(CSRFMiddleware):
    """starlette-csrf, with the token also taken from a form field (see the module doc)."""

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or not is_page(scope["path"]):
            await self.app(scope, receive, send)
            return
        request = Request(scope)
        cookie = request.cookies.get(self.cookie_name)
        valid = cookie is not None and self._decodes(cookie)
        scope[CSRF_KEY] = cookie if valid else self._generate_csrf_token()
        if request.method not in self.safe_methods:
            submitted = request.headers.get(self.header_name)
            if submitted is None:
                receive, submitted = await self._form_token(request, receive)
            if not (valid and submitted and cookie
                    and self._csrf_tokens_match(cookie, submitted)):
                await self._refuse(scope, receive, send)
                return
        await self.app(scope, receive, functools.partial(self._send, send=send, scope=scope,
                                                          fresh=not valid))

    def _decodes(self, token: str) -> bool:
        try:
            self.serializer.loads(token)
        except Exception:  # itsdangerous: BadSignature and friends
            return False
        return True

    async def _form_token(self, request: Request, receive: Receive
                          ) -> tuple[Receive, str | None]:
        """Read the body once, find the form's token, and replay the body downstream."""
        ctype = request.headers.get("content-type", "").split(";")[0].strip().lower()
        if ctype not in FORM_TYPES:
            return receive, None
        chunks: list[bytes] = []
        while True:
            message = await receive()
            if message["type"] == "http.disconnect":
                return receive, None
            chunks.append(message.get("body", b""))
            if not message.get("more_body", False):
                break
        body = b"".join(chunks)
        token = None
        if ctype == FORM_TYPES[0]:
            values = parse_qs(body.decode("latin-1"), max_num_fields=1000).get(CSRF_FIELD)
            token = values[0] if values else None
        else:
            token = await _multipart_field(request, body, CSRF_FIELD)
        sent = False

        async def replay() -> Message:
            nonlocal sent
            if not sent:
                sent = True
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()

        return replay, token

    async def _refuse(self, scope: Scope, receive: Receive, send: Send) -> None:
        response: Response = HTMLResponse(
            "<!doctype html><title>Form refused</title><h1>Form refused</h1>"
            "<p>This form was sent without a valid security token (CSRF). Reload the page "
            "and send it again.</p>", status_code=403)
        await response(scope, receive, send)

    async def _send(self, message: Message, send: Send, scope: Scope, fresh: bool) -> None:
        if fresh and message["type"] == "http.response.start":
            headers = MutableHeaders(scope=message)
            cookie: http.cookies.BaseCookie[str] = http.cookies.SimpleCookie()
            cookie[self.cookie_name] = scope[CSRF_KEY]
            cookie[self.cookie_name]["path"] = self.cookie_path
            cookie[self.cookie_name]["secure"] = self.cookie_secure
            cookie[self.cookie_name]["httponly"] = self.cookie_httponly
            cookie[self.cookie_name]["samesite"] = self.cookie_samesite
            headers.append("set-cookie", cookie.output(header="").strip())
        await send(message)


async def _multipart_field(request: Request, body: bytes, name: str) -> str | None:
    """One text field of a multipart body (python-multipart via Starlette's parser)."""
    sent = False

    async def once() -> Message:
        nonlocal sent
        if sent:
            return {"type": "http.disconnect"}
        sent = True
        return {"type": "http.request", "body": body, "more_body": False}

    probe = Request(request.scope, once)
    try:
        form = await probe.form(max_files=1000, max_fields=1000)
    except Exception:  # a malformed body: no token
        return None
    try:
        value = form.get(name)
        return value if isinstance(value, str) else None
    finally:
        await form.close()


def csrf_token(scope: Scope) -> str:
    token = scope.get(CSRF_KEY)
    return token if isinstance(token, str) else ""


def csp_nonce(scope: Scope) -> str:
    nonce = scope.get(NONCE_KEY)
    return nonce if isinstance(nonce, str) else ""

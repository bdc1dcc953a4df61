"""The live page's HTTP server: the standard library's, bound to
127.0.0.1 only, serving four fixed paths (the page, its script, its style,
the state as JSON) and nothing else. Requests are bounded: GET and HEAD
only, no body read, a socket timeout, a cap on connections served at once, and
a Host header that must name the loopback address (a page of another site
cannot read the state through DNS rebinding)."""
from __future__ import annotations

import http.server
import json
import socket
import threading
from importlib import resources
from typing import Dict, Tuple

from .state import ViewState

MAX_CONCURRENT = 16      # connections served at once; more are closed
REQUEST_TIMEOUT_S = 10.0  # a client that stalls longer is dropped
STATIC = {
    "/": ("index.html", "text/html; charset=utf-8"),
    "/view.js": ("view.js", "text/javascript; charset=utf-8"),
    "/view.css": ("view.css", "text/css; charset=utf-8"),
}
# Only the page's own files, nothing inline, nothing from elsewhere.
CSP = ("default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self'; "
       "connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'")


def _static_files() -> Dict[str, Tuple[bytes, str]]:
    root = resources.files(__package__) / "static"
    return {path: (root.joinpath(name).read_bytes(), ctype)
            for path, (name, ctype) in STATIC.items()}


def make_server(state: ViewState, port: int,
                sock: "socket.socket | None" = None) -> http.server.ThreadingHTTPServer:
    """A server on 127.0.0.1:port (not started); serve_forever() runs it.
    With `sock`, a listening socket already bound to 127.0.0.1 (by a
    parent, e.g. in another network namespace), it serves on that one."""
    if sock is not None:
        port = sock.getsockname()[1]
    files = _static_files()
    slots = threading.BoundedSemaphore(MAX_CONCURRENT)
    hosts = {f"127.0.0.1:{port}", f"localhost:{port}"}

    class Handler(http.server.BaseHTTPRequestHandler):
        timeout = REQUEST_TIMEOUT_S
        server_version = "reconf.view"
        sys_version = ""

        def log_message(self, format, *args):  # noqa: A002 (the base's name)
            pass  # a page polled twice a second would fill the terminal

        def _send(self, code: int, body: bytes, ctype: str, head: bool = False) -> None:
            self.send_response(code)
            self.send_header("Content-Type", ctype)
            self.send_header("Content-Length", str(len(body)))
            self.send_header("Cache-Control", "no-store")
            self.send_header("Content-Security-Policy", CSP)
            self.send_header("X-Content-Type-Options", "nosniff")
            self.send_header("Referrer-Policy", "no-referrer")
            self.send_header("X-Frame-Options", "DENY")
            self.end_headers()
            if not head:
                self.wfile.write(body)

        def _answer(self, head: bool) -> None:
            if self.headers.get("Host", "") not in hosts:
                self._send(421, b"wrong Host\n", "text/plain; charset=utf-8", head)
                return
            path = self.path.split("?", 1)[0]
            if path == "/state.json":
                try:
                    body = json.dumps(state.snapshot(), allow_nan=False).encode()
                except ValueError as err:  # a value JSON cannot carry: say so
                    self._send(500, f"{err}\n".encode(), "text/plain; charset=utf-8", head)
                    return
                self._send(200, body, "application/json", head)
            elif path in files:
                self._send(200, files[path][0], files[path][1], head)
            else:
                self._send(404, b"not found\n", "text/plain; charset=utf-8", head)

        def do_GET(self):  # noqa: N802 (http.server's name)
            self._answer(False)

        def do_HEAD(self):  # noqa: N802
            self._answer(True)

    class Server(http.server.ThreadingHTTPServer):
        daemon_threads = True
        allow_reuse_address = True

        # At most MAX_CONCURRENT connections have a thread; one more is
        # closed at once, so idle or slow clients cannot pile threads up.
        def process_request(self, request, client_address):
            if not slots.acquire(blocking=False):
                self.shutdown_request(request)
                return
            try:
                super().process_request(request, client_address)
            except Exception:
                slots.release()
                raise

        def process_request_thread(self, request, client_address):
            try:
                super().process_request_thread(request, client_address)
            finally:
                slots.release()

    if sock is None:
        return Server(("127.0.0.1", port), Handler)
    server = Server(("127.0.0.1", port), Handler, bind_and_activate=False)
    server.socket.close()
    server.socket = sock
    return server

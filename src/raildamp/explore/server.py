"""Serving the explore app on the loopback interface only.

:func:`serve` binds ``127.0.0.1`` (port 0: a free port chosen by the system), prints the
URL actually bound (a test reads it from stdout), opens the browser unless told not to, and
serves until Ctrl-C (SIGINT) or :meth:`Server.shutdown`.
"""

from __future__ import annotations

import sys
import threading

__all__ = ["HOST", "Server", "make_server", "serve"]

#: The only interface explore listens on.
HOST = "127.0.0.1"


class Server:
    """A threaded WSGI server of one app on :data:`HOST`.

    Parameters
    ----------
    wsgi_app : callable
        The WSGI application (``dash_app.server``).
    port : int
        The port (0: any free port).
    """

    def __init__(self, wsgi_app, *, port: int):
        from werkzeug.serving import make_server as _make

        from ..errors import ConfigError

        if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
            raise ConfigError(f"--port must be a whole number in [0, 65535], got {port!r}")
        import socket

        # bound here, so that a busy port is one clear error (werkzeug would exit)
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        try:
            sock.bind((HOST, port))
            sock.listen(128)
            self._port = int(sock.getsockname()[1])
            self._server = _make(HOST, self._port, wsgi_app, threaded=True, fd=sock.fileno())
        except OSError as exc:
            raise ConfigError(f"cannot listen on {HOST}:{port}: {exc.strerror or exc}") from None
        finally:
            sock.close()  # werkzeug serves on its own duplicate of the socket

    @property
    def port(self) -> int:
        """The port actually bound."""
        return self._port

    @property
    def url(self) -> str:
        """``http://127.0.0.1:PORT/``."""
        return f"http://{HOST}:{self.port}/"

    def serve_forever(self) -> None:
        """Serve requests until :meth:`shutdown` (or an interrupt in this thread)."""
        self._server.serve_forever()

    def shutdown(self) -> None:
        """Stop :meth:`serve_forever` (from another thread) and close the socket."""
        self._server.shutdown()

    def close(self) -> None:
        """Close the listening socket."""
        self._server.server_close()


def make_server(wsgi_app, *, port: int = 0) -> Server:
    """A :class:`Server` of ``wsgi_app`` on 127.0.0.1.

    Parameters
    ----------
    wsgi_app : callable
        The WSGI application.
    port : int
        The port (0: any free port).

    Returns
    -------
    Server
        Bound, not yet serving.
    """
    return Server(wsgi_app, port=port)


def serve(server: Server, *, open_browser: bool = True, stream=None) -> None:
    """Print the URL, open it in the browser (unless ``open_browser`` is False) and serve
    until Ctrl-C; the socket is closed on the way out.

    Parameters
    ----------
    server : Server
        A bound server.
    open_browser : bool
        Open the URL with :mod:`webbrowser` (in a thread: a slow browser never delays the
        server).
    stream : file, optional
        Where the URL line goes (default stdout, flushed at once).
    """
    stream = sys.stdout if stream is None else stream
    print(f"raildamp explore: serving on {server.url} (Ctrl-C stops)", file=stream, flush=True)
    if open_browser:
        import webbrowser

        threading.Thread(target=webbrowser.open, args=(server.url,), daemon=True).start()
    try:
        server.serve_forever()
    finally:
        server.close()

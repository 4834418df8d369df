"""meshcat, imported on first use, and a meshcat server bound to the loopback interface.

meshcat 0.3.2's own server (``meshcat.servers.zmqserver``) binds its ZeroMQ
socket to ``127.0.0.1`` but its web (HTTP + WebSocket) port to every
interface (tornado's ``listen(port)``), which would publish the viewer to the
network. :mod:`flexlink.viewer._server` runs the same bridge with the web port
bound to ``127.0.0.1`` only; :func:`start_server` starts it as a subprocess.
"""

from __future__ import annotations

import atexit
import os
import queue
import subprocess
import sys
import threading
import warnings

INSTALL_HINT = 'the flexlink viewer needs meshcat: pip install "flexlink[viewer]" (meshcat==0.3.2)'
HOST = "127.0.0.1"


class ViewerError(RuntimeError):
    """The viewer could not do what was asked (no meshcat, no server, a closed connection)."""


def meshcat():
    """The ``meshcat`` module, or a :class:`ViewerError` saying how to install it."""
    try:
        with warnings.catch_warnings():
            # meshcat 0.3.2 imports zmq.eventloop.ioloop, deprecated by pyzmq: not ours to fix
            warnings.filterwarnings("ignore", "zmq.eventloop.ioloop", DeprecationWarning)
            import meshcat as mc
            import meshcat.animation  # noqa: F401
            import meshcat.geometry  # noqa: F401
            import meshcat.visualizer  # noqa: F401
    except ImportError as err:  # meshcat or one of its own dependencies
        raise ViewerError(f"{INSTALL_HINT} ({err})") from err
    return mc


def start_server(timeout: float = 20.0):
    """Start the loopback meshcat server; ``(process, zmq_url, web_url)``.

    The process is killed at interpreter exit. Raises :class:`ViewerError`
    with the server's own output when it does not come up within ``timeout`` s.
    """
    meshcat()
    args = [sys.executable, "-u", "-m", "flexlink.viewer._server"]
    env = dict(os.environ)
    env["FLEXLINK_VIEWER_PARENT"] = str(os.getpid())  # the server exits when we are gone
    here = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    env["PYTHONPATH"] = here + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    try:
        proc = subprocess.Popen(
            args,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            env=env,
            start_new_session=True,
        )
    except OSError as err:
        raise ViewerError(f"the meshcat server could not be started: {err}") from err
    lines: queue.Queue = queue.Queue()

    def read():
        for raw in proc.stdout:
            lines.put(raw.decode("utf-8", "replace").strip())
        lines.put(None)

    threading.Thread(target=read, daemon=True).start()
    found = {}
    while "web_url" not in found:
        try:
            line = lines.get(timeout=timeout)
        except queue.Empty:
            proc.kill()
            raise ViewerError(f"the meshcat server did not start within {timeout:g} s") from None
        if line is None:
            err = proc.stderr.read().decode("utf-8", "replace")
            proc.wait()
            raise ViewerError(
                f"the meshcat server exited with code {proc.returncode}: {err.strip()[-2000:]}"
            )
        key, _, value = line.partition("=")
        if key in ("zmq_url", "web_url"):
            found[key] = value
    # drain stderr so the server never blocks on a full pipe
    threading.Thread(target=lambda: proc.stderr.read(), daemon=True).start()

    def cleanup():
        if proc.poll() is None:
            proc.kill()
            proc.wait()

    atexit.register(cleanup)
    return proc, found["zmq_url"], found["web_url"]

"""``python -m flexlink.viewer._server``: meshcat's ZeroMQ/WebSocket bridge on 127.0.0.1 only.

The same bridge as ``python -m meshcat.servers.zmqserver`` (meshcat 0.3.2),
with its web port bound to the loopback interface (meshcat's binds to all).
Prints ``zmq_url=...`` and ``web_url=...`` as meshcat's does.
"""

from __future__ import annotations

import functools
import sys


def main(argv=None) -> None:
    from meshcat.servers import zmqserver

    host = "127.0.0.1"

    class LoopbackBridge(zmqserver.ZMQWebSocketBridge):
        def make_app(self):
            app = super().make_app()
            # tornado's Application.listen(port, address=""): "" is every interface
            app.listen = functools.partial(app.listen, address=host)
            return app

    bridge = LoopbackBridge(host=host)
    print(f"zmq_url={bridge.zmq_url}")
    print(f"web_url={bridge.web_url}")
    sys.stdout.flush()
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass


if __name__ == "__main__":
    main()

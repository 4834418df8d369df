"""The ``flexlink`` command line: ``flexlink <command> ...`` (also ``python -m flexlink``).

Each command is a function ``(args) -> int`` registered with :func:`command`
together with a function that adds its arguments; adding one takes a few
lines::

    def _modes_args(p):
        p.add_argument("file")

    @command("modes", "natural frequencies of a beam", _modes_args)
    def _modes(args):
        ...
        return 0
"""

from __future__ import annotations

import argparse
import sys

#: name -> (help, add_arguments, run)
COMMANDS: dict = {}


def _load_result(path):
    """A Response file, or a robot result file (``RobotResult.save``)."""
    from .transient import storage
    from .transient.response import Response

    with storage.Reader(path) as f:
        kind = f.meta.get("kind")
    if kind == "flexlink.RobotResult/1":
        from .engine.simulate import RobotResult

        return RobotResult.load(path)
    return Response.load(path)


def command(name: str, help: str, add_arguments):
    """Register ``run(args) -> int`` as subcommand ``name``."""

    def register(run):
        COMMANDS[name] = (help, add_arguments, run)
        return run

    return register


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="flexlink",
        description="flexlink: flexible links for rigid multibody engines",
    )
    sub = p.add_subparsers(dest="command", metavar="command", required=True)
    for name, (help_, add_arguments, run) in COMMANDS.items():
        sp = sub.add_parser(name, help=help_, description=help_)
        add_arguments(sp)
        sp.set_defaults(run=run)
    return p


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except KeyboardInterrupt:
        return 130
    except (ValueError, OSError, RuntimeError) as err:  # a clear message, not a traceback
        print(f"flexlink {args.command}: {err}", file=sys.stderr)
        return 1


# ---------------------------------------------------------------- view
def _positive(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {text}")
    return value


def _view_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help="a file written by Response.save or RobotResult.save (.npz)")
    p.add_argument("--html", metavar="OUT.html", help="write a standalone HTML file instead")
    p.add_argument("--scale", type=float, default=1.0, help="deformation scale factor (1)")
    p.add_argument("--speed", type=_positive, default=1.0, help="real-time factor (1)")
    p.add_argument("--fps", type=_positive, default=30.0, help="frames per second shown (30)")
    p.add_argument(
        "--color-by",
        choices=("none", "deflection", "stress"),
        default="none",
        help="colour the beam by a field (none)",
    )
    p.add_argument("--radius", type=_positive, help="drawn section radius, m (default from A)")
    p.add_argument("--loop", action="store_true", help="play again and again (live)")
    p.add_argument("--open", action="store_true", help="open the URL in the default browser")


@command("view", "draw a saved response in a browser (meshcat) or as an HTML file", _view_args)
def _view(args) -> int:
    from .viewer import ViewerError, export_html
    from .viewer.viewer import Viewer

    resp = _load_result(args.file)
    opts = dict(scale=args.scale, color_by=args.color_by, section=args.radius)
    try:
        if args.html:
            path = export_html(resp, args.html, speed=args.speed, fps=args.fps, **opts)
            print(f"wrote {path}")
            return 0
        viewer = Viewer(open=args.open)
        try:
            viewer.show(resp, speed=args.speed, fps=args.fps, **opts)
            print("playing; Ctrl-C to stop")
            viewer.play(loop=args.loop)
            print(f"serving {viewer.url} until Ctrl-C")
            import time

            while True:
                time.sleep(3600)
        except KeyboardInterrupt:
            return 0
        finally:
            viewer.close()
    except ViewerError as err:
        print(f"flexlink view: {err}", file=sys.stderr)
        return 2

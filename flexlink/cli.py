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

from . import _checks
from .io.atomic import WriteError

#: name -> (help, add_arguments, run)
COMMANDS: dict = {}


class _BadInputError(ValueError):
    """Bad input found before any work (exit 2): an incomplete result file, an unwritable output."""


def _load_result(path):
    """A Response file, or a robot result file (``RobotResult.save``); ValueError if damaged."""
    from .io import npz as storage
    from .transient.response import Response

    with storage.Reader(path) as f:
        kind = f.meta.get("kind")
    try:
        if kind == "flexlink.RobotResult/1":
            from .engine.result import RobotResult

            return RobotResult.load(path)
        return Response.load(path)
    except (KeyError, IndexError, TypeError, AttributeError) as err:
        # a file whose metadata lacks an entry (e.g. a robot result without its links)
        raise _BadInputError(
            f"{str(path)!r} is not a complete flexlink result file "
            f"({type(err).__name__}: {err}); write it again with Response.save or "
            "RobotResult.save"
        ) from None


#: The output options of the commands (argparse ``dest`` names, ``--html`` …): the files
#: that :func:`check_outputs` proves writable before any work.
OUTPUT_OPTIONS = ("html", "json", "csv", "plot", "elastodyn", "out", "shapes")


def check_outputs(args, **suffixes: str) -> None:
    """Prove, before any work, that every output file given to a command can be written.

    The one output check of every command: each of :data:`OUTPUT_OPTIONS` that
    ``args`` carries goes through :func:`flexlink._checks.writable_file` (its
    folder exists and is not created, the system lets the file be created or
    opened), ``--plot`` must name a format matplotlib draws. ``suffixes`` gives the
    suffix a writer appends when the name lacks it (``out=".npz"`` for a saved
    Response), so that the file checked is the file written. A refusal is a
    :class:`_BadInputError` naming the option and the path (one line, exit 2).
    """
    for option in OUTPUT_OPTIONS:
        _output(getattr(args, option, None), f"--{option}", suffix=suffixes.get(option))


def _output(path, option: str, *, suffix: str | None = None) -> None:
    """One output of :func:`check_outputs`: ``option``'s file (``None``: not given)."""
    if path is None:
        return
    if option == "--plot":  # the file matplotlib writes, by the plot writers' own rule
        try:
            path = _checks.plot_file(option, path)[0]
        except ValueError as err:
            text = str(err)
            raise _BadInputError(text if text.startswith(option) else f"{option}: {text}") from None
    try:
        if suffix is not None:  # the name as given must not be a directory either
            _checks.output_file("the output path", path)
        _checks.writable_file("the output path", path, suffix=suffix)
    except ValueError as err:
        raise _BadInputError(f"{option}: {err}") from None


def _install_sigterm(cleanup):
    """SIGTERM runs ``cleanup`` and exits 143; returns a function restoring the old handler."""
    import signal

    def handler(signum, frame):
        cleanup()
        raise SystemExit(128 + signum)

    try:
        old = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread (main() called from a thread): no handler
        return lambda: None
    return lambda: signal.signal(signal.SIGTERM, old)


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
    except WriteError as err:  # an output that failed while written (a full disk): as if refused
        print(f"flexlink {args.command}: {err}", file=sys.stderr)
        return 2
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
    from .viewer import Viewer, ViewerError, export_html

    try:
        check_outputs(args)
        resp = _load_result(args.file)  # a damaged file: main()'s one line, exit 1
    except _BadInputError as err:
        print(f"flexlink view: {err}", file=sys.stderr)
        return 2
    opts = dict(scale=args.scale, color_by=args.color_by, section=args.radius)
    try:
        if args.html is not None:
            try:
                path = export_html(resp, args.html, speed=args.speed, fps=args.fps, **opts)
            except OSError as err:  # its message may name a temporary file beside the user's
                print(f"flexlink view: --html: cannot write to {args.html!r}: {err.strerror}",
                      file=sys.stderr)  # fmt: skip
                return 2
            print(f"wrote {path}")
            return 0
        viewer = Viewer(open=args.open)
        restore = _install_sigterm(viewer.close)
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
            restore()
    except (ViewerError, ValueError) as err:
        print(f"flexlink view: {err}", file=sys.stderr)
        return 2


# ---------------------------------------------------------------- studies
STUDY_FILES = (
    "a study file: a TOML study (.toml), a BModes deck (.bmi), an OpenFAST ElastoDyn or "
    "BeamDyn main file, an .fst, a bare ElastoDyn/BeamDyn blade file (with --length), or a "
    "windIO turbine (.yaml)"
)


def _study_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help=STUDY_FILES)
    p.add_argument(
        "--refine", type=int, default=1, help="split each element of the file's mesh into k (1)"
    )
    p.add_argument("--length", type=_positive, metavar="M", help="the span of a bare blade file, m")
    p.add_argument(
        "--conventions",
        choices=("flexlink", "bmodes"),
        default="flexlink",
        help="the model's conventions: flexlink's physics (default) or BModes' (for "
        "comparing with BModes/pyBModes on a converged mesh)",
    )
    p.add_argument(
        "--keep-sampling",
        action="store_true",
        help="with --refine on a BModes deck: keep the deck's element values (BModes' own "
        "blade) instead of sampling at the refined elements' mid-points",
    )


def _bad_input(run):
    """Bad input (a ValueError): a one-line message and exit code 2, no traceback."""

    def wrapped(args) -> int:
        try:
            return run(args)
        except ValueError as err:
            text = " ".join(str(err).split())
            print(f"flexlink {args.command}: {text}", file=sys.stderr)
            return 2

    wrapped.__name__ = run.__name__
    wrapped.__doc__ = run.__doc__
    return wrapped


def _load(args, **suffixes: str):
    from .rotor.study import load_study

    check_outputs(args, **suffixes)
    study = load_study(
        args.file,
        refine=args.refine,
        resample=not args.keep_sampling,
        length=args.length,
        conventions=getattr(args, "conventions", "flexlink"),
    )
    ratio = getattr(args, "damping_ratio", None)
    if ratio is not None:
        study.set_damping_ratio(ratio)
    return study


def _describe(study) -> None:
    """The study, and what its reader assumed (one line each)."""
    print(f"{study!r}")
    for text in study.assumptions:
        print(f"  assumed: {text}")


def _damping_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--damping-ratio",
        type=_ratio_arg,
        metavar="ZETA",
        help="modal damping ratio of every mode, a fraction of critical (0.005 = 0.5 %%); "
        "default the study's run.damping_ratio (an ElastoDyn file's BldFlDmp)",
    )
    p.add_argument("--no-damping", action="store_true", help="leave structural damping out")


def _ratio_arg(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a damping ratio, got {text!r}") from None
    if not 0 <= value < 1:
        raise argparse.ArgumentTypeError(
            f"must be a fraction of critical in [0, 1) (0.005 = 0.5 %), got {text}"
        )
    return value


def _rpm_arg(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a speed in rpm, got {text!r}") from None
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"must be >= 0 rpm, got {text}")
    return value


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text}")
    return value


def _modes_args(p: argparse.ArgumentParser) -> None:
    _study_args(p)
    p.add_argument("--n", type=_count, help="number of modes (the study's run.modes, else 6)")
    p.add_argument("--rpm", type=_rpm_arg, help="rotor speed, rpm (the study's run.rpm)")
    p.add_argument("--no-coriolis", action="store_true", help="drop the gyroscopic terms")
    p.add_argument("--json", metavar="OUT.json", help="also write the modes (and shapes) as JSON")
    p.add_argument(
        "--shapes",
        metavar="OUT.csv",
        help="also write the mode shapes in BModes' .out columns, unit tip (CSV; a .out "
        "suffix writes BModes' text layout)",
    )
    p.add_argument("--elastodyn", metavar="OUT.dat", help="also write ElastoDyn mode shapes")
    _damping_args(p)


@command("modes", "natural frequencies of a blade study at one speed", _modes_args)
@_bad_input
def _modes(args) -> int:
    from .rotor.study import write_modes_json, write_shapes

    study = _load(args)
    coriolis = False if args.no_coriolis else None
    damping = False if args.no_damping else None
    modes = study.modes(n=args.n, coriolis=coriolis, rpm=args.rpm, damping=damping)
    rpm = study.modes_rpm if args.rpm is None else args.rpm
    _describe(study)
    print(f"modes at {rpm:g} rpm:")
    damped = damping is None and study.damping is not None
    zeta = modes.damping_ratio
    for k, (label, f, g) in enumerate(
        zip(modes.labels, modes.frequency_hz, modes.growth, strict=True)
    ):
        flag = "  UNSTABLE" if g > 1e-9 * max(f, 1.0) else ""
        zk = 0.0 if abs(zeta[k]) < 5e-9 else zeta[k]  # round-off of an undamped mode
        z = f"   damping {100 * zk:.4f} %" if damped else ""
        print(f"  {label:<10} {f:12.6f} Hz{z}{flag}")
    if args.json:
        print(f"wrote {write_modes_json(args.json, modes, rpm, radius=study.radius)}")
    if args.shapes:
        print(f"wrote {write_shapes(args.shapes, modes, radius=study.radius)}")
    if args.elastodyn:
        fit = study.elastodyn_fit(rpm)  # warns for a polynomial more than 2 % off
        print(fit)  # each polynomial's ElastoDyn frequency beside the finite-element one
        print(f"wrote {study.write_elastodyn(args.elastodyn, fit=fit)}")
    return 0


def _speeds_arg(text: str):
    from .io.study_file import speed_list

    return speed_list(_grid_values(text, "--rpm"), "--rpm")


def _grid_values(text: str, where: str):
    """``a:b:n`` (n values from a to b) or ``a,b,c``."""
    try:
        if ":" in text:
            a, b, n = text.split(":")
            import numpy as np

            if int(n) < 1:
                raise ValueError
            return [float(v) for v in np.linspace(float(a), float(b), int(n))]
        values = [float(v) if any(c in v for c in ".eE") else int(v) for v in text.split(",")]
        return values
    except ValueError:
        raise ValueError(
            f"{where}: {text!r} must be start:stop:count or a comma-separated list of numbers"
        ) from None


def _campbell_args(p: argparse.ArgumentParser) -> None:
    _study_args(p)
    p.add_argument("--rpm", help="speeds, rpm: start:stop:count or a,b,c (the study's speeds)")
    p.add_argument("--n", type=_count, help="number of tracked modes (run.modes, else 6)")
    p.add_argument("--no-coriolis", action="store_true", help="drop the gyroscopic terms")
    p.add_argument("--plot", metavar="OUT.png", help="write the diagram (matplotlib)")
    p.add_argument("--csv", metavar="OUT.csv", help="write the frequencies as CSV")
    p.add_argument(
        "--json", metavar="OUT.json", help="write the diagram as JSON (compact: no shapes)"
    )
    p.add_argument("--json-shapes", action="store_true", help="with --json: keep the shapes")
    _damping_args(p)


@command("campbell", "Campbell diagram of a blade study", _campbell_args)
@_bad_input
def _campbell(args) -> int:
    study = _load(args)
    rpm = None if args.rpm is None else _speeds_arg(args.rpm)
    cd = study.campbell(
        rpm,
        n=args.n,
        coriolis=False if args.no_coriolis else None,
        damping=False if args.no_damping else None,
    )
    _describe(study)
    print(f"{cd.speeds.size} speeds, {len(cd.labels)} modes: {', '.join(cd.labels)}")
    if not args.no_damping and study.damping is not None:
        z = cd.damping_ratio
        print(
            "  damping ratio (%), lowest to highest speed: "
            + ", ".join(
                f"{lab} {100 * z[0, j]:.3f}..{100 * z[-1, j]:.3f}"
                for j, lab in enumerate(cd.labels)
            )
        )
    per_rev = study.run_options.get("campbell", {}).get("per_rev")
    for c in cd.crossings(*([per_rev] if per_rev else [])):
        print(f"  {c.per_rev}P crosses {c.mode} at {c.speed_rpm:.2f} rpm ({c.frequency_hz:.4f} Hz)")
    for label, lo, hi in cd.unstable_ranges():
        print(f"  {label} unstable from {lo:g} to {hi:g} rpm")
    if args.plot:
        cd.plot(args.plot, **({"per_rev": per_rev} if per_rev else {}))
        print(f"wrote {args.plot}")
    if args.csv:
        print(f"wrote {cd.to_csv(args.csv)}")
    if args.json:
        print(f"wrote {cd.to_json(args.json, shapes=args.json_shapes)}")
    return 0


def _simulate_args(p: argparse.ArgumentParser) -> None:
    _study_args(p)
    p.add_argument("--out", metavar="OUT.npz", required=True, help="response file to write")
    p.add_argument("--speed-rpm", type=_rpm_arg, help="final speed (run.spin_up.speed_rpm)")
    p.add_argument("--ramp", type=_positive, help="ramp time, s (run.spin_up.ramp_s)")
    p.add_argument("--t-end", type=_positive, help="end time, s (run.spin_up.t_end_s)")
    p.add_argument("--dt", type=_positive, help="time step, s (run.spin_up.dt_s, else 0.01)")
    p.add_argument("--output-dt", type=_positive, help="output interval, s (every step)")
    p.add_argument(
        "--gravity",
        action="store_true",
        default=None,
        help="turn the blade through gravity on its shaft (run.spin_up.gravity)",
    )
    p.add_argument(
        "--azimuth", type=float, metavar="DEG", help="blade azimuth at t = 0, deg (the study's)"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


@command("simulate", "spin-up of a blade study from rest (a saved Response)", _simulate_args)
@_bad_input
def _simulate(args) -> int:
    study = _load(args, out=".npz")  # Response.save appends it
    resp = study.simulate(
        speed_rpm=args.speed_rpm,
        ramp_s=args.ramp,
        t_end_s=args.t_end,
        dt_s=args.dt,
        output_dt_s=args.output_dt,
        gravity=args.gravity,
        azimuth_deg=args.azimuth,
        progress=False if args.no_progress else None,
    )
    path = resp.save(args.out)
    tip = resp.tip("w")
    _describe(study)
    print(
        f"{resp.status}: {resp.t.size} outputs to t = {resp.t[-1]:g} s; "
        f"tip flap {tip[-1]:.6g} m, lag {resp.tip('v')[-1]:.6g} m at the end"
    )
    print(f"wrote {path}")
    return 0


def _sweep_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help=STUDY_FILES)
    p.add_argument(
        "--grid",
        action="append",
        required=True,
        metavar="KEY=VALUES",
        help="a swept key and its values, start:stop:count or a,b,c (repeatable); KEY is "
        "speed_rpm or a study key (rotor.precone_deg, blade.scale.EI_flap, length_m, ...)",
    )
    p.add_argument("--n", type=_count, default=6, help="modes per point (6)")
    p.add_argument("--no-coriolis", action="store_true", help="drop the gyroscopic terms")
    p.add_argument(
        "--no-track",
        action="store_true",
        help="label each point's modes in frequency order instead of following each mode "
        "through the grid by its shape",
    )
    p.add_argument("--length", type=_positive, metavar="M", help="the span of a bare blade file")
    p.add_argument("--workers", type=_count, help="processes (default: every core; 1: serial)")
    p.add_argument("--out", metavar="OUT.csv", required=True, help="the table to write (CSV)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


@command("sweep", "frequencies of a blade study over a grid of speeds and keys", _sweep_args)
@_bad_input
def _sweep(args) -> int:
    from .io.study_file import study_from_dict
    from .rotor.study import override, study_doc
    from .rotor.sweep import sweep_study, worker_pool

    check_outputs(args)
    path = _checks.input_file("file", args.file, kind="study file")
    doc = study_doc(path)
    if args.length is not None:
        if "stations" in doc.get("blade", {}):
            raise ValueError("--length is for a bare blade file; the study gives its own length")
        doc["blade"]["length_m"] = args.length
    grid = {}
    for item in args.grid:
        key, sep, values = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--grid {item!r} must read KEY=VALUES")
        key = key.strip()
        grid[key] = _grid_values(values, f"--grid {key}")
    # every grid value must make a valid study before any work starts
    source = str(path)
    for key, values in grid.items():
        for v in values:
            if key == "speed_rpm":
                if v < 0:
                    raise ValueError(f"--grid speed_rpm: {v!r} must be >= 0")
                continue
            try:
                study_from_dict(override(doc, key, v), source=source)
            except ValueError as err:
                raise ValueError(f"--grid {key}={v!r}: {err}") from None
    study_from_dict(doc, source=source)
    executor = "serial" if args.workers == 1 else None
    if args.workers and args.workers > 1:
        executor = worker_pool(args.workers)
    try:
        table = sweep_study(
            doc,
            source,
            grid,
            n=args.n,
            coriolis=False if args.no_coriolis else None,
            track=not args.no_track,
            executor=executor,
            progress=False if args.no_progress else None,
        )
    finally:
        if hasattr(executor, "shutdown"):
            executor.shutdown()
    _write_csv(args.out, table)
    n_rows = len(next(iter(table.values()))) if isinstance(table, dict) else len(table)
    print(f"{n_rows} points of {', '.join(grid)}\nwrote {args.out}")
    return 0


def _write_csv(path, table) -> None:
    """Write ``table`` (a DataFrame or ``{column: values}``) as CSV, whole or not at all."""
    import csv

    from .io import atomic

    with atomic.replacing(path, "w", newline="", encoding="utf-8") as f:
        if hasattr(table, "to_csv"):
            table.to_csv(f, index=False)
            return
        names = list(table)
        w = csv.writer(f)
        w.writerow(names)
        for row in zip(*(table[n] for n in names), strict=True):
            w.writerow(row)

"""Every command proves its output files writable before any work (issue 19, item 6).

An output that cannot be written is one line naming the user's path and exit code 2,
before the study is read or the result loaded: never a raw ``[Errno …]``, exit 1,
after the whole computation, nor the name of a temporary file the user never gave.

Oracles: the exit code, the one line of stderr and its words; the computation not
started (the functions that would read the study, load the result or run the sweep
are replaced by ones that fail the test); the folder left as it was.
"""

import errno
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import flexlink as fl
from flexlink import cli

ROOT = Path(__file__).resolve().parents[1]
STUDY = """\
[blade]
length_m = 8.0
n_elements = 4
[blade.stations]
span_fraction = [0.0, 1.0]
mass_kg_per_m = [30.0, 10.0]
EI_flap_Nm2 = [4e5, 5e4]
EI_edge_Nm2 = [1.5e6, 2e5]
EA_N = [4e8, 2e8]
[run]
speeds_rpm = [0, 10]
spin_up = { speed_rpm = 10, ramp_s = 0.05, t_end_s = 0.06, dt_s = 0.01 }
"""

#: Each command with the options that write a file (the path goes last).
COMMANDS = [
    ("view", "RESP", "--html"),
    ("modes", "STUDY", "--json"),
    ("modes", "STUDY", "--elastodyn"),
    ("modes", "STUDY", "--shapes"),
    ("campbell", "STUDY", "--plot"),
    ("campbell", "STUDY", "--csv"),
    ("campbell", "STUDY", "--json"),
    ("simulate", "STUDY", "--no-progress", "--out"),
    ("sweep", "STUDY", "--grid", "speed_rpm=0,10", "--workers", "1", "--no-progress", "--out"),
]


@pytest.fixture
def folder(tmp_path):
    (tmp_path / "s.toml").write_text(STUDY)
    model = fl.BeamModel(fl.Beam.uniform(2.0, fl.Material(E=70e9, rho=3e3), fl.Section(
        A=4e-4, Iy=2e-7, Iz=4e-7), n_elements=2))  # fmt: skip
    fl.simulate(model, fl.Fixed(gravity=[0, 0, -9.81]), t_end=0.02, dt=0.01).save(
        tmp_path / "r.npz"
    )
    (tmp_path / "a_dir").mkdir()
    (tmp_path / "a_file").write_text("")
    for ext in (".png", ".dat", ".npz"):
        (tmp_path / f"link{ext}").symlink_to(tmp_path / "nowhere" / "target")
    return tmp_path


@pytest.fixture
def no_work(monkeypatch):
    """Reading a study, loading a result or running a sweep fails the test."""

    def forbidden(*args, **kwargs):
        raise AssertionError("the command started its work before checking its outputs")

    import flexlink.io.study_file
    import flexlink.rotor.study

    monkeypatch.setattr(flexlink.rotor.study, "load_study", forbidden)
    monkeypatch.setattr(flexlink.io.study_file, "read_toml", forbidden)
    monkeypatch.setattr(cli, "_load_result", forbidden)


def _args(command, folder, out):
    name, source, *options = command
    src = folder / ("r.npz" if source == "RESP" else "s.toml")
    return [name, str(src), *options, str(out)]


def _run(capsys, args):
    code = cli.main(args)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _bad_outputs(folder, ext):
    """(path, words of the message): outputs that cannot be written, named ``*.ext``."""
    cases = [
        (folder / "nodir" / f"o{ext}", r"directory '.*nodir' does not exist \(create it first\)"),
        (folder / "a_file" / f"o{ext}", r"the directory '.*a_file' does not exist"),
        (folder / "a_dir", r"it is a directory \(give a file name\)"),
        (f"{folder / 'new_dir'}{os.sep}", r"it names a directory \(it ends with a separator\)"),
        (folder / ("x" * 300 + ext), r"the system refuses the name \(File name too long\)"),
        (folder / f"link{ext}", r"is a symbolic link to '.*nowhere/target', which does not exist"),
    ]  # fmt: skip
    if os.path.isdir("/proc/self") and not os.path.exists(f"/proc/o{ext}"):
        cases.append((f"/proc/o{ext}", r"the system refuses to create it"))
    return cases


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: f"{c[0]} {c[-1]}")
def test_an_unwritable_output_is_one_line_and_exit_2_before_any_work(
    command, folder, no_work, capsys
):
    before = sorted(p.name for p in folder.iterdir())
    # names the writer keeps as they are (simulate's Response.save appends .npz)
    ext = ".png" if command[-1] == "--plot" else ".npz" if command[0] == "simulate" else ".dat"
    for out, words in _bad_outputs(folder, ext):
        code, stdout, err = _run(capsys, _args(command, folder, out))
        assert code == 2, (out, err)
        lines = err.strip().splitlines()
        assert len(lines) == 1, err
        line = lines[0]
        assert line.startswith(f"flexlink {command[0]}: {command[-1]}: "), line
        assert "Errno" not in line and "Traceback" not in line
        assert str(out).rstrip(os.sep)[-40:] in line  # the user's own path
        assert re.search(words, line), (words, line)
        assert stdout == ""
    assert sorted(p.name for p in folder.iterdir()) == before


@pytest.mark.parametrize("suffix", [".xyz", ".html"])
def test_a_plot_format_matplotlib_does_not_draw_is_refused_first(suffix, folder, no_work, capsys):
    code, _, err = _run(capsys, ["campbell", str(folder / "s.toml"), "--plot", f"c{suffix}"])
    assert code == 2
    assert f"--plot: cannot write 'c{suffix}': matplotlib does not draw '{suffix}' files" in err
    assert ".png" in err and ".svg" in err


def test_the_checked_file_is_the_file_written(folder, no_work, capsys):
    # simulate --out x writes x.npz (Response.save appends it): x.npz is what is checked
    (folder / "x.npz").mkdir()
    code, _, err = _run(capsys, ["simulate", str(folder / "s.toml"), "--out", str(folder / "x")])
    assert code == 2
    assert "--out: cannot write to" in err and "x.npz': it is a directory" in err


def test_the_checked_plot_is_the_plot_written(folder, no_work, capsys):
    # --plot c. (a name ending in a dot, no format): the plot writers draw c.png
    # (_checks.plot_file, matplotlib's rule); that file is the one checked, so a folder
    # in its way is refused before any work
    (folder / "c.png").mkdir()
    code, _, err = _run(capsys, ["campbell", str(folder / "s.toml"), "--plot", str(folder / "c.")])
    assert code == 2
    assert "--plot: cannot write to" in err and "c.png': it is a directory" in err


def test_view_does_not_name_its_temporary_file(folder, capsys, monkeypatch):
    pytest.importorskip("meshcat")
    # A stale name beside the target is no obstacle: the temporary file's name is unique.
    (folder / "o.html.tmp").mkdir()
    code, _, err = _run(capsys, ["view", str(folder / "r.npz"), "--html", str(folder / "o.html")])
    assert code == 0 and (folder / "o.html").stat().st_size > 1000, err
    # A disk that fills while the page is written: the user's file named, not the temporary.
    (folder / "o.html").write_text("old")

    def full(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", full)
    code, _, err = _run(capsys, ["view", str(folder / "r.npz"), "--html", str(folder / "o.html")])
    assert code == 2
    assert err.count("\n") == 1 and ".tmp" not in err
    assert err.startswith(f"flexlink view: --html: cannot write to {str(folder / 'o.html')!r}")
    assert (folder / "o.html").read_text() == "old"  # the previous file kept
    assert sorted(p.name for p in folder.glob(".o.html*")) == []  # no temporary file left


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: f"{c[0]} {c[-1]}")
def test_a_disk_that_fills_while_writing_is_one_line_and_exit_2(command, folder, capsys,
                                                                monkeypatch):  # fmt: skip
    if command[0] == "view":
        pytest.importorskip("meshcat")
    # the file as written (simulate's Response.save appends .npz to 'o')
    out = folder / ("o.png" if command[-1] == "--plot" else "o")
    written = out.with_suffix(".npz") if command[0] == "simulate" else out
    written.write_text("old")

    def full(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", full)
    code, _, err = _run(capsys, _args(command, folder, out))
    assert code == 2, err
    assert err.count("\n") == 1 and ".tmp" not in err and "Errno" not in err, err
    assert f"cannot write to {str(written if command[0] != 'view' else out)!r}" in err
    assert "No space left on device" in err
    assert written.read_text() == "old"  # the previous file kept
    assert not [p.name for p in folder.iterdir() if p.name.endswith(".tmp")]


def test_the_check_leaves_existing_files_and_makes_none(folder, capsys):
    out = folder / "m.json"
    out.write_text("old")
    os.utime(out, (1e9, 1e9))
    cli.check_outputs(
        type("Args", (), {"json": str(out), "csv": str(folder / "new.csv")})(),
    )
    assert out.read_text() == "old" and out.stat().st_mtime == 1e9
    assert not (folder / "new.csv").exists()


def test_good_outputs_still_write(folder):
    # Through the console entry point: the same exit codes as a user gets.
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MPLBACKEND": "Agg"}
    done = subprocess.run(
        [sys.executable, "-m", "flexlink", "campbell", "s.toml", "--plot", "c", "--csv", "c.csv"],
        capture_output=True, text=True, cwd=folder, env=env, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert (folder / "c.png").stat().st_size > 1000 and (folder / "c.csv").exists()
    bad = subprocess.run(
        [sys.executable, "-m", "flexlink", "modes", "s.toml", "--json", "/proc/o.json"],
        capture_output=True, text=True, cwd=folder, env=env, timeout=300,
    )  # fmt: skip
    if os.path.isdir("/proc/self"):
        assert bad.returncode == 2 and "--json: cannot write to '/proc/o.json'" in bad.stderr

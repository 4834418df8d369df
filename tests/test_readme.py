"""The README's examples run as printed (oracle: they must not raise, and the quick
start's response must be the documented one)."""

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def _blocks():
    return re.findall(r"```python\n(.*?)```", README.read_text(), re.S)


def test_quick_start_runs(tmp_path, monkeypatch):
    code = re.search(r"## Quick start\n\n```python\n(.*?)```", README.read_text(), re.S).group(1)
    monkeypatch.chdir(tmp_path)
    ns: dict = {}
    exec(compile(code, "README quick start", "exec"), ns)
    resp = ns["resp"]
    assert resp.status == "completed" and resp.t[-1] == 20.0
    assert (tmp_path / "run.npz").exists()


def test_every_readme_example_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    blocks = _blocks()
    assert len(blocks) >= 2
    for k, code in enumerate(blocks):
        exec(compile(code, f"README block {k}", "exec"), {})

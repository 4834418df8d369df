"""The README's quick start runs as printed (oracle: it must not raise, and its
response must be the documented one)."""

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_quick_start_runs(tmp_path, monkeypatch):
    code = re.search(r"## Quick start\n\n```python\n(.*?)```", README.read_text(), re.S).group(1)
    monkeypatch.chdir(tmp_path)
    ns: dict = {}
    exec(compile(code, "README quick start", "exec"), ns)
    resp = ns["resp"]
    assert resp.status == "completed" and resp.t[-1] == 20.0
    assert (tmp_path / "run.npz").exists()

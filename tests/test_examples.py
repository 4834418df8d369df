"""The examples run (CI runs every script in examples/) and say what they claim."""

import runpy
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def test_paper_table1_example_reproduces_the_table():
    ns = runpy.run_path(str(ROOT / "examples" / "paper_table1.py"))
    result = ns["compute"](n_elements=40)
    paper = np.array([ns["PAPER_EB"][s] for s in (0, 1, 2, 3)])
    # within one unit of the table's last printed digit (see test_paper_tables.py)
    np.testing.assert_allclose(result["euler-bernoulli"], paper, rtol=0, atol=1e-4)


def test_every_example_script_runs():
    for script in sorted((ROOT / "examples").glob("*.py")):
        done = subprocess.run(
            [sys.executable, str(script)], capture_output=True, text=True, timeout=600, cwd=ROOT
        )
        assert done.returncode == 0, f"{script.name} failed:\n{done.stderr}"
        assert done.stdout.strip(), f"{script.name} printed nothing"

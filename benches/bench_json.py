"""The ``--json PATH`` output of the Python benchmarks, read by ``compare_revisions.py``.

One file per run::

    {"format": "slipfast-bench/1", "script": "bench_analysis.py", "argv": [...],
     "slipfast_version": "0.1.0", "slipfast_file": ".../slipfast/__init__.py",
     "results": [{"name": "...", "seconds": 1.2e-06, "reference": false}, ...]}

``name`` is stable across runs and revisions (no measured value in it); ``seconds`` is the
time the script's table shows for that row (per evaluation, per call or per run, as the row
says); ``reference`` marks timings of code that is not slipfast (the SciPy references), the
same on both sides of a comparison and so a gauge of the machine's noise.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import slipfast

FORMAT = "slipfast-bench/1"


class Results:
    """Timings collected by name, written as JSON when a path was given."""

    def __init__(self) -> None:
        self.rows: list[dict[str, object]] = []

    def add(self, name: str, seconds: float, reference: bool = False) -> None:
        if any(r["name"] == name for r in self.rows):
            raise ValueError(f"duplicate benchmark name {name!r}")
        self.rows.append({"name": name, "seconds": float(seconds), "reference": reference})

    def write(self, path: str | os.PathLike[str] | None) -> None:
        if path is None:
            return
        doc = {
            "format": FORMAT,
            "script": Path(sys.argv[0]).name,
            "argv": sys.argv[1:],
            "slipfast_version": slipfast.__version__,
            "slipfast_file": str(Path(slipfast.__file__).resolve()),
            "cpu_count": os.cpu_count(),
            "load_average": os.getloadavg()[0],
            "results": self.rows,
        }
        Path(path).write_text(json.dumps(doc, indent=1, ensure_ascii=False) + "\n")

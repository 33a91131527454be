"""Speed of two git revisions side by side, in one run on one machine: criterion and Python.

Run with the project's Python (it needs numpy and SciPy for the Python benchmarks, and maturin
on its ``bin`` folder, as a module, or on ``PATH``), from anywhere in a checkout::

    python benches/compare_revisions.py --before REV [--after REV] [--rounds 3] [--out DIR]

It prints a Markdown table (benchmark, before median, after median, after/before, and the
ratio of each round) and writes it to ``DIR/table.md``, with everything measured in
``DIR/raw.json``, the logs in ``DIR/logs/`` and criterion's own files and the Python scripts'
JSON per round and revision under ``DIR/criterion/`` and ``DIR/python/``.

What it does
------------
1. **Prepares each revision once**, in its own ``git worktree add --detach`` under
   ``--scratch`` (``SCRATCH/<sha>/src``), with its own ``CARGO_TARGET_DIR``
   (``SCRATCH/<sha>/target``): ``maturin build --release``, the wheel's ``_core.abi3.so``
   unpacked into ``src/python/slipfast/`` (the Python side runs with
   ``PYTHONPATH=SCRATCH/<sha>/src/python``, so the revisions may differ in Rust and in Python),
   and ``cargo bench --benches --no-run`` of the criterion crate in ``benches/``. The two
   revisions build at the same time (the release profile's fat LTO links on one core). Without
   ``--after`` the after side is the working tree, tracked changes and untracked files that are
   not ignored, as a snapshot commit (``git commit-tree`` with a temporary index: neither the
   index, the branch nor the files are touched); a clean working tree is just ``HEAD``. A
   worktree already prepared at the same commit is reused, and cargo then rebuilds nothing, so
   a second run on the same revisions skips the build time.
2. **Criterion**, ``--rounds`` times: every benchmark of every bench target (``--list`` of the
   executables ``cargo bench`` built) runs alone, ``--bench --exact ID`` with
   ``--warm-up-time``, ``--measurement-time``, ``--nresamples`` and ``--noplot``, before's and
   after's back to back, so that the machine's load hits both alike; which of the two goes first
   alternates from benchmark to benchmark and from round to round. Its median per iteration is
   read from ``new/estimates.json`` (``CRITERION_HOME`` is a fresh folder per revision and
   round, so nothing is compared with an old baseline).
3. **Python**, in the same rounds: each script (default: ``bench_analysis.py``,
   ``bench_vs_scipy.py``, ``bench_exact_vs_scipy.py``, ``bench_custom_law.py``) runs once per
   revision per round, back to back, alternating which goes first, with ``--json PATH`` (see
   ``bench_json.py``). The script is by default the same file for both revisions
   (``--scripts newest``): after's copy if it has ``--json``, else before's, else the one beside
   this file; so a benchmark that exists only in the newer revision runs on the older one too,
   from the newer script with the older revision's ``PYTHONPATH``. ``--scripts own`` runs each
   revision's own copy where it has ``--json``. Every run checks that it imported slipfast from
   its revision's worktree. Rows marked "reference" time the SciPy references, the same code on
   both sides: their ratios show the noise of the machine.
4. **Report**: per benchmark the median over the rounds for each revision, after/before of
   those medians, and each round's after/before; per section the geometric mean of the ratios
   and how many lie outside ±5 %. Rewritten after every round, so an interrupted run keeps what
   it measured.

Flags
-----
``--before REV``        the older revision (required; anything ``git rev-parse`` takes).
``--after REV``         the newer revision; default the working tree.
``--rounds N``          rounds of both criterion and Python (default 3).
``--out DIR``           results (default ``benches/results/compare-<date>-<time>`` of the checkout).
``--scratch DIR``       worktrees and target folders (default ``$TMPDIR/slipfast-compare``).
``--repo DIR``          the checkout whose revisions and working tree are meant (default: the git
                        checkout of the current folder, else the one holding this file).
``--clean``             remove the two worktrees and their target folders at the end.
``--serial-build``      build one revision after the other.
``--warm-up-time S``, ``--measurement-time S``, ``--nresamples N``
                        criterion's, per benchmark (default 0.5, 1, 2000; the median criterion
                        reports does not depend on the resamples).
``--criterion-arg ARG`` one more argument for every criterion run (repeatable), e.g.
                        ``--criterion-arg=--sample-size=50``.
``--criterion-filter RE`` only the criterion benchmarks whose id matches (``re.search``).
``--python-bench NAME`` only these scripts (repeatable; default the four above).
``--python-args NAME=ARGS`` the arguments of one script instead of its default (repeatable);
                        defaults: ``bench_analysis.py --quick --repeats 3`` (without the
                        Lyapunov sweep with gravity in stance, 30–55 s a run: add it back with
                        ``--python-args 'bench_analysis.py=--repeats 3'``),
                        ``bench_vs_scipy.py`` and ``bench_exact_vs_scipy.py`` ``--repeats 3``,
                        ``bench_custom_law.py --quick``.
``--scripts newest|own`` which copy of each Python script runs (above).
``--skip-criterion``, ``--skip-python``  leave that half out.
``--python PATH``       the Python for maturin and the scripts (default this one).
``--maturin CMD``       how to call maturin (default: found beside ``--python``, as its module,
                        or on ``PATH``).
``--timeout S``         longest one benchmark process may run (default 3600).

Time
----
On the project's 2-core machine a default run (``--rounds 3``) measures for about 14 min: per
round about 3 min of criterion (49 benchmarks, two runs of about 1.8 s each) and 1.7 min of
Python for the two revisions. Before that come the builds: about 6 min for one revision on a
quiet machine, 8–12 min for the two side by side (19 min while others were building), so
22–26 min in all from nothing; a rerun of the same revisions reuses the builds. The Lyapunov
sweep with gravity adds 3–5 min. ``--rounds 1 --warm-up-time 0.1 --measurement-time 0.3``
checks that everything runs.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import datetime as dt
import importlib.util
import json
import math
import os
import re
import shlex
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent

PYTHON_BENCHES: dict[str, list[str]] = {
    # --quick leaves out the Lyapunov sweep with gravity in stance: 30-55 s a run, more than
    # all the rest of the Python side together (--python-args 'bench_analysis.py=--repeats 3').
    "bench_analysis.py": ["--quick", "--repeats", "3"],
    "bench_vs_scipy.py": ["--repeats", "3"],
    "bench_exact_vs_scipy.py": ["--repeats", "3"],
    "bench_custom_law.py": ["--quick"],
}
LABELS = ("before", "after")
BAND = 0.05  # the ±5 % of the acceptance


# ------------------------------------------------------------------------------ small helpers


def log(msg: str) -> None:
    print(f"[{dt.datetime.now():%H:%M:%S}] {msg}", file=sys.stderr, flush=True)


def git(repo: Path, *args: str, env: dict[str, str] | None = None) -> str:
    out = subprocess.run(
        ["git", "-C", str(repo), *args], check=True, capture_output=True, text=True, env=env
    )
    return out.stdout.strip()


def fmt_seconds(s: float | None) -> str:
    if s is None or not math.isfinite(s):
        return "–"
    for scale, unit in ((1.0, "s"), (1e-3, "ms"), (1e-6, "µs"), (1e-9, "ns")):
        if s >= scale or unit == "ns":
            x = s / scale
            text = f"{x:.3g}"
            return f"{text if 'e' not in text else f'{x:.0f}'} {unit}"
    raise AssertionError


def fmt_ratio(r: float | None) -> str:
    if r is None:
        return "–"
    return f"{r:.3f} ({(r - 1) * 100:+.1f} %)"


def median(xs: list[float]) -> float | None:
    return statistics.median(xs) if xs else None


def load_average() -> float:
    return os.getloadavg()[0]


# ------------------------------------------------------------------------------ revisions


@dataclass
class Revision:
    """One revision, its worktree and what was built in it."""

    spec: str  # as given, or "working tree"
    sha: str
    subject: str
    root: Path  # SCRATCH/<sha12>
    exes: dict[str, Path] = field(default_factory=dict)  # bench target -> executable
    benchmarks: dict[str, str] = field(default_factory=dict)  # criterion id -> bench target
    build_seconds: float = 0.0

    @property
    def src(self) -> Path:
        return self.root / "src"

    @property
    def target(self) -> Path:
        return self.root / "target"

    @property
    def python_path(self) -> Path:
        return self.src / "python"

    def describe(self) -> str:
        return f"`{self.sha[:10]}` {self.spec}: {self.subject}"


def snapshot_working_tree(repo: Path) -> tuple[str, bool]:
    """A commit of the working tree as it is (not ignored files), and whether it is HEAD's."""
    head = git(repo, "rev-parse", "HEAD")
    index = Path(git(repo, "rev-parse", "--path-format=absolute", "--git-path", "index"))
    with tempfile.TemporaryDirectory() as tmp:
        tmp_index = Path(tmp) / "index"
        if index.exists():
            shutil.copyfile(index, tmp_index)
        env = {**os.environ, "GIT_INDEX_FILE": str(tmp_index)}
        git(repo, "add", "-A", env=env)
        tree = git(repo, "write-tree", env=env)
    if tree == git(repo, "rev-parse", "HEAD^{tree}"):
        return head, True
    who = {
        "GIT_AUTHOR_NAME": "compare_revisions",
        "GIT_AUTHOR_EMAIL": "compare_revisions@localhost",
        "GIT_COMMITTER_NAME": "compare_revisions",
        "GIT_COMMITTER_EMAIL": "compare_revisions@localhost",
    }
    msg = f"compare_revisions: the working tree on {head[:10]}"
    sha = git(repo, "commit-tree", tree, "-p", head, "-m", msg, env={**os.environ, **who})
    return sha, False


def resolve(repo: Path, spec: str | None, scratch: Path) -> Revision:
    if spec is None:
        sha, clean = snapshot_working_tree(repo)
        label = "working tree" + (" (clean, = HEAD)" if clean else " (HEAD + changes)")
        subject = git(repo, "log", "-1", "--format=%s", "HEAD")
    else:
        sha = git(repo, "rev-parse", "--verify", f"{spec}^{{commit}}")
        label, subject = spec, git(repo, "log", "-1", "--format=%s", sha)
    return Revision(label, sha, subject, scratch / sha[:12])


def run_logged(
    cmd: list[str], log_path: Path, cwd: Path, env: dict[str, str], timeout: float | None = None
) -> subprocess.CompletedProcess[str]:
    """Run ``cmd`` with stderr (and stdout) appended to ``log_path``; stdout is returned too."""
    with log_path.open("a") as fh:
        fh.write(f"\n$ (cd {cwd} && {shlex.join(cmd)})\n")
        fh.flush()
        proc = subprocess.run(
            cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=fh, text=True, timeout=timeout
        )
        fh.write(proc.stdout)
    return proc


def prepare_worktree(repo: Path, rev: Revision) -> None:
    src = rev.src
    if src.exists():
        try:
            top = Path(git(src, "rev-parse", "--show-toplevel")).resolve()
            at = git(src, "rev-parse", "HEAD") if top == src.resolve() else ""
            dirty = git(src, "status", "--porcelain", "--untracked-files=no")
        except subprocess.CalledProcessError:
            at, dirty = "", "?"
        if at == rev.sha and not dirty:
            log(f"reusing the worktree {src}")
            return
        log(f"{src} is not a clean worktree at {rev.sha[:10]}: making it anew")
        try:
            git(repo, "worktree", "remove", "--force", str(src))
        except subprocess.CalledProcessError:
            shutil.rmtree(src)
            git(repo, "worktree", "prune")
    rev.root.mkdir(parents=True, exist_ok=True)
    git(repo, "worktree", "add", "--detach", str(src), rev.sha)


def build(rev: Revision, python: str, maturin: list[str], log_path: Path) -> None:
    """maturin build --release, the extension into the worktree, cargo bench --no-run."""
    t0 = time.perf_counter()
    env = {**os.environ, "CARGO_TARGET_DIR": str(rev.target)}
    wheels = rev.root / "wheels"
    shutil.rmtree(wheels, ignore_errors=True)
    cmd = [*maturin, "build", "--release", "--interpreter", python, "--out", str(wheels)]
    if run_logged(cmd, log_path, rev.src, env).returncode != 0:
        raise RuntimeError(f"maturin build failed for {rev.sha[:10]}: see {log_path}")
    (whl,) = wheels.glob("*.whl")
    pkg = rev.python_path / "slipfast"
    for old in pkg.glob("_core*.so"):
        old.unlink()
    with zipfile.ZipFile(whl) as z:
        names = [n for n in z.namelist() if re.fullmatch(r"slipfast/_core\.[^/]*so", n)]
        if len(names) != 1:
            raise RuntimeError(f"{whl} holds {names or 'no'} slipfast/_core*.so")
        (pkg / Path(names[0]).name).write_bytes(z.read(names[0]))
    cmd = ["cargo", "bench", "--manifest-path", "benches/Cargo.toml", "--benches", "--no-run"]
    cmd.append("--message-format=json-render-diagnostics")
    proc = run_logged(cmd, log_path, rev.src, env)
    if proc.returncode != 0:
        raise RuntimeError(f"cargo bench --no-run failed for {rev.sha[:10]}: see {log_path}")
    for line in proc.stdout.splitlines():
        if not line.startswith("{"):
            continue
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg.get("executable"):
            if msg["target"]["kind"] == ["bench"]:
                rev.exes[msg["target"]["name"]] = Path(msg["executable"])
    if not rev.exes:
        raise RuntimeError(f"cargo bench --no-run built no bench executable: see {log_path}")
    rev.build_seconds = time.perf_counter() - t0


def list_benchmarks(rev: Revision, log_path: Path) -> None:
    for target, exe in sorted(rev.exes.items()):
        proc = run_logged(
            [str(exe), "--bench", "--list", "--format", "terse"],
            log_path,
            rev.src / "benches",
            dict(os.environ),
        )
        for line in proc.stdout.splitlines():
            if line.endswith(": benchmark"):
                rev.benchmarks[line[: -len(": benchmark")]] = target


# ------------------------------------------------------------------------------ measurements


@dataclass
class Row:
    """One benchmark: its values per revision and round."""

    section: str
    name: str
    reference: bool = False
    values: dict[str, dict[int, float]] = field(default_factory=lambda: {k: {} for k in LABELS})

    def medians(self) -> tuple[float | None, float | None]:
        b, a = (median(list(self.values[k].values())) for k in LABELS)
        return b, a

    def ratio(self) -> float | None:
        b, a = self.medians()
        return a / b if a is not None and b else None

    def round_ratios(self) -> list[float]:
        b, a = self.values["before"], self.values["after"]
        return [a[r] / b[r] for r in sorted(b) if r in a and b[r] > 0]


class Measurements:
    """All rows, in the order first seen, and what went wrong."""

    def __init__(self) -> None:
        self.rows: dict[tuple[str, str], Row] = {}
        self.errors: list[str] = []

    def add(
        self, section: str, name: str, label: str, rnd: int, value: float, ref: bool = False
    ) -> None:
        row = self.rows.setdefault((section, name), Row(section, name, ref))
        row.values[label][rnd] = value

    def error(self, msg: str) -> None:
        log("ERROR: " + msg)
        self.errors.append(msg)


def read_criterion(home: Path) -> dict[str, float]:
    """Criterion's median per iteration (seconds) by benchmark id, from one CRITERION_HOME."""
    out = {}
    for bj in home.rglob("new/benchmark.json"):
        est = bj.with_name("estimates.json")
        if est.exists():
            full_id = json.loads(bj.read_text())["full_id"]
            out[full_id] = json.loads(est.read_text())["median"]["point_estimate"] * 1e-9
    return out


def criterion_round(
    revs: dict[str, Revision], rnd: int, args: argparse.Namespace, out: Path, m: Measurements
) -> None:
    ids = list(revs["after"].benchmarks)
    ids += [i for i in revs["before"].benchmarks if i not in revs["after"].benchmarks]
    if args.criterion_filter:
        ids = [i for i in ids if re.search(args.criterion_filter, i)]
    flags = ["--noplot", "--warm-up-time", str(args.warm_up_time)]
    flags += ["--measurement-time", str(args.measurement_time)]
    flags += ["--nresamples", str(args.nresamples), *args.criterion_arg]
    for i, bench_id in enumerate(ids):
        order = LABELS if (rnd + i) % 2 == 0 else LABELS[::-1]
        got = []
        for label in order:
            rev = revs[label]
            target = rev.benchmarks.get(bench_id)
            if target is None:
                continue
            home = out / "criterion" / label / f"round-{rnd + 1}"
            env = {**os.environ, "CRITERION_HOME": str(home), "CARGO_TARGET_DIR": str(rev.target)}
            cmd = [str(rev.exes[target]), "--bench", "--exact", bench_id, *flags]
            log_path = out / "logs" / f"criterion-{label}.log"
            try:
                proc = run_logged(cmd, log_path, rev.src / "benches", env, args.timeout)
            except subprocess.TimeoutExpired:
                m.error(f"criterion {bench_id!r} ({label}, round {rnd + 1}) timed out")
                continue
            value = read_criterion(home).get(bench_id)
            if proc.returncode != 0 or value is None:
                m.error(
                    f"criterion {bench_id!r} ({label}, round {rnd + 1}) gave no result "
                    f"(exit {proc.returncode}): see {log_path}"
                )
                continue
            m.add(f"criterion `{target}`", bench_id, label, rnd, value)
            got.append(f"{label} {fmt_seconds(value)}")
        log(f"criterion round {rnd + 1}, {i + 1}/{len(ids)} {bench_id}: {', '.join(got)}")


def supports_json(script: Path) -> bool:
    return script.is_file() and '"--json"' in script.read_text()


def pick_scripts(name: str, revs: dict[str, Revision], policy: str) -> dict[str, Path] | None:
    """The file of script ``name`` that each revision runs."""
    candidates = [revs["after"].src / "benches" / name, revs["before"].src / "benches" / name]
    candidates.append(HERE / name)
    newest = next((c for c in candidates if supports_json(c)), None)
    if newest is None:
        return None
    picked = {label: newest for label in LABELS}
    if policy == "own":
        for label in LABELS:
            own = revs[label].src / "benches" / name
            if supports_json(own):
                picked[label] = own
    return picked


def python_round(
    revs: dict[str, Revision],
    rnd: int,
    args: argparse.Namespace,
    out: Path,
    m: Measurements,
    scripts: dict[str, dict[str, Path]],
) -> None:
    for i, (name, files) in enumerate(scripts.items()):
        order = LABELS if (rnd + i) % 2 == 0 else LABELS[::-1]
        for label in order:
            rev = revs[label]
            where = out / "python" / label / f"round-{rnd + 1}"
            where.mkdir(parents=True, exist_ok=True)
            json_path = where / (Path(name).stem + ".json")
            json_path.unlink(missing_ok=True)
            cmd = [args.python, str(files[label]), *args.python_args_of[name]]
            cmd += ["--json", str(json_path)]
            env = {**os.environ, "PYTHONPATH": str(rev.python_path)}
            env.pop("PYTHONHOME", None)
            t0 = time.perf_counter()
            log_path = where / (Path(name).stem + ".txt")
            try:
                proc = run_logged(cmd, log_path, rev.src, env, args.timeout)
            except subprocess.TimeoutExpired:
                m.error(f"{name} ({label}, round {rnd + 1}) timed out")
                continue
            took = time.perf_counter() - t0
            if not json_path.exists():
                m.error(
                    f"{name} ({label}, round {rnd + 1}) wrote no JSON "
                    f"(exit {proc.returncode}): see {log_path}"
                )
                continue
            doc = json.loads(json_path.read_text())
            imported = Path(doc["slipfast_file"]).resolve()
            if not imported.is_relative_to(rev.python_path.resolve()):
                m.error(
                    f"{name} ({label}) imported slipfast from {imported}, not from "
                    f"{rev.python_path}: its results are left out"
                )
                continue
            if proc.returncode != 0:
                m.error(
                    f"{name} ({label}, round {rnd + 1}) exited {proc.returncode} after "
                    f"writing its JSON (timings kept): see {log_path}"
                )
            for r in doc["results"]:
                m.add(f"Python `{name}`", r["name"], label, rnd, r["seconds"], r["reference"])
            log(f"python round {rnd + 1}: {name} ({label}) {took:.0f} s")


# ------------------------------------------------------------------------------ report


def geomean(xs: list[float]) -> float:
    return math.exp(sum(math.log(x) for x in xs) / len(xs))


def report(revs: dict[str, Revision], m: Measurements, meta: dict[str, Any], out: Path) -> str:
    lines = ["# Speed of two revisions, side by side", ""]
    for label in LABELS:
        lines.append(f"- {label}: {revs[label].describe()}")
    lines += [f"- {k}: {v}" for k, v in meta["summary"].items()]
    lines += ["", "| benchmark | before (median) | after (median) | after/before | each round |"]
    lines.append("|---|---:|---:|---:|---|")
    sections: dict[str, list[float]] = {}
    for row in m.rows.values():
        b, a = row.medians()
        r = row.ratio()
        each = ", ".join(f"{x:.3f}" for x in row.round_ratios())
        name = row.name.replace("|", "\\|") + (" (reference)" if row.reference else "")
        lines.append(
            f"| {row.section}: {name} | {fmt_seconds(b)} | {fmt_seconds(a)} | "
            f"{fmt_ratio(r)} | {each} |"
        )
        if r is not None:
            key = row.section.split(" ")[0] + (" references" if row.reference else "")
            sections.setdefault(key, []).append(r)
    lines.append("")
    for key, ratios in sections.items():
        outside = sum(abs(x - 1) > BAND for x in ratios)
        lines.append(
            f"- {key}: geometric mean of after/before {geomean(ratios):.3f} over "
            f"{len(ratios)} benchmarks; {outside} outside ±{BAND:.0%}"
        )
    if m.errors:
        lines += ["", "Errors:", ""] + [f"- {e}" for e in m.errors]
    text = "\n".join(lines) + "\n"
    (out / "table.md").write_text(text)
    raw = {
        **meta,
        "revisions": {
            label: {
                "spec": rev.spec,
                "sha": rev.sha,
                "subject": rev.subject,
                "worktree": str(rev.src),
                "build_seconds": rev.build_seconds,
                "bench_executables": {k: str(v) for k, v in rev.exes.items()},
            }
            for label, rev in revs.items()
        },
        "results": [
            {
                "section": row.section,
                "name": row.name,
                "reference": row.reference,
                "unit": "s",
                "before": [row.values["before"].get(r) for r in range(meta["rounds_done"])],
                "after": [row.values["after"].get(r) for r in range(meta["rounds_done"])],
                "before_median": row.medians()[0],
                "after_median": row.medians()[1],
                "ratio": row.ratio(),
                "round_ratios": row.round_ratios(),
            }
            for row in m.rows.values()
        ],
        "errors": m.errors,
    }
    (out / "raw.json").write_text(json.dumps(raw, indent=1, ensure_ascii=False) + "\n")
    return text


# ------------------------------------------------------------------------------ main


def find_maturin(python: str) -> list[str]:
    beside = Path(python).parent / "maturin"
    if beside.exists():
        return [str(beside)]
    if importlib.util.find_spec("maturin") is not None:
        return [python, "-m", "maturin"]
    found = shutil.which("maturin")
    if found is None:
        raise SystemExit("maturin not found: give --maturin")
    return [found]


def default_repo() -> Path:
    try:
        return Path(git(Path.cwd(), "rev-parse", "--show-toplevel"))
    except subprocess.CalledProcessError:
        return Path(git(HERE, "rev-parse", "--show-toplevel"))


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        description=__doc__.splitlines()[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--before", required=True, metavar="REV")
    p.add_argument("--after", metavar="REV", help="default: the working tree")
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--out", type=Path)
    p.add_argument("--scratch", type=Path, default=Path(tempfile.gettempdir()) / "slipfast-compare")
    p.add_argument("--repo", type=Path)
    p.add_argument("--clean", action="store_true")
    p.add_argument("--serial-build", action="store_true")
    p.add_argument("--warm-up-time", type=float, default=0.5)
    p.add_argument("--measurement-time", type=float, default=1.0)
    p.add_argument("--nresamples", type=int, default=2000)
    p.add_argument("--criterion-arg", action="append", default=[], metavar="ARG")
    p.add_argument("--criterion-filter", metavar="RE")
    p.add_argument("--python-bench", action="append", choices=list(PYTHON_BENCHES))
    p.add_argument("--python-args", action="append", default=[], metavar="NAME=ARGS")
    p.add_argument("--scripts", choices=("newest", "own"), default="newest")
    p.add_argument("--skip-criterion", action="store_true")
    p.add_argument("--skip-python", action="store_true")
    p.add_argument("--python", default=sys.executable)
    p.add_argument("--maturin", help="default: beside --python, its module, or on PATH")
    p.add_argument("--timeout", type=float, default=3600.0)
    args = p.parse_args(argv)
    if args.rounds < 1:
        p.error("--rounds must be at least 1")
    args.python_args_of = {k: list(v) for k, v in PYTHON_BENCHES.items()}
    for item in args.python_args:
        name, sep, rest = item.partition("=")
        if not sep or name not in PYTHON_BENCHES:
            p.error(f"--python-args wants NAME=ARGS with NAME in {list(PYTHON_BENCHES)}")
        args.python_args_of[name] = shlex.split(rest)
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    t_start = time.perf_counter()
    repo = (args.repo or default_repo()).resolve()
    scratch = args.scratch.resolve()
    stamp = dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    out = (args.out or repo / "benches" / "results" / f"compare-{stamp}").resolve()
    (out / "logs").mkdir(parents=True, exist_ok=True)
    maturin = shlex.split(args.maturin) if args.maturin else find_maturin(args.python)
    load_start = load_average()

    revs = {
        "before": resolve(repo, args.before, scratch),
        "after": resolve(repo, args.after, scratch),
    }
    for label, rev in revs.items():
        log(f"{label}: {rev.sha[:12]} ({rev.spec}) in {rev.src}")

    # Prepare: one worktree and build per distinct commit, the builds side by side.
    unique = {rev.sha: rev for rev in revs.values()}
    for rev in unique.values():
        prepare_worktree(repo, rev)
    t0 = time.perf_counter()
    workers = 1 if args.serial_build else len(unique)
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        jobs = {}
        for sha, rev in unique.items():
            log_path = out / "logs" / f"build-{sha[:12]}.log"
            log(f"building {sha[:12]} (log: {log_path})")
            jobs[pool.submit(build, rev, args.python, maturin, log_path)] = rev
        for job in concurrent.futures.as_completed(jobs):
            job.result()
            rev = jobs[job]
            log(f"built {rev.sha[:12]} in {rev.build_seconds:.0f} s")
    for label, rev in revs.items():
        if rev is not unique[rev.sha]:  # the same commit twice: share the build
            revs[label] = unique[rev.sha]
    build_seconds = time.perf_counter() - t0
    for rev in unique.values():
        list_benchmarks(rev, out / "logs" / f"build-{rev.sha[:12]}.log")

    m = Measurements()
    scripts: dict[str, dict[str, Path]] = {}
    if not args.skip_python:
        for name in args.python_bench or list(PYTHON_BENCHES):
            picked = pick_scripts(name, revs, args.scripts)
            if picked is None:
                m.error(f"no copy of {name} with --json: left out")
            else:
                scripts[name] = picked
    meta: dict[str, Any] = {
        "argv": sys.argv[1:] if argv is None else argv,
        "rounds": args.rounds,
        "rounds_done": 0,
        "criterion_flags": {
            "warm_up_time": args.warm_up_time,
            "measurement_time": args.measurement_time,
            "nresamples": args.nresamples,
            "extra": args.criterion_arg,
        },
        "python_scripts": {
            name: {
                "files": {k: str(v) for k, v in files.items()},
                "args": args.python_args_of[name],
            }
            for name, files in scripts.items()
        },
        "seconds": {"build": build_seconds, "criterion": 0.0, "python": 0.0},
        "load_average": {"start": load_start, "rounds": []},
        "cpu_count": os.cpu_count(),
    }
    crit_flags = (
        f"`--warm-up-time {args.warm_up_time} --measurement-time "
        f"{args.measurement_time} --nresamples {args.nresamples} --noplot`"
    )
    script_args = "; ".join(f"`{n} {shlex.join(args.python_args_of[n])}`" for n in scripts)
    interrupted = False
    try:
        for rnd in range(args.rounds):
            t0 = time.perf_counter()
            if not args.skip_criterion:
                criterion_round(revs, rnd, args, out, m)
            t1 = time.perf_counter()
            if scripts:
                python_round(revs, rnd, args, out, m, scripts)
            t2 = time.perf_counter()
            meta["seconds"]["criterion"] += t1 - t0
            meta["seconds"]["python"] += t2 - t1
            meta["rounds_done"] = rnd + 1
            meta["load_average"]["rounds"].append(load_average())
            meta["seconds"]["total"] = time.perf_counter() - t_start
            meta["summary"] = summary(args, meta, crit_flags, script_args)
            report(revs, m, meta, out)
            log(f"round {rnd + 1}/{args.rounds} done in {t2 - t0:.0f} s; {out / 'table.md'}")
    except KeyboardInterrupt:
        interrupted = True
        log("interrupted: the table holds the rounds done")
    meta["seconds"]["total"] = time.perf_counter() - t_start
    meta["summary"] = summary(args, meta, crit_flags, script_args)
    print(report(revs, m, meta, out))
    log(f"wrote {out / 'table.md'} and {out / 'raw.json'}")

    if args.clean:
        for rev in unique.values():
            git(repo, "worktree", "remove", "--force", str(rev.src))
            shutil.rmtree(rev.root)
    else:
        log(f"worktrees kept for a rerun under {scratch} (--clean removes them)")
    return 130 if interrupted else (1 if m.errors else 0)


def summary(
    args: argparse.Namespace, meta: dict[str, Any], crit_flags: str, script_args: str
) -> dict[str, str]:
    s = meta["seconds"]
    loads = ", ".join(f"{x:.1f}" for x in meta["load_average"]["rounds"])
    return {
        "machine": f"{os.cpu_count()} cores; load average {meta['load_average']['start']:.1f} "
        f"at the start, {loads or '–'} after each round",
        "rounds": f"{meta['rounds_done']} of {args.rounds}; medians over the rounds, "
        "after/before of the medians, and each round's after/before",
        "criterion": f"each benchmark alone, before and after back to back, {crit_flags}; "
        "the value is criterion's median per iteration",
        "Python": (script_args or "none") + f" (`--scripts {args.scripts}`)",
        "time": f"{s.get('total', 0) / 60:.1f} min in all: build {s['build'] / 60:.1f}, "
        f"criterion {s['criterion'] / 60:.1f}, Python {s['python'] / 60:.1f}",
    }


if __name__ == "__main__":
    raise SystemExit(main())

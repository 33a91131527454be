"""Sweeps on a real dask.distributed LocalCluster of two worker processes (no mocks of dask).

Every sweep with ``client=`` must equal the local call bit for bit (``assert_identical``
compares every array with ``array_equal``, NaN for NaN), with chunks of any size; a worker
killed mid-sweep changes nothing; Ctrl-C cancels the cluster's tasks and returns promptly;
bad input is refused before anything is submitted; dask arrays give dask arrays. What can
hang runs in a subprocess with a timeout.
"""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import slipfast
import slipfast.distributed
from slipfast import _cluster, atlases

distributed = pytest.importorskip("distributed")
da = pytest.importorskip("dask.array")

FIG7 = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
FIG12 = slipfast.Hopper(slipfast.AirSpring(0.01839), eta0=0.173, beta=0.961)
FIG5A = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0, d=0.015, inertia=2.25e-2)


@pytest.fixture(scope="module")
def client():
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster, set_as_default=False) as c,
    ):
        yield c


def same(a, b) -> bool:
    if a is None or b is None:
        return a is b
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b, equal_nan=True)


def deep_same(a, b) -> bool:
    """Equal to the bit through dataclasses, sequences, dicts and arrays."""
    if dataclasses.is_dataclass(a):
        return type(a) is type(b) and all(
            deep_same(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a)
        )
    if isinstance(a, list | tuple):
        return len(a) == len(b) and all(deep_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(deep_same(a[k], b[k]) for k in a)
    if isinstance(a, np.ndarray | float | np.floating):
        return same(a, b)
    return a == b


def assert_identical(local, remote) -> None:
    names = [f.name for f in dataclasses.fields(local) if f.name not in ("inputs", "attrs")]
    for name in names:
        assert same(getattr(local, name), getattr(remote, name)), name


@pytest.fixture
def small_chunks(monkeypatch):
    """Chunks of a few points and a pilot of one: many chunks, each split in its own place."""
    monkeypatch.setattr(_cluster, "PILOT_SECONDS", 0.0)
    monkeypatch.setattr(_cluster, "chunk_size", lambda per_point, remaining, threads: 37)


def random_points(n: int, seed: int):
    rng = np.random.default_rng(seed)
    v = rng.uniform(3.0, 8.0, n)
    lo, hi = FIG7.touchdown_range
    d = rng.uniform(lo - 0.1, hi + 0.1, n)  # some outside: statuses too
    d[::97] = np.nan
    return v, d


# ---------------------------------------------------------------- bit-identical results


@pytest.mark.parametrize("chunks", ["measured", "small"])
def test_gravity_free_batch_maps_are_bit_identical(client, chunks, request):
    if chunks == "small":
        request.getfixturevalue("small_chunks")
    v, d = random_points(3000 if chunks == "small" else 200_000, 1)
    for derivative in (False, True):
        local = FIG7.return_map(v, d, derivative=derivative)
        remote = FIG7.return_map(v, d, derivative=derivative, client=client)
        assert_identical(local, remote)
    assert same(FIG7.sweep_angle(v, np.clip(d, *FIG7.touchdown_range)),
                FIG7.sweep_angle(v, np.clip(d, *FIG7.touchdown_range), client=client))  # fmt: skip
    assert_identical(FIG7.stance_map(v, d), FIG7.stance_map(v, d, client=client))


def test_exact_maps_and_their_jacobians_are_bit_identical(client, small_chunks):
    v, d = random_points(400, 2)
    local = FIG7.return_map(v, d, stance="gravity", derivative=True)
    remote = FIG7.return_map(v, d, stance="gravity", derivative=True, client=client)
    assert_identical(local, remote)
    assert local.jacobian.shape == (400, 2, 2)
    # The pitching body: (v, δ, θ, θ̇) and its 4 × 4 Jacobian.
    rng = np.random.default_rng(3)
    th, om = rng.uniform(-0.02, 0.02, 200), rng.uniform(-0.2, 0.2, 200)
    dp = rng.uniform(0.1, 0.2, 200)
    local = FIG5A.return_map(7.93, dp, th, om, derivative=True)
    remote = FIG5A.return_map(7.93, dp, th, om, derivative=True, client=client)
    assert_identical(local, remote)
    assert local.jacobian.shape == (200, 4, 4)


def test_lyapunov_basins_and_orbit_diagrams_are_bit_identical(client, small_chunks):
    speeds = np.linspace(1.515, 1.7162, 120)  # Figure 12's window
    for full in (False, True):
        local = FIG12.lyapunov(speeds, n_max=2000, full=full, progress=False)
        remote = FIG12.lyapunov(speeds, n_max=2000, full=full, progress=False, client=client)
        assert_identical(local, remote)
    assert np.any(local.chaotic) and not np.all(local.chaotic)
    grid = (np.linspace(1.55, 1.7, 12)[:, None], np.linspace(0.2, 0.9, 9))
    assert_identical(FIG12.basins(*grid, n_max=300), FIG12.basins(*grid, n_max=300, client=client))
    local = FIG12.orbit_diagram(speeds, transient=300, keep=40, progress=False)
    remote = FIG12.orbit_diagram(speeds, transient=300, keep=40, progress=False, client=client)
    assert same(local.points, remote.points) and same(local.status, remote.status)
    assert same(local.v, remote.v) and local.attrs == remote.attrs


def test_gravity_in_stance_sweeps_are_bit_identical(client, small_chunks):
    grav = slipfast.Hopper(slipfast.AirSpring(0.03839), eta0=0.17, beta=0.961)
    speeds = np.linspace(1.6, 1.697, 8)
    local = grav.lyapunov(speeds, n_max=60, full=True, stance="gravity", progress=False)
    remote = grav.lyapunov(
        speeds, n_max=60, full=True, stance="gravity", progress=False, client=client
    )
    assert_identical(local, remote)


def test_a_sheet_is_bit_identical(client):
    args = (slipfast.LinearSpring, 1.25, (0.3, 20.0), [0.1, 0.3, 0.5])
    kw = {"stance": "gravity-free", "gap_samples": 9, "seeds": 4, "progress": False}
    local = slipfast.sheet(*args, **kw)
    remote = slipfast.sheet(*args, **kw, client=client)
    assert len(remote.slices) == 3
    for a, b in zip(local.slices, remote.slices, strict=True):
        assert deep_same(a, b)
    for pick in ("saddle_nodes", "gap_onsets"):
        for x, y in zip(getattr(local, pick), getattr(remote, pick), strict=True):
            assert same(x, y)


def test_a_custom_law_of_python_functions_runs_when_it_pickles(client):
    k = 100.0
    law = slipfast.CustomSpring.from_callables(
        lambda e: 0.5 * k * (1.5 - e) ** 2, lambda e: -k * (1.5 - e), lambda e: k
    )
    hopper = slipfast.Hopper(law, eta0=1.5, beta=1.25)
    v, d = random_points(300, 4)
    assert_identical(hopper.return_map(v, d), hopper.return_map(v, d, client=client))
    # A function holding a lock does not pickle: refused with the reason, before submitting.
    lock = threading.Lock()

    def held(e, lock=lock):
        return 0.5 * k * (1.5 - e) ** 2

    bad = slipfast.Hopper(
        slipfast.CustomSpring.from_callables(held, lambda e: -k * (1.5 - e)), eta0=1.5, beta=1.25
    )
    with pytest.raises(slipfast.InvalidParameterError, match="cannot be sent to the cluster"):
        bad.return_map(np.full(10_000, 5.0), 0.3, client=client)


def test_chunks_are_sized_by_measured_cost():
    # 1 µs points, 10⁷ of them, over 4 threads: chunks of 0.2 s at least.
    assert _cluster.chunk_size(1e-6, 10_000_000, 4) == 625_000
    assert _cluster.chunk_size(1e-6, 100_000, 4) == 100_000  # all of a small batch in one
    assert _cluster.chunk_size(10.0, 50, 2) == 1  # a point of 10 s is its own chunk
    assert _cluster.chunk_size(1e-3, 10**7, 2) == 5000  # at most 5 s of work
    assert _cluster.join([(np.arange(2), 4), (np.arange(2, 5), 4)])[0].tolist() == [0, 1, 2, 3, 4]


# ---------------------------------------------------------------- clients and errors


def test_client_auto_uses_the_current_client(client):
    # Enough work that the pilot does not cover it all.
    speeds = np.linspace(1.55, 1.7, 60)
    local = FIG12.lyapunov(speeds, n_max=30_000, full=True, progress=False)
    with client.as_current(), distributed.get_task_stream(client) as stream:
        remote = FIG12.lyapunov(speeds, n_max=30_000, full=True, progress=False, client="auto")
    assert_identical(local, remote)
    assert len(stream.data) > 0  # it ran on the cluster


def test_bad_input_is_refused_before_anything_is_submitted(client):
    with distributed.get_task_stream(client) as stream:
        with pytest.raises(slipfast.InvalidParameterError, match="n_max"):
            FIG12.lyapunov(np.linspace(1.5, 1.7, 100), n_max=1, client=client)
        with pytest.raises(slipfast.InvalidParameterError, match="rtol"):
            FIG7.return_map(np.full(100, 5.0), 0.3, stance="gravity", rtol=-1.0, client=client)
        with pytest.raises(slipfast.InvalidParameterError, match="v must"):
            FIG7.return_map(np.array([5.0, -1.0]), 0.3, client=client)
        with pytest.raises(slipfast.InvalidParameterError, match="client must"):
            FIG7.return_map(np.full(3, 5.0), 0.3, client="tcp://nowhere:1")
        with pytest.raises(TypeError, match="client must"):
            FIG7.return_map(np.full(3, 5.0), 0.3, client=42)
    assert stream.data == []


def run_python(code: str, timeout: float = 120.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
        timeout=timeout,
    )  # fmt: skip


def test_client_auto_without_a_client_runs_here_and_without_dask_says_which_extra():
    proc = run_python(
        """
        import numpy as np, slipfast
        h = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
        a = h.return_map(np.full(5, 5.0), 0.3, client="auto")
        b = h.return_map(np.full(5, 5.0), 0.3)
        print(bool(np.array_equal(a.delta, b.delta)))
        """
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "True"
    proc = run_python(
        """
        import sys
        sys.modules["distributed"] = None   # as if dask.distributed were not installed
        import numpy as np, slipfast
        h = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
        print(h.return_map(np.full(5, 5.0), 0.3).delta[0] > 0)   # local calls need nothing
        try:
            h.lyapunov([1.6, 1.7], client="auto")
        except ImportError as e:
            print(e)
        from slipfast.distributed import local_cluster
        try:
            local_cluster()
        except ImportError as e:
            print(e)
        """
    )
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert lines[0] == "True"
    assert lines[1:] == ["client= needs dask.distributed, which is not installed: "
                         "pip install 'slipfast[distributed]'"] * 2  # fmt: skip


# ---------------------------------------------------------------- faults


def test_a_worker_killed_mid_sweep_changes_nothing():
    speeds = np.linspace(1.515, 1.7162, 400)
    local = FIG12.lyapunov(speeds, n_max=20_000, full=True, progress=False)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster, set_as_default=False) as c,
    ):
        c.wait_for_workers(2)
        out: list[object] = []
        worker = threading.Thread(
            target=lambda: out.append(
                FIG12.lyapunov(speeds, n_max=20_000, full=True, progress=False, client=c)
            )
        )
        start = time.perf_counter()
        worker.start()
        # Once chunks are running, kill one worker's process; its nanny starts another.
        while not any(c.processing().values()) and time.perf_counter() - start < 30:
            time.sleep(0.02)
        victim = next(a for a, tasks in c.processing().items() if tasks)
        pid = c.run(os.getpid, workers=[victim])[victim]
        os.kill(pid, signal.SIGKILL)
        worker.join(timeout=300)
        assert not worker.is_alive()
    assert len(out) == 1
    assert_identical(local, out[0])


CTRL_C = """
import json, os, signal, threading, time
import numpy as np, distributed, slipfast
h = slipfast.Hopper(slipfast.AirSpring(0.01839), eta0=0.173, beta=0.961)
if __name__ == "__main__":
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \\
            distributed.Client(cluster) as c:
        c.wait_for_workers(2)
        sent = []
        def interrupt():
            while not any(c.processing().values()):
                time.sleep(0.01)
            time.sleep(0.3)
            sent.append(time.perf_counter())
            os.kill(os.getpid(), signal.SIGINT)
        threading.Thread(target=interrupt, daemon=True).start()
        outcome = "returned"
        try:   # minutes of work
            h.lyapunov(np.linspace(1.5, 1.72, 4000), n_max=10**6, full=True, client=c,
                       progress=False)
        except KeyboardInterrupt:
            outcome = "interrupted"
        latency = time.perf_counter() - sent[0]
        time.sleep(0.5)
        queued = sum(len(t) for t in c.processing().values())
        print(json.dumps({"outcome": outcome, "latency": latency, "queued": queued}))
"""


def test_ctrl_c_cancels_the_clusters_tasks_and_returns_promptly(tmp_path: Path):
    script = tmp_path / "ctrl_c.py"
    script.write_text(CTRL_C)
    proc = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, timeout=180
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    got = json.loads(proc.stdout.strip().splitlines()[-1])
    assert got["outcome"] == "interrupted"
    assert got["latency"] < 2.0
    assert got["queued"] == 0  # the rest of the sweep was cancelled, not left to run


def test_many_python_threads_share_one_client(client, small_chunks):
    speeds = np.linspace(1.515, 1.7162, 48)
    local = FIG12.lyapunov(speeds, n_max=3000, full=True, progress=False)
    results: list[object] = []
    errors: list[BaseException] = []

    def one() -> None:
        try:
            results.append(
                FIG12.lyapunov(speeds, n_max=3000, full=True, progress=False, client=client)
            )
        except BaseException as err:  # reported below
            errors.append(err)

    threads = [threading.Thread(target=one) for _ in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not errors and len(results) == 6
    for r in results:
        assert_identical(local, r)


def test_progress_over_chunks_reaches_the_whole_sweep(client, small_chunks, monkeypatch):
    seen: list[int] = []

    def bar(progress, total, weight=1.0, unit="pt"):
        assert progress is True
        return lambda done: seen.append((done, total))

    monkeypatch.setattr(_cluster, "progress_callback", bar)
    FIG12.lyapunov(np.linspace(1.515, 1.7162, 100), n_max=500, progress=True, client=client)
    assert seen[-1] == (100, 100)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)  # it only moves forward
    assert len(seen) >= 3  # one step per chunk, not one at the end


# ---------------------------------------------------------------- dask arrays


def test_dask_arrays_give_dask_arrays_equal_to_the_eager_ones(client):
    v, d = random_points(5000, 5)
    vl, dl = da.from_array(v, chunks=1700), da.from_array(d, chunks=1700)
    lazy = FIG7.return_map(vl, dl, derivative=True)
    assert isinstance(lazy.delta, da.Array) and lazy.delta.chunks == vl.chunks
    eager = FIG7.return_map(v, d, derivative=True)
    for f in dataclasses.fields(eager):
        x = getattr(eager, f.name)
        if x is not None:
            assert same(x, getattr(lazy, f.name).compute()), f.name
    # Broadcasting a dask column against a row; the exact map's Jacobian per point.
    grid = FIG7.return_map(vl[:40, None], np.linspace(0.3, 1.0, 3), stance="gravity",
                           derivative=True)  # fmt: skip
    eager = FIG7.return_map(v[:40, None], np.linspace(0.3, 1.0, 3), stance="gravity",
                            derivative=True)  # fmt: skip
    assert grid.jacobian.shape == (40, 3, 2, 2)
    assert same(eager.jacobian, grid.jacobian.compute(scheduler="sync"))
    assert same(eager.status, grid.status.compute())
    sweep = FIG7.sweep_angle(vl, da.clip(dl, *FIG7.touchdown_range), derivative=True)
    assert all(isinstance(s, da.Array) for s in sweep)
    assert same(FIG7.sweep_angle(v, np.clip(d, *FIG7.touchdown_range), derivative=True)[1],
                sweep[1].compute())  # fmt: skip
    speeds = da.linspace(1.515, 1.7162, 60, chunks=25)
    lyap = FIG12.lyapunov(speeds, n_max=2000, full=True)
    assert isinstance(lyap.exponent, da.Array)
    eager_l = FIG12.lyapunov(speeds.compute(), n_max=2000, full=True, progress=False)
    assert same(eager_l.exponent, lyap.exponent.compute(scheduler=client))  # on the cluster too
    assert same(eager_l.iterations, lyap.iterations.compute())
    assert lyap.attrs == eager_l.attrs


def test_dask_inputs_are_checked_before_compute():
    with pytest.raises(slipfast.InvalidParameterError, match="rtol"):
        FIG7.return_map(da.ones(10) * 5, 0.3, stance="gravity", rtol=0.0)
    with pytest.raises(slipfast.InvalidParameterError, match="n_max"):
        FIG12.lyapunov(da.ones(10) * 1.6, n_max=1)


# ---------------------------------------------------------------- the atlas


def test_the_atlas_on_the_cluster_equals_the_local_one(client, monkeypatch):
    kw = {"beta": np.linspace(1.0, 1.3, 5), "v": np.linspace(4.0, 6.0, 7), "n_max": 300}
    local = slipfast.atlas(FIG7, **kw, progress=False)
    monkeypatch.setattr(_cluster, "chunk_size", lambda per_point, remaining, threads: 4)
    remote = slipfast.atlas(FIG7, **kw, progress=False, client=client)
    assert local.equals(remote) and local.attrs == remote.attrs
    assert local.gaits.dims == ("beta", "v")
    # Each cell is what the hopper's own calls give there.
    i, j = 3, 5
    h = FIG7.replace(beta=float(local.beta[i]))
    fps = h.fixed_points(float(local.v[j]))
    assert int(local.gaits[i, j]) == len(fps)
    k = len(fps)
    assert same(local.delta[i, j, :k].values, fps.delta)
    assert same(local.multiplier[i, j, :k].values, fps.multiplier)
    lyap = h.lyapunov(float(local.v[j]), delta0=0.5 * h.beta, n_max=300)
    assert float(local.exponent[i, j]) == lyap.exponent


def test_an_interrupted_atlas_resumes_where_it_stopped(tmp_path: Path, monkeypatch):
    kw = {"v": np.linspace(4.0, 6.0, 6), "k": np.geomspace(50.0, 200.0, 8), "n_max": 200}
    whole = slipfast.atlas(FIG7, **kw, progress=False)
    monkeypatch.setattr(_cluster, "chunk_size", lambda per_point, remaining, threads: 6)
    computed: list[tuple[slice, ...]] = []
    task = atlases.tile_task

    def counting(plan, tile):
        computed.append(tile)
        return task(plan, tile)

    monkeypatch.setattr(atlases, "tile_task", counting)
    write = atlases.Target.write
    written: list[int] = []

    def interrupting(self, i, tile, part):
        if len(written) == 3:
            raise KeyboardInterrupt
        write(self, i, tile, part)
        written.append(i)

    store = tmp_path / "atlas.zarr"
    monkeypatch.setattr(atlases.Target, "write", interrupting)
    with pytest.raises(KeyboardInterrupt):
        slipfast.atlas(FIG7, **kw, progress=False, n_threads=1, store=store)
    monkeypatch.setattr(atlases.Target, "write", write)
    computed.clear()
    resumed = slipfast.atlas(FIG7, **kw, progress=False, store=store)
    assert len(written) == 3
    # Tiles of one stiffness (and all 6 speeds): tile i is k[i]. Those written before the
    # interruption are not computed again; all the others are, once.
    again = sorted(t[0].start for t in computed)
    assert again == sorted(set(range(8)) - set(written))
    assert resumed.load().equals(whole)
    assert resumed.attrs == whole.attrs
    # Complete: read back, nothing computed.
    computed.clear()
    assert slipfast.atlas(FIG7, **kw, progress=False, store=store).load().equals(whole)
    assert computed == []
    # A store of another atlas is refused.
    with pytest.raises(slipfast.InvalidParameterError, match="another atlas"):
        slipfast.atlas(FIG7, **{**kw, "n_max": 201}, progress=False, store=store)


# ---------------------------------------------------------------- the command line


def slipfast_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "slipfast.cli", *args], capture_output=True, text=True, timeout=300
    )


def test_the_cli_runs_lyapunov_and_atlas_on_a_local_cluster():
    air = ["--spring", "air", "--c", "0.01839", "--eta0", "0.173", "--beta", "0.961"]
    common = ["lyapunov", *air, "--v-range", "1.515", "1.7162", "30", "--n-max", "3000"]
    here = slipfast_cli(*common, "--format", "csv")
    there = slipfast_cli(*common, "--format", "csv", "--workers", "2", "--no-progress")
    assert here.returncode == 0 and there.returncode == 0, there.stderr
    assert here.stdout == there.stdout
    assert "dashboard" in there.stderr and "2 worker processes" in there.stderr
    atlas = ["atlas", "--axis", "beta", "1.0", "1.3", "3", "--v", "4", "5", "--n-max", "200"]
    done = slipfast_cli(*atlas, "--format", "json", "--workers", "2", "--no-progress")
    assert done.returncode == 0, done.stderr
    rows = json.loads(done.stdout)
    ds = slipfast.atlas(FIG7, beta=np.linspace(1.0, 1.3, 3), v=[4.0, 5.0], n_max=200,
                        progress=False)  # fmt: skip
    assert [r["gaits"] for r in rows] == ds.gaits.values.ravel().tolist()
    assert same(np.array([r["exponent"] for r in rows]), ds.exponent.values.ravel())
    assert np.isfinite(ds.exponent.values).any()
    bad = slipfast_cli(*atlas, "--log", "beta", "--axis", "beta", "0", "1", "3")
    assert bad.returncode == 2 and "each axis once" in bad.stderr


# ---------------------------------------------------------------- mistakes and hostile input


def test_atlas_mistakes_are_refused_with_their_reason():
    err = slipfast.InvalidParameterError
    with pytest.raises(err, match="needs the speeds"):
        slipfast.atlas(FIG7, beta=[1.0, 1.1])
    with pytest.raises(err, match="axes must be among"):
        slipfast.atlas(FIG7, v=[5.0], kappa=[1.0])
    with pytest.raises(err, match="pitching"):
        slipfast.atlas(FIG5A, v=[7.9])
    with pytest.raises(err, match="needs v0"):
        slipfast.atlas(FIG7, v=[1.0], k_tilde=[10.0])
    with pytest.raises(err, match="beta must"):
        slipfast.atlas(FIG7, v=[5.0], beta=[1.0, 2.0])  # β = 2 is past π/2
    with pytest.raises(err, match="finite"):
        slipfast.atlas(FIG7, v=[5.0, np.nan])
    with pytest.raises(err, match="store="):
        slipfast.atlas(FIG7, v=np.linspace(3, 8, 10**5), beta=np.linspace(0.5, 1.5, 10**5))
    with pytest.raises(err, match="1e11"):
        slipfast.atlas(FIG7, v=np.linspace(3, 8, 10**6), beta=np.linspace(0.5, 1.5, 10**6))
    with pytest.raises(err, match="n_workers"):
        slipfast.distributed.local_cluster(10**6)
    with pytest.raises(TypeError, match="hopper must"):
        slipfast.atlas("hopper", v=[5.0])


def test_an_atlas_over_the_groups_is_the_unit_hoppers():
    unit = slipfast.Hopper.from_groups(k_tilde=10.0, g_tilde=0.2, beta=1.0)
    k = np.geomspace(5.0, 50.0, 4)
    ds = slipfast.atlas(unit, k_tilde=k, v=[1.0], n_max=300, progress=False)
    assert ds.gaits.dims == ("k_tilde", "v") and ds.k_tilde.attrs["units"] == "1"
    for i, kt in enumerate(k):
        fps = unit.replace(spring=slipfast.LinearSpring(float(kt))).fixed_points(1.0)
        assert int(ds.gaits[i, 0]) == len(fps)
        assert same(ds.delta[i, 0, : len(fps)].values, fps.delta)
    # The same from a dimensional hopper and v0: its unit hopper at v0.
    fig = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0)
    v0 = 5.0
    dims = slipfast.atlas(fig, k_tilde=k, v=[1.0], v0=v0, n_max=300, progress=False)
    base = fig.groups(v0).hopper()
    fps = base.replace(spring=slipfast.LinearSpring(float(k[2]))).fixed_points(1.0)
    assert same(dims.delta[2, 0, : len(fps)].values, fps.delta)

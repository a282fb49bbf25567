"""Running a sweep: serially, on local worker processes, or on a Dask cluster.

Every run is independent and deterministic, so the executors differ only in
where the runs happen and in what order they finish; the results, sorted by
run index, are the same (the tests compare a 2-worker Dask LocalCluster with
the serial run). Runs go to the workers in batches (:func:`batch_size`, at
most :data:`MAX_BATCH` runs: a task's round trip is paid once per batch), and
at most ``2 * workers`` batches are in flight at once, so an interrupted
sweep loses at most those runs: Ctrl-C stops submitting, cancels what has
not started, and keeps what has finished.
"""

from __future__ import annotations

import functools
import os
import sys
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from ..errors import ParameterError
from .designs import design_points
from .run import run_point
from .store import SweepStore


def default_workers():
    """The number of cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


@functools.lru_cache(maxsize=None)
def _progress_class():
    """tqdm without its monitor thread (imported on first use: tqdm is slow to import).

    The worker pool forks after the bar exists, and a lock that a thread holds
    at a fork stays held in the child (Python >= 3.12 warns of it)."""
    from tqdm import tqdm

    class SweepProgress(tqdm):
        monitor_interval = 0

    return SweepProgress


def _progress(total, quiet):
    return _progress_class()(total=total, disable=quiet, file=sys.stderr, unit="run",
                             smoothing=0.1, desc="sweep")


def _serial(pending, scenario, spec, store, bar):
    for run, point in pending:
        store.append(run, point, run_point(scenario, spec.options, point))
        bar.update()


MAX_BATCH = 32
"""Most runs sent to a worker in one task. A task costs a round trip (pickling
the scenario, a process or network hop: about 0.3-1 ms, a sizeable part of a
3-5 ms summary run); a batch pays it once."""


def batch_size(pending, workers):
    """Runs per task: enough tasks for every worker to stay busy (eight each), at
    most :data:`MAX_BATCH`."""
    return max(1, min(MAX_BATCH, pending // (8 * workers)))


def run_batch(scenario, options, points):
    """:func:`~galerkin.sweep.run.run_point` of each of ``points``, in order (one task)."""
    return [run_point(scenario, options, point) for point in points]


def _windowed(submit, pending, scenario, spec, store, bar, window, wait_first, size=1):
    """Keep ``window`` tasks of ``size`` runs in flight through ``submit``; record
    each run as its task ends (so at most ``window * size`` runs are in flight)."""
    batches = (pending[i:i + size] for i in range(0, len(pending), size))
    in_flight = {}

    def collect(futures):
        for future in futures:
            batch = in_flight.pop(future)
            for (run, point), row in zip(batch, future.result()):
                store.append(run, point, row)
            bar.update(len(batch))

    try:
        for batch in batches:
            task = submit(run_batch, scenario, spec.options, [point for _, point in batch])
            in_flight[task] = batch
            while len(in_flight) >= window:
                collect(wait_first(list(in_flight)))
        while in_flight:
            collect(wait_first(list(in_flight)))
    finally:
        for future in in_flight:
            future.cancel()


def _processes(pending, scenario, spec, store, bar, workers):
    import multiprocessing

    # fork starts workers in milliseconds; each run limits BLAS to one thread itself
    context = multiprocessing.get_context("fork" if sys.platform == "linux" else "spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        _windowed(pool.submit, pending, scenario, spec, store, bar, 2 * workers,
                  lambda futures: wait(futures, return_when=FIRST_COMPLETED).done,
                  batch_size(len(pending), workers))


def _dask(pending, scenario, spec, store, bar, address):
    try:
        from distributed import Client, wait as dask_wait
    except ImportError:
        raise ParameterError("--dask", address, "an installed Dask distributed "
                             "(pip install 'halfcar[dask]')") from None
    client = address if isinstance(address, Client) else Client(address)
    try:
        threads = max(1, sum(client.nthreads().values()))
        _windowed(lambda f, *a: client.submit(f, *a, pure=False), pending, scenario, spec,
                  store, bar, 2 * threads,
                  lambda futures: dask_wait(futures, return_when="FIRST_COMPLETED").done,
                  batch_size(len(pending), threads))
    finally:
        if not isinstance(address, Client):
            client.close()


def run_sweep(spec, directory, workers=None, dask=None, quiet=False):
    """Run every run of ``spec`` not yet in ``directory``; return the store's rows.

    Parameters
    ----------
    spec : SweepSpec
    directory : path
        Results directory (:mod:`galerkin.sweep.store`); resumed if it holds
        this sweep already.
    workers : int, optional
        Local worker processes (default: the cores available; 1 runs in this
        process).
    dask : str or distributed.Client, optional
        Scheduler address (or a client) of a Dask cluster; overrides ``workers``.
    quiet : bool
        No progress bar.

    Returns
    -------
    list of dict
        Every row, sorted by run index.
    """
    workers = default_workers() if workers is None else workers
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError("--workers", workers, "a positive integer")
    points = design_points(spec).values
    scenario = spec.scenario()
    with SweepStore(directory, spec) as store:
        done = store.done()
        pending = [(run, point) for run, point in enumerate(points) if run not in done]
        with _progress(len(pending), quiet) as bar:
            if dask is not None:
                _dask(pending, scenario, spec, store, bar, dask)
            elif workers == 1 or len(pending) <= 1:
                _serial(pending, scenario, spec, store, bar)
            else:
                _processes(pending, scenario, spec, store, bar, workers)
        return store.sorted_rows()


def write_sweep_outputs(directory, spec, rows, analyse=False):
    """Figures (and with ``analyse`` the sensitivity indices) of a finished sweep.

    Returns
    -------
    list of Path
        The files written.
    """
    from pathlib import Path

    from matplotlib.figure import Figure

    from ..output import save_figure, write_json
    from .analysis import draw_map, draw_one_parameter, draw_sensitivity, sensitivity

    directory = Path(directory)
    written = []
    if len(spec.parameters) == 1:
        figure = Figure(figsize=(7.0, 7.0))
        draw_one_parameter(figure, spec, rows)
        written.append(save_figure(figure, directory / "sweep.png"))
    elif len(spec.parameters) == 2 and spec.design == "grid":
        figure = Figure(figsize=(11.0, 4.5))
        draw_map(figure, spec, rows)
        written.append(save_figure(figure, directory / "contact_loss_map.png"))
    if analyse:
        indices = sensitivity(spec, rows)
        written.append(directory / "sensitivity.json")
        write_json(written[-1], {"design": spec.design, "indices": indices,
                                 "ranges": {p.name: [p.low, p.high] for p in spec.parameters}})
        figure = Figure(figsize=(12.0, 4.0))
        draw_sensitivity(figure, spec, indices)
        written.append(save_figure(figure, directory / "sensitivity.png"))
    return written

"""What a run will hold in memory at its peak, before it starts: :func:`estimate_memory`
and the memory guard.

The dense matrices of the large models dominate: a sine basis of ``N``
modes is ``N x N`` per matrix (200 MB at ``N = 5000``), and the event
integrator's modal form of one contact state (the coupled system's
eigenvectors, its propagators) is a few tens of such matrices; every further
contact state the run enters adds its own. So the estimate counts
``8 n^2``-byte matrices (``n`` the road's coordinates; ``m``, ``f + 7`` or ``f + 9``, for the
augmented matrices of ``propagation="expm"``), phase by phase, with counts
measured on the development machine (:data:`MEMORY_CONSTANTS`), plus the
output histories (:func:`history_bytes`) and the process itself
(``baseline``: Python, numpy, scipy and this package loaded):

``"baseline"``
    the process before the run;
``"stability"``
    the eigenvalue guard: the structured method on a dense road, the road's
    own modes (a dense ``n x n`` eigen-decomposition) on a sparse one;
``"integrator"``
    the integrator's matrices (:meth:`galerkin.integrators.Integrator.estimate_memory`),
    for every contact state the run can reach (the worst case: which states a
    run enters is known only after it);
``"history"``
    the recorder's arrays.

The parts are summed: a peak is at most their sum, and a guard should err
towards refusing (the opt-in says how to run anyway). Measured peaks against
the estimate: ``benchmarks/memory_calibration.py`` (its results in
``benchmarks/results/memory_calibration.json``; docs/architecture.md section 6).

The guard (:func:`check_run_memory`) refuses a run whose estimate exceeds
the memory available now (:func:`available_memory`: Linux's ``MemAvailable``, or the
process's memory cgroup's headroom if less)
with :class:`LargeRunError` unless ``allow_large=True`` (``--allow-large``).

>>> from galerkin import paper_scenario
>>> from galerkin.integrators import METHODS
>>> from galerkin.road_models import build_road
>>> from galerkin.system import CoupledSystem
>>> scenario = paper_scenario()
>>> system = CoupledSystem(scenario, build_road(scenario, "galerkin", basis="full", modes=5000))
>>> estimate = estimate_memory(system, METHODS["event"])
>>> 10 < estimate.total / 2**30 < 25              # GiB: the modal forms of four states
True
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass, field

from .cost import DENSE_EIGEN_LIMIT, RunSizes
from .errors import ParameterError

MEMORY_CONSTANTS = {
    "baseline_bytes": 110 * 2**20,
    "qr_per_f2": 6.0,
    "structured_per_n2": 12.0,
    "road_modes_per_n2": 8.0,
    "modal_first_per_n2": 24.0,
    "modal_state_per_n2": 17.0,
    "expm_state_per_m2": 20.0,
    "implicit_per_d2": 4.0,
    "paper_per_d2": 24.0,
    "sparse_per_n": 400.0,
}
"""Counts of float64 matrices (``*_per_x2``: of ``x^2`` doubles; ``sparse_per_n``: doubles
per coordinate of a sparse road) each phase holds at its peak, and the process's own
bytes; from ``benchmarks/memory_calibration.py`` on the development machine (rerun it
when an integrator's working arrays change)."""

MEMORY_PARTS = ("baseline", "stability", "integrator", "history")
"""The parts of :attr:`MemoryEstimate.parts`, in order."""

DOUBLE = 8
"""Bytes of one float64."""


class LargeRunError(ParameterError):
    """A run whose estimated peak memory exceeds the memory available, refused.

    A :class:`~galerkin.errors.ParameterError` (the CLI exits 2): it names the
    input that makes the run large - the road model's size, or
    ``run.duration`` when the histories are most of it - with the estimate, the
    memory available and the opt-in, ``allow_large=True`` (``--allow-large``).

    Attributes
    ----------
    estimate : MemoryEstimate
    available : int
        Bytes available when the run was refused.
    """

    def __init__(self, name, value, estimate, available, allowed):
        self.estimate = estimate
        self.available = available
        super().__init__(name, value, allowed)


@dataclass(frozen=True)
class MemoryEstimate:
    """Estimated peak memory of one run, bytes, by part (:data:`MEMORY_PARTS`).

    Attributes
    ----------
    parts : dict
        ``{part: bytes}``.
    sizes : dict
        What the estimate was made from.
    """

    parts: dict = field(default_factory=dict)
    sizes: dict = field(default_factory=dict)

    @property
    def total(self):
        """The whole run's peak, bytes."""
        return int(sum(self.parts.values()))

    def text(self):
        """``estimated 14 GiB at its peak (integrator 13 GiB, ...)`` for messages."""
        parts = ", ".join(f"{name} {format_bytes(value)}" for name, value in self.parts.items()
                          if value >= 0.05 * self.total)
        return f"estimated {format_bytes(self.total)} at its peak ({parts})"

    def record(self):
        """The JSON-ready record (the calibration's, a refusal's)."""
        return {"estimated_bytes": self.total, "parts_bytes": dict(self.parts),
                "sizes": dict(self.sizes)}


def format_bytes(count):
    """``count`` bytes in words: ``'120 MiB'``, ``'14.2 GiB'``.

    >>> format_bytes(3 * 2**30), format_bytes(5 * 2**20), format_bytes(900)
    ('3 GiB', '5 MiB', '900 B')
    """
    for unit, scale in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if count >= scale:
            return f"{count / scale:.3g} {unit}"
    return f"{int(count)} B"


AUTO_FULL_HISTORY_SIZE = 64
"""Systems up to this many coordinates keep every coordinate's history (a larger one
keeps the vehicle's four: the road's histories grow with its size)."""


def history_bytes(system, full_history):
    """Bytes the output histories of a run take (the recorder's arrays and road samples)."""
    samples = system.scenario.run.sample_count
    if full_history is None:
        full_history = system.size <= AUTO_FULL_HISTORY_SIZE
    stored = system.size if full_history else 4
    # q, q', q'' (stored each), Qbar, w, dz (2 each), road samples (6, twice), state (int8)
    return samples * (DOUBLE * (3 * stored + 6 + 12) + 2)


def stability_bytes(system, constants=MEMORY_CONSTANTS, method="auto"):
    """Bytes the eigenvalue guard holds at its peak (module docstring); ``method`` as
    :func:`galerkin.stability.stability` takes it (``"dense"``: QR at any size)."""
    n = system.size - 4
    first = 2 * system.size
    if n == 0 or first <= DENSE_EIGEN_LIMIT or method == "dense":
        return int(DOUBLE * constants["qr_per_f2"] * first**2)
    if system.road.is_sparse:
        return int(DOUBLE * constants["road_modes_per_n2"] * n**2)
    return int(DOUBLE * constants["structured_per_n2"] * n**2)


def analysis_memory(system, method="auto", constants=MEMORY_CONSTANTS):
    """Estimated peak memory of a stability analysis alone
    (:func:`galerkin.stability.stability`): the process and the eigen-solver's part.

    >>> from galerkin import paper_scenario
    >>> from galerkin.road_models import build_road
    >>> from galerkin.system import CoupledSystem
    >>> scenario = paper_scenario()
    >>> system = CoupledSystem(scenario, build_road(scenario, "galerkin"))
    >>> estimate = analysis_memory(system)
    >>> estimate.parts["integrator"], estimate.parts["history"], estimate.total > 100 * 2**20
    (0, 0, True)
    """
    parts = dict.fromkeys(MEMORY_PARTS, 0)
    parts["baseline"] = int(constants["baseline_bytes"])
    parts["stability"] = stability_bytes(system, constants, method)
    return MemoryEstimate(parts=parts, sizes={"road_coordinates": system.size - 4,
                                              "states": len(system.states), "method": method})


def estimate_memory(system, integrator, options=None, check_stability=True, full_history=None,
                    summary_only=False, states=None, constants=MEMORY_CONSTANTS):
    """Estimated peak memory of a run of ``system`` by ``integrator``, bytes.

    Parameters
    ----------
    system : CoupledSystem
    integrator : type
        An :class:`~galerkin.integrators.Integrator` subclass; the one that runs
        on ``system`` (:meth:`~galerkin.integrators.Integrator.for_system`) is counted.
    options : dict, optional
        The integrator's options as given.
    check_stability : bool
    full_history : bool or None
        As :func:`galerkin.simulate` takes it.
    summary_only : bool
        ``record="summary"``: no histories, if the integrator records summaries
        (``records_summary``; the others run in full and reduce the result).
    states : int, optional
        Contact states to count; default every reachable one (the guard's worst
        case). The calibration passes the count a measured run entered.
    constants : dict
        :data:`MEMORY_CONSTANTS` or a fit of them.

    Returns
    -------
    MemoryEstimate
    """
    if not callable(getattr(integrator, "for_system", None)):
        raise ParameterError("integrator", integrator,
                             "an Integrator subclass (galerkin.integrators.METHODS[name])")
    integrator = integrator.for_system(system)
    sizes = RunSizes.of(system)
    if states is not None:
        sizes = dataclasses.replace(sizes, states=int(states))
    parts = dict.fromkeys(MEMORY_PARTS, 0)
    parts["baseline"] = int(constants["baseline_bytes"])
    if check_stability:
        parts["stability"] = stability_bytes(system, constants)
    parts["integrator"] = int(integrator.estimate_memory(system, dict(options or {}), sizes,
                                                         constants))
    if not (summary_only and integrator.records_summary):  # the others reduce a full run
        parts["history"] = int(history_bytes(system, full_history))
    record = {"road_coordinates": sizes.road_coordinates, "states": sizes.states,
              "output_steps": sizes.output_steps, "integrator": integrator.name}
    return MemoryEstimate(parts=parts, sizes=record)


def _kernel_text(path):
    """The text of a small kernel file (``/proc``, ``/sys``), or None."""
    try:
        with open(path, "rb") as handle:
            return handle.read(1 << 16).decode("ascii", "replace")
    except OSError:
        return None


def _system_available():
    text = _kernel_text("/proc/meminfo")
    for line in (text or "").splitlines():
        if line.startswith("MemAvailable:"):
            try:
                return int(line.split()[1]) * 1024
            except (ValueError, IndexError):
                break
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_AVPHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not POSIX
        return None


UNLIMITED = 2**60
"""A cgroup limit at or above this many bytes is no limit (the kernel writes ``max`` or
about 2^63)."""


def cgroup_headroom(cgroups=None, root="/sys/fs/cgroup"):
    """Bytes this process's memory cgroup still allows (its limit less its usage), or
    None when it sets no limit: a container's or a batch job's share of the machine,
    which ``MemAvailable`` does not see.

    ``cgroups`` is the text of ``/proc/self/cgroup`` (read if None); ``root`` where the
    cgroup file systems are mounted. Version 2 (``0::/path``: ``memory.max``,
    ``memory.current``) and version 1 (``N:memory:/path``: ``memory.limit_in_bytes``,
    ``memory.usage_in_bytes``).
    """
    cgroups = _kernel_text("/proc/self/cgroup") if cgroups is None else cgroups
    for line in (cgroups or "").splitlines():
        parts = line.split(":", 2)
        if len(parts) != 3:
            continue
        if parts[0] == "0" and parts[1] == "":
            files = (f"{root}{parts[2]}/memory.max", f"{root}{parts[2]}/memory.current")
        elif "memory" in parts[1].split(","):
            base = f"{root}/memory{parts[2]}"
            files = (f"{base}/memory.limit_in_bytes", f"{base}/memory.usage_in_bytes")
        else:
            continue
        limit, usage = (_kernel_text(path) for path in files)
        try:
            limit, usage = int(limit), int(usage)
        except (TypeError, ValueError):  # "max", absent
            continue
        if limit < UNLIMITED:
            return max(limit - usage, 0)
    return None


def available_memory():
    """Bytes of memory available to a new allocation now: Linux's ``MemAvailable``
    (free memory and what the kernel can reclaim; else the free physical pages), or
    what the process's memory cgroup still allows (:func:`cgroup_headroom`) if less;
    None if unknown (the guard then does not refuse)."""
    available = _system_available()
    headroom = cgroup_headroom()
    if headroom is None:
        return available
    return headroom if available is None else min(available, headroom)


def peak_resident_memory():
    """This process's peak resident memory so far, bytes (Linux's ``VmHWM``), or None
    where the kernel does not say. Unlike ``ru_maxrss`` it counts only the process's
    own memory, not that of the parent it was forked from: what the calibration
    (``benchmarks/memory_calibration.py``) and its test measure in a fresh process."""
    try:
        with open("/proc/self/status", "rb") as handle:
            text = handle.read(1 << 16).decode("ascii", "replace")
    except OSError:
        return None
    for line in text.splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) * 1024
    return None


def check_run_memory(estimate, scenario, size_name, size, available=None, allow_large=False):
    """Raise :class:`LargeRunError` if ``estimate`` exceeds the memory ``available``
    (default: :func:`available_memory` now), unless ``allow_large``.

    The error blames ``run.duration`` (or ``run.time_step``, whichever is further
    from its default) when the histories are the largest part, else the road
    model's size option ``size_name`` (value ``size``), or ``road`` if it has none.
    """
    if allow_large:
        return
    available = available_memory() if available is None else available
    if available is None or estimate.total <= available:
        return
    opt_in = "or allow_large=True (--allow-large) to run it anyway"
    what = (f"a run that fits in the memory available ({format_bytes(available)}): this one "
            f"is {estimate.text()}")
    parts = estimate.parts
    if parts["history"] >= max(parts["integrator"], parts["stability"]):
        run = scenario.run
        name = "run.duration" if run.distance_from_default("duration") >= \
            run.distance_from_default("time_step") else "run.time_step"
        raise LargeRunError(name, getattr(run, name.split(".")[1]), estimate, available,
                            f"{what}; use a longer run.time_step, a shorter run.duration or "
                            f"full_history=False (the road's histories), {opt_in}")
    if size_name is None:
        size_name, size = "road", estimate.sizes.get("road_coordinates")
    raise LargeRunError(size_name, size, estimate, available,
                        f"{what}; make {size_name} smaller, {opt_in}")


__all__ = ["AUTO_FULL_HISTORY_SIZE", "MEMORY_CONSTANTS", "MEMORY_PARTS", "MemoryEstimate",
           "LargeRunError", "estimate_memory", "analysis_memory", "history_bytes",
           "stability_bytes", "available_memory", "check_run_memory", "format_bytes",
           "peak_resident_memory", "cgroup_headroom"]

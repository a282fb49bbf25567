"""Study 3: the complete-basis Galerkin road against the finite-element road.

The same vehicle on the same road beam, discretised two independent ways:
the sine series with the complete basis ``sin(n pi y / L)`` (growing ``N``,
:mod:`galerkin.road_models.sine`) and cubic-Hermite finite elements
(growing element count ``E``, :mod:`fem_reference`). For the linear,
always-in-contact problem the complete sine series is an exact modal
decomposition of the beam, so both must converge to the same solution
(docs/model.md §3); with unilateral tyres only the switch instants can separate
them. The study measures how close they get, finds what limits the
agreement, and quantifies the paper's odd-basis defect (docs/model.md §2.1)
against both.

Two integrators are involved and must be kept apart:

* ``event`` - exact propagation between located events, used for the
  Galerkin road (its modes up to ``N = 100``, 5e4 rad/s, are propagated
  exactly);
* ``event-implicit`` - generalized-alpha at the output step ``dt = 1e-4 s``
  (or ``dt / substeps``) with located switches, which the FE road needs
  (its spurious modes reach 1e6 rad/s). The Galerkin road is also run with
  it (``N = 200``) so that FE-versus-Galerkin differences can be split into
  a spatial part (same integrator) and a temporal part (same road).

Everything reported is computed here; nothing is typed in. ``quick=True``
shortens the run to 1.2 s (every contact switch of the paper's example lies
in 0.68-1.14 s) and uses fewer levels.

Layout: :func:`_study` first measures (one function per measurement, each
returning a small record: :class:`Eigenvalues`, :class:`LevelRuns`,
:class:`Bonded`, :class:`Limits`, ...; every simulation goes through one
:class:`~verification.runs.Runner`, so each runs once), then assembles the
report's sections (``_*_section``), merged in report order by
:func:`~verification.study.merge_sections`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
import scipy.linalg as la

from galerkin.road_models.sine import galerkin_road
from galerkin.road_profile import WHEELS
from galerkin.scenario import paper_scenario
from galerkin.static import static_state
from galerkin.system import CoupledSystem
from galerkin.threads import single_threaded_blas
from fem_reference.road_model_fem import fem_road

from .convergence import fitted_order
from .references import beam_frequencies
from .runs import Run, Runner
from .study import Check, Figure, Section, Table, merge_sections

QUICK_DURATION = 1.2
"""s; every contact switch of the paper's example lies in 0.68-1.14 s."""

EVENT_WINDOW = (0.45, 1.2)
"""s; tyre-force RMS differences are taken over this window (bump edges,
all separations and landings), the same in the quick and the full study."""

SHORT_SEPARATION = 1e-3
"""s; a separation shorter than this counts as "short" (spurious chatter)."""

ALPHA_MODES = 200
"""Complete-basis Galerkin size run with the FE road's integrator. With
``rho_inf = 0.9`` its contact-loss times are converged in ``N`` to ~1e-9 s
(measured: N = 100, 200, 400 agree to 1e-9 s), because the unresolved modes
are numerically damped anyway."""

GALERKIN_FINEST = 100
"""Finest complete-basis Galerkin level propagated exactly in the full study
(80 in the quick one). The cost grows like ``N^3`` times the substeps, which
grow like ``N^2``: 5 s take ~5 s at N = 100, ~25 s at N = 160, >2 min at
N = 200."""

STATIC_REFERENCE_MODES = 500
"""Complete sine series for the static reference (static truncation error
below 1e-13 m at this N)."""

@dataclass(frozen=True)
class Levels:
    """The discretisation levels of one version of the study (quick or full).

    Attributes
    ----------
    duration : float
        Length of the runs, s.
    galerkin : tuple of int
        Complete-basis sizes ``N``, exact propagation; the last is the reference.
    odd : tuple of int
        Sizes ``N`` of the paper's odd basis, exact propagation.
    fem_rho : dict
        ``{rho_inf: element counts}``: FE road under generalized-alpha at ``dt``.
    bonded_fem : tuple of int
        Element counts run with separation off and ``rho_inf = 1``.
    bonded_fem_damped : tuple of int
        Element counts run with separation off and ``rho_inf = 0.9``.
    substep_fem : tuple of (int, int)
        ``(elements, substeps)``: FE runs (``rho_inf = 0.9``) at ``dt / substeps``,
        :data:`QUICK_DURATION` long.
    stability_scan : tuple of int
        Further element counts whose eigenvalues are computed (not run).
    """

    duration: float
    galerkin: tuple
    odd: tuple
    fem_rho: dict
    bonded_fem: tuple
    bonded_fem_damped: tuple
    substep_fem: tuple
    stability_scan: tuple

    @property
    def fem_levels(self):
        """Every element count run with separation on, ascending (list)."""
        return sorted({e for levels in self.fem_rho.values() for e in levels})

    def as_data(self):
        """JSON-ready: the fields in order, the keys of ``fem_rho`` as text."""
        data = {}
        for item in fields(self):
            value = getattr(self, item.name)
            data[item.name] = ({str(a): b for a, b in value.items()}
                               if isinstance(value, dict) else value)
        return data


LEVELS = {
    True: Levels(  # quick
        duration=QUICK_DURATION,
        galerkin=(20, 40, 80),
        odd=(5,),
        fem_rho={1.0: (16, 128), 0.9: (16, 32, 64, 128, 256)},
        bonded_fem=(32, 64, 128, 256),
        bonded_fem_damped=(),
        substep_fem=((128, 4),),
        stability_scan=()),
    False: Levels(  # full
        duration=5.0,
        galerkin=(12, 25, 50, GALERKIN_FINEST),
        odd=(5, 50),
        fem_rho={1.0: (16, 32, 64, 128, 256), 0.9: (16, 32, 64, 128, 256),
                 0.8: (128, 256)},
        bonded_fem=(16, 32, 64, 128, 256),
        bonded_fem_damped=(128,),
        substep_fem=((128, 4), (256, 4)),
        stability_scan=tuple(range(16, 129, 8))),
}
"""The levels of the quick (``True``) and the full (``False``) study."""

FEM_FINEST = 256
"""Finest FE level (both studies)."""

FEM_RHO1_PROBE = 128
"""FE level whose undamped (rho_inf = 1) run is shown in the zoom figure."""

FIGURE_WINDOW = (0.45, 1.2)
"""s; the time window of the road-deflection and tyre-force figures."""


# --------------------------------------------------------------------------
# runs
# --------------------------------------------------------------------------
RUN_OPTIONS = dict(full_history=False, tyre_reading="centre", check_stability=False)
"""Options of every run. The study computes every level's eigenvalues itself
(:func:`max_real_part`) and integrates the unstable meshes on purpose, so
simulate's stability guard is off."""


@dataclass(frozen=True)
class Setting:
    """What every part of the study shares.

    Attributes
    ----------
    levels : Levels
    scenario : galerkin.scenario.Scenario
        The paper's example (its duration is replaced per run).
    runner : verification.runs.Runner
        Simulates each run once.
    """

    levels: Levels
    scenario: object
    runner: Runner

    @property
    def time_step(self):
        """The output step ``dt``, s."""
        return self.scenario.run.time_step

    @property
    def finest_modes(self):
        """``N`` of the complete-basis reference (exact propagation)."""
        return self.levels.galerkin[-1]

    @property
    def second_finest_modes(self):
        """``N`` of the complete-basis level below the reference."""
        return self.levels.galerkin[-2]

    def _run(self, duration, road, **options):
        scenario = self.scenario.replace(
            duration=self.levels.duration if duration is None else duration)
        return Run.of(scenario, road, **options, **RUN_OPTIONS)

    def galerkin(self, modes, basis="full", separation=True, duration=None):
        """Sine-series road, ``modes`` functions of ``basis``, exact propagation."""
        return self._run(duration, "galerkin", modes=modes, basis=basis, integrator="event",
                         separation=separation)

    def galerkin_alpha(self, modes, rho, separation=True, substeps=1, duration=None):
        """Complete-basis sine road under generalized-alpha (``rho_inf = rho``)."""
        return self._run(duration, "galerkin", modes=modes, basis="full",
                         integrator="event-implicit", spectral_radius=rho,
                         substeps=substeps, separation=separation)

    def fem(self, elements, rho, separation=True, substeps=1, duration=None):
        """FE road of ``elements`` elements under generalized-alpha (``rho_inf = rho``)."""
        return self._run(duration, "fem", elements=elements, integrator="event-implicit",
                         spectral_radius=rho, substeps=substeps, separation=separation)

    def result(self, run):
        """The result of ``run`` (simulated once)."""
        return self.runner(run)


def run_label(run):
    """How the tables name a run, e.g. ``"FEM E=128 alpha rho=0.9 dt/4"``."""
    if run.road == "fem":
        text = f"FEM E={run.option('elements')} alpha rho={run.option('spectral_radius'):g}"
    else:
        text = f"Galerkin {run.option('basis')} N={run.option('modes')}"
        text += (" exact" if run.option("integrator") == "event"
                 else f" alpha rho={run.option('spectral_radius'):g}")
    substeps = run.option("substeps", 1)
    if substeps != 1:
        text += f" dt/{substeps}"
    return text


@dataclass(frozen=True)
class References:
    """The separation-on runs that the comparisons are made against.

    Attributes
    ----------
    galerkin : SimulationResult
        Complete basis at the finest ``N``, exact propagation.
    fem : SimulationResult
        FE road, :data:`FEM_FINEST` elements, ``rho_inf = 0.9``.
    alpha : SimulationResult
        Complete basis, :data:`ALPHA_MODES` functions, the FE road's
        integrator (generalized-alpha, ``rho_inf = 0.9``).
    alpha_undamped : SimulationResult
        The same with ``rho_inf = 1``.
    galerkin_label, fem_label : str
        Table names of the first two.
    """

    galerkin: object
    fem: object
    alpha: object
    alpha_undamped: object
    galerkin_label: str
    fem_label: str


def _references(setting):
    galerkin_run = setting.galerkin(setting.finest_modes)
    fem_run = setting.fem(FEM_FINEST, 0.9)
    return References(galerkin=setting.result(galerkin_run), fem=setting.result(fem_run),
                      alpha=setting.result(setting.galerkin_alpha(ALPHA_MODES, 0.9)),
                      alpha_undamped=setting.result(setting.galerkin_alpha(ALPHA_MODES, 1.0)),
                      galerkin_label=run_label(galerkin_run), fem_label=run_label(fem_run))


# --------------------------------------------------------------------------
# measures
# --------------------------------------------------------------------------
def _common(a, b):
    return min(a.times.size, b.times.size)


def _window(result, window=EVENT_WINDOW):
    t = result.times
    return (t >= window[0]) & (t <= window[1])


def short_separations(result, limit=SHORT_SEPARATION):
    """Number of separation intervals shorter than ``limit`` seconds."""
    return int(sum(1 for wheel in result.separation_intervals for a, b in wheel if b - a < limit))


def tyre_force_rms_difference(a, b, window=EVENT_WINDOW):
    """RMS of ``F_a - F_b`` over ``window`` per wheel, N."""
    k = _common(a, b)
    mask = _window(a, window)[:k]
    diff = a.tyre_forces[:k][mask] - b.tyre_forces[:k][mask]
    return np.sqrt(np.mean(diff ** 2, axis=0))


def vehicle_difference(a, b, reference):
    """Largest vehicle-coordinate difference, relative per coordinate.

    ``max_i max_t |q_a,i - q_b,i| / max_t |q_ref,i - q_ref,i(0)|`` over the
    four vehicle coordinates (dimensionless).
    """
    k = _common(a, b)
    scale = np.abs(reference.coordinates[:, :4] - reference.coordinates[0, :4]).max(axis=0)
    return float((np.abs(a.coordinates[:k, :4] - b.coordinates[:k, :4]).max(axis=0) / scale).max())


def verifying_difference(a, b, window=None):
    """``(max |dQbar|, max |k_L d(dz)|)`` over both wheels (N), optionally in a time window.

    The first is the whole difference of the verifying values, the second
    its tyre-spring part; the rest, ``c_L d(dz')``, is the tyre damper's.
    """
    k = _common(a, b)
    mask = np.ones(k, bool) if window is None else _window(a, window)[:k]
    dq = np.abs(a.verifying_values[:k] - b.verifying_values[:k])[mask]
    spring = a.scenario.vehicle.tyre_stiffness * np.abs(
        a.tyre_deflection[:k] - b.tyre_deflection[:k])[mask]
    if not dq.size:
        return 0.0, 0.0
    return float(dq.max()), float(spring.max())


def wheel_deflection_difference(result):
    """``max_t |w(y_D1) - w(y_D2)|``, m, the road under left minus under right."""
    return float(np.abs(result.road_deflection[:, 0] - result.road_deflection[:, 1]).max())


def loss_times(result):
    return np.array([result.contact_loss_time[w] for w in WHEELS])


def max_real_part(road, scenario, state=(1, 1), tyre_reading="centre"):
    """Largest real part (1/s) of the coupled first-order system's eigenvalues.

    Dense: ``A = [[0, I], [-M^-1 K(s), -M^-1 C(s)]]`` for contact state ``s``
    (computed here, independently of :mod:`galerkin.stability`).
    Returns ``(max Re lambda, |lambda| of that eigenvalue)``.
    """
    system = CoupledSystem(scenario, road, tyre_reading=tyre_reading)
    damping, stiffness = system.operators(state)
    mass = system.mass
    if hasattr(mass, "toarray"):
        mass, damping, stiffness = mass.toarray(), damping.toarray(), stiffness.toarray()
    n = mass.shape[0]
    matrix = np.zeros((2 * n, 2 * n))
    matrix[:n, n:] = np.eye(n)
    matrix[n:, :n] = -la.solve(mass, stiffness)
    matrix[n:, n:] = -la.solve(mass, damping)
    values = la.eigvals(matrix)
    i = int(np.argmax(values.real))
    return float(values.real[i]), float(abs(values[i]))


def road_frequency_range(road):
    """Largest natural frequency of the road alone (rad/s)."""
    mass, stiffness = road.mass, road.stiffness
    if hasattr(mass, "toarray"):
        mass, stiffness = mass.toarray(), stiffness.toarray()
    return float(np.sqrt(la.eigh(stiffness, mass, eigvals_only=True).max()))


def alpha_decay_rate(rho, omega, sigma, step, span=1.0, window=64):
    """Decay rate (1/s) of a mode's free vibration under generalized-alpha.

    Mode ``x'' + 2 sigma x' + omega^2 x = 0`` (``sigma`` 1/s, ``omega``
    rad/s), step ``step`` s, Chung-Hulbert parameters for ``rho_inf = rho``
    as in :mod:`galerkin.integrators.implicit`. The free vibration from
    ``x = 1, x' = 0`` (consistent ``x''``) is propagated with the method's
    amplification matrix, formed in the scaled variables ``(x, h x', h^2 x'')``
    (well conditioned for ``omega h >> 1``), and the rate is read off the
    envelope ``max |x|`` over ``window`` steps at the start and after
    ``span`` seconds (shortened tenfold while the envelope underflows); the
    window is widened to the period of ``|x_n|`` (slow modes, and the slow
    beat of a near-Nyquist oscillation).
    The exact rate is ``sigma``.

    Returns
    -------
    float
        ``ln(envelope_start / envelope_end) / elapsed``, 1/s.
    """
    am = (2.0 * rho - 1.0) / (rho + 1.0)
    af = rho / (rho + 1.0)
    gamma = 0.5 - am + af
    beta = 0.25 * (1.0 - am + af) ** 2
    big, small = omega * step, 2.0 * sigma * step
    new = np.array([[1.0, 0.0, -beta],
                    [0.0, 1.0, -gamma],
                    [(1 - af) * big ** 2, (1 - af) * small, 1 - am]])
    old = np.array([[1.0, 1.0, 0.5 - beta],
                    [0.0, 1.0, 1 - gamma],
                    [-af * big ** 2, -af * small, -am]])
    amplification = np.linalg.solve(new, old)
    # |x_n| repeats after pi / theta steps (theta: the discrete phase per step,
    # folded to [0, pi/2] - near pi the mode is a Nyquist oscillation with a slow beat)
    angles = np.abs(np.angle(la.eigvals(amplification)))
    angles = np.minimum(angles, math.pi - angles)
    angles = angles[angles > 1e-12]
    if angles.size:
        window = max(window, int(math.pi / angles.min()) + 2)
    def envelope(z):
        peak = 0.0
        for _ in range(window):
            peak = max(peak, abs(z[0]))
            z = amplification @ z
        return peak

    start = np.array([1.0, 0.0, -big ** 2])
    first = envelope(start)
    while True:  # shorten the span until the envelope is still representable
        steps = max(int(round(span / step)), window)
        last = envelope(np.linalg.matrix_power(amplification, steps) @ start)
        if last > 1e-200 or steps == window:
            return math.log(first / max(last, 1e-300)) / (steps * step)
        span /= 10.0


def _first_separation_slope(result):
    """``dQbar/dt`` (N/s) of the first separating wheel at its first separation."""
    if not result.switches:
        return None
    first = result.switches[0]
    t, q = result.times, result.verifying_values[:, first.wheel]
    i = int(np.searchsorted(t, first.time))
    lo, hi = max(i - 20, 0), max(i - 10, 1)  # 1-2 ms before: the smooth trend
    return float((q[hi] - q[lo]) / (t[hi] - t[lo]))



def _num(value):
    if value is None:
        return None
    return float(value) if isinstance(value, (float, np.floating)) else int(value)


# --------------------------------------------------------------------------
# what the study measures
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class Eigenvalues:
    """Stability of the coupled system per level, both wheels in contact.

    Attributes
    ----------
    by_model : dict
        ``("galerkin", N)`` (complete basis) or ``("fem", E)`` ->
        ``(max Re lambda 1/s, |lambda| rad/s)``; the Galerkin levels, the FE
        levels, then the other meshes of the scan.
    odd_basis : dict
        ``N -> (max Re lambda, |lambda|)`` of the paper's odd basis.
    element_sizes : dict
        ``E -> (smallest, largest)`` element length, m.
    patch_mean : dict
        ``E -> max Re lambda`` (1/s) with the patch-mean reading (``E <= 128``).
    """

    by_model: dict
    odd_basis: dict
    element_sizes: dict
    patch_mean: dict

    @property
    def meshes(self):
        """Every element count examined, ascending."""
        return sorted(self.element_sizes)

    @property
    def unstable_meshes(self):
        """Element counts with a positive largest real part."""
        return [e for e in self.meshes if self.by_model[("fem", e)][0] > 0]


def _eigenvalues(setting):
    base, levels = setting.scenario, setting.levels
    by_model = {("galerkin", n): max_real_part(galerkin_road(base, n, "full"), base)
                for n in levels.galerkin}
    scan_only = sorted(set(levels.stability_scan) - set(levels.fem_levels))
    sizes = {}
    for elements in levels.fem_levels + scan_only:
        road = fem_road(base, elements)
        by_model[("fem", elements)] = max_real_part(road, base)
        sizes[elements] = (road.description["smallest_element"],
                           road.description["largest_element"])
    patch_mean = {e: max_real_part(fem_road(base, e), base, tyre_reading="patch-mean")[0]
                  for e in sorted(sizes) if e <= 128}
    odd_basis = {n: max_real_part(galerkin_road(base, n, "odd"), base) for n in levels.odd}
    return Eigenvalues(by_model, odd_basis, sizes, patch_mean)


@dataclass(frozen=True)
class LevelRuns:
    """Separation on, every discretisation level.

    Attributes
    ----------
    rows : list
        Rows of the table ``cross_model_levels``.
    convergence : dict
        ``"galerkin"`` or ``rho_inf`` -> rows ``(level, road dofs, loss left
        s, loss right s, first separation s, switches)``, ascending level.
    """

    rows: list
    convergence: dict


def _level_row(setting, run, other, own=None, eigenvalue=None):
    """A row of the levels table: ``run`` against the other model's reference ``other``."""
    result = setting.result(run)
    rms = tyre_force_rms_difference(result, other)
    rms_own = None if own is None else float(tyre_force_rms_difference(result, own).max())
    losses = loss_times(result)
    return [run_label(run), result.road.size, run.option("spectral_radius"),
            losses[0], losses[1], len(result.switches), short_separations(result),
            result.first_separation_time, float(result.tyre_forces[:, 0].max()),
            float(result.tyre_forces[:, 1].max()), float(rms[0]), float(rms[1]), rms_own,
            eigenvalue]


def _convergence_row(level, result):
    return (level, result.road.size, *loss_times(result), result.first_separation_time,
            len(result.switches))


def _level_runs(setting, references, eigenvalues):
    levels = setting.levels
    rows = []
    convergence = {"galerkin": [], **{rho: [] for rho in levels.fem_rho}}
    for n in levels.galerkin:
        run = setting.galerkin(n)
        rows.append(_level_row(setting, run, references.fem, references.galerkin,
                               eigenvalues.by_model[("galerkin", n)][0]))
        convergence["galerkin"].append(_convergence_row(n, setting.result(run)))
    for rho, elements in levels.fem_rho.items():
        own = setting.result(setting.fem(max(elements), rho))  # the family's finest
        for e in elements:
            run = setting.fem(e, rho)
            rows.append(_level_row(setting, run, references.galerkin, own,
                                   eigenvalues.by_model[("fem", e)][0]))
            convergence[rho].append(_convergence_row(e, setting.result(run)))
    own = setting.result(setting.galerkin(max(levels.odd), "odd"))
    for n in levels.odd:
        rows.append(_level_row(setting, setting.galerkin(n, "odd"), references.fem, own,
                               eigenvalues.odd_basis[n][0]))
    for rho in (0.9, 1.0):
        rows.append(_level_row(setting, setting.galerkin_alpha(ALPHA_MODES, rho),
                               references.galerkin))
    return LevelRuns(rows, convergence)


@dataclass(frozen=True)
class BondedComparison:
    """Separation off: one run against the two complete-basis references.

    Attributes
    ----------
    label : str
    vehicle_vs_exact, vehicle_vs_alpha : float
        Largest relative vehicle-coordinate difference (:func:`vehicle_difference`)
        to the exact and to the generalized-alpha reference.
    qbar_vs_exact : float
        ``max |dQbar|`` to the exact reference, N.
    damper_share : float or None
        ``1 - max |k_L d(dz)| / max |dQbar|``: the tyre damper's part.
    qbar_vs_alpha : float
        ``max |dQbar|`` to the generalized-alpha reference, N.
    qbar_vs_exact_late : float
        ``max |dQbar|`` to the exact reference over the last 0.5 s, N.
    road_deflection_vs_exact : float
        Largest road-deflection difference to the exact reference, m.
    """

    label: str
    vehicle_vs_exact: float
    vehicle_vs_alpha: float
    qbar_vs_exact: float
    damper_share: object
    qbar_vs_alpha: float
    qbar_vs_exact_late: float
    road_deflection_vs_exact: float

    def cells(self):
        """The row of the table ``cross_model_bonded``."""
        return [getattr(self, item.name) for item in fields(self)]


@dataclass(frozen=True)
class Bonded:
    """Separation off (bilateral tyres).

    Attributes
    ----------
    exact : SimulationResult
        Complete basis at the finest ``N``, exact propagation.
    alpha : SimulationResult
        Complete basis, :data:`ALPHA_MODES`, generalized-alpha ``rho_inf = 1``.
    rows : list of BondedComparison
        In table order.
    by_model : dict
        ``"alpha"``, ``E`` (``rho_inf = 1``) or ``(E, 0.9)`` -> BondedComparison.
    order : OrderFit
        Of ``vehicle_vs_alpha`` in the largest element size (``E >= 32``).
    """

    exact: object
    alpha: object
    rows: list
    by_model: dict
    order: object


def _bonded_comparison(setting, run, exact, alpha):
    result = setting.result(run)
    duration = setting.levels.duration
    qbar_exact, spring_exact = verifying_difference(result, exact)
    qbar_alpha, _ = verifying_difference(result, alpha)
    qbar_late, _ = verifying_difference(result, exact, (duration - 0.5, duration))
    return BondedComparison(
        run_label(run), vehicle_difference(result, exact, exact),
        vehicle_difference(result, alpha, exact), qbar_exact,
        1.0 - spring_exact / qbar_exact if qbar_exact > 0 else None, qbar_alpha, qbar_late,
        float(np.abs(result.road_deflection - exact.road_deflection[:result.times.size]).max()))


def _bonded_runs(setting, eigenvalues):
    levels = setting.levels
    exact = setting.result(setting.galerkin(setting.finest_modes, separation=False))
    alpha = setting.result(setting.galerkin_alpha(ALPHA_MODES, 1.0, separation=False))

    def compare(run):
        return _bonded_comparison(setting, run, exact, alpha)

    second = compare(setting.galerkin(setting.second_finest_modes, separation=False))
    by_model = {"alpha": compare(setting.galerkin_alpha(ALPHA_MODES, 1.0, separation=False))}
    for e in levels.bonded_fem:
        by_model[e] = compare(setting.fem(e, 1.0, separation=False))
    for e in levels.bonded_fem_damped:
        by_model[(e, 0.9)] = compare(setting.fem(e, 0.9, separation=False))
    fitted = [e for e in levels.bonded_fem if e >= 32]
    order = fitted_order([eigenvalues.element_sizes[e][1] for e in fitted],
                         [by_model[e].vehicle_vs_alpha for e in fitted])
    return Bonded(exact, alpha, [second, *by_model.values()], by_model, order)


@dataclass(frozen=True)
class Limits:
    """Separation on: what separates the two models.

    Attributes
    ----------
    rows : list
        Rows of the table ``cross_model_limits``.
    substeps : dict
        ``(elements, substeps) -> SimulationResult`` of the FE runs at ``dt / substeps``.
    """

    rows: list
    substeps: dict


def _difference_row(name, a, b):
    """A row of the limits table: the contact-loss and force differences ``a - b``."""
    loss = loss_times(a) - loss_times(b)
    first_a, first_b = a.first_separation_time, b.first_separation_time
    rms = tyre_force_rms_difference(a, b)
    return [name, float(loss[0]), float(loss[1]),
            None if first_a is None or first_b is None else first_a - first_b,
            f"{len(a.switches)} / {len(b.switches)}", float(rms.max())]


def _limit_runs(setting, references):
    levels, finest = setting.levels, setting.finest_modes
    galerkin, fem, alpha = references.galerkin, references.fem, references.alpha
    rows = [
        _difference_row(f"modal truncation: Galerkin exact N={setting.second_finest_modes} - "
                        f"N={finest}",
                        setting.result(setting.galerkin(setting.second_finest_modes)), galerkin),
        _difference_row(f"FE space, same integrator (rho 0.9): FEM E=128 - Galerkin "
                        f"N={ALPHA_MODES}", setting.result(setting.fem(128, 0.9)), alpha),
        _difference_row(f"FE space, same integrator (rho 0.9): FEM E={FEM_FINEST} - Galerkin "
                        f"N={ALPHA_MODES}", fem, alpha),
        _difference_row(f"time integration (same road): Galerkin N={ALPHA_MODES} alpha rho "
                        f"0.9 - Galerkin N={finest} exact", alpha, galerkin)]
    substeps = {}
    for e, sub in levels.substep_fem:
        substeps[(e, sub)] = setting.result(
            setting.fem(e, 0.9, substeps=sub, duration=QUICK_DURATION))
        rows.append(_difference_row(
            f"time step dt/{sub}: FEM E={e} rho 0.9 - Galerkin N={finest} exact",
            substeps[(e, sub)], galerkin))
    rows.append(_difference_row(
        f"total at dt: FEM E={FEM_FINEST} rho 0.9 - Galerkin N={finest} exact", fem, galerkin))
    undamped_elements = max(levels.fem_rho[1.0])
    undamped = setting.result(setting.fem(undamped_elements, 1.0))
    rows.append(_difference_row(
        f"no numerical damping (rho 1): FEM E={undamped_elements} - Galerkin N={ALPHA_MODES} "
        "alpha rho 1", undamped, references.alpha_undamped))
    rows.append(_difference_row(
        f"no numerical damping (rho 1): Galerkin N={ALPHA_MODES} alpha rho 1 - "
        f"Galerkin N={finest} exact", references.alpha_undamped, galerkin))
    odd_paper = setting.result(setting.galerkin(5, "odd"))
    rows.append(_difference_row(
        f"odd basis (paper) N=5 - complete basis N={finest}, both exact", odd_paper, galerkin))
    rows.append(_difference_row(
        f"odd basis (paper) N=5 exact - FEM E={FEM_FINEST} rho 0.9", odd_paper, fem))
    e_quarter, sub_quarter = levels.substep_fem[0]
    rows.append(_difference_row(
        f"odd basis (paper) N=5 exact - FEM E={e_quarter} rho 0.9 dt/{sub_quarter}", odd_paper,
        substeps[(e_quarter, sub_quarter)]))
    return Limits(rows, substeps)


@dataclass(frozen=True)
class SwitchTimes:
    """Separation on: contact-loss-time differences per wheel (arrays, s) and switch counts.

    Attributes
    ----------
    spatial : ndarray
        FEM :data:`FEM_FINEST` vs Galerkin :data:`ALPHA_MODES`, both generalized-alpha (rho 0.9).
    spatial_128 : ndarray
        The same with FEM E = 128.
    temporal : ndarray
        Galerkin generalized-alpha (rho 0.9) vs Galerkin exact.
    total : ndarray
        FEM finest (rho 0.9) vs Galerkin exact.
    substep_total : ndarray
        The first substep FE run vs Galerkin exact.
    first_separation_total : float
        ``|t_first|`` FEM finest vs Galerkin exact, s.
    truncation : float
        Largest change from the second-finest to the finest Galerkin level, s.
    switch_mismatch : int
        Largest ``|switches|`` difference, FEM rho 0.9 (``E >= 32``) vs Galerkin exact.
    undamped_switches : list of int
        Switches of FEM rho 1, per element count of ``levels.fem_rho[1.0]``.
    extra_switches_undamped : int
        Most switches of FEM rho 1 minus the Galerkin road's.
    """

    spatial: np.ndarray
    spatial_128: np.ndarray
    temporal: np.ndarray
    total: np.ndarray
    substep_total: np.ndarray
    first_separation_total: float
    truncation: float
    switch_mismatch: int
    undamped_switches: list
    extra_switches_undamped: int


def _switch_times(setting, references, limits):
    levels = setting.levels
    galerkin, fem, alpha = references.galerkin, references.fem, references.alpha
    damped = [setting.result(setting.fem(e, 0.9)) for e in levels.fem_rho[0.9] if e >= 32]
    undamped = [len(setting.result(setting.fem(e, 1.0)).switches) for e in levels.fem_rho[1.0]]
    second = setting.result(setting.galerkin(setting.second_finest_modes))
    return SwitchTimes(
        spatial=np.abs(loss_times(fem) - loss_times(alpha)),
        spatial_128=np.abs(loss_times(setting.result(setting.fem(128, 0.9))) - loss_times(alpha)),
        temporal=np.abs(loss_times(alpha) - loss_times(galerkin)),
        total=np.abs(loss_times(fem) - loss_times(galerkin)),
        substep_total=np.abs(loss_times(limits.substeps[levels.substep_fem[0]])
                             - loss_times(galerkin)),
        first_separation_total=abs(fem.first_separation_time - galerkin.first_separation_time),
        truncation=float(np.abs(loss_times(second) - loss_times(galerkin)).max()),
        switch_mismatch=max(abs(len(r.switches) - len(galerkin.switches)) for r in damped),
        undamped_switches=undamped,
        extra_switches_undamped=max(undamped) - len(galerkin.switches))


@dataclass(frozen=True)
class HighModes:
    """The road modes that ``dt`` does not resolve, under generalized-alpha.

    Attributes
    ----------
    sigma : float
        Decay rate of every road mode, ``c_S / (2 rho h_B)``, 1/s.
    modes : tuple of (float, str)
        ``(omega rad/s, name)``: beam mode 40, the Galerkin road's highest, the
        patch-load cut-off, the FE road's highest.
    cutoff : int
        ``n ~ 2 L / b_L``, the patch-load sinc zero.
    decay : dict
        ``(rho_inf, name) -> numerical decay rate``, 1/s.
    rows : list
        Rows of the table ``cross_model_high_modes``.
    """

    sigma: float
    modes: tuple
    cutoff: int
    decay: dict
    rows: list

    @property
    def galerkin_top(self):
        """``(omega, name)`` of the Galerkin road's highest mode."""
        return self.modes[1]

    @property
    def fem_top(self):
        """``(omega, name)`` of the FE road's highest mode."""
        return self.modes[3]


def _high_modes(setting):
    base, dt = setting.scenario, setting.time_step
    beam, vehicle = base.road_beam, base.vehicle
    sigma = beam.foundation_damping / (2.0 * beam.mass_per_area)
    omega_fem = road_frequency_range(fem_road(base, FEM_FINEST))
    omega_galerkin = road_frequency_range(galerkin_road(base, setting.finest_modes, "full"))
    cutoff = int(round(2 * beam.length / vehicle.wheel_width))  # patch-load sinc zero

    def beam_mode(n):
        return float(beam_frequencies(beam, n))

    modes = ((beam_mode(40), "beam mode n=40"),
             (omega_galerkin, f"beam mode n={setting.finest_modes} (Galerkin highest)"),
             (beam_mode(cutoff), f"beam mode n={cutoff} (patch-load cut-off 2L/b_L)"),
             (omega_fem, f"FEM E={FEM_FINEST} highest mode"))
    rows, decay = [], {}
    for rho in (1.0, 0.9, 0.8):
        for omega, name in modes:
            rate = alpha_decay_rate(rho, omega, sigma, dt)
            decay[(rho, name)] = rate
            rows.append([rho, name, omega, omega * dt, sigma / omega, sigma, rate])
    return HighModes(sigma, modes, cutoff, decay, rows)


@dataclass(frozen=True)
class StaticAgreement:
    """The static state: FE road against a converged complete sine series.

    Attributes
    ----------
    deflection : float
        Static road deflection under a wheel, m (complete series).
    vehicle_relative : float
        Largest vehicle-coordinate difference over the largest coordinate.
    road : float
        Largest difference of the road deflections under the wheels, m.
    """

    deflection: float
    vehicle_relative: float
    road: float


def _static_agreement(setting, references):
    base = setting.scenario
    reference = static_state(CoupledSystem(
        base, galerkin_road(base, STATIC_REFERENCE_MODES, "full")))
    fem = references.fem.static
    return StaticAgreement(
        deflection=float(abs(reference.road_deflections[0])),
        vehicle_relative=float(np.abs(fem.coordinates[:4] - reference.coordinates[:4]).max()
                               / np.abs(reference.coordinates[:4]).max()),
        road=float(np.abs(fem.road_deflections - reference.road_deflections).max()))


@dataclass(frozen=True)
class OddBasisComparison:
    """Separation on: the road under the wheels and the contact losses of one run.

    Distances in m, times in s, forces in N; ``*_vs_fem`` against the FE
    reference, ``*_vs_galerkin`` against the complete basis (exact),
    ``*_vs_quarter_step`` against the first FE run at ``dt / substeps``.
    """

    label: str
    wheel_difference: float
    deflection_vs_fem_left: float
    deflection_vs_fem_right: float
    loss_left: float
    loss_right: float
    loss_vs_fem_left: float
    loss_vs_fem_right: float
    loss_vs_galerkin_left: float
    loss_vs_galerkin_right: float
    rms_vs_galerkin: float
    rms_vs_fem: float
    loss_vs_quarter_step_left: float
    loss_vs_quarter_step_right: float

    def cells(self):
        """The row of the table ``cross_model_odd_basis``."""
        return [getattr(self, item.name) for item in fields(self)]


def _odd_basis_comparison(label, result, references, quarter):
    fem = references.fem
    k = _common(result, fem)
    deflection = np.abs(result.road_deflection[:k] - fem.road_deflection[:k]).max(axis=0)
    losses = loss_times(result)
    return OddBasisComparison(
        label, wheel_deflection_difference(result), float(deflection[0]), float(deflection[1]),
        losses[0], losses[1], *(losses - loss_times(fem)),
        *(losses - loss_times(references.galerkin)),
        float(tyre_force_rms_difference(result, references.galerkin).max()),
        float(tyre_force_rms_difference(result, fem).max()), *(losses - loss_times(quarter)))


def _odd_basis_runs(setting):
    """The odd-basis levels, then the two references: the runs of the odd-basis table."""
    return ([setting.galerkin(n, "odd") for n in setting.levels.odd]
            + [setting.galerkin(setting.finest_modes), setting.fem(FEM_FINEST, 0.9)])


def _odd_basis(setting, references, limits):
    """One comparison per run of :func:`_odd_basis_runs` (the FE reference last)."""
    quarter = limits.substeps[setting.levels.substep_fem[0]]  # the most accurate FE run
    return [_odd_basis_comparison(run_label(run), setting.result(run), references, quarter)
            for run in _odd_basis_runs(setting)]


@dataclass(frozen=True)
class FirstSeparation:
    """The Galerkin reference at its first separation.

    Attributes
    ----------
    slope : float
        ``dQbar/dt`` just before it, N/s.
    first_kink : float
        The first road-slope jump, s.
    ringing : dict
        The generalized-alpha run's ``Qbar`` error over the 10 ms before it,
        N, and the shift of the instant it predicts and the measured one, s.
    """

    slope: float
    first_kink: float
    ringing: dict


def _first_separation(setting, references):
    exact, alpha = references.galerkin, references.alpha
    slope = _first_separation_slope(exact)
    # the integrator's Qbar error just before the first separation, same road
    wheel = exact.switches[0].wheel
    before = _window(exact, (exact.first_separation_time - 0.01,
                             exact.first_separation_time - 0.5 * setting.time_step))
    k = _common(exact, alpha)
    gap = (exact.verifying_values[:k, wheel] - alpha.verifying_values[:k, wheel])[before[:k]]
    ringing = {"max_10ms_N": float(np.abs(gap).max()), "mean_10ms_N": float(gap.mean()),
               "last_sample_N": float(gap[-1]),
               "predicted_shift_s": float(abs(gap[-1] / slope)),
               "measured_shift_s": float(abs(alpha.first_separation_time
                                             - exact.first_separation_time))}
    return FirstSeparation(slope, setting.scenario.profile.kink_times()[0], ringing)


def _growth_under_alpha(eigenvalues, step, elements=64):
    """``{rho_inf: growth rate 1/s}`` of the unstable mode of mesh ``elements`` under
    generalized-alpha at ``step`` s, or None when that mesh is stable (or not examined)."""
    key = ("fem", elements)
    if key not in eigenvalues.by_model or eigenvalues.by_model[key][0] <= 0:
        return None
    real, magnitude = eigenvalues.by_model[key]
    return {rho: -alpha_decay_rate(rho, magnitude, -real, step) for rho in (1.0, 0.9)}


# --------------------------------------------------------------------------
# the report's sections
# --------------------------------------------------------------------------
def _levels_section(setting, references, level_runs):
    """What is compared, and the table of every level."""
    levels, dt = setting.levels, setting.time_step
    text = (
        "**What is compared.** The paper's example (Sec. 4) with the complete sine basis "
        f"(N = {', '.join(map(str, levels.galerkin))}; exact propagation) and with the "
        f"cubic-Hermite FE road (E = {', '.join(map(str, levels.fem_levels))} elements; "
        f"generalized-alpha at the output step dt = {dt:g} s, rho_inf = "
        f"{', '.join(f'{r:g}' for r in levels.fem_rho)}), with separation on and off, over "
        f"{levels.duration:g} s. To tell the spatial from the temporal part of every "
        "difference the Galerkin road is also run with the FE road's integrator "
        f"(N = {ALPHA_MODES}).")
    table = Table(
        "cross_model_levels",
        "Separation on: per discretisation level, the paper's example",
        ["model", "road_dofs", "rho_inf", "contact_loss_left_s", "contact_loss_right_s",
         "switches", "short_separations", "first_separation_s", "peak_force_left_N",
         "peak_force_right_N", "rms_force_diff_left_N", "rms_force_diff_right_N",
         "rms_force_diff_own_finest_N", "max_re_eigenvalue_1_per_s"],
        level_runs.rows,
        note=(f"Run of {levels.duration:g} s, output step {dt:g} s. 'exact' = event "
              "integrator (exact propagation, switches located to ~1e-14 s); 'alpha rho' = "
              "generalized-alpha at the output step with rho_inf = rho. RMS tyre-force "
              f"differences over {EVENT_WINDOW[0]}-{EVENT_WINDOW[1]} s against the other "
              f"model's finest level: Galerkin rows against {references.fem_label}, FEM and "
              f"alpha rows against {references.galerkin_label}; 'own finest': max over "
              "wheels against the finest level of the same family (same basis, or same "
              f"rho_inf). Short separations: shorter than {SHORT_SEPARATION * 1e3:g} ms. Last "
              "column: largest real part of the coupled system's eigenvalues, both wheels in "
              "contact (positive = unstable)."))
    return Section(text=text, tables=(table,))


def _limits_section(setting, references, limits, bonded, switch_times, static):
    """With the integrator held fixed the discretisations agree; what separates them."""
    finest_bonded = max(setting.levels.bonded_fem)
    same_integrator = bonded.by_model[finest_bonded]
    text = (
        "**The two discretisations agree: with the integrator held fixed the FE road "
        "converges onto the Galerkin road.** Separation off, the vehicle coordinates of "
        f"FEM E = {finest_bonded} and Galerkin N = {ALPHA_MODES} (both generalized-alpha, "
        f"rho_inf = 1) differ by {same_integrator.vehicle_vs_alpha:.2g} relative, falling "
        f"with the largest element size at order {bonded.order.order:.2f} (cubic Hermite: 4; "
        "the mesh rule's meshes are not self-similar); their verifying values by "
        f"{same_integrator.qbar_vs_alpha:.3g} N at most. Separation on (rho_inf = 0.9) the "
        f"contact-loss times of FEM E = {FEM_FINEST} and Galerkin N = {ALPHA_MODES} agree to "
        f"{switch_times.spatial.max():.2g} s (E = 128: {switch_times.spatial_128.max():.2g} "
        f"s), with the same {len(references.fem.switches)} switches. The static states agree "
        f"to {static.vehicle_relative:.1g} relative ({static.road:.1g} m of road deflection) "
        f"at E = {FEM_FINEST}.")
    table = Table(
        "cross_model_limits",
        "Separation on: what separates the two models (a - b)",
        ["comparison_a_minus_b", "d_contact_loss_left_s", "d_contact_loss_right_s",
         "d_first_separation_s", "switches_a_b", "max_rms_force_diff_N"],
        limits.rows,
        note=(f"dt = {setting.time_step:g} s unless 'dt/k'. Substep runs last "
              f"{QUICK_DURATION} s (all switches); RMS over {EVENT_WINDOW[0]}-"
              f"{EVENT_WINDOW[1]} s."))
    return Section(text=text, tables=(table,))


def _bonded_section(setting, bonded, switch_times):
    """Separation off: against the exact propagation, the integrator is the limit."""
    levels, dt = setting.levels, setting.time_step
    finest_bonded = max(levels.bonded_fem)
    fem = bonded.by_model[finest_bonded]
    sub_elements, substeps = levels.substep_fem[0]
    total, temporal = switch_times.total, switch_times.temporal
    text = (
        "**Against the exact propagation the finest levels stop at the FE road's time "
        f"integrator, not at its mesh.** Separation off, FEM E = {finest_bonded} and "
        f"Galerkin N = {setting.finest_modes} (exact) agree to {fem.vehicle_vs_exact:.2g} "
        "relative in the vehicle coordinates, yet their verifying values Qbar differ by up to "
        f"{fem.qbar_vs_exact:.3g} N - as much as the Galerkin road itself integrated by "
        f"generalized-alpha ({bonded.by_model['alpha'].qbar_vs_exact:.3g} N); "
        f"{100 * fem.damper_share:.1f} % of it is the tyre damper term c_L d(dz)/dt, i.e. the "
        "road's point velocity. Separation on, the contact-loss times of FEM "
        f"E = {FEM_FINEST} (rho_inf 0.9) and Galerkin N = {setting.finest_modes} differ by "
        f"{total[0]:.2g} s (left) and {total[1]:.2g} s (right), and generalized-alpha on the "
        f"Galerkin road alone makes {temporal[0]:.2g} s and {temporal[1]:.2g} s. With the "
        f"step divided by {substeps} (FEM E = {sub_elements}) the difference drops to "
        f"{switch_times.substep_total.max():.2g} s. Modal truncation of the Galerkin road "
        f"(N = {setting.second_finest_modes} vs {setting.finest_modes}) moves them by "
        f"{switch_times.truncation:.2g} s.")
    table = Table(
        "cross_model_bonded",
        "Separation off (bilateral tyres): differences to the complete-basis Galerkin",
        ["model", "vehicle_rel_diff_vs_galerkin_exact", "vehicle_rel_diff_vs_galerkin_alpha",
         "max_dQbar_vs_exact_N", "damper_share_of_dQbar", "max_dQbar_vs_alpha_N",
         "max_dQbar_vs_exact_last_0.5s_N", "max_d_road_deflection_m"],
        [row.cells() for row in bonded.rows],
        note=(f"Reference 'exact': {bonded.exact.road.name} with the event integrator; "
              f"reference 'alpha': {bonded.alpha.road.name} with generalized-alpha, "
              f"rho_inf = 1, at dt = {dt:g} s, the FE road's integrator. Vehicle difference: "
              "max over the 4 vehicle coordinates of max_t |dq_i| / max_t |q_i - q_i(0)|. "
              "Damper share: 1 - max|k_L d(dz)| / max|dQbar|, the part of the "
              "verifying-value difference that the tyre damper c_L sees through the road's "
              "point velocity."))
    return Section(text=text, tables=(table,), checks=_bonded_checks(setting, bonded))


def _bonded_checks(setting, bonded):
    finest_bonded = max(setting.levels.bonded_fem)
    fem = bonded.by_model[finest_bonded]
    return (
        Check("separation off: vehicle coordinates, FEM E=%d vs Galerkin N=%d, same integrator"
              % (finest_bonded, ALPHA_MODES), fem.vehicle_vs_alpha,
              -math.inf, 5e-8, "relative",
              "Measured 6e-9 at E = 256 and 9e-8 at E = 128 (5 s and 1.2 s alike): with the "
              "time integrator held fixed only the spatial error is left, and it falls like "
              "h^4; band = 7x the measured value."),
        Check("separation off: observed order of that vehicle-coordinate difference in the "
              "largest element size", bonded.order.order, 3.0, 5.0, "",
              "Cubic Hermite elements: O(h^4) (fitted over E = 32..256, measured 3.5; the "
              "mesh rule's meshes are not self-similar, so +-1 around 4)."),
        Check("separation off: vehicle coordinates, FEM E=%d vs Galerkin N=%d exact"
              % (finest_bonded, setting.finest_modes), fem.vehicle_vs_exact, -math.inf, 2e-5,
              "relative",
              "Measured 5.9e-6 (6.2e-6 against N = 80; docs/model.md §4: ~1e-6); the same as "
              "generalized-alpha on the "
              "Galerkin road itself (time-integration floor at dt = 1e-4 s); band 3x."),
        Check("separation off: max |dQbar| FEM E=%d vs Galerkin exact is the integrator's "
              "(ratio to Galerkin-alpha vs Galerkin-exact)" % finest_bonded,
              fem.qbar_vs_exact / bonded.by_model["alpha"].qbar_vs_exact, 0.8, 1.25, "",
              "Measured 1.00: the kN verifying-value difference of the finest FE road equals "
              "that of the Galerkin road integrated by the same generalized-alpha scheme."),
        Check("separation off: max |dQbar| FEM finest vs Galerkin exact", fem.qbar_vs_exact,
              500.0, 5000.0, "N", "Measured 1.7 kN right after the bump edges while the "
              "vehicle coordinates agree to 6e-6: the kN-level difference of docs/model.md §4."),
        Check("separation off: share of that dQbar seen by the tyre damper", fem.damper_share,
              0.9, 1.0, "", "Measured > 0.99: the spring part k_L d(dz) is a few N; the rest "
              "is c_L times the road's point-velocity difference."),
    )


def _switch_section(setting, references, switch_times, high_modes, first_separation, bonded):
    """Separation on: the switch instants, and the unresolved road modes that limit them."""
    table = Table(
        "cross_model_high_modes",
        "Unresolved road modes under generalized-alpha at dt = 1e-4 s",
        ["rho_inf", "mode", "omega_rad_s", "omega_dt", "modal_damping_ratio",
         "exact_decay_rate_1_per_s", "numerical_decay_rate_1_per_s"],
        high_modes.rows,
        note=("Foundation damping is mass-proportional: every road mode decays at "
              "sigma = c_S / (2 rho h_B) whatever its frequency, i.e. with damping ratio "
              "sigma / omega. Numerical decay rate: of the free vibration of that mode "
              "propagated by generalized-alpha at dt (envelope over 1 s)."))
    return Section(
        text=_mechanism_text(setting, references, switch_times, high_modes, first_separation,
                             bonded),
        tables=(table,), checks=_switch_checks(setting, switch_times))


def _switch_checks(setting, switch_times):
    sub_elements, substeps = setting.levels.substep_fem[0]
    return (
        Check("separation on: contact-loss times, FEM E=%d vs Galerkin N=%d, same integrator "
              "(rho 0.9)" % (FEM_FINEST, ALPHA_MODES), float(switch_times.spatial.max()),
              -math.inf, 1e-5, "s", "Measured 2.5e-6 s (E = 128: 3.4e-5 s): spatial "
              "convergence of the switch instants with the integrator fixed; band 4x."),
        Check("separation on: contact-loss times, FEM E=%d rho 0.9 vs Galerkin N=%d exact"
              % (FEM_FINEST, setting.finest_modes), float(switch_times.total.max()),
              -math.inf, 3e-4, "s",
              "Measured 1.8e-4 s, equal to the generalized-alpha error on the Galerkin road "
              "itself (next check): the finest levels are limited by the FE road's time "
              "integrator, not its mesh; band 3 dt."),
        Check("separation on: time-integration part (Galerkin alpha rho 0.9 vs exact)",
              float(switch_times.temporal.max()), -math.inf, 3e-4, "s",
              "Measured 1.8e-4 s at dt = 1e-4 s; band 3 dt."),
        Check("separation on: contact-loss times at dt/%d, FEM E=%d rho 0.9 vs Galerkin exact"
              % (substeps, sub_elements), float(switch_times.substep_total.max()),
              -math.inf, 6e-5, "s",
              "Measured 2.0e-5 s (vs 1.5e-4 s at dt): the FE result moves onto the exact "
              "Galerkin one as its step shrinks; band 3x."),
        Check("separation on: first separation, FEM E=%d rho 0.9 vs Galerkin exact" % FEM_FINEST,
              switch_times.first_separation_total, -math.inf, 3e-4, "s",
              "Measured 1.8e-4 s; band 3 dt."),
        Check("separation on: switch count of FEM rho 0.9 (E >= 32) minus Galerkin's",
              float(switch_times.switch_mismatch), 0.0, 0.0, "",
              "Measured 0: with numerical damping of the unresolved modes every FE level "
              "from 32 elements sees the 4 switches of the Galerkin road."),
        Check("separation on: extra switches of FEM rho 1 over Galerkin (spurious chatter)",
              float(switch_times.extra_switches_undamped), 2.0, math.inf, "",
              "Measured 10-30 extra switches (short separations around the true instants): "
              "undamped Nyquist ringing of the unresolved modes. The Galerkin road with the "
              "same integrator chatters too (8-10 switches)."),
    )


def _mechanism_text(setting, references, switch_times, high_modes, first_separation, bonded):
    """Why the switch instants stop at the integrator: the paragraph."""
    dt, sigma, decay = setting.time_step, high_modes.sigma, high_modes.decay
    omega_ring, ring = high_modes.galerkin_top
    omega_top, top = high_modes.fem_top
    exact, ringing = references.galerkin, first_separation.ringing
    undamped_levels = setting.levels.fem_rho[1.0]
    return (
        "**Mechanism.** Where the road slope jumps (bump start and end) the tyre damper force "
        "jumps by c_L times the jump of dr/dt; this step load on the patch excites every beam "
        "mode, and the tyre damper reads the beam's point velocity. The foundation damping is "
        "mass-proportional, so every road mode decays at the same rate sigma = c_S/(2 rho h_B) "
        f"= {sigma:.3g} 1/s (e-folding time {1 / sigma:.3g} s; damping ratio "
        f"{sigma / omega_ring:.1e} at {omega_ring:.3g} rad/s, "
        f"{sigma / omega_top:.1e} at the FE road's top {omega_top:.3g} rad/s). The "
        f"first separation comes {exact.first_separation_time - first_separation.first_kink:.3g}"
        f" s after the first bump edge, and there Qbar crosses zero slowly "
        f"({first_separation.slope:.3g} N/s). In "
        "the 10 ms before it, the Qbar of the same Galerkin road integrated exactly and by "
        "generalized-alpha (rho_inf 0.9) differ by up to "
        f"{ringing['max_10ms_N']:.3g} N, oscillating (mean {ringing['mean_10ms_N']:.2g} N); at "
        f"the last sample before the switch by {ringing['last_sample_N']:.3g} N, which divided "
        f"by the slope predicts a {ringing['predicted_shift_s']:.2g} s shift of the instant - "
        f"measured: {ringing['measured_shift_s']:.2g} s. At dt = {dt:g} s modes above "
        f"{1 / dt:.0e} rad/s have omega dt > 1 ({omega_ring * dt:.3g} for the Galerkin "
        f"road's top mode, {omega_top * dt:.3g} for the FE road's). Generalized-alpha with "
        "rho_inf = 1 (trapezoidal) turns such a mode into a Nyquist oscillation and all but "
        f"removes its physical damping: numerical decay rate {decay[(1.0, ring)]:.2g} and "
        f"{decay[(1.0, top)]:.2g} 1/s instead of {sigma:.3g} 1/s (table "
        "cross_model_high_modes; ~4 sigma / (omega dt)^2). "
        + _late_ringing_text(setting, bonded)
        + "That undamped ringing makes Qbar "
        "cross zero several times around each true separation: FEM with rho_inf = 1 has "
        f"{', '.join(map(str, switch_times.undamped_switches))} switches "
        f"(E = {', '.join(map(str, undamped_levels))}) where the exact Galerkin road has "
        f"{len(exact.switches)}, and the Galerkin road with the same integrator has "
        f"{len(references.alpha_undamped.switches)} - so the chatter is the integrator's "
        "treatment of unresolved, nearly undamped modes, not the FE space. rho_inf = 0.9 "
        f"damps them at {decay[(0.9, top)]:.3g} 1/s"
        + (", and from 32 elements up every FE level has the Galerkin road's switch count"
           if switch_times.switch_mismatch == 0 else "")
        + f". What is left is the physical ringing of the modes between {1 / dt:.0e} rad/s "
        f"and the patch-load cut-off (n ~ 2L/b_L = {high_modes.cutoff}, "
        f"{high_modes.modes[2][0]:.3g} rad/s), which no integrator at dt reproduces: the "
        "1e-4 s-level switch-time error above.")


def _late_ringing_text(setting, bonded):
    """Separation off, the Qbar differences that never decay with rho_inf = 1 (long runs)."""
    by_model = bonded.by_model
    if setting.levels.duration < 3.0 or (128, 0.9) not in by_model or 128 not in by_model:
        return ""
    fine = max(setting.levels.bonded_fem)
    return ("Separation off, in the last 0.5 s of the run the Qbar differences to the exact "
            f"Galerkin road are still {by_model[128].qbar_vs_exact_late:.3g} N (FEM E = 128) "
            f"and {by_model[fine].qbar_vs_exact_late:.3g} N (E = {fine}) with rho_inf = 1, and "
            f"{by_model['alpha'].qbar_vs_exact_late:.3g} N for the Galerkin road with the same "
            "integrator - against "
            f"{by_model[(128, 0.9)].qbar_vs_exact_late:.2g} N for FEM E = 128 with "
            "rho_inf = 0.9. ")


def _odd_basis_section(setting, references, odd_basis, static):
    """The paper's odd basis against the complete basis and the FE road."""
    levels = setting.levels
    paper, fem = odd_basis[0], odd_basis[-1]
    sub_elements, substeps = levels.substep_fem[0]
    text = (
        "**The paper's odd basis.** Its modes are all symmetric about the road centre, so the "
        f"road deflects identically under both wheels (max |w_left - w_right| = "
        f"{paper.wheel_difference:.1g} m, round-off), while the FEM's differ by up to "
        f"{fem.wheel_difference * 1e3:.3g} mm - "
        f"{fem.wheel_difference / static.deflection:.2g} times the static deflection "
        f"({static.deflection * 1e3:.3g} mm) - just after the right bump starts. Against the "
        "FEM the paper's model (odd, N = 5) misses the road deflection under the wheels by up "
        f"to {max(paper.deflection_vs_fem_left, paper.deflection_vs_fem_right) * 1e3:.3g} mm; "
        f"its contact-loss times differ by {paper.loss_vs_galerkin_left:+.2g} s (left) and "
        f"{paper.loss_vs_galerkin_right:+.2g} s (right) from the complete basis and by "
        f"{paper.loss_vs_quarter_step_left:+.2g} s and "
        f"{paper.loss_vs_quarter_step_right:+.2g} s from the FEM at dt/{substeps} (the FEM at "
        f"dt: {paper.loss_vs_fem_left:+.2g} s and {paper.loss_vs_fem_right:+.2g} s, inside its "
        f"own integrator error); its tyre forces differ by {paper.rms_vs_galerkin:.3g} N RMS "
        f"from the complete basis, against {fem.rms_vs_galerkin:.3g} N between the complete "
        "basis and the FEM. ")
    if len(levels.odd) > 1:
        most = odd_basis[len(levels.odd) - 1]
        text += (f"More odd modes do not help: N = {levels.odd[-1]} still misses "
                 f"{most.rms_vs_galerkin:.3g} N RMS and the road deflection under the wheels "
                 f"by {max(most.deflection_vs_fem_left, most.deflection_vs_fem_right) * 1e3:.3g}"
                 " mm.")
    table = Table(
        "cross_model_odd_basis",
        "The paper's odd basis against the complete basis and the FEM (separation on)",
        ["model", "max_w_left_minus_w_right_m", "max_d_w_left_vs_fem_m", "max_d_w_right_vs_fem_m",
         "contact_loss_left_s", "contact_loss_right_s", "d_loss_left_vs_fem_s",
         "d_loss_right_vs_fem_s", "d_loss_left_vs_galerkin_s", "d_loss_right_vs_galerkin_s",
         "rms_force_diff_vs_galerkin_N", "rms_force_diff_vs_fem_N",
         "d_loss_left_vs_fem_quarter_step_s", "d_loss_right_vs_fem_quarter_step_s"],
        [row.cells() for row in odd_basis],
        note=(f"w = road deflection under the wheel as the tyre reads it. FEM = "
              f"{references.fem_label}; FEM quarter step = FEM E={sub_elements} rho 0.9 at "
              f"dt/{substeps}, the most accurate FE run (the FE result at dt carries ~2e-4 s "
              f"of integrator error). Galerkin = {references.galerkin_label}. Static road "
              f"deflection under each wheel: {static.deflection:.4g} m (complete series, "
              f"N = {STATIC_REFERENCE_MODES})."))
    checks = (
        Check("odd basis: max |w_left - w_right|", paper.wheel_difference, -math.inf, 1e-15, "m",
              "Equal by construction (every odd mode is symmetric about L/2); measured "
              "9e-19 m, round-off of sin at the two wheel positions."),
        Check("FEM: max |w_left - w_right| relative to the static deflection",
              fem.wheel_difference / static.deflection, 1.0, math.inf, "",
              "Measured 2.2: just after the right bump starts the road under the right wheel "
              "sinks 1.3 mm more than under the left - motion the odd basis cannot have."),
        Check("odd basis: RMS tyre-force error over the FEM-Galerkin difference",
              paper.rms_vs_galerkin / fem.rms_vs_galerkin, 3.0, math.inf, "",
              "Measured 7.3: over 0.45-1.2 s the paper's odd basis (N = 5) misses 1.14 kN RMS "
              "of tyre force, the complete basis and the FEM differ by 156 N."),
    )
    return Section(text=text, tables=(table,), checks=checks)


def _static_section(static):
    """The static state of the finest FE road (its numbers are quoted in the limits section)."""
    return Section(checks=(
        Check("static state: FEM E=%d vs complete series N=%d, vehicle coordinates"
              % (FEM_FINEST, STATIC_REFERENCE_MODES), static.vehicle_relative, -math.inf, 2e-9,
              "relative",
              "Measured 1.1e-10 (9e-12 m on the axle): O(h^4) nodal accuracy, 1.2e-6 m at 16 "
              "elements divided by ~16 per halving; band 18x."),))


def _mesh_stability_section(setting, eigenvalues, bonded):
    """FE meshes whose coupled system is unstable."""
    by_model = eigenvalues.by_model
    rows = [[e, *eigenvalues.element_sizes[e], *by_model[("fem", e)],
             eigenvalues.patch_mean.get(e)] for e in eigenvalues.meshes]
    table = Table(
        "cross_model_fem_stability",
        "FE road, both wheels in contact: stability of the coupled system per mesh",
        ["elements", "smallest_element_m", "largest_element_m", "max_re_eigenvalue_1_per_s",
         "abs_eigenvalue_rad_s", "max_re_patch_mean_reading_1_per_s"],
        rows,
        note=("Mesh rule of fem_reference.mesh; the tyre reads the patch-centre node while "
              "its force is spread over the patch (docs/model.md §2.7). Positive real part = "
              "a mode that grows (the complete sine basis: "
              f"{by_model[('galerkin', setting.finest_modes)][0]:.3f} 1/s at "
              f"N = {setting.finest_modes})."))
    finest_stable = max(by_model[("fem", e)][0] for e in (128, FEM_FINEST))
    check = Check("FE road E=128 and E=%d: coupled system stable (max Re eigenvalue)"
                  % FEM_FINEST, finest_stable, -math.inf, 0.0, "1/s",
                  "The finest meshes are stable (-1.36 1/s, the vehicle's slowest mode); some "
                  "meshes of 40-80 elements are not (table cross_model_fem_stability).")
    text = ("**FE meshes that are unstable.** With the tyre reading the patch-centre node and "
            "loading the whole patch the coupling is not symmetric (docs/model.md §2.6-2.7). "
            + _instability_text(setting, eigenvalues, bonded))
    return Section(text=text, tables=(table,), checks=(check,))


def _instability_text(setting, eigenvalues, bonded):
    """The unstable meshes, their growth under generalized-alpha and its effect."""
    unstable = eigenvalues.unstable_meshes
    if not unstable:
        return "No tested mesh of the mesh rule is unstable."
    real, magnitude = eigenvalues.by_model.get(("fem", 64), (None, None))
    text = (f"Of the tested meshes of the mesh rule, those with {', '.join(map(str, unstable))} "
            "elements have eigenvalues with positive real part (both wheels in contact)")
    if real is not None and real > 0:
        text += f"; E = 64: +{real:.3g} 1/s at {magnitude:.3g} rad/s"
    if eigenvalues.patch_mean.get(64) is not None:
        text += f" (with the patch-mean reading: {eigenvalues.patch_mean[64]:.3g} 1/s)"
    text += ". "
    growth = _growth_under_alpha(eigenvalues, setting.time_step)
    if growth:
        text += (f"Generalized-alpha at dt turns that growth into {growth[1.0]:.2g} 1/s "
                 f"(rho_inf = 1) or into a decay at {-growth[0.9]:.3g} 1/s (rho_inf = 0.9). ")
    by_model = bonded.by_model
    if setting.levels.duration >= 3.0 and 64 in by_model and 128 in by_model:
        text += ("With rho_inf = 1 it shows: separation off, the largest Qbar difference to the "
                 f"exact Galerkin road in the last 0.5 s of the run is "
                 f"{by_model[64].qbar_vs_exact_late:.3g} N at E = 64 against "
                 f"{by_model[128].qbar_vs_exact_late:.3g} N at E = 128. ")
    text += "The 128- and 256-element meshes used as the finest levels are stable."
    return text


def _consequences_section(setting, bonded, switch_times):
    """What the comparison means for a reference solution."""
    dt = setting.time_step
    fem = bonded.by_model[max(setting.levels.bonded_fem)]
    substeps = setting.levels.substep_fem[0][1]
    return Section(text=(
        "**Consequences for a reference.** (1) Separation-off vehicle histories of the FE road "
        f"are a sharp check of the Galerkin road ({fem.vehicle_vs_alpha:.1g} relative with the "
        "same integrator); its verifying values are not, below the "
        f"{fem.qbar_vs_exact / 1e3:.2g} kN that the unresolved high-mode ringing makes. (2) An "
        "FE reference for switch instants needs high-frequency dissipation (rho_inf < 1) and a "
        f"time step finer than the output step: at dt = {dt:g} s its contact-loss times carry "
        f"{switch_times.total.max():.1g} s of integrator error, at dt/{substeps} "
        f"{switch_times.substep_total.max():.1g} s. (3) The exact-propagation Galerkin road "
        "with the complete basis moves its contact-loss times by "
        f"{switch_times.truncation:.1g} s from N = {setting.second_finest_modes} to "
        f"{setting.finest_modes} and is the sharper reference for them."))


def _data_section(setting, level_runs, eigenvalues, bonded, static, first_separation):
    """The raw numbers of report.json."""
    separating = [record for record in setting.runner.records
                  if record.run.option("separation")]
    return Section(data={
        "duration_s": setting.levels.duration,
        "time_step_s": setting.time_step,
        "levels": setting.levels.as_data(),
        "convergence": {str(k): [list(map(_num, row)) for row in rows]
                        for k, rows in level_runs.convergence.items()},
        "contact_loss_s": {run_label(record.run): loss_times(record.result).tolist()
                           for record in separating},
        "switches": {run_label(record.run): [[s.time, s.wheel, s.contact]
                                             for s in record.result.switches]
                     for record in separating},
        "stability": {f"{road}-{level}": list(value)
                      for (road, level), value in eigenvalues.by_model.items()},
        "bonded_order": bonded.order.order,
        "static_relative_difference": static.vehicle_relative,
        "static_road_deflection_difference_m": static.road,
        "first_separation_slope_N_per_s": first_separation.slope,
        "unstable_meshes": eigenvalues.unstable_meshes,
        "first_separation_qbar_gap": first_separation.ringing,
    })


# --------------------------------------------------------------------------
# figures
# --------------------------------------------------------------------------
def _figures_section(setting, references, level_runs, bonded):
    """The study's figures (drawn later by the report writer)."""
    return Section(figures=(_deflection_figure(setting), _forces_figure(setting, references),
                            _convergence_figure(references, level_runs),
                            _first_separation_figure(setting, references),
                            _bonded_figure(setting, bonded)))


def _in_window(result, *arrays, window=FIGURE_WINDOW):
    """``(times, *arrays)`` restricted to ``window`` (s)."""
    mask = _window(result, window)
    return (result.times[mask],) + tuple(np.asarray(a)[mask] for a in arrays)


def _deflection_figure(setting):
    curves = []
    for run in _odd_basis_runs(setting):
        result = setting.result(run)
        curves.append((run_label(run), *_in_window(result, result.road_deflection[:, 0],
                                                   result.road_deflection[:, 1])))

    def draw(figure):
        axes = figure.subplots(1, 3, sharex=True)
        for label, t, left, right in curves:
            axes[0].plot(t, left * 1e3, label=label, lw=1)
            axes[1].plot(t, right * 1e3, label=label, lw=1)
            axes[2].plot(t, (left - right) * 1e3, label=label, lw=1)
        for ax, title in zip(axes, ("under the left wheel", "under the right wheel",
                                    "left minus right")):
            ax.set_title(title, fontsize=9)
            ax.set_xlabel("t, s")
            ax.grid(alpha=0.3)
        axes[0].set_ylabel("road deflection w(y_Dj), mm")
        axes[2].legend(fontsize=7)

    return Figure("cross_model_road_deflection.png",
                  "Road deflection under each wheel (separation on): the paper's odd basis "
                  "keeps the two equal; the complete basis and the FEM do not.", draw,
                  (11.0, 3.8))


def _forces_figure(setting, references):
    exact = references.galerkin
    undamped = setting.fem(FEM_RHO1_PROBE, 1.0)
    paper = setting.galerkin(setting.levels.odd[0], "odd")
    _, reference_forces = _in_window(exact, exact.tyre_forces)
    curves = []
    for label, result in ((references.galerkin_label, exact),
                          (references.fem_label, references.fem),
                          (run_label(undamped), setting.result(undamped)),
                          (run_label(paper), setting.result(paper))):
        t, forces = _in_window(result, result.tyre_forces)
        curves.append((label, t, forces / 1e3, (forces - reference_forces) / 1e3))

    def draw(figure):
        axes = figure.subplots(2, 2, sharex=True)
        for label, t, forces, difference in curves:
            for j in range(2):
                axes[0, j].plot(t, forces[:, j], label=label, lw=1)
                if label != references.galerkin_label:
                    axes[1, j].plot(t, difference[:, j], label=label, lw=0.8)
        for j, wheel in enumerate(WHEELS):
            axes[0, j].set_title(f"{wheel} wheel", fontsize=9)
            axes[1, j].set_xlabel("t, s")
            for ax in axes[:, j]:
                ax.grid(alpha=0.3)
        axes[0, 0].set_ylabel("tyre force, kN")
        axes[1, 0].set_ylabel(f"minus {references.galerkin_label}, kN")
        axes[0, 1].legend(fontsize=7)

    return Figure("cross_model_tyre_forces.png",
                  "Tyre forces (top) and their differences to the finest complete-basis "
                  "Galerkin run (bottom).", draw, (10.0, 6.0))


def _convergence_figure(references, level_runs):
    families = {key: np.array(rows, dtype=float)
                for key, rows in level_runs.convergence.items() if rows}
    exact = references.galerkin
    reference = (*loss_times(exact), exact.first_separation_time)

    def draw(figure):
        from matplotlib.ticker import NullFormatter, ScalarFormatter

        axes = figure.subplots(1, 3)
        for key, rows in families.items():
            label, style = (("Galerkin full, exact", "o-") if key == "galerkin"
                            else (f"FEM, alpha rho={key:g}", "s--"))
            for i, ax in enumerate(axes):
                ax.semilogx(rows[:, 1], rows[:, 2 + i], style, label=label, ms=4)
        for ax, title in zip(axes, ("contact loss, left wheel", "contact loss, right wheel",
                                    "first separation")):
            ax.xaxis.set_minor_formatter(NullFormatter())
            ax.xaxis.set_major_formatter(ScalarFormatter())
            ax.set_title(title, fontsize=9)
            ax.set_xlabel("road coordinates (N, or 2E)")
            ax.grid(alpha=0.3, which="both")
        for i, value in enumerate(reference):
            axes[i].axhline(value, color="k", lw=0.6, ls=":")
        axes[0].set_ylabel("s")
        axes[2].legend(fontsize=7)

    return Figure("cross_model_contact_loss_convergence.png",
                  "Contact-loss times and first separation against the number of road "
                  "coordinates; dotted: the finest Galerkin level.", draw, (11.0, 3.8))


def _first_separation_figure(setting, references):
    first = references.galerkin.first_separation_time
    zoom = (first - 1.5e-3, first + 1.5e-3)
    undamped = setting.fem(FEM_RHO1_PROBE, 1.0)
    curves = []
    for label, result in ((references.galerkin_label, references.galerkin),
                          (references.fem_label, references.fem),
                          (run_label(undamped), setting.result(undamped)),
                          (f"Galerkin full N={ALPHA_MODES} alpha rho=1",
                           references.alpha_undamped)):
        mask = _window(result, zoom)
        switch_times = [s.time for s in result.switches if zoom[0] <= s.time <= zoom[1]]
        curves.append((label, result.times[mask], result.verifying_values[mask, 1],
                       switch_times))

    def draw(figure):
        ax = figure.subplots()
        for index, (label, t, qbar, switches) in enumerate(curves):
            line, = ax.plot(t * 1e3, qbar / 1e3, ".-", lw=0.8, ms=3, label=label)
            ax.plot(np.array(switches) * 1e3, np.full(len(switches), -0.4 - 0.15 * index), "|",
                    color=line.get_color(), ms=8)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xlabel("t, ms")
        ax.set_ylabel("verifying value Qbar, right wheel, kN")
        ax.set_title("first separation: switch instants as ticks below zero", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)

    return Figure("cross_model_first_separation.png",
                  "Verifying value of the right wheel at its first separation; ticks: located "
                  "switches. Without numerical damping (rho = 1) the unresolved modes make it "
                  "cross zero several times.", draw, (8.0, 4.5))


def _bonded_figure(setting, bonded):
    exact, alpha = bonded.exact, bonded.alpha
    curves = []
    for e in [e for e in setting.levels.bonded_fem if e in (32, 64, 128, FEM_FINEST)]:
        result = setting.result(setting.fem(e, 1.0, separation=False))
        k = min(result.times.size, exact.times.size)
        difference = np.abs(result.verifying_values[:k] - exact.verifying_values[:k])
        curves.append((f"FEM E={e} - Galerkin exact", result.times[:k], difference.max(axis=1)))
    k = min(alpha.times.size, exact.times.size)
    curves.append((f"Galerkin N={ALPHA_MODES} alpha - Galerkin exact", alpha.times[:k],
                   np.abs(alpha.verifying_values[:k] - exact.verifying_values[:k]).max(axis=1)))
    finest = max(setting.levels.bonded_fem)
    result = setting.result(setting.fem(finest, 1.0, separation=False))
    curves.append((f"FEM E={finest} - Galerkin N={ALPHA_MODES} alpha (same integrator)",
                   result.times[:k],
                   np.abs(result.verifying_values[:k] - alpha.verifying_values[:k]).max(axis=1)))
    start = int(np.searchsorted(exact.times, 0.45))
    curves = [(label, t[start:], d[start:]) for label, t, d in curves]
    step = max(1, curves[0][1].size // 2000)

    def draw(figure):
        ax = figure.subplots()
        for index, (label, t, difference) in enumerate(curves):
            # envelope on blocks of `step` samples keeps the figure small
            n = (t.size // step) * step
            style = {"color": "k", "lw": 1.0} if index == len(curves) - 1 else {"lw": 0.8}
            ax.semilogy(t[:n:step],
                        np.maximum(difference[:n].reshape(-1, step).max(axis=1), 1e-2),
                        label=label, **style)
        ax.set_xlabel("t, s")
        ax.set_ylabel("max over wheels |dQbar|, N")
        ax.set_title("separation off: verifying-value differences", fontsize=9)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)

    return Figure("cross_model_bonded_qbar.png",
                  "Separation off: verifying-value differences (envelope). The FE road agrees "
                  "with the Galerkin road integrated the same way; both differ from the exact "
                  "propagation by the same kN after each bump edge.", draw, (8.0, 4.5))


# --------------------------------------------------------------------------
# the study
# --------------------------------------------------------------------------
def cross_model_study(quick=False):
    """Galerkin (complete basis) versus FEM; see the module docstring."""
    # many small dense products and eigenproblems: multithreaded BLAS only adds
    # overhead (and is badly slowed on a shared machine), as in simulate()
    with single_threaded_blas():
        return _study(bool(quick))


def _study(quick):
    setting = Setting(LEVELS[quick], paper_scenario(), Runner())
    # measurements; the order of the runs is the order of report.json's run lists
    references = _references(setting)
    eigenvalues = _eigenvalues(setting)
    level_runs = _level_runs(setting, references, eigenvalues)
    bonded = _bonded_runs(setting, eigenvalues)
    limits = _limit_runs(setting, references)
    switch_times = _switch_times(setting, references, limits)
    high_modes = _high_modes(setting)
    static = _static_agreement(setting, references)
    odd_basis = _odd_basis(setting, references, limits)
    first_separation = _first_separation(setting, references)
    sections = [
        _levels_section(setting, references, level_runs),
        _limits_section(setting, references, limits, bonded, switch_times, static),
        _bonded_section(setting, bonded, switch_times),
        _switch_section(setting, references, switch_times, high_modes, first_separation,
                        bonded),
        _odd_basis_section(setting, references, odd_basis, static),
        _static_section(static),
        _mesh_stability_section(setting, eigenvalues, bonded),
        _consequences_section(setting, bonded, switch_times),
        _figures_section(setting, references, level_runs, bonded),
        _data_section(setting, level_runs, eigenvalues, bonded, static, first_separation),
    ]
    return merge_sections("cross_model", "Galerkin (complete basis) versus the finite-element road",
                          sections)

"""Study 3: the complete-basis Galerkin road against the finite-element road.

The same vehicle on the same road beam, discretised two independent ways:
the sine series with the complete basis ``sin(n pi y / L)`` (growing ``N``,
:mod:`galerkin.road_models.sine`) and cubic-Hermite finite elements
(growing element count ``E``, :mod:`fem_reference`). For the linear,
always-in-contact problem the complete sine series is an exact modal
decomposition of the beam, so both must converge to the same solution
(MODEL_NOTES 3); with unilateral tyres only the switch instants can separate
them. The study measures how close they get, finds what limits the
agreement, and quantifies the paper's odd-basis defect (MODEL_NOTES 2.1)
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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
from galerkin.threads import single_threaded_blas

from galerkin import simulate
from galerkin.road_models.sine import galerkin_road
from galerkin.road_profile import WHEELS
from galerkin.scenario import paper_scenario
from galerkin.static import static_state
from galerkin.system import CoupledSystem
from fem_reference.road_model_fem import fem_road

from .convergence import fitted_order
from .study import Check, Figure, StudyResult, Table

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

LEVELS = {
    True: {  # quick
        "duration": QUICK_DURATION,
        "galerkin": (20, 40, 80),
        "odd": (5,),
        "fem_rho": {1.0: (16, 128), 0.9: (16, 32, 64, 128, 256)},
        "bonded_fem": (32, 64, 128, 256),
        "bonded_fem_damped": (),
        "substep_fem": ((128, 4),),
        "stability_scan": (),
    },
    False: {  # full
        "duration": 5.0,
        "galerkin": (12, 25, 50, GALERKIN_FINEST),
        "odd": (5, 50),
        "fem_rho": {1.0: (16, 32, 64, 128, 256), 0.9: (16, 32, 64, 128, 256),
                    0.8: (128, 256)},
        "bonded_fem": (16, 32, 64, 128, 256),
        "bonded_fem_damped": (128,),
        "substep_fem": ((128, 4), (256, 4)),
        "stability_scan": tuple(range(16, 129, 8)),
    },
}

FEM_FINEST = 256
"""Finest FE level (both studies)."""

FEM_RHO1_PROBE = 128
"""FE level whose undamped (rho_inf = 1) run is shown in the zoom figure."""


# --------------------------------------------------------------------------
# runs
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class Spec:
    """One simulation of the study."""

    road: str                   # "galerkin" or "fem"
    level: int                  # N or E
    basis: str = "full"
    integrator: str = "event"   # "event" (exact) or "alpha" (generalized-alpha)
    rho: float = 1.0
    substeps: int = 1
    separation: bool = True
    duration: float = 5.0

    @property
    def label(self):
        if self.road == "fem":
            text = f"FEM E={self.level} alpha rho={self.rho:g}"
        else:
            text = f"Galerkin {self.basis} N={self.level}"
            text += " exact" if self.integrator == "event" else f" alpha rho={self.rho:g}"
        if self.substeps != 1:
            text += f" dt/{self.substeps}"
        return text

    def run(self, base):
        scenario = base.replace(duration=self.duration)
        # the study computes every level's eigenvalues itself (max_real_part) and
        # integrates the unstable meshes on purpose, so simulate's guard is off
        options = dict(separation=self.separation, full_history=False,
                       tyre_reading="centre", check_stability=False)
        if self.road == "fem":
            return simulate(scenario, road="fem", elements=self.level, integrator="event-implicit",
                            spectral_radius=self.rho, substeps=self.substeps, **options)
        if self.integrator == "event":
            return simulate(scenario, road="galerkin", modes=self.level, basis=self.basis,
                            integrator="event", **options)
        return simulate(scenario, road="galerkin", modes=self.level, basis=self.basis,
                        integrator="event-implicit", spectral_radius=self.rho,
                        substeps=self.substeps, **options)


class Runs:
    """Run each :class:`Spec` once and keep the result."""

    def __init__(self, scenario):
        self.scenario = scenario
        self.results = {}

    def __call__(self, spec):
        if spec not in self.results:
            self.results[spec] = spec.run(self.scenario)
        return self.results[spec]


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
    cfg = LEVELS[quick]
    duration = cfg["duration"]
    n_fine = cfg["galerkin"][-1]
    base = paper_scenario()
    runs = Runs(base)
    dt = base.run.time_step
    vehicle = base.vehicle
    beam = base.road_beam

    def galerkin(n, basis="full", separation=True, dur=duration):
        return Spec("galerkin", n, basis=basis, separation=separation, duration=dur)

    def alpha(n, rho, separation=True, substeps=1, dur=duration):
        return Spec("galerkin", n, integrator="alpha", rho=rho, separation=separation,
                    substeps=substeps, duration=dur)

    def fem(e, rho, separation=True, substeps=1, dur=duration):
        return Spec("fem", e, integrator="alpha", rho=rho, separation=separation,
                    substeps=substeps, duration=dur)

    g_fine = galerkin(n_fine)
    g_half = galerkin(cfg["galerkin"][-2])
    f_fine = fem(FEM_FINEST, 0.9)
    a_fine = alpha(ALPHA_MODES, 0.9)
    a_rho1 = alpha(ALPHA_MODES, 1.0)
    G = runs(g_fine)
    F = runs(f_fine)
    A = runs(a_fine)
    A1 = runs(a_rho1)

    # ---------------------------------------------------------------- levels
    level_rows = []
    conv = {"galerkin": [], **{rho: [] for rho in cfg["fem_rho"]}}

    def level_row(spec, other, own=None, stability=None):
        r = runs(spec)
        rms = tyre_force_rms_difference(r, other)
        rms_own = None if own is None else float(tyre_force_rms_difference(r, own).max())
        losses = loss_times(r)
        row = [spec.label, r.road.size, spec.rho if spec.integrator != "event" else None,
               losses[0], losses[1], len(r.switches), short_separations(r),
               r.first_separation_time, float(r.tyre_forces[:, 0].max()),
               float(r.tyre_forces[:, 1].max()), float(rms[0]), float(rms[1]), rms_own,
               stability]
        level_rows.append(row)
        return r

    stability = {}
    for n in cfg["galerkin"]:
        road = galerkin_road(base, n, "full")
        stability[("galerkin", n)] = max_real_part(road, base)
        r = level_row(galerkin(n), F, G, stability[("galerkin", n)][0])
        conv["galerkin"].append((n, r.road.size, *loss_times(r), r.first_separation_time,
                                 len(r.switches)))
    fem_levels = sorted({e for levels in cfg["fem_rho"].values() for e in levels})
    fem_info = {}
    for e in fem_levels:
        road = fem_road(base, e)
        stability[("fem", e)] = max_real_part(road, base) if e <= 256 else (None, None)
        fem_info[e] = {"omega_max": road_frequency_range(road),
                       "smallest": road.description["smallest_element"],
                       "largest": road.description["largest_element"]}
    for rho, levels in cfg["fem_rho"].items():
        for e in levels:
            r = level_row(fem(e, rho), G, runs(fem(max(levels), rho)),
                          stability[("fem", e)][0])
            conv[rho].append((e, r.road.size, *loss_times(r), r.first_separation_time,
                              len(r.switches)))
    for n in cfg["odd"]:
        level_row(galerkin(n, "odd"), F, runs(galerkin(max(cfg["odd"]), "odd")),
                  max_real_part(galerkin_road(base, n, "odd"), base)[0])
    level_row(a_fine, G)
    level_row(a_rho1, G)
    levels_table = Table(
        "cross_model_levels",
        "Separation on: per discretisation level, the paper's example",
        ["model", "road_dofs", "rho_inf", "contact_loss_left_s", "contact_loss_right_s",
         "switches", "short_separations", "first_separation_s", "peak_force_left_N",
         "peak_force_right_N", "rms_force_diff_left_N", "rms_force_diff_right_N",
         "rms_force_diff_own_finest_N", "max_re_eigenvalue_1_per_s"],
        level_rows,
        note=(f"Run of {duration:g} s, output step {dt:g} s. 'exact' = event integrator "
              "(exact propagation, switches located to ~1e-14 s); 'alpha rho' = "
              "generalized-alpha at the output step with rho_inf = rho. RMS tyre-force "
              f"differences over {EVENT_WINDOW[0]}-{EVENT_WINDOW[1]} s against the other "
              f"model's finest level: Galerkin rows against {f_fine.label}, FEM and alpha rows "
              f"against {g_fine.label}; 'own finest': max over wheels against the finest "
              "level of the same family (same basis, or same rho_inf). Short separations: "
              f"shorter than {SHORT_SEPARATION * 1e3:g} ms. Last column: largest real part of the "
              "coupled system's eigenvalues, both wheels in contact (positive = unstable)."))

    # --------------------------------------------------------------- bonded
    Gb = runs(galerkin(n_fine, separation=False))
    Ab = runs(alpha(ALPHA_MODES, 1.0, separation=False))
    late = (duration - 0.5, duration)
    bonded_rows = []
    bonded = {}

    def bonded_row(spec, label=None):
        r = runs(spec)
        dq_exact, spring_exact = verifying_difference(r, Gb)
        dq_alpha, _ = verifying_difference(r, Ab)
        dq_late, _ = verifying_difference(r, Gb, late)
        row = [label or spec.label, vehicle_difference(r, Gb, Gb), vehicle_difference(r, Ab, Gb),
               dq_exact, 1.0 - spring_exact / dq_exact if dq_exact > 0 else None, dq_alpha,
               dq_late, float(np.abs(r.road_deflection - Gb.road_deflection[:r.times.size]).max())]
        bonded_rows.append(row)
        return row

    bonded_row(galerkin(cfg["galerkin"][-2], separation=False))
    bonded["alpha"] = bonded_row(alpha(ALPHA_MODES, 1.0, separation=False))
    for e in cfg["bonded_fem"]:
        bonded[e] = bonded_row(fem(e, 1.0, separation=False))
    for e in cfg["bonded_fem_damped"]:
        bonded[(e, 0.9)] = bonded_row(fem(e, 0.9, separation=False))
    bonded_table = Table(
        "cross_model_bonded",
        "Separation off (bilateral tyres): differences to the complete-basis Galerkin",
        ["model", "vehicle_rel_diff_vs_galerkin_exact", "vehicle_rel_diff_vs_galerkin_alpha",
         "max_dQbar_vs_exact_N", "damper_share_of_dQbar", "max_dQbar_vs_alpha_N",
         "max_dQbar_vs_exact_last_0.5s_N", "max_d_road_deflection_m"],
        bonded_rows,
        note=(f"Reference 'exact': {Gb.road.name} with the event integrator; reference "
              f"'alpha': {Ab.road.name} with generalized-alpha, rho_inf = 1, at dt = {dt:g} s, "
              "the FE road's integrator. Vehicle difference: max over the 4 vehicle "
              "coordinates of max_t |dq_i| / max_t |q_i - q_i(0)|. Damper share: "
              "1 - max|k_L d(dz)| / max|dQbar|, the part of the verifying-value difference "
              "that the tyre damper c_L sees through the road's point velocity."))
    fem_bonded_levels = [e for e in cfg["bonded_fem"] if e >= 32]
    order_fit = fitted_order([fem_info[e]["largest"] for e in fem_bonded_levels],
                             [bonded[e][2] for e in fem_bonded_levels])

    # ------------------------------------------------ what limits agreement
    def compare(name, a, b):
        da = loss_times(a) - loss_times(b)
        fa, fb = a.first_separation_time, b.first_separation_time
        rms = tyre_force_rms_difference(a, b)
        return [name, float(da[0]), float(da[1]),
                None if fa is None or fb is None else fa - fb,
                f"{len(a.switches)} / {len(b.switches)}", float(rms.max())]

    limit_rows = []
    limit_rows.append(compare(
        f"modal truncation: Galerkin exact N={cfg['galerkin'][-2]} - N={n_fine}",
        runs(g_half), G))
    limit_rows.append(compare(
        f"FE space, same integrator (rho 0.9): FEM E=128 - Galerkin N={ALPHA_MODES}",
        runs(fem(128, 0.9)), A))
    limit_rows.append(compare(
        f"FE space, same integrator (rho 0.9): FEM E={FEM_FINEST} - Galerkin N={ALPHA_MODES}",
        F, A))
    limit_rows.append(compare(
        f"time integration (same road): Galerkin N={ALPHA_MODES} alpha rho 0.9 - "
        f"Galerkin N={n_fine} exact", A, G))
    substep = {}
    for e, sub in cfg["substep_fem"]:
        spec = fem(e, 0.9, substeps=sub, dur=QUICK_DURATION)
        substep[(e, sub)] = runs(spec)
        limit_rows.append(compare(
            f"time step dt/{sub}: FEM E={e} rho 0.9 - Galerkin N={n_fine} exact",
            substep[(e, sub)], G))
    limit_rows.append(compare(
        f"total at dt: FEM E={FEM_FINEST} rho 0.9 - Galerkin N={n_fine} exact", F, G))
    rho1_fine = fem(max(cfg["fem_rho"][1.0]), 1.0)
    limit_rows.append(compare(
        f"no numerical damping (rho 1): FEM E={rho1_fine.level} - Galerkin N={ALPHA_MODES} "
        "alpha rho 1", runs(rho1_fine), A1))
    limit_rows.append(compare(
        f"no numerical damping (rho 1): Galerkin N={ALPHA_MODES} alpha rho 1 - "
        f"Galerkin N={n_fine} exact", A1, G))
    odd_paper = runs(galerkin(5, "odd"))
    limit_rows.append(compare(
        f"odd basis (paper) N=5 - complete basis N={n_fine}, both exact", odd_paper, G))
    limit_rows.append(compare(
        f"odd basis (paper) N=5 exact - FEM E={FEM_FINEST} rho 0.9", odd_paper, F))
    e_q, sub_q = cfg["substep_fem"][0]
    limit_rows.append(compare(
        f"odd basis (paper) N=5 exact - FEM E={e_q} rho 0.9 dt/{sub_q}", odd_paper,
        substep[(e_q, sub_q)]))
    limits_table = Table(
        "cross_model_limits",
        "Separation on: what separates the two models (a - b)",
        ["comparison_a_minus_b", "d_contact_loss_left_s", "d_contact_loss_right_s",
         "d_first_separation_s", "switches_a_b", "max_rms_force_diff_N"],
        limit_rows,
        note=(f"dt = {dt:g} s unless 'dt/k'. Substep runs last {QUICK_DURATION} s (all "
              f"switches); RMS over {EVENT_WINDOW[0]}-{EVENT_WINDOW[1]} s."))

    # ------------------------------------- the integrator and the high modes
    sigma = beam.foundation_damping / (2.0 * beam.mass_per_area)
    omega_top = fem_info[FEM_FINEST]["omega_max"]
    omega_ring = road_frequency_range(galerkin_road(base, n_fine, "full"))
    cutoff = int(round(2 * beam.length / vehicle.wheel_width))  # patch-load sinc zero

    def beam_mode(n):
        return math.sqrt((beam.foundation_stiffness + beam.bending_stiffness_per_width
                          * (n * math.pi / beam.length) ** 4) / beam.mass_per_area)

    modes = ((beam_mode(40), "beam mode n=40"),
             (omega_ring, f"beam mode n={n_fine} (Galerkin highest)"),
             (beam_mode(cutoff), f"beam mode n={cutoff} (patch-load cut-off 2L/b_L)"),
             (omega_top, f"FEM E={FEM_FINEST} highest mode"))
    ring = modes[1][1]
    top = modes[3][1]
    rho_rows = []
    decay = {}
    for rho in (1.0, 0.9, 0.8):
        for omega, what in modes:
            rate = alpha_decay_rate(rho, omega, sigma, dt)
            decay[(rho, what)] = rate
            rho_rows.append([rho, what, omega, omega * dt, sigma / omega, sigma, rate])
    rho_table = Table(
        "cross_model_high_modes",
        "Unresolved road modes under generalized-alpha at dt = 1e-4 s",
        ["rho_inf", "mode", "omega_rad_s", "omega_dt", "modal_damping_ratio",
         "exact_decay_rate_1_per_s", "numerical_decay_rate_1_per_s"],
        rho_rows,
        note=("Foundation damping is mass-proportional: every road mode decays at "
              "sigma = c_S / (2 rho h_B) whatever its frequency, i.e. with damping ratio "
              "sigma / omega. Numerical decay rate: of the free vibration of that mode "
              "propagated by generalized-alpha at dt (envelope over 1 s)."))

    # ------------------------------------------------------------- odd basis
    odd_rows = []
    quarter_key = cfg["substep_fem"][0]
    quarter = substep[quarter_key]  # the most accurate FE run (1.2 s: every switch)
    odd_specs = [galerkin(n, "odd") for n in cfg["odd"]] + [g_fine, f_fine]
    for spec in odd_specs:
        r = runs(spec)
        k = _common(r, F)
        dw = np.abs(r.road_deflection[:k] - F.road_deflection[:k]).max(axis=0)
        losses = loss_times(r)
        odd_rows.append([spec.label, wheel_deflection_difference(r), float(dw[0]), float(dw[1]),
                         losses[0], losses[1], *(losses - loss_times(F)),
                         *(losses - loss_times(G)),
                         float(tyre_force_rms_difference(r, G).max()),
                         float(tyre_force_rms_difference(r, F).max()),
                         *(losses - loss_times(quarter))])
    static_reference = static_state(CoupledSystem(
        base, galerkin_road(base, STATIC_REFERENCE_MODES, "full")))
    static_deflection = float(abs(static_reference.road_deflections[0]))
    odd_table = Table(
        "cross_model_odd_basis",
        "The paper's odd basis against the complete basis and the FEM (separation on)",
        ["model", "max_w_left_minus_w_right_m", "max_d_w_left_vs_fem_m", "max_d_w_right_vs_fem_m",
         "contact_loss_left_s", "contact_loss_right_s", "d_loss_left_vs_fem_s",
         "d_loss_right_vs_fem_s", "d_loss_left_vs_galerkin_s", "d_loss_right_vs_galerkin_s",
         "rms_force_diff_vs_galerkin_N", "rms_force_diff_vs_fem_N",
         "d_loss_left_vs_fem_quarter_step_s", "d_loss_right_vs_fem_quarter_step_s"],
        odd_rows,
        note=(f"w = road deflection under the wheel as the tyre reads it. FEM = {f_fine.label}; "
              f"FEM quarter step = FEM E={quarter_key[0]} rho 0.9 at dt/{quarter_key[1]}, the "
              "most accurate FE run (the FE result at dt carries ~2e-4 s of integrator error). "
              f"Galerkin = {g_fine.label}. Static road deflection under each wheel: "
              f"{static_deflection:.4g} m (complete series, N = {STATIC_REFERENCE_MODES})."))

    # --------------------------------------------------------------- static
    static_fem = F.static
    static_rel = float(np.abs(static_fem.coordinates[:4] - static_reference.coordinates[:4]).max()
                       / np.abs(static_reference.coordinates[:4]).max())
    static_road = float(np.abs(static_fem.road_deflections
                               - static_reference.road_deflections).max())

    # ------------------------------------------------------ stability table
    stability_rows = []
    for e in sorted(set(cfg["stability_scan"]) | set(fem_levels)):
        if ("fem", e) not in stability:
            road = fem_road(base, e)
            stability[("fem", e)] = max_real_part(road, base)
            fem_info.setdefault(e, {"smallest": road.description["smallest_element"],
                                    "largest": road.description["largest_element"]})
        re, mag = stability[("fem", e)]
        patch_mean = max_real_part(fem_road(base, e), base, tyre_reading="patch-mean")[0] \
            if e <= 128 else None
        stability_rows.append([e, fem_info[e]["smallest"], fem_info[e]["largest"], re, mag,
                               patch_mean])
    unstable = [row[0] for row in stability_rows if row[3] > 0]
    stability_table = Table(
        "cross_model_fem_stability",
        "FE road, both wheels in contact: stability of the coupled system per mesh",
        ["elements", "smallest_element_m", "largest_element_m", "max_re_eigenvalue_1_per_s",
         "abs_eigenvalue_rad_s", "max_re_patch_mean_reading_1_per_s"],
        stability_rows,
        note=("Mesh rule of fem_reference.mesh; the tyre reads the patch-centre node while "
              "its force is spread over the patch (MODEL_NOTES 2.7). Positive real part = "
              "a mode that grows (the complete sine basis: "
              f"{stability[('galerkin', n_fine)][0]:.3f} 1/s at N = {n_fine})."))

    # --------------------------------------------------------------- checks
    fem_rho09 = [runs(fem(e, 0.9)) for e in cfg["fem_rho"][0.9] if e >= 32]
    rho1_runs = [runs(fem(e, 1.0)) for e in cfg["fem_rho"][1.0]]
    extra_switches_rho1 = max(len(r.switches) for r in rho1_runs) - len(G.switches)
    switch_mismatch = max(abs(len(r.switches) - len(G.switches)) for r in fem_rho09)
    spatial = np.abs(loss_times(F) - loss_times(A))
    spatial_128 = np.abs(loss_times(runs(fem(128, 0.9))) - loss_times(A))
    temporal = np.abs(loss_times(A) - loss_times(G))
    total = np.abs(loss_times(F) - loss_times(G))
    sub_fine = substep[cfg["substep_fem"][0]]
    sub_total = np.abs(loss_times(sub_fine) - loss_times(G))
    first_total = abs(F.first_separation_time - G.first_separation_time)
    dq_fine = bonded[max(cfg["bonded_fem"])]
    dq_alpha_floor = bonded["alpha"][3]
    odd_row = odd_rows[0]
    fem_row = odd_rows[-1]
    odd_rms = odd_row[10]
    fem_rms = float(tyre_force_rms_difference(F, G).max())
    slope = _first_separation_slope(G)
    first_kink = base.profile.kink_times()[0]
    # the integrator's Qbar error just before the first separation, same road
    sep_wheel = G.switches[0].wheel
    before = _window(G, (G.first_separation_time - 0.01, G.first_separation_time - 0.5 * dt))
    k = _common(G, A)
    qbar_gap = (G.verifying_values[:k, sep_wheel] - A.verifying_values[:k, sep_wheel])[before[:k]]
    ringing = {"max_10ms_N": float(np.abs(qbar_gap).max()), "mean_10ms_N": float(qbar_gap.mean()),
               "last_sample_N": float(qbar_gap[-1]),
               "predicted_shift_s": float(abs(qbar_gap[-1] / slope)),
               "measured_shift_s": float(abs(A.first_separation_time - G.first_separation_time))}
    e64_growth = None
    if ("fem", 64) in stability and stability[("fem", 64)][0] > 0:
        re64, mag64 = stability[("fem", 64)]
        e64_growth = {rho: -alpha_decay_rate(rho, mag64, -re64, dt) for rho in (1.0, 0.9)}
    finest_stable = max(stability[("fem", e)][0] for e in (128, FEM_FINEST))

    checks = [
        Check("separation off: vehicle coordinates, FEM E=%d vs Galerkin N=%d, same integrator"
              % (max(cfg["bonded_fem"]), ALPHA_MODES), bonded[max(cfg["bonded_fem"])][2],
              -math.inf, 5e-8, "relative",
              "Measured 6e-9 at E = 256 and 9e-8 at E = 128 (5 s and 1.2 s alike): with the "
              "time integrator held fixed only the spatial error is left, and it falls like "
              "h^4; band = 7x the measured value."),
        Check("separation off: observed order of that vehicle-coordinate difference in the "
              "largest element size", order_fit.order, 3.0, 5.0, "",
              "Cubic Hermite elements: O(h^4) (fitted over E = 32..256, measured 3.5; the "
              "mesh rule's meshes are not self-similar, so +-1 around 4)."),
        Check("separation off: vehicle coordinates, FEM E=%d vs Galerkin N=%d exact"
              % (max(cfg["bonded_fem"]), n_fine), dq_fine[1], -math.inf, 2e-5,
              "relative",
              "Measured 5.9e-6 (6.2e-6 against N = 80; MODEL_NOTES 4: ~1e-6); the same as "
              "generalized-alpha on the "
              "Galerkin road itself (time-integration floor at dt = 1e-4 s); band 3x."),
        Check("separation off: max |dQbar| FEM E=%d vs Galerkin exact is the integrator's "
              "(ratio to Galerkin-alpha vs Galerkin-exact)" % max(cfg["bonded_fem"]),
              dq_fine[3] / dq_alpha_floor, 0.8, 1.25, "",
              "Measured 1.00: the kN verifying-value difference of the finest FE road equals "
              "that of the Galerkin road integrated by the same generalized-alpha scheme."),
        Check("separation off: max |dQbar| FEM finest vs Galerkin exact", dq_fine[3], 500.0,
              5000.0, "N", "Measured 1.7 kN right after the bump edges while the vehicle "
              "coordinates agree to 6e-6: the kN-level difference of MODEL_NOTES 4."),
        Check("separation off: share of that dQbar seen by the tyre damper", dq_fine[4], 0.9,
              1.0, "", "Measured > 0.99: the spring part k_L d(dz) is a few N; the rest is "
              "c_L times the road's point-velocity difference."),
        Check("separation on: contact-loss times, FEM E=%d vs Galerkin N=%d, same integrator "
              "(rho 0.9)" % (FEM_FINEST, ALPHA_MODES), float(spatial.max()), -math.inf, 1e-5,
              "s", "Measured 2.5e-6 s (E = 128: 3.4e-5 s): spatial convergence of the "
              "switch instants with the integrator fixed; band 4x."),
        Check("separation on: contact-loss times, FEM E=%d rho 0.9 vs Galerkin N=%d exact"
              % (FEM_FINEST, n_fine), float(total.max()), -math.inf, 3e-4, "s",
              "Measured 1.8e-4 s, equal to the generalized-alpha error on the Galerkin road "
              "itself (next check): the finest levels are limited by the FE road's time "
              "integrator, not its mesh; band 3 dt."),
        Check("separation on: time-integration part (Galerkin alpha rho 0.9 vs exact)",
              float(temporal.max()), -math.inf, 3e-4, "s",
              "Measured 1.8e-4 s at dt = 1e-4 s; band 3 dt."),
        Check("separation on: contact-loss times at dt/%d, FEM E=%d rho 0.9 vs Galerkin exact"
              % (cfg["substep_fem"][0][1], cfg["substep_fem"][0][0]), float(sub_total.max()),
              -math.inf, 6e-5, "s",
              "Measured 2.0e-5 s (vs 1.5e-4 s at dt): the FE result moves onto the exact "
              "Galerkin one as its step shrinks; band 3x."),
        Check("separation on: first separation, FEM E=%d rho 0.9 vs Galerkin exact" % FEM_FINEST,
              first_total, -math.inf, 3e-4, "s", "Measured 1.8e-4 s; band 3 dt."),
        Check("separation on: switch count of FEM rho 0.9 (E >= 32) minus Galerkin's",
              float(switch_mismatch), 0.0, 0.0, "",
              "Measured 0: with numerical damping of the unresolved modes every FE level "
              "from 32 elements sees the 4 switches of the Galerkin road."),
        Check("separation on: extra switches of FEM rho 1 over Galerkin (spurious chatter)",
              float(extra_switches_rho1), 2.0, math.inf, "",
              "Measured 10-30 extra switches (short separations around the true instants): "
              "undamped Nyquist ringing of the unresolved modes. The Galerkin road with the "
              "same integrator chatters too (8-10 switches)."),
        Check("odd basis: max |w_left - w_right|", odd_row[1], -math.inf, 1e-15, "m",
              "Equal by construction (every odd mode is symmetric about L/2); measured "
              "9e-19 m, round-off of sin at the two wheel positions."),
        Check("FEM: max |w_left - w_right| relative to the static deflection",
              fem_row[1] / static_deflection, 1.0, math.inf, "",
              "Measured 2.2: just after the right bump starts the road under the right wheel "
              "sinks 1.3 mm more than under the left - motion the odd basis cannot have."),
        Check("odd basis: RMS tyre-force error over the FEM-Galerkin difference",
              odd_rms / fem_rms, 3.0, math.inf, "",
              "Measured 7.3: over 0.45-1.2 s the paper's odd basis (N = 5) misses 1.14 kN RMS "
              "of tyre force, the complete basis and the FEM differ by 156 N."),
        Check("static state: FEM E=%d vs complete series N=%d, vehicle coordinates"
              % (FEM_FINEST, STATIC_REFERENCE_MODES), static_rel, -math.inf, 2e-9, "relative",
              "Measured 1.1e-10 (9e-12 m on the axle): O(h^4) nodal accuracy, 1.2e-6 m at 16 "
              "elements divided by ~16 per halving; band 18x."),
        Check("FE road E=128 and E=%d: coupled system stable (max Re eigenvalue)" % FEM_FINEST,
              finest_stable, -math.inf, 0.0, "1/s",
              "The finest meshes are stable (-1.36 1/s, the vehicle's slowest mode); some "
              "meshes of 40-80 elements are not (table cross_model_fem_stability)."),
    ]

    # --------------------------------------------------------------- figures
    figures = _figures(runs, cfg, G, F, A, conv, odd_specs, g_fine, f_fine, fem, galerkin,
                       Gb, Ab, duration)

    # ------------------------------------------------------------------ text
    e64 = stability.get(("fem", 64), (None, None))
    text = _text(locals())

    data = {
        "duration_s": duration,
        "time_step_s": dt,
        "levels": {str(k): v if not isinstance(v, dict) else {str(a): b for a, b in v.items()}
                   for k, v in cfg.items()},
        "convergence": {str(k): [list(map(_num, row)) for row in v] for k, v in conv.items()},
        "contact_loss_s": {spec.label: loss_times(r).tolist() for spec, r in runs.results.items()
                           if spec.separation},
        "switches": {spec.label: [[s.time, s.wheel, s.contact] for s in r.switches]
                     for spec, r in runs.results.items() if spec.separation},
        "stability": {f"{k[0]}-{k[1]}": list(v) for k, v in stability.items()},
        "bonded_order": order_fit.order,
        "static_relative_difference": static_rel,
        "static_road_deflection_difference_m": static_road,
        "first_separation_slope_N_per_s": slope,
        "unstable_meshes": unstable,
        "first_separation_qbar_gap": ringing,
    }
    return StudyResult(
        key="cross_model", title="Galerkin (complete basis) versus the finite-element road",
        text=text, tables=[levels_table, limits_table, bonded_table, rho_table, odd_table,
                           stability_table],
        figures=figures, checks=checks, data=data)


def _num(value):
    if value is None:
        return None
    return float(value) if isinstance(value, (float, np.floating)) else int(value)


# --------------------------------------------------------------------------
# figures
# --------------------------------------------------------------------------
def _figures(runs, cfg, G, F, A, conv, odd_specs, g_fine, f_fine, fem, galerkin, Gb, Ab,
             duration):
    window = (0.45, 1.2)

    def cut(result, *arrays):
        mask = _window(result, window)
        return (result.times[mask],) + tuple(np.asarray(a)[mask] for a in arrays)

    deflection_curves = []
    for spec in odd_specs:
        r = runs(spec)
        deflection_curves.append((spec.label, *cut(r, r.road_deflection[:, 0],
                                                   r.road_deflection[:, 1])))

    def draw_deflection(figure):
        axes = figure.subplots(1, 3, sharex=True)
        for label, t, left, right in deflection_curves:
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

    rho1_spec = fem(FEM_RHO1_PROBE, 1.0)
    R1 = runs(rho1_spec)
    force_curves = []
    for label, r in ((g_fine.label, G), (f_fine.label, F), (rho1_spec.label, R1),
                     (odd_specs[0].label, runs(odd_specs[0]))):
        t, f = cut(r, r.tyre_forces)
        _, ref = cut(G, G.tyre_forces)
        force_curves.append((label, t, f / 1e3, (f - ref) / 1e3))

    def draw_forces(figure):
        axes = figure.subplots(2, 2, sharex=True)
        for label, t, f, d in force_curves:
            for j in range(2):
                axes[0, j].plot(t, f[:, j], label=label, lw=1)
                if label != g_fine.label:
                    axes[1, j].plot(t, d[:, j], label=label, lw=0.8)
        for j, wheel in enumerate(WHEELS):
            axes[0, j].set_title(f"{wheel} wheel", fontsize=9)
            axes[1, j].set_xlabel("t, s")
            for ax in axes[:, j]:
                ax.grid(alpha=0.3)
        axes[0, 0].set_ylabel("tyre force, kN")
        axes[1, 0].set_ylabel(f"minus {g_fine.label}, kN")
        axes[0, 1].legend(fontsize=7)

    conv_data = {k: np.array(v, dtype=float) for k, v in conv.items() if v}

    def draw_convergence(figure):
        from matplotlib.ticker import NullFormatter, ScalarFormatter

        axes = figure.subplots(1, 3)
        for key, rows in conv_data.items():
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
        ref = loss_times(G)
        for i, value in enumerate((ref[0], ref[1], G.first_separation_time)):
            axes[i].axhline(value, color="k", lw=0.6, ls=":")
        axes[0].set_ylabel("s")
        axes[2].legend(fontsize=7)

    first = G.first_separation_time
    zoom = (first - 1.5e-3, first + 1.5e-3)
    zoom_curves = []
    for label, r in ((g_fine.label, G), (f_fine.label, F), (rho1_spec.label, R1),
                     (f"Galerkin full N={ALPHA_MODES} alpha rho=1", runs(
                         Spec("galerkin", ALPHA_MODES, integrator="alpha", rho=1.0,
                              duration=duration)))):
        mask = _window(r, zoom)
        switch_times = [s.time for s in r.switches if zoom[0] <= s.time <= zoom[1]]
        zoom_curves.append((label, r.times[mask], r.verifying_values[mask, 1], switch_times))

    def draw_zoom(figure):
        ax = figure.subplots()
        for index, (label, t, q, switches) in enumerate(zoom_curves):
            line, = ax.plot(t * 1e3, q / 1e3, ".-", lw=0.8, ms=3, label=label)
            ax.plot(np.array(switches) * 1e3, np.full(len(switches), -0.4 - 0.15 * index), "|",
                    color=line.get_color(), ms=8)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xlabel("t, ms")
        ax.set_ylabel("verifying value Qbar, right wheel, kN")
        ax.set_title("first separation: switch instants as ticks below zero", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)

    bonded_curves = []
    for e in [e for e in cfg["bonded_fem"] if e in (32, 64, 128, FEM_FINEST)]:
        r = runs(fem(e, 1.0, separation=False))
        k = min(r.times.size, Gb.times.size)
        bonded_curves.append((f"FEM E={e} - Galerkin exact", r.times[:k],
                              np.abs(r.verifying_values[:k] - Gb.verifying_values[:k]).max(axis=1)))
    k = min(Ab.times.size, Gb.times.size)
    bonded_curves.append((f"Galerkin N={ALPHA_MODES} alpha - Galerkin exact", Ab.times[:k],
                          np.abs(Ab.verifying_values[:k] - Gb.verifying_values[:k]).max(axis=1)))
    e_fine = max(cfg["bonded_fem"])
    r = runs(fem(e_fine, 1.0, separation=False))
    bonded_curves.append((f"FEM E={e_fine} - Galerkin N={ALPHA_MODES} alpha (same integrator)",
                          r.times[:k], np.abs(r.verifying_values[:k]
                                              - Ab.verifying_values[:k]).max(axis=1)))
    start = int(np.searchsorted(Gb.times, 0.45))
    bonded_curves = [(label, t[start:], d[start:]) for label, t, d in bonded_curves]
    step = max(1, bonded_curves[0][1].size // 2000)

    def draw_bonded(figure):
        ax = figure.subplots()
        for index, (label, t, d) in enumerate(bonded_curves):
            # envelope on blocks of `step` samples keeps the figure small
            n = (t.size // step) * step
            style = {"color": "k", "lw": 1.0} if index == len(bonded_curves) - 1 else {"lw": 0.8}
            ax.semilogy(t[:n:step], np.maximum(d[:n].reshape(-1, step).max(axis=1), 1e-2),
                        label=label, **style)
        ax.set_xlabel("t, s")
        ax.set_ylabel("max over wheels |dQbar|, N")
        ax.set_title("separation off: verifying-value differences", fontsize=9)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)

    return [
        Figure("cross_model_road_deflection.png",
               "Road deflection under each wheel (separation on): the paper's odd basis keeps "
               "the two equal; the complete basis and the FEM do not.", draw_deflection,
               (11.0, 3.8)),
        Figure("cross_model_tyre_forces.png",
               "Tyre forces (top) and their differences to the finest complete-basis Galerkin "
               "run (bottom).", draw_forces, (10.0, 6.0)),
        Figure("cross_model_contact_loss_convergence.png",
               "Contact-loss times and first separation against the number of road "
               "coordinates; dotted: the finest Galerkin level.", draw_convergence,
               (11.0, 3.8)),
        Figure("cross_model_first_separation.png",
               "Verifying value of the right wheel at its first separation; ticks: located "
               "switches. Without numerical damping (rho = 1) the unresolved modes make it "
               "cross zero several times.", draw_zoom, (8.0, 4.5)),
        Figure("cross_model_bonded_qbar.png",
               "Separation off: verifying-value differences (envelope). The FE road agrees with "
               "the Galerkin road integrated the same way; both differ from the exact "
               "propagation by the same kN after each bump edge.", draw_bonded, (8.0, 4.5)),
    ]


# --------------------------------------------------------------------------
# text
# --------------------------------------------------------------------------
def _text(v):
    """Markdown findings, from the measured numbers in ``v`` (the study's locals)."""
    cfg, G, F, A1 = v["cfg"], v["G"], v["F"], v["A1"]
    sigma, dt, duration = v["sigma"], v["dt"], v["duration"]
    decay, ring, top = v["decay"], v["ring"], v["top"]
    n_fine, runs, fem = v["n_fine"], v["runs"], v["fem"]
    bonded = v["bonded"]
    e_b = max(cfg["bonded_fem"])
    spatial, temporal, total, sub_total = (v["spatial"], v["temporal"], v["total"],
                                           v["sub_total"])
    sub_key = cfg["substep_fem"][0]
    odd_row, fem_row = v["odd_row"], v["fem_row"]
    ringing = v["ringing"]
    truncation = float(np.abs(loss_times(runs(v["g_half"])) - loss_times(G)).max())
    fem_levels = sorted({e for levels in cfg["fem_rho"].values() for e in levels})
    rho1_levels = cfg["fem_rho"][1.0]
    rho1_switches = [len(runs(fem(e, 1.0)).switches) for e in rho1_levels]
    paragraphs = [
        "**What is compared.** The paper's example (Sec. 4) with the complete sine basis "
        f"(N = {', '.join(map(str, cfg['galerkin']))}; exact propagation) and with the "
        f"cubic-Hermite FE road (E = {', '.join(map(str, fem_levels))} elements; "
        f"generalized-alpha at the output step dt = {dt:g} s, rho_inf = "
        f"{', '.join(f'{r:g}' for r in cfg['fem_rho'])}), with separation on and off, over "
        f"{duration:g} s. To tell the spatial from the temporal part of every difference the "
        f"Galerkin road is also run with the FE road's integrator (N = {ALPHA_MODES}).",

        "**The two discretisations agree: with the integrator held fixed the FE road "
        "converges onto the Galerkin road.** Separation off, the vehicle coordinates of "
        f"FEM E = {e_b} and Galerkin N = {ALPHA_MODES} (both generalized-alpha, rho_inf = 1) "
        f"differ by {bonded[e_b][2]:.2g} relative, falling with the largest element size at "
        f"order {v['order_fit'].order:.2f} (cubic Hermite: 4; the mesh rule's meshes are not "
        f"self-similar); their verifying values by {bonded[e_b][5]:.3g} N at most. Separation "
        f"on (rho_inf = 0.9) the contact-loss times of FEM E = {FEM_FINEST} and Galerkin "
        f"N = {ALPHA_MODES} agree to {spatial.max():.2g} s (E = 128: "
        f"{v['spatial_128'].max():.2g} s), with the same {len(F.switches)} switches. The static "
        f"states agree to {v['static_rel']:.1g} relative ({v['static_road']:.1g} m of road "
        f"deflection) at E = {FEM_FINEST}.",

        "**Against the exact propagation the finest levels stop at the FE road's time "
        "integrator, not at its mesh.** Separation off, FEM E = "
        f"{e_b} and Galerkin N = {n_fine} (exact) agree to {bonded[e_b][1]:.2g} relative in the "
        "vehicle coordinates, yet their verifying values Qbar differ by up to "
        f"{bonded[e_b][3]:.3g} N - as much as the Galerkin road itself integrated by "
        f"generalized-alpha ({bonded['alpha'][3]:.3g} N); {100 * bonded[e_b][4]:.1f} % of it is "
        "the tyre damper term c_L d(dz)/dt, i.e. the road's point velocity. Separation on, the "
        f"contact-loss times of FEM E = {FEM_FINEST} (rho_inf 0.9) and Galerkin N = {n_fine} "
        f"differ by {total[0]:.2g} s (left) and {total[1]:.2g} s (right), and generalized-alpha "
        f"on the Galerkin road alone makes {temporal[0]:.2g} s and {temporal[1]:.2g} s. With the "
        f"step divided by {sub_key[1]} (FEM E = {sub_key[0]}) the difference drops to "
        f"{sub_total.max():.2g} s. Modal truncation of the Galerkin road (N = "
        f"{cfg['galerkin'][-2]} vs {n_fine}) moves them by {truncation:.2g} s.",

        "**Mechanism.** Where the road slope jumps (bump start and end) the tyre damper force "
        "jumps by c_L times the jump of dr/dt; this step load on the patch excites every beam "
        "mode, and the tyre damper reads the beam's point velocity. The foundation damping is "
        "mass-proportional, so every road mode decays at the same rate sigma = c_S/(2 rho h_B) "
        f"= {sigma:.3g} 1/s (e-folding time {1 / sigma:.3g} s; damping ratio "
        f"{sigma / v['omega_ring']:.1e} at {v['omega_ring']:.3g} rad/s, "
        f"{sigma / v['omega_top']:.1e} at the FE road's top {v['omega_top']:.3g} rad/s). The "
        f"first separation comes {G.first_separation_time - v['first_kink']:.3g} s after the "
        f"first bump edge, and there Qbar crosses zero slowly ({v['slope']:.3g} N/s). In "
        "the 10 ms before it, the Qbar of the same Galerkin road integrated exactly and by "
        "generalized-alpha (rho_inf 0.9) differ by up to "
        f"{ringing['max_10ms_N']:.3g} N, oscillating (mean {ringing['mean_10ms_N']:.2g} N); at the "
        f"last sample before the switch by {ringing['last_sample_N']:.3g} N, which divided by "
        f"the slope predicts a {ringing['predicted_shift_s']:.2g} s shift of the instant - "
        f"measured: {ringing['measured_shift_s']:.2g} s. At dt = {dt:g} s modes above "
        f"{1 / dt:.0e} rad/s have omega dt > 1 ({v['omega_ring'] * dt:.3g} for the Galerkin "
        f"road's top mode, {v['omega_top'] * dt:.3g} for the FE road's). Generalized-alpha with "
        "rho_inf = 1 (trapezoidal) turns such a mode into a Nyquist oscillation and all but "
        f"removes its physical damping: numerical decay rate {decay[(1.0, ring)]:.2g} and "
        f"{decay[(1.0, top)]:.2g} 1/s instead of {sigma:.3g} 1/s (table "
        "cross_model_high_modes; ~4 sigma / (omega dt)^2). "
        + _late_ringing_text(v)
        + "That undamped ringing makes Qbar "
        "cross zero several times around each true separation: FEM with rho_inf = 1 has "
        f"{', '.join(map(str, rho1_switches))} switches (E = {', '.join(map(str, rho1_levels))}) "
        f"where the exact Galerkin road has {len(G.switches)}, and the Galerkin road with the "
        f"same integrator has {len(A1.switches)} - so the chatter is the integrator's treatment "
        "of unresolved, nearly undamped modes, not the FE space. rho_inf = 0.9 damps them at "
        f"{decay[(0.9, top)]:.3g} 1/s"
        + (", and from 32 elements up every FE level has the Galerkin road's switch count"
           if v["switch_mismatch"] == 0 else "")
        + f". What is left is the physical ringing of the modes between {1 / dt:.0e} rad/s and "
        f"the patch-load cut-off (n ~ 2L/b_L = {v['cutoff']}, {v['modes'][2][0]:.3g} rad/s), "
        "which no integrator at dt reproduces: the 1e-4 s-level switch-time error above.",

        "**FE meshes that are unstable.** With the tyre reading the patch-centre node and "
        "loading the whole patch the coupling is not symmetric (MODEL_NOTES 2.6-2.7). "
        + _instability_text(v),

        "**The paper's odd basis.** Its modes are all symmetric about the road centre, so the "
        f"road deflects identically under both wheels (max |w_left - w_right| = "
        f"{odd_row[1]:.1g} m, round-off), while the FEM's differ by up to "
        f"{fem_row[1] * 1e3:.3g} mm - {fem_row[1] / v['static_deflection']:.2g} times the static "
        f"deflection ({v['static_deflection'] * 1e3:.3g} mm) - just after the right bump starts. "
        f"Against the FEM the paper's model (odd, N = 5) misses the road deflection under the "
        f"wheels by up to {max(odd_row[2], odd_row[3]) * 1e3:.3g} mm; its contact-loss times "
        f"differ by {odd_row[8]:+.2g} s (left) and {odd_row[9]:+.2g} s (right) from the complete "
        f"basis and by {odd_row[12]:+.2g} s and {odd_row[13]:+.2g} s from the FEM at dt/"
        f"{sub_key[1]} (the FEM at dt: {odd_row[6]:+.2g} s and {odd_row[7]:+.2g} s, inside its "
        f"own integrator error); its tyre forces differ by {odd_row[10]:.3g} N RMS from the "
        f"complete basis, against {v['fem_rms']:.3g} N between the complete basis and the FEM. "
        + (f"More odd modes do not help: N = {cfg['odd'][-1]} still misses "
           f"{odd_rows_last(v)[10]:.3g} N RMS and the road deflection under the wheels by "
           f"{max(odd_rows_last(v)[2], odd_rows_last(v)[3]) * 1e3:.3g} mm."
           if len(cfg["odd"]) > 1 else ""),

        "**Consequences for a reference.** (1) Separation-off vehicle histories of the FE road "
        f"are a sharp check of the Galerkin road ({bonded[e_b][2]:.1g} relative with the same "
        "integrator); its verifying values are not, below the "
        f"{bonded[e_b][3] / 1e3:.2g} kN that the unresolved high-mode ringing makes. (2) An FE "
        "reference for switch instants needs high-frequency dissipation (rho_inf < 1) and a "
        f"time step finer than the output step: at dt = {dt:g} s its contact-loss times carry "
        f"{total.max():.1g} s of integrator error, at dt/{sub_key[1]} {sub_total.max():.1g} s. "
        "(3) The exact-propagation Galerkin road with the complete basis moves its contact-loss "
        f"times by {truncation:.1g} s from N = {cfg['galerkin'][-2]} to {n_fine} and is the "
        "sharper reference for them.",
    ]
    return "\n\n".join(paragraphs)


def _late_ringing_text(v):
    """Separation off, the Qbar differences that never decay with rho_inf = 1 (long runs)."""
    bonded = v["bonded"]
    if v["duration"] < 3.0 or (128, 0.9) not in bonded or 128 not in bonded:
        return ""
    fine = max(v["cfg"]["bonded_fem"])
    return ("Separation off, in the last 0.5 s of the run the Qbar differences to the exact "
            f"Galerkin road are still {bonded[128][6]:.3g} N (FEM E = 128) and "
            f"{bonded[fine][6]:.3g} N (E = {fine}) with rho_inf = 1, and "
            f"{bonded['alpha'][6]:.3g} N for the Galerkin road with the same integrator - "
            f"against {bonded[(128, 0.9)][6]:.2g} N for FEM E = 128 with rho_inf = 0.9. ")


def _instability_text(v):
    """The unstable-mesh paragraph, from the stability table and the bonded runs."""
    unstable, e64, bonded = v["unstable"], v["e64"], v["bonded"]
    if not unstable:
        return "No tested mesh of the mesh rule is unstable."
    text = (f"Of the tested meshes of the mesh rule, those with {', '.join(map(str, unstable))} "
            "elements have eigenvalues with positive real part (both wheels in contact)")
    if e64[0] is not None and e64[0] > 0:
        text += f"; E = 64: +{e64[0]:.3g} 1/s at {e64[1]:.3g} rad/s"
    rows = {row[0]: row for row in v["stability_rows"]}
    if 64 in rows and rows[64][5] is not None:
        text += f" (with the patch-mean reading: {rows[64][5]:.3g} 1/s)"
    text += ". "
    growth = v["e64_growth"]
    if growth:
        text += (f"Generalized-alpha at dt turns that growth into {growth[1.0]:.2g} 1/s "
                 f"(rho_inf = 1) or into a decay at {-growth[0.9]:.3g} 1/s (rho_inf = 0.9). ")
    if v["duration"] >= 3.0 and 64 in bonded and 128 in bonded:
        text += ("With rho_inf = 1 it shows: separation off, the largest Qbar difference to the "
                 f"exact Galerkin road in the last 0.5 s of the run is {bonded[64][6]:.3g} N at "
                 f"E = 64 against {bonded[128][6]:.3g} N at E = 128. ")
    text += "The 128- and 256-element meshes used as the finest levels are stable."
    return text


def odd_rows_last(v):
    """Row of the largest odd-basis level in the odd-basis table."""
    return v["odd_rows"][len(v["cfg"]["odd"]) - 1]

"""Speed measurements: the project's integrators against what a user would run.

Used by ``benchmarks/run.py`` (ratios, cost versus size) and by the report's
work-precision study. Timings are wall-clock, best of ``repeat`` runs in this
process; ratios measured in one run on one machine are comparable, absolute
numbers are not.

The user-style reference is :func:`solve_ivp_reference`: ``scipy.integrate.
solve_ivp`` on the first-order form of the same assembled system, with
terminal events on the verifying values and a restart in the new contact
state at every event - how one would write it with SciPy alone.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp
from galerkin.threads import single_threaded_blas

from galerkin import simulate
from galerkin.integrators import Switch, separation_intervals
from galerkin.road_models.sine import galerkin_road
from galerkin.static import static_state
from galerkin.system import CoupledSystem


def best_time(function, repeat=3):
    """Smallest wall time (s) of ``repeat`` calls, and the last return value."""
    best, value = np.inf, None
    for _ in range(repeat):
        started = time.perf_counter()
        value = function()
        best = min(best, time.perf_counter() - started)
    return best, value


def solve_ivp_reference(scenario, method="DOP853", rtol=1e-10, atol=1e-12, modes=5,
                        basis="odd"):
    """The Galerkin model integrated by ``solve_ivp`` with events and restarts.

    Returns
    -------
    dict
        ``contact_loss_time`` per wheel (s), ``switches`` (list of
        (time, wheel, contact)), ``samples`` (output count).
    """
    system = CoupledSystem(scenario, galerkin_road(scenario, modes, basis))
    n = system.size
    q0 = static_state(system).coordinates
    inverse_mass = 1.0 / np.diag(system.mass)
    profile = scenario.profile
    gradient = system.tyre_gradient
    k_tyre, c_tyre = system.tyre_stiffness, system.tyre_damping
    operators = {s: system.operators(s) for s in system.states}
    maps = {s: system.forcing_map(s) for s in system.states}
    times = np.arange(scenario.run.sample_count) * scenario.run.time_step

    def road(t):
        data = profile.polynomial(t)
        return data[:, 0], data[:, 1]

    def make_rhs(state):
        damping, stiffness = operators[state]
        forcing = maps[state]

        def rhs(t, x):
            height, rate = road(t)
            load = system.gravity_force + forcing @ np.array(
                [height[0], rate[0], height[1], rate[1]])
            return np.concatenate([x[n:], inverse_mass * (load - damping @ x[n:]
                                                          - stiffness @ x[:n])])
        return rhs

    def make_event(wheel, state):
        def event(t, x):
            height, rate = road(t)
            value = k_tyre * (gradient[wheel] @ x[:n] + height[wheel]) \
                + c_tyre * (gradient[wheel] @ x[n:] + rate[wheel])
            return value if state[wheel] else -value
        event.terminal = True
        event.direction = -1
        return event

    t, x, state = 0.0, np.concatenate([q0, np.zeros(n)]), (1, 1)
    switches, samples = [], 0
    end = float(times[-1])
    while t < end:
        remaining = times[times > t]
        solution = solve_ivp(make_rhs(state), (t, end), x, method=method, rtol=rtol,
                             atol=atol, t_eval=remaining,
                             events=[make_event(j, state) for j in range(2)])
        samples += solution.t.size
        fired = [j for j in range(2) if solution.t_events[j].size]
        if not fired:
            break
        j = min(fired, key=lambda w: solution.t_events[w][0])
        t = float(solution.t_events[j][0])
        x = solution.y_events[j][0]
        state = tuple(1 - s if i == j else s for i, s in enumerate(state))
        switches.append((t, j, state[j]))
    intervals = separation_intervals([Switch(*switch) for switch in switches], (1, 1), end)
    loss = [sum(b - a for a, b in wheel) for wheel in intervals]
    return {"contact_loss_time": {"left": loss[0], "right": loss[1]},
            "switches": switches, "samples": samples}


def contact_loss_error(candidate, reference):
    """Largest error of the per-wheel contact-loss times, s."""
    return max(abs(candidate[w] - reference[w]) for w in ("left", "right"))


def work_precision(scenario, quick=False, repeat=1):
    """Error in the contact-loss time against wall time for each method.

    Returns
    -------
    dict
        ``{method label: [(seconds, error_s), ...]}`` and the reference values.
    """
    # the reference is the exact propagation on a 4x finer internal grid
    reference = simulate(scenario, substeps=4).contact_loss_time
    points = {}

    def add(label, function, extract):
        with single_threaded_blas():
            seconds, value = best_time(function, repeat)
        points.setdefault(label, []).append(
            (seconds, max(contact_loss_error(extract(value), reference), 1e-16)))

    steps = (4e-4, 2e-4, 1e-4) if quick else (8e-4, 4e-4, 2e-4, 1e-4, 5e-5, 2.5e-5)
    for dt in steps:
        scaled = scenario.replace(time_step=dt)
        add("paper procedure (Newmark, lagged state)",
            lambda s=scaled: simulate(s, integrator="paper"), lambda r: r.contact_loss_time)
        add("event-implicit (generalized-alpha)",
            lambda s=scaled: simulate(s, integrator="event-implicit"),
            lambda r: r.contact_loss_time)
    tolerances = (1e-4, 1e-6, 1e-8) if quick else (1e-4, 1e-6, 1e-8, 1e-10)
    for rtol in tolerances:
        for method in ("DOP853", "Radau"):
            if method == "Radau" and rtol < 1e-8:
                continue  # Radau at tighter tolerances takes minutes here
            add(f"solve_ivp {method} with events",
                lambda m=method, r=rtol: solve_ivp_reference(scenario, m, r, r * 1e-2),
                lambda value: value["contact_loss_time"])
    add("event (exact propagation)", lambda: simulate(scenario), lambda r: r.contact_loss_time)
    return {"reference": reference, "points": points}


def draw_work_precision(figure, data):
    """Log-log work-precision diagram on a matplotlib Figure."""
    axes = figure.subplots()
    markers = iter("osD^v<>x+")
    for label, points in data["points"].items():
        seconds, errors = zip(*sorted(points))
        axes.loglog(seconds, errors, marker=next(markers), label=label)
    axes.set_xlabel("wall time, s")
    axes.set_ylabel("error in the contact-loss time, s")
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize=8)
    figure.tight_layout()

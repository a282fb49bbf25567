"""The two integrators on the paper's example, and the event integrator's accuracy."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from galerkin import simulate
from galerkin.errors import ChatteringError
from galerkin.integrators.common import CHATTER_COUNT, ContactTracker
from galerkin.road_models.sine import galerkin_road
from galerkin.scenario import paper_scenario
from galerkin.static import static_state
from galerkin.system import CoupledSystem

# Every switch of the paper's example happens before 1.2 s (the last one, the
# left wheel landing, is at the end of the left bump, 1.13 s).
SHORT = paper_scenario().replace(duration=1.2)


@pytest.fixture(scope="module")
def event_run():
    return simulate(SHORT)


@pytest.fixture(scope="module")
def paper_run():
    return simulate(SHORT, integrator="paper")


def _flat_switches(result):
    return sorted((s.time, s.wheel, s.contact) for s in result.switches)


def test_same_switch_sequence_and_times_within_the_paper_step(event_run, paper_run):
    """The paper's procedure knows a switch only at the grid instant after it
    (state lagged by one step), so its switch instants trail the located ones
    by up to one step, dt = 1e-4 s; trajectory differences add a fraction of
    a step. Measured: at most 4.3e-5 s. Band: 2 dt."""
    dt = SHORT.run.time_step
    exact, lagged = _flat_switches(event_run), _flat_switches(paper_run)
    assert [(w, c) for _, w, c in exact] == [(w, c) for _, w, c in lagged]
    assert len(exact) == 4
    for (t_exact, _, _), (t_paper, _, _) in zip(exact, lagged):
        assert abs(t_paper - t_exact) < 2 * dt
    for wheel in ("left", "right"):
        assert abs(paper_run.contact_loss_time[wheel]
                   - event_run.contact_loss_time[wheel]) < 2 * dt


def test_histories_agree_to_what_the_paper_step_allows(event_run, paper_run):
    """The lagged contact state makes the paper's procedure first order.
    Measured at dt = 1e-4 s: max body-bounce difference 3.0e-5 m (on a
    response of 3e-2 m), tyre forces 0.85 % of their peak. Bands: twice that."""
    bounce = np.abs(paper_run.coordinates[:, 0] - event_run.coordinates[:, 0])
    assert bounce.max() < 6e-5
    forces = np.abs(paper_run.tyre_forces - event_run.tyre_forces)
    assert forces.max() < 0.02 * event_run.tyre_forces.max()


def test_paper_procedure_converges_at_first_order():
    """Halving dt halves the difference from the exact solution (measured
    ratios 2.00 and 2.00 for dt = 2e-4, 1e-4, 5e-5 s); band (1.7, 2.3)."""
    differences = []
    for dt in (2e-4, 1e-4, 5e-5):
        scenario = SHORT.replace(time_step=dt)
        exact, paper = simulate(scenario), simulate(scenario, integrator="paper")
        differences.append(np.abs(paper.coordinates[:, 0] - exact.coordinates[:, 0]).max())
    ratios = np.array(differences[:-1]) / np.array(differences[1:])
    assert ((1.7 < ratios) & (ratios < 2.3)).all(), ratios


def _reference_switches(scenario, modes=5, basis="odd"):
    """Independent reference: DOP853 on the first-order form with terminal
    events on the verifying values and restarts, piecewise between kinks."""
    system = CoupledSystem(scenario, galerkin_road(scenario, modes, basis))
    q0 = static_state(system).coordinates
    n = system.size
    minv = 1.0 / np.diag(system.mass)
    profile = scenario.profile
    grad = system.tyre_gradient
    k_tyre, c_tyre = system.tyre_stiffness, system.tyre_damping

    def verifying(t, x):
        poly = profile.polynomial(t)
        return k_tyre * (grad @ x[:n] + poly[:, 0]) + c_tyre * (grad @ x[n:] + poly[:, 1])

    def rhs(state, piece_start):
        damping, stiffness = system.operators(state)

        def f(t, x):
            poly = profile.polynomial(piece_start)
            tau = t - piece_start
            height = poly[:, 0] + poly[:, 1] * tau + 0.5 * poly[:, 2] * tau**2
            rate = poly[:, 1] + poly[:, 2] * tau
            load = system.forcing(state, height, rate)
            return np.concatenate([x[n:], minv * (load - damping @ x[n:] - stiffness @ x[:n])])
        return f

    t, x, state = 0.0, np.concatenate([q0, np.zeros(n)]), (1, 1)
    stops = [k for k in profile.kink_times() if k < scenario.run.duration] \
        + [scenario.run.duration]
    switches = []
    for stop in stops:
        piece_start = t
        while t < stop - 1e-15:
            events = []
            for j in range(2):
                def event(tt, xx, j=j, piece_start=piece_start):
                    poly = profile.polynomial(piece_start)
                    tau = tt - piece_start
                    height = poly[j, 0] + poly[j, 1] * tau + 0.5 * poly[j, 2] * tau**2
                    rate = poly[j, 1] + poly[j, 2] * tau
                    value = k_tyre * (grad[j] @ xx[:n] + height) \
                        + c_tyre * (grad[j] @ xx[n:] + rate)
                    return value if state[j] else -value
                event.terminal = True
                event.direction = -1
                events.append(event)
            sol = solve_ivp(rhs(state, piece_start), (t, stop), x, method="DOP853",
                            rtol=1e-12, atol=1e-14, events=events)
            t, x = sol.t[-1], sol.y[:, -1]
            fired = [j for j in range(2) if sol.t_events[j].size]
            if not fired:
                break
            j = fired[0]
            state = tuple(1 - s if i == j else s for i, s in enumerate(state))
            switches.append((t, j, state[j]))
        t = stop
        # at a kink the verifying value jumps: switch if it jumped across zero
        q_bar = verifying(t, x)
        for j in range(2):
            if (q_bar[j] >= 0) != bool(state[j]):
                state = tuple(1 - s if i == j else s for i, s in enumerate(state))
                switches.append((t, j, state[j]))
    return switches


def test_switch_instants_match_an_independent_dop853_reference(event_run):
    """solve_ivp (DOP853, rtol 1e-12) with event location gives the switch
    instants to about 1e-11 s; the event integrator agrees to 1e-9 s, the
    accuracy the issue asks for (measured: 6e-15 s for N = 5, 2e-13 s for the
    full basis at N = 20)."""
    reference = _reference_switches(SHORT)
    located = _flat_switches(event_run)
    assert [(w, c) for _, w, c in located] == [(w, c) for _, w, c in reference]
    for (t_event, _, _), (t_ref, _, _) in zip(located, reference):
        assert abs(t_event - t_ref) < 1e-9


def test_switch_instants_do_not_depend_on_the_internal_step():
    """Exact propagation: refining the internal step only changes round-off.
    Measured differences ~1e-13 s; band 1e-10 s."""
    coarse = simulate(SHORT, substeps=1)
    fine = simulate(SHORT, substeps=7)
    for a, b in zip(_flat_switches(coarse), _flat_switches(fine)):
        assert a[1:] == b[1:]
        assert abs(a[0] - b[0]) < 1e-10
    assert np.max(np.abs(coarse.coordinates - fine.coordinates)) < 1e-10


def test_runs_are_bit_identical(event_run):
    again = simulate(SHORT)
    assert np.array_equal(again.coordinates, event_run.coordinates)
    assert _flat_switches(again) == _flat_switches(event_run)


def test_without_separation_the_state_never_changes():
    result = simulate(SHORT, separation=False)
    assert result.switches == []
    assert (result.contact_states == 1).all()
    assert result.tyre_forces.min() < 0.0  # the bilateral tyre pulls
    np.testing.assert_array_equal(result.tyre_forces, result.verifying_values)


def test_contact_state_agrees_with_verifying_value(event_run):
    """Away from the switch instants the recorded state is the sign of Qbar."""
    q_bar = event_run.verifying_values
    states = event_run.contact_states
    clear = np.abs(q_bar) > 1e-6 * np.abs(q_bar).max()
    assert np.array_equal((q_bar >= 0)[clear], (states == 1)[clear])
    assert (event_run.tyre_forces >= 0).all()
    assert (event_run.tyre_forces[states == 0] == 0).all()


def test_flat_road_stays_in_static_equilibrium():
    from galerkin.scenario import flat_road_scenario
    scenario = flat_road_scenario().replace(duration=0.5)
    result = simulate(scenario)
    drift = np.abs(result.coordinates - result.static.coordinates[None, :]).max()
    assert drift < 1e-12
    assert result.switches == []


def test_chattering_is_detected_not_looped():
    """Many switches of one wheel within the chatter window raise an error
    naming the time and the wheel."""
    tracker = ContactTracker((1, 1))
    with pytest.raises(ChatteringError) as caught:
        for i in range(CHATTER_COUNT + 2):
            tracker.flip(0.7 + i * 1e-12, 1)
    assert caught.value.wheel == "right"
    assert "t = 0.7" in str(caught.value)
    assert len(tracker.switches) == CHATTER_COUNT + 1


def test_event_implicit_is_second_order_and_locates_the_same_switches():
    """Generalized-alpha (rho_inf = 1 and 0.8) against exact propagation:
    halving dt divides the switch-time and bounce errors by 4 (measured
    ratios 3.9-4.1 for dt = 2e-4, 1e-4 s at the first three switches; the
    fourth is at a road-slope jump, where both are exact)."""
    for rho in (1.0, 0.8):
        errors = []
        for dt in (2e-4, 1e-4):
            scenario = SHORT.replace(time_step=dt)
            exact = simulate(scenario)
            implicit = simulate(scenario, integrator="event-implicit", spectral_radius=rho)
            assert [(s.wheel, s.contact) for s in implicit.switches] == \
                [(s.wheel, s.contact) for s in exact.switches]
            times = np.array([s.time for s in implicit.switches]) \
                - np.array([s.time for s in exact.switches])
            assert abs(times[3]) < 1e-12  # the landing at the end of the left bump
            errors.append(np.abs(times[:2]).max())
        ratio = errors[0] / errors[1]
        assert 3.5 < ratio < 4.5, (rho, errors)


def test_event_on_a_sparse_road_uses_the_implicit_integrator():
    result = simulate(SHORT.replace(duration=0.3), road="fem", elements=16)
    assert result.integrator["integrator"] == "event-implicit"
    assert result.integrator["requested"] == "event"


def test_a_bump_at_t0_switches_at_once_in_both_event_integrators():
    """A 5 cm dip under the right wheel from t = 0: the damper term makes
    Qbar = 13783 N + c_L * 4 h V / l = -29273 N at t = 0+, so the wheel leaves
    the road at t = 0 exactly (both event integrators), and the recorded
    state at t = 0 says so."""
    import dataclasses

    from galerkin.road_profile import ParabolicBumps
    scenario = dataclasses.replace(
        SHORT.replace(duration=0.5),
        profile=ParabolicBumps.single_track("right", -0.05, 0.8, start_time=0.0))
    for integrator in ("event", "event-implicit"):
        result = simulate(scenario, integrator=integrator)
        first = result.switches[0]
        assert (first.time, first.wheel, first.contact) == (0.0, 1, 0)
        assert tuple(result.contact_states[0]) == (1, 0)
        assert result.verifying_values[0, 1] == pytest.approx(-29272.50555556, rel=1e-9)

"""The contact criterion as an option of the exact integrator (galerkin.contact.CONTACT_LAWS).

``contact_law="geometric"`` keeps a tyre active only while it is compressed and pushes
(``dz >= 0`` and ``Qbar >= 0``); Eq. (6), the paper's law, stays the default. The
independent reference for both is ``solve_ivp`` with events on each law's switching
function (verification.references.solve_ivp_reference).
"""

import pytest

from galerkin import paper_scenario, simulate
from galerkin.errors import ParameterError

# every switch of the paper's example under either law happens before 1.3 s (the last
# one under the geometric law, the right wheel landing, at 1.2235 s)
WINDOW = paper_scenario().replace(duration=1.3)


def test_geometric_law_switches_more_than_equation_6():
    """The two laws differ on the paper's model: 8 switches instead of 4 (a wheel whose
    damper pushes above the road stays separated; its switches against the independent
    reference: tests/test_integrators.py)."""
    assert len(simulate(WINDOW, record="summary", contact_law="geometric").switches) == 8
    assert len(simulate(WINDOW, record="summary").switches) == 4


def test_geometric_contact_only_while_compressed():
    """Under the geometric law no output instant is in contact with the tyre stretched
    (dz < 0 beyond round-off: 1e-12 m of a 1e-2 m deflection); under Eq. (6) some are
    (the damper holds a wheel above the road), so the test tells the two apart."""
    def stretched_in_contact(result):
        return (result.contact_states == 1) & (result.tyre_deflection < -1e-12)

    assert stretched_in_contact(simulate(WINDOW)).any()
    geometric = simulate(WINDOW, contact_law="geometric")
    assert not stretched_in_contact(geometric).any()
    forces = geometric.tyre_forces
    assert forces.min() >= 0.0 and (forces[geometric.contact_states == 0] == 0.0).all()


def test_the_paper_law_is_the_default_bit_for_bit():
    default = simulate(WINDOW, record="summary")
    named = simulate(WINDOW, record="summary", contact_law="verifying-value")
    assert [(s.time, s.wheel, s.contact) for s in default.switches] == \
        [(s.time, s.wheel, s.contact) for s in named.switches]
    assert "contact_law" not in default.integrator
    assert simulate(WINDOW, record="summary",
                    contact_law="geometric").integrator["contact_law"] == "geometric"


@pytest.mark.parametrize("options", [{"contact_law": "touching"},
                                     {"contact_law": "geometric", "propagation": "modal"}])
def test_bad_contact_law_options_are_named(options):
    with pytest.raises(ParameterError) as raised:
        simulate(WINDOW, record="summary", **options)
    assert raised.value.name in options


def test_the_command_line_takes_the_contact_law(capsys):
    """halfcar simulate --contact-law geometric is the Python option: the same contact-loss
    times to the last digit (one computation); a fixed-step integrator that has no such
    option refuses it by name (exit 2)."""
    import json

    from halfcar.cli import main

    scenario_loss = simulate(WINDOW, record="summary", contact_law="geometric").contact_loss_time
    assert main(["simulate", "--set", "duration=1.3", "--contact-law", "geometric", "--json",
                 "--quiet"]) == 0
    loss = json.loads(capsys.readouterr().out)["contact_loss_time_s"]
    assert (loss["left"], loss["right"]) == (scenario_loss["left"], scenario_loss["right"])
    assert main(["simulate", "--contact-law", "geometric", "--integrator", "paper",
                 "--quiet"]) == 2
    assert "contact_law = 'geometric' is not allowed" in capsys.readouterr().err

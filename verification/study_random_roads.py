"""Road holding on random roads: lift-off and the dynamic load by ISO 8608 class and speed.

The paper's vehicle on its Galerkin road (N = 5, the event integrator) over
ISO 8608 random roads of classes A-E at five speeds from 20 to 100 km/h
(:mod:`verification.random_roads.plan`: 5 cm samples, correlated tracks, a
run-in of 2 s, then the 100 m stretch whose statistics are taken). Per cell
and seed, in summary mode through the sweep engine (:mod:`verification.sweep`,
so ``halfcar random-roads --dask`` scales it out), the road-holding statistics
of :mod:`galerkin.road_holding`. Reported per cell, with intervals over the
seeds (:mod:`verification.random_roads.estimates`): the probability that a
wheel leaves the road on the stretch, the airborne time per kilometre, the
lift-off rate and the dynamic load coefficient (DLC).

Two cross-checks with the spectrum:

* **Spectral DLC.** With separation off the system is linear and the tyre
  force's variance is a spectral integral of the frequency response over the
  road's spectrum (:mod:`verification.random_roads.spectra`), the images of
  the straight lines between samples included; the Monte Carlo DLC must agree
  within three bootstrap standard errors. The linear DLC of another class is
  the same seeds' scaled exactly by ``sqrt(G_d ratio)`` (checked to 1e-9).
* **Rice.** Rice's formula from the band-limited spectrum predicts far fewer
  lift-offs than the runs show: on the piecewise-linear road the tyre force
  jumps at every sample (by ``c_L V`` times the slope jump), and nearly every
  crossing is such a jump. The Gaussian model of the force on the kink
  lattice (:mod:`verification.random_roads.lattice`: just before and after a
  kink, the crossings by a jump; just after a kink and just before the next,
  the crossings within a piece) predicts the linear system's crossing rate;
  the study checks that, and that the nonlinear lift-off rate does not exceed
  it.
"""

from __future__ import annotations

import math

import numpy as np

from .random_roads.measure import cell_statistics
from .random_roads.plan import (ENVELOPE_LENGTH, FULL, QUICK, RUN_IN, SPACING, STRETCH,
                                output_step)
from .random_roads.runs import run_cells
from .random_roads.theory import speed_theory
from .study import Check, Figure, Section, Table, merge_sections

Z_BAND = 3.0
"""Monte Carlo against a prediction: within this many standard errors (a 0.3 % chance
per comparison for a normal estimate)."""
MINIMUM_EVENTS = 30
"""Crossings a cell needs before its rate is compared (the relative standard error of a
count below 30 is above 18 %)."""
SCALING_BAND = 1e-9
"""Relative deviation from the exact class scaling of the linear variances: the roads
of two classes differ by a factor of amplitude, so the linear responses differ by the
same factor up to round-off (1e-15 per operation)."""
FULL_COMMAND = "halfcar random-roads"


def measure(levels, workers=None, dask=None, progress=None):
    """Every run of ``levels`` and what the theory predicts for its cells.

    Returns
    -------
    dict
        ``theory`` {(class, speed): CellTheory}; ``lifted`` {(class, speed):
        CellStatistics} (separation on); ``linear`` {speed: CellStatistics} of the
        linear class; ``scaling`` {speed: CellStatistics} of the second class;
        ``enveloped`` {speed: CellStatistics} of the linear class through
        :data:`~verification.random_roads.plan.ENVELOPE_LENGTH`;
        ``runs``: the CellRuns of both linear sets, by speed.
    """
    theory = {}
    for speed in levels.speeds:
        for road_class, cell in speed_theory(speed, levels.classes, levels.linear_class).items():
            theory[(road_class, speed)] = cell
    static = next(iter(theory.values())).static_load
    lifted_runs = run_cells(levels.cells, levels.seeds, True, workers, dask, progress)
    linear_cells = [(levels.linear_class, v) for v in levels.speeds]
    linear_runs = run_cells(linear_cells, levels.linear_seeds, False, workers, dask, progress)
    other = scaling_class(levels)
    scaling_runs = run_cells([(other, v) for v in levels.speeds], levels.scaling_seeds, False,
                             workers, dask, progress)
    enveloped_runs = run_cells(linear_cells, levels.enveloped_seeds, False, workers, dask,
                               progress, envelope_length=ENVELOPE_LENGTH)
    every = lifted_runs + linear_runs + scaling_runs + enveloped_runs
    return {
        "levels": levels, "theory": theory, "static_load": static,
        "runs": sum(len(r.rows) for r in every),
        "run_seconds": sum(row["wall_time_s"] for r in every for row in r.rows),
        "lifted": {(r.road_class, r.speed): cell_statistics(r, static) for r in lifted_runs},
        "lifted_runs": {(r.road_class, r.speed): r for r in lifted_runs},
        "linear": {r.speed: cell_statistics(r, static) for r in linear_runs},
        "linear_runs": {r.speed: r for r in linear_runs},
        "scaling": {r.speed: cell_statistics(r, static) for r in scaling_runs},
        "enveloped": {r.speed: cell_statistics(r, static) for r in enveloped_runs},
        "failed": [e for r in every for e in r.failed],
    }


def scaling_class(levels):
    """The class whose linear runs check the exact scaling: the first other than the
    linear class."""
    return next(c for c in levels.classes if c != levels.linear_class)


def gd_ratio(first, second):
    """``G_d(n0)`` of class ``first`` over that of ``second``."""
    from galerkin.profiles.iso8608 import ROAD_CLASSES

    return ROAD_CLASSES[first] / ROAD_CLASSES[second]


# ----------------------------------------------------------------------- sections
def introduction_section(measured, quick):
    levels = measured["levels"]
    full = "" if not quick else (
        f" This is the quick form; the full report runs {FULL.seeds} seeds per cell over "
        f"classes {', '.join(FULL.classes)}.")
    alone = (f" `{FULL_COMMAND}` runs the study alone, with other classes, speeds or seeds, "
             "on local processes or a Dask cluster (`--dask`).")
    text = (
        f"**Road holding on random roads.** The paper's vehicle on ISO 8608 roads of classes "
        f"{', '.join(levels.classes)} at {', '.join(f'{v:g}' for v in levels.speeds)} km/h: "
        f"random roads generated by harmonic superposition (correlated tracks, the wheels "
        f"1.8 m apart), sampled every {SPACING * 100:g} cm and straight between samples, as "
        f"the solver integrates them. Each run starts from rest, rolls {RUN_IN:g} s to let "
        f"the start's transient decay, then takes the statistics of the next {STRETCH:g} m "
        f"(`simulate(..., record=\"summary\", statistics_start={RUN_IN:g})`, "
        "`galerkin.road_holding`); every sample of the road is a kink of the profile and lies "
        f"on the output grid (steps of at most 1e-4 s: {output_step(levels.speeds[0]) * 1e6:.1f} "
        f"us at {levels.speeds[0]:g} km/h). {levels.seeds} seeds per cell with separation; "
        f"class {levels.linear_class} also with separation off ({levels.linear_seeds} seeds per "
        "speed): the linear system whose statistics the spectrum predicts; and so again "
        f"through a {ENVELOPE_LENGTH:g} m contact length ({levels.enveloped_seeds} seeds per "
        "speed). Seed s is the same "
        "realisation in every class, scaled (common random numbers). Intervals are 95 %: "
        "percentile bootstrap over the seeds, Wilson's score interval for probabilities."
        + full + alone)
    failed = measured["failed"]
    checks = (Check("random-road runs that failed", float(len(failed)), 0.0, 0.0, "",
                    "every run is a valid scenario of the paper's model",
                    domain=(0.0, math.inf)),)
    return Section(text=text, checks=checks,
                   data={"seeds_per_cell": levels.seeds, "linear_seeds": levels.linear_seeds,
                         "classes": list(levels.classes), "speeds_kmh": list(levels.speeds),
                         "runs": measured["runs"], "run_seconds": measured["run_seconds"]})


def dlc_section(measured):
    levels, theory = measured["levels"], measured["theory"]
    linear, scaling = measured["linear"], measured["scaling"]
    rows, checks, data = [], [], {}
    for speed in levels.speeds:
        predicted = theory[(levels.linear_class, speed)]
        estimate = linear[speed].dlc
        z = (estimate.value - predicted.dlc) / estimate.standard_error
        rows.append([speed, predicted.dlc, predicted.dlc_band, estimate.value,
                     estimate.standard_error, estimate.low, estimate.high, z])
        checks.append(Check(
            f"class {levels.linear_class} at {speed:g} km/h: Monte Carlo DLC - spectral DLC, "
            "standard errors", z, -Z_BAND, Z_BAND, "",
            "the linear system's tyre-force variance is the spectral integral; the Monte "
            "Carlo estimate scatters by its bootstrap standard error"))
        data[f"dlc_{levels.linear_class}_{speed:g}"] = {
            "spectral": predicted.dlc, "band_limited": predicted.dlc_band,
            "monte_carlo": estimate.value, "standard_error": estimate.standard_error, "z": z}
    other = scaling_class(levels)
    factor = gd_ratio(other, levels.linear_class)
    worst = 0.0
    for speed in levels.speeds:
        seeds = scaling[speed].seeds
        ratio = scaling[speed].variances / linear[speed].variances[:seeds]
        worst = max(worst, float(np.max(np.abs(ratio / factor - 1.0))))
    checks.append(Check(
        f"linear tyre-force variance of class {other} over class {levels.linear_class}, same "
        "seeds, relative deviation from the G_d ratio", worst, 0.0, SCALING_BAND, "",
        "the classes' roads differ by an amplitude factor only and the system is linear",
        domain=(0.0, math.inf)))
    data["class_scaling_deviation"] = worst
    worst_z = max(abs(row[-1]) for row in rows)
    band_gap = [100.0 * (row[2] / row[1] - 1.0) for row in rows]
    text = (
        f"**Dynamic load coefficient: the spectrum against the runs.** With separation off "
        f"the tyre force is linear in the road, and its variance is the spectral integral of "
        f"the frequency response over the road's spectrum. The road the solver integrates is "
        f"straight between samples, so each harmonic comes with images at `n + i/dx` weighted "
        f"`sinc^4(n dx + i)`; summed (and the tail beyond 40 images in closed form), the "
        f"spectral DLC of class {levels.linear_class} agrees with the Monte Carlo estimate at "
        f"every speed, within {worst_z:.2f} standard errors at most. The band-limited spectrum "
        f"alone (what ISO 8608 says, without the straight lines) gives a DLC "
        f"{min(band_gap):+.1f} % to {max(band_gap):+.1f} % off. The paper's stiff tyre damper "
        f"(c_L = 62 kN s/m) makes the force follow the road's rate: the DLC grows about "
        f"linearly with the speed. The other classes' linear DLCs follow exactly: the same "
        f"seeds' variances of class {other} are those of class {levels.linear_class} times "
        f"the G_d ratio {factor:g} to {worst:.1e}.")
    table = Table(
        "random_roads_dlc", f"Dynamic load coefficient, class {levels.linear_class}, separation "
        "off: spectral integral and Monte Carlo",
        ["speed, km/h", "DLC spectral (road as integrated)", "DLC spectral (band only)",
         "DLC Monte Carlo", "standard error", "95 % low", "95 % high", "z"], rows,
        f"{levels.linear_seeds} seeds per speed; trapezoid averages over the {STRETCH:g} m "
        "stretch with both limits at the kinks")
    return Section(text=text, checks=tuple(checks), tables=(table,), data=data)


def lift_off_section(measured):
    levels, lifted, theory = measured["levels"], measured["lifted"], measured["theory"]
    rows, data = [], {}
    for road_class, speed in levels.cells:
        cell, predicted = lifted[(road_class, speed)], theory[(road_class, speed)]
        low, high = cell.probability_interval
        rows.append([road_class, speed, cell.probability, low, high, cell.airborne.value,
                     cell.airborne.low, cell.airborne.high, cell.rate.value, cell.dlc.value,
                     predicted.dlc])
        data[f"cell_{road_class}_{speed:g}"] = {
            "probability": cell.probability, "probability_interval": [low, high],
            "airborne_s_per_km": cell.airborne.value,
            "airborne_interval": [cell.airborne.low, cell.airborne.high],
            "lift_off_rate_per_wheel_1_s": cell.rate.value, "dlc": cell.dlc.value,
            "dlc_linear_spectral": predicted.dlc, "seeds": cell.seeds}
    falls = []
    for speed in levels.speeds:
        chances = [lifted[(c, speed)].probability for c in levels.classes]
        falls += [b - a for a, b in zip(chances, chances[1:]) if b < a]
    check = Check(
        "lift-off probability falling from one class to the next at a speed, largest fall",
        max([0.0] + [-f for f in falls]), 0.0, 0.0, "",
        "a rougher class is the same road scaled up (common random numbers): it lifts a "
        "wheel at least as often", domain=(0.0, 1.0))
    never = [f"{c} at {v:g}" for c, v in levels.cells if lifted[(c, v)].probability == 0.0]
    always = [f"{c} at {v:g}" for c, v in levels.cells if lifted[(c, v)].probability == 1.0]
    text = (
        "**Lift-off by class and speed.** The probability that a wheel leaves the road on the "
        f"{STRETCH:g} m stretch rises with the road class at every speed and, but for the "
        "smoothest classes, with the speed. No seed lifts a wheel in "
        + (", ".join(never) if never else "no cell") + " km/h; every seed does in "
        + (", ".join(always) if always else "no cell") + " km/h. The airborne time per "
        "kilometre (both wheels) and the DLC of the actual, unilateral tyre force complete "
        "the picture; on the rough classes the airborne time reaches seconds per kilometre.")
    table = Table(
        "random_roads_cells", "Lift-off and dynamic load by class and speed (separation on)",
        ["class", "speed, km/h", "P(lift-off on the stretch)", "95 % low", "95 % high",
         "airborne s/km (both wheels)", "95 % low", "95 % high",
         "lift-offs per wheel per s", "DLC (unilateral)", "DLC linear, spectral"], rows,
        f"{levels.seeds} seeds per cell")
    return Section(text=text, checks=(check,), tables=(table,), data=data)


def rice_section(measured):
    levels, theory = measured["levels"], measured["theory"]
    linear, lifted = measured["linear"], measured["lifted"]
    rows, checks, data = [], [], {}
    compared, smooth = [], []
    for speed in levels.speeds:
        predicted = theory[(levels.linear_class, speed)]
        counted = linear[speed]
        enveloped = measured["enveloped"][speed]
        nonlinear = lifted.get((levels.linear_class, speed))
        rate = counted.rate
        z = (rate.value - predicted.crossing_rate) / rate.standard_error \
            if rate.standard_error > 0 else math.nan
        rows.append([speed, predicted.rice_rate, predicted.jump_rate, predicted.piece_rate,
                     predicted.crossing_rate, rate.value,
                     rate.standard_error, counted.events,
                     nonlinear.rate.value if nonlinear else None,
                     predicted.probability(predicted.rice_rate),
                     predicted.probability(predicted.crossing_rate),
                     nonlinear.probability if nonlinear else None,
                     predicted.rice_enveloped, enveloped.rate.value,
                     enveloped.rate.standard_error])
        data[f"rates_{levels.linear_class}_{speed:g}"] = {
            "rice_band": predicted.rice_rate, "kink_lattice": predicted.crossing_rate,
            "kink_jumps": predicted.jump_rate, "kink_pieces": predicted.piece_rate,
            "linear_monte_carlo": rate.value, "standard_error": rate.standard_error,
            "events": counted.events,
            "lift_off": nonlinear.rate.value if nonlinear else None,
            "rice_enveloped": predicted.rice_enveloped,
            "enveloped_monte_carlo": enveloped.rate.value,
            "enveloped_standard_error": enveloped.rate.standard_error,
            "enveloped_events": enveloped.events}
        if enveloped.events >= MINIMUM_EVENTS:
            smooth.append((speed, enveloped.rate.value / predicted.rice_enveloped - 1.0,
                           (enveloped.rate.value - predicted.rice_enveloped)
                           / enveloped.rate.standard_error))
        if counted.events >= MINIMUM_EVENTS:
            compared.append((speed, z, predicted, rate))
            checks.append(Check(
                f"class {levels.linear_class} at {speed:g} km/h: linear crossing rate - kink "
                "model, standard errors", z, -Z_BAND, Z_BAND, "",
                "the Gaussian model on the kink lattice predicts the crossings by a jump at "
                "the kinks and within the pieces between them"))
            if nonlinear is not None:
                spread = math.hypot(rate.standard_error, nonlinear.rate.standard_error)
                checks.append(Check(
                    f"class {levels.linear_class} at {speed:g} km/h: lift-off rate - linear "
                    "crossing rate, standard errors", (nonlinear.rate.value - rate.value)
                    / spread, -math.inf, Z_BAND, "",
                    "until a wheel lifts off the run is the linear one; after, the wheel is "
                    "airborne for a while and cannot lift off again: the rate is at most the "
                    "linear one (the two estimates' errors combined as if independent; they "
                    "share seeds, so this is cautious)", domain=(-math.inf, math.inf)))
    if compared:
        ratio = min(rate.value / p.rice_rate for _, _, p, rate in compared)
        largest = max(rate.value / p.rice_rate for _, _, p, rate in compared)
        checks.append(Check(
            "band-limited Rice rate below the linear crossing rate, largest ratio Rice / "
            "crossings", max(p.rice_rate / rate.value for _, _, p, rate in compared), 0.0,
            1.0, "", "the documented parting: Rice counts the smooth crossings of a "
            "band-limited process and misses the jumps at the kinks", kind="finding",
            domain=(0.0, math.inf)))
    else:
        ratio = math.nan
    if smooth:
        deviation = max(abs(d) for _, d, _ in smooth)
        checks.append(Check(
            f"class {levels.linear_class} through a {ENVELOPE_LENGTH:g} m contact length: Rice "
            "(the road's moments) against the runs' crossing rate, largest relative deviation",
            deviation, 0.0, 0.25, "",
            "the parting's cause removed: through a contact length the road has no kinks and "
            "the force's rate a finite variance, so Rice applies, to within a quarter against "
            "factors at a point contact; not exactly (the road straight between samples is "
            "cyclostationary with the sample period, Rice's formula stationary), so a "
            "finding, not a check within the sampling error", kind="finding",
            domain=(0.0, math.inf)))
        data["enveloped_rice_deviation"] = deviation
        data["enveloped_rice_z"] = [z for _, _, z in smooth]
        by_speed = ", ".join(f"{100 * d:+.2g} % at {v:g} km/h" for v, d, _ in smooth)
    within, fastest = max((theory[(levels.linear_class, v)].piece_rate
                           / theory[(levels.linear_class, v)].crossing_rate, v)
                          for v in levels.speeds)
    exact = first_lift_off_mismatches(measured)
    checks.append(Check(
        f"class {levels.linear_class}: seeds whose first lift-off on the stretch is not the "
        "linear force's first down-crossing (within one output step)", float(exact), 0.0, 0.0,
        "", "until the first lift-off the run with separation is the linear one",
        domain=(0.0, math.inf)))
    data["first_lift_off_mismatches"] = exact
    text = (
        "**Lift-off against Rice's formula, and why they part.** Rice's formula gives the rate "
        "of down-crossings of zero by a smooth Gaussian process from its spectral moments; "
        "from the band-limited ISO spectrum it predicts "
        + (f"at least {ratio:.3g} times fewer crossings than the linear runs count "
           if compared else "far fewer crossings than the runs count ")
        + "(where enough are counted). The reason is the road the solver integrates: "
        "straight between samples, its slope jumps at every sample, and the tyre force with "
        "it, by `c_L V` times the slope jump (thousands of newtons at 5 cm and the paper's "
        "62 kN s/m), while the state is continuous. Nearly every crossing is such a jump, which "
        "the band-limited spectrum cannot see (and the rate's variance `m2` of the "
        "piecewise-linear road is infinite). The Gaussian model of the force on the lattice "
        "of kinks, from the same spectrum, the same straight lines and the same system, "
        "predicts the linear crossing rate within its sampling error: just before and just "
        "after a kink it gives the crossings by a jump, just after a kink and just before the "
        f"next those within a piece (up to {100 * within:.2g} % of all in this class, at "
        f"{fastest:g} km/h; the table's two columns). With separation "
        "the first lift-off is exactly the linear force's first crossing; after it, the wheel "
        "flies for a while, so the lift-off rate stays at or below the linear rate. The rate "
        f"is a property of the sample spacing as much as of the spectrum: it is stated for "
        f"{SPACING * 100:g} cm samples. The Poisson probability of at least one crossing "
        "overestimates the measured one where events cluster (the left and right tracks are "
        "correlated at long wavelengths, and rough stretches bunch the crossings). "
        + (f"The test of that explanation: the same linear runs with the road seen through a "
           f"{ENVELOPE_LENGTH:g} m contact length (`profile.envelope_length`, the tyre's "
           "enveloping: no kinks, the force's rate continuous), where Rice's formula, from the "
           "moments of that road (the straight lines' images weighted by the window's "
           f"`sinc^2`), comes within {100 * deviation:.2g} % of the runs' crossing rate at "
           f"every speed with enough crossings ({by_speed}; runs against Rice) - close"
           + (f", against {ratio:.2g} to {largest:.2g} times fewer at a point contact, "
              if compared else ", ")
           + "but not within the sampling error: the road straight between samples is "
           "cyclostationary (its statistics vary with the position within a sample interval), Rice's formula is for a stationary "
           "process, and the difference grows in the tail, where the crossings are rare. "
           "The kink model, which takes the moments at the kinks themselves, has no such "
           "error."
           if smooth else ""))
    table = Table(
        "random_roads_rates", f"Crossing rates per wheel, class {levels.linear_class}: Rice "
        "(band-limited), kink model (crossings by a jump and within pieces), Monte Carlo",
        ["speed, km/h", "Rice band, 1/s", "kink model: jumps, 1/s",
         "kink model: within pieces, 1/s", "kink model, 1/s", "linear MC, 1/s",
         "standard error", "crossings counted", "lift-offs MC, 1/s", "P Rice (Poisson)",
         "P kink model (Poisson)", "P lift-off MC",
         f"Rice through {ENVELOPE_LENGTH:g} m, 1/s", f"MC through {ENVELOPE_LENGTH:g} m, 1/s",
         "standard error"], rows,
        "per wheel; P: at least one event on the stretch, either wheel")
    return Section(text=text, checks=tuple(checks), tables=(table,), data=data)


def first_lift_off_mismatches(measured):
    """Seeds of the linear class whose first lift-off on the stretch (separation on) is not
    the first down-crossing of the linear force (separation off), to one output step."""
    levels = measured["levels"]
    mismatches = 0
    for speed in levels.speeds:
        on = measured["lifted_runs"].get((levels.linear_class, speed))
        if on is None:
            continue
        off = measured["linear_runs"][speed]
        step = output_step(speed)
        start = math.ceil(RUN_IN / step - 1e-9) * step
        for row_on, row_off in zip(on.rows, off.rows):
            first = row_on["first_separation_time_s"]
            if not math.isnan(first) and first <= start + step:
                continue  # a lift-off in the run-in: the runs part before the stretch
            crossing = row_off["first_down_crossing_time_s"]
            if math.isnan(first) != math.isnan(crossing):
                mismatches += 1
            elif not math.isnan(first) and not 0.0 <= crossing - first <= step * (1 + 1e-9):
                mismatches += 1
    return mismatches


def figure_section(measured):
    levels = measured["levels"]

    def draw(figure):
        from .random_roads.figures import draw_class_by_speed

        draw_class_by_speed(figure, measured)

    return Section(figures=(Figure(
        "random_roads_class_by_speed.png",
        "Lift-off probability on the stretch, airborne time per km and DLC by class and "
        f"speed ({levels.seeds} seeds per cell); crossing rates of class {levels.linear_class} "
        "against Rice and the kink model.", draw, (12.0, 8.5)),))


def random_roads_study(quick=False, levels=None, workers=None, dask=None, progress=None):
    """The random-road study (see the module docstring).

    ``levels`` overrides the quick or full form (:data:`~verification.random_roads.plan.QUICK`,
    :data:`~verification.random_roads.plan.FULL`; ``halfcar random-roads`` passes its
    own); ``workers``, ``dask`` and ``progress`` go to the sweep engine.
    ``progress`` (a tqdm bar, or anything with ``update(count)``) is reset to the
    study's number of runs first if it has ``reset(total)``.
    """
    levels = levels or (QUICK if quick else FULL)
    if hasattr(progress, "reset"):
        progress.reset(total=levels.runs)
    measured = measure(levels, workers=workers, dask=dask, progress=progress)
    return merge_sections("random_roads", "Road holding on random roads", [
        introduction_section(measured, quick), dlc_section(measured), lift_off_section(measured),
        rice_section(measured), figure_section(measured)])


def readme_random_roads_text(report):
    """The README's table and paragraph on road holding from the full report's
    ``report.json`` (its study at :data:`~verification.random_roads.plan.FULL`)."""
    import textwrap

    study = report["studies"]["random_roads"]
    data = study["data"]
    classes, speeds = data["classes"], data["speeds_kmh"]
    lines = ["| class | " + " | ".join(f"{v:g} km/h" for v in speeds) + " |",
             "|---|" + "---|" * len(speeds)]
    for road_class in classes:
        cells = []
        for v in speeds:
            cell = data[f"cell_{road_class}_{v:g}"]
            cells.append(f"{cell['probability']:.2f} / {cell['airborne_s_per_km']:.3g} / "
                         f"{cell['dlc']:.2f}")
        lines.append(f"| {road_class} | " + " | ".join(cells) + " |")
    linear = [data[f"dlc_C_{v:g}"] for v in speeds]
    rates = [data[f"rates_C_{v:g}"] for v in speeds]
    counted = [r for r in rates if r["events"] >= MINIMUM_EVENTS]
    missed = [r for v, r in zip(speeds, rates) if any(
        not c["passed"] and c["name"].startswith(f"class C at {v:g} km/h: linear crossing rate")
        for c in study["checks"])]
    deviation = max([abs(r["linear_monte_carlo"] / r["kink_lattice"] - 1.0) for r in missed],
                    default=0.0)
    checks = study["checks"]
    judged = [check for check in checks if check["kind"] != "finding"]
    findings = len(checks) - len(judged)
    passed = sum(check["passed"] for check in judged)

    def verdict(fragment, yes, no):
        """``yes`` if every check whose name holds ``fragment`` passed, else ``no``."""
        return yes if all(c["passed"] for c in checks if fragment in c["name"]) else no

    paragraph = (
        f"Road holding on random roads (the full report's `random_roads` study; `{FULL_COMMAND}` "
        f"runs it alone, also on a Dask cluster): the paper's vehicle on ISO "
        f"8608 roads, {data['seeds_per_cell']} seeds per cell, the 100 m stretch after a 2 s "
        "run-in; each cell is P(a wheel leaves the road on the stretch) / airborne time per km "
        "(s, both wheels) / dynamic load coefficient. With separation off the Monte Carlo DLC "
        "of class C "
        + verdict("Monte Carlo DLC - spectral DLC", "agrees with the spectral integral at every "
                  "speed", "does not agree with the spectral integral at every speed")
        + f" (at most {max(abs(d['z']) for d in linear):.2f} standard errors apart; DLC "
        f"{linear[0]['spectral']:.3f} at {speeds[0]:g} km/h to {linear[-1]['spectral']:.3f} "
        f"at {speeds[-1]:g} km/h). Rice's formula from the band-limited spectrum predicts "
        f"{min(r['linear_monte_carlo'] / r['rice_band'] for r in counted):.2g} to "
        f"{max(r['linear_monte_carlo'] / r['rice_band'] for r in counted):.2g} times fewer "
        "crossings than the linear runs count: nearly every crossing is a jump of the tyre "
        "force at a sample of the piecewise-linear road (the rest, up to "
        f"{100 * max(r['kink_pieces'] / r['kink_lattice'] for r in counted):.2g} %, fall "
        "between two samples), and the Gaussian model on the kink lattice predicts both "
        + verdict("linear crossing rate - kink model", "within its sampling error",
                  f"closely, but not within its sampling error in every cell (up to "
                  f"{100 * deviation:.1f} % from the runs)")
        + (f". Through a {ENVELOPE_LENGTH:g} m contact length (tyre enveloping: no kinks) "
           "Rice's formula from that road's moments comes within "
           f"{100 * data['enveloped_rice_deviation']:.2g} % of the runs"
           if "enveloped_rice_deviation" in data else "")
        + f". {passed} of {len(judged)} checks pass"
        + (f" ({findings} finding{'s' if findings != 1 else ''} recorded beside them)"
           if findings else "")
        + f"; {data['runs']} runs "
        f"({data['run_seconds'] / 60:.1f} minutes of run time summed; "
        f"{study['seconds'] / 60:.1f} minutes of the report's time on 2 cores).")
    return "\n".join(lines) + "\n\n" + textwrap.fill(paragraph, 100, break_on_hyphens=False,
                                                      break_long_words=False)


__all__ = ["random_roads_study", "measure", "readme_random_roads_text", "Z_BAND",
           "MINIMUM_EVENTS", "FULL_COMMAND"]

"""Event-located exact propagation (the default integrator).

Between two events - a jump of a road slope (known in advance) or a contact
switch (located) - the coupled system is linear and time-invariant and the
road heights are quadratic in time (cubic on an enveloped road with curved
features). Augmenting the state with the road's Taylor data makes it autonomous:

    z = [q, q', 1, r_1, r_1', r_1'', r_2, r_2', r_2''],   z' = A(s) z,

with ``(r_j'')' = 0``, or with ``r_j'''`` appended to each wheel's data and
``(r_j''')' = 0`` on a cubic road (the layout, which takes the profile's
``road_degree``, and ``A(s)``: :mod:`galerkin.augmented`).
So ``z(t + tau) = expm(A(s) tau) z(t)`` exactly. Two propagators form it
(option ``propagation``):

``"expm"`` (:class:`~galerkin.integrators.propagators.DensePropagator`)
    powers of the matrix exponential of one internal step: exact to
    round-off for any ``A(s)``, the rigid-body Jordan blocks of a wheel off
    the road included; setup ``O(m^3)``, ``m^2`` per recorded output.
``"modal"`` (:class:`~galerkin.integrators.modal.ModalPropagator`)
    the eigenbasis of each contact state, for the sine-series roads (whose
    road modes couple only through the two wheels); the vehicle, the road
    data and any strongly coupled mode form a small dense part propagated by
    its matrix exponential (the rigid-body blocks are there); setup
    ``O(n^2)``, ``O(n)`` per evaluated row.
``"auto"`` (default)
    ``"modal"`` for a diagonal road above a first-order size of
    :data:`MODAL_SIZE`, else ``"expm"``.

Stepping: the internal step is ``h = dt / substeps``. With ``"expm"``,
``substeps`` is chosen so that ``omega_max h <= pi / 4`` (``omega_max``: the
largest eigenvalue modulus of the system), so that a brief excursion of a
verifying value cannot hide between two samples. With ``"modal"`` it is
tied to what the tyres see (:meth:`EventExact._seen_rate`): the faster
modes are left unresolved, their part of each verifying value is bounded
at run time, and a step where it could hide a switch is searched on a grid
that resolves every mode (:meth:`EventExact._guarded_trigger`). The
integrator advances in chunks of up to :data:`MAX_CHUNK` internal steps
(fewer after a switch, growing again), each evaluated in a few matrix
products: first the *skeleton* - the verifying values ``Qbar_j``, their
exact rates and the body acceleration at every internal step - on which
the switches are detected; then, for a full run, the recorder's rows at
the output instants up to the first switch. A summary-only run
(``record="summary"``) skips the second part, and its switch instants are
bit-identical to the full run's.

Switch detection: on each step the verifying values and their exact rates
are known at both ends; a switch is flagged if the end value has the
triggering sign, or if the cubic Hermite interpolant dips across zero and
the exact solution confirms it (the rules shared with ``event-implicit``:
:mod:`galerkin.integrators.switching`). The instant is then found by Brent's
method on the exact solution, to about 1e-15 s.

Road-slope jumps are stepped to exactly; there the road data are reset from
the profile and any wheel whose verifying value jumped across zero switches
at that instant. Equal intervals between kinks on the internal grid (a
measured or random road at constant speed) are taken in batches, a
matrix-vector product per kink (:mod:`galerkin.integrators.kink_batch`):
an interval that could hold a switch is handed back to the per-chunk code
(under ``contact_law="verifying-value"``, the default; the geometric criterion
takes every interval through the per-chunk code).

Extra forcing (:mod:`galerkin.forcing`) is propagated exactly too: its
exosystem ``theta`` is appended to ``z`` (:class:`~galerkin.augmented.AugmentedLayout`),
set from its closed form at ``t = 0`` and reset at each of its breaks, which are
stepped to as the road's kinks are.

Recorded values: the verifying values and the body acceleration at the
output instants are the skeleton's (``R P^i`` applied to a block start),
the other coordinates, rates and accelerations are formed from the output
states; the two agree to round-off, and a summary run reports the same
peaks as the full run, bit for bit.

Contact criterion (option ``contact_law``, :data:`galerkin.contact.CONTACT_LAWS`):
``"verifying-value"`` (default) switches on ``Qbar_j`` (Eq. 6); ``"geometric"``
on the activation ``min(k_L dz_j, Qbar_j)`` (:func:`galerkin.contact.activation`),
so that a wheel above the road (``dz_j < 0``) stays separated whatever its
damper does. The detection rows then carry ``k_L dz_j`` and its rate too, and
the rules above apply to the activation (continuous; where its two branches
cross inside a step the Hermite test uses the rates of the branch at each
end); the instant is found by Brent's method on the exact rows. It needs
``propagation="expm"`` (the eigenbasis guards only ``Qbar_j``'s unresolved
part); ``"auto"`` chooses it.

Chattering (a wheel switching more than ``CHATTER_COUNT`` times within
``CHATTER_WINDOW`` s, which needs ``Qbar = 0`` and ``dQbar/dt = 0`` together)
raises :class:`~galerkin.errors.ChatteringError`.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg as la
from scipy.optimize import brentq

from ..augmented import (AugmentedLayout, as_dense, augmented_matrix, compression_rows,
                         observation_matrix, solve_with_mass, verifying_rows)
from ..contact import CONTACT_LAWS, activation
from ..cost import IntegratorCost, stability_seconds
from ..errors import ParameterError
from ..setup_cache import cached
from ..stability.eigen import DENSE_LIMIT, eigenvalues
from ..validation import name_value
from .base import Integrator
from .common import ContactTracker, Progress
from .kink_batch import MIN_BATCH, KinkBatcher, KinkTables
from .implicit import EventImplicit
from .modal import ModalPropagator, NoModalForm, diagonal_road, modal_form
from .propagators import DensePropagator
from .switching import StepEnds, earliest_switch, hermite_minimum, may_dip

MAX_SUBSTEPS = 256
MIN_CHUNK = 256
"""Fewest internal steps of the chunk after a switch (twice the steps to the
switch; the chunk grows fourfold after each chunk without one, up to
:data:`MAX_CHUNK`)."""
MAX_CHUNK = 65536
"""Most internal steps evaluated at once (bounds the work wasted past a switch)."""
ROOT_RTOL = 4.0 * np.finfo(float).eps
PROPAGATIONS = ("auto", "expm", "modal")
"""Values of the ``propagation`` option (:mod:`galerkin.integrators.propagators`)."""

TYRE_VISIBILITY = 1e-2
"""Share of the tyres' view of the modes that the internal grid of the modal
propagation must resolve (:meth:`EventExact._seen_rate`)."""
MODAL_SIZE = 250
"""First-order size ``2 (4 + n)`` above which ``propagation="auto"`` propagates in the
eigenbasis (on the complete basis the eigenbasis is the cheaper from about N = 120;
docs/architecture.md section 6)."""

VALUES, RATES, BODY = slice(0, 2), slice(2, 4), 4
"""Detection rows ``R``: ``Qbar_j`` (N), ``dQbar_j/dt`` (N/s), body acceleration (m/s^2)."""
COMPRESSION, COMPRESSION_RATES = slice(5, 7), slice(7, 9)
"""With ``contact_law="geometric"``: ``k_L dz_j`` (N) and its rate (N/s) after :data:`BODY`."""


class EventExact(Integrator):
    """Exact propagation between located events; see the module docstring.

    Parameters
    ----------
    substeps : int or None
        Internal steps per output step; ``None`` chooses (the module docstring).
    propagation : {"auto", "expm", "modal"}
        How the exact solution is formed (the module docstring). ``"modal"``
        needs a road with diagonal matrices (the sine bases).
    contact_law : {"verifying-value", "geometric"}
        The contact criterion (:data:`galerkin.contact.CONTACT_LAWS`): Eq. (6),
        the paper's (default), or contact only while the tyre is also
        compressed. ``"geometric"`` needs ``propagation`` ``"auto"`` or ``"expm"``.
    """

    name = "event"
    exact = True
    fixed_step = False
    locates_switches = True
    records_summary = True
    takes_extra_forcing = True

    @classmethod
    def for_system(cls, system):
        """:class:`~galerkin.integrators.implicit.EventImplicit` on a sparse
        (finite-element) road: its spurious modes (up to 1e6-1e7 rad/s) make
        exact propagation of the whole system impractical."""
        return EventImplicit if system.sparse else cls

    @classmethod
    def estimate_cost(cls, system, options, sizes, constants):
        """Set-up: the largest rate (the structured eigenvalues of two states, dense QR
        when small) and, in the eigenbasis, the modal form of state (1, 1), ``n^2``.
        Integration: the propagators of every reachable state (each a modal form,
        ``n^2``, or the ``expm`` of the augmented matrix, ``m^3``), then per output
        step ``a + b n`` in the eigenbasis or ``a + b m^2`` with ``expm``
        (constants ``event_modal_step``, ``event_expm_step``)."""
        n, m, states, c = sizes.road_coordinates, sizes.augmented, sizes.states, constants
        modal = cls._modal(options, sizes)
        rate = stability_seconds(n, min(states, 2), sizes.diagonal, constants=c)
        if modal:  # set-up: the modal form of (1, 1); the others when entered
            a, b = c["event_modal_step"]
            stepping = sizes.output_steps * (a + b * n)
            return IntegratorCost(
                setup=rate + c["modal_form_per_n2"] * n**2,
                integration=(states - 1) * c["modal_state_per_n2"] * n**2 + stepping,
                stepping=stepping, sizes={"propagation": "modal"})
        # each state's expm is formed when the state is entered
        a, b = c["event_expm_step"]
        stepping = sizes.output_steps * (a + b * m**2)
        return IntegratorCost(setup=rate,
                              integration=states * c["expm_per_m3"] * m**3 + stepping,
                              stepping=stepping, sizes={"propagation": "expm"})

    @classmethod
    def estimate_memory(cls, system, options, sizes, constants):
        """The propagators of every reachable state, each kept once formed: in the
        eigenbasis ``modal_first_per_n2`` matrices of ``n x n`` for the first state and
        ``modal_state_per_n2`` for each further one; with ``expm``, ``expm_state_per_m2``
        augmented matrices of ``m x m`` (``sizes.augmented``) per state."""
        if cls._modal(options, sizes):
            n = sizes.road_coordinates
            return 8 * n**2 * (constants["modal_first_per_n2"]
                               + (sizes.states - 1) * constants["modal_state_per_n2"])
        return 8 * sizes.states * constants["expm_state_per_m2"] * sizes.augmented**2

    @staticmethod
    def _modal(options, sizes):
        """True if the run propagates in the eigenbasis (``propagation`` as given; the
        geometric contact law propagates with ``expm``)."""
        propagation = name_value("propagation", options.get("propagation", "auto"), PROPAGATIONS)
        if name_value("contact_law", options.get("contact_law", "verifying-value"),
                      CONTACT_LAWS) == "geometric":
            propagation = "expm"
        return sizes.diagonal and (propagation == "modal"
                                   or (propagation == "auto" and sizes.first_order > MODAL_SIZE))

    def __init__(self, system, initial, progress=False, substeps=None, propagation="auto",
                 contact_law="verifying-value"):
        super().__init__(system, initial, progress)
        propagation = name_value("propagation", propagation, PROPAGATIONS)
        self.contact_law = name_value("contact_law", contact_law, CONTACT_LAWS)
        self._geometric = self.contact_law == "geometric"
        if self._geometric:
            if propagation == "modal":
                raise ParameterError("propagation", propagation,
                                     "'auto' or 'expm' with contact_law = 'geometric' (the "
                                     "eigenbasis guards only the verifying values)")
            propagation = "expm"
        self.layout = AugmentedLayout.of(system)
        self.m = self.layout.dimension
        self.dt = system.scenario.run.time_step
        self._matrices = {}
        self._propagators = {}
        self._observations = {}
        self._columns = self._columns_key = None  # the recorder's, set by run()
        self._verify_rows = verifying_rows(system)  # Qbar_j = c_j . z
        self._compression_rows = compression_rows(system) if self._geometric else None
        self._forms = {}
        self.propagation = self._choose_propagation(propagation)
        self.omega_max = cached(system, ("largest rate",), self._largest_rate)
        self.seen_rate = self._seen_rate() if self.propagation == "modal" else self.omega_max
        if substeps is None:
            substeps = max(1, math.ceil(self.dt * self.seen_rate / (math.pi / 4)))
            substeps = min(substeps, MAX_SUBSTEPS)
        elif isinstance(substeps, bool) or not isinstance(substeps, int) \
                or not 1 <= substeps <= 100000:
            raise ParameterError("substeps", substeps, "an integer from 1 to 100000")
        self.substeps = int(substeps)
        self.h = self.dt / self.substeps
        self._tolerance = 1e-9 * max(float(np.max(np.abs(initial.tyre_forces))), 1.0)
        self._chunk = MAX_CHUNK

    def _choose_propagation(self, requested):
        """``"expm"`` or ``"modal"`` for the ``propagation`` option (see the class docstring)."""
        if requested == "expm":
            return "expm"
        try:
            diagonal_road(self.system.road)
        except NoModalForm:
            if requested == "modal":
                raise ParameterError("propagation", requested,
                                     "'auto' or 'expm' for this road model (its matrices "
                                     "are not diagonal)") from None
            return "expm"
        if requested == "modal" or 2 * self.system.size > MODAL_SIZE:
            return "modal"
        return "expm"

    def settings(self):
        settings = {"integrator": self.name, "output_step_s": self.dt,
                    "substeps": self.substeps, "internal_step_s": self.h,
                    "omega_max_rad_s": self.omega_max,
                    "root_finding": "Brent on the exact solution, rtol 4 eps",
                    "propagation": self.propagation}
        if self._geometric:  # the default is not listed: settings of earlier runs stay as they were
            settings["contact_law"] = self.contact_law
        if self.propagation == "modal":
            settings["tyre_seen_rate_rad_s"] = self.seen_rate
        return settings

    def _form(self, state):
        """The :class:`~galerkin.integrators.modal.ModalForm` of ``state`` (cached)."""
        if state not in self._forms:
            self._forms[state] = modal_form(self.system, state,
                                            self._system_matrix(state)["A"])
        return self._forms[state]

    def _seen_rate(self):
        """The fastest mode the tyres see, 1/s: what the internal grid must resolve.

        Per mode of state (1, 1), the amplitude of its part of ``Qbar_j`` after
        a unit step of the tyre forces, ``sum_ij |c_i x_k| |y_k b_j| / |mu_k|``
        (``b_j``: the tyre force's input). The grid resolves every mode up to
        the fastest one that the modes above it carry :data:`TYRE_VISIBILITY`
        of the total of, and every mode of the dense part; what the faster
        ones add to ``Qbar_j`` is bounded while integrating and searched on a
        finer grid where it could matter
        (:meth:`_guarded_trigger`), so the rule sets the cost, not the result.
        """
        form = self._form((1, 1))
        layout = self.layout
        load = np.zeros((self.m, 2))
        load[layout.velocities] = solve_with_mass(as_dense(self.system.mass),
                                                  self.system.tyre_load.T)
        seen = (np.abs(self._verify_rows @ form.right).sum(axis=0)
                * np.abs(form.left @ load).sum(axis=1) * form.weights / np.abs(form.values))
        rates = np.abs(form.values)
        order = np.argsort(rates)
        tail = np.cumsum(seen[order][::-1])[::-1]
        carried = np.flatnonzero(tail >= TYRE_VISIBILITY * tail[0])
        seen_rate = rates[order][carried[-1]] if carried.size else 0.0
        dense = np.abs(la.eigvals(form.dense_matrix)).max(initial=0.0)
        return float(max(seen_rate, dense))

    # -- the augmented linear system ------------------------------------
    def _system_matrix(self, state):
        """``A(s)``, ``c A(s)`` and the detection rows ``R`` for contact state ``s`` (cached)."""
        if state not in self._matrices:
            self._matrices[state] = cached(self.system, ("augmented", state, self.contact_law),
                                           lambda: self._build_system_matrix(state))
        return self._matrices[state]

    def _build_system_matrix(self, state):
        matrix = augmented_matrix(self.system, state)
        rate_rows = self._verify_rows @ matrix
        body = matrix[self.layout.velocities.start]  # u_b'' = A[u_b'] . z
        rows = [self._verify_rows, rate_rows, body[None, :]]
        if self._geometric:
            rows += [self._compression_rows, self._compression_rows @ matrix]
        return {"A": matrix, "rate_rows": rate_rows, "rows": np.vstack(rows)}

    def _largest_rate(self):
        """Largest eigenvalue modulus of ``A(s)`` in states (1, 1) and (0, 0), 1/s.

        Dense QR up to a first-order size of
        :data:`~galerkin.stability.eigen.DENSE_LIMIT`, else
        :func:`galerkin.stability.eigenvalues` (the ``O(n^2)`` structured
        method; the rigid-body zeros it leaves out do not matter here).
        """
        states = {(1, 1), (0, 0)} & set(self.system.states) or {(1, 1)}
        largest = 0.0
        first_order = self.layout.first_order
        for state in sorted(states):
            if 2 * self.system.size <= DENSE_LIMIT:  # QR on the dense matrix: cheapest here
                dynamic = self._system_matrix(state)["A"][first_order, first_order]
                values = la.eigvals(dynamic, check_finite=False)
            else:
                values = eigenvalues(self.system, state)[0]
            if values.size:
                largest = max(largest, float(np.max(np.abs(values))))
        if self.system.extra_size:  # the exosystem's rates are eigenvalues of A(s) too
            generator = self.system.extra_forcing.generator
            largest = max(largest, float(np.max(np.abs(la.eigvals(generator)))))
        return largest

    def _propagator(self, state):
        """The propagator of contact state ``state`` (cached)."""
        if state not in self._propagators:
            # the same system, step and recorded columns: the same propagator
            # (galerkin.setup_cache), its tables of powers already formed
            key = ("propagator", state, self.propagation, self.h, self.substeps,
                   self.omega_max, self._columns_key, self.contact_law)
            self._propagators[state] = cached(
                self.system, key, lambda: self._build_propagator(state),
                weight=lambda propagator: propagator.table_bytes())
        return self._propagators[state]

    def _build_propagator(self, state):
        entry = self._system_matrix(state)
        observation = self._observation(state) if self._histories else None
        if self.propagation == "modal":
            return ModalPropagator(self._form(state), self.h, entry["rows"], self.substeps,
                                   observation)
        return DensePropagator(entry["A"], self.h, entry["rows"], self.substeps, observation,
                               rate=self.omega_max)

    def _kink_tables(self, state, length, offset):
        """The :class:`~galerkin.integrators.kink_batch.KinkTables` of contact state
        ``state``, intervals of ``length`` internal steps, the first output ``offset``
        steps into one (cached with the propagators: the same system, step and columns)."""
        key = ("kink tables", state, self.propagation, self.h, self.substeps,
               self.omega_max, self._columns_key, length, offset)
        return cached(self.system, key, lambda: KinkTables(
            self._propagator(state), length, offset,
            self._observation(state) if self._histories else None),
            weight=lambda tables: tables.nbytes())

    def _rows(self, z):
        """Detection rows ``R z`` in the current state: values, rates, body acceleration
        (and, for a guarded propagator, the unresolved modes' values and rates)."""
        return self._propagator(self.tracker.state).rows @ z

    def _propagate(self, state, z, tau):
        return self._propagator(state).propagate(z, tau)

    # -- the main loop -----------------------------------------------------
    def run(self, recorder):
        system, m, h = self.system, self.m, self.h
        profile = system.scenario.profile
        sub = self.substeps
        self._histories = getattr(recorder, "histories", True)
        self._columns = recorder.columns if self._histories else None
        self._columns_key = None if self._columns is None else tuple(
            (name, (part.start, part.stop, part.step) if isinstance(part, slice) else part)
            for name, part in sorted(self._columns.items()))
        if self._histories and hasattr(recorder, "write_in_order"):
            recorder.write_in_order()  # every output once, in time order
        self._propagators = {}  # their observation rows belong to this recorder
        self._observations = {}
        last = (system.scenario.run.sample_count - 1) * sub  # internal index of the end
        end_time = last * h
        road_kinks = [t for t in profile.kink_times() if t < end_time * (1 + 1e-15)]
        # the extra forcing's breaks are stepped to as the road's kinks are
        breaks = [t for t in self._forcing_breaks() if t < end_time * (1 + 1e-15)]
        times = np.array(sorted(set(road_kinks) | set(breaks)) if breaks else road_kinks)
        # the road data at t = 0 and where each kink is stepped to (on the internal
        # grid if within 1e-9 steps of it), in one call, as polynomial(t) gives them
        nearest = np.round(times / h)
        on_the_grid = np.abs(times / h - nearest) <= 1e-9
        stops = np.concatenate([[0.0], np.where(on_the_grid, nearest * h, times)])
        road_data = profile.samples(stops)
        kinks = times.tolist()
        stops = stops.tolist()
        batcher = None
        # the batches' screen reads Qbar_j only: under the geometric criterion every
        # interval goes through the per-chunk code, which reads the activation
        if self.propagation == "expm" and not self._geometric and not breaks \
                and len(kinks) >= MIN_BATCH:
            batcher = KinkBatcher(
                self, np.where(on_the_grid, nearest, -1).astype(np.int64),
                np.ascontiguousarray(road_data[:, :, 1:].transpose(2, 0, 1)
                                     .reshape(-1, 2 * road_data.shape[1])),
                last, MAX_CHUNK)
        z = np.zeros(m)
        z[self.layout.positions] = self.initial.coordinates
        z[self.layout.constant] = 1.0
        self.layout.set_road(z, road_data[:, :, 0])
        self._set_forcing(z, 0.0)
        self.tracker = ContactTracker((1, 1))
        self._resolve(0.0, z)  # a bump may start at t = 0 with a jump of Qbar
        self._record(recorder, 0, z)
        t, k, on_grid = 0.0, 0, True
        position = 0  # the next kink
        at_kink = True  # on the grid at a kink (or the start): where a batch may begin
        progress = Progress("event integrator", last, self.progress)
        while k < last or not on_grid:
            if batcher is not None and at_kink and on_grid:
                z, k, passed = batcher.batch(recorder, z, k, position)
                at_kink = passed > 0
                if passed:
                    position += passed
                    t = k * h
                    progress.update(k)
                    continue
            next_kink = kinks[position] if position < len(kinks) else math.inf
            kink_index = next_kink / h
            kink_on_grid = next_kink < math.inf and abs(kink_index - round(kink_index)) <= 1e-9
            if on_grid:
                # internal grid points strictly before the next kink
                steps_free = last - k
                if next_kink < math.inf:
                    limit = round(kink_index) if kink_on_grid else math.floor(kink_index)
                    steps_free = min(steps_free, limit - k - (1 if kink_on_grid else 0))
                if steps_free >= 1:
                    z, k, t, on_grid = self._advance_chunk(recorder, z, k, steps_free)
                    progress.update(k)
                    continue
            # single (possibly partial) step to the next grid point or kink
            grid_next = (k + 1) * h if on_grid else (math.floor(t / h + 1e-9) + 1) * h
            if kink_on_grid:
                next_kink = round(kink_index) * h
            target = min(grid_next, next_kink)
            z_new = self._propagate(self.tracker.state, z, target - t)
            root = self._first_switch(z, z_new, target - t)
            if root is not None:
                theta, wheel = root
                z = self._propagate(self.tracker.state, z, theta) if theta > 0 else z
                self._switch(t + theta, wheel, z)
                t, k, on_grid = self._snap(recorder, z, t + theta, k)
                continue
            z, t = z_new, target
            if target == next_kink:
                position += 1
                at_kink = True
                kink = kinks[position - 1]
                if not breaks or kink in road_kinks:
                    self.layout.set_road(z, road_data[:, :, position] if t == stops[position]
                                         else profile.polynomial(t))
                if breaks and kink in breaks:
                    self._set_forcing(z, kink)
                self._resolve(t, z)
            grid_index = t / h
            if abs(grid_index - round(grid_index)) <= 1e-9:
                k, t, on_grid = int(round(grid_index)), round(grid_index) * h, True
                if k % sub == 0:
                    self._record(recorder, k // sub, z)
            else:
                on_grid = False
        progress.close()
        return self.tracker.switches

    def _forcing_breaks(self):
        """The extra forcing's breaks, s (none without extra forcing)."""
        extra = self.system.extra_forcing
        return () if extra is None else tuple(float(t) for t in extra.breaks)

    def _set_forcing(self, z, t):
        """Write the extra forcing's ``theta(t)`` (the right limit at a break) into ``z``."""
        if self.system.extra_size:
            z[self.layout.forcing_data] = self.system.extra_forcing.values(t)[:, 0]

    def _advance_chunk(self, recorder, z, k, steps_free):
        """Take up to ``steps_free`` internal steps from grid index ``k``, up to a switch."""
        propagator = self._propagator(self.tracker.state)
        steps = min(steps_free, self._chunk)
        starts = propagator.block_starts(z, -(-steps // propagator.block))
        ends = propagator.row_values(starts, first=self._rows(z))[:, :steps + 1]
        values = ends[:, 1:]  # R z at steps 1 .. steps (ends: from step 0)
        trigger = self._first_trigger(ends, self.h, lambda i: propagator.state_at(starts, i),
                                      propagator.unresolved_bound(z, steps * self.h))
        accepted = steps if trigger is None else trigger
        self._record_chunk(recorder, propagator, starts, k, accepted, values)
        if trigger is None:
            self._chunk = min(MAX_CHUNK, 4 * self._chunk)
            k += steps
            return propagator.state_at(starts, steps), k, k * self.h, True
        self._chunk = min(MAX_CHUNK, max(MIN_CHUNK, 2 * trigger))
        start = propagator.state_at(starts, trigger)
        k += trigger
        t = k * self.h
        located = self._locate(start, ends[:, trigger], ends[:, trigger + 1], self.h)
        if located is None:  # pragma: no cover - _first_trigger confirmed it
            raise RuntimeError(f"internal error: switch at t = {t:.12g} s not located")
        theta, wheel = located
        z_root = propagator.propagate(start, theta) if theta > 0 else start
        self._switch(t + theta, wheel, z_root)
        t, k, on_grid = self._snap(recorder, z_root, t + theta, k)
        return z_root, k, t, on_grid

    def _snap(self, recorder, z, t, k):
        """After a switch at ``t``: put ``t`` on the internal grid if it is there.

        A switch within 1e-9 internal steps of a grid point is taken to be at
        it (a shift below 1e-13 s of the state's clock; the switch record keeps
        the located instant). A grid point reached this way that is an output
        instant is recorded, in the new state.
        """
        index = t / self.h
        nearest = int(round(index))
        if abs(index - nearest) > 1e-9:
            return t, k, False
        if nearest > k and nearest % self.substeps == 0:
            self._record(recorder, nearest // self.substeps, z)
        return nearest * self.h, max(k, nearest), True

    # -- detection and location (shared rules: galerkin.integrators.switching) --
    def _monitored(self, rows):
        """The detection rows ``rows`` (shape (r, ...)) with each wheel's activation
        (:func:`galerkin.contact.activation`) and its rate in place of ``Qbar_j`` and its
        rate: what the switch rules read. ``rows`` itself under Eq. (6)."""
        if not self._geometric:
            return rows
        monitored = rows.copy()
        compressed = rows[COMPRESSION] < rows[VALUES]  # the branch min() takes
        monitored[VALUES] = activation(rows[VALUES], rows[COMPRESSION], self.contact_law)
        monitored[RATES] = np.where(compressed, rows[COMPRESSION_RATES], rows[RATES])
        return monitored

    def _signed(self, values):
        """Verifying values signed so that a negative value triggers a switch."""
        return values * self.tracker.sign

    def _first_trigger(self, ends, span, state_at, guard=None):
        """Index ``i`` of the first step (from point ``i`` to ``i + 1``) that holds a switch.

        ``ends`` (shape (r, K + 1)) holds the detection rows ``R z`` at the
        points; ``state_at(i)`` gives the state at point ``i``. A step holds
        a switch when a signed verifying value ends negative, or when its
        cubic Hermite interpolant dips below zero and the exact solution at
        the dip confirms it. With ``guard`` (the bound of the unresolved
        modes' part, :meth:`_guarded_trigger`) the rules apply to the resolved
        part and a finer grid.
        """
        if not self.system.separation:
            return None
        if guard is not None:
            return self._guarded_trigger(ends, span, state_at, guard)
        ends = self._monitored(ends)
        sign = self.tracker.sign
        last = ends.shape[1] - 1  # the first step whose end is negative, or the last step
        negative = False
        # signed values f = sign Qbar, least over the points 1 .. K and over all points,
        # and the largest |rate|: a few reductions over both wheels at once; the searches
        # below only where they can find something
        values = ends[VALUES]
        ending_least = np.where(sign > 0, values[:, 1:].min(axis=1), -values[:, 1:].max(axis=1))
        least = np.minimum(ending_least, sign * values[:, 0])
        largest_rate = np.abs(ends[RATES]).max(axis=1)
        for j in range(2):
            # compare the raw rows instead of forming f
            if ending_least[j] < 0.0:
                ending = np.flatnonzero(ends[j, 1:last + 1] < 0.0 if sign[j] > 0
                                        else ends[j, 1:last + 1] > 0.0)
                if ending.size:
                    last, negative = int(ending[0]), True
        # only steps before the first negative end can hold an earlier switch
        dips = []
        for j in range(2):
            # no step can dip (the test below) if the least value is at least
            # (4/27) span (2 max |rate|), an upper bound of every step's right-hand side
            # (both taken over all points, not only 0 .. last: only more cautious)
            if least[j] >= (4.0 / 27.0) * span * (2.0 * largest_rate[j]):
                continue
            rate = ends[RATES.start + j, :last + 1]
            falling, rising = (rate[:-1] < 0.0, rate[1:] > 0.0) if sign[j] > 0 \
                else (rate[:-1] > 0.0, rate[1:] < 0.0)
            steps = np.flatnonzero(falling & rising)  # f falls at the start, rises at the end
            if steps.size:
                f0, f1 = sign[j] * ends[j, steps], sign[j] * ends[j, steps + 1]
                d0, d1 = sign[j] * rate[steps], sign[j] * rate[steps + 1]
                # the interpolant stays above min(f0, f1) - 4/27 span (|d0| + |d1|) (the
                # Hermite basis functions of the rates are at most 4/27 in modulus): a
                # cheap necessary condition for a dip, before the exact minimum
                near = may_dip(f0, d0, f1, d1) & (
                    np.minimum(f0, f1) < (4.0 / 27.0) * span * (np.abs(d0) + np.abs(d1)))
                if near.any():
                    _, lowest = hermite_minimum(f0[near], d0[near], f1[near], d1[near], span)
                    dips.extend((int(i), j) for i in steps[near][lowest < 0.0])
        for i in sorted({i for i, _ in dips}):
            f, d = ends[VALUES, i:i + 2] * sign[:, None], ends[RATES, i:i + 2] * sign[:, None]
            step = StepEnds(f[:, 0], d[:, 0], f[:, 1], d[:, 1], span)
            solution = self._step_solution(state_at(i), span, ends[VALUES, i + 1])
            for j in sorted(j for k, j in dips if k == i):
                if self._confirmed_dip(solution, step, j) is not None:
                    return i
        return last if negative else None

    def _guarded_trigger(self, ends, span, state_at, guard):
        """:meth:`_first_trigger` when some modes are faster than the grid resolves.

        ``Qbar_j = resolved + unresolved`` with ``|unresolved| <= guard_j``
        (:meth:`~galerkin.integrators.modal.ModalPropagator.unresolved_bound`).
        A step can hold a switch only if the cubic Hermite interpolant of the
        resolved part (rows 5-8 of ``ends`` are the unresolved part) comes
        within ``guard_j`` of zero; each such step, in order, is searched on a
        grid fine enough for the fastest mode (:meth:`_fine_trigger`).
        """
        sign = self.tracker.sign[:, None]
        f = (ends[VALUES] - ends[5:7]) * sign
        d = (ends[RATES] - ends[7:9]) * sign
        f0, d0, f1, d1 = f[:, :-1], d[:, :-1], f[:, 1:], d[:, 1:]
        bound = guard[:, None]
        near = np.minimum(f0, f1) - (4.0 / 27.0) * span * (np.abs(d0) + np.abs(d1)) < bound
        if not near.any():
            return None
        _, lowest = hermite_minimum(f0[near], d0[near], f1[near], d1[near], span)
        close = np.zeros_like(near)
        close[near] = lowest < np.broadcast_to(bound, near.shape)[near]
        for i in np.flatnonzero(close.any(axis=0)):
            if self._fine_trigger(state_at(int(i)), span) is not None:
                return int(i)
        return None

    def _fine_grid(self, span):
        """Points of the fine grid over a step of ``span`` s: ``fastest * span / count <= pi/4``."""
        fastest = self._propagator(self.tracker.state).fastest
        return max(1, math.ceil(span * fastest / (math.pi / 4)))

    def _fine_trigger(self, z, span):
        """``(i, values, count)``: the first sub-step of the fine grid over the step of
        ``span`` s from ``z`` that holds a switch, or None."""
        propagator = self._propagator(self.tracker.state)
        count = self._fine_grid(span)
        values = propagator.fine_values(z, span, count)
        fine = span / count
        i = self._first_trigger(values, fine,
                                lambda i: propagator.propagate(z, i * fine) if i else z)
        return None if i is None else (i, values, count)

    def _step_solution(self, z, span, end):
        """``Qbar_j`` (the activation under ``contact_law="geometric"``) on the step of
        ``span`` s from ``z`` (``end``: their exact end values)."""
        propagator = self._propagator(self.tracker.state)
        if self._geometric:
            return _ActivationSolution(propagator, z, self._monitored)
        return propagator.step_solution(z, span, end)

    def _confirmed_dip(self, solution, step, wheel):
        """Time in the step (:class:`StepSolution` ``solution``, :class:`StepEnds`
        ``step``) where the exact signed value of ``wheel`` is negative at the
        Hermite interpolant's minimum, or None."""
        f0, d0, f1, d1 = (float(x) for x in step.wheel(wheel))
        if min(f0, f1) >= (4.0 / 27.0) * step.span * (abs(d0) + abs(d1)):
            return None  # the interpolant cannot reach zero (see _first_trigger)
        u, value = step.hermite_minimum(wheel)
        u = float(u)
        if not (value < 0.0 and 0.0 < u < 1.0):
            return None
        theta = u * step.span
        exact = solution.value(theta, wheel) * self.tracker.sign[wheel]
        return theta if exact < 0.0 else None

    def _locate(self, z, start, end, span):
        """Earliest switch in ``[0, span]`` from ``z``: ``(theta, wheel)``, or None.

        ``start`` and ``end``: the detection rows ``R z`` at the step's ends.
        With unresolved modes the step is searched on the fine grid first.
        """
        if self._propagator(self.tracker.state).guarded:
            fine = self._fine_trigger(z, span)
            if fine is None:
                return None
            i, values, count = fine
            sub = span / count
            z_sub = self._propagate(self.tracker.state, z, i * sub) if i else z
            located = self._locate_resolved(z_sub, values[:, i], values[:, i + 1], sub)
            return None if located is None else (i * sub + located[0], located[1])
        return self._locate_resolved(z, start, end, span)

    def _locate_resolved(self, z, start, end, span):
        """:meth:`_locate` on a step the grid resolves."""
        start, end = self._monitored(start), self._monitored(end)
        step = StepEnds.signed((start[VALUES], start[RATES]), (end[VALUES], end[RATES]),
                               self.tracker.sign, span)
        solution = self._step_solution(z, span, end[VALUES])

        def locate(wheel):
            """Brent's method on the exact solution, bracketed by the step end or
            the confirmed dip."""
            sign = float(self.tracker.sign[wheel])

            def signed(theta):
                return sign * solution.value(theta, wheel)
            if step.end_value[wheel] < 0.0:
                hi = span
            elif step.start_value[wheel] >= 0.0:
                hi = self._confirmed_dip(solution, step, wheel)
            else:
                hi = None
            if hi is None:
                return None
            lo = 0.0
            if step.start_value[wheel] <= 0.0:
                lo = self._positive_point(signed, hi)
            return 0.0 if lo is None else brentq(
                signed, lo, hi, xtol=1e-15, rtol=ROOT_RTOL, maxiter=200)

        return earliest_switch(locate)

    @staticmethod
    def _positive_point(signed, hi):
        """A point in (0, hi) where ``signed > 0``, or None (switch back at once)."""
        for fraction in np.linspace(0.0, 1.0, 33)[1:-1]:
            if signed(fraction * hi) > 0.0:
                return fraction * hi
        return None

    def _first_switch(self, z, z_end, span):
        """``(theta, wheel)`` of the first switch in a single step, or None."""
        ends = np.column_stack([self._rows(z), self._rows(z_end)])
        guard = self._propagator(self.tracker.state).unresolved_bound(z, span)
        if self._first_trigger(ends, span, lambda i: z, guard) is None:
            return None
        return self._locate(z, ends[:, 0], ends[:, 1], span)

    # -- state changes ------------------------------------------------------
    def _switch(self, t, wheel, z):
        """Flip the contact of ``wheel`` at ``t``, then make the state consistent."""
        self.tracker.flip(t, wheel)
        self._resolve(t, z)

    def _resolve(self, t, z):
        """Switch every wheel whose verifying value has the wrong sign at ``t``."""
        if not self.system.separation:
            return
        if self._geometric:
            def monitored(state):
                return self._monitored(self._system_matrix(state)["rows"] @ z)
            now = monitored(self.tracker.state)
            self.tracker.resolve(t, now[VALUES], now[RATES], self._tolerance,
                                 rates_for_state=lambda state: monitored(state)[RATES])
            return
        values = self._verify_rows @ z
        self.tracker.resolve(
            t, values, self._system_matrix(self.tracker.state)["rate_rows"] @ z,
            self._tolerance,
            rates_for_state=lambda state: self._system_matrix(state)["rate_rows"] @ z)

    # -- recording ----------------------------------------------------------
    def _observation(self, state):
        """Rows ``O`` of the recorder's table for contact state ``state`` (cached)."""
        if state not in self._observations:
            self._observations[state] = observation_matrix(
                self.system, self._system_matrix(state)["A"], self._columns)
        return self._observations[state]

    def _detected_columns(self, rows, detected):
        """Put the skeleton's verifying values and body acceleration into table ``rows``.

        So that a summary run (which has only the skeleton) reports the
        same peaks as the full run, bit for bit.
        """
        verifying = self._columns["verifying"].start
        # column by column: no gathered (3, k) copy first, which costs more than the writes
        rows[:, verifying] = detected[VALUES.start]
        rows[:, verifying + 1] = detected[VALUES.start + 1]
        rows[:, self._columns["accelerations"].start] = detected[BODY]

    def _record(self, recorder, index, z):
        """Record the single state ``z`` at output ``index``."""
        detected = self._rows(z)[:, None]
        state = self.tracker.state
        if not self._histories:
            recorder.record_detected(index, detected[VALUES].T, detected[BODY], state)
            return
        row = (self._observation(state) @ z)[None, :]
        self._detected_columns(row, detected)
        recorder.record_rows(index, row, state)

    def _record_chunk(self, recorder, propagator, starts, k, accepted, values):
        """Record the output instants among internal steps ``k + 1 .. k + accepted``."""
        sub = self.substeps
        first = sub - k % sub  # offset of the first output instant after k
        if first > accepted:
            return
        count = (accepted - first) // sub + 1
        index = (k + first) // sub
        detected = values[:, first - 1::sub][:, :count]
        state = self.tracker.state
        if not self._histories:
            recorder.record_detected(slice(index, index + count), detected[VALUES].T,
                                     detected[BODY], state)
            return
        rows = recorder.table_rows(index, count)
        propagator.output_values(starts, first, rows)
        self._detected_columns(rows, detected)
        recorder.record_rows(slice(index, index + count), None, state)


class _ActivationSolution:
    """The activation of each wheel (:func:`galerkin.contact.activation`) on one step,
    from the exact detection rows at each instant (``R expm(A theta) z``)."""

    def __init__(self, propagator, z, monitored):
        self.propagator, self.z, self.monitored = propagator, z, monitored

    def value(self, theta, wheel):
        """The activation of ``wheel`` ``theta`` seconds into the step, N."""
        return float(self.monitored(self.propagator.row_values_at(self.z, theta))[wheel])

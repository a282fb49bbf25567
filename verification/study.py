"""What a verification study returns, and the registry of studies.

A study is a function ``study(quick: bool) -> StudyResult``. It computes
everything it reports (no number is typed in), states a pass/fail band for
each check, and leaves drawing to the report writer through
:class:`Figure` objects, so that studies stay free of file handling.

Contract for implementers:

* ``quick=True`` must finish in a fraction of the two-minute budget of
  ``halfcar report --quick``; ``quick=False`` within the fifteen-minute budget
  of the full report on 2 cores (all studies together).
* Deterministic: the same inputs give the same tables and checks.
* The tests run the quick version and assert that every check passes,
  so the bands in the report and in the tests are the same numbers.
* A warning the study expects of some of its runs (the resolution guard on a
  reading run with the paper's fixed step) is collected with
  :func:`expected_warnings` and said in its text; any other warning prints
  during ``halfcar report`` as an alarm.
* Built from small *section functions*, each returning a :class:`Section`
  (its paragraph and the checks, tables, figures and data behind it), merged
  into the :class:`StudyResult` by :func:`merge_sections`.

Checks are of three kinds (:data:`CHECK_KINDS`), counted apart in the report:

* ``"verification"``: a test of the code or of a numerical solution that can
  fail, with a band from a requirement or a theoretical bound
  (:mod:`verification.requirements`); a test in ``tests/`` shows that a value
  beyond the band fails it, and where the check says so (``perturbation``) that
  a perturbed computation does;
* ``"regression"``: true by construction when the code is as intended (an
  identity, the same code path twice, committed digits): it guards against a
  change, it verifies nothing;
* ``"finding"``: a measured fact (a mechanism, a model-form effect, a
  requirement not met at the report's levels) recorded with its value, never
  counted as a pass. Its band, if any, is a requirement it is compared with.

>>> part = Section(text="A paragraph.", checks=(Check("x", 1.0, 0.0, 2.0),), data={"x": 1.0})
>>> result = merge_sections("demo", "Demo", [part, Section(text="Another.")])
>>> result.passed, result.text.splitlines(), result.data
(True, ['A paragraph.', '', 'Another.'], {'x': 1.0})
>>> fact = Check("unstable meshes", 30, kind="finding")
>>> merge_sections("demo", "Demo", [Section(checks=(fact,))]).passed, fact.counted
(True, False)
"""

from __future__ import annotations

import contextlib
import math
import time
import warnings
from dataclasses import dataclass, field, replace


CHECK_KINDS = ("verification", "regression", "finding")
"""What a check is (module docstring): counted apart in the report."""


@dataclass(frozen=True)
class Check:
    """One criterion ``low <= value <= high``, of a :data:`kind <CHECK_KINDS>`.

    Attributes
    ----------
    name : str
        What is checked, e.g. ``"FEM static order"``.
    value : float
        The measured value.
    low, high : float
        The band (use ``-inf``/``inf`` for one-sided bands; a finding without a
        requirement has ``(-inf, inf)``).
    unit : str
    note : str
        Why this band: the requirement or the theory it comes from.
    kind : str
        ``"verification"`` (default), ``"regression"`` or ``"finding"``.
    domain : tuple of float or None
        The values the measured quantity can take by its definition (a
        distance ``(0, inf)``, a fraction ``(0, 1)``, any real number
        ``(-inf, inf)``): a verification check's band must leave part of it
        out, or the check could not fail. None (not stated) is taken as the
        real line; a check with a one-sided band must state it.
    perturbation : str
        For a verification check shown to fail by a perturbed computation (not
        only by a shifted value): what is perturbed. The test of that name in
        ``tests/test_checks_can_fail.py`` makes the perturbed check fail.

    Examples
    --------
    >>> check = Check("order", 3.98, 3.9, 4.1)
    >>> check.passed, check.with_value(check.beyond_band()).passed
    (True, False)
    >>> Check("distance", 2.0, 0.0, math.inf, domain=(0.0, math.inf)).can_fail
    False
    """

    name: str
    value: float
    low: float = -math.inf
    high: float = math.inf
    unit: str = ""
    note: str = ""
    kind: str = "verification"
    domain: tuple | None = None
    perturbation: str = ""

    def __post_init__(self):
        if self.kind not in CHECK_KINDS:
            raise ValueError(f"check {self.name!r}: kind {self.kind!r} not in {CHECK_KINDS}")

    @property
    def passed(self):
        """True when the value lies in the band (and is a number)."""
        return bool(self.value is not None and not math.isnan(self.value)
                    and self.low <= self.value <= self.high)

    @property
    def counted(self):
        """True for a check that passes or fails (verification, regression), not a finding."""
        return self.kind != "finding"

    @property
    def value_domain(self):
        """:attr:`domain`, the real line when not stated."""
        return self.domain if self.domain is not None else (-math.inf, math.inf)

    @property
    def can_fail(self):
        """True when part of :attr:`value_domain` lies outside the band."""
        low, high = self.value_domain
        return low < self.low or self.high < high

    def beyond_band(self):
        """A value of :attr:`value_domain` just outside the band (None if there is none).

        Beyond the band's upper edge if the domain extends past it, else
        beyond its lower edge: by a tenth of the band's width or of the
        edge's size, and no further than half-way to the domain's end.
        """
        low, high = self.value_domain
        width = self.high - self.low if math.isfinite(self.high - self.low) else 0.0
        for edge, end, sign in ((self.high, high, 1.0), (self.low, low, -1.0)):
            if sign * (end - edge) > 0:
                step = max(0.1 * width, 0.1 * abs(edge), 1e-300)
                value = edge + sign * step
                if math.isfinite(end):
                    value = sign * min(sign * value, sign * 0.5 * (edge + end))
                return value
        return None

    def with_value(self, value):
        """A copy with the measured value replaced."""
        return replace(self, value=value)

    def band_text(self):
        """The band as text, e.g. ``"[3.9, 4.1]"``, ``"<= 1e-09"``, ``"-"`` for none."""
        if math.isinf(self.low) and math.isinf(self.high):
            return "-"
        if math.isinf(self.low) and self.low < 0:
            return f"<= {self.high:.3g}"
        if math.isinf(self.high):
            return f">= {self.low:.3g}"
        return f"[{self.low:.6g}, {self.high:.6g}]"


@dataclass(frozen=True)
class Table:
    """A table for the report (Markdown) and its CSV twin.

    Attributes
    ----------
    key : str
        File stem for the CSV, e.g. ``"spatial_galerkin_odd"``.
    title : str
    columns : list of str
    rows : list of list
        Cells: numbers (formatted by the writer), strings or None.
    note : str
    """

    key: str
    title: str
    columns: list
    rows: list
    note: str = ""


@dataclass(frozen=True)
class Figure:
    """A figure drawn on demand: ``draw(figure)`` fills a matplotlib Figure.

    Attributes
    ----------
    filename : str
        PNG file name, e.g. ``"spatial_convergence.png"``.
    caption : str
    draw : callable
    size : tuple
        Inches.
    """

    filename: str
    caption: str
    draw: object
    size: tuple = (8.0, 4.5)


@dataclass(frozen=True)
class Headline:
    """An outcome for the report's summary: ``**label: outcome.** text``.

    Attributes
    ----------
    label : str
        What it is about, e.g. ``"External comparison"``.
    outcome : str
        The verdict in a few words, e.g. ``"not reproduced"``.
    text : str
        The sentence(s) behind it, with the numbers.
    """

    label: str
    outcome: str
    text: str = ""

    def markdown(self):
        """The summary line.

        >>> Headline("Validation status", "unvalidated", "No measured data.").markdown()
        '**Validation status: unvalidated.** No measured data.'
        """
        return f"**{self.label}: {self.outcome}.** {self.text}".rstrip()


@dataclass(frozen=True)
class Section:
    """One part of a study: a paragraph and the checks, tables and figures behind it.

    Attributes
    ----------
    text : str
        Markdown paragraph(s); empty for a section that only contributes data.
    checks, tables, figures : sequence
        :class:`Check`, :class:`Table` and :class:`Figure` objects, in report order.
    data : dict
        JSON-ready raw numbers; keys must be unique across a study's sections.
    headlines : sequence of Headline
        Outcomes the report's summary states (e.g. the external comparison's).
    """

    text: str = ""
    checks: tuple = ()
    tables: tuple = ()
    figures: tuple = ()
    data: dict = field(default_factory=dict)
    headlines: tuple = ()


def merge_sections(key, title, sections):
    """One :class:`StudyResult` from its sections, in order.

    Paragraphs are joined by blank lines; checks, tables and figures are
    concatenated; ``data`` dictionaries are merged, and a key given by two
    sections is an error (one number, one place).
    """
    data = {}
    for section in sections:
        twice = set(data) & set(section.data)
        if twice:
            raise ValueError(f"study {key!r}: data keys {sorted(twice)} given by two sections")
        data.update(section.data)
    return StudyResult(
        key=key, title=title,
        text="\n\n".join(section.text for section in sections if section.text),
        tables=[t for section in sections for t in section.tables],
        figures=[f for section in sections for f in section.figures],
        checks=[c for section in sections for c in section.checks],
        headlines=[h for section in sections for h in section.headlines],
        data=data)


@dataclass
class StudyResult:
    """Everything one study reports.

    Attributes
    ----------
    key : str
    title : str
    text : str
        Markdown paragraphs: what was done, what was found, why.
    tables, figures, checks : list
    data : dict
        JSON-ready raw numbers.
    headlines : list of Headline
        Outcomes for the report's summary.
    seconds : float
        Run time (environment record only; not part of any result).
    error : dict or None
        For a study that raised instead of returning (:func:`failed_study`):
        ``{"type", "message", "traceback"}``; None for a study that ran.
    """

    key: str
    title: str
    text: str = ""
    tables: list = field(default_factory=list)
    figures: list = field(default_factory=list)
    checks: list = field(default_factory=list)
    data: dict = field(default_factory=dict)
    headlines: list = field(default_factory=list)
    seconds: float = 0.0
    error: dict | None = None

    @property
    def passed(self):
        """True when every counted check (verification, regression) passed."""
        return all(check.passed for check in self.checks if check.counted)

    def checks_of(self, kind):
        """The checks of one :data:`kind <CHECK_KINDS>`, in report order."""
        return [check for check in self.checks if check.kind == kind]

    @property
    def failed_to_run(self):
        """True for the record of a study that raised (:func:`failed_study`)."""
        return self.error is not None

    def check_named(self, prefix):
        """The one check whose name starts with ``prefix`` (AssertionError otherwise)."""
        found = [c for c in self.checks if c.name.startswith(prefix)]
        assert len(found) == 1, (prefix, [c.name for c in self.checks])
        return found[0]


def failed_study(key, error):
    """The :class:`StudyResult` standing for study ``key``, which raised ``error``.

    A study that raises is a defect of this package (a bug, a file the
    installation lacks), not a finding: the record says so, carries the
    error and its traceback for the report, and holds one check that fails,
    so that no count of passing checks hides it.

    >>> result = failed_study("demo", ValueError("no such file"))
    >>> result.failed_to_run, result.passed, result.error["type"]
    (True, False, 'ValueError')
    """
    import traceback

    trace = "".join(traceback.format_exception(type(error), error, error.__traceback__))
    kind = type(error).__name__
    message = str(error)
    text = (f"**This study failed to run.** It raised `{kind}: {message}`. That is an "
            "internal error of this package (a defect, or a file its installation lacks), "
            "not a result: please report it with the traceback below. None of the study's "
            "checks could be made; it counts as one failed check.\n\n"
            "```text\n" + trace.rstrip() + "\n```")
    return StudyResult(
        key=key, title=f"Study {key!r} (failed to run)", text=text,
        checks=[Check(f"study {key!r} ran to completion", math.nan, 0.0, 0.0, "",
                      "a study that raises reports nothing; see its traceback")],
        error={"type": kind, "message": message, "traceback": trace})


class ProgressLines:
    """A long study's progress as lines on ``stream``: ``label: done/total runs`` at each
    tenth of the total, at most one line per ``interval`` s (so a study shorter than that
    prints none). It takes both forms of progress the studies tell: a tqdm bar's
    ``reset(total)`` and ``update(count)``, and a call ``progress(done, total, ...)``.

    >>> import io
    >>> stream = io.StringIO()
    >>> progress = ProgressLines(stream, "[3/9] roads", interval=0.0)
    >>> progress.reset(total=20)
    >>> for _ in range(20):
    ...     progress.update()
    >>> stream.getvalue().splitlines()[:2]
    ['[3/9] roads: 2/20 runs', '[3/9] roads: 4/20 runs']
    >>> progress(5, 5, "a run", 0.1)
    >>> stream.getvalue().splitlines()[-1]
    '[3/9] roads: 5/5 runs'
    """

    def __init__(self, stream, label, interval=10.0):
        self.stream, self.label, self.interval = stream, label, float(interval)
        self.total, self.done, self._next = 0, 0, 1
        self._last = time.monotonic()

    def reset(self, total):
        self.total, self.done, self._next = int(total), 0, 1

    def update(self, count=1):
        self.done += count
        self._tell()

    def __call__(self, done, total, *run):
        if int(total) != self.total:
            self.reset(total)
        self.done = int(done)
        self._tell()

    def _tell(self):
        if self.total and self.done * 10 >= self._next * self.total \
                and time.monotonic() - self._last >= self.interval:
            self._last = time.monotonic()
            self.stream.write(f"{self.label}: {self.done}/{self.total} runs\n")
            self.stream.flush()
            self._next = self.done * 10 // self.total + 1


@contextlib.contextmanager
def expected_warnings(category):
    """Collect the messages of the warnings of ``category`` raised inside, for the
    study to state in its text (a warning a study expects is part of its finding,
    not an alarm on the console); warnings of other categories pass on as raised.

    >>> with expected_warnings(UserWarning) as messages:
    ...     warnings.warn("a separation shorter than two steps")
    >>> messages
    ['a separation shorter than two steps']
    """
    messages = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            yield messages
    finally:  # also when the block raised: the other warnings are not lost
        for warning in caught:
            if issubclass(warning.category, category):
                messages.append(str(warning.message))
            else:
                warnings.warn_explicit(warning.message, warning.category, warning.filename,
                                       warning.lineno)


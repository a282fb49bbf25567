"""The report driver tells a study that takes ``progress`` how to report its runs, in the
two forms the studies use (a bar's reset/update, a call), and no other study."""

import io

import pytest

from verification.studies import STUDIES, run_studies
from verification.study import ProgressLines, StudyResult


def _result(key):
    return StudyResult(key=key, title=key)


@pytest.fixture
def studies():
    told = {}

    def with_bar(quick=False, progress=None):
        told["bar"] = progress
        progress.reset(total=4)
        for _ in range(4):
            progress.update()
        return _result("test_bar")

    def with_call(quick=False, progress=None):
        told["call"] = progress
        for done in range(1, 3):
            progress(done, 2, "run", 0.0)
        return _result("test_call")

    def without(quick=False):
        return _result("test_none")

    for name, study in (("test_bar", with_bar), ("test_call", with_call),
                        ("test_none", without)):
        STUDIES.register(name, study)
    yield told
    for name in ("test_bar", "test_call", "test_none"):
        STUDIES.unregister(name)


def test_the_driver_tells_progress_only_to_studies_that_take_it(studies, monkeypatch):
    # every line at once: the interval between lines (10 s in a report) set to 0
    monkeypatch.setattr(ProgressLines.__init__, "__defaults__", (0.0,))
    stream = io.StringIO()
    results = run_studies(keys=["test_bar", "test_call", "test_none"], stream=stream)
    assert [r.key for r in results] == ["test_bar", "test_call", "test_none"]
    assert not any(r.failed_to_run for r in results)  # test_none was not given progress
    lines = stream.getvalue().splitlines()
    assert "[1/3] test_bar: 4/4 runs" in lines and "[2/3] test_call: 2/2 runs" in lines
    assert not any(line.startswith("[3/3] test_none:") and "runs" in line for line in lines)
    assert isinstance(studies["bar"], ProgressLines)


def test_a_short_study_prints_no_progress_lines(studies):
    stream = io.StringIO()
    run_studies(keys=["test_bar"], stream=stream)
    assert not any("runs" in line for line in stream.getvalue().splitlines())

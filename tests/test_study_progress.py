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


def test_the_driver_gives_a_dask_address_only_to_studies_that_take_it(monkeypatch):
    told = {}

    def with_dask(quick=False, dask=None):
        told["dask"] = dask
        return StudyResult(key="test_dask", title="test_dask")

    STUDIES.register("test_dask", with_dask)
    STUDIES.register("test_none", lambda quick=False: StudyResult(key="test_none",
                                                                 title="test_none"))
    try:
        results = run_studies(keys=["test_dask", "test_none"], progress=False,
                              dask="tcp://scheduler:8786")
    finally:
        STUDIES.unregister("test_dask")
        STUDIES.unregister("test_none")
    assert told == {"dask": "tcp://scheduler:8786"}
    assert not any(result.failed_to_run for result in results)


def test_report_with_an_unreachable_scheduler_is_refused_before_any_study(tmp_path, capsys,
                                                                         monkeypatch):
    """halfcar report --dask: the address is checked before the first study runs (exit 2
    naming --dask, no report directory), not when the random-road study reaches it."""
    from halfcar.cli import main
    from verification.sweep import execute

    def refuse(*args, **kwargs):  # pragma: no cover - called only on a regression
        raise AssertionError("a study ran before the scheduler was checked")

    monkeypatch.setattr("halfcar.cli.report.run_studies", refuse)
    monkeypatch.setattr(execute, "DASK_TIMEOUT_S", 1)
    status = main(["report", "--quick", "--only", "random_roads", "--dask",
                   "tcp://127.0.0.1:1", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert status == 2 and "--dask" in err and "answers within 1 s" in err, err
    assert not (tmp_path / "o").exists()


@pytest.mark.slow  # a local Dask cluster and the quick random-road study twice
def test_report_on_a_dask_cluster_gives_the_local_numbers(tmp_path):
    import json

    distributed = pytest.importorskip("distributed")
    from halfcar.cli import main

    local = tmp_path / "local"
    assert main(["report", "--quick", "--only", "random_roads", "--quiet",
                 "--out", str(local)]) == 0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        on_dask = tmp_path / "dask"
        assert main(["report", "--quick", "--only", "random_roads", "--quiet", "--dask",
                     cluster.scheduler_address, "--out", str(on_dask)]) == 0

    def data(directory):
        study = json.loads((directory / "report.json").read_text())["studies"]["random_roads"]
        study["data"].pop("run_seconds")
        return study["data"], [(c["name"], c["value"]) for c in study["checks"]]

    assert data(on_dask) == data(local)

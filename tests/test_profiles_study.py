"""The report's road-profile study: quick version passes every check and draws."""

from matplotlib.figure import Figure

from verification.report import STUDIES, load_study


def test_profiles_study_is_registered_and_passes():
    assert "profiles" in STUDIES
    result = load_study("profiles")(quick=True)
    assert result.checks and all(check.passed for check in result.checks), \
        [(c.name, c.value, c.band_text()) for c in result.checks if not c.passed]
    assert {t.key for t in result.tables} == {"profiles_iso_psd", "profiles_iso_correlation"}
    for spec in result.figures:
        figure = Figure(figsize=spec.size)
        spec.draw(figure)
        assert figure.axes

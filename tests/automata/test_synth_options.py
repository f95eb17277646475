"""``gaitkeeper synth --recovery`` / ``--bias-for-action`` pass SLUGS's ``--simpleRecovery`` /
``--biasForAction`` to the backend (issue 19), and the strategy still verifies."""

from __future__ import annotations

from pathlib import Path

import pytest

from synthesis import synth

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("flags,expected", [
    (["--recovery"], ["--simpleRecovery"]),
    (["--bias-for-action"], ["--biasForAction"]),
    (["--recovery", "--bias-for-action"], ["--simpleRecovery", "--biasForAction"]),
])
def test_options_reach_the_backend(flags, expected, tmp_path, monkeypatch):
    if not synth.OUR_SLUGS.is_file():
        pytest.fail("slugs/build/slugs is missing: run `make build`", pytrace=False)
    seen = []
    real = synth.run_backend

    def spy(binary, options, *rest, **kw):
        seen.append(list(options))
        return real(binary, options, *rest, **kw)

    monkeypatch.setattr(synth, "run_backend", spy)
    out = tmp_path / "corridor.gka"
    rc = synth.synth_main([str(REPO / "tests" / "specs" / "corridor.ltl"), "-o", str(out), "--quiet",
                           "--build-dir", str(tmp_path / "build"), *flags])
    assert rc == 0 and out.is_file()
    assert seen and seen[0][:2] == ["--explicitStrategy", "--jsonOutput"] and seen[0][2:] == expected

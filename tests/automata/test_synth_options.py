"""``gaitkeeper synth --bias-for-action`` passes SLUGS's ``--biasForAction`` to the backend, and
``--recovery`` writes SLUGS's recovery relation (``--simpleSymbolicStrategy``) beside the
automaton (issue 19; the explicit ``--simpleRecovery`` automaton of a real map is too big to
write, sim/recovery.py); the strategy still verifies."""

from __future__ import annotations

from pathlib import Path

import pytest

from synthesis import synth

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("flags,expected", [
    (["--recovery"], [[], ["--simpleSymbolicStrategy"]]),
    (["--bias-for-action"], [["--biasForAction"]]),
    (["--recovery", "--bias-for-action"], [["--biasForAction"], ["--simpleSymbolicStrategy"]]),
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
    assert seen and seen[0][:2] == ["--explicitStrategy", "--jsonOutput"]
    assert [seen[0][2:]] + seen[1:] == expected
    relation = tmp_path / "corridor.recovery.dddmp"
    assert relation.is_file() == ("--recovery" in flags)
    if relation.is_file():
        assert relation.read_text().startswith("# A symbolic GR(1) strategy") and ".ver DDDMP-2.0" in relation.read_text()

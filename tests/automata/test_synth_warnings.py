"""`gaitkeeper synth` prints the compiler's warnings (as `gaitkeeper compile` does), and an always
false guarantee is not called proof of unrealizability: here the environment's own initial
condition is unsatisfiable, so the spec is realizable although the guarantee is false."""

from __future__ import annotations

import subprocess
import sys

import pytest

from synthesis.synth import OUR_SLUGS

SPEC = """spec vacuous
env e : bool
sys x : 0..3
assume initially false
guarantee always x > 5
"""


@pytest.mark.skipif(not OUR_SLUGS.is_file(), reason="slugs/ is not built (make build)")
def test_synth_prints_the_warnings_and_their_wording_fits_a_realizable_spec(tmp_path):
    spec = tmp_path / "vacuous.ltl"
    spec.write_text(SPEC)
    r = subprocess.run([sys.executable, "-m", "gaitkeeper", "synth", str(spec), "--quiet"], capture_output=True,
                       text=True, cwd=tmp_path)
    assert r.returncode == 0 and "realizable" in r.stdout, r.stderr
    assert f"{spec}:5:1: warning: this guarantee is always false (the environment can make it vacuous " \
           "by breaking its assumptions; otherwise no play satisfies it)" in r.stderr
    assert f"{spec}:4:1: warning: this assumption is always false (the environment can never satisfy it: "\
           "every guarantee holds vacuously)" in r.stderr
    assert "unrealizable" not in r.stderr
    assert (tmp_path / "automata" / "vacuous.gka").is_file()  # the spec's project is its folder

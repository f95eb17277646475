"""One error family, one exit-status table (gaitkeeper/errors.py, README "Exit statuses")."""

from __future__ import annotations

import importlib

import pytest

from gaitkeeper import cli
from gaitkeeper.errors import (EXIT_ERROR, EXIT_USAGE, AutomatonError, BackendError, GaitkeeperError,
                               InputFileError, SimulationError, UsageError)

#: Every exception class a user can meet, by module: all of them belong to the family.
FAMILY = {
    "compiler.diagnostics": ["SpecError", "LocatedError"],
    "compiler.structured": ["FormulaError"],
    "synthesis.model": ["AutomatonError", "AutomatonSyntaxError"],
    "synthesis.synth": ["SynthError"],
    "sim.mission": ["MissionError"],
    "sim.automata_io": ["AutomatonUnavailable"],
    "sim.motion": ["ActionGameError"],
    "sim.world": ["ModelUnavailable"],
    "sim.belief_tracker": ["AssumptionBreak"],
    "psp.trajectory": ["InfeasibleStep"],
}


@pytest.mark.parametrize("module", sorted(FAMILY))
def test_every_error_class_belongs_to_the_family(module):
    mod = importlib.import_module(module)
    for name in FAMILY[module]:
        assert issubclass(getattr(mod, name), GaitkeeperError), f"{module}.{name}"


def test_gka_parse_errors_are_automaton_errors_not_spec_errors(tmp_path):
    from compiler.diagnostics import SpecError
    from synthesis import read_automaton

    bad = tmp_path / "bad.gka"
    bad.write_text("this is not an automaton\n")
    with pytest.raises(AutomatonError) as info:
        read_automaton(bad)
    assert not isinstance(info.value, SpecError)
    assert info.value.render().startswith(f"{bad}:1:")


def test_statuses_of_the_family():
    assert UsageError("x").exit_status == EXIT_USAGE
    assert InputFileError("f.ltl").exit_status == EXIT_USAGE
    for cls in (AutomatonError, BackendError, SimulationError, GaitkeeperError):
        assert cls("x").exit_status == EXIT_ERROR
    assert InputFileError("f.ltl").render("p") == "f.ltl: error: no such file"


def test_dispatcher_maps_the_family_to_its_status(monkeypatch, capsys):
    def raises_usage(argv, prog):
        raise UsageError("--frob needs a value")

    def raises_backend(argv, prog):
        raise BackendError("slugs: out of memory")

    for fn, status, text in ((raises_usage, 2, "gaitkeeper compile: error: --frob needs a value"),
                             (raises_backend, 1, "gaitkeeper compile: error: slugs: out of memory")):
        monkeypatch.setattr(cli, "resolve", lambda name, fn=fn: fn)
        assert cli.main(["compile"]) == status
        err = capsys.readouterr().err
        assert err.strip() == text and "internal error" not in err


@pytest.mark.parametrize("argv", [
    ["compile", "{missing}", "-o", "{tmp}/out.slugsin"],
    ["synth", "{missing}", "--quiet", "--build-dir", "{tmp}/b", "-o", "{tmp}/o.gka"],
    ["verify", "{missing}", "automata/pickup.gka"],
    ["verify", "specs/pickup.ltl", "{missing}"],
    ["diff", "{missing}", "automata/pickup.gka"],
    ["diff", "automata/pickup.gka", "{missing}"],
])
def test_a_missing_input_file_exits_2_in_every_subcommand(argv, tmp_path, capsys):
    missing = str(tmp_path / "nosuch.file")
    args = [a.format(missing=missing, tmp=tmp_path) for a in argv]
    assert cli.main(args) == 2
    err = capsys.readouterr().err
    assert missing in err and "Traceback" not in err

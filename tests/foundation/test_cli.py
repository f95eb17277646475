"""The ``gaitkeeper`` dispatcher: usage, unknown commands, not-yet-landed commands."""

from __future__ import annotations

import subprocess
import sys

from gaitkeeper import cli


def test_usage_lists_every_subcommand(capsys):
    assert cli.main(["--help"]) == 0
    out = capsys.readouterr().out
    for name in cli.SUBCOMMANDS:
        assert f"  {name} " in out


def test_unknown_command_is_a_usage_error(capsys):
    assert cli.main(["frobnicate"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown command 'frobnicate'" in err


def test_every_registered_entry_point_names_a_module_and_function():
    for name, (target, text) in cli.SUBCOMMANDS.items():
        module, sep, function = target.partition(":")
        assert sep == ":" and module and function.isidentifier(), name
        assert text
        assert callable(cli.resolve(name)), f"{name}: {target} does not exist"


def test_console_script_runs_without_traceback():
    result = subprocess.run([sys.executable, "-m", "gaitkeeper", "nosuch"], capture_output=True, text=True)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr

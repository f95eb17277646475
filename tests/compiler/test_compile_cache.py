"""compile_spec remembers the specs it compiled in this process (a simulator run compiles each
of its specs several times): a repeated compile returns the same result while the spec and
its imports read the same, and compiles again as soon as one of them changes."""

from __future__ import annotations

import pytest

from compiler.api import compile_spec
from compiler.diagnostics import SpecError

MAIN = """spec cached
import "part.ltl"
env door : bool
sys go : bool
guarantee always door -> go'
"""
PART = "sys wait : bool\nguarantee always eventually wait\n"


def _variables(compiled) -> list[str]:
    return sorted(v.name for v in compiled.structured.inputs + compiled.structured.outputs)


def test_a_repeated_compile_is_the_same_result_until_an_imported_file_changes(tmp_path):
    main, part = tmp_path / "main.ltl", tmp_path / "part.ltl"
    main.write_text(MAIN)
    part.write_text(PART)
    first = compile_spec(main, lower_now=False)
    second = compile_spec(main)
    assert second is first and "wait" in second.slugsin_text
    assert compile_spec(main, "shown.ltl") is not first  # another display path: its own messages

    part.write_text(PART.replace("wait", "rest"))  # same size, maybe the same mtime: the text decides
    third = compile_spec(main)
    assert third is not first and _variables(third) == ["door", "go", "rest"]
    assert "rest" in third.slugsin_text and "wait" not in third.slugsin_text


def test_a_spec_with_errors_raises_every_time_and_a_fixed_one_compiles(tmp_path):
    main, part = tmp_path / "main.ltl", tmp_path / "part.ltl"
    main.write_text(MAIN)
    part.write_text("sys wait : bool\nguarantee always eventually wiat\n")
    for _ in range(2):
        with pytest.raises(SpecError, match="wiat"):
            compile_spec(main)
    part.write_text(PART)
    assert _variables(compile_spec(main)) == ["door", "go", "wait"]
    part.unlink()  # an import that is gone is an error again, not the remembered spec
    with pytest.raises(SpecError, match="cannot import"):
        compile_spec(main)

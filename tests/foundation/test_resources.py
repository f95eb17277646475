"""gaitkeeper/resources.py: a spec's project, its automata and cache, and its companions."""

from __future__ import annotations

from gaitkeeper import resources


def test_a_lone_spec_is_its_own_project(tmp_path):
    spec = tmp_path / "deep" / "m.ltl"
    spec.parent.mkdir()
    spec.write_text("spec m\n")
    assert resources.project_of(spec) == spec.parent
    assert resources.automaton_of(spec) == spec.parent / "automata" / "m.gka"
    assert resources.build_dir_of(spec) == spec.parent / "build"


def test_the_nearest_folder_with_committed_automata_is_the_project(tmp_path):
    (tmp_path / "automata").mkdir()
    (tmp_path / "automata" / "x.gka").write_text("")
    (tmp_path / "specs" / "sub").mkdir(parents=True)
    spec = tmp_path / "specs" / "sub" / "m.ltl"
    spec.write_text("spec m\n")
    assert resources.project_of(spec) == tmp_path
    (tmp_path / "specs" / "automata").mkdir()  # a folder named automata without automata is no marker
    assert resources.project_of(spec) == tmp_path


def test_companions_come_from_the_project_then_beside_the_spec_then_bundled(tmp_path):
    spec = tmp_path / "m.ltl"
    spec.write_text("spec m\n")
    assert resources.companion(spec, "specs/action.ltl") == resources.bundled("specs/action.ltl")
    (tmp_path / "action.ltl").write_text("spec action\n")
    assert resources.companion(spec, "specs/action.ltl") == tmp_path / "action.ltl"
    (tmp_path / "specs").mkdir()
    (tmp_path / "specs" / "action.ltl").write_text("spec action\n")
    assert resources.companion(spec, "specs/action.ltl") == tmp_path / "specs" / "action.ltl"


def test_the_checkout_provides_the_bundled_files_and_the_synthesizer(repo):
    assert resources.CHECKOUT == repo
    assert resources.bundled("specs/action.ltl") == repo / "specs" / "action.ltl"
    assert resources.synthesizer() == repo / "slugs" / "build" / "slugs"

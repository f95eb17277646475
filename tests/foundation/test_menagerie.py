"""Finding Cassie under an offline MENAGERIE_ROOT."""

from sim.menagerie import cassie_scene_path


def test_finds_scene_under_root(tmp_path):
    (tmp_path / "agility_cassie").mkdir()
    scene = tmp_path / "agility_cassie" / "scene.xml"
    scene.write_text("<mujoco/>")
    assert cassie_scene_path({"MENAGERIE_ROOT": str(tmp_path)}) == scene


def test_none_when_unset_or_empty(tmp_path):
    assert cassie_scene_path({}) is None
    assert cassie_scene_path({"MENAGERIE_ROOT": str(tmp_path)}) is None

"""sim.menagerie.cassie_model_path: the robot-only model under MENAGERIE_ROOT, or None."""

from __future__ import annotations

from sim.menagerie import cassie_model_path


def test_model_under_root(tmp_path):
    (tmp_path / "agility_cassie").mkdir()
    assert cassie_model_path({"MENAGERIE_ROOT": str(tmp_path)}) is None  # folder without cassie.xml
    xml = tmp_path / "agility_cassie" / "cassie.xml"
    xml.write_text("<mujoco/>")
    assert cassie_model_path({"MENAGERIE_ROOT": str(tmp_path)}) == xml


def test_no_root_no_cache_no_download(tmp_path, monkeypatch):
    monkeypatch.delenv("MENAGERIE_ROOT", raising=False)
    monkeypatch.setenv("MENAGERIE_CACHE_DIR", str(tmp_path / "cache"))
    assert cassie_model_path({}, download=False) is None

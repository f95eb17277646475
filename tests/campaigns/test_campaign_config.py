"""campaign_config records the patience the episodes will use (sim/campaign_setup.py).

An episode derives its default patience from the navigation automaton it plays
(``--strategy``'s, sim/episode.py), so the configuration a results file is keyed by must be
derived from that same automaton, not from the default one."""

from __future__ import annotations

import argparse

import sim.campaign_setup as setup


class _Automaton:
    def __init__(self, name):
        self.name = name
        self.slugsin_sha256 = "sha-" + name


def test_the_recorded_patience_comes_from_the_automaton_the_episodes_play(monkeypatch):
    seen = []

    def fake_patience(steps, mission, automaton):
        seen.append(automaton.name)
        return {"default": 22, "bias": 7}[automaton.name]

    monkeypatch.setattr(setup, "default_patience", fake_patience)
    monkeypatch.setattr("sim.mission.load_mission", lambda spec: object())
    args = argparse.Namespace(spec="x.ltl", steps=200, patience=None, obstacle="adversarial")
    default, bias = _Automaton("default"), _Automaton("bias")

    config, _ = setup.campaign_config(args, default, None, None)
    assert config["patience"] == 22 and seen == ["default"]
    config, hashes = setup.campaign_config(args, default, None, None, episode_automaton=bias)
    assert config["patience"] == 7 and seen[-1] == "bias"
    assert hashes["spec"] == "sha-default"  # the spec's hash is the compiled spec's, whichever strategy
    args.patience = 5
    config, _ = setup.campaign_config(args, default, None, None, episode_automaton=bias)
    assert config["patience"] == 5 and len(seen) == 2

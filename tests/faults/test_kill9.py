"""Kill -9 at random moments leaves every artefact absent or complete (docs/bench.md, "Fault
injection").

50 seeded trials each of ``gaitkeeper synth``, ``gaitkeeper policy --emit`` and
``gaitkeeper sim --no-cassie --no-video`` (the tiny mission of tests/sim_executor), run two at a time from the fork server of
``forkserver.py`` and killed with SIGKILL after a delay drawn from [0, 1.5 T] (T: one clean
run; two run at once, so some finish). Independent truth: the bytes of a clean run of the same command (figures, automata,
generated specs, the strategy, the symbol table), parsed where a parser exists; the synth
cache entry, whose content has timings, is checked through its own hash and the hash of the
automaton it names. Afterwards no process of any trial is left, and a run in a killed trial's
folder completes, matches the clean bytes and removes the leftover temporary files.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gaitkeeper import fileio

REPO = Path(__file__).resolve().parents[2]
SERVER = Path(__file__).with_name("forkserver.py")
TRIALS = 50

COMMANDS = {
    "synth": ["synth", str(REPO / "tests/specs/features.ltl"), "-o", "{dir}/out.gka",
              "--build-dir", "{dir}/build", "--quiet"],
    "policy": ["policy", "--emit", "{dir}/keyframe_policy.ltl"],
    # the 3 x 4 tiny navigation mission (tests/sim_executor) with the real action game
    "sim": ["sim", "--spec", str(REPO / "tests/sim_executor/specs/tiny_nav.ltl"), "--action-spec",
            str(REPO / "specs/action.ltl"), "--no-cassie", "--no-video", "--steps", "3", "--allow-unreached",
            "--out", "{dir}"],  # 3 steps reach no goal on purpose
}


def _workdir(name: str, root: Path) -> Path:
    """The folder the commands run in: the repository, or for sim a scratch folder with the
    committed action automaton (the tiny mission's own is synthesized there by the clean run)."""
    if name != "sim":
        return REPO
    work = root / "work"
    (work / "automata").mkdir(parents=True)
    (work / "automata" / "action.gka").write_bytes((REPO / "automata" / "action.gka").read_bytes())
    return work


def _files(folder: Path) -> dict[str, Path]:
    return {str(p.relative_to(folder)): p for p in sorted(folder.rglob("*"))
            if p.is_file() and p.name not in (".stdout", ".stderr")}


def _run_server(name: str, root: Path, seed: int) -> dict:
    root.mkdir(parents=True, exist_ok=True)
    plan = {"seed": seed, "parallel": 2, "trials": TRIALS, "argv": COMMANDS[name], "root": str(root),
            "cwd": str(_workdir(name, root))}
    plan_path = root / "plan.json"
    plan_path.write_text(json.dumps(plan))
    proc = subprocess.run([sys.executable, str(SERVER), str(plan_path)], capture_output=True, text=True,
                          cwd=REPO, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _normalised(path: Path, folder: Path) -> bytes:
    data = path.read_bytes()
    if path.suffix == ".json":  # paths of the run's own files are inside the folder
        data = data.replace(str(folder).encode(), b"{dir}")
    return data


def _check_complete(name: str, rel: str, path: Path, folder: Path, reference: dict[str, bytes]) -> None:
    """``path`` (relative name ``rel``) is a complete artefact equal to the clean run's."""
    if rel.endswith(".synth.json"):
        from synthesis.synth import read_cache_entry

        entry = read_cache_entry(path, quiet=True)
        assert entry is not None, f"{path}: damaged cache entry"
        gka = folder / "out.gka"
        assert entry["automaton"] == str(gka)
        assert entry["automaton_sha256"] == hashlib.sha256(reference["out.gka"]).hexdigest()
        return
    if rel.endswith(".lock"):
        assert path.stat().st_size == 0
        return
    assert rel in reference, f"{path}: not an output of a clean run"
    data = _normalised(path, folder)
    assert data == reference[rel], f"{path}: differs from the clean run ({len(data)} bytes)"
    if rel.endswith(".gka"):
        from synthesis import read_automaton

        read_automaton(path)
    elif rel.endswith(".json"):
        json.loads(data)


def _alive_in_groups(pgids: set[int]) -> list[str]:
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            fields = stat[stat.rindex(")") + 2:].split()
            if int(fields[2]) in pgids and fields[0] != "Z":
                found.append(f"{entry.name}: {(entry / 'cmdline').read_bytes()[:120]!r}")
    return found


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_kill9_leaves_no_truncated_or_corrupt_artefact(name, tmp_path):
    seed = {"policy": 1, "sim": 2, "synth": 3}[name]
    report = _run_server(name, tmp_path, seed)
    clean = tmp_path / "clean"
    reference = {rel: _normalised(p, clean) for rel, p in _files(clean).items()}
    assert reference, "the clean run wrote nothing"
    killed = [t for t in report["trials"] if t["killed"]]
    finished = [t for t in report["trials"] if not t["killed"]]
    assert killed, "no trial was killed: the delays do not cover the run"
    leftovers = present = 0
    for t in report["trials"]:
        folder = Path(t["dir"])
        if not t["killed"]:
            assert t["status"] == 0, (folder / ".stderr").read_text()[-1500:]
        for rel, path in _files(folder).items():
            if fileio.is_temporary(path):
                assert t["killed"], f"{path}: a temporary file after a run that ended"
                leftovers += 1
                continue
            present += 1
            _check_complete(name, rel, path, folder, reference)
        if not t["killed"]:
            assert set(_files(folder)) >= set(reference), f"{folder}: a finished run lacks outputs"
    time.sleep(0.3)
    stray = _alive_in_groups({t["pid"] for t in report["trials"]})
    assert not stray, f"processes of killed trials still run: {stray}"
    # a new run where a killed one left its temporary files completes and cleans up
    recovery = report["recovery"]
    victim = Path(recovery["dir"])
    assert recovery["status"] == 0, (victim / ".stderr").read_text()[-1500:]
    after = _files(victim)
    assert not [p for p in after.values() if fileio.is_temporary(p)], "stale temporary files were kept"
    assert set(after) >= set(reference)
    for rel, path in after.items():
        _check_complete(name, rel, path, victim, reference)
    line = (f"{name}: {TRIALS} trials, {len(killed)} killed, {len(finished)} finished; clean runs "
            f"{report['clean_seconds']:.2f} s; {present} artefacts checked, {leftovers} temporary files left by kills")
    print(line)
    fileio.write_text(REPO / "build" / "faults" / f"kill9_{name}.txt", line + "\n")  # for docs/bench.md

"""The paper's Fig. 4 (steering walking: geometry and phase portraits with the safety region)
and Fig. 5 (viability of steering transitions) as PNG files, with matplotlib's Agg backend.

* ``fig4a_steering_topview.png`` — CoM path, footholds and the local frame of each keyframe
  for a right turn (Fig. 4a: the frame turns by dtheta at each heading change);
* ``fig4b_sagittal_phase.png`` / ``fig4c_lateral_phase.png`` — the previous, current and next
  steps of the turn in sagittal / lateral phase space (offset from the stance foot against
  velocity), with the region the criteria require shaded: sagittally the CoM must stay
  above the asymptotes |v| = omega |u| (it crosses its foot's apex), laterally below them
  (its velocity reaches zero before the foot);
* ``fig5a_step_length.png`` / ``fig5b_heading_change.png`` — viable (v_apex, Delta y_2,c,
  Delta y_1,n) samples of psp.viability.fig5_maps (blue: the more robust map).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from psp import constants as K
from psp.keyframe import DiscreteAction, Foot
from psp.trajectory import Trajectory, plan
from psp.viability import ViabilityMap, fig5_maps
from gaitkeeper import fileio

_META = {"Software": None}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def steering_example() -> Trajectory:
    """The walk drawn in Fig. 4: start, straight steps up to the cruising speed, a 90-degree
    right turn in four 22.5-degree steps starting on the right foot, straight steps, stop."""
    seq = [("none", "large")] * 6 + [("right", "small"), ("right", "large")] * 2 + [("none", "large")] * 3
    st, acts = Foot.RIGHT, []
    for hc, length in seq:
        acts.append(DiscreteAction(st, hc, length))
        st = st.other
    acts.append(DiscreteAction(st, "none", "medium", c_stop=True))
    return plan(acts)


def fig4(out: Path) -> list[Path]:
    """Write the three panels of Fig. 4 into ``out``; returns their paths."""
    plt = _pyplot()
    tr = steering_example()
    paths = []

    fig, ax = plt.subplots(figsize=(6, 6))
    ax.plot(tr.com[:, 0], tr.com[:, 1], "k-", lw=2, label="CoM")
    for side, colour in (("left", "tab:blue"), ("right", "tab:orange")):
        m = np.array([s == side for s in tr.foot_sides])
        ax.plot(tr.footholds[m, 0], tr.footholds[m, 1], "s", color=colour, label=f"{side} foot")
    for (x, y, _z), yaw in zip(tr.apex_positions, tr.headings):
        ax.arrow(x, y, 0.15 * math.cos(yaw), 0.15 * math.sin(yaw), color="tab:red", width=0.004,
                 length_includes_head=True)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]"), ax.set_ylabel("y [m]")
    ax.set_title("Fig. 4a: steering walk, footholds and local frames (red)")
    ax.legend(loc="lower left")
    paths.append(out / "fig4a_steering_topview.png")
    _save(fig, paths[-1])
    plt.close(fig)

    # phase portraits of the previous, current and next step around the first turn step
    turn = next(i for i, a in enumerate(tr.actions) if a.dtheta != 0.0)
    w = K.OMEGA
    labels = {turn - 1: "p", turn: "c", turn + 1: "n"}
    for col, (name, title, region) in enumerate((
            ("fig4b_sagittal_phase.png", "Fig. 4b: sagittal phase space", "above"),
            ("fig4c_lateral_phase.png", "Fig. 4c: lateral phase space", "below"))):
        fig, ax = plt.subplots(figsize=(6, 4.5))
        u_all = tr.local[:, 2 * col]
        lim = float(np.max(np.abs(u_all[np.isin(tr.step_index, list(labels))]))) * 1.15
        u = np.linspace(-lim, lim, 200)
        if region == "above":
            ax.fill_between(u, w * np.abs(u), w * lim * 1.5, color="tab:green", alpha=0.15,
                            label="safe: crosses the apex")
        else:
            ax.fill_between(u, -w * np.abs(u), w * np.abs(u), color="tab:green", alpha=0.15,
                            label="safe: turns back before the foot")
        ax.plot(u, w * u, "k--", lw=0.8), ax.plot(u, -w * u, "k--", lw=0.8)
        for k, lab in labels.items():
            colour = f"C{list(labels).index(k)}"
            for phase, style in ((False, "-"), (True, ":")):
                m = (tr.step_index == k) & (tr.on_next_foot == phase)
                ax.plot(tr.local[m, 2 * col], tr.local[m, 2 * col + 1], style, color=colour, lw=2,
                        label=f"step {lab}" + (" (after the switch)" if phase else ""))
        ax.set_xlim(-lim, lim)
        ax.set_xlabel("offset from the stance foot [m]"), ax.set_ylabel("velocity [m/s]")
        ax.set_title(title)
        ax.legend(loc="upper left", fontsize=8)
        paths.append(out / name)
        _save(fig, paths[-1])
        plt.close(fig)
    return paths


def _scatter(ax, vm: ViabilityMap, colour: str, label: str) -> None:
    vv, dd = np.meshgrid(vm.v_apex, vm.dy2_c, indexing="ij")
    m = vm.viable
    ax.scatter(vv[m], dd[m], vm.dy1_n[m], s=6, color=colour, label=f"{label} ({vm.count} viable)")


def fig5(out: Path) -> list[Path]:
    """Write the two panels of Fig. 5 into ``out``; returns their paths."""
    plt = _pyplot()
    maps = fig5_maps()
    paths = []
    for panel, (name, labels) in {
            "a": ("fig5a_step_length.png", ("d = 0.3 m", "d = 0.4 m")),
            "b": ("fig5b_heading_change.png", ("dtheta = 22.5 deg", "dtheta = 30 deg"))}.items():
        blue, red = maps[panel]
        fig = plt.figure(figsize=(6.5, 5))
        ax = fig.add_subplot(projection="3d")
        _scatter(ax, blue, "tab:blue", labels[0])
        _scatter(ax, red, "tab:red", labels[1])
        ax.set_xlabel("v_apex [m/s]"), ax.set_ylabel("dy2,c [m]"), ax.set_zlabel("dy1,n [m]")
        ax.set_title(f"Fig. 5{panel}: viable right steering on the right foot")
        ax.legend(fontsize=8)
        paths.append(out / name)
        _save(fig, paths[-1])
        plt.close(fig)
    return paths


def write_all(out: Path | str) -> list[Path]:
    """All figures into directory ``out`` (created); returns the written paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    return fig4(out) + fig5(out)


def _save(fig, path) -> None:
    """Save ``fig`` to ``path`` atomically (``gaitkeeper.fileio``)."""
    with fileio.replacing(path) as tmp:
        fig.savefig(tmp, dpi=110, metadata=_META)

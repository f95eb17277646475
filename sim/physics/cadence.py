"""Cassie walking psp's CoM path at its own cadence with ALIP foot placement (issue 12).

Why a second gait (docs/sim-mujoco.md, Physics, session 4): psp's steps last 1.1-1.5 s, and on
Cassie's line feet neither a long single support (the lateral CoM diverges as exp(omega t)) nor
a long double support (staggered line feet support the CoM only on a 5-6 cm wide strip) can be
walked.  The published Cassie gaits step every 0.4 s: 0.3 s single and 0.1 s double support
(dairlib's ALIP walking gains; Gong and Grizzle).  This walker does that:

* **timing**: single support ``T_ss``, then double support ``T_ds`` that starts when the swing
  foot really touches the ground (MuJoCo's contact, not the clock; a foot that has not landed
  ``late`` after its time keeps lowering);
* **foot placement** (:func:`sim.physics.alip.alip_foothold`): every control tick of a swing
  until ``freeze`` before its end, from the angular momentum about the real stance contact,
  predicted to the pivot switch (touch-down plus half the double support, where the weight
  moves) and chosen so the next step ends with the wanted momentum
  ``m H (v_des + k_pos (c_goal - c))`` (per heading axis) plus the periodic lateral term of a gait of width ``W``
  (``m H W omega sinh(omega T) / (2 (1 + cosh(omega T)))``, sign by the stance foot);
  ``v_des`` is psp's CoM velocity read at the end of the next step (``v_preview``) and
  ``c_goal`` psp's CoM, both averaged over ``v_window`` along the heading and over one psp
  stride ``v_window_lat`` across it (:func:`psp_goal`: psp's lateral sway is its pendulum, not a
  path): the robot follows psp's CoM path and speed, and psp's footholds are its safety
  envelope (the touch-downs are reported against them); each step records ALIP's foothold
  before the reach and width limits and which one clipped it (``width_clips``, ``reach_clips``);
* **the QP** (:class:`sim.physics.osc.OSC`) tracks the CoM height only (its horizontal motion is
  the foot placement's job), the pelvis (upright, psp's heading), the swing sole on
  :func:`sim.physics.walker.swing_curve` to the ALIP target ``land_depth`` below the ground (so
  the foot meets it late in the curve, slowly) and the stance contacts, with the centre of
  pressure kept mid-foot (``Gains.cop_w``: ALIP's pivot); the leaving foot is unloaded over
  the first half of the double support.

Before the plan's time Cassie settles (``settle``): the CoM lowers to ``H`` and moves to
``prewidth`` inside the first stance foot, so the first single support starts near balance.

Keyframe mode (``Cadence(keyframes=True)``, gait "keyframe"): the own step of a foot nearest in
time to each of psp's touch-downs (:class:`PspFootholds`) lands on psp's foothold, ALIP's change
of it bounded by ``psp_bound`` together with the no-crossing limit (:func:`keyframe_foothold`;
the change applied is the one reported, never above the bound; a step for which both cannot
hold is released to ALIP and its psp foothold stays unmatched); the step before it is placed by
:func:`sim.physics.alip.alip_foothold_preview` so that ALIP's next foothold is psp's; after psp's
last foothold Cassie stands.  Measured: it falls at 3.8 s in every short scenario (laterally;
docs/sim-mujoco.md, Physics, sessions 5 and 6), where the cadence walker itself walks
scenarios 2-4 short.

Spread preview (``Cadence(keyframes=True, spread=True)``; session 7): every free step within
``horizon`` own steps of psp's next foothold is placed by
:func:`sim.physics.alip.alip_multistep_preview` (per heading axis: the least-squares change of
each step's own ALIP foothold, at most ``spread_dev``, that makes psp's foothold the natural ALIP
foothold of its step, with the reach and width limits as constraints), so each step moves part
of the way.  Every touch-down records ``predicted_next``, the next step's ALIP foothold as the
model predicts it at this step's last update, and the next one ``model_miss``, its own ALIP
foothold less that prediction (sagittal, outwards); ``observer`` low-passes the miss per foot
(from ``observer_init``) and the spread preview aims psp's foothold less it.  Measured: it
falls later (7.1 s in scenario 2 short, with the seed measured on the free walker) but falls;
off by default (docs/sim-mujoco.md, Physics, session 7).

Identified map (``Cadence(..., spread=True, step_map=...)``, session 7 second round): the spread
preview plans with the walker's own step-to-step map (:mod:`sim.physics.stepmap`, fitted over
the touch-downs' ``switch_state`` and ``step``) instead of ALIP's.  Measured: later falls than with
ALIP's map under the same settings (scenario 2 short: 7.3 s against 3.4 s), scenario 4 short
steps on all of psp's footholds and falls 0.5 s after the plan's end; off by default.

The plan's end (keyframe mode, session 8): ``stop_steps`` free steps after psp's last foothold
until the CoM is slow, ``stand_match`` (the stand's reference starts at the CoM's velocity) and
``stand_cop_w``; all off by default.  Measured: scenario 4 short still falls (11.9 s): the last
pinned steps leave a state no stand or step recovers (docs/sim-mujoco.md, Physics, session 8).

Session 9: ``release_next`` releases a pinned step when the next own foothold, predicted from its
landing (:func:`next_foothold`), lies more than ``release_margin`` outside the step limits
(reported, the foothold stays unmatched); ``retime`` moves a pinned step's touch-down towards
psp's time; ``release_alip`` makes the release predict by ALIP's flow even with a map;
``swing_w`` sets the swing sole's QP weight (:func:`walk_gains`).  All off by default.  Measured:
scenario 4 short walks without a fall with the identified map, session 8's plan end and
``release_next`` 0.1 m, scenario 2 short with the same, ``release_alip`` and ``swing_w`` 50 (one
foothold released in each, so neither is completed); ``retime`` does not help; scenarios 3 and 5
still fall (docs/sim-mujoco.md, Physics, session 9).

Session 10 (all off by default): the stand after the plan, ``stand_hold`` (the last double
support keeps both feet loaded, a force floor while standing), ``stand_capture`` (stop steps
placed by the capture point, :func:`capture_stop_foothold`, until it lies inside the support
polygon, :func:`support_margin`), ``stand_square``, ``stand_width``; on stairs ``tread_back``,
``tread_front``, ``tread_ahead`` (:func:`tread_foothold`), ``terrain_apex`` (:func:`path_apex`)
and ``height_blend``.  Measured: scenario 3 short walks the plan and stands to the run's end
with ``stand_hold``, ``stand_capture`` and ``stand_square`` 0.08 (two footholds released, so not
completed; the same stand makes scenarios 2 and 4 fall); scenario 5's first trip was the stance
tarsus on the riser's nose, moving the footholds off it delays the fall to 4.0 s
(docs/sim-mujoco.md, Physics, session 10).

Session 10: :func:`keyframe_cadence` is keyframe mode's one setting (gait "keyframe"): session 9's
scenario-4 setting with ``T_ss`` 0.35 s and ``psp_delay`` 0.2 s walks scenarios 2 and 4 short
without a fall (not completed: footholds released).  Also opt-in: ``swing_replan`` (the swing's
horizontal reference replanned each tick from its own state, :func:`replan_quintic`),
``swing_rigid`` (the swing feedback on the rigid model's sole), ``phase_lock`` (every own step
shares the time to psp's next foothold) and ``psp_delay``; measured in docs/sim-mujoco.md, Physics,
session 10.

Session 11: ``release_back`` (in :func:`keyframe_cadence`, 0.28 m) also releases a pinned step whose
next own step is predicted that far behind it (:func:`release_limit`).  Why: from psp's fifth
step on psp steps every 0.905 s, two of the walker's ~0.43 s steps, while psp's consecutive
footholds belong to opposite feet, so between them lie an odd number of own steps: they
alternate three and one, and the one is a 0.4 m step in 0.43 s that a pinned landing cannot take
from a CoM walking at psp's 0.44 m/s (the full scenario 2 fell so at 11.14 s: the CoM stopped and
turned back over psp's left foothold 4).  Measured in docs/sim-mujoco.md, Physics, session 11.

Session 12 (pace12; all off by default): ``one_to_one`` takes psp's footholds one own step each,
in order (:meth:`PspFootholds.claim_next`), each swing starting ``T_ss`` before psp's
touch-down, the double support before it held (``hold_com_w``, ``hold_cop_w``, ``hold_pin``) and
the CoM launched across the heading from the feet's middle (``hold_launch``,
:func:`hold_lateral`), for psp's plans at Cassie's pace (``sim.physics.scenarios.build(...,
pace="cassie")``: 0.2 m steps every 0.451 s once psp has sped up).  Measured: psp's slow, narrow
first steps from rest still fall (2.99 s in scenario 2 short; docs/sim-mujoco.md, Physics,
session 12).

Session 13 (pace13; all off by default): ``hold_max`` caps a one-to-one hold after a touch-down
(not the hold before psp's restart), and one to one follows psp's order of feet
(:meth:`PspFootholds.earliest`: psp restarts on the foot it set down beside its stop foot).
Measured on psp's quick start (``scenarios.build(..., pace="cassie_quick")``, psp's start from
rest at 0.35 m/s, every step at the walker's period): scenario 2 short is walked one own step per
psp step and completed without a fall; the full scenario 2 takes all 52 psp footholds one to one
and falls in the stop steps after them; scenario 4 short falls in the restarted walk
(docs/sim-mujoco.md, Physics, session 13).

Session 13 (stop13; off by default): ``stop_capture`` aims psp's stop at the capture point of the
CoM's own state, not psp's (:meth:`PspFootholds.beside`, :func:`stop_capture_foothold`): psp's
stop foot on it along the heading, the foot beside it so that the feet's middle is there, each
within ``psp_bound``.  Measured: the full scenario 2 on psp's quick start is then walked one own
step per psp step and completed without a fall and without a stop step; scenario 4 short still
falls (docs/sim-mujoco.md, Physics, session 13 (psp's stop at the CoM's own capture point)).

Session 11, stairs (all off by default): ``stair_plan`` (each step's sagittal foothold planned
with the next ones on the treads, :func:`stair_preview` over :func:`tread_windows`; a pinned step
it takes out of the bound is released, reason "tread"), ``alip_drop`` (a step onto other ground
placed with the momentum about the new contact, :func:`alip_foothold_drop`), ``blend_by`` and
``com_ramp`` (the CoM's descent, :func:`ground_ramp`).  Measured: scenario 5 short walks down to
the third tread and still falls (6.6-7.0 s, against 5.2 s for session 10's :func:`keyframe_cadence` alone;
docs/sim-mujoco.md, Physics, session 11 (stairs)).

Session 11 (the stop and the stand): ``stand_cop_floor`` tests the stand's capture point on the
polygon the centre of pressure can reach with the stand's force floor (:func:`cop_floor_polygon`),
``stand_trust_capture`` exempts a stance a capture stop step made, and ``stand_max_width``
(:func:`stop_step_inwards`) brings wide stop steps in.  :data:`STAND11` (opt-in) adds session 10's
stand with the first two, ``stand_square`` 0.25 and ``swing_w`` 35 to session 10's keyframe setting:
scenarios 2, 3 and 4 short walk and stand after the plan without a fall (footholds released, so not completed); a point along
``swing_w`` (30 and 40 fall standing in one scenario each) and ``stand_margin`` (0.05 falls in
scenario 2); ``stand_max_width`` did not help
(docs/sim-mujoco.md, Physics, session 11).

Session 12 (stand12), in :func:`keyframe_cadence`: :data:`STAND12`, the stop and the stand
(``stand_hold``, the capture steps after ``stop_settle`` ALIP stop steps, the stand's test on the
region the centre of pressure can reach, :func:`cop_reach_polygon`, a capture stance trusted only
unclipped, ``stand_trust_within``, and a floor per foot while standing, ``stand_fz_foot`` with
``Gains.fz_min_foot``), and ``max_ahead`` 0.6 m.  Measured: scenarios 2, 3 and 4, short and full,
walk the whole plan and stand to the run's end without a fall (footholds released, so not
completed; docs/sim-mujoco.md, Physics, session 12).

Session 13 (release13; opt-in): ``k_int``, the integral of psp's CoM error in the foot placement's
wanted velocity (:func:`integrate_goal_error`, :func:`goal_integral_velocity`).  At Cassie's pace the
keyframe walker limps because three things pull its own footholds off psp's: its touch-downs drift
0.018 s per step through psp's (0.433 s steps against psp's 0.451 s), its CoM lags psp's by
0.14-0.34 m (0.17 m in the free walker: its steps end slower than ALIP aims them) and its own steps
are 0.36 m wide where psp's are 0.29 m; every pin against its own foothold then swings the next one
the other way.  ``k_int`` closes the lag and ``W`` 0.16 the width: scenario 2 short at that pace
releases 3 of 14 footholds (9 before), all in psp's start from rest; the phase is not fixed
(docs/sim-mujoco.md, Physics, session 13).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import time
from dataclasses import dataclass

import mujoco
import numpy as np

from sim.physics.alip import G, alip_flow, alip_foothold, alip_foothold_preview, alip_multistep_preview, angular_momentum_about
from sim.physics.gains import Gains
from sim.physics.osc import OSC
from sim.plan import MotionPlan
from sim.world import FEET, FOOT_RADIUS, World


@dataclass(frozen=True)
class Cadence:
    """Timing and foot-placement constants of the cadence walker (module docstring)."""

    T_ss: float = 0.3            # [s] single support (dairlib's ALIP gains for Cassie)
    T_ds: float = 0.1            # [s] double support
    H: float = 0.8               # [m] CoM height above the stance foot's ground (psp's pendulum)
    W: float = 0.24              # [m] nominal step width of the periodic lateral term
    k_pos: tuple = (1.0, 1.0)    # [1/s] psp's CoM position error -> wanted velocity (sagittal, lateral)
    v_window: float = 1.2        # [s] psp's CoM velocity and position are averaged over this window
    v_window_lat: float = 2.4    # [s] ... and laterally over this one (about a psp stride)
    v_preview: bool = True       # psp's velocity read at the end of the next step (where ALIP aims)
    ds_shift: float = 0.5        # the pivot switch, as a fraction of the double support
    ds_unload: float = 0.5       # the leaving foot is unloaded over this fraction of it
    ds_floor: float = 0.6        # the landed foot's force bound starts at this fraction
    freeze: float = 0.05         # [s] before the swing's end its target stops moving
    apex: float = 0.08           # [m] swing apex above the highest ground under the path
    land_depth: float = 0.01     # [m] the swing curve ends this far below the ground
    late: float = 0.12           # [s] a swing not down by then counts as landed (reported)
    min_width: float = 0.10      # [m] lateral distance kept between the feet (no crossing)
    max_width: float = 0.45
    max_ahead: float = 0.5       # [m] sagittal reach of a step from the stance foot
    max_behind: float = 0.4
    settle: float = 2.5          # [s] standing before the plan's time
    prewidth: float = 0.07       # [m] the CoM ends the settle this far inside the first stance foot
    # keyframe mode (gait "keyframe", :class:`PspFootholds`): the own step of a foot nearest in
    # time to each of psp's touch-downs is aimed at psp's foothold, the step before it placed so
    # that ALIP's foothold then is psp's (two-step preview); after psp's last foothold, stand
    keyframes: bool = False
    psp_bound: float = 0.08      # [m] ALIP's change of a psp foothold, at most (reported per step)
    stand_blend: float = 1.0     # [s] after the last step the CoM moves between the feet over this
    preview: bool = True
    # the correction spread over the steps before a pinned one (:func:`sim.physics.alip.
    # alip_multistep_preview`): every free step within ``horizon`` own steps of psp's next
    # foothold (that step included) is planned so that psp's foothold is ALIP's natural one
    spread: bool = False
    horizon: int = 4
    spread_dev: float | None = 0.04  # [m] each step changes its own ALIP foothold by at most this
    spread_weight: float = 1e4       # the terminal condition's weight against the changes'
    # the model's miss, observed: each step's ALIP foothold against the one predicted for it at
    # the step before (sagittal, outwards), low-passed per foot with this gain per step; the
    # spread preview aims psp's foothold less the pinned foot's (0: off)
    observer: float = 0.0
    observer_init: tuple = (0.0, 0.0)  # [m] its value before the first step (sagittal, outwards)
    # diagnostic: every third step of the free walker is moved this far outwards of its ALIP
    # foothold, then inwards, alternately (the robot's response, against ``model_miss``; 0: off)
    probe: float = 0.0
    # the spread preview plans with this map (a :class:`sim.physics.stepmap.StepMap`, the
    # walker's own, identified) instead of ALIP's (None)
    step_map: object = None
    step_map_axes: tuple = (True, True)  # ... on these heading axes (sagittal, lateral); ALIP's on the rest
    # the plan's end (keyframe mode, session 8): after psp's last foothold up to ``stop_steps``
    # more own (free ALIP) steps towards psp's final CoM, until the CoM's horizontal speed at a
    # double support's end is at most ``stop_speed`` (0: stand at once, as before)
    stop_steps: int = 0
    stop_speed: float = 0.3      # [m/s]
    # the stand's CoM reference starts at the CoM's measured velocity (a cubic Hermite blend to
    # the feet's midpoint) instead of at rest (False: the quintic from rest, as before)
    stand_match: bool = False
    stand_cop_w: float | None = None  # the stand's Gains.cop_w (None: SETTLE_GAINS', as before)
    # session 10: the stand entered with both feet loaded (``stand_hold``): whether the double
    # support that starts at a touch-down is the last one is decided at that touch-down (the
    # stop-speed test moves there), and then its leaving foot is not unloaded; while standing
    # every contact point of a foot on the ground carries at least ``stand_fz_min`` [N] and a
    # foot off the ground is pressed down at ``stand_press`` [m/s^2] (:func:`stand_gains`).
    # Without it the last double support unloads the leaving foot as in walking, its spring
    # flings it up ~1 cm, and the stand then shifts the whole weight from foot to foot: each
    # unloaded foot is flung 10-15 cm and Cassie stands on one line foot (session 10, scenario 3)
    stand_hold: bool = False
    stand_fz_min: float = 40.0
    stand_press: float = 5.0
    # session 10: the stop by the capture point (``stand_capture``, with ``stand_hold``): every
    # free step after psp's last foothold lands where the capture point, predicted to its pivot
    # switch, is the middle of the two feet (:func:`capture_stop_foothold`), within the step
    # limits, and Cassie stands at the first touch-down whose capture point lies at least
    # ``stand_margin`` [m] inside the support polygon of the four contact points
    # (:func:`support_margin`), else steps again (at most ``stop_steps``, then stands anyway).
    # Without it a stop step is ALIP's walking step and the stand can begin with the capture
    # point on the stance foot's line (scenario 3 short: 0.5 cm inside it; it fell standing)
    stand_capture: bool = False
    stand_margin: float = 0.03
    # ... and only to a square stance (``stand_square`` [m] > 0): a stop step takes the capture
    # point's foothold only when it lands at most this far ahead or behind the stance foot
    # (else ALIP's walking step, which slows the CoM), and Cassie stands only on feet at most this
    # far apart along the heading: on staggered line feet the sagittal and lateral corrections
    # need the centre of pressure on opposite feet (session 4), and a stand there fell (session 10)
    stand_square: float = 0.0
    # ... and a capture stop step lands at least ``stand_width`` [m] outwards of the stance foot,
    # and Cassie stands only on feet at least this far apart across the heading (0: off; line
    # feet 13 cm apart fell standing, scenario 4, session 10)
    stand_width: float = 0.0
    # session 11: ... and at most ``stand_max_width`` [m] across it (0: off): a stop step after
    # psp's last foothold (the capture step or ALIP's) lands at most this far outwards of the
    # stance foot, but never so narrow that the capture point predicted to its switch lies less
    # than ``stand_margin`` inside the new foot's line (:func:`stop_step_inwards`), and Cassie
    # stands only on feet at most this far apart across the heading, else steps again: every
    # stand that fell in session 10 began on feet 0.36-0.59 m across, the one that held 0.20 m
    stand_max_width: float = 0.0
    # session 11: the stand's capture-point test on the polygon the centre of pressure can still
    # reach with every contact point at the stand's force floor (``stand_cop_floor``,
    # :func:`cop_floor_polygon`; False: the feet's whole polygon, as before).  With 40 N on each
    # of the four points of Cassie's 327 N the centre of pressure keeps 24 % of the stance's
    # width away from either foot's line: a stand begun with the capture point 0.12 m from the
    # right foot on feet 0.45 m across could not stop the CoM (scenario 2, traced, session 11)
    stand_cop_floor: bool = False
    # ... but not after a capture stop step (``stand_trust_capture``): it aimed the feet's middle
    # at the capture point, and a stance refused after one steps again from a capture point in
    # the middle of the feet, which then diverges from the new stance foot (the stop steps grew
    # 0.44 -> 0.76 m wide and Cassie fell, scenario 2, session 11)
    stand_trust_capture: bool = False
    # session 12 (stand12): ... and only a capture step that its step limits did not clip
    # (``stand_trust_within``): a capture step clipped at ``max_width`` (it asked 0.98-1.06 m)
    # does not put the feet's middle on the capture point, and the stands on such stances fell
    # (scenario 2 full at 26.06 s, scenario 3 short at 12.11 s, session 12)
    stand_trust_within: bool = False
    # session 12: the first ``stop_settle`` stop steps after psp's last foothold are ALIP's
    # walking steps towards psp's final CoM (at rest), the capture steps only after them: at the
    # end of the walk the CoM sways 0.5-0.8 m/s across the heading at each switch, so a capture
    # step at once asks a stance about 1 m wide (0: capture steps at once, as before)
    stop_settle: int = 0
    # session 12: while standing each foot's two contact points together carry at least
    # ``stand_fz_foot`` [N] (``Gains.fz_min_foot``; 0: off), and each point ``stand_fz_min``: with
    # the 40 N per point the centre of pressure keeps 24 % of the foot's length from either end as
    # well as of the stance's width from either foot, and a stand whose capture point ran 6 cm
    # behind the feet's middle (the feet span +-7.9 cm) fell backwards (scenario 3 short, 12.11 s)
    stand_fz_foot: float = 0.0
    # more of the stand's Gains, as (field, value) pairs (with ``stand_hold``; () : none)
    stand_set: tuple = ()
    # session 10, stairs (all off by default): every step's foothold moved along the heading, by
    # the least shift, to where the whole foot (``foot_half`` [m] each way of its centre) stands
    # on one tread, no higher ground lies within ``tread_back`` [m] behind the foot's centre (the
    # stance tarsus slopes back over the riser's nose: scenario 5 tripped on it with the foot
    # 3 cm ahead of the riser) or ``tread_front`` ahead of it (:func:`tread_foothold`; a step
    # onto psp's foothold stays within ``psp_bound`` of it); the swing's apex above the highest
    # ground along its whole path, the foot's length included (``terrain_apex``; else the
    # target's, the stance's and the midpoint's); the CoM height ``H`` above the lower of the two
    # feet's ground, the swing foot's moving with its travel (``height_blend``: a step down lowers
    # the CoM before the landing, so the leg reaches the lower tread; else above the stance's)
    tread_back: float = 0.0
    tread_front: float = 0.0
    tread_ahead: bool = False    # a foothold moved ahead onto a tread before behind (walking on)
    foot_half: float = 0.10
    terrain_apex: bool = False
    height_blend: bool = False
    # session 11, stairs (off by default): every step's sagittal foothold planned with the next
    # ``stair_plan`` - 1 own steps on the treads (:func:`stair_preview` over :func:`tread_windows`,
    # the margins ``tread_back``, ``tread_front``, ``foot_half``), each as near its own ALIP
    # foothold as the treads allow, replanned every ``stair_every`` [s] of the swing; a step onto
    # psp's foothold stays within ``psp_bound`` (reported per touch-down as ``stair_shift``)
    stair_plan: int = 0
    stair_every: float = 0.01
    # session 11: with ``height_blend``, the CoM height reaches the lower ground by this fraction
    # of the single support (minimum jerk from its start) instead of with the swing's travel (0):
    # the CoM still descending at the pivot switch changes the angular momentum about the new,
    # lower contact by m (dz v_h + d_h v_z) (the contact moves by d_h and dz while the CoM moves
    # down), which ALIP's continuity across the switch does not hold for (session 11: a step down
    # landing at v_z -0.28 m/s, the lateral momentum about the new foot 0.07 m/s off, the CoM
    # drifted away from it); its rate is then the reference's vertical velocity
    blend_by: float = 0.0
    # session 11: a step onto other ground (more than 1 cm up or down) is placed with the
    # momentum about the new contact, the CoM's vertical motion included (:func:`alip_foothold_drop`)
    alip_drop: bool = False
    # session 11: on stairs the CoM height ``H`` above the ground averaged over ``com_ramp[0]``
    # [m] along the heading, centred ``com_ramp[1]`` [m] ahead of the CoM, its slope times the
    # CoM's speed as the reference's vertical velocity (:func:`ground_ramp`; () : off, the
    # stance foot's ground or ``height_blend``)
    com_ramp: tuple = ()
    # session 9: a step onto psp's foothold is released (to ALIP's own foothold, reported as
    # ``released`` with ``release_reason`` "next") when the next step's own ALIP foothold,
    # predicted from the pinned landing (:func:`next_foothold`: through ``step_map`` when given,
    # else ALIP's flow), lies more than ``release_margin`` [m] outside the step limits
    release_next: bool = False
    release_margin: float = 0.0
    release_alip: bool = False   # predict with ALIP's flow even when ``step_map`` is given
    # session 11 (track11): with ``release_next``, a pinned step is released too when that
    # prediction lies more than ``release_back`` [m] *behind* the pinned foothold (sagittal): the
    # pinned landing would stop the CoM and turn it back.  The full scenario 2 fell so at 11.14 s
    # (psp's left foothold 4, pinned 0.21 m ahead of a CoM at 0.44 m/s, predicted next step 0.36 m
    # behind, within the limits; docs/sim-mujoco.md, Physics, session 11).  None: off
    release_back: float | None = None
    # session 9: the single supports of a step aimed at psp's foothold and of the step before it
    # are shortened by at most ``retime[0]`` and lengthened by at most ``retime[1]`` [s] each, so
    # that the pinned step lands nearer psp's touch-down time ((0, 0): every single support is
    # T_ss, as before; a 0.2 s single support tripped at once, session 9)
    retime: tuple = (0.0, 0.0)
    # session 10: with ``retime``, every own step (not only the pinned one and the one before)
    # takes an equal share of the time to psp's next foothold within ``phase_lock_steps`` own
    # steps, so the cadence stays in phase with psp's touch-downs by small changes per step
    phase_lock: bool = False
    phase_lock_steps: int = 4
    # session 10: psp's footholds are stepped on this long [s] after psp's touch-down times (the
    # own steps they go to, and the phase lock's aim): psp's pendulum lands each foot ~0.2 m
    # ahead of its CoM, which a 0.4 s ALIP step reaches only later; the CoM still follows psp's
    # in time (com_rms_error unchanged in its definition), the footholds are psp's (0: as before)
    psp_delay: float = 0.0
    # session 9: the swing sole's QP weight while walking (None: WALK_GAINS', 20)
    swing_w: float | None = None
    # session 10: the swing's horizontal reference replanned every control tick from its own
    # current state (position, velocity, acceleration) to the current target, a quintic over the
    # travel's remaining time but at least ``replan_floor`` [s] (:func:`replan_quintic`), so a
    # target that ALIP moves within the swing bends the reference without a jump (False: the
    # reference is the start-to-target blend of walker.swing_curve, whose position jumps by the
    # travelled fraction of every change of the target, as before)
    swing_replan: bool = False
    replan_floor: float = 0.08
    # session 10: the swing's feedback on the rigid model's sole (Gains.swing_rigid; False: the
    # measured sole, springs included, as before)
    swing_rigid: bool = False
    # session 12 (pace12): one own step per psp step (keyframe mode, for psp's plans at Cassie's
    # pace, sim.physics.scenarios.CASSIE_PACE): each own step of a foot is aimed at that foot's
    # next psp foothold in order (:meth:`PspFootholds.claim_next`, not the one nearest in time)
    # and starts its swing ``T_ss`` before psp's touch-down (plus ``psp_delay``): the double
    # support before it, and the settle before the first step, are held until then (never
    # shorter than ``T_ds``), both feet loaded, the CoM tracked horizontally to psp's (position
    # and velocity, weight ``hold_com_w`` per heading axis in the QP) while held.  Why: psp's
    # consecutive footholds belong to opposite feet, so claims by time alternate three own steps
    # and one on psp's 0.905 s steps (session 11); at Cassie's pace psp steps every 0.451 s in
    # steady walking, the walker's own period, but 0.5-1.14 s while it speeds up from rest
    one_to_one: bool = False
    hold_com_w: float = 20.0
    # ... and the QP's centre-of-pressure weight (``Gains.cop_w``) while held (None: the walk's,
    # which keeps each foot's centre of pressure mid-foot: a held CoM ahead of psp's could then
    # not be braked on the front foot's toe)
    hold_cop_w: float | None = None
    # ... and a step whose double support will be held more than ``hold_pin`` [s] lands on psp's
    # foothold itself (no ALIP correction: the held double support, not the pendulum, brings
    # the CoM to psp's; None: every step corrected by ALIP within ``psp_bound``)
    hold_pin: float | None = None
    # ... while held the CoM stays across the heading at the feet's middle and is launched over
    # the hold's last ``hold_launch`` [s] towards the new stance foot, as the pendulum about a
    # centre of pressure between the feet, so that the next touch-down lands with the capture
    # point half-way to psp's next foothold (:func:`hold_lateral`); the walk then begins with a
    # held double support too.  Why: psp's lateral CoM in its slow steps passes 1.5-5 cm inside
    # the stance foot's line, which a double support of line feet cannot hold (it takes all the
    # weight off the other foot) and from which the single support diverges (0: psp's lateral
    # CoM tracked while held)
    hold_launch: float = 0.0
    # session 13 (pace13; None: off): with ``one_to_one``, a hold after a touch-down lasts at most
    # ``hold_max`` [s], except before psp's restart on the landed foot (held and launched as at the
    # walk's start); the next own step then lands before psp's time (the holds after it wait
    # for psp's times again).  Why: psp's stop brings its CoM to rest over the stop foot for
    # 0.74 s before the other foot is set down beside it, and the walker held on line feet there
    # (0.26 s) could not keep its CoM inside them (docs/sim-mujoco.md, Physics, session 13)
    hold_max: float | None = None
    # session 13 (release13): the foot placement's wanted velocity also gets the integral of
    # psp's CoM error (goal less CoM, per heading axis: sagittal, lateral), times ``k_int``
    # [1/s^2], that contribution clipped to ``k_int_max`` [m/s] per axis; integrated over the walk
    # (single and double supports from psp's start, not the settle or the stand; not applied in
    # keyframe mode's stop steps after psp's last foothold).  Why: the
    # walker's steps end slower than ALIP aims them (each step's own ALIP foothold lies 0.06-0.12 m
    # behind the one the step before predicted for it, ``model_miss``), so with ``k_pos`` alone
    # the CoM settles 0.17 m behind psp's (the free walker on psp's plan at Cassie's pace, 6-25 s),
    # and psp's footholds then lie where the walker's own do only if it steps 0.4 s after psp
    # ((0, 0): off; docs/sim-mujoco.md, Physics, session 13)
    k_int: tuple = (0.0, 0.0)
    k_int_max: float = 0.2
    # session 13 (stop13; False: off): with ``one_to_one``, psp's stop is aimed at the capture
    # point of the CoM's own state (:func:`capture_stop_foothold`), not psp's: along the heading
    # psp's stop foot lands on it and the foot psp sets down beside the stop foot (its last
    # foothold, or the one before psp's restart on that foot) so that the feet's middle lies on it
    # (:func:`stop_capture_foothold`: the change from psp's foothold within ``psp_bound``, the
    # along-heading part first, reported as the step's correction; across the heading ALIP's
    # correction in what room is left).  Why: psp's CoM comes to rest exactly over its stop foot;
    # the walker's, a few cm behind and slower, stopped short of the feet and fell back or stepped
    # back (docs/sim-mujoco.md, Physics, session 13 (psp's stop at the CoM's own capture point))
    stop_capture: bool = False
    # ... and at psp's stop before its restart: "both" feet so aimed, only the "stop" foot (the
    # foot beside it, the restart's first, psp's as ALIP corrects it), only the foot "beside" it,
    # or "none"
    stop_capture_restart: str = "both"


@dataclass(frozen=True)
class OwnStep:
    """psp's foothold an own step is aimed at (keyframe mode): ``foot`` should land at about
    ``time`` [s] on ``position`` (x, y, z) with ``yaw``; ``psp`` is ``(foot, k)``, psp's k-th
    foothold of that foot."""

    foot: str
    time: float
    position: tuple
    yaw: float
    psp: tuple


class PspFootholds:
    """psp's footholds (k >= 1 of each foot) handed out to the own steps (keyframe mode).

    At the cadence walker's period each foot steps every ``2 (T_ss + T_ds)`` = 0.8 s, so each of
    psp's touch-downs (1.1-1.5 s apart per foot) has one own step of the same foot within half
    that of it: :meth:`claim` gives a step expected to land at ``t_td`` the foot's next psp
    foothold when ``t_td`` is at least ``window`` before its time at the latest; a foothold
    whose time has passed by more than ``window`` is skipped (it stays unmatched, reported)."""

    def __init__(self, plan: MotionPlan, window: float, delay: float = 0.0):
        self.window = window
        # Cadence.psp_delay: each foothold is aimed at this long [s] after psp's touch-down
        self.pending = {f: [OwnStep(f, float(fh.touchdown) + delay, tuple(float(x) for x in fh.position), float(fh.yaw),
                                    (f, k))
                            for k, fh in enumerate(plan.foot_sequence(f)) if k >= 1] for f in FEET}

    def peek(self, foot: str, t_td: float) -> OwnStep | None:
        """The psp foothold a step of ``foot`` landing at ``t_td`` [s] would be aimed at, or None."""
        for st in self.pending[foot]:
            if t_td > st.time + self.window:
                continue  # missed
            return st if t_td >= st.time - self.window else None
        return None

    def claim(self, foot: str, t_td: float) -> OwnStep | None:
        """:meth:`peek`, and the foothold (with any missed before it) is no longer pending."""
        st = self.peek(foot, t_td)
        q = self.pending[foot]
        while q and t_td > q[0].time + self.window:
            q.pop(0)
        if st is not None:
            q.pop(0)
        return st

    def next(self, foot: str) -> OwnStep | None:
        """``foot``'s next pending psp foothold, or None (``Cadence.one_to_one``)."""
        return self.pending[foot][0] if self.pending[foot] else None

    def earliest(self) -> OwnStep | None:
        """The pending psp foothold with the earliest time, of either foot, or None: the next one
        psp steps on (``Cadence.one_to_one``; after a stop psp may restart on the foot it set down
        last)."""
        heads = [q[0] for q in self.pending.values() if q]
        return min(heads, key=lambda st: st.time) if heads else None

    def beside(self, st: OwnStep) -> bool:
        """Whether pending ``st`` (the head of its foot's queue) is the foot psp sets down beside
        its stop foot (``Cadence.stop_capture``): psp's next foothold after it is none, or the
        same foot's again (psp's restart on it)."""
        q = self.pending[st.foot]
        own = q[1] if len(q) > 1 and q[0] is st else None
        other = self.pending["right" if st.foot == "left" else "left"]
        return not other or (own is not None and own.time < other[0].time)

    def claim_next(self, foot: str) -> OwnStep | None:
        """:meth:`next`, and it is no longer pending: the own steps of a foot take that foot's
        psp footholds in order, one each, whatever their times (``Cadence.one_to_one``)."""
        return self.pending[foot].pop(0) if self.pending[foot] else None

    def done(self) -> bool:
        """No psp foothold is left to step on."""
        return not any(self.pending.values())


#: The QP's gains for this gait: CoM height only, a firmer swing, the swing travelling over
#: most of its time, the centre of pressure kept mid-foot (ALIP's pivot: without it the stance
#: toe added 0.2-0.45 m/s of forward momentum per step that the foot placement did not predict,
#: and Cassie did not stop where psp stops); while settling, the CoM tracked in all three axes.
WALK_GAINS = Gains(com_w=(0.0, 0.0, 100.0), com_w_single=(0.0, 0.0, 100.0), swing_w=20.0,
                   swing_travel=(0.05, 0.9), cop_w=1e-3)
SETTLE_GAINS = dataclasses.replace(WALK_GAINS, com_w=(60.0, 60.0, 60.0))


def stand_gains(cad: Cadence) -> Gains:
    """The QP's gains while standing after the plan: :data:`SETTLE_GAINS`, and with
    ``cad.stand_hold`` a floor of ``cad.stand_fz_min`` [N] on every loaded contact point (so
    neither foot is unloaded: the centre of pressure stays inside the support polygon shrunk
    by that share of the weight, and no foot's spring flings it off the ground), with
    ``cad.stand_fz_foot`` a floor on each foot's two points together (``Gains.fz_min_foot``), and a
    foot off the ground pressed down at ``cad.stand_press`` [m/s^2]."""
    if not cad.stand_hold:
        return SETTLE_GAINS
    return dataclasses.replace(SETTLE_GAINS, fz_min=cad.stand_fz_min, press_acc=cad.stand_press,
                               fz_min_foot=cad.stand_fz_foot, **dict(cad.stand_set))


def walk_gains(cad: Cadence) -> Gains:
    """The QP's gains while walking: :data:`WALK_GAINS`, with ``cad.swing_w`` as the swing sole's
    weight when it is set (session 9: 50 instead of 20 kept scenario 2's swing tarsus off the
    ground, docs/sim-mujoco.md, Physics, session 9) and ``Gains.swing_rigid`` when
    ``cad.swing_rigid`` (session 10)."""
    g = WALK_GAINS if cad.swing_w is None else dataclasses.replace(WALK_GAINS, swing_w=cad.swing_w)
    return dataclasses.replace(g, swing_rigid=True) if cad.swing_rigid else g


def probe_step_map():
    """The walker's own step-to-step map, identified over session 7's four probe runs and refitted
    to the last digit in session 9 (``sim/physics/data/stepmap_probe.json``, written by ``python -m
    bench.stepmap_fit fit``; docs/sim-mujoco.md, Physics, sessions 7 and 9): a
    :class:`sim.physics.stepmap.StepMap`."""
    import json
    from pathlib import Path

    from sim.physics.stepmap import from_json

    return from_json(json.loads((Path(__file__).parent / "data" / "stepmap_probe.json").read_text()))


def keyframe_cadence(**changes) -> Cadence:
    """Keyframe mode's one setting (gait "keyframe"; session 10), ``changes`` applied on top: psp's
    footholds through the spread preview over two own steps planned with :func:`probe_step_map`,
    steps up to 0.7 m wide, up to four free stop steps and a stand starting at the CoM's velocity
    after psp's last foothold (session 8), a pinned step released when its next own foothold is
    predicted by ALIP's flow more than 0.1 m out of the step limits (session 9), a 0.35 s single
    support and psp's footholds aimed at 0.2 s after psp's touch-downs (``psp_delay``).  Measured
    (docs/sim-mujoco.md, Physics, session 10): scenarios 2 and 4 short walk without a fall (neither
    completed: one and three footholds released), and so they do with ``psp_delay`` 0 and 0.1;
    0.3 falls in scenario 4.  Along ``T_ss`` it is one point: 0.3 trips in scenario 2, and 0.33,
    0.34, 0.36, 0.37 s fall in one or both (mostly standing after the plan).  Session 11: and a
    pinned step released when its next own step is predicted more than 0.28 m behind it
    (``release_back``): scenarios 2 and 4 short give the same runs as without it, and the full
    scenario 2 walks its whole plan (it fell at 11.14 s, walking) and falls standing 1.8 s after
    the last step; the same with 0.0-0.3, while 0.4 falls walking in the full scenario 2 and 0.2
    releases one more foothold in scenario 4 short (docs/sim-mujoco.md, Physics, session 11).
    Session 12: and :data:`STAND12`, the stop and the stand after psp's last foothold: the full
    scenario 2 fell standing at 25.36 s (the leaving foot of the last double support unloaded and
    flung off the ground by its spring, the stand then on one foot); with it scenarios 2, 3 and 4
    short and the full scenarios 2 and 4 walk and stand to the run's end without a fall.  And a
    step's reach 0.6 m ahead of the stance foot (``max_ahead``; 0.5 before): the full scenario 3
    fell walking at 13.64 s after a braking step in the right turns (psp's right foothold 6, ALIP
    asking 0.61 m ahead at 1.15 m/s) was clipped at 0.5 m and released, and the CoM's excess speed
    turned into a drift out of the turn; with 0.6 it walks the whole plan and stands, and
    scenarios 2 and 4 (short and full) give the same runs or one more release (docs/sim-mujoco.md,
    Physics, session 12)."""
    kw = dict(keyframes=True, spread=True, horizon=2, spread_dev=0.04, step_map=probe_step_map(), max_width=0.7,
              stop_steps=4, stand_match=True, release_next=True, release_margin=0.1, release_alip=True, T_ss=0.35,
              psp_delay=0.2, release_back=0.28, max_ahead=0.6)
    kw.update(STAND12)
    kw.update(changes)
    return Cadence(**kw)


#: The stop and the stand of session 12 (stand12; docs/sim-mujoco.md, Physics, session 12), in
#: :func:`keyframe_cadence`: session 11's (:data:`STAND11`'s) stand without its swing weight, the
#: first two stop steps ALIP's walking steps towards psp's final CoM (``stop_settle``), a capture
#: stance trusted only when its step was not clipped (``stand_trust_within``), and while standing
#: each foot's two points together at least 70 N, each point at least 5 N (``stand_fz_foot``,
#: ``stand_fz_min``), so the centre of pressure reaches the feet's ends (+-7.4 cm of the +-7.9 cm
#: along the feet, against +-4.0 cm with 40 N per point).  Measured along ``stand_fz_foot``: 50-80 N
#: stand in the full scenario 2, 90 and 100 fall there; 60-100 stand in the full scenario 3.
STAND12 = dict(stop_steps=8, stand_hold=True, stand_capture=True, stand_square=0.25, stand_cop_floor=True,
               stand_trust_capture=True, stand_trust_within=True, stop_settle=2, stand_fz_min=5.0, stand_fz_foot=70.0)

#: keyframe_cadence()'s walking fields that sessions 11 and 12 changed, at session 10's values (its
#: walk is ``keyframe_cadence(**SESSION10_KEYFRAME)``; its stop and stand are SESSION11_KEYFRAME's)
SESSION10_KEYFRAME = dict(release_back=None, max_ahead=0.5)

#: keyframe_cadence()'s fields that session 12 changed, at session 11's values: the reach 0.5 m
#: and session 8's stop and stand (up to four ALIP stop steps until the CoM is slower than
#: 0.3 m/s, the leaving foot unloaded as in walking); session 11's setting is
#: ``keyframe_cadence(**SESSION11_KEYFRAME)``
SESSION11_KEYFRAME = dict(max_ahead=0.5, stop_steps=4, stand_hold=False, stand_capture=False, stand_square=0.0,
                          stand_cop_floor=False, stand_trust_capture=False, stand_trust_within=False, stop_settle=0,
                          stand_fz_min=40.0, stand_fz_foot=0.0)

#: The stop and the stand of session 11 (standw11; docs/sim-mujoco.md, Physics, session 11 (the stop
#: and the stand)): session 10's stand (both feet kept loaded, up to eight capture-point stop steps)
#: with the stand begun only with the capture point inside the polygon the centre of pressure can
#: reach with the stand's force floor (``stand_cop_floor``) unless a capture stop step made the
#: stance (``stand_trust_capture``), on feet at most 0.25 m apart along the heading, and the swing
#: sole's weight 35.  Measured on session 10's setting (``keyframe_cadence(**SESSION10_KEYFRAME,
#: **STAND11)``): scenarios 2, 3 and 4 short walk and stand after the plan without a fall (3, 5 and
#: 4 footholds released), and so with ``stand_square`` 0.2 and 0.3; ``swing_w`` 30 and 40 and
#: ``stand_margin`` 0.05 fall in one of the three each; at ``stand_square`` 0.15 without
#: ``stand_cop_floor`` scenarios 3 and 4 fall standing, without ``stand_trust_capture`` scenario 2.
STAND11 = dict(stop_steps=8, swing_w=35.0, stand_hold=True, stand_capture=True, stand_square=0.25,
               stand_cop_floor=True, stand_trust_capture=True,
               # session 12's stand fields at their values before it (STAND12 is in the default now)
               stand_trust_within=False, stop_settle=0, stand_fz_min=40.0, stand_fz_foot=0.0)


def _quintic01(s: float) -> tuple[float, float]:
    """Minimum-jerk blend of ``s`` clipped to [0, 1] and its derivative."""
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s)), 30.0 * s * s * (1.0 - s) ** 2


def _hermite01(s: float) -> tuple:
    """Cubic Hermite basis at ``s`` clipped to [0, 1]: (h00, h10, h01) and their derivatives in
    ``s`` (start value, start slope, end value; end slope 0)."""
    s = min(max(s, 0.0), 1.0)
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2),
            (6 * s2 - 6 * s, 3 * s2 - 4 * s + 1, -6 * s2 + 6 * s))


def _clip_name(raw: tuple, cad: Cadence, margin: float = 0.0) -> str:
    """Which of ``cad``'s step limits the heading-frame foothold ``raw`` = (ahead, outwards) [m]
    of the stance foot exceeds by more than ``margin`` [m]: "", or "+"-joined of "ahead",
    "behind", "wide", "narrow"."""
    names = [n for n, hit in (("ahead", raw[0] > cad.max_ahead + margin),
                              ("behind", raw[0] < -cad.max_behind - margin),
                              ("wide", raw[1] > cad.max_width + margin),
                              ("narrow", raw[1] < cad.min_width - margin)) if hit]
    return "+".join(names)


def release_limit(pred, cad: Cadence) -> str:
    """Why a pinned step is released (``Cadence.release_next``), from ``pred`` = (ahead, outwards)
    [m], the next step's own ALIP foothold predicted from the pinned landing (:func:`next_foothold`,
    heading frame of the pinned foothold): the step limits it exceeds by more than
    ``release_margin`` (:func:`_clip_name`), else "back" when ``release_back`` is set and it lies
    more than that far behind the pinned foothold (the CoM would turn back), else "" (kept)."""
    lim = _clip_name(pred, cad, cad.release_margin)
    if not lim and cad.release_back is not None and pred[0] < -cad.release_back:
        lim = "back"
    return lim


def keyframe_foothold(alip_xy, nominal_xy, contact_xy, outward, bound: float, min_width: float):
    """Where a keyframe step lands (keyframe mode): the point nearest ALIP's foothold ``alip_xy``
    (after the reach and width limits) that is within ``bound`` [m] of psp's foothold
    ``nominal_xy`` and at least ``min_width`` [m] outwards of the stance contact ``contact_xy``
    (``outward``: the unit vector from the stance foot towards the swing foot's side).

    Both limits hold together, so the correction applied is the one reported and never exceeds
    the bound the safety checks know (``foothold_correction_bound``).  Returns ``(xy, True)``,
    or ``(None, False)`` when no such point exists (psp's foothold lies more than ``bound``
    inside the no-crossing line): then the step cannot be psp's and the caller releases it.

    The nearest point of the disc |p - n| <= b and the half-plane l(p) >= w, l(p) =
    (p - c) . e: the projection of q onto the disc if it is in the half-plane; otherwise the
    projection of q onto the chord l = w of the disc (the chord's centre n + (w - l(n)) e,
    half-length sqrt(b^2 - (w - l(n))^2)), which is empty when w - l(n) > b."""
    q = np.asarray(alip_xy, dtype=float)
    n = np.asarray(nominal_xy, dtype=float)
    c = np.asarray(contact_xy, dtype=float)
    e = np.asarray(outward, dtype=float)
    gap = min_width - float((n - c) @ e)  # how far psp's foothold lies inside the no-crossing line
    if gap > bound:
        return None, False
    corr = q - n
    n_c = float(np.hypot(*corr))
    p = n + (corr * (bound / n_c) if n_c > bound else corr)
    if float((p - c) @ e) >= min_width:
        return p, True
    mid = n + gap * e
    half = math.sqrt(max(bound * bound - gap * gap, 0.0))
    tang = np.array([-e[1], e[0]])
    along = float(np.clip((q - mid) @ tang, -half, half))
    return mid + along * tang, True


def _tread_samples(back: float, front: float, half: float) -> np.ndarray:
    """The offsets [m] along the heading at which :func:`_on_tread` samples the ground: every
    1 cm over the foot and its margins, and their exact ends."""
    return np.union1d(np.arange(-max(back, half), max(front, half) + 1e-9, 0.01), [-back, -half, half, front])


def _on_tread(p, fw, terrain, back: float, front: float, half: float, us) -> bool:
    """Whether a foot centred at ``p`` (heading ``fw``) stands on one tread: the ground at the
    samples ``us`` (:func:`_tread_samples`) is ``p``'s own height over the whole foot (``half``
    each way) and not higher within ``back`` behind or ``front`` ahead (:func:`tread_foothold`)."""
    h = terrain.height_at(p[0], p[1])
    for u in us:
        q = p + u * fw
        hq = terrain.height_at(q[0], q[1])
        if hq > h + 1e-6 and (-back <= u <= front or abs(u) <= half):
            return False
        if abs(u) <= half and hq < h - 1e-6:
            return False
    return True


def _clip_windows(windows, lo: float, hi: float) -> list:
    """``windows`` (a list of ``(a, b)``) intersected with ``[lo, hi]``, the empty ones dropped."""
    return [(max(a, lo), min(b, hi)) for a, b in windows if max(a, lo) <= min(b, hi)]


def tread_windows(origin, fw, terrain, back: float, front: float, half: float, lo: float, hi: float,
                  step: float = 0.005) -> list:
    """The stretches of the line ``origin + s fw`` (``lo <= s <= hi`` [m], sampled every ``step``)
    where a foot stands on one tread with the margins of :func:`tread_foothold`
    (``Cadence.stair_plan``): a list of ``(s_lo, s_hi)``, in order along ``fw``.  On flat ground
    one stretch, ``(lo, hi)``."""
    origin = np.asarray(origin, float)[:2]
    fw = np.asarray(fw, float)
    us = _tread_samples(back, front, half)
    out, start, prev = [], None, None
    for s in np.arange(lo, hi + 1e-9, step):
        if _on_tread(origin + s * fw, fw, terrain, back, front, half, us):
            if start is None:
                start = s
            prev = s
        elif start is not None:
            out.append((float(start), float(prev)))
            start = None
    if start is not None:
        out.append((float(start), float(prev)))
    return out


def stair_preview(x_rel: float, L: float, t_switch: float, T_step: float, T_aim: float, L_des, windows,
                  omega: float, mass: float, height: float, reach=(0.4, 0.5), first: float | None = None):
    """The next ``n = len(L_des)`` sagittal footholds on the treads (``Cadence.stair_plan``), one
    heading axis, offsets from the current stance contact.

    Reads: ``x_rel`` the CoM and ``L`` the angular momentum about the stance contact now;
    ``t_switch`` [s] to the pivot switch onto step 1; ``T_step`` [s] from one switch to the next;
    ``T_aim`` the duration each step's own ALIP foothold aims over (the walker's ``T_ss + T_ds -
    shift``); ``L_des`` (n,) the momentum each step's own foothold aims at; ``windows`` (n lists of
    ``(lo, hi)``) where step i may land (:func:`tread_windows`, a pinned step's bound intersected);
    ``reach`` (behind, ahead) bounds on each step from the one before; ``first`` (or None) the
    foothold step 1 would take without the treads (a pinned or previewed step's, which is not its
    own ALIP foothold): step 1's change is then measured from it.

    ALIP's step-to-step map (:func:`sim.physics.alip.alip_step_map`; ``L`` continuous across the
    switch, level ground) makes each step's own foothold ``nat_i = c_i - (L_des_i - C L_i) / (k S)``
    (the rule :func:`sim.physics.alip.alip_foothold` applies at the switch, ``C, S`` over
    ``T_aim``) affine in the footholds before it, so for one choice of window per step the plan
    ``min sum_i (p_i - nat_i)^2`` over ``lo_i <= p_i <= hi_i`` and the reach is a QP in n variables
    (daqp); every choice is solved and the least cost wins.  A step forced off its own foothold
    by a tread (a foot short of the riser's nose) then moves the later ones to where the pendulum
    goes, instead of each step seeing only its own tread (session 10: the CoM ran ahead of a step
    pulled 0.1 m back and the steps after it ran away).  Returns ``(p (n,), cost)``, or ``None``
    when no choice is feasible."""
    import itertools

    import daqp

    from sim.physics.alip import alip_flow, alip_step_map

    n = len(L_des)
    k = mass * height * omega
    A, B = alip_step_map(T_step, omega, mass, height)
    Ca, Sa = math.cosh(omega * T_aim), math.sinh(omega * max(T_aim, 1e-3))
    c0, l0 = (float(v) for v in alip_flow(x_rel, L, max(t_switch, 0.0), omega, mass, height))
    gc, gl = np.zeros(n), np.zeros(n)  # the state at the switch onto step i, affine in p
    R, q = np.zeros((n, n)), np.zeros(n)  # d = R p - q
    for i in range(n):
        nat_g = gc + (Ca / (k * Sa)) * gl
        nat_0 = c0 - (float(L_des[i]) - Ca * l0) / (k * Sa)
        R[i] = -nat_g
        R[i, i] += 1.0
        q[i] = nat_0
        if i == 0 and first is not None:
            R[i] = 0.0
            R[i, i] = 1.0
            q[i] = float(first)
        e = np.zeros(n)
        e[i] = 1.0
        c0, l0, gc, gl = (A[0, 0] * c0 + A[0, 1] * l0, A[1, 0] * c0 + A[1, 1] * l0,
                          A[0, 0] * gc + A[0, 1] * gl + B[0] * e, A[1, 0] * gc + A[1, 1] * gl + B[1] * e)
    H = R.T @ R + 1e-9 * np.eye(n)
    f = -R.T @ q
    D = np.eye(n) - np.eye(n, k=-1)  # u_i = p_i - p_(i-1), p_0 = 0
    best = None
    for choice in itertools.product(*windows):
        lo = np.array([w[0] for w in choice])
        hi = np.array([w[1] for w in choice])
        if lo[0] > reach[1] or hi[0] < -reach[0] or np.any(lo[1:] - hi[:-1] > reach[1]) \
                or np.any(hi[1:] - lo[:-1] < -reach[0]):
            continue  # out of reach whatever the plan
        Ak = np.vstack([np.eye(n), D])
        bu = np.concatenate([hi, np.full(n, reach[1])])
        bl = np.concatenate([lo, np.full(n, -reach[0])])
        z, _, flag, _ = daqp.solve(H, f, Ak, bu, bl, np.zeros(2 * n, dtype=np.int32))
        if flag < 1:
            continue
        z = np.asarray(z, float)
        d = R @ z - q
        cost = float(d @ d)
        if best is None or cost < best[1]:
            best = (z, cost)
    return best


def tread_foothold(xy, fw, terrain, back: float, front: float, half: float, reach: float = 0.25,
                   step: float = 0.005, within=None, ahead_first: bool = False):
    """A foothold moved along the heading onto one tread (``Cadence.tread_back``): the point
    ``xy + k step fw`` with the least ``|k|`` (ahead first on a tie), at most ``reach`` [m]
    away, where ``terrain.height_at`` is the foothold's own height over the whole foot
    (``half`` [m] each way along ``fw``) and not higher anywhere within ``back`` [m] behind
    or ``front`` ahead of it; ``within`` (centre (2,), radius) keeps the point in a disc too
    (a step onto psp's foothold, its bound); ``ahead_first``: any such point ahead (the least
    shift) before any behind.  Returns (xy, shift along fw [m]), or (``xy``, 0.0)
    unchanged when no such point is found (reported by the caller as an unmoved step)."""
    xy = np.asarray(xy, float)
    fw = np.asarray(fw, float)
    us = _tread_samples(back, front, half)

    def ok(p):
        return _on_tread(p, fw, terrain, back, front, half, us) and (
            within is None or float(np.hypot(*(p - within[0]))) <= within[1] + 1e-9)
    n = int(round(reach / step))
    if ahead_first:
        order = [(1, k) for k in range(n + 1)] + [(-1, k) for k in range(1, n + 1)]
    else:
        order = [(1, 0)] + [(sgn, k) for k in range(1, n + 1) for sgn in (1, -1)]
    for sgn, k in order:
        p = xy + sgn * k * step * fw
        if ok(p):
            return p, sgn * k * step
    return xy, 0.0


def path_apex(a, b, terrain, half: float, spacing: float = 0.01) -> float:
    """The highest ground [m] under a swing from ``a`` to ``b`` (horizontal), the foot's length
    (``half`` [m] beyond each end along the path) included (``Cadence.terrain_apex``)."""
    a, b = np.asarray(a, float)[:2], np.asarray(b, float)[:2]
    d = b - a
    n = float(np.hypot(*d))
    e = d / n if n > 1e-9 else np.zeros(2)
    ts = np.arange(-half, n + half + 1e-9, spacing)
    return max(terrain.height_at(*(a + t * e)) for t in ts)


def support_margin(point, contacts) -> float:
    """How far [m] the horizontal ``point`` lies inside the convex hull of the horizontal
    ``contacts`` (k, 2+) (the support polygon of the feet's contact points): the least distance
    to the hull's edge lines, negative outside.  A hull of fewer than three distinct points has
    no inside: then minus the distance to the nearest point of it (a segment or a point)."""
    pts = np.asarray(contacts, float)[:, :2]
    q = np.asarray(point, float)[:2]
    # the hull (Andrew's monotone chain), counter-clockwise
    order = sorted({(round(float(x), 12), round(float(y), 12)) for x, y in pts})

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    lower, upper = [], []
    for pt in order:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], pt) <= 1e-15:
            lower.pop()
        lower.append(pt)
    for pt in reversed(order):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], pt) <= 1e-15:
            upper.pop()
        upper.append(pt)
    hull = np.array(lower[:-1] + upper[:-1] if len(order) > 1 else order)
    if len(hull) < 3:
        if len(hull) == 1:
            return -float(np.hypot(*(q - hull[0])))
        a, b = hull[0], hull[1]
        s = float(np.clip((q - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0))
        return -float(np.hypot(*(q - a - s * (b - a))))
    margin = math.inf
    for a, b in zip(hull, np.roll(hull, -1, axis=0)):
        e = b - a
        margin = min(margin, float(e[0] * (q[1] - a[1]) - e[1] * (q[0] - a[0])) / float(np.hypot(*e)))
    if margin < 0.0:  # outside: the distance to the polygon, not to the nearest edge's line
        dist = math.inf
        for a, b in zip(hull, np.roll(hull, -1, axis=0)):
            e = b - a
            s = float(np.clip((q - a) @ e / (e @ e), 0.0, 1.0))
            dist = min(dist, float(np.hypot(*(q - a - s * e))))
        margin = -dist
    return margin


def ground_ramp(xy, fw, terrain, window: float, ahead: float, n: int = 21):
    """The ground [m] averaged along the heading ``fw`` over ``window`` [m] centred ``ahead`` [m]
    of ``xy`` (``Cadence.com_ramp``: the CoM's height reference on stairs), and its slope along
    ``fw``.  A box average of a staircase is a ramp: over treads of depth ``window`` it falls
    linearly by one riser per tread, so a CoM walking at v along it descends at ``slope v``, with
    no acceleration but at the ramp's corners, where a CoM kept ``H`` above the stance foot's
    ground drops a riser within one step (a minimum-jerk drop of 0.1 m in 0.21 s asks 13 m/s^2
    downwards, more than gravity: session 11, the stance foot left the ground).  The slope is the
    box average's exact derivative, (ground at the window's front - at its back) / ``window``;
    the average is the trapezoid rule over ``n`` samples."""
    xy = np.asarray(xy, float)[:2]
    fw = np.asarray(fw, float)
    us = ahead + np.linspace(-window / 2, window / 2, n)
    hs = np.array([terrain.height_at(*(xy + u * fw)) for u in us])
    wt = np.full(n, 1.0 / (n - 1))
    wt[[0, -1]] *= 0.5
    return float(hs @ wt), float(hs[-1] - hs[0]) / window


def alip_foothold_drop(x_rel, L, t_left: float, t_next: float, L_des, omega: float, mass: float, height: float,
                       dz: float, vz: float):
    """:func:`sim.physics.alip.alip_foothold` onto other ground (``Cadence.alip_drop``): the next
    contact's offset [m] from the current stance contact (per horizontal axis) when the new
    contact lies ``dz`` [m] below the current one (negative: above) and the CoM moves vertically
    at ``vz`` [m/s] at the pivot switch.

    The angular momentum about a point moves with the point: for the contact moved by ``p``
    horizontally and ``dz`` down, ``L_new = L + m (dz v + p vz)`` (per axis, ``L = m (z v - x
    vz)`` about a contact, the module convention of :mod:`sim.physics.alip`), with ``v`` the
    CoM's horizontal velocity at the switch, ``(L_td / m + x_td vz) / H`` by the same formula
    about the old contact; ALIP's rule assumes ``L`` continuous (level ground, ``vz`` 0).  The
    step of ``t_next`` on the new contact then ends with ``L_end = k S (x_td - p) + C L_new``;
    ``L_end = L_des`` is linear in ``p``:

        p = (k S x_td + C (L_td + m dz v) - L_des) / (k S - C m vz),

    ``k = m H omega``, ``C, S = cosh, sinh(omega t_next)``: ALIP's foothold when ``dz = vz =
    0``.  On a step down the CoM still descending (``vz < 0``) carries it away from the new foot,
    so the foot goes nearer the CoM."""
    x_td, L_td = alip_flow(np.asarray(x_rel, float), np.asarray(L, float), max(t_left, 0.0), omega, mass, height)
    k = mass * height * omega
    C, S = math.cosh(omega * t_next), math.sinh(omega * max(t_next, 1e-3))
    v_td = (L_td / mass + x_td * vz) / height
    return (k * S * x_td + C * (L_td + mass * dz * v_td) - np.asarray(L_des, float)) / (k * S - C * mass * vz)


def capture_stop_foothold(x_rel, L, t_switch: float, omega: float, mass: float, height: float):
    """The stop step (``Cadence.stand_capture``): the next foothold's offset [m] from the stance
    contact (per horizontal axis) that puts the feet's middle on the capture point predicted at
    the pivot switch.  ``x_rel``, ``L``: the CoM's offset from the stance contact and the angular
    momentum about it now; ``t_switch`` [s] to the switch.  ALIP's flow
    (:func:`sim.physics.alip.alip_flow`) gives the state there, the capture point (instantaneous,
    Pratt et al. 2006; ALIP's ``x + L / (m H omega)``) follows, and the foothold is twice it: with
    the centre of pressure then between the feet, at the capture point, the CoM comes to rest
    over it."""
    x_s, L_s = alip_flow(np.asarray(x_rel, float), np.asarray(L, float), max(t_switch, 0.0), omega, mass, height)
    return 2.0 * (x_s + L_s / (mass * height * omega))


def stop_capture_foothold(xy, nominal_xy, capture_xy, fw, bound: float, contact_xy=None, outward=None,
                          min_width: float | None = None):
    """psp's stop aimed at the CoM's own capture point (``Cadence.stop_capture``): the foothold
    (x, y) [m] whose change from psp's foothold ``nominal_xy`` is, along the heading ``fw`` (unit,
    (2,)), that of ``capture_xy`` (the wanted foothold: the capture point for psp's stop foot,
    :func:`capture_stop_foothold` for the foot beside it, plus the stance contact) clipped to
    ``bound`` [m] (``Cadence.psp_bound``), and across it that of ``xy`` (psp's foothold as ALIP
    corrected it) clipped to the room the bound leaves: the change's length is at most
    ``bound``.

    With ``contact_xy``, ``outward`` and ``min_width`` (the stance contact, the unit vector towards
    the swing side, ``Cadence.min_width``) the no-crossing line holds too: a foothold less than
    ``min_width`` outwards of the contact (clipping the change across the heading can bring it
    inside) is moved, as :func:`keyframe_foothold` moves one, to the nearest point within the
    bound and on the line's outer side; elsewhere it is returned as computed."""
    xy, nom, fw = (np.asarray(a, float) for a in (xy, nominal_xy, fw))
    nl = np.array([-fw[1], fw[0]])
    sag = float(np.clip((np.asarray(capture_xy, float) - nom) @ fw, -bound, bound))
    room = math.sqrt(max(bound * bound - sag * sag, 0.0))
    out = nom + sag * fw + float(np.clip((xy - nom) @ nl, -room, room)) * nl
    if min_width is not None and float((out - np.asarray(contact_xy, float)) @ np.asarray(outward, float)) < min_width:
        moved, ok = keyframe_foothold(out, nom, contact_xy, outward, bound, min_width)
        if ok:
            out = moved
    return out


def cop_floor_polygon(points, fz_min: float, weight: float):
    """The corners of the region the centre of pressure can reach when each of the contact
    ``points`` (k, 2+) carries at least ``fz_min`` [N] of the total normal force ``weight`` [N]
    (``Cadence.stand_cop_floor``): with the forces ``fz_min + (weight - k fz_min) l_i``, l_i >= 0
    summing to 1, the centre of pressure is ``c + s (q - c)``, ``c`` the points' mean, ``q`` any
    point of their hull and ``s = 1 - k fz_min / weight``; so the hull shrunk about ``c`` by
    ``s`` (all at ``c`` when the floor takes the whole weight).  Returns (k, 2)."""
    pts = np.asarray(points, float)[:, :2]
    c = pts.mean(axis=0)
    s = max(1.0 - len(pts) * fz_min / weight, 0.0)
    return c + s * (pts - c)


def cop_reach_polygon(left, right, fz_point: float, fz_foot: float, weight: float):
    """The corners of the region the centre of pressure can reach when each of the four contact
    points (``left``, ``right``: each foot's two, (2, 2+)) carries at least ``fz_point`` [N] and
    each foot's two together at least ``fz_foot`` [N] of the total normal force ``weight`` [N]
    (``Cadence.stand_fz_foot``; with ``fz_foot <= 2 fz_point`` it is :func:`cop_floor_polygon`).

    The forces ``f`` (4,) with ``f_i >= fz_point``, ``f_1 + f_2 >= fz_foot``, ``f_3 + f_4 >= fz_foot``
    and ``sum f = weight`` form a polytope; the centre of pressure ``sum f_i p_i / weight`` is
    linear in ``f``, so the region is the hull of its vertices' images.  Each vertex has three of
    the six inequalities active (with the sum, four equations in four unknowns): all twenty
    choices are solved and the feasible ones kept.  Returns (k, 2); the points' mean when the
    floors exceed the weight (no such forces)."""
    pts = np.vstack([np.asarray(left, float)[:, :2], np.asarray(right, float)[:, :2]])
    rows = [np.eye(4)[i] for i in range(4)] + [np.array([1.0, 1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0, 1.0])]
    rhs = [fz_point] * 4 + [fz_foot] * 2
    out = []
    for combo in itertools.combinations(range(6), 3):
        A = np.vstack([rows[i] for i in combo] + [np.ones(4)])
        if abs(np.linalg.det(A)) < 1e-12:
            continue
        f = np.linalg.solve(A, np.array([rhs[i] for i in combo] + [weight]))
        if all(float(r @ f) >= b - 1e-9 for r, b in zip(rows, rhs)):
            out.append(f @ pts / weight)
    return np.array(out) if out else pts.mean(axis=0, keepdims=True)


def stop_step_inwards(p_rel, xi_rel, outward, max_width: float, margin: float):
    """A stop step brought inwards (``Cadence.stand_max_width``): the foothold offset ``p_rel``
    (2,) [m] from the stance contact with its component along ``outward`` (the unit vector from
    the stance foot towards the swing foot's side) at most ``max_width``, but at least the
    capture point's ``xi_rel`` (2,) (predicted to the pivot switch, from the stance contact) plus
    ``margin``: with line feet the support polygon spans the feet's lines across the heading, so
    a step narrower than that would leave the capture point outside the new stance and the CoM
    could not be stopped over it (Pratt et al. 2006).  A step already at most that wide, and its
    component along the heading, are unchanged.  Returns the offset (2,)."""
    p = np.asarray(p_rel, float)
    e = np.asarray(outward, float)
    out = float(p @ e)
    cap = max(max_width, float(np.asarray(xi_rel, float) @ e) + margin)
    return p + (min(out, cap) - out) * e


def next_foothold(x_sw, L_sw, u, L_des_next, t_step: float, t_aim: float, fw, nl, side: float,
                  omega: float, mass: float, height: float, step_map=None, swing_foot: str = "left"):
    """The next step's own ALIP foothold, predicted when this step lands at ``u`` (heading frame:
    ``(ahead, outwards)`` of this step's foothold, outwards towards the next swing foot's side).

    Reads: ``x_sw``, ``L_sw`` (2,) the CoM offset from the stance contact and the momentum about it
    at the pivot switch onto this step (:func:`sim.physics.alip.alip_flow`); ``u`` (2,) this
    step's foothold less the stance contact; ``L_des_next`` (2,) the momentum the next step aims
    at; ``t_step`` [s] from this switch to the next; ``t_aim`` the duration the next foothold
    aims over (the walker's ``T_ss + T_ds - shift``); ``fw``, ``nl`` the heading's unit vectors
    (forward, left); ``side`` +1 when this step swings the left foot.  The state at the next
    switch is ALIP's flow over ``t_step`` about the new contact (``step_map`` None), or the
    identified map's (:class:`sim.physics.stepmap.StepMap`, per heading axis, for a step of
    ``swing_foot``); the foothold from it is ALIP's rule (:func:`sim.physics.alip.alip_foothold`),
    the rule the walker applies to its own steps."""
    x_sw, L_sw, u = (np.asarray(a, float) for a in (x_sw, L_sw, u))
    if step_map is None:
        q = alip_foothold(x_sw - u, L_sw, t_step, t_aim, np.asarray(L_des_next, float), omega, mass, height)
    else:
        mh = mass * height
        q = np.zeros(2)
        for ax, e_ax in enumerate((np.asarray(fw, float), np.asarray(nl, float))):
            M, Gm, e = (np.asarray(v, float) for v in step_map.axis_maps(ax, [swing_foot])[0])
            sn = M @ np.array([float(x_sw @ e_ax), float(L_sw @ e_ax) / mh]) + Gm * float(u @ e_ax) + e
            q = q + float(alip_foothold(sn[0], mh * sn[1], 0.0, t_aim, float(np.asarray(L_des_next) @ e_ax),
                                        omega, mass, height)) * e_ax
    return float(q @ fw), -side * float(q @ nl)


def replan_quintic(p, v, a, goal, T: float, dt: float):
    """The quintic from the state ``p``, ``v``, ``a`` (arrays, any shape) to rest at ``goal``
    (zero velocity and acceleration) after ``T`` [s], evaluated ``dt`` [s] on (0 <= dt <= T).

    Returns (position, velocity, acceleration) there.  With the residuals D = goal - p - v T -
    a T^2/2, E = -v - a T, F = -a at T, the coefficients of s^3, s^4, s^5 are (20 D - 8 E T +
    F T^2) / (2 T^3), (-30 D + 14 E T - 2 F T^2) / (2 T^4), (12 D - 6 E T + F T^2) / (2 T^5)
    (the three end conditions solved by hand).  A minimum-jerk curve to ``goal`` is such a
    quintic, so replanning from a state on it to the same goal stays on it (the swing's test)."""
    p, v, a, goal = (np.asarray(x, float) for x in (p, v, a, goal))
    D = goal - p - v * T - 0.5 * a * T * T
    E = -v - a * T
    F = -a
    c3 = (20 * D - 8 * E * T + F * T * T) / (2 * T ** 3)
    c4 = (-30 * D + 14 * E * T - 2 * F * T * T) / (2 * T ** 4)
    c5 = (12 * D - 6 * E * T + F * T * T) / (2 * T ** 5)
    s = dt
    pos = p + v * s + 0.5 * a * s * s + c3 * s ** 3 + c4 * s ** 4 + c5 * s ** 5
    vel = v + a * s + 3 * c3 * s * s + 4 * c4 * s ** 3 + 5 * c5 * s ** 4
    acc = a + 6 * c3 * s + 12 * c4 * s * s + 20 * c5 * s ** 3
    return pos, vel, acc


def hold_lateral(ref_xy, ref_v, new_xy, old_xy, yaw: float, t_launch: float, launch: float, omega: float,
                 t_touch: float, next_across: float):
    """The CoM reference (position, velocity (2,) each) of a held double support
    (``Cadence.hold_launch``): ``ref_xy``, ``ref_v`` (psp's) along the heading ``yaw``; across it
    the middle of the feet (the new stance foot at ``new_xy``, the leaving one at ``old_xy``) until
    ``launch`` [s] before the hold's end (``t_launch`` [s] from now), then launched towards the
    new stance foot as the linear inverted pendulum about a centre of pressure ``D`` behind the
    middle: ``c = D (cosh(omega s) - 1)``, ``c' = D omega sinh(omega s)`` after ``s`` of the launch
    (it leaves the middle at rest; the centre of pressure lies between the feet when ``D`` is
    less than half their distance).

    ``D`` makes the next touch-down (``t_touch`` [s] after the hold's end, on the pendulum about
    the new stance foot's line) land with the capture point (Pratt et al. 2006) half-way to the
    next foot, ``next_across`` [m] across the heading from the new stance foot: with the feet
    ``W`` apart the CoM ends the launch at u = W/2 - D (cosh(omega launch) - 1) from the new
    foot's line moving towards it at D omega sinh(omega launch), and its capture point
    (u - u'/omega) exp(omega t_touch) = next_across/2 gives
    ``D = (W/2 - next_across/2 exp(-omega t_touch)) / (exp(omega launch) - 1)`` (at least 0).  The
    double support after that landing then holds the CoM in the middle again: each slow psp step
    is a lateral start and stop."""
    fw = np.array([math.cos(yaw), math.sin(yaw)])
    nl = np.array([-fw[1], fw[0]])
    new_xy, old_xy = np.asarray(new_xy, float), np.asarray(old_xy, float)
    across = float((new_xy - old_xy) @ nl)
    e = nl if across >= 0.0 else -nl  # towards the new stance foot
    W = abs(across)
    D = max((0.5 * W - 0.5 * abs(next_across) * math.exp(-omega * t_touch)) / math.expm1(omega * launch), 0.0) \
        if launch > 0.0 else 0.0
    mid = 0.5 * (new_xy + old_xy)
    sl = min(max(launch - t_launch, 0.0), launch)  # time into the launch
    c, dc = D * (math.cosh(omega * sl) - 1.0), D * omega * math.sinh(omega * sl)
    ref_xy = np.asarray(ref_xy, float)
    ref_v = np.asarray(ref_v, float)
    pos = fw * float(ref_xy @ fw) + nl * float(mid @ nl) + c * e
    vel = fw * float(ref_v @ fw) + dc * e
    return pos, vel


def integrate_goal_error(e_int, err_xy, yaw: float, dt: float, k_int, k_max: float) -> None:
    """One control tick of ``Cadence.k_int``'s integral, in place: ``e_int`` (2,) [m s], psp's CoM
    error integrated per heading axis (sagittal, lateral), grows by ``err_xy`` (2,) [m] (world
    x, y: the goal less the CoM) turned into the heading frame of ``yaw`` [rad], times ``dt`` [s];
    on an axis with gain ``k_int[ax]`` > 0 (gains are >= 0; simulate_cadence refuses others) it
    stays within ``k_max / k_int[ax]``, where its contribution (:func:`goal_integral_velocity`)
    reaches the clip, so it never winds up past it (an error of the other sign then acts at once)."""
    c, s = math.cos(yaw), math.sin(yaw)
    e_int[0] += float(err_xy[0] * c + err_xy[1] * s) * dt
    e_int[1] += float(-err_xy[0] * s + err_xy[1] * c) * dt
    for ax in (0, 1):
        if k_int[ax]:
            lim = k_max / k_int[ax]
            e_int[ax] = min(max(e_int[ax], -lim), lim)


def goal_integral_velocity(e_int, yaw: float, k_int, k_max: float) -> np.ndarray:
    """``Cadence.k_int``'s part of the foot placement's wanted velocity (world x, y) [m/s]: per
    heading axis ``k_int[ax] e_int[ax]`` clipped to +-``k_max``, turned back into the world by
    ``yaw`` [rad] (``e_int`` from :func:`integrate_goal_error`)."""
    fw = np.array([math.cos(yaw), math.sin(yaw)])
    nl = np.array([-fw[1], fw[0]])
    return (float(np.clip(k_int[0] * e_int[0], -k_max, k_max)) * fw
            + float(np.clip(k_int[1] * e_int[1], -k_max, k_max)) * nl)


def _site_yaw(d: mujoco.MjData, site: int) -> float:
    """The yaw [rad] of site ``site``'s frame."""
    R = d.site_xmat[site]
    return math.atan2(R[3], R[0])


def smoothed_velocity(times: np.ndarray, com_pos: np.ndarray, grid: np.ndarray, window: float) -> np.ndarray:
    """psp's CoM velocity (xy) averaged over ``window`` [s] centred at each ``grid`` time:
    (position(t + window/2) - position(t - window/2)) / window, from the CoM samples
    ``com_pos`` (n, 3) at ``times`` (n,), positions clamped to the plan's ends.  Returns
    (len(grid), 2)."""
    t = np.asarray(times, float)
    p = np.asarray(com_pos, float)[:, :2]
    lo = np.clip(grid - window / 2, t[0], t[-1])
    hi = np.clip(grid + window / 2, t[0], t[-1])
    pa = np.stack([np.interp(lo, t, p[:, k]) for k in range(2)], axis=1)
    pb = np.stack([np.interp(hi, t, p[:, k]) for k in range(2)], axis=1)
    return (pb - pa) / window


def psp_goal(times: np.ndarray, com_pos: np.ndarray, yaw: np.ndarray, grid: np.ndarray, window: float,
             window_lat: float) -> tuple[np.ndarray, np.ndarray]:
    """What the foot placement steers to at each ``grid`` time (``yaw`` [rad] psp's heading
    there): psp's CoM velocity (:func:`smoothed_velocity`) and position, both averaged over a
    centred window, ``window`` [s] along the heading and ``window_lat`` across it.  psp's lateral
    sway over each foot (+-8 cm, with a period of two psp steps) is psp's pendulum, not a path to
    follow: a box of length T passes a sine of period P at sinc(T/P), so the 1.2 s window of
    session 5 kept 64 % of a 2.4 s stride's sway, which the walker, stepping at its own cadence,
    chased into a growing lateral oscillation (docs/sim-mujoco.md, Physics, session 6); a window
    of one stride removes it.  ``com_pos`` (n, 3) at ``times`` (n,); returns (velocity, position),
    each (len(grid), 2), positions clamped to the plan's ends."""
    t = np.asarray(times, float)
    p = np.asarray(com_pos, float)[:, :2]
    fw = np.stack([np.cos(yaw), np.sin(yaw)], axis=1)
    nl = np.stack([-np.sin(yaw), np.cos(yaw)], axis=1)

    def average(w):
        """psp's CoM averaged over [g - w/2, g + w/2] for each grid time g (trapezoid rule)."""
        wt = np.full(121, 1.0 / 120)
        wt[[0, -1]] *= 0.5
        tt = np.clip(grid[:, None] + np.linspace(-w / 2, w / 2, 121)[None, :], t[0], t[-1])
        return np.stack([np.interp(tt, t, p[:, k]) @ wt for k in range(2)], axis=1)

    def sag_lat(a, b):
        return fw * np.sum(a * fw, axis=1, keepdims=True) + nl * np.sum(b * nl, axis=1, keepdims=True)
    return (sag_lat(smoothed_velocity(t, com_pos, grid, window), smoothed_velocity(t, com_pos, grid, window_lat)),
            sag_lat(average(window), average(window_lat)))


def simulate_cadence(world: World, plan: MotionPlan, cad: Cadence = Cadence(), *, push=None, fps: float = 30.0,
                     progress=None, trace=None):
    """Walk ``plan`` under physics with the cadence walker; returns a
    :class:`sim.physics.walker.PhysicsRun` with issue 12's metrics (``gait`` "cadence").
    ``push``, ``fps``, ``progress`` and ``trace`` as in :func:`sim.physics.walker.simulate`."""
    from sim.cassie import initial_qpos
    from sim.physics.walker import PhysicsRun, TickLog, physical_criteria, safety_tick, swing_curve
    from sim.plan import Foothold

    m = world.model
    d = mujoco.MjData(m)
    seqs = {f: plan.foot_sequence(f) for f in FEET}
    l0, r0 = seqs["left"][0], seqs["right"][0]
    t0, t_end = float(plan.times[0]), float(plan.times[-1])
    times = np.asarray(plan.times, float)
    heading = np.unwrap(np.array([plan.torso_yaw(float(t)) for t in times]))
    d.qpos[:] = initial_qpos(world, (np.array(l0.position) + np.array(r0.position)) / 2, float(heading[0]))
    d.qvel[:] = 0.0
    if plan.obstacle_times.size == 0:
        d.mocap_pos[world.obstacle_mocap] = [-100.0, -100.0, 0.0]
    mujoco.mj_forward(m, d)
    osc = OSC(m, world.home_qpos, SETTLE_GAINS)
    g = walk_gains(cad)
    dt = m.opt.timestep
    every = g.control_every
    pelvis = world.pelvis_body
    terrain = world.terrain
    mass = float(m.body_subtreemass[pelvis])
    sole_site = world.sole_sites
    # psp's CoM and smoothed velocity on a 10 ms grid (lookups per tick, no allocation)
    step_grid = 0.01
    grid = np.arange(t0, t_end + 2.0, step_grid)
    psp_xy = np.stack([np.interp(grid, times, plan.com_pos[:, k]) for k in range(3)], axis=1)
    yaw_grid = np.interp(grid, times, heading)
    v_des_grid, goal_grid = psp_goal(times, plan.com_pos, yaw_grid, grid, cad.v_window, cad.v_window_lat)
    yaw_rate_grid = np.gradient(yaw_grid, step_grid) if len(grid) > 1 else np.zeros_like(yaw_grid)

    def grid_index(t):
        """The grid row of time ``t`` (clamped to the grid)."""
        return min(max(int((t - t0) / step_grid), 0), len(grid) - 1)

    def lookup(t):
        i = grid_index(t)
        return psp_xy[i], v_des_grid[i], float(yaw_grid[i]), goal_grid[i], float(yaw_rate_grid[i])

    # the first stance foot: the one psp does not move first
    first = min((seqs[f][1].touchdown if len(seqs[f]) > 1 else math.inf, f) for f in FEET)[1]
    stance = "right" if first == "left" else "left"
    swing_foot = first
    phase = "settle"
    # keyframe mode: psp's footholds, each aimed at by one own step (nominal: this step's,
    # upcoming: the next step's, or None)
    psp_feet = PspFootholds(plan, cad.T_ss + cad.T_ds, cad.psp_delay) if cad.keyframes else None
    nominal = upcoming = None
    upcoming_in = 0  # upcoming is the step this many own steps after the current one
    sw_yaw0 = 0.0
    stand_from = None
    t_phase = -cad.settle
    com0 = d.subtree_com[pelvis].copy()
    sw_start = sw_target = None
    sw_h = None  # the replanned swing's horizontal reference [p, v, a, t] (Cadence.swing_replan)
    sw_raw = (0.0, 0.0)
    sw_released = False
    sw_release_next, sw_release_pred = False, None  # Cadence.release_next: this step released, and why
    sw_release_limit = ""  # ... the limit the prediction broke (a _clip_name, or "back")
    sw_release_tread = False  # Cadence.stair_plan: this step released, its psp foothold off the treads' plan
    T_sw = cad.T_ss  # this step's single support [s] (Cadence.retime)
    sw_preview = 0
    sw_pv_miss = np.zeros(2)
    sw_pred = (0.0, 0.0)
    sw_own = (0.0, 0.0)
    sw_state, sw_step = (0.0,) * 4, (0.0, 0.0)
    prev_td = None
    bias = {f: np.array(cad.observer_init, float) for f in FEET}  # the observed model miss per foot (sagittal, outwards), Cadence.observer
    sw_apex = 0.0
    sw_tread = 0.0  # Cadence.tread_back: this step's shift along the heading onto a tread [m]
    sw_psp_stop = 0.0  # Cadence.stop_capture: 1 psp's foot beside its stop foot, 0.5 the stop foot, else 0
    sw_stop = None  # Cadence.stand_capture: this stop step's kind ("capture" or "alip"), else None
    landed_stop = None  # ... and the kind of the step that landed last
    sw_ground0 = 0.0  # the ground under the swing foot where it lifted off (Cadence.height_blend)
    sw_windows = None  # Cadence.stair_plan: (the step's start, its tread windows along the heading)
    sw_stair, sw_stair_t = None, -math.inf  # ... the plan's shift of this step's foothold [m], when planned
    t_start_sim = t0 - cad.settle
    # keyframe mode's stop steps lengthen the run after the plan by their time (0 by default)
    extra = cad.stop_steps * (cad.T_ss + cad.T_ds) + max(cad.psp_delay, 0.0) if cad.keyframes else 0.0
    n_steps = int(math.ceil((t_end - t0 + cad.settle + 1.5 + extra) / dt))
    stopped = 0  # own steps taken after psp's last foothold (Cadence.stop_steps)
    stand_v = np.zeros(3)
    final_ds = None  # Cadence.stand_hold: whether the current double support is the last
    sw_hold_next = 0.0  # Cadence.one_to_one: how long the double support after this step will be held (psp's times)
    hold_len = 0.0  # Cadence.hold_launch: this hold's launch [s]
    ds_hold = 0.0  # Cadence.one_to_one: how long [s] this double support is held before its own T_ds
    last_psp = {}  # Cadence.one_to_one: each foot's last psp foothold (x, y) stepped on
    g_hold = dataclasses.replace(g, com_w=(cad.hold_com_w, cad.hold_com_w, g.com_w[2]))
    psp_vel = np.stack([np.interp(grid, times, plan.com_vel[:, k]) for k in range(2)], axis=1)
    t_go = t0  # the first swing starts then (Cadence.one_to_one: T_ss before psp's first touch-down)
    if psp_feet is not None and cad.one_to_one and psp_feet.next(swing_foot) is not None:
        t_go = max(t0, psp_feet.next(swing_foot).time - cad.T_ss)
    ds_both = None
    if any(k < 0 for k in cad.k_int) or cad.k_int_max < 0:  # a negative gain would pin the clip
        raise ValueError(f"Cadence.k_int {cad.k_int} and k_int_max {cad.k_int_max} must be >= 0")
    use_int = any(cad.k_int)
    e_int = np.zeros(2)  # Cadence.k_int: psp's CoM error integrated (sagittal, lateral) [m s]
    dt_ctrl = dt * every

    def begin_step(t_now, foot):
        """Keyframe mode: psp's foothold the step of ``foot`` starting now lands on (or None),
        and psp's foothold of the step after it (or None); the step's release state is reset."""
        nonlocal nominal, upcoming, upcoming_in, T_sw, sw_release_next, sw_release_pred, sw_release_limit
        nonlocal sw_release_tread, sw_hold_next, sw_psp_stop
        T_sw = cad.T_ss
        sw_hold_next = 0.0
        sw_psp_stop = 0.0
        sw_release_next, sw_release_pred, sw_release_limit = False, None, ""
        sw_release_tread = False
        if psp_feet is None:
            return
        if cad.one_to_one:
            # Cadence.one_to_one: this foot's next psp foothold, and the other foot's after it
            nominal = psp_feet.claim_next(foot)
            upcoming = psp_feet.earliest()  # psp's next foothold, of either foot
            upcoming_in = 1 if upcoming is not None else 0
            sw_hold_next = (upcoming.time - cad.T_ss - (nominal.time + cad.T_ds)
                            if nominal is not None and upcoming is not None else 0.0)
            if cad.hold_max is not None and (upcoming is None or upcoming.foot != foot):
                sw_hold_next = min(sw_hold_next, cad.hold_max)  # Cadence.hold_max (not before a restart)
            if cad.stop_capture and nominal is not None:
                # Cadence.stop_capture: psp's stop foot (the next one is set down beside it) lands
                # on the capture point, the foot beside it puts the feet's middle there
                restart = cad.stop_capture_restart
                if upcoming is None or (upcoming.foot == foot and restart in ("both", "beside")):
                    sw_psp_stop = 1.0
                elif upcoming.foot != foot and psp_feet.beside(upcoming) and (
                        restart in ("both", "stop") or psp_feet.next(foot) is None):
                    sw_psp_stop = 0.5
            return
        t_td = t_now + cad.T_ss
        nominal = psp_feet.claim(foot, t_td)
        upcoming = psp_feet.peek("right" if foot == "left" else "left", t_td + cad.T_ds + cad.T_ss)
        upcoming_in = 1 if upcoming is not None else 0
        if any(cad.retime) and cad.phase_lock:
            # Cadence.phase_lock: this step and every own step up to psp's next foothold share
            # the time to it, so that one lands at psp's time (within the retime bounds)
            lo, hi = cad.T_ss - cad.retime[0], cad.T_ss + cad.retime[1]
            j, f_j, st_j = 0, foot, nominal
            while st_j is None and j < cad.phase_lock_steps:
                j += 1
                f_j = "right" if f_j == "left" else "left"
                st_j = psp_feet.peek(f_j, t_td + j * (cad.T_ds + cad.T_ss))
            if st_j is not None:
                T_sw = float(np.clip((st_j.time - t_now - j * cad.T_ds) / (j + 1), lo, hi))
        elif any(cad.retime):
            # Cadence.retime: the pinned step lands at psp's time as far as the bounds allow;
            # the step before it takes half the shift it needs, the pinned step the rest
            lo, hi = cad.T_ss - cad.retime[0], cad.T_ss + cad.retime[1]
            if nominal is not None:
                T_sw = float(np.clip(nominal.time - t_now, lo, hi))
            elif upcoming is not None:
                need = upcoming.time - (t_now + 2 * cad.T_ss + cad.T_ds)
                T_sw = float(np.clip(cad.T_ss + 0.5 * need, lo, hi))
        if cad.spread and nominal is None and upcoming is None:
            # psp's next foothold within the horizon: the j-th own step after this one
            other = {"left": "right", "right": "left"}
            f_j = foot
            for j in range(1, cad.horizon):
                f_j = other[f_j]
                st_j = psp_feet.peek(f_j, t_td + j * (cad.T_ds + cad.T_ss))
                if st_j is not None:
                    upcoming, upcoming_in = st_j, j
                    break

    jv = np.zeros((3, m.nv))
    touchdowns: list = []
    log = TickLog(world, frozenset(osc.foot_geom.values()), 1.0 / fps, t0)
    have_obstacle = plan.obstacle_times.size > 0
    sat_lim = np.maximum(np.abs(osc.u_lo), np.abs(osc.u_hi)) * 0.999
    sat = ticks = n_err = 0
    sq_err = head_max = 0.0
    ref_com = np.zeros(3)
    ref_vel = np.zeros(3)
    zero3 = np.zeros(3)
    started = time.perf_counter()
    stance_fh = None

    def com_velocity():
        """The CoM velocity (3,) now (the apex states' input)."""
        mujoco.mj_jacSubtreeCom(m, d, jv, pelvis)
        return jv @ d.qvel
    for step in range(n_steps):
        t = t_start_sim + step * dt
        if step % every:
            mujoco.mj_step(m, d)
            continue
        mujoco.mj_step1(m, d)
        if have_obstacle:
            d.mocap_pos[world.obstacle_mocap, :2] = plan.obstacle_at(t)
        if push is not None and push.start <= t < push.start + push.duration:
            d.xfrc_applied[pelvis, :3] = push.force
        else:
            d.xfrc_applied[pelvis, :3] = 0.0
        real = osc.touching(d)
        touching = dict(real)
        for f in FEET:
            if not touching[f]:
                sp = d.site_xpos[sole_site[f]]
                touching[f] = sp[2] - FOOT_RADIUS - terrain.height_at(sp[0], sp[1]) < g.touch_gap
        com = d.subtree_com[pelvis]
        psp_c, v_des, yaw_ref, goal, yaw_rate = lookup(t)
        if use_int and t >= t0 and phase in ("ss", "ds"):
            integrate_goal_error(e_int, goal - com[:2], yaw_ref, dt_ctrl, cad.k_int, cad.k_int_max)
        st = {"left": 1.0, "right": 1.0}
        sw = None
        sp_st = d.site_xpos[sole_site[stance]]
        ground = terrain.height_at(sp_st[0], sp_st[1])
        if phase == "settle":
            ls, rs = d.site_xpos[sole_site["left"]], d.site_xpos[sole_site["right"]]
            mid = 0.5 * (ls + rs)
            tau = t - t_start_sim
            s1, ds1 = _quintic01(tau / 0.8)
            tgt = np.array([mid[0], mid[1], ground + cad.H])
            ref_com[:] = com0 + (tgt - com0) * s1
            ref_vel[:] = (tgt - com0) * ds1 / 0.8
            s2, ds2 = _quintic01((tau - 1.0) / (cad.settle - 1.2))
            inward = mid[:2] - sp_st[:2]
            inward /= max(float(np.hypot(*inward)), 1e-9)
            shift = (sp_st[:2] + cad.prewidth * inward) - mid[:2]
            ref_com[:2] += shift * s2
            ref_vel[:2] += shift * ds2 / (cad.settle - 1.2)
            if cad.one_to_one and cad.hold_launch:
                ref_com[:2] -= shift * s2  # Cadence.hold_launch: the settle stays at the feet's middle
                ref_vel[:2] -= shift * ds2 / (cad.settle - 1.2)
            if cad.one_to_one and t >= t0:
                # Cadence.one_to_one: until the first swing the CoM follows psp's along the
                # heading (across it, it stays ``prewidth`` inside the first stance foot: psp's
                # starts over that foot, which on line feet would take all the weight off the other)
                fw_s = np.array([math.cos(yaw_ref), math.sin(yaw_ref)])
                ref_com[:2] += fw_s * float((psp_c[:2] - ref_com[:2]) @ fw_s)
                ref_vel[:2] = fw_s * float(psp_vel[grid_index(t)] @ fw_s)
            if cad.one_to_one and cad.hold_launch and t >= t0 and psp_feet.next(swing_foot) is not None:
                # Cadence.hold_launch: the walk begins with a held double support on the feet as
                # they stand, the first stance foot as the landed one, launched towards it and
                # unloading the first swing foot over its own T_ds (a swing begun from the
                # settle lifted a foot that carried the launch's push: the spring flung it)
                stance, swing_foot = swing_foot, stance
                phase, t_phase = "ds", t
                osc.g = g
                ds_hold = max(psp_feet.next(stance).time - cad.T_ss - cad.T_ds - t, 0.0)
                hold_len = min(cad.hold_launch, ds_hold)
                final_ds = ds_both = None
            elif t >= t_go:
                phase, t_phase = "ss", t
                osc.g = g
                sw_start = d.site_xpos[sole_site[swing_foot]].copy()
                sw_yaw0 = _site_yaw(d, sole_site[swing_foot])
                sw_target = sw_h = None
                begin_step(t, swing_foot)
                stance_fh = Foothold((float(sp_st[0]), float(sp_st[1]), ground), yaw_ref, stance, t, math.inf)
        if phase == "stand":
            # after the last step: both feet down, the CoM moved between them and held there
            ls, rs = d.site_xpos[sole_site["left"]], d.site_xpos[sole_site["right"]]
            mid = 0.5 * (ls + rs)
            tgt = np.array([mid[0], mid[1], ground + cad.H])
            if cad.stand_match:
                (h00, h10, h01), (d00, d10, d01) = _hermite01((t - t_phase) / cad.stand_blend)
                ref_com[:] = h00 * stand_from + h10 * cad.stand_blend * stand_v + h01 * tgt
                ref_vel[:] = (d00 * stand_from + d10 * cad.stand_blend * stand_v + d01 * tgt) / cad.stand_blend
            else:
                s1, ds1 = _quintic01((t - t_phase) / cad.stand_blend)
                ref_com[:] = stand_from + (tgt - stand_from) * s1
                ref_vel[:] = (tgt - stand_from) * ds1 / cad.stand_blend
        elif phase != "settle":
            ref_com[0], ref_com[1], ref_com[2] = com[0], com[1], ground + cad.H
            if cad.height_blend and phase == "ds" and not cad.com_ramp:  # above the lower of both feet's ground
                sp_sw = d.site_xpos[sole_site[swing_foot]]
                ref_com[2] = cad.H + min(ground, terrain.height_at(sp_sw[0], sp_sw[1]))
            mujoco.mj_jacSubtreeCom(m, d, jv, pelvis)
            v = jv @ d.qvel
            ref_vel[0], ref_vel[1], ref_vel[2] = v[0], v[1], 0.0
            if cad.com_ramp and terrain.stairs:
                # Cadence.com_ramp: H above the ground averaged along the heading ahead of the CoM
                fw_r = np.array([math.cos(yaw_ref), math.sin(yaw_ref)])
                z_r, slope_r = ground_ramp(com[:2], fw_r, terrain, *cad.com_ramp)
                ref_com[2] = cad.H + z_r
                ref_vel[2] = slope_r * float(v[:2] @ fw_r)
        if phase == "ss":
            tau = (t - t_phase) / T_sw
            t_left = T_sw - (t - t_phase)
            if sw_target is None or t_left > cad.freeze:
                mujoco.mj_subtreeVel(m, d)
                contact = np.array([sp_st[0], sp_st[1], sp_st[2] - FOOT_RADIUS])
                h = max(float(com[2] - contact[2]), 0.3)
                w = math.sqrt(G / h)
                L = angular_momentum_about(contact, com, d.subtree_linvel[pelvis], d.subtree_angmom[pelvis], mass)
                tn = cad.T_ss + cad.T_ds
                lat = 0.5 * mass * h * cad.W * w * math.sinh(w * tn) / (1.0 + math.cosh(w * tn))
                nl = np.array([-math.sin(yaw_ref), math.cos(yaw_ref)])
                sgn = 1.0 if swing_foot == "right" else -1.0  # next stance right: it ends moving left
                fw0 = np.array([math.cos(yaw_ref), math.sin(yaw_ref)])
                err = goal - com[:2]
                v_fb = cad.k_pos[0] * float(err @ fw0) * fw0 + cad.k_pos[1] * float(err @ nl) * nl
                if use_int and not (psp_feet is not None and psp_feet.done()):
                    # Cadence.k_int: and the error's integral, clipped per axis (not in the stop
                    # steps after psp's last foothold: the lag it made up would carry Cassie past
                    # psp's final CoM)
                    v_fb = v_fb + goal_integral_velocity(e_int, yaw_ref, cad.k_int, cad.k_int_max)
                # psp's velocity where the momentum is wanted, at the end of the next step (in a
                # turn the velocity read now lags the rotation by ~0.6 s: Cassie drifted outwards)
                v_end = lookup(t + max(t_left, 0.0) + tn)[1] if cad.v_preview else v_des
                L_des = mass * h * (v_end + v_fb) + sgn * lat * nl
                shift_t = cad.T_ds * cad.ds_shift
                sw_preview = 0
                if cad.spread and nominal is None and upcoming is not None:
                    # the steps up to psp's next foothold planned together (spread preview): per
                    # heading axis, the least-squares change of each step's ALIP foothold that
                    # makes psp's foothold the natural one of its step, within the step limits
                    n_pv = upcoming_in + 1
                    fwp = np.array([math.cos(yaw_ref), math.sin(yaw_ref)])
                    side0 = 1.0 if swing_foot == "left" else -1.0
                    Ts = [tn] * (n_pv - 1) + [tn - shift_t]
                    Ls = []
                    for i in range(n_pv):
                        v_i = lookup(t + max(t_left, 0.0) + (i + 1) * tn)[1] if cad.v_preview else v_des
                        sg = sgn if i % 2 == 0 else -sgn
                        Ls.append(mass * h * (v_i + v_fb) + sg * lat * nl)
                    Ls = np.array(Ls)
                    sides = np.array([side0 if i % 2 == 0 else -side0 for i in range(n_pv)])
                    w_lo = np.where(sides > 0, cad.min_width, -cad.max_width)
                    w_hi = np.where(sides > 0, cad.max_width, -cad.min_width)
                    rel = com[:2] - contact[:2]
                    tgt = np.asarray(upcoming.position[:2]) - contact[:2]
                    # the robot's natural foothold is the model's plus the observed miss
                    b = bias[upcoming.foot]
                    tgt = tgt - b[0] * fwp - sides[-1] * b[1] * nl
                    p_rel = np.zeros(2)
                    feet_pv = [swing_foot if i % 2 == 0 else stance for i in range(n_pv - 1)]
                    for ax, (e_ax, lo_ax, hi_ax) in enumerate(((fwp, np.full(n_pv, -cad.max_behind),
                                                                np.full(n_pv, cad.max_ahead)), (nl, w_lo, w_hi))):
                        z, nat = alip_multistep_preview(float(rel @ e_ax), float(L @ e_ax), max(t_left, 0.0) + shift_t,
                                                        Ts, Ls @ e_ax, float(tgt @ e_ax), w, mass, h, lo_ax, hi_ax,
                                                        cad.spread_weight, cad.spread_dev,
                                                        None if cad.step_map is None or not cad.step_map_axes[ax]
                                                        else cad.step_map.axis_maps(ax, feet_pv))
                        p_rel += z[0] * e_ax
                        # how far the plan leaves psp's foothold from the natural one (0: met)
                        sw_pv_miss[ax] = nat - float(tgt @ e_ax)
                    sw_preview = n_pv
                elif cad.preview and nominal is None and upcoming is not None:
                    # the step before one of psp's footholds: placed so that ALIP's next foothold
                    # is psp's (two-step preview; the step after it aims at the opposite sway)
                    nxt, t_two = upcoming, tn
                    lat2 = 0.5 * mass * h * cad.W * w * math.sinh(w * t_two) / (1.0 + math.cosh(w * t_two))
                    L_des2 = mass * h * (v_end + v_fb) - sgn * lat2 * nl
                    p_rel = alip_foothold_preview(com[:2] - contact[:2], L, max(t_left, 0.0) + shift_t, tn,
                                                  t_two - shift_t, np.asarray(nxt.position[:2]) - contact[:2],
                                                  L_des2, w, mass, h)
                else:
                    p_rel = alip_foothold(com[:2] - contact[:2], L, max(t_left, 0.0) + shift_t, tn - shift_t, L_des,
                                          w, mass, h)
                    if cad.probe and nominal is None and len(touchdowns) % 3 == 2:
                        out = (1.0 if swing_foot == "left" else -1.0) * nl
                        p_rel = p_rel + (cad.probe if (len(touchdowns) // 3) % 2 == 0 else -cad.probe) * out
                if cad.stand_capture and nominal is None and psp_feet is not None and psp_feet.done():
                    # a stop step after psp's last foothold: the feet's middle on the capture point
                    # (Cadence.stand_square: only when that stance is square)
                    p_cap = capture_stop_foothold(com[:2] - contact[:2], L, max(t_left, 0.0) + shift_t, w, mass, h)
                    fw_c = np.array([math.cos(yaw_ref), math.sin(yaw_ref)])
                    out_c = (1.0 if swing_foot == "left" else -1.0) * np.array([-fw_c[1], fw_c[0]])
                    sw_stop = "alip"
                    # (Cadence.stop_settle: the first stop steps ALIP's walking steps)
                    if stopped > cad.stop_settle and (not cad.stand_square or
                                                      abs(float(p_cap @ fw_c)) <= cad.stand_square):
                        p_rel = p_cap
                        sw_stop = "capture"
                        p_rel = p_rel + max(cad.stand_width - float(p_rel @ out_c), 0.0) * out_c
                    if cad.stand_max_width:
                        # Cadence.stand_max_width: a wide stop step comes inwards, the capture
                        # point (half the capture foothold) kept inside the new stance
                        p_rel = stop_step_inwards(p_rel, 0.5 * p_cap, out_c, cad.stand_max_width, cad.stand_margin)
                if cad.alip_drop:
                    # Cadence.alip_drop: onto other ground, the momentum about the new contact
                    # with the transfer term of the CoM's vertical motion, the step's own
                    # foothold's change applied to whichever foothold was chosen above
                    q_pl = alip_foothold(com[:2] - contact[:2], L, max(t_left, 0.0) + shift_t, tn - shift_t, L_des,
                                         w, mass, h)
                    dz = float(contact[2] - terrain.height_at(*(contact[:2] + q_pl)))
                    if abs(dz) > 0.01:
                        q_dr = alip_foothold_drop(com[:2] - contact[:2], L, max(t_left, 0.0) + shift_t,
                                                  tn - shift_t, L_des, w, mass, h, dz, float(com_velocity()[2]))
                        p_rel = p_rel + (q_dr - q_pl)
                # within reach, no crossing (heading frame)
                fw = np.array([math.cos(yaw_ref), math.sin(yaw_ref)])
                side = 1.0 if swing_foot == "left" else -1.0
                raw = (float(p_rel @ fw), side * float(p_rel @ nl))
                if sw_preview or cad.probe or (nominal is None and upcoming is not None and cad.preview):
                    # this step's own ALIP foothold (the one a free step would take), heading frame
                    q_own = alip_foothold(com[:2] - contact[:2], L, max(t_left, 0.0) + shift_t, tn - shift_t,
                                          L_des, w, mass, h)
                    sw_own = (float(q_own @ fw), side * float(q_own @ nl))
                else:
                    sw_own = raw
                s_sag = float(np.clip(raw[0], -cad.max_behind, cad.max_ahead))
                s_lat = float(np.clip(raw[1], cad.min_width, cad.max_width))
                sw_raw = raw
                xy = contact[:2] + s_sag * fw + side * s_lat * nl
                sw_released = False
                x_sw, L_sw = alip_flow(com[:2] - contact[:2], L, max(t_left, 0.0) + shift_t, w, mass, h)
                v_n = lookup(t + max(t_left, 0.0) + 2 * tn)[1] if cad.v_preview else v_des
                L_des_n = mass * h * (v_n + v_fb) - sgn * lat * nl
                if nominal is not None:
                    # keyframe mode, a step onto psp's foothold: ALIP changes it within the
                    # bound and without crossing, both at once (the applied change is the one
                    # reported); if psp's foothold is too far inside for that, the step is not
                    # psp's (released, reported) and lands on ALIP's own foothold
                    kf_xy, ok = keyframe_foothold(xy, nominal.position[:2], contact[:2], side * nl,
                                                  cad.psp_bound, cad.min_width)
                    pin_psp = cad.one_to_one and cad.hold_pin is not None and sw_hold_next > cad.hold_pin
                    if pin_psp:  # Cadence.hold_pin: psp's foothold itself, the held double support follows
                        kf_xy, ok = np.asarray(nominal.position[:2], float), True
                    if ok and cad.release_next and not sw_release_next and not sw_release_tread and not pin_psp:
                        # ... and released too when the next step's own foothold, predicted from
                        # the pinned landing, lies outside the step limits (Cadence.release_next;
                        # once released, the step stays released)
                        pr = next_foothold(x_sw, L_sw, kf_xy - contact[:2], L_des_n, tn, tn - shift_t, fw, nl,
                                           side, w, mass, h, None if cad.release_alip else cad.step_map,
                                           swing_foot)
                        sw_release_pred = pr
                        lim = release_limit(pr, cad)
                        if lim:
                            sw_release_next, sw_release_limit = True, lim
                    if ok and sw_psp_stop:
                        # Cadence.stop_capture: psp's stop along the heading on the CoM's own
                        # capture point (the stop foot) or the feet's middle there (the foot
                        # beside it), within psp's bound
                        p_stop = sw_psp_stop * capture_stop_foothold(com[:2] - contact[:2], L, max(t_left, 0.0) + shift_t,
                                                                     w, mass, h)
                        kf_xy = stop_capture_foothold(kf_xy, nominal.position[:2], contact[:2] + p_stop, fw,
                                                      cad.psp_bound, contact[:2], side * nl, cad.min_width)
                    if ok and not sw_release_next and not sw_release_tread:
                        xy = kf_xy
                    else:
                        sw_released = True
                planned_stair = False
                if cad.stair_plan and terrain.stairs:
                    # Cadence.stair_plan: this step and the next ones planned together on the
                    # treads (sagittally), each as near its own ALIP foothold as the treads allow
                    pinned = nominal is not None and not sw_released
                    if sw_windows is None or sw_windows[0] != t_phase:
                        o_w = contact[:2] + float((xy - contact[:2]) @ nl) * nl
                        sw_windows = (t_phase, tread_windows(o_w, fw, terrain, cad.tread_back, cad.tread_front,
                                                             cad.foot_half, -cad.max_behind,
                                                             cad.stair_plan * cad.max_ahead))
                        sw_stair, sw_stair_t = None, -math.inf
                    wins = sw_windows[1]
                    if len(wins) > 1 and t - sw_stair_t >= cad.stair_every:
                        sw_stair_t = t
                        s_cur = float((xy - contact[:2]) @ fw)
                        per = [list(wins) for _ in range(cad.stair_plan)]
                        if upcoming is not None and 1 <= upcoming_in < cad.stair_plan:
                            s_u = float((np.asarray(upcoming.position[:2]) - contact[:2]) @ fw)
                            per[upcoming_in] = _clip_windows(wins, s_u - cad.psp_bound, s_u + cad.psp_bound) \
                                or per[upcoming_in]
                        L_st = [mass * h * float((lookup(t + max(t_left, 0.0) + (i + 1) * tn)[1] + v_fb) @ fw)
                                for i in range(cad.stair_plan)]
                        plan_st = stair_preview(float((com[:2] - contact[:2]) @ fw), float(L @ fw),
                                                max(t_left, 0.0) + shift_t, tn, tn - shift_t, L_st, per, w, mass, h,
                                                (cad.max_behind, cad.max_ahead), s_cur) if per[0] else None
                        sw_stair = None if plan_st is None else float(plan_st[0][0]) - s_cur
                    if len(wins) > 1 and sw_stair is not None:
                        xy = xy + sw_stair * fw
                        planned_stair = True
                        if pinned and float(np.hypot(*(xy - np.asarray(nominal.position[:2])))) > cad.psp_bound + 1e-9:
                            # the plan takes a step onto psp's foothold out of the bound: the step
                            # is released (reported, psp's foothold unmatched; once released it
                            # stays released), rather than a bound broken or a tread missed
                            sw_release_tread = True
                            sw_released = True
                if (cad.tread_back or cad.tread_front) and not planned_stair:
                    # stairs: the whole foot on one tread, the riser's nose clear of the tarsus
                    pinned = nominal is not None and not sw_released
                    xy, sw_tread = tread_foothold(xy, fw, terrain, cad.tread_back, cad.tread_front, cad.foot_half,
                                                  within=(np.asarray(nominal.position[:2]), cad.psp_bound)
                                                  if pinned else None, ahead_first=cad.tread_ahead)
                # the next step's ALIP foothold as the model predicts it from now (heading frame,
                # from this step's target: sagittal, outwards of it), to measure the model's miss
                sw_pred = next_foothold(x_sw, L_sw, xy - contact[:2], L_des_n, tn, tn - shift_t, fw, nl, side,
                                        w, mass, h)
                # the state this foot placement sees (predicted to the switch) and the step it
                # chose, heading frame, lateral towards the swing side (sim.physics.stepmap)
                sw_state = (float(x_sw @ fw), float(L_sw @ fw) / (mass * h),
                            side * float(x_sw @ nl), side * float(L_sw @ nl) / (mass * h))
                sw_step = (float((xy - contact[:2]) @ fw), side * float((xy - contact[:2]) @ nl))
                z = terrain.height_at(xy[0], xy[1])
                if sw_target is None:
                    sw_apex = max(z, ground, terrain.height_at(*(0.5 * (xy + sw_start[:2])))) + cad.apex
                    if cad.terrain_apex:
                        sw_apex = max(sw_apex, path_apex(sw_start, xy, terrain, cad.foot_half) + cad.apex)
                    sw_ground0 = terrain.height_at(sw_start[0], sw_start[1])
                sw_target = np.array([xy[0], xy[1], z])
            a = np.array([sw_start[0], sw_start[1], sw_start[2] - FOOT_RADIUS])
            b = sw_target.copy()
            b[2] -= cad.land_depth
            p, vv, acc, s_h = swing_curve(a, b, sw_apex, min(max(tau, 0.0), 1.0), T_sw, g)
            if cad.height_blend and not (cad.com_ramp and terrain.stairs):
                # the CoM height above the lower of the stance's ground and the swing foot's,
                # that one moving from where it lifted off to the target with the travel (a
                # step down lowers the CoM before the landing, so the leg reaches the tread)
                s_b, ds_b = (s_h, 0.0) if not cad.blend_by else _quintic01(tau / cad.blend_by)
                z_sw = sw_ground0 + (sw_target[2] - sw_ground0) * s_b
                ref_com[2] = cad.H + min(ground, z_sw)
                if cad.blend_by and z_sw < ground:
                    # Cadence.blend_by: the height's own rate as the reference velocity (else the
                    # QP's damping towards zero vertical velocity holds the CoM back: it was
                    # still descending at 0.3 m/s at the landing, and into the next stance)
                    ref_vel[2] = (sw_target[2] - sw_ground0) * ds_b / (cad.blend_by * T_sw)
            if cad.swing_replan:
                # Cadence.swing_replan: the horizontal reference from its own state at the
                # last tick to the current target (before the travel starts: at the start)
                t_go = t_phase + g.swing_travel[0] * T_sw
                if sw_h is None or t <= t_go:
                    sw_h = [a[:2].copy(), np.zeros(2), np.zeros(2), t]
                else:
                    T_r = max(t_phase + g.swing_travel[1] * T_sw - sw_h[3], cad.replan_floor)
                    hp, hv, ha = replan_quintic(sw_h[0], sw_h[1], sw_h[2], b[:2], T_r, t - sw_h[3])
                    sw_h = [hp, hv, ha, t]
                p[:2], vv[:2], acc[:2] = sw_h[0], sw_h[1], sw_h[2]
            p[2] += FOOT_RADIUS
            if tau > 1.0:
                p[2] -= 0.3 * (t - t_phase - T_sw)
                vv, acc = np.array([0.0, 0.0, -0.3]), zero3
            st = {stance: 1.0, swing_foot: 0.0}
            # the sole's yaw: psp's heading, or in keyframe mode turned from where the swing
            # began to the nominal foothold's yaw along the travel (heading_change split over steps)
            yaw_sw = yaw_ref if nominal is None else sw_yaw0 + s_h * math.remainder(nominal.yaw - sw_yaw0, 2 * math.pi)
            sw = (swing_foot, p, vv, acc, yaw_sw)
            if (tau >= 0.6 and real[swing_foot]) or t - t_phase > T_sw + cad.late:
                sole = d.site_xpos[sole_site[swing_foot]]
                td = {"foot": swing_foot, "time": round(t, 4),
                      "actual": [round(float(x), 4) for x in sole[:2]],
                      "target": [round(float(x), 4) for x in sw_target[:2]],
                      "late": bool(not real[swing_foot]),
                      # ALIP's foothold in the heading frame before the reach and width limits
                      # (sagittal ahead of the stance foot, lateral outwards), and which limit
                      # clipped it at the target's last update ("" when none did)
                      "raw": [round(sw_raw[0], 4), round(sw_raw[1], 4)],
                      "clip": _clip_name(sw_raw, cad)}
                if cad.tread_back or cad.tread_front:
                    td["tread_shift"] = round(sw_tread, 4)  # moved along the heading onto a tread
                landed_stop = sw_stop
                if sw_stop is not None:
                    td["stop"] = sw_stop  # a stop step after psp's last foothold: the capture step or ALIP's
                    sw_stop = None
                if cad.stair_plan and sw_stair is not None:
                    td["stair_shift"] = round(sw_stair, 4)  # moved by the plan over the treads
                if any(cad.retime):
                    td["single_support"] = round(T_sw, 4)  # this step's, retimed (Cadence.retime)
                    td["swing_start"] = round(t_phase, 4)
                if sw_preview:
                    td["preview_steps"] = sw_preview  # planned with psp's foothold this many steps on
                    # the planned natural foothold of psp's step less psp's (heading frame)
                    td["preview_miss"] = [round(float(v), 4) for v in sw_pv_miss]
                if nominal is not None and sw_released:
                    # psp's foothold was not reachable within the bound without crossing: this
                    # step is ALIP's own, psp's foothold stays unmatched
                    td["planned"] = [round(float(x), 4) for x in nominal.position[:2]]
                    td["released"] = [nominal.psp[0], int(nominal.psp[1])]
                    # why: psp's foothold too far inside ("crossing"), or the next step's own
                    # foothold predicted out of the step limits ("next", with that prediction)
                    # ... or the treads' plan taking it out of the bound ("tread")
                    td["release_reason"] = "tread" if sw_release_tread else "next" if sw_release_next else "crossing"
                    if sw_release_next:
                        td["release_pred"] = [round(float(v), 4) for v in sw_release_pred]
                        td["release_limit"] = sw_release_limit
                elif nominal is not None:
                    td["planned"] = [round(float(x), 4) for x in nominal.position[:2]]
                    td["planned_time"] = round(nominal.time, 4)
                    td["psp"] = [nominal.psp[0], int(nominal.psp[1])]
                    corr_xy = [float(sw_target[k] - nominal.position[k]) for k in range(2)]
                    td["correction"] = [round(v, 4) for v in corr_xy]
                    # its length from the applied values (the rounded components' can exceed it)
                    td["correction_norm"] = round(math.hypot(*corr_xy), 4)
                    td["bound"] = cad.psp_bound
                td["predicted_next"] = [round(sw_pred[0], 4), round(sw_pred[1], 4)]
                td["alip_own"] = [round(sw_own[0], 4), round(sw_own[1], 4)]  # as raw, ALIP's own
                td["switch_state"] = [round(v, 5) for v in sw_state]  # x, v sagittal; x, v lateral
                td["step"] = [round(v, 5) for v in sw_step]
                if prev_td is not None and "predicted_next" in prev_td:
                    # this step's ALIP foothold less the one the step before predicted for it,
                    # both absolute (the step before's landing error included)
                    fwm = np.array([math.cos(yaw_ref), math.sin(yaw_ref)])
                    nlm = np.array([-fwm[1], fwm[0]])
                    side_m = 1.0 if swing_foot == "left" else -1.0
                    land = np.array(prev_td["actual"]) - np.array(prev_td["target"])
                    miss = (float(land @ fwm) + sw_raw[0] - prev_td["predicted_next"][0],
                            side_m * float(land @ nlm) + sw_raw[1] - prev_td["predicted_next"][1])
                    td["model_miss"] = [round(miss[0], 4), round(miss[1], 4)]
                    if not td["clip"]:  # a clipped step's raw foothold is not the robot's state
                        b = bias[swing_foot]
                        b += cad.observer * (np.array(miss) - b)
                prev_td = td
                touchdowns.append(td)
                phase, t_phase, sw = "ds", t, None
                ds_hold = 0.0
                if nominal is not None and not sw_released:
                    last_psp[swing_foot] = np.asarray(nominal.position[:2], float)
                else:  # not on a psp foothold (released, or an own step): no miss to move psp's CoM by
                    last_psp.pop(swing_foot, None)
                next_psp = psp_feet.earliest() if cad.one_to_one and psp_feet is not None else None
                restart = next_psp is not None and next_psp.foot == swing_foot
                if restart:
                    # psp's next foothold is the landed foot's again (psp's restart after a stop, on
                    # the foot it set down beside the stop foot): the other foot is the new stance
                    # and the landed one leaves in this double support
                    stance, swing_foot = swing_foot, stance
                if cad.one_to_one and psp_feet is not None and psp_feet.next(stance) is not None:
                    # the next swing (the leaving foot's) starts T_ss before its psp foothold's time
                    ds_hold = max(psp_feet.next(stance).time - cad.T_ss - (t + cad.T_ds), 0.0)
                    if cad.hold_max is not None and not restart:
                        ds_hold = min(ds_hold, cad.hold_max)  # Cadence.hold_max (a restart is held)
                    td["hold"] = round(ds_hold, 4)
                hold_len = min(cad.hold_launch, ds_hold)  # the launch within the hold
                final_ds = None  # Cadence.stand_hold: decided early in this double support
                ds_both = None  # since when both feet are on the ground in it
        if phase == "ds":
            s_land = (t - t_phase) / cad.T_ds
            s = (t - t_phase - ds_hold) / cad.T_ds  # the double support's own T_ds follows the hold
            holding = s < 0.0
            if cad.one_to_one:
                osc.g = g_hold if holding else g
                if cad.hold_cop_w is not None:
                    want = cad.hold_cop_w if holding else g.cop_w
                    if osc._cop_w != want:
                        osc.set_cop_w(want)
                if holding:  # Cadence.one_to_one: held, the CoM to psp's
                    ref_com[:2] = psp_c[:2]
                    ref_vel[:2] = psp_vel[grid_index(t)]
                    if swing_foot in last_psp:
                        # ... relative to the new stance foot: psp's CoM moved by its landing's miss
                        # of psp's foothold (the pendulum after the hold swings about the real foot;
                        # the landed foot, or before psp's restart the other one)
                        ref_com[:2] += d.site_xpos[sole_site[swing_foot]][:2] - last_psp[swing_foot]
                    if cad.hold_launch:
                        # Cadence.hold_launch: across the heading at the feet's middle, then
                        # launched towards the new stance foot (the landed one)
                        new_xy = d.site_xpos[sole_site[swing_foot]][:2]
                        nl_h = np.array([-math.sin(yaw_ref), math.cos(yaw_ref)])
                        nxt_h = psp_feet.next(stance)
                        ref_com[:2], ref_vel[:2] = hold_lateral(
                            ref_com[:2], ref_vel[:2], new_xy, d.site_xpos[sole_site[stance]][:2], yaw_ref,
                            t_phase + ds_hold - t, hold_len, math.sqrt(G / cad.H), cad.T_ss + cad.T_ds,
                            float((np.asarray(nxt_h.position[:2]) - new_xy) @ nl_h) if nxt_h is not None else 0.0)
            both_down = real["left"] and real["right"]
            ds_both = (ds_both if ds_both is not None else t) if both_down else None
            if cad.stand_hold and final_ds is None and (ds_both is not None and t - ds_both >= 0.02 or s >= 1.0):
                # Cadence.stand_hold: decided early in the double support, once both feet have
                # been on the ground for 20 ms (a landing foot that grazed the ground and bounced
                # off is not a stance), whether it is the last: psp's footholds done and, after
                # the stop steps, the CoM slow (or its capture point inside the feet)
                final_ds = psp_feet is not None and psp_feet.done() and both_down
                if final_ds and stopped < cad.stop_steps:
                    v_now = com_velocity()
                    if cad.stand_capture:
                        # the capture point, predicted to the pivot switch with the centre of
                        # pressure still on the leaving foot (it diverges from it as exp(omega t)),
                        # inside the support polygon by the margin
                        w0 = math.sqrt(G / cad.H)
                        p_leave = d.site_xpos[sole_site[stance]][:2]
                        grow = math.exp(w0 * max(cad.T_ds * cad.ds_shift - (t - t_phase), 0.0))
                        xi = p_leave + (com[:2] + v_now[:2] / w0 - p_leave) * grow
                        pts_c = osc.foot_points(d, "left") + osc.foot_points(d, "right")
                        trusted = cad.stand_trust_capture and landed_stop == "capture" and not (
                            cad.stand_trust_within and touchdowns[-1]["clip"])
                        if cad.stand_cop_floor and not trusted:
                            # where the centre of pressure can go with the floor
                            if cad.stand_fz_foot:
                                pts_c = cop_reach_polygon(pts_c[:2], pts_c[2:], cad.stand_fz_min, cad.stand_fz_foot,
                                                          mass * G)
                            else:
                                pts_c = cop_floor_polygon(pts_c, cad.stand_fz_min, mass * G)
                        far = support_margin(xi, pts_c) < cad.stand_margin
                        if cad.stand_square:  # and the feet side by side along the heading
                            fw_c = np.array([math.cos(yaw_ref), math.sin(yaw_ref)])
                            stagger = (d.site_xpos[sole_site["left"]][:2] - d.site_xpos[sole_site["right"]][:2]) @ fw_c
                            far = far or abs(float(stagger)) > cad.stand_square
                        nl_c = np.array([-math.sin(yaw_ref), math.cos(yaw_ref)])
                        across = float((d.site_xpos[sole_site["left"]][:2] - d.site_xpos[sole_site["right"]][:2]) @ nl_c)
                        if cad.stand_width:  # and not narrow across it
                            far = far or across < cad.stand_width
                        if cad.stand_max_width:  # nor wide (Cadence.stand_max_width)
                            far = far or across > cad.stand_max_width
                    else:
                        far = math.hypot(v_now[0], v_now[1]) > cad.stop_speed
                    if far:
                        stopped += 1  # one more own step (Cadence.stop_steps)
                        final_ds = False
            st = {swing_foot: min(1.0, cad.ds_floor + (1.0 - cad.ds_floor) * s_land / 0.3),
                  stance: 1.0 if final_ds else min(max(1.0 - s / cad.ds_unload, 0.05), 1.0)}
            if cad.stand_hold:
                at_end = s >= 1.0 and bool(final_ds)
            else:
                at_end = s >= 1.0 and psp_feet is not None and psp_feet.done()
                if at_end and stopped < cad.stop_steps:
                    v_now = com_velocity()
                    if math.hypot(v_now[0], v_now[1]) > cad.stop_speed:
                        stopped += 1  # not at rest yet: one more own step (Cadence.stop_steps)
                        at_end = False
            if at_end:
                phase, t_phase, stand_from = "stand", t, com.copy()
                stand_v[:] = com_velocity()
                stand_v[2] = 0.0
                osc.g = stand_gains(cad)
                if cad.stand_cop_w is not None:
                    osc.set_cop_w(cad.stand_cop_w)
                st = {"left": 1.0, "right": 1.0}
            elif s >= 1.0:
                stance, swing_foot = swing_foot, stance
                sp_st = d.site_xpos[sole_site[stance]]
                stance_fh = Foothold((float(sp_st[0]), float(sp_st[1]), terrain.height_at(sp_st[0], sp_st[1])),
                                     yaw_ref, stance, t, math.inf)
                phase, t_phase = "ss", t
                sw_start = d.site_xpos[sole_site[swing_foot]].copy()
                sw_yaw0 = _site_yaw(d, sole_site[swing_foot])
                sw_target = sw_h = None
                begin_step(t, swing_foot)
                st = {stance: 1.0, swing_foot: 0.0}
        ref = {"com": ref_com, "com_vel": ref_vel, "com_acc": zero3, "yaw": yaw_ref,
               "yaw_rate": yaw_rate if phase != "settle" else 0.0, "stance": st, "swing": sw, "touching": touching}
        u = osc.solve(d, ref)
        if trace is not None:
            trace(t, d, osc, ref, u)
        d.ctrl[:] = u
        mujoco.mj_step2(m, d)
        ticks += 1
        if (np.abs(u) >= sat_lim).any():
            sat += 1
        com = d.subtree_com[pelvis]
        if t >= t0:
            e = com - psp_c
            sq_err += float(e @ e)
            n_err += 1
            yaw_p = math.atan2(d.xmat[pelvis][3], d.xmat[pelvis][0])
            head_max = max(head_max, abs(math.remainder(yaw_p - yaw_ref, 2 * math.pi)))
        apex_of = (((stance_fh.foot, stance_fh.touchdown), stance_fh),) \
            if t >= t0 and phase == "ss" and stance_fh is not None else ()
        safety_tick(log, d, t, com, psp_c, apex_of, com_velocity)
        if progress is not None and ticks % 2000 == 0:
            progress(min(max(t - t0, 0.0), t_end - t0), t_end - t0)
        if log.fall is not None:
            break
    wall = time.perf_counter() - started
    sim_time = (step + 1) * dt
    # each planned foothold against the same foot's touch-down nearest to it within one psp
    # step of its planned time (the cadence walker takes about three steps per psp step)
    errs = []
    for f in FEET:
        for k, fh in enumerate(seqs[f]):
            if k == 0:
                continue
            if cad.keyframes:  # the own step scheduled onto this foothold
                cands = [td for td in touchdowns if td.get("psp") == [f, k]]
            else:
                cands = [td for td in touchdowns if td["foot"] == f and abs(td["time"] - fh.touchdown) <= 1.5]
            if cands:
                errs.append(min(math.hypot(td["actual"][0] - fh.position[0], td["actual"][1] - fh.position[1])
                                for td in cands))
            else:
                errs.append(math.inf)
    finite = [e for e in errs if math.isfinite(e)]
    checked, violations, details = physical_criteria(log.apex, seqs, math.sqrt(G / cad.H))
    walked = log.fall is None and t >= t_end
    metrics = {
        "gait": "keyframe" if cad.keyframes else "cadence",
        "falls": 0 if log.fall is None else 1,
        "fall": log.fall,
        "completed": bool(walked and len(finite) == len(errs)),
        "steps_planned": len(errs),
        "steps_taken": len(touchdowns),
        "foothold_error_mean": float(np.mean(finite)) if finite else 0.0,
        "foothold_error_max": float(np.max(finite)) if finite else 0.0,
        "footholds_unmatched": len(errs) - len(finite),
        "foothold_correction_max": (max((td["correction_norm"] for td in touchdowns if td.get("psp")),
                                        default=0.0) if cad.keyframes else None),
        "foothold_correction_bound": cad.psp_bound if cad.keyframes else None,
        # keyframe steps whose psp foothold lay more than the bound inside the no-crossing line
        "keyframes_released": sum("released" in td for td in touchdowns) if cad.keyframes else None,
        # ... of which released because the next step's own foothold was predicted out of the
        # step limits (Cadence.release_next)
        "keyframes_released_next": (sum(td.get("release_reason") == "next" for td in touchdowns)
                                    if cad.keyframes else None),
        "late_touchdowns": sum(td["late"] for td in touchdowns),
        # steps whose ALIP foothold the step-width limits clipped (min_width, max_width), and
        # the reach limits (max_ahead, max_behind): in steady walking neither should be active
        "width_clips": sum(("wide" in td["clip"]) or ("narrow" in td["clip"]) for td in touchdowns),
        "reach_clips": sum(("ahead" in td["clip"]) or ("behind" in td["clip"]) for td in touchdowns),
        "com_rms_error": math.sqrt(sq_err / n_err) if n_err else 0.0,
        "heading_error_max": head_max,
        "torque_saturation": sat / max(ticks, 1),
        "realtime_factor": sim_time / wall if wall > 0 else 0.0,
        "wall_s": wall,
        "sim_time_s": sim_time,
        "assist": "none",
        "push": None if push is None else {"start": push.start, "duration": push.duration, "force": list(push.force)},
        "collisions": len(set(log.collisions)),
        "non_foot_contacts": log.non_foot,
        "qp_failures": osc.failures,
        "criteria_violations": violations,
        "criteria_violation_details": details[:10],
        "checked": checked,
        "control_rate_hz": 1.0 / (dt * every),
    }
    return PhysicsRun(metrics, *log.frames(), touchdowns)

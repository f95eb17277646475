"""Every gain, weight and timing constant of the physics controller, in one place.

What the operational-space QP (``sim/physics/osc.py``) tracks, one row group each, with the
desired acceleration ``a* = a_ff + kp (y* - y) + kd (v* - v)``:

=================  ======  ===========================================================  ==========
task               rows    target                                                       weight
=================  ======  ===========================================================  ==========
CoM                3       reference.py's CoM (heading frame: sagittal, lateral, up)     com_w
pelvis             3       upright, yaw = the plan's torso heading, yaw rate            pelvis_w
stance contact     3/point zero acceleration of the two ends of each stance foot        contact_w
                           (a stance foot that lifted off: back where it stood down)
swing foot         3       sole point on walker.swing_curve to the corrected foothold   swing_w
swing toe/yaw      3       sole frame flat, yawed to the foothold's yaw                 swing_rot_w
posture            10      the ``home`` keyframe's motor joints (regularisation)        posture_w
=================  ======  ===========================================================  ==========

The shin and heel springs are rigid in the controller's model and the four loop closures are
exact there (constrained dynamics; MuJoCo itself keeps the springs and soft loops).  Contact
forces lie in friction pyramids of coefficient ``mu`` (inside the scene's friction 1.0).
Besides the tasks, the QP's cost regularises the motor commands and contact forces (``u_reg``,
``f_reg``, their changes ``du_w``, ``df_w``) and, with ``cop_w``, each foot's toe-heel normal
force difference: the centre of pressure mid-foot, the pivot ALIP foot placement assumes.

The same structure (one QP over accelerations, torques and contact forces; CoM height, pelvis,
swing foot and toe tracked; springs rigid) is the one DAIRLab published for Cassie (dairlib's
OSC walking controller); the numbers below are ours, chosen for this model and psp's plans.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Gains:
    # control
    control_every: int = 2          # MuJoCo steps per QP (0.5 ms steps -> 1 kHz control)
    mu: float = 0.6                 # friction pyramid coefficient of the controller
    fz_max: float = 800.0           # [N] per contact point
    fz_min: float = 15.0            # [N] per point of a loaded stance foot (keeps double support loaded)
    # [N] per loaded stance foot, its two points together (0: off): a floor that keeps a foot
    # loaded without holding the centre of pressure off either end of it (session 12, the stand)
    fz_min_foot: float = 0.0
    fz_rate: float = 4.0            # [N] per tick: the fastest a loaded contact point is unloaded
    touch_gap: float = 0.004        # [m] a sole this close to the terrain counts as touching
    press_acc: float = 2.0          # [m/s^2] a stance foot not touching is driven down
    # CoM task
    com_margin: float = 0.035       # [m] the CoM reference stays this far inside the feet's lines
    ds_margin: float = 0.06         # [m] in double support the CoM reference stays this far inside
    apex_orbit: bool = False        # single support: the LIP orbit with its apex at mid-swing (not psp's touch-down state)
    ds_direct: bool = False         # double support: one quintic between the single supports (not psp + correction)
    com_blend: float = 0.8          # [s] its corrections decay within this in a long double support
    com_w: tuple = (20.0, 20.0, 40.0)
    com_w_single: tuple = (100.0, 10.0, 100.0)   # (sagittal, lateral, up) in the heading frame
    com_kp: tuple = (30.0, 30.0, 50.0)
    com_kd: tuple = (8.0, 8.0, 10.0)
    # pelvis orientation (roll, pitch, yaw about world axes)
    pelvis_w: tuple = (10.0, 10.0, 2.0)
    pelvis_kp: tuple = (80.0, 80.0, 40.0)
    pelvis_kd: tuple = (12.0, 12.0, 8.0)
    # stance contacts: zero point acceleration (soft, large weight), damping of slip
    contact_w: float = 500.0
    contact_kd: float = 20.0
    contact_kp: float = 100.0       # [1/s^2] a stance foot's contact points held where they stood down
    # swing foot
    swing_w: float = 10.0
    swing_kp: float = 250.0
    swing_kd: float = 25.0
    swing_rot_w: float = 10.0
    swing_rot_kp: float = 200.0
    swing_rot_kd: float = 20.0
    # the swing feedback on the rigid model's sole: the springs' deflection and rates removed to
    # first order (their Jacobian columns), as the controller's model has them rigid (False: the
    # measured sole, springs included, as before)
    swing_rigid: bool = False
    # posture of the motor joints
    posture_w: float = 0.05
    posture_kp: float = 50.0
    posture_kd: float = 10.0
    # regularisation of the QP's variables (motor ctrl, contact forces)
    u_reg: float = 1e-3
    f_reg: float = 1e-5
    cop_w: float = 0.0            # (fz_toe - fz_heel)^2 per foot [1/N^2]: the CoP kept mid-foot
    use_bias: bool = False        # dJ/dt qd terms from the change of the Jacobians over a tick
    df_w: float = 1e-3            # contact-force smoothing |f - f_prev|^2 [1/N^2]
    du_w: float = 1.0             # input smoothing |u - u_prev|^2
    # gait timing
    swing_time: float = 0.40        # [s] a foot lifts off at most this long before its planned touchdown
    min_swing_time: float = 0.25    # [s] and at least this long (a planned shorter swing is kept)
    unload_time: float = 0.08       # [s] the leaving foot's normal force ramps to 0 before lift-off
    load_time: float = 0.06         # [s] a landed foot's normal-force bound ramps up over this...
    load_floor: float = 0.2         # ...from this fraction (gradual weight transfer)
    swing_clearance: float = 0.08   # [m] apex above the highest terrain under the swing path
    swing_rise: float = 0.35        # fraction of the swing spent rising (and lowering)
    swing_travel: tuple = (0.15, 0.85)  # fractions of the swing between which the foot travels
    late_touchdown: float = 0.12    # [s] a foot not yet down at its planned time keeps lowering this long
    # foot placement (ALIP/DCM correction of the planned foothold, bounded)
    placement: bool = True
    placement_model: str = "dcm"    # "dcm": capture point (walker.placement); "alip": sim/physics/alip.py
    placement_bound: float = 0.06   # [m] largest horizontal correction of a planned foothold
    placement_freeze: float = 0.10  # [s] before touchdown the target stops moving
    placement_gain: tuple = (0.0, 0.5)  # (sagittal, lateral) gains of the capture-point correction
    apex_next: float = 0.08         # [m] the CoM's least lateral distance from the next foot's line
    step_widen: float = 0.03        # [m] each foothold moved this far outwards (wider steps)
    step_lead: float = 0.04         # [m] and this far forwards (a step ahead of the other foot)
    vel_filter: float = 0.03        # [s] time constant of the CoM velocity filter placement reads

"""psp: the phase-space planner of Sections II-III of the paper.

Reduced-order model (prismatic inverted pendulum, psp.pendulum), balancing safety criteria
(psp.criteria), the keyframe transition map and its viability (psp.transition,
psp.viability), the keyframe policy (psp.policy), world-frame trajectories
(psp.trajectory) and the viability-derived spec fragment (psp.emit).  Imports nothing of
ours; see docs/psp.md.  Submodules are imported on demand (``import psp.policy``).
"""

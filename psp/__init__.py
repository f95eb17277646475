"""psp: the phase-space planner of Sections II-III of the paper.

Reduced-order model (prismatic inverted pendulum), balancing safety criteria,
keyframe transition viability and the keyframe policy. Imports nothing of ours.
"""

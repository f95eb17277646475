"""sim: the hierarchical executor and the MuJoCo Cassie world.

Uses the compiler's automaton reader and ``psp``; nothing imports ``sim``.
"""

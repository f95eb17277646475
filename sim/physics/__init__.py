"""Cassie under MuJoCo physics (issue 12): an operational-space QP controller (``osc``), its
gains in one place (``gains``), the walking loop and its measurements (``walker``) and the test
scenarios (``scenarios``)."""

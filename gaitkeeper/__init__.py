"""gaitkeeper: mission specifications to provably safe walking plans.

This package holds only the command-line dispatcher; the work is done by the
``compiler``, ``psp`` and ``sim`` packages and the ``slugs/`` synthesizer.
"""

__version__ = "0.1.0"

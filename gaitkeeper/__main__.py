"""Allow ``python -m gaitkeeper``."""

import sys

from gaitkeeper.cli import main

sys.exit(main())

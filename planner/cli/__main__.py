"""``python -m planner.cli``: the ``rearrange`` command."""

import sys

from . import main

sys.exit(main())

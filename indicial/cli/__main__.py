"""``python -m indicial.cli``: the console script."""

import sys

from .entry import main

sys.exit(main())

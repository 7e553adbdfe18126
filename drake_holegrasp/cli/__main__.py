"""``python -m drake_holegrasp.cli``: the holegrasp command."""

import sys

from . import main

sys.exit(main())

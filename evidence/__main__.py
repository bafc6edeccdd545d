"""python3 -m evidence: the evidence run (see run.py)."""

import sys

from .run import main

sys.exit(main())

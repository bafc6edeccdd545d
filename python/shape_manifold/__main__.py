"""`python3 -m shape_manifold`: see shape_manifold.cli."""

import sys

from .cli import main

sys.exit(main())

"""`python3 -m shape_manifold`: see shape_manifold.cli."""

import sys

from shape_manifold.cli import main

sys.exit(main())

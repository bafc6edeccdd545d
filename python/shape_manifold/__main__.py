"""`python3 -m shape_manifold`: see shape_manifold.cli."""

from .cli import exit_with, main

exit_with(main())

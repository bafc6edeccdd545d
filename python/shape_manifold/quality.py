"""The reconstruction mode a bake gets when the user leaves the choice to the tool.

Accurate mode (Levenberg-Marquardt on the shell energy after the fast solve) costs seconds a frame from a
few thousand vertices on and grows faster than linearly (the README's figures), and on captured motion
it brings the frames no closer to the true in-betweens than fast mode does: it lowers the energy against
the blended features, which no real pose matches exactly. So automatic mode keeps it for small meshes,
where it is cheap and removes the fast solve's small length errors, and uses fast mode, the live
preview's solver, above.
"""

from ._native import ReconstructionMode

ACCURATE_VERTEX_LIMIT = 2_000
"""Meshes with at most this many vertices are baked in accurate mode by automatic choice."""


def automatic_mode(vertex_count: int) -> ReconstructionMode:
    """ReconstructionMode.Accurate for at most ACCURATE_VERTEX_LIMIT vertices, Fast above.

    Raises ValueError for a negative vertex count.
    """
    if vertex_count < 0:
        raise ValueError(f"vertex_count must be >= 0, got {vertex_count}")
    return ReconstructionMode.Accurate if vertex_count <= ACCURATE_VERTEX_LIMIT else ReconstructionMode.Fast


def reconstruction_mode(choice: str, vertex_count: int) -> ReconstructionMode:
    """The mode for a user's choice 'auto', 'accurate' or 'fast' (any letter case): auto is automatic_mode().

    Raises ValueError for another choice or a negative vertex count.
    """
    chosen = {"accurate": ReconstructionMode.Accurate, "fast": ReconstructionMode.Fast}
    key = choice.lower()
    if key == "auto":
        return automatic_mode(vertex_count)
    if key not in chosen:
        raise ValueError(f"reconstruction mode must be 'auto', 'accurate' or 'fast', got {choice!r}")
    return chosen[key]

"""The reconstruction mode for a user's choice: automatic (the default of bakes and of the command
line), accurate or fast.

Automatic is fast mode, at every size. Accurate mode (Levenberg-Marquardt on the shell energy after the
fast solve) lowers each frame's energy against its blended features, but those contradict each other in
every blend of real poses, so the energy has minima close together, and along an animation patches of
the mesh snap from one to another between frames, far more often than fast mode's motion jumps (the
README's figures: sweeps between consecutive poses of decimated pose sets). It also costs seconds a
frame from a few thousand vertices on, and brings captured motion no closer to its true frames.
Accurate stays a choice for stills and for frames that are checked one by one.
"""

from ._native import ReconstructionMode

_CHOICES = {"auto": ReconstructionMode.Fast, "accurate": ReconstructionMode.Accurate, "fast": ReconstructionMode.Fast}


def reconstruction_mode(choice: str) -> ReconstructionMode:
    """The mode for a user's choice 'auto', 'accurate' or 'fast' (any letter case); auto is fast mode.

    Raises ValueError for another choice.
    """
    key = choice.lower()
    if key not in _CHOICES:
        raise ValueError(f"reconstruction mode must be 'auto', 'accurate' or 'fast', got {choice!r}")
    return _CHOICES[key]

"""The core names keyframes by their row (`keyframes 2 and 5 have the same feature vector`); the command line
and the add-on know their names (files, shape keys). named_keyframes() says the names instead."""

import re

# Phrases of the core's messages that name keyframes by row (the rows as groups), and how each reads with
# names; the longer phrases first, as the alternation takes the first that matches.
_PHRASES = (
    (r"keyframes (\d+) and (\d+)", "keyframes {0} and {1}"),
    (r"keyframes row (\d+)", "keyframe {0}"),
    (r"keyframe_points row (\d+)", "the domain point of keyframe {0}"),
    (r"points (\d+) and (\d+)", "the domain points of keyframes {0} and {1}"),
    (r"keyframe (\d+)", "keyframe {0}"),
    (r"pose (\d+)", "keyframe {0}"),
)
_PATTERN = re.compile(r"\b(?:" + "|".join(f"(?P<p{i}>{text})" for i, (text, _) in enumerate(_PHRASES)) + r")\b")


def named_keyframes(message, names):
    """`message` of the core about keyframes (building a ShapeManifold of them, a KeyframeSequence over
    them) with each keyframe row replaced by its name from `names` (rows out of range stay numbers). One
    pass: a name that itself reads like a phrase ('pose 2') is never read again."""
    def name(row):
        index = int(row)
        return repr(names[index]) if 0 <= index < len(names) else row

    def replace(match):
        index = next(i for i in range(len(_PHRASES)) if match.group(f"p{i}") is not None)
        rows = re.findall(r"\d+", match.group(f"p{index}"))
        return _PHRASES[index][1].format(*map(name, rows))

    return _PATTERN.sub(replace, message)

"""The core names keyframes by their row (`keyframes 2 and 5 have the same feature vector`); the command line
and the add-on know their names (files, shape keys). named_keyframes() says the names instead."""

import re

# Phrases of the core's messages that name keyframes by row, and how each reads with names.
_PHRASES = (
    (re.compile(r"\bkeyframes (\d+) and (\d+)\b"), "keyframes {0} and {1}"),
    (re.compile(r"\bkeyframes row (\d+)\b"), "keyframe {0}"),
    (re.compile(r"\bkeyframe_points row (\d+)\b"), "the domain point of keyframe {0}"),
    (re.compile(r"\bpoints (\d+) and (\d+)\b"), "the domain points of keyframes {0} and {1}"),
    (re.compile(r"\bkeyframe (\d+)\b"), "keyframe {0}"),
    (re.compile(r"\bpose (\d+)\b"), "keyframe {0}"),
)


def named_keyframes(message, names):
    """`message` of the core about keyframes (building a ShapeManifold of them, a KeyframeSequence over
    them) with each keyframe row replaced by its name from `names` (rows out of range stay numbers)."""
    def name(row):
        index = int(row)
        return repr(names[index]) if 0 <= index < len(names) else row

    for pattern, phrase in _PHRASES:
        message = pattern.sub(lambda match: phrase.format(*map(name, match.groups())), message)
    return message

"""The frames of a path, in one place for the command line, the add-on and scripts, so that the same
keys, order and settings give the same frames everywhere.

Two kinds of path:
  a keyframe sequence  keys visited in order (KeyframeSequence): frames blend only the two keys around
                       them and their neighbours in the sequence, and what two consecutive keys agree on
                       stays still between them; drawn in the domain as sum_j c_j p_j
  a domain path        an InterpolatingSpline through 2D points: frames blend whatever the Loop surface
                       gives where the curve passes (paper section 4.3.1)
"""

import math

import numpy as np

from ._native import KeyframeSequence, PathSpacing, ease_path_ends

DRAWN_STEPS_PER_SEGMENT = 24
"""Points per segment of a path's drawing in the domain."""


class PathFrames:
    """The frames of a path: (m, n) weights over the keyframes (what places each frame, and what the
    domain picture and the key checks read), (m, 2) domain points, how many of them lie outside the
    domain, and for a KeyframeSequence the (m,) parameters its frames are blended at
    (ShapeManifold.sample_sequence(), which keeps still what two consecutive keys agree on)."""

    def __init__(self, weights, points, outside=0, sequence=None, parameters=None):
        self.weights = np.asarray(weights, dtype=np.float64)
        self.points = np.asarray(points, dtype=np.float64)
        self.outside = outside
        self.sequence = sequence
        self.parameters = None if parameters is None else np.asarray(parameters, dtype=np.float64)

    def __len__(self):
        return len(self.weights)

    def solve(self, manifold, begin=0, end=None, threads=0, cancellation=None):
        """(positions (k, #V, 3), reports) of frames begin .. end - 1 with the manifold's reconstruction; a
        Cancellation requested meanwhile (from another thread) stops it within a frame or an accurate
        iteration, raising Cancelled."""
        if self.sequence is not None:
            return manifold.sample_sequence(self.sequence, self.parameters[begin:end], threads, cancellation)
        return manifold.sample_weights(self.weights[begin:end], threads, cancellation)


def sequence_parameters(manifold, sequence, frames=None, frames_per_segment=None, spacing=PathSpacing.Parameter,
                        ease_ends=False, every_frame=False):
    """(m,) parameters of a KeyframeSequence's frames: one at every whole frame of its key_times
    (every_frame, whole_frames()), frames_per_segment equal steps a segment (each key is then exactly a
    frame), or `frames` frames spaced by `spacing`; ease_ends: an open sequence starts and stops at rest
    (eased(); a closed one loops and has no ends). Raises ValueError as the core does."""
    if every_frame:
        parameters = whole_frames(sequence)
    elif frames_per_segment:
        parameters = sequence.parameters_per_segment(frames_per_segment)
    else:
        parameters = manifold.sequence_parameters(sequence, frames, spacing)
    return eased(parameters, sequence, ease_ends)


def played_sequence(manifold, sequence, even_speed=None):
    """The KeyframeSequence as the command line and the add-on play it: its speed evened out through its keys
    (ShapeManifold.even_speed) when even_speed is True, left as it is when False, and by default (None) evened
    out when it is closed: a cycle (a gallop, a walk) keeps moving through its keys, where its own weights
    slow it at every key, while an open sequence of distinct poses eases through them."""
    evened = sequence.closed if even_speed is None else even_speed
    return manifold.even_speed(sequence) if evened else sequence


def whole_frame_count(key_times, closed):
    """Number of whole frames from the first of `key_times` (increasing, in frames): open, up to the last;
    closed, up to the last before the last time, when the cycle is back at its first key."""
    span = key_times[-1] - key_times[0]
    return int(math.ceil(span - 1e-9)) if closed else int(math.floor(span + 1e-9)) + 1


def whole_frames(sequence):
    """(m,) parameters of a KeyframeSequence at every whole frame from its first key's time (key_times[0]):
    open, up to its last key's; closed, up to the last before it is back at its first. A key at a whole
    number of frames from the first is exactly a frame."""
    times = np.asarray(sequence.key_times)
    count = whole_frame_count(times, sequence.closed)
    return sequence.parameters_at_times(np.minimum(times[0] + np.arange(count), times[-1]))


def sequence_weights(manifold, sequence, frames=None, frames_per_segment=None, spacing=PathSpacing.Parameter,
                     ease_ends=False, every_frame=False):
    """(m, n) weights of a KeyframeSequence's frames, counted as sequence_parameters() counts them."""
    return sequence.weights_along(sequence_parameters(manifold, sequence, frames, frames_per_segment, spacing,
                                                      ease_ends, every_frame))


def path_samples(manifold, spline, frames=None, frames_per_segment=None, spacing=PathSpacing.Parameter,
                 ease_ends=False):
    """(m, 2) domain points of a domain path's frames, as sequence_weights() counts them."""
    if frames_per_segment and not (ease_ends and not spline.closed):
        return np.asarray(spline.sample_per_segment(frames_per_segment))
    if frames_per_segment:   # as sample_per_segment() places them
        parameters = [segment + step / frames_per_segment for segment in range(spline.segment_count)
                      for step in range(frames_per_segment)] + [spline.segment_count]
    else:
        parameters = manifold.path_parameters(spline, frames, spacing)
    parameters = eased(parameters, spline, ease_ends)
    return np.array([spline.evaluate(parameter) for parameter in parameters]).reshape(-1, 2)


def eased(parameters, path, ease_ends=False):
    """(m,) `parameters` of an open path's frames retimed by ease_path_ends() when ease_ends (its motion
    starts and stops at rest, every key on its frame); a closed path's, or with ease_ends off, as they are."""
    parameters = np.asarray(parameters, dtype=np.float64)
    if not ease_ends or path.closed or path.segment_count < 1:
        return parameters
    return np.asarray(ease_path_ends(parameters, path.segment_count))


def sequence_curve(manifold, sequence, steps_per_segment=DRAWN_STEPS_PER_SEGMENT):
    """(k, 2) drawing of a sequence in the domain: sum_j c_j(s) p_j over the keyframe points p_j, closed
    sequences ending where they start."""
    parameters = np.linspace(0.0, sequence.segment_count, sequence.segment_count * steps_per_segment + 1)
    return sequence.weights_along(parameters) @ np.asarray(manifold.keyframe_points)


def path_curve(spline, steps_per_segment=DRAWN_STEPS_PER_SEGMENT):
    """(k, 2) drawing of a domain path (a closed one stops one step short of its start)."""
    return np.asarray(spline.sample(steps_per_segment * max(spline.segment_count, 1) + 1))


def point_weights(manifold, points):
    """(m, n) weights over the keyframes of (m, 2) domain points (outside points: their outline point's)."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    return np.array([manifold.weights_at(point) for point in points]).reshape(len(points), manifold.keyframe_count)


def frames_of(manifold, path, frames=None, frames_per_segment=None, spacing=PathSpacing.Parameter, ease_ends=False,
              every_frame=False):
    """PathFrames of a KeyframeSequence (its points are sum_j c_j p_j, never located; every_frame: one at
    every whole frame of its key_times) or of a domain InterpolatingSpline; ease_ends: an open path's frames
    start and stop at rest (eased()). Raises ValueError for every_frame with a spline, which has no key times."""
    count = {"frames": frames, "frames_per_segment": frames_per_segment, "spacing": spacing, "ease_ends": ease_ends}
    if isinstance(path, KeyframeSequence):
        parameters = sequence_parameters(manifold, path, **count, every_frame=every_frame)
        # The weights blended as the frames are (the whole vector one group): a hold's stand at its key.
        weights = path.blend_along(parameters, np.eye(manifold.keyframe_count), manifold.keyframe_count)
        return PathFrames(weights, weights @ np.asarray(manifold.keyframe_points), 0, path, parameters)
    if every_frame:
        raise ValueError("frames at every whole frame need a keyframe sequence, whose keys have times; a domain "
                         "path has none")
    points = path_samples(manifold, path, **count)
    return PathFrames(point_weights(manifold, points), points, samples_outside(manifold, points))


def keys_between_frames(sequence, weights):
    """Keyframe indices of a KeyframeSequence's order (each once, in order) that no frame of (m, n) weights
    shows: no row has weight 1 on them (a frame count or spacing that puts them between frames)."""
    on_frame = np.isclose(np.asarray(weights), 1.0, rtol=0.0, atol=1e-12).any(axis=0)
    return list(dict.fromkeys(key for key in sequence.order if not on_frame[key]))


def drawing(manifold, path):
    """(k, 2) drawing in the domain of a KeyframeSequence or an InterpolatingSpline."""
    return sequence_curve(manifold, path) if isinstance(path, KeyframeSequence) else path_curve(path)


def samples_outside(manifold, points):
    """How many (m, 2) domain points lie outside the domain (their shape is the nearest outline point's)."""
    return sum(not manifold.domain.locate(point).inside for point in np.asarray(points, dtype=np.float64))

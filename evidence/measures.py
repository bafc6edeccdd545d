"""Quality measures of an animated mesh sequence against its keyframes (paper section 5.4), pure numpy.

Shapes: a sequence is (F, #V, 3) frames; keyframes are (K, #V, 3) poses in the order the sequence
visits them, and key_frames (K,) the frame index of each, strictly increasing from 0 to F - 1. A closed
sequence (closed=True, a cycle such as a gallop) loops: frame 0 follows frame F - 1, so its last key
frame is below F - 1, the segment after the last key runs back to the first, and every frame has two
neighbours (cycle_padded() extends it for the measures that look across the seam). Lengths
are in the meshes' units; every "relative" figure is a fraction (0.01 is 1 %), and distances are given
over a length scale `diagonal` (normally the bounding-box diagonal of all keyframes) so that figures of
different meshes compare. Bad input raises ValueError naming the argument.
"""

import numpy as np


def _positions(name, array, leading):
    """array as float64 with `leading` dimensions before a last axis of 3; ValueError otherwise."""
    array = np.asarray(array, dtype=np.float64)
    if array.ndim != leading + 1 or array.shape[-1] != 3:
        raise ValueError(f"{name} must have shape {'(' + ', '.join(['n'] * leading)}, 3), got {array.shape}")
    if not np.isfinite(array).all():
        raise ValueError(f"{name} holds NaN or infinite coordinates")
    return array


def _indices(name, array, columns, vertex_count):
    """array as an (n, columns) integer array of vertex indices in [0, vertex_count)."""
    array = np.asarray(array)
    if array.ndim != 2 or array.shape[1] != columns or not np.issubdtype(array.dtype, np.integer):
        raise ValueError(f"{name} must be an (n, {columns}) integer array, got {array.dtype} {array.shape}")
    if array.size and (array.min() < 0 or array.max() >= vertex_count):
        raise ValueError(f"{name} holds a vertex index outside [0, {vertex_count})")
    return array


def _positive(name, value):
    if not (np.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a positive length, got {value}")
    return float(value)


def check_key_frames(key_frames, frame_count, closed=False):
    """(K,) int array of key_frames, checked: at least 2, strictly increasing, first 0, last frame_count - 1
    (closed: last below frame_count, the step after it wraps to frame 0)."""
    key_frames = np.asarray(key_frames)
    if key_frames.ndim != 1 or len(key_frames) < 2 or not np.issubdtype(key_frames.dtype, np.integer):
        raise ValueError(f"key_frames must be a 1-D integer array of at least 2 frames, got {key_frames!r}")
    last_ok = key_frames[-1] < frame_count if closed else key_frames[-1] == frame_count - 1
    if key_frames[0] != 0 or not last_ok or np.any(np.diff(key_frames) <= 0):
        end = f"below {frame_count}" if closed else f"the last frame {frame_count - 1}"
        raise ValueError(f"key_frames must increase strictly from 0 to {end}, got {key_frames.tolist()}")
    return key_frames.astype(np.int64)


def cycle_padded(values, before=0, after=1):
    """(before + F + after, ...) rows of a closed sequence's (F, ...) values continued round the cycle:
    its last `before` rows in front, its first `after` rows behind (after=1: it ends where it began)."""
    values = np.asarray(values)
    if not 0 <= before <= len(values) or not 0 <= after <= len(values):
        raise ValueError(f"before ({before}) and after ({after}) must be in [0, {len(values)}] rows")
    return np.concatenate([values[len(values) - before:], values, values[:after]])


def _checked_keys(frames, keyframes, key_frames, closed):
    """(frames (F, #V, 3), keyframes (K, #V, 3), key_frames (K,)) as float64 and int64, checked against
    each other; ValueError naming the argument that does not fit."""
    frames = _positions("frames", frames, 2)
    keyframes = _positions("keyframes", keyframes, 2)
    key_frames = check_key_frames(key_frames, len(frames), closed)
    if keyframes.shape != (len(key_frames),) + frames.shape[1:]:
        raise ValueError(f"keyframes {keyframes.shape} must be one (#V, 3) pose per key frame "
                         f"({len(key_frames)}) of frames {frames.shape}")
    return frames, keyframes, key_frames


def _unrolled(frames, keyframes, key_frames, closed):
    """_checked_keys(), made an open sequence: a closed one gets its frame 0 again at the end, showing
    its first keyframe again at key frame F, so that its last step runs back to the start (callers drop
    the results of that extra frame); an open one stays as given."""
    frames, keyframes, key_frames = _checked_keys(frames, keyframes, key_frames, closed)
    if not closed:
        return frames, keyframes, key_frames
    return cycle_padded(frames), cycle_padded(keyframes), np.append(key_frames, len(frames))


def interpolate_between_keys(key_values, key_frames, period=None):
    """(F, ...) values linearly interpolated frame by frame between the (K, ...) values at key_frames.

    Frame t between key frames a < b gets (1 - s) v_a + s v_b with s = (t - a) / (b - a); F is
    key_frames[-1] + 1. With a period the values loop over F = period frames: after the last key they
    run back to the first, reached again at frame `period`. Raises ValueError if key_values and
    key_frames disagree in length or the key frames do not fit.
    """
    key_values = np.asarray(key_values, dtype=np.float64)
    closed = period is not None
    frame_count = int(period) if closed else int(np.asarray(key_frames)[-1]) + 1
    key_frames = check_key_frames(key_frames, frame_count, closed)
    if len(key_values) != len(key_frames):
        raise ValueError(f"{len(key_values)} key values for {len(key_frames)} key frames")
    if closed:
        key_values, key_frames = cycle_padded(key_values), np.append(key_frames, frame_count)
    frames = np.arange(frame_count)
    segment = np.clip(np.searchsorted(key_frames, frames, side="right") - 1, 0, len(key_frames) - 2)
    s = (frames - key_frames[segment]) / (key_frames[segment + 1] - key_frames[segment])
    s = s.reshape((-1,) + (1,) * (key_values.ndim - 1))
    return (1.0 - s) * key_values[segment] + s * key_values[segment + 1]


def edge_lengths(positions, edges):
    """(..., E) lengths of the (E, 2) vertex-index edges in (..., #V, 3) positions (one pose or a stack)."""
    positions = np.asarray(positions, dtype=np.float64)
    if positions.ndim < 2 or positions.shape[-1] != 3:
        raise ValueError(f"positions must have shape (..., #V, 3), got {positions.shape}")
    edges = _indices("edges", edges, 2, positions.shape[-2])
    return np.linalg.norm(positions[..., edges[:, 0], :] - positions[..., edges[:, 1], :], axis=-1)


def length_deviation(frames, keyframes, key_frames, edges, closed=False):
    """Per-frame deviation of edge lengths from their linear change between keyframes (paper 5.4.1).

    For every edge, |l_t - l_lin| / l_lin, with l_lin the keyframes' lengths interpolated by the frame's
    position between the two keyframes around it (closed: the last key and the first after it). Returns
    (max (F,), mean (F,)) over edges, fractions. Raises ValueError on bad shapes, key frames or edges,
    or an edge of zero length in a keyframe.
    """
    count = len(_positions("frames", frames, 2))
    frames, keyframes, key_frames = _unrolled(frames, keyframes, key_frames, closed)
    key_lengths = edge_lengths(keyframes, edges)
    if np.any(key_lengths <= 0.0):
        raise ValueError("a keyframe has an edge of zero length: relative length deviation is undefined")
    linear = interpolate_between_keys(key_lengths, key_frames)[:count]
    deviation = np.abs(edge_lengths(frames[:count], edges) - linear) / linear
    return deviation.max(axis=1), deviation.mean(axis=1)


def second_differences(frames, diagonal, closed=False):
    """|x[t+1] - 2 x[t] + x[t-1]| / diagonal of every vertex trajectory: (F - 2, #V) for t = 1 .. F - 2
    (row t - 1 belongs to frame t), or closed (F, #V) for every frame t, frame F - 1 before frame 0 and
    frame 0 after frame F - 1.

    At a frame where the motion is only C0 (a keyframe of a piecewise blend) this is the jump of the
    one-sided first differences. Raises ValueError for fewer than 3 frames or a diagonal that is not a
    positive length.
    """
    frames = _positions("frames", frames, 2)
    if len(frames) < 3:
        raise ValueError(f"second differences need at least 3 frames, got {len(frames)}")
    diagonal = _positive("diagonal", diagonal)
    if closed:
        frames = cycle_padded(frames, before=1, after=1)
    return np.linalg.norm(frames[2:] - 2.0 * frames[1:-1] + frames[:-2], axis=2) / diagonal


def smoothness(frames, diagonal, closed=False):
    """Per-frame smoothness (paper 5.4.2): (mean (F,), max (F,)) over vertices of second_differences().

    Open, the first and last frames have no second difference: they hold NaN. Fractions of the diagonal.
    """
    differences = second_differences(frames, diagonal, closed)
    padding = 0 if closed else 1
    return tuple(np.pad(reduced, padding, constant_values=np.nan)
                 for reduced in (differences.mean(axis=1), differences.max(axis=1)))


def keyframe_jumps(frames, key_frames, diagonal, closed=False):
    """Largest vertex jump across each interior keyframe, over the diagonal: (K - 2,), or closed (K,)
    (every keyframe of a cycle is interior).

    The jump is the difference of the one-sided first differences, (x[t+1] - x[t]) - (x[t] - x[t-1]),
    at the key frames t: as large as the neighbouring frames' second differences for a smooth motion,
    much larger at a kink.
    """
    frames = _positions("frames", frames, 2)
    key_frames = check_key_frames(key_frames, len(frames), closed)
    largest = second_differences(frames, diagonal, closed).max(axis=1)
    return largest[key_frames] if closed else largest[key_frames[1:-1] - 1]


def keyframe_error(frames, keyframes, key_frames, diagonal, closed=False):
    """(K,) largest distance from each keyframe to the sequence's frame at its key frame, over the diagonal."""
    frames, keyframes, key_frames = _checked_keys(frames, keyframes, key_frames, closed)
    return np.linalg.norm(frames[key_frames] - keyframes, axis=2).max(axis=1) / _positive("diagonal", diagonal)


def is_closed(triangles):
    """Whether the (T, 3) triangles form closed surfaces: every edge in exactly two triangles, once each way."""
    triangles = np.asarray(triangles)
    if triangles.ndim != 2 or triangles.shape[1] != 3:
        raise ValueError(f"triangles must have shape (T, 3), got {triangles.shape}")
    directed = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]).astype(np.int64)
    if len(directed) == 0:
        return False
    stride = int(directed.max()) + 1
    forward = directed[:, 0] * stride + directed[:, 1]
    backward = directed[:, 1] * stride + directed[:, 0]
    return len(np.unique(forward)) == len(forward) and bool(np.isin(backward, forward).all())


def signed_volume(positions, triangles):
    """(...) enclosed volume of closed, consistently oriented (T, 3) triangles at (..., #V, 3) positions.

    Sum of the signed tetrahedra (origin, a, b, c) / 6: positive for outward orientation, in cubed
    length units. Raises ValueError if the triangles are not closed (the sum would depend on the origin).
    """
    positions = np.asarray(positions, dtype=np.float64)
    if positions.ndim < 2 or positions.shape[-1] != 3:
        raise ValueError(f"positions must have shape (..., #V, 3), got {positions.shape}")
    triangles = _indices("triangles", triangles, 3, positions.shape[-2])
    if not is_closed(triangles):
        raise ValueError("triangles do not form a closed surface: volume is undefined")
    a, b, c = (positions[..., triangles[:, k], :] for k in range(3))
    return np.einsum("...i,...i->...", a, np.cross(b, c)).sum(axis=-1) / 6.0


def volume_change(frames, keyframes, key_frames, triangles, closed=False):
    """(F,) |V_t - V_lin| / |V_lin|: each frame's volume against the keyframes' volumes interpolated
    linearly (closed: from the last key back to the first after it).

    Raises ValueError as signed_volume() and length_deviation(), or for a keyframe of zero volume.
    """
    count = len(_positions("frames", frames, 2))
    frames, keyframes, key_frames = _unrolled(frames, keyframes, key_frames, closed)
    key_volumes = signed_volume(keyframes, triangles)
    if np.any(key_volumes == 0.0):
        raise ValueError("a keyframe encloses zero volume: relative volume change is undefined")
    linear = interpolate_between_keys(key_volumes, key_frames)[:count]
    return np.abs(signed_volume(frames[:count], triangles) - linear) / np.abs(linear)


def ground_truth_distance(frames, truth, diagonal):
    """(max (F,), mean (F,), rms (F,)) over vertices of the distance between each vertex of frames and of
    the (F, #V, 3) true frames, over the diagonal. The sequence's RMS distance is sqrt(mean(rms ** 2))."""
    frames = _positions("frames", frames, 2)
    truth = _positions("truth", truth, 2)
    if truth.shape != frames.shape:
        raise ValueError(f"truth {truth.shape} must have the shape of frames {frames.shape}")
    distance = np.linalg.norm(frames - truth, axis=2) / _positive("diagonal", diagonal)
    return distance.max(axis=1), distance.mean(axis=1), np.sqrt(np.mean(distance**2, axis=1))

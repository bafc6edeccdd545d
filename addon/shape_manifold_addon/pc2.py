"""PC2 point caches (read by Blender's Mesh Cache modifier): header char[12] "POINTCACHE2\\0", int32
version 1, int32 vertex count, float32 start frame, float32 sampling, int32 frame count, then
little-endian float32 x, y, z per vertex per frame."""

import struct

import numpy as np

MAGIC = b"POINTCACHE2\0"
_HEADER = struct.Struct("<12siiffi")


def write(path, frames, start_frame=0.0, sampling=1.0):
    """Writes (m, #V, 3) frames to `path`."""
    frames = np.asarray(frames)
    if frames.ndim != 3 or frames.shape[2] != 3 or frames.shape[0] < 1:
        raise ValueError(f"frames must have shape (m, #V, 3) with m >= 1, got {frames.shape}")
    with open(path, "wb") as stream:
        stream.write(_HEADER.pack(MAGIC, 1, frames.shape[1], float(start_frame), float(sampling), frames.shape[0]))
        stream.write(np.ascontiguousarray(frames, dtype="<f4").tobytes())


def read(path):
    """(frames (m, #V, 3) float32, start_frame, sampling) of a PC2 file."""
    with open(path, "rb") as stream:
        header = stream.read(_HEADER.size)
        if len(header) != _HEADER.size:
            raise ValueError(f"{path}: too short for a PC2 header")
        magic, version, vertex_count, start, sampling, frame_count = _HEADER.unpack(header)
        if magic != MAGIC or version != 1:
            raise ValueError(f"{path}: not a PC2 file (magic {magic!r}, version {version})")
        data = np.frombuffer(stream.read(), dtype="<f4")
    expected = frame_count * vertex_count * 3
    if data.size != expected:
        raise ValueError(f"{path}: {data.size} floats after the header, expected {expected}")
    return data.reshape(frame_count, vertex_count, 3), start, sampling

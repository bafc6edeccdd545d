"""Small separate pieces that ride on a surface, as a rig's eyelash cards ride on its face: how far they sink
into or float off it between keys, with ShapeManifoldOptions.carry_small_pieces and without.

    PYTHONPATH=.:python /usr/bin/python3 -m evidence.riding_pieces [--datasets PATH] [--cards N] [--keys K]

From face-poses (`_rest.obj`, then the first K - 1 poses in file-name order): N square cards (side 0.01, the
face's diagonal is 2.77) whose first corner sits 0.003 above a face vertex (chosen at random, seed 1), each
carried by its vertex, unturned, in every key. The keys in order, 8 frames a step (ShapeManifold.sample_sequence(),
fast mode). Printed per setting: the change over the frames of a card's distance to its vertex (the vertex
blend keeps it exactly), its median, 99th percentile and largest over the cards with the vertex of the
largest, the largest keyframe error, and the time per frame.
"""

import argparse
import pathlib
import time

import numpy as np

import shape_manifold as sm

from .run import DATASETS

GAP = 0.003
SIDE = 0.01
FRAMES_PER_STEP = 8


def with_cards(keys, corners, sizes, carriers, gap=GAP, side=SIDE):
    """(keys (n, #V + 4 #cards, 3), corners, sizes) with a square card above each carrier vertex."""
    vertex_count = keys.shape[1]
    square = side * np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=np.float64) + [0.0, 0.0, gap]
    cards = keys[:, carriers][:, :, None, :] + square[None, None]
    card_corners = vertex_count + np.arange(4 * len(carriers), dtype=np.int32)
    return (np.concatenate([keys, cards.reshape(len(keys), -1, 3)], axis=1), np.concatenate([corners, card_corners]),
            np.concatenate([sizes, np.full(len(carriers), 4, dtype=np.int32)]))


def gap_change(keys, corners, sizes, carriers, carry, frames_per_step=FRAMES_PER_STEP):
    """{"gap_change" (per card, the largest change over the frames of its distance to its vertex),
    "keyframe_error", "seconds_per_frame"} of the keys in order with cards (with_cards())."""
    vertex_count = keys.shape[1]
    carded, carded_corners, carded_sizes = with_cards(keys, corners, sizes, carriers)
    topology = sm.MeshTopology.from_polygons(carded.shape[1], carded_corners, carded_sizes)
    manifold = sm.ShapeManifold(topology, carded, sm.ShapeManifoldOptions(carry_small_pieces=carry))
    sequence = sm.KeyframeSequence(len(keys), list(range(len(keys))), False)
    parameters = sequence.parameters_per_segment(frames_per_step)
    started = time.perf_counter()
    frames, _ = manifold.sample_sequence(sequence, parameters)
    seconds = (time.perf_counter() - started) / len(parameters)
    roots = frames[:, vertex_count::4]
    gaps = np.linalg.norm(roots - frames[:, carriers], axis=2)
    rest = np.linalg.norm(carded[0, vertex_count::4] - carded[0, carriers], axis=1)
    error = max(float(np.abs(frames[frames_per_step * j] - carded[j]).max()) for j in range(len(keys)))
    return {"gap_change": np.abs(gaps - rest).max(axis=0), "keyframe_error": error, "seconds_per_frame": seconds}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--datasets", type=pathlib.Path, default=DATASETS, help=f"pose sets (default {DATASETS})")
    parser.add_argument("--cards", type=int, default=300, help="cards (default 300)")
    parser.add_argument("--keys", type=int, default=5, help="keys: the rest and the first keys - 1 poses (default 5)")
    args = parser.parse_args(argv)
    folder = args.datasets / "face-poses"
    if not folder.is_dir():
        raise SystemExit(f"no face-poses folder in {args.datasets}")
    files = sm.keyframe_files([folder])
    files = [f for f in files if f.stem == "_rest"] + [f for f in files if f.stem != "_rest"][:args.keys - 1]
    _, keys, corners, sizes = sm.read_keyframes(files)
    carriers = np.random.default_rng(1).choice(keys.shape[1], args.cards, replace=False)
    for carry in (True, False):
        result = gap_change(keys, corners, sizes, carriers, carry)
        change = result["gap_change"]
        print(f"carry_small_pieces={carry}: change of a card's distance to its vertex: median {np.median(change):.2e}, "
              f"99th percentile {np.percentile(change, 99):.2e}, largest {change.max():.2e} (vertex "
              f"{carriers[np.argmax(change)]}); keyframe error {result['keyframe_error']:.1e}, "
              f"{1000 * result['seconds_per_frame']:.0f} ms a frame")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

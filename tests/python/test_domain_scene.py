"""The description of a domain picture that the command line, the panel and the path editor draw."""

import numpy as np
import pytest

import procedural_meshes as pm
import shape_manifold as sm
from shape_manifold import domain_scene

SEGMENTS = 12


@pytest.fixture(scope="module")
def bar_manifold():
    """Six keyframes of a twisted bar."""
    topology = sm.MeshTopology.from_triangles(4 * (SEGMENTS + 1), pm.bar_triangles(SEGMENTS, True))
    return sm.ShapeManifold(topology, np.stack([pm.twisted_bar(SEGMENTS, d) for d in (0, 60, 120, 180, 240, 300)]))


def _manifold_layers(manifold, **parts):
    domain = manifold.domain
    names = [f"key {j}" for j in range(manifold.keyframe_count)]
    return domain_scene.domain_layers(domain.outline(), manifold.keyframe_points, names, manifold.control_triangles,
                                      tessellation=(domain.tessellation_points, domain.tessellation_triangles),
                                      **parts)


def test_layers_come_in_drawing_order_and_only_when_there_is_something_to_draw(bar_manifold):
    order = list(domain_scene.STYLES)
    bare = _manifold_layers(bar_manifold)
    assert [layer.name for layer in bare] == ["domain", "control_edges", "outline", "keyframes", "labels"]
    points = bar_manifold.keyframe_points
    full = _manifold_layers(bar_manifold, placed=[True] + [False] * (len(points) - 1), curve=points, closed=True,
                            path_points=points[:2], frame_points=points, marker=points[0])
    names = [layer.name for layer in full]
    assert names == sorted(names, key=order.index) and set(names) == set(order)
    assert all(layer.style is domain_scene.STYLES[layer.name] for layer in full)


def test_every_control_edge_is_drawn_once_and_keyframes_keep_their_place(bar_manifold):
    placed = [False, True, False, True, False, False]
    layers = {layer.name: layer for layer in _manifold_layers(bar_manifold, placed=placed)}
    triangles = np.asarray(bar_manifold.control_triangles)
    edges = {tuple(sorted((int(t[a]), int(t[b])))) for t in triangles for a, b in ((0, 1), (1, 2), (2, 0))}
    assert len(layers["control_edges"].geometry) == len(edges)
    points = bar_manifold.keyframe_points
    assert np.array_equal(layers["placed_keyframes"].geometry, points[[1, 3]])
    assert np.array_equal(layers["keyframes"].geometry, points[[0, 2, 4, 5]])
    labelled = np.array([point for _, point in layers["labels"].geometry])
    assert np.array_equal(labelled, points)


def test_long_names_are_shortened_to_the_label_length():
    short, long = "Basis", "A shape key with a very long name"
    assert domain_scene.label_text(short) == short
    shortened = domain_scene.label_text(long)
    assert len(shortened) == domain_scene.LABEL_LENGTH and shortened.endswith("~") and long.startswith(shortened[:-1])

"""MeshTopology through Python: construction from polygons and triangles, array properties and report."""

import gc

import numpy as np
import pytest

import procedural_meshes
import shape_manifold as sm


def directed_sides(triangles):
    """Set of directed sides (a, b) of the triangles."""
    return {(int(t[k]), int(t[(k + 1) % 3])) for t in triangles for k in range(3)}


def test_polygons_are_fan_triangulated(quad_torus, ngon_prism):
    for mesh in (quad_torus, ngon_prism):
        topology = mesh.topology()
        assert topology.triangle_count == int(np.sum(mesh.polygon_sizes - 2))
        starts = np.concatenate([[0], np.cumsum(mesh.polygon_sizes)[:-1]])
        for t, p in enumerate(topology.triangle_polygon):
            corners = set(mesh.corner_vertices[starts[p]:starts[p] + mesh.polygon_sizes[p]].tolist())
            assert set(topology.triangles[t].tolist()) <= corners
            assert mesh.corner_vertices[starts[p]] in topology.triangles[t]  # fans share the first corner


def test_from_triangles_matches_from_polygons(cloth):
    triangles = cloth.corner_vertices.reshape(-1, 3)
    by_triangles = sm.MeshTopology.from_triangles(len(cloth.positions), triangles)
    by_polygons = cloth.topology()
    np.testing.assert_array_equal(by_triangles.triangles, by_polygons.triangles)
    np.testing.assert_array_equal(by_triangles.edges, by_polygons.edges)


@pytest.mark.parametrize("dtype", [np.int64, np.int32, np.uint16, np.int8])
def test_any_integer_dtype_of_face_indices_works(cloth, dtype):
    triangles = cloth.corner_vertices.reshape(-1, 3)
    assert len(cloth.positions) <= np.iinfo(np.int8).max  # every dtype tried can index the cloth
    expected = sm.MeshTopology.from_triangles(len(cloth.positions), triangles)
    topology = sm.MeshTopology.from_triangles(len(cloth.positions), triangles.astype(dtype))
    np.testing.assert_array_equal(topology.edges, expected.edges)
    polygons = sm.MeshTopology.from_polygons(len(cloth.positions), cloth.corner_vertices.astype(dtype),
                                             cloth.polygon_sizes.astype(dtype))
    np.testing.assert_array_equal(polygons.triangles, expected.triangles)


def test_python_lists_are_accepted():
    topology = sm.MeshTopology.from_polygons(4, [0, 1, 2, 3], [4])
    assert (topology.triangle_count, topology.edge_count) == (2, 5)
    assert sm.MeshTopology.from_triangles(3, [[0, 1, 2]]).edge_count == 3


def test_array_shapes_and_dtypes(icosphere):
    topology = icosphere.topology()
    V, T, E = topology.vertex_count, topology.triangle_count, topology.edge_count
    expected = {"triangles": (T, 3), "triangle_polygon": (T,), "edges": (E, 2), "triangle_edges": (T, 3),
                "edge_triangles": (E, 2), "vertex_piece": (V,), "interior_edges": (E,)}
    for name, shape in expected.items():
        array = getattr(topology, name)
        assert array.shape == shape, name
        assert array.dtype == np.int32, name
    assert topology.edge_kinds.shape == (E,)
    assert topology.edge_kinds.dtype == np.int8


def test_arrays_are_read_only_views_that_keep_the_topology_alive(cloth):
    triangles = cloth.topology().triangles  # the topology object is dropped at once
    gc.collect()
    np.testing.assert_array_equal(np.sort(triangles, axis=1), np.sort(cloth.corner_vertices.reshape(-1, 3), axis=1))
    with pytest.raises(ValueError, match="read-only"):
        triangles[0, 0] = 5


def test_edges_are_numbered_by_sorted_endpoints(cloth):
    edges = cloth.topology().edges
    keys = [tuple(sorted(edge)) for edge in edges.tolist()]
    assert keys == sorted(keys)
    assert len(set(keys)) == len(keys)


def test_triangle_edges_join_the_corners_of_each_side(quad_torus):
    topology = quad_torus.topology()
    for t, triangle in enumerate(topology.triangles):
        for k in range(3):
            edge = topology.edges[topology.triangle_edges[t, k]]
            assert set(edge.tolist()) == {triangle[k], triangle[(k + 1) % 3]}


def test_edge_triangles_traverse_interior_edges_both_ways(icosphere, cloth):
    for mesh in (icosphere, cloth):
        topology = mesh.topology()
        kinds = topology.edge_kinds
        for e, (a, b) in enumerate(topology.edges.tolist()):
            first, second = topology.edge_triangles[e]
            assert (a, b) in directed_sides([topology.triangles[first]])
            if kinds[e] == int(sm.EdgeKind.Interior):
                assert (b, a) in directed_sides([topology.triangles[second]])
            else:
                assert second == -1


def test_closed_mesh_has_only_interior_edges(icosphere):
    topology = icosphere.topology()
    assert np.all(topology.edge_kinds == int(sm.EdgeKind.Interior))
    np.testing.assert_array_equal(topology.interior_edges, np.arange(topology.edge_count))
    assert topology.report.boundary_edge_count == 0
    assert topology.vertex_count - topology.edge_count + topology.triangle_count == 2  # a sphere


def test_open_mesh_reports_its_boundary(cloth):
    topology = cloth.topology()
    boundary = topology.edge_kinds == int(sm.EdgeKind.Boundary)
    assert boundary.sum() == topology.report.boundary_edge_count == 2 * (8 + 10)  # perimeter of the 8 x 10 grid
    np.testing.assert_array_equal(topology.interior_edges,
                                  np.flatnonzero(topology.edge_kinds == int(sm.EdgeKind.Interior)))


def test_inconsistently_oriented_triangles_are_flipped(cloth):
    triangles = cloth.corner_vertices.reshape(-1, 3).copy()
    flipped = np.arange(1, len(triangles), 3)  # triangle 0 keeps its orientation and seeds the others
    triangles[flipped] = triangles[flipped][:, ::-1]
    topology = sm.MeshTopology.from_triangles(len(cloth.positions), triangles)
    assert topology.report.reoriented_triangle_count == len(flipped)
    assert directed_sides(topology.triangles) == directed_sides(cloth.corner_vertices.reshape(-1, 3))
    assert topology.report.seam_edge_count == 0


def test_moebius_strip_closes_with_a_seam():
    segments = 12
    positions = []
    for k in range(segments):
        angle = 2.0 * np.pi * k / segments
        for side in (-0.3, 0.3):
            radial = 1.0 + side * np.cos(angle / 2.0)
            positions.append([radial * np.cos(angle), radial * np.sin(angle), side * np.sin(angle / 2.0)])
    triangles = []
    for k in range(segments):
        a, b = 2 * k, 2 * k + 1
        c, d = (2 * k + 2, 2 * k + 3) if k + 1 < segments else (1, 0)  # the half twist
        triangles += [[a, c, b], [b, c, d]]
    topology = sm.MeshTopology.from_triangles(len(positions), triangles)
    assert topology.report.seam_edge_count >= 1
    assert np.sum(topology.edge_kinds == int(sm.EdgeKind.Seam)) == topology.report.seam_edge_count


def test_non_manifold_edge_is_reported(non_manifold_fin):
    topology = non_manifold_fin.topology()
    assert topology.report.non_manifold_edge_count == 1
    (edge,) = np.flatnonzero(topology.edge_kinds == int(sm.EdgeKind.NonManifold))
    assert sorted(topology.edges[edge].tolist()) == [12, 18]
    assert topology.edge_triangles[edge, 1] == -1
    assert edge not in topology.interior_edges


def test_loose_vertex_is_reported(loose_vertex_mesh):
    topology = loose_vertex_mesh.topology()
    assert topology.report.loose_vertex_count == 1
    assert topology.vertex_piece[-1] == -1
    assert np.all(topology.vertex_piece[:-1] == 0)


def test_pieces_are_numbered(two_pieces):
    topology = two_pieces.topology()
    sphere_vertices = len(procedural_meshes.icosphere(1).positions)
    assert topology.report.piece_count == 2
    assert set(topology.vertex_piece[:sphere_vertices]) == {0}
    assert set(topology.vertex_piece[sphere_vertices:]) == {1}


def test_report_counts_and_repr(non_manifold_fin):
    topology = non_manifold_fin.topology()
    report = topology.report
    assert (report.vertex_count, report.polygon_count) == (len(non_manifold_fin.positions),
                                                          len(non_manifold_fin.polygon_sizes))
    assert (report.triangle_count, report.edge_count) == (topology.triangle_count, topology.edge_count)
    assert "non_manifold_edge_count=1" in repr(report)
    assert repr(report).startswith("TopologyReport(")
    assert f"edge_count={topology.edge_count}" in repr(topology)


def test_edge_kind_values_match_the_int8_codes():
    assert [int(kind) for kind in (sm.EdgeKind.Interior, sm.EdgeKind.Boundary, sm.EdgeKind.NonManifold,
                                   sm.EdgeKind.Seam)] == [0, 1, 2, 3]
    assert sm.EdgeKind(2) == sm.EdgeKind.NonManifold

"""Fixtures of the procedural meshes (procedural_meshes.py), one per family and one taking each in turn;
the conftest.py of tests/python and of tests/evidence import them."""

import pytest

import procedural_meshes


@pytest.fixture(params=[mesh.name for mesh in procedural_meshes.all_families()])
def procedural_mesh(request):
    """Each procedural family in turn (closed, open, quads, n-gons, pieces, non-manifold, loose vertex)."""
    return next(mesh for mesh in procedural_meshes.all_families() if mesh.name == request.param)


@pytest.fixture
def icosphere():
    return procedural_meshes.icosphere()


@pytest.fixture
def cloth():
    return procedural_meshes.cloth()


@pytest.fixture
def quad_torus():
    return procedural_meshes.quad_torus()


@pytest.fixture
def ngon_prism():
    return procedural_meshes.ngon_prism()


@pytest.fixture
def two_pieces():
    return procedural_meshes.two_pieces()


@pytest.fixture
def non_manifold_fin():
    return procedural_meshes.non_manifold_fin()


@pytest.fixture
def loose_vertex_mesh():
    return procedural_meshes.with_loose_vertex()

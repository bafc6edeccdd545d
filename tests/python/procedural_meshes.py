"""Meshes generated in code for the Python tests, one per topology family the core must handle.

Every generator returns a PolygonMesh in Blender's polygon layout. Shapes are deliberately not flat
or regular (waves, bumps), so that dihedral angles and lengths vary across the mesh.
"""

import dataclasses

import numpy as np

import shape_manifold as sm


@dataclasses.dataclass(frozen=True)
class PolygonMesh:
    """A pose with its polygons: positions (#V, 3) float64, corner_vertices and polygon_sizes int32."""

    name: str
    positions: np.ndarray
    corner_vertices: np.ndarray
    polygon_sizes: np.ndarray

    def topology(self):
        return sm.MeshTopology.from_polygons(len(self.positions), self.corner_vertices, self.polygon_sizes)


def from_polygons(name, positions, polygons):
    """PolygonMesh from a list of polygons (each a list of vertex indices)."""
    corners = np.array([v for polygon in polygons for v in polygon], dtype=np.int32)
    sizes = np.array([len(polygon) for polygon in polygons], dtype=np.int32)
    return PolygonMesh(name, np.asarray(positions, dtype=np.float64), corners, sizes)


def icosphere(subdivisions=2, radius=1.0, bump=0.1):
    """Closed triangle sphere, outward oriented: an icosahedron split `subdivisions` times, with
    bumps of relative height `bump` (0 for a convex sphere)."""
    phi = (1.0 + 5.0**0.5) / 2.0
    points = [[-1, phi, 0], [1, phi, 0], [-1, -phi, 0], [1, -phi, 0], [0, -1, phi], [0, 1, phi],
              [0, -1, -phi], [0, 1, -phi], [phi, 0, -1], [phi, 0, 1], [-phi, 0, -1], [-phi, 0, 1]]
    faces = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2],
             [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5],
             [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    points = [np.array(p, dtype=np.float64) / np.linalg.norm(p) for p in points]
    for _ in range(subdivisions):
        midpoint_of = {}

        def midpoint(a, b):
            key = (min(a, b), max(a, b))
            if key not in midpoint_of:
                m = points[a] + points[b]
                points.append(m / np.linalg.norm(m))
                midpoint_of[key] = len(points) - 1
            return midpoint_of[key]

        split = []
        for a, b, c in faces:
            ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
            split += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        faces = split
    positions = np.array(points)
    bumps = 1.0 + bump * np.sin(3.0 * positions[:, 0]) * np.cos(2.0 * positions[:, 1])
    return from_polygons("icosphere", radius * positions * bumps[:, None], faces)


def cube():
    """Closed unit cube of six quads, outward counter-clockwise: 8 vertices, 12 triangles, 18 edges."""
    positions = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]
    quads = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
    return from_polygons("cube", positions, quads)


def grid_positions(rows, columns, size=2.0):
    """(rows + 1) x (columns + 1) wavy grid points, row by row."""
    u, v = np.meshgrid(np.linspace(0.0, size, columns + 1), np.linspace(0.0, size, rows + 1))
    z = 0.15 * np.sin(2.0 * u) * np.cos(1.5 * v)
    return np.column_stack([u.ravel(), v.ravel(), z.ravel()])


def grid_quads(rows, columns):
    """Counter-clockwise quads of a (rows + 1) x (columns + 1) point grid."""
    def index(r, c):
        return r * (columns + 1) + c
    return [[index(r, c), index(r, c + 1), index(r + 1, c + 1), index(r + 1, c)]
            for r in range(rows) for c in range(columns)]


def cloth(rows=8, columns=10):
    """Open triangle grid with a boundary (each quad split along its diagonal)."""
    triangles = [t for a, b, c, d in grid_quads(rows, columns) for t in ([a, b, c], [a, c, d])]
    return from_polygons("cloth", grid_positions(rows, columns), triangles)


def quad_torus(rings=12, sides=8, major=1.0, minor=0.35):
    """Closed quad mesh given as 4-corner polygons."""
    positions = []
    for i in range(rings):
        u = 2.0 * np.pi * i / rings
        for j in range(sides):
            w = 2.0 * np.pi * j / sides
            r = major + minor * np.cos(w) * (1.0 + 0.1 * np.sin(3.0 * u))
            positions.append([r * np.cos(u), r * np.sin(u), minor * np.sin(w)])
    quads = [[i * sides + j, ((i + 1) % rings) * sides + j, ((i + 1) % rings) * sides + (j + 1) % sides,
              i * sides + (j + 1) % sides] for i in range(rings) for j in range(sides)]
    return from_polygons("quad_torus", positions, quads)


def ngon_prism(corners=7, layers=4, radius=1.0, height=2.0):
    """Closed prism with two `corners`-gon caps and quad sides, slightly barrel-shaped."""
    positions = []
    for layer in range(layers + 1):
        t = layer / layers
        r = radius * (1.0 + 0.2 * np.sin(np.pi * t))
        for k in range(corners):
            a = 2.0 * np.pi * k / corners + 0.1 * layer
            positions.append([r * np.cos(a), r * np.sin(a), height * t])
    sides = [[layer * corners + k, layer * corners + (k + 1) % corners,
              (layer + 1) * corners + (k + 1) % corners, (layer + 1) * corners + k]
             for layer in range(layers) for k in range(corners)]
    bottom = list(reversed(range(corners)))
    top = [layers * corners + k for k in range(corners)]
    return from_polygons("ngon_prism", positions, [bottom, top] + sides)


def two_pieces():
    """A sphere and a separate cloth: two connected pieces in one mesh."""
    sphere, sheet = icosphere(1), cloth(4, 5)
    offset = len(sphere.positions)
    positions = np.vstack([sphere.positions, sheet.positions + [3.0, 0.0, 0.0]])
    return PolygonMesh("two_pieces", positions,
                       np.concatenate([sphere.corner_vertices, sheet.corner_vertices + offset]).astype(np.int32),
                       np.concatenate([sphere.polygon_sizes, sheet.polygon_sizes]).astype(np.int32))


def non_manifold_fin():
    """Cloth with one extra triangle (a fin) on an interior edge: that edge has three triangles."""
    sheet = cloth(4, 4)
    a, b = 12, 18  # the diagonal of a quad in the middle of the 5 x 5 grid: an interior edge
    tip = 0.5 * (sheet.positions[a] + sheet.positions[b]) + [0.1, -0.1, 0.8]
    fin = np.array([a, b, len(sheet.positions)], dtype=np.int32)
    return PolygonMesh("non_manifold_fin", np.vstack([sheet.positions, tip]),
                       np.concatenate([sheet.corner_vertices, fin]), np.append(sheet.polygon_sizes, 3).astype(np.int32))


def with_loose_vertex():
    """Cloth plus one vertex that no face uses."""
    sheet = cloth(4, 5)
    return PolygonMesh("loose_vertex", np.vstack([sheet.positions, [5.0, -1.0, 2.0]]),
                       sheet.corner_vertices, sheet.polygon_sizes)


def all_families():
    """One mesh of every procedural family, for tests parametrized over them."""
    return [icosphere(), cloth(), quad_torus(), ngon_prism(), two_pieces(), non_manifold_fin(), with_loose_vertex()]


def bend(positions, amount):
    """A smooth non-rigid pose: positions bent about the y axis by `amount` radians per unit of x."""
    if amount == 0.0:
        return positions.copy()
    x, y, z = positions[:, 0], positions[:, 1], positions[:, 2]
    angle = amount * (x - x.min())
    radius = 1.0 / amount
    return np.column_stack([(radius + z) * np.sin(angle) + x.min(), y, (radius + z) * np.cos(angle) - radius])


def random_rotation(seed):
    """A proper 3 x 3 rotation drawn from a fixed seed."""
    q, r = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    q *= np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


# The square cross-section of the bar, counter-clockwise.
_BAR_CORNERS = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])


def bar_triangles(segments, alternate_diagonals=False):
    """Triangles of an open box tube of 4 x `segments` quads; vertex 4 k + i is corner i of ring k.

    With alternate_diagonals=False every quad is split along the same diagonal, a chiral triangulation
    whose diagonals change length under a twist; True alternates them like a checkerboard.
    """
    triangles = []
    for k in range(segments):
        for i in range(4):
            a, b = 4 * k + i, 4 * k + (i + 1) % 4
            c, d = a + 4, b + 4
            if alternate_diagonals and (i + k) % 2:
                triangles += [[a, b, c], [b, d, c]]
            else:
                triangles += [[a, b, d], [a, d, c]]
    return np.array(triangles, dtype=np.int32)


def twisted_bar(segments, twist_degrees, length=10.0):
    """(4 (segments + 1), 3) positions of the bar along z, ring k turned by twist * k / segments."""
    rings = []
    for k in range(segments + 1):
        angle = np.radians(twist_degrees) * k / segments
        rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
        turned = _BAR_CORNERS @ rotation.T
        rings.append(np.column_stack([turned, np.full(4, length * k / segments)]))
    return np.vstack(rings)


def bar_end_twist_degrees(positions):
    """Signed turn (degrees, in (-180, 180]) of the last ring of a bar relative to its first, about the bar's axis."""
    first, last = positions[:4], positions[-4:]
    axis = last.mean(axis=0) - first.mean(axis=0)
    axis /= np.linalg.norm(axis)

    def across_axis(ring):
        spoke = ring[0] - ring.mean(axis=0)
        return spoke - axis * (spoke @ axis)

    start, end = across_axis(first), across_axis(last)
    return np.degrees(np.arctan2(axis @ np.cross(start, end), start @ end))


def bar_end_size(positions):
    """Mean distance of the last ring's corners from their centre."""
    last = positions[-4:]
    return np.linalg.norm(last - last.mean(axis=0), axis=1).mean()

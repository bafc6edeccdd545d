"""Type stubs of the compiled extension shape_manifold._native (bindings/*.cpp).

Shapes in the docstrings: #V vertices, #T triangles, #E edges of a MeshTopology; features are
(2#E,) vectors, the dihedral angles (radians) of edges 0..#E-1 and then their lengths. Array
arguments accept anything numpy converts (arrays, lists); float arguments accept float32 or float64
(and integers), index arguments any integer dtype within int32. Bad input raises ValueError naming
the argument and the expected shape.
"""

import os
from typing import ClassVar

import numpy as np
import numpy.typing as npt

_Float64Array = npt.NDArray[np.float64]
_Int32Array = npt.NDArray[np.int32]
_Path = str | os.PathLike[str]

class EdgeKind:
    """How an edge takes part in bending; int(kind) is its value in MeshTopology.edge_kinds.

    A pybind11 enum: members compare equal to themselves only (EdgeKind.Interior == 0 is False),
    so compare edge_kinds arrays with int(EdgeKind.Interior).
    """

    Interior: ClassVar[EdgeKind]
    """0: two consistently oriented triangles: a length and a dihedral angle."""
    Boundary: ClassVar[EdgeKind]
    """1: one triangle: length only."""
    NonManifold: ClassVar[EdgeKind]
    """2: three or more triangles: length only, no bending term across it."""
    Seam: ClassVar[EdgeKind]
    """3: two triangles whose orientations cannot agree (non-orientable piece): length only."""
    __members__: ClassVar[dict[str, EdgeKind]]

    def __init__(self, value: int) -> None:
        """The member with this value."""
    def __int__(self) -> int: ...
    def __index__(self) -> int: ...
    @property
    def name(self) -> str:
        """The member's name, e.g. "Interior"."""
    @property
    def value(self) -> int:
        """The member's value, e.g. 0."""

class TopologyReport:
    """What a MeshTopology found in its input, for the caller to show or log (read-only counts)."""

    @property
    def vertex_count(self) -> int:
        """#V, including vertices on no face."""
    @property
    def polygon_count(self) -> int:
        """Polygons given."""
    @property
    def triangle_count(self) -> int:
        """Triangles after triangulating the polygons."""
    @property
    def edge_count(self) -> int:
        """#E of the triangulation."""
    @property
    def boundary_edge_count(self) -> int:
        """Edges with one triangle."""
    @property
    def non_manifold_edge_count(self) -> int:
        """Edges with three or more triangles (no bending term)."""
    @property
    def seam_edge_count(self) -> int:
        """Edges where a non-orientable piece closes (no bending term)."""
    @property
    def reoriented_triangle_count(self) -> int:
        """Triangles flipped to agree with their neighbours."""
    @property
    def loose_vertex_count(self) -> int:
        """Vertices on no face (they follow the reconstruction's reference)."""
    @property
    def piece_count(self) -> int:
        """Connected pieces (vertices sharing triangles)."""

class MeshTopology:
    """Triangulated, consistently oriented connectivity of a polygon mesh, shared by all its poses.

    Polygons are fan-triangulated from their first corner; triangles are flipped where needed so
    that neighbours agree. Edges are numbered in increasing order of (min vertex, max vertex). It
    never changes after construction: its array properties are read-only views.
    """

    @staticmethod
    def from_polygons(vertex_count: int, corner_vertices: npt.ArrayLike, polygon_sizes: npt.ArrayLike) -> MeshTopology:
        """Builds from Blender's polygon layout.

        corner_vertices: 1-D integers, every polygon's corner vertex indices one polygon after another.
        polygon_sizes: 1-D integers, one corner count per polygon.
        Raises ValueError on a polygon with fewer than 3 corners, sizes that do not add up to the
        corner count, an index outside [0, vertex_count) or a polygon that uses a vertex twice.
        """
    @staticmethod
    def from_triangles(vertex_count: int, triangles: npt.ArrayLike) -> MeshTopology:
        """Builds from a (#F, 3) integer triangle array. Same failures as from_polygons()."""
    @property
    def vertex_count(self) -> int:
        """#V, including loose vertices."""
    @property
    def triangle_count(self) -> int:
        """#T."""
    @property
    def edge_count(self) -> int:
        """#E."""
    @property
    def triangles(self) -> _Int32Array:
        """(#T, 3) consistently oriented triangles."""
    @property
    def triangle_polygon(self) -> _Int32Array:
        """(#T,) index of the polygon each triangle came from."""
    @property
    def edges(self) -> _Int32Array:
        """(#E, 2) endpoints, directed as the edge's first triangle traverses it."""
    @property
    def edge_kinds(self) -> npt.NDArray[np.int8]:
        """(#E,) EdgeKind value of each edge; compare with int(EdgeKind.Interior) etc. (a copy)."""
    @property
    def triangle_edges(self) -> _Int32Array:
        """(#T, 3) edge of each triangle side; side k joins corners k and (k + 1) % 3."""
    @property
    def edge_triangles(self) -> _Int32Array:
        """(#E, 2) triangles of each edge: column 0 traverses it forwards, column 1 backwards.

        Boundary, seam and non-manifold edges hold their first triangle in column 0 and -1 in column 1.
        """
    @property
    def vertex_piece(self) -> _Int32Array:
        """(#V,) connected piece of each vertex, 0 .. piece_count - 1, or -1 for a loose vertex."""
    @property
    def interior_edges(self) -> _Int32Array:
        """Indices of the Interior edges, in increasing order."""
    @property
    def report(self) -> TopologyReport:
        """Counts of what was found (a copy)."""

def dihedral_angle(topology: MeshTopology, positions: npt.ArrayLike, edge: int) -> float:
    """Signed dihedral angle (radians, in (-pi, pi]) of one edge at (#V, 3) positions.

    The angle turning the normal of edge_triangles[edge, 0] into that of edge_triangles[edge, 1]
    about the edge direction: 0 is flat, convex folds are positive. Edges that are not Interior, and
    degenerate triangles, give 0. Raises ValueError for an edge outside [0, #E).
    """

def mesh_features(topology: MeshTopology, positions: npt.ArrayLike) -> _Float64Array:
    """(2#E,) feature vector of one pose of (#V, 3) positions: angles of edges 0..#E-1, then lengths.

    Edges without an angle hold 0 there. Raises ValueError on a wrong shape or a NaN or infinite
    coordinate.
    """

def pose_features(topology: MeshTopology, poses: npt.ArrayLike) -> _Float64Array:
    """(n, 2#E) feature vectors of a stack of (n, #V, 3) poses, angles unwrapped across the poses.

    Each edge's n angles are shifted by multiples of 2 pi onto the shortest arc holding them all, so
    that no blend of them jumps by 2 pi. Use this rather than mesh_features() per pose for keyframes
    that will be blended. Releases the GIL.
    """

class ReconstructionMode:
    """Which solver a reconstruction runs (a pybind11 enum, like EdgeKind)."""

    Fast: ClassVar[ReconstructionMode]
    """0: frames and Poisson solves only: for live preview."""
    Accurate: ClassVar[ReconstructionMode]
    """1: then Levenberg-Marquardt on the shell energy to convergence: for baking."""
    __members__: ClassVar[dict[str, ReconstructionMode]]

    def __init__(self, value: int) -> None:
        """The member with this value."""
    def __int__(self) -> int: ...
    def __index__(self) -> int: ...
    @property
    def name(self) -> str:
        """The member's name, e.g. "Fast"."""
    @property
    def value(self) -> int:
        """The member's value, e.g. 0."""

class ReconstructionOptions:
    """Settings of a reconstruction; every field is read/write."""

    mode: ReconstructionMode
    """Fast for interactive use, Accurate for final frames."""
    bending_weight: float
    """Weight mu of bending against stretching in the shell energy (accurate mode and reported energy)."""
    max_shell_iterations: int
    """Most Levenberg-Marquardt iterations in accurate mode."""
    shell_tolerance: float
    """Accurate mode stops when an iteration lowers the energy by less than this fraction of it."""
    min_relative_height: float
    """Thinnest triangle allowed (height over longest side), in (0, 0.5); blended lengths that break a
    triangle inequality are repaired to it."""

    def __init__(
        self,
        *,
        mode: ReconstructionMode = ...,
        bending_weight: float = ...,
        max_shell_iterations: int = ...,
        shell_tolerance: float = ...,
        min_relative_height: float = ...,
        placement_weights: npt.ArrayLike | None = None,
    ) -> None:
        """Options from keywords; each omitted field keeps the core's default (ReconstructionOptions in
        mesh_reconstruction.h; repr(ReconstructionOptions()) shows them)."""
    @property
    def placement_weights(self) -> _Float64Array:
        """(#V,) non-negative weights of the rigid fit onto the reference; empty: every vertex weighs 1.

        Reading returns a copy; assign an array, or None for all 1. Its size is checked when a
        Reconstructor is built.
        """
    @placement_weights.setter
    def placement_weights(self, weights: npt.ArrayLike | None) -> None: ...

class ReconstructionReport:
    """What a reconstruction did and how well its result fits the features (read-only)."""

    @property
    def energy(self) -> float:
        """Shell energy of the result against the features."""
    @property
    def max_relative_length_error(self) -> float:
        """Max over edges of |l - L| / L."""
    @property
    def shell_iterations(self) -> int:
        """Levenberg-Marquardt iterations (accurate mode)."""
    @property
    def repaired_triangles(self) -> int:
        """Triangles whose target lengths had to be repaired."""
    @property
    def warm_started(self) -> bool:
        """Accurate mode: started from the previous frame's result."""
    @property
    def converged(self) -> bool:
        """Accurate mode: the energy met its tolerance."""

class Reconstructor:
    """Stateful reconstruction for one connectivity.

    Factors what depends only on connectivity once and keeps the last result, from which accurate
    mode starts the next frame when that is closer than the fast result. Not safe to call from two
    threads at once: use one Reconstructor per thread, or reconstruct_sequence().
    """

    def __init__(self, topology: MeshTopology, options: ReconstructionOptions = ...) -> None:
        """Raises ValueError if options.placement_weights has the wrong size or a negative entry, or
        options.min_relative_height lies outside (0, 0.5)."""
    def reconstruct(
        self, features: npt.ArrayLike, reference: npt.ArrayLike, warm_start: bool = True
    ) -> tuple[_Float64Array, ReconstructionReport]:
        """Reconstructs one frame: returns ((#V, 3) positions, report).

        features: (2#E,), e.g. a blend sum_j c_j F_j of rows of pose_features().
        reference: (#V, 3) positions the result is placed on, piece by piece (normally the vertex
        blend sum_j c_j X_j); loose vertices copy it.
        warm_start: accurate mode starts from the previous result when its energy is lower.
        Raises ValueError on wrong shapes or non-finite input, RuntimeError if a solve fails.
        Releases the GIL.
        """
    def reset_warm_start(self) -> None:
        """Forgets the previous solution: the next frame starts cold."""
    @property
    def options(self) -> ReconstructionOptions:
        """The options in force (a copy: changing it does not change the reconstructor)."""
    @property
    def topology(self) -> MeshTopology:
        """The connectivity it was built for (keeps the reconstructor alive)."""

def reconstruct_mesh(
    topology: MeshTopology, features: npt.ArrayLike, reference: npt.ArrayLike, options: ReconstructionOptions = ...
) -> tuple[_Float64Array, ReconstructionReport]:
    """One-shot, cold reconstruction of one frame: see Reconstructor.reconstruct()."""

def reconstruct_sequence(
    reconstructor: Reconstructor, features: npt.ArrayLike, references: npt.ArrayLike, threads: int = 0
) -> tuple[_Float64Array, list[ReconstructionReport]]:
    """Reconstructs m frames: features (m, 2#E), references (m, #V, 3) -> ((m, #V, 3), m reports).

    Runs on `threads` threads (0: all hardware threads), each warm-starting along its own contiguous
    run of frames with a copy of `reconstructor` (its options; its own warm state is neither used nor
    changed). Releases the GIL.
    """

def shell_energy(
    topology: MeshTopology, positions: npt.ArrayLike, features: npt.ArrayLike, bending_weight: float = 1.0
) -> float:
    """Discrete-shell energy of (#V, 3) positions against a (2#E,) feature vector.

    sum_e (l_e - L_e)^2 / L_e^2 + bending_weight * sum_interior (L_e^2 / A_e) (theta_e - Theta_e)^2,
    with A_e a third of the target areas of the edge's triangles: scale-free, 0 for an exact fit.
    """

class RigidMotion:
    """Proper rigid motion x -> rotation @ x + translation."""

    def __init__(self) -> None:
        """The identity."""
    @property
    def rotation(self) -> _Float64Array:
        """(3, 3) rotation, determinant +1 (a copy)."""
    @property
    def translation(self) -> _Float64Array:
        """(3,) translation (a copy)."""
    def apply(self, points: npt.ArrayLike) -> _Float64Array:
        """The (n, 3) points moved by this motion, as a new array."""

def fit_rigid_motion(
    source: npt.ArrayLike,
    target: npt.ArrayLike,
    weights: npt.ArrayLike | None = None,
    rows: npt.ArrayLike | None = None,
) -> RigidMotion:
    """The proper rigid motion minimising sum_i w_i |R source_i + t - target_i|^2.

    source, target: (n, 3); weights: (n,) non-negative, None for all 1; rows: indices of the rows
    that take part, None for all. A degenerate target still gives a proper rotation; zero total
    weight gives the identity.
    """

def align_pieces(
    topology: MeshTopology, positions: npt.ArrayLike, reference: npt.ArrayLike, weights: npt.ArrayLike | None = None
) -> _Float64Array:
    """A copy of (#V, 3) positions with each connected piece moved by its own rigid fit onto reference.

    Loose vertices take the reference position. weights: (#V,) non-negative, None for all 1.
    """

def max_distance_after_alignment(a: npt.ArrayLike, b: npt.ArrayLike) -> float:
    """Largest vertex distance between (n, 3) arrays a and b after the best rigid fit of a onto b."""

def bounding_box_diagonal(points: npt.ArrayLike) -> float:
    """Length of the diagonal of the axis-aligned bounding box of (n, 3) points (0 for none)."""

def read_mesh(path: _Path) -> tuple[_Float64Array, _Int32Array, _Int32Array]:
    """Reads an .obj, .off or .ply file (ASCII or binary little-endian), keeping vertex and polygon order.

    Returns (positions (#V, 3), corner_vertices, polygon_sizes), ready for
    MeshTopology.from_polygons(). Raises ValueError naming the file for a missing file, an unknown
    extension or a malformed entry.
    """

def write_obj(path: _Path, positions: npt.ArrayLike, corner_vertices: npt.ArrayLike, polygon_sizes: npt.ArrayLike) -> None:
    """Writes (#V, 3) positions and polygons (checked as by MeshTopology.from_polygons()) as OBJ.

    Raises ValueError on bad polygons, RuntimeError if the file cannot be written.
    """

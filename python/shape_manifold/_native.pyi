"""Type stubs of the compiled extension shape_manifold._native (bindings/*.cpp).

Shapes in the docstrings: #V vertices, #T triangles, #E edges of a MeshTopology; features are
(2#E,) vectors, the dihedral angles (radians) of edges 0..#E-1 and then their lengths. Array
arguments accept anything numpy converts (arrays, lists); float arguments accept float32 or float64
(and integers), index arguments any integer dtype within int32. Bad input raises ValueError naming
the argument and the expected shape.
"""

import os
from typing import ClassVar, NamedTuple

import numpy as np
import numpy.typing as npt

_Float64Array = npt.NDArray[np.float64]
_Int32Array = npt.NDArray[np.int32]
_Path = str | os.PathLike[str]

class _Enum:
    """What each pybind11 enum below has besides its members."""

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

class EdgeKind(_Enum):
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
    degenerate triangles, give 0. Raises ValueError for an edge outside [0, #E) or a NaN, infinite
    or too large coordinate (magnitude above 1e30).
    """

def mesh_features(topology: MeshTopology, positions: npt.ArrayLike) -> _Float64Array:
    """(2#E,) feature vector of one pose of (#V, 3) positions: angles of edges 0..#E-1, then lengths.

    Edges without an angle hold 0 there. Raises ValueError on a wrong shape or a NaN, infinite or
    too large coordinate (magnitude above 1e30).
    """

def pose_features(topology: MeshTopology, poses: npt.ArrayLike) -> _Float64Array:
    """(n, 2#E) feature vectors of a stack of (n, #V, 3) poses, angles unwrapped across the poses.

    Each edge's n angles are shifted by multiples of 2 pi onto an arc holding them all: the shortest,
    or, where the other edges of its triangles turn alike, one within a half turn or the one that does
    not pass +-pi (a crease folding both ways opens through flat), so that no blend of them jumps by
    2 pi. An edge whose angles pass +-pi in some poses takes the arc that does not where that makes
    every pose close the rings of triangles round its ends alike (rebuilt from lengths and angles, a
    ring closed one way in one pose and the other way in another passes a half turn in every blend of
    the two). Use this rather than mesh_features() per pose for keyframes
    that will be blended. Raises ValueError naming the pose for a NaN, infinite or too large
    coordinate (magnitude above 1e30). Releases the GIL.
    """

class Cancelled(Exception):
    """Raised by a computation whose Cancellation was requested: what it had computed is dropped."""

class Cancellation:
    """A request to stop frames being solved, from another thread (an Esc, a Ctrl+C).

    Give it as `cancellation` to ShapeManifold.sample(), sample_weights(), sample_sequence(),
    Reconstructor.reconstruct() or reconstruct_sequence(), which release the GIL; request() then stops
    them within a frame or an accurate-mode iteration, raising Cancelled. Once requested it stays so.
    """

    def __init__(self) -> None: ...
    def request(self) -> None:
        """Asks every computation given this to stop (from any thread, at any time)."""
    @property
    def requested(self) -> bool:
        """Whether request() has been called."""

class ReconstructionMode(_Enum):
    """Which solver a reconstruction runs (a pybind11 enum, like EdgeKind)."""

    Fast: ClassVar[ReconstructionMode]
    """0: frames and Poisson solves only: for live preview."""
    Accurate: ClassVar[ReconstructionMode]
    """1: then Levenberg-Marquardt on the shell energy to convergence: for baking."""
    __members__: ClassVar[dict[str, ReconstructionMode]]

class ReconstructionOptions:
    """Settings of a reconstruction; every field is read/write."""

    mode: ReconstructionMode
    """Fast for interactive use, Accurate for final frames."""
    bending_weight: float
    """Weight mu of bending against stretching in the shell energy (accurate mode and reported energy)."""
    area_weight: float
    """Weight kappa of the triangle-area term in the shell energy, which keeps accurate mode from
    pressing thin triangles flat; 0 leaves lengths and angles alone."""
    anchor_weight: float
    """Weight rho of accurate mode's pull towards the frame's fast result (per vertex, in units of its
    mean edge length), which keeps a sequence of frames from jumping between far-apart minima of the
    shell energy; 0: the shell energy alone."""
    misfit_scale: float
    """Misfit (a fraction of a triangle's size) at which the position solve takes a triangle that cannot
    be fitted among its neighbours halfway towards the reference's, where the reference is trusted; 0
    keeps every triangle's own shape."""
    max_shell_iterations: int
    """Most Levenberg-Marquardt iterations in accurate mode."""
    shell_tolerance: float
    """Accurate mode has converged when the model of its next step promises to lower the energy by less than this fraction of it (a gradient test)."""
    min_relative_height: float
    """Thinnest triangle allowed (height over longest side), in (0, 0.5); blended lengths that break a
    triangle inequality are repaired to it."""
    threads: int
    """Threads of one frame's sparse factorisations: 1, 2, or 0 for 2 on a machine with two or more;
    reconstruct_sequence() gives each of several workers one."""

    def __init__(
        self,
        *,
        mode: ReconstructionMode = ...,
        bending_weight: float = ...,
        area_weight: float = ...,
        anchor_weight: float = ...,
        misfit_scale: float = ...,
        max_shell_iterations: int = ...,
        shell_tolerance: float = ...,
        min_relative_height: float = ...,
        placement_weights: npt.ArrayLike | None = None,
        threads: int = ...,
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
    mode starts the next frame when that is closer than the fast result. Calls from several
    threads at once run one after another; for parallel frames use reconstruct_sequence().
    """

    def __init__(self, topology: MeshTopology, options: ReconstructionOptions = ...) -> None:
        """Raises ValueError naming the field if options.placement_weights has the wrong size or a
        negative entry, options.min_relative_height lies outside (0, 0.5), max_shell_iterations is
        negative, shell_tolerance, bending_weight, area_weight, anchor_weight or misfit_scale is negative or not
        finite, or threads is not 0, 1 or 2."""
    def reconstruct(
        self, features: npt.ArrayLike, reference: npt.ArrayLike, warm_start: bool = True,
        cancellation: Cancellation | None = None,
    ) -> tuple[_Float64Array, ReconstructionReport]:
        """Reconstructs one frame: returns ((#V, 3) positions, report).

        features: (2#E,), e.g. a blend sum_j c_j F_j of rows of pose_features().
        reference: (#V, 3) positions the result is placed on, piece by piece (normally the vertex
        blend sum_j c_j X_j); loose vertices copy it.
        warm_start: accurate mode starts from the previous result when its energy is lower.
        cancellation: requested meanwhile, stops accurate mode within an iteration (Cancelled).
        Raises ValueError on wrong shapes, non-finite input or a negative target length,
        RuntimeError if a solve fails.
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
    reconstructor: Reconstructor, features: npt.ArrayLike, references: npt.ArrayLike, threads: int = 0,
    cancellation: Cancellation | None = None,
) -> tuple[_Float64Array, list[ReconstructionReport]]:
    """Reconstructs m frames: features (m, 2#E), references (m, #V, 3) -> ((m, #V, 3), m reports).

    Runs on `threads` threads (0: all hardware threads), each warm-starting along its own contiguous
    run of frames with a copy of `reconstructor` (its options; its own warm state is neither used nor
    changed). Releases the GIL; a `cancellation` requested meanwhile stops every thread within a
    frame or an accurate iteration (Cancelled).
    """

def shell_energy(
    topology: MeshTopology,
    positions: npt.ArrayLike,
    features: npt.ArrayLike,
    bending_weight: float = 0.01,
    area_weight: float = 30.0,
) -> float:
    """Discrete-shell energy of (#V, 3) positions against a (2#E,) feature vector.

    sum_e (l_e - L_e)^2 / L_e^2 + bending_weight * sum_interior (L_e^2 / A_e) (theta_e - Theta_e)^2
    + area_weight * sum_t (|T_t| - A_t)^2 / A_t^2, with A_t the target triangle areas (from the target
    lengths) and A_e a third of those of the edge's two triangles: scale-free, 0 for an exact fit.
    Raises ValueError on wrong sizes, non-finite input or a negative weight.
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
    """Length of the diagonal of the axis-aligned bounding box of (n, 3) points (0 for none).

    Raises ValueError on a NaN or infinite coordinate or one above 1e30 in magnitude.
    """

def read_mesh(path: _Path) -> tuple[_Float64Array, _Int32Array, _Int32Array]:
    """Reads an .obj, .off or .ply file (ASCII or binary, either byte order), keeping vertex and polygon order.

    Returns (positions (#V, 3), corner_vertices, polygon_sizes), ready for
    MeshTopology.from_polygons(). Raises FileNotFoundError for a missing file, ValueError naming the file
    and the line or element for a file that cannot be opened, an unknown extension, a malformed or truncated
    entry, a NaN or infinite coordinate,
    a face of fewer than 3 corners or a corner outside the vertices (OBJ corners start at 1).
    """

def write_obj(path: _Path, positions: npt.ArrayLike, corner_vertices: npt.ArrayLike, polygon_sizes: npt.ArrayLike) -> None:
    """Writes (#V, 3) positions and polygons (checked as by MeshTopology.from_polygons()) as OBJ.

    Raises ValueError on bad polygons, RuntimeError if the file cannot be written.
    """

# Paths in the 2D domain (bspline_path.h, paper section 4.3.1) -------------------------------------

class PathSpacing(_Enum):
    """How InterpolatingSpline.sample() places its samples (a pybind11 enum)."""

    Parameter: ClassVar[PathSpacing]
    """Equal steps of the curve parameter s: every segment gets the same share of samples."""
    ArcLength: ClassVar[PathSpacing]
    """Equal steps of arc length: the samples move at constant speed along the curve."""
    ShapeChange: ClassVar[PathSpacing]
    """Equal steps of shape change (ShapeManifold.path_parameters / sequence_parameters only)."""
    __members__: ClassVar[dict[str, PathSpacing]]

class InterpolatingSpline:
    """Uniform cubic B-spline through the user's points (paper eq. 4).

    Point i sits at parameter s = i; s runs over [0, segment_count]. Open paths (n - 1 segments)
    have natural ends (second derivative 0); closed paths (n segments, the last one back to point 0)
    are C2 at the seam. One point gives a constant curve, two open points a straight segment. Every
    edit re-solves the control points in O(n). Array properties are copies.
    """

    def __init__(self, points: npt.ArrayLike | None = None, closed: bool = False) -> None:
        """Path through the rows of (n, 2) points (None: no points yet).

        Raises ValueError on a wrong shape or a NaN or infinite coordinate.
        """
    @property
    def points(self) -> _Float64Array:
        """(n, 2) user points."""
    @property
    def closed(self) -> bool:
        """Whether the path runs from the last point back to the first (setting it re-solves)."""
    @closed.setter
    def closed(self, closed: bool) -> None: ...
    @property
    def point_count(self) -> int:
        """Number of user points n."""
    @property
    def segment_count(self) -> int:
        """Cubic segments: n - 1 open, n closed, 0 without points."""
    @property
    def control_points(self) -> _Float64Array:
        """(segment_count + 3, 2) control points q of eq. (4).

        Segment i uses rows i .. i + 3, and point i = (q[i] + 4 q[i+1] + q[i+2]) / 6. Closed paths
        repeat rows n, 1 and 2 as rows 0, n + 1 and n + 2.
        """
    @property
    def length(self) -> float:
        """Arc length of the whole path (0 without points)."""
    def append(self, point: npt.ArrayLike) -> None:
        """Appends a (2,) point at the end. Raises ValueError if it is not finite."""
    def remove_last(self) -> None:
        """Deletes the last point. Raises ValueError if the path has no points."""
    def move_point(self, index: int, point: npt.ArrayLike) -> None:
        """Moves point index to the (2,) point.

        Raises ValueError for an index outside [0, point_count) or a point that is not finite.
        """
    def insert_on_curve(self, parameter: float) -> int:
        """Adds the curve point at s = parameter as a user point between its neighbours.

        Returns its index, floor(parameter) + 1; a parameter at a user point adds nothing and returns
        that point's index. Raises ValueError as evaluate().
        """
    def nearest_parameter(self, point: npt.ArrayLike) -> float:
        """Parameter s of the curve point closest to the (2,) point (global minimum, ties to the smaller s)."""
    def evaluate(self, parameter: float) -> _Float64Array:
        """(2,) curve point at s in [0, segment_count]; exactly point i at s = i.

        Raises ValueError if the path has no points ("the path has no points") or s is outside
        [0, segment_count].
        """
    def derivative(self, parameter: float, order: int = 1) -> _Float64Array:
        """(2,) derivative of order 1 .. 3 with respect to s.

        At an interior knot the segment starting there is used (orders 1 and 2 agree from both sides).
        """
    def sample(self, count: int, spacing: PathSpacing = ...) -> _Float64Array:
        """(count, 2) points from the start to the end at equal steps of s (default) or arc length.

        Open paths include both end points; closed paths do not repeat the start at the end. Raises
        ValueError if the path has no points or count < 1.
        """
    def sample_parameters(self, count: int, spacing: PathSpacing = ...) -> _Float64Array:
        """(count,) parameters s of sample(count, spacing)."""
    def sample_per_segment(self, frames_per_segment: int) -> _Float64Array:
        """(segment_count * frames_per_segment (+ 1 if open), 2) points at equal steps of s per segment.

        Point i is exactly row i * frames_per_segment. Raises ValueError if the path has no points
        or frames_per_segment < 1.
        """

# Keyframes visited in order (keyframe_sequence.h) -------------------------------------------------

def ease_path_ends(parameters: npt.ArrayLike, segment_count: int) -> _Float64Array:
    """(m,) parameters of an open path's frames (a KeyframeSequence's or an InterpolatingSpline's, key i
    at s = i) retimed to start from rest and come to rest.

    The first and last segments ease in and out, every key keeps its parameter, and the motion stays C2.
    Raises ValueError if segment_count < 1 or a parameter is not a finite number in [0, segment_count].
    """

class KeyframeSequence:
    """Keyframes visited in a given order, open or closed. Between keys order[i] and order[i+1] only
    order[i-1] .. order[i+2] carry weight (a quintic Hermite blend with Catmull-Rom velocities and central
    second differences, in time: C2 and interpolating, whatever the keys' layout). Key order[i] sits at s = i
    and at time key_times[i]."""

    def __init__(
        self, keyframe_count: int, order: npt.ArrayLike, closed: bool = False, key_times: npt.ArrayLike | None = None
    ) -> None:
        """keyframe_count n; order: keyframe indices in visiting order (at least 2, each in [0, n); a key twice in
        a row is a hold; closed: not ending on its first key); key_times: the time (frame) of each key,
        increasing, closed with one more entry, the time the cycle is back at its first key (None: key i at
        time i). Raises ValueError naming the offending entry."""
    @property
    def key_times(self) -> _Float64Array:
        """(segment_count + 1,) the time of each key (closed: and of the return to the first)."""
    def with_even_speed(self, metric: npt.ArrayLike, largest_scale: float = 2.0) -> KeyframeSequence:
        """This sequence with each key's velocity lengthened, where the sequence turns there, to the speed of its
        two chords under the (n, n) metric (sqrt(d @ G @ d) the length of a weight step d), by at most
        largest_scale: a turning sequence otherwise slows at every key. Raises ValueError for a metric of
        another shape or largest_scale < 1."""
    def parameters_at_times(self, times: npt.ArrayLike) -> _Float64Array:
        """(m,) parameters s of (m,) times: key i's time gives s = i, times within a segment s in proportion.
        Raises ValueError for a time outside [key_times[0], key_times[-1]]."""
    @property
    def keyframe_count(self) -> int: ...
    @property
    def order(self) -> list[int]: ...
    @property
    def closed(self) -> bool: ...
    @property
    def segment_count(self) -> int: ...
    def weights_at(self, parameter: float) -> _Float64Array:
        """(n,) weights (sum 1) at s. Raises ValueError outside [0, segment_count]."""
    def weights_along(self, parameters: npt.ArrayLike) -> _Float64Array:
        """(m, n) weights at (m,) parameters."""
    def blend_along(
        self, parameters: npt.ArrayLike, values: npt.ArrayLike, group: int = 1, still_ratio: float = 0.005
    ) -> _Float64Array:
        """(m, D) blends of the keyframes' (n, D) values at (m,) parameters, each group of `group` consecutive columns
        (3: a vertex's coordinates, its change measured as a distance) on its own: weights_along() @ values, except
        that where a group changes over one segment next to a key by less than still_ratio times its change over the
        other, its velocity and acceleration there shrink smoothly with the ratio (0 for no change, so that what two
        consecutive keys agree on stays still between them; near 0.3, no crease where a key's change fades out;
        still_ratio 0: weights_along() @ values). Raises
        ValueError on wrong shapes, a NaN or an infinite value, a group that does not divide D, a negative
        still_ratio or a parameter outside [0, segment_count]."""
    def parameters_per_segment(self, frames_per_segment: int) -> _Float64Array:
        """(segment_count * m (+ 1 if open),) parameters, m equal steps a segment: key i is entry i * m."""
    def sample_parameters(self, count: int) -> _Float64Array:
        """(count,) parameters in equal steps of time (closed: one step short of the start)."""

# Keyframes in the plane (shape_layout.h, control_mesh.h, paper sections 3 and 4.1) -----------------

class LayoutMethod(_Enum):
    """Dimension reduction placing the keyframes in the plane (a pybind11 enum, like EdgeKind)."""

    LLE: ClassVar[LayoutMethod]
    """0: locally linear embedding, the paper's choice (eqs (1)-(2))."""
    Isomap: ClassVar[LayoutMethod]
    """1: geodesic distances in the neighbour graph, then classical MDS."""
    LTSA: ClassVar[LayoutMethod]
    """2: local tangent space alignment."""
    Sequence: ClassVar[LayoutMethod]
    """3: keyframes in LayoutOptions.order at equal steps round a circle (closed) or three quarters of it."""
    __members__: ClassVar[dict[str, LayoutMethod]]

class LayoutOptions:
    """Settings of compute_layout(); every field is read/write."""

    method: LayoutMethod
    """LLE (the paper's), Isomap or LTSA."""
    neighbours: int
    """Neighbours k per keyframe; 0: ceil(n / 2) (paper section 5.2). Clamped to [2, n - 1] ([3, n - 1]
    for LTSA) and grown until the neighbour graph is connected. Negative values are refused."""
    regularization: float
    """LLE: fraction of its trace added to each local Gram matrix's diagonal (finite, >= 0)."""
    order: list[int]
    """Sequence: keyframe indices in visiting order, each exactly once (empty: index order)."""
    closed: bool
    """Sequence: the order closes into a cycle (a full circle) rather than an open arc."""

    def __init__(self, *, method: LayoutMethod = ..., neighbours: int = 0, regularization: float = 1e-3,
                 order: list[int] = ..., closed: bool = False) -> None:
        """Options from keywords; each omitted field keeps the core's default (LayoutOptions in shape_layout.h)."""

def compute_layout(features: npt.ArrayLike, options: LayoutOptions = ...) -> _Float64Array:
    """(n, 2) positions in the plane of n >= 3 keyframes, rows of (n, d) features (e.g. pose_features()).

    Neighbours are the nearest by Euclidean distance (ties to the lower index). With n = 3 every method
    reduces to classical MDS, which keeps the three distances. Normalised deterministically: centred,
    principal axis along x (for LLE and LTSA, whose output has none, keyframe 0 on the negative x
    axis), RMS radius 1, keyframe 0 at x <= 0 and the first point with |y| > 1e-9 at y > 0. Where the
    method's embedding collapses (a line, or two coincident points) it falls back to the PCA of the
    features. Raises ValueError for n < 3, NaN or infinite features, two equal keyframes (naming both),
    bad options, or keyframes that lie on a line in shape space (give their 2D positions explicitly
    then). Releases the GIL.
    """

def delaunay_triangulation(points: npt.ArrayLike) -> _Int32Array:
    """(#T, 3) counter-clockwise Delaunay triangles over (n, 2) points, #T = 2n - 2 - (points on the hull).

    Each triangle starts at its lowest index; rows are sorted. Raises ValueError for fewer than 3
    points, NaN or infinite coordinates or ones above 1e30 in magnitude, points spanning less than
    1e-100 (too small a scale), two equal points (naming both) or collinear points.
    """

def relax_layout(points: npt.ArrayLike, triangles: npt.ArrayLike) -> _Float64Array:
    """(n, 2) new positions of the n points of a triangulated disk (#T, 3), e.g.
    delaunay_triangulation(points), with the same triangles as close to equilateral as the connectivity
    allows (symmetric Dirichlet energy from a Tutte start), fitted to points by a similarity (rotation,
    uniform scale, translation), so that the domain over them does not fold. Triangles the points draw
    clockwise give the mirror image: the result keeps their winding.

    Raises ValueError for non-finite points, bad indices or triangles that do not form a disk.
    """

# The Loop surface and its 2D domain (loop_surface.h, shape_domain.h, paper sections 4.2 and 4.3) -----

class InterpolationMode(_Enum):
    """How a LoopSurface makes its control points from the keyframes (a pybind11 enum, like EdgeKind)."""

    Exact: ClassVar[InterpolationMode]
    """0: control points B^-1 Q: the limit surface passes through every keyframe."""
    Progressive: ClassVar[InterpolationMode]
    """1: paper eq (3), T steps of progressive interpolation, leaving the residual (I - B)^(T+1) Q."""
    __members__: ClassVar[dict[str, InterpolationMode]]

class LoopSurfaceOptions:
    """Settings of a LoopSurface; every field is read/write."""

    interpolation: InterpolationMode
    """Exact (control points B^-1 Q, the default) or Progressive (paper eq (3))."""
    progressive_steps: int
    """Steps T of progressive interpolation (the paper uses 5, the default), >= 0; ignored in exact mode."""

    def __init__(self, *, interpolation: InterpolationMode = ..., progressive_steps: int = 5) -> None:
        """Options from keywords; each omitted field keeps the core's default (LoopSurfaceOptions in loop_surface.h)."""

class LoopSurface:
    """Loop subdivision surface over a triangle control mesh whose vertices are the n keyframes.

    Everything is weights over keyframes: a surface point is sum_j c_j Q_j. Face f is parameterised by
    (u, v) with u, v >= 0, u + v <= 1; its corners 0, 1, 2 (triangles[f]) sit at (0, 0), (1, 0), (0, 1).
    Subdivision follows OpenSubdiv's Loop scheme: boundary edges are B-spline creases, single-face
    boundary vertices are corners. Immutable; array properties are read-only views or copies.
    """

    def __init__(self, vertex_count: int, triangles: npt.ArrayLike, options: LoopSurfaceOptions = ...) -> None:
        """Builds over (#T, 3) integer triangles on vertex_count >= 3 keyframes.

        Raises ValueError for a wrong shape, an index outside [0, vertex_count), a triangle using a vertex
        twice, an edge of three triangles, inconsistent orientation, a vertex on no triangle or
        progressive_steps < 0; RuntimeError if B is singular (exact mode) or progressive interpolation
        would diverge (an eigenvalue of B with |1 - lambda| >= 1).
        """
    @property
    def vertex_count(self) -> int:
        """n, the keyframes (control vertices)."""
    @property
    def face_count(self) -> int:
        """#T, the control triangles."""
    @property
    def triangles(self) -> _Int32Array:
        """(#T, 3) control triangles (read-only view)."""
    @property
    def options(self) -> LoopSurfaceOptions:
        """The options in force (a copy)."""
    def evaluate(self, face: int, u: float, v: float) -> tuple[_Float64Array, _Float64Array, _Float64Array]:
        """(weights, du, dv), each (n,): keyframe weights of the limit point at (u, v) of face (sum 1)
        and of its derivatives d/du and d/dv (sum 0).

        Raises ValueError for a face outside [0, #T) or (u, v) outside u >= 0, v >= 0, u + v <= 1
        (beyond 1e-12).
        """
    @property
    def limit_matrix(self) -> _Float64Array:
        """(n, n) B: row i is the limit-position mask of control vertex i (rows sum to 1; a copy)."""
    @property
    def control_matrix(self) -> _Float64Array:
        """(n, n) M, control points = M @ keyframes: B^-1, or sum_{t=0..T} (I - B)^t (a copy)."""
    @property
    def interpolation_residual(self) -> float:
        """max |B M - I|: about 1e-15 in exact mode, the leftover (I - B)^(T+1) in progressive mode."""
    def vertex_location(self, vertex: int) -> tuple[int, float, float]:
        """(face, u, v) of a control vertex: a corner of the lowest-numbered face containing it.

        Raises ValueError for a vertex outside [0, n).
        """

_ShapeDomainLocation = NamedTuple(
    "Location", [("face", int), ("u", float), ("v", float), ("inside", bool), ("point", _Float64Array)]
)
"""Where a 2D point lies in a ShapeDomain: control face, parameters (u, v) in it, inside (False if the point lay
outside the domain and was snapped to its outline) and the (2,) domain point at (face, u, v)."""

class ShapeDomain:
    """The 2D domain of a LoopSurface over the keyframe points (paper 4.3), with point location.

    The domain point at (face, u, v) is weights . keyframe_points; locate() and weights_at() invert
    that map (grid lookup in a tessellation, then Newton on the exact map). Immutable.
    """

    Location: ClassVar[type[_ShapeDomainLocation]]
    """The named tuple locate() returns: (face, u, v, inside, point)."""

    def __init__(self, surface: LoopSurface, keyframe_points: npt.ArrayLike, tessellation_rate: int = 16) -> None:
        """Builds over the surface (whose data it shares) and (n, 2) keyframe points.

        tessellation_rate: segments per control edge, in [1, 256]. Raises ValueError on a wrong shape,
        a NaN or infinite point or one above 1e30 in magnitude, a rate out of range, a degenerate or clockwise control triangle, or a
        control mesh that is not a disk.
        """
    @property
    def surface(self) -> LoopSurface:
        """The LoopSurface this domain inverts."""
    @property
    def keyframe_points(self) -> _Float64Array:
        """(n, 2) keyframe points (read-only view)."""
    @property
    def tessellation_rate(self) -> int:
        """Segments per control edge of the tessellation."""
    def point(self, face: int, u: float, v: float) -> _Float64Array:
        """(2,) domain point at (u, v) of a control face. Raises ValueError as LoopSurface.evaluate()."""
    def locate(self, point: npt.ArrayLike) -> _ShapeDomainLocation:
        """ShapeDomain.Location of a (2,) point; outside points snap to the nearest outline point (inside False).

        Raises ValueError for a wrong shape, a NaN or infinite coordinate, or a point more than 1e6
        domain sizes from the domain (too far to tell its nearest outline point).
        """
    def weights_at(self, point: npt.ArrayLike) -> _Float64Array:
        """(n,) keyframe weights (sum 1) at a (2,) point; keyframe j's point gives e_j in exact mode.

        Outside points snap to the outline. Raises ValueError as locate().
        """
    def outline(self) -> _Float64Array:
        """(m, 2) counter-clockwise boundary polyline; closed: the last point joins the first (not repeated)."""
    @property
    def tessellation_points(self) -> _Float64Array:
        """(#P, 2) points of the tessellation, shared between faces, for drawing (read-only view)."""
    @property
    def tessellation_triangles(self) -> _Int32Array:
        """(#T * rate^2, 3) triangles of the tessellation, for drawing (read-only view)."""
    @property
    def folded_triangle_count(self) -> int:
        """Clockwise or degenerate tessellation triangles: 0 unless the domain map folds over itself.

        The limit of a control mesh with sliver triangles (thin Delaunay triangles along the hull of a
        layout) can fold; there a point has several preimages, locate() picks the one the control mesh
        places nearest (keyframe points still give their keyframe), and nearby points may locate on
        different sheets.
        """
    @property
    def least_area_ratio(self) -> float:
        """Least ratio, over the tessellation triangles, of a triangle's area to its share of its control
        triangle's area in the keyframe points: 1 where the map is affine, <= 0 where it folds, near 0
        where it nearly folds (below 1e-3 a manifold relaxes its computed layout) and weights change
        steeply there."""


# --- Shape manifold (bind_shape_manifold.cpp) ---------------------------------------------------------

class ShapeManifoldOptions:
    """Settings of a shape manifold."""

    layout: LayoutOptions
    """keyframe layout (LLE with k = ceil(n/2) by default)"""
    relax_layout: bool
    """where the domain over a computed layout folds or nearly folds (ShapeDomain.least_area_ratio below
    1e-3), move its points towards relax_layout()'s drawing by the least of 1/4, 1/2, 3/4 or all of the
    way that clears it (default True); False keeps the raw layout always; given keyframe_points are used
    as given"""
    surface: LoopSurfaceOptions
    """exact (default) or progressive interpolation"""
    reconstruction: ReconstructionOptions
    """reconstruction of sample(); preview() always runs fast mode"""
    domain_tessellation: int
    """tessellation rate of each control face, for point location and drawing"""
    hold_still_vertices: bool
    """hold the vertices that no keyframe moves (within 1e-3 of their mean edge length) exactly where the
    keyframes have them in every frame, the rest following smoothly (default True)"""
    carry_small_pieces: bool
    """carry each piece that sits next to a larger one (eyelash cards, eyes) with the larger piece's surface
    there, so that it neither sinks into nor floats off it between keys (default True)"""
    def __init__(self, *, layout: LayoutOptions = ..., relax_layout: bool = ..., surface: LoopSurfaceOptions = ...,
                 reconstruction: ReconstructionOptions = ..., domain_tessellation: int = ...,
                 hold_still_vertices: bool = ..., carry_small_pieces: bool = ...) -> None: ...

class ShapeManifold:
    """Keyframes -> layout -> Delaunay control mesh -> interpolating Loop surface in shape space -> 2D domain
    (paper sections 3-4). A domain point yields n weights c over the keyframes; its shape is sum_j c_j F_j,
    placed on sum_j c_j X_j. preview() calls from several threads at once run one after another."""

    def __init__(self, topology: MeshTopology, keyframes: npt.ArrayLike, options: ShapeManifoldOptions = ...,
                 keyframe_points: npt.ArrayLike | None = None) -> None:
        """keyframes (n, #V, 3), n >= 3; keyframe_points (n, 2) overrides the computed layout, a row of two NaN
        keeping that keyframe's computed point. Raises ValueError for fewer than 3 keyframes, wrong shapes, NaN
        or coordinates above 1e30 in magnitude (naming the keyframes row), a keyframe_points row with one NaN,
        keyframes of identical shape, or a degenerate layout."""
    @property
    def keyframe_count(self) -> int: ...
    @property
    def features(self) -> _Float64Array:
        """(n, 2#E) keyframe features over the edges of welded_topology (a copy)"""
    @property
    def keyframe_points(self) -> _Float64Array:
        """(n, 2) keyframe positions in the domain"""
    @property
    def control_triangles(self) -> _Int32Array:
        """(#T, 3) Delaunay control mesh over the keyframe points"""
    @property
    def surface(self) -> LoopSurface: ...
    @property
    def domain(self) -> ShapeDomain: ...
    @property
    def topology(self) -> MeshTopology:
        """the connectivity of the keyframes, as given"""
    @property
    def welded_topology(self) -> MeshTopology:
        """the connectivity the manifold works on: topology with the vertices that coincide in every keyframe joined
        (the seams of a mesh cut open at its UV seams, doubled vertices on edges of no length); features are over
        its edges"""
    @property
    def seam_vertex_count(self) -> int:
        """number of vertices joined to another that coincides with them in every keyframe (0: none)"""
    def weights_at(self, point: npt.ArrayLike) -> _Float64Array:
        """(n,) weights over the keyframes at a 2D domain point (outside points snap to the outline)."""
    def features_for(self, weights: npt.ArrayLike) -> _Float64Array:
        """(2#E,) features sum_j c_j F_j; where negative weights would flip a triangle that is thin in the keyframes
        (lengths breaking a triangle inequality), its edges are pulled towards the convex blend of the keyframes of
        positive weight until its tangent lengths keep half of that blend's (continuous in the weights; convex
        blends are never changed). Raises ValueError unless the weights are finite, one per keyframe, summing to 1."""
    def reference_for(self, weights: npt.ArrayLike) -> _Float64Array:
        """(#V, 3) vertex-space blend sum_j c_j X_j. Raises ValueError as features_for()."""
    def set_reconstruction_options(self, options: ReconstructionOptions) -> None:
        """Changes the reconstruction options of sample() and preview() (preview stays fast) without rebuilding:
        the factorisations are kept, warm starts forgotten. Raises ValueError for options the constructor refuses."""
    def preview(self, point: npt.ArrayLike) -> tuple[_Float64Array, ReconstructionReport]:
        """Fast, warm-started shape at a 2D domain point. Releases the GIL."""
    def sample(
        self, points: npt.ArrayLike, threads: int = 0, cancellation: Cancellation | None = None
    ) -> tuple[_Float64Array, list[ReconstructionReport]]:
        """Frames at (m, 2) domain points with the options' reconstruction mode, on `threads` threads (0: all);
        a `cancellation` requested meanwhile stops them within a frame or an accurate iteration (Cancelled)."""
    def sample_weights(
        self, weights: npt.ArrayLike, threads: int = 0, cancellation: Cancellation | None = None
    ) -> tuple[_Float64Array, list[ReconstructionReport]]:
        """Frames of (m, n) weights over the keyframes, as sample() (a KeyframeSequence's: sample_sequence()).
        Raises ValueError naming the row whose weights do not sum to 1 (to 1e-6 of the sum of their magnitudes)."""
    def preview_weights(self, weights: npt.ArrayLike) -> tuple[_Float64Array, ReconstructionReport]:
        """Fast, warm-started shape of (n,) weights (summing to 1, else ValueError). Releases the GIL."""
    def sample_sequence(
        self, sequence: KeyframeSequence, parameters: npt.ArrayLike, threads: int = 0,
        cancellation: Cancellation | None = None,
    ) -> tuple[_Float64Array, list[ReconstructionReport]]:
        """Frames of a KeyframeSequence at (m,) parameters, as sample(): its blend_along() of the keyframes' lengths
        and angles and of their positions, so that what two consecutive keys agree on stays still between them (a
        face rig's mouth while its brows key plays), placed by weights_along(). Raises ValueError for a sequence over
        another number of keyframes or a parameter outside it. Releases the GIL."""
    def preview_sequence(self, sequence: KeyframeSequence, parameter: float) -> tuple[_Float64Array, ReconstructionReport]:
        """Fast, warm-started shape of a KeyframeSequence at s, as sample_sequence() blends it: (positions (#V, 3),
        ReconstructionReport). Releases the GIL."""
    @property
    def shape_metric(self) -> _Float64Array:
        """(n, n) Gram matrix of the keyframes' shape-change features (layout features, the pieces' placement and the
        whole mesh's rigid motion): sqrt(d @ G @ d) is the shape change of a step d."""
    def even_speed(self, sequence: KeyframeSequence) -> KeyframeSequence:
        """The sequence with each key's velocity evened out by the keyframes' vertex motion
        (KeyframeSequence.with_even_speed under the Gram matrix of their positions): where it turns at a key,
        as a cycle's keys do, its motion would otherwise slow there and rush between (distinct poses then
        rush through their keys; --even-speed). Raises ValueError for a sequence over another number of
        keyframes."""
    def sequence_parameters(self, sequence: KeyframeSequence, count: int, spacing: PathSpacing = ...) -> _Float64Array:
        """(count,) parameters of a KeyframeSequence in equal steps of s, of its drawn curve or of shape change."""
    def path_parameters(self, path: InterpolatingSpline, count: int, spacing: PathSpacing = ...) -> _Float64Array:
        """(count,) parameters of a domain path as InterpolatingSpline.sample_parameters(), also by ShapeChange."""

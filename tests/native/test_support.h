#pragma once
// Shared fixtures of the native tests: procedural meshes that exercise one topological situation each,
// deformations with a known answer (twist, curl), random rigid motions, and the shared keyframe sets.

#include "shape_manifold/mesh_features.h"
#include "shape_manifold/mesh_topology.h"
#include "shape_manifold/rigid_alignment.h"

#include <gtest/gtest.h>

#include <cstddef>
#include <limits>
#include <ostream>
#include <random>
#include <string>
#include <vector>

namespace shape_manifold::test {

/// One pose of a polygon mesh in Blender's layout (see MeshTopology::from_polygons).
struct TestMesh {
  Points positions;
  std::vector<int> corners;
  std::vector<int> sizes;

  int vertex_count() const { return static_cast<int>(positions.rows()); }
  MeshTopology topology() const;
};

/// Closed unit sphere: an icosahedron refined `subdivisions` times, every face wound outwards.
TestMesh icosphere(int subdivisions);
/// Flat cloth in z = 0 over [0, nx] x [0, ny], two triangles per unit cell, wound counter-clockwise
/// seen from +z. Vertex (i, j) has index j * (nx + 1) + i.
TestMesh open_grid(int nx, int ny);
/// The cells of open_grid() as quads (polygons of 4 corners).
TestMesh quad_grid(int nx, int ny);
/// Closed prism of `rings` rings of `sides` vertices: two `sides`-gon caps and quad walls, outwards.
TestMesh ngon_prism(int sides, int rings);
/// A sphere and a grid far apart: two connected pieces.
TestMesh two_pieces();
/// A grid with a fin: a third triangle on one interior edge, which becomes the one non-manifold edge.
TestMesh non_manifold_fin();
/// `mesh` with one extra vertex on no face, inserted at index `index` (later indices shift up).
TestMesh with_loose_vertex(TestMesh mesh, int index);
/// `mesh` with the winding of every `every`-th polygon reversed (never polygon 0, which the topology
/// keeps as it is). Returns the number of polygons reversed through `reversed`.
TestMesh with_flipped_faces(TestMesh mesh, int every, int* reversed = nullptr);
/// Both meshes as one (the second's vertices numbered after the first's).
TestMesh combined(const TestMesh& first, const TestMesh& second);
/// `mesh` cut open where the polygons with a centroid above `at` along `axis` meet the others, as a glTF
/// import or a game export splits a mesh at its UV seams: those polygons get copies of the vertices they
/// share with the others, appended in order; `copied` (if given) receives the vertex each copy copies.
TestMesh split_along(const TestMesh& mesh, int axis, double at, std::vector<int>* copied = nullptr);
/// A pose of the mesh split_along() cut (its #V x 3 positions) with the copies' rows appended.
Points with_copies(const Points& pose, const std::vector<int>& copied);

/// A smooth, generic, non-rigid deformation: moves every procedural mesh off its symmetric, flat or
/// planar special case so that no feature is accidentally 0 or equal to another.
Points wobbled(const Points& positions);

/// A closed box bar along z from 0 to `length`: `segments + 1` square rings of 4 vertices (ring k holds
/// vertices 4k .. 4k + 3), triangulated walls and quad end caps.
struct Bar {
  TestMesh mesh;
  int segments = 0;
  double length = 0.0;
};
Bar box_bar(int segments, double length, double width);
/// The bar twisted about its axis by `angle` radians from the first ring to the last (linearly in z).
Points twisted(const Bar& bar, double angle);
/// Total twist (radians) of a bar pose: the accumulated signed turn of each ring about the bar's local
/// axis, from the first ring to the last. Independent of where the pose sits in space.
double twist_angle(const Bar& bar, const Points& positions);
/// Mean distance of ring `ring`'s vertices from their centroid: its cross-section size.
double ring_radius(const Bar& bar, const Points& positions, int ring);

/// A flat strip along x: `segments` unit segments long, `across` segments of width 0.25 wide
/// (an open grid; vertex (i, j) has index j * (segments + 1) + i).
struct Strip {
  TestMesh mesh;
  int segments = 0;
  int across = 0;
};
Strip flat_strip(int segments, int across);
/// The strip curled about its width direction into an arc that turns by `angle` radians from its first
/// segment to its last, every edge keeping its length (the turn is spread evenly over the inner rulings).
Points curled(const Strip& strip, double angle);
/// Total turn (radians) of a strip pose's centre line from its first segment to its last, accumulated
/// segment by segment about the local width direction.
double curl_angle(const Strip& strip, const Points& positions);

// Keyframes that move two separate parts of a mesh, as face shape keys move brows or mouth only: the
// rest pose, each part bent on its own, and both together. One part lies near the first corner of piece
// 0's bounding box, the other near the opposite corner; what lies between stays, and so do other pieces.
struct LocalKeys {
  MeshTopology topology;
  RowMatrix keyframes;
  std::vector<char> untouched;  // on a face, and every keyframe has it and its neighbours at the rest pose
};
/// Those keys for `mesh`: rest, the first part bent, the second part bent, both (n = 4, in that order).
LocalKeys local_keys(const TestMesh& mesh);
/// Keys of a mesh of several pieces: rest, piece 0 bent as in local_keys(), every other piece turned and
/// moved rigidly, both (n = 4, in that order).
LocalKeys piece_keys(const TestMesh& mesh);

/// A named procedural mesh in a generic (wobbled) pose, one per topological situation the core handles.
struct MeshFamily {
  std::string name;
  TestMesh mesh;
};
/// closed, boundary, quads, ngons, two_pieces, non_manifold_edge, loose_vertex, flipped_input.
const std::vector<MeshFamily>& mesh_families();
/// Test-name generator for suites whose parameter has a `name`.
template <typename Param>
std::string param_name(const ::testing::TestParamInfo<Param>& param) {
  return param.param.name;
}
/// Keeps gtest from dumping the bytes of a family when it names a parameter.
inline void PrintTo(const MeshFamily& family, std::ostream* out) { *out << family.name; }

/// Uniformly random rotation.
Eigen::Matrix3d random_rotation(std::mt19937& random);
/// Random rotation and a translation of up to `reach` per coordinate.
RigidMotion random_motion(std::mt19937& random, double reach);
/// Every vertex moved by `motion`.
Points moved(const Points& positions, const RigidMotion& motion);
/// Every coordinate offset by a uniform random amount in [-amount, amount].
Points jittered(const Points& positions, double amount, std::mt19937& random);
/// Largest distance between corresponding vertices, without any alignment.
double max_vertex_distance(const Points& a, const Points& b);
/// Mean edge length of a pose: the natural unit for perturbations and finite-difference steps.
double mean_edge_length(const MeshTopology& topology, const Points& positions);
/// Area of triangle t of the topology in a pose.
double triangle_area(const MeshTopology& topology, const Points& positions, int t);

/// Stacks poses as rows of an n x 3#V matrix (each pose flattened row-major), pose_features()' layout.
RowMatrix stack_poses(const std::vector<Points>& poses);
/// Row `row` of such a stack as #V x 3 positions.
Points unstack_pose(const RowMatrix& stack, Eigen::Index row);

/// The shared keyframe sets' folder (compile definition SHAPE_MANIFOLD_DATASETS).
std::string datasets_root();
/// Whether `folder` (e.g. "lion-poses") exists under datasets_root().
bool dataset_available(const std::string& folder);

/// The poses of one shared set, read with read_mesh(): one face list, one #V x 3 matrix per file.
struct PoseSet {
  std::string folder;
  std::vector<std::string> files;
  std::vector<int> corners;
  std::vector<int> sizes;
  std::vector<Points> poses;

  MeshTopology topology() const;
};
/// Reads the mesh files (.obj, .off) of `folder` in name order, at most `max_poses` of them, and checks
/// that they share one face list. @throws std::runtime_error if they do not or the folder holds none.
PoseSet load_pose_set(const std::string& folder, std::size_t max_poses = std::numeric_limits<std::size_t>::max());

}  // namespace shape_manifold::test

/// Skips the current test, saying why, where the shared data sets are absent (a user's clone).
#define SKIP_WITHOUT_DATASET(folder)                                                                  \
  if (!::shape_manifold::test::dataset_available(folder))                                           \
  GTEST_SKIP() << "shared data set '" << (folder) << "' not found under "                           \
               << ::shape_manifold::test::datasets_root() << " (it is not part of the repository)"

#pragma once
// Pose sets for the benchmarks: a folder of keyframe files read in name order, and midpoint
// refinement of a whole set with one shared topology (for meshes larger than the shared data).

#include "shape_manifold/mesh_features.h"
#include "shape_manifold/mesh_io.h"

#include <string>
#include <vector>

namespace shape_manifold::benchmarks {

struct PoseSet {
  std::string name;
  std::vector<std::string> files;  // the pose files, in the order of the rows of poses (empty once refined)
  std::vector<int> corner_vertices, polygon_sizes;
  RowMatrix poses;  // n x 3#V
  int vertex_count() const { return static_cast<int>(poses.cols() / 3); }
};

// Every .obj/.off/.ply file in `folder` (name order; rest and reference shapes count as poses).
// Throws std::invalid_argument if the folder holds no poses or they disagree in vertex count.
PoseSet read_pose_set(const std::string& name, const std::string& folder);

// Splits every triangle into four at its edge midpoints, the same way for every pose.
// Requires a triangle mesh (polygon sizes all 3).
PoseSet refine_midpoints(const PoseSet& set);

// Adds `count` separate small quads (a character's hair cards or eyelashes: many pieces of a few
// vertices), each a square of 1/200 of the first pose's bounding-box diagonal carried, unturned, by one
// vertex of the set (spread evenly over the vertex order) in every pose.
PoseSet add_cards(const PoseSet& set, int count);

// The command-line argument after flag argv[i], advancing i to it. Throws std::invalid_argument naming
// the flag when there is none.
std::string flag_value(int argc, char** argv, int& i);
// flag_value() read as a whole number.
long flag_number(int argc, char** argv, int& i);

}  // namespace shape_manifold::benchmarks

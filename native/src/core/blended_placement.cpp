#include "core/blended_placement.h"

#include "shape_manifold/rigid_alignment.h"
#include "solvers/frame_solver.h"  // nearest_rotation

#include <Eigen/Geometry>

namespace shape_manifold::detail {

KeyBlend weighted_blend(const Eigen::Ref<const Eigen::VectorXd>& weights, const std::vector<int>& keys) {
  Eigen::VectorXd used(static_cast<Eigen::Index>(keys.size()));
  for (std::size_t i = 0; i < keys.size(); ++i) used[static_cast<Eigen::Index>(i)] = weights[keys[i]];
  used /= used.sum();
  return [used](const RowMatrix& values, int) -> Eigen::VectorXd { return values.transpose() * used; };
}

Eigen::Vector3d rotation_log(const Eigen::Matrix3d& rotation) {
  const Eigen::AngleAxisd turn(rotation);
  return turn.angle() * turn.axis();
}

Eigen::Matrix3d rotation_exp(const Eigen::Vector3d& turn) {
  const double angle = turn.norm();
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, turn / angle).toRotationMatrix();
}

Eigen::Matrix3d blended_rotation(const std::vector<Eigen::Matrix3d>& rotations, const KeyBlend& blend) {
  const Eigen::Index n = static_cast<Eigen::Index>(rotations.size());
  RowMatrix entries(n, 9);
  for (Eigen::Index j = 0; j < n; ++j) entries.row(j) = rotations[j].reshaped<Eigen::RowMajor>().transpose();
  const Eigen::VectorXd chordal = blend(entries, 9);
  Eigen::Matrix3d mean = nearest_rotation(chordal.reshaped<Eigen::RowMajor>(3, 3));
  constexpr int kMostSteps = 20;
  RowMatrix turns(n, 3);
  for (int step = 0; step < kMostSteps; ++step) {
    for (Eigen::Index j = 0; j < n; ++j) turns.row(j) = rotation_log(mean.transpose() * rotations[j]).transpose();
    const Eigen::Vector3d turn = blend(turns, 3);
    mean = mean * rotation_exp(turn);
    if (turn.norm() < 1e-14) break;
  }
  return mean;
}

namespace {

// place_on_blended_keyframes() for the rows of one piece: its rotation is the blend of its rigid fits
// onto the keys, its centroid goes to the blend of where each fit takes it.
void place_piece(const std::vector<int>& rows, Eigen::Ref<Points> positions, const Eigen::Ref<const RowMatrix>& keyframes,
                 const std::vector<int>& keys, const KeyBlend& blend, const Eigen::Ref<const Eigen::VectorXd>& placement_weights) {
  const Eigen::Index V = positions.rows();
  double total = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int v : rows) {
    const double weight = placement_weights.size() == 0 ? 1.0 : placement_weights[v];
    total += weight;
    centroid += weight * positions.row(v).transpose();
  }
  if (!(total > 0.0)) return;
  centroid /= total;
  std::vector<Eigen::Matrix3d> rotations(keys.size());
  RowMatrix destinations(static_cast<Eigen::Index>(keys.size()), 3);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const RigidMotion fit =
        fit_rigid_motion(positions, Eigen::Map<const Points>(keyframes.row(keys[i]).data(), V, 3), placement_weights, rows);
    rotations[i] = fit.rotation;
    destinations.row(static_cast<Eigen::Index>(i)) = (fit.rotation * centroid + fit.translation).transpose();
  }
  const Eigen::Vector3d destination = blend(destinations, 3);
  const Eigen::Matrix3d rotation = blended_rotation(rotations, blend);
  for (int v : rows) positions.row(v) = (rotation * (positions.row(v).transpose() - centroid) + destination).transpose();
}

}  // namespace

void place_on_blended_keyframes(const MeshTopology& topology, Eigen::Ref<Points> positions,
                                const Eigen::Ref<const RowMatrix>& keyframes, const std::vector<int>& keys,
                                const KeyBlend& blend, const Eigen::Ref<const Eigen::VectorXd>& placement_weights) {
  const int V = topology.vertex_count();
  std::vector<int> loose;
  const std::vector<std::vector<int>> pieces = piece_vertices(topology, &loose);
  if (!loose.empty()) {
    RowMatrix at_keys(static_cast<Eigen::Index>(keys.size()), 3 * static_cast<Eigen::Index>(loose.size()));
    for (std::size_t k = 0; k < keys.size(); ++k) {
      const Eigen::Map<const Points> keyframe(keyframes.row(keys[k]).data(), V, 3);
      for (std::size_t i = 0; i < loose.size(); ++i) {
        at_keys.row(static_cast<Eigen::Index>(k)).segment<3>(3 * static_cast<Eigen::Index>(i)) = keyframe.row(loose[i]);
      }
    }
    const Eigen::VectorXd blended = blend(at_keys, 3);
    for (std::size_t i = 0; i < loose.size(); ++i) positions.row(loose[i]) = blended.segment<3>(3 * static_cast<Eigen::Index>(i)).transpose();
  }
  for (const auto& rows : pieces) place_piece(rows, positions, keyframes, keys, blend, placement_weights);
}

}  // namespace shape_manifold::detail

/// @file loop_surface.cpp
/// Loop surface as weights over keyframes (paper section 4.2) on OpenSubdiv's Bfr evaluation.

#include "shape_manifold/loop_surface.h"

#include <opensubdiv/bfr/refinerSurfaceFactory.h>
#include <opensubdiv/bfr/surface.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>
#include <vector>

namespace shape_manifold {

namespace osd = OpenSubdiv;

namespace detail {

/// The limit surface over one control face: OpenSubdiv's patch over its control points (the face's
/// neighbourhood) and what each control point is made of in keyframes.
struct FacePatch {
  osd::Bfr::Surface<double> surface;
  /// n x k: column i holds the keyframe weights of the face's control point i (a row of M).
  Eigen::MatrixXd control_point_weights;
};

struct LoopSurfaceData {
  int vertex_count = 0;
  Triangles triangles;
  LoopSurfaceOptions options;
  std::vector<FacePatch> patches;
  Eigen::MatrixXd limit_matrix;
  Eigen::MatrixXd control_matrix;
  double interpolation_residual = 0.0;
  std::vector<std::tuple<int, double, double>> vertex_locations;
};

}  // namespace detail

namespace {

using Refiner = osd::Far::TopologyRefiner;
using RefinerFactory = osd::Far::TopologyRefinerFactory<osd::Far::TopologyDescriptor>;

/// Depth to which Bfr refines around extraordinary vertices before approximating the rest by Gregory
/// triangles: the approximated region shrinks by 2 per level. OpenSubdiv's default is 2; 4 leaves
/// 1/16 of the parameter range at each extraordinary corner, at a small one-off cost.
constexpr int kApproximationLevel = 4;

/// Parameters within this distance outside the triangle are rounding of computed values (a point on a
/// side computed as (1 - t, t)), not errors.
constexpr double kParameterSlack = 1e-12;

void check_triangles(int vertex_count, const Eigen::Ref<const Triangles>& triangles) {
  if (vertex_count < 3) {
    throw std::invalid_argument("LoopSurface needs at least 3 vertices, got " + std::to_string(vertex_count));
  }
  if (triangles.rows() == 0) throw std::invalid_argument("LoopSurface needs at least one triangle");
  // MeshTopology checks indices and repeated corners, and finds edges, orientation and loose vertices.
  const TopologyReport report = MeshTopology::from_triangles(vertex_count, triangles).report();
  if (report.non_manifold_edge_count > 0) {
    throw std::invalid_argument("control mesh has " + std::to_string(report.non_manifold_edge_count) +
                                " edge(s) shared by three or more triangles");
  }
  if (report.reoriented_triangle_count > 0 || report.seam_edge_count > 0) {
    throw std::invalid_argument("control triangles are not consistently oriented (neighbours must traverse their "
                                "shared edge in opposite directions)");
  }
  if (report.loose_vertex_count > 0) {
    throw std::invalid_argument("control mesh has " + std::to_string(report.loose_vertex_count) +
                                " vertex(es) on no triangle: every keyframe must be a vertex of a triangle");
  }
}

/// OpenSubdiv's Loop topology: boundary edges are infinitely sharp creases (cubic B-spline boundary
/// curves) and boundary vertices with a single face are corners (VTX_BOUNDARY_EDGE_AND_CORNER).
std::unique_ptr<Refiner> make_refiner(int vertex_count, const Triangles& triangles) {
  const std::vector<int> sizes(static_cast<std::size_t>(triangles.rows()), 3);
  osd::Far::TopologyDescriptor descriptor;
  descriptor.numVertices = vertex_count;
  descriptor.numFaces = static_cast<int>(triangles.rows());
  descriptor.numVertsPerFace = sizes.data();
  descriptor.vertIndicesPerFace = triangles.data();  // row-major #T x 3: face after face
  osd::Sdc::Options rules;
  rules.SetVtxBoundaryInterpolation(osd::Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
  const RefinerFactory::Options loop(osd::Sdc::SCHEME_LOOP, rules);
  std::unique_ptr<Refiner> refiner(RefinerFactory::Create(descriptor, loop));
  if (!refiner) throw std::invalid_argument("OpenSubdiv rejected the control mesh topology");
  return refiner;
}

std::vector<osd::Bfr::Surface<double>> make_face_surfaces(const Refiner& refiner) {
  osd::Bfr::RefinerSurfaceFactory<>::Options options;
  options.SetApproxLevelSmooth(kApproximationLevel);
  const osd::Bfr::RefinerSurfaceFactory<> factory(refiner, options);
  std::vector<osd::Bfr::Surface<double>> surfaces(static_cast<std::size_t>(factory.GetNumFaces()));
  for (int face = 0; face < factory.GetNumFaces(); ++face) {
    if (!factory.InitVertexSurface(face, &surfaces[face])) {
      throw std::runtime_error("OpenSubdiv found no limit surface for control face " + std::to_string(face));
    }
  }
  return surfaces;  // each Surface keeps what it needs: the factory and refiner may go
}

std::vector<int> control_point_indices(const osd::Bfr::Surface<double>& surface) {
  std::vector<int> indices(static_cast<std::size_t>(surface.GetNumControlPoints()));
  surface.GetControlPointIndices(indices.data());
  return indices;
}

/// Corner k of a face sits at (u, v) = (k == 1, k == 2) (Bfr::Parameterization TRI).
std::vector<std::tuple<int, double, double>> first_corners(int vertex_count, const Triangles& triangles) {
  std::vector<std::tuple<int, double, double>> locations(static_cast<std::size_t>(vertex_count), {-1, 0.0, 0.0});
  for (int face = static_cast<int>(triangles.rows()) - 1; face >= 0; --face) {  // the lowest face wins
    for (int corner = 0; corner < 3; ++corner) {
      locations[triangles(face, corner)] = {face, corner == 1 ? 1.0 : 0.0, corner == 2 ? 1.0 : 0.0};
    }
  }
  return locations;
}

/// B: row i is the limit stencil of the surface at control vertex i (the paper's limit masks, section
/// 4.2). Evaluating OpenSubdiv's own surface there makes B consistent with the refinement OpenSubdiv
/// applies, and those are the rules honoured here. In the interior they agree with the paper's Fig. 2(a):
/// weight w_k = 3 / (8 - 8 (3/8 + cos(2 pi / k) / 4)^2) on the vertex, (1 - w_k) / k on each neighbour
/// (1/2 and 1/12 for k = 6). At the boundary the paper's masks (Fig. 2(b)-(g), after Hoppe et al. [13])
/// tell regular from irregular boundary vertices, e.g. Hoppe's (v_a + 3 v + v_b) / 5, which belongs to
/// a 3/8-5/8 boundary edge rule; OpenSubdiv gives every boundary vertex of two or more faces the cubic
/// B-spline crease mask (v_a + 4 v + v_b) / 6, whatever its valence, and single-face vertices are
/// corners (mask v).
Eigen::MatrixXd limit_stencil_matrix(int vertex_count, const std::vector<osd::Bfr::Surface<double>>& surfaces,
                                     const std::vector<std::tuple<int, double, double>>& locations) {
  Eigen::MatrixXd limit = Eigen::MatrixXd::Zero(vertex_count, vertex_count);
  std::vector<double> stencil;
  for (int vertex = 0; vertex < vertex_count; ++vertex) {
    const auto [face, u, v] = locations[vertex];
    const osd::Bfr::Surface<double>& surface = surfaces[face];
    const std::vector<int> indices = control_point_indices(surface);
    stencil.resize(indices.size());
    const double uv[2] = {u, v};
    surface.EvaluateStencil(uv, stencil.data());
    for (std::size_t i = 0; i < indices.size(); ++i) limit(vertex, indices[i]) += stencil[i];
  }
  return limit;
}

/// Exact interpolation: control points P = B^-1 Q satisfy B P = Q, the limit passes through every Q_j.
Eigen::MatrixXd exact_control_matrix(const Eigen::MatrixXd& limit) {
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(limit);
  const double reciprocal_condition = lu.rcond();
  if (!(reciprocal_condition > 1e-12)) {
    throw std::runtime_error("limit matrix B is singular (reciprocal condition number " +
                             std::to_string(reciprocal_condition) + "): the keyframes cannot be interpolated");
  }
  return lu.inverse();
}

/// Progressive interpolation converges iff the spectral radius of I - B is below 1, that is every
/// eigenvalue lambda of B has |1 - lambda| < 1 (for real eigenvalues: lambda in (0, 2)).
void require_progressive_convergence(const Eigen::MatrixXd& limit) {
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(limit, false);
  if (solver.info() != Eigen::Success) throw std::runtime_error("eigenvalues of the limit matrix B did not converge");
  const Eigen::VectorXcd eigenvalues = solver.eigenvalues();
  Eigen::Index worst = 0;
  const double radius = (eigenvalues.array() - std::complex<double>(1.0, 0.0)).abs().maxCoeff(&worst);
  if (radius >= 1.0 - 1e-12) {
    const std::complex<double> lambda = eigenvalues[worst];
    throw std::runtime_error("progressive interpolation (paper eq (3)) would diverge: the limit matrix B has the "
                             "eigenvalue " + std::to_string(lambda.real()) + " + " + std::to_string(lambda.imag()) +
                             "i, |1 - lambda| = " + std::to_string(radius) +
                             " >= 1 (real eigenvalues must lie in (0, 2)); use InterpolationMode::Exact");
  }
}

/// Paper eq (3), P_t = P_{t-1} + (Q - B P_{t-1}) = Q + (I - B) P_{t-1} with P_0 = Q, is linear in Q:
/// P_t = M_t Q with M_0 = I and M_t = I + (I - B) M_{t-1}, so M_T = sum_{t=0..T} (I - B)^t and the
/// residual Q - B P_T is (I - B)^(T+1) Q (B M_T = I - (I - B)^(T+1), a telescoping sum).
Eigen::MatrixXd progressive_control_matrix(const Eigen::MatrixXd& limit, int steps) {
  require_progressive_convergence(limit);
  const Eigen::Index n = limit.rows();
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd contraction = identity - limit;
  Eigen::MatrixXd control = identity;
  for (int step = 1; step <= steps; ++step) control = identity + contraction * control;
  return control;
}

/// Columns of M^T for the face's control points, so that a stencil s over them gives keyframe weights
/// M^T s (the surface point sum_i s_i P_i with P = M Q).
Eigen::MatrixXd control_point_weights(const osd::Bfr::Surface<double>& surface, const Eigen::MatrixXd& control) {
  const std::vector<int> indices = control_point_indices(surface);
  Eigen::MatrixXd weights(control.cols(), static_cast<Eigen::Index>(indices.size()));
  for (std::size_t i = 0; i < indices.size(); ++i) {
    weights.col(static_cast<Eigen::Index>(i)) = control.row(indices[i]).transpose();
  }
  return weights;
}

}  // namespace

LoopSurface::LoopSurface(int vertex_count, const Eigen::Ref<const Triangles>& triangles,
                         const LoopSurfaceOptions& options) {
  check_triangles(vertex_count, triangles);
  if (options.interpolation == InterpolationMode::Progressive && options.progressive_steps < 0) {
    throw std::invalid_argument("progressive_steps must be >= 0, got " + std::to_string(options.progressive_steps));
  }
  auto data = std::make_shared<detail::LoopSurfaceData>();
  data->vertex_count = vertex_count;
  data->triangles = triangles;
  data->options = options;
  std::vector<osd::Bfr::Surface<double>> surfaces = make_face_surfaces(*make_refiner(vertex_count, data->triangles));
  data->vertex_locations = first_corners(vertex_count, data->triangles);
  data->limit_matrix = limit_stencil_matrix(vertex_count, surfaces, data->vertex_locations);
  data->control_matrix = options.interpolation == InterpolationMode::Exact
                             ? exact_control_matrix(data->limit_matrix)
                             : progressive_control_matrix(data->limit_matrix, options.progressive_steps);
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(vertex_count, vertex_count);
  data->interpolation_residual = (data->limit_matrix * data->control_matrix - identity).cwiseAbs().maxCoeff();
  data->patches.reserve(surfaces.size());
  for (osd::Bfr::Surface<double>& surface : surfaces) {
    Eigen::MatrixXd weights = control_point_weights(surface, data->control_matrix);
    data->patches.push_back({std::move(surface), std::move(weights)});
  }
  data_ = std::move(data);
}

int LoopSurface::vertex_count() const { return data_->vertex_count; }
int LoopSurface::face_count() const { return static_cast<int>(data_->triangles.rows()); }
const Triangles& LoopSurface::triangles() const { return data_->triangles; }
const LoopSurfaceOptions& LoopSurface::options() const { return data_->options; }
const Eigen::MatrixXd& LoopSurface::limit_matrix() const { return data_->limit_matrix; }
const Eigen::MatrixXd& LoopSurface::control_matrix() const { return data_->control_matrix; }
double LoopSurface::interpolation_residual() const { return data_->interpolation_residual; }

std::tuple<int, double, double> LoopSurface::vertex_location(int vertex) const {
  if (vertex < 0 || vertex >= data_->vertex_count) {
    throw std::invalid_argument("vertex " + std::to_string(vertex) + " is outside [0, " +
                                std::to_string(data_->vertex_count) + ")");
  }
  return data_->vertex_locations[vertex];
}

void LoopSurface::evaluate(int face, double u, double v, Eigen::VectorXd& weights, Eigen::VectorXd* du,
                           Eigen::VectorXd* dv) const {
  if (face < 0 || face >= face_count()) {
    throw std::invalid_argument("face " + std::to_string(face) + " is outside [0, " + std::to_string(face_count()) +
                                ")");
  }
  if (!std::isfinite(u) || !std::isfinite(v) || u < -kParameterSlack || v < -kParameterSlack ||
      u + v > 1.0 + kParameterSlack) {
    throw std::invalid_argument("(u, v) = (" + std::to_string(u) + ", " + std::to_string(v) +
                                ") is outside the parameter triangle u >= 0, v >= 0, u + v <= 1");
  }
  u = std::max(u, 0.0);
  v = std::max(v, 0.0);
  const double sum = u + v;
  const double uv[2] = {sum > 1.0 ? u / sum : u, sum > 1.0 ? v / sum : v};

  const detail::FacePatch& patch = data_->patches[face];
  const Eigen::Index k = patch.control_point_weights.cols();
  thread_local std::vector<double> stencils;  // reused: no allocation per call
  stencils.resize(static_cast<std::size_t>(3 * k));
  double* position = stencils.data();
  double* along_u = position + k;
  double* along_v = along_u + k;
  if (du || dv) {
    patch.surface.EvaluateStencil(uv, position, along_u, along_v);
  } else {
    patch.surface.EvaluateStencil(uv, position);
  }
  using Stencil = Eigen::Map<const Eigen::VectorXd>;
  weights.noalias() = patch.control_point_weights * Stencil(position, k);
  if (du) du->noalias() = patch.control_point_weights * Stencil(along_u, k);
  if (dv) dv->noalias() = patch.control_point_weights * Stencil(along_v, k);
}

}  // namespace shape_manifold

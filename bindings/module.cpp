/// @file module.cpp
/// The extension module shape_manifold._native. Import it through the package `shape_manifold`.
///
/// Errors: the core throws std::invalid_argument for bad input and std::runtime_error when a solve
/// or a file write fails. pybind11's built-in translation already raises ValueError and RuntimeError
/// for exactly these (tests/python/test_errors.py checks both); only Cancelled, thrown by a computation
/// whose Cancellation was requested, gets a Python exception of its own (bind_cancellation).

#include "bindings.h"
#include "value_copies.h"

#include "shape_manifold/bspline_path.h"
#include "shape_manifold/keyframe_sequence.h"
#include "shape_manifold/loop_surface.h"
#include "shape_manifold/mesh_reconstruction.h"
#include "shape_manifold/rigid_alignment.h"
#include "shape_manifold/shape_layout.h"
#include "shape_manifold/shape_manifold.h"

PYBIND11_MODULE(_native, module) {
  using namespace shape_manifold::bindings;
  module.doc() =
      "Shape Manifold core: mesh topology, edge-length and dihedral-angle features, reconstruction of "
      "meshes from (blended) features, shell energy, rigid alignment and mesh files. Arrays are numpy "
      "arrays: positions (#V, 3) float, features (2#E,) float (angles then lengths), indices int.";
  bind_cancellation(module);
  bind_mesh_topology(module);
  bind_mesh_features(module);
  bind_mesh_reconstruction(module);
  bind_shell_energy(module);
  bind_rigid_alignment(module);
  bind_mesh_io(module);
  bind_shape_layout(module);
  bind_loop_surface(module);
  bind_bspline_path(module);
  bind_keyframe_sequence(module);
  bind_path_ease(module);
  bind_shape_manifold(module);
  // The value types, which scripts copy (copy.copy, copy.deepcopy) to vary one setting.
  def_value_copies<shape_manifold::ReconstructionOptions>(module, "ReconstructionOptions");
  def_value_copies<shape_manifold::LayoutOptions>(module, "LayoutOptions");
  def_value_copies<shape_manifold::LoopSurfaceOptions>(module, "LoopSurfaceOptions");
  def_value_copies<shape_manifold::ShapeManifoldOptions>(module, "ShapeManifoldOptions");
  def_value_copies<shape_manifold::InterpolatingSpline>(module, "InterpolatingSpline");
  def_value_copies<shape_manifold::KeyframeSequence>(module, "KeyframeSequence");
  def_value_copies<shape_manifold::RigidMotion>(module, "RigidMotion");
}

#pragma once
/// @file bindings.h
/// One registration function per concept of the core; module.cpp calls them in dependency order
/// (a type must be registered before a function uses it as a default argument).

#include <pybind11/pybind11.h>

namespace shape_manifold::bindings {

/// Cancellation and the Cancelled exception.
void bind_cancellation(pybind11::module_& module);
/// MeshTopology, EdgeKind and TopologyReport.
void bind_mesh_topology(pybind11::module_& module);
/// dihedral_angle, mesh_features and pose_features.
void bind_mesh_features(pybind11::module_& module);
/// ReconstructionMode, ReconstructionOptions, ReconstructionReport, Reconstructor, reconstruct_mesh
/// and reconstruct_sequence.
void bind_mesh_reconstruction(pybind11::module_& module);
/// shell_energy.
void bind_shell_energy(pybind11::module_& module);
/// RigidMotion, fit_rigid_motion, align_pieces, max_distance_after_alignment and bounding_box_diagonal.
void bind_rigid_alignment(pybind11::module_& module);
/// read_mesh and write_obj.
void bind_mesh_io(pybind11::module_& module);
/// LayoutMethod, LayoutOptions, compute_layout and delaunay_triangulation.
void bind_shape_layout(pybind11::module_& module);
/// InterpolationMode, LoopSurfaceOptions, LoopSurface and ShapeDomain.
void bind_loop_surface(pybind11::module_& module);
/// InterpolatingSpline (paths through user points).
void bind_bspline_path(pybind11::module_& module);
/// KeyframeSequence (keyframes visited in order).
void bind_keyframe_sequence(pybind11::module_& module);
/// ease_path_ends (retiming of an open path's ends).
void bind_path_ease(pybind11::module_& module);
/// ShapeManifoldOptions and ShapeManifold.
void bind_shape_manifold(pybind11::module_& module);

}  // namespace shape_manifold::bindings

#pragma once
/// @file
/// Points (typically the smooth tongue surface) embedded in a hexahedral FEM mesh, so that they follow
/// its deformation: each point keeps the eight trilinear shape-function weights of one element (the
/// embedded-surface technique of ArtiSynth's voxelized tongue, Lloyd et al. / seed 002). Points outside
/// the voxel solid (the smooth surface lies up to about half a cell outside it) use the nearest element
/// with extrapolated coordinates, which still reproduces every affine motion of that element exactly.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "glossa/fem/mesh.hpp"

namespace glossa::vocal_tract {

/// Trilinear embedding of points in a hex8 mesh.
class SurfaceEmbedding {
 public:
  /// An empty embedding (no points).
  SurfaceEmbedding() = default;

  /// Embeds `points` (3 × n [m]) in the rest configuration of `mesh` (hex8 elements only).
  /// @throws std::invalid_argument if the mesh has no element or a non-hex8 element.
  SurfaceEmbedding(const fem::VolumeMesh& mesh, const Eigen::Matrix3Xd& points);

  /// Positions of the embedded points for node positions `nodes` (3 × mesh nodes [m]) into `points`
  /// (3 × n). No allocation when `points` already has the size.
  void apply(const Eigen::Matrix3Xd& nodes, Eigen::Matrix3Xd& points) const;

  /// Forces on the embedded points (3 × n [N]) carried to the nodes by the same weights (the transpose
  /// of apply(): virtual work and total force are preserved). Adds into `node_forces` (3 × mesh nodes).
  void add_forces(const Eigen::Matrix3Xd& point_forces, Eigen::Matrix3Xd& node_forces) const;

  /// Number of embedded points.
  int point_count() const { return static_cast<int>(element_.size()); }
  /// Element point i is embedded in.
  int element(int i) const { return element_[static_cast<std::size_t>(i)]; }
  /// Local coordinates ξ ∈ [0, 1]³ inside the element (outside that range when extrapolated).
  const Eigen::Vector3d& local_coordinates(int i) const { return local_[static_cast<std::size_t>(i)]; }
  /// The eight nodes of point i's element (the order of weights(i)).
  const std::array<int, 8>& nodes(int i) const { return nodes_[static_cast<std::size_t>(i)]; }
  /// The eight trilinear weights of point i (sum 1): point = Σ_k weights(i)[k] · x[nodes(i)[k]].
  const std::array<double, 8>& weights(int i) const { return weights_[static_cast<std::size_t>(i)]; }
  /// Largest distance of a local coordinate outside [0, 1] over all points (0 when all are inside).
  double max_extrapolation() const { return max_extrapolation_; }

 private:
  std::vector<int> element_;
  std::vector<Eigen::Vector3d> local_;
  std::vector<std::array<int, 8>> nodes_;
  std::vector<std::array<double, 8>> weights_;
  double max_extrapolation_ = 0.0;
};

}  // namespace glossa::vocal_tract

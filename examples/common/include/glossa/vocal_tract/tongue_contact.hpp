#pragma once
/// @file
/// Contact of the tongue with the rigid walls of the embedded vocal tract (palate with teeth ridge and
/// velum, pharyngeal wall) as a penalty glossa::fem::ForceField, so that the static and dynamic FEM
/// solves keep the tongue out of them instead of letting it pass through.
///
/// The contact points are the vertices of the smooth tongue surface, embedded in the hex mesh
/// (SurfaceEmbedding): p_i = Σ_k w_ik x_k. For each point within `search_distance` of a wall, with q
/// the closest point on the wall and n its outward pseudo-normal (libcontact, Bærentsen & Aanæs 2005),
/// the gap is g = (p − q)·n (negative inside the wall). A penetrating point (g < 0) gets the penalty
/// force f_i = k_i (q − p), k_i = stiffness_per_area · A_i with A_i a third of the rest area of the faces
/// around vertex i, so the penalty is a pressure proportional to the depth and independent of the
/// surface resolution. Inside a wall face q − p = −g n; along q − p rather than along the pseudo-normal,
/// the force stays continuous where the closest feature changes from a face to an edge or a vertex (the
/// pseudo-normal turns there, and −g n jumped by up to a few mN, which stalled Newton). The force
/// reaches the nodes through the embedding weights (f_k = w_ik f_i), and the tangent is the consistent
/// one, K_kl = Σ_i w_ik w_il k_i (I − ∂q/∂p) with ∂q/∂p = I − n nᵀ inside a face, t tᵀ on an edge of
/// direction t and 0 at a vertex, so that Newton converges quadratically once the contact set is
/// settled.

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "glossa/contact/closest_point.hpp"
#include "glossa/fem/force_field.hpp"
#include "glossa/vocal_tract/surface_embedding.hpp"
#include "glossa/vocal_tract/triangle_mesh.hpp"

namespace glossa::vocal_tract {

/// Options of TongueContactField.
struct TongueContactOptions {
  /// Penalty pressure per metre of penetration [Pa/m]. 2e7: a contact pressure of 10 kPa (far above what
  /// activations ≤ 0.5 of the embedded tongue press with) costs 0.5 mm of penetration.
  double stiffness_per_area = 2e7;
  /// Only points closer than this to a wall are tested [m]; it must exceed the deepest penetration the
  /// solve can pass through (the walls are 5–6 mm thick sheets).
  double search_distance = 0.004;

  /// Whether the options are usable; `why` receives the reason.
  bool is_valid(std::string* why) const;
};

/// What the contact does at one configuration.
struct ContactState {
  int active_points = 0;         ///< surface points inside a wall
  double max_penetration = 0.0;  ///< deepest penetration [m] (≥ 0)
  int deepest_point = -1;        ///< its surface vertex, −1 when there is no contact
  double total_force = 0.0;      ///< magnitude of the summed contact force [N]
};

/// Penalty contact of the embedded tongue surface with rigid closed walls.
class TongueContactField : public fem::ForceField {
 public:
  /// `embedding` embeds `rest_surface`'s vertices in the FEM mesh; `walls` are closed, outward surfaces
  /// (observed only while constructing: the field keeps its own search trees).
  /// @throws std::invalid_argument on invalid options, a size mismatch or an open wall surface.
  TongueContactField(const SurfaceEmbedding& embedding, const TriangleMesh& rest_surface,
                     const std::vector<const TriangleMesh*>& walls, const TongueContactOptions& options = {});

  /// Every node pair of each contact point's element.
  void declare_pattern(std::vector<std::pair<int, int>>& pairs) const override;

  /// Penalty forces and their tangent (see the file comment); no damping. Allocation-free.
  void add_forces(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& v, Eigen::Matrix3Xd& f,
                  fem::BlockAccumulator* stiffness, fem::BlockAccumulator* damping) const override;

  /// Contact state at node positions x (3 × nodes) [m].
  ContactState state(const Eigen::Matrix3Xd& x) const;

  /// Penalty stiffness k_i of surface point i [N/m].
  double point_stiffness(int i) const { return stiffness_[static_cast<std::size_t>(i)]; }
  /// Number of contact points (surface vertices).
  int point_count() const { return static_cast<int>(stiffness_.size()); }
  /// The options.
  const TongueContactOptions& options() const { return options_; }

 private:
  // The closest wall point q within the search distance (of the wall penetrated deepest): gap, q − p
  // and ∂q/∂p; false when there is none.
  struct WallContact {
    double gap = 0.0;            // (p − q)·n with n the pseudo-normal (negative inside)
    Eigen::Vector3d to_surface;  // q − p [m]
    Eigen::Matrix3d dq_dp;       // derivative of q with respect to p
  };
  bool closest_wall(const Eigen::Vector3d& p, WallContact& contact) const;
  Eigen::Vector3d point(const Eigen::Matrix3Xd& x, int i) const;

  TongueContactOptions options_;
  std::vector<std::array<int, 8>> nodes_;
  std::vector<std::array<double, 8>> weights_;
  std::vector<double> stiffness_;
  std::vector<std::unique_ptr<contact::ClosestPointTree>> walls_;
};

}  // namespace glossa::vocal_tract

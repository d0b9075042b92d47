#pragma once
/// Closest points and signed distances of points to triangle meshes (used by libairway to register
/// airway vertices on the tongue and palate, seed 000 §3, and by the contact projection).

#include <Eigen/Core>
#include <array>
#include <glossa/contact/mesh_bvh.hpp>
#include <vector>

namespace glossa::contact {

/// Barycentric coordinates (λa, λb, λc), summing to 1 and each in [0, 1], of the point of triangle
/// (a, b, c) closest to p (all [m]); the point is λa a + λb b + λc c. Exact region classification
/// (vertex, edge or face region; Ericson 2005 §5.1.5): a coordinate is exactly 0 when the closest point
/// lies on the opposite edge. Degenerate (zero-area) triangles fall back to the closest of their edges.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// The answer of a closest-point query.
struct ClosestPoint {
  int face = -1;                                          ///< face id of the closest point, −1 if none
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();  ///< its barycentric coordinates on that face
  Eigen::Vector3d point = Eigen::Vector3d::Zero();        ///< the closest point [m]
  double squared_distance = 0.0;                          ///< squared distance to the query [m²]
};

/// Closest-point and signed-distance queries against a triangle mesh, on an OBB tree that is built once
/// and refitted after the vertices move. Queries are const and allocation-free, so several threads may
/// query concurrently between refits.
class ClosestPointTree {
 public:
  /// Builds the tree over V (3 × n) [m] and F (3 × m), and the angle-weighted pseudo-normals used for the
  /// sign (Bærentsen & Aanæs 2005). Throws std::invalid_argument on bad input.
  ClosestPointTree(const Eigen::Matrix3Xd& V, const Eigen::Matrix3Xi& F);

  /// Moves the vertices to V (3 × n, same n): refits the boxes and updates the pseudo-normals.
  void refit(const Eigen::Matrix3Xd& V);

  /// The point of the mesh closest to p [m]. With `max_distance` [m] the search ignores everything
  /// farther away and returns face = −1 when nothing is that close (cheaper for cut-off registration).
  /// `hint_face` (e.g. the answer of the previous time step) only bounds the search: its distance prunes
  /// every box farther away, so a good hint makes the query cheaper, and the answer is the same as
  /// without it, bit for bit (the first face of the search order at the minimum distance). Throws
  /// std::invalid_argument when hint_face is neither −1 nor a face id.
  ClosestPoint closest_point(const Eigen::Vector3d& p, double max_distance = -1.0, int hint_face = -1) const;

  /// Signed distance [m] from p to a closed mesh, negative inside (faces counter-clockwise from outside).
  /// The sign comes from the angle-weighted pseudo-normal of the closest feature (face, edge or vertex),
  /// which is exact for closed manifold meshes. Stores the closest point in `closest` when not null.
  /// Throws std::logic_error when the mesh is not closed (is_closed()).
  double signed_distance(const Eigen::Vector3d& p, ClosestPoint* closest = nullptr) const;

  /// Outward pseudo-normal (unit) of the feature on which `cp` lies: the face normal inside a face, the
  /// normalised sum of the two face normals on an edge, the angle-weighted normal at a vertex.
  Eigen::Vector3d pseudo_normal(const ClosestPoint& cp) const;

  /// True when every edge has exactly two faces.
  bool is_closed() const { return closed_; }
  /// Unit outward face normals (3 × m), zero for zero-area faces.
  const Eigen::Matrix3Xd& face_normals() const { return face_normals_; }
  /// Unit angle-weighted vertex pseudo-normals (3 × n).
  const Eigen::Matrix3Xd& vertex_normals() const { return vertex_normals_; }
  /// The tree (e.g. for its vertices and faces).
  const MeshBvh& tree() const { return tree_; }

 private:
  void update_normals();
  void search(int node, const Eigen::Vector3d& p, ClosestPoint& best) const;

  MeshBvh tree_;
  bool closed_ = false;
  std::vector<int> face_edges_;                 // 3 per face, edge k joins corners k and k+1
  std::vector<std::array<int, 2>> edge_faces_;  // second −1 on boundary edges
  Eigen::Matrix3Xd face_normals_;
  Eigen::Matrix3Xd vertex_normals_;
};

}  // namespace glossa::contact

#pragma once
/// Penetration of a deforming surface (the tongue) into rigid surfaces (palate, jaw, teeth, a
/// laryngoscope blade), following seed 000 §2 and closing the gap it names:
///  1. intersecting triangle pairs by OBB-tree descent (collide()), or, with temporal coherence (the
///     default), from each body's candidate pairs kept from step to step (CoherentCollider), with the
///     same answer;
///  2. the deforming-mesh edges cut by the rigid surface; the end of a cut edge that lies behind the
///     face it crosses (nearest crossing first) is a penetrating vertex;
///  3. a flood fill ("colouring") from those vertices over edges that are not cut finds every
///     penetrating vertex; each is projected on the closest point of the rigid mesh, and kept only when
///     it lies behind it (pseudo-normal test), so that a contour left open by the border of an open
///     rigid surface cannot leak;
///  4. deforming faces that intersect the rigid surface with no penetrating vertex (the stretched tongue
///     tip of seed 000) give an edge or face contact at their deepest point, with barycentric weights:
///     (a) where a rigid vertex pokes through the face (a tooth, the blade's edge, a convex bulge under
///     a long chord), the point of the face hit by the ray from that vertex against its outward normal,
///     with that normal; (b) otherwise (a rigid ridge across an edge) the lowest corner of the face
///     clipped to the part behind a penetrated rigid face and over it, with that face's normal.
/// The result feeds the projection response (contact_projection.hpp) or the constraint rows for the
/// implicit step (to_constraints()).

#include <Eigen/Geometry>
#include <array>
#include <glossa/contact/closest_point.hpp>
#include <glossa/contact/collision.hpp>
#include <glossa/contact/contact_constraint.hpp>
#include <glossa/contact/triangle_mesh.hpp>
#include <memory>
#include <string>
#include <vector>

namespace glossa::contact {

/// A vertex of the deforming mesh inside a rigid body.
struct VertexContact {
  int vertex = -1;                                    ///< deforming-mesh vertex id
  int body = -1;                                      ///< rigid body id (ContactDetector::add_rigid_body)
  int rigid_face = -1;                                ///< rigid face holding the closest point
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    ///< closest point on that face, world frame [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< outward unit normal of the rigid surface there
  double depth = 0.0;                                 ///< distance from the vertex to `point` [m], > 0
};

/// Which feature of the deforming mesh carries a feature contact.
enum class FeatureKind {
  kVertex,  ///< one weight is 1 (a vertex behind the surface that the flood fill did not reach)
  kEdge,    ///< the deepest point is on an edge (two weights)
  kFace,    ///< the deepest point is inside the face (three weights)
};

/// Name of a FeatureKind ("vertex", "edge", "face").
const char* to_string(FeatureKind kind);

/// A penetration of a deforming face that has no penetrating vertex.
struct FeatureContact {
  int face = -1;                                      ///< deforming-mesh face id
  FeatureKind kind = FeatureKind::kFace;              ///< feature that holds the deepest point
  std::array<int, 3> vertices{{-1, -1, -1}};          ///< the face's vertices
  Eigen::Vector3d weights = Eigen::Vector3d::Zero();  ///< barycentric weights of the deepest point
  int body = -1;                                      ///< rigid body id
  int rigid_face = -1;                                ///< rigid face of the contact
  int rigid_vertex = -1;                              ///< rigid vertex poking through (case a), else −1
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    ///< deepest point, world frame [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< outward unit normal of that rigid face
  double gap = 0.0;  ///< signed distance of `point` to the face plane [m], < 0
};

/// Everything one detection found; reuse the object from step to step (clear() keeps its storage).
struct ContactResult {
  /// One intersecting pair, with the rigid body it belongs to.
  struct Pair {
    int body = -1;            ///< rigid body id
    int deforming_face = -1;  ///< face of the deforming mesh
    int rigid_face = -1;      ///< face of the rigid body
  };
  /// A deforming-mesh edge cut by a rigid surface: one point of the intersection contour.
  struct EdgeCut {
    int body = -1;   ///< rigid body id
    int edge = -1;   ///< edge id in ContactDetector::topology()
    double s = 0.0;  ///< crossing nearest to the edge's first vertex, in [0, 1]
    Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< that crossing, world frame [m]
  };
  std::vector<Pair> pairs;               ///< all intersecting triangle pairs
  std::vector<EdgeCut> contour;          ///< cut edges: the intersection contour on the deforming mesh
  std::vector<VertexContact> vertices;   ///< penetrating vertices (one per vertex and body)
  std::vector<FeatureContact> features;  ///< edge/face contacts of faces with no penetrating vertex
  int cut_edges = 0;                     ///< deforming edges that cross a rigid surface (= contour size)
  int rejected_vertices = 0;             ///< flood-filled vertices that were not behind the rigid surface
  double max_depth = 0.0;                ///< largest penetration depth of any contact [m] (0 if none)
  double time_seconds = 0.0;             ///< wall time of the detection [s]

  /// Empties the result, keeping its storage.
  void clear();
  /// True when nothing penetrates deeper than `tolerance` [m].
  bool empty(double tolerance = 0.0) const { return max_depth <= tolerance; }
};

/// How a detection reuses the tree queries of the previous one (ContactDetectorOptions::temporal_coherence).
enum class CoherenceMethod {
  kFront,       ///< FrontCollider: the front of the tree descent, with a separation budget per node pair
  kCandidates,  ///< CoherentCollider: candidate face pairs within a margin
};

/// Name of a CoherenceMethod ("front", "candidates").
const char* to_string(CoherenceMethod method);

/// Tuning of ContactDetector.
struct ContactDetectorOptions {
  /// A vertex or point counts as penetrating only when it is more than this far behind the rigid
  /// surface [m]; points on the surface (e.g. just projected there) do not count. Default 1e-9 m.
  double tolerance = 1e-9;
  /// Report edge/face contacts of faces with no penetrating vertex (step 4 above). Default on.
  bool detect_features = true;
  /// Check every flood-filled vertex against the penetrated rigid faces (step 3). Default on; turn
  /// off only for closed rigid meshes that are known to give closed contours.
  bool check_flood_fill = true;
  /// Temporal coherence (step 1): keep each body's candidate triangle pairs from one detection to the
  /// next (CoherentCollider), and start each vertex's closest-point search from its last rigid face.
  /// Same answers as a full query; off runs the full tree descent at every detection. Default on.
  bool temporal_coherence = true;
  /// Which coherent query (used when temporal_coherence is on). Default kFront, the faster on the tongue
  /// against palate and jaw (docs/contact.md); both give the answers of the full query.
  CoherenceMethod coherence_method = CoherenceMethod::kFront;
  /// Margin and rebuild threshold of the candidate pairs (coherence_method = kCandidates).
  CoherentColliderOptions coherence;
  /// Tuning of the front tracking (coherence_method = kFront).
  FrontColliderOptions front;

  /// True when the options are usable; otherwise says why in `why` (when not null).
  bool is_valid(std::string* why) const;
};

/// Detects penetrations of one deforming surface into any number of rigid surfaces.
class ContactDetector {
 public:
  /// Tuning of the detection (see ContactDetectorOptions).
  using Options = ContactDetectorOptions;

  /// Takes the deforming surface: V (3 × n) [m] in the world frame and F (3 × m), faces
  /// counter-clockwise seen from outside. Throws std::invalid_argument on bad input or options.
  ContactDetector(const Eigen::Matrix3Xd& V, const Eigen::Matrix3Xi& F, const Options& options = Options());
  /// Releases the trees and buffers.
  ~ContactDetector();
  /// Movable (the trees and buffers move with it), not copyable.
  ContactDetector(ContactDetector&&) noexcept;
  /// Movable, not copyable.
  ContactDetector& operator=(ContactDetector&&) noexcept;

  /// Adds a rigid surface with vertices V (3 × n) [m] in its own frame and faces F (3 × m),
  /// counter-clockwise seen from outside the body (the normal points out of it). The surface may be
  /// open (a palate sheet: "outside" is the side its normals point to). Returns its body id.
  int add_rigid_body(const Eigen::Matrix3Xd& V, const Eigen::Matrix3Xi& F, const std::string& name);

  /// Places rigid body `body` in the world: x_world = pose · x_body. Throws std::out_of_range.
  void set_pose(int body, const Eigen::Isometry3d& pose);

  /// Deforming-surface vertices that body `body` never pushes: vertices attached to it (the tongue
  /// nodes fixed to the mandible, seed 000), which move with it and start inside or on it. The faces
  /// around them do not collide with the body, the vertices are neither reported nor flood-filled
  /// through, and the contacts of the other bodies are unaffected. Replaces the previous set (empty =
  /// none). Throws std::out_of_range naming a bad body or vertex id.
  void set_ignored_vertices(int body, const std::vector<int>& vertices);
  /// Number of faces of the deforming surface that body `body` ignores (those around its ignored
  /// vertices). Throws std::out_of_range.
  int num_ignored_faces(int body) const;

  /// Moves the deforming surface to X (3 × n) [m]. A copy: its tree is refitted only when a detection
  /// needs the boxes (always without temporal coherence; with it, only when a body's candidates are
  /// found again). No allocation. Throws std::invalid_argument when X has the wrong number of columns.
  void update(const Eigen::Matrix3Xd& X);

  /// Runs the detection on the current positions and fills `result` (cleared first). Allocates only
  /// while `result` and the internal buffers grow to the largest contact set seen so far.
  void detect(ContactResult& result);

  /// Current positions of the deforming surface (3 × n) [m].
  const Eigen::Matrix3Xd& positions() const { return tree_.vertices(); }
  /// Faces of the deforming surface (3 × m).
  const Eigen::Matrix3Xi& faces() const { return tree_.faces(); }
  /// Edge topology of the deforming surface.
  const MeshTopology& topology() const { return topology_; }
  /// The deforming surface's tree; its boxes are refitted lazily (tree().is_fitted() tells).
  const MeshBvh& tree() const { return tree_; }
  /// Statistics of rigid body `body`'s coherent query (of the coherence_method in use). Throws
  /// std::out_of_range.
  const CoherenceStatistics& coherence_statistics(int body) const;
  /// Number of rigid bodies.
  int num_bodies() const { return static_cast<int>(bodies_.size()); }
  /// Name given to rigid body `body`.
  const std::string& body_name(int body) const;
  /// Closest-point tree of rigid body `body`, in the body's frame.
  const ClosestPointTree& body_tree(int body) const;
  /// Pose of rigid body `body`.
  const Eigen::Isometry3d& body_pose(int body) const;
  /// The options in use.
  const Options& options() const { return options_; }

 private:
  struct Body;
  struct EdgeCrossing;
  void detect_body(int body, ContactResult& result);
  bool classify_vertex(Body& body, int vertex, VertexContact* contact);
  void feature_contact(int body, int face, int rigid_face, ContactResult& result);
  void rigid_vertex_contact(int body, int face, int rigid_face, ContactResult& result);
  void store_feature(int body, int face, int rigid_face, int rigid_vertex, const Eigen::Vector3d& weights,
                     const Eigen::Vector3d& normal, ContactResult& result);

  Options options_;
  MeshBvh tree_;
  MeshTopology topology_;
  std::vector<std::unique_ptr<Body>> bodies_;
  CollisionResult pairs_;
  // Per-edge crossing data and per-vertex / per-face stamps, sized once, so detection needs no clearing.
  std::vector<EdgeCrossing> crossings_;
  std::vector<int> edge_stamp_;
  std::vector<int> vertex_stamp_;
  std::vector<int> vertex_inside_stamp_;
  std::vector<int> face_feature_;
  std::vector<int> face_stamp_;
  std::vector<int> queue_;
  int stamp_ = 0;
};

/// Constraint rows for the implicit step from a detection: one per penetrating vertex (vertices {v, −1,
/// −1}, weights (1, 0, 0)) and one per edge/face contact (the vertices with non-zero weight first, −1 for
/// the rest, and the deepest point's barycentric weights), with the rigid surface's outward normal and
/// the signed gap (negative). `rows` is cleared first and keeps its storage.
void to_constraints(const ContactResult& result, std::vector<ContactConstraint>& rows);

}  // namespace glossa::contact

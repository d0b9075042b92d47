#pragma once
/// Intersecting triangle pairs of two meshes by simultaneous descent of their OBB trees (Gottschalk et
/// al. 1996, 15-axis separating-axis test of FCL), with the robust triangle test at the leaves.

#include <Eigen/Geometry>
#include <glossa/contact/mesh_bvh.hpp>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace glossa::contact {

/// One pair of intersecting (or touching) triangles.
struct TrianglePair {
  int face_a = -1;  ///< face of the first mesh
  int face_b = -1;  ///< face of the second mesh
};

/// What collide() should report.
struct CollisionRequest {
  /// Stop after this many pairs (0 = report all). The boolean question "do they touch?" is max_pairs = 1.
  int max_pairs = 0;

  /// True when the request is usable; otherwise says why in `why` (when not null).
  bool is_valid(std::string* why) const;
};

/// The answer of collide(), meant to be reused from step to step: clear() keeps the capacity, so a
/// query allocates only when it finds more pairs than ever before.
struct CollisionResult {
  std::vector<TrianglePair> pairs;  ///< intersecting pairs, in traversal order
  int box_tests = 0;                ///< OBB overlap tests performed
  int triangle_tests = 0;           ///< triangle-triangle tests performed
  bool truncated = false;           ///< true when max_pairs stopped the search early

  /// Empties the result, keeping its storage.
  void clear();
};

/// Finds the intersecting triangle pairs of mesh `a` (in the world frame) and mesh `b`, whose vertices
/// are given in b's own frame and placed in the world by `pose_b` (x_world = pose_b · x_b). Appends to
/// `result` after clearing it. Throws std::invalid_argument on an invalid request and std::logic_error
/// when a tree's boxes are stale (MeshBvh::set_vertices() without refit()).
void collide(const MeshBvh& a, const MeshBvh& b, const Eigen::Isometry3d& pose_b,
             const CollisionRequest& request, CollisionResult& result);

/// Tuning of CoherentCollider.
struct CoherentColliderOptions {
  /// Candidate pairs are the face pairs whose boxes overlap once the deforming faces' boxes are grown by
  /// this distance [m]; they stay complete for a face until it has moved by more than this relative to
  /// the other mesh. Larger margins re-query less often but test more candidates. Default 0.5 mm.
  double margin = 5e-4;
  /// When more than this fraction of the deforming faces has moved beyond the margin, all candidates
  /// are found again by one simultaneous descent of both trees instead of one descent per face.
  /// Default 0.1.
  double rebuild_fraction = 0.1;

  /// True when the options are usable; otherwise says why in `why` (when not null).
  bool is_valid(std::string* why) const;
};

/// Counters of a CoherentCollider since its construction or reset().
struct CoherenceStatistics {
  long queries = 0;          ///< calls of collide()
  long full_queries = 0;     ///< queries that found all candidates again by a simultaneous descent
  long requeried_faces = 0;  ///< faces whose candidates were found again by a descent of their own
  /// queries answered by the plain descent of collide() without candidates, because the surface moved
  /// by more than the margin in one query (see CoherentCollider)
  long direct_queries = 0;
  int candidates = 0;  ///< candidate pairs held after the last query (FrontCollider: overlapping leaf pairs)
  /// FrontCollider: node pairs of the front tested again because the motion since their last test used up
  /// their separation (or, for overlapping leaf pairs, because a corner moved)
  long retested_pairs = 0;
  int front_pairs = 0;  ///< FrontCollider: node pairs in the front after the last query
  /// FrontCollider: queries answered locally, from the front pairs of the nodes over the moved vertices
  /// only (few vertices moved and the pose of `b` unchanged, e.g. between projection rounds)
  long local_queries = 0;
  /// FrontCollider: separated pairs kept without a test by their separating plane after the motion clock
  /// had used up their gap
  long renewed_pairs = 0;
  /// FrontCollider: compactions of the front, which drop its dead pairs (those retested and replaced by
  /// appended pairs) once they exceed a quarter of it
  long compactions = 0;
};

/// Intersecting triangle pairs of a deforming mesh `a` against a mesh `b`, from one time step to the
/// next (temporal coherence). A query keeps, for every face of `a`, the faces of `b` whose boxes meet its
/// box grown by the margin, and the face's corners in b's frame at that time. A later query tests only
/// these candidates, after checking that no corner of the face has moved by more than the margin relative
/// to `b` (displacement in b's frame, so poses of `b` are covered); faces that have moved further are
/// queried again by a descent of `b`'s tree with their current box; when more than rebuild_fraction of
/// them have, all candidates are collected again, or, if the candidates of the previous query are
/// already stale (the surface moves by more than the margin per query), the query is answered by the
/// plain descent of collide() instead, until the motion is slower than the margin again. Faces whose corners
/// have not moved at all since the last query (and `b` not either) keep their last hits without a test, which
/// makes the re-detections between projection rounds cheap. If a triangle pair intersects now, its deforming
/// face is within the face's displacement of where it was, so its grown box met the rigid face's box then:
/// the answer is the same set of pairs as collide() gives, by construction (checked against it and brute
/// force by the tests), with the same triangle test. Not thread-safe; one collider per pair of meshes.
class CoherentCollider {
 public:
  /// Tuning (see CoherentColliderOptions).
  using Options = CoherentColliderOptions;

  /// Throws std::invalid_argument naming the bad field when `options` is not valid.
  explicit CoherentCollider(const Options& options = Options());

  /// The pairs collide(a, b, pose_b, CollisionRequest{}, result) finds (in another order), except those
  /// whose face of `a` is ignored (set_ignored_faces). `a`'s boxes may be stale (MeshBvh::set_vertices):
  /// only when all candidates are found again are they refitted, and then only those of the nodes the
  /// descent visits (MeshBvh::fit_node). `result` is cleared first; box_tests
  /// and triangle_tests count this query's work. A different pair of trees, a change of `b`'s vertices
  /// (MeshBvh::version()) or of `a`'s face count starts afresh. Allocates only while the candidate
  /// lists grow. Throws std::out_of_range when an ignored face id is not a face of `a`.
  void collide(MeshBvh& a, const MeshBvh& b, const Eigen::Isometry3d& pose_b, CollisionResult& result);

  /// Faces of `a` that never collide with `b` (e.g. tongue faces attached to the jaw). Replaces the
  /// previous set; the candidates are found afresh at the next query.
  void set_ignored_faces(const std::vector<int>& faces);
  /// The ignored faces of `a`, as given.
  const std::vector<int>& ignored_faces() const { return ignored_list_; }

  /// Forgets the candidates (the next query finds them all again) and zeroes the statistics.
  void reset();

  /// Counters since construction or reset().
  const CoherenceStatistics& statistics() const { return statistics_; }
  /// The options in use.
  const Options& options() const { return options_; }

 private:
  void full_query(MeshBvh& a, const MeshBvh& b, const Eigen::Isometry3d& pose_b, CollisionResult& result);
  void face_query(int face, const MeshBvh& b, CollisionResult& result);
  void direct_query(MeshBvh& a, const MeshBvh& b, const Eigen::Isometry3d& pose_b, CollisionResult& result);
  void update_ignored_nodes(const MeshBvh& a);

  Options options_;
  CoherenceStatistics statistics_;
  const MeshBvh* a_ = nullptr;
  const MeshBvh* b_ = nullptr;
  long b_version_ = -1;
  bool valid_ = false;             // candidates_ hold for the faces within the margin of reference_
  bool direct_reference_ = false;  // reference_ holds the positions of the last direct query
  int age_ = 0;                    // queries since the candidates were collected
  Eigen::Matrix3Xd local_;         // a's vertices in b's frame, this query
  Eigen::Matrix<double, 9, Eigen::Dynamic> reference_;  // per face: its corners in b's frame when queried
  std::vector<std::vector<int>> candidates_;            // per face of a: faces of b
  std::vector<int> stale_;                              // faces that moved beyond the margin
  std::vector<std::vector<int>> hits_;  // per face of a: its intersecting faces of b, last query
  std::vector<char> retest_;            // per face of a: candidates changed since its last test
  std::vector<char> vertex_moved_;      // per vertex of a: moved since the last query
  Eigen::Matrix3Xd previous_;           // a's vertices at the last query (world frame)
  Eigen::Isometry3d previous_pose_ = Eigen::Isometry3d::Identity();
  bool has_previous_ = false;
  std::vector<int> ignored_list_;
  std::vector<char> ignored_;        // per face of a, built at the first query
  std::vector<char> all_ignored_;    // per node of a: all its faces ignored
  std::vector<int> ignored_prefix_;  // ignored faces among the first k of a's leaf order
  std::vector<int> stack_;           // nodes of b in a single-face descent
};

/// Tuning of FrontCollider.
struct FrontColliderOptions {
  /// The front is rebuilt by a descent from the roots when it has grown to more than this multiple of its
  /// size after the last such descent (node pairs split near a contact stay split as the surfaces part,
  /// and every query scans the whole front). Default 4.
  double regrow_factor = 4.0;

  /// True when the options are usable; otherwise says why in `why` (when not null).
  bool is_valid(std::string* why) const;
};

/// Intersecting triangle pairs of a deforming mesh `a` against a mesh `b` from one time step to the next,
/// by tracking the front of the simultaneous descent of both trees (the node pairs where the last descent
/// stopped: separated pairs and overlapping leaf pairs) instead of starting again from the roots
/// (generalised front tracking, Ehmann & Lin 2001), with a separation budget on every front pair so that
/// most pairs are not even tested again:
///  - A separated pair (i, j) keeps the gap g its boxes had when tested: a lower bound on the distance
///    between the faces under i and under j (bounding-sphere gap, or the largest gap on the six face axes
///    of the separating-axis test, or the gap on the first separating edge-edge axis, scaled by that axis's
///    length <= 1; for two leaves also the distance of one triangle's corners to the other's plane when
///    they all lie on one side: each bounds the distance from below; a gap counts only beyond a safety
///    allowance of 1e-9 of itself plus the two bounding radii). Each node i of `a` carries a motion clock
///    C_i, the running sum over queries of the largest displacement of any vertex under it, measured in b's
///    frame (so poses of `b` are covered): no vertex under i has moved by more than C_i(now) − C_i(then)
///    since the test. While that is below g, no face under i can touch a face under j, and the pair is kept
///    untested. When i has at most 256 faces, the pair also keeps the plane beyond which the faces under j
///    lay: normal to the gap's axis, at the nearest corner of j's faces (j with at most 16 faces), or else
///    at the farther of the near side of j's box and the farthest vertex under i plus g. Once the clock
///    has used up g, the vertices' current distance from that plane (one dot product each) is the
///    pair's new gap while it is positive, and the pair is kept: faces that moved along the plane (a
///    tongue rising past the teeth) keep their pairs without a test. Otherwise the pair is tested again
///    and descended where it overlaps.
///  - An overlapping leaf pair keeps its triangle test's answer while none of the corners of its face of
///    `a` moved (and b's pose did not change); otherwise the triangles are tested again.
/// So a query costs a scan of the front plus the tests near the contacts; faces far from `b` cost nothing
/// until they have moved by their distance. When only a few vertices moved (at most 1/8 of them) and the
/// pose of `b` did not change — the re-detections between the rounds of a contact projection — the query
/// is local: it updates the clocks of the nodes over the moved vertices only and visits only their front
/// pairs, through chains of front positions per node. Every query visits pairs where they lie: a separated
/// pair that is still separated is replaced in place; any other retested pair is marked dead and its
/// replacements are appended (and linked), and the front is compacted when more than a quarter of it is
/// dead. The front is rebuilt from the roots when it has grown by regrow_factor, or when the root's clock
/// exceeds 1000 root radii. The answer is the set of pairs collide() finds (in another order), with the
/// same triangle test, minus those of ignored faces of `a`; the tests check it against collide() and brute
/// force. `a`'s boxes may be stale (MeshBvh::set_vertices): only the nodes that a test reaches are fitted
/// (MeshBvh::fit_node). Not thread-safe; one collider per pair of meshes.
class FrontCollider {
 public:
  /// Tuning (see FrontColliderOptions).
  using Options = FrontColliderOptions;

  /// Throws std::invalid_argument naming the bad field when `options` is not valid.
  explicit FrontCollider(const Options& options = Options());

  /// The pairs collide(a, b, pose_b, CollisionRequest{}, result) finds (in another order), except those
  /// whose face of `a` is ignored (set_ignored_faces). `result` is cleared first; box_tests and
  /// triangle_tests count this query's work. A different pair of trees, a change of `b`'s vertices or a
  /// rebuild of either tree (MeshBvh::version(), MeshBvh::build_count()) starts afresh from the roots.
  /// Allocates only while the front grows. Throws std::out_of_range when an ignored face id is not a face
  /// of `a`, std::logic_error when `b`'s boxes are stale, std::length_error when `b`'s tree has more than
  /// 2^30 nodes.
  void collide(MeshBvh& a, const MeshBvh& b, const Eigen::Isometry3d& pose_b, CollisionResult& result);

  /// Faces of `a` that never collide with `b` (e.g. tongue faces attached to the jaw). Replaces the
  /// previous set; the next query starts from the roots.
  void set_ignored_faces(const std::vector<int>& faces);
  /// The ignored faces of `a`, as given.
  const std::vector<int>& ignored_faces() const { return ignored_list_; }

  /// Forgets the front (the next query starts from the roots) and zeroes the statistics.
  void reset();

  /// Counters since construction or reset(): queries, full_queries (descents from the roots),
  /// local_queries, retested_pairs, renewed_pairs, compactions, front_pairs and candidates (overlapping leaf
  /// pairs in the front).
  const CoherenceStatistics& statistics() const { return statistics_; }
  /// The options in use.
  const Options& options() const { return options_; }

 private:
  // 16 bytes, since every query scans the whole front.
  struct Entry {
    int i = 0;            // node of a
    unsigned code = 0;    // node of b, and in the top two bits the state: 0 separated, 1 overlapping leaves,
                          // 2 intersecting leaves, 3 dead (retested, its replacements appended)
    double budget = 0.0;  // kept while clock_[i] < budget: for a separated pair, the clock of i up to which
                          // it stays separated; for a leaf pair, just above the clock at its test
  };
  static Entry make_entry(int i, int j, int state, double budget) {
    return {i, static_cast<unsigned>(j) | (static_cast<unsigned>(state) << 30), budget};
  }
  // The separating plane of the front pair at the same position, read only when the clock has used up
  // its gap (so kept apart from the scanned entries): unit normal n in b's frame, pointing from the faces
  // under i to those under j, which all lie at n · x >= offset plus the safety allowance (−∞: no plane,
  // when i has more than 256 faces or the pair is an overlapping leaf pair).
  struct Plane {
    double n[3] = {0.0, 0.0, 0.0};
    double offset = -std::numeric_limits<double>::infinity();
  };
  bool renew_by_plane(Entry& e, const Plane& plane);
  double farthest_vertex(int i, const double* n) const;
  void separated(int i, int j, double gap, const Eigen::Vector3d& world_axis);
  void process(int i, int j);
  void start(MeshBvh& a, const MeshBvh& b);
  void local_query(const MeshBvh& a, const MeshBvh& b, CollisionResult& result);
  void append_next();
  void report_kept_hits(const MeshBvh& a, const MeshBvh& b, bool same_pose, CollisionResult& result);
  // Whether front pair e keeps its answer untested: its node of a has moved by less than its budget (a
  // leaf pair: not at all, and b's pose did not change). Dead pairs never are.
  bool within_budget(const Entry& e, bool same_pose) const {
    return clock_[e.i] < e.budget && ((e.code >> 30) == 0 || same_pose);
  }
  void visit(std::size_t p);
  void compact();

  Options options_;
  CoherenceStatistics statistics_;
  const MeshBvh* a_ = nullptr;
  const MeshBvh* b_ = nullptr;
  long b_version_ = -1;
  long a_builds_ = -1;
  long b_builds_ = -1;
  bool restart_ = true;         // the next query descends from the roots
  std::size_t front_base_ = 0;  // front size after the last descent from the roots
  // The traversal state of one query, so that process() needs no arguments.
  MeshBvh* qa_ = nullptr;
  Eigen::Matrix3d R_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_ = Eigen::Vector3d::Zero();
  bool identity_ = true;
  CollisionResult* result_ = nullptr;
  std::vector<Entry> front_, next_;
  std::vector<Plane> planes_, next_planes_;                 // one per entry of front_, next_
  std::vector<int> plane_vertex_offsets_, plane_vertices_;  // per node of a with planes: its vertices (CSR)
  std::vector<double> clock_;        // per node of a: accumulated largest vertex displacement [m]
  std::vector<double> node_motion_;  // per node of a: largest vertex displacement in this query [m]
  std::vector<std::pair<int, int>> inner_order_;  // inner nodes of a and first child, children first
  std::vector<double> vertex_motion_;
  Eigen::Matrix3Xd local_;  // a's vertices in b's frame as of the last query, then of this one
  long a_version_ = -1;     // a.version() at the last query
  Eigen::Isometry3d previous_pose_ = Eigen::Isometry3d::Identity();
  std::vector<int> ignored_list_;
  std::vector<char> ignored_;      // per face of a
  std::vector<char> all_ignored_;  // per node of a: all its faces ignored
  std::vector<int> ignored_prefix_;
  // Local queries (few moved vertices, same pose of b).
  std::vector<int> parent_;                              // per node of a, −1 for the root
  std::vector<int> leaf_of_face_;                        // per face of a: its leaf node
  std::vector<int> vertex_face_offsets_, vertex_faces_;  // faces around each vertex of a (CSR)
  std::vector<int> moved_;                               // vertices of a that moved in this query
  std::vector<long> vertex_stamp_;  // per vertex of a: query at which vertex_motion_ was set
  std::vector<long> node_stamp_;    // per node of a: query at which node_motion_ was set
  std::vector<int> dirty_;          // nodes of a over the moved vertices
  long stamp_ = 0;                  // counts the queries, for the stamps
  std::vector<int> chain_head_;     // per node of a: last front position with that node, −1 if none (local
                                    // queries unlink the dead positions they meet)
  std::vector<int> chain_next_;     // per front position: the previous one with the same node, or −1
  std::vector<int> hits_;           // front positions of intersecting leaf pairs (some may be stale)
  std::size_t dead_ = 0;            // dead entries in front_
};

/// The same answer by testing every pair of faces (O(m_a m_b)); the reference for tests and benchmarks.
void collide_brute_force(const Eigen::Matrix3Xd& Va, const Eigen::Matrix3Xi& Fa, const Eigen::Matrix3Xd& Vb,
                         const Eigen::Matrix3Xi& Fb, const Eigen::Isometry3d& pose_b,
                         CollisionResult& result);

}  // namespace glossa::contact

#pragma once
/// Oriented-bounding-box tree of a triangle mesh (Gottschalk, Lin & Manocha 1996) on FCL's
/// `BVHModel<OBBRSSd>`, with a refit for deforming meshes that keeps the tree and the box axes and only
/// recomputes the box extents (REFERENCES.md §4: FCL's bottom-up refit is slow and gives wrong distances,
/// its top-down refit refits every node from scratch with an eigen-decomposition).

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/bv/OBBRSS.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace glossa::contact {

/// FCL's oriented box + rectangle-swept-sphere bounding volume in double precision.
using FclBvh = fcl::BVHModel<fcl::OBBRSSd>;

/// A bounding-volume tree over the faces of a triangle mesh. Built once; `refit()` after the vertices
/// move (same connectivity) costs one projection of each node's vertices on the node's fixed axes and
/// allocates nothing. Answers are exact with respect to the refitted geometry: the boxes stay
/// conservative (they contain their triangles), they only get looser as the mesh deforms away from the
/// shape the tree was built for; rebuild() restores tight boxes.
class MeshBvh {
 public:
  /// Builds the tree over the faces F (3 × m, vertex indices) of the vertices V (3 × n) [m] in the
  /// mesh's own frame. Throws std::invalid_argument (see validate_triangle_mesh) on bad input.
  MeshBvh(const Eigen::Matrix3Xd& V, const Eigen::Matrix3Xi& F);
  /// Releases the FCL model.
  ~MeshBvh();
  /// Movable (the FCL model moves with it).
  MeshBvh(MeshBvh&&) noexcept;
  /// Movable.
  MeshBvh& operator=(MeshBvh&&) noexcept;
  /// Not copyable: a copy would share nothing and double the memory; build another tree instead.
  MeshBvh(const MeshBvh&) = delete;
  /// Not copyable.
  MeshBvh& operator=(const MeshBvh&) = delete;

  /// Moves the vertices to V (3 × n, same n) and refits the boxes on their build-time axes: those of the
  /// nodes with a vertex that changed (all of them after a general deformation). No allocation. Throws
  /// std::invalid_argument when V has the wrong number of columns.
  void refit(const Eigen::Matrix3Xd& V);

  /// Moves the vertices to V (3 × n, same n) without refitting: a copy, for users that refit only when a
  /// traversal needs the boxes (CoherentCollider answers most queries without them). It also marks the
  /// nodes with a vertex that changed (compared exactly), so that fit_node() and refit() redo only
  /// those: between the rounds of a contact projection only a few vertices move. Until the next refit(),
  /// is_fitted() is false (unless no vertex changed), the boxes and the FCL model describe the old shape,
  /// and collide() refuses the tree. No allocation. Throws std::invalid_argument when V has the wrong
  /// number of columns.
  void set_vertices(const Eigen::Matrix3Xd& V);

  /// Refits the boxes (and the FCL model) to the current vertices when set_vertices() moved them since
  /// the last fit; does nothing otherwise. No allocation.
  void refit();

  /// True when the boxes and the FCL model match the current vertices.
  bool is_fitted() const { return fitted_; }

  /// Refits the box of node `i` alone to the current vertices, when set_vertices() moved one of its
  /// vertices since it was last fitted (the FCL model is left alone). A traversal that calls it for every
  /// node it visits gets exactly the boxes of a full refit, at the cost of the nodes it visits only
  /// (CoherentCollider and FrontCollider do this). No allocation.
  void fit_node(int i) {
    if (node_version_[i] < node_changed_[i]) fit_box(i);
  }

  /// Counts the changes of the vertices (refit(V), set_vertices(), rebuild()), so that caches built on
  /// the tree can tell that it moved.
  long version() const { return version_; }

  /// The vertices that changed at the last change of version(): those set_vertices() or refit(V) found
  /// different (compared exactly), in increasing order; all of them after a build or rebuild(). A cache
  /// that saw version() − 1 thus knows what moved without comparing every vertex again.
  const std::vector<int>& changed_vertices() const { return changed_vertices_; }

  /// Counts the builds of the tree (construction and rebuild()): node ids and axes stay the same between
  /// two builds, so that caches of node pairs can tell when they have to start afresh.
  long build_count() const { return build_count_; }

  /// Rebuilds the tree (new splits and axes) for the current vertices V (3 × n); allocates.
  void rebuild(const Eigen::Matrix3Xd& V);

  /// Current vertex positions (3 × n) [m].
  const Eigen::Matrix3Xd& vertices() const { return V_; }
  /// Faces (3 × m).
  const Eigen::Matrix3Xi& faces() const { return F_; }
  /// Number of faces.
  int num_faces() const { return static_cast<int>(F_.cols()); }
  /// Number of tree nodes (2m − 1 for m faces).
  int num_nodes() const;

  /// A tree node in traversal form: FCL's OBB of the node, with its children or face. Kept in one compact
  /// array (half the size of FCL's nodes, which also carry the RSS) because tree descent is bound by
  /// memory traffic on meshes of a few thousand faces.
  struct Node {
    fcl::OBBd box;         ///< axes in columns, centre `To`, half extents [m]
    double radius = 0.0;   ///< |half extents|: radius of the box's bounding sphere about `To` [m]
    int first_child = -1;  ///< first child of an inner node (the second is first_child + 1), −1 for leaves
    int face = -1;         ///< face id of a leaf, −1 for inner nodes
    int first_face = 0;    ///< the node's faces are leaf_order()[first_face, first_face + num_faces)
    int num_faces = 0;     ///< number of faces under the node
  };

  /// Node access for traversals; node 0 is the root.
  const Node& node(int i) const { return nodes_[i]; }
  /// The OBB of node `i` (axes in columns, centre, half extents [m]).
  const fcl::OBBd& node_box(int i) const { return nodes_[i].box; }
  /// True when node i is a leaf; its face is then `leaf_face(i)`.
  bool is_leaf(int i) const { return nodes_[i].face >= 0; }
  /// Face id of leaf node i.
  int leaf_face(int i) const { return nodes_[i].face; }
  /// First child of inner node i; the second child is `first_child(i) + 1`.
  int first_child(int i) const { return nodes_[i].first_child; }
  /// Face ids in the order of the leaves: the faces under any node are contiguous in it.
  const std::vector<int>& leaf_order() const { return order_; }

  /// The underlying FCL model, kept in sync by refit() (not by set_vertices()), e.g. for fcl::collide()
  /// or fcl::distance().
  const FclBvh& fcl_model() const { return *model_; }
  /// Mutable FCL model, e.g. to compare with FCL's own update/refit. Writing through it breaks the
  /// tree's invariants until the next refit() or rebuild().
  FclBvh& fcl_model() { return *model_; }

 private:
  void build();
  void fit();
  void refit_boxes();
  void fit_box(int i);

  Eigen::Matrix3Xd V_;
  Eigen::Matrix3Xi F_;
  std::unique_ptr<FclBvh> model_;
  std::vector<Node> nodes_;
  std::vector<int> order_;
  // Unique vertex ids under each node (CSR), so that a refit projects each vertex once per level.
  std::vector<int> node_vertex_offsets_;
  std::vector<int> node_vertices_;
  bool fitted_ = true;
  long version_ = 0;
  long build_count_ = 0;
  std::vector<long> node_version_;     // version_ of the vertices each box was last fitted to
  std::vector<long> node_changed_;     // version_ at which a vertex under the node last changed
  std::vector<int> changed_vertices_;  // see changed_vertices()
  std::vector<int> scratch_vertices_;  // the list set_vertices() builds before it knows a change happened
  std::vector<int> parent_;            // per node, −1 for the root
  std::vector<int> vertex_leaf_offsets_, vertex_leaves_;  // leaves of the faces around each vertex (CSR)
};

}  // namespace glossa::contact

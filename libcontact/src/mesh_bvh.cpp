#include <algorithm>
#include <glossa/contact/mesh_bvh.hpp>
#include <glossa/contact/triangle_mesh.hpp>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace glossa::contact {

namespace {
// Boxes are grown by this fraction of their largest half extent so that rounding in the projections
// never leaves a vertex a few ulps outside its box (the tree must stay conservative).
constexpr double kBoxInflation = 1e-12;
}  // namespace

MeshBvh::MeshBvh(const Eigen::Matrix3Xd& V, const Eigen::Matrix3Xi& F) : V_(V), F_(F) {
  validate_triangle_mesh(V, F, "MeshBvh");
  build();
}

MeshBvh::~MeshBvh() = default;
MeshBvh::MeshBvh(MeshBvh&&) noexcept = default;
MeshBvh& MeshBvh::operator=(MeshBvh&&) noexcept = default;

void MeshBvh::build() {
  const int n = static_cast<int>(V_.cols());
  const int m = static_cast<int>(F_.cols());
  std::vector<fcl::Vector3d> points(n);
  for (int i = 0; i < n; ++i) points[i] = V_.col(i);
  std::vector<fcl::Triangle> triangles(m);
  for (int f = 0; f < m; ++f) triangles[f] = fcl::Triangle(F_(0, f), F_(1, f), F_(2, f));
  model_ = std::make_unique<FclBvh>();
  if (model_->beginModel(m, n) != fcl::BVH_OK || model_->addSubModel(points, triangles) != fcl::BVH_OK ||
      model_->endModel() != fcl::BVH_OK) {
    throw std::runtime_error("MeshBvh: FCL failed to build the tree");
  }
  model_->computeLocalAABB();
  ++build_count_;

  // FCL keeps the primitive order of each node private; the leaves reveal it: leaf k of the permuted
  // order has first_primitive == k.
  const int num_bvs = model_->getNumBVs();
  order_.assign(m, -1);
  for (int i = 0; i < num_bvs; ++i) {
    const auto& node = model_->getBV(i);
    if (node.isLeaf()) order_[node.first_primitive] = node.primitiveId();
  }
  const std::vector<int>& order = order_;
  nodes_.assign(num_bvs, Node());
  for (int i = 0; i < num_bvs; ++i) {
    const auto& node = model_->getBV(i);
    if (node.isLeaf()) {
      nodes_[i].face = node.primitiveId();
    } else {
      nodes_[i].first_child = node.leftChild();
    }
    nodes_[i].first_face = node.first_primitive;
    nodes_[i].num_faces = node.num_primitives;
  }
  std::vector<int> stamp(n, -1);
  node_vertex_offsets_.assign(num_bvs + 1, 0);
  node_vertices_.clear();
  for (int i = 0; i < num_bvs; ++i) {
    const auto& node = model_->getBV(i);
    for (int k = node.first_primitive; k < node.first_primitive + node.num_primitives; ++k) {
      for (int c = 0; c < 3; ++c) {
        const int v = F_(c, order[k]);
        if (stamp[v] != i) {
          stamp[v] = i;
          node_vertices_.push_back(v);
        }
      }
    }
    node_vertex_offsets_[i + 1] = static_cast<int>(node_vertices_.size());
  }
  // Parents and the leaves around each vertex, so that a change of a few vertices marks only their paths.
  parent_.assign(num_bvs, -1);
  std::vector<int> leaf_of_face(m, -1);
  for (int i = 0; i < num_bvs; ++i) {
    if (nodes_[i].first_child >= 0) parent_[nodes_[i].first_child] = parent_[nodes_[i].first_child + 1] = i;
    if (nodes_[i].face >= 0) leaf_of_face[nodes_[i].face] = i;
  }
  vertex_leaf_offsets_.assign(n + 1, 0);
  for (int f = 0; f < m; ++f)
    for (int c = 0; c < 3; ++c) ++vertex_leaf_offsets_[F_(c, f) + 1];
  for (int v = 0; v < n; ++v) vertex_leaf_offsets_[v + 1] += vertex_leaf_offsets_[v];
  vertex_leaves_.assign(vertex_leaf_offsets_[n], -1);
  std::vector<int> fill(vertex_leaf_offsets_.begin(), vertex_leaf_offsets_.end() - 1);
  for (int f = 0; f < m; ++f)
    for (int c = 0; c < 3; ++c) vertex_leaves_[fill[F_(c, f)]++] = leaf_of_face[f];
  node_changed_.assign(num_bvs, 0);
  // A build changes every vertex, as far as caches built on the tree can tell.
  changed_vertices_.resize(n);
  std::iota(changed_vertices_.begin(), changed_vertices_.end(), 0);
  scratch_vertices_.clear();
  scratch_vertices_.reserve(n);
  refit_boxes();
}

void MeshBvh::refit(const Eigen::Matrix3Xd& V) {
  if (V.cols() != V_.cols())
    throw std::invalid_argument("MeshBvh::refit: " + std::to_string(V.cols()) +
                                " vertices given, the tree has " + std::to_string(V_.cols()));
  set_vertices(V);
  fit();
}

void MeshBvh::set_vertices(const Eigen::Matrix3Xd& V) {
  if (V.cols() != V_.cols())
    throw std::invalid_argument("MeshBvh::set_vertices: " + std::to_string(V.cols()) +
                                " vertices given, the tree has " + std::to_string(V_.cols()));
  const Eigen::Index n = V.cols();
  // Both lists have room for all n vertices since the build: no allocation.
  scratch_vertices_.clear();
  for (Eigen::Index v = 0; v < n; ++v)
    if (V.col(v) != V_.col(v)) scratch_vertices_.push_back(static_cast<int>(v));
  // Same shape: the boxes (fitted or not) and the last change stay as they are.
  if (scratch_vertices_.empty()) return;
  changed_vertices_.swap(scratch_vertices_);
  ++version_;
  fitted_ = false;
  if (static_cast<Eigen::Index>(changed_vertices_.size()) == n) {
    // A general deformation (the common case between time steps): every node changed.
    V_ = V;
    std::fill(node_changed_.begin(), node_changed_.end(), version_);
    return;
  }
  // The leaves around the changed vertices and their ancestors, up to the first one already marked (its
  // ancestors are then marked too).
  for (const int v : changed_vertices_) {
    V_.col(v) = V.col(v);
    for (int k = vertex_leaf_offsets_[v]; k < vertex_leaf_offsets_[v + 1]; ++k)
      for (int i = vertex_leaves_[k]; i >= 0 && node_changed_[i] != version_; i = parent_[i])
        node_changed_[i] = version_;
  }
}

void MeshBvh::refit() {
  if (!fitted_) fit();
}

void MeshBvh::fit() {
  for (Eigen::Index i = 0; i < V_.cols(); ++i) model_->vertices[i] = V_.col(i);
  for (int i = 0; i < model_->getNumBVs(); ++i) fit_node(i);
  model_->computeLocalAABB();
  fitted_ = true;
}

void MeshBvh::rebuild(const Eigen::Matrix3Xd& V) {
  if (V.cols() != V_.cols())
    throw std::invalid_argument("MeshBvh::rebuild: " + std::to_string(V.cols()) +
                                " vertices given, the tree has " + std::to_string(V_.cols()));
  V_ = V;
  ++version_;
  build();
  fitted_ = true;
}

void MeshBvh::refit_boxes() {
  const int num_bvs = model_->getNumBVs();
  node_version_.resize(num_bvs);
  for (int i = 0; i < num_bvs; ++i) fit_box(i);
  model_->computeLocalAABB();
}

void MeshBvh::fit_box(int i) {
  fcl::OBBRSSd& bv = model_->getBV(i).bv;
  const Eigen::Matrix3d axes = bv.obb.axis;
  // This loop is the whole cost of a refit. The first two axes go through one two-lane packet
  // (Eigen::Array2d maps to SSE2 / NEON), the third is scalar: about half the instructions of three
  // scalar dot products.
  const Eigen::Array2d c0(axes(0, 0), axes(0, 1)), c1(axes(1, 0), axes(1, 1)), c2(axes(2, 0), axes(2, 1));
  const double a02 = axes(0, 2), a12 = axes(1, 2), a22 = axes(2, 2);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Eigen::Array2d lo01(kInf, kInf), hi01(-kInf, -kInf);
  double lo2 = kInf, hi2 = -kInf;
  const double* x = V_.data();
  for (int k = node_vertex_offsets_[i]; k < node_vertex_offsets_[i + 1]; ++k) {
    const double* p = x + 3 * node_vertices_[k];
    const Eigen::Array2d s01 = c0 * p[0] + c1 * p[1] + c2 * p[2];
    const double s2 = a02 * p[0] + a12 * p[1] + a22 * p[2];
    lo01 = lo01.min(s01);
    hi01 = hi01.max(s01);
    lo2 = std::min(lo2, s2);
    hi2 = std::max(hi2, s2);
  }
  const Eigen::Vector3d lo(lo01[0], lo01[1], lo2), hi(hi01[0], hi01[1], hi2);
  Eigen::Vector3d half = 0.5 * (hi - lo);
  half.array() += kBoxInflation * half.maxCoeff() + std::numeric_limits<double>::denorm_min();
  const Eigen::Vector3d mid = 0.5 * (hi + lo);
  bv.obb.To = axes * mid;
  bv.obb.extent = half;
  // The rectangle-swept sphere on the same axes: a rectangle spanning the box in axes 0 and 1, swept by
  // a sphere of the box's half depth, contains the box (looser than FCL's fit, but conservative).
  bv.rss.axis = axes;
  bv.rss.l[0] = 2.0 * half[0];
  bv.rss.l[1] = 2.0 * half[1];
  bv.rss.r = half[2];
  bv.rss.To = axes * Eigen::Vector3d(mid[0] - half[0], mid[1] - half[1], mid[2]);
  nodes_[i].box = bv.obb;
  nodes_[i].radius = half.norm();
  node_version_[i] = version_;
}

int MeshBvh::num_nodes() const { return static_cast<int>(nodes_.size()); }

}  // namespace glossa::contact

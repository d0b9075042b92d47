#include <fcl/math/bv/OBB.h>

#include <algorithm>
#include <cmath>
#include <glossa/contact/collision.hpp>
#include <glossa/contact/triangle_intersection.hpp>
#include <limits>
#include <stdexcept>
#include <type_traits>

namespace glossa::contact {

bool CollisionRequest::is_valid(std::string* why) const {
  if (max_pairs < 0) {
    if (why != nullptr)
      *why = "CollisionRequest::max_pairs must be >= 0 (0 = all pairs), got " + std::to_string(max_pairs);
    return false;
  }
  return true;
}

void CollisionResult::clear() {
  pairs.clear();
  box_tests = 0;
  triangle_tests = 0;
  truncated = false;
}

namespace {

// Slack added to |R_ij| so that nearly parallel edges (whose cross-product axes vanish) never separate
// boxes that touch; the value FCL uses, dimensionless, so the test stays conservative at every scale.
constexpr double kAxisSlack = 1e-6;

// Node pairs with at most this many face pairs are tested face by face instead of descended further.
constexpr int kBucket = 4;

// Separating-axis test of two oriented boxes (Gottschalk, Lin & Manocha 1996): a box with axes x_axis
// (columns), centre x_centre and half extents a, and a box with axes y_axis, centre y_centre and half
// extents b, both in the same frame. Tests the 15 candidate axes with early exits.
// Written out here because FCL's out-of-line version dominated the whole traversal in profiles.
// The callers test the bounding spheres first (radius = |half extents|, stored per node), which rejects
// most pairs far from contact in a few flops, before b's axes are transformed.
bool boxes_disjoint(const Eigen::Matrix3d& x_axis, const Eigen::Vector3d& x_centre, const Eigen::Vector3d& a,
                    const Eigen::Matrix3d& y_axis, const Eigen::Vector3d& y_centre,
                    const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = y_centre - x_centre;
  const Eigen::Vector3d T = x_axis.transpose() * d;
  Eigen::Matrix3d R, Rf;
  // Rows of R = Aᵀ B are formed only as the face axes of x need them, so early exits save work.
  for (int i = 0; i < 3; ++i) {
    R.row(i) = x_axis.col(i).transpose() * y_axis;
    for (int j = 0; j < 3; ++j) Rf(i, j) = std::abs(R(i, j)) + kAxisSlack;
    if (std::abs(T[i]) > a[i] + b.dot(Rf.row(i))) return true;
  }
  for (int j = 0; j < 3; ++j)
    if (std::abs(T.dot(R.col(j))) > a.dot(Rf.col(j)) + b[j]) return true;
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      if (std::abs(T[i2] * R(i1, j) - T[i1] * R(i2, j)) >
          a[i1] * Rf(i2, j) + a[i2] * Rf(i1, j) + b[j1] * Rf(i, j2) + b[j2] * Rf(i, j1))
        return true;
    }
  }
  return false;
}

bool spheres_disjoint(const Eigen::Vector3d& x_centre, double x_radius, const Eigen::Vector3d& y_centre,
                      double y_radius) {
  const double reach = x_radius + y_radius;
  return (y_centre - x_centre).squaredNorm() > reach * reach;
}

constexpr double kSqrt3 = 1.7320508075688772;

// Whether node x of a tree in the world frame, its box grown by `margin` on every side, and node y of a
// tree placed by R, t (skipped when `identity`) are disjoint: bounding spheres first, then the 15 axes.
// One test for every traversal, so that they all prune by exactly the same arithmetic (margin 0 adds
// exact zeros).
inline bool nodes_disjoint(const MeshBvh::Node& x, const MeshBvh::Node& y, bool identity,
                           const Eigen::Matrix3d& R, const Eigen::Vector3d& t, double margin = 0.0) {
  // |extent + margin| <= |extent| + sqrt(3) margin: a sphere at least as large as the grown box's.
  const double radius = x.radius + kSqrt3 * margin;
  if (identity) {
    if (spheres_disjoint(x.box.To, radius, y.box.To, y.radius)) return true;
    return boxes_disjoint(x.box.axis, x.box.To, x.box.extent.array() + margin, y.box.axis, y.box.To,
                          y.box.extent);
  }
  const Eigen::Vector3d y_centre = R * y.box.To + t;
  if (spheres_disjoint(x.box.To, radius, y_centre, y.radius)) return true;
  return boxes_disjoint(x.box.axis, x.box.To, x.box.extent.array() + margin, R * y.box.axis, y_centre,
                        y.box.extent);
}

// A lower bound on the distance between two oriented boxes (as in boxes_disjoint) when the separating-axis
// test separates them (> 0), or a value <= 0 when it does not. The six face axes are all evaluated and
// the largest gap is taken (they are unit axes, so each gap bounds the distance); only when none
// separates are the nine edge-edge axes tried, in order, and the first gap that separates is returned.
// An edge-edge axis a_i x b_j has length sqrt(1 - R_ij^2) <= 1, so its unnormalised gap is at most the
// gap along the unit axis, hence also a lower bound. kAxisSlack only enlarges the projected radii.
// Written out in scalars: it is the inner loop of FrontCollider, and Eigen's fixed-size expressions
// compiled to about twice the instructions. When the gap is > 0, `axis` receives its axis (a face axis,
// or the unnormalised a_i x b_j), pointing from x to y: every point of box y lies at least the gap
// further along it than every point of box x.
double box_gap(const Eigen::Matrix3d& x_axis, const Eigen::Vector3d& x_centre, const Eigen::Vector3d& a,
               const Eigen::Matrix3d& y_axis, const Eigen::Vector3d& y_centre, const Eigen::Vector3d& b,
               Eigen::Vector3d& axis) {
  const double* X = x_axis.data();  // column-major: axis i is X[3i .. 3i+2]
  const double* Y = y_axis.data();
  const double d0 = y_centre[0] - x_centre[0], d1 = y_centre[1] - x_centre[1], d2 = y_centre[2] - x_centre[2];
  double T[3], R[3][3], Rf[3][3];
  for (int i = 0; i < 3; ++i) T[i] = X[3 * i] * d0 + X[3 * i + 1] * d1 + X[3 * i + 2] * d2;
  for (int i = 0; i < 3; ++i) {
    const double* xi = X + 3 * i;
    for (int j = 0; j < 3; ++j) {
      const double* yj = Y + 3 * j;
      R[i][j] = xi[0] * yj[0] + xi[1] * yj[1] + xi[2] * yj[2];
      Rf[i][j] = std::abs(R[i][j]) + kAxisSlack;
    }
  }
  double gap = -std::numeric_limits<double>::infinity();
  const double* best = X;  // the face axis of the largest gap so far, and the centres' offset along it
  double offset = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double g = std::abs(T[i]) - (a[i] + b[0] * Rf[i][0] + b[1] * Rf[i][1] + b[2] * Rf[i][2]);
    if (g > gap) {
      gap = g;
      best = X + 3 * i;
      offset = T[i];
    }
  }
  for (int j = 0; j < 3; ++j) {
    const double t = T[0] * R[0][j] + T[1] * R[1][j] + T[2] * R[2][j];
    const double g = std::abs(t) - (a[0] * Rf[0][j] + a[1] * Rf[1][j] + a[2] * Rf[2][j] + b[j]);
    if (g > gap) {
      gap = g;
      best = Y + 3 * j;
      offset = t;
    }
  }
  if (gap > 0.0) {
    // The projections of the boxes are centred on those of their centres, so the sign of the centres'
    // offset says on which side y lies.
    axis = offset >= 0.0 ? Eigen::Vector3d(best[0], best[1], best[2])
                         : Eigen::Vector3d(-best[0], -best[1], -best[2]);
    return gap;
  }
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double t = T[i2] * R[i1][j] - T[i1] * R[i2][j];
      const double g =
          std::abs(t) - (a[i1] * Rf[i2][j] + a[i2] * Rf[i1][j] + b[j1] * Rf[i][j2] + b[j2] * Rf[i][j1]);
      if (g > 0.0) {
        // Oriented by the centres' offset itself, whatever the handedness of the boxes' axes.
        axis = x_axis.col(i).cross(y_axis.col(j));
        if (axis[0] * d0 + axis[1] * d1 + axis[2] * d2 < 0.0) axis = -axis;
        return g;
      }
    }
  }
  return gap;
}

// The separation of node x of a tree in the world frame and node y of a tree placed by R, t (skipped when
// `identity`): the bounding-sphere gap when the spheres are apart, otherwise box_gap. > 0: a lower bound
// on the distance between their contents, with `axis` (world frame, length <= 1, from x to y) along which
// it holds; <= 0: the boxes overlap.
inline double node_gap(const MeshBvh::Node& x, const MeshBvh::Node& y, bool identity,
                       const Eigen::Matrix3d& R, const Eigen::Vector3d& t, Eigen::Vector3d& axis) {
  const Eigen::Vector3d y_centre = identity ? Eigen::Vector3d(y.box.To) : Eigen::Vector3d(R * y.box.To + t);
  const double reach = x.radius + y.radius;
  const Eigen::Vector3d d = y_centre - x.box.To;
  const double d2 = d.squaredNorm();
  if (d2 > reach * reach) {
    const double length = std::sqrt(d2);
    const double gap = length - reach;
    if (gap > 0.0) {
      axis = d / length;
      return gap;
    }
  }
  return identity ? box_gap(x.box.axis, x.box.To, x.box.extent, y.box.axis, y_centre, y.box.extent, axis)
                  : box_gap(x.box.axis, x.box.To, x.box.extent, R * y.box.axis, y_centre, y.box.extent, axis);
}

// Lower bound on the distance between triangles (a0, a1, a2) and (b0, b1, b2) when one lies strictly on
// one side of the other's plane (> 0: the smallest distance of its corners to that plane, which bounds
// the distance to the plane and so to the other triangle), or a value <= 0 when neither plane separates
// them. Zero-area triangles give no plane. When the gap is > 0, `axis` receives the unit normal of the
// separating plane, pointing from triangle a to triangle b.
double triangle_plane_gap(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const Eigen::Vector3d& a2,
                          const Eigen::Vector3d& b0, const Eigen::Vector3d& b1, const Eigen::Vector3d& b2,
                          Eigen::Vector3d& axis) {
  // The gap of the q corners beyond the plane of p, and in `normal` the unit normal towards them.
  auto side = [](const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                 const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, const Eigen::Vector3d& q2,
                 Eigen::Vector3d& normal) {
    normal = (p1 - p0).cross(p2 - p0);
    const double len = normal.norm();
    if (!(len > 0.0)) return -std::numeric_limits<double>::infinity();
    const double s0 = normal.dot(q0 - p0), s1 = normal.dot(q1 - p0), s2 = normal.dot(q2 - p0);
    const double lo = std::min({s0, s1, s2}), hi = std::max({s0, s1, s2});
    normal /= lo >= -hi ? len : -len;
    return std::max(lo, -hi) / len;
  };
  Eigen::Vector3d towards_a;
  const double gap_b = side(a0, a1, a2, b0, b1, b2, axis);
  const double gap_a = side(b0, b1, b2, a0, a1, a2, towards_a);
  if (gap_a > gap_b) {
    axis = -towards_a;
    return gap_a;
  }
  return gap_b;
}

// The triangle test of face fa of a (world frame) and face fb of b (placed by R, t), written once so
// that collide() and CoherentCollider decide every pair by exactly the same arithmetic.
bool faces_intersect(const MeshBvh& a, const MeshBvh& b, bool identity, const Eigen::Matrix3d& R,
                     const Eigen::Vector3d& t, int fa, int fb) {
  const Eigen::Matrix3Xd& Va = a.vertices();
  const Eigen::Matrix3Xd& Vb = b.vertices();
  const Eigen::Matrix3Xi& Fa = a.faces();
  const Eigen::Matrix3Xi& Fb = b.faces();
  return identity ? triangles_intersect(Va.col(Fa(0, fa)), Va.col(Fa(1, fa)), Va.col(Fa(2, fa)),
                                        Vb.col(Fb(0, fb)), Vb.col(Fb(1, fb)), Vb.col(Fb(2, fb)))
                  : triangles_intersect(Va.col(Fa(0, fa)), Va.col(Fa(1, fa)), Va.col(Fa(2, fa)),
                                        R * Vb.col(Fb(0, fb)) + t, R * Vb.col(Fb(1, fb)) + t,
                                        R * Vb.col(Fb(2, fb)) + t);
}

bool is_identity(const Eigen::Isometry3d& pose) { return pose.matrix() == Eigen::Matrix4d::Identity(); }

void check_fitted(const MeshBvh& tree, const char* which) {
  if (!tree.is_fitted())
    throw std::logic_error(std::string("collide: the boxes of tree ") + which +
                           " are stale (MeshBvh::set_vertices() without refit())");
}

struct Traversal {
  const MeshBvh& a;
  const MeshBvh& b;
  const Eigen::Matrix3d R;
  const Eigen::Vector3d t;
  const int max_pairs;
  CollisionResult& result;

  // Squared half diagonal: unlike the volume it still ranks the flat boxes of planar patches.
  double size(const fcl::OBBd& box) const { return box.extent.squaredNorm(); }

  const bool identity;  // b is in the world frame: skip the transform in every box test

  bool overlap(const MeshBvh::Node& x, const MeshBvh::Node& y) const {
    return !nodes_disjoint(x, y, identity, R, t);
  }

  // Tests one face pair; returns false once max_pairs is reached, to unwind the recursion.
  bool test_pair(int fa, int fb) {
    ++result.triangle_tests;
    if (!faces_intersect(a, b, identity, R, t, fa, fb)) return true;
    result.pairs.push_back({fa, fb});
    if (max_pairs > 0 && static_cast<int>(result.pairs.size()) >= max_pairs) {
      result.truncated = true;
      return false;
    }
    return true;
  }

  // Returns false once max_pairs is reached, to unwind the recursion.
  bool descend(int i, int j) {
    ++result.box_tests;
    const MeshBvh::Node& na = a.node(i);
    const MeshBvh::Node& nb = b.node(j);
    if (!overlap(na, nb)) return true;
    const bool leaf_a = na.face >= 0, leaf_b = nb.face >= 0;
    if (na.num_faces * nb.num_faces <= kBucket) {
      // Below this size a plane-rejected triangle test is cheaper than the box tests of further descent.
      const std::vector<int>& oa = a.leaf_order();
      const std::vector<int>& ob = b.leaf_order();
      for (int p = na.first_face; p < na.first_face + na.num_faces; ++p)
        for (int q = nb.first_face; q < nb.first_face + nb.num_faces; ++q)
          if (!test_pair(oa[p], ob[q])) return false;
      return true;
    }
    // Split the larger box so that both trees are descended at about the same pace.
    if (leaf_b || (!leaf_a && size(na.box) >= size(nb.box))) {
      const int c = na.first_child;
      return descend(c, j) && descend(c + 1, j);
    }
    const int c = nb.first_child;
    return descend(i, c) && descend(i, c + 1);
  }
};

}  // namespace

void collide(const MeshBvh& a, const MeshBvh& b, const Eigen::Isometry3d& pose_b,
             const CollisionRequest& request, CollisionResult& result) {
  std::string why;
  if (!request.is_valid(&why)) throw std::invalid_argument("collide: " + why);
  check_fitted(a, "a");
  check_fitted(b, "b");
  result.clear();
  const bool identity = is_identity(pose_b);
  Traversal traversal{a, b, pose_b.linear(), pose_b.translation(), request.max_pairs, result, identity};
  traversal.descend(0, 0);
}

bool CoherentColliderOptions::is_valid(std::string* why) const {
  auto fail = [why](const std::string& text) {
    if (why != nullptr) *why = "CoherentColliderOptions::" + text;
    return false;
  };
  if (!(margin > 0.0) || !std::isfinite(margin)) return fail("margin must be finite and > 0 [m]");
  if (!(rebuild_fraction >= 0.0 && rebuild_fraction <= 1.0))
    return fail("rebuild_fraction must be in [0, 1]");
  return true;
}

namespace {

// A displacement counts as within the margin up to this relative shortfall, which keeps rounding in the
// frame change (about 1e-16 relative) from ever admitting a face that moved by exactly the margin.
constexpr double kMarginSafety = 1e-9;
// Node pairs with at most this many face pairs become candidates without descending further. 1 (leaf
// pairs whose boxes overlap) measured best on the tongue against palate and jaw: 2 and 4 cost 1-15 %
// more instructions per step (fewer box tests, more candidates to test every step).
constexpr int kCandidateBucket = 1;

// Simultaneous descent of a (boxes grown by the margin) and b down to leaf pairs: every leaf pair whose
// boxes overlap is a candidate.
struct CandidateTraversal {
  MeshBvh& a;  // its boxes are fitted node by node as the descent reaches them
  const MeshBvh& b;
  const Eigen::Matrix3d R;
  const Eigen::Vector3d t;
  const bool identity;
  const double margin;
  const std::vector<char>& ignored;
  const std::vector<char>& all_ignored;  // per node of a: every face under it is ignored
  std::vector<std::vector<int>>& candidates;
  int box_tests = 0;

  void descend(int i, int j) {
    ++box_tests;
    a.fit_node(i);
    const MeshBvh::Node& na = a.node(i);
    const MeshBvh::Node& nb = b.node(j);
    if (na.face >= 0 ? ignored[na.face] != 0 : all_ignored[i] != 0) return;
    if (nodes_disjoint(na, nb, identity, R, t, margin)) return;
    const bool leaf_a = na.face >= 0, leaf_b = nb.face >= 0;
    if (na.num_faces * nb.num_faces <= kCandidateBucket) {
      // Small node pairs: every face pair is a candidate (a triangle test per step is cheaper than the
      // box tests of a descent to the leaves at every full query).
      const std::vector<int>& oa = a.leaf_order();
      const std::vector<int>& ob = b.leaf_order();
      for (int p = na.first_face; p < na.first_face + na.num_faces; ++p) {
        if (ignored[oa[p]]) continue;
        for (int q = nb.first_face; q < nb.first_face + nb.num_faces; ++q) candidates[oa[p]].push_back(ob[q]);
      }
      return;
    }
    if (leaf_b || (!leaf_a && na.box.extent.squaredNorm() >= nb.box.extent.squaredNorm())) {
      descend(na.first_child, j);
      descend(na.first_child + 1, j);
    } else {
      descend(i, nb.first_child);
      descend(i, nb.first_child + 1);
    }
  }
};

// The plain descent of collide() (bucketed leaves, pairs out directly), for motion faster than the
// margin per query; it fits a's boxes node by node and skips ignored faces and subtrees.
struct DirectTraversal {
  MeshBvh& a;
  const MeshBvh& b;
  const Eigen::Matrix3d R;
  const Eigen::Vector3d t;
  const bool identity;
  const std::vector<char>& ignored;
  const std::vector<char>& all_ignored;
  CollisionResult& result;

  void descend(int i, int j) {
    ++result.box_tests;
    a.fit_node(i);
    const MeshBvh::Node& na = a.node(i);
    const MeshBvh::Node& nb = b.node(j);
    if (na.face >= 0 ? ignored[na.face] != 0 : all_ignored[i] != 0) return;
    if (nodes_disjoint(na, nb, identity, R, t)) return;
    const bool leaf_a = na.face >= 0, leaf_b = nb.face >= 0;
    if (na.num_faces * nb.num_faces <= kBucket) {
      const std::vector<int>& oa = a.leaf_order();
      const std::vector<int>& ob = b.leaf_order();
      for (int p = na.first_face; p < na.first_face + na.num_faces; ++p) {
        if (ignored[oa[p]]) continue;
        for (int q = nb.first_face; q < nb.first_face + nb.num_faces; ++q) {
          ++result.triangle_tests;
          if (faces_intersect(a, b, identity, R, t, oa[p], ob[q])) result.pairs.push_back({oa[p], ob[q]});
        }
      }
      return;
    }
    if (leaf_b || (!leaf_a && na.box.extent.squaredNorm() >= nb.box.extent.squaredNorm())) {
      descend(na.first_child, j);
      descend(na.first_child + 1, j);
    } else {
      descend(i, nb.first_child);
      descend(i, nb.first_child + 1);
    }
  }
};

}  // namespace

CoherentCollider::CoherentCollider(const Options& options) : options_(options) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument("CoherentCollider: " + why);
}

void CoherentCollider::reset() {
  valid_ = false;
  direct_reference_ = false;
  statistics_ = CoherenceStatistics();
}

void CoherentCollider::set_ignored_faces(const std::vector<int>& faces) {
  for (const int f : faces)
    if (f < 0)
      throw std::out_of_range("CoherentCollider::set_ignored_faces: face id " + std::to_string(f) +
                              " is negative");
  ignored_list_ = faces;
  ignored_.clear();  // rebuilt against a's face count at the next query
  valid_ = false;
  direct_reference_ = false;
}

void CoherentCollider::full_query(MeshBvh& a, const MeshBvh& b, const Eigen::Isometry3d& pose_b,
                                  CollisionResult& result) {
  for (auto& list : candidates_) list.clear();
  update_ignored_nodes(a);
  CandidateTraversal traversal{a,
                               b,
                               pose_b.linear(),
                               pose_b.translation(),
                               is_identity(pose_b),
                               options_.margin,
                               ignored_,
                               all_ignored_,
                               candidates_};
  traversal.descend(0, 0);
  result.box_tests += traversal.box_tests;
  const Eigen::Matrix3Xi& F = a.faces();
  for (Eigen::Index f = 0; f < F.cols(); ++f)
    for (int k = 0; k < 3; ++k) reference_.block<3, 1>(3 * k, f) = local_.col(F(k, f));
  std::fill(retest_.begin(), retest_.end(), 1);
  ++statistics_.full_queries;
  valid_ = true;
  direct_reference_ = false;
  age_ = 0;
}

void CoherentCollider::direct_query(MeshBvh& a, const MeshBvh& b, const Eigen::Isometry3d& pose_b,
                                    CollisionResult& result) {
  update_ignored_nodes(a);
  DirectTraversal traversal{
      a, b, pose_b.linear(), pose_b.translation(), is_identity(pose_b), ignored_, all_ignored_, result};
  traversal.descend(0, 0);
  // The positions of this query are the reference against which the next one judges the motion.
  const Eigen::Matrix3Xi& F = a.faces();
  for (Eigen::Index f = 0; f < F.cols(); ++f)
    for (int k = 0; k < 3; ++k) reference_.block<3, 1>(3 * k, f) = local_.col(F(k, f));
  std::fill(retest_.begin(), retest_.end(), 1);
  ++statistics_.direct_queries;
  valid_ = false;
  direct_reference_ = true;
}

namespace {

// Marks the nodes of `a` whose faces are all ignored, so that traversals skip those subtrees whole (the
// attached part of a tongue lies in the jaw, where a descent would otherwise spend most of its box
// tests). Counted from the leaf order each time, since a rebuild() of a may have changed its tree.
void mark_ignored_nodes(const MeshBvh& a, const std::vector<char>& ignored, std::vector<int>& prefix,
                        std::vector<char>& all_ignored) {
  const int num_nodes = a.num_nodes();
  all_ignored.resize(num_nodes);
  prefix.resize(a.num_faces() + 1);
  prefix[0] = 0;
  for (int k = 0; k < a.num_faces(); ++k) prefix[k + 1] = prefix[k] + ignored[a.leaf_order()[k]];
  for (int i = 0; i < num_nodes; ++i) {
    const MeshBvh::Node& node = a.node(i);
    all_ignored[i] = prefix[node.first_face + node.num_faces] - prefix[node.first_face] == node.num_faces;
  }
}

// Builds the per-face ignore flags from the ids given, checking them against a's face count.
void flag_ignored_faces(const std::vector<int>& list, int m, const char* where, std::vector<char>& ignored) {
  ignored.assign(m, 0);
  for (const int f : list) {
    if (f >= m)
      throw std::out_of_range(std::string(where) + ": ignored face " + std::to_string(f) +
                              " is not a face of the deforming mesh (" + std::to_string(m) + " faces)");
    ignored[f] = 1;
  }
}

}  // namespace

void CoherentCollider::update_ignored_nodes(const MeshBvh& a) {
  mark_ignored_nodes(a, ignored_, ignored_prefix_, all_ignored_);
}

void CoherentCollider::face_query(int face, const MeshBvh& b, CollisionResult& result) {
  const Eigen::Matrix3Xi& F = a_->faces();
  const Eigen::Vector3d p0 = local_.col(F(0, face)), p1 = local_.col(F(1, face)), p2 = local_.col(F(2, face));
  // A box of the face in b's frame on the face's own axes (edge, in-plane normal, normal); degenerate
  // faces get b's axes. It only has to contain the triangle: tightness saves candidates.
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d e = p1 - p0;
  const Eigen::Vector3d n = e.cross(p2 - p0);
  const double e_len = e.norm(), n_len = n.norm();
  if (e_len > 0.0 && n_len > 1e-12 * e_len * (p2 - p0).norm()) {
    axes.col(0) = e / e_len;
    axes.col(2) = n / n_len;
    axes.col(1) = axes.col(2).cross(axes.col(0));
  }
  const Eigen::Vector3d s0 = axes.transpose() * p0, s1 = axes.transpose() * p1, s2 = axes.transpose() * p2;
  const Eigen::Vector3d lo = s0.cwiseMin(s1).cwiseMin(s2), hi = s0.cwiseMax(s1).cwiseMax(s2);
  const Eigen::Vector3d half = 0.5 * (hi - lo);
  // Grown by the margin, and by a rounding allowance of the projections.
  const Eigen::Vector3d extent = half.array() + (options_.margin + 1e-12 * half.maxCoeff());
  const Eigen::Vector3d centre = axes * (0.5 * (lo + hi));
  const double radius = extent.norm();
  std::vector<int>& list = candidates_[face];
  list.clear();
  stack_.clear();
  stack_.push_back(0);
  while (!stack_.empty()) {
    const int j = stack_.back();
    stack_.pop_back();
    ++result.box_tests;
    const MeshBvh::Node& nb = b.node(j);
    if (spheres_disjoint(centre, radius, nb.box.To, nb.radius) ||
        boxes_disjoint(axes, centre, extent, nb.box.axis, nb.box.To, nb.box.extent))
      continue;
    if (nb.face >= 0) {
      list.push_back(nb.face);
    } else {
      stack_.push_back(nb.first_child + 1);
      stack_.push_back(nb.first_child);
    }
  }
  for (int k = 0; k < 3; ++k) reference_.block<3, 1>(3 * k, face) = local_.col(F(k, face));
  retest_[face] = 1;
  ++statistics_.requeried_faces;
}

void CoherentCollider::collide(MeshBvh& a, const MeshBvh& b, const Eigen::Isometry3d& pose_b,
                               CollisionResult& result) {
  result.clear();
  check_fitted(b, "b");
  const int m = a.num_faces();
  if (&a != a_ || &b != b_ || b.version() != b_version_ || static_cast<int>(candidates_.size()) != m) {
    a_ = &a;
    b_ = &b;
    b_version_ = b.version();
    valid_ = false;
    direct_reference_ = false;
    candidates_.resize(m);
    hits_.resize(m);
    retest_.assign(m, 1);
    has_previous_ = false;
    reference_.resize(9, m);
    stale_.reserve(m);
    ignored_.clear();
  }
  if (static_cast<int>(ignored_.size()) != m)
    flag_ignored_faces(ignored_list_, m, "CoherentCollider::collide", ignored_);
  ++statistics_.queries;

  // The deforming vertices in b's frame: displacements there are the motion relative to b.
  const Eigen::Matrix3d R = pose_b.linear();
  const Eigen::Vector3d t = pose_b.translation();
  const bool identity = is_identity(pose_b);
  const Eigen::Matrix3Xd& X = a.vertices();
  if (local_.cols() != X.cols()) local_.resize(3, X.cols());
  if (identity) {
    local_ = X;
  } else {
    const Eigen::Matrix3d Rt = R.transpose();
    for (Eigen::Index v = 0; v < X.cols(); ++v) local_.col(v) = Rt * (X.col(v) - t);
  }

  const Eigen::Matrix3Xi& F = a.faces();
  // Faces that moved beyond the margin since their reference (the candidates' or the last direct query's).
  bool few_stale = false;
  if (valid_ || direct_reference_) {
    const double limit = options_.margin * (1.0 - kMarginSafety);
    const double limit2 = limit * limit;
    stale_.clear();
    for (int f = 0; f < m; ++f) {
      if (ignored_[f]) continue;
      double d2 = 0.0;
      for (int k = 0; k < 3; ++k)
        d2 = std::max(d2, (local_.col(F(k, f)) - reference_.block<3, 1>(3 * k, f)).squaredNorm());
      if (d2 > limit2) stale_.push_back(f);
    }
    few_stale = static_cast<double>(stale_.size()) <= options_.rebuild_fraction * m;
  }
  if (valid_) ++age_;
  if (valid_ && few_stale) {
    for (const int f : stale_) face_query(f, b, result);
  } else if ((valid_ && age_ <= 1) || (direct_reference_ && !few_stale)) {
    // The surface moves by more than the margin per query (candidates built at the last query are
    // already stale): new candidates would not survive either, so answer by the direct descent, which
    // costs less than collecting candidates. The next query checks the motion against this one's
    // positions and builds candidates again once it is slower than the margin.
    direct_query(a, b, pose_b, result);
    return;
  } else {
    full_query(a, b, pose_b, result);
  }

  // A face whose corners and candidates are exactly those of the last query (and b's pose too) has
  // exactly the same hits: between the rounds of a projection only the projected vertices move, so
  // only their faces are tested again.
  const bool same_pose = has_previous_ && pose_b.matrix() == previous_pose_.matrix();
  if (previous_.cols() != X.cols()) {
    previous_.resize(3, X.cols());
    has_previous_ = false;
  }
  vertex_moved_.resize(X.cols());
  for (Eigen::Index v = 0; v < X.cols(); ++v)
    vertex_moved_[v] = !same_pose || !has_previous_ || X.col(v) != previous_.col(v);
  int candidates = 0;
  for (int f = 0; f < m; ++f) {
    candidates += static_cast<int>(candidates_[f].size());
    std::vector<int>& hits = hits_[f];
    if (!retest_[f] && !vertex_moved_[F(0, f)] && !vertex_moved_[F(1, f)] && !vertex_moved_[F(2, f)]) {
      for (const int fb : hits) result.pairs.push_back({f, fb});
      continue;
    }
    retest_[f] = 0;
    hits.clear();
    for (const int fb : candidates_[f]) {
      ++result.triangle_tests;
      if (faces_intersect(a, b, identity, R, t, f, fb)) {
        result.pairs.push_back({f, fb});
        hits.push_back(fb);
      }
    }
  }
  previous_ = X;
  previous_pose_ = pose_b;
  has_previous_ = true;
  statistics_.candidates = candidates;
}

bool FrontColliderOptions::is_valid(std::string* why) const {
  if (!(regrow_factor >= 1.0) || !std::isfinite(regrow_factor)) {
    if (why != nullptr) *why = "FrontColliderOptions::regrow_factor must be finite and >= 1";
    return false;
  }
  return true;
}

namespace {
// A separated front pair is kept untested while its node of a has moved by less than its gap minus this
// fraction of the gap plus the two bounding radii: far above the rounding of the gap (about 1e-16
// relative to the boxes) and of the motion clocks, and above the distance up to which the triangle test
// counts nearly touching triangles as touching (1e-12 relative), at every scale.
constexpr double kGapSafety = 1e-9;
// The front starts afresh when the root's clock exceeds this many root radii: the clocks and budgets
// only grow, and their rounding grows with them.
constexpr double kClockLimit = 1e3;
// A front smaller than this never counts as grown (regrow_factor applies to larger ones).
constexpr std::size_t kMinFrontBase = 64;
constexpr unsigned kNodeMask = (1u << 30) - 1;  // node id bits of FrontCollider::Entry::code
// Separated pairs whose node of a has at most this many faces keep their separating plane: checking its
// vertices against the plane (one dot product each) then costs less than testing the pair again, which
// fits the node's box to the same vertices on three axes. On the tongue against palate and jaw, 8 / 16 /
// 64 / 256 / all faces: 1,432 / 1,392 / 1,362 / 1,354 / 1,350 k instructions per step.
constexpr int kPlaneFaces = 256;
// A separating plane lies at least at the nearest corner of the faces of b's node when it has at most this
// many faces, and otherwise at least at the near side of its box. Leaves only / 4 / 16 / 64 faces:
// 1,185 / 1,174 / 1,161 / 1,156 k instructions per step on the tongue against palate and jaw.
constexpr int kNearFaces = 16;
// A query is local when at most 1/kLocalFraction of the vertices moved (and b's pose did not change). The
// front is compacted before a query when more than 1/kDeadFraction of it is dead.
constexpr Eigen::Index kLocalFraction = 8;
constexpr std::size_t kDeadFraction = 4;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
}  // namespace

FrontCollider::FrontCollider(const Options& options) : options_(options) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument("FrontCollider: " + why);
}

void FrontCollider::reset() {
  restart_ = true;
  statistics_ = CoherenceStatistics();
}

void FrontCollider::set_ignored_faces(const std::vector<int>& faces) {
  for (const int f : faces)
    if (f < 0)
      throw std::out_of_range("FrontCollider::set_ignored_faces: face id " + std::to_string(f) +
                              " is negative");
  ignored_list_ = faces;
  ignored_.clear();  // rebuilt against a's face count at the next query
  restart_ = true;
}

void FrontCollider::start(MeshBvh& a, const MeshBvh& b) {
  if (static_cast<unsigned>(b.num_nodes()) > kNodeMask)
    throw std::length_error("FrontCollider: the tree of b has " + std::to_string(b.num_nodes()) +
                            " nodes, more than the 2^30 a front pair can name");
  a_ = &a;
  b_ = &b;
  b_version_ = b.version();
  a_builds_ = a.build_count();
  b_builds_ = b.build_count();
  const int num_nodes = a.num_nodes();
  clock_.assign(num_nodes, 0.0);
  node_motion_.assign(num_nodes, 0.0);
  // The inner nodes in breadth-first order reversed (children before their parents), with their first
  // child, so that the clocks are updated leaves first, then inner nodes, without a branch on the kind.
  inner_order_.clear();
  std::vector<int> queue{0};
  for (std::size_t k = 0; k < queue.size(); ++k) {
    const int c = a.first_child(queue[k]);
    if (c >= 0) {
      inner_order_.push_back({queue[k], c});
      queue.push_back(c);
      queue.push_back(c + 1);
    }
  }
  std::reverse(inner_order_.begin(), inner_order_.end());
  vertex_motion_.assign(a.vertices().cols(), 0.0);
  // What a local query needs: parents, the leaf of each face, the faces around each vertex.
  parent_.assign(num_nodes, -1);
  leaf_of_face_.assign(a.num_faces(), -1);
  for (int i = 0; i < num_nodes; ++i) {
    const int c = a.first_child(i);
    if (c >= 0) parent_[c] = parent_[c + 1] = i;
    if (a.is_leaf(i)) leaf_of_face_[a.leaf_face(i)] = i;
  }
  const Eigen::Matrix3Xi& F = a.faces();
  const Eigen::Index n = a.vertices().cols();
  // The distinct vertices under each node with at most kPlaneFaces faces (about a third of their
  // corners), for the separating planes.
  plane_vertex_offsets_.assign(num_nodes + 1, 0);
  plane_vertices_.clear();
  for (int i = 0; i < num_nodes; ++i) {
    const MeshBvh::Node& node = a.node(i);
    const std::size_t begin = plane_vertices_.size();
    if (node.num_faces <= kPlaneFaces) {
      for (int p = node.first_face; p < node.first_face + node.num_faces; ++p)
        for (int c = 0; c < 3; ++c) plane_vertices_.push_back(F(c, a.leaf_order()[p]));
      std::sort(plane_vertices_.begin() + begin, plane_vertices_.end());
      plane_vertices_.erase(std::unique(plane_vertices_.begin() + begin, plane_vertices_.end()),
                            plane_vertices_.end());
    }
    plane_vertex_offsets_[i + 1] = static_cast<int>(plane_vertices_.size());
  }
  vertex_face_offsets_.assign(n + 1, 0);
  for (Eigen::Index f = 0; f < F.cols(); ++f)
    for (int k = 0; k < 3; ++k) ++vertex_face_offsets_[F(k, f) + 1];
  for (Eigen::Index v = 0; v < n; ++v) vertex_face_offsets_[v + 1] += vertex_face_offsets_[v];
  vertex_faces_.assign(vertex_face_offsets_[n], -1);
  {
    std::vector<int> fill(vertex_face_offsets_.begin(), vertex_face_offsets_.end() - 1);
    for (Eigen::Index f = 0; f < F.cols(); ++f)
      for (int k = 0; k < 3; ++k) vertex_faces_[fill[F(k, f)]++] = static_cast<int>(f);
  }
  moved_.clear();
  moved_.reserve(n / kLocalFraction + 1);
  vertex_stamp_.assign(n, -1);
  node_stamp_.assign(num_nodes, -1);
  dirty_.clear();
  dirty_.reserve(num_nodes);
  chain_head_.assign(num_nodes, -1);
  dead_ = 0;
  ignored_.clear();
  restart_ = true;
}

// Appends next_ (and next_planes_) to the front, each pair linked into its node's chain.
void FrontCollider::append_next() {
  planes_.insert(planes_.end(), next_planes_.begin(), next_planes_.end());
  for (const Entry& e : next_) {
    const int p = static_cast<int>(front_.size());
    front_.push_back(e);
    chain_next_.push_back(chain_head_[e.i]);
    chain_head_[e.i] = p;
    const unsigned state = e.code >> 30;
    if (state == 2) hits_.push_back(p);
    if (state != 0) ++statistics_.candidates;
  }
}

void FrontCollider::local_query(const MeshBvh& a, const MeshBvh& b, CollisionResult& result) {
  ++statistics_.local_queries;
  ++stamp_;
  // Motion clocks of the nodes over the moved vertices, the same values as the full update gives (it adds
  // exact zeros everywhere else).
  for (const int v : moved_) vertex_stamp_[v] = stamp_;
  auto motion_of = [&](int v) { return vertex_stamp_[v] == stamp_ ? vertex_motion_[v] : 0.0; };
  const Eigen::Matrix3Xi& F = a.faces();
  dirty_.clear();
  for (const int v : moved_) {
    for (int k = vertex_face_offsets_[v]; k < vertex_face_offsets_[v + 1]; ++k) {
      const int f = vertex_faces_[k];
      const int leaf = leaf_of_face_[f];
      if (node_stamp_[leaf] == stamp_) continue;
      const double motion = std::max({motion_of(F(0, f)), motion_of(F(1, f)), motion_of(F(2, f))});
      node_stamp_[leaf] = stamp_;
      node_motion_[leaf] = motion;
      dirty_.push_back(leaf);
      // Up to the root, or to the first ancestor that already carries at least this motion (then so do
      // all of its ancestors).
      for (int p = parent_[leaf]; p >= 0; p = parent_[p]) {
        if (node_stamp_[p] != stamp_) {
          node_stamp_[p] = stamp_;
          node_motion_[p] = motion;
          dirty_.push_back(p);
        } else if (node_motion_[p] >= motion) {
          break;
        } else {
          node_motion_[p] = motion;
        }
      }
    }
  }
  for (const int i : dirty_) clock_[i] += node_motion_[i];
  // Only the pairs of moved nodes can have used up their budgets; they are found through the chains of
  // front positions per node of a. Dead pairs are unlinked from the chains on the way: the leaf pairs
  // near the contacts die and are appended again at every query, and without the unlinking each query
  // would walk past all their dead copies since the last compaction (about 500 per re-detection on the
  // tongue against palate and jaw).
  report_kept_hits(a, b, true, result);
  for (const int i : dirty_) {
    int* link = &chain_head_[i];
    while (*link >= 0) {
      const int p = *link;
      if (!within_budget(front_[p], true)) visit(p);
      if ((front_[p].code >> 30) == 3)
        *link = chain_next_[p];
      else
        link = &chain_next_[p];
    }
  }
  append_next();
}

// Reports the intersecting leaf pairs of the front that keep their answer in this query (those tested
// again are reported by process()), and drops the positions of pairs no longer intersecting from hits_.
void FrontCollider::report_kept_hits(const MeshBvh& a, const MeshBvh& b, bool same_pose,
                                     CollisionResult& result) {
  std::size_t live = 0;
  for (const int p : hits_) {
    const Entry& e = front_[p];
    if ((e.code >> 30) != 2) continue;  // no longer intersecting, or dead
    hits_[live++] = p;
    if (same_pose && clock_[e.i] < e.budget)
      result.pairs.push_back({a.leaf_face(e.i), b.leaf_face(static_cast<int>(e.code & kNodeMask))});
  }
  hits_.resize(live);
}

// Front pair p, beyond its budget (within_budget() is false), is kept while its plane still separates it;
// otherwise it is tested again. A separated pair whose retest gives back one pair of the same node of a
// replaces itself and keeps its place and chain. Any other retested pair dies in place (dropped when the
// front is compacted), and its replacements are appended and linked by append_next(): leaf pairs too,
// although they replace themselves, so that the pairs tested in every query (those near the contacts) gather
// at the end of the front and the scan's branch on them is predictable. Replaced in place, they cost 45 %
// more mispredicted branches in the benchmark's run (1.11 M against 0.79 M, callgrind's model).
void FrontCollider::visit(std::size_t p) {
  Entry& e = front_[p];
  const unsigned state = e.code >> 30;
  if (state == 3 || (state == 0 && renew_by_plane(e, planes_[p]))) return;
  ++statistics_.retested_pairs;
  if (state != 0) --statistics_.candidates;
  const int i = e.i;
  const std::size_t before = next_.size();
  process(i, static_cast<int>(e.code & kNodeMask));
  // process() may have grown next_, but front_ (and so e) stays where it is.
  if (state == 0 && next_.size() == before + 1 && next_.back().i == i) {
    const unsigned now = next_.back().code >> 30;
    if (now != 0) ++statistics_.candidates;
    if (now == 2) hits_.push_back(static_cast<int>(p));
    e = next_.back();
    next_.pop_back();
    planes_[p] = next_planes_.back();
    next_planes_.pop_back();
  } else {
    e.code |= 3u << 30;
    e.budget = -kInfinity;
    ++dead_;
  }
}

// Drops the dead pairs and links the chains and hits_ of the remaining ones anew.
void FrontCollider::compact() {
  ++statistics_.compactions;
  std::size_t kept = 0;
  for (std::size_t p = 0; p < front_.size(); ++p) {
    if ((front_[p].code >> 30) == 3) continue;
    front_[kept] = front_[p];
    planes_[kept++] = planes_[p];
  }
  front_.resize(kept);
  planes_.resize(kept);
  dead_ = 0;
  std::fill(chain_head_.begin(), chain_head_.end(), -1);
  chain_next_.resize(kept);
  hits_.clear();
  for (std::size_t p = 0; p < kept; ++p) {
    const int i = front_[p].i;
    chain_next_[p] = chain_head_[i];
    chain_head_[i] = static_cast<int>(p);
    if ((front_[p].code >> 30) == 2) hits_.push_back(static_cast<int>(p));
  }
}

// Whether separated pair e, whose clock has used up its gap, is still separated by its plane: the
// distance of the vertices under e.i (in b's frame) from the plane (whose offset already has the safety
// allowance taken off), less 1e-12 of the farthest one's offset (far above the rounding of dot products
// of coordinates), is then its new gap.
bool FrontCollider::renew_by_plane(Entry& e, const Plane& plane) {
  if (!(plane.offset > -kInfinity)) return false;
  const double farthest = farthest_vertex(e.i, plane.n);
  const double left = plane.offset - farthest - 1e-12 * std::abs(farthest);
  if (!(left > 0.0)) return false;
  e.budget = clock_[e.i] + left;
  ++statistics_.renewed_pairs;
  return true;
}

// A separated pair (i, j) with a gap along `world_axis` (from i to j) enters next_, with its separating
// plane in b's frame when i has its vertices listed (at most kPlaneFaces faces).
void FrontCollider::separated(int i, int j, double gap, const Eigen::Vector3d& world_axis) {
  next_.push_back(make_entry(i, j, 0, clock_[i] + gap));
  Plane plane;
  if (plane_vertex_offsets_[i] < plane_vertex_offsets_[i + 1]) {
    const Eigen::Vector3d n = identity_ ? world_axis : Eigen::Vector3d(R_.transpose() * world_axis);
    const double length = n.norm();
    if (length > 0.0) {
      for (int k = 0; k < 3; ++k) plane.n[k] = n[k] / length;
      const Eigen::Vector3d u(plane.n[0], plane.n[1], plane.n[2]);
      // The faces of j lie beyond their nearest corner along the unit normal (b's vertices are in b's
      // frame), and no valid offset lies farther: for j with at most kNearFaces faces that corner is the
      // offset. For larger j, whose corners would cost more than they give, the faces lie beyond the near
      // side of j's box and at least gap / |axis| beyond the farthest vertex under i: the larger of the
      // two. The safety allowance (kGapSafety of the two radii as of this test, and 1e-12 of the offset)
      // comes off the offset here, once, rather than at every renewal.
      const MeshBvh::Node& nb = b_->node(j);
      double offset;
      if (nb.num_faces <= kNearFaces) {
        const Eigen::Matrix3Xd& Vb = b_->vertices();
        const Eigen::Matrix3Xi& Fb = b_->faces();
        offset = kInfinity;
        for (int q = nb.first_face; q < nb.first_face + nb.num_faces; ++q) {
          const int f = b_->leaf_order()[q];
          offset =
              std::min({offset, u.dot(Vb.col(Fb(0, f))), u.dot(Vb.col(Fb(1, f))), u.dot(Vb.col(Fb(2, f)))});
        }
      } else {
        const double near = u.dot(nb.box.To) - (nb.box.axis.transpose() * u).cwiseAbs().dot(nb.box.extent);
        offset = std::max(farthest_vertex(i, plane.n) + gap / length, near);
      }
      plane.offset = offset - kGapSafety * (qa_->node(i).radius + nb.radius) - 1e-12 * std::abs(offset);
    }
  }
  next_planes_.push_back(plane);
}

// The largest n · x over the vertices under node i of a (at most kPlaneFaces faces), in b's frame.
double FrontCollider::farthest_vertex(int i, const double* n) const {
  double farthest = -kInfinity;
  for (int k = plane_vertex_offsets_[i]; k < plane_vertex_offsets_[i + 1]; ++k) {
    const double* x = &local_(0, plane_vertices_[k]);
    farthest = std::max(farthest, n[0] * x[0] + n[1] * x[1] + n[2] * x[2]);
  }
  return farthest;
}

void FrontCollider::process(int i, int j) {
  ++result_->box_tests;
  qa_->fit_node(i);
  const MeshBvh::Node& na = qa_->node(i);
  const MeshBvh::Node& nb = b_->node(j);
  if (na.face >= 0 ? ignored_[na.face] != 0 : all_ignored_[i] != 0) return;
  // A pair counts as separated only when its gap exceeds the safety allowance, so that pairs closer than
  // that are decided by the triangle test, as in collide().
  auto usable = [&](double gap) { return gap - kGapSafety * (std::abs(gap) + na.radius + nb.radius); };
  const bool leaf_a = na.face >= 0, leaf_b = nb.face >= 0;
  if (leaf_a && leaf_b) {
    // Leaf pairs: the spheres, then the planes of the two triangles (a cheaper and, for flat triangles,
    // about as good a bound as the boxes), then the boxes, then the triangle test.
    const Eigen::Vector3d c = identity_ ? Eigen::Vector3d(nb.box.To) : Eigen::Vector3d(R_ * nb.box.To + t_);
    const Eigen::Vector3d centres = c - na.box.To;
    const double distance = centres.norm();
    double gap = usable(distance - na.radius - nb.radius);
    Eigen::Vector3d axis;
    if (gap > 0.0) axis = centres / distance;
    if (!(gap > 0.0)) {
      const Eigen::Matrix3Xd& Va = qa_->vertices();
      const Eigen::Matrix3Xd& Vb = b_->vertices();
      const Eigen::Matrix3Xi& Fa = qa_->faces();
      const Eigen::Matrix3Xi& Fb = b_->faces();
      const int fa = na.face, fb = nb.face;
      const Eigen::Vector3d b0 =
          identity_ ? Eigen::Vector3d(Vb.col(Fb(0, fb))) : Eigen::Vector3d(R_ * Vb.col(Fb(0, fb)) + t_);
      const Eigen::Vector3d b1 =
          identity_ ? Eigen::Vector3d(Vb.col(Fb(1, fb))) : Eigen::Vector3d(R_ * Vb.col(Fb(1, fb)) + t_);
      const Eigen::Vector3d b2 =
          identity_ ? Eigen::Vector3d(Vb.col(Fb(2, fb))) : Eigen::Vector3d(R_ * Vb.col(Fb(2, fb)) + t_);
      gap = usable(
          triangle_plane_gap(Va.col(Fa(0, fa)), Va.col(Fa(1, fa)), Va.col(Fa(2, fa)), b0, b1, b2, axis));
      if (!(gap > 0.0)) gap = usable(node_gap(na, nb, identity_, R_, t_, axis));
      if (!(gap > 0.0)) {
        ++result_->triangle_tests;
        const bool hit = faces_intersect(*qa_, *b_, identity_, R_, t_, fa, fb);
        // Kept while the clock has not moved at all: the next double above it; no plane.
        next_.push_back(make_entry(i, j, hit ? 2 : 1, std::nextafter(clock_[i], kInfinity)));
        next_planes_.emplace_back();
        if (hit) result_->pairs.push_back({fa, fb});
        return;
      }
    }
    separated(i, j, gap, axis);
    return;
  }
  Eigen::Vector3d axis;
  const double gap = usable(node_gap(na, nb, identity_, R_, t_, axis));
  if (gap > 0.0) {
    separated(i, j, gap, axis);
    return;
  }
  // Split the larger box, as collide() does.
  if (leaf_b || (!leaf_a && na.box.extent.squaredNorm() >= nb.box.extent.squaredNorm())) {
    process(na.first_child, j);
    process(na.first_child + 1, j);
  } else {
    process(i, nb.first_child);
    process(i, nb.first_child + 1);
  }
}

void FrontCollider::collide(MeshBvh& a, const MeshBvh& b, const Eigen::Isometry3d& pose_b,
                            CollisionResult& result) {
  result.clear();
  check_fitted(b, "b");
  if (&a != a_ || &b != b_ || b.version() != b_version_ || a.build_count() != a_builds_ ||
      b.build_count() != b_builds_ || static_cast<int>(clock_.size()) != a.num_nodes() ||
      static_cast<Eigen::Index>(vertex_motion_.size()) != a.vertices().cols())
    start(a, b);
  const int m = a.num_faces();
  if (static_cast<int>(ignored_.size()) != m) {
    flag_ignored_faces(ignored_list_, m, "FrontCollider::collide", ignored_);
    restart_ = true;
  }
  ++statistics_.queries;

  qa_ = &a;
  result_ = &result;
  R_ = pose_b.linear();
  t_ = pose_b.translation();
  identity_ = is_identity(pose_b);
  // The deforming vertices in b's frame: displacements there are the motion relative to b. local_ holds
  // them as of the last query and is brought up to date vertex by vertex, with each one's motion.
  const Eigen::Matrix3Xd& X = a.vertices();
  const Eigen::Index n = X.cols();
  const Eigen::Matrix3d Rt = R_.transpose();
  auto in_b = [&](Eigen::Index v) -> Eigen::Vector3d {
    return identity_ ? Eigen::Vector3d(X.col(v)) : Eigen::Vector3d(Rt * (X.col(v) - t_));
  };
  auto move_vertex = [&](Eigen::Index v) {
    const Eigen::Vector3d x = in_b(v);
    vertex_motion_[v] = (x - local_.col(v)).norm();
    local_.col(v) = x;
  };
  if (local_.cols() != n) {
    local_.resize(3, n);
    restart_ = true;
  }
  if (!restart_ && clock_[0] > kClockLimit * a.node(0).radius) restart_ = true;
  if (!restart_ && front_.size() - dead_ > options_.regrow_factor * std::max(front_base_, kMinFrontBase))
    restart_ = true;

  next_.clear();
  next_planes_.clear();
  if (restart_) {
    for (Eigen::Index v = 0; v < n; ++v) local_.col(v) = in_b(v);
    front_.clear();
    planes_.clear();
    chain_next_.clear();
    std::fill(chain_head_.begin(), chain_head_.end(), -1);
    hits_.clear();
    dead_ = 0;
    mark_ignored_nodes(a, ignored_, ignored_prefix_, all_ignored_);
    std::fill(clock_.begin(), clock_.end(), 0.0);
    process(0, 0);
    front_base_ = next_.size();
    // Room for the front up to the size that makes the next query start afresh, its dead pairs and that
    // query's growth: steady-state queries then never allocate.
    const std::size_t room = static_cast<std::size_t>(
        (options_.regrow_factor + 2.0) * static_cast<double>(std::max(front_base_, kMinFrontBase)));
    front_.reserve(room);
    next_.reserve(room);
    planes_.reserve(room);
    next_planes_.reserve(room);
    chain_next_.reserve(room);
    hits_.reserve(room);
    ++statistics_.full_queries;
    statistics_.candidates = 0;
    restart_ = false;
  } else {
    if (dead_ > front_.size() / kDeadFraction) compact();
    // Leaf pairs were decided in the old pose of b: a change of pose, even one that leaves a's vertices
    // where they were in b's frame, tests them again (the triangle test runs in the world frame).
    const bool same_pose = pose_b.matrix() == previous_pose_.matrix();
    if (same_pose) {
      // The vertices that moved in b's frame are those that moved in the world. When a's vertices changed
      // once since the last query, the tree lists them; otherwise they are compared.
      moved_.clear();
      const std::size_t limit = static_cast<std::size_t>(n / kLocalFraction);
      bool local = true;
      if (a.version() == a_version_ + 1) {
        const std::vector<int>& changed = a.changed_vertices();
        local = changed.size() <= limit;
        if (local) moved_.assign(changed.begin(), changed.end());
      } else if (a.version() != a_version_) {
        for (Eigen::Index v = 0; v < n && moved_.size() <= limit; ++v)
          if (in_b(v) != local_.col(v)) moved_.push_back(static_cast<int>(v));
        local = moved_.size() <= limit;
      }
      if (local) {
        for (const int v : moved_) move_vertex(v);
        local_query(a, b, result);
        a_version_ = a.version();
        statistics_.front_pairs = static_cast<int>(front_.size() - dead_);
        result_ = nullptr;
        return;
      }
    }
    // Motion clocks: the largest displacement under each node in this query, summed over queries.
    for (Eigen::Index v = 0; v < n; ++v) move_vertex(v);
    const Eigen::Matrix3Xi& F = a.faces();
    for (Eigen::Index f = 0; f < F.cols(); ++f)
      node_motion_[leaf_of_face_[f]] =
          std::max({vertex_motion_[F(0, f)], vertex_motion_[F(1, f)], vertex_motion_[F(2, f)]});
    for (const auto& [i, c] : inner_order_) node_motion_[i] = std::max(node_motion_[c], node_motion_[c + 1]);
    for (std::size_t i = 0; i < clock_.size(); ++i) clock_[i] += node_motion_[i];
    // The scan: every pair is visited where it lies; the replacements of split pairs are appended after
    // it.
    report_kept_hits(a, b, same_pose, result);
    const std::size_t size = front_.size();
    for (std::size_t p = 0; p < size; ++p)
      if (!within_budget(front_[p], same_pose)) visit(p);
  }
  append_next();
  a_version_ = a.version();
  previous_pose_ = pose_b;
  statistics_.front_pairs = static_cast<int>(front_.size() - dead_);
  result_ = nullptr;
}

void collide_brute_force(const Eigen::Matrix3Xd& Va, const Eigen::Matrix3Xi& Fa, const Eigen::Matrix3Xd& Vb,
                         const Eigen::Matrix3Xi& Fb, const Eigen::Isometry3d& pose_b,
                         CollisionResult& result) {
  result.clear();
  const Eigen::Matrix3d R = pose_b.linear();
  const Eigen::Vector3d t = pose_b.translation();
  for (Eigen::Index fa = 0; fa < Fa.cols(); ++fa) {
    for (Eigen::Index fb = 0; fb < Fb.cols(); ++fb) {
      ++result.triangle_tests;
      if (triangles_intersect(Va.col(Fa(0, fa)), Va.col(Fa(1, fa)), Va.col(Fa(2, fa)),
                              R * Vb.col(Fb(0, fb)) + t, R * Vb.col(Fb(1, fb)) + t,
                              R * Vb.col(Fb(2, fb)) + t))
        result.pairs.push_back({static_cast<int>(fa), static_cast<int>(fb)});
    }
  }
}

}  // namespace glossa::contact

#include <algorithm>
#include <cmath>
#include <glossa/contact/closest_point.hpp>
#include <glossa/contact/triangle_mesh.hpp>
#include <limits>
#include <stdexcept>

namespace glossa::contact {

namespace {

Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return Eigen::Vector3d(1.0 - t, t, 0.0);
}

// Barycentric coordinates below this are treated as zero when naming the feature that holds a closest
// point, so that a point a rounding error away from an edge takes the edge's pseudo-normal.
constexpr double kFeatureTolerance = 1e-12;

double squared_distance_to_box(const fcl::OBBd& box, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = box.axis.transpose() * (p - box.To);
  const Eigen::Vector3d excess = (d.cwiseAbs() - box.extent).cwiseMax(0.0);
  return excess.squaredNorm();
}

}  // namespace

Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a;
  const double cross2 = ab.cross(ac).squaredNorm();
  if (!(cross2 > 1e-28 * ab.squaredNorm() * ac.squaredNorm())) {
    // Zero-area triangle: the closest point is on one of its edges.
    const Eigen::Vector3d s0 = closest_on_segment(p, a, b);
    const Eigen::Vector3d s1 = closest_on_segment(p, b, c);
    const Eigen::Vector3d s2 = closest_on_segment(p, c, a);
    const Eigen::Vector3d c0(s0[0], s0[1], 0.0), c1(0.0, s1[0], s1[1]), c2(s2[1], 0.0, s2[0]);
    auto dist2 = [&](const Eigen::Vector3d& w) { return (w[0] * a + w[1] * b + w[2] * c - p).squaredNorm(); };
    const double d0 = dist2(c0), d1 = dist2(c1), d2 = dist2(c2);
    if (d0 <= d1 && d0 <= d2) return c0;
    return d1 <= d2 ? c1 : c2;
  }
  // Voronoi regions of the triangle's vertices, edges and face, tested in that order.
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return Eigen::Vector3d(1.0, 0.0, 0.0);
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return Eigen::Vector3d(0.0, 1.0, 0.0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    return Eigen::Vector3d(1.0 - v, v, 0.0);
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return Eigen::Vector3d(0.0, 0.0, 1.0);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    return Eigen::Vector3d(1.0 - w, 0.0, w);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return Eigen::Vector3d(0.0, 1.0 - w, w);
  }
  const double inv = 1.0 / (va + vb + vc);
  const double v = vb * inv, w = vc * inv;
  return Eigen::Vector3d(1.0 - v - w, v, w);
}

ClosestPointTree::ClosestPointTree(const Eigen::Matrix3Xd& V, const Eigen::Matrix3Xi& F) : tree_(V, F) {
  const MeshTopology topology(F, static_cast<int>(V.cols()));
  closed_ = topology.is_closed();
  face_edges_.resize(3 * F.cols());
  for (Eigen::Index f = 0; f < F.cols(); ++f)
    for (int k = 0; k < 3; ++k) face_edges_[3 * f + k] = topology.face_edge(static_cast<int>(f), k);
  edge_faces_.resize(topology.num_edges());
  for (int e = 0; e < topology.num_edges(); ++e) edge_faces_[e] = topology.edge_faces(e);
  face_normals_.resize(3, F.cols());
  vertex_normals_.resize(3, V.cols());
  update_normals();
}

void ClosestPointTree::refit(const Eigen::Matrix3Xd& V) {
  tree_.refit(V);
  update_normals();
}

void ClosestPointTree::update_normals() {
  const Eigen::Matrix3Xd& V = tree_.vertices();
  const Eigen::Matrix3Xi& F = tree_.faces();
  vertex_normals_.setZero();
  for (Eigen::Index f = 0; f < F.cols(); ++f) {
    const Eigen::Vector3d a = V.col(F(0, f)), b = V.col(F(1, f)), c = V.col(F(2, f));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    face_normals_.col(f) = len > 0.0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d corner[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d u = corner[(k + 1) % 3] - corner[k], w = corner[(k + 2) % 3] - corner[k];
      const double angle = std::atan2(u.cross(w).norm(), u.dot(w));
      vertex_normals_.col(F(k, f)) += angle * face_normals_.col(f);
    }
  }
  for (Eigen::Index v = 0; v < vertex_normals_.cols(); ++v) {
    const double len = vertex_normals_.col(v).norm();
    if (len > 0.0) vertex_normals_.col(v) /= len;
  }
}

void ClosestPointTree::search(int node, const Eigen::Vector3d& p, ClosestPoint& best) const {
  if (tree_.is_leaf(node)) {
    const int f = tree_.leaf_face(node);
    const Eigen::Matrix3Xd& V = tree_.vertices();
    const Eigen::Matrix3Xi& F = tree_.faces();
    const Eigen::Vector3d a = V.col(F(0, f)), b = V.col(F(1, f)), c = V.col(F(2, f));
    const Eigen::Vector3d w = closest_point_on_triangle(p, a, b, c);
    const Eigen::Vector3d q = w[0] * a + w[1] * b + w[2] * c;
    const double d2 = (q - p).squaredNorm();
    if (d2 < best.squared_distance || (best.face < 0 && d2 <= best.squared_distance)) {
      best.face = f;
      best.barycentric = w;
      best.point = q;
      best.squared_distance = d2;
    }
    return;
  }
  const int left = tree_.first_child(node), right = left + 1;
  const double dl = squared_distance_to_box(tree_.node_box(left), p);
  const double dr = squared_distance_to_box(tree_.node_box(right), p);
  const int first = dl <= dr ? left : right, second = dl <= dr ? right : left;
  const double d_first = std::min(dl, dr), d_second = std::max(dl, dr);
  if (d_first <= best.squared_distance) search(first, p, best);
  if (d_second <= best.squared_distance) search(second, p, best);
}

ClosestPoint ClosestPointTree::closest_point(const Eigen::Vector3d& p, double max_distance,
                                             int hint_face) const {
  ClosestPoint best;
  best.squared_distance =
      max_distance >= 0.0 ? max_distance * max_distance : std::numeric_limits<double>::infinity();
  if (hint_face >= 0) {
    if (hint_face >= tree_.num_faces())
      throw std::invalid_argument("ClosestPointTree::closest_point: hint_face " + std::to_string(hint_face) +
                                  " is not a face of the mesh (" + std::to_string(tree_.num_faces()) +
                                  " faces)");
    // Only the bound is taken from the hint (best.face stays −1): the search then meets the same first
    // face at the minimum distance as an unbounded search, because every box on the way to it is at
    // most that distance away, and the leaf test accepts a distance equal to the bound while no face
    // has been found.
    const Eigen::Matrix3Xd& V = tree_.vertices();
    const Eigen::Matrix3Xi& F = tree_.faces();
    const Eigen::Vector3d a = V.col(F(0, hint_face)), b = V.col(F(1, hint_face)), c = V.col(F(2, hint_face));
    const Eigen::Vector3d w = closest_point_on_triangle(p, a, b, c);
    best.squared_distance =
        std::min(best.squared_distance, (w[0] * a + w[1] * b + w[2] * c - p).squaredNorm());
  }
  if (squared_distance_to_box(tree_.node_box(0), p) <= best.squared_distance) search(0, p, best);
  if (best.face < 0) best.squared_distance = std::numeric_limits<double>::infinity();
  return best;
}

Eigen::Vector3d ClosestPointTree::pseudo_normal(const ClosestPoint& cp) const {
  if (cp.face < 0 || cp.face >= tree_.num_faces())
    throw std::invalid_argument("ClosestPointTree::pseudo_normal: face " + std::to_string(cp.face) +
                                " is not a face of the mesh");
  const Eigen::Vector3d& w = cp.barycentric;
  int zeros = 0, nonzero_corner = 0, zero_corner = 0;
  for (int k = 0; k < 3; ++k) {
    if (w[k] <= kFeatureTolerance) {
      ++zeros;
      zero_corner = k;
    } else {
      nonzero_corner = k;
    }
  }
  if (zeros >= 2) return vertex_normals_.col(tree_.faces()(nonzero_corner, cp.face));
  if (zeros == 1) {
    // Edge k joins corners k and k + 1, so the edge opposite corner k is edge k + 1.
    const auto& faces = edge_faces_[face_edges_[3 * cp.face + (zero_corner + 1) % 3]];
    Eigen::Vector3d n = face_normals_.col(faces[0]);
    if (faces[1] >= 0) n += face_normals_.col(faces[1]);
    const double len = n.norm();
    return len > 0.0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d(face_normals_.col(cp.face));
  }
  return face_normals_.col(cp.face);
}

double ClosestPointTree::signed_distance(const Eigen::Vector3d& p, ClosestPoint* closest) const {
  if (!closed_)
    throw std::logic_error(
        "ClosestPointTree::signed_distance: the mesh is not closed (it has boundary edges)");
  const ClosestPoint cp = closest_point(p);
  if (closest != nullptr) *closest = cp;
  const double d = std::sqrt(cp.squared_distance);
  return (p - cp.point).dot(pseudo_normal(cp)) < 0.0 ? -d : d;
}

}  // namespace glossa::contact

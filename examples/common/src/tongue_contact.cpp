#include "glossa/vocal_tract/tongue_contact.hpp"

#include <cmath>
#include <stdexcept>

namespace glossa::vocal_tract {

bool TongueContactOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& r) {
    if (why != nullptr) *why = "TongueContactOptions: " + r;
    return false;
  };
  if (!(stiffness_per_area > 0.0 && std::isfinite(stiffness_per_area)))
    return fail("stiffness_per_area must be > 0 and finite");
  if (!(search_distance > 0.0 && search_distance < 0.05))
    return fail("search_distance must be in (0, 0.05) m");
  if (why != nullptr) why->clear();
  return true;
}

TongueContactField::TongueContactField(const SurfaceEmbedding& embedding, const TriangleMesh& rest_surface,
                                       const std::vector<const TriangleMesh*>& walls,
                                       const TongueContactOptions& options)
    : options_(options) {
  std::string why;
  if (!options_.is_valid(&why)) throw std::invalid_argument(why);
  const int n = embedding.point_count();
  if (n != rest_surface.vertex_count()) {
    throw std::invalid_argument("TongueContactField: the embedding has " + std::to_string(n) +
                                " points but the rest surface " +
                                std::to_string(rest_surface.vertex_count()) + " vertices");
  }
  // A third of the area of the faces around each vertex: the share of the surface a point stands for.
  std::vector<double> area(static_cast<std::size_t>(n), 0.0);
  for (int f = 0; f < rest_surface.face_count(); ++f) {
    const Eigen::Vector3d a = rest_surface.vertices.col(rest_surface.faces(0, f));
    const Eigen::Vector3d b = rest_surface.vertices.col(rest_surface.faces(1, f));
    const Eigen::Vector3d c = rest_surface.vertices.col(rest_surface.faces(2, f));
    const double third = (b - a).cross(c - a).norm() / 6.0;
    for (int k = 0; k < 3; ++k) area[static_cast<std::size_t>(rest_surface.faces(k, f))] += third;
  }
  nodes_.resize(static_cast<std::size_t>(n));
  weights_.resize(static_cast<std::size_t>(n));
  stiffness_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    nodes_[k] = embedding.nodes(i);
    weights_[k] = embedding.weights(i);
    stiffness_[k] = options_.stiffness_per_area * area[k];
  }
  for (std::size_t w = 0; w < walls.size(); ++w) {
    if (walls[w] == nullptr)
      throw std::invalid_argument("TongueContactField: wall " + std::to_string(w) + " is null");
    auto tree = std::make_unique<contact::ClosestPointTree>(walls[w]->vertices, walls[w]->faces);
    if (!tree->is_closed())
      throw std::invalid_argument("TongueContactField: wall " + std::to_string(w) +
                                  " is not a closed surface");
    walls_.push_back(std::move(tree));
  }
}

void TongueContactField::declare_pattern(std::vector<std::pair<int, int>>& pairs) const {
  for (const auto& element_nodes : nodes_) {
    for (int a : element_nodes) {
      for (int b : element_nodes) pairs.emplace_back(a, b);
    }
  }
}

Eigen::Vector3d TongueContactField::point(const Eigen::Matrix3Xd& x, int i) const {
  const auto k = static_cast<std::size_t>(i);
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int c = 0; c < 8; ++c)
    p += weights_[k][static_cast<std::size_t>(c)] * x.col(nodes_[k][static_cast<std::size_t>(c)]);
  return p;
}

bool TongueContactField::closest_wall(const Eigen::Vector3d& p, WallContact& contact) const {
  bool found = false;
  for (const auto& tree : walls_) {
    const contact::ClosestPoint cp = tree->closest_point(p, options_.search_distance);
    if (cp.face < 0) continue;
    const double g = (p - cp.point).dot(tree->pseudo_normal(cp));
    // Of two walls (where palate and pharynx meet) the one penetrated deepest decides.
    if (found && g >= contact.gap) continue;
    found = true;
    contact.gap = g;
    contact.to_surface = cp.point - p;
    // ∂q/∂p of the closest point q: the tangent plane inside a face, the edge direction on an edge,
    // zero at a vertex (barycentric zeros tell which, as in the pseudo-normal).
    const Eigen::Vector3d& w = cp.barycentric;
    int zeros = 0, zero_corner = 0;
    for (int k = 0; k < 3; ++k) {
      if (w[k] <= 1e-12) {
        ++zeros;
        zero_corner = k;
      }
    }
    const Eigen::Matrix3Xd& v = tree->tree().vertices();
    const Eigen::Matrix3Xi& f = tree->tree().faces();
    if (zeros == 0) {
      const Eigen::Vector3d n = tree->face_normals().col(cp.face);
      contact.dq_dp = Eigen::Matrix3d::Identity() - n * n.transpose();
    } else if (zeros == 1) {
      const Eigen::Vector3d t =
          (v.col(f((zero_corner + 2) % 3, cp.face)) - v.col(f((zero_corner + 1) % 3, cp.face))).normalized();
      contact.dq_dp = t * t.transpose();
    } else {
      contact.dq_dp.setZero();
    }
  }
  return found;
}

void TongueContactField::add_forces(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& /*v*/,
                                    Eigen::Matrix3Xd& f, fem::BlockAccumulator* stiffness,
                                    fem::BlockAccumulator* /*damping*/) const {
  const int n = point_count();
  WallContact c;
  for (int i = 0; i < n; ++i) {
    if (!closest_wall(point(x, i), c) || c.gap >= 0.0) continue;
    const auto k = static_cast<std::size_t>(i);
    const Eigen::Vector3d force = stiffness_[k] * c.to_surface;
    const std::array<int, 8>& nodes = nodes_[k];
    const std::array<double, 8>& w = weights_[k];
    for (std::size_t a = 0; a < 8; ++a) f.col(nodes[a]) += w[a] * force;
    if (stiffness == nullptr) continue;
    const Eigen::Matrix3d kp = stiffness_[k] * (Eigen::Matrix3d::Identity() - c.dq_dp);
    for (std::size_t a = 0; a < 8; ++a) {
      for (std::size_t b = 0; b < 8; ++b) stiffness->add_block(nodes[a], nodes[b], (w[a] * w[b]) * kp);
    }
  }
}

ContactState TongueContactField::state(const Eigen::Matrix3Xd& x) const {
  ContactState s;
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  WallContact c;
  for (int i = 0; i < point_count(); ++i) {
    if (!closest_wall(point(x, i), c) || c.gap >= 0.0) continue;
    ++s.active_points;
    total += stiffness_[static_cast<std::size_t>(i)] * c.to_surface;
    const double depth = c.to_surface.norm();
    if (depth > s.max_penetration) {
      s.max_penetration = depth;
      s.deepest_point = i;
    }
  }
  s.total_force = total.norm();
  return s;
}

}  // namespace glossa::vocal_tract

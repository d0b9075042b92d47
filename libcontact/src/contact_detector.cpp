#include <algorithm>
#include <chrono>
#include <cmath>
#include <glossa/contact/contact_detector.hpp>
#include <glossa/contact/triangle_intersection.hpp>
#include <limits>
#include <stdexcept>
#include <utility>

namespace glossa::contact {

const char* to_string(FeatureKind kind) {
  switch (kind) {
    case FeatureKind::kVertex:
      return "vertex";
    case FeatureKind::kEdge:
      return "edge";
    case FeatureKind::kFace:
      return "face";
  }
  return "unknown";
}

const char* to_string(CoherenceMethod method) {
  switch (method) {
    case CoherenceMethod::kFront:
      return "front";
    case CoherenceMethod::kCandidates:
      return "candidates";
  }
  return "unknown";
}

void ContactResult::clear() {
  pairs.clear();
  contour.clear();
  vertices.clear();
  features.clear();
  cut_edges = 0;
  rejected_vertices = 0;
  max_depth = 0.0;
  time_seconds = 0.0;
}

bool ContactDetectorOptions::is_valid(std::string* why) const {
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) {
    if (why != nullptr) *why = "ContactDetectorOptions::tolerance must be finite and >= 0 [m]";
    return false;
  }
  std::string coherence_why;
  if (!coherence.is_valid(&coherence_why)) {
    if (why != nullptr) *why = "ContactDetectorOptions::coherence: " + coherence_why;
    return false;
  }
  if (!front.is_valid(&coherence_why)) {
    if (why != nullptr) *why = "ContactDetectorOptions::front: " + coherence_why;
    return false;
  }
  if (coherence_method != CoherenceMethod::kFront && coherence_method != CoherenceMethod::kCandidates) {
    if (why != nullptr) *why = "ContactDetectorOptions::coherence_method is not a CoherenceMethod";
    return false;
  }
  return true;
}

struct ContactDetector::Body {
  std::string name;
  ClosestPointTree tree;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Matrix3Xd local_normals;  // unit face normals in the body frame
  CoherentCollider collider;
  FrontCollider front;
  std::vector<char> ignored_vertex;  // per deforming vertex
  std::vector<int> ignored_faces;    // deforming faces around the ignored vertices
  std::vector<int> closest_hint;     // per deforming vertex: rigid face of its last closest point, or −1
  Body(std::string n, const Eigen::Matrix3Xd& V, const Eigen::Matrix3Xi& F, const CoherentColliderOptions& o,
       const FrontColliderOptions& front_options, int deforming_vertices)
      : name(std::move(n)),
        tree(V, F),
        collider(o),
        front(front_options),
        ignored_vertex(deforming_vertices, 0),
        closest_hint(deforming_vertices, -1) {
    local_normals.resize(3, F.cols());
    for (Eigen::Index f = 0; f < F.cols(); ++f) {
      const Eigen::Vector3d a = V.col(F(0, f)), b = V.col(F(1, f)), c = V.col(F(2, f));
      const Eigen::Vector3d nrm = (b - a).cross(c - a);
      const double len = nrm.norm();
      local_normals.col(f) = len > 0.0 ? Eigen::Vector3d(nrm / len) : Eigen::Vector3d::Zero();
    }
  }
  Eigen::Vector3d world_vertex(int face, int k) const {
    return pose * tree.tree().vertices().col(tree.tree().faces()(k, face));
  }
};

struct ContactDetector::EdgeCrossing {
  double s_first = 0.0;  // parameter (from the edge's first vertex) of the crossing nearest to it
  double s_last = 0.0;   // parameter of the crossing nearest to the second vertex
  bool first_behind = false;
  bool last_behind = false;
};

ContactDetector::ContactDetector(const Eigen::Matrix3Xd& V, const Eigen::Matrix3Xi& F, const Options& options)
    : options_(options), tree_(V, F), topology_(F, static_cast<int>(V.cols())) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument("ContactDetector: " + why);
  crossings_.resize(topology_.num_edges());
  edge_stamp_.assign(topology_.num_edges(), -1);
  vertex_stamp_.assign(V.cols(), -1);
  vertex_inside_stamp_.assign(V.cols(), -1);
  face_stamp_.assign(F.cols(), -1);
  face_feature_.assign(F.cols(), -1);
  queue_.reserve(V.cols());
}

ContactDetector::~ContactDetector() = default;
ContactDetector::ContactDetector(ContactDetector&&) noexcept = default;
ContactDetector& ContactDetector::operator=(ContactDetector&&) noexcept = default;

int ContactDetector::add_rigid_body(const Eigen::Matrix3Xd& V, const Eigen::Matrix3Xi& F,
                                    const std::string& name) {
  validate_triangle_mesh(V, F, "ContactDetector::add_rigid_body(" + name + ")");
  bodies_.push_back(std::make_unique<Body>(name, V, F, options_.coherence, options_.front,
                                           static_cast<int>(tree_.vertices().cols())));
  return static_cast<int>(bodies_.size()) - 1;
}

namespace {
// Smallest |cos| between a rigid vertex normal and a deforming face normal for a ray contact: beyond
// about 78° the depth along the ray grows without bound and the clipped contact is the better answer.
constexpr double kMinRayCosine = 0.2;
// Barycentric coordinates down to −kBarycentricSlack count as inside the face (rounding).
constexpr double kBarycentricSlack = 1e-12;

void check_body(int body, int n, const char* where) {
  if (body < 0 || body >= n)
    throw std::out_of_range(std::string(where) + ": no rigid body " + std::to_string(body) + " (there are " +
                            std::to_string(n) + ")");
}
}  // namespace

void ContactDetector::set_pose(int body, const Eigen::Isometry3d& pose) {
  check_body(body, num_bodies(), "ContactDetector::set_pose");
  bodies_[body]->pose = pose;
}

const std::string& ContactDetector::body_name(int body) const {
  check_body(body, num_bodies(), "ContactDetector::body_name");
  return bodies_[body]->name;
}

const ClosestPointTree& ContactDetector::body_tree(int body) const {
  check_body(body, num_bodies(), "ContactDetector::body_tree");
  return bodies_[body]->tree;
}

const Eigen::Isometry3d& ContactDetector::body_pose(int body) const {
  check_body(body, num_bodies(), "ContactDetector::body_pose");
  return bodies_[body]->pose;
}

const CoherenceStatistics& ContactDetector::coherence_statistics(int body) const {
  check_body(body, num_bodies(), "ContactDetector::coherence_statistics");
  const Body& b = *bodies_[body];
  return options_.coherence_method == CoherenceMethod::kFront ? b.front.statistics()
                                                              : b.collider.statistics();
}

void ContactDetector::set_ignored_vertices(int body_id, const std::vector<int>& vertices) {
  check_body(body_id, num_bodies(), "ContactDetector::set_ignored_vertices");
  Body& body = *bodies_[body_id];
  const int n = static_cast<int>(tree_.vertices().cols());
  for (const int v : vertices)
    if (v < 0 || v >= n)
      throw std::out_of_range("ContactDetector::set_ignored_vertices(" + body.name + "): vertex " +
                              std::to_string(v) + " is not a vertex of the deforming surface (" +
                              std::to_string(n) + " vertices)");
  std::fill(body.ignored_vertex.begin(), body.ignored_vertex.end(), 0);
  for (const int v : vertices) body.ignored_vertex[v] = 1;
  body.ignored_faces.clear();
  const Eigen::Matrix3Xi& F = tree_.faces();
  for (Eigen::Index f = 0; f < F.cols(); ++f)
    if (body.ignored_vertex[F(0, f)] || body.ignored_vertex[F(1, f)] || body.ignored_vertex[F(2, f)])
      body.ignored_faces.push_back(static_cast<int>(f));
  body.collider.set_ignored_faces(body.ignored_faces);
  body.front.set_ignored_faces(body.ignored_faces);
}

int ContactDetector::num_ignored_faces(int body) const {
  check_body(body, num_bodies(), "ContactDetector::num_ignored_faces");
  return static_cast<int>(bodies_[body]->ignored_faces.size());
}

void ContactDetector::update(const Eigen::Matrix3Xd& X) {
  if (X.cols() != tree_.vertices().cols())
    throw std::invalid_argument("ContactDetector::update: X has " + std::to_string(X.cols()) +
                                " columns, the deforming surface has " +
                                std::to_string(tree_.vertices().cols()) + " vertices");
  tree_.set_vertices(X);
}

void ContactDetector::detect(ContactResult& result) {
  const auto start = std::chrono::steady_clock::now();
  result.clear();
  for (int b = 0; b < num_bodies(); ++b) detect_body(b, result);
  for (const auto& c : result.vertices) result.max_depth = std::max(result.max_depth, c.depth);
  for (const auto& c : result.features) result.max_depth = std::max(result.max_depth, -c.gap);
  result.time_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

bool ContactDetector::classify_vertex(Body& body, int vertex, VertexContact* contact) {
  const Eigen::Vector3d p = body.pose.inverse() * tree_.vertices().col(vertex);
  // Last step's face bounds the search (the answer is the same as without it, see closest_point()).
  const ClosestPoint best =
      body.tree.closest_point(p, -1.0, options_.temporal_coherence ? body.closest_hint[vertex] : -1);
  if (best.face < 0) return false;
  body.closest_hint[vertex] = best.face;
  const Eigen::Vector3d n_local = body.tree.pseudo_normal(best);
  const double side = (p - best.point).dot(n_local);
  if (options_.check_flood_fill && !(side < -options_.tolerance)) return false;
  const double depth = std::sqrt(best.squared_distance);
  contact->vertex = vertex;
  contact->rigid_face = best.face;
  contact->point = body.pose * best.point;
  contact->depth = depth;
  // Inside, the direction to the closest point is the outward normal of the surface at that point
  // (exactly the face normal in a face's interior), consistent with gap = −depth.
  const Eigen::Vector3d dir = depth > 0.0 ? Eigen::Vector3d((best.point - p) / depth) : n_local;
  contact->normal = body.pose.linear() * (dir.dot(n_local) > 0.0 ? dir : n_local);
  return true;
}

void ContactDetector::feature_contact(int body_id, int face, int rigid_face, ContactResult& result) {
  const Body& body = *bodies_[body_id];
  const Eigen::Matrix3Xd& X = tree_.vertices();
  const Eigen::Matrix3Xi& F = tree_.faces();
  const Eigen::Vector3d r[3] = {body.world_vertex(rigid_face, 0), body.world_vertex(rigid_face, 1),
                                body.world_vertex(rigid_face, 2)};
  const Eigen::Vector3d n = body.pose.linear() * body.local_normals.col(rigid_face);
  if (n.squaredNorm() == 0.0) return;  // zero-area rigid face: its neighbours carry the contact

  // Clip the deforming face to the region behind the rigid face's plane and over the face (the prism
  // swept along its normal); the deepest corner of the convex polygon is the deepest point.
  struct Corner {
    Eigen::Vector3d x;
    Eigen::Vector3d w;
  };
  std::array<Corner, 8> poly, next;
  int count = 3;
  for (int k = 0; k < 3; ++k) poly[k] = {X.col(F(k, face)), Eigen::Vector3d::Unit(k)};
  Eigen::Vector3d plane_normal[4];
  Eigen::Vector3d plane_point[4];
  plane_normal[0] = -n;
  plane_point[0] = r[0];
  for (int k = 0; k < 3; ++k) {
    plane_normal[k + 1] = n.cross(r[(k + 1) % 3] - r[k]);
    plane_point[k + 1] = r[k];
  }
  for (int p = 0; p < 4 && count > 0; ++p) {
    int out = 0;
    for (int i = 0; i < count; ++i) {
      const Corner& a = poly[i];
      const Corner& b = poly[(i + 1) % count];
      const double da = plane_normal[p].dot(a.x - plane_point[p]);
      const double db = plane_normal[p].dot(b.x - plane_point[p]);
      if (da >= 0.0) next[out++] = a;
      if ((da >= 0.0) != (db >= 0.0)) {
        const double t = da / (da - db);
        next[out++] = {a.x + t * (b.x - a.x), a.w + t * (b.w - a.w)};
      }
    }
    poly = next;
    count = out;
  }
  if (count == 0) return;
  int deepest = 0;
  double gap = std::numeric_limits<double>::infinity();
  for (int i = 0; i < count; ++i) {
    const double g = n.dot(poly[i].x - r[0]);
    if (g < gap) {
      gap = g;
      deepest = i;
    }
  }
  if (!(gap < -options_.tolerance)) return;

  store_feature(body_id, face, rigid_face, -1, poly[deepest].w, n, result);
}

void ContactDetector::rigid_vertex_contact(int body_id, int face, int rigid_face, ContactResult& result) {
  const Body& body = *bodies_[body_id];
  const Eigen::Matrix3Xd& X = tree_.vertices();
  const Eigen::Matrix3Xi& F = tree_.faces();
  const Eigen::Vector3d x0 = X.col(F(0, face)), x1 = X.col(F(1, face)), x2 = X.col(F(2, face));
  const Eigen::Vector3d area_normal = (x1 - x0).cross(x2 - x0);
  const double area2 = area_normal.squaredNorm();
  if (area2 == 0.0) return;
  const Eigen::Vector3d nt = area_normal / std::sqrt(area2);
  const Eigen::Matrix3Xi& Fr = body.tree.tree().faces();
  for (int k = 0; k < 3; ++k) {
    const int rv = Fr(k, rigid_face);
    const Eigen::Vector3d r = body.pose * body.tree.tree().vertices().col(rv);
    const Eigen::Vector3d nv = body.pose.linear() * body.tree.vertex_normals().col(rv);
    const double s = nt.dot(r - x0);
    const double c = nt.dot(nv);
    // The rigid vertex must be on the inner side of the face, and its normal must face the face
    // squarely enough for the ray to give a sensible depth.
    if (!(s < -options_.tolerance) || !(c < -kMinRayCosine)) continue;
    const double lambda = s / c;
    const Eigen::Vector3d p = r - lambda * nv;
    const Eigen::Vector3d w(area_normal.dot((x1 - p).cross(x2 - p)) / area2,
                            area_normal.dot((x2 - p).cross(x0 - p)) / area2,
                            area_normal.dot((x0 - p).cross(x1 - p)) / area2);
    if (w.minCoeff() < -kBarycentricSlack) continue;
    store_feature(body_id, face, rigid_face, rv, w, nv, result);
  }
}

void ContactDetector::store_feature(int body_id, int face, int rigid_face, int rigid_vertex,
                                    const Eigen::Vector3d& raw_weights, const Eigen::Vector3d& normal,
                                    ContactResult& result) {
  const Eigen::Matrix3Xd& X = tree_.vertices();
  const Eigen::Matrix3Xi& F = tree_.faces();
  FeatureContact contact;
  contact.face = face;
  contact.body = body_id;
  contact.rigid_face = rigid_face;
  contact.rigid_vertex = rigid_vertex;
  contact.vertices = {F(0, face), F(1, face), F(2, face)};
  // Rounding leaves ±1e-17 where a point lies on an edge: such weights are zero, so that an edge contact
  // names only its edge.
  contact.weights = raw_weights;
  for (int k = 0; k < 3; ++k)
    if (contact.weights[k] <= kBarycentricSlack) contact.weights[k] = 0.0;
  contact.weights /= contact.weights.sum();
  contact.point = contact.weights[0] * X.col(F(0, face)) + contact.weights[1] * X.col(F(1, face)) +
                  contact.weights[2] * X.col(F(2, face));
  contact.normal = normal;
  const Body& body = *bodies_[body_id];
  const Eigen::Vector3d anchor =
      rigid_vertex >= 0 ? Eigen::Vector3d(body.pose * body.tree.tree().vertices().col(rigid_vertex))
                        : body.world_vertex(rigid_face, 0);
  contact.gap = normal.dot(contact.point - anchor);
  if (!(contact.gap < -options_.tolerance)) return;
  const int nonzero = static_cast<int>((contact.weights.array() > 0.0).count());
  contact.kind =
      nonzero <= 1 ? FeatureKind::kVertex : (nonzero == 2 ? FeatureKind::kEdge : FeatureKind::kFace);
  if (face_stamp_[face] == stamp_) {
    FeatureContact& existing = result.features[face_feature_[face]];
    // The deepest contact; among equally deep ones the lowest rigid face and vertex, so that the answer
    // does not depend on the order of the pairs.
    if (contact.gap < existing.gap ||
        (contact.gap == existing.gap && std::make_pair(contact.rigid_face, contact.rigid_vertex) <
                                            std::make_pair(existing.rigid_face, existing.rigid_vertex)))
      existing = contact;
  } else {
    face_stamp_[face] = stamp_;
    face_feature_[face] = static_cast<int>(result.features.size());
    result.features.push_back(contact);
  }
}

void ContactDetector::detect_body(int body_id, ContactResult& result) {
  Body& body = *bodies_[body_id];
  if (options_.temporal_coherence) {
    if (options_.coherence_method == CoherenceMethod::kFront)
      body.front.collide(tree_, body.tree.tree(), body.pose, pairs_);
    else
      body.collider.collide(tree_, body.tree.tree(), body.pose, pairs_);
  } else {
    tree_.refit();
    collide(tree_, body.tree.tree(), body.pose, CollisionRequest{}, pairs_);
    if (!body.ignored_faces.empty()) {
      const Eigen::Matrix3Xi& Fd = tree_.faces();
      auto ignored = [&](const TrianglePair& p) {
        return body.ignored_vertex[Fd(0, p.face_a)] || body.ignored_vertex[Fd(1, p.face_a)] ||
               body.ignored_vertex[Fd(2, p.face_a)];
      };
      pairs_.pairs.erase(std::remove_if(pairs_.pairs.begin(), pairs_.pairs.end(), ignored),
                         pairs_.pairs.end());
    }
  }
  ++stamp_;
  const Eigen::Matrix3Xd& X = tree_.vertices();
  const double tol = options_.tolerance;
  queue_.clear();

  // 1-2. Intersecting pairs and cut edges.
  for (const TrianglePair& pair : pairs_.pairs) {
    result.pairs.push_back({body_id, pair.face_a, pair.face_b});
    const Eigen::Vector3d r0 = body.world_vertex(pair.face_b, 0), r1 = body.world_vertex(pair.face_b, 1),
                          r2 = body.world_vertex(pair.face_b, 2);
    const Eigen::Vector3d n = body.pose.linear() * body.local_normals.col(pair.face_b);
    for (int k = 0; k < 3; ++k) {
      const int e = topology_.face_edge(pair.face_a, k);
      const int u = topology_.edge(e)[0], v = topology_.edge(e)[1];
      const double du = n.dot(X.col(u) - r0), dv = n.dot(X.col(v) - r0);
      if ((du > tol && dv > tol) || (du < -tol && dv < -tol)) continue;
      if (!segment_intersects_triangle(X.col(u), X.col(v), r0, r1, r2)) continue;
      const double s = du != dv ? std::clamp(du / (du - dv), 0.0, 1.0) : 0.5;
      EdgeCrossing& c = crossings_[e];
      if (edge_stamp_[e] != stamp_) {
        edge_stamp_[e] = stamp_;
        ++result.cut_edges;
        c.s_first = std::numeric_limits<double>::infinity();
        c.s_last = -std::numeric_limits<double>::infinity();
        queue_.push_back(e);  // the cut-edge list, turned into seeds below
      }
      // Ties (two rigid faces crossed at the same point) go to "behind", so that the answer does not
      // depend on the order of the pairs (the coherent queries report them in another order).
      if (s < c.s_first || (s == c.s_first && du < -tol)) {
        c.s_first = s;
        c.first_behind = du < -tol;
      }
      if (s > c.s_last || (s == c.s_last && dv < -tol)) {
        c.s_last = s;
        c.last_behind = dv < -tol;
      }
    }
  }
  if (pairs_.pairs.empty()) return;

  // 3. Seeds are the ends of cut edges behind the face they cross; colour from them over uncut edges.
  const std::size_t num_cut = queue_.size();
  for (std::size_t i = 0; i < num_cut; ++i) {
    const int e = queue_[i];
    const EdgeCrossing& c = crossings_[e];
    const Eigen::Vector3d a = X.col(topology_.edge(e)[0]), b = X.col(topology_.edge(e)[1]);
    result.contour.push_back({body_id, e, c.s_first, a + c.s_first * (b - a)});
    const int ends[2] = {c.first_behind ? topology_.edge(e)[0] : -1,
                         c.last_behind ? topology_.edge(e)[1] : -1};
    for (const int x : ends) {
      if (x >= 0 && vertex_stamp_[x] != stamp_ && !body.ignored_vertex[x]) {
        vertex_stamp_[x] = stamp_;
        queue_.push_back(x);
      }
    }
  }
  const auto& offsets = topology_.neighbour_offsets();
  const auto& neighbours = topology_.neighbours();
  const auto& neighbour_edges = topology_.neighbour_edges();
  for (std::size_t head = num_cut; head < queue_.size(); ++head) {
    const int x = queue_[head];
    VertexContact contact;
    if (!classify_vertex(body, x, &contact)) {
      ++result.rejected_vertices;
      continue;
    }
    contact.body = body_id;
    vertex_inside_stamp_[x] = stamp_;
    result.vertices.push_back(contact);
    for (int k = offsets[x]; k < offsets[x + 1]; ++k) {
      const int y = neighbours[k];
      if (edge_stamp_[neighbour_edges[k]] == stamp_ || vertex_stamp_[y] == stamp_ || body.ignored_vertex[y])
        continue;
      vertex_stamp_[y] = stamp_;
      queue_.push_back(y);
    }
  }

  // 4. Faces that meet the rigid surface with none of their vertices inside: rigid vertices poking
  // through them first; the clipped deepest point only for faces that no rigid vertex pokes through.
  if (!options_.detect_features) return;
  const Eigen::Matrix3Xi& F = tree_.faces();
  auto has_inside_vertex = [&](int f) {
    return vertex_inside_stamp_[F(0, f)] == stamp_ || vertex_inside_stamp_[F(1, f)] == stamp_ ||
           vertex_inside_stamp_[F(2, f)] == stamp_;
  };
  for (const TrianglePair& pair : pairs_.pairs) {
    if (!has_inside_vertex(pair.face_a)) rigid_vertex_contact(body_id, pair.face_a, pair.face_b, result);
  }
  const int first_clipped = static_cast<int>(result.features.size());
  for (const TrianglePair& pair : pairs_.pairs) {
    const int fa = pair.face_a;
    if (has_inside_vertex(fa) || (face_stamp_[fa] == stamp_ && face_feature_[fa] < first_clipped)) continue;
    feature_contact(body_id, fa, pair.face_b, result);
  }
}

void to_constraints(const ContactResult& result, std::vector<ContactConstraint>& rows) {
  rows.clear();
  for (const VertexContact& c : result.vertices) {
    ContactConstraint row;
    row.vertices = {c.vertex, -1, -1};
    row.weights = Eigen::Vector3d(1.0, 0.0, 0.0);
    row.normal = c.normal;
    row.gap = -c.depth;
    rows.push_back(row);
  }
  for (const FeatureContact& c : result.features) {
    ContactConstraint row;
    // Vertices with zero weight are left out (−1), so an edge contact names only its edge's two ends.
    int used = 0;
    row.weights.setZero();
    for (int k = 0; k < 3; ++k) {
      if (c.weights[k] > 0.0) {
        row.vertices[used] = c.vertices[k];
        row.weights[used] = c.weights[k];
        ++used;
      }
    }
    row.normal = c.normal;
    row.gap = c.gap;
    rows.push_back(row);
  }
}

}  // namespace glossa::contact

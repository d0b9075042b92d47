#include "glossa/muscle/fibre_muscle.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "axial_kernel.hpp"

namespace glossa::muscle {

bool FibreMuscle::Options::is_valid(std::string* why) const {
  if (!(damping >= 0.0)) {
    if (why != nullptr) *why = "damping must be >= 0 [N s/m]";
    return false;
  }
  return true;
}

FibreMuscle::FibreMuscle(std::string name, std::vector<Fibre> fibres, const Eigen::Matrix3Xd& rest_positions,
                         std::shared_ptr<const AxialForceLaw> law, const Options& options)
    : name_(std::move(name)), fibres_(std::move(fibres)), law_(std::move(law)), options_(options) {
  const std::string who = "FibreMuscle '" + name_ + "'";
  std::string why;
  if (!options_.is_valid(&why)) throw std::invalid_argument(who + ": " + why);
  if (!law_) throw std::invalid_argument(who + ": null force law");
  const int n = static_cast<int>(rest_positions.cols());
  for (int k = 0; k < static_cast<int>(fibres_.size()); ++k) {
    const Fibre& fibre = fibres_[k];
    const std::string where = who + ", fibre " + std::to_string(k);
    if (fibre.nodes.size() + (fibre.has_fixed_end ? 1 : 0) < 2)
      throw std::invalid_argument(where + ": fewer than two points");
    if (!(fibre.max_force >= 0.0)) throw std::invalid_argument(where + ": negative max_force");
    for (int node : fibre.nodes)
      if (node < 0 || node >= n)
        throw std::invalid_argument(where + ": node index " + std::to_string(node) + " out of range [0, " +
                                    std::to_string(n) + ")");
    for (size_t s = 0; s + 1 < fibre.nodes.size(); ++s) {
      Segment seg;
      seg.a = fibre.nodes[s];
      seg.b = fibre.nodes[s + 1];
      seg.fibre = k;
      seg.max_force = fibre.max_force;
      seg.rest_length = (rest_positions.col(seg.b) - rest_positions.col(seg.a)).norm();
      if (seg.a == seg.b)
        throw std::invalid_argument(where + ": node " + std::to_string(seg.a) + " repeated");
      if (!(seg.rest_length > 0.0))
        throw std::invalid_argument(where + ": zero-length segment between nodes " + std::to_string(seg.a) +
                                    " and " + std::to_string(seg.b));
      segments_.push_back(seg);
    }
    if (fibre.has_fixed_end) {
      Segment seg;
      seg.a = fibre.nodes.back();
      seg.fixed_b = fibre.fixed_end;
      seg.fibre = k;
      seg.max_force = fibre.max_force;
      seg.rest_length = (fibre.fixed_end - rest_positions.col(seg.a)).norm();
      if (!(seg.rest_length > 0.0))
        throw std::invalid_argument(where + ": fixed end coincides with node " + std::to_string(seg.a));
      segments_.push_back(seg);
    }
  }
}

FibreMuscle::FibreMuscle(std::string name, std::vector<Fibre> fibres, const Eigen::Matrix3Xd& rest_positions,
                         std::shared_ptr<const AxialForceLaw> law)
    : FibreMuscle(std::move(name), std::move(fibres), rest_positions, std::move(law), Options()) {}

void FibreMuscle::declare_pattern(std::vector<std::pair<int, int>>& pairs) const {
  for (const Segment& s : segments_) {
    pairs.emplace_back(s.a, s.a);
    if (s.b < 0) continue;
    pairs.emplace_back(s.b, s.b);
    pairs.emplace_back(s.a, s.b);
    pairs.emplace_back(s.b, s.a);
  }
}

void FibreMuscle::set_activation(double activation) { activation_ = std::clamp(activation, 0.0, 1.0); }

void FibreMuscle::evaluate_segment(const Segment& s, const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& v,
                                   bool derivatives, detail::AxialKernel& k) const {
  AxialState state;
  state.activation = activation_;
  state.max_force = s.max_force;
  state.rest_length = s.rest_length;
  const bool node_b = s.b >= 0;
  detail::evaluate_axial(x.col(s.a), node_b ? Eigen::Vector3d(x.col(s.b)) : s.fixed_b, v.col(s.a),
                         node_b ? Eigen::Vector3d(v.col(s.b)) : Eigen::Vector3d::Zero(), *law_, state,
                         options_.damping, derivatives, name_, k);
}

void FibreMuscle::add_forces(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& v, Eigen::Matrix3Xd& f,
                             fem::BlockAccumulator* stiffness, fem::BlockAccumulator* damping) const {
  const bool derivatives = stiffness != nullptr || damping != nullptr;
  detail::AxialKernel k;
  for (const Segment& s : segments_) {
    evaluate_segment(s, x, v, derivatives, k);
    const bool node_b = s.b >= 0;
    f.col(s.a) += k.tension * k.u;
    if (stiffness != nullptr) stiffness->add_block(s.a, s.a, k.k_aa);
    if (damping != nullptr) damping->add_block(s.a, s.a, k.d_aa);
    if (!node_b) continue;
    f.col(s.b) -= k.tension * k.u;
    if (stiffness != nullptr) {
      stiffness->add_block(s.b, s.b, k.k_aa);
      stiffness->add_block(s.a, s.b, -k.k_aa);
      stiffness->add_block(s.b, s.a, -k.k_aa);
    }
    if (damping != nullptr) {
      damping->add_block(s.b, s.b, k.d_aa);
      damping->add_block(s.a, s.b, -k.d_aa);
      damping->add_block(s.b, s.a, -k.d_aa);
    }
  }
}

void FibreMuscle::add_activation_derivative(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& v,
                                            Eigen::Matrix3Xd& df_da) const {
  detail::AxialKernel k;
  for (const Segment& s : segments_) {
    evaluate_segment(s, x, v, false, k);
    df_da.col(s.a) += k.d_activation * k.u;
    if (s.b >= 0) df_da.col(s.b) -= k.d_activation * k.u;
  }
}

double FibreMuscle::total_max_force() const {
  double sum = 0.0;
  for (const Fibre& f : fibres_) sum += f.max_force;
  return sum;
}

double FibreMuscle::fibre_length(int k, const Eigen::Matrix3Xd& x) const {
  const Fibre& fibre = fibres_.at(static_cast<size_t>(k));
  double l = 0.0;
  for (size_t s = 0; s + 1 < fibre.nodes.size(); ++s)
    l += (x.col(fibre.nodes[s + 1]) - x.col(fibre.nodes[s])).norm();
  if (fibre.has_fixed_end) l += (fibre.fixed_end - x.col(fibre.nodes.back())).norm();
  return l;
}

namespace {

bool element_has_node(const fem::Element& e, int node) {
  for (int i = 0; i < e.size(); ++i)
    if (e.nodes[static_cast<size_t>(i)] == node) return true;
  return false;
}

Eigen::Vector3d centroid(const fem::VolumeMesh& mesh, const fem::Element& e) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i = 0; i < e.size(); ++i) c += mesh.nodes.col(e.nodes[static_cast<size_t>(i)]);
  return c / e.size();
}

void check_inputs(const fem::VolumeMesh& mesh, const std::vector<int>& elements,
                  const std::vector<std::vector<int>>& fibres, const char* who) {
  for (int e : elements)
    if (e < 0 || e >= mesh.element_count())
      throw std::invalid_argument(std::string(who) + ": element index " + std::to_string(e) +
                                  " out of range");
  for (size_t k = 0; k < fibres.size(); ++k)
    for (int node : fibres[k])
      if (node < 0 || node >= mesh.node_count())
        throw std::invalid_argument(std::string(who) + ": fibre " + std::to_string(k) + " has node index " +
                                    std::to_string(node) + " out of range");
}

// Index (into `elements`) of the listed element whose centroid is nearest to p.
int nearest_element(const std::vector<Eigen::Vector3d>& centroids, const Eigen::Vector3d& p) {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < centroids.size(); ++i) {
    const double d = (centroids[i] - p).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

}  // namespace

std::vector<double> fibre_volumes(const fem::VolumeMesh& mesh, const std::vector<int>& elements,
                                  const std::vector<std::vector<int>>& fibres) {
  check_inputs(mesh, elements, fibres, "fibre_volumes");
  if (elements.empty()) throw std::invalid_argument("fibre_volumes: no elements");
  std::vector<Eigen::Vector3d> centroids;
  for (int e : elements) centroids.push_back(centroid(mesh, mesh.elements[static_cast<size_t>(e)]));
  // claims[k]: indices into `elements` of the elements around fibre k.
  std::vector<std::vector<int>> claims(fibres.size());
  for (size_t k = 0; k < fibres.size(); ++k) {
    const auto& nodes = fibres[k];
    for (size_t i = 0; i < elements.size(); ++i) {
      const fem::Element& el = mesh.elements[static_cast<size_t>(elements[i])];
      for (size_t s = 0; s + 1 < nodes.size(); ++s)
        if (element_has_node(el, nodes[s]) && element_has_node(el, nodes[s + 1])) {
          claims[k].push_back(static_cast<int>(i));
          break;
        }
    }
    if (claims[k].empty()) {
      for (size_t s = 0; s + 1 < nodes.size(); ++s) {
        const Eigen::Vector3d mid = 0.5 * (mesh.nodes.col(nodes[s]) + mesh.nodes.col(nodes[s + 1]));
        claims[k].push_back(nearest_element(centroids, mid));
      }
      std::sort(claims[k].begin(), claims[k].end());
      claims[k].erase(std::unique(claims[k].begin(), claims[k].end()), claims[k].end());
    }
  }
  std::vector<int> sharing(elements.size(), 0);
  for (const auto& c : claims)
    for (int i : c) ++sharing[static_cast<size_t>(i)];
  std::vector<double> volumes(fibres.size(), 0.0);
  for (size_t k = 0; k < fibres.size(); ++k)
    for (int i : claims[k])
      volumes[k] += std::abs(fem::element_volume(mesh, elements[static_cast<size_t>(i)])) /
                    sharing[static_cast<size_t>(i)];
  return volumes;
}

std::vector<double> distribute_max_force(const fem::VolumeMesh& mesh, const std::vector<int>& elements,
                                         const std::vector<std::vector<int>>& fibres, double total_force) {
  if (fibres.empty()) throw std::invalid_argument("distribute_max_force: no fibres");
  if (!(total_force >= 0.0)) throw std::invalid_argument("distribute_max_force: negative total_force");
  std::vector<double> w = fibre_volumes(mesh, elements, fibres);
  const double sum = std::accumulate(w.begin(), w.end(), 0.0);
  for (double& x : w) x *= total_force / sum;
  return w;
}

Eigen::Matrix3Xd element_fibre_directions(const fem::VolumeMesh& mesh, const std::vector<int>& elements,
                                          const std::vector<std::vector<int>>& fibres) {
  check_inputs(mesh, elements, fibres, "element_fibre_directions");
  struct Seg {
    int a, b;
    Eigen::Vector3d mid, dir;
  };
  std::vector<Seg> segs;
  for (const auto& nodes : fibres)
    for (size_t s = 0; s + 1 < nodes.size(); ++s) {
      const Eigen::Vector3d d = mesh.nodes.col(nodes[s + 1]) - mesh.nodes.col(nodes[s]);
      if (d.norm() == 0.0) continue;
      segs.push_back({nodes[s], nodes[s + 1], 0.5 * (mesh.nodes.col(nodes[s]) + mesh.nodes.col(nodes[s + 1])),
                      d.normalized()});
    }
  if (segs.empty()) throw std::invalid_argument("element_fibre_directions: the fibres have no segment");
  Eigen::Matrix3Xd dirs(3, static_cast<Eigen::Index>(elements.size()));
  for (size_t i = 0; i < elements.size(); ++i) {
    const fem::Element& el = mesh.elements[static_cast<size_t>(elements[i])];
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    bool any = false;
    Eigen::Vector3d ref = Eigen::Vector3d::Zero();
    for (const Seg& s : segs) {
      if (!element_has_node(el, s.a) || !element_has_node(el, s.b)) continue;
      if (!any) ref = s.dir;
      any = true;
      // Fibre directions are axes (a and −a act alike), so align before averaging.
      sum += (s.dir.dot(ref) >= 0.0 ? 1.0 : -1.0) * s.dir;
    }
    if (!any || sum.norm() < 1e-12) {
      const Eigen::Vector3d c = centroid(mesh, el);
      size_t best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (size_t j = 0; j < segs.size(); ++j) {
        const double d = (segs[j].mid - c).squaredNorm();
        if (d < best_d) {
          best_d = d;
          best = j;
        }
      }
      sum = segs[best].dir;
    }
    dirs.col(static_cast<Eigen::Index>(i)) = sum.normalized();
  }
  return dirs;
}

std::string to_string(SegmentOrder order) {
  switch (order) {
    case SegmentOrder::kFanAngle:
      return "fan-angle";
    case SegmentOrder::kPosteriorToAnterior:
      return "posterior-to-anterior";
  }
  return "unknown";
}

std::vector<int> fibre_segments(const Eigen::Matrix3Xd& nodes, const std::vector<Fibre>& fibres, int count,
                                SegmentOrder order) {
  const int n = static_cast<int>(fibres.size());
  if (count < 1 || count > n)
    throw std::invalid_argument("fibre_segments: " + std::to_string(count) + " segments for " +
                                std::to_string(n) + " fibres");
  std::vector<double> key(fibres.size());
  for (size_t k = 0; k < fibres.size(); ++k) {
    const Fibre& f = fibres[k];
    if (f.nodes.empty())
      throw std::invalid_argument("fibre_segments: fibre " + std::to_string(k) + " has no node");
    const Eigen::Vector3d first = nodes.col(f.nodes.front());
    const Eigen::Vector3d last = f.has_fixed_end ? f.fixed_end : Eigen::Vector3d(nodes.col(f.nodes.back()));
    if (order == SegmentOrder::kFanAngle) {
      key[k] = std::atan2(last.z() - first.z(), last.x() - first.x());
    } else {
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (int node : f.nodes) c += nodes.col(node);
      key[k] = -c.x() / static_cast<double>(f.nodes.size());
    }
  }
  std::vector<int> rank(fibres.size());
  std::iota(rank.begin(), rank.end(), 0);
  std::stable_sort(rank.begin(), rank.end(),
                   [&](int a, int b) { return key[static_cast<size_t>(a)] < key[static_cast<size_t>(b)]; });
  std::vector<int> segment(fibres.size());
  for (int r = 0; r < n; ++r) segment[static_cast<size_t>(rank[static_cast<size_t>(r)])] = r * count / n;
  return segment;
}

std::vector<int> element_segments(const fem::VolumeMesh& mesh, const std::vector<int>& elements,
                                  const std::vector<Fibre>& fibres, const std::vector<int>& fibre_segment) {
  if (fibre_segment.size() != fibres.size())
    throw std::invalid_argument("element_segments: one segment index per fibre expected");
  const int count =
      fibre_segment.empty() ? 0 : *std::max_element(fibre_segment.begin(), fibre_segment.end()) + 1;
  std::vector<int> out(elements.size(), 0);
  for (size_t i = 0; i < elements.size(); ++i) {
    const fem::Element& el = mesh.elements.at(static_cast<size_t>(elements[i]));
    std::vector<int> votes(static_cast<size_t>(count), 0);
    bool any = false;
    for (size_t k = 0; k < fibres.size(); ++k) {
      const auto& nodes = fibres[k].nodes;
      for (size_t s = 0; s + 1 < nodes.size(); ++s)
        if (element_has_node(el, nodes[s]) && element_has_node(el, nodes[s + 1])) {
          ++votes[static_cast<size_t>(fibre_segment[k])];
          any = true;
        }
    }
    if (any) {
      out[i] = static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin());
      continue;
    }
    const Eigen::Vector3d c = centroid(mesh, el);
    double best = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < fibres.size(); ++k) {
      const auto& nodes = fibres[k].nodes;
      for (size_t s = 0; s + 1 < nodes.size(); ++s) {
        const double d = (0.5 * (mesh.nodes.col(nodes[s]) + mesh.nodes.col(nodes[s + 1])) - c).squaredNorm();
        if (d < best) {
          best = d;
          out[i] = fibre_segment[k];
        }
      }
    }
  }
  return out;
}

}  // namespace glossa::muscle

#include "glossa/fem/model.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>

#include "glossa/fem/element.hpp"
#include "glossa/fem/materials.hpp"
#include "tangent_kernel.hpp"

namespace glossa::fem {

namespace {
constexpr int kMaxNodes = detail::kLayoutNodes;  // hex8, the largest element, as in the element layout
constexpr int kMaxPairs = kMaxNodes * (kMaxNodes - 1) / 2;  // node pairs a < b of one element
// Element loops run in parallel only for meshes of at least kParallelElements elements: below that a
// parallel region costs more than it saves, and far more when the cores are busy (threads spin-wait).
constexpr int kParallelElements = 128;
constexpr int kMaxPoints = 8;
using Matrix38 = Eigen::Matrix<double, 3, kMaxNodes>;
using Matrix24 = Eigen::Matrix<double, 3 * kMaxNodes, 3 * kMaxNodes>;
using Vector24 = Eigen::Matrix<double, 3 * kMaxNodes, 1>;

std::string describe_inversion(int element, int point, double det_f) {
  std::ostringstream s;
  s << "element " << element << " inverted: det F = " << det_f << " at integration point " << point;
  return s.str();
}

// Rotation of the polar decomposition F = R S (det R = +1). For det F > 0 by Higham's Newton iteration
// X ← ½(γX + γ⁻¹X⁻ᵀ) with determinant scaling γ = |det X|^(−1/3): quadratic convergence, a handful of
// 3×3 inverses, several times cheaper than an SVD. For det F ≤ 0 (a degenerate element average) the SVD
// with the reflection on the smallest singular value keeps R a rotation.
Eigen::Matrix3d polar_rotation(const Eigen::Matrix3d& F) {
  const double det = F.determinant();
  if (det > 0.0 && std::isfinite(det)) {
    Eigen::Matrix3d X = F;
    bool scale = true;
    for (int it = 0; it < 40; ++it) {
      const Eigen::Matrix3d XinvT = X.inverse().transpose();
      const double g = scale ? std::cbrt(1.0 / std::abs(X.determinant())) : 1.0;
      const Eigen::Matrix3d next = 0.5 * (g * X + XinvT / g);
      const double change = (next - X).cwiseAbs().maxCoeff();
      X = next;
      if (!scale) break;                 // one unscaled step after convergence polishes to round-off
      if (change < 1e-9) scale = false;  // next error ~ change² ≈ 1e-18
    }
    return X;
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  const Eigen::Matrix3d V = svd.matrixV();
  if (U.determinant() * V.determinant() < 0.0) U.col(2) *= -1.0;
  return U * V.transpose();
}
}  // namespace

std::string to_string(ElementFormulation formulation) {
  switch (formulation) {
    case ElementFormulation::kPointwise:
      return "pointwise";
    case ElementFormulation::kCorotatedElement:
      return "corotated-element";
  }
  return "unknown";
}

std::string to_string(VolumeIntegration integration) {
  switch (integration) {
    case VolumeIntegration::kFull:
      return "full";
    case VolumeIntegration::kMeanDilatation:
      return "mean-dilatation";
  }
  return "unknown";
}

std::string to_string(MassForm form) {
  switch (form) {
    case MassForm::kLumped:
      return "lumped";
    case MassForm::kConsistent:
      return "consistent";
  }
  return "unknown";
}

InvertedElementError::InvertedElementError(int element, int point, double det_f)
    : std::runtime_error(describe_inversion(element, point, det_f)),
      element_(element),
      point_(point),
      det_f_(det_f) {}

/// Reference data of one element, computed once.
struct FemModel::ElementKinematics {
  int n = 0;                 // nodes
  int nq = 0;                // integration points
  bool split_volume = true;  // mean dilatation applies (not tet4)
  std::array<int, kMaxNodes> nodes{};
  std::array<Matrix38, kMaxPoints> grad;  // dN_a/dX per point, column a (zero-padded)
  std::array<std::array<double, kMaxNodes>, kMaxPoints> shape{};
  std::array<double, kMaxPoints> weight{};  // det(dX/dξ) · parent weight
  Matrix38 grad_mean = Matrix38::Zero();    // (1/V) Σ_q w_q ∇N_a: F̄ = I + Σ u_a grad_meanᵀ
  double volume = 0.0;
  // The skew vectors of the volume Hessian ∂²v/∂x_a∂x_b (pairs a < b in the order (0,1), (0,2), (1,2),
  // (0,3), ...) are linear in the displacements: s_ab = hess0.col(ab) + u · hess1.col(ab) (see
  // add_dilatation_geometric_blocks).
  Eigen::Matrix<double, 3, kMaxPairs> hess0 = Eigen::Matrix<double, 3, kMaxPairs>::Zero();
  Eigen::Matrix<double, kMaxNodes, kMaxPairs> hess1 = Eigen::Matrix<double, kMaxNodes, kMaxPairs>::Zero();
};

struct FemModel::RestStiffness {
  // Small-strain stiffness at the rest configuration [N/m], in the element layout of
  // tangent_kernel.hpp: K₀(3a + i, 3b + c) at k0[layout_index(a, i, b, c)].
  alignas(32) std::array<double, detail::kLayoutSize> k0{};
};

struct FemModel::Workspace {
  std::vector<double> energy;
  // Elements grouped by colour (no shared nodes within a colour), CSR: colour c holds
  // colour_elements[colour_begin[c]] .. [colour_begin[c + 1]).
  std::vector<int> colour_begin, colour_elements;
  std::vector<int> bad_point;
  std::vector<double> bad_det;
  std::vector<std::exception_ptr> errors;
  // offsets[e][(a * n + b) * 3 + k]: position in the value array of entry (3 n_a, 3 n_b + k).
  std::vector<std::array<int, kMaxNodes * kMaxNodes * 3>> offsets;
  Eigen::Matrix3Xd scratch;
  Eigen::VectorXd flat_in, flat_out;
};

namespace {

// Adds 3×3 blocks into a matrix with the model's pattern (every node block full, rows sorted).
class PatternAccumulator final : public BlockAccumulator {
 public:
  explicit PatternAccumulator(Eigen::SparseMatrix<double>& m) : m_(m) {}
  void add_block(int i, int j, const Eigen::Matrix3d& block) override {
    const int n = static_cast<int>(m_.cols()) / 3;
    if (i < 0 || j < 0 || i >= n || j >= n) {
      throw std::logic_error("BlockAccumulator: node pair (" + std::to_string(i) + ", " + std::to_string(j) +
                             ") out of range");
    }
    const int* outer = m_.outerIndexPtr();
    const int* inner = m_.innerIndexPtr();
    const int* begin = inner + outer[3 * j];
    const int* end = inner + outer[3 * j + 1];
    const int* it = std::lower_bound(begin, end, 3 * i);
    if (it == end || *it != 3 * i) {
      throw std::logic_error("BlockAccumulator: node pair (" + std::to_string(i) + ", " + std::to_string(j) +
                             ") was not declared in declare_pattern()");
    }
    const int rel = static_cast<int>(it - begin);
    double* values = m_.valuePtr();
    for (int k = 0; k < 3; ++k) {
      double* col = values + outer[3 * j + k] + rel;
      for (int r = 0; r < 3; ++r) col[r] += block(r, k);
    }
  }

 private:
  Eigen::SparseMatrix<double>& m_;
};

}  // namespace

FemModel::FemModel(VolumeMesh mesh, double density) : mesh_(std::move(mesh)), density_(density) {
  if (!(density_ > 0.0) || !std::isfinite(density_)) {
    throw std::invalid_argument("FemModel: density must be positive, got " + std::to_string(density_));
  }
  const int n = mesh_.node_count();
  const int m = mesh_.element_count();
  kin_.resize(m);
  Eigen::VectorXd N;
  Eigen::Matrix3Xd dN;
  for (int e = 0; e < m; ++e) {
    const Element& el = mesh_.elements[e];
    ElementKinematics& k = kin_[e];
    k.n = el.size();
    k.split_volume = el.type != ElementType::kTet4;
    Eigen::Matrix3Xd X(3, k.n);
    for (int a = 0; a < k.n; ++a) {
      const int node = el.nodes[a];
      if (node < 0 || node >= n) {
        throw std::invalid_argument("FemModel: " + element_label(mesh_, e) + " has node index " +
                                    std::to_string(node) + " outside [0, " + std::to_string(n) + ")");
      }
      k.nodes[a] = node;
      X.col(a) = mesh_.nodes.col(node);
    }
    const auto& rule = quadrature(el.type);
    k.nq = static_cast<int>(rule.size());
    for (int q = 0; q < k.nq; ++q) {
      shape_functions(el.type, rule[q].xi, N, dN);
      const Eigen::Matrix3d J0 = X * dN.transpose();  // dX/dξ
      const double det = J0.determinant();
      if (!(det > 0.0)) {
        throw std::invalid_argument("FemModel: " + element_label(mesh_, e) +
                                    " has a non-positive rest Jacobian (" + std::to_string(det) +
                                    ") at integration point " + std::to_string(q) +
                                    "; fix the node order or the geometry");
      }
      k.grad[q].setZero();
      k.grad[q].leftCols(k.n) = J0.transpose().inverse() * dN;
      for (int a = 0; a < k.n; ++a) k.shape[q][a] = N(a);
      k.weight[q] = det * rule[q].weight;
      k.volume += k.weight[q];
    }
    for (int q = 0; q < k.nq; ++q) k.grad_mean += (k.weight[q] / k.volume) * k.grad[q];
    for (int q = 0; q < k.nq; ++q) {
      int pair = 0;
      for (int b = 1; b < k.n; ++b) {
        for (int a = 0; a < b; ++a, ++pair) {
          const Eigen::Vector3d x = k.weight[q] * k.grad[q].col(b).cross(k.grad[q].col(a));
          k.hess0.col(pair) += x;
          k.hess1.col(pair) += k.grad[q].transpose() * x;
        }
      }
    }
  }
  stiffening_.assign(m, 1.0);
  f_ext_ = Eigen::Matrix3Xd::Zero(3, n);
  node_constraint_.assign(n, NodeConstraint::kFree);
  dof_mask_ = Eigen::VectorXd::Zero(3 * n);
  x_ = mesh_.nodes;
  v_ = Eigen::Matrix3Xd::Zero(3, n);
  work_ = std::make_unique<Workspace>();
}

FemModel::~FemModel() = default;

double FemModel::element_volume(int e) const { return kin_.at(e).volume; }

double FemModel::total_volume() const {
  double v = 0.0;
  for (const auto& k : kin_) v += k.volume;
  return v;
}

double FemModel::total_mass() const { return density_ * total_volume(); }

void FemModel::reset_state() {
  x_ = mesh_.nodes;
  v_.setZero();
  time_ = 0.0;
}

// ---- materials ------------------------------------------------------------------------------------

int FemModel::add_material_layer(std::shared_ptr<const Material> material, std::vector<int> elements,
                                 std::vector<MaterialPoint> points, std::string name) {
  if (!material) throw std::invalid_argument("FemModel::add_material_layer: null material");
  const int m = mesh_.element_count();
  if (elements.empty()) {
    elements.resize(m);
    for (int e = 0; e < m; ++e) elements[e] = e;
  }
  for (std::size_t i = 0; i < elements.size(); ++i) {
    if (elements[i] < 0 || elements[i] >= m) {
      throw std::invalid_argument("FemModel::add_material_layer: entry " + std::to_string(i) +
                                  " is element index " + std::to_string(elements[i]) + " outside [0, " +
                                  std::to_string(m) + ")");
    }
  }
  if (points.empty()) points.resize(elements.size());
  if (points.size() != elements.size()) {
    throw std::invalid_argument("FemModel::add_material_layer: " + std::to_string(points.size()) +
                                " material points for " + std::to_string(elements.size()) + " elements");
  }
  if (name.empty()) name = material->name() + "#" + std::to_string(layers_.size());
  Layer layer;
  layer.material = std::move(material);
  layer.elements = std::move(elements);
  layer.points = std::move(points);
  layer.name = std::move(name);
  layers_.push_back(std::move(layer));
  layer_index_dirty_ = true;
  return static_cast<int>(layers_.size()) - 1;
}

const std::string& FemModel::layer_name(int layer) const { return layers_.at(layer).name; }
const Material& FemModel::layer_material(int layer) const { return *layers_.at(layer).material; }
const std::vector<int>& FemModel::layer_elements(int layer) const { return layers_.at(layer).elements; }
MaterialPoint& FemModel::layer_point(int layer, int k) { return layers_.at(layer).points.at(k); }

void FemModel::set_layer_activation(int layer, double activation) {
  for (auto& p : layers_.at(layer).points) p.activation = activation;
}

void FemModel::set_element_stiffening(int element, double scale) {
  if (!(scale > 0.0)) {
    throw std::invalid_argument("FemModel::set_element_stiffening: element " + std::to_string(element) +
                                " scale must be positive, got " + std::to_string(scale));
  }
  stiffening_.at(element) = scale;
}

double FemModel::element_stiffening(int element) const { return stiffening_.at(element); }

void FemModel::set_layer_formulation(int layer, ElementFormulation formulation) {
  if (layer < 0 || layer >= layer_count()) {
    throw std::out_of_range("FemModel::set_layer_formulation: layer " + std::to_string(layer) +
                            " out of range");
  }
  Layer& L = layers_[layer];
  if (formulation == ElementFormulation::kPointwise) {
    L.formulation = formulation;
    L.rest_stiffness.clear();
    return;
  }
  const auto* corotated = dynamic_cast<const CorotatedLinearMaterial*>(L.material.get());
  if (corotated == nullptr) {
    throw std::invalid_argument("FemModel::set_layer_formulation: layer " + std::to_string(layer) + " (" +
                                L.name + ") has material '" + L.material->name() +
                                "'; corotated-element needs a CorotatedLinearMaterial");
  }
  const double mu = corotated->lame().mu;
  const double lambda = corotated->lame().lambda;
  L.rest_stiffness.resize(L.elements.size());
  for (std::size_t i = 0; i < L.elements.size(); ++i) {
    const ElementKinematics& k = kin_[L.elements[i]];
    Matrix24 K0 = Matrix24::Zero();
    // K_ab = Σ_q w_q (μ (∇N_a·∇N_b) I + μ ∇N_b ∇N_aᵀ + λ ∇N_a ∇N_bᵀ): the linear-elastic tangent.
    for (int q = 0; q < k.nq; ++q) {
      const Matrix38& g = k.grad[q];
      const double w = k.weight[q];
      for (int b = 0; b < k.n; ++b) {
        for (int a = 0; a < k.n; ++a) {
          Eigen::Matrix3d block =
              mu * g.col(b) * g.col(a).transpose() + lambda * g.col(a) * g.col(b).transpose();
          block.diagonal().array() += mu * g.col(a).dot(g.col(b));
          K0.block<3, 3>(3 * a, 3 * b) += w * block;
        }
      }
    }
    auto& out = L.rest_stiffness[i].k0;
    for (int a = 0; a < kMaxNodes; ++a) {
      for (int b = 0; b < kMaxNodes; ++b) {
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) out[detail::layout_index(a, r, b, c)] = K0(3 * a + r, 3 * b + c);
        }
      }
    }
  }
  L.formulation = formulation;
}

ElementFormulation FemModel::layer_formulation(int layer) const { return layers_.at(layer).formulation; }

Eigen::Matrix3d FemModel::element_rotation(int element, const Eigen::Matrix3Xd& x) const {
  const ElementKinematics& k = kin_.at(element);
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  for (int a = 0; a < k.n; ++a) {
    F += (x.col(k.nodes[a]) - mesh_.nodes.col(k.nodes[a])) * k.grad_mean.col(a).transpose();
  }
  return polar_rotation(F);
}

void FemModel::rebuild_layer_index() {
  const int m = mesh_.element_count();
  elem_layer_begin_.assign(m + 1, 0);
  for (const auto& layer : layers_) {
    for (int e : layer.elements) ++elem_layer_begin_[e + 1];
  }
  for (int e = 0; e < m; ++e) elem_layer_begin_[e + 1] += elem_layer_begin_[e];
  elem_layer_entries_.assign(2 * elem_layer_begin_[m], 0);
  std::vector<int> fill(elem_layer_begin_.begin(), elem_layer_begin_.end() - 1);
  for (int l = 0; l < layer_count(); ++l) {
    const auto& elems = layers_[l].elements;
    for (int k = 0; k < static_cast<int>(elems.size()); ++k) {
      const int slot = fill[elems[k]]++;
      elem_layer_entries_[2 * slot] = l;
      elem_layer_entries_[2 * slot + 1] = k;
    }
  }
  layer_index_dirty_ = false;
}

// ---- mass, damping, loads -------------------------------------------------------------------------

void FemModel::set_mass_form(MassForm form) {
  if (form != mass_form_) mass_dirty_ = true;
  mass_form_ = form;
}

void FemModel::set_rayleigh_damping(double alpha, double beta) {
  if (!(alpha >= 0.0) || !(beta >= 0.0)) {
    throw std::invalid_argument("FemModel::set_rayleigh_damping: alpha and beta must be >= 0, got alpha = " +
                                std::to_string(alpha) + ", beta = " + std::to_string(beta));
  }
  alpha_ = alpha;
  beta_ = beta;
}

void FemModel::add_force_field(std::shared_ptr<const ForceField> field) {
  if (!field) throw std::invalid_argument("FemModel::add_force_field: null field");
  fields_.push_back(std::move(field));
  pattern_dirty_ = true;
}

const Eigen::SparseMatrix<double>& FemModel::mass_matrix() {
  pattern();
  if (mass_dirty_) rebuild_mass();
  return mass_;
}

void FemModel::rebuild_mass() {
  mass_ = pattern_;
  double* values = mass_.valuePtr();
  auto& offsets = work_->offsets;
  for (int e = 0; e < mesh_.element_count(); ++e) {
    const ElementKinematics& k = kin_[e];
    Eigen::Matrix<double, kMaxNodes, kMaxNodes> Me = Eigen::Matrix<double, kMaxNodes, kMaxNodes>::Zero();
    for (int q = 0; q < k.nq; ++q) {
      for (int a = 0; a < k.n; ++a) {
        for (int b = 0; b < k.n; ++b) Me(a, b) += density_ * k.weight[q] * k.shape[q][a] * k.shape[q][b];
      }
    }
    for (int a = 0; a < k.n; ++a) {
      for (int b = 0; b < k.n; ++b) {
        const double mab = Me(a, b);
        if (mass_form_ == MassForm::kLumped) {
          // Row-sum lumping: all of row a goes to the diagonal block (a, a).
          for (int c = 0; c < 3; ++c) values[offsets[e][(a * k.n + a) * 3 + c] + c] += mab;
        } else {
          for (int c = 0; c < 3; ++c) values[offsets[e][(a * k.n + b) * 3 + c] + c] += mab;
        }
      }
    }
  }
  mass_dirty_ = false;
  gravity_load_valid_ = false;
}

void FemModel::applied_loads(double load_scale, Eigen::Matrix3Xd& f) {
  const int n = node_count();
  const auto& M = mass_matrix();
  // M (1 ⊗ g): each DOF's row of M summed against the gravity component of its column. Kept until the
  // mass or g changes: integrators ask for it every step.
  if (!gravity_load_valid_ || gravity_load_g_ != gravity_ || gravity_load_.cols() != n) {
    gravity_load_.setZero(3, n);
    for (int col = 0; col < M.outerSize(); ++col) {
      const double g = gravity_(col % 3);
      if (g == 0.0) continue;
      for (Eigen::SparseMatrix<double>::InnerIterator it(M, col); it; ++it) {
        gravity_load_(it.row() % 3, it.row() / 3) += it.value() * g;
      }
    }
    gravity_load_g_ = gravity_;
    gravity_load_valid_ = true;
  }
  f = load_scale * (gravity_load_ + f_ext_);
}

double FemModel::kinetic_energy(const Eigen::Matrix3Xd& v) {
  const auto& M = mass_matrix();
  const Eigen::Map<const Eigen::VectorXd> vv(v.data(), v.size());
  return 0.5 * vv.dot(M * vv);
}

// ---- constraints ----------------------------------------------------------------------------------

void FemModel::check_node(int node, const char* what) const {
  if (node < 0 || node >= node_count()) {
    throw std::invalid_argument(std::string("FemModel::") + what + ": node index " + std::to_string(node) +
                                " outside [0, " + std::to_string(node_count()) + ")");
  }
}

void FemModel::constrain(int node, NodeConstraint kind) {
  if (node_constraint_[node] != NodeConstraint::kFree && node_constraint_[node] != kind) {
    throw std::invalid_argument("FemModel: " + node_label(mesh_, node) +
                                " already has another kinematic constraint");
  }
  node_constraint_[node] = kind;
  dof_mask_.segment<3>(3 * node).setOnes();
}

void FemModel::fix_nodes(const std::vector<int>& nodes) {
  for (int i : nodes) check_node(i, "fix_nodes");
  for (int i : nodes) constrain(i, NodeConstraint::kFixed);
}

void FemModel::prescribe_node(int node, std::function<Eigen::Vector3d(double)> trajectory) {
  check_node(node, "prescribe_node");
  if (!trajectory) throw std::invalid_argument("FemModel::prescribe_node: empty trajectory");
  constrain(node, NodeConstraint::kPrescribed);
  for (auto& p : prescribed_) {
    if (p.first == node) {
      p.second = std::move(trajectory);
      return;
    }
  }
  prescribed_.emplace_back(node, std::move(trajectory));
}

int FemModel::add_rigid_frame(const Eigen::Isometry3d& pose, std::string name) {
  Frame f;
  f.pose = pose;
  f.name = name.empty() ? "frame#" + std::to_string(frames_.size()) : std::move(name);
  f.local.resize(3, 0);
  frames_.push_back(std::move(f));
  return static_cast<int>(frames_.size()) - 1;
}

void FemModel::attach_nodes(int frame, const std::vector<int>& nodes) {
  Frame& f = frames_.at(frame);
  for (int i : nodes) {
    check_node(i, "attach_nodes");
    // A node on two frames would follow whichever is applied last: refuse it instead.
    if (node_constraint_[i] == NodeConstraint::kAttached) {
      throw std::invalid_argument("FemModel::attach_nodes: " + node_label(mesh_, i) +
                                  " is already attached to a rigid frame");
    }
  }
  const Eigen::Isometry3d inv = f.pose.inverse();
  const int old = static_cast<int>(f.nodes.size());
  f.local.conservativeResize(3, old + static_cast<int>(nodes.size()));
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    constrain(nodes[k], NodeConstraint::kAttached);
    f.nodes.push_back(nodes[k]);
    f.local.col(old + static_cast<int>(k)) = inv * x_.col(nodes[k]);
  }
}

void FemModel::set_frame_pose(int frame, const Eigen::Isometry3d& pose) { frames_.at(frame).pose = pose; }

const Eigen::Isometry3d& FemModel::frame_pose(int frame) const { return frames_.at(frame).pose; }

bool FemModel::has_constrained_nodes() const { return dof_mask_.sum() > 0.0; }

void FemModel::constrained_targets(double t, Eigen::Matrix3Xd& target) const {
  if (target.cols() != node_count()) target.resize(3, node_count());
  for (int i = 0; i < node_count(); ++i) {
    if (node_constraint_[i] == NodeConstraint::kFixed) target.col(i) = mesh_.nodes.col(i);
  }
  for (const auto& p : prescribed_) target.col(p.first) = p.second(t);
  for (const auto& f : frames_) {
    for (std::size_t k = 0; k < f.nodes.size(); ++k) target.col(f.nodes[k]) = f.pose * f.local.col(k);
  }
}

// ---- pattern and assembly -------------------------------------------------------------------------

const Eigen::SparseMatrix<double>& FemModel::pattern() {
  if (pattern_dirty_) rebuild_pattern();
  return pattern_;
}

void FemModel::rebuild_pattern() {
  const int n = node_count();
  std::vector<std::vector<int>> adj(n);
  for (int i = 0; i < n; ++i) adj[i].push_back(i);
  for (const auto& k : kin_) {
    for (int a = 0; a < k.n; ++a) {
      for (int b = 0; b < k.n; ++b) adj[k.nodes[b]].push_back(k.nodes[a]);
    }
  }
  std::vector<std::pair<int, int>> pairs;
  for (const auto& f : fields_) f->declare_pattern(pairs);
  for (const auto& p : pairs) {
    if (p.first < 0 || p.first >= n || p.second < 0 || p.second >= n) {
      throw std::invalid_argument("FemModel: a force field declared node pair (" + std::to_string(p.first) +
                                  ", " + std::to_string(p.second) + ") outside the mesh");
    }
    adj[p.second].push_back(p.first);
    adj[p.first].push_back(p.second);  // keep the pattern symmetric whatever the field declares
  }
  Eigen::VectorXi nnz(3 * n);
  for (int j = 0; j < n; ++j) {
    std::sort(adj[j].begin(), adj[j].end());
    adj[j].erase(std::unique(adj[j].begin(), adj[j].end()), adj[j].end());
    nnz.segment<3>(3 * j).setConstant(3 * static_cast<int>(adj[j].size()));
  }
  pattern_ = Eigen::SparseMatrix<double>(3 * n, 3 * n);
  pattern_.reserve(nnz);
  for (int j = 0; j < n; ++j) {
    for (int k = 0; k < 3; ++k) {
      for (int i : adj[j]) {
        for (int r = 0; r < 3; ++r) pattern_.insert(3 * i + r, 3 * j + k) = 0.0;
      }
    }
  }
  pattern_.makeCompressed();

  const int m = mesh_.element_count();
  auto& w = *work_;
  w.offsets.assign(m, {});
  const int* outer = pattern_.outerIndexPtr();
  const int* inner = pattern_.innerIndexPtr();
  for (int e = 0; e < m; ++e) {
    const auto& k = kin_[e];
    for (int a = 0; a < k.n; ++a) {
      for (int b = 0; b < k.n; ++b) {
        const int row = 3 * k.nodes[a];
        for (int c = 0; c < 3; ++c) {
          const int col = 3 * k.nodes[b] + c;
          const int* it = std::lower_bound(inner + outer[col], inner + outer[col + 1], row);
          w.offsets[e][(a * k.n + b) * 3 + c] = static_cast<int>(it - inner);
        }
      }
    }
  }
  // Element colours: no two elements of one colour share a node (greedy, in element order), so the
  // elements of a colour scatter into K and f in parallel without conflicts, and every entry receives
  // its contributions colour by colour, in the same order whatever the number of threads.
  {
    // Elements around each node (CSR), then for each element the first colour none of its
    // already-coloured neighbours has (forbidden[c] == e marks the colours seen for element e).
    std::vector<int> begin(n + 1, 0);
    for (int e = 0; e < m; ++e) {
      for (int a = 0; a < kin_[e].n; ++a) ++begin[kin_[e].nodes[a] + 1];
    }
    for (int i = 0; i < n; ++i) begin[i + 1] += begin[i];
    std::vector<int> around(begin[n]);
    std::vector<int> fill(begin.begin(), begin.end() - 1);
    for (int e = 0; e < m; ++e) {
      for (int a = 0; a < kin_[e].n; ++a) around[fill[kin_[e].nodes[a]]++] = e;
    }
    std::vector<int> colour(m, -1);
    std::vector<int> forbidden;
    int colours = 0;
    for (int e = 0; e < m; ++e) {
      for (int a = 0; a < kin_[e].n; ++a) {
        const int node = kin_[e].nodes[a];
        for (int s = begin[node]; s < begin[node + 1]; ++s) {
          const int c = colour[around[s]];
          if (c >= 0) forbidden[c] = e;
        }
      }
      int c = 0;
      while (c < colours && forbidden[c] == e) ++c;
      if (c == colours) {
        ++colours;
        forbidden.push_back(-1);
      }
      colour[e] = c;
    }
    w.colour_begin.assign(colours + 1, 0);
    for (int e = 0; e < m; ++e) ++w.colour_begin[colour[e] + 1];
    for (int c = 0; c < colours; ++c) w.colour_begin[c + 1] += w.colour_begin[c];
    w.colour_elements.assign(m, 0);
    std::vector<int> next(w.colour_begin.begin(), w.colour_begin.end() - 1);
    for (int e = 0; e < m; ++e) w.colour_elements[next[colour[e]]++] = e;
  }
  w.energy.assign(m, 0.0);
  w.bad_point.assign(m, -1);
  w.bad_det.assign(m, 1.0);
  w.errors.assign(m, nullptr);
  pattern_dirty_ = false;
  mass_dirty_ = true;
  ++pattern_version_;
}

namespace {

// Adds p ∂²v/∂x∂x = p Σ_q w J (c_a c_bᵀ − c_b c_aᵀ) to the blocks (a, b), a < b, of an element matrix
// in the element layout: the geometric part U'(θ) ∂²v of the mean-dilatation stiffness (c the spatial
// gradients, w the reference weights). Each block is skew, u vᵀ − v uᵀ = [v × u]ₓ, and
// (M u) × (M v) = cof(M) (u × v) with cof(F⁻ᵀ) = F / J turns w J c_b × c_a into w F (∇N_b × ∇N_a): with
// F = I + u ∇Nᵀ the skew vector s_ab of a pair is linear in the displacements u (3 × n),
// s_ab = hess0_ab + u hess1_ab, both summed over the points once at construction. Block (b, a) is
// −[s_ab]ₓ, the transpose, which the scatter takes from block (a, b); the diagonal blocks vanish.
void add_dilatation_geometric_blocks(const Eigen::Matrix<double, 3, kMaxPairs>& hess0,
                                     const Eigen::Matrix<double, kMaxNodes, kMaxPairs>& hess1,
                                     const Matrix38& u, int n, double p, double* kd) {
  Eigen::Matrix<double, 3, kMaxPairs> s = hess0;
  s.noalias() += u.lazyProduct(hess1);
  s *= p;
  int pair = 0;
  for (int b = 1; b < n; ++b) {
    for (int a = 0; a < b; ++a, ++pair) {
      const Eigen::Vector3d v = s.col(pair);
      kd[detail::layout_index(a, 0, b, 1)] -= v.z();
      kd[detail::layout_index(a, 0, b, 2)] += v.y();
      kd[detail::layout_index(a, 1, b, 0)] += v.z();
      kd[detail::layout_index(a, 1, b, 2)] -= v.x();
      kd[detail::layout_index(a, 2, b, 0)] -= v.y();
      kd[detail::layout_index(a, 2, b, 1)] += v.x();
    }
  }
}

}  // namespace

double FemModel::assemble_elements(const Eigen::Matrix3Xd& x, Eigen::Matrix3Xd& f,
                                   Eigen::SparseMatrix<double>* K, int only_layer) {
  if (x.cols() != node_count()) {
    throw std::invalid_argument("FemModel: positions have " + std::to_string(x.cols()) +
                                " columns, expected " + std::to_string(node_count()));
  }
  pattern();
  if (layer_index_dirty_) rebuild_layer_index();
  auto& w = *work_;
  const int m = mesh_.element_count();
  const bool tangent = K != nullptr;
  const bool mean = volume_integration_ == VolumeIntegration::kMeanDilatation;

  // Element e's internal force fe (3 × n) and tangent kd (in the element layout of tangent_kernel.hpp,
  // see layout_index); false when it contributes nothing (no layer of interest, or an inverted
  // integration point, recorded in w.bad_point).
  auto element = [&](int e, Matrix38& fe, double* kd, double& energy_out) -> bool {
    const ElementKinematics& k = kin_[e];
    fe.setZero();
    w.bad_point[e] = -1;
    w.bad_det[e] = 1.0;
    const int begin = elem_layer_begin_[e];
    const int end = elem_layer_begin_[e + 1];
    bool any_point = false;    // some layer evaluates its material per integration point
    bool any_element = false;  // some layer is corotated per element
    for (int s = begin; s < end; ++s) {
      const int l = elem_layer_entries_[2 * s];
      if (only_layer >= 0 && l != only_layer) continue;
      (layers_[l].formulation == ElementFormulation::kPointwise ? any_point : any_element) = true;
    }
    if (!any_point && !any_element) return false;
    if (tangent) std::fill(kd, kd + detail::kLayoutSize, 0.0);

    // F = I + Σ u_a ∇N_aᵀ from displacements, not positions: avoids the cancellation of x ∇N ≈ I that
    // would put a round-off floor of ε |x| / h_e on the strains of small, stiff or far-off meshes.
    Matrix38 ue = Matrix38::Zero();
    for (int a = 0; a < k.n; ++a) ue.col(a) = x.col(k.nodes[a]) - mesh_.nodes.col(k.nodes[a]);
    // Mean-dilatation accumulators: current volume v, ∂v/∂x (3 × n), Σ wJ c cᵀ handled via blocks.
    double v_cur = 0.0;
    Matrix38 dv = Matrix38::Zero();
    MaterialResponse resp;   // sum over the point's layers: the first writes it, later ones add `extra`
    MaterialResponse extra;  // (no zero fill and no copy for the usual single layer)
    const Eigen::Matrix3d& P = resp.stress;
    const Matrix9d& C = resp.tangent;
    double energy = 0.0;
    for (int q = 0; q < k.nq; ++q) {
      const Matrix38& g = k.grad[q];
      const Eigen::Matrix3d F = Eigen::Matrix3d::Identity() + ue * g.transpose();
      const double J = F.determinant();
      if (!(J > 0.0)) {
        if (w.bad_point[e] < 0) {
          w.bad_point[e] = q;
          w.bad_det[e] = J;
        }
        continue;
      }
      if (!any_point) continue;  // det F still checked at every point for the element formulation
      const Eigen::Matrix3d FinvT = F.inverse().transpose();
      const double wq = k.weight[q];
      const Matrix38 c = FinvT * g;  // spatial gradients ∇_x N_a
      const double wJ = wq * J;
      v_cur += wJ;
      dv += wJ * c;
      double vol_p = 0.0;  // U'(J) summed over layers (Gauss-point volumetric part)
      double vol_k = 0.0;  // U''(J)
      int layers_here = 0;
      for (int s = begin; s < end; ++s) {
        const int l = elem_layer_entries_[2 * s];
        if (only_layer >= 0 && l != only_layer) continue;
        const Layer& layer = layers_[l];
        if (layer.formulation != ElementFormulation::kPointwise) continue;
        MaterialPoint mp = layer.points[elem_layer_entries_[2 * s + 1]];
        mp.stiffening *= stiffening_[e];
        if (layers_here++ == 0) {
          layer.material->evaluate(F, mp, tangent, resp);
          energy += wq * resp.energy;
        } else {
          layer.material->evaluate(F, mp, tangent, extra);
          energy += wq * extra.energy;
          resp.stress += extra.stress;
          if (tangent) resp.tangent += extra.tangent;
        }
        const VolumetricLaw* law = layer.material->volumetric();
        if (law != nullptr && !(mean && k.split_volume)) {
          energy += wq * mp.stiffening * law->energy(J);
          vol_p += mp.stiffening * law->pressure(J);
          vol_k += mp.stiffening * law->stiffness(J);
        }
      }
      if (layers_here == 0) {
        resp.stress.setZero();
        if (tangent) resp.tangent.setZero();
      }
      // Deviatoric (or whole-material) part: f_a += w P ∇_X N_a, K_ab = w Σ_jl ∇N_aj C_(i+3j)(k+3l) ∇N_bl.
      for (int a = 0; a < k.n; ++a) fe.col(a) += wq * P * g.col(a);
      // K_(3a+i)(3b+c) = w Σ_jl ∇N_aj C_(i+3j)(c+3l) ∇N_bl, summed over the points in kd.
      if (tangent) detail::add_point_tangent(C.data(), wq, g.data(), kd);
      if (vol_p != 0.0 || vol_k != 0.0) {
        for (int a = 0; a < k.n; ++a) fe.col(a) += wJ * vol_p * c.col(a);
        if (tangent) {
          // The volumetric stiffness U''J² ∇N_a ∇N_bᵀ + U'J (∇N_a ∇N_bᵀ − ∇N_b ∇N_aᵀ) (from ∂²J/∂x∂x).
          detail::add_outer_product(c.data(), c.data(), wJ * (vol_k * J + vol_p), false, kd);
          detail::add_outer_product(c.data(), c.data(), -wJ * vol_p, true, kd);
        }
      }
    }
    if (w.bad_point[e] >= 0) return false;
    if (mean && k.split_volume) {
      const double theta = v_cur / k.volume;
      double p = 0.0;
      double kk = 0.0;
      for (int s = begin; s < end; ++s) {
        const int l = elem_layer_entries_[2 * s];
        if (only_layer >= 0 && l != only_layer) continue;
        const VolumetricLaw* law = layers_[l].material->volumetric();
        if (law == nullptr) continue;
        const double scale = layers_[l].points[elem_layer_entries_[2 * s + 1]].stiffening * stiffening_[e];
        energy += k.volume * scale * law->energy(theta);
        p += scale * law->pressure(theta);
        kk += scale * law->stiffness(theta);
      }
      if (p != 0.0 || kk != 0.0) {
        fe.leftCols(k.n) += p * dv.leftCols(k.n);
        if (tangent) {
          // K = U''/V ∂v ∂vᵀ + U' ∂²v, with ∂²v = Σ_q wJ (c_a c_bᵀ − c_b c_aᵀ).
          add_dilatation_geometric_blocks(k.hess0, k.hess1, ue, k.n, p, kd);
          detail::add_outer_product(dv.data(), dv.data(), kk / k.volume, false, kd);
        }
      }
    }
    if (any_element) {
      // Stiffness warping: f = R K₀ u', u' = Rᵀ(x − x_c) − (X − X_c), K = R K₀ Rᵀ. Centroid-relative
      // coordinates (K₀ annihilates translations) and displacements keep round-off small.
      // ue and grad_mean are zero beyond column n: the fixed-size 3×8 product is exact and inlined.
      const Eigen::Matrix3d R = polar_rotation(Eigen::Matrix3d::Identity() + ue * k.grad_mean.transpose());
      const Eigen::Matrix3d Rt = R.transpose();
      Eigen::Vector3d Xc = Eigen::Vector3d::Zero();
      Eigen::Vector3d uc = Eigen::Vector3d::Zero();
      for (int a = 0; a < k.n; ++a) {
        Xc += mesh_.nodes.col(k.nodes[a]);
        uc += ue.col(a);
      }
      Xc /= k.n;
      uc /= k.n;
      Vector24 up = Vector24::Zero();
      for (int a = 0; a < k.n; ++a) {
        up.segment<3>(3 * a) =
            (Rt - Eigen::Matrix3d::Identity()) * (mesh_.nodes.col(k.nodes[a]) - Xc) + Rt * (ue.col(a) - uc);
      }
      // Several corotated layers on one element share R: sum their scaled K₀ once.
      const double* K0 = nullptr;
      double scale = 0.0;
      int count = 0;
      alignas(32) std::array<double, detail::kLayoutSize> sum;
      for (int s = begin; s < end; ++s) {
        const int l = elem_layer_entries_[2 * s];
        if ((only_layer >= 0 && l != only_layer) || layers_[l].formulation == ElementFormulation::kPointwise)
          continue;
        const int idx = elem_layer_entries_[2 * s + 1];
        const double sl = layers_[l].points[idx].stiffening * stiffening_[e];
        const auto& Kl = layers_[l].rest_stiffness[idx].k0;
        if (count == 0) {
          K0 = Kl.data();
          scale = sl;
        } else {
          if (count == 1) {
            for (std::size_t r = 0; r < sum.size(); ++r) sum[r] = scale * K0[r];
          }
          for (std::size_t r = 0; r < sum.size(); ++r) sum[r] += sl * Kl[r];
          K0 = sum.data();
          scale = 1.0;
        }
        ++count;
      }
      // g = scale K₀ u', the rows of K₀ in its layout against u' by component (upc[c][b] = u'(3b + c)).
      double upc[3][kMaxNodes];
      for (int b = 0; b < kMaxNodes; ++b) {
        for (int c = 0; c < 3; ++c) upc[c][b] = up(3 * b + c);
      }
      Vector24 g;
      for (int a = 0; a < kMaxNodes; ++a) {
        for (int i = 0; i < 3; ++i) {
          double t = 0.0;
          for (int c = 0; c < 3; ++c) {
            const double* row = K0 + detail::layout_index(a, i, 0, c);
            for (int b = 0; b < kMaxNodes; ++b) t += row[b] * upc[c][b];
          }
          g(3 * a + i) = scale * t;
        }
      }
      energy += 0.5 * up.dot(g);
      for (int a = 0; a < k.n; ++a) fe.col(a) += R * g.segment<3>(3 * a);
      // K = Rb K₀ Rbᵀ, Rb = diag(R, …, R).
      if (tangent) detail::add_rotated_stiffness(R.data(), K0, scale, kd);
    }
    energy_out = energy;
    return true;
  };

  // One parallel loop per element colour: an element computes fe, kd into thread-local storage (hot in
  // cache) and adds them into f and K itself; elements of one colour share no node, so no two threads
  // write the same entry, and each entry is summed colour by colour in a fixed order whatever the number
  // of threads. One barrier per colour.
  const int n = node_count();
  f.resize(3, n);
  double* values = tangent ? K->valuePtr() : nullptr;
  const int nnz = tangent ? static_cast<int>(K->nonZeros()) : 0;
  const int colours = static_cast<int>(w.colour_begin.size()) - 1;
#ifdef _OPENMP
#pragma omp parallel if (m >= kParallelElements)
#endif
  {
    // Zero f and K first (split over the threads; the loop's barrier ends it before any scatter).
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
    for (int chunk = 0; chunk < 64; ++chunk) {
      const int f0 = static_cast<int>(static_cast<long>(n) * chunk / 64);
      const int f1 = static_cast<int>(static_cast<long>(n) * (chunk + 1) / 64);
      f.middleCols(f0, f1 - f0).setZero();
      if (tangent) {
        std::fill(values + static_cast<long>(nnz) * chunk / 64,
                  values + static_cast<long>(nnz) * (chunk + 1) / 64, 0.0);
      }
    }
    Matrix38 fe;
    alignas(32) std::array<double, detail::kLayoutSize> kd;
    for (int c = 0; c < colours; ++c) {
#ifdef _OPENMP
#pragma omp for schedule(static)
#endif
      for (int i = w.colour_begin[c]; i < w.colour_begin[c + 1]; ++i) {
        const int e = w.colour_elements[i];
        bool active = false;
        try {
          w.energy[e] = 0.0;
          active = element(e, fe, kd.data(), w.energy[e]);
        } catch (...) {
          // Exceptions cannot leave an OpenMP region: keep the first per element, rethrow after the loop.
          w.errors[e] = std::current_exception();
        }
        if (!active) continue;
        const ElementKinematics& k = kin_[e];
        for (int a = 0; a < k.n; ++a) f.col(k.nodes[a]) -= fe.col(a);
        if (!tangent) continue;
        // Every part of the element tangent is symmetric: block (a, b) of kd is taken for a ≤ b and added
        // to blocks (a, b) and, transposed, (b, a), so the element matrix is exactly symmetric (and the
        // parts that are summed per pair, like the geometric blocks, are written for a < b only).
        const auto& offsets = w.offsets[e];
        for (int b = 0; b < k.n; ++b) {
          for (int a = 0; a <= b; ++a) {
            const int* ab = &offsets[(a * k.n + b) * 3];  // where columns 3b + c of rows 3a.. start
            const int* ba = &offsets[(b * k.n + a) * 3];
            for (int c = 0; c < 3; ++c) {
              for (int r = 0; r < 3; ++r) {
                const double v = kd[detail::layout_index(a, r, b, c)];
                values[ab[c] + r] += v;
                if (a != b) values[ba[r] + c] += v;
              }
            }
          }
        }
      }
    }
  }

  for (int e = 0; e < m; ++e) {
    if (w.errors[e]) {
      const std::exception_ptr error = w.errors[e];
      std::fill(w.errors.begin(), w.errors.end(), nullptr);
      std::rethrow_exception(error);
    }
  }
  int bad = -1;
  for (int e = 0; e < m; ++e) {
    if (w.bad_point[e] >= 0) {
      bad = e;
      break;
    }
  }
  if (bad >= 0) throw InvertedElementError(bad, w.bad_point[bad], w.bad_det[bad]);
  double energy = 0.0;
  for (int e = 0; e < m; ++e) energy += w.energy[e];
  return energy;
}

double FemModel::elastic_forces(const Eigen::Matrix3Xd& x, Eigen::Matrix3Xd& f,
                                Eigen::SparseMatrix<double>* stiffness) {
  if (stiffness != nullptr) {
    const auto& pat = pattern();
    if (stiffness->nonZeros() != pat.nonZeros() || stiffness->rows() != pat.rows()) *stiffness = pat;
  }
  return assemble_elements(x, f, stiffness, -1);
}

void FemModel::layer_forces(int layer, const Eigen::Matrix3Xd& x, Eigen::Matrix3Xd& f) {
  if (layer < 0 || layer >= layer_count()) {
    throw std::out_of_range("FemModel::layer_forces: layer " + std::to_string(layer) + " out of range");
  }
  assemble_elements(x, f, nullptr, layer);
}

void FemModel::add_field_forces(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& v, Eigen::Matrix3Xd& f,
                                Eigen::SparseMatrix<double>* stiffness,
                                Eigen::SparseMatrix<double>* damping) {
  if (fields_.empty()) return;
  pattern();
  PatternAccumulator kacc(stiffness != nullptr ? *stiffness : pattern_);
  PatternAccumulator dacc(damping != nullptr ? *damping : pattern_);
  for (const auto& field : fields_) {
    field->add_forces(x, v, f, stiffness != nullptr ? &kacc : nullptr, damping != nullptr ? &dacc : nullptr);
  }
}

void FemModel::evaluate(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& v, Evaluation& out) {
  out.inverted_element = -1;
  try {
    out.elastic_energy = assemble_elements(x, out.force, nullptr, -1);
  } catch (const InvertedElementError& err) {
    out.inverted_element = err.element();
    out.min_det_f = err.det_f();
    out.force.setZero(3, node_count());
    return;
  }
  out.min_det_f = min_det_f(x);
  applied_loads(1.0, work_->scratch);
  out.force += work_->scratch;
  add_field_forces(x, v, out.force, nullptr, nullptr);
}

double FemModel::min_det_f(const Eigen::Matrix3Xd& x, int* element) const {
  double best = std::numeric_limits<double>::infinity();
  int where = -1;
  const int m = mesh_.element_count();
#ifdef _OPENMP
#pragma omp parallel if (m >= kParallelElements)
#endif
  {
    // Per-thread minimum, merged with the lowest element index winning ties: the same answer as a
    // serial scan whatever the thread count.
    double local = std::numeric_limits<double>::infinity();
    int local_where = -1;
#ifdef _OPENMP
#pragma omp for schedule(static) nowait
#endif
    for (int e = 0; e < m; ++e) {
      const ElementKinematics& k = kin_[e];
      Matrix38 ue = Matrix38::Zero();
      for (int a = 0; a < k.n; ++a) ue.col(a) = x.col(k.nodes[a]) - mesh_.nodes.col(k.nodes[a]);
      for (int q = 0; q < k.nq; ++q) {
        const double J = (Eigen::Matrix3d::Identity() + ue * k.grad[q].transpose()).determinant();
        if (J < local) {
          local = J;
          local_where = e;
        }
      }
    }
#ifdef _OPENMP
#pragma omp critical(glossa_fem_min_det_f)
#endif
    if (local_where >= 0 && (local < best || (local == best && local_where < where))) {
      best = local;
      where = local_where;
    }
  }
  if (element != nullptr) *element = where;
  return where < 0 ? 1.0 : best;
}

Eigen::Matrix3d FemModel::deformation_gradient(int element, int q, const Eigen::Matrix3Xd& x) const {
  const ElementKinematics& k = kin_.at(element);
  if (q < 0 || q >= k.nq) throw std::out_of_range("FemModel::deformation_gradient: bad point index");
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  for (int a = 0; a < k.n; ++a) {
    F += (x.col(k.nodes[a]) - mesh_.nodes.col(k.nodes[a])) * k.grad[q].col(a).transpose();
  }
  return F;
}

int FemModel::element_point_count(int element) const { return kin_.at(element).nq; }

Eigen::Matrix3d FemModel::cauchy_stress(int element, int q, const Eigen::Matrix3Xd& x) const {
  const ElementKinematics& k = kin_.at(element);
  const Eigen::Matrix3d F = deformation_gradient(element, q, x);
  const double J = F.determinant();
  if (!(J > 0.0)) throw InvertedElementError(element, q, J);
  double theta = J;
  if (volume_integration_ == VolumeIntegration::kMeanDilatation && k.split_volume) {
    theta = 0.0;
    for (int p = 0; p < k.nq; ++p) theta += k.weight[p] * deformation_gradient(element, p, x).determinant();
    theta /= k.volume;
  }
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  MaterialResponse resp;
  for (int l = 0; l < layer_count(); ++l) {
    const auto& elems = layers_[l].elements;
    for (std::size_t i = 0; i < elems.size(); ++i) {
      if (elems[i] != element) continue;
      MaterialPoint mp = layers_[l].points[i];
      mp.stiffening *= stiffening_[element];
      if (layers_[l].formulation == ElementFormulation::kCorotatedElement) {
        // P = R σ₀(sym(RᵀF) − I): the stress whose divergence is the element force R K₀ u'.
        const auto& lame = static_cast<const CorotatedLinearMaterial&>(*layers_[l].material).lame();
        const Eigen::Matrix3d R = element_rotation(element, x);
        const Eigen::Matrix3d RtF = R.transpose() * F;
        const Eigen::Matrix3d eps = 0.5 * (RtF + RtF.transpose()) - Eigen::Matrix3d::Identity();
        const Eigen::Matrix3d s0 =
            2.0 * lame.mu * eps + lame.lambda * eps.trace() * Eigen::Matrix3d::Identity();
        sigma += mp.stiffening * R * s0 * F.transpose() / J;
        continue;
      }
      layers_[l].material->evaluate(F, mp, false, resp);
      sigma += resp.stress * F.transpose() / J;
      if (const VolumetricLaw* law = layers_[l].material->volumetric()) {
        sigma += mp.stiffening * law->pressure(theta) * Eigen::Matrix3d::Identity();
      }
    }
  }
  return sigma;
}

}  // namespace glossa::fem

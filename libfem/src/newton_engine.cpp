#include "newton_engine.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace glossa::fem::detail {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

Eigen::Map<Eigen::VectorXd> flat(Eigen::Matrix3Xd& m) { return {m.data(), m.size()}; }

// Below this many non-zeros a parallel region costs more than the product.
constexpr int kParallelNonZeros = 50000;

// y = A x, node by node, for the symmetric matrices of the model's pattern (the step matrix, K, and
// αM + βK). The pattern is made of 3 × 3 node blocks (checked in setup), so the three rows of node i
// (its three columns, by symmetry) share one row pattern of whole blocks: each row index and each
// three values of x are read once for nine entries, and each block row adds into its sum once. Unlike
// the column-major product, which scatters every column into y, the rows split over threads without
// write conflicts, and the summation order is fixed whatever the thread count.
void symmetric_product(const Eigen::SparseMatrix<double>& A, const Eigen::VectorXd& x, Eigen::VectorXd& y) {
  const int nodes = static_cast<int>(A.cols()) / 3;
  y.resize(A.cols());
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* values = A.valuePtr();
  const double* xs = x.data();
#ifdef _OPENMP
#pragma omp parallel for schedule(static) if (A.nonZeros() >= kParallelNonZeros)
#endif
  for (int i = 0; i < nodes; ++i) {
    const int begin = outer[3 * i];
    const int count = outer[3 * i + 1] - begin;
    const int* rows = inner + begin;
    const double* v0 = values + begin;
    const double* v1 = v0 + count;
    const double* v2 = v1 + count;
    double s0 = 0.0, s1 = 0.0, s2 = 0.0;
    for (int q = 0; q < count; q += 3) {
      const double* xb = xs + rows[q];
      s0 += v0[q] * xb[0] + v0[q + 1] * xb[1] + v0[q + 2] * xb[2];
      s1 += v1[q] * xb[0] + v1[q + 1] * xb[1] + v1[q + 2] * xb[2];
      s2 += v2[q] * xb[0] + v2[q + 1] * xb[1] + v2[q + 2] * xb[2];
    }
    y[3 * i] = s0;
    y[3 * i + 1] = s1;
    y[3 * i + 2] = s2;
  }
}

// Whether every node's three columns hold the same rows, in whole node blocks (rows 3J, 3J+1, 3J+2
// together), and block (J, i) is there whenever block (i, J) is: what symmetric_product relies on. The
// model builds its pattern that way.
bool has_symmetric_node_blocks(const Eigen::SparseMatrix<double>& A) {
  if (A.cols() % 3 != 0) return false;
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  for (int i = 0; i < A.cols() / 3; ++i) {
    const int begin = outer[3 * i];
    const int count = outer[3 * i + 1] - begin;
    if (count % 3 != 0) return false;
    for (int c = 1; c < 3; ++c) {
      const int other = outer[3 * i + c];
      if (outer[3 * i + c + 1] - other != count) return false;
      if (!std::equal(inner + begin, inner + begin + count, inner + other)) return false;
    }
    for (int q = begin; q < begin + count; q += 3) {
      const int r = inner[q];
      if (r % 3 != 0 || inner[q + 1] != r + 1 || inner[q + 2] != r + 2) return false;
      const int* end = inner + outer[r + 1];
      if (!std::binary_search(inner + outer[r], end, 3 * i)) return false;
    }
  }
  return true;
}

}  // namespace

NewtonEngine::NewtonEngine(FemModel& model, const SparseCholeskyOptions& linear)
    : model_(model), solver_(linear) {}

void NewtonEngine::setup() {
  const auto& pat = model_.pattern();
  model_.mass_matrix();
  if (analyzed_version_ != model_.pattern_version()) {
    K_ = pat;
    A_ = pat;
    // The field and damping matrices take the pattern when first written (with_pattern): a model
    // without force fields, or a linearised step, never needs them, and on the tongue each copy is
    // 2.3 MB of memory touched for the first time in the first step.
    for (Eigen::SparseMatrix<double>* m : {&Kf_, &Df_, &Dray_}) *m = Eigen::SparseMatrix<double>();
    if (!has_symmetric_node_blocks(A_)) {
      throw std::logic_error(
          "NewtonEngine: the model's sparsity pattern is not made of symmetric 3 x 3 node blocks");
    }
    solver_.analyze(A_);
    analyzed_version_ = model_.pattern_version();
    diag_pos_.assign(A_.cols(), -1);
    const int* outer = A_.outerIndexPtr();
    const int* inner = A_.innerIndexPtr();
    for (int col = 0; col < A_.cols(); ++col) {
      const int* it = std::lower_bound(inner + outer[col], inner + outer[col + 1], col);
      if (it != inner + outer[col + 1] && *it == col) diag_pos_[col] = static_cast<int>(it - inner);
    }
    factored_ = false;
    factor_current_ = false;
    factor_age_ = 0;
  }
  n_ = model_.dof_count();
  const int nodes = model_.node_count();
  if (x0_.size() != n_) {
    for (Eigen::VectorXd* v : {&x0_, &v0_, &a0_, &d_, &d_trial_, &delta_, &r_, &r_plain_, &load_, &work_v_,
                               &work_x_, &contact_rhs_}) {
      v->setZero(n_);
    }
    xm_.setZero(3, nodes);
    vm_.setZero(3, nodes);
    fm_.setZero(3, nodes);
  }
  mask_ = model_.constrained_dof_mask();
  free_ = Eigen::VectorXd::Ones(n_) - mask_;
  have_fields_ = model_.force_field_count() > 0;
  if (masked_version_ != model_.pattern_version() || masked_for_.size() != n_ || masked_for_ != mask_) {
    masked_offdiag_.clear();
    masked_diag_.clear();
    const int* outer = A_.outerIndexPtr();
    const int* inner = A_.innerIndexPtr();
    for (int col = 0; col < n_; ++col) {
      for (int p = outer[col]; p < outer[col + 1]; ++p) {
        if (mask_(col) == 0.0 && mask_(inner[p]) == 0.0) continue;
        (inner[p] == col ? masked_diag_ : masked_offdiag_).push_back(p);
      }
    }
    masked_for_ = mask_;
    masked_version_ = model_.pattern_version();
  }
  const bool lumped = model_.mass_form() == MassForm::kLumped;
  if (lumped != lumped_ || mass_diag_version_ != model_.pattern_version()) {
    lumped_ = lumped;
    mass_diag_version_ = model_.pattern_version();
    if (lumped_) mass_diag_ = model_.mass_matrix().diagonal();
  }
}

Eigen::SparseMatrix<double>& NewtonEngine::with_pattern(Eigen::SparseMatrix<double>& m) {
  if (m.rows() != K_.rows() || m.nonZeros() != K_.nonZeros()) m = K_;
  return m;
}

void NewtonEngine::define(ProblemKind kind, double h, double load_scale, const Eigen::Matrix3Xd& x0,
                          const Eigen::Matrix3Xd& v0, const Eigen::Matrix3Xd* a0,
                          const Eigen::Matrix3Xd& targets) {
  setup();
  kind_ = kind;
  h_ = h;
  load_scale_ = load_scale;
  x0_ = Eigen::Map<const Eigen::VectorXd>(x0.data(), n_);
  v0_ = Eigen::Map<const Eigen::VectorXd>(v0.data(), n_);
  if (a0 != nullptr) {
    a0_ = Eigen::Map<const Eigen::VectorXd>(a0->data(), n_);
  } else {
    a0_.setZero();
  }
  d_ = mask_.cwiseProduct(Eigen::Map<const Eigen::VectorXd>(targets.data(), n_) - x0_);
  model_.applied_loads(load_scale, fm_);
  load_ = flat(fm_);
  damping_ = Damping::kPending;
  have_matrix_at_d_ = false;
  factor_current_ = false;
}

void NewtonEngine::current_velocity(const Eigen::VectorXd& d, Eigen::VectorXd& v) const {
  switch (kind_) {
    case ProblemKind::kBackwardEuler:
      v = d / h_;
      return;
    case ProblemKind::kNewmark:
      v = 2.0 / h_ * d - v0_;
      return;
    case ProblemKind::kStatic:
      v.setZero();
      return;
  }
}

bool NewtonEngine::evaluate(bool with_matrix, NewtonResult& result) {
  const auto t0 = Clock::now();
  flat(xm_) = x0_ + d_;
  current_velocity(d_, work_v_);
  flat(vm_) = work_v_;
  const bool dynamic = kind_ != ProblemKind::kStatic;
  const Eigen::SparseMatrix<double>& M = model_.mass_matrix();
  if (dynamic && with_matrix && damping_ == Damping::kFromStiffness) {
    with_pattern(Dray_).coeffs() =
        model_.rayleigh_alpha() * M.coeffs() + model_.rayleigh_beta() * K_.coeffs();
    damping_ = Damping::kStored;
  }
  try {
    model_.elastic_forces(xm_, fm_, with_matrix ? &K_ : nullptr);
  } catch (const InvertedElementError& err) {
    result.inverted_element = err.element();
    result.inverted_det = err.det_f();
    result.assembly_seconds += seconds_since(t0);
    have_matrix_at_d_ = false;
    return false;
  }
  if (have_fields_) {
    if (with_matrix) {
      with_pattern(Kf_).coeffs().setZero();
      with_pattern(Df_).coeffs().setZero();
    }
    model_.add_field_forces(xm_, vm_, fm_, with_matrix ? &Kf_ : nullptr, with_matrix ? &Df_ : nullptr);
  }
  if (dynamic && damping_ == Damping::kPending) {
    if (!with_matrix) throw std::logic_error("NewtonEngine: the first evaluation of a step needs the matrix");
    damping_ = Damping::kFromStiffness;
  }
  // R = inertia + damping − force; the step solves R(d) = 0.
  r_plain_ = -(flat(fm_) + load_);
  switch (kind_) {
    case ProblemKind::kBackwardEuler:
      work_x_ = (work_v_ - v0_) / h_;
      break;
    case ProblemKind::kNewmark:
      work_x_ = 4.0 / (h_ * h_) * (d_ - h_ * v0_) - a0_;
      break;
    case ProblemKind::kStatic:
      break;
  }
  switch (kind_) {
    case ProblemKind::kBackwardEuler:
    case ProblemKind::kNewmark:
      if (lumped_) {
        r_plain_ += mass_diag_.cwiseProduct(work_x_);
      } else {
        r_plain_.noalias() += M * work_x_;
      }
      if (work_v_.isZero(0.0)) {
        // No damping force. The first evaluation of every backward Euler step is at d = 0, where the
        // velocity d/h is zero (all of a linearised step's evaluations, when no node is prescribed).
      } else if (damping_ == Damping::kStored) {
        symmetric_product(Dray_, work_v_, work_d_);
        r_plain_ += work_d_;
      } else {
        // K_ is still the matrix at the start of the step.
        symmetric_product(K_, work_v_, work_d_);
        r_plain_ += model_.rayleigh_beta() * work_d_;
        if (lumped_) {
          r_plain_ += model_.rayleigh_alpha() * mass_diag_.cwiseProduct(work_v_);
        } else {
          r_plain_.noalias() += model_.rayleigh_alpha() * (M * work_v_);
        }
      }
      break;
    case ProblemKind::kStatic:
      break;
  }
  r_plain_ = r_plain_.cwiseProduct(free_);
  r_ = r_plain_ - contact_rhs_;
  have_matrix_at_d_ = with_matrix;
  result.assembly_seconds += seconds_since(t0);
  return true;
}

void NewtonEngine::assemble_matrix() {
  double cm = 0.0;
  double cd = 0.0;
  if (kind_ == ProblemKind::kBackwardEuler) {
    cm = 1.0 / (h_ * h_);
    cd = 1.0 / h_;
  } else if (kind_ == ProblemKind::kNewmark) {
    cm = 4.0 / (h_ * h_);
    cd = 2.0 / h_;
  }
  const Eigen::SparseMatrix<double>& M = model_.mass_matrix();
  // One pass over the values for each case (the step matrix has ~2e5 of them for the tongue).
  if (cm != 0.0 && damping_ == Damping::kFromStiffness) {
    // K + cm M + cd (αM + βK) with K_ still the start-of-step K: a scaled K_ plus a multiple of M.
    const double sk = 1.0 + cd * model_.rayleigh_beta();
    const double sm = cm + cd * model_.rayleigh_alpha();
    if (have_fields_) {
      A_.coeffs() = sk * K_.coeffs() + Kf_.coeffs() + cd * Df_.coeffs();
    } else {
      double* a = A_.valuePtr();
      const double* k = K_.valuePtr();
      const int nnz = static_cast<int>(A_.nonZeros());
#ifdef _OPENMP
#pragma omp parallel for schedule(static) if (nnz >= kParallelNonZeros)
#endif
      for (int q = 0; q < nnz; ++q) a[q] = sk * k[q];
    }
    if (lumped_) {
      double* a = A_.valuePtr();
      for (int i = 0; i < n_; ++i) a[diag_pos_[i]] += sm * mass_diag_(i);
    } else {
      A_.coeffs() += sm * M.coeffs();
    }
  } else if (cm != 0.0 && have_fields_) {
    A_.coeffs() = K_.coeffs() + cm * M.coeffs() + cd * Dray_.coeffs() + Kf_.coeffs() + cd * Df_.coeffs();
  } else if (cm != 0.0) {
    A_.coeffs() = K_.coeffs() + cm * M.coeffs() + cd * Dray_.coeffs();
  } else if (have_fields_) {
    A_.coeffs() = K_.coeffs() + Kf_.coeffs();
  } else {
    A_.coeffs() = K_.coeffs();
  }
  // Constrained DOFs: identity rows and columns (their correction is zero).
  double* values = A_.valuePtr();
  for (int p : masked_offdiag_) values[p] = 0.0;
  for (int p : masked_diag_) values[p] = 1.0;
  factor_current_ = false;
  ++factor_age_;
}

bool NewtonEngine::factor(NewtonResult& result) {
  const auto t0 = Clock::now();
  result.factorization = solver_.factorize(A_);
  result.factorization_seconds += seconds_since(t0);
  ++result.factorizations;
  if (result.factorization == FactorizationStatus::kIndefinite) result.indefinite_seen = true;
  factored_ = result.factorization != FactorizationStatus::kFailed;
  factor_current_ = factored_;
  factor_age_ = 0;
  cg_since_factor_ = 0;
  return factored_;
}

bool NewtonEngine::solve_system(const NewtonSettings& settings, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                                NewtonResult& result, const Eigen::VectorXd* guess) {
  const bool reuse = settings.max_factor_age > 0 && factored_ && !factor_current_ &&
                     factor_age_ <= settings.max_factor_age &&
                     (settings.refactor_cg_budget == 0 || cg_since_factor_ < settings.refactor_cg_budget) &&
                     solver_.status() == FactorizationStatus::kPositiveDefinite;
  if (!reuse) {
    if (!factor_current_ && !factor(result)) return false;
    const auto t0 = Clock::now();
    solver_.solve(b, x);
    result.solve_seconds += seconds_since(t0);
    return true;
  }
  // Conjugate gradients on the current (SPD) step matrix, preconditioned by the factor of an earlier
  // one: the step matrix changes little between steps, so a few back-solves replace a factorisation.
  // Started from `guess` when it leaves a smaller residual than zero does (the motion of the previous
  // step predicts this one's), else from x = P⁻¹b, the preconditioner's own answer. P⁻¹ is applied
  // with a single-precision copy of the factor: its rounding (~1e-7 of κ) is far below the mismatch of
  // an old factor and the residuals stay in double, while the back-solves cost half as much.
  const auto t0 = Clock::now();
  const double bnorm = b.norm();
  const double tol = settings.cg_tolerance * bnorm;
  bool converged = false;
  bool started = false;
  if (guess != nullptr) {
    symmetric_product(A_, *guess, cg_q_);
    cg_r_ = b - cg_q_;
    if (cg_r_.norm() < bnorm) {
      x = *guess;
      started = true;
    }
  }
  if (!started) {
    solver_.solve_preconditioner(b, x);
    symmetric_product(A_, x, cg_q_);
    cg_r_ = b - cg_q_;
  }
  converged = cg_r_.norm() <= tol;
  int iterations = 0;
  if (!converged) {
    solver_.solve_preconditioner(cg_r_, cg_z_);
    cg_p_ = cg_z_;
    double rz = cg_r_.dot(cg_z_);
    for (int it = 0; it < settings.max_cg_iterations; ++it) {
      symmetric_product(A_, cg_p_, cg_q_);
      const double pq = cg_p_.dot(cg_q_);
      if (!(pq > 0.0)) break;  // not positive definite any more: refactor
      const double alpha = rz / pq;
      x += alpha * cg_p_;
      cg_r_ -= alpha * cg_q_;
      ++result.cg_iterations;
      ++iterations;
      if (cg_r_.norm() <= tol) {
        converged = true;
        break;
      }
      solver_.solve_preconditioner(cg_r_, cg_z_);
      const double rz_next = cg_r_.dot(cg_z_);
      cg_p_ = cg_z_ + (rz_next / rz) * cg_p_;
      rz = rz_next;
    }
  }
  result.solve_seconds += seconds_since(t0);
  // A fresh factor would still leave one iteration on the next matrix (it is of this one): only the
  // iterations beyond the first are what refactoring could save, so only they count against the budget.
  // Otherwise a factor that holds every later solve to one iteration would be renewed for nothing.
  cg_since_factor_ += std::max(iterations - 1, 0);
  if (converged) return true;
  if (!factor(result)) return false;
  const auto t1 = Clock::now();
  solver_.solve(b, x);
  result.solve_seconds += seconds_since(t1);
  return true;
}

int NewtonEngine::active_contacts() const {
  int count = 0;
  for (int i = 0; i < lambda_.size(); ++i) count += lambda_(i) > 0.0 ? 1 : 0;
  return count;
}

bool NewtonEngine::solve_contact_lcp(int max_iterations) {
  // min ½λᵀSλ + qᵀλ subject to λ ≥ 0 (equivalently w = Sλ + q ≥ 0, λ ≥ 0, wᵀλ = 0), by the
  // Lawson-Hanson active-set method, which terminates finitely for positive definite S.
  const int m = static_cast<int>(q_.size());
  lambda_.setZero(m);
  in_set_.setZero(m);
  const double scale = std::max(q_.cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
  const double tol = 1e-12 * scale;
  const double reg = 1e-13 * std::max(S_.diagonal().cwiseAbs().maxCoeff(), 1e-300);
  Eigen::VectorXd w(m), z(m);
  std::vector<int> idx;
  idx.reserve(m);
  for (int outer = 0; outer < max_iterations; ++outer) {
    w = S_ * lambda_ + q_;
    int j = -1;
    double most = -tol;
    for (int c = 0; c < m; ++c) {
      if (!in_set_(c) && w(c) < most) {
        most = w(c);
        j = c;
      }
    }
    if (j < 0) return true;
    in_set_(j) = 1;
    for (int inner = 0; inner <= m; ++inner) {
      idx.clear();
      for (int c = 0; c < m; ++c) {
        if (in_set_(c)) idx.push_back(c);
      }
      const int k = static_cast<int>(idx.size());
      Eigen::MatrixXd Sff(k, k);
      Eigen::VectorXd qf(k);
      for (int a = 0; a < k; ++a) {
        qf(a) = q_(idx[a]);
        for (int b = 0; b < k; ++b) Sff(a, b) = S_(idx[a], idx[b]);
        Sff(a, a) += reg;
      }
      const Eigen::VectorXd zf = Sff.ldlt().solve(-qf);
      z.setZero();
      bool positive = true;
      for (int a = 0; a < k; ++a) {
        z(idx[a]) = zf(a);
        positive = positive && zf(a) > 0.0;
      }
      if (positive) {
        lambda_ = z;
        break;
      }
      double alpha = 1.0;
      for (int a = 0; a < k; ++a) {
        const int c = idx[a];
        if (z(c) <= 0.0) alpha = std::min(alpha, lambda_(c) / (lambda_(c) - z(c)));
      }
      lambda_ += alpha * (z - lambda_);
      for (int a = 0; a < k; ++a) {
        const int c = idx[a];
        if (lambda_(c) <= 1e-15 * scale) {
          lambda_(c) = 0.0;
          in_set_(c) = 0;
        }
      }
    }
  }
  return false;
}

bool NewtonEngine::direction(const NewtonSettings& settings, const std::vector<ContactConstraint>& contacts,
                             NewtonResult& result) {
  const int m = static_cast<int>(contacts.size());
  if (m > 0 && !factor_current_ && !factor(result)) return false;
  work_x_ = -r_plain_;
  // From the start-of-step state the previous motion predicts the correction on the free DOFs:
  // d = h v₁ ≈ h v₀ + h² a₀ (backward Euler, a₀ = (v₀ − v₋₁)/h of the last step; on the tongue this
  // holds CG to 1.78 iterations a step instead of 1.95 with d ≈ h v₀) or h v₀ + ½h² a₀ (Newmark).
  const Eigen::VectorXd* guess = nullptr;
  if (first_iteration_ && kind_ != ProblemKind::kStatic && v0_.squaredNorm() > 0.0) {
    guess_ = h_ * v0_;
    guess_ += (kind_ == ProblemKind::kNewmark ? 0.5 : 1.0) * h_ * h_ * a0_;
    guess_ = guess_.cwiseProduct(free_);
    guess = &guess_;
  }
  if (!solve_system(settings, work_x_, delta_, result, guess)) return false;
  const auto t0 = Clock::now();
  delta_ = delta_.cwiseProduct(free_);
  if (m > 0) {
    solver_.solve(Nt_, Y_);
    for (int c = 0; c < m; ++c) Y_.col(c) = Y_.col(c).cwiseProduct(free_);
    S_.noalias() = Nt_.transpose() * Y_;
    q_.resize(m);
    for (int c = 0; c < m; ++c) {
      const ContactConstraint& cc = contacts[c];
      double value = cc.gap;
      for (int k = 0; k < 3; ++k) {
        const int v = cc.vertices[k];
        if (v < 0) continue;
        value += cc.weights(k) * cc.normal.dot((d_ + delta_).segment<3>(3 * v));
      }
      q_(c) = value;
    }
    if (!solve_contact_lcp(settings.max_contact_iterations)) {
      result.solve_seconds += seconds_since(t0);
      return false;
    }
    delta_.noalias() += Y_ * lambda_;
    contact_rhs_.noalias() = Nt_ * lambda_;
  }
  result.solve_seconds += seconds_since(t0);
  return true;
}

NewtonResult NewtonEngine::solve(const NewtonSettings& settings,
                                 const std::vector<ContactConstraint>& contacts,
                                 std::vector<double>& residuals) {
  NewtonResult result;
  residuals.clear();
  const int m = static_cast<int>(contacts.size());
  lambda_.setZero(m);
  contact_rhs_.setZero(n_);
  if (m > 0) {
    Nt_.setZero(n_, m);
    for (int c = 0; c < m; ++c) {
      const ContactConstraint& cc = contacts[c];
      for (int k = 0; k < 3; ++k) {
        const int v = cc.vertices[k];
        if (v < 0) continue;
        for (int i = 0; i < 3; ++i) Nt_(3 * v + i, c) += free_(3 * v + i) * cc.weights(k) * cc.normal(i);
      }
    }
  }
  if (!evaluate(true, result)) {
    result.termination = SolverTermination::kInverted;
    return result;
  }
  const double r0 = r_.norm();
  residuals.push_back(r0);
  const double reference = settings.reference_norm > 0.0 ? settings.reference_norm : r0;
  const double tol = std::max(settings.absolute_tolerance, settings.relative_tolerance * reference);
  if (!settings.linearized && m == 0 && r0 <= tol) {
    result.termination = SolverTermination::kConverged;
    return result;
  }
  for (int it = 1; it <= settings.max_iterations; ++it) {
    first_iteration_ = it == 1;
    if (!have_matrix_at_d_ && !evaluate(true, result)) {
      result.termination = SolverTermination::kInverted;
      return result;
    }
    assemble_matrix();
    if (settings.max_factor_age == 0 || m > 0 || !factored_) {
      if (!factor(result)) {
        result.termination = SolverTermination::kLinearSolverFailed;
        return result;
      }
    }
    if (!direction(settings, contacts, result)) {
      result.termination =
          factored_ ? SolverTermination::kContactFailed : SolverTermination::kLinearSolverFailed;
      return result;
    }
    result.iterations = it;
    if (settings.linearized) {
      d_ += delta_;
      flat(xm_) = x0_ + d_;
      int bad = -1;
      const double det = model_.min_det_f(xm_, &bad);
      if (!(det > 0.0)) {
        result.inverted_element = bad;
        result.inverted_det = det;
        result.termination = SolverTermination::kInverted;
        return result;
      }
      result.end_min_det_f = det;
      result.termination = SolverTermination::kLinearized;
      return result;
    }
    // At round-off level the residual cannot decrease any more; a negligible correction means the
    // iterate is converged even when the residual tolerance is tighter than the force round-off.
    if (settings.correction_tolerance > 0.0 &&
        delta_.norm() <= settings.correction_tolerance * (d_ + delta_).norm()) {
      d_ += delta_;
      if (!evaluate(false, result)) {
        result.termination = SolverTermination::kInverted;
        return result;
      }
      residuals.push_back(r_.norm());
      result.termination = SolverTermination::kConverged;
      return result;
    }
    // Merit at the current point with the new contact forces.
    const double current = (r_plain_ - contact_rhs_).norm();
    double alpha = 1.0;
    bool accepted = false;
    double norm = 0.0;
    const int evaluations = settings.line_search.enabled ? settings.line_search.max_evaluations : 1;
    for (int e = 0; e < evaluations; ++e) {
      d_trial_ = d_ + alpha * delta_;
      d_.swap(d_trial_);
      if (e > 0) ++result.line_search_evaluations;
      const bool ok = evaluate(alpha == 1.0, result);
      norm = ok ? r_.norm() : std::numeric_limits<double>::infinity();
      if (ok && (!settings.line_search.enabled ||
                 norm <= (1.0 - settings.line_search.sufficient_decrease * alpha) * current || norm <= tol)) {
        accepted = true;
        break;
      }
      d_.swap(d_trial_);
      alpha *= settings.line_search.shrink;
    }
    if (!accepted && std::isfinite(norm) && delta_.norm() <= 1e-7 * (d_ + delta_).norm()) {
      // No step length lowers a residual that is already at its round-off floor (a tiny correction
      // of an ill-conditioned system): the iterate is converged as far as double precision allows.
      d_ += delta_;
      if (evaluate(false, result)) {
        residuals.push_back(r_.norm());
        result.termination = SolverTermination::kConverged;
        return result;
      }
      d_ -= delta_;
    }
    if (!accepted) {
      have_matrix_at_d_ = false;
      // Restore the residual at the unchanged iterate for the caller's bookkeeping.
      result.termination =
          std::isfinite(norm) ? SolverTermination::kLineSearchFailed : SolverTermination::kInverted;
      return result;
    }
    residuals.push_back(norm);
    if (norm <= tol) {
      result.termination = SolverTermination::kConverged;
      return result;
    }
  }
  result.termination = SolverTermination::kMaxIterations;
  return result;
}

void NewtonEngine::end_state(Eigen::Matrix3Xd& x, Eigen::Matrix3Xd& v, Eigen::Matrix3Xd* a) const {
  flat(x) = x0_ + d_;
  switch (kind_) {
    case ProblemKind::kBackwardEuler:
      flat(v) = d_ / h_;
      break;
    case ProblemKind::kNewmark:
      flat(v) = 2.0 / h_ * d_ - v0_;
      break;
    case ProblemKind::kStatic:
      v.setZero();
      break;
  }
  if (a != nullptr && kind_ == ProblemKind::kNewmark) flat(*a) = 4.0 / (h_ * h_) * (d_ - h_ * v0_) - a0_;
  if (a != nullptr && kind_ == ProblemKind::kBackwardEuler) flat(*a) = (d_ / h_ - v0_) / h_;
}

bool NewtonEngine::linearize(NewtonResult& result) {
  if (!evaluate(true, result)) {
    result.termination = SolverTermination::kInverted;
    return false;
  }
  assemble_matrix();
  if (!factor(result)) {
    result.termination = SolverTermination::kLinearSolverFailed;
    return false;
  }
  work_x_ = -r_plain_;
  solver_.solve(work_x_, delta_);
  d_ += delta_.cwiseProduct(free_);
  result.termination = SolverTermination::kLinearized;
  return true;
}

void NewtonEngine::solve_with_factor(const Eigen::VectorXd& rhs, Eigen::VectorXd& out) {
  if (!factor_current_)
    throw std::logic_error("velocity_response: the factor is not of the current step matrix");
  work_x_ = rhs.cwiseProduct(free_);
  solver_.solve(work_x_, out);
  out = out.cwiseProduct(free_);
}

}  // namespace glossa::fem::detail

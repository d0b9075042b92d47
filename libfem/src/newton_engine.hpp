#pragma once
// Internal: the Newton machinery shared by ImplicitIntegrator and StaticSolver. One "problem" is the
// nonlinear system R(d) = 0 for the displacement d of a step (or of a load increment), with
// constrained DOFs eliminated (their d is prescribed), optional unilateral contact rows solved as a
// complementarity problem inside every linear solve, and a backtracking line search.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "glossa/fem/contact_constraint.hpp"
#include "glossa/fem/model.hpp"
#include "glossa/fem/solver_common.hpp"
#include "glossa/fem/sparse_cholesky.hpp"

namespace glossa::fem::detail {

enum class ProblemKind { kBackwardEuler, kNewmark, kStatic };

struct NewtonSettings {
  int max_iterations = 25;
  double relative_tolerance = 1e-6;
  double absolute_tolerance = 1e-12;
  double correction_tolerance = 1e-10;  // converged when |δ| ≤ this · |d + δ|
  double reference_norm = 0.0;          // > 0: relative tolerance is taken against it instead of |R0|
  bool linearized = false;
  LineSearchOptions line_search;
  int max_contact_iterations = 200;
  // Factor reuse: > 0 lets the solve precondition CG with a factor up to this many factorisations old.
  int max_factor_age = 0;
  double cg_tolerance = 1e-10;  // relative residual of the CG solve
  int max_cg_iterations = 20;   // beyond this the matrix is refactored
  int refactor_cg_budget = 0;   // > 0: refactor once this many CG iterations used the current factor
};

struct NewtonResult {
  SolverTermination termination = SolverTermination::kNotRun;
  int iterations = 0;
  int line_search_evaluations = 0;
  int inverted_element = -1;
  double inverted_det = 1.0;
  double end_min_det_f = 0.0;  // > 0: smallest det F at the end state, when the solve computed it
  FactorizationStatus factorization = FactorizationStatus::kNotFactored;
  bool indefinite_seen = false;
  double assembly_seconds = 0.0;
  double factorization_seconds = 0.0;
  double solve_seconds = 0.0;
  int factorizations = 0;
  int cg_iterations = 0;
};

class NewtonEngine {
 public:
  NewtonEngine(FemModel& model, const SparseCholeskyOptions& linear);

  // Prepares pattern, symbolic analysis and buffers (allocates only when the pattern changed).
  void setup();

  // Defines the problem. x0, v0, a0 are the start state (a0 enters Newmark's residual and, for both
  // schemes, the first CG guess of the step; null = zero); `targets` the end
  // positions of constrained nodes; h the step (ignored for static); load_scale multiplies M g + f_ext.
  void define(ProblemKind kind, double h, double load_scale, const Eigen::Matrix3Xd& x0,
              const Eigen::Matrix3Xd& v0, const Eigen::Matrix3Xd* a0, const Eigen::Matrix3Xd& targets);

  // Runs Newton from d = (constrained displacement, 0 elsewhere). residuals receives |R| per iterate.
  NewtonResult solve(const NewtonSettings& settings, const std::vector<ContactConstraint>& contacts,
                     std::vector<double>& residuals);

  // End-of-problem positions, velocities and, when `a` is not null, accelerations (Newmark's, or
  // backward Euler's (v₁ − v₀)/h) from the current d.
  void end_state(Eigen::Matrix3Xd& x, Eigen::Matrix3Xd& v, Eigen::Matrix3Xd* a) const;

  // Evaluates and factors the step matrix at d0, solves once without contact: linearised velocities.
  bool linearize(NewtonResult& result);
  // δd = A⁻¹ f (constrained DOFs zero) with the current factor.
  void solve_with_factor(const Eigen::VectorXd& rhs, Eigen::VectorXd& out);
  bool factored() const { return factored_; }
  double step() const { return h_; }
  ProblemKind kind() const { return kind_; }

  const Eigen::VectorXd& contact_forces() const { return lambda_; }
  int active_contacts() const;

 private:
  bool evaluate(bool with_matrix, NewtonResult& result);  // at d_, fills r_ (masked, minus Nᵀλ)
  bool factor(NewtonResult& result);
  void assemble_matrix();
  // Solves A x = b: directly when the factor is current, else by CG preconditioned with the old factor
  // (refactoring when CG does not converge). Returns false when no factor can be computed.
  bool solve_system(const NewtonSettings& settings, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                    NewtonResult& result, const Eigen::VectorXd* guess);
  bool direction(const NewtonSettings& settings, const std::vector<ContactConstraint>& contacts,
                 NewtonResult& result);  // delta_ from r_
  void current_velocity(const Eigen::VectorXd& d, Eigen::VectorXd& v) const;
  bool solve_contact_lcp(int iterations);

  FemModel& model_;
  SparseCholesky solver_;
  int analyzed_version_ = -1;
  ProblemKind kind_ = ProblemKind::kBackwardEuler;
  double h_ = 0.0;
  double load_scale_ = 1.0;
  int n_ = 0;
  Eigen::VectorXd x0_, v0_, a0_, d_, d_trial_, delta_, r_, r_plain_, mask_, free_;
  Eigen::VectorXd load_, work_v_, work_x_, contact_rhs_;
  Eigen::Matrix3Xd xm_, vm_, fm_;  // 3 × n views for the model API
  Eigen::SparseMatrix<double> K_, Kf_, Df_, Dray_, A_;
  // m, given the pattern of K_ (and K_'s values) if it does not have it yet.
  Eigen::SparseMatrix<double>& with_pattern(Eigen::SparseMatrix<double>& m);
  bool have_fields_ = false;
  bool factored_ = false;
  bool have_matrix_at_d_ = false;
  // The Rayleigh damping matrix αM + βK of a step uses K at the start of the step. While K_ still holds
  // that matrix the damping is applied from K_ and M directly (kFromStiffness: a linearised step never
  // stores Dray_, and its step matrix is one scaled copy of K_); Dray_ is stored only before K_ is
  // overwritten by a later Newton iteration (kStored).
  enum class Damping { kPending, kFromStiffness, kStored };
  Damping damping_ = Damping::kPending;
  std::vector<int> diag_pos_;    // value index of each diagonal entry of the pattern
  Eigen::VectorXd work_d_;       // damping force
  bool factor_current_ = false;  // the factor is of the current A_
  int factor_age_ = 0;           // matrices assembled since the last factorisation
  int cg_since_factor_ = 0;      // CG iterations beyond the first of each solve with the current factor
  Eigen::VectorXd cg_r_, cg_z_, cg_p_, cg_q_, guess_;
  bool first_iteration_ = false;  // the Newton iteration from the start-of-step state
  // Value indices of the step matrix in constrained rows/columns (set to 0) and on their diagonal (set
  // to 1), recomputed when the pattern or the constraint mask changes.
  std::vector<int> masked_offdiag_, masked_diag_;
  Eigen::VectorXd masked_for_;  // the mask the index lists were built for
  int masked_version_ = -1;
  // Diagonal of a lumped mass matrix (M v as a vector product instead of a sparse one).
  Eigen::VectorXd mass_diag_;
  bool lumped_ = false;
  int mass_diag_version_ = -1;
  Eigen::VectorXi in_set_;
  // contact
  Eigen::MatrixXd Nt_, Y_;  // 3n × m (masked) and A⁻¹ Nᵀ
  Eigen::MatrixXd S_;
  Eigen::VectorXd q_, lambda_, gap_;
  std::vector<ContactConstraint> contacts_;
};

}  // namespace glossa::fem::detail

#pragma once
/// Implicit time integration of a FemModel: backward Euler (first order, dissipative; ArtiSynth's default
/// for the tongue) and Newmark average acceleration / trapezoidal rule (second order, conserves energy of
/// linear undamped systems). Each step solves the nonlinear equations for the end-of-step displacement
/// with Newton's method and a backtracking line search (full Newton) or with one linearised solve
/// (NewtonMode::kLinearized, Baraff & Witkin 1998, as ArtiSynth does), on CHOLMOD with the symbolic
/// analysis reused across steps. Unilateral ContactConstraint rows are solved inside each linear solve as
/// a small complementarity problem on their Schur complement (seed 003 eq. 6).

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "glossa/fem/contact_constraint.hpp"
#include "glossa/fem/model.hpp"
#include "glossa/fem/solver_common.hpp"
#include "glossa/fem/sparse_cholesky.hpp"

namespace glossa::fem {

/// Time discretisation.
enum class IntegrationScheme {
  kBackwardEuler,  ///< x₁ = x₀ + h v₁, M(v₁ − v₀) = h f(x₁, v₁)
  kNewmark,        ///< average acceleration (β = ¼, γ = ½), i.e. the trapezoidal rule
};

/// Name of an IntegrationScheme value.
std::string to_string(IntegrationScheme scheme);

/// Nonlinear solution strategy inside a step.
enum class NewtonMode {
  kFullNewton,  ///< iterate to the residual tolerance
  kLinearized,  ///< one Newton solve from the start-of-step state (no residual check, no line search)
};

/// Name of a NewtonMode value.
std::string to_string(NewtonMode mode);

/// Options of ImplicitIntegrator. Defaults suit the tongue (h = 0.01 s).
struct ImplicitIntegratorOptions {
  IntegrationScheme scheme = IntegrationScheme::kBackwardEuler;
  NewtonMode newton = NewtonMode::kFullNewton;
  /// Newton iterations per (sub)step.
  int max_iterations = 25;
  /// Converged when |R| ≤ relative_tolerance · |R₀| (R₀ the residual at the start of the step) ...
  double relative_tolerance = 1e-6;
  /// ... or when |R| ≤ absolute_tolerance [N].
  double absolute_tolerance = 1e-12;
  /// ... or when the Newton correction is below correction_tolerance · |displacement of the step|
  /// (the residual of a stiff model cannot fall below its round-off level).
  double correction_tolerance = 1e-10;
  /// Backtracking line search on Newton corrections.
  LineSearchOptions line_search;
  /// On inversion (det F ≤ 0) or a failed Newton solve, retry the step as 2, 4, ... equal substeps, at
  /// most this many halvings; then the step is rejected and the state left at the start of the step.
  int max_step_halvings = 4;
  /// Accept a step that reached max_iterations without converging (the summary still says so).
  bool accept_unconverged = true;
  /// Complementarity (active-set) iterations for the contact constraints per linear solve.
  int max_contact_iterations = 200;
  /// Factor reuse. 0 (default): every Newton iteration factors its step matrix. n > 0: a factor is kept
  /// for up to n later step matrices and used to precondition conjugate gradients on them; the matrix
  /// is refactored when CG needs more than max_cg_iterations or meets a non-positive curvature, and
  /// always when contact constraints are present (their Schur complement needs the exact factor).
  int max_factor_age = 0;
  /// Relative residual |b − A x| ≤ cg_tolerance |b| at which the preconditioned CG solve stops.
  /// The default is far tighter than a linearised step needs: on the tongue benchmark (1 s, 100
  /// linearised steps) 1e-4 keeps every node within 6 nm of the direct-solve trajectory and 1e-3
  /// within 40 nm, while the linearisation itself departs from full Newton by far more (docs/fem.md).
  /// Each CG iteration is one back-solve with the factor plus one product with the step matrix.
  double cg_tolerance = 1e-10;
  /// CG iterations before the matrix is refactored instead.
  int max_cg_iterations = 20;
  /// 0 (default): the factor is renewed only by max_factor_age or a failed CG. n > 0: it is also renewed
  /// at the next step matrix once the CG iterations it preconditioned beyond the first of each solve add
  /// up to n. Only those can be saved by refactoring: a factor of an earlier matrix leaves at least one
  /// iteration on the next one however fresh it is, so a factor that holds every solve to one iteration
  /// is kept. Set n to the cost of one factorisation in CG iterations (about 12 for the tongue: 7 ms
  /// against 0.5 ms) and the avoidable CG work per factor stays near one factorisation, whatever the
  /// motion (rent-or-buy balance).
  int refactor_cg_budget = 0;
  /// Linear solver settings.
  SparseCholeskyOptions linear_solver;

  /// False (with the reason) when a count is negative/zero or a tolerance negative.
  bool is_valid(std::string* why) const;
};

/// What happened in one call of ImplicitIntegrator::step().
struct StepSummary {
  SolverTermination termination = SolverTermination::kNotRun;
  std::string message = "step was not called";
  double step_size = 0.0;              ///< requested h [s]
  int substeps = 0;                    ///< substeps taken (1 unless cut after inversion/failure)
  int iterations = 0;                  ///< Newton iterations over all substeps
  int line_search_evaluations = 0;     ///< residual evaluations beyond the first of each iteration
  std::vector<double> residual_norms;  ///< |R| [N] of the last substep, first entry at its start
  int inverted_element = -1;           ///< element that inverted (last seen), −1 if none
  double min_det_f = 1.0;              ///< smallest det F at the accepted state
  FactorizationStatus factorization = FactorizationStatus::kNotFactored;  ///< of the last factor
  int active_contacts = 0;             ///< constraints with λ > 0 at the end of the step
  int factorizations = 0;              ///< numeric factorisations in this step
  int cg_iterations = 0;               ///< preconditioned CG iterations (factor reuse) in this step
  double assembly_seconds = 0.0;       ///< forces and tangent matrices
  double factorization_seconds = 0.0;  ///< numeric CHOLMOD factorisations
  double solve_seconds = 0.0;          ///< back-solves and the contact problem
  double total_seconds = 0.0;          ///< wall time of the call

  bool accepted = false;  ///< the model state was advanced

  /// Whether the step was accepted (converged, linearised, or unconverged but allowed by the options).
  bool success() const { return accepted; }

  /// One-line report: termination, iterations, residuals, timings.
  std::string brief_report() const;
};

/// Advances a FemModel in time. Keeps the model's sparsity pattern analysed and all work buffers, so
/// steps do not allocate once the first step has run (the contact path allocates when the number of
/// constraints grows).
class ImplicitIntegrator {
 public:
  /// Observes `model` (which must outlive the integrator). Throws std::invalid_argument when
  /// options.is_valid() fails.
  explicit ImplicitIntegrator(FemModel& model, const ImplicitIntegratorOptions& options = {});
  ~ImplicitIntegrator();
  ImplicitIntegrator(const ImplicitIntegrator&) = delete;
  ImplicitIntegrator& operator=(const ImplicitIntegrator&) = delete;

  /// Replaces the options (validated; throws std::invalid_argument naming the bad field).
  void set_options(const ImplicitIntegratorOptions& options);
  const ImplicitIntegratorOptions& options() const { return options_; }

  /// Advances the model by h [s] > 0 and fills `summary` (its buffers are reused: pass the same object
  /// every step to avoid allocation). On rejection the model keeps its start-of-step state.
  void step(double h, StepSummary& summary);
  /// Convenience overload returning a fresh summary.
  StepSummary step(double h);

  /// Unilateral constraints for the following steps (copied). Node indices are checked.
  void set_contact_constraints(const std::vector<ContactConstraint>& constraints);
  /// Removes all contact constraints.
  void clear_contact_constraints();
  /// Multipliers λ [N] (≥ 0) of the constraints at the end of the last step, one per constraint.
  const Eigen::VectorXd& contact_forces() const;

  /// Called after every accepted step with (t, x, v); may move nodes, e.g. to project penetrating
  /// vertices out of a rigid body (seed 000). Null to remove.
  using ProjectionCallback = std::function<void(double, Eigen::Matrix3Xd&, Eigen::Matrix3Xd&)>;
  void set_post_step_projection(ProjectionCallback callback);

  /// For inverse control (Stavness 2012): assembles and factors the step matrix of a step of size h at
  /// the current state, exactly as the first Newton iteration of step(h) would, without advancing the
  /// model. When `free_velocity` is not null it receives the end-of-step velocities (3 × n) [m/s] of the
  /// linearised step with the current loads and activations. Returns false when the matrix cannot be
  /// factored or an element is inverted. Contact constraints are ignored here.
  bool linearize(double h, Eigen::Matrix3Xd* free_velocity = nullptr);
  /// After linearize(): the change of end-of-step velocity dv (3 × n) [m/s] caused by an extra constant
  /// nodal force `force` (3 × n) [N] during the step; one back-solve, no refactorisation. Constrained
  /// nodes get zero. Throws std::logic_error when linearize() has not succeeded.
  void velocity_response(const Eigen::Matrix3Xd& force, Eigen::Matrix3Xd& dv);

 private:
  struct Impl;
  FemModel& model_;
  ImplicitIntegratorOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace glossa::fem

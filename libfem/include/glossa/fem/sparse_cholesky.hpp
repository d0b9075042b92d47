#pragma once
/// A thin owner of a CHOLMOD factorisation of a symmetric sparse matrix whose sparsity pattern is fixed:
/// the symbolic analysis (fill-reducing ordering, elimination tree, supernodes) is done once, every
/// step refactors numerically. When the matrix is not positive definite the factor falls back, if
/// allowed, to a simplicial LDLᵀ factorisation (no pivoting; works for indefinite matrices whose
/// leading minors do not vanish, e.g. a stiffness matrix past a limit point) and says so.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <string>

namespace glossa::fem {

/// Options of SparseCholesky.
struct SparseCholeskyOptions {
  /// Retry with a simplicial LDLᵀ factorisation when LLᵀ finds the matrix not positive definite.
  bool allow_indefinite = true;
  /// Use CHOLMOD's supernodal LLᵀ (fastest for 3D meshes) rather than simplicial.
  bool supernodal = true;
  /// Let CHOLMOD's own OpenMP regions run with the thread count compiled into it (4 in Debian 12's
  /// CHOLMOD 3, whatever OMP_NUM_THREADS says). Off by default: for meshes of a few thousand nodes those
  /// regions are far too short to pay for their threads (on 2 cores a tongue factorisation took 46 ms
  /// with them and 8 ms without). Dense kernels still use whatever threads the BLAS library has.
  bool cholmod_openmp = false;

  /// Always true: every combination is valid. Present for the uniform Options interface.
  bool is_valid(std::string* why) const;
};

/// How the last factorisation went.
enum class FactorizationStatus {
  kNotFactored,       ///< factorize() was not called
  kPositiveDefinite,  ///< LLᵀ succeeded
  kIndefinite,        ///< LLᵀ failed; LDLᵀ succeeded (matrix symmetric indefinite)
  kFailed,            ///< no factorisation could be computed (singular or numerically zero pivot)
};

/// Name of a FactorizationStatus value.
std::string to_string(FactorizationStatus status);

/// CHOLMOD factorisation with reusable symbolic analysis. Not copyable; movable.
class SparseCholesky {
 public:
  explicit SparseCholesky(const SparseCholeskyOptions& options = {});
  ~SparseCholesky();
  SparseCholesky(SparseCholesky&&) noexcept;
  SparseCholesky& operator=(SparseCholesky&&) noexcept;
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  /// Symbolic analysis of the pattern of `A` (square, symmetric, compressed; both triangles or the
  /// upper one stored; only the upper triangle is read). Throws std::invalid_argument on a non-square
  /// matrix and std::runtime_error when CHOLMOD fails.
  void analyze(const Eigen::SparseMatrix<double>& A);

  /// Numeric factorisation of `A`, which must have the pattern given to analyze() (a compressed matrix
  /// with another number of entries throws std::invalid_argument; std::logic_error before analyze()).
  /// Returns the status (never throws for a numerically bad matrix).
  FactorizationStatus factorize(const Eigen::SparseMatrix<double>& A);

  /// Solves A x = b with the last factor; b and x are n × k (k ≥ 1). Throws std::logic_error when no
  /// factor is available. Reuses its workspaces across calls of the same k (no allocation).
  void solve(const Eigen::MatrixXd& b, Eigen::MatrixXd& x);

  /// Solves A x = b for one right-hand side; same rules as solve().
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x);

  /// x ≈ A⁻¹ b with a single-precision copy of the supernodal LLᵀ factor (made at the first call after
  /// each factorisation): for preconditioning, where a relative error of about 1e-7 κ is harmless and
  /// the triangular solves, bound by the memory traffic of the factor, run about twice as fast. Falls
  /// back to solve() for simplicial or LDLᵀ factors. Same errors as solve(); no allocation once the
  /// copy exists.
  void solve_preconditioner(const Eigen::VectorXd& b, Eigen::VectorXd& x);

  /// Status of the last factorize().
  FactorizationStatus status() const { return status_; }
  /// Whether analyze() has been called.
  bool analyzed() const;
  /// Dimension of the analysed matrix.
  int rows() const { return rows_; }
  /// Non-zeros of the factor L (0 before factorize()).
  long factor_nonzeros() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  SparseCholeskyOptions options_;
  FactorizationStatus status_ = FactorizationStatus::kNotFactored;
  int rows_ = 0;
};

}  // namespace glossa::fem

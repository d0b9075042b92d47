#include "glossa/fem/sparse_cholesky.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace glossa::fem {
namespace {

// 1D Laplacian plus a diagonal shift: SPD for shift > 0, indefinite for a shift between eigenvalues.
Eigen::SparseMatrix<double> shifted_laplacian(int n, double shift) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 2.0 + shift);
    if (i + 1 < n) {
      t.emplace_back(i, i + 1, -1.0);
      t.emplace_back(i + 1, i, -1.0);
    }
  }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  return A;
}

TEST(SparseCholesky, SolvesPositiveDefiniteAndReusesAnalysis) {
  SparseCholesky chol;
  Eigen::SparseMatrix<double> A = shifted_laplacian(50, 0.1);
  chol.analyze(A);
  EXPECT_TRUE(chol.analyzed());
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(50, -1.0, 2.0);
  Eigen::VectorXd x;
  for (double shift : {0.1, 0.5, 3.0}) {  // same pattern, new values: no new analysis
    A = shifted_laplacian(50, shift);
    EXPECT_EQ(chol.factorize(A), FactorizationStatus::kPositiveDefinite);
    chol.solve(b, x);
    EXPECT_LT((A * x - b).norm(), 1e-12 * b.norm());
  }
  Eigen::MatrixXd B(50, 3), X;
  B << b, 2.0 * b, Eigen::VectorXd::Ones(50);
  chol.solve(B, X);
  EXPECT_LT((A * X - B).norm(), 1e-12 * B.norm());
  EXPECT_GT(chol.factor_nonzeros(), 0);
}

// 7-point Laplacian on an n³ grid: supernodes large enough for CHOLMOD's OpenMP regions to run.
Eigen::SparseMatrix<double> grid_laplacian(int n) {
  std::vector<Eigen::Triplet<double>> t;
  auto id = [n](int i, int j, int k) { return (k * n + j) * n + i; };
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        t.emplace_back(id(i, j, k), id(i, j, k), 6.1);
        if (i + 1 < n) t.emplace_back(id(i, j, k), id(i + 1, j, k), -1.0);
        if (j + 1 < n) t.emplace_back(id(i, j, k), id(i, j + 1, k), -1.0);
        if (k + 1 < n) t.emplace_back(id(i, j, k), id(i, j, k + 1), -1.0);
      }
    }
  }
  Eigen::SparseMatrix<double> U(n * n * n, n * n * n);
  U.setFromTriplets(t.begin(), t.end());
  Eigen::SparseMatrix<double> A = U.selfadjointView<Eigen::Upper>();
  A.makeCompressed();
  return A;
}

TEST(SparseCholesky, SerialisedCholmodThreadsGiveTheSameSolution) {
  const Eigen::SparseMatrix<double> A = grid_laplacian(14);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(A.rows(), -1.0, 1.0);
#ifdef _OPENMP
  const int levels_before = omp_get_max_active_levels();
#endif
  Eigen::VectorXd x_serial, x_threaded;
  for (bool threaded : {false, true}) {
    SparseCholeskyOptions options;
    options.cholmod_openmp = threaded;
    SparseCholesky chol(options);
    chol.analyze(A);
    ASSERT_EQ(chol.factorize(A), FactorizationStatus::kPositiveDefinite);
    chol.solve(b, threaded ? x_threaded : x_serial);
  }
  EXPECT_LT((A * x_serial - b).norm(), 1e-12 * b.norm());
  // The threaded regions only scatter independent columns: the factor is the same to rounding.
  EXPECT_LT((x_serial - x_threaded).norm(), 1e-13 * x_serial.norm());
#ifdef _OPENMP
  EXPECT_EQ(omp_get_max_active_levels(), levels_before);  // the caller's setting is restored
#endif
}

// The single-precision preconditioner solve is the double solve to float rounding (relative error of
// order 1e-7 times the condition number), on a 3D grid with many supernodes of different shapes; it is
// recomputed after a refactorisation; a simplicial factor falls back to the exact solve.
TEST(SparseCholesky, SinglePrecisionPreconditionerSolveMatchesTheDoubleSolve) {
  Eigen::SparseMatrix<double> A = grid_laplacian(12);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(A.rows(), -1.0, 2.0);
  SparseCholesky chol;
  chol.analyze(A);
  Eigen::VectorXd x, xf;
  for (double scale : {1.0, 3.0}) {  // same pattern, new values: the float copy must follow
    const Eigen::SparseMatrix<double> As = scale * A;
    ASSERT_EQ(chol.factorize(As), FactorizationStatus::kPositiveDefinite);
    chol.solve(b, x);
    chol.solve_preconditioner(b, xf);
    EXPECT_LT((xf - x).norm(), 1e-5 * x.norm()) << "scale " << scale;
    EXPECT_GT((xf - x).norm(), 0.0);  // it did run in single precision
    EXPECT_LT((As * xf - b).norm(), 1e-5 * b.norm());
  }
  SparseCholeskyOptions simplicial;
  simplicial.supernodal = false;
  SparseCholesky plain(simplicial);
  plain.analyze(A);
  ASSERT_EQ(plain.factorize(A), FactorizationStatus::kPositiveDefinite);
  plain.solve(b, x);
  plain.solve_preconditioner(b, xf);
  EXPECT_EQ((xf - x).norm(), 0.0);  // the LDLᵀ fallback is checked in IndefiniteFallsBackToLdlt
}

TEST(SparseCholesky, IndefiniteFallsBackToLdlt) {
  // Eigenvalues of the Laplacian lie in (0, 4): a shift of −1 makes it indefinite but nonsingular.
  const Eigen::SparseMatrix<double> A = shifted_laplacian(20, -1.0 + 1e-3);
  SparseCholesky chol;
  chol.analyze(A);
  EXPECT_EQ(chol.factorize(A), FactorizationStatus::kIndefinite);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(20);
  Eigen::VectorXd x;
  chol.solve(b, x);
  EXPECT_LT((A * x - b).norm(), 1e-9 * b.norm());
  Eigen::VectorXd xf;  // the preconditioner solve falls back to the exact LDLᵀ solve
  chol.solve_preconditioner(b, xf);
  EXPECT_EQ((xf - x).norm(), 0.0);
  EXPECT_THROW(chol.solve_preconditioner(Eigen::VectorXd::Ones(3), xf), std::invalid_argument);
  SparseCholeskyOptions strict;
  strict.allow_indefinite = false;
  SparseCholesky no_fallback(strict);
  no_fallback.analyze(A);
  EXPECT_EQ(no_fallback.factorize(A), FactorizationStatus::kFailed);
  EXPECT_THROW(no_fallback.solve(b, x), std::logic_error);
  EXPECT_EQ(to_string(FactorizationStatus::kIndefinite), "indefinite (LDL^T fallback)");
}

// The Kronecker product of a node matrix with a full 3 × 3 SPD block: the pattern of a finite element
// matrix with three DOFs per node. `pad` appends one decoupled DOF, which breaks the 3 × 3 structure.
Eigen::SparseMatrix<double> with_node_blocks(const Eigen::SparseMatrix<double>& nodes, bool pad = false) {
  Eigen::Matrix3d S;
  S << 2.0, 0.5, 0.3, 0.5, 2.0, 0.4, 0.3, 0.4, 2.0;
  const int n = 3 * static_cast<int>(nodes.rows()) + (pad ? 1 : 0);
  std::vector<Eigen::Triplet<double>> t;
  for (int col = 0; col < nodes.outerSize(); ++col) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(nodes, col); it; ++it) {
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) t.emplace_back(3 * it.row() + a, 3 * col + b, it.value() * S(a, b));
      }
    }
  }
  if (pad) t.emplace_back(n - 1, n - 1, 1.0);
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  return A;
}

// Matrices of 3 × 3 node blocks are ordered on their node graph: the factor is nearly as sparse as the
// one from ordering every DOF (the same matrix with one decoupled DOF appended, which is ordered DOF by
// DOF; 82 k against 79 k entries here, where the natural ordering would need about twice as many), it
// solves, and the LDLᵀ fallback uses the same ordering.
TEST(SparseCholesky, NodeBlockMatricesAreOrderedOnTheirNodeGraph) {
  const Eigen::SparseMatrix<double> A = with_node_blocks(grid_laplacian(7));
  const Eigen::SparseMatrix<double> padded = with_node_blocks(grid_laplacian(7), true);
  SparseCholesky by_node, by_dof;
  by_node.analyze(A);
  by_dof.analyze(padded);
  ASSERT_EQ(by_node.factorize(A), FactorizationStatus::kPositiveDefinite);
  ASSERT_EQ(by_dof.factorize(padded), FactorizationStatus::kPositiveDefinite);
  EXPECT_LE(by_node.factor_nonzeros(), 1.10 * static_cast<double>(by_dof.factor_nonzeros()))
      << "by node " << by_node.factor_nonzeros() << ", by DOF " << by_dof.factor_nonzeros();
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(A.rows(), -1.0, 2.0);
  Eigen::VectorXd x;
  by_node.solve(b, x);
  EXPECT_LT((A * x - b).norm(), 1e-12 * b.norm());

  // Eigenvalues of the 1D Laplacian lie in (0, 4) and those of the block in (1, 3): a shift of −1.5
  // gives an indefinite, nonsingular Kronecker product.
  const Eigen::SparseMatrix<double> indefinite = with_node_blocks(shifted_laplacian(20, -1.5));
  SparseCholesky chol;
  chol.analyze(indefinite);
  ASSERT_EQ(chol.factorize(indefinite), FactorizationStatus::kIndefinite);
  const Eigen::VectorXd c = Eigen::VectorXd::Ones(indefinite.rows());
  chol.solve(c, x);
  EXPECT_LT((indefinite * x - c).norm(), 1e-9 * c.norm());
}

TEST(SparseCholesky, MisuseThrows) {
  SparseCholesky chol;
  const Eigen::SparseMatrix<double> A = shifted_laplacian(5, 1.0);
  EXPECT_THROW(chol.factorize(A), std::logic_error);
  EXPECT_THROW(chol.analyze(Eigen::SparseMatrix<double>(3, 4)), std::invalid_argument);
  // A matrix of the analysed size but another pattern is refused, not factored with the old one.
  chol.analyze(A);
  Eigen::SparseMatrix<double> other = A;
  other.coeffRef(0, 4) = 0.1;
  other.coeffRef(4, 0) = 0.1;
  other.makeCompressed();
  EXPECT_THROW(chol.factorize(other), std::invalid_argument);
  EXPECT_EQ(chol.factorize(A), FactorizationStatus::kPositiveDefinite);
}

}  // namespace
}  // namespace glossa::fem

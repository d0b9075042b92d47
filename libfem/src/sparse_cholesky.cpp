#include "glossa/fem/sparse_cholesky.hpp"

#include <cholmod.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace glossa::fem {

bool SparseCholeskyOptions::is_valid(std::string* why) const {
  if (why != nullptr) why->clear();
  return true;
}

std::string to_string(FactorizationStatus status) {
  switch (status) {
    case FactorizationStatus::kNotFactored:
      return "not-factored";
    case FactorizationStatus::kPositiveDefinite:
      return "positive-definite (LL^T)";
    case FactorizationStatus::kIndefinite:
      return "indefinite (LDL^T fallback)";
    case FactorizationStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

namespace {

// A non-owning CHOLMOD view of an n × n compressed-column matrix (column pointers p, sorted row indices
// i, values x, or x = null for the pattern alone); stype = 1 reads the upper triangle only.
cholmod_sparse upper_view(int n, int* p, int* i, double* x) {
  cholmod_sparse s;
  std::memset(&s, 0, sizeof(s));
  s.nrow = static_cast<size_t>(n);
  s.ncol = static_cast<size_t>(n);
  s.nzmax = static_cast<size_t>(p[n]);
  s.p = p;
  s.i = i;
  s.x = x;
  s.stype = 1;
  s.itype = CHOLMOD_INT;
  s.xtype = x != nullptr ? CHOLMOD_REAL : CHOLMOD_PATTERN;
  s.dtype = CHOLMOD_DOUBLE;
  s.sorted = 1;
  s.packed = 1;
  return s;
}

// The lower triangle of a symmetric matrix (stype = −1), the form CHOLMOD's supernodal factorisation
// takes without copying when the factor is in the natural order.
cholmod_sparse lower_view(int n, int* p, int* i, double* x) {
  cholmod_sparse s = upper_view(n, p, i, x);
  s.stype = -1;
  return s;
}

cholmod_sparse view(const Eigen::SparseMatrix<double>& A) {
  return upper_view(static_cast<int>(A.cols()), const_cast<int*>(A.outerIndexPtr()),
                    const_cast<int*>(A.innerIndexPtr()), const_cast<double*>(A.valuePtr()));
}

cholmod_dense dense_view(const double* data, int rows, int cols) {
  cholmod_dense d;
  std::memset(&d, 0, sizeof(d));
  d.nrow = static_cast<size_t>(rows);
  d.ncol = static_cast<size_t>(cols);
  d.nzmax = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  d.d = static_cast<size_t>(rows);
  d.x = const_cast<double*>(data);
  d.xtype = CHOLMOD_REAL;
  d.dtype = CHOLMOD_DOUBLE;
  return d;
}

// The pattern of a finite element matrix with three DOFs per node is made of full 3 × 3 blocks, so its
// ordering can be computed on the node graph, which has a ninth of the entries and a third of the
// vertices, and expanded: a node's DOFs are indistinguishable to any fill-reducing ordering. Returns
// the upper triangle of the node graph (column pointers and row indices, rows sorted) when the upper
// triangle of A is exactly the expansion of one, and false otherwise.
bool node_graph(const Eigen::SparseMatrix<double>& A, std::vector<int>& colptr, std::vector<int>& rows) {
  constexpr int kBlock = 3;
  const int n = static_cast<int>(A.rows());
  if (n % kBlock != 0) return false;
  const int nodes = n / kBlock;
  colptr.assign(static_cast<size_t>(nodes) + 1, 0);
  rows.clear();
  std::vector<int> mark(static_cast<size_t>(nodes), -1);
  long upper = 0;     // upper-triangle entries of A
  long expanded = 0;  // upper-triangle entries of the expansion of the node graph
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  for (int node = 0; node < nodes; ++node) {
    const size_t first = rows.size();
    for (int c = kBlock * node; c < kBlock * (node + 1); ++c) {
      for (int k = outer[c]; k < outer[c + 1]; ++k) {
        const int r = inner[k];
        if (r > c) continue;
        ++upper;
        const int other = r / kBlock;
        if (mark[static_cast<size_t>(other)] == node) continue;
        mark[static_cast<size_t>(other)] = node;
        rows.push_back(other);
        expanded += other == node ? kBlock * (kBlock + 1) / 2 : kBlock * kBlock;
      }
    }
    std::sort(rows.begin() + static_cast<long>(first), rows.end());
    colptr[static_cast<size_t>(node) + 1] = static_cast<int>(rows.size());
  }
  return upper == expanded;
}

}  // namespace

struct SparseCholesky::Impl {
  // Two CHOLMOD contexts: supernodal LLᵀ and, analysed only when first needed, simplicial LDLᵀ.
  cholmod_common llt_common;
  cholmod_common ldlt_common;
  cholmod_factor* llt = nullptr;
  cholmod_factor* ldlt = nullptr;
  cholmod_dense* X = nullptr;
  cholmod_dense* Y = nullptr;
  cholmod_dense* E = nullptr;
  bool use_ldlt = false;
  // What CHOLMOD factors: tril(P A Pᵀ), with P the fill-reducing ordering of the analysis, kept here and
  // refilled from A's values at every factorisation, the factors being analysed for it in the natural
  // order. Given A and an ordering, cholmod_factorize would build that permuted copy itself at every
  // factorisation (1.2 MB on the tongue), in memory that the allocator hands back to the system and the
  // next factorisation touches afresh: on this project's 2-core virtual machine those page faults were
  // 4 of a refactorisation's 11 ms.
  std::vector<int> perm;       // row k of P A Pᵀ is row perm[k] of A
  std::vector<int> pa_p;       // tril(P A Pᵀ): column pointers,
  std::vector<int> pa_i;       // row indices (sorted in each column),
  std::vector<double> pa_x;    // values,
  std::vector<int> pa_source;  // taken from A: pa_x[k] = A.valuePtr()[pa_source[k]]
  long a_nonzeros = 0;         // entries of the analysed A
  Eigen::MatrixXd pb;          // right-hand sides in the order of P A Pᵀ

  // The pattern of tril(P A Pᵀ) for the ordering `perm`, from the upper triangle of A (the part that
  // is read), and the source of each value.
  void permute_pattern(const Eigen::SparseMatrix<double>& A) {
    const int n = static_cast<int>(A.cols());
    std::vector<int> inverse(static_cast<size_t>(n));
    for (int k = 0; k < n; ++k) inverse[static_cast<size_t>(perm[static_cast<size_t>(k)])] = k;
    const int* outer = A.outerIndexPtr();
    const int* inner = A.innerIndexPtr();
    // The (row, column) of entry q of A's upper triangle in tril(P A Pᵀ); false for the lower triangle.
    auto place = [&](int col, int q, int& pr, int& pc) {
      const int row = inner[q];
      if (row > col) return false;
      const int i = inverse[static_cast<size_t>(row)], j = inverse[static_cast<size_t>(col)];
      pr = std::max(i, j);
      pc = std::min(i, j);
      return true;
    };
    pa_p.assign(static_cast<size_t>(n) + 1, 0);
    int pr = 0, pc = 0;
    for (int col = 0; col < n; ++col)
      for (int q = outer[col]; q < outer[col + 1]; ++q)
        if (place(col, q, pr, pc)) ++pa_p[static_cast<size_t>(pc) + 1];
    for (int col = 0; col < n; ++col) pa_p[static_cast<size_t>(col) + 1] += pa_p[static_cast<size_t>(col)];
    std::vector<std::pair<int, int>> entries(static_cast<size_t>(pa_p[static_cast<size_t>(n)]));
    std::vector<int> next(pa_p.begin(), pa_p.end() - 1);
    for (int col = 0; col < n; ++col)
      for (int q = outer[col]; q < outer[col + 1]; ++q)
        if (place(col, q, pr, pc)) entries[static_cast<size_t>(next[static_cast<size_t>(pc)]++)] = {pr, q};
    pa_i.resize(entries.size());
    pa_source.resize(entries.size());
    for (int col = 0; col < n; ++col) {
      const auto begin = entries.begin() + pa_p[static_cast<size_t>(col)];
      const auto end = entries.begin() + pa_p[static_cast<size_t>(col) + 1];
      std::sort(begin, end);
      for (auto it = begin; it != end; ++it) {
        const auto k = static_cast<size_t>(it - entries.begin());
        pa_i[k] = it->first;
        pa_source[k] = it->second;
      }
    }
    pa_x.assign(entries.size(), 0.0);
    a_nonzeros = static_cast<long>(A.nonZeros());
  }

  cholmod_sparse permuted_view() {
    return lower_view(static_cast<int>(pa_p.size()) - 1, pa_p.data(), pa_i.data(), pa_x.data());
  }

  // x = A⁻¹ b for `cols` columns of n entries each (column-major), through the current factor of
  // P A Pᵀ: the columns are permuted in, solved and permuted back.
  void solve_columns(int n, int cols, const double* b, double* x) {
    pb.resize(n, cols);
    for (int j = 0; j < cols; ++j) {
      const double* bj = b + static_cast<size_t>(j) * static_cast<size_t>(n);
      for (int k = 0; k < n; ++k) pb(k, j) = bj[perm[static_cast<size_t>(k)]];
    }
    cholmod_dense bd = dense_view(pb.data(), n, cols);
    cholmod_dense* fresh = nullptr;
    const double* solution = nullptr;
    if (use_ldlt) {
      // The workspaces belong to the LLᵀ context; the fallback path gets a fresh solution.
      fresh = cholmod_solve(CHOLMOD_A, ldlt, &bd, &ldlt_common);
      if (fresh == nullptr) throw std::runtime_error("SparseCholesky::solve: CHOLMOD solve failed");
      solution = static_cast<const double*>(fresh->x);
    } else {
      if (!cholmod_solve2(CHOLMOD_A, llt, &bd, nullptr, &X, nullptr, &Y, &E, &llt_common)) {
        throw std::runtime_error("SparseCholesky::solve: CHOLMOD solve failed");
      }
      solution = static_cast<const double*>(X->x);
    }
    for (int j = 0; j < cols; ++j) {
      const double* sj = solution + static_cast<size_t>(j) * static_cast<size_t>(n);
      double* xj = x + static_cast<size_t>(j) * static_cast<size_t>(n);
      for (int k = 0; k < n; ++k) xj[perm[static_cast<size_t>(k)]] = sj[k];
    }
    cholmod_free_dense(&fresh, &ldlt_common);
  }
  // Single-precision copy of the supernodal LLᵀ values (solve_preconditioner), made lazily after each
  // factorisation, and its work vectors (permuted right-hand side, one supernode's off-diagonal rows).
  std::vector<float> xf;
  bool xf_current = false;
  std::vector<float> work, gather;

  explicit Impl(bool supernodal) {
    cholmod_start(&llt_common);
    cholmod_start(&ldlt_common);
    llt_common.print = 0;
    ldlt_common.print = 0;
    // Failure to factor is reported through the status; silence CHOLMOD's own stderr messages.
    llt_common.error_handler = nullptr;
    ldlt_common.error_handler = nullptr;
    llt_common.supernodal = supernodal ? CHOLMOD_SUPERNODAL : CHOLMOD_SIMPLICIAL;
    llt_common.final_ll = 1;
    ldlt_common.supernodal = CHOLMOD_SIMPLICIAL;
    ldlt_common.final_ll = 0;
    llt_common.quick_return_if_not_posdef = 1;
    // The analysis runs once per pattern, so try every ordering CHOLMOD has (AMD, METIS, nested
    // dissection, ...) and keep the one with the least fill: on the 946-node tongue nested dissection
    // needs 1.1e8 flops per factorisation against 2.4e8 for the default AMD choice. For matrices of
    // 3 × 3 node blocks the orderings are tried on the node graph instead (node_ordering).
    llt_common.nmethods = CHOLMOD_MAXMETHODS;
    ldlt_common.nmethods = CHOLMOD_MAXMETHODS;
  }
  ~Impl() {
    cholmod_free_factor(&llt, &llt_common);
    cholmod_free_dense(&X, &llt_common);
    cholmod_free_dense(&Y, &llt_common);
    cholmod_free_dense(&E, &llt_common);
    cholmod_free_factor(&ldlt, &ldlt_common);
    cholmod_finish(&llt_common);
    cholmod_finish(&ldlt_common);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
};

namespace {

// Serialises the OpenMP regions CHOLMOD opens on the calling thread while it lives: with
// max-active-levels 0 no parallel region is active, so `num_threads(4)` inside CHOLMOD runs on one
// thread. The ICV belongs to the calling thread's data environment, so other threads are unaffected.
class SerialOpenMpScope {
 public:
  explicit SerialOpenMpScope(bool enabled) {
#ifdef _OPENMP
    if (enabled) {
      saved_ = omp_get_max_active_levels();
      omp_set_max_active_levels(0);
    }
#else
    (void)enabled;
#endif
  }
  ~SerialOpenMpScope() {
#ifdef _OPENMP
    if (saved_ >= 0) omp_set_max_active_levels(saved_);
#endif
  }
  SerialOpenMpScope(const SerialOpenMpScope&) = delete;
  SerialOpenMpScope& operator=(const SerialOpenMpScope&) = delete;

 private:
  int saved_ = -1;
};

// The better of two orderings of the node graph of A expanded to its DOFs (node k's DOFs in
// consecutive positions), or empty when A's pattern is not made of 3 × 3 blocks: AMD, and CHOLMOD's
// nested dissection with leaves of at most 4 nodes and no constrained minimum degree on them. Of the
// nine methods CHOLMOD can try, that nested dissection has the least fill on the 946-node tongue
// (1.09e8 flops per factorisation; on the node graph METIS needs 6 % more, AMD 2.2 times as many), and
// AMD often wins on small meshes. The
// other seven would save at most 12 % of the flops on the meshes of our tests (on one of 578 nodes),
// and trying them is two thirds of the analysis: 11 ms for these two on the tongue, 29 ms for all nine
// (70 ms for all nine on the DOF graph).
std::vector<int> node_ordering(const Eigen::SparseMatrix<double>& A) {
  std::vector<int> colptr, rows;
  if (!node_graph(A, colptr, rows)) return {};
  const int nodes = static_cast<int>(colptr.size()) - 1;
  cholmod_sparse g = upper_view(nodes, colptr.data(), rows.data(), nullptr);
  cholmod_common c;
  cholmod_start(&c);
  c.print = 0;
  c.error_handler = nullptr;
  c.supernodal = CHOLMOD_SIMPLICIAL;  // only the ordering is wanted
  c.nmethods = 2;
  c.method[0].ordering = CHOLMOD_AMD;
  c.method[1].ordering = CHOLMOD_NESDIS;
  c.method[1].nd_small = 4;
  c.method[1].nd_camd = 0;
  cholmod_factor* L = cholmod_analyze(&g, &c);
  std::vector<int> perm;
  if (L != nullptr) {
    const int* node_perm = static_cast<const int*>(L->Perm);
    perm.resize(3 * static_cast<size_t>(nodes));
    for (int k = 0; k < nodes; ++k) {
      for (int d = 0; d < 3; ++d) perm[3 * static_cast<size_t>(k) + d] = 3 * node_perm[k] + d;
    }
  }
  cholmod_free_factor(&L, &c);
  cholmod_finish(&c);
  return perm;
}

// Symbolic analysis of s in its own (natural) order. CHOLMOD's postordering is off: it would turn the
// ordering into CHOLMOD_POSTORDERED, and the factorisation back into one that permutes its input.
cholmod_factor* analyze_natural(cholmod_sparse& s, cholmod_common& c) {
  const int nmethods = c.nmethods;
  const int ordering = c.method[0].ordering;
  const int postorder = c.postorder;
  c.nmethods = 1;
  c.method[0].ordering = CHOLMOD_NATURAL;
  c.postorder = 0;
  cholmod_factor* L = cholmod_analyze(&s, &c);
  c.nmethods = nmethods;
  c.method[0].ordering = ordering;
  c.postorder = postorder;
  if (L != nullptr && L->ordering != CHOLMOD_NATURAL) {
    cholmod_free_factor(&L, &c);
    throw std::logic_error("SparseCholesky: CHOLMOD did not keep the natural order of the permuted matrix");
  }
  return L;
}

}  // namespace

SparseCholesky::SparseCholesky(const SparseCholeskyOptions& options)
    : impl_(std::make_unique<Impl>(options.supernodal)), options_(options) {}
SparseCholesky::~SparseCholesky() = default;
SparseCholesky::SparseCholesky(SparseCholesky&&) noexcept = default;
SparseCholesky& SparseCholesky::operator=(SparseCholesky&&) noexcept = default;

bool SparseCholesky::analyzed() const { return impl_ && impl_->llt != nullptr; }

long SparseCholesky::factor_nonzeros() const {
  if (!impl_ || status_ == FactorizationStatus::kNotFactored || status_ == FactorizationStatus::kFailed) {
    return 0;
  }
  const cholmod_factor* L = impl_->use_ldlt ? impl_->ldlt : impl_->llt;
  if (L == nullptr) return 0;
  if (L->is_super) return static_cast<long>(L->xsize);
  return static_cast<long>(L->nzmax);
}

void SparseCholesky::analyze(const Eigen::SparseMatrix<double>& A) {
  if (A.rows() != A.cols() || A.rows() == 0) {
    throw std::invalid_argument("SparseCholesky::analyze: matrix must be square and non-empty, got " +
                                std::to_string(A.rows()) + " x " + std::to_string(A.cols()));
  }
  if (!A.isCompressed()) throw std::invalid_argument("SparseCholesky::analyze: matrix must be compressed");
  Impl& im = *impl_;
  cholmod_free_factor(&im.llt, &im.llt_common);
  cholmod_free_factor(&im.ldlt, &im.ldlt_common);
  auto failed = [&im]() {
    return std::runtime_error("SparseCholesky::analyze: CHOLMOD symbolic analysis failed (status " +
                              std::to_string(im.llt_common.status) + ")");
  };
  // The ordering, postordered: the node graph's (postordered on the nodes, which makes its expansion a
  // postorder of the DOFs), or else CHOLMOD's best. Then the factor of the matrix permuted by it,
  // analysed in that order.
  im.perm = node_ordering(A);
  if (im.perm.empty()) {
    cholmod_sparse s = view(A);
    cholmod_factor* ordered = cholmod_analyze(&s, &im.llt_common);
    if (ordered == nullptr) throw failed();
    const int* perm = static_cast<const int*>(ordered->Perm);
    im.perm.assign(perm, perm + A.rows());
    cholmod_free_factor(&ordered, &im.llt_common);
  }
  im.permute_pattern(A);
  cholmod_sparse permuted = im.permuted_view();
  im.llt = analyze_natural(permuted, im.llt_common);
  if (im.llt == nullptr) throw failed();
  rows_ = static_cast<int>(A.rows());
  status_ = FactorizationStatus::kNotFactored;
  im.use_ldlt = false;
}

FactorizationStatus SparseCholesky::factorize(const Eigen::SparseMatrix<double>& A) {
  Impl& im = *impl_;
  if (im.llt == nullptr) throw std::logic_error("SparseCholesky::factorize: analyze() was not called");
  if (A.rows() != rows_) {
    throw std::invalid_argument("SparseCholesky::factorize: matrix size differs from the analysed one");
  }
  if (!A.isCompressed() || static_cast<long>(A.nonZeros()) != im.a_nonzeros) {
    throw std::invalid_argument("SparseCholesky::factorize: the matrix has " + std::to_string(A.nonZeros()) +
                                " entries" + (A.isCompressed() ? "" : " and is not compressed") +
                                ", the analysed pattern " + std::to_string(im.a_nonzeros));
  }
  const SerialOpenMpScope serial(!options_.cholmod_openmp);
  const double* values = A.valuePtr();
  for (size_t k = 0; k < im.pa_x.size(); ++k) im.pa_x[k] = values[im.pa_source[k]];
  cholmod_sparse s = im.permuted_view();
  im.use_ldlt = false;
  im.xf_current = false;
  im.llt_common.status = CHOLMOD_OK;
  cholmod_factorize(&s, im.llt, &im.llt_common);
  if (im.llt_common.status == CHOLMOD_OK && im.llt->minor == im.llt->n) {
    status_ = FactorizationStatus::kPositiveDefinite;
    return status_;
  }
  if (!options_.allow_indefinite) {
    status_ = FactorizationStatus::kFailed;
    return status_;
  }
  if (im.ldlt == nullptr) {
    im.ldlt = analyze_natural(s, im.ldlt_common);
    if (im.ldlt == nullptr) {
      status_ = FactorizationStatus::kFailed;
      return status_;
    }
  }
  im.ldlt_common.status = CHOLMOD_OK;
  cholmod_factorize(&s, im.ldlt, &im.ldlt_common);
  if (im.ldlt_common.status == CHOLMOD_OK && im.ldlt->minor == im.ldlt->n) {
    im.use_ldlt = true;
    status_ = FactorizationStatus::kIndefinite;
  } else {
    status_ = FactorizationStatus::kFailed;
  }
  return status_;
}

void SparseCholesky::solve(const Eigen::MatrixXd& b, Eigen::MatrixXd& x) {
  if (status_ != FactorizationStatus::kPositiveDefinite && status_ != FactorizationStatus::kIndefinite) {
    throw std::logic_error("SparseCholesky::solve: no valid factorisation (status " + to_string(status_) +
                           ")");
  }
  if (b.rows() != rows_) throw std::invalid_argument("SparseCholesky::solve: right-hand side has wrong size");
  x.resize(b.rows(), b.cols());
  impl_->solve_columns(rows_, static_cast<int>(b.cols()), b.data(), x.data());
}

void SparseCholesky::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  if (status_ != FactorizationStatus::kPositiveDefinite && status_ != FactorizationStatus::kIndefinite) {
    throw std::logic_error("SparseCholesky::solve: no valid factorisation (status " + to_string(status_) +
                           ")");
  }
  if (b.rows() != rows_) throw std::invalid_argument("SparseCholesky::solve: right-hand side has wrong size");
  x.resize(b.rows());
  impl_->solve_columns(rows_, 1, b.data(), x.data());
}

void SparseCholesky::solve_preconditioner(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  Impl& im = *impl_;
  if (status_ != FactorizationStatus::kPositiveDefinite || !im.llt->is_super) {
    solve(b, x);
    return;
  }
  if (b.rows() != rows_) {
    throw std::invalid_argument("SparseCholesky::solve_preconditioner: right-hand side has wrong size");
  }
  const cholmod_factor* L = im.llt;
  const double* values = static_cast<const double*>(L->x);
  if (!im.xf_current) {
    im.xf.assign(values, values + L->xsize);
    im.xf_current = true;
  }
  // CHOLMOD's supernodal layout: supernode s holds columns super[s] .. super[s+1] − 1 as one dense
  // column-major block of nsrow rows (its row indices rows[pi[s]] ..; the first nscol are the columns
  // themselves) starting at values[px[s]]. P A Pᵀ = L Lᵀ with (P b)_k = b[perm[k]].
  const int* super = static_cast<const int*>(L->super);
  const int* pi = static_cast<const int*>(L->pi);
  const int* px = static_cast<const int*>(L->px);
  const int* row = static_cast<const int*>(L->s);
  const int* perm = im.perm.data();
  const int nsuper = static_cast<int>(L->nsuper);
  const int n = rows_;
  im.work.resize(static_cast<size_t>(n));
  if (im.gather.size() < static_cast<size_t>(n)) im.gather.resize(static_cast<size_t>(n));
  float* w = im.work.data();
  for (int k = 0; k < n; ++k) w[k] = static_cast<float>(b[perm[k]]);
  using Block = Eigen::Map<const Eigen::MatrixXf, 0, Eigen::OuterStride<>>;
  for (int sn = 0; sn < nsuper; ++sn) {  // L z = P b
    const int k1 = super[sn];
    const int nscol = super[sn + 1] - k1;
    const int nsrow = pi[sn + 1] - pi[sn];
    const Block block(im.xf.data() + px[sn], nsrow, nscol, Eigen::OuterStride<>(nsrow));
    Eigen::Map<Eigen::VectorXf> z(w + k1, nscol);
    block.topRows(nscol).triangularView<Eigen::Lower>().solveInPlace(z);
    const int off = nsrow - nscol;
    if (off == 0) continue;
    Eigen::Map<Eigen::VectorXf> g(im.gather.data(), off);
    g.noalias() = block.bottomRows(off) * z;
    const int* rows = row + pi[sn] + nscol;
    for (int r = 0; r < off; ++r) w[rows[r]] -= g[r];
  }
  for (int sn = nsuper - 1; sn >= 0; --sn) {  // Lᵀ y = z
    const int k1 = super[sn];
    const int nscol = super[sn + 1] - k1;
    const int nsrow = pi[sn + 1] - pi[sn];
    const Block block(im.xf.data() + px[sn], nsrow, nscol, Eigen::OuterStride<>(nsrow));
    Eigen::Map<Eigen::VectorXf> z(w + k1, nscol);
    const int off = nsrow - nscol;
    if (off > 0) {
      Eigen::Map<Eigen::VectorXf> g(im.gather.data(), off);
      const int* rows = row + pi[sn] + nscol;
      for (int r = 0; r < off; ++r) g[r] = w[rows[r]];
      z.noalias() -= block.bottomRows(off).transpose() * g;
    }
    block.topRows(nscol).triangularView<Eigen::Lower>().transpose().solveInPlace(z);
  }
  x.resize(n);
  for (int k = 0; k < n; ++k) x[perm[k]] = static_cast<double>(w[k]);
}

}  // namespace glossa::fem

#include "tangent_kernel.hpp"

namespace glossa::fem::detail {
namespace {

// The element tangent's contraction is most of a Mooney-Rivlin assembly, the rotation of K₀ most of a
// corotated one; the outer products are the volumetric terms. With the node index b innermost, every
// operation runs over 8 nodes at once: as vectors of W doubles (GCC vector extensions), 4 where the
// processor has AVX2 and FMA (x86-64-v3), 2 with baseline SSE2. Eigen is not used here, so no template
// of it is instantiated for two instruction sets.
static_assert(kLayoutNodes == 8);

// Vectors of W doubles, loaded and stored at any 8-byte boundary. (A vector_size that depends on a
// template parameter is not honoured by GCC 12, hence the specialisations.)
template <int W>
struct Vector;
template <>
struct Vector<2> {
  using type = double __attribute__((vector_size(16), aligned(8)));
};
template <>
struct Vector<4> {
  using type = double __attribute__((vector_size(32), aligned(8)));
};

// The rows of a 3 × 8 column-major matrix m as vectors over its columns: rows[r][h] holds m(r, b) for
// the columns b of vector h.
template <int W>
inline __attribute__((always_inline)) void rows_of(const double* __restrict m,
                                                   typename Vector<W>::type rows[3][8 / W]) {
  using Vec = typename Vector<W>::type;
  for (int r = 0; r < 3; ++r) {
    for (int h = 0; h < 8 / W; ++h) {
      double lanes[W];
      for (int s = 0; s < W; ++s) lanes[s] = m[r + 3 * (W * h + s)];
      __builtin_memcpy(&rows[r][h], lanes, sizeof(Vec));
    }
  }
}

template <int W>
inline __attribute__((always_inline)) void contract(const double* __restrict C, double w,
                                                    const double* __restrict g, double* __restrict kd) {
  using Vec = typename Vector<W>::type;
  static_assert(sizeof(Vec) == 8 * W);
  constexpr int H = 8 / W;  // vectors per run of 8 nodes
  Vec gt[3][H];             // gt[l][h] = g(l, b) for the nodes b of vector h
  rows_of<W>(g, gt);
  Vec U[3][9][H];  // U[c][m] = w Σ_l C(m, c + 3l) g(l, ·)
  for (int c = 0; c < 3; ++c) {
    for (int m = 0; m < 9; ++m) {
      const double c0 = w * C[m + 9 * c];
      const double c1 = w * C[m + 9 * (c + 3)];
      const double c2 = w * C[m + 9 * (c + 6)];
      for (int h = 0; h < H; ++h) U[c][m][h] = c0 * gt[0][h] + c1 * gt[1][h] + c2 * gt[2][h];
    }
  }
  for (int i = 0; i < 3; ++i) {
    for (int c = 0; c < 3; ++c) {
      for (int a = 0; a < 8; ++a) {
        const double g0 = g[3 * a];
        const double g1 = g[3 * a + 1];
        const double g2 = g[3 * a + 2];
        Vec* row = reinterpret_cast<Vec*>(kd + layout_index(a, i, 0, c));
        for (int h = 0; h < H; ++h) row[h] += g0 * U[c][i][h] + g1 * U[c][i + 3][h] + g2 * U[c][i + 6][h];
      }
    }
  }
}

// kd += s Rb K0 Rbᵀ with Rb = diag(R, …, R), both in the element layout: right-multiplying by Rbᵀ mixes
// the column index c of a block, left-multiplying by Rb its row index i, so both run over 8-vectors
// of b.
template <int W>
inline __attribute__((always_inline)) void rotate(const double* __restrict R, const double* __restrict K0,
                                                  double s, double* __restrict kd) {
  using Vec = typename Vector<W>::type;
  constexpr int H = 8 / W;
  for (int a = 0; a < 8; ++a) {
    Vec T[3][3][H];  // T[i][c] = Σ_k R(c, k) K0[a][i][k]: the rows of node a times Rbᵀ
    const Vec* k0 = reinterpret_cast<const Vec*>(K0 + layout_index(a, 0, 0, 0));
    for (int i = 0; i < 3; ++i) {
      for (int c = 0; c < 3; ++c) {
        for (int h = 0; h < H; ++h) {
          T[i][c][h] = R[c] * k0[(3 * i) * H + h] + R[c + 3] * k0[(3 * i + 1) * H + h] +
                       R[c + 6] * k0[(3 * i + 2) * H + h];
        }
      }
    }
    Vec* out = reinterpret_cast<Vec*>(kd + layout_index(a, 0, 0, 0));
    for (int i = 0; i < 3; ++i) {
      const double r0 = s * R[i];
      const double r1 = s * R[i + 3];
      const double r2 = s * R[i + 6];
      for (int c = 0; c < 3; ++c) {
        for (int h = 0; h < H; ++h)
          out[(3 * i + c) * H + h] += r0 * T[0][c][h] + r1 * T[1][c][h] + r2 * T[2][c][h];
      }
    }
  }
}

// kd += α u(i, a) v(c, b) (swapped: α u(c, a) v(i, b)), u and v 3 × 8 column-major.
template <int W>
inline __attribute__((always_inline)) void outer(const double* __restrict u, const double* __restrict v,
                                                 double alpha, bool swapped, double* __restrict kd) {
  using Vec = typename Vector<W>::type;
  constexpr int H = 8 / W;
  Vec vt[3][H];  // vt[c][h] = v(c, b) for the nodes b of vector h
  rows_of<W>(v, vt);
  for (int a = 0; a < 8; ++a) {
    for (int i = 0; i < 3; ++i) {
      for (int c = 0; c < 3; ++c) {
        const double ua = alpha * (swapped ? u[c + 3 * a] : u[i + 3 * a]);
        const Vec* vb = vt[swapped ? i : c];
        Vec* row = reinterpret_cast<Vec*>(kd + layout_index(a, i, 0, c));
        for (int h = 0; h < H; ++h) row[h] += ua * vb[h];
      }
    }
  }
}

// Two versions under one name (GCC's function multiversioning on x86-64 Linux): the calls below go
// through a resolver that picks the AVX2 one, once, where the processor has it. Other compilers and
// targets build the baseline one only.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define GLOSSA_MULTIVERSION 1
#endif

#ifdef GLOSSA_MULTIVERSION
__attribute__((target("arch=x86-64-v3"))) void contract_for_cpu(const double* C, double w, const double* g,
                                                                double* kd) {
  contract<4>(C, w, g, kd);
}
__attribute__((target("default")))
#endif
void contract_for_cpu(const double* C, double w, const double* g, double* kd) {
  contract<2>(C, w, g, kd);
}

#ifdef GLOSSA_MULTIVERSION
__attribute__((target("arch=x86-64-v3"))) void rotate_for_cpu(const double* R, const double* K0, double s,
                                                              double* kd) {
  rotate<4>(R, K0, s, kd);
}
__attribute__((target("default")))
#endif
void rotate_for_cpu(const double* R, const double* K0, double s, double* kd) {
  rotate<2>(R, K0, s, kd);
}

#ifdef GLOSSA_MULTIVERSION
__attribute__((target("arch=x86-64-v3"))) void outer_for_cpu(const double* u, const double* v, double alpha,
                                                             bool swapped, double* kd) {
  outer<4>(u, v, alpha, swapped, kd);
}
__attribute__((target("default")))
#endif
void outer_for_cpu(const double* u, const double* v, double alpha, bool swapped, double* kd) {
  outer<2>(u, v, alpha, swapped, kd);
}

}  // namespace

void add_point_tangent(const double* C, double w, const double* g, double* kd) {
  contract_for_cpu(C, w, g, kd);
}

void add_rotated_stiffness(const double* R, const double* K0, double s, double* kd) {
  rotate_for_cpu(R, K0, s, kd);
}

void add_outer_product(const double* u, const double* v, double alpha, bool swapped, double* kd) {
  outer_for_cpu(u, v, alpha, swapped, kd);
}

void add_point_tangent_baseline(const double* C, double w, const double* g, double* kd) {
  contract<2>(C, w, g, kd);
}

void add_rotated_stiffness_baseline(const double* R, const double* K0, double s, double* kd) {
  rotate<2>(R, K0, s, kd);
}

void add_outer_product_baseline(const double* u, const double* v, double alpha, bool swapped, double* kd) {
  outer<2>(u, v, alpha, swapped, kd);
}

}  // namespace glossa::fem::detail

#pragma once

// The innermost loops of the element tangents, on plain arrays so that they can be compiled for wider
// vector units than the rest of the library (see tangent_kernel.cpp). Element matrices of up to 8
// nodes are held in one layout: block (a, b), entry (i, c), i.e. K(3a + i, 3b + c), at
// kd[((a·3 + i)·3 + c)·8 + b], with the node index b fastest.

namespace glossa::fem::detail {

constexpr int kLayoutNodes = 8;                               // nodes of the largest element
constexpr int kLayoutSize = 9 * kLayoutNodes * kLayoutNodes;  // entries of an element matrix
// Where K(3a + i, 3b + c) of an element matrix is in the layout.
constexpr int layout_index(int a, int i, int b, int c) { return ((a * 3 + i) * 3 + c) * kLayoutNodes + b; }

// Adds one integration point's material tangent to an element's:
//   kd[((a·3 + i)·3 + c)·8 + b] += w Σ_jl g(j, a) C(i + 3j, c + 3l) g(l, b).
// C is the 9 × 9 tangent ∂P/∂F (column-major, index i + 3j for
// P_ij and F_ij), g the 3 × 8 reference gradients (column-major, zero beyond the element's nodes), w the
// point's weight. The node index b runs fastest: the loops are over 8-vectors whatever the element.
void add_point_tangent(const double* C, double w, const double* g, double* kd);

// Adds s Rb K0 Rbᵀ to kd (Rb = diag(R, …, R), R a 3 × 3 rotation, column-major), with K0 in kd's layout:
// the rotated rest stiffness of a corotated element.
void add_rotated_stiffness(const double* R, const double* K0, double s, double* kd);

// Adds α u(i, a) v(c, b) to K(3a + i, 3b + c) in kd, or α u(c, a) v(i, b) when swapped; u and v are 3 × 8
// (column-major, zero beyond the element's nodes).
void add_outer_product(const double* u, const double* v, double alpha, bool swapped, double* kd);

// The baseline (SSE2) versions of the three, which run on processors without AVX2: for the test that
// both versions give the same sums.
void add_point_tangent_baseline(const double* C, double w, const double* g, double* kd);
void add_rotated_stiffness_baseline(const double* R, const double* K0, double s, double* kd);
void add_outer_product_baseline(const double* u, const double* v, double alpha, bool swapped, double* kd);

}  // namespace glossa::fem::detail

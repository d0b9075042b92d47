#pragma once

// The innermost loop of the hyperelastic element tangent, on plain arrays so that it can be compiled
// for wider vector units than the rest of the library (see tangent_kernel.cpp).

namespace glossa::fem::detail {

// Adds one integration point's material tangent to an element's, for elements of up to 8 nodes:
//   kd[((a·3 + i)·3 + c)·8 + b] += w Σ_jl g(j, a) C(i + 3j, c + 3l) g(l, b),
// i.e. block (a, b) of K, entry (i, c). C is the 9 × 9 tangent ∂P/∂F (column-major, index i + 3j for
// P_ij and F_ij), g the 3 × 8 reference gradients (column-major, zero beyond the element's nodes), w the
// point's weight. The node index b runs fastest: the loops are over 8-vectors whatever the element.
void add_point_tangent(const double* C, double w, const double* g, double* kd);

// The baseline (SSE2) version of the same, which add_point_tangent runs on processors without AVX2:
// for the test that both versions give the same sums.
void add_point_tangent_baseline(const double* C, double w, const double* g, double* kd);

}  // namespace glossa::fem::detail

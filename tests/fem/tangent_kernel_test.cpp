// The element-tangent kernels (libfem/src/tangent_kernel.hpp, internal to the library) against plain
// sums, in both the version the processor runs and the baseline one.
#include "../../libfem/src/tangent_kernel.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

namespace {

using Kernel = void (*)(const double*, double, const double*, double*);

TEST(TangentKernel, BothVersionsEqualThePlainSum) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Kernel kernel :
       {&glossa::fem::detail::add_point_tangent, &glossa::fem::detail::add_point_tangent_baseline}) {
    for (int trial = 0; trial < 20; ++trial) {
      std::array<double, 81> C;
      std::array<double, 24> g;
      for (double& v : C) v = u(rng);
      for (double& v : g) v = u(rng);
      // Elements of fewer than 8 nodes have zero gradients beyond their nodes.
      const int nodes = trial % 2 == 0 ? 8 : 4;
      for (int b = nodes; b < 8; ++b) g[3 * b] = g[3 * b + 1] = g[3 * b + 2] = 0.0;
      const double w = 0.5 + u(rng) * 0.25;
      std::array<double, 576> kd;
      std::array<double, 576> expected;
      for (int r = 0; r < 576; ++r) kd[r] = expected[r] = u(rng);  // the kernel adds to what is there
      for (int a = 0; a < 8; ++a) {
        for (int b = 0; b < 8; ++b) {
          for (int i = 0; i < 3; ++i) {
            for (int c = 0; c < 3; ++c) {
              double sum = 0.0;
              for (int j = 0; j < 3; ++j) {
                for (int l = 0; l < 3; ++l)
                  sum += g[j + 3 * a] * C[(i + 3 * j) + 9 * (c + 3 * l)] * g[l + 3 * b];
              }
              expected[((a * 3 + i) * 3 + c) * 8 + b] += w * sum;
            }
          }
        }
      }
      kernel(C.data(), w, g.data(), kd.data());
      for (int r = 0; r < 576; ++r)
        ASSERT_NEAR(kd[r], expected[r], 1e-13) << "entry " << r << ", trial " << trial;
    }
  }
}

using RotationKernel = void (*)(const double*, const double*, double, double*);

TEST(TangentKernel, BothRotationVersionsEqualThePlainProduct) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto at = [](int a, int i, int b, int c) { return ((a * 3 + i) * 3 + c) * 8 + b; };
  for (RotationKernel kernel :
       {&glossa::fem::detail::add_rotated_stiffness, &glossa::fem::detail::add_rotated_stiffness_baseline}) {
    for (int trial = 0; trial < 20; ++trial) {
      // Any 3 × 3 matrix will do for the product; a rotation is what the library passes.
      std::array<double, 9> R;
      for (double& v : R) v = u(rng);
      std::array<double, 576> K0;
      for (double& v : K0) v = u(rng);
      const double s = 1.0 + 0.5 * u(rng);
      std::array<double, 576> kd;
      std::array<double, 576> expected;
      for (int r = 0; r < 576; ++r) kd[r] = expected[r] = u(rng);
      for (int a = 0; a < 8; ++a) {
        for (int b = 0; b < 8; ++b) {
          for (int i = 0; i < 3; ++i) {
            for (int c = 0; c < 3; ++c) {
              double sum = 0.0;  // (R K0_ab Rᵀ)(i, c) = Σ_jl R(i, j) K0_ab(j, l) R(c, l)
              for (int j = 0; j < 3; ++j) {
                for (int l = 0; l < 3; ++l) sum += R[i + 3 * j] * K0[at(a, j, b, l)] * R[c + 3 * l];
              }
              expected[at(a, i, b, c)] += s * sum;
            }
          }
        }
      }
      kernel(R.data(), K0.data(), s, kd.data());
      for (int r = 0; r < 576; ++r)
        ASSERT_NEAR(kd[r], expected[r], 1e-13) << "entry " << r << ", trial " << trial;
    }
  }
}

using OuterKernel = void (*)(const double*, const double*, double, bool, double*);

TEST(TangentKernel, BothOuterProductVersionsEqualThePlainProduct) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto at = [](int a, int i, int b, int c) { return ((a * 3 + i) * 3 + c) * 8 + b; };
  for (OuterKernel kernel :
       {&glossa::fem::detail::add_outer_product, &glossa::fem::detail::add_outer_product_baseline}) {
    for (int trial = 0; trial < 20; ++trial) {
      const bool swapped = trial % 2 == 1;
      std::array<double, 24> x, y;  // 3 × 8, column-major
      for (double& v : x) v = u(rng);
      for (double& v : y) v = u(rng);
      const double alpha = u(rng);
      std::array<double, 576> kd;
      std::array<double, 576> expected;
      for (int r = 0; r < 576; ++r) kd[r] = expected[r] = u(rng);
      for (int a = 0; a < 8; ++a) {
        for (int b = 0; b < 8; ++b) {
          for (int i = 0; i < 3; ++i) {
            for (int c = 0; c < 3; ++c) {
              expected[at(a, i, b, c)] +=
                  alpha * (swapped ? x[c + 3 * a] * y[i + 3 * b] : x[i + 3 * a] * y[c + 3 * b]);
            }
          }
        }
      }
      kernel(x.data(), y.data(), alpha, swapped, kd.data());
      for (int r = 0; r < 576; ++r)
        ASSERT_NEAR(kd[r], expected[r], 1e-14) << "entry " << r << ", trial " << trial;
    }
  }
}

}  // namespace

// The element-tangent kernels (libfem/src/tangent_kernel.hpp, internal to the library) against plain
// sums, in both the version the processor runs and the baseline one.
#include "../../libfem/src/tangent_kernel.hpp"

#include <gtest/gtest.h>

#include <array>
#include <random>

namespace {

namespace detail = glossa::fem::detail;
using Matrix = std::array<double, detail::kLayoutSize>;  // an element matrix in the kernels' layout
using detail::layout_index;

// Calls f(a, i, b, c) for every entry K(3a + i, 3b + c) of an element matrix.
template <class F>
void for_each_entry(F f) {
  for (int a = 0; a < 8; ++a) {
    for (int b = 0; b < 8; ++b) {
      for (int i = 0; i < 3; ++i) {
        for (int c = 0; c < 3; ++c) f(a, i, b, c);
      }
    }
  }
}

// Entries uniform in [-1, 1].
template <std::size_t N>
std::array<double, N> random_array(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::array<double, N> out;
  for (double& v : out) v = u(rng);
  return out;
}

void expect_equal(const Matrix& kd, const Matrix& expected, int trial) {
  for (int r = 0; r < detail::kLayoutSize; ++r)
    ASSERT_NEAR(kd[r], expected[r], 1e-13) << "entry " << r << ", trial " << trial;
}

TEST(TangentKernel, BothVersionsEqualThePlainSum) {
  std::mt19937 rng(7);
  for (auto kernel : {&detail::add_point_tangent, &detail::add_point_tangent_baseline}) {
    for (int trial = 0; trial < 20; ++trial) {
      const auto C = random_array<81>(rng);
      auto g = random_array<24>(rng);
      // Elements of fewer than 8 nodes have zero gradients beyond their nodes.
      const int nodes = trial % 2 == 0 ? 8 : 4;
      for (int b = nodes; b < 8; ++b) g[3 * b] = g[3 * b + 1] = g[3 * b + 2] = 0.0;
      const double w = 0.5 + 0.25 * random_array<1>(rng)[0];
      Matrix kd = random_array<detail::kLayoutSize>(rng);  // the kernel adds to what is there
      Matrix expected = kd;
      for_each_entry([&](int a, int i, int b, int c) {
        double sum = 0.0;  // Σ_jl g(j, a) C(i + 3j, c + 3l) g(l, b)
        for (int j = 0; j < 3; ++j) {
          for (int l = 0; l < 3; ++l) sum += g[j + 3 * a] * C[(i + 3 * j) + 9 * (c + 3 * l)] * g[l + 3 * b];
        }
        expected[layout_index(a, i, b, c)] += w * sum;
      });
      kernel(C.data(), w, g.data(), kd.data());
      expect_equal(kd, expected, trial);
    }
  }
}

TEST(TangentKernel, BothRotationVersionsEqualThePlainProduct) {
  std::mt19937 rng(11);
  for (auto kernel : {&detail::add_rotated_stiffness, &detail::add_rotated_stiffness_baseline}) {
    for (int trial = 0; trial < 20; ++trial) {
      // Any 3 × 3 matrix will do for the product; a rotation is what the library passes.
      const auto R = random_array<9>(rng);
      const Matrix K0 = random_array<detail::kLayoutSize>(rng);
      const double s = 1.0 + 0.5 * random_array<1>(rng)[0];
      Matrix kd = random_array<detail::kLayoutSize>(rng);
      Matrix expected = kd;
      for_each_entry([&](int a, int i, int b, int c) {
        double sum = 0.0;  // (R K0_ab Rᵀ)(i, c) = Σ_jl R(i, j) K0_ab(j, l) R(c, l)
        for (int j = 0; j < 3; ++j) {
          for (int l = 0; l < 3; ++l) sum += R[i + 3 * j] * K0[layout_index(a, j, b, l)] * R[c + 3 * l];
        }
        expected[layout_index(a, i, b, c)] += s * sum;
      });
      kernel(R.data(), K0.data(), s, kd.data());
      expect_equal(kd, expected, trial);
    }
  }
}

TEST(TangentKernel, BothOuterProductVersionsEqualThePlainProduct) {
  std::mt19937 rng(13);
  for (auto kernel : {&detail::add_outer_product, &detail::add_outer_product_baseline}) {
    for (int trial = 0; trial < 20; ++trial) {
      const bool swapped = trial % 2 == 1;
      const auto x = random_array<24>(rng);  // 3 × 8, column-major
      const auto y = random_array<24>(rng);
      const double alpha = random_array<1>(rng)[0];
      Matrix kd = random_array<detail::kLayoutSize>(rng);
      Matrix expected = kd;
      for_each_entry([&](int a, int i, int b, int c) {
        expected[layout_index(a, i, b, c)] +=
            alpha * (swapped ? x[c + 3 * a] * y[i + 3 * b] : x[i + 3 * a] * y[c + 3 * b]);
      });
      kernel(x.data(), y.data(), alpha, swapped, kd.data());
      expect_equal(kd, expected, trial);
    }
  }
}

}  // namespace

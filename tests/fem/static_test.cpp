#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "femcore_test_util.hpp"
#include "glossa/fem/materials.hpp"
#include "glossa/fem/model.hpp"
#include "glossa/fem/static_solver.hpp"

namespace glossa::fem {
namespace {

using testing::block_mesh;
using testing::nodes_where;

// MacNeal & Harder 1985 patch test (REFERENCES §3): the unit cube of 7 distorted hexahedra with the
// linear boundary displacement field reproduces the constant strain 1e-3 exactly.
TEST(PatchTest, SevenDistortedHexahedraAreExact) {
  const VolumeMesh mesh = testing::macneal_harder_patch();
  auto exact = [](const Eigen::Vector3d& p) {
    return Eigen::Vector3d(1e-3 * (2 * p.x() + p.y() + p.z()) / 2, 1e-3 * (p.x() + 2 * p.y() + p.z()) / 2,
                           1e-3 * (p.x() + p.y() + 2 * p.z()) / 2);
  };
  FemModel model(mesh, 1.0);
  model.add_material_layer(std::make_shared<LinearMaterial>(1e6, 0.25));
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d X = mesh.nodes.col(i);
    model.prescribe_node(i, [X, exact](double) -> Eigen::Vector3d { return X + exact(X); });
  }
  StaticSolver solver(model);
  const StaticSummary summary = solver.solve();
  ASSERT_TRUE(summary.success()) << summary.brief_report();
  for (int i = 8; i < 16; ++i) {
    const Eigen::Vector3d X = mesh.nodes.col(i);
    EXPECT_LT((model.positions().col(i) - X - exact(X)).norm(), 1e-14) << "inner node " << i;
  }
  for (int e = 0; e < mesh.element_count(); ++e) {
    for (int q = 0; q < model.element_point_count(e); ++q) {
      const Eigen::Matrix3d s = model.cauchy_stress(e, q, model.positions());
      // Linear material: P = σ; cauchy_stress divides by J and multiplies by Fᵀ, so compare with the
      // first-order values to 1e-3 relative (strains 1e-3).
      for (int d = 0; d < 3; ++d) EXPECT_NEAR(s(d, d), 2000.0, 2000.0 * 4e-3);
      EXPECT_NEAR(s(0, 1), 400.0, 400.0 * 4e-3);
      EXPECT_NEAR(s(1, 2), 400.0, 400.0 * 4e-3);
      EXPECT_NEAR(s(0, 2), 400.0, 400.0 * 4e-3);
    }
  }
  // The strain (sym F − I) is exactly 1e-3 / 5e-4 at every integration point.
  for (int e = 0; e < mesh.element_count(); ++e) {
    for (int q = 0; q < 8; ++q) {
      const Eigen::Matrix3d F = model.deformation_gradient(e, q, model.positions());
      const Eigen::Matrix3d eps = 0.5 * (F + F.transpose()) - Eigen::Matrix3d::Identity();
      EXPECT_NEAR(eps(0, 0), 1e-3, 1e-15);
      EXPECT_NEAR(eps(0, 1), 5e-4, 1e-15);
      EXPECT_NEAR(eps(2, 1), 5e-4, 1e-15);
    }
  }
}

// Consistent nodal loads of a uniform traction over a structured face: products of 1D trapezoid weights.
double trapezoid_weight(int i, int n) { return (i == 0 || i == n) ? 0.5 / n : 1.0 / n; }

// MacNeal-Harder straight cantilever (L = 6, 0.2 × 0.1, E = 1e7, ν = 0.3, unit tip load), clamped end.
double cantilever_tip(int nx, int ny, int nz, int load_axis) {
  const VolumeMesh mesh = block_mesh(nx, ny, nz, Eigen::Vector3d(6.0, 0.2, 0.1));
  FemModel model(mesh, 1.0);
  model.add_material_layer(std::make_shared<LinearMaterial>(1e7, 0.3));
  model.fix_nodes(nodes_where(mesh, 0, 0.0));
  for (int k = 0; k <= nz; ++k) {
    for (int j = 0; j <= ny; ++j) {
      model.external_forces()(load_axis, testing::block_node(nx, ny, nx, j, k)) =
          trapezoid_weight(j, ny) * trapezoid_weight(k, nz);
    }
  }
  StaticSolver solver(model);
  const StaticSummary s = solver.solve();
  EXPECT_TRUE(s.success()) << s.brief_report();
  double tip = 0.0;
  const auto tip_nodes = nodes_where(mesh, 0, 6.0);
  for (int i : tip_nodes) tip += model.positions()(load_axis, i) - mesh.nodes(load_axis, i);
  return tip / static_cast<double>(tip_nodes.size());
}

TEST(Cantilever, ConvergesWithRefinement) {
  const double extension = cantilever_tip(24, 2, 1, 0);
  EXPECT_NEAR(extension, 3.0e-5, 0.02 * 3.0e-5);
  double previous = 0.0;
  double previous_error = 1e30;
  const int levels[3][3] = {{12, 2, 1}, {24, 4, 2}, {48, 6, 3}};
  for (const auto& l : levels) {
    const double tip = cantilever_tip(l[0], l[1], l[2], 1);
    const double error = std::abs(tip - 0.1081) / 0.1081;
    std::printf("[ cantilever ] %dx%dx%d in-plane tip %.5f (error %.2f %%)\n", l[0], l[1], l[2], tip,
                100 * error);
    // Fully integrated hex8 shear-locks: the tip deflection grows monotonically towards Timoshenko.
    EXPECT_GT(tip, previous);
    EXPECT_LT(error, 0.6 * previous_error);
    previous = tip;
    previous_error = error;
  }
  EXPECT_LT(previous_error, 0.15);
}

// Cook's membrane (REFERENCES §3): trapezoid (0,0)-(48,44)-(48,60)-(0,44), extruded one element
// through a unit thickness with free faces (plane stress), left edge clamped, unit total shear on the
// right edge, E = 1, ν = 1/3; converged tip vertical displacement 23.96. Returns the load-weighted
// mean vertical displacement of the loaded edge (the compliance, which a conforming element
// approaches monotonically from below) and, through `corner`, the displacement of the top corner.
double cook_compliance(int n, double* corner) {
  VolumeMesh mesh = block_mesh(n, n, 1, Eigen::Vector3d(1.0, 1.0, 1.0));
  for (int i = 0; i < mesh.node_count(); ++i) {
    const double s = mesh.nodes(0, i);
    const double t = mesh.nodes(1, i);
    mesh.nodes(0, i) = 48.0 * s;
    mesh.nodes(1, i) = 44.0 * t * (1.0 - s) + s * (44.0 + 16.0 * t);
  }
  FemModel model(mesh, 1.0);
  model.add_material_layer(std::make_shared<LinearMaterial>(1.0, 1.0 / 3.0));
  model.fix_nodes(nodes_where(mesh, 0, 0.0));
  for (int k = 0; k <= 1; ++k) {
    for (int j = 0; j <= n; ++j)
      model.external_forces()(1, testing::block_node(n, n, n, j, k)) = 0.5 * trapezoid_weight(j, n);
  }
  StaticSolver solver(model);
  const StaticSummary s = solver.solve();
  EXPECT_TRUE(s.success()) << s.brief_report();
  const Eigen::Matrix3Xd u = model.positions() - mesh.nodes;
  *corner = 0.5 * (u(1, testing::block_node(n, n, n, n, 0)) + u(1, testing::block_node(n, n, n, n, 1)));
  return (model.external_forces().cwiseProduct(u)).sum();
}

TEST(CooksMembrane, ConvergesTowardsReference) {
  std::vector<double> c;
  for (int n : {4, 8, 16, 32}) {
    double corner = 0.0;
    c.push_back(cook_compliance(n, &corner));
    std::printf("[ cook ] %2dx%-2d loaded-edge mean %.4f, top corner %.4f (reference 23.96)\n", n, n,
                c.back(), corner);
    if (c.size() > 1) {
      EXPECT_GT(c.back(), c[c.size() - 2]);
    }
  }
  // Errors shrink geometrically; the Richardson extrapolation of the last three levels is the limit.
  const double e1 = c[2] - c[1];
  const double e2 = c[3] - c[2];
  EXPECT_LT(e2, 0.5 * e1);
  const double limit = c[3] + e2 * e2 / (e1 - e2);
  std::printf("[ cook ] extrapolated %.4f\n", limit);
  EXPECT_NEAR(limit, 23.96, 0.01 * 23.96);
  EXPECT_LT(23.96 - c[3], 0.01 * 23.96);
}

// A nearly incompressible block clamped at the bottom and sheared at the top: with one dilatation per
// element (Q1P0) the displacement hardly changes when κ/μ goes from 1e2 to 1e4; full integration
// locks (the displacement collapses as κ grows).
double sheared_block_displacement(double bulk_ratio, VolumeIntegration vi) {
  const int n = 4;
  const VolumeMesh mesh = block_mesh(n, n, n, Eigen::Vector3d(0.02, 0.02, 0.02));
  FemModel model(mesh, 1040.0);
  MooneyRivlinMaterial::Coefficients c;
  c.c10 = 1037.0;
  model.add_material_layer(std::make_shared<MooneyRivlinMaterial>(
      c, VolumetricLaw{VolumetricLaw::Kind::kQuadratic, bulk_ratio * 2 * c.c10}));
  model.set_volume_integration(vi);
  model.fix_nodes(nodes_where(mesh, 2, 0.0));
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      model.external_forces()(0, testing::block_node(n, n, i, j, n)) =
          1e-3 * trapezoid_weight(i, n) * trapezoid_weight(j, n);
    }
  }
  StaticSolver solver(model);
  const StaticSummary s = solver.solve();
  EXPECT_TRUE(s.success()) << s.brief_report();
  double u = 0.0;
  const auto top = nodes_where(mesh, 2, 0.02);
  for (int i : top) u += model.positions()(0, i) - mesh.nodes(0, i);
  return u / static_cast<double>(top.size());
}

TEST(Incompressibility, MeanDilatationDoesNotLock) {
  const double md_soft = sheared_block_displacement(1e2, VolumeIntegration::kMeanDilatation);
  const double md_hard = sheared_block_displacement(1e4, VolumeIntegration::kMeanDilatation);
  const double full_soft = sheared_block_displacement(1e2, VolumeIntegration::kFull);
  const double full_hard = sheared_block_displacement(1e4, VolumeIntegration::kFull);
  std::printf("[ locking ] top shear displacement [mm]: mean dilatation %.5f -> %.5f, full %.5f -> %.5f\n",
              1e3 * md_soft, 1e3 * md_hard, 1e3 * full_soft, 1e3 * full_hard);
  EXPECT_GT(md_hard / md_soft, 0.95);
  EXPECT_LT(full_hard / full_soft, 0.8);
  EXPECT_GT(md_hard, 1.8 * full_hard);
}

// Static equilibrium of a soft Mooney-Rivlin block (3 cm cube) sagging under gravity, with load stepping: the
// reactions at the clamped nodes balance the weight and the residual is at the tolerance.
TEST(StaticSolver, GravitySagBalancesReactions) {
  const VolumeMesh mesh = block_mesh(4, 3, 3, Eigen::Vector3d(0.03, 0.03, 0.03));
  FemModel model(mesh, 1040.0);
  model.add_material_layer(
      std::make_shared<MooneyRivlinMaterial>(MooneyRivlinMaterial::buchaillard_tongue(100.0)));
  model.set_gravity(Eigen::Vector3d(0.0, 0.0, -9.81));
  const auto clamped = nodes_where(mesh, 0, 0.0);
  model.fix_nodes(clamped);
  StaticSolverOptions options;
  options.load_steps = 4;
  StaticSolver solver(model, options);
  const StaticSummary s = solver.solve();
  ASSERT_TRUE(s.success()) << s.brief_report();
  EXPECT_EQ(s.increments, 4) << s.brief_report();
  EXPECT_LT(s.iterations, 40) << s.brief_report();
  EXPECT_DOUBLE_EQ(s.load_scale, 1.0);
  Evaluation ev;
  model.evaluate(model.positions(), model.velocities(), ev);
  Eigen::Vector3d reaction = Eigen::Vector3d::Zero();
  Eigen::Matrix3Xd free_force = ev.force;
  for (int i : clamped) {
    reaction -= ev.force.col(i);
    free_force.col(i).setZero();
  }
  const double weight = model.total_mass() * 9.81;
  EXPECT_LT(free_force.norm(), 1e-8 * weight);
  EXPECT_NEAR(reaction.z(), weight, 1e-8 * weight);
  EXPECT_NEAR(reaction.x(), 0.0, 1e-8 * weight);
  // A large sag: the free end drops by more than a millimetre and no element inverted.
  const int tip = testing::block_node(4, 3, 4, 1, 1);
  EXPECT_LT(model.positions()(2, tip) - mesh.nodes(2, tip), -5e-4);
  EXPECT_GT(model.min_det_f(model.positions()), 0.0);
  EXPECT_NE(s.brief_report().find("converged"), std::string::npos);
}

TEST(StaticSolver, UnconstrainedModelReportsSingularTangent) {
  const VolumeMesh mesh = block_mesh(2, 1, 1, Eigen::Vector3d(0.02, 0.01, 0.01));
  FemModel model(mesh, 1040.0);
  model.add_material_layer(std::make_shared<LinearMaterial>(6912.0, 0.3));
  model.external_forces()(0, 0) = 1e-3;
  StaticSolverOptions options;
  options.max_increment_cuts = 1;
  options.linear_solver.allow_indefinite = false;
  StaticSolver solver(model, options);
  const StaticSummary s = solver.solve();
  EXPECT_FALSE(s.success());
  EXPECT_NE(s.message.find("singular"), std::string::npos) << s.message;
}

TEST(StaticSolver, OptionsAreValidated) {
  StaticSolverOptions o;
  std::string why;
  EXPECT_TRUE(o.is_valid(&why));
  o.load_steps = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("load_steps"), std::string::npos);
  o = StaticSolverOptions{};
  o.line_search.shrink = 1.5;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("shrink"), std::string::npos);
  const VolumeMesh mesh = block_mesh(1, 1, 1, Eigen::Vector3d(0.01, 0.01, 0.01));
  FemModel model(mesh, 1000.0);
  EXPECT_THROW(StaticSolver(model, o), std::invalid_argument);
  EXPECT_EQ(StaticSummary{}.message, "solve was not called");
}

}  // namespace
}  // namespace glossa::fem

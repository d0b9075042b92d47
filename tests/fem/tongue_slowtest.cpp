// The benchmark tongue (946 nodes, 740 hex8, jaw and hyoid nodes fixed, gravity and 0.2 N on the dorsum,
// h = 0.01 s, 1 s): factor reuse with the CG tolerance of the fast configuration stays on the
// direct-solve trajectory, and the element-level corotated formulation follows the per-point corotated
// material. Needs ../shared/data/artisynth-tongue (skips otherwise).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

#include "glossa/fem/integrator.hpp"
#include "glossa/fem/materials.hpp"
#include "glossa/fem/mesh_io.hpp"
#include "glossa/fem/model.hpp"
#include "glossa_test_data.hpp"

namespace glossa::fem {
namespace {

enum class Tissue { kMooneyRivlin, kCorotatedPointwise, kCorotatedElement };

std::unique_ptr<FemModel> tongue(const std::filesystem::path& dir, Tissue tissue) {
  VolumeMesh mesh = read_ansys_mesh(dir / "tongue.node", dir / "tongue.elem");
  std::vector<int> fixed =
      read_node_indices(dir / "jawAttachments.txt", mesh, NodeNumbering::kZeroBasedIndices);
  for (int i : read_node_indices(dir / "hyoidAttachments.txt", mesh, NodeNumbering::kZeroBasedIndices)) {
    if (std::find(fixed.begin(), fixed.end(), i) == fixed.end()) fixed.push_back(i);
  }
  auto model = std::make_unique<FemModel>(mesh, 1040.0);
  if (tissue == Tissue::kMooneyRivlin) {
    model->add_material_layer(
        std::make_shared<MooneyRivlinMaterial>(MooneyRivlinMaterial::buchaillard_tongue(100.0)));
  } else {
    const int layer = model->add_material_layer(std::make_shared<CorotatedLinearMaterial>(6912.0, 0.49));
    if (tissue == Tissue::kCorotatedElement) {
      model->set_layer_formulation(layer, ElementFormulation::kCorotatedElement);
    }
  }
  model->set_gravity(Eigen::Vector3d(0.0, 0.0, -9.81));
  model->set_rayleigh_damping(40.0, 0.03);
  model->fix_nodes(fixed);
  const double zmin = mesh.nodes.row(2).minCoeff();
  const double zmax = mesh.nodes.row(2).maxCoeff();
  std::vector<int> dorsum;
  for (int i = 0; i < mesh.node_count(); ++i) {
    if (mesh.nodes(2, i) > zmax - 0.1 * (zmax - zmin) && model->node_constraint(i) == NodeConstraint::kFree) {
      dorsum.push_back(i);
    }
  }
  for (int i : dorsum) model->external_forces()(2, i) = -0.2 / static_cast<double>(dorsum.size());
  return model;
}

TEST(TongueFactorReuse, FastCgSettingsStayWithinAMicrometreOfDirectSolves) {
  GLOSSA_REQUIRE_DATA(dir, "artisynth-tongue");
  for (Tissue tissue : {Tissue::kMooneyRivlin, Tissue::kCorotatedElement}) {
    auto direct = tongue(dir, tissue);
    auto reused = tongue(dir, tissue);
    ImplicitIntegratorOptions lin;
    lin.newton = NewtonMode::kLinearized;
    ImplicitIntegratorOptions fast = lin;
    fast.max_factor_age = 100;
    fast.refactor_cg_budget = 12;
    fast.cg_tolerance = 1e-4;
    ImplicitIntegrator id(*direct, lin), ir(*reused, fast);
    StepSummary s;
    double diff = 0.0;
    int factorizations = 0, cg = 0;
    for (int step = 0; step < 100; ++step) {
      id.step(0.01, s);
      ASSERT_TRUE(s.success()) << s.brief_report();
      ir.step(0.01, s);
      ASSERT_TRUE(s.success()) << s.brief_report();
      factorizations += s.factorizations;
      cg += s.cg_iterations;
      diff = std::max(diff, (reused->positions() - direct->positions()).cwiseAbs().maxCoeff());
    }
    const double sag = (direct->mesh().nodes.row(2) - direct->positions().row(2)).maxCoeff();
    std::printf(
        "[ tongue ] %s: sag %.3f mm, max node distance from direct solves %.2e m, %d factorisations, "
        "%d CG iterations in 100 steps\n",
        tissue == Tissue::kMooneyRivlin ? "mooney-rivlin" : "corotated-element", 1e3 * sag, diff,
        factorizations, cg);
    EXPECT_GT(sag, 1e-3);
    EXPECT_LT(diff, 1e-6);
    EXPECT_LT(factorizations, 30);
  }
}

TEST(TongueCorotatedElement, FollowsThePerPointCorotatedMaterial) {
  GLOSSA_REQUIRE_DATA(dir, "artisynth-tongue");
  auto pointwise = tongue(dir, Tissue::kCorotatedPointwise);
  auto element = tongue(dir, Tissue::kCorotatedElement);
  ImplicitIntegratorOptions lin;
  lin.newton = NewtonMode::kLinearized;
  ImplicitIntegrator ip(*pointwise, lin), ie(*element, lin);
  StepSummary s;
  for (int step = 0; step < 100; ++step) {
    ip.step(0.01, s);
    ASSERT_TRUE(s.success()) << s.brief_report();
    ie.step(0.01, s);
    ASSERT_TRUE(s.success()) << s.brief_report();
  }
  const Eigen::Matrix3Xd& X = pointwise->mesh().nodes;
  const double sag_p = (X.row(2) - pointwise->positions().row(2)).maxCoeff();
  const double sag_e = (X.row(2) - element->positions().row(2)).maxCoeff();
  const double diff = (pointwise->positions() - element->positions()).cwiseAbs().maxCoeff();
  std::printf(
      "[ tongue ] corotated sag after 1 s: per point %.3f mm, per element %.3f mm, max node distance "
      "%.3f mm\n",
      1e3 * sag_p, 1e3 * sag_e, 1e3 * diff);
  EXPECT_NEAR(sag_e, sag_p, 0.02 * sag_p);
  EXPECT_LT(diff, 0.05 * sag_p);
}

}  // namespace
}  // namespace glossa::fem

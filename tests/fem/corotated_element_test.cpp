// ElementFormulation::kCorotatedElement: element-level stiffness warping f = −R K₀ (Rᵀx − X),
// K = R K₀ Rᵀ (Müller & Gross 2004). Checks: the rest stiffness is the linear-elastic tangent, the
// patch test (also under a large rotation), zero force under rigid motion, what of the warped tangent is
// exact (rigid configurations) and how fast it departs from −∂f/∂x with strain, and agreement with the
// per-integration-point CorotatedLinearMaterial for small strain.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <memory>

#include "femcore_test_util.hpp"
#include "glossa/fem/integrator.hpp"
#include "glossa/fem/materials.hpp"
#include "glossa/fem/model.hpp"
#include "glossa/fem/static_solver.hpp"

namespace glossa::fem {
namespace {

using testing::block_mesh;
using testing::distort;

constexpr double kYoung = 6912.0;
constexpr double kPoisson = 0.45;

std::unique_ptr<FemModel> corotated_model(const VolumeMesh& mesh, ElementFormulation formulation) {
  auto model = std::make_unique<FemModel>(mesh, 1040.0);
  const int layer = model->add_material_layer(
      std::make_shared<CorotatedLinearMaterial>(kYoung, kPoisson, CorotatedLinearMaterial::Tangent::kWarped));
  model->set_layer_formulation(layer, formulation);
  return model;
}

Eigen::Matrix3d rotation() {
  return Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -1.0, 0.6).normalized()).toRotationMatrix();
}

// A smooth non-uniform displacement field of amplitude `strain` (relative to the mesh size `size`).
Eigen::Matrix3Xd strained(const VolumeMesh& mesh, double strain, double size) {
  Eigen::Matrix3Xd x = mesh.nodes;
  for (int i = 0; i < mesh.node_count(); ++i) {
    const Eigen::Vector3d p = mesh.nodes.col(i) / size;
    x.col(i) +=
        strain * size *
        Eigen::Vector3d(std::sin(2.0 * p.y() + p.z()) + p.x(), std::cos(1.5 * p.x()) * p.z() - 0.5 * p.y(),
                        std::sin(p.x() + 2.5 * p.y()) * 0.8 + 0.3 * p.z());
  }
  return x;
}

Eigen::Map<const Eigen::VectorXd> flat(const Eigen::Matrix3Xd& m) { return {m.data(), m.size()}; }

// Max over DOFs of |K e_j − (−∂f/∂x_j)| by central differences, relative to max |K|.
double tangent_error(FemModel& model, const Eigen::Matrix3Xd& x) {
  Eigen::Matrix3Xd f, fp, fm;
  Eigen::SparseMatrix<double> K;
  model.elastic_forces(x, f, &K);
  const Eigen::MatrixXd Kd(K);
  const double h = 1e-8 * (x.cwiseAbs().maxCoeff() + 1e-3);
  double err = 0.0;
  for (int dof = 0; dof < model.dof_count(); ++dof) {
    Eigen::Matrix3Xd xp = x, xm = x;
    xp(dof % 3, dof / 3) += h;
    xm(dof % 3, dof / 3) -= h;
    model.elastic_forces(xp, fp, nullptr);
    model.elastic_forces(xm, fm, nullptr);
    const Eigen::VectorXd col = -(flat(fp) - flat(fm)) / (2.0 * h);
    err = std::max(err, (col - Kd.col(dof)).cwiseAbs().maxCoeff());
  }
  return err / Kd.cwiseAbs().maxCoeff();
}

TEST(CorotatedElement, RestStiffnessIsTheLinearElasticTangent) {
  VolumeMesh mesh = testing::mixed_mesh();
  FemModel linear(mesh, 1040.0);
  linear.add_material_layer(std::make_shared<LinearMaterial>(kYoung, kPoisson));
  auto element = corotated_model(mesh, ElementFormulation::kCorotatedElement);
  Eigen::Matrix3Xd f;
  Eigen::SparseMatrix<double> K_lin, K_el;
  linear.elastic_forces(mesh.nodes, f, &K_lin);
  element->elastic_forces(mesh.nodes, f, &K_el);
  const Eigen::MatrixXd a(K_lin), b(K_el);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-12 * a.cwiseAbs().maxCoeff());
  EXPECT_LT((b - b.transpose()).cwiseAbs().maxCoeff(), 1e-12 * b.cwiseAbs().maxCoeff());
  // For a symmetric (rotation-free) deformation gradient R = I and the force is the linear one exactly.
  Eigen::Matrix3d E;
  E << 2e-3, 5e-4, -1e-3, 5e-4, -1e-3, 7e-4, -1e-3, 7e-4, 3e-3;
  const Eigen::Matrix3Xd x = mesh.nodes + E * mesh.nodes;
  Eigen::Matrix3Xd f_lin, f_el;
  const double e_lin = linear.elastic_forces(x, f_lin, nullptr);
  const double e_el = element->elastic_forces(x, f_el, nullptr);
  EXPECT_LT((f_lin - f_el).cwiseAbs().maxCoeff(), 1e-10 * f_lin.cwiseAbs().maxCoeff());
  EXPECT_NEAR(e_el, e_lin, 1e-10 * e_lin);
  EXPECT_LT((element->element_rotation(0, x) - Eigen::Matrix3d::Identity()).norm(), 1e-14);
}

// MacNeal-Harder patch (7 distorted hexahedra) with the linear boundary field, unrotated and under a
// rotation of 63°: the interior nodes reproduce the field exactly in both cases.
TEST(CorotatedElement, PatchTestIsExactAlsoUnderLargeRotation) {
  const VolumeMesh mesh = testing::macneal_harder_patch();
  Eigen::Matrix3d G;
  G << 2, 1, 1, 1, 2, 1, 1, 1, 2;
  G *= 0.5e-3;
  for (const Eigen::Matrix3d& Q : {Eigen::Matrix3d(Eigen::Matrix3d::Identity()), rotation()}) {
    auto model = corotated_model(mesh, ElementFormulation::kCorotatedElement);
    auto exact = [&](const Eigen::Vector3d& X) -> Eigen::Vector3d { return Q * (X + G * X); };
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d X = mesh.nodes.col(i);
      model->prescribe_node(i, [X, exact](double) { return exact(X); });
    }
    StaticSolverOptions options;
    options.relative_tolerance = 1e-12;
    options.max_iterations = 50;
    StaticSolver solver(*model, options);
    const StaticSummary summary = solver.solve();
    ASSERT_TRUE(summary.success()) << summary.brief_report();
    for (int i = 8; i < 16; ++i) {
      const Eigen::Vector3d X = mesh.nodes.col(i);
      EXPECT_LT((model->positions().col(i) - exact(X)).norm(), 1e-13) << "inner node " << i;
    }
    // Cauchy stress = Q σ₀ Qᵀ F-corrected: σ₀ of the strain G for every element and point.
    const LameParameters lame = LameParameters::from_young_poisson(kYoung, kPoisson);
    const Eigen::Matrix3d s0 = 2.0 * lame.mu * G + lame.lambda * G.trace() * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d F = Q * (Eigen::Matrix3d::Identity() + G);
    const Eigen::Matrix3d sigma = Q * s0 * F.transpose() / F.determinant();
    for (int e = 0; e < mesh.element_count(); ++e) {
      EXPECT_LT((model->cauchy_stress(e, 3, model->positions()) - sigma).norm(), 1e-9 * sigma.norm());
    }
  }
}

TEST(CorotatedElement, RigidMotionGivesZeroForceAndExactTangent) {
  VolumeMesh mesh = block_mesh(2, 2, 1, Eigen::Vector3d(0.02, 0.03, 0.015));
  distort(mesh, 1e-3);
  auto model = corotated_model(mesh, ElementFormulation::kCorotatedElement);
  const Eigen::Matrix3Xd x = (rotation() * mesh.nodes).colwise() + Eigen::Vector3d(0.1, -0.2, 0.05);
  Eigen::Matrix3Xd f;
  const double energy = model->elastic_forces(x, f, nullptr);
  const double scale = kYoung * 0.01 * 1e-4;  // force of a 1 % strain on a 1 cm² face
  EXPECT_LT(f.cwiseAbs().maxCoeff(), 1e-10 * scale);
  EXPECT_NEAR(energy, 0.0, 1e-15);
  EXPECT_LT((model->element_rotation(1, x) - rotation()).norm(), 1e-13);
  // At a rigid configuration the ignored ∂R/∂x term multiplies K₀u' = 0: K = R K₀ Rᵀ is exact.
  const double err = tangent_error(*model, x);
  std::printf("[ corot ] warped tangent error at a rigid configuration: %.2e\n", err);
  EXPECT_LT(err, 1e-6);
}

// Away from rigid configurations the warped tangent differs from −∂f/∂x by a term proportional to the
// strain (the ∂R/∂x term): the relative error halves with the strain.
TEST(CorotatedElement, WarpedTangentErrorIsFirstOrderInStrain) {
  VolumeMesh mesh = block_mesh(2, 1, 1, Eigen::Vector3d(0.02, 0.01, 0.01));
  distort(mesh, 5e-4);
  auto model = corotated_model(mesh, ElementFormulation::kCorotatedElement);
  double previous = 0.0;
  for (double strain : {2e-2, 1e-2, 5e-3}) {
    const Eigen::Matrix3Xd x = rotation() * strained(mesh, strain, 0.01);
    const double err = tangent_error(*model, x);
    std::printf("[ corot ] strain %.0e: warped tangent relative error %.3e\n", strain, err);
    EXPECT_LT(err, 2.0 * strain);
    if (previous > 0.0) {
      EXPECT_GT(err / previous, 0.4);
      EXPECT_LT(err / previous, 0.6);
    }
    previous = err;
  }
}

// For small strain under a large rotation the element formulation and the per-point corotated material
// give the same forces to first order in the strain.
TEST(CorotatedElement, AgreesWithPointwiseCorotatedForSmallStrain) {
  VolumeMesh mesh = block_mesh(3, 2, 2, Eigen::Vector3d(0.03, 0.02, 0.02));
  distort(mesh, 1e-3);
  auto element = corotated_model(mesh, ElementFormulation::kCorotatedElement);
  auto pointwise = corotated_model(mesh, ElementFormulation::kPointwise);
  double previous = 0.0;
  for (double strain : {4e-3, 2e-3, 1e-3}) {
    const Eigen::Matrix3Xd x = rotation() * strained(mesh, strain, 0.01);
    Eigen::Matrix3Xd fe, fp;
    element->elastic_forces(x, fe, nullptr);
    pointwise->elastic_forces(x, fp, nullptr);
    const double rel = (fe - fp).norm() / fp.norm();
    std::printf("[ corot ] strain %.0e: |f_element - f_pointwise| / |f| = %.3e\n", strain, rel);
    EXPECT_LT(rel, 2.0 * strain);
    if (previous > 0.0) {
      EXPECT_LT(rel / previous, 0.6);
    }
    previous = rel;
  }
}

// Stiffening scales the element response; a second corotated layer on the same elements adds; the layer
// force of one layer is that layer alone.
TEST(CorotatedElement, StiffeningAndLayersCombine) {
  VolumeMesh mesh = block_mesh(2, 1, 1, Eigen::Vector3d(0.02, 0.01, 0.01));
  FemModel one(mesh, 1040.0), two(mesh, 1040.0);
  auto material = std::make_shared<CorotatedLinearMaterial>(kYoung, kPoisson);
  one.set_layer_formulation(one.add_material_layer(material), ElementFormulation::kCorotatedElement);
  one.set_element_stiffening(0, 2.0);
  one.set_element_stiffening(1, 3.0);
  for (int l = 0; l < 2; ++l) {
    two.set_layer_formulation(two.add_material_layer(material), ElementFormulation::kCorotatedElement);
  }
  two.set_element_stiffening(1, 1.5);
  const Eigen::Matrix3Xd x = rotation() * strained(mesh, 1e-2, 0.01);
  Eigen::Matrix3Xd f1, f2, fl;
  Eigen::SparseMatrix<double> K1, K2;
  const double e1 = one.elastic_forces(x, f1, &K1);
  const double e2 = two.elastic_forces(x, f2, &K2);
  EXPECT_LT((f1 - f2).cwiseAbs().maxCoeff(), 1e-12 * f1.cwiseAbs().maxCoeff());
  EXPECT_NEAR(e1, e2, 1e-12 * e1);
  EXPECT_LT((Eigen::MatrixXd(K1) - Eigen::MatrixXd(K2)).cwiseAbs().maxCoeff(),
            1e-9 * K1.coeffs().cwiseAbs().maxCoeff());
  two.layer_forces(0, x, fl);
  EXPECT_LT((2.0 * fl - f2).cwiseAbs().maxCoeff(), 1e-12 * f2.cwiseAbs().maxCoeff());
}

TEST(CorotatedElement, OnlyForCorotatedLayers) {
  VolumeMesh mesh = block_mesh(1, 1, 1, Eigen::Vector3d(0.01, 0.01, 0.01));
  FemModel model(mesh, 1040.0);
  const int layer =
      model.add_material_layer(std::make_shared<NeoHookeanMaterial>(kYoung, kPoisson), {}, {}, "passive");
  try {
    model.set_layer_formulation(layer, ElementFormulation::kCorotatedElement);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("passive"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("neo-hookean"), std::string::npos) << e.what();
  }
  EXPECT_THROW(model.set_layer_formulation(3, ElementFormulation::kPointwise), std::out_of_range);
  EXPECT_EQ(model.layer_formulation(layer), ElementFormulation::kPointwise);
  EXPECT_EQ(to_string(ElementFormulation::kCorotatedElement), "corotated-element");
  EXPECT_EQ(to_string(ElementFormulation::kPointwise), "pointwise");
}

// A tongue-sized cantilever sagging under gravity for 0.3 s: the element formulation follows the
// per-point corotated material (strains of a few per cent) within 2 % of the sag.
TEST(CorotatedElement, DynamicSagFollowsPointwiseCorotated) {
  const VolumeMesh mesh = block_mesh(4, 2, 2, Eigen::Vector3d(0.06, 0.02, 0.02));
  auto element = corotated_model(mesh, ElementFormulation::kCorotatedElement);
  auto pointwise = corotated_model(mesh, ElementFormulation::kPointwise);
  ImplicitIntegratorOptions options;
  options.newton = NewtonMode::kLinearized;
  double sag_e = 0.0, sag_p = 0.0, diff = 0.0;
  for (FemModel* m : {element.get(), pointwise.get()}) {
    m->set_gravity(Eigen::Vector3d(0.0, 0.0, -9.81));
    m->set_rayleigh_damping(40.0, 0.03);
    m->fix_nodes(testing::nodes_where(mesh, 0, 0.0));
  }
  ImplicitIntegrator ie(*element, options), ip(*pointwise, options);
  StepSummary s;
  for (int step = 0; step < 30; ++step) {
    ie.step(0.01, s);
    ASSERT_TRUE(s.success()) << s.brief_report();
    ip.step(0.01, s);
    ASSERT_TRUE(s.success()) << s.brief_report();
  }
  sag_e = (mesh.nodes.row(2) - element->positions().row(2)).maxCoeff();
  sag_p = (mesh.nodes.row(2) - pointwise->positions().row(2)).maxCoeff();
  diff = (element->positions() - pointwise->positions()).cwiseAbs().maxCoeff();
  std::printf("[ corot ] sag element %.4f mm, pointwise %.4f mm, max node difference %.2e m\n", 1e3 * sag_e,
              1e3 * sag_p, diff);
  EXPECT_GT(sag_p, 1e-3);
  EXPECT_LT(diff, 0.02 * sag_p);
}

}  // namespace
}  // namespace glossa::fem

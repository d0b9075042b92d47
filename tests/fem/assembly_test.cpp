// The parallel assembly (elements computed in parallel, then every node gathers its own columns of K and
// its force from the elements around it) on a mesh large enough for the parallel path: a lost or doubled
// contribution would break f = −∂E/∂x, K = −∂f/∂x or the additivity of layers.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <memory>
#include <vector>

#include "femcore_test_util.hpp"
#include "glossa/fem/materials.hpp"
#include "glossa/fem/model.hpp"

namespace glossa::fem {
namespace {

TEST(Assembly, ParallelGatherIsConsistentAndAdditive) {
  VolumeMesh mesh = testing::block_mesh(8, 6, 4, Eigen::Vector3d(0.04, 0.03, 0.02));  // 192 elements
  testing::distort(mesh, 5e-4);
  auto mr = std::make_shared<MooneyRivlinMaterial>(MooneyRivlinMaterial::buchaillard_tongue(100.0));
  auto corot = std::make_shared<CorotatedLinearMaterial>(5000.0, 0.4);
  Eigen::Matrix3Xd x = mesh.nodes;
  for (int i = 0; i < mesh.node_count(); ++i) {
    const Eigen::Vector3d p = mesh.nodes.col(i);
    x.col(i) += Eigen::Vector3d(0.05 * p.y() * p.z() / 0.02, -0.1 * p.x() + 0.001 * std::sin(900 * p.z()),
                                0.08 * p.x() * p.y() / 0.03);
  }
  Eigen::Matrix3Xd dir(3, mesh.node_count());
  for (int i = 0; i < mesh.node_count(); ++i) dir.col(i) << std::sin(i), std::cos(2.0 * i), std::sin(0.5 * i);
  const Eigen::Map<const Eigen::VectorXd> d(dir.data(), dir.size());

  // Mooney-Rivlin with mean dilatation: directional differences of energy and force.
  FemModel model(mesh, 1040.0);
  model.add_material_layer(mr);
  Eigen::Matrix3Xd f, fp, fn;
  Eigen::SparseMatrix<double> K;
  model.elastic_forces(x, f, &K);
  const double h = 1e-7;
  const double ep = model.elastic_forces(x + h * dir, fp, nullptr);
  const double en = model.elastic_forces(x - h * dir, fn, nullptr);
  const Eigen::Map<const Eigen::VectorXd> fv(f.data(), f.size());
  EXPECT_NEAR(-(ep - en) / (2.0 * h), fv.dot(d), 1e-6 * std::abs(fv.dot(d)));
  const Eigen::Matrix3Xd df = -(fp - fn) / (2.0 * h);
  const Eigen::VectorXd Kv = K * d;
  EXPECT_LT((Kv - Eigen::Map<const Eigen::VectorXd>(df.data(), df.size())).norm(), 1e-6 * Kv.norm());
  const Eigen::MatrixXd Kd(K);
  EXPECT_LT((Kd - Kd.transpose()).cwiseAbs().maxCoeff(), 1e-12 * Kd.cwiseAbs().maxCoeff());

  // Both formulations, whole-mesh layers vs eight interleaved partial layers (a different split of the
  // work per element): forces, energies and tangents agree.
  FemModel whole(mesh, 1040.0), parts(mesh, 1040.0);
  whole.add_material_layer(mr);
  whole.set_layer_formulation(whole.add_material_layer(corot), ElementFormulation::kCorotatedElement);
  for (int j = 0; j < 8; ++j) {
    std::vector<int> elements;
    for (int e = j; e < mesh.element_count(); e += 8) elements.push_back(e);
    parts.add_material_layer(mr, elements);
    parts.set_layer_formulation(parts.add_material_layer(corot, elements),
                                ElementFormulation::kCorotatedElement);
  }
  Eigen::Matrix3Xd fw, fparts, fl, fsum = Eigen::Matrix3Xd::Zero(3, mesh.node_count());
  Eigen::SparseMatrix<double> Kw, Kparts;
  const double ew = whole.elastic_forces(x, fw, &Kw);
  const double eparts = parts.elastic_forces(x, fparts, &Kparts);
  for (int l = 0; l < parts.layer_count(); ++l) {
    parts.layer_forces(l, x, fl);
    fsum += fl;
  }
  const double scale = fw.cwiseAbs().maxCoeff();
  EXPECT_GT(scale, 1e-3);
  EXPECT_LT((fw - fparts).cwiseAbs().maxCoeff(), 1e-12 * scale);
  EXPECT_LT((fw - fsum).cwiseAbs().maxCoeff(), 1e-12 * scale);
  EXPECT_NEAR(ew, eparts, 1e-12 * ew);
  EXPECT_LT((Kw.coeffs() - Kparts.coeffs()).cwiseAbs().maxCoeff(), 1e-12 * Kw.coeffs().cwiseAbs().maxCoeff());
}

}  // namespace
}  // namespace glossa::fem

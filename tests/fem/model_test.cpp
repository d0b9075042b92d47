#include "glossa/fem/model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <memory>

#include "femcore_test_util.hpp"
#include "glossa/fem/element.hpp"
#include "glossa/fem/materials.hpp"

namespace glossa::fem {
namespace {

using testing::AnchorSprings;
using testing::block_mesh;
using testing::distort;
using testing::mixed_mesh;

TEST(Element, ShapeFunctionsPartitionUnityAndDerivativesMatchFiniteDifferences) {
  for (ElementType type :
       {ElementType::kHex8, ElementType::kTet4, ElementType::kWedge6, ElementType::kPyramid5}) {
    const Eigen::Vector3d xi(0.21, 0.17, -0.33);
    Eigen::VectorXd N, Np, Nm;
    Eigen::Matrix3Xd dN, tmp;
    shape_functions(type, xi, N, dN);
    EXPECT_NEAR(N.sum(), 1.0, 1e-14) << to_string(type);
    for (int d = 0; d < 3; ++d) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e(d) = 1e-6;
      shape_functions(type, xi + e, Np, tmp);
      shape_functions(type, xi - e, Nm, tmp);
      EXPECT_LT(((Np - Nm) / 2e-6 - dN.row(d).transpose()).norm(), 1e-9) << to_string(type);
    }
    // Interpolation property at the parent nodes.
    const Eigen::Matrix3Xd P = parent_nodes(type);
    for (int a = 0; a < P.cols(); ++a) {
      shape_functions(type, P.col(a), N, dN);
      EXPECT_NEAR(N(a), 1.0, 1e-14) << to_string(type) << " node " << a;
    }
  }
}

// Element volumes from the quadrature equal the exact volumes of fem-mesh's signed_volume.
TEST(FemModel, QuadratureIntegratesElementVolumes) {
  VolumeMesh mesh = mixed_mesh();
  FemModel model(mesh, 1000.0);
  for (int e = 0; e < mesh.element_count(); ++e) {
    EXPECT_NEAR(model.element_volume(e), element_volume(mesh, e), 1e-12 * element_volume(mesh, e))
        << to_string(mesh.elements[e].type);
  }
}

// Total mass ρV and gravity force m g for both mass forms; 1ᵀM1 per direction is the mass.
TEST(FemModel, MassAndGravityAreConsistent) {
  VolumeMesh mesh = block_mesh(3, 2, 2, Eigen::Vector3d(0.03, 0.02, 0.02));
  distort(mesh, 5e-4);
  for (MassForm form : {MassForm::kLumped, MassForm::kConsistent}) {
    FemModel model(mesh, 1040.0);
    model.set_mass_form(form);
    model.set_gravity(Eigen::Vector3d(0.0, 0.0, -9.81));
    const double mass = 1040.0 * total_volume(mesh);
    EXPECT_NEAR(model.total_mass(), mass, 1e-12 * mass);
    const auto& M = model.mass_matrix();
    Eigen::VectorXd ones_x = Eigen::VectorXd::Zero(model.dof_count());
    for (int i = 0; i < model.node_count(); ++i) ones_x(3 * i) = 1.0;
    EXPECT_NEAR(ones_x.dot(M * ones_x), mass, 1e-12 * mass) << to_string(form);
    Eigen::Matrix3Xd f;
    model.applied_loads(1.0, f);
    EXPECT_LT((f.rowwise().sum() - Eigen::Vector3d(0, 0, -9.81 * mass)).norm(), 1e-12 * mass * 9.81);
    // Kinetic energy of a uniform translation is ½ m |v|².
    Eigen::Matrix3Xd v = Eigen::Vector3d(0.1, -0.2, 0.3).replicate(1, model.node_count());
    EXPECT_NEAR(model.kinetic_energy(v), 0.5 * mass * 0.14, 1e-12 * mass);
    if (form == MassForm::kLumped) {
      // Lumped: diagonal only.
      for (int col = 0; col < M.outerSize(); ++col) {
        for (Eigen::SparseMatrix<double>::InnerIterator it(M, col); it; ++it) {
          if (it.row() != col) {
            EXPECT_EQ(it.value(), 0.0);
          }
        }
      }
    }
  }
}

std::vector<std::pair<std::string, std::shared_ptr<const Material>>> nonlinear_materials() {
  MooneyRivlinMaterial::Coefficients c;
  c.c10 = 1037.0;
  c.c01 = 150.0;
  c.c11 = 80.0;
  c.c20 = 486.0;
  c.c02 = 40.0;
  return {{"corotated", std::make_shared<CorotatedLinearMaterial>(6912.0, 0.45)},
          {"neo-hookean", std::make_shared<NeoHookeanMaterial>(6222.0, 0.45)},
          {"mooney-rivlin", std::make_shared<MooneyRivlinMaterial>(
                                c, VolumetricLaw{VolumetricLaw::Kind::kQuadratic, 20.0 * 1037.0})},
          {"mooney-rivlin-log", std::make_shared<MooneyRivlinMaterial>(
                                    c, VolumetricLaw{VolumetricLaw::Kind::kLogarithmic, 20.0 * 1037.0})},
          // C10 and C20 only: the material's closed-form first-invariant tangent.
          {"mooney-rivlin-buchaillard",
           std::make_shared<MooneyRivlinMaterial>(MooneyRivlinMaterial::buchaillard_tongue(20.0))}};
}

// A deformed state of the mixed-element mesh: stretch, shear and a rotation plus a smooth wobble.
Eigen::Matrix3Xd deformed(const VolumeMesh& mesh) {
  Eigen::Matrix3d F;
  F << 1.08, 0.1, 0.0, -0.05, 0.95, 0.06, 0.02, 0.0, 1.04;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 1.0, 0.3).normalized()).toRotationMatrix();
  Eigen::Matrix3Xd x = R * F * mesh.nodes;
  for (int i = 0; i < x.cols(); ++i)
    x.col(i) += 4e-4 * Eigen::Vector3d(std::sin(i), std::cos(2.0 * i), std::sin(3.0 * i));
  return x;
}

// The assembled tangent is the derivative of the assembled forces (central differences, all DOFs), and
// the forces the negative derivative of the energy, for every material, both volume integrations and
// all element types.
TEST(FemModel, AssembledStiffnessMatchesFiniteDifferences) {
  const VolumeMesh mesh = mixed_mesh();
  for (const auto& [label, material] : nonlinear_materials()) {
    for (VolumeIntegration vi : {VolumeIntegration::kFull, VolumeIntegration::kMeanDilatation}) {
      FemModel model(mesh, 1000.0);
      model.add_material_layer(material);
      model.set_element_stiffening(1, 2.5);
      model.set_volume_integration(vi);
      const Eigen::Matrix3Xd x = deformed(mesh);
      Eigen::Matrix3Xd f, fp, fm;
      Eigen::SparseMatrix<double> K;
      model.elastic_forces(x, f, &K);
      const Eigen::MatrixXd Kd = Eigen::MatrixXd(K);
      EXPECT_LT((Kd - Kd.transpose()).norm(), 1e-10 * Kd.norm()) << label;
      const double h = 1e-8;
      double max_err = 0.0;
      double max_energy_err = 0.0;
      for (int dof = 0; dof < model.dof_count(); ++dof) {
        Eigen::Matrix3Xd xp = x, xm = x;
        xp(dof % 3, dof / 3) += h;
        xm(dof % 3, dof / 3) -= h;
        const double ep = model.elastic_forces(xp, fp, nullptr);
        const double em = model.elastic_forces(xm, fm, nullptr);
        const Eigen::VectorXd col =
            -Eigen::Map<const Eigen::VectorXd>(Eigen::Matrix3Xd(fp - fm).data(), f.size()) / (2 * h);
        max_err = std::max(max_err, (col - Kd.col(dof)).norm());
        max_energy_err = std::max(max_energy_err, std::abs(-(ep - em) / (2 * h) - f(dof % 3, dof / 3)));
      }
      EXPECT_LT(max_err, 1e-4 * Kd.cwiseAbs().maxCoeff()) << label << " " << to_string(vi);
      EXPECT_LT(max_energy_err, 1e-5 * f.cwiseAbs().maxCoeff()) << label << " " << to_string(vi);
    }
  }
}

// A rigid rotation and translation of the rest mesh produces no elastic force, for every nonlinear
// material and both volume integrations.
TEST(FemModel, RigidMotionGivesZeroForce) {
  VolumeMesh mesh = block_mesh(2, 2, 2, Eigen::Vector3d(0.02, 0.03, 0.02));
  distort(mesh, 1e-3);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(1.2, Eigen::Vector3d(1.0, -0.5, 2.0).normalized()).toRotationMatrix();
  const Eigen::Matrix3Xd x = (R * mesh.nodes).colwise() + Eigen::Vector3d(0.1, -0.2, 0.05);
  for (const auto& [label, material] : nonlinear_materials()) {
    for (VolumeIntegration vi : {VolumeIntegration::kFull, VolumeIntegration::kMeanDilatation}) {
      FemModel model(mesh, 1000.0);
      model.add_material_layer(material);
      model.set_volume_integration(vi);
      Eigen::Matrix3Xd f;
      const double energy = model.elastic_forces(x, f, nullptr);
      // Scale: the force a 1% strain would produce on one element face.
      const double scale = material->shear_modulus() * 0.01 * 1e-4;
      EXPECT_LT(f.cwiseAbs().maxCoeff(), 1e-9 * scale) << label;
      EXPECT_NEAR(energy, 0.0, 1e-12) << label;
    }
  }
  // Plain linear elasticity is not rotation invariant.
  FemModel model(mesh, 1000.0);
  model.add_material_layer(std::make_shared<LinearMaterial>(6912.0, 0.3));
  Eigen::Matrix3Xd f;
  model.elastic_forces(x, f, nullptr);
  EXPECT_GT(f.cwiseAbs().maxCoeff(), 1e-3);
}

// A material linear in the activation: W = a T (f·C f − 1)/2, so layer forces are affine in a.
class LinearFibreMaterial final : public Material {
 public:
  explicit LinearFibreMaterial(double tension) : tension_(tension) {}
  void evaluate(const Eigen::Matrix3d& F, const MaterialPoint& p, bool with_tangent,
                MaterialResponse& out) const override {
    const Eigen::Vector3d Ff = F * p.fibre;
    out.energy = 0.5 * p.activation * tension_ * (Ff.squaredNorm() - 1.0);
    out.stress = p.activation * tension_ * Ff * p.fibre.transpose();
    if (with_tangent) {
      out.tangent.setZero();
      for (int l = 0; l < 3; ++l) {
        for (int k = 0; k < 3; ++k) {
          Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
          E(k, l) = 1.0;
          const Eigen::Matrix3d dP = p.activation * tension_ * E * p.fibre * p.fibre.transpose();
          out.tangent.col(k + 3 * l) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(dP.data());
        }
      }
    }
  }
  double shear_modulus() const override { return 0.0; }
  std::string name() const override { return "linear-fibre"; }

 private:
  double tension_;
};

TEST(FemModel, LayersSumAndLayerForcesGiveActivationDerivative) {
  const VolumeMesh mesh = block_mesh(2, 1, 1, Eigen::Vector3d(0.02, 0.01, 0.01));
  FemModel model(mesh, 1040.0);
  const int passive = model.add_material_layer(
      std::make_shared<MooneyRivlinMaterial>(MooneyRivlinMaterial::buchaillard_tongue(20.0)));
  std::vector<MaterialPoint> points(1);
  points[0].fibre = Eigen::Vector3d(1.0, 0.0, 0.0);
  const int muscle =
      model.add_material_layer(std::make_shared<LinearFibreMaterial>(3e4), {1}, points, "muscle");
  EXPECT_EQ(model.layer_name(muscle), "muscle");
  const Eigen::Matrix3Xd x = deformed(mesh);
  Eigen::Matrix3Xd total, fp, fa, f0, f1;
  model.set_layer_activation(muscle, 0.5);
  model.elastic_forces(x, total, nullptr);
  model.layer_forces(passive, x, fp);
  model.layer_forces(muscle, x, fa);
  EXPECT_LT((total - fp - fa).norm(), 1e-12 * total.norm());
  // ∂f/∂a from two layer evaluations equals a central difference in a of the total force.
  model.set_layer_activation(muscle, 1.0);
  model.layer_forces(muscle, x, f1);
  model.set_layer_activation(muscle, 0.0);
  model.layer_forces(muscle, x, f0);
  Eigen::Matrix3Xd tp, tm;
  model.set_layer_activation(muscle, 0.5 + 1e-4);
  model.elastic_forces(x, tp, nullptr);
  model.set_layer_activation(muscle, 0.5 - 1e-4);
  model.elastic_forces(x, tm, nullptr);
  EXPECT_LT(((tp - tm) / 2e-4 - (f1 - f0)).norm(), 1e-8 * (f1 - f0).norm());
  EXPECT_GT((f1 - f0).norm(), 0.0);
  // Only element 1's nodes feel the muscle layer.
  for (int i = 0; i < mesh.node_count(); ++i) {
    if (mesh.nodes(0, i) < 0.01 - 1e-9) {
      EXPECT_EQ(f1.col(i).norm(), 0.0);
    }
  }
}

TEST(FemModel, InversionIsReportedWithTheElement) {
  const VolumeMesh mesh = block_mesh(3, 1, 1, Eigen::Vector3d(0.03, 0.01, 0.01));
  FemModel model(mesh, 1040.0);
  model.add_material_layer(std::make_shared<NeoHookeanMaterial>(6000.0, 0.4));
  Eigen::Matrix3Xd x = mesh.nodes;
  // Push a top node of the last element through its bottom face.
  const int node = testing::block_node(3, 1, 3, 1, 1);
  x(2, node) = -0.02;
  Eigen::Matrix3Xd f;
  try {
    model.elastic_forces(x, f, nullptr);
    FAIL() << "expected InvertedElementError";
  } catch (const InvertedElementError& e) {
    EXPECT_EQ(e.element(), 2);
    EXPECT_LE(e.det_f(), 0.0);
    EXPECT_NE(std::string(e.what()).find("element 2"), std::string::npos);
  }
  int where = -1;
  EXPECT_LT(model.min_det_f(x, &where), 0.0);
  EXPECT_EQ(where, 2);
}

TEST(FemModel, BadInputThrowsNamingTheCulprit) {
  VolumeMesh mesh = block_mesh(1, 1, 1, Eigen::Vector3d(0.01, 0.01, 0.01));
  EXPECT_THROW(FemModel(mesh, -1.0), std::invalid_argument);
  VolumeMesh flipped = mesh;
  std::swap(flipped.elements[0].nodes[0], flipped.elements[0].nodes[4]);
  std::swap(flipped.elements[0].nodes[1], flipped.elements[0].nodes[5]);
  std::swap(flipped.elements[0].nodes[2], flipped.elements[0].nodes[6]);
  std::swap(flipped.elements[0].nodes[3], flipped.elements[0].nodes[7]);
  try {
    FemModel model(flipped, 1000.0);
    FAIL() << "expected an exception for a negative Jacobian";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("element 0"), std::string::npos) << e.what();
  }
  FemModel model(mesh, 1000.0);
  EXPECT_THROW(model.add_material_layer(nullptr), std::invalid_argument);
  EXPECT_THROW(model.add_material_layer(std::make_shared<LinearMaterial>(1.0, 0.3), {3}),
               std::invalid_argument);
  EXPECT_THROW(model.fix_nodes({42}), std::invalid_argument);
  model.fix_nodes({0});
  EXPECT_THROW(model.prescribe_node(0, [](double) { return Eigen::Vector3d::Zero(); }),
               std::invalid_argument);
  EXPECT_THROW(model.set_rayleigh_damping(-1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(model.set_element_stiffening(0, 0.0), std::invalid_argument);
}

// A force field may write only the blocks it declared.
class UndeclaredField final : public ForceField {
 public:
  void declare_pattern(std::vector<std::pair<int, int>>& pairs) const override { pairs.emplace_back(0, 0); }
  void add_forces(const Eigen::Matrix3Xd&, const Eigen::Matrix3Xd&, Eigen::Matrix3Xd&,
                  BlockAccumulator* stiffness, BlockAccumulator*) const override {
    if (stiffness != nullptr) stiffness->add_block(0, 11, Eigen::Matrix3d::Identity());  // no shared element
  }
};

TEST(FemModel, ForceFieldPatternIsMergedAndEnforced) {
  const VolumeMesh mesh = block_mesh(2, 1, 1, Eigen::Vector3d(0.02, 0.01, 0.01));
  FemModel model(mesh, 1000.0);
  const int version = (model.pattern(), model.pattern_version());
  // Nodes 0 and 11 share no element: a spring between them must enter the pattern.
  class Spring final : public ForceField {
   public:
    void declare_pattern(std::vector<std::pair<int, int>>& pairs) const override {
      pairs.insert(pairs.end(), {{0, 0}, {11, 11}, {0, 11}, {11, 0}});
    }
    void add_forces(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd&, Eigen::Matrix3Xd& f,
                    BlockAccumulator* K, BlockAccumulator*) const override {
      const Eigen::Vector3d d = x.col(11) - x.col(0);
      f.col(0) += 10.0 * d;
      f.col(11) -= 10.0 * d;
      if (K != nullptr) {
        const Eigen::Matrix3d I = 10.0 * Eigen::Matrix3d::Identity();
        K->add_block(0, 0, I);
        K->add_block(11, 11, I);
        K->add_block(0, 11, -I);
        K->add_block(11, 0, -I);
      }
    }
  };
  model.add_force_field(std::make_shared<Spring>());
  const auto& pattern = model.pattern();
  EXPECT_GT(model.pattern_version(), version);
  EXPECT_NE(pattern.coeff(0, 33), 1.0);  // entry exists (value zero)
  Eigen::SparseMatrix<double> K = model.pattern(), D = model.pattern();
  Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, model.node_count());
  model.add_field_forces(mesh.nodes, mesh.nodes, f, &K, &D);
  EXPECT_DOUBLE_EQ(K.coeff(0, 33), -10.0);
  EXPECT_DOUBLE_EQ(K.coeff(33, 0), -10.0);

  FemModel bad(mesh, 1000.0);
  bad.add_force_field(std::make_shared<UndeclaredField>());
  Eigen::SparseMatrix<double> Kb = bad.pattern();
  Eigen::Matrix3Xd fb = Eigen::Matrix3Xd::Zero(3, bad.node_count());
  EXPECT_THROW(bad.add_field_forces(mesh.nodes, mesh.nodes, fb, &Kb, nullptr), std::logic_error);
}

TEST(FemModel, RigidFramesMoveAttachedTargets) {
  const VolumeMesh mesh = block_mesh(1, 1, 1, Eigen::Vector3d(0.01, 0.01, 0.01));
  FemModel model(mesh, 1000.0);
  const int frame = model.add_rigid_frame(Eigen::Isometry3d::Identity(), "jaw");
  model.attach_nodes(frame, {0, 1});
  model.fix_nodes({2});
  model.prescribe_node(3, [](double t) { return Eigen::Vector3d(t, 2.0 * t, 0.0); });
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  pose.pretranslate(Eigen::Vector3d(0.0, 0.0, 0.005));
  model.set_frame_pose(frame, pose);
  Eigen::Matrix3Xd target = model.positions();
  model.constrained_targets(0.5, target);
  EXPECT_LT((target.col(1) - pose * mesh.nodes.col(1)).norm(), 1e-15);
  EXPECT_LT((target.col(2) - mesh.nodes.col(2)).norm(), 1e-15);
  EXPECT_LT((target.col(3) - Eigen::Vector3d(0.5, 1.0, 0.0)).norm(), 1e-15);
  EXPECT_EQ(model.node_constraint(0), NodeConstraint::kAttached);
  EXPECT_EQ(model.node_constraint(4), NodeConstraint::kFree);
  EXPECT_DOUBLE_EQ(model.constrained_dof_mask().sum(), 12.0);

  // A node belongs to one frame at most, and an attached node cannot also be fixed.
  const int hyoid = model.add_rigid_frame(Eigen::Isometry3d::Identity(), "hyoid");
  EXPECT_THROW(model.attach_nodes(hyoid, {5, 1}), std::invalid_argument);
  EXPECT_THROW(model.attach_nodes(frame, {0}), std::invalid_argument);
  EXPECT_THROW(model.fix_nodes({0}), std::invalid_argument);
}

}  // namespace
}  // namespace glossa::fem

namespace glossa::fem {
namespace {

// A material error inside the (OpenMP) element loop reaches the caller as the original exception.
class ThrowingMaterial final : public Material {
 public:
  void evaluate(const Eigen::Matrix3d&, const MaterialPoint&, bool, MaterialResponse&) const override {
    throw std::domain_error("throwing material");
  }
  double shear_modulus() const override { return 1.0; }
  std::string name() const override { return "throwing"; }
};

TEST(FemModel, MaterialExceptionsPropagateFromTheElementLoop) {
  const VolumeMesh mesh = testing::block_mesh(4, 2, 2, Eigen::Vector3d(0.04, 0.02, 0.02));
  FemModel model(mesh, 1000.0);
  model.add_material_layer(std::make_shared<ThrowingMaterial>(), {5});
  model.add_material_layer(std::make_shared<LinearMaterial>(1000.0, 0.3));
  Eigen::Matrix3Xd f;
  EXPECT_THROW(model.elastic_forces(mesh.nodes, f, nullptr), std::domain_error);
  // The model stays usable.
  FemModel fine(mesh, 1000.0);
  fine.add_material_layer(std::make_shared<LinearMaterial>(1000.0, 0.3));
  EXPECT_NO_THROW(fine.elastic_forces(mesh.nodes, f, nullptr));
  EXPECT_THROW(model.elastic_forces(mesh.nodes, f, nullptr), std::domain_error);
}

}  // namespace
}  // namespace glossa::fem

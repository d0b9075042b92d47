#include "glossa/vocal_tract/tongue_simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "glossa/vocal_tract/tongue_contact.hpp"

namespace vt = glossa::vocal_tract;
namespace fem = glossa::fem;

namespace {

struct SimSetup {
  vt::VocalTractParameters params;
  vt::VocalTractModel model = vt::build_vocal_tract(params);
};

const SimSetup& setup() {
  static const SimSetup s;
  return s;
}

}  // namespace

TEST(TongueSimulation, LayersExcitersAndStresses) {
  const SimSetup& s = setup();
  const auto sim = vt::build_tongue_simulation(s.model, s.params);
  EXPECT_EQ(sim->fem().layer_count(), 1 + static_cast<int>(s.model.muscles.size()));
  ASSERT_EQ(sim->muscles().exciter_count(), vt::kMuscleGroupCount);
  for (int j = 0; j < vt::kMuscleGroupCount; ++j) {
    EXPECT_EQ(sim->muscles().exciter(j).name,
              vt::to_string(vt::all_muscle_groups()[static_cast<std::size_t>(j)]));
    EXPECT_EQ(sim->muscles().exciter(j).targets.size(), 2u);  // left and right halves
  }
  for (std::size_t b = 0; b < s.model.muscles.size(); ++b) {
    // F_max / PCSA: tens of kPa for these small muscles (Blemker's 300 kPa is for whole limb muscle).
    EXPECT_GT(sim->bundle_max_stress(static_cast<int>(b)), 1e3) << s.model.muscles[b].name;
    EXPECT_LT(sim->bundle_max_stress(static_cast<int>(b)), 1e6) << s.model.muscles[b].name;
  }
  EXPECT_THROW(sim->set_activations(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_NEAR(sim->fem().total_mass(), 1040.0 * fem::total_volume(s.model.tongue_mesh), 1e-9);
}

namespace {

/// Adds K·δ block by block (K = −∂f/∂x of a force field), without storing K.
class ProductAccumulator : public fem::BlockAccumulator {
 public:
  ProductAccumulator(const Eigen::Matrix3Xd& delta, Eigen::Matrix3Xd& product)
      : delta_(delta), product_(product) {}
  void add_block(int i, int j, const Eigen::Matrix3d& block) override {
    product_.col(i) += block * delta_.col(j);
  }

 private:
  const Eigen::Matrix3Xd& delta_;
  Eigen::Matrix3Xd& product_;
};

/// The rest tongue lifted by `lift` [m] (into the palate), and the contact field of the model.
struct LiftedTongue {
  Eigen::Matrix3Xd x;
  std::unique_ptr<vt::TongueContactField> field;
};

LiftedTongue lifted(double lift) {
  const SimSetup& s = setup();
  LiftedTongue t;
  t.x = s.model.tongue_mesh.nodes;
  t.x.row(2).array() += lift;
  t.field = std::make_unique<vt::TongueContactField>(
      s.model.surface_embedding, s.model.tongue_surface,
      std::vector<const vt::TriangleMesh*>{&s.model.palate, &s.model.pharynx});
  return t;
}

Eigen::Matrix3Xd contact_forces(const vt::TongueContactField& field, const Eigen::Matrix3Xd& x) {
  Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, x.cols());
  field.add_forces(x, x, f, nullptr, nullptr);
  return f;
}

}  // namespace

TEST(TongueContact, NoForceAtRestAndPenaltyPushesALiftedTongueDown) {
  LiftedTongue rest = lifted(0.0);
  EXPECT_EQ(rest.field->state(rest.x).active_points, 0);
  EXPECT_EQ(contact_forces(*rest.field, rest.x).cwiseAbs().maxCoeff(), 0.0);

  LiftedTongue up = lifted(0.012);
  const vt::ContactState st = up.field->state(up.x);
  ASSERT_GT(st.active_points, 0);
  EXPECT_GT(st.max_penetration, 0.0);
  EXPECT_LT(st.max_penetration, up.field->options().search_distance);
  const Eigen::Matrix3Xd f = contact_forces(*up.field, up.x);
  const Eigen::Vector3d total = f.rowwise().sum();
  // The palate is above: the summed force points down, and its size is the state's.
  EXPECT_LT(total.z(), -0.5 * total.norm());
  EXPECT_NEAR(total.norm(), st.total_force, 1e-9 * st.total_force);
  // Penalty ∝ area: the stiffnesses sum to stiffness_per_area × the tongue's surface area.
  double k = 0.0;
  for (int i = 0; i < up.field->point_count(); ++i) k += up.field->point_stiffness(i);
  EXPECT_NEAR(k, up.field->options().stiffness_per_area * vt::surface_area(setup().model.tongue_surface),
              1e-9 * k);
}

TEST(TongueContact, TangentIsMinusTheDerivativeOfTheForce) {
  LiftedTongue up = lifted(0.012);
  // A smooth random direction, small enough that no point crosses a wall face or leaves the contact.
  Eigen::Matrix3Xd delta = Eigen::Matrix3Xd::Zero(3, up.x.cols());
  for (int j = 0; j < delta.cols(); ++j) {
    delta.col(j) << std::sin(1.3 * j), std::cos(0.7 * j), std::sin(0.31 * j + 1.0);
  }
  const double h = 1e-8;
  const Eigen::Matrix3Xd fd =
      (contact_forces(*up.field, up.x - h * delta) - contact_forces(*up.field, up.x + h * delta)) / (2.0 * h);
  Eigen::Matrix3Xd kd = Eigen::Matrix3Xd::Zero(3, up.x.cols());
  Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, up.x.cols());
  ProductAccumulator acc(delta, kd);
  up.field->add_forces(up.x, up.x, f, &acc, nullptr);
  ASSERT_GT(kd.norm(), 0.0);
  EXPECT_LT((kd - fd).norm(), 1e-5 * kd.norm());
  // Symmetric: δᵀ K δ' = δ'ᵀ K δ.
  Eigen::Matrix3Xd delta2 = delta.rowwise().reverse();
  Eigen::Matrix3Xd kd2 = Eigen::Matrix3Xd::Zero(3, up.x.cols());
  ProductAccumulator acc2(delta2, kd2);
  f.setZero();
  up.field->add_forces(up.x, up.x, f, &acc2, nullptr);
  EXPECT_NEAR((delta2.array() * kd.array()).sum(), (delta.array() * kd2.array()).sum(),
              1e-10 * kd.norm() * delta.norm());
}

TEST(TongueContact, RejectsBadOptionsAndOpenWalls) {
  const SimSetup& s = setup();
  vt::TongueContactOptions o;
  o.stiffness_per_area = 0.0;
  std::string why;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("stiffness_per_area"), std::string::npos);
  EXPECT_THROW(
      vt::TongueContactField(s.model.surface_embedding, s.model.tongue_surface, {&s.model.palate}, o),
      std::invalid_argument);
  vt::TriangleMesh open = s.model.palate;
  open.faces.conservativeResize(3, open.faces.cols() - 1);
  EXPECT_THROW(vt::TongueContactField(s.model.surface_embedding, s.model.tongue_surface, {&open}),
               std::invalid_argument);
}

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <memory>
#include <vector>

#include "glossa/fem/static_solver.hpp"
#include "glossa/vocal_tract/tongue_contact.hpp"
#include "glossa/vocal_tract/tongue_simulation.hpp"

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

int group_index(vt::MuscleGroup g) {
  const auto& all = vt::all_muscle_groups();
  return static_cast<int>(std::find(all.begin(), all.end(), g) - all.begin());
}

/// Static equilibrium under gravity with the given exciter activations; returns the node positions.
Eigen::Matrix3Xd solve(vt::TongueSimulation& sim, const Eigen::VectorXd& a,
                       fem::StaticSummary* out = nullptr) {
  sim.fem().positions() = sim.fem().mesh().nodes;
  sim.set_activations(a);
  fem::StaticSolverOptions o;
  o.load_steps = 2;
  o.relative_tolerance = 1e-7;
  fem::StaticSolver solver(sim.fem(), o);
  const fem::StaticSummary s = solver.solve();
  EXPECT_TRUE(s.success()) << s.brief_report();
  if (out != nullptr) *out = s;
  return sim.fem().positions();
}

}  // namespace

TEST(TongueSimulation, GravitySagIsSmallAndAttachmentsHold) {
  const SimSetup& s = setup();
  const auto sim = vt::build_tongue_simulation(s.model, s.params);
  fem::StaticSummary summary;
  const Eigen::Matrix3Xd x = solve(*sim, Eigen::VectorXd::Zero(vt::kMuscleGroupCount), &summary);
  const Eigen::Matrix3Xd u = x - s.model.tongue_mesh.nodes;
  const double max_u = u.colwise().norm().maxCoeff();
  EXPECT_GT(max_u, 1e-4);   // it does sag ...
  EXPECT_LT(max_u, 0.015);  // ... by millimetres, held by jaw and hyoid
  EXPECT_LT(u.row(2).mean(), 0.0);
  for (int v : s.model.jaw_nodes) EXPECT_LT(u.col(v).norm(), 1e-12);
  for (int v : s.model.hyoid_nodes) EXPECT_LT(u.col(v).norm(), 1e-12);
  std::cout << "gravity: " << summary.brief_report() << ", max sag " << max_u * 1e3 << " mm\n";
}

TEST(TongueSimulation, GenioglossusPosteriorPullsTheRootForwardAndWidensThePharynx) {
  const SimSetup& s = setup();
  const auto sim = vt::build_tongue_simulation(s.model, s.params);
  const Eigen::Matrix3Xd passive = solve(*sim, Eigen::VectorXd::Zero(vt::kMuscleGroupCount));
  Eigen::VectorXd a = Eigen::VectorXd::Zero(vt::kMuscleGroupCount);
  a(group_index(vt::MuscleGroup::kGGP)) = 0.5;
  const Eigen::Matrix3Xd active = solve(*sim, a);
  // Root nodes (behind the centre, above the hyoid) move forward (−x).
  double dx = 0.0;
  int n = 0;
  for (int v = 0; v < s.model.tongue_mesh.node_count(); ++v) {
    const Eigen::Vector3d p = s.model.tongue_mesh.nodes.col(v);
    if (p.x() > s.model.shape.centre().x() + 0.025 && p.z() > 0.065) {
      dx += active(0, v) - passive(0, v);
      ++n;
    }
  }
  ASSERT_GT(n, 5);
  EXPECT_LT(dx / n, -5e-4) << "mean root displacement " << dx / n * 1e3 << " mm";
  // The smooth surface follows through the embedding; the airway rebuilt around it widens behind the
  // tongue (pharyngeal rings) compared with the passive posture.
  vt::TriangleMesh surface_passive = s.model.tongue_surface;
  vt::TriangleMesh surface_active = s.model.tongue_surface;
  s.model.surface_embedding.apply(passive, surface_passive.vertices);
  s.model.surface_embedding.apply(active, surface_active.vertices);
  const vt::AirwayRings a0 = vt::rebuild_airway(s.model, surface_passive, s.params);
  const vt::AirwayRings a1 = vt::rebuild_airway(s.model, surface_active, s.params);
  double pharynx0 = 0.0, pharynx1 = 0.0;
  for (int r = 0; r < a0.ring_count; ++r) {
    if (a0.wall[static_cast<std::size_t>(r * a0.ring_size)] == vt::WallSurface::kPharynx ||
        a0.centres(2, r) < 0.095) {
      pharynx0 += a0.areas(r);
      pharynx1 += a1.areas(r);
    }
  }
  EXPECT_GT(pharynx1, 1.05 * pharynx0);
  std::cout << "GGP 0.5: mean root displacement " << dx / n * 1e3 << " mm, pharyngeal area x"
            << pharynx1 / pharynx0 << "\n";
}

TEST(TongueSimulation, JawOpeningCarriesTheJawAttachments) {
  const SimSetup& s = setup();
  const auto sim = vt::build_tongue_simulation(s.model, s.params);
  const double angle = 0.08;
  sim->set_jaw_angle(angle);
  const Eigen::Matrix3Xd x = solve(*sim, Eigen::VectorXd::Zero(vt::kMuscleGroupCount));
  const Eigen::Isometry3d pose = vt::jaw_pose(s.params.jaw, angle);
  for (int v : s.model.jaw_nodes) {
    EXPECT_LT((x.col(v) - pose * s.model.tongue_mesh.nodes.col(v)).norm(), 1e-9) << "node " << v;
  }
}

namespace {

/// Static equilibrium with the activations ramped in `stages` equal fractions (as the vowel synthesizer
/// does: the full activation applied at rest meets indefinite tangents).
Eigen::Matrix3Xd solve_ramped(vt::TongueSimulation& sim, const Eigen::VectorXd& a, int stages) {
  sim.fem().positions() = sim.fem().mesh().nodes;
  fem::StaticSolverOptions o;
  o.relative_tolerance = 1e-7;
  fem::StaticSolver solver(sim.fem(), o);
  for (int k = 1; k <= stages; ++k) {
    sim.set_activations(a * (static_cast<double>(k) / stages));
    const fem::StaticSummary s = solver.solve();
    EXPECT_TRUE(s.success()) << "stage " << k << ": " << s.brief_report();
  }
  return sim.fem().positions();
}

}  // namespace

TEST(TongueContact, PalateStopsATongueThatWouldPassThroughIt) {
  // Styloglossus, transversus and mylohyoid lift the dorsum, genioglossus posterior pushes it forward:
  // without contact the tongue passes about 2 mm into the palate.
  const SimSetup& s = setup();
  Eigen::VectorXd a = Eigen::VectorXd::Zero(vt::kMuscleGroupCount);
  a[group_index(vt::MuscleGroup::kGGP)] = 0.3;
  a[group_index(vt::MuscleGroup::kSTY)] = 0.5;
  a[group_index(vt::MuscleGroup::kMH)] = 0.3;
  a[group_index(vt::MuscleGroup::kTRANS)] = 0.5;
  const std::vector<const vt::TriangleMesh*> walls{&s.model.palate, &s.model.pharynx};

  auto free_sim = vt::build_tongue_simulation(s.model, s.params);
  const auto probe =
      std::make_shared<vt::TongueContactField>(s.model.surface_embedding, s.model.tongue_surface, walls);
  const vt::ContactState without = probe->state(solve_ramped(*free_sim, a, 3));
  std::cout << "without contact: " << without.active_points << " points inside, deepest "
            << 1e3 * without.max_penetration << " mm\n";
  EXPECT_GT(without.max_penetration, 0.0015);

  auto sim = vt::build_tongue_simulation(s.model, s.params);
  sim->fem().add_force_field(probe);
  const Eigen::Matrix3Xd x = solve_ramped(*sim, a, 3);
  const vt::ContactState with = probe->state(x);
  std::cout << "with contact: " << with.active_points << " points in contact, deepest "
            << 1e3 * with.max_penetration << " mm, force " << with.total_force << " N\n";
  EXPECT_GT(with.active_points, 0);
  EXPECT_LT(with.max_penetration, 0.0005);  // the stated tolerance: 0.5 mm at 2e7 Pa/m

  // The airway then narrows between tongue and palate, to a small but open section.
  vt::TriangleMesh tongue = s.model.tongue_surface;
  s.model.surface_embedding.apply(x, tongue.vertices);
  const vt::AirwayRings airway = vt::rebuild_airway(s.model, tongue, s.params);
  Eigen::Index ring = 0;
  const double smallest = airway.areas.minCoeff(&ring);
  std::cout << "smallest section " << 1e4 * smallest << " cm^2 at ring " << ring << " of "
            << airway.ring_count << "\n";
  EXPECT_GT(smallest, 1e-5);  // open: above the synthesizer's 0.05 cm² floor
  EXPECT_LT(smallest, 1e-4);  // and a real constriction (the rest tract has 1.4 cm² or more)
  bool palate = false, tongue_wall = false;
  for (int k = 0; k < airway.ring_size; ++k) {
    const vt::WallSurface w = airway.wall[static_cast<std::size_t>(ring * airway.ring_size + k)];
    palate = palate || w == vt::WallSurface::kPalate;
    tongue_wall = tongue_wall || w == vt::WallSurface::kTongue;
  }
  EXPECT_TRUE(palate && tongue_wall) << "the constriction is not between tongue and palate";
}

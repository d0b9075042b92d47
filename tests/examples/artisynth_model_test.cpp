// The real-anatomy forward model of glossa-vowel-synth (--model artisynth): the ArtiSynth tongue with its
// palate, landmark-placed pharynx and lips, airway and formants. Skips without the data.
#include "artisynth_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "glossa_test_data.hpp"

namespace {

using glossa::vowel_synth::ArtisynthVowelModel;
using glossa::vowel_synth::ArtisynthVowelModelOptions;
using glossa::vowel_synth::ForwardResult;
using glossa::vowel_synth::Posture;
namespace vt = glossa::vocal_tract;
namespace vs = glossa::vowel_synth;

/// One model and the solved postures shared by all tests (each FEM solve takes seconds).
class ArtisynthModelTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto dir = glossa::testing::data_dir("artisynth-tongue");
    if (!dir) return;
    model_ = std::make_unique<ArtisynthVowelModel>(*dir);
    std::cout << "build " << model_->build_seconds() << " s\n";
  }
  static void TearDownTestSuite() {
    results_.clear();
    model_.reset();
  }
  void SetUp() override {
    if (!model_) GTEST_SKIP() << glossa::testing::missing_data_message("artisynth-tongue");
  }
  /// Forward result of a vowel's Table 1 activations ("rest" for no activation), solved from rest once.
  static const ForwardResult& result(const std::string& name) {
    auto it = results_.find(name);
    if (it != results_.end()) return it->second;
    Posture p;
    if (name != "rest") p.activations = vs::table1_activations(name);
    ForwardResult r = model_->evaluate(p, false);
    const auto& f = r.formants.frequencies;
    std::cout << name << ": F1/F2/F3 " << f[0] << " / " << f[1] << " / " << f[2] << " Hz, length "
              << r.airway.length() * 100 << " cm, " << r.airway.ring_count << " rings, min area "
              << r.tract.areas.minCoeff() * 1e4 << " cm2, FEM " << r.fem.iterations << " it " << r.fem_seconds
              << " s, airway " << r.airway_seconds << " s, acoustics " << r.acoustics_seconds << " s\n";
    return results_.emplace(name, std::move(r)).first->second;
  }
  static std::unique_ptr<ArtisynthVowelModel> model_;
  static std::map<std::string, ForwardResult> results_;
};

std::unique_ptr<ArtisynthVowelModel> ArtisynthModelTest::model_;
std::map<std::string, ForwardResult> ArtisynthModelTest::results_;

TEST_F(ArtisynthModelTest, BuildsWithElevenGroupExcitersInTable1Order) {
  std::set<int> seen;
  const auto names = model_->tongue().muscles().exciter_names();
  for (int j = 0; j < vt::kMuscleGroupCount; ++j) {
    const int e = model_->exciter_of_group()[static_cast<std::size_t>(j)];
    ASSERT_GE(e, 0);
    EXPECT_EQ(names[static_cast<std::size_t>(e)],
              vt::to_string(vt::all_muscle_groups()[static_cast<std::size_t>(j)]));
    seen.insert(e);
  }
  EXPECT_EQ(seen.size(), 11u);
  // table1_activations() divides by vocal_tract::max_force: the data's MuscleMaxForce.txt must agree, so
  // that a Table 1 force maps to the same activation on both models.
  for (vt::MuscleGroup g : vt::all_muscle_groups()) {
    double total = 0.0;
    for (const auto& m : model_->tongue().muscle_list())
      if (m.group == vt::to_string(g)) total += m.max_force;
    EXPECT_NEAR(total, vt::max_force(g), 1e-12) << vt::to_string(g);
  }
  EXPECT_EQ(model_->tongue().fem().node_count(), 946);
  EXPECT_EQ(model_->tongue().fem().mesh().element_count(), 740);
  const std::string d = model_->description();
  std::cout << d << '\n';
  EXPECT_NE(d.find("740 hex8, 946 nodes, 21 muscles in 11 exciters"), std::string::npos) << d;
}

TEST_F(ArtisynthModelTest, TongueWallIsTheClosedBoundaryOfTheMesh) {
  const vt::TriangleMesh& s = model_->rest_tongue_surface();
  const vt::EdgeTopology t = vt::edge_topology(s);
  // Watertight and consistently oriented; the Gérard mesh touches itself along two edges (each shared by
  // four boundary triangles), which the ray casts do not mind.
  EXPECT_EQ(t.boundary_edges, 0);
  EXPECT_EQ(t.degenerate_faces, 0);
  EXPECT_TRUE(t.consistently_oriented());
  EXPECT_EQ(t.non_manifold_edges, 2);
  // Enclosed volume of the triangulated boundary against the mesh volume (quads split: within 1 %).
  EXPECT_NEAR(vt::enclosed_volume(s), model_->tongue().fem().total_volume(),
              0.01 * model_->tongue().fem().total_volume());
  EXPECT_TRUE(vt::contains(s, model_->landmarks().tongue_centre));
}

TEST_F(ArtisynthModelTest, LandmarksAreAnatomicallyOrdered) {
  const vs::ArtisynthLandmarks& l = model_->landmarks();
  std::cout << "upper incisor " << l.upper_incisor.transpose() << "\nlower incisor "
            << l.lower_incisor.transpose() << "\nlabial x " << l.incisor_labial_x << "\nTMJ "
            << l.tmj_pivot.transpose() << "\npharynx wall x " << l.pharynx_wall_x << " top z "
            << l.pharynx_top_z << " palate lowest z " << l.palate_lowest_z << "\ntongue centre "
            << l.tongue_centre.transpose() << '\n';
  const Eigen::Matrix3Xd& nodes = model_->tongue().fem().mesh().nodes;
  // Upper incisor edge above the lower one, both in front of the tongue, gap below 1 cm at rest.
  EXPECT_GT(l.upper_incisor.z(), l.lower_incisor.z());
  EXPECT_LT(l.upper_incisor.z() - l.lower_incisor.z(), 0.01);
  EXPECT_LE(l.incisor_labial_x, std::min(l.upper_incisor.x(), l.lower_incisor.x()));
  EXPECT_LT(l.upper_incisor.x(), nodes.row(0).minCoeff() + 0.005);
  // The condyles lie behind and above the tongue; the pharyngeal wall behind the tongue root.
  EXPECT_GT(l.tmj_pivot.x(), nodes.row(0).maxCoeff());
  EXPECT_GT(l.tmj_pivot.z(), nodes.row(2).maxCoeff());
  EXPECT_GT(l.pharynx_wall_x, nodes.row(0).maxCoeff());
  EXPECT_LT(l.pharynx_wall_x, nodes.row(0).maxCoeff() + 0.03);
  EXPECT_GT(l.pharynx_top_z, l.tongue_centre.z());
}

TEST_F(ArtisynthModelTest, ProceduralWallsStayOutsideTheRestTongue) {
  const vt::TriangleMesh& s = model_->rest_tongue_surface();
  for (const vt::TriangleMesh* m : {&model_->pharynx(), &model_->lips().upper, &model_->lips().lower}) {
    int inside = 0;
    for (int i = 0; i < m->vertex_count(); ++i) inside += vt::contains(s, m->vertices.col(i)) ? 1 : 0;
    EXPECT_EQ(inside, 0);
    EXPECT_TRUE(vt::edge_topology(*m).closed());
    EXPECT_GT(vt::enclosed_volume(*m), 0.0);
  }
}

TEST_F(ArtisynthModelTest, PalateClearsTheRestTongue) {
  // palate1 and the maxilla leave the rest tongue free (the Badin mandible, from another speaker, does
  // not: 131 of its 2,094 vertices lie inside the tongue's floor, which the airway never sees).
  int inside = 0;
  for (int i = 0; i < model_->palate().vertex_count(); ++i)
    inside += vt::contains(model_->rest_tongue_surface(), model_->palate().vertices.col(i)) ? 1 : 0;
  EXPECT_EQ(inside, 0);
}

TEST_F(ArtisynthModelTest, RestPostureGivesAPlausibleNeutralTract) {
  const ForwardResult& r = result("rest");
  ASSERT_TRUE(r.fem.success()) << r.fem.brief_report();
  EXPECT_GE(r.airway.ring_count, 40);
  EXPECT_GT(r.airway.length(), 0.15);
  EXPECT_LT(r.airway.length(), 0.19);
  EXPECT_NEAR(r.tract.lengths.sum(), r.airway.length(), 1e-9);
  ASSERT_GE(r.formants.frequencies.size(), 3);
  EXPECT_GT(r.formants.frequencies[0], 300.0);
  EXPECT_LT(r.formants.frequencies[0], 800.0);
  EXPECT_GT(r.formants.frequencies[1], 1000.0);
  EXPECT_LT(r.formants.frequencies[1], 2000.0);
  // Every wall bounds the air somewhere along the tract.
  std::set<vt::WallSurface> walls(r.airway.wall.begin(), r.airway.wall.end());
  for (vt::WallSurface w : {vt::WallSurface::kTongue, vt::WallSurface::kPalate, vt::WallSurface::kPharynx,
                            vt::WallSurface::kLips}) {
    EXPECT_EQ(walls.count(w), 1u) << vt::to_string(w);
  }
  // Gravity only: the tongue sags but stays within a few millimetres of the mesh.
  const double sag = (r.nodes - model_->tongue().fem().mesh().nodes).colwise().norm().maxCoeff();
  std::cout << "rest sag " << sag * 1e3 << " mm\n";
  EXPECT_GT(sag, 1e-4);
  EXPECT_LT(sag, 0.01);
}

TEST_F(ArtisynthModelTest, Table1VowelsOrderedAsInSeed000) {
  const ForwardResult& a = result("a");
  const ForwardResult& i = result("I");
  ASSERT_GE(a.formants.frequencies.size(), 2);
  ASSERT_GE(i.formants.frequencies.size(), 2);
  EXPECT_GT(a.formants.frequencies[0], i.formants.frequencies[0]);  // F1 /a/ > F1 /ɪ/
  EXPECT_GT(i.formants.frequencies[1], a.formants.frequencies[1]);  // F2 /ɪ/ > F2 /a/
}

TEST_F(ArtisynthModelTest, WarmStartReachesTheSameEquilibrium) {
  const ForwardResult& i = result("I");
  // From the /a/ equilibrium to /ɪ/ without continuation: the same state as the solve from rest.
  Posture p;
  p.activations = vs::table1_activations("a");
  model_->evaluate(p, false);
  p.activations = vs::table1_activations("I");
  const ForwardResult w = model_->evaluate(p, true);
  ASSERT_TRUE(w.fem.success());
  std::cout << "warm a -> I: " << w.fem.iterations << " iterations, " << w.fem_seconds
            << " s, max node difference " << (w.nodes - i.nodes).cwiseAbs().maxCoeff() * 1e6 << " um\n";
  EXPECT_LT((w.nodes - i.nodes).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_NEAR(w.formants.frequencies[1], i.formants.frequencies[1], 0.5);
}

TEST_F(ArtisynthModelTest, SolvesFromRestAreStoredAndReturnedBitForBit) {
  const ForwardResult& i = result("I");
  Posture p;
  p.activations = vs::table1_activations("I");
  const ForwardResult again = model_->evaluate(p, false);
  EXPECT_TRUE(again.cached);  // answered from the store
  EXPECT_FALSE(i.cached);
  EXPECT_EQ(again.fem_seconds, 0.0);
  EXPECT_EQ((again.nodes - i.nodes).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(again.formants.frequencies, i.formants.frequencies);
  EXPECT_EQ((model_->tongue().fem().positions() - i.nodes).cwiseAbs().maxCoeff(), 0.0);
  // remember() hands a result to the store: a posture never solved is then answered with it.
  Posture q;
  q.lip_aperture = 0.0123;
  model_->remember(q, i);
  const ForwardResult stored = model_->evaluate(q, false);
  EXPECT_TRUE(stored.cached);
  EXPECT_EQ(stored.formants.frequencies, i.formants.frequencies);
}

TEST_F(ArtisynthModelTest, JawOpeningRotatesTheAttachmentsAboutTheCondyles) {
  Posture p;
  p.jaw_angle = 0.06;  // three continuation fractions of 0.02 rad
  const ForwardResult r = model_->evaluate(p, false);
  ASSERT_TRUE(r.fem.success()) << r.fem.brief_report();
  const Eigen::Isometry3d& pose = model_->jaw_pose();
  const Eigen::Matrix3Xd& rest = model_->tongue().fem().mesh().nodes;
  for (int n : model_->tongue().jaw_nodes()) {
    EXPECT_LT((r.nodes.col(n) - pose * Eigen::Vector3d(rest.col(n))).norm(), 1e-9) << "jaw node " << n;
  }
  // The pivot is fixed and the lower incisor moves down by about L·θ.
  const vs::ArtisynthLandmarks& l = model_->landmarks();
  EXPECT_LT((pose * l.tmj_pivot - l.tmj_pivot).norm(), 1e-12);
  const Eigen::Vector3d li = pose * l.lower_incisor;
  const double lever = (l.lower_incisor - l.tmj_pivot).norm();
  EXPECT_NEAR((li - l.lower_incisor).norm(), 2.0 * lever * std::sin(0.03), 1e-9);
  EXPECT_LT(li.z(), l.lower_incisor.z() - 0.004);
  // Opening the jaw lowers the lower lip and widens the front of the tract: F1 rises from rest.
  const ForwardResult& rest_r = result("rest");
  std::cout << "jaw 0.06: F1/F2 " << r.formants.frequencies[0] << " / " << r.formants.frequencies[1] << '\n';
  EXPECT_GT(r.formants.frequencies[0], rest_r.formants.frequencies[0]);
}

TEST_F(ArtisynthModelTest, WritesGeometryForParaViewAndASagittalPicture) {
  const ForwardResult& r = result("rest");
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "glossa_artisynth_model_test";
  std::filesystem::create_directories(dir);
  const std::string vtk = (dir / "tract.vtk").string(), svg = (dir / "tract.svg").string();
  model_->write_geometry(vtk, svg, r.tongue, r.airway);
  std::ifstream in(vtk);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("part"), std::string::npos);
  EXPECT_GT(std::filesystem::file_size(svg), 1000u);
  EXPECT_THROW(model_->write_geometry("/nonexistent/dir/x.vtk", svg, r.tongue, r.airway), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST_F(ArtisynthModelTest, BadPosturesAreRejectedNamingTheParameter) {
  Posture p;
  p.activations = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(model_->evaluate(p), std::invalid_argument);
  p.activations = Eigen::VectorXd::Zero(vt::kMuscleGroupCount);
  p.activations[2] = 1.5;
  try {
    model_->evaluate(p);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("GGP"), std::string::npos) << e.what();
  }
  p.activations[2] = 0.0;
  p.jaw_angle = 0.7;
  EXPECT_THROW(model_->evaluate(p), std::invalid_argument);
  p.jaw_angle = 0.0;
  p.lip_aperture = -0.001;
  EXPECT_THROW(model_->evaluate(p), std::invalid_argument);
}

TEST(ArtisynthModelOptions, InvalidOptionsAndMissingDataAreReported) {
  ArtisynthVowelModelOptions o;
  std::string why;
  EXPECT_TRUE(o.is_valid(&why)) << why;
  o.activation_continuation_steps = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("activation_continuation_steps"), std::string::npos) << why;
  o = {};
  o.tongue.functional_segments = true;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("tongue"), std::string::npos) << why;
  o = {};
  o.max_jaw_step = 0.0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("max_jaw_step"), std::string::npos) << why;
  o = {};
  o.sagittal_offset = -1e-5;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("sagittal_offset"), std::string::npos) << why;
  o = {};
  o.lip_depth = 0.0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("lip_depth"), std::string::npos) << why;
  try {
    ArtisynthVowelModel m("/nonexistent/artisynth-tongue");
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/artisynth-tongue"), std::string::npos) << e.what();
  }
}

}  // namespace

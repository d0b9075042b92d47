// Contact on the real anatomy beside the project (../shared/data/artisynth-tongue): the ArtiSynth tongue
// surface pushed 6 mm up into the hard palate and the Badin jaw. Skips when the data is absent.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glossa/contact/closest_point.hpp>
#include <glossa/contact/collision.hpp>
#include <glossa/contact/contact_detector.hpp>
#include <glossa/contact/contact_projection.hpp>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "contact_test_meshes.hpp"
#include "glossa_test_data.hpp"

namespace glossa::contact {
namespace {

using Anatomy = test::ArtisynthAnatomy;

TEST(ArtisynthContact, MeshesReadInMetres) {
  GLOSSA_REQUIRE_DATA(dir, "artisynth-tongue");
  const Anatomy a(dir);
  EXPECT_EQ(a.tongue.faces.cols(), 724);
  EXPECT_EQ(a.palate.faces.cols(), 1029);
  EXPECT_EQ(a.jaw.faces.cols(), 4184);
  // The jaw is closed and was given in millimetres: after scaling it spans about 9 cm.
  const ClosestPointTree jaw(a.jaw.vertices, a.jaw.faces);
  EXPECT_TRUE(jaw.is_closed());
  const double span = (a.jaw.vertices.rowwise().maxCoeff() - a.jaw.vertices.rowwise().minCoeff()).maxCoeff();
  EXPECT_GT(span, 0.05);
  EXPECT_LT(span, 0.2);
}

TEST(ArtisynthContact, ProjectionResolvesTongueIntoPalateAndJaw) {
  GLOSSA_REQUIRE_DATA(dir, "artisynth-tongue");
  const Anatomy a(dir);
  ContactDetector detector(a.tongue.vertices, a.tongue.faces);
  detector.add_rigid_body(a.palate.vertices, a.palate.faces, "palate");
  const int jaw_id = detector.add_rigid_body(a.jaw.vertices, a.jaw.faces, "jaw");
  Eigen::Matrix3Xd X = a.raised;
  ContactProjection projection;
  ProjectionSummary summary;
  EXPECT_TRUE(projection.apply(detector, X, nullptr, &summary)) << summary.brief_report();
  EXPECT_EQ(summary.termination, ProjectionTermination::kConverged) << summary.brief_report();
  EXPECT_GT(summary.initial_vertex_contacts, 10);
  EXPECT_GT(summary.initial_max_depth, 0.001);
  EXPECT_LE(summary.final_max_depth, projection.options().tolerance);
  // Every point of the tongue surface is outside the (closed) jaw, to the projection's tolerance.
  const ClosestPointTree& jaw = detector.body_tree(jaw_id);
  double worst = 0.0;
  for (Eigen::Index f = 0; f < a.tongue.faces.cols(); ++f) {
    for (int i = 0; i <= 4; ++i)
      for (int j = 0; i + j <= 4; ++j) {
        const Eigen::Vector3d p = (1 - 0.25 * (i + j)) * X.col(a.tongue.faces(0, f)) +
                                  0.25 * i * X.col(a.tongue.faces(1, f)) +
                                  0.25 * j * X.col(a.tongue.faces(2, f));
        worst = std::min(worst, jaw.signed_distance(p));
      }
  }
  EXPECT_GE(worst, -1e-9) << summary.brief_report() << " worst " << worst;
}

class ArtisynthCoherence : public ::testing::TestWithParam<CoherenceMethod> {};

TEST_P(ArtisynthCoherence, DetectionAndProjectionEqualFullOnesOverAMotion) {
  GLOSSA_REQUIRE_DATA(dir, "artisynth-tongue");
  const Anatomy a(dir);
  ContactDetectorOptions full_options;
  full_options.temporal_coherence = false;
  ContactDetectorOptions coherent_options;
  coherent_options.coherence_method = GetParam();
  ContactDetector coherent(a.tongue.vertices, a.tongue.faces, coherent_options);
  ContactDetector full(a.tongue.vertices, a.tongue.faces, full_options);
  // The lowest midline vertices (near the genioglossus insertion) stand in for an attachment set (the
  // real one is mapped from the FEM nodes in the benchmark): the option must not change the equivalence.
  std::vector<int> attached;
  for (Eigen::Index v = 0; v < a.tongue.vertices.cols(); ++v)
    if (a.tongue.vertices(2, v) < 0.062 && std::abs(a.tongue.vertices(1, v)) < 0.01)
      attached.push_back(static_cast<int>(v));
  ASSERT_FALSE(attached.empty());
  for (ContactDetector* d : {&coherent, &full}) {
    d->add_rigid_body(a.palate.vertices, a.palate.faces, "palate");
    const int jaw = d->add_rigid_body(a.jaw.vertices, a.jaw.faces, "jaw");
    d->set_ignored_vertices(jaw, attached);
  }
  ContactResult rc, rf;
  ContactProjection pc, pf;
  ProjectionSummary sc, sf;
  long vertices = 0;
  for (int k = 0; k < 24; ++k) {
    // Rising by up to 6 mm and back, about 0.8 mm per step at the fastest.
    const double s = 0.5 - 0.5 * std::cos(2.0 * M_PI * k / 24);
    Eigen::Matrix3Xd X = a.tongue.vertices;
    X.row(2).array() += 0.006 * s;
    coherent.update(X);
    full.update(X);
    coherent.detect(rc);
    full.detect(rf);
    auto key = [](const ContactResult& r) {
      std::set<std::tuple<int, int, int>> pairs;
      for (const auto& p : r.pairs) pairs.emplace(p.body, p.deforming_face, p.rigid_face);
      std::set<std::tuple<int, int, int, double>> contacts;
      for (const auto& c : r.vertices) contacts.emplace(c.body, c.vertex, c.rigid_face, c.depth);
      for (const auto& c : r.features) contacts.emplace(c.body, -1 - c.face, c.rigid_face, c.gap);
      return std::make_pair(pairs, contacts);
    };
    ASSERT_EQ(key(rc), key(rf)) << "step " << k;
    vertices += static_cast<long>(rc.vertices.size());
    Eigen::Matrix3Xd Xc = X, Xf = X;
    pc.apply(coherent, Xc, nullptr, &sc);
    pf.apply(full, Xf, nullptr, &sf);
    ASSERT_EQ(sc.iterations, sf.iterations) << "step " << k;
    ASSERT_LE((Xc - Xf).cwiseAbs().maxCoeff(), 1e-15) << "step " << k;
  }
  EXPECT_GT(vertices, 100);
  // Attached vertices are never reported against the jaw.
  for (const auto& c : rc.vertices)
    if (c.body == 1) {
      EXPECT_EQ(std::count(attached.begin(), attached.end(), c.vertex), 0);
    }
}

INSTANTIATE_TEST_SUITE_P(ArtisynthContact, ArtisynthCoherence,
                         ::testing::Values(CoherenceMethod::kFront, CoherenceMethod::kCandidates),
                         [](const ::testing::TestParamInfo<CoherenceMethod>& info) {
                           return std::string(to_string(info.param));
                         });

}  // namespace
}  // namespace glossa::contact

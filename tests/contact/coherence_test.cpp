// Temporal coherence: the cached candidate pairs, the tracked fronts, warm-started closest points and
// lazily (and partially) refitted trees must give exactly the answers of the full queries, on random
// deformations with small and large steps and moving rigid bodies; and the option to ignore attached
// vertices.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glossa/contact/closest_point.hpp>
#include <glossa/contact/collision.hpp>
#include <glossa/contact/contact_detector.hpp>
#include <glossa/contact/contact_projection.hpp>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "contact_test_meshes.hpp"

namespace glossa::contact {
namespace {

using test::sorted_pairs;

// A random rigid pose near `centre`, rotated by up to `angle` [rad] about a random axis.
Eigen::Isometry3d random_pose(std::mt19937& rng, const Eigen::Vector3d& centre, double shift, double angle) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
  pose.linear() = Eigen::AngleAxisd(angle * u(rng), axis).toRotationMatrix();
  pose.translation() = centre + shift * Eigen::Vector3d(u(rng), u(rng), u(rng));
  return pose;
}

TEST(CoherentCollider, EqualsFullQueryAndBruteForceOnRandomMotion) {
  std::mt19937 rng(101);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const TriangleMesh soft = test::icosphere(2, 0.02, Eigen::Vector3d::Zero());
  const TriangleMesh rigid = test::icosphere(2, 0.015, Eigen::Vector3d::Zero());
  MeshBvh tree(soft.vertices, soft.faces);
  MeshBvh reference_tree(soft.vertices, soft.faces);
  const MeshBvh rigid_tree(rigid.vertices, rigid.faces);
  CoherentColliderOptions options;
  options.margin = 1e-3;
  CoherentCollider collider(options);
  CollisionResult coherent, full, brute;
  Eigen::Matrix3Xd X = soft.vertices;
  Eigen::Isometry3d pose = random_pose(rng, Eigen::Vector3d(0.03, 0.0, 0.0), 0.0, 0.0);
  int total_pairs = 0;
  for (int step = 0; step < 120; ++step) {
    // Mostly small smooth steps (the cache holds), a few vertices kicked far now and then (partial
    // re-query of their faces), and large jumps of the whole surface or of the rigid body (full query).
    // Steps 40-59 move faster than the margin per query (direct descents instead of candidates).
    const double amplitude = (step % 17 == 0 || (step >= 40 && step < 60)) ? 3e-3 : 2e-4;
    if (step % 3 == 1) {
      // As between projection rounds: a few vertices move, nothing else (the other faces keep their hits).
      for (int k = 0; k < 3; ++k)
        X.col(static_cast<int>(std::abs(u(rng)) * (X.cols() - 1))) +=
            1e-3 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    } else {
      X = test::deform(X, amplitude, 0.02, rng);
      if (step % 5 == 0)
        X.col(static_cast<int>(std::abs(u(rng)) * (X.cols() - 1))) += 3e-3 * Eigen::Vector3d::UnitX();
      if (step % 23 == 0) {
        pose = random_pose(rng, Eigen::Vector3d(0.03, 0.0, 0.0), 0.003, 0.5);
      } else {
        // Small drift of the rigid body: rotation and translation within the margin.
        Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
        delta.linear() =
            Eigen::AngleAxisd(0.002, Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
        pose = delta * pose;
        pose.translation() += 1e-4 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      }
    }
    tree.set_vertices(X);
    collider.collide(tree, rigid_tree, pose, coherent);
    reference_tree.refit(X);
    collide(reference_tree, rigid_tree, pose, CollisionRequest{}, full);
    collide_brute_force(X, soft.faces, rigid.vertices, rigid.faces, pose, brute);
    ASSERT_EQ(sorted_pairs(coherent), sorted_pairs(brute)) << "step " << step;
    ASSERT_EQ(sorted_pairs(full), sorted_pairs(brute)) << "step " << step;
    total_pairs += static_cast<int>(brute.pairs.size());
  }
  EXPECT_GT(total_pairs, 1000);  // the sphere does intersect the body along the motion
  const CoherenceStatistics& st = collider.statistics();
  EXPECT_EQ(st.queries, 120);
  // All four paths ran: cached candidates only, single-face re-queries, full and direct queries.
  EXPECT_GT(st.full_queries, 3);
  EXPECT_LT(st.full_queries, 60);
  EXPECT_GT(st.requeried_faces, 10);
  EXPECT_GT(st.direct_queries, 3);
}

// The random motion of the CoherentCollider test above: small smooth steps, kicked vertices, steps where
// only a few vertices move (as between projection rounds), fast phases and jumps, a drifting and
// jumping pose. Calls step(X, pose) after each move.
template <typename Step>
void random_motion(std::mt19937& rng, const Eigen::Matrix3Xd& X0, int steps, Step step) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix3Xd X = X0;
  Eigen::Isometry3d pose = random_pose(rng, Eigen::Vector3d(0.03, 0.0, 0.0), 0.0, 0.0);
  for (int k = 0; k < steps; ++k) {
    const double amplitude = (k % 17 == 0 || (k >= 40 && k < 60)) ? 3e-3 : 2e-4;
    if (k % 3 == 1) {
      for (int n = 0; n < 3; ++n)
        X.col(static_cast<int>(std::abs(u(rng)) * (X.cols() - 1))) +=
            1e-3 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    } else {
      X = test::deform(X, amplitude, 0.02, rng);
      if (k % 5 == 0)
        X.col(static_cast<int>(std::abs(u(rng)) * (X.cols() - 1))) += 3e-3 * Eigen::Vector3d::UnitX();
      if (k % 23 == 0) {
        pose = random_pose(rng, Eigen::Vector3d(0.03, 0.0, 0.0), 0.003, 0.5);
      } else if (k % 7 != 0) {  // every seventh step the body stays put (same pose: hits are reused)
        Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
        delta.linear() =
            Eigen::AngleAxisd(0.002, Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
        pose = delta * pose;
        pose.translation() += 1e-4 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      }
    }
    step(k, X, pose);
  }
}

TEST(FrontCollider, EqualsFullQueryAndBruteForceOnRandomMotion) {
  std::mt19937 rng(131);
  const TriangleMesh soft = test::icosphere(2, 0.02, Eigen::Vector3d::Zero());
  const TriangleMesh rigid = test::icosphere(2, 0.015, Eigen::Vector3d::Zero());
  MeshBvh tree(soft.vertices, soft.faces);
  MeshBvh reference_tree(soft.vertices, soft.faces);
  const MeshBvh rigid_tree(rigid.vertices, rigid.faces);
  FrontCollider collider;
  CollisionResult front, full, brute;
  int total_pairs = 0, untested_queries = 0;
  long retested = 0;
  random_motion(rng, soft.vertices, 150,
                [&](int k, const Eigen::Matrix3Xd& X, const Eigen::Isometry3d& pose) {
                  tree.set_vertices(X);
                  collider.collide(tree, rigid_tree, pose, front);
                  reference_tree.refit(X);
                  collide(reference_tree, rigid_tree, pose, CollisionRequest{}, full);
                  collide_brute_force(X, soft.faces, rigid.vertices, rigid.faces, pose, brute);
                  ASSERT_EQ(sorted_pairs(front), sorted_pairs(brute)) << "step " << k;
                  ASSERT_EQ(sorted_pairs(full), sorted_pairs(brute)) << "step " << k;
                  total_pairs += static_cast<int>(brute.pairs.size());
                  const long now = collider.statistics().retested_pairs;
                  untested_queries += now == retested ? 1 : 0;
                  retested = now;
                  // The front covers every leaf pair exactly once, so it never holds more pairs than the tree
                  // pairs.
                  ASSERT_LE(collider.statistics().front_pairs, tree.num_nodes() * rigid_tree.num_nodes());
                  ASSERT_GE(collider.statistics().candidates, static_cast<int>(front.pairs.size()));
                });
  EXPECT_GT(total_pairs, 1000);
  const CoherenceStatistics& st = collider.statistics();
  EXPECT_EQ(st.queries, 150);
  EXPECT_GE(st.full_queries, 1);  // the first query, and regrowths after the jumps
  EXPECT_LT(st.full_queries, 15);
  EXPECT_GT(st.retested_pairs, 0);
  EXPECT_GT(st.compactions, 0);  // the answers above were checked across compactions
}

TEST(FrontCollider, FarSurfacesAreNotTestedAgainUntilTheyHaveMovedByTheirGap) {
  // A sphere 10 mm above a plane creeps down by 0.1 mm per query: the front pairs keep their gaps, so
  // most queries test nothing at all until the sphere is within reach; then the pairs match brute force.
  const TriangleMesh soft = test::icosphere(2, 0.01, Eigen::Vector3d(0.0, 0.0, 0.02));
  const TriangleMesh plane = test::grid_plane(10, 0.05, 0.0);
  MeshBvh tree(soft.vertices, soft.faces);
  const MeshBvh rigid_tree(plane.vertices, plane.faces);
  FrontCollider collider;
  CollisionResult front, brute;
  int quiet = 0;
  long retested = 0;
  for (int k = 0; k < 120; ++k) {
    Eigen::Matrix3Xd X = soft.vertices;
    X.row(2).array() -= 1e-4 * k;
    tree.set_vertices(X);
    collider.collide(tree, rigid_tree, Eigen::Isometry3d::Identity(), front);
    collide_brute_force(X, soft.faces, plane.vertices, plane.faces, Eigen::Isometry3d::Identity(), brute);
    ASSERT_EQ(sorted_pairs(front), sorted_pairs(brute)) << "step " << k;
    quiet += collider.statistics().retested_pairs == retested ? 1 : 0;
    retested = collider.statistics().retested_pairs;
    if (k == 119) {
      EXPECT_GT(brute.pairs.size(), 20u);
    }
  }
  EXPECT_GT(quiet, 30);  // at 10 mm the gaps allow queries with no test at all
  // The first descent, and a fresh one or two once the front has grown near the contact.
  EXPECT_LE(collider.statistics().full_queries, 3);
}

// What slide_along_plane saw.
struct Slide {
  long retests = 0;        // pairs tested again while sliding
  std::size_t pairs = 0;   // intersecting pairs at the end
  long renewed_pairs = 0;  // pairs kept by their separating planes
};

// `soft`, placed 0.3 mm above the plane z = 0 (a 100 mm grid), slides parallel to it by 0.2 mm per
// query, 24 mm in all, then sinks into it by 0.02 mm per query for 30 queries, everything placed by a
// tilted and shifted pose: the clocks use up the gaps of the pairs near the plane within a query or
// two, but the faces keep their distance from the planes that separate them. Every query must equal
// brute force.
void slide_along_plane(const TriangleMesh& soft, Slide& slide) {
  const TriangleMesh plane = test::grid_plane(16, 0.05, 0.0);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1.0, 1.0, 0.0).normalized()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(0.01, -0.02, 0.03);
  const Eigen::Vector3d along = pose.linear() * Eigen::Vector3d(1.0, 0.5, 0.0).normalized();
  const Eigen::Vector3d normal = pose.linear() * Eigen::Vector3d::UnitZ();
  Eigen::Matrix3Xd start = soft.vertices;
  start.row(2).array() += 3e-4 - start.row(2).minCoeff();
  start = pose * start;
  MeshBvh tree(start, soft.faces);
  const MeshBvh rigid_tree(plane.vertices, plane.faces);
  FrontCollider collider;
  CollisionResult front, brute;
  for (int k = 0; k < 150; ++k) {
    const double shift = 2e-4 * std::min(k, 120) - 0.012;
    const double sink = 2e-5 * std::max(k - 120, 0);
    Eigen::Matrix3Xd X = start;
    X.colwise() += shift * along - sink * normal;
    const long before = collider.statistics().retested_pairs;
    tree.set_vertices(X);
    collider.collide(tree, rigid_tree, pose, front);
    collide_brute_force(X, soft.faces, plane.vertices, plane.faces, pose, brute);
    ASSERT_EQ(sorted_pairs(front), sorted_pairs(brute)) << "query " << k;
    if (k < 120) {
      ASSERT_TRUE(brute.pairs.empty()) << "query " << k;
      slide.retests += collider.statistics().retested_pairs - before;
    }
  }
  slide.pairs = brute.pairs.size();
  slide.renewed_pairs = collider.statistics().renewed_pairs;
}

TEST(FrontCollider, FacesSlidingAlongTheirSeparatingPlaneKeepTheirPairsUntested) {
  // One 4 mm face, tilted by 0.1 rad: its pairs are all kept by their planes.
  TriangleMesh soft;
  soft.vertices.resize(3, 3);
  soft.vertices << 0.0, 0.004, 0.0, 0.0, 0.0, 0.004, 0.0, 0.0, 0.004 * std::sin(0.1);
  soft.faces.resize(3, 1);
  soft.faces << 0, 1, 2;
  Slide slide;
  slide_along_plane(soft, slide);
  if (HasFatalFailure()) return;
  EXPECT_GT(slide.pairs, 0u);
  // The clocks alone test a pair again in every query: 119 tests while sliding. The planes keep them
  // instead, renewed many times over the 120 sliding queries.
  EXPECT_LE(slide.retests, 5);
  EXPECT_GT(slide.renewed_pairs, 50);
}

TEST(FrontCollider, SphereSlidingAlongAPlaneKeepsMostPairsUntested) {
  // A sphere of 320 faces: most of its pairs keep their planes; those separated along axes slanted to
  // the motion (bounding-sphere gaps) are tested again.
  Slide slide;
  slide_along_plane(test::icosphere(2, 0.01, Eigen::Vector3d::Zero()), slide);
  if (HasFatalFailure()) return;
  EXPECT_GE(slide.pairs, 10u);
  // The clocks alone: 6,587 tests while sliding; with the planes 661.
  EXPECT_LT(slide.retests, 1000);
}

TEST(FrontCollider, LocalQueriesBetweenProjectionRoundsEqualBruteForce) {
  // As in a contact projection: a general step of the soft sphere and of the body's pose, then rounds in
  // which only a few vertices move (by 0.01-2 mm, so that pairs are kept, tested again in place, and
  // split, and intersecting leaf pairs come and go), with the pose unchanged: those queries are local.
  // A round that moves more than an eighth of the vertices takes the full scan. Every query must equal
  // the tree query (and that brute force), across local and full queries in any order.
  std::mt19937 rng(149);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const TriangleMesh soft = test::icosphere(2, 0.02, Eigen::Vector3d::Zero());
  const TriangleMesh rigid = test::icosphere(2, 0.015, Eigen::Vector3d::Zero());
  const int n = static_cast<int>(soft.vertices.cols());
  std::uniform_int_distribution<int> vertex(0, n - 1);
  MeshBvh tree(soft.vertices, soft.faces);
  MeshBvh reference_tree(soft.vertices, soft.faces);
  const MeshBvh rigid_tree(rigid.vertices, rigid.faces);
  FrontCollider collider;
  CollisionResult front, full, brute;
  Eigen::Matrix3Xd X = soft.vertices;
  Eigen::Isometry3d pose = random_pose(rng, Eigen::Vector3d(0.03, 0.0, 0.0), 0.0, 0.0);
  int local_rounds = 0, few_rounds = 0, total_pairs = 0;
  long split_before = 0;
  // `between`, when given, is set before X: the tree then changes twice between two queries, so the
  // collider cannot take the tree's list of changed vertices and compares them itself.
  auto query = [&](const char* what, int step, int round, const Eigen::Matrix3Xd* between = nullptr) {
    if (between != nullptr) tree.set_vertices(*between);
    tree.set_vertices(X);
    collider.collide(tree, rigid_tree, pose, front);
    reference_tree.refit(X);
    collide(reference_tree, rigid_tree, pose, CollisionRequest{}, full);
    ASSERT_EQ(sorted_pairs(front), sorted_pairs(full)) << what << ", step " << step << ", round " << round;
    // The tree query against brute force on every third query (brute force dominates the test's time,
    // and the sanitizer build runs it too).
    if ((5 * step + round) % 3 == 0) {
      collide_brute_force(X, soft.faces, rigid.vertices, rigid.faces, pose, brute);
      ASSERT_EQ(sorted_pairs(full), sorted_pairs(brute)) << what << ", step " << step << ", round " << round;
    }
    // No pair is reported twice.
    const auto pairs = sorted_pairs(front);
    ASSERT_EQ(std::adjacent_find(pairs.begin(), pairs.end()), pairs.end());
    ASSERT_GE(collider.statistics().candidates, static_cast<int>(front.pairs.size()));
    total_pairs += static_cast<int>(full.pairs.size());
  };
  for (int step = 0; step < 30; ++step) {
    X = test::deform(X, 2e-4, 0.02, rng);
    Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
    delta.linear() =
        Eigen::AngleAxisd(0.002, Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    pose = delta * pose;
    query("general step", step, 0);
    for (int round = 1; round <= 4; ++round) {
      const long local_before = collider.statistics().local_queries;
      // Round 4 of every fifth step moves a sixth of the vertices: more than the local limit.
      const bool many = round == 4 && step % 5 == 0;
      const int moved = many ? n / 6 : 1 + vertex(rng) % 12;
      const double size = round == 3 ? 2e-3 : (round == 2 ? 1e-5 : 3e-4);
      const Eigen::Matrix3Xd before = X;
      Eigen::Matrix3Xd half = X;
      for (int k = 0; k < moved; ++k) {
        const int v = vertex(rng);
        X.col(v) += size * Eigen::Vector3d(u(rng), u(rng), u(rng));
        if (k < moved / 2) half.col(v) = X.col(v);
      }
      // Round 3 sets the tree twice; round 1 of every third step moves nothing at all (no new version).
      if (round == 1 && step % 3 == 0) X = before;
      query(many ? "many vertices" : "few vertices", step, round, round == 3 ? &half : nullptr);
      const long local_now = collider.statistics().local_queries;
      if (many) {
        ASSERT_EQ(local_now, local_before) << "step " << step;
      } else {
        local_rounds += static_cast<int>(local_now - local_before);
        ++few_rounds;
      }
    }
    split_before = collider.statistics().retested_pairs;
  }
  EXPECT_GT(total_pairs, 2000);
  EXPECT_GT(split_before, 0);
  // Every few-vertex round was local: dead pairs are dropped by compactions, not by full scans.
  EXPECT_EQ(local_rounds, few_rounds);
  EXPECT_GT(collider.statistics().compactions, 0);
  EXPECT_EQ(collider.statistics().full_queries, 1);
}

TEST(FrontCollider, IgnoredFacesOptionsAndRestarts) {
  std::mt19937 rng(137);
  const TriangleMesh soft = test::icosphere(3, 0.02, Eigen::Vector3d(0.0, 0.0, 0.015));
  const TriangleMesh plane = test::grid_plane(12, 0.05, 0.0);
  MeshBvh tree(soft.vertices, soft.faces);
  MeshBvh rigid_tree(plane.vertices, plane.faces);
  std::vector<int> ignored;
  std::set<int> ignored_set;
  for (Eigen::Index f = 0; f < soft.faces.cols(); ++f)
    if (soft.vertices(1, soft.faces(0, f)) > 0.0) {
      ignored.push_back(static_cast<int>(f));
      ignored_set.insert(static_cast<int>(f));
    }
  FrontCollider collider;
  collider.set_ignored_faces(ignored);
  EXPECT_EQ(collider.ignored_faces(), ignored);
  CollisionResult front, brute;
  for (int step = 0; step < 20; ++step) {
    const Eigen::Matrix3Xd X = test::deform(soft.vertices, 3e-4, 0.02, rng);
    tree.set_vertices(X);
    if (step == 10) tree.rebuild(X);  // new node ids: the front must start afresh
    if (step == 15) {
      // The rigid mesh moves in its own frame: also a fresh start.
      Eigen::Matrix3Xd P = plane.vertices;
      P.row(2).array() += 1e-3;
      rigid_tree.refit(P);
    }
    collider.collide(tree, rigid_tree, Eigen::Isometry3d::Identity(), front);
    collide_brute_force(X, soft.faces, rigid_tree.vertices(), plane.faces, Eigen::Isometry3d::Identity(),
                        brute);
    std::vector<std::pair<int, int>> expected;
    for (const auto& p : sorted_pairs(brute))
      if (ignored_set.count(p.first) == 0) expected.push_back(p);
    ASSERT_EQ(sorted_pairs(front), expected) << "step " << step;
    ASSERT_GT(expected.size(), 10u);
    ASSERT_LT(expected.size(), brute.pairs.size());
  }
  EXPECT_EQ(collider.statistics().full_queries, 3);  // first query, rebuild of a, change of b
  collider.reset();
  EXPECT_EQ(collider.statistics().queries, 0);
  collider.set_ignored_faces({static_cast<int>(soft.faces.cols())});
  EXPECT_THROW(collider.collide(tree, rigid_tree, Eigen::Isometry3d::Identity(), front), std::out_of_range);
  EXPECT_THROW(collider.set_ignored_faces({-1}), std::out_of_range);
  // Stale rigid boxes are refused.
  rigid_tree.set_vertices(plane.vertices);
  collider.set_ignored_faces({});
  EXPECT_THROW(collider.collide(tree, rigid_tree, Eigen::Isometry3d::Identity(), front), std::logic_error);

  std::string why;
  FrontColliderOptions options;
  EXPECT_TRUE(options.is_valid(&why));
  options.regrow_factor = 0.5;
  EXPECT_FALSE(options.is_valid(&why));
  EXPECT_NE(why.find("regrow_factor"), std::string::npos);
  EXPECT_THROW(FrontCollider{options}, std::invalid_argument);
  ContactDetectorOptions detector_options;
  detector_options.front.regrow_factor = 0.0;
  EXPECT_FALSE(detector_options.is_valid(&why));
  EXPECT_NE(why.find("front"), std::string::npos);
  EXPECT_STREQ(to_string(CoherenceMethod::kFront), "front");
  EXPECT_STREQ(to_string(CoherenceMethod::kCandidates), "candidates");
}

TEST(MeshBvh, PartialChangesRefitOnlyTheirNodesAndEqualAFullRefit) {
  std::mt19937 rng(139);
  std::uniform_int_distribution<int> vertex(0, 161);
  const TriangleMesh soft = test::icosphere(2, 0.02, Eigen::Vector3d::Zero());
  ASSERT_EQ(soft.vertices.cols(), 162);
  MeshBvh lazy(soft.vertices, soft.faces), eager(soft.vertices, soft.faces), full(soft.vertices, soft.faces);
  Eigen::Matrix3Xd X = soft.vertices;
  for (int step = 0; step < 6; ++step) {
    // A few vertices move (as between projection rounds); the first step moves all of them.
    if (step == 0) {
      X = test::deform(X, 0.003, 0.02, rng);
    } else {
      for (int k = 0; k < 3; ++k) X.col(vertex(rng)) += Eigen::Vector3d(1e-3, -2e-3, 5e-4);
    }
    const long version = lazy.version();
    const Eigen::Matrix3Xd before = lazy.vertices();
    lazy.set_vertices(X);
    EXPECT_EQ(lazy.version(), version + 1);
    // The tree lists exactly the vertices that differ, in increasing order.
    std::vector<int> differ;
    for (int v = 0; v < X.cols(); ++v)
      if (X.col(v) != before.col(v)) differ.push_back(v);
    EXPECT_EQ(lazy.changed_vertices(), differ) << "step " << step;
    eager.refit(X);
    // A full refit: every vertex differs from the previous shape, so every node is redone.
    full.refit(X.array() + 1e-3);
    full.refit(X);
    for (int i = 0; i < lazy.num_nodes(); ++i) lazy.fit_node(i);
    for (int i = 0; i < lazy.num_nodes(); ++i) {
      ASSERT_EQ(lazy.node(i).box.To, full.node(i).box.To) << i;
      ASSERT_EQ(lazy.node(i).box.extent, full.node(i).box.extent) << i;
      ASSERT_EQ(eager.node(i).box.To, full.node(i).box.To) << i;
      ASSERT_EQ(eager.node(i).box.extent, full.node(i).box.extent) << i;
      ASSERT_EQ(eager.node(i).radius, full.node(i).radius) << i;
    }
    EXPECT_TRUE(eager.is_fitted());
  }
  // Setting the same vertices again changes nothing: no new version, the fit state and the last change
  // stay.
  const long version = eager.version();
  const std::vector<int> last_change = eager.changed_vertices();
  eager.set_vertices(X);
  EXPECT_EQ(eager.version(), version);
  EXPECT_TRUE(eager.is_fitted());
  EXPECT_EQ(eager.changed_vertices(), last_change);
  const long builds = eager.build_count();
  eager.rebuild(X);
  EXPECT_EQ(eager.build_count(), builds + 1);
  EXPECT_EQ(eager.changed_vertices().size(), static_cast<std::size_t>(X.cols()));  // a build changes all
}

TEST(MeshBvh, NodeByNodeFitEqualsFullRefit) {
  std::mt19937 rng(127);
  const TriangleMesh soft = test::icosphere(2, 0.02, Eigen::Vector3d::Zero());
  MeshBvh lazy(soft.vertices, soft.faces), full(soft.vertices, soft.faces);
  for (int step = 0; step < 3; ++step) {
    const Eigen::Matrix3Xd X = test::deform(soft.vertices, 0.004, 0.02, rng);
    lazy.set_vertices(X);
    full.refit(X);
    for (int i = lazy.num_nodes() - 1; i >= 0; --i) lazy.fit_node(i);
    for (int i = 0; i < lazy.num_nodes(); ++i) {
      ASSERT_EQ(lazy.node(i).box.To, full.node(i).box.To) << i;
      ASSERT_EQ(lazy.node(i).box.extent, full.node(i).box.extent) << i;
      ASSERT_EQ(lazy.node(i).radius, full.node(i).radius) << i;
    }
    EXPECT_FALSE(lazy.is_fitted());  // the FCL model is only synchronised by refit()
  }
}

TEST(CoherentCollider, IgnoredFacesAreLeftOutAndEverythingElseFound) {
  std::mt19937 rng(103);
  const TriangleMesh soft = test::icosphere(3, 0.02, Eigen::Vector3d(0.0, 0.0, 0.015));
  const TriangleMesh plane = test::grid_plane(12, 0.05, 0.0);
  MeshBvh tree(soft.vertices, soft.faces);
  const MeshBvh rigid_tree(plane.vertices, plane.faces);
  std::vector<int> ignored;
  std::set<int> ignored_set;
  for (Eigen::Index f = 0; f < soft.faces.cols(); ++f)
    if (soft.vertices(1, soft.faces(0, f)) > 0.0) {  // every face on one side (y > 0)
      ignored.push_back(static_cast<int>(f));
      ignored_set.insert(static_cast<int>(f));
    }
  CoherentCollider collider;
  collider.set_ignored_faces(ignored);
  CollisionResult coherent, brute;
  for (int step = 0; step < 20; ++step) {
    const Eigen::Matrix3Xd X = test::deform(soft.vertices, 3e-4, 0.02, rng);
    tree.set_vertices(X);
    collider.collide(tree, rigid_tree, Eigen::Isometry3d::Identity(), coherent);
    collide_brute_force(X, soft.faces, plane.vertices, plane.faces, Eigen::Isometry3d::Identity(), brute);
    std::vector<std::pair<int, int>> expected;
    for (const auto& p : sorted_pairs(brute))
      if (ignored_set.count(p.first) == 0) expected.push_back(p);
    ASSERT_EQ(sorted_pairs(coherent), expected) << "step " << step;
    ASSERT_GT(expected.size(), 10u);
    ASSERT_LT(expected.size(), brute.pairs.size());
  }
  collider.set_ignored_faces({static_cast<int>(soft.faces.cols())});
  EXPECT_THROW(collider.collide(tree, rigid_tree, Eigen::Isometry3d::Identity(), coherent),
               std::out_of_range);
  EXPECT_THROW(collider.set_ignored_faces({-1}), std::out_of_range);
}

TEST(CoherentCollider, OptionsAndStaleTrees) {
  std::string why;
  CoherentColliderOptions options;
  EXPECT_TRUE(options.is_valid(&why));
  options.margin = 0.0;
  EXPECT_FALSE(options.is_valid(&why));
  EXPECT_NE(why.find("margin"), std::string::npos);
  EXPECT_THROW(CoherentCollider{options}, std::invalid_argument);
  options = CoherentColliderOptions();
  options.rebuild_fraction = 1.5;
  EXPECT_FALSE(options.is_valid(&why));
  EXPECT_NE(why.find("rebuild_fraction"), std::string::npos);

  // A tree moved by set_vertices() is refused by collide() until refitted, and refit() is then exact.
  std::mt19937 rng(107);
  const TriangleMesh soft = test::icosphere(2, 0.02, Eigen::Vector3d::Zero());
  const TriangleMesh rigid = test::icosphere(1, 0.015, Eigen::Vector3d(0.03, 0.0, 0.0));
  MeshBvh tree(soft.vertices, soft.faces);
  const MeshBvh rigid_tree(rigid.vertices, rigid.faces);
  const Eigen::Matrix3Xd X = test::deform(soft.vertices, 0.004, 0.02, rng);
  const long version = tree.version();
  tree.set_vertices(X);
  EXPECT_FALSE(tree.is_fitted());
  EXPECT_GT(tree.version(), version);
  CollisionResult a, b;
  EXPECT_THROW(collide(tree, rigid_tree, Eigen::Isometry3d::Identity(), CollisionRequest{}, a),
               std::logic_error);
  tree.refit();
  EXPECT_TRUE(tree.is_fitted());
  collide(tree, rigid_tree, Eigen::Isometry3d::Identity(), CollisionRequest{}, a);
  const MeshBvh rebuilt(X, soft.faces);
  collide(rebuilt, rigid_tree, Eigen::Isometry3d::Identity(), CollisionRequest{}, b);
  EXPECT_EQ(sorted_pairs(a), sorted_pairs(b));
  EXPECT_THROW(tree.set_vertices(Eigen::Matrix3Xd::Zero(3, 4)), std::invalid_argument);
}

TEST(ClosestPointTree, HintGivesTheSameAnswerBitForBit) {
  std::mt19937 rng(109);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const TriangleMesh sphere = test::icosphere(3, 0.02, Eigen::Vector3d::Zero());
  const ClosestPointTree tree(sphere.vertices, sphere.faces);
  std::uniform_int_distribution<int> face(0, static_cast<int>(sphere.faces.cols()) - 1);
  int nearby_hints = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p = 0.03 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const ClosestPoint plain = tree.closest_point(p);
    // Random hints, the right face, and a neighbour's face (the warm start of the next step).
    const int last = static_cast<int>(sphere.faces.cols()) - 1;
    const int hint = i % 3 == 0 ? face(rng) : (i % 3 == 1 ? plain.face : last - plain.face);
    nearby_hints += hint == plain.face ? 1 : 0;
    const ClosestPoint hinted = tree.closest_point(p, -1.0, hint);
    ASSERT_EQ(hinted.face, plain.face) << i;
    ASSERT_EQ(hinted.squared_distance, plain.squared_distance) << i;
    ASSERT_EQ(hinted.barycentric, plain.barycentric) << i;
    // With a cut-off, the hint never admits anything beyond it.
    const ClosestPoint cut = tree.closest_point(p, 0.002, hint);
    const ClosestPoint cut_plain = tree.closest_point(p, 0.002);
    ASSERT_EQ(cut.face, cut_plain.face) << i;
  }
  EXPECT_GT(nearby_hints, 600);
  EXPECT_THROW(tree.closest_point(Eigen::Vector3d::Zero(), -1.0, static_cast<int>(sphere.faces.cols())),
               std::invalid_argument);
}

// Everything a detection reports, in a canonical order, for comparing two detectors.
struct Canonical {
  std::vector<std::tuple<int, int, int>> pairs;
  std::vector<std::tuple<int, int, int, double>> vertices;  // body, vertex, rigid face, depth
  std::vector<std::tuple<int, int, int, double>> features;  // body, face, rigid face, gap
  std::vector<std::tuple<int, int, double>> contour;        // body, edge, s
  explicit Canonical(const ContactResult& r) {
    for (const auto& p : r.pairs) pairs.emplace_back(p.body, p.deforming_face, p.rigid_face);
    for (const auto& c : r.vertices) vertices.emplace_back(c.body, c.vertex, c.rigid_face, c.depth);
    for (const auto& c : r.features) features.emplace_back(c.body, c.face, c.rigid_face, c.gap);
    for (const auto& c : r.contour) contour.emplace_back(c.body, c.edge, c.s);
    std::sort(pairs.begin(), pairs.end());
    std::sort(vertices.begin(), vertices.end());
    std::sort(features.begin(), features.end());
    std::sort(contour.begin(), contour.end());
  }
};

class CoherentDetection : public ::testing::TestWithParam<CoherenceMethod> {};

TEST_P(CoherentDetection, EqualsFullDetection) {
  std::mt19937 rng(113);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const TriangleMesh soft = test::icosphere(3, 0.02, Eigen::Vector3d(0.0, 0.0, 0.017));
  const TriangleMesh plane = test::grid_plane(10, 0.05, 0.0);
  const TriangleMesh ball = test::icosphere(2, 0.012, Eigen::Vector3d::Zero());
  ContactDetectorOptions full_options;
  full_options.temporal_coherence = false;
  ContactDetectorOptions coherent_options;
  coherent_options.coherence_method = GetParam();
  ContactDetector coherent(soft.vertices, soft.faces, coherent_options);
  ContactDetector full(soft.vertices, soft.faces, full_options);
  for (ContactDetector* d : {&coherent, &full}) {
    d->add_rigid_body(plane.vertices, plane.faces, "plane");
    d->add_rigid_body(ball.vertices, ball.faces, "ball");
  }
  ContactResult a, b;
  Eigen::Matrix3Xd X = soft.vertices;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0.026, 0.0, 0.02);
  int total_vertices = 0;
  for (int step = 0; step < 60; ++step) {
    X = test::deform(X, step % 13 == 0 ? 2e-3 : 6e-5, 0.02, rng);
    X.row(2).array() -= 2e-5;  // sinking slowly into the plane
    pose.translation() += 1e-4 * Eigen::Vector3d(-1.0 + 0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng));
    pose.linear() = Eigen::AngleAxisd(0.001 * step, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (ContactDetector* d : {&coherent, &full}) {
      d->set_pose(1, pose);
      d->update(X);
    }
    coherent.detect(a);
    full.detect(b);
    const Canonical ca(a), cb(b);
    ASSERT_EQ(ca.pairs, cb.pairs) << "step " << step;
    ASSERT_EQ(ca.vertices, cb.vertices) << "step " << step;
    ASSERT_EQ(ca.features, cb.features) << "step " << step;
    ASSERT_EQ(ca.contour, cb.contour) << "step " << step;
    ASSERT_EQ(a.max_depth, b.max_depth) << "step " << step;
    if (step % 4 == 3) {
      // The projection rounds (re-detections with only the projected vertices moved) agree too.
      Eigen::Matrix3Xd Xa = X, Xb = X;
      ContactProjection pa, pb;
      ProjectionSummary sa, sb;
      pa.apply(coherent, Xa, nullptr, &sa);
      pb.apply(full, Xb, nullptr, &sb);
      ASSERT_EQ(sa.iterations, sb.iterations) << "step " << step;
      ASSERT_EQ(sa.projected_vertices, sb.projected_vertices) << "step " << step;
      ASSERT_EQ(sa.projected_features, sb.projected_features) << "step " << step;
      ASSERT_LE((Xa - Xb).cwiseAbs().maxCoeff(), 1e-15) << "step " << step;
      ASSERT_EQ(sa.final_max_depth, sb.final_max_depth) << "step " << step;
    }
    total_vertices += static_cast<int>(a.vertices.size());
  }
  EXPECT_GT(total_vertices, 200);
  EXPECT_GT(coherent.coherence_statistics(0).queries, coherent.coherence_statistics(0).full_queries * 3);
  EXPECT_GT(coherent.coherence_statistics(1).queries, coherent.coherence_statistics(1).full_queries * 3);
}

INSTANTIATE_TEST_SUITE_P(ContactDetector, CoherentDetection,
                         ::testing::Values(CoherenceMethod::kFront, CoherenceMethod::kCandidates),
                         [](const ::testing::TestParamInfo<CoherenceMethod>& info) {
                           return std::string(to_string(info.param));
                         });

TEST(ContactDetector, IgnoredVerticesAreNotPushedOutOfTheirBody) {
  // A sphere sunk 5 mm into a plane; its lowest vertices are "attached" to the plane's body.
  const TriangleMesh sphere = test::icosphere(3, 0.02, Eigen::Vector3d(0.0, 0.0, 0.015));
  const TriangleMesh plane = test::grid_plane(10, 0.05, 0.0);
  std::vector<int> attached;
  std::set<int> below, attached_set;
  for (Eigen::Index v = 0; v < sphere.vertices.cols(); ++v) {
    const double z = sphere.vertices(2, v);
    if (z < -0.003) {
      attached.push_back(static_cast<int>(v));
      attached_set.insert(static_cast<int>(v));
    }
    if (z < -1e-9) below.insert(static_cast<int>(v));
  }
  ASSERT_GT(attached.size(), 5u);
  for (const int mode : {0, 1, 2}) {  // front, candidates, no coherence
    const bool coherence = mode < 2;
    ContactDetectorOptions options;
    options.temporal_coherence = coherence;
    options.coherence_method = mode == 0 ? CoherenceMethod::kFront : CoherenceMethod::kCandidates;
    ContactDetector detector(sphere.vertices, sphere.faces, options);
    const int body = detector.add_rigid_body(plane.vertices, plane.faces, "plane");
    detector.set_ignored_vertices(body, attached);
    EXPECT_GT(detector.num_ignored_faces(body), static_cast<int>(attached.size()));
    ContactResult result;
    detector.detect(result);
    std::set<int> found;
    for (const auto& c : result.vertices) found.insert(c.vertex);
    // Exactly the vertices below the plane that are not attached (the ring between the attached cap and
    // the contour), reached by the flood fill from the contour without crossing the attached ones.
    std::set<int> expected;
    for (const int v : below)
      if (attached_set.count(v) == 0) expected.insert(v);
    EXPECT_EQ(found, expected) << "mode " << mode;
    EXPECT_GT(expected.size(), 10u);
    for (const auto& p : result.pairs)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(attached_set.count(sphere.faces(k, p.deforming_face)), 0u);
    // Projection moves the free ring onto the plane and leaves the attached cap where it is.
    Eigen::Matrix3Xd X = sphere.vertices;
    ContactProjection projection;
    ProjectionSummary summary;
    EXPECT_TRUE(projection.apply(detector, X, nullptr, &summary)) << summary.brief_report();
    for (const int v : attached) EXPECT_TRUE(X.col(v) == sphere.vertices.col(v)) << v;
    for (const int v : expected) EXPECT_GE(X(2, v), 0.0);
    // Without the attachment the whole cap is pushed out.
    detector.set_ignored_vertices(body, {});
    EXPECT_EQ(detector.num_ignored_faces(body), 0);
    detector.update(sphere.vertices);
    detector.detect(result);
    EXPECT_EQ(result.vertices.size(), below.size());
    EXPECT_THROW(detector.set_ignored_vertices(body, {static_cast<int>(sphere.vertices.cols())}),
                 std::out_of_range);
    EXPECT_THROW(detector.set_ignored_vertices(body + 1, {}), std::out_of_range);
  }
}

}  // namespace
}  // namespace glossa::contact

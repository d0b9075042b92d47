// Slow (brute force over 3.7 million triangle pairs): the tree query on the real anatomy beside the
// project (../shared/data/artisynth-tongue), the ArtiSynth tongue surface pushed 6 mm up into the hard
// palate and the Badin jaw, equals brute force. Skips when the data is absent.

#include <gtest/gtest.h>

#include <algorithm>
#include <glossa/contact/closest_point.hpp>
#include <glossa/contact/collision.hpp>
#include <glossa/contact/contact_detector.hpp>
#include <glossa/contact/contact_projection.hpp>
#include <set>
#include <utility>
#include <vector>

#include "contact_test_meshes.hpp"
#include "glossa_test_data.hpp"

namespace glossa::contact {
namespace {

using test::sorted_pairs;

using Anatomy = test::ArtisynthAnatomy;

TEST(ArtisynthContactSlow, TreeQueryEqualsBruteForce) {
  GLOSSA_REQUIRE_DATA(dir, "artisynth-tongue");
  const Anatomy a(dir);
  MeshBvh tongue(a.tongue.vertices, a.tongue.faces);
  tongue.refit(a.raised);
  for (const TriangleMesh* body : {&a.palate, &a.jaw}) {
    const MeshBvh tree(body->vertices, body->faces);
    CollisionResult fast, brute;
    collide(tongue, tree, Eigen::Isometry3d::Identity(), CollisionRequest{}, fast);
    collide_brute_force(a.raised, a.tongue.faces, body->vertices, body->faces, Eigen::Isometry3d::Identity(),
                        brute);
    EXPECT_EQ(sorted_pairs(fast), sorted_pairs(brute));
    EXPECT_GT(brute.pairs.size(), 10u);
  }
}

}  // namespace
}  // namespace glossa::contact

#include <gtest/gtest.h>

#include <algorithm>
#include <glossa/contact/collision.hpp>
#include <glossa/contact/mesh_bvh.hpp>
#include <random>
#include <utility>
#include <vector>

#include "contact_test_meshes.hpp"

namespace glossa::contact {
namespace {

using test::sorted_pairs;

TEST(Collide, TreeEqualsBruteForceOnRandomDeformations) {
  std::mt19937 rng(17);
  TriangleMesh soft = test::icosphere(2, 0.02, Eigen::Vector3d(0.0, 0.0, 0.0));
  const TriangleMesh rigid = test::icosphere(2, 0.015, Eigen::Vector3d::Zero());
  MeshBvh soft_tree(soft.vertices, soft.faces);
  const MeshBvh rigid_tree(rigid.vertices, rigid.faces);
  CollisionResult tree_result, brute_result;
  int total_pairs = 0;
  for (int step = 0; step < 8; ++step) {
    // A wobbling, deforming sphere against a rotated and shifted rigid sphere.
    const Eigen::Matrix3Xd X = test::deform(soft.vertices, 0.003, 0.02, rng);
    soft_tree.refit(X);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = test::random_rotation(rng);
    pose.translation() = Eigen::Vector3d(0.028 + 0.001 * step, 0.002, -0.001);
    collide(soft_tree, rigid_tree, pose, CollisionRequest{}, tree_result);
    collide_brute_force(X, soft.faces, rigid.vertices, rigid.faces, pose, brute_result);
    EXPECT_EQ(sorted_pairs(tree_result), sorted_pairs(brute_result)) << "step " << step;
    EXPECT_LT(tree_result.triangle_tests, brute_result.triangle_tests / 10);
    total_pairs += static_cast<int>(brute_result.pairs.size());
  }
  EXPECT_GT(total_pairs, 100);  // the configurations do intersect
}

TEST(Collide, RefitGivesTheSameAnswersAsRebuild) {
  std::mt19937 rng(23);
  const TriangleMesh soft = test::icosphere(3, 0.02, Eigen::Vector3d::Zero());
  const TriangleMesh plane = test::grid_plane(10, 0.05, -0.012);
  MeshBvh refitted(soft.vertices, soft.faces);
  const MeshBvh rigid(plane.vertices, plane.faces);
  Eigen::Matrix3Xd X = soft.vertices;
  CollisionResult a, b;
  for (int step = 0; step < 10; ++step) {
    // Large cumulative deformation: squash and stretch far from the build shape.
    X = test::deform(X, 0.002, 0.03, rng);
    X.row(2) *= 1.03;
    refitted.refit(X);
    const MeshBvh rebuilt(X, soft.faces);
    collide(refitted, rigid, Eigen::Isometry3d::Identity(), CollisionRequest{}, a);
    collide(rebuilt, rigid, Eigen::Isometry3d::Identity(), CollisionRequest{}, b);
    EXPECT_EQ(sorted_pairs(a), sorted_pairs(b)) << "step " << step;
  }
  EXPECT_GT(a.pairs.size(), 0u);
}

TEST(MeshBvh, RefittedBoxesContainTheirTriangles) {
  std::mt19937 rng(29);
  const TriangleMesh soft = test::icosphere(2, 1.0, Eigen::Vector3d::Zero());
  MeshBvh tree(soft.vertices, soft.faces);
  const Eigen::Matrix3Xd X = test::deform(soft.vertices, 0.3, 1.0, rng);
  tree.refit(X);
  // Every box holds the corners of every face under it, and leaves hold exactly their own face.
  for (int i = 0; i < tree.num_nodes(); ++i) {
    const MeshBvh::Node& node = tree.node(i);
    auto inside = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector3d d = node.box.axis.transpose() * (p - node.box.To);
      return (d.cwiseAbs() - node.box.extent).maxCoeff() <= 1e-14;
    };
    for (int k = node.first_face; k < node.first_face + node.num_faces; ++k) {
      const int f = tree.leaf_order()[k];
      for (int c = 0; c < 3; ++c) EXPECT_TRUE(inside(X.col(soft.faces(c, f)))) << "node " << i;
    }
    if (tree.is_leaf(i)) {
      EXPECT_EQ(node.num_faces, 1);
      EXPECT_EQ(tree.leaf_order()[node.first_face], tree.leaf_face(i));
    }
  }
  EXPECT_EQ(tree.node(0).num_faces, tree.num_faces());
  EXPECT_EQ(tree.num_nodes(), 2 * tree.num_faces() - 1);
  EXPECT_THROW(tree.refit(Eigen::Matrix3Xd::Zero(3, 5)), std::invalid_argument);
}

TEST(Collide, MaxPairsStopsEarly) {
  const TriangleMesh a = test::icosphere(2, 1.0, Eigen::Vector3d::Zero());
  const TriangleMesh b = test::grid_plane(8, 2.0, 0.0);
  const MeshBvh ta(a.vertices, a.faces), tb(b.vertices, b.faces);
  CollisionResult result;
  CollisionRequest request;
  request.max_pairs = 1;
  collide(ta, tb, Eigen::Isometry3d::Identity(), request, result);
  EXPECT_EQ(result.pairs.size(), 1u);
  EXPECT_TRUE(result.truncated);
  request.max_pairs = -1;
  std::string why;
  EXPECT_FALSE(request.is_valid(&why));
  EXPECT_NE(why.find("max_pairs"), std::string::npos);
  EXPECT_THROW(collide(ta, tb, Eigen::Isometry3d::Identity(), request, result), std::invalid_argument);
}

}  // namespace
}  // namespace glossa::contact

#pragma once
// Small meshes built in code for the fem-core tests (no files needed).

#include <Eigen/Core>
#include <cmath>
#include <utility>
#include <vector>

#include "glossa/fem/force_field.hpp"
#include "glossa/fem/mesh.hpp"

namespace glossa::fem::testing {

// A structured nx × ny × nz hex8 block over [0, size], node (i, j, k) at index i + (nx+1)(j + (ny+1)k).
inline VolumeMesh block_mesh(int nx, int ny, int nz, const Eigen::Vector3d& size) {
  return make_box_mesh(Eigen::Vector3i(nx, ny, nz), Eigen::Vector3d::Zero(), size);
}

inline int block_node(int nx, int ny, int i, int j, int k) { return i + (nx + 1) * (j + (ny + 1) * k); }

// Nodes of a block mesh whose coordinate `axis` equals `value` (to 1e-12 relative to the extent).
inline std::vector<int> nodes_where(const VolumeMesh& mesh, int axis, double value) {
  std::vector<int> out;
  for (int i = 0; i < mesh.node_count(); ++i) {
    if (std::abs(mesh.nodes(axis, i) - value) < 1e-9) out.push_back(i);
  }
  return out;
}

// Moves every node by a smooth, small, deterministic perturbation (keeps element Jacobians positive).
inline void distort(VolumeMesh& mesh, double amount) {
  for (int i = 0; i < mesh.node_count(); ++i) {
    const Eigen::Vector3d p = mesh.nodes.col(i);
    mesh.nodes.col(i) += amount * Eigen::Vector3d(std::sin(3.1 * p.y() + 1.3 * p.z() + 0.7 * i),
                                                  std::cos(2.3 * p.x() + 0.9 * p.z() + 1.1 * i),
                                                  std::sin(1.7 * p.x() + 2.9 * p.y() + 0.3 * i));
  }
}

// MacNeal & Harder 1985 patch (REFERENCES §3): the unit cube cut into 7 distorted hexahedra, the 8 cube
// corners (nodes 0–7) and 8 interior nodes (8–15); element 0 is the inner hexahedron.
inline VolumeMesh macneal_harder_patch() {
  VolumeMesh mesh;
  const double inner[8][3] = {{0.249, 0.342, 0.192}, {0.826, 0.288, 0.288}, {0.850, 0.649, 0.263},
                              {0.273, 0.750, 0.230}, {0.320, 0.186, 0.643}, {0.677, 0.305, 0.683},
                              {0.788, 0.693, 0.644}, {0.165, 0.745, 0.702}};
  const double outer[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                              {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  mesh.nodes.resize(3, 16);
  for (int i = 0; i < 8; ++i) {
    mesh.nodes.col(i) << outer[i][0], outer[i][1], outer[i][2];
    mesh.nodes.col(8 + i) << inner[i][0], inner[i][1], inner[i][2];
  }
  mesh.elements.push_back({ElementType::kHex8, {{8, 9, 10, 11, 12, 13, 14, 15}}});
  const int faces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4},
                           {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  for (const auto& f : faces) {
    Element e{ElementType::kHex8, {{f[0], f[1], f[2], f[3], 8 + f[0], 8 + f[1], 8 + f[2], 8 + f[3]}}};
    if (signed_volume(mesh.nodes, e) < 0.0) {
      e.nodes = {{8 + f[0], 8 + f[1], 8 + f[2], 8 + f[3], f[0], f[1], f[2], f[3]}};
    }
    mesh.elements.push_back(e);
  }
  return mesh;
}

// One element of each linear type, not touching each other, all positive in VTK order.
inline VolumeMesh mixed_mesh() {
  VolumeMesh m;
  std::vector<Eigen::Vector3d> p = {// hex8
                                    {0, 0, 0},
                                    {1, 0, 0},
                                    {1.1, 1, 0.1},
                                    {0, 0.9, 0},
                                    {0, 0, 1},
                                    {1, 0.1, 1.2},
                                    {1, 1, 1},
                                    {-0.1, 1, 0.9},
                                    // tet4
                                    {3, 0, 0},
                                    {4, 0, 0},
                                    {3, 1, 0},
                                    {3.2, 0.3, 1},
                                    // wedge6: 0-1-2 clockwise seen from 3-4-5 (VTK)
                                    {6, 0, 0},
                                    {6, 1, 0},
                                    {7, 0, 0},
                                    {6, 0, 1},
                                    {6.1, 1, 1.1},
                                    {7, 0, 0.9},
                                    // pyramid5
                                    {9, 0, 0},
                                    {10, 0, 0},
                                    {10, 1, 0},
                                    {9, 1, 0},
                                    {9.5, 0.4, 0.8}};
  m.nodes.resize(3, static_cast<int>(p.size()));
  for (std::size_t i = 0; i < p.size(); ++i) m.nodes.col(static_cast<int>(i)) = 0.01 * p[i];
  Element hex{ElementType::kHex8, {{0, 1, 2, 3, 4, 5, 6, 7}}};
  Element tet{ElementType::kTet4, {{8, 9, 10, 11, -1, -1, -1, -1}}};
  Element wedge{ElementType::kWedge6, {{12, 13, 14, 15, 16, 17, -1, -1}}};
  Element pyramid{ElementType::kPyramid5, {{18, 19, 20, 21, 22, -1, -1, -1}}};
  m.elements = {hex, tet, wedge, pyramid};
  return m;
}

// Linear springs tying listed nodes to anchors: f = −k (x − anchor), K = k I, no damping.
class AnchorSprings final : public ForceField {
 public:
  AnchorSprings(std::vector<int> nodes, Eigen::Matrix3Xd anchors, double k)
      : nodes_(std::move(nodes)), anchors_(std::move(anchors)), k_(k) {}
  void declare_pattern(std::vector<std::pair<int, int>>& pairs) const override {
    for (int i : nodes_) pairs.emplace_back(i, i);
  }
  void add_forces(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd&, Eigen::Matrix3Xd& f,
                  BlockAccumulator* stiffness, BlockAccumulator*) const override {
    for (std::size_t a = 0; a < nodes_.size(); ++a) {
      const int i = nodes_[a];
      f.col(i) -= k_ * (x.col(i) - anchors_.col(static_cast<int>(a)));
      if (stiffness != nullptr) stiffness->add_block(i, i, k_ * Eigen::Matrix3d::Identity());
    }
  }

 private:
  std::vector<int> nodes_;
  Eigen::Matrix3Xd anchors_;
  double k_;
};

}  // namespace glossa::fem::testing

#pragma once
// Test surfaces and helpers for the contact tests: icospheres, planar grids, tetrahedra, the ArtiSynth
// anatomy, sorted collision pairs.

#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <glossa/contact/collision.hpp>
#include <glossa/contact/triangle_mesh.hpp>
#include <map>
#include <random>
#include <utility>
#include <vector>

namespace glossa::contact::test {

// Icosphere of `subdivisions` levels (20·4^s faces), outward counter-clockwise faces.
inline TriangleMesh icosphere(int subdivisions, double radius, const Eigen::Vector3d& centre) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      mid[key] = static_cast<int>(v.size()) - 1;
      return static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> g;
    for (const auto& tri : f) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      g.emplace_back(tri[0], a, c);
      g.emplace_back(tri[1], b, a);
      g.emplace_back(tri[2], c, b);
      g.emplace_back(a, b, c);
    }
    f = g;
  }
  TriangleMesh mesh;
  mesh.vertices.resize(3, static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) mesh.vertices.col(i) = centre + radius * v[i];
  mesh.faces.resize(3, static_cast<Eigen::Index>(f.size()));
  for (std::size_t i = 0; i < f.size(); ++i) mesh.faces.col(i) = f[i];
  return mesh;
}

// Square grid in the plane z = height, [−half, half]², n × n cells, normals +z.
inline TriangleMesh grid_plane(int n, double half, double height) {
  TriangleMesh mesh;
  mesh.vertices.resize(3, (n + 1) * (n + 1));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      mesh.vertices.col(j * (n + 1) + i) =
          Eigen::Vector3d(-half + 2 * half * i / n, -half + 2 * half * j / n, height);
  mesh.faces.resize(3, 2 * n * n);
  int f = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      mesh.faces.col(f++) = Eigen::Vector3i(a, b, d);
      mesh.faces.col(f++) = Eigen::Vector3i(a, d, c);
    }
  return mesh;
}

// A uniformly random rotation (from a random unit quaternion).
inline Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  q.normalize();
  return q.toRotationMatrix();
}

// Smooth random deformation: each vertex moves by a sum of a few sinusoids of amplitude `amplitude`.
inline Eigen::Matrix3Xd deform(const Eigen::Matrix3Xd& V, double amplitude, double wavelength,
                               std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix3d k;
  Eigen::Matrix3d a;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      k(i, j) = u(rng) * 2.0 * M_PI / wavelength;
      a(i, j) = u(rng) * amplitude;
    }
  Eigen::Matrix3Xd out = V;
  for (Eigen::Index c = 0; c < V.cols(); ++c)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) out(i, c) += a(i, j) * std::sin(k.row(j).dot(V.col(c)) + j);
  return out;
}

// The face pairs of a collision result, sorted (queries are compared as sets).
inline std::vector<std::pair<int, int>> sorted_pairs(const CollisionResult& r) {
  std::vector<std::pair<int, int>> out;
  for (const auto& p : r.pairs) out.emplace_back(p.face_a, p.face_b);
  std::sort(out.begin(), out.end());
  return out;
}

// tongue.obj, palate1.obj and the Badin jaw (millimetres → metres) of the ArtiSynth data in `dir`, and
// the tongue raised 6 mm into the palate.
struct ArtisynthAnatomy {
  TriangleMesh tongue, palate, jaw;
  Eigen::Matrix3Xd raised;
  explicit ArtisynthAnatomy(const std::filesystem::path& dir)
      : tongue(read_obj((dir / "tongue.obj").string())),
        palate(read_obj((dir / "palate1.obj").string())),
        jaw(read_obj((dir / "badinjaw.obj").string(), 1e-3)) {
    raised = tongue.vertices;
    raised.row(2).array() += 0.006;
  }
};

}  // namespace glossa::contact::test

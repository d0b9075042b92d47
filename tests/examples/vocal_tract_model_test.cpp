#include "glossa/vocal_tract/vocal_tract_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "glossa_test_data.hpp"

namespace vt = glossa::vocal_tract;

namespace {

const vt::VocalTractModel& rest_model() {
  static const vt::VocalTractModel m = vt::build_vocal_tract();
  return m;
}

}  // namespace

TEST(Airway, SeventeenCentimetresAndAtLeastFortyRings) {
  const vt::AirwayRings& a = rest_model().airway;
  EXPECT_GE(a.ring_count, 40);
  EXPECT_EQ(a.vertices.cols(), a.ring_count * a.ring_size);
  EXPECT_NEAR(a.length(), 0.17, 0.002);
  // Glottis at the bottom of the pharynx, lips in front.
  EXPECT_LT(a.centres(2, 0), rest_model().hyoid.vertices.row(2).minCoeff());
  EXPECT_NEAR(a.centres(0, a.ring_count - 1), vt::LipParameters{}.front_x, 0.001);
  for (int r = 1; r < a.ring_count; ++r) EXPECT_GT(a.arc_length(r), a.arc_length(r - 1));
}

TEST(Airway, RestAreaFunctionIsThatOfANeutralVowel) {
  const vt::AirwayRings& a = rest_model().airway;
  double mean = 0.0;
  for (int r = 0; r < a.ring_count; ++r) {
    EXPECT_GT(a.areas(r), 1.0e-4) << "ring " << r;
    EXPECT_LT(a.areas(r), 8.0e-4) << "ring " << r;
    mean += a.areas(r) / a.ring_count;
  }
  EXPECT_GT(mean, 2.5e-4);
  EXPECT_LT(mean, 5.5e-4);
}

TEST(Airway, RingAreaIsThePolygonArea) {
  const vt::AirwayRings& a = rest_model().airway;
  for (int r = 0; r < a.ring_count; ++r) {
    // Shoelace area of the ring projected on its plane, against the stored value.
    const Eigen::Vector3d t = a.tangents.col(r);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int k = 0; k < a.ring_size; ++k) {
      sum +=
          a.vertices.col(r * a.ring_size + k).cross(a.vertices.col(r * a.ring_size + (k + 1) % a.ring_size));
    }
    EXPECT_NEAR(0.5 * sum.dot(t), a.areas(r), 1e-9)
        << "ring " << r << " (also checks counter-clockwise order)";
  }
}

TEST(Airway, WallsAreTongueGlossPalatePharynxAndLips) {
  const vt::AirwayRings& a = rest_model().airway;
  std::set<vt::WallSurface> seen(a.wall.begin(), a.wall.end());
  for (vt::WallSurface w : {vt::WallSurface::kTongue, vt::WallSurface::kPalate, vt::WallSurface::kPharynx,
                            vt::WallSurface::kLips}) {
    EXPECT_TRUE(seen.count(w)) << vt::to_string(w);
  }
  // Registration (seed 000): vertices labelled tongue lie on the tongue surface.
  const vt::TongueShape& shape = rest_model().shape;
  int tongue_vertices = 0;
  for (int v = 0; v < a.vertices.cols(); ++v) {
    if (a.wall[static_cast<std::size_t>(v)] != vt::WallSurface::kTongue) continue;
    ++tongue_vertices;
    EXPECT_NEAR(shape.value(a.vertices.col(v)), 0.0, 0.02) << "vertex " << v;
  }
  EXPECT_GT(tongue_vertices, 100);
  const vt::EdgeTopology topo = vt::edge_topology(a.surface());
  EXPECT_EQ(topo.boundary_edges, 2 * a.ring_size);  // open at glottis and lips only
  EXPECT_TRUE(topo.consistently_oriented());
}

TEST(Jaw, RotationMovesAttachmentsRigidlyAboutTheTmjAxis) {
  const vt::VocalTractModel& m = rest_model();
  const vt::JawParameters jp;
  const double angle = 0.15;
  const Eigen::Isometry3d pose = vt::jaw_pose(jp, angle);
  ASSERT_GE(m.jaw_nodes.size(), 2u);
  // Distances between attachments are preserved; the pivot and the axis stay put.
  for (std::size_t i = 0; i + 1 < m.jaw_nodes.size(); ++i) {
    const Eigen::Vector3d a = m.tongue_mesh.nodes.col(m.jaw_nodes[i]),
                          b = m.tongue_mesh.nodes.col(m.jaw_nodes[i + 1]);
    EXPECT_NEAR((pose * a - pose * b).norm(), (a - b).norm(), 1e-12);
    // Every point turns by the same angle about the axis: its distance to the axis is kept.
    const Eigen::Vector3d r = a - jp.tmj_pivot, rp = pose * a - jp.tmj_pivot;
    EXPECT_NEAR(std::hypot(rp.x(), rp.z()), std::hypot(r.x(), r.z()), 1e-12);
    EXPECT_NEAR(rp.y(), r.y(), 1e-12);
  }
  EXPECT_LT((pose * jp.tmj_pivot - jp.tmj_pivot).norm(), 1e-12);
  EXPECT_NEAR(pose.rotation().determinant(), 1.0, 1e-12);
  // Opening lowers the incisors by about angle × lever arm.
  const Eigen::Vector3d incisor = pose * jp.lower_incisor;
  const double lever =
      std::hypot(jp.lower_incisor.x() - jp.tmj_pivot.x(), jp.lower_incisor.z() - jp.tmj_pivot.z());
  EXPECT_LT(incisor.z(), jp.lower_incisor.z() - 0.8 * angle * lever);
  EXPECT_NEAR((incisor - jp.lower_incisor).norm(), 2.0 * lever * std::sin(angle / 2.0), 1e-12);
}

TEST(Jaw, OpeningTheJawOpensTheMouth) {
  vt::VocalTractParameters p;
  p.jaw_angle = 0.12;
  const vt::VocalTractModel open = vt::build_vocal_tract(p);
  const vt::AirwayRings& a0 = rest_model().airway;
  const vt::AirwayRings& a1 = open.airway;
  // The lower lip and the mandible moved down; the lip opening (last rings) grew.
  EXPECT_LT(open.lips.lower.vertices.row(2).maxCoeff(),
            rest_model().lips.lower.vertices.row(2).maxCoeff() - 0.003);
  EXPECT_GT(a1.areas(a1.ring_count - 2), 1.3 * a0.areas(a0.ring_count - 2));
  EXPECT_NEAR(a1.length(), 0.17, 0.003);
}

TEST(Jaw, TheTractEndsInsideBothLipsWithTheJawOpen) {
  // The jaw swings the lower lip back: the last ring must still close on both lips (its vertical rays
  // on the lips, not escaped to the soft-tissue envelope), so the mouth end keeps the lip opening's area.
  // (Beyond ≈ 0.08 rad the lower lip drops past the envelope's 10 mm at the mouth.)
  for (double angle : {0.02, 0.05, 0.07}) {
    vt::VocalTractParameters p;
    p.jaw_angle = angle;
    p.lips.aperture = 0.002;
    p.lips.protrusion = 0.003;
    const vt::VocalTractModel m = vt::build_vocal_tract(p);
    const vt::AirwayRings& a = m.airway;
    const int last = a.ring_count - 1, up = last * a.ring_size + a.ring_size / 4,
              down = last * a.ring_size + 3 * a.ring_size / 4;
    EXPECT_EQ(a.wall[static_cast<std::size_t>(up)], vt::WallSurface::kLips) << "jaw " << angle;
    EXPECT_EQ(a.wall[static_cast<std::size_t>(down)], vt::WallSurface::kLips) << "jaw " << angle;
    EXPECT_LT(a.areas(last), 1.5 * a.areas(last - 2)) << "jaw " << angle;
  }
}

TEST(Lips, ProtrusionLengthensTheTractAndApertureSetsTheOpening) {
  vt::LipParameters lips;
  EXPECT_NEAR(lips.opening_area(), 0.010 * 4 * 0.022 / M_PI + 0.001 * 0.044, 1e-15);
  vt::VocalTractParameters p;
  p.lips.protrusion = 0.008;
  p.lips.aperture = 0.004;
  const vt::VocalTractModel m = vt::build_vocal_tract(p);
  EXPECT_NEAR(m.airway.centres(0, m.airway.ring_count - 1), lips.front_x - 0.008, 0.001);
  // The glottis stays where it was: the protrusion adds to the length.
  EXPECT_NEAR(m.airway.length(), 0.17 + 0.008, 0.002);
  EXPECT_NEAR(vt::airway_options_for(p).length, p.airway.length + 0.008, 1e-15);
  const int last = m.airway.ring_count - 2;
  EXPECT_LT(m.airway.areas(last), rest_model().airway.areas(rest_model().airway.ring_count - 2));
  p.lips.aperture = -0.001;
  EXPECT_THROW(vt::build_vocal_tract(p), std::invalid_argument);
}

TEST(Model, MuscleSetsAreElementSetsOfTheMesh) {
  const vt::VocalTractModel& m = rest_model();
  EXPECT_EQ(m.tongue_mesh.element_sets.size(), 23u);  // "tongue" + 22 bundles
  for (const vt::MuscleBundle& b : m.muscles) EXPECT_EQ(m.tongue_mesh.element_sets.at(b.name), b.elements);
  EXPECT_FALSE(m.hyoid_nodes.empty());
  for (int v : m.jaw_nodes)
    EXPECT_FALSE(std::count(m.hyoid_nodes.begin(), m.hyoid_nodes.end(), v)) << "node " << v;
}

TEST(Model, SizeComparableToTheArtisynthTongue) {
  GLOSSA_REQUIRE_DATA(dir, "artisynth-tongue");
  // The ArtiSynth surface (tongue.obj) encloses about 96 cm³; ours is an adult male tongue too.
  std::ifstream in(dir / "tongue.obj");
  ASSERT_TRUE(in.good());
  vt::TriangleMesh ref;
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
  std::string tag;
  while (in >> tag) {
    if (tag == "v") {
      Eigen::Vector3d p;
      in >> p.x() >> p.y() >> p.z();
      v.push_back(p);
    } else if (tag == "f") {
      std::string line;
      std::getline(in, line);
      std::istringstream ls(line);
      std::vector<int> ids;
      std::string tok;
      while (ls >> tok) ids.push_back(std::stoi(tok.substr(0, tok.find('/'))) - 1);
      for (std::size_t k = 1; k + 1 < ids.size(); ++k) f.emplace_back(ids[0], ids[k], ids[k + 1]);
    } else {
      std::string rest;
      std::getline(in, rest);
    }
  }
  ref.vertices.resize(3, static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) ref.vertices.col(static_cast<Eigen::Index>(i)) = v[i];
  ref.faces.resize(3, static_cast<Eigen::Index>(f.size()));
  for (std::size_t i = 0; i < f.size(); ++i) ref.faces.col(static_cast<Eigen::Index>(i)) = f[i];
  const double ours = vt::enclosed_volume(rest_model().tongue_surface);
  const double theirs = std::abs(vt::enclosed_volume(ref));
  EXPECT_GT(ours, 0.6 * theirs);
  EXPECT_LT(ours, 1.1 * theirs);
  // Same frame: the two tongues overlap (centroid distance below 2 cm).
  const Eigen::Vector3d c_ours = rest_model().tongue_surface.vertices.rowwise().mean();
  const Eigen::Vector3d c_ref = ref.vertices.rowwise().mean();
  EXPECT_LT((c_ours - c_ref).norm(), 0.02);
}

TEST(Model, WritesGeometryFiles) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "glossa_vocal_tract_test";
  std::filesystem::create_directories(dir);
  vt::write_model_geometry(rest_model(), (dir / "tract.vtk").string(), (dir / "tract.svg").string());
  vt::write_area_function_csv((dir / "area.csv").string(), rest_model().airway);
  EXPECT_GT(std::filesystem::file_size(dir / "tract.vtk"), 10000u);
  EXPECT_GT(std::filesystem::file_size(dir / "tract.svg"), 1000u);
  std::ifstream csv(dir / "area.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "ring,arc_length_m,area_m2,x_m,z_m");
  EXPECT_THROW(vt::write_area_function_csv("/nonexistent-dir/x.csv", rest_model().airway),
               std::runtime_error);
}

// Contact benchmark: the real tongue surface (ArtiSynth tongue.obj, 724 faces) pushed up into the hard
// palate (palate1.obj, 1,029 faces) and the Badin jaw (badinjaw.obj, 4,184 faces, millimetres).
// Every iteration is one time step of a precomputed motion (the tongue rises by up to 6 mm and bulges by
// up to 2 mm under the palate, over a cycle of 32 steps, or of 128 steps for a motion at the speed of a
// 1 ms FEM step), so times are per step. Compared in the same run: our tree refit vs a rebuild and FCL's
// own top-down / bottom-up refit; our tree query (full, coherent candidates, tracked front) vs brute force
// vs plain fcl::collide with all contacts; full detection, and detection + projection response, each
// without temporal coherence, with the candidate pairs (CoherentCollider) and with the tracked front
// (FrontCollider, the default), against the palate, the palate + jaw, and the palate + jaw with the tongue
// vertices that follow the jaw ignored by it.
//
// The jaw-attached vertices: jawAttachments.txt lists FEM nodes (0-based) of tongue.node; tongue.obj is
// a separate surface of the same tongue, not the FEM surface, so a surface vertex counts as attached
// when its nearest FEM node is a jaw-attached one (48 of the 433 vertices).
//
// Run: ./contact_bench [--benchmark_format=json]. The data folder is $GLOSSA_DATA_DIR/artisynth-tongue
// or, by default, the GLOSSA_DATA_DIR given to CMake (../shared/data).

#include <benchmark/benchmark.h>
#include <fcl/narrowphase/collision.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <glossa/contact/collision.hpp>
#include <glossa/contact/contact_detector.hpp>
#include <glossa/contact/contact_projection.hpp>
#include <glossa/contact/triangle_mesh.hpp>
#include <iterator>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace {

using glossa::contact::TriangleMesh;

struct Scene {
  TriangleMesh tongue, palate, jaw;
  std::vector<Eigen::Matrix3Xd> frames;       // tongue vertex positions of each step [m], 32-step cycle
  std::vector<Eigen::Matrix3Xd> fine_frames;  // the same motion over 128 steps
  std::vector<int> jaw_attached;              // tongue.obj vertices that follow the jaw
};

std::unique_ptr<Scene> g_scene;
constexpr int kFrames = 32;
constexpr int kFineFrames = 128;

std::vector<Eigen::Matrix3Xd> make_motion(const Eigen::Matrix3Xd& X0, int frames) {
  const double x_mid = 0.5 * (X0.row(0).minCoeff() + X0.row(0).maxCoeff());
  std::vector<Eigen::Matrix3Xd> out;
  for (int k = 0; k < frames; ++k) {
    const double s = 0.5 - 0.5 * std::cos(2.0 * M_PI * k / frames);  // 0 → 1 → 0 over the cycle
    Eigen::Matrix3Xd X = X0;
    for (Eigen::Index v = 0; v < X.cols(); ++v) {
      const double bump = std::exp(-std::pow((X0(0, v) - x_mid) / 0.02, 2));
      X(2, v) += s * (0.006 + 0.002 * bump);
      X(0, v) += s * 0.001 * bump;
    }
    out.push_back(X);
  }
  return out;
}

// Surface vertices whose nearest FEM node (tongue.node, `id x y z` in metres) is in jawAttachments.txt
// (0-based node indices).
std::vector<int> jaw_attached_vertices(const std::filesystem::path& dir, const Eigen::Matrix3Xd& V) {
  std::vector<Eigen::Vector3d> nodes;
  std::ifstream node_file(dir / "tongue.node");
  long id = 0;
  double x = 0, y = 0, z = 0;
  while (node_file >> id >> x >> y >> z) nodes.emplace_back(x, y, z);
  std::vector<char> attached(nodes.size(), 0);
  std::ifstream attachment_file(dir / "jawAttachments.txt");
  long node = 0;
  while (attachment_file >> node) {
    if (node < 0 || node >= static_cast<long>(nodes.size())) {
      std::fprintf(stderr, "contact_bench: jawAttachments.txt: node %ld is not in tongue.node\n", node);
      std::exit(1);
    }
    attached[node] = 1;
  }
  std::vector<int> out;
  for (Eigen::Index v = 0; v < V.cols(); ++v) {
    std::size_t best = 0;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const double d2 = (nodes[i] - V.col(v)).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best = i;
      }
    }
    if (!nodes.empty() && attached[best]) out.push_back(static_cast<int>(v));
  }
  return out;
}

std::filesystem::path data_folder() {
  const char* env = std::getenv("GLOSSA_DATA_DIR");
  const std::filesystem::path root = (env != nullptr && *env != '\0') ? env : GLOSSA_BENCH_DATA_DIR;
  return root / "artisynth-tongue";
}

std::unique_ptr<Scene> load_scene(const std::filesystem::path& dir) {
  auto scene = std::make_unique<Scene>();
  scene->tongue = glossa::contact::read_obj((dir / "tongue.obj").string());
  scene->palate = glossa::contact::read_obj((dir / "palate1.obj").string());
  scene->jaw = glossa::contact::read_obj((dir / "badinjaw.obj").string(), 1e-3);
  scene->frames = make_motion(scene->tongue.vertices, kFrames);
  scene->fine_frames = make_motion(scene->tongue.vertices, kFineFrames);
  scene->jaw_attached = jaw_attached_vertices(dir, scene->tongue.vertices);
  return scene;
}

// Bodies of a detection benchmark: 0 palate, 1 palate + jaw, 2 palate + jaw ignoring the attached vertices.
const char* bodies_name(int bodies) {
  return bodies == 0 ? "palate" : (bodies == 1 ? "palate+jaw" : "palate+jaw, attached ignored");
}

// The coherence argument of the detection benchmarks.
constexpr int kFullQuery = 0;  // temporal coherence off (full tree query at every detection)
constexpr int kFront = -1;     // FrontCollider (the default); > 0: CoherentCollider with this margin [µm]

glossa::contact::ContactDetector make_detector(int bodies, int margin_um) {
  glossa::contact::ContactDetectorOptions options;
  options.temporal_coherence = margin_um != kFullQuery;
  options.coherence_method = margin_um == kFront ? glossa::contact::CoherenceMethod::kFront
                                                 : glossa::contact::CoherenceMethod::kCandidates;
  if (margin_um > 0) options.coherence.margin = 1e-6 * margin_um;
  glossa::contact::ContactDetector detector(g_scene->tongue.vertices, g_scene->tongue.faces, options);
  detector.add_rigid_body(g_scene->palate.vertices, g_scene->palate.faces, "palate");
  if (bodies > 0) {
    const int jaw = detector.add_rigid_body(g_scene->jaw.vertices, g_scene->jaw.faces, "jaw");
    if (bodies == 2) detector.set_ignored_vertices(jaw, g_scene->jaw_attached);
  }
  return detector;
}

const std::vector<Eigen::Matrix3Xd>& motion(int which) {
  return which == 0 ? g_scene->frames : g_scene->fine_frames;
}

std::string detection_label(const benchmark::State& state) {
  const int margin_um = static_cast<int>(state.range(1));
  std::string label = bodies_name(static_cast<int>(state.range(0)));
  label += margin_um > 0 ? ", coherent " + std::to_string(margin_um) + " um"
                         : (margin_um == kFront ? ", front" : ", full query");
  label += state.range(2) == 0 ? ", 32-step cycle" : ", 128-step cycle";
  return label;
}

void coherence_counters(benchmark::State& state, const glossa::contact::ContactDetector& detector) {
  if (!detector.options().temporal_coherence) return;
  double full = 0, direct = 0, faces = 0, candidates = 0, queries = 0, retested = 0, front = 0, local = 0;
  for (int b = 0; b < detector.num_bodies(); ++b) {
    const auto& st = detector.coherence_statistics(b);
    full += static_cast<double>(st.full_queries);
    direct += static_cast<double>(st.direct_queries);
    faces += static_cast<double>(st.requeried_faces);
    candidates += st.candidates;
    queries += static_cast<double>(st.queries);
    retested += static_cast<double>(st.retested_pairs);
    front += st.front_pairs;
    local += static_cast<double>(st.local_queries);
  }
  state.counters["full_query_share"] = full / queries;
  state.counters["candidates_last"] = candidates;
  if (detector.options().coherence_method == glossa::contact::CoherenceMethod::kFront) {
    // per query of one body
    state.counters["retested_pairs_per_query"] = retested / queries;
    state.counters["front_pairs_last"] = front;
    // queries answered locally (few vertices moved, e.g. the re-detections between projection rounds)
    state.counters["local_query_share"] = local / queries;
  } else {
    state.counters["direct_query_share"] = direct / queries;
    state.counters["requeried_faces_per_query"] = faces / queries;
  }
}

const TriangleMesh& rigid(int which) { return which == 0 ? g_scene->palate : g_scene->jaw; }
const char* rigid_name(int which) { return which == 0 ? "palate" : "jaw"; }

// --- Tree refit of the deforming tongue -----------------------------------------------------------

void BM_RefitOurs(benchmark::State& state) {
  glossa::contact::MeshBvh tree(g_scene->tongue.vertices, g_scene->tongue.faces);
  int k = 0;
  for (auto _ : state) {
    tree.refit(g_scene->frames[k++ % kFrames]);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_RefitOurs)->Unit(benchmark::kMicrosecond);

void BM_Rebuild(benchmark::State& state) {
  glossa::contact::MeshBvh tree(g_scene->tongue.vertices, g_scene->tongue.faces);
  int k = 0;
  for (auto _ : state) {
    tree.rebuild(g_scene->frames[k++ % kFrames]);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Rebuild)->Unit(benchmark::kMicrosecond);

// FCL's own update path: beginUpdateModel / updateSubModel / endUpdateModel(refit, bottomup).
void BM_RefitFcl(benchmark::State& state) {
  const bool bottom_up = state.range(0) != 0;
  glossa::contact::MeshBvh tree(g_scene->tongue.vertices, g_scene->tongue.faces);
  glossa::contact::FclBvh& model = tree.fcl_model();
  std::vector<fcl::Vector3d> points(g_scene->tongue.vertices.cols());
  int k = 0;
  for (auto _ : state) {
    const Eigen::Matrix3Xd& X = g_scene->frames[k++ % kFrames];
    for (Eigen::Index i = 0; i < X.cols(); ++i) points[i] = X.col(i);
    model.beginUpdateModel();
    model.updateSubModel(points);
    model.endUpdateModel(true, bottom_up);
    benchmark::ClobberMemory();
  }
  state.SetLabel(bottom_up ? "bottom-up" : "top-down");
}
BENCHMARK(BM_RefitFcl)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// --- Intersecting triangle pairs, tongue vs one rigid surface --------------------------------------

void BM_CollideOurs(benchmark::State& state) {
  const TriangleMesh& r = rigid(static_cast<int>(state.range(0)));
  glossa::contact::MeshBvh tongue(g_scene->tongue.vertices, g_scene->tongue.faces);
  const glossa::contact::MeshBvh body(r.vertices, r.faces);
  glossa::contact::CollisionResult result;
  int k = 0;
  double pairs = 0, boxes = 0, triangles = 0;
  for (auto _ : state) {
    tongue.refit(g_scene->frames[k++ % kFrames]);
    glossa::contact::collide(tongue, body, Eigen::Isometry3d::Identity(), {}, result);
    pairs += static_cast<double>(result.pairs.size());
    boxes += result.box_tests;
    triangles += result.triangle_tests;
  }
  state.counters["pairs"] = benchmark::Counter(pairs, benchmark::Counter::kAvgIterations);
  state.counters["box_tests"] = benchmark::Counter(boxes, benchmark::Counter::kAvgIterations);
  state.counters["triangle_tests"] = benchmark::Counter(triangles, benchmark::Counter::kAvgIterations);
  state.SetLabel(rigid_name(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_CollideOurs)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The same pairs from the temporally coherent query (candidates within a 0.5 mm margin; the tree is
// refitted only when all candidates are found again).
void BM_CollideCoherent(benchmark::State& state) {
  const TriangleMesh& r = rigid(static_cast<int>(state.range(0)));
  glossa::contact::MeshBvh tongue(g_scene->tongue.vertices, g_scene->tongue.faces);
  const glossa::contact::MeshBvh body(r.vertices, r.faces);
  glossa::contact::CoherentCollider collider;
  glossa::contact::CollisionResult result;
  int k = 0;
  double pairs = 0;
  for (auto _ : state) {
    tongue.set_vertices(g_scene->frames[k++ % kFrames]);
    collider.collide(tongue, body, Eigen::Isometry3d::Identity(), result);
    pairs += static_cast<double>(result.pairs.size());
  }
  const auto& st = collider.statistics();
  state.counters["pairs"] = benchmark::Counter(pairs, benchmark::Counter::kAvgIterations);
  state.counters["full_query_share"] = static_cast<double>(st.full_queries) / static_cast<double>(st.queries);
  state.counters["direct_query_share"] =
      static_cast<double>(st.direct_queries) / static_cast<double>(st.queries);
  state.SetLabel(rigid_name(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_CollideCoherent)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The same pairs from the tracked front of the tree descent (FrontCollider, the detector's default).
void BM_CollideFront(benchmark::State& state) {
  const TriangleMesh& r = rigid(static_cast<int>(state.range(0)));
  glossa::contact::MeshBvh tongue(g_scene->tongue.vertices, g_scene->tongue.faces);
  const glossa::contact::MeshBvh body(r.vertices, r.faces);
  glossa::contact::FrontCollider collider;
  glossa::contact::CollisionResult result;
  int k = 0;
  double pairs = 0, boxes = 0, triangles = 0;
  for (auto _ : state) {
    tongue.set_vertices(g_scene->frames[k++ % kFrames]);
    collider.collide(tongue, body, Eigen::Isometry3d::Identity(), result);
    pairs += static_cast<double>(result.pairs.size());
    boxes += result.box_tests;
    triangles += result.triangle_tests;
  }
  const auto& st = collider.statistics();
  state.counters["pairs"] = benchmark::Counter(pairs, benchmark::Counter::kAvgIterations);
  state.counters["box_tests"] = benchmark::Counter(boxes, benchmark::Counter::kAvgIterations);
  state.counters["triangle_tests"] = benchmark::Counter(triangles, benchmark::Counter::kAvgIterations);
  state.counters["front_pairs_last"] = st.front_pairs;
  state.counters["full_query_share"] = static_cast<double>(st.full_queries) / static_cast<double>(st.queries);
  state.SetLabel(rigid_name(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_CollideFront)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_CollideBruteForce(benchmark::State& state) {
  const TriangleMesh& r = rigid(static_cast<int>(state.range(0)));
  glossa::contact::CollisionResult result;
  int k = 0;
  double pairs = 0;
  for (auto _ : state) {
    glossa::contact::collide_brute_force(g_scene->frames[k++ % kFrames], g_scene->tongue.faces, r.vertices,
                                         r.faces, Eigen::Isometry3d::Identity(), result);
    pairs += static_cast<double>(result.pairs.size());
  }
  state.counters["pairs"] = benchmark::Counter(pairs, benchmark::Counter::kAvgIterations);
  state.SetLabel(rigid_name(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_CollideBruteForce)->Arg(0)->Arg(1)->Iterations(kFrames)->Unit(benchmark::kMillisecond);

// Plain FCL: the same trees, FCL's top-down refit, fcl::collide with all contacts (triangle ids only).
void BM_CollideFcl(benchmark::State& state) {
  const TriangleMesh& r = rigid(static_cast<int>(state.range(0)));
  glossa::contact::MeshBvh tongue(g_scene->tongue.vertices, g_scene->tongue.faces);
  const glossa::contact::MeshBvh body(r.vertices, r.faces);
  auto tongue_geometry = std::shared_ptr<fcl::CollisionGeometryd>(&tongue.fcl_model(), [](auto*) {});
  auto body_geometry = std::shared_ptr<fcl::CollisionGeometryd>(
      const_cast<glossa::contact::FclBvh*>(&body.fcl_model()), [](auto*) {});
  fcl::CollisionObjectd a(tongue_geometry), b(body_geometry);
  const fcl::CollisionRequestd request(1 << 20, false);
  fcl::CollisionResultd result;
  std::vector<fcl::Vector3d> points(g_scene->tongue.vertices.cols());
  int k = 0;
  double pairs = 0;
  for (auto _ : state) {
    const Eigen::Matrix3Xd& X = g_scene->frames[k++ % kFrames];
    for (Eigen::Index i = 0; i < X.cols(); ++i) points[i] = X.col(i);
    tongue.fcl_model().beginUpdateModel();
    tongue.fcl_model().updateSubModel(points);
    tongue.fcl_model().endUpdateModel(true, false);
    result.clear();
    fcl::collide(&a, &b, request, result);
    pairs += static_cast<double>(result.numContacts());
  }
  state.counters["pairs"] = benchmark::Counter(pairs, benchmark::Counter::kAvgIterations);
  state.SetLabel(rigid_name(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_CollideFcl)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// --- Full contact step: refit + detection (+ projection response) ---------------------------------

void BM_Detect(benchmark::State& state) {
  auto detector = make_detector(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const auto& frames = motion(static_cast<int>(state.range(2)));
  glossa::contact::ContactResult result;
  std::size_t k = 0;
  double vertices = 0, features = 0, pairs = 0;
  for (auto _ : state) {
    detector.update(frames[k++ % frames.size()]);
    detector.detect(result);
    vertices += static_cast<double>(result.vertices.size());
    features += static_cast<double>(result.features.size());
    pairs += static_cast<double>(result.pairs.size());
  }
  state.counters["pairs"] = benchmark::Counter(pairs, benchmark::Counter::kAvgIterations);
  state.counters["vertex_contacts"] = benchmark::Counter(vertices, benchmark::Counter::kAvgIterations);
  state.counters["edge_face_contacts"] = benchmark::Counter(features, benchmark::Counter::kAvgIterations);
  coherence_counters(state, detector);
  state.SetLabel(detection_label(state));
}
// Args: bodies (0 palate, 1 + jaw, 2 + jaw ignoring attached vertices), coherence (0 = off, -1 = front
// tracking, > 0 = candidate margin [µm]), motion (0 = 32-step cycle, 1 = 128-step cycle).
BENCHMARK(BM_Detect)
    ->ArgsProduct({{0, 1, 2}, {0, 500, kFront}, {0}})
    ->Args({1, 250, 0})
    ->Args({1, 1000, 0})
    ->Args({1, 2000, 0})
    ->ArgsProduct({{0, 1, 2}, {0, 500, kFront}, {1}})
    ->Unit(benchmark::kMicrosecond);

void BM_DetectAndProject(benchmark::State& state) {
  auto detector = make_detector(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const auto& frames = motion(static_cast<int>(state.range(2)));
  glossa::contact::ContactProjection projection;
  glossa::contact::ProjectionSummary summary;
  Eigen::Matrix3Xd X = g_scene->tongue.vertices;
  Eigen::Matrix3Xd V = Eigen::Matrix3Xd::Zero(3, X.cols());
  std::size_t k = 0;
  double iterations = 0, vertices = 0, features = 0, residual = 0, detections = 0;
  for (auto _ : state) {
    X = frames[k++ % frames.size()];
    V.setConstant(0.01);
    projection.apply(detector, X, &V, &summary);
    iterations += summary.iterations;
    detections += summary.iterations + (projection.options().check_result ? 1 : 0);
    vertices += summary.initial_vertex_contacts;
    features += summary.initial_feature_contacts;
    residual = std::max(residual, summary.final_max_depth);
  }
  state.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["detections"] = benchmark::Counter(detections, benchmark::Counter::kAvgIterations);
  state.counters["vertex_contacts"] = benchmark::Counter(vertices, benchmark::Counter::kAvgIterations);
  state.counters["edge_face_contacts"] = benchmark::Counter(features, benchmark::Counter::kAvgIterations);
  state.counters["max_residual_m"] = residual;
  coherence_counters(state, detector);
  state.SetLabel(detection_label(state));
}
BENCHMARK(BM_DetectAndProject)
    ->ArgsProduct({{0, 1, 2}, {0, 500, kFront}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

// The cheapest per-step response: one detection and one projection round, no re-check (the next step's
// detection catches what is left).
void BM_DetectAndProjectOnce(benchmark::State& state) {
  auto detector = make_detector(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const auto& frames = motion(static_cast<int>(state.range(2)));
  glossa::contact::ContactProjectionOptions options;
  options.max_iterations = 1;
  options.check_result = false;
  glossa::contact::ContactProjection projection(options);
  glossa::contact::ProjectionSummary summary;
  Eigen::Matrix3Xd X = g_scene->tongue.vertices;
  Eigen::Matrix3Xd V = Eigen::Matrix3Xd::Zero(3, X.cols());
  std::size_t k = 0;
  double vertices = 0;
  for (auto _ : state) {
    X = frames[k++ % frames.size()];
    V.setConstant(0.01);
    projection.apply(detector, X, &V, &summary);
    vertices += summary.initial_vertex_contacts;
  }
  state.counters["vertex_contacts"] = benchmark::Counter(vertices, benchmark::Counter::kAvgIterations);
  coherence_counters(state, detector);
  state.SetLabel(detection_label(state));
}
BENCHMARK(BM_DetectAndProjectOnce)
    ->ArgsProduct({{0, 1, 2}, {0, 500, kFront}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path dir = data_folder();
  if (!std::filesystem::is_directory(dir)) {
    std::fprintf(stderr,
                 "contact_bench: data folder '%s' not found: set GLOSSA_DATA_DIR to the folder holding "
                 "artisynth-tongue (default ../shared/data); nothing to run.\n",
                 dir.string().c_str());
    return 0;
  }
  g_scene = load_scene(dir);
  // The tree query must give exactly the brute-force pairs on every frame of the motion.
  {
    glossa::contact::MeshBvh tongue(g_scene->tongue.vertices, g_scene->tongue.faces);
    long mismatches = 0, pairs = 0, fcl_pairs = 0, fcl_missed = 0;
    for (int which = 0; which < 2; ++which) {
      const glossa::contact::MeshBvh body(rigid(which).vertices, rigid(which).faces);
      glossa::contact::CollisionResult fast, brute;
      for (int k = 0; k < kFrames; k += 4) {
        tongue.refit(g_scene->frames[k]);
        glossa::contact::collide(tongue, body, Eigen::Isometry3d::Identity(), {}, fast);
        glossa::contact::collide_brute_force(g_scene->frames[k], g_scene->tongue.faces, rigid(which).vertices,
                                             rigid(which).faces, Eigen::Isometry3d::Identity(), brute);
        auto key = [](const glossa::contact::TrianglePair& p) { return std::make_pair(p.face_a, p.face_b); };
        std::vector<std::pair<int, int>> a, b;
        for (const auto& p : fast.pairs) a.push_back(key(p));
        for (const auto& p : brute.pairs) b.push_back(key(p));
        std::sort(a.begin(), a.end());
        std::sort(b.begin(), b.end());
        mismatches += a != b ? 1 : 0;
        pairs += static_cast<long>(b.size());
        // Plain FCL on the same trees, all contacts: its own triangle test decides.
        auto ga = std::shared_ptr<fcl::CollisionGeometryd>(&tongue.fcl_model(), [](auto*) {});
        auto gb = std::shared_ptr<fcl::CollisionGeometryd>(
            const_cast<glossa::contact::FclBvh*>(&body.fcl_model()), [](auto*) {});
        fcl::CollisionObjectd oa(ga), ob(gb);
        fcl::CollisionResultd fcl_result;
        fcl::collide(&oa, &ob, fcl::CollisionRequestd(1 << 20, false), fcl_result);
        std::vector<std::pair<int, int>> c;
        for (std::size_t i = 0; i < fcl_result.numContacts(); ++i)
          c.emplace_back(fcl_result.getContact(i).b1, fcl_result.getContact(i).b2);
        std::sort(c.begin(), c.end());
        fcl_pairs += static_cast<long>(c.size());
        std::vector<std::pair<int, int>> missed;
        std::set_difference(b.begin(), b.end(), c.begin(), c.end(), std::back_inserter(missed));
        fcl_missed += static_cast<long>(missed.size());
      }
    }
    std::fprintf(stderr,
                 "contact_bench: on %d frames x 2 bodies, tree query vs brute force: %ld mismatching frames, "
                 "%ld pairs; plain fcl::collide: %ld pairs, %ld of the brute-force pairs missed\n",
                 kFrames / 4, mismatches, pairs, fcl_pairs, fcl_missed);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  g_scene.reset();
  return 0;
}

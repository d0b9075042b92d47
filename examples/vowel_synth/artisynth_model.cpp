#include "artisynth_model.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "glossa/fem/mesh_io.hpp"

namespace glossa::vowel_synth {

namespace vt = glossa::vocal_tract;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// Half-width of the midline band in which midsagittal landmarks are looked for [m].
constexpr double kMidlineBand = 0.004;

vt::TriangleMesh read_surface(const std::filesystem::path& dir, const char* name, double scale) {
  const std::filesystem::path file = dir / name;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw std::runtime_error("ArtisynthVowelModel: " + file.string() + " not found");
  }
  vt::TriangleMesh mesh;
  fem::read_obj(file, mesh.vertices, mesh.faces, scale);
  return mesh;
}

[[noreturn]] void no_landmark(const std::string& what) {
  throw std::runtime_error("measure_artisynth_landmarks: " + what);
}

}  // namespace

ArtisynthLandmarks measure_artisynth_landmarks(const Eigen::Matrix3Xd& tongue_nodes,
                                               const vt::TriangleMesh& palate1,
                                               const vt::TriangleMesh& maxilla,
                                               const vt::TriangleMesh& mandible) {
  if (tongue_nodes.cols() == 0) no_landmark("no tongue nodes");
  ArtisynthLandmarks l;
  const double inf = std::numeric_limits<double>::infinity();

  // Incisor edges: the lowest midline point of the maxilla and the highest of the mandible in front.
  double best = inf;
  for (int i = 0; i < maxilla.vertex_count(); ++i) {
    const Eigen::Vector3d p = maxilla.vertices.col(i);
    if (std::abs(p.y()) < kMidlineBand && p.x() < 0.065 && p.z() < best) {
      best = p.z();
      l.upper_incisor = p;
    }
  }
  if (!std::isfinite(best)) no_landmark("maxilla has no vertex near the midline in front of x = 0.065 m");
  best = -inf;
  for (int i = 0; i < mandible.vertex_count(); ++i) {
    const Eigen::Vector3d p = mandible.vertices.col(i);
    if (std::abs(p.y()) < kMidlineBand && p.x() < 0.07 && p.z() > best) {
      best = p.z();
      l.lower_incisor = p;
    }
  }
  if (!std::isfinite(best)) no_landmark("mandible has no vertex near the midline in front of x = 0.07 m");
  l.upper_incisor.y() = 0.0;
  l.lower_incisor.y() = 0.0;

  // Labial face of the incisors: smallest x of either jaw near the mouth slit.
  const double slit = 0.5 * (l.upper_incisor.z() + l.lower_incisor.z());
  l.incisor_labial_x = inf;
  for (const vt::TriangleMesh* m : {&maxilla, &mandible}) {
    for (int i = 0; i < m->vertex_count(); ++i) {
      const Eigen::Vector3d p = m->vertices.col(i);
      if (std::abs(p.y()) < kMidlineBand && std::abs(p.z() - slit) < 0.008)
        l.incisor_labial_x = std::min(l.incisor_labial_x, p.x());
    }
  }
  if (!std::isfinite(l.incisor_labial_x)) no_landmark("no incisor vertex near the mouth slit");

  // Condyles: the highest part of the mandible within 2 cm of its most posterior point, on each side
  // (the coronoid process, as high as the condyle in the Badin mandible, lies 4 cm further forward).
  const double x_back = mandible.vertices.row(0).maxCoeff();
  Eigen::Vector3d condyle_sum = Eigen::Vector3d::Zero();
  for (const double side : {-1.0, 1.0}) {
    auto in_ramus = [&](const Eigen::Vector3d& p) { return p.x() > x_back - 0.02 && side * p.y() > 0.0; };
    double top = -inf;
    for (int i = 0; i < mandible.vertex_count(); ++i) {
      const Eigen::Vector3d p = mandible.vertices.col(i);
      if (in_ramus(p)) top = std::max(top, p.z());
    }
    if (!std::isfinite(top)) no_landmark("mandible has no condyle on one side");
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    for (int i = 0; i < mandible.vertex_count(); ++i) {
      const Eigen::Vector3d p = mandible.vertices.col(i);
      if (in_ramus(p) && p.z() > top - 0.008) {
        sum += p;
        ++count;
      }
    }
    condyle_sum += sum / count;
  }
  l.tmj_pivot = 0.5 * condyle_sum;
  l.tmj_pivot.y() = 0.0;

  // Tongue centre and the height band of the tongue root.
  const Eigen::Vector3d centroid = tongue_nodes.rowwise().mean();
  l.tongue_centre = Eigen::Vector3d(centroid.x(), 0.0, centroid.z());
  const double root_low = tongue_nodes.row(2).minCoeff();

  // Posterior pharyngeal wall of palate1 facing the tongue root.
  l.pharynx_wall_x = -inf;
  l.palate_lowest_z = inf;
  for (int i = 0; i < palate1.vertex_count(); ++i) {
    const Eigen::Vector3d p = palate1.vertices.col(i);
    l.palate_lowest_z = std::min(l.palate_lowest_z, p.z());
    if (std::abs(p.y()) < kMidlineBand && p.z() > root_low && p.z() < l.tongue_centre.z() &&
        p.x() > l.tongue_centre.x())
      l.pharynx_wall_x = std::max(l.pharynx_wall_x, p.x());
  }
  if (!std::isfinite(l.pharynx_wall_x)) no_landmark("palate1 has no pharyngeal wall behind the tongue root");
  l.pharynx_top_z = -inf;
  for (int i = 0; i < palate1.vertex_count(); ++i) {
    const Eigen::Vector3d p = palate1.vertices.col(i);
    if (std::abs(p.y()) < kMidlineBand && p.x() > l.pharynx_wall_x - 0.005)
      l.pharynx_top_z = std::max(l.pharynx_top_z, p.z());
  }
  return l;
}

vt::PharynxParameters ArtisynthVowelModelOptions::default_pharynx() {
  vt::PharynxParameters p;
  p.radius = 0.016;
  p.wrap_angle_deg = 90.0;
  p.thickness = 0.006;
  return p;
}

bool ArtisynthVowelModelOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& r) {
    if (why != nullptr) *why = "ArtisynthVowelModelOptions::" + r;
    return false;
  };
  std::string reason;
  if (!tongue.is_valid(&reason)) return fail("tongue: " + reason);
  if (!tongue.bilateral_exciters || tongue.functional_segments) {
    return fail(
        "tongue: the 11 bilateral group exciters are required (bilateral_exciters = true, "
        "functional_segments = false)");
  }
  if (!solver.is_valid(&reason)) return fail("solver: " + reason);
  if (activation_continuation_steps < 1) return fail("activation_continuation_steps must be >= 1");
  if (!(max_jaw_step > 0.0)) return fail("max_jaw_step must be > 0 rad");
  if (!airway.is_valid(&reason)) return fail("airway: " + reason);
  if (!(guide.fan_step_deg > 0.0 && guide.fan_end_deg > guide.fan_start_deg && guide.probe_length > 0.0)) {
    return fail("guide: need fan_step_deg > 0, fan_end_deg > fan_start_deg, probe_length > 0");
  }
  if (!(lip_depth > 0.002 && lip_depth < 0.03)) return fail("lip_depth must be in (0.002, 0.03) m");
  vt::LipParameters l = lips;
  l.front_x = l.teeth_x - lip_depth;
  if (!l.is_valid(&reason)) return fail("lips: " + reason);
  vt::PharynxParameters p = pharynx;
  p.top_z = 1.0;
  p.bottom_z = 0.0;
  if (!p.is_valid(&reason)) return fail("pharynx: " + reason);
  if (!(pharynx_wall_offset >= 0.0 && pharynx_wall_offset < 0.01))
    return fail("pharynx_wall_offset must be in [0, 0.01) m");
  if (!(pharynx_depth > 0.0 && pharynx_depth < 0.15)) return fail("pharynx_depth must be in (0, 0.15) m");
  if (!(sagittal_offset >= 0.0 && sagittal_offset < 1e-3))
    return fail("sagittal_offset must be in [0, 1e-3) m");
  if (!formant_search.is_valid(&reason)) return fail("formant_search: " + reason);
  return true;
}

ArtisynthVowelModel::ArtisynthVowelModel(const std::filesystem::path& data_dir,
                                         const ArtisynthVowelModelOptions& options)
    : data_dir_(data_dir), options_(options) {
  std::string why;
  if (!options_.is_valid(&why)) throw std::invalid_argument(why);
  const auto start = std::chrono::steady_clock::now();
  tongue_ = muscle::load_tongue_model(data_dir, options_.tongue);
  rest_nodes_ = tongue_->fem().mesh().nodes;
  last_equilibrium_ = rest_nodes_;

  // Posture activations are in the order of vocal_tract::all_muscle_groups(); the loader's exciters in
  // the order of MuscleMaxForce.txt: map them by name.
  const auto& groups = vt::all_muscle_groups();
  for (std::size_t j = 0; j < groups.size(); ++j) {
    const int e = tongue_->muscles().find_exciter(vt::to_string(groups[j]));
    if (e < 0) {
      throw std::runtime_error("ArtisynthVowelModel: the tongue of " + data_dir.string() +
                               " has no exciter for muscle group " + vt::to_string(groups[j]));
    }
    exciter_of_group_[j] = e;
  }
  exciter_activations_ = Eigen::VectorXd::Zero(tongue_->muscles().exciter_count());

  // Tongue wall: the boundary of the FEM mesh, which follows the nodes exactly and is closed (tongue.obj
  // is not: it has 8 boundary edges and lies up to 8 mm off the mesh, so it would need an embedding and
  // could let fan rays escape through its holes).
  boundary_ = fem::extract_surface(tongue_->fem().mesh());
  rest_surface_.vertices = boundary_.vertices;
  rest_surface_.faces = boundary_.triangles;

  // Rigid walls in metres; the Badin surfaces are in millimetres.
  const vt::TriangleMesh palate1 = read_surface(data_dir, "palate1.obj", 1.0);
  const vt::TriangleMesh maxilla = read_surface(data_dir, "badinmaxilla.obj", 1e-3);
  jaw_rest_ = read_surface(data_dir, "badinjaw.obj", 1e-3);
  landmarks_ = measure_artisynth_landmarks(rest_nodes_, palate1, maxilla, jaw_rest_);
  palate_ = palate1;
  vt::append(palate_, maxilla);

  vt::PharynxParameters ph = options_.pharynx;
  ph.posterior_wall_x = landmarks_.pharynx_wall_x + options_.pharynx_wall_offset;
  ph.top_z = landmarks_.pharynx_top_z;
  ph.bottom_z = rest_nodes_.row(2).minCoeff() - options_.pharynx_depth;
  pharynx_ = vt::build_pharyngeal_wall(ph);
  cast_shift_ = Eigen::Translation3d(0.0, options_.sagittal_offset, 0.0);
  palate_cast_ = vt::transformed(palate_, cast_shift_);
  pharynx_cast_ = vt::transformed(pharynx_, cast_shift_);

  lip_params_ = options_.lips;
  lip_params_.mouth_z = 0.5 * (landmarks_.upper_incisor.z() + landmarks_.lower_incisor.z());
  lip_params_.teeth_x = landmarks_.incisor_labial_x;
  lip_params_.front_x = landmarks_.incisor_labial_x - options_.lip_depth;

  Posture rest;
  set_jaw_and_lips(rest);
  // One solver for all postures: it keeps the symbolic factorisation.
  solver_ = std::make_unique<fem::StaticSolver>(tongue_->fem(), options_.solver);
  build_seconds_ = seconds_since(start);
}

void ArtisynthVowelModel::set_activations(const Eigen::VectorXd& activations) {
  for (int j = 0; j < vt::kMuscleGroupCount; ++j)
    exciter_activations_[exciter_of_group_[static_cast<std::size_t>(j)]] = activations[j];
  tongue_->set_activations(exciter_activations_);
}

void ArtisynthVowelModel::set_jaw_and_lips(const Posture& posture) {
  if (!(posture.jaw_angle > -0.1 && posture.jaw_angle < 0.5)) {
    throw std::invalid_argument("jaw angle must be in (-0.1, 0.5) rad, got " +
                                std::to_string(posture.jaw_angle));
  }
  lip_params_.aperture = posture.lip_aperture;
  lip_params_.protrusion = posture.lip_protrusion;
  std::string why;
  if (!lip_params_.is_valid(&why)) throw std::invalid_argument("lip parameters: " + why);
  vt::JawParameters hinge;
  hinge.tmj_pivot = landmarks_.tmj_pivot;
  jaw_pose_ = vt::jaw_pose(hinge, posture.jaw_angle);
  jaw_ = vt::transformed(jaw_rest_, jaw_pose_);
  lips_ = vt::build_lips(lip_params_, jaw_pose_);
  jaw_cast_ = vt::transformed(jaw_, cast_shift_);
  upper_lip_cast_ = vt::transformed(lips_.upper, cast_shift_);
  lower_lip_cast_ = vt::transformed(lips_.lower, cast_shift_);
}

vt::AirwayGuide ArtisynthVowelModel::guide_for(const Posture& posture) const {
  vt::AirwayGuide g = options_.guide;
  g.fan_centre = landmarks_.tongue_centre;
  g.mouth_z = lip_params_.mouth_z;
  g.teeth_x = lip_params_.teeth_x;
  // As vocal_tract::airway_guide_for: end just inside the front of both lips, behind the rearmost of the
  // two (opening the jaw swings the lower lip's front back about the TMJ axis), so that the last ring's
  // rays still meet both lips.
  const double upper_front = lip_params_.front_x - posture.lip_protrusion;
  const Eigen::Vector3d lower_front =
      jaw_pose_ * Eigen::Vector3d(upper_front, 0.0, lip_params_.mouth_z - 0.5 * posture.lip_aperture);
  g.lip_front_x = std::max(upper_front, lower_front.x()) + 5e-4;
  return g;
}

ForwardResult ArtisynthVowelModel::evaluate(const Posture& posture, bool warm_start) {
  check_posture(posture);
  fem::FemModel& fem = tongue_->fem();
  const int jaw_frame = tongue_->jaw_frame();
  if (!warm_start) {
    if (const ForwardResult* stored = store_.find(posture)) {
      // Leave the model as after a solve: jaw, lips, activations and tongue in the posture.
      set_jaw_and_lips(posture);
      set_activations(posture.activations);
      fem.set_frame_pose(jaw_frame, jaw_pose_);
      fem.positions() = stored->nodes;
      fem.velocities().setZero();
      last_equilibrium_ = stored->nodes;
      ForwardResult r = *stored;
      r.fem_seconds = r.airway_seconds = r.acoustics_seconds = 0.0;
      r.cached = true;
      return r;
    }
  }
  ForwardResult r;
  auto start = std::chrono::steady_clock::now();
  set_jaw_and_lips(posture);
  vt::JawParameters hinge;
  hinge.tmj_pivot = landmarks_.tmj_pivot;
  fem.positions() = warm_start ? last_equilibrium_ : rest_nodes_;
  fem.velocities().setZero();
  bool solved = false;
  if (warm_start) {
    set_activations(posture.activations);
    fem.set_frame_pose(jaw_frame, jaw_pose_);
    r.fem = solver_->solve();
    solved = r.fem.success();
    if (!solved) {
      fem.positions() = rest_nodes_;
      fem.velocities().setZero();
    }
  }
  if (!solved) {
    // As VowelModel: the solver ramps gravity and prescribed frame motion but not the activations, so
    // activations and jaw opening go up in equal fractions, each solve from the previous equilibrium,
    // and a fraction that fails is halved.
    fem.set_frame_pose(jaw_frame, Eigen::Isometry3d::Identity());
    const int fractions =
        std::max(options_.activation_continuation_steps,
                 static_cast<int>(std::ceil(std::abs(posture.jaw_angle) / options_.max_jaw_step)));
    double done = 0.0, step = 1.0 / fractions;
    int iterations = 0;
    while (done < 1.0) {
      const double next = std::min(1.0, done + step);
      const Eigen::Matrix3Xd before = fem.positions();
      set_activations(next * posture.activations);
      fem.set_frame_pose(jaw_frame, vt::jaw_pose(hinge, next * posture.jaw_angle));
      r.fem = solver_->solve();
      iterations += r.fem.iterations;
      if (r.fem.success()) {
        done = next;
      } else {
        fem.positions() = before;
        fem.velocities().setZero();
        fem.set_frame_pose(jaw_frame, vt::jaw_pose(hinge, done * posture.jaw_angle));
        step *= 0.5;
        if (step < 1.0 / 64.0) throw std::runtime_error("static FEM solve failed: " + r.fem.brief_report());
      }
    }
    r.fem.iterations = iterations;
  }
  r.nodes = fem.positions();
  last_equilibrium_ = r.nodes;
  r.fem_seconds = seconds_since(start);

  start = std::chrono::steady_clock::now();
  r.tongue = rest_surface_;
  boundary_.update_vertices(r.nodes);
  r.tongue.vertices = boundary_.vertices;
  const vt::TriangleMesh tongue_cast = vt::transformed(r.tongue, cast_shift_);
  vt::AirwayWalls walls;
  walls.tongue = &tongue_cast;
  walls.palate = &palate_cast_;
  walls.pharynx = &pharynx_cast_;
  walls.jaw = &jaw_cast_;
  walls.upper_lip = &upper_lip_cast_;
  walls.lower_lip = &lower_lip_cast_;
  // Protruding lips move the tract end forward while the glottis stays (vocal_tract::airway_options_for).
  vt::AirwayOptions airway = options_.airway;
  airway.length += posture.lip_protrusion;
  r.airway = vt::build_airway(walls, guide_for(posture), airway);
  // Back to the frame of the data (areas and tangents do not change under the translation).
  r.airway.vertices.row(1).array() -= options_.sagittal_offset;
  r.airway.centres.row(1).array() -= options_.sagittal_offset;
  lower_larynx(r.airway, posture.larynx_lowering);
  r.tract = area_function_from_rings(r.airway);
  r.airway_seconds = seconds_since(start);

  start = std::chrono::steady_clock::now();
  r.formants = acoustics::formants_from_transfer_function(r.tract, options_.formant_search);
  r.acoustics_seconds = seconds_since(start);
  if (!warm_start) remember(posture, r);
  return r;
}

std::string ArtisynthVowelModel::description() const {
  const fem::VolumeMesh& mesh = tongue_mesh();
  std::ostringstream out;
  out << "ArtiSynth tongue (" << data_dir_.string() << "): " << mesh.element_count() << " hex8, "
      << mesh.node_count() << " nodes, " << tongue_->muscle_list().size() << " muscles in "
      << tongue_->muscles().exciter_count() << " exciters (" << muscle::to_string(options_.tongue.muscles)
      << "), " << tongue_->jaw_nodes().size() << " jaw / " << tongue_->hyoid_nodes().size()
      << " hyoid nodes; palate1 + Badin maxilla and mandible, procedural pharynx and lips; "
      << options_.airway.ring_count << " rings, " << std::fixed << std::setprecision(1)
      << options_.airway.length * 100.0 << " cm";
  return out.str();
}

void ArtisynthVowelModel::remember(const Posture& posture, const ForwardResult& result) {
  store_.put(posture, result);
}

void ArtisynthVowelModel::write_geometry(const std::string& vtk_path, const std::string& svg_path,
                                         const vt::TriangleMesh& tongue,
                                         const vt::AirwayRings& airway) const {
  const vt::TriangleMesh tube = airway.surface();
  vt::write_vtk_surfaces(vtk_path, {&tongue, &palate_, &pharynx_, &jaw_, &lips_.upper, &lips_.lower, &tube});
  vt::write_sagittal_svg(svg_path, {{&tongue, "#c03030", "tongue (ArtiSynth FEM surface)"},
                                    {&palate_, "#3030c0", "palate1 + maxilla"},
                                    {&pharynx_, "#308030", "pharyngeal wall (procedural)"},
                                    {&jaw_, "#806000", "mandible"},
                                    {&lips_.upper, "#ff6080", "lips (procedural)"},
                                    {&lips_.lower, "#ff6080", ""},
                                    {&tube, "#00a0a0", "airway"}});
}

}  // namespace glossa::vowel_synth

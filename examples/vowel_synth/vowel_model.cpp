#include "vowel_model.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace glossa::vowel_synth {

namespace vt = glossa::vocal_tract;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

int group_index(vt::MuscleGroup g) { return static_cast<int>(g); }

bool same_posture(const Posture& a, const Posture& b) {
  return a.activations == b.activations && a.jaw_angle == b.jaw_angle && a.lip_aperture == b.lip_aperture &&
         a.lip_protrusion == b.lip_protrusion && a.larynx_lowering == b.larynx_lowering;
}

}  // namespace

void check_posture(const Posture& posture) {
  if (posture.activations.size() != vt::kMuscleGroupCount) {
    throw std::invalid_argument("Posture::activations must have " + std::to_string(vt::kMuscleGroupCount) +
                                " entries, got " + std::to_string(posture.activations.size()));
  }
  for (int j = 0; j < posture.activations.size(); ++j) {
    const double a = posture.activations[j];
    if (!(a >= 0.0 && a <= 1.0)) {
      throw std::invalid_argument("activation of " +
                                  vt::to_string(vt::all_muscle_groups()[static_cast<std::size_t>(j)]) +
                                  " must be in [0, 1], got " + std::to_string(a));
    }
  }
  if (!(posture.larynx_lowering >= 0.0 && posture.larynx_lowering <= kMaxLarynxLowering)) {
    throw std::invalid_argument("larynx lowering must be in [0, " + std::to_string(kMaxLarynxLowering) +
                                "] m, got " + std::to_string(posture.larynx_lowering));
  }
}

void lower_larynx(vt::AirwayRings& airway, double lowering) {
  if (!(lowering >= 0.0 && lowering <= kMaxLarynxLowering)) {
    throw std::invalid_argument("lower_larynx: lowering must be in [0, " +
                                std::to_string(kMaxLarynxLowering) + "] m, got " + std::to_string(lowering));
  }
  if (lowering == 0.0) return;
  const double s0 = airway.arc_length.size() > 0 ? airway.arc_length[0] : 0.0;
  for (Eigen::Index k = 0; k < airway.arc_length.size(); ++k) {
    const double s = airway.arc_length[k] - s0;
    airway.arc_length[k] += s < kLarynxRegion ? s * lowering / kLarynxRegion : lowering;
  }
}

const ForwardResult* RestSolveStore::find(const Posture& posture) const {
  for (const auto& entry : entries_) {
    if (same_posture(entry.first, posture)) return &entry.second;
  }
  return nullptr;
}

void RestSolveStore::put(const Posture& posture, const ForwardResult& result) {
  for (auto& entry : entries_) {
    if (same_posture(entry.first, posture)) {
      entry.second = result;
      entry.second.cached = false;
      return;
    }
  }
  if (capacity_ == 0) return;
  if (entries_.size() >= capacity_) entries_.erase(entries_.begin());
  entries_.emplace_back(posture, result);
  entries_.back().second.cached = false;
}

fem::StaticSolverOptions VowelModelOptions::default_solver() {
  fem::StaticSolverOptions o;
  o.load_steps = 1;
  o.relative_tolerance = 1e-6;
  // 1 mN moves the tongue by micrometres and the formants by far less than 0.1 Hz, and saves the last
  // Newton iterations of every solve.
  o.absolute_tolerance = 1e-3;
  // Fail fast: a posture that does not converge is retried with a smaller activation fraction.
  o.max_iterations = 25;
  o.max_increment_cuts = 0;
  return o;
}

bool VowelModelOptions::is_valid(std::string* why) const {
  std::string reason;
  if (!solver.is_valid(&reason)) {
    if (why != nullptr) *why = "VowelModelOptions::solver: " + reason;
    return false;
  }
  if (activation_continuation_steps < 1) {
    if (why != nullptr) *why = "VowelModelOptions::activation_continuation_steps must be >= 1";
    return false;
  }
  if (!contact_options.is_valid(&reason)) {
    if (why != nullptr) *why = "VowelModelOptions::contact_options: " + reason;
    return false;
  }
  if (!formant_search.is_valid(&reason)) {
    if (why != nullptr) *why = "VowelModelOptions::formant_search: " + reason;
    return false;
  }
  return true;
}

VowelModel::VowelModel(const VowelModelOptions& options) : options_(options), params_(options.tract) {
  std::string why;
  if (!options_.is_valid(&why)) throw std::invalid_argument(why);
  const auto start = std::chrono::steady_clock::now();
  model_ = vt::build_vocal_tract(params_);
  simulation_ = vt::build_tongue_simulation(model_, params_);
  last_equilibrium_ = model_.tongue_mesh.nodes;
  // Built either way: without contact it still measures how deep the tongue passed through the walls.
  contact_ = std::make_shared<vt::TongueContactField>(
      model_.surface_embedding, model_.tongue_surface,
      std::vector<const vt::TriangleMesh*>{&model_.palate, &model_.pharynx}, options_.contact_options);
  if (options_.contact) simulation_->fem().add_force_field(contact_);
  // One solver for all postures: it keeps the symbolic factorisation (the ordering search is costly).
  solver_ = std::make_unique<fem::StaticSolver>(simulation_->fem(), options_.solver);
  build_seconds_ = seconds_since(start);
}

void VowelModel::set_jaw_and_lips(const Posture& posture) {
  // Only the mandible, the lips and the guide depend on the posture; the tongue, palate and pharynx
  // stay, so the model is updated in place instead of rebuilt.
  params_.jaw_angle = posture.jaw_angle;
  params_.lips.aperture = posture.lip_aperture;
  params_.lips.protrusion = posture.lip_protrusion;
  std::string why;
  if (!params_.lips.is_valid(&why)) throw std::invalid_argument("lip parameters: " + why);
  if (!(posture.jaw_angle > -0.1 && posture.jaw_angle < 0.5)) {
    throw std::invalid_argument("jaw angle must be in (-0.1, 0.5) rad, got " +
                                std::to_string(posture.jaw_angle));
  }
  model_.jaw_pose = vt::jaw_pose(params_.jaw, posture.jaw_angle);
  model_.jaw = vt::transformed(model_.jaw_rest, model_.jaw_pose);
  model_.lips = vt::build_lips(params_.lips, model_.jaw_pose);
  simulation_->set_jaw_angle(posture.jaw_angle);
}

std::string VowelModel::description() const {
  char line[200];
  std::snprintf(line, sizeof line,
                "embedded tract: %d hex elements, %d nodes, %zu muscle bundles, airway %d rings %.2f cm",
                static_cast<int>(model_.tongue_mesh.elements.size()), model_.tongue_mesh.node_count(),
                model_.muscles.size(), model_.airway.ring_count, 100.0 * model_.airway.length());
  return line;
}

ForwardResult VowelModel::stored(const Posture& posture) {
  const ForwardResult* found = store_.find(posture);
  if (found == nullptr) return ForwardResult{};
  // The model is left as after a solve: jaw, lips and tongue in the posture.
  set_jaw_and_lips(posture);
  simulation_->set_activations(posture.activations);
  fem::FemModel& fem = simulation_->fem();
  fem.positions() = found->nodes;
  fem.velocities().setZero();
  last_equilibrium_ = found->nodes;
  ForwardResult r = *found;
  r.fem_seconds = r.airway_seconds = r.acoustics_seconds = 0.0;
  r.cached = true;
  return r;
}

bool VowelModel::continue_posture(const Posture& from, const Eigen::Matrix3Xd& from_nodes, const Posture& to,
                                  int fractions, double min_fraction, fem::StaticSummary& summary) {
  fem::FemModel& fem = simulation_->fem();
  fem.positions() = from_nodes;
  fem.velocities().setZero();
  double done = 0.0, step = 1.0 / fractions;
  int iterations = 0;
  while (done < 1.0) {
    const double next = std::min(1.0, done + step);
    const Eigen::Matrix3Xd before = fem.positions();
    simulation_->set_activations(from.activations + next * (to.activations - from.activations));
    simulation_->set_jaw_angle(from.jaw_angle + next * (to.jaw_angle - from.jaw_angle));
    summary = solver_->solve();
    iterations += summary.iterations;
    if (summary.success()) {
      done = next;
    } else {
      fem.positions() = before;
      fem.velocities().setZero();
      step *= 0.5;
      if (step < min_fraction) {
        summary.iterations = iterations;
        return false;
      }
    }
  }
  summary.iterations = iterations;
  return true;
}

ForwardResult VowelModel::evaluate(const Posture& posture, bool warm_start) {
  check_posture(posture);
  if (!warm_start) {
    ForwardResult r = stored(posture);
    if (r.cached) return r;
  }
  ForwardResult r;
  const auto start = std::chrono::steady_clock::now();
  set_jaw_and_lips(posture);
  bool solved = false;
  if (warm_start) {
    fem::FemModel& fem = simulation_->fem();
    fem.positions() = last_equilibrium_;
    fem.velocities().setZero();
    simulation_->set_activations(posture.activations);
    r.fem = solver_->solve();
    solved = r.fem.success();
  }
  // The solver ramps gravity and prescribed motion but not the muscle activations; the full activation
  // applied at rest meets indefinite tangents (slow LDLᵀ factors, failed line searches), so the
  // activations and the jaw opening are ramped in equal fractions from rest.
  if (!solved && !continue_posture(Posture{}, model_.tongue_mesh.nodes, posture,
                                   options_.activation_continuation_steps, 1.0 / 64.0, r.fem)) {
    throw std::runtime_error("static FEM solve failed: " + r.fem.brief_report());
  }
  finish(posture, start, r);
  if (!warm_start) remember(posture, r);
  return r;
}

ForwardResult VowelModel::evaluate_from(const Posture& posture, const Posture& start_posture,
                                        const ForwardResult& start_result) {
  check_posture(posture);
  check_posture(start_posture);
  if (start_result.nodes.cols() != model_.tongue_mesh.node_count()) {
    throw std::invalid_argument("VowelModel::evaluate_from: the start has " +
                                std::to_string(start_result.nodes.cols()) + " nodes, the tongue " +
                                std::to_string(model_.tongue_mesh.node_count()));
  }
  ForwardResult r = stored(posture);
  if (r.cached) return r;
  const auto start = std::chrono::steady_clock::now();
  set_jaw_and_lips(posture);
  // A nearby equilibrium needs one Newton solve, usually without the indefinite tangents of a start from
  // rest. A path that fails twice (a step of 1/4) is abandoned: for a fit, a posture the continuation
  // cannot reach from the centre is a failed step, and a solve from rest would cost several more.
  if (!continue_posture(start_posture, start_result.nodes, posture, 1, 1.0 / 4.0, r.fem)) {
    throw std::runtime_error("static FEM solve from the start posture failed: " + r.fem.brief_report());
  }
  finish(posture, start, r);
  return r;
}

void VowelModel::finish(const Posture& posture, std::chrono::steady_clock::time_point start,
                        ForwardResult& r) {
  r.nodes = simulation_->fem().positions();
  last_equilibrium_ = r.nodes;
  r.contact = contact_->state(r.nodes);
  r.fem_seconds = seconds_since(start);

  start = std::chrono::steady_clock::now();
  r.tongue = model_.tongue_surface;
  model_.surface_embedding.apply(r.nodes, r.tongue.vertices);
  r.airway = vt::rebuild_airway(model_, r.tongue, params_);
  lower_larynx(r.airway, posture.larynx_lowering);
  r.tract = area_function_from_rings(r.airway);
  r.airway_seconds = seconds_since(start);

  start = std::chrono::steady_clock::now();
  r.formants = acoustics::formants_from_transfer_function(r.tract, options_.formant_search);
  r.acoustics_seconds = seconds_since(start);
}

void VowelModel::remember(const Posture& posture, const ForwardResult& result) {
  store_.put(posture, result);
}

acoustics::AreaFunction area_function_from_rings(const vt::AirwayRings& airway) {
  const int n = static_cast<int>(airway.areas.size());
  if (n < 2 || airway.arc_length.size() != n) {
    throw std::invalid_argument("area_function_from_rings: need at least 2 rings with arc lengths");
  }
  acoustics::AreaFunction tract;
  tract.lengths.resize(n);
  tract.areas.resize(n);
  for (int k = 0; k < n; ++k) {
    const double lo = k == 0 ? airway.arc_length[0] : 0.5 * (airway.arc_length[k - 1] + airway.arc_length[k]);
    const double hi =
        k == n - 1 ? airway.arc_length[n - 1] : 0.5 * (airway.arc_length[k] + airway.arc_length[k + 1]);
    tract.lengths[k] = hi - lo;
    tract.areas[k] = std::max(airway.areas[k], kMinArea);
  }
  tract.validate("airway area function");
  return tract;
}

const std::vector<VowelInfo>& vowels() {
  // Targets: Peterson & Barney 1952, men (issue 9: /ʊ/ 440/1020, /ɑ/ 730/1090, /ɪ/ 390/1990, /ə/
  // 500/1500). Seed values: seed 000 Table 1.
  static const std::vector<VowelInfo> list{{"schwa", "ə", 500.0, 1500.0, 470.0, 1510.0},
                                           {"U", "ʊ", 440.0, 1020.0, 510.0, 1359.0},
                                           {"a", "ɑ", 730.0, 1090.0, 670.0, 1280.0},
                                           {"I", "ɪ", 390.0, 1990.0, 300.0, 1920.0}};
  return list;
}

const VowelInfo& vowel(const std::string& name) {
  for (const VowelInfo& v : vowels()) {
    if (v.name == name) return v;
  }
  throw std::invalid_argument("unknown vowel '" + name + "' (known: schwa, U, a, I)");
}

Eigen::VectorXd table1_forces(const std::string& name) {
  // Seed 000 Table 1 columns: gga ggm ggp sty tr il sl [N].
  struct Row {
    const char* name;
    double gga, ggm, ggp, sty, tr, il, sl;
  };
  static const Row rows[] = {{"schwa", 0.32, 0.75, 1.3, 0.64, 6.0, 0.43, 0.75},
                             {"U", 0.65, 0.0, 0.0, 1.4, 1.0, 0.22, 0.0},
                             {"a", 1.4, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0},
                             {"I", 0.0, 0.0, 4.0, 2.25, 8.6, 0.0, 0.54}};
  for (const Row& r : rows) {
    if (name != r.name) continue;
    Eigen::VectorXd f = Eigen::VectorXd::Zero(vt::kMuscleGroupCount);
    f[group_index(vt::MuscleGroup::kGGA)] = r.gga;
    f[group_index(vt::MuscleGroup::kGGM)] = r.ggm;
    f[group_index(vt::MuscleGroup::kGGP)] = r.ggp;
    f[group_index(vt::MuscleGroup::kSTY)] = r.sty;
    f[group_index(vt::MuscleGroup::kTRANS)] = r.tr;
    f[group_index(vt::MuscleGroup::kIL)] = r.il;
    f[group_index(vt::MuscleGroup::kSL)] = r.sl;
    return f;
  }
  throw std::invalid_argument("unknown vowel '" + name + "' (known: schwa, U, a, I)");
}

Eigen::VectorXd table1_activations(const std::string& name) {
  Eigen::VectorXd a = table1_forces(name);
  const auto& groups = vt::all_muscle_groups();
  for (int j = 0; j < a.size(); ++j) {
    a[j] = std::clamp(a[j] / vt::max_force(groups[static_cast<std::size_t>(j)]), 0.0, 1.0);
  }
  return a;
}

Eigen::VectorXd read_activations(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open activations file");
  Eigen::VectorXd a = Eigen::VectorXd::Zero(vt::kMuscleGroupCount);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string where = path + ":" + std::to_string(number) + ": ";
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream fields(line);
    std::string muscle;
    if (!(fields >> muscle)) continue;
    vt::MuscleGroup group{};
    try {
      group = vt::muscle_group_from_string(muscle);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(where + e.what());
    }
    double value = 0.0;
    std::string extra;
    if (!(fields >> value) || (fields >> extra)) {
      throw std::runtime_error(where + "expected 'muscle value', got '" + line + "'");
    }
    if (!(value >= 0.0 && value <= 1.0)) {
      throw std::runtime_error(where + "activation of " + muscle + " must be in [0, 1], got " +
                               std::to_string(value));
    }
    a[group_index(group)] = value;
  }
  return a;
}

}  // namespace glossa::vowel_synth

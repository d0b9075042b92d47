#include "sequence.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "glossa/acoustics/transfer_function.hpp"

namespace glossa::vowel_synth {

namespace vt = glossa::vocal_tract;

namespace {

constexpr double kPi = 3.14159265358979323846;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t");
  return s.substr(first, last - first + 1);
}

// Writes `value` with enough digits to round-trip, so the CSV files carry the computed numbers exactly.
void put(std::ostream& out, double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", value);
  out << buffer;
}

// Moves the mandible and the lips of the airway's copy of the model to `posture` (the tongue
// simulation's jaw frame is set separately): the same update VowelModel applies before a static solve.
void place_jaw_and_lips(vt::VocalTractModel& tract, vt::VocalTractParameters& params,
                        const Posture& posture) {
  params.jaw_angle = posture.jaw_angle;
  params.lips.aperture = posture.lip_aperture;
  params.lips.protrusion = posture.lip_protrusion;
  std::string why;
  if (!params.lips.is_valid(&why)) throw std::invalid_argument("sequence: lip parameters: " + why);
  tract.jaw_pose = vt::jaw_pose(params.jaw, posture.jaw_angle);
  tract.jaw = vt::transformed(tract.jaw_rest, tract.jaw_pose);
  tract.lips = vt::build_lips(params.lips, tract.jaw_pose);
}

}  // namespace

std::vector<SequenceItem> parse_sequence(const std::string& text) {
  std::vector<SequenceItem> items;
  if (trim(text).empty())
    throw std::invalid_argument("--sequence: empty list (expected e.g. \"a:0.3,I:0.3\")");
  std::size_t begin = 0;
  int position = 0;
  while (begin <= text.size()) {
    const std::size_t comma = text.find(',', begin);
    const std::size_t end = comma == std::string::npos ? text.size() : comma;
    const std::string raw = text.substr(begin, end - begin);
    ++position;
    const std::string item = trim(raw);
    const std::string where = "--sequence item " + std::to_string(position) + " ('" + item + "')";
    if (item.empty()) {
      throw std::invalid_argument("--sequence item " + std::to_string(position) +
                                  " is empty (expected vowel:seconds, e.g. \"a:0.3,I:0.3\")");
    }
    const std::size_t colon = item.find(':');
    if (colon == std::string::npos) {
      throw std::invalid_argument(where + ": expected vowel:seconds, e.g. a:0.3");
    }
    SequenceItem s;
    s.vowel = trim(item.substr(0, colon));
    const std::string seconds = trim(item.substr(colon + 1));
    try {
      vowel(s.vowel);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where + ": " + e.what());
    }
    if (seconds.empty()) throw std::invalid_argument(where + ": missing duration in seconds after ':'");
    std::size_t used = 0;
    try {
      s.duration = std::stod(seconds, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != seconds.size() || !std::isfinite(s.duration)) {
      throw std::invalid_argument(where + ": duration '" + seconds + "' is not a number of seconds");
    }
    if (!(s.duration >= kMinSequenceItemDuration && s.duration <= kMaxSequenceItemDuration)) {
      char range[96];
      std::snprintf(range, sizeof range, ": duration %g s is outside [%g, %g] s", s.duration,
                    kMinSequenceItemDuration, kMaxSequenceItemDuration);
      throw std::invalid_argument(where + range);
    }
    items.push_back(s);
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  return items;
}

double sequence_duration(const std::vector<SequenceItem>& items) {
  double t = 0.0;
  for (const SequenceItem& s : items) t += s.duration;
  return t;
}

PostureSchedule::PostureSchedule(std::vector<SequenceItem> items, std::vector<Posture> postures,
                                 double transition)
    : items_(std::move(items)), postures_(std::move(postures)), transition_(transition) {
  if (items_.empty()) throw std::invalid_argument("PostureSchedule: no items");
  if (postures_.size() != items_.size()) {
    throw std::invalid_argument("PostureSchedule: " + std::to_string(postures_.size()) + " postures for " +
                                std::to_string(items_.size()) + " items");
  }
  if (!(transition_ >= 0.0 && std::isfinite(transition_))) {
    throw std::invalid_argument("PostureSchedule: transition must be a finite number >= 0 s");
  }
  starts_.assign(items_.size() + 1, 0.0);
  for (std::size_t k = 0; k < items_.size(); ++k) {
    if (!(items_[k].duration > 0.0 && std::isfinite(items_[k].duration))) {
      throw std::invalid_argument("PostureSchedule: item " + std::to_string(k + 1) + " (" + items_[k].vowel +
                                  ") has a non-positive duration");
    }
    if (postures_[k].activations.size() != vt::kMuscleGroupCount) {
      throw std::invalid_argument("PostureSchedule: posture " + std::to_string(k + 1) + " has " +
                                  std::to_string(postures_[k].activations.size()) +
                                  " activations, expected " + std::to_string(vt::kMuscleGroupCount));
    }
    starts_[k + 1] = starts_[k] + items_[k].duration;
  }
  for (std::size_t k = 0; k + 1 < items_.size(); ++k) {
    // Half a ramp on each side of the boundary: widths ≤ both durations keep neighbouring ramps apart.
    widths_.push_back(std::min({transition_, items_[k].duration, items_[k + 1].duration}));
  }
}

double PostureSchedule::item_start(int k) const {
  if (k < 0 || k > static_cast<int>(items_.size())) throw std::out_of_range("PostureSchedule::item_start");
  return starts_[static_cast<std::size_t>(k)];
}

double PostureSchedule::ramp_width(int k) const {
  if (k < 0 || k >= static_cast<int>(widths_.size())) throw std::out_of_range("PostureSchedule::ramp_width");
  return widths_[static_cast<std::size_t>(k)];
}

double PostureSchedule::boundary_weight(int k, double t) const {
  const double boundary = starts_[static_cast<std::size_t>(k) + 1];
  const double w = widths_[static_cast<std::size_t>(k)];
  if (w <= 0.0) return t >= boundary ? 1.0 : 0.0;
  const double s = (t - (boundary - 0.5 * w)) / w;
  if (s <= 0.0) return 0.0;
  if (s >= 1.0) return 1.0;
  return 0.5 - 0.5 * std::cos(kPi * s);
}

void PostureSchedule::posture_at(double t, Posture& out) const {
  t = std::clamp(t, 0.0, duration());
  const Posture& first = postures_.front();
  out.activations = first.activations;
  out.jaw_angle = first.jaw_angle;
  out.lip_aperture = first.lip_aperture;
  out.lip_protrusion = first.lip_protrusion;
  out.larynx_lowering = first.larynx_lowering;
  for (std::size_t k = 0; k + 1 < postures_.size(); ++k) {
    const double w = boundary_weight(static_cast<int>(k), t);
    if (w == 0.0) continue;
    const Posture& a = postures_[k];
    const Posture& b = postures_[k + 1];
    out.activations += w * (b.activations - a.activations);
    out.jaw_angle += w * (b.jaw_angle - a.jaw_angle);
    out.lip_aperture += w * (b.lip_aperture - a.lip_aperture);
    out.lip_protrusion += w * (b.lip_protrusion - a.lip_protrusion);
    out.larynx_lowering += w * (b.larynx_lowering - a.larynx_lowering);
  }
  // Round-off of the sums must not leave [0, 1] (the activations are blends of values inside it).
  out.activations = out.activations.cwiseMax(0.0).cwiseMin(1.0);
}

Posture PostureSchedule::posture_at(double t) const {
  Posture p;
  posture_at(t, p);
  return p;
}

int item_at(const PostureSchedule& schedule, double t) {
  const int n = static_cast<int>(schedule.items().size());
  for (int k = 0; k < n; ++k) {
    if (t < schedule.item_start(k + 1)) return k;
  }
  return n - 1;
}

fem::ImplicitIntegratorOptions SequenceOptions::default_integrator() {
  fem::ImplicitIntegratorOptions o;
  o.scheme = fem::IntegrationScheme::kBackwardEuler;
  o.newton = fem::NewtonMode::kFullNewton;
  o.relative_tolerance = 1e-6;
  o.max_iterations = 15;
  o.max_factor_age = 4;
  return o;
}

acoustics::TractSynthesizer::Options SequenceOptions::default_synthesis() {
  acoustics::TractSynthesizer::Options o;
  o.source = acoustics::SourceModel::kTwoMass;
  o.lung_pressure = 785.0;
  o.tension = 1.0;
  o.sample_rate = 44100.0;
  o.area_interpolation = acoustics::AreaInterpolation::kPerSample;
  return o;
}

bool SequenceOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& reason) {
    if (why != nullptr) *why = "SequenceOptions::" + reason;
    return false;
  };
  if (!(fem_step > 0.0 && fem_step <= 0.05)) return fail("fem_step must be in (0, 0.05] s");
  if (!(transition >= 0.0 && transition <= 1.0)) return fail("transition must be in [0, 1] s");
  if (length_updates_per_step < 1) return fail("length_updates_per_step must be >= 1");
  if (!(offset_time >= 0.0 && offset_time <= 0.5)) return fail("offset_time must be in [0, 0.5] s");
  std::string inner;
  if (!integrator.is_valid(&inner)) return fail("integrator: " + inner);
  if (!synthesis.is_valid(&inner)) return fail("synthesis: " + inner);
  if (synthesis.area_interpolation != acoustics::AreaInterpolation::kPerSample) {
    return fail("synthesis.area_interpolation must be kPerSample (areas are interpolated between FEM steps)");
  }
  if (why != nullptr) why->clear();
  return true;
}

std::string to_string(SequenceTermination termination) {
  switch (termination) {
    case SequenceTermination::kNotRun:
      return "not run";
    case SequenceTermination::kCompleted:
      return "completed";
    case SequenceTermination::kFemFailed:
      return "FEM step failed";
    case SequenceTermination::kSynthesisFailed:
      return "synthesis failed";
  }
  return "unknown";
}

std::string SequenceSummary::brief_report() const {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer,
                "sequence: %s, %d FEM steps (%d Newton iterations, %d substeps, %d unconverged, %d "
                "factorisations, %d CG iterations, min det F %.3f), %lld samples; FEM %.2f s, airway %.2f s, "
                "formants %.2f s, synthesis %.2f s, total %.2f s",
                to_string(termination).c_str(), fem_steps, newton_iterations, substeps, unconverged_steps,
                factorizations, cg_iterations, min_det_f, samples, fem_seconds, airway_seconds,
                formant_seconds, synthesis_seconds, total_seconds);
  std::string s = buffer;
  if (!success()) s += ": " + message;
  return s;
}

SequenceResult run_sequence(VowelModel& model, const PostureSchedule& schedule, const ForwardResult& start,
                            const SequenceOptions& options, const SequenceProgress& progress) {
  const auto total_start = std::chrono::steady_clock::now();
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  vt::TongueSimulation& sim = model.simulation();
  fem::FemModel& fem = sim.fem();
  if (start.nodes.cols() != fem.node_count() || start.tract.size() < 2) {
    throw std::invalid_argument("run_sequence: `start` is not a forward result of this model");
  }

  // Time grid: steps of fem_step, the last one shortened to end exactly at the utterance's end.
  const double duration = schedule.duration();
  const double h = options.fem_step;
  const int steps = std::max(1, static_cast<int>(std::ceil(duration / h - 1e-9)));
  const double fs = options.synthesis.sample_rate;
  const auto total_samples = static_cast<Eigen::Index>(std::lround(duration * fs));
  auto time_of = [&](int k) { return std::min(duration, k * h); };
  auto sample_of = [&](int k) {
    return k == steps ? total_samples : std::min<Eigen::Index>(total_samples, std::lround(time_of(k) * fs));
  };

  SequenceResult r;
  const int sections = start.tract.size();
  r.audio = Eigen::VectorXd::Zero(total_samples);
  r.times.resize(steps + 1);
  r.areas.resize(steps + 1, sections);
  r.tract_lengths.resize(steps + 1);
  r.formants = Eigen::MatrixXd::Constant(steps + 1, 3, std::nan(""));
  r.activations.resize(steps + 1, vt::kMuscleGroupCount);
  r.jaw_lips.resize(steps + 1, 3);
  r.max_displacement.resize(steps + 1);
  SequenceSummary& summary = r.summary;

  // The start: the first posture's static equilibrium at rest velocity, its activations in the muscles.
  Posture posture = schedule.postures().front();
  vt::VocalTractModel tract = model.model();
  vt::VocalTractParameters params = model.options().tract;
  place_jaw_and_lips(tract, params, posture);
  Posture placed = posture;  // the jaw and lips the airway copy currently has
  fem.positions() = start.nodes;
  fem.velocities().setZero();
  sim.set_activations(posture.activations);
  sim.set_jaw_angle(posture.jaw_angle);

  auto record = [&](int row, double t, const acoustics::AreaFunction& tube,
                    const acoustics::FormantResult& f) {
    r.times[row] = t;
    r.areas.row(row) = tube.areas.transpose();
    r.tract_lengths[row] = tube.total_length();
    for (int j = 0; j < std::min<int>(3, static_cast<int>(f.frequencies.size())); ++j)
      r.formants(row, j) = f.frequencies[j];
    r.activations.row(row) = sim.muscles().activations().transpose();
    r.jaw_lips.row(row) << posture.jaw_angle, posture.lip_aperture, posture.lip_protrusion;
    double largest = 0.0;  // a loop, not a temporary 3 × n matrix
    for (Eigen::Index n = 0; n < start.nodes.cols(); ++n)
      largest = std::max(largest, (fem.positions().col(n) - start.nodes.col(n)).norm());
    r.max_displacement[row] = largest;
  };
  auto t0 = std::chrono::steady_clock::now();
  record(0, 0.0, start.tract,
         acoustics::formants_from_transfer_function(start.tract, model.options().formant_search));
  summary.formant_seconds += seconds_since(t0);

  fem::ImplicitIntegrator integrator(fem, options.integrator);
  acoustics::TractSynthesizer synth(start.tract, options.synthesis);
  // Buffers of the loop, sized once.
  acoustics::AreaFunction previous = start.tract, next = start.tract, blend = start.tract;
  vt::TriangleMesh tongue = model.model().tongue_surface;
  fem::StepSummary step;
  int rows = 1;
  summary.termination = SequenceTermination::kCompleted;
  summary.message = "ok";

  for (int k = 0; k < steps; ++k) {
    const double t1 = time_of(k + 1);
    const double dt = t1 - time_of(k);
    // Backward Euler evaluates the forces at the end of the step: excitations and the jaw of t1.
    schedule.posture_at(t1, posture);
    t0 = std::chrono::steady_clock::now();
    if (options.activation_dynamics) {
      sim.muscles().set_excitations(posture.activations);
      sim.muscles().advance_activations(dt);
    } else {
      sim.set_activations(posture.activations);
    }
    sim.set_jaw_angle(posture.jaw_angle);
    integrator.step(dt, step);
    summary.fem_seconds += seconds_since(t0);
    if (!step.success()) {
      summary.termination = SequenceTermination::kFemFailed;
      char where[64];
      std::snprintf(where, sizeof where, "step %d at t = %.4f s: ", k + 1, t1);
      summary.message = where + step.brief_report();
      break;
    }
    ++summary.fem_steps;
    summary.newton_iterations += step.iterations;
    summary.substeps += step.substeps;
    summary.factorizations += step.factorizations;
    summary.cg_iterations += step.cg_iterations;
    summary.min_det_f = std::min(summary.min_det_f, step.min_det_f);
    if (step.termination == fem::SolverTermination::kMaxIterations) ++summary.unconverged_steps;

    t0 = std::chrono::steady_clock::now();
    model.model().surface_embedding.apply(fem.positions(), tongue.vertices);
    if (posture.jaw_angle != placed.jaw_angle || posture.lip_aperture != placed.lip_aperture ||
        posture.lip_protrusion != placed.lip_protrusion) {
      place_jaw_and_lips(tract, params, posture);
      placed = posture;
    }
    vt::AirwayRings airway = vt::rebuild_airway(tract, tongue, params);
    lower_larynx(airway, std::clamp(posture.larynx_lowering, 0.0, kMaxLarynxLowering));
    next = area_function_from_rings(airway);
    if (next.size() != sections) {
      throw std::runtime_error("sequence: the airway changed its number of sections at t = " +
                               std::to_string(t1));
    }
    summary.airway_seconds += seconds_since(t0);

    t0 = std::chrono::steady_clock::now();
    const acoustics::FormantResult f =
        acoustics::formants_from_transfer_function(next, model.options().formant_search);
    summary.formant_seconds += seconds_since(t0);

    // Audio of [t_k, t_k+1]: areas linear per sample from the previous step's to this step's; lengths in
    // sub-blocks (the synthesizer applies a length change at once).
    t0 = std::chrono::steady_clock::now();
    const Eigen::Index s0 = sample_of(k), s1 = sample_of(k + 1);
    const int parts = options.length_updates_per_step;
    for (int j = 0; j < parts; ++j) {
      const Eigen::Index a = s0 + (s1 - s0) * j / parts, b = s0 + (s1 - s0) * (j + 1) / parts;
      if (b <= a) continue;
      const double w = static_cast<double>(b - s0) / static_cast<double>(s1 - s0);
      blend.lengths = previous.lengths + w * (next.lengths - previous.lengths);
      blend.areas = previous.areas + w * (next.areas - previous.areas);
      synth.set_area_function(blend);
      const double left = duration - static_cast<double>(b) / fs;  // time left after this sub-block
      if (options.offset_time > 0.0 && left < options.offset_time) {
        // Reached linearly over the sub-block: a piecewise-linear fall that ends at 0 with the audio.
        synth.set_lung_pressure(options.synthesis.lung_pressure * std::max(0.0, left) / options.offset_time);
      }
      synth.process(r.audio.data() + a, static_cast<std::size_t>(b - a));
    }
    summary.synthesis_seconds += seconds_since(t0);
    if (synth.summary().termination != acoustics::SynthesisTermination::kOk) {
      summary.termination = SequenceTermination::kSynthesisFailed;
      summary.message = "at t = " + std::to_string(t1) + " s: " + synth.summary().message;
      break;
    }
    previous = next;
    record(rows++, t1, next, f);
    if (progress) progress(k + 1, steps, t1);
  }

  if (rows < steps + 1) {
    r.times.conservativeResize(rows);
    r.areas.conservativeResize(rows, Eigen::NoChange);
    r.tract_lengths.conservativeResize(rows);
    r.formants.conservativeResize(rows, Eigen::NoChange);
    r.activations.conservativeResize(rows, Eigen::NoChange);
    r.jaw_lips.conservativeResize(rows, Eigen::NoChange);
    r.max_displacement.conservativeResize(rows);
  }
  summary.samples = synth.summary().samples;
  summary.total_seconds = seconds_since(total_start);
  return r;
}

void write_sequence_areas_csv(const std::string& path, const SequenceResult& result) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << "time_s,length_m";
  for (Eigen::Index j = 0; j < result.areas.cols(); ++j) out << ",A" << j << "_m2";
  out << '\n';
  for (Eigen::Index i = 0; i < result.times.size(); ++i) {
    put(out, result.times[i]);
    out << ',';
    put(out, result.tract_lengths[i]);
    for (Eigen::Index j = 0; j < result.areas.cols(); ++j) {
      out << ',';
      put(out, result.areas(i, j));
    }
    out << '\n';
  }
  if (!out) throw std::runtime_error(path + ": write failed");
}

void write_sequence_formants_csv(const std::string& path, const SequenceResult& result,
                                 const PostureSchedule& schedule) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << "time_s,F1_hz,F2_hz,F3_hz,vowel\n";
  for (Eigen::Index i = 0; i < result.times.size(); ++i) {
    put(out, result.times[i]);
    for (int j = 0; j < 3; ++j) {
      out << ',';
      put(out, result.formants(i, j));
    }
    out << ',' << schedule.items()[static_cast<std::size_t>(item_at(schedule, result.times[i]))].vowel
        << '\n';
  }
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace glossa::vowel_synth

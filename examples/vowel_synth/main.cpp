// glossa-vowel-synth — muscle activations to vowels through the whole chain of seed 000, on the
// embedded vocal tract (examples/common): static FEM tongue with Blemker muscles, airway re-cast between
// tongue, palate, pharynx, mandible and lips, area function, two-mass glottis time-domain synthesis
// (libacoustics), transfer-function and LPC formants, and a bounded Ceres fit (libinverse) of the
// activations, jaw angle and lip parameters to the Peterson & Barney 1952 targets.
//
// Usage:
//   glossa-vowel-synth [--out DIR] [--vowel NAME[,NAME...]] [--activations FILE] [--jaw-angle RAD]
//                      [--lip-aperture M] [--lip-protrusion M] [--larynx-lowering M] [--f0 HZ]
//                      [--lung-pressure PA]
//                      [--duration S] [--no-fit] [--model default|artisynth [DIR]] [--check]
//                      [--sequence V:S[,V:S...]] [--transition S] [--fem-step S]
//                      [--fem-newton full|linearized] [--factor-age N]
//
// With no arguments: the four vowels of seed 000 Table 1 (schwa, U, a, I), each with the Table 1
// activations (jaw and lips at rest) and with fitted activations, written into vowels-out/.
// Outputs per vowel and source: <name>.wav / <name>_area.csv / <name>.vtu (Table 1 or --activations)
// and <name>_fit.wav / <name>_fit_area.csv / <name>_fit.vtu (fitted); then formants.csv,
// vowel_chart.svg, area_functions.svg and report.md.
// With --sequence "a:0.3,I:0.3" the static vowels are those of the sequence (plus any --vowel), and a
// sixth stage runs the dynamic utterance (sequence.hpp) on their postures (fitted unless --no-fit):
// sequence.wav, sequence_areas.csv, sequence_formants.csv, sequence_spectrogram.svg and sequence.md.
// With --model artisynth [DIR] the same static chain runs on the real ArtiSynth tongue and its palate
// (artisynth_model.hpp; DIR defaults to $GLOSSA_DATA_DIR/artisynth-tongue, else
// ../shared/data/artisynth-tongue).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "artisynth_model.hpp"
#include "fit.hpp"
#include "glossa/acoustics/lpc.hpp"
#include "glossa/acoustics/tract_synthesizer.hpp"
#include "glossa/acoustics/wav.hpp"
#include "glossa/fem/mesh_io.hpp"
#include "outputs.hpp"
#include "sequence.hpp"
#include "sequence_outputs.hpp"
#include "vowel_model.hpp"

namespace {

using namespace glossa;
using namespace glossa::vowel_synth;
namespace vt = glossa::vocal_tract;

struct Arguments {
  std::string out = "vowels-out";
  std::vector<std::string> vowels;  // empty: all four
  std::string activations_file;
  double jaw_angle = 0.0;
  double lip_aperture = Posture{}.lip_aperture;
  double lip_protrusion = 0.0;
  double larynx_lowering = 0.0;
  double f0 = 0.0;  // 0: the two-mass model's own F0 (tension Q = 1)
  double lung_pressure = 785.0;
  double duration = 1.0;
  bool fit = true;
  bool check = false;
  std::vector<SequenceItem> sequence;  // empty: static vowels only
  SequenceOptions sequence_options;
  std::string model = "default";  // or "artisynth"
  std::string model_dir;          // data folder of --model artisynth
};

/// The ArtiSynth data folder when --model artisynth names none.
std::string default_artisynth_dir() {
  const char* env = std::getenv("GLOSSA_DATA_DIR");
  if (env != nullptr && *env != '\0') return (std::filesystem::path(env) / "artisynth-tongue").string();
  return "../shared/data/artisynth-tongue";
}

void usage() {
  std::fprintf(
      stderr,
      "usage: glossa-vowel-synth [--out DIR] [--vowel NAME[,NAME...]] [--activations FILE]\n"
      "         [--jaw-angle RAD] [--lip-aperture M] [--lip-protrusion M] [--larynx-lowering M] [--f0 HZ]\n"
      "         [--lung-pressure PA] [--duration S] [--no-fit] [--model default|artisynth [DIR]] [--check]\n"
      "         [--sequence V:S[,V:S...]] [--transition S] [--fem-step S] [--fem-newton full|linearized]\n"
      "         [--factor-age N]\n"
      "vowels: schwa U a I (default all); FILE: 'muscle value' lines (GGA ... VERT, activation 0..1)\n"
      "--sequence \"a:0.3,I:0.3\": dynamic utterance (vowel:seconds items); --transition: width of the\n"
      "  raised-cosine posture ramps (default 0.08 s); --fem-step: dynamic FEM time step (default 0.005 s);\n"
      "  --fem-newton: Newton iterations per step (default full) or one linearised solve; --factor-age:\n"
      "  later step matrices a factor preconditions (CG) before refactoring (default 4, 0: always "
      "refactor)\n");
}

double number(const std::string& flag, const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(value)) {
    throw std::invalid_argument(flag + ": '" + text + "' is not a number");
  }
  return value;
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::stringstream s(text);
  std::string part;
  while (std::getline(s, part, sep)) {
    if (!part.empty()) parts.push_back(part);
  }
  return parts;
}

Arguments parse(int argc, char** argv) {
  Arguments a;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(flag + " needs a value");
      return argv[++i];
    };
    if (flag == "--out") {
      a.out = value();
    } else if (flag == "--vowel") {
      a.vowels = split(value(), ',');
      for (const std::string& v : a.vowels) vowel(v);  // rejects unknown names
    } else if (flag == "--activations") {
      a.activations_file = value();
    } else if (flag == "--jaw-angle") {
      a.jaw_angle = number(flag, value());
    } else if (flag == "--lip-aperture") {
      a.lip_aperture = number(flag, value());
    } else if (flag == "--lip-protrusion") {
      a.lip_protrusion = number(flag, value());
    } else if (flag == "--larynx-lowering") {
      a.larynx_lowering = number(flag, value());
    } else if (flag == "--f0") {
      a.f0 = number(flag, value());
      if (!(a.f0 >= 50.0 && a.f0 <= 400.0)) throw std::invalid_argument("--f0 must be in [50, 400] Hz");
    } else if (flag == "--lung-pressure") {
      a.lung_pressure = number(flag, value());
      if (!(a.lung_pressure > 0.0 && a.lung_pressure <= 5000.0)) {
        throw std::invalid_argument("--lung-pressure must be in (0, 5000] Pa");
      }
    } else if (flag == "--duration") {
      a.duration = number(flag, value());
      if (!(a.duration >= 0.1 && a.duration <= 30.0))
        throw std::invalid_argument("--duration must be in [0.1, 30] s");
    } else if (flag == "--no-fit") {
      a.fit = false;
    } else if (flag == "--model") {
      a.model = value();
      if (a.model == "artisynth") {
        // The data folder is optional: the next argument, unless it is another option.
        a.model_dir = (i + 1 < argc && std::string(argv[i + 1]).rfind("--", 0) != 0)
                          ? argv[++i]
                          : default_artisynth_dir();
      } else if (a.model != "default") {
        throw std::invalid_argument("--model: '" + a.model + "' is not a model (default, artisynth [DIR])");
      }
    } else if (flag == "--sequence") {
      a.sequence = parse_sequence(value());
    } else if (flag == "--transition") {
      a.sequence_options.transition = number(flag, value());
      if (!(a.sequence_options.transition >= 0.0 && a.sequence_options.transition <= 1.0))
        throw std::invalid_argument("--transition must be in [0, 1] s");
    } else if (flag == "--fem-newton") {
      const std::string m = value();
      if (m == "full") {
        a.sequence_options.integrator.newton = fem::NewtonMode::kFullNewton;
      } else if (m == "linearized") {
        a.sequence_options.integrator.newton = fem::NewtonMode::kLinearized;
      } else {
        throw std::invalid_argument("--fem-newton must be 'full' or 'linearized', got '" + m + "'");
      }
    } else if (flag == "--factor-age") {
      const double n = number(flag, value());
      if (!(n >= 0.0 && n <= 100.0 && n == std::floor(n)))
        throw std::invalid_argument("--factor-age must be an integer in [0, 100]");
      a.sequence_options.integrator.max_factor_age = static_cast<int>(n);
    } else if (flag == "--fem-step") {
      a.sequence_options.fem_step = number(flag, value());
      if (!(a.sequence_options.fem_step >= 1e-4 && a.sequence_options.fem_step <= 0.02))
        throw std::invalid_argument("--fem-step must be in [0.0001, 0.02] s");
    } else if (flag == "--check") {
      a.check = true;
    } else if (flag == "--help" || flag == "-h") {
      usage();
      std::exit(0);
    } else {
      throw std::invalid_argument("unknown option " + flag);
    }
  }
  if (!a.sequence.empty()) {
    if (a.model != "default") {
      throw std::invalid_argument("--sequence runs on the embedded tract only (not with --model " + a.model +
                                  ")");
    }
    if (!a.activations_file.empty()) {
      throw std::invalid_argument(
          "--activations cannot be combined with --sequence (every vowel would get the same posture)");
    }
    // The static stages solve every vowel of the sequence: their postures drive it.
    for (const SequenceItem& item : a.sequence) {
      if (std::find(a.vowels.begin(), a.vowels.end(), item.vowel) == a.vowels.end())
        a.vowels.push_back(item.vowel);
    }
  }
  if (a.vowels.empty()) {
    for (const VowelInfo& v : vowels()) a.vowels.push_back(v.name);
  }
  if (a.model == "artisynth" && !std::filesystem::is_directory(a.model_dir)) {
    throw std::invalid_argument("--model artisynth: data folder '" + a.model_dir +
                                "' not found (give it after 'artisynth' or set GLOSSA_DATA_DIR)");
  }
  if (!(a.jaw_angle >= 0.0 && a.jaw_angle <= 0.3))
    throw std::invalid_argument("--jaw-angle must be in [0, 0.3] rad");
  if (!(a.lip_aperture >= 0.0 && a.lip_aperture <= 0.03)) {
    throw std::invalid_argument("--lip-aperture must be in [0, 0.03] m");
  }
  if (!(a.lip_protrusion >= 0.0 && a.lip_protrusion <= 0.02)) {
    throw std::invalid_argument("--lip-protrusion must be in [0, 0.02] m");
  }
  if (!(a.larynx_lowering >= 0.0 && a.larynx_lowering <= kMaxLarynxLowering)) {
    throw std::invalid_argument("--larynx-lowering must be in [0, " + std::to_string(kMaxLarynxLowering) +
                                "] m");
  }
  return a;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// Time-domain synthesis of a static tract: radiated pressure [Pa] at 44.1 kHz.
Eigen::VectorXd synthesize(const acoustics::AreaFunction& tract, double duration, double lung_pressure,
                           double tension, std::string* report) {
  acoustics::TractSynthesizer::Options options;
  options.lung_pressure = lung_pressure;
  options.tension = tension;
  options.source = acoustics::SourceModel::kTwoMass;
  acoustics::TractSynthesizer synth(tract, options);
  Eigen::VectorXd audio(static_cast<Eigen::Index>(std::lround(duration * options.sample_rate)));
  synth.process(audio.data(), static_cast<std::size_t>(audio.size()));
  if (synth.summary().termination != acoustics::SynthesisTermination::kOk) {
    throw std::runtime_error("synthesis failed: " + synth.summary().message);
  }
  if (report != nullptr) *report = synth.summary().brief_report();
  return audio;
}

/// Steady part of the audio (after the onset, at most the last 0.5 s).
Eigen::VectorXd steady_part(const Eigen::VectorXd& audio, double fs) {
  const Eigen::Index skip = std::min<Eigen::Index>(audio.size() / 3, static_cast<Eigen::Index>(0.1 * fs));
  const Eigen::Index n = std::min<Eigen::Index>(audio.size() - skip, static_cast<Eigen::Index>(0.5 * fs));
  return audio.tail(n);
}

/// Fundamental frequency of a voiced signal by the first normalised-autocorrelation maximum in
/// 60–400 Hz [Hz] (shortest lag within 85 % of the highest peak, parabolic interpolation); 0 when
/// unvoiced.
double estimate_f0(const Eigen::VectorXd& x, double fs) {
  const Eigen::VectorXd s = x.array() - x.mean();
  const auto lag_min = static_cast<Eigen::Index>(fs / 400.0);
  const auto lag_max = static_cast<Eigen::Index>(fs / 60.0);
  if (s.size() < 2 * lag_max) return 0.0;
  const double energy = s.squaredNorm();
  if (energy <= 0.0) return 0.0;
  Eigen::VectorXd r(lag_max + 2);
  for (Eigen::Index lag = 0; lag < r.size(); ++lag) {
    r[lag] = s.head(s.size() - lag).dot(s.tail(s.size() - lag)) / energy;
  }
  Eigen::Index best = lag_min;
  for (Eigen::Index lag = lag_min; lag <= lag_max; ++lag) {
    if (r[lag] > r[best]) best = lag;
  }
  if (r[best] < 0.3) return 0.0;
  // Prefer the shortest lag whose peak comes close to the best: a slightly irregular glottal cycle
  // (period doubling of the two-mass folds) otherwise reports F0/2.
  for (Eigen::Index lag = lag_min + 1; lag < best; ++lag) {
    if (r[lag] >= 0.85 * r[best] && r[lag] >= r[lag - 1] && r[lag] >= r[lag + 1]) {
      best = lag;
      break;
    }
  }
  const double ym = r[best - 1], y0 = r[best], yp = r[best + 1];
  const double denom = ym - 2.0 * y0 + yp;
  const double shift = denom != 0.0 ? 0.5 * (ym - yp) / denom : 0.0;
  return fs / (static_cast<double>(best) + shift);
}

/// One synthesized vowel of one activation source.
VowelOutcome produce(ForwardModel& model, const VowelInfo& info, const std::string& source,
                     const Posture& posture, const std::string& stem, const Arguments& args, double tension,
                     StageTimes& times) {
  VowelOutcome o;
  o.vowel = info;
  o.source = source;
  o.posture = posture;
  o.stem = stem;
  auto start = std::chrono::steady_clock::now();
  o.forward = model.evaluate(posture, false);
  times.fem += o.forward.fem_seconds;
  times.airway += o.forward.airway_seconds;
  times.acoustics += o.forward.acoustics_seconds;
  std::printf("  %-6s %-9s FEM %s\n", info.name.c_str(), source.c_str(),
              o.forward.fem.brief_report().c_str());
  const auto& f = o.forward.formants.frequencies;
  if (f.size() < 3) throw std::runtime_error(info.name + ": fewer than 3 formants below 5.5 kHz");

  start = std::chrono::steady_clock::now();
  std::string synth_report;
  const double fs = 44100.0;
  const Eigen::VectorXd audio =
      synthesize(o.forward.tract, args.duration, args.lung_pressure, tension, &synth_report);
  const Eigen::VectorXd steady = steady_part(audio, fs);
  acoustics::LpcOptions lpc;
  lpc.max_bandwidth = 800.0;
  const acoustics::LpcResult l = acoustics::lpc_formants(steady, fs, lpc);
  o.lpc = Eigen::Vector3d::Constant(std::nan(""));
  for (int k = 0; k < std::min<int>(3, static_cast<int>(l.frequencies.size())); ++k)
    o.lpc[k] = l.frequencies[k];
  o.f0 = estimate_f0(steady, fs);
  times.synthesis += seconds_since(start);

  start = std::chrono::steady_clock::now();
  const std::filesystem::path dir(args.out);
  acoustics::write_wav((dir / (stem + ".wav")).string(), audio, fs);
  vt::write_area_function_csv((dir / (stem + "_area.csv")).string(), o.forward.airway);
  fem::MeshData data;
  data.add_point_vectors("displacement", o.forward.nodes - model.tongue_mesh().nodes);
  data.add_element_sets(model.tongue_mesh(), "muscle_");
  fem::write_vtu(dir / (stem + ".vtu"), model.tongue_mesh(), data, o.forward.nodes);
  times.output += seconds_since(start);
  std::printf("  %-6s %-9s F1 %.0f F2 %.0f F3 %.0f Hz | LPC %.0f %.0f %.0f Hz | f0 %.1f Hz | %s\n",
              info.name.c_str(), source.c_str(), f[0], f[1], f[2], o.lpc[0], o.lpc[1], o.lpc[2], o.f0,
              synth_report.c_str());
  return o;
}

/// Tension factor Q that gives `f0` on a neutral tube: Q scales the two-mass natural frequencies
/// linearly (m/Q, Q·k), so one measurement at Q = 1 and one correction suffice.
double tension_for_f0(double f0, double lung_pressure) {
  const acoustics::AreaFunction neutral = acoustics::AreaFunction::uniform(0.17, 3e-4, 44);
  double q = 1.0;
  for (int pass = 0; pass < 2; ++pass) {
    const Eigen::VectorXd audio = synthesize(neutral, 0.35, lung_pressure, q, nullptr);
    const double measured = estimate_f0(steady_part(audio, 44100.0), 44100.0);
    if (!(measured > 0.0))
      throw std::runtime_error("--f0: the two-mass glottis does not oscillate (check --lung-pressure)");
    q *= f0 / measured;
  }
  return q;
}

/// The dynamic utterance of --sequence on the postures of `outcomes` (stage 6).
std::vector<std::string> run_sequence_stage(VowelModel& model, const Arguments& args, double tension,
                                            const std::vector<VowelOutcome>& outcomes,
                                            const std::string& source) {
  // Each item takes the posture (and the first item also the static equilibrium) that the static stages
  // reported for its vowel and source: the same solve from rest, not a new one.
  std::vector<Posture> postures;
  std::vector<const VowelOutcome*> statics;
  for (const SequenceItem& item : args.sequence) {
    const auto it = std::find_if(outcomes.begin(), outcomes.end(), [&](const VowelOutcome& o) {
      return o.vowel.name == item.vowel && o.source == source;
    });
    if (it == outcomes.end()) throw std::logic_error("sequence: no " + source + " outcome of " + item.vowel);
    postures.push_back(it->posture);
    statics.push_back(&*it);
  }
  const PostureSchedule schedule(args.sequence, postures, args.sequence_options.transition);
  SequenceOptions options = args.sequence_options;
  options.synthesis.lung_pressure = args.lung_pressure;
  options.synthesis.tension = tension;
  const int steps = static_cast<int>(std::ceil(schedule.duration() / options.fem_step - 1e-9));
  std::printf(
      "      %zu items, %.3f s, %s postures, FEM step %.1f ms (%d steps), ramps %.0f ms, "
      "activation dynamics %s\n",
      args.sequence.size(), schedule.duration(), source.c_str(), 1e3 * options.fem_step, steps,
      1e3 * options.transition, options.activation_dynamics ? "Thelen 2003" : "off");
  const auto start = std::chrono::steady_clock::now();
  int reported = 0;
  const SequenceResult result =
      run_sequence(model, schedule, statics.front()->forward, options, [&](int done, int total, double t) {
        const int decile = 10 * done / total;
        if (decile > reported || done == total) {
          reported = decile;
          std::printf("      t = %.3f s (%d/%d FEM steps, %.1f s)\n", t, done, total, seconds_since(start));
          std::fflush(stdout);
        }
      });
  std::printf("      %s\n", result.summary.brief_report().c_str());
  if (!result.summary.success()) throw std::runtime_error(result.summary.brief_report());
  std::vector<Eigen::Vector3d> reference;
  for (const VowelOutcome* o : statics) {
    const auto& f = o->forward.formants.frequencies;
    reference.emplace_back(f[0], f[1], f[2]);
  }
  const double written = write_sequence_outputs(args.out, schedule, result, reference, source);
  std::printf(
      "      sequence.wav, sequence_areas.csv, sequence_formants.csv, sequence_spectrogram.svg, "
      "sequence.md (%.2f s)\n",
      written);
  const Eigen::RowVectorXd f_start = result.formants.row(0);
  const Eigen::RowVectorXd f_end = result.formants.row(result.formants.rows() - 1);
  std::printf("      formants start F1 %.0f F2 %.0f F3 %.0f Hz -> end F1 %.0f F2 %.0f F3 %.0f Hz\n",
              f_start[0], f_start[1], f_start[2], f_end[0], f_end[1], f_end[2]);
  if (!args.check) return {};
  return check_sequence(args.out, schedule, reference);
}

int run(const Arguments& args) {
  const auto total_start = std::chrono::steady_clock::now();
  const int stages = args.sequence.empty() ? 5 : 6;
  std::filesystem::create_directories(args.out);
  StageTimes times;
  // Read inputs before the expensive build so that a bad file fails at once.
  Eigen::VectorXd file_activations;
  if (!args.activations_file.empty()) file_activations = read_activations(args.activations_file);

  std::unique_ptr<ForwardModel> model_owner;
  if (args.model == "artisynth") {
    std::printf("[1/%d] loading the ArtiSynth tongue from %s ...\n", stages, args.model_dir.c_str());
    const ArtisynthVowelModelOptions options;  // named: GCC 12 misreads a defaulted `= {}` here
    model_owner = std::make_unique<ArtisynthVowelModel>(args.model_dir, options);
  } else {
    std::printf("[1/%d] building the embedded vocal tract and tongue simulation ...\n", stages);
    model_owner = std::make_unique<VowelModel>();
  }
  ForwardModel& model = *model_owner;
  times.build = model.build_seconds();
  std::printf("      %s (%.2f s)\n", model.description().c_str(), times.build);

  double tension = 1.0;
  if (args.f0 > 0.0) {
    const auto start = std::chrono::steady_clock::now();
    tension = tension_for_f0(args.f0, args.lung_pressure);
    times.synthesis += seconds_since(start);
    std::printf("      two-mass tension Q = %.3f for f0 = %.1f Hz\n", tension, args.f0);
  }

  const std::string first_source = args.activations_file.empty() ? "table1" : "file";

  std::printf(
      "[2/%d] %s activations (jaw %.3f rad, lips %.1f mm open, %.1f mm protruded, larynx %.1f mm "
      "lowered)\n",
      stages, first_source.c_str(), args.jaw_angle, 1e3 * args.lip_aperture, 1e3 * args.lip_protrusion,
      1e3 * args.larynx_lowering);
  std::vector<VowelOutcome> outcomes;
  for (const std::string& name : args.vowels) {
    const VowelInfo& info = vowel(name);
    Posture p;
    p.activations = args.activations_file.empty() ? table1_activations(name) : file_activations;
    p.jaw_angle = args.jaw_angle;
    p.lip_aperture = args.lip_aperture;
    p.lip_protrusion = args.lip_protrusion;
    p.larynx_lowering = args.larynx_lowering;
    outcomes.push_back(produce(model, info, first_source, p, name, args, tension, times));
  }

  FitReport fit_report;
  if (args.fit) {
    std::printf("[3/%d] fitting activations, jaw and lips to Peterson & Barney (libinverse, Ceres) ...\n",
                stages);
    auto start = std::chrono::steady_clock::now();
    PostureFitter fitter(model);
    fit_report.surrogate_seconds = fitter.surrogate_seconds();
    fit_report.surrogate_evaluations = fitter.surrogate_evaluations();
    std::printf("      surrogate from %d full forward solves (%.2f s)\n", fitter.surrogate_evaluations(),
                fitter.surrogate_seconds());
    for (const std::string& name : args.vowels) {
      const VowelInfo& info = vowel(name);
      FittedVowel fv = fitter.fit(info);
      std::printf("      %-6s %s; verified F1 %.0f F2 %.0f Hz after %d full solves\n", name.c_str(),
                  fv.summary.brief_report().c_str(), fv.verified_f1, fv.verified_f2, fv.full_solves);
      fit_report.vowels.push_back(fv);
    }
    times.fit = seconds_since(start);
    std::printf("[4/%d] synthesizing the fitted vowels ...\n", stages);
    for (const FittedVowel& fv : fit_report.vowels) {
      outcomes.push_back(
          produce(model, vowel(fv.vowel), "fitted", fv.posture, fv.vowel + "_fit", args, tension, times));
    }
  } else {
    std::printf("[3/%d] fit skipped (--no-fit)\n[4/%d] -\n", stages, stages);
  }

  std::printf("[5/%d] writing formants.csv, vowel_chart.svg, area_functions.svg, report.md ...\n", stages);
  const auto start = std::chrono::steady_clock::now();
  write_formants_csv(args.out + "/formants.csv", outcomes);
  write_vowel_chart_svg(args.out + "/vowel_chart.svg", outcomes);
  write_area_plot_svg(args.out + "/area_functions.svg", outcomes);
  times.output += seconds_since(start);
  std::vector<std::string> sequence_problems;
  double sequence_seconds = 0.0;
  if (!args.sequence.empty()) {
    std::printf("[6/6] dynamic utterance (--sequence) ...\n");
    const auto sequence_start = std::chrono::steady_clock::now();
    sequence_problems =
        // parse() allows --sequence only with the embedded tract.
        run_sequence_stage(dynamic_cast<VowelModel&>(model), args, tension, outcomes,
                           args.fit ? "fitted" : first_source);
    sequence_seconds = seconds_since(sequence_start);
  }
  times.total = seconds_since(total_start);
  write_report_md(args.out + "/report.md", outcomes, fit_report, times);
  std::printf(
      "times [s]: build %.2f | FEM %.2f | airway %.2f | formants %.2f | fit %.2f | synthesis+LPC %.2f | "
      "files %.2f | sequence %.2f | total %.2f\n",
      times.build, times.fem, times.airway, times.acoustics, times.fit, times.synthesis, times.output,
      sequence_seconds, times.total);
  if (args.check) {
    std::vector<std::string> problems = check_outcomes(args.out, outcomes);
    problems.insert(problems.end(), sequence_problems.begin(), sequence_problems.end());
    for (const std::string& p : problems) std::fprintf(stderr, "check failed: %s\n", p.c_str());
    if (!problems.empty()) return 2;
    std::printf("check: all outputs present, formants ordered, vowel relations hold%s\n",
                args.sequence.empty() ? "" : "; sequence outputs and formant tracks consistent");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "glossa-vowel-synth: %s\n", e.what());
    return 1;
  }
}

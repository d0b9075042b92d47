#pragma once
/// @file
/// `--sequence` of glossa-vowel-synth: a dynamic utterance (issue 9). The vowels' postures (Table 1 or
/// fitted, from the same run) are blended with raised-cosine transitions into neural excitations, jaw
/// angle and lip parameters as functions of time; the muscles follow through libmuscle's Thelen 2003
/// excitation → activation dynamics; the tongue runs dynamically (libfem ImplicitIntegrator: backward
/// Euler with mass, Rayleigh damping and gravity, the model of the static solves) from the static
/// equilibrium of the first vowel; after every FEM step the smooth tongue surface and the airway are
/// rebuilt, and the two-mass synthesizer (libacoustics) interpolates the area function between FEM steps
/// sample by sample into one continuous 44.1 kHz signal.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "glossa/acoustics/tract_synthesizer.hpp"
#include "glossa/fem/integrator.hpp"
#include "vowel_model.hpp"

namespace glossa::vowel_synth {

/// One item of a sequence: a vowel held for a duration.
struct SequenceItem {
  std::string vowel;      ///< schwa, U, a or I
  double duration = 0.0;  ///< [s], in [kMinSequenceItemDuration, kMaxSequenceItemDuration]
};

constexpr double kMinSequenceItemDuration = 0.02;  ///< shortest item [s] (four FEM steps of 5 ms)
constexpr double kMaxSequenceItemDuration = 10.0;  ///< longest item [s]

/// Parses `"a:0.3,I:0.3"` (comma-separated `vowel:seconds` items, blanks around items allowed).
/// @throws std::invalid_argument naming the item (1-based position and text) for an empty item (as in
/// "a:0.3,,I:0.3"), a missing ':' or duration, an unknown vowel, or a duration that is not a number or
/// lies outside [kMinSequenceItemDuration, kMaxSequenceItemDuration]; also for an empty list.
std::vector<SequenceItem> parse_sequence(const std::string& text);

/// Total duration of `items` [s].
double sequence_duration(const std::vector<SequenceItem>& items);

/// Postures as functions of time: item k's posture is held over its interval; the change from item k to
/// k + 1 is a raised-cosine ramp w(s) = (1 − cos πs)/2 of width min(transition, d_k, d_{k+1}) centred on
/// their boundary, applied to every posture parameter (activations, jaw angle, lip aperture and
/// protrusion). The ramp is C¹ (zero slope at both ends) and the ramps of neighbouring boundaries never
/// overlap, so p(t) = P_0 + Σ_k w_k(t) (P_{k+1} − P_k).
class PostureSchedule {
 public:
  /// `postures[k]` is the posture of `items[k]`; `transition` [s] ≥ 0 (0: steps).
  /// @throws std::invalid_argument on size mismatch, no items, a bad duration or transition.
  PostureSchedule(std::vector<SequenceItem> items, std::vector<Posture> postures, double transition);

  /// The posture at time t [s] (clamped to [0, duration()]) into `out` (no allocation once `out` has
  /// the right size).
  void posture_at(double t, Posture& out) const;
  /// As above, returning a new Posture.
  Posture posture_at(double t) const;
  /// Blend weight of boundary k (between items k and k + 1) at time t, in [0, 1].
  double boundary_weight(int k, double t) const;
  /// Start time of item k [s] (k = items().size() gives the total duration).
  double item_start(int k) const;
  /// Width of the ramp at boundary k [s].
  double ramp_width(int k) const;
  /// Total duration [s].
  double duration() const { return item_start(static_cast<int>(items_.size())); }
  const std::vector<SequenceItem>& items() const { return items_; }
  const std::vector<Posture>& postures() const { return postures_; }
  double transition() const { return transition_; }

 private:
  std::vector<SequenceItem> items_;
  std::vector<Posture> postures_;
  std::vector<double> starts_;  // size items + 1
  std::vector<double> widths_;  // size items − 1
  double transition_ = 0.0;
};

/// Options of run_sequence().
struct SequenceOptions {
  /// FEM time step [s] (5 ms: the tongue's fastest motions take tens of ms; halving it moves the
  /// formant tracks by a few Hz, see docs/vowel-synth-sequence.md).
  double fem_step = 0.005;
  /// Width of the raised-cosine posture ramps between vowels [s].
  double transition = 0.08;
  /// Pass the blended postures as neural excitations through libmuscle's activation dynamics (Thelen
  /// 2003: τa = 15 ms, τd = 50 ms) instead of setting the activations directly.
  bool activation_dynamics = true;
  /// Sub-blocks per FEM step in which the synthesizer's section lengths are updated (the areas are
  /// interpolated per sample in any case; the lengths step once per sub-block).
  int length_updates_per_step = 5;
  /// The lung pressure falls linearly to 0 over the last offset_time of the utterance [s] (the voice
  /// stops without a click; 0: it stops abruptly at the end). The onset is the synthesizer's own ramp
  /// (synthesis.onset_time).
  double offset_time = 0.02;
  /// Time integration of the tongue (defaults from default_integrator()).
  fem::ImplicitIntegratorOptions integrator = default_integrator();
  /// Synthesizer settings: two-mass glottis, lung pressure, tension, 44.1 kHz.
  acoustics::TractSynthesizer::Options synthesis = default_synthesis();

  /// Backward Euler, full Newton to |R| ≤ 1e-6 |R₀| with the factor reused for up to 4 later step
  /// matrices as a CG preconditioner.
  static fem::ImplicitIntegratorOptions default_integrator();
  /// The static vowels' synthesizer settings: two-mass source, 785 Pa, Q = 1, 44.1 kHz.
  static acoustics::TractSynthesizer::Options default_synthesis();
  /// Whether the options are usable; `why` receives the reason naming the field.
  bool is_valid(std::string* why) const;
};

/// How run_sequence() ended.
enum class SequenceTermination {
  kNotRun,           ///< not run
  kCompleted,        ///< every FEM step and every sample were computed
  kFemFailed,        ///< a time step was rejected by the integrator (results up to it are kept)
  kSynthesisFailed,  ///< the synthesizer produced a non-finite sample
};

/// Name of a SequenceTermination value.
std::string to_string(SequenceTermination termination);

/// What run_sequence() did.
struct SequenceSummary {
  SequenceTermination termination = SequenceTermination::kNotRun;
  std::string message = "run_sequence was not called";
  int fem_steps = 0;               ///< FEM steps taken
  int newton_iterations = 0;       ///< over all steps
  int substeps = 0;                ///< integrator substeps over all steps (= fem_steps without cuts)
  int unconverged_steps = 0;       ///< steps accepted without reaching the tolerance
  int factorizations = 0;          ///< numeric factorisations
  int cg_iterations = 0;           ///< preconditioned CG iterations (factor reuse)
  long long samples = 0;           ///< audio samples
  double min_det_f = 1.0;          ///< smallest det F over all steps
  double fem_seconds = 0.0;        ///< integrator [s]
  double airway_seconds = 0.0;     ///< surface embedding + airway rebuild + area function [s]
  double formant_seconds = 0.0;    ///< transfer-function formants of every step [s]
  double synthesis_seconds = 0.0;  ///< time-domain synthesis [s]
  double total_seconds = 0.0;      ///< wall time of run_sequence [s]

  bool success() const { return termination == SequenceTermination::kCompleted; }
  /// One line: termination, steps, iterations, factorisations, times.
  std::string brief_report() const;
};

/// The dynamic utterance.
struct SequenceResult {
  Eigen::VectorXd audio;             ///< radiated pressure [Pa] at options.synthesis.sample_rate
  Eigen::VectorXd times;             ///< FEM step times [s], first 0 (the start equilibrium)
  Eigen::MatrixXd areas;             ///< section areas [m²], one row per time
  Eigen::VectorXd tract_lengths;     ///< total tract length [m] per time
  Eigen::MatrixXd formants;          ///< F1–F3 of the transfer function [Hz] per time (NaN: not found)
  Eigen::MatrixXd activations;       ///< exciter activations per time (order of all_muscle_groups())
  Eigen::MatrixXd jaw_lips;          ///< jaw angle [rad], lip aperture [m], protrusion [m] per time
  Eigen::VectorXd max_displacement;  ///< largest node displacement from the start equilibrium [m]
  SequenceSummary summary;           ///< what happened
};

/// Progress callback: (FEM steps done, FEM steps in total, simulated time [s]).
using SequenceProgress = std::function<void(int, int, double)>;

/// Runs the utterance of `schedule` on `model`'s tongue simulation. `start` must be the static
/// equilibrium of the schedule's first posture computed by `model.evaluate(posture, false)` (so the
/// run does not depend on anything evaluated before). Leaves the model's simulation in the final state.
/// Every buffer of the results, the synthesizer and the integrator are allocated before the time loop;
/// the per-sample synthesis and the FEM step do not allocate, but the per-step airway rebuild and formant
/// search of glossa::vocal_tract / glossa::acoustics return new objects (tens of kB per 5 ms step).
/// @throws std::invalid_argument on invalid options or a `start` that does not match the model.
SequenceResult run_sequence(VowelModel& model, const PostureSchedule& schedule, const ForwardResult& start,
                            const SequenceOptions& options = {}, const SequenceProgress& progress = {});

/// Writes sequence_areas.csv: `time_s,length_m,A0_m2,...` (one row per FEM step).
void write_sequence_areas_csv(const std::string& path, const SequenceResult& result);
/// Writes sequence_formants.csv: `time_s,F1_hz,F2_hz,F3_hz,vowel` (one row per FEM step; `vowel` is the
/// item whose interval contains the time; an empty formant is written as nan).
void write_sequence_formants_csv(const std::string& path, const SequenceResult& result,
                                 const PostureSchedule& schedule);

/// Index of the item whose interval contains t (the last for t ≥ duration).
int item_at(const PostureSchedule& schedule, double t);

}  // namespace glossa::vowel_synth

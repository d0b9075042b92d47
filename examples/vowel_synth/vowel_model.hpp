#pragma once
/// @file
/// The forward chain of glossa-vowel-synth for the embedded vocal tract (seed 000, sections 2–4):
/// posture (11 exciter activations, jaw angle, lip aperture and protrusion) → static FEM equilibrium of
/// the tongue with its Blemker muscle layers → deformed smooth tongue surface (trilinear embedding) →
/// airway rings re-cast between tongue, palate, pharynx, mandible and lips → area function →
/// transfer-function formants (libacoustics). The static solve keeps the tongue out of the palate and the
/// pharyngeal wall by penalty contact (vocal_tract::TongueContactField).

#include <Eigen/Core>
#include <chrono>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "glossa/acoustics/area_function.hpp"
#include "glossa/acoustics/transfer_function.hpp"
#include "glossa/fem/static_solver.hpp"
#include "glossa/vocal_tract/tongue_contact.hpp"
#include "glossa/vocal_tract/tongue_simulation.hpp"
#include "glossa/vocal_tract/vocal_tract_model.hpp"

namespace glossa::vowel_synth {

/// Smallest cross-section handed to the acoustics [m²] (0.05 cm²): a ring squeezed shut (the tongue
/// against the palate, or through it when contact is off) stays a narrow constriction.
constexpr double kMinArea = 5e-6;

/// A vocal tract posture: everything the forward model is driven by.
struct Posture {
  /// Exciter activations in [0, 1], order of vocal_tract::all_muscle_groups() (GGA ... VERT).
  Eigen::VectorXd activations = Eigen::VectorXd::Zero(vocal_tract::kMuscleGroupCount);
  double jaw_angle = 0.0;       ///< jaw opening about the temporomandibular axis [rad]
  double lip_aperture = 0.010;  ///< vertical lip opening at the midline [m] (model default)
  double lip_protrusion = 0.0;  ///< forward lip extension [m]
  /// Lowering of the larynx below its rest height [m], in [0, kMaxLarynxLowering]: lengthens the lowest
  /// part of the tract (lower_larynx), as the larynx-height parameter of Maeda's articulatory model.
  /// The tongue and the airway walls do not move with it.
  double larynx_lowering = 0.0;
};

/// Largest larynx lowering a posture may ask for [m] (about what rounded back vowels show, Sundberg &
/// Nordström 1976 report up to about 1 cm).
constexpr double kMaxLarynxLowering = 0.015;

/// Length of the lowest part of the tract, from the glottis, that a larynx lowering stretches [m]: the
/// laryngeal vestibule and the hypopharynx below the tongue root.
constexpr double kLarynxRegion = 0.02;

/// Lowers the larynx by `lowering` [m]: the rings within kLarynxRegion of the glottis move apart
/// uniformly (arc length s → s (1 + lowering / kLarynxRegion)) and every ring above moves up by
/// `lowering`, so that the tract is longer by `lowering` with the same cross-sections. Ring positions
/// (centres, vertices) stay: only arc lengths change.
/// @throws std::invalid_argument when `lowering` is outside [0, kMaxLarynxLowering].
void lower_larynx(vocal_tract::AirwayRings& airway, double lowering);

/// Result of one full forward evaluation.
struct ForwardResult {
  fem::StaticSummary fem;             ///< static solve of the tongue
  Eigen::Matrix3Xd nodes;             ///< deformed FEM node positions [m]
  vocal_tract::TriangleMesh tongue;   ///< deformed smooth tongue surface
  vocal_tract::AirwayRings airway;    ///< airway rings of the posture
  acoustics::AreaFunction tract;      ///< area function glottis → lips (one section per ring)
  acoustics::FormantResult formants;  ///< transfer-function formants
  double fem_seconds = 0.0;           ///< wall time of the static solve [s]
  double airway_seconds = 0.0;        ///< wall time of the surface + airway rebuild [s]
  double acoustics_seconds = 0.0;     ///< wall time of the formant search [s]
  vocal_tract::ContactState contact;  ///< tongue–wall contact at the equilibrium (empty when contact is off)
  /// True when VowelModel::evaluate returned a stored solve of the same posture (the times above are
  /// then zero: the work was done, and counted, when it was first solved).
  bool cached = false;
};

/// Options of VowelModel.
struct VowelModelOptions {
  vocal_tract::VocalTractParameters tract;  ///< embedded model parameters (jaw and lips at rest)
  /// Static solver (gravity in one load step; |R| below 1e-6 of the load moves the formants by far less
  /// than 0.1 Hz).
  fem::StaticSolverOptions solver = default_solver();
  /// A solve from rest ramps the activations in this many equal fractions (halved on failure).
  int activation_continuation_steps = 3;
  /// Penalty contact of the tongue with the palate and the pharyngeal wall in the static solve.
  bool contact = true;
  vocal_tract::TongueContactOptions contact_options;  ///< its penalty stiffness and search distance
  acoustics::FormantSearchOptions formant_search;     ///< formant search (physics = synthesizer's)

  /// The static-solver defaults used here: 1 load step, relative tolerance 1e-6.
  static fem::StaticSolverOptions default_solver();
  /// Whether the options are usable; `why` receives the reason.
  bool is_valid(std::string* why) const;
};

/// Throws std::invalid_argument when `posture` has not one activation per muscle group or one outside
/// [0, 1] (naming the group), or a larynx lowering outside [0, kMaxLarynxLowering].
void check_posture(const Posture& posture);

/// The last few solves from rest, by posture. A solve from rest is a function of the posture alone, so a
/// stored result stands for a new solve bit for bit; the fit's verified postures are answered from it.
class RestSolveStore {
 public:
  /// Keeps at most `capacity` postures (the oldest goes first).
  explicit RestSolveStore(std::size_t capacity) : capacity_(capacity) {}
  /// The stored result of exactly this posture, or null.
  const ForwardResult* find(const Posture& posture) const;
  /// Stores (or replaces) the result of `posture`, marked not cached.
  void put(const Posture& posture, const ForwardResult& result);

 private:
  std::size_t capacity_;
  std::vector<std::pair<Posture, ForwardResult>> entries_;  // oldest first
};

/// What the program, the fit and the outputs need of a vocal tract model: the forward chain posture →
/// formants, and what describes it. Implemented by VowelModel (the embedded tract) and
/// ArtisynthVowelModel (the real ArtiSynth tongue, `--model artisynth`).
class ForwardModel {
 public:
  virtual ~ForwardModel() = default;
  /// Full forward solve of `posture` (see VowelModel::evaluate).
  virtual ForwardResult evaluate(const Posture& posture, bool warm_start = false) = 0;
  /// Full forward solve of `posture` continued from the equilibrium `start_result` of `start_posture`
  /// (faster than from rest when the two are close). The result depends on the three arguments only.
  /// This default solves from rest.
  virtual ForwardResult evaluate_from(const Posture& posture, const Posture& start_posture,
                                      const ForwardResult& start_result) {
    (void)start_posture;
    (void)start_result;
    return evaluate(posture, false);
  }
  /// Stores a solve of `posture` so that evaluate(posture) returns it without solving.
  virtual void remember(const Posture& posture, const ForwardResult& result) = 0;
  /// An independent model built identically (the fit's second thread solves on it).
  virtual std::unique_ptr<ForwardModel> make_twin() const = 0;
  /// The rest FEM mesh of the tongue (ForwardResult::nodes are its deformed nodes).
  virtual const fem::VolumeMesh& tongue_mesh() const = 0;
  /// The formant search of the forward solves (physics = synthesizer's).
  virtual const acoustics::FormantSearchOptions& formant_search() const = 0;
  /// The lip shape whose opening area the fit parameterises.
  virtual const vocal_tract::LipParameters& lip_parameters() const = 0;
  /// Seconds spent building the model.
  virtual double build_seconds() const = 0;
  /// One line for progress output.
  virtual std::string description() const = 0;
};

/// Builds the embedded tract and its tongue simulation once and evaluates postures.
class VowelModel final : public ForwardModel {
 public:
  /// Builds the model (about 1 s). @throws std::invalid_argument on invalid options.
  explicit VowelModel(const VowelModelOptions& options = {});

  /// Full forward solve of `posture`. With `warm_start` the FEM starts from the previous equilibrium
  /// (faster inside a fit); otherwise from the rest configuration (what reported results use, so they do
  /// not depend on what was evaluated before). @throws std::runtime_error when the static solve fails.
  /// A solve from rest is a function of the posture alone, so postures solved from rest before (or
  /// handed to remember()) are answered from a small store, bit for bit the same.
  ForwardResult evaluate(const Posture& posture, bool warm_start = false) override;

  /// Continuation from `start_result` (an equilibrium of `start_posture`, e.g. solved by an identically
  /// built model) to `posture`: activations and jaw angle move in one step, halved on failure. Answered
  /// from the store when `posture` is in it; its own result is not stored.
  /// @throws std::runtime_error when the continuation still fails at a step of 1/4.
  ForwardResult evaluate_from(const Posture& posture, const Posture& start_posture,
                              const ForwardResult& start_result) override;

  /// Stores `result`, a solve of `posture` (by this or an identically built model, from rest or by
  /// evaluate_from), so that evaluate(posture) returns it without solving. Keeps the last kCacheSize
  /// postures.
  void remember(const Posture& posture, const ForwardResult& result) override;

  /// Postures kept by the store of solves from rest.
  static constexpr std::size_t kCacheSize = 12;

  /// A VowelModel with the same options.
  std::unique_ptr<ForwardModel> make_twin() const override { return std::make_unique<VowelModel>(options_); }
  /// The embedded hex tongue at rest.
  const fem::VolumeMesh& tongue_mesh() const override { return model_.tongue_mesh; }
  /// options().formant_search.
  const acoustics::FormantSearchOptions& formant_search() const override { return options_.formant_search; }
  /// options().tract.lips.
  const vocal_tract::LipParameters& lip_parameters() const override { return options_.tract.lips; }
  /// Elements, nodes, bundles and the rest airway.
  std::string description() const override;

  /// The embedded model (jaw and lips of the last evaluated posture).
  const vocal_tract::VocalTractModel& model() const { return model_; }
  /// The tongue simulation.
  vocal_tract::TongueSimulation& simulation() { return *simulation_; }
  /// The options.
  const VowelModelOptions& options() const { return options_; }
  /// Seconds spent building the model and the simulation.
  double build_seconds() const override { return build_seconds_; }

 private:
  void set_jaw_and_lips(const Posture& posture);
  // The stored solve of `posture` with the model set to it (cached = true), or an empty result.
  ForwardResult stored(const Posture& posture);
  // Moves activations and jaw angle from `from` (equilibrium from_nodes) to `to` in `fractions` equal
  // steps, each solved from the previous equilibrium, halving a step that fails; false (summary of the
  // failed solve) once a step would drop below min_fraction.
  bool continue_posture(const Posture& from, const Eigen::Matrix3Xd& from_nodes, const Posture& to,
                        int fractions, double min_fraction, fem::StaticSummary& summary);
  // Surface, airway, area function and formants of the equilibrium in the FEM model; fem_seconds since
  // `start`.
  void finish(const Posture& posture, std::chrono::steady_clock::time_point start, ForwardResult& r);

  VowelModelOptions options_;
  vocal_tract::VocalTractParameters params_;
  vocal_tract::VocalTractModel model_;
  std::unique_ptr<vocal_tract::TongueSimulation> simulation_;
  std::shared_ptr<vocal_tract::TongueContactField> contact_;
  std::unique_ptr<fem::StaticSolver> solver_;
  Eigen::Matrix3Xd last_equilibrium_;
  RestSolveStore store_{kCacheSize};
  double build_seconds_ = 0.0;
};

/// Area function of airway rings: one section per ring, centred on it (half spacings at both ends), so
/// that the total length equals the centre-line length; areas clamped below at kMinArea.
acoustics::AreaFunction area_function_from_rings(const vocal_tract::AirwayRings& airway);

/// Seed 000 Table 1 activations [N] of vowel `name` (schwa, U, a, I) divided by each group's maximum
/// force (Buchaillard 2009), clamped to [0, 1]; order of all_muscle_groups().
/// @throws std::invalid_argument for an unknown vowel.
Eigen::VectorXd table1_activations(const std::string& name);

/// The seed's Table 1 muscle forces [N] of vowel `name` per group (zero where the table has none).
Eigen::VectorXd table1_forces(const std::string& name);

/// One vowel of the program: name, IPA symbol, Peterson & Barney 1952 target, seed 000 Table 1 formants.
struct VowelInfo {
  std::string name;  ///< schwa, U, a, I
  std::string ipa;   ///< ə, ʊ, ɑ, ɪ
  double target_f1;  ///< [Hz]
  double target_f2;  ///< [Hz]
  double seed_f1;    ///< seed 000 Table 1 F1 [Hz]
  double seed_f2;    ///< seed 000 Table 1 F2 [Hz]
};

/// The four vowels of seed 000 Table 1 in the table's order.
const std::vector<VowelInfo>& vowels();

/// The vowel called `name`. @throws std::invalid_argument listing the known names.
const VowelInfo& vowel(const std::string& name);

/// Reads `muscle value` lines (muscle names as muscle_group_from_string, values activations in [0, 1];
/// `#` comments, blank lines ignored). @throws std::runtime_error naming the file and line of an unknown
/// muscle, a malformed value or a value outside [0, 1].
Eigen::VectorXd read_activations(const std::string& path);

}  // namespace glossa::vowel_synth

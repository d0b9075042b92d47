#pragma once
/// @file
/// Fit of a vowel posture (11 exciter activations, jaw angle, lip aperture and protrusion, larynx
/// lowering) to target
/// formants with libinverse's bounded Ceres fit, in a reduced space so that a fit costs a few full
/// forward solves instead of hundreds:
///  1. a surrogate of the area function, built once: section lengths linear and log-areas linear in the
///     15 normalised parameters, from one full forward solve at rest and one per parameter (secants
///     over a large step, since the tongue responds nonlinearly); the lip aperture is parameterised by
///     the logarithm of the lip opening area, so that the lip sections' log-areas are linear in it;
///  2. glossa::inverse::BoundedFit on the surrogate's transfer-function formants (F1, F2; weights 1/t)
///     with a trust-region term that keeps the step near the surrogate's centre;
///  3. verification of the step by full forward solves (FEM, airway, formants); every verified posture
///     re-linearises the surrogate (Broyden's secant update of the area-function Jacobian, Broyden 1965,
///     and a new centre at the best verified posture, where the surrogate is then exact), the trust
///     region grows after a step that improved the verified formants and shrinks after one that did
///     not. Only verified formants are reported.
/// With two threads every round verifies two steps at once (the trust-region step and half of it) on two
/// independent copies of the forward model. The surrogate's solves start from rest; a verification solve
/// is continued from the equilibrium of the current centre (ForwardModel::evaluate_from), which both
/// models are handed, so the result does not depend on the threads' timing (it does depend on the thread
/// count: one thread verifies only the full step).

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "glossa/inverse/bounded_fit.hpp"
#include "vowel_model.hpp"

namespace glossa::vowel_synth {

/// Number of fitted parameters: 11 activations, jaw angle, lip aperture, lip protrusion, larynx lowering.
constexpr int kFitParameterCount = vocal_tract::kMuscleGroupCount + 4;

/// Ranges and settings of the fit; each parameter maps the normalised u ∈ [0, 1] onto its range.
struct PostureFitOptions {
  /// Activation at u = 1 (linear). Seed 000 Table 1 needs at most 0.11; the backing of /ʊ/ and /ɑ/
  /// needs hyoglossus at 0.5 and above (with a bound of 0.5 the fitted /ɑ/ keeps F2 near 1250 Hz, 0.7
  /// brings it to about 1230 Hz, and /ʊ/ reaches the bound either way).
  double max_activation = 0.7;
  /// Jaw opening at u = 1 [rad] (linear, about 5°). The static solve of the embedded tongue stops
  /// converging near 0.12 rad (the jaw attachments stretch the floor against the hyoid attachments).
  double max_jaw_angle = 0.09;
  /// Lip aperture at u = 0 [m]: 0 leaves the 1 mm lip channel of the lip model (opening ≈ 0.44 cm²).
  double min_lip_aperture = 0.0;
  /// Lip aperture at u = 1 [m]. In between, the lip opening area (LipParameters::opening_area) is
  /// geometric in u, so that the lip sections' log-areas are linear in it like the surrogate assumes.
  double max_lip_aperture = 0.025;
  double max_lip_protrusion = 0.015;  ///< lip protrusion at u = 1 [m] (linear)
  double max_larynx_lowering = 0.01;  ///< larynx lowering at u = 1 [m] (linear, ≤ kMaxLarynxLowering)
  /// Step in u of the surrogate's secants (upwards, or downwards when the rest value leaves no room).
  double secant_step = 0.5;
  double regularization = 2e-3;  ///< Tikhonov weight toward the rest posture (in relative-error² units)
  /// Initial trust-region weight ρ of ½ρ‖u − u_centre‖² (relative-error² units): small, the first
  /// surrogate is trusted; ×4 after a round that did not improve the verified error, ÷2 after one that did.
  double trust_weight = 1e-3;
  int max_iterations = 15;     ///< trust-region iterations per surrogate fit
  int max_rounds = 6;          ///< verification rounds per vowel (each 1 or 2 full solves)
  double accept_error = 0.08;  ///< stop once max(|F1 − t1|/t1, |F2 − t2|/t2) of a verified posture is below
  /// Threads (1 or 2): with 2 the secants and each round's two verification solves run on two
  /// independent copies of the forward model.
  int threads = 2;

  /// Whether the options are usable; `why` receives the reason.
  bool is_valid(std::string* why) const;
};

/// Result of fitting one vowel.
struct FittedVowel {
  std::string vowel;                   ///< vowel name
  Posture posture;                     ///< fitted posture (best verified)
  inverse::BoundedFitSummary summary;  ///< surrogate fit of the round that found it
  double surrogate_f1 = 0.0;           ///< surrogate formants predicted for it [Hz]
  double surrogate_f2 = 0.0;
  double verified_f1 = 0.0;  ///< full-forward-solve formants at the solution [Hz]
  double verified_f2 = 0.0;
  int full_solves = 0;   ///< verification solves used
  int rounds = 0;        ///< verification rounds used
  double seconds = 0.0;  ///< wall time of this vowel's fit [s]
};

/// Builds the surrogate on construction and fits vowels.
class PostureFitter {
 public:
  /// Builds the surrogate with kFitParameterCount full forward solves of `model` (rest and one per
  /// parameter except the larynx lowering, whose secant needs none; and, with two
  /// threads, of a second model built with the same options).
  /// @throws std::invalid_argument on invalid options; std::runtime_error when a solve fails.
  explicit PostureFitter(ForwardModel& model, const PostureFitOptions& options = {});
  ~PostureFitter();
  PostureFitter(const PostureFitter&) = delete;
  PostureFitter& operator=(const PostureFitter&) = delete;

  /// Fits `info`'s Peterson & Barney target. The best verified solve is left in `model`'s cache, so that
  /// evaluating the fitted posture again from rest costs nothing.
  FittedVowel fit(const VowelInfo& info);

  /// The posture of normalised parameters u (size kFitParameterCount, each clamped to [0, 1]).
  Posture posture(const Eigen::VectorXd& u) const;
  /// Normalised parameters of `p` (inverse of posture() inside the ranges, clamped outside).
  Eigen::VectorXd parameters(const Posture& p) const;
  /// Normalised parameters of the rest posture (no activation, jaw closed, default lips).
  Eigen::VectorXd rest() const;
  /// The rest-centred surrogate area function at u.
  acoustics::AreaFunction surrogate(const Eigen::VectorXd& u) const;

  /// Full forward solves spent on the surrogate.
  int surrogate_evaluations() const { return surrogate_evaluations_; }
  /// Wall time of the surrogate (including the second model's build) [s].
  double surrogate_seconds() const { return surrogate_seconds_; }

  /// A linearisation of the area function: lengths [m] and log-areas (of m²) at `u`, and their
  /// derivatives with respect to u (sections × kFitParameterCount).
  struct Linearisation {
    Eigen::VectorXd u;            ///< centre (normalised parameters)
    Eigen::VectorXd lengths;      ///< section lengths at the centre [m]
    Eigen::VectorXd log_areas;    ///< log of the section areas at the centre (areas in m²)
    Eigen::MatrixXd d_lengths;    ///< ∂lengths/∂u [m] (sections × kFitParameterCount)
    Eigen::MatrixXd d_log_areas;  ///< ∂log-areas/∂u (sections × kFitParameterCount)
    /// The area function predicted at `v` (areas clamped to [kMinArea, 10 cm²]).
    acoustics::AreaFunction at(const Eigen::VectorXd& v) const;
    /// Updates the Jacobians with the secants from the centre to every solved posture (`solved_u`,
    /// their area functions `solved`): Broyden's least-change rank-k update, exact along the steps.
    void update(const std::vector<Eigen::VectorXd>& solved_u,
                const std::vector<acoustics::AreaFunction>& solved);
    /// Moves the centre to the exactly solved posture (v, tract) without changing the Jacobians.
    void recentre(const Eigen::VectorXd& v, const acoustics::AreaFunction& tract);
  };

 private:
  Eigen::Vector2d formants(const acoustics::AreaFunction& tract) const;
  /// Full solves of `postures` (in parallel on the two models), from rest or, with `start`, continued
  /// from the equilibrium `start_result` of posture `start`; a failed solve leaves ok[k] false.
  void solve_all(const std::vector<Posture>& postures, std::vector<ForwardResult>& results,
                 std::vector<bool>& ok, std::vector<std::string>& errors, const Posture* start = nullptr,
                 const ForwardResult* start_result = nullptr);

  ForwardModel& model_;
  std::unique_ptr<ForwardModel> helper_;  // second forward model for the second thread
  PostureFitOptions options_;
  acoustics::FormantSearchOptions search_;
  double area_min_ = 0.0, area_max_ = 0.0;       // lip opening area at u = 0 and u = 1 [m²]
  double area_slope_ = 0.0, area_offset_ = 0.0;  // opening area = offset + slope · aperture
  Linearisation base_;
  ForwardResult rest_result_;
  int surrogate_evaluations_ = 0;
  double surrogate_seconds_ = 0.0;
};

}  // namespace glossa::vowel_synth

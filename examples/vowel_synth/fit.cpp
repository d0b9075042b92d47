#include "fit.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <stdexcept>
#include <thread>

namespace glossa::vowel_synth {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

constexpr int kActivations = vocal_tract::kMuscleGroupCount;
constexpr int kJaw = kActivations;
constexpr int kAperture = kJaw + 1;
constexpr int kProtrusion = kJaw + 2;
constexpr int kLarynx = kJaw + 3;
constexpr double kMaxArea = 1e-3;  // 10 cm²: no section of an adult tract is wider

double max_relative_error(const Eigen::Vector2d& f, const VowelInfo& v) {
  return std::max(std::abs(f[0] - v.target_f1) / v.target_f1, std::abs(f[1] - v.target_f2) / v.target_f2);
}

}  // namespace

bool PostureFitOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = "PostureFitOptions::" + m;
    return false;
  };
  if (!(max_activation > 0.0 && max_activation <= 1.0)) return fail("max_activation must be in (0, 1]");
  if (!(max_jaw_angle > 0.0 && max_jaw_angle < 0.5)) return fail("max_jaw_angle must be in (0, 0.5) rad");
  if (!(min_lip_aperture >= 0.0 && max_lip_aperture > min_lip_aperture)) {
    return fail("lip aperture range must satisfy 0 <= min < max");
  }
  if (!(max_lip_protrusion > 0.0 && max_lip_protrusion < 0.03))
    return fail("max_lip_protrusion must be in (0, 0.03) m");
  if (!(max_larynx_lowering > 0.0 && max_larynx_lowering <= kMaxLarynxLowering))
    return fail("max_larynx_lowering must be in (0, " + std::to_string(kMaxLarynxLowering) + "] m");
  if (!(secant_step > 0.0 && secant_step <= 1.0)) return fail("secant_step must be in (0, 1]");
  if (!(regularization >= 0.0)) return fail("regularization must be >= 0");
  if (!(trust_weight >= 0.0)) return fail("trust_weight must be >= 0");
  if (max_iterations < 1 || max_rounds < 1) return fail("max_iterations and max_rounds must be >= 1");
  if (!(accept_error > 0.0)) return fail("accept_error must be > 0");
  if (threads != 1 && threads != 2) return fail("threads must be 1 or 2");
  return true;
}

// ---- linearisation -----------------------------------------------------------------------------------

acoustics::AreaFunction PostureFitter::Linearisation::at(const Eigen::VectorXd& v) const {
  const Eigen::VectorXd du = v - u;
  acoustics::AreaFunction t;
  t.lengths = (lengths + d_lengths * du).cwiseMax(1e-4);
  t.areas = (log_areas + d_log_areas * du).array().exp().matrix().cwiseMax(kMinArea).cwiseMin(kMaxArea);
  return t;
}

void PostureFitter::Linearisation::recentre(const Eigen::VectorXd& v, const acoustics::AreaFunction& tract) {
  u = v;
  lengths = tract.lengths;
  log_areas = tract.areas.array().log();
}

void PostureFitter::Linearisation::update(const std::vector<Eigen::VectorXd>& solved_u,
                                          const std::vector<acoustics::AreaFunction>& solved) {
  // Broyden's secant condition J Δu_k = ΔY_k for every solved posture k, with the least change of J in
  // the Frobenius norm: J += (ΔY − J ΔU) ΔU⁺. ΔU⁺ (minimum-norm pseudo-inverse) also copes with
  // (nearly) collinear steps.
  const int k = static_cast<int>(solved_u.size());
  if (k == 0) return;
  const Eigen::Index n = u.size();
  Eigen::MatrixXd du(n, k), dl(lengths.size(), k), da(log_areas.size(), k);
  for (int j = 0; j < k; ++j) {
    du.col(j) = solved_u[static_cast<std::size_t>(j)] - u;
    dl.col(j) = solved[static_cast<std::size_t>(j)].lengths - lengths;
    da.col(j) = solved[static_cast<std::size_t>(j)].areas.array().log().matrix() - log_areas;
  }
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(du);
  cod.setThreshold(1e-8);
  const Eigen::MatrixXd pinv = cod.pseudoInverse();  // k × n
  d_lengths += (dl - d_lengths * du) * pinv;
  d_log_areas += (da - d_log_areas * du) * pinv;
}

// ---- parameters --------------------------------------------------------------------------------------

Posture PostureFitter::posture(const Eigen::VectorXd& u) const {
  if (u.size() != kFitParameterCount)
    throw std::invalid_argument("PostureFitter::posture: wrong parameter count");
  Posture p;
  p.activations = options_.max_activation * u.head(kActivations).cwiseMax(0.0).cwiseMin(1.0);
  p.jaw_angle = options_.max_jaw_angle * std::clamp(u[kJaw], 0.0, 1.0);
  const double area = area_min_ * std::pow(area_max_ / area_min_, std::clamp(u[kAperture], 0.0, 1.0));
  p.lip_aperture =
      std::clamp((area - area_offset_) / area_slope_, options_.min_lip_aperture, options_.max_lip_aperture);
  p.lip_protrusion = options_.max_lip_protrusion * std::clamp(u[kProtrusion], 0.0, 1.0);
  p.larynx_lowering = options_.max_larynx_lowering * std::clamp(u[kLarynx], 0.0, 1.0);
  return p;
}

Eigen::VectorXd PostureFitter::parameters(const Posture& p) const {
  Eigen::VectorXd u(kFitParameterCount);
  u.head(kActivations) = (p.activations / options_.max_activation).cwiseMax(0.0).cwiseMin(1.0);
  u[kJaw] = std::clamp(p.jaw_angle / options_.max_jaw_angle, 0.0, 1.0);
  const double area = std::max(area_offset_ + area_slope_ * p.lip_aperture, area_min_);
  u[kAperture] = std::clamp(std::log(area / area_min_) / std::log(area_max_ / area_min_), 0.0, 1.0);
  u[kProtrusion] = std::clamp(p.lip_protrusion / options_.max_lip_protrusion, 0.0, 1.0);
  u[kLarynx] = std::clamp(p.larynx_lowering / options_.max_larynx_lowering, 0.0, 1.0);
  return u;
}

Eigen::VectorXd PostureFitter::rest() const { return parameters(Posture{}); }

// ---- construction: the surrogate ---------------------------------------------------------------------

PostureFitter::PostureFitter(ForwardModel& model, const PostureFitOptions& options)
    : model_(model), options_(options) {
  std::string why;
  if (!options_.is_valid(&why)) throw std::invalid_argument(why);
  search_ = model.formant_search();
  // Only F1 and F2 are fitted: a shorter scan, and a tight peak tolerance so that forward differences
  // of the formants are not dominated by the search's own error.
  search_.max_frequency = 3200.0;
  search_.max_formants = 2;
  search_.grid_step = 40.0;  // F1 and F2 of a tract are never closer than ~200 Hz
  search_.tolerance = 1e-3;  // 0.3 % of a forward difference (step 1e-3 in u moves a formant ≈ 0.3 Hz)

  // The lip opening area is affine in the aperture (LipParameters::opening_area).
  vocal_tract::LipParameters lips = model.lip_parameters();
  lips.aperture = 0.0;
  area_offset_ = lips.opening_area();
  lips.aperture = 0.01;
  area_slope_ = (lips.opening_area() - area_offset_) / 0.01;
  area_min_ = area_offset_ + area_slope_ * options_.min_lip_aperture;
  area_max_ = area_offset_ + area_slope_ * options_.max_lip_aperture;

  const auto start = std::chrono::steady_clock::now();
  if (options_.threads == 2) helper_ = model.make_twin();
  const Eigen::VectorXd u0 = rest();
  // Rest and the secant postures of the 14 parameters that move the tongue, jaw or lips, solved in two
  // interleaved halves on the two models. The larynx only stretches the arc lengths of the rest solve's
  // rings (lower_larynx), so its column is exact without a solve.
  constexpr int kSolved = kLarynx;
  std::vector<Eigen::VectorXd> us(1 + kSolved, u0);
  std::vector<double> steps(kFitParameterCount, 0.0);
  for (int k = 0; k < kFitParameterCount; ++k) {
    // The rest aperture sits high in its (logarithmic) range: its secant goes towards rounding.
    steps[static_cast<std::size_t>(k)] =
        u0[k] + options_.secant_step <= 1.0 ? options_.secant_step : -std::min(options_.secant_step, u0[k]);
    if (k < kSolved) us[static_cast<std::size_t>(k + 1)][k] += steps[static_cast<std::size_t>(k)];
  }
  std::vector<Posture> postures;
  for (const Eigen::VectorXd& u : us) postures.push_back(posture(u));
  std::vector<ForwardResult> results;
  std::vector<bool> ok;
  std::vector<std::string> errors;
  solve_all(postures, results, ok, errors);
  surrogate_evaluations_ = static_cast<int>(postures.size());
  for (std::size_t k = 0; k < postures.size(); ++k) {
    if (!ok[k]) throw std::runtime_error("surrogate solve " + std::to_string(k) + " failed: " + errors[k]);
  }
  rest_result_ = results[0];
  base_.recentre(u0, rest_result_.tract);
  const Eigen::Index sections = base_.lengths.size();
  base_.d_lengths.resize(sections, kFitParameterCount);
  base_.d_log_areas.resize(sections, kFitParameterCount);
  for (int k = 0; k < kFitParameterCount; ++k) {
    acoustics::AreaFunction tract;
    if (k < kSolved) {
      tract = results[static_cast<std::size_t>(k + 1)].tract;
    } else {
      vocal_tract::AirwayRings lowered = rest_result_.airway;
      lower_larynx(lowered, posture(us[0] + steps[static_cast<std::size_t>(k)] *
                                                Eigen::VectorXd::Unit(kFitParameterCount, k))
                                .larynx_lowering);
      tract = area_function_from_rings(lowered);
    }
    if (tract.lengths.size() != sections)
      throw std::runtime_error("airway ring count changed with the posture");
    const double step = steps[static_cast<std::size_t>(k)];
    base_.d_lengths.col(k) = (tract.lengths - base_.lengths) / step;
    base_.d_log_areas.col(k) = (tract.areas.array().log().matrix() - base_.log_areas) / step;
  }
  surrogate_seconds_ = seconds_since(start);
}

PostureFitter::~PostureFitter() = default;

void PostureFitter::solve_all(const std::vector<Posture>& postures, std::vector<ForwardResult>& results,
                              std::vector<bool>& ok, std::vector<std::string>& errors, const Posture* start,
                              const ForwardResult* start_result) {
  const std::size_t n = postures.size();
  results.assign(n, ForwardResult{});
  ok.assign(n, false);
  errors.assign(n, std::string());
  // Every solve starts from rest or from the given equilibrium on whichever model runs it, so its result
  // does not depend on which thread took it or in which order: posture k goes to model k mod 2. (Flags in
  // chars: std::vector<bool> packs bits, which two threads must not write at once.)
  std::vector<char> flags(n, 0);
  auto run = [&](ForwardModel& m, std::size_t first, std::size_t stride) {
    for (std::size_t k = first; k < n; k += stride) {
      try {
        results[k] = start != nullptr ? m.evaluate_from(postures[k], *start, *start_result)
                                      : m.evaluate(postures[k], false);
        flags[k] = 1;
      } catch (const std::exception& e) {
        errors[k] = e.what();
      }
    }
  };
  if (helper_ && n > 1) {
    std::thread second([&] { run(*helper_, 1, 2); });
    run(model_, 0, 2);
    second.join();
  } else {
    run(model_, 0, 1);
  }
  for (std::size_t k = 0; k < n; ++k) ok[k] = flags[k] != 0;
}

acoustics::AreaFunction PostureFitter::surrogate(const Eigen::VectorXd& u) const { return base_.at(u); }

Eigen::Vector2d PostureFitter::formants(const acoustics::AreaFunction& tract) const {
  const acoustics::FormantResult f = acoustics::formants_from_transfer_function(tract, search_);
  if (f.frequencies.size() < 2)
    throw std::runtime_error("surrogate tract has fewer than 2 formants below 3.2 kHz");
  return {f.frequencies[0], f.frequencies[1]};
}

// ---- the fit -----------------------------------------------------------------------------------------

FittedVowel PostureFitter::fit(const VowelInfo& info) {
  const auto start = std::chrono::steady_clock::now();
  FittedVowel best;
  best.vowel = info.name;
  const Eigen::Vector2d target(info.target_f1, info.target_f2);

  // The surrogate of this vowel: starts as the rest-centred one and is re-linearised at every
  // verified posture; the centre is the best verified posture so far.
  Linearisation lin = base_;
  Eigen::Vector2d centre_f(rest_result_.formants.frequencies[0], rest_result_.formants.frequencies[1]);
  double best_error = max_relative_error(centre_f, info);
  best.posture = posture(lin.u);
  best.verified_f1 = centre_f[0];
  best.verified_f2 = centre_f[1];
  model_.remember(best.posture, rest_result_);
  ForwardResult centre_result = rest_result_;  // equilibrium of best.posture, where verifications start

  // Residuals: the two weighted formant errors, then √ρ (u − u_centre) for the trust region (the
  // Tikhonov term toward rest is BoundedFit's own regulariser).
  double rho = options_.trust_weight;
  Eigen::VectorXd full_target = Eigen::VectorXd::Zero(2 + kFitParameterCount);
  full_target[0] = target[0];
  full_target[1] = target[1];
  inverse::BoundedFitOptions o;
  o.max_iterations = options_.max_iterations;
  o.regularization = options_.regularization;
  o.difference_step = 1e-3;
  o.function_tolerance = 1e-10;
  o.parameter_tolerance = 1e-8;
  Eigen::VectorXd weights = Eigen::VectorXd::Ones(2 + kFitParameterCount);
  weights[0] = 1.0 / target[0];  // relative errors (inverse::relative_weights)
  weights[1] = 1.0 / target[1];
  const Eigen::VectorXd reference = rest();
  // One surrogate fit with trust weight `weight` around lin's centre (const: two may run at once).
  auto surrogate_fit = [&](double weight, Eigen::VectorXd& u) {
    inverse::BoundedFit fitter(
        [this, &lin, weight](const Eigen::VectorXd& v, Eigen::VectorXd& y) {
          y.resize(2 + kFitParameterCount);
          const Eigen::Vector2d f = formants(lin.at(v));
          y[0] = f[0];
          y[1] = f[1];
          y.tail(kFitParameterCount) = std::sqrt(weight) * (v - lin.u);
        },
        kFitParameterCount, o);
    fitter.set_weights(weights);
    fitter.set_reference(reference);
    u = lin.u;
    return fitter.solve(full_target, u);
  };

  int solves = 0;
  for (int round = 0; round < options_.max_rounds && best_error >= options_.accept_error; ++round) {
    best.rounds = round + 1;
    // Step 1: the trust-region step on the current surrogate; with two threads also half of it (a
    // line-search point that costs no second fit and is solved at the same time).
    std::vector<Eigen::VectorXd> candidates(1);
    const inverse::BoundedFitSummary fitted = surrogate_fit(rho, candidates[0]);
    if (!fitted.is_usable())
      throw std::runtime_error(info.name + ": surrogate fit failed: " + fitted.message);
    if (helper_) candidates.push_back(lin.u + 0.5 * (candidates[0] - lin.u));
    std::vector<Eigen::Vector2d> predictions;
    for (const Eigen::VectorXd& u : candidates) predictions.push_back(formants(lin.at(u)));
    // Step 2: full forward solves of the candidates.
    std::vector<Posture> postures;
    for (const Eigen::VectorXd& u : candidates) postures.push_back(posture(u));
    std::vector<ForwardResult> results;
    std::vector<bool> ok;
    std::vector<std::string> errors;
    // From rest while the centre is rest (a solve from rest ramps the activations in fractions), then
    // continued from the centre's equilibrium.
    const Posture centre_posture = best.posture;
    const bool at_rest = (lin.u - reference).cwiseAbs().maxCoeff() == 0.0;
    solve_all(postures, results, ok, errors, at_rest ? nullptr : &centre_posture,
              at_rest ? nullptr : &centre_result);
    solves += static_cast<int>(postures.size());
    // Step 3: secant update with every solved candidate; recentre at the best verified posture.
    std::vector<Eigen::VectorXd> solved_u;
    std::vector<acoustics::AreaFunction> solved;
    int round_best = -1;
    double round_error = std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      if (!ok[c]) {
        std::printf("      %s: verification solve failed (%s)\n", info.name.c_str(), errors[c].c_str());
        continue;
      }
      if (results[c].formants.frequencies.size() < 2 || results[c].tract.lengths.size() != lin.lengths.size())
        continue;
      solved_u.push_back(candidates[c]);
      solved.push_back(results[c].tract);
      const Eigen::Vector2d f(results[c].formants.frequencies[0], results[c].formants.frequencies[1]);
      const double error = max_relative_error(f, info);
      std::printf(
          "      %-6s round %d step %zu: surrogate %.0f/%.0f Hz, verified %.0f/%.0f Hz (%d Newton "
          "iterations)\n",
          info.name.c_str(), round + 1, c + 1, predictions[c][0], predictions[c][1], f[0], f[1],
          results[c].fem.iterations);
      if (error < round_error) {
        round_error = error;
        round_best = static_cast<int>(c);
      }
    }
    lin.update(solved_u, solved);
    if (round_best >= 0 && round_error < best_error) {
      const auto b = static_cast<std::size_t>(round_best);
      best_error = round_error;
      best.posture = postures[b];
      best.summary = fitted;
      best.surrogate_f1 = predictions[b][0];
      best.surrogate_f2 = predictions[b][1];
      best.verified_f1 = results[b].formants.frequencies[0];
      best.verified_f2 = results[b].formants.frequencies[1];
      model_.remember(postures[b], results[b]);
      centre_result = results[b];
      lin.recentre(candidates[b], results[b].tract);
      rho *= 0.5;
    } else {
      // The surrogate misled: a smaller step around the same centre, on the updated Jacobian.
      rho = 4.0 * rho + 1e-3;
    }
  }
  best.full_solves = solves;
  best.seconds = seconds_since(start);
  return best;
}

}  // namespace glossa::vowel_synth

// glossa-vowel-synth --sequence, accuracy of the dynamic tongue: factor reuse and the linearised step
// against refactoring full Newton, time-step refinement, and convergence of a long hold to the static
// equilibrium of the same posture (the dynamic model is the static one plus mass, damping and time).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "sequence.hpp"

namespace {

using namespace glossa::vowel_synth;
namespace fem = glossa::fem;

Posture table1(const std::string& name) {
  Posture p;
  p.activations = table1_activations(name);
  return p;
}

// Largest and RMS relative difference of F1–F3 between two tracks at the times of `coarse` (each of its
// times is also a time of `fine`, which may have a smaller step).
Eigen::Vector2d relative_difference(const SequenceResult& coarse, const SequenceResult& fine) {
  double worst = 0.0, sum = 0.0;
  int count = 0;
  for (Eigen::Index i = 0; i < coarse.times.size(); ++i) {
    Eigen::Index j = 0;
    (fine.times.array() - coarse.times[i]).abs().minCoeff(&j);
    EXPECT_NEAR(fine.times[j], coarse.times[i], 1e-9);
    for (int k = 0; k < 3; ++k) {
      const double d = std::abs(coarse.formants(i, k) - fine.formants(j, k)) / fine.formants(j, k);
      worst = std::max(worst, d);
      sum += d * d;
      ++count;
    }
  }
  return {worst, std::sqrt(sum / count)};
}

TEST(VowelSequenceSlow, FactorReuseLinearisedStepAndTimeStepAgree) {
  VowelModel model;
  const Posture a = table1("a"), i = table1("I");
  const ForwardResult start = model.evaluate(a, false);
  const PostureSchedule schedule(parse_sequence("a:0.12,I:0.16"), {a, i}, 0.08);

  SequenceOptions reference;  // full Newton, a fresh factor every iteration
  reference.integrator.max_factor_age = 0;
  const SequenceResult ref = run_sequence(model, schedule, start, reference);
  ASSERT_TRUE(ref.summary.success()) << ref.summary.brief_report();

  const SequenceOptions defaults;  // full Newton with factor reuse (max_factor_age 4)
  const SequenceResult reuse = run_sequence(model, schedule, start, defaults);
  ASSERT_TRUE(reuse.summary.success()) << reuse.summary.brief_report();

  SequenceOptions linear = defaults;
  linear.integrator.newton = fem::NewtonMode::kLinearized;
  const SequenceResult lin = run_sequence(model, schedule, start, linear);
  ASSERT_TRUE(lin.summary.success()) << lin.summary.brief_report();

  SequenceOptions half = defaults;
  half.fem_step = 0.0025;
  const SequenceResult fine = run_sequence(model, schedule, start, half);
  ASSERT_TRUE(fine.summary.success()) << fine.summary.brief_report();

  const Eigen::Vector2d d_reuse = relative_difference(reuse, ref);
  const Eigen::Vector2d d_lin = relative_difference(lin, ref);
  const Eigen::Vector2d d_step = relative_difference(ref, fine);
  std::printf("reference  %s\nreuse      %s\nlinearised %s\nh/2        %s\n",
              ref.summary.brief_report().c_str(), reuse.summary.brief_report().c_str(),
              lin.summary.brief_report().c_str(), fine.summary.brief_report().c_str());
  std::printf(
      "|dF|/F max (RMS) over the tracks: factor reuse vs reference %.2e (%.2e), linearised vs reference "
      "%.2e (%.2e), h = 5 ms vs 2.5 ms %.2e (%.2e)\n",
      d_reuse[0], d_reuse[1], d_lin[0], d_lin[1], d_step[0], d_step[1]);
  const Eigen::Index last = ref.times.size() - 1;
  std::printf(
      "end F1/F2/F3: reference %.1f/%.1f/%.1f, reuse %.1f/%.1f/%.1f, linearised %.1f/%.1f/%.1f, "
      "h/2 %.1f/%.1f/%.1f Hz\n",
      ref.formants(last, 0), ref.formants(last, 1), ref.formants(last, 2), reuse.formants(last, 0),
      reuse.formants(last, 1), reuse.formants(last, 2), lin.formants(last, 0), lin.formants(last, 1),
      lin.formants(last, 2), fine.formants(fine.times.size() - 1, 0), fine.formants(fine.times.size() - 1, 1),
      fine.formants(fine.times.size() - 1, 2));
  // Factor reuse only changes how each Newton system is solved (CG to 1e-10 on the old factor): the
  // converged steps agree to the Newton tolerance.
  EXPECT_LT(d_reuse[0], 1e-3);
  // One linearised solve per step, and backward Euler's first-order time error: the tracks differ most
  // where they move fastest (a small delay of the transition), by a few per cent at most.
  EXPECT_LT(d_lin[0], 0.05);
  EXPECT_LT(d_lin[1], 0.01);
  EXPECT_LT(d_step[0], 0.05);
  EXPECT_LT(d_step[1], 0.01);
  // Where the tongue has settled they agree closely.
  const Eigen::Index fine_last = fine.times.size() - 1;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(lin.formants(last, k), ref.formants(last, k), 0.005 * ref.formants(last, k)) << k;
    EXPECT_NEAR(fine.formants(fine_last, k), ref.formants(last, k), 0.005 * ref.formants(last, k)) << k;
  }
  // Factor reuse saves factorisations.
  EXPECT_LT(reuse.summary.factorizations, ref.summary.factorizations);
}

TEST(VowelSequenceSlow, LongHoldConvergesToTheStaticEquilibrium) {
  VowelModel model;
  const Posture a = table1("a"), i = table1("I");
  const ForwardResult static_i = model.evaluate(i, false);
  const ForwardResult start = model.evaluate(a, false);
  const PostureSchedule schedule(parse_sequence("a:0.05,I:0.45"), {a, i}, 0.08);
  const SequenceResult r = run_sequence(model, schedule, start);
  ASSERT_TRUE(r.summary.success()) << r.summary.brief_report();
  const Eigen::Index last = r.times.size() - 1;
  const double node_error =
      (model.simulation().fem().positions() - static_i.nodes).colwise().norm().maxCoeff();
  std::printf(
      "%s\nafter 0.45 s of /I/: F1/F2/F3 %.1f/%.1f/%.1f Hz, static %.1f/%.1f/%.1f Hz; largest node "
      "distance from the static equilibrium %.3f mm (motion %.2f mm)\n",
      r.summary.brief_report().c_str(), r.formants(last, 0), r.formants(last, 1), r.formants(last, 2),
      static_i.formants.frequencies[0], static_i.formants.frequencies[1], static_i.formants.frequencies[2],
      1e3 * node_error, 1e3 * r.max_displacement[last]);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(r.formants(last, k), static_i.formants.frequencies[k],
                0.02 * static_i.formants.frequencies[k])
        << k;
  }
  // The nodes settle onto the static equilibrium: within a tenth of the motion.
  EXPECT_LT(node_error, 0.1 * r.max_displacement[last]);
}

}  // namespace

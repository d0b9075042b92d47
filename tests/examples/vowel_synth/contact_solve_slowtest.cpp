// Static solves of the embedded tract against the palate and the pharyngeal wall converge to the
// static solver's own tolerance: the penalty contact force is continuous where a point's closest wall
// feature changes (vocal_tract::TongueContactField), so Newton does not stall there.
#include <gtest/gtest.h>

#include "vowel_model.hpp"

namespace {

using namespace glossa::vowel_synth;

TEST(ContactSolve, BackedPostureConvergesWithoutTheMillinewtonTolerance) {
  // The fitted /ɑ/ of the 14-parameter fit: hyoglossus, geniohyoid and verticalis with the jaw open,
  // the root pressed against the pharyngeal wall. With the contact force along the pseudo-normal, the
  // 2-fraction continuation stalled at |R| = 2.7e-4 N (line search failing, the same residuals on
  // every retry) at half the activation, whatever the number of fractions except 3.
  VowelModelOptions options;
  options.solver.absolute_tolerance = glossa::fem::StaticSolverOptions().absolute_tolerance;
  options.activation_continuation_steps = 2;
  VowelModel model(options);
  Posture p;
  p.activations.setZero();
  p.activations[static_cast<int>(glossa::vocal_tract::MuscleGroup::kHG)] = 0.5;
  p.activations[static_cast<int>(glossa::vocal_tract::MuscleGroup::kGH)] = 0.419;
  p.activations[static_cast<int>(glossa::vocal_tract::MuscleGroup::kVERT)] = 0.403;
  p.jaw_angle = 0.062;
  p.lip_aperture = 0.025;
  const ForwardResult r = model.evaluate(p);
  ASSERT_TRUE(r.fem.success()) << r.fem.brief_report();
  ASSERT_FALSE(r.fem.residual_norms.empty());
  EXPECT_LT(r.fem.residual_norms.back(), 1e-5) << r.fem.brief_report();
  // The root touches the wall: the posture exercises the contact.
  EXPECT_GT(r.contact.active_points, 0);
  std::printf("contact: %d points, deepest %.3f mm, %.3f N; %s\n", r.contact.active_points,
              1e3 * r.contact.max_penetration, r.contact.total_force, r.fem.brief_report().c_str());
}

}  // namespace

// The larynx-lowering parameter of the vowel synthesizer's postures (vowel_model.hpp: lower_larynx).

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "glossa/acoustics/transfer_function.hpp"
#include "vowel_model.hpp"

namespace glossa::vowel_synth {
namespace {

// Rings every 4 mm over 17.2 cm with areas that vary along the tract (only the arc lengths matter).
vocal_tract::AirwayRings test_rings(double area_scale = 1.0) {
  vocal_tract::AirwayRings rings;
  rings.ring_count = 44;
  rings.arc_length.resize(rings.ring_count);
  rings.areas.resize(rings.ring_count);
  for (int k = 0; k < rings.ring_count; ++k) {
    rings.arc_length[k] = 0.004 * k;
    rings.areas[k] = area_scale * (k < 5 ? 1.5e-4 : 3e-4 + 1e-5 * (k % 7));
  }
  return rings;
}

TEST(LarynxLowering, StretchesTheLowestTwoCentimetresAndShiftsTheRest) {
  const vocal_tract::AirwayRings rest = test_rings();
  vocal_tract::AirwayRings lowered = rest;
  const double lowering = 0.008;
  lower_larynx(lowered, lowering);
  EXPECT_NEAR(lowered.length(), rest.length() + lowering, 1e-15);
  const double stretch = 1.0 + lowering / kLarynxRegion;
  for (int k = 0; k < rest.ring_count; ++k) {
    const double s = rest.arc_length[k];
    const double expected = s < kLarynxRegion ? s * stretch : s + lowering;
    EXPECT_NEAR(lowered.arc_length[k], expected, 1e-15) << "ring " << k;
    EXPECT_EQ(lowered.areas[k], rest.areas[k]) << "ring " << k;
  }
  // The area function keeps its sections and areas; only the lowest sections grow, by `lowering` in all.
  const acoustics::AreaFunction a = area_function_from_rings(rest);
  const acoustics::AreaFunction b = area_function_from_rings(lowered);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_NEAR(b.lengths.sum() - a.lengths.sum(), lowering, 1e-15);
  EXPECT_EQ(b.areas, a.areas);
  for (Eigen::Index k = 0; k < a.size(); ++k) {
    if (rest.arc_length[k] > kLarynxRegion + 0.004) {
      EXPECT_NEAR(b.lengths[k], a.lengths[k], 1e-15) << k;
    }
  }
  // No lowering leaves the rings bit for bit.
  vocal_tract::AirwayRings same = rest;
  lower_larynx(same, 0.0);
  EXPECT_EQ(same.arc_length, rest.arc_length);
}

TEST(LarynxLowering, LowersTheFormantsOfAUniformTubeAsItsLength) {
  // A uniform tube stays uniform: its resonances (2n − 1) c / 4L scale with 1 / L (quarter-wave tube,
  // REFERENCES.md §6), up to the small length dependence of the losses and the radiation end.
  vocal_tract::AirwayRings tube = test_rings();
  tube.areas.setConstant(3e-4);
  vocal_tract::AirwayRings longer = tube;
  const double lowering = 0.01;
  lower_larynx(longer, lowering);
  acoustics::FormantSearchOptions search;
  const acoustics::FormantResult f0 =
      acoustics::formants_from_transfer_function(area_function_from_rings(tube), search);
  const acoustics::FormantResult f1 =
      acoustics::formants_from_transfer_function(area_function_from_rings(longer), search);
  ASSERT_GE(f0.frequencies.size(), 3u);
  ASSERT_GE(f1.frequencies.size(), 3u);
  const double ratio = tube.length() / longer.length();
  for (int n = 0; n < 3; ++n) {
    EXPECT_LT(f1.frequencies[n], f0.frequencies[n]) << "F" << n + 1;
    EXPECT_NEAR(f1.frequencies[n] / f0.frequencies[n], ratio, 0.01) << "F" << n + 1;
  }
}

TEST(LarynxLowering, OutOfRangeLoweringsAreRejectedByName) {
  vocal_tract::AirwayRings rings = test_rings();
  EXPECT_THROW(lower_larynx(rings, -1e-3), std::invalid_argument);
  EXPECT_THROW(lower_larynx(rings, kMaxLarynxLowering + 1e-3), std::invalid_argument);
  Posture p;
  p.larynx_lowering = 0.02;
  try {
    check_posture(p);
    FAIL() << "a 2 cm lowering was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("larynx lowering"), std::string::npos) << e.what();
  }
  p.larynx_lowering = 0.005;
  EXPECT_NO_THROW(check_posture(p));
}

}  // namespace
}  // namespace glossa::vowel_synth

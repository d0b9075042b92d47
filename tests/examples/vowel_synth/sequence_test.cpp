// glossa-vowel-synth --sequence: parsing, the posture schedule, the spectrogram and PNG encoders, and a
// short dynamic utterance (FEM + airway + synthesis) run twice for determinism.
#include "sequence.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "spectrogram.hpp"

namespace {

using namespace glossa::vowel_synth;
namespace vt = glossa::vocal_tract;

// The message of the std::invalid_argument that parse_sequence throws for `text` ("" if none).
std::string parse_error(const std::string& text) {
  try {
    parse_sequence(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(VowelSequenceParse, ReadsItemsWithBlanks) {
  const auto items = parse_sequence(" a : 0.3 , I:0.25,schwa:0.1,U:2");
  ASSERT_EQ(items.size(), 4u);
  EXPECT_EQ(items[0].vowel, "a");
  EXPECT_DOUBLE_EQ(items[0].duration, 0.3);
  EXPECT_EQ(items[1].vowel, "I");
  EXPECT_DOUBLE_EQ(items[1].duration, 0.25);
  EXPECT_EQ(items[2].vowel, "schwa");
  EXPECT_EQ(items[3].vowel, "U");
  EXPECT_DOUBLE_EQ(sequence_duration(items), 2.65);
}

TEST(VowelSequenceParse, ErrorsNameTheItem) {
  std::string e = parse_error("a:0.3,,I:0.3");
  EXPECT_NE(e.find("item 2"), std::string::npos) << e;
  EXPECT_NE(e.find("empty"), std::string::npos) << e;
  e = parse_error("a:0.3,o:0.2");
  EXPECT_NE(e.find("item 2 ('o:0.2')"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown vowel 'o'"), std::string::npos) << e;
  e = parse_error("a:0.3,I:fast");
  EXPECT_NE(e.find("item 2"), std::string::npos) << e;
  EXPECT_NE(e.find("'fast' is not a number"), std::string::npos) << e;
  e = parse_error("a:0.3s");
  EXPECT_NE(e.find("item 1"), std::string::npos) << e;
  e = parse_error("I:-0.1");
  EXPECT_NE(e.find("outside"), std::string::npos) << e;
  e = parse_error("I:0");
  EXPECT_NE(e.find("outside"), std::string::npos) << e;
  e = parse_error("I:11");
  EXPECT_NE(e.find("outside"), std::string::npos) << e;
  e = parse_error("a");
  EXPECT_NE(e.find("expected vowel:seconds"), std::string::npos) << e;
  e = parse_error("a:");
  EXPECT_NE(e.find("missing duration"), std::string::npos) << e;
  e = parse_error("a:0.3,");
  EXPECT_NE(e.find("item 2 is empty"), std::string::npos) << e;
  e = parse_error("  ");
  EXPECT_NE(e.find("empty list"), std::string::npos) << e;
  e = parse_error("a:nan");
  EXPECT_NE(e.find("not a number"), std::string::npos) << e;
}

Posture posture(double activation, double jaw, double aperture, double protrusion) {
  Posture p;
  p.activations = Eigen::VectorXd::Constant(vt::kMuscleGroupCount, activation);
  p.activations[0] = 0.5 * activation;  // not all equal, so a mix-up of entries would show
  p.jaw_angle = jaw;
  p.lip_aperture = aperture;
  p.lip_protrusion = protrusion;
  return p;
}

TEST(VowelSequenceSchedule, HoldsRampsAndEndsAtThePostures) {
  const std::vector<SequenceItem> items{{"a", 0.3}, {"I", 0.2}, {"U", 0.05}};
  const std::vector<Posture> p{posture(0.1, 0.05, 0.012, 0.0), posture(0.3, 0.0, 0.008, 0.002),
                               posture(0.0, 0.02, 0.004, 0.01)};
  const PostureSchedule s(items, p, 0.08);
  EXPECT_DOUBLE_EQ(s.duration(), 0.55);
  EXPECT_DOUBLE_EQ(s.ramp_width(0), 0.08);
  EXPECT_DOUBLE_EQ(s.ramp_width(1), 0.05);  // limited by the 50 ms item
  // Held postures away from the ramps; the ends are the first and last postures exactly.
  for (double t : {0.0, 0.1, 0.259}) EXPECT_TRUE(s.posture_at(t).activations.isApprox(p[0].activations)) << t;
  EXPECT_DOUBLE_EQ(s.posture_at(0.4).jaw_angle, p[1].jaw_angle);
  EXPECT_DOUBLE_EQ(s.posture_at(0.55).lip_protrusion, p[2].lip_protrusion);
  EXPECT_DOUBLE_EQ(s.posture_at(0.55).lip_aperture, p[2].lip_aperture);
  // Raised cosine: the midpoint at the boundary, symmetric about it, monotone within the ramp.
  const Posture mid = s.posture_at(0.3);
  EXPECT_NEAR(mid.jaw_angle, 0.5 * (p[0].jaw_angle + p[1].jaw_angle), 1e-15);
  EXPECT_TRUE(mid.activations.isApprox(0.5 * (p[0].activations + p[1].activations), 1e-14));
  EXPECT_NEAR(s.boundary_weight(0, 0.3 - 0.01) + s.boundary_weight(0, 0.3 + 0.01), 1.0, 1e-14);
  double previous = -1.0;
  for (double t = 0.25; t <= 0.35; t += 0.001) {
    const double w = s.boundary_weight(0, t);
    EXPECT_GE(w, previous);
    previous = w;
  }
  // w(s) = (1 − cos πs)/2 at s = 1/4, and C¹: zero slope at both ends of the ramp (central differences).
  EXPECT_NEAR(s.boundary_weight(0, 0.26 + 0.02), 0.5 - 0.5 * std::cos(M_PI / 4.0), 1e-12);
  const double d = 1e-6;
  for (double t : {0.26, 0.34}) {
    const double slope = (s.boundary_weight(0, t + d) - s.boundary_weight(0, t - d)) / (2 * d);
    EXPECT_NEAR(slope, 0.0, 1e-3) << t;  // O(d) one-sided second derivative
  }
  const double peak_slope = (s.boundary_weight(0, 0.3 + d) - s.boundary_weight(0, 0.3 - d)) / (2 * d);
  EXPECT_NEAR(peak_slope, M_PI / (2 * 0.08), 1e-5);
  // Item lookup.
  EXPECT_EQ(item_at(s, 0.0), 0);
  EXPECT_EQ(item_at(s, 0.31), 1);
  EXPECT_EQ(item_at(s, 0.55), 2);
}

TEST(VowelSequenceSchedule, StepsWithoutTransitionAndRejectsBadInput) {
  const std::vector<SequenceItem> items{{"a", 0.1}, {"I", 0.1}};
  const std::vector<Posture> p{posture(0.1, 0.0, 0.01, 0.0), posture(0.2, 0.0, 0.01, 0.0)};
  const PostureSchedule s(items, p, 0.0);
  EXPECT_TRUE(s.posture_at(0.0999).activations.isApprox(p[0].activations));
  EXPECT_TRUE(s.posture_at(0.1).activations.isApprox(p[1].activations));
  EXPECT_THROW(PostureSchedule(items, {p[0]}, 0.08), std::invalid_argument);
  EXPECT_THROW(PostureSchedule(items, p, -0.01), std::invalid_argument);
  EXPECT_THROW(PostureSchedule({}, {}, 0.08), std::invalid_argument);
}

TEST(VowelSequenceOptions, ValidatesFields) {
  SequenceOptions o;
  std::string why;
  EXPECT_TRUE(o.is_valid(&why)) << why;
  o.fem_step = 0.0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("fem_step"), std::string::npos);
  o = SequenceOptions{};
  o.length_updates_per_step = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("length_updates_per_step"), std::string::npos);
  o = SequenceOptions{};
  o.offset_time = -0.01;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("offset_time"), std::string::npos);
  o = SequenceOptions{};
  o.synthesis.area_interpolation = glossa::acoustics::AreaInterpolation::kPerBlock;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("area_interpolation"), std::string::npos);
  o = SequenceOptions{};
  o.integrator.max_iterations = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("integrator"), std::string::npos);
  EXPECT_EQ(to_string(SequenceTermination::kFemFailed), "FEM step failed");
}

TEST(VowelSynthSpectrogram, FftMatchesTheDirectDft) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (int n : {1, 2, 8, 64}) {
    std::vector<std::complex<double>> x(static_cast<std::size_t>(n));
    for (auto& v : x) v = {g(rng), g(rng)};
    std::vector<std::complex<double>> y = x;
    fft_radix2(y);
    for (int k = 0; k < n; ++k) {
      std::complex<double> sum = 0.0;
      for (int j = 0; j < n; ++j)
        sum += x[static_cast<std::size_t>(j)] * std::polar(1.0, -2.0 * M_PI * k * j / n);
      EXPECT_LT(std::abs(sum - y[static_cast<std::size_t>(k)]), 1e-12 * n) << n << " " << k;
    }
  }
  std::vector<std::complex<double>> bad(12);
  EXPECT_THROW(fft_radix2(bad), std::invalid_argument);
}

TEST(VowelSynthSpectrogram, SinusoidPeaksAtItsFrequency) {
  const double fs = 44100.0, f = 1234.0;
  Eigen::VectorXd x(4410);
  for (int i = 0; i < x.size(); ++i) x[i] = std::sin(2.0 * M_PI * f * i / fs);
  SpectrogramOptions o;
  const Spectrogram s = compute_spectrogram(x, fs, o);
  EXPECT_EQ(s.power_db.cols(), (4410 - o.window) / o.hop + 1);
  EXPECT_NEAR(s.frequencies[s.frequencies.size() - 1], 5000.0, fs / o.fft_size);
  EXPECT_NEAR(s.times[0], 0.5 * o.window / fs, 1e-15);
  EXPECT_NEAR(s.times[1] - s.times[0], o.hop / fs, 1e-15);
  EXPECT_DOUBLE_EQ(s.duration, 0.1);
  EXPECT_DOUBLE_EQ(s.window_seconds, o.window / fs);
  for (Eigen::Index j = 0; j < s.power_db.cols(); j += 10) {
    Eigen::Index peak = 0;
    s.power_db.col(j).maxCoeff(&peak);
    EXPECT_NEAR(s.frequencies[peak], f, fs / o.fft_size) << j;
  }
  o.fft_size = 100;
  EXPECT_THROW(compute_spectrogram(x, fs, o), std::invalid_argument);
  EXPECT_THROW(compute_spectrogram(x.head(10), fs), std::invalid_argument);
}

std::uint32_t be32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return (std::uint32_t{b[at]} << 24) | (std::uint32_t{b[at + 1]} << 16) | (std::uint32_t{b[at + 2]} << 8) |
         std::uint32_t{b[at + 3]};
}

TEST(VowelSynthSpectrogram, ChecksumsAndBase64MatchTheirStandards) {
  const std::string check = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(check.data()), check.size()),
            0xCBF43926U);  // ISO 3309
  auto b64 = [](const std::string& s) { return base64(std::vector<std::uint8_t>(s.begin(), s.end())); };
  // RFC 4648 §10 test vectors.
  EXPECT_EQ(b64(""), "");
  EXPECT_EQ(b64("f"), "Zg==");
  EXPECT_EQ(b64("fo"), "Zm8=");
  EXPECT_EQ(b64("foo"), "Zm9v");
  EXPECT_EQ(b64("foob"), "Zm9vYg==");
  EXPECT_EQ(b64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(b64("foobar"), "Zm9vYmFy");
}

TEST(VowelSynthSpectrogram, PngDecodesToThePixels) {
  // 300 × 250 grey pixels: the raw scanlines (75,250 bytes) need two stored deflate blocks.
  const int w = 300, h = 250;
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(w * h));
  for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<std::uint8_t>((i * 37) % 251);
  const std::vector<std::uint8_t> png = encode_png_gray(w, h, pixels);
  const std::vector<std::uint8_t> signature{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  ASSERT_TRUE(std::equal(signature.begin(), signature.end(), png.begin()));
  // Walk the chunks: every CRC must match; collect IHDR and IDAT.
  std::size_t at = 8;
  std::vector<std::uint8_t> idat;
  std::vector<std::string> types;
  while (at < png.size()) {
    const std::uint32_t len = be32(png, at);
    const std::string type(png.begin() + static_cast<std::ptrdiff_t>(at + 4),
                           png.begin() + static_cast<std::ptrdiff_t>(at + 8));
    types.push_back(type);
    EXPECT_EQ(crc32(png.data() + at + 4, 4 + len), be32(png, at + 8 + len)) << type;
    if (type == "IHDR") {
      EXPECT_EQ(be32(png, at + 8), static_cast<std::uint32_t>(w));
      EXPECT_EQ(be32(png, at + 12), static_cast<std::uint32_t>(h));
      EXPECT_EQ(png[at + 16], 8);  // bit depth
      EXPECT_EQ(png[at + 17], 0);  // grey scale
    }
    if (type == "IDAT")
      idat.insert(idat.end(), png.begin() + static_cast<std::ptrdiff_t>(at + 8),
                  png.begin() + static_cast<std::ptrdiff_t>(at + 8 + len));
    at += 12 + len;
  }
  EXPECT_EQ(types, (std::vector<std::string>{"IHDR", "IDAT", "IEND"}));
  // Inflate the stored blocks by hand and compare with the scanlines.
  ASSERT_GE(idat.size(), 6u);
  EXPECT_EQ((idat[0] * 256 + idat[1]) % 31, 0);  // zlib header check bits
  std::size_t p = 2;
  std::vector<std::uint8_t> raw;
  int blocks = 0;
  for (bool last = false; !last;) {
    last = idat[p] & 1;
    EXPECT_EQ(idat[p] >> 1, 0);  // BTYPE 00: stored
    const unsigned len = idat[p + 1] | (idat[p + 2] << 8), nlen = idat[p + 3] | (idat[p + 4] << 8);
    EXPECT_EQ(len ^ 0xFFFFu, nlen);
    raw.insert(raw.end(), idat.begin() + static_cast<std::ptrdiff_t>(p + 5),
               idat.begin() + static_cast<std::ptrdiff_t>(p + 5 + len));
    p += 5 + len;
    ++blocks;
  }
  EXPECT_EQ(blocks, 2);
  std::uint32_t a = 1, b = 0;
  for (std::uint8_t byte : raw) {
    a = (a + byte) % 65521U;
    b = (b + a) % 65521U;
  }
  EXPECT_EQ(be32(idat, p), (b << 16) | a);
  ASSERT_EQ(raw.size(), static_cast<std::size_t>(h * (w + 1)));
  for (int y = 0; y < h; ++y) {
    EXPECT_EQ(raw[static_cast<std::size_t>(y * (w + 1))], 0);  // filter type none
    for (int x = 0; x < w; ++x)
      ASSERT_EQ(raw[static_cast<std::size_t>(y * (w + 1) + 1 + x)],
                pixels[static_cast<std::size_t>(y * w + x)]);
  }
  EXPECT_THROW(encode_png_gray(3, 3, pixels), std::invalid_argument);
}

// A short /a/ → /ɪ/ utterance with Table 1 postures, run twice from the same static equilibrium.
TEST(VowelSequence, ShortUtteranceIsContinuousAndDeterministic) {
  VowelModel model;
  const std::vector<SequenceItem> items = parse_sequence("a:0.03,I:0.05");
  Posture a, i;
  a.activations = table1_activations("a");
  i.activations = table1_activations("I");
  const ForwardResult start = model.evaluate(a, false);
  const PostureSchedule schedule(items, {a, i}, 0.02);
  SequenceOptions options;
  int calls = 0;
  const SequenceResult r = run_sequence(model, schedule, start, options, [&](int done, int total, double t) {
    ++calls;
    EXPECT_EQ(total, 16);
    EXPECT_NEAR(t, 0.005 * done, 1e-12);
  });
  ASSERT_TRUE(r.summary.success()) << r.summary.brief_report();
  EXPECT_EQ(calls, 16);
  EXPECT_EQ(r.summary.fem_steps, 16);
  EXPECT_EQ(r.summary.unconverged_steps, 0);
  // Length: the sum of the durations at 44.1 kHz; finite; not silent after the onset.
  EXPECT_EQ(r.audio.size(), std::lround(0.08 * 44100.0));
  EXPECT_EQ(r.summary.samples, r.audio.size());
  EXPECT_TRUE(r.audio.allFinite());
  const double rms = std::sqrt(r.audio.tail(1764).squaredNorm() / 1764.0);
  EXPECT_GT(rms, 1e-3) << "Pa";
  // The lung pressure falls to 0 over the last 20 ms: the last 2 ms are far quieter than the 20 ms
  // before the fall.
  const double before = std::sqrt(r.audio.segment(r.audio.size() - 1764, 882).squaredNorm() / 882.0);
  const double end = std::sqrt(r.audio.tail(88).squaredNorm() / 88.0);
  std::printf("RMS before the offset %.4g Pa, over the last 2 ms %.4g Pa\n", before, end);
  EXPECT_LT(end, 0.3 * before);
  // Rows: t = 0 (the static equilibrium, its formants) and one per FEM step.
  ASSERT_EQ(r.times.size(), 17);
  EXPECT_DOUBLE_EQ(r.times[16], 0.08);
  for (int j = 0; j < 3; ++j) EXPECT_DOUBLE_EQ(r.formants(0, j), start.formants.frequencies[j]);
  EXPECT_TRUE(r.areas.row(0).transpose().isApprox(start.tract.areas));
  EXPECT_DOUBLE_EQ(r.max_displacement[0], 0.0);
  // Holding /a/ at its equilibrium the tongue stays (the first step sees only round-off of the statics).
  EXPECT_LT(r.max_displacement[1], 1e-4);
  // The tongue moves towards /ɪ/: F1 falls and F2 rises (the static /ɪ/ has F1 343, F2 1871 Hz vs /a/
  // 519, 1639 Hz), the activations rise towards /ɪ/'s.
  EXPECT_LT(r.formants(16, 0), r.formants(0, 0) - 20.0);
  EXPECT_GT(r.formants(16, 1), r.formants(0, 1) + 20.0);
  EXPECT_GT(r.max_displacement[16], 1e-3);
  const int ggp = static_cast<int>(vt::MuscleGroup::kGGP);
  EXPECT_GT(r.activations(16, ggp), 0.5 * i.activations[ggp]);
  // Deterministic: the same start and schedule give bit-identical audio and tracks.
  const SequenceResult again = run_sequence(model, schedule, start, options);
  ASSERT_TRUE(again.summary.success());
  EXPECT_EQ((again.audio - r.audio).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((again.formants - r.formants).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((again.areas - r.areas).cwiseAbs().maxCoeff(), 0.0);
}

TEST(VowelSequence, RejectsAStartOfAnotherModel) {
  VowelModel model;
  Posture a;
  a.activations = table1_activations("a");
  const PostureSchedule schedule({{"a", 0.02}}, {a}, 0.0);
  ForwardResult bogus;
  EXPECT_THROW(run_sequence(model, schedule, bogus), std::invalid_argument);
  SequenceOptions bad;
  bad.fem_step = -1.0;
  EXPECT_THROW(run_sequence(model, schedule, bogus, bad), std::invalid_argument);
}

}  // namespace

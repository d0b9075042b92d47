#include "sequence_outputs.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "glossa/acoustics/wav.hpp"
#include "spectrogram.hpp"

namespace glossa::vowel_synth {

namespace {

std::string format(const char* f, double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, f, v);
  return buffer;
}

// Rows of a CSV file after its header, split at commas.
std::vector<std::vector<std::string>> read_csv_rows(const std::string& path, std::string* header) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  if (!std::getline(in, line)) return rows;
  if (header != nullptr) *header = line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream s(line);
    std::string field;
    while (std::getline(s, field, ',')) fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

}  // namespace

Eigen::Vector3d track_formants_at(const SequenceResult& result, double t) {
  Eigen::Index best = 0;
  (result.times.array() - t).abs().minCoeff(&best);
  return result.formants.row(best).transpose();
}

double item_hold_end(const PostureSchedule& schedule, int k) {
  const int n = static_cast<int>(schedule.items().size());
  if (k == n - 1) return schedule.duration();
  return schedule.item_start(k + 1) - 0.5 * schedule.ramp_width(k);
}

double formant_distance(const Eigen::Vector3d& f, const Eigen::Vector3d& g) {
  return std::hypot((f[0] - g[0]) / g[0], (f[1] - g[1]) / g[1]);
}

double write_sequence_outputs(const std::string& dir, const PostureSchedule& schedule,
                              const SequenceResult& result, const std::vector<Eigen::Vector3d>& statics,
                              const std::string& source) {
  const auto start = std::chrono::steady_clock::now();
  const std::filesystem::path d(dir);
  const auto& items = schedule.items();
  if (statics.size() != items.size())
    throw std::invalid_argument("write_sequence_outputs: one static per item");
  const double fs = 44100.0;
  acoustics::write_wav((d / "sequence.wav").string(), result.audio, fs);
  write_sequence_areas_csv((d / "sequence_areas.csv").string(), result);
  write_sequence_formants_csv((d / "sequence_formants.csv").string(), result, schedule);

  std::vector<SpectrogramSegment> segments;
  std::string title = "glossa-vowel-synth --sequence \"";
  for (std::size_t k = 0; k < items.size(); ++k) {
    segments.push_back({schedule.item_start(static_cast<int>(k)),
                        schedule.item_start(static_cast<int>(k) + 1), "/" + vowel(items[k].vowel).ipa + "/"});
    title += (k > 0 ? "," : "") + items[k].vowel + ":" + format("%g", items[k].duration);
  }
  title += "\" (" + source + " postures)";
  const Spectrogram s = compute_spectrogram(result.audio, fs);
  write_spectrogram_svg((d / "sequence_spectrogram.svg").string(), s, result.times, result.formants, segments,
                        title);

  const std::string md_path = (d / "sequence.md").string();
  std::ofstream md(md_path);
  if (!md) throw std::runtime_error(md_path + ": cannot write");
  const SequenceSummary& sum = result.summary;
  md << "# Dynamic utterance (`--sequence`)\n\n"
     << title << ": " << format("%.3f", schedule.duration()) << " s, " << sum.fem_steps << " FEM steps of "
     << format("%.1f", 1e3 * (result.times.size() > 1 ? result.times[1] - result.times[0] : 0.0))
     << " ms (backward Euler from the static equilibrium of the first vowel; mass, Rayleigh damping, "
        "gravity), "
     << "raised-cosine posture ramps of " << format("%.0f", 1e3 * schedule.transition())
     << " ms, areas interpolated per sample at 44.1 kHz, two-mass glottis.\n\n"
     << "`" << sum.brief_report() << "`\n\n"
     << "## Formants [Hz]: static vowel vs the dynamic track\n\n"
     << "Track values are the transfer-function formants of the FEM step at the time given: where the item "
        "is "
        "held longest (its end, before the next ramp) — the tongue lags the posture by its damping and by "
        "the "
        "activation dynamics.\n\n"
     << "| item | vowel | t [s] | static F1 / F2 / F3 | track F1 / F2 / F3 | F1–F2 distance |\n"
     << "|---|---|---|---|---|---|\n";
  for (std::size_t k = 0; k < items.size(); ++k) {
    const double t = item_hold_end(schedule, static_cast<int>(k));
    const Eigen::Vector3d f = track_formants_at(result, t);
    const Eigen::Vector3d& g = statics[k];
    md << "| " << k + 1 << " | /" << vowel(items[k].vowel).ipa << "/ " << items[k].vowel << " | "
       << format("%.3f", t) << " | " << format("%.0f", g[0]) << " / " << format("%.0f", g[1]) << " / "
       << format("%.0f", g[2]) << " | " << format("%.0f", f[0]) << " / " << format("%.0f", f[1]) << " / "
       << format("%.0f", f[2]) << " | " << format("%.1f", 100.0 * formant_distance(f, g)) << " % |\n";
  }
  const Eigen::Vector3d first = result.formants.row(0).transpose();
  md << "\nStart of the track (t = 0): " << format("%.0f", first[0]) << " / " << format("%.0f", first[1])
     << " / " << format("%.0f", first[2]) << " Hz. Largest node displacement from the start equilibrium: "
     << format("%.2f", 1e3 * result.max_displacement.maxCoeff()) << " mm.\n\n"
     << "## Time per stage [s]\n\n"
     << "| FEM (integrator) | airway rebuild | formants | synthesis | total | audio / wall time |\n"
     << "|---|---|---|---|---|---|\n"
     << "| " << format("%.2f", sum.fem_seconds) << " | " << format("%.2f", sum.airway_seconds) << " | "
     << format("%.2f", sum.formant_seconds) << " | " << format("%.2f", sum.synthesis_seconds) << " | "
     << format("%.2f", sum.total_seconds) << " | " << format("%.3f", schedule.duration() / sum.total_seconds)
     << " |\n\n"
     << "## Files\n\n"
     << "- `sequence.wav` — 44.1 kHz, " << result.audio.size() << " samples (normalised to a peak of 0.9)\n"
     << "- `sequence_areas.csv` — `time_s,length_m,A0_m2,...` per FEM step (glottis → lips)\n"
     << "- `sequence_formants.csv` — `time_s,F1_hz,F2_hz,F3_hz,vowel` per FEM step\n"
     << "- `sequence_spectrogram.svg` — wide-band spectrogram with the F1–F3 tracks\n";
  if (!md) throw std::runtime_error(md_path + ": write failed");
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::vector<std::string> check_sequence(const std::string& dir, const PostureSchedule& schedule,
                                        const std::vector<Eigen::Vector3d>& statics) {
  std::vector<std::string> problems;
  const std::filesystem::path d(dir);
  for (const char* f : {"sequence.wav", "sequence_areas.csv", "sequence_formants.csv",
                        "sequence_spectrogram.svg", "sequence.md"}) {
    std::error_code ec;
    if (!std::filesystem::exists(d / f) || std::filesystem::file_size(d / f, ec) == 0)
      problems.push_back(std::string(f) + " missing or empty");
  }
  if (!problems.empty()) return problems;
  const auto& items = schedule.items();
  const double fs = 44100.0;

  const acoustics::WavData wav = acoustics::read_wav((d / "sequence.wav").string());
  const auto expected = static_cast<Eigen::Index>(std::lround(schedule.duration() * fs));
  if (wav.sample_rate != fs || wav.channels != 1) problems.push_back("sequence.wav is not mono 44.1 kHz");
  if (wav.samples.size() != expected) {
    problems.push_back("sequence.wav has " + std::to_string(wav.samples.size()) + " samples, expected " +
                       std::to_string(expected) + " (sum of durations at 44.1 kHz)");
  }
  if (!wav.samples.allFinite()) problems.push_back("sequence.wav has non-finite samples");
  for (std::size_t k = 0; k < items.size() && wav.samples.size() == expected; ++k) {
    const auto a = static_cast<Eigen::Index>(std::lround(
        0.5 * (schedule.item_start(static_cast<int>(k)) + schedule.item_start(static_cast<int>(k) + 1)) *
        fs));
    const auto b = static_cast<Eigen::Index>(std::lround(schedule.item_start(static_cast<int>(k) + 1) * fs));
    const double rms = std::sqrt(wav.samples.segment(a, b - a).squaredNorm() / static_cast<double>(b - a));
    if (!(rms > 0.01)) {
      problems.push_back("sequence.wav is silent in the second half of item " + std::to_string(k + 1) +
                         " (RMS " + format("%.3g", rms) + ")");
    }
  }

  std::string header;
  const auto area_rows = read_csv_rows((d / "sequence_areas.csv").string(), &header);
  const auto formant_rows = read_csv_rows((d / "sequence_formants.csv").string(), &header);
  if (header != "time_s,F1_hz,F2_hz,F3_hz,vowel")
    problems.push_back("sequence_formants.csv: header '" + header + "'");
  if (area_rows.size() != formant_rows.size() || formant_rows.size() < 2) {
    problems.push_back("sequence_areas.csv and sequence_formants.csv have " +
                       std::to_string(area_rows.size()) + " and " + std::to_string(formant_rows.size()) +
                       " rows");
    return problems;
  }
  auto row_formants = [&](const std::vector<std::string>& r) {
    Eigen::Vector3d f = Eigen::Vector3d::Constant(std::nan(""));
    for (int j = 0; j < 3 && j + 1 < static_cast<int>(r.size()); ++j)
      f[j] = std::atof(r[static_cast<std::size_t>(j) + 1].c_str());
    return f;
  };
  for (const auto& r : area_rows) {
    for (std::size_t j = 2; j < r.size(); ++j) {
      const double a = std::atof(r[j].c_str());
      if (!(a > 0.0 && std::isfinite(a))) {
        problems.push_back("sequence_areas.csv: area " + r[j] + " at t = " + r[0]);
        break;
      }
    }
  }
  const double t_last = std::atof(formant_rows.back()[0].c_str());
  if (std::abs(t_last - schedule.duration()) > 1e-6) {
    problems.push_back("sequence_formants.csv ends at t = " + formant_rows.back()[0] + " s, expected " +
                       format("%.6g", schedule.duration()));
  }
  const Eigen::Vector3d f_first = row_formants(formant_rows.front());
  const Eigen::Vector3d f_last = row_formants(formant_rows.back());
  if (!f_first.allFinite() || !f_last.allFinite()) {
    problems.push_back("formant track has missing formants at its start or end");
    return problems;
  }
  if (((f_first - statics.front()).array().abs() / statics.front().array()).maxCoeff() > 0.01) {
    problems.push_back("track starts at F1/F2/F3 " + format("%.0f", f_first[0]) + "/" +
                       format("%.0f", f_first[1]) + "/" + format("%.0f", f_first[2]) +
                       " Hz, not at the first vowel's static formants");
  }
  const Eigen::Vector3d& g = statics.back();
  if (std::abs(f_last[0] - g[0]) > 0.15 * g[0] || std::abs(f_last[1] - g[1]) > 0.15 * g[1]) {
    problems.push_back("track ends at F1/F2 " + format("%.0f", f_last[0]) + "/" + format("%.0f", f_last[1]) +
                       " Hz, not within 15 % of the last vowel's static " + format("%.0f", g[0]) + "/" +
                       format("%.0f", g[1]) + " Hz");
  }
  // The track has left the previous vowel for the last one (earlier vowels may lie anywhere: a short
  // item need not reach its own posture before the next ramp starts).
  if (items.size() >= 2 && items[items.size() - 2].vowel != items.back().vowel) {
    const Eigen::Vector3d& before = statics[items.size() - 2];
    if (formant_distance(f_last, before) <= formant_distance(f_last, g)) {
      problems.push_back("track ends closer to the previous vowel /" + items[items.size() - 2].vowel +
                         "/ than to the last vowel /" + items.back().vowel + "/");
    }
  }
  return problems;
}

}  // namespace glossa::vowel_synth

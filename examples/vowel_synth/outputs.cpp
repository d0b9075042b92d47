#include "outputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace glossa::vowel_synth {

namespace {

std::ofstream open_output(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  return out;
}

void close_output(std::ofstream& out, const std::string& path) {
  out.close();
  if (!out) throw std::runtime_error(path + ": write failed");
}

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string hz(double v) { return std::isfinite(v) ? fmt("%.1f", v) : std::string("nan"); }

const char* colour_of(const std::string& vowel) {
  if (vowel == "schwa") return "#555555";
  if (vowel == "U") return "#1f77b4";
  if (vowel == "a") return "#d62728";
  return "#2ca02c";
}

double f(const VowelOutcome& o, int k) { return o.forward.formants.frequencies[k]; }

}  // namespace

void write_formants_csv(const std::string& path, const std::vector<VowelOutcome>& outcomes) {
  std::ofstream out = open_output(path);
  out << kFormantsHeader << '\n';
  for (const VowelOutcome& o : outcomes) {
    out << o.vowel.name << ',' << hz(f(o, 0)) << ',' << hz(f(o, 1)) << ',' << hz(f(o, 2)) << ','
        << hz(o.lpc[0]) << ',' << hz(o.lpc[1]) << ',' << hz(o.lpc[2]) << ',' << hz(o.f0) << ',' << o.source
        << '\n';
  }
  close_output(out, path);
}

void write_vowel_chart_svg(const std::string& path, const std::vector<VowelOutcome>& outcomes) {
  const double w = 640, h = 520, left = 70, right = 170, top = 40, bottom = 60;
  const double f2_hi = 2600, f2_lo = 700, f1_lo = 200, f1_hi = 1000;
  auto px = [&](double f2) { return left + (f2_hi - f2) / (f2_hi - f2_lo) * (w - left - right); };
  auto py = [&](double f1) { return top + (f1 - f1_lo) / (f1_hi - f1_lo) * (h - top - bottom); };
  std::ofstream out = open_output(path);
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
         "fill=\"white\"/>\n"
      << "<text x=\"" << left
      << "\" y=\"22\" font-size=\"15\">F1-F2 vowel chart (glossa-vowel-synth)</text>\n";
  for (double g = 800; g <= 2600; g += 200) {
    out << "<line x1=\"" << px(g) << "\" y1=\"" << top << "\" x2=\"" << px(g) << "\" y2=\"" << h - bottom
        << "\" stroke=\"#e0e0e0\"/><text x=\"" << px(g) << "\" y=\"" << h - bottom + 16
        << "\" text-anchor=\"middle\">" << g << "</text>\n";
  }
  for (double g = 200; g <= 1000; g += 100) {
    out << "<line x1=\"" << left << "\" y1=\"" << py(g) << "\" x2=\"" << w - right << "\" y2=\"" << py(g)
        << "\" stroke=\"#e0e0e0\"/><text x=\"" << left - 6 << "\" y=\"" << py(g) + 4
        << "\" text-anchor=\"end\">" << g << "</text>\n";
  }
  out << "<text x=\"" << (left + w - right) / 2 << "\" y=\"" << h - 18
      << "\" text-anchor=\"middle\">F2 [Hz]</text>\n"
      << "<text x=\"18\" y=\"" << (top + h - bottom) / 2 << "\" transform=\"rotate(-90 18 "
      << (top + h - bottom) / 2 << ")\" text-anchor=\"middle\">F1 [Hz]</text>\n";
  auto clampx = [&](double f2) { return px(std::clamp(f2, f2_lo, f2_hi)); };
  auto clampy = [&](double f1) { return py(std::clamp(f1, f1_lo, f1_hi)); };
  std::vector<std::string> drawn;
  for (const VowelOutcome& o : outcomes) {
    const VowelInfo& v = o.vowel;
    const char* c = colour_of(v.name);
    if (std::find(drawn.begin(), drawn.end(), v.name) == drawn.end()) {
      drawn.push_back(v.name);
      // target: open circle with the 15 % box; seed 000 value: open square
      const double x0 = clampx(1.15 * v.target_f2), x1 = clampx(0.85 * v.target_f2);
      const double y0 = clampy(0.85 * v.target_f1), y1 = clampy(1.15 * v.target_f1);
      out << "<rect x=\"" << x0 << "\" y=\"" << y0 << "\" width=\"" << x1 - x0 << "\" height=\"" << y1 - y0
          << "\" fill=\"" << c << "\" fill-opacity=\"0.07\" stroke=\"" << c
          << "\" stroke-dasharray=\"3,3\"/>\n"
          << "<circle cx=\"" << clampx(v.target_f2) << "\" cy=\"" << clampy(v.target_f1)
          << "\" r=\"7\" fill=\"none\" stroke=\"" << c << "\" stroke-width=\"2\"/><text x=\""
          << clampx(v.target_f2) + 9 << "\" y=\"" << clampy(v.target_f1) - 8 << "\" fill=\"" << c << "\">"
          << v.ipa << "</text>\n"
          << "<rect x=\"" << clampx(v.seed_f2) - 5 << "\" y=\"" << clampy(v.seed_f1) - 5
          << "\" width=\"10\" height=\"10\" fill=\"none\" stroke=\"" << c << "\" stroke-width=\"1.5\"/>\n";
    }
    const double x = clampx(f(o, 1)), y = clampy(f(o, 0));
    if (o.source == "fitted") {
      out << "<circle cx=\"" << x << "\" cy=\"" << y << "\" r=\"5\" fill=\"" << c << "\"/>\n";
    } else {
      out << "<polygon points=\"" << x << ',' << y - 6 << ' ' << x - 6 << ',' << y + 5 << ' ' << x + 6 << ','
          << y + 5 << "\" fill=\"" << c << "\"/>\n";
    }
  }
  const double lx = w - right + 15;
  out << "<circle cx=\"" << lx
      << "\" cy=\"60\" r=\"7\" fill=\"none\" stroke=\"black\" stroke-width=\"2\"/><text x=\"" << lx + 12
      << "\" y=\"64\">target (P&amp;B 1952)</text>\n"
      << "<text x=\"" << lx + 12 << "\" y=\"78\">dashed: ±15 %</text>\n"
      << "<rect x=\"" << lx - 5
      << "\" y=\"90\" width=\"10\" height=\"10\" fill=\"none\" stroke=\"black\"/><text x=\"" << lx + 12
      << "\" y=\"99\">seed 000 Table 1</text>\n"
      << "<polygon points=\"" << lx << ",114 " << lx - 6 << ",125 " << lx + 6
      << ",125\" fill=\"black\"/><text x=\"" << lx + 12 << "\" y=\"124\">Table 1 activations</text>\n"
      << "<circle cx=\"" << lx << "\" cy=\"140\" r=\"5\" fill=\"black\"/><text x=\"" << lx + 12
      << "\" y=\"144\">fitted</text>\n";
  int row = 0;
  for (const VowelInfo& v : vowels()) {
    out << "<text x=\"" << lx << "\" y=\"" << 175 + 16 * row++ << "\" fill=\"" << colour_of(v.name) << "\">"
        << v.ipa << " " << v.name << "</text>\n";
  }
  out << "</svg>\n";
  close_output(out, path);
}

void write_area_plot_svg(const std::string& path, const std::vector<VowelOutcome>& outcomes) {
  const double w = 720, h = 440, left = 60, right = 150, top = 40, bottom = 50;
  double max_len = 0.18, max_area = 4.0;
  for (const VowelOutcome& o : outcomes) {
    max_len = std::max(max_len, o.forward.tract.total_length());
    max_area = std::max(max_area, 1e4 * o.forward.tract.areas.maxCoeff());
  }
  max_len = 0.02 * std::ceil(max_len / 0.02);
  max_area = 2.0 * std::ceil(max_area / 2.0);
  auto px = [&](double s) { return left + s / max_len * (w - left - right); };
  auto py = [&](double a_cm2) { return h - bottom - a_cm2 / max_area * (h - top - bottom); };
  std::ofstream out = open_output(path);
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
         "fill=\"white\"/>\n"
      << "<text x=\"" << left << "\" y=\"22\" font-size=\"15\">Area functions, glottis (0) to lips</text>\n";
  for (double s = 0; s <= max_len + 1e-9; s += 0.02) {
    out << "<line x1=\"" << px(s) << "\" y1=\"" << top << "\" x2=\"" << px(s) << "\" y2=\"" << h - bottom
        << "\" stroke=\"#e0e0e0\"/><text x=\"" << px(s) << "\" y=\"" << h - bottom + 16
        << "\" text-anchor=\"middle\">" << fmt("%.0f", 100 * s) << "</text>\n";
  }
  for (double a = 0; a <= max_area + 1e-9; a += 2.0) {
    out << "<line x1=\"" << left << "\" y1=\"" << py(a) << "\" x2=\"" << w - right << "\" y2=\"" << py(a)
        << "\" stroke=\"#e0e0e0\"/><text x=\"" << left - 6 << "\" y=\"" << py(a) + 4
        << "\" text-anchor=\"end\">" << a << "</text>\n";
  }
  out << "<text x=\"" << (left + w - right) / 2 << "\" y=\"" << h - 14
      << "\" text-anchor=\"middle\">distance from the glottis [cm]</text>\n<text x=\"16\" y=\""
      << (top + h - bottom) / 2 << "\" transform=\"rotate(-90 16 " << (top + h - bottom) / 2
      << ")\" text-anchor=\"middle\">area [cm²]</text>\n";
  int row = 0;
  for (const VowelOutcome& o : outcomes) {
    const acoustics::AreaFunction& t = o.forward.tract;
    out << "<polyline fill=\"none\" stroke=\"" << colour_of(o.vowel.name) << "\" stroke-width=\"1.6\""
        << (o.source == "fitted" ? "" : " stroke-dasharray=\"5,3\"") << " points=\"";
    double s = 0.0;
    for (int k = 0; k < t.size(); ++k) {  // stepped: each section is a cylinder
      out << px(s) << ',' << py(1e4 * t.areas[k]) << ' ';
      s += t.lengths[k];
      out << px(s) << ',' << py(1e4 * t.areas[k]) << ' ';
    }
    out << "\"/>\n";
    const double ly = top + 10 + 18 * row++;
    out << "<line x1=\"" << w - right + 10 << "\" y1=\"" << ly << "\" x2=\"" << w - right + 35 << "\" y2=\""
        << ly << "\" stroke=\"" << colour_of(o.vowel.name) << "\" stroke-width=\"2\""
        << (o.source == "fitted" ? "" : " stroke-dasharray=\"5,3\"") << "/><text x=\"" << w - right + 40
        << "\" y=\"" << ly + 4 << "\">" << o.vowel.ipa << " " << o.source << "</text>\n";
  }
  out << "</svg>\n";
  close_output(out, path);
}

void write_report_md(const std::string& path, const std::vector<VowelOutcome>& outcomes, const FitReport& fit,
                     const StageTimes& times) {
  std::ofstream out = open_output(path);
  out << "# glossa-vowel-synth report\n\n"
      << "Chain (seed 000): muscle activations → static FEM tongue (embedded vocal tract, Blemker muscles) → "
         "airway re-cast between tongue, palate, pharynx, mandible and lips → area function → "
         "transfer-function formants and two-mass-glottis synthesis (44.1 kHz) with LPC formants.\n"
         "Every formant below comes from a full forward solve.\n\n"
      << "## Formants [Hz]\n\n"
      << "| vowel | source | F1 | F2 | F3 | F1 LPC | F2 LPC | F3 LPC | f0 | target F1/F2 (P&B 1952) | error "
         "F1 / F2 | "
         "seed 000 F1/F2 |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const VowelOutcome& o : outcomes) {
    const VowelInfo& v = o.vowel;
    out << "| /" << v.ipa << "/ " << v.name << " | " << o.source << " | " << fmt("%.0f", f(o, 0)) << " | "
        << fmt("%.0f", f(o, 1)) << " | " << fmt("%.0f", f(o, 2)) << " | " << fmt("%.0f", o.lpc[0]) << " | "
        << fmt("%.0f", o.lpc[1]) << " | " << fmt("%.0f", o.lpc[2]) << " | " << fmt("%.1f", o.f0) << " | "
        << fmt("%.0f", v.target_f1) << "/" << fmt("%.0f", v.target_f2) << " | "
        << fmt("%+.1f %%", 100 * (f(o, 0) - v.target_f1) / v.target_f1) << " / "
        << fmt("%+.1f %%", 100 * (f(o, 1) - v.target_f2) / v.target_f2) << " | " << fmt("%.0f", v.seed_f1)
        << "/" << fmt("%.0f", v.seed_f2) << " |\n";
  }
  out << "\n## Postures\n\nActivations (0–1, exciters GGA … VERT), jaw angle [rad], lip aperture and "
         "protrusion and larynx lowering "
         "[mm]. Table 1 activations are the seed's forces divided by each group's maximum force (Buchaillard "
         "2009).\n\n| vowel | source |";
  for (vocal_tract::MuscleGroup g : vocal_tract::all_muscle_groups())
    out << ' ' << vocal_tract::to_string(g) << " |";
  out << " jaw | aperture | protrusion | larynx | FEM |\n|---|---|";
  for (int k = 0; k < vocal_tract::kMuscleGroupCount + 5; ++k) out << "---|";
  out << '\n';
  for (const VowelOutcome& o : outcomes) {
    out << "| " << o.vowel.name << " | " << o.source << " |";
    for (int k = 0; k < o.posture.activations.size(); ++k)
      out << ' ' << fmt("%.3f", o.posture.activations[k]) << " |";
    out << ' ' << fmt("%.3f", o.posture.jaw_angle) << " | " << fmt("%.1f", 1e3 * o.posture.lip_aperture)
        << " | " << fmt("%.1f", 1e3 * o.posture.lip_protrusion) << " | "
        << fmt("%.1f", 1e3 * o.posture.larynx_lowering) << " | " << o.forward.fem.iterations << " it |\n";
  }
  if (!fit.vowels.empty()) {
    out << "\n## Fit\n\nSurrogate (log-area and length secants) from " << fit.surrogate_evaluations
        << " full forward solves in " << fmt("%.2f", fit.surrogate_seconds)
        << " s; per vowel up to 4 rounds of a bounded Ceres fit (libinverse) of F1/F2 on the surrogate "
           "with a trust region, full verification solves of the step and of half of it, and a Broyden "
           "re-linearisation of the surrogate at every verified posture (a vowel already within 8 % at "
           "rest needs none). Surrogate F1/F2: its prediction for the reported posture.\n\n| vowel | "
           "surrogate F1/F2 | verified F1/F2 | full solves | Ceres | time [s] |\n|---|---|---|---|---|---|\n";
    for (const FittedVowel& v : fit.vowels) {
      const std::string predicted = v.full_solves > 0
                                        ? fmt("%.0f", v.surrogate_f1) + "/" + fmt("%.0f", v.surrogate_f2)
                                        : std::string("–");
      out << "| " << v.vowel << " | " << predicted << " | " << fmt("%.0f", v.verified_f1) << "/"
          << fmt("%.0f", v.verified_f2) << " | " << v.full_solves << " | " << v.summary.brief_report()
          << " | " << fmt("%.2f", v.seconds) << " |\n";
    }
  }
  out << "\n## Orderings (seed 000 with Table 1: F1 highest for /a/, F2 highest and F1 lowest for /ɪ/)\n\n";
  for (const std::string& source : {std::string("table1"), std::string("file"), std::string("fitted")}) {
    std::vector<const VowelOutcome*> set;
    for (const VowelOutcome& o : outcomes) {
      if (o.source == source) set.push_back(&o);
    }
    if (set.size() < 2) continue;
    auto argmax = [&](int k, bool lowest) {
      const VowelOutcome* best = set.front();
      for (const VowelOutcome* o : set) {
        if (lowest ? f(*o, k) < f(*best, k) : f(*o, k) > f(*best, k)) best = o;
      }
      return best->vowel.name;
    };
    out << "- " << source << ": highest F1 " << argmax(0, false) << ", highest F2 " << argmax(1, false)
        << ", lowest F1 " << argmax(0, true) << "\n";
  }
  out << "\n## Time per stage [s]\n\n| build | FEM | airway | formants | fit | synthesis + LPC | files | "
         "total |\n"
         "|---|---|---|---|---|---|---|---|\n| "
      << fmt("%.2f", times.build) << " | " << fmt("%.2f", times.fem) << " | " << fmt("%.2f", times.airway)
      << " | " << fmt("%.2f", times.acoustics) << " | " << fmt("%.2f", times.fit) << " | "
      << fmt("%.2f", times.synthesis) << " | " << fmt("%.2f", times.output) << " | "
      << fmt("%.2f", times.total) << " |\n\n"
      << "(The fit's own full solves are counted under fit; report writing is not in the total.)\n";
  close_output(out, path);
}

std::vector<std::string> check_outcomes(const std::string& dir, const std::vector<VowelOutcome>& outcomes) {
  namespace fs = std::filesystem;
  std::vector<std::string> problems;
  auto need = [&](const std::string& name) {
    const fs::path p = fs::path(dir) / name;
    std::error_code ec;
    if (!fs::exists(p, ec) || fs::file_size(p, ec) == 0) problems.push_back(p.string() + " missing or empty");
  };
  for (const char* name : {"formants.csv", "vowel_chart.svg", "area_functions.svg", "report.md"}) need(name);
  for (const VowelOutcome& o : outcomes) {
    for (const char* suffix : {".wav", "_area.csv", ".vtu"}) need(o.stem + suffix);
    if (!(f(o, 0) < f(o, 1) && f(o, 1) < f(o, 2))) problems.push_back(o.stem + ": formants not increasing");
    if (!(o.f0 > 50.0)) problems.push_back(o.stem + ": audio not voiced (f0 " + hz(o.f0) + ")");
    if (o.source == "fitted") {
      for (int k = 0; k < 2; ++k) {
        const double t = k == 0 ? o.vowel.target_f1 : o.vowel.target_f2;
        if (std::abs(f(o, k) - t) > 0.15 * t) {
          problems.push_back(o.stem + ": fitted F" + std::to_string(k + 1) + " " + hz(f(o, k)) +
                             " Hz not within 15 % of " + hz(t) + " Hz");
        }
      }
    }
  }
  std::ifstream csv(fs::path(dir) / "formants.csv");
  std::string header;
  std::getline(csv, header);
  if (header != kFormantsHeader) problems.push_back("formants.csv header is '" + header + "'");
  // Seed 000 orderings among the Table 1 outcomes present.
  for (const VowelOutcome& x : outcomes) {
    for (const VowelOutcome& y : outcomes) {
      if (x.source != "table1" || y.source != "table1" || &x == &y) continue;
      if (x.vowel.name == "a" && !(f(x, 0) > f(y, 0)))
        problems.push_back("table1: F1 of a not above " + y.vowel.name);
      if (x.vowel.name == "I" && !(f(x, 1) > f(y, 1)))
        problems.push_back("table1: F2 of I not above " + y.vowel.name);
      if (x.vowel.name == "I" && !(f(x, 0) < f(y, 0)))
        problems.push_back("table1: F1 of I not below " + y.vowel.name);
    }
  }
  return problems;
}

}  // namespace glossa::vowel_synth

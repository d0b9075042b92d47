#include "spectrogram.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace glossa::vowel_synth {

namespace {

constexpr double kPi = 3.14159265358979323846;

bool power_of_two(std::size_t n) { return n >= 1 && (n & (n - 1)) == 0; }

void put_u32_be(std::vector<std::uint8_t>& out, std::uint32_t v) {
  out.push_back(static_cast<std::uint8_t>(v >> 24));
  out.push_back(static_cast<std::uint8_t>(v >> 16));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
  out.push_back(static_cast<std::uint8_t>(v));
}

// Appends a PNG chunk: length, type, data, CRC over type and data.
void put_chunk(std::vector<std::uint8_t>& png, const char* type, const std::vector<std::uint8_t>& data) {
  put_u32_be(png, static_cast<std::uint32_t>(data.size()));
  const std::size_t type_at = png.size();
  for (int i = 0; i < 4; ++i) png.push_back(static_cast<std::uint8_t>(type[i]));
  png.insert(png.end(), data.begin(), data.end());
  put_u32_be(png, crc32(png.data() + type_at, 4 + data.size()));
}

std::string number(double v, const char* format = "%.2f") {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

std::string escape_xml(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

}  // namespace

void fft_radix2(std::vector<std::complex<double>>& x) {
  const std::size_t n = x.size();
  if (!power_of_two(n))
    throw std::invalid_argument("fft_radix2: size " + std::to_string(n) + " is not a power of two");
  // Bit-reversal permutation, then log2(n) butterfly passes (Cooley–Tukey, decimation in time).
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(x[i], x[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double angle = -2.0 * kPi / static_cast<double>(len);
    for (std::size_t k = 0; k < len / 2; ++k) {
      // Twiddles from the angle directly (not by repeated multiplication): no accumulated round-off.
      const std::complex<double> w(std::cos(angle * static_cast<double>(k)),
                                   std::sin(angle * static_cast<double>(k)));
      for (std::size_t i = k; i < n; i += len) {
        const std::complex<double> u = x[i], v = x[i + len / 2] * w;
        x[i] = u + v;
        x[i + len / 2] = u - v;
      }
    }
  }
}

bool SpectrogramOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& reason) {
    if (why != nullptr) *why = "SpectrogramOptions::" + reason;
    return false;
  };
  if (window < 8) return fail("window must be >= 8 samples");
  if (hop < 1) return fail("hop must be >= 1 sample");
  if (fft_size < window || !power_of_two(static_cast<std::size_t>(fft_size)))
    return fail("fft_size must be a power of two >= window");
  if (!(max_frequency > 0.0)) return fail("max_frequency must be > 0 Hz");
  if (why != nullptr) why->clear();
  return true;
}

Spectrogram compute_spectrogram(const Eigen::VectorXd& x, double fs, const SpectrogramOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  if (!(fs > 0.0)) throw std::invalid_argument("compute_spectrogram: sample rate must be > 0 Hz");
  const Eigen::Index n = x.size();
  if (n < options.window) {
    throw std::invalid_argument("compute_spectrogram: " + std::to_string(n) +
                                " samples, shorter than one window (" + std::to_string(options.window) + ")");
  }
  const int frames = static_cast<int>((n - options.window) / options.hop) + 1;
  const double bin_hz = fs / options.fft_size;
  const int bins =
      std::min(options.fft_size / 2 + 1, static_cast<int>(std::floor(options.max_frequency / bin_hz)) + 1);
  Eigen::VectorXd hann(options.window);
  for (int i = 0; i < options.window; ++i)
    hann[i] = 0.5 - 0.5 * std::cos(2.0 * kPi * (i + 0.5) / options.window);

  Spectrogram s;
  s.power_db.resize(bins, frames);
  s.times.resize(frames);
  s.frequencies = Eigen::VectorXd::LinSpaced(bins, 0.0, bin_hz * (bins - 1));
  s.window_seconds = options.window / fs;
  s.duration = static_cast<double>(n) / fs;
  std::vector<std::complex<double>> buffer(static_cast<std::size_t>(options.fft_size));
  for (int j = 0; j < frames; ++j) {
    const Eigen::Index start = static_cast<Eigen::Index>(j) * options.hop;
    std::fill(buffer.begin(), buffer.end(), std::complex<double>(0.0, 0.0));
    for (int i = 0; i < options.window; ++i) buffer[static_cast<std::size_t>(i)] = x[start + i] * hann[i];
    fft_radix2(buffer);
    for (int b = 0; b < bins; ++b) {
      // Floor far below any signal so that silence maps to a finite dB value.
      s.power_db(b, j) = 10.0 * std::log10(std::norm(buffer[static_cast<std::size_t>(b)]) + 1e-30);
    }
    s.times[j] = (static_cast<double>(start) + 0.5 * options.window) / fs;
  }
  return s;
}

std::uint32_t crc32(const std::uint8_t* data, std::size_t n) {
  static const auto table = [] {
    std::vector<std::uint32_t> t(256);
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1U) ? 0xEDB88320U ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFU;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ data[i]) & 0xFFU] ^ (c >> 8);
  return c ^ 0xFFFFFFFFU;
}

std::vector<std::uint8_t> encode_png_gray(int width, int height, const std::vector<std::uint8_t>& pixels) {
  if (width < 1 || height < 1) throw std::invalid_argument("encode_png_gray: empty image");
  if (pixels.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    throw std::invalid_argument("encode_png_gray: " + std::to_string(pixels.size()) + " pixels for " +
                                std::to_string(width) + " x " + std::to_string(height));
  }
  // Scanlines with filter type 0 (none) before each row.
  std::vector<std::uint8_t> raw;
  raw.reserve(static_cast<std::size_t>(height) * (static_cast<std::size_t>(width) + 1));
  for (int y = 0; y < height; ++y) {
    raw.push_back(0);
    const auto row = pixels.begin() + static_cast<std::ptrdiff_t>(y) * width;
    raw.insert(raw.end(), row, row + width);
  }
  // zlib stream (RFC 1950): CMF/FLG, stored deflate blocks (RFC 1951, BTYPE 00) of ≤ 65535 bytes, Adler-32.
  std::vector<std::uint8_t> z{0x78, 0x01};
  std::size_t at = 0;
  do {
    const std::size_t len = std::min<std::size_t>(65535, raw.size() - at);
    const bool last = at + len == raw.size();
    z.push_back(last ? 1 : 0);
    z.push_back(static_cast<std::uint8_t>(len & 0xFF));
    z.push_back(static_cast<std::uint8_t>(len >> 8));
    z.push_back(static_cast<std::uint8_t>(~len & 0xFF));
    z.push_back(static_cast<std::uint8_t>((~len >> 8) & 0xFF));
    z.insert(z.end(), raw.begin() + static_cast<std::ptrdiff_t>(at),
             raw.begin() + static_cast<std::ptrdiff_t>(at + len));
    at += len;
  } while (at < raw.size());
  std::uint32_t a = 1, b = 0;
  for (std::uint8_t byte : raw) {
    a = (a + byte) % 65521U;
    b = (b + a) % 65521U;
  }
  put_u32_be(z, (b << 16) | a);

  std::vector<std::uint8_t> png{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<std::uint8_t> ihdr;
  put_u32_be(ihdr, static_cast<std::uint32_t>(width));
  put_u32_be(ihdr, static_cast<std::uint32_t>(height));
  ihdr.insert(ihdr.end(), {8, 0, 0, 0, 0});  // 8-bit grey, deflate, adaptive filtering, no interlace
  put_chunk(png, "IHDR", ihdr);
  put_chunk(png, "IDAT", z);
  put_chunk(png, "IEND", {});
  return png;
}

std::string base64(const std::vector<std::uint8_t>& bytes) {
  static const char* const kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t b0 = bytes[i];
    const std::uint32_t b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0;
    const std::uint32_t b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const std::uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

void write_spectrogram_svg(const std::string& path, const Spectrogram& s, const Eigen::VectorXd& track_times,
                           const Eigen::MatrixXd& tracks, const std::vector<SpectrogramSegment>& segments,
                           const std::string& title, double dynamic_range_db) {
  const int bins = static_cast<int>(s.power_db.rows()), frames = static_cast<int>(s.power_db.cols());
  if (bins < 2 || frames < 2)
    throw std::invalid_argument(path + ": spectrogram needs at least 2 bins and 2 frames");
  if (track_times.size() != tracks.rows())
    throw std::invalid_argument(path + ": track times and rows differ");
  if (!(dynamic_range_db > 0.0)) throw std::invalid_argument(path + ": dynamic range must be > 0 dB");
  const double top = s.power_db.maxCoeff();
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(bins) * static_cast<std::size_t>(frames));
  for (int row = 0; row < bins; ++row) {
    const int b = bins - 1 - row;  // highest frequency on the top row
    for (int j = 0; j < frames; ++j) {
      const double level =
          std::clamp((s.power_db(b, j) - (top - dynamic_range_db)) / dynamic_range_db, 0.0, 1.0);
      pixels[static_cast<std::size_t>(row) * static_cast<std::size_t>(frames) + static_cast<std::size_t>(j)] =
          static_cast<std::uint8_t>(std::lround(255.0 * (1.0 - level)));  // dark = strong
    }
  }
  const std::string png = base64(encode_png_gray(frames, bins, pixels));

  // Image extent: each frame and bin is one pixel centred on its time / frequency; the time axis spans
  // the whole signal [0, duration] (the first and last half windows have no frame of their own).
  const double dt = s.times[1] - s.times[0], df = s.frequencies[1] - s.frequencies[0];
  const double t_lo = 0.0, t_hi = std::max(s.duration, s.times[frames - 1] + 0.5 * dt);
  const double i_lo = s.times[0] - 0.5 * dt, i_hi = s.times[frames - 1] + 0.5 * dt;  // the image
  const double f_lo = std::max(0.0, s.frequencies[0] - 0.5 * df), f_hi = s.frequencies[bins - 1] + 0.5 * df;
  const double x0 = 70, y0 = 50, w = 800, h = 320;
  auto px = [&](double t) { return x0 + w * (t - t_lo) / (t_hi - t_lo); };
  auto py = [&](double f) { return y0 + h * (1.0 - (f - f_lo) / (f_hi - f_lo)); };

  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" "
         "width=\"900\" "
         "height=\"430\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<rect width=\"900\" height=\"430\" fill=\"white\"/>\n"
      << "<text x=\"450\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">" << escape_xml(title)
      << "</text>\n"
      << "<image x=\"" << number(px(i_lo)) << "\" y=\"" << y0 << "\" width=\"" << number(px(i_hi) - px(i_lo))
      << "\" height=\"" << h
      << "\" preserveAspectRatio=\"none\" style=\"image-rendering:pixelated\" "
         "xlink:href=\"data:image/png;base64,"
      << png << "\"/>\n"
      << "<rect x=\"" << x0 << "\" y=\"" << y0 << "\" width=\"" << w << "\" height=\"" << h
      << "\" fill=\"none\" stroke=\"black\"/>\n";
  for (double f = 0.0; f <= f_hi; f += 1000.0) {
    out << "<line x1=\"" << x0 - 5 << "\" x2=\"" << x0 << "\" y1=\"" << number(py(f)) << "\" y2=\""
        << number(py(f)) << "\" stroke=\"black\"/><text x=\"" << x0 - 8 << "\" y=\"" << number(py(f) + 4)
        << "\" text-anchor=\"end\">" << number(f / 1000.0, "%.0f") << "</text>\n";
  }
  const double span = t_hi - t_lo;
  const double tick = span > 2.0 ? 0.5 : span > 0.8 ? 0.2 : span > 0.3 ? 0.1 : 0.05;
  for (double t = 0.0; t <= t_hi + 1e-12; t += tick) {
    if (t < t_lo) continue;
    out << "<line x1=\"" << number(px(t)) << "\" x2=\"" << number(px(t)) << "\" y1=\"" << y0 + h << "\" y2=\""
        << y0 + h + 5 << "\" stroke=\"black\"/><text x=\"" << number(px(t)) << "\" y=\"" << y0 + h + 18
        << "\" text-anchor=\"middle\">" << number(t, "%.2f") << "</text>\n";
  }
  out << "<text x=\"" << x0 + w / 2 << "\" y=\"" << y0 + h + 36
      << "\" text-anchor=\"middle\">time [s]</text>\n"
      << "<text x=\"20\" y=\"" << y0 + h / 2 << "\" text-anchor=\"middle\" transform=\"rotate(-90 20 "
      << y0 + h / 2 << ")\">frequency [kHz]</text>\n";
  for (const SpectrogramSegment& seg : segments) {
    const double a = px(std::max(seg.start, t_lo)), b = px(std::min(seg.end, t_hi));
    out << "<line x1=\"" << number(a) << "\" x2=\"" << number(a) << "\" y1=\"" << y0 - 14 << "\" y2=\"" << y0
        << "\" stroke=\"#555\"/><text x=\"" << number(0.5 * (a + b)) << "\" y=\"" << y0 - 4
        << "\" text-anchor=\"middle\">" << escape_xml(seg.label) << "</text>\n";
  }
  static const char* const kColours[3] = {"#e00000", "#0060ff", "#ff9900"};
  for (int k = 0; k < std::min<int>(3, static_cast<int>(tracks.cols())); ++k) {
    out << "<polyline fill=\"none\" stroke=\"" << kColours[k] << "\" stroke-width=\"1.6\" points=\"";
    for (Eigen::Index i = 0; i < tracks.rows(); ++i) {
      const double t = track_times[i], f = tracks(i, k);
      if (!std::isfinite(f) || t < t_lo || t > t_hi || f > f_hi) continue;
      out << number(px(t)) << ',' << number(py(f)) << ' ';
    }
    out << "\"/>\n";
    out << "<line x1=\"" << 700 + 60 * k << "\" x2=\"" << 720 + 60 * k << "\" y1=\"" << y0 + h + 32
        << "\" y2=\"" << y0 + h + 32 << "\" stroke=\"" << kColours[k] << "\" stroke-width=\"2\"/><text x=\""
        << 724 + 60 * k << "\" y=\"" << y0 + h + 36 << "\">F" << k + 1 << "</text>\n";
  }
  out << "<text x=\"" << x0 << "\" y=\"" << y0 + h + 54 << "\" font-size=\"10\">wide-band STFT (Hann window "
      << number(1e3 * s.window_seconds, "%.1f") << " ms, hop " << number(1e3 * dt, "%.2f")
      << " ms), grey scale over " << number(dynamic_range_db, "%.0f")
      << " dB; lines: transfer-function formants of each FEM step's area function</text>\n</svg>\n";
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace glossa::vowel_synth

#pragma once
/// @file
/// Short-time Fourier analysis of the synthesized audio and its picture: a wide-band spectrogram (Hann
/// window of a few ms, shorter than a glottal period, so the formants show as dark bands rather than the
/// harmonics) written as an SVG with the spectrogram embedded as a grey-scale PNG and formant tracks
/// drawn over it.

#include <Eigen/Core>
#include <complex>
#include <cstdint>
#include <string>
#include <vector>

namespace glossa::vowel_synth {

/// In-place iterative radix-2 FFT, X_k = Σ x_n e^{−2πi kn/N}. @throws std::invalid_argument unless the
/// size is a power of two ≥ 1.
void fft_radix2(std::vector<std::complex<double>>& x);

/// Options of compute_spectrogram().
struct SpectrogramOptions {
  int window = 256;               ///< Hann window length [samples] (5.8 ms at 44.1 kHz: wide band)
  int hop = 64;                   ///< frame advance [samples]
  int fft_size = 1024;            ///< zero-padded transform size (power of two ≥ window)
  double max_frequency = 5000.0;  ///< highest frequency kept [Hz]
  /// Whether the options are usable; `why` receives the reason naming the field.
  bool is_valid(std::string* why) const;
};

/// A power spectrogram.
struct Spectrogram {
  Eigen::MatrixXd power_db;     ///< 10 log10 |X|² per bin (rows, 0 Hz first) and frame (columns) [dB]
  Eigen::VectorXd times;        ///< centre of each frame [s]
  Eigen::VectorXd frequencies;  ///< centre of each bin [Hz]
  double window_seconds = 0.0;  ///< analysis window length [s]
  double duration = 0.0;        ///< length of the analysed signal [s]
};

/// STFT of `x` sampled at `fs` [Hz]: frames every `hop` samples, centred at hop·j + window/2 (the
/// signal is taken as zero outside). @throws std::invalid_argument on invalid options, fs ≤ 0 or a
/// signal shorter than one window.
Spectrogram compute_spectrogram(const Eigen::VectorXd& x, double fs, const SpectrogramOptions& options = {});

/// PNG file bytes of an 8-bit grey-scale image (`pixels` row-major, top row first, width·height bytes),
/// zlib stream of stored (uncompressed) deflate blocks with CRC-32 and Adler-32 checksums.
/// @throws std::invalid_argument on a size mismatch or empty image.
std::vector<std::uint8_t> encode_png_gray(int width, int height, const std::vector<std::uint8_t>& pixels);

/// CRC-32 (ISO 3309, as PNG uses) of `n` bytes.
std::uint32_t crc32(const std::uint8_t* data, std::size_t n);

/// Base64 (RFC 4648, with padding) of `bytes`.
std::string base64(const std::vector<std::uint8_t>& bytes);

/// One labelled segment drawn above the spectrogram (e.g. a vowel of the sequence).
struct SpectrogramSegment {
  double start = 0.0;  ///< [s]
  double end = 0.0;    ///< [s]
  std::string label;   ///< text drawn at its centre
};

/// Writes the spectrogram as SVG: grey scale over the top `dynamic_range_db` below the maximum, time
/// and frequency axes, the segments, and up to three tracks `tracks` (rows: times `track_times`, columns
/// F1, F2, F3 [Hz]; NaN entries are skipped). @throws std::runtime_error naming the file on failure.
void write_spectrogram_svg(const std::string& path, const Spectrogram& spectrogram,
                           const Eigen::VectorXd& track_times, const Eigen::MatrixXd& tracks,
                           const std::vector<SpectrogramSegment>& segments, const std::string& title,
                           double dynamic_range_db = 60.0);

}  // namespace glossa::vowel_synth

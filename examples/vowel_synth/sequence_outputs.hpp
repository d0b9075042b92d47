#pragma once
/// @file
/// The files of `--sequence` (sequence.wav, sequence_areas.csv, sequence_formants.csv,
/// sequence_spectrogram.svg, sequence.md) and their self-check (`--check`).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sequence.hpp"

namespace glossa::vowel_synth {

/// Writes every sequence output into `dir`. `statics[k]` holds F1–F3 [Hz] of item k's static vowel
/// (the transfer-function formants the static stages reported for the same posture); `source` names
/// the postures ("table1" or "fitted"). Returns the wall time spent [s].
/// @throws std::runtime_error naming the file that cannot be written.
double write_sequence_outputs(const std::string& dir, const PostureSchedule& schedule,
                              const SequenceResult& result, const std::vector<Eigen::Vector3d>& statics,
                              const std::string& source);

/// Formants of the track at time t [Hz]: the row of the FEM step nearest to t.
Eigen::Vector3d track_formants_at(const SequenceResult& result, double t);

/// Time [s] at which item k is held longest unchanged: the end of the item minus half the following
/// ramp (the item's end for the last one).
double item_hold_end(const PostureSchedule& schedule, int k);

/// Relative F1–F2 distance √(((F1 − G1)/G1)² + ((F2 − G2)/G2)²) of f from reference g.
double formant_distance(const Eigen::Vector3d& f, const Eigen::Vector3d& g);

/// The checks of --check for the sequence, on the files in `dir`: every file present and non-empty;
/// sequence.wav at 44.1 kHz with round(Σ durations · 44100) samples, finite and not silent (RMS of
/// every item's second half above 1 % of full scale after normalisation); sequence_areas.csv and
/// sequence_formants.csv with one row per FEM step; the track's first formants within 1 % of the first
/// item's static ones; at the end of the utterance F1 and F2 within 15 % of the last item's static ones
/// and closer to them than to those of the previous item's vowel. Returns the failures.
std::vector<std::string> check_sequence(const std::string& dir, const PostureSchedule& schedule,
                                        const std::vector<Eigen::Vector3d>& statics);

}  // namespace glossa::vowel_synth

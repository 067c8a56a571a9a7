// The frequency responses that analysis/margins measures, shown: per dwell the open loop L(jω), the
// sensitivity S = 1/(1 + L) and the complementary sensitivity T = L/(1 + L) as CSV, and drawn as a Bode
// figure (|L| and ∠L with the gain and phase crossovers, PM and GM marked; |S| and |T| with the Ms peak)
// and a Nyquist figure (L in the complex plane near −1, with the circle of radius 1/Ms around −1 that
// the curve touches). Several measurements of one loop can be overlaid (tune's initial vs tuned gains,
// compare's controllers).
#pragma once

#include <string>
#include <vector>

#include "analysis/margins.hpp"
#include "report/plot.hpp"

namespace quadtune {

/// One measured loop in a figure.
struct LabelledLoop {
  std::string label;  ///< key entry, e.g. "tuned gains", "DCLIPID"; "" for a single measurement
  const LoopMargins* margins = nullptr;
  std::string colour;  ///< "#rrggbb"
};

/// One measured loop in frequency_response.csv: which gains or controller (`source`) and which loop.
struct ResponseRows {
  std::string source;  ///< e.g. "initial", "tuned", "dclipid"
  std::string loop;    ///< LoopKey, e.g. "rate_roll"
  const LoopMargins* margins = nullptr;
};

/// The columns after `source_column` of FrequencyResponseCsv.
inline constexpr const char* kFrequencyResponseColumns =
    "loop,frequency_rad_s,frequency_hz,L_real,L_imag,L_magnitude_db,L_phase_deg,S_magnitude_db,T_magnitude_db,"
    "T_phase_deg,harmonic_distortion,residual";

/// frequency_response.csv, long format (one row per dwell of each loop, sorted by frequency within a loop):
/// `source_column` (e.g. "gains", "controller"), loop, ω, f, L (real, imaginary, dB, unwrapped degrees),
/// |S| and |T| in dB, ∠T in degrees, and how well the dwell fitted a sine at ω (harmonic_distortion: rms
/// of harmonics 2–3 over the first; residual: rms of what trend and harmonics 1–3 leave over the first).
[[nodiscard]] std::string FrequencyResponseCsv(const std::string& source_column,
                                               const std::vector<ResponseRows>& loops);

/// Bode figure of the loops in three panels: |L| [dB] with the 0 dB line and a marker at each gain
/// crossover ("PM 64.6°"), ∠L [deg] with the −180° line and a marker at each phase crossover ("GM 21.2 dB"),
/// and |S|, |T| [dB] with a marker at the Ms peak. Throws std::invalid_argument for no loops or a loop
/// without dwells.
[[nodiscard]] PlotFigure BodeFigure(const std::vector<LabelledLoop>& loops, const std::string& title);

/// Nyquist figure: L(jω) over the measured dwells in the square [−3, 1.5] × [−2.5, 2] around the critical
/// point −1 (marked), the unit circle dotted (where |L| = 1, the gain crossover) and for each loop the
/// circle of radius 1/Ms about −1 dashed. Same errors as BodeFigure.
[[nodiscard]] PlotFigure NyquistFigure(const std::vector<LabelledLoop>& loops, const std::string& title);

/// Colours for overlays, in order (the first for a single measurement or the initial gains).
[[nodiscard]] const char* OverlayColour(std::size_t index);

}  // namespace quadtune

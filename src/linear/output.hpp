// What `tra linearize` writes: linear.json, the Bode and Nyquist figures and
// the terminal table of poles and margins.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "linear/analysis.hpp"
#include "linear/options.hpp"
#include "model/params.hpp"

namespace tra::linear {

/// linear.json: the operating point, the plant, controller, loop and closed
/// loop matrices, the poles (z and s with damping and natural frequency), the
/// margins, the noise-to-input gain, the resolved parameters and options.
nlohmann::json LinearJson(const Params& p, const LinearizeOptions& options, const LinearResult& r);

/// The terminal table: operating point, poles, margins.
std::string LinearTable(const Params& p, const LinearResult& r);

/// Draws DIR/bode.png|svg and DIR/nyquist.png|svg of L, margins marked,
/// titled with `title`.
/// @throws GnuplotError / GnuplotNotFound (src/plot/gnuplot.hpp) if gnuplot fails.
void DrawLinearFigures(const LinearResult& r, const FrequencyRange& range, const std::string& title,
                       const std::string& dir, const std::string& gnuplot = "gnuplot");

/// "PID" or "AISMC", at t = T s: the caption of one analysis.
std::string Caption(const Params& p, const LinearResult& r);

/// "(0.167, 44.5)", "(0, inf)": an effectiveness (or gain) range to `digits` significant digits.
std::string EffectivenessRangeText(const GainRange& eta, int digits = 5);

}  // namespace tra::linear

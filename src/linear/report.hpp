// reports/analysis: the linear analysis of the paper's PID and AISMC at the
// Case 1 operating points (the mass at its stop at the end, and at l_init at
// t = 0), and how the margins move with mass.J_m, actuator.tau and
// controller.delay_samples (`tra linearize --report DIR`).
#pragma once

#include <ostream>
#include <string>

#include "model/params.hpp"

namespace tra::linear {

/// The command that regenerates reports/analysis, from the repository root.
constexpr const char* kAnalysisCommand = "build/src/tra linearize studies/case1.ini --report reports/analysis";

/// Writes DIR/README.md and, with `figures`, the Bode and Nyquist figures of
/// the four analyses into DIR/figures; `base` is the study (Case 1).
/// @throws GnuplotError, std::runtime_error (I/O).
void WriteAnalysisReport(const Params& base, const std::string& dir, bool figures, const std::string& gnuplot,
                         std::ostream& out);

}  // namespace tra::linear

// The report's table of closed-loop poles and stability margins of the
// paper's gains (both controllers, both cases), from `tra linearize`'s
// analysis (src/linear) about each run's end state.
#pragma once

#include <string>

namespace tra::paper {

struct ReportData;

/// "## Poles and margins of the paper's gains" with its table and notes.
std::string LinearSection(const ReportData& data);

}  // namespace tra::paper

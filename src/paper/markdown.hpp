// reports/paper/README.md: the paper's Table I beside ours, the other
// metrics, one paragraph per difference from the paper (each tied to the
// docs/model.md [choice] that explains it, every number taken from the runs), the
// robustness-of-conclusions table and the figures with their captions.
#pragma once

#include <string>

namespace tra::paper {

struct ReportData;

/// The Markdown of the report. Deterministic: the same data give the same bytes.
std::string ReportMarkdown(const ReportData& data);

/// The command that regenerates the report, from the repository root.
constexpr const char* kRegenerateCommand = "build/src/tra reproduce --out reports/paper";

/// The paper's Table I, as printed ("in degrees"): [case][controller].
constexpr double kPaperRmse[2][2] = {{0.0332, 0.0230}, {0.0207, 0.0048}};

}  // namespace tra::paper

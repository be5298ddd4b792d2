// The report's figures: the decimated data they are drawn from (also
// written as CSV beside the report) and the figure spec of each.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "plot/figure.hpp"
#include "paper/runs.hpp"

namespace tra::paper {

/// The plot data keep every kDecimation-th grid row: 1001 of 10001 rows, one
/// per 10 ms, about 1.5 px apart at the figures' width.
constexpr int kDecimation = 10;

/// Columns of data/caseN_CONTROLLER.csv. States are the samples at t (not
/// averaged); u's mean, min and max are over the commands held on
/// [t, t + 10 ms) (all the chattering is kept in the band, none aliased).
/// f_hat_qs is the quasi-steady prediction of f_hat (analysis.hpp,
/// QuasiSteadyEstimate; AISMC only, empty for the PID).
/// Angles in degrees, u in rad/s^2, l_m in m, f_r and f_hat in rad/s^2.
constexpr const char* kPlotColumns =
    "t,phi_deg,phi_d_deg,e_deg,u,u_mean,u_min,u_max,l_m,f_r,f_hat,mass_mode,f_hat_qs";

/// The decimated rows of a run with kept rows, formatted by CsvNumber.
std::vector<std::vector<std::string>> PlotRows(const Run& run);

/// Columns of events.csv (with case and controller in front).
constexpr const char* kEventColumns = "t,kind,l_m";

/// The mass events of a run with kept rows: time, kind, and l_m at the event
/// (exact at a stop; at a stick the position after it, at a break-away the
/// position before it, where the mass rests; otherwise interpolated).
std::vector<std::vector<std::string>> EventRows(const Run& run);

/// The four paper runs, indexed [case][controller], with rows kept.
using PaperRuns = std::array<std::array<const Run*, kControllerCount>, kCaseCount>;

/// Every figure of the report, in the order the report shows them:
/// fig4_case1_pid, fig5_case1_aismc, fig6_case2_pid, fig7_case2_aismc,
/// fig8_error, fig9_mass, fig10_disturbance.
std::vector<plot::FigureSpec> PaperFigures(const PaperRuns& runs);

}  // namespace tra::paper

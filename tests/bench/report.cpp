#include "bench/report.hpp"

#include <sys/stat.h>
#include <sys/utsname.h>

#include <boost/version.hpp>
#include <sundials/sundials_config.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "bench/measure.hpp"
#include "bench/targets.hpp"
#include "io/output.hpp"
#include "montecarlo/study.hpp"
#include "base/text.hpp"
#include "plot/gnuplot.hpp"

#ifndef TRA_BENCH_BUILD_TYPE
#define TRA_BENCH_BUILD_TYPE "?"
#endif
#ifndef TRA_BENCH_CXX_FLAGS
#define TRA_BENCH_CXX_FLAGS "?"
#endif
#ifndef TRA_BENCH_COMPILER
#define TRA_BENCH_COMPILER "?"
#endif

namespace tra::bench {

namespace {

std::string Fmt(const char* fmt, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, x);
  return buf;
}
std::string Ms(double seconds) {
  if (!std::isfinite(seconds)) return "not reached";
  const double ms = seconds * 1e3;
  return Fmt(ms >= 100 ? "%.0f" : (ms >= 10 ? "%.1f" : "%.2f"), ms) + " ms";
}
std::string MsNum(double seconds) {
  const double ms = seconds * 1e3;
  return Fmt(ms >= 100 ? "%.0f" : (ms >= 10 ? "%.1f" : (ms >= 1 ? "%.2f" : "%.3f")), ms);
}
std::string Err(double e) { return std::isfinite(e) ? Fmt("%.2e", e) : "n/a"; }
std::string Count(double x) {
  if (x >= 1e9) return Fmt("%.2f G", x / 1e9);
  if (x >= 1e6) return Fmt("%.2f M", x / 1e6);
  if (x >= 1e4) return Fmt("%.1f k", x / 1e3);
  return Fmt("%.0f", x);
}
std::string Pct(double part, double total) { return total > 0 ? Fmt("%.1f %%", 100.0 * part / total) : "-"; }
std::string Ratio(double a, double b) {
  if (!(std::isfinite(a) && std::isfinite(b) && b > 0)) return "n/a";
  return Fmt("%.1f", a / b) + "x";
}

void MakeDir(const std::string& path) {
  if (mkdir(path.c_str(), 0755) != 0 && errno != EEXIST)
    throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
}

class Table {
 public:
  explicit Table(std::vector<std::string> header) : header_(std::move(header)) {}
  void Row(std::vector<std::string> r) { rows_.push_back(std::move(r)); }
  std::string Markdown() const {
    std::string s = Line(header_);
    std::vector<std::string> sep(header_.size(), "---");
    s += Line(sep);
    for (const auto& r : rows_) s += Line(r);
    return s + "\n";
  }

 private:
  static std::string Line(const std::vector<std::string>& cells) {
    std::string s = "|";
    for (const auto& c : cells) s += " " + c + " |";
    return s + "\n";
  }
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

const ScenarioResult* FindScenario(const std::vector<ScenarioResult>& rs, const std::string& id) {
  for (const auto& r : rs)
    if (r.scenario.id == id) return &r;
  return nullptr;
}

const Point* FindPoint(const ScenarioResult& r, Family f, double setting) {
  for (const auto& p : r.points)
    if (p.method.family == f && std::fabs(p.method.setting / setting - 1.0) < 1e-9) return &p;
  return nullptr;
}

std::vector<Family> FamiliesIn(const ScenarioResult& r) {
  std::vector<Family> out;
  for (const auto& p : r.points)
    if (std::find(out.begin(), out.end(), p.method.family) == out.end()) out.push_back(p.method.family);
  return out;
}

const std::vector<Family> kBaselines = {Family::kRk4, Family::kDop853Fixed, Family::kDopri5};

struct Fastest {
  Family family = Family::kRk4;
  CostAtAccuracy cost;
};
Fastest FastestBaseline(const ScenarioResult& r, double target, bool cpu) {
  Fastest best;
  for (Family f : kBaselines) {
    const CostAtAccuracy c = CostAt(r.points, f, target, cpu);
    if (c.seconds < best.cost.seconds) {
      best.family = f;
      best.cost = c;
    }
  }
  return best;
}

const ProfileResult* FindProfile(const std::vector<ProfileResult>& ps, bool continuous, Family f, double setting) {
  for (const auto& p : ps)
    if (p.ok && p.config.case_number == 1 && p.config.continuous == continuous && p.config.method.family == f &&
        std::fabs(p.config.method.setting / setting - 1.0) < 1e-9)
      return &p;
  return nullptr;
}

// ---- figures --------------------------------------------------------------

const char* Color(Family f) {
  switch (f) {
    case Family::kCvodeAdamsExact: return "#1f77b4";
    case Family::kCvodeAdamsRestart: return "#ff7f0e";
    case Family::kCvodeBdfExact: return "#2ca02c";
    case Family::kSimDopri5: return "#17becf";
    case Family::kRk4: return "#d62728";
    case Family::kDop853Fixed: return "#9467bd";
    case Family::kDopri5: return "#8c564b";
  }
  return "#000000";
}

const char* PointType(Family f) {
  switch (f) {
    case Family::kCvodeAdamsExact: return "7";
    case Family::kCvodeAdamsRestart: return "5";
    case Family::kCvodeBdfExact: return "9";
    case Family::kSimDopri5: return "15";
    case Family::kRk4: return "13";
    case Family::kDop853Fixed: return "11";
    case Family::kDopri5: return "3";
  }
  return "1";
}


// Where the point labels of a work-precision figure go. Positions are
// estimated in pixels of the PNG (1100 x 720, the plot area about 620 x 615
// px, the labels' 7 pt characters about 5 x 10 px); each point (or run of
// points drawn on one spot, labelled "first ... last") is tried right-above,
// right-below, left-above, left-below, above, below, and labelled at the
// first place that covers no other point's marker and no label already
// placed, else not at all (the settings are in the tables).
struct LabelBox {
  double x0, x1, y0, y1;
  bool Overlaps(const LabelBox& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

std::string PointLabels(const ScenarioResult& r, const std::vector<Family>& fams, bool cpu, double xlo, double xhi,
                        double ylo, double yhi) {
  constexpr double kWidth = 620, kHeight = 615, kCharW = 5.0, kCharH = 10.0, kOffsetChar = 8.0, kMarker = 6.0;
  auto px = [&](double ms) { return (std::log10(ms) - std::log10(xlo)) / (std::log10(xhi) - std::log10(xlo)) * kWidth; };
  auto py = [&](double e) { return (std::log10(e) - std::log10(ylo)) / (std::log10(yhi) - std::log10(ylo)) * kHeight; };
  struct Spot {
    double x, y, ms, err;
    std::string text;
    Family family;
  };
  std::vector<Spot> spots;
  std::vector<LabelBox> taken;       // labels placed so far
  std::vector<LabelBox> markers;     // every marker...
  std::vector<size_t> marker_spot;   // ...and the spot it is labelled with
  for (Family f : fams) {
    long first = -1;  // the index in spots of this family's last labelled spot
    for (const auto& p : r.points) {
      if (p.method.family != f) continue;
      const double ms = (cpu ? p.cpu_s.median : p.wall_s.median) * 1e3, err = std::fmax(p.error, 1e-16);
      const double x = px(ms), y = py(err);
      markers.push_back({x - kMarker, x + kMarker, y - kMarker, y + kMarker});
      if (first >= 0 && std::hypot(x - spots[static_cast<size_t>(first)].x, y - spots[static_cast<size_t>(first)].y) < 2 * kMarker) {
        const std::string& t = spots.back().text;
        spots.back().text = t.substr(0, t.find(" ...")) + " ... " + p.method.SettingText();
        marker_spot.push_back(static_cast<size_t>(first));
        continue;
      }
      spots.push_back({x, y, ms, err, p.method.SettingText(), f});
      first = static_cast<long>(spots.size()) - 1;
      marker_spot.push_back(spots.size() - 1);
    }
  }
  // Only the two ends of each curve are labelled (its loosest and tightest setting): the settings in
  // between follow in order along it, and labels at every point crowd each other where curves meet.
  std::vector<Spot> ends;
  for (size_t k = 0; k < spots.size(); ++k) {
    const bool first = k == 0 || spots[k - 1].family != spots[k].family;
    const bool last = k + 1 == spots.size() || spots[k + 1].family != spots[k].family;
    if (first || last) ends.push_back(spots[k]);
    for (size_t& m : marker_spot)
      if (m == k) m = first || last ? ends.size() - 1 : static_cast<size_t>(-1);
  }
  spots = ends;
  // (dx, dy) in characters of the terminal's font (about 8 px), and whether the text ends there.
  struct Place {
    double dx, dy;
    bool right;
  };
  const Place places[] = {{0.6, 0.8, false}, {0.6, -0.8, false}, {-0.6, 0.8, true},
                          {-0.6, -0.8, true}, {0, 1.3, false}, {0, -1.3, false}};
  std::string s;
  int id = 10;
  for (size_t k = 0; k < spots.size(); ++k) {
    const Spot& sp = spots[k];
    const double w = kCharW * static_cast<double>(sp.text.size());
    for (const Place& pl : places) {
      const double ax = sp.x + pl.dx * kOffsetChar, cy = sp.y + pl.dy * kOffsetChar;
      const bool centred = pl.dx == 0;
      const double x0 = centred ? ax - w / 2 : (pl.right ? ax - w : ax);
      const LabelBox box{x0, x0 + w, cy - kCharH / 2, cy + kCharH / 2};
      if (box.x0 < 0 || box.x1 > kWidth || box.y0 < 0 || box.y1 > kHeight) continue;
      if (std::any_of(taken.begin(), taken.end(), [&](const LabelBox& t) { return box.Overlaps(t); })) continue;
      bool on_marker = false;  // of another spot: a label beside its own markers is where it belongs
      for (size_t i = 0; i < markers.size(); ++i) on_marker = on_marker || (marker_spot[i] != k && box.Overlaps(markers[i]));
      if (on_marker) continue;
      taken.push_back(box);
      s += "set label " + std::to_string(id++) + " " + plot::GnuplotQuote(sp.text) + " at first " +
           Fmt("%.6g", sp.ms) + ", first " + Fmt("%.6g", sp.err) + (centred ? " center" : (pl.right ? " right" : " left")) +
           " offset char " + Fmt("%g", pl.dx) + "," + Fmt("%g", pl.dy) + " font ',7' tc rgb '" + Color(sp.family) +
           "' noenhanced front\n";
      break;
    }
  }
  return s;
}

std::string FigureScript(const ScenarioResult& r, const std::string& png, const std::string& svg, bool cpu) {
  using plot::DataBlock;
  using plot::GnuplotQuote;
  std::string s;
  s += "set datafile separator comma\n";
  const std::vector<Family> fams = FamiliesIn(r);
  double tmin = 1e9, tmax = 0;
  for (size_t i = 0; i < fams.size(); ++i) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& p : r.points) {
      if (p.method.family != fams[i]) continue;
      const double ms = (cpu ? p.cpu_s.median : p.wall_s.median) * 1e3;
      tmin = std::min(tmin, ms);
      tmax = std::max(tmax, ms);
      rows.push_back({Fmt("%.6g", ms), Fmt("%.6g", std::fmax(p.error, 1e-16)), p.method.SettingText()});
    }
    s += DataBlock("d" + std::to_string(i), rows);
  }
  s += "set logscale xy\n";
  const double xlo = tmin / 1.6, xhi = tmax * 1.6, ylo = 5e-17, yhi = 1e-2;
  s += "set xrange [" + Fmt("%.4g", xlo) + ":" + Fmt("%.4g", xhi) + "]\n";
  s += "set yrange [" + Fmt("%g", ylo) + ":" + Fmt("%g", yhi) + "]\n";
  s += PointLabels(r, fams, cpu, xlo, xhi, ylo, yhi);
  s += "set format y '10^{%L}'\n";
  s += cpu ? "set xlabel 'median CPU time of the thread per simulation [ms]'\n"
             : "set xlabel 'median wall time per simulation [ms]'\n";
  s += "set ylabel 'max |{/Symbol f} - {/Symbol f}_{ref}| over the grid [rad]'\n";
  s += "set title " + GnuplotQuote(r.scenario.title + ": work-precision, t_end = " +
                                   Fmt("%g", r.scenario.params.sim.t_end) + " s") +
       " noenhanced\n";
  s += "set grid xtics ytics mxtics mytics lc rgb '#cccccc'\n";
  s += "set key outside right top box opaque noenhanced\n";
  if (r.scenario.case_number == 1 && !r.scenario.continuous) {
    s += "set arrow 1 from graph 0, first 1e-6 to graph 1, first 1e-6 nohead dt 2 lc rgb '#aa0000'\n";
    s += "set label 1 'target accuracy 1e-6 rad' at graph 0.02, first 1.6e-6 tc rgb '#aa0000' font ',9'\n";
  }
  if (r.scenario.case_number == 1 && r.scenario.continuous) {
    s += "set arrow 1 from graph 0, first 1e-9 to graph 1, first 1e-9 nohead dt 2 lc rgb '#aa0000'\n";
    s += "set arrow 2 from first 2, graph 0 to first 2, graph 1 nohead dt 2 lc rgb '#aa0000'\n";
    s += "set label 1 'target: 1e-9 rad under 2 ms' at graph 0.02, first 6e-10 tc rgb '#aa0000' font ',9'\n";
  }
  s += "set label 3 'errors below 1e-16 are drawn at 1e-16 (roundoff of the reference)' at graph 0.02, graph 0.03 "
       "font ',8' noenhanced\n";
  std::string plot = "plot ";
  for (size_t i = 0; i < fams.size(); ++i) {
    const std::string d = "$d" + std::to_string(i);
    if (i) plot += ", \\\n  ";
    plot += d + " using 1:2 with linespoints lw 2 lc rgb '" + Color(fams[i]) + "' pt " + PointType(fams[i]) +
            " ps 1.2 title " +
            GnuplotQuote(FamilyLegend(fams[i]));
  }
  s += "set terminal pngcairo size 1100,720 enhanced font 'DejaVu Sans,11'\n";
  s += "set output " + GnuplotQuote(png) + "\n";
  s += plot + "\n";
  s += "set terminal svg size 1100,720 dynamic enhanced font 'DejaVu Sans,11'\n";
  s += "set output " + GnuplotQuote(svg) + "\n";
  s += "replot\nunset output\n";
  return s;
}

// ---- CSV ------------------------------------------------------------------

std::string Csv(const ScenarioResult& r) {
  std::ostringstream os;
  os << "scenario,family,setting,error_rad,wall_median_ms,wall_q1_ms,wall_q3_ms,wall_min_ms,cpu_median_ms,runs,"
        "steps,rhs_evals,root_evals,restarts,events,rmse_rad\n";
  os.precision(6);
  for (const auto& p : r.points) {
    os << r.scenario.id << ',' << FamilyId(p.method.family) << ',' << p.method.SettingText() << ',' << p.error << ','
       << p.wall_s.median * 1e3 << ',' << p.wall_s.q1 * 1e3 << ',' << p.wall_s.q3 * 1e3 << ',' << p.wall_s.min * 1e3
       << ',' << p.cpu_s.median * 1e3 << ',' << p.wall_s.n << ',' << p.work.steps << ',' << p.work.rhs_evals << ','
       << p.work.root_evals << ',' << p.work.restarts << ',' << p.work.events << ',';
    os.precision(12);
    os << p.work.rmse_rad << '\n';
    os.precision(6);
  }
  return os.str();
}

// ---- README -----------------------------------------------------------------

std::string PointsTable(const ScenarioResult& r) {
  Table t({"method", "setting", "max error [rad]", "wall median [ms]", "wall q1-q3 [ms]", "CPU median [ms]", "runs",
           "steps", "RHS evals", "root evals", "restarts"});
  for (const auto& p : r.points)
    t.Row({FamilyLegend(p.method.family), p.method.SettingText(), Err(p.error), MsNum(p.wall_s.median),
           MsNum(p.wall_s.q1) + " - " + MsNum(p.wall_s.q3), MsNum(p.cpu_s.median), std::to_string(p.wall_s.n),
           std::to_string(p.work.steps), std::to_string(p.work.rhs_evals), std::to_string(p.work.root_evals),
           std::to_string(p.work.restarts)});
  return t.Markdown();
}


// ---- Monte Carlo ------------------------------------------------------------

// The default settings of `tra montecarlo` that decide its cost, from the library.
std::string MonteCarloDefaults() {
  const montecarlo::McOptions mc;
  return std::string("sim.method=") + MethodName(montecarlo::kEnsembleMethod) + ", mc.crosscheck=" +
         std::to_string(mc.crosscheck) + " (" + std::to_string(mc.crosscheck) +
         " samples simulated again with CVODE Adams and compared), " + DefaultToleranceText();
}
int MonteCarloControllers() { return static_cast<int>(montecarlo::McOptions().controllers.size()); }

// "dopri5, cross-check of 8 samples with CVODE": the command's default integration.
std::string DefaultMethodText() {
  return std::string(MethodName(montecarlo::kEnsembleMethod)) + ", cross-check of " +
         std::to_string(montecarlo::McOptions().crosscheck) + " samples with CVODE";
}

std::string MethodLabel(const CommandThroughput& c) {
  if (c.method.empty()) return "default (" + DefaultMethodText() + ")";
  const std::string name = c.method == "adams" ? "CVODE Adams" : c.method == "bdf" ? "CVODE BDF" : c.method;
  return name + " (`--sim.method=" + c.method + "`)";
}

const CommandThroughput* FindCommand(const std::vector<CommandThroughput>& cs, const std::string& method, int threads) {
  for (const auto& c : cs)
    if (c.ok && c.method == method && c.threads == threads) return &c;
  return nullptr;
}

// A command's wall time in a target's row: "`COMMAND`: **12.3 s wall** (CPU 24.1 s)".
std::string WallText(const CommandThroughput& c) {
  if (!c.ok) return c.message.empty() ? "not measured in this run" : "failed: " + c.message;
  return "`" + c.command + "`: **" + Fmt("%.1f s", c.seconds) + " wall** (CPU " + Fmt("%.1f s", c.cpu_seconds) + ", " +
         Fmt("%.2f", c.seconds > 0 ? c.cpu_seconds / c.seconds : 0) + " CPUs obtained; one run)";
}
// The same with one run at a time beside it.
std::string WallWithScalar(const CommandThroughput& lanes, const CommandThroughput& scalar) {
  std::string text = WallText(lanes);
  if (scalar.ok) {
    text += "; one run at a time (`--sim.lanes=1`) " + Fmt("%.1f s", scalar.seconds) + " wall (CPU " +
            Fmt("%.1f s", scalar.cpu_seconds) + ")";
    if (lanes.ok && lanes.seconds > 0) text += ": the lanes' speed-up " + Fmt("%.2fx", scalar.seconds / lanes.seconds);
  }
  return text;
}

// The Monte Carlo rows of the targets table: the cost per simulation at the defaults (sim.lanes=auto) against
// the RK4 limit, the 10,000 samples, the Sobol study and the robust design on 2 threads, each with one run at a
// time beside it.
void MonteCarloTargets(const ReportInput& in, const ScenarioResult* s1, Table& targets) {
  const int controllers = MonteCarloControllers();
  const std::string crosscheck_sims = std::to_string(montecarlo::McOptions().crosscheck * controllers);
  const CommandThroughput* c = FindCommand(in.montecarlo, "", 1);
  const Point* rk4 = s1 ? FindPoint(*s1, Family::kRk4, 1) : nullptr;
  std::string text = "not measured in this run";
  double ratio_wall = NAN, ratio_cpu = NAN;
  if (c && rk4) {
    const double wall = PerSimulation(c->seconds, c->runs, controllers);
    const double cpu = PerSimulation(c->cpu_seconds, c->runs, controllers);
    ratio_wall = wall / rk4->wall_s.median;
    ratio_cpu = cpu / rk4->cpu_s.median;
    text = "`" + c->command + "` (" + DefaultMethodText() + ", sim.lanes=auto: " + std::to_string(in.lanes) +
           " lanes, " + in.lanes_isa + "): " + Ms(wall) + " [" + Ms(cpu) + "] per simulation (" +
           std::to_string(c->runs * controllers) + " simulations: " + std::to_string(c->runs) +
           " runs x pid and aismc; the whole process is charged to them, the cross-check's " + crosscheck_sims +
           " CVODE simulations and the noise's generation included); " + FamilyLegend(Family::kRk4) +
           ", m=1 (one step per sample, the noise replayed) on sampled Case 1 in this run " + Ms(rk4->wall_s.median) +
           " [" + Ms(rk4->cpu_s.median) + "]: **ratio " + Ratio(wall, rk4->wall_s.median) + " [" +
           Ratio(cpu, rk4->cpu_s.median) + "]**";
    const CommandThroughput& s = in.montecarlo_scalar;
    if (s.ok)
      text += ". One run at a time (`--sim.lanes=1`): " + Ms(PerSimulation(s.seconds, s.runs, controllers)) + " [" +
              Ms(PerSimulation(s.cpu_seconds, s.runs, controllers)) + "], ratio " +
              Ratio(PerSimulation(s.seconds, s.runs, controllers), rk4->wall_s.median) + " [" +
              Ratio(PerSimulation(s.cpu_seconds, s.runs, controllers), rk4->cpu_s.median) + "]";
  } else if (!in.montecarlo_note.empty()) {
    text = in.montecarlo_note;
  }
  targets.Row({"Monte Carlo at the defaults, 300 runs of Case 1 on 1 thread: at most 1.0x the scalar RK4 limit "
               "(one step per sample) per simulation (aim: 0.5x)",
               text, Verdict(ratio_wall, ratio_cpu, 1.0, Bound::kAtMost)});
  const std::string note = in.montecarlo_note.empty() ? "not measured in this run" : in.montecarlo_note;
  auto row = [&](const std::string& what, const CommandThroughput& lanes, const CommandThroughput& scalar,
                 double limit) {
    targets.Row({what, lanes.ok || !lanes.message.empty() ? WallWithScalar(lanes, scalar) : note,
                 lanes.ok ? Verdict(lanes.seconds, limit, Bound::kUnder) : "n/a"});
  };
  row("10,000 samples x " + std::to_string(controllers) + " controllers of Case 1 at the defaults: under 10 s on 2 "
      "threads",
      in.montecarlo_large, in.montecarlo_large_scalar, 10);
  row("The Sobol study of reports/robustness (8 inputs, N = 1024: 10,240 runs x " + std::to_string(controllers) +
          " controllers): under 25 s on 2 threads",
      in.sobol, in.sobol_scalar, 25);
  row("A robust design (`reports/optimisation/aismc_robust.ini`: 64 uncertain samples x 2 cases per evaluation): "
      "under 30 s on 2 threads",
      in.robust, in.robust_scalar, 30);
}

std::string MonteCarloSection(const ReportInput& in) {
  std::ostringstream md;
  md << "## Monte Carlo throughput at 1 and 2 threads\n\n";
  bool any = false;
  for (const auto& c : in.montecarlo) any = any || c.ok;
  if (!any) {
    md << in.montecarlo_note;
    if (!in.montecarlo.empty()) md << " (it could not be run here: " << in.montecarlo.front().message << ")";
    md << ".\n\n";
    return md.str();
  }
  const int controllers = MonteCarloControllers();
  md << "The `tra montecarlo` command, as built with this benchmark, on `" << in.montecarlo.front().study
     << "` (the paper's Case 1 with its sensor noise; no uncertain inputs, so the samples differ by their noise "
        "seed; both default controllers pid and aismc on every sample, so a run is "
     << controllers << " simulations), every other setting at the command's default: " << MonteCarloDefaults()
     << "; statistics only (`--no-report`), as a separate process (the median wall time of three repeats). For "
        "comparison CVODE Adams (`--sim.method=adams`, the integrator of `tra simulate` and `tra reproduce`; no "
        "cross-check then). The cross-check's cost does not grow with the runs: it is a larger share of a short "
        "study. Per simulation: the process's CPU time (all threads) over runs x "
     << controllers << ". The speed-up is the method's runs per second against its own on 1 thread:\n\n";
  Table ct({"method", "command", "threads", "runs", "wall time", "runs per second", "speed-up 1 -> 2 threads",
            "CPU time", "CPU per simulation", "CPUs obtained (CPU / wall)"});
  std::map<std::string, double> base;  // by method: runs per second on 1 thread
  auto row = [&](const CommandThroughput& c) {
    if (!c.ok) {
      ct.Row({MethodLabel(c), "`" + c.command + "`", std::to_string(c.threads), std::to_string(c.runs),
              "failed: " + c.message, "-", "-", "-", "-", "-"});
      return;
    }
    const double rate = c.seconds > 0 ? c.runs / c.seconds : 0;
    if (c.threads == 1 && c.runs < in.montecarlo_large.runs) base[c.method] = rate;
    const auto b = base.find(c.method);
    ct.Row({MethodLabel(c), "`" + c.command + "`", std::to_string(c.threads), std::to_string(c.runs),
            Fmt("%.2f s", c.seconds), Fmt("%.1f", rate),
            c.threads == 1 ? "1 (base)" : (b != base.end() && b->second > 0 ? Fmt("%.2f", rate / b->second) : "-"),
            Fmt("%.2f s", c.cpu_seconds), Ms(PerSimulation(c.cpu_seconds, c.runs, controllers)),
            Fmt("%.2f", c.seconds > 0 ? c.cpu_seconds / c.seconds : 0)});
  };
  for (const auto& c : in.montecarlo) row(c);
  if (in.montecarlo_large.ok || !in.montecarlo_large.message.empty()) row(in.montecarlo_large);
  md << ct.Markdown();
  if (in.montecarlo_large.ok)
    md << "The last line is the study of the targets table, 10,000 samples x " << controllers
       << " controllers on 2 threads, run once (its speed-up is against the 1-thread line of the same method).\n\n";
  return md.str();
}
}  // namespace

MachineInfo CollectMachineInfo() {
  MachineInfo m;
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = Trim(line.substr(0, colon)), value = Trim(line.substr(colon + 1));
    if (key == "processor") ++m.logical_cpus;
    if (key == "model name" && m.cpu.empty()) m.cpu = value;
    if (key == "cpu MHz" && m.mhz.empty()) m.mhz = value;
    if (key == "cache size" && m.cache.empty()) m.cache = value;
  }
  utsname u;
  if (uname(&u) == 0) m.kernel = std::string(u.sysname) + " " + u.release + " " + u.machine;
  m.loadavg_start = ReadLoadavg();
  m.compiler = TRA_BENCH_COMPILER;
  m.flags = Trim(TRA_BENCH_CXX_FLAGS);
  m.build_type = TRA_BENCH_BUILD_TYPE;
  m.sundials = SUNDIALS_VERSION;
  m.boost = BOOST_LIB_VERSION;
  const std::time_t now = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  m.date = buf;
  return m;
}

void WriteReport(const std::string& dir, const ReportInput& in) {
  MakeDir(dir);
  MakeDir(dir + "/data");
  MakeDir(dir + "/figures");
  const auto& rs = in.results;

  // Data and figures.
  bool figures_ok = true;
  std::string figure_error;
  try {
    plot::CheckGnuplot();
  } catch (const std::exception& e) {
    figures_ok = false;
    figure_error = e.what();
  }
  if (!in.tolerance.points.empty())
    WriteFileAtomically(dir + "/data/default_tolerance.csv", ToleranceCsv(in.tolerance));
  for (const auto& r : rs) {
    WriteFileAtomically(dir + "/data/work_precision_" + r.scenario.id + ".csv", Csv(r));
    if (figures_ok) {
      for (const bool cpu : {false, true}) {
        const std::string base = dir + "/figures/wp_" + r.scenario.id + (cpu ? "_cpu" : "");
        plot::RunGnuplot(FigureScript(r, base + ".png.tmp", base + ".svg.tmp", cpu));
        for (const char* ext : {".png", ".svg"})
          if (std::rename((base + ext + ".tmp").c_str(), (base + ext).c_str()) != 0)
            throw std::runtime_error("cannot rename the figure " + base + ext);
      }
    }
  }

  const MachineInfo& m = in.machine;
  const SweepOptions& o = in.sweep;
  std::ostringstream md;
  md << "# Performance of the simulation core\n\n";
  md << "A work-precision benchmark of the simulation core (`src/sim`: CVODE, and the explicit "
        "`sim.method=dopri5`) against baselines written in the benchmark, the effect of the changes made to the "
        "core, and where its time goes.\n\n";
  md << "**Generated** by `" << in.command << "` (" << m.date << ", " << Fmt("%.0f", in.seconds)
     << " s); do not edit: run the command again. The program is `tests/bench/` (`tra_bench --help`); "
        "[`experiments.md`](experiments.md) holds hand-written one-off measurements of changes that are not in the "
        "code.";
  if (o.quick) md << " **Quick mode: a short t_end and few settings, a smoke test; the numbers mean nothing.**";
  md << "\n\n";

  // ---- targets
  md << "## The performance targets of the simulation core\n\n";
  const ScenarioResult* s1 = FindScenario(rs, "case1_sampled");
  const ScenarioResult* c1 = FindScenario(rs, "case1_continuous");
  Table targets({"target", "measured (wall-time medians; CPU-time medians in brackets)", "met?"});
  double ratio_wall = NAN, ratio_cpu = NAN;
  if (s1) {
    const CostAtAccuracy cv = CostAt(s1->points, Family::kCvodeAdamsExact, 1e-6);
    const CostAtAccuracy cv_cpu = CostAt(s1->points, Family::kCvodeAdamsExact, 1e-6, true);
    const Fastest base = FastestBaseline(*s1, 1e-6, false);
    const Fastest base_cpu = FastestBaseline(*s1, 1e-6, true);
    const CostAtAccuracy rs_ = CostAt(s1->points, Family::kCvodeAdamsRestart, 1e-6);
    const CostAtAccuracy rs_cpu = CostAt(s1->points, Family::kCvodeAdamsRestart, 1e-6, true);
    ratio_wall = cv.seconds / base.cost.seconds;
    ratio_cpu = cv_cpu.seconds / base_cpu.cost.seconds;
    std::string text = "CVODE (Adams, hold=exact, the default) " + Ms(cv.seconds) + " [" + Ms(cv_cpu.seconds) +
                       "] (" + cv.how + "); fastest baseline " + FamilyLegend(base.family) + " " +
                       Ms(base.cost.seconds) + " [" + Ms(base_cpu.cost.seconds) + "] (" + base.cost.how +
                       "): **ratio " + Ratio(cv.seconds, base.cost.seconds) + " [" +
                       Ratio(cv_cpu.seconds, base_cpu.cost.seconds) + "]**. For comparison hold=restart " +
                       Ms(rs_.seconds) + " [" + Ms(rs_cpu.seconds) + "]: ratio " +
                       Ratio(rs_.seconds, base.cost.seconds) + " [" + Ratio(rs_cpu.seconds, base_cpu.cost.seconds) +
                       "].";
    const CostAtAccuracy dp = CostAt(s1->points, Family::kSimDopri5, 1e-6);
    const CostAtAccuracy dp_cpu = CostAt(s1->points, Family::kSimDopri5, 1e-6, true);
    if (std::isfinite(dp.seconds))
      text += " And " + std::string(FamilyLegend(Family::kSimDopri5)) + " " + Ms(dp.seconds) + " [" +
              Ms(dp_cpu.seconds) + "] (" + dp.how + "): ratio " + Ratio(dp.seconds, base.cost.seconds) + " [" +
              Ratio(dp_cpu.seconds, base_cpu.cost.seconds) + "].";
    targets.Row({"Sampled Case 1 at 1e-6 rad: CVODE at most 5x the fastest baseline at the same accuracy", text,
                 Verdict(ratio_wall, ratio_cpu, 5, Bound::kAtMost)});
  }
  if (c1) {
    const CostAtAccuracy cv = CostAt(c1->points, Family::kCvodeAdamsExact, 1e-9);
    const CostAtAccuracy cv_cpu = CostAt(c1->points, Family::kCvodeAdamsExact, 1e-9, true);
    const CostAtAccuracy dp = CostAt(c1->points, Family::kSimDopri5, 1e-9);
    const CostAtAccuracy dp_cpu = CostAt(c1->points, Family::kSimDopri5, 1e-9, true);
    const Fastest base = FastestBaseline(*c1, 1e-9, false);
    const Fastest base_cpu = FastestBaseline(*c1, 1e-9, true);
    // The target is CVODE's (the "met?" column); tra dopri5 for comparison.
    targets.Row({"Continuous Case 1 at 1e-9 rad: under 2 ms per simulation",
                 "**CVODE (Adams, the default) " + Ms(cv.seconds) + " [" + Ms(cv_cpu.seconds) + "]** (" + cv.how +
                     "). For comparison " + FamilyLegend(Family::kSimDopri5) + " " + Ms(dp.seconds) + " [" +
                     Ms(dp_cpu.seconds) + "] (" + dp.how + "); fastest baseline " + FamilyLegend(base.family) + " " +
                     Ms(base.cost.seconds) + " [" + Ms(base_cpu.cost.seconds) + "] (" + base.cost.how + ")",
                 Verdict(cv.seconds, cv_cpu.seconds, 2e-3, Bound::kUnder)});
  }
  {
    std::string text, met = "n/a";
    const MemoryResult* ms[2][2] = {{nullptr, nullptr}, {nullptr, nullptr}};
    for (const auto& mr : in.memory) {
      const int mode = mr.continuous ? 1 : 0;
      if (!ms[mode][0] || mr.t_end < ms[mode][0]->t_end) {
        ms[mode][1] = ms[mode][0] ? ms[mode][0] : ms[mode][1];
        ms[mode][0] = &mr;
      } else {
        ms[mode][1] = &mr;
      }
    }
    bool all = true, any = false;
    for (int mode = 0; mode < 2; ++mode) {
      if (!ms[mode][0] || !ms[mode][1] || !ms[mode][0]->ok || !ms[mode][1]->ok || ms[mode][0]->heap_calls < 0) continue;
      any = true;
      const MemoryResult& a = *ms[mode][0];
      const MemoryResult& b = *ms[mode][1];
      // The event list of the result grows by doubling: more events (a longer
      // run) may add an allocation per doubling, nothing per step.
      auto growths = [](long n) { return n == 0 ? 0L : 1L + static_cast<long>(std::ceil(std::log2(static_cast<double>(n)))); };
      const bool same = b.heap_calls - a.heap_calls <= growths(b.events) - growths(a.events) &&
                        (a.heap_calls == b.heap_calls ? a.heap_peak == b.heap_peak : true);
      all = all && same;
      text += std::string(mode ? "continuous" : "sampled") + ": t_end " + Fmt("%g", a.t_end) + " s vs " +
              Fmt("%g", b.t_end) + " s: " + std::to_string(a.heap_calls) + " vs " + std::to_string(b.heap_calls) +
              " heap allocations, peak heap +" + std::to_string(a.heap_peak) + " vs +" +
              std::to_string(b.heap_peak) + " bytes, peak RSS " + std::to_string(a.rss_kb) + " vs " +
              std::to_string(b.rss_kb) + " kB (" + std::to_string(a.events) + " vs " + std::to_string(b.events) +
              " mass events). ";
    }
    if (any) met = all ? "yes" : "**no**";
    if (!any) text = "not measured in this build (sanitizer builds own malloc)";
    targets.Row({"A metrics-only run allocates nothing per step; memory independent of t_end", text, met});
  }
  MonteCarloTargets(in, s1, targets);
  targets.Row({"Where the time goes", "[profile below](#where-the-time-goes-callgrind)", "-"});
  md << targets.Markdown();
  md << "Times are medians over repeated runs on a 2-core machine that may be shared (see below); the CPU-time medians "
        "(`CLOCK_THREAD_CPUTIME_ID`) leave out the time the benchmark thread was preempted by other programs and are "
        "the steadier figure. \"At 1e-6 rad\" is the cheapest cost at which a method's work-precision curve reaches "
        "that error, interpolated log-log between the two settings that bracket it, or a measured point when even the "
        "loosest setting is more accurate (then the method cannot be made cheaper: CVODE's loosest runs take one step "
        "per sample, RK4 with m = 1 is one step per sample).\n\n";

  // ---- summary of findings (computed)
  if (s1 && c1) {
    const double n1 = static_cast<double>(s1->scenario.params.GridIntervals());
    const Point* adams4 = FindPoint(*s1, Family::kCvodeAdamsExact, 1e-4);
    const Point* rk4 = FindPoint(*s1, Family::kRk4, 1);
    const ProfileResult* prof_adams4 = FindProfile(in.profiles, false, Family::kCvodeAdamsExact, 1e-4);
    const ProfileResult* prof_rk4 = FindProfile(in.profiles, false, Family::kRk4, 1);
    if (adams4 && rk4) {
      md << "In short: in sampled mode CVODE cannot take fewer than one step per 1 ms sample (its state must be exact "
            "at each sample instant before the next command is known), and that floor remains; at rtol 1e-4 it takes "
         << Fmt("%.2f", static_cast<double>(adams4->work.steps) / n1) << " steps per sample and is already accurate to "
         << Err(adams4->error) << " rad, at " << Fmt("%.2f", adams4->cpu_s.median * 1e6 / n1)
         << " us of CPU per sample, while classical RK4 with one step per sample is accurate to " << Err(rk4->error)
         << " rad at " << Fmt("%.2f", rk4->cpu_s.median * 1e6 / n1) << " us per sample. ";
      if (prof_adams4) {
        const ProfileResult& a = *prof_adams4;
        md << "There CVODE executes " << Count(a.total) << " instructions per simulation";
        if (prof_rk4) md << ", " << Ratio(a.total, prof_rk4->total) << " RK4's " << Count(prof_rk4->total);
        md << " (profile below); the RHS is " << Pct(a.rhs, a.total) << " of them, CVode() without the RHS, the "
           << "root functions and the interpolation " << Pct(a.cvode_step, a.total) << ". The vector operations are "
           << Pct(a.nvector, a.total) << ", of which " << Pct(a.nvector_kernels, a.total)
           << " in the project's kernels, compiled with it (`src/sim/cvode/serial_ops`: bit-identical results, the fused "
              "operations enabled, the error weights from one loop; the instruction counts before and after are in "
              "[experiments.md](experiments.md)), the rest in the library's generic `N_V*` dispatch. ";
      } else {
        md << "Where CVODE's instructions go is profiled below (not in this run); its vector operations are the "
              "project's kernels, compiled with it (`src/sim/cvode/serial_ops`: bit-identical results, "
              "the fused operations enabled, the error weights from one loop; the instruction counts before and after "
              "are in [experiments.md](experiments.md)). ";
      }
      md << "What remains of CVODE's cost is its own step logic (prediction, corrector, error test, step and order "
            "selection, root checks) in Debian's libsundials " << m.sundials
         << ", which is built without optimisation and which the project cannot recompile (it uses the packaged "
            "library).";
    }
    // The simulator's explicit integrator, from its measured points.
    long lo_steps = -1, hi_steps = -1;
    double max_err = 0, rhs_per_step_lo = INFINITY, rhs_per_step_hi = 0;
    std::string lo_tol, hi_tol;
    for (const auto& p : s1->points) {
      if (p.method.family != Family::kSimDopri5) continue;
      if (lo_steps < 0 || p.work.steps < lo_steps) lo_steps = p.work.steps;
      if (hi_steps < 0 || p.work.steps > hi_steps) hi_steps = p.work.steps;
      max_err = std::fmax(max_err, p.error);
      if (p.work.steps > 0) {
        const double r = static_cast<double>(p.work.rhs_evals) / static_cast<double>(p.work.steps);
        rhs_per_step_lo = std::fmin(rhs_per_step_lo, r);
        rhs_per_step_hi = std::fmax(rhs_per_step_hi, r);
      }
      if (lo_tol.empty()) lo_tol = p.method.SettingText();
      hi_tol = p.method.SettingText();
    }
    const Point* dp_def = FindPoint(*s1, Family::kSimDopri5, DefaultRtol());
    const Point* adams_def = FindPoint(*s1, Family::kCvodeAdamsExact, DefaultRtol());
    if (lo_steps >= 0 && dp_def) {
      auto range = [](const std::string& a, const std::string& b) { return a == b ? a : a + " - " + b; };
      md << (adams4 && rk4 ? "\n\n" : "In short: ")
         << "`sim.method=dopri5` (the simulator's explicit Dormand-Prince 5(4), `src/sim/dopri5`; *tra dopri5* in "
            "the tables and figures) is compiled with the project on a fixed-size state (Boost.Odeint's stepper, "
            "no SUNDIALS, the simulator's field and root functions compiled into it; in sampled mode sin and cos "
            "of the stage angles from a Taylor expansion about an angle whose values are libm's, "
            "`src/sim/near_angle.hpp`): in sampled Case 1 it takes "
         << range(Fmt("%.2f", lo_steps / n1), Fmt("%.2f", hi_steps / n1)) << " steps per sample ("
         << range(Fmt("%.2f", rhs_per_step_lo), Fmt("%.2f", rhs_per_step_hi)) << " RHS evaluations per step) over rtol "
         << lo_tol << " ... " << hi_tol << ", with errors of at most " << Err(max_err) << " rad, at "
         << Ms(dp_def->cpu_s.median) << " of CPU";
      const ProfileResult* prof_dp = FindProfile(in.profiles, false, Family::kSimDopri5, DefaultRtol());
      if (prof_dp) md << " (" << Count(prof_dp->total) << " instructions)";
      md << " per simulation at the default tolerance";
      if (rk4) md << ", " << Ratio(dp_def->cpu_s.median, rk4->cpu_s.median) << " the RK4 baseline with one step per sample";
      if (adams_def) md << " (CVODE Adams at the default tolerance: " << Ms(adams_def->cpu_s.median) << ")";
      md << ". ";
      const CostAtAccuracy dc = CostAt(c1->points, Family::kSimDopri5, 1e-9, true);
      const CostAtAccuracy cc = CostAt(c1->points, Family::kCvodeAdamsExact, 1e-9, true);
      auto reach = [](const CostAtAccuracy& c) {
        return std::isfinite(c.seconds) ? "at " + Ms(c.seconds) + " of CPU (" + c.how + ")"
                                        : std::string("not at any tolerance measured");
      };
      md << "In continuous Case 1 it reaches 1e-9 rad " << reach(dc) << "; CVODE Adams " << reach(cc) << ".";
    }
    if ((adams4 && rk4) || (lo_steps >= 0 && dp_def)) md << "\n\n";
  }

  // ---- default tolerances
  if (!in.tolerance.points.empty()) md << ToleranceSection(in.tolerance);

  // ---- machine
  md << "## Machine and build\n\n";
  Table mt({"", ""});
  mt.Row({"CPU", m.cpu + " (" + std::to_string(m.logical_cpus) + " logical CPUs, " + m.mhz + " MHz, cache " +
                     m.cache + "; from /proc/cpuinfo)"});
  mt.Row({"Kernel", m.kernel});
  mt.Row({"Load average at start / end", "`" + m.loadavg_start + "` / `" + m.loadavg_end + "`"});
  mt.Row({"Compiler", m.compiler});
  mt.Row({"Build", std::string("CMAKE_BUILD_TYPE=") + m.build_type + ", flags `" + m.flags +
                       "` (plus the project's `-Wall -Wextra -Wpedantic`)"});
  mt.Row({"SUNDIALS", m.sundials + " (Debian's packaged libsundials-cvode, serial N_Vector, real = double)"});
  mt.Row({"Boost (odeint)", m.boost});
  md << mt.Markdown();
  md << "The machine may be shared with other programs (the load average above counts runnable processes, the "
        "benchmark's own included, on 2 CPUs). Every time is the median of many runs, the runs of one point are spread over "
        << o.rounds << " rounds through the whole sweep so that a burst of load falls on many points, and both wall "
                       "and CPU time are recorded; the instruction counts of the profile do not depend on load.\n\n";

  // ---- method
  md << "## What is measured\n\n";
  md << "- **Scenarios**: the paper's Case 1 (constant reference -5 deg) and Case 2 (cosine reference), AISMC, t_end "
     << Fmt("%g", o.t_end)
     << " s; *sampled*: 1 kHz, ZOH, angle noise 0.115 deg from seed 1, generated once and replayed identically to "
        "every method; *continuous*: `controller.sample_time=0`, no noise, a row every 1 ms.\n";
  md << "- **Error**: the maximum over the grid rows ("
     << (rs.empty() ? 0 : rs.front().scenario.params.GridIntervals() + 1) << ") of |phi - phi_ref|. **Reference**: DOP853 (8th order) "
        "with "
     << o.ref_substeps
     << " equal steps per grid interval and exact event location (`tests/support/reference_solver`, written "
        "from docs/model.md independently of `src/sim`). Checked against two other solutions below.\n";
  md << "- **CVODE** (`src/sim`, `Simulator::Run`, metrics only, one `Simulator` reused as a Monte Carlo worker "
        "does): Adams with hold=exact (the default), Adams with hold=restart (a `CVodeReInit` at every sample), BDF "
        "with hold=exact; rtol 1e-4 ... 1e-10 with atol = rtol x 1e-2 (the link of the defaults "
     << DefaultToleranceText() << ": the states are of order 0.1 - 1, so atol only matters near zero crossings). The serial N_Vector's "
        "operations are the project's compiled kernels (`src/sim/cvode/serial_ops`, fused operations on), the error "
        "weights one loop (`CVodeWFtolerances`).\n";
  md << "- **tra dopri5** (`sim.method=dopri5`, `src/sim/dopri5`): the simulator's explicit Dormand-Prince 5(4), "
        "a production method of the tool (not a baseline), run exactly as CVODE above (the same `Simulator`, "
        "hold=exact, the same tolerances); its counters are the simulator's (steps, RHS and root evaluations, "
        "restarts after events).\n";
  md << "- **Baselines** (in `tests/bench` and `tests/support`, the same model code for all three): classical "
        "**RK4** with m equal steps per grid interval; **DOP853** fixed step with m per interval; Boost.Odeint's "
        "**runge_kutta_dopri5** as a controlled stepper with dense output (max-norm error control, rtol as CVODE's, "
        "atol = rtol x 1e-2). All locate every discontinuity exactly: the mass transitions, and in continuous mode "
        "the kinks of the clamp and of sat(s), by bisection to the resolution of t (the fixed-step schemes "
        "re-integrate the shortened step, dopri5 bisects on its dense output), with the branch locked inside a step; "
        "in sampled mode the command is held (ZOH) and dopri5 restarts at every sample. Each run builds the same "
        "rows and metrics as the simulator's metrics-only run.\n";
  md << "- **Timing**: per point two untimed warm-up runs (the first gives the error and the counters), then at "
        "least "
     << o.min_runs << " runs and " << Fmt("%.1f", o.min_time)
     << " s of runs, spread over " << o.rounds
     << " rounds; the median (and quartiles) of the per-run wall time and thread CPU time.\n\n";

  // ---- references
  md << "## References agree far below the errors measured\n\n";
  Table rt({"scenario", "DOP853 " + std::to_string(o.ref_substeps) + " vs " + std::to_string(o.ref_check_substeps) +
                            " steps per interval",
            "DOP853 " + std::to_string(o.ref_substeps) + " vs CVODE BDF rtol " + Fmt("%.0e", o.ref_cvode_rtol),
            "events (the three)", "smallest CVODE error measured", "reference solve"});
  for (const auto& r : rs) {
    double min_cvode = INFINITY;
    for (const auto& p : r.points)
      if (IsCvode(p.method.family)) min_cvode = std::fmin(min_cvode, p.error);
    rt.Row({r.scenario.id, Err(r.agree_dop853) + " rad", Err(r.agree_cvode) + " rad",
            std::to_string(r.ref_events) + ", " + std::to_string(r.check_ref_events) + ", " +
                std::to_string(r.cvode_ref_events),
            Err(min_cvode) + " rad", Fmt("%.2f", r.ref_seconds) + " s"});
  }
  md << rt.Markdown();
  {
    double agree_dop = 0, agree_bdf = 0, min_cvode = INFINITY;
    for (const auto& r : rs) {
      agree_dop = std::fmax(agree_dop, r.agree_dop853);
      agree_bdf = std::fmax(agree_bdf, r.agree_cvode);
      for (const auto& p : r.points)
        if (IsCvode(p.method.family)) min_cvode = std::fmin(min_cvode, p.error);
    }
    md << "The two DOP853 solutions differ at the level of roundoff; CVODE BDF at a tight tolerance (a different "
          "method and code, sharing nothing with the reference but docs/model.md) agrees to the value in the table. The "
          "smallest CVODE error measured anywhere ("
       << Err(min_cvode) << " rad) is " << Fmt("%.0f", min_cvode / agree_dop)
       << "x the largest disagreement of the two DOP853 solutions and " << Fmt("%.0f", min_cvode / agree_bdf)
       << "x that of DOP853 and CVODE BDF; the errors that decide the targets (1e-6 and 1e-9 rad) are far above "
          "both. Errors near 1e-15 (the high-accuracy baselines, tra dopri5 in sampled mode) are at the "
          "roundoff level of the reference and only mean \"exact to roundoff\".\n\n";
  }

  // ---- figures
  md << "## Work-precision diagrams\n\n";
  md << "Error against median wall time per simulation, log-log, one curve per method; the labels at the two "
        "ends of each curve are its loosest and tightest settings (rtol, or m steps per interval), the points "
        "between them the settings in order. SVG versions beside the PNGs, and the same diagrams against "
        "CPU time, which the load of the machine distorts less (a run of 10 ms is preempted more often than one "
        "of 1 ms, so wall time penalises the slower methods).";
  if (!figures_ok) md << " **The figures were not drawn: " << figure_error << "**";
  md << "\n\n";
  for (const auto& r : rs) {
    md << "### " << r.scenario.title << "\n\n";
    if (figures_ok)
      md << "![" << r.scenario.id << "](figures/wp_" << r.scenario.id << ".png)\n([SVG](figures/wp_"
         << r.scenario.id << ".svg); the same against CPU time: [PNG](figures/wp_" << r.scenario.id
         << "_cpu.png), [SVG](figures/wp_" << r.scenario.id << "_cpu.svg); [data](data/work_precision_"
         << r.scenario.id << ".csv))\n\n";
  }

  // ---- default tolerance table
  md << "## At the default tolerance (" << DefaultToleranceText() << ")\n\n";
  Table dt({"scenario", "method", "wall median", "CPU median", "steps", "RHS evals", "root evals", "restarts",
            "max error [rad]"});
  for (const auto& r : rs)
    for (Family f : {Family::kCvodeAdamsExact, Family::kCvodeAdamsRestart, Family::kCvodeBdfExact,
                     Family::kSimDopri5}) {
      const Point* p = FindPoint(r, f, DefaultRtol());
      if (!p) continue;
      dt.Row({r.scenario.id, FamilyLegend(f), Ms(p->wall_s.median), Ms(p->cpu_s.median), std::to_string(p->work.steps),
              std::to_string(p->work.rhs_evals), std::to_string(p->work.root_evals), std::to_string(p->work.restarts),
              Err(p->error)});
    }
  md << dt.Markdown();
  md << "Restarts: `CVodeReInit` calls, for tra dopri5 its restarts (sampled hold=exact restarts only at mass "
        "events and when the held part q of phi grows past 0.5 rad or 5 rad/s; hold=restart at every sample). Root "
        "evals: evaluations of the root functions (all slots at once).\n\n";

  // ---- changes
  md << "## Changes to the core and their measured effect\n\n";
  md << "### Sampled mode: the held command integrated exactly (sim.hold=exact) instead of a restart at every sample\n\n";
  Table ht({"scenario", "accuracy / tolerance", "hold=exact", "hold=restart", "speed-up (wall) [CPU]",
            "steps exact / restart"});
  for (const char* id : {"case1_sampled", "case2_sampled"}) {
    const ScenarioResult* r = FindScenario(rs, id);
    if (!r) continue;
    for (double target : {1e-6, 1e-8}) {
      const CostAtAccuracy e = CostAt(r->points, Family::kCvodeAdamsExact, target);
      const CostAtAccuracy x = CostAt(r->points, Family::kCvodeAdamsRestart, target);
      const CostAtAccuracy ec = CostAt(r->points, Family::kCvodeAdamsExact, target, true);
      const CostAtAccuracy xc = CostAt(r->points, Family::kCvodeAdamsRestart, target, true);
      ht.Row({id, "error " + Err(target) + " rad", Ms(e.seconds), Ms(x.seconds),
              Ratio(x.seconds, e.seconds) + " [" + Ratio(xc.seconds, ec.seconds) + "]", "-"});
    }
    const Point* e = FindPoint(*r, Family::kCvodeAdamsExact, DefaultRtol());
    const Point* x = FindPoint(*r, Family::kCvodeAdamsRestart, DefaultRtol());
    if (e && x)
      ht.Row({id, "rtol " + MethodSpec{Family::kCvodeAdamsExact, DefaultRtol()}.SettingText() + " (default)", Ms(e->wall_s.median) + ", error " + Err(e->error),
              Ms(x->wall_s.median) + ", error " + Err(x->error),
              Ratio(x->wall_s.median, e->wall_s.median) + " [" + Ratio(x->cpu_s.median, e->cpu_s.median) + "]",
              std::to_string(e->work.steps) + " / " + std::to_string(x->work.steps)});
  }
  md << ht.Markdown();
  {
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {0, 0};
    for (const char* id : {"case1_sampled", "case2_sampled"}) {
      const ScenarioResult* r = FindScenario(rs, id);
      if (!r) continue;
      const double n = static_cast<double>(r->scenario.params.GridIntervals());
      for (const auto& p : r->points) {
        const int i = p.method.family == Family::kCvodeAdamsExact ? 0 : (p.method.family == Family::kCvodeAdamsRestart ? 1 : -1);
        if (i < 0) continue;
        lo[i] = std::fmin(lo[i], p.work.steps / n);
        hi[i] = std::fmax(hi[i], p.work.steps / n);
      }
    }
    md << "A restart puts CVODE back to order 1 with a freshly estimated first step, so hold=restart takes "
       << Fmt("%.1f", lo[1]) << " - " << Fmt("%.1f", hi[1]) << " steps per sample over rtol 1e-4 ... 1e-10 where "
       << "hold=exact takes " << Fmt("%.1f", lo[0]) << " - " << Fmt("%.1f", hi[0])
       << "; hold=exact is also more accurate at equal tolerance, because the command's part of phi is exact.\n\n";
  }
  if (c1) {
    md << "### Continuous mode: grid rows from CVODE's interpolant, one step at a time (CV_ONE_STEP + CVodeGetDky)\n\n";
    const Point* p9 = FindPoint(*c1, Family::kCvodeAdamsExact, 1e-9);
    md << "Measured when the change was made, with a simple loop: Case 1 continuous at rtol 1e-9, 4.5 ms before, 3.5 ms after. ";
    if (p9)
      md << "Re-measured here (after, atol = 1e-11): " << Ms(p9->wall_s.median) << " wall, " << Ms(p9->cpu_s.median) << " CPU (" << p9->work.steps << " steps, "
         << p9->work.root_evals << " root evaluations, error " << Err(p9->error) << " rad). ";
    md << "The code before the change is no longer in the tree; its instruction counts against the current code "
          "on the same inputs are in [experiments.md](experiments.md) (measured once). Step counts at one tolerance "
          "move by tens of per cent with any change of the step sequence (even atol = 1e-11 written as 1e-9 x 1e-2), "
          "so compare at equal accuracy on the diagram.\n\n";
  }

  // ---- profile
  md << "## Where the time goes (callgrind)\n\n";
  bool any_profile = false;
  for (const auto& p : in.profiles) any_profile = any_profile || p.ok;
  if (!any_profile) {
    std::string why;
    for (const auto& p : in.profiles)
      if (!p.ok) {
        why = p.message;
        break;
      }
    md << "Not measured in this run" << (why.empty() ? "" : ": " + why) << ".\n\n";
  } else {
    md << "Instruction counts (Ir) of `valgrind --tool=callgrind`, collected only inside the simulation calls, "
          "after a warm-up run, divided by the number of runs: repeatable, independent of the load. The parts "
          "add up to the total (sampled runs include the simulator's own loop: controller, noise replay, rows, "
          "metrics). CVODE's configurations are split into parts; tra dopri5 (`Simulator::Run`, as CVODE's) and the "
          "baselines (the benchmark's whole run) have their total only.\n\n";
    Table pt({"configuration", "Ir / simulation", "Ir / step", "RHS", "root functions", "CVodeGetDky",
              "CVodeReInit", "rest of CVode()", "other SUNDIALS calls", "simulator loop, rows, metrics",
              "of which vector ops (compiled kernels)", "pow()"});
    for (const auto& p : in.profiles) {
      if (!p.ok) continue;
      const std::string name = std::string("Case ") + std::to_string(p.config.case_number) +
                               (p.config.continuous ? " continuous, " : " sampled, ") +
                               FamilyLegend(p.config.method.family) + ", " + p.config.method.SettingText();
      const double per_step = p.work.steps > 0 ? p.total / static_cast<double>(p.work.steps) : 0;
      if (!IsCvode(p.config.method.family)) {
        pt.Row({name, Count(p.total), Count(per_step), "-", "-", "-", "-", "-", "-", "-", "-", "-"});
        continue;
      }
      pt.Row({name, Count(p.total), Count(per_step), Pct(p.rhs, p.total), Pct(p.roots, p.total),
              Pct(p.interpolation, p.total), Pct(p.reinit, p.total), Pct(p.cvode_step, p.total),
              Pct(p.cvode_other, p.total), Pct(p.simulator, p.total),
              Pct(p.nvector, p.total) + " (" + Pct(p.nvector_kernels, p.total) + ")", Pct(p.pow_calls, p.total)});
    }
    md << pt.Markdown();
    md << "Columns: **RHS** the right-hand side function with its sin/cos; **root functions** the mass (and in "
          "continuous mode clamp and sat) root functions, evaluated by CVODE's root finder once per step; "
          "**CVodeGetDky** interpolation: the grid rows in continuous mode, and in sampled mode the value at the "
          "stop time that CVODE interpolates when a step ends on it; **CVodeReInit** the restart call itself (the "
          "real cost of a restart is the order-1 start and the first-step estimate that follow, inside CVode()); "
          "**rest of CVode()** the integrator: prediction, the fixed-point/Newton corrector, error test, step and "
          "order selection, error weights, Nordsieck rescaling, root-finding logic; **other SUNDIALS calls** stop "
          "time, root info, statistics, tolerances; **simulator loop** everything else in `Simulator::Run`. "
          "Informative, not part of the sum: the self cost of the vector operations, inside rest of CVode() and "
          "CVodeGetDky: SUNDIALS' generic `N_V*` functions (in Debian's unoptimised library: a call through the "
          "vector's table of operations) and, in brackets, the project's compiled kernels of `src/sim/cvode/serial_ops` "
          "that the table now points to (a loop over 4 or 7 numbers, fused operations enabled); and the pow() calls "
          "of the step-size selection. What is left of rest of CVode() is CVODE's own step logic, in the library "
          "built without optimisation, which the project takes from Debian's package and cannot recompile.\n\n";
    // exported parts of CVODE, per step
    {
      std::vector<const ProfileResult*> cv;
      for (const auto& p : in.profiles)
        if (p.ok && IsCvode(p.config.method.family) && !p.parts.empty()) cv.push_back(&p);
      if (!cv.empty()) {
        std::vector<std::string> head = {"inclusive Ir per step"};
        for (const ProfileResult* p : cv)
          head.push_back(std::string(p->config.continuous ? "cont. " : "sampled ") +
                         (p->config.method.family == Family::kCvodeAdamsRestart ? "restart " : "") +
                         p->config.method.SettingText());
        Table ct(head);
        for (size_t k = 0; k < cv.front()->parts.size(); ++k) {
          std::vector<std::string> row = {"`" + cv.front()->parts[k].first + "`"};
          for (const ProfileResult* p : cv)
            row.push_back(p->work.steps > 0 ? Count(p->parts[k].second / static_cast<double>(p->work.steps)) : "-");
          ct.Row(row);
        }
        std::vector<std::string> rhs_row = {"the RHS (for scale)"};
        for (const ProfileResult* p : cv)
          rhs_row.push_back(p->work.steps > 0 ? Count(p->rhs / static_cast<double>(p->work.steps)) : "-");
        ct.Row(rhs_row);
        md << "Inside CVode(): the exported SUNDIALS functions that can be named (Debian's library has no symbols "
              "for its static functions: cvStep, cvNls, cvRcheck*, ...), inclusive, per step; they overlap (a "
              "generic `N_V*` call includes the compiled kernel of `src/sim/cvode/serial_ops` it dispatches to; the "
              "corrector `SUNNonlinSolSolve` includes the RHS calls); `ErrorWeights` is the simulator's one-loop "
              "error-weight function (`src/sim/simulator.cpp`), which CVODE calls through `CVodeWFtolerances` in "
              "place of its own `cvEwtSet`:\n\n"
           << ct.Markdown();
      }
    }
    // restart cost per restart
    const ProfileResult* ex = nullptr;
    const ProfileResult* re = nullptr;
    for (const auto& p : in.profiles) {
      if (!p.ok || p.config.continuous || p.config.case_number != 1) continue;
      if (p.config.method.family == Family::kCvodeAdamsExact && p.config.method.setting == 1e-4) ex = &p;
      if (p.config.method.family == Family::kCvodeAdamsRestart && p.config.method.setting == 1e-4) re = &p;
    }
    if (ex && re && re->work.restarts > ex->work.restarts) {
      const double per = (re->total - ex->total) / static_cast<double>(re->work.restarts - ex->work.restarts);
      md << "**Cost of a restart** (sampled Case 1, rtol 1e-4): hold=restart executes " << Count(re->total)
         << " Ir per simulation against " << Count(ex->total) << " for hold=exact, "
         << Count(per) << " Ir per extra restart (" << Fmt("%.2f", static_cast<double>(re->work.steps) / re->work.restarts)
         << " steps and " << Fmt("%.2f", static_cast<double>(re->work.rhs_evals) / re->work.restarts)
         << " RHS evaluations per sample instead of "
         << Fmt("%.2f", static_cast<double>(ex->work.steps) / s1->scenario.params.GridIntervals()) << " and "
         << Fmt("%.2f", static_cast<double>(ex->work.rhs_evals) / s1->scenario.params.GridIntervals())
         << ").\n\n";
    }
  }

  md << "### Making the CVODE path faster\n\n";
  md << "Debian's libsundials is built without optimisation, so CVODE's vector arithmetic is now compiled with the "
        "project: `src/sim/cvode/serial_ops` replaces the serial N_Vector's table of operations (the fused and "
        "vector-array ones enabled) by kernels with the same arithmetic in the same order (bit-identical results, "
        "`tests/sim/cvode/serial_ops_test.cpp`), and the error weights come from one loop (`CVodeWFtolerances`). The "
        "steps and results are the same as before; the instruction counts before and after are in "
        "[experiments.md](experiments.md).";
  {
    const ProfileResult* a = FindProfile(in.profiles, false, Family::kCvodeAdamsExact, 1e-4);
    const ProfileResult* b = FindProfile(in.profiles, false, Family::kRk4, 1);
    const ProfileResult* c = FindProfile(in.profiles, true, Family::kCvodeAdamsExact, 1e-8);
    if (a && b)
      md << " Measured here: sampled Case 1 at rtol 1e-4 " << Count(a->total) << " Ir per simulation, "
         << Ratio(a->total, b->total) << " the RK4 baseline (" << Count(b->total) << ")";
    if (a && b && c) md << "; continuous Case 1 at rtol 1e-8 " << Count(c->total);
    if (a && b) md << ".";
  }
  md << " What the kernels cannot remove is CVODE's own step logic in the unoptimised library, and in sampled mode "
        "its floor of one step per sample. Other options measured once on an experimental copy of `src/sim` (a "
        "maximum order, rows from a Taylor polynomial per step, `CVodeSetInitStep`, and ARKODE's explicit RK "
        "instead of CVODE) are in [experiments.md](experiments.md). The explicit integrator is now a method of the "
        "tool, `sim.method=dopri5` (tra dopri5 above).\n\n";

  // ---- memory
  md << "## Memory of a metrics-only run\n\n";
  if (in.memory.empty()) {
    md << "Not measured in this run.\n\n";
  } else {
    Table mm({"mode", "t_end", "steps", "mass events", "heap allocations in the run", "peak heap above the start of the run",
              "heap kept after the run", "peak RSS of the process"});
    for (const auto& r : in.memory) {
      if (!r.ok) {
        mm.Row({r.continuous ? "continuous" : "sampled", Fmt("%g s", r.t_end), "-", "-", "failed: " + r.message, "-",
                "-", "-"});
        continue;
      }
      const bool counted = r.heap_calls >= 0;
      mm.Row({r.continuous ? "continuous" : "sampled", Fmt("%g s", r.t_end), std::to_string(r.steps),
              std::to_string(r.events), counted ? std::to_string(r.heap_calls) : "n/a", counted ? std::to_string(r.heap_peak) + " B" : "n/a",
              counted ? std::to_string(r.heap_retained) + " B" : "n/a", std::to_string(r.rss_kb) + " kB"});
    }
    md << mm.Markdown();
    md << "Each line is a fresh process (`tra_bench --memory-child`): Case 1 with the AISMC, `Simulator::Run` without "
          "an observer and with the noise generated inside, a warm-up run first (it creates the CVODE memory once "
          "per Simulator), then the measured run. Heap calls count every malloc, calloc, realloc and aligned "
          "allocation of the process, C++ and C (SUNDIALS) alike: the benchmark replaces glibc's malloc by "
          "counting wrappers (`tests/bench/heap_hook.cpp`). What a run allocates is the result's list of mass events "
          "(it grows by doubling, one allocation per doubling): nothing per step, and the same for a 10x longer run "
          "with the same events.\n\n";
  }

  if (!in.sensitivity.empty()) md << SensitivitySection(in.sensitivity);

  // ---- Monte Carlo
  md << MonteCarloSection(in);
  if (!in.throughput.empty()) {
    md << "The core's throughput, measured here without the command: Case 1 sampled, AISMC, metrics only, runs "
          "with seeds 1..N handed out by `tra::ParallelFor` (src/base/parallel.hpp), one `Simulator` per worker:\n\n";
    Table tt({"threads", "runs", "wall time", "runs per second", "speed-up", "CPU time (all threads)",
              "runs per CPU-second", "CPUs obtained (CPU / wall)"});
    const double base = in.throughput.front().runs_per_second();
    for (const auto& t : in.throughput)
      tt.Row({std::to_string(t.threads), std::to_string(t.runs), Fmt("%.2f s", t.seconds),
              Fmt("%.1f", t.runs_per_second()), Fmt("%.2f", base > 0 ? t.runs_per_second() / base : 0),
              Fmt("%.2f s", t.cpu_seconds), Fmt("%.1f", t.runs_per_cpu_second()),
              Fmt("%.2f", t.seconds > 0 ? t.cpu_seconds / t.seconds : 0)});
    md << tt.Markdown();
    md << "The runs use the default tolerances (" << DefaultToleranceText() << "). Other programs may use the cores too: "
          "the last column says how many CPUs the benchmark actually got, and runs per CPU-second is the throughput "
          "per core independent of that (it stays the same from 1 to 2 threads when the runs share nothing). The 2-thread wall-clock "
          "figure is a lower bound of what two free cores give.\n\n";
  }

  // ---- all points
  md << "## All measured points\n\n";
  for (const auto& r : rs) {
    md << "### " << r.scenario.id << "\n\n" << PointsTable(r);
  }
  md << "## Regenerating\n\n";
  md << "```sh\ncmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j2\n"
        "build/tests/bench/tra_bench --report reports/performance\n```\n\n"
     << "This run took " << Fmt("%.0f", in.seconds)
     << " s; run it on a machine as quiet as you can get. The profile needs `valgrind` "
        "(Debian: `apt-get install valgrind`) and is left out without it (`--no-profile` skips it); the Monte "
        "Carlo command is measured when `build/src/tra` was built (`--target tra_bench` alone builds only the "
        "benchmark). `tra_bench` without `--report` prints the points to the terminal; `--quick` is the smoke test "
        "that ctest runs (`bench_smoke`: it checks that the program works and asserts no time).\n";

  WriteFileAtomically(dir + "/README.md", md.str());
}

}  // namespace tra::bench

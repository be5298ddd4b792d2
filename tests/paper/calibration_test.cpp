// The committed calibration section against fresh computations from the
// core: the "fitted" column of its targets table equals the fitted set
// (read from calibration/ID.json) simulated again from the study files; each
// calibration study file, read as `tra fit FILE` reads it, gives the cost its
// JSON records at the recorded optimum; and the section is linked from the
// table of contents.
#include "paper/calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "fit/evaluate.hpp"
#include "io/study.hpp"
#include "model/options.hpp"
#include "sim/simulator.hpp"

namespace fs = std::filesystem;

namespace tra::paper {
namespace {

const fs::path kCommitted = fs::path(TRA_SOURCE_DIR) / "reports" / "paper";
constexpr const char* kRegenerate = "regenerate it with `build/src/tra reproduce --out reports/paper`";

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json Json(const std::string& id) {
  return nlohmann::json::parse(ReadText(kCommitted / "calibration" / (id + ".json")));
}

// The option values of a fit's best combination: the enumerated ones and each parameter's options.
std::vector<std::pair<std::string, std::string>> Fitted(const nlohmann::json& j) {
  std::vector<std::pair<std::string, std::string>> out;
  const auto& best = j["result"];
  for (const auto& [option, value] : best["assignment"].items()) out.emplace_back(option, value.get<std::string>());
  for (const auto& p : best["parameters"])
    for (const auto& option : p["options"]) out.emplace_back(option.get<std::string>(), FormatDouble(p["value"].get<double>()));
  return out;
}

// The rows of the README's targets table, in order: (target, fitted as printed).
std::vector<std::pair<std::string, std::string>> TargetRows(const std::string& readme) {
  std::vector<std::pair<std::string, std::string>> rows;
  const size_t at = readme.find("| fit | target | paper | σ | start | fitted | residual [σ] |");
  EXPECT_NE(at, std::string::npos) << "no targets table; " << kRegenerate;
  if (at == std::string::npos) return rows;
  std::istringstream in(readme.substr(at));
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  while (std::getline(in, line) && line.rfind("|", 0) == 0) {
    std::vector<std::string> cells;
    std::istringstream c(line);
    for (std::string cell; std::getline(c, cell, '|');) cells.push_back(cell);
    // | fit | target | paper | sigma | start | fitted | residual |
    rows.emplace_back(cells.at(2).substr(2, cells.at(2).size() - 4), cells.at(6).substr(1, cells.at(6).size() - 2));
  }
  return rows;
}

// Half a unit of the last printed digit.
double HalfUnit(const std::string& printed) {
  const size_t dot = printed.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(printed.size() - dot - 1);
  return 0.5 * std::pow(10.0, -decimals);
}

TEST(CalibrationCommitted, FittedColumnEqualsTheFittedSetSimulatedAgain) {
  const std::string readme = ReadText(kCommitted / "README.md");
  ASSERT_NE(readme.find("(#" + std::string(kCalibrationAnchor) + ")"), std::string::npos) << kRegenerate;
  ASSERT_NE(readme.find("## What the paper most likely simulated"), std::string::npos) << kRegenerate;
  const auto rows = TargetRows(readme);
  ASSERT_GE(rows.size(), 6u);
  // Case 1 from case1_rad; Case 2 from case2_rad with case1_rad's J_m and mu.
  auto case1 = Fitted(Json("case1_rad")), case2 = Fitted(Json("case2_rad"));
  for (const auto& kv : case1)
    if (kv.first.rfind("mass.", 0) == 0) case2.push_back(kv);
  size_t row = 0;
  for (int c = 0; c < 2; ++c) {
    const nlohmann::json j = Json(c == 0 ? "case1_rad" : "case2_rad");
    for (const auto& target : j["result"]["targets"]) {
      const std::string key = target["key"].get<std::string>();  // study.CONTROLLER.METRIC
      const std::string controller = key.substr(6, key.find('.', 6) - 6), metric = key.substr(key.rfind('.') + 1);
      Params p = LoadStudyFile(std::string(TRA_SOURCE_DIR) + "/studies/case" + std::to_string(c + 1) + ".ini");
      SetOption(p, "controller.type", controller);
      for (const auto& [option, value] : c == 0 ? case1 : case2) SetOption(p, option, value);
      double peak = 0;
      const SimResult r = Simulate(p, [&](const TrajectoryRow& row) {
        if (row.t >= 2.0) peak = std::fmax(peak, std::fabs(row.phi - row.phi_ref));
      });
      ASSERT_TRUE(r.ok());
      const double fresh =
          fit::TargetMetric(r.metrics, 100 * peak / DegToRad(std::fabs(p.reference.amplitude_deg)), metric);
      ASSERT_LT(row, rows.size());
      EXPECT_EQ(rows[row].first, key.substr(6));
      const double printed = std::stod(rows[row].second);
      EXPECT_LE(std::fabs(printed - fresh), HalfUnit(rows[row].second) * (1 + 1e-9) + 1e-9 * std::fabs(fresh))
          << key << ": committed " << rows[row].second << ", fresh " << fresh << "; " << kRegenerate;
      ++row;
    }
  }
}

TEST(CalibrationCommitted, EachStudyFileGivesTheRecordedCostAtTheRecordedOptimum) {
  for (const char* id : {"case1_rad", "case2_rad", "case2_deg"}) {
    SCOPED_TRACE(id);
    const fit::FitStudy study = fit::LoadFitStudy((kCommitted / "calibration" / (std::string(id) + ".ini")).string());
    const nlohmann::json j = Json(id);
    fit::Assignment assignment;
    for (const auto& [option, value] : j["result"]["assignment"].items())
      assignment.emplace_back(option, value.get<std::string>());
    std::vector<double> x;
    for (const auto& p : j["result"]["parameters"]) x.push_back(p["value"].get<double>());
    fit::SimulatorPool pool;
    const fit::Evaluator evaluator(study.problem, assignment, pool);
    const fit::Evaluation e = evaluator.Evaluate(x, 2);
    ASSERT_TRUE(e.ok) << e.message;
    const double recorded = j["result"]["cost"].get<double>();
    EXPECT_NEAR(e.cost, recorded, 1e-12 * recorded) << kRegenerate;
  }
}

}  // namespace
}  // namespace tra::paper

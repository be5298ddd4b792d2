// The Python module `tra` (docs/python.md): simulate, linearize, montecarlo,
// optimize, fit and worstcase of the library, with the commands' options and
// results. Options are read by the commands' own reader (cli::ParseArgs and
// Settings::Load), so a value means what it means on the command line and a bad
// one raises ValueError with the command's message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <dlfcn.h>
#include <stdlib.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/errors.hpp"
#include "cli/command_line.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "config/option.hpp"
#include "io/csv.hpp"
#include "io/noise_file.hpp"
#include "io/output.hpp"
#include "linear/analysis.hpp"
#include "linear/options.hpp"
#include "linear/output.hpp"
#include "model/options.hpp"
#include "model/params_of.hpp"
#include "montecarlo/command.hpp"
#include "parallel/comm.hpp"
#include "sim/simulator.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;
namespace mc = tra::montecarlo;
using namespace pybind11::literals;

namespace tra::python {
namespace {

// ---- options -----------------------------------------------------------

// A Python value as the text of --key=VALUE: True/False as true/false, a
// float by repr (it reads back to the same double), anything else by str.
std::string OptionText(const py::handle& value) {
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::float_>(value)) return py::repr(value).cast<std::string>();
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    std::string text;
    for (const py::handle& item : value) text += (text.empty() ? "" : ",") + OptionText(item);
    return text;
  }
  return py::str(value).cast<std::string>();
}

// The words of a command line: the study file, the options of the dict (dotted
// names) and of the keywords (`__` for `.`), then `extra`.
std::vector<std::string> Words(const py::object& study, const py::object& options, const py::kwargs& kw,
                               const std::vector<std::string>& extra = {}) {
  std::vector<std::string> words;
  if (!study.is_none()) words.push_back(py::module_::import("os").attr("fspath")(study).cast<std::string>());
  if (!options.is_none()) {
    if (!py::isinstance<py::dict>(options)) throw py::type_error("options must be a dict of dotted option names");
    for (const auto& [key, value] : options.cast<py::dict>())
      words.push_back("--" + py::str(key).cast<std::string>() + "=" + OptionText(value));
  }
  for (const auto& [key, value] : kw) {
    std::string name = py::str(key).cast<std::string>();
    for (size_t at = name.find("__"); at != std::string::npos; at = name.find("__", at + 1)) name.replace(at, 2, ".");
    words.push_back("--" + name + "=" + OptionText(value));
  }
  words.insert(words.end(), extra.begin(), extra.end());
  return words;
}

// ---- results -----------------------------------------------------------

py::object FromJson(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list list;
      for (const auto& item : j) list.append(FromJson(item));
      return std::move(list);
    }
    case nlohmann::json::value_t::object: {
      py::dict dict;
      for (const auto& [key, value] : j.items()) dict[py::str(key)] = FromJson(value);
      return std::move(dict);
    }
    default: return py::none();
  }
}

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be opened for reading");
  return nlohmann::json::parse(in);
}

template <class T>
py::array_t<T> Array(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// A field read as a whole number (digits after an optional minus), or false.
bool WholeNumber(const std::string& f) {
  size_t i = !f.empty() && f[0] == '-' ? 1 : 0;
  if (i == f.size()) return false;
  for (; i < f.size(); ++i)
    if (f[i] < '0' || f[i] > '9') return false;
  return true;
}

// A field read as a double entirely (strtod), or false; an empty field is NaN.
bool Number(const std::string& f, double& x) {
  if (f.empty()) return x = std::numeric_limits<double>::quiet_NaN(), true;
  char* end = nullptr;
  errno = 0;
  x = std::strtod(f.c_str(), &end);
  return end == f.c_str() + f.size() && errno == 0;
}

// A CSV file (the library's CsvReader) as a dict of its columns: a column of
// whole numbers as int64 (uint64 when one does not fit), of numbers as float64
// (an empty field NaN), any other as a list of str.
py::dict ReadColumns(const std::string& path) {
  CsvReader reader(path);
  CsvRecord record;
  if (!reader.Next(record)) return py::dict();
  const std::vector<std::string> header = record.fields;
  std::vector<std::vector<std::string>> fields(header.size());
  while (reader.Next(record)) {
    if (record.fields.size() != header.size())
      throw std::runtime_error(reader.Where(record.line) + ": " + std::to_string(record.fields.size()) +
                               " fields, the header has " + std::to_string(header.size()));
    for (size_t c = 0; c < header.size(); ++c) fields[c].push_back(std::move(record.fields[c]));
  }
  py::dict columns;
  for (size_t c = 0; c < header.size(); ++c) {
    const auto& col = fields[c];
    bool whole = !col.empty(), numeric = true, fits_signed = true;
    std::vector<double> values(col.size());
    for (size_t r = 0; r < col.size(); ++r) {
      whole = whole && WholeNumber(col[r]);
      numeric = numeric && Number(col[r], values[r]);
    }
    if (whole) {
      std::vector<std::int64_t> s(col.size());
      std::vector<std::uint64_t> u(col.size());
      for (size_t r = 0; r < col.size(); ++r) {
        errno = 0;
        s[r] = std::strtoll(col[r].c_str(), nullptr, 10);
        if (errno == ERANGE) fits_signed = false;
        errno = 0;
        u[r] = col[r][0] == '-' ? 0 : std::strtoull(col[r].c_str(), nullptr, 10);
      }
      columns[py::str(header[c])] = fits_signed ? py::object(Array(s)) : py::object(Array(u));
    } else if (numeric) {
      columns[py::str(header[c])] = Array(values);
    } else {
      columns[py::str(header[c])] = py::cast(col);
    }
  }
  return columns;
}

// ---- running -----------------------------------------------------------

// A fresh folder under $TMPDIR (or /tmp), removed with everything in it.
class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/tra-python-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("cannot make a folder " + pattern);
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string Sub(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

void RaiseInterrupt() {
  PyErr_SetNone(PyExc_KeyboardInterrupt);
  throw py::error_already_set();
}

// The message a command printed for exit 2 ("tra NAME: error: MESSAGE").
std::string UsageMessage(const std::string& name, const std::string& err) {
  const std::string tag = "tra " + name + ": error: ";
  const size_t at = err.rfind(tag);
  std::string message = at == std::string::npos ? err : err.substr(at + tag.size());
  while (!message.empty() && message.back() == '\n') message.pop_back();
  return message;
}

// Runs command `name` of the library (cli::Commands) on `words` with the GIL
// released; its stdout and stderr are kept. Exit 2 raises ValueError with the
// command's message, an interruption (128 + signal) KeyboardInterrupt, any
// other failure RuntimeError with what the command printed.
void RunCommand(const std::string& name, const std::vector<std::string>& words) {
  int (*run)(const std::vector<std::string>&, std::ostream&, std::ostream&) = nullptr;
  for (const cli::Command& c : cli::Commands())
    if (name == c.name) run = c.run;
  std::ostringstream out, err;
  int code = 0;
  {
    py::gil_scoped_release release;
    try {
      code = run(words, out, err);
    } catch (...) {
      code = cli::ReportFailure(name, err);
    }
  }
  if (code == cli::kExitOk) return;
  if (code == cli::kExitUsage) throw py::value_error(UsageMessage(name, err.str()));
  if (code > 128) RaiseInterrupt();
  throw std::runtime_error("tra " + name + " failed (exit " + std::to_string(code) + "):\n" + err.str());
}

// ---- the functions -------------------------------------------------------

py::dict Simulate(const py::object& study, const py::object& options, const py::kwargs& kw) {
  const std::vector<std::string> words = Words(study, options, kw);
  Params params;
  config::TableGroup<Params> model(ModelOptions(), params);
  cli::Invocation inv = cli::ParseSettings(words, {&model});
  inv.Load({&model});
  inv.Check([&] { params.Validate(); });
  const auto noise = AsUsage("", [&] { return ReadRunNoise(params); });
  std::vector<std::vector<double>> columns(12);
  std::vector<std::int64_t> mass_mode;
  SimResult result;
  nlohmann::json summary;
  {
    py::gil_scoped_release release;
    const RowObserver keep = [&](const TrajectoryRow& r) {
      const double row[12] = {r.t, r.phi, r.phi_dot, r.l_m, r.l_m_dot, r.phi_ref, r.phi_meas, r.u_cmd, r.u, r.s,
                              r.f_hat, r.f_r};
      for (int c = 0; c < 12; ++c) columns[c].push_back(row[c]);
      mass_mode.push_back(r.mass_mode);
    };
    Simulator simulator;
    if (params.sim.sensitivity.empty()) {
      result = simulator.Run(params, keep, noise ? &*noise : nullptr);
      summary = SummaryJson(params, result);
    } else {
      const std::vector<std::string> wrt = ParseSensitivityOptions(params.sim.sensitivity, params);
      Sensitivity sens;
      result = simulator.Differentiate(params, wrt, sens, keep, {}, noise ? &*noise : nullptr);
      summary = SummaryJson(params, result);
      AddSensitivityJson(summary, sens);
    }
  }
  py::dict trajectory;
  std::istringstream header(kTrajectoryHeader);
  std::string name;
  for (int c = 0; std::getline(header, name, ','); ++c)
    trajectory[py::str(name)] = c < 12 ? py::object(Array(columns[c])) : py::object(Array(mass_mode));
  py::dict r;
  r["trajectory"] = trajectory;
  r["metrics"] = FromJson(summary["metrics"]);
  r["events"] = FromJson(summary["events"]);
  r["status"] = StatusName(result.status);
  r["message"] = result.message;
  r["summary"] = FromJson(summary);
  return r;
}

py::dict Linearize(const py::object& study, const py::object& options, const py::kwargs& kw) {
  const std::vector<std::string> words = Words(study, options, kw);
  Params params;
  linear::LinearizeOptions settings;
  config::TableGroup<Params> model(ModelOptions(), params);
  config::TableGroup<linear::LinearizeOptions> linearize(linear::LinearizeTable(), settings);
  cli::Invocation inv = cli::ParseSettings(words, {&model, &linearize});
  inv.Load({&model, &linearize});
  inv.Check([&] { RefuseSensitivity(params, "tra linearize"); });
  inv.Check([&] {
    params.Validate();
    settings.Validate();
  });
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    const linear::LinearResult result =
        AsUsage("", [&] { return linear::Analyse(params, settings.t_op, settings.Range()); });
    j = linear::LinearJson(params, settings, result);
  }
  py::module_ np = py::module_::import("numpy");
  py::dict r;
  for (const char* m : {"A", "B", "C", "D"}) r[m] = np.attr("array")(FromJson(j["loop"][m]), "dtype"_a = "float64");
  r["Ts"] = FromJson(j["loop"]["Ts"]);
  r["margins"] = FromJson(j["margins"]);
  r["stable"] = FromJson(j["stable"]);
  r["linear"] = FromJson(j);
  return r;
}

// The folder a call writes into: `out` (kept), or one under `temp` (removed).
std::string OutDir(const py::object& out, const TempDir& temp) {
  return out.is_none() ? temp.Sub("out") : py::module_::import("os").attr("fspath")(out).cast<std::string>();
}

py::dict Montecarlo(const py::object& study, const py::object& runs, const py::object& threads,
                    const py::object& options, const py::object& out, const py::kwargs& kw) {
  std::vector<std::string> extra;
  if (!runs.is_none()) extra.push_back("--mc.runs=" + OptionText(runs));
  if (!threads.is_none()) extra.push_back("--mc.threads=" + OptionText(threads));
  const std::vector<std::string> words = Words(study, options, kw, extra);
  mc::StudyInput input;
  cli::Invocation inv = cli::ParseSettings(words, input.groups());
  inv.Load(input.groups());
  const mc::Study setup = mc::MakeStudy(inv, input, /*origin_from_study_file=*/true);
  for (const std::string& w : setup.warnings)
    if (PyErr_WarnEx(PyExc_UserWarning, ("tra.montecarlo: " + w).c_str(), 1) < 0) throw py::error_already_set();
  TempDir temp;
  mc::CommandRequest request;
  request.dir = OutDir(out, temp);
  request.report = false;
  request.figures = false;
  mc::CommandResult result;
  {
    py::gil_scoped_release release;
    result = mc::RunCommand(setup, request, parallel::Comm::World());
  }
  if (result.verdict == mc::CommandResult::Verdict::kInterrupted) RaiseInterrupt();
  if (result.verdict != mc::CommandResult::Verdict::kDone) throw std::runtime_error(result.err);
  py::dict r;
  r["runs"] = ReadColumns(request.dir + "/runs.csv");
  r["summary"] = FromJson(ReadJson(request.dir + "/summary.json"));
  return r;
}

// optimize, fit and worstcase: the command into a temporary folder, its JSON read back.
py::object CommandJson(const std::string& name, const std::string& file, const py::object& study,
                       const py::object& options, const py::object& out, const py::kwargs& kw,
                       std::vector<std::string> extra) {
  TempDir temp;
  const std::string dir = OutDir(out, temp);
  extra.insert(extra.end(), {"--out", dir});
  RunCommand(name, Words(study, options, kw, extra));
  return FromJson(ReadJson(dir + "/" + file));
}

// The studies beside the module, for StudiesDir(): PREFIX/share/tra/studies of
// an installed PREFIX/LIBDIR/pythonX.Y/site-packages/tra*.so, else the source
// tree's of a build.
std::string StudiesBesideModule() {
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&StudiesBesideModule), &info) != 0 && info.dli_fname != nullptr) {
    const fs::path installed = fs::path(info.dli_fname).parent_path() / ".." / ".." / ".." / "share" / "tra" / "studies";
    std::error_code ec;
    if (fs::is_regular_file(installed / "case1.ini", ec)) return installed.lexically_normal().string();
  }
  return TRA_SOURCE_STUDIES;
}

}  // namespace
}  // namespace tra::python

PYBIND11_MODULE(tra, m) {
  using namespace tra::python;
  using namespace pybind11::literals;
  m.doc() = "The tilt-rotor roll axis of tra: simulate, linearize, montecarlo, optimize, fit, worstcase "
            "(docs/python.md). Options are the commands' dotted names, in a dict or as keywords with __ for .";
  tra::cli::SetStudiesFallback(StudiesBesideModule());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const tra::UsageError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const tra::config::InvalidOption& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  m.def("simulate", &Simulate, "study"_a = py::none(), "options"_a = py::none(),
        "One simulation (tra simulate): a dict of trajectory (the trajectory.csv columns as numpy arrays), metrics, "
        "events, status, message and summary (summary.json).");
  m.def("linearize", &Linearize, "study"_a = py::none(), "options"_a = py::none(),
        "The linear analysis (tra linearize): the loop's A, B, C, D (numpy), Ts, margins, stable, and linear "
        "(linear.json).");
  m.def("montecarlo", &Montecarlo, "study"_a, "runs"_a = py::none(), "threads"_a = py::none(),
        "options"_a = py::none(), "out"_a = py::none(),
        "A Monte Carlo study (tra montecarlo): runs (the runs.csv columns) and summary (summary.json).");
  m.def(
      "optimize",
      [](const py::object& study, const py::object& options, const py::object& out, const py::kwargs& kw) {
        return CommandJson("optimize", "result.json", study, options, out, kw, {"--no-figures"});
      },
      "study"_a = py::none(), "options"_a = py::none(), "out"_a = py::none(), "Gain optimisation (tra optimize): result.json as a dict.");
  m.def(
      "fit",
      [](const py::object& study, const py::object& options, const py::object& out, const py::kwargs& kw) {
        return CommandJson("fit", "fit.json", study, options, out, kw, {"--no-figures"});
      },
      "study"_a = py::none(), "options"_a = py::none(), "out"_a = py::none(), "Parameter fit (tra fit): fit.json as a dict.");
  m.def(
      "worstcase",
      [](const py::object& study, const py::object& options, const py::object& out, const py::kwargs& kw) {
        return CommandJson("worstcase", "summary.json", study, options, out, kw, {"--no-progress"});
      },
      "study"_a, "options"_a = py::none(), "out"_a = py::none(), "Worst-case search (tra worstcase): summary.json as a dict.");
}

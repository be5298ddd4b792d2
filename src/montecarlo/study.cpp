#include "montecarlo/study.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "io/options.hpp"
#include "io/study.hpp"
#include "io/text.hpp"
#include "montecarlo/random.hpp"

namespace po = boost::program_options;

namespace tra::montecarlo {
namespace {

using tra::Trim;

struct MetricInfo {
  const char* name;
  const char* unit;
};
constexpr MetricInfo kMetrics[kMetricCount] = {
    {"rmse_deg", "deg"},          {"rmse_rad", "rad"},          {"effort", "rad^2/s^3"},
    {"tv_u", "rad/s^2"},          {"max_abs_u", "rad/s^2"},     {"saturated_fraction", "-"},
    {"overshoot_pct", "%"},       {"settling_time", "s"},       {"max_abs_phi_deg", "deg"},
    {"max_abs_e_deg", "deg"},     {"final_abs_e_deg", "deg"},   {"mass_events", "-"},
};

// A key of the study file with its line and the comment lines just above it.
struct FileEntry {
  int line = 0;
  std::vector<std::string> note;
};

// Line numbers and notes of the study file's keys ("section.key"), read the
// way io/study.cpp reads the file (which has already checked its syntax).
// The comment block right below a section header, ended by a blank line, is
// the section's note, under the key "SECTION.".
std::map<std::string, FileEntry> ScanStudyFile(const std::string& path) {
  std::map<std::string, FileEntry> entries;
  std::ifstream in(path);
  std::string line, section;
  std::vector<std::string> comments;
  bool after_header = false;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string text = Trim(line);
    if (text.empty()) {
      if (after_header && !comments.empty()) entries[section + "."].note = comments;
      after_header = false;
      comments.clear();
      continue;
    }
    if (text.front() == '#') {
      comments.push_back(Trim(text.substr(1)));
      continue;
    }
    const size_t hash = text.find('#');
    const std::string body = Trim(hash == std::string::npos ? text : text.substr(0, hash));
    if (!body.empty() && body.front() == '[') {
      section = body.size() >= 2 ? body.substr(1, body.size() - 2) : "";
      comments.clear();
      after_header = true;
      continue;
    }
    after_header = false;
    const size_t eq = body.find('=');
    if (eq != std::string::npos) {
      FileEntry entry;
      entry.line = number;
      entry.note = comments;
      if (hash != std::string::npos) {
        const std::string trailing = Trim(text.substr(hash + 1));
        if (!trailing.empty()) entry.note.push_back(trailing);
      }
      const std::string key = Trim(body.substr(0, eq));
      entries.emplace(section.empty() ? key : section + "." + key, entry);
    }
    comments.clear();
  }
  return entries;
}

std::string Join(const std::vector<std::string>& lines) {
  std::string s;
  for (size_t i = 0; i < lines.size(); ++i) s += (i ? "\n" : "") + lines[i];
  return s;
}

bool IsRealOption(const OptionSpec& o) {
  return o.choices.empty() && o.name != "sensor.seed" && o.name != "sensor.noise_file";
}

std::uint64_t ParseCount(const std::string& what, const std::string& text, std::uint64_t min_value) {
  const std::string t = Trim(text);
  if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t.size() > 19)
    throw std::invalid_argument(what + " must be an integer >= " + std::to_string(min_value) + ", is '" + text + "'");
  const std::uint64_t v = std::stoull(t);
  if (v < min_value)
    throw std::invalid_argument(what + " must be >= " + std::to_string(min_value) + ", is " + t);
  return v;
}

std::vector<ControllerType> ParseControllers(const std::string& text) {
  std::vector<ControllerType> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const std::string name = Trim(item);
    ControllerType type;
    if (name == "pid") {
      type = ControllerType::kPid;
    } else if (name == "aismc") {
      type = ControllerType::kAismc;
    } else {
      throw std::invalid_argument("mc.controllers must list pid and/or aismc separated by commas, has '" + name + "'");
    }
    if (std::find(out.begin(), out.end(), type) != out.end())
      throw std::invalid_argument("mc.controllers lists " + name + " twice");
    out.push_back(type);
  }
  if (out.empty()) throw std::invalid_argument("mc.controllers must list at least one of pid, aismc");
  return out;
}

struct McKey {
  const char* name;
  const char* help;
};
constexpr McKey kMcKeys[] = {
    {"mc.runs", "[-] number of samples; each is run with every controller (default: 1000)"},
    {"mc.seed", "[-] seed of the study: run i's inputs and noise seed depend on (seed, i) only (default: 1)"},
    {"mc.sampling", "[-] random|lhs|sobol: independent, Latin hypercube, digitally shifted Sobol (default: random)"},
    {"mc.threads", "[-] simulations at a time on this process; 0 = every hardware thread; results do not depend "
                   "on it (default: 0)"},
    {"mc.controllers", "[-] controllers run on every sample, the first is the baseline of the paired differences "
                       "(default: pid,aismc)"},
    {"mc.fail_if", "[-] requirements, comma-separated clauses METRIC OP NUMBER (OP: < <= > >= == !=); a run fails "
                   "when any holds or it does not complete (default: none)"},
    {"mc.envelope_points", "[-] time points of the phi(t) percentile envelope (default: 201)"},
    {"mc.worst", "[-] worst runs per controller re-simulated and plotted in the report (default: 3)"},
    {"mc.title", "[-] title of the report (default: Robustness Monte Carlo)"},
    {"mc.origin", "[-] the study file the study came from, kept by DIR/study.ini (default: the study file given)"},
};

}  // namespace

const char* MetricName(int metric) { return kMetrics[metric].name; }
const char* MetricUnit(int metric) { return kMetrics[metric].unit; }
int FindMetric(const std::string& name) {
  for (int m = 0; m < kMetricCount; ++m)
    if (name == kMetrics[m].name) return m;
  return -1;
}

bool Requirement::Violated(double v) const {
  if (std::isnan(v)) return true;
  if (op == "<") return v < threshold;
  if (op == "<=") return v <= threshold;
  if (op == ">") return v > threshold;
  if (op == ">=") return v >= threshold;
  if (op == "==") return v == threshold;
  return v != threshold;
}

std::vector<Requirement> ParseRequirements(const std::string& text) {
  std::vector<Requirement> out;
  if (Trim(text).empty() || Trim(text) == "none") return out;
  std::stringstream ss(text);
  std::string clause;
  while (std::getline(ss, clause, ',')) {
    const std::string c = Trim(clause);
    if (c.empty()) throw std::invalid_argument("mc.fail_if has an empty clause in '" + text + "'");
    const size_t pos = c.find_first_of("<>=!");
    if (pos == std::string::npos)
      throw std::invalid_argument("mc.fail_if clause '" + c + "' must read METRIC OP NUMBER with OP one of < <= > >= == !=");
    size_t end = pos + 1;
    if (end < c.size() && c[end] == '=') ++end;
    Requirement r;
    r.op = c.substr(pos, end - pos);
    if (r.op == "=" || r.op == "!")
      throw std::invalid_argument("mc.fail_if clause '" + c + "': operator must be one of < <= > >= == !=");
    const std::string metric = Trim(c.substr(0, pos));
    r.metric = FindMetric(metric);
    if (r.metric < 0) {
      std::string names;
      for (int m = 0; m < kMetricCount; ++m) names += (m ? ", " : "") + std::string(MetricName(m));
      throw std::invalid_argument("mc.fail_if clause '" + c + "': unknown metric '" + metric + "' (one of " + names + ")");
    }
    r.threshold = ParseDouble("mc.fail_if clause '" + c + "': the threshold", c.substr(end));
    r.text = metric + " " + r.op + " " + FormatDouble(r.threshold);
    out.push_back(r);
  }
  return out;
}

void McOptions::Validate() const {
  if (runs < 1) throw std::invalid_argument("mc.runs must be >= 1, is " + std::to_string(runs));
  if (runs > (std::uint64_t{1} << 53))
    throw std::invalid_argument("mc.runs must be <= 2^53, is " + std::to_string(runs));
  if (threads < 0) throw std::invalid_argument("mc.threads must be >= 0 (0: every hardware thread), is " + std::to_string(threads));
  if (controllers.empty()) throw std::invalid_argument("mc.controllers must list at least one controller");
  if (envelope_points < 2 || envelope_points > 100000)
    throw std::invalid_argument("mc.envelope_points must be in [2, 100000], is " + std::to_string(envelope_points));
  if (worst < 0 || worst > 20) throw std::invalid_argument("mc.worst must be in [0, 20], is " + std::to_string(worst));
  if (title.find_first_of("#\n\r") != std::string::npos)
    throw std::invalid_argument("mc.title must not hold '#' or a line break");
  if (origin.find_first_of("#\n\r") != std::string::npos)
    throw std::invalid_argument("mc.origin must not hold '#' or a line break");
}

const char* ControllerName(ControllerType type) { return type == ControllerType::kPid ? "pid" : "aismc"; }
const char* ControllerLabel(ControllerType type) { return type == ControllerType::kPid ? "PID" : "AISMC"; }

double UncertainInput::NumericValue(const std::string& text) const {
  if (!distribution.is_choice() || numeric_choice) return ParseDouble(option, text);
  const auto& c = distribution.choices();
  const auto it = std::find(c.begin(), c.end(), text);
  if (it == c.end()) throw std::invalid_argument(option + ": '" + text + "' is not one of its choices");
  return static_cast<double>(it - c.begin());
}

void AddMcOptions(po::options_description& description) {
  for (const McKey& key : kMcKeys) description.add_options()(key.name, po::value<std::string>()->value_name("X"), key.help);
}

Study ParseStudy(const std::vector<std::string>& raw_args, const po::options_description& command_options,
                 po::variables_map& command) {
  // --uncertain.OPTION=DIST is not a Boost option (its names are open-ended): take those out first.
  std::vector<std::string> args;
  std::vector<std::pair<std::string, std::string>> cli_uncertain;
  for (size_t i = 0; i < raw_args.size(); ++i) {
    const std::string& a = raw_args[i];
    if (a.rfind("--uncertain.", 0) != 0) {
      args.push_back(a);
      continue;
    }
    const size_t eq = a.find('=');
    std::string key = a.substr(12, eq == std::string::npos ? std::string::npos : eq - 12), value;
    if (eq != std::string::npos) {
      value = a.substr(eq + 1);
    } else if (i + 1 < raw_args.size()) {
      value = raw_args[++i];
    } else {
      throw UsageError("--uncertain." + key + " needs a distribution");
    }
    cli_uncertain.emplace_back(key, value);
  }

  StudyArgs parsed = ParseStudyArgs(args, command_options, {"uncertain"});
  command = parsed.command;
  Study study;
  study.base = parsed.params;
  study.study_file = parsed.study_file;
  std::map<std::string, FileEntry> lines;
  if (!study.study_file.empty()) lines = ScanStudyFile(study.study_file);
  auto where = [&](const std::string& key) -> std::string {
    for (const auto& a : args)
      if (a.rfind("--" + key, 0) == 0) return "--" + key;
    const auto it = lines.find(key);
    if (it != lines.end()) return study.study_file + ":" + std::to_string(it->second.line);
    return study.study_file;
  };

  // [mc]
  McOptions& mc = study.mc;
  auto text_of = [&](const char* key) -> const std::string* {
    return command.count(key) ? &command[key].as<std::string>() : nullptr;
  };
  auto guarded = [&](const char* key, auto&& fn) {
    const std::string* value = text_of(key);
    if (!value) return;
    try {
      fn(*value);
    } catch (const std::invalid_argument& e) {
      const std::string source = where(key);
      const std::string message = e.what();
      throw UsageError(source.rfind("--", 0) == 0 ? message : source + ": " + message);
    }
  };
  guarded("mc.runs", [&](const std::string& v) { mc.runs = ParseCount("mc.runs", v, 1); });
  guarded("mc.seed", [&](const std::string& v) {
    const std::string t = Trim(v);
    if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t.size() > 20)
      throw std::invalid_argument("mc.seed must be a non-negative integer below 2^64, is '" + v + "'");
    errno = 0;
    mc.seed = std::strtoull(t.c_str(), nullptr, 10);
    if (errno == ERANGE) throw std::invalid_argument("mc.seed must be below 2^64, is '" + v + "'");
  });
  guarded("mc.sampling", [&](const std::string& v) {
    try {
      mc.sampling = ParseSampling(Trim(v));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("mc.sampling ") + e.what());
    }
  });
  guarded("mc.threads", [&](const std::string& v) {
    const std::uint64_t t = ParseCount("mc.threads", v, 0);
    if (t > 4096) throw std::invalid_argument("mc.threads must be <= 4096, is " + Trim(v));
    mc.threads = static_cast<int>(t);
  });
  guarded("mc.controllers", [&](const std::string& v) { mc.controllers = ParseControllers(v); });
  guarded("mc.fail_if", [&](const std::string& v) { mc.fail_if = ParseRequirements(v); });
  guarded("mc.envelope_points", [&](const std::string& v) {
    const std::uint64_t n = ParseCount("mc.envelope_points", v, 2);
    if (n > 100000) throw std::invalid_argument("mc.envelope_points must be <= 100000, is " + Trim(v));
    mc.envelope_points = static_cast<int>(n);
  });
  guarded("mc.worst", [&](const std::string& v) {
    const std::uint64_t n = ParseCount("mc.worst", v, 0);
    if (n > 20) throw std::invalid_argument("mc.worst must be <= 20, is " + Trim(v));
    mc.worst = static_cast<int>(n);
  });
  guarded("mc.title", [&](const std::string& v) {
    mc.title = Trim(v);
    if (mc.title.empty()) throw std::invalid_argument("mc.title must not be empty");
  });
  mc.origin = study.study_file;
  guarded("mc.origin", [&](const std::string& v) { mc.origin = Trim(v); });
  try {
    mc.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }

  // [uncertain], then the command line's additions and replacements.
  std::vector<std::pair<std::string, std::string>> entries;  // option, distribution text
  std::vector<std::string> sources, notes;
  for (const auto& [key, value] : parsed.passthrough) {
    const std::string option = key.substr(std::string("uncertain.").size());
    const auto it = lines.find(key);
    entries.emplace_back(option, value);
    sources.push_back(study.study_file + ":" + (it == lines.end() ? std::string("?") : std::to_string(it->second.line)));
    notes.push_back(it == lines.end() ? std::string() : Join(it->second.note));
  }
  for (const auto& [option, value] : cli_uncertain) {
    const auto it = std::find_if(entries.begin(), entries.end(), [&](const auto& e) { return e.first == option; });
    const std::string source = "--uncertain." + option;
    if (it == entries.end()) {
      entries.emplace_back(option, value);
      sources.push_back(source);
      notes.emplace_back();
    } else {
      const size_t k = static_cast<size_t>(it - entries.begin());
      it->second = value;
      sources[k] = source;
    }
  }
  {
    const auto it = lines.find("uncertain.");
    if (it != lines.end()) study.uncertain_note = Join(it->second.note);
  }
  for (size_t k = 0; k < entries.size(); ++k) {
    const auto& [option, value] = entries[k];
    if (Trim(value) == "none") continue;  // removed from the command line
    const std::string& source = sources[k];
    auto fail = [&](const std::string& rule) {
      throw UsageError(source.rfind("--", 0) == 0 ? source + ": " + rule : source + ": uncertain." + option + ": " + rule);
    };
    const OptionSpec* spec = FindOption(option);
    if (!spec) fail("unknown option '" + option + "' (any option of tra simulate --help)");
    if (option == "controller.type") fail("the controllers are chosen by mc.controllers, not sampled");
    if (option == "sensor.seed") fail("the noise seed of run i is derived from (mc.seed, i); it cannot be sampled");
    UncertainInput input;
    input.option = option;
    input.source = source;
    input.note = notes[k];
    try {
      input.distribution = Distribution::Parse(value);
    } catch (const std::invalid_argument& e) {
      fail(e.what());
    }
    if (input.distribution.is_choice()) {
      input.numeric_choice = true;
      for (const std::string& choice : input.distribution.choices()) {
        Params probe = study.base;
        try {
          SetOption(probe, option, choice);
        } catch (const std::invalid_argument& e) {
          fail(std::string("choice value '") + choice + "' is refused: " + e.what());
        }
        try {
          ParseDouble(option, choice);
        } catch (const std::invalid_argument&) {
          input.numeric_choice = false;
        }
      }
    } else if (!IsRealOption(*spec)) {
      fail(input.distribution.ToString() + " needs a real-valued option; use choice(...) for " + option);
    }
    study.inputs.push_back(input);
  }

  // The nominal study must be valid with every controller.
  for (ControllerType c : mc.controllers) {
    try {
      WithController(study.base, c).Validate();
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("the study's nominal parameters with controller.type=") + ControllerName(c) +
                       " are invalid: " + e.what());
    }
  }
  bool reference_sampled = false;
  for (const auto& input : study.inputs) reference_sampled = reference_sampled || input.option == "reference.type";
  if (study.base.reference.type == ReferenceType::kCosine && !reference_sampled) {
    for (const Requirement& r : mc.fail_if)
      if (r.metric == kOvershootPct || r.metric == kSettlingTime)
        throw UsageError("mc.fail_if clause '" + r.text + "': " + MetricName(r.metric) +
                         " is defined for a constant reference only (reference.type is cosine)");
  }

  // Warn where a distribution's range reaches parameters the model refuses:
  // those runs will be recorded as faults (status invalid_parameters).
  for (const auto& input : study.inputs) {
    std::vector<std::string> probes;
    if (input.distribution.is_choice()) {
      probes = input.distribution.choices();
    } else {
      for (double u : {1e-9, 0.5, 1 - 1e-9}) probes.push_back(FormatDouble(input.distribution.Quantile(u)));
    }
    for (const std::string& value : probes) {
      Params probe = study.base;
      try {
        SetOption(probe, input.option, value);
        for (ControllerType c : mc.controllers) WithController(probe, c).Validate();
      } catch (const std::invalid_argument& e) {
        study.warnings.push_back(input.source + ": uncertain." + input.option + " = " + input.distribution.ToString() +
                                 " reaches invalid parameters (" + e.what() +
                                 "); such runs are recorded as faults with status invalid_parameters");
        break;
      }
    }
  }
  return study;
}

std::string StudyIni(const Study& study) {
  std::ostringstream os;
  os << "# A tra montecarlo study, resolved: every model option as used, the [mc] settings\n"
     << "# (mc.threads is not part of the result) and the [uncertain] inputs.\n"
     << "# `tra montecarlo THIS_FILE --out DIR` runs it again with the same results.\n\n";
  os << ToIni(study.base) << "\n[mc]\n";
  const McOptions& mc = study.mc;
  os << "title = " << mc.title << "\n"
     << "runs = " << mc.runs << "\n"
     << "seed = " << mc.seed << "\n"
     << "sampling = " << SamplingName(mc.sampling) << "\n";
  os << "controllers = ";
  for (size_t i = 0; i < mc.controllers.size(); ++i) os << (i ? "," : "") << ControllerName(mc.controllers[i]);
  os << "\nfail_if = ";
  if (mc.fail_if.empty()) os << "none";
  for (size_t i = 0; i < mc.fail_if.size(); ++i) os << (i ? ", " : "") << mc.fail_if[i].text;
  os << "\nenvelope_points = " << mc.envelope_points << "\n"
     << "worst = " << mc.worst << "\n";
  if (!mc.origin.empty()) os << "origin = " << mc.origin << "\n";
  os << "\n[uncertain]\n";
  if (!study.uncertain_note.empty()) {
    std::stringstream note(study.uncertain_note);
    std::string line;
    while (std::getline(note, line)) os << "# " << line << "\n";
    os << "\n";
  }
  for (const auto& input : study.inputs) {
    if (!input.note.empty()) {
      std::stringstream note(input.note);
      std::string line;
      while (std::getline(note, line)) os << "# " << line << "\n";
    }
    os << input.option << " = " << input.distribution.ToString() << "\n";
  }
  return os.str();
}

Params SampleParams(const Study& study, const Sampler& sampler, std::uint64_t run, std::vector<std::string>& texts) {
  Params p = study.base;
  p.sensor.seed = RunNoiseSeed(study.mc.seed, run);
  texts.resize(study.inputs.size());
  double u_stack[16];
  std::vector<double> u_heap;
  double* u = u_stack;
  if (study.inputs.size() > 16) {
    u_heap.resize(study.inputs.size());
    u = u_heap.data();
  }
  sampler.Point(run, u);
  for (size_t j = 0; j < study.inputs.size(); ++j) {
    const UncertainInput& input = study.inputs[j];
    const Distribution& d = input.distribution;
    texts[j] = d.is_choice() ? d.choices()[d.ChoiceIndex(u[j])] : FormatDouble(d.Quantile(u[j]));
    SetOption(p, input.option, texts[j]);
  }
  return p;
}

Params WithController(const Params& run_params, ControllerType controller) {
  Params p = run_params;
  p.controller.type = controller;
  return p;
}

}  // namespace tra::montecarlo

#include "io/study.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "io/options.hpp"
#include "io/text.hpp"

namespace po = boost::program_options;

namespace tra {
namespace {

struct IniEntry {
  std::string key;  // "section.key"
  std::string value;
  int line;
};

// Reads an INI file line by line for the line numbers of its keys and for
// errors that name the line; the key/value split is then checked against
// Boost.Program_options' own parse of the same file.
std::vector<IniEntry> ScanIni(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError(path + ": cannot be opened for reading");
  std::vector<IniEntry> entries;
  std::string line, section;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const size_t hash = line.find('#');
    const std::string text = Trim(hash == std::string::npos ? line : line.substr(0, hash));
    if (text.empty()) continue;  // Boost's parser knows only '#' comments: a ';' line is an error, with its line
    if (text.front() == '[') {
      // Boost takes the name between the brackets as it is: blanks there
      // would make keys that match no option and no line of ours.
      const std::string name = text.size() >= 2 ? text.substr(1, text.size() - 2) : "";
      if (text.back() != ']' || name.empty() || Trim(name) != name)
        throw UsageError(path + ":" + std::to_string(number) + ": malformed section header '" + text + "'");
      section = name;
      continue;
    }
    const size_t eq = text.find('=');
    if (eq == std::string::npos)
      throw UsageError(path + ":" + std::to_string(number) + ": expected 'key = value' or '[section]', found '" +
                       text + "'");
    const std::string key = Trim(text.substr(0, eq));
    if (key.empty()) throw UsageError(path + ":" + std::to_string(number) + ": missing key before '='");
    entries.push_back({section.empty() ? key : section + "." + key, Trim(text.substr(eq + 1)), number});
  }
  if (in.bad()) throw UsageError(path + ": read error");
  return entries;
}

bool InSections(const std::string& key, const std::vector<std::string>& sections) {
  for (const auto& s : sections)
    if (key.rfind(s + ".", 0) == 0) return true;
  return false;
}

po::options_description StringOptions() {
  po::options_description d;
  for (const auto& o : SimulateOptions()) d.add_options()(o.name.c_str(), po::value<std::string>(), o.help.c_str());
  return d;
}

void ApplyFile(const std::string& path, Params& params, const po::options_description* command_options,
               po::variables_map* command, const std::vector<std::string>& passthrough_sections,
               std::vector<std::pair<std::string, std::string>>* passthrough) {
  const std::vector<IniEntry> entries = ScanIni(path);
  // Boost's parse of the file; unregistered keys are ours to report with a line.
  po::options_description all = StringOptions();
  if (command_options) all.add(*command_options);
  po::parsed_options parsed(&all);
  {
    std::ifstream in(path);
    try {
      parsed = po::parse_config_file(in, all, /*allow_unregistered=*/true);
    } catch (const po::error& e) {
      throw UsageError(path + ": " + e.what());
    }
  }
  std::map<std::string, int> first_line;
  for (const auto& e : entries) {
    auto [it, inserted] = first_line.emplace(e.key, e.line);
    if (!inserted)
      throw UsageError(path + ":" + std::to_string(e.line) + ": " + e.key + " is given twice (first on line " +
                       std::to_string(it->second) + ")");
  }
  auto line_of = [&](const std::string& key) {
    auto it = first_line.find(key);
    return path + ":" + (it == first_line.end() ? std::string("?") : std::to_string(it->second));
  };
  po::parsed_options for_command(command_options);
  for (const auto& opt : parsed.options) {
    const std::string value = opt.value.empty() ? "" : opt.value.front();
    if (opt.unregistered) {
      if (InSections(opt.string_key, passthrough_sections)) {
        if (passthrough) passthrough->emplace_back(opt.string_key, value);
        continue;
      }
      throw UsageError(line_of(opt.string_key) + ": unknown key '" + opt.string_key + "'");
    }
    if (FindOption(opt.string_key)) {
      try {
        // A noise file named in a study file is found beside that file.
        std::string resolved = value;
        if (opt.string_key == "sensor.noise_file" && !value.empty() && value.front() != '/') {
          const std::filesystem::path dir = std::filesystem::path(path).parent_path();
          if (!dir.empty()) resolved = (dir / value).string();
        }
        SetOption(params, opt.string_key, resolved);
      } catch (const std::invalid_argument& e) {
        throw UsageError(line_of(opt.string_key) + ": " + e.what());
      }
    } else {
      for_command.options.push_back(opt);
    }
  }
  if (command && command_options) {
    try {
      po::store(for_command, *command);
    } catch (const po::error& e) {
      throw UsageError(path + ": " + e.what());
    }
  }
}

}  // namespace

po::options_description ModelOptionsDescription() {
  po::options_description d("Model options (also INI keys: [section] key = value)", 120, 60);
  const Params defaults;
  for (const auto& o : SimulateOptions()) {
    std::string help = "[" + o.unit + "] " + o.help;
    if (!o.choices.empty()) help += " (" + o.choices + ")";
    const std::string def = o.get(defaults);
    help += " (default: " + (def.empty() ? std::string("none") : def) + ")";
    d.add_options()(o.name.c_str(), po::value<std::string>()->value_name("X"), help.c_str());
  }
  return d;
}

Params LoadStudyFile(const std::string& path, const Params& base) {
  Params params = base;
  ApplyFile(path, params, nullptr, nullptr, {}, nullptr);
  return params;
}

StudyArgs ParseStudyArgs(const std::vector<std::string>& args, const po::options_description& command_options,
                         const std::vector<std::string>& passthrough_sections) {
  StudyArgs out;
  po::options_description all = StringOptions();
  all.add(command_options);
  po::options_description hidden;
  hidden.add_options()("study", po::value<std::string>(), "study file");
  all.add(hidden);
  po::positional_options_description positional;
  positional.add("study", 1);

  po::parsed_options parsed(&all);
  try {
    parsed = po::command_line_parser(args)
                 .options(all)
                 .positional(positional)
                 .style(po::command_line_style::unix_style & ~po::command_line_style::allow_guessing)
                 .run();
  } catch (const po::too_many_positional_options_error&) {
    throw UsageError("only one study file may be given");
  } catch (const po::error& e) {
    throw UsageError(e.what());
  }
  po::parsed_options for_command(&all);
  std::vector<std::pair<std::string, std::string>> model_overrides;
  std::map<std::string, int> seen;
  for (const auto& opt : parsed.options) {
    if (opt.string_key == "study") {
      if (opt.position_key < 0) throw UsageError("unrecognised option '--study' (the study file is given without a flag)");
      out.study_file = opt.value.front();
    } else if (FindOption(opt.string_key)) {
      if (seen[opt.string_key]++)
        throw UsageError("--" + opt.string_key + " is given more than once");
      model_overrides.emplace_back(opt.string_key, opt.value.empty() ? "" : opt.value.front());
    } else {
      for_command.options.push_back(opt);
    }
  }
  try {
    po::store(for_command, out.command);  // command line first: it wins over the file
  } catch (const po::error& e) {
    throw UsageError(e.what());
  }
  if (!out.study_file.empty())
    ApplyFile(out.study_file, out.params, &command_options, &out.command, passthrough_sections, &out.passthrough);
  for (const auto& [key, value] : model_overrides) {
    try {
      SetOption(out.params, key, value);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--") + e.what());
    }
  }
  try {
    po::notify(out.command);
  } catch (const po::error& e) {
    throw UsageError(e.what());
  }
  return out;
}

}  // namespace tra

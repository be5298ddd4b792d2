#include "io/options.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <stdexcept>

#include "io/text.hpp"

namespace tra {

std::string FormatDouble(double v) {
  char buf[40];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

double ParseDouble(const std::string& what, const std::string& text) {
  const char* begin = text.c_str();
  while (*begin == ' ' || *begin == '\t') ++begin;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  while (end && (*end == ' ' || *end == '\t' || *end == '\r')) ++end;
  if (end == begin || *end != '\0')
    throw std::invalid_argument(what + " must be a number, is '" + text + "'");
  if (!std::isfinite(v)) throw std::invalid_argument(what + " must be a finite number, is '" + text + "'");
  if (errno == ERANGE && std::fabs(v) > 1.0)
    throw std::invalid_argument(what + " is out of the range of a double: '" + text + "'");
  return v;
}

long ParseLong(const std::string& what, const std::string& text) {
  const char* begin = text.c_str();
  while (*begin == ' ' || *begin == '\t') ++begin;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(begin, &end, 10);
  while (end && (*end == ' ' || *end == '\t' || *end == '\r')) ++end;
  if (end == begin || *end != '\0' || errno == ERANGE)
    throw std::invalid_argument(what + " must be an integer, is '" + text + "'");
  return v;
}

namespace {


template <class Section>
OptionSpec RealOption(std::string name, std::string unit, std::string help, Section Params::*section,
                      double Section::*field) {
  OptionSpec o;
  o.name = name;
  o.unit = std::move(unit);
  o.help = std::move(help);
  o.set = [name, section, field](Params& p, const std::string& v) { (p.*section).*field = ParseDouble(name, v); };
  o.get = [section, field](const Params& p) { return FormatDouble((p.*section).*field); };
  o.json = [section, field](const Params& p) { return nlohmann::json((p.*section).*field); };
  return o;
}

template <class Section, class Enum>
OptionSpec EnumOption(std::string name, std::string help, Section Params::*section, Enum Section::*field,
                      std::vector<std::pair<std::string, Enum>> names) {
  OptionSpec o;
  o.name = name;
  o.unit = "-";
  o.help = std::move(help);
  for (size_t i = 0; i < names.size(); ++i) o.choices += (i ? "|" : "") + names[i].first;
  const std::string choices = o.choices;
  o.set = [name, section, field, names, choices](Params& p, const std::string& v) {
    const std::string t = Trim(v);
    for (const auto& [text, value] : names) {
      if (t == text) {
        (p.*section).*field = value;
        return;
      }
    }
    throw std::invalid_argument(name + " must be one of " + choices + ", is '" + v + "'");
  };
  o.get = [section, field, names](const Params& p) {
    for (const auto& [text, value] : names)
      if ((p.*section).*field == value) return text;
    return std::string("?");
  };
  auto get = o.get;
  o.json = [get](const Params& p) { return nlohmann::json(get(p)); };
  return o;
}

std::vector<OptionSpec> MakeOptions() {
  using P = Params;
  std::vector<OptionSpec> o;
  o.push_back(RealOption("plant.l", "m", "half wing span, the thrust's lever arm", &P::plant, &PlantParams::l));
  o.push_back(RealOption("plant.J_b", "kg m^2", "body inertia (thrust split dT = u_a J_b only)", &P::plant,
                         &PlantParams::J_b));
  o.push_back(RealOption("plant.g", "m/s^2", "gravity", &P::plant, &PlantParams::g));

  o.push_back(RealOption("mass.m", "kg", "sliding mass", &P::mass, &MassParams::m));
  o.push_back(RealOption("mass.J_m", "kg m^2", "inertia in f_r = l_m m g cos(phi) / J_m", &P::mass, &MassParams::J_m));
  o.push_back(RealOption("mass.l_init", "m", "initial position of the mass", &P::mass, &MassParams::l_init));
  o.push_back(RealOption("mass.v_init", "m/s", "initial velocity of the mass", &P::mass, &MassParams::v_init));
  o.push_back(RealOption("mass.mu_k", "-", "kinetic friction coefficient", &P::mass, &MassParams::mu_k));
  o.push_back(RealOption("mass.mu_s", "-", "static friction coefficient (coulomb)", &P::mass, &MassParams::mu_s));
  o.push_back(RealOption("mass.l_max", "m", "end stops at |l_m| = l_max", &P::mass, &MassParams::l_max));
  o.push_back(EnumOption("mass.friction",
                         "coulomb: stick-slip with stiction; paper: literal eq. 27 a_m = g sin - mu_k g cos",
                         &P::mass, &MassParams::friction,
                         std::vector<std::pair<std::string, Friction>>{{"coulomb", Friction::kCoulomb},
                                                                       {"paper", Friction::kPaper}}));

  o.push_back(RealOption("actuator.u_max", "rad/s^2", "actuator limit, u_a = clamp(u_cmd, -u_max, u_max)",
                         &P::actuator, &ActuatorParams::u_max));

  o.push_back(EnumOption("controller.type", "controller", &P::controller, &ControllerParams::type,
                         std::vector<std::pair<std::string, ControllerType>>{{"pid", ControllerType::kPid},
                                                                             {"aismc", ControllerType::kAismc}}));
  o.push_back(RealOption("controller.sample_time", "s", "sample time Ts of the zero-order-hold controller; 0 = continuous",
                         &P::controller, &ControllerParams::sample_time));
  o.push_back(RealOption("controller.kP", "1/s^2", "PID proportional gain", &P::controller, &ControllerParams::kP));
  o.push_back(RealOption("controller.kI", "1/s^3", "PID integral gain", &P::controller, &ControllerParams::kI));
  o.push_back(RealOption("controller.kD", "1/s", "PID derivative gain", &P::controller, &ControllerParams::kD));
  o.push_back(RealOption("controller.k1", "1/s", "AISMC surface gain on e", &P::controller, &ControllerParams::k1));
  o.push_back(RealOption("controller.k2", "1/s^2", "AISMC surface gain on the integral of e", &P::controller,
                         &ControllerParams::k2));
  o.push_back(RealOption("controller.C", "rad/s^2", "AISMC switching gain", &P::controller, &ControllerParams::C));
  o.push_back(RealOption("controller.Gamma", "rad/s", "AISMC boundary layer of sat(s, Gamma)", &P::controller,
                         &ControllerParams::Gamma));
  o.push_back(RealOption("controller.gamma", "1/s", "AISMC adaptation gain, f_hat' = gamma s", &P::controller,
                         &ControllerParams::gamma));
  o.push_back(EnumOption("controller.adaptation",
                         "f_hat law: gradient f_hat' = gamma s; algebraic f_hat = s; none f_hat = 0", &P::controller,
                         &ControllerParams::adaptation,
                         std::vector<std::pair<std::string, Adaptation>>{{"gradient", Adaptation::kGradient},
                                                                         {"algebraic", Adaptation::kAlgebraic},
                                                                         {"none", Adaptation::kNone}}));
  o.push_back(EnumOption("controller.switching", "AISMC switching function: sat(s, Gamma) or sign(s)",
                         &P::controller, &ControllerParams::switching,
                         std::vector<std::pair<std::string, Switching>>{{"sat", Switching::kSat},
                                                                        {"sign", Switching::kSign}}));
  o.push_back(RealOption("controller.f_hat_init", "rad/s^2", "initial disturbance estimate", &P::controller,
                         &ControllerParams::f_hat_init));

  o.push_back(RealOption("sensor.noise_std_deg", "deg", "standard deviation of the angle noise", &P::sensor,
                         &SensorParams::noise_std_deg));
  o.push_back(RealOption("sensor.rate_noise_std_deg", "deg/s", "standard deviation of the gyro noise", &P::sensor,
                         &SensorParams::rate_noise_std_deg));
  {
    OptionSpec s;
    s.name = "sensor.seed";
    s.unit = "-";
    s.help = "seed of the noise stream (mt19937_64)";
    s.set = [](Params& p, const std::string& v) {
      const std::string t = Trim(v);
      if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t.size() > 20)
        throw std::invalid_argument("sensor.seed must be a non-negative integer, is '" + v + "'");
      errno = 0;
      const unsigned long long seed = std::strtoull(t.c_str(), nullptr, 10);
      if (errno == ERANGE) throw std::invalid_argument("sensor.seed must be below 2^64, is '" + v + "'");
      p.sensor.seed = seed;
    };
    s.get = [](const Params& p) { return std::to_string(p.sensor.seed); };
    s.json = [](const Params& p) { return nlohmann::json(p.sensor.seed); };
    o.push_back(s);
  }
  {
    OptionSpec s;
    s.name = "sensor.noise_file";
    s.unit = "-";
    s.help = "replay noise from CSV k,n_phi,n_rate (radians) instead of generating it";
    s.set = [](Params& p, const std::string& v) { p.sensor.noise_file = Trim(v); };
    s.get = [](const Params& p) { return p.sensor.noise_file; };
    s.json = [](const Params& p) { return nlohmann::json(p.sensor.noise_file); };
    o.push_back(s);
  }

  o.push_back(EnumOption("reference.type", "constant: phi_d = value; cosine: offset + amplitude cos(omega t)",
                         &P::reference, &ReferenceParams::type,
                         std::vector<std::pair<std::string, ReferenceType>>{{"constant", ReferenceType::kConstant},
                                                                            {"cosine", ReferenceType::kCosine}}));
  o.push_back(RealOption("reference.value_deg", "deg", "constant reference", &P::reference, &ReferenceParams::value_deg));
  o.push_back(RealOption("reference.amplitude_deg", "deg", "cosine amplitude", &P::reference,
                         &ReferenceParams::amplitude_deg));
  o.push_back(RealOption("reference.omega", "rad/s", "cosine angular frequency", &P::reference, &ReferenceParams::omega));
  o.push_back(RealOption("reference.offset_deg", "deg", "cosine offset", &P::reference, &ReferenceParams::offset_deg));

  o.push_back(RealOption("sim.t_end", "s", "end time", &P::sim, &SimParams::t_end));
  o.push_back(RealOption("sim.phi0_deg", "deg", "initial roll angle", &P::sim, &SimParams::phi0_deg));
  o.push_back(RealOption("sim.phi_dot0", "rad/s", "initial roll rate", &P::sim, &SimParams::phi_dot0));
  o.push_back(RealOption("sim.output_dt", "s", "output grid of the continuous mode", &P::sim, &SimParams::output_dt));
  o.push_back(RealOption("sim.rtol", "-", "relative tolerance of the integrator", &P::sim, &SimParams::rtol));
  o.push_back(RealOption("sim.atol", "SI", "absolute tolerance of the integrator", &P::sim, &SimParams::atol));
  o.push_back(EnumOption("sim.method",
                         "integrator: adams or bdf = CVODE's linear multistep methods; dopri5 = explicit "
                         "Dormand-Prince 5(4) with the same event location",
                         &P::sim, &SimParams::method,
                         std::vector<std::pair<std::string, Method>>{
                             {"adams", Method::kAdams}, {"bdf", Method::kBdf}, {"dopri5", Method::kDopri5}}));
  o.push_back(EnumOption("sim.hold",
                         "sampled mode: exact = the held command's part of phi integrated exactly, CVODE keeps its "
                         "history across samples; restart = CVODE restarted at every sample",
                         &P::sim, &SimParams::hold,
                         std::vector<std::pair<std::string, HoldMethod>>{{"exact", HoldMethod::kExact},
                                                                         {"restart", HoldMethod::kRestart}}));
  return o;
}

}  // namespace

const std::vector<OptionSpec>& SimulateOptions() {
  static const std::vector<OptionSpec> options = MakeOptions();
  return options;
}

const OptionSpec* FindOption(const std::string& name) {
  for (const auto& o : SimulateOptions())
    if (o.name == name) return &o;
  return nullptr;
}

void SetOption(Params& params, const std::string& name, const std::string& value) {
  const OptionSpec* o = FindOption(name);
  if (!o) throw std::invalid_argument(name + ": unknown option");
  o->set(params, value);
}

nlohmann::json ResolvedParameters(const Params& params) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& o : SimulateOptions()) {
    const size_t dot = o.name.find('.');
    out[o.name.substr(0, dot)][o.name.substr(dot + 1)] = o.json(params);
  }
  return out;
}

std::string ToIni(const Params& params) {
  std::ostringstream os;
  std::string section;
  for (const auto& o : SimulateOptions()) {
    const size_t dot = o.name.find('.');
    const std::string sec = o.name.substr(0, dot);
    if (sec != section) {
      os << (section.empty() ? "" : "\n") << "[" << sec << "]\n";
      section = sec;
    }
    const std::string value = o.get(params);
    if (o.name == "sensor.noise_file" && value.empty()) continue;
    os << o.name.substr(dot + 1) << " = " << value << "\n";
  }
  return os.str();
}

}  // namespace tra

#include "model/options.hpp"

namespace tra {

const std::vector<std::pair<std::string, ControllerType>>& ControllerChoices() {
  static const std::vector<std::pair<std::string, ControllerType>> choices = {{"pid", ControllerType::kPid},
                                                                              {"aismc", ControllerType::kAismc}};
  return choices;
}

const std::vector<ControllerGain>& ControllerGains() {
  using C = ControllerParams;
  using config::Bounds;
  const ControllerType pid = ControllerType::kPid, aismc = ControllerType::kAismc;
  static const std::vector<ControllerGain> gains = {
      {"kP", "1/s^2", "PID proportional gain", pid, &C::kP, Bounds::NonNegative()},
      {"kI", "1/s^3", "PID integral gain", pid, &C::kI, Bounds::NonNegative()},
      {"kD", "1/s", "PID derivative gain", pid, &C::kD, Bounds::NonNegative()},
      {"k1", "1/s", "AISMC surface gain on e", aismc, &C::k1, Bounds::Positive()},
      {"k2", "1/s^2", "AISMC surface gain on the integral of e", aismc, &C::k2, Bounds::Positive()},
      {"C", "rad/s^2", "AISMC switching gain", aismc, &C::C, Bounds::NonNegative()},
      {"Gamma", "rad/s", "AISMC boundary layer of sat(s, Gamma)", aismc, &C::Gamma, Bounds::Positive()},
      {"gamma", "1/s", "AISMC adaptation gain, f_hat' = gamma s", aismc, &C::gamma, Bounds::NonNegative()},
  };
  return gains;
}

namespace {

using config::Bounds;
using config::Field;
using P = Params;

// Sanity bound of every gain's magnitude: far beyond any tuning, and small
// enough that products with the states and the limits stay finite.
constexpr double kMaxGain = 1e9;

// A gain's option: finite and within the sanity bound always, and its rule
// with the controller whose law it enters ("> 0 with controller.type=aismc").
ParamsOption Gain(const ControllerGain& g) {
  const std::string name = "controller." + g.name;
  ParamsOption o = config::Real<P>(name, g.unit, g.help, Field(&P::controller, g.field),
                                   Bounds::Closed(-kMaxGain, kMaxGain));
  o.rule = g.rule.Text() + " with controller.type=" + ControllerName(g.controller) + ", <= 1e9";
  const auto sanity = o.check;
  o.check = [sanity, name, g](const P& p) {
    sanity(p);
    if (p.controller.type != g.controller) return;
    const std::string broken = g.rule.Broken(p.controller.*(g.field));
    if (!broken.empty()) config::Fail(name, broken, p.controller.*(g.field));
  };
  return o;
}

std::vector<ParamsOption> Gains(ControllerType type) {
  std::vector<ParamsOption> out;
  for (const ControllerGain& g : ControllerGains())
    if (g.controller == type) out.push_back(Gain(g));
  return out;
}

// An option of the realistic actuator and controller (docs/model.md 7): written
// into the INI echoes and the resolved parameters only when `set` says it
// differs from its ideal default, so that a study that leaves it alone gives
// the outputs of the paper's model byte for byte.
ParamsOption AtDefault(ParamsOption o, std::function<bool(const P&)> set) {
  o.in_ini = set;
  o.in_json = std::move(set);
  return o;
}

std::vector<ParamsOption> PlantAndMass() {
  using config::Real;
  return {
      Real<P>("plant.l", "m", "half wing span, the thrust's lever arm", Field(&P::plant, &PlantParams::l),
              Bounds::Positive().AtMost(1e3)),
      Real<P>("plant.J_b", "kg m^2", "body inertia (thrust split dT = u_a J_b only)",
              Field(&P::plant, &PlantParams::J_b), Bounds::Positive().AtMost(1e9)),
      Real<P>("plant.g", "m/s^2", "gravity", Field(&P::plant, &PlantParams::g), Bounds::Positive().AtMost(1e3)),
      Real<P>("mass.m", "kg", "sliding mass", Field(&P::mass, &MassParams::m), Bounds::Closed(0, 1e6)),
      Real<P>("mass.J_m", "kg m^2", "inertia in f_r = l_m m g cos(phi) / J_m", Field(&P::mass, &MassParams::J_m),
              Bounds::Positive().AtMost(1e9)),
      Real<P>("mass.l_init", "m", "initial position of the mass (|l_init| <= mass.l_max)",
              Field(&P::mass, &MassParams::l_init)),
      Real<P>("mass.v_init", "m/s", "initial velocity of the mass", Field(&P::mass, &MassParams::v_init),
              Bounds::Closed(-1e3, 1e3)),
      Real<P>("mass.mu_k", "-", "kinetic friction coefficient", Field(&P::mass, &MassParams::mu_k),
              Bounds::Closed(0, 10)),
      Real<P>("mass.mu_s", "-", "static friction coefficient (coulomb; >= mass.mu_k)",
              Field(&P::mass, &MassParams::mu_s), Bounds::Closed(0, 10)),
      Real<P>("mass.l_max", "m",
              "end stops at |l_m| = l_max (0.1 mm at least: a shorter travel is no sliding mass)",
              Field(&P::mass, &MassParams::l_max), Bounds::Closed(1e-4, 1e3)),
      config::Choice<P, Friction>("mass.friction",
                                  "coulomb: stick-slip with stiction; paper: literal eq. 27 a_m = g sin - mu_k g cos",
                                  Field(&P::mass, &MassParams::friction),
                                  {{"coulomb", Friction::kCoulomb}, {"paper", Friction::kPaper}}),
      Real<P>("actuator.u_max", "rad/s^2", "actuator limit, u_a = clamp(u_cmd, -u_max, u_max)",
              Field(&P::actuator, &ActuatorParams::u_max), Bounds::Positive().AtMost(1e9)),
      AtDefault(Real<P>("actuator.effectiveness", "-",
                        "rotor effectiveness eta, phi'' = l eta u_a + f_r (the controller does not know it)",
                        Field(&P::actuator, &ActuatorParams::effectiveness), Bounds::Positive().AtMost(1e3)),
                [](const P& p) { return p.actuator.effectiveness != 1.0; }),
      AtDefault(Real<P>("actuator.tau", "s", "first-order lag, u_a' = (clamp(u_cmd) - u_a) / tau, u_a(0) = 0; 0 = none",
                        Field(&P::actuator, &ActuatorParams::tau), Bounds::NonNegative().AtMost(1e3)),
                [](const P& p) { return p.actuator.tau != 0.0; }),
  };
}

std::vector<ParamsOption> Controller() {
  using C = ControllerParams;
  std::vector<ParamsOption> out = {
      config::Choice<P, ControllerType>("controller.type", "controller", Field(&P::controller, &C::type),
                                        ControllerChoices()),
      config::Real<P>("controller.sample_time", "s", "sample time Ts of the zero-order-hold controller; 0 = continuous",
                      Field(&P::controller, &C::sample_time), Bounds::Closed(0, 1e3))};
  for (const ControllerType type : {ControllerType::kPid, ControllerType::kAismc})
    for (auto& o : Gains(type)) out.push_back(std::move(o));
  std::vector<ParamsOption> rest = {
      config::Choice<P, Adaptation>("controller.adaptation",
                                    "f_hat law: gradient f_hat' = gamma s; algebraic f_hat = s; none f_hat = 0",
                                    Field(&P::controller, &C::adaptation),
                                    {{"gradient", Adaptation::kGradient},
                                     {"algebraic", Adaptation::kAlgebraic},
                                     {"none", Adaptation::kNone}}),
      config::Choice<P, Switching>("controller.switching", "AISMC switching function: sat(s, Gamma) or sign(s)",
                                   Field(&P::controller, &C::switching),
                                   {{"sat", Switching::kSat}, {"sign", Switching::kSign}}),
      config::Real<P>("controller.f_hat_init", "rad/s^2", "initial disturbance estimate",
                      Field(&P::controller, &C::f_hat_init), Bounds::Closed(-1e9, 1e9)),
      AtDefault(config::Integer<P, long>("controller.delay_samples", "samples",
                                         "computation delay: the command of t_k is applied from t_(k+d), 0 before; "
                                         "sampled mode only",
                                         Field(&P::controller, &C::delay_samples), Bounds::Closed(0, 100000)),
                [](const P& p) { return p.controller.delay_samples != 0; }),
  };
  for (auto& o : rest) out.push_back(std::move(o));
  return out;
}

std::vector<ParamsOption> SensorAndReference() {
  using config::Real;
  ParamsOption noise_file = config::Text<P>("sensor.noise_file", "-",
                                            "replay noise from CSV k,n_phi,n_rate (radians) instead of generating it",
                                            Field(&P::sensor, &SensorParams::noise_file));
  noise_file.path = config::PathKind::kFile;
  noise_file.in_ini = [](const P& p) { return !p.sensor.noise_file.empty(); };
  // Written to INI echoes only when set, so that studies without a phase read as before.
  ParamsOption phase = Real<P>("reference.phase_deg", "deg", "cosine phase: offset + amplitude cos(omega t + phase)",
                               Field(&P::reference, &ReferenceParams::phase_deg), Bounds::Closed(-360, 360));
  phase.in_ini = [](const P& p) { return p.reference.phase_deg != 0.0; };
  return {
      Real<P>("sensor.noise_std_deg", "deg", "standard deviation of the angle noise",
              Field(&P::sensor, &SensorParams::noise_std_deg), Bounds::Closed(0, 180)),
      Real<P>("sensor.rate_noise_std_deg", "deg/s", "standard deviation of the gyro noise",
              Field(&P::sensor, &SensorParams::rate_noise_std_deg), Bounds::Closed(0, 1e4)),
      config::Integer<P, std::uint64_t>("sensor.seed", "-", "seed of the noise stream (mt19937_64)",
                                        Field(&P::sensor, &SensorParams::seed)),
      noise_file,
      config::Choice<P, ReferenceType>("reference.type",
                                       "constant: phi_d = value; cosine: offset + amplitude cos(omega t + phase)",
                                       Field(&P::reference, &ReferenceParams::type),
                                       {{"constant", ReferenceType::kConstant}, {"cosine", ReferenceType::kCosine}}),
      Real<P>("reference.value_deg", "deg", "constant reference", Field(&P::reference, &ReferenceParams::value_deg),
              Bounds::Closed(-1e3, 1e3)),
      Real<P>("reference.amplitude_deg", "deg", "cosine amplitude",
              Field(&P::reference, &ReferenceParams::amplitude_deg), Bounds::Closed(-1e3, 1e3)),
      Real<P>("reference.omega", "rad/s", "cosine angular frequency", Field(&P::reference, &ReferenceParams::omega),
              Bounds::Closed(-1e4, 1e4)),
      Real<P>("reference.offset_deg", "deg", "cosine offset", Field(&P::reference, &ReferenceParams::offset_deg),
              Bounds::Closed(-1e3, 1e3)),
      phase,
  };
}

// The continuous mode's step budget: echoed (INI, JSON) only when it is not
// the default, since it changes no result that completes.
ParamsOption MaxSteps() {
  ParamsOption o = config::Integer<P, long>(
      "sim.max_steps", "-",
      "integrator steps a continuous run (controller.sample_time = 0) may take before it fails with exit 3",
      Field(&P::sim, &SimParams::max_steps), Bounds::Closed(1000, 1e12));
  o.in_ini = [](const P& p) { return p.sim.max_steps != SimParams{}.max_steps; };
  o.in_json = o.in_ini;
  return o;
}

// The options to differentiate by: echoed only when given.
ParamsOption Sensitivity() {
  ParamsOption o = config::Text<P>(
      "sim.sensitivity", "-",
      "tra simulate: comma-separated numeric options (e.g. mass.mu_k,controller.k1) whose exact derivatives are "
      "written (sensitivity.csv, summary.json gradient): by the variational equations with dopri5, by CVODES's "
      "forward sensitivities with adams and bdf",
      Field(&P::sim, &SimParams::sensitivity));
  o.rule = "empty, or up to 8 distinct numeric options of the dynamics";
  o.in_ini = [](const P& p) { return !p.sim.sensitivity.empty(); };
  o.in_json = o.in_ini;
  return o;
}

// The ensembles' lanes: echoed only when not auto, since they change no result.
ParamsOption Lanes() {
  ParamsOption o = config::Choice<P, int>(
      "sim.lanes",
      "ensembles (montecarlo, Sobol, worstcase, optimize and pareto sample sets): sampled sim.method=dopri5 runs "
      "stepped together in the CPU's vector lanes, bit for bit the results of one at a time; auto = the widest the "
      "CPU offers (8 with AVX-512, 4 with AVX2, 2 with SSE2), 1 = one run at a time",
      Field(&P::sim, &SimParams::lanes), {{"auto", 0}, {"1", 1}, {"2", 2}, {"4", 4}, {"8", 8}});
  o.in_ini = [](const P& p) { return p.sim.lanes != SimParams{}.lanes; };
  o.in_json = [](const P&) { return false; };  // a summary's parameters are the result's; the lanes are not
  return o;
}

std::vector<ParamsOption> Integration() {
  using config::Real;
  using S = SimParams;
  return {
      Real<P>("sim.t_end", "s", "end time", Field(&P::sim, &S::t_end), Bounds::Positive().AtMost(1e6)),
      Real<P>("sim.phi0_deg", "deg", "initial roll angle", Field(&P::sim, &S::phi0_deg), Bounds::Closed(-1e3, 1e3)),
      Real<P>("sim.phi_dot0", "rad/s", "initial roll rate", Field(&P::sim, &S::phi_dot0), Bounds::Closed(-1e4, 1e4)),
      // Echoed only with the continuous controller: a sampled run has one row per sample and uses none.
      AtDefault(Real<P>("sim.output_dt", "s",
                        "output grid of the continuous mode (controller.sample_time = 0); a sampled run writes one "
                        "row per sample and refuses any other value",
                        Field(&P::sim, &S::output_dt), Bounds::Positive().AtMost(1e3)),
                [](const P& p) { return p.continuous(); }),
      Real<P>("sim.rtol", "-", "relative tolerance of the integrator", Field(&P::sim, &S::rtol),
              Bounds::Positive().Below(1e-2)),
      Real<P>("sim.atol", "SI", "absolute tolerance of the integrator", Field(&P::sim, &S::atol),
              Bounds::Positive().Below(1e-2)),
      config::Choice<P, Method>("sim.method",
                                "integrator: adams or bdf = CVODE's linear multistep methods; dopri5 = explicit "
                                "Dormand-Prince 5(4) with the same event location",
                                Field(&P::sim, &S::method),
                                {{"adams", Method::kAdams}, {"bdf", Method::kBdf}, {"dopri5", Method::kDopri5}}),
      config::Choice<P, HoldMethod>("sim.hold",
                                    "sampled mode: exact = the held command's part of phi integrated exactly, CVODE "
                                    "keeps its history across samples; restart = CVODE restarted at every sample",
                                    Field(&P::sim, &S::hold),
                                    {{"exact", HoldMethod::kExact}, {"restart", HoldMethod::kRestart}}),
      MaxSteps(),
      Lanes(),
      Sensitivity(),
  };
}

config::OptionTable<Params> MakeTable() {
  std::vector<ParamsOption> all;
  for (auto part : {PlantAndMass(), Controller(), SensorAndReference(), Integration()})
    all.insert(all.end(), part.begin(), part.end());
  return config::OptionTable<Params>(std::move(all));
}

}  // namespace

const config::OptionTable<Params>& ModelOptions() {
  static const config::OptionTable<Params> table = MakeTable();
  return table;
}

const ParamsOption* FindOption(const std::string& name) { return ModelOptions().Find(name); }

void SetOption(Params& params, const std::string& name, const std::string& value) {
  ModelOptions().Set(params, name, value);
}

nlohmann::json ResolvedParameters(const Params& params) { return ModelOptions().Json(params); }

std::string ToIni(const Params& params) { return ModelOptions().Ini(params); }

}  // namespace tra

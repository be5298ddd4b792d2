// Reference solver: see reference_solver.hpp for the method. Written from
// shared/MODEL.md only; the section numbers below are that page's.
#include "support/reference_solver.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace tra::testing {
namespace {

// ---------------------------------------------------------------------------
// The 8th-order solution of Dormand & Prince's RK8(5,3) ("DOP853", Hairer,
// Norsett & Wanner, Solving ODEs I, 2nd ed., section II.10), 12 stages. The
// coefficients are the published decimal expansions (as in Hairer's dop853.f).

constexpr int kStages = 12;

constexpr double kC[kStages] = {
    0.0,
    0.526001519587677318785587544488e-01,
    0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510,
    0.281649658092772603273242802490,
    0.333333333333333333333333333333,
    0.25,
    0.307692307692307692307692307692,
    0.651282051282051282051282051282,
    0.6,
    0.857142857142857142857142857142,
    1.0,
};

constexpr double kA[kStages][kStages] = {
    {},
    {5.26001519587677318785587544488e-2},
    {1.97250569845378994544595329183e-2, 5.91751709536136983633785987549e-2},
    {2.95875854768068491816892993775e-2, 0.0, 8.87627564304205475450678981324e-2},
    {2.41365134159266685502369798665e-1, 0.0, -8.84549479328286085344864962717e-1,
     9.24834003261792003115737966543e-1},
    {3.7037037037037037037037037037e-2, 0.0, 0.0, 1.70828608729473871279604482173e-1,
     1.25467687566822425016691814123e-1},
    {3.7109375e-2, 0.0, 0.0, 1.70252211019544039314978060272e-1,
     6.02165389804559606850219397283e-2, -1.7578125e-2},
    {3.70920001185047927108779319836e-2, 0.0, 0.0, 1.70383925712239993810214054705e-1,
     1.07262030446373284651809199168e-1, -1.53194377486244017527936158236e-2,
     8.27378916381402288758473766002e-3},
    {6.24110958716075717114429577812e-1, 0.0, 0.0, -3.36089262944694129406857109825,
     -8.68219346841726006818189891453e-1, 2.75920996994467083049415600797e1,
     2.01540675504778934086186788979e1, -4.34898841810699588477366255144e1},
    {4.77662536438264365890433908527e-1, 0.0, 0.0, -2.48811461997166764192642586468,
     -5.90290826836842996371446475743e-1, 2.12300514481811942347288949897e1,
     1.52792336328824235832596922938e1, -3.32882109689848629194453265587e1,
     -2.03312017085086261358222928593e-2},
    {-9.3714243008598732571704021658e-1, 0.0, 0.0, 5.18637242884406370830023853209,
     1.09143734899672957818500254654, -8.14978701074692612513997267357,
     -1.85200656599969598641566180701e1, 2.27394870993505042818970056734e1,
     2.49360555267965238987089396762, -3.0467644718982195003823669022},
    {2.27331014751653820792359768449, 0.0, 0.0, -1.05344954667372501984066689879e1,
     -2.00087205822486249909675718444, -1.79589318631187989172765950534e1,
     2.79488845294199600508499808837e1, -2.85899827713502369474065508674,
     -8.87285693353062954433549289258, 1.23605671757943030647266201528e1,
     6.43392746015763530355970484046e-1},
};

constexpr double kB[kStages] = {
    5.42937341165687622380535766363e-2,
    0.0,
    0.0,
    0.0,
    0.0,
    4.45031289275240888144113950566,
    1.89151789931450038304281599044,
    -5.8012039600105847814672114227,
    3.1116436695781989440891606237e-1,
    -1.52160949662516078556178806805e-1,
    2.01365400804030348374776537501e-1,
    4.47106157277725905176885569043e-2,
};

// ---------------------------------------------------------------------------
// State of the ODE. The controller states (I, f_hat) and the effort integral
// only move with the continuous controller; in sampled mode their
// derivatives are zero and the controller keeps its own discrete states.

constexpr int kDim = 7;
using State = std::array<double, kDim>;
enum : int { kPhi = 0, kOmega, kLm, kVm, kInt, kFhat, kEffort };

/// Mass modes. Coulomb uses the first five, paper the last three.
enum class MassMode {
  kSlipPlus,      ///< coulomb, slipping toward +l
  kSlipMinus,     ///< coulomb, slipping toward -l
  kStuck,         ///< coulomb, stuck away from the stops
  kStuckAtPlus,   ///< coulomb, stuck at +l_max: may only break toward -l
  kStuckAtMinus,  ///< coulomb, stuck at -l_max: may only break toward +l
  kFree,          ///< paper, moving freely by eq. 27
  kAtPlusStop,    ///< paper, resting against +l_max
  kAtMinusStop,   ///< paper, resting against -l_max
};

/// Event functions; each triggers when it rises through zero.
enum class EventId {
  kVelocityZero,   ///< coulomb slipping: v_m reaches 0
  kStopPlus,       ///< l_m reaches +l_max
  kStopMinus,      ///< l_m reaches -l_max
  kBreakPlus,      ///< coulomb stuck: sin phi - mu_s cos phi rises through 0
  kBreakMinus,     ///< coulomb stuck: -sin phi - mu_s cos phi rises through 0
  kLeavePlusStop,  ///< paper at +l_max: a_m turns inward (-a_m rises through 0)
  kLeaveMinusStop, ///< paper at -l_max: a_m turns inward
  kClampEnter,     ///< continuous: |u_cmd| rises through u_max (branch linear -> +-1)
  kClampEnterNeg,
  kClampLeave,     ///< continuous: |u_cmd| falls through u_max (branch +-1 -> linear)
  kSatEnter,       ///< continuous, sat: s rises through +Gamma
  kSatEnterNeg,    ///< continuous, sat: s falls through -Gamma
  kSatLeave,       ///< continuous, sat: |s| falls through Gamma
  kCount,
};

constexpr int kMaxEvents = 8;
struct EventValue {
  EventId id;
  double g;
};
struct EventList {
  std::array<EventValue, kMaxEvents> v;
  int n = 0;
  void Add(EventId id, double g) { v[n++] = {id, g}; }
};

double Sign(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }
double Sat(double s, double width) { return std::fabs(s) < width ? s / width : Sign(s); }

/// Commands of the continuous controller at one state.
struct Command {
  double u_cmd = 0, s = 0, f_hat = 0, e = 0, ed = 0;
};

class Solver {
 public:
  Solver(const Params& p, const std::vector<NoiseSample>& noise, const ReferenceOptions& opt)
      : p_(p), noise_(noise), substeps_(opt.substeps) {
    if (substeps_ < 1) throw std::invalid_argument("ReferenceOptions.substeps must be >= 1");
    continuous_ = p.controller.sample_time == 0.0;
    smc_ = p.controller.type == ControllerType::kAismc;
    coulomb_ = p.mass.friction == Friction::kCoulomb;
    if (continuous_ && smc_ && p.controller.switching == Switching::kSign)
      throw std::invalid_argument(
          "reference solver: sign switching with a continuous controller is ill-posed");
    if (coulomb_ && p.mass.mu_k > p.mass.mu_s)
      throw std::invalid_argument("reference solver: coulomb friction needs mu_k <= mu_s");
    step_ = continuous_ ? p.sim.output_dt : p.controller.sample_time;
    if (!(step_ > 0)) throw std::invalid_argument("reference solver: grid step must be > 0");
  }

  ReferenceSolution Run() {
    const long n = std::llround(p_.sim.t_end / step_);
    x_.fill(0.0);
    x_[kPhi] = DegToRad(p_.sim.phi0_deg);
    x_[kOmega] = p_.sim.phi_dot0;
    x_[kLm] = p_.mass.l_init;
    x_[kVm] = p_.mass.v_init;
    InitMass();
    out_.rows.reserve(static_cast<size_t>(n) + 1);
    if (continuous_) {
      RunContinuous(n);
    } else {
      RunSampled(n);
    }
    return std::move(out_);
  }

 private:
  // ---- reference (MODEL.md 2) ---------------------------------------------
  struct Ref {
    double r, rd, rdd;
  };
  Ref Reference(double t) const {
    const auto& ref = p_.reference;
    if (ref.type == ReferenceType::kConstant) return {DegToRad(ref.value_deg), 0.0, 0.0};
    const double a = DegToRad(ref.amplitude_deg), w = ref.omega;
    return {DegToRad(ref.offset_deg) + a * std::cos(w * t), -a * w * std::sin(w * t),
            -a * w * w * std::cos(w * t)};
  }

  // ---- plant (MODEL.md 1) -------------------------------------------------
  double Disturbance(const State& x) const {
    return x[kLm] * p_.mass.m * p_.plant.g * std::cos(x[kPhi]) / p_.mass.J_m;
  }
  double BreakPlus(const State& x) const {
    return std::sin(x[kPhi]) - p_.mass.mu_s * std::cos(x[kPhi]);
  }
  double BreakMinus(const State& x) const {
    return -std::sin(x[kPhi]) - p_.mass.mu_s * std::cos(x[kPhi]);
  }
  /// a_m while slipping toward `dir` (coulomb) or moving freely (paper, dir = +1).
  double SlipAcceleration(const State& x, double dir) const {
    return p_.plant.g * (std::sin(x[kPhi]) - dir * p_.mass.mu_k * std::cos(x[kPhi]));
  }
  double PaperAcceleration(const State& x) const { return SlipAcceleration(x, 1.0); }

  double MassAcceleration(const State& x) const {
    switch (mass_) {
      case MassMode::kSlipPlus: return SlipAcceleration(x, 1.0);
      case MassMode::kSlipMinus: return SlipAcceleration(x, -1.0);
      case MassMode::kFree: return PaperAcceleration(x);
      default: return 0.0;
    }
  }
  bool MassMoves() const {
    return mass_ == MassMode::kSlipPlus || mass_ == MassMode::kSlipMinus ||
           mass_ == MassMode::kFree;
  }
  int MassModeValue(const State& x) const {
    switch (mass_) {
      case MassMode::kSlipPlus: return 1;
      case MassMode::kSlipMinus: return -1;
      case MassMode::kFree: return static_cast<int>(Sign(x[kVm]));
      default: return 0;
    }
  }

  // ---- continuous controller (MODEL.md 4) ---------------------------------
  /// The command at (t, x). `locked`: evaluate the boundary layer on the
  /// branch sat_branch_ (extended smoothly past its kink) instead of by |s|.
  Command ContinuousCommand(double t, const State& x, bool locked) const {
    const auto& c = p_.controller;
    const Ref ref = Reference(t);
    Command cmd;
    cmd.e = x[kPhi] - ref.r;
    cmd.ed = x[kOmega] - ref.rd;
    if (!smc_) {
      cmd.u_cmd = -(c.kP * cmd.e + c.kI * x[kInt] + c.kD * cmd.ed);
      return cmd;
    }
    cmd.s = c.k1 * (cmd.e - e0_) + (cmd.ed - ed0_) + c.k2 * x[kInt];
    cmd.f_hat = FHat(x[kFhat], cmd.s);
    const double sw = locked ? (sat_branch_ == 0 ? cmd.s / c.Gamma : sat_branch_)
                             : Sat(cmd.s, c.Gamma);
    cmd.u_cmd = (-c.k2 * cmd.e - cmd.f_hat + ref.rdd - c.k1 * cmd.ed - c.C * sw) / p_.plant.l;
    return cmd;
  }
  double FHat(double f_hat_state, double s) const {
    switch (p_.controller.adaptation) {
      case Adaptation::kGradient: return f_hat_state;
      case Adaptation::kAlgebraic: return s;
      case Adaptation::kNone: return 0.0;
    }
    return 0.0;
  }
  double Clamp(double u) const {
    const double m = p_.actuator.u_max;
    return u > m ? m : (u < -m ? -m : u);
  }
  /// Actuator output on the locked clamp branch.
  double LockedActuator(double u_cmd) const {
    return clamp_branch_ == 0 ? u_cmd : clamp_branch_ * p_.actuator.u_max;
  }

  // ---- right-hand side and events -----------------------------------------
  State Derivative(double t, const State& x) const {
    State d{};
    double u_a = u_hold_;
    if (continuous_) {
      const Command cmd = ContinuousCommand(t, x, true);
      u_a = LockedActuator(cmd.u_cmd);
      d[kInt] = cmd.e;
      if (smc_ && p_.controller.adaptation == Adaptation::kGradient)
        d[kFhat] = p_.controller.gamma * cmd.s;
      d[kEffort] = u_a * u_a;
    }
    d[kPhi] = x[kOmega];
    d[kOmega] = p_.plant.l * u_a + Disturbance(x);
    if (MassMoves()) {
      d[kLm] = x[kVm];
      d[kVm] = MassAcceleration(x);
    }
    return d;
  }

  EventList Events(double t, const State& x) const {
    EventList ev;
    const double lmax = p_.mass.l_max;
    switch (mass_) {
      case MassMode::kSlipPlus:
        ev.Add(EventId::kVelocityZero, -x[kVm]);
        ev.Add(EventId::kStopPlus, x[kLm] - lmax);
        break;
      case MassMode::kSlipMinus:
        ev.Add(EventId::kVelocityZero, x[kVm]);
        ev.Add(EventId::kStopMinus, -lmax - x[kLm]);
        break;
      case MassMode::kStuck:
        ev.Add(EventId::kBreakPlus, BreakPlus(x));
        ev.Add(EventId::kBreakMinus, BreakMinus(x));
        break;
      case MassMode::kStuckAtPlus: ev.Add(EventId::kBreakMinus, BreakMinus(x)); break;
      case MassMode::kStuckAtMinus: ev.Add(EventId::kBreakPlus, BreakPlus(x)); break;
      case MassMode::kFree:
        ev.Add(EventId::kStopPlus, x[kLm] - lmax);
        ev.Add(EventId::kStopMinus, -lmax - x[kLm]);
        break;
      case MassMode::kAtPlusStop: ev.Add(EventId::kLeavePlusStop, -PaperAcceleration(x)); break;
      case MassMode::kAtMinusStop: ev.Add(EventId::kLeaveMinusStop, PaperAcceleration(x)); break;
    }
    if (continuous_) {
      const Command cmd = ContinuousCommand(t, x, true);
      const double m = p_.actuator.u_max;
      if (clamp_branch_ == 0) {
        ev.Add(EventId::kClampEnter, cmd.u_cmd - m);
        ev.Add(EventId::kClampEnterNeg, -m - cmd.u_cmd);
      } else if (clamp_branch_ > 0) {
        ev.Add(EventId::kClampLeave, m - cmd.u_cmd);
      } else {
        ev.Add(EventId::kClampLeave, cmd.u_cmd + m);
      }
      if (smc_) {
        const double gw = p_.controller.Gamma;
        if (sat_branch_ == 0) {
          ev.Add(EventId::kSatEnter, cmd.s - gw);
          ev.Add(EventId::kSatEnterNeg, -gw - cmd.s);
        } else if (sat_branch_ > 0) {
          ev.Add(EventId::kSatLeave, gw - cmd.s);
        } else {
          ev.Add(EventId::kSatLeave, cmd.s + gw);
        }
      }
    }
    return ev;
  }

  State RkStep(double t, const State& x, double h) const {
    std::array<State, kStages> k;
    for (int i = 0; i < kStages; ++i) {
      State xi = x;
      for (int j = 0; j < i; ++j) {
        const double a = kA[i][j];
        if (a == 0.0) continue;
        for (int q = 0; q < kDim; ++q) xi[q] += h * a * k[j][q];
      }
      k[i] = Derivative(t + kC[i] * h, xi);
    }
    State out = x;
    for (int q = 0; q < kDim; ++q) {
      double sum = 0;
      for (int i = 0; i < kStages; ++i) sum += kB[i] * k[i][q];
      out[q] += h * sum;
    }
    return out;
  }

  /// Function i rose through zero between the step start and `now`.
  static bool Fired(const EventList& start, const EventList& now, int i) {
    return start.v[i].g <= 0 && now.v[i].g > 0;
  }
  static bool Triggered(const EventList& start, const EventList& now) {
    for (int i = 0; i < start.n; ++i)
      if (Fired(start, now, i)) return true;
    return false;
  }

  /// Integrates x_ from ta to tb (exact grid instants) with substeps_ equal
  /// steps, locating and applying every event on the way.
  void Integrate(double ta, double tb) {
    double t = ta;
    int j = 0;
    int events_here = 0;
    while (j < substeps_) {
      const double t_target = (j + 1 == substeps_) ? tb : ta + (j + 1) * ((tb - ta) / substeps_);
      const double h = t_target - t;
      if (h <= 0) {
        ++j;
        continue;
      }
      const EventList g0 = Events(t, x_);
      State x1 = RkStep(t, x_, h);
      EventList g1 = Events(t_target, x1);
      if (!Triggered(g0, g1)) {
        Advance(h);
        t = t_target;
        x_ = x1;
        ++j;
        continue;
      }
      // Bisection on the step length: not triggered at a, triggered at b.
      double a = 0, b = h;
      State xb = x1;
      EventList gb = g1;
      const double tol = 2 * std::numeric_limits<double>::epsilon() * (std::fabs(t) + h);
      while (b - a > tol) {
        const double mid = a + 0.5 * (b - a);
        if (!(mid > a && mid < b)) break;
        State xm = RkStep(t, x_, mid);
        EventList gm = Events(t + mid, xm);
        if (Triggered(g0, gm)) {
          b = mid;
          xb = xm;
          gb = gm;
        } else {
          a = mid;
        }
      }
      Advance(b);
      t = (b == h) ? t_target : t + b;
      x_ = xb;
      if (++events_here > 1000)
        throw std::runtime_error("reference solver: events do not let time advance at t = " +
                                 std::to_string(t));
      Handle(t, g0, gb);
    }
  }

  /// Bookkeeping over a completed portion of length dt of a step.
  void Advance(double dt) {
    if (continuous_ && clamp_branch_ != 0) out_.saturated_time += dt;
  }

  // ---- transitions ----------------------------------------------------------
  void Record(double t, EventKind kind) { out_.events.push_back({t, kind}); }

  /// Applies the transitions of every function triggered in [start, now].
  void Handle(double t, const EventList& start, const EventList& now) {
    bool fired[static_cast<int>(EventId::kCount)] = {};
    for (int i = 0; i < start.n; ++i)
      if (Fired(start, now, i)) fired[static_cast<int>(start.v[i].id)] = true;
    auto is = [&](EventId id) { return fired[static_cast<int>(id)]; };

    // The mass: one transition; a stop reached with v = 0 is a stop.
    if (is(EventId::kStopPlus)) {
      EnterStop(t, +1);
    } else if (is(EventId::kStopMinus)) {
      EnterStop(t, -1);
    } else if (is(EventId::kVelocityZero)) {
      VelocityZero(t);
    } else if (is(EventId::kBreakPlus)) {
      Record(t, EventKind::kBreakPlus);
      mass_ = MassMode::kSlipPlus;
    } else if (is(EventId::kBreakMinus)) {
      Record(t, EventKind::kBreakMinus);
      mass_ = MassMode::kSlipMinus;
    } else if (is(EventId::kLeavePlusStop)) {
      Record(t, EventKind::kBreakMinus);
      mass_ = MassMode::kFree;
    } else if (is(EventId::kLeaveMinusStop)) {
      Record(t, EventKind::kBreakPlus);
      mass_ = MassMode::kFree;
    }
    if (is(EventId::kClampEnter)) clamp_branch_ = 1;
    if (is(EventId::kClampEnterNeg)) clamp_branch_ = -1;
    if (is(EventId::kClampLeave)) clamp_branch_ = 0;
    if (is(EventId::kSatEnter)) sat_branch_ = 1;
    if (is(EventId::kSatEnterNeg)) sat_branch_ = -1;
    if (is(EventId::kSatLeave)) sat_branch_ = 0;
  }

  /// Perfectly inelastic impact at the stop `side` (+1: +l_max).
  void EnterStop(double t, int side) {
    x_[kLm] = side * p_.mass.l_max;
    x_[kVm] = 0.0;
    Record(t, side > 0 ? EventKind::kStopPlus : EventKind::kStopMinus);
    SettleAtStop(t, side);
  }

  /// The mass rests at the stop `side`; if it is already pushed inward it
  /// leaves at once (an event at the same time), otherwise it stays.
  void SettleAtStop(double t, int side) {
    const EventKind leave = side > 0 ? EventKind::kBreakMinus : EventKind::kBreakPlus;
    if (coulomb_) {
      const double g_leave = side > 0 ? BreakMinus(x_) : BreakPlus(x_);
      if (g_leave > 0) {
        Record(t, leave);
        mass_ = side > 0 ? MassMode::kSlipMinus : MassMode::kSlipPlus;
      } else {
        mass_ = side > 0 ? MassMode::kStuckAtPlus : MassMode::kStuckAtMinus;
      }
    } else {
      const double inward = -side * PaperAcceleration(x_);
      if (inward > 0) {
        Record(t, leave);
        mass_ = MassMode::kFree;
      } else {
        mass_ = side > 0 ? MassMode::kAtPlusStop : MassMode::kAtMinusStop;
      }
    }
  }

  /// Coulomb: the slipping mass reaches v_m = 0.
  void VelocityZero(double t) {
    x_[kVm] = 0.0;
    if (BreakPlus(x_) <= 0 && BreakMinus(x_) <= 0) {  // |sin phi| <= mu_s cos phi
      Record(t, EventKind::kStick);
      mass_ = MassMode::kStuck;
      return;
    }
    const double dir = Sign(std::sin(x_[kPhi]));
    const MassMode next = dir > 0 ? MassMode::kSlipPlus : MassMode::kSlipMinus;
    if (dir == 0 || next == mass_)
      throw std::runtime_error("reference solver: mass at rest keeps no consistent mode at t = " +
                               std::to_string(t));
    Record(t, EventKind::kReverse);
    mass_ = next;
  }

  /// Initial mode (MODEL.md 1). At a stop: an outward initial velocity is an
  /// impact at t = 0 (event); at rest against a stop the mass stays there
  /// unless it is pushed inward.
  void InitMass() {
    const double lmax = p_.mass.l_max;
    const double v = x_[kVm];
    const int at_stop = x_[kLm] >= lmax ? 1 : (x_[kLm] <= -lmax ? -1 : 0);
    if (at_stop != 0 && v * at_stop > 0) {
      EnterStop(0.0, at_stop);
      return;
    }
    if (at_stop != 0 && v == 0) {
      x_[kLm] = at_stop * lmax;
      const bool pushed_inward =
          coulomb_ ? (at_stop > 0 ? BreakMinus(x_) : BreakPlus(x_)) > 0
                   : -at_stop * PaperAcceleration(x_) > 0;
      if (!pushed_inward) {
        mass_ = coulomb_ ? (at_stop > 0 ? MassMode::kStuckAtPlus : MassMode::kStuckAtMinus)
                         : (at_stop > 0 ? MassMode::kAtPlusStop : MassMode::kAtMinusStop);
        return;
      }
      // pushed inward: the rule away from the stops below gives the inward mode
    }
    if (!coulomb_) {
      mass_ = MassMode::kFree;
      return;
    }
    if (v != 0) {
      mass_ = v > 0 ? MassMode::kSlipPlus : MassMode::kSlipMinus;
    } else if (BreakPlus(x_) <= 0 && BreakMinus(x_) <= 0) {
      mass_ = MassMode::kStuck;
    } else {
      mass_ = std::sin(x_[kPhi]) > 0 ? MassMode::kSlipPlus : MassMode::kSlipMinus;
    }
  }

  // ---- the two drivers ------------------------------------------------------
  TrajectoryRow Row(double t, double phi_ref, double phi_meas, double u_cmd, double s,
                    double f_hat) const {
    TrajectoryRow row;
    row.t = t;
    row.phi = x_[kPhi];
    row.phi_dot = x_[kOmega];
    row.l_m = x_[kLm];
    row.l_m_dot = x_[kVm];
    row.phi_ref = phi_ref;
    row.phi_meas = phi_meas;
    row.u_cmd = u_cmd;
    row.u = Clamp(u_cmd);
    row.s = s;
    row.f_hat = f_hat;
    row.f_r = Disturbance(x_);
    row.mass_mode = MassModeValue(x_);
    return row;
  }

  void RunSampled(long n) {
    const auto& c = p_.controller;
    const double ts = c.sample_time;
    double integral = 0, f_hat_state = c.f_hat_init, e_prev = 0, s_prev = 0;
    double e0 = 0, ed0 = 0;
    long saturated = 0;
    for (long k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) * ts;
      const NoiseSample ns = k < static_cast<long>(noise_.size()) ? noise_[k] : NoiseSample{};
      const double y = x_[kPhi] + ns.n_phi;
      const double r = x_[kOmega] + ns.n_rate;
      const Ref ref = Reference(t);
      const double e = y - ref.r, ed = r - ref.rd;
      if (k == 0) {
        e0 = e;
        ed0 = ed;
      } else {
        integral += ts * e_prev;
        f_hat_state += c.gamma * ts * s_prev;
      }
      double u_cmd, s = 0, f_hat = 0;
      if (!smc_) {
        u_cmd = -(c.kP * e + c.kI * integral + c.kD * ed);
      } else {
        // Grouped so that s_0 is exactly 0 (sign(s_0) = 0 matters with sign switching).
        s = c.k1 * (e - e0) + (ed - ed0) + c.k2 * integral;
        f_hat = FHat(f_hat_state, s);
        const double sw = c.switching == Switching::kSat ? Sat(s, c.Gamma) : Sign(s);
        u_cmd = (-c.k2 * e - f_hat + ref.rdd - c.k1 * ed - c.C * sw) / p_.plant.l;
      }
      out_.rows.push_back(Row(t, ref.r, y, u_cmd, s, f_hat));
      if (k == n) break;
      u_hold_ = Clamp(u_cmd);
      out_.effort += u_hold_ * u_hold_ * ts;
      if (std::fabs(u_cmd) >= p_.actuator.u_max) ++saturated;
      Integrate(t, static_cast<double>(k + 1) * ts);
      e_prev = e;
      s_prev = s;
    }
    out_.saturated_time = ts * static_cast<double>(saturated);
  }

  void RunContinuous(long n) {
    const double dt = p_.sim.output_dt;
    const Ref ref0 = Reference(0.0);
    e0_ = x_[kPhi] - ref0.r;
    ed0_ = x_[kOmega] - ref0.rd;
    x_[kInt] = 0.0;
    x_[kFhat] = (smc_ && p_.controller.adaptation == Adaptation::kGradient)
                    ? p_.controller.f_hat_init
                    : 0.0;
    x_[kEffort] = 0.0;
    {
      const Command cmd = ContinuousCommand(0.0, x_, false);
      const double m = p_.actuator.u_max, gw = p_.controller.Gamma;
      clamp_branch_ = cmd.u_cmd > m ? 1 : (cmd.u_cmd < -m ? -1 : 0);
      sat_branch_ = !smc_ ? 0 : (cmd.s > gw ? 1 : (cmd.s < -gw ? -1 : 0));
    }
    for (long k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) * dt;
      const Command cmd = ContinuousCommand(t, x_, false);
      out_.rows.push_back(Row(t, Reference(t).r, x_[kPhi], cmd.u_cmd, cmd.s, cmd.f_hat));
      if (k == n) break;
      Integrate(t, static_cast<double>(k + 1) * dt);
    }
    out_.effort = x_[kEffort];
  }

  const Params& p_;
  const std::vector<NoiseSample>& noise_;
  int substeps_;
  bool continuous_ = false, smc_ = false, coulomb_ = true;
  double step_ = 0;

  State x_{};
  MassMode mass_ = MassMode::kStuck;
  double u_hold_ = 0;    // sampled: the held actuator output
  int clamp_branch_ = 0; // continuous: -1, 0 (linear), +1
  int sat_branch_ = 0;   // continuous sat: -1, 0 (linear), +1
  double e0_ = 0, ed0_ = 0;
  ReferenceSolution out_;
};

}  // namespace

ReferenceSolution ReferenceSimulate(const Params& p, const std::vector<NoiseSample>& noise,
                                    const ReferenceOptions& opt) {
  return Solver(p, noise, opt).Run();
}

}  // namespace tra::testing

// Runs in lanes (Simulator::RunBatch) against the same runs one at a time
// (Simulator::Run): every row, event, counter and metric bit for bit, with
// the events inside a batch where one lane alone has them, runs of different
// lengths and runs that fail.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "model/events.hpp"
#include "model/params.hpp"
#include "sim/lanes/block.hpp"
#include "sim/simulator.hpp"

namespace tra {
namespace {

bool Same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct Recorded {
  SimResult result;
  std::vector<TrajectoryRow> rows;
  bool threw = false;
  std::string what;
};

void ExpectSameRow(const TrajectoryRow& a, const TrajectoryRow& b, const std::string& where) {
  const double x[] = {a.t, a.phi, a.phi_dot, a.l_m, a.l_m_dot, a.phi_ref, a.phi_meas, a.u_cmd, a.u, a.s, a.f_hat, a.f_r};
  const double y[] = {b.t, b.phi, b.phi_dot, b.l_m, b.l_m_dot, b.phi_ref, b.phi_meas, b.u_cmd, b.u, b.s, b.f_hat, b.f_r};
  for (size_t i = 0; i < sizeof x / sizeof x[0]; ++i)
    ASSERT_TRUE(Same(x[i], y[i])) << where << " column " << i << ": " << x[i] << " vs " << y[i];
  ASSERT_EQ(a.mass_mode, b.mass_mode) << where;
}

void ExpectSame(const Recorded& a, const Recorded& b, const std::string& name) {
  ASSERT_EQ(a.threw, b.threw) << name << ": " << a.what << " / " << b.what;
  if (a.threw) {
    EXPECT_EQ(a.what, b.what) << name;
    return;
  }
  const SimResult& r = a.result;
  const SimResult& s = b.result;
  EXPECT_EQ(r.status, s.status) << name;
  EXPECT_EQ(r.message, s.message) << name;
  EXPECT_TRUE(Same(r.t_fail, s.t_fail)) << name;
  EXPECT_EQ(r.rows, s.rows) << name;
  ASSERT_EQ(a.rows.size(), b.rows.size()) << name;
  for (size_t k = 0; k < a.rows.size(); ++k) ExpectSameRow(a.rows[k], b.rows[k], name + " row " + std::to_string(k));
  ASSERT_EQ(r.events.size(), s.events.size()) << name;
  for (size_t i = 0; i < r.events.size(); ++i) {
    EXPECT_TRUE(Same(r.events[i].t, s.events[i].t)) << name << " event " << i;
    EXPECT_EQ(r.events[i].kind, s.events[i].kind) << name << " event " << i;
  }
  EXPECT_EQ(r.stats.steps, s.stats.steps) << name;
  EXPECT_EQ(r.stats.rhs_evals, s.stats.rhs_evals) << name;
  EXPECT_EQ(r.stats.root_evals, s.stats.root_evals) << name;
  EXPECT_EQ(r.stats.reinits, s.stats.reinits) << name;
  EXPECT_EQ(r.stats.err_test_fails, s.stats.err_test_fails) << name;
  const Metrics& m = r.metrics;
  const Metrics& n = s.metrics;
  for (auto [x, y] : {std::pair{m.rmse_rad, n.rmse_rad}, {m.rmse_deg, n.rmse_deg}, {m.effort, n.effort},
                      {m.tv_u, n.tv_u}, {m.max_abs_u, n.max_abs_u}, {m.saturated_fraction, n.saturated_fraction}})
    EXPECT_TRUE(Same(x, y)) << name << ": " << x << " vs " << y;
  EXPECT_EQ(m.overshoot_pct.has_value(), n.overshoot_pct.has_value()) << name;
  if (m.overshoot_pct && n.overshoot_pct) {
    EXPECT_TRUE(Same(*m.overshoot_pct, *n.overshoot_pct)) << name;
  }
  EXPECT_EQ(m.settling_time.has_value(), n.settling_time.has_value()) << name;
  if (m.settling_time && n.settling_time) {
    EXPECT_TRUE(Same(*m.settling_time, *n.settling_time)) << name;
  }
}

Recorded One(const Params& p, const std::vector<NoiseSample>* noise = nullptr) {
  Recorded out;
  Simulator sim;
  try {
    out.result = sim.Run(p, [&out](const TrajectoryRow& row) { out.rows.push_back(row); }, noise);
  } catch (const std::exception& e) {
    out.threw = true;
    out.what = e.what();
  }
  return out;
}

// Runs the parameter sets in a batch of `lanes` and each alone; expects them equal, returns the batch's.
std::vector<Recorded> ExpectBatchIsOneByOne(const std::vector<Params>& params, int lanes,
                                           const std::vector<const std::vector<NoiseSample>*>& noise = {}) {
  std::vector<Recorded> batch(params.size());
  std::vector<BatchItem> items(params.size());
  for (size_t i = 0; i < params.size(); ++i) {
    items[i].params = &params[i];
    items[i].observer = [&batch, i](const TrajectoryRow& row) { batch[i].rows.push_back(row); };
    if (i < noise.size()) items[i].noise = noise[i];
  }
  Simulator sim;
  sim.RunBatch(items, lanes);
  for (size_t i = 0; i < params.size(); ++i) {
    batch[i].result = items[i].result;
    if (items[i].error) {
      batch[i].threw = true;
      try {
        std::rethrow_exception(items[i].error);
      } catch (const std::exception& e) {
        batch[i].what = e.what();
      }
    }
    const Recorded alone = One(params[i], i < noise.size() ? noise[i] : nullptr);
    ExpectSame(batch[i], alone, "lanes " + std::to_string(lanes) + ", run " + std::to_string(i));
  }
  return batch;
}

Params Dopri5(Params p) {
  p.sim.method = Method::kDopri5;
  return p;
}

// The mass held by friction all along: no event.
Params Held(double t_end = 2.0) {
  Params p = Dopri5(Params{});
  p.mass.mu_k = p.mass.mu_s = 0.9;
  p.sim.t_end = t_end;
  return p;
}

// A cosine reference that makes the mass stick, break away both ways and meet the - stop.
Params StickSlip() {
  Params p = Dopri5(Params{});
  p.reference.type = ReferenceType::kCosine;
  p.reference.amplitude_deg = 12;
  p.reference.omega = 2;
  p.mass.mu_k = 0.1;
  p.mass.mu_s = 0.15;
  p.sim.t_end = 4.0;
  return p;
}

// The mass slipping turns back without stopping at rest.
Params Reversal() {
  Params p = Dopri5(Params{});
  p.reference.type = ReferenceType::kCosine;
  p.reference.amplitude_deg = 15;
  p.reference.omega = 3;
  p.mass.mu_s = 0.1;
  p.sim.t_end = 3.5;
  return p;
}

// Case 1 mirrored: the mass slides to the + stop.
Params StopPlus() {
  Params p = Dopri5(Params{});
  p.sim.phi0_deg = 10;
  p.reference.value_deg = 5;
  p.mass.l_init = 0.1;
  p.sim.t_end = 3.0;
  return p;
}

std::set<EventKind> Kinds(const SimResult& r) {
  std::set<EventKind> kinds;
  for (const MassEvent& e : r.events) kinds.insert(e.kind);
  return kinds;
}

const int kWidths[] = {2, 4, 8};

// Each kind of event in one lane of a batch whose other lanes have none; the lanes of the event runs' have
// other lengths (t_end), so that runs leave the batch at other times and the next run queued takes their lane.
TEST(Lanes, EachEventKindInOneLaneOfABatch) {
  struct Case {
    const char* name;
    Params p;
    std::vector<EventKind> kinds;
  };
  Params paper = StickSlip();
  paper.mass.friction = Friction::kPaper;
  const Case cases[] = {
      {"stick, break-, stop-, break+", StickSlip(), {EventKind::kStick, EventKind::kBreakMinus, EventKind::kStopMinus, EventKind::kBreakPlus}},
      {"reverse", Reversal(), {EventKind::kReverse}},
      {"stop+", StopPlus(), {EventKind::kStopPlus}},
      {"paper friction", paper, {}},
  };
  for (const Case& c : cases) {
    const SimResult alone = One(c.p).result;
    ASSERT_TRUE(alone.ok()) << c.name << ": " << alone.message;
    ASSERT_FALSE(alone.events.empty()) << c.name;
    for (EventKind k : c.kinds) EXPECT_TRUE(Kinds(alone).count(k)) << c.name << ": " << EventName(k);
    for (int width : kWidths) {
      for (int at : {0, width - 1}) {
        std::vector<Params> params;
        for (int j = 0; j < width; ++j) params.push_back(j == at ? c.p : Held(1.0 + 0.25 * j));
        const std::vector<Recorded> batch = ExpectBatchIsOneByOne(params, width);
        for (int j = 0; j < width; ++j)
          EXPECT_EQ(batch[static_cast<size_t>(j)].result.events.empty(), j != at) << c.name << " lane " << j;
      }
    }
  }
}

// Many runs of every kind in a queue longer than the lanes: the mass's parameters, the controllers, the
// actuator (lag, delay, clamp), the hold, the reference, the switching, the sample time and the noise all
// differ from lane to lane, with continuous and CVODE runs among them (run one by one).
TEST(Lanes, AMixedQueueGivesTheRunsOneByOne) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Params> params;
  for (int i = 0; i < 40; ++i) {
    Params p = (i % 3 == 0) ? StickSlip() : Dopri5(Params{});
    p.sim.t_end = 0.01 * std::round(50 + 250 * u(rng));
    p.mass.mu_k = 0.02 + 0.1 * u(rng);
    p.mass.mu_s = p.mass.mu_k + 0.05 * u(rng);
    p.mass.l_init = -0.4 + 0.8 * u(rng);
    p.sensor.seed = static_cast<std::uint64_t>(i + 1);
    p.controller.type = i % 2 ? ControllerType::kPid : ControllerType::kAismc;
    if (i % 5 == 1) p.actuator.tau = 0.01 + 0.02 * u(rng);
    if (i % 7 == 2) p.controller.delay_samples = 2;
    if (i % 4 == 3) p.actuator.u_max = 10;
    if (i % 6 == 4) p.sim.hold = HoldMethod::kRestart;
    if (i % 9 == 5) p.controller.switching = Switching::kSign;
    if (i % 8 == 6) p.controller.sample_time = 0.002;
    if (i % 11 == 7) p.sensor.rate_noise_std_deg = 0.5;
    if (i % 13 == 8) p.mass.friction = Friction::kPaper;
    if (i == 10) p.sim.method = Method::kAdams;
    if (i == 20) {
      p.controller.sample_time = 0;
      p.sensor.noise_std_deg = 0;
    }
    params.push_back(p);
  }
  for (int width : kWidths) {
    const std::vector<Recorded> batch = ExpectBatchIsOneByOne(params, width);
    int ok = 0, events = 0;
    for (const Recorded& r : batch) {
      ok += r.result.ok();
      events += static_cast<int>(r.result.events.size());
    }
    EXPECT_EQ(ok, 40);
    EXPECT_GT(events, 40);
  }
  ExpectBatchIsOneByOne(params, 0);  // auto
}

// Runs that fail among runs that do not: refused parameters, noise too short (thrown, as Run throws), a
// command that becomes non-finite, a step size that collapses; the other lanes go on unchanged.
TEST(Lanes, FailingRunsLeaveTheirLanesToTheOthers) {
  std::vector<Params> params;
  Params bad = Held();
  bad.mass.mu_k = -1;  // refused
  Params diverging = StickSlip();
  diverging.controller.type = ControllerType::kPid;
  diverging.controller.kP = 1e300;
  diverging.actuator.u_max = 1e300;
  Params failing = StickSlip();
  failing.sim.rtol = 1e-15;
  failing.sim.atol = 1e-300;
  params = {Held(), bad, StickSlip(), diverging, Held(3.0), failing, Reversal(), Held(0.5), Held()};
  std::vector<NoiseSample> short_noise(10);
  std::vector<const std::vector<NoiseSample>*> noise(params.size(), nullptr);
  noise[7] = &short_noise;
  for (int width : kWidths) {
    const std::vector<Recorded> batch = ExpectBatchIsOneByOne(params, width, noise);
    EXPECT_TRUE(batch[1].threw);
    EXPECT_TRUE(batch[7].threw);
    EXPECT_FALSE(batch[3].result.ok());
    EXPECT_TRUE(batch[2].result.ok());
    EXPECT_TRUE(batch[8].result.ok());
    EXPECT_EQ(batch[5].result.status, Status::kSolverFailure) << batch[5].result.message;
  }
}

TEST(Lanes, RefusesAnotherNumberOfLanes) {
  std::vector<BatchItem> items;
  Simulator sim;
  EXPECT_THROW(sim.RunBatch(items, 3), std::invalid_argument);
  EXPECT_THROW(sim.RunBatch(items, 16), std::invalid_argument);
}

// The kernels of every instruction set this CPU runs, and the portable one, give the same numbers on blocks
// of random states, some of them recentring the angle's expansion and with the lagged actuator's term.
TEST(Lanes, EveryKernelGivesThePortableKernelsNumbers) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int compared = 0;
  for (int width : {2, 4, 8})
    for (lanes::Isa isa : {lanes::Isa::kSse2, lanes::Isa::kAvx2, lanes::Isa::kAvx512}) {
      const lanes::StepKernel fast = lanes::KernelIn(isa, width);
      const lanes::StepKernel portable = lanes::PortableKernelFor(width);
      ASSERT_NE(portable, nullptr);
      if (!fast) continue;  // not compiled in, not on this CPU, or wider than the lanes
      ++compared;
      for (int trial = 0; trial < 200; ++trial) {
        lanes::StepBlock a{};
        for (int j = 0; j < width; ++j) {
          a.t[j] = 2.0 + u(rng);
          a.h[j] = 1e-3 * (1.0 + 0.5 * u(rng));
          for (int i = 0; i < lanes::kDim; ++i) {
            a.y[i][j] = u(rng);
            a.f[i][j] = 5 * u(rng);
          }
          a.t_a[j] = a.t[j] - 1e-3 * std::fabs(u(rng));
          a.q_a[j] = 0.1 * u(rng);
          a.qd_a[j] = u(rng);
          a.accel[j] = 30 * u(rng);
          a.base[j] = 10 * u(rng);
          a.lag[j] = (trial + j) % 3 == 0 ? 5 * u(rng) : 0.0;
          a.tau[j] = 0.02;
          a.dist_gain[j] = 23.5;
          a.g[j] = 9.81;
          a.mu_k[j] = 0.08;
          a.rtol[j] = 1e-10;
          a.atol[j] = 1e-12;
          const double motions[] = {0.0, 1.0, -1.0, 2.0};  // at rest, slipping + and -, free
          a.motion[j] = motions[(trial + j) % 4];
          // the centre near the stages' angles, or far from them (a new centre from libm)
          const double phi = a.y[0][j] + a.q_a[j];
          a.centre_phi[j] = (trial + j) % 5 == 0 ? phi + 0.5 : phi + 0.01 * u(rng);
          a.centre_sin[j] = std::sin(a.centre_phi[j]);
          a.centre_cos[j] = std::cos(a.centre_phi[j]);
          a.any_lag = a.any_lag || a.lag[j] != 0.0;
        }
        lanes::StepBlock b = a;
        fast(a);
        portable(b);
        for (int j = 0; j < width; ++j) {
          for (int i = 0; i < lanes::kDim; ++i) {
            ASSERT_TRUE(Same(a.y_new[i][j], b.y_new[i][j])) << lanes::IsaName(isa) << " width " << width;
            ASSERT_TRUE(Same(a.f_new[i][j], b.f_new[i][j])) << lanes::IsaName(isa) << " width " << width;
            ASSERT_TRUE(Same(a.err[i][j], b.err[i][j])) << lanes::IsaName(isa) << " width " << width;
          }
          ASSERT_TRUE(Same(a.error_mean[j], b.error_mean[j]));
          ASSERT_TRUE(Same(a.centre_phi[j], b.centre_phi[j]));
          ASSERT_TRUE(Same(a.last_cos[j], b.last_cos[j]));
        }
      }
    }
  // Where the vector kernels are compiled in (x86-64), SSE2 runs on every CPU.
  if (lanes::KernelIn(lanes::Isa::kSse2, 2)) {
    EXPECT_GE(compared, 3);
  }
  // auto chooses the widest the CPU runs
  lanes::Isa chosen;
  EXPECT_NE(lanes::KernelFor(lanes::AutoLanes(), &chosen), nullptr);
}

}  // namespace
}  // namespace tra

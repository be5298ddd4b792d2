#include "optimize/driver.hpp"

#include <cstring>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>
#include <stdexcept>

#include <nlopt.hpp>

namespace tra::optimize {
namespace {

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

bool StartsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

bool GradientBased(const std::string& name) { return StartsWith(name, "LD_") || StartsWith(name, "GD_"); }

double Dummy(unsigned, const double*, double*, void*) { return 0.0; }

// NLopt's own answer: nlopt_add_inequality_constraint refuses (INVALID_ARGS)
// for an algorithm that cannot take constraints.
bool TakesConstraints(const std::string& name) {
  nlopt::opt probe(name.c_str(), 2);
  try {
    probe.add_inequality_constraint(Dummy, nullptr, 0.0);
  } catch (const std::invalid_argument&) {
    return false;
  }
  return true;
}

std::string Canonical(const std::string& text) {
  std::string name;
  for (char c : text)
    if (!std::isspace(static_cast<unsigned char>(c))) name += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (StartsWith(name, "NLOPT_")) name = name.substr(6);
  return name;
}

std::string ConstrainedHint() {
  return "algorithms that can: " + Join(ConstrainedAlgorithms()) +
         " (AUGLAG and AUGLAG_EQ need optimize.local_algorithm, e.g. LN_BOBYQA; LN_COBYLA and GN_ISRES are the usual "
         "choices)";
}

}  // namespace

std::vector<std::string> DerivativeFreeAlgorithms() {
  std::vector<std::string> out;
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a) {
    const char* s = nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a));
    if (s && !GradientBased(s)) out.push_back(s);
  }
  return out;
}

std::vector<std::string> ConstrainedAlgorithms() {
  std::vector<std::string> out;
  for (const auto& name : DerivativeFreeAlgorithms())
    if (TakesConstraints(name)) out.push_back(name);
  return out;
}

std::vector<std::string> GradientConstrainedAlgorithms() {
  std::vector<std::string> out;
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a) {
    const char* s = nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a));
    if (s && StartsWith(s, "LD_") && std::string(s).find("AUGLAG") == std::string::npos && TakesConstraints(s))
      out.push_back(s);  // LD_AUGLAG needs a subsidiary
  }
  return out;
}

std::string NloptVersion() {
  int major = 0, minor = 0, bugfix = 0;
  nlopt_version(&major, &minor, &bugfix);
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(bugfix);
}

bool IsGlobal(const std::string& a) { return StartsWith(a, "GN_") || StartsWith(a, "GD_") || StartsWith(a, "G_"); }

bool NeedsLocal(const std::string& a) {
  return a == "GN_MLSL" || a == "GN_MLSL_LDS" || a == "G_MLSL" || a == "G_MLSL_LDS" || a == "AUGLAG" ||
         a == "AUGLAG_EQ" || a == "LN_AUGLAG" || a == "LN_AUGLAG_EQ";
}

std::string CheckAlgorithm(const std::string& option, const std::string& text, bool constrained,
                           const std::string& local_algorithm) {
  const std::string name = Canonical(text);
  if (name.empty() || nlopt_algorithm_from_string(name.c_str()) < 0)
    throw std::invalid_argument(option + ": unknown NLopt algorithm '" + text +
                                "'; the derivative-free ones are: " + Join(DerivativeFreeAlgorithms()));
  if (GradientBased(name) && constrained && !TakesConstraints(name))
    throw std::invalid_argument(option + ": " + name +
                                " takes no inequality constraints (optimize.max_overshoot_pct, max_saturated_fraction, "
                                "max_abs_u, max_tv_u, max_mean_effort, min_gain_margin_db, min_phase_margin_deg, max_violation.NAME, min_robustness.NAME); the "
                                "gradient algorithms that take them, with the constraints' gradients: " +
                                Join(GradientConstrainedAlgorithms()) + "; or " + ConstrainedHint());
  if (constrained && !TakesConstraints(name))
    throw std::invalid_argument(option + ": " + name +
                                " cannot take the constraints (optimize.max_overshoot_pct, max_saturated_fraction, "
                                "max_abs_u, max_tv_u, max_mean_effort, min_gain_margin_db, min_phase_margin_deg, max_violation.NAME, min_robustness.NAME); " +
                                ConstrainedHint());
  if (constrained && (name == "AUGLAG_EQ" || name == "LN_AUGLAG_EQ") && !local_algorithm.empty() &&
      !TakesConstraints(local_algorithm))
    throw std::invalid_argument("optimize.local_algorithm: " + name + " hands the inequality constraints to its "
                                "subsidiary, and " + local_algorithm + " cannot take them; " + ConstrainedHint());
  return name;
}

std::string GradientAlgorithmOf(const DriverPlan& plan) {
  for (const std::string* a : {&plan.main.algorithm, &plan.main.local_algorithm})
    if (GradientBased(*a)) return *a;
  return plan.polish && GradientBased(plan.polish_stage.algorithm) ? plan.polish_stage.algorithm : "";
}

DriverPlan PlanStages(const OptimizeOptions& o, bool constrained) {
  DriverPlan plan;
  const std::string main = CheckAlgorithm("optimize.algorithm", o.algorithm, constrained);
  const bool eq = main == "AUGLAG_EQ" || main == "LN_AUGLAG_EQ";
  const bool global = IsGlobal(main);
  plan.polish = global && o.polish;
  std::string local;
  if (Canonical(o.local_algorithm) == "AUTO" || o.local_algorithm.empty()) {
    if (NeedsLocal(main)) local = constrained && eq ? "LN_COBYLA" : "LN_BOBYQA";
    else local = constrained ? "LN_COBYLA" : "LN_BOBYQA";
  } else {
    local = CheckAlgorithm("optimize.local_algorithm", o.local_algorithm, false);
    if (NeedsLocal(local))
      throw std::invalid_argument("optimize.local_algorithm: " + local + " itself needs a subsidiary algorithm");
  }
  if (NeedsLocal(main) && constrained && eq && !TakesConstraints(local))
    CheckAlgorithm("optimize.algorithm", main, constrained, local);  // throws the message
  if (plan.polish) {
    if (IsGlobal(local))
      throw std::invalid_argument("optimize.local_algorithm: the polish after the global " + main +
                                  " needs a local algorithm (LN_*), is " + local);
    if (constrained && !TakesConstraints(local))
      throw std::invalid_argument("optimize.local_algorithm: the polish of a constrained problem needs an algorithm "
                                  "that takes constraints, " + local + " cannot; " + ConstrainedHint());
  }
  if (global && o.max_evals == 0 && o.max_time == 0)
    throw std::invalid_argument("optimize.max_evals: the global algorithm " + main +
                                " needs a budget: set optimize.max_evals or optimize.max_time > 0");

  plan.main.phase = "main";
  plan.main.algorithm = main;
  plan.main.local_algorithm = NeedsLocal(main) ? local : "";
  plan.main.max_evals = o.max_evals;
  plan.main.max_time = o.max_time;
  plan.main.xtol_rel = o.xtol_rel;
  plan.main.xtol_abs = o.xtol_abs;
  plan.main.ftol_rel = o.ftol_rel;
  plan.main.ftol_abs = o.ftol_abs;
  plan.main.population = o.population;
  plan.main.seed = static_cast<unsigned long>(o.nlopt_seed);
  plan.polish_stage = plan.main;
  plan.polish_stage.phase = "polish";
  plan.polish_stage.algorithm = local;
  plan.polish_stage.local_algorithm.clear();
  plan.polish_stage.max_evals = o.polish_max_evals;
  plan.polish_stage.max_time = 0;
  plan.polish_stage.population = 0;
  plan.polish_stage.initial_step = o.polish_step;
  if (plan.polish_stage.xtol_rel == 0 && plan.polish_stage.xtol_abs == 0 && plan.polish_stage.ftol_rel == 0 &&
      plan.polish_stage.ftol_abs == 0)
    plan.polish_stage.xtol_rel = 1e-4;  // the main stage ran on a budget only; the polish converges
  plan.starts = o.starts;
  plan.start_seed = static_cast<unsigned long>(o.nlopt_seed);
  if (o.starts > 1) {
    if (IsGlobal(main))
      throw std::invalid_argument("optimize.starts: " + std::to_string(o.starts) +
                                  " starts need a local optimize.algorithm (LN_*), is the global " + main);
    if (o.start_max_evals > 0) plan.main.max_evals = o.start_max_evals;
    plan.polish = o.polish;
    if (IsGlobal(local)) plan.polish = false;
  }
  plan.bound_tol = o.bound_tol;
  plan.widen_factor = o.widen_bounds;
  plan.widen_rounds = o.widen_rounds;
  return plan;
}

bool Better(const Evaluation& a, const Evaluation& b) {
  if (a.feasible != b.feasible) return a.feasible;
  if (!a.feasible) {
    if (a.failed != b.failed) return a.failed < b.failed;
    if (a.MaxViolation() != b.MaxViolation()) return a.MaxViolation() < b.MaxViolation();
  }
  if (a.J != b.J) return a.J < b.J;
  return a.index < b.index;
}

// The C callbacks NLopt calls; exceptions never cross into NLopt.
struct NloptCallbacks {
  struct Context {
    Driver* driver;
    const StageSettings* settings;
    nlopt::opt* opt;
    std::exception_ptr error;
    long calls = 0;
  };
  struct ConstraintRef {
    Context* context;
    size_t index;
  };

  static double Objective(unsigned n, const double* x, double* grad, void* data) {
    auto* c = static_cast<Context*>(data);
    try {
      ++c->calls;
      if (grad) return c->driver->RecordWithGradient(std::vector<double>(x, x + n), c->settings->phase, grad).J;
      return c->driver->Record(std::vector<double>(x, x + n), c->settings->phase).J;
    } catch (...) {
      c->error = std::current_exception();
      c->opt->force_stop();
      return HUGE_VAL;
    }
  }

  // NLopt evaluates the constraints at the point whose objective it has just
  // asked for: the last record, or the cache, has the samples; a gradient algorithm's
  // constraint gradients come with the objective's (RecordWithGradient).
  static double Constraint(unsigned n, const double* x, double* grad, void* data) {
    auto* r = static_cast<ConstraintRef*>(data);
    Context* c = r->context;
    try {
      const std::vector<double> v(x, x + n);
      Driver& d = *c->driver;
      if (grad) {
        if (d.gradient_x_ != v) {
          std::vector<double> dj(n);
          d.RecordWithGradient(v, c->settings->phase, dj.data());
        }
        const std::vector<double>& g = d.constraint_gradients_.at(r->index);
        std::copy(g.begin(), g.end(), grad);
      }
      if (!d.history_.empty() && d.history_.back().x == v) return d.history_.back().constraints.at(r->index);
      auto it = d.cache_.find(v);
      if (it != d.cache_.end()) return d.objective_.Assemble(v, it->second).constraints.at(r->index);
      return d.Record(v, c->settings->phase).constraints.at(r->index);
    } catch (...) {
      c->error = std::current_exception();
      c->opt->force_stop();
      return HUGE_VAL;
    }
  }
};

Driver::Driver(Objective& objective, ProgressFn progress)
    : objective_(objective), progress_(std::move(progress)), t0_(std::chrono::steady_clock::now()) {}

std::vector<std::uint64_t> GainBits(const std::vector<double>& x) {
  std::vector<std::uint64_t> bits(x.size());
  for (size_t i = 0; i < x.size(); ++i) std::memcpy(&bits[i], &x[i], sizeof(double));
  return bits;
}

void Driver::SetHooks(const DriverHooks& hooks) {
  if (hooks.progress) progress_ = hooks.progress;
  stop_ = hooks.stop;
  answers_ = hooks.answers;
}

double Driver::Elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

const Evaluation& Driver::Start() {
  if (!history_.empty()) throw std::logic_error("Driver::Start called twice");
  const auto t = std::chrono::steady_clock::now();
  Evaluation e = objective_.EvaluateStart();
  compute_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  ++computed_;
  simulations_ += objective_.problem().samples();
  e.index = 0;
  e.phase = "start";
  cache_.emplace(e.x, e.samples);
  history_.push_back(std::move(e));
  if (progress_) progress_(history_, 0);
  return history_.back();
}

const Evaluation& Driver::Record(const std::vector<double>& x, const std::string& phase) {
  if (history_.empty()) throw std::logic_error("Driver: Start() must come first");
  Evaluation e;
  auto it = cache_.find(x);
  if (it != cache_.end()) {
    e = objective_.Assemble(x, it->second);
    e.cached = true;
  } else {
    const auto t = std::chrono::steady_clock::now();
    const std::vector<SampleOutcome>* known = nullptr;  // a checkpoint's answer
    if (answers_)
      if (const auto it = answers_->find(GainBits(x)); it != answers_->end()) known = &it->second;
    e = known ? objective_.Assemble(x, *known) : objective_.Evaluate(x);
    answered_ += known != nullptr;
    compute_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    ++computed_;
    simulations_ += objective_.problem().samples();  // an answered one as the runs it stands for
    cache_.emplace(x, e.samples);
  }
  return Push(std::move(e), phase);
}

const Evaluation& Driver::RecordWithGradient(const std::vector<double>& x, const std::string& phase,
                                             double* gradient) {
  if (history_.empty()) throw std::logic_error("Driver: Start() must come first");
  const size_t n = x.size();
  const size_t m = objective_.spec().constraints.size();
  const long samples = objective_.problem().samples();
  const Evaluation* recorded = nullptr;
  GradientEvaluation g;
  const std::string why_none = objective_.WhyNoExactGradient();
  if (!why_none.empty()) {
    // No exact gradient can exist: the point as Record gives it, no run with derivatives.
    recorded = &Record(x, phase);
    g.why = why_none;
    g.constraint_gradients.assign(m, {});
    g.constraint_why.assign(m, why_none);
  } else {
    // A known point (cached, or a checkpoint's answer) keeps its J and needs only the runs with derivatives.
    const std::vector<SampleOutcome>* known = nullptr;
    if (const auto it = cache_.find(x); it != cache_.end()) known = &it->second;
    else if (answers_)
      if (const auto it = answers_->find(GainBits(x)); it != answers_->end()) known = &it->second;
    const auto t = std::chrono::steady_clock::now();
    g = objective_.EvaluateWithGradient(x, known);
    compute_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    simulations_ += g.simulations + g.differentiated;
    differentiated_ += g.differentiated;
    if (known) {
      recorded = &Record(x, phase);
    } else {
      ++computed_;
      cache_.emplace(x, g.at.samples);
      recorded = &Push(std::move(g.at), phase);
    }
  }
  std::vector<size_t> missing;  // the constraints without an exact gradient
  for (size_t c = 0; c < m; ++c) {
    if (!g.constraint_gradients[c].empty()) {
      ++exact_constraint_gradients_;
      continue;
    }
    missing.push_back(c);
    ++difference_constraint_gradients_;
    if (why_constraint_differences_.empty()) why_constraint_differences_ = g.constraint_why[c];
  }
  if (g.ok) {
    ++exact_gradients_;
    for (size_t j = 0; j < n; ++j) gradient[j] = g.gradient[j];
  } else {
    ++difference_gradients_;
    if (why_differences_.empty()) why_differences_ = g.why;
  }
  if (!g.ok || !missing.empty()) {
    // Central differences of J and of the constraints without one, evaluated apart from the history.
    for (size_t j = 0; j < n; ++j) {
      long evaluations = 0;
      const std::vector<double> d = objective_.CentralDifferences(x, j, nullptr, &evaluations);
      computed_ += evaluations;
      simulations_ += evaluations * samples;
      if (!g.ok) gradient[j] = d[0];
      for (size_t c : missing) {
        g.constraint_gradients[c].resize(n);
        g.constraint_gradients[c][j] = d[c + 1];
      }
    }
  }
  gradient_x_ = x;
  constraint_gradients_ = std::move(g.constraint_gradients);
  return *recorded;
}

const Evaluation& Driver::Push(Evaluation e, const std::string& phase) {
  e.index = static_cast<long>(history_.size());
  e.phase = phase;
  history_.push_back(std::move(e));
  if (progress_) progress_(history_, BestIndex());
  if (stop_)
    if (const int signal = stop_(static_cast<long>(history_.size()))) throw Interrupted(signal);
  return history_.back();
}

long Driver::BestIndex(long from, long to) const {
  if (to < 0 || to > static_cast<long>(history_.size())) to = static_cast<long>(history_.size());
  long best = -1;
  for (long i = from; i < to; ++i)
    if (best < 0 || Better(history_[static_cast<size_t>(i)], history_[static_cast<size_t>(best)])) best = i;
  return best;
}

StageResult Driver::RunStage(const StageSettings& s, const std::vector<double>& x0) {
  const Problem& problem = objective_.problem();
  const unsigned n = static_cast<unsigned>(problem.gains.size());
  StageResult result;
  result.phase = s.phase;
  result.algorithm = s.algorithm;
  result.local_algorithm = s.local_algorithm;
  const long first = static_cast<long>(history_.size());
  const long computed0 = computed_;
  const auto t = std::chrono::steady_clock::now();

  nlopt::srand(s.seed);
  nlopt::opt opt(s.algorithm.c_str(), n);
  result.description = opt.get_algorithm_name();
  opt.set_lower_bounds(problem.lower);
  opt.set_upper_bounds(problem.upper);
  NloptCallbacks::Context context{this, &s, &opt, nullptr, 0};
  opt.set_min_objective(NloptCallbacks::Objective, &context);
  const auto& constraints = objective_.spec().constraints;
  std::vector<NloptCallbacks::ConstraintRef> refs;
  refs.reserve(constraints.size());
  for (size_t j = 0; j < constraints.size(); ++j) {
    refs.push_back({&context, j});
    opt.add_inequality_constraint(NloptCallbacks::Constraint, &refs.back(), objective_.spec().constraint_tol);
  }
  if (s.max_evals > 0) opt.set_maxeval(static_cast<int>(std::min<long>(s.max_evals, 2000000000L)));
  if (s.max_time > 0) opt.set_maxtime(s.max_time);
  if (s.xtol_rel > 0) opt.set_xtol_rel(s.xtol_rel);
  if (s.xtol_abs > 0) opt.set_xtol_abs(s.xtol_abs);
  if (s.ftol_rel > 0) opt.set_ftol_rel(s.ftol_rel);
  if (s.ftol_abs > 0) opt.set_ftol_abs(s.ftol_abs);
  if (s.population > 0) opt.set_population(static_cast<unsigned>(s.population));
  if (!s.local_algorithm.empty()) {
    nlopt::opt local(s.local_algorithm.c_str(), n);
    local.set_lower_bounds(problem.lower);
    local.set_upper_bounds(problem.upper);
    // The subsidiary's own stopping rules (NLopt requires them): the stage's tolerances.
    local.set_xtol_rel(s.xtol_rel > 0 ? s.xtol_rel : 1e-4);
    if (s.ftol_rel > 0) local.set_ftol_rel(s.ftol_rel);
    if (s.xtol_abs > 0) local.set_xtol_abs(s.xtol_abs);
    if (s.ftol_abs > 0) local.set_ftol_abs(s.ftol_abs);
    opt.set_local_optimizer(local);
  }
  std::vector<double> x(x0);
  for (unsigned i = 0; i < n; ++i) x[i] = std::min(std::max(x[i], problem.lower[i]), problem.upper[i]);
  if (s.initial_step > 0) {
    std::vector<double> dx(n);
    for (unsigned i = 0; i < n; ++i) dx[i] = s.initial_step * (problem.upper[i] - problem.lower[i]);
    bool positive = true;
    for (double d : dx) positive = positive && d > 0;
    if (positive) opt.set_initial_step(dx);
  }
  double f = HUGE_VAL;
  try {
    opt.optimize(x, f);
  } catch (const nlopt::roundoff_limited&) {
    result.message = "roundoff limited: the objective could not be decreased further within its rounding";
  } catch (const nlopt::forced_stop&) {
    result.message = "forced stop";
  } catch (const std::exception& e) {
    if (!context.error) result.message = e.what();
  }
  if (context.error) std::rethrow_exception(context.error);
  result.code = static_cast<int>(opt.last_optimize_result());
  const char* name = nlopt_result_to_string(static_cast<nlopt_result>(result.code));
  result.code_name = name ? name : std::to_string(result.code);
  result.evaluations = context.calls;
  result.computed = computed_ - computed0;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  result.x = x;
  result.f = f;
  result.best = BestIndex(first, static_cast<long>(history_.size()));
  result.first = first;
  result.end = static_cast<long>(history_.size());
  return result;
}

}  // namespace tra::optimize

// The largest value of a function over a box, searched in stages that each
// leave evidence, so that the result is stated as what was shown ("largest
// found ..., so many polishes agree, none of so many check points is worse")
// and never as the maximum, which no finite search can prove:
//
//   1. a design over the box: its centre, every vertex (when 2^d is at most
//      max_vertices) and design_points digitally shifted Sobol points;
//   2. a global search, NLopt's GN_DIRECT_L (global_evals evaluations);
//   3. polishes, NLopt's LN_BOBYQA (local_evals evaluations each), from the
//      best points evaluated so far that lie at least distinct_distance apart;
//      their end points are clustered at the same distance: each cluster is one
//      distinct local maximum;
//   4. a check: check_points Latin hypercube points drawn independently of the
//      design; if one is worse than the case found, a polish from the worst of
//      them (the check then improved the result).
//
// The objective may ask the search to stop (Sample::stop, e.g. at the first
// violation of a requirement): the search then ends at the first such
// evaluation in the order of the history, whatever the thread count, and
// leaves the later phases out.
//
// Distances are normalised: the Euclidean distance of the points mapped onto
// the unit cube [0, 1]^d, divided by sqrt(d) (the root mean square of the
// per-input differences as fractions of each input's range), so that 0.1
// means "a tenth of every range apart" whatever d is.
//
// The objective is a function of the inputs alone (for the model: every run
// on the same sensor noise). The design and the check are evaluated on
// `threads` threads, one polish per thread; every result goes to its own slot
// and the history is assembled in a fixed order, so nothing depends on the
// thread count or the scheduling.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "sim/result.hpp"

namespace tra::worstcase {

/// The box searched: per input [lo, hi], with the reason ("support" or "+-k sigma").
struct Box {
  std::vector<double> lo, hi;
  std::vector<std::string> why;
  std::size_t dimensions() const { return lo.size(); }
  /// lo + t (hi - lo) for t in [0, 1]^d.
  std::vector<double> At(const std::vector<double>& t) const;
  /// (x - lo) / (hi - lo), 0.5 where the range is a single value.
  std::vector<double> Unit(const std::vector<double>& x) const;
};

/// One value of the objective. Usable when the status is ok and the value finite.
struct Sample {
  Status status = Status::kError;
  double value = std::numeric_limits<double>::quiet_NaN();
  std::string message;  ///< why it is not usable (e.g. the rule a parameter broke)
  /// What the caller reports for this point, kept as is (e.g. a requirement's
  /// robustness when its negative is maximised, -inf for a run that did not complete).
  double reported = std::numeric_limits<double>::quiet_NaN();
  bool stop = false;    ///< the search ends at this evaluation (the first such in the history's order)
  bool usable() const;
};

/// The function maximised: the value at `inputs` (inside the box). Calls made
/// at the same time have distinct `worker`s in [0, threads), so per-worker
/// state (a simulator each) can be indexed by it. It must not throw.
using Objective = std::function<Sample(const std::vector<double>& inputs, int worker)>;

/// The settings of the search (the [worstcase] options of the same names).
struct SearchOptions {
  int max_vertices = 4096;         ///< every vertex is evaluated when 2^d <= this; 0 = none
  int design_points = 512;         ///< Sobol points of the design
  int global_evals = 1000;         ///< GN_DIRECT_L evaluations; 0 = no global phase
  int polishes = 8;                ///< LN_BOBYQA polishes from the best distinct points
  int local_evals = 200;           ///< evaluations of each polish
  double distinct_distance = 0.1;  ///< normalised distance at which two points are distinct
  int check_points = 512;          ///< Latin hypercube points of the check; 0 = none
  std::uint64_t seed = 1;          ///< keys the design's Sobol shift and the check's Latin hypercube
  int threads = 0;                 ///< evaluations at a time; 0 = every hardware thread
};

/// What an evaluation was part of.
enum class Phase { kCentre, kVertex, kDesign, kGlobal, kPolish, kCheck, kCheckPolish };
/// "centre", "vertex", "design", "global", "polish", "check", "check_polish".
const char* PhaseName(Phase phase);

/// One evaluation, in the order of the history.
struct Evaluation {
  long index = 0;
  Phase phase = Phase::kDesign;
  int polish = -1;             ///< the polish it belongs to (0-based), -1 outside the polishes
  std::vector<double> inputs;  ///< the values applied
  Status status = Status::kError;
  double value = std::numeric_limits<double>::quiet_NaN();  ///< NaN unless usable
  std::string message;         ///< why not usable; empty when usable
  double reported = std::numeric_limits<double>::quiet_NaN();  ///< Sample::reported
  bool stop = false;                                           ///< Sample::stop
};

/// One local polish.
struct Polish {
  long start_index = 0;       ///< the evaluation it started from
  double start_value = 0;
  std::vector<double> end;    ///< its best point
  double end_value = 0;
  long evaluations = 0;
  std::string stop;           ///< NLopt's stop reason
  int cluster = 0;            ///< the distinct local maximum it reached (0-based, by best value)
};

/// The space-filling check.
struct Check {
  long points = 0;
  double largest = std::numeric_limits<double>::quiet_NaN();  ///< of the usable check points
  long worse_than_found = 0;  ///< check points whose value exceeds the case found before the check
  double found_before = std::numeric_limits<double>::quiet_NaN();  ///< that case's value
  bool improved = false;      ///< a polish from the worst check point gave a larger value than found_before
};

/// The search's evidence.
struct Evidence {
  long evaluations = 0;
  long usable = 0;            ///< evaluations with a usable value
  long design_points = 0;     ///< Sobol points of the design
  long vertices = 0;          ///< vertices evaluated (0 when 2^d > max_vertices)
  long global_evals = 0;
  long polishes = 0;
  long distinct_maxima = 0;   ///< clusters of the polishes' end points
  long polishes_within_1pct = 0;  ///< polishes that ended within 1 % of the best value
  Check check;
};

/// The result of a search.
struct Maximum {
  std::vector<Evaluation> history;
  std::vector<double> inputs;  ///< of the largest usable value found; empty when none was usable
  double value = std::numeric_limits<double>::quiet_NaN();
  long index = -1;             ///< its evaluation
  std::vector<Polish> polishes;
  Evidence evidence;
  std::string stop;            ///< the global phase's stop reason
  std::string first_refusal;   ///< the message of the first unusable evaluation (for the error of a box with none usable)
  long stopped_at = -1;        ///< the evaluation whose Sample::stop ended the search; -1 when it ran to its end
  bool found() const { return !inputs.empty(); }
  bool stopped() const { return stopped_at >= 0; }
};

/// Called after every evaluation (from the worker threads, so it must be
/// thread-safe): evaluations done so far, the phase, the largest value so far.
using SearchProgress = std::function<void(long done, Phase phase, double largest)>;

/// The most evaluations Maximise makes with these options in d dimensions.
long EvaluationBudget(const SearchOptions& options, std::size_t d);

/// The number of vertices the design evaluates: 2^d, or 0 when 2^d > max_vertices.
long VertexCount(const SearchOptions& options, std::size_t d);

/// Normalised distance of two points of the unit cube: |a - b| / sqrt(d).
double NormalisedDistance(const std::vector<double>& a, const std::vector<double>& b);

/// Maximises `objective` over `box` in the stages above. When no evaluation of
/// the design is usable the search stops there (found() is false); an
/// evaluation whose Sample::stop is set ends it there (stopped()).
/// @throws std::invalid_argument if the box is empty or has lo > hi or a bound that is not finite.
Maximum Maximise(const Objective& objective, const Box& box, const SearchOptions& options,
                 const SearchProgress& progress = {});

}  // namespace tra::worstcase

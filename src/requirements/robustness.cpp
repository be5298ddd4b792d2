// Robustness of a formula over recorded signals (the semantics of stl.hpp).
//
// Each node is evaluated once, on the one range of rows its parent needs
// (the root on row 0 alone, or on every row): first the ranges are passed
// down from the root, then the values are computed up from the atoms. A
// temporal operator's windows W(i) = [L(i), H(i)] have both ends
// non-decreasing in i (t is increasing and rounding is monotone), so its
// sliding minima and maxima take a monotone deque (each row pushed and
// popped once), and `until` a two-stack queue over the until monoid; when
// every window ends at the last row ([a,]) one backward pass gives them all.
// Every value is a min or max of the same numbers the definitions name, so
// the results are those of the definitions exactly, whatever the order.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "base/number.hpp"
#include "base/text.hpp"
#include "requirements/stl.hpp"

namespace tra::requirements {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;

// Rows [lo, hi] (empty when lo > hi).
struct Range {
  long lo = 0, hi = -1;
  bool empty() const { return lo > hi; }
  long size() const { return empty() ? 0 : hi - lo + 1; }
};

// A node's values on its range: v[i - range.lo] = rho(node, i), in a buffer
// of the thread's workspace.
struct Values {
  Range range;
  double* v = nullptr;
  double operator[](long i) const { return v[i - range.lo]; }
};

// The until monoid: the pair (u, m) of rows [p, q] is u = max over p <= j <= q
// of min(G_j, min of F over [p, j]) and m = min of F over [p, q]; the pairs
// of two adjacent ranges combine as below (associative, not commutative).
struct UntilPair {
  double u, m;
};
constexpr UntilPair kUntilIdentity{-kInf, kInf};
UntilPair Combine(const UntilPair& older, const UntilPair& newer) {
  return {std::max(older.u, std::min(older.m, newer.u)), std::min(older.m, newer.m)};
}

// Buffers kept by each thread from one evaluation to the next, grown to the
// largest seen and never shrunk or zeroed: a run's formula allocates once.
// (Fresh vectors of 10,001 doubles per node and per evaluation cost more
// in page faults than the evaluation itself.)
struct Workspace {
  std::vector<std::vector<double>> values;  // one per node
  std::vector<long> deque_index;
  std::vector<double> deque_value;
  std::vector<double> suffix;
  std::vector<UntilPair> front, back;
};
Workspace& ThreadWorkspace() {
  thread_local Workspace workspace;
  return workspace;
}

// `buffer` with room for at least n elements (its contents are not kept).
template <class T>
T* Room(std::vector<T>& buffer, size_t n) {
  if (buffer.size() < n) {
    buffer.clear();
    buffer.resize(n);
  }
  return buffer.data();
}

// The windows W(i) of one temporal node: L(i) the first row j >= i with
// t_j >= (t_i + a) - eps (n if none), H(i) the last with t_j <= (t_i + b) + eps
// (>= i, since b > 0). Empty when L(i) > H(i).
class Windows {
 public:
  Windows(const Signals& s, const Node& node)
      : t_(s.t().data()), n_(static_cast<long>(s.rows())), a_(node.begin), b_(node.end), eps_(s.tolerance()) {}

  bool StartsBy(long j, long i) const { return t_[j] >= (t_[i] + a_) - eps_; }
  bool EndsAfter(long j, long i) const { return t_[j] <= (t_[i] + b_) + eps_; }

  long First(long i) const {
    long lo = i, hi = n_;  // the first j in [i, n) with StartsBy(j, i), by bisection
    while (lo < hi) {
      const long mid = lo + (hi - lo) / 2;
      if (StartsBy(mid, i)) hi = mid; else lo = mid + 1;
    }
    return lo;
  }
  long Last(long i) const {
    long lo = i, hi = n_;  // the first j in [i, n) with !EndsAfter(j, i), minus one
    while (lo < hi) {
      const long mid = lo + (hi - lo) / 2;
      if (EndsAfter(mid, i)) lo = mid + 1; else hi = mid;
    }
    return lo - 1;
  }

  // Moves L and H to the window of row i, from that of an earlier row.
  void Advance(long i) {
    AdvanceFirst(i);
    if (H < i - 1) H = i - 1;
    while (H + 1 < n_ && EndsAfter(H + 1, i)) ++H;
  }

  // Moves L alone.
  void AdvanceFirst(long i) {
    if (L < i) L = i;
    while (L < n_ && !StartsBy(L, i)) ++L;
  }

  long L = 0, H = -1;

 private:
  const double* t_;
  long n_;
  double a_, b_, eps_;
};

// The minimum (kMin) or maximum of x over windows [lo, hi] whose ends never
// move left: a monotone deque of rows (Lemire's filter), values strictly
// increasing (min) or decreasing (max) from the oldest. Each row enters
// once, so plain arrays with two cursors serve as the deque.
template <bool kMin>
class SlidingExtremum {
 public:
  SlidingExtremum(const Values& x, Workspace& workspace)
      : x_(x.v),
        first_(x.range.lo),
        next_(x.range.lo),
        index_(Room(workspace.deque_index, static_cast<size_t>(x.range.size()))),
        value_(Room(workspace.deque_value, static_cast<size_t>(x.range.size()))) {}

  // The extremum over [lo, hi], lo and hi at least those of the call before;
  // +inf (min) or -inf (max) when empty. @pre hi <= the last row of x
  double Over(long lo, long hi) {
    if (next_ < lo && head_ == tail_) next_ = lo;  // skip rows that would leave at once
    for (; next_ <= hi; ++next_) {
      const double v = x_[next_ - first_];
      while (tail_ > head_ && !Keeps(value_[tail_ - 1], v)) --tail_;
      index_[tail_] = next_;
      value_[tail_++] = v;
    }
    while (head_ < tail_ && index_[head_] < lo) ++head_;
    return head_ < tail_ ? value_[head_] : (kMin ? kInf : -kInf);
  }

 private:
  // Whether an older value stays ahead of a newer one v.
  static bool Keeps(double older, double v) { return kMin ? older < v : older > v; }

  const double* x_;
  long first_, next_;
  long* index_;
  double* value_;
  size_t head_ = 0, tail_ = 0;
};

// A sliding window of until pairs, oldest first, with its combined pair in
// O(1) amortised (the two-stack queue): new pairs go onto the back stack,
// whose sum is kept; the front stack holds, for each of its pairs, the sum
// from it to the newest pair it was moved with. At most `capacity` pairs
// are in the queue at once.
class UntilQueue {
 public:
  UntilQueue(Workspace& workspace, size_t capacity)
      : front_(Room(workspace.front, capacity)), back_(Room(workspace.back, capacity)) {}
  void Push(const UntilPair& x) {
    back_[back_size_++] = x;
    back_sum_ = Combine(back_sum_, x);
  }
  void PopOldest() {
    if (front_size_ == 0) {
      UntilPair sum = kUntilIdentity;
      for (size_t k = back_size_; k-- > 0;) front_[front_size_++] = sum = Combine(back_[k], sum);
      back_size_ = 0;
      back_sum_ = kUntilIdentity;
    }
    --front_size_;
  }
  UntilPair Sum() const { return Combine(front_size_ ? front_[front_size_ - 1] : kUntilIdentity, back_sum_); }

 private:
  UntilPair* front_;
  UntilPair* back_;
  size_t front_size_ = 0, back_size_ = 0;
  UntilPair back_sum_ = kUntilIdentity;
};

// out[j] = +-(E - c) for E = read(j), |read(j)| when the atom takes abs: one
// pass over the rows.
template <class Read>
void Compare(const Node& n, long count, Read read, double* out) {
  const double c = n.constant;
  const bool less = n.comparison == Comparison::kLess || n.comparison == Comparison::kLessEqual;
  if (n.absolute) {
    if (less) for (long j = 0; j < count; ++j) out[j] = c - std::fabs(read(j));
    else for (long j = 0; j < count; ++j) out[j] = std::fabs(read(j)) - c;
  } else {
    if (less) for (long j = 0; j < count; ++j) out[j] = c - read(j);
    else for (long j = 0; j < count; ++j) out[j] = read(j) - c;
  }
}

void EvaluateAtom(const Node& n, const Signals& s, Range r, double* out) {
  const long count = r.size();
  const auto column = [&](Signal c) { return s.Column(c).data() + r.lo; };
  switch (n.signal) {
    case Signal::kE: {
      const double *phi = column(Signal::kPhi), *ref = column(Signal::kPhiRef);
      return Compare(n, count, [&](long j) { return phi[j] - ref[j]; }, out);
    }
    case Signal::kPhiDeg: {
      const double* phi = column(Signal::kPhi);
      return Compare(n, count, [&](long j) { return phi[j] * kDegreesPerRadian; }, out);
    }
    case Signal::kEDeg: {
      const double *phi = column(Signal::kPhi), *ref = column(Signal::kPhiRef);
      return Compare(n, count, [&](long j) { return (phi[j] - ref[j]) * kDegreesPerRadian; }, out);
    }
    case Signal::kPhiRefDeg: {
      const double* ref = column(Signal::kPhiRef);
      return Compare(n, count, [&](long j) { return ref[j] * kDegreesPerRadian; }, out);
    }
    default: {
      const double* x = column(n.signal);
      return Compare(n, count, [&](long j) { return x[j]; }, out);
    }
  }
}

template <bool kMin>
double Pick(double a, double b) {
  return kMin ? std::min(a, b) : std::max(a, b);
}
template <bool kMin>
constexpr double kNone = kMin ? kInf : -kInf;  // the extremum of no value

// The extremum of x[0..count), in four independent chains so that the
// comparisons overlap (min and max are exact: the order does not matter).
template <bool kMin>
double Extremum(const double* x, long count) {
  double e0 = kNone<kMin>, e1 = e0, e2 = e0, e3 = e0;
  long j = 0;
  for (; j + 4 <= count; j += 4) {
    e0 = Pick<kMin>(e0, x[j]);
    e1 = Pick<kMin>(e1, x[j + 1]);
    e2 = Pick<kMin>(e2, x[j + 2]);
    e3 = Pick<kMin>(e3, x[j + 3]);
  }
  for (; j < count; ++j) e0 = Pick<kMin>(e0, x[j]);
  return Pick<kMin>(Pick<kMin>(e0, e1), Pick<kMin>(e2, e3));
}

// always (kMin) or eventually over the rows of r.
template <bool kMin>
void EvaluateWindowed(const Node& n, const Signals& s, const Values& x, Range r, double* out) {
  Windows w(s, n);
  if (r.lo == r.hi) {  // one row (as the root of Robustness()): a plain scan of its window
    const long first = w.First(r.lo), last = w.Last(r.lo);
    out[0] = first <= last ? Extremum<kMin>(x.v + (first - x.range.lo), last - first + 1) : kNone<kMin>;
    return;
  }
  w.L = w.First(r.lo);
  if (std::isinf(n.end)) {  // [a,]: every window ends at the last row: the suffix extrema, one backward pass
    double* suffix = Room(ThreadWorkspace().suffix, static_cast<size_t>(x.range.size()));
    double e = kNone<kMin>;
    for (long j = x.range.hi; j >= x.range.lo; --j) suffix[j - x.range.lo] = e = Pick<kMin>(e, x[j]);
    for (long i = r.lo; i <= r.hi; ++i) {
      w.AdvanceFirst(i);
      out[i - r.lo] = w.L <= x.range.hi ? suffix[w.L - x.range.lo] : kNone<kMin>;
    }
    return;
  }
  SlidingExtremum<kMin> extremum(x, ThreadWorkspace());
  for (long i = r.lo; i <= r.hi; ++i) {
    w.Advance(i);
    out[i - r.lo] = extremum.Over(w.L, w.H);
  }
}

// rho(F until G, i) = min(min of F over [i, L(i) - 1], U(L(i), H(i))), the
// until pair's u over the window (the min of F over rows before the window
// is a common factor of every term); -inf for an empty window.
void EvaluateUntil(const Node& n, const Signals& s, const Values& f, const Values& g, Range r, double* out) {
  Windows w(s, n);
  const auto pair = [&](long j) { return UntilPair{std::min(g[j], f[j]), f[j]}; };
  // U(j, last) from U(j + 1, last): max(min(G_j, F_j), min(F_j, U(j + 1, last))).
  const auto prepend = [&](long j, double u) { return Combine(pair(j), UntilPair{u, kInf}).u; };
  if (r.lo == r.hi) {
    const long i = r.lo, first = w.First(i), last = w.Last(i);
    double u = -kInf;
    if (first <= last) {
      for (long j = last; j >= first; --j) u = prepend(j, u);
      if (first > i) u = std::min(u, Extremum<true>(f.v + (i - f.range.lo), first - i));
    }
    out[0] = u;
    return;
  }
  Workspace& workspace = ThreadWorkspace();
  SlidingExtremum<true> before(f, workspace);
  w.L = w.First(r.lo);
  if (std::isinf(n.end)) {  // [a,]: U(L, last row) for every L, one backward pass
    double* suffix = Room(workspace.suffix, static_cast<size_t>(g.range.size()));
    double u = -kInf;
    for (long j = g.range.hi; j >= g.range.lo; --j) suffix[j - g.range.lo] = u = prepend(j, u);
    for (long i = r.lo; i <= r.hi; ++i) {
      w.AdvanceFirst(i);
      if (w.L > g.range.hi) {
        out[i - r.lo] = -kInf;
        continue;
      }
      const double prefix = w.L > i ? before.Over(i, w.L - 1) : kInf;
      out[i - r.lo] = std::min(prefix, suffix[w.L - g.range.lo]);
    }
    return;
  }
  UntilQueue queue(workspace, static_cast<size_t>(g.range.size()));
  long oldest = w.L, next = w.L;  // the queue holds the pairs of rows [oldest, next)
  for (long i = r.lo; i <= r.hi; ++i) {
    w.Advance(i);
    for (; oldest < w.L && oldest < next; ++oldest) queue.PopOldest();
    if (oldest == next) oldest = next = std::max(next, w.L);
    for (; next <= w.H; ++next) queue.Push(pair(next));
    if (w.L > w.H) {
      out[i - r.lo] = -kInf;
      continue;
    }
    const double prefix = w.L > i ? before.Over(i, w.L - 1) : kInf;
    out[i - r.lo] = std::min(prefix, queue.Sum().u);
  }
}

// Passes the rows each node is needed on down from the root (nodes after
// their operands), then computes the values up from the atoms.
std::vector<double> Evaluate(const Formula& formula, const Signals& s, Range root) {
  const std::vector<Node>& nodes = formula.nodes();
  for (const Node& n : nodes)
    if (n.op == Operator::kAtom)
      for (Signal column : ColumnsOf(n.signal))
        if (!s.Has(column))
          throw std::invalid_argument("requirements." + formula.name() + ": the signals hold no column '" +
                                      SignalName(column) + "'");
  std::vector<Range> need(nodes.size());
  need.back() = root;
  for (size_t k = nodes.size(); k-- > 0;) {
    const Node& n = nodes[k];
    const Range r = need[k];
    if (r.empty() || n.op == Operator::kAtom) continue;
    if (n.op == Operator::kAlways || n.op == Operator::kEventually || n.op == Operator::kUntil) {
      Windows w(s, n);
      const long first = w.First(r.lo), last = w.Last(r.hi);
      need[static_cast<size_t>(n.left)] = n.op == Operator::kUntil ? Range{r.lo, last} : Range{first, last};
      if (n.op == Operator::kUntil) need[static_cast<size_t>(n.right)] = Range{first, last};
    } else {
      need[static_cast<size_t>(n.left)] = r;
      if (n.right >= 0) need[static_cast<size_t>(n.right)] = r;
    }
  }
  Workspace& workspace = ThreadWorkspace();
  if (workspace.values.size() < nodes.size()) workspace.values.resize(nodes.size());
  std::vector<Values> values(nodes.size());
  for (size_t k = 0; k < nodes.size(); ++k) {
    const Node& n = nodes[k];
    const Range r = need[k];
    Values& out = values[k];
    out.range = r;
    if (r.empty()) continue;
    out.v = Room(workspace.values[k], static_cast<size_t>(r.size()));
    double* o = out.v;
    const long count = r.size();
    const auto operand = [&](int index) -> const Values& { return values[static_cast<size_t>(index)]; };
    switch (n.op) {
      case Operator::kAtom: EvaluateAtom(n, s, r, o); break;
      case Operator::kNot: {
        const Values& x = operand(n.left);
        for (long j = 0; j < count; ++j) o[j] = -x[r.lo + j];
        break;
      }
      case Operator::kAnd:
      case Operator::kOr:
      case Operator::kImplies: {
        const Values& x = operand(n.left);
        const Values& y = operand(n.right);
        if (n.op == Operator::kAnd)
          for (long j = 0; j < count; ++j) o[j] = std::min(x[r.lo + j], y[r.lo + j]);
        else if (n.op == Operator::kOr)
          for (long j = 0; j < count; ++j) o[j] = std::max(x[r.lo + j], y[r.lo + j]);
        else
          for (long j = 0; j < count; ++j) o[j] = std::max(-x[r.lo + j], y[r.lo + j]);
        break;
      }
      case Operator::kAlways: EvaluateWindowed<true>(n, s, operand(n.left), r, o); break;
      case Operator::kEventually: EvaluateWindowed<false>(n, s, operand(n.left), r, o); break;
      case Operator::kUntil: EvaluateUntil(n, s, operand(n.left), operand(n.right), r, o); break;
    }
  }
  const Values& result = values.back();
  return std::vector<double>(result.v, result.v + result.range.size());
}

}  // namespace

Signals::Signals(std::vector<double> t) : t_(std::move(t)) {
  if (t_.empty()) throw std::invalid_argument("signals: t must have at least one row");
  for (size_t i = 0; i < t_.size(); ++i) {
    if (!std::isfinite(t_[i]))
      throw std::invalid_argument("signals: t is not finite at row " + std::to_string(i));
    if (i > 0 && !(t_[i] > t_[i - 1]))
      throw std::invalid_argument("signals: t must increase strictly, row " + std::to_string(i) + " (t = " +
                                  FormatDouble(t_[i]) + ") follows t = " + FormatDouble(t_[i - 1]));
  }
  tolerance_ = 1e-9 * std::max({1.0, std::fabs(t_.front()), std::fabs(t_.back())});
}

void Signals::Set(const std::string& name, std::vector<double> values) {
  for (int k = 0; k < kColumnCount; ++k)
    if (name == SignalName(static_cast<Signal>(k))) return Set(static_cast<Signal>(k), std::move(values));
  std::vector<std::string> columns(SignalNames());
  columns.resize(kColumnCount);
  throw std::invalid_argument("signals: '" + name + "' is not a trajectory column (the columns are " + Join(columns) +
                              ")");
}

void Signals::Set(Signal column, std::vector<double> values) {
  const int k = static_cast<int>(column);
  const std::string name = SignalName(column);
  if (k >= kColumnCount)
    throw std::invalid_argument("signals: '" + name + "' is derived from other columns, not a trajectory column");
  if (values.size() != t_.size())
    throw std::invalid_argument("signals: column " + name + " has " + std::to_string(values.size()) +
                                " rows, t has " + std::to_string(t_.size()));
  for (size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      throw std::invalid_argument("signals: column " + name + " is not finite at row " + std::to_string(i) +
                                  " (t = " + FormatDouble(t_[i]) + ")");
  columns_[static_cast<size_t>(k)] = std::move(values);
  set_[static_cast<size_t>(k)] = true;
}

std::vector<double> Signals::TakeTimes() { return std::move(t_); }

std::vector<double> Signals::Take(Signal column) {
  const auto k = static_cast<size_t>(column);
  set_[k] = false;
  return std::move(columns_[k]);
}

bool Signals::Has(Signal signal) const {
  for (Signal column : ColumnsOf(signal))
    if (!set_[static_cast<size_t>(column)]) return false;
  return true;
}

double Robustness(const Formula& formula, const Signals& signals) {
  return Evaluate(formula, signals, Range{0, 0}).front();
}

std::vector<double> RobustnessAtEveryRow(const Formula& formula, const Signals& signals) {
  return Evaluate(formula, signals, Range{0, static_cast<long>(signals.rows()) - 1});
}

}  // namespace tra::requirements

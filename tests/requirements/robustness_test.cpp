// Robustness of requirements (src/requirements/robustness.cpp): values
// worked out by hand for each operator, the time tolerance of the windows,
// the signals' checks, and a brute-force evaluator written here from the
// semantics in stl.hpp (its own formula tree, text and O(n^2) loops, no code
// of the library) against the library on random formulas over random signals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "requirements/stl.hpp"
#include "support/refusal.hpp"

namespace tra::requirements {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using testing::RefusalOf;

// The five rows used by the hand-worked tests:
//   t     =  0    1    2    3    4
//   phi   =  1    3   -2    0.5  4
//   l_m   =  0   -1    2    5    1
//   phi_ref = 0.5 at every row
Signals FiveRows() {
  Signals s({0, 1, 2, 3, 4});
  s.Set("phi", {1, 3, -2, 0.5, 4});
  s.Set("l_m", {0, -1, 2, 5, 1});
  s.Set("phi_ref", {0.5, 0.5, 0.5, 0.5, 0.5});
  return s;
}

std::vector<double> Rows(const std::string& text, const Signals& s) {
  return RobustnessAtEveryRow(ParseRequirement("r", text), s);
}
double At0(const std::string& text, const Signals& s) { return Robustness(ParseRequirement("r", text), s); }

TEST(Robustness, AtomsAreTheDistanceToTheConstant) {
  const Signals s = FiveRows();
  // E < c and E <= c: c - E.  phi < 2 at row 0: 2 - 1 = 1.
  EXPECT_EQ(At0("phi < 2", s), 1.0);
  EXPECT_EQ(At0("phi <= 2", s), 1.0);
  // E > c and E >= c: E - c.  phi >= 2 at row 0: 1 - 2 = -1.
  EXPECT_EQ(At0("phi > 2", s), -1.0);
  EXPECT_EQ(At0("phi >= 2", s), -1.0);
  // phi > 0.5 at each row: phi - 0.5.
  EXPECT_EQ(Rows("phi > 0.5", s), (std::vector<double>{0.5, 2.5, -2.5, 0, 3.5}));
  // abs(phi) < 2: 2 - |phi| = 2-1, 2-3, 2-2, 2-0.5, 2-4.
  EXPECT_EQ(Rows("abs(phi) < 2", s), (std::vector<double>{1, -1, 0, 1.5, -2}));
  // e = phi - phi_ref = 0.5, 2.5, -2.5, 0, 3.5; e < 0: 0 - e.
  EXPECT_EQ(Rows("e < 0", s), (std::vector<double>{-0.5, -2.5, 2.5, 0, -3.5}));
  EXPECT_EQ(Rows("abs(e) >= 1", s), (std::vector<double>{-0.5, 1.5, 1.5, -1, 2.5}));
  // A negative constant: l_m > -1: l_m + 1.
  EXPECT_EQ(Rows("l_m > -1", s), (std::vector<double>{1, 0, 3, 6, 2}));
}

TEST(Robustness, DegreesAreRadiansTimes180OverPi) {
  const double pi = 3.14159265358979323846;
  Signals s({0, 1});
  s.Set("phi", {pi / 6, -pi / 4});       // 30 deg, -45 deg
  s.Set("phi_ref", {pi / 36, pi / 36});  // 5 deg
  // phi_deg > 29: 30 - 29 = 1; phi_ref_deg < 6: 6 - 5 = 1; e_deg = 25, -50.
  EXPECT_NEAR(At0("phi_deg > 29", s), 1.0, 1e-12);
  EXPECT_NEAR(At0("phi_ref_deg < 6", s), 1.0, 1e-12);
  const std::vector<double> e = Rows("abs(e_deg) < 40", s);
  EXPECT_NEAR(e[0], 15.0, 1e-12);
  EXPECT_NEAR(e[1], -10.0, 1e-12);
  // Exactly the documented expressions: (phi - phi_ref) * (180 / pi).
  EXPECT_EQ(Rows("e_deg > 0", s)[1], (-pi / 4 - pi / 36) * (180.0 / pi));
  EXPECT_EQ(Rows("phi_deg > 0", s)[0], (pi / 6) * (180.0 / pi));
}

TEST(Robustness, BooleanOperators) {
  const Signals s = FiveRows();
  // At row 0: a = phi < 2 has 1, b = phi > 3 has 1 - 3 = -2.
  EXPECT_EQ(At0("not phi < 2", s), -1.0);
  EXPECT_EQ(At0("phi < 2 and phi > 3", s), -2.0);           // min(1, -2)
  EXPECT_EQ(At0("phi < 2 or phi > 3", s), 1.0);             // max(1, -2)
  EXPECT_EQ(At0("phi < 2 implies phi > 3", s), -1.0);       // max(-1, -2)
  EXPECT_EQ(At0("phi > 3 implies phi < 2", s), 2.0);        // max(2, 1)
  EXPECT_EQ(At0("not (phi < 2 and phi > 3)", s), 2.0);      // -min(1, -2)
  // Every row of (phi > 0) and (l_m > 0): min(phi, l_m) = min(1,0), min(3,-1), min(-2,2), min(0.5,5), min(4,1).
  EXPECT_EQ(Rows("phi > 0 and l_m > 0", s), (std::vector<double>{0, -1, -2, 0.5, 1}));
  EXPECT_EQ(Rows("phi > 0 or l_m > 0", s), (std::vector<double>{1, 3, 2, 5, 4}));
}

TEST(Robustness, AlwaysAndEventuallyOverWindows) {
  const Signals s = FiveRows();
  // phi > 0 has the values of phi: 1, 3, -2, 0.5, 4 at t = 0..4.
  // always[0,2] at row 0: min(1, 3, -2) = -2.
  EXPECT_EQ(At0("always[0,2] phi > 0", s), -2.0);
  // always[1,3] at row i: rows t in [i+1, i+3]: {3,-2,0.5}, {-2,0.5,4}, {0.5,4}
  // (cut by the end), {4}, {} (empty: +inf).
  EXPECT_EQ(Rows("always[1,3] phi > 0", s), (std::vector<double>{-2, -2, 0.5, 4, kInf}));
  // eventually[1,3]: max of the same sets; -inf for the empty one.
  EXPECT_EQ(Rows("eventually[1,3] phi > 0", s), (std::vector<double>{3, 4, 4, 4, -kInf}));
  // [0,] runs to the end: suffix minima and maxima.
  EXPECT_EQ(Rows("always[0,] phi > 0", s), (std::vector<double>{-2, -2, -2, 0.5, 4}));
  EXPECT_EQ(Rows("eventually[0,] phi > 0", s), (std::vector<double>{4, 4, 4, 4, 4}));
  // A window between two rows holds none: always +inf, eventually -inf everywhere.
  EXPECT_EQ(Rows("always[0.5,0.9] phi > 0", s), (std::vector<double>(5, kInf)));
  EXPECT_EQ(Rows("eventually[0.5,0.9] phi > 0", s), (std::vector<double>(5, -kInf)));
  // [0.5,1.5] holds the next row alone: phi of row i + 1.
  EXPECT_EQ(Rows("always[0.5,1.5] phi > 0", s), (std::vector<double>{3, -2, 0.5, 4, kInf}));
  // A window starting beyond the run: empty at every row.
  EXPECT_EQ(At0("always[10,20] phi > 0", s), kInf);
  EXPECT_EQ(At0("eventually[10,] phi > 0", s), -kInf);
}

TEST(Robustness, Until) {
  const Signals s = FiveRows();
  // F = phi > 0: f = 1, 3, -2, 0.5, 4; G = l_m > 0: g = 0, -1, 2, 5, 1.
  // F until[1,3] G at row 0, j over rows 1..3:
  //   j=1: min(g1, min f[0..1]) = min(-1, 1) = -1
  //   j=2: min(g2, min f[0..2]) = min(2, -2) = -2
  //   j=3: min(g3, min f[0..3]) = min(5, -2) = -2       max: -1
  // row 1, j = 2..4: min(2, min(3,-2)) = -2, min(5, -2), min(1, -2): -2
  // row 2, j = 3..4: min(5, min(-2,0.5)) = -2, min(1, -2): -2
  // row 3, j = 4:    min(1, min(0.5, 4)) = 0.5
  // row 4: empty window: -inf
  EXPECT_EQ(Rows("phi > 0 until[1,3] l_m > 0", s), (std::vector<double>{-1, -2, -2, 0.5, -kInf}));
  // F until[0,2] G at row 0, j = 0..2: min(0, 1) = 0, min(-1, 1) = -1, min(2, -2) = -2: max 0.
  // row 3, j = 3..4: min(5, 0.5) = 0.5, min(1, min(0.5, 4)) = 0.5.
  const std::vector<double> u = Rows("phi > 0 until[0,2] l_m > 0", s);
  EXPECT_EQ(u[0], 0.0);
  EXPECT_EQ(u[3], 0.5);
  // F until[0,] G at row 1, j = 1..4: min(-1, 3) = -1, min(2, min(3,-2)) = -2, -2, -2: -1.
  EXPECT_EQ(Rows("phi > 0 until[0,] l_m > 0", s)[1], -1.0);
  // A window between rows: -inf.
  EXPECT_EQ(At0("phi > 0 until[0.2,0.8] l_m > 0", s), -kInf);
}

TEST(Robustness, NestedWindowsCountFromTheRowOfTheEnclosingFormula) {
  const Signals s = FiveRows();
  // eventually[0,1] l_m > 0 at row i: max(l_m[i], l_m[i+1]) = max(0,-1), max(-1,2), max(2,5), max(5,1), 1
  //                                                          = 0, 2, 5, 5, 1
  // phi > 0 implies that: max(-phi, ...) = max(-1,0), max(-3,2), max(2,5), max(-0.5,5), max(-4,1) = 0, 2, 5, 5, 1
  // always[0,] at row 0: 0; always[1,2] at row 0: min(2, 5) = 2.
  EXPECT_EQ(At0("always[0,] (phi > 0 implies eventually[0,1] l_m > 0)", s), 0.0);
  EXPECT_EQ(At0("always[1,2] (phi > 0 implies eventually[0,1] l_m > 0)", s), 2.0);
  // eventually[1,1.5] always[0,1] phi > 0: at row 0 the inner one at row 1: min(3, -2) = -2.
  EXPECT_EQ(At0("eventually[1,1.5] always[0,1] phi > 0", s), -2.0);
}

TEST(Robustness, WindowEndsHaveATimeTolerance) {
  // t = k * 0.1: t_3 = 0.30000000000000004, just past 0.3; eps = 1e-9 * max(1, 0, 0.4) = 1e-9.
  Signals s({0 * 0.1, 1 * 0.1, 2 * 0.1, 3 * 0.1, 4 * 0.1});
  ASSERT_GT(s.t()[3], 0.3);
  s.Set("phi", {5, 4, 3, 2, 1});
  EXPECT_EQ(At0("always[0,0.3] phi > 0", s), 2.0);           // rows 0..3: min(5,4,3,2); without eps 3
  EXPECT_EQ(At0("eventually[0.3,0.35] phi < 0", s), -2.0);    // row 3 alone: 0 - 2
  // A row 2e-9 past the end is outside, one 0.5e-9 past it inside (eps = 1e-9 * max(1, |t_0|, |t_2|)).
  Signals outside({0, 1, 1 + 2e-9});
  outside.Set("phi", {3, 2, -7});
  EXPECT_EQ(At0("always[0,1] phi > 0", outside), 2.0);
  Signals inside({0, 1, 1 + 0.5e-9});
  inside.Set("phi", {3, 2, -7});
  EXPECT_EQ(At0("always[0,1] phi > 0", inside), -7.0);
  // The tolerance scales with the times: at t = 1000 s, eps = 1e-9 * 1002 s.
  Signals late({1000, 1001, 1002 + 5e-7});
  late.Set("phi", {3, 2, -7});
  EXPECT_DOUBLE_EQ(late.tolerance(), 1e-9 * (1002 + 5e-7));
  EXPECT_EQ(At0("always[0,2] phi > 0", late), -7.0);
  // And at the start of a window: seen from row 0, row 1 (t = 1, phi 2) is inside
  // [a - eps, ...] for a = 1 + 0.5e-9, outside for a = 1 + 2e-9 (row 2 alone, phi -7).
  EXPECT_EQ(At0("eventually[1.0000000005,1.5] phi > 0", outside), 2.0);
  EXPECT_EQ(At0("eventually[1.000000002,1.5] phi > 0", outside), -7.0);
}

TEST(Robustness, RowZeroIsTheRequirementsRobustness) {
  const Signals s = FiveRows();
  for (const char* text : {"phi > 0 until[1,3] l_m > 0", "always[1,3] phi > 0", "eventually[0,] l_m > 4",
                           "not always[0,1] (phi > 0 or e < 0)"})
    EXPECT_EQ(At0(text, s), Rows(text, s)[0]) << text;
}

TEST(Signals, RefuseWhatTheyCannotHold) {
  EXPECT_EQ(RefusalOf([] { Signals(std::vector<double>{}); }), "signals: t must have at least one row");
  EXPECT_EQ(RefusalOf([] { Signals({0, 1, 1}); }), "signals: t must increase strictly, row 2 (t = 1) follows t = 1");
  EXPECT_EQ(RefusalOf([] { Signals({0, NAN}); }), "signals: t is not finite at row 1");
  Signals s({0, 0.5});
  EXPECT_EQ(RefusalOf([&] { s.Set("phii", {1, 2}); }),
            "signals: 'phii' is not a trajectory column (the columns are phi, phi_dot, l_m, l_m_dot, phi_ref, "
            "phi_meas, u_cmd, u, s, f_hat, f_r)");
  EXPECT_EQ(RefusalOf([&] { s.Set("e_deg", {1, 2}); }),
            "signals: 'e_deg' is not a trajectory column (the columns are phi, phi_dot, l_m, l_m_dot, phi_ref, "
            "phi_meas, u_cmd, u, s, f_hat, f_r)");
  EXPECT_EQ(RefusalOf([&] { s.Set(Signal::kE, {1, 2}); }),
            "signals: 'e' is derived from other columns, not a trajectory column");
  EXPECT_EQ(RefusalOf([&] { s.Set("u", {1, 2, 3}); }), "signals: column u has 3 rows, t has 2");
  EXPECT_EQ(RefusalOf([&] { s.Set("u", {1, INFINITY}); }), "signals: column u is not finite at row 1 (t = 0.5)");
  s.Set("phi", {0, 1});
  EXPECT_TRUE(s.Has(Signal::kPhi));
  EXPECT_TRUE(s.Has(Signal::kPhiDeg));
  EXPECT_FALSE(s.Has(Signal::kEDeg));  // needs phi_ref too
  EXPECT_EQ(RefusalOf([&] { Robustness(ParseRequirement("track", "always[0,] abs(e_deg) < 1"), s); }),
            "requirements.track: the signals hold no column 'phi_ref'");
  EXPECT_EQ(RefusalOf([&] { RobustnessAtEveryRow(ParseRequirement("track", "phi < 1 or u > 2"), s); }),
            "requirements.track: the signals hold no column 'u'");
}

TEST(Signals, OneRowAndTheTolerance) {
  Signals s({-3});
  s.Set("phi", {2});
  EXPECT_EQ(s.tolerance(), 1e-9 * 3);
  EXPECT_EQ(At0("always[0,] phi > 1", s), 1.0);
  EXPECT_EQ(At0("always[0.1,] phi > 1", s), kInf);
  EXPECT_EQ(At0("phi > 1 until[0,1] phi > 3", s), -1.0);  // j = 0: min(2 - 3, 2 - 1)
}

// ---------------------------------------------------------------------------
// The brute-force evaluator: its own formula tree, written as text the way a
// person might (full parentheses, random blanks), evaluated straight from
// the definitions in stl.hpp at every row.

struct Tree {
  enum Kind { kAtom, kNot, kAnd, kOr, kImplies, kAlways, kEventually, kUntil } kind = kAtom;
  std::string signal;
  bool absolute = false;
  std::string comparison;
  double constant = 0;
  double a = 0, b = 0;
  bool open = false;
  std::unique_ptr<Tree> left, right;
};

const std::vector<std::string> kSignals = {"phi",   "phi_dot", "l_m", "l_m_dot", "phi_ref", "phi_meas",
                                           "u_cmd", "u",       "s",   "f_hat",   "f_r",     "e",
                                           "phi_deg", "e_deg", "phi_ref_deg"};
const std::vector<std::string> kColumns(kSignals.begin(), kSignals.begin() + 11);

struct Recording {
  std::vector<double> t;
  std::map<std::string, std::vector<double>> columns;
};

std::string Number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

class Brute {
 public:
  Brute(std::mt19937_64& rng) : rng_(rng) {}

  double Uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  int Int(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }

  // Rows on a uniform grid k * dt, on a random one, or clustered (tiny and
  // large steps); values small integers (ties) or reals.
  Recording RandomRun() {
    Recording run;
    const int n = Int(1, 30);
    const int grid = Int(0, 2);
    const double dt = std::vector<double>{0.1, 0.25, 0.3, 0.001}[static_cast<size_t>(Int(0, 3))];
    const double t0 = std::vector<double>{0, 0, 0.5, 100}[static_cast<size_t>(Int(0, 3))];
    double t = t0;
    for (int k = 0; k < n; ++k) {
      if (grid == 0) {
        run.t.push_back(t0 + k * dt);
      } else {
        run.t.push_back(t);
        t += grid == 1 ? Uniform(0.01, 1.0) : (Int(0, 1) ? 1e-6 : Uniform(0.2, 2.0));
      }
    }
    for (const std::string& c : kColumns) {
      std::vector<double> v(static_cast<size_t>(n));
      const bool ties = Int(0, 1) == 0;
      for (double& x : v) x = ties ? Int(-3, 3) : Uniform(-4, 4);
      run.columns[c] = v;
    }
    span_ = run.t.back() - run.t.front();
    step_ = grid == 0 ? dt : 0.3;
    return run;
  }

  double RandomTime() {
    switch (Int(0, 4)) {
      case 0: return 0;
      case 1: return Int(0, 6) * step_;  // on the grid (rounding errors of k * dt)
      case 2: return Uniform(0, span_ + 0.5);
      case 3: return span_ + Uniform(0.1, 2);  // beyond the end of the run
      default: return Uniform(0, 0.05);
    }
  }

  std::unique_ptr<Tree> RandomTree(int depth) {
    auto node = std::make_unique<Tree>();
    if (depth == 0 || Int(0, 9) < 2) {
      node->kind = Tree::kAtom;
      node->signal = kSignals[static_cast<size_t>(Int(0, static_cast<int>(kSignals.size()) - 1))];
      node->absolute = Int(0, 2) == 0;
      node->comparison = std::vector<std::string>{"<", "<=", ">", ">="}[static_cast<size_t>(Int(0, 3))];
      node->constant = Int(0, 1) ? Int(-3, 3) : Uniform(-4, 4);
      return node;
    }
    node->kind = static_cast<Tree::Kind>(Int(1, 7));
    if (node->kind == Tree::kAlways || node->kind == Tree::kEventually || node->kind == Tree::kUntil) {
      node->a = RandomTime();
      node->open = Int(0, 3) == 0;
      const int end = Int(0, 3);
      node->b = node->a + (end == 0 ? Uniform(1e-3, 0.05) : end == 1 ? Int(1, 5) * step_ : Uniform(0.01, span_ + 1));
    }
    node->left = RandomTree(depth - 1);
    if (node->kind == Tree::kAnd || node->kind == Tree::kOr || node->kind == Tree::kImplies ||
        node->kind == Tree::kUntil)
      node->right = RandomTree(depth - 1);
    return node;
  }

  // Text with every operand in parentheses and random blanks where blanks may be.
  std::string Text(const Tree& n) {
    const auto blank = [&] { return std::string(static_cast<size_t>(Int(0, 2)), Int(0, 3) ? ' ' : '\t'); };
    const auto window = [&] {
      return "[" + blank() + Number(n.a) + blank() + "," + blank() + (n.open ? "" : Number(n.b) + blank()) + "]";
    };
    const auto operand = [&](const Tree& x) { return "(" + blank() + Text(x) + blank() + ")"; };
    switch (n.kind) {
      case Tree::kAtom:
        return (n.absolute ? "abs" + blank() + "(" + blank() + n.signal + blank() + ")" : n.signal) + blank() +
               n.comparison + blank() + Number(n.constant);
      case Tree::kNot: return "not " + blank() + operand(*n.left);
      case Tree::kAlways: return "always" + blank() + window() + blank() + operand(*n.left);
      case Tree::kEventually: return "eventually" + blank() + window() + blank() + operand(*n.left);
      case Tree::kUntil: return operand(*n.left) + blank() + "until" + blank() + window() + blank() + operand(*n.right);
      case Tree::kAnd: return operand(*n.left) + " and " + operand(*n.right);
      case Tree::kOr: return operand(*n.left) + " or " + operand(*n.right);
      case Tree::kImplies: return operand(*n.left) + blank() + " implies " + operand(*n.right);
    }
    return "";
  }

 private:
  std::mt19937_64& rng_;
  double span_ = 1, step_ = 0.1;
};

// rho(n, i) at every row i, straight from the definitions.
std::vector<double> BruteRobustness(const Tree& n, const Recording& run) {
  const std::vector<double>& t = run.t;
  const size_t rows = t.size();
  const double eps = 1e-9 * std::max({1.0, std::fabs(t.front()), std::fabs(t.back())});
  const double pi = 3.14159265358979323846;
  std::vector<double> out(rows);
  const auto in_window = [&](size_t i, size_t j) {
    return j >= i && t[j] >= (t[i] + n.a) - eps && (n.open || t[j] <= (t[i] + n.b) + eps);
  };
  if (n.kind == Tree::kAtom) {
    for (size_t i = 0; i < rows; ++i) {
      const auto col = [&](const char* name) { return run.columns.at(name)[i]; };
      double e;
      if (n.signal == "e") e = col("phi") - col("phi_ref");
      else if (n.signal == "phi_deg") e = col("phi") * (180.0 / pi);
      else if (n.signal == "e_deg") e = (col("phi") - col("phi_ref")) * (180.0 / pi);
      else if (n.signal == "phi_ref_deg") e = col("phi_ref") * (180.0 / pi);
      else e = run.columns.at(n.signal)[i];
      if (n.absolute) e = std::fabs(e);
      out[i] = n.comparison[0] == '<' ? n.constant - e : e - n.constant;
    }
    return out;
  }
  const std::vector<double> f = BruteRobustness(*n.left, run);
  const std::vector<double> g = n.right ? BruteRobustness(*n.right, run) : std::vector<double>();
  for (size_t i = 0; i < rows; ++i) {
    switch (n.kind) {
      case Tree::kNot: out[i] = -f[i]; break;
      case Tree::kAnd: out[i] = std::min(f[i], g[i]); break;
      case Tree::kOr: out[i] = std::max(f[i], g[i]); break;
      case Tree::kImplies: out[i] = std::max(-f[i], g[i]); break;
      case Tree::kAlways:
        out[i] = kInf;
        for (size_t j = 0; j < rows; ++j)
          if (in_window(i, j)) out[i] = std::min(out[i], f[j]);
        break;
      case Tree::kEventually:
        out[i] = -kInf;
        for (size_t j = 0; j < rows; ++j)
          if (in_window(i, j)) out[i] = std::max(out[i], f[j]);
        break;
      case Tree::kUntil:
        out[i] = -kInf;
        for (size_t j = 0; j < rows; ++j) {
          if (!in_window(i, j)) continue;
          double before = kInf;
          for (size_t k = i; k <= j; ++k) before = std::min(before, f[k]);
          out[i] = std::max(out[i], std::min(g[j], before));
        }
        break;
      case Tree::kAtom: break;
    }
  }
  return out;
}

Signals ToSignals(const Recording& run) {
  Signals s(run.t);
  for (const auto& [name, values] : run.columns) s.Set(name, values);
  return s;
}

TEST(Robustness, EqualsTheBruteForceEvaluatorOnRandomFormulas) {
  std::mt19937_64 rng(20250611);
  Brute brute(rng);
  long compared = 0, infinite = 0, nested = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const Recording run = brute.RandomRun();
    const std::unique_ptr<Tree> tree = brute.RandomTree(brute.Int(1, 4));
    const std::string text = brute.Text(*tree);
    const Formula formula = ParseRequirement("random", text);
    const Signals signals = ToSignals(run);
    const std::vector<double> expected = BruteRobustness(*tree, run);
    const std::vector<double> got = RobustnessAtEveryRow(formula, signals);
    ASSERT_EQ(got.size(), expected.size());
    for (size_t i = 0; i < got.size(); ++i) {
      ASSERT_EQ(got[i], expected[i]) << "row " << i << " of " << got.size() << ", trial " << trial << ": " << text;
      infinite += std::isinf(expected[i]);
    }
    ASSERT_EQ(Robustness(formula, signals), expected[0]) << text;
    // The canonical text means the same formula.
    const std::string canonical = CanonicalText(formula);
    const Formula again = ParseRequirement("random", canonical);
    ASSERT_EQ(CanonicalText(again), canonical) << text;
    ASSERT_EQ(RobustnessAtEveryRow(again, signals), got) << canonical;
    compared += static_cast<long>(got.size());
    nested += formula.nodes().size() >= 5;
  }
  // The random cases reach what they are meant to: many rows, empty windows, deep formulas.
  EXPECT_GT(compared, 40000);
  EXPECT_GT(infinite, 2000);
  EXPECT_GT(nested, 1000);
}

// Take and TakeTimes give back what was moved in, the very buffers (no copy),
// and leave the column unset.
TEST(Robustness, SignalsGiveTheirBuffersBack) {
  std::vector<double> t = {0, 0.5, 1}, phi = {0.1, -0.2, 0.3};
  const double* t_data = t.data();
  const double* phi_data = phi.data();
  Signals s(std::move(t));
  s.Set(Signal::kPhi, std::move(phi));
  ASSERT_TRUE(s.Has(Signal::kPhi));
  EXPECT_EQ(Robustness(ParseRequirement("r", "always[0,] phi < 1"), s), 0.7);
  const std::vector<double> phi_back = s.Take(Signal::kPhi);
  EXPECT_FALSE(s.Has(Signal::kPhi));
  EXPECT_EQ(phi_back, (std::vector<double>{0.1, -0.2, 0.3}));
  EXPECT_EQ(phi_back.data(), phi_data);
  const std::vector<double> t_back = s.TakeTimes();
  EXPECT_EQ(t_back, (std::vector<double>{0, 0.5, 1}));
  EXPECT_EQ(t_back.data(), t_data);
}


}  // namespace
}  // namespace tra::requirements

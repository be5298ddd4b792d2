// Requirements stated as signal temporal logic (STL) formulas over a run's
// recorded trajectory, and their quantitative robustness. The grammar and the
// semantics are written out below, in a form meant to be copied into the
// model document and into `--help`.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace tra::requirements {

/**
@page requirements_stl Requirements in signal temporal logic

A study states requirements in its `[requirements]` section, one a line:

    [requirements]
    track   = always[2,] abs(e_deg) < 0.5
    settle  = eventually[0,3] always[0,] abs(e_deg) < 0.1
    bounded = always[0,] (abs(u) < 30 or abs(e_deg) < 2)
    recover = always[0,] (abs(e_deg) > 1 implies eventually[0,0.5] abs(e_deg) < 0.2)

Each is a formula of signal temporal logic over the run's trajectory; its
*robustness* is a number whose sign says whether the run meets it (> 0 it
does, < 0 it does not) and whose size says by how much, in the units of the
signals it compares.

## Grammar

    formula  := implies
    implies  := or [ "implies" implies ]              right-associative
    or       := and { "or" and }                      left-associative
    and      := until { "and" until }                 left-associative
    until    := unary [ "until" window until ]        right-associative
    unary    := "not" unary
              | "always" window unary
              | "eventually" window unary
              | primary
    primary  := "(" formula ")" | atom
    atom     := expr ( "<" | "<=" | ">" | ">=" ) number
    expr     := signal | "abs" "(" signal ")"
    window   := "[" time "," [ time ] "]"             "[a,]" runs to the end of the run
    time     := number >= 0, in seconds
    number   := [+-] digits [ "." digits ] [ ( "e" | "E" ) [+-] digits ]
              | [+-] "." digits [ ( "e" | "E" ) [+-] digits ]

Precedence, tightest first (F, G, H stand for formulas): an atom; the
prefix operators `not`, `always`, `eventually`, each over the unary
expression that follows it (so `always[0,1] F until[0,2] G` is
`(always[0,1] F) until[0,2] G` and `not phi < 1 and u > 2` is
`(not phi < 1) and u > 2`); `until`; `and`; `or`; `implies`.
`F implies G implies H` is `F implies (G implies H)` and
`F until[0,1] G until[0,2] H` is `F until[0,1] (G until[0,2] H)`; `and` and
`or` group to the left. Parentheses group as usual. Keywords and signal names are lower case and case-sensitive;
blanks (spaces, tabs) may stand between any two tokens and are needed only
between two words. A window `[a,b]` needs `0 <= a < b`; `[a,]` needs `a >= 0`.
Numbers are decimal and finite (no `inf`, `nan` or hexadecimal forms).

Signals, the columns of trajectory.csv (units as there):

| signal | meaning |
|---|---|
| `phi`, `phi_dot` | roll angle [rad], rate [rad/s] |
| `l_m`, `l_m_dot` | mass position [m], velocity [m/s] |
| `phi_ref` | reference angle [rad] |
| `phi_meas` | measured angle [rad] |
| `u_cmd`, `u` | command computed, input applied to the plant |
| `s`, `f_hat` | sliding variable, disturbance estimate (0 for the PID) |
| `f_r` | roll acceleration from the moving mass [rad/s^2] |

and the derived signals, computed row by row exactly as written here:

| signal | definition |
|---|---|
| `e` | `phi - phi_ref` [rad] |
| `phi_deg` | `phi * (180 / pi)` [deg] |
| `e_deg` | `(phi - phi_ref) * (180 / pi)` [deg] |
| `phi_ref_deg` | `phi_ref * (180 / pi)` [deg] |

(`180 / pi` is the double nearest to 180 / 3.14159265358979323846.)

## Semantics: discrete-time space robustness

The robustness rho(F, i) of formula F at row i of a run with rows
`t_0 < t_1 < ... < t_{n-1}` (not necessarily uniform) is, after Donze and
Maler (2010), "Robust satisfaction of temporal logic over real-valued
signals":

| formula | rho(F, i) |
|---|---|
| `E < c`, `E <= c` | `c - E(i)` |
| `E > c`, `E >= c` | `E(i) - c` |
| `not F` | `-rho(F, i)` |
| `F and G` | `min(rho(F, i), rho(G, i))` |
| `F or G` | `max(rho(F, i), rho(G, i))` |
| `F implies G` | `max(-rho(F, i), rho(G, i))`, i.e. `(not F) or G` |
| `always[a,b] F` | min of rho(F, j) over j in W(i, a, b); +inf if W is empty |
| `eventually[a,b] F` | max of rho(F, j) over j in W(i, a, b); -inf if W is empty |
| `F until[a,b] G` | max over j in W(i, a, b) of min(rho(G, j), min of rho(F, k) over i <= k <= j); -inf if W is empty |

where the window W(i, a, b) is the set of rows j with

    j >= i  and  t_j >= (t_i + a) - eps  and  t_j <= (t_i + b) + eps

(`b = +inf` for `[a,]`), the sums and differences taken in double precision
in that order, and `eps = 1e-9 * max(1 s, |t_0|, |t_{n-1}|)`: a row that a
floating-point grid puts a rounding error past a window's end (t = 3 * 0.1 =
0.30000000000000004 for `[0, 0.3]`) still belongs to it. Times in a window
are relative to the row at which the enclosing formula is evaluated: in
`always[0,] (abs(e_deg) > 1 implies eventually[0,2] abs(e_deg) < 0.2)` the
`[0,2]` counts from each row the `always` looks at. A window cut by the end of the run uses the
rows that exist; one with no row at all gives the values above for an empty
window.

A requirement's robustness is rho(F, 0): its formula at the first row.
`<` and `<=` (and `>` and `>=`) have the same robustness: a robustness of
exactly 0 is the boundary, met or not depending on the comparison.
Every value is a min or max of the atoms' values `+-(E(j) - c)`, or +-inf,
so robustness is computed without rounding beyond that of the atoms.

Cost: each operator is evaluated once, over the rows its parent needs (the
outermost one at row 0 alone), so a formula costs O(rows) per operator:
sliding-window minima and maxima with monotone deques (after Lemire, 2006,
"Streaming maximum-minimum filter using no more than three comparisons per
element"), one backward pass for a window `[a,]` that runs to the end, and
for `until` a two-stack sliding aggregate of the pairs (value, min of F).
*/

/// The signals a formula may name: the trajectory columns, then the derived ones.
enum class Signal {
  kPhi,
  kPhiDot,
  kLm,
  kLmDot,
  kPhiRef,
  kPhiMeas,
  kUCmd,
  kU,
  kS,
  kFHat,
  kFr,
  // derived (computed from the columns above)
  kE,
  kPhiDeg,
  kEDeg,
  kPhiRefDeg,
};
/// How many trajectory columns there are (the signals before kE).
constexpr int kColumnCount = 11;
/// How many signals there are.
constexpr int kSignalCount = 15;

/// The name of a signal as a formula writes it ("phi", "e_deg", ...).
const char* SignalName(Signal signal);
/// Every signal's name, in the order of the enum: the columns of
/// trajectory.csv (without t and mass_mode), then e, phi_deg, e_deg, phi_ref_deg.
std::vector<std::string> SignalNames();
/// The trajectory columns `signal` is computed from: itself for a column,
/// phi and phi_ref for e and e_deg, phi for phi_deg, phi_ref for phi_ref_deg.
std::vector<Signal> ColumnsOf(Signal signal);

enum class Operator { kAtom, kNot, kAnd, kOr, kImplies, kAlways, kEventually, kUntil };
enum class Comparison { kLess, kLessEqual, kGreater, kGreaterEqual };

/// One operator or atom of a formula.
struct Node {
  Operator op = Operator::kAtom;
  // An atom: [abs(]signal[)] comparison constant.
  Signal signal = Signal::kPhi;
  bool absolute = false;
  Comparison comparison = Comparison::kLess;
  double constant = 0;
  // always, eventually, until: the window [begin, end] [s], relative;
  // end = +inf for [a,].
  double begin = 0, end = 0;
  /// Operands, indices of earlier nodes: `left` alone for not, always,
  /// eventually; both for and, or, implies, until (`F until G`: left F, right G).
  int left = -1, right = -1;
};

/// A parsed requirement: its name and its formula as a tree of nodes stored
/// operands first, the whole formula last.
class Formula {
 public:
  /// @throws std::invalid_argument unless `nodes` is a tree in that order:
  /// each operand an earlier node, used once, the last node the root, the
  /// windows valid (0 <= begin < end).
  Formula(std::string name, std::vector<Node> nodes);

  const std::string& name() const { return name_; }
  const std::vector<Node>& nodes() const { return nodes_; }

 private:
  std::string name_;
  std::vector<Node> nodes_;
};

/// Parses the formula of requirement `name` (see the grammar above).
/// @throws std::invalid_argument "requirements.NAME: at POS: expected WHAT"
/// (POS the 1-based character position in `text`), or "...: at POS: unknown
/// signal 'x' (the signals are ...)", "...: at POS: expected a time >= 0, is
/// '-1'", "...: at POS: expected a window end > A, is 'B'".
Formula ParseRequirement(const std::string& name, const std::string& text);

/// The formula in canonical form: keywords and signals as in the grammar,
/// one blank around binary operators and comparisons, none inside windows
/// or after `abs`, numbers in the shortest form that reads back to the same
/// double, parentheses only where precedence needs them. Parsing the
/// canonical form gives the same tree; the canonical form of that is the same text.
std::string CanonicalText(const Formula& formula);

/// The trajectory columns the formula reads (a derived signal counts as
/// the columns it is computed from), each once, in the order of the Signal enum.
std::vector<std::string> SignalsUsed(const Formula& formula);

/// A run's recorded signals: the times and the trajectory columns, each a
/// vector of one value per row (owned: move them in). Derived signals are
/// computed from their columns when a formula reads them.
class Signals {
 public:
  /// @throws std::invalid_argument unless `t` has at least one row and its
  /// values are finite and strictly increasing.
  explicit Signals(std::vector<double> t);

  /// Sets column `name` (a trajectory column, not a derived signal).
  /// @throws std::invalid_argument for another name, a length other than
  /// the rows of t, or a value that is not finite (naming the row).
  void Set(const std::string& name, std::vector<double> values);
  void Set(Signal column, std::vector<double> values);

  const std::vector<double>& t() const { return t_; }
  size_t rows() const { return t_.size(); }
  /// True when the signal can be read: its column (or, for a derived
  /// signal, all the columns it is computed from) was set.
  bool Has(Signal signal) const;
  /// @pre Has(column), column a trajectory column
  const std::vector<double>& Column(Signal column) const { return columns_[static_cast<size_t>(column)]; }
  /// The time tolerance eps of the windows: 1e-9 * max(1, |t_0|, |t_{n-1}|) [s].
  double tolerance() const { return tolerance_; }
  /// Moves the times out (the signals hold no row after it): a caller that
  /// moved its buffers in takes them back, so that their memory serves again.
  std::vector<double> TakeTimes();
  /// Moves column `column` out (Has(column) is false after it).
  /// @pre column a trajectory column
  std::vector<double> Take(Signal column);

 private:
  std::vector<double> t_;
  std::array<std::vector<double>, kColumnCount> columns_;
  std::array<bool, kColumnCount> set_{};
  double tolerance_ = 0;
};

/// The requirement's robustness: rho(F, 0), +-inf when it rests on empty windows.
/// Safe to call from several threads at once; each thread keeps its own
/// scratch buffers from one call to the next (about 8 bytes per row and
/// operator of the largest formula it evaluated), so that a run's
/// requirements allocate no memory after the first.
/// @throws std::invalid_argument "requirements.NAME: the signals hold no column 'x'"
/// when a column the formula reads was not set.
double Robustness(const Formula& formula, const Signals& signals);

/// rho(F, i) at every row i (the first is Robustness()).
/// @throws std::invalid_argument as Robustness().
std::vector<double> RobustnessAtEveryRow(const Formula& formula, const Signals& signals);

}  // namespace tra::requirements

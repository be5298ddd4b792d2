// The formula of a requirement: its reader (recursive descent over the
// grammar of stl.hpp), its canonical printer and the signals it reads.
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

constexpr const char* kSignalNames[kSignalCount] = {
    "phi", "phi_dot", "l_m", "l_m_dot", "phi_ref", "phi_meas", "u_cmd", "u",
    "s",   "f_hat",   "f_r", "e",       "phi_deg", "e_deg",    "phi_ref_deg"};

// How deep operators and parentheses may nest: far beyond any requirement a
// person writes, and shallow enough for the recursive reader and printer.
constexpr int kMaxDepth = 200;

bool IsUnary(Operator op) { return op == Operator::kNot || op == Operator::kAlways || op == Operator::kEventually; }
bool IsTemporal(Operator op) {
  return op == Operator::kAlways || op == Operator::kEventually || op == Operator::kUntil;
}

// The nesting depth of a node: 0 for an atom, one more than its deepest operand
// for an operator (`depth` holds those of the earlier nodes).
int DepthOf(const std::vector<int>& depth, const Node& node) {
  if (node.left < 0) return 0;
  int d = depth[static_cast<size_t>(node.left)];
  if (node.right >= 0) d = std::max(d, depth[static_cast<size_t>(node.right)]);
  return d + 1;
}

bool IsWordChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}
bool IsDigit(char c) { return c >= '0' && c <= '9'; }

const char* const kExpectedOperand = "expected a signal, 'abs', 'not', 'always', 'eventually' or '('";
const char* const kExpectedOperator = "expected 'and', 'or', 'implies', 'until' or ";

class Parser {
 public:
  Parser(const std::string& name, const std::string& text) : name_(name), text_(text) {}

  Formula Parse() {
    ParseImplies();
    SkipBlanks();
    if (pos_ < text_.size()) Fail(pos_, std::string(kExpectedOperator) + "the end of the formula");
    return Formula(name_, std::move(nodes_));
  }

 private:
  // Counts what nests the recursion (parentheses, prefix operators, the right
  // operands of implies and until), refusing more than kMaxDepth levels
  // before the recursion goes deeper.
  class Nest {
   public:
    Nest(Parser& parser, size_t at) : parser_(parser) {
      if (++parser_.nesting_ > kMaxDepth) parser_.FailTooDeep(at);
    }
    ~Nest() { --parser_.nesting_; }
    Nest(const Nest&) = delete;
    Nest& operator=(const Nest&) = delete;

   private:
    Parser& parser_;
  };

  [[noreturn]] void Fail(size_t at, const std::string& what) const {
    throw std::invalid_argument("requirements." + name_ + ": at " + std::to_string(at + 1) + ": " + what);
  }
  [[noreturn]] void FailTooDeep(size_t at) const {
    Fail(at, "formula nested deeper than " + std::to_string(kMaxDepth) + " levels");
  }

  void SkipBlanks() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
  }
  bool Eat(char c) {
    SkipBlanks();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  // The word (letters, digits, '_') at the position after blanks, without taking it.
  std::string PeekWord() {
    SkipBlanks();
    size_t end = pos_;
    if (end < text_.size() && IsDigit(text_[end])) return "";
    while (end < text_.size() && IsWordChar(text_[end])) ++end;
    return text_.substr(pos_, end - pos_);
  }
  bool EatKeyword(const char* word) {
    if (PeekWord() != word) return false;
    pos_ += std::char_traits<char>::length(word);
    return true;
  }

  int Add(Node node, size_t at) {
    const int depth = DepthOf(depth_, node);
    if (depth > kMaxDepth) FailTooDeep(at);
    nodes_.push_back(node);
    depth_.push_back(depth);
    return static_cast<int>(nodes_.size()) - 1;
  }
  int AddBinary(Operator op, int left, int right, size_t at) {
    Node node;
    node.op = op;
    node.left = left;
    node.right = right;
    return Add(node, at);
  }

  // implies := or [ "implies" implies ]
  int ParseImplies() {
    const int left = ParseOr();
    SkipBlanks();
    const size_t at = pos_;
    if (!EatKeyword("implies")) return left;
    Nest nest(*this, at);
    const int right = ParseImplies();
    return AddBinary(Operator::kImplies, left, right, at);
  }

  // or := and { "or" and }
  int ParseOr() { return ParseLeftChain("or", Operator::kOr, &Parser::ParseAnd); }
  // and := until { "and" until }
  int ParseAnd() { return ParseLeftChain("and", Operator::kAnd, &Parser::ParseUntil); }

  // operand { keyword operand }, nested to the left.
  int ParseLeftChain(const char* keyword, Operator op, int (Parser::*operand)()) {
    int left = (this->*operand)();
    for (;;) {
      SkipBlanks();
      const size_t at = pos_;
      if (!EatKeyword(keyword)) return left;
      left = AddBinary(op, left, (this->*operand)(), at);
    }
  }

  // until := unary [ "until" window until ]
  int ParseUntil() {
    const int left = ParseUnary();
    SkipBlanks();
    const size_t at = pos_;
    if (!EatKeyword("until")) return left;
    Nest nest(*this, at);
    Node node;
    node.op = Operator::kUntil;
    ParseWindow(node);
    node.left = left;
    node.right = ParseUntil();
    return Add(node, at);
  }

  // unary := "not" unary | "always" window unary | "eventually" window unary | primary
  int ParseUnary() {
    SkipBlanks();
    const size_t at = pos_;
    Node node;
    if (EatKeyword("not")) {
      node.op = Operator::kNot;
    } else if (EatKeyword("always")) {
      node.op = Operator::kAlways;
      ParseWindow(node);
    } else if (EatKeyword("eventually")) {
      node.op = Operator::kEventually;
      ParseWindow(node);
    } else {
      return ParsePrimary();
    }
    Nest nest(*this, at);
    node.left = ParseUnary();
    return Add(node, at);
  }

  // primary := "(" formula ")" | atom
  int ParsePrimary() {
    SkipBlanks();
    const size_t at = pos_;
    if (!Eat('(')) return ParseAtom();
    Nest nest(*this, at);
    const int inner = ParseImplies();
    if (!Eat(')')) Fail(pos_, std::string(kExpectedOperator) + "')'");
    return inner;
  }

  // atom := expr ( "<" | "<=" | ">" | ">=" ) number;  expr := signal | "abs" "(" signal ")"
  int ParseAtom() {
    SkipBlanks();
    const size_t at = pos_;
    const std::string word = PeekWord();
    if (word.empty() || word == "and" || word == "or" || word == "implies" || word == "until")
      Fail(at, kExpectedOperand);
    Node node;
    node.op = Operator::kAtom;
    if (EatKeyword("abs")) {
      if (!Eat('(')) Fail(pos_, "expected '('");
      node.absolute = true;
      node.signal = ParseSignal();
      if (!Eat(')')) Fail(pos_, "expected ')'");
    } else {
      node.signal = ParseSignal();
    }
    SkipBlanks();
    const auto next = [&](char c) { return pos_ < text_.size() && text_[pos_] == c; };
    if (next('<') || next('>')) {
      const bool less = next('<');
      ++pos_;
      const bool equal = next('=');
      if (equal) ++pos_;
      node.comparison = less ? (equal ? Comparison::kLessEqual : Comparison::kLess)
                             : (equal ? Comparison::kGreaterEqual : Comparison::kGreater);
    } else {
      Fail(pos_, "expected '<', '<=', '>' or '>='");
    }
    SkipBlanks();
    const size_t constant_at = pos_;
    const std::string token = ScanNumber();
    if (token.empty()) Fail(constant_at, "expected a number");
    node.constant = ToDouble(token, constant_at);
    return Add(node, at);
  }

  Signal ParseSignal() {
    SkipBlanks();
    const size_t at = pos_;
    const std::string word = PeekWord();
    if (word.empty()) Fail(at, "expected a signal");
    for (int k = 0; k < kSignalCount; ++k) {
      if (word == kSignalNames[k]) {
        pos_ += word.size();
        return static_cast<Signal>(k);
      }
    }
    Fail(at, "unknown signal '" + word + "' (the signals are " + Join(SignalNames()) + ")");
  }

  // window := "[" time "," [ time ] "]"
  void ParseWindow(Node& node) {
    if (!Eat('[')) Fail(pos_, "expected '['");
    SkipBlanks();
    node.begin = ParseTime("expected a number");
    if (!Eat(',')) Fail(pos_, "expected ','");
    if (Eat(']')) {
      node.end = std::numeric_limits<double>::infinity();
      return;
    }
    SkipBlanks();
    const size_t end_at = pos_;
    const std::string token = PeekNumber();
    node.end = ParseTime("expected a number or ']'");
    if (!(node.end > node.begin))
      Fail(end_at, "expected a window end > " + FormatDouble(node.begin) + ", is '" + token + "'");
    if (!Eat(']')) Fail(pos_, "expected ']'");
  }

  double ParseTime(const char* expected) {
    const size_t at = pos_;
    const std::string token = ScanNumber();
    if (token.empty()) Fail(at, expected);
    const double v = ToDouble(token, at);
    if (v < 0) Fail(at, "expected a time >= 0, is '" + token + "'");
    return v + 0.0;  // -0 reads as 0
  }

  // The number at the position: [+-] (digits [. digits] | . digits) [(e|E) [+-] digits],
  // taken; empty (nothing taken) if there is none.
  std::string ScanNumber() {
    const std::string token = PeekNumber();
    pos_ += token.size();
    return token;
  }
  std::string PeekNumber() const {
    size_t p = pos_;
    const auto at = [&](size_t q) { return q < text_.size() ? text_[q] : '\0'; };
    if (at(p) == '+' || at(p) == '-') ++p;
    const size_t digits_begin = p;
    while (IsDigit(at(p))) ++p;
    const bool integer_part = p > digits_begin;
    if (at(p) == '.' && IsDigit(at(p + 1))) {
      ++p;
      while (IsDigit(at(p))) ++p;
    } else if (!integer_part) {
      return "";
    }
    if (at(p) == 'e' || at(p) == 'E') {
      size_t q = p + 1;
      if (at(q) == '+' || at(q) == '-') ++q;
      if (IsDigit(at(q))) {
        while (IsDigit(at(q))) ++q;
        p = q;
      }
    }
    return text_.substr(pos_, p - pos_);
  }

  double ToDouble(const std::string& token, size_t at) const {
    try {
      return ParseDouble("number", token);
    } catch (const std::invalid_argument&) {
      Fail(at, "expected a finite number, is '" + token + "'");
    }
  }

  const std::string& name_;
  const std::string& text_;
  size_t pos_ = 0;
  int nesting_ = 0;
  std::vector<Node> nodes_;
  std::vector<int> depth_;
};

// Binding strength in the printer: higher binds tighter.
int Level(Operator op) {
  switch (op) {
    case Operator::kImplies: return 1;
    case Operator::kOr: return 2;
    case Operator::kAnd: return 3;
    case Operator::kUntil: return 4;
    case Operator::kNot:
    case Operator::kAlways:
    case Operator::kEventually: return 5;
    case Operator::kAtom: break;
  }
  return 6;
}

const char* Keyword(Operator op) {
  switch (op) {
    case Operator::kNot: return "not";
    case Operator::kAnd: return "and";
    case Operator::kOr: return "or";
    case Operator::kImplies: return "implies";
    case Operator::kAlways: return "always";
    case Operator::kEventually: return "eventually";
    case Operator::kUntil: return "until";
    case Operator::kAtom: break;
  }
  return "";
}

const char* ComparisonText(Comparison c) {
  switch (c) {
    case Comparison::kLess: return "<";
    case Comparison::kLessEqual: return "<=";
    case Comparison::kGreater: return ">";
    case Comparison::kGreaterEqual: break;
  }
  return ">=";
}

std::string WindowText(const Node& node) {
  return "[" + FormatDouble(node.begin) + "," + (std::isinf(node.end) ? "" : FormatDouble(node.end)) + "]";
}

class Printer {
 public:
  explicit Printer(const std::vector<Node>& nodes) : nodes_(nodes) {}

  std::string Text(int k) const {
    const Node& n = nodes_[static_cast<size_t>(k)];
    switch (n.op) {
      case Operator::kAtom: {
        const std::string signal = SignalName(n.signal);
        return (n.absolute ? "abs(" + signal + ")" : signal) + " " + ComparisonText(n.comparison) + " " +
               FormatDouble(n.constant);
      }
      case Operator::kNot: return "not " + Operand(n.left, 5);
      case Operator::kAlways:
      case Operator::kEventually: return Keyword(n.op) + WindowText(n) + " " + Operand(n.left, 5);
      case Operator::kUntil: return Operand(n.left, 5) + " until" + WindowText(n) + " " + Operand(n.right, 4);
      case Operator::kAnd: return Operand(n.left, 3) + " and " + Operand(n.right, 4);
      case Operator::kOr: return Operand(n.left, 2) + " or " + Operand(n.right, 3);
      case Operator::kImplies: return Operand(n.left, 2) + " implies " + Operand(n.right, 1);
    }
    return "";
  }

 private:
  // Operand k, in parentheses unless it binds at least as tightly as `level`.
  std::string Operand(int k, int level) const {
    const std::string text = Text(k);
    return Level(nodes_[static_cast<size_t>(k)].op) >= level ? text : "(" + text + ")";
  }

  const std::vector<Node>& nodes_;
};

}  // namespace

const char* SignalName(Signal signal) { return kSignalNames[static_cast<int>(signal)]; }

std::vector<std::string> SignalNames() { return {std::begin(kSignalNames), std::end(kSignalNames)}; }

std::vector<Signal> ColumnsOf(Signal signal) {
  switch (signal) {
    case Signal::kE:
    case Signal::kEDeg: return {Signal::kPhi, Signal::kPhiRef};
    case Signal::kPhiDeg: return {Signal::kPhi};
    case Signal::kPhiRefDeg: return {Signal::kPhiRef};
    default: return {signal};
  }
}

Formula::Formula(std::string name, std::vector<Node> nodes) : name_(std::move(name)), nodes_(std::move(nodes)) {
  const auto fail = [&](size_t k, const std::string& rule) {
    throw std::invalid_argument("requirements." + name_ + ": node " + std::to_string(k) + " " + rule);
  };
  if (nodes_.empty()) throw std::invalid_argument("requirements." + name_ + ": a formula needs a node");
  std::vector<int> uses(nodes_.size(), 0), depth;
  for (size_t k = 0; k < nodes_.size(); ++k) {
    const Node& n = nodes_[k];
    const bool unary = IsUnary(n.op), atom = n.op == Operator::kAtom;
    for (int operand : {n.left, n.right}) {
      if (operand < -1 || operand >= static_cast<int>(k)) fail(k, "names an operand that is not an earlier node");
      if (operand >= 0) ++uses[static_cast<size_t>(operand)];
    }
    if (atom ? (n.left != -1 || n.right != -1) : (n.left < 0 || (unary ? n.right != -1 : n.right < 0)))
      fail(k, std::string("has the wrong operands for ") + (atom ? "an atom" : Keyword(n.op)));
    if (atom && !std::isfinite(n.constant)) fail(k, "compares with a constant that is not finite");
    if (IsTemporal(n.op) && !(n.begin >= 0 && std::isfinite(n.begin) && n.end > n.begin))
      fail(k, "has a window that is not 0 <= begin < end");
    depth.push_back(DepthOf(depth, n));
    if (depth.back() > kMaxDepth) fail(k, "is nested deeper than " + std::to_string(kMaxDepth) + " levels");
  }
  for (size_t k = 0; k + 1 < nodes_.size(); ++k)  // (the last cannot be one: operands come earlier)
    if (uses[k] != 1) fail(k, "is an operand " + std::to_string(uses[k]) + " times, not once");
}

Formula ParseRequirement(const std::string& name, const std::string& text) { return Parser(name, text).Parse(); }

std::string CanonicalText(const Formula& formula) {
  return Printer(formula.nodes()).Text(static_cast<int>(formula.nodes().size()) - 1);
}

std::vector<std::string> SignalsUsed(const Formula& formula) {
  std::vector<bool> used(kColumnCount, false);
  for (const Node& n : formula.nodes())
    if (n.op == Operator::kAtom)
      for (Signal column : ColumnsOf(n.signal)) used[static_cast<size_t>(column)] = true;
  std::vector<std::string> out;
  for (int k = 0; k < kColumnCount; ++k)
    if (used[static_cast<size_t>(k)]) out.push_back(kSignalNames[k]);
  return out;
}

}  // namespace tra::requirements

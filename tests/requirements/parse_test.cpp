// The formula reader and printer (src/requirements/parse.cpp): the grammar's
// precedence as trees, the canonical text and its round trip, every error
// message exactly, the signals a formula reads, the tree's own checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "requirements/stl.hpp"
#include "support/refusal.hpp"

namespace tra::requirements {
namespace {

using testing::RefusalOf;

std::string ParseError(const std::string& text) {
  return RefusalOf([&] { ParseRequirement("track", text); });
}

std::string Number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The tree as an S-expression, written here from the nodes (not by the
// library's printer): "(and (always[0,1] phi<1) u>0)".
std::string Shape(const std::vector<Node>& nodes, int k) {
  const Node& n = nodes[static_cast<size_t>(k)];
  const char* cmp[] = {"<", "<=", ">", ">="};
  const auto window = [&] { return "[" + Number(n.begin) + "," + (std::isinf(n.end) ? "" : Number(n.end)) + "]"; };
  switch (n.op) {
    case Operator::kAtom: {
      const std::string e = n.absolute ? "abs(" + std::string(SignalName(n.signal)) + ")" : SignalName(n.signal);
      return e + cmp[static_cast<int>(n.comparison)] + Number(n.constant);
    }
    case Operator::kNot: return "(not " + Shape(nodes, n.left) + ")";
    case Operator::kAlways: return "(always" + window() + " " + Shape(nodes, n.left) + ")";
    case Operator::kEventually: return "(eventually" + window() + " " + Shape(nodes, n.left) + ")";
    case Operator::kUntil: return "(until" + window() + " " + Shape(nodes, n.left) + " " + Shape(nodes, n.right) + ")";
    case Operator::kAnd: return "(and " + Shape(nodes, n.left) + " " + Shape(nodes, n.right) + ")";
    case Operator::kOr: return "(or " + Shape(nodes, n.left) + " " + Shape(nodes, n.right) + ")";
    case Operator::kImplies: return "(implies " + Shape(nodes, n.left) + " " + Shape(nodes, n.right) + ")";
  }
  return "?";
}
std::string Shape(const std::string& text) {
  const Formula f = ParseRequirement("r", text);
  return Shape(f.nodes(), static_cast<int>(f.nodes().size()) - 1);
}

TEST(ParseRequirement, PrecedenceAndAssociativity) {
  // Prefix operators bind tightest, over the unary expression that follows.
  EXPECT_EQ(Shape("always[0,1] phi < 1 until[0,2] u > 0"), "(until[0,2] (always[0,1] phi<1) u>0)");
  EXPECT_EQ(Shape("always[0,1] (phi < 1 until[0,2] u > 0)"), "(always[0,1] (until[0,2] phi<1 u>0))");
  EXPECT_EQ(Shape("not phi < 1 and u > 2"), "(and (not phi<1) u>2)");
  EXPECT_EQ(Shape("not always[0,] eventually[1,2] phi < 1"), "(not (always[0,] (eventually[1,2] phi<1)))");
  // until, then and, or, implies.
  EXPECT_EQ(Shape("phi < 1 and u > 0 until[0,1] s < 2"), "(and phi<1 (until[0,1] u>0 s<2))");
  EXPECT_EQ(Shape("phi < 1 or u > 0 and s < 2"), "(or phi<1 (and u>0 s<2))");
  EXPECT_EQ(Shape("phi < 1 and u > 0 or s < 2"), "(or (and phi<1 u>0) s<2)");
  EXPECT_EQ(Shape("phi < 1 or u > 0 implies s < 2 or f_r > 1"), "(implies (or phi<1 u>0) (or s<2 f_r>1))");
  // and, or to the left; implies and until to the right.
  EXPECT_EQ(Shape("phi < 1 and u > 0 and s < 2"), "(and (and phi<1 u>0) s<2)");
  EXPECT_EQ(Shape("phi < 1 or u > 0 or s < 2"), "(or (or phi<1 u>0) s<2)");
  EXPECT_EQ(Shape("phi < 1 implies u > 0 implies s < 2"), "(implies phi<1 (implies u>0 s<2))");
  EXPECT_EQ(Shape("phi < 1 until[0,1] u > 0 until[0,2] s < 2"), "(until[0,1] phi<1 (until[0,2] u>0 s<2))");
  // Parentheses group.
  EXPECT_EQ(Shape("(phi < 1 or u > 0) and s < 2"), "(and (or phi<1 u>0) s<2)");
  EXPECT_EQ(Shape("((phi < 1))"), "phi<1");
}

TEST(ParseRequirement, AtomsWindowsNumbersAndBlanks) {
  EXPECT_EQ(Shape("abs ( e_deg ) <= 0.5"), "abs(e_deg)<=0.5");
  EXPECT_EQ(Shape("phi_ref_deg>=-1e-3"), "phi_ref_deg>=-0.001");
  EXPECT_EQ(Shape("\tu_cmd\t<\t+.5\t"), "u_cmd<0.5");
  EXPECT_EQ(Shape("always [ 2 , ] l_m_dot > 1E2"), "(always[2,] l_m_dot>100)");
  EXPECT_EQ(Shape("eventually[0.5,1.25] f_hat < 3"), "(eventually[0.5,1.25] f_hat<3)");
  EXPECT_EQ(Shape("always[-0,1] phi < 1"), "(always[0,1] phi<1)");  // -0 is a time >= 0
  EXPECT_EQ(Shape("phi<1and u>2"), "(and phi<1 u>2)");             // a number ends before a word
  // Every signal reads.
  for (const std::string& name : SignalNames()) EXPECT_EQ(Shape(name + " > 0"), name + ">0");
}

TEST(SignalNames, AreTheTrajectoryColumnsThenTheDerivedSignals) {
  EXPECT_EQ(SignalNames(), (std::vector<std::string>{"phi", "phi_dot", "l_m", "l_m_dot", "phi_ref", "phi_meas",
                                                      "u_cmd", "u", "s", "f_hat", "f_r", "e", "phi_deg", "e_deg",
                                                      "phi_ref_deg"}));
}

TEST(ParseRequirement, ErrorsNameTheRequirementThePositionAndWhatWasExpected) {
  const std::string operand = "expected a signal, 'abs', 'not', 'always', 'eventually' or '('";
  const std::string more = "expected 'and', 'or', 'implies', 'until' or ";
  const std::string comparison = "expected '<', '<=', '>' or '>='";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "at 1: " + operand},
      {"   ", "at 4: " + operand},
      {"phi", "at 4: " + comparison},
      {"phi = 1", "at 5: " + comparison},
      {"phi <", "at 6: expected a number"},
      {"phi < x", "at 7: expected a number"},
      {"phi < nan", "at 7: expected a number"},
      {"phi < inf", "at 7: expected a number"},
      {"phi <= -", "at 8: expected a number"},
      {"phi < 1e999", "at 7: expected a finite number, is '1e999'"},
      {"phi < -1e999", "at 7: expected a finite number, is '-1e999'"},
      {"phi < 1 phi < 2", "at 9: " + more + "the end of the formula"},
      {"phi < 1)", "at 8: " + more + "the end of the formula"},
      {"phi < 1.", "at 8: " + more + "the end of the formula"},
      {"phi < 1e", "at 8: " + more + "the end of the formula"},
      {"phi < 0x10", "at 8: " + more + "the end of the formula"},
      {"(phi < 1", "at 9: " + more + "')'"},
      {"(phi < 1 u > 2)", "at 10: " + more + "')'"},
      {"phi < 1 and", "at 12: " + operand},
      {"phi < 1 and or u > 1", "at 13: " + operand},
      {"phi < 1 implies", "at 16: " + operand},
      {"and < 1", "at 1: " + operand},
      {"not", "at 4: " + operand},
      {"always[0,1]", "at 12: " + operand},
      {"abs phi < 1", "at 5: expected '('"},
      {"abs() < 1", "at 5: expected a signal"},
      {"abs(phi < 1", "at 9: expected ')'"},
      {"always phi < 1", "at 8: expected '['"},
      {"phi < 1 until phi > 2", "at 15: expected '['"},
      {"always[a,2] phi < 1", "at 8: expected a number"},
      {"always[0 2] phi < 1", "at 10: expected ','"},
      {"always[0,x] phi < 1", "at 10: expected a number or ']'"},
      {"always[0,10 phi < 1", "at 13: expected ']'"},
      {"always[2,10.5abs(e) < 1", "at 14: expected ']'"},
      {"always[5,2] phi < 1", "at 10: expected a window end > 5, is '2'"},
      {"always[2,2] phi < 1", "at 10: expected a window end > 2, is '2'"},
      {"phi < 1 until[0.5,0.25] u > 0", "at 19: expected a window end > 0.5, is '0.25'"},
      {"always[-1,2] phi < 1", "at 8: expected a time >= 0, is '-1'"},
      {"eventually[0,-1] phi < 1", "at 14: expected a time >= 0, is '-1'"},
      {"always[-0.5,] phi < 1", "at 8: expected a time >= 0, is '-0.5'"},
      {"always[1e999,] phi < 1", "at 8: expected a finite number, is '1e999'"},
  };
  for (const auto& [text, message] : cases) EXPECT_EQ(ParseError(text), "requirements.track: " + message) << text;
  // The name is the requirement's.
  EXPECT_EQ(RefusalOf([] { ParseRequirement("speed_limit", "u <"); }), "requirements.speed_limit: at 4: expected a number");
}

TEST(ParseRequirement, UnknownSignalsListTheValidOnes) {
  const std::string list =
      " (the signals are phi, phi_dot, l_m, l_m_dot, phi_ref, phi_meas, u_cmd, u, s, f_hat, f_r, e, phi_deg, e_deg, "
      "phi_ref_deg)";
  EXPECT_EQ(ParseError("phii < 1"), "requirements.track: at 1: unknown signal 'phii'" + list);
  EXPECT_EQ(ParseError("Phi < 1"), "requirements.track: at 1: unknown signal 'Phi'" + list);
  EXPECT_EQ(ParseError("alwaysphi < 1"), "requirements.track: at 1: unknown signal 'alwaysphi'" + list);
  EXPECT_EQ(ParseError("always[0,] abs(e_rad) < 1"), "requirements.track: at 16: unknown signal 'e_rad'" + list);
  EXPECT_EQ(ParseError("abs(and) < 1"), "requirements.track: at 5: unknown signal 'and'" + list);
}

TEST(ParseRequirement, NestingIsLimitedTo200Levels) {
  const auto repeat = [](const std::string& s, int n) {
    std::string out;
    for (int i = 0; i < n; ++i) out += s;
    return out;
  };
  const std::string deep = "requirements.track: at ";
  const std::string levels = ": formula nested deeper than 200 levels";
  // Parentheses: 200 are read; the 201st (at position 201) is refused.
  EXPECT_EQ(ParseError(repeat("(", 200) + "phi < 1" + repeat(")", 200)), "accepted");
  EXPECT_EQ(ParseError(repeat("(", 201) + "phi < 1" + repeat(")", 201)), deep + "201" + levels);
  // Prefix operators: the 201st "not " starts at 4 * 200 + 1.
  EXPECT_EQ(ParseError(repeat("not ", 200) + "phi < 1"), "accepted");
  EXPECT_EQ(ParseError(repeat("not ", 201) + "phi < 1"), deep + "801" + levels);
  // A chain of and (nested to the left): "phi < 1" then " and phi < 1" (12 characters) each;
  // the 201st and is at 7 + 12 * 200 + 2.
  EXPECT_EQ(ParseError("phi < 1" + repeat(" and phi < 1", 200)), "accepted");
  EXPECT_EQ(ParseError("phi < 1" + repeat(" and phi < 1", 201)), deep + "2409" + levels);
  // implies to the right: "phi < 1 implies " (16 characters) each, implies at 9 of its own.
  EXPECT_EQ(ParseError(repeat("phi < 1 implies ", 200) + "phi < 1"), "accepted");
  EXPECT_EQ(ParseError(repeat("phi < 1 implies ", 201) + "phi < 1"), deep + "3209" + levels);
}

TEST(CanonicalText, IsTheShortestFormWithTheSameTree) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"always[0,10](abs(e_deg)<0.5)", "always[0,10] abs(e_deg) < 0.5"},
      {"  eventually [ 2 , ] phi>=-1e-3 ", "eventually[2,] phi >= -0.001"},
      {"not not phi < 1", "not not phi < 1"},
      {"not (phi < 1 and u > 0)", "not (phi < 1 and u > 0)"},
      {"(phi < 1 and phi > 0) and u < 2", "phi < 1 and phi > 0 and u < 2"},
      {"phi < 1 and (phi > 0 and u < 2)", "phi < 1 and (phi > 0 and u < 2)"},
      {"(phi < 1 or phi > 2) and u < 0", "(phi < 1 or phi > 2) and u < 0"},
      {"phi < 1 or (phi > 2 and u < 0)", "phi < 1 or phi > 2 and u < 0"},
      {"phi < 1 or (phi > 2 or u < 0)", "phi < 1 or (phi > 2 or u < 0)"},
      {"phi < 1 implies (phi > 2 implies u < 0)", "phi < 1 implies phi > 2 implies u < 0"},
      {"(phi < 1 implies phi > 2) implies u < 0", "(phi < 1 implies phi > 2) implies u < 0"},
      {"(phi < 1 or u > 0) implies (s < 2 and f_r > 1)", "phi < 1 or u > 0 implies s < 2 and f_r > 1"},
      {"phi < 1 until[0,1] (phi > 2 until[0,2] u < 0)", "phi < 1 until[0,1] phi > 2 until[0,2] u < 0"},
      {"(phi < 1 until[0,1] phi > 2) until[0,2] u < 0", "(phi < 1 until[0,1] phi > 2) until[0,2] u < 0"},
      {"(always[0,1] phi < 1) until[0,2] u > 0", "always[0,1] phi < 1 until[0,2] u > 0"},
      {"always[0,1] (phi < 1 until[0,2] u > 0)", "always[0,1] (phi < 1 until[0,2] u > 0)"},
      {"(phi < 1 and u > 0) until[0,1] s < 2", "(phi < 1 and u > 0) until[0,1] s < 2"},
      {"phi < 1 and (u > 0 until[0,1] s < 2)", "phi < 1 and u > 0 until[0,1] s < 2"},
      {"always[0.0,1E1] phi<1.50", "always[0,10] phi < 1.5"},
      {"phi < 1e-7", "phi < 1e-07"},
      {"phi < 0.1", "phi < 0.1"},
      {"phi < -0", "phi < -0"},
      {"phi < 0.30000000000000004", "phi < 0.30000000000000004"},
      {"abs ( phi ) < 1", "abs(phi) < 1"},
      {"always[2,] (abs(e_deg) > 1 implies eventually[0,0.5] abs(e_deg) < 0.2)",
       "always[2,] (abs(e_deg) > 1 implies eventually[0,0.5] abs(e_deg) < 0.2)"},
  };
  for (const auto& [text, canonical] : cases) {
    const Formula f = ParseRequirement("r", text);
    EXPECT_EQ(CanonicalText(f), canonical) << text;
    // Round trip: the canonical text reads back to the same tree and prints the same.
    const Formula again = ParseRequirement("r", CanonicalText(f));
    EXPECT_EQ(Shape(again.nodes(), static_cast<int>(again.nodes().size()) - 1),
              Shape(f.nodes(), static_cast<int>(f.nodes().size()) - 1))
        << text;
    EXPECT_EQ(CanonicalText(again), canonical) << text;
  }
}

TEST(SignalsUsed, AreTheColumnsReadInColumnOrder) {
  EXPECT_EQ(SignalsUsed(ParseRequirement("r", "always[0,] abs(e_deg) < 0.5 and u < 30 or phi_deg > 1")),
            (std::vector<std::string>{"phi", "phi_ref", "u"}));
  EXPECT_EQ(SignalsUsed(ParseRequirement("r", "f_r > 0 until[0,1] phi_dot < 2")),
            (std::vector<std::string>{"phi_dot", "f_r"}));
  EXPECT_EQ(SignalsUsed(ParseRequirement("r", "phi_ref_deg < 1 or e > 0")),
            (std::vector<std::string>{"phi", "phi_ref"}));
  EXPECT_EQ(SignalsUsed(ParseRequirement("r", "s < 1 and s > -1")), (std::vector<std::string>{"s"}));
}

TEST(Formula, RefusesNodesThatAreNotATree) {
  Node atom;
  Node negation;
  negation.op = Operator::kNot;
  negation.left = 0;
  Node conjunction;
  conjunction.op = Operator::kAnd;
  conjunction.left = 1;
  conjunction.right = 2;
  Node window;
  window.op = Operator::kAlways;
  window.left = 0;
  window.begin = 2;
  window.end = 1;
  const auto error = [](std::vector<Node> nodes) { return RefusalOf([&] { Formula("x", std::move(nodes)); }); };
  EXPECT_EQ(error({}), "requirements.x: a formula needs a node");
  EXPECT_EQ(error({atom, negation, atom, conjunction}), "accepted");  // (not atom) and atom
  Node forward = negation;
  forward.left = 1;
  EXPECT_EQ(error({atom, forward}), "requirements.x: node 1 names an operand that is not an earlier node");
  Node twice = conjunction;
  twice.left = 0;
  twice.right = 0;
  EXPECT_EQ(error({atom, atom, twice}), "requirements.x: node 0 is an operand 2 times, not once");
  EXPECT_EQ(error({atom, atom}), "requirements.x: node 0 is an operand 0 times, not once");
  Node one_sided = conjunction;
  one_sided.left = 0;
  one_sided.right = -1;
  EXPECT_EQ(error({atom, one_sided}), "requirements.x: node 1 has the wrong operands for and");
  Node atom_with_operand = atom;
  atom_with_operand.left = 0;
  EXPECT_EQ(error({atom, atom_with_operand}), "requirements.x: node 1 has the wrong operands for an atom");
  EXPECT_EQ(error({atom, window}), "requirements.x: node 1 has a window that is not 0 <= begin < end");
  Node infinite = atom;
  infinite.constant = INFINITY;
  EXPECT_EQ(error({infinite}), "requirements.x: node 0 compares with a constant that is not finite");
}

}  // namespace
}  // namespace tra::requirements

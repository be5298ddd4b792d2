// The option builders and tables (src/config/option.hpp): parse, rule,
// echo and JSON of each kind, on a struct of the test's own.
#include "config/option.hpp"

#include <gtest/gtest.h>

namespace tra::config {
namespace {

enum class Colour { kRed, kBlue };

struct Demo {
  double gain = 2;
  std::optional<double> limit;
  long count = 3;
  Colour colour = Colour::kRed;
  std::string name = "n";
  std::vector<std::string> items = {"a", "b"};
  bool on = true;
};

const OptionTable<Demo>& Table() {
  static const OptionTable<Demo> table({
      Real<Demo>("demo.gain", "1/s", "a gain", Field(&Demo::gain), Bounds::Positive().Below(10)),
      OptionalReal<Demo>("demo.limit", "-", "a limit", Field(&Demo::limit), Bounds::NonNegative()),
      Integer<Demo, long>("demo.count", "-", "a count", Field(&Demo::count), Bounds::AtLeast(1)),
      Choice<Demo, Colour>("demo.colour", "a colour", Field(&Demo::colour),
                           {{"red", Colour::kRed}, {"blue", Colour::kBlue}}),
      Text<Demo>("other.name", "-", "a name", Field(&Demo::name)),
      List<Demo>("other.items", "-", "a list", Field(&Demo::items)),
      Switch<Demo>("other.on", "a switch", Field(&Demo::on)),
  });
  return table;
}

std::string CheckMessage(const Demo& d) {
  try {
    Table().Check(d);
  } catch (const InvalidOption& e) {
    return e.option() + ": " + e.what();
  }
  return "ok";
}

TEST(Option, RulesAreCheckedWithTheirMessagesAndTheOptionNamed) {
  Demo d;
  EXPECT_EQ(CheckMessage(d), "ok");
  d.gain = 0;
  EXPECT_EQ(CheckMessage(d), "demo.gain: demo.gain must be > 0, is 0");
  d.gain = 10;
  EXPECT_EQ(CheckMessage(d), "demo.gain: demo.gain must be < 10, is 10");
  d.gain = std::nan("");
  EXPECT_EQ(CheckMessage(d), "demo.gain: demo.gain must be a finite number, is nan");
  d = Demo{};
  d.limit = -1;
  EXPECT_EQ(CheckMessage(d), "demo.limit: demo.limit must be >= 0 (or none), is -1");
  d = Demo{};
  d.count = 0;
  EXPECT_EQ(CheckMessage(d), "demo.count: demo.count must be >= 1, is 0");
}

TEST(Option, RuleTextsForHelp) {
  EXPECT_EQ(Table().Find("demo.gain")->rule, "in (0, 10)");
  EXPECT_EQ(Table().Find("demo.limit")->rule, ">= 0, or none");
  EXPECT_EQ(Table().Find("demo.count")->rule, ">= 1");
  EXPECT_EQ(Table().Find("demo.colour")->choices, "red|blue");
  EXPECT_EQ(Bounds::Closed(0, 1).Text(), "in [0, 1]");
  EXPECT_EQ(Bounds::Any().Text(), "");
  EXPECT_EQ(Bounds::NonNegative().AtMost(0.5).Broken(0.75), "be <= 0.5");
}

TEST(Option, SetParsesEachKindAndRefusesBadText) {
  Demo d;
  Table().Set(d, "demo.gain", " 2.5 ");
  Table().Set(d, "demo.limit", "none");
  Table().Set(d, "demo.count", "-4");  // parsed; the rule is Check's
  Table().Set(d, "demo.colour", "blue");
  Table().Set(d, "other.name", "  x y ");
  Table().Set(d, "other.items", "p, q,,r");
  Table().Set(d, "other.on", "false");
  EXPECT_EQ(d.gain, 2.5);
  EXPECT_FALSE(d.limit.has_value());
  EXPECT_EQ(d.count, -4);
  EXPECT_EQ(d.colour, Colour::kBlue);
  EXPECT_EQ(d.name, "x y");
  EXPECT_EQ(d.items, (std::vector<std::string>{"p", "q", "r"}));
  EXPECT_FALSE(d.on);
  EXPECT_THROW(Table().Set(d, "demo.colour", "green"), std::invalid_argument);
  EXPECT_THROW(Table().Set(d, "demo.count", "1.5"), std::invalid_argument);
  EXPECT_THROW(Table().Set(d, "no.such", "1"), std::invalid_argument);
  const Demo before = d;
  EXPECT_THROW(Table().Set(d, "demo.gain", "x"), std::invalid_argument);
  EXPECT_EQ(d.gain, before.gain) << "a failed set leaves the value";
}

TEST(Option, TheIniEchoReadsBackAndTheJsonIsNestedBySection) {
  Demo d;
  d.gain = 0.1 + 0.2;
  d.limit = 7;
  d.items = {"x"};
  const std::string ini = Table().Ini(d);
  EXPECT_EQ(ini,
            "[demo]\ngain = 0.30000000000000004\nlimit = 7\ncount = 3\ncolour = red\n\n"
            "[other]\nname = n\nitems = x\non = true\n");
  EXPECT_EQ(Table().Ini(d, {"demo.limit"}, "demo"), "[demo]\ngain = 0.30000000000000004\ncount = 3\ncolour = red\n");
  const nlohmann::json j = Table().Json(d);
  EXPECT_EQ(j["demo"]["gain"].get<double>(), 0.1 + 0.2);
  EXPECT_EQ(j["demo"]["limit"].get<double>(), 7.0);
  EXPECT_EQ(j["other"]["items"], nlohmann::json::array({"x"}));
  EXPECT_EQ(j["demo"]["colour"], "red");
}

}  // namespace
}  // namespace tra::config

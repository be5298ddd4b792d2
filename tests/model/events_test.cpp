// The names of the mass's events (src/model/events.cpp), as summary.json
// writes them.
#include "model/events.hpp"

#include <gtest/gtest.h>

#include <string>

namespace tra {
namespace {

TEST(EventName, EveryKindHasItsName) {
  EXPECT_EQ(std::string(EventName(EventKind::kStick)), "stick");
  EXPECT_EQ(std::string(EventName(EventKind::kReverse)), "reverse");
  EXPECT_EQ(std::string(EventName(EventKind::kBreakPlus)), "break+");
  EXPECT_EQ(std::string(EventName(EventKind::kBreakMinus)), "break-");
  EXPECT_EQ(std::string(EventName(EventKind::kStopPlus)), "stop+");
  EXPECT_EQ(std::string(EventName(EventKind::kStopMinus)), "stop-");
  EXPECT_EQ(std::string(EventName(static_cast<EventKind>(99))), "?");
}

}  // namespace
}  // namespace tra

// The processes of a study in a process that no MPI launcher started
// (src/parallel/comm.cpp): one rank, and every collective gives back the
// caller's own value. The ranks of an MPI job are tested through the commands
// that use them (tests/montecarlo/comm_test.cpp, tests/cli/ranks_test.cpp).
#include "parallel/comm.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

namespace tra::parallel {
namespace {

bool LaunchedByMpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(name)) return true;
  return false;
}

TEST(Comm, WithoutALauncherTheWorldIsOneProcess) {
  if (LaunchedByMpi()) GTEST_SKIP() << "this test process was started by an MPI launcher";
  Comm& world = Comm::World();
  EXPECT_EQ(&world, &Comm::World());
  EXPECT_EQ(world.rank(), 0);
  EXPECT_EQ(world.size(), 1);
  EXPECT_TRUE(world.root());
  EXPECT_FALSE(world.distributed());

  std::string text = "kept";
  world.Broadcast(text);
  EXPECT_EQ(text, "kept");
  std::uint64_t value = 42;
  world.Broadcast(value);
  EXPECT_EQ(value, 42u);
  EXPECT_EQ(world.AllMax(7), 7u);
  const std::string bytes("a\0b", 3);
  EXPECT_EQ(world.GatherToRoot(bytes), std::vector<std::string>{bytes});
  EXPECT_EQ(world.AllGather(bytes), std::vector<std::string>{bytes});
}

}  // namespace
}  // namespace tra::parallel

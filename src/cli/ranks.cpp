#include "cli/ranks.hpp"

#include <csignal>

#include <sstream>
#include <stdexcept>

#include "base/errors.hpp"
#include "base/number.hpp"
#include "base/stop_signal.hpp"
#include "cli/exit_codes.hpp"

namespace tra::cli {

int RunOnRanks(const std::string& command, std::ostream& out, std::ostream& err, const RankBody& body) {
  parallel::Comm* comm = nullptr;
  std::ostringstream sink;
  // Only rank 0 speaks; the others' words go nowhere.
  auto say = [&](std::ostream& stream) -> std::ostream& { return comm == nullptr || comm->root() ? stream : sink; };
  try {
    try {
      comm = &parallel::Comm::World();
    } catch (const std::runtime_error& e) {
      throw UsageError(e.what());
    }
    return body(*comm, say(out), say(err));
  } catch (const ToolError&) {
    return ReportFailure(command, say(err));
  } catch (...) {
    const int code = ReportFailure(command, say(err));
    if (code != kExitUsage && comm && comm->distributed()) comm->Abort(code);
    return code;
  }
}

std::function<int(long)> StopRequest(const Invocation& inv, parallel::Comm& comm) {
  long after = 0;
  if (inv.Has("interrupt-after")) {
    after = AsUsage("", [&] { return ParseLong("--interrupt-after", inv.Flag("interrupt-after")); });
    if (after < 1) throw UsageError("--interrupt-after must be >= 1");
  }
  return [after, &comm](long evaluations) {
    int signal = StopSignals::Caught();
    if (signal == 0 && after > 0 && evaluations >= after) signal = SIGINT;
    return static_cast<int>(comm.AllMax(static_cast<std::uint64_t>(signal)));
  };
}

}  // namespace tra::cli

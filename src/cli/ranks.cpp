#include "cli/ranks.hpp"

#include <sstream>
#include <stdexcept>

#include "base/errors.hpp"
#include "cli/exit_codes.hpp"

namespace tra::cli {

int RunOnRanks(const std::string& command, std::ostream& out, std::ostream& err, const RankBody& body) {
  montecarlo::Comm* comm = nullptr;
  std::ostringstream sink;
  // Only rank 0 speaks; the others' words go nowhere.
  auto say = [&](std::ostream& stream) -> std::ostream& { return comm == nullptr || comm->root() ? stream : sink; };
  try {
    try {
      comm = &montecarlo::Comm::World();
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

}  // namespace tra::cli

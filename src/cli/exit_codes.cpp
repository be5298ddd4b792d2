#include "cli/exit_codes.hpp"

#include <exception>
#include <new>
#include <stdexcept>

#include "base/errors.hpp"

namespace tra::cli {

int ReportFailure(const std::string& command, std::ostream& err) {
  const std::string tag = "tra " + command + ": ";
  try {
    throw;
  } catch (const UsageError& e) {
    err << tag << "error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const SimulationFailure& e) {
    err << tag << e.what() << "\n";
    return kExitSolver;
  } catch (const Interrupted& e) {
    err << tag << e.what() << "\n";
    return 128 + e.signal();
  } catch (const ToolError& e) {
    err << tag << e.what() << (e.hint().empty() ? std::string() : " (" + e.hint() + ")") << "\n";
    return kExitFailure;
  } catch (const std::bad_alloc&) {
    err << tag << "out of memory\n";
    return kExitFailure;
  } catch (const std::logic_error& e) {
    err << tag << "internal error (a bug in tra): " << e.what() << "\n"
        << tag << "please report it with the command line and the study file that caused it\n";
    return kExitInternal;
  } catch (const std::exception& e) {
    err << tag << e.what() << "\n";
    return kExitFailure;
  } catch (...) {
    err << tag << "internal error (a bug in tra): an unknown exception\n"
        << tag << "please report it with the command line and the study file that caused it\n";
    return kExitInternal;
  }
}

}  // namespace tra::cli

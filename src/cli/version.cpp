#include "cli/version.hpp"

#include <sundials/sundials_config.h>

#include <boost/version.hpp>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "cli/revision.hpp"  // generated at build time: TRA_VERSION, TRA_GIT_REVISION
#include "optimize/driver.hpp"

namespace tra::cli {

std::string VersionText() {
  const std::string boost = std::to_string(BOOST_VERSION / 100000) + "." + std::to_string(BOOST_VERSION / 100 % 1000) +
                            "." + std::to_string(BOOST_VERSION % 100);
  return std::string("tra ") + TRA_VERSION + " (git " + TRA_GIT_REVISION + ")\n" + "SUNDIALS " + SUNDIALS_VERSION +
         ", NLopt " + optimize::NloptVersion() + ", Eigen " + std::to_string(EIGEN_WORLD_VERSION) + "." +
         std::to_string(EIGEN_MAJOR_VERSION) + "." + std::to_string(EIGEN_MINOR_VERSION) + ", Boost " + boost +
         ", nlohmann_json " + std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." +
         std::to_string(NLOHMANN_JSON_VERSION_MINOR) + "." + std::to_string(NLOHMANN_JSON_VERSION_PATCH) + "\n";
}

}  // namespace tra::cli

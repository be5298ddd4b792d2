#include "io/study.hpp"

#include "config/settings.hpp"
#include "model/options.hpp"

namespace tra {

Params LoadStudyFile(const std::string& path, const Params& base, requirements::StudyRequirements* requirements) {
  Params params = base;
  config::TableGroup<Params> model(ModelOptions(), params);
  requirements::RequirementsGroup section;
  config::Settings invocation;
  invocation.study_file = path;
  invocation.Load({&model, &section});
  if (requirements) *requirements = section.requirements();
  return params;
}

}  // namespace tra

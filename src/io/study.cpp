#include "io/study.hpp"

#include "config/settings.hpp"
#include "model/options.hpp"

namespace tra {

Params LoadStudyFile(const std::string& path, const Params& base) {
  Params params = base;
  config::TableGroup<Params> model(ModelOptions(), params);
  config::Settings invocation;
  invocation.study_file = path;
  invocation.Load({&model});
  return params;
}

}  // namespace tra

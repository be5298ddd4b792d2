// Study files read on their own, outside a command line: the paper's cases,
// optimisation scenarios, a gain set to evaluate.
#pragma once

#include <string>

#include "model/params.hpp"
#include "io/study_requirements.hpp"

namespace tra {

/// Reads the model options of the study file `path` on top of `base`, and
/// its [requirements] (each formula parsed) into `requirements` if set.
/// @throws UsageError naming the file and line and the rule (the values are
///         parsed, not validated: call Params::Validate).
Params LoadStudyFile(const std::string& path, const Params& base = Params{},
                     requirements::StudyRequirements* requirements = nullptr);

}  // namespace tra

// What `tra --version` prints: tra's version and git revision, and the
// versions of the libraries it was built with.
#pragma once

#include <string>

namespace tra::cli {

/// "tra 0.1.0 (git 1a2b3c4)\nSUNDIALS 6.4.1, NLopt 2.7.1, ...\n".
std::string VersionText();

}  // namespace tra::cli

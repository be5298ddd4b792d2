// tra: the command line. All the work is in the tra_cli library.
#include <iostream>
#include <string>
#include <vector>

#include "base/files.hpp"
#include "cli/commands.hpp"

int main(int argc, char** argv) {
  std::ios::sync_with_stdio(false);
  std::cout << std::unitbuf;  // each line at once, also into a pipe or a file (nohup, CI)
  tra::RemoveTemporariesOnSignal();
  const std::vector<std::string> args(argv + 1, argv + argc);
  return tra::cli::Run(args, std::cout, std::cerr);
}

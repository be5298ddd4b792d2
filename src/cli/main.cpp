// tra: the command line. All the work is in the tra_cli library.
#include <iostream>
#include <string>
#include <vector>

#include "cli/commands.hpp"

int main(int argc, char** argv) {
  std::ios::sync_with_stdio(false);
  const std::vector<std::string> args(argv + 1, argv + argc);
  return tra::cli::Run(args, std::cout, std::cerr);
}

#include "cli/confirm_on_terminal.hpp"

#include <iostream>

#include <unistd.h>

#include "ferro/model/input_error.hpp"

namespace ferro::cli {

bool confirmOnTerminal(const std::string& command, const std::string& what, const std::string& bypass) {
  if (::isatty(STDIN_FILENO) == 0) {
    // Said by `ferro: ` in front, as every input error is.
    throw InputError("standard input is not a terminal, so nobody can answer whether to " + what + "; " + bypass);
  }
  std::cerr << command << ": about to " << what << ". Type yes to go on: " << std::flush;
  std::string answer;
  // A stop signal interrupts the read: no answer is no.
  if (!std::getline(std::cin, answer)) return false;
  return answer == "yes";
}

}  // namespace ferro::cli

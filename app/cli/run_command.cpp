#include "cli/run_command.hpp"

#include <ostream>
#include <stdexcept>

#include "cli/exit_codes.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro::cli {

int runCommand(const std::function<int()>& command, std::ostream& errors) {
  try {
    return command();
  } catch (const InputError& e) {
    errors << "ferro: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::logic_error& e) {
    errors << "ferro: internal error (a bug in ferro, not a problem with the input): " << e.what() << "\n";
    return kExitRuntimeFault;
  } catch (const std::exception& e) {
    errors << "ferro: " << e.what() << "\n";
    return kExitRuntimeFault;
  }
}

}  // namespace ferro::cli

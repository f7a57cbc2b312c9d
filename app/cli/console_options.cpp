#include "cli/console_options.hpp"

#include <stdexcept>
#include <string>

namespace ferro::cli {

void addConsoleOptions(CLI::App* command, app::ConsoleOptions& options) {
  CLI::Option* console = command->add_option_function<std::string>(
      "--console",
      [&options](const std::string& address) {
        try {
          console::parseConsoleAddress(address, options.settings);
        } catch (const std::invalid_argument& e) {
          throw CLI::ValidationError("--console", e.what());
        }
        options.enabled = true;
      },
      "Serve the operator console at [HOST:]PORT while the run goes (default host 127.0.0.1; another "
      "address needs a token, made up and printed when --console-token is not given)");
  command
      ->add_option_function<std::string>(
          "--console-token",
          [&options](const std::string& token) {
            if (token.empty() || token.find_first_of(" \t\r\n") != std::string::npos) {
              throw CLI::ValidationError("--console-token", "expected a token without spaces");
            }
            options.settings.token = token;
          },
          "Token every command to the console must carry (Authorization: Bearer TOKEN or ?token=)")
      ->needs(console);
}

void addRealtimeOption(CLI::App* command, bool& realtime) {
  command->add_flag("--realtime", realtime,
                    "Pace the simulated rig at the wall clock, so that a person at the console can watch and act "
                    "(the run's results are the same as without)");
}

}  // namespace ferro::cli

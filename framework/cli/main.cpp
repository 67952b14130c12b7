// mavplan: the command-line tool. Subcommands live in cmd_*.cpp.
#include "commands.hpp"

#include <mavplan/deadline.hpp>
#include <mavplan/errors.hpp>
#include <mavplan/version.hpp>

#include <cstdlib>
#include <iostream>
#include <new>

int main(int argc, char** argv) {
  CLI::App app{"mavplan " MAVPLAN_VERSION_STRING
               ": real-time long-range local replanning for MAVs, on OMPL.\n"
               "Exit status: 0 success, 1 not solved, 2 bad input."};
  app.set_version_flag("--version", MAVPLAN_VERSION_STRING);
  app.require_subcommand(1);
  mavplan::cli::Action run;
  mavplan::cli::addPluginsCommand(app, run);
  mavplan::cli::addPlannersCommand(app, run);
  mavplan::cli::addPlanCommand(app, run);
  mavplan::cli::addGenerateCommand(app, run);
  mavplan::cli::addBenchCommand(app, run);
  mavplan::cli::addFlyCommand(app, run);
  mavplan::cli::addSettingsCommand(app, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // One line like every other bad input, then where to look.
    std::cerr << "mavplan: error: " << e.what()
              << " (mavplan --help lists the commands; mavplan COMMAND --help "
              << "its options)\n";
    return 2;
  }
  int code = 2;
  try {
    code = run ? run() : 2;
  } catch (const mavplan::Error& e) {
    std::cerr << "mavplan: error: " << e.what() << "\n";
  } catch (const std::bad_alloc&) {
    std::cerr << "mavplan: error: out of memory\n";
  } catch (const std::exception& e) {  // a library's or a plugin's own: still one line, exit 2
    std::cerr << "mavplan: error: " << e.what() << "\n";
  }
  // A planner that never returned still runs on its abandoned thread (deadline.hpp): end
  // without static destructors and dlclose(), which would pull its code from under it.
  if (mavplan::abandonedCalls() > 0) {
    std::cerr << "mavplan: note: " << mavplan::abandonedCalls()
              << " planner call(s) never returned; exiting without clean-up\n";
    std::cout.flush();
    std::cerr.flush();
    std::_Exit(code);
  }
  return code;
}

// patchwave: the command-line tool. One subcommand per job, one file per subcommand
// (commands.h); every failure prints one line "patchwave: error: ..." and exits non-zero.
#include <cstdio>
#include <vector>

#include <CLI/CLI.hpp>

#include "command_util.h"
#include "commands.h"

int main(int argc, char** argv) {
  namespace tools = patchwave::tools;
  CLI::App app{"Patchwave: progressive, patch-based wavelet compression of triangle meshes"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "patchwave 0.1.0");
  // In the order --help lists them (a braced list registers them left to right).
  const std::vector<tools::Command> commands = {
      tools::addInfoCommand(app),    tools::addMetricCommand(app),  tools::addSubdivideCommand(app),
      tools::addConvertCommand(app), tools::addNoiseCommand(app),   tools::addEncodeCommand(app),
      tools::addRemeshCommand(app),  tools::addSegmentCommand(app), tools::addDecodeCommand(app)};

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "patchwave: error: %s (see patchwave --help)\n", e.what());
    return 2;
  }

  try {
    for (const tools::Command& command : commands)
      if (*command.app) command.run();
  } catch (const tools::Failure& f) {
    std::fprintf(stderr, "patchwave: error: %s\n", f.message.c_str());
    return 1;
  }
  return 0;
}

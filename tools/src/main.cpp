// svolod: bake, inspect and render level-of-detail sparse voxel octrees.
#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include "commands.h"
#include "exit_codes.h"
#include "svolod/baker/error.h"
#include "svolod/format/atomic_file.h"
#include "svolod/format/error.h"

namespace svolod::tools {

void PrintError(const char* message) {
  std::fprintf(stderr, "svolod: error: %s\n", message);
}

}  // namespace svolod::tools

int main(int argc, char** argv) {
  using namespace svolod::tools;
  // SIGINT, SIGTERM and SIGHUP remove the temporary of an output being written.
  svolod::format::RemoveTemporariesOnSignals();
  CLI::App app{"svolod " SVOLOD_VERSION
               ": level-of-detail sparse voxel octrees for production path tracing"};
  app.set_version_flag("--version", SVOLOD_VERSION);
  app.require_subcommand(1);
  const std::vector<Command> commands = {
      RegisterBake(app),    RegisterInspect(app),     RegisterRender(app),
      RegisterCompare(app), RegisterExampleCity(app), RegisterCache(app),
      RegisterLowpoly(app), RegisterBench(app),       RegisterFarm(app)};

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, like every other error.
    PrintError((std::string(e.what()) + " (svolod --help)").c_str());
    return kExitBadInput;
  }
  try {
    for (const Command& c : commands)
      if (c.app->parsed()) return c.run();
  } catch (const svolod::format::FormatError& e) {
    PrintError(e.what());
    return kExitBadInput;
  } catch (const svolod::baker::InputError& e) {  // an input the importers or the baker refuse
    PrintError(e.what());
    return kExitBadInput;
  } catch (const svolod::format::IoError& e) {
    PrintError(e.what());
    return kExitIoError;
  } catch (const std::bad_alloc&) {
    // A count in an input that no check caught: one line naming the command's input.
    std::string what = "out of memory";
    if (argc > 2) what += std::string(" with '") + argv[1] + " " + argv[2] + "'";
    PrintError((what + " (an input asking for more than this machine has?)").c_str());
    return kExitBadInput;
  } catch (const std::exception& e) {
    PrintError(e.what());
    return kExitFailure;
  }
  return kExitFailure;
}

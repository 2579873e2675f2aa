// The subcommands of the svolod executable. Each adds itself to the CLI11 app and returns the
// callback that runs it once parsed; the callback returns the process exit code.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace svolod::tools {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command RegisterBake(CLI::App& app);
Command RegisterBench(CLI::App& app);
Command RegisterCache(CLI::App& app);
Command RegisterCompare(CLI::App& app);
Command RegisterExampleCity(CLI::App& app);
Command RegisterFarm(CLI::App& app);
Command RegisterInspect(CLI::App& app);
Command RegisterLowpoly(CLI::App& app);
Command RegisterRender(CLI::App& app);

// Checks --subdiv's value when the command line is parsed (ParseSubdivLevel, scene_input.h).
CLI::Validator SubdivLevelValidator();

// Prints "svolod: error: MESSAGE" on stderr as one line (messages already name the file).
void PrintError(const char* message);

}  // namespace svolod::tools

#pragma once
// The `photohead` CLI is a set of subcommands. Each lives in its own cmd_<name>.cpp and
// registers itself with PHOTOHEAD_COMMAND, so adding one touches no shared file.

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace ph::cli {

using Args = std::vector<std::string>;  // the arguments after the subcommand name

struct Command {
  std::string summary;                  // one line for `photohead --help`
  std::function<int(const Args&)> run;  // returns the process exit code
};

std::map<std::string, Command>& commandRegistry();

struct CommandRegistrar {
  CommandRegistrar(const std::string& name, std::string summary,
                   std::function<int(const Args&)> run) {
    commandRegistry()[name] = Command{std::move(summary), std::move(run)};
  }
};

}  // namespace ph::cli

#define PHOTOHEAD_COMMAND(name, summary, fn) \
  static const ::ph::cli::CommandRegistrar ph_command_registrar_##fn(name, summary, fn)

// photohead: two photos in, a textured, FAP-rigged glTF head out.
#include <iostream>

#include "api/command.h"

namespace ph::cli {

std::map<std::string, Command>& commandRegistry() {
  static std::map<std::string, Command> registry;
  return registry;
}

}  // namespace ph::cli

namespace {

void printUsage() {
  std::cout << "usage: photohead COMMAND [ARGS]\n\ncommands:\n";
  for (const auto& [name, cmd] : ph::cli::commandRegistry())
    std::cout << "  " << name << std::string(name.size() < 16 ? 16 - name.size() : 1, ' ') << cmd.summary << "\n";
  std::cout << "\nRun 'photohead COMMAND --help' for a command's options. Exit codes: docs/errors.md\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    printUsage();
    return argc < 2 ? 2 : 0;
  }
  const auto& registry = ph::cli::commandRegistry();
  const auto it = registry.find(argv[1]);
  if (it == registry.end()) {
    std::cerr << "photohead: unknown command '" << argv[1] << "'\n";
    printUsage();
    return 2;
  }
  try {
    return it->second.run(ph::cli::Args(argv + 2, argv + argc));
  } catch (const std::exception& e) {
    std::cerr << "photohead: INTERNAL: " << e.what() << "\n";
    return 109;
  }
}

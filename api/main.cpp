// photohead: two photos in, a textured, FAP-rigged glTF head out.
#include <unistd.h>

#include <cstdlib>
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
    std::cout << "  " << name << std::string(name.size() < 16 ? 16 - name.size() : 1, ' ')
              << cmd.summary << "\n";
  std::cout
      << "\nRun 'photohead COMMAND --help' for a command's options. Exit codes: docs/errors.md\n";
}

// One head allocates and first-touches a few hundred MB (photos, 2048^2 texel maps); with 4 KiB
// pages the page faults cost ~20% of a build. glibc backs its heap with transparent huge pages
// only when asked through GLIBC_TUNABLES, which it reads at start-up, so the CLI re-executes
// itself once with the tunable set. A user's own GLIBC_TUNABLES is left alone.
// Large blocks also stay on the heap instead of their own mappings (mmap_threshold), and freed
// memory stays with the process (trim_threshold): each stage's photo-sized buffers reuse the
// last stage's pages instead of faulting in fresh ones; a batch worker keeps its peak, which is
// flat from head to head.
void useHugePages(char** argv) {
  if (std::getenv("GLIBC_TUNABLES") != nullptr || std::getenv("PHOTOHEAD_NO_HUGEPAGES") != nullptr)
    return;
  if (setenv("GLIBC_TUNABLES",
             "glibc.malloc.hugetlb=1:glibc.malloc.mmap_threshold=536870912:"
             "glibc.malloc.trim_threshold=1073741824",
             1) != 0)
    return;
  execv("/proc/self/exe", argv);
  unsetenv("GLIBC_TUNABLES");  // exec failed: carry on with normal pages
}

}  // namespace

int main(int argc, char** argv) {
  useHugePages(argv);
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

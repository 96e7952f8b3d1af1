#pragma once
// Minimal flag parsing shared by the subcommands: --key value, --flag, and positionals.

#include <optional>
#include <string>
#include <vector>

#include "api/command.h"
#include "core/error.h"

namespace ph::cli {

class ParsedArgs {
 public:
  // `flags` are options without a value (e.g. "--json"); every other --option takes one value.
  static Expected<ParsedArgs> parse(const Args& args, const std::vector<std::string>& flags);

  bool has(const std::string& name) const;
  std::optional<std::string> get(const std::string& name) const;
  std::string getOr(const std::string& name, const std::string& fallback) const;
  Expected<int> getInt(const std::string& name, int fallback) const;
  Expected<double> getDouble(const std::string& name, double fallback) const;
  const std::vector<std::string>& positionals() const { return positionals_; }

 private:
  std::vector<std::pair<std::string, std::string>> options_;
  std::vector<std::string> positionals_;
};

// Prints "photohead: CODE: message" to stderr and returns the error's exit code.
int reportError(const Error& error);

}  // namespace ph::cli

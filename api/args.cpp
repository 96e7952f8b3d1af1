#include "api/args.h"

#include <algorithm>
#include <charconv>
#include <iostream>

namespace ph::cli {

Expected<ParsedArgs> ParsedArgs::parse(const Args& args, const std::vector<std::string>& flags) {
  ParsedArgs out;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.size() > 2 && a.rfind("--", 0) == 0) {
      const auto eq = a.find('=');
      if (eq != std::string::npos) {
        out.options_.emplace_back(a.substr(0, eq), a.substr(eq + 1));
      } else if (std::find(flags.begin(), flags.end(), a) != flags.end()) {
        out.options_.emplace_back(a, "");
      } else {
        if (i + 1 >= args.size())
          return makeError(ErrorCode::kInvalidArgument, a + " needs a value");
        out.options_.emplace_back(a, args[++i]);
      }
    } else if (a == "-o") {
      if (i + 1 >= args.size()) return makeError(ErrorCode::kInvalidArgument, "-o needs a value");
      out.options_.emplace_back("-o", args[++i]);
    } else {
      out.positionals_.push_back(a);
    }
  }
  return out;
}

bool ParsedArgs::has(const std::string& name) const {
  return std::any_of(options_.begin(), options_.end(),
                     [&](const auto& kv) { return kv.first == name; });
}

std::optional<std::string> ParsedArgs::get(const std::string& name) const {
  for (auto it = options_.rbegin(); it != options_.rend(); ++it)
    if (it->first == name) return it->second;
  return std::nullopt;
}

std::string ParsedArgs::getOr(const std::string& name, const std::string& fallback) const {
  return get(name).value_or(fallback);
}

Expected<int> ParsedArgs::getInt(const std::string& name, int fallback) const {
  auto v = get(name);
  if (!v) return fallback;
  int out = 0;
  auto [ptr, ec] = std::from_chars(v->data(), v->data() + v->size(), out);
  if (ec != std::errc() || ptr != v->data() + v->size())
    return makeError(ErrorCode::kInvalidArgument, name + " expects an integer, got '" + *v + "'");
  return out;
}

Expected<double> ParsedArgs::getDouble(const std::string& name, double fallback) const {
  auto v = get(name);
  if (!v) return fallback;
  try {
    size_t used = 0;
    const double d = std::stod(*v, &used);
    if (used != v->size()) throw std::invalid_argument("trailing");
    return d;
  } catch (const std::exception&) {
    return makeError(ErrorCode::kInvalidArgument, name + " expects a number, got '" + *v + "'");
  }
}

int reportError(const Error& error) {
  std::cerr << "photohead: " << error.toString() << "\n";
  return exitCodeFor(error.code);
}

}  // namespace ph::cli

#include "core/landmarks.h"

#include <charconv>

namespace ph {

std::string ibugId(int index) { return "ibug." + std::to_string(index); }
std::string fdpId(int group, int index) {
  return "fdp." + std::to_string(group) + "." + std::to_string(index);
}
std::string profileId(std::string_view name) { return "profile." + std::string(name); }

std::optional<int> ibugIndex(std::string_view id) {
  constexpr std::string_view prefix = "ibug.";
  if (!id.starts_with(prefix)) return std::nullopt;
  int n = -1;
  const auto* begin = id.data() + prefix.size();
  const auto* end = id.data() + id.size();
  auto [ptr, ec] = std::from_chars(begin, end, n);
  if (ec != std::errc() || ptr != end || n < 0 || n > 67) return std::nullopt;
  return n;
}

}  // namespace ph

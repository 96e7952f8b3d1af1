#include "rig/fap_stream.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace ph::rig {

FapVector FapFrame::lowLevel() const {
  FapVector out;
  if (has(1)) {
    const auto& vis = mpeg4Visemes();
    if (viseme.select1 >= 0 && viseme.select1 < kNumMpeg4Visemes && viseme.select2 >= 0 &&
        viseme.select2 < kNumMpeg4Visemes) {
      const float b = 100.0f * float(viseme.blend) / 63.0f;
      out = blendVisemes(vis[size_t(viseme.select1)].faps, vis[size_t(viseme.select2)].faps, b);
    }
  }
  if (has(2)) {
    const auto& ex = basicExpressions();
    const ExpressionParam& e = expression;
    if (e.select1 >= 0 && e.select1 < kNumExpressions && e.select2 >= 0 &&
        e.select2 < kNumExpressions) {
      out =
          out + blendExpressions(ex[size_t(e.select1)].faps, 100.0f * float(e.intensity1) / 63.0f,
                                 ex[size_t(e.select2)].faps, 100.0f * float(e.intensity2) / 63.0f);
    }
  }
  for (int f = kFirstLowLevelFap; f <= kNumFaps; ++f)
    if (has(f)) out[f] = value(f);
  return out;
}

namespace {

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    size_t j = i;
    while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

bool toFloat(std::string_view s, float* out) {
  // from_chars for float is in libstdc++ 11+; strtof keeps "inf"/"nan" out explicitly.
  std::string tmp(s);
  char* end = nullptr;
  const float v = std::strtof(tmp.c_str(), &end);
  if (end != tmp.c_str() + tmp.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool toInt(std::string_view s, int* out) {
  float f;
  if (!toFloat(s, &f) || f != std::round(f)) return false;
  *out = int(f);
  return true;
}

Error parseError(int line, const std::string& what) {
  return makeError(ErrorCode::kParseError, "FAP stream line " + std::to_string(line) + ": " + what);
}

}  // namespace

Expected<FapStream> parseFapStream(std::string_view text) {
  FapStream s;
  std::vector<std::pair<int, std::vector<std::string_view>>> lines;  // (line number, tokens)
  int lineno = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    ++lineno;
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    auto t = tokens(line);
    if (t.empty() || t[0].front() == '#') continue;
    lines.emplace_back(lineno, std::move(t));
    if (end == text.size()) break;
  }
  if (lines.empty()) return makeError(ErrorCode::kParseError, "FAP stream is empty");
  const auto& [hline, h] = lines[0];
  int count = 0;
  if (h.size() != 4 || !toFloat(h[2], &s.fps) || !(s.fps > 0) || !toInt(h[3], &count) || count < 0)
    return parseError(hline, "header must be 'VERSION NAME FPS FRAMES' with FPS > 0");
  s.version = std::string(h[0]);
  s.name = std::string(h[1]);
  if (lines.size() - 1 != size_t(count) * 2)
    return parseError(hline, "header announces " + std::to_string(count) +
                                 " frames, the stream has " +
                                 std::to_string((lines.size() - 1) / 2) +
                                 ((lines.size() - 1) % 2 ? " and a dangling mask line" : ""));
  s.frames.resize(size_t(count));
  for (int k = 0; k < count; ++k) {
    FapFrame& fr = s.frames[size_t(k)];
    const auto& [mline, m] = lines[size_t(1 + 2 * k)];
    if (m.size() != size_t(kNumFaps))
      return parseError(mline, "mask needs 68 values, has " + std::to_string(m.size()));
    for (int i = 0; i < kNumFaps; ++i) {
      if (m[size_t(i)] != "0" && m[size_t(i)] != "1")
        return parseError(mline, "mask values must be 0 or 1");
      fr.mask[size_t(i)] = m[size_t(i)] == "1";
    }
    const auto& [vline, v] = lines[size_t(2 + 2 * k)];
    size_t need = 1;
    for (int i = 0; i < kNumFaps; ++i)
      if (fr.mask[size_t(i)]) need += i == 0 ? 4 : i == 1 ? 6 : 1;
    if (v.size() != need)
      return parseError(vline, "the mask asks for " + std::to_string(need - 1) +
                                   " values after the frame number, the line has " +
                                   std::to_string(v.size() - 1));
    if (!toInt(v[0], &fr.number)) return parseError(vline, "frame number must be an integer");
    size_t t = 1;
    for (int i = 0; i < kNumFaps; ++i) {
      if (!fr.mask[size_t(i)]) continue;
      if (i == 0) {
        int* dst[4] = {&fr.viseme.select1, &fr.viseme.select2, &fr.viseme.blend, &fr.viseme.def};
        for (int* d : dst)
          if (!toInt(v[t++], d)) return parseError(vline, "viseme fields must be integers");
      } else if (i == 1) {
        ExpressionParam& e = fr.expression;
        int* dst[6] = {&e.select1, &e.intensity1, &e.select2, &e.intensity2, &e.init_face, &e.def};
        for (int* d : dst)
          if (!toInt(v[t++], d)) return parseError(vline, "expression fields must be integers");
      } else if (!toFloat(v[t++], &fr.values[size_t(i)])) {
        return parseError(vline, "value of FAP " + std::to_string(i + 1) + " is not a number");
      }
    }
  }
  return s;
}

Expected<FapStream> readFapStream(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return makeError(ErrorCode::kIoError, "cannot read FAP stream " + path.string());
  std::stringstream ss;
  ss << in.rdbuf();
  auto s = parseFapStream(ss.str());
  if (!s) return makeError(s.error().code, path.string() + ": " + s.error().message);
  return s;
}

namespace {

void appendNumber(std::string* out, float v) {
  char buf[32];
  if (v == std::round(v) && std::fabs(v) < 1e9f) {
    auto r = std::to_chars(buf, buf + sizeof buf, int64_t(v));
    out->append(buf, r.ptr);
  } else {
    auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
    out->append(buf, r.ptr);
  }
}

}  // namespace

std::string formatFapStream(const FapStream& s) {
  std::string out;
  out += s.version.empty() ? "2.1" : s.version;
  out += ' ';
  std::string name = s.name.empty() ? "photohead" : s.name;
  for (char& c : name)
    if (std::isspace(static_cast<unsigned char>(c))) c = '_';
  out += name;
  out += ' ';
  appendNumber(&out, s.fps);
  out += ' ' + std::to_string(s.frames.size()) + '\n';
  for (const FapFrame& fr : s.frames) {
    for (int i = 0; i < kNumFaps; ++i) {
      out += fr.mask[size_t(i)] ? '1' : '0';
      out += i + 1 < kNumFaps ? ' ' : '\n';
    }
    out += std::to_string(fr.number);
    for (int i = 0; i < kNumFaps; ++i) {
      if (!fr.mask[size_t(i)]) continue;
      if (i == 0) {
        for (int x : {fr.viseme.select1, fr.viseme.select2, fr.viseme.blend, fr.viseme.def})
          out += ' ' + std::to_string(x);
      } else if (i == 1) {
        const ExpressionParam& e = fr.expression;
        for (int x : {e.select1, e.intensity1, e.select2, e.intensity2, e.init_face, e.def})
          out += ' ' + std::to_string(x);
      } else {
        out += ' ';
        appendNumber(&out, fr.values[size_t(i)]);
      }
    }
    out += '\n';
  }
  return out;
}

Status writeFapStream(const FapStream& stream, const std::filesystem::path& path) {
  std::ofstream o(path, std::ios::binary);
  if (!o) return makeError(ErrorCode::kIoError, "cannot write FAP stream " + path.string());
  o << formatFapStream(stream);
  if (!o) return makeError(ErrorCode::kIoError, "failed writing FAP stream " + path.string());
  return Status::success();
}

}  // namespace ph::rig

#pragma once
// MPEG-4 FAP text streams (.fap), the format MPEG-4 FBA tools exchange:
//   # comment lines anywhere
//   2.1 NAME 25 N                       version, name (one token), frame rate, frame count
//   then per frame two lines:
//   m1 m2 ... m68                       mask: 1 where the FAP is present in this frame
//   FRAME v v v ...                     frame number, then one value per masked FAP
// A masked FAP 1 (viseme) contributes 4 values: viseme_select1 viseme_select2 viseme_blend
// viseme_def; a masked FAP 2 (expression) 6 values: expression_select1 expression_intensity1
// expression_select2 expression_intensity2 init_face expression_def. Low-level values are in
// FAPU (integers by convention; decimals are read and written when present).

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "rig/fap_table.h"
#include "rig/library.h"

namespace ph::rig {

struct VisemeParam {  // FAP 1
  int select1 = 0;    // 0..14, mpeg4Visemes()
  int select2 = 0;
  int blend = 0;  // 0..63: weight of select1 is blend / 63
  int def = 0;
};

struct ExpressionParam {  // FAP 2
  int select1 = 0;        // 0..6, basicExpressions()
  int intensity1 = 0;     // 0..63
  int select2 = 0;
  int intensity2 = 0;
  int init_face = 0;
  int def = 0;
};

struct FapFrame {
  int number = 0;                        // frame index as written in the stream
  std::array<bool, kNumFaps> mask{};     // index = FAP number - 1
  std::array<float, kNumFaps> values{};  // low-level values; [0] and [1] unused
  VisemeParam viseme;
  ExpressionParam expression;

  bool has(int fap) const { return mask[size_t(fap - 1)]; }
  float value(int fap) const { return values[size_t(fap - 1)]; }
  void set(int fap, float v) {
    mask[size_t(fap - 1)] = true;
    values[size_t(fap - 1)] = v;
  }
  // The low-level FAPs this frame sets, with FAP 1/2 resolved through the MPEG-4 viseme and
  // expression tables (MPEG-4 blend: viseme = v1 * blend/63 + v2 * (1 - blend/63); each
  // expression scaled by intensity/63). Explicit low-level values win over FAP 1/2.
  FapVector lowLevel() const;
};

struct FapStream {
  std::string version = "2.1";
  std::string name = "photohead";
  float fps = 25.0f;
  std::vector<FapFrame> frames;

  float duration() const { return fps > 0 ? float(frames.size()) / fps : 0.0f; }
};

// Errors: PARSE_ERROR with the line number (bad header, short mask, missing values, frame
// count mismatch).
Expected<FapStream> parseFapStream(std::string_view text);
// Errors: IO_ERROR, PARSE_ERROR.
Expected<FapStream> readFapStream(const std::filesystem::path& path);
std::string formatFapStream(const FapStream& stream);
Status writeFapStream(const FapStream& stream, const std::filesystem::path& path);

}  // namespace ph::rig

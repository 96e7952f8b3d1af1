#pragma once
// Text to FAP stream, after Lai, Sun and Wang 2004 §5: tagged text ("你好，<joy=50>欢迎您！")
// becomes pinyin syllables; each syllable's initial and final parts (the final split into single
// vowels and the endings -n/-ng, e.g. "iang" -> i, a, -ng, sharing the final's duration equally)
// map to the 16 Chinese visemes; visemes and expressions are interpolated linearly and sampled
// at the frame rate, then added (f = viseme + expression); blinks are added at intervals.
//
// Without a TTS engine, timing is synthetic: every syllable lasts `syllable_seconds`, the
// initial takes `initial_fraction` of it, punctuation pauses. Characters come from a small
// built-in pinyin table (about 200 common characters, kBuiltinPinyinCount); ASCII words are read
// as pinyin syllables (tone digits ignored), so any text can be given in pinyin.

#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "rig/fap_stream.h"

namespace ph::rig {

struct TalkingHeadOptions {
  float fps = 25.0f;               // frames per second of the stream
  float syllable_seconds = 0.22f;  // duration of one syllable
  float initial_fraction = 0.3f;   // share of the initial consonant (0..0.8)
  float pause_seconds = 0.3f;      // at ， 。 ！ ？ , . ! ? ; :
  float lead_seconds = 0.2f;       // silence before and after
  float blink_interval = 3.2f;     // seconds between blinks (0: no blinks)
  float expression_ramp = 0.3f;    // seconds to reach a tagged expression
  Status check() const;
};

// One viseme key of the timeline (for tests and inspection).
struct VisemeKey {
  float time = 0;  // seconds, centre of the segment
  int viseme = 0;  // 0..15
};

struct TalkingHead {
  std::vector<std::string> syllables;  // pinyin, in order
  std::vector<VisemeKey> visemes;
  FapStream stream;
};

// Splits a pinyin syllable ("zhuang", "lv", "nü", "hao3") into viseme indices.
// Errors: PARSE_ERROR for something that is not pinyin.
Expected<std::vector<int>> syllableVisemes(std::string_view pinyin);

// Errors: INVALID_ARGUMENT (options), PARSE_ERROR (bad tag, a character outside the built-in
// table: the message names it and suggests writing it in pinyin).
Expected<TalkingHead> talkingHead(std::string_view tagged_text,
                                  const TalkingHeadOptions& options = {});

extern const int kBuiltinPinyinCount;

}  // namespace ph::rig

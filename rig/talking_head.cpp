#include "rig/talking_head.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace ph::rig {

Status TalkingHeadOptions::check() const {
  if (!(fps > 0 && fps <= 240))
    return makeError(ErrorCode::kInvalidArgument, "fps must be in (0, 240]");
  if (!(syllable_seconds > 0.02f))
    return makeError(ErrorCode::kInvalidArgument, "syllable_seconds must be > 0.02");
  if (!(initial_fraction >= 0 && initial_fraction <= 0.8f))
    return makeError(ErrorCode::kInvalidArgument, "initial_fraction must be in 0..0.8");
  if (!(pause_seconds >= 0 && lead_seconds >= 0 && blink_interval >= 0 && expression_ramp >= 0))
    return makeError(ErrorCode::kInvalidArgument, "durations must be >= 0");
  return Status::success();
}

namespace {

// Common characters and their pinyin (tone omitted): the built-in table. Others must be given
// in pinyin.
constexpr std::string_view kTable =
    "的de 一yi 是shi 不bu 了le 人ren 我wo 在zai 有you 他ta 这zhe 中zhong 大da 来lai 上shang "
    "国guo 个ge 到dao 说shuo 们men 为wei 子zi 和he 你ni 地di 出chu 道dao 也ye 时shi 年nian 得de "
    "就jiu 那na 要yao 下xia 以yi 生sheng 会hui 自zi 着zhe 去qu 之zhi 过guo 家jia 学xue 对dui 可ke "
    "她ta 里li 后hou 小xiao 么me 心xin 多duo 天tian 而er 能neng 好hao 都dou 然ran 没mei 日ri 于yu "
    "起qi 还hai 发fa 成cheng 事shi 只zhi 作zuo 当dang 想xiang 看kan 文wen 无wu 开kai 手shou 十shi "
    "用yong 主zhu 行xing 方fang 又you 如ru 前qian 所suo 本ben 见jian 经jing 头tou 面mian 公gong "
    "同tong 三san 已yi 老lao 从cong 动dong 两liang 长chang 知zhi 民min 样yang 现xian 分fen 将jiang "
    "外wai 但dan 身shen 些xie 与yu 高gao 意yi 进jin 把ba 法fa 此ci 实shi 回hui 二er 理li 美mei "
    "点dian 月yue 明ming 其qi 种zhong 声sheng 全quan 工gong 己ji 话hua 儿er 者zhe 向xiang 情qing "
    "部bu 正zheng 名ming 定ding 女nv 问wen 力li 机ji 给gei 等deng 几ji 很hen 业ye 最zui 间jian "
    "新xin 什shen 打da 便bian 位wei 因yin 重zhong 被bei 走zou 电dian 四si 第di 门men 相xiang 次ci "
    "东dong 海hai 口kou 使shi 教jiao 西xi 再zai 平ping 真zhen 听ting 世shi 气qi 信xin 北bei "
    "少shao 关guan 内nei 加jia 化hua 由you 却que 代dai 入ru 先xian 山shan 五wu 太tai 水shui "
    "万wan 市shi 眼yan 体ti 别bie 处chu 总zong 才cai 场chang 师shi 书shu 比bi 住zhu 员yuan 九jiu "
    "笑xiao 性xing 通tong 目mu 华hua 报bao 立li 马ma 命ming 张zhang 活huo 难nan 神shen 数shu "
    "安an 表biao 原yuan 车che 白bai 应ying 路lu 期qi 叫jiao 常chang 提ti 感gan 金jin 何he 更geng "
    "反fan 合he 放fang 做zuo 系xi 计ji 或huo 利li 受shou 光guang 王wang 果guo 亲qin 界jie 及ji "
    "今jin 京jing 务wu 制zhi 解jie 各ge 任ren 至zhi 清qing 物wu 台tai 记ji 边bian 共gong 风feng "
    "接jie 它ta 许xu 八ba 特te 觉jue 望wang 直zhi 服fu 林lin 题ti 结jie 欢huan 迎ying 您nin "
    "谢xie 请qing 早zao 晚wan 吗ma 呢ne 吧ba 啊a 哦o 喜xi 乐le 悲bei 怒nu 惊jing 讶ya 爱ai "
    "朋peng 友you 吃chi 喝he 睡shui 觉jiao 春chun 夏xia 秋qiu 冬dong 六liu 七qi 零ling 百bai "
    "千qian 块kuai 钱qian 谁shei 哪na 怎zen 样yang 每mei 快kuai 慢man 热re 冷leng 朝chao 饭fan";

const std::map<std::string, std::string>& pinyinTable() {
  static const std::map<std::string, std::string> t = [] {
    std::map<std::string, std::string> m;
    size_t i = 0;
    while (i < kTable.size()) {
      size_t j = kTable.find(' ', i);
      if (j == std::string_view::npos) j = kTable.size();
      const std::string_view e = kTable.substr(i, j - i);
      size_t k = 0;  // the UTF-8 character is the leading non-ASCII bytes
      while (k < e.size() && (static_cast<unsigned char>(e[k]) & 0x80)) ++k;
      m.emplace(std::string(e.substr(0, k)), std::string(e.substr(k)));
      i = j + 1;
    }
    return m;
  }();
  return t;
}

int vowelViseme(char c) {
  switch (c) {
    case 'a':
      return 1;
    case 'o':
      return 2;
    case 'e':
      return 3;
    case 'i':
      return 4;
    case 'u':
      return 5;
    case 'v':
      return 6;
    default:
      return -1;
  }
}

}  // namespace

const int kBuiltinPinyinCount = int(pinyinTable().size());

Expected<std::vector<int>> syllableVisemes(std::string_view in) {
  std::string s;
  for (size_t i = 0; i < in.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(in[i]);
    if (c == 0xC3 && i + 1 < in.size() && static_cast<unsigned char>(in[i + 1]) == 0xBC) {  // ü
      s += 'v';
      ++i;
    } else if (std::isdigit(c)) {
      continue;  // tone
    } else if (std::isalpha(c)) {
      s += char(std::tolower(c));
    } else if (c == ':' && !s.empty() && s.back() == 'u') {
      s.back() = 'v';  // "u:"
    } else {
      return makeError(ErrorCode::kParseError,
                       "'" + std::string(in) + "' is not a pinyin syllable");
    }
  }
  if (s.empty()) return makeError(ErrorCode::kParseError, "empty pinyin syllable");
  static const std::pair<std::string_view, int> kInitials[] = {
      {"zh", 12}, {"ch", 12}, {"sh", 12}, {"b", 7},  {"p", 7},  {"m", 7},  {"f", 8},  {"d", 9},
      {"t", 9},   {"n", 9},   {"l", 9},   {"g", 10}, {"k", 10}, {"h", 10}, {"j", 11}, {"q", 11},
      {"x", 11},  {"r", 12},  {"z", 13},  {"c", 13}, {"s", 13}, {"y", 0},  {"w", 0}};
  std::string initial;
  int initial_viseme = -1;
  for (auto [ini, vis] : kInitials)
    if (s.rfind(ini, 0) == 0 && s.size() > ini.size()) {
      initial = std::string(ini);
      initial_viseme = vis;
      break;
    }
  std::string fin = s.substr(initial.size());
  // Spelling rules back to the underlying final.
  if (initial == "y") {
    if (fin[0] == 'u' || fin[0] == 'v')
      fin = "v" + fin.substr(1);
    else if (fin[0] != 'i')
      fin = "i" + fin;
  } else if (initial == "w") {
    if (fin[0] != 'u') fin = "u" + fin;
  } else if ((initial == "j" || initial == "q" || initial == "x") && fin[0] == 'u') {
    fin[0] = 'v';
  }
  if (fin == "iu")
    fin = "iou";
  else if (fin == "ui")
    fin = "uei";
  else if (fin == "un")
    fin = "uen";
  else if (fin == "vn")
    fin = "vn";
  std::vector<int> out;
  if (initial_viseme > 0) out.push_back(initial_viseme);
  // zhi chi shi ri zi ci si: the apical vowel keeps the consonant's mouth.
  if (fin == "i" && (initial_viseme == 12 || initial_viseme == 13)) return out;
  int ending = -1;
  if (fin.size() > 2 && fin.compare(fin.size() - 2, 2, "ng") == 0)
    ending = 15, fin.resize(fin.size() - 2);
  else if (fin.size() > 1 && fin.back() == 'n')
    ending = 14, fin.pop_back();
  else if (fin == "er" || fin == "r")
    fin = "e";  // er: the retroflex vowel as e
  if (fin.empty())
    return makeError(ErrorCode::kParseError, "'" + std::string(in) + "' has no vowel");
  for (char c : fin) {
    const int v = vowelViseme(c);
    if (v < 0)
      return makeError(ErrorCode::kParseError,
                       "'" + std::string(in) + "' is not a pinyin syllable");
    out.push_back(v);
  }
  if (ending > 0) out.push_back(ending);
  return out;
}

namespace {

struct ExprKey {
  float time = 0;
  int expression = 0;  // 0..6
  float strength = 0;  // 0..100
};

bool isPause(std::string_view ch) {
  for (std::string_view p :
       {"，", "。", "！", "？", "、", "；", "：", ",", ".", "!", "?", ";", ":"})
    if (ch == p) return true;
  return false;
}

}  // namespace

Expected<TalkingHead> talkingHead(std::string_view text, const TalkingHeadOptions& o) {
  PH_RETURN_IF_ERROR(o.check());
  TalkingHead out;
  std::vector<ExprKey> expr = {{0, 0, 0}};
  out.visemes.push_back({0, 0});
  float t = o.lead_seconds;
  auto speak = [&](const std::string& syllable) -> Status {
    auto v = syllableVisemes(syllable);
    if (!v) return v.error();
    out.syllables.push_back(syllable);
    const auto& parts = *v;
    const bool has_initial = parts.size() > 1 && parts[0] >= 7;
    float cursor = t;
    size_t k = 0;
    if (has_initial) {
      const float d = o.initial_fraction * o.syllable_seconds;
      out.visemes.push_back({cursor + 0.5f * d, parts[0]});
      cursor += d;
      k = 1;
    }
    const float rest = t + o.syllable_seconds - cursor;
    const float each = rest / float(parts.size() - k);
    for (; k < parts.size(); ++k, cursor += each)
      out.visemes.push_back({cursor + 0.5f * each, parts[k]});
    t += o.syllable_seconds;
    return Status::success();
  };
  size_t i = 0;
  while (i < text.size()) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '<') {  // <name=value>
      const size_t end = text.find('>', i);
      const size_t eq = text.find('=', i);
      if (end == std::string_view::npos || eq == std::string_view::npos || eq > end)
        return makeError(ErrorCode::kParseError, "expression tags look like <joy=50>");
      const std::string name(text.substr(i + 1, eq - i - 1));
      const std::string value(text.substr(eq + 1, end - eq - 1));
      int e = -1;
      for (int k = 0; k < kNumExpressions; ++k)
        if (basicExpressions()[size_t(k)].name == name) e = k;
      char* stop = nullptr;
      const float s = std::strtof(value.c_str(), &stop);
      if (e < 0 || stop == value.c_str() || *stop != 0 || s < 0 || s > 100)
        return makeError(ErrorCode::kParseError,
                         "bad expression tag <" + name + "=" + value +
                             ">: names are neutral, joy, sadness, anger, fear, "
                             "disgust, surprise; strength 0..100");
      expr.push_back({t, e, s});
      i = end + 1;
    } else if (std::isalpha(c)) {  // a pinyin word
      size_t j = i;
      while (j < text.size() &&
             (std::isalnum(static_cast<unsigned char>(text[j])) || text[j] == ':'))
        ++j;
      PH_RETURN_IF_ERROR(speak(std::string(text.substr(i, j - i))));
      i = j;
    } else if (c < 0x80) {
      if (isPause(text.substr(i, 1))) {
        out.visemes.push_back({t + 0.5f * o.pause_seconds, 0});
        t += o.pause_seconds;
      }
      ++i;
    } else {
      size_t n = (c >= 0xF0) ? 4 : (c >= 0xE0) ? 3 : 2;
      const std::string ch(text.substr(i, n));
      i += n;
      if (isPause(ch)) {
        out.visemes.push_back({t + 0.5f * o.pause_seconds, 0});
        t += o.pause_seconds;
        continue;
      }
      if (ch == "\u3000") continue;  // ideographic space
      const auto it = pinyinTable().find(ch);
      if (it == pinyinTable().end())
        return makeError(ErrorCode::kParseError,
                         "'" + ch + "' is not in the built-in pinyin table (" +
                             std::to_string(kBuiltinPinyinCount) +
                             " characters); write it in pinyin, e.g. 'ni3'");
      PH_RETURN_IF_ERROR(speak(it->second));
    }
  }
  const float total = t + o.lead_seconds;
  out.visemes.push_back({total, 0});

  // Sample at the frame rate: formula (2) between the surrounding viseme keys, formula (1)
  // between the previous and the current expression, then the sum, then blinks.
  const auto& V = chineseVisemes();
  const auto& E = basicExpressions();
  const int frames = int(std::ceil(total * o.fps)) + 1;
  FapStream& s = out.stream;
  s.name = "photohead_talking_head";
  s.fps = o.fps;
  std::vector<FapVector> values(static_cast<size_t>(frames));
  std::array<bool, kNumFaps> used{};
  for (int f = 0; f < frames; ++f) {
    const float time = float(f) / o.fps;
    size_t k = 0;
    while (k + 1 < out.visemes.size() && out.visemes[k + 1].time <= time) ++k;
    FapVector mouth;
    if (k + 1 >= out.visemes.size()) {
      mouth = V[size_t(out.visemes[k].viseme)].faps;
    } else {
      const VisemeKey& a = out.visemes[k];
      const VisemeKey& b = out.visemes[k + 1];
      const float w =
          b.time > a.time ? std::clamp((b.time - time) / (b.time - a.time), 0.0f, 1.0f) : 0.0f;
      mouth = blendVisemes(V[size_t(a.viseme)].faps, V[size_t(b.viseme)].faps, 100.0f * w);
    }
    size_t q = 0;
    while (q + 1 < expr.size() && expr[q + 1].time <= time) ++q;
    const ExprKey& cur = expr[q];
    const ExprKey& prev = q > 0 ? expr[q - 1] : expr[q];
    const float a = o.expression_ramp > 0
                        ? std::clamp((time - cur.time) / o.expression_ramp, 0.0f, 1.0f)
                        : 1.0f;
    const FapVector face =
        blendExpressions(E[size_t(cur.expression)].faps, cur.strength * a,
                         E[size_t(prev.expression)].faps, prev.strength * (1 - a));
    FapVector v = mouth + face;
    if (o.blink_interval > 0) {
      // Blinks every blink_interval, first after 0.8 s, a 0.2 s close-and-open.
      const float phase = std::fmod(time + o.blink_interval - 0.8f, o.blink_interval);
      if (phase < 0.2f) {
        const float closed = 1.0f - std::fabs(phase - 0.1f) / 0.1f;
        v[19] += 1024.0f * closed;
        v[20] += 1024.0f * closed;
      }
    }
    for (int fap = kFirstLowLevelFap; fap <= kNumFaps; ++fap) {
      v[fap] = std::round(v[fap]);  // FAP streams carry integers
      used[size_t(fap - 1)] = used[size_t(fap - 1)] || v[fap] != 0;
    }
    values[size_t(f)] = v;
  }
  used[2] = true;  // open_jaw always, so every frame has at least one value
  for (int f = 0; f < frames; ++f) {
    FapFrame fr;
    fr.number = f;
    for (int fap = kFirstLowLevelFap; fap <= kNumFaps; ++fap)
      if (used[size_t(fap - 1)]) fr.set(fap, values[size_t(f)][fap]);
    s.frames.push_back(fr);
  }
  return out;
}

}  // namespace ph::rig

// bench/run detection: the front stage's face search (FrontLandmarker::findFaces) on the
// annotated real photos of tests/landmarks/real_photos.json and their variants.
//   detection_bench run [--baseline]   figures per variant; last line one JSON object
//   detection_bench probe FILE...      every candidate with its confirmation, for annotating
// --baseline runs the search as it was before the landmark-net confirmation: no confirmation,
// no tiles, the largest face, no relative size rule.
#include <chrono>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "landmarks/front_landmarks.h"
#include "tests/landmarks/real_photos.h"

namespace ph {
namespace {

using Json = nlohmann::json;
namespace rp = real_photos;

FrontLandmarksOptions baselineOptions() {
  FrontLandmarksOptions o;
  o.confirm.enabled = false;
  o.detector.tiles = false;
  o.centrality_weight = 0.0f;
  o.min_face_fraction = 0.0f;
  return o;
}

std::string outcome(const FaceSearch& s) {
  if (s.status.ok()) return "face";
  return std::string(errorCodeName(s.status.code()));
}

// What the search should answer for `e` at `scale`: a main face narrower than min_face_px is
// FACE_TOO_SMALL; within 25% of the limit either answer counts (detector and annotation boxes
// differ by that much in margin).
bool outcomeRight(const rp::Entry& e, const FaceSearch& s, float scale, int min_face_px,
                  bool* main_chosen) {
  *main_chosen = false;
  if (e.expect == "NO_FACE") return outcome(s) == "NO_FACE" || outcome(s) == "WRONG_VIEW";
  // The largest annotated face: faces below half the size limit may go unseen (NO_FACE).
  float largest = 0;
  for (const rp::Face& f : e.faces) largest = std::max(largest, f.box.width() * scale);
  if (s.status.code() == ErrorCode::kFaceTooSmall) return largest < 1.25f * float(min_face_px);
  if (s.status.code() == ErrorCode::kNoFace) return largest < 0.5f * float(min_face_px);
  if (e.expect != "face") return outcome(s) == e.expect;
  const int m = e.mainIndex();
  const float w = e.faces[size_t(m)].box.width() * scale;
  if (!s.status.ok()) return false;
  const FaceDetection& d = s.candidates[size_t(s.main)].detection;
  *main_chosen = rp::matches(e.faces[size_t(m)].box, d.min, d.max, scale);
  return *main_chosen && w > 0.8f * float(min_face_px);
}

struct Tally {
  int photos = 0, with_main = 0, main_found = 0, main_candidate = 0, outcome_right = 0,
      main_chosen = 0, false_pos = 0, rejected_false = 0, rejected_true = 0;
  std::map<std::string, int> outcomes;
  double ms_sum = 0, ms_max = 0;
  Json toJson() const {
    Json j;
    j["photos"] = photos;
    j["main_face_recall"] = with_main ? double(main_found) / with_main : 0.0;
    j["main_face_candidate_recall"] = with_main ? double(main_candidate) / with_main : 0.0;
    j["false_positives_per_image"] = photos ? double(false_pos) / photos : 0.0;
    j["false_candidates_rejected"] = rejected_false;
    j["true_candidates_rejected"] = rejected_true;
    j["outcome_accuracy"] = photos ? double(outcome_right) / photos : 0.0;
    j["main_face_choice_accuracy"] = with_main ? double(main_chosen) / with_main : 0.0;
    j["outcomes"] = outcomes;
    j["ms_mean"] = photos ? ms_sum / photos : 0.0;
    j["ms_max"] = ms_max;
    return j;
  }
};

int run(bool baseline) {
  const std::vector<rp::Entry> entries = rp::load();
  const FrontLandmarksOptions options = baseline ? baselineOptions() : FrontLandmarksOptions{};
  auto lm = FrontLandmarker::load(options);
  if (!lm) {
    std::fprintf(stderr, "%s\n", lm.error().toString().c_str());
    return 1;
  }
  std::map<std::string, Tally> by_variant;
  Tally all;
  int missing = 0;
  Json per_photo = Json::array();
  for (const rp::Entry& e : entries) {
    const Image img = rp::photo(e);
    if (img.empty()) {
      std::fprintf(stderr, "SKIP %s: %s (package %s) is not installed\n", e.id.c_str(),
                   e.file.c_str(), e.package.c_str());
      ++missing;
      continue;
    }
    for (rp::Variant v : rp::kVariants) {
      const Image vi = rp::makeVariant(img, v);
      const float scale = rp::variantScale(img, v);
      auto s = lm->findFaces(vi);
      if (!s) {
        std::fprintf(stderr, "%s: %s\n", e.id.c_str(), s.error().toString().c_str());
        return 1;
      }
      Tally& t = by_variant[rp::name(v)];
      bool chosen = false;
      const bool right = outcomeRight(e, *s, scale, options.min_face_px, &chosen);
      const int m = e.mainIndex();
      bool found = false, candidate = false;
      int fp = 0;
      for (const FaceCandidate& c : s->candidates) {
        int hit = -1;
        for (size_t f = 0; f < e.faces.size(); ++f)
          if (rp::matches(e.faces[f].box, c.detection.min, c.detection.max, scale)) hit = int(f);
        if (hit >= 0 && hit == m) {
          candidate = true;
          found = found || c.confirmed;
        }
        if (hit < 0 && c.confirmed) ++fp;
        if (hit < 0 && !c.confirmed) ++t.rejected_false, ++all.rejected_false;
        if (hit >= 0 && !e.faces[size_t(hit)].hard && !c.confirmed)
          ++t.rejected_true, ++all.rejected_true;
      }
      for (Tally* x : {&t, &all}) {
        ++x->photos;
        if (m >= 0) {
          ++x->with_main;
          x->main_found += found;
          x->main_candidate += candidate;
          x->main_chosen += chosen;
        }
        x->outcome_right += right;
        x->false_pos += fp;
        ++x->outcomes[outcome(*s)];
        x->ms_sum += s->ms;
        x->ms_max = std::max(x->ms_max, s->ms);
      }
      std::fprintf(stderr, "%-28s %-6s %-15s pass=%-15s cand=%zu fp=%d %s %.0f ms\n", e.id.c_str(),
                   rp::name(v), outcome(*s).c_str(), s->pass.c_str(), s->candidates.size(), fp,
                   right ? "ok" : "WRONG", s->ms);
      per_photo.push_back({{"id", e.id},
                           {"variant", rp::name(v)},
                           {"outcome", outcome(*s)},
                           {"right", right},
                           {"false_positives", fp}});
    }
  }
  Json out = all.toJson();
  out["baseline"] = baseline;
  out["entries"] = entries.size();
  out["entries_missing"] = missing;
  for (auto& [k, t] : by_variant) out["by_variant"][k] = t.toJson();
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

int probe(int argc, char** argv) {
  auto lm = FrontLandmarker::load();
  if (!lm) return 1;
  for (int i = 0; i < argc; ++i) {
    auto img = readImage(argv[i]);
    if (!img) continue;
    auto s = lm->findFaces(*img);
    if (!s) continue;
    std::printf("%s %dx%d: %s pass=%s main=%d %.0f ms\n", argv[i], img->width, img->height,
                outcome(*s).c_str(), s->pass.c_str(), s->main, s->ms);
    for (const FaceCandidate& c : s->candidates) {
      const FaceDetection& d = c.detection;
      const auto& k = d.keypoints;
      const float turn = d.has_keypoints ? (k[2].x() - 0.5f * (k[4].x() + k[5].x())) /
                                               std::max(1.0f, std::abs(k[5].x() - k[4].x()))
                                         : 0.0f;
      std::printf("  %-16s %.2f [%.0f, %.0f, %.0f, %.0f] drift %.2f eyes %.2f turn %.2f %s\n",
                  d.detector.c_str(), d.score, d.min.x(), d.min.y(), d.max.x(), d.max.y(), c.drift,
                  c.eye_distance, turn, c.confirmed ? "CONFIRMED" : c.rejected.c_str());
    }
  }
  return 0;
}

}  // namespace
}  // namespace ph

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  if (cmd == "run") return ph::run(argc > 2 && std::string(argv[2]) == "--baseline");
  if (cmd == "probe") return ph::probe(argc - 2, argv + 2);
  std::fprintf(stderr, "usage: detection_bench run [--baseline] | probe FILE...\n");
  return 2;
}

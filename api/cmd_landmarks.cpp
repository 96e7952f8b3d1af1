// photohead landmarks IMAGE --view front|profile [--json]: the feature points photohead finds
// in one photo. The front view is landmarks/front_landmarks.h; the profile view belongs to
// landmarks/profile_* (see the marked branch below).
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "api/args.h"
#include "api/command.h"
#include "core/image.h"
#include "landmarks/front_landmarks.h"
#include "landmarks/profile_landmarks.h"

namespace ph::cli {
namespace {

constexpr const char* kUsage =
    "usage: photohead landmarks IMAGE [--view front|profile] [--json] [options]\n"
    "  --view V            front (default) or profile\n"
    "  --json              print one JSON object instead of a summary\n"
    "front options:\n"
    "  --pick-largest      use the most prominent face instead of failing with MULTIPLE_FACES\n"
    "  --detector D        auto (default), blazeface or cascade\n"
    "  --min-face-px N     smaller faces fail with FACE_TOO_SMALL (default 64)\n"
    "  --max-yaw-deg A     more turned heads fail with WRONG_VIEW (default 30)\n"
    "  --no-mirror         skip mirrored-crop averaging\n"
    "  --no-recrop         skip the second crop placed from the first estimate\n"
    "  --jitter N          average N extra jittered crops (default 0)\n"
    "  --no-refine-jaw     keep the net's jaw points (no snap to the face edge)\n";

nlohmann::json point(const Vec2f& p) { return nlohmann::json::array({p.x(), p.y()}); }

nlohmann::json frontJson(const FrontLandmarks& r, const Image& img, const std::string& path) {
  nlohmann::json j;
  j["image"] = path;
  j["width"] = img.width;
  j["height"] = img.height;
  j["view"] = "front";
  j["faces_found"] = r.faces_found;
  j["face_index"] = r.face_index;
  auto box = [](const FaceDetection& f) {
    nlohmann::json b;
    b["box"] = {f.min.x(), f.min.y(), f.max.x(), f.max.y()};
    b["score"] = f.score;
    b["detector"] = f.detector;
    if (f.has_keypoints) {
      b["keypoints"] = nlohmann::json::array();
      for (const auto& k : f.keypoints) b["keypoints"].push_back(point(k));
    }
    return b;
  };
  j["face"] = box(r.face);
  j["all_faces"] = nlohmann::json::array();
  for (const auto& f : r.all_faces) j["all_faces"].push_back(box(f));
  j["ibug"] = nlohmann::json::array();
  j["ibug_confidence"] = nlohmann::json::array();
  for (const auto& l : r.ibug) {
    j["ibug"].push_back(point(l.position));
    j["ibug_confidence"].push_back(l.confidence);
  }
  j["fdp"] = nlohmann::json::object();
  for (const auto& l : r.fdp)
    j["fdp"][l.id] = {{"x", l.position.x()}, {"y", l.position.y()}, {"confidence", l.confidence}};
  j["pose"] = {
      {"yaw_deg", r.pose.yaw_deg}, {"pitch_deg", r.pose.pitch_deg}, {"roll_deg", r.pose.roll_deg}};
  const FaceQuality& q = r.quality;
  j["quality"] = {{"overall", q.overall},       {"size_score", q.size_score},
                  {"blur_score", q.blur_score}, {"exposure_score", q.exposure_score},
                  {"pose_score", q.pose_score}, {"face_width_px", q.face_width_px},
                  {"sharpness", q.sharpness},   {"edge_width_px", q.edge_width_px},
                  {"mean_luma", q.mean_luma},   {"clipped_fraction", q.clipped_fraction}};
  return j;
}

int runLandmarks(const Args& args) {
  auto parsed = ParsedArgs::parse(args, {"--json", "--help", "--pick-largest", "--no-mirror",
                                         "--no-recrop", "--no-refine-jaw"});
  if (!parsed) return reportError(parsed.error());
  if (parsed->has("--help")) {
    std::cout << kUsage;
    return 0;
  }
  if (parsed->positionals().size() != 1) {
    std::cerr << kUsage;
    return reportError(makeError(ErrorCode::kInvalidArgument, "landmarks takes exactly one IMAGE"));
  }
  const std::string path = parsed->positionals()[0];
  const std::string view = parsed->getOr("--view", "front");
  if (view == "profile") {
    // ---- PROFILE VIEW: owned by the profile helper (landmarks/profile_*). ----
    auto image = readImage(path);
    if (!image) return reportError(image.error());
    auto profile = detectProfile(*image, ProfileOptions{});
    if (!profile) return reportError(profile.error());
    if (parsed->has("--json")) {
      std::cout << profileResultJson(*profile) << "\n";
    } else {
      for (const Landmark2D& l : profile->landmarks)
        std::cout << l.id << " " << l.position.x() << " " << l.position.y() << " " << l.confidence
                  << "\n";
    }
    return 0;
  }
  if (view != "front")
    return reportError(makeError(ErrorCode::kInvalidArgument, "--view must be front or profile"));

  FrontLandmarksOptions opt;
  opt.pick_largest_face = parsed->has("--pick-largest");
  opt.detector.method = parsed->getOr("--detector", opt.detector.method);
  auto min_px = parsed->getInt("--min-face-px", opt.min_face_px);
  if (!min_px) return reportError(min_px.error());
  opt.min_face_px = *min_px;
  auto yaw = parsed->getDouble("--max-yaw-deg", opt.max_yaw_deg);
  if (!yaw) return reportError(yaw.error());
  opt.max_yaw_deg = float(*yaw);
  auto jitter = parsed->getInt("--jitter", opt.jitter_crops);
  if (!jitter) return reportError(jitter.error());
  opt.jitter_crops = *jitter;
  if (parsed->has("--no-mirror")) opt.mirror_average = false;
  if (parsed->has("--no-recrop")) opt.recrop = false;
  if (parsed->has("--no-refine-jaw")) opt.refine_jaw = false;
  if (auto st = opt.check(); !st) return reportError(st.error());

  auto img = readImage(path);
  if (!img) return reportError(img.error());
  auto result = detectFrontLandmarks(*img, opt);
  if (!result) return reportError(result.error());
  if (parsed->has("--json")) {
    std::cout << frontJson(*result, *img, path).dump(2) << "\n";
    return 0;
  }
  const auto& f = result->face;
  std::printf("%s: %d face(s), using #%d (%s, score %.2f) box %.0f,%.0f-%.0f,%.0f\n", path.c_str(),
              result->faces_found, result->face_index, f.detector.c_str(), f.score, f.min.x(),
              f.min.y(), f.max.x(), f.max.y());
  std::printf("pose: yaw %.1f pitch %.1f roll %.1f deg; quality %.2f\n", result->pose.yaw_deg,
              result->pose.pitch_deg, result->pose.roll_deg, result->quality.overall);
  std::printf("68 landmarks, %zu FDP points (use --json for coordinates)\n", result->fdp.size());
  return 0;
}

}  // namespace

PHOTOHEAD_COMMAND("landmarks", "find the face and its 68 landmarks and FDP points in a photo",
                  runLandmarks);

}  // namespace ph::cli

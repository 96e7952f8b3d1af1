#include "landmarks/internal/front_confirm.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "landmarks/internal/front_resize.h"

namespace ph {

Status FaceConfirmOptions::check() const {
  auto bad = [](const std::string& what) { return makeError(ErrorCode::kInvalidArgument, what); };
  if (!(shift > 0 && shift <= 0.3f)) return bad("confirm.shift must be in (0, 0.3]");
  if (!(max_drift > 0 && max_drift < 1)) return bad("confirm.max_drift must be in (0, 1)");
  if (!(turned_nose_offset > 0)) return bad("confirm.turned_nose_offset must be positive");
  if (max_candidates < 1) return bad("confirm.max_candidates must be >= 1");
  if (!(min_eye_distance > 0 && min_eye_distance < max_eye_distance && max_eye_distance <= 1))
    return bad("confirm eye distances must satisfy 0 < min < max <= 1");
  return {};
}

namespace internal {

WorkImage makeWorkImage(const cv::Mat& rgb, const FaceDetection& face, bool mirrored) {
  WorkImage w;
  const float side = std::max(face.size().x(), face.size().y());
  w.scale = std::min(2.0f, kWorkFacePx / std::max(side, 1.0f));
  // Enough for the re-crop (~1.05 landmark boxes), jitter and the jaw search around the face;
  // the work copy's resize is the largest cost on a 12-megapixel photo.
  const float margin = 0.6f * side;
  cv::Rect roi(
      cv::Point(int(std::floor(face.min.x() - margin)), int(std::floor(face.min.y() - margin))),
      cv::Point(int(std::ceil(face.max.x() + margin)), int(std::ceil(face.max.y() + margin))));
  roi &= cv::Rect(0, 0, rgb.cols, rgb.rows);
  if (roi.empty()) roi = cv::Rect(0, 0, rgb.cols, rgb.rows);
  w.origin = cv::Point2f(float(roi.x), float(roi.y));
  const cv::Size size(std::max(1, int(std::lround(roi.width * w.scale))),
                      std::max(1, int(std::lround(roi.height * w.scale))));
  resizeDown(rgb(roi), w.rgb, size);
  w.scale = float(size.width) / float(roi.width);
  if (mirrored) cv::flip(w.rgb, w.rgb_mirrored, 1);
  return w;
}

namespace {

using Pts = std::vector<cv::Point2f>;

cv::Point2f mean(const Pts& p, int from, int to) {
  cv::Point2f m(0, 0);
  for (int i = from; i <= to; ++i) m += p[size_t(i)];
  return m * (1.0f / float(to - from + 1));
}

// The layout of a face, upright within the +-60 degrees of roll a front photo may have: the
// eyes' midpoint above the nose tip above the mouth above the chin, the subject's right eye on
// the image's left. Returns the reason it fails, or nullptr.
const char* layoutProblem(const Pts& p) {
  const cv::Point2f eye_r = mean(p, 36, 41), eye_l = mean(p, 42, 47);
  const cv::Point2f eyes = 0.5f * (eye_r + eye_l), nose = p[30], mouth = mean(p, 48, 59),
                    chin = p[8];
  cv::Point2f across = eye_l - eye_r;
  const float len = std::hypot(across.x, across.y);
  if (len < 1e-3f) return "collapsed landmarks";
  across *= 1.0f / len;
  if (across.x < 0.5f) return "eyes not side by side";
  const cv::Point2f down(-across.y, across.x);
  const float e = eyes.dot(down), n = nose.dot(down), m = mouth.dot(down), c = chin.dot(down);
  if (!(e < n && n < m && m < c)) return "eyes, nose, mouth and chin out of order";
  return nullptr;
}

}  // namespace

void confirmFace(const FitSquare& fit, const cv::Mat& rgb, const FaceConfirmOptions& o,
                 float crop_scale, FaceCandidate& cand) {
  const FaceDetection& d = cand.detection;
  const WorkImage w = makeWorkImage(rgb, d, false);
  const cv::Point2f c0 = w.toWork(cv::Point2f(d.center().x(), d.center().y()));
  const float s0 = crop_scale * std::max(d.size().x(), d.size().y()) * w.scale;
  const Pts p0 = fit(w.rgb, c0, s0);
  cand.first_crop_points.clear();
  for (const cv::Point2f& p : p0) {
    const cv::Point2f q = w.toImage(p);
    cand.first_crop_points.emplace_back(q.x, q.y);
  }
  // The net's crop placed from its own first answer, as the landmark stage places it.
  const cv::Rect2f bb = cv::boundingRect(p0);
  const cv::Point2f c1(bb.x + 0.5f * bb.width, bb.y + 0.5f * bb.height);
  const float s1 = std::max(8.0f, 1.05f * std::max(bb.width, bb.height));
  const Pts p1 = fit(w.rgb, c1, s1);
  // One diagonal shift tests both axes for the price of one run of the net.
  const float step = o.shift * s1;
  const Pts pk = fit(w.rgb, c1 + cv::Point2f(step, step) * float(M_SQRT1_2), s1);
  float moved = 0;
  for (size_t i = 0; i < pk.size(); ++i) moved += float(cv::norm(pk[i] - p1[i]));
  cand.drift = moved / float(pk.size()) / step;
  cand.eye_distance = float(cv::norm(p1[36] - p1[45])) / s1;
  cand.confirmed = false;
  if (const char* why = layoutProblem(p1))
    cand.rejected = why;
  else if (cand.eye_distance < o.min_eye_distance || cand.eye_distance > o.max_eye_distance)
    cand.rejected = "eye distance out of range";
  else if (cand.drift > o.max_drift)
    cand.rejected = "landmarks follow the crop, not the image";
  else
    cand.confirmed = true;
}

float noseOffset(const FaceDetection& d) {
  if (!d.has_keypoints) return 0.0f;
  const auto& k = d.keypoints;  // eyes 0, 1; nose tip 2; mouth 3; tragions 4, 5
  const float ears = std::abs(k[5].x() - k[4].x());
  return (k[2].x() - 0.5f * (k[4].x() + k[5].x())) / std::max(1.0f, ears);
}

void chooseFace(const FrontLandmarksOptions& o, int width, int height, FaceSearch& s) {
  std::vector<int> faces;
  const Vec2f centre(0.5f * float(width), 0.5f * float(height));
  const float half_diagonal = 0.5f * std::hypot(float(width), float(height));
  for (size_t i = 0; i < s.candidates.size(); ++i) {
    FaceCandidate& c = s.candidates[i];
    if (!c.confirmed) continue;
    const float d = std::min(1.0f, (c.detection.center() - centre).norm() / half_diagonal);
    const float k = 1.0f - o.centrality_weight * d;
    c.prominence = c.detection.area() * k * k;
    faces.push_back(int(i));
  }
  s.main = -1;
  if (faces.empty()) {
    s.status = makeError(ErrorCode::kNoFace, "no face found in the front photo");
    return;
  }
  std::stable_sort(faces.begin(), faces.end(), [&](int a, int b) {
    return s.candidates[size_t(a)].prominence > s.candidates[size_t(b)].prominence;
  });
  const FaceCandidate& top = s.candidates[size_t(faces[0])];
  const std::string n = std::to_string(faces.size());
  if (faces.size() > 1 && !o.pick_largest_face) {
    if (s.candidates[size_t(faces[1])].prominence >= o.comparable_face_area * top.prominence) {
      s.status = makeError(
          ErrorCode::kMultipleFaces,
          n + " faces of comparable size; crop the photo to one person or pick the largest face");
      return;
    }
    if (top.detection.size().x() < o.min_face_fraction * float(std::min(width, height))) {
      s.status =
          makeError(ErrorCode::kMultipleFaces,
                    n + " small faces and none is the subject; crop the photo to one person");
      return;
    }
  }
  const float box_w = top.detection.size().x();
  if (box_w < float(o.min_face_px)) {
    s.status = makeError(ErrorCode::kFaceTooSmall,
                         "face is " + std::to_string(int(box_w)) + " px wide, below the " +
                             std::to_string(o.min_face_px) + " px minimum");
    return;
  }
  s.main = faces[0];
  s.status = Status::success();
}

}  // namespace internal
}  // namespace ph

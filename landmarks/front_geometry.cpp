#include "landmarks/internal/front_geometry.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "landmarks/internal/front_resize.h"

namespace ph {
namespace {

float clamp01(float x) { return std::clamp(x, 0.0f, 1.0f); }
cv::Point2f cvp(const Vec2f& v) { return cv::Point2f(v.x(), v.y()); }

// photohead's template head's own iBUG points (mm; `landmarks_bench template-ibug` prints them,
// front_landmarks_test checks them against loadTemplateHead()), in a camera-like frame: x
// towards the subject's left (image right), y down, z away from the camera. Only rigid points:
// the jaw outline slides over the face as the head turns, the brows and lips move with
// expression. Posing the template itself makes a template render at camera pitch 0 read as
// pitch 0; the generic mean face used before read -12 to -50 deg on face-api's demo photos.
struct ModelPoint {
  int ibug;
  float x, y, z;
};
constexpr ModelPoint kTemplateFace[] = {
    {27, 0.0f, -0.2f, -85.8f},  {28, 0.0f, 11.8f, -89.5f},   {29, 0.0f, 23.9f, -97.6f},
    {30, 0.0f, 35.9f, -104.1f}, {31, -14.3f, 42.3f, -88.2f}, {33, 0.0f, 50.5f, -93.8f},
    {35, 14.3f, 42.3f, -88.2f}, {36, -41.2f, 1.8f, -66.9f},  {39, -19.1f, 3.2f, -73.2f},
    {42, 19.1f, 3.2f, -73.2f},  {45, 41.2f, 1.8f, -66.9f},   {48, -22.3f, 67.6f, -78.7f},
    {51, 0.0f, 57.9f, -98.0f},  {54, 22.3f, 67.6f, -78.7f},  {57, 0.0f, 72.9f, -94.1f},
    {8, 0.0f, 103.6f, -81.3f},
};

}  // namespace

HeadPose estimateHeadPose(const std::vector<Vec2f>& pts, int width, int height) {
  assert(pts.size() == 68);
  std::vector<cv::Point3f> model;
  std::vector<cv::Point2f> image;
  for (const auto& m : kTemplateFace) {
    model.emplace_back(m.x, m.y, m.z);
    image.push_back(cvp(pts[size_t(m.ibug)]));
  }
  const double f = std::max(width, height);
  const cv::Matx33d k(f, 0, 0.5 * width, 0, f, 0.5 * height, 0, 0, 1);
  // Start in front of the camera at the distance the eye spacing implies, facing it.
  const cv::Point2f a = cvp(pts[36]), b = cvp(pts[45]);
  const double iod = std::max(1.0, cv::norm(a - b));
  constexpr double kIodMm = 82.4;  // the template's outer eye corners
  cv::Vec3d rvec(0, 0, 0);
  const cv::Point2f mid = 0.5f * (a + b);
  cv::Vec3d tvec((mid.x - 0.5 * width) * kIodMm / iod, (mid.y - 0.5 * height) * kIodMm / iod,
                 f * kIodMm / iod + 70.0);  // the model origin lies ~70 mm behind the eyes
  cv::solvePnP(model, image, k, cv::noArray(), rvec, tvec, true, cv::SOLVEPNP_ITERATIVE);
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  // The face's forward direction (towards the camera) and its rightward axis, in camera space.
  const cv::Vec3d fwd(-r(0, 2), -r(1, 2), -r(2, 2));
  const cv::Vec3d right(r(0, 0), r(1, 0), r(2, 0));
  HeadPose pose;
  constexpr double kDeg = 180.0 / M_PI;
  pose.yaw_deg = float(std::atan2(fwd[0], -fwd[2]) * kDeg);
  pose.pitch_deg = float(std::atan2(-fwd[1], std::hypot(fwd[0], fwd[2])) * kDeg);
  pose.roll_deg = float(std::atan2(right[1], right[0]) * kDeg);
  return pose;
}

namespace internal {

std::vector<PoseModelPoint> poseModel() {
  std::vector<PoseModelPoint> out;
  for (const auto& m : kTemplateFace) out.push_back({m.ibug, Vec3f(m.x, m.y, m.z)});
  return out;
}

Vec2f findPupil(const cv::Mat& gray, const std::vector<Vec2f>& eye, float* confidence) {
  Vec2f centre = Vec2f::Zero();
  for (const Vec2f& p : eye) centre += p;
  centre /= float(eye.size());
  *confidence = 0.3f;
  const float width = (eye[0] - eye[3]).norm();
  if (width < 4) return centre;
  // Resample the eye so it is 48 px wide, whatever the photo's resolution.
  const float s = 48.0f / width;
  std::vector<cv::Point2f> poly;
  cv::Rect2f bb = cv::boundingRect(std::vector<cv::Point2f>{cvp(eye[0]), cvp(eye[1]), cvp(eye[2]),
                                                            cvp(eye[3]), cvp(eye[4]), cvp(eye[5])});
  const float pad = 0.1f * width;
  const cv::Point2f org(bb.x - pad, bb.y - pad);
  const cv::Size size(int(std::ceil((bb.width + 2 * pad) * s)),
                      int(std::ceil((bb.height + 2 * pad) * s)));
  if (size.width < 4 || size.height < 4) return centre;
  cv::Matx23f m(1 / s, 0, org.x + 0.5f / s - 0.5f, 0, 1 / s, org.y + 0.5f / s - 0.5f);
  cv::Mat patch;
  cv::warpAffine(gray, patch, m, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REPLICATE);
  cv::GaussianBlur(patch, patch, cv::Size(), 1.5);
  cv::Mat mask = cv::Mat::zeros(size, CV_8U);
  std::vector<cv::Point> ipoly;
  for (const Vec2f& p : eye)
    ipoly.emplace_back(int(std::lround((p.x() - org.x) * s)),
                       int(std::lround((p.y() - org.y) * s)));
  cv::fillConvexPoly(mask, ipoly, cv::Scalar(255));
  std::vector<uint8_t> values;
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      if (mask.at<uint8_t>(y, x)) values.push_back(patch.at<uint8_t>(y, x));
  if (values.size() < 20) return centre;
  std::sort(values.begin(), values.end());
  // The iris is the darkest ~quarter of the visible eye; weight pixels by how far below that
  // level they are.
  const float thr = values[values.size() / 4];
  const float median = values[values.size() / 2];
  double sw = 0, sx = 0, sy = 0;
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      if (!mask.at<uint8_t>(y, x)) continue;
      const float w = std::max(0.0f, thr - float(patch.at<uint8_t>(y, x)) + 1.0f);
      sw += w;
      sx += w * (x + 0.5);
      sy += w * (y + 0.5);
    }
  if (sw <= 0) return centre;
  const Vec2f p(org.x + float(sx / sw) / s, org.y + float(sy / sw) / s);
  // Contrast between iris and the rest of the eye decides how much to trust the blob.
  *confidence = clamp01((median - values[values.size() / 10]) / 40.0f);
  return p;
}

Landmarks2D fdpFromIbug(const cv::Mat& rgb, const std::vector<Vec2f>& pts,
                        const std::vector<float>& conf, bool find_pupils) {
  Landmarks2D out;
  auto direct = [&](int g, int i, int ib) {
    out.push_back(Landmark2D{fdpId(g, i), pts[ib], conf[ib]});
  };
  auto mid = [&](int g, int i, int a, int b) {
    out.push_back(Landmark2D{fdpId(g, i), 0.5f * (pts[a] + pts[b]), std::min(conf[a], conf[b])});
  };
  // "Left"/"right" are the subject's: the subject's left is the image's right (ibug 9..16,
  // 22..26, 42..47, 54).
  direct(2, 1, 8);   // bottom of the chin
  direct(2, 2, 62);  // inner upper lip, middle
  direct(2, 3, 66);  // inner lower lip, middle
  direct(2, 4, 64);  // inner lip, left corner
  direct(2, 5, 60);  // inner lip, right corner
  direct(2, 6, 63);  // inner upper lip, between middle and left corner
  direct(2, 7, 61);
  direct(2, 8, 65);  // inner lower lip, between middle and left corner
  direct(2, 9, 67);
  direct(2, 11, 10);  // chin, left corner
  direct(2, 12, 6);   // chin, right corner
  direct(2, 13, 13);  // jaw bone, left corner
  direct(2, 14, 3);   // jaw bone, right corner
  mid(3, 1, 43, 44);  // upper eyelid middle, left
  mid(3, 2, 37, 38);
  mid(3, 3, 46, 47);  // lower eyelid middle, left
  mid(3, 4, 40, 41);
  direct(3, 7, 45);   // left eye, outer corner
  direct(3, 8, 39);   // right eye, inner corner
  direct(3, 11, 42);  // left eye, inner corner
  direct(3, 12, 36);  // right eye, outer corner
  direct(4, 1, 22);   // left brow, inner corner
  direct(4, 2, 21);
  direct(4, 3, 24);  // left brow, highest point
  direct(4, 4, 19);
  direct(4, 5, 26);  // left brow, outer corner
  direct(4, 6, 17);
  direct(8, 1, 51);  // outer upper lip, middle
  direct(8, 2, 57);  // outer lower lip, middle
  direct(8, 3, 54);  // outer lip, left corner
  direct(8, 4, 48);
  mid(8, 5, 52, 53);  // outer upper lip, between middle and left corner
  mid(8, 6, 49, 50);
  mid(8, 7, 55, 56);  // outer lower lip, between middle and left corner
  mid(8, 8, 58, 59);
  direct(8, 9, 50);   // upper lip peak, right
  direct(8, 10, 52);  // upper lip peak, left
  direct(9, 1, 35);   // left nostril border
  direct(9, 2, 31);
  direct(9, 3, 30);  // nose tip
  // Gray copy of the eye region only (the photo may have 12 megapixels).
  cv::Mat gray;
  Vec2f gray_origin = Vec2f::Zero();
  if (find_pupils) {
    std::vector<cv::Point2f> eyes_pts;
    for (int i = 36; i < 48; ++i) eyes_pts.push_back(cvp(pts[i]));
    const cv::Rect2f bb = cv::boundingRect(eyes_pts);
    const float pad = 0.3f * bb.width + 4;
    const cv::Rect roi = cv::Rect(cv::Point(int(bb.x - pad), int(bb.y - pad)),
                                  cv::Point(int(bb.br().x + pad), int(bb.br().y + pad))) &
                         cv::Rect(0, 0, rgb.cols, rgb.rows);
    if (roi.area() > 0) {
      cv::cvtColor(rgb(roi), gray, cv::COLOR_RGB2GRAY);
      gray_origin = Vec2f(float(roi.x), float(roi.y));
    } else {
      find_pupils = false;
    }
  }
  const int eyes[2][2] = {{5, 42}, {6, 36}};  // fdp 3.5 = left pupil (ibug 42..47)
  for (const auto& e : eyes) {
    std::vector<Vec2f> eye(pts.begin() + e[1], pts.begin() + e[1] + 6);
    float c = 0.3f;
    Vec2f p = Vec2f::Zero();
    if (find_pupils) {
      for (Vec2f& q : eye) q -= gray_origin;
      p = findPupil(gray, eye, &c) + gray_origin;
    } else {
      for (const Vec2f& q : eye) p += q / 6.0f;
    }
    float eye_conf = 1.0f;
    for (int k = 0; k < 6; ++k) eye_conf = std::min(eye_conf, conf[size_t(e[1] + k)]);
    out.push_back(Landmark2D{fdpId(3, e[0]), p, std::min(c, eye_conf)});
  }
  return out;
}

// Gaussian width (pixels) of the face's strongest edges: for an edge of contrast C blurred by
// a Gaussian of width s the steepest slope is C / (s sqrt(2 pi)), so s follows from the slope
// and the contrast across the edge. Median over the strongest 2% of gradients in the mask (the
// eyes, brows, lips and the face's outline); 0 when there are too few.
static float edgeWidth(const cv::Mat& gray, const cv::Mat& mask) {
  cv::Mat g, gx, gy, mag;
  gray.convertTo(g, CV_32F);
  cv::Sobel(g, gx, CV_32F, 1, 0, 3, 1.0 / 8);
  cv::Sobel(g, gy, CV_32F, 0, 1, 3, 1.0 / 8);
  cv::magnitude(gx, gy, mag);
  std::vector<float> m;
  for (int y = 2; y < mag.rows - 2; ++y)
    for (int x = 2; x < mag.cols - 2; ++x)
      if (mask.at<uint8_t>(y, x)) m.push_back(mag.at<float>(y, x));
  if (m.size() < 500) return 0.0f;
  const size_t k = m.size() - m.size() / 50;
  std::nth_element(m.begin(), m.begin() + long(k), m.end());
  const float threshold = std::max(m[k], 4.0f);
  const auto at = [&](float x, float y) {
    const int x0 = std::clamp(int(std::floor(x)), 0, g.cols - 2);
    const int y0 = std::clamp(int(std::floor(y)), 0, g.rows - 2);
    const float fx = std::clamp(x - float(x0), 0.0f, 1.0f),
                fy = std::clamp(y - float(y0), 0.0f, 1.0f);
    return (1 - fy) * ((1 - fx) * g.at<float>(y0, x0) + fx * g.at<float>(y0, x0 + 1)) +
           fy * ((1 - fx) * g.at<float>(y0 + 1, x0) + fx * g.at<float>(y0 + 1, x0 + 1));
  };
  std::vector<float> widths;
  constexpr float kSqrt2Pi = 2.5066283f;
  for (int y = 2; y < mag.rows - 2; ++y)
    for (int x = 2; x < mag.cols - 2; ++x) {
      const float s = mag.at<float>(y, x);
      if (!mask.at<uint8_t>(y, x) || s < threshold) continue;
      // Only the edge's steepest point along its own gradient.
      const float dx = gx.at<float>(y, x) / s, dy = gy.at<float>(y, x) / s;
      const auto magAt = [&](float px, float py) {
        const int xi = std::clamp(int(std::lround(px)), 0, mag.cols - 1);
        const int yi = std::clamp(int(std::lround(py)), 0, mag.rows - 1);
        return mag.at<float>(yi, xi);
      };
      if (magAt(x + dx, y + dy) > s || magAt(x - dx, y - dy) > s) continue;
      // Contrast: the extremes within 5 px across the edge.
      float lo = 1e9f, hi = -1e9f;
      for (float t = -5.0f; t <= 5.0f; t += 0.5f) {
        const float v = at(x + t * dx, y + t * dy);
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      widths.push_back((hi - lo) / (s * kSqrt2Pi));
    }
  if (widths.size() < 20) return 0.0f;
  std::nth_element(widths.begin(), widths.begin() + long(widths.size() / 2), widths.end());
  return widths[widths.size() / 2];
}

FaceQuality faceQuality(const cv::Mat& rgb, const std::vector<Vec2f>& pts, const HeadPose& pose,
                        int min_face_px) {
  FaceQuality q;
  q.face_width_px = (pts[0] - pts[16]).norm();
  std::vector<cv::Point2f> hull_in;
  for (const Vec2f& p : pts) hull_in.push_back(cvp(p));
  std::vector<cv::Point2f> hull;
  cv::convexHull(hull_in, hull);
  cv::Rect roi = cv::boundingRect(hull) & cv::Rect(0, 0, rgb.cols, rgb.rows);
  if (roi.width > 4 && roi.height > 4) {
    // Normalise to a 256 px wide face so sharpness does not depend on resolution.
    const double s = 256.0 / roi.width;
    cv::Mat face, gray, lap;
    resizeDown(rgb(roi), face,
               cv::Size(std::max(1, int(std::lround(roi.width * s))),
                        std::max(1, int(std::lround(roi.height * s)))));
    cv::cvtColor(face, gray, cv::COLOR_RGB2GRAY);
    cv::Mat mask = cv::Mat::zeros(gray.size(), CV_8U);
    std::vector<cv::Point> poly;
    for (const auto& h : hull) poly.emplace_back(int((h.x - roi.x) * s), int((h.y - roi.y) * s));
    cv::fillConvexPoly(mask, poly, cv::Scalar(255));
    cv::Laplacian(gray, lap, CV_32F);
    cv::Scalar mean, sd;
    cv::meanStdDev(lap, mean, sd, mask);
    q.sharpness = float(sd[0] * sd[0]);
    q.edge_width_px = edgeWidth(gray, mask);
    q.mean_luma = float(cv::mean(gray, mask)[0] / 255.0);
    cv::Mat clipped = ((gray <= 4) | (gray >= 251)) & mask;
    q.clipped_fraction =
        float(cv::countNonZero(clipped)) / float(std::max(1, cv::countNonZero(mask)));
  }
  // Heuristic scales: a 256 px wide face is plenty for the texture; edges of the Gaussian width
  // of a pixel (a crisp, antialiased edge) or less on that face are sharp, 2 px are soft; mid-
  // grey skin with no clipping is ideal exposure. The Laplacian's variance is not the blur: it
  // measures texture, and smooth skin in a sharp photo scored as blurred (0.4..0.6).
  q.size_score = clamp01((q.face_width_px - float(min_face_px)) / (256.0f - float(min_face_px)));
  q.blur_score = q.edge_width_px > 0 ? clamp01((2.0f - q.edge_width_px) / (2.0f - 1.0f)) : 0.0f;
  q.exposure_score = clamp01(1.0f - std::max(0.0f, std::abs(q.mean_luma - 0.5f) - 0.15f) / 0.3f) *
                     clamp01(1.0f - 4.0f * q.clipped_fraction);
  const float worst =
      std::max({std::abs(pose.yaw_deg), std::abs(pose.pitch_deg), std::abs(pose.roll_deg)});
  q.pose_score = clamp01(1.0f - std::max(0.0f, worst - 5.0f) / 40.0f);
  q.overall = std::min({q.size_score, q.blur_score, q.exposure_score, q.pose_score});
  return q;
}

}  // namespace internal
}  // namespace ph

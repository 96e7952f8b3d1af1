// bench/run convention: where photohead's front landmark net puts each iBUG point on real
// faces, against dlib's 68-point shape predictor (Kazemi & Sullivan 2014, trained on iBUG
// 300-W, Debian's libdlib-data) on the same faces. The real faces are those of
// tests/landmarks/real_photos.json that are not marked hard and are at least 60 px wide.
// Each face is cropped to 3.2 face widths around its box and scaled up to a 220 px face; the
// net's 68 points are aligned to dlib's by a similarity on iBUG 17..67 and the difference is
// expressed in mm at a 63 mm eye distance (image x right, y down). Mirror pairs are averaged
// (the net's output is mirror-averaged, so its convention is symmetric). The points whose
// mean offset is at least 1 mm and 3 standard errors become ModelFitOptions'
// front_anchor_offset_m (model X and Y, metres at the shape model's eye distance); the jaw
// (iBUG 0..16) is left out: its points slide along the occluding contour instead.
// Per-point lines go to stderr; the last line is one JSON object.
#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "head/shape_model.h"
#include "head/template_head.h"
#include "landmarks/front_landmarks.h"
#include "tests/landmarks/real_photos.h"

namespace ph {
namespace {

namespace rp = real_photos;
using Pts = Eigen::Matrix<float, 68, 2>;
constexpr float kMinFacePx = 60, kCropWidths = 3.2f, kFacePx = 220;
constexpr float kMinOffsetMm = 1.0f, kMinStandardErrors = 3.0f;

struct Face {
  Pts net, reference;  // image pixels of the crop
};

// `src` moved onto `dst` by the least-squares similarity over iBUG 17..67.
Pts alignOnto(const Pts& src, const Pts& dst) {
  const Eigen::Matrix3f t =
      Eigen::umeyama(src.bottomRows<51>().transpose(), dst.bottomRows<51>().transpose(), true);
  return ((t.topLeftCorner<2, 2>() * src.transpose()).colwise() + t.topRightCorner<2, 1>())
      .transpose();
}

float eyeDistance(const Pts& p) {
  return (p.middleRows<6>(36).colwise().mean() - p.middleRows<6>(42).colwise().mean()).norm();
}

// The crop of `face` in `photo`, scaled so that the face is kFacePx wide (never down).
Image cropFace(Image& photo, const rp::Box& face) {
  const Vec2f c = face.center();
  const float r = 0.5f * kCropWidths * face.width();
  const cv::Rect want(int(c.x() - r), int(c.y() - r), int(2 * r), int(2 * r));
  const cv::Rect rect = want & cv::Rect(0, 0, photo.width, photo.height);
  const float s = std::max(1.0f, kFacePx / face.width());
  Image out(int(std::lround(rect.width * s)), int(std::lround(rect.height * s)), 3);
  cv::resize(rp::view(photo)(rect), rp::view(out), cv::Size(out.width, out.height), 0, 0,
             cv::INTER_CUBIC);
  return out;
}

// dlib's points for the face whose centre is nearest `near`; false when dlib finds none there.
bool referencePoints(Image& crop, const Eigen::RowVector2f& near, float eye_px,
                     dlib::frontal_face_detector& detector, const dlib::shape_predictor& sp,
                     Pts* out) {
  const cv::Mat rgb = rp::view(crop);
  dlib::cv_image<dlib::rgb_pixel> img(rgb);
  float best = 0.5f * eye_px;
  bool found = false;
  for (const dlib::rectangle& box : detector(img)) {
    const dlib::full_object_detection shape = sp(img, box);
    Pts p;
    for (int k = 0; k < 68; ++k) p.row(k) << float(shape.part(k).x()), float(shape.part(k).y());
    const float d = (p.colwise().mean() - near).norm();
    if (d < best) best = d, *out = p, found = true;
  }
  return found;
}

int run() {
  dlib::shape_predictor sp;
  try {
    dlib::deserialize("/usr/share/dlib/shape_predictor_68_face_landmarks.dat") >> sp;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dlib's shape predictor (libdlib-data) is missing: %s\n", e.what());
    return 2;
  }
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  FrontLandmarksOptions options;
  options.pick_largest_face = true;
  auto landmarker = FrontLandmarker::load(options);
  if (!landmarker) return std::fprintf(stderr, "%s\n", landmarker.error().toString().c_str()), 2;
  std::vector<Face> faces;
  int tried = 0;
  for (const rp::Entry& e : rp::load()) {
    Image photo = rp::photo(e);
    if (photo.empty()) continue;
    for (size_t f = 0; f < e.faces.size(); ++f) {
      if (e.faces[f].hard || e.faces[f].box.width() < kMinFacePx) continue;
      ++tried;
      Image crop = cropFace(photo, e.faces[f].box);
      auto lm = landmarker->run(crop);
      if (!lm) continue;
      Face face;
      for (int k = 0; k < 68; ++k) face.net.row(k) = lm->ibug[size_t(k)].position.transpose();
      if (referencePoints(crop, face.net.colwise().mean(), eyeDistance(face.net), detector, sp,
                          &face.reference))
        faces.push_back(std::move(face));
    }
  }
  if (faces.size() < 10) return std::fprintf(stderr, "only %zu faces\n", faces.size()), 2;
  // Offsets per face, mm at a 63 mm eye distance, mirror pairs averaged.
  std::vector<Pts> offsets;
  for (const Face& f : faces) {
    const Pts d =
        (alignOnto(f.net, f.reference) - f.reference) * (63.0f / eyeDistance(f.reference));
    Pts s;
    for (int i = 0; i < 68; ++i) {
      const int m = ibugMirror(i);
      s.row(i) << 0.5f * (d(i, 0) - d(m, 0)), 0.5f * (d(i, 1) + d(m, 1));
    }
    offsets.push_back(s);
  }
  Pts mean = Pts::Zero(), var = Pts::Zero();
  for (const Pts& o : offsets) mean += o / float(offsets.size());
  for (const Pts& o : offsets) var += (o - mean).cwiseAbs2() / float(offsets.size() - 1);
  const Pts se = (var / float(offsets.size())).cwiseSqrt();
  // The shape model's eye distance turns the 63 mm unit into model metres.
  auto tmpl = loadTemplateHead();
  auto model = loadShapeModel();
  if (!tmpl || !model) return std::fprintf(stderr, "template or shape model missing\n"), 2;
  Mesh neutral = tmpl->mesh;
  neutral.setPositions(model->neutral);
  Pts anchors;
  for (int k = 0; k < 68; ++k)
    anchors.row(k) = tmpl->ibug[size_t(k)].point.position(neutral).head<2>().transpose();
  const float metres_per_unit = eyeDistance(anchors) / 63.0f;  // the anchors are in metres
  const auto rounded = [](float m) { return std::round(m * 1e5f) / 1e5f; };  // 0.01 mm
  nlohmann::json per_point = nlohmann::json::object(), anchor_offsets = nlohmann::json::array();
  for (int i = 17; i < 68; ++i) {
    const float mag = mean.row(i).norm(), err = std::max(1e-6f, se.row(i).norm());
    const bool kept = mag >= kMinOffsetMm && mag >= kMinStandardErrors * err;
    std::fprintf(stderr, "%s ibug.%-2d x %+5.2f y %+5.2f mm (se %.2f %.2f)\n", kept ? "*" : " ", i,
                 mean(i, 0), mean(i, 1), se(i, 0), se(i, 1));
    per_point["ibug." + std::to_string(i)] = {mean(i, 0), mean(i, 1), se(i, 0), se(i, 1)};
    // Image y points down, model Y up.
    if (kept)
      anchor_offsets.push_back(
          {"ibug." + std::to_string(i),
           {rounded(mean(i, 0) * metres_per_unit), rounded(-mean(i, 1) * metres_per_unit)}});
  }
  std::fprintf(stderr, "%zu of %d faces measured by both\n", faces.size(), tried);
  const nlohmann::json out = {{"convention_faces", faces.size()},
                              {"convention_faces_tried", tried},
                              {"convention_offsets_mm", per_point},
                              {"front_anchor_offset_m", anchor_offsets}};
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

}  // namespace
}  // namespace ph

int main() { return ph::run(); }

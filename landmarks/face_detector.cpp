#include "landmarks/face_detector.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "core/assets.h"
#include "landmarks/internal/cv_image.h"
#include "landmarks/internal/front_resize.h"

namespace ph {

Status FaceDetectorOptions::check() const {
  if (method != "auto" && method != "blazeface" && method != "cascade")
    return makeError(ErrorCode::kInvalidArgument,
                     "face detector method must be auto, blazeface or cascade");
  if (!(score_threshold > 0 && score_threshold < 1))
    return makeError(ErrorCode::kInvalidArgument,
                     "face detector score_threshold must be in (0, 1)");
  if (!(nms_overlap > 0 && nms_overlap < 1))
    return makeError(ErrorCode::kInvalidArgument, "face detector nms_overlap must be in (0, 1)");
  if (cascade_max_side < 64)
    return makeError(ErrorCode::kInvalidArgument, "cascade_max_side must be >= 64");
  if (!(tile_fraction >= 0.2f && tile_fraction <= 1.0f))
    return makeError(ErrorCode::kInvalidArgument,
                     "face detector tile_fraction must be in [0.2, 1]");
  if (!(fallback_score_threshold > 0 && fallback_score_threshold < 1))
    return makeError(ErrorCode::kInvalidArgument,
                     "face detector fallback_score_threshold must be in (0, 1)");
  return {};
}

namespace {

struct BlazeModel {
  cv::dnn::Net net;
  int size = 0;  // square input side
  std::string name;
};

constexpr float kFrontModelMinFace = 0.25f;  // box side / longer image side
constexpr float kBackModelMaxFace = 0.6f;

float sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

// Intersection over the smaller box: the two models' boxes for one face differ in size, and
// two real faces rarely cover half of each other.
float overlap(const FaceDetection& a, const FaceDetection& b) {
  const Vec2f lo = a.min.cwiseMax(b.min), hi = a.max.cwiseMin(b.max);
  const Vec2f d = (hi - lo).cwiseMax(0.0f);
  return d.x() * d.y() / std::max(1e-6f, std::min(a.area(), b.area()));
}

// MediaPipe-style weighted NMS: overlapping boxes are averaged by score, which steadies the box
// more than keeping only the best anchor.
std::vector<FaceDetection> weightedNms(std::vector<FaceDetection> dets, float threshold) {
  std::sort(dets.begin(), dets.end(),
            [](const auto& a, const auto& b) { return a.score > b.score; });
  std::vector<FaceDetection> out;
  std::vector<bool> used(dets.size(), false);
  for (size_t i = 0; i < dets.size(); ++i) {
    if (used[i]) continue;
    FaceDetection acc = dets[i];
    Vec2f mn = Vec2f::Zero(), mx = Vec2f::Zero();
    std::array<Vec2f, 6> kp{};
    kp.fill(Vec2f::Zero());
    float wsum = 0;
    for (size_t j = i; j < dets.size(); ++j) {
      if (used[j] || overlap(dets[i], dets[j]) < threshold) continue;
      used[j] = true;
      const float w = dets[j].score;
      mn += w * dets[j].min;
      mx += w * dets[j].max;
      for (int k = 0; k < 6; ++k) kp[k] += w * dets[j].keypoints[k];
      wsum += w;
    }
    acc.min = mn / wsum;
    acc.max = mx / wsum;
    for (int k = 0; k < 6; ++k) acc.keypoints[k] = kp[k] / wsum;
    out.push_back(acc);
  }
  return out;
}

// The photo letterboxed (centred, black bars) into a square model input.
struct Letterbox {
  cv::Mat square;
  float scale = 1.0f;    // input pixels per image pixel
  float ox = 0, oy = 0;  // input position of the image's top-left corner
};

Letterbox letterbox(const cv::Mat& rgb, int size) {
  Letterbox l;
  l.scale = float(size) / float(std::max(rgb.cols, rgb.rows));
  const int w = std::max(1, int(std::lround(rgb.cols * l.scale))),
            h = std::max(1, int(std::lround(rgb.rows * l.scale)));
  cv::Mat resized;
  internal::resizeDown(rgb, resized, cv::Size(w, h));
  l.square = cv::Mat(size, size, CV_8UC3, cv::Scalar::all(0));
  const int ox = (size - w) / 2, oy = (size - h) / 2;
  resized.copyTo(l.square(cv::Rect(ox, oy, w, h)));
  l.ox = float(ox);
  l.oy = float(oy);
  return l;
}

// Halves a letterbox (the 128 model's input from the 256 one's: one pass over the photo).
Letterbox halve(const Letterbox& l) {
  Letterbox h;
  cv::resize(l.square, h.square, cv::Size(l.square.cols / 2, l.square.rows / 2), 0, 0,
             cv::INTER_AREA);
  h.scale = 0.5f * l.scale;
  h.ox = 0.5f * l.ox;
  h.oy = 0.5f * l.oy;
  return h;
}

// Runs one BlazeFace model on its letterboxed input.
std::vector<FaceDetection> runBlaze(BlazeModel& m, const Letterbox& lb, float threshold) {
  const cv::Mat& square = lb.square;
  const float scale = lb.scale, ox = lb.ox, oy = lb.oy;
  // MediaPipe's face detectors take RGB in [-1, 1]; the ONNX export keeps TF's NHWC input.
  cv::Mat input;
  square.convertTo(input, CV_32FC3, 2.0 / 255.0, -1.0);
  const int shape[4] = {1, m.size, m.size, 3};
  cv::Mat blob(4, shape, CV_32F, input.ptr<float>());
  m.net.setInput(blob);
  std::vector<cv::Mat> outs;
  std::vector<std::string> names = m.net.getUnconnectedOutLayersNames();
  m.net.forward(outs, names);

  // Two heads: a 16x16 grid with 2 anchors and an 8x8 grid with 6 anchors (896 in all), each
  // with a score tensor (#anchors) and a regressor tensor (#anchors by 16: box centre offset,
  // box size, six key points, in input pixels relative to the anchor centre).
  struct Head {
    const float* scores = nullptr;
    const float* boxes = nullptr;
    int cells = 0, anchors = 0;
  } heads[2];
  for (const cv::Mat& o : outs) {
    const size_t n = o.total();
    Head& hd = (n == 512 || n == 512 * 16) ? heads[0] : heads[1];
    if (n == 512 || n == 384)
      hd.scores = o.ptr<float>();
    else if (n == 512 * 16 || n == 384 * 16)
      hd.boxes = o.ptr<float>();
  }
  heads[0].cells = 16;
  heads[0].anchors = 2;
  heads[1].cells = 8;
  heads[1].anchors = 6;

  std::vector<FaceDetection> dets;
  for (const Head& hd : heads) {
    if (!hd.scores || !hd.boxes) continue;
    for (int cy = 0; cy < hd.cells; ++cy)
      for (int cx = 0; cx < hd.cells; ++cx)
        for (int a = 0; a < hd.anchors; ++a) {
          const int idx = (cy * hd.cells + cx) * hd.anchors + a;
          const float score = sigmoid(hd.scores[idx]);
          if (score < threshold) continue;
          const float* b = hd.boxes + size_t(idx) * 16;
          const Vec2f anchor((cx + 0.5f) / hd.cells * m.size, (cy + 0.5f) / hd.cells * m.size);
          auto toImage = [&](float x, float y) {
            return Vec2f((anchor.x() + x - ox) / scale, (anchor.y() + y - oy) / scale);
          };
          FaceDetection d;
          d.score = score;
          const Vec2f c = toImage(b[0], b[1]);
          const Vec2f half(0.5f * b[2] / scale, 0.5f * b[3] / scale);
          d.min = c - half;
          d.max = c + half;
          for (int k = 0; k < 6; ++k) d.keypoints[k] = toImage(b[4 + 2 * k], b[5 + 2 * k]);
          d.has_keypoints = true;
          d.detector = m.name;
          dets.push_back(d);
        }
  }
  return dets;
}

std::vector<FaceDetection> runCascade(cv::CascadeClassifier& cascade, const cv::Mat& gray,
                                      float to_image, const std::string& name, bool flip = false) {
  cv::Mat g = gray;
  if (flip) cv::flip(gray, g, 1);
  std::vector<cv::Rect> rects;
  std::vector<int> levels;
  std::vector<double> weights;
  cascade.detectMultiScale(g, rects, levels, weights, 1.1, 4, 0, cv::Size(24, 24), cv::Size(),
                           true);
  std::vector<FaceDetection> out;
  for (size_t i = 0; i < rects.size(); ++i) {
    cv::Rect r = rects[i];
    if (flip) r.x = g.cols - r.x - r.width;
    FaceDetection d;
    d.min = Vec2f(r.x, r.y) * to_image;
    d.max = Vec2f(r.x + r.width, r.y + r.height) * to_image;
    // Level weights are unbounded stage sums; squash them into (0, 1) for a comparable score.
    d.score = i < weights.size() ? float(1.0 / (1.0 + std::exp(-weights[i]))) : 0.5f;
    d.detector = name;
    out.push_back(d);
  }
  return out;
}

}  // namespace

// The Haar cascades are fallbacks that most photos never need; parsing their XML costs ~30 ms,
// so each is parsed on first use. load() still checks that the files are installed.
class LazyCascade {
 public:
  void setPath(std::string path) { path_ = std::move(path); }
  bool configured() const { return !path_.empty(); }
  // nullptr when not configured or when the file does not parse.
  cv::CascadeClassifier* get() {
    if (path_.empty()) return nullptr;
    std::call_once(once_, [&] { loaded_ = cascade_.load(path_); });
    return loaded_ ? &cascade_ : nullptr;
  }

 private:
  std::string path_;
  std::once_flag once_;
  bool loaded_ = false;
  cv::CascadeClassifier cascade_;
};

struct FaceDetector::Impl {
  std::vector<BlazeModel> blaze;
  LazyCascade frontal, profile;
};

Expected<FaceDetector> FaceDetector::load(const FaceDetectorOptions& options) {
  PH_RETURN_IF_ERROR(options.check());
  auto impl = std::make_shared<Impl>();
  if (options.method != "cascade") {
    const std::pair<const char*, const char*> models[] = {
        {"models/blazeface/face_detection_front_128x128_barracuda.onnx", "blazeface_front"},
        {"models/blazeface/face_detection_back_256x256_barracuda.onnx", "blazeface_back"}};
    for (const auto& [path, name] : models) {
      auto file = findAsset(path);
      if (!file) return file.error();
      BlazeModel m;
      try {
        m.net = cv::dnn::readNetFromONNX(file->string());
      } catch (const cv::Exception& e) {
        return makeError(ErrorCode::kAssetCorrupt, file->string() + ": " + e.what());
      }
      m.net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
      m.size = std::string(name) == "blazeface_front" ? 128 : 256;
      m.name = name;
      impl->blaze.push_back(std::move(m));
    }
  }
  if (options.method != "blazeface") {
    auto f = findAsset("models/haarcascades/haarcascade_frontalface_alt2.xml");
    if (!f) return f.error();
    impl->frontal.setPath(f->string());
  }
  auto p = findAsset("models/haarcascades/haarcascade_profileface.xml");
  if (!p) return p.error();
  impl->profile.setPath(p->string());
  FaceDetector d;
  d.impl_ = std::move(impl);
  d.options_ = options;
  return d;
}

std::vector<FaceDetection> FaceDetector::detect(const Image& image) {
  if (impl_->blaze.empty()) return detectCascade(image);
  const cv::Mat rgb = internal::toRgbMat(image);
  std::vector<FaceDetection> all;
  const float side = float(std::max(image.width, image.height));
  const Letterbox lb256 = letterbox(rgb, 256);
  const Letterbox lb128 = halve(lb256);
  for (BlazeModel& m : impl_->blaze) {
    for (const FaceDetection& d :
         runBlaze(m, m.size == 128 ? lb128 : lb256, options_.score_threshold)) {
      // Each model is reliable only for its range of face sizes: the 128 "front" model for
      // close-ups (it reports distant faces with inflated boxes), the 256 "back" model for
      // faces up to about half the frame.
      const float rel = std::max(d.size().x(), d.size().y()) / side;
      if (m.size == 128 ? rel < kFrontModelMinFace : rel > kBackModelMaxFace) continue;
      all.push_back(d);
    }
  }
  return weightedNms(std::move(all), options_.nms_overlap);
}

namespace {

// Tile origins along one axis: n tiles of `tile` pixels spread evenly over `length`, adjacent
// ones overlapping by at least half a tile.
std::vector<int> tileOrigins(int length, int tile) {
  if (tile >= length) return {0};
  const int n = int(std::ceil(double(length - tile) / (0.5 * tile))) + 1;
  std::vector<int> out(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    out[size_t(i)] = int(std::lround(double(length - tile) * i / (n - 1)));
  return out;
}

// Greyscale or washed-out photos: BlazeFace was trained on colour photos and scores grey faces
// low; equalising the luma's histogram restores the contrast it expects.
bool lowColour(const cv::Mat& rgb) {
  cv::Mat small;
  cv::resize(rgb, small, cv::Size(64, 64), 0, 0, cv::INTER_AREA);
  double chroma = 0;
  for (int y = 0; y < small.rows; ++y)
    for (int x = 0; x < small.cols; ++x) {
      const cv::Vec3b p = small.at<cv::Vec3b>(y, x);
      chroma += std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]});
    }
  return chroma / double(small.total()) < 8.0;  // mean max-min channel spread, 0..255
}

}  // namespace

std::vector<FaceDetection> FaceDetector::detectSmallFaces(const Image& image) {
  BlazeModel* back = nullptr;
  for (BlazeModel& m : impl_->blaze)
    if (m.size == 256) back = &m;
  if (!back || !options_.tiles) return {};
  const cv::Mat rgb = internal::toRgbMat(image);
  std::vector<cv::Mat> inputs{rgb};
  if (lowColour(rgb)) {
    cv::Mat gray, eq;
    cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
    cv::equalizeHist(gray, eq);
    cv::cvtColor(eq, inputs.emplace_back(), cv::COLOR_GRAY2RGB);
  }
  const int tile =
      std::max(64, int(std::lround(options_.tile_fraction * std::min(image.width, image.height))));
  std::vector<FaceDetection> all;
  for (const cv::Mat& in : inputs)
    for (int y0 : tileOrigins(image.height, std::min(tile, image.height)))
      for (int x0 : tileOrigins(image.width, std::min(tile, image.width))) {
        const cv::Rect r(x0, y0, std::min(tile, image.width), std::min(tile, image.height));
        for (FaceDetection d :
             runBlaze(*back, letterbox(in(r), 256), options_.fallback_score_threshold)) {
          // A face cut by the tile's edge gives a clipped box; the tile next to it holds the
          // whole face (half a tile of overlap).
          const float rel = std::max(d.size().x(), d.size().y()) / float(tile);
          if (rel > kBackModelMaxFace) continue;
          const Vec2f o(static_cast<float>(x0), static_cast<float>(y0));
          d.min += o;
          d.max += o;
          for (Vec2f& k : d.keypoints) k += o;
          d.detector = "blazeface_tiles";
          all.push_back(d);
        }
      }
  return weightedNms(std::move(all), options_.nms_overlap);
}

std::vector<FaceDetection> FaceDetector::detectCascade(const Image& image) {
  cv::CascadeClassifier* frontal = impl_->frontal.get();
  if (!frontal) return {};
  float to_image = 1.0f;
  cv::Mat gray = internal::toGrayMat(image, options_.cascade_max_side, &to_image);
  cv::equalizeHist(gray, gray);
  std::vector<FaceDetection> faces = runCascade(*frontal, gray, to_image, "haar_frontal");
  std::sort(faces.begin(), faces.end(),
            [](const auto& a, const auto& b) { return a.score > b.score; });
  return faces;
}

std::vector<FaceDetection> FaceDetector::detectProfileFaces(const Image& image) {
  float to_image = 1.0f;
  cv::Mat gray = internal::toGrayMat(image, options_.cascade_max_side, &to_image);
  cv::equalizeHist(gray, gray);
  // The cascade knows one facing direction; the mirrored image finds the other.
  cv::CascadeClassifier* profile = impl_->profile.get();
  if (!profile) return {};
  auto faces = runCascade(*profile, gray, to_image, "haar_profile");
  auto flipped = runCascade(*profile, gray, to_image, "haar_profile", true);
  faces.insert(faces.end(), flipped.begin(), flipped.end());
  return faces;
}

}  // namespace ph

// Equivalence of photohead's FaceLandmark68Net with @vladmandic/face-api run in Node, on the
// same 112x112 crops: random noise (exercises every weight) and faces from face-api's demo
// photos, cropped around BlazeFace's boxes.
#include "landmarks/landmark68_net.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "core/image.h"
#include "landmarks/face_detector.h"
#include "landmarks/internal/cv_image.h"
#include "landmarks/internal/facemark_face_api.h"
#include "tests/landmarks/reference_runner.h"

namespace ph {
namespace {

double meanError(const Landmark68Net::Points& pts, const std::vector<float>& ref) {
  double err = 0;
  for (int k = 0; k < 68; ++k) err += (pts[k] - Vec2f(ref[2 * k], ref[2 * k + 1])).norm();
  return err / 68;
}

TEST(Landmark68Net, MatchesFaceApiInNodeOnRandomCrops) {
  auto net = Landmark68Net::load();
  ASSERT_TRUE(net.ok()) << net.error().toString();
  std::mt19937 rng(7);
  std::vector<std::vector<uint8_t>> crops(3, std::vector<uint8_t>(112 * 112 * 3));
  for (auto& c : crops)
    for (auto& b : c) b = uint8_t(rng() & 0xff);
  std::string why;
  auto ref = testing::runFaceApiReference(PHOTOHEAD_SOURCE_DIR, PHOTOHEAD_NPM_DIR, crops, &why);
  if (ref.empty()) GTEST_SKIP() << why;
  for (size_t i = 0; i < crops.size(); ++i)
    EXPECT_LT(meanError(net->predict(crops[i].data()), ref[i]), 0.05) << i;
  // Different inputs give different answers (the comparison is not between constants).
  EXPECT_GT(meanError(net->predict(crops[0].data()), ref[1]), 0.05);
}

TEST(Landmark68Net, MatchesFaceApiInNodeOnDemoPhotoFaces) {
  const std::filesystem::path demo =
      std::filesystem::path(PHOTOHEAD_NPM_DIR) / "node_modules/@vladmandic/face-api/demo";
  if (!std::filesystem::exists(demo / "sample1.jpg"))
    GTEST_SKIP() << "face-api demo photos missing";
  auto net = Landmark68Net::load();
  ASSERT_TRUE(net.ok()) << net.error().toString();
  auto det = FaceDetector::load();
  ASSERT_TRUE(det.ok()) << det.error().toString();
  std::vector<std::vector<uint8_t>> crops;
  for (int i = 1; i <= 6; ++i) {
    auto img = readImage(demo / ("sample" + std::to_string(i) + ".jpg"));
    ASSERT_TRUE(img.ok()) << img.error().toString();
    const auto faces = det->detect(*img);
    ASSERT_FALSE(faces.empty()) << "sample" << i;
    const cv::Mat rgb = internal::toRgbMat(*img);
    for (size_t f = 0; f < std::min<size_t>(2, faces.size()); ++f) {
      const float side = std::max(faces[f].size().x(), faces[f].size().y());
      cv::Mat crop = internal::cropSquare(
          rgb, cv::Point2f(faces[f].center().x(), faces[f].center().y()), side, 112);
      crops.emplace_back(crop.data, crop.data + crop.total() * 3);
    }
  }
  std::string why;
  auto ref = testing::runFaceApiReference(PHOTOHEAD_SOURCE_DIR, PHOTOHEAD_NPM_DIR, crops, &why);
  if (ref.empty()) GTEST_SKIP() << why;
  double total = 0;
  for (size_t i = 0; i < crops.size(); ++i) {
    const double e = meanError(net->predict(crops[i].data()), ref[i]);
    EXPECT_LT(e, 0.5) << "crop " << i;
    total += e;
  }
  std::printf("demo faces: %zu crops, mean |C++ - face-api| = %.5f px at 112 px\n", crops.size(),
              total / crops.size());
}

TEST(Landmark68Net, MissingManifestIsAssetMissing) {
  auto net = Landmark68Net::loadFrom("/nonexistent/manifest.json");
  EXPECT_EQ(net.code(), ErrorCode::kAssetMissing);
}

}  // namespace
}  // namespace ph

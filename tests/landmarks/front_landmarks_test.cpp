// The front pipeline on the committed renders of tests/landmarks/data (made by
// `landmarks_bench make-test-images` from the template head; front_landmarks.json holds the
// renderer's ground truth for front.jpg).
#include "landmarks/front_landmarks.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/image.h"

namespace ph {
namespace {

const std::string kData = std::string(PHOTOHEAD_SOURCE_DIR) + "/tests/landmarks/data/";

Image load(const std::string& name) {
  auto img = readImage(kData + name);
  EXPECT_TRUE(img.ok()) << name << ": " << (img.ok() ? "" : img.error().toString());
  return img.ok() ? std::move(*img) : Image();
}

// One landmarker for the whole suite: loading the models costs more than running them. It is
// never destroyed: OpenCV's DNN statics may be gone by the time static destructors run.
FrontLandmarker& landmarker() {
  static FrontLandmarker* l = [] {
    auto r = FrontLandmarker::load();
    EXPECT_TRUE(r.ok()) << r.error().toString();
    return new FrontLandmarker(std::move(*r));
  }();
  return *l;
}

TEST(IbugMirror, IsAnInvolutionWithTheKnownPairs) {
  for (int i = 0; i < 68; ++i) EXPECT_EQ(ibugMirror(ibugMirror(i)), i) << i;
  EXPECT_EQ(ibugMirror(0), 16);
  EXPECT_EQ(ibugMirror(8), 8);
  EXPECT_EQ(ibugMirror(17), 26);
  EXPECT_EQ(ibugMirror(31), 35);
  EXPECT_EQ(ibugMirror(36), 45);
  EXPECT_EQ(ibugMirror(40), 47);
  EXPECT_EQ(ibugMirror(48), 54);
  EXPECT_EQ(ibugMirror(55), 59);
  EXPECT_EQ(ibugMirror(60), 64);
  EXPECT_EQ(ibugMirror(65), 67);
  EXPECT_EQ(ibugMirror(66), 66);
}

TEST(FrontLandmarksOptions, RejectsOutOfRangeValues) {
  FrontLandmarksOptions o;
  EXPECT_TRUE(o.check().ok());
  o.jitter_crops = -1;
  EXPECT_EQ(o.check().code(), ErrorCode::kInvalidArgument);
  o = {};
  o.detector.method = "magic";
  EXPECT_EQ(o.check().code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(FrontLandmarker::load(o).code(), ErrorCode::kInvalidArgument);
}

TEST(FrontLandmarksOptions, MissingLbfModelIsAssetMissing) {
  FrontLandmarksOptions o;
  o.facemark_lbf_model = "/nonexistent/lbfmodel.yaml";
  EXPECT_EQ(FrontLandmarker::load(o).code(), ErrorCode::kAssetMissing);
}

TEST(FrontLandmarks, SyntheticFrontMatchesGroundTruth) {
  const Image img = load("front.jpg");
  std::ifstream in(kData + "front_landmarks.json");
  const auto gt = nlohmann::json::parse(in);
  auto r = landmarker().run(img);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  EXPECT_EQ(r->faces_found, 1);
  ASSERT_EQ(r->ibug.size(), 68u);
  auto g = [&](int i) {
    return Vec2f(gt[ibugId(i)][0].get<float>(), gt[ibugId(i)][1].get<float>());
  };
  const float iod = (g(36) - g(45)).norm();
  double nme = 0, inner = 0;
  int n = 0, n_inner = 0;
  for (int i = 0; i < 68; ++i) {
    EXPECT_EQ(r->ibug[i].id, ibugId(i));
    EXPECT_GT(r->ibug[i].confidence, 0.0f);
    EXPECT_LE(r->ibug[i].confidence, 1.0f);
    if (!gt.contains(ibugId(i))) continue;  // the renderer lists visible points only
    const double e = (r->ibug[i].position - g(i)).norm() / iod;
    nme += e, ++n;
    if (i >= 17) inner += e, ++n_inner;
  }
  ASSERT_GT(n, 60);
  nme /= n;
  inner /= n_inner;
  std::printf("front.jpg: NME %.4f (inner 51 points %.4f)\n", nme, inner);
  // Measured 0.131 / 0.097 at commit time: the template head's annotated brows and eye
  // corners sit ~0.1 inter-ocular inside where the net puts them, and the render's visible
  // chin outline lies ~0.25 below the net's jaw. These bounds catch regressions, not the goal.
  EXPECT_LT(nme, 0.16);
  EXPECT_LT(inner, 0.12);
  EXPECT_LT(std::abs(r->pose.yaw_deg), 8.0f);
  EXPECT_LT(std::abs(r->pose.roll_deg), 5.0f);
  // Derived FDP points: chin, nose tip, pupils inside their eye's corners.
  for (const char* id : {"fdp.2.1", "fdp.9.3", "fdp.3.5", "fdp.3.6", "fdp.3.7", "fdp.8.3"})
    EXPECT_NE(findLandmark(r->fdp, id), nullptr) << id;
  const auto* left = findLandmark(r->fdp, "fdp.3.5");
  const auto* right = findLandmark(r->fdp, "fdp.3.6");
  ASSERT_TRUE(left && right);
  EXPECT_GT(left->position.x(), r->ibug[42].position.x());
  EXPECT_LT(left->position.x(), r->ibug[45].position.x());
  EXPECT_GT(right->position.x(), r->ibug[36].position.x());
  EXPECT_LT(right->position.x(), r->ibug[39].position.x());
  EXPECT_GT(r->quality.overall, 0.0f);
  EXPECT_LE(r->quality.overall, 1.0f);
}

TEST(FrontLandmarks, MirroredPhotoGivesMirroredPointsAndPose) {
  const Image img = load("front.jpg");
  Image flipped = img;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      std::copy(img.pixel(x, y), img.pixel(x, y) + 3, flipped.pixel(img.width - 1 - x, y));
  auto a = landmarker().run(img);
  auto b = landmarker().run(flipped);
  ASSERT_TRUE(a.ok() && b.ok());
  const float iod = (a->ibug[36].position - a->ibug[45].position).norm();
  double err = 0;
  for (int i = 0; i < 68; ++i) {
    const Vec2f m = b->ibug[ibugMirror(i)].position;
    err += (a->ibug[i].position - Vec2f(float(img.width) - m.x(), m.y())).norm() / iod / 68;
  }
  EXPECT_LT(err, 0.02);
  EXPECT_NEAR(a->pose.yaw_deg, -b->pose.yaw_deg, 2.0f);
  EXPECT_NEAR(a->pose.roll_deg, -b->pose.roll_deg, 2.0f);
}

TEST(FrontLandmarks, HeadPoseOfGroundTruthPointsIsFrontal) {
  std::ifstream in(kData + "front_landmarks.json");
  const auto gt = nlohmann::json::parse(in);
  std::vector<Vec2f> pts;
  for (int i = 0; i < 68; ++i)  // hidden eyelid points are not used by the pose fit
    pts.push_back(gt.contains(ibugId(i))
                      ? Vec2f(gt[ibugId(i)][0].get<float>(), gt[ibugId(i)][1].get<float>())
                      : Vec2f::Zero());
  const HeadPose p = estimateHeadPose(pts, 360, 450);
  std::printf("pose of the true points: yaw %.1f pitch %.1f roll %.1f\n", p.yaw_deg, p.pitch_deg,
              p.roll_deg);
  EXPECT_LT(std::abs(p.yaw_deg), 5.0f);
  EXPECT_LT(std::abs(p.roll_deg), 3.0f);
  EXPECT_LT(std::abs(p.pitch_deg), 15.0f);
}

TEST(FrontLandmarksErrors, BackOfHeadIsNoFace) {
  EXPECT_EQ(landmarker().run(load("no_face.jpg")).code(), ErrorCode::kNoFace);
}

TEST(FrontLandmarksErrors, TwoPeopleAreMultipleFacesUnlessPickingTheLargest) {
  const Image img = load("two_faces.jpg");
  EXPECT_EQ(landmarker().run(img).code(), ErrorCode::kMultipleFaces);
  FrontLandmarksOptions o;
  o.pick_largest_face = true;
  auto r = detectFrontLandmarks(img, o);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  EXPECT_EQ(r->faces_found, 2);
  EXPECT_EQ(r->ibug.size(), 68u);
}

TEST(FrontLandmarksErrors, DistantFaceIsFaceTooSmall) {
  EXPECT_EQ(landmarker().run(load("small_face.jpg")).code(), ErrorCode::kFaceTooSmall);
}

TEST(FrontLandmarksErrors, ProfileAndTurnedHeadsAreWrongView) {
  EXPECT_EQ(landmarker().run(load("profile.jpg")).code(), ErrorCode::kWrongView);
  EXPECT_EQ(landmarker().run(load("turned.jpg")).code(), ErrorCode::kWrongView);
}

}  // namespace
}  // namespace ph

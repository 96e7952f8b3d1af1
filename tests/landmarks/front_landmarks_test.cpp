// The front pipeline on the committed renders of tests/landmarks/data (made by
// `landmarks_bench make-test-images` from the template head; front_landmarks.json holds the
// renderer's ground truth for front.jpg).
#include "landmarks/front_landmarks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/image.h"
#include "landmarks/internal/front_geometry.h"
#include "tests/landmarks/front_fixtures.h"
#ifdef PHOTOHEAD_HAVE_SYNTH
#include "head/template_head.h"
#include "synth/synth.h"
#endif

namespace ph {
namespace {

using front_fixtures::kData;
using front_fixtures::landmarker;
using front_fixtures::load;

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
  // Measured 0.115 / 0.088 (0.124 without the jaw snap): the template head's annotated brows and
  // eye corners sit ~0.1 inter-ocular inside where the net puts them, and the render's visible chin
  // outline lies ~0.25 below the net's jaw. These bounds catch regressions, not the goal.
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

// The blur score follows the width of the face's edges, so blurring the photo lowers it in
// step, and a sharp render with smooth skin is not called blurred (the Laplacian's variance,
// which measures texture, scored such faces 0.4..0.6).
TEST(FrontLandmarks, BlurScoreFollowsTheEdgeWidth) {
  const Image sharp = load("front.jpg");
  float last_width = 0, last_score = 2;
  for (const double sigma : {0.0, 1.0, 3.0}) {
    Image img = sharp;
    if (sigma > 0) {
      const cv::Mat src(sharp.height, sharp.width, CV_8UC3,
                        const_cast<uint8_t*>(sharp.pixels.data()));
      cv::Mat dst(img.height, img.width, CV_8UC3, img.pixels.data());
      cv::GaussianBlur(src, dst, cv::Size(), sigma);
    }
    auto r = landmarker().run(img);
    ASSERT_TRUE(r.ok()) << r.error().toString();
    const FaceQuality& q = r->quality;
    if (sigma == 0) {
      EXPECT_GT(q.blur_score, 0.7f) << q.edge_width_px;
    }
    if (sigma == 3) {
      EXPECT_LT(q.blur_score, 0.1f) << q.edge_width_px;
    }
    EXPECT_GT(q.edge_width_px, last_width) << sigma;
    EXPECT_LT(q.blur_score, last_score + 1e-6f) << sigma;
    last_width = q.edge_width_px;
    last_score = q.blur_score;
  }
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
  EXPECT_LT(std::abs(p.pitch_deg), 3.0f);  // the template itself: no generic-face bias
}

#ifdef PHOTOHEAD_HAVE_SYNTH
const TemplateHead* templateHead() {
  static const TemplateHead* t = [] {
    auto r = loadTemplateHead();
    return r.ok() ? new TemplateHead(std::move(*r)) : nullptr;
  }();
  return t;
}

TEST(HeadPose, ModelIsTheTemplatesOwnIbugPoints) {
  const TemplateHead* t = templateHead();
  if (!t) GTEST_SKIP() << "template head asset missing";
  const auto model = internal::poseModel();
  ASSERT_GE(model.size(), 10u);
  for (const auto& m : model) {
    const Vec3f p = 1000.0f * t->ibug[size_t(m.ibug)].point.position(t->mesh);
    EXPECT_LT((Vec3f(p.x(), -p.y(), -p.z()) - m.mm).norm(), 0.2f) << "ibug." << m.ibug;
  }
}

// Renders of the undeformed template at known camera yaw/pitch: the pose from the renderer's
// true points and from the detected points.
TEST(HeadPose, TemplateRendersAtKnownAnglesGiveThoseAngles) {
  const TemplateHead* t = templateHead();
  if (!t) GTEST_SKIP() << "template head asset missing";
  synth::DeformOptions d;
  d.num_bumps = 0;
  d.scale_sd = 0;
  auto head = synth::makeTemplateHead(*t, d);
  ASSERT_TRUE(head.ok()) << head.error().toString();
  const float angles[][2] = {{0, 0}, {20, 0}, {-20, 0}, {0, 12}, {0, -12}, {15, 10}};
  for (const auto& a : angles) {
    synth::PhotoOptions po;
    po.yaw_deg = a[0];
    po.pitch_deg = a[1];
    po.projection = Projection::kPinhole;
    po.width = 480;
    po.height = 600;
    po.head_offset = Vec2f(0, 0);  // on the optical axis: camera angles = head angles
    auto photo = synth::renderPhoto(*head, po);
    ASSERT_TRUE(photo.ok()) << photo.error().toString();
    // The renderer's yaw > 0 shows the person's left (nose to the image's left); its pitch > 0
    // looks from above (the head reads as chin down).
    const float want_yaw = -a[0], want_pitch = -a[1];
    // The pose of the true points (when the renderer lists all model points as visible): off
    // only by the assumed focal length (max side, ~35 mm equivalent, against the render's 85).
    std::vector<Vec2f> truth(68, Vec2f::Zero());
    bool all_visible = true;
    for (const auto& m : internal::poseModel()) {
      const auto* l = findLandmark(photo->landmarks, ibugId(m.ibug));
      all_visible = all_visible && l;
      if (l) truth[size_t(m.ibug)] = l->position;
    }
    HeadPose exact;
    if (all_visible) {
      exact = estimateHeadPose(truth, po.width, po.height);
      EXPECT_NEAR(exact.yaw_deg, want_yaw, 3.0f) << a[0] << "/" << a[1];
      EXPECT_NEAR(exact.pitch_deg, want_pitch, 3.0f) << a[0] << "/" << a[1];
      EXPECT_NEAR(exact.roll_deg, 0.0f, 1.0f) << a[0] << "/" << a[1];
    }
    auto r = landmarker().run(photo->image);
    ASSERT_TRUE(r.ok()) << r.error().toString();
    std::printf("camera yaw %+.0f pitch %+.0f: detected pose %+.1f %+.1f %+.1f", a[0], a[1],
                r->pose.yaw_deg, r->pose.pitch_deg, r->pose.roll_deg);
    if (all_visible)
      std::printf(", of the true points %+.1f %+.1f %+.1f", exact.yaw_deg, exact.pitch_deg,
                  exact.roll_deg);
    std::printf("\n");
    EXPECT_NEAR(r->pose.yaw_deg, want_yaw, 3.0f) << a[0] << "/" << a[1];
    EXPECT_NEAR(r->pose.roll_deg, 0.0f, 3.0f) << a[0] << "/" << a[1];
    // The net regresses towards frontal shapes: its pitch responds at ~0.55 of the true angle
    // (measured at +-12 degrees), so off-frontal pitch is checked for sign and rough size.
    if (a[1] == 0) {
      EXPECT_NEAR(r->pose.pitch_deg, want_pitch, 4.0f) << a[0] << "/" << a[1];
    } else {
      EXPECT_GT(r->pose.pitch_deg * want_pitch, 0.0f) << a[0] << "/" << a[1];
      EXPECT_NEAR(r->pose.pitch_deg, want_pitch, 7.0f) << a[0] << "/" << a[1];
    }
  }
}

// Mean distance of the estimate's jaw points 0..16 to the true jaw polyline, / inter-ocular.
double jawOutlineError(const FrontLandmarks& r, const Landmarks2D& truth) {
  std::vector<Vec2f> line;
  for (int i = 0; i <= 16; ++i)
    if (const auto* g = findLandmark(truth, ibugId(i))) line.push_back(g->position);
  const auto* a = findLandmark(truth, "ibug.36");
  const auto* b = findLandmark(truth, "ibug.45");
  if (line.size() < 2 || !a || !b) return 1e9;
  double sum = 0;
  for (int i = 0; i <= 16; ++i) {
    const Vec2f q = r.ibug[size_t(i)].position;
    float best = INFINITY;
    for (size_t k = 0; k + 1 < line.size(); ++k) {
      const Vec2f ab = line[k + 1] - line[k];
      const float t =
          std::clamp((q - line[k]).dot(ab) / std::max(1e-6f, ab.squaredNorm()), 0.0f, 1.0f);
      best = std::min(best, (line[k] + t * ab - q).norm());
    }
    sum += best;
  }
  return sum / 17.0 / (a->position - b->position).norm();
}

// The jaw snap against the net alone on template renders: it must bring the jaw towards the
// visible outline on a plain background, and must not pull it away where the outline is
// ambiguous (a background of the skin's own colour, hair strands).
TEST(JawSnap, HelpsOnClearOutlinesAndStaysPutOnAmbiguousOnes) {
  const TemplateHead* t = templateHead();
  if (!t) GTEST_SKIP() << "template head asset missing";
  FrontLandmarksOptions off;
  off.refine_jaw = false;
  auto plain = FrontLandmarker::load(off);
  ASSERT_TRUE(plain.ok());
  ASSERT_TRUE(landmarker().options().refine_jaw) << "the default snaps the jaw";
  for (int k = 0; k < 3; ++k) {
    synth::DeformOptions d;
    d.seed = uint64_t(40 + k);
    auto head = synth::makeTemplateHead(*t, d);
    ASSERT_TRUE(head.ok());
    synth::PhotoOptions po;
    po.seed = uint64_t(60 + k);
    po.projection = Projection::kPinhole;
    po.yaw_deg = float(k - 1) * 8.0f;
    auto photo = synth::renderPhoto(*head, po);
    ASSERT_TRUE(photo.ok());
    if (k == 1) {  // the background takes the mean colour of the face's lower half
      double sum[3] = {};
      int n = 0;
      const Vec2f c = findLandmark(photo->landmarks, "ibug.33")->position;
      for (int y = int(c.y()); y < int(c.y()) + 40; ++y)
        for (int x = int(c.x()) - 40; x < int(c.x()) + 40; ++x, ++n)
          for (int ch = 0; ch < 3; ++ch) sum[ch] += photo->image.pixel(x, y)[ch];
      po.background_color = Vec3f(float(sum[0] / n), float(sum[1] / n), float(sum[2] / n)) / 255;
    }
    if (k == 2) po.hair_strands = 400;
    photo = synth::renderPhoto(*head, po);
    ASSERT_TRUE(photo.ok());
    auto with = landmarker().run(photo->image);
    auto without = plain->run(photo->image);
    ASSERT_TRUE(with.ok() && without.ok());
    const double e_with = jawOutlineError(*with, photo->landmarks);
    const double e_without = jawOutlineError(*without, photo->landmarks);
    const float iod = (without->ibug[36].position - without->ibug[45].position).norm();
    double shift = 0, worst = 0;
    for (int i = 0; i <= 16; ++i) {
      const double s = (with->ibug[i].position - without->ibug[i].position).norm() / iod;
      shift += s / 17, worst = std::max(worst, s);
    }
    std::printf("render %d: jaw outline error %.4f -> %.4f, mean shift %.4f, max %.4f\n", k,
                e_without, e_with, shift, worst);
    EXPECT_LE(worst, off.jaw_max_shift + 1e-3);  // the cap holds
    if (k == 0) {
      EXPECT_LT(e_with, e_without);
    }
    EXPECT_LT(e_with, e_without + 0.005) << "render " << k;
  }
}
#endif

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

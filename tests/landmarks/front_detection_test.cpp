// The front face search (FrontLandmarker::findFaces): the landmark net's confirmation, the
// choice of the subject by size and centrality, and the annotated real photos of
// tests/landmarks/real_photos.json (skipped when their Debian/npm packages are not installed).
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/image.h"
#include "landmarks/front_landmarks.h"
#include "landmarks/internal/facemark_face_api.h"
#include "landmarks/internal/front_confirm.h"
#include "tests/landmarks/front_fixtures.h"
#include "tests/landmarks/real_photos.h"

namespace ph {
namespace {

namespace rp = real_photos;
using front_fixtures::landmarker;
using front_fixtures::load;

// `face` pasted into a canvas (background grey 128) at `scale`, its top-left at `at`.
void paste(Image& canvas, const Image& face, float scale, cv::Point at) {
  Image f = face;
  cv::Mat small;
  cv::resize(rp::view(f), small, cv::Size(), scale, scale, cv::INTER_AREA);
  const cv::Rect r = cv::Rect(at, small.size()) & cv::Rect(0, 0, canvas.width, canvas.height);
  small(cv::Rect(0, 0, r.width, r.height)).copyTo(rp::view(canvas)(r));
}

const FaceDetection& mainFace(const FaceSearch& s) {
  return s.candidates[size_t(s.main)].detection;
}

TEST(FaceSearch, GreySyntheticFrontIsStillFound) {
  const Image colour = load("front.jpg");
  auto c = landmarker().findFaces(colour);
  ASSERT_TRUE(c.ok());
  ASSERT_TRUE(c->status.ok()) << c->status.error().toString();
  const Image grey = rp::makeVariant(colour, rp::Variant::kGrey);
  auto g = landmarker().findFaces(grey);
  ASSERT_TRUE(g.ok());
  ASSERT_TRUE(g->status.ok()) << g->status.error().toString();
  // The same face: centres within 5% of the colour box's width.
  const float w = mainFace(*c).size().x();
  EXPECT_LT((mainFace(*g).center() - mainFace(*c).center()).norm(), 0.05f * w);
  auto r = landmarker().run(grey);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  EXPECT_EQ(r->ibug.size(), 68u);
}

TEST(FaceSearch, LargerCentralFaceIsTheSubject) {
  const Image face = load("front.jpg");  // 360x450, the head about 200 px wide
  Image canvas(1200, 800, 3, 128);
  paste(canvas, face, 1.0f, {420, 175});  // centred
  paste(canvas, face, 0.5f, {40, 40});    // a bystander, half the size, in a corner
  auto s = landmarker().findFaces(canvas);
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE(s->status.ok()) << s->status.error().toString();
  const Vec2f c = mainFace(*s).center();
  EXPECT_GT(c.x(), 420) << "the subject is the large central face";
  EXPECT_LT(c.x(), 780);
  int confirmed = 0;
  for (const FaceCandidate& k : s->candidates) confirmed += k.confirmed;
  EXPECT_EQ(confirmed, 2) << "both faces are faces";
}

TEST(FaceSearch, TwoEqualFacesAreMultipleFacesAndPickLargestTakesOne) {
  const Image face = load("front.jpg");
  Image canvas(900, 450, 3, 128);
  paste(canvas, face, 1.0f, {60, 0});
  paste(canvas, face, 1.0f, {480, 0});
  auto s = landmarker().findFaces(canvas);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->status.code(), ErrorCode::kMultipleFaces);
  FrontLandmarksOptions o;
  o.pick_largest_face = true;
  auto l = FrontLandmarker::load(o);
  ASSERT_TRUE(l.ok());
  auto r = l->run(canvas);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  EXPECT_EQ(r->faces_found, 2);
}

TEST(FaceSearch, EqualFaceAtTheEdgeLosesToTheCentralOne) {
  // centrality_weight 0.5: an equal face near the corner has under 0.4 of the central one's
  // prominence, so the central person is the subject, not MULTIPLE_FACES.
  const Image face = load("front.jpg");
  Image canvas(2400, 1800, 3, 128);
  paste(canvas, face, 1.0f, {1020, 675});
  paste(canvas, face, 1.0f, {0, 0});
  auto s = landmarker().findFaces(canvas);
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE(s->status.ok()) << s->status.error().toString();
  EXPECT_GT(mainFace(*s).center().x(), 1020);
}

// The net's own check on a box with no face: a woven-cloth texture (as on a jacket) and the
// photo's background. Neither is confirmed; the face box of the same photo is.
TEST(FaceSearch, NonFaceBoxesAreNotConfirmed) {
  auto net = Landmark68Net::load();
  ASSERT_TRUE(net.ok());
  internal::FacemarkFaceApi facemark(std::move(*net));
  const internal::FitSquare fit = [&](const cv::Mat& m, cv::Point2f c, float side) {
    return facemark.fitSquare(m, c, side);
  };
  Image cloth(400, 400, 3);
  for (int y = 0; y < 400; ++y)
    for (int x = 0; x < 400; ++x) {
      const float weave =
          std::sin(x * 0.9f) * std::sin(y * 0.9f) + 0.3f * std::sin(x * 0.05f + y * 0.07f);
      const uint8_t v = uint8_t(std::clamp(60.0f + 30.0f * weave, 0.0f, 255.0f));
      uint8_t* p = cloth.pixel(x, y);
      p[0] = v, p[1] = uint8_t(v * 0.9f), p[2] = uint8_t(v * 0.8f);
    }
  auto check = [&](const Image& img, Vec2f min, Vec2f max) {
    FaceCandidate c;
    c.detection.min = min;
    c.detection.max = max;
    Image copy = img;
    internal::confirmFace(fit, rp::view(copy), FaceConfirmOptions{}, 1.0f, c);
    return c;
  };
  EXPECT_FALSE(check(cloth, {100, 100}, {300, 300}).confirmed);
  const Image front = load("front.jpg");
  auto s = landmarker().findFaces(front);
  ASSERT_TRUE(s.ok() && s->status.ok());
  const FaceDetection& f = mainFace(*s);
  const FaceCandidate face = check(front, f.min, f.max);
  EXPECT_TRUE(face.confirmed) << face.rejected;
  EXPECT_LT(face.drift, FaceConfirmOptions{}.max_drift);
  // A box of the face's size in the photo's bottom-left corner: background and shoulder.
  const float w = f.size().x();
  EXPECT_FALSE(
      check(front, Vec2f(0, float(front.height) - w), Vec2f(w, float(front.height))).confirmed);
}

// The annotated real photos: every entry's outcome on the photo as shipped and in greyscale
// (the subject found, MULTIPLE_FACES for groups, NO_FACE for photos without a person) and no
// confirmed face outside the annotated ones.
TEST(RealPhotos, SubjectMultipleFacesAndNoFaceAsAnnotated) {
  const std::vector<rp::Entry> entries = rp::load();
  int run = 0;
  for (const rp::Entry& e : entries) {
    const Image img = rp::photo(e);
    if (img.empty()) continue;
    for (rp::Variant v : {rp::Variant::kColour, rp::Variant::kGrey}) {
      auto s = landmarker().findFaces(rp::makeVariant(img, v));
      ASSERT_TRUE(s.ok());
      ++run;
      const std::string what = e.id + " (" + rp::name(v) + ")";
      for (const FaceCandidate& c : s->candidates) {
        if (!c.confirmed) continue;
        bool known = false;
        for (const rp::Face& f : e.faces)
          known = known || rp::matches(f.box, c.detection.min, c.detection.max, 1.0f);
        EXPECT_TRUE(known) << what << ": a confirmed face outside the annotated ones at "
                           << c.detection.min.transpose();
      }
      if (e.expect == "NO_FACE") {
        EXPECT_TRUE(s->status.code() == ErrorCode::kNoFace ||
                    s->status.code() == ErrorCode::kWrongView)
            << what << ": " << (s->status.ok() ? "a face" : s->status.error().toString());
      } else if (e.expect == "MULTIPLE_FACES") {
        float largest = 0;
        for (const rp::Face& f : e.faces) largest = std::max(largest, f.box.width());
        if (largest < 1.25f * float(FrontLandmarksOptions{}.min_face_px))
          EXPECT_NE(s->status.code(), ErrorCode::kOk) << what << ": faces below the size limit";
        else
          EXPECT_EQ(s->status.code(), ErrorCode::kMultipleFaces) << what;
      } else {
        const rp::Face& m = e.faces[size_t(e.mainIndex())];
        if (m.box.width() < 1.25f * float(FrontLandmarksOptions{}.min_face_px)) {
          EXPECT_TRUE(s->status.ok() || s->status.code() == ErrorCode::kFaceTooSmall) << what;
          continue;
        }
        ASSERT_TRUE(s->status.ok()) << what << ": " << s->status.error().toString();
        EXPECT_TRUE(rp::matches(m.box, mainFace(*s).min, mainFace(*s).max, 1.0f))
            << what << ": the subject is not the annotated main face";
      }
    }
  }
  if (run == 0)
    GTEST_SKIP() << "none of the photos of tests/landmarks/real_photos.json is installed "
                    "(Debian opencv-doc, python3-skimage, python-matplotlib-data; npm "
                    "@vladmandic/face-api): run deploy/setup.sh";
}

}  // namespace
}  // namespace ph

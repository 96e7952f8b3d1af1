#include "services/internal/pipeline_stages.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ph::services_internal {
namespace {

// A head mask: an ellipse centred at (cx, cy) with half-axes (rx, ry), 255 inside.
Raster<uint8_t> ellipseMask(int w, int h, float cx, float cy, float rx, float ry) {
  Raster<uint8_t> m(w, h, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float dx = (x + 0.5f - cx) / rx, dy = (y + 0.5f - cy) / ry;
      if (dx * dx + dy * dy <= 1.0f) m.at(x, y) = 255;
    }
  return m;
}

TEST(FrontHeadTop, FindsTheTopOfAKnownHeadMask) {
  // Head ellipse from y = 20 (top) down; face box x 60..140, eyes at 100, chin at 160.
  const Raster<uint8_t> mask = ellipseMask(200, 240, 100.0f, 110.0f, 60.0f, 90.0f);
  const auto top = frontHeadTop(mask, 60.0f, 140.0f, 100.0f, 160.0f, HeadTopOptions{});
  ASSERT_TRUE(top.has_value());
  EXPECT_EQ(top->id, fdpId(11, 4));
  // The first row whose centre is inside: 110 - 90 = 20 -> row 20 (centre 20.5).
  EXPECT_NEAR(top->position.y(), 20.0f, 1.0f);
  EXPECT_NEAR(top->position.x(), 100.0f, 0.5f);  // the ellipse is symmetric about x = 100
  EXPECT_FLOAT_EQ(top->confidence, HeadTopOptions{}.confidence);
}

TEST(FrontHeadTop, NoneWhenCroppedOrImplausiblyLow) {
  HeadTopOptions o;
  // The head runs into the top edge.
  const Raster<uint8_t> cropped = ellipseMask(200, 240, 100.0f, 80.0f, 60.0f, 90.0f);
  EXPECT_FALSE(frontHeadTop(cropped, 60.0f, 140.0f, 100.0f, 160.0f, o).has_value());
  // The mask ends 10 px above the eyes, less than 0.6 of the 60 px eye-to-chin distance.
  const Raster<uint8_t> low = ellipseMask(200, 240, 100.0f, 180.0f, 60.0f, 90.0f);
  EXPECT_FALSE(frontHeadTop(low, 60.0f, 140.0f, 100.0f, 160.0f, o).has_value());
  // ... which the option allows when lowered.
  o.min_above_eyes = 0.1f;
  EXPECT_TRUE(frontHeadTop(low, 60.0f, 140.0f, 100.0f, 160.0f, o).has_value());
  // Eyes below the chin: no face frame.
  const Raster<uint8_t> mask = ellipseMask(200, 240, 100.0f, 110.0f, 60.0f, 90.0f);
  EXPECT_FALSE(frontHeadTop(mask, 60.0f, 140.0f, 160.0f, 100.0f, HeadTopOptions{}).has_value());
}

TEST(ScaledCamera, ScalesIntrinsicsOnly) {
  Camera c = Camera::orbitPinhole(30, 5, Vec3f(0, 0.1f, 0), 0.6f, 1500.0f, 3000, 4000);
  const Camera s = scaledCamera(c, 0.25f, 750, 1000);
  EXPECT_FLOAT_EQ(s.fx, 0.25f * c.fx);
  EXPECT_FLOAT_EQ(s.cy, 0.25f * c.cy);
  EXPECT_EQ(s.width, 750);
  EXPECT_TRUE(s.rotation.isApprox(c.rotation));
  // A point projects to the same place, scaled.
  const Vec3f p(0.02f, 0.05f, 0.08f);
  EXPECT_LT((s.project(p).head<2>() - 0.25f * c.project(p).head<2>()).norm(), 1e-3f);
}

// The fallback's rule: a face turned away admits any of the three profile errors; a greyscale
// photo in which the face search finds no face admits NO_HEAD (the skin-seeded stage had
// nothing to go by), unless it is blank; a frontal face, a colour photo or another error does
// not; nor does anything with the fallback off.
TEST(FrontOnlyFallback, AdmitsTurnedFacesUnreadableGreyscaleAndUnreadOutlinesOnly) {
  using R = FrontOnlyReason;
  const PipelineOptions o;
  const ImageTones grey{0.0f, 40.0f}, colour{30.0f, 40.0f}, blank{0.0f, 2.0f};
  for (ErrorCode e : {ErrorCode::kNoHead, ErrorCode::kHeadCropped, ErrorCode::kWrongView})
    EXPECT_EQ(frontOnlyReason(e, ErrorCode::kWrongView, colour, o), R::kTurnedFace);
  EXPECT_EQ(frontOnlyReason(ErrorCode::kNoHead, ErrorCode::kNoFace, grey, o), R::kGreyscale);
  EXPECT_EQ(frontOnlyReason(ErrorCode::kNoHead, ErrorCode::kNoFace, colour, o), R::kNone);
  EXPECT_EQ(frontOnlyReason(ErrorCode::kNoHead, ErrorCode::kNoFace, blank, o), R::kNone);
  // A region found but not read, with no face of any kind: clutter, not a second front photo.
  for (ErrorCode e : {ErrorCode::kHeadCropped, ErrorCode::kWrongView}) {
    EXPECT_EQ(frontOnlyReason(e, ErrorCode::kNoFace, grey, o), R::kUnreadProfile);
    EXPECT_EQ(frontOnlyReason(e, ErrorCode::kNoFace, colour, o), R::kUnreadProfile);
    EXPECT_EQ(frontOnlyReason(e, ErrorCode::kNoFace, blank, o), R::kNone);
    EXPECT_EQ(frontOnlyReason(e, ErrorCode::kOk, colour, o), R::kNone);
    EXPECT_EQ(frontOnlyReason(e, ErrorCode::kMultipleFaces, colour, o), R::kNone);
  }
  PipelineOptions read_only;
  read_only.front_only_on_unread_profile = false;
  EXPECT_EQ(frontOnlyReason(ErrorCode::kHeadCropped, ErrorCode::kNoFace, colour, read_only),
            R::kNone);
  EXPECT_EQ(frontOnlyReason(ErrorCode::kNoHead, ErrorCode::kNoFace, grey, read_only),
            R::kGreyscale);
  PipelineOptions colour_only;
  colour_only.front_only_on_greyscale = false;
  EXPECT_EQ(frontOnlyReason(ErrorCode::kNoHead, ErrorCode::kNoFace, grey, colour_only), R::kNone);
  EXPECT_EQ(frontOnlyReason(ErrorCode::kHeadCropped, ErrorCode::kNoFace, grey, colour_only),
            R::kUnreadProfile);
  EXPECT_EQ(frontOnlyReason(ErrorCode::kNoHead, ErrorCode::kWrongView, grey, colour_only),
            R::kTurnedFace);
  EXPECT_EQ(frontOnlyReason(ErrorCode::kNoHead, ErrorCode::kOk, grey, o), R::kNone);
  EXPECT_EQ(frontOnlyReason(ErrorCode::kNoHead, ErrorCode::kMultipleFaces, grey, o), R::kNone);
  EXPECT_EQ(frontOnlyReason(ErrorCode::kNotAnImage, ErrorCode::kWrongView, grey, o), R::kNone);
  PipelineOptions off;
  off.front_only_fallback = false;
  EXPECT_EQ(frontOnlyReason(ErrorCode::kNoHead, ErrorCode::kWrongView, grey, off), R::kNone);
  EXPECT_EQ(frontOnlyReason(ErrorCode::kNoHead, ErrorCode::kNoFace, grey, off), R::kNone);
  EXPECT_EQ(frontOnlyReason(ErrorCode::kWrongView, ErrorCode::kNoFace, colour, off), R::kNone);
}

}  // namespace
}  // namespace ph::services_internal

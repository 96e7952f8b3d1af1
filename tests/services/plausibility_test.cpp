// QA plausibility checks (services/internal/plausibility.h) against heads broken on purpose:
// each break must be flagged with its reason, the template head must pass, and a fit that fails
// is replaced by a conservative shape or fails with IMPLAUSIBLE_HEAD.
#include "services/internal/plausibility.h"

#include <gtest/gtest.h>

#include "head/shape_model.h"
#include "head/template_head.h"

namespace ph::services_internal {
namespace {

class PlausibilityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto head = loadTemplateHead();
    if (!head) {
      skip_ = head.error().toString();
      return;
    }
    head_ = new TemplateHead(std::move(*head));
    layout_ = new HeadLayout(headLayout(*head_));
  }
  static void TearDownTestSuite() {
    delete head_;
    delete layout_;
  }
  void SetUp() override {
    if (!skip_.empty()) GTEST_SKIP() << "template head not installed: " << skip_;
  }
  // The template with `move` applied to the vertices of `vertices`.
  static Mesh moved(const std::vector<int>& vertices, const Vec3f& move) {
    Mesh m = head_->mesh;
    auto x = m.positions();
    for (int v : vertices) x[size_t(v)] += move;
    return m;
  }
  static bool flagged(const PlausibilityCheck& c, const std::string& check) {
    for (const std::string& r : c.reasons)
      if (r.rfind(check + ":", 0) == 0) return true;
    return false;
  }

  static inline std::string skip_;
  static inline TemplateHead* head_ = nullptr;
  static inline HeadLayout* layout_ = nullptr;
};

TEST_F(PlausibilityTest, TemplateHeadPasses) {
  const PlausibilityCheck c = checkPlausibility(head_->mesh, *layout_, {});
  EXPECT_TRUE(c.ok) << c.figures.dump();
  EXPECT_TRUE(c.reasons.empty());
  // Its cranium lies inside the anthropometric ranges by a margin, not at their edge.
  const PlausibilityOptions o;
  const double length = c.figures["head_length_mm"], breadth = c.figures["head_breadth_mm"];
  EXPECT_GT(length, 1000 * o.min_head_length + 20);
  EXPECT_LT(length, 1000 * o.max_head_length - 20);
  EXPECT_GT(breadth, 1000 * o.min_head_breadth + 15);
  EXPECT_LT(breadth, 1000 * o.max_head_breadth - 15);
}

TEST_F(PlausibilityTest, ShapeModelPeoplePass) {
  auto model = loadShapeModel();
  if (!model) GTEST_SKIP() << model.error().toString();
  const HeadLayout layout = headLayout(*head_, &*model);
  Mesh m = head_->mesh;
  m.setPositions(model->neutral);
  const PlausibilityCheck mean = checkPlausibility(m, layout, {});
  EXPECT_TRUE(mean.ok) << mean.figures.dump();
  // People two standard deviations out along a fixed pattern of modes stay plausible.
  for (int person = 0; person < 4; ++person) {
    std::vector<float> w(size_t(model->num_identity));
    for (size_t k = 0; k < w.size(); ++k)
      w[k] = ((k * 7 + size_t(person) * 3) % 5 < 2 ? 2.0f : -1.0f) * (person % 2 ? 1.0f : -1.0f);
    m.setPositions(model->evaluate(w));
    const PlausibilityCheck c = checkPlausibility(m, layout, {});
    EXPECT_TRUE(c.ok) << "person " << person << ": " << c.figures.dump();
  }
}

// The face's departure from the reference ignores a similarity (pose and size are not shape)
// and reads a known offset along the normals.
TEST_F(PlausibilityTest, FaceDepartureIgnoresSimilarityAndReadsNormalOffsets) {
  const auto departure = [&](const Mesh& m) {
    return checkPlausibility(m, *layout_, {}).figures["face_departure_mm"].get<double>();
  };
  ASSERT_GT(layout_->face.size(), 1000u);
  EXPECT_LT(departure(head_->mesh), 1e-3);
  Mesh posed = head_->mesh;
  const Mat3f r = Eigen::AngleAxisf(0.2f, Vec3f(0.3f, 1, 0.1f).normalized()).toRotationMatrix();
  for (Vec3f& x : posed.positions()) x = 1.15f * (r * x) + Vec3f(0.02f, -0.05f, 0.3f);
  EXPECT_LT(departure(posed), 0.01);
  // Alternate face vertices 2 mm out and in: no similarity can take that back.
  Mesh bumpy = head_->mesh;
  auto x = bumpy.positions();
  for (size_t i = 0; i < layout_->face.size(); ++i)
    x[size_t(layout_->face[i])] += (i % 2 ? 0.002f : -0.002f) * layout_->face_normal[i];
  EXPECT_NEAR(departure(bumpy), 2.0, 0.1);
}

TEST_F(PlausibilityTest, EyeballOutOfItsSocketIsFlagged) {
  const std::vector<int> eye = head_->mesh.partVertices("eye_l");
  const PlausibilityCheck c = checkPlausibility(moved(eye, Vec3f(0, 0, 0.008f)), *layout_, {});
  EXPECT_FALSE(c.ok);
  EXPECT_TRUE(flagged(c, "eye_socket")) << c.figures.dump();
  // 2 mm stays inside the socket's tolerance.
  EXPECT_TRUE(checkPlausibility(moved(eye, Vec3f(0, 0, 0.002f)), *layout_, {}).ok);
}

TEST_F(PlausibilityTest, MouthOpenAtRestIsFlagged) {
  // The lower lip and everything below the mouth drop 12 mm: an open jaw.
  const float mouth_y = layout_->mouth_corner[0].position(head_->mesh).y();
  std::vector<int> below;
  const auto x = head_->mesh.positions();
  for (int v : head_->region("lips_lower")) below.push_back(v);
  for (int v : head_->region("jaw"))
    if (x[size_t(v)].y() < mouth_y) below.push_back(v);
  const PlausibilityCheck c = checkPlausibility(moved(below, Vec3f(0, -0.012f, 0)), *layout_, {});
  EXPECT_TRUE(flagged(c, "mouth_open")) << c.figures.dump();
}

TEST_F(PlausibilityTest, CraniumOutsideHumanProportionsIsFlagged) {
  for (const Vec3f& scale :
       {Vec3f(1, 1, 1.5f), Vec3f(1.5f, 1, 1), Vec3f(1, 1.6f, 1), Vec3f(1.4f, 1.4f, 1.4f)}) {
    Mesh m = head_->mesh;
    for (Vec3f& p : m.positions()) p = p.cwiseProduct(scale);
    const PlausibilityCheck c = checkPlausibility(m, *layout_, {});
    EXPECT_TRUE(flagged(c, "cranium")) << scale.transpose() << " " << c.figures.dump();
  }
}

TEST_F(PlausibilityTest, SelfIntersectingSkinIsFlagged) {
  EXPECT_EQ(countIntersectingFaces(head_->mesh, layout_->skin_faces),
            layout_->intersecting_faces_ref);
  // The scalp pushed down through the face and ears.
  const PlausibilityCheck c =
      checkPlausibility(moved(head_->region("scalp"), Vec3f(0, -0.08f, 0.01f)), *layout_, {});
  EXPECT_TRUE(flagged(c, "self_intersection")) << c.figures.dump();
}

TEST_F(PlausibilityTest, BrokenFitFallsBackToTheConservativeShapeOrFails) {
  FitResult fit;
  fit.mesh = moved(head_->mesh.partVertices("eye_r"), Vec3f(0, 0, 0.01f));
  fit.global_mesh = head_->mesh;
  auto c = keepPlausible(&fit, nullptr, {}, *layout_, {});
  ASSERT_TRUE(c.ok()) << c.error().toString();
  EXPECT_EQ(c->fallback, "global_fit");
  ASSERT_FALSE(c->fitted_reasons.empty());
  EXPECT_EQ(c->fitted_reasons[0].rfind("eye_socket:", 0), 0u);
  EXPECT_TRUE(checkPlausibility(fit.mesh, *layout_, {}).ok);  // the mesh was replaced

  PlausibilityOptions strict;
  strict.conservative_fallback = false;
  FitResult again;
  again.mesh = moved(head_->mesh.partVertices("eye_r"), Vec3f(0, 0, 0.01f));
  again.global_mesh = head_->mesh;
  EXPECT_EQ(keepPlausible(&again, nullptr, {}, *layout_, strict).code(),
            ErrorCode::kImplausibleHead);
  // Nothing plausible to fall back to: IMPLAUSIBLE_HEAD rather than a broken head.
  FitResult hopeless;
  hopeless.mesh = again.mesh;
  hopeless.global_mesh = again.mesh;
  EXPECT_EQ(keepPlausible(&hopeless, nullptr, {}, *layout_, {}).code(),
            ErrorCode::kImplausibleHead);
}

// The mean person's conservative fit replaces the whole fit, cameras and residuals included, so
// the texture and QA of the head as written use cameras fitted to that head.
TEST_F(PlausibilityTest, ConservativeFitReplacesTheCamerasToo) {
  const Mesh broken = moved(head_->mesh.partVertices("eye_r"), Vec3f(0, 0, 0.01f));
  FitResult conservative;
  conservative.mesh = head_->mesh;
  conservative.front_camera.translation = Vec3f(0.01f, 0.02f, 0.5f);
  conservative.landmark_rms_px[0] = 7.0f;
  int calls = 0;
  const ConservativeFit good = [&]() -> Expected<FitResult> {
    ++calls;
    return conservative;
  };
  FitResult fit;
  fit.mesh = broken;
  fit.global_mesh = broken;
  fit.landmark_rms_px[0] = 3.0f;
  auto c = keepPlausible(&fit, nullptr, good, *layout_, {});
  ASSERT_TRUE(c.ok()) << c.error().toString();
  EXPECT_EQ(c->fallback, "model_mean");
  EXPECT_EQ(calls, 1);
  EXPECT_TRUE(checkPlausibility(fit.mesh, *layout_, {}).ok);
  EXPECT_TRUE(fit.front_camera.translation.isApprox(conservative.front_camera.translation));
  EXPECT_EQ(fit.landmark_rms_px[0], 7.0f);

  // A plausible fit never calls it; a conservative fit that fails too leaves IMPLAUSIBLE_HEAD.
  FitResult fine;
  fine.mesh = head_->mesh;
  EXPECT_TRUE(keepPlausible(&fine, nullptr, good, *layout_, {}).ok());
  EXPECT_EQ(calls, 1);
  const ConservativeFit bad = [&]() -> Expected<FitResult> {
    FitResult r;
    r.mesh = broken;
    return r;
  };
  FitResult hopeless;
  hopeless.mesh = broken;
  hopeless.global_mesh = broken;
  EXPECT_EQ(keepPlausible(&hopeless, nullptr, bad, *layout_, {}).code(),
            ErrorCode::kImplausibleHead);
}

}  // namespace
}  // namespace ph::services_internal

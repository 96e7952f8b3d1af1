// End to end on synthetic photos of a deformed template head: the pipeline must produce a
// valid rigged GLB and a report, and reach each input error with its code.
#include "services/pipeline.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "gltf/gltf_scene.h"
#include "head/template_head.h"
#include "synth/synth.h"
#include "tests/gltf/validator.h"

namespace ph {
namespace {

namespace fs = std::filesystem;

class PipelineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto head = loadTemplateHead();
    if (!head) {
      skip_ = head.error().toString();
      return;
    }
    dir_ = fs::temp_directory_path() / ("ph_pipeline_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    synth::DeformOptions deform;
    deform.seed = 3;
    auto synth_head = synth::makeTemplateHead(*head, deform);
    ASSERT_TRUE(synth_head.ok()) << synth_head.error().toString();
    for (const auto& [yaw, stem] : {std::pair{0.0f, "front"}, std::pair{90.0f, "profile"}}) {
      synth::PhotoOptions po;
      po.yaw_deg = yaw;
      po.width = 600;
      po.height = 750;
      auto photo = synth::renderPhoto(*synth_head, po);
      ASSERT_TRUE(photo.ok());
      ASSERT_TRUE(synth::writePhoto(*photo, dir_, stem, "jpg", "template").ok());
    }
    // The same profile with the skin half as bright: to the texture, another person's photo.
    {
      synth::SynthHead darker = *synth_head;
      if (!darker.textures.empty())  // [0] is the skin's
        for (uint8_t& v : darker.textures.front().pixels) v = uint8_t(v / 2);
      for (Vec3f& c : darker.part_colors) c *= 0.5f;
      synth::PhotoOptions po;
      po.yaw_deg = 90.0f;
      po.width = 600;
      po.height = 750;
      auto photo = synth::renderPhoto(darker, po);
      ASSERT_TRUE(photo.ok());
      ASSERT_TRUE(synth::writePhoto(*photo, dir_, "profile_darker", "jpg", "template").ok());
    }
    {
      // The profile with the head run into the top edge: HEAD_CROPPED for the profile stage.
      synth::PhotoOptions po;
      po.yaw_deg = 90.0f;
      po.width = 600;
      po.height = 750;
      po.head_offset = Vec2f(0.0f, -0.3f);
      auto photo = synth::renderPhoto(*synth_head, po);
      ASSERT_TRUE(photo.ok());
      ASSERT_TRUE(synth::writePhoto(*photo, dir_, "profile_cropped", "jpg", "template").ok());
    }
    {
      // The head from behind: a head-like region the profile stage cannot read, and no face.
      synth::PhotoOptions po;
      po.yaw_deg = 180.0f;
      po.width = 600;
      po.height = 750;
      auto photo = synth::renderPhoto(*synth_head, po);
      ASSERT_TRUE(photo.ok());
      ASSERT_TRUE(synth::writePhoto(*photo, dir_, "profile_back", "jpg", "template").ok());
    }
    synth::PhotoOptions empty;
    auto bg = synth::renderBackground(empty);
    ASSERT_TRUE(bg.ok());
    ASSERT_TRUE(writeImage(*bg, dir_ / "empty.jpg").ok());
    std::ofstream(dir_ / "notes.jpg") << "this is not a photo";
    std::ifstream in(dir_ / "front.jpg", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir_ / "truncated.jpg", std::ios::binary) << bytes.substr(0, bytes.size() / 2);

    PipelineOptions options;
    options.texture_size = 1024;
    options.thumbnail_size = 128;
    auto p = Pipeline::create(options);
    ASSERT_TRUE(p.ok()) << p.error().toString();
    pipeline_ = new Pipeline(std::move(*p));
  }
  static void TearDownTestSuite() {
    delete pipeline_;
    pipeline_ = nullptr;
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  void SetUp() override {
    if (!skip_.empty()) GTEST_SKIP() << "template head not installed: " << skip_;
  }

  static ErrorCode buildCode(const std::string& front, const std::string& profile) {
    PipelineOutputs out{dir_ / "err.glb", {}, {}};
    auto r = pipeline_->build(dir_ / front, dir_ / profile, out);
    return r.ok() ? ErrorCode::kOk : r.error().code;
  }

  // The code of a build with `options` (texture 1024) on a pipeline of its own; no GLB is left
  // behind by a failed build.
  static ErrorCode buildCodeWith(PipelineOptions options, const std::string& front,
                                 const std::string& profile) {
    options.texture_size = 1024;
    auto p = Pipeline::create(options);
    if (!p) return p.error().code;
    const fs::path glb = dir_ / "with_options.glb";
    fs::remove(glb);
    auto r = p->build(dir_ / front, dir_ / profile, {glb, {}, {}});
    EXPECT_EQ(fs::exists(glb), r.ok()) << "a failed build left a GLB, or a good one none";
    return r.ok() ? ErrorCode::kOk : r.error().code;
  }

  static inline std::string skip_;
  static inline fs::path dir_;
  static inline Pipeline* pipeline_ = nullptr;
};

TEST_F(PipelineTest, BuildsAValidRiggedGlbWithAReport) {
  PipelineOutputs out{dir_ / "head.glb", dir_ / "report.json", dir_ / "thumbs"};
  nlohmann::json report;
  Mesh fitted;
  auto r = pipeline_->build(dir_ / "front.jpg", dir_ / "profile.jpg", out, &report, &fitted);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  EXPECT_GT(r->quality, 0.0);
  EXPECT_LE(r->quality, 1.0);
  EXPECT_TRUE(r->profile_fallback.empty()) << r->profile_fallback;

  // The fitted head keeps the template's topology and sits where the landmarks say.
  auto head = loadTemplateHead();
  EXPECT_EQ(fitted.numVertices(), head->mesh.numVertices());
  EXPECT_EQ(fitted.numFaces(), head->mesh.numFaces());
  EXPECT_TRUE(report["qa"]["has_profile_registration"].get<bool>());
  EXPECT_LT(report["qa"]["landmark_rms_rel_face_width"].get<double>(), 0.05);
  EXPECT_GT(report["qa"]["silhouette_iou"][1].get<double>(), 0.8);
  EXPECT_EQ(report["front"]["ibug"].size(), 68u);
  EXPECT_GT(report["fdp_model"].size(), 30u);
  // synth's photos have a plain backdrop: both silhouettes keep their full weight.
  for (const char* view : {"front", "profile"}) {
    const auto& st = report["fit"]["silhouette_trust"][view];
    ASSERT_TRUE(st["background_spread"].is_number()) << view;
    EXPECT_LT(st["background_spread"].get<double>(), SilhouetteTrustOptions{}.plain_spread);
    EXPECT_DOUBLE_EQ(st["sigma_scale"].get<double>(), 1.0) << view;
  }
  // The top of the head in the front photo comes from its silhouette, where the truth has it.
  auto truth = synth::readGroundTruthLandmarks(dir_ / "front.json");
  ASSERT_TRUE(truth.ok());
  const Landmark2D* top_truth = findLandmark(*truth, "fdp.11.4");
  ASSERT_NE(top_truth, nullptr);
  bool have_top = false;
  const double s = report["photos"]["front"]["decode_scale"].get<double>();
  for (const auto& f : report["front"]["fdp"])
    if (f["id"] == "fdp.11.4") {
      have_top = true;
      EXPECT_NEAR(f["y"].get<double>() / s, top_truth->position.y(), 0.015 * 750);
      EXPECT_NEAR(f["x"].get<double>() / s, top_truth->position.x(), 0.05 * 600);
    }
  EXPECT_TRUE(have_top);
  for (const char* stage :
       {"decode", "front_landmarks", "profile_landmarks", "fit", "texture", "rig", "glb", "total"})
    EXPECT_TRUE(report["timings_ms"].contains(stage)) << stage;
  for (const char* thumb : {"front.png", "45.png", "side.png"})
    EXPECT_TRUE(fs::exists(out.thumbnail_dir / thumb));

  // The GLB reads back with the rig and passes the Khronos validator.
  std::ifstream f(out.glb, std::ios::binary);
  std::vector<uint8_t> glb((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  auto scene = readGlb(glb);
  ASSERT_TRUE(scene.ok()) << scene.error().toString();
  size_t targets = 0;
  for (const auto& m : scene->meshes) targets = std::max(targets, m.target_names.size());
  EXPECT_GT(targets, 40u);
  if (const std::string why = testing::validatorUnavailable(); !why.empty()) {
    GTEST_SKIP() << why;
  }
  const auto v = testing::validateGlb(glb, "pipeline");
  EXPECT_EQ(v.value("errors", -1), 0) << v.dump();
  EXPECT_EQ(v.value("warnings", -1), 0) << v.dump();
}

// A profile whose skin is another colour (other light, or another person) is flagged with a
// reason; the true pair is not.
// A profile photo taken at another exposure (the same person, darker) shows a large colour step
// at the seam before any correction, but photo agreement, read after a global colour transfer,
// does not take it for two people: real pairs are usually lit differently (issue 19).
TEST_F(PipelineTest, PhotosLitDifferentlyStillAgree) {
  nlohmann::json same, other;
  auto a =
      pipeline_->build(dir_ / "front.jpg", dir_ / "profile.jpg", {dir_ / "a.glb", {}, {}}, &same);
  auto b = pipeline_->build(dir_ / "front.jpg", dir_ / "profile_darker.jpg",
                            {dir_ / "b.glb", {}, {}}, &other);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(same["qa"]["scores"]["photo_agreement"].get<double>(), 1.0)
      << same["qa"]["seam_delta_e_transferred"];
  // The raw step is large (the old score flagged it), the transferred one is not.
  EXPECT_GT(other["qa"]["seam_delta_e_before"].get<double>(), 15.0);
  EXPECT_LT(other["qa"]["seam_delta_e_transferred"].get<double>(),
            0.5 * other["qa"]["seam_delta_e_before"].get<double>());
  EXPECT_GE(other["qa"]["scores"]["photo_agreement"].get<double>(), 0.9)
      << other["qa"]["seam_delta_e_transferred"];
}

// A fitted head that fails a plausibility check is replaced by the conservative fit, the mean
// person in cameras of its own: the report says so and the quality is capped. Here an eyeball
// may sit only 0.5 mm from its place in the lids, which this fitted person's (about 1 mm) does
// not and the mean person's (nearly unmoved, about 0.05 mm) does.
TEST_F(PipelineTest, ImplausibleFitFallsBackToTheMeanPersonInItsOwnCameras) {
  PipelineOptions o;
  o.texture_size = 1024;
  o.thumbnails = false;
  o.qa.plausibility.max_eye_offset = 0.0005f;
  auto p = Pipeline::create(o);
  ASSERT_TRUE(p.ok()) << p.error().toString();
  nlohmann::json report, plain;
  auto r = p->build(dir_ / "front.jpg", dir_ / "profile.jpg", {dir_ / "cons.glb", {}, {}}, &report);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  ASSERT_TRUE(report.contains("fallback")) << report["qa"]["plausibility"];
  const auto& cf = report["fallback"]["conservative_fit"];
  EXPECT_EQ(cf["shape"].get<std::string>(), "model_mean");
  EXPECT_NE(cf["reasons"][0].get<std::string>().find("eye_socket"), std::string::npos);
  EXPECT_LE(r->quality, o.qa.plausibility.conservative_quality);
  // Nearly the mean person (the fitted one departs far more), in cameras fitted to it: its
  // landmarks land near the photo's, at most a little worse than the fitted head's.
  auto d =
      pipeline_->build(dir_ / "front.jpg", dir_ / "profile.jpg", {dir_ / "d.glb", {}, {}}, &plain);
  ASSERT_TRUE(d.ok());
  const auto departure = [](const nlohmann::json& rep) {
    return rep["qa"]["plausibility"]["figures"]["face_departure_mm"].get<double>();
  };
  EXPECT_LT(departure(report), 0.1);
  EXPECT_GT(departure(plain), 3 * departure(report));
  const auto rel = [](const nlohmann::json& rep) {
    return rep["qa"]["landmark_rms_rel_face_width"].get<double>();
  };
  EXPECT_LT(rel(report), 0.05);
  EXPECT_LT(rel(report), 2 * rel(plain));
  EXPECT_TRUE(fs::exists(dir_ / "cons.glb"));
}

TEST_F(PipelineTest, InputErrorsKeepTheirCodes) {
  EXPECT_EQ(buildCode("notes.jpg", "profile.jpg"), ErrorCode::kNotAnImage);
  EXPECT_EQ(buildCode("truncated.jpg", "profile.jpg"), ErrorCode::kTruncatedImage);
  EXPECT_EQ(buildCode("missing.jpg", "profile.jpg"), ErrorCode::kIoError);
  EXPECT_EQ(buildCode("empty.jpg", "profile.jpg"), ErrorCode::kNoFace);
  EXPECT_EQ(buildCode("front.jpg", "empty.jpg"), ErrorCode::kNoHead);
  EXPECT_EQ(buildCode("front.jpg", "front.jpg"), ErrorCode::kWrongView);
  EXPECT_FALSE(fs::exists(dir_ / "err.glb"));  // no partial output on failure
}

// A profile photo the profile stage cannot read but that shows a head from the side gives a
// head from the front photo alone, marked as such; without the fallback its code stands, and a
// profile photo with no head in it still fails.
TEST_F(PipelineTest, UnreadableProfileFallsBackToTheFrontAlone) {
  nlohmann::json report;
  Mesh fitted;
  auto r = pipeline_->build(dir_ / "front.jpg", dir_ / "profile_cropped.jpg",
                            {dir_ / "fb.glb", {}, {}}, &report, &fitted);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  ASSERT_TRUE(report.contains("fallback"));
  EXPECT_TRUE(report["fallback"]["front_only"].get<bool>());
  EXPECT_NE(report["fallback"]["profile_error"].get<std::string>().find("HEAD_CROPPED"),
            std::string::npos);
  EXPECT_EQ(r->profile_fallback, report["fallback"]["profile_error"].get<std::string>());
  EXPECT_DOUBLE_EQ(report["qa"]["scores"]["profile"].get<double>(),
                   PipelineOptions{}.qa.unregistered_profile);
  // Not capped for the missing profile: the quality follows the predicted error alone.
  const QaOptions qo;
  const double predicted = report["qa"]["predicted_error_mm"].get<double>();
  EXPECT_NEAR(r->quality,
              std::clamp(1.0 - (predicted - qo.quality_full_mm) / qo.quality_span_mm, 0.0, 1.0),
              1e-9);
  EXPECT_TRUE(report["qa"]["plausibility"]["ok"].get<bool>()) << report["qa"]["plausibility"];
  EXPECT_FALSE(report["fallback"].contains("conservative_fit"));
  EXPECT_TRUE(report["profile"]["landmarks"].empty());
  // The head is whole: a skin of human size (the template's head is ~0.23 m tall).
  const Eigen::AlignedBox3f box = fitted.bounds();
  EXPECT_GT(box.sizes().y(), 0.15f);
  EXPECT_LT(box.sizes().y(), 0.40f);
  EXPECT_EQ(buildCode("front.jpg", "empty.jpg"), ErrorCode::kNoHead);

  PipelineOptions strict;
  strict.front_only_fallback = false;
  EXPECT_EQ(buildCodeWith(strict, "front.jpg", "profile_cropped.jpg"), ErrorCode::kHeadCropped);
}

// A profile photo in which the profile stage finds a head-like region it cannot read and the
// face search sees no face (here the head from behind) gives a head from the front alone; the
// profile stage's code stands without front_only_on_unread_profile.
TEST_F(PipelineTest, UnreadProfileOutlineWithoutAFaceFallsBackToTheFrontAlone) {
  nlohmann::json report;
  auto r = pipeline_->build(dir_ / "front.jpg", dir_ / "profile_back.jpg",
                            {dir_ / "back.glb", {}, {}}, &report);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  ASSERT_TRUE(report.contains("fallback"));
  EXPECT_NE(r->profile_fallback.find("no face seen in the photo either"), std::string::npos)
      << r->profile_fallback;
  EXPECT_TRUE(report["qa"]["plausibility"]["ok"].get<bool>()) << report["qa"]["plausibility"];

  PipelineOptions strict;
  strict.front_only_on_unread_profile = false;
  EXPECT_EQ(buildCodeWith(strict, "front.jpg", "profile_back.jpg"), ErrorCode::kWrongView);
}

// A greyscale profile photo builds (from the front alone if the profile stage cannot read it);
// a greyscale blank, or a greyscale front photo given as the profile, still fails.
TEST_F(PipelineTest, GreyscaleProfileBuildsAndGreyscaleNonProfilesFail) {
  ImageReadOptions grey;
  grey.channels = 1;
  auto profile = readImage(dir_ / "profile.jpg", grey);
  auto front = readImage(dir_ / "front.jpg", grey);
  ASSERT_TRUE(profile.ok() && front.ok());
  ASSERT_TRUE(writeImage(*profile, dir_ / "profile_grey.jpg").ok());
  ASSERT_TRUE(writeImage(*front, dir_ / "front_grey.jpg").ok());
  ASSERT_TRUE(writeImage(Image(600, 750, 1, 128), dir_ / "blank_grey.jpg").ok());
  nlohmann::json report;
  Mesh fitted;
  auto r = pipeline_->build(dir_ / "front.jpg", dir_ / "profile_grey.jpg",
                            {dir_ / "grey.glb", {}, {}}, &report, &fitted);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  EXPECT_TRUE(report["qa"]["plausibility"]["ok"].get<bool>()) << report["qa"]["plausibility"];
  const Eigen::AlignedBox3f box = fitted.bounds();
  EXPECT_GT(box.sizes().y(), 0.15f);
  EXPECT_LT(box.sizes().y(), 0.40f);
  EXPECT_EQ(buildCode("front.jpg", "blank_grey.jpg"), ErrorCode::kNoHead);
  EXPECT_NE(buildCode("front.jpg", "front_grey.jpg"), ErrorCode::kOk);
}

// A reviewer's corrected chin is honoured: the report shows it, the FDPs follow, and the
// refitted head's chin moves by the correction (in the front camera's scale).
TEST_F(PipelineTest, LandmarkCorrectionsMoveTheRefittedHead) {
  nlohmann::json before, after;
  Mesh fit_before, fit_after;
  PipelineOutputs out{dir_ / "corr.glb", {}, {}};
  ASSERT_TRUE(
      pipeline_->build(dir_ / "front.jpg", dir_ / "profile.jpg", out, &before, &fit_before).ok());
  const nlohmann::json chin = before["front"]["ibug"][8];
  const double scale = before["photos"]["front"]["decode_scale"].get<double>();
  const double shift_px = 0.04 * before["photos"]["front"]["height"].get<double>();  // original
  LandmarkCorrections fix;
  fix.front.push_back({"ibug.8",
                       Vec2f(float(chin["x"].get<double>() / scale),
                             float(chin["y"].get<double>() / scale + shift_px)),
                       1.0f});
  auto r =
      pipeline_->build(dir_ / "front.jpg", dir_ / "profile.jpg", out, &after, &fit_after, &fix);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  EXPECT_EQ(after["corrected_landmarks"]["front"], nlohmann::json::array({"ibug.8"}));
  EXPECT_NEAR(after["front"]["ibug"][8]["y"].get<double>(),
              chin["y"].get<double>() + shift_px * scale, 1e-3);
  for (const auto& f : after["front"]["fdp"]) {  // fdp.2.1 is derived from ibug.8
    if (f["id"] == "fdp.2.1") {
      EXPECT_NEAR(f["y"].get<double>(), after["front"]["ibug"][8]["y"].get<double>(), 1e-3);
    }
  }
  // The refit follows the correction: its chin reprojects near the corrected point, much
  // closer than the correction's size (the uncorrected fit sat on the detected chin).
  auto residual = [](const nlohmann::json& report, const std::string& id) {
    for (const auto& e : report["qa"]["fit_residuals"])
      if (e["id"] == id && e["view"] == 0) return e["px"].get<double>();
    return 1e9;
  };
  const double shift_decoded = shift_px * scale;
  EXPECT_LT(residual(before, "ibug.8"), 0.35 * shift_decoded);
  EXPECT_LT(residual(after, "ibug.8"), 0.35 * shift_decoded)
      << "correction " << shift_decoded << " px";
  // The fitted heads differ in shape: the face is longer against the eye distance (the model's
  // overall size trades with the camera's scale, its proportions do not).
  auto head = loadTemplateHead();
  auto point = [&](const Mesh& mesh, const std::string& id) {
    for (const FeaturePoint& f : head->ibug)
      if (f.id == id) return f.point.position(mesh);
    return Vec3f(0, 0, 0);
  };
  auto proportion = [&](const Mesh& mesh) {
    return (point(mesh, "ibug.27").y() - point(mesh, "ibug.8").y()) /
           (point(mesh, "ibug.45") - point(mesh, "ibug.36")).norm();
  };
  EXPECT_GT(proportion(fit_after), 1.03f * proportion(fit_before))
      << proportion(fit_after) << " vs " << proportion(fit_before);
}

// A view's silhouette noise factor: 1 up to a plain background's spread, each view's max from a
// busy one's, linear between; 1 when the spread was not measured.
TEST(PipelineOptions, SilhouetteTrustFollowsTheBackgroundSpread) {
  SilhouetteTrustOptions o;
  o.plain_spread = 10;
  o.busy_spread = 30;
  o.front_max_sigma_scale = 3;
  o.profile_max_sigma_scale = 2;
  EXPECT_FLOAT_EQ(o.sigmaScale(std::nullopt, false), 1.0f);
  EXPECT_FLOAT_EQ(o.sigmaScale(5.0f, false), 1.0f);
  EXPECT_FLOAT_EQ(o.sigmaScale(20.0f, false), 2.0f);
  EXPECT_FLOAT_EQ(o.sigmaScale(20.0f, true), 1.5f);
  EXPECT_FLOAT_EQ(o.sigmaScale(90.0f, false), 3.0f);
  EXPECT_FLOAT_EQ(o.sigmaScale(90.0f, true), 2.0f);
}

TEST(PipelineOptions, Checked) {
  PipelineOptions o;
  EXPECT_TRUE(o.check().ok());
  o.texture_size = 1000;
  EXPECT_EQ(o.check().code(), ErrorCode::kInvalidArgument);
  o.texture_size = 1024;
  o.threads = 0;
  EXPECT_EQ(o.check().code(), ErrorCode::kInvalidArgument);
  // The QA bounds, the head-top search and the rig's influence radii are checked too.
  PipelineOptions q;
  q.qa.seam_span = 0;
  EXPECT_EQ(q.check().code(), ErrorCode::kInvalidArgument);
  q = PipelineOptions{};
  q.qa.reason_below = 1.5;
  EXPECT_EQ(q.check().code(), ErrorCode::kInvalidArgument);
  q = PipelineOptions{};
  q.head_top.face_inset = 0.5f;
  EXPECT_EQ(q.check().code(), ErrorCode::kInvalidArgument);
  q = PipelineOptions{};
  q.head_top.confidence = 0.0f;
  EXPECT_EQ(q.check().code(), ErrorCode::kInvalidArgument);
  q = PipelineOptions{};
  q.silhouette_trust.busy_spread = q.silhouette_trust.plain_spread;
  EXPECT_EQ(q.check().code(), ErrorCode::kInvalidArgument);
  q = PipelineOptions{};
  q.silhouette_trust.profile_max_sigma_scale = 0.5f;
  EXPECT_EQ(q.check().code(), ErrorCode::kInvalidArgument);
  q = PipelineOptions{};
  q.silhouette_trust.band.band_inner = -0.01f;
  EXPECT_EQ(q.check().code(), ErrorCode::kInvalidArgument);
  q = PipelineOptions{};
  q.rig.shape.nose_radius = -1.0f;
  EXPECT_EQ(q.check().code(), ErrorCode::kInvalidArgument);
  PipelineOptions a, b;
  b.texture_size = 4096;
  EXPECT_NE(a.fingerprint(), b.fingerprint());
  EXPECT_EQ(a.fingerprint(), PipelineOptions{}.fingerprint());
}

}  // namespace
}  // namespace ph

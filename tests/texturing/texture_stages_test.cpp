// The texture builder's stages one by one (texturing/internal/texture_stages.h), each against
// a ground truth of its own.
#include "texturing/internal/texture_stages.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "synthetic_head.h"

namespace ph {
namespace {

using internal::SampleRule;
using internal::TemplateTables;
using internal::Views;

// A 0.2 m square in the z = 0 plane facing +Z, and in front of it (z = 0.05) a small square
// over its lower-left quarter that the test marks as an ear face.
struct Planes {
  Mesh mesh;
  std::vector<uint8_t> ear_face;  // #F
};
Planes makePlanes() {
  const std::vector<Vec3f> pos = {{-0.1f, -0.1f, 0},      {0.1f, -0.1f, 0},
                                  {0.1f, 0.1f, 0},        {-0.1f, 0.1f, 0},
                                  {-0.09f, -0.09f, .05f}, {-0.03f, -0.09f, .05f},
                                  {-0.03f, -0.03f, .05f}, {-0.09f, -0.03f, .05f}};
  const std::vector<Vec3i> tris = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  Planes p;
  p.mesh = std::move(Mesh::create(pos, tris)).value();
  p.ear_face = {0, 0, 1, 1};
  return p;
}

// A photo whose red and green channels are its pixel column and row: bilinear sampling
// reproduces a linear ramp, so the colour a sample returns tells where it landed.
Image rampImage(int size) {
  Image img(size, size, 3, 0);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      img.pixel(x, y)[0] = uint8_t(x);
      img.pixel(x, y)[1] = uint8_t(y);
    }
  return img;
}

TEST(TextureStages, ViewSamplesPlaneHeadOnAndRejectsGrazing) {
  const Planes planes = makePlanes();
  const Image img = rampImage(256);
  TextureBuilderOptions options;
  const SampleRule rule = SampleRule::of(options, &planes.ear_face);
  // The plane's upper-right point (0.05, 0.05, 0), well away from the occluder.
  const int tri[3] = {0, 1, 2};
  const Vec3f w(0.25f, 0.25f, 0.5f);  // 0.25 (-.1,-.1) + 0.25 (.1,-.1) + 0.5 (.1,.1)
  const Vec3f point(0.05f, 0.0f, 0.0f);
  for (const float yaw : {0.0f, 45.0f, 70.0f, 85.0f}) {
    const Camera cam = Camera::orbitOrthographic(yaw, 0, Vec3f::Zero(), 1000.0f, 256, 256);
    const TexturePhoto photo{&img, cam, nullptr};
    auto views = internal::prepareViews(planes.mesh, photo, photo, options);
    ASSERT_TRUE(views.ok()) << views.error().toString();
    const float cos_truth = std::cos(yaw * float(M_PI) / 180.0f);
    EXPECT_NEAR(views->front.cosine[0], cos_truth, 1e-4f) << "yaw " << yaw;
    const internal::Sample s = internal::sampleView(views->front, tri, w, rule);
    if (cos_truth < options.min_view_cos) {
      EXPECT_FALSE(s.valid) << "yaw " << yaw;  // grazing: the photo does not texture it
      continue;
    }
    ASSERT_TRUE(s.valid) << "yaw " << yaw;
    const Vec3f px = cam.project(point);
    EXPECT_NEAR(s.color.x() * 255.0f, px.x() - 0.5f, 0.05f) << "yaw " << yaw;
    EXPECT_NEAR(s.color.y() * 255.0f, px.y() - 0.5f, 0.05f) << "yaw " << yaw;
  }
  // Head-on, a point behind the small square is hidden, and the occluder is an ear.
  const Camera cam = Camera::orbitOrthographic(0, 0, Vec3f::Zero(), 1000.0f, 256, 256);
  const TexturePhoto photo{&img, cam, nullptr};
  auto views = internal::prepareViews(planes.mesh, photo, photo, options);
  ASSERT_TRUE(views.ok());
  const int lower[3] = {0, 1, 3};
  const Vec3f wl(0.6f, 0.2f, 0.2f);  // the point (-0.06, -0.06, 0)
  const internal::Sample hidden = internal::sampleView(views->front, lower, wl, rule);
  EXPECT_FALSE(hidden.valid);
  EXPECT_TRUE(hidden.behind_ear);
}

TextureBuilderOptions smallOptions() {
  TextureBuilderOptions o;
  o.atlas.size = 1024;
  return o;
}

// Composition's seam statistics measure the light difference between the photos, and the
// seam stage divides it out of the side region.
TEST(TextureStages, SeamStagesMeasureAndRemoveKnownGain) {
  const testing::SyntheticHead s = testing::makeSyntheticHead();
  const Vec3f gain(1.12f, 0.96f, 0.85f);
  const testing::Photos p = testing::renderPhotos(s, gain);
  auto t = internal::buildTemplateTables(s.head, smallOptions());
  ASSERT_TRUE(t.ok()) << t.error().toString();
  const TexturePhoto front{&p.front, p.front_cam}, profile{&p.profile, p.profile_cam};
  auto views = internal::prepareViews(s.head.mesh, front, profile, t->options);
  ASSERT_TRUE(views.ok());
  const SampleRule rule = SampleRule::of(t->options, &t->ear_face);
  TextureResult result;
  const int n = t->options.atlas.size;
  result.texture = Image(n, n, 3, 0);
  result.source = Raster<uint8_t>(n, n, 0);
  int on_mesh = 0;
  internal::SeamObservations obs =
      internal::composeTexels(*t, *views, internal::ShadingFit{}, rule, &result, &on_mesh);
  EXPECT_GT(on_mesh, 100000);
  Eigen::Vector3d log_ratio = Eigen::Vector3d::Zero();
  double count = 0;
  for (size_t c = 0; c < obs.count.size(); ++c) {
    for (int k = 0; k < 3; ++k) log_ratio[k] += obs.corr[3 * c + k];
    count += obs.count[c];
  }
  ASSERT_GT(count, 1000);
  for (int k = 0; k < 3; ++k)  // front / profile = 1 / gain, up to the log offset's bias
    EXPECT_NEAR(std::exp(log_ratio[k] / count), 1.0 / gain[k], 0.015) << "channel " << k;

  // Side texels relative to the truth: the gain before, none after.
  auto sideRatio = [&]() {
    Eigen::Vector3d sum_tex = Eigen::Vector3d::Zero(), sum_truth = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < result.source.data.size(); ++i) {
      if (TexelSource(result.source.data[i]) != TexelSource::kSide || !t->texels.inside.data[i])
        continue;
      sum_tex += testing::texelColor(result.texture, i).cast<double>();
      sum_truth += testing::truthAtTexel(t->texels, s, i).cast<double>();
    }
    return Eigen::Vector3d(sum_tex.cwiseQuotient(sum_truth));
  };
  const Eigen::Vector3d before = sideRatio();
  ASSERT_TRUE(internal::levelSeam(*t, std::move(obs), &result).ok());
  const Eigen::Vector3d after = sideRatio();
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(before[k], gain[k], 0.03) << "channel " << k;
    EXPECT_NEAR(after[k], 1.0, 0.03) << "channel " << k;
  }
}

// The shading fit of de-lighting finds the light: photos lit from a known direction give a
// shading gradient b along it, and the gain brightens texels facing away from the light.
TEST(TextureStages, ShadingFitFindsTheLightDirection) {
  const testing::SyntheticHead s = testing::makeSyntheticHead();
  const Vec3f light = Vec3f(0.2f, 0.9f, 0.4f).normalized();
  testing::Photos p;
  p.front_cam = Camera::orbitOrthographic(0, 0, Vec3f::Zero(), 1000.0f, 256, 256);
  p.profile_cam = Camera::orbitOrthographic(90, 0, Vec3f::Zero(), 1000.0f, 256, 256);
  RenderOptions ro;
  ro.light.ambient = 0.45f;
  ro.light.diffuse = 0.55f;
  ro.light.direction = light;
  ro.default_material.texture = &s.truth;
  p.front = renderMesh(s.head.mesh, p.front_cam, ro)->color;
  p.profile = renderMesh(s.head.mesh, p.profile_cam, ro)->color;
  TextureBuilderOptions o = smallOptions();
  o.delight = true;
  auto t = internal::buildTemplateTables(s.head, o);
  ASSERT_TRUE(t.ok());
  const TexturePhoto front{&p.front, p.front_cam}, profile{&p.profile, p.profile_cam};
  auto views = internal::prepareViews(s.head.mesh, front, profile, t->options);
  ASSERT_TRUE(views.ok());
  const internal::ShadingFit fit =
      internal::fitShading(*t, *views, SampleRule::of(t->options, &t->ear_face));
  ASSERT_TRUE(fit.enabled);
  for (int photo = 0; photo < 2; ++photo) {
    // Along the view axis the normals hardly vary over the region a photo textures, so that
    // component of b trades off against the albedo a: compare across the image plane only.
    const Vec3f axis = photo == 0 ? p.front_cam.viewDirection() : p.profile_cam.viewDirection();
    auto across = [&](Vec3f v) { return Vec3f(v - v.dot(axis) * axis).normalized(); };
    const Vec3f b = fit.coef[photo].tail<3>().cast<float>();
    const float agreement = across(b).dot(across(light));
    std::cout << "photo " << photo << " strength " << fit.strength[photo]
              << " cos(b, light) across the view " << agreement << "\n";
    EXPECT_GT(fit.strength[photo], 0.2f);
    EXPECT_GT(agreement, 0.9f);
    EXPECT_LT(fit.gain(photo, light), 1.0f);   // lit side darkened
    EXPECT_GT(fit.gain(photo, -light), 1.0f);  // shaded side brightened
  }
}

// The membrane fill is harmonic: from a constant colour it fills a constant colour.
TEST(TextureStages, FillOfConstantColourIsConstant) {
  const testing::SyntheticHead s = testing::makeSyntheticHead();
  auto t = internal::buildTemplateTables(s.head, smallOptions());
  ASSERT_TRUE(t.ok());
  const int n = t->options.atlas.size;
  TextureResult result;
  result.texture = Image(n, n, 3, 0);
  result.source = Raster<uint8_t>(n, n, 0);
  const Vec3f colour(0.6f, 0.4f, 0.3f);
  const auto pos = s.head.mesh.positions();
  int holes = 0;
  for (size_t i = 0; i < result.source.data.size(); ++i) {
    const int f = t->texels.face.data[i];
    if (f < 0) continue;
    // The crown (y above 0.06 m) is the hole; the rest is seen.
    const bool crown = pos[t->tris[f][0]].y() > 0.06f;
    result.source.data[i] = uint8_t(crown ? TexelSource::kFilled : TexelSource::kFront);
    if (!crown) internal::storeTexel(result.texture.pixels.data(), i, colour);
    holes += crown;
  }
  ASSERT_GT(holes, 10000);
  ASSERT_TRUE(internal::fillUnseen(*t, &result).ok());
  double worst = 0;
  for (size_t i = 0; i < result.source.data.size(); ++i)
    if (TexelSource(result.source.data[i]) == TexelSource::kFilled)
      worst = std::max(
          worst, double((testing::texelColor(result.texture, i) - colour).cwiseAbs().maxCoeff()));
  EXPECT_LE(worst, 1.0 / 255.0 + 1e-6);
}

// The partition away from its border is the azimuth split; ears are always side.
TEST(TextureStages, PartitionFollowsAzimuthAndKeepsEarsSide) {
  const testing::SyntheticHead s = testing::makeSyntheticHead();
  const TextureBuilderOptions o = smallOptions();
  const auto kinds = internal::faceKinds(s.head.mesh);
  const auto tris = s.head.mesh.triangles();
  const auto pos = s.head.mesh.positions();
  const internal::Partition p =
      internal::partitionFaces(s.head, kinds, internal::edgeFaces(tris), o);
  int checked = 0, wrong = 0, ears = 0;
  for (int f = 0; f < s.head.mesh.numFaces(); ++f) {
    if (s.ear_param[tris[f][0]].x() >= 0) {
      ++ears;
      EXPECT_TRUE(p.side_region[f] && p.ear_face[f]) << "ear face " << f;
      continue;
    }
    const Vec3f c = (pos[tris[f][0]] + pos[tris[f][1]] + pos[tris[f][2]]) / 3.0f;
    if (std::hypot(c.x(), c.z()) < 0.03f) continue;  // near the poles the azimuth is arbitrary
    const float azimuth = std::abs(std::atan2(c.x(), c.z())) * 180.0f / float(M_PI);
    if (std::abs(azimuth - o.split_angle_deg) < 10.0f) continue;  // the border may move
    ++checked;
    wrong += p.side_region[f] != (azimuth > o.split_angle_deg);
  }
  EXPECT_GT(ears, 50);
  EXPECT_GT(checked, 2000);
  EXPECT_EQ(wrong, 0);
}

// Every tuning field is checked: one out-of-range value at a time is rejected.
TEST(TextureStages, OptionsCheckRejectsEachOutOfRangeField) {
  EXPECT_TRUE(TextureBuilderOptions{}.check().ok());
  std::vector<std::pair<const char*, void (*)(TextureBuilderOptions&)>> bad = {
      {"depth_slope_px", [](TextureBuilderOptions& o) { o.depth_slope_px = -1; }},
      {"solve_grid", [](TextureBuilderOptions& o) { o.solve_grid = 8; }},
      {"smoothing_passes", [](TextureBuilderOptions& o) { o.partition.smoothing_passes = -1; }},
      {"to_front_fraction", [](TextureBuilderOptions& o) { o.partition.to_front_fraction = 0.6f; }},
      {"to_side_fraction", [](TextureBuilderOptions& o) { o.partition.to_side_fraction = 0.4f; }},
      {"min_neighbours", [](TextureBuilderOptions& o) { o.partition.min_neighbours = 0; }},
      {"log_offset", [](TextureBuilderOptions& o) { o.seam.log_offset = 0; }},
      {"stats_stride", [](TextureBuilderOptions& o) { o.seam.stats_stride = 3; }},
      {"min_observations", [](TextureBuilderOptions& o) { o.seam.min_observations = 0; }},
      {"link_samples", [](TextureBuilderOptions& o) { o.seam.link_samples_per_cell = 0; }},
      {"min_seen_fraction", [](TextureBuilderOptions& o) { o.fill.min_seen_fraction = 0; }},
      {"sample_stride", [](TextureBuilderOptions& o) { o.delight_fit.sample_stride = 0; }},
      {"iterations", [](TextureBuilderOptions& o) { o.delight_fit.iterations = 0; }},
      {"first_reject", [](TextureBuilderOptions& o) { o.delight_fit.first_reject = 0; }},
      {"reject", [](TextureBuilderOptions& o) { o.delight_fit.reject = 2; }},
      {"min_samples", [](TextureBuilderOptions& o) { o.delight_fit.min_samples = 1; }},
      {"min_gain", [](TextureBuilderOptions& o) { o.delight_fit.min_gain = 1.5f; }},
      {"max_gain", [](TextureBuilderOptions& o) { o.delight_fit.max_gain = 0.5f; }},
      {"teeth", [](TextureBuilderOptions& o) { o.stock.teeth.x() = 1.5f; }},
      {"mouth_back", [](TextureBuilderOptions& o) { o.stock.mouth_back.z() = -0.1f; }},
      {"mouth_shade_rate", [](TextureBuilderOptions& o) { o.stock.mouth_shade_rate = 0; }},
      {"gutter_divisor", [](TextureBuilderOptions& o) { o.atlas.gutter_divisor = 4; }},
      {"box_search_steps", [](TextureBuilderOptions& o) { o.atlas.box_search_steps = 0; }},
      {"mask_search_start", [](TextureBuilderOptions& o) { o.atlas.mask_search_start = 1.5f; }},
      {"mask_search_steps", [](TextureBuilderOptions& o) { o.atlas.mask_search_steps = -1; }},
      {"mask_search_stop", [](TextureBuilderOptions& o) { o.atlas.mask_search_stop_ratio = 1; }},
  };
  for (const auto& [name, spoil] : bad) {
    TextureBuilderOptions o;
    spoil(o);
    EXPECT_EQ(o.check().code(), ErrorCode::kInvalidArgument) << name;
  }
}

}  // namespace
}  // namespace ph

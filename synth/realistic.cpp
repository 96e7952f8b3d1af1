// Realistic synthetic photo pairs: scenario sampling and the dressed person (hair, beard,
// torso); photo composition is in realistic_photo.cpp.
#include "synth/realistic.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

namespace ph::synth {

namespace {

using Rng = std::mt19937_64;
constexpr float kPi = std::numbers::pi_v<float>;

float uni(Rng& rng, float lo, float hi) {
  return std::uniform_real_distribution<float>(lo, hi)(rng);
}
bool chance(Rng& rng, float p) { return uni(rng, 0, 1) < p; }

Vec3f lerpPalette(const std::vector<Vec3f>& palette, float t) {
  const float x = std::clamp(t, 0.0f, 1.0f) * float(palette.size() - 1);
  const size_t i = std::min(palette.size() - 2, size_t(x));
  const float f = x - float(i);
  return (1 - f) * palette[i] + f * palette[i + 1];
}

// Linear skin tones from very light to very dark.
Vec3f sampleSkin(Rng& rng) {
  static const std::vector<Vec3f> tones = {{0.80f, 0.56f, 0.46f}, {0.66f, 0.43f, 0.33f},
                                           {0.47f, 0.28f, 0.19f}, {0.30f, 0.17f, 0.10f},
                                           {0.15f, 0.08f, 0.05f}, {0.07f, 0.04f, 0.025f}};
  return lerpPalette(tones, uni(rng, 0, 1)) * uni(rng, 0.9f, 1.1f);
}

Vec3f sampleHairColor(Rng& rng) {
  static const Vec3f colors[] = {{0.015f, 0.013f, 0.012f}, {0.04f, 0.025f, 0.016f},
                                 {0.11f, 0.065f, 0.033f},  {0.42f, 0.30f, 0.16f},
                                 {0.22f, 0.07f, 0.03f},    {0.30f, 0.30f, 0.29f},
                                 {0.60f, 0.59f, 0.56f}};
  static const float weights[] = {0.3f, 0.25f, 0.15f, 0.1f, 0.05f, 0.1f, 0.05f};
  std::discrete_distribution<int> pick(std::begin(weights), std::end(weights));
  return colors[pick(rng)] * uni(rng, 0.85f, 1.15f);
}

HairStyle sampleHair(Rng& rng) {
  HairStyle h;
  h.enabled = !chance(rng, 0.08f);                 // some bald or shaved heads
  h.front_above_brows = uni(rng, 0.012f, 0.075f);  // low values are fringes over the forehead
  h.side = uni(rng, -0.055f, 0.045f);              // below -0.02 the ears are hidden
  h.back = uni(rng, -0.16f, -0.07f);               // below -0.12 long hair on the neck
  h.thickness = uni(rng, 0.004f, 0.045f);
  h.wiggle = uni(rng, 0.0f, 0.012f);
  h.color = sampleHairColor(rng);
  return h;
}

// Lens, distance, crop and frame size: the head's near side 120 px or more, within 70% of the
// frame's height and 80% of its width, and inside the frame.
void sampleFraming(Rng& rng, PhotoScenario* p) {
  static const float aspects[] = {3.f / 4, 9.f / 16, 2.f / 3, 4.f / 5, 1.f};  // width / height
  static const float weights[] = {0.5f, 0.15f, 0.15f, 0.1f, 0.1f};
  std::discrete_distribution<int> pick(std::begin(weights), std::end(weights));
  float aspect = aspects[pick(rng)];
  if (chance(rng, 0.15f)) aspect = 1.0f / aspect;  // landscape
  const float mp = std::exp(uni(rng, std::log(0.3f), std::log(12.0f)));
  p->width = std::max(64, int(std::lround(std::sqrt(mp * 1e6f * aspect))));
  p->height = std::max(64, int(std::lround(float(p->width) / aspect)));
  p->focal_35mm = uni(rng, 22, 52);
  const float diag_px = std::hypot(float(p->width), float(p->height));
  // Head size in pixels on the near side (about 9 cm nearer than the head's centre), which is
  // what must fit: the whole head with its hair, as a photographer would frame it.
  const auto headPx = [&]() {
    const float f_px = p->focal_35mm * p->crop_factor / 43.27f * diag_px;
    return f_px * 0.235f / std::max(0.2f, p->distance_m - 0.09f);
  };
  for (int attempt = 0; attempt < 200; ++attempt) {
    p->distance_m = uni(rng, 0.35f, 1.5f);
    p->crop_factor = chance(rng, 0.5f) ? 1.0f : uni(rng, 1.0f, 2.5f);
    const float px = headPx();
    if (px >= 120.0f && px <= 0.7f * float(p->height) && px <= 0.8f * float(p->width)) break;
  }
  const float frac_h = headPx() / float(p->height), frac_w = headPx() / float(p->width);
  const float room_x = std::max(0.0f, 0.5f - 0.5f * frac_w - 0.04f);
  const float room_y = std::max(0.0f, 0.5f - 0.6f * frac_h - 0.03f);  // hair above
  p->head_offset = Vec2f(uni(rng, -1.0f, 1.0f) * room_x, uni(rng, -1.0f, 0.3f) * room_y);
}

// Light, exposure, white balance and the background, independently per photo.
void sampleLook(Rng& rng, int num_background_photos, PhotoScenario* p) {
  const float az = uni(rng, -75, 75) * kPi / 180, el = uni(rng, -10, 60) * kPi / 180;
  const Vec3f cam_dir(std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el));
  const float yaw = p->yaw_deg * kPi / 180;  // orbit: yaw 0 looks from +Z, 90 from +X
  p->light_direction = Vec3f(cam_dir.x() * std::cos(yaw) + cam_dir.z() * std::sin(yaw), cam_dir.y(),
                             -cam_dir.x() * std::sin(yaw) + cam_dir.z() * std::cos(yaw));
  p->ambient = uni(rng, 0.15f, 0.5f);
  p->diffuse = uni(rng, 0.45f, 0.9f);
  const float warm = uni(rng, -1, 1);  // > 0 tungsten-like, < 0 shade-like
  p->light_color = Vec3f(1.0f + 0.12f * std::max(warm, 0.0f), 1.0f,
                         1.0f - 0.3f * std::max(warm, 0.0f) + 0.12f * std::max(-warm, 0.0f));
  p->light_color /= p->light_color.maxCoeff();
  p->exposure = std::exp(uni(rng, std::log(0.6f), std::log(1.45f)));
  p->white_balance = Vec3f(uni(rng, 0.85f, 1.15f), 1.0f, uni(rng, 0.85f, 1.15f));
  const float kind = uni(rng, 0, 1);
  if (num_background_photos > 0 && kind < 0.5f) {
    p->background = BackgroundKind::kPhoto;
    p->background_photo = std::uniform_int_distribution<int>(0, num_background_photos - 1)(rng);
    p->background_crop_size = uni(rng, 0.35f, 1.0f);
    p->background_crop_origin = Vec2f(uni(rng, 0, 1), uni(rng, 0, 1));
    p->background_mirror = chance(rng, 0.5f);
  } else if (kind < 0.8f) {
    p->background = BackgroundKind::kCluttered;
  } else {
    p->background = BackgroundKind::kPlain;
    p->background_color = Vec3f::Constant(uni(rng, 0.15f, 0.95f)) +
                          Vec3f(uni(rng, -0.08f, 0.08f), uni(rng, -0.08f, 0.08f), 0);
  }
  p->jpeg_quality = int(uni(rng, 60, 95.999f));
  p->greyscale = chance(rng, 0.1f);
  p->noise_sd = uni(rng, 0.5f, 5.0f);
  p->seed = rng();
}

}  // namespace

Scenario sampleScenario(uint64_t seed, int num_expressions, int num_background_photos) {
  Rng rng(seed * 0x9E3779B97F4A7C15ull + 0x5EA1u);
  Scenario s;
  s.seed = seed;
  s.identity_seed = rng();
  s.skin_color = sampleSkin(rng);
  for (int e = 0; e < num_expressions; ++e) s.expression.push_back(uni(rng, 0, 1));
  s.hair = sampleHair(rng);
  const float beard = uni(rng, 0, 1);
  s.beard.kind = beard < 0.6f    ? BeardStyle::kNone
                 : beard < 0.75f ? BeardStyle::kStubble
                                 : BeardStyle::kFull;
  s.beard.moustache = chance(rng, 0.7f);
  s.beard.thickness = uni(rng, 0.002f, 0.009f);
  Clothing& c = s.clothing;
  c.color = Vec3f(uni(rng, 0.01f, 0.8f), uni(rng, 0.01f, 0.8f), uni(rng, 0.01f, 0.8f));
  c.stripe_color = Vec3f(uni(rng, 0.01f, 0.9f), uni(rng, 0.01f, 0.9f), uni(rng, 0.01f, 0.9f));
  c.stripe_period_rings = chance(rng, 0.3f) ? int(uni(rng, 1, 5)) : 0;
  c.collar = chance(rng, 0.2f);
  c.shoulder_half = uni(rng, 0.17f, 0.23f);
  c.chest_half = uni(rng, 0.095f, 0.13f);
  s.front.yaw_deg = uni(rng, -8, 8);
  s.profile.yaw_deg = uni(rng, 60, 100);
  for (PhotoScenario* p : {&s.front, &s.profile}) {
    p->pitch_deg = uni(rng, -12, 12);
    p->roll_deg = uni(rng, -12, 12);
    sampleFraming(rng, p);
    sampleLook(rng, num_background_photos, p);
  }
  return s;
}

std::string scenarioJson(const Scenario& s) {
  const auto v3 = [](const Vec3f& v) { return std::vector<float>{v.x(), v.y(), v.z()}; };
  const auto photo = [&](const PhotoScenario& p) {
    static const char* kinds[] = {"plain", "cluttered", "photo"};
    return nlohmann::json{{"width", p.width},
                          {"height", p.height},
                          {"megapixels", double(p.width) * p.height / 1e6},
                          {"yaw_deg", p.yaw_deg},
                          {"pitch_deg", p.pitch_deg},
                          {"roll_deg", p.roll_deg},
                          {"focal_35mm", p.focal_35mm},
                          {"crop_factor", p.crop_factor},
                          {"distance_m", p.distance_m},
                          {"head_offset", {p.head_offset.x(), p.head_offset.y()}},
                          {"light_direction", v3(p.light_direction)},
                          {"ambient", p.ambient},
                          {"diffuse", p.diffuse},
                          {"light_color", v3(p.light_color)},
                          {"exposure", p.exposure},
                          {"white_balance", v3(p.white_balance)},
                          {"background", kinds[int(p.background)]},
                          {"background_photo", p.background_photo},
                          {"jpeg_quality", p.jpeg_quality},
                          {"greyscale", p.greyscale},
                          {"noise_sd", p.noise_sd}};
  };
  static const char* beards[] = {"none", "stubble", "full"};
  nlohmann::json j = {
      {"seed", s.seed},
      {"identity_seed", s.identity_seed},
      {"skin_color", v3(s.skin_color)},
      {"expression", s.expression},
      {"hair",
       {{"enabled", s.hair.enabled},
        {"front_above_brows", s.hair.front_above_brows},
        {"side", s.hair.side},
        {"back", s.hair.back},
        {"thickness", s.hair.thickness},
        {"color", v3(s.hair.color)}}},
      {"beard", {{"kind", beards[int(s.beard.kind)]}, {"moustache", s.beard.moustache}}},
      {"clothing",
       {{"stripes", s.clothing.stripe_period_rings > 0}, {"collar", s.clothing.collar}}},
      {"front", photo(s.front)},
      {"profile", photo(s.profile)}};
  return j.dump();
}

}  // namespace ph::synth

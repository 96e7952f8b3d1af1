#pragma once
// Realistic synthetic photo pairs for the realistic benchmark (issue 19): a person (an ICT head
// with an expression) dressed with procedural hair, beard and a clothed torso, photographed by
// perspective phone cameras with per-photo light, exposure and white balance over photographic,
// cluttered or plain backgrounds, saved as JPEGs of varied size and quality, some greyscale.
//
// Everything is drawn from one seed (sampleScenario), so a pair is reproducible from its seed.
// The truth of each photo is synth's (camera, visible landmarks, head mask) plus a label raster:
// which part of the person each pixel shows (kLabel* below).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/image.h"
#include "synth/synth.h"

namespace ph::synth {

// Label raster values (<stem>_labels.png): what each pixel shows.
enum Label : uint8_t {
  kLabelBackground = 0,
  kLabelSkin = 1,  // head and neck skin, lips, mouth
  kLabelEye = 2,   // eyeballs, irises, pupils
  kLabelBrow = 3,
  kLabelHair = 4,
  kLabelBeard = 5,
  kLabelClothing = 6,  // torso, stripes, collar
};

struct HairStyle {
  bool enabled = true;
  float front_above_brows = 0.05f;  // m, midline hairline height above the brows' mean height
  float side = 0.0f;                // m, hairline at the ears relative to the eyes' height
  float back = -0.09f;              // m, hairline at the back relative to the eyes' height
  float thickness = 0.015f;         // m, volume at the crown (radial offset from the scalp)
  float wiggle = 0.006f;            // m, amplitude of the hairline's random waviness
  Vec3f color = Vec3f(0.05f, 0.03f, 0.02f);  // linear
};

struct BeardStyle {
  enum Kind { kNone, kStubble, kFull } kind = kNone;
  bool moustache = false;
  float thickness = 0.004f;  // m (full beard)
};

struct Clothing {
  Vec3f color = Vec3f(0.2f, 0.25f, 0.4f);  // linear
  Vec3f stripe_color = Vec3f(0.8f, 0.8f, 0.8f);
  int stripe_period_rings = 0;  // 0: plain; else bands of this many rings alternate colours
  bool collar = false;          // a thick hood-like roll around the neck
  float shoulder_half = 0.20f;  // m, half the shoulder width
  float chest_half = 0.11f;     // m, half the chest depth
};

enum class BackgroundKind { kPlain, kCluttered, kPhoto };

struct PhotoScenario {
  int width = 960, height = 1280;
  float yaw_deg = 0, pitch_deg = 0, roll_deg = 0;
  float focal_35mm = 26;    // the lens, 35 mm equivalent
  float crop_factor = 1;    // digital zoom / crop: the photo's own equivalent is focal * crop
  float distance_m = 0.6f;  // camera to the head's centre
  Vec2f head_offset = Vec2f(0, -0.05f);  // head centre from the image centre, fraction of size
  Vec3f light_direction = Vec3f(0.3f, 0.4f, 1.0f);  // world, towards the light
  float ambient = 0.35f, diffuse = 0.65f;
  Vec3f light_color = Vec3f(1, 1, 1);    // on the person
  float exposure = 1.0f;                 // whole-image gain
  Vec3f white_balance = Vec3f(1, 1, 1);  // whole-image per-channel gain
  BackgroundKind background = BackgroundKind::kPlain;
  Vec3f background_color = Vec3f(0.8f, 0.8f, 0.8f);  // plain
  int background_photo = -1;                         // index into the background list (kPhoto)
  Vec2f background_crop_origin = Vec2f(0, 0);        // fractions of the background photo
  float background_crop_size = 1.0f;                 // fraction of the photo's limiting side
  bool background_mirror = false;
  int jpeg_quality = 90;
  bool greyscale = false;
  float noise_sd = 2.0f;  // 8-bit units
  uint64_t seed = 1;      // procedural background and noise
};

struct Scenario {
  uint64_t seed = 1;
  uint64_t identity_seed = 1;                  // IctOptions::seed
  Vec3f skin_color = Vec3f(0.8f, 0.6f, 0.5f);  // linear
  std::vector<float> expression;               // per expression, fraction of its largest weight
  HairStyle hair;
  BeardStyle beard;
  Clothing clothing;
  PhotoScenario front, profile;
};

// Draws every factor from `seed`: profile yaw 60..100 degrees, pitch and roll within +-12,
// 22..52 mm lenses at 0.35..1.5 m (heads at least 120 px tall, the whole head in the frame),
// 0.3..12 MP, JPEG quality 60..95, ~10% greyscale, per-photo light, exposure and white balance.
// `num_expressions` weights in 0..1; `num_background_photos` 0 disables photo backgrounds.
Scenario sampleScenario(uint64_t seed, int num_expressions, int num_background_photos);

// The scenario's factors as one-line JSON (for the per-pair log).
std::string scenarioJson(const Scenario& s);

// The head as photographed: `head`'s parts, brows in the hair colour, plus "hair", "beard",
// "clothing", "clothing_stripe" and "collar" parts. Errors: INVALID_ARGUMENT, INVALID_MESH.
Expected<SynthHead> dressHead(const SynthHead& head, const Scenario& s);

// The label (kLabel*) of each of `head`'s parts, indexed like head.mesh.partNames().
std::vector<uint8_t> partLabels(const SynthHead& head);

struct RealisticPhoto {
  SynthPhoto photo;        // image RGB (or 1 channel when greyscale), camera, truth landmarks
  Raster<uint8_t> labels;  // kLabel* per pixel (the nearest surface at the pixel centre)
};

// Renders `dressed` (from dressHead) as the scenario's photo. `background` is the photo
// background (kPhoto; may be null otherwise). Errors: INVALID_ARGUMENT, INVALID_MESH.
Expected<RealisticPhoto> renderRealisticPhoto(const SynthHead& dressed, const PhotoScenario& o,
                                              const Image* background);

// writePhoto's files at the scenario's JPEG quality, plus <stem>_labels.png and the label
// names in <stem>.json. Errors: IO_ERROR.
Status writeRealisticPhoto(const RealisticPhoto& photo, const std::filesystem::path& dir,
                           const std::string& stem, int jpeg_quality);

// The JPEG and PNG files directly in `dir`, sorted (photo backgrounds). Empty when absent.
std::vector<std::filesystem::path> listBackgroundPhotos(const std::filesystem::path& dir);

}  // namespace ph::synth

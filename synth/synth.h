#pragma once
// Synthetic front and profile "photos" of a head with a known camera and ground truth: for
// tests and benchmarks of the landmark, fitting and texturing stages.
//
// Heads come from the template (randomly and smoothly deformed) or from ICT-FaceKit identity
// blends. Units: metres, +Y up, the face looks along +Z, the person's left is +X.
//
// Ground-truth landmark conventions (also written into the JSON):
// - "ibug.N": the head's 68 iBUG points projected. The jaw points 0..16 follow the *visible*
//   outline: each is moved from its fixed surface point along the ray from the projected nose
//   base (ibug.33) outwards to the occluding contour, i.e. the last pixel before the rendered
//   depth jumps (> 1.5% of the head height per pixel) or the silhouette ends.
// - Midline profile points are computed on the head's mid-sagittal section (plane x = x_mid)
//   with anthropometric definitions: fdp.9.3 pronasale (most anterior nose point), nasion
//   (deepest point between nose and brows), glabella (most anterior point above it),
//   fdp.8.1/8.2 labrale superius/inferius, stomion and subnasale (deepest points between the
//   neighbouring convex points), fdp.2.10 pogonion, fdp.2.1 menton (extreme point along the
//   direction 25 degrees forward of straight down), fdp.11.4 top of skull, fdp.11.6 back of
//   skull, profile.neck_front/back (the neck 20% of the head height below the menton).
// - fdp.8.3/8.4 are ibug.54/48; other FDPs (ears 10.x, jaw angle 2.13/2.14, hairline 11.1)
//   come from the template's annotations and exist only for template heads.
// - A landmark is listed for a photo only when it is visible (rendered depth test).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/error.h"
#include "core/image.h"
#include "core/landmarks.h"
#include "core/mesh.h"
#include "core/types.h"

namespace ph {
struct TemplateHead;
}

namespace ph::synth {

// A head ready to render.
struct SynthHead {
  Mesh mesh;  // metres; parts "skin", "eye_l", "eye_r", ... (others are drawn in skin colour)
  // Per part (indexed like mesh.partNames()): index into `textures`, or -1 for `part_colors`.
  std::vector<int> part_texture;
  std::vector<Vec3f> part_colors;  // linear 0..1
  std::vector<Image> textures;     // owned copies
  Landmarks3D landmarks;           // model space, ids per core/landmarks.h
  float head_height = 0.0f;        // metres, fdp.11.4 (top of skull) to fdp.2.1 (menton)
  std::string source;              // "template" or "ict"
};

// Smooth random deformation of the template.
struct DeformOptions {
  uint64_t seed = 1;
  int num_bumps = 6;              // Gaussian RBF displacement bumps (each mirrored)
  float bump_amplitude = 0.006f;  // metres, standard deviation per axis of a bump's offset
  float bump_radius = 0.045f;     // metres, Gaussian sigma of a bump
  float scale_sd = 0.04f;         // standard deviation of the per-axis global scale around 1
  bool symmetric = true;          // mirror every bump across x = 0

  Status check() const;
};

// Deforms the template (`deform.num_bumps == 0` and `scale_sd == 0` keep it unchanged) and
// derives the ground-truth landmarks. Errors: INVALID_ARGUMENT, INVALID_MESH.
Expected<SynthHead> makeTemplateHead(const TemplateHead& head, const DeformOptions& deform);

// The ICT-FaceKit light model: neutral and identity meshes, converted to metres.
struct IctModel {
  std::vector<Vec3f> neutral;                  // #V
  std::vector<std::vector<Vec3f>> identities;  // K x #V deltas (identity_k - neutral)
  std::vector<Vec3i> triangles;                // rendered faces only (skin and eyeballs)
  std::vector<int> triangle_part;              // per triangle: 0 skin, 1 eye_l, 2 eye_r
  std::vector<int> ibug_vertices;              // 68 vertex indices (vertex_indices.json)
};

// Reads `dir`/generic_neutral_mesh.obj, identity000.obj ... (the first `num_identities`) and
// vertex_indices.json. Errors: IO_ERROR, PARSE_ERROR, INVALID_ARGUMENT.
Expected<IctModel> loadIctModel(const std::filesystem::path& dir, int num_identities = 30);

struct IctOptions {
  uint64_t seed = 1;
  float weight_sd = 1.0f;  // w_k ~ N(0, weight_sd^2)
  Vec3f skin_color = Vec3f(0.80f, 0.60f, 0.50f);
  bool random_skin_color = true;  // vary the skin tone with the seed
  bool face_detail = true;        // brows, irises and pupils (parts "brow", "iris", "pupil")

  Status check() const;
};

// neutral + sum_k w_k (identity_k - neutral), w_k ~ N(0, sd^2) from the seed. `weights` (if
// not null) receives the w_k. Errors: INVALID_ARGUMENT.
Expected<SynthHead> makeIctHead(const IctModel& model, const IctOptions& options,
                                std::vector<float>* weights = nullptr);

enum class Background { kPlain, kCluttered };

struct PhotoOptions {
  int width = 480;
  int height = 600;
  float yaw_deg = 0.0f;    // 0 front, 90 profile (seen from the person's left, face to image left)
  float pitch_deg = 0.0f;  // > 0 looks from above
  float roll_deg = 0.0f;   // camera roll about its optical axis (the head tilts in the image)
  Projection projection = Projection::kOrthographic;
  float head_fraction = 0.55f;              // head height / image height; sets pixels per metre
  float focal_35mm = 85.0f;                 // pinhole only; the distance follows from head_fraction
  Vec2f head_offset = Vec2f(0.0f, -0.04f);  // head centre offset, fraction of width/height
  Vec3f light_direction = Vec3f(0.3f, 0.4f, 1.0f);  // world, towards the light
  float ambient = 0.4f;
  float diffuse = 0.6f;
  Background background = Background::kPlain;
  Vec3f background_color = Vec3f(0.85f, 0.87f, 0.9f);  // 0..1 (plain background)
  int hair_strands = 0;   // dark hair-like strands over the scalp (they join the mask)
  float noise_sd = 2.0f;  // Gaussian pixel noise, 8-bit units
  int supersample = 2;
  uint64_t seed = 1;  // background, strands and noise

  Status check() const;
};

struct SynthPhoto {
  Image image;           // RGB
  Raster<uint8_t> mask;  // 255 on head, neck and hair strands; anti-aliased edges
  Camera camera;
  Landmarks2D landmarks;        // visible ground-truth points, photo pixels
  float head_height_px = 0.0f;  // fdp.11.4 to fdp.2.1 in the image
  float yaw_deg = 0.0f;
};

// The background alone (plain or cluttered, with noise), as renderPhoto would compose it.
// Errors: INVALID_ARGUMENT.
Expected<Image> renderBackground(const PhotoOptions& options);

// Renders the head and composes the photo. Errors: INVALID_ARGUMENT, INVALID_MESH.
Expected<SynthPhoto> renderPhoto(const SynthHead& head, const PhotoOptions& options);

// Writes <dir>/<stem>.<format>, <stem>_mask.png and <stem>.json (camera, landmarks, mask
// path, head height, source). format is "png" or "jpg" (at `jpeg_quality`). Errors: IO_ERROR.
Status writePhoto(const SynthPhoto& photo, const std::filesystem::path& dir,
                  const std::string& stem, const std::string& format = "png",
                  const std::string& source = "", int jpeg_quality = 95);

// Landmarks from a photo's JSON written by writePhoto (for tools and benchmarks).
// Errors: IO_ERROR, PARSE_ERROR.
Expected<Landmarks2D> readGroundTruthLandmarks(const std::filesystem::path& json_path);

// Mid-sagittal profile landmarks (see the header comment) from a mesh, its skin faces and
// its 3D iBUG points (68, model space). Exposed for tests. Errors: INVALID_MESH when the
// midline section is empty.
Expected<Landmarks3D> midlineLandmarks(const Mesh& mesh, const std::vector<int>& skin_faces,
                                       const Landmarks3D& ibug);

}  // namespace ph::synth

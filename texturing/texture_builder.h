#pragma once
// Photo texture for a fitted head (Lai, Sun, Wang 2004, section 3, done with visibility, a
// gradient-domain seam and inpainting): every texel of a head atlas is projected into the
// front and the profile photo, the front region takes the front photo and the side region the
// profile (mirrored for the far side), a Poisson solve removes the colour step at the seam,
// surface hidden behind the ear ("false ear") and never-seen surface are inpainted, and eyes and
// mouth come from stock textures.

#include <cstdint>
#include <memory>
#include <vector>

#include "core/camera.h"
#include "core/error.h"
#include "core/image.h"
#include "core/mesh.h"
#include "core/types.h"
#include "head/template_head.h"
#include "texturing/atlas.h"
#include "texturing/uv_raster.h"

namespace ph {

struct TextureBuilderOptions {
  AtlasOptions atlas;         // size 2048 by default; 1024 and 4096 allowed
  float min_view_cos = 0.2f;  // photos seeing a surface more obliquely than this don't texture it
  float depth_tolerance = 0.003f;  // model units (metres): slack of the depth test, before slope
  // Partition: skin whose azimuth about the head's vertical axis (seen from above, 0 = straight
  // ahead) exceeds this belongs to the side region. Nose, lips, eyelids, brows: always front;
  // ears: always side.
  float split_angle_deg = 40.0f;
  int visibility_px = 640;  // longer side of the depth rasters used for visibility, >= 64
  // With a mask, photo pixels within this many pixels of its edge do not texture: they blend
  // head and background (anti-aliasing, a segmentation a pixel or two wide, and the sample's
  // bilinear reach of one more), and at grazing views one pixel covers a long stretch of
  // surface. The README demo: seam dE 5.5 -> 1.8 (light streaks along the neck and crown). 0..16
  int mask_inset_px = 3;
  int solve_cell_px = 0;       // texels per cell of the coarse seam/fill grid; 0 = size / 128
  bool seam_blend = true;      // Poisson levelling of the side region to the front at the seam
  bool false_ear_fill = true;  // inpaint surface hidden behind the ears in the profile
  // Simple de-lighting, off by default: per photo, fits luminance = albedo * (a + b . n) over the
  // skin it textures (one albedo, first-order spherical harmonics) and divides the shading out.
  bool delight = false;

  int cellPx() const { return solve_cell_px > 0 ? solve_cell_px : std::max(2, atlas.size / 128); }
  Status check() const;
};

// One input photo: RGB image, its camera in the fitted mesh's space, an optional head mask.
struct TexturePhoto {
  const Image* image = nullptr;           // RGB (3 channels)
  Camera camera;                          // width/height equal to the image's
  const Raster<uint8_t>* mask = nullptr;  // optional, image-sized; 0 = not the head
};

enum class TexelSource : uint8_t {
  kNone = 0,      // not on the mesh (gutter beyond dilation, empty atlas space)
  kFront = 1,     // front photo
  kSide = 2,      // profile photo (direct or mirrored), colour-levelled at the seam
  kFilled = 3,    // inpainted: seen by neither photo (top, back, under the chin)
  kFalseEar = 4,  // inpainted: hidden behind the ear in the profile
  kStock = 5,     // eye texture, procedural mouth interior
};

struct TextureStats {
  double seam_delta_e_before = 0.0;  // mean CIEDE2000 over texel pairs straddling front/side
  double seam_delta_e_after = 0.0;
  int seam_pairs = 0;
  // Fractions of the texels on the mesh (TexelSource != kNone).
  double coverage_front = 0.0, coverage_side = 0.0, coverage_filled = 0.0;
  double coverage_false_ear = 0.0, coverage_stock = 0.0;
  int false_ear_texels = 0;
  double atlas_fill = 0.0;           // fraction of the square covered by triangles
  float delight_front_strength = 0;  // |b| / a of the fitted shading (0 when off)
  float delight_profile_strength = 0;
  // Stage times are this thread's CPU time (stable on a shared machine); ms_total is wall time.
  double ms_visibility = 0, ms_projection = 0, ms_seam = 0, ms_fill = 0;
  double ms_total = 0, cpu_ms_total = 0;
};

struct TextureResult {
  std::vector<Vec2f> corner_uvs;  // #F*3, the atlas UVs for the mesh (v up, like uv_raster.h)
  Image texture;                  // RGB, size x size
  Raster<uint8_t> source;         // TexelSource per texel, size x size
  TextureStats stats;
};

// The template-only part (atlas, texel map, partition, seam graph) is computed once.
class TextureBuilder {
 public:
  // `head` must outlive the builder (its eye texture is sampled on every build).
  // Errors: INVALID_ARGUMENT (options), INVALID_MESH (template without UVs).
  static Expected<TextureBuilder> create(const TemplateHead& head,
                                         const TextureBuilderOptions& options = {});
  TextureBuilder(TextureBuilder&&) noexcept;
  TextureBuilder& operator=(TextureBuilder&&) noexcept;
  ~TextureBuilder();

  // fitted: the template's topology in the photos' model space. Errors: INVALID_ARGUMENT
  // (image/camera/mask sizes), INVALID_MESH (topology), TEXTURE_FAILED (no texel seen).
  Expected<TextureResult> build(const Mesh& fitted, const TexturePhoto& front,
                                const TexturePhoto& profile) const;

  const Atlas& atlas() const;
  const TexelMap& texels() const;
  // #F: 1 where the face belongs to the side region of the partition, 0 front.
  const std::vector<uint8_t>& sideRegion() const;
  // #F: 1 for ear faces (template regions ear_l / ear_r).
  const std::vector<uint8_t>& earFaces() const;

 private:
  TextureBuilder();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ph

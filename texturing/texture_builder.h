#pragma once
// Photo texture for a fitted head (Lai, Sun, Wang 2004, section 3, done with visibility, a
// gradient-domain seam and inpainting): every texel of a head atlas is projected into the
// front and the profile photo, the front region takes the front photo and the side region the
// profile (mirrored for the far side), a Poisson solve removes the colour step at the seam,
// surface hidden behind the ear ("false ear") and never-seen surface are inpainted, and eyes and
// mouth come from stock textures.

#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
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

// Which texels take which photo. The partition splits the skin by azimuth; the named regions
// override it, and a few rounds of neighbour voting smooth its border.
struct TexturePartitionOptions {
  // Template regions that always take the front photo: their normals turn every way, and a
  // seam through them would show.
  std::vector<std::string> front_regions = {"nose",           "lips_upper",     "lips_lower",
                                            "eyelid_upper_l", "eyelid_lower_l", "eyelid_upper_r",
                                            "eyelid_lower_r", "brow_l",         "brow_r",
                                            "eye_l",          "eye_r"};
  // Template regions that always take the profile (the front photo sees ears edge-on).
  std::vector<std::string> ear_regions = {"ear_l", "ear_r"};
  // Voting rounds over edge neighbours; each removes one-face spurs and notches of the border.
  int smoothing_passes = 3;  // 0..16
  // A side face turns front when at most this fraction of its neighbours is side, and a front
  // face turns side when at least to_side_fraction is: two of three neighbours decide.
  float to_front_fraction = 1.0f / 3.0f;
  float to_side_fraction = 2.0f / 3.0f;
  int min_neighbours = 2;  // faces with fewer edge neighbours (mesh borders) keep their side

  Status check() const;
};

// Profile colour levelling at the front/side seam (a Poisson solve for log-gains).
struct TextureSeamOptions {
  // Offset inside the logarithm, so black pixels have a finite log-colour and near-black
  // noise does not produce huge gains (about 5 of 255 levels).
  float log_offset = 0.02f;  // (0, 0.5]
  // Front texels on the even rows and columns of this power-of-two stride also sample the
  // profile, for the front - profile statistics: a quarter of the samples at 2 is plenty for
  // a coarse grid cell and saves most of the second projection.
  int stats_stride = 2;  // 1, 2, 4 or 8
  // A coarse cell anchors the solve (Dirichlet) when it holds at least this many front texels
  // seen by both photos.
  float min_observations = 1.0f;  // > 0
  // Points per coarse cell along a UV seam edge where its two sides are linked; two per cell
  // cannot skip a cell.
  int link_samples_per_cell = 2;  // 1..16

  Status check() const;
};

// Membrane inpainting of texels no photo saw and of the false ear.
struct TextureFillOptions {
  // A coarse cell anchors the fill when at least this fraction of its texels holds photo or
  // stock colour; cells mostly unseen take the interpolated value instead of their few
  // (usually grazing) photo texels.
  float min_seen_fraction = 0.25f;  // (0, 1]

  Status check() const;
};

// Optional de-lighting (TextureBuilderOptions::delight): per photo, an iteratively reweighted
// least-squares fit of luminance = albedo * (a + b . n) over the skin it textures.
struct TextureDelightOptions {
  int sample_stride = 2;  // every stride-th texel row and column feeds the fit, 1..16
  int iterations = 4;     // IRLS rounds (the first unweighted), 1..16
  // Samples whose luminance departs from the fit by more than this relative amount drop out
  // (hair, brows, lips: other albedos): loose after the first, unweighted fit, then tighter.
  double first_reject = 0.35;  // (0, 1]
  double reject = 0.2;         // (0, 1]
  // The fit stops when fewer samples than this remain: four unknowns need a margin.
  double min_samples = 100.0;  // >= 4
  // Per-texel gain limits: shading is divided out at most to these factors, so a wrong normal
  // or a cast shadow cannot blow a texel up or black it out.
  float min_gain = 0.67f;  // (0, 1]
  float max_gain = 1.5f;   // >= 1

  Status check() const;
};

// Colours of the parts no photo textures (gamma-encoded sRGB, 0..1): the mouth interior is
// hidden in both photos, and the eye falls back to a sclera colour when the template has no
// eye texture.
struct StockPartOptions {
  Vec3f teeth = Vec3f(0.88f, 0.85f, 0.76f);   // off-white enamel
  Vec3f tongue = Vec3f(0.72f, 0.36f, 0.38f);  // pink, darker than the lips
  Vec3f eye = Vec3f(0.9f, 0.9f, 0.88f);       // a warm white sclera
  // The mouth cavity is lip-coloured at the opening and dark at the back, blended by depth
  // (0 at the lips .. 1 deepest) times mouth_shade_rate, clamped to 1: at 2.5 the cavity is
  // fully dark 40% of the way in, so an open mouth shows a shaded throat, not a flat hole.
  Vec3f mouth_opening = Vec3f(0.55f, 0.27f, 0.27f);
  Vec3f mouth_back = Vec3f(0.14f, 0.04f, 0.05f);
  float mouth_shade_rate = 2.5f;  // > 0

  Status check() const;
};

struct TextureBuilderOptions {
  AtlasOptions atlas;         // size 2048 by default; 1024 and 4096 allowed
  float min_view_cos = 0.2f;  // photos seeing a surface more obliquely than this don't texture it
  float depth_tolerance = 0.003f;  // model units (metres): slack of the depth test, before slope
  // Extra depth slack per pixel footprint on a tilted surface (one footprint spans
  // pixel * tan(angle) in depth): 1.5 covers the depth raster's own pixel and the sample's
  // bilinear reach. 0..8
  float depth_slope_px = 1.5f;
  // Partition: skin whose azimuth about the head's vertical axis (seen from above, 0 = straight
  // ahead) exceeds this belongs to the side region. Nose, lips, eyelids, brows: always front;
  // ears: always side (partition.front_regions, partition.ear_regions).
  float split_angle_deg = 40.0f;
  TexturePartitionOptions partition;
  int visibility_px = 640;  // longer side of the depth rasters used for visibility, >= 64
  // With a mask, photo pixels within this many pixels of its edge do not texture: they blend
  // head and background (anti-aliasing, a segmentation a pixel or two wide, and the sample's
  // bilinear reach of one more), and at grazing views one pixel covers a long stretch of
  // surface. 0..16
  int mask_inset_px = 3;
  int solve_cell_px = 0;  // texels per cell of the coarse seam/fill grid; 0 = size / solve_grid
  // Cells per atlas side of the coarse grid when solve_cell_px = 0 (at least 2 texels per
  // cell): 128 keeps the sparse solves to a few milliseconds and the gains smooth. 16..1024
  int solve_grid = 128;
  bool seam_blend = true;  // Poisson levelling of the side region to the front at the seam
  TextureSeamOptions seam;
  bool false_ear_fill = true;  // inpaint surface hidden behind the ears in the profile
  TextureFillOptions fill;
  // Simple de-lighting, off by default: per photo, fits luminance = albedo * (a + b . n) over the
  // skin it textures (one albedo, first-order spherical harmonics) and divides the shading out.
  bool delight = false;
  TextureDelightOptions delight_fit;
  StockPartOptions stock;

  int cellPx() const {
    return solve_cell_px > 0 ? solve_cell_px : std::max(2, atlas.size / solve_grid);
  }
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
  // seam_delta_e_before after a global colour transfer from the side onto the front texels:
  // light-tolerant photo agreement
  double seam_delta_e_transferred = 0.0;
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

#pragma once
// Stages of TextureBuilder, internal to photohead_texturing. create() computes the template
// tables (texture_tables.cpp); build() runs, per fitted head: views (texture_views.cpp) ->
// optional shading fit (texture_shading.cpp) -> per-texel photo choice and stock parts
// (texture_compose.cpp) -> seam levelling and membrane fill (texture_seam.cpp).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/bilinear.h"
#include "core/camera.h"
#include "core/error.h"
#include "core/image.h"
#include "core/mesh.h"
#include "core/types.h"
#include "head/template_head.h"
#include "render/renderer.h"
#include "texturing/atlas.h"
#include "texturing/internal/mesh_edges.h"
#include "texturing/poisson.h"
#include "texturing/texture_builder.h"
#include "texturing/uv_raster.h"

namespace ph::internal {

// Below this camera-space depth a pinhole projection is undefined (the point is at the eye).
constexpr float kMinPinholeDepth = 1e-6f;
// Bilinear read-back from the coarse grid: every same-island tap keeps at least this weight,
// so a texel exactly on a cell centre still averages over the island's cells it touches.
constexpr float kUpsampleWeightFloor = 1e-4f;
// Fitted shading (and predictions of it) below this are no shading: the texel is black or the
// fit degenerate there.
constexpr double kMinShading = 1e-3;
// Rec. 709 luma weights on gamma-encoded RGB: close enough to luminance for a shading fit.
constexpr float kLumaR = 0.2126f, kLumaG = 0.7152f, kLumaB = 0.0722f;

enum class PartKind : uint8_t { kSkin, kEye, kMouth, kTeeth, kTongue };

// From the template's part names: eye*, teeth*, tongue, mouth*; everything else is skin.
PartKind partKind(const std::string& part);

// Which photo each face takes, from the template (texture_tables.cpp).
struct Partition {
  std::vector<uint8_t> side_region;  // #F 1: side region (profile), 0: front
  std::vector<uint8_t> ear_face;     // #F 1: ear face (its template region)
  std::vector<float> face_x;         // #F template centroid x (which side of the midline)
};

// The coarse grid of the seam and fill solves: cells of `cell` x `cell` texels, labelled with
// the island most of their texels belong to and linked across UV seams.
struct CoarseGrid {
  int cell = 1, cw = 0, ch = 0;
  GridGraph graph;
  int cells() const { return cw * ch; }
};

// Everything create() computes once per template; TextureBuilder::Impl is this.
struct TemplateTables {
  TextureBuilderOptions options;
  const TemplateHead* head = nullptr;  // for the eye texture
  Atlas atlas;
  TexelMap texels;
  int nv = 0, nf = 0;
  std::vector<Vec3i> tris;
  std::vector<Vec2f> template_uvs;   // #F*3 source UVs (eye texture lookup)
  std::vector<PartKind> face_kind;   // #F
  std::vector<uint8_t> side_region;  // #F, Partition::side_region
  std::vector<uint8_t> ear_face;     // #F, Partition::ear_face
  std::vector<float> face_x;         // #F, Partition::face_x
  std::vector<int> symmetry;         // #V
  std::vector<float> mouth_depth;    // #V 0 at the lips .. 1 deepest, for the procedural mouth
  int cell = 1, cw = 0, ch = 0;      // CoarseGrid
  GridGraph graph;

  // Coarse cell of texel i (row-major), -1 for texels off the mesh.
  int texelCell(size_t i) const {
    if (texels.face.data[i] < 0) return -1;
    const int x = int(i % size_t(texels.width)), y = int(i / size_t(texels.width));
    return (y / cell) * cw + x / cell;
  }
};

// ---- create() stages (texture_tables.cpp) ----

// All of them: atlas -> UV raster -> part kinds, symmetry, partition, mouth depth -> coarse
// solve grid with its UV seam links. Errors: INVALID_ARGUMENT (options), those of buildAtlas.
Expected<TemplateTables> buildTemplateTables(const TemplateHead& head,
                                             const TextureBuilderOptions& options);

std::vector<PartKind> faceKinds(const Mesh& mesh);
// #V: the template's symmetry map, or the nearest mirrored vertex when it has none.
std::vector<int> symmetryMap(const TemplateHead& head);
// Azimuth split about the skin's vertical axis, region overrides, neighbour voting.
Partition partitionFaces(const TemplateHead& head, std::span<const PartKind> kinds,
                         const EdgeFaces& edges, const TextureBuilderOptions& options);
// #V depth behind the most frontal mouth vertex, 0..1 (0 everywhere without a mouth).
std::vector<float> mouthDepth(const Mesh& mesh, std::span<const PartKind> kinds);
// Majority-island labels of the coarse cells, then links across the atlas' UV seams.
CoarseGrid coarseGrid(const TexelMap& texels, const Atlas& atlas, int cell);
void linkUvSeams(const EdgeFaces& edges, std::span<const Vec3i> tris, const Atlas& atlas,
                 int link_samples_per_cell, CoarseGrid* grid);

// ---- build() stage 1: views (texture_views.cpp) ----

// What one photo contributes: per-vertex camera-space positions and view cosines, plus the
// depth and triangle-id buffers of the fitted mesh seen from that camera.
struct View {
  const TexturePhoto* photo = nullptr;
  std::vector<Vec3f> cam;     // #V camera-space positions
  std::vector<float> cosine;  // #V cos(normal, direction to the camera)
  RenderResult render;
  bool pinhole = false;
  float inv_f = 1.0f;      // world units per visibility pixel at depth 1 (pinhole) or overall
  float vis_scale = 1.0f;  // visibility raster pixels per photo pixel
  Raster<uint8_t> mask;    // the photo's mask eroded by TextureBuilderOptions::mask_inset_px
};

// Both photos of one build, with the fitted mesh's normals.
struct Views {
  std::vector<Vec3f> normals;  // #V of the fitted mesh
  View front, profile;
  // Which side of the head the profile shows (+1: the person's left, +X).
  float profile_side = 1.0f;
};

// Errors: INVALID_ARGUMENT (image not RGB, camera or mask size).
Status checkPhoto(const TexturePhoto& p, const char* name);
// Errors: those of renderMesh.
Expected<Views> prepareViews(const Mesh& fitted, const TexturePhoto& front,
                             const TexturePhoto& profile, const TextureBuilderOptions& options);

// Bilinear sample of an 8-bit RGB image at continuous pixel coordinates (pixel centres at
// +0.5), in gamma-encoded 0..1.
inline Vec3f sampleBilinear(const Image& img, float px, float py) {
  const BilinearTaps t = bilinearTaps(img.width, img.height, px, py);
  const uint8_t* p00 = img.pixel(t.x0, t.y0);
  const uint8_t* p10 = img.pixel(t.x1, t.y0);
  const uint8_t* p01 = img.pixel(t.x0, t.y1);
  const uint8_t* p11 = img.pixel(t.x1, t.y1);
  const int step = img.channels >= 3 ? 1 : 0;
  Vec3f c;
  for (int k = 0; k < 3; ++k) {
    const int i = k * step;
    c[k] = (t.w00 * p00[i] + t.w10 * p10[i] + t.w01 * p01[i] + t.w11 * p11[i]) * (1.0f / 255.0f);
  }
  return c;
}

// Photo pixel of a camera-space point (no depth check).
inline Vec2f projectToPixel(const View& v, const Vec3f& c) {
  const Camera& cam = v.photo->camera;
  if (v.pinhole) return Vec2f(cam.fx * c.x() / c.z() + cam.cx, cam.fy * c.y() / c.z() + cam.cy);
  return Vec2f(cam.fx * c.x() + cam.cx, cam.fy * c.y() + cam.cy);
}

struct Sample {
  bool valid = false;
  bool behind_ear = false;  // hidden, and the occluder at that pixel is an ear face
  Vec3f color = Vec3f::Zero();
};

// How a view is sampled: TextureBuilderOptions' visibility fields.
struct SampleRule {
  float min_cos = 0;                               // TextureBuilderOptions::min_view_cos
  float tolerance = 0;                             // TextureBuilderOptions::depth_tolerance
  float slope_px = 0;                              // TextureBuilderOptions::depth_slope_px
  const std::vector<uint8_t>* ear_face = nullptr;  // #F

  static SampleRule of(const TextureBuilderOptions& o, const std::vector<uint8_t>* ear_face) {
    return {o.min_view_cos, o.depth_tolerance, o.depth_slope_px, ear_face};
  }
};

// Projects a surface point given by three vertices and weights into a view: invalid when the
// surface faces away, falls outside the photo, is hidden (depth test with slack growing with
// obliquity) or lands outside the eroded mask.
inline Sample sampleView(const View& v, const int* verts, const Vec3f& w, const SampleRule& rule) {
  Sample s;
  const float cosine =
      w[0] * v.cosine[verts[0]] + w[1] * v.cosine[verts[1]] + w[2] * v.cosine[verts[2]];
  if (cosine < rule.min_cos) return s;
  const Vec3f c = w[0] * v.cam[verts[0]] + w[1] * v.cam[verts[1]] + w[2] * v.cam[verts[2]];
  const Camera& cam = v.photo->camera;
  if (v.pinhole && c.z() <= kMinPinholeDepth) return s;
  const Vec2f p = projectToPixel(v, c);
  const float px = p.x(), py = p.y();
  const int ix = int(std::floor(px)), iy = int(std::floor(py));
  if (ix < 0 || iy < 0 || ix >= cam.width || iy >= cam.height) return s;
  const int vx = std::min(int(px * v.vis_scale), v.render.depth.width - 1);
  const int vy = std::min(int(py * v.vis_scale), v.render.depth.height - 1);
  // One pixel of footprint on a tilted surface spans pixel * tan(angle) in depth.
  const float pixel = v.inv_f * (v.pinhole ? c.z() : 1.0f);
  const float tan_angle = std::sqrt(std::max(0.0f, 1.0f - cosine * cosine)) / cosine;
  const float slack = rule.tolerance + rule.slope_px * pixel * tan_angle;
  const float depth = v.render.depth.at(vx, vy);
  if (c.z() > depth + slack) {
    const int occluder = v.render.triangle_id.at(vx, vy);
    s.behind_ear = occluder >= 0 && (*rule.ear_face)[occluder];
    return s;
  }
  if (v.photo->mask && v.mask.at(ix, iy) == 0) return s;
  s.valid = true;
  s.color = sampleBilinear(*v.photo->image, px, py);
  return s;
}

// The template vertices whose profile colour texel (face f) shows: its own, or their mirror
// images when f lies on the side the profile does not see.
inline void profileVertices(const TemplateTables& t, int f, float profile_side, int sv[3]) {
  const Vec3i& tri = t.tris[f];
  sv[0] = tri[0], sv[1] = tri[1], sv[2] = tri[2];
  if (t.face_x[f] * profile_side < 0.0f)
    for (int k = 0; k < 3; ++k) sv[k] = t.symmetry[sv[k]];
}

inline Vec3f interpolate(const std::vector<Vec3f>& values, const int* verts, const Vec3f& w) {
  return w[0] * values[verts[0]] + w[1] * values[verts[1]] + w[2] * values[verts[2]];
}

// ---- build() stage 2: shading fit for de-lighting (texture_shading.cpp) ----

struct ShadingFit {
  bool enabled = false;
  Eigen::Vector4d coef[2] = {Eigen::Vector4d(1, 0, 0, 0), Eigen::Vector4d(1, 0, 0, 0)};
  float gain_mean[2] = {1, 1};  // mean fitted shading over the samples (keeps the exposure)
  float strength[2] = {0, 0};   // |b| / a: front, profile
  float min_gain = 1.0f, max_gain = 1.0f;  // TextureDelightOptions, set by fitShading

  // Factor that divides photo p's (0 front, 1 profile) fitted shading out at normal n.
  float gain(int p, const Vec3f& n) const {
    const double shading = coef[p][0] + coef[p].tail<3>().dot(n.cast<double>());
    return std::clamp(float(gain_mean[p] / std::max(shading, kMinShading)), min_gain, max_gain);
  }
};

// Per photo, luminance ~ a + b . n over a subsample of the skin texels it textures.
ShadingFit fitShading(const TemplateTables& t, const Views& views, const SampleRule& rule);

// ---- build() stage 3: composition (texture_compose.cpp) ----

// The 8-bit texture written in place: at 2048^2 a float working copy would cost more in page
// faults than the whole projection.
inline Vec3f loadTexel(const uint8_t* tex, size_t i) {
  return Vec3f(tex[3 * i], tex[3 * i + 1], tex[3 * i + 2]) * (1.0f / 255.0f);
}
// Round to nearest without a libm call (this runs for every texel channel).
inline uint8_t toByte(float v) { return uint8_t(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); }
inline void storeTexel(uint8_t* tex, size_t i, const Vec3f& c) {
  for (int k = 0; k < 3; ++k) tex[3 * i + k] = toByte(c[k]);
}

// Per coarse cell, sums of log(front) - log(profile) over front texels both photos see.
struct SeamObservations {
  std::vector<float> corr;   // cells*3
  std::vector<float> count;  // cells
};

// Stock colour of a non-skin texel of face f at barycentric w.
Vec3f stockColor(const TemplateTables& t, int f, const Vec3f& w);

// Writes result->texture and result->source for every texel on the mesh: stock parts, photo
// colour by region (the other photo where that fails), false-ear marks. *on_mesh receives the
// number of texels on the mesh.
SeamObservations composeTexels(const TemplateTables& t, const Views& views,
                               const ShadingFit& shading, const SampleRule& rule,
                               TextureResult* result, int* on_mesh);

// ---- build() stages 4-5: seam and fill (texture_seam.cpp) ----

// Texel pairs (row-major indices) straddling the front/side boundary inside one island.
std::vector<std::pair<int32_t, int32_t>> seamPairs(const TemplateTables& t,
                                                   const Raster<uint8_t>& source);
// Mean CIEDE2000 over the pairs; 0 without pairs.
double meanSeamDeltaE(std::span<const std::pair<int32_t, int32_t>> pairs, const Image& texture);
// The same after the side texels' mean CIELAB is moved onto the front texels' (a global colour
// transfer): what remains is not a change of exposure, white balance or overall light between
// the photos, but of the skin itself (another person, a misplaced texture).
double lightTolerantSeamDeltaE(std::span<const std::pair<int32_t, int32_t>> pairs,
                               const Raster<uint8_t>& source, const Image& texture);

// Bilinear read-back of per-cell values (cells*3) at texel (x, y), restricted to cells of the
// texel's island that have a value; false when no such cell is near.
bool upsampleCells(const TemplateTables& t, std::span<const float> cell_value,
                   std::span<const uint8_t> has, int x, int y, int island, Vec3f* out);

// Poisson levelling of the side region: harmonic log-gains, fixed at the observed front -
// profile differences, multiply every side texel. Errors: those of solvePoisson.
Status levelSeam(const TemplateTables& t, SeamObservations obs, TextureResult* result);
// Membrane fill of unseen and false-ear texels from the cells photos (and stock) cover.
// Errors: those of solvePoisson.
Status fillUnseen(const TemplateTables& t, TextureResult* result);

}  // namespace ph::internal

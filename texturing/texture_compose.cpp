// TextureBuilder::build stage 3: every texel on the mesh takes its colour (stock part, or the
// photo of its region, the other photo where that fails) or a mark for the fill stages, and
// front texels both photos see add to the seam statistics.
#include "texturing/internal/texture_stages.h"

namespace ph::internal {
namespace {

Vec3f sampleUv(const Image& img, const Vec2f& uv) {
  const float u = uv.x() - std::floor(uv.x()), v = uv.y() - std::floor(uv.y());
  return sampleBilinear(img, u * img.width, (1.0f - v) * img.height);
}

// Naive side projection of a texel hidden behind the ear, kept only to show what the false
// ear looks like (TextureBuilderOptions::false_ear_fill = false).
Vec3f naiveProfileColor(const View& vs, const int* sv, const Vec3f& w) {
  const Vec3f cc = interpolate(vs.cam, sv, w);
  const Vec2f p = projectToPixel(vs, cc);
  return sampleBilinear(*vs.photo->image, p.x(), p.y());
}

struct TexelChoice {
  TexelSource source = TexelSource::kFilled;
  Vec3f color = Vec3f::Zero();
};

// The region's own photo first, the other photo next, then the fill stages' marks.
TexelChoice choose(bool side, const Sample& sf, const Sample& ss, bool false_ear_fill) {
  if (!side && sf.valid) return {TexelSource::kFront, sf.color};
  if (side && ss.valid) return {TexelSource::kSide, ss.color};
  if (sf.valid) return {TexelSource::kFront, sf.color};
  if (ss.valid) return {TexelSource::kSide, ss.color};
  if (ss.behind_ear && false_ear_fill) return {TexelSource::kFalseEar, Vec3f::Zero()};
  return {};
}

}  // namespace

Vec3f stockColor(const TemplateTables& t, int f, const Vec3f& w) {
  const StockPartOptions& o = t.options.stock;
  const PartKind kind = t.face_kind[f];
  if (kind == PartKind::kEye && !t.head->eye_texture.empty()) {
    const Vec2f* uv = &t.template_uvs[3 * f];
    return sampleUv(t.head->eye_texture, w[0] * uv[0] + w[1] * uv[1] + w[2] * uv[2]);
  }
  if (kind == PartKind::kTeeth) return o.teeth;
  if (kind == PartKind::kTongue) return o.tongue;
  if (kind == PartKind::kEye) return o.eye;
  // Mouth cavity: lip-coloured at the opening, dark at the back.
  const Vec3i& tri = t.tris[f];
  const float d =
      w[0] * t.mouth_depth[tri[0]] + w[1] * t.mouth_depth[tri[1]] + w[2] * t.mouth_depth[tri[2]];
  const float s = std::clamp(d * o.mouth_shade_rate, 0.0f, 1.0f);
  return (1 - s) * o.mouth_opening + s * o.mouth_back;
}

SeamObservations composeTexels(const TemplateTables& t, const Views& views,
                               const ShadingFit& shading, const SampleRule& rule,
                               TextureResult* result, int* on_mesh) {
  const TextureBuilderOptions& o = t.options;
  const int n = o.atlas.size;
  const int stats_mask = o.seam.stats_stride - 1;
  const float eps = o.seam.log_offset;
  SeamObservations obs;
  obs.corr.assign(size_t(t.cw * t.ch) * 3, 0.0f);
  obs.count.assign(size_t(t.cw * t.ch), 0.0f);
  uint8_t* tex = result->texture.pixels.data();
  int counted = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const int f = t.texels.face.at(x, y);
      if (f < 0) continue;
      const size_t i = size_t(y) * n + x;
      ++counted;
      const Vec3f w = t.texels.barycentric(x, y);
      if (t.face_kind[f] != PartKind::kSkin) {
        storeTexel(tex, i, stockColor(t, f, w));
        result->source.data[i] = uint8_t(TexelSource::kStock);
        continue;
      }
      // The profile sees one side; the other side borrows its mirror image.
      const int* tri = t.tris[f].data();
      int sv[3];
      profileVertices(t, f, views.profile_side, sv);
      const bool side = t.side_region[f];
      // Each texel samples its own region's photo; the other photo only when that fails, and
      // on the stats lattice of front texels for the seam's front - profile statistics.
      Sample sf, ss;
      if (side) {
        ss = sampleView(views.profile, sv, w, rule);
        if (!ss.valid) sf = sampleView(views.front, tri, w, rule);
      } else {
        sf = sampleView(views.front, tri, w, rule);
        if (!sf.valid || ((x | y) & stats_mask) == 0) ss = sampleView(views.profile, sv, w, rule);
      }
      if (shading.enabled) {
        if (sf.valid) sf.color *= shading.gain(0, interpolate(views.normals, tri, w));
        if (ss.valid) ss.color *= shading.gain(1, interpolate(views.normals, sv, w));
      }
      TexelChoice c = choose(side, sf, ss, o.false_ear_fill);
      if (!side && sf.valid && ss.valid) {
        const int cc = t.texelCell(i);
        for (int k = 0; k < 3; ++k)
          obs.corr[3 * cc + k] += std::log(sf.color[k] + eps) - std::log(ss.color[k] + eps);
        obs.count[cc] += 1.0f;
      }
      if (c.source == TexelSource::kFilled && ss.behind_ear)
        c = {TexelSource::kSide, naiveProfileColor(views.profile, sv, w)};
      result->source.data[i] = uint8_t(c.source);
      if (c.source == TexelSource::kFront || c.source == TexelSource::kSide)
        storeTexel(tex, i, c.color);
    }
  *on_mesh = counted;
  return obs;
}

}  // namespace ph::internal

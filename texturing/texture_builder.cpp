#include "texturing/texture_builder.h"

#include <time.h>

#include <chrono>

#include "texturing/internal/texture_stages.h"

namespace ph {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}
// CPU time of the calling thread: the honest single-thread cost on a shared machine.
double threadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

Status invalid(const std::string& message) {
  return makeError(ErrorCode::kInvalidArgument, message);
}

bool isPowerOfTwo(int v) { return v > 0 && (v & (v - 1)) == 0; }

// Fractions of the texels on the mesh per source; TEXTURE_FAILED when no photo texel exists.
Status countSources(const Raster<uint8_t>& source, int on_mesh, TextureStats* st) {
  int counts[6] = {0, 0, 0, 0, 0, 0};
  for (const uint8_t s : source.data) ++counts[s];
  const double total = std::max(1, on_mesh);
  st->coverage_front = counts[int(TexelSource::kFront)] / total;
  st->coverage_side = counts[int(TexelSource::kSide)] / total;
  st->coverage_filled = counts[int(TexelSource::kFilled)] / total;
  st->coverage_false_ear = counts[int(TexelSource::kFalseEar)] / total;
  st->coverage_stock = counts[int(TexelSource::kStock)] / total;
  st->false_ear_texels = counts[int(TexelSource::kFalseEar)];
  if (counts[int(TexelSource::kFront)] + counts[int(TexelSource::kSide)] == 0)
    return makeError(ErrorCode::kTextureFailed,
                     "texture: neither photo sees any of the head's skin");
  return {};
}

}  // namespace

Status TexturePartitionOptions::check() const {
  if (smoothing_passes < 0 || smoothing_passes > 16)
    return invalid("partition smoothing_passes must be in 0..16");
  if (!(to_front_fraction >= 0.0f && to_front_fraction < 0.5f))
    return invalid("partition to_front_fraction must be in [0, 0.5)");
  if (!(to_side_fraction > 0.5f && to_side_fraction <= 1.0f))
    return invalid("partition to_side_fraction must be in (0.5, 1]");
  if (min_neighbours < 1 || min_neighbours > 16)
    return invalid("partition min_neighbours must be in 1..16");
  return {};
}

Status TextureSeamOptions::check() const {
  if (!(log_offset > 0.0f && log_offset <= 0.5f))
    return invalid("seam log_offset must be in (0, 0.5]");
  if (!isPowerOfTwo(stats_stride) || stats_stride > 8)
    return invalid("seam stats_stride must be 1, 2, 4 or 8");
  if (!(min_observations > 0.0f)) return invalid("seam min_observations must be > 0");
  if (link_samples_per_cell < 1 || link_samples_per_cell > 16)
    return invalid("seam link_samples_per_cell must be in 1..16");
  return {};
}

Status TextureFillOptions::check() const {
  if (!(min_seen_fraction > 0.0f && min_seen_fraction <= 1.0f))
    return invalid("fill min_seen_fraction must be in (0, 1]");
  return {};
}

Status TextureDelightOptions::check() const {
  if (sample_stride < 1 || sample_stride > 16)
    return invalid("delight sample_stride must be in 1..16");
  if (iterations < 1 || iterations > 16) return invalid("delight iterations must be in 1..16");
  if (!(first_reject > 0.0 && first_reject <= 1.0))
    return invalid("delight first_reject must be in (0, 1]");
  if (!(reject > 0.0 && reject <= 1.0)) return invalid("delight reject must be in (0, 1]");
  if (!(min_samples >= 4.0)) return invalid("delight min_samples must be >= 4");
  if (!(min_gain > 0.0f && min_gain <= 1.0f)) return invalid("delight min_gain must be in (0, 1]");
  if (!(max_gain >= 1.0f)) return invalid("delight max_gain must be >= 1");
  return {};
}

Status StockPartOptions::check() const {
  for (const Vec3f* c : {&teeth, &tongue, &eye, &mouth_opening, &mouth_back})
    if (!(c->minCoeff() >= 0.0f && c->maxCoeff() <= 1.0f))
      return invalid("stock part colours must be in [0, 1]");
  if (!(mouth_shade_rate > 0.0f)) return invalid("stock mouth_shade_rate must be > 0");
  return {};
}

Status TextureBuilderOptions::check() const {
  PH_RETURN_IF_ERROR(atlas.check());
  if (!(min_view_cos > 0.0f && min_view_cos < 1.0f))
    return invalid("min_view_cos must be in (0, 1)");
  if (!(depth_tolerance >= 0.0f && depth_tolerance < 0.1f))
    return invalid("depth_tolerance must be in [0, 0.1)");
  if (!(depth_slope_px >= 0.0f && depth_slope_px <= 8.0f))
    return invalid("depth_slope_px must be in [0, 8]");
  if (!(split_angle_deg > 5.0f && split_angle_deg < 85.0f))
    return invalid("split_angle_deg must be in (5, 85)");
  PH_RETURN_IF_ERROR(partition.check());
  if (visibility_px < 64 || visibility_px > 8192)
    return invalid("visibility_px must be in 64..8192");
  if (mask_inset_px < 0 || mask_inset_px > 16) return invalid("mask_inset_px must be in 0..16");
  if (solve_cell_px < 0 || solve_cell_px > atlas.size / 16)
    return invalid("solve_cell_px must be in 0..size/16");
  if (solve_grid < 16 || solve_grid > 1024) return invalid("solve_grid must be in 16..1024");
  PH_RETURN_IF_ERROR(seam.check());
  PH_RETURN_IF_ERROR(fill.check());
  PH_RETURN_IF_ERROR(delight_fit.check());
  PH_RETURN_IF_ERROR(stock.check());
  return {};
}

struct TextureBuilder::Impl : internal::TemplateTables {};

TextureBuilder::TextureBuilder() : impl_(std::make_unique<Impl>()) {}
TextureBuilder::TextureBuilder(TextureBuilder&&) noexcept = default;
TextureBuilder& TextureBuilder::operator=(TextureBuilder&&) noexcept = default;
TextureBuilder::~TextureBuilder() = default;
const Atlas& TextureBuilder::atlas() const { return impl_->atlas; }
const TexelMap& TextureBuilder::texels() const { return impl_->texels; }
const std::vector<uint8_t>& TextureBuilder::sideRegion() const { return impl_->side_region; }
const std::vector<uint8_t>& TextureBuilder::earFaces() const { return impl_->ear_face; }

Expected<TextureBuilder> TextureBuilder::create(const TemplateHead& head,
                                                const TextureBuilderOptions& options) {
  auto tables = internal::buildTemplateTables(head, options);
  if (!tables) return tables.error();
  TextureBuilder b;
  static_cast<internal::TemplateTables&>(*b.impl_) = std::move(*tables);
  return b;
}

// Views -> shading fit (optional) -> composition -> seam levelling -> fill -> statistics.
Expected<TextureResult> TextureBuilder::build(const Mesh& fitted, const TexturePhoto& front,
                                              const TexturePhoto& profile) const {
  const Impl& m = *impl_;
  const auto t_start = Clock::now();
  const double cpu_start = threadCpuMs();
  if (fitted.numVertices() != m.nv || fitted.numFaces() != m.nf)
    return makeError(ErrorCode::kInvalidMesh,
                     "texture: the mesh does not have the template's topology");
  PH_RETURN_IF_ERROR(internal::checkPhoto(front, "front"));
  PH_RETURN_IF_ERROR(internal::checkPhoto(profile, "profile"));
  const int n = m.options.atlas.size;
  TextureResult result;
  TextureStats& st = result.stats;
  st.atlas_fill = m.atlas.fill;
  result.corner_uvs = m.atlas.corner_uvs;
  result.texture = Image(n, n, 3, 0);
  result.source = Raster<uint8_t>(n, n, uint8_t(TexelSource::kNone));

  double cpu_t = threadCpuMs();
  auto views = internal::prepareViews(fitted, front, profile, m.options);
  if (!views) return views.error();
  st.ms_visibility = threadCpuMs() - cpu_t;

  cpu_t = threadCpuMs();
  const auto rule = internal::SampleRule::of(m.options, &m.ear_face);
  const internal::ShadingFit shading = internal::fitShading(m, *views, rule);
  st.delight_front_strength = shading.strength[0];
  st.delight_profile_strength = shading.strength[1];
  int on_mesh = 0;
  internal::SeamObservations obs =
      internal::composeTexels(m, *views, shading, rule, &result, &on_mesh);
  st.ms_projection = threadCpuMs() - cpu_t;

  const auto pairs = internal::seamPairs(m, result.source);
  st.seam_pairs = int(pairs.size());
  st.seam_delta_e_before = internal::meanSeamDeltaE(pairs, result.texture);
  st.seam_delta_e_transferred =
      internal::lightTolerantSeamDeltaE(pairs, result.source, result.texture);
  cpu_t = threadCpuMs();
  if (m.options.seam_blend) PH_RETURN_IF_ERROR(internal::levelSeam(m, std::move(obs), &result));
  st.seam_delta_e_after = internal::meanSeamDeltaE(pairs, result.texture);
  st.ms_seam = threadCpuMs() - cpu_t;

  cpu_t = threadCpuMs();
  PH_RETURN_IF_ERROR(internal::fillUnseen(m, &result));
  st.ms_fill = threadCpuMs() - cpu_t;

  PH_RETURN_IF_ERROR(countSources(result.source, on_mesh, &st));
  st.ms_total = msSince(t_start);
  st.cpu_ms_total = threadCpuMs() - cpu_start;
  return result;
}

}  // namespace ph

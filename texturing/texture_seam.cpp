// TextureBuilder::build stages 4 and 5 on the coarse grid: the Poisson seam levelling of the
// side region, and the membrane fill of texels no photo saw (and of the false ear).
#include "texturing/color.h"
#include "texturing/internal/texture_stages.h"

namespace ph::internal {

std::vector<std::pair<int32_t, int32_t>> seamPairs(const TemplateTables& t,
                                                   const Raster<uint8_t>& source) {
  const int n = t.texels.width;
  const size_t nt = size_t(n) * n;
  const uint8_t front = uint8_t(TexelSource::kFront), side = uint8_t(TexelSource::kSide);
  std::vector<std::pair<int32_t, int32_t>> pairs;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const size_t i = size_t(y) * n + x;
      const uint8_t a = source.data[i];
      if (a != front && a != side) continue;
      if (!t.texels.inside.data[i]) continue;
      for (const size_t j : {i + 1, i + size_t(n)}) {
        if ((j == i + 1 && x + 1 >= n) || j >= nt || !t.texels.inside.data[j]) continue;
        const uint8_t b = source.data[j];
        if (!((a == front && b == side) || (a == side && b == front))) continue;
        if (t.atlas.face_island[t.texels.face.data[i]] !=
            t.atlas.face_island[t.texels.face.data[j]])
          continue;
        pairs.push_back({int32_t(i), int32_t(j)});
      }
    }
  return pairs;
}

double meanSeamDeltaE(std::span<const std::pair<int32_t, int32_t>> pairs, const Image& texture) {
  const uint8_t* tex = texture.pixels.data();
  double sum = 0.0;
  for (const auto& [i, j] : pairs)
    sum += ciede2000(srgb8ToLab(tex + 3 * size_t(i)), srgb8ToLab(tex + 3 * size_t(j)));
  return pairs.empty() ? 0.0 : sum / double(pairs.size());
}

double lightTolerantSeamDeltaE(std::span<const std::pair<int32_t, int32_t>> pairs,
                               const Raster<uint8_t>& source, const Image& texture) {
  if (pairs.empty()) return 0.0;
  const uint8_t* tex = texture.pixels.data();
  const uint8_t front = uint8_t(TexelSource::kFront);
  std::vector<std::pair<Lab, Lab>> lab;  // (front, side)
  lab.reserve(pairs.size());
  double shift[3] = {0, 0, 0};
  for (auto [i, j] : pairs) {
    if (source.data[size_t(i)] != front) std::swap(i, j);
    const Lab f = srgb8ToLab(tex + 3 * size_t(i)), s = srgb8ToLab(tex + 3 * size_t(j));
    shift[0] += f.l - s.l, shift[1] += f.a - s.a, shift[2] += f.b - s.b;
    lab.emplace_back(f, s);
  }
  for (double& d : shift) d /= double(pairs.size());
  double sum = 0.0;
  for (const auto& [f, s] : lab)
    sum += ciede2000(f, Lab{s.l + shift[0], s.a + shift[1], s.b + shift[2]});
  return sum / double(pairs.size());
}

bool upsampleCells(const TemplateTables& t, std::span<const float> cell_value,
                   std::span<const uint8_t> has, int x, int y, int island, Vec3f* out) {
  const float gx = (x + 0.5f) / t.cell - 0.5f, gy = (y + 0.5f) / t.cell - 0.5f;
  const int x0 = int(std::floor(gx)), y0 = int(std::floor(gy));
  const float tx = gx - x0, ty = gy - y0;
  Vec3f sum = Vec3f::Zero();
  float wsum = 0.0f;
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const int cx = x0 + dx, cy = y0 + dy;
      if (cx < 0 || cy < 0 || cx >= t.cw || cy >= t.ch) continue;
      const int c = cy * t.cw + cx;
      if (!has[c] || t.graph.label[c] != island) continue;
      const float wt = (dx ? tx : 1 - tx) * (dy ? ty : 1 - ty) + kUpsampleWeightFloor;
      sum += wt * Vec3f(cell_value[3 * c], cell_value[3 * c + 1], cell_value[3 * c + 2]);
      wsum += wt;
    }
  if (wsum <= 0.0f) {  // no same-island cell among the four: take this texel's own cell
    const int c = (y / t.cell) * t.cw + x / t.cell;
    if (!has[c]) return false;
    *out = Vec3f(cell_value[3 * c], cell_value[3 * c + 1], cell_value[3 * c + 2]);
    return true;
  }
  *out = sum / wsum;
  return true;
}

// Seam: the correction field c is harmonic on the texture domain and equals
// log(front) - log(profile) where both photos see the front region. Profile texels are
// multiplied by exp(c): light differences are gains, so hair and skin get the same relative
// correction. Where the photos agree c = 0; at the seam it removes the colour step, and it
// is smooth inside the side region (Neumann at chart borders, continuous across UV seams
// through the links). Solving for log-colour with the front fixed is the gradient-domain
// blend whose guidance field is the profile's own gradient.
Status levelSeam(const TemplateTables& t, SeamObservations obs, TextureResult* result) {
  const int cells = t.cw * t.ch, n = t.texels.width;
  const float eps = t.options.seam.log_offset;
  std::vector<float>& corr = obs.corr;
  const std::vector<float>& count = obs.count;
  std::vector<uint8_t> fixed(cells, 0), has(cells, 0);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double mean_n = 0;
  for (int c = 0; c < cells; ++c) {
    if (t.graph.label[c] < 0) continue;
    has[c] = 1;
    if (count[c] >= t.options.seam.min_observations) {
      fixed[c] = 1;
      for (int k = 0; k < 3; ++k) corr[3 * c + k] /= count[c];
      mean += Eigen::Vector3d(corr[3 * c], corr[3 * c + 1], corr[3 * c + 2]) * count[c];
      mean_n += count[c];
    }
  }
  if (mean_n > 0) mean /= mean_n;
  // Components the front never reaches get the average offset.
  for (int c = 0; c < cells; ++c)
    if (has[c] && !fixed[c])
      for (int k = 0; k < 3; ++k) corr[3 * c + k] = float(mean[k]);
  auto solved = solvePoisson(t.graph, fixed, 3, corr);
  if (!solved) return solved.error();
  // Gains per cell; interpolating them instead of c saves an exp per texel (c is smooth).
  for (float& v : corr) v = std::exp(v);
  uint8_t* tex = result->texture.pixels.data();
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const size_t i = size_t(y) * n + x;
      if (result->source.data[i] != uint8_t(TexelSource::kSide)) continue;
      Vec3f gain;
      if (!upsampleCells(t, corr, has, x, y, t.atlas.face_island[t.texels.face.data[i]], &gain))
        continue;
      storeTexel(
          tex, i,
          (loadTexel(tex, i) + Vec3f::Constant(eps)).cwiseProduct(gain) - Vec3f::Constant(eps));
    }
  return {};
}

// Fill: a membrane (Laplace) interpolation on the coarse grid from every cell with enough
// photo texels; texels no photo saw, and those behind the ear, read it back.
Status fillUnseen(const TemplateTables& t, TextureResult* result) {
  const int cells = t.cw * t.ch, n = t.texels.width;
  const size_t nt = size_t(n) * n;
  const uint8_t* source = result->source.data.data();
  uint8_t* tex = result->texture.pixels.data();
  std::vector<float> value(size_t(cells) * 3, 0.0f), count(cells, 0.0f), total(cells, 0.0f);
  for (size_t i = 0; i < nt; ++i) {
    const int c = t.texelCell(i);
    if (c < 0) continue;
    total[c] += 1.0f;
    const uint8_t s = source[i];
    if (s != uint8_t(TexelSource::kFront) && s != uint8_t(TexelSource::kSide) &&
        s != uint8_t(TexelSource::kStock))
      continue;
    for (int k = 0; k < 3; ++k) value[3 * c + k] += tex[3 * i + k] * (1.0f / 255.0f);
    count[c] += 1.0f;
  }
  std::vector<uint8_t> fixed(cells, 0), has(cells, 0);
  for (int c = 0; c < cells; ++c) {
    if (t.graph.label[c] < 0) continue;
    if (count[c] > 0.0f && count[c] >= t.options.fill.min_seen_fraction * total[c]) {
      fixed[c] = 1;
      for (int k = 0; k < 3; ++k) value[3 * c + k] /= count[c];
    }
  }
  auto solved = solvePoisson(t.graph, fixed, 3, value);
  if (!solved) return solved.error();
  for (int c = 0; c < cells; ++c) has[c] = t.graph.label[c] >= 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const size_t i = size_t(y) * n + x;
      const uint8_t s = source[i];
      if (s != uint8_t(TexelSource::kFilled) && s != uint8_t(TexelSource::kFalseEar)) continue;
      Vec3f c;
      if (!upsampleCells(t, value, has, x, y, t.atlas.face_island[t.texels.face.data[i]], &c))
        continue;
      storeTexel(tex, i, c);
    }
  return {};
}

}  // namespace ph::internal

// TextureBuilder::build stage 2 (optional): the shading fit that de-lighting divides out.
// Fitted before the composition so that every later stage, seam statistics included, sees
// de-lit colours.
#include "texturing/internal/texture_stages.h"

namespace ph::internal {
namespace {

// Luminance of gamma-encoded RGB, good enough for a shading fit.
float luma(const Vec3f& c) { return kLumaR * c.x() + kLumaG * c.y() + kLumaB * c.z(); }

using ShadeSamples = std::vector<std::pair<Vec3f, float>>;  // (normal, luma)

// Skin texels on the sample lattice, front region from the front photo and side region from
// the profile (the normal as the profile camera saw it: on the mirrored side the mirror's).
void collectShadeSamples(const TemplateTables& t, const Views& views, const SampleRule& rule,
                         ShadeSamples samples[2]) {
  const int n = t.options.atlas.size, stride = t.options.delight_fit.sample_stride;
  for (int y = 0; y < n; y += stride)
    for (int x = 0; x < n; x += stride) {
      const int f = t.texels.face.at(x, y);
      if (f < 0 || t.face_kind[f] != PartKind::kSkin) continue;
      const Vec3f w = t.texels.barycentric(x, y);
      const Vec3i& tri = t.tris[f];
      if (!t.side_region[f]) {
        const Sample sf = sampleView(views.front, tri.data(), w, rule);
        if (sf.valid)
          samples[0].push_back({interpolate(views.normals, tri.data(), w), luma(sf.color)});
      } else {
        int sv[3];
        profileVertices(t, f, views.profile_side, sv);
        const Sample ss = sampleView(views.profile, sv, w, rule);
        if (ss.valid) samples[1].push_back({interpolate(views.normals, sv, w), luma(ss.color)});
      }
    }
}

// Iteratively reweighted: texels far from the fit (hair, brows, lips: other albedos) drop
// out, so the fit follows the skin's shading only.
Eigen::Vector4d fitLuma(const ShadeSamples& samples, const TextureDelightOptions& o) {
  Eigen::Vector4d coef(1, 0, 0, 0);
  for (int iter = 0; iter < o.iterations; ++iter) {
    Eigen::Matrix4d ata = Eigen::Matrix4d::Zero();
    Eigen::Vector4d atb = Eigen::Vector4d::Zero();
    for (const auto& [nn, l] : samples) {
      const Eigen::Vector4d a(1, nn.x(), nn.y(), nn.z());
      if (iter > 0) {
        const double pred = coef.dot(a);
        if (pred <= kMinShading ||
            std::abs(l / pred - 1.0) > (iter == 1 ? o.first_reject : o.reject))
          continue;
      }
      ata += a * a.transpose();
      atb += a * double(l);
    }
    if (ata(0, 0) < o.min_samples) break;
    coef = ata.ldlt().solve(atb);
  }
  return coef;
}

}  // namespace

ShadingFit fitShading(const TemplateTables& t, const Views& views, const SampleRule& rule) {
  ShadingFit fit;
  const TextureDelightOptions& o = t.options.delight_fit;
  fit.min_gain = o.min_gain;
  fit.max_gain = o.max_gain;
  if (!t.options.delight) return fit;
  fit.enabled = true;
  ShadeSamples samples[2];
  collectShadeSamples(t, views, rule, samples);
  for (int p = 0; p < 2; ++p) {
    fit.coef[p] = fitLuma(samples[p], o);
    const double a = fit.coef[p][0];
    // No albedo term (an empty or black fit): no strength to report.
    fit.strength[p] = a > 1e-6 ? float(fit.coef[p].tail<3>().norm() / a) : 0.0f;
    // Reference: the mean fitted shading over the samples, so the overall exposure stays.
    double mean_shading = 0.0;
    for (const auto& [nn, l] : samples[p])
      mean_shading += fit.coef[p][0] + fit.coef[p].tail<3>().dot(nn.cast<double>());
    fit.gain_mean[p] = samples[p].empty() ? 1.0f : float(mean_shading / samples[p].size());
  }
  return fit;
}

}  // namespace ph::internal

#include "texturing/texture_builder.h"

#include <gtest/gtest.h>

#include <iostream>
#include <map>

#include "render/renderer.h"
#include "synthetic_head.h"

namespace ph {
namespace {

using testing::SyntheticHead;

using testing::Photos;
using testing::renderPhotos;

Vec3f texel(const Image& img, size_t i) { return testing::texelColor(img, i); }

// The truth colour of every atlas texel, from its 3D point.
Vec3f truthAt(const TextureBuilder& b, const SyntheticHead& s, size_t i) {
  return testing::truthAtTexel(b.texels(), s, i);
}

TextureBuilderOptions smallOptions() {
  TextureBuilderOptions o;
  o.atlas.size = 1024;
  return o;
}

TEST(TextureBuilder, ReconstructsKnownTextureWhereSeen) {
  const SyntheticHead s = testing::makeSyntheticHead();
  const Photos p = renderPhotos(s);
  auto b = TextureBuilder::create(s.head, smallOptions());
  ASSERT_TRUE(b.ok()) << b.error().toString();
  auto r = b->build(s.head.mesh, {&p.front, p.front_cam}, {&p.profile, p.profile_cam});
  ASSERT_TRUE(r.ok()) << r.error().toString();
  EXPECT_GT(r->stats.coverage_front, 0.15);
  EXPECT_GT(r->stats.coverage_side, 0.15);
  // Both sides of the head get profile texels: the far side through the mirror.
  int side_left = 0, side_right = 0;
  double err_front = 0, err_side = 0;
  int n_front = 0, n_side = 0;
  const auto pos = s.head.mesh.positions();
  for (size_t i = 0; i < r->source.data.size(); ++i) {
    const auto src = TexelSource(r->source.data[i]);
    if (!b->texels().inside.data[i]) continue;
    const double e = (texel(r->texture, i) - truthAt(*b, s, i)).cwiseAbs().mean();
    if (src == TexelSource::kFront) err_front += e, ++n_front;
    if (src == TexelSource::kSide) {
      err_side += e, ++n_side;
      const int f = b->texels().face.data[i];
      (pos[s.head.mesh.triangles()[f][0]].x() > 0 ? side_left : side_right)++;
    }
  }
  std::cout << "coverage front " << r->stats.coverage_front << " side " << r->stats.coverage_side
            << " filled " << r->stats.coverage_filled << " err front " << err_front / n_front
            << " side " << err_side / n_side << " ms " << r->stats.ms_total << " vis "
            << r->stats.ms_visibility << " proj " << r->stats.ms_projection << " seam "
            << r->stats.ms_seam << " fill " << r->stats.ms_fill << " cpu " << r->stats.cpu_ms_total
            << "\n";
  EXPECT_GT(side_left, 1000);
  EXPECT_GT(side_right, 1000);
  // Mean absolute error per channel: photo resolution (1 mm pixels) limits it, not the method.
  EXPECT_LT(err_front / n_front, 0.03);
  EXPECT_LT(err_side / n_side, 0.03);
}

// A head mask two pixels too generous, over a blue background, and a fitted mesh 2% larger than
// the photographed head (a fit's silhouette error): the rim pixels the mask takes in are
// background, and the mesh's silhouette projects onto them. With the default inset almost no
// skin texel takes the blue; without it, texels along the silhouettes do (the README demo's
// neck and crown showed light streaks).
TEST(TextureBuilder, MaskEdgePixelsDoNotTexture) {
  const SyntheticHead s = testing::makeSyntheticHead();
  Photos p = renderPhotos(s);
  Raster<uint8_t> masks[2];
  for (int view = 0; view < 2; ++view) {
    Image& img = view == 0 ? p.front : p.profile;
    const Camera& cam = view == 0 ? p.front_cam : p.profile_cam;
    RenderOptions ro;
    const Raster<uint8_t> inside = renderMesh(s.head.mesh, cam, ro)->mask;
    Raster<uint8_t>& mask = masks[view];
    mask = Raster<uint8_t>(inside.width, inside.height, 0);
    for (int y = 0; y < mask.height; ++y)
      for (int x = 0; x < mask.width; ++x) {
        bool near = false;
        for (int dy = -2; dy <= 2; ++dy)
          for (int dx = -2; dx <= 2; ++dx)
            near = near || (inside.contains(x + dx, y + dy) && inside.at(x + dx, y + dy) >= 128);
        if (!near) continue;
        mask.at(x, y) = 255;
        if (inside.at(x, y) < 128) {  // the rim: background under the mask
          uint8_t* px = img.pixel(x, y);
          px[0] = 0, px[1] = 0, px[2] = 255;
        }
      }
  }
  Mesh fitted = s.head.mesh;
  {
    const auto rest = s.head.mesh.positions();
    const Vec3f c = s.head.mesh.bounds().center();
    std::vector<Vec3f> larger;
    for (const Vec3f& q : rest) larger.push_back(c + 1.02f * (q - c));
    fitted.setPositions(larger);
  }
  const auto blueTexels = [&](int inset) {
    TextureBuilderOptions o = smallOptions();
    o.mask_inset_px = inset;
    auto b = TextureBuilder::create(s.head, o);
    EXPECT_TRUE(b.ok()) << b.error().toString();
    auto r = b->build(fitted, {&p.front, p.front_cam, &masks[0]},
                      {&p.profile, p.profile_cam, &masks[1]});
    EXPECT_TRUE(r.ok()) << r.error().toString();
    int blue = 0;
    for (size_t i = 0; i < r->source.data.size(); ++i) {
      const auto src = TexelSource(r->source.data[i]);
      if (src != TexelSource::kFront && src != TexelSource::kSide) continue;
      const Vec3f c = texel(r->texture, i), truth = truthAt(*b, s, i);
      // Where the truth is skin (redder than blue; the ears' checkerboard is not).
      blue += truth.x() > truth.z() + 0.1f && c.z() > c.x() + 0.05f;
    }
    return blue;
  };
  const int leaked = blueTexels(0);
  const int kept = blueTexels(TextureBuilderOptions{}.mask_inset_px);
  std::cout << "blue photo texels: inset 0 " << leaked << ", default " << kept << "\n";
  EXPECT_GT(leaked, 100);
  EXPECT_LT(kept, leaked / 20);
}

TEST(TextureBuilder, PoissonSeamRemovesLightingStep) {
  const SyntheticHead s = testing::makeSyntheticHead();
  const Photos p = renderPhotos(s, Vec3f(1.12f, 0.96f, 0.85f));
  TextureBuilderOptions on = smallOptions(), off = smallOptions();
  off.seam_blend = false;
  auto b_on = TextureBuilder::create(s.head, on);
  auto b_off = TextureBuilder::create(s.head, off);
  ASSERT_TRUE(b_on.ok() && b_off.ok());
  auto r_on = b_on->build(s.head.mesh, {&p.front, p.front_cam}, {&p.profile, p.profile_cam});
  auto r_off = b_off->build(s.head.mesh, {&p.front, p.front_cam}, {&p.profile, p.profile_cam});
  ASSERT_TRUE(r_on.ok() && r_off.ok());
  std::cout << "seam dE before " << r_on->stats.seam_delta_e_before << " after "
            << r_on->stats.seam_delta_e_after << " pairs " << r_on->stats.seam_pairs << "\n";
  EXPECT_GT(r_on->stats.seam_pairs, 100);
  EXPECT_GT(r_off->stats.seam_delta_e_after, 4.0);  // the cast is visible without blending
  EXPECT_NEAR(r_on->stats.seam_delta_e_before, r_off->stats.seam_delta_e_after, 1e-6);
  EXPECT_LT(r_on->stats.seam_delta_e_after, 2.0);
  EXPECT_LT(r_on->stats.seam_delta_e_after, 0.5 * r_on->stats.seam_delta_e_before);
  // Levelled profile texels are closer to the truth than the raw ones.
  double e_on = 0, e_off = 0;
  int count = 0;
  for (size_t i = 0; i < r_on->source.data.size(); ++i) {
    if (TexelSource(r_on->source.data[i]) != TexelSource::kSide || !b_on->texels().inside.data[i])
      continue;
    const Vec3f truth = truthAt(*b_on, s, i);
    e_on += (texel(r_on->texture, i) - truth).cwiseAbs().mean();
    e_off += (texel(r_off->texture, i) - truth).cwiseAbs().mean();
    ++count;
  }
  ASSERT_GT(count, 1000);
  EXPECT_LT(e_on / count, 0.6 * e_off / count);
}

// Pearson correlation of two equally long series (per channel, averaged).
double correlation(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b) {
  double total = 0;
  for (int k = 0; k < 3; ++k) {
    double ma = 0, mb = 0;
    for (size_t i = 0; i < a.size(); ++i) ma += a[i][k], mb += b[i][k];
    ma /= a.size(), mb /= b.size();
    double sab = 0, saa = 0, sbb = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      sab += (a[i][k] - ma) * (b[i][k] - mb);
      saa += (a[i][k] - ma) * (a[i][k] - ma);
      sbb += (b[i][k] - mb) * (b[i][k] - mb);
    }
    total += saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
  }
  return total / 3;
}

TEST(TextureBuilder, FalseEarIsInpaintedNotCopied) {
  const SyntheticHead s = testing::makeSyntheticHead();
  const Photos p = renderPhotos(s);
  TextureBuilderOptions on = smallOptions(), off = smallOptions();
  off.false_ear_fill = false;
  auto b_on = TextureBuilder::create(s.head, on);
  auto b_off = TextureBuilder::create(s.head, off);
  ASSERT_TRUE(b_on.ok() && b_off.ok());
  auto r_on = b_on->build(s.head.mesh, {&p.front, p.front_cam}, {&p.profile, p.profile_cam});
  auto r_off = b_off->build(s.head.mesh, {&p.front, p.front_cam}, {&p.profile, p.profile_cam});
  ASSERT_TRUE(r_on.ok() && r_off.ok());
  EXPECT_GT(r_on->stats.false_ear_texels, 2000);
  // Behind-the-ear texels: what the naive projection puts there is the ear's pattern.
  std::vector<Vec3f> ours, naive, truth;
  for (size_t i = 0; i < r_on->source.data.size(); ++i) {
    if (TexelSource(r_on->source.data[i]) != TexelSource::kFalseEar) continue;
    ours.push_back(texel(r_on->texture, i));
    naive.push_back(texel(r_off->texture, i));
    truth.push_back(truthAt(*b_on, s, i));
  }
  ASSERT_GT(ours.size(), 2000u);
  double err_ours = 0, err_naive = 0;
  for (size_t i = 0; i < ours.size(); ++i) {
    err_ours += (ours[i] - truth[i]).cwiseAbs().mean();
    err_naive += (naive[i] - truth[i]).cwiseAbs().mean();
  }
  std::cout << "false ear texels " << ours.size() << " corr " << correlation(ours, naive)
            << " err ours " << err_ours / ours.size() << " naive " << err_naive / ours.size()
            << "\n";
  EXPECT_LT(std::abs(correlation(ours, naive)), 0.3);  // no trace of the checkerboard
  EXPECT_LT(err_ours / ours.size(), 0.1);              // close to the hidden skin
  EXPECT_GT(err_naive / ours.size(), 0.2);             // while the naive copy is far off
}

TEST(TextureBuilder, RejectsBadInputs) {
  const SyntheticHead s = testing::makeSyntheticHead(12, 16, 64);
  TextureBuilderOptions o = smallOptions();
  o.min_view_cos = 0.0f;
  EXPECT_EQ(TextureBuilder::create(s.head, o).code(), ErrorCode::kInvalidArgument);
  auto b = TextureBuilder::create(s.head, smallOptions());
  ASSERT_TRUE(b.ok());
  Image img(64, 64, 3);
  const Camera cam = Camera::orbitOrthographic(0, 0, Vec3f::Zero(), 300.0f, 32, 32);
  EXPECT_EQ(b->build(s.head.mesh, {&img, cam}, {&img, cam}).code(), ErrorCode::kInvalidArgument);
  auto other = Mesh::create({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
  const Camera ok_cam = Camera::orbitOrthographic(0, 0, Vec3f::Zero(), 300.0f, 64, 64);
  EXPECT_EQ(b->build(*other, {&img, ok_cam}, {&img, ok_cam}).code(), ErrorCode::kInvalidMesh);
}

}  // namespace
}  // namespace ph

namespace ph {
namespace {

// De-lighting: photos with strong directional shading; dividing the fitted shading out brings
// the texture closer to the unlit truth.
TEST(TextureBuilder, DelightingReducesBakedShading) {
  const SyntheticHead s = testing::makeSyntheticHead();
  Photos p;
  p.front_cam = Camera::orbitOrthographic(0, 0, Vec3f::Zero(), 1000.0f, 256, 256);
  p.profile_cam = Camera::orbitOrthographic(90, 0, Vec3f::Zero(), 1000.0f, 256, 256);
  RenderOptions ro;
  ro.light.ambient = 0.45f;
  ro.light.diffuse = 0.55f;
  ro.light.direction = Vec3f(0.2f, 0.9f, 0.4f).normalized();  // from above: top bright, chin dark
  ro.default_material.texture = &s.truth;
  p.front = renderMesh(s.head.mesh, p.front_cam, ro)->color;
  p.profile = renderMesh(s.head.mesh, p.profile_cam, ro)->color;
  TextureBuilderOptions off = smallOptions(), on = smallOptions();
  on.delight = true;
  auto b_off = TextureBuilder::create(s.head, off);
  auto b_on = TextureBuilder::create(s.head, on);
  ASSERT_TRUE(b_off.ok() && b_on.ok());
  auto r_off = b_off->build(s.head.mesh, {&p.front, p.front_cam}, {&p.profile, p.profile_cam});
  auto r_on = b_on->build(s.head.mesh, {&p.front, p.front_cam}, {&p.profile, p.profile_cam});
  ASSERT_TRUE(r_off.ok() && r_on.ok());
  EXPECT_GT(r_on->stats.delight_front_strength, 0.2f);
  EXPECT_EQ(r_off->stats.delight_front_strength, 0.0f);
  // Compare after removing each texture's mean gain: de-lighting fixes shading, not exposure.
  auto relativeError = [&](const TextureBuilder& b, const TextureResult& r) {
    std::vector<double> ratio;
    double sum_t = 0, sum_r = 0;
    std::vector<std::pair<double, double>> pairs;
    for (size_t i = 0; i < r.source.data.size(); ++i) {
      const auto src = TexelSource(r.source.data[i]);
      if ((src != TexelSource::kFront && src != TexelSource::kSide) || !b.texels().inside.data[i])
        continue;
      const double t = truthAt(b, s, i).mean(), v = texel(r.texture, i).mean();
      pairs.push_back({t, v});
      sum_t += t, sum_r += v;
    }
    const double gain = sum_t / sum_r;
    double err = 0;
    for (const auto& [t, v] : pairs) err += std::abs(t - gain * v);
    return err / pairs.size();
  };
  const double e_off = relativeError(*b_off, *r_off), e_on = relativeError(*b_on, *r_on);
  std::cout << "delight error off " << e_off << " on " << e_on << "\n";
  EXPECT_LT(e_on, 0.75 * e_off);
}

// The real template (skipped when the derived template is not installed).
TEST(TemplateAtlas, FillsSquareAndKeepsSeamsOffTheFace) {
  auto head = loadTemplateHead();
  if (!head) GTEST_SKIP() << "template head not installed: " << head.error().toString();
  TextureBuilderOptions opt;
  opt.atlas.size = 1024;
  auto b = TextureBuilder::create(*head, opt);
  ASSERT_TRUE(b.ok()) << b.error().toString();
  EXPECT_GT(b->atlas().fill, 0.5f);
  // No UV seam edge joins two vertices of the nose, lips or brows. (The source model's eye
  // socket islands meet the face at the lid margins, a natural crease; the seam and fill solves
  // link across it.)
  std::vector<uint8_t> face(head->mesh.numVertices(), 0);
  for (const char* r : {"nose", "lips_upper", "lips_lower", "brow_l", "brow_r"}) {
    auto it = head->regions.find(r);
    if (it != head->regions.end())
      for (int v : it->second) face[v] = 1;
  }
  const auto tris = head->mesh.triangles();
  const int skin = head->mesh.partIndex("skin");
  std::map<std::pair<int, int>, std::vector<int>> edges;
  for (int f = 0; f < head->mesh.numFaces(); ++f)
    if (head->mesh.faceParts()[f] == skin)
      for (int k = 0; k < 3; ++k) {
        const int a = tris[f][k], c = tris[f][(k + 1) % 3];
        edges[{std::min(a, c), std::max(a, c)}].push_back(f);
      }
  int face_seams = 0, seams = 0;
  for (const auto& [e, fs] : edges) {
    if (fs.size() != 2) continue;
    if (b->atlas().face_island[fs[0]] == b->atlas().face_island[fs[1]]) continue;
    ++seams;
    face_seams += face[e.first] && face[e.second];
  }
  EXPECT_GT(seams, 0);
  EXPECT_EQ(face_seams, 0);
}

}  // namespace
}  // namespace ph

#pragma once
// A small synthetic head for texturing tests: a sphere (UV seam at the back) with two flat ears
// standing off its sides, a known procedural texture, and the TemplateHead annotations the
// texture builder uses (parts, symmetry, ear regions).

#include <algorithm>
#include <cmath>
#include <numbers>

#include "head/template_head.h"
#include "render/renderer.h"
#include "texturing/uv_raster.h"

namespace ph::testing {

constexpr float kRadius = 0.09f;
constexpr float kEarGap = 0.015f;  // ear plane distance from the sphere surface

// Truth colour of the skin at a 3D point: smooth, left/right symmetric, with enough structure
// (bands, blotches) that a wrong projection shows.
inline Vec3f skinColor(const Vec3f& p) {
  const float ax = std::abs(p.x());
  const float s = 0.5f + 0.5f * std::sin(40.0f * p.y() + 25.0f * p.z()) * std::cos(30.0f * ax);
  return Vec3f(0.75f + 0.12f * s, 0.55f + 0.10f * std::cos(20.0f * p.z()), 0.45f + 0.15f * s * s);
}
// Ear colour: a saturated checkerboard, nothing like skin.
inline Vec3f earColor(float a, float b) {
  const bool odd = (int(std::floor(a * 8)) + int(std::floor(b * 8))) & 1;
  return odd ? Vec3f(0.9f, 0.1f, 0.1f) : Vec3f(0.1f, 0.8f, 0.2f);
}

struct SyntheticHead {
  TemplateHead head;
  std::vector<Vec2f> ear_param;  // #V, ear-local (a, b) in 0..1; (-1,-1) on the sphere
  Image truth;                   // texture on head.mesh's own UVs
};

inline SyntheticHead makeSyntheticHead(int nlat = 36, int nlon = 64, int texture_size = 512) {
  SyntheticHead s;
  std::vector<Vec3f> pos;
  std::vector<Vec3i> tris;
  std::vector<Vec2f> uvs;
  std::vector<int> parts;
  constexpr float pi = std::numbers::pi_v<float>;
  // Rings 1..nlat-1 plus two poles. phi = 0 is the back (-Z), phi = pi the face (+Z).
  auto ring = [&](int i, int j) { return 1 + (i - 1) * nlon + (j % nlon); };
  pos.push_back({0, kRadius, 0});
  for (int i = 1; i < nlat; ++i)
    for (int j = 0; j < nlon; ++j) {
      const float th = pi * i / nlat, ph = 2 * pi * j / nlon;
      pos.push_back(kRadius *
                    Vec3f(std::sin(th) * std::sin(ph), std::cos(th), -std::sin(th) * std::cos(ph)));
    }
  const int south = int(pos.size());
  pos.push_back({0, -kRadius, 0});
  auto uvOf = [&](int i, int j) { return Vec2f(float(j) / nlon, 1.0f - float(i) / nlat); };
  auto tri = [&](int a, int b, int c, Vec2f ua, Vec2f ub, Vec2f uc) {
    tris.push_back({a, b, c});
    uvs.insert(uvs.end(), {ua, ub, uc});
    parts.push_back(0);
  };
  // Counter-clockwise seen from outside.
  for (int j = 0; j < nlon; ++j) {
    tri(0, ring(1, j + 1), ring(1, j), Vec2f((j + 0.5f) / nlon, 1.0f), uvOf(1, j + 1), uvOf(1, j));
    for (int i = 1; i < nlat - 1; ++i) {
      tri(ring(i, j), ring(i, j + 1), ring(i + 1, j), uvOf(i, j), uvOf(i, j + 1), uvOf(i + 1, j));
      tri(ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j), uvOf(i, j + 1), uvOf(i + 1, j + 1),
          uvOf(i + 1, j));
    }
    tri(south, ring(nlat - 1, j), ring(nlat - 1, j + 1), Vec2f((j + 0.5f) / nlon, 0.0f),
        uvOf(nlat - 1, j), uvOf(nlat - 1, j + 1));
  }
  // The source UVs of the sphere fill [0,1] x [0,1]; squeeze them to the left 3/4 and put
  // the ears on the right quarter, as in a real atlas.
  for (Vec2f& uv : uvs) uv.x() *= 0.75f;
  const int num_sphere_v = int(pos.size());
  s.ear_param.assign(pos.size(), Vec2f(-1, -1));
  std::vector<int> ear_l, ear_r;
  const int ne = 6;  // ear grid vertices per side
  for (int side : {+1, -1}) {
    const int base = int(pos.size());
    for (int a = 0; a < ne; ++a)
      for (int b = 0; b < ne; ++b) {
        const float ta = float(a) / (ne - 1), tb = float(b) / (ne - 1);
        pos.push_back({side * (kRadius + kEarGap), -0.03f + 0.06f * tb, -0.025f + 0.05f * ta});
        s.ear_param.push_back({ta, tb});
        (side > 0 ? ear_l : ear_r).push_back(int(pos.size()) - 1);
      }
    const float u0 = side > 0 ? 0.78f : 0.89f;
    auto euv = [&](int a, int b) {
      return Vec2f(u0 + 0.1f * a / (ne - 1), 0.4f + 0.2f * b / (ne - 1));
    };
    for (int a = 0; a + 1 < ne; ++a)
      for (int b = 0; b + 1 < ne; ++b) {
        const int v00 = base + a * ne + b, v10 = base + (a + 1) * ne + b;
        const int v01 = v00 + 1, v11 = v10 + 1;
        // Outward normal +-X.
        if (side > 0) {
          tri(v00, v01, v10, euv(a, b), euv(a, b + 1), euv(a + 1, b));
          tri(v10, v01, v11, euv(a + 1, b), euv(a, b + 1), euv(a + 1, b + 1));
        } else {
          tri(v00, v10, v01, euv(a, b), euv(a + 1, b), euv(a, b + 1));
          tri(v10, v11, v01, euv(a + 1, b), euv(a + 1, b + 1), euv(a, b + 1));
        }
      }
  }
  auto mesh = Mesh::create(pos, tris, uvs);
  s.head.mesh = std::move(mesh).value();
  s.head.mesh.setFaceParts({"skin"}, parts);
  s.head.regions["ear_l"] = ear_l;
  s.head.regions["ear_r"] = ear_r;
  // Symmetry: x -> -x maps ring column j to nlon - j and the ears onto each other.
  s.head.symmetry.resize(pos.size());
  s.head.symmetry[0] = 0;
  s.head.symmetry[south] = south;
  for (int i = 1; i < nlat; ++i)
    for (int j = 0; j < nlon; ++j) s.head.symmetry[ring(i, j)] = ring(i, (nlon - j) % nlon);
  for (int k = 0; k < ne * ne; ++k) {
    s.head.symmetry[ear_l[k]] = ear_r[k];
    s.head.symmetry[ear_r[k]] = ear_l[k];
  }
  (void)num_sphere_v;

  // Truth texture on the source UVs.
  s.truth = Image(texture_size, texture_size, 3, 0);
  const TexelMap map = rasterizeUv(s.head.mesh.cornerUvs(), texture_size, texture_size, 4);
  const auto p = s.head.mesh.positions();
  const auto t = s.head.mesh.triangles();
  for (int y = 0; y < texture_size; ++y)
    for (int x = 0; x < texture_size; ++x) {
      const int f = map.face.at(x, y);
      if (f < 0) continue;
      const Vec3f w = map.barycentric(x, y);
      const Vec3f q = w[0] * p[t[f][0]] + w[1] * p[t[f][1]] + w[2] * p[t[f][2]];
      Vec3f c;
      if (s.ear_param[t[f][0]].x() >= 0) {
        const Vec2f e =
            w[0] * s.ear_param[t[f][0]] + w[1] * s.ear_param[t[f][1]] + w[2] * s.ear_param[t[f][2]];
        c = earColor(e.x(), e.y());
      } else {
        c = skinColor(q);
      }
      for (int k = 0; k < 3; ++k)
        s.truth.pixel(x, y)[k] = uint8_t(std::lround(std::clamp(c[k], 0.0f, 1.0f) * 255));
    }
  return s;
}

// The truth colour at texel i of a texel map on s.head.mesh, from its 3D point.
inline Vec3f truthAtTexel(const TexelMap& map, const SyntheticHead& s, size_t i) {
  const int f = map.face.data[i];
  const Vec3f w = map.barycentric(int(i % size_t(map.width)), int(i / size_t(map.width)));
  const auto t = s.head.mesh.triangles()[f];
  const auto p = s.head.mesh.positions();
  if (s.ear_param[t[0]].x() >= 0) {
    const Vec2f e = w[0] * s.ear_param[t[0]] + w[1] * s.ear_param[t[1]] + w[2] * s.ear_param[t[2]];
    return earColor(e.x(), e.y());
  }
  return skinColor(w[0] * p[t[0]] + w[1] * p[t[1]] + w[2] * p[t[2]]);
}

struct Photos {
  Image front, profile;
  Camera front_cam, profile_cam;
};

// Unlit renders of the truth; the profile optionally with a colour cast (another light).
inline Photos renderPhotos(const SyntheticHead& s, Vec3f profile_gain = Vec3f(1, 1, 1)) {
  Photos p;
  p.front_cam = Camera::orbitOrthographic(0, 0, Vec3f::Zero(), 1000.0f, 256, 256);
  p.profile_cam = Camera::orbitOrthographic(90, 0, Vec3f::Zero(), 1000.0f, 256, 256);
  RenderOptions ro;
  ro.light.ambient = 1.0f;
  ro.light.diffuse = 0.0f;
  ro.default_material.texture = &s.truth;
  ro.supersample = 2;
  p.front = renderMesh(s.head.mesh, p.front_cam, ro)->color;
  p.profile = renderMesh(s.head.mesh, p.profile_cam, ro)->color;
  for (size_t i = 0; i < p.profile.pixels.size(); ++i)
    p.profile.pixels[i] =
        uint8_t(std::clamp(p.profile.pixels[i] * profile_gain[i % 3], 0.0f, 255.0f));
  return p;
}

inline Vec3f texelColor(const Image& img, size_t i) {
  return Vec3f(img.pixels[3 * i], img.pixels[3 * i + 1], img.pixels[3 * i + 2]) / 255.0f;
}

}  // namespace ph::testing

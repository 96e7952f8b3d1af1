#include "tests/rig/synthetic_head.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace ph::rig::testing {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr int kLon = 96;  // even, so longitude j mirrors to (kLon - j) % kLon
constexpr int kLat = 64;  // latitude rows between the poles
constexpr float kA = 0.075f, kB = 0.1f, kC = 0.09f;  // ellipsoid semi-axes x, y, z

Vec3f ellipsoid(float theta, float phi) {
  return Vec3f(kA * std::sin(theta) * std::cos(phi), kB * std::sin(phi),
               kC * std::cos(theta) * std::cos(phi));
}

struct Builder {
  std::vector<Vec3f> p;
  std::vector<Vec3i> t;
  std::vector<int> part;  // per face
  std::vector<int> mirror;

  // A UV sphere of `n` x `n` around `c`; returns the first vertex. Mirror pairs are set by the
  // caller for paired spheres.
  int sphere(const Vec3f& c, const Vec3f& r, int n, int part_index) {
    const int first = int(p.size());
    for (int i = 1; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const float phi = -kPi / 2 + kPi * float(i) / float(n);
        const float th = -kPi + 2 * kPi * float(j) / float(n);
        p.push_back(c + Vec3f(r.x() * std::sin(th) * std::cos(phi), r.y() * std::sin(phi),
                              r.z() * std::cos(th) * std::cos(phi)));
      }
    const int south = int(p.size());
    p.push_back(c - Vec3f(0, r.y(), 0));
    const int north = int(p.size());
    p.push_back(c + Vec3f(0, r.y(), 0));
    auto at = [&](int i, int j) { return first + (i - 1) * n + ((j % n) + n) % n; };
    for (int i = 1; i < n - 1; ++i)
      for (int j = 0; j < n; ++j) {
        t.push_back({at(i, j), at(i, j + 1), at(i + 1, j + 1)});
        t.push_back({at(i, j), at(i + 1, j + 1), at(i + 1, j)});
        part.push_back(part_index), part.push_back(part_index);
      }
    for (int j = 0; j < n; ++j) {
      t.push_back({south, at(1, j + 1), at(1, j)});
      t.push_back({north, at(n - 1, j), at(n - 1, j + 1)});
      part.push_back(part_index), part.push_back(part_index);
    }
    return first;
  }
};

}  // namespace

TemplateHead syntheticHead() {
  Builder b;
  // --- skin: latitude rows i = 1..kLat-1, longitudes j; row index of the mouth line.
  auto phiOf = [](int i) { return -kPi / 2 + kPi * float(i) / float(kLat); };
  auto thetaOf = [](int j) { return -kPi + 2 * kPi * float(j) / float(kLon); };
  auto skin = [&](int i, int j) { return (i - 1) * kLon + ((j % kLon) + kLon) % kLon; };
  for (int i = 1; i < kLat; ++i)
    for (int j = 0; j < kLon; ++j) b.p.push_back(ellipsoid(thetaOf(j), phiOf(i)));
  const int south = int(b.p.size());
  b.p.push_back(Vec3f(0, -kB, 0));
  const int north = int(b.p.size());
  b.p.push_back(Vec3f(0, kB, 0));
  const int mouth_row = 24;   // phi ~ -0.39 rad, y ~ -0.038 m
  const int half = kLon / 2;  // j of theta = 0 (the front midline)
  const int mouth_half = 6;   // corners at j = half +- 6 (~0.39 rad)
  // The lower lip gets its own copies of the mouth-line vertices strictly between the corners.
  std::map<int, int> lower_copy;
  for (int j = half - mouth_half + 1; j <= half + mouth_half - 1; ++j) {
    lower_copy[skin(mouth_row, j)] = int(b.p.size());
    b.p.push_back(b.p[size_t(skin(mouth_row, j))]);
  }
  auto lowerSide = [&](int v) {
    auto it = lower_copy.find(v);
    return it == lower_copy.end() ? v : it->second;
  };
  for (int i = 1; i < kLat - 1; ++i)
    for (int j = 0; j < kLon; ++j) {
      Vec3i q0(skin(i, j), skin(i, j + 1), skin(i + 1, j + 1));
      Vec3i q1(skin(i, j), skin(i + 1, j + 1), skin(i + 1, j));
      if (i + 1 == mouth_row)  // faces just below the mouth line use the lower-lip copies
        for (Vec3i* q : {&q0, &q1})
          for (int k = 0; k < 3; ++k) (*q)[k] = lowerSide((*q)[k]);
      b.t.push_back(q0), b.t.push_back(q1);
      b.part.push_back(0), b.part.push_back(0);
    }
  for (int j = 0; j < kLon; ++j) {
    b.t.push_back({south, skin(1, j + 1), skin(1, j)});
    b.t.push_back({north, skin(kLat - 1, j), skin(kLat - 1, j + 1)});
    b.part.push_back(0), b.part.push_back(0);
  }
  const int num_skin = int(b.p.size());
  // --- eyes, tongue, lower teeth (eye_r is the mirror of eye_l vertex by vertex).
  const Vec3f eye_l(0.03f, 0.028f, 0.062f), eye_r(-0.03f, 0.028f, 0.062f);
  const float eye_rad = 0.012f;
  const int el = b.sphere(eye_l, Vec3f::Constant(eye_rad), 16, 1);
  const int er = b.sphere(eye_r, Vec3f::Constant(eye_rad), 16, 2);
  const int eye_n = er - el;
  const int tongue = b.sphere(Vec3f(0, -0.045f, 0.05f), Vec3f(0.018f, 0.006f, 0.025f), 12, 3);
  const int teeth = b.sphere(Vec3f(0, -0.05f, 0.07f), Vec3f(0.02f, 0.005f, 0.008f), 8, 4);
  (void)teeth;

  TemplateHead h;
  h.mesh = Mesh::create(b.p, b.t).value();
  h.mesh.setFaceParts({"skin", "eye_l", "eye_r", "tongue", "teeth_lower"}, b.part);
  const int nv = int(b.p.size());

  // --- symmetry: x -> -x maps longitude j to (kLon - j) % kLon; spheres mirror likewise.
  h.symmetry.resize(size_t(nv));
  for (int i = 1; i < kLat; ++i)
    for (int j = 0; j < kLon; ++j) h.symmetry[size_t(skin(i, j))] = skin(i, kLon - j);
  h.symmetry[size_t(south)] = south;
  h.symmetry[size_t(north)] = north;
  for (auto [orig, copy] : lower_copy)
    h.symmetry[size_t(copy)] = lowerSide(h.symmetry[size_t(orig)]);
  auto mirrorSphere = [&](int first, int n, int other) {
    for (int i = 1; i < n; ++i)
      for (int j = 0; j < n; ++j)
        h.symmetry[size_t(first + (i - 1) * n + j)] = other + (i - 1) * n + (n - j) % n;
    const int poles = first + (n - 1) * n;
    h.symmetry[size_t(poles)] = other + (n - 1) * n;
    h.symmetry[size_t(poles + 1)] = other + (n - 1) * n + 1;
  };
  mirrorSphere(el, 16, er);
  mirrorSphere(er, 16, el);
  mirrorSphere(tongue, 12, tongue);
  mirrorSphere(teeth, 8, teeth);
  (void)eye_n;

  // --- FDP points: nearest skin vertex to a point given by (theta, phi), or named vertices.
  auto nearestSkin = [&](const Vec3f& q) {
    int best = 0;
    for (int v = 0; v < num_skin; ++v)
      if ((b.p[size_t(v)] - q).squaredNorm() < (b.p[size_t(best)] - q).squaredNorm()) best = v;
    return best;
  };
  // Nearest skin vertex to the front surface point above (x, y).
  auto front = [&](float x, float y) {
    const float r = 1 - (x / kA) * (x / kA) - (y / kB) * (y / kB);
    return nearestSkin(Vec3f(x, y, kC * std::sqrt(std::max(r, 0.0f))));
  };
  auto add = [&](const std::string& id, int v) {
    h.fdp.push_back(FeaturePoint{"fdp." + id, SurfacePoint{Vec3i(v, -1, -1), Vec3f(1, 0, 0)}});
  };
  const int mq = mouth_half / 2;
  add("2.1", skin(12, half));
  add("2.10", skin(16, half));
  add("2.2", skin(mouth_row, half));
  add("2.3", lowerSide(skin(mouth_row, half)));
  add("2.4", skin(mouth_row, half + mouth_half));
  add("2.5", skin(mouth_row, half - mouth_half));
  add("2.6", skin(mouth_row, half + mq));
  add("2.7", skin(mouth_row, half - mq));
  add("2.8", lowerSide(skin(mouth_row, half + mq)));
  add("2.9", lowerSide(skin(mouth_row, half - mq)));
  add("8.1", skin(mouth_row + 1, half));
  add("8.2", skin(mouth_row - 1, half));
  add("8.3", skin(mouth_row, half + mouth_half + 1));
  add("8.4", skin(mouth_row, half - mouth_half - 1));
  add("8.5", skin(mouth_row + 1, half + mq));
  add("8.6", skin(mouth_row + 1, half - mq));
  add("8.7", skin(mouth_row - 1, half + mq));
  add("8.8", skin(mouth_row - 1, half - mq));
  for (int s : {1, -1}) {  // s = +1: left (+X)
    const bool left = s > 0;
    auto id = [&](int l, int r) { return std::to_string(left ? l : r); };
    const Vec3f eye = left ? eye_l : eye_r;
    add("3." + id(1, 2), front(eye.x(), eye.y() + 0.0055f));
    add("3." + id(3, 4), front(eye.x(), eye.y() - 0.0055f));
    add("3." + id(5, 6), (left ? el : er) + 7 * 16 + 8);  // front of the eyeball (phi 0, theta 0)
    add("4." + id(1, 2), front(s * 0.015f, 0.045f));
    add("4." + id(3, 4), front(s * 0.03f, 0.05f));
    add("4." + id(5, 6), front(s * 0.045f, 0.047f));
    add("5." + id(1, 2), front(s * 0.05f, -0.01f));
    add("5." + id(3, 4), front(s * 0.04f, 0.005f));
    add("9." + id(1, 2), front(s * 0.012f, -0.005f));
    add("10." + id(1, 2), nearestSkin(Vec3f(s * 0.08f, 0.02f, 0.0f)));
    add("10." + id(3, 4), nearestSkin(Vec3f(s * 0.08f, 0.0f, -0.01f)));
  }
  add("9.3", front(0, 0.0f));
  add("9.15", front(0, -0.012f));

  // --- regions.
  auto& reg = h.regions;
  for (int j = half - mouth_half; j <= half + mouth_half; ++j) {
    reg["lips_upper"].push_back(skin(mouth_row, j));
    reg["lips_upper"].push_back(skin(mouth_row + 1, j));
    reg["lips_lower"].push_back(lowerSide(skin(mouth_row, j)));
    reg["lips_lower"].push_back(skin(mouth_row - 1, j));
  }
  for (int v = 0; v < num_skin; ++v) {
    const Vec3f& q = b.p[size_t(v)];
    if (q.z() <= 0.02f) {
      if (q.x() > 0.06f && std::fabs(q.y() - 0.01f) < 0.03f && q.z() > -0.03f)
        reg["ear_l"].push_back(v);
      if (q.x() < -0.06f && std::fabs(q.y() - 0.01f) < 0.03f && q.z() > -0.03f)
        reg["ear_r"].push_back(v);
      continue;
    }
    for (int s : {1, -1}) {
      const std::string side = s > 0 ? "l" : "r";
      const Vec3f d = q - Vec3f(s * 0.03f, 0.028f, q.z());
      if (d.head<2>().norm() < 0.016f)
        reg[(d.y() >= 0 ? "eyelid_upper_" : "eyelid_lower_") + side].push_back(v);
      if (std::fabs(q.x() - s * 0.03f) < 0.02f && q.y() > 0.04f && q.y() < 0.056f)
        reg["brow_" + side].push_back(v);
    }
    if (std::fabs(q.x()) < 0.015f && q.y() > -0.02f && q.y() < 0.02f) reg["nose"].push_back(v);
    if (q.y() < -0.042f && std::fabs(q.x()) < 0.065f) reg["jaw"].push_back(v);
  }
  reg["jaw"].erase(std::remove_if(reg["jaw"].begin(), reg["jaw"].end(),
                                  [&](int v) {
                                    for (int u : reg["lips_upper"])
                                      if (u == v) return true;
                                    return false;
                                  }),
                   reg["jaw"].end());
  reg["eye_l"] = h.mesh.partVertices("eye_l");
  reg["eye_r"] = h.mesh.partVertices("eye_r");
  reg["mouth_cavity"] = {};
  for (auto& [name, r] : reg) {
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
  }
  return h;
}

}  // namespace ph::rig::testing

// photohead_annotate_template: computes the template's annotations from its geometry with
// fixed geometric rules, and writes head/annotations/*.json (committed, then reviewed with
// photohead_plot_template). Rerun it whenever the derivation changes:
//
//   photohead_annotate_template --dir <asset dir>/template --out head/annotations
//
// Coordinates: metres, +Y up, face along +Z, person's left = +X. Every left/right pair is
// computed on the left (+X) side and mirrored through the symmetry map, so pairs mirror
// exactly. The rules (with anatomical names) are documented next to each point below.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <queue>
#include <set>
#include <string>
#include <vector>

#include "head/template_format.h"

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using ph::Vec2f;
using ph::Vec3f;
using ph::Vec3i;

namespace {

[[noreturn]] void die(const std::string& msg) {
  std::fprintf(stderr, "photohead_annotate_template: %s\n", msg.c_str());
  std::exit(1);
}

// A surface point: up to two vertices (a vertex or a point on an edge) is all we need.
struct SP {
  int a = -1, b = -1;
  float wa = 1, wb = 0;
};

struct Geo {
  std::vector<Vec3f> P;        // #V
  std::vector<Vec3i> T;        // #F
  std::vector<int> face_part;  // #F
  std::vector<std::string> part_names;
  std::vector<int> vpart;             // #V: part of the first face using it
  std::vector<std::set<int>> vparts;  // #V: all parts using it
  std::vector<std::vector<int>> nbr;  // #V 1-rings
  std::vector<Vec3f> N;               // #V normals
  std::vector<int> sym;               // #V mirror vertex
  std::vector<char> visible;          // #V seen from +Z (orthographic)
  int part(const std::string& n) const {
    auto it = std::find(part_names.begin(), part_names.end(), n);
    return it == part_names.end() ? -1 : int(it - part_names.begin());
  }
  bool in(int v, const std::string& n) const { return vparts[size_t(v)].count(part(n)) > 0; }
  Vec3f pos(const SP& s) const {
    Vec3f p = s.wa * P[size_t(s.a)];
    if (s.b >= 0) p += s.wb * P[size_t(s.b)];
    return p;
  }
  SP mirror(const SP& s) const {
    SP m = s;
    m.a = sym[size_t(s.a)];
    if (s.b >= 0) m.b = sym[size_t(s.b)];
    return m;
  }
};

Geo load(const fs::path& dir) {
  auto mesh = ph::head_internal::readTemplateObj(dir / "head.obj");
  if (!mesh) die(mesh.error().toString());
  Geo g;
  g.P.assign(mesh->positions().begin(), mesh->positions().end());
  g.T.assign(mesh->triangles().begin(), mesh->triangles().end());
  g.face_part.assign(mesh->faceParts().begin(), mesh->faceParts().end());
  g.part_names = mesh->partNames();
  const size_t nv = g.P.size();
  g.vpart.assign(nv, -1);
  g.vparts.assign(nv, {});
  g.nbr.assign(nv, {});
  g.N.assign(nv, Vec3f::Zero());
  for (size_t f = 0; f < g.T.size(); ++f) {
    const Vec3i& t = g.T[f];
    const Vec3f n =
        (g.P[size_t(t[1])] - g.P[size_t(t[0])]).cross(g.P[size_t(t[2])] - g.P[size_t(t[0])]);
    for (int k = 0; k < 3; ++k) {
      const size_t v = size_t(t[k]);
      if (g.vpart[v] < 0) g.vpart[v] = g.face_part[f];
      g.vparts[v].insert(g.face_part[f]);
      g.N[v] += n;
      for (int j = 1; j < 3; ++j) {
        const int w = t[(k + j) % 3];
        if (std::find(g.nbr[v].begin(), g.nbr[v].end(), w) == g.nbr[v].end()) g.nbr[v].push_back(w);
      }
    }
  }
  for (Vec3f& n : g.N) n.normalize();
  return g;
}

// Mirror map: exact positional match of (-x, y, z), else the nearest vertex of the same part.
std::vector<int> symmetryMap(const Geo& g, double& max_err, int& exact) {
  std::map<std::tuple<long, long, long>, int> index;
  auto key = [](const Vec3f& p) {
    return std::tuple{std::lround(p.x() * 1e6), std::lround(p.y() * 1e6), std::lround(p.z() * 1e6)};
  };
  for (size_t i = 0; i < g.P.size(); ++i) index.emplace(key(g.P[i]), int(i));
  // The mirror of a vertex lies in the mirrored parts (eye_l <-> eye_r).
  std::vector<int> part_mirror(g.part_names.size());
  for (size_t p = 0; p < g.part_names.size(); ++p) {
    std::string n = g.part_names[p];
    if (n.size() > 2 && n.substr(n.size() - 2) == "_l")
      n.back() = 'r';
    else if (n.size() > 2 && n.substr(n.size() - 2) == "_r")
      n.back() = 'l';
    part_mirror[p] = std::max(0, g.part(n));
  }
  auto mirroredParts = [&](size_t i) {
    std::set<int> s;
    for (int p : g.vparts[i]) s.insert(part_mirror[size_t(p)]);
    return s;
  };
  std::vector<int> sym(g.P.size(), -1);
  max_err = 0;
  exact = 0;
  for (size_t i = 0; i < g.P.size(); ++i) {
    const Vec3f m(-g.P[i].x(), g.P[i].y(), g.P[i].z());
    auto it = index.find(key(m));
    if (it != index.end() && g.vparts[size_t(it->second)] == mirroredParts(i)) {
      sym[i] = it->second;
      ++exact;
      continue;
    }
    float best = 1e9f;
    for (size_t j = 0; j < g.P.size(); ++j) {
      if (g.vpart[j] != part_mirror[size_t(g.vpart[i])]) continue;
      const float d = (g.P[j] - m).squaredNorm();
      if (d < best) best = d, sym[i] = int(j);
    }
    max_err = std::max(max_err, double(std::sqrt(best)));
  }
  return sym;
}

// Orthographic depth map along +Z (0.5 mm pixels) over the skin and eyes.
struct FrontDepth {
  float x0 = -0.12f, y0 = -0.2f, px = 0.0005f;
  int w = 480, h = 640;
  std::vector<float> z;
  float at(float x, float y) const {
    const int i = int((x - x0) / px), j = int((y - y0) / px);
    if (i < 0 || j < 0 || i >= w || j >= h) return -1e9f;
    return z[size_t(j) * size_t(w) + size_t(i)];
  }
};

FrontDepth frontDepth(const Geo& g, const std::function<bool(int face)>& use) {
  FrontDepth d;
  d.z.assign(size_t(d.w) * size_t(d.h), -1e9f);
  for (size_t f = 0; f < g.T.size(); ++f) {
    if (!use(int(f))) continue;
    Vec2f q[3];
    float zz[3];
    for (int k = 0; k < 3; ++k) {
      const Vec3f& p = g.P[size_t(g.T[f][k])];
      q[k] = Vec2f((p.x() - d.x0) / d.px, (p.y() - d.y0) / d.px);
      zz[k] = p.z();
    }
    const float area =
        (q[1] - q[0]).x() * (q[2] - q[0]).y() - (q[2] - q[0]).x() * (q[1] - q[0]).y();
    if (std::abs(area) < 1e-12f) continue;
    const int xa = std::max(0, int(std::floor(std::min({q[0].x(), q[1].x(), q[2].x()}))));
    const int xb = std::min(d.w - 1, int(std::ceil(std::max({q[0].x(), q[1].x(), q[2].x()}))));
    const int ya = std::max(0, int(std::floor(std::min({q[0].y(), q[1].y(), q[2].y()}))));
    const int yb = std::min(d.h - 1, int(std::ceil(std::max({q[0].y(), q[1].y(), q[2].y()}))));
    for (int y = ya; y <= yb; ++y)
      for (int x = xa; x <= xb; ++x) {
        const Vec2f c(float(x) + 0.5f, float(y) + 0.5f);
        const float w0 = ((q[1] - c).x() * (q[2] - c).y() - (q[2] - c).x() * (q[1] - c).y()) / area;
        const float w1 = ((q[2] - c).x() * (q[0] - c).y() - (q[0] - c).x() * (q[2] - c).y()) / area;
        const float w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        float& z = d.z[size_t(y) * size_t(d.w) + size_t(x)];
        z = std::max(z, w0 * zz[0] + w1 * zz[1] + w2 * zz[2]);
      }
  }
  return d;
}

// Geodesic (edge-length Dijkstra) distances from seeds, over vertices that pass `allow`.
std::vector<float> geodesic(const Geo& g, const std::vector<int>& seeds,
                            const std::function<bool(int)>& allow, float limit = 1e9f) {
  std::vector<float> dist(g.P.size(), 1e9f);
  using Item = std::pair<float, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  for (int s : seeds) dist[size_t(s)] = 0, q.emplace(0.f, s);
  while (!q.empty()) {
    auto [d, v] = q.top();
    q.pop();
    if (d > dist[size_t(v)] || d > limit) continue;
    for (int w : g.nbr[size_t(v)]) {
      if (!allow(w)) continue;
      const float nd = d + (g.P[size_t(v)] - g.P[size_t(w)]).norm();
      if (nd < dist[size_t(w)]) dist[size_t(w)] = nd, q.emplace(nd, w);
    }
  }
  return dist;
}

int argBest(const Geo& g, const std::function<bool(int)>& pred,
            const std::function<float(int)>& score) {
  int best = -1;
  float bs = -1e30f;
  for (size_t i = 0; i < g.P.size(); ++i) {
    if (!pred(int(i))) continue;
    const float s = score(int(i));
    if (s > bs) bs = s, best = int(i);
  }
  if (best < 0) die("no vertex satisfies a rule");
  return best;
}

// Closed loop(s) of edges whose two faces carry labels a and b (e.g. skin | mouth_cavity),
// returned as one ordered vertex cycle (the longest if there are several).
std::vector<int> seamLoop(const Geo& g, const std::vector<int>& face_label, int a, int b,
                          const std::function<bool(int)>& keep_vertex) {
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  for (size_t f = 0; f < g.T.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int u = g.T[f][k], w = g.T[f][(k + 1) % 3];
      edge_faces[{std::min(u, w), std::max(u, w)}].push_back(int(f));
    }
  std::map<int, std::vector<int>> adj;
  for (auto& [e, fs] : edge_faces) {
    if (fs.size() != 2) continue;
    const int la = face_label[size_t(fs[0])], lb = face_label[size_t(fs[1])];
    if (!((la == a && lb == b) || (la == b && lb == a))) continue;
    if (!keep_vertex(e.first) || !keep_vertex(e.second)) continue;
    adj[e.first].push_back(e.second);
    adj[e.second].push_back(e.first);
  }
  std::set<int> used;
  std::vector<int> best;
  for (auto& [start, nb] : adj) {
    if (used.count(start)) continue;
    std::vector<int> loop{start};
    used.insert(start);
    while (true) {
      int next = -1;
      for (int w : adj[loop.back()])
        if (!used.count(w)) {
          next = w;
          break;
        }
      if (next < 0) break;
      loop.push_back(next);
      used.insert(next);
    }
    if (loop.size() > best.size()) best = loop;
  }
  return best;
}

// Splits a closed loop at two of its vertices into the two arcs (both include the ends).
std::pair<std::vector<int>, std::vector<int>> splitLoop(const std::vector<int>& loop, int p,
                                                        int q) {
  const size_t n = loop.size();
  const size_t ip = size_t(std::find(loop.begin(), loop.end(), p) - loop.begin());
  const size_t iq = size_t(std::find(loop.begin(), loop.end(), q) - loop.begin());
  std::vector<int> a, b;
  for (size_t i = ip;; i = (i + 1) % n) {
    a.push_back(loop[i]);
    if (i == iq) break;
  }
  for (size_t i = iq;; i = (i + 1) % n) {
    b.push_back(loop[i]);
    if (i == ip) break;
  }
  return {a, b};
}

// Point on a polyline (ordered vertices) where coordinate `axis` reaches `value` first.
SP polylineAt(const Geo& g, const std::vector<int>& line, int axis, float value) {
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    const float a = g.P[size_t(line[i])][axis], b = g.P[size_t(line[i + 1])][axis];
    if ((a - value) * (b - value) <= 0 && a != b) {
      const float t = (value - a) / (b - a);
      return SP{line[i], line[i + 1], 1 - t, t};
    }
  }
  // Nearest vertex when the value is outside the line's range.
  size_t best = 0;
  for (size_t i = 0; i < line.size(); ++i)
    if (std::abs(g.P[size_t(line[i])][axis] - value) <
        std::abs(g.P[size_t(line[best])][axis] - value))
      best = i;
  return SP{line[best]};
}

// Ray (origin, dir) against the faces of one part; returns the nearest hit as a SP over a
// triangle (stored as up to three vertices in json).
struct Hit {
  Vec3i v = Vec3i(-1, -1, -1);
  Vec3f w = Vec3f(1, 0, 0);
};
Hit rayHit(const Geo& g, const Vec3f& o, const Vec3f& dir, int part) {
  Hit best;
  float best_t = 1e9f;
  for (size_t f = 0; f < g.T.size(); ++f) {
    if (g.face_part[f] != part) continue;
    const Vec3f a = g.P[size_t(g.T[f][0])], b = g.P[size_t(g.T[f][1])], c = g.P[size_t(g.T[f][2])];
    const Vec3f e1 = b - a, e2 = c - a, pv = dir.cross(e2);
    const float det = e1.dot(pv);
    if (std::abs(det) < 1e-12f) continue;
    const Vec3f tv = o - a;
    const float u = tv.dot(pv) / det;
    const Vec3f qv = tv.cross(e1);
    const float v = dir.dot(qv) / det;
    const float t = e2.dot(qv) / det;
    if (u < 0 || v < 0 || u + v > 1 || t <= 0 || t >= best_t) continue;
    best_t = t;
    best.v = g.T[f];
    best.w = Vec3f(1 - u - v, u, v);
  }
  if (best.v[0] < 0) die("ray missed the eye");
  return best;
}

json spJson(const std::string& id, const SP& s) {
  json j;
  j["id"] = id;
  j["vertices"] = {s.a, s.b, -1};
  j["weights"] = {s.wa, s.b >= 0 ? s.wb : 0.f, 0.f};
  return j;
}
json hitJson(const std::string& id, const Hit& h) {
  json j;
  j["id"] = id;
  j["vertices"] = {h.v[0], h.v[1], h.v[2]};
  j["weights"] = {h.w[0], h.w[1], h.w[2]};
  return j;
}

std::vector<int> sorted(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  fs::path dir, out;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--dir")
      dir = argv[i + 1];
    else if (a == "--out")
      out = argv[i + 1];
  }
  if (dir.empty() || out.empty()) die("usage: photohead_annotate_template --dir DIR --out DIR");
  Geo g = load(dir);
  const auto mesh = ph::head_internal::readTemplateObj(dir / "head.obj");
  const std::string hash = ph::head_internal::hashToHex(ph::head_internal::geometryHash(*mesh));
  const size_t nv = g.P.size();
  const int SKIN = g.part("skin"), MOUTH = g.part("mouth_cavity"), EYE_L = g.part("eye_l");
  if (SKIN < 0 || MOUTH < 0 || EYE_L < 0) die("template lacks skin/mouth_cavity/eye parts");
  auto isSkin = [&](int v) { return g.in(v, "skin"); };
  auto onlySkin = [&](int v) {
    return g.vparts[size_t(v)].size() == 1 && g.vpart[size_t(v)] == SKIN;
  };
  auto isMid = [&](int v) { return std::abs(g.P[size_t(v)].x()) < 1e-6f; };
  auto X = [&](int v) { return g.P[size_t(v)].x(); };
  auto Y = [&](int v) { return g.P[size_t(v)].y(); };
  auto Z = [&](int v) { return g.P[size_t(v)].z(); };

  // --- symmetry ---
  double sym_err = 0;
  int sym_exact = 0;
  g.sym = symmetryMap(g, sym_err, sym_exact);
  std::printf(
      "symmetry: %d of %zu vertices mirror exactly (1 um); max nearest-mirror error %.6f m\n",
      sym_exact, nv, sym_err);

  // --- UV islands of the skin: eyelid margins are the seams to the eye-socket islands ---
  // Corner UVs come from the OBJ; islands: faces joined across edges whose corner UVs agree.
  std::vector<int> island(g.T.size());
  {
    const auto uvs = mesh->cornerUvs();
    std::vector<int> parent(g.T.size());
    for (size_t f = 0; f < parent.size(); ++f) parent[f] = int(f);
    std::function<int(int)> find = [&](int a) {
      return parent[size_t(a)] == a ? a : parent[size_t(a)] = find(parent[size_t(a)]);
    };
    std::map<std::tuple<int, int, long, long, long, long>, int> edges;
    for (size_t f = 0; f < g.T.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        int a = g.T[f][k], b = g.T[f][(k + 1) % 3];
        Vec2f ua = uvs[3 * f + size_t(k)], ub = uvs[3 * f + size_t((k + 1) % 3)];
        if (a > b) std::swap(a, b), std::swap(ua, ub);
        const auto key = std::tuple{a,
                                    b,
                                    std::lround(ua.x() * 1e6),
                                    std::lround(ua.y() * 1e6),
                                    std::lround(ub.x() * 1e6),
                                    std::lround(ub.y() * 1e6)};
        auto [it, inserted] = edges.emplace(key, int(f));
        if (!inserted) parent[size_t(find(it->second))] = find(int(f));
      }
    for (size_t f = 0; f < g.T.size(); ++f) island[f] = find(int(f));
  }
  // Vertex -> set of islands among skin faces.
  std::vector<std::set<int>> visl(nv);
  std::map<int, int> island_size;
  for (size_t f = 0; f < g.T.size(); ++f)
    if (g.face_part[f] == SKIN) {
      ++island_size[island[f]];
      for (int k = 0; k < 3; ++k) visl[size_t(g.T[f][k])].insert(island[f]);
    }
  int main_island = -1;
  for (auto [id, n] : island_size)
    if (main_island < 0 || n > island_size[main_island]) main_island = id;

  // --- visibility from the front ---
  const FrontDepth fd = frontDepth(g, [&](int f) { return true; });
  g.visible.assign(nv, 0);
  for (size_t v = 0; v < nv; ++v)
    g.visible[v] = g.P[v].z() >= fd.at(g.P[v].x(), g.P[v].y()) - 0.0015f;
  auto vis = [&](int v) { return g.visible[size_t(v)] != 0; };

  std::map<std::string, SP> fdp;  // id -> point
  auto setPair = [&](const std::string& left, const std::string& right, const SP& s) {
    fdp[left] = s;
    fdp[right] = g.mirror(s);
  };
  auto fy = [&](const std::string& id) { return g.pos(fdp.at(id)).y(); };
  auto fx = [&](const std::string& id) { return g.pos(fdp.at(id)).x(); };
  auto fz = [&](const std::string& id) { return g.pos(fdp.at(id)).z(); };

  // --- midline profile: skin midline vertices chained through mesh edges ---
  std::vector<int> midline;
  for (size_t v = 0; v < nv; ++v)
    if (isMid(int(v)) && isSkin(int(v))) midline.push_back(int(v));
  // Order around the head: angle about the head centre, from the front of the neck upwards.
  std::sort(midline.begin(), midline.end(), [&](int a, int b) {
    const float ta = std::atan2(Z(a), Y(a) + 0.02f), tb = std::atan2(Z(b), Y(b) + 0.02f);
    // angle 0 = straight up, + toward the face; go from the front neck (+pi) to the back (-pi)
    return ta > tb;
  });
  auto profileRange = [&](float ylo, float yhi, bool front) {
    std::vector<int> r;
    for (int v : midline)
      if (Y(v) >= ylo && Y(v) <= yhi && (Z(v) > 0) == front) r.push_back(v);
    return r;
  };

  // 9.3 nose tip (pronasale): the most forward skin point.
  const int tip = argBest(g, isSkin, [&](int v) { return Z(v); });
  fdp["fdp.9.3"] = SP{tip};
  // Inner lip contour: the seam between the skin and mouth-cavity parts, split at the
  // corners (extreme x) into the upper and the lower lip.
  const std::vector<int> inner_lip =
      seamLoop(g, g.face_part, SKIN, MOUTH, [](int) { return true; });
  if (inner_lip.size() < 8) die("no inner lip contour");
  const int corner_l = *std::max_element(inner_lip.begin(), inner_lip.end(),
                                         [&](int a, int b) { return X(a) < X(b); });
  const float corner_y = Y(corner_l);
  std::vector<int> inner_up, inner_lo;
  {
    auto [arc1, arc2] = splitLoop(inner_lip, corner_l, g.sym[size_t(corner_l)]);
    float m1 = -1e9f, m2 = -1e9f;
    for (int v : arc1) m1 = std::max(m1, Y(v));
    for (int v : arc2) m2 = std::max(m2, Y(v));
    inner_up = m1 > m2 ? arc1 : arc2;
    inner_lo = m1 > m2 ? arc2 : arc1;
    // corners belong to the upper lip only
    inner_lo.erase(
        std::remove_if(inner_lo.begin(), inner_lo.end(),
                       [&](int v) { return v == corner_l || v == g.sym[size_t(corner_l)]; }),
        inner_lo.end());
  }
  // Midline of each inner contour.
  auto midOf = [&](const std::vector<int>& vs, bool highest) {
    int best = -1;
    for (int v : vs)
      if (isMid(v) && (best < 0 || (highest ? Y(v) > Y(best) : Y(v) < Y(best)))) best = v;
    if (best < 0) die("no midline vertex on a lip contour");
    return best;
  };
  const int stomion_up = midOf(inner_up, false), stomion_lo = midOf(inner_lo, true);
  fdp["fdp.2.2"] = SP{stomion_up};
  fdp["fdp.2.3"] = SP{stomion_lo};
  setPair("fdp.2.4", "fdp.2.5", SP{corner_l});
  // Ordered left halves of the inner contours, from the midline to the left corner.
  auto halfLine = [&](const std::vector<int>& contour, int start) {
    std::vector<int> left;
    for (int v : contour)
      if (X(v) >= -1e-6f) left.push_back(v);
    left.push_back(corner_l);
    std::vector<int> line{start};
    std::set<int> used{start};
    while (line.back() != corner_l) {
      int next = -1;
      for (int w : g.nbr[size_t(line.back())])
        if (!used.count(w) && std::count(left.begin(), left.end(), w) &&
            (next < 0 || X(w) > X(next)))
          next = w;
      if (next < 0) break;
      line.push_back(next);
      used.insert(next);
    }
    return line;
  };
  const std::vector<int> inner_up_half = halfLine(inner_up, stomion_up);
  const std::vector<int> inner_lo_half = halfLine(inner_lo, stomion_lo);
  setPair("fdp.2.6", "fdp.2.7", polylineAt(g, inner_up_half, 0, 0.5f * X(corner_l)));
  setPair("fdp.2.8", "fdp.2.9", polylineAt(g, inner_lo_half, 0, 0.5f * X(corner_l)));
  // Outer lip corners: the commissure is where the inner contour ends on this closed mouth.
  setPair("fdp.8.3", "fdp.8.4", SP{corner_l});

  // Profile landmarks below the nose.
  // 9.15 subnasale: the deepest (min z) midline point between the tip and the upper lip.
  const auto below_tip = profileRange(Y(stomion_up), Y(tip), true);
  int upper_lip_front = -1;  // labrale superius: most forward midline point of the upper lip
  for (int v : below_tip)
    if (Y(v) < Y(tip) - 0.01f && (upper_lip_front < 0 || Z(v) > Z(upper_lip_front)))
      upper_lip_front = v;
  int subnasale = -1;
  for (int v : below_tip)
    if (Y(v) > Y(upper_lip_front) && Y(v) < Y(tip) && (subnasale < 0 || Z(v) < Z(subnasale)))
      subnasale = v;
  fdp["fdp.9.15"] = SP{subnasale};
  fdp["fdp.8.1"] = SP{upper_lip_front};
  // Lower lip, chin.
  const auto chin_prof = profileRange(-0.2f, Y(stomion_lo), true);
  int lower_lip_front = -1;  // labrale inferius
  for (int v : chin_prof)
    if (Y(v) > Y(stomion_lo) - 0.015f && (lower_lip_front < 0 || Z(v) > Z(lower_lip_front)))
      lower_lip_front = v;
  fdp["fdp.8.2"] = SP{lower_lip_front};
  // Mentolabial sulcus: deepest midline point below the lower lip; pogonion (2.10): most
  // forward below it; menton (2.1): the chin's extreme along the down-forward diagonal, i.e.
  // where the profile turns from the chin's front to its underside (also iBUG 8). (The
  // submental surface keeps facing slightly forward, so "lowest visible point" would slide
  // down the neck.)
  int sulcus = -1;
  for (int v : chin_prof)
    if (Y(v) < Y(lower_lip_front) && Y(v) > Y(lower_lip_front) - 0.025f && Z(v) > 0.05f &&
        (sulcus < 0 || Z(v) < Z(sulcus)))
      sulcus = v;
  int pogonion = -1, menton = -1;
  for (int v : chin_prof) {
    if (Y(v) >= Y(sulcus)) continue;
    if (pogonion < 0 || Z(v) > Z(pogonion)) pogonion = v;
  }
  for (int v : chin_prof)
    if (Y(v) < Y(pogonion) && (menton < 0 || Z(v) - Y(v) > Z(menton) - Y(menton))) menton = v;
  fdp["fdp.2.10"] = SP{pogonion};
  fdp["fdp.2.1"] = SP{menton};

  // Nose bridge: nasion = deepest midline point between the glabella and the tip.
  const auto upper_prof = profileRange(Y(tip), 0.06f, true);
  int nasion = -1;
  for (int v : upper_prof)
    if (Y(v) > Y(tip) + 0.01f && Y(v) < 0.02f && (nasion < 0 || Z(v) < Z(nasion))) nasion = v;
  int glabella = -1;
  for (int v : upper_prof)
    if (Y(v) > Y(nasion) && Y(v) < Y(nasion) + 0.035f && (glabella < 0 || Z(v) > Z(glabella)))
      glabella = v;
  // 9.12 nose bump: the dorsum half-way (in height) from the nasion to the tip.
  {
    std::vector<int> dorsum;
    for (int v : upper_prof)
      if (Y(v) >= Y(tip) && Y(v) <= Y(nasion)) dorsum.push_back(v);
    std::sort(dorsum.begin(), dorsum.end(), [&](int a, int b) { return Y(a) > Y(b); });
    fdp["fdp.9.12"] = polylineAt(g, dorsum, 1, 0.5f * (Y(nasion) + Y(tip)));
  }
  auto frontPoint = [&](float x,
                        float y) {  // visible skin vertex nearest to (x, y) in the front view
    return argBest(
        g, [&](int v) { return onlySkin(v) && vis(v); },
        [&](int v) { return -(Vec2f(X(v), Y(v)) - Vec2f(x, y)).squaredNorm(); });
  };
  const float nose_w = 0.0065f;
  setPair("fdp.9.7", "fdp.9.6", SP{frontPoint(nose_w, Y(nasion) - 0.004f)});
  setPair("fdp.9.13", "fdp.9.14", SP{frontPoint(nose_w + 0.002f, g.pos(fdp["fdp.9.12"]).y())});

  // Nose wings: in the front depth map the wing's lateral border is a depth step against the
  // cheek. Alare (9.1) is the border at the height of the tip; the bottom edge of the nose
  // (9.5) is the border on the lowest row that still has a step of 2 mm per mm.
  {
    auto wingEdge = [&](float y, float& step) {
      float best = 0, bx = 0;
      for (float x = 0.008f; x < 0.03f; x += 0.0005f) {
        const float d = fd.at(x, y) - fd.at(x + 0.001f, y);
        if (d > best) best = d, bx = x;
      }
      step = best / 0.001f;
      return bx;
    };
    float step = 0;
    const float y_alare = Y(tip) - 0.002f;
    const float x_alare = wingEdge(y_alare, step);
    if (step < 2) die("no nose-wing border at the tip height");
    setPair("fdp.9.1", "fdp.9.2", SP{frontPoint(x_alare - 0.0005f, y_alare)});
    float y_base = y_alare, x_base = x_alare;
    for (float y = y_alare; y > Y(subnasale); y -= 0.0005f) {
      const float x = wingEdge(y, step);
      if (step < 2) break;
      y_base = y, x_base = x;
    }
    setPair("fdp.9.5", "fdp.9.4", SP{frontPoint(x_base - 0.0005f, y_base)});
  }

  // Upper outer lip contour (vermilion border): the ring of the upper lip at the geodesic
  // distance of 8.1 from the inner contour; Cupid's bow peaks are its highest points off the
  // midline.
  const auto d_up = geodesic(g, inner_up, onlySkin, 0.05f);
  const auto d_lo = geodesic(g, inner_lo, onlySkin, 0.05f);
  const float r_up = d_up[size_t(upper_lip_front)] + 0.0005f;  // 8.1 sits on the vermilion border
  const float r_lo = d_lo[size_t(lower_lip_front)] + 0.002f;
  std::vector<int> lips_upper, lips_lower;
  for (size_t v = 0; v < nv; ++v) {
    if (!isSkin(int(v)) || std::abs(X(int(v))) > X(corner_l) + 0.001f) continue;
    const bool up = (d_up[v] < d_lo[v] && Y(int(v)) >= corner_y - 0.001f) ||
                    std::count(inner_up.begin(), inner_up.end(), int(v));
    if (up && d_up[v] <= r_up)
      lips_upper.push_back(int(v));
    else if (!up && d_lo[v] <= r_lo)
      lips_lower.push_back(int(v));
  }
  // Outer contour = lip vertices with a neighbour outside the lip region (upper: above).
  auto outerContourHalf = [&](const std::vector<int>& region, bool upper, int mid_vertex) {
    std::set<int> rs(region.begin(), region.end());
    std::vector<std::pair<float, int>> pts;
    for (int v : region) {
      if (X(v) < -1e-6f) continue;
      bool border = false;
      for (int w : g.nbr[size_t(v)])
        if (!rs.count(w) && onlySkin(w) && (upper ? Y(w) > Y(v) - 0.0005f : Y(w) < Y(v) + 0.0005f))
          border = true;
      if (border) pts.emplace_back(X(v), v);
    }
    std::sort(pts.begin(), pts.end());
    std::vector<int> line;
    // keep the outermost (highest for upper) vertex per 1.5 mm column
    for (auto [x, v] : pts) {
      if (!line.empty() && x - X(line.back()) < 0.0015f) {
        if (upper ? Y(v) > Y(line.back()) : Y(v) < Y(line.back())) line.back() = v;
        continue;
      }
      line.push_back(v);
    }
    if (line.empty() || X(line.front()) > 1e-6f) line.insert(line.begin(), mid_vertex);
    line.push_back(corner_l);
    return line;
  };
  const auto outer_up = outerContourHalf(lips_upper, true, upper_lip_front);
  const auto outer_lo = outerContourHalf(lips_lower, false, lower_lip_front);
  setPair("fdp.8.5", "fdp.8.6", polylineAt(g, outer_up, 0, 0.5f * X(corner_l)));
  setPair("fdp.8.7", "fdp.8.8", polylineAt(g, outer_lo, 0, 0.5f * X(corner_l)));
  {
    int peak = -1;
    for (int v : outer_up)
      if (X(v) > 0.002f && X(v) < 0.5f * X(corner_l) && (peak < 0 || Y(v) > Y(peak))) peak = v;
    setPair("fdp.8.10", "fdp.8.9", SP{peak});
  }

  // --- eyes ---
  // Palpebral fissure of the left eye: skin vertices shared by the main island and the
  // left eye-socket island (the lids' inner surface has its own UV island).
  std::vector<int> face_island_label(g.T.size());
  for (size_t f = 0; f < g.T.size(); ++f)
    face_island_label[f] = g.face_part[f] == SKIN ? island[f] : -1;
  int socket_l = -1;  // the eye-socket island of the left eye: skin island around the eyeball
  {
    std::map<int, Vec3f> centre;
    std::map<int, int> count;
    for (size_t f = 0; f < g.T.size(); ++f)
      if (g.face_part[f] == SKIN && island[f] != main_island) {
        auto it = centre.emplace(island[f], Vec3f::Zero()).first;
        it->second += g.P[size_t(g.T[f][0])];
        ++count[island[f]];
      }
    float best = 1e9f;
    for (auto& [id, c] : centre) {
      const Vec3f m = c / float(count[id]);
      const float d = (m - Vec3f(0.03f, 0, 0.06f)).norm();
      if (d < best) best = d, socket_l = id;
    }
  }
  const std::vector<int> fissure =
      seamLoop(g, face_island_label, main_island, socket_l, [](int) { return true; });
  if (fissure.size() < 8) die("eyelid margin not found");
  const int eye_out =
      *std::max_element(fissure.begin(), fissure.end(), [&](int a, int b) { return X(a) < X(b); });
  const int eye_in =
      *std::min_element(fissure.begin(), fissure.end(), [&](int a, int b) { return X(a) < X(b); });
  setPair("fdp.3.7", "fdp.3.12", SP{eye_out});
  setPair("fdp.3.11", "fdp.3.8", SP{eye_in});
  auto cornerLineY = [&](float x) {
    const float t = (x - X(eye_in)) / (X(eye_out) - X(eye_in));
    return Y(eye_in) + t * (Y(eye_out) - Y(eye_in));
  };
  std::vector<int> margin_up, margin_lo;
  {
    auto [arc1, arc2] = splitLoop(fissure, eye_in, eye_out);
    float m1 = 0, m2 = 0;
    for (int v : arc1) m1 += Y(v) / float(arc1.size());
    for (int v : arc2) m2 += Y(v) / float(arc2.size());
    margin_up = m1 > m2 ? arc1 : arc2;
    margin_lo = m1 > m2 ? arc2 : arc1;
    auto strip = [&](std::vector<int>& m) {
      m.erase(
          std::remove_if(m.begin(), m.end(), [&](int v) { return v == eye_in || v == eye_out; }),
          m.end());
    };
    strip(margin_up);
    strip(margin_lo);
  }
  // Pupils: the ray from the eyeball centre along +Z through the eye part.
  std::ifstream dj(dir / "derivation.json");
  const json der = json::parse(dj);
  const Vec3f eye_c(der["eyeball_center_l"][0].get<float>(),
                    der["eyeball_center_l"][1].get<float>(),
                    der["eyeball_center_l"][2].get<float>());
  const Hit pupil = rayHit(g, eye_c, Vec3f(0, 0, 1), EYE_L);
  const float pupil_x = eye_c.x();
  // Eyelid centres: the margin vertex nearest the pupil's x (3.1, 3.3); the outer lid points
  // 3.13/3.9 lie 5 mm (geodesic) away from the margin above/below it.
  auto marginAt = [&](const std::vector<int>& m) {
    return argBest(
        g, [&](int v) { return std::count(m.begin(), m.end(), v) > 0; },
        [&](int v) { return -std::abs(X(v) - pupil_x); });
  };
  const int lid_up = marginAt(margin_up), lid_lo = marginAt(margin_lo);
  setPair("fdp.3.1", "fdp.3.2", SP{lid_up});
  setPair("fdp.3.3", "fdp.3.4", SP{lid_lo});
  auto mainSkinNotSocket = [&](int v) { return onlySkin(v) && visl[size_t(v)].count(main_island); };
  const auto d_mu = geodesic(g, margin_up, mainSkinNotSocket, 0.04f);
  const auto d_ml = geodesic(g, margin_lo, mainSkinNotSocket, 0.04f);
  const float lid_up_width = 0.007f, lid_lo_width = 0.006f;
  setPair("fdp.3.13", "fdp.3.14",
          SP{argBest(
              g, [&](int v) { return vis(v) && d_mu[size_t(v)] < 1e8f && Y(v) > Y(lid_up); },
              [&](int v) {
                return -std::abs(d_mu[size_t(v)] - lid_up_width) - 2 * std::abs(X(v) - pupil_x);
              })});
  setPair("fdp.3.9", "fdp.3.10",
          SP{argBest(
              g, [&](int v) { return vis(v) && d_ml[size_t(v)] < 1e8f && Y(v) < Y(lid_lo); },
              [&](int v) {
                return -std::abs(d_ml[size_t(v)] - lid_lo_width) - 2 * std::abs(X(v) - pupil_x);
              })});
  fdp["fdp.3.5"] = SP{};  // placeholder; written as a triangle hit below
  fdp["fdp.3.6"] = SP{};

  // --- brows (the mesh has no hair): an arch over the eye, anchored to the eye corners and
  // the pupil: the inner end 1.6 cm above the pupil's height just medial of the inner corner,
  // the peak 2.1 cm above at 65% of the span, the outer end 1.5 cm above beyond the outer corner.
  const float brow_x0 = X(eye_in) - 0.003f, brow_x1 = X(eye_out) + 0.007f;
  auto browY = [&](float x) {
    const float t = std::clamp((x - brow_x0) / (brow_x1 - brow_x0), 0.f, 1.f);
    const float h = t < 0.65f ? 0.016f + 0.005f * std::sin(float(M_PI) * 0.5f * t / 0.65f)
                              : 0.021f - 0.006f * (t - 0.65f) / 0.35f;
    return eye_c.y() + h;
  };
  std::vector<int> brow_line;
  for (int k = 0; k < 11; ++k) {
    const float x = brow_x0 + float(k) / 10.f * (brow_x1 - brow_x0);
    const int v = frontPoint(x, browY(x));
    if (brow_line.empty() || brow_line.back() != v) brow_line.push_back(v);
  }
  setPair("fdp.4.1", "fdp.4.2", SP{brow_line.front()});
  setPair("fdp.4.5", "fdp.4.6", SP{brow_line.back()});
  setPair("fdp.4.3", "fdp.4.4",
          SP{*std::max_element(brow_line.begin(), brow_line.end(),
                               [&](int a, int b) { return Y(a) < Y(b); })});

  // --- ears: skin beyond the skull side (|x| large) in the ear's side-view box ---
  std::vector<int> ear;
  {
    // The skull side at each height is the widest skin just in front of the ear; the ear is
    // what stands out more than 2.5 mm beyond it, flooded from the most lateral point.
    auto inBox = [&](int v) {
      return Y(v) > -0.075f && Y(v) < 0.02f && Z(v) < 0.005f && Z(v) > -0.05f;
    };
    auto sideX = [&](float y) {
      float m = 0;
      for (size_t v = 0; v < nv; ++v)
        if (onlySkin(int(v)) && std::abs(Y(int(v)) - y) < 0.006f && Z(int(v)) > 0.006f &&
            Z(int(v)) < 0.016f)
          m = std::max(m, X(int(v)));
      return m;
    };
    std::map<int, float> side;  // per 2 mm band
    auto bandSide = [&](float y) {
      const int b = int(std::floor(y / 0.002f));
      auto it = side.find(b);
      if (it == side.end()) it = side.emplace(b, sideX(float(b) * 0.002f + 0.001f)).first;
      return it->second;
    };
    const int lateral = argBest(
        g, [&](int v) { return onlySkin(v) && inBox(v); }, [&](int v) { return X(v); });
    std::vector<char> seen(nv, 0);
    std::deque<int> q{lateral};
    seen[size_t(lateral)] = 1;
    while (!q.empty()) {
      const int v = q.front();
      q.pop_front();
      ear.push_back(v);
      for (int w : g.nbr[size_t(v)])
        if (!seen[size_t(w)] && onlySkin(w) && inBox(w) && X(w) > bandSide(Y(w)) + 0.0025f)
          seen[size_t(w)] = 1, q.push_back(w);
    }
    std::printf("ear: %zu vertices\n", ear.size());
  }
  {
    auto inEar = [&](int v) { return std::count(ear.begin(), ear.end(), v) > 0; };
    std::set<int> es(ear.begin(), ear.end());
    std::vector<int> attach;  // ear vertices next to the head side
    for (int v : ear)
      for (int w : g.nbr[size_t(v)])
        if (!es.count(w) && onlySkin(w)) {
          attach.push_back(v);
          break;
        }
    auto inAttach = [&](int v) { return std::count(attach.begin(), attach.end(), v) > 0; };
    setPair("fdp.10.1", "fdp.10.2", SP{argBest(g, inEar, [&](int v) { return Y(v); })});
    setPair("fdp.10.3", "fdp.10.4", SP{argBest(g, inEar, [&](int v) { return -Z(v); })});
    setPair("fdp.10.5", "fdp.10.6", SP{argBest(g, inEar, [&](int v) { return -Y(v); })});
    setPair("fdp.10.7", "fdp.10.8",
            SP{argBest(g, inAttach, [&](int v) { return -Y(v) + 0.5f * Z(v); })});
    setPair("fdp.10.9", "fdp.10.10",
            SP{argBest(g, inAttach, [&](int v) { return Y(v) + 0.5f * Z(v); })});
  }

  // --- cheeks ---
  {
    const float x_eye = X(eye_out);
    // 5.1 cheek centre: below the outer eye third, at the height between nose tip and 8.1.
    setPair("fdp.5.1", "fdp.5.2",
            SP{frontPoint(0.8f * x_eye, 0.5f * (Y(tip) + Y(upper_lip_front)))});
    // 5.3 cheek bone: the zygomatic prominence 1.5 cm below the outer eye corner.
    setPair("fdp.5.3", "fdp.5.4", SP{frontPoint(0.95f * x_eye, Y(eye_out) - 0.022f)});
  }

  // --- face outline (front view occluding contour, ears excluded) ---
  std::set<int> ear_set;
  for (int v : ear) {
    ear_set.insert(v);
    ear_set.insert(g.sym[size_t(v)]);
  }
  const FrontDepth fd_noear = frontDepth(g, [&](int f) {
    for (int k = 0; k < 3; ++k)
      if (ear_set.count(g.T[size_t(f)][k])) return false;
    return g.face_part[size_t(f)] == SKIN;
  });
  std::vector<int> outline_left;  // from the top of the head down to the chin, x >= 0
  {
    const Vec2f c(0, Y(tip));
    std::vector<int> pts;
    for (int k = 0; k <= 90; ++k) {
      const float a = float(M_PI) * float(k) / 90.f;  // 0 = up, pi = down, on the +X side
      const Vec2f dir(std::sin(a), std::cos(a));
      float prev = fd_noear.at(c.x(), c.y());
      Vec2f last = c;
      for (float r = 0.002f; r < 0.2f; r += 0.0005f) {
        const Vec2f q = c + r * dir;
        const float z = fd_noear.at(q.x(), q.y());
        // Background or a large depth step ends the face; below the mouth, past the lips, a
        // small step is the jaw's occluding contour in front of the neck.
        // (Every outline point is > 5.5 cm from the nose tip; nearer steps are the nose,
        // lips and mouth corners.)
        if (z < -1e8f) break;
        if (r > 0.055f && z < prev - 0.012f) break;
        if (q.y() < corner_y && r > 0.055f && z < prev - 0.002f) break;
        prev = z;
        last = q;
      }
      const float zl = fd_noear.at(last.x(), last.y());
      const int v = argBest(
          g, [&](int v) { return onlySkin(v) && !ear_set.count(v) && std::abs(Z(v) - zl) < 0.01f; },
          [&](int v) { return -(Vec2f(X(v), Y(v)) - last).squaredNorm(); });
      if (pts.empty() || pts.back() != v) pts.push_back(v);
    }
    // stop at the chin: below the menton the contour belongs to the neck
    for (int v : pts) {
      outline_left.push_back(v);
      if (Y(v) <= Y(menton) + 0.002f && X(v) < 0.01f) break;
    }
    while (!outline_left.empty() && isMid(outline_left.back()) && outline_left.back() != menton)
      outline_left.pop_back();
    outline_left.push_back(menton);
  }
  std::vector<int> front_outline;
  for (int v : outline_left) front_outline.push_back(v);
  for (auto it = outline_left.rbegin(); it != outline_left.rend(); ++it)
    if (!isMid(*it)) front_outline.push_back(g.sym[size_t(*it)]);

  // Jaw points on the outline: 2.13 jaw corner at 40% and 2.11 chin corner at 85% of the way
  // (by arc length) from the mouth-corner height to the chin.
  std::vector<int> jaw_curve;  // left outline from the outer-eye-corner height to the chin
  for (int v : outline_left)
    if (Y(v) <= Y(eye_out)) jaw_curve.push_back(v);
  if (jaw_curve.empty() || !isMid(jaw_curve.back())) jaw_curve.push_back(menton);
  std::vector<float> arc{0};
  for (size_t i = 1; i < jaw_curve.size(); ++i)
    arc.push_back(arc.back() +
                  (g.P[size_t(jaw_curve[i])] - g.P[size_t(jaw_curve[i - 1])]).head<2>().norm());
  auto alongJaw = [&](float t) {  // t in [0,1] from the eye-corner height to the chin
    const float s = t * arc.back();
    for (size_t i = 1; i < arc.size(); ++i)
      if (arc[i] >= s) {
        const float w = (s - arc[i - 1]) / std::max(1e-9f, arc[i] - arc[i - 1]);
        return w < 0.5f ? jaw_curve[i - 1] : jaw_curve[i];
      }
    return jaw_curve.back();
  };
  setPair("fdp.2.13", "fdp.2.14", SP{alongJaw(0.55f)});
  setPair("fdp.2.11", "fdp.2.12", SP{alongJaw(0.88f)});

  // --- top / back of head, hairline (facial thirds) ---
  const int vertex_top = argBest(
      g, [&](int v) { return isMid(v) && onlySkin(v); }, [&](int v) { return Y(v); });
  fdp["fdp.11.4"] = SP{vertex_top};
  fdp["fdp.11.6"] = SP{argBest(
      g, [&](int v) { return isMid(v) && onlySkin(v) && Y(v) > -0.04f; },
      [&](int v) { return -Z(v); })};
  const float y_hair = Y(glabella) + (Y(glabella) - Y(subnasale));
  {
    std::vector<int> front_mid;
    for (int v : profileRange(Y(glabella), 1.0f, true))
      if (Y(v) > Y(glabella)) front_mid.push_back(v);
    std::sort(front_mid.begin(), front_mid.end(), [&](int a, int b) { return Y(a) < Y(b); });
    fdp["fdp.11.1"] = polylineAt(g, front_mid, 1, y_hair);
  }
  setPair("fdp.11.3", "fdp.11.2", SP{frontPoint(X(brow_line.back()), y_hair - 0.01f)});
  // 7.1 top of the spine: on the back of the neck, at the height of the ear lobes.
  fdp["fdp.7.1"] = SP{argBest(
      g, [&](int v) { return isMid(v) && onlySkin(v) && Z(v) < 0; },
      [&](int v) { return -std::abs(Y(v) - fy("fdp.10.5")); })};

  // --- regions ---
  std::map<std::string, std::vector<int>> regions;
  regions["lips_upper"] = sorted(lips_upper);
  regions["lips_lower"] = sorted(lips_lower);
  auto eyelid = [&](const std::vector<float>& d, float width, bool upper) {
    std::vector<int> r;
    for (size_t v = 0; v < nv; ++v) {
      if (!onlySkin(int(v)) || X(int(v)) < 0.005f) continue;
      const bool socket = !visl[v].count(main_island) && Y(int(v)) > -0.03f && Y(int(v)) < 0.03f;
      if (d[v] <= width || (socket && (upper ? Y(int(v)) >= cornerLineY(X(int(v)))
                                             : Y(int(v)) <= cornerLineY(X(int(v))))))
        r.push_back(int(v));
    }
    r.push_back(eye_in);
    r.push_back(eye_out);
    return sorted(r);
  };
  const auto lid_upper = eyelid(d_mu, lid_up_width + 0.001f, true);
  const auto lid_lower = eyelid(d_ml, lid_lo_width + 0.001f, false);
  auto mirrorSet = [&](const std::vector<int>& r) {
    std::vector<int> m;
    for (int v : r) m.push_back(g.sym[size_t(v)]);
    return sorted(m);
  };
  regions["eyelid_upper_l"] = lid_upper;
  regions["eyelid_upper_r"] = mirrorSet(lid_upper);
  regions["eyelid_lower_l"] = lid_lower;
  regions["eyelid_lower_r"] = mirrorSet(lid_lower);
  {
    std::vector<int> el, er;
    for (size_t v = 0; v < nv; ++v) {
      if (g.in(int(v), "eye_l")) el.push_back(int(v));
      if (g.in(int(v), "eye_r")) er.push_back(int(v));
    }
    regions["eye_l"] = el;
    regions["eye_r"] = er;
  }
  {
    std::vector<int> brow;  // a band 1 cm high around the arch
    for (size_t v = 0; v < nv; ++v)
      if (onlySkin(int(v)) && vis(int(v)) && X(int(v)) >= brow_x0 - 0.001f &&
          X(int(v)) <= brow_x1 + 0.001f && std::abs(Y(int(v)) - browY(X(int(v)))) < 0.005f)
        brow.push_back(int(v));
    regions["brow_l"] = sorted(brow);
    regions["brow_r"] = mirrorSet(brow);
  }
  {
    // Nose: above the subnasale, below the nasion, inside the alar grooves, in front of the
    // cheeks (and the nostrils' insides).
    const float xa = fx("fdp.9.1") + 0.002f;
    std::vector<int> nose;
    for (size_t v = 0; v < nv; ++v) {
      if (!onlySkin(int(v))) continue;
      const float y = Y(int(v));
      if (y < Y(subnasale) - 0.002f || y > Y(nasion)) continue;
      const float t = (y - Y(subnasale)) / (Y(nasion) - Y(subnasale));
      const float xmax = xa + t * (nose_w + 0.002f - xa);
      if (std::abs(X(int(v))) > xmax) continue;
      if (Z(int(v)) < Z(nasion) - 0.012f) continue;
      nose.push_back(int(v));
    }
    regions["nose"] = sorted(nose);
  }
  regions["ear_l"] = sorted(ear);
  regions["ear_r"] = mirrorSet(ear);
  {
    // Jaw: the lower face that moves with the mandible: below the mouth corners and the
    // subnasale, in front of the jaw corners, down to the submental fold. Neck: below the
    // menton behind the chin, and below the top of the spine (7.1) behind the ears.
    std::vector<int> jaw, neck;
    const float z_jaw = fz("fdp.2.13") - 0.01f;
    for (size_t v = 0; v < nv; ++v) {
      if (!onlySkin(int(v)) || ear_set.count(int(v))) continue;
      const float y = Y(int(v)), z = Z(int(v));
      const bool front_neck = y < Y(menton) - 0.01f && z < Z(menton) - 0.012f;
      const bool back_neck = z < fz("fdp.10.3") && y < fy("fdp.7.1");
      if (front_neck || back_neck || y < Y(menton) - 0.035f)
        neck.push_back(int(v));
      else if (y < corner_y + 0.001f && z > z_jaw && y < Y(subnasale) - 0.01f &&
               !std::binary_search(regions["lips_upper"].begin(), regions["lips_upper"].end(),
                                   int(v)))
        jaw.push_back(int(v));
    }
    regions["jaw"] = sorted(jaw);
    regions["neck"] = sorted(neck);
  }
  {
    // Scalp: above the hairline height in front of the ears, above the ear tops beside them,
    // above the lobes behind them.
    const float z_ear_front = fz("fdp.10.9"), z_ear_back = fz("fdp.10.3");
    std::vector<int> scalp;
    for (size_t v = 0; v < nv; ++v) {
      if (!onlySkin(int(v)) || ear_set.count(int(v))) continue;
      const float y = Y(int(v)), z = Z(int(v));
      const bool s = (z >= z_ear_front && y > y_hair - 0.012f * std::abs(X(int(v))) / 0.05f) ||
                     (z < z_ear_front && z >= z_ear_back && y > fy("fdp.10.1") + 0.005f) ||
                     (z < z_ear_back && y > fy("fdp.10.5"));
      if (s) scalp.push_back(int(v));
    }
    regions["scalp"] = sorted(scalp);
  }
  {
    std::vector<int> m;
    for (size_t v = 0; v < nv; ++v)
      if (g.in(int(v), "mouth_cavity")) m.push_back(int(v));
    regions["mouth_cavity"] = m;
  }

  // --- iBUG 68 ---
  std::map<int, SP> ib;
  // Jaw 0..16 along the frontal outline from the eye-corner height (right, -X) over the
  // chin (8) to the left (16), equally spaced in arc length.
  // alongJaw goes from the eye height (t=0) to the chin (t=1): ibug 16 is t=0.
  for (int k = 0; k <= 8; ++k) ib[16 - k] = SP{k == 8 ? menton : alongJaw(float(k) / 8.f)};
  for (int k = 0; k < 8; ++k) ib[k] = g.mirror(ib[16 - k]);
  // Brows: 22..26 left brow from inner to outer (person's left = image right), 17..21 mirrored.
  for (int k = 0; k < 5; ++k) {
    const size_t i = size_t(std::lround(float(k) * float(brow_line.size() - 1) / 4.f));
    ib[22 + k] = SP{brow_line[i]};
    ib[21 - k] = g.mirror(ib[22 + k]);
  }
  // Nose: 27 nasion .. 30 tip on the dorsum, 31..35 the nostril base from right to left.
  {
    std::vector<int> dorsum;
    for (int v : upper_prof)
      if (Y(v) >= Y(tip) && Y(v) <= Y(nasion)) dorsum.push_back(v);
    std::sort(dorsum.begin(), dorsum.end(), [&](int a, int b) { return Y(a) > Y(b); });
    for (int k = 0; k < 4; ++k)
      ib[27 + k] = polylineAt(g, dorsum, 1, Y(nasion) + float(k) / 3.f * (Y(tip) - Y(nasion)));
    ib[33] = SP{subnasale};
    ib[35] = fdp["fdp.9.5"];
    ib[31] = g.mirror(ib[35]);
    ib[34] = SP{frontPoint(0.5f * fx("fdp.9.5"), Y(subnasale) + 0.001f)};
    ib[32] = g.mirror(ib[34]);
  }
  // Eyes: left eye 42 inner, 43/44 upper lid at 1/3 and 2/3, 45 outer, 46/47 lower lid.
  {
    auto lidAt = [&](const std::vector<int>& m, float t) {
      const float x = X(eye_in) + t * (X(eye_out) - X(eye_in));
      return SP{argBest(
          g, [&](int v) { return std::count(m.begin(), m.end(), v) > 0; },
          [&](int v) { return -std::abs(X(v) - x); })};
    };
    ib[42] = SP{eye_in};
    ib[43] = lidAt(margin_up, 1.f / 3);
    ib[44] = lidAt(margin_up, 2.f / 3);
    ib[45] = SP{eye_out};
    ib[46] = lidAt(margin_lo, 2.f / 3);
    ib[47] = lidAt(margin_lo, 1.f / 3);
    // right eye (36 outer .. 41): mirror of the left eye
    ib[36] = g.mirror(ib[45]);
    ib[37] = g.mirror(ib[44]);
    ib[38] = g.mirror(ib[43]);
    ib[39] = g.mirror(ib[42]);
    ib[40] = g.mirror(ib[47]);
    ib[41] = g.mirror(ib[46]);
  }
  // Mouth: outer 48 (right corner) .. 54 (left corner) over the upper lip, 55..59 lower;
  // inner 60 (right corner) .. 64 (left), 65..67 lower.
  {
    ib[54] = SP{corner_l};
    ib[48] = g.mirror(ib[54]);
    ib[51] = SP{upper_lip_front};
    ib[52] = fdp["fdp.8.10"];  // left Cupid's bow peak
    ib[50] = g.mirror(ib[52]);
    ib[53] = polylineAt(g, outer_up, 0, 0.5f * (X(corner_l) + fx("fdp.8.10")));
    ib[49] = g.mirror(ib[53]);
    ib[57] = SP{lower_lip_front};
    ib[56] = polylineAt(g, outer_lo, 0, 0.33f * X(corner_l));
    ib[55] = polylineAt(g, outer_lo, 0, 0.7f * X(corner_l));
    ib[58] = g.mirror(ib[56]);
    ib[59] = g.mirror(ib[55]);
    ib[64] = SP{corner_l};
    ib[60] = g.mirror(ib[64]);
    ib[62] = SP{stomion_up};
    ib[63] = fdp["fdp.2.6"];
    ib[61] = g.mirror(ib[63]);
    ib[66] = SP{stomion_lo};
    ib[65] = fdp["fdp.2.8"];
    ib[67] = g.mirror(ib[65]);
  }
  if (ib.size() != 68) die("ibug table incomplete");

  // --- write ---
  std::error_code ec;
  fs::create_directories(out, ec);
  auto write = [&](const std::string& name, json j) {
    std::ofstream o(out / name);
    o << j.dump(1) << "\n";
    if (!o) die("cannot write " + (out / name).string());
  };
  {
    json j;
    j["geometry_hash"] = hash;
    j["comment"] =
        "MPEG-4 FDP feature points (groups 2-11) of the template, by photohead_annotate_template";
    json arr = json::array();
    // Natural order: group, then index.
    std::vector<std::pair<std::pair<int, int>, std::string>> ids;
    for (auto& [id, s] : fdp) {
      int gi = 0, ii = 0;
      std::sscanf(id.c_str(), "fdp.%d.%d", &gi, &ii);
      ids.push_back({{gi, ii}, id});
    }
    std::sort(ids.begin(), ids.end());
    for (auto& [k, id] : ids) {
      if (id == "fdp.3.5")
        arr.push_back(hitJson(id, pupil));
      else if (id == "fdp.3.6") {
        Hit h = pupil;
        for (int k2 = 0; k2 < 3; ++k2) h.v[k2] = g.sym[size_t(pupil.v[k2])];
        arr.push_back(hitJson(id, h));
      } else
        arr.push_back(spJson(id, fdp[id]));
    }
    j["fdp"] = arr;
    write("fdp.json", j);
    std::printf("fdp: %zu points\n", arr.size());
  }
  {
    json j;
    j["geometry_hash"] = hash;
    j["comment"] = "iBUG 68-point correspondences (0-based, iBUG order)";
    json arr = json::array();
    for (auto& [k, s] : ib) arr.push_back(spJson("ibug." + std::to_string(k), s));
    j["ibug"] = arr;
    write("ibug.json", j);
  }
  {
    json j;
    j["geometry_hash"] = hash;
    j["comment"] = "mirror vertex of every vertex (x -> -x)";
    j["symmetry"] = g.sym;
    write("symmetry.json", j);
  }
  {
    json j;
    j["geometry_hash"] = hash;
    j["comment"] =
        "front_outline: frontal occluding contour without the ears, from the top of the head down "
        "the left (+X) side to the chin and up the right side; profile_outline: the skin midline "
        "ordered from the front of the neck over the face and skull to the back of the neck";
    j["front_outline"] = front_outline;
    j["profile_outline"] = midline;
    j["regions"] = regions;
    write("regions.json", j);
  }
  for (auto& [name, r] : regions) std::printf("region %-15s %zu\n", name.c_str(), r.size());
  return 0;
}

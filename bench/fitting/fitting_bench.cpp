// Fitting benchmark on ICT-FaceKit identities (see bench/fitting.sh). Oracle inputs: landmarks
// projected from the known mesh and silhouettes rasterised from it; error: distance from every
// true narrow-face vertex to the fitted surface after a similarity alignment on landmarks.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>

#include "core/mesh.h"
#include "fitting/fit.h"
#include "fitting/model_fit.h"
#include "head/template_head.h"
#include "landmarks/profile_landmarks.h"
#include "render/rasterize.h"
#include "synth/synth.h"

namespace fs = std::filesystem;
using namespace ph;

namespace {

// The photos' landmarks are the true landmark vertices projected: no detector convention
// (ModelFitOptions::front_anchor_offset_m) to undo.
ModelFitOptions exactPhotos() {
  ModelFitOptions o;
  o.front_anchor_offset_m.clear();
  return o;
}

using K = CGAL::Simple_cartesian<double>;
using Tri = K::Triangle_3;
using Tree = CGAL::AABB_tree<
    CGAL::AABB_traits<K, CGAL::AABB_triangle_primitive<K, std::vector<Tri>::iterator>>>;

constexpr int kNarrowFaceLast = 6705;
constexpr float kCmToM = 0.01f;

std::vector<Vec3f> readObjPositions(const fs::path& path) {
  std::ifstream in(path);
  std::vector<Vec3f> v;
  std::string line;
  while (std::getline(in, line)) {
    if (line.size() < 2 || line[0] != 'v' || line[1] != ' ') continue;
    float x, y, z;
    if (std::sscanf(line.c_str() + 2, "%f %f %f", &x, &y, &z) == 3)
      v.emplace_back(x * kCmToM, y * kCmToM, z * kCmToM);
  }
  return v;
}

// Pixel-centre coverage (closed rule) of all triangles.
Raster<uint8_t> rasterise(std::span<const Vec3f> pos, std::span<const Vec3i> tris,
                          const Camera& cam) {
  Raster<uint8_t> mask(cam.width, cam.height, 0);
  std::vector<Vec2f> p(pos.size());
  for (size_t i = 0; i < pos.size(); ++i) p[i] = cam.project(pos[i]).head<2>();
  fillTriangles(p, tris, 255, &mask);
  return mask;
}

// Vertices of the triangles that a z-buffer shows from orthographic views around the head (the
// mesh's outer surface, not e.g. the inner lips and eyelids that ICT's face lacks).
std::vector<char> outerVertices(std::span<const Vec3f> pos, std::span<const Vec3i> tris) {
  Eigen::AlignedBox3f box;
  for (const Vec3f& p : pos) box.extend(p);
  std::vector<char> seen(pos.size(), 0);
  const int W = 512;
  for (float yaw : {0.0f, 45.0f, -45.0f, 90.0f, -90.0f}) {
    const Camera cam =
        Camera::orbitOrthographic(yaw, 0, box.center(), 480.0f / box.sizes().maxCoeff(), W, W);
    std::vector<float> depth(size_t(W) * W, std::numeric_limits<float>::max());
    std::vector<int> id(size_t(W) * W, -1);
    std::vector<Vec3f> q(pos.size());
    for (size_t i = 0; i < pos.size(); ++i) q[i] = cam.project(pos[i]);
    for (size_t f = 0; f < tris.size(); ++f) {
      const Vec3f a = q[size_t(tris[f][0])], b = q[size_t(tris[f][1])], c = q[size_t(tris[f][2])];
      const float area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
      if (area == 0) continue;
      const int x0 = std::max(0, int(std::floor(std::min({a.x(), b.x(), c.x()}))));
      const int x1 = std::min(W - 1, int(std::ceil(std::max({a.x(), b.x(), c.x()}))));
      const int y0 = std::max(0, int(std::floor(std::min({a.y(), b.y(), c.y()}))));
      const int y1 = std::min(W - 1, int(std::ceil(std::max({a.y(), b.y(), c.y()}))));
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const float px = x + 0.5f, py = y + 0.5f;
          const float w0 = ((b.x() - px) * (c.y() - py) - (b.y() - py) * (c.x() - px)) / area;
          const float w1 = ((c.x() - px) * (a.y() - py) - (c.y() - py) * (a.x() - px)) / area;
          const float w2 = 1 - w0 - w1;
          if (w0 < 0 || w1 < 0 || w2 < 0) continue;
          const float z = w0 * a.z() + w1 * b.z() + w2 * c.z();
          const size_t k = size_t(y) * W + size_t(x);
          if (z < depth[k]) depth[k] = z, id[k] = int(f);
        }
    }
    for (int f : id)
      if (f >= 0)
        for (int k = 0; k < 3; ++k) seen[size_t(tris[size_t(f)][k])] = 1;
  }
  return seen;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(p * double(v.size() - 1) + 0.5))];
}

Vec3f evalPoint(const SurfacePoint& sp, std::span<const Vec3f> pos) {
  Vec3f p = Vec3f::Zero();
  for (int k = 0; k < 3; ++k)
    if (sp.vertices[k] >= 0) p += sp.weights[k] * pos[size_t(sp.vertices[k])];
  return p;
}

// Mirror map by nearest neighbour of (-x, y, z) on a hash grid.
std::vector<int> mirrorMap(std::span<const Vec3f> pos, float cell) {
  std::map<std::tuple<int, int, int>, std::vector<int>> grid;
  auto key = [&](const Vec3f& p) {
    return std::make_tuple(int(std::floor(p.x() / cell)), int(std::floor(p.y() / cell)),
                           int(std::floor(p.z() / cell)));
  };
  for (size_t i = 0; i < pos.size(); ++i) grid[key(pos[i])].push_back(int(i));
  std::vector<int> out(pos.size(), -1);
  for (size_t i = 0; i < pos.size(); ++i) {
    const Vec3f m(-pos[i].x(), pos[i].y(), pos[i].z());
    auto [kx, ky, kz] = key(m);
    float best = 1e30f;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = grid.find({kx + dx, ky + dy, kz + dz});
          if (it == grid.end()) continue;
          for (int j : it->second) {
            const float d = (pos[size_t(j)] - m).squaredNorm();
            if (d < best) best = d, out[i] = j;
          }
        }
  }
  return out;
}

struct Stats {
  std::vector<double> all;
  void add(const std::vector<double>& d) { all.insert(all.end(), d.begin(), d.end()); }
  double median() {
    std::vector<double> v = all;
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
  }
  double mean() const {
    double s = 0;
    for (double d : all) s += d;
    return s / double(all.size());
  }
};

// "N" or "LO-HI" (inclusive).
void parseRange(const std::string& r, int* lo, int* hi) {
  const size_t dash = r.find('-');
  *lo = std::stoi(r.substr(0, dash));
  *hi = dash == std::string::npos ? *lo : std::stoi(r.substr(dash + 1));
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  std::string shared =
      std::getenv("PHOTOHEAD_SHARED_DIR") ? std::getenv("PHOTOHEAD_SHARED_DIR") : "../shared";
  int heads = 20;
  int drop_lo = -1, drop_hi = -1;          // ibug landmarks left out of the inputs (diagnostics)
  bool profile_midline = false;            // profile landmarks on the midline only
  std::vector<char> profile_extra(68, 0);  // with --profile-midline: off-midline ibug kept too
  bool regions = false;                    // per-region error breakdown on stderr
  bool e2e_people = false;                 // the people of bench/e2e instead of this bench's own
  // --photos: the e2e bench's photos of the --e2e-people (960 x 1200, orthographic), with their
  // ground-truth landmarks, masks at the pipeline's 800 fitting rows and the pipeline's
  // intrinsics: what separates this bench's exact inputs from the pipeline's.
  bool photos = false, photo_seg = false, photo_profile_points = false;
  bool photo_front_fdp = false;  // --photo-front-fdp: the photos' true front FDP points too
  float extra_noise = 0;  // Gaussian noise on the --profile-extra points, fraction of head height
  std::string error_map;  // PNG prefix: per-vertex mean error of each stage drawn on the face
  std::string template_kind = "auto";
  FitOptions options;
  options.use_outline_features =
      false;  // ICT's jaw landmarks are fixed vertices, not outline points
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return std::string(argv[++i]); };
    if (a == "--heads")
      heads = std::stoi(next());
    else if (a == "--template")
      template_kind = next();
    else if (a == "--rounds")
      options.icp_rounds = std::stoi(next());
    else if (a == "--soft-rounds")
      options.soft_rounds = std::stoi(next());
    else if (a == "--soft-weight")
      options.soft_weight = std::stof(next());
    else if (a == "--soft-iterations")
      options.soft.iterations = std::stoi(next());
    else if (a == "--soft-no-patches")
      options.soft_patches = false;
    else if (a == "--soft-patch-weight")
      options.soft_patch_weight = std::stof(next());
    else if (a == "--soft-laplacian")
      options.soft.laplacian_detail = true;
    else if (a == "--soft-area-power")
      options.soft.area_weight_power = std::stod(next());
    else if (a == "--soft-cg")
      options.soft.cg_max_iterations = std::stoi(next());
    else if (a == "--soft-cg-tol")
      options.soft.cg_tolerance = std::stod(next());
    else if (a == "--soft-region")
      options.soft_region_radius = std::stof(next());
    else if (a == "--profile-below")
      options.profile_contour_below_chin = std::stof(next());
    else if (a == "--soft-contour-weight")
      options.soft_contour_weight = std::stof(next());
    else if (a == "--soft-uniform")
      options.soft.cotangent = false;
    else if (a == "--soft-reg")
      options.soft.regularization = std::stod(next());
    else if (a == "--patch")
      options.feature_patch_radius = std::stof(next());
    else if (a == "--arap-iterations")
      options.arap.iterations = std::stoi(next());
    else if (a == "--global-rounds")
      options.global_contour_rounds = std::stoi(next());
    else if (a == "--symmetry")
      options.symmetry_weight = std::stof(next());
    else if (a == "--front-min")
      options.front_contour_min_height = std::stof(next());
    else if (a == "--drop")
      parseRange(next(), &drop_lo, &drop_hi);
    else if (a == "--slide-both")
      options.landmark_slide_both_views = true;
    else if (a == "--sre")
      options.arap.rotation_smoothing = std::stod(next());
    else if (a == "--no-taper")
      options.global_taper = false;
    else if (a == "--taper-prior")
      options.global_taper_prior = std::stof(next());
    else if (a == "--normal-cos")
      options.contour_normal_max_cos = std::stof(next());
    else if (a == "--contour-step")
      options.contour_step = std::stof(next());
    else if (a == "--slide")
      options.landmark_slide_weight = std::stof(next());
    else if (a == "--front-max")
      options.front_contour_max_height = std::stof(next());
    else if (a == "--profile-midline")
      profile_midline = true;
    else if (a == "--profile-extra") {  // e.g. 42-47,22-26: midline plus these off-midline points
      profile_midline = true;
      std::stringstream list(next());
      for (std::string r; std::getline(list, r, ',');) {
        int lo = 0, hi = 0;
        parseRange(r, &lo, &hi);
        for (int k = std::max(0, lo); k <= hi && k < 68; ++k) profile_extra[size_t(k)] = 1;
      }
    } else if (a == "--photos")
      photos = true;
    else if (a == "--photo-seg")  // with --photos: the product's segmentation, not the true masks
      photos = photo_seg = true;
    else if (a == "--photo-profile-points")  // --photo-seg, and detectProfile's points too
      photos = photo_seg = photo_profile_points = true;
    else if (a == "--photo-front-fdp")
      photos = photo_front_fdp = true;
    else if (a == "--e2e-people")
      e2e_people = true;
    else if (a == "--profile-extra-noise")
      extra_noise = std::stof(next());
    else if (a == "--max-dist")
      options.contour_max_distance = std::stof(next());
    else if (a == "--regions")
      regions = true;
    else if (a == "--error-map")
      error_map = next();
    else if (a == "--outline")
      options.use_outline_features = true;
    else if (a == "--no-profile-contour")
      options.nonrigid_profile_contour = false;
    else if (a == "--no-front-contour")
      options.nonrigid_front_contour = false;
    else if (a == "--no-fix-profile")
      options.fix_profile_pose = false;
    else if (a == "--prior-both")
      ;  // read below, with the shape model
    else {
      std::cerr << "unknown argument " << a << "\n";
      return 2;
    }
  }
  if (photos && extra_noise > 0) {
    std::cerr << "--profile-extra-noise applies to the exact projections, not to --photos\n";
    return 2;
  }
  const fs::path dir = fs::path(shared) / "datasets" / "ict-facekit";
  if (!fs::exists(dir / "generic_neutral_mesh.obj")) {
    std::cout << "SKIP: " << dir << " not found (../shared absent)\n";
    std::cout << R"({"skipped": true, "reason": "ict-facekit not found"})"
              << "\n";
    return 0;
  }
  auto neutral_mesh = readMesh(dir / "generic_neutral_mesh.obj");
  if (!neutral_mesh) {
    std::cerr << neutral_mesh.error().toString() << "\n";
    return 1;
  }
  const std::vector<Vec3f> neutral = readObjPositions(dir / "generic_neutral_mesh.obj");
  if (int(neutral.size()) != neutral_mesh->numVertices()) {
    std::cerr << "OBJ vertex order mismatch\n";
    return 1;
  }
  std::vector<std::vector<Vec3f>> ids;
  for (int k = 0; k < 30; ++k) {
    char name[64];
    std::snprintf(name, sizeof name, "identity%03d.obj", k);
    ids.push_back(readObjPositions(dir / name));
    if (ids.back().size() != neutral.size()) {
      std::cerr << "bad identity " << name << "\n";
      return 1;
    }
  }
  nlohmann::json vij;
  std::ifstream(dir / "vertex_indices.json") >> vij;
  const std::vector<int> lmk = vij["idx_to_landmark_verts"].get<std::vector<int>>();
  // Region of each narrow-face vertex: the landmark group nearest on the neutral mesh, and the
  // forehead above the brows. 0 forehead, 1 brows, 2 eyes, 3 nose, 4 mouth, 5 cheeks/jaw.
  const char* kRegionNames[6] = {"forehead", "brows", "eyes", "nose", "mouth", "cheek_jaw"};
  std::vector<int> region(size_t(kNarrowFaceLast) + 1, 5);
  {
    float brow_y = 0;
    for (int i = 17; i <= 26; ++i) brow_y += neutral[size_t(lmk[size_t(i)])].y() / 10;
    for (int v = 0; v <= kNarrowFaceLast; ++v) {
      const Vec3f& p = neutral[size_t(v)];
      if (p.y() > brow_y + 0.01f) {
        region[size_t(v)] = 0;
        continue;
      }
      float best = 1e30f;
      for (int i = 0; i < 68; ++i) {
        const float d = (neutral[size_t(lmk[size_t(i)])] - p).squaredNorm();
        if (d < best) {
          best = d;
          region[size_t(v)] = i <= 16 ? 5 : i <= 26 ? 1 : i <= 35 ? 3 : i <= 47 ? 2 : 4;
        }
      }
    }
  }
  Stats region_stats[3][6];
  std::vector<double> vertex_err[3], vertex_dz[3];
  for (int s = 0; s < 3; ++s)
    vertex_err[s].assign(size_t(kNarrowFaceLast) + 1, 0.0),
        vertex_dz[s].assign(size_t(kNarrowFaceLast) + 1, 0.0);
  double region_signed_z[3][6] = {};
  const std::vector<Vec3i> ict_tris(neutral_mesh->triangles().begin(),
                                    neutral_mesh->triangles().end());

  // The template: photohead's head when installed, else ICT's own neutral mesh as a proxy.
  FitTemplate tmpl;
  std::string template_name;
#if PHOTOHEAD_HAVE_HEAD
  if (template_kind != "ict") {
    auto head = loadTemplateHead();
    if (head) {
      tmpl = makeFitTemplate(*head);
      template_name = "photohead";
    } else if (template_kind == "head") {
      std::cerr << head.error().toString() << "\n";
      return 1;
    }
  }
#endif
  if (template_kind == "head" && template_name.empty()) {
    std::cerr << "photohead_head is not built\n";
    return 1;
  }
  if (template_name.empty()) {
    template_name = "ict_neutral_proxy";
    Mesh m = *neutral_mesh;
    m.setPositions(neutral);
    tmpl.mesh = m;
    for (int i = 0; i < 68; ++i) {
      FeaturePoint f;
      f.id = ibugId(i);
      f.point.vertices = Vec3i(lmk[size_t(i)], -1, -1);
      tmpl.features.push_back(f);
    }
    tmpl.symmetry = mirrorMap(neutral, 0.005f);
    for (int v = 14062; v <= 24590; ++v) tmpl.rigid.push_back(v);  // gums, tongue, teeth, eyeballs
    for (int v = 24591; v < int(neutral.size()); ++v) tmpl.rigid.push_back(v);  // lashes, fluid
    for (int i = 0; i <= 16; ++i) tmpl.outline_features.push_back(ibugId(i));
  }
  std::cerr << "template: " << template_name << ", " << tmpl.mesh.numVertices() << " vertices\n";

  // Template vertices whose fitted -> true distance is reported: skin (or, without parts, every
  // non-rigid vertex).
  std::vector<char> tmpl_skin(size_t(tmpl.mesh.numVertices()), 0);
  {
    const std::vector<int> skin_faces = tmpl.mesh.partFaces("skin");
    for (int f : skin_faces)
      for (int k = 0; k < 3; ++k) tmpl_skin[size_t(tmpl.mesh.triangles()[size_t(f)][k])] = 1;
    if (skin_faces.empty()) {
      std::fill(tmpl_skin.begin(), tmpl_skin.end(), 1);
      for (int v : tmpl.rigid) tmpl_skin[size_t(v)] = 0;
    }
  }
  constexpr int kHeadAndNeckLast = 11247;  // ICT: face 0..9408, head and neck 9409..11247
  std::vector<Vec3i> ict_head_tris;
  for (const Vec3i& t : ict_tris)
    if (t.maxCoeff() <= kHeadAndNeckLast) ict_head_tris.push_back(t);
  std::vector<double> reverse60[3];  // fitted -> true, outer skin within 60 mm of the nose tip

  std::vector<int> tmpl_lmk_features(68, -1);  // template feature index of ibug.N
  for (size_t f = 0; f < tmpl.features.size(); ++f)
    if (auto n = ibugIndex(tmpl.features[f].id); n && *n < 68 && tmpl_lmk_features[size_t(*n)] < 0)
      tmpl_lmk_features[size_t(*n)] = int(f);

  std::optional<synth::IctModel> ict_model;
  if (photos) {
    auto m = synth::loadIctModel(dir, 30);
    if (!m) {
      std::cerr << m.error().toString() << "\n";
      return 1;
    }
    ict_model = std::move(*m);
    e2e_people = true;
  }
  Stats stage[3];
  // Shape prior (issue 18): stage 1 alone on every head (prior_only_*), and with --prior both
  // the two stages replace the fit (the figures above then are the two-stage fit's).
  Stats prior_only;
  std::vector<double> prior_ms;
  std::optional<ShapeModel> shape_model;
  bool prior_both = false;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--prior-both") prior_both = true;
#if PHOTOHEAD_HAVE_HEAD
  if (template_name == "photohead")
    if (auto sm = loadShapeModel(); sm && sm->numVertices() == tmpl.mesh.numVertices())
      shape_model = std::move(*sm);
#endif
  // The e2e bench's measure, for comparing the two: true points within 100 (60) mm of the nose
  // tip to the fitted skin only (no eyeballs or mouth cavity), full fit.
  std::vector<double> skin100, skin60;
  std::vector<double> fit_ms, fit_cpu_ms;  // wall clock and this thread's CPU time
  int done = 0;
  for (int h = 0; h < heads; ++h) {
    std::mt19937 rng(20260000u + unsigned(h));
    std::normal_distribution<float> normal(0.0f, 1.0f);
    // --e2e-people: the people bench/e2e renders (synth::makeIctHead's seeds and generator).
    std::mt19937_64 e2e_rng(20261000u + unsigned(h));
    std::normal_distribution<float> e2e_normal(0.0f, 1.0f);
    std::vector<Vec3f> person = neutral;
    for (int k = 0; k < 30; ++k) {
      const float w = e2e_people ? e2e_normal(e2e_rng) : normal(rng);
      for (size_t v = 0; v < person.size(); ++v) person[v] += w * (ids[size_t(k)][v] - neutral[v]);
    }
    Eigen::AlignedBox3f box;
    for (int v = 0; v <= 11247; ++v) box.extend(person[size_t(v)]);
    const int W = 512, H = 512;
    const float ppu = 0.85f * float(H) / box.sizes().y();
    const Camera front = Camera::orbitOrthographic(0, 0, box.center(), ppu, W, H);
    const Camera profile = Camera::orbitOrthographic(90, 0, box.center(), ppu, W, H);
    FitInputs in;
    in.front.camera = front;
    in.profile.camera = profile;
    for (int i = 0; i < 68; ++i) {
      const Vec3f p = person[size_t(lmk[size_t(i)])];
      if (i >= drop_lo && i <= drop_hi) continue;
      in.front.landmarks.push_back({ibugId(i), front.project(p).head<2>(), 1.0f});
      // The profile shows the midline and the person's left (+X) side.
      if (i > 16 && p.x() > -0.003f &&
          (!profile_midline || p.x() < 0.003f || profile_extra[size_t(i)])) {
        Vec2f uv = profile.project(p).head<2>();
        if (profile_extra[size_t(i)] && p.x() >= 0.003f && extra_noise > 0) {
          const float sigma_px = extra_noise * ppu * box.sizes().y();
          uv += Vec2f(normal(rng), normal(rng)) * sigma_px;
        }
        in.profile.landmarks.push_back({ibugId(i), uv, 1.0f});
      }
    }
    in.front.mask = rasterise(person, ict_tris, front);
    in.profile.mask = rasterise(person, ict_tris, profile);
    if (photos) {
      synth::IctOptions io;
      io.seed = 20261000u + unsigned(h);
      auto head = synth::makeIctHead(*ict_model, io);
      if (!head) {
        std::cerr << head.error().toString() << "\n";
        return 1;
      }
      if ((head->mesh.positions()[size_t(lmk[30])] - person[size_t(lmk[30])]).norm() > 1e-5f) {
        std::cerr << "--photos: synth::makeIctHead's person differs from this bench's\n";
        return 1;
      }
      Landmarks2D detected_profile;
      for (int view = 0; view < 2; ++view) {
        synth::PhotoOptions po;
        po.width = 960;
        po.height = 1200;
        po.yaw_deg = view == 0 ? 0.0f : 90.0f;
        po.seed = io.seed;
        auto photo = synth::renderPhoto(*head, po);
        if (!photo) {
          std::cerr << photo.error().toString() << "\n";
          return 1;
        }
        const float sc = 800.0f / float(po.height);
        FitView& fv = view == 0 ? in.front : in.profile;
        fv = FitView{};
        fv.camera.width = int(std::lround(po.width * sc));
        fv.camera.height = 800;
        fv.camera.fx *= sc;
        fv.camera.fy *= sc;
        fv.camera.cx = 0.5f * float(po.width) * sc;
        fv.camera.cy = 0.5f * float(po.height) * sc;
        const cv::Mat full(photo->mask.height, photo->mask.width, CV_8UC1, photo->mask.data.data());
        cv::Mat small;
        cv::resize(full, small, cv::Size(fv.camera.width, fv.camera.height), 0, 0, cv::INTER_AREA);
        fv.mask = Raster<uint8_t>(small.cols, small.rows, 0);
        for (int y = 0; y < small.rows; ++y)
          for (int x = 0; x < small.cols; ++x)
            fv.mask.at(x, y) = small.at<uint8_t>(y, x) >= 128 ? 255 : 0;
        if (photo_seg) {
          Image img(fv.camera.width, fv.camera.height, photo->image.channels);
          const cv::Mat src(photo->image.height, photo->image.width, CV_8UC(photo->image.channels),
                            photo->image.pixels.data());
          cv::Mat dst(img.height, img.width, CV_8UC(img.channels), img.pixels.data());
          cv::resize(src, dst, dst.size(), 0, 0, cv::INTER_AREA);
          if (view == 1) {
            auto prof = detectProfile(img);
            if (!prof) {
              std::cerr << "head " << h << " profile: " << prof.error().toString() << "\n";
              return 1;
            }
            fv.mask = prof->mask;
            // The pipeline's cut (PipelineOptions::min_profile_confidence).
            for (const Landmark2D& l : prof->landmarks)
              if (l.confidence >= 0.5f) detected_profile.push_back(l);
          } else {
            Eigen::AlignedBox2f face;
            for (const Landmark2D& l : photo->landmarks)
              if (ibugIndex(l.id)) face.extend(l.position * sc);
            auto seg = segmentHead(img, ProfileOptions{}, {face});
            if (!seg) {
              std::cerr << "head " << h << " front: " << seg.error().toString() << "\n";
              return 1;
            }
            fv.mask = std::move(*seg);
          }
        }
        if (view == 1 && photo_profile_points) {
          fv.landmarks = detected_profile;
          continue;
        }
        for (Landmark2D l : photo->landmarks) {
          const auto n = ibugIndex(l.id);
          bool keep = false;
          if (view == 0)
            keep = n.has_value() || (photo_front_fdp && l.id.rfind("fdp.", 0) == 0);
          else
            keep = l.id.rfind("profile.", 0) == 0 ||
                   (l.id.rfind("fdp.", 0) == 0 && l.id != "fdp.8.3" && l.id != "fdp.8.4") ||
                   l.id == "ibug.45" || l.id == "ibug.26" || (n && profile_extra[size_t(*n)]);
          if (!keep) continue;
          l.position *= sc;
          fv.landmarks.push_back(l);
        }
      }
    }

    timespec c0, c1;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
    const auto t0 = std::chrono::steady_clock::now();
    if (std::getenv("FIT_LIST_INPUTS"))
      for (int view = 0; view < 2; ++view) {
        const FitView& fv = view == 0 ? in.front : in.profile;
        std::fprintf(stderr, "cam %d %d %d %f %f %f %f\n", view, fv.camera.width, fv.camera.height,
                     fv.camera.fx, fv.camera.fy, fv.camera.cx, fv.camera.cy);
      }
    if (std::getenv("FIT_LIST_INPUTS"))
      for (int view = 0; view < 2; ++view)
        for (const Landmark2D& l : (view == 0 ? in.front : in.profile).landmarks)
          std::fprintf(stderr, "input %d %s %s %.1f %.1f %.2f\n", h, view ? "profile" : "front",
                       l.id.c_str(), l.position.x(), l.position.y(), l.confidence);
    auto fit = prior_both && shape_model
                   ? fitHeadWithPrior(tmpl, *shape_model, in, options, exactPhotos(), true)
                   : fitHead(tmpl, in, options);
    const auto t1 = std::chrono::steady_clock::now();
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
    fit_cpu_ms.push_back(1e3 * double(c1.tv_sec - c0.tv_sec) +
                         1e-6 * double(c1.tv_nsec - c0.tv_nsec));
    if (!fit) {
      std::cerr << "head " << h << ": " << fit.error().toString() << "\n";
      continue;
    }
    fit_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());

    if (!error_map.empty() && h == 0) {
      // Overlay: truth silhouette red, fitted (full) green, global blue, per view.
      for (int view = 0; view < 2; ++view) {
        const Camera& cam = view == 0 ? fit->front_camera : fit->profile_camera;
        const Raster<uint8_t>& truth = view == 0 ? in.front.mask : in.profile.mask;
        const Raster<uint8_t> full = rasterise(fit->mesh.positions(), fit->mesh.triangles(), cam);
        const Raster<uint8_t> glob =
            rasterise(fit->global_mesh.positions(), fit->global_mesh.triangles(), cam);
        cv::Mat img(H, W, CV_8UC3);
        for (int y = 0; y < H; ++y)
          for (int x = 0; x < W; ++x)
            img.at<cv::Vec3b>(y, x) = cv::Vec3b(glob.at(x, y) ? 200 : 0, full.at(x, y) ? 200 : 0,
                                                truth.at(x, y) ? 200 : 0);
        for (const Landmark2D& l : (view == 0 ? in.front : in.profile).landmarks)
          cv::circle(img, cv::Point(int(l.position.x()), int(l.position.y())), 1,
                     cv::Scalar(255, 255, 255), cv::FILLED);
        cv::imwrite(error_map + "_overlay" + std::to_string(view) + ".png", img);
      }
    }
    // Ground truth points and the landmark pairs for the similarity alignment (jaw excluded).
    std::vector<Vec3f> truth_lmk;
    for (int i = 17; i < 68; ++i) truth_lmk.push_back(person[size_t(lmk[size_t(i)])]);
    if (shape_model) {
      // Stage 1 alone, measured as the stages below are.
      const auto p0 = std::chrono::steady_clock::now();
      auto s1 = fitShapeModel(tmpl, *shape_model, in, exactPhotos(), options);
      prior_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - p0).count());
      if (s1) {
        Eigen::Matrix3Xf a(3, 51), b(3, 51);
        Mesh m = tmpl.mesh;
        m.setPositions(s1->neutral);
        for (int i = 17; i < 68; ++i) {
          a.col(i - 17) =
              evalPoint(tmpl.features[size_t(tmpl_lmk_features[size_t(i)])].point, m.positions());
          b.col(i - 17) = truth_lmk[size_t(i - 17)];
        }
        const Eigen::Matrix4f T = Eigen::umeyama(a, b, true);
        std::vector<K::Point_3> P;
        for (const Vec3f& p : s1->neutral) {
          const Vec3f q = T.block<3, 3>(0, 0) * p + T.block<3, 1>(0, 3);
          P.emplace_back(q.x(), q.y(), q.z());
        }
        std::vector<Tri> tris;
        for (const Vec3i& t : m.triangles())
          tris.emplace_back(P[size_t(t[0])], P[size_t(t[1])], P[size_t(t[2])]);
        Tree tree(tris.begin(), tris.end());
        tree.accelerate_distance_queries();
        std::vector<double> d;
        for (int v = 0; v <= kNarrowFaceLast; ++v) {
          const Vec3f& p = person[size_t(v)];
          d.push_back(1000.0 * std::sqrt(tree.squared_distance(K::Point_3(p.x(), p.y(), p.z()))));
        }
        prior_only.add(d);
      } else {
        std::cerr << "head " << h << ": stage 1: " << s1.error().toString() << "\n";
      }
    }
    const Mesh* meshes[3] = {&tmpl.mesh, &fit->global_mesh, &fit->mesh};
    double med[3];
    for (int s = 0; s < 3; ++s) {
      const auto pos = meshes[s]->positions();
      std::vector<Vec3f> src;
      for (int i = 17; i < 68; ++i)
        src.push_back(evalPoint(tmpl.features[size_t(tmpl_lmk_features[size_t(i)])].point, pos));
      Eigen::Matrix3Xf a(3, src.size()), b(3, src.size());
      for (size_t i = 0; i < src.size(); ++i)
        a.col(long(i)) = src[i], b.col(long(i)) = truth_lmk[i];
      const Eigen::Matrix4f T = Eigen::umeyama(a, b, true);
      std::vector<Tri> tris;
      std::vector<K::Point_3> P;
      for (const Vec3f& p : pos) {
        const Vec3f q = T.block<3, 3>(0, 0) * p + T.block<3, 1>(0, 3);
        P.emplace_back(q.x(), q.y(), q.z());
      }
      for (const Vec3i& t : meshes[s]->triangles())
        tris.emplace_back(P[size_t(t[0])], P[size_t(t[1])], P[size_t(t[2])]);
      Tree tree(tris.begin(), tris.end());
      tree.accelerate_distance_queries();
      std::vector<double> d;
      for (int v = 0; v <= kNarrowFaceLast; ++v) {
        const Vec3f& p = person[size_t(v)];
        const K::Point_3 q(p.x(), p.y(), p.z());
        d.push_back(1000.0 * std::sqrt(tree.squared_distance(q)));
        if (!error_map.empty()) {
          vertex_err[s][size_t(v)] += d.back();
          vertex_dz[s][size_t(v)] += 1000.0 * (p.z() - tree.closest_point(q).z());
        }
        if (regions) {
          region_stats[s][region[size_t(v)]].all.push_back(d.back());
          region_signed_z[s][region[size_t(v)]] += 1000.0 * (p.z() - tree.closest_point(q).z());
        }
      }
      if (s > 0) {
        // The other direction, against flaps and spikes the true -> fitted distance misses.
        std::vector<Vec3f> aligned;
        for (const Vec3f& p : pos) aligned.push_back(T.block<3, 3>(0, 0) * p + T.block<3, 1>(0, 3));
        const std::vector<char> outer = outerVertices(aligned, meshes[s]->triangles());
        std::vector<Tri> true_tris;
        for (const Vec3i& t : ict_head_tris) {
          const Vec3f &a = person[size_t(t[0])], &b = person[size_t(t[1])],
                      &c = person[size_t(t[2])];
          true_tris.emplace_back(K::Point_3(a.x(), a.y(), a.z()), K::Point_3(b.x(), b.y(), b.z()),
                                 K::Point_3(c.x(), c.y(), c.z()));
        }
        Tree true_tree(true_tris.begin(), true_tris.end());
        true_tree.accelerate_distance_queries();
        const Vec3f nose = person[size_t(lmk[30])];
        for (size_t v = 0; v < aligned.size(); ++v) {
          if (!outer[v] || !tmpl_skin[v] || (aligned[v] - nose).norm() > 0.06f) continue;
          const K::Point_3 q(aligned[v].x(), aligned[v].y(), aligned[v].z());
          reverse60[s].push_back(1000.0 * std::sqrt(true_tree.squared_distance(q)));
          if (std::getenv("FIT_LIST_FAR") && s == 2 && reverse60[s].back() > 4.0) {
            const Vec3f d = aligned[v] - nose;
            std::fprintf(stderr, "far: head %d vertex %zu %.1f mm at (%.0f, %.0f, %.0f) mm\n", h, v,
                         reverse60[s].back(), 1e3 * d.x(), 1e3 * d.y(), 1e3 * d.z());
          }
        }
      }
      stage[s].add(d);
      if (s == 2) {
        std::vector<Tri> skin_tris;
        for (int f : meshes[s]->partFaces("skin")) {
          const Vec3i t = meshes[s]->triangles()[size_t(f)];
          skin_tris.emplace_back(P[size_t(t[0])], P[size_t(t[1])], P[size_t(t[2])]);
        }
        if (!skin_tris.empty()) {
          Tree skin_tree(skin_tris.begin(), skin_tris.end());
          skin_tree.accelerate_distance_queries();
          const Vec3f nose = person[size_t(lmk[30])];
          for (int v = 0; v <= kNarrowFaceLast; ++v) {
            const Vec3f& p = person[size_t(v)];
            const float r = (p - nose).norm();
            if (r > 0.1f) continue;
            const double mm =
                1000.0 * std::sqrt(skin_tree.squared_distance(K::Point_3(p.x(), p.y(), p.z())));
            skin100.push_back(mm);
            if (r <= 0.06f) skin60.push_back(mm);
          }
        }
      }
      Stats one;
      one.add(d);
      med[s] = one.median();
    }
    ++done;
    std::fprintf(stderr,
                 "head %2d: median mm unfitted %.3f global %.3f full %.3f | %.1f ms | lmk rms px "
                 "%.2f/%.2f contour rms px "
                 "%.2f/%.2f (%d/%d) scale %.3f %.3f %.3f\n",
                 h, med[0], med[1], med[2], fit_ms.back(), fit->landmark_rms_px[0],
                 fit->landmark_rms_px[1], fit->contour_rms_px[0], fit->contour_rms_px[1],
                 fit->contour_matches[0], fit->contour_matches[1], fit->axis_scale.x(),
                 fit->axis_scale.y(), fit->axis_scale.z());
  }
  if (done == 0) {
    std::cout << R"({"error": "no head fitted"})"
              << "\n";
    return 1;
  }
  if (regions) {
    for (int r = 0; r < 6; ++r) {
      std::fprintf(stderr, "region %-10s n=%6zu", kRegionNames[r], region_stats[0][r].all.size());
      for (int s = 0; s < 3; ++s)
        std::fprintf(stderr, " | med %.3f mean %.3f dz %+.3f", region_stats[s][r].median(),
                     region_stats[s][r].mean(),
                     region_signed_z[s][r] / double(region_stats[s][r].all.size()));
      std::fprintf(stderr, "\n");
    }
  }
  if (!error_map.empty()) {
    // Front (left half) and left-side (right half) views of the neutral face; colour: mean
    // distance 0..4 mm (jet), and signed depth error (blue: truth behind the fit).
    for (int s = 0; s < 3; ++s) {
      for (int kind = 0; kind < 2; ++kind) {
        cv::Mat img(600, 1200, CV_8UC3, cv::Scalar(255, 255, 255));
        for (int v = 0; v <= kNarrowFaceLast; ++v) {
          const Vec3f& p = neutral[size_t(v)];
          const double e =
              kind == 0 ? vertex_err[s][size_t(v)] / done : vertex_dz[s][size_t(v)] / done;
          const double t =
              kind == 0 ? std::clamp(e / 4.0, 0.0, 1.0) : std::clamp(0.5 + e / 6.0, 0.0, 1.0);
          const cv::Vec3b c(uint8_t(255 * std::clamp(1.5 - std::abs(4 * t - 1), 0.0, 1.0)),
                            uint8_t(255 * std::clamp(1.5 - std::abs(4 * t - 2), 0.0, 1.0)),
                            uint8_t(255 * std::clamp(1.5 - std::abs(4 * t - 3), 0.0, 1.0)));
          const float k = 2000.0f;
          const cv::Point a(int(300 + k * p.x()), int(300 - k * (p.y() - 0.02f)));
          const cv::Point b(int(900 - k * (p.z() - 0.02f)), int(300 - k * (p.y() - 0.02f)));
          if (p.z() > -0.02f) cv::circle(img, a, 2, cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
          if (p.x() > 0) cv::circle(img, b, 2, cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
        }
        cv::imwrite(error_map + "_stage" + std::to_string(s) + (kind ? "_dz" : "_err") + ".png",
                    img);
      }
    }
  }
  std::sort(fit_ms.begin(), fit_ms.end());
  double ms_mean = 0;
  for (double t : fit_ms) ms_mean += t;
  ms_mean /= double(fit_ms.size());
  nlohmann::json out;
  out["heads"] = done;
  out["template"] = template_name;
  out["unfitted_median_mm"] = stage[0].median();
  out["unfitted_mean_mm"] = stage[0].mean();
  out["global_median_mm"] = stage[1].median();
  out["global_mean_mm"] = stage[1].mean();
  out["full_median_mm"] = stage[2].median();
  out["full_mean_mm"] = stage[2].mean();
  out["full_vs_unfitted"] = stage[2].median() / stage[0].median();
  if (shape_model && !prior_only.all.empty()) {
    out["prior_only_median_mm"] = prior_only.median();
    out["prior_only_mean_mm"] = prior_only.mean();
    std::sort(prior_ms.begin(), prior_ms.end());
    out["prior_only_ms_median"] = prior_ms.empty() ? -1.0 : prior_ms[prior_ms.size() / 2];
    out["prior_both_stages"] = prior_both;
  }
  out["full_skin_median_mm_100"] = percentile(skin100, 0.5);
  out["full_skin_median_mm_60"] = percentile(skin60, 0.5);
  // Diagnostics, not the headline: fitted outer skin within 60 mm of the nose tip -> truth.
  out["global_fitted_to_true_p95_mm_60"] = percentile(reverse60[1], 0.95);
  out["global_fitted_to_true_max_mm_60"] = percentile(reverse60[1], 1.0);
  out["full_fitted_to_true_p95_mm_60"] = percentile(reverse60[2], 0.95);
  out["full_fitted_to_true_max_mm_60"] = percentile(reverse60[2], 1.0);
  out["fit_ms"] = ms_mean;
  double cpu_mean = 0;
  for (double t : fit_cpu_ms) cpu_mean += t / double(fit_cpu_ms.size());
  out["fit_cpu_ms"] = cpu_mean;
  out["fit_ms_median"] = fit_ms[fit_ms.size() / 2];
  std::cout << out.dump() << "\n";
  return 0;
}

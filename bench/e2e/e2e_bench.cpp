// End-to-end accuracy: ICT-FaceKit people rendered as front and profile JPEGs, built by the
// whole pipeline with detected landmarks, and compared with the true surface. After a
// similarity alignment on the landmarks 17..67, the distance from each true point of ICT's
// narrow face area to the fitted skin, in mm, over the points within 100 mm and 60 mm of the
// true nose tip; and, against spikes, the 95th percentile and maximum of the distance from the
// outer fitted skin within 60 mm to the true skin (E2E_LIST_FAR=1 lists vertices > 5 mm).
// --oracle front|profile|both feeds the rendered ground truth (front: the 68 iBUG points,
// profile: the midline points) in as landmark corrections, to split the error between the
// detectors and the fit; profile-eye: the profile's true ibug.45 and ibug.26 only; all: both
// and profile-eye; --oracle-ids A,B adds these profile ids to profile-eye and all. Diagnostics:
// --global-rounds, --soft-weight, --icp-rounds, --no-outline, --min-profile-conf, --drop-profile
// A,B (these profile ids never reach the fit), --mismatch, --qa, and fitter settings (--soft-reg,
// --patch, --symmetry, ...). Besides the headline: the median per face region (stderr), after a
// rigid ICP refinement of the alignment (e2e_icp_*), and over the true points renders from
// outside show (e2e_outer_*: no nostril or inner lip surfaces). Two unfitted references on the
// same people: ICT's own generic neutral (e2e_ict_neutral_*) and the shipped shape model's
// neutral on the template's topology (e2e_template_neutral_*, the fit's starting point), each
// over all points and over the outer ones. Last line: JSON.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "bench/common/ict_shapes.h"
#include "bench/common/identity_recovery.h"
#include "bench/common/surface_error.h"
#include "head/shape_model.h"
#include "head/template_head.h"
#include "render/renderer.h"
#include "services/options_json.h"
#include "services/pipeline.h"
#include "synth/synth.h"

namespace {

using namespace ph;
namespace fs = std::filesystem;

using bench::median;
using bench::percentile;
using e2e::kNarrowFaceLast;
constexpr int kHeadAndNeckLast = 11247;  // face 0..9408, head and neck 9409..11247

// #V flags: vertices of triangles that orthographic renders from the front, +-45 and +-90
// degrees of yaw show.
std::vector<char> seenFromOutside(const Mesh& mesh) {
  std::vector<char> seen(size_t(mesh.numVertices()), 0);
  const Eigen::AlignedBox3f box = mesh.bounds();
  for (float yaw : {0.0f, 45.0f, -45.0f, 90.0f, -90.0f}) {
    const Camera cam =
        Camera::orbitOrthographic(yaw, 0, box.center(), 480.0f / box.sizes().maxCoeff(), 512, 512);
    RenderOptions ro;
    ro.shade = false;
    auto view = renderMesh(mesh, cam, ro);
    if (!view) continue;
    for (int32_t f : view->triangle_id.data)
      if (f >= 0)
        for (int k = 0; k < 3; ++k) seen[size_t(mesh.triangles()[size_t(f)][k])] = 1;
  }
  return seen;
}

// A head of the template's topology aligned onto the person `tpos` by the similarity on the
// iBUG points 17..67: its aligned positions and its skin's triangles.
struct AlignedHead {
  std::vector<Vec3f> positions;
  bench::TriangleSet skin;
};
AlignedHead alignOnto(const TemplateHead& tmpl, std::span<const int> tmpl_ibug,
                      std::span<const int> skin_faces, const Mesh& head,
                      const synth::IctModel& model, std::span<const Vec3f> tpos) {
  std::vector<Vec3f> src, dst;
  for (int i = 17; i < 68; ++i) {
    src.push_back(tmpl.ibug[size_t(tmpl_ibug[size_t(i)])].point.position(head));
    dst.push_back(tpos[size_t(model.ibug_vertices[size_t(i)])]);
  }
  const Eigen::Matrix4f T = bench::similarity(src, dst);
  AlignedHead out;
  for (const Vec3f& p : head.positions()) out.positions.push_back(bench::apply(T, p));
  for (int f : skin_faces) {
    const Vec3i t = head.triangles()[size_t(f)];
    out.skin.add(out.positions[size_t(t[0])], out.positions[size_t(t[1])],
                 out.positions[size_t(t[2])]);
  }
  return out;
}

// Rewrites the JPEG at `path` with an EXIF block holding FocalLengthIn35mmFilm (what a phone
// writes), little-endian: IFD0 with the Exif IFD pointer, the Exif IFD with tag 0xA405.
void addExifFocalLength(const fs::path& path, float focal_35mm) {
  std::ifstream in(path, std::ios::binary);
  std::vector<uint8_t> jpeg((std::istreambuf_iterator<char>(in)), {});
  in.close();
  if (jpeg.size() < 2) return;
  const uint16_t f = uint16_t(std::lround(focal_35mm));
  // clang-format off
  const std::vector<uint8_t> tiff = {'I', 'I', 42, 0, 8, 0, 0, 0,                  // header, IFD0 at 8
                                     1, 0,                                         // one entry
                                     0x69, 0x87, 4, 0, 1, 0, 0, 0, 26, 0, 0, 0,    // Exif IFD at 26
                                     0, 0, 0, 0,                                   // no next IFD
                                     1, 0,                                         // one entry
                                     0x05, 0xA4, 3, 0, 1, 0, 0, 0, uint8_t(f & 0xFF), uint8_t(f >> 8),
                                     0, 0, 0, 0, 0, 0};
  // clang-format on
  std::vector<uint8_t> app1 = {0xFF, 0xE1, 0, 0, 'E', 'x', 'i', 'f', 0, 0};
  app1.insert(app1.end(), tiff.begin(), tiff.end());
  app1[2] = uint8_t((app1.size() - 2) >> 8);
  app1[3] = uint8_t((app1.size() - 2) & 0xFF);
  jpeg.insert(jpeg.begin() + 2, app1.begin(), app1.end());
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(jpeg.data()), std::streamsize(jpeg.size()));
}

}  // namespace

int main(int argc, char** argv) {
  int heads = 10;
  int segmentation_rows = 0;  // 0: the pipeline's default
  std::string oracle = "none";
  std::set<std::string> oracle_ids, drop_profile, oracle_front;
  float off_midline_confidence = 1.0f;
  PipelineOptions options;
  // Diagnostics: --no-outline (jaw points not as outline constraints), --min-profile-conf X.
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--no-outline") options.fit.use_outline_features = false;
  // --options JSON: pipeline options over the defaults (services/options_json.h), first.
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--options") {
      const nlohmann::json j = nlohmann::json::parse(argv[i + 1], nullptr, false);
      if (j.is_discarded() || !pipelineOptionsFromJson(j, &options).ok()) {
        std::fprintf(stderr, "e2e: bad --options %s\n", argv[i + 1]);
        return 2;
      }
    }
  bool mismatch = false, qa_table = false;  // --mismatch: each front with another's profile
  // --out-of-model: people drawn with all 100 of ICT's identity modes (shapes.f32, beyond the K
  // the shipped shape model carries) and photographed with random expressions (jaw open, smile,
  // brows raised); the truth is the same person's neutral. --prior off|model|both: the
  // pipeline's shape prior (PipelineOptions::shape_prior; default: the pipeline's default).
  bool out_of_model = false;
  // --varied: each pair drawn with a pinhole camera (22-52 mm equivalent), the profile turned
  // 60-100 degrees, pitch up to +-10 degrees per photo, a light per photo, a cluttered background
  // for every other head and 0-300 hair strands: a quick check of the realistic cases.
  // --vary LIST picks some of them: pinhole,yaw,pitch,light,clutter,hair, and offset (the head
  // off centre, which synth makes by moving the principal point).
  bool varied = false;
  std::set<std::string> vary = {"pinhole", "yaw", "pitch", "light", "clutter", "hair"};
  std::string prior = "default";  // the pipeline's own setting
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--out-of-model") out_of_model = true;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--varied") varied = true;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--vary") {
      varied = true;
      vary.clear();
      std::stringstream list(argv[i + 1]);
      for (std::string f; std::getline(list, f, ',');) vary.insert(f);
    }
  // --exif: pinhole photos carry their focal length in EXIF (as phone photos do), so the
  // pipeline knows it. --no-camera-prior, --no-yaw-estimate, --focal-estimate,
  // --no-focal-estimate: the stage-1 fit without its camera priors or the profile's yaw
  // estimate, with or without the focal-length estimate (ModelFitOptions); --no-focal-select,
  // --no-focal-restart, --focal-penalty X: the estimate without its selection against
  // orthographic or its restart, or with another selection penalty (FocalEstimateOptions).
  bool exif = false;
  // --camera F,D,YAW: every pair through a pinhole camera of F mm (35 mm equivalent) D metres
  // from the head's centre, the profile turned YAW degrees (e.g. 26,0.45,75: the close
  // phone-style photo of issue #19).
  float camera_focal = 0, camera_distance = 0, camera_yaw = 90;
  for (int i = 1; i < argc; ++i) {
    if (i + 1 < argc && std::string(argv[i]) == "--camera")
      std::sscanf(argv[i + 1], "%f,%f,%f", &camera_focal, &camera_distance, &camera_yaw);
    if (std::string(argv[i]) == "--exif") exif = true;
    if (std::string(argv[i]) == "--no-camera-prior") options.model_fit.camera_prior.enabled = false;
    if (std::string(argv[i]) == "--no-focal-estimate") options.model_fit.focal.enabled = false;
    if (std::string(argv[i]) == "--no-skin-labels")  // silhouettes without skin labels
      options.front_silhouette_skin = options.profile_silhouette_skin = false;
    if (std::string(argv[i]) == "--no-anchor-drop") options.model_fit.front_anchor_offset_m.clear();
    if (std::string(argv[i]) == "--focal-estimate") options.model_fit.focal.enabled = true;
    if (std::string(argv[i]) == "--no-focal-select") options.model_fit.focal.select = false;
    if (std::string(argv[i]) == "--no-focal-restart") options.model_fit.focal.restart = false;
    if (i + 1 < argc && std::string(argv[i]) == "--focal-penalty")
      options.model_fit.focal.selection_penalty = std::stof(argv[i + 1]);
    if (std::string(argv[i]) == "--no-yaw-estimate")
      options.model_fit.camera_prior.use_yaw_estimate = false;
  }
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--mismatch") mismatch = true;
    if (std::string(argv[i]) == "--qa") qa_table = true;  // per-head QA figures on stderr
  }
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--oracle") oracle = argv[i + 1];
    if (std::string(argv[i]) == "--prior") prior = argv[i + 1];
    if (std::string(argv[i]) == "--prior-sigma")
      options.model_fit.landmark_sigma = std::stof(argv[i + 1]);
    if (std::string(argv[i]) == "--prior-contour-sigma")
      options.model_fit.contour_sigma = std::stof(argv[i + 1]);
    if (std::string(argv[i]) == "--prior-contour-weight")
      options.model_fit.contour_weight = std::stof(argv[i + 1]);
    if (std::string(argv[i]) == "--prior-modes")
      options.model_fit.identity_modes = std::atoi(argv[i + 1]);
    if (std::string(argv[i]) == "--prior-rounds") options.model_fit.rounds = std::atoi(argv[i + 1]);
    if (std::string(argv[i]) == "--prior-outline")
      options.model_fit.use_outline_features = std::atoi(argv[i + 1]) != 0;
    if (std::string(argv[i]) == "--prior-huber") options.model_fit.huber = std::stof(argv[i + 1]);
    if (std::string(argv[i]) == "--prior-exclude") {  // e.g. ibug.27,ibug.28: left out of stage 1
      std::stringstream list(argv[i + 1]);
      for (std::string id; std::getline(list, id, ',');)
        options.model_fit.excluded_features.push_back(id);
    }
    if (std::string(argv[i]) == "--prior-expressions")
      options.model_fit.fit_expressions = std::atoi(argv[i + 1]) != 0;
    if (std::string(argv[i]) == "--min-profile-conf")
      options.min_profile_confidence = std::stof(argv[i + 1]);
    if (std::string(argv[i]) == "--icp-rounds") options.fit.icp_rounds = std::atoi(argv[i + 1]);
    if (std::string(argv[i]) == "--global-rounds")
      options.fit.global_contour_rounds = std::atoi(argv[i + 1]);
    if (std::string(argv[i]) == "--soft-weight") options.fit.soft_weight = std::stof(argv[i + 1]);
    if (std::string(argv[i]) == "--heads") heads = std::atoi(argv[i + 1]);
    if (std::string(argv[i]) == "--drop-profile") {  // these profile ids do not reach the fit
      std::stringstream list(argv[i + 1]);
      for (std::string id; std::getline(list, id, ',');) drop_profile.insert(id);
    }
    if (std::string(argv[i]) == "--oracle-ids") {  // with --oracle profile-eye|all: these too
      std::stringstream list(argv[i + 1]);
      for (std::string id; std::getline(list, id, ',');) oracle_ids.insert(id);
    }
    if (std::string(argv[i]) == "--oracle-front") {  // e.g. 36-47: only these true front ibug
      std::stringstream list(argv[i + 1]);
      for (std::string r; std::getline(list, r, ',');) {
        const size_t dash = r.find('-');
        const int lo = std::stoi(r.substr(0, dash));
        const int hi = dash == std::string::npos ? lo : std::stoi(r.substr(dash + 1));
        for (int k = lo; k <= hi; ++k) oracle_front.insert(ibugId(k));
      }
      if (oracle == "none") oracle = "front";
    }
    if (std::string(argv[i]) == "--oracle-confidence")  // of the true off-midline profile points
      off_midline_confidence = std::stof(argv[i + 1]);
    if (std::string(argv[i]) == "--patch")
      options.fit.feature_patch_radius = std::stof(argv[i + 1]);
    if (std::string(argv[i]) == "--soft-patch-weight")
      options.fit.soft_patch_weight = std::stof(argv[i + 1]);
    if (std::string(argv[i]) == "--arap-iterations")
      options.fit.arap.iterations = std::atoi(argv[i + 1]);
    if (std::string(argv[i]) == "--soft-rounds") options.fit.soft_rounds = std::atoi(argv[i + 1]);
    if (std::string(argv[i]) == "--soft-area-power")
      options.fit.soft.area_weight_power = std::stod(argv[i + 1]);
    if (std::string(argv[i]) == "--global-contour-weight")
      options.fit.global_contour_weight = std::stof(argv[i + 1]);
    if (std::string(argv[i]) == "--soft-contour-weight")
      options.fit.soft_contour_weight = std::stof(argv[i + 1]);
    if (std::string(argv[i]) == "--taper-prior")
      options.fit.global_taper_prior = std::stof(argv[i + 1]);
    if (std::string(argv[i]) == "--soft-reg")
      options.fit.soft.regularization = std::stod(argv[i + 1]);
    if (std::string(argv[i]) == "--symmetry") options.fit.symmetry_weight = std::stof(argv[i + 1]);
    if (std::string(argv[i]) == "--slide")
      options.fit.landmark_slide_weight = std::stof(argv[i + 1]);
    if (std::string(argv[i]) == "--jitter-crops")
      options.front.jitter_crops = std::atoi(argv[i + 1]);
    if (std::string(argv[i]) == "--segmentation-rows") segmentation_rows = std::atoi(argv[i + 1]);
  }
  const char* shared = std::getenv("PHOTOHEAD_SHARED_DIR");
  const fs::path ict_dir = fs::path(shared ? shared : "../shared") / "datasets/ict-facekit";
  if (!fs::exists(ict_dir / "generic_neutral_mesh.obj")) {
    std::cout << "SKIP: " << ict_dir << " not found\n{\"skipped\": true}\n";
    return 0;
  }
  auto model = synth::loadIctModel(ict_dir, out_of_model ? 0 : 30);
  auto tmpl = loadTemplateHead();
  if (!model || !tmpl) {
    std::cerr << (model ? tmpl.error() : model.error()).toString() << "\n";
    return 1;
  }
  std::vector<std::pair<std::vector<Vec3f>, float>> expressions;  // delta, max weight
  if (out_of_model && !e2e::addAllIctShapes(ict_dir, &*model, &expressions)) {
    std::cerr << "cannot read " << ict_dir / "shapes.f32"
              << "\n";
    return 1;
  }
  if (prior == "off") options.shape_prior = PipelineOptions::ShapePrior::kOff;
  if (prior == "model") options.shape_prior = PipelineOptions::ShapePrior::kModelOnly;
  if (prior == "both") options.shape_prior = PipelineOptions::ShapePrior::kModelThenRefine;
  const std::vector<Vec3f> ict_neutral = model->neutral;
  options.texture_size = 1024;
  options.thumbnails = false;
  if (segmentation_rows > 0) options.segmentation_rows = segmentation_rows;
  auto pipeline = Pipeline::create(options);
  if (!pipeline) {
    std::cerr << pipeline.error().toString() << "\n";
    return 1;
  }
  std::vector<int> tmpl_ibug(68, -1);
  for (size_t f = 0; f < tmpl->ibug.size(); ++f)
    if (auto n = ibugIndex(tmpl->ibug[f].id)) tmpl_ibug[size_t(*n)] = int(f);
  const std::vector<int> skin_faces = tmpl->mesh.partFaces("skin");

  const fs::path work = fs::temp_directory_path() / ("photohead_e2e_" + std::to_string(::getpid()));
  std::vector<double> all100, all60, per_head100, reverse60;
  std::vector<double> neutral100;  // ICT's own generic neutral, unfitted, against the truth
  // The fitted identity on ICT's topology (out-of-model runs): all points, seen ones.
  std::vector<double> ict_topology100, ict_topology_seen100;
  // The shape model's neutral on the template's topology, unfitted: all points, seen ones.
  std::vector<double> template_neutral100, template_neutral_seen100, ict_neutral_seen100;
  std::vector<double> region_neutral_mm[e2e::kFaceRegions];
  std::vector<double> region_topology_mm[e2e::kFaceRegions];  // the fit on ICT's topology
  Mesh model_neutral = tmpl->mesh;
  {
    auto shape_model = loadShapeModel();
    if (!shape_model) {
      std::cerr << shape_model.error().toString() << "\n";
      return 1;
    }
    model_neutral.setPositions(shape_model->neutral);
  }
  std::vector<double> region_mm[e2e::kFaceRegions];
  std::vector<double> icp100, icp60;
  std::vector<double> seen100,
      seen60;  // true points seen from outside only  // after a rigid ICP refinement of the
               // alignment  // forehead, brows, eyes, nose, mouth, cheeks and jaw
  nlohmann::json failures = nlohmann::json::object();
  int built = 0;
  std::vector<std::vector<float>> fitted_identities, true_identities;  // stage 1's, per head
  for (int h = 0; h < heads; ++h) {
    synth::IctOptions io;
    io.seed = 20261000u + unsigned(h);
    std::vector<float> true_identity;
    auto head = synth::makeIctHead(*model, io, &true_identity);
    if (!head) continue;
    // Out of model: the photos show the person with a random expression (same seed: same
    // identity and colours); the truth stays the neutral `head`.
    std::optional<synth::SynthHead> expressive;
    if (out_of_model) {
      synth::IctModel posed = *model;
      std::mt19937_64 rng(io.seed ^ 0x5eedu);
      for (const auto& [delta, max_weight] : expressions) {
        const float e = std::uniform_real_distribution<float>(0.0f, max_weight)(rng);
        for (size_t v = 0; v < posed.neutral.size(); ++v) posed.neutral[v] += e * delta[v];
      }
      auto x = synth::makeIctHead(posed, io);
      if (!x) continue;
      expressive = std::move(*x);
    }
    const synth::SynthHead& photo_head = expressive ? *expressive : *head;
    const fs::path dir = work / std::to_string(h);
    // One 960 x 1200 JPEG of `person` at `yaw`, with its ground truth, as <dir>/<stem>.jpg.
    float true_focal = 0;  // the front photo's 35 mm-equivalent focal length (0: orthographic)
    const auto shoot = [&](const synth::SynthHead& person, uint64_t seed, float yaw,
                           const char* stem) {
      synth::PhotoOptions po;
      po.width = 960;
      po.height = 1200;
      po.yaw_deg = yaw;
      po.seed = seed;
      if (varied) {
        std::mt19937_64 rng(seed * 7919u + uint64_t(yaw));
        auto U = [&](float a, float b) { return std::uniform_real_distribution<float>(a, b)(rng); };
        const float focal = U(22.0f, 52.0f), fraction = U(0.35f, 0.6f), pitch = U(-10.0f, 10.0f);
        const Vec3f light(U(-1.0f, 1.0f), U(-0.2f, 1.0f), U(0.3f, 1.0f));
        const float ambient = U(0.25f, 0.5f), diffuse = U(0.5f, 0.8f);
        const int strands = int(U(0.0f, 300.0f));
        const Vec2f offset(U(-0.1f, 0.1f), U(-0.1f, 0.05f));
        if (vary.count("pinhole")) {
          po.projection = Projection::kPinhole;
          po.focal_35mm = focal;
          po.head_fraction = fraction;
          if (std::string(stem) == "front") true_focal = focal;
        }
        if (vary.count("offset")) po.head_offset = offset;
        if (vary.count("pitch")) po.pitch_deg = pitch;
        if (vary.count("light"))
          po.light_direction = light, po.ambient = ambient, po.diffuse = diffuse;
        if (vary.count("clutter") && seed % 2) po.background = synth::Background::kCluttered;
        if (vary.count("hair")) po.hair_strands = strands;
      }
      if (camera_distance > 0) {
        po.projection = Projection::kPinhole;
        po.focal_35mm = camera_focal;
        // renderPhoto puts the camera f / (pixels per metre) from the head's centre.
        po.head_fraction = Camera::focalPixelsFrom35mm(camera_focal, po.width, po.height) *
                           person.head_height / (camera_distance * float(po.height));
        if (std::string(stem) == "front") true_focal = camera_focal;
      }
      auto photo = synth::renderPhoto(person, po);
      if (photo) (void)synth::writePhoto(*photo, dir, stem, "jpg", "ict");
      if (photo && exif && po.projection == Projection::kPinhole)
        addExifFocalLength(dir / (std::string(stem) + ".jpg"), po.focal_35mm);
    };
    shoot(photo_head, io.seed, 0.0f, "front");
    float profile_yaw = 90.0f;
    if (varied && vary.count("yaw")) {
      std::mt19937_64 rng(io.seed + 77u);
      profile_yaw = std::uniform_real_distribution<float>(60.0f, 100.0f)(rng);
    }
    if (camera_distance > 0) profile_yaw = camera_yaw;
    shoot(photo_head, io.seed, profile_yaw, "profile");
    LandmarkCorrections oracle_points;
    if (oracle == "front" || oracle == "both" || oracle == "all")
      if (auto t = synth::readGroundTruthLandmarks(dir / "front.json"))
        for (const Landmark2D& l : *t)
          if (ibugIndex(l.id) && (oracle_front.empty() || oracle_front.count(l.id)))
            oracle_points.front.push_back(l);
    if (oracle == "profile-eye" || oracle == "all")  // the true outer eye corner and brow end
      if (auto t = synth::readGroundTruthLandmarks(dir / "profile.json"))
        for (const Landmark2D& l : *t)
          if (l.id == "ibug.45" || l.id == "ibug.26" || oracle_ids.count(l.id)) {
            oracle_points.profile.push_back(l);
            oracle_points.profile.back().confidence = off_midline_confidence;
          }
    if (oracle == "profile" || oracle == "both" || oracle == "all")
      if (auto t = synth::readGroundTruthLandmarks(dir / "profile.json"))
        for (const Landmark2D& l : *t)
          if (l.id.rfind("profile.", 0) == 0 ||
              (l.id.rfind("fdp.", 0) == 0 && l.id != "fdp.8.3" && l.id != "fdp.8.4"))
            oracle_points.profile.push_back(l);
    // Confidence 0: below every cut, so the fit never sees them.
    for (const std::string& id : drop_profile) oracle_points.profile.push_back({id, {0, 0}, 0.0f});
    fs::path profile_path = dir / "profile.jpg";
    if (mismatch) {
      // Another person's profile: what a shuffled manifest row gives.
      synth::IctOptions other = io;
      other.seed = io.seed + 500u;
      auto wrong = synth::makeIctHead(*model, other);
      if (!wrong) continue;
      shoot(*wrong, other.seed, 90.0f, "other_profile");
      profile_path = dir / "other_profile.jpg";
    }
    Mesh fitted;
    nlohmann::json report;
    auto r = pipeline->build(dir / "front.jpg", profile_path, {dir / "head.glb", {}, {}}, &report,
                             &fitted, &oracle_points);
    std::vector<double> topology_mm;  // this head's distances to its fit on ICT's topology
    if (r && report.contains("qa") && report["qa"].contains("signals") &&
        report["qa"]["signals"].contains("identity")) {
      fitted_identities.push_back(report["qa"]["signals"]["identity"].get<std::vector<float>>());
      true_identities.push_back(true_identity);
      // The same identity on ICT's own topology: what the template's topology costs the fit
      // (out-of-model runs only, which load all of ICT's modes).
      if (model->identities.size() >= fitted_identities.back().size()) {
        e2e::unfittedNeutralDistances(e2e::ictTopologyHead(*model, fitted_identities.back()),
                                      *model, head->mesh, &topology_mm);
        ict_topology100.insert(ict_topology100.end(), topology_mm.begin(), topology_mm.end());
      }
    }
    if (std::getenv("E2E_REPORT_DIR"))  // the person's true identity weights, for diagnostics
      std::ofstream(fs::path(std::getenv("E2E_REPORT_DIR")) /
                    ("truth_identity_" + std::to_string(h) + ".json"))
          << nlohmann::json(true_identity).dump();
    if (r && std::getenv("E2E_REPORT_DIR"))
      std::ofstream(fs::path(std::getenv("E2E_REPORT_DIR")) /
                    ((mismatch ? "mismatch_" : "match_") + std::to_string(h) + ".json"))
          << report.dump();
    if (r && std::getenv("E2E_PROFILE_POINTS")) {
      // Detected profile points against the truth, in % of the head height: "det=true" pairs.
      auto truth = synth::readGroundTruthLandmarks(dir / "profile.json");
      std::stringstream list(std::getenv("E2E_PROFILE_POINTS"));
      const double ds = report["photos"]["profile"]["decode_scale"].get<double>();
      const double hh = report["profile"]["head_height_px"].get<double>() / ds;
      for (std::string pair; truth && std::getline(list, pair, ',');) {
        const std::string det = pair.substr(0, pair.find('=')),
                          tru = pair.substr(pair.find('=') + 1);
        const Landmark2D* t = findLandmark(*truth, tru);
        for (const auto& l : report["profile"]["landmarks"])
          if (t && l["id"] == det)
            std::fprintf(stderr, "point %d %s: dx %+.2f dy %+.2f %% conf %.2f\n", h, det.c_str(),
                         100 * (l["x"].get<double>() / ds - t->position.x()) / hh,
                         100 * (l["y"].get<double>() / ds - t->position.y()) / hh,
                         l["confidence"].get<double>());
      }
    }
    if (r && qa_table) {
      const auto& qa = report["qa"];
      std::fprintf(stderr,
                   "qa %d: quality %.2f scores %s lm_rms %s (%.4f of the face width) contour_rms "
                   "%s iou %s\n",
                   h, r->quality, qa["scores"].dump().c_str(), qa["landmark_rms_px"].dump().c_str(),
                   qa.value("landmark_rms_rel_face_width", 0.0),
                   qa["contour_rms_px"].dump().c_str(), qa["silhouette_iou"].dump().c_str());
    }
    if (!r) {
      failures[std::string(errorCodeName(r.error().code))] =
          failures.value(std::string(errorCodeName(r.error().code)), 0) + 1;
      std::cerr << "head " << h << ": " << r.error().toString() << "\n";
      continue;
    }
    ++built;
    // Similarity alignment of the fitted head onto the truth on the landmarks 17..67.
    const auto fpos = fitted.positions();
    const auto& tpos = head->mesh.positions();
    const AlignedHead fitted_aligned =
        alignOnto(*tmpl, tmpl_ibug, skin_faces, fitted, *model, tpos);
    const std::vector<Vec3f>& aligned = fitted_aligned.positions;
    const bench::TriangleSet& tris = fitted_aligned.skin;
    // The shape model's neutral on the template's topology, unfitted: the fit's own starting
    // point, which differs from ICT's neutral by what the template's topology cannot follow.
    const AlignedHead neutral_aligned =
        alignOnto(*tmpl, tmpl_ibug, skin_faces, model_neutral, *model, tpos);
    const Vec3f nose = tpos[size_t(model->ibug_vertices[30])];
    const std::vector<int> regions = e2e::faceRegions(*model, tpos);
    std::vector<double> d100;
    const size_t neutral_first = neutral100.size();  // this person's points, in the loop's order
    e2e::unfittedNeutralDistances(ict_neutral, *model, head->mesh, &neutral100);
    // Diagnostic: true points the same renders show, without the nostrils' and the closed
    // lips' inner surfaces, which the template's shallower nostrils and parted lips lack.
    const std::vector<char> true_seen = seenFromOutside(head->mesh);
    for (int v = 0; v <= kNarrowFaceLast; ++v) {
      const Vec3f p = tpos[size_t(v)];
      const float r_nose = (p - nose).norm();
      if (r_nose > 0.1f) continue;
      const double mm = 1000.0 * std::sqrt(tris.distance2(p));
      d100.push_back(mm);
      all100.push_back(mm);
      if (r_nose <= 0.06f) all60.push_back(mm);
      if (true_seen[size_t(v)]) {
        seen100.push_back(mm);
        if (r_nose <= 0.06f) seen60.push_back(mm);
      }
      const int region = regions[d100.size() - 1];
      region_mm[size_t(region)].push_back(mm);
      const double neutral_mm = 1000.0 * std::sqrt(neutral_aligned.skin.distance2(p));
      template_neutral100.push_back(neutral_mm);
      region_neutral_mm[size_t(region)].push_back(neutral_mm);
      if (d100.size() <= topology_mm.size()) {
        region_topology_mm[size_t(region)].push_back(topology_mm[d100.size() - 1]);
        if (true_seen[size_t(v)]) ict_topology_seen100.push_back(topology_mm[d100.size() - 1]);
      }
      if (true_seen[size_t(v)]) {
        template_neutral_seen100.push_back(neutral_mm);
        ict_neutral_seen100.push_back(neutral100[neutral_first + d100.size() - 1]);
      }
    }
    // Diagnostic, not the headline: the same distances after a rigid ICP refinement of the
    // landmark alignment (as face-reconstruction benchmarks align to scans), which takes out
    // the part of the error that is only a mismatch of landmark definitions.
    {
      std::vector<Vec3f> q;  // true points within 100 mm, moved by the inverse refinement
      std::vector<float> r_nose;
      for (int v = 0; v <= kNarrowFaceLast; ++v)
        if ((tpos[size_t(v)] - nose).norm() <= 0.1f) {
          q.push_back(tpos[size_t(v)]);
          r_nose.push_back((tpos[size_t(v)] - nose).norm());
        }
      const auto closest = [&](const Vec3f& p) { return tris.closest(p); };
      std::vector<Vec3f> c(q.size());
      for (int it = 0; it < 5; ++it) {
        Eigen::Matrix3Xf a(3, long(q.size())), b(3, long(q.size()));
        for (size_t k = 0; k < q.size(); ++k) {
          c[k] = closest(q[k]);
          a.col(long(k)) = q[k];
          b.col(long(k)) = c[k];
        }
        const Eigen::Matrix4f R = Eigen::umeyama(a, b, false);
        for (Vec3f& p : q) p = R.block<3, 3>(0, 0) * p + R.block<3, 1>(0, 3);
      }
      for (size_t k = 0; k < q.size(); ++k) {
        const double mm = 1000.0 * (q[k] - closest(q[k])).norm();
        icp100.push_back(mm);
        if (r_nose[k] <= 0.06f) icp60.push_back(mm);
      }
    }
    // The other direction, against spikes that one-sided true -> fitted distances cannot see:
    // fitted skin vertices within 60 mm of the nose tip that renders from outside show (not the
    // template's inner eyelid and lip surfaces, which ICT's face lacks) to the true face, head
    // and neck.
    const std::vector<char> seen = seenFromOutside(fitted);
    std::vector<char> is_skin(fpos.size(), 0);
    for (int f : skin_faces)
      for (int k = 0; k < 3; ++k) is_skin[size_t(fitted.triangles()[size_t(f)][k])] = 1;
    bench::TriangleSet true_tris;
    for (const Vec3i& t : head->mesh.triangles()) {
      if (t.maxCoeff() > kHeadAndNeckLast) continue;
      true_tris.add(tpos[size_t(t[0])], tpos[size_t(t[1])], tpos[size_t(t[2])]);
    }
    for (size_t v = 0; v < aligned.size(); ++v) {
      if (!is_skin[v] || !seen[v] || (aligned[v] - nose).norm() > 0.06f) continue;
      reverse60.push_back(1000.0 * std::sqrt(true_tris.distance2(aligned[v])));
      if (std::getenv("E2E_LIST_FAR") && reverse60.back() > 5.0) {
        const Vec3f d = aligned[v] - nose;
        std::fprintf(stderr,
                     "head %d: fitted vertex %zu is %.1f mm off, at (%.0f, %.0f, %.0f) mm from the "
                     "nose tip\n",
                     h, v, reverse60.back(), 1e3 * d.x(), 1e3 * d.y(), 1e3 * d.z());
      }
    }
    per_head100.push_back(median(d100));
    // The fitted front camera's 35 mm-equivalent focal length (0: orthographic).
    const auto& fc = report["fit"]["front_camera"];
    const double fit_focal =
        fc["projection"] == "pinhole"
            ? fc["fx"].get<double>() * std::hypot(36.0, 24.0) /
                  std::hypot(fc["width"].get<double>(), fc["height"].get<double>())
            : 0.0;
    // The profile camera's yaw from the front one's, about the model's vertical (degrees).
    const auto yawOf = [](const auto& cam) {
      const auto& r = cam["rotation"];
      return std::atan2(r[2][0].template get<double>(), -r[2][2].template get<double>()) * 180.0 /
             M_PI;
    };
    const double fit_yaw = report["fit"].contains("profile_camera")
                               ? std::abs(yawOf(report["fit"]["profile_camera"]) - yawOf(fc))
                               : 0.0;
    std::fprintf(stderr,
                 "head %d: median %.3f mm within 100 mm of the nose tip, quality %.2f, focal %.1f "
                 "(true %.1f) mm, perspective evidence %.1f (penalty %.1f), landmark rms %s px, "
                 "profile yaw %.1f (true %.1f)\n",
                 h, per_head100.back(), r->quality, fit_focal, true_focal,
                 report["fit"].value("perspective_evidence", 0.0),
                 report["fit"].value("perspective_penalty", 0.0),
                 report["qa"]["landmark_rms_px"].dump().c_str(), fit_yaw, double(profile_yaw));
  }
  std::error_code ec;
  if (!std::getenv("E2E_KEEP")) fs::remove_all(work, ec);  // E2E_KEEP=1 keeps the photos
  for (int r = 0; r < e2e::kFaceRegions; ++r)
    std::fprintf(stderr,
                 "region %-9s n %6zu median %.3f mm (within 100 mm of the nose tip), the "
                 "template's unfitted neutral %.3f, the fit on ICT's topology %.3f\n",
                 e2e::kFaceRegionNames[r], region_mm[r].size(), median(region_mm[r]),
                 median(region_neutral_mm[r]), median(region_topology_mm[r]));
  const bench::IdentityRecovery recovery =
      bench::identityRecovery(fitted_identities, true_identities);
  nlohmann::json out = {
      {"e2e_heads", heads},
      {"e2e_oracle", oracle},
      {"e2e_built", built},
      {"e2e_failed_by_code", failures},
      {"e2e_median_mm", median(all100)},
      {"e2e_out_of_model", out_of_model},
      {"e2e_prior", prior},
      {"e2e_ict_neutral_median_mm", median(neutral100)},
      {"e2e_ict_topology_fit_median_mm", median(ict_topology100)},
      {"e2e_ict_topology_fit_outer_median_mm", median(ict_topology_seen100)},
      {"e2e_template_neutral_median_mm", median(template_neutral100)},
      {"e2e_template_neutral_outer_median_mm", median(template_neutral_seen100)},
      {"e2e_ict_neutral_outer_median_mm", median(ict_neutral_seen100)},
      {"e2e_median_mm_60", median(all60)},
      {"e2e_icp_median_mm", median(icp100)},
      {"e2e_outer_median_mm", median(seen100)},
      {"e2e_outer_median_mm_60", median(seen60)},
      {"e2e_outer_fraction", double(seen100.size()) / double(std::max<size_t>(1, all100.size()))},
      {"e2e_icp_median_mm_60", median(icp60)},
      {"e2e_fitted_to_true_p95_mm_60", percentile(reverse60, 0.95)},
      {"e2e_fitted_to_true_max_mm_60", percentile(reverse60, 1.0)},
      // Stage 1's identity against the person's, modes 1..19 (bench/common/identity_recovery.h).
      {"e2e_identity_recovery_r", recovery.modes ? nlohmann::json(recovery.mean_r) : nullptr},
      {"e2e_identity_recovery_slope",
       recovery.modes ? nlohmann::json(recovery.mean_slope) : nullptr}};
  std::cout << out.dump() << "\n";
  return 0;
}

// The realistic benchmark's worker (bench/realistic.sh runs it and summarises): for each pair,
// an out-of-model ICT person (all 100 identity modes, a random expression) dressed with hair,
// beard and clothes (synth/realistic.h), photographed as two JPEGs, built by the whole pipeline
// from the files, and scored against the person's true neutral face as bench/e2e scores it.
// One JSON line per pair goes to --jsonl; see bench/realistic.sh for the fields and for what
// counts as an implausible head.
//
// realistic_bench --pairs N --seed S [--shard K --shards M] --jsonl PATH [--keep DIR]
//                 [--backgrounds DIR]
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "bench/common/ict_shapes.h"
#include "bench/common/surface_error.h"
#include "head/shape_model.h"
#include "head/template_head.h"
#include "services/options_json.h"
#include "services/pipeline.h"
#include "synth/realistic.h"
#include "synth/synth.h"

namespace {

using namespace ph;
namespace fs = std::filesystem;

struct Args {
  int pairs = 200, shard = 0, shards = 1;
  uint64_t seed = 1;
  fs::path jsonl, keep, backgrounds = "/usr/share/wallpapers";
  std::string options;  // JSON over the product's defaults (services/options_json.h), or a file
  float expression_scale = 1;  // times each scenario's expression weights (0: neutral photos)
  // Diagnostic: "front" feeds the true front iBUG points as a reviewer's corrections would.
  std::string oracle = "none";
};

// Plasma's wallpapers that are photographs (the others are illustrations), each at the size
// nearest 1920 pixels wide; or, for any other folder, its JPEG and PNG files.
std::vector<fs::path> backgroundPhotos(const fs::path& dir) {
  static const char* kPhotos[] = {"BytheWater",  "ColdRipple", "ColorfulCups", "DarkestHour",
                                  "EveningGlow", "FallenLeaf", "Kite",         "OneStandsOut",
                                  "Path",        "summer_1am"};
  std::vector<fs::path> out;
  for (const char* name : kPhotos) {
    fs::path best;
    int best_gap = 1 << 30;
    for (const fs::path& p : synth::listBackgroundPhotos(dir / name / "contents/images")) {
      const int w = std::atoi(p.stem().string().c_str());
      if (std::abs(w - 1920) < best_gap) best_gap = std::abs(w - 1920), best = p;
    }
    if (!best.empty()) out.push_back(best);
  }
  if (out.empty()) out = synth::listBackgroundPhotos(dir);
  return out;
}

// What a head is measured by against the truth (the person's neutral ICT head).
struct Score {
  double median_mm = -1, p95_60_mm = -1;
  Vec3f dims_ratio = Vec3f::Ones();  // width, height, depth above the menton, head / truth
  float eye_offset_mm = -1;          // larger of the two eyeball centres' displacements
  std::array<double, e2e::kFaceRegions> region_mm{};  // median per e2e::FaceRegion
};

// Least-squares sphere centre of points (|p|^2 = 2 c.p + k): the eyeball's centre.
Vec3f sphereCentre(const std::vector<Vec3f>& pts) {
  Eigen::MatrixXf A(long(pts.size()), 4);
  Eigen::VectorXf b(long(pts.size()));
  for (size_t i = 0; i < pts.size(); ++i) {
    A.row(long(i)) << 2 * pts[i].x(), 2 * pts[i].y(), 2 * pts[i].z(), 1.0f;
    b[long(i)] = pts[i].squaredNorm();
  }
  const Eigen::Vector4f x = A.colPivHouseholderQr().solve(b);
  return x.head<3>();
}

Vec3f extentAboveMenton(const std::vector<Vec3f>& pts, float menton_y) {
  Eigen::AlignedBox3f box;
  for (const Vec3f& p : pts)
    if (p.y() >= menton_y) box.extend(p);
  return box.isEmpty() ? Vec3f::Ones() : Vec3f(box.sizes());
}

// Scores a head of the template's topology (the fitted head, or the template itself):
// similarity on the iBUG points 17..67, then e2e's face distances, p95 within 60 mm, size of
// the skin above the menton and eyeball centres.
Score scoreTemplateTopology(const Mesh& head, const TemplateHead& tmpl,
                            const std::vector<int>& tmpl_ibug, const synth::IctModel& model,
                            const Mesh& truth) {
  const auto tp = truth.positions();
  std::vector<Vec3f> src, dst;
  for (int i = 17; i < 68; ++i) {
    src.push_back(tmpl.ibug[size_t(tmpl_ibug[size_t(i)])].point.position(head));
    dst.push_back(tp[size_t(model.ibug_vertices[size_t(i)])]);
  }
  const Eigen::Matrix4f T = bench::similarity(src, dst);
  const auto hp = head.positions();
  bench::TriangleSet tris;
  std::vector<Vec3f> skin_pts;
  for (int f : tmpl.mesh.partFaces("skin")) {
    const Vec3i t = head.triangles()[size_t(f)];
    const Vec3f a = bench::apply(T, hp[size_t(t[0])]), b = bench::apply(T, hp[size_t(t[1])]),
                c = bench::apply(T, hp[size_t(t[2])]);
    tris.add(a, b, c);
    skin_pts.insert(skin_pts.end(), {a, b, c});
  }
  Score s;
  std::vector<double> d100, d60;
  e2e::faceDistances(model, tp, tris, &d100, &d60);
  s.median_mm = bench::median(d100);
  const std::vector<int> regions = e2e::faceRegions(model, tp);
  for (int r = 0; r < e2e::kFaceRegions; ++r) {
    std::vector<double> in_region;
    for (size_t i = 0; i < d100.size(); ++i)
      if (regions[i] == r) in_region.push_back(d100[i]);
    s.region_mm[size_t(r)] = bench::median(in_region);
  }
  s.p95_60_mm = bench::percentile(d60, 0.95);
  const float menton_y = tp[size_t(model.ibug_vertices[8])].y();
  std::vector<Vec3f> true_skin;
  for (int v : truth.partVertices("skin")) true_skin.push_back(tp[size_t(v)]);
  s.dims_ratio = extentAboveMenton(skin_pts, menton_y)
                     .cwiseQuotient(extentAboveMenton(true_skin, menton_y).cwiseMax(1e-6f));
  s.eye_offset_mm = 0;
  for (const char* eye : {"eye_l", "eye_r"}) {
    const auto fv = tmpl.mesh.partVertices(eye), tv = truth.partVertices(eye);
    if (fv.size() < 4 || tv.size() < 4) continue;
    std::vector<Vec3f> fitted_eye, true_eye;
    for (int v : fv) fitted_eye.push_back(bench::apply(T, hp[size_t(v)]));
    for (int v : tv) true_eye.push_back(tp[size_t(v)]);
    const Vec3f fitted = sphereCentre(fitted_eye), real = sphereCentre(true_eye);
    s.eye_offset_mm = std::max(s.eye_offset_mm, 1000.0f * (fitted - real).norm());
  }
  return s;
}

nlohmann::json scoreJson(const Score& s) {
  return {{"median_mm", s.median_mm},
          {"p95_60_mm", s.p95_60_mm},
          {"dims_ratio", {s.dims_ratio.x(), s.dims_ratio.y(), s.dims_ratio.z()}},
          {"eye_offset_mm", s.eye_offset_mm},
          {"region_mm", s.region_mm}};
}

// The implausible-head rule (documented in bench/realistic.sh): each bound is well past what
// the unfitted template itself shows on these people (p95 up to ~13 mm, sizes within ~20%,
// eyeball centres within ~7 mm), so it flags only heads that are broken.
std::vector<std::string> implausible(const Score& s) {
  std::vector<std::string> why;
  if (s.p95_60_mm > 20.0) why.push_back("p95_60_over_20mm");
  for (int k = 0; k < 3; ++k)
    if (std::abs(s.dims_ratio[k] - 1.0f) > 0.25f)
      why.push_back(std::string("size_") + "whd"[k] + "_off_25pct");
  if (s.eye_offset_mm > 12.0f) why.push_back("eyes_off_12mm");
  return why;
}

bool parse(int argc, char** argv, Args* a) {
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--pairs")
      a->pairs = std::atoi(v.c_str());
    else if (k == "--seed")
      a->seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (k == "--shard")
      a->shard = std::atoi(v.c_str());
    else if (k == "--shards")
      a->shards = std::atoi(v.c_str());
    else if (k == "--jsonl")
      a->jsonl = v;
    else if (k == "--keep")
      a->keep = v;
    else if (k == "--backgrounds")
      a->backgrounds = v;
    else if (k == "--options")
      a->options = v;
    else if (k == "--oracle")
      a->oracle = v;
    else if (k == "--expression-scale")
      a->expression_scale = std::strtof(v.c_str(), nullptr);
    else
      return false;
  }
  return a->pairs > 0 && a->shards > 0 && a->expression_scale >= 0 &&
         (a->oracle == "none" || a->oracle == "front") && a->shard >= 0 && a->shard < a->shards &&
         !a->jsonl.empty();
}

struct Context {
  synth::IctModel model;
  std::vector<std::pair<std::vector<Vec3f>, float>> expressions;
  std::vector<std::string> expression_names;  // ctx.expressions' order (shapes.json's)
  float expression_scale = 1;
  bool oracle_front = false;
  TemplateHead tmpl;
  std::vector<int> tmpl_ibug;
  // The shipped shape model's neutral on the template's topology, unfitted: where stage 1
  // starts, so the baseline that says whether fitting the photos helped.
  Mesh model_neutral;
  std::vector<fs::path> backgrounds;
  std::optional<Pipeline> pipeline;
  fs::path keep_reports;  // non-empty: write each pair's report.json
};

// Renders and writes one photo of the pair; its background photo is decoded at the size needed.
Status shoot(const Context& ctx, const synth::SynthHead& dressed, const synth::PhotoScenario& p,
             const fs::path& dir, const std::string& stem) {
  std::optional<Image> bg;
  if (p.background == synth::BackgroundKind::kPhoto && p.background_photo >= 0 &&
      size_t(p.background_photo) < ctx.backgrounds.size()) {
    ImageReadOptions ro;
    ro.max_needed_dimension = std::max(p.width, p.height);
    auto image = readImage(ctx.backgrounds[size_t(p.background_photo)], ro);
    if (image) bg = std::move(*image);
  }
  auto photo = synth::renderRealisticPhoto(dressed, p, bg ? &*bg : nullptr);
  if (!photo) return photo.error();
  return synth::writeRealisticPhoto(*photo, dir, stem, p.jpeg_quality);
}

// Whether the profile stage's facing is the truth's: the true camera (profile.json, rotation
// row-major cam_from_world) sends the head's forward axis (+z) to the image's -x when the face
// points left.
bool profileFacingOk(const nlohmann::json& report, const fs::path& dir) {
  std::ifstream in(dir / "profile.json");
  const nlohmann::json truth = nlohmann::json::parse(in, nullptr, false);
  if (truth.is_discarded() || !truth.contains("camera")) return false;
  const bool truth_left = truth["camera"]["rotation"][2].get<float>() < 0;
  return report["profile"].value("facing_left", !truth_left) == truth_left;
}

// One pair: generate, build, score. Returns its JSON row.
nlohmann::json runPair(Context& ctx, uint64_t seed, const fs::path& dir) {
  const synth::Scenario sc =
      synth::sampleScenario(seed, int(ctx.expressions.size()), int(ctx.backgrounds.size()));
  nlohmann::json row = {{"seed", seed},
                        {"scenario", nlohmann::json::parse(synth::scenarioJson(sc))}};
  // The scenario's expression weights are in shapes.json's order, not the wanted list's.
  row["scenario"]["expression_names"] = ctx.expression_names;
  row["scenario"]["expression_scale"] = ctx.expression_scale;
  synth::IctOptions io;
  io.seed = sc.identity_seed;
  io.random_skin_color = false;
  io.skin_color = sc.skin_color;
  std::vector<float> true_identity;  // the person's weights on ICT's 100 identity modes
  auto truth = synth::makeIctHead(ctx.model, io, &true_identity);
  synth::IctModel posed = ctx.model;
  for (size_t e = 0; e < ctx.expressions.size(); ++e) {
    const float w = ctx.expression_scale * sc.expression[e] * ctx.expressions[e].second;
    for (size_t v = 0; v < posed.neutral.size(); ++v)
      posed.neutral[v] += w * ctx.expressions[e].first[v];
  }
  auto expressive = synth::makeIctHead(posed, io);
  auto dressed = truth && expressive
                     ? synth::dressHead(*expressive, sc)
                     : Expected<synth::SynthHead>(truth ? expressive.error() : truth.error());
  Status shot = dressed ? shoot(ctx, *dressed, sc.front, dir, "front") : dressed.error();
  if (shot.ok()) shot = shoot(ctx, *dressed, sc.profile, dir, "profile");
  if (!shot.ok()) {
    row["status"] = "generation_failed";
    row["error"] = shot.error().toString();
    return row;
  }
  row["template"] = scoreJson(
      scoreTemplateTopology(ctx.tmpl.mesh, ctx.tmpl, ctx.tmpl_ibug, ctx.model, truth->mesh));
  row["model_neutral"] = scoreJson(
      scoreTemplateTopology(ctx.model_neutral, ctx.tmpl, ctx.tmpl_ibug, ctx.model, truth->mesh));
  std::vector<double> neutral;
  e2e::unfittedNeutralDistances(ctx.model.neutral, ctx.model, truth->mesh, &neutral);
  row["ict_neutral_median_mm"] = bench::median(neutral);
  Mesh fitted;
  nlohmann::json report;
  LandmarkCorrections oracle;
  if (ctx.oracle_front)
    if (auto t = synth::readGroundTruthLandmarks(dir / "front.json"))
      for (const Landmark2D& l : *t)
        if (ibugIndex(l.id)) oracle.front.push_back(l);
  row["oracle"] = ctx.oracle_front ? "front" : "none";
  auto r = ctx.pipeline->build(dir / "front.jpg", dir / "profile.jpg", {dir / "head.glb", {}, {}},
                               &report, &fitted, &oracle);
  if (!ctx.keep_reports.empty()) {  // the report and the true neutral head, for later scoring
    std::ofstream(dir / "report.json") << report.dump(1);
    (void)writeMesh(truth->mesh, dir / "truth_neutral.obj");
  }
  if (!r) {
    row["status"] = "failed";
    row["error_code"] = std::string(errorCodeName(r.error().code));
    row["error"] = r.error().toString();
    return row;
  }
  const Score s = scoreTemplateTopology(fitted, ctx.tmpl, ctx.tmpl_ibug, ctx.model, truth->mesh);
  row["status"] = "built";
  row["quality"] = r->quality;
  // Stage 1's identity against the truth's: the shipped modes are ICT's first ones, carried over.
  row["true_identity"] = true_identity;
  if (report.contains("qa") && report["qa"].contains("signals") &&
      report["qa"]["signals"].contains("identity")) {
    row["fitted_identity"] = report["qa"]["signals"]["identity"];
    // The same identity on ICT's own topology: what the template's topology costs the fit.
    std::vector<double> d;
    e2e::unfittedNeutralDistances(
        e2e::ictTopologyHead(ctx.model, row["fitted_identity"].get<std::vector<float>>()),
        ctx.model, truth->mesh, &d);
    row["ict_topology_fit_median_mm"] = bench::median(d);
  }
  row["fitted"] = scoreJson(s);
  row["implausible"] = implausible(s);
  row["profile_read"] = !report.contains("fallback") && report.contains("profile");
  if (row["profile_read"]) row["profile_facing_ok"] = profileFacingOk(report, dir);
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!parse(argc, argv, &args)) {
    std::cerr << "usage: realistic_bench --pairs N --seed S [--shard K --shards M] --jsonl PATH "
                 "[--keep DIR] [--backgrounds DIR] [--options JSON] [--expression-scale S] "
                 "[--oracle front]\n";
    return 2;
  }
  const char* shared = std::getenv("PHOTOHEAD_SHARED_DIR");
  const fs::path ict_dir = fs::path(shared ? shared : "../shared") / "datasets/ict-facekit";
  if (!fs::exists(ict_dir / "generic_neutral_mesh.obj")) {
    std::cerr << "realistic_bench: ICT-FaceKit not found at " << ict_dir << "\n";
    return 3;
  }
  Context ctx;
  auto model = synth::loadIctModel(ict_dir, 0);
  auto tmpl = loadTemplateHead();
  if (!model || !tmpl) {
    std::cerr << (model ? tmpl.error() : model.error()).toString() << "\n";
    return 1;
  }
  ctx.model = std::move(*model);
  ctx.tmpl = std::move(*tmpl);
  auto shape_model = loadShapeModel();
  if (!shape_model) {
    std::cerr << shape_model.error().toString() << "\n";
    return 1;
  }
  ctx.model_neutral = ctx.tmpl.mesh;
  ctx.model_neutral.setPositions(shape_model->neutral);
  if (!e2e::addAllIctShapes(ict_dir, &ctx.model, &ctx.expressions, &ctx.expression_names)) {
    std::cerr << "cannot read " << ict_dir / "shapes.f32"
              << "\n";
    return 1;
  }
  ctx.tmpl_ibug.assign(68, -1);
  for (size_t f = 0; f < ctx.tmpl.ibug.size(); ++f)
    if (auto n = ibugIndex(ctx.tmpl.ibug[f].id)) ctx.tmpl_ibug[size_t(*n)] = int(f);
  ctx.backgrounds = backgroundPhotos(args.backgrounds);
  ctx.expression_scale = args.expression_scale;
  ctx.oracle_front = args.oracle == "front";
  std::cerr << "realistic_bench: " << ctx.backgrounds.size() << " background photos\n";
  PipelineOptions options;  // the product's defaults, one thread, no thumbnails
  options.threads = 1;
  options.thumbnails = false;
  if (!args.options.empty()) {  // e.g. {"model_fit": {"focal": {"enabled": true}}}
    std::ifstream in(args.options);
    const nlohmann::json j = args.options.front() == '{'
                                 ? nlohmann::json::parse(args.options, nullptr, false)
                                 : nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !pipelineOptionsFromJson(j, &options).ok()) {
      std::cerr << "realistic_bench: cannot read options " << args.options << "\n";
      return 2;
    }
  }
  auto pipeline = Pipeline::create(options);
  if (!pipeline) {
    std::cerr << pipeline.error().toString() << "\n";
    return 1;
  }
  ctx.pipeline.emplace(std::move(*pipeline));
  ctx.keep_reports = args.keep;
  std::ofstream out(args.jsonl);
  const fs::path work =
      args.keep.empty()
          ? fs::temp_directory_path() / ("photohead_realistic_" + std::to_string(::getpid()))
          : args.keep;
  for (int i = args.shard; i < args.pairs; i += args.shards) {
    const uint64_t seed = args.seed * 100000u + uint64_t(i);
    char name[32];
    std::snprintf(name, sizeof name, "pair_%04d", i);
    const fs::path dir = work / name;
    nlohmann::json row = runPair(ctx, seed, dir);
    row["pair"] = i;
    out << row.dump() << "\n" << std::flush;
    std::cerr << name << ": " << row.value("status", "?") << " " << row.value("error_code", "")
              << (row.contains("fitted")
                      ? " median " + std::to_string(row["fitted"]["median_mm"].get<double>())
                      : "")
              << "\n";
    if (args.keep.empty()) {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  }
  return 0;
}

// Measurement program behind bench/landmarks.sh (not a test). Modes:
//   landmarks_bench timing IMAGE [REPEAT]      decode / detect / landmarks ms on one thread
//   landmarks_bench draw IMAGE OUT.png          the pipeline's result drawn on the photo
//   landmarks_bench equivalence IMAGE...        C++ net vs face-api (Node) on face crops, mean px
//   landmarks_bench make-12mp IN OUT.jpg        a 4000x3000 JPEG for the timing
//   landmarks_bench synthetic COUNT SHARED_DIR  NME per refinement on synthetic renders
//   landmarks_bench make-test-images OUTDIR     the committed images of tests/landmarks/data
//   landmarks_bench draw-synthetic COUNT SHARED_DIR OUTDIR   renders with net / snapped / true jaw
//   landmarks_bench jaw-stats COUNT SHARED_DIR [snap]        per jaw point normal/tangent errors
//   landmarks_bench jaw-debug IMAGE GT.json      the snap's move per jaw point on one photo
//   landmarks_bench pose-response [HEADS]        estimated vs true yaw/pitch on template renders
//   landmarks_bench template-ibug                the template's 68 iBUG points (pose model)
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <tuple>

#include "core/image.h"
#include "landmarks/front_landmarks.h"
#include "landmarks/internal/cv_image.h"
#include "landmarks/internal/facemark_face_api.h"
#include "landmarks/landmark68_net.h"
#include "tests/landmarks/reference_runner.h"
#ifdef PHOTOHEAD_HAVE_SYNTH
#include "head/template_head.h"
#include "synth/synth.h"
#endif

namespace ph {
namespace {

using Clock = std::chrono::steady_clock;
// Process CPU time: on a shared machine it is the steadier figure (the run is one thread).
double cpuMs() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}
double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

int timing(const std::string& path, int repeat) {
  cv::setNumThreads(1);
  auto t = Clock::now();
  auto img = readImage(path);
  const double decode_ms = msSince(t);
  if (!img) return std::fprintf(stderr, "%s\n", img.error().toString().c_str()), 1;
  FrontLandmarksOptions opt;
  opt.pick_largest_face = true;
  opt.max_yaw_deg = 90;  // speed, not acceptance: the demo face is turned ~20 degrees
  auto lm = FrontLandmarker::load(opt);
  if (!lm) return std::fprintf(stderr, "%s\n", lm.error().toString().c_str()), 1;
  double det = 1e30, land = 1e30;  // best of `repeat`: the machine is shared
  double run_cpu = 1e30;
  for (int i = 0; i < repeat; ++i) {
    const double c0 = cpuMs();
    auto r = lm->run(*img);
    run_cpu = std::min(run_cpu, cpuMs() - c0);
    if (!r) return std::fprintf(stderr, "%s\n", r.error().toString().c_str()), 1;
    det = std::min(det, r->detect_ms);
    land = std::min(land, r->landmarks_ms);
  }
  // The net alone, on one 112x112 crop.
  auto net = Landmark68Net::load();
  std::vector<uint8_t> crop(112 * 112 * 3, 128);
  double net_ms = 1e30, net_cpu = 1e30;
  for (int i = 0; i < 5 * repeat; ++i) {
    t = Clock::now();
    const double c0 = cpuMs();
    net->predict(crop.data());
    net_cpu = std::min(net_cpu, cpuMs() - c0);
    net_ms = std::min(net_ms, msSince(t));
  }
  std::printf(
      "{\"width\": %d, \"height\": %d, \"decode_ms\": %.1f, \"detect_ms\": %.1f, \"landmarks_ms\": "
      "%.1f, \"net_ms\": %.2f, \"net_cpu_ms\": %.2f, \"run_cpu_ms\": %.1f}\n",
      img->width, img->height, decode_ms, det, land, net_ms, net_cpu, run_cpu);
  return 0;
}

int draw(const std::string& path, const std::string& out, const std::string& gt_json = "",
         bool jaw = false) {
  auto img = readImage(path);
  if (!img) return std::fprintf(stderr, "%s\n", img.error().toString().c_str()), 1;
  FrontLandmarksOptions opt;
  opt.pick_largest_face = true;
  opt.max_yaw_deg = 90;
  opt.refine_jaw = jaw;
  auto r = detectFrontLandmarks(*img, opt);
  if (!r) return std::fprintf(stderr, "%s\n", r.error().toString().c_str()), 1;
  cv::Mat bgr;
  cv::cvtColor(internal::toRgbMat(*img), bgr, cv::COLOR_RGB2BGR);
  const float s = std::max(r->face.size().x(), r->face.size().y());
  const int rad = std::max(1, int(s / 150));
  cv::rectangle(bgr, cv::Point2f(r->face.min.x(), r->face.min.y()),
                cv::Point2f(r->face.max.x(), r->face.max.y()), cv::Scalar(0, 255, 0), rad);
  for (const auto& l : r->ibug)
    cv::circle(bgr, cv::Point2f(l.position.x(), l.position.y()), rad, cv::Scalar(0, 0, 255), -1);
  if (!gt_json.empty()) {
    std::ifstream in(gt_json);
    const auto gt = nlohmann::json::parse(in);
    for (const auto& [id, p] : gt.items())
      if (id.rfind("ibug.", 0) == 0)
        cv::circle(bgr, cv::Point2f(p[0].get<float>(), p[1].get<float>()), rad,
                   cv::Scalar(0, 255, 0), -1);
  }
  for (const auto& l : r->fdp)
    if (l.id == "fdp.3.5" || l.id == "fdp.3.6")
      cv::circle(bgr, cv::Point2f(l.position.x(), l.position.y()), rad, cv::Scalar(255, 255, 0),
                 -1);
  cv::Rect roi =
      cv::Rect(cv::Point(int(r->face.min.x() - s * 0.4f), int(r->face.min.y() - s * 0.4f)),
               cv::Point(int(r->face.max.x() + s * 0.4f), int(r->face.max.y() + s * 0.4f))) &
      cv::Rect(0, 0, bgr.cols, bgr.rows);
  cv::imwrite(out, bgr(roi));
  std::printf(
      "pose yaw %.1f pitch %.1f roll %.1f, quality %.2f (size %.2f blur %.2f [%.0f] exposure %.2f "
      "pose %.2f)\n",
      r->pose.yaw_deg, r->pose.pitch_deg, r->pose.roll_deg, r->quality.overall,
      r->quality.size_score, r->quality.blur_score, r->quality.sharpness, r->quality.exposure_score,
      r->quality.pose_score);
  return 0;
}

// C++ net vs face-api in Node on face crops (detector box, squared) from the given photos.
int equivalence(const std::vector<std::string>& paths) {
  auto net = Landmark68Net::load();
  auto det = FaceDetector::load();
  if (!net || !det) return std::fprintf(stderr, "model load failed\n"), 1;
  std::vector<std::vector<uint8_t>> crops;
  for (const std::string& path : paths) {
    auto img = readImage(path);
    if (!img) continue;
    const auto faces = det->detect(*img);
    const cv::Mat rgb = internal::toRgbMat(*img);
    for (size_t f = 0; f < std::min<size_t>(3, faces.size()); ++f) {
      const float side = std::max(faces[f].size().x(), faces[f].size().y());
      cv::Mat crop = internal::cropSquare(
          rgb, cv::Point2f(faces[f].center().x(), faces[f].center().y()), side, 112);
      crops.emplace_back(crop.data, crop.data + crop.total() * 3);
    }
  }
  std::string why;
  auto ref = testing::runFaceApiReference(PHOTOHEAD_SOURCE_DIR, PHOTOHEAD_NPM_DIR, crops, &why);
  if (ref.empty()) return std::fprintf(stderr, "%s\n", why.c_str()), 1;
  double sum = 0, worst = 0;
  for (size_t i = 0; i < crops.size(); ++i) {
    const auto pts = net->predict(crops[i].data());
    double e = 0;
    for (int k = 0; k < 68; ++k)
      e += (pts[k] - Vec2f(ref[i][2 * k], ref[i][2 * k + 1])).norm() / 68;
    sum += e;
    worst = std::max(worst, e);
  }
  std::printf("{\"crops\": %zu, \"mean_px\": %.6f, \"worst_crop_mean_px\": %.6f}\n", crops.size(),
              sum / crops.size(), worst);
  return 0;
}

// A 12-megapixel (4000 x 3000) JPEG from any photo: scaled to cover, centre-cropped.
int make12mp(const std::string& in, const std::string& out) {
  auto img = readImage(in);
  if (!img) return std::fprintf(stderr, "%s\n", img.error().toString().c_str()), 1;
  const cv::Mat rgb = internal::toRgbMat(*img);
  const double s = std::max(4000.0 / rgb.cols, 3000.0 / rgb.rows);
  cv::Mat big;
  cv::resize(rgb, big, cv::Size(), s, s, cv::INTER_CUBIC);
  cv::Mat crop = big(cv::Rect((big.cols - 4000) / 2, (big.rows - 3000) / 2, 4000, 3000)).clone();
  Image o(4000, 3000, 3);
  std::copy(crop.data, crop.data + crop.total() * 3, o.pixels.begin());
  auto st = writeImage(o, out, 92);
  if (!st) return std::fprintf(stderr, "%s\n", st.error().toString().c_str()), 1;
  return 0;
}

#ifdef PHOTOHEAD_HAVE_SYNTH
// NME (mean point error / outer-eye-corner distance) of pipeline configurations on synthetic
// renders with known landmarks: ICT-FaceKit identities (flat skin) and deformed template heads
// (textured).
struct Config {
  const char* name;
  FrontLandmarksOptions opt;
};

// Camera pitch of each photo syntheticPhotos made (> 0: seen from above), by photo index.
std::vector<float> g_photo_pitch;

std::vector<synth::SynthPhoto> syntheticPhotos(int count, const std::string& shared_dir) {
  std::vector<synth::SynthPhoto> photos;
  g_photo_pitch.clear();
  std::vector<std::string> kinds;
  auto ict = synth::loadIctModel(std::filesystem::path(shared_dir) / "datasets/ict-facekit", 30);
  auto tmpl = loadTemplateHead();
  for (int i = 0; i < count; ++i) {
    synth::PhotoOptions po;
    po.seed = uint64_t(100 + i);
    po.yaw_deg = float((i % 5) - 2) * 5.0f;  // -10 .. 10 degrees
    po.pitch_deg = float((i % 3) - 1) * 5.0f;
    po.projection = Projection::kPinhole;
    po.width = 600;
    po.height = 800;
    po.background = (i % 2) ? synth::Background::kCluttered : synth::Background::kPlain;
    if (ict && (i % 2 == 0 || !tmpl)) {
      synth::IctOptions io;
      io.seed = uint64_t(1000 + i);
      auto head = synth::makeIctHead(*ict, io);
      if (!head) continue;
      auto photo = synth::renderPhoto(*head, po);
      if (photo)
        photos.push_back(std::move(*photo)), kinds.push_back("ict"),
            g_photo_pitch.push_back(po.pitch_deg);
    } else if (tmpl) {
      synth::DeformOptions d;
      d.seed = uint64_t(2000 + i);
      auto head = synth::makeTemplateHead(*tmpl, d);
      if (!head) continue;
      auto photo = synth::renderPhoto(*head, po);
      if (photo)
        photos.push_back(std::move(*photo)), kinds.push_back("template"),
            g_photo_pitch.push_back(po.pitch_deg);
    }
  }
  if (photos.empty())
    std::fprintf(stderr, "no synthetic photos (ict: %s, template: %s)\n",
                 ict ? "ok" : ict.error().toString().c_str(),
                 tmpl ? "ok" : tmpl.error().toString().c_str());
  return photos;
}

// The synthetic photos with the default pipeline's points without the jaw snap (red), the
// snapped jaw (yellow) and the ground truth (green), cropped to the face, as
// OUTDIR/synth_NN.png.
int drawSynthetic(int count, const std::string& shared_dir, const std::string& dir) {
  const auto photos = syntheticPhotos(count, shared_dir);
  FrontLandmarksOptions opt;
  opt.pick_largest_face = true;
  opt.max_yaw_deg = 90;
  opt.refine_jaw = false;
  FrontLandmarksOptions jaw_opt = opt;
  jaw_opt.refine_jaw = true;
  auto lm = FrontLandmarker::load(opt);
  auto lj = FrontLandmarker::load(jaw_opt);
  if (!lm || !lj) return 1;
  for (size_t p = 0; p < photos.size(); ++p) {
    auto r = lm->run(photos[p].image);
    auto rj = lj->run(photos[p].image);
    if (!r || !rj) continue;
    cv::Mat bgr;
    cv::cvtColor(internal::toRgbMat(photos[p].image), bgr, cv::COLOR_RGB2BGR);
    const float s = std::max(r->face.size().x(), r->face.size().y());
    const float k = 2.0f;
    cv::Rect roi =
        cv::Rect(cv::Point(int(r->face.min.x() - s * 0.3f), int(r->face.min.y() - s * 0.2f)),
                 cv::Point(int(r->face.max.x() + s * 0.3f), int(r->face.max.y() + s * 0.4f))) &
        cv::Rect(0, 0, bgr.cols, bgr.rows);
    cv::Mat big;
    cv::resize(bgr(roi), big, cv::Size(), k, k, cv::INTER_CUBIC);
    if (std::getenv("PH_DRAW_CONTRAST")) {  // shading edges on flat skin become visible
      const cv::Scalar m = cv::mean(big);
      big.convertTo(big, -1, 4.0, 128 - 4.0 * (m[0] + m[1] + m[2]) / 3);
    }
    auto dot = [&](Vec2f q, cv::Scalar c) {
      cv::circle(big, cv::Point2f((q.x() - roi.x) * k, (q.y() - roi.y) * k), 2, c, -1);
    };
    for (const auto& l : photos[p].landmarks)
      if (l.id.rfind("ibug.", 0) == 0) dot(l.position, cv::Scalar(0, 255, 0));
    for (int i = 0; i < 68; ++i) dot(r->ibug[i].position, cv::Scalar(0, 0, 255));
    for (int i = 0; i < 17; ++i) dot(rj->ibug[i].position, cv::Scalar(0, 255, 255));
    char name[64];
    std::snprintf(name, sizeof name, "/synth_%02zu.png", p);
    cv::imwrite(dir + name, big);
  }
  return 0;
}

// Per jaw point: mean signed error of the default pipeline along the outward contour normal
// (ground truth minus estimate, / inter-ocular) and along the tangent, by head source.
int jawStats(int count, const std::string& shared_dir, bool refine) {
  cv::setNumThreads(1);
  const auto photos = syntheticPhotos(count, shared_dir);
  FrontLandmarksOptions opt;
  opt.pick_largest_face = true;
  opt.max_yaw_deg = 90;
  opt.refine_jaw = refine;
  auto lm = FrontLandmarker::load(opt);
  if (!lm) return 1;
  // [kind][point]: sum normal, sum |normal|, sum tangent, sum |error|, n
  double acc[2][17][5] = {};
  double arc[2][2][17] = {};  // [kind][gt, estimate][point]: arc-length position in [0, 1]
  int arc_n[2] = {};
  for (size_t p = 0; p < photos.size(); ++p) {
    auto r = lm->run(photos[p].image);
    if (!r) continue;
    const int kind = (p % 2 == 0) ? 0 : 1;  // syntheticPhotos: even ICT, odd template
    const auto* a = findLandmark(photos[p].landmarks, "ibug.36");
    const auto* b = findLandmark(photos[p].landmarks, "ibug.45");
    if (!a || !b) continue;
    const float iod = (a->position - b->position).norm();
    Vec2f centre = Vec2f::Zero();
    for (int i = 27; i < 68; ++i) centre += r->ibug[i].position / 41.0f;
    {
      std::vector<Vec2f> gj, ej;
      for (int i = 0; i <= 16; ++i) {
        const auto* g = findLandmark(photos[p].landmarks, ibugId(i));
        if (g) gj.push_back(g->position), ej.push_back(r->ibug[i].position);
      }
      if (gj.size() == 17) {
        for (int w = 0; w < 2; ++w) {
          const auto& c = w == 0 ? gj : ej;
          std::vector<double> cum(17, 0.0);
          for (int i = 1; i <= 16; ++i) cum[i] = cum[i - 1] + (c[i] - c[i - 1]).norm();
          for (int i = 0; i <= 16; ++i) arc[kind][w][i] += cum[i] / cum[16];
        }
        ++arc_n[kind];
      }
    }
    for (int i = 0; i <= 16; ++i) {
      const auto* g = findLandmark(photos[p].landmarks, ibugId(i));
      if (!g) continue;
      const Vec2f t = (r->ibug[std::min(i + 1, 16)].position - r->ibug[std::max(i - 1, 0)].position)
                          .normalized();
      Vec2f n(t.y(), -t.x());
      if (n.dot(r->ibug[i].position - centre) < 0) n = -n;
      const Vec2f e = (g->position - r->ibug[i].position) / iod;
      acc[kind][i][0] += e.dot(n);
      acc[kind][i][1] += std::abs(e.dot(n));
      acc[kind][i][2] += e.dot(t);
      acc[kind][i][3] += e.norm();
      acc[kind][i][4] += 1;
    }
  }
  for (int k = 0; k < 2; ++k) {
    std::printf("%s: point normal |normal| tangent |err|\n", k == 0 ? "ict" : "template");
    for (int i = 0; i <= 16; ++i) {
      const double n = std::max(1.0, acc[k][i][4]);
      std::printf("  %2d %+.3f %.3f %+.3f %.3f  arc gt %.3f est %.3f\n", i, acc[k][i][0] / n,
                  acc[k][i][1] / n, acc[k][i][2] / n, acc[k][i][3] / n,
                  arc[k][0][i] / std::max(1, arc_n[k]), arc[k][1][i] / std::max(1, arc_n[k]));
    }
  }
  return 0;
}

int synthetic(int count, const std::string& shared_dir) {
  cv::setNumThreads(1);
  const auto photos = syntheticPhotos(count, shared_dir);
  if (photos.empty()) return 1;
  std::vector<Config> configs;
  auto base = [] {
    FrontLandmarksOptions o;
    o.pick_largest_face = true;
    o.max_yaw_deg = 90;
    o.recrop = false;
    o.mirror_average = false;
    o.jitter_crops = 0;
    o.refine_jaw = false;
    o.placement_single_crop = false;
    return o;
  };
  configs.push_back({"raw", base()});
  configs.push_back({"recrop", base()});
  configs.back().opt.recrop = true;
  configs.push_back({"mirror", base()});
  configs.back().opt.mirror_average = true;
  configs.push_back({"recrop_mirror", base()});
  configs.back().opt.recrop = true;
  configs.back().opt.mirror_average = true;
  const FrontLandmarksOptions rm = configs.back().opt;
  configs.push_back({"recrop_mirror_jitter4", rm});
  configs.back().opt.jitter_crops = 4;
  configs.push_back({"recrop_mirror_jaw", rm});
  configs.back().opt.refine_jaw = true;
  configs.push_back({"recrop_mirror_jitter4_jaw", rm});
  configs.back().opt.jitter_crops = 4;
  configs.back().opt.refine_jaw = true;
  configs.push_back({"recrop_mirror_jitter2_jaw", rm});
  configs.back().opt.jitter_crops = 2;
  configs.back().opt.refine_jaw = true;
  configs.push_back({"recrop_mirror_jitter2_jaw_single_placement", rm});
  configs.back().opt.jitter_crops = 2;
  configs.back().opt.refine_jaw = true;
  configs.back().opt.placement_single_crop = true;
  configs.push_back({"recrop2_mirror_jaw", rm});
  configs.back().opt.recrop_passes = 2;
  configs.back().opt.refine_jaw = true;
  // The jaw snap including the points up to the ears (jaw_first_point 3 instead of 5).
  configs.push_back({"recrop_mirror_jaw_upper", rm});
  configs.back().opt.refine_jaw = true;
  configs.back().opt.jaw_first_point = 3;
  configs.push_back({"default", FrontLandmarksOptions{}});
  configs.back().opt.pick_largest_face = true;
  configs.back().opt.max_yaw_deg = 90;

  nlohmann::json out;
  out["photos"] = photos.size();
  for (const Config& c : configs) {
    auto lm = FrontLandmarker::load(c.opt);
    if (!lm) return std::fprintf(stderr, "%s\n", lm.error().toString().c_str()), 1;
    double all = 0, jaw = 0, eyes = 0, mouth = 0, ms = 0, yaw_err = 0, pitch_err = 0,
           pitch_bias = 0, roll_err = 0, jaw_curve = 0;
    int n = 0, failed = 0;
    for (size_t p = 0; p < photos.size(); ++p) {
      auto r = lm->run(photos[p].image);
      if (!r) {
        ++failed;
        continue;
      }
      const auto* a = findLandmark(photos[p].landmarks, "ibug.36");
      const auto* b = findLandmark(photos[p].landmarks, "ibug.45");
      if (!a || !b) continue;
      const float iod = (a->position - b->position).norm();
      double sa = 0, sj = 0, se = 0, sm = 0;
      int ca = 0, cj = 0, ce = 0, cm = 0;
      for (int i = 0; i < 68; ++i) {
        const auto* g = findLandmark(photos[p].landmarks, ibugId(i));
        if (!g) continue;
        const double e = (r->ibug[i].position - g->position).norm() / iod;
        sa += e, ++ca;
        if (i <= 16) sj += e, ++cj;
        if (i >= 36 && i <= 47) se += e, ++ce;
        if (i >= 48) sm += e, ++cm;
      }
      // Jaw outline distance: each estimated jaw point to the true jaw polyline. Unlike the
      // point error it ignores sliding along the outline, where the renderer's jaw convention
      // (fixed mesh vertices pushed out to the contour) and iBUG annotation differ.
      {
        std::vector<Vec2f> line;
        for (int i = 0; i <= 16; ++i)
          if (const auto* g = findLandmark(photos[p].landmarks, ibugId(i)))
            line.push_back(g->position);
        double sc = 0;
        for (int i = 0; i <= 16 && line.size() >= 2; ++i) {
          const Vec2f q = r->ibug[i].position;
          float best = INFINITY;
          for (size_t k = 0; k + 1 < line.size(); ++k) {
            const Vec2f ab = line[k + 1] - line[k];
            const float t =
                std::clamp((q - line[k]).dot(ab) / std::max(1e-6f, ab.squaredNorm()), 0.0f, 1.0f);
            best = std::min(best, (line[k] + t * ab - q).norm());
          }
          sc += best / iod / 17.0;
        }
        jaw_curve += sc;
      }
      // The camera seen from above shows the head pitched down (chin towards the chest).
      const double pe = r->pose.pitch_deg + g_photo_pitch[p];
      pitch_err += std::abs(pe);
      pitch_bias += pe;
      roll_err += std::abs(r->pose.roll_deg);
      all += sa / std::max(1, ca);
      jaw += sj / std::max(1, cj);
      eyes += se / std::max(1, ce);
      mouth += sm / std::max(1, cm);
      ms += r->landmarks_ms;
      // The renderer's yaw > 0 shows the person's left: the face turns to the image's left.
      yaw_err += std::abs(r->pose.yaw_deg + photos[p].yaw_deg);
      ++n;
    }
    if (n == 0) return std::fprintf(stderr, "config %s: every photo failed\n", c.name), 1;
    out["configs"][c.name] = {{"nme", all / n},
                              {"nme_jaw", jaw / n},
                              {"nme_eyes", eyes / n},
                              {"nme_mouth", mouth / n},
                              {"landmarks_ms", ms / n},
                              {"failed", failed},
                              {"nme_jaw_outline", jaw_curve / n},
                              {"yaw_abs_err_deg", yaw_err / n},
                              {"pitch_abs_err_deg", pitch_err / n},
                              {"pitch_bias_deg", pitch_bias / n},
                              {"roll_abs_err_deg", roll_err / n}};
  }
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

Expected<synth::SynthPhoto> templatePhoto(const TemplateHead& tmpl, uint64_t seed, float yaw, int w,
                                          int h, float head_fraction) {
  synth::DeformOptions d;
  d.seed = seed;
  auto head = synth::makeTemplateHead(tmpl, d);
  if (!head) return head.error();
  synth::PhotoOptions po;
  po.seed = seed;
  po.yaw_deg = yaw;
  po.width = w;
  po.height = h;
  po.head_fraction = head_fraction;
  po.projection = Projection::kPinhole;
  return synth::renderPhoto(*head, po);
}

// Pose response on template renders at known camera yaw/pitch (deformed heads, on the
// optical axis): least-squares slope and offset of estimated against true pitch and yaw.
int poseResponse(int heads) {
  cv::setNumThreads(1);
  auto tmpl = loadTemplateHead();
  if (!tmpl) return 1;
  FrontLandmarksOptions opt;
  opt.max_yaw_deg = 90;
  auto lm = FrontLandmarker::load(opt);
  if (!lm) return 1;
  double sp[5] = {}, sy[5] = {};  // n, sum x, sum y, sum xx, sum xy (x true, y estimate)
  for (int h = 0; h < heads; ++h) {
    synth::DeformOptions d;
    d.seed = uint64_t(500 + h);
    auto head = synth::makeTemplateHead(*tmpl, d);
    if (!head) continue;
    for (float yaw : {0.0f, 15.0f, -15.0f})
      for (float pitch : {-15.0f, -10.0f, -5.0f, 0.0f, 5.0f, 10.0f, 15.0f}) {
        synth::PhotoOptions po;
        po.yaw_deg = yaw;
        po.pitch_deg = pitch;
        po.projection = Projection::kPinhole;
        po.head_offset = Vec2f(0, 0);
        po.seed = uint64_t(h * 100 + int(pitch) + 50);
        auto photo = synth::renderPhoto(*head, po);
        if (!photo) continue;
        auto r = lm->run(photo->image);
        if (!r) continue;
        const double tp = -pitch, ty = -yaw;
        for (auto [acc, x, y] : {std::tuple{sp, tp, double(r->pose.pitch_deg)},
                                 std::tuple{sy, ty, double(r->pose.yaw_deg)}}) {
          acc[0] += 1, acc[1] += x, acc[2] += y, acc[3] += x * x, acc[4] += x * y;
        }
        std::printf("yaw %+5.1f pitch %+5.1f -> %+5.1f %+5.1f\n", ty, tp, r->pose.yaw_deg,
                    r->pose.pitch_deg);
      }
  }
  for (auto [name, a] : {std::pair{"pitch", sp}, std::pair{"yaw", sy}}) {
    const double slope = (a[0] * a[4] - a[1] * a[2]) / (a[0] * a[3] - a[1] * a[1]);
    const double offset = (a[2] - slope * a[1]) / a[0];
    std::printf("%s: estimate = %.3f * true %+.2f (n %.0f)\n", name, slope, offset, a[0]);
  }
  return 0;
}

// Per jaw point of one photo: the snap's move and the remaining error along the outward
// normal (ground truth - estimate, inter-ocular units), without and with the snap.
int jawDebug(const std::string& path, const std::string& gt_json) {
  auto img = readImage(path);
  if (!img) return 1;
  std::ifstream in(gt_json);
  const auto gt = nlohmann::json::parse(in);
  FrontLandmarksOptions opt;
  opt.pick_largest_face = true;
  opt.max_yaw_deg = 90;
  opt.refine_jaw = false;
  auto a = detectFrontLandmarks(*img, opt);
  opt.refine_jaw = true;
  auto b = detectFrontLandmarks(*img, opt);
  if (!a || !b) return 1;
  const float iod = (a->ibug[36].position - a->ibug[45].position).norm();
  Vec2f centre = Vec2f::Zero();
  for (int i = 27; i < 68; ++i) centre += a->ibug[i].position / 41.0f;
  for (int i = 0; i <= 16; ++i) {
    const Vec2f t =
        (a->ibug[std::min(i + 1, 16)].position - a->ibug[std::max(i - 1, 0)].position).normalized();
    Vec2f n(t.y(), -t.x());
    if (n.dot(a->ibug[i].position - centre) < 0) n = -n;
    const Vec2f g(gt[ibugId(i)][0].get<float>(), gt[ibugId(i)][1].get<float>());
    std::printf("%2d move %+.3f  normal error %+.3f -> %+.3f  at (%.0f, %.0f)\n", i,
                (b->ibug[i].position - a->ibug[i].position).dot(n) / iod,
                (g - a->ibug[i].position).dot(n) / iod, (g - b->ibug[i].position).dot(n) / iod,
                a->ibug[i].position.x(), a->ibug[i].position.y());
  }
  return 0;
}

// The template head's 68 iBUG points in millimetres, in the head-pose frame of
// front_geometry.cpp (x the person's left, y down, z away from the camera).
int templateIbug() {
  auto tmpl = loadTemplateHead();
  if (!tmpl) return std::fprintf(stderr, "%s\n", tmpl.error().toString().c_str()), 1;
  for (int i = 0; i < 68; ++i) {
    const Vec3f p = 1000.0f * tmpl->ibug[size_t(i)].point.position(tmpl->mesh);
    std::printf("    {%d, %.1ff, %.1ff, %.1ff},\n", i, p.x(), -p.y(), -p.z());
  }
  return 0;
}

// The committed test images of tests/landmarks/data, rendered from the template head.
int makeTestImages(const std::string& dir) {
  auto tmpl = loadTemplateHead();
  if (!tmpl) return std::fprintf(stderr, "%s\n", tmpl.error().toString().c_str()), 1;
  auto save = [&](const Image& img, const std::string& name) {
    auto st = writeImage(img, std::filesystem::path(dir) / name, 85);
    if (!st) std::fprintf(stderr, "%s\n", st.error().toString().c_str());
  };
  auto front = templatePhoto(*tmpl, 11, 0, 360, 450, 0.6f);
  auto other = templatePhoto(*tmpl, 12, 0, 360, 450, 0.6f);
  auto back = templatePhoto(*tmpl, 13, 180, 360, 450, 0.6f);
  auto profile = templatePhoto(*tmpl, 14, 90, 360, 450, 0.6f);
  auto turned = templatePhoto(*tmpl, 15, 70, 360, 450, 0.6f);
  auto small = templatePhoto(*tmpl, 16, 0, 320, 320, 0.2f);
  if (!front || !other || !back || !profile || !turned || !small)
    return std::fprintf(stderr, "render failed\n"), 1;
  save(front->image, "front.jpg");
  save(back->image, "no_face.jpg");
  save(profile->image, "profile.jpg");
  save(turned->image, "turned.jpg");
  save(small->image, "small_face.jpg");
  // Two people side by side.
  Image two(front->image.width * 2, front->image.height, 3);
  for (int y = 0; y < two.height; ++y)
    for (int x = 0; x < two.width; ++x) {
      const Image& src = x < front->image.width ? front->image : other->image;
      const uint8_t* p = src.pixel(x % front->image.width, y);
      std::copy(p, p + 3, two.pixel(x, y));
    }
  save(two, "two_faces.jpg");
  // Ground truth of front.jpg for the accuracy test.
  nlohmann::json gt;
  for (const auto& l : front->landmarks) gt[l.id] = {l.position.x(), l.position.y()};
  std::ofstream(std::filesystem::path(dir) / "front_landmarks.json") << gt.dump(1) << "\n";
  return 0;
}
#endif

}  // namespace
}  // namespace ph

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "timing" && argc >= 3) return ph::timing(argv[2], argc > 3 ? std::atoi(argv[3]) : 3);
  if (mode == "draw" && argc >= 4)
    return ph::draw(argv[2], argv[3], argc > 4 ? argv[4] : "", argc > 5);
#ifdef PHOTOHEAD_HAVE_SYNTH
  if (mode == "equivalence" && argc >= 3)
    return ph::equivalence(std::vector<std::string>(argv + 2, argv + argc));
  if (mode == "make-12mp" && argc == 4) return ph::make12mp(argv[2], argv[3]);
  if (mode == "make-test-images" && argc == 3) return ph::makeTestImages(argv[2]);
  if (mode == "synthetic" && argc == 4) return ph::synthetic(std::atoi(argv[2]), argv[3]);
  if (mode == "template-ibug") return ph::templateIbug();
  if (mode == "jaw-debug" && argc == 4) return ph::jawDebug(argv[2], argv[3]);
  if (mode == "pose-response") return ph::poseResponse(argc > 2 ? std::atoi(argv[2]) : 3);
  if (mode == "jaw-stats" && argc >= 4) return ph::jawStats(std::atoi(argv[2]), argv[3], argc > 4);
  if (mode == "draw-synthetic" && argc == 5)
    return ph::drawSynthetic(std::atoi(argv[2]), argv[3], argv[4]);
#endif
  std::fprintf(
      stderr,
      "usage: landmarks_bench timing IMAGE [REPEAT] | draw IMAGE OUT.png [GT.json [jaw]] |\n"
      "       equivalence IMAGE... | make-12mp IN OUT.jpg | synthetic COUNT SHARED_DIR |\n"
      "       make-test-images OUTDIR | draw-synthetic COUNT SHARED_DIR OUTDIR |\n"
      "       jaw-stats COUNT SHARED_DIR [snap] | jaw-debug IMAGE GT.json |\n"
      "       pose-response [HEADS] | template-ibug\n");
  return 2;
}

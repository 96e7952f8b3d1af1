// Profile benchmark: detectProfile on 90-degree renders of the deformed template and of
// ICT-FaceKit identities over plain and cluttered backgrounds, some with hair strands and
// half of them mirrored. Prints per-id errors and, last, one JSON line.
//
// usage: profile_bench [--ict-dir DIR] [--template N] [--ict N] [--width W] [--height H]
//                      [--resample-height R] [--pitch DEG] [--nod DEG]
// --nod: turn each photo (mask and points too) in its plane about the image centre, as a head
// nodding in a 90-degree profile does; borders are replicated.
// --resample-height: render at W x H, then resize the photo, its mask and points to R rows, so
// that two resolutions can be compared on the same scenes (the synthesiser's backgrounds and
// hair depend on the render size).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "head/template_head.h"
#include "landmarks/front_landmarks.h"
#include "landmarks/profile_landmarks.h"
#include "synth/synth.h"

namespace {

float median(std::vector<float> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5f * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// The ids whose ground truth the synthesiser defines and the detector reports.
bool evaluated(const std::string& id) {
  static const char* ids[] = {
      "fdp.11.4", "profile.glabella",   "profile.nasion",    "fdp.9.3",  "profile.subnasale",
      "fdp.8.1",  "profile.stomion",    "fdp.8.2",           "fdp.2.10", "fdp.2.1",
      "fdp.11.6", "profile.neck_front", "profile.neck_back", "fdp.8.3",  "fdp.8.4",
      "fdp.11.1", "fdp.2.13",           "fdp.2.14",          "fdp.10.1", "fdp.10.2",
      "fdp.10.3", "fdp.10.4",           "fdp.10.5",          "fdp.10.6"};
  for (const char* s : ids)
    if (id == s) return true;
  return false;
}

// Points of the visible side's eye and brow, found by appearance (a median of their own, not in
// the headline, whose ids predate them): the person's left as ibug numbers, or in a mirrored
// photo their mirror images.
bool sidePoint(const std::string& id) {
  static const char* ids[] = {"ibug.26", "ibug.44", "ibug.45", "ibug.46",
                              "ibug.17", "ibug.37", "ibug.36", "ibug.41"};
  for (const char* s : ids)
    if (id == s) return true;
  return false;
}

// Silhouette points (a secondary median); the headline median is over every evaluated id,
// appearance-only points (mouth corner, ear, jaw angle, hairline) included.
bool outlinePoint(const std::string& id) {
  return id.rfind("fdp.10.", 0) != 0 && id != "fdp.2.13" && id != "fdp.2.14" && id != "fdp.8.3" &&
         id != "fdp.8.4" && id != "fdp.11.1";
}

// The realistic section (--realistic N): ICT heads through a pinhole camera (normal and wide
// lens, the head near and far), over clutter, with many hair strands, the profile turned 60 to
// 100 degrees. Ground truth for the hair label: the same render without strands.
struct RealisticFigures {
  int photos = 0, failed = 0;
  std::map<std::string, int> failures;
  std::vector<float> outline_err, iou, yaw_err, hair_acc, hair_recall, skin_recall;
  std::vector<float> yaw_err_seen;  // where the eye was seen (the others report the prior, 90)
};

void realisticPhoto(const ph::synth::SynthHead& head, int k, int width, int height,
                    const ph::ProfileOptions& popt, const std::string& dump_dir,
                    RealisticFigures& f) {
  using namespace ph;
  synth::PhotoOptions po;
  po.width = width;
  po.height = height;
  po.yaw_deg = 60.0f + 40.0f * float((k * 7) % 16) / 15.0f;  // 60..100, spread over the seeds
  po.projection = Projection::kPinhole;
  po.focal_35mm = k % 2 ? 26.0f : 50.0f;  // a phone's main lens, a standard lens
  po.head_fraction = k % 4 < 2 ? 0.5f : 0.4f;
  po.head_offset = Vec2f(0.08f * float(k % 3 - 1), -0.04f);
  po.background = synth::Background::kCluttered;
  po.hair_strands = 200;
  po.seed = uint64_t(5000 + k);
  auto photo = synth::renderPhoto(head, po);
  synth::PhotoOptions bald = po;
  bald.hair_strands = 0;
  auto plain = synth::renderPhoto(head, bald);
  if (!photo || !plain) return;
  ++f.photos;
  if (!dump_dir.empty()) {
    std::filesystem::create_directories(dump_dir);
    cv::Mat src(height, width, CV_8UC3, photo->image.pixels.data()), bgr;
    cv::cvtColor(src, bgr, cv::COLOR_RGB2BGR);
    cv::imwrite(dump_dir + "/real_" + std::to_string(k) + ".png", bgr);
  }
  auto res = detectProfile(photo->image, popt);
  if (!res) {
    ++f.failed;
    f.failures[std::string(errorCodeName(res.code()))]++;
    std::fprintf(stderr, "realistic %d (yaw %.0f, %.0f mm): %s\n", k, po.yaw_deg, po.focal_35mm,
                 res.error().toString().c_str());
    return;
  }
  double inter = 0, uni = 0, hair_ok = 0, hair_n = 0;
  double gt_hair = 0, gt_skin = 0, hair_as_skin = 0, skin_as_hair = 0;
  for (size_t i = 0; i < photo->mask.data.size(); ++i) {
    const bool a = photo->mask.data[i] >= 128, b = res->mask.data[i] >= 128;
    inter += a && b;
    uni += a || b;
    // Hair label accuracy over the pixels that are head or hair in both.
    if (a && b) {
      // Hair: strand pixels, outside the bald head or drawn over it (the colour changed).
      int diff = 0;
      for (size_t ch = 0; ch < 3; ++ch)
        diff = std::max(diff, std::abs(int(photo->image.pixels[3 * i + ch]) -
                                       int(plain->image.pixels[3 * i + ch])));
      const bool hair = plain->mask.data[i] < 128 || diff > 40;
      hair_ok += hair == (res->skin_mask.data[i] < 128);
      (hair ? gt_hair : gt_skin) += 1;
      if (hair && res->skin_mask.data[i] >= 128) ++hair_as_skin;
      if (!hair && res->skin_mask.data[i] < 128) ++skin_as_hair;
      ++hair_n;
    }
  }
  f.iou.push_back(uni > 0 ? float(inter / uni) : 0.0f);
  if (hair_n > 0) f.hair_acc.push_back(float(hair_ok / hair_n));
  if (gt_hair > 0) f.hair_recall.push_back(float(1.0 - hair_as_skin / gt_hair));
  if (gt_skin > 0) f.skin_recall.push_back(float(1.0 - skin_as_hair / gt_skin));
  f.yaw_err.push_back(std::abs(res->yaw_deg - po.yaw_deg));
  if (res->yaw_confidence > 0) f.yaw_err_seen.push_back(f.yaw_err.back());
  std::fprintf(stderr, "realistic %d (yaw %.0f, %.0f mm): IoU %.3f, yaw %.1f\n", k, po.yaw_deg,
               po.focal_35mm, f.iou.back(), res->yaw_deg);
  for (const Landmark2D& l : photo->landmarks) {
    if (!evaluated(l.id) || !outlinePoint(l.id)) continue;
    if (const Landmark2D* d = findLandmark(res->landmarks, l.id))
      f.outline_err.push_back(100.0f * (d->position - l.position).norm() / photo->head_height_px);
  }
}

// Prints the realistic section's figures; the last line is its JSON.
int runRealistic(const std::string& ict_dir, int n, int width, int height,
                 const ph::ProfileOptions& popt, const std::string& dump_dir) {
  using namespace ph;
  if (ict_dir.empty() || !std::filesystem::exists(ict_dir)) {
    std::fprintf(stderr, "the realistic section needs --ict-dir\n");
    return 1;
  }
  auto model = synth::loadIctModel(ict_dir, 30);
  if (!model) {
    std::fprintf(stderr, "ICT: %s\n", model.error().toString().c_str());
    return 1;
  }
  RealisticFigures f;
  for (int k = 0; k < n; ++k) {
    synth::IctOptions io;
    io.seed = uint64_t(300 + k);
    auto h = synth::makeIctHead(*model, io);
    if (h) realisticPhoto(*h, k, width, height, popt, dump_dir, f);
  }
  for (auto& [what, c] : f.failures) std::printf("failure %-28s %d\n", what.c_str(), c);
  auto p90 = [](std::vector<float> v) {
    if (v.empty()) return NAN;
    std::sort(v.begin(), v.end());
    return v[size_t(0.9 * double(v.size() - 1))];
  };
  std::printf(
      "{\"realistic_photos\": %d, \"realistic_failed\": %d, \"realistic_success_rate\": %.3f, "
      "\"realistic_median_err_pct_outline_points\": %.3f, \"realistic_silhouette_iou\": %.4f, "
      "\"realistic_silhouette_iou_min\": %.4f, \"realistic_yaw_err_deg_median\": %.2f, "
      "\"realistic_yaw_err_deg_p90\": %.2f, \"realistic_hair_label_accuracy\": %.4f, "
      "\"realistic_hair_recall\": %.4f, \"realistic_skin_recall\": %.4f, "
      "\"realistic_yaw_estimated\": %zu, \"realistic_yaw_err_deg_median_estimated\": %.2f}\n",
      f.photos, f.failed, f.photos ? double(f.photos - f.failed) / f.photos : 0.0,
      median(f.outline_err), median(f.iou),
      f.iou.empty() ? 0.0f : *std::min_element(f.iou.begin(), f.iou.end()), median(f.yaw_err),
      p90(f.yaw_err), median(f.hair_acc), median(f.hair_recall), median(f.skin_recall),
      f.yaw_err_seen.size(), median(f.yaw_err_seen));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ph;
  ProfileOptions popt;            // --work-height, --iterations override the defaults
  std::string ict_dir, dump_dir;  // --dump DIR: overlays and per-point errors for inspection
  int n_template = 8, n_ict = 8, width = 480, height = 600, resample_height = 0;
  float pitch_deg = 0;  // --pitch: camera pitch of every render (> 0 looks from above)
  float nod_deg = 0;    // --nod: the photo turned in its plane (the head nodding), degrees
  int n_realistic = 0;  // --realistic N: only the realistic section, N photos (needs --ict-dir)
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--ict-dir") ict_dir = argv[i + 1];
    if (a == "--dump") dump_dir = argv[i + 1];
    if (a == "--work-height") popt.work_height = std::atoi(argv[i + 1]);
    if (a == "--iterations") popt.grabcut_iterations = std::atoi(argv[i + 1]);
    if (a == "--template") n_template = std::atoi(argv[i + 1]);
    if (a == "--ict") n_ict = std::atoi(argv[i + 1]);
    if (a == "--width") width = std::atoi(argv[i + 1]);
    if (a == "--height") height = std::atoi(argv[i + 1]);
    if (a == "--resample-height") resample_height = std::atoi(argv[i + 1]);
    if (a == "--pitch") pitch_deg = float(std::atof(argv[i + 1]));
    if (a == "--nod") nod_deg = float(std::atof(argv[i + 1]));
    if (a == "--realistic") n_realistic = std::atoi(argv[i + 1]);
  }
  cv::setNumThreads(1);
  // --image FILE: run the detector on one photo and print its JSON (for inspection).
  for (int i = 1; i + 1 < argc; i += 2)
    if (std::string(argv[i]) == "--image") {
      auto img = readImage(argv[i + 1]);
      if (!img) return 1;
      auto r = detectProfile(*img);
      if (r && !dump_dir.empty()) {
        cv::Mat m(r->mask.height, r->mask.width, CV_8U, r->mask.data.data());
        cv::imwrite(dump_dir + "/image_mask.png", m);
        cv::imwrite(dump_dir + "/image_skin.png", cv::Mat(r->skin_mask.height, r->skin_mask.width,
                                                          CV_8U, r->skin_mask.data.data()));
        // The outline over the photo: skin points green, hair points red, others blue.
        cv::Mat src(img->height, img->width, img->channels == 1 ? CV_8U : CV_8UC3,
                    img->pixels.data()),
            bgr;
        cv::cvtColor(src, bgr, img->channels == 1 ? cv::COLOR_GRAY2BGR : cv::COLOR_RGB2BGR);
        std::vector<std::vector<cv::Point>> cs;
        cv::findContours(m.clone(), cs, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
        cv::drawContours(bgr, cs, -1, {255, 255, 0}, 1);
        for (size_t i = 0; i < r->outline.size(); ++i) {
          const int lab = i < r->outline_labels.size() ? int(r->outline_labels[i]) : 0;
          const cv::Scalar col = lab == 0   ? cv::Scalar(0, 255, 0)
                                 : lab == 1 ? cv::Scalar(0, 0, 255)
                                            : cv::Scalar(255, 0, 0);
          cv::circle(bgr, cv::Point(int(r->outline[i].x()), int(r->outline[i].y())), 1, col,
                     cv::FILLED);
        }
        for (const Landmark2D& l : r->landmarks)
          cv::circle(bgr, cv::Point(int(l.position.x()), int(l.position.y())), 3, {255, 0, 255},
                     cv::FILLED);
        cv::imwrite(dump_dir + "/image_overlay.png", bgr);
      }
      std::printf("%s\n", r ? profileResultJson(*r, false).c_str() : r.error().toString().c_str());
      return r ? 0 : 1;
    }

  if (n_realistic > 0) return runRealistic(ict_dir, n_realistic, width, height, popt, dump_dir);

  std::vector<synth::SynthHead> heads;
  auto tmpl = loadTemplateHead();
  if (tmpl && tmpl->ibug.size() == 68) {
    for (int s = 0; s < n_template; ++s) {
      synth::DeformOptions d;
      d.seed = uint64_t(100 + s);
      auto h = synth::makeTemplateHead(*tmpl, d);
      if (h)
        heads.push_back(std::move(*h));
      else
        std::fprintf(stderr, "template seed %d: %s\n", s, h.error().toString().c_str());
    }
  } else {
    std::fprintf(stderr, "template head not available (%s); template renders skipped\n",
                 tmpl ? "no 68 iBUG annotations" : tmpl.error().toString().c_str());
    n_template = 0;
  }
  if (!ict_dir.empty() && std::filesystem::exists(ict_dir) && n_ict > 0) {
    auto model = synth::loadIctModel(ict_dir, 30);
    if (!model) {
      std::fprintf(stderr, "ICT: %s\n", model.error().toString().c_str());
      return 1;
    }
    for (int s = 0; s < n_ict; ++s) {
      synth::IctOptions io;
      io.seed = uint64_t(200 + s);
      auto h = synth::makeIctHead(*model, io);
      if (h)
        heads.push_back(std::move(*h));
      else
        std::fprintf(stderr, "ict seed %d: %s\n", s, h.error().toString().c_str());
    }
  } else {
    std::fprintf(stderr, "no ICT-FaceKit directory; ICT renders skipped\n");
    n_ict = 0;
  }
  if (heads.empty()) {
    std::fprintf(stderr, "no heads to render\n");
    return 1;
  }

  std::map<std::string, std::vector<float>> per_id;
  std::vector<float> errs_outline, errs_all, errs_side, ious, ms, seg_ms;
  std::map<std::string, int> failures;
  int photos = 0, facing_wrong = 0;
  for (size_t h = 0; h < heads.size(); ++h) {
    for (int variant = 0; variant < 4; ++variant) {
      synth::PhotoOptions po;
      po.width = width;
      po.height = height;
      po.yaw_deg = 90;
      po.pitch_deg = pitch_deg;
      po.seed = uint64_t(1000 + 10 * h + variant);
      po.background = variant % 2 ? synth::Background::kCluttered : synth::Background::kPlain;
      po.hair_strands = variant >= 2 ? 40 : 0;
      auto photo = synth::renderPhoto(heads[h], po);
      if (!photo) {
        std::fprintf(stderr, "render: %s\n", photo.error().toString().c_str());
        continue;
      }
      // Mirror every other photo: the detector must find the facing direction itself.
      const bool mirror = (h + size_t(variant)) % 2 == 1;
      Image img = photo->image;
      Raster<uint8_t> gt_mask = photo->mask;
      Landmarks2D gt = photo->landmarks;
      float head_height = photo->head_height_px;
      if (resample_height > 0 && resample_height != img.height) {
        const double f = double(resample_height) / img.height;
        const cv::Size size(int(std::lround(img.width * f)), resample_height);
        cv::Mat src(img.height, img.width, CV_8UC3, img.pixels.data()), dst;
        cv::resize(src, dst, size, 0, 0, f < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
        Image small(size.width, size.height, 3);
        std::memcpy(small.pixels.data(), dst.data, small.pixels.size());
        cv::Mat msrc(gt_mask.height, gt_mask.width, CV_8U, gt_mask.data.data()), mdst;
        cv::resize(msrc, mdst, size, 0, 0, cv::INTER_LINEAR);
        Raster<uint8_t> small_mask(size.width, size.height, 0);
        for (int y = 0; y < size.height; ++y)
          for (int x = 0; x < size.width; ++x)
            small_mask.at(x, y) = mdst.at<uint8_t>(y, x) >= 128 ? 255 : 0;
        // Pixel centres: x' + 0.5 = f (x + 0.5).
        for (Landmark2D& l : gt)
          l.position = (float(f) * (l.position + Vec2f(0.5f, 0.5f))) - Vec2f(0.5f, 0.5f);
        img = std::move(small);
        gt_mask = std::move(small_mask);
        head_height *= float(f);
      }
      if (nod_deg != 0) {
        const cv::Point2f c(0.5f * float(img.width), 0.5f * float(img.height));
        const cv::Mat R = cv::getRotationMatrix2D(c, nod_deg, 1.0);
        cv::Mat src(img.height, img.width, CV_8UC3, img.pixels.data()), dst;
        cv::warpAffine(src, dst, R, src.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
        std::memcpy(img.pixels.data(), dst.data, img.pixels.size());
        cv::Mat msrc(gt_mask.height, gt_mask.width, CV_8U, gt_mask.data.data()), mdst;
        cv::warpAffine(msrc, mdst, R, msrc.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
        for (int y = 0; y < img.height; ++y)
          for (int x = 0; x < img.width; ++x)
            gt_mask.at(x, y) = mdst.at<uint8_t>(y, x) >= 128 ? 255 : 0;
        for (Landmark2D& l : gt) {
          const double x = l.position.x() + 0.5, y = l.position.y() + 0.5;
          l.position = Vec2f(
              float(R.at<double>(0, 0) * x + R.at<double>(0, 1) * y + R.at<double>(0, 2) - 0.5),
              float(R.at<double>(1, 0) * x + R.at<double>(1, 1) * y + R.at<double>(1, 2) - 0.5));
        }
      }
      if (mirror) {
        for (int y = 0; y < img.height; ++y)
          for (int x = 0; x < img.width / 2; ++x) {
            std::swap_ranges(img.pixel(x, y), img.pixel(x, y) + 3, img.pixel(img.width - 1 - x, y));
            std::swap(gt_mask.at(x, y), gt_mask.at(img.width - 1 - x, y));
          }
        for (Landmark2D& l : gt) {
          l.position.x() = float(img.width) - l.position.x();
          // The visible side stays the person's left; a mirrored photo shows it as a right side.
          if (l.id == "fdp.8.3")
            l.id = "fdp.8.4";
          else if (l.id == "fdp.2.13")
            l.id = "fdp.2.14";
          else if (const auto n = ibugIndex(l.id))
            l.id = ibugId(ibugMirror(*n));
          else if (l.id.rfind("fdp.10.", 0) == 0) {
            const int k = std::atoi(l.id.c_str() + 7);
            if (k % 2 == 1) l.id = "fdp.10." + std::to_string(k + 1);
          }
        }
      }
      ++photos;
      if (!dump_dir.empty()) {
        std::filesystem::create_directories(dump_dir);
        cv::Mat src(img.height, img.width, CV_8UC3, img.pixels.data()), bgr;
        cv::cvtColor(src, bgr, cv::COLOR_RGB2BGR);
        cv::imwrite(
            dump_dir + "/raw_h" + std::to_string(h) + "_v" + std::to_string(variant) + ".png", bgr);
      }
      const auto t0 = std::chrono::steady_clock::now();
      auto res = detectProfile(img, popt);
      const auto t1 = std::chrono::steady_clock::now();
      ms.push_back(std::chrono::duration<float, std::milli>(t1 - t0).count());
      // segmentHead (the pipeline's front mask) on the same photo, unseeded.
      {
        const auto s0 = std::chrono::steady_clock::now();
        auto seg = segmentHead(img, popt, {});
        const auto s1 = std::chrono::steady_clock::now();
        if (seg) seg_ms.push_back(std::chrono::duration<float, std::milli>(s1 - s0).count());
      }
      if (!res) {
        failures[std::string(errorCodeName(res.code()))]++;
        std::fprintf(stderr, "head %zu variant %d: %s\n", h, variant,
                     res.error().toString().c_str());
        if (!dump_dir.empty()) {
          std::filesystem::create_directories(dump_dir);
          cv::Mat src(img.height, img.width, CV_8UC3, img.pixels.data()), overlay;
          cv::cvtColor(src, overlay, cv::COLOR_RGB2BGR);
          auto seg = segmentHead(img, ProfileOptions{}, {});
          for (int y = 0; seg && y < img.height; ++y)
            for (int x = 0; x < img.width; ++x)
              if ((seg->at(x, y) >= 128) != (gt_mask.at(x, y) >= 128))
                overlay.at<cv::Vec3b>(y, x) =
                    seg->at(x, y) >= 128 ? cv::Vec3b(255, 0, 255) : cv::Vec3b(255, 255, 0);
          cv::imwrite(
              dump_dir + "/fail_h" + std::to_string(h) + "_v" + std::to_string(variant) + ".png",
              overlay);
        }
        continue;
      }
      if (res->facing_left == mirror) {
        ++facing_wrong;
        std::fprintf(stderr, "head %zu variant %d: wrong facing\n", h, variant);
      }
      double inter = 0, uni = 0;
      for (size_t i = 0; i < gt_mask.data.size(); ++i) {
        const bool a = gt_mask.data[i] >= 128, b = res->mask.data[i] >= 128;
        inter += a && b;
        uni += a || b;
      }
      ious.push_back(uni > 0 ? float(inter / uni) : 0.0f);
      if (ious.back() < 0.95f)
        std::fprintf(stderr, "head %zu variant %d: silhouette IoU %.3f\n", h, variant, ious.back());
      cv::Mat overlay;
      if (!dump_dir.empty()) {
        std::filesystem::create_directories(dump_dir);
        cv::Mat src(img.height, img.width, CV_8UC3, img.pixels.data());
        cv::cvtColor(src, overlay, cv::COLOR_RGB2BGR);
        for (int y = 0; y < img.height; ++y)
          for (int x = 0; x < img.width; ++x)
            if ((res->mask.at(x, y) >= 128) != (gt_mask.at(x, y) >= 128))
              overlay.at<cv::Vec3b>(y, x) =
                  res->mask.at(x, y) >= 128 ? cv::Vec3b(255, 0, 255) : cv::Vec3b(255, 255, 0);
      }
      for (const Landmark2D& l : gt) {
        if (!evaluated(l.id) && !sidePoint(l.id)) continue;
        const Landmark2D* d = findLandmark(res->landmarks, l.id);
        if (!d) {
          failures["missing " + l.id]++;
          continue;
        }
        const float e = 100.0f * (d->position - l.position).norm() / head_height;
        if (!dump_dir.empty()) {
          // Signed error towards the face (+) and down (+), % of head height.
          const float s = mirror ? 1.0f : -1.0f;
          std::fprintf(stderr, "pt %zu %d %s %.2f %.2f %.2f %s %.2f %.2f\n", h, variant,
                       l.id.c_str(), 100.0f * s * (d->position.x() - l.position.x()) / head_height,
                       100.0f * (d->position.y() - l.position.y()) / head_height, e,
                       heads[h].source.c_str(), 100.0f * s * l.position.x() / head_height,
                       100.0f * l.position.y() / head_height);
          cv::circle(overlay, cv::Point(int(l.position.x()), int(l.position.y())), 2, {0, 255, 0},
                     cv::FILLED);
          cv::line(overlay, cv::Point(int(l.position.x()), int(l.position.y())),
                   cv::Point(int(d->position.x()), int(d->position.y())), {0, 0, 255}, 1);
        }
        per_id[l.id].push_back(e);
        if (sidePoint(l.id)) {
          errs_side.push_back(e);
          continue;
        }
        errs_all.push_back(e);
        if (outlinePoint(l.id)) errs_outline.push_back(e);
      }
      if (!dump_dir.empty())
        cv::imwrite(dump_dir + "/h" + std::to_string(h) + "_v" + std::to_string(variant) + ".png",
                    overlay);
    }
  }
  std::printf("%-20s %6s %8s %8s\n", "id", "n", "median%", "p90%");
  for (auto& [id, v] : per_id) {
    std::vector<float> s = v;
    std::sort(s.begin(), s.end());
    std::printf("%-20s %6zu %8.2f %8.2f\n", id.c_str(), v.size(), median(v),
                s[size_t(0.9 * double(s.size() - 1))]);
  }
  for (auto& [what, n] : failures) std::printf("failure %-28s %d\n", what.c_str(), n);
  std::printf(
      "{\"photos\": %d, \"template_heads\": %d, \"ict_heads\": %d, \"median_err_pct_head_height\": "
      "%.3f, "
      "\"median_err_pct_outline_points\": %.3f, \"median_err_pct_side_points\": %.3f, "
      "\"silhouette_iou\": %.4f, \"silhouette_iou_min\": "
      "%.4f, "
      "\"facing_errors\": %d, \"failed_photos\": %d, \"ms_per_photo\": %.1f, "
      "\"segment_head_ms\": %.1f, \"image_rows\": %d}\n",
      photos, n_template, n_ict, median(errs_all), median(errs_outline), median(errs_side),
      median(ious), ious.empty() ? 0.0f : *std::min_element(ious.begin(), ious.end()), facing_wrong,
      photos - int(ious.size()), median(ms), median(seg_ms),
      resample_height > 0 ? resample_height : height);
  return 0;
}

// photohead_plot_template: orthographic review plots of the template head with its
// annotations (OpenCV z-buffer splat with Lambert shading; no dependency on render/).
//
//   photohead_plot_template --dir <template dir> --view front|side|top|back [--out file.png]
//       [--annotations file.json] [--labels fdp|ibug|none] [--regions] [--outlines]
//       [--mark v1,v2,...] [--size 900] [--crop x0,y0,x1,y1 (model metres, view plane)]
// The side view looks from the person's right (-X), so the face points to the right.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "head/template_format.h"

namespace fs = std::filesystem;
using json = nlohmann::json;
using ph::Vec3f;

namespace {

struct View {
  Vec3f right, up, toward;  // toward the viewer
};

View makeView(const std::string& name) {
  if (name == "side") return {Vec3f(0, 0, 1), Vec3f(0, 1, 0), Vec3f(-1, 0, 0)};
  if (name == "left") return {Vec3f(0, 0, -1), Vec3f(0, 1, 0), Vec3f(1, 0, 0)};
  if (name == "top") return {Vec3f(1, 0, 0), Vec3f(0, 0, -1), Vec3f(0, 1, 0)};
  if (name == "back") return {Vec3f(-1, 0, 0), Vec3f(0, 1, 0), Vec3f(0, 0, -1)};
  if (name == "below") return {Vec3f(1, 0, 0), Vec3f(0, 0, 1), Vec3f(0, -1, 0)};
  return {Vec3f(1, 0, 0), Vec3f(0, 1, 0), Vec3f(0, 0, 1)};
}

std::vector<int> parseList(const std::string& s) {
  std::vector<int> out;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ','))
    if (!tok.empty()) out.push_back(std::stoi(tok));
  return out;
}

cv::Vec3b regionColour(size_t i) {
  static const cv::Vec3b c[] = {{60, 60, 230},   {60, 200, 60},   {230, 120, 40},  {40, 200, 230},
                                {200, 60, 200},  {230, 230, 40},  {120, 40, 160},  {40, 120, 230},
                                {160, 160, 160}, {20, 90, 20},    {90, 20, 20},    {20, 20, 120},
                                {200, 140, 255}, {255, 200, 140}, {140, 255, 200}, {0, 0, 0}};
  return c[i % 16];
}

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> a{{"--view", "front"}, {"--labels", "fdp"}, {"--size", "900"}};
  for (int i = 1; i < argc; ++i) {
    std::string k = argv[i];
    if (k == "--regions" || k == "--outlines")
      a[k] = "1";
    else if (i + 1 < argc)
      a[k] = argv[++i];
  }
  if (!a.count("--dir")) {
    std::fprintf(stderr, "usage: photohead_plot_template --dir DIR [--view V] [--out F] ...\n");
    return 2;
  }
  const fs::path dir = a["--dir"];
  auto mesh = ph::head_internal::readTemplateObj(dir / "head.obj");
  if (!mesh) {
    std::fprintf(stderr, "%s\n", mesh.error().toString().c_str());
    return 1;
  }
  json ann;
  const std::string ann_path =
      a.count("--annotations") ? a["--annotations"] : (dir / "annotations.json").string();
  if (std::ifstream in(ann_path); in) ann = json::parse(in);

  const View v = makeView(a["--view"]);
  const int size = std::stoi(a["--size"]);
  const auto P = mesh->positions();
  float x0 = 1e9f, x1 = -1e9f, y0 = 1e9f, y1 = -1e9f;
  for (const Vec3f& p : P) {
    x0 = std::min(x0, p.dot(v.right)), x1 = std::max(x1, p.dot(v.right));
    y0 = std::min(y0, p.dot(v.up)), y1 = std::max(y1, p.dot(v.up));
  }
  if (a.count("--crop")) {
    std::stringstream ss(a["--crop"]);
    char c;
    ss >> x0 >> c >> y0 >> c >> x1 >> c >> y1;
  }
  const float margin = 0.05f * std::max(x1 - x0, y1 - y0);
  x0 -= margin, x1 += margin, y0 -= margin, y1 += margin;
  const float scale = float(size) / std::max(x1 - x0, y1 - y0);
  const int W = int((x1 - x0) * scale), H = int((y1 - y0) * scale);
  auto project = [&](const Vec3f& p) {
    return cv::Point2f((p.dot(v.right) - x0) * scale, (y1 - p.dot(v.up)) * scale);
  };

  // Per-vertex colours: part colour, overridden by region colours.
  const auto tris = mesh->triangles();
  const auto parts = mesh->faceParts();
  std::vector<cv::Vec3b> vcol(P.size(), cv::Vec3b(120, 150, 205));
  for (size_t f = 0; f < tris.size(); ++f) {
    const std::string& part = mesh->partNames()[size_t(parts[f])];
    cv::Vec3b c = part == "mouth_cavity"      ? cv::Vec3b(90, 90, 200)
                  : part.rfind("eye", 0) == 0 ? cv::Vec3b(235, 235, 235)
                                              : cv::Vec3b(120, 150, 205);
    for (int k = 0; k < 3; ++k) vcol[size_t(tris[f][k])] = c;
  }
  std::vector<std::string> legend;
  if (a.count("--regions") && ann.contains("regions")) {
    size_t i = 0;
    for (auto it = ann["regions"].begin(); it != ann["regions"].end(); ++it, ++i) {
      for (int vi : it.value()) vcol[size_t(vi)] = regionColour(i);
      legend.push_back(it.key());
    }
  }
  for (int vi : parseList(a.count("--mark") ? a["--mark"] : ""))
    vcol[size_t(vi)] = cv::Vec3b(0, 0, 255);

  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat depth(H, W, CV_32F, cv::Scalar(-1e9f));
  const Vec3f light = (v.toward + 0.4f * v.up + 0.3f * v.right).normalized();
  for (size_t f = 0; f < tris.size(); ++f) {
    const Vec3f& A = P[size_t(tris[f][0])];
    const Vec3f& B = P[size_t(tris[f][1])];
    const Vec3f& C = P[size_t(tris[f][2])];
    const Vec3f n = (B - A).cross(C - A).normalized();
    const float shade = 0.25f + 0.75f * std::abs(n.dot(light));
    const cv::Point2f a2 = project(A), b2 = project(B), c2 = project(C);
    const float da = A.dot(v.toward), db = B.dot(v.toward), dc = C.dot(v.toward);
    const int minx = std::max(0, int(std::floor(std::min({a2.x, b2.x, c2.x}))));
    const int maxx = std::min(W - 1, int(std::ceil(std::max({a2.x, b2.x, c2.x}))));
    const int miny = std::max(0, int(std::floor(std::min({a2.y, b2.y, c2.y}))));
    const int maxy = std::min(H - 1, int(std::ceil(std::max({a2.y, b2.y, c2.y}))));
    const float area = (b2.x - a2.x) * (c2.y - a2.y) - (c2.x - a2.x) * (b2.y - a2.y);
    if (std::abs(area) < 1e-9f) continue;
    for (int y = miny; y <= maxy; ++y)
      for (int x = minx; x <= maxx; ++x) {
        const float px = float(x) + 0.5f, py = float(y) + 0.5f;
        const float w0 = ((b2.x - px) * (c2.y - py) - (c2.x - px) * (b2.y - py)) / area;
        const float w1 = ((c2.x - px) * (a2.y - py) - (a2.x - px) * (c2.y - py)) / area;
        const float w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const float d = w0 * da + w1 * db + w2 * dc;
        if (d <= depth.at<float>(y, x)) continue;
        depth.at<float>(y, x) = d;
        cv::Vec3f c = w0 * cv::Vec3f(vcol[size_t(tris[f][0])]) +
                      w1 * cv::Vec3f(vcol[size_t(tris[f][1])]) +
                      w2 * cv::Vec3f(vcol[size_t(tris[f][2])]);
        img.at<cv::Vec3b>(y, x) = cv::Vec3b(c * shade);
      }
  }

  auto pointPos = [&](const json& j) {
    Vec3f p = Vec3f::Zero();
    for (int k = 0; k < 3; ++k) {
      const int vi = j["vertices"][size_t(k)].get<int>();
      const float w =
          j.contains("weights") ? j["weights"][size_t(k)].get<float>() : (k == 0 ? 1.f : 0.f);
      if (vi >= 0) p += w * P[size_t(vi)];
    }
    return p;
  };
  if (a.count("--outlines")) {
    for (const char* key : {"front_outline", "profile_outline"})
      if (ann.contains(key))
        for (int vi : ann[key])
          cv::circle(img, project(P[size_t(vi)]), 2, cv::Scalar(0, 160, 0), -1);
  }
  const std::string labels = a["--labels"];
  if (labels != "none" && ann.contains(labels)) {
    for (const json& j : ann[labels]) {
      const Vec3f p = pointPos(j);
      const cv::Point2f q = project(p);
      // Points facing away from the viewer are drawn hollow.
      const bool hidden =
          p.dot(v.toward) <
          depth.at<float>(std::clamp(int(q.y), 0, H - 1), std::clamp(int(q.x), 0, W - 1)) - 0.003f;
      cv::circle(img, q, 4, cv::Scalar(0, 0, 220), hidden ? 1 : -1, cv::LINE_AA);
      std::string id = j["id"].get<std::string>();
      id = id.substr(id.find('.') + 1);
      cv::putText(img, id, q + cv::Point2f(5, -3), cv::FONT_HERSHEY_SIMPLEX, 0.33,
                  cv::Scalar(120, 0, 0), 1, cv::LINE_AA);
    }
  }
  for (size_t i = 0; i < legend.size(); ++i) {
    const cv::Vec3b c = regionColour(i);
    cv::putText(img, legend[i], cv::Point(8, 16 + 15 * int(i)), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(c[0], c[1], c[2]), 1, cv::LINE_AA);
  }
  const std::string out = a.count("--out") ? a["--out"] : "template_" + a["--view"] + ".png";
  cv::imwrite(out, img);
  std::printf("wrote %s (%dx%d)\n", out.c_str(), W, H);
  return 0;
}

// photohead_render_template: renders the installed template head (photohead_render) front and
// side with its FDP feature points, for review and for docs/template_front.png / _side.png.
//
//   photohead_render_template --out-front docs/template_front.png --out-side docs/template_side.png
//                             [--size 900] [--labels fdp|ibug|none]
// The side view looks from the person's right (-X); hollow circles are hidden points.
#include <cstdio>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/camera.h"
#include "head/template_head.h"
#include "render/renderer.h"

namespace {

int renderView(const ph::TemplateHead& head, float yaw, int size, const std::string& labels,
               const std::string& out) {
  // Frame the head: the skin's bounding box, 8% margin.
  const Eigen::AlignedBox3f box = head.mesh.bounds();
  const ph::Vec3f centre = box.center();
  const float extent = std::max(box.sizes().y(), std::max(box.sizes().x(), box.sizes().z()));
  const ph::Camera cam =
      ph::Camera::orbitOrthographic(yaw, 0, centre, size / (1.08f * extent), size, size);
  ph::RenderOptions opt;
  opt.supersample = 2;
  // Light from the camera's side (and a little above) so both views are evenly lit.
  opt.light.direction = (-cam.viewDirection() + ph::Vec3f(0, 0.35f, 0)).normalized();
  opt.background = ph::Vec3f(1, 1, 1);
  opt.part_materials.resize(head.mesh.partNames().size());
  for (size_t p = 0; p < head.mesh.partNames().size(); ++p) {
    const std::string& name = head.mesh.partNames()[p];
    opt.part_materials[p].texture =
        name.rfind("eye", 0) == 0 ? &head.eye_texture : &head.skin_texture;
  }
  auto r = ph::renderMesh(head.mesh, cam, opt);
  if (!r) {
    std::fprintf(stderr, "%s\n", r.error().toString().c_str());
    return 1;
  }
  cv::Mat img(r->color.height, r->color.width, CV_8UC3, r->color.pixels.data());
  cv::Mat bgr;
  cv::cvtColor(img, bgr, cv::COLOR_RGB2BGR);
  const auto& points = labels == "ibug" ? head.ibug : head.fdp;
  if (labels != "none")
    for (const ph::FeaturePoint& f : points) {
      const ph::Vec3f q = cam.project(f.point.position(head.mesh));
      const int x = int(q.x()), y = int(q.y());
      const bool inside = x >= 0 && y >= 0 && x < size && y < size;
      const bool hidden = !inside || q.z() > r->depth.at(x, y) + 0.002f;
      cv::circle(bgr, cv::Point2f(q.x(), q.y()), 3, cv::Scalar(0, 0, 220), hidden ? 1 : -1,
                 cv::LINE_AA);
      if (hidden) continue;  // label only the visible points to keep the plot readable
      std::string id = f.id.substr(f.id.find('.') + 1);
      cv::putText(bgr, id, cv::Point2f(q.x() + 4, q.y() - 3), cv::FONT_HERSHEY_SIMPLEX, 0.3,
                  cv::Scalar(110, 0, 0), 1, cv::LINE_AA);
    }
  cv::imwrite(out, bgr);
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> a{{"--size", "900"}, {"--labels", "fdp"}};
  for (int i = 1; i + 1 < argc; i += 2) a[argv[i]] = argv[i + 1];
  auto head = ph::loadTemplateHead();
  if (!head) {
    std::fprintf(stderr, "%s\n", head.error().toString().c_str());
    return 1;
  }
  const int size = std::stoi(a["--size"]);
  int rc = 0;
  if (a.count("--out-front")) rc |= renderView(*head, 0, size, a["--labels"], a["--out-front"]);
  if (a.count("--out-side")) rc |= renderView(*head, -90, size, a["--labels"], a["--out-side"]);
  return rc;
}

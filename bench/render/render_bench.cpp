// Times renderMesh on a sphere of about the template head's size and triangle count.
// Usage: render_bench [SIZE] [TRIANGLES_APPROX] [REPEATS] [SUPERSAMPLE] [textured|flat|visibility];
// prints one JSON line.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "render/renderer.h"
#include "tests/render/test_meshes.h"

int main(int argc, char** argv) {
  const int size = argc > 1 ? std::atoi(argv[1]) : 1024;
  const int tris = argc > 2 ? std::atoi(argv[2]) : 20000;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 10;
  const int k = argc > 4 ? std::atoi(argv[4]) : 1;
  const std::string mode = argc > 5 ? argv[5] : "textured";
  // 2 * segments * (rings - 1) triangles with segments = 2 * rings.
  const int rings = std::max(4, int(std::lround(std::sqrt(tris / 4.0))));
  const ph::Mesh sphere = ph::testing::makeSphere(0.12f, rings, 2 * rings);
  ph::Image tex(1024, 1024, 3, 128);
  ph::RenderOptions opt;
  if (mode == "textured") opt.default_material.texture = &tex;
  opt.shade = mode != "visibility";
  opt.supersample = k;
  // The head fills most of the frame, like the product's views.
  const ph::Camera cam =
      ph::Camera::orbitOrthographic(30, 10, ph::Vec3f::Zero(), size * 0.9f / 0.24f, size, size);
  // Wall time and this thread's CPU time: the machine is shared, CPU time is the stable figure.
  auto cpuMs = [] {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
  };
  std::vector<double> ms, cpu;
  ph::RenderResult result;  // reused, as a caller rendering many frames would
  for (int i = 0; i < repeats + 1; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpuMs();
    const ph::Status st = ph::renderMesh(sphere, cam, opt, &result);
    const double c1 = cpuMs();
    const auto t1 = std::chrono::steady_clock::now();
    if (!st.ok()) {
      std::fprintf(stderr, "%s\n", st.error().toString().c_str());
      return 1;
    }
    if (i > 0) {  // the first run allocates and warms caches
      ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      cpu.push_back(c1 - c0);
    }
  }
  std::sort(cpu.begin(), cpu.end());
  std::sort(ms.begin(), ms.end());
  std::printf(
      "{\"mode\": \"%s\", \"size\": %d, \"triangles\": %d, \"supersample\": %d, \"repeats\": %d, "
      "\"median_wall_ms\": %.2f, "
      "\"min_wall_ms\": %.2f, \"median_cpu_ms\": %.2f, \"min_cpu_ms\": %.2f}\n",
      mode.c_str(), size, sphere.numFaces(), k, repeats, ms[ms.size() / 2], ms.front(),
      cpu[cpu.size() / 2], cpu.front());
  return 0;
}

#include "texturing/texture_builder.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <set>

#include "core/bilinear.h"
#include "render/renderer.h"
#include "texturing/color.h"
#include "texturing/poisson.h"

namespace ph {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}
// CPU time of the calling thread: the honest single-thread cost on a shared machine.
double threadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

enum class PartKind : uint8_t { kSkin, kEye, kMouth, kTeeth, kTongue };

PartKind kindOf(const std::string& part) {
  if (part.rfind("eye", 0) == 0) return PartKind::kEye;
  if (part.rfind("teeth", 0) == 0) return PartKind::kTeeth;
  if (part == "tongue") return PartKind::kTongue;
  if (part.rfind("mouth", 0) == 0) return PartKind::kMouth;
  return PartKind::kSkin;
}

// Bilinear sample of an 8-bit RGB image at continuous pixel coordinates (pixel centres at +0.5),
// in gamma-encoded 0..1.
Vec3f sampleBilinear(const Image& img, float px, float py) {
  const BilinearTaps t = bilinearTaps(img.width, img.height, px, py);
  const uint8_t* p00 = img.pixel(t.x0, t.y0);
  const uint8_t* p10 = img.pixel(t.x1, t.y0);
  const uint8_t* p01 = img.pixel(t.x0, t.y1);
  const uint8_t* p11 = img.pixel(t.x1, t.y1);
  const int step = img.channels >= 3 ? 1 : 0;
  Vec3f c;
  for (int k = 0; k < 3; ++k) {
    const int i = k * step;
    c[k] = (t.w00 * p00[i] + t.w10 * p10[i] + t.w01 * p01[i] + t.w11 * p11[i]) * (1.0f / 255.0f);
  }
  return c;
}

Vec3f sampleUv(const Image& img, const Vec2f& uv) {
  const float u = uv.x() - std::floor(uv.x()), v = uv.y() - std::floor(uv.y());
  return sampleBilinear(img, u * img.width, (1.0f - v) * img.height);
}

// Offset inside the logarithm so black pixels have a finite log-colour.
constexpr float kLogEps = 0.02f;

// Round to nearest without a libm call (this runs for every texel channel).
uint8_t toByte(float v) { return uint8_t(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); }

// What one photo contributes: per-vertex camera-space positions and view cosines, plus the
// depth and triangle-id buffers of the fitted mesh seen from that camera.
struct View {
  const TexturePhoto* photo = nullptr;
  std::vector<Vec3f> cam;     // #V camera-space positions
  std::vector<float> cosine;  // #V cos(normal, direction to the camera)
  RenderResult render;
  bool pinhole = false;
  float inv_f = 1.0f;      // world units per visibility pixel at depth 1 (pinhole) or overall
  float vis_scale = 1.0f;  // visibility raster pixels per photo pixel
  Raster<uint8_t> mask;    // the photo's mask eroded by TextureBuilderOptions::mask_inset_px
};

// The mask eroded by a (2 inset + 1)-pixel square; off the image counts as off.
Raster<uint8_t> erodeMask(const Raster<uint8_t>& mask, int inset) {
  Raster<uint8_t> out(mask.width, mask.height, 0);
  const cv::Mat in(mask.height, mask.width, CV_8UC1, const_cast<uint8_t*>(mask.data.data()));
  cv::Mat dst(out.height, out.width, CV_8UC1, out.data.data());
  cv::erode(in, dst, cv::getStructuringElement(cv::MORPH_RECT, {2 * inset + 1, 2 * inset + 1}),
            {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  return out;
}

struct Sample {
  bool valid = false;
  bool behind_ear = false;  // hidden, and the occluder at that pixel is an ear face
  Vec3f color = Vec3f::Zero();
};

}  // namespace

Status TextureBuilderOptions::check() const {
  PH_RETURN_IF_ERROR(atlas.check());
  if (!(min_view_cos > 0.0f && min_view_cos < 1.0f))
    return makeError(ErrorCode::kInvalidArgument, "min_view_cos must be in (0, 1)");
  if (!(depth_tolerance >= 0.0f && depth_tolerance < 0.1f))
    return makeError(ErrorCode::kInvalidArgument, "depth_tolerance must be in [0, 0.1)");
  if (!(split_angle_deg > 5.0f && split_angle_deg < 85.0f))
    return makeError(ErrorCode::kInvalidArgument, "split_angle_deg must be in (5, 85)");
  if (visibility_px < 64 || visibility_px > 8192)
    return makeError(ErrorCode::kInvalidArgument, "visibility_px must be in 64..8192");
  if (mask_inset_px < 0 || mask_inset_px > 16)
    return makeError(ErrorCode::kInvalidArgument, "mask_inset_px must be in 0..16");
  if (solve_cell_px < 0 || solve_cell_px > atlas.size / 16)
    return makeError(ErrorCode::kInvalidArgument, "solve_cell_px must be in 0..size/16");
  return {};
}

struct TextureBuilder::Impl {
  TextureBuilderOptions options;
  const TemplateHead* head = nullptr;  // for the eye texture
  Atlas atlas;
  TexelMap texels;
  int nv = 0, nf = 0;
  std::vector<Vec3i> tris;
  std::vector<Vec2f> template_uvs;   // #F*3 source UVs (eye texture lookup)
  std::vector<PartKind> face_kind;   // #F
  std::vector<uint8_t> side_region;  // #F
  std::vector<uint8_t> ear_face;     // #F
  std::vector<float> face_x;         // #F template centroid x (which side of the midline)
  std::vector<int> symmetry;         // #V
  std::vector<float> mouth_depth;    // #V 0 at the lips .. 1 deepest, for the procedural mouth
  // Coarse grid: cells of cell x cell texels; label = island, links across UV seams.
  int cell = 1, cw = 0, ch = 0;
  GridGraph graph;
  // Coarse cell of texel i (row-major), -1 for texels off the mesh.
  int texelCell(size_t i) const {
    if (texels.face.data[i] < 0) return -1;
    const int x = int(i % size_t(texels.width)), y = int(i / size_t(texels.width));
    return (y / cell) * cw + x / cell;
  }
};

TextureBuilder::TextureBuilder() : impl_(std::make_unique<Impl>()) {}
TextureBuilder::TextureBuilder(TextureBuilder&&) noexcept = default;
TextureBuilder& TextureBuilder::operator=(TextureBuilder&&) noexcept = default;
TextureBuilder::~TextureBuilder() = default;
const Atlas& TextureBuilder::atlas() const { return impl_->atlas; }
const TexelMap& TextureBuilder::texels() const { return impl_->texels; }
const std::vector<uint8_t>& TextureBuilder::sideRegion() const { return impl_->side_region; }
const std::vector<uint8_t>& TextureBuilder::earFaces() const { return impl_->ear_face; }

Expected<TextureBuilder> TextureBuilder::create(const TemplateHead& head,
                                                const TextureBuilderOptions& options) {
  PH_RETURN_IF_ERROR(options.check());
  const Mesh& mesh = head.mesh;
  auto atlas = buildAtlas(mesh, options.atlas);
  if (!atlas) return atlas.error();
  TextureBuilder b;
  Impl& m = *b.impl_;
  m.options = options;
  m.head = &head;
  m.atlas = std::move(*atlas);
  m.nv = mesh.numVertices();
  m.nf = mesh.numFaces();
  m.tris.assign(mesh.triangles().begin(), mesh.triangles().end());
  m.template_uvs.assign(mesh.cornerUvs().begin(), mesh.cornerUvs().end());
  const int n = options.atlas.size;
  m.texels = rasterizeUv(m.atlas.corner_uvs, n, n, options.atlas.gutter() / 2);
  const auto pos = mesh.positions();

  m.face_kind.resize(m.nf);
  for (int f = 0; f < m.nf; ++f) m.face_kind[f] = kindOf(mesh.partNames()[mesh.faceParts()[f]]);

  // Symmetry: the template's map, or nearest mirrored vertex when it has none.
  if (int(head.symmetry.size()) == m.nv) {
    m.symmetry = head.symmetry;
  } else {
    m.symmetry.resize(m.nv);
    for (int v = 0; v < m.nv; ++v) {
      const Vec3f q(-pos[v].x(), pos[v].y(), pos[v].z());
      float best = INFINITY;
      for (int u = 0; u < m.nv; ++u) {
        const float d = (pos[u] - q).squaredNorm();
        if (d < best) best = d, m.symmetry[v] = u;
      }
    }
  }

  auto regionMask = [&](std::initializer_list<const char*> names) {
    std::vector<uint8_t> mask(m.nv, 0);
    for (const char* name : names) {
      auto it = head.regions.find(name);
      if (it == head.regions.end()) continue;
      for (int v : it->second) mask[v] = 1;
    }
    return mask;
  };
  const auto ear_v = regionMask({"ear_l", "ear_r"});
  const auto front_v =
      regionMask({"nose", "lips_upper", "lips_lower", "eyelid_upper_l", "eyelid_lower_l",
                  "eyelid_upper_r", "eyelid_lower_r", "brow_l", "brow_r", "eye_l", "eye_r"});

  // Partition by the azimuth of the surface point about the head's vertical axis (through
  // the centre of the skin's bounding box), not by normals: the seam then runs as a smooth
  // line down the cheeks, like the paper's boundary, instead of following nostrils, eyelids
  // and the mouth opening whose normals turn every way.
  Eigen::AlignedBox3f skin_box;
  for (int f = 0; f < m.nf; ++f)
    if (m.face_kind[f] == PartKind::kSkin)
      for (int k = 0; k < 3; ++k) skin_box.extend(pos[m.tris[f][k]]);
  const Vec3f axis = skin_box.center();
  const float split = options.split_angle_deg * float(M_PI) / 180.0f;
  std::vector<uint8_t> side_v(m.nv, 1);
  for (int v = 0; v < m.nv; ++v) {
    const float azimuth = std::atan2(pos[v].x() - axis.x(), pos[v].z() - axis.z());
    const bool front = std::abs(azimuth) < split;
    side_v[v] = ear_v[v] ? 1 : (front_v[v] || front) ? 0 : 1;
  }
  m.side_region.assign(m.nf, 0);
  m.ear_face.assign(m.nf, 0);
  m.face_x.assign(m.nf, 0.0f);
  for (int f = 0; f < m.nf; ++f) {
    const Vec3i& t = m.tris[f];
    m.side_region[f] = side_v[t[0]] + side_v[t[1]] + side_v[t[2]] >= 2;
    m.ear_face[f] = ear_v[t[0]] + ear_v[t[1]] + ear_v[t[2]] >= 2;
    m.face_x[f] = (pos[t[0]].x() + pos[t[1]].x() + pos[t[2]].x()) / 3.0f;
  }
  // Face adjacency, for smoothing the partition and for the seam links below.
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  for (int f = 0; f < m.nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = m.tris[f][k], c = m.tris[f][(k + 1) % 3];
      edge_faces[{std::min(a, c), std::max(a, c)}].push_back(f);
    }
  for (int pass = 0; pass < 3; ++pass) {
    std::vector<int> votes(m.nf, 0), count(m.nf, 0);
    for (const auto& [e, fs] : edge_faces)
      for (int f : fs)
        for (int g : fs)
          if (f != g) ++count[f], votes[f] += m.side_region[g];
    for (int f = 0; f < m.nf; ++f)
      if (m.face_kind[f] == PartKind::kSkin && count[f] >= 2 && !m.ear_face[f]) {
        if (m.side_region[f] && votes[f] * 3 <= count[f])
          m.side_region[f] = 0;
        else if (!m.side_region[f] && votes[f] * 3 >= 2 * count[f])
          m.side_region[f] = 1;
      }
  }

  // Procedural mouth: depth behind the most frontal mouth vertex.
  m.mouth_depth.assign(m.nv, 0.0f);
  {
    float zmax = -INFINITY, zmin = INFINITY;
    for (int f = 0; f < m.nf; ++f)
      if (m.face_kind[f] != PartKind::kSkin && m.face_kind[f] != PartKind::kEye)
        for (int k = 0; k < 3; ++k) {
          zmax = std::max(zmax, pos[m.tris[f][k]].z());
          zmin = std::min(zmin, pos[m.tris[f][k]].z());
        }
    if (zmax > zmin)
      for (int v = 0; v < m.nv; ++v)
        m.mouth_depth[v] = std::clamp((zmax - pos[v].z()) / (zmax - zmin), 0.0f, 1.0f);
  }

  // Coarse grid. A cell belongs to the island most of its texels belong to.
  m.cell = options.cellPx();
  m.cw = (n + m.cell - 1) / m.cell;
  m.ch = m.cw;
  m.graph.width = m.cw;
  m.graph.height = m.ch;
  m.graph.label.assign(size_t(m.cw) * m.ch, -1);
  {
    // Majority island per cell; a cell holds few islands, so a short list beats a map.
    std::vector<std::pair<int, int>> votes;  // (island, count)
    for (int cy = 0; cy < m.ch; ++cy)
      for (int cx = 0; cx < m.cw; ++cx) {
        votes.clear();
        for (int y = cy * m.cell; y < std::min(n, (cy + 1) * m.cell); ++y)
          for (int x = cx * m.cell; x < std::min(n, (cx + 1) * m.cell); ++x) {
            const int f = m.texels.face.at(x, y);
            if (f < 0) continue;
            const int island = m.atlas.face_island[f];
            auto it = std::find_if(votes.begin(), votes.end(),
                                   [&](const auto& v) { return v.first == island; });
            if (it == votes.end())
              votes.emplace_back(island, 1);
            else
              ++it->second;
          }
        int best = 0;
        for (const auto& [island, count] : votes)
          if (count > best || (count == best && island < m.graph.label[size_t(cy) * m.cw + cx]))
            best = count, m.graph.label[size_t(cy) * m.cw + cx] = island;
      }
  }
  // UV seams: points along every edge whose two faces map it to different places in the atlas
  // link the cells they fall in, so the solves treat both sides as neighbours.
  std::set<std::pair<int32_t, int32_t>> links;
  auto cornerUv = [&](int f, int v) -> Vec2f {
    for (int k = 0; k < 3; ++k)
      if (m.tris[f][k] == v) return m.atlas.corner_uvs[3 * f + k];
    return Vec2f::Zero();
  };
  auto cellOf = [&](const Vec2f& uv) {
    const Vec2f t = uvToTexel(uv, n, n);
    const int x = std::clamp(int(t.x()), 0, n - 1) / m.cell,
              y = std::clamp(int(t.y()), 0, n - 1) / m.cell;
    return y * m.cw + x;
  };
  for (const auto& [e, fs] : edge_faces)
    for (size_t i = 0; i < fs.size(); ++i)
      for (size_t j = i + 1; j < fs.size(); ++j) {
        const Vec2f a0 = cornerUv(fs[i], e.first), a1 = cornerUv(fs[i], e.second);
        const Vec2f b0 = cornerUv(fs[j], e.first), b1 = cornerUv(fs[j], e.second);
        if ((a0 - b0).norm() + (a1 - b1).norm() < 1e-6f) continue;
        const float len = std::max((a1 - a0).norm(), (b1 - b0).norm()) * n / m.cell;
        const int steps = std::max(1, int(std::ceil(len * 2)));
        for (int s = 0; s <= steps; ++s) {
          const float t = float(s) / steps;
          const int ca = cellOf(a0 + t * (a1 - a0)), cb = cellOf(b0 + t * (b1 - b0));
          if (ca != cb && m.graph.label[ca] >= 0 && m.graph.label[cb] >= 0)
            links.insert({std::min(ca, cb), std::max(ca, cb)});
        }
      }
  m.graph.links.assign(links.begin(), links.end());
  m.graph.buildLinkIndex();
  return b;
}

namespace {

View prepareView(const Mesh& mesh, const std::vector<Vec3f>& normals, const TexturePhoto& photo,
                 int visibility_px, Status* status) {
  View v;
  v.photo = &photo;
  const Camera& cam = photo.camera;
  v.pinhole = cam.projection == Projection::kPinhole;
  // Depth is smooth except at occlusion edges: a coarser raster than the photo is enough and
  // keeps multi-megapixel photos cheap.
  v.vis_scale = std::min(1.0f, float(visibility_px) / float(std::max(cam.width, cam.height)));
  Camera vis = cam;
  vis.fx *= v.vis_scale, vis.fy *= v.vis_scale, vis.cx *= v.vis_scale, vis.cy *= v.vis_scale;
  vis.width = std::max(1, int(std::lround(cam.width * v.vis_scale)));
  vis.height = std::max(1, int(std::lround(cam.height * v.vis_scale)));
  v.inv_f = 1.0f / std::min(vis.fx, vis.fy);
  const auto pos = mesh.positions();
  v.cam.resize(pos.size());
  v.cosine.resize(pos.size());
  const Vec3f eye = cam.position(), forward = cam.viewDirection();
  for (size_t i = 0; i < pos.size(); ++i) {
    v.cam[i] = cam.toCamera(pos[i]);
    const Vec3f to_cam = v.pinhole ? Vec3f((eye - pos[i]).normalized()) : Vec3f(-forward);
    v.cosine[i] = normals[i].dot(to_cam);
  }
  RenderOptions ro;
  ro.shade = false;
  auto r = renderMesh(mesh, vis, ro);
  if (!r) {
    *status = r.error();
    return v;
  }
  v.render = std::move(*r);
  return v;
}

// Projects a surface point given by three vertices and weights into a view.
Sample sampleView(const View& v, const int* verts, const Vec3f& w, float tolerance,
                  const std::vector<uint8_t>& ear_face, float min_cos) {
  Sample s;
  const float cosine =
      w[0] * v.cosine[verts[0]] + w[1] * v.cosine[verts[1]] + w[2] * v.cosine[verts[2]];
  if (cosine < min_cos) return s;
  const Vec3f c = w[0] * v.cam[verts[0]] + w[1] * v.cam[verts[1]] + w[2] * v.cam[verts[2]];
  const Camera& cam = v.photo->camera;
  float px, py;
  if (v.pinhole) {
    if (c.z() <= 1e-6f) return s;
    px = cam.fx * c.x() / c.z() + cam.cx;
    py = cam.fy * c.y() / c.z() + cam.cy;
  } else {
    px = cam.fx * c.x() + cam.cx;
    py = cam.fy * c.y() + cam.cy;
  }
  const int ix = int(std::floor(px)), iy = int(std::floor(py));
  if (ix < 0 || iy < 0 || ix >= cam.width || iy >= cam.height) return s;
  const int vx = std::min(int(px * v.vis_scale), v.render.depth.width - 1);
  const int vy = std::min(int(py * v.vis_scale), v.render.depth.height - 1);
  // Depth slack grows with obliquity: one pixel of footprint on a tilted surface spans
  // pixel * tan(angle) in depth.
  const float pixel = v.inv_f * (v.pinhole ? c.z() : 1.0f);
  const float tan_angle = std::sqrt(std::max(0.0f, 1.0f - cosine * cosine)) / cosine;
  const float slack = tolerance + 1.5f * pixel * tan_angle;
  const float depth = v.render.depth.at(vx, vy);
  if (c.z() > depth + slack) {
    const int occluder = v.render.triangle_id.at(vx, vy);
    s.behind_ear = occluder >= 0 && ear_face[occluder];
    return s;
  }
  if (v.photo->mask && v.mask.at(ix, iy) == 0) return s;
  s.valid = true;
  s.color = sampleBilinear(*v.photo->image, px, py);
  return s;
}

Status checkPhoto(const TexturePhoto& p, const char* name) {
  if (!p.image || p.image->empty() || p.image->channels < 3)
    return makeError(ErrorCode::kInvalidArgument,
                     std::string(name) + " photo must be an RGB image");
  if (p.camera.width != p.image->width || p.camera.height != p.image->height)
    return makeError(ErrorCode::kInvalidArgument,
                     std::string(name) + " camera size differs from its image size");
  if (p.mask && (p.mask->width != p.image->width || p.mask->height != p.image->height))
    return makeError(ErrorCode::kInvalidArgument,
                     std::string(name) + " mask size differs from its image");
  return {};
}

// Luminance of gamma-encoded RGB, good enough for a shading fit.
float luma(const Vec3f& c) { return 0.2126f * c.x() + 0.7152f * c.y() + 0.0722f * c.z(); }

}  // namespace

Expected<TextureResult> TextureBuilder::build(const Mesh& fitted, const TexturePhoto& front,
                                              const TexturePhoto& profile) const {
  const Impl& m = *impl_;
  const auto t_start = Clock::now();
  const double cpu_start = threadCpuMs();
  if (fitted.numVertices() != m.nv || fitted.numFaces() != m.nf)
    return makeError(ErrorCode::kInvalidMesh,
                     "texture: the mesh does not have the template's topology");
  PH_RETURN_IF_ERROR(checkPhoto(front, "front"));
  PH_RETURN_IF_ERROR(checkPhoto(profile, "profile"));
  const int n = m.options.atlas.size;
  const size_t nt = size_t(n) * n;
  TextureResult result;
  TextureStats& st = result.stats;
  st.atlas_fill = m.atlas.fill;
  result.corner_uvs = m.atlas.corner_uvs;
  result.texture = Image(n, n, 3, 0);
  result.source = Raster<uint8_t>(n, n, uint8_t(TexelSource::kNone));

  // Visibility: depth and triangle ids of the fitted mesh in both cameras.
  double cpu_t = threadCpuMs();
  const std::vector<Vec3f> normals = fitted.vertexNormals();
  Status status;
  View vf = prepareView(fitted, normals, front, m.options.visibility_px, &status);
  PH_RETURN_IF_ERROR(status);
  View vs = prepareView(fitted, normals, profile, m.options.visibility_px, &status);
  PH_RETURN_IF_ERROR(status);
  for (View* v : {&vf, &vs})
    if (v->photo->mask) v->mask = erodeMask(*v->photo->mask, m.options.mask_inset_px);
  st.ms_visibility = threadCpuMs() - cpu_t;

  // Which side of the head the profile shows (+1: the person's left, +X).
  const Vec3f centre = fitted.bounds().center();
  const float profile_side =
      (profile.camera.projection == Projection::kPinhole ? (profile.camera.position() - centre).x()
                                                         : -profile.camera.viewDirection().x()) >= 0
          ? 1.0f
          : -1.0f;

  // Projection and composition straight into the 8-bit texture: at 2048^2 a float working copy
  // would cost more in page faults than the whole projection.
  cpu_t = threadCpuMs();
  uint8_t* tex = result.texture.pixels.data();
  auto load = [&](size_t i) -> Vec3f {
    return Vec3f(tex[3 * i], tex[3 * i + 1], tex[3 * i + 2]) * (1.0f / 255.0f);
  };
  auto store = [&](size_t i, const Vec3f& c) {
    for (int k = 0; k < 3; ++k) tex[3 * i + k] = toByte(c[k]);
  };
  // Seam data per coarse cell: sum of front - profile over front texels both photos see.
  const int cw = m.cw, cells = cw * m.ch;
  std::vector<float> corr(size_t(cells) * 3, 0.0f);
  std::vector<float> corr_count(cells, 0.0f);
  const float tol = m.options.depth_tolerance;
  const float min_cos = m.options.min_view_cos;
  // Optional de-lighting, fitted before the main pass so that every later stage (seam
  // statistics included) sees de-lit colours: per photo, luma ~ a + b . n over a subsample of
  // the texels it textures.
  std::vector<std::pair<Vec3f, float>> shade_samples[2];
  Eigen::Vector4d coef[2] = {Eigen::Vector4d(1, 0, 0, 0), Eigen::Vector4d(1, 0, 0, 0)};
  float gain_mean[2] = {1, 1};
  if (m.options.delight) {
    for (int y = 0; y < n; y += 2)
      for (int x = 0; x < n; x += 2) {
        const int f = m.texels.face.at(x, y);
        if (f < 0 || m.face_kind[f] != PartKind::kSkin) continue;
        const Vec3f w = m.texels.barycentric(x, y);
        const Vec3i& tri = m.tris[f];
        if (!m.side_region[f]) {
          const Sample sf = sampleView(vf, tri.data(), w, tol, m.ear_face, min_cos);
          if (sf.valid)
            shade_samples[0].push_back(
                {w[0] * normals[tri[0]] + w[1] * normals[tri[1]] + w[2] * normals[tri[2]],
                 luma(sf.color)});
        } else {
          int sv[3] = {tri[0], tri[1], tri[2]};
          if (m.face_x[f] * profile_side < 0.0f)
            for (int k = 0; k < 3; ++k) sv[k] = m.symmetry[sv[k]];
          const Sample ss = sampleView(vs, sv, w, tol, m.ear_face, min_cos);
          // Normal as the profile camera saw it (mirrored side: the mirror normal).
          if (ss.valid)
            shade_samples[1].push_back(
                {w[0] * normals[sv[0]] + w[1] * normals[sv[1]] + w[2] * normals[sv[2]],
                 luma(ss.color)});
        }
      }
    for (int p = 0; p < 2; ++p) {
      coef[p] = Eigen::Vector4d(1, 0, 0, 0);
      // Iteratively reweighted: texels far from the fit (hair, brows, lips: other albedos)
      // drop out, so the fit follows the skin's shading only.
      for (int iter = 0; iter < 4; ++iter) {
        Eigen::Matrix4d ata = Eigen::Matrix4d::Zero();
        Eigen::Vector4d atb = Eigen::Vector4d::Zero();
        for (const auto& [nn, l] : shade_samples[p]) {
          const Eigen::Vector4d a(1, nn.x(), nn.y(), nn.z());
          if (iter > 0) {
            const double pred = coef[p].dot(a);
            if (pred <= 1e-3 || std::abs(l / pred - 1.0) > (iter == 1 ? 0.35 : 0.2)) continue;
          }
          ata += a * a.transpose();
          atb += a * double(l);
        }
        if (ata(0, 0) < 100) break;
        coef[p] = ata.ldlt().solve(atb);
      }
      const double a = coef[p][0];
      const float strength = a > 1e-6 ? float(coef[p].tail<3>().norm() / a) : 0.0f;
      (p == 0 ? st.delight_front_strength : st.delight_profile_strength) = strength;
      // Reference: the mean fitted shading over the samples, so the overall exposure stays.
      double mean_shading = 0.0;
      for (const auto& [nn, l] : shade_samples[p])
        mean_shading += coef[p][0] + coef[p].tail<3>().dot(nn.cast<double>());
      gain_mean[p] =
          shade_samples[p].empty() ? 1.0f : float(mean_shading / shade_samples[p].size());
    }
  }
  auto delightGain = [&](int p, const Vec3f& nn) {
    const double shading = coef[p][0] + coef[p].tail<3>().dot(nn.cast<double>());
    return std::clamp(float(gain_mean[p] / std::max(shading, 1e-3)), 0.67f, 1.5f);
  };

  int counted = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const int f = m.texels.face.at(x, y);
      if (f < 0) continue;
      const size_t i = size_t(y) * n + x;
      ++counted;
      const Vec3f w = m.texels.barycentric(x, y);
      const Vec3i& tri = m.tris[f];
      const PartKind kind = m.face_kind[f];
      if (kind != PartKind::kSkin) {
        Vec3f c;
        if (kind == PartKind::kEye && !m.head->eye_texture.empty()) {
          const Vec2f* uv = &m.template_uvs[3 * f];
          c = sampleUv(m.head->eye_texture, w[0] * uv[0] + w[1] * uv[1] + w[2] * uv[2]);
        } else if (kind == PartKind::kTeeth) {
          c = Vec3f(0.88f, 0.85f, 0.76f);
        } else if (kind == PartKind::kTongue) {
          c = Vec3f(0.72f, 0.36f, 0.38f);
        } else if (kind == PartKind::kEye) {
          c = Vec3f(0.9f, 0.9f, 0.88f);
        } else {  // mouth cavity: lip-coloured at the opening, dark at the back
          const float d = w[0] * m.mouth_depth[tri[0]] + w[1] * m.mouth_depth[tri[1]] +
                          w[2] * m.mouth_depth[tri[2]];
          const float s = std::clamp(d * 2.5f, 0.0f, 1.0f);
          c = (1 - s) * Vec3f(0.55f, 0.27f, 0.27f) + s * Vec3f(0.14f, 0.04f, 0.05f);
        }
        store(i, c);
        result.source.data[i] = uint8_t(TexelSource::kStock);
        continue;
      }
      // The profile sees one side; the other side borrows its mirror image.
      const bool mirrored = m.face_x[f] * profile_side < 0.0f;
      int sv[3] = {tri[0], tri[1], tri[2]};
      if (mirrored)
        for (int k = 0; k < 3; ++k) sv[k] = m.symmetry[sv[k]];
      const bool side = m.side_region[f];
      // Each texel samples its own region's photo; the other photo only when that fails, and
      // on every 4th front texel for the seam's front - profile statistics.
      Sample sf, ss;
      if (side) {
        ss = sampleView(vs, sv, w, tol, m.ear_face, min_cos);
        if (!ss.valid) sf = sampleView(vf, tri.data(), w, tol, m.ear_face, min_cos);
      } else {
        sf = sampleView(vf, tri.data(), w, tol, m.ear_face, min_cos);
        if (!sf.valid || ((x | y) & 1) == 0) ss = sampleView(vs, sv, w, tol, m.ear_face, min_cos);
      }
      if (m.options.delight) {
        if (sf.valid)
          sf.color *= delightGain(
              0, w[0] * normals[tri[0]] + w[1] * normals[tri[1]] + w[2] * normals[tri[2]]);
        if (ss.valid)
          ss.color *=
              delightGain(1, w[0] * normals[sv[0]] + w[1] * normals[sv[1]] + w[2] * normals[sv[2]]);
      }
      TexelSource src = TexelSource::kFilled;
      Vec3f c = Vec3f::Zero();
      if (!side && sf.valid) {
        src = TexelSource::kFront, c = sf.color;
        if (ss.valid) {
          const int cc = m.texelCell(i);
          for (int k = 0; k < 3; ++k)
            corr[3 * cc + k] += std::log(sf.color[k] + kLogEps) - std::log(ss.color[k] + kLogEps);
          corr_count[cc] += 1.0f;
        }
      } else if (side && ss.valid) {
        src = TexelSource::kSide, c = ss.color;
      } else if (sf.valid) {
        src = TexelSource::kFront, c = sf.color;
      } else if (ss.valid) {
        src = TexelSource::kSide, c = ss.color;
      } else if (ss.behind_ear && m.options.false_ear_fill) {
        src = TexelSource::kFalseEar;
      } else if (ss.behind_ear) {
        // Naive side projection, kept only to show what the false ear looks like.
        src = TexelSource::kSide;
        const int* vv = sv;
        const Vec3f cc = w[0] * vs.cam[vv[0]] + w[1] * vs.cam[vv[1]] + w[2] * vs.cam[vv[2]];
        const Camera& cam = profile.camera;
        const float px = vs.pinhole ? cam.fx * cc.x() / cc.z() + cam.cx : cam.fx * cc.x() + cam.cx;
        const float py = vs.pinhole ? cam.fy * cc.y() / cc.z() + cam.cy : cam.fy * cc.y() + cam.cy;
        c = sampleBilinear(*profile.image, px, py);
      }
      result.source.data[i] = uint8_t(src);
      if (src == TexelSource::kFront || src == TexelSource::kSide) store(i, c);
    }
  st.ms_projection = threadCpuMs() - cpu_t;

  // Texel pairs straddling the front/side boundary inside one island.
  std::vector<std::pair<int32_t, int32_t>> seam_pairs;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const size_t i = size_t(y) * n + x;
      const uint8_t a = result.source.data[i];
      if (a != uint8_t(TexelSource::kFront) && a != uint8_t(TexelSource::kSide)) continue;
      if (!m.texels.inside.data[i]) continue;
      for (const size_t j : {i + 1, i + size_t(n)}) {
        if ((j == i + 1 && x + 1 >= n) || j >= nt || !m.texels.inside.data[j]) continue;
        const uint8_t b = result.source.data[j];
        if (!((a == uint8_t(TexelSource::kFront) && b == uint8_t(TexelSource::kSide)) ||
              (a == uint8_t(TexelSource::kSide) && b == uint8_t(TexelSource::kFront))))
          continue;
        if (m.atlas.face_island[m.texels.face.data[i]] !=
            m.atlas.face_island[m.texels.face.data[j]])
          continue;
        seam_pairs.push_back({int32_t(i), int32_t(j)});
      }
    }
  auto seamDeltaE = [&]() {
    double sum = 0.0;
    for (const auto& [i, j] : seam_pairs) {
      sum += ciede2000(srgb8ToLab(tex + 3 * size_t(i)), srgb8ToLab(tex + 3 * size_t(j)));
    }
    return seam_pairs.empty() ? 0.0 : sum / double(seam_pairs.size());
  };
  st.seam_pairs = int(seam_pairs.size());
  st.seam_delta_e_before = seamDeltaE();

  // Coarse-grid helpers: cell averages, and bilinear read-back restricted to the texel's island.
  auto upsample = [&](const std::vector<float>& cell_value, const std::vector<uint8_t>& has, int x,
                      int y, int island, Vec3f* out) {
    const float gx = (x + 0.5f) / m.cell - 0.5f, gy = (y + 0.5f) / m.cell - 0.5f;
    const int x0 = int(std::floor(gx)), y0 = int(std::floor(gy));
    const float tx = gx - x0, ty = gy - y0;
    Vec3f sum = Vec3f::Zero();
    float wsum = 0.0f;
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        const int cx = x0 + dx, cy = y0 + dy;
        if (cx < 0 || cy < 0 || cx >= cw || cy >= m.ch) continue;
        const int c = cy * cw + cx;
        if (!has[c] || m.graph.label[c] != island) continue;
        const float wt = (dx ? tx : 1 - tx) * (dy ? ty : 1 - ty) + 1e-4f;
        sum += wt * Vec3f(cell_value[3 * c], cell_value[3 * c + 1], cell_value[3 * c + 2]);
        wsum += wt;
      }
    if (wsum <= 0.0f) {  // no same-island cell among the four: take this texel's own cell
      const int c = (y / m.cell) * cw + x / m.cell;
      if (!has[c]) return false;
      *out = Vec3f(cell_value[3 * c], cell_value[3 * c + 1], cell_value[3 * c + 2]);
      return true;
    }
    *out = sum / wsum;
    return true;
  };

  // Seam: the correction field c is harmonic on the texture domain and equals
  // log(front) - log(profile) where both photos see the front region. Profile texels are
  // multiplied by exp(c): light differences are gains, so hair and skin get the same relative
  // correction. Where the photos agree c = 0; at the seam it removes the colour step, and it
  // is smooth inside the side region (Neumann at chart borders, continuous across UV seams
  // through the links). Solving for log-colour with the front fixed is the gradient-domain
  // blend whose guidance field is the profile's own gradient.
  cpu_t = threadCpuMs();
  if (m.options.seam_blend) {
    const std::vector<float>& count = corr_count;
    std::vector<uint8_t> fixed(cells, 0), has(cells, 0);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double mean_n = 0;
    for (int c = 0; c < cells; ++c) {
      if (m.graph.label[c] < 0) continue;
      has[c] = 1;
      if (count[c] >= 1.0f) {
        fixed[c] = 1;
        for (int k = 0; k < 3; ++k) corr[3 * c + k] /= count[c];
        mean += Eigen::Vector3d(corr[3 * c], corr[3 * c + 1], corr[3 * c + 2]) * count[c];
        mean_n += count[c];
      }
    }
    if (mean_n > 0) mean /= mean_n;
    // Components the front never reaches get the average offset.
    for (int c = 0; c < cells; ++c)
      if (has[c] && !fixed[c])
        for (int k = 0; k < 3; ++k) corr[3 * c + k] = float(mean[k]);
    auto solved = solvePoisson(m.graph, fixed, 3, corr);
    if (!solved) return solved.error();
    // Gains per cell; interpolating them instead of c saves an exp per texel (c is smooth).
    for (float& v : corr) v = std::exp(v);
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const size_t i = size_t(y) * n + x;
        if (result.source.data[i] != uint8_t(TexelSource::kSide)) continue;
        Vec3f gain;
        if (!upsample(corr, has, x, y, m.atlas.face_island[m.texels.face.data[i]], &gain)) continue;
        store(i,
              (load(i) + Vec3f::Constant(kLogEps)).cwiseProduct(gain) - Vec3f::Constant(kLogEps));
      }
  }
  st.seam_delta_e_after = seamDeltaE();
  st.ms_seam = threadCpuMs() - cpu_t;

  // Fill: a membrane (Laplace) interpolation on the coarse grid from every cell with enough
  // photo texels; texels no photo saw, and those behind the ear, read it back.
  cpu_t = threadCpuMs();
  {
    std::vector<float> value(size_t(cells) * 3, 0.0f), count(cells, 0.0f), total(cells, 0.0f);
    for (size_t i = 0; i < nt; ++i) {
      const int c = m.texelCell(i);
      if (c < 0) continue;
      total[c] += 1.0f;
      const uint8_t s = result.source.data[i];
      if (s != uint8_t(TexelSource::kFront) && s != uint8_t(TexelSource::kSide) &&
          s != uint8_t(TexelSource::kStock))
        continue;
      for (int k = 0; k < 3; ++k) value[3 * c + k] += tex[3 * i + k] * (1.0f / 255.0f);
      count[c] += 1.0f;
    }
    std::vector<uint8_t> fixed(cells, 0), has(cells, 0);
    for (int c = 0; c < cells; ++c) {
      if (m.graph.label[c] < 0) continue;
      if (count[c] > 0.0f && count[c] >= 0.25f * total[c]) {
        fixed[c] = 1;
        for (int k = 0; k < 3; ++k) value[3 * c + k] /= count[c];
      }
    }
    auto solved = solvePoisson(m.graph, fixed, 3, value);
    if (!solved) return solved.error();
    for (int c = 0; c < cells; ++c) has[c] = m.graph.label[c] >= 0;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const size_t i = size_t(y) * n + x;
        const uint8_t s = result.source.data[i];
        if (s != uint8_t(TexelSource::kFilled) && s != uint8_t(TexelSource::kFalseEar)) continue;
        Vec3f c;
        if (!upsample(value, has, x, y, m.atlas.face_island[m.texels.face.data[i]], &c)) continue;
        store(i, c);
      }
  }
  st.ms_fill = threadCpuMs() - cpu_t;

  int counts[6] = {0, 0, 0, 0, 0, 0};
  for (size_t i = 0; i < nt; ++i) {
    const uint8_t s = result.source.data[i];
    ++counts[s];
  }
  const double on_mesh = std::max(1, counted);
  st.coverage_front = counts[1] / on_mesh;
  st.coverage_side = counts[2] / on_mesh;
  st.coverage_filled = counts[3] / on_mesh;
  st.coverage_false_ear = counts[4] / on_mesh;
  st.coverage_stock = counts[5] / on_mesh;
  st.false_ear_texels = counts[4];
  if (counts[1] + counts[2] == 0)
    return makeError(ErrorCode::kTextureFailed,
                     "texture: neither photo sees any of the head's skin");
  st.ms_total = msSince(t_start);
  st.cpu_ms_total = threadCpuMs() - cpu_start;
  return result;
}

}  // namespace ph

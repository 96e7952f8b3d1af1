// TextureBuilder::create's stages: the per-template tables every build reads.
#include <algorithm>
#include <cmath>
#include <set>

#include "texturing/internal/texture_stages.h"

namespace ph::internal {

PartKind partKind(const std::string& part) {
  if (part.rfind("eye", 0) == 0) return PartKind::kEye;
  if (part.rfind("teeth", 0) == 0) return PartKind::kTeeth;
  if (part == "tongue") return PartKind::kTongue;
  if (part.rfind("mouth", 0) == 0) return PartKind::kMouth;
  return PartKind::kSkin;
}

std::vector<PartKind> faceKinds(const Mesh& mesh) {
  std::vector<PartKind> kinds(mesh.numFaces());
  for (int f = 0; f < mesh.numFaces(); ++f)
    kinds[f] = partKind(mesh.partNames()[mesh.faceParts()[f]]);
  return kinds;
}

std::vector<int> symmetryMap(const TemplateHead& head) {
  const int nv = head.mesh.numVertices();
  if (int(head.symmetry.size()) == nv) return head.symmetry;
  const auto pos = head.mesh.positions();
  std::vector<int> symmetry(nv);
  for (int v = 0; v < nv; ++v) {
    const Vec3f q(-pos[v].x(), pos[v].y(), pos[v].z());
    float best = INFINITY;
    for (int u = 0; u < nv; ++u) {
      const float d = (pos[u] - q).squaredNorm();
      if (d < best) best = d, symmetry[v] = u;
    }
  }
  return symmetry;
}

namespace {

std::vector<uint8_t> regionMask(const TemplateHead& head, const std::vector<std::string>& names) {
  std::vector<uint8_t> mask(head.mesh.numVertices(), 0);
  for (const std::string& name : names) {
    auto it = head.regions.find(name);
    if (it == head.regions.end()) continue;
    for (int v : it->second) mask[v] = 1;
  }
  return mask;
}

// Rounds of neighbour voting on the skin's border (ears keep their side).
void smoothPartition(const EdgeFaces& edges, std::span<const PartKind> kinds,
                     const TexturePartitionOptions& o, Partition* p) {
  const int nf = int(kinds.size());
  // Vote counts are small integers: the tolerance absorbs the fractions' float rounding, so
  // 1/3 and 2/3 decide exactly as "one of three" and "two of three".
  constexpr double kTie = 1e-4;
  for (int pass = 0; pass < o.smoothing_passes; ++pass) {
    std::vector<int> votes(nf, 0), count(nf, 0);
    for (const auto& [e, fs] : edges)
      for (int f : fs)
        for (int g : fs)
          if (f != g) ++count[f], votes[f] += p->side_region[g];
    for (int f = 0; f < nf; ++f)
      if (kinds[f] == PartKind::kSkin && count[f] >= o.min_neighbours && !p->ear_face[f]) {
        if (p->side_region[f] && votes[f] <= double(o.to_front_fraction) * count[f] + kTie)
          p->side_region[f] = 0;
        else if (!p->side_region[f] && votes[f] >= double(o.to_side_fraction) * count[f] - kTie)
          p->side_region[f] = 1;
      }
  }
}

}  // namespace

Partition partitionFaces(const TemplateHead& head, std::span<const PartKind> kinds,
                         const EdgeFaces& edges, const TextureBuilderOptions& options) {
  const Mesh& mesh = head.mesh;
  const int nv = mesh.numVertices(), nf = mesh.numFaces();
  const auto pos = mesh.positions();
  const auto tris = mesh.triangles();
  const auto ear_v = regionMask(head, options.partition.ear_regions);
  const auto front_v = regionMask(head, options.partition.front_regions);
  // Partition by the azimuth of the surface point about the head's vertical axis (through
  // the centre of the skin's bounding box), not by normals: the seam then runs as a smooth
  // line down the cheeks, like the paper's boundary, instead of following nostrils, eyelids
  // and the mouth opening whose normals turn every way.
  Eigen::AlignedBox3f skin_box;
  for (int f = 0; f < nf; ++f)
    if (kinds[f] == PartKind::kSkin)
      for (int k = 0; k < 3; ++k) skin_box.extend(pos[tris[f][k]]);
  const Vec3f axis = skin_box.center();
  const float split = options.split_angle_deg * float(M_PI) / 180.0f;
  std::vector<uint8_t> side_v(nv, 1);
  for (int v = 0; v < nv; ++v) {
    const float azimuth = std::atan2(pos[v].x() - axis.x(), pos[v].z() - axis.z());
    const bool front = std::abs(azimuth) < split;
    side_v[v] = ear_v[v] ? 1 : (front_v[v] || front) ? 0 : 1;
  }
  Partition p;
  p.side_region.assign(nf, 0);
  p.ear_face.assign(nf, 0);
  p.face_x.assign(nf, 0.0f);
  for (int f = 0; f < nf; ++f) {
    const Vec3i& t = tris[f];
    p.side_region[f] = side_v[t[0]] + side_v[t[1]] + side_v[t[2]] >= 2;
    p.ear_face[f] = ear_v[t[0]] + ear_v[t[1]] + ear_v[t[2]] >= 2;
    p.face_x[f] = (pos[t[0]].x() + pos[t[1]].x() + pos[t[2]].x()) / 3.0f;
  }
  smoothPartition(edges, kinds, options.partition, &p);
  return p;
}

std::vector<float> mouthDepth(const Mesh& mesh, std::span<const PartKind> kinds) {
  const auto pos = mesh.positions();
  const auto tris = mesh.triangles();
  std::vector<float> depth(mesh.numVertices(), 0.0f);
  float zmax = -INFINITY, zmin = INFINITY;
  for (int f = 0; f < mesh.numFaces(); ++f)
    if (kinds[f] != PartKind::kSkin && kinds[f] != PartKind::kEye)
      for (int k = 0; k < 3; ++k) {
        zmax = std::max(zmax, pos[tris[f][k]].z());
        zmin = std::min(zmin, pos[tris[f][k]].z());
      }
  if (zmax > zmin)
    for (int v = 0; v < mesh.numVertices(); ++v)
      depth[v] = std::clamp((zmax - pos[v].z()) / (zmax - zmin), 0.0f, 1.0f);
  return depth;
}

CoarseGrid coarseGrid(const TexelMap& texels, const Atlas& atlas, int cell) {
  CoarseGrid g;
  const int n = texels.width;
  g.cell = cell;
  g.cw = (n + cell - 1) / cell;
  g.ch = g.cw;
  g.graph.width = g.cw;
  g.graph.height = g.ch;
  g.graph.label.assign(size_t(g.cw) * g.ch, -1);
  // Majority island per cell; a cell holds few islands, so a short list beats a map.
  std::vector<std::pair<int, int>> votes;  // (island, count)
  for (int cy = 0; cy < g.ch; ++cy)
    for (int cx = 0; cx < g.cw; ++cx) {
      votes.clear();
      for (int y = cy * cell; y < std::min(n, (cy + 1) * cell); ++y)
        for (int x = cx * cell; x < std::min(n, (cx + 1) * cell); ++x) {
          const int f = texels.face.at(x, y);
          if (f < 0) continue;
          const int island = atlas.face_island[f];
          auto it = std::find_if(votes.begin(), votes.end(),
                                 [&](const auto& v) { return v.first == island; });
          if (it == votes.end())
            votes.emplace_back(island, 1);
          else
            ++it->second;
        }
      int best = 0;
      int32_t& label = g.graph.label[size_t(cy) * g.cw + cx];
      for (const auto& [island, count] : votes)
        if (count > best || (count == best && island < label)) best = count, label = island;
    }
  return g;
}

// UV seams: points along every edge whose two faces map it to different places in the atlas
// link the cells they fall in, so the solves treat both sides as neighbours.
void linkUvSeams(const EdgeFaces& edges, std::span<const Vec3i> tris, const Atlas& atlas,
                 int link_samples_per_cell, CoarseGrid* grid) {
  const int n = atlas.size;
  std::set<std::pair<int32_t, int32_t>> links;
  auto cornerUv = [&](int f, int v) {
    return internal::cornerUv(tris, atlas.corner_uvs, f, v, Vec2f::Zero());
  };
  auto cellOf = [&](const Vec2f& uv) {
    const Vec2f t = uvToTexel(uv, n, n);
    const int x = std::clamp(int(t.x()), 0, n - 1) / grid->cell,
              y = std::clamp(int(t.y()), 0, n - 1) / grid->cell;
    return y * grid->cw + x;
  };
  const std::vector<int32_t>& label = grid->graph.label;
  for (const auto& [e, fs] : edges)
    for (size_t i = 0; i < fs.size(); ++i)
      for (size_t j = i + 1; j < fs.size(); ++j) {
        const Vec2f a0 = cornerUv(fs[i], e.first), a1 = cornerUv(fs[i], e.second);
        const Vec2f b0 = cornerUv(fs[j], e.first), b1 = cornerUv(fs[j], e.second);
        if ((a0 - b0).norm() + (a1 - b1).norm() < kSameUv) continue;
        const float len = std::max((a1 - a0).norm(), (b1 - b0).norm()) * n / grid->cell;
        const int steps = std::max(1, int(std::ceil(len * link_samples_per_cell)));
        for (int s = 0; s <= steps; ++s) {
          const float t = float(s) / steps;
          const int ca = cellOf(a0 + t * (a1 - a0)), cb = cellOf(b0 + t * (b1 - b0));
          if (ca != cb && label[ca] >= 0 && label[cb] >= 0)
            links.insert({std::min(ca, cb), std::max(ca, cb)});
        }
      }
  grid->graph.links.assign(links.begin(), links.end());
  grid->graph.buildLinkIndex();
}

Expected<TemplateTables> buildTemplateTables(const TemplateHead& head,
                                             const TextureBuilderOptions& options) {
  PH_RETURN_IF_ERROR(options.check());
  const Mesh& mesh = head.mesh;
  auto atlas = buildAtlas(mesh, options.atlas);
  if (!atlas) return atlas.error();
  TemplateTables m;
  m.options = options;
  m.head = &head;
  m.atlas = std::move(*atlas);
  m.nv = mesh.numVertices();
  m.nf = mesh.numFaces();
  m.tris.assign(mesh.triangles().begin(), mesh.triangles().end());
  m.template_uvs.assign(mesh.cornerUvs().begin(), mesh.cornerUvs().end());
  const int n = options.atlas.size;
  // Half a gutter of dilation per island: neighbours meet in the gutter's middle.
  m.texels = rasterizeUv(m.atlas.corner_uvs, n, n, options.atlas.gutter() / 2);
  m.face_kind = faceKinds(mesh);
  m.symmetry = symmetryMap(head);
  const EdgeFaces edges = edgeFaces(m.tris);
  Partition partition = partitionFaces(head, m.face_kind, edges, options);
  m.side_region = std::move(partition.side_region);
  m.ear_face = std::move(partition.ear_face);
  m.face_x = std::move(partition.face_x);
  m.mouth_depth = mouthDepth(mesh, m.face_kind);
  CoarseGrid grid = coarseGrid(m.texels, m.atlas, options.cellPx());
  linkUvSeams(edges, m.tris, m.atlas, options.seam.link_samples_per_cell, &grid);
  m.cell = grid.cell, m.cw = grid.cw, m.ch = grid.ch;
  m.graph = std::move(grid.graph);
  return m;
}

}  // namespace ph::internal

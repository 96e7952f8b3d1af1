// Profile stage 4, the midline: points on the front outline, with the same anatomical
// definitions as synth/synth.h's ground truth. The nose tip comes first (the outline's sharpest
// protrusion), then up (nasion, glabella, hairline, forehead) and down (lips, chin, menton,
// neck); the top and back of the skull close the head.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "landmarks/internal/cv_image.h"
#include "landmarks/internal/profile_stages.h"

namespace ph::internal {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

template <typename Score>
int argBest(const std::vector<Vec2f>& c, int i0, int i1, Score score) {
  int best = -1;
  float bs = -INFINITY;
  for (int i = std::max(0, i0); i <= std::min(i1, int(c.size()) - 1); ++i) {
    const float s = score(c[size_t(i)]);
    if (s > bs) {
      bs = s;
      best = i;
    }
  }
  return best;
}

// Deepest point between i0 < i1 below the chord, measured towards -x (into the head); with
// `ahead`, the point furthest ahead of the chord (towards +x) instead.
int deepest(const std::vector<Vec2f>& c, int i0, int i1, bool ahead = false) {
  if (i0 < 0 || i1 <= i0 + 1) return -1;
  const Vec2f a = c[size_t(i0)], b = c[size_t(i1)];
  Vec2f nrm(-(b - a).y(), (b - a).x());
  if (nrm.norm() < 1e-6f) return -1;
  nrm.normalize();
  if ((nrm.x() > 0) != ahead) nrm = -nrm;
  return argBest(c, i0 + 1, i1 - 1, [&](const Vec2f& p) { return nrm.dot(p - a); });
}

int firstWithY(const std::vector<Vec2f>& c, int from, float y) {
  for (int i = std::max(0, from); i < int(c.size()); ++i)
    if (c[size_t(i)].y() >= y) return i;
  return int(c.size()) - 1;
}

// Front-most x per row of an outline chain: #rows from y0, -inf where the chain has no point.
std::vector<float> rowFront(const std::vector<Vec2f>& c, int y0, int rows) {
  std::vector<float> fx(size_t(std::max(rows, 0)), -INFINITY);
  for (const Vec2f& p : c) {
    const int y = int(std::floor(p.y())) - y0;
    if (y >= 0 && y < rows) fx[size_t(y)] = std::max(fx[size_t(y)], p.x());
  }
  // Rows skipped by a steep part of the chain take their upper neighbour's value.
  for (size_t y = 1; y < fx.size(); ++y)
    if (!std::isfinite(fx[y])) fx[y] = fx[y - 1];
  return fx;
}

// Whether the canonical pixels in `r` (clipped to the photo) are on average at least
// `share` of the face's luma: hair is far darker than the face's skin.
bool brightAsSkin(const ProfileOutline& c, cv::Rect r, double share) {
  r &= cv::Rect(0, 0, c.gray.cols, c.gray.rows);
  return r.area() > 0 && cv::mean(c.gray(r), c.mask(r))[0] >= share * c.face_luma;
}

// The nose tip (pronasale): the sharpest forward protrusion of the front outline in the nose
// rows. A bulging forehead or a prominent chin can stand further forward than the nose, so
// the plain x maximum is not used: the score is the outline's lead over its neighbours a step
// above and below (the nose's small radius of curvature) and two steps (a spike next to a
// notch, e.g. at the eye, is not a nose), and the highest good candidate wins (the chin, the
// other sharp protrusion, lies below). Within that candidate's neighbourhood the most anterior
// point is the tip, as in the anthropometric definition. -1 when none. Protrusions that are
// not skin (hair over the forehead protrudes too) do not count.
int findNoseTip(const ProfileOutline& c, float top_y, float hb, const ProfileOutlineOptions& o) {
  const std::vector<Vec2f>& front = c.front;
  const int W = c.gray.cols, H = c.gray.rows;
  auto skinLike = [&](const Vec2f& p) {
    // The pixels just inside the outline: a strand's stub is dark right at the edge.
    const int x = std::clamp(int(p.x()), 0, W - 1), y = std::clamp(int(p.y()), 0, H - 1);
    return brightAsSkin(c, cv::Rect(x - 2, y - 1, 2, 3), o.skin_min_luma);
  };
  const int y0 = int(std::floor(top_y));
  const int rows = int(hb) + 2;
  const std::vector<float> fx = rowFront(front, y0, rows);
  const int d = std::max(2, int(std::lround(o.nose_step * hb))), d2 = 2 * d;
  const int lo = std::max(d2, int(o.nose_rows_top * hb));
  const int hi = std::min(rows - 1 - d2, int(o.nose_rows_bottom * hb));
  if (hi <= lo) return -1;
  std::vector<float> score(size_t(rows), -INFINITY);
  float best = -INFINITY;
  for (int y = lo; y <= hi; ++y) {
    if (!std::isfinite(fx[size_t(y)]) || !std::isfinite(fx[size_t(y - d2)])) continue;
    // Both scales must protrude: a notch-and-spike at the eye protrudes only at the small one.
    // At the small scale the tip must lead both neighbours, not just their mean: the corner
    // where a vertical chin meets a level jaw underside leads the mean by far but not the row
    // above it.
    const float s1 = fx[size_t(y)] - std::max(fx[size_t(y - d)], fx[size_t(y + d)]);
    const float s2 = fx[size_t(y)] - 0.5f * (fx[size_t(y - d2)] + fx[size_t(y + d2)]);
    if (!skinLike(Vec2f(fx[size_t(y)], float(y0 + y) + 0.5f))) continue;
    score[size_t(y)] = std::min(s1, s2);
    best = std::max(best, score[size_t(y)]);
  }
  if (!(best > 0)) return -1;
  int pick = -1;
  for (int y = lo; y <= hi && pick < 0; ++y)
    if (score[size_t(y)] >= o.nose_candidate_share * best) {
      // Climb to this candidate's local score maximum.
      pick = y;
      while (pick + 1 <= hi && score[size_t(pick + 1)] >= score[size_t(pick)]) ++pick;
    }
  const float ya = float(y0 + pick) - o.nose_tip_window * float(d);
  const float yb = float(y0 + pick) + o.nose_tip_window * float(d);
  return argBest(front, 0, int(front.size()) - 1,
                 [&](const Vec2f& p) { return p.y() >= ya && p.y() <= yb ? p.x() : -INFINITY; });
}

// Top of the skull: the highest outline point with skin below it, so that strands standing
// above a bald or thin-haired crown do not count; under a full head of hair (no skin near the
// top) the hair's top stands in for it.
Vec2f skullTop(const ProfileOutline& c, float top_yc, float hb, const ProfileOutlineOptions& o) {
  const int W = c.gray.cols, H = c.gray.rows;
  auto skinBelow = [&](const Vec2f& p) {
    const int x = std::clamp(int(p.x()), 0, W - 1), y = std::clamp(int(p.y()), 0, H - 1);
    return brightAsSkin(c, cv::Rect(x - 1, y + 1, 3, 2), o.skin_min_luma);
  };
  std::vector<Vec2f> run;
  float best_y = INFINITY;
  for (const std::vector<Vec2f>* chain : {&c.front, &c.back})
    for (const Vec2f& p : *chain)
      if (p.y() < top_yc + o.skull_search * hb && p.y() < best_y + o.skull_run_px && skinBelow(p)) {
        if (p.y() < best_y - o.skull_run_px) run.clear();
        best_y = std::min(best_y, p.y());
        run.push_back(p);
      }
  if (run.empty()) return c.front.front();
  std::sort(run.begin(), run.end(), [](const Vec2f& a, const Vec2f& b) { return a.x() < b.x(); });
  return run[run.size() / 2];
}

// A local maximum of x below the nose tip and its prominence, px.
struct Candidate {
  int i;
  float prominence;
};

// Local maxima of x between the tip and `i_low` with a prominence of `min_prominence` of hb.
std::vector<Candidate> lipCandidates(const std::vector<Vec2f>& front, int tip, int i_low, float hb,
                                     float min_prominence, const ProfileOutlineOptions& o) {
  const int win = std::max(2, int(o.lip_window * hb));
  std::vector<Candidate> cands;
  for (int i = tip + win; i < i_low - win; ++i) {
    const float x = front[size_t(i)].x();
    bool is_max = true;
    float lo_l = x, lo_r = x;
    for (int k = 1; k <= win && is_max; ++k)
      is_max = front[size_t(i - k)].x() <= x && front[size_t(i + k)].x() <= x;
    if (!is_max) continue;
    for (int k = i - 1; k > tip; --k) {
      lo_l = std::min(lo_l, front[size_t(k)].x());
      if (front[size_t(k)].x() > x) break;
    }
    for (int k = i + 1; k < i_low; ++k) {
      lo_r = std::min(lo_r, front[size_t(k)].x());
      if (front[size_t(k)].x() > x) break;
    }
    const float prom = x - std::max(lo_l, lo_r);
    if (prom < min_prominence * hb) continue;
    // Maxima closer than the window, or two ends of one flat crest, are one candidate.
    if (!cands.empty()) {
      float dip = x;
      for (int k = cands.back().i + 1; k < i; ++k) dip = std::min(dip, front[size_t(k)].x());
      const float crest = std::min(x, front[size_t(cands.back().i)].x());
      if (i - cands.back().i < win || crest - dip < o.crest_dip * hb) {
        if (x > front[size_t(cands.back().i)].x()) cands.back() = {i, prom};
        continue;
      }
    }
    cands.push_back({i, prom});
  }
  return cands;
}

// The upper lip, lower lip and pogonion among the candidates, by their expected heights below
// the tip (and their prominence); -1 where none fits.
struct LipsAndChin {
  int upper = -1, lower = -1, chin = -1;
};

void assignLips(const std::vector<Vec2f>& front, const std::vector<Candidate>& cands,
                const Vec2f& tipp, float hb, const ProfileOptions& po, LipsAndChin& out) {
  const AnthropometricPriors& pr = po.priors;
  const ProfileOutlineOptions& o = po.outline;
  const float prior[3] = {pr.upper_lip_below_tip, pr.lower_lip_below_tip, pr.pogonion_below_tip};
  const float tol = pr.lip_height_tolerance;
  float best_cost = INFINITY;
  const int nc = int(cands.size());
  auto height = [&](int c) { return (front[size_t(cands[size_t(c)].i)].y() - tipp.y()) / hb; };
  auto cost1 = [&](int c, int k) {
    const float dy = height(c) - prior[k];
    return dy * dy / (tol * tol) -
           o.prominence_weight * cands[size_t(c)].prominence / (o.prominence_unit * hb);
  };
  const auto within = [&](int c, int k) {
    return std::abs(height(c) - prior[k]) <= o.height_tolerances * tol;
  };
  for (int p = 0; p < nc; ++p)
    for (int q = p + 1; q < nc; ++q)
      for (int r = q + 1; r < nc; ++r) {
        const float c = cost1(p, 0) + cost1(q, 1) + cost1(r, 2);
        if (within(p, 0) && within(q, 1) && within(r, 2) && c < best_cost) {
          best_cost = c;
          out = {cands[size_t(p)].i, cands[size_t(q)].i, cands[size_t(r)].i};
        }
      }
  // A receding chin has no local maximum of its own: then the two lips alone, and the chin
  // from the search below.
  if (out.upper < 0)
    for (int p = 0; p < nc; ++p)
      for (int q = p + 1; q < nc; ++q) {
        const float c = cost1(p, 0) + cost1(q, 1);
        if (within(p, 0) && within(q, 1) && c < best_cost) {
          best_cost = c;
          out.upper = cands[size_t(p)].i;
          out.lower = cands[size_t(q)].i;
        }
      }
}

// Lips and the pogonion's first guess below the tip; fixed heights where none is seen.
void findLips(const std::vector<Vec2f>& front, float hb, const ProfileOptions& po,
              ProfileMidline& m) {
  const ProfileOutlineOptions& o = po.outline;
  const Vec2f tipp = front[size_t(m.tip)];
  const int i_low = firstWithY(front, m.tip, tipp.y() + o.lip_search * hb);
  LipsAndChin lc;
  assignLips(front, lipCandidates(front, m.tip, i_low, hb, o.lip_prominence, o), tipp, hb, po, lc);
  // A flat upper lip that slopes back from the nose barely bulges: look again with a lower
  // prominence threshold, which the height priors still keep from noise.
  if (lc.upper < 0)
    assignLips(front, lipCandidates(front, m.tip, i_low, hb, o.flat_lip_prominence, o), tipp, hb,
               po, lc);
  m.lips_found = lc.upper >= 0;
  m.chin_found = lc.chin >= 0;
  auto atPrior = [&](float f) { return firstWithY(front, m.tip, tipp.y() + f * hb); };
  m.upper_lip = m.lips_found ? lc.upper : atPrior(po.priors.upper_lip_below_tip);
  m.lower_lip = m.lips_found ? lc.lower : atPrior(po.priors.lower_lip_below_tip);
  m.pogonion =
      m.chin_found ? lc.chin : std::max(m.lower_lip + 1, atPrior(po.priors.pogonion_below_tip));
  m.subnasale = deepest(front, m.tip, m.upper_lip);
  m.stomion = deepest(front, m.upper_lip, m.lower_lip);
}

// Head pitch. In a level head (Frankfort plane horizontal) the soft-tissue facial line from
// the nasion to the pogonion is close to vertical, so only the part of that line's tilt beyond
// the people's own spread is taken as the photo's pitch: a person's own chin position does not
// turn the frame, a head tipped up or down does.
void pitchFrame(const std::vector<Vec2f>& front, const AnthropometricPriors& pr,
                ProfileMidline& m) {
  if (m.nasion < 0 || m.pogonion <= m.nasion) return;
  const Vec2f np = front[size_t(m.pogonion)] - front[size_t(m.nasion)];
  const float tilt = std::atan2(np.x(), np.y());  // > 0: chin forward of the nasion
  const float dead = pr.facial_line_dead_zone_deg * kPi / 180.0f;
  const float pitch = std::copysign(std::max(0.0f, std::abs(tilt) - dead), tilt);
  m.ant = Vec2f(std::cos(pitch), -std::sin(pitch));
  m.down = Vec2f(std::sin(pitch), std::cos(pitch));
}

// Glabella: the most prominent (anterior, pitch-corrected) point between the brows above the
// nasion, within the brow ridge's range.
void findGlabella(const std::vector<Vec2f>& front, const AnthropometricPriors& pr,
                  ProfileMidline& m) {
  if (m.nasion < 0) return;
  auto antOf = [&](int i) { return m.ant.dot(front[size_t(i)]); };
  auto downOf = [&](int i) { return m.down.dot(front[size_t(i)]); };
  const float dn = downOf(m.nasion);
  float best = -INFINITY;
  for (int i = m.nasion - 1; i >= 0 && downOf(i) >= dn - pr.glabella_above_nasion_max * m.hh; --i)
    if (downOf(i) <= dn - pr.glabella_above_nasion_min * m.hh && antOf(i) > best) {
      best = antOf(i);
      m.glabella = i;
    }
}

// Pogonion: the most anterior point of the chin below the labiomental fold (the deepest point
// between the lower lip and the chin), in the pitch-corrected frame; it ends where the outline
// turns back under the chin. Menton: the extreme point along a direction forward of the head's
// down, before the neck.
void findChinAndMenton(const std::vector<Vec2f>& front, float hb, const ProfileOptions& po,
                       ProfileMidline& m) {
  const ProfileOutlineOptions& o = po.outline;
  auto antOf = [&](int i) { return m.ant.dot(front[size_t(i)]); };
  const int fold = deepest(front, m.lower_lip, m.pogonion);
  const int i0 = fold >= 0 ? fold : m.lower_lip + 1;
  const int i_end = firstWithY(front, i0, front[size_t(i0)].y() + o.chin_search * hb);
  int best = m.pogonion;
  for (int i = i0; i <= i_end; ++i) {
    if (antOf(i) < antOf(best) - o.chin_turn_back * hb) break;  // under the chin
    if (antOf(i) > antOf(best)) best = i;
  }
  if (best > m.lower_lip) m.pogonion = best;

  const float rad = po.priors.menton_direction_deg * kPi / 180.0f;
  const Vec2f men_dir = std::cos(rad) * m.down + std::sin(rad) * m.ant;
  const Vec2f pogp = front[size_t(m.pogonion)];
  const int i_men_hi = firstWithY(front, m.pogonion, pogp.y() + o.menton_search * hb);
  float bs = -INFINITY;
  for (int i = m.pogonion; i <= i_men_hi; ++i) {
    const Vec2f& p = front[size_t(i)];
    if (m.ant.dot(p) < m.ant.dot(pogp) - o.menton_neck * hb) break;  // reached the neck
    const float s = men_dir.dot(p);
    if (s > bs) {
      bs = s;
      m.menton = i;
    }
  }
}

// Back of the head (the rearmost outline point above the nose tip) and the neck points, a
// fixed part of the vertical head height below the menton.
void findBackAndNeck(const ProfileOutline& c, const ProfileOptions& po, ProfileMidline& m) {
  const Vec2f tipp = c.front[size_t(m.tip)];
  const Vec2f menp = c.front[size_t(m.menton)];
  m.back =
      argBest(c.back, 0, firstWithY(c.back, 0, tipp.y()), [](const Vec2f& p) { return -p.x(); });
  const float yn = menp.y() + po.priors.neck_below_menton * m.hv;
  const float tol = po.outline.neck_row_tolerance_px;
  m.neck_row = firstWithY(c.front, m.menton, yn);
  const int nb = firstWithY(c.back, 0, yn);
  if (m.neck_row >= 0 && std::abs(c.front[size_t(m.neck_row)].y() - yn) < tol)
    m.neck_front = m.neck_row;
  if (nb >= 0 && std::abs(c.back[size_t(nb)].y() - yn) < tol) m.neck_back = nb;
}

// Hairline: going up from the glabella, where the colour just inside the outline stops looking
// like the face's skin (the skin's reference: the same inset from the glabella to the tip).
// Then the forehead, halfway between the hairline and the glabella.
void findHairlineAndForehead(const ProfileOutline& c, const ProfileOptions& po, ProfileMidline& m) {
  const ProfileOutlineOptions& o = po.outline;
  const std::vector<Vec2f>& front = c.front;
  const int W = c.rgb.cols, H = c.rgb.rows;
  cv::Mat lab;
  internal::rgbToLab(c.rgb, lab);
  auto labAt = [&](const Vec2f& p) {
    const int x = std::clamp(int(p.x()), 0, W - 1), y = std::clamp(int(p.y()), 0, H - 1);
    return cv::Vec3f(lab.at<cv::Vec3b>(y, x));
  };
  const float inset = o.hair_inset * m.head_h;
  cv::Vec3f skin_ref(0, 0, 0);
  {
    int cnt = 0;
    const int g0 = m.glabella >= 0 ? m.glabella : m.tip;
    for (int i = g0; i <= m.tip; ++i) {
      skin_ref += labAt(front[size_t(i)] - Vec2f(inset, 0));
      ++cnt;
    }
    skin_ref *= 1.0f / float(std::max(cnt, 1));
  }
  if (m.glabella < 0) return;
  int run = 0;
  const int need = std::max(o.hair_run_min, int(o.hair_run * m.head_h));
  const auto notSkin = [&](int i) {
    const Vec2f q = front[size_t(i)] + Vec2f(-inset, inset * 0.5f);
    return float(cv::norm(labAt(q) - skin_ref)) > o.hair_min_lab;
  };
  for (int i = m.glabella; i >= 0; --i) {
    run = notSkin(i) ? run + 1 : 0;
    if (run < need) continue;
    // Hair goes on up to the crown; a brow (its inner end reaches the outline in many
    // profiles) is a band with skin above it.
    int seen = 0, hair = 0;
    for (int k = i - 1;
         k >= 0 && front[size_t(k)].y() > front[size_t(i)].y() - o.hair_check * m.head_h; --k) {
      ++seen;
      hair += notSkin(k);
    }
    if (seen > 0 && hair < o.hair_share * float(seen)) {
      run = 0;
      continue;
    }
    m.hairline = std::min(int(front.size()) - 1, i + need - 1);
    break;
  }
  const float yg = front[size_t(m.glabella)].y();
  if (m.hairline >= 0 && front[size_t(m.hairline)].y() > yg - o.hair_min_above_glabella * m.head_h)
    m.hairline = -1;
  const float yf = m.hairline >= 0 ? 0.5f * (front[size_t(m.hairline)].y() + yg)
                                   : yg - po.priors.forehead_above_glabella * m.head_h;
  int fi = m.glabella;
  while (fi > 0 && front[size_t(fi)].y() > yf) --fi;
  m.forehead = fi;
}

}  // namespace

Expected<ProfileMidline> findMidline(const ProfileOutline& c, const ProfileView& view,
                                     const ProfileOptions& po) {
  const ProfileOutlineOptions& o = po.outline;
  const AnthropometricPriors& pr = po.priors;
  const std::vector<Vec2f>& front = c.front;
  const float hb = view.hb;
  const float top_yc = front.front().y();
  ProfileMidline m;
  m.tip = findNoseTip(c, top_yc, hb, o);
  m.skull_top = skullTop(c, top_yc, hb, o);
  if (m.tip < 0) return makeError(ErrorCode::kWrongView, "no nose on the profile outline");
  const Vec2f tipp = front[size_t(m.tip)];
  // Head height from the top-to-tip distance: a steadier scale for the priors than the
  // width-based guess.
  m.hh = std::max(o.min_head_height_px, (tipp.y() - m.skull_top.y()) / pr.nose_tip_height);
  // Nasion as anthropometry (and the template) defines it: the most posterior point between
  // the nose and the brows.
  const float ya = tipp.y() - pr.nasion_above_tip_max * m.hh;
  const float yb = tipp.y() - pr.nasion_above_tip_min * m.hh;
  m.nasion = argBest(front, 0, m.tip - 1, [&](const Vec2f& p) {
    return p.y() >= ya && p.y() <= yb ? -p.x() : -INFINITY;
  });
  findLips(front, hb, po, m);
  pitchFrame(front, pr, m);
  findGlabella(front, pr, m);
  findChinAndMenton(front, hb, po, m);
  const Vec2f menp = front[size_t(m.menton)];
  m.head_h = std::max(1.0f, (menp - m.skull_top).norm());             // as synth measures it
  m.hv = std::max(o.min_head_height_px, menp.y() - m.skull_top.y());  // vertical head height
  findBackAndNeck(c, po, m);
  findHairlineAndForehead(c, po, m);
  return m;
}

void addMidlinePoints(const ProfileOutline& c, const ProfileMidline& m, float conf,
                      const ProfileOptions& po, Landmarks2D& lm) {
  const ProfileConfidences& k = po.confidence;
  const std::vector<Vec2f>& front = c.front;
  auto put = [&](const std::string& id, const Vec2f& p, float f) {
    lm.push_back({id, p, std::clamp(conf * f, 0.0f, 1.0f)});
  };
  auto at = [&](int i) { return front[size_t(i)]; };
  put(fdpId(11, 4), m.skull_top, 1.0f);
  put(fdpId(9, 3), at(m.tip), 1.0f);
  if (m.nasion >= 0) put(profileId("nasion"), at(m.nasion), k.nasion);
  if (m.glabella >= 0) put(profileId("glabella"), at(m.glabella), k.glabella);
  const float lip = m.lips_found ? k.lip : k.lip_fallback;
  if (m.subnasale >= 0)
    put(profileId("subnasale"), at(m.subnasale), m.lips_found ? k.lip : k.subnasale_fallback);
  put(fdpId(8, 1), at(m.upper_lip), lip);
  if (m.stomion >= 0)
    put(profileId("stomion"), at(m.stomion), m.lips_found ? k.stomion : k.lip_fallback);
  put(fdpId(8, 2), at(m.lower_lip), lip);
  put(fdpId(2, 10), at(m.pogonion),
      m.chin_found   ? k.chin
      : m.lips_found ? k.receding_chin
                     : k.lip_fallback);
  put(fdpId(2, 1), at(m.menton), k.menton);
  if (m.back >= 0) put(fdpId(11, 6), c.back[size_t(m.back)], 1.0f);
  if (m.neck_front >= 0) put(profileId("neck_front"), at(m.neck_front), k.neck);
  if (m.neck_back >= 0) put(profileId("neck_back"), c.back[size_t(m.neck_back)], k.neck);
  if (m.hairline >= 0) put(fdpId(11, 1), at(m.hairline), k.hairline);
  if (m.forehead >= 0) put(profileId("forehead"), at(m.forehead), k.forehead);
}

}  // namespace ph::internal

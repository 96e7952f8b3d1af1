#pragma once
// Options of the profile-photo detector (landmarks/profile_landmarks.h): the top-level fields
// are the knobs callers set; the nested structs hold the detector's tuning and the
// anthropometric priors, each figure with its reason or source. Defaults are the tuned values.
// Lengths written "of hb" are fractions of the head-height guess from the segmentation (1.15 x
// the head's front-to-back length), "of hh" of the top-to-nose-tip based height, "of head_h"
// of the measured top-of-skull to menton distance, "of hv" of its vertical part, and "F" of
// the face height nasion to menton; "px" are photo pixels, "work px" coarse-image pixels.

#include <array>

#include "core/error.h"

namespace ph {

// Expected positions of profile points used to pick among outline candidates and to place
// points that have no silhouette signature. Head height is vertex to gnathion (about 22.5 cm,
// Farkas 1994), the face height F nasion to menton (about 12 cm).
struct AnthropometricPriors {
  // Height of the nose tip below the top of the skull, fraction of the head height: 0.59 on
  // ICT-FaceKit renders and 0.64 on the template (measured), the mean of the two.
  float nose_tip_height = 0.62f;
  // Nasion search range above the nose tip, of hh: where it lies on the template and ICT heads
  // (measured on their renders), below the brow line.
  float nasion_above_tip_min = 0.07f;
  float nasion_above_tip_max = 0.24f;
  // Glabella search range above the nasion, of hh: the brow ridge lies about 1.5-3 cm above
  // the nasion, and a forehead that keeps advancing higher up is not glabella.
  float glabella_above_nasion_min = 0.015f;
  float glabella_above_nasion_max = 0.13f;
  // Upper lip, lower lip and pogonion below the nose tip, of hb, from adult soft-tissue norms
  // (means of men and women, Farkas 1994): subnasale-labrale superius 1.45 cm, subnasale-stomion
  // 2.5 cm, lower vermilion 1.4 cm (its most anterior point about halfway down it),
  // subnasale-menton 7.3 cm with the pogonion about 1.3 cm above the menton, the nose tip about
  // 0.5 cm above the subnasale (an estimate), over a head height of 22.5 cm.
  float upper_lip_below_tip = 0.087f;
  float lower_lip_below_tip = 0.164f;
  float pogonion_below_tip = 0.29f;
  // Spread allowed around those heights, of hb (one standard deviation of the assignment cost;
  // candidates beyond three are not considered).
  float lip_height_tolerance = 0.03f;
  // Part of the soft-tissue facial line's tilt (nasion to pogonion against the vertical) that is
  // the person's own, degrees: Holdaway's soft-tissue facial angle has a norm of 90-92 degrees
  // with a spread of several degrees; only the tilt beyond it is taken as the photo's pitch.
  float facial_line_dead_zone_deg = 7.0f;
  // The menton is the extreme point along this direction forward of the head's down, degrees
  // (the lowest point of the chin's curve in the template's and synth's definition).
  float menton_direction_deg = 25.0f;
  // The neck points lie this far below the menton, of hv (synth/'s definition).
  float neck_below_menton = 0.2f;
  // Without a hairline the forehead point lies this far above the glabella, of head_h (about
  // halfway to a typical hairline).
  float forehead_above_glabella = 0.12f;
  // Mouth corner (commissure) behind the stomion, of hv: about 1.2 cm, a geometric estimate,
  // not a measured norm: the lips follow the dental arch, whose depth from the incisors back to
  // the canines (where the corners of a 5.2-5.6 cm wide mouth sit) is about 1 cm, plus the
  // lips' lead over the incisors.
  float mouth_corner_behind_stomion = 0.055f;
  // An untraced mouth corner lies this far below the stomion, of head_h (the lip line curves
  // down slightly towards the corner).
  float mouth_corner_below_stomion = 0.005f;
  // Face height F as a fraction of hv when no nasion was found: 0.46 to 0.52 of the head is face
  // on the template and ICT heads (measured); the upper end.
  float face_fraction_of_head = 0.52f;
  // Nasion from the nose tip when it was not found, in F: behind and above the tip (nasal
  // length about 5 cm, tip projection about 2.5 cm).
  float nasion_behind_tip = 0.2f;
  float nasion_above_tip = 0.4f;
  // Ear and jaw angle, in F, in the pitch-corrected frame from the nasion (Farkas 1994, means
  // of men and women):
  // - the tragion about 9 cm (0.75 F) behind the nasion: upper face depth tragion-nasion about
  //   11.7 cm with half the bitragion width about 7 cm, seen in profile;
  float tragion_behind_nasion = 0.75f;
  // - and 3.2 cm (0.27 F) below it: just under the porion, on the Frankfort plane with the
  //   orbitale 2.5-3 cm below the nasion;
  float tragion_below_nasion = 0.27f;
  // - ear length superaurale-subaurale about 6.1 cm (0.51 F), width 0.56 of its length;
  float ear_length = 0.51f;
  float ear_width_ratio = 0.56f;
  // - the ear's long axis leans back about 17 degrees from the vertical;
  float ear_lean_deg = 17.0f;
  // - the ear's centre at the tragion's height and about 1.1 cm (0.09 F) behind it: half the
  //   3.4 cm ear width less the tragion's 0.6 cm behind the ear's front attachment (estimate);
  float ear_center_behind_tragion = 0.09f;
  // - the otobasion superius (upper attachment) a third of the ear's length up its front edge,
  //   as a fraction of the length from the centre (1/2 - 1/3);
  float otobasion_above_center = 1.0f / 6.0f;
  // - the gonion about one ramus height (5.5 cm, 0.46 F) below the tragion and 0.7 cm (0.06 F)
  //   forward of it.
  float gonion_below_tragion = 0.46f;
  float gonion_forward_of_tragion = 0.06f;
  // The outer eye corner as the eye stage finds it from the nasion on the outline, in F, for
  // the yaw estimate: to the side by 0.33 and behind by 0.11, least squares over 20 renders of
  // ICT-FaceKit people 700-723 (not the benchmark's) at yaws 60-97 through 26 and 50 mm lenses.
  // The true exocanthion's 3D offsets are 0.354 +- 0.033 and 0.155 +- 0.021 F (30 ICT people;
  // about 4.5 and 1.9 cm over a 12 cm face, Farkas 1994); the eye white's rear end, which the eye
  // stage reports, lies in front of the soft-tissue corner.
  float canthus_lateral_of_nasion = 0.33f;
  float canthus_behind_nasion = 0.11f;

  Status check() const;
};

// Skin-seeded GrabCut segmentation (coarse image, then a full-resolution edge band).
struct ProfileSegmentationOptions {
  // Skin by the classic YCrCb box (Y, Cr, Cb, 8-bit), or by HSV hue (OpenCV's 0..180 scale),
  // saturation and value: hue 0..38 degrees and 0.12..0.65 of the value saturated is
  // orange-red skin that grey, blue and green backgrounds are not; below a value of 40 the
  // pixel noise decides the hue.
  std::array<int, 3> skin_ycrcb_min = {30, 136, 77};
  std::array<int, 3> skin_ycrcb_max = {255, 180, 130};
  std::array<int, 3> skin_hsv_min = {0, 31, 40};
  std::array<int, 3> skin_hsv_max = {19, 166, 255};
  // The second read's bounds (ProfileOptions::retry_wide_skin): coloured light, white balance
  // and dark skin in shade move skin's hue towards yellow and its Cr down (dark faces of the
  // realistic bench under green or tungsten light read hue 20-22, i.e. 40-44 degrees, Cr
  // 131-135 and a value down to 30), out of the first read's box; yellower still is foliage.
  std::array<int, 3> wide_skin_ycrcb_min = {20, 128, 77};
  std::array<int, 3> wide_skin_hsv_min = {0, 31, 24};
  std::array<int, 3> wide_skin_hsv_max = {25, 166, 255};
  // Opening of the skin mask (kernel diameter, work px): cuts thin bridges to skin-coloured
  // background next to the head.
  int skin_open_px = 5;
  // Colour step (RGB distance, 8-bit units) that cuts the skin into parts: well above the
  // pixel noise and shading of a face at the work size, well below the step between two
  // skin-like hues (skin against orange or khaki is 60 and more).
  float colour_step = 24.0f;
  // A skin part meeting the frame over more than max(min, rows / divisor) border pixels is
  // background in all but cropped photos (a head enters the frame from below).
  int frame_run_min_px = 6;
  int frame_run_divisor = 10;
  double frame_part_weight = 0.2;  // score factor of such a part
  // Score of a part per pixel under a seed (a cascade hit; for GrabCut's result, the sure
  // core), on top of its area.
  double seed_overlap_weight = 4.0;
  // Parts within this reach of the chosen one (kernel diameter, work px) with a mean chroma
  // (Lab a, b) within `join_max_chroma` join it: skin tones of one face under different light
  // stay within 6 units, skin against pink, orange or khaki differs by 10 and more.
  int join_reach_px = 7;
  double join_max_chroma = 6.0;
  // The cascade runs when a second skin part is at least 1 / divisor the size of the largest.
  int ambiguous_part_divisor = 3;
  // Least skin-core area, fraction of the square of the least head height.
  float min_core_area = 0.15f;
  // GrabCut may grow the head this far from the skin core, fraction of the core box's larger
  // side (at least `grow_reach_min_px`): the hair and neck around the face.
  float grow_reach = 0.3f;
  int grow_reach_min_px = 3;
  // Dark pixels (below `hair_max_luma` of the skin's mean) on a ring of `hair_ring_px` around
  // the upper `hair_rows` of the core are probable foreground, so that the colour model learns
  // the hair.
  int hair_ring_px = 5;
  float hair_rows = 0.6f;
  double hair_max_luma = 0.55;
  // Frame border marked as background: max(min, cols / divisor) wide, except within
  // `border_keep_px` (kernel diameter) of the core (the head may be cropped there).
  int border_band_min_px = 2;
  int border_band_divisor = 50;
  int border_keep_px = 9;
  int sure_erode_px = 5;   // the core eroded by this is sure foreground
  int coarse_open_px = 3;  // opening of GrabCut's result against stray pixels
  // Thin leaks: an opening of radius max(min, leak_radius x head rows) cuts structures thinner
  // than about 3% of the head's height.
  double leak_radius = 0.015;
  int leak_radius_min_px = 2;
  // Dark bays of the outline (a brow the cut ran round): a closing of `bay_close` of the head
  // height at 1 / bay_shrink resolution finds them; bays at least `bay_min_dark_share` dark
  // (below `bay_dark_luma` of the head's median) rejoin the head. Heads under
  // `bay_min_head_px` rows are left alone.
  int bay_min_head_px = 40;
  int bay_shrink = 4;
  double bay_close = 0.025;
  double bay_dark_luma = 0.55;
  double bay_min_dark_share = 0.3;
  // Refinement band half-width: at least this many work pixels (the coarse edge's error), and
  // the colour means over windows of `refine_window_bands` band widths, in a box padded by
  // `refine_pad_bands`.
  float refine_band_work_px = 1.5f;
  int refine_pad_bands = 3;
  int refine_window_bands = 4;
  // Edge confidence: colour contrast across the outline at +-`edge_probe_px` along the normal
  // (tangent over +-`edge_tangent_span` contour points), at about `edge_samples` points, as a
  // fraction of `edge_full_contrast` (RGB units); outlines under `edge_min_points` are none.
  int edge_min_points = 20;
  int edge_samples = 400;
  int edge_tangent_span = 3;
  float edge_probe_px = 3.0f;
  double edge_full_contrast = 60.0;
  // Profile-face cascade: run on at most `cascade_rows` rows (faces sought are at least
  // 1 / cascade_min_face_divisor of the image high, still above the cascade's 20-px window).
  double cascade_rows = 160.0;
  double cascade_scale_factor = 1.15;
  int cascade_min_neighbors = 4;
  int cascade_min_face_divisor = 8;
  // A region filling more than this of its bounding box is a background rectangle, not a head.
  double max_box_fill = 0.9;

  Status check() const;
};

// Facing direction and the view checks (cropped head, front view).
struct ProfileViewOptions {
  // Head rows: the widest row within `head_length_rows` of the region's height from the top is
  // the head's front-to-back length; x `head_height_per_length` (depth including the nose
  // against height, template and ICT) gives the head-height guess hb.
  float head_length_rows = 0.7f;
  float head_height_per_length = 1.15f;
  // Cropped: the head down to `crop_rows` of hb, opened with a disk of `crop_neck` of hb (at
  // least 2 px) so that leaks through narrow necks do not count, meets an edge over a run of
  // `crop_run` of hb (at least 3 px).
  float crop_rows = 0.75f;
  float crop_neck = 0.06f;
  float crop_run = 0.05f;
  // The opening runs on at most this many rows (its cost grows with the radius squared).
  int crop_max_rows = 240;
  // Nose band, of hb from the top: the rows whose protrusion decides the facing (background
  // blobs joined to the crown must not outvote the nose).
  float nose_band_top = 0.3f;
  float nose_band_bottom = 0.95f;
  // Smoothing of a side's outline for its protrusion, of hb (at least `protrusion_sigma_min_px`).
  float protrusion_sigma = 0.08f;
  float protrusion_sigma_min_px = 2.0f;
  // Skin test of an outline row: its colour `skin_inset` of hb inside (at least 2 px) within
  // `skin_max_chroma` Lab units of the face's median chroma and at least `skin_min_lightness`
  // of its lightness (dark brown hair has nearly the chroma of skin). A row that fails is
  // measured at its outermost run of `skin_run_px` skin pixels within `skin_reach` of hb.
  float skin_inset = 0.01f;
  int skin_inset_min_px = 2;
  float skin_max_chroma = 18.0f;
  float skin_min_lightness = 0.5f;
  float skin_reach = 0.25f;
  int skin_reach_min_px = 4;
  int skin_run_px = 3;
  // Sharp lead: rows `lead_step` of hb apart (at least 2 px); leads above `lead_max` of hb are
  // leaks; the lead must hold over (step / lead_hold_divisor) rows either side.
  float lead_step = 0.05f;
  float lead_max = 0.12f;
  int lead_hold_divisor = 8;
  // A lead decides the facing when it exceeds max(lead_min_px, lead_min of hb) and is
  // `lead_margin` times the other side's; otherwise the smoothed protrusion decides.
  float lead_min_px = 1.0f;
  float lead_min = 0.005f;
  float lead_margin = 1.33f;

  Status check() const;
};

// The outline chains and the midline points on them.
struct ProfileOutlineOptions {
  // The crown's flat run: outline points within this of hb of the highest (at least 1 px).
  float crown_flat = 0.004f;
  // A chain walking down from the top ends where it climbs back `walk_turn_back` of hb above
  // its lowest point (after `walk_min_steps` points) or reaches the bottom row.
  float walk_turn_back = 0.25f;
  int walk_min_steps = 10;
  int chain_side_points = 200;  // the first points of each chain that decide which is in front
  // Outline smoothing, of hb (at least `smooth_min_px`): in head heights, so that a larger
  // photo is not read at a finer scale.
  float smooth = 0.005f;
  float smooth_min_px = 1.5f;
  // Face luma (the skin test for the nose tip and skull top) from rows `face_rows_top` to
  // `face_rows_bottom` of hb; skin is at least `skin_min_luma` of it (hair is far darker).
  float face_rows_top = 0.4f;
  float face_rows_bottom = 0.8f;
  double skin_min_luma = 0.5;
  // Top of the skull searched within `skull_search` of hb of the top; points within
  // `skull_run_px` of the highest form its run.
  float skull_search = 0.25f;
  float skull_run_px = 1.0f;
  // Nose tip: the sharpest protrusion between `nose_rows_top` and `nose_rows_bottom` of hb, its
  // lead over rows `nose_step` of hb away (and twice that); the highest candidate scoring at
  // least `nose_candidate_share` of the best wins, the tip the most anterior point within
  // `nose_tip_window` steps of it.
  float nose_step = 0.05f;
  float nose_rows_top = 0.3f;
  float nose_rows_bottom = 0.85f;
  float nose_candidate_share = 0.5f;
  float nose_tip_window = 0.6f;
  float min_head_height_px = 8.0f;  // least head height (hh, hv) to measure priors in
  // Lip and chin candidates: local maxima of x within `lip_window` of hb (at least 2 points)
  // down to `lip_search` of hb below the tip, with a prominence of `lip_prominence` of hb, or
  // `flat_lip_prominence` when no lips were found (a flat upper lip bulges by a pixel at 800
  // rows). Crests that dip less than `crest_dip` of hb are one candidate.
  float lip_search = 0.5f;
  float lip_window = 0.015f;
  float lip_prominence = 0.003f;
  float flat_lip_prominence = 0.0005f;
  float crest_dip = 0.002f;
  // Assignment cost: a prominence of `prominence_unit` of hb is worth `prominence_weight`
  // squared tolerances of height.
  float prominence_weight = 2.0f;
  float prominence_unit = 0.01f;
  int height_tolerances = 3;  // candidates within this many tolerances of their prior
  // Pogonion: searched down to `chin_search` of hb below the fold, ending where the outline
  // turns back `chin_turn_back` of hb under the chin.
  float chin_search = 0.15f;
  float chin_turn_back = 0.1f;
  // Menton: searched down to `menton_search` of hb below the pogonion, ending at the neck
  // (`menton_neck` of hb behind the pogonion).
  float menton_search = 0.15f;
  float menton_neck = 0.15f;
  float neck_row_tolerance_px = 2.0f;  // a neck point must be this close to its row
  // Hairline: the colour `hair_inset` of head_h inside the outline differs from the skin by
  // `hair_min_lab` Lab units for `hair_run` of head_h (at least 3 points), most of the next
  // `hair_check` of head_h above is not skin (`hair_share`: a brow has skin above it), and it
  // lies at least `hair_min_above_glabella` of head_h above the glabella.
  float hair_inset = 0.03f;
  float hair_run = 0.03f;
  int hair_run_min = 3;
  float hair_min_lab = 25.0f;
  float hair_check = 0.08f;
  float hair_share = 0.6f;
  float hair_min_above_glabella = 0.05f;

  Status check() const;
};

// Mouth corner and ear, from local appearance.
struct ProfileSideOptions {
  // Mouth corner: the darkest row within `lip_line_reach` of head_h (at least 2 px) is traced
  // back from `lip_trace_start` to `lip_trace_end` of head_h behind the stomion while it stays
  // `lip_line_contrast` of its first darkness (at least `lip_line_min_dark` grey levels), with
  // gaps of at most `lip_line_max_gap` columns; the row follows by `lip_line_follow` per step.
  // It counts as seen when it reaches `lip_min_length` of head_h and ends within
  // `lip_prior_tolerance` of hv of the prior.
  float lip_line_reach = 0.02f;
  int lip_line_reach_min_px = 2;
  float lip_trace_start = 0.02f;
  float lip_trace_end = 0.2f;
  float lip_line_min_dark = 4.0f;
  float lip_line_contrast = 0.35f;
  float lip_line_follow = 0.2f;
  int lip_line_max_gap = 3;
  float lip_min_length = 0.04f;
  float lip_prior_tolerance = 0.035f;
  // Ear: the box moves up to `ear_reach` of head_h and scales by `ear_scales` to the strongest
  // edge texture (energy over the root of the area), with a gentle pull to the prior
  // (`ear_prior_pull` at the reach); it counts as seen when `ear_seen_gain` times the prior
  // box's energy. Edges within `ear_inset_px` (kernel diameter) of the mask's edge do not count.
  float ear_reach = 0.08f;
  int ear_steps = 10;  // search steps over the reach
  std::array<float, 4> ear_scales = {0.8f, 0.9f, 1.0f, 1.1f};
  double ear_prior_pull = 0.3;
  double ear_seen_gain = 1.3;
  int ear_inset_px = 7;
  float min_face_height_px = 4.0f;  // least face height F, and least ear length, px

  Status check() const;
};

// A rectangle of the face frame: a forward of the nasion, d below it, in face heights F.
struct FaceWindow {
  float a0, a1, d0, d1;
};

// Eye and brow on the visible side, from appearance (landmarks/internal/profile_eye.h).
struct ProfileEyeOptions {
  float min_face_height_px = 8.0f;  // below this F the eye is too small to read
  // Reference skin: the cheekbone below and behind the eye (below the brow hair, above a
  // beard); at least `skin_min_pixels`, lit (intensity `skin_min_intensity`) and coloured
  // (chroma `skin_min_chroma`), or there is no colour to tell the eye by.
  FaceWindow skin_window = {-0.30f, -0.12f, 0.20f, 0.32f};
  int skin_min_pixels = 20;
  float skin_min_intensity = 25.0f;
  float skin_min_chroma = 0.015f;
  int inside_erode_px = 5;  // pixels this close to the mask's edge are not read
  // A blob's extreme points: the mean of its pixels within this of F of the extreme.
  float extreme_band = 0.01f;
  // Eye white: about grey (under `white_max_chroma` of the skin's chroma) and not dark (over
  // `white_min_intensity` of its intensity) in the window behind the nasion below the brow;
  // the largest blob at least `white_min_side` F square and at most 1 / divisor of the window.
  FaceWindow eye_window = {-0.32f, -0.04f, -0.04f, 0.22f};
  float white_min_intensity = 0.55f;
  float white_max_chroma = 0.45f;
  float white_min_side = 0.02f;
  float white_max_window_divisor = 6.0f;
  // Top of the eye when no eye white is seen, F below the nasion (the brow window ends there).
  float eye_top_default = 0.03f;
  // Brow: pixels under `brow_max_intensity` of the skin's in the window above the eye (ending
  // `brow_eye_gap` F above the eye's top), closed by `brow_close_px` across hairs' gaps; a blob
  // of at least `brow_min_area` F^2, `brow_min_length` F long, arched under `brow_max_arch` F
  // and under `brow_max_arch_ratio` of its length, clear of the window's top and rear edges
  // by `brow_edge_clear` F (hair over the forehead runs out of the window).
  FaceWindow brow_window = {-0.40f, 0.03f, -0.30f, 0.08f};
  float brow_eye_gap = 0.01f;
  float brow_max_intensity = 0.6f;
  int brow_close_px = 3;
  float brow_min_area = 0.0005f;
  float brow_min_length = 0.08f;
  float brow_max_arch = 0.2f;
  float brow_max_arch_ratio = 0.8f;
  float brow_edge_clear = 0.01f;

  Status check() const;
};

// Skin, hair and other labels of the head mask, and the yaw estimate's range.
struct ProfileLabelOptions {
  // The skin model (cheek window pixels, the eye stage's skin window) needs this many pixels.
  int min_reference_pixels = 30;
  // Skin: chromaticity (r, g over R + G + B, which shading does not change) within
  // `skin_max_spreads` robust spreads of the cheek's (spreads at least `min_chroma_spread`: a
  // rendered or smooth face has almost none) and within `skin_max_chroma` of it (skin against
  // orange or khaki differs by 0.03 and more), intensity at least `skin_min_lightness` of the
  // cheek's (the face's shaded side). Dark brown hair has nearly skin's chromaticity and is told
  // by its intensity; on a greyscale photo intensity is all there is.
  float min_chroma_spread = 0.006f;
  float skin_max_spreads = 4.0f;
  float skin_max_chroma = 0.04f;
  float skin_min_lightness = 0.45f;
  // Hair: not skin and darker (intensity) than `hair_max_lightness` of the cheek, above the neck.
  // Grey or blond hair of the skin's lightness is not told from clothing (both "other").
  float hair_max_lightness = 0.8f;
  // Skin parts smaller than this fraction of the largest and away from it are not skin
  // (skin-coloured pixels in hair, clutter of a skin-like hue).
  float min_skin_part = 0.02f;
  // Smaller skin parts within this of hv of the largest are skin too (the scalp between
  // strands, skin between beard hairs): a third of the hair's usual thickness over the crown.
  float skin_part_reach = 0.01f;
  // An outline point's label: the majority over head pixels within this of hb (at least 2 px).
  float outline_window = 0.01f;
  // The yaw estimate is clamped to this range, degrees (beyond it the eye is hidden or the
  // view is not a profile).
  float yaw_min_deg = 45.0f;
  float yaw_max_deg = 120.0f;

  Status check() const;
};

// Confidences of the reported points, as factors of the segmentation confidence: outline
// extrema are as sure as the outline; points defined by a deepest point or a prior less so;
// points from appearance with priors least.
struct ProfileConfidences {
  float nasion = 0.9f;
  float glabella = 0.8f;
  float lip = 0.9f;           // labrale superius / inferius and subnasale, lips found
  float lip_fallback = 0.3f;  // the lips at their prior heights
  float subnasale_fallback = 0.4f;
  float stomion = 0.8f;
  float chin = 0.9f;  // a pogonion that is a local maximum
  // A chin without a local maximum: the most anterior point below the labiomental fold, less
  // certain than a peak, still above the pipeline's 0.5 cut.
  float receding_chin = 0.6f;
  float menton = 0.8f;
  float neck = 0.8f;
  float hairline = 0.5f;
  float forehead = 0.7f;
  // A traced mouth corner is as sure as the eye corner (it reaches the fit, not the profile
  // alignment, which takes 0.7 and above); an untraced one is the prior.
  float mouth_corner = 0.6f;
  float mouth_corner_prior = 0.2f;
  float eye = 0.6f;  // canthus, lids and brow end: below the alignment's 0.7
  float ear_seen = 0.35f;
  float ear_prior = 0.2f;
  float jaw_angle = 0.15f;  // gonion: no silhouette signature, a prior only
  // Top and back of the skull on hair: the hair's outline, not the skull's (the fit takes the
  // cranium under hair from its prior); below the pipeline's 0.5 cut.
  float on_hair = 0.3f;

  Status check() const;
};

// A head too small in the photo for the coarse segmentation (under about a fifth of its
// height: a side photo taken from a distance) is read again on a crop around its skin, found at
// a finer scale than the coarse segmentation's. The crop's read counts only when it finds the
// visible eye (profile_landmarks.cpp, readSmallHead).
struct ProfileSmallHeadOptions {
  bool enabled = true;
  int search_rows = 600;    // rows of the image the skin part is sought on
  int min_core_rows = 12;   // a skin part fewer rows high (at search_rows) is no head
  float crop_sides = 3.0f;  // the crop's side, x the skin part's larger side
  Status check() const;
};

struct ProfileOptions {
  int work_height = 200;           // rows of the coarse segmentation image (aspect kept)
  int grabcut_iterations = 4;      // coarse GrabCut iterations
  bool refine_edges = true;        // full-resolution GrabCut in a band around the edge
  int refine_band_px = 4;          // half-width of that band, full-resolution pixels
  bool use_cascade = true;         // seed with models/haarcascades/haarcascade_profileface.xml
  float min_head_fraction = 0.2f;  // head height / image height below which: NO_HEAD
  float min_confidence = 0.15f;    // segmentation confidence below which: NO_HEAD
  // Mirror-IoU of the head above which: WRONG_VIEW (a front view is nearly symmetric about its
  // centre column, a profile is not even when the head nods).
  float max_symmetry = 0.95f;
  // Nose tip ahead of its smoothed outline / head height; less means WRONG_VIEW.
  float min_nose_protrusion = 0.02f;
  int crop_margin_px = 1;  // head pixels this close to the top/left/right edge: HEAD_CROPPED
  // A photo read as no head is read once more with the wide skin bounds
  // (ProfileSegmentationOptions::wide_skin_*): the first read's box misses faces under
  // coloured light.
  bool retry_wide_skin = true;
  // A read that finds no visible eye is read again with the other facing, and that read is
  // taken when it finds the eye (profile_landmarks.cpp, readProfile).
  bool facing_eye_check = true;

  ProfileSegmentationOptions segmentation;
  ProfileSmallHeadOptions small_head;
  ProfileViewOptions view;
  ProfileOutlineOptions outline;
  ProfileSideOptions side;
  ProfileEyeOptions eye;
  ProfileLabelOptions labels;
  ProfileConfidences confidence;
  AnthropometricPriors priors;

  // Checks every field, the nested structs' included.
  Status check() const;
};

}  // namespace ph

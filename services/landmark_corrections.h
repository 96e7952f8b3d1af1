#pragma once
// Landmarks a reviewer placed by hand, applied over the detected ones before the fit ("correct
// landmarks and refit"). File format (JSON), positions in pixels of the *original* photo as
// the reviewer sees it (upright, after the EXIF orientation), independent of the resolution
// the pipeline decodes at:
//   {"schema": "photohead.landmarks/1",
//    "front":   [{"id": "ibug.8", "x": 512.0, "y": 900.5}, ...],
//    "profile": [{"id": "fdp.9.3", "x": 300, "y": 610, "confidence": 1.0}, ...]}
// Ids: front takes "ibug.N" (0..67) and "fdp.G.I"; profile takes "fdp.G.I" and "profile.X".
// A corrected id replaces the detected landmark of that id or, if the detector gave none, is
// added; "confidence" defaults to 1. Correcting an iBUG point re-derives the front FDP points
// from the corrected 68 (explicit FDP corrections still win).

#include <filesystem>
#include <string>

#include "core/error.h"
#include "core/landmarks.h"

namespace ph {

struct LandmarkCorrections {
  Landmarks2D front;    // original front-photo pixels
  Landmarks2D profile;  // original profile-photo pixels

  bool empty() const { return front.empty() && profile.empty(); }
};

// Errors: IO_ERROR (unreadable), PARSE_ERROR (not JSON, wrong shape, unknown or duplicate id,
// non-finite or negative position, confidence outside 0..1).
Expected<LandmarkCorrections> readLandmarkCorrections(const std::filesystem::path& path);
Expected<LandmarkCorrections> parseLandmarkCorrections(const std::string& json_text,
                                                       const std::string& source = "corrections");

// Replaces or adds each correction in `landmarks` by id; positions are multiplied by `scale`
// (decoded / original pixels). Returns how many ids were corrected.
int applyCorrections(const Landmarks2D& corrections, float scale, Landmarks2D& landmarks);

}  // namespace ph

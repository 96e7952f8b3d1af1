#include "rig/fapu.h"

#include <string>

namespace ph::rig {

float Fapu::unitSize(FapUnit unit) const {
  switch (unit) {
    case FapUnit::kMNS:
      return mns0 / 1024.0f;
    case FapUnit::kMW:
      return mw0 / 1024.0f;
    case FapUnit::kES:
      return es0 / 1024.0f;
    case FapUnit::kENS:
      return ens0 / 1024.0f;
    case FapUnit::kIRISD:
      return irisd0 / 1024.0f;
    case FapUnit::kAU:
      return kAngleUnit;
    case FapUnit::kNone:
      return 0.0f;
  }
  return 0.0f;
}

Expected<Fapu> computeFapu(const Landmarks3D& fdp) {
  auto get = [&](const char* id, Vec3f* out) -> bool {
    const Landmark3D* l = findLandmark(fdp, std::string("fdp.") + id);
    if (l) *out = l->position;
    return l != nullptr;
  };
  Vec3f p35, p36, p31, p33, p32, p34, p915, p22, a, b;
  for (auto [id, out] : {std::pair{"3.5", &p35},
                         {"3.6", &p36},
                         {"3.1", &p31},
                         {"3.3", &p33},
                         {"3.2", &p32},
                         {"3.4", &p34},
                         {"9.15", &p915},
                         {"2.2", &p22}})
    if (!get(id, out))
      return makeError(ErrorCode::kInvalidArgument,
                       std::string("FAPU needs FDP point fdp.") + id + ", which the head lacks");
  if (!(get("8.3", &a) && get("8.4", &b)) && !(get("2.4", &a) && get("2.5", &b)))
    return makeError(ErrorCode::kInvalidArgument,
                     "FAPU needs the lip corners fdp.8.3/8.4 or fdp.2.4/2.5, which the head lacks");
  Fapu f;
  f.es0 = (p35 - p36).norm();
  f.irisd0 = 0.5f * ((p31 - p33).norm() + (p32 - p34).norm());
  const float eye_y = 0.5f * (p35.y() + p36.y());
  f.ens0 = eye_y - p915.y();
  f.mns0 = p915.y() - p22.y();
  f.mw0 = (a - b).norm();
  for (auto [name, v] : {std::pair{"ES0", f.es0},
                         {"IRISD0", f.irisd0},
                         {"ENS0", f.ens0},
                         {"MNS0", f.mns0},
                         {"MW0", f.mw0}})
    if (!(v > 1e-6f))
      return makeError(ErrorCode::kInvalidArgument,
                       std::string("FAPU ") + name + " is not positive on this head (" +
                           std::to_string(v) + "); check the FDP points");
  return f;
}

}  // namespace ph::rig

#pragma once
// How much of each person's identity a fit recovers, over many people: per identity mode,
// Pearson's r of the fitted coefficient against the true one, and the least-squares slope of
// the true on the fitted (1: calibrated; under 1: the fit moves the coefficient further than
// its photos justify). bench/realistic/summarise.py computes the same from its JSONL.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace ph::bench {

constexpr size_t kMinRecoveryPeople = 10;  // a correlation over fewer says little

struct IdentityRecovery {
  double mean_r = 0, mean_slope = 0;  // over the modes measured
  int modes = 0;                      // 0: too few people or modes
};

// fitted[i], truth[i]: person i's coefficients (unit variance, the same modes in the same
// order). Modes first..last inclusive; mode 0 is mostly the head's size, which the cameras
// absorb. Needs at least kMinRecoveryPeople people (fewer: modes 0).
inline IdentityRecovery identityRecovery(const std::vector<std::vector<float>>& fitted,
                                         const std::vector<std::vector<float>>& truth,
                                         int first = 1, int last = 19) {
  IdentityRecovery out;
  const size_t n = std::min(fitted.size(), truth.size());
  if (n < kMinRecoveryPeople) return out;
  for (int m = first; m <= last; ++m) {
    bool all = true;
    for (size_t i = 0; i < n; ++i)
      all = all && int(fitted[i].size()) > m && int(truth[i].size()) > m;
    if (!all) break;
    double mf = 0, mt = 0;
    for (size_t i = 0; i < n; ++i) mf += fitted[i][size_t(m)], mt += truth[i][size_t(m)];
    mf /= double(n), mt /= double(n);
    double sft = 0, sff = 0, stt = 0, ff = 0, ft = 0;
    for (size_t i = 0; i < n; ++i) {
      const double f = fitted[i][size_t(m)], t = truth[i][size_t(m)];
      sft += (f - mf) * (t - mt), sff += (f - mf) * (f - mf), stt += (t - mt) * (t - mt);
      ff += f * f, ft += f * t;
    }
    out.mean_r += sff > 0 && stt > 0 ? sft / std::sqrt(sff * stt) : 0.0;
    out.mean_slope += ff > 0 ? ft / ff : 0.0;
    ++out.modes;
  }
  if (out.modes > 0) out.mean_r /= out.modes, out.mean_slope /= out.modes;
  return out;
}

}  // namespace ph::bench

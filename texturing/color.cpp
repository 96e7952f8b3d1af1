#include "texturing/color.h"

#include <cmath>
#include <numbers>

namespace ph {
namespace {

constexpr double kPi = std::numbers::pi;
// D65 reference white for the 2 degree observer, Y normalised to 1.
constexpr double kXn = 0.95047, kYn = 1.0, kZn = 1.08883;

double srgbToLinear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}
double linearToSrgb(double c) {
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(std::max(c, 0.0), 1.0 / 2.4) - 0.055;
}
// CIE f(t) with the linear segment below (6/29)^3.
double labF(double t) {
  constexpr double d = 6.0 / 29.0;
  return t > d * d * d ? std::cbrt(t) : t / (3.0 * d * d) + 4.0 / 29.0;
}
double labFInv(double t) {
  constexpr double d = 6.0 / 29.0;
  return t > d ? t * t * t : 3.0 * d * d * (t - 4.0 / 29.0);
}
double deg(double rad) { return rad * 180.0 / kPi; }
double rad(double deg) { return deg * kPi / 180.0; }

}  // namespace

Lab srgbToLab(const Vec3f& rgb) {
  const double r = srgbToLinear(rgb.x()), g = srgbToLinear(rgb.y()), b = srgbToLinear(rgb.z());
  // IEC 61966-2-1 primaries.
  const double x = 0.4124564 * r + 0.3575761 * g + 0.1804375 * b;
  const double y = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
  const double z = 0.0193339 * r + 0.1191920 * g + 0.9503041 * b;
  const double fx = labF(x / kXn), fy = labF(y / kYn), fz = labF(z / kZn);
  return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

Lab srgb8ToLab(const uint8_t* rgb) {
  return srgbToLab(Vec3f(rgb[0] / 255.0f, rgb[1] / 255.0f, rgb[2] / 255.0f));
}

Vec3f labToSrgb(const Lab& lab) {
  const double fy = (lab.l + 16.0) / 116.0;
  const double x = kXn * labFInv(fy + lab.a / 500.0);
  const double y = kYn * labFInv(fy);
  const double z = kZn * labFInv(fy - lab.b / 200.0);
  const double r = 3.2404542 * x - 1.5371385 * y - 0.4985314 * z;
  const double g = -0.9692660 * x + 1.8760108 * y + 0.0415560 * z;
  const double b = 0.0556434 * x - 0.2040259 * y + 1.0572252 * z;
  return Vec3f(float(linearToSrgb(r)), float(linearToSrgb(g)), float(linearToSrgb(b)));
}

double ciede2000(const Lab& x, const Lab& y) {
  // Step 1: a' rescaled by G so that near-neutral colours get the right hue spacing.
  const double c1 = std::hypot(x.a, x.b), c2 = std::hypot(y.a, y.b);
  const double c_mean = 0.5 * (c1 + c2);
  const double c7 = std::pow(c_mean, 7.0);
  constexpr double k25_7 = 6103515625.0;  // 25^7
  const double g = 0.5 * (1.0 - std::sqrt(c7 / (c7 + k25_7)));
  const double a1 = (1.0 + g) * x.a, a2 = (1.0 + g) * y.a;
  const double cp1 = std::hypot(a1, x.b), cp2 = std::hypot(a2, y.b);
  auto hue = [](double b, double a) {
    if (b == 0.0 && a == 0.0) return 0.0;
    double h = deg(std::atan2(b, a));
    return h < 0.0 ? h + 360.0 : h;
  };
  const double h1 = hue(x.b, a1), h2 = hue(y.b, a2);

  // Step 2: differences; the hue difference takes the short way round the circle.
  const double dl = y.l - x.l;
  const double dc = cp2 - cp1;
  const bool achromatic = cp1 * cp2 == 0.0;
  double dh = 0.0;
  if (!achromatic) {
    dh = h2 - h1;
    if (dh > 180.0)
      dh -= 360.0;
    else if (dh < -180.0)
      dh += 360.0;
  }
  const double d_big_h = 2.0 * std::sqrt(cp1 * cp2) * std::sin(rad(dh / 2.0));

  // Step 3: weighting functions at the mean lightness, chroma and hue.
  const double l_mean = 0.5 * (x.l + y.l);
  const double cp_mean = 0.5 * (cp1 + cp2);
  double h_mean = h1 + h2;
  if (!achromatic) {
    if (std::abs(h1 - h2) > 180.0) h_mean += (h_mean < 360.0) ? 360.0 : -360.0;
    h_mean *= 0.5;
  }
  const double t = 1.0 - 0.17 * std::cos(rad(h_mean - 30.0)) + 0.24 * std::cos(rad(2.0 * h_mean)) +
                   0.32 * std::cos(rad(3.0 * h_mean + 6.0)) -
                   0.20 * std::cos(rad(4.0 * h_mean - 63.0));
  const double d_theta = 30.0 * std::exp(-std::pow((h_mean - 275.0) / 25.0, 2.0));
  const double cp7 = std::pow(cp_mean, 7.0);
  const double rc = 2.0 * std::sqrt(cp7 / (cp7 + k25_7));
  const double l50 = (l_mean - 50.0) * (l_mean - 50.0);
  const double sl = 1.0 + 0.015 * l50 / std::sqrt(20.0 + l50);
  const double sc = 1.0 + 0.045 * cp_mean;
  const double sh = 1.0 + 0.015 * cp_mean * t;
  const double rt = -std::sin(rad(2.0 * d_theta)) * rc;
  const double tl = dl / sl, tc = dc / sc, th = d_big_h / sh;
  return std::sqrt(tl * tl + tc * tc + th * th + rt * tc * th);
}

}  // namespace ph

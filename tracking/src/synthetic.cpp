// SPDX-License-Identifier: MIT
// Analytic, anti-aliased rendering of steel balls and a smooth test flow (see synthetic.hpp for the model).
#include "grainflow/tracking/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include <opencv2/imgproc.hpp>

#include "grainflow/core/errors.hpp"

namespace grainflow::tracking {
namespace {

// Brightness of one ball minus the background at offset (dx, dy) from its centre, inside the disc.
struct BallProfile {
  double inv_r2, base, rim, hs, hx, hy, inv_2sh2, bg;
  double diffuse(double dx, double dy) const { return base * (1.0 - rim * (dx * dx + dy * dy) * inv_r2) - bg; }
  double highlight(double dx, double dy) const {
    const double ex = dx - hx, ey = dy - hy;
    return hs * std::exp(-(ex * ex + ey * ey) * inv_2sh2);
  }
  double operator()(double dx, double dy) const { return diffuse(dx, dy) + highlight(dx, dy); }
};

void validate(const BallLook& look, const SensorParams& sensor, int width_px, int height_px) {
  if (width_px < 1 || height_px < 1)
    throw InputError("render_balls: image size must be at least 1 x 1 px (got " + std::to_string(width_px) + " x " +
                     std::to_string(height_px) + ")");
  if (sensor.bit_depth != 0 && sensor.bit_depth != 8 && sensor.bit_depth != 16)
    throw InputError("render_balls: bit_depth must be 8, 16 or 0 (no quantisation), got " +
                     std::to_string(sensor.bit_depth));
  if (sensor.supersampling < 1 || sensor.supersampling > 64)
    throw InputError("render_balls: supersampling must be in 1..64, got " + std::to_string(sensor.supersampling));
  if (!(sensor.noise_sigma >= 0) || !(sensor.blur_sigma_px >= 0))
    throw InputError("render_balls: noise_sigma and blur_sigma_px must be >= 0");
  if (!(look.highlight_sigma > 0)) throw InputError("render_balls: highlight_sigma must be > 0 (in radii)");
}

/// Adds ball `d` (profile `p`, background subtracted) to `acc`: pixels wholly inside take 2 × 2 samples, pixels
/// the rim crosses `ns` × `ns`.
void paint_ball(cv::Mat& acc, const Disc& d, const BallProfile& p, int ns) {
  const int ni = std::min(2, ns);  // interiors are smooth: 2 x 2 samples suffice
  const double r = d.radius_px;
  const int x0 = std::max(0, int(std::floor(d.x_px - r - 1))),
            x1 = std::min(acc.cols - 1, int(std::ceil(d.x_px + r + 1)));
  const int y0 = std::max(0, int(std::floor(d.y_px - r - 1))),
            y1 = std::min(acc.rows - 1, int(std::ceil(d.y_px + r + 1)));
  const double half_diag = 0.7072;
  const double r_in = r - half_diag, r_out = r + half_diag;
  for (int py = y0; py <= y1; ++py) {
    double* row = acc.ptr<double>(py);
    for (int px = x0; px <= x1; ++px) {
      const double dx = px - d.x_px, dy = py - d.y_px;
      const double dist = std::hypot(dx, dy);
      if (dist >= r_out) continue;
      if (dist <= r_in) {  // wholly inside: the profile is smooth, 2 × 2 samples
        double sum = 0.0;
        for (int sy = 0; sy < ni; ++sy)
          for (int sx = 0; sx < ni; ++sx) sum += p(dx + (sx + 0.5) / ni - 0.5, dy + (sy + 0.5) / ni - 0.5);
        row[px] += sum / double(ni * ni);
        continue;
      }
      // Crossed by the rim: ns × ns samples. Where the highlight is faint there (< 1e-3 of its peak, as for
      // any highlight well inside the ball) it is taken once at the pixel centre times the coverage, which
      // spares the exp per sample at an error below 1e-3 · highlight · 0.5 px · gradient (< 1e-6 of full scale
      // for the default look).
      const double h_centre = p.highlight(dx, dy);
      const bool faint = h_centre <= 1e-3 * p.hs;
      int inside = 0;
      double sum = 0.0;
      for (int sy = 0; sy < ns; ++sy) {
        const double oy = dy + (sy + 0.5) / ns - 0.5;
        for (int sx = 0; sx < ns; ++sx) {
          const double ox = dx + (sx + 0.5) / ns - 0.5;
          if (ox * ox + oy * oy > r * r) continue;
          ++inside;
          sum += faint ? p.diffuse(ox, oy) : p(ox, oy);
        }
      }
      if (faint) sum += inside * h_centre;
      row[px] += sum / double(ns * ns);
    }
  }
}

/// Darkens `acc` radially by `vignetting` at the corners (quadratic in the distance from the centre).
void vignette(cv::Mat& acc, double vignetting) {
  const double cx = 0.5 * (acc.cols - 1), cy = 0.5 * (acc.rows - 1);
  const double hd2 = std::max(1e-12, cx * cx + cy * cy);
  for (int py = 0; py < acc.rows; ++py) {
    double* row = acc.ptr<double>(py);
    for (int px = 0; px < acc.cols; ++px)
      row[px] *= 1.0 - vignetting * ((px - cx) * (px - cx) + (py - cy) * (py - cy)) / hd2;
  }
}

/// The sensor's reading of the light `acc`: noise (drawn from `rng`), clipping to [0, 1] and quantisation.
Image read_out(const cv::Mat& acc, const SensorParams& sensor, std::mt19937_64& rng,
               std::normal_distribution<double>& unit) {
  Image out(acc.cols, acc.rows);
  const double levels = sensor.bit_depth == 0 ? 0.0 : std::pow(2.0, sensor.bit_depth) - 1.0;
  for (int py = 0; py < acc.rows; ++py) {
    const double* row = acc.ptr<double>(py);
    for (int px = 0; px < acc.cols; ++px) {
      double v = row[px];
      if (sensor.noise_sigma > 0) v += sensor.noise_sigma * unit(rng);
      v = std::clamp(v, 0.0, 1.0);
      if (levels > 0) v = std::round(v * levels) / levels;
      out.at(px, py) = float(v);
    }
  }
  return out;
}

}  // namespace

Image render_balls(const std::vector<Disc>& discs, int width_px, int height_px, const BallLook& look,
                   const SensorParams& sensor, std::uint64_t seed) {
  validate(look, sensor, width_px, height_px);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  cv::Mat acc(height_px, width_px, CV_64F, cv::Scalar(0.0));
  const double bg = look.background_grey;
  for (const Disc& d : discs) {
    double jb = 1.0, jh = 1.0;
    if (look.brightness_jitter > 0) {
      jb = std::max(0.0, 1.0 + look.brightness_jitter * unit(rng));
      jh = std::max(0.0, 1.0 + look.brightness_jitter * unit(rng));
    }
    const double r = d.radius_px;
    if (!(r > 0)) continue;
    const BallProfile p{1.0 / (r * r),
                        look.base_grey * jb,
                        look.rim_darkening,
                        look.highlight_strength * jh,
                        look.light_dir_x * r * look.highlight_offset_scale,
                        look.light_dir_y * r * look.highlight_offset_scale,
                        1.0 / (2.0 * std::pow(look.highlight_sigma * r, 2)),
                        bg};
    paint_ball(acc, d, p, sensor.supersampling);
  }
  acc += bg;
  if (look.vignetting != 0.0) vignette(acc, look.vignetting);
  if (look.dark_on_bright) acc = 1.0 - acc;
  if (sensor.blur_sigma_px > 0)
    cv::GaussianBlur(acc, acc, cv::Size(0, 0), sensor.blur_sigma_px, sensor.blur_sigma_px, cv::BORDER_REFLECT);
  return read_out(acc, sensor, rng, unit);
}

Image render_flat_discs(const std::vector<Disc>& discs, const std::vector<double>& greys, int width_px, int height_px,
                        const FlatDiscLook& look, const SensorParams& sensor, std::uint64_t seed) {
  validate(BallLook{}, sensor, width_px, height_px);
  if (!greys.empty() && greys.size() != discs.size())
    throw InputError("render_flat_discs: greys must be empty or hold one value per disc (" +
                     std::to_string(discs.size()) + "), not " + std::to_string(greys.size()));
  Image out(width_px, height_px, float(look.background_grey));
  const int ns = 8;
  for (std::size_t k = 0; k < discs.size(); ++k) {
    const Disc& d = discs[k];
    const double r = d.radius_px, g = greys.empty() ? look.disc_grey : greys[k];
    if (!(r > 0)) continue;
    const int x0 = std::max(0, int(std::floor(d.x_px - r - 1))),
              x1 = std::min(width_px - 1, int(std::ceil(d.x_px + r + 1)));
    const int y0 = std::max(0, int(std::floor(d.y_px - r - 1))),
              y1 = std::min(height_px - 1, int(std::ceil(d.y_px + r + 1)));
    for (int py = y0; py <= y1; ++py)
      for (int px = x0; px <= x1; ++px) {
        const double dx = px - d.x_px, dy = py - d.y_px, dist = std::hypot(dx, dy);
        double cover;
        if (dist >= r + 0.7072) continue;
        if (dist <= r - 0.7072) {
          cover = 1.0;
        } else {
          int inside = 0;
          for (int sy = 0; sy < ns; ++sy)
            for (int sx = 0; sx < ns; ++sx) {
              const double ox = dx + (sx + 0.5) / ns - 0.5, oy = dy + (sy + 0.5) / ns - 0.5;
              inside += ox * ox + oy * oy <= r * r;
            }
          cover = double(inside) / (ns * ns);
        }
        float& v = out.at(px, py);
        v = float((1.0 - cover) * v + cover * g);
      }
  }
  for (int py = 0; py < height_px; ++py)
    for (int px = 0; px < width_px; ++px) {
      const double ill = 1.0 + look.background_variation *
                                   std::sin(2.0 * std::numbers::pi * (1.3 * px / width_px) + 0.7) *
                                   std::cos(2.0 * std::numbers::pi * (0.9 * py / height_px) + 0.3);
      out.at(px, py) = float(out.at(px, py) * ill);
    }
  apply_sensor(out, sensor, seed);
  return out;
}

void apply_sensor(Image& image, const SensorParams& sensor, std::uint64_t seed) {
  validate(BallLook{}, sensor, image.width, image.height);
  if (image.pixels.size() != std::size_t(image.width) * std::size_t(image.height))
    throw InputError("apply_sensor: the image's pixel count does not match width x height");
  if (sensor.blur_sigma_px > 0) {
    cv::Mat m(image.height, image.width, CV_32F, image.pixels.data());
    cv::GaussianBlur(m, m, cv::Size(0, 0), sensor.blur_sigma_px, sensor.blur_sigma_px, cv::BORDER_REFLECT);
  }
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  const double levels = sensor.bit_depth == 0 ? 0.0 : std::pow(2.0, sensor.bit_depth) - 1.0;
  for (float& p : image.pixels) {
    double v = p;
    if (sensor.noise_sigma > 0) v += sensor.noise_sigma * unit(rng);
    v = std::clamp(v, 0.0, 1.0);
    if (levels > 0) v = std::round(v * levels) / levels;
    p = float(v);
  }
}

void FlowField::velocity(double x, double y, double& u, double& v) const {
  u = u_px + shear_per_frame * (y - y0_px);
  v = v_px;
  if (swirl_amplitude_px != 0.0 && swirl_wavelength_px > 0.0) {
    const double k = 2.0 * std::numbers::pi / swirl_wavelength_px;
    // ψ = A/k · sin(kx) sin(ky): u = ∂ψ/∂y, v = −∂ψ/∂x (divergence-free).
    u += swirl_amplitude_px * std::sin(k * x) * std::cos(k * y);
    v -= swirl_amplitude_px * std::cos(k * x) * std::sin(k * y);
  }
}

Disc FlowField::advect(const Disc& d, double frames) const {
  const int steps = std::max(1, int(std::ceil(std::abs(frames) / 0.25)));
  const double h = frames / steps;
  double x = d.x_px, y = d.y_px;
  for (int s = 0; s < steps; ++s) {
    double u1, v1, u2, v2, u3, v3, u4, v4;
    velocity(x, y, u1, v1);
    velocity(x + 0.5 * h * u1, y + 0.5 * h * v1, u2, v2);
    velocity(x + 0.5 * h * u2, y + 0.5 * h * v2, u3, v3);
    velocity(x + h * u3, y + h * v3, u4, v4);
    x += h / 6.0 * (u1 + 2 * u2 + 2 * u3 + u4);
    y += h / 6.0 * (v1 + 2 * v2 + 2 * v3 + v4);
  }
  return Disc{x, y, d.radius_px};
}

std::vector<Disc> advect(const std::vector<Disc>& discs, const FlowField& flow, double frames) {
  std::vector<Disc> out;
  out.reserve(discs.size());
  for (const Disc& d : discs) out.push_back(flow.advect(d, frames));
  return out;
}

}  // namespace grainflow::tracking

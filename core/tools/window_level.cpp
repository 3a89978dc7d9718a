#include "core/tools/window_level.h"

#include <algorithm>
#include <cmath>

namespace trusmesh {

std::uint8_t WindowLevel::grey(float v) const {
  if (!(v == v)) return 0;  // NaN: outside the volume
  const double g = (static_cast<double>(v) - (level - 0.5 * window)) * (255.0 / window);
  if (g <= 0) return 0;
  if (g >= 255) return 255;
  return static_cast<std::uint8_t>(g + 0.5);
}

void WindowLevel::apply(const float* values, std::size_t n, std::vector<std::uint8_t>& out) const {
  out.resize(n);
  apply(values, n, out.data());
}

void WindowLevel::apply(const float* values, std::size_t n, std::uint8_t* out) const {
  const double lo = level - 0.5 * window, scale = 255.0 / window;
  for (std::size_t i = 0; i < n; ++i) {
    const float v = values[i];
    if (!(v == v)) {
      out[i] = 0;
      continue;
    }
    const double g = (static_cast<double>(v) - lo) * scale;
    out[i] = g <= 0 ? 0 : g >= 255 ? 255 : static_cast<std::uint8_t>(g + 0.5);
  }
}

void WindowLevel::set_window(double w, double min_window) { window = std::max(w, min_window); }

WindowLevel window_level_from_range(double lo, double hi) {
  WindowLevel wl;
  wl.window = std::max(hi - lo, 1e-6);
  wl.level = 0.5 * (lo + hi);
  return wl;
}

WindowLevel window_level_from_percentiles(const std::vector<float>& samples, double lo, double hi,
                                          const WindowLevel& fallback) {
  std::vector<float> v;
  v.reserve(samples.size());
  for (float s : samples)
    if (std::isfinite(s)) v.push_back(s);
  if (v.empty()) return fallback;
  auto quantile = [&](double q) {
    const std::size_t k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * (v.size() - 1) + 0.5);
    std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
    return static_cast<double>(v[k]);
  };
  const double a = quantile(lo), b = quantile(hi);
  return window_level_from_range(std::min(a, b), std::max(a, b));
}

void WindowLevelTool::push(const Eigen::Vector2d& screen, const WindowLevel& current, double range) {
  active_ = true;
  start_ = screen;
  start_wl_ = current;
  range_ = range > 0 ? range : 255;
}

WindowLevel WindowLevelTool::drag(const Eigen::Vector2d& screen) const {
  const Eigen::Vector2d d = screen - start_;
  const double per_px = range_ / sensitivity_px;
  WindowLevel wl = start_wl_;
  wl.set_window(start_wl_.window + d.x() * per_px, 1e-3 * range_);
  wl.level = start_wl_.level + d.y() * per_px;
  return wl;
}

}  // namespace trusmesh

// core/tools/window_level.h — grey-level window/level: the mapping from image
// intensities to displayed grey values, its automatic setting and the drag
// tool that changes it. No Qt, no VTK.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace trusmesh {

/// Intensities in [level - window/2, level + window/2] map linearly onto
/// grey 0..255; below is black, above white. NaN (outside the volume) is black.
struct WindowLevel {
  double window = 255;   ///< width, > 0 (intensity units)
  double level = 127.5;  ///< centre

  /// The displayed grey of an intensity: round((v - (level - window/2)) * 255 / window), clamped to 0..255.
  std::uint8_t grey(float v) const;
  /// grey() of every sample, into `out` (resized).
  void apply(const float* values, std::size_t n, std::vector<std::uint8_t>& out) const;
  /// grey() of every sample, into `out` (n bytes).
  void apply(const float* values, std::size_t n, std::uint8_t* out) const;
  /// Sets window >= min_window (keeps the level).
  void set_window(double w, double min_window = 1e-6);
};

/// The whole intensity range [lo, hi] (window at least 1e-6).
WindowLevel window_level_from_range(double lo, double hi);

/// From the `lo` and `hi` quantiles (e.g. 0.01 and 0.99) of the finite
/// samples (NaN = outside the volume, skipped): window = q_hi - q_lo (at
/// least 1e-6), level = their mean. Returns `fallback` if no sample is finite.
WindowLevel window_level_from_percentiles(const std::vector<float>& samples, double lo, double hi,
                                          const WindowLevel& fallback);

/// The window/level drag tool: left-drag right widens the window, down
/// raises the level (darker), each by `range / sensitivity_px` per pixel.
class WindowLevelTool {
 public:
  /// `range` = the image's intensity range (max - min), sets the speed.
  void push(const Eigen::Vector2d& screen, const WindowLevel& current, double range);
  /// The setting for the pointer at `screen` (device px); requires push().
  WindowLevel drag(const Eigen::Vector2d& screen) const;
  void release() { active_ = false; }
  bool active() const { return active_; }
  double sensitivity_px = 500;  ///< pixels of drag for a change of one full range

 private:
  bool active_ = false;
  Eigen::Vector2d start_ = Eigen::Vector2d::Zero();
  WindowLevel start_wl_;
  double range_ = 255;
};

}  // namespace trusmesh

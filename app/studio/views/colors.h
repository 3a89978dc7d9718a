// app/studio/views/colors.h — the contour palette shared by the views and the list.
#pragma once

#include <array>

namespace trusmesh::studio {

/// RGB in [0, 1] of contour `id` (a fixed palette of distinct hues, cycled).
inline std::array<double, 3> contour_color(int id) {
  static const std::array<std::array<double, 3>, 10> palette{{
      {0.98, 0.60, 0.07},  // orange
      {0.20, 0.75, 1.00},  // sky blue
      {0.45, 0.90, 0.30},  // green
      {1.00, 0.35, 0.55},  // pink
      {0.75, 0.55, 1.00},  // violet
      {1.00, 0.90, 0.25},  // yellow
      {0.25, 0.95, 0.85},  // turquoise
      {1.00, 0.45, 0.25},  // vermilion
      {0.60, 0.80, 0.45},  // olive
      {0.95, 0.70, 0.90},  // rose
  }};
  const int i = ((id % 10) + 10) % 10;
  return palette[static_cast<std::size_t>(i)];
}

}  // namespace trusmesh::studio

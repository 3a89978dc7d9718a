// tests/support/sessions.h — small sessions the CLI and session tests start
// from. Header-only. Frames: world LPS mm.
#pragma once

#include "core/session/session.h"

#include <Eigen/Core>

#include <cmath>

namespace trusmesh::testing {

/// Three closed contours of 24 points, one on each axis plane through the
/// origin (ids 1, 2, 3; the plane of axis a holds the other two axes): an
/// ellipse with semi-axis `a` along axis a+1 and `b` along axis a+2 (mm,
/// world). Enough for a fit of about a sphere of radius `a` when a == b.
inline Session three_axis_loops(double a = 10, double b = 10) {
  Session s;
  int id = 1;
  for (int axis : {0, 1, 2}) {
    Contour c;
    c.id = id++;
    c.closed = true;
    for (int i = 0; i < 24; ++i) {
      const double t = 2 * M_PI * i / 24;
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      p[(axis + 1) % 3] = a * std::cos(t);
      p[(axis + 2) % 3] = b * std::sin(t);
      c.points.push_back(p);
    }
    s.contours.push_back(c);
  }
  return s;
}

}  // namespace trusmesh::testing

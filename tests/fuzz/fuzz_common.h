// tests/fuzz/fuzz_common.h — shared by the libFuzzer targets: how a target
// reports a broken property (abort, so that libFuzzer saves the input) and
// the comparisons of parsed sessions.
#pragma once

#include "core/session/session.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace trusmesh::fuzz {

/// A property of the parser does not hold: print it and abort (a finding).
[[noreturn]] inline void broken(const char* what) {
  std::fprintf(stderr, "fuzz property broken: %s\n", what);
  std::abort();
}

/// Bitwise equality of doubles (NaN-safe, tells -0 from +0).
inline bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

inline bool same(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return same(a.x(), b.x()) && same(a.y(), b.y()) && same(a.z(), b.z());
}

/// The contours of two sessions are the same: ids, closed flags,
/// uncertainties, planes and every point bit for bit (extras are compared by
/// the session target).
inline bool same_contours(const Session& a, const Session& b) {
  if (a.contours.size() != b.contours.size()) return false;
  for (size_t i = 0; i < a.contours.size(); ++i) {
    const Contour& x = a.contours[i];
    const Contour& y = b.contours[i];
    if (x.id != y.id || x.closed != y.closed || x.points.size() != y.points.size()) return false;
    if (x.uncertainty_mm.has_value() != y.uncertainty_mm.has_value()) return false;
    if (x.uncertainty_mm && !same(*x.uncertainty_mm, *y.uncertainty_mm)) return false;
    if (x.plane.has_value() != y.plane.has_value()) return false;
    if (x.plane && (!same(x.plane->origin, y.plane->origin) || !same(x.plane->normal, y.plane->normal))) return false;
    for (size_t k = 0; k < x.points.size(); ++k)
      if (!same(x.points[k], y.points[k])) return false;
  }
  return true;
}

}  // namespace trusmesh::fuzz

// app/studio/model/fit_settings.h — comparing fit settings and fit input, for the
// studio's undo of fit settings and its live fit (no Qt).
#pragma once

#include "core/session/session.h"
#include "vspring/deform.h"

#include <cmath>
#include <vector>

namespace trusmesh::studio {

/// Two sigmas are the same setting: equal, or both NaN (estimated from the
/// contours, vspring::kEstimateUncertainty).
inline bool same_sigma(double a, double b) { return std::isnan(a) ? std::isnan(b) : a == b; }

/// Whether two FitOptions agree in every field a fit uses (smoothing and all
/// numbers, the default uncertainty and the shape prior (by model pointer)
/// included; the observer is ignored).
inline bool same_fit_settings(const vspring::FitOptions& a, const vspring::FitOptions& b) {
  return a.smoothing == b.smoothing && a.resolution == b.resolution && a.levels == b.levels &&
         a.normal_spring == b.normal_spring && a.tangential_spring == b.tangential_spring &&
         a.external_spring == b.external_spring && a.sample_spacing_mm == b.sample_spacing_mm &&
         a.tolerance_mm == b.tolerance_mm && a.max_iterations == b.max_iterations && a.robust == b.robust &&
         a.robust_scale_mm == b.robust_scale_mm && a.consensus_window_mm == b.consensus_window_mm &&
         same_sigma(a.uncertainty_mm, b.uncertainty_mm) && a.prior == b.prior && a.prior_weight == b.prior_weight;
}

/// Whether two contour sets are the same fit input (order, ids, closedness,
/// each contour's own uncertainty, every coordinate bit for bit; planes and
/// visibility do not matter to a fit). Ids count: the fit's conflicts and
/// messages name contours by them.
inline bool same_fit_contours(const std::vector<Contour>& a, const std::vector<Contour>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].id != b[i].id || a[i].closed != b[i].closed || a[i].uncertainty_mm != b[i].uncertainty_mm ||
        a[i].points != b[i].points)
      return false;
  return true;
}

/// Whether two sessions are the same fit input: contours (same_fit_contours),
/// fit settings (same_fit_settings) and the session's default uncertainty.
inline bool same_fit_input(const Session& a, const Session& b) {
  return a.uncertainty_mm == b.uncertainty_mm && same_fit_settings(a.fit, b.fit) &&
         same_fit_contours(a.contours, b.contours);
}

}  // namespace trusmesh::studio

// core/study/assist_score.h — the assist loop's result (core/assist/assist.h) scored
// against a known truth: how many accepted points lie within 1 mm of the
// true surface, and how much of the visible boundary of each visited plane
// they cover, the visibility taken from the phantom that made the truth
// (core/synthetic/phantom_visibility.h). Part of the validation study: the loop itself
// knows nothing of the phantom. `trusmesh assist --report`, bench/assist_study.
// World mm. No Qt, no ITK, no VTK.
#pragma once

#include "core/assist/assist.h"
#include "vspring/mesh.h"

#include <vector>

namespace trusmesh {

/// The accepted runs scored against a known truth (the phantom): per plane
/// and in total. World mm.
struct AssistRunScore {
  int id = 0;                 ///< the accepted contour's id
  long points = 0;
  double within_1mm = 0;      ///< fraction of its points within 1 mm of the truth surface
  double hidden = 0;          ///< fraction where the visibility query says the boundary is not visible (0 without one)
};
struct AssistPlaneScore {
  std::vector<AssistRunScore> runs;
  double visible_mm = 0;      ///< the truth's cut on the plane where visible (every 0.5 mm; all of it without a visibility query)
  double covered_mm = 0;      ///< ... within 1.5 mm (in the plane) of an accepted point
};
struct AssistScore {
  std::vector<AssistPlaneScore> planes;  ///< parallel to AssistResult::planes
  long points = 0, within_1mm = 0, hidden = 0;  ///< accepted points in total
  double visible_mm = 0, covered_mm = 0;
  double precision() const { return points ? double(within_1mm) / points : 0.0; }
  double hidden_fraction() const { return points ? double(hidden) / points : 0.0; }
  double coverage() const { return visible_mm > 0 ? covered_mm / visible_mm : 0.0; }
};

class PhantomVisibility;

/// Scores the accepted contours of `result` against `truth` (closed, world
/// mm); `visibility` (the phantom's, core/synthetic/phantom_visibility.h), if given,
/// says which accepted points lie where the boundary cannot be seen and which
/// part of each visited plane's cut is visible.
AssistScore score_assist(const AssistResult& result, const vspring::TriMesh& truth,
                         const PhantomVisibility* visibility = nullptr);

}  // namespace trusmesh

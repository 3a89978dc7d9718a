// vspring/errors.h — the library's exception types. Every message names the
// contour by its id (Contour::id, or its 1-based position) and the point by
// its 1-based position; InputError::contour() and point() are 0-based indices.
#pragma once

#include <stdexcept>
#include <string>

namespace vspring {

/// Coordinates beyond +-this (mm, on any axis) are absurd (wrong units, a
/// damaged file): the fit refuses them (InputProblem::Absurd), and so do the
/// readers (core/geometry/world_frame.h's kMaxCoordinateMm is this bound).
inline constexpr double kMaxCoordinateMm = 1e5;

/// What was wrong with the contours passed to a fit.
enum class InputProblem {
  TooFewContours,   ///< fewer than 2 contours
  TooFewPoints,     ///< a contour with fewer than 2 points
  NonFinite,        ///< a coordinate is NaN or infinite
  Absurd,           ///< a coordinate beyond +-1e5 mm
  AllCoplanar,      ///< every contour point lies on one plane
  AllCollinear,     ///< every contour point lies on one line
  BadOption,        ///< an option is outside its range
};

/// Thrown for input the fitter cannot work with. `contour` and `point` are
/// -1 where the problem is not about one contour or point.
class InputError : public std::invalid_argument {
 public:
  InputError(InputProblem problem, const std::string& message, int contour = -1, int point = -1)
      : std::invalid_argument(message), problem_(problem), contour_(contour), point_(point) {}
  InputProblem problem() const noexcept { return problem_; }
  int contour() const noexcept { return contour_; }
  int point() const noexcept { return point_; }

 private:
  InputProblem problem_;
  int contour_;
  int point_;
};

/// Thrown when a fit was cancelled through FitOptions::observer.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("fit cancelled") {}
};

}  // namespace vspring

// core/assist/speckle_filter.h — the names of the speckle filters (issue 12): the
// studio's View > Speckle reduction, the session's "display.speckle" and the
// assist loop's --speckle. Names only, no ITK: the session reader checks a
// name without the filters (io/speckle.h, which applies them through ITK).
#pragma once

#include <string>
#include <vector>

namespace trusmesh {

/// The speckle filters the studio offers (View > Speckle reduction).
enum class SpeckleFilter { off, median, curvature_flow, anisotropic_diffusion };

/// "off", "median", "curvature-flow", "anisotropic-diffusion".
const char* speckle_filter_name(SpeckleFilter f);
/// The inverse of speckle_filter_name (also accepts '_' for '-'); throws
/// std::invalid_argument naming the value and the choices.
SpeckleFilter parse_speckle_filter(const std::string& name);
/// All four, in menu order.
std::vector<SpeckleFilter> speckle_filters();

}  // namespace trusmesh

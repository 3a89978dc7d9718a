// core/assist/speckle_filter.cpp — the speckle filters' names (core/assist/speckle_filter.h).
#include "core/assist/speckle_filter.h"

#include <algorithm>
#include <stdexcept>

namespace trusmesh {

const char* speckle_filter_name(SpeckleFilter f) {
  switch (f) {
    case SpeckleFilter::off: return "off";
    case SpeckleFilter::median: return "median";
    case SpeckleFilter::curvature_flow: return "curvature-flow";
    case SpeckleFilter::anisotropic_diffusion: return "anisotropic-diffusion";
  }
  return "off";
}

SpeckleFilter parse_speckle_filter(const std::string& name) {
  std::string n = name;
  std::replace(n.begin(), n.end(), '_', '-');
  for (SpeckleFilter f : speckle_filters())
    if (n == speckle_filter_name(f)) return f;
  throw std::invalid_argument("speckle filter '" + name +
                              "' is not one of off, median, curvature-flow, anisotropic-diffusion");
}

std::vector<SpeckleFilter> speckle_filters() {
  return {SpeckleFilter::off, SpeckleFilter::median, SpeckleFilter::curvature_flow,
          SpeckleFilter::anisotropic_diffusion};
}

}  // namespace trusmesh

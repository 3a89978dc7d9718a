// app/studio/assist/detector_slice.cpp — the detector's slice and the session's beam (see detector_slice.h).
#include "app/studio/assist/detector_slice.h"

#include "io/phantom_metadata_json.h"

namespace trusmesh::studio {

SliceImage detector_slice(const Volume& volume, const SlicePlane& plane, const SliceGrid& grid, SpeckleFilter filter) {
  SliceImage image = sample_slice(volume, plane, grid);  // raw: unfiltered, for the drop-out test
  reduce_speckle(filter, image.pixels, grid.width, grid.height, grid.spacing);
  return image;
}

std::optional<BeamModel> session_beam(const Session& session) {
  if (!session.extra.count("phantom")) return std::nullopt;
  try {
    const PhantomMetadata md = io::phantom_metadata_of(session, "session");
    if (md.probe_axis.norm() > 0) return BeamModel{md.probe_origin, md.probe_axis.normalized()};
  } catch (const std::exception&) {
    // unreadable metadata: no beam
  }
  return std::nullopt;
}

}  // namespace trusmesh::studio

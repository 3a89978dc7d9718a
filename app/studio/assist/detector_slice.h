// app/studio/assist/detector_slice.h — what the studio's detector users share
// (issue 12: proposing, app/studio/assist/proposal.h; snapping, app/studio/assist/snapping.h):
// the slice the boundary detector reads and the probe's beam. The slice is
// a SliceGrid of the plane sampled from the volume (core/assist/boundary_detector.h
// sample_slice, `raw` kept unfiltered for the detector's drop-out test) and
// median speckle-reduced (io/speckle.h), as docs/assist.md prescribes; the
// beam comes from the session's phantom metadata ("phantom", `trusmesh
// phantom` writes it) when it has one.
//
// Frames: the grid in plane mm (u, v) of `plane`; the beam in world LPS mm.
#pragma once

#include "core/assist/boundary_detector.h"
#include "core/session/session.h"
#include "core/geometry/slice_plane.h"
#include "core/geometry/volume.h"
#include "io/speckle.h"

#include <optional>

namespace trusmesh::studio {

/// The speckle filter the detector's slice gets (docs/assist.md: the median).
inline constexpr SpeckleFilter kDetectorSpeckle = SpeckleFilter::median;

/// `grid` of `plane` sampled from `volume` (raw = pixels before filtering),
/// then `pixels` speckle-reduced with `filter`. Throws what sample_slice and
/// reduce_speckle throw (std::invalid_argument for a bad grid).
SliceImage detector_slice(const Volume& volume, const SlicePlane& plane, const SliceGrid& grid,
                          SpeckleFilter filter = kDetectorSpeckle);

/// The probe's beam (world) from the session's phantom metadata; nullopt
/// without metadata, with an unreadable one or a zero probe axis.
std::optional<BeamModel> session_beam(const Session& session);

}  // namespace trusmesh::studio

// core/synthetic/phantom_session.h — the phantom's demo session: partial contours cut
// from the true surface only where the volume shows the boundary. World LPS
// mm. Part of the TRUS phantom (core/synthetic/phantom.h).
#pragma once

#include "core/synthetic/phantom_scene.h"
#include "core/synthetic/phantom_shape.h"
#include "core/session/session.h"
#include "core/geometry/volume.h"
#include "vspring/mesh.h"

namespace trusmesh {

/// A demo session on the phantom: contours cut from `truth` on `planes`
/// planes (4 transverse = normal along the probe axis, 3 sagittal fanned
/// about the probe axis, the rest oblique; the first `planes` of these), each keeping
/// only stretches where scene.boundary_visible holds (with the surface's
/// normal when scene.tangential_fade > 0, so not where the beam grazes the
/// boundary either; at most two per plane,
/// at least 8 mm long, 1 mm point spacing, at most 65 % of the loop), up to
/// 1.5 contours per plane. ids 1.., plane stored, closed = false. Image
/// "volume.mha" (sha256 empty: the writer fills it in); display window and
/// level from the 1st–99.5th percentiles of the volume's non-zero samples
/// (255 / 127.5 without a volume). No extra fields: what the session's
/// top-level "phantom" field records is phantom_metadata(shape, scene)
/// (core/synthetic/phantom_metadata.h), which io/phantom_metadata_json.h writes.
Session phantom_demo_session(const PhantomShape& shape, const PhantomScene& scene, const vspring::TriMesh& truth,
                             const Volume* volume = nullptr, int planes = 10);

}  // namespace trusmesh

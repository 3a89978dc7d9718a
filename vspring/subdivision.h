// vspring/subdivision.h — Catmull–Clark refinement of a closed quad mesh
// (the seed's "standard subdivision surface scheme", Sec. 3.3).
#pragma once

#include "vspring/mesh.h"

namespace vspring {

/// One Catmull–Clark step: every quad becomes four, #F' = 4 #F,
/// #V' = #V + #E + #F. New vertex order: the old vertices (moved), then one
/// per edge, then one per face. Orientation is kept. Works for any closed
/// 2-manifold quad mesh; throws std::invalid_argument on a boundary or
/// non-manifold edge.
QuadMesh catmull_clark(const QuadMesh& mesh);

}  // namespace vspring

// io/phantom_metadata_json.h — a phantom's metadata (core/phantom_metadata.h)
// as the JSON its session keeps in the top-level field "phantom"
// (docs/session-format.md), written with nlohmann-json.
#pragma once

#include "core/phantom_metadata.h"
#include "core/session.h"

#include <string>

namespace trusmesh::io {

/// Compact JSON text: {"seed", "volume_ml", "center", "probe_origin",
/// "probe_axis", "faded_sectors": [{"name", "axis", "half_angle_deg",
/// "edge_deg"}], "calcifications": [{"center", "radius_mm"}]}, in this key
/// order; points as [x, y, z] world mm. Numbers keep 10 significant digits
/// (printf %.10g, so 10.0 is written 10), as the phantom's files always had.
/// Throws std::invalid_argument for a non-finite number.
std::string phantom_metadata_json(const PhantomMetadata& metadata);

/// Stores phantom_metadata_json(metadata) as session.extra["phantom"]
/// (replacing any), which io::write_session writes as the top-level field.
void set_phantom_metadata(Session& session, const PhantomMetadata& metadata);

}  // namespace trusmesh::io

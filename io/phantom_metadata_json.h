// io/phantom_metadata_json.h — a phantom's metadata (core/synthetic/phantom_metadata.h)
// as the JSON its session keeps in the top-level field "phantom"
// (docs/session-format.md), written and read back with nlohmann-json.
#pragma once

#include "core/synthetic/phantom_metadata.h"
#include "core/session/session.h"

#include <string>

namespace trusmesh::io {

/// Compact JSON text: {"seed", "volume_ml", "center", "probe_origin",
/// "probe_axis", "faded_sectors": [{"name", "axis", "half_angle_deg",
/// "edge_deg"}], "calcifications": [{"center", "radius_mm"}]}, in this key
/// order; points as [x, y, z] world mm. With a preset (metadata.difficulty
/// not empty) then "difficulty" and, if metadata.visibility is set,
/// "visibility": {"shape": {"semi_lr", "semi_ap", "semi_cc",
/// "posterior_flat", "apex_taper", "anterior_narrowing", "asymmetry", "lobe",
/// "lobe_width", "lobe_direction", "scale"}, "grid": {"origin", "spacing",
/// "size", "direction": [column i, column j, column k]}, "probe_radius_mm",
/// "fan_half_angle_deg", "fan_depth_mm", "shadow_transmission",
/// "tangential_fade", "tangential_cos", "display_gamma"}. Without a preset
/// the text is what the phantom's files always held. Numbers keep 10
/// significant digits (printf %.10g, so 10.0 is written 10). Throws
/// std::invalid_argument for a non-finite number.
std::string phantom_metadata_json(const PhantomMetadata& metadata);

/// Stores phantom_metadata_json(metadata) as session.extra["phantom"]
/// (replacing any), which io::write_session writes as the top-level field.
void set_phantom_metadata(Session& session, const PhantomMetadata& metadata);

/// Parses the text phantom_metadata_json writes (the "phantom" field's
/// value). Every problem throws FileError(source, "phantom.PATH: problem"):
/// a missing or mistyped field, a non-finite or absurd number, a non-unit
/// axis, a negative radius, an unknown difficulty, a grid that is not a
/// rotation with positive spacing and sizes. Fields it does not know are
/// ignored.
PhantomMetadata parse_phantom_metadata(const std::string& json_text, const std::string& source);

/// The metadata of a session read from `source` (its path): parses
/// session.extra["phantom"]; FileError(source, ...) if there is none.
PhantomMetadata phantom_metadata_of(const Session& session, const std::string& source);

/// Reads a phantom's session file (io::read_session) and its "phantom" field.
/// Throws FileError naming `path`.
PhantomMetadata read_phantom_metadata(const std::string& path);

}  // namespace trusmesh::io

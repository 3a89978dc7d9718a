// io/markups_json.h — contours as 3D Slicer Markups curves (.mrk.json, the
// markups JSON schema v1.x, https://github.com/Slicer/Slicer Modules/
// Loadable/Markups/Resources/Schema). A "Curve" is a partial contour (open),
// a "ClosedCurve" a full loop; one file may hold several curves, one contour
// each. Coordinates are converted between the file's coordinate system
// ("coordinateSystem": "LPS", Slicer's default for files, or "RAS": x and y
// negated) and trusmesh's world LPS mm. Contract: docs/formats.md.
#pragma once

#include "core/session/session.h"
#include "io/atomic_file.h"
#include "io/space.h"

#include <string>

namespace trusmesh::io {

/// Whether the file name says Slicer markups: it ends with ".mrk.json" (any case).
bool is_markups_path(const std::string& path);

/// Whether JSON text is a markups document rather than a trusmesh session:
/// a top-level object with a "markups" member and no "format" member. False
/// for anything that is not such JSON (no exception).
bool looks_like_markups(const std::string& text);

/// Parses markups JSON text into a session holding only contours (no image,
/// no display, no "fit" object), one per curve, in file order; control
/// points whose positionStatus is not "defined" are skipped. Every problem is
/// a FileError(source_name, "JSON-PATH: problem"), e.g.
/// "markups[1].controlPoints[4].position[2]: not a finite number". Refused:
/// another schema than markups-schema-v1.x.y (a newer major version says
/// so), a markup type other than Curve/ClosedCurve, a coordinate system
/// other than LPS/RAS, units other than mm, fewer than 2 defined points in a
/// curve, non-finite or absurd (beyond +-1e5 mm) coordinates. Contour ids,
/// uncertainties (mm, >= 0) and slice planes written by write_markups (a
/// "trusmesh" member of each markup, ignored by Slicer) are read back; other contours get ids 1, 2, ...
/// after the largest id in the file.
Session parse_markups(const std::string& json_text, const std::string& source_name);

/// Reads a markups file (see parse_markups). Throws FileError naming `path`.
Session read_markups(const std::string& path);

/// The session's contours as markups JSON text, coordinates in `space`
/// (shortest round-trip decimals: LPS -> file -> LPS is bit-exact). Each
/// contour is one markup: "ClosedCurve" if closed, else "Curve", named
/// "contour-<id>", with a "trusmesh" member keeping its id, its
/// uncertainty_mm (if set) and plane. The image reference, display settings,
/// default uncertainty, fit options and unknown fields of the session are
/// not written. Throws std::invalid_argument for what could not be read back
/// (a non-finite or absurd coordinate, fewer than 2 points, an id <= 0 or
/// repeated, a negative or non-finite uncertainty).
std::string serialize_markups(const Session& session, Space space = Space::LPS);

/// Writes serialize_markups atomically (see io/atomic_file.h): on any
/// failure an existing file at `path` is left byte-identical.
void write_markups(const std::string& path, const Session& session, Space space = Space::LPS);

/// Reads the contours of a trusmesh session or of a Slicer markups file: a
/// markups file by name (.mrk.json) or by content (looks_like_markups),
/// anything else as a session. Throws FileError naming `path`.
Session read_contours(const std::string& path);

}  // namespace trusmesh::io

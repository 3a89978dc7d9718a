// io/session_json.h — reads and writes a trusmesh::Session as JSON, format
// "trusmesh.session" version 1 (the contract is docs/session-format.md).
// Coordinates are world mm (image physical space, LPS) and survive a
// save -> load bit-exactly. Fields this version does not know are kept in the
// Session's ExtraFields maps and written back on save.
#pragma once

#include "core/session/session.h"
#include "io/atomic_file.h"
#include "vspring/deform.h"

#include <iosfwd>
#include <string>

namespace trusmesh::io {

/// Parses session JSON text. `source_name` (usually the file's path) starts
/// every error message. Throws FileError(source_name, problem) where problem
/// names the JSON path of the offending value, e.g.
/// "contours[3].points[7]: not a finite number", or gives the line and column
/// of a syntax error. Checks: format and version (a newer version is refused),
/// units ("mm" only), types, finite coordinates within +-1e5 mm, at least 2
/// points per contour, positive unique contour ids (missing ids get the next
/// free one: 1 + the largest id in the file, in file order), non-zero plane
/// normals (normalised to unit length), uncertainties ("uncertainty_mm" of a
/// contour and of the session: numbers >= 0, mm), a contour's "source"
/// ("hand", "snapped" or "proposed"; absent: hand) and "confidence" (one
/// number in [0, 1] per point), "display.speckle" (io/speckle.h's filter
/// names; stored canonical, '_' read as '-'), and the ranges of the "fit" options.
/// An empty "contours" array is valid (a new session); a missing one is not.
Session parse_session(const std::string& json_text, const std::string& source_name);

/// Reads all of `in` and parses it (see parse_session).
Session read_session(std::istream& in, const std::string& source_name);

/// Reads a session file. Throws FileError naming `path` if it is missing,
/// unreadable or invalid (see parse_session).
Session read_session(const std::string& path);

/// The session as JSON text (pretty-printed, newline at the end): known
/// fields in a fixed order, then the unknown fields kept from reading. The
/// "fit" object is written only if session.has_fit, and then with every
/// FitOptions field (observer and uncertainty_mm excepted), so the file
/// records the options in full. The "uncertainty_mm" of a contour and of the
/// session are written only when set (std::optional), so a session without
/// them re-saves without them; so are a contour's "source" and "confidence"
/// (Contour::source set, Contour::confidence not empty), and so is
/// "display.speckle" (Display::speckle set). Throws
/// std::invalid_argument for a session that could not be read back: a
/// non-finite coordinate, a contour id <= 0 or repeated, a negative or
/// non-finite uncertainty, a confidence count other than the point count or a
/// value outside [0, 1] (or NaN), a display.speckle that is not a filter's name, an ExtraFields value
/// that is not valid JSON or whose key is a known field.
std::string serialize_session(const Session& session);

/// Writes serialize_session(session) to `out`.
void write_session(std::ostream& out, const Session& session);

/// Writes a session file atomically: the text is made first, then written to
/// a temporary file beside `path` and renamed over it. On any failure (the
/// std::invalid_argument of serialize_session, or FileError for I/O) an
/// existing file at `path` is left byte-identical.
void write_session(const std::string& path, const Session& session);

/// The "fit" object of a session as compact JSON text, every field of
/// `options` except the observer and uncertainty_mm (what a session or a fit
/// report stores; a session's default sigma is its top-level
/// "uncertainty_mm", and `trusmesh fit --report` adds the one it used).
std::string serialize_fit_options(const vspring::FitOptions& options);

/// SHA-256 of a byte string, lowercase hex (64 characters).
std::string sha256_hex(const std::string& bytes);

/// SHA-256 of a file's bytes, lowercase hex; read in chunks, so large images
/// are fine. Throws FileError naming `path` if it cannot be read.
std::string sha256_file(const std::string& path);

}  // namespace trusmesh::io

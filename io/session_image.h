// io/session_image.h — a session's reference to its image, on disk. The
// session stores the image's path relative to the session file's folder
// (or absolute) and the SHA-256 of its bytes; these helpers find the image
// for a session file, say clearly when it was moved or has changed, and
// rewrite the reference when the session or the image moves. The contours
// never depend on the image: a session whose image is missing or changed
// still loads whole (load_session). No Qt; the studio shows `message`.
#pragma once

#include "core/session/session.h"
#include "io/atomic_file.h"

#include <string>

namespace trusmesh::io {

enum class ImageStatus {
  None,       ///< the session has no image reference
  Ok,         ///< found where the session says; checksum matches (or none stored / not verified)
  Relocated,  ///< not where the session says, but a file of the same name and checksum is beside the session
  Moved,      ///< not found (the session or the image was moved or renamed); the contours still load
  Changed,    ///< found, but its SHA-256 differs from the one stored: it is not the image the contours were drawn on
};

/// "none", "ok", "relocated", "moved", "changed".
const char* image_status_name(ImageStatus status);

struct ImageCheck {
  ImageStatus status = ImageStatus::None;
  std::string path;      ///< where the image is (Ok, Relocated, Changed) or was looked for (Moved); "" for None
  bool verified = false; ///< the checksum was computed and matched
  std::string message;   ///< one line for the user, "" when all is well (None, or Ok)
};

/// The image's path for a session read from `session_path`: a relative
/// image path is taken from the session file's folder; the result is
/// lexically normalised. "" if the session has no image.
std::string resolve_image_path(const Session& session, const std::string& session_path);

/// Looks for the image of a session read from `session_path` and, if
/// `verify_checksum` and a checksum is stored, compares SHA-256 (reads the
/// whole image). Never throws for a missing or unreadable image: that is
/// the status Moved, with a message naming the path looked at.
ImageCheck check_image(const Session& session, const std::string& session_path, bool verify_checksum = true);

/// A session file read together with the state of its image.
struct LoadedSession {
  Session session;
  ImageCheck image;
};

/// Reads a session (or Slicer markups, see read_contours) and checks its
/// image. Throws FileError only for the session file itself; a moved or
/// changed image is reported in `image` while the contours load.
LoadedSession load_session(const std::string& session_path, bool verify_checksum = true);

/// Points the session at `image_path` (the user chose the image): stores
/// it relative to the folder of `session_path` where possible (absolute
/// otherwise) and its SHA-256. Keeps the image's other fields. Throws
/// FileError if the image cannot be read.
void relink_image(Session& session, const std::string& session_path, const std::string& image_path);

/// For saving a session read from `from_session_path` as `to_session_path`:
/// rewrites a relative image path so that it names the same file from the
/// new folder (absolute paths are kept). Nothing to do without an image.
void rebase_image(Session& session, const std::string& from_session_path, const std::string& to_session_path);

}  // namespace trusmesh::io

// app/studio/document.h — what the studio opens and saves, without Qt: where
// the default data lives, how a session's image path is resolved and stored
// (relative to the session file's folder), the session as written (contours,
// image path + checksum, window/level), and the loading work that runs off
// the GUI thread (image + SHA-256, or the built-in phantom).
#pragma once

#include "core/session.h"
#include "core/volume.h"
#include "core/window_level.h"
#include "io/image_io.h"

#include <memory>
#include <optional>
#include <string>

namespace trusmesh::studio {

/// The embedded default: this session (relative to data_dir()) and the image
/// it names. The one constant to change when the default moves.
inline constexpr const char* kDefaultSession = "synthetic/phantom/session.json";

/// The data folder: $TRUSMESH_DATA_DIR if set, else the source tree's data/.
std::string data_dir();

/// The default session's path (data_dir() / kDefaultSession); it may not exist.
std::string default_session_path();

/// The image path a session names, as a path to open: absolute stays,
/// relative is taken from the session file's folder.
std::string resolve_image_path(const std::string& session_path, const std::string& image_path);

/// The image path to store in a session saved at `session_path`: relative to
/// its folder (e.g. "volume.mha", "../images/case.mha"), or absolute when the
/// two share no root.
std::string stored_image_path(const std::string& session_path, const std::string& image_path);

/// The session to write: `session`'s contours and kept fields, with
/// image = {stored_image_path, sha256} (keeping ImageRef extras; no image if
/// `image_path` is empty) and display = window/level (keeping Display extras).
Session session_for_saving(const Session& session, const std::string& session_path, const std::string& image_path,
                           const std::string& image_sha256, const WindowLevel& wl);

/// What a load produced (run off the GUI thread).
struct LoadedImage {
  std::shared_ptr<const Volume> volume;
  std::string path;         ///< the file read ("" for the built-in phantom)
  std::string sha256;       ///< of the file's bytes ("" for the built-in phantom)
  std::optional<Session> session;  ///< the built-in phantom's demo session
  std::string error;        ///< non-empty: the load failed (message names the file)
  bool cancelled = false;
};

/// Reads an image and its checksum; never throws (errors go to .error).
LoadedImage load_image(const std::string& path, const io::Progress& progress);

/// The built-in phantom (core/phantom.h, coarse voxels) with its demo
/// session: the default until data/synthetic/phantom exists on disk.
LoadedImage make_builtin_phantom(const io::Progress& progress);

/// An automatic window/level for a whole volume: 1st–99.5th percentiles of
/// its non-zero samples (a strided subsample).
WindowLevel volume_window_level(const Volume& v);

}  // namespace trusmesh::studio

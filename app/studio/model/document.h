// app/studio/model/document.h — what the studio opens and saves, without Qt
// (built into trusmesh_studio_model, tested headless by document_test):
//   - where the default data lives;
//   - how a session's image path is resolved and stored (relative to the
//     session file's folder);
//   - the session as written (contours, image path + checksum, window/level,
//     speckle filter);
//   - the loading work that runs off the GUI thread (image + SHA-256, or the
//     built-in phantom);
//   - Document: the files open now (image, its checksum, session file), the
//     window/level they opened with, and what opening and saving change
//     (the title, where Save As and the export dialogs start).
// MainWindow keeps one Document and only shows it: dialogs, actions and the
// load watcher stay there.
#pragma once

#include "core/session/session.h"
#include "core/geometry/volume.h"
#include "core/tools/window_level.h"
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

/// `path` made absolute (from the working folder) and lexically normal.
std::string absolute_path(const std::string& path);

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
/// `speckle` (a speckle_filter_name, io/speckle.h) is the view's speckle
/// filter: stored in display.speckle, except "off" where the session has
/// none (an older session re-saves without it); nullopt keeps the session's.
Session session_for_saving(const Session& session, const std::string& session_path, const std::string& image_path,
                           const std::string& image_sha256, const WindowLevel& wl,
                           const std::optional<std::string>& speckle = std::nullopt);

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

/// The built-in phantom (core/synthetic/phantom.h, coarse voxels) with its demo
/// session: the default until data/synthetic/phantom exists on disk.
LoadedImage make_builtin_phantom(const io::Progress& progress);

/// An automatic window/level for a whole volume: 1st–99.5th percentiles of
/// its non-zero samples (a strided subsample).
WindowLevel volume_window_level(const Volume& v);

/// The window/level a volume opens with: the session's display if it has
/// one, else volume_window_level(v).
WindowLevel opening_window_level(const Volume& v, const std::optional<Display>& display);

/// A session file about to be opened: read and checked, with the image to
/// load resolved.
struct SessionToOpen {
  Session session;
  std::string path;             ///< the session file, absolute
  std::string image;            ///< the image to load, absolute; "" if none is named (the current one stays)
  std::string expected_sha256;  ///< the checksum the session records for it ("" when the image was given instead)
};

/// Reads the session at `path` (throws FileError naming the file, as
/// io::read_session) and resolves its image: `image_override` (made
/// absolute) if not empty, else the session's image relative to its folder.
SessionToOpen read_session_to_open(const std::string& path, const std::string& image_override = {});

/// The warning when the image loaded for `s` is not the one it was saved
/// with (SHA-256 differs), or "" if it is (or nothing was recorded).
std::string checksum_warning(const SessionToOpen& s, const LoadedImage& loaded);

/// Whether a recent-files entry is a session (.json, any case) rather than an image.
bool is_session_file(const std::string& path);

/// The files the studio has open and the window/level they opened with.
class Document {
 public:
  const std::string& image_path() const { return image_path_; }      ///< "" for the built-in phantom
  const std::string& image_sha256() const { return image_sha256_; }  ///< of image_path's bytes
  const std::string& session_path() const { return session_path_; }  ///< "" until opened or saved
  /// What Reset Window/Level returns to: the window/level the image opened with.
  const WindowLevel& initial_window_level() const { return initial_wl_; }
  void set_initial_window_level(const WindowLevel& wl) { initial_wl_ = wl; }

  /// An image opened as a new session: its path and checksum, no session file.
  void image_opened(const LoadedImage& loaded);
  /// A session file opened (absolute path) on this image (the current one
  /// when the session names none).
  void session_opened(const std::string& session_path, const std::string& image_path, const std::string& image_sha256);
  /// The built-in phantom: no files.
  void builtin_opened();

  /// Writes `session` (session_for_saving: this image and checksum, `wl`) to
  /// `path` atomically. On success the document's session file is the
  /// absolute `path`; returns "" or the error, which names the file (the
  /// file on disk is then as it was).
  /// `speckle`: the view's speckle filter, as for session_for_saving.
  std::string save(const Session& session, const std::string& path, const WindowLevel& wl,
                   const std::optional<std::string>& speckle = std::nullopt);

  /// The name in the window title: the session file's name, else the image's
  /// with " (new session)", else "built-in phantom".
  std::string title_name() const;
  /// Where Save As starts: the session file; for a new session on an image,
  /// IMAGE-session.json beside it (IMAGE-session-2.json, ... if that exists:
  /// never another session's file); else "".
  std::string save_as_start() const;
  /// The folder file dialogs (exports) start in: the session's, else the image's, else "".
  std::string start_folder() const;

 private:
  std::string image_path_, image_sha256_, session_path_;
  WindowLevel initial_wl_;
};

}  // namespace trusmesh::studio

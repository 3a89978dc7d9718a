#include "app/studio/model/document.h"

#include "core/synthetic/phantom.h"
#include "core/session/text.h"
#include "io/session_json.h"

#include <cstdlib>
#include <filesystem>

namespace fs = std::filesystem;

namespace trusmesh::studio {

std::string data_dir() {
  if (const char* env = std::getenv("TRUSMESH_DATA_DIR"); env && *env) return env;
#ifdef TRUSMESH_DATA_DIR
  return TRUSMESH_DATA_DIR;
#else
  return "data";
#endif
}

std::string default_session_path() { return (fs::path(data_dir()) / kDefaultSession).lexically_normal().string(); }

std::string absolute_path(const std::string& path) {
  if (path.empty()) return {};
  std::error_code ec;
  const fs::path a = fs::absolute(path, ec);
  return (ec ? fs::path(path) : a).lexically_normal().string();
}

std::string resolve_image_path(const std::string& session_path, const std::string& image_path) {
  const fs::path p(image_path);
  if (p.is_absolute() || session_path.empty()) return p.lexically_normal().string();
  return (fs::path(session_path).parent_path() / p).lexically_normal().string();
}

std::string stored_image_path(const std::string& session_path, const std::string& image_path) {
  if (image_path.empty()) return {};
  std::error_code ec;
  const fs::path image = fs::absolute(image_path, ec).lexically_normal();
  const fs::path folder = fs::absolute(session_path, ec).parent_path().lexically_normal();
  if (image.root_name() != folder.root_name()) return image.string();
  const fs::path rel = image.lexically_relative(folder);
  return rel.empty() ? image.string() : rel.generic_string();
}

Session session_for_saving(const Session& session, const std::string& session_path, const std::string& image_path,
                           const std::string& image_sha256, const WindowLevel& wl,
                           const std::optional<std::string>& speckle) {
  Session s = session;
  if (image_path.empty()) {
    s.image.reset();  // the built-in phantom: no file to name
  } else {
    ImageRef ref = s.image.value_or(ImageRef{});
    ref.path = stored_image_path(session_path, image_path);
    ref.sha256 = image_sha256;
    s.image = ref;
  }
  Display d = s.display.value_or(Display{});
  d.window = wl.window;
  d.level = wl.level;
  if (speckle && (*speckle != "off" || d.speckle)) d.speckle = *speckle;
  s.display = d;
  return s;
}

LoadedImage load_image(const std::string& path, const io::Progress& progress) {
  LoadedImage out;
  out.path = path;
  try {
    auto v = std::make_shared<Volume>(io::read_image(path, progress));
    out.sha256 = io::sha256_file(path);
    out.volume = std::move(v);
  } catch (const io::FileError& e) {
    out.cancelled = e.problem() == "cancelled";
    out.error = e.what();
  } catch (const std::exception& e) {
    out.error = path + ": " + e.what();
  }
  return out;
}

LoadedImage make_builtin_phantom(const io::Progress& progress) {
  LoadedImage out;
  try {
    if (progress && !progress(0.05)) {
      out.cancelled = true;
      out.error = "built-in phantom: cancelled";
      return out;
    }
    PhantomOptions o;
    o.spacing_mm = 0.6;  // coarse: made in a second or two
    o.threads = 2;
    Phantom p = make_phantom(o);
    out.session = p.session;
    out.session->image.reset();  // not a file
    out.volume = std::make_shared<Volume>(std::move(p.volume));
    if (progress) progress(1.0);
  } catch (const std::exception& e) {
    out.error = std::string("built-in phantom: ") + e.what();
  }
  return out;
}

WindowLevel volume_window_level(const Volume& v) {
  std::vector<float> s;
  const std::size_t stride = std::max<std::size_t>(1, v.data.size() / 400000);
  for (std::size_t i = 0; i < v.data.size(); i += stride)
    if (v.data[i] != 0) s.push_back(v.data[i]);
  const auto [lo, hi] = v.range();
  return window_level_from_percentiles(s, 0.01, 0.995, window_level_from_range(lo, hi));
}

WindowLevel opening_window_level(const Volume& v, const std::optional<Display>& display) {
  WindowLevel wl = volume_window_level(v);
  if (display) {
    wl.window = display->window;
    wl.level = display->level;
  }
  return wl;
}

SessionToOpen read_session_to_open(const std::string& path, const std::string& image_override) {
  SessionToOpen out;
  out.session = io::read_session(path);
  out.path = absolute_path(path);
  if (!image_override.empty()) {
    out.image = absolute_path(image_override);
  } else if (out.session.image) {
    out.image = resolve_image_path(out.path, out.session.image->path);
    out.expected_sha256 = out.session.image->sha256;
  }
  return out;
}

std::string checksum_warning(const SessionToOpen& s, const LoadedImage& loaded) {
  if (s.expected_sha256.empty() || s.expected_sha256 == loaded.sha256) return {};
  return loaded.path + ": the image has changed since the session " + s.path +
         " was saved (SHA-256 differs); the contours may not match it.";
}

bool is_session_file(const std::string& path) { return ends_with_lower(path, ".json"); }

void Document::image_opened(const LoadedImage& loaded) {
  image_path_ = loaded.path;
  image_sha256_ = loaded.sha256;
  session_path_.clear();
}

void Document::session_opened(const std::string& session_path, const std::string& image_path, const std::string& image_sha256) {
  session_path_ = session_path;
  image_path_ = image_path;
  image_sha256_ = image_sha256;
}

void Document::builtin_opened() {
  image_path_.clear();
  image_sha256_.clear();
  session_path_.clear();
}

std::string Document::save(const Session& session, const std::string& path, const WindowLevel& wl,
                           const std::optional<std::string>& speckle) {
  const std::string p = absolute_path(path);
  try {
    io::write_session(p, session_for_saving(session, p, image_path_, image_sha256_, wl, speckle));
  } catch (const std::exception& e) {
    std::string text = e.what();  // FileError names the file already
    if (text.rfind(p, 0) != 0) text = p + ": " + text;
    return text;
  }
  session_path_ = p;
  return {};
}

std::string Document::title_name() const {
  if (!session_path_.empty()) return fs::path(session_path_).filename().string();
  if (!image_path_.empty()) return fs::path(image_path_).filename().string() + " (new session)";
  return "built-in phantom";
}

std::string Document::save_as_start() const {
  if (!session_path_.empty()) return session_path_;
  if (image_path_.empty()) return {};
  // A new session gets a name of its own beside the image, never an existing
  // file (for the demo, "session.json" there is the embedded default's own).
  const fs::path image = absolute_path(image_path_);
  std::string stem = image.filename().string();
  for (const char* ext : {".nii.gz", ".nrrd", ".nhdr", ".mha", ".mhd", ".nii", ".dcm"})
    if (ends_with_lower(stem, ext)) {
      stem.resize(stem.size() - std::string(ext).size());
      break;
    }
  if (stem.empty()) stem = "image";
  std::error_code ec;
  for (int k = 1;; ++k) {
    const fs::path p = image.parent_path() / (stem + "-session" + (k > 1 ? "-" + std::to_string(k) : "") + ".json");
    if (!fs::exists(p, ec) || k >= 1000) return p.string();
  }
}

std::string Document::start_folder() const {
  if (!session_path_.empty()) return fs::path(absolute_path(session_path_)).parent_path().string();
  if (!image_path_.empty()) return fs::path(absolute_path(image_path_)).parent_path().string();
  return {};
}

}  // namespace trusmesh::studio

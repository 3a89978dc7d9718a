#include "app/studio/document.h"

#include "core/phantom.h"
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
                           const std::string& image_sha256, const WindowLevel& wl) {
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

}  // namespace trusmesh::studio

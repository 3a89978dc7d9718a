// io/session_image.cpp — see io/session_image.h.
#include "io/session_image.h"

#include "io/markups_json.h"
#include "io/session_json.h"

#include <filesystem>

namespace trusmesh::io {
namespace {
namespace fs = std::filesystem;

fs::path folder_of(const std::string& session_path) {
  const fs::path parent = fs::path(session_path).parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

/// `target` relative to `folder` if both resolve (same file system root),
/// else `target` made absolute; '/' separators.
std::string relative_or_absolute(const fs::path& target, const fs::path& folder) {
  std::error_code ec;
  const fs::path abs_target = fs::absolute(target, ec).lexically_normal();
  if (ec) return target.generic_string();
  const fs::path abs_folder = fs::absolute(folder, ec).lexically_normal();
  if (ec) return abs_target.generic_string();
  const fs::path rel = abs_target.lexically_relative(abs_folder);
  if (rel.empty()) return abs_target.generic_string();
  return rel.generic_string();
}

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

std::string short_hash(const std::string& h) { return h.size() > 12 ? h.substr(0, 12) + "..." : h; }

}  // namespace

const char* image_status_name(ImageStatus status) {
  switch (status) {
    case ImageStatus::None: return "none";
    case ImageStatus::Ok: return "ok";
    case ImageStatus::Relocated: return "relocated";
    case ImageStatus::Moved: return "moved";
    case ImageStatus::Changed: return "changed";
  }
  return "unknown";
}

std::string resolve_image_path(const Session& session, const std::string& session_path) {
  if (!session.image || session.image->path.empty()) return "";
  const fs::path image(session.image->path);
  if (image.is_absolute()) return image.lexically_normal().string();
  return (folder_of(session_path) / image).lexically_normal().string();
}

ImageCheck check_image(const Session& session, const std::string& session_path, bool verify_checksum) {
  ImageCheck out;
  if (!session.image || session.image->path.empty()) return out;
  const std::string& recorded = session.image->path;
  const std::string& expected = session.image->sha256;
  const bool can_verify = verify_checksum && !expected.empty();
  out.path = resolve_image_path(session, session_path);

  // The hash of `p`, or "" if it cannot be read.
  const auto hash_of = [](const std::string& p) {
    try {
      return sha256_file(p);
    } catch (const std::exception&) {
      return std::string();
    }
  };

  if (is_file(out.path)) {
    out.status = ImageStatus::Ok;
    if (!can_verify) return out;
    const std::string actual = hash_of(out.path);
    if (actual == expected) {
      out.verified = true;
      return out;
    }
    out.status = ImageStatus::Changed;
    out.message = actual.empty()
                      ? "image " + out.path + " cannot be read to check it (permissions?); the contours are loaded"
                      : "image " + out.path + " has changed since the contours were drawn (SHA-256 " +
                            short_hash(actual) + ", the session expects " + short_hash(expected) +
                            "); the contours are loaded but may not match it";
    return out;
  }

  // Not where the session says: a file of the same name beside the session
  // with the recorded checksum is the image (a session and its image moved
  // into one folder).
  const fs::path beside = folder_of(session_path) / fs::path(recorded).filename();
  if (!fs::path(recorded).filename().empty() && beside.lexically_normal() != fs::path(out.path) &&
      is_file(beside) && !expected.empty() && hash_of(beside.string()) == expected) {
    out.status = ImageStatus::Relocated;
    out.verified = true;
    out.message = "image '" + recorded + "' is not at " + out.path + "; using " + beside.lexically_normal().string() +
                  " (same name and SHA-256)";
    out.path = beside.lexically_normal().string();
    return out;
  }
  out.status = ImageStatus::Moved;
  std::error_code ec;
  const std::string why = fs::is_directory(out.path, ec) ? "is a folder, not an image file" : "not found";
  out.message = "image '" + recorded + "' " + why + " (looked for " + out.path +
                "): the session or the image was moved; the contours are loaded, point to the image to see them on it";
  return out;
}

LoadedSession load_session(const std::string& session_path, bool verify_checksum) {
  LoadedSession out;
  out.session = read_contours(session_path);
  out.image = check_image(out.session, session_path, verify_checksum);
  return out;
}

void relink_image(Session& session, const std::string& session_path, const std::string& image_path) {
  const std::string hash = sha256_file(image_path);  // throws FileError naming the image
  ImageRef ref = session.image.value_or(ImageRef{});
  ref.path = relative_or_absolute(image_path, folder_of(session_path));
  ref.sha256 = hash;
  session.image = ref;
}

void rebase_image(Session& session, const std::string& from_session_path, const std::string& to_session_path) {
  if (!session.image || session.image->path.empty()) return;
  if (fs::path(session.image->path).is_absolute()) return;
  const fs::path target = folder_of(from_session_path) / session.image->path;
  session.image->path = relative_or_absolute(target, folder_of(to_session_path));
}

}  // namespace trusmesh::io

// core/session/text.h — small string helpers shared by the readers, the command line
// and the studio: ASCII lower case, case-insensitive suffixes, and file
// extensions in lower case. Header-only, the standard library only.
#pragma once

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>

namespace trusmesh {

/// `s` in ASCII lower case (file names, keywords, hexadecimal digests).
inline std::string to_lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

/// Whether `s` ends with `suffix` (case-sensitive).
inline bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// Whether `s` ends with `lower_suffix` in any case ("CASE.NII.GZ", ".nii.gz").
inline bool ends_with_lower(const std::string& s, const std::string& lower_suffix) {
  return ends_with(to_lower(s), lower_suffix);
}

/// The last extension of `path`, with its dot, in lower case: ".stl" for
/// "A/Surface.STL", ".gz" for "x.nii.gz", "" for none.
inline std::string lower_extension(const std::string& path) {
  return to_lower(std::filesystem::path(path).extension().string());
}

}  // namespace trusmesh

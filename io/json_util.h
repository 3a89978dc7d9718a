// io/json_util.h — shared by the JSON readers of io/ (sessions, Slicer
// markups): parsing with located syntax errors, and typed access whose every
// failure is a FileError "FILE: JSON-PATH: problem". Internal to io/ (it
// exposes nlohmann::json, which the public headers do not).
#pragma once

#include "core/geometry/world_frame.h"
#include "io/atomic_file.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <climits>
#include <cmath>
#include <map>
#include <set>
#include <string>

namespace trusmesh::io::json_detail {

using json = nlohmann::ordered_json;  // keeps the file's key order in kept fields

constexpr double kAbsurdMm = kMaxCoordinateMm;  ///< core/geometry/world_frame.h (the fit's bound too)
constexpr int kMaxDepth = 200;     ///< deeper nesting is refused before parsing (recursion in dump and our writers)

/// "got <type> <short value>" for error messages.
std::string got(const json& v);

/// Shortest text that reads back as x ("100000.5", "0.001", "0").
std::string fmt(double x);

/// Parses JSON text. Throws FileError(source, ...) for an empty (or blank)
/// text ("the file is empty (expected EXPECTED)"), nesting deeper than
/// kMaxDepth, or a syntax error (with line, column and the JSON path near
/// it; NaN and Infinity are named as non-finite numbers).
json parse_json(const std::string& text, const std::string& source, const std::string& expected);

/// Typed access to JSON values; every failure throws FileError(source, "PATH: problem").
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& problem) const {
    throw FileError(source_, path.empty() ? problem : path + ": " + problem);
  }

  const json& object(const json& v, const std::string& path) const {
    if (!v.is_object()) fail(path, "expected an object, " + got(v));
    return v;
  }
  const json& array(const json& v, const std::string& path) const {
    if (!v.is_array()) fail(path, "expected an array, " + got(v));
    return v;
  }
  std::string string(const json& v, const std::string& path) const {
    if (!v.is_string()) fail(path, "expected a string, " + got(v));
    return v.get<std::string>();
  }
  bool boolean(const json& v, const std::string& path) const {
    if (!v.is_boolean()) fail(path, "expected true or false, " + got(v));
    return v.get<bool>();
  }
  double number(const json& v, const std::string& path) const {
    if (!v.is_number()) fail(path, "expected a number, " + got(v));
    double x = v.get<double>();
    if (!std::isfinite(x)) fail(path, "not a finite number");
    return x;
  }
  /// A number >= lo (or > lo if `strict`).
  double number_at_least(const json& v, const std::string& path, double lo, bool strict) const {
    double x = number(v, path);
    if (strict ? !(x > lo) : !(x >= lo))
      fail(path, std::string("must be ") + (strict ? "> " : ">= ") + fmt(lo) + ", got " + fmt(x));
    return x;
  }
  /// An integer in [lo, hi]; an integral floating-point value (8.0) is accepted.
  int integer(const json& v, const std::string& path, long long lo, long long hi) const {
    const std::string range = hi == INT_MAX ? "an integer >= " + std::to_string(lo)
                                            : "an integer from " + std::to_string(lo) + " to " + std::to_string(hi);
    if (!v.is_number()) fail(path, "expected " + range + ", " + got(v));
    double x = v.get<double>();
    if (v.is_number_float() && (!std::isfinite(x) || std::floor(x) != x)) fail(path, "expected " + range + ", " + got(v));
    if (x < static_cast<double>(lo) || x > static_cast<double>(hi)) fail(path, "must be " + range + ", " + got(v));
    return v.is_number_unsigned() ? static_cast<int>(v.get<unsigned long long>())
                                  : v.is_number_integer() ? static_cast<int>(v.get<long long>()) : static_cast<int>(x);
  }
  /// [x, y, z], finite, each within +-1e5 mm.
  Eigen::Vector3d point(const json& v, const std::string& path) const {
    if (!v.is_array() || v.size() != 3) fail(path, "expected [x, y, z] (an array of 3 numbers), " + got(v));
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) {
      const std::string sub = path + "[" + std::to_string(k) + "]";
      p[k] = number(v[static_cast<size_t>(k)], sub);
      if (std::abs(p[k]) > kAbsurdMm) fail(sub, "absurd coordinate " + fmt(p[k]) + " mm (beyond +-1e5 mm; wrong units?)");
    }
    return p;
  }
  /// Unknown members of an object, as compact JSON text.
  static std::map<std::string, std::string> extras(const json& obj, const std::set<std::string>& known) {
    std::map<std::string, std::string> out;
    for (const auto& item : obj.items())
      if (!known.count(item.key())) out[item.key()] = item.value().dump();
    return out;
  }

 private:
  std::string source_;
};

}  // namespace trusmesh::io::json_detail

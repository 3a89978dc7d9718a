// Tests of io/session_json: exact round trips, kept unknown fields, every
// error message (file name + JSON path), atomic writes, SHA-256; contour
// uncertainty (issue 10: the optional "uncertainty_mm" of a contour and of
// the session, old sessions re-saved unchanged, to_fit_input); a contour's
// source and per-point confidence (issue 12: round trip, absent = "hand",
// errors with the JSON path, unsavable values refused); the display's speckle
// filter (issue 12: round trip, absent = off and kept absent, bad values).
#include "io/session_json.h"
#include "support/files.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using trusmesh::Contour;
using trusmesh::Session;
using trusmesh::io::FileError;
using trusmesh::io::parse_session;
using trusmesh::io::serialize_session;

namespace {

const std::string kSource = "my_session.json";

/// A minimal valid document with the given contours array text.
std::string doc(const std::string& contours, const std::string& more = "") {
  return R"({"format": "trusmesh.session", "version": 1, "units": "mm", )" + more + R"("contours": )" + contours + "}";
}
const std::string kTwoPoints = R"({"points": [[0, 0, 0], [1, 0, 0]]})";

/// Parses `text` expecting a FileError; returns its message.
std::string error_of(const std::string& text) {
  try {
    parse_session(text, kSource);
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), kSource);
    return e.what();
  }
  ADD_FAILURE() << "no error for: " << text;
  return "";
}

/// A temporary folder, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() /
           ("trusmesh_session_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

using trusmesh::testing::slurp;

Session rich_session() {
  Session s;
  s.image = trusmesh::ImageRef{"images/case 1.mha", std::string(64, 'a'), {}};
  s.display = trusmesh::Display{200.5, 90.25, {}, {}};
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> coord(-1e5, 1e5), small(-1e-3, 1e-3);
  for (int c = 0; c < 4; ++c) {
    Contour k;
    k.id = 10 + 3 * c;
    k.closed = c % 2 == 0;
    if (c != 3) k.plane = trusmesh::Plane{{coord(rng), 0.1, 1.0 / 3.0}, Eigen::Vector3d(1, 2, 3).normalized()};
    for (int i = 0; i < 50; ++i) k.points.emplace_back(coord(rng), small(rng), i == 0 ? 5e-324 : std::nextafter(1.0, 2.0));
    s.contours.push_back(k);
  }
  s.contours[1].points.emplace_back(-0.0, 1e5, -1e5);
  s.has_fit = true;
  s.fit.resolution = 12;
  s.fit.levels = 2;
  s.fit.normal_spring = 0.123456789012345678;
  s.fit.tangential_spring = 0;
  s.fit.external_spring = 1.0 / 7.0;
  s.fit.sample_spacing_mm = 0.25;
  s.fit.tolerance_mm = 1e-6;
  s.fit.max_iterations = 1000;
  s.fit.robust = false;
  s.fit.robust_scale_mm = 3.5;
  return s;
}

}  // namespace

// ------------------------------------------------------------ round trips

TEST(SessionJson, RoundTripIsBitExact) {
  const Session a = rich_session();
  const std::string text = serialize_session(a);
  const Session b = parse_session(text, kSource);

  ASSERT_TRUE(b.image && b.display);
  EXPECT_EQ(b.image->path, a.image->path);
  EXPECT_EQ(b.image->sha256, a.image->sha256);
  EXPECT_EQ(b.display->window, a.display->window);
  EXPECT_EQ(b.display->level, a.display->level);
  ASSERT_EQ(b.contours.size(), a.contours.size());
  for (size_t c = 0; c < a.contours.size(); ++c) {
    const Contour &x = a.contours[c], &y = b.contours[c];
    EXPECT_EQ(y.id, x.id);
    EXPECT_EQ(y.closed, x.closed);
    ASSERT_EQ(y.plane.has_value(), x.plane.has_value());
    if (x.plane) {
      EXPECT_EQ(y.plane->origin, x.plane->origin);  // bit-exact
      EXPECT_EQ(y.plane->normal, x.plane->normal);
    }
    ASSERT_EQ(y.points.size(), x.points.size());
    for (size_t i = 0; i < x.points.size(); ++i)
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(std::signbit(y.points[i][k]), std::signbit(x.points[i][k])) << c << " " << i;
    EXPECT_EQ(y.points, x.points);
  }
  EXPECT_TRUE(b.has_fit);
  EXPECT_EQ(b.fit.resolution, 12);
  EXPECT_EQ(b.fit.levels, 2);
  EXPECT_EQ(b.fit.normal_spring, a.fit.normal_spring);
  EXPECT_EQ(b.fit.tangential_spring, 0.0);
  EXPECT_EQ(b.fit.external_spring, a.fit.external_spring);
  EXPECT_EQ(b.fit.sample_spacing_mm, 0.25);
  EXPECT_EQ(b.fit.tolerance_mm, 1e-6);
  EXPECT_EQ(b.fit.max_iterations, 1000);
  EXPECT_FALSE(b.fit.robust);
  EXPECT_EQ(b.fit.robust_scale_mm, 3.5);

  EXPECT_EQ(serialize_session(b), text);  // stable text
}

TEST(SessionJson, StreamOverloadsRoundTrip) {
  const Session a = rich_session();
  std::stringstream buf;
  trusmesh::io::write_session(buf, a);
  const Session b = trusmesh::io::read_session(buf, "memory");
  EXPECT_EQ(serialize_session(b), serialize_session(a));
}

TEST(SessionJson, FileRoundTrip) {
  TempDir dir;
  const std::string path = (dir.path / "s.json").string();
  trusmesh::io::write_session(path, rich_session());
  EXPECT_EQ(serialize_session(trusmesh::io::read_session(path)), serialize_session(rich_session()));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()), 1);  // no temporary left
}

TEST(SessionJson, WrittenTextIsReadable) {
  const std::string text = serialize_session(rich_session());
  EXPECT_EQ(text.rfind(R"({
  "format": "trusmesh.session",
  "version": 1,
  "units": "mm",)", 0), 0u) << text.substr(0, 200);
  EXPECT_NE(text.find("\"points\": [\n"), std::string::npos);  // one point per line
  EXPECT_EQ(text.back(), '\n');
}

TEST(SessionJson, NewEmptySession) {
  const Session s = parse_session(R"({"format": "trusmesh.session", "version": 1, "contours": []})", kSource);
  EXPECT_TRUE(s.contours.empty());
  EXPECT_FALSE(s.image);
  EXPECT_FALSE(s.display);
  EXPECT_FALSE(s.has_fit);
  EXPECT_TRUE(s.extra.empty());
  const std::string text = serialize_session(s);
  EXPECT_EQ(text.find("\"fit\""), std::string::npos);  // not written without has_fit
  EXPECT_NO_THROW(parse_session(text, kSource));
}

TEST(SessionJson, DefaultsForOptionalFields) {
  const Session s = parse_session(doc("[" + kTwoPoints + "]", R"("fit": {"levels": 2}, "display": {}, )"), kSource);
  ASSERT_EQ(s.contours.size(), 1u);
  EXPECT_FALSE(s.contours[0].closed);
  EXPECT_FALSE(s.contours[0].plane);
  EXPECT_EQ(s.contours[0].id, 1);
  ASSERT_TRUE(s.display);
  EXPECT_EQ(s.display->window, trusmesh::Display{}.window);
  const vspring::FitOptions defaults;
  EXPECT_TRUE(s.has_fit);
  EXPECT_EQ(s.fit.levels, 2);
  EXPECT_EQ(s.fit.resolution, defaults.resolution);
  EXPECT_EQ(s.fit.normal_spring, defaults.normal_spring);
  EXPECT_EQ(s.fit.robust, defaults.robust);
  // A "fit" with some fields is written back with all of them.
  const auto j = nlohmann::json::parse(serialize_session(s));
  EXPECT_EQ(j["fit"]["levels"], 2);
  EXPECT_EQ(j["fit"]["resolution"], defaults.resolution);
  EXPECT_EQ(j["fit"].size(), 11u);
}

TEST(SessionJson, MissingIdsGetTheNextFreeId) {
  const std::string p = R"("points": [[0, 0, 0], [1, 0, 0]])";
  const Session s = parse_session(doc("[{" + p + "}, {\"id\": 7, " + p + "}, {" + p + "}, {\"id\": 2, " + p + "}]"), kSource);
  ASSERT_EQ(s.contours.size(), 4u);
  EXPECT_EQ(s.contours[0].id, 8);
  EXPECT_EQ(s.contours[1].id, 7);
  EXPECT_EQ(s.contours[2].id, 9);
  EXPECT_EQ(s.contours[3].id, 2);
}

TEST(SessionJson, PlaneNormalIsNormalised) {
  const Session s = parse_session(
      doc(R"([{"plane": {"origin": [1, 2, 3], "normal": [0, 0, 2]}, "points": [[0, 0, 0], [1, 0, 0]]}])"), kSource);
  ASSERT_TRUE(s.contours[0].plane);
  EXPECT_EQ(s.contours[0].plane->normal, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(s.contours[0].plane->origin, Eigen::Vector3d(1, 2, 3));
}

TEST(SessionJson, IntegralFloatsAreAcceptedAsIntegers) {
  const Session s = parse_session(doc("[]", R"("fit": {"resolution": 8.0}, )"), kSource);
  EXPECT_EQ(s.fit.resolution, 8);
}

TEST(SessionJson, Sha256IsLowercased) {
  const Session s = parse_session(doc("[]", R"("image": {"path": "a.mha", "sha256": ")" + std::string(64, 'F') + "\"}, "), kSource);
  EXPECT_EQ(s.image->sha256, std::string(64, 'f'));
}

// ------------------------------------------------------------ unknown fields

TEST(SessionJson, UnknownFieldsAtEveryLevelAreKept) {
  const std::string text = R"({
    "format": "trusmesh.session", "version": 1, "units": "mm",
    "created_by": {"tool": "other", "list": [1, 2.5, "x", null, {"deep": true}]},
    "image": {"path": "img.mha", "sha256": "", "modality": "TRUS", "spacing_hint": [0.5, 0.5, 0.5]},
    "display": {"window": 100, "level": 50, "colormap": "gray", "zoom": 1.25},
    "contours": [
      {"id": 3, "closed": true, "points": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "label": "base", "color": [255, 0, 0],
       "plane": {"origin": [0, 0, 0], "normal": [0, 0, 1]}},
      {"id": 4, "points": [[0, 0, 1], [1, 0, 1]], "note": null}
    ],
    "fit": {"levels": 1, "future_option": {"a": [1, 2]}, "experimental": false},
    "zzz_last": 1e-300
  })";
  const Session s = parse_session(text, kSource);
  EXPECT_EQ(s.extra.size(), 2u);
  EXPECT_EQ(s.image->extra.size(), 2u);
  EXPECT_EQ(s.display->extra.size(), 2u);
  EXPECT_EQ(s.contours[0].extra.size(), 2u);
  EXPECT_EQ(s.contours[1].extra.size(), 1u);
  EXPECT_EQ(s.fit_extra.size(), 2u);
  EXPECT_EQ(s.contours[0].extra.at("label"), "\"base\"");

  const auto in = nlohmann::json::parse(text);
  const auto out = nlohmann::json::parse(serialize_session(s));
  for (const char* key : {"created_by", "zzz_last"}) EXPECT_EQ(out[key], in[key]) << key;
  for (const char* key : {"modality", "spacing_hint"}) EXPECT_EQ(out["image"][key], in["image"][key]) << key;
  for (const char* key : {"colormap", "zoom"}) EXPECT_EQ(out["display"][key], in["display"][key]) << key;
  for (const char* key : {"label", "color"}) EXPECT_EQ(out["contours"][0][key], in["contours"][0][key]) << key;
  EXPECT_TRUE(out["contours"][1].contains("note"));
  EXPECT_TRUE(out["contours"][1]["note"].is_null());
  for (const char* key : {"future_option", "experimental"}) EXPECT_EQ(out["fit"][key], in["fit"][key]) << key;
  // And a second round changes nothing.
  EXPECT_EQ(serialize_session(parse_session(serialize_session(s), kSource)), serialize_session(s));
}

TEST(SessionJson, BadKeptFieldsAreRefusedOnSave) {
  Session s;
  s.extra["broken"] = "{not json";
  EXPECT_THROW(serialize_session(s), std::invalid_argument);
  s.extra = {{"contours", "[]"}};  // would shadow a known field
  EXPECT_THROW(serialize_session(s), std::invalid_argument);
}

// ------------------------------------------------------------ errors

struct ErrorCase {
  const char* name;
  std::string text;
  std::string expected;  // a substring of the message (after "my_session.json: ")
};

class SessionJsonError : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(SessionJsonError, NamesTheFileAndThePath) {
  const std::string message = error_of(GetParam().text);
  EXPECT_EQ(message.rfind(kSource + ": ", 0), 0u) << message;
  EXPECT_NE(message.find(GetParam().expected), std::string::npos) << "message: " << message;
}

const std::string kP2 = R"("points": [[0, 0, 0], [1, 0, 0]])";
/// Three good contours, then `c3` as contours[3].
std::string with_contour3(const std::string& c3) {
  return doc("[" + kTwoPoints + ", " + kTwoPoints + ", " + kTwoPoints + ", " + c3 + "]");
}
const std::string kEightPointsBadLast = R"({"points": [[0,0,0],[1,0,0],[2,0,0],[3,0,0],[4,0,0],[5,0,0],[6,0,0],)";

INSTANTIATE_TEST_SUITE_P(
    All, SessionJsonError,
    ::testing::Values(
        ErrorCase{"empty", "  \n", "the file is empty"},
        ErrorCase{"syntax", "{\n  \"format\": \"trusmesh.session\",\n  \"version\": 1,,\n}", "invalid JSON at line 3, column"},
        ErrorCase{"syntax_path", doc(R"([{"points": [[0, 0, 0] [1, 0, 0]]}])"), "(near contours[0].points[1])"},
        ErrorCase{"truncated", R"({"format": "trusmesh.session", "version": 1, "contours": [)", "invalid JSON at line 1"},
        ErrorCase{"not_object", "[1, 2]", "expected a JSON object at the top level, got an array of 2 values"},
        ErrorCase{"format_missing", R"({"version": 1, "contours": []})", "format: missing"},
        ErrorCase{"format_wrong", R"({"format": "something.else", "version": 1, "contours": []})",
                  "format: expected \"trusmesh.session\", got string \"something.else\""},
        ErrorCase{"version_missing", R"({"format": "trusmesh.session", "contours": []})", "version: missing"},
        ErrorCase{"version_string", R"({"format": "trusmesh.session", "version": "1", "contours": []})",
                  "version: expected an integer, got string \"1\""},
        ErrorCase{"version_newer", R"({"format": "trusmesh.session", "version": 3, "contours": {"v3": "stuff"}})",
                  "version: this file is version 3, newer than this program understands (1); update trusmesh"},
        ErrorCase{"version_zero", R"({"format": "trusmesh.session", "version": 0, "contours": []})", "version: expected 1"},
        ErrorCase{"units", R"({"format": "trusmesh.session", "version": 1, "units": "cm", "contours": []})",
                  "units: only \"mm\" is supported, got string \"cm\""},
        ErrorCase{"contours_missing", R"({"format": "trusmesh.session", "version": 1})", "contours: missing"},
        ErrorCase{"contours_type", doc("{}"), "contours: expected an array, got an object"},
        ErrorCase{"contour_type", doc("[" + kTwoPoints + ", 5]"), "contours[1]: expected an object, got 5"},
        ErrorCase{"points_missing", doc(R"([{"id": 1}])"), "contours[0].points: missing"},
        ErrorCase{"one_point", doc(R"([{"points": [[1, 2, 3]]}])"),
                  "contours[0].points: a contour needs at least 2 points, got 1"},
        ErrorCase{"point_shape", with_contour3(R"({"points": [[0, 0, 0], [1, 0]]})"),
                  "contours[3].points[1]: expected [x, y, z] (an array of 3 numbers), got an array of 2 values"},
        ErrorCase{"point_null", with_contour3(kEightPointsBadLast + R"([7, null, 0]]})"),
                  "contours[3].points[7][1]: expected a number, got null"},
        ErrorCase{"point_string", with_contour3(kEightPointsBadLast + R"([7, "0", 0]]})"),
                  "contours[3].points[7][1]: expected a number, got string \"0\""},
        ErrorCase{"point_overflow", with_contour3(kEightPointsBadLast + R"([7, 1e400, 0]]})"),
                  "contours[3].points[7][1]: not a finite number"},
        ErrorCase{"point_nan", with_contour3(kEightPointsBadLast + R"([NaN, 0, 0]]})"),
                  "contours[3].points[7][0]: not a finite number ('NaN'"},
        ErrorCase{"point_infinity", with_contour3(kEightPointsBadLast + R"([0, 0, -Infinity]]})"),
                  "contours[3].points[7][2]: not a finite number ('-Infinity'"},
        ErrorCase{"point_absurd", with_contour3(kEightPointsBadLast + R"([7, 0, 100000.5]]})"),
                  "contours[3].points[7][2]: absurd coordinate 100000.5 mm"},
        ErrorCase{"id_duplicate", doc(R"([{"id": 5, )" + kP2 + R"(}, {"id": 1, )" + kP2 + R"(}, {"id": 5, )" + kP2 + "}]"),
                  "contours[2].id: duplicate id 5 (also contours[0])"},
        ErrorCase{"id_zero", doc(R"([{"id": 0, )" + kP2 + "}]"), "contours[0].id: must be an integer >= 1, got 0"},
        ErrorCase{"id_negative", doc(R"([{"id": -4, )" + kP2 + "}]"), "contours[0].id: must be an integer >= 1"},
        ErrorCase{"id_fraction", doc(R"([{"id": 1.5, )" + kP2 + "}]"), "contours[0].id: expected an integer >= 1, got 1.5"},
        ErrorCase{"id_string", doc(R"([{"id": "a", )" + kP2 + "}]"), "contours[0].id: expected an integer >= 1"},
        ErrorCase{"closed_type", doc(R"([{"closed": 1, )" + kP2 + "}]"), "contours[0].closed: expected true or false, got 1"},
        ErrorCase{"plane_type", doc(R"([{"plane": [0, 0, 1], )" + kP2 + "}]"), "contours[0].plane: expected an object"},
        ErrorCase{"plane_origin_missing", doc(R"([{"plane": {"normal": [0, 0, 1]}, )" + kP2 + "}]"),
                  "contours[0].plane.origin: missing"},
        ErrorCase{"plane_zero_normal", doc(R"([)" + kTwoPoints + R"(, {"plane": {"origin": [0, 0, 0], "normal": [0, 0, 0]}, )" + kP2 + "}]"),
                  "contours[1].plane.normal: zero length"},
        ErrorCase{"plane_absurd_origin", doc(R"([{"plane": {"origin": [0, -2e5, 0], "normal": [0, 0, 1]}, )" + kP2 + "}]"),
                  "contours[0].plane.origin[1]: absurd coordinate"},
        ErrorCase{"image_type", doc("[]", R"("image": "a.mha", )"), "image: expected an object, got string \"a.mha\""},
        ErrorCase{"image_path_missing", doc("[]", R"("image": {"sha256": ""}, )"), "image.path: missing"},
        ErrorCase{"image_path_type", doc("[]", R"("image": {"path": 3}, )"), "image.path: expected a string, got 3"},
        ErrorCase{"image_sha", doc("[]", R"("image": {"path": "a.mha", "sha256": "abc"}, )"),
                  "image.sha256: expected 64 hexadecimal digits"},
        ErrorCase{"display_window", doc("[]", R"("display": {"window": 0}, )"), "display.window: must be > 0, got 0"},
        ErrorCase{"display_level", doc("[]", R"("display": {"level": true}, )"), "display.level: expected a number, got boolean true"},
        // issue 12: the display's speckle filter
        ErrorCase{"display_speckle_unknown", doc("[]", R"("display": {"speckle": "gaussian"}, )"),
                  "display.speckle: expected \"off\", \"median\", \"curvature-flow\" or \"anisotropic-diffusion\", got \"gaussian\""},
        ErrorCase{"display_speckle_type", doc("[]", R"("display": {"speckle": true}, )"),
                  "display.speckle: expected a string, got boolean true"},
        ErrorCase{"fit_type", doc("[]", R"("fit": [], )"), "fit: expected an object, got an array of 0 values"},
        ErrorCase{"fit_resolution_range", doc("[]", R"("fit": {"resolution": 65}, )"),
                  "fit.resolution: must be an integer from 1 to 64, got 65"},
        ErrorCase{"fit_resolution_zero", doc("[]", R"("fit": {"resolution": 0}, )"), "fit.resolution: must be an integer from 1 to 64"},
        ErrorCase{"fit_resolution_type", doc("[]", R"("fit": {"resolution": "8"}, )"),
                  "fit.resolution: expected an integer from 1 to 64, got string \"8\""},
        ErrorCase{"fit_levels", doc("[]", R"("fit": {"levels": 4}, )"), "fit.levels: must be an integer from 0 to 3, got 4"},
        ErrorCase{"fit_levels_negative", doc("[]", R"("fit": {"levels": -1}, )"), "fit.levels: must be an integer from 0 to 3"},
        ErrorCase{"fit_normal_spring", doc("[]", R"("fit": {"normal_spring": -0.1}, )"), "fit.normal_spring: must be >= 0, got -0.1"},
        ErrorCase{"fit_tangential_spring", doc("[]", R"("fit": {"tangential_spring": null}, )"),
                  "fit.tangential_spring: expected a number, got null"},
        ErrorCase{"fit_external_spring", doc("[]", R"("fit": {"external_spring": -1}, )"), "fit.external_spring: must be >= 0"},
        ErrorCase{"fit_spacing", doc("[]", R"("fit": {"sample_spacing_mm": 0}, )"), "fit.sample_spacing_mm: must be > 0, got 0"},
        ErrorCase{"fit_tolerance", doc("[]", R"("fit": {"tolerance_mm": -1e-3}, )"), "fit.tolerance_mm: must be > 0"},
        ErrorCase{"fit_iterations", doc("[]", R"("fit": {"max_iterations": 0}, )"), "fit.max_iterations: must be an integer >= 1, got 0"},
        ErrorCase{"fit_robust", doc("[]", R"("fit": {"robust": "yes"}, )"), "fit.robust: expected true or false, got string \"yes\""},
        ErrorCase{"fit_robust_scale", doc("[]", R"("fit": {"robust_scale_mm": 0}, )"), "fit.robust_scale_mm: must be > 0"},
        ErrorCase{"uncertainty_negative", with_contour3(R"({"uncertainty_mm": -0.5, )" + kP2 + "}"),
                  "contours[3].uncertainty_mm: must be >= 0, got -0.5"},
        ErrorCase{"uncertainty_string", doc(R"([{"uncertainty_mm": "1", )" + kP2 + "}]"),
                  "contours[0].uncertainty_mm: expected a number, got string \"1\""},
        ErrorCase{"uncertainty_null", doc(R"([{"uncertainty_mm": null, )" + kP2 + "}]"),
                  "contours[0].uncertainty_mm: expected a number, got null"},
        ErrorCase{"uncertainty_overflow", doc(R"([{"uncertainty_mm": 1e400, )" + kP2 + "}]"),
                  "contours[0].uncertainty_mm: not a finite number"},
        ErrorCase{"uncertainty_nan", doc(R"([{"uncertainty_mm": NaN, )" + kP2 + "}]"),
                  "contours[0].uncertainty_mm: not a finite number ('NaN'"},
        ErrorCase{"session_uncertainty_negative", doc("[]", R"("uncertainty_mm": -1, )"), "uncertainty_mm: must be >= 0, got -1"},
        ErrorCase{"session_uncertainty_type", doc("[]", R"("uncertainty_mm": [0.5], )"),
                  "uncertainty_mm: expected a number, got an array of 1 value"},
        ErrorCase{"session_uncertainty_infinite", doc("[]", R"("uncertainty_mm": -Infinity, )"),
                  "uncertainty_mm: not a finite number ('-Infinity'"},
        // issue 12: a contour's "source" and "confidence"
        ErrorCase{"source_unknown", with_contour3(R"({"source": "auto", )" + kP2 + "}"),
                  "contours[3].source: expected \"hand\", \"snapped\" or \"proposed\", got \"auto\""},
        ErrorCase{"source_case", doc(R"([{"source": "Hand", )" + kP2 + "}]"),
                  "contours[0].source: expected \"hand\", \"snapped\" or \"proposed\", got \"Hand\""},
        ErrorCase{"source_type", doc(R"([{"source": 1, )" + kP2 + "}]"), "contours[0].source: expected a string, got 1"},
        ErrorCase{"source_null", doc(R"([{"source": null, )" + kP2 + "}]"), "contours[0].source: expected a string, got null"},
        ErrorCase{"confidence_type", doc(R"([{"confidence": 0.5, )" + kP2 + "}]"),
                  "contours[0].confidence: expected an array, got 0.5"},
        ErrorCase{"confidence_too_few", with_contour3(R"({"confidence": [0.5], )" + kP2 + "}"),
                  "contours[3].confidence: expected 2 values (one per point), got 1"},
        ErrorCase{"confidence_too_many", doc(R"([{"confidence": [0.5, 1, 1], )" + kP2 + "}]"),
                  "contours[0].confidence: expected 2 values (one per point), got 3"},
        ErrorCase{"confidence_above_one", doc(R"([{)" + kP2 + R"(, "confidence": [0.5, 1.5]}])"),
                  "contours[0].confidence[1]: must be from 0 to 1, got 1.5"},
        ErrorCase{"confidence_negative", doc(R"([{)" + kP2 + R"(, "confidence": [-0.25, 1]}])"),
                  "contours[0].confidence[0]: must be from 0 to 1, got -0.25"},
        ErrorCase{"confidence_nan", doc(R"([{)" + kP2 + R"(, "confidence": [NaN, 1]}])"),
                  "contours[0].confidence[0]: not a finite number ('NaN'"},
        ErrorCase{"confidence_null", doc(R"([{)" + kP2 + R"(, "confidence": [0.5, null]}])"),
                  "contours[0].confidence[1]: expected a number, got null"},
        ErrorCase{"confidence_string", doc(R"([{)" + kP2 + R"(, "confidence": ["1", 1]}])"),
                  "contours[0].confidence[0]: expected a number, got string \"1\""}),
    [](const ::testing::TestParamInfo<ErrorCase>& info) { return std::string(info.param.name); });

TEST(SessionJson, NewerVersionMessageIsExact) {
  EXPECT_EQ(error_of(R"({"format": "trusmesh.session", "version": 3, "contours": []})"),
            "my_session.json: version: this file is version 3, newer than this program understands (1); update trusmesh");
}

TEST(SessionJson, MissingFileNamesIt) {
  try {
    trusmesh::io::read_session("/nonexistent/dir/s.json");
    FAIL();
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), "/nonexistent/dir/s.json");
  }
}

TEST(SessionJson, ReadErrorsNameThePath) {
  TempDir dir;
  const std::string path = (dir.path / "bad.json").string();
  std::ofstream(path) << doc(R"([{"points": [[1, 2, 3]]}])");
  try {
    trusmesh::io::read_session(path);
    FAIL();
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": contours[0].points: a contour needs at least 2 points, got 1");
  }
}

// ------------------------------------------------------------ atomic writes

TEST(SessionJson, FailedSerialisationLeavesTheFileUntouched) {
  TempDir dir;
  const fs::path path = dir.path / "s.json";
  trusmesh::io::write_session(path.string(), rich_session());
  const std::string before = slurp(path);
  Session bad = rich_session();
  bad.contours[2].points[5].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(trusmesh::io::write_session(path.string(), bad), std::invalid_argument);
  EXPECT_EQ(slurp(path), before);
  Session dup = rich_session();
  dup.contours[1].id = dup.contours[0].id;
  EXPECT_THROW(trusmesh::io::write_session(path.string(), dup), std::invalid_argument);
  EXPECT_EQ(slurp(path), before);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()), 1);
}

TEST(SessionJson, FailedWriteLeavesTheFileUntouched) {
  TempDir dir;
  const fs::path file = dir.path / "not_a_folder";
  std::ofstream(file) << "original bytes";
  // The target's parent is a file: the write must fail and change nothing.
  EXPECT_THROW(trusmesh::io::write_session((file / "s.json").string(), rich_session()), FileError);
  EXPECT_THROW(trusmesh::io::write_session((dir.path / "missing" / "s.json").string(), rich_session()), FileError);
  EXPECT_EQ(slurp(file), "original bytes");
  // A target that is a folder is refused as well.
  EXPECT_THROW(trusmesh::io::write_session(dir.path.string(), rich_session()), FileError);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()), 1);
}

// ------------------------------------------------------------ SHA-256

TEST(Sha256, StandardVectors) {
  using trusmesh::io::sha256_hex;
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, FileMatchesBytes) {
  TempDir dir;
  const fs::path path = dir.path / "img.raw";
  std::string bytes(3 * (1 << 20) + 17, '\0');  // more than one read chunk
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>((i * 2654435761u) >> 13);
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  EXPECT_EQ(trusmesh::io::sha256_file(path.string()), trusmesh::io::sha256_hex(bytes));
  EXPECT_THROW(trusmesh::io::sha256_file((dir.path / "missing.raw").string()), FileError);
  EXPECT_THROW(trusmesh::io::sha256_file(dir.path.string()), FileError);
}

// ------------------------------------------------------------ uncertainty (issue 10)

TEST(SessionJsonUncertainty, RoundTripOfBothFields) {
  Session a = rich_session();
  a.uncertainty_mm = 0.75;
  a.contours[0].uncertainty_mm = 0.0;  // exact
  a.contours[1].uncertainty_mm = 1.0 / 3.0;
  a.contours[3].uncertainty_mm = -0.0;
  const std::string text = serialize_session(a);
  const Session b = parse_session(text, kSource);
  ASSERT_TRUE(b.uncertainty_mm);
  EXPECT_EQ(*b.uncertainty_mm, 0.75);
  ASSERT_TRUE(b.contours[0].uncertainty_mm);
  EXPECT_EQ(*b.contours[0].uncertainty_mm, 0.0);
  ASSERT_TRUE(b.contours[1].uncertainty_mm);
  EXPECT_EQ(*b.contours[1].uncertainty_mm, 1.0 / 3.0);  // bit-exact
  EXPECT_FALSE(b.contours[2].uncertainty_mm);            // absent stays absent
  ASSERT_TRUE(b.contours[3].uncertainty_mm);
  EXPECT_TRUE(std::signbit(*b.contours[3].uncertainty_mm));
  EXPECT_EQ(serialize_session(b), text);  // stable text

  // Where they are written: the session's default at the top level (not in
  // "fit"), before "contours"; a contour's after "closed".
  const auto j = nlohmann::ordered_json::parse(text);
  EXPECT_EQ(j["uncertainty_mm"], 0.75);
  EXPECT_FALSE(j["fit"].contains("uncertainty_mm"));
  EXPECT_EQ(j["fit"].size(), 11u);
  std::vector<std::string> top, contour;
  for (const auto& item : j.items()) top.push_back(item.key());
  for (const auto& item : j["contours"][1].items()) contour.push_back(item.key());
  EXPECT_EQ(top, (std::vector<std::string>{"format", "version", "units", "image", "display", "uncertainty_mm", "contours", "fit"}));
  EXPECT_EQ(contour, (std::vector<std::string>{"id", "closed", "uncertainty_mm", "plane", "points"}));
  EXPECT_FALSE(j["contours"][2].contains("uncertainty_mm"));
  EXPECT_NE(text.find("\n      \"uncertainty_mm\": 0.0,\n"), std::string::npos) << text.substr(0, 400);
}

TEST(SessionJsonUncertainty, SessionWithoutThemResavesWithoutTheKeys) {
  // A file written by the writer before issue 10 has neither key; reading
  // and saving it again gives the same bytes, without "uncertainty_mm".
  const std::string old_text = serialize_session(rich_session());
  ASSERT_EQ(old_text.find("uncertainty_mm"), std::string::npos);
  const Session s = parse_session(old_text, kSource);
  EXPECT_FALSE(s.uncertainty_mm);
  for (const Contour& c : s.contours) EXPECT_FALSE(c.uncertainty_mm);
  EXPECT_EQ(serialize_session(s), old_text);

  // The same through files: write, read, write again.
  TempDir dir;
  const std::string path = (dir.path / "old.json").string();
  std::ofstream(path, std::ios::binary) << old_text;
  trusmesh::io::write_session(path, trusmesh::io::read_session(path));
  EXPECT_EQ(slurp(path), old_text);
}

TEST(SessionJsonUncertainty, CommittedSessionsResaveByteForByte) {
  // The committed sessions were written before issue 10: a re-save keeps
  // every byte (in particular, no new key in "fit").
  for (const char* name : {"data/synthetic/demo-session.json", "data/synthetic/phantom/session.json"}) {
    const std::string path = std::string(TRUSMESH_SOURCE_DIR) + "/" + name;
    const std::string text = slurp(path);
    ASSERT_FALSE(text.empty()) << path;
    EXPECT_EQ(serialize_session(trusmesh::io::read_session(path)), text) << name;
  }
}

TEST(SessionJsonUncertainty, FitObjectGetsNoNewKey) {
  // An old session's "fit" object is re-written with the fields it always
  // had: the session's default sigma is not a "fit" field.
  Session s = parse_session(doc("[" + kTwoPoints + "]", R"("fit": {"levels": 0}, )"), kSource);
  s.fit.uncertainty_mm = 2.5;  // a program may set it; it is not stored in "fit"
  const auto j = nlohmann::json::parse(serialize_session(s));
  EXPECT_FALSE(j["fit"].contains("uncertainty_mm"));
  EXPECT_FALSE(j.contains("uncertainty_mm"));
  EXPECT_EQ(nlohmann::json::parse(trusmesh::io::serialize_fit_options(s.fit)).count("uncertainty_mm"), 0u);
}

TEST(SessionJsonUncertainty, ReadErrorNamesTheFileAndThePath) {
  TempDir dir;
  const std::string path = (dir.path / "bad.json").string();
  std::ofstream(path) << with_contour3(R"({"uncertainty_mm": -1, )" + kP2 + "}");
  try {
    trusmesh::io::read_session(path);
    FAIL();
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": contours[3].uncertainty_mm: must be >= 0, got -1");
  }
  std::ofstream(path) << doc("[]", R"("uncertainty_mm": true, )");
  try {
    trusmesh::io::read_session(path);
    FAIL();
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": uncertainty_mm: expected a number, got boolean true");
  }
}

TEST(SessionJsonUncertainty, UnreadableValuesAreRefusedOnSave) {
  TempDir dir;
  const fs::path path = dir.path / "s.json";
  trusmesh::io::write_session(path.string(), rich_session());
  const std::string before = slurp(path);
  for (double bad : {-0.5, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    Session c = rich_session();
    c.contours[2].uncertainty_mm = bad;
    EXPECT_THROW(trusmesh::io::write_session(path.string(), c), std::invalid_argument) << bad;
    Session t = rich_session();
    t.uncertainty_mm = bad;
    EXPECT_THROW(trusmesh::io::write_session(path.string(), t), std::invalid_argument) << bad;
  }
  EXPECT_EQ(slurp(path), before);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()), 1);
}

TEST(SessionJsonUncertainty, ToFitInputCarriesIdsAndUncertainty) {
  // A contour's own sigma wins, then the session's default, else NaN (the
  // fit's FitOptions::uncertainty_mm applies). Ids are the session's.
  const std::string p = R"("points": [[0, 0, 0], [1, 0, 0]])";
  const std::string contours = "[{\"id\": 4, \"uncertainty_mm\": 0, " + p + "}, {\"id\": 9, " + p + "}, {" + p +
                               "}, {\"id\": 2, \"uncertainty_mm\": 1.25, " + p + "}]";
  Session s = parse_session(doc(contours, R"("uncertainty_mm": 0.8, )"), kSource);
  auto in = trusmesh::to_fit_input(s);
  ASSERT_EQ(in.size(), 4u);
  EXPECT_EQ(in[0].id, 4);
  EXPECT_EQ(in[1].id, 9);
  EXPECT_EQ(in[2].id, 10);  // the next free id
  EXPECT_EQ(in[3].id, 2);
  EXPECT_EQ(in[0].uncertainty_mm, 0.0);
  EXPECT_EQ(in[1].uncertainty_mm, 0.8);
  EXPECT_EQ(in[2].uncertainty_mm, 0.8);
  EXPECT_EQ(in[3].uncertainty_mm, 1.25);
  EXPECT_EQ(trusmesh::effective_uncertainty(s, 1, 3.0), 0.8);
  EXPECT_EQ(trusmesh::effective_uncertainty(s, 3, 3.0), 1.25);

  s.uncertainty_mm.reset();  // no session default: NaN, or the caller's fallback
  in = trusmesh::to_fit_input(s);
  EXPECT_EQ(in[0].uncertainty_mm, 0.0);
  EXPECT_TRUE(std::isnan(in[1].uncertainty_mm));
  EXPECT_TRUE(std::isnan(in[2].uncertainty_mm));
  EXPECT_EQ(in[3].uncertainty_mm, 1.25);
  EXPECT_EQ(trusmesh::effective_uncertainty(s, 1, 3.0), 3.0);
  EXPECT_EQ(in[1].points.rows(), 2);
  EXPECT_EQ(in[1].points(1, 0), 1.0);
}

// ------------------------------------------------------------ source and confidence (issue 12)

TEST(SessionJsonSource, RoundTripOfSourceAndConfidence) {
  Session a = rich_session();
  a.contours[0].source = trusmesh::ContourSource::Proposed;
  for (size_t i = 0; i < a.contours[0].points.size(); ++i) a.contours[0].confidence.push_back(i / 49.0);
  a.contours[0].confidence[1] = 1.0 / 3.0;
  a.contours[1].source = trusmesh::ContourSource::Snapped;
  a.contours[2].source = trusmesh::ContourSource::Hand;  // stated explicitly: kept
  a.contours[3].confidence.assign(a.contours[3].points.size(), 0.0);  // confidence without a source
  const std::string text = serialize_session(a);
  const Session b = parse_session(text, kSource);
  ASSERT_EQ(b.contours.size(), 4u);
  EXPECT_EQ(b.contours[0].source, trusmesh::ContourSource::Proposed);
  EXPECT_EQ(b.contours[0].confidence, a.contours[0].confidence);  // bit-exact
  EXPECT_EQ(b.contours[1].source, trusmesh::ContourSource::Snapped);
  EXPECT_TRUE(b.contours[1].confidence.empty());
  EXPECT_EQ(b.contours[2].source, trusmesh::ContourSource::Hand);
  EXPECT_FALSE(b.contours[3].source);
  EXPECT_EQ(b.contours[3].source_of(), trusmesh::ContourSource::Hand);
  EXPECT_EQ(b.contours[3].confidence, a.contours[3].confidence);
  EXPECT_EQ(serialize_session(b), text);  // stable text

  // Where they are written: "source" after "closed", "confidence" after
  // "points", on one line; only when set.
  const auto j = nlohmann::ordered_json::parse(text);
  std::vector<std::string> keys;
  for (const auto& item : j["contours"][0].items()) keys.push_back(item.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"id", "closed", "source", "plane", "points", "confidence"}));
  EXPECT_EQ(j["contours"][0]["source"], "proposed");
  EXPECT_EQ(j["contours"][1]["source"], "snapped");
  EXPECT_EQ(j["contours"][2]["source"], "hand");
  EXPECT_FALSE(j["contours"][3].contains("source"));
  EXPECT_FALSE(j["contours"][1].contains("confidence"));
  EXPECT_NE(text.find("\"confidence\": [0.0, 0.3333333333333333, "), std::string::npos);

  // Through files too, with an unknown contour field kept alongside.
  a.contours[0].extra["note"] = "\"checked\"";
  TempDir dir;
  const std::string path = (dir.path / "s.json").string();
  trusmesh::io::write_session(path, a);
  const Session c = trusmesh::io::read_session(path);
  EXPECT_EQ(c.contours[0].extra.at("note"), "\"checked\"");
  EXPECT_EQ(c.contours[0].confidence, a.contours[0].confidence);
  EXPECT_EQ(serialize_session(c), slurp(path));
}

TEST(SessionJsonSource, SessionsWithoutThemLoadAsHandAndResaveUnchanged) {
  const std::string old_text = serialize_session(rich_session());
  ASSERT_EQ(old_text.find("\"source\""), std::string::npos);
  ASSERT_EQ(old_text.find("confidence"), std::string::npos);
  const Session s = parse_session(old_text, kSource);
  for (const Contour& c : s.contours) {
    EXPECT_FALSE(c.source);
    EXPECT_EQ(c.source_of(), trusmesh::ContourSource::Hand);
    EXPECT_TRUE(c.confidence.empty());
  }
  EXPECT_EQ(serialize_session(s), old_text);
  // The committed sessions (written before issue 12) re-save byte for byte.
  for (const char* name : {"data/synthetic/demo-session.json", "data/synthetic/phantom/session.json"}) {
    const std::string path = std::string(TRUSMESH_SOURCE_DIR) + "/" + name;
    const std::string text = slurp(path);
    ASSERT_FALSE(text.empty()) << path;
    const Session t = trusmesh::io::read_session(path);
    for (const Contour& c : t.contours) EXPECT_EQ(c.source_of(), trusmesh::ContourSource::Hand) << name;
    EXPECT_EQ(serialize_session(t), text) << name;
  }
}

TEST(SessionJsonSource, NamesParseBack) {
  for (auto src : {trusmesh::ContourSource::Hand, trusmesh::ContourSource::Snapped, trusmesh::ContourSource::Proposed}) {
    trusmesh::ContourSource back = trusmesh::ContourSource::Hand;
    ASSERT_TRUE(trusmesh::parse_contour_source(trusmesh::contour_source_name(src), back));
    EXPECT_EQ(back, src);
  }
  trusmesh::ContourSource x;
  EXPECT_FALSE(trusmesh::parse_contour_source("", x));
  EXPECT_FALSE(trusmesh::parse_contour_source("PROPOSED", x));
}

TEST(SessionJsonSource, UnsavableValuesAreRefusedBeforeWriting) {
  const auto refused = [](const Session& s, const std::string& part) {
    try {
      serialize_session(s);
      ADD_FAILURE() << "saved: " << part;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  Session s = rich_session();
  s.contours[1].confidence.assign(s.contours[1].points.size() - 1, 0.5);
  refused(s, "contours[1].confidence has " + std::to_string(s.contours[1].points.size() - 1) + " values for " +
                 std::to_string(s.contours[1].points.size()) + " points");
  s = rich_session();
  s.contours[2].confidence.assign(s.contours[2].points.size(), 0.5);
  s.contours[2].confidence[7] = 1.0000001;
  refused(s, "contours[2].confidence[7] is 1.0000001 (must be from 0 to 1)");
  s.contours[2].confidence[7] = std::numeric_limits<double>::quiet_NaN();
  refused(s, "contours[2].confidence[7] is not finite");
  s.contours[2].confidence[7] = -1;
  refused(s, "contours[2].confidence[7] is -1");

  // An existing file is left as it was.
  TempDir dir;
  const std::string path = (dir.path / "keep.json").string();
  std::ofstream(path, std::ios::binary) << "old bytes";
  EXPECT_THROW(trusmesh::io::write_session(path, s), std::invalid_argument);
  EXPECT_EQ(slurp(path), "old bytes");
}

// ------------------------------------------------------------ display speckle (issue 12)

TEST(SessionJson, DisplaySpeckleRoundTripsAndAbsentStaysAbsent) {
  for (const char* name : {"off", "median", "curvature-flow", "anisotropic-diffusion"}) {
    Session s;
    s.display = trusmesh::Display{180, 60, {}, std::string(name)};
    const std::string text = serialize_session(s);
    const Session back = parse_session(text, kSource);
    ASSERT_TRUE(back.display && back.display->speckle) << name;
    EXPECT_EQ(*back.display->speckle, name);
    EXPECT_EQ(serialize_session(back), text) << "a second round changes nothing";
    EXPECT_EQ(nlohmann::json::parse(text)["display"]["speckle"], name);
  }
  // The underscore spelling (as io::parse_speckle_filter accepts it) reads as the canonical name.
  const Session u = parse_session(doc("[]", R"("display": {"speckle": "curvature_flow"}, )"), kSource);
  EXPECT_EQ(u.display->speckle.value_or(""), "curvature-flow");
  // A session without it: no speckle (the studio shows it off), and none is written back.
  const std::string old = doc("[]", R"("display": {"window": 100, "level": 50}, )");
  const Session o = parse_session(old, kSource);
  ASSERT_TRUE(o.display);
  EXPECT_FALSE(o.display->speckle);
  EXPECT_FALSE(nlohmann::json::parse(serialize_session(o))["display"].contains("speckle"));
  // Written after window and level, before kept unknown fields.
  Session k = parse_session(doc("[]", R"("display": {"zoom": 2, "speckle": "median", "window": 100, "level": 50}, )"), kSource);
  const std::string text = serialize_session(k);
  EXPECT_LT(text.find("\"level\""), text.find("\"speckle\""));
  EXPECT_LT(text.find("\"speckle\""), text.find("\"zoom\""));
}

TEST(SessionJson, DisplaySpeckleUnknownValueIsRefusedOnSaveAndNamesTheFileOnRead) {
  Session s;
  s.display = trusmesh::Display{180, 60, {}, std::string("blur")};
  try {
    serialize_session(s);
    ADD_FAILURE() << "saved an unknown speckle filter";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("display.speckle"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("blur"), std::string::npos) << e.what();
  }
  TempDir dir;
  const fs::path file = dir.path / "bad-speckle.json";
  std::ofstream(file) << doc("[]", R"("display": {"window": 100, "level": 50, "speckle": "Median"}, )");
  try {
    trusmesh::io::read_session(file.string());
    ADD_FAILURE() << "read an unknown speckle filter";
  } catch (const FileError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(file.string()), std::string::npos) << m;
    EXPECT_NE(m.find("display.speckle"), std::string::npos) << m;
    EXPECT_NE(m.find("\"Median\""), std::string::npos) << m;
  }
}

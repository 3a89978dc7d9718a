// io/json_util: the JSON layer under the session and markups readers. Every
// failure is a FileError that names the file and the JSON path of the
// field ("contours[3].points[7]: ..."): empty text, syntax errors (with line
// and column), NaN, nesting too deep, wrong types, out-of-range integers,
// absurd coordinates; fmt() writes numbers that read back; extras() keeps
// unknown members.
#include "io/json_util.h"

#include <gtest/gtest.h>

#include <string>

using namespace trusmesh::io;
using namespace trusmesh::io::json_detail;

namespace {

const std::string kFile = "/data/case 7/session.json";

/// The FileError of `f` ("" if it does not throw one); checks it names kFile.
template <typename F>
std::string problem(F f) {
  try {
    f();
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), kFile);
    EXPECT_EQ(std::string(e.what()), kFile + ": " + e.problem());
    return e.problem();
  }
  return "";
}

}  // namespace

TEST(JsonUtil, EmptyTextSaysWhatWasExpected) {
  EXPECT_EQ(problem([] { parse_json(" \n\t", kFile, "a session"); }), "the file is empty (expected a session)");
  EXPECT_EQ(problem([] { parse_json("", kFile, "a markups file"); }), "the file is empty (expected a markups file)");
}

TEST(JsonUtil, SyntaxErrorsNameTheLineColumnAndTheFieldNearThem) {
  const std::string p = problem([] { parse_json("{\n  \"contours\": [\n    {\"id\": 1,,}\n  ]\n}", kFile, "a session"); });
  EXPECT_EQ(p.rfind("invalid JSON at line 3, column ", 0), 0u) << p;
  EXPECT_NE(p.find("near contours[0]"), std::string::npos) << p;
}

TEST(JsonUtil, NonFiniteNumbersAreNamedWithTheirPath) {
  const std::string p = problem([] { parse_json("{\"contours\": [{\"points\": [[1, 2, NaN]]}]}", kFile, "a session"); });
  EXPECT_NE(p.find("contours[0].points[0][2]: not a finite number ('NaN' at line 1"), std::string::npos) << p;
}

TEST(JsonUtil, NestingDeeperThanTheLimitIsRefusedBeforeParsing) {
  const std::string deep = std::string(kMaxDepth + 1, '[') + std::string(kMaxDepth + 1, ']');
  const std::string p = problem([&] { parse_json(deep, kFile, "a session"); });
  EXPECT_EQ(p.rfind("JSON nested deeper than 200 levels at line 1, column ", 0), 0u) << p;
  const std::string ok = std::string(kMaxDepth, '[') + std::string(kMaxDepth, ']');
  EXPECT_NO_THROW(parse_json(ok, kFile, "a session"));
}

TEST(JsonUtil, TypedAccessNamesTheFieldAndWhatItGot) {
  const Reader r(kFile);
  const json j = json::parse(R"({"name": 3, "closed": "yes", "id": 8.5, "big": 70000, "sigma": -1, "n": 8.0,
                                 "list": {"a": 1}, "obj": [1, 2]})");
  EXPECT_EQ(problem([&] { r.string(j["name"], "contours[3].name"); }), "contours[3].name: expected a string, got 3");
  EXPECT_EQ(problem([&] { r.boolean(j["closed"], "contours[0].closed"); }),
            "contours[0].closed: expected true or false, got string \"yes\"");
  EXPECT_EQ(problem([&] { r.integer(j["id"], "contours[1].id", 1, 1000); }),
            "contours[1].id: expected an integer from 1 to 1000, got 8.5");
  EXPECT_EQ(problem([&] { r.integer(j["big"], "fit.resolution", 1, 64); }),
            "fit.resolution: must be an integer from 1 to 64, got 70000");
  EXPECT_EQ(r.integer(j["n"], "fit.levels", 0, 8), 8);  // an integral float is an integer
  EXPECT_EQ(problem([&] { r.number_at_least(j["sigma"], "uncertainty_mm", 0, true); }), "uncertainty_mm: must be > 0, got -1");
  EXPECT_EQ(problem([&] { r.array(j["list"], "contours"); }), "contours: expected an array, got an object");
  EXPECT_EQ(problem([&] { r.object(j["obj"], "display"); }), "display: expected an object, got an array of 2 values");
  EXPECT_EQ(problem([&] { r.fail("", "version 9 is newer than this program"); }), "version 9 is newer than this program");
}

TEST(JsonUtil, PointsAreThreeFiniteCoordinatesWithinTheBound) {
  const Reader r(kFile);
  const Eigen::Vector3d p = r.point(json::parse("[1.5, -2, 1e4]"), "contours[3].points[7]");
  EXPECT_EQ(p, Eigen::Vector3d(1.5, -2, 1e4));
  EXPECT_EQ(problem([&] { r.point(json::parse("[1, 2]"), "contours[3].points[7]"); }),
            "contours[3].points[7]: expected [x, y, z] (an array of 3 numbers), got an array of 2 values");
  EXPECT_EQ(problem([&] { r.point(json::parse("[1, \"2\", 3]"), "contours[3].points[7]"); }),
            "contours[3].points[7][1]: expected a number, got string \"2\"");
  EXPECT_EQ(problem([&] { r.point(json::parse("[1, 2, 200000.5]"), "contours[3].points[7]"); }),
            "contours[3].points[7][2]: absurd coordinate 200000.5 mm (beyond +-1e5 mm; wrong units?)");
  EXPECT_NO_THROW(r.point(json::parse("[-100000, 0, 100000]"), "p"));  // the bound itself is allowed
}

TEST(JsonUtil, FmtWritesTheShortestTextThatReadsBack) {
  EXPECT_EQ(fmt(0), "0");
  EXPECT_EQ(fmt(-42), "-42");
  EXPECT_EQ(fmt(100000.5), "100000.5");
  EXPECT_EQ(fmt(0.001), "0.001");
  for (double x : {0.1, 1.0 / 3.0, -2.5e-7, 123456.789, 1e20})
    EXPECT_EQ(json::parse(fmt(x)).get<double>(), x) << fmt(x);
}

TEST(JsonUtil, ExtrasAreTheUnknownMembersAsCompactJson) {
  const json j = json::parse(R"({"id": 1, "colour": [1, 0, 0], "note": "left lobe"})");
  const auto extras = Reader::extras(j, {"id"});
  ASSERT_EQ(extras.size(), 2u);
  EXPECT_EQ(extras.at("colour"), "[1,0,0]");
  EXPECT_EQ(extras.at("note"), "\"left lobe\"");
  EXPECT_EQ(got(json("a very long string that goes on and on and on")).size(), std::string("got string ").size() + 40);
}

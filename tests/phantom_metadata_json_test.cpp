// The phantom's metadata as JSON (io/phantom_metadata_json.h): the text the
// phantom's session.json always held (the former hand-written writer, kept
// here as the reference), key order, integer-valued numbers written as
// integers, non-finite numbers refused; with a difficulty preset the
// difficulty and the visibility block, read back (io::parse_phantom_metadata)
// to the same values and text, and every malformed field named with the file.
#include "io/phantom_metadata_json.h"

#include "core/synthetic/phantom.h"
#include "io/atomic_file.h"
#include "io/session_json.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <functional>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

using namespace trusmesh;

namespace {

// The writer core/synthetic/phantom.cpp had before the metadata became a struct: the
// files must not change.
std::string legacy_vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << std::setprecision(10) << "[" << v.x() << "," << v.y() << "," << v.z() << "]";
  return s.str();
}
std::string legacy_json(const PhantomShape& shape, const PhantomScene& sc) {
  std::ostringstream ph;
  ph << std::setprecision(10) << "{\"seed\":" << sc.seed << ",\"volume_ml\":" << shape.volume_ml
     << ",\"center\":" << legacy_vec(shape.center) << ",\"probe_origin\":" << legacy_vec(sc.probe_origin)
     << ",\"probe_axis\":" << legacy_vec(sc.grid.direction.col(2)) << ",\"faded_sectors\":[";
  for (size_t k = 0; k < sc.faded.size(); ++k)
    ph << (k ? "," : "") << "{\"name\":\"" << sc.faded[k].name << "\",\"axis\":" << legacy_vec(sc.faded[k].axis)
       << ",\"half_angle_deg\":" << sc.faded[k].half_angle_deg << ",\"edge_deg\":" << sc.faded[k].edge_deg << "}";
  ph << "],\"calcifications\":[";
  for (size_t k = 0; k < sc.calcifications.size(); ++k)
    ph << (k ? "," : "") << "{\"center\":" << legacy_vec(sc.calcifications[k].center)
       << ",\"radius_mm\":" << sc.calcifications[k].radius_mm << "}";
  ph << "]}";
  return ph.str();
}

}  // namespace

TEST(PhantomMetadataJson, SameTextAsThePhantomFilesAlwaysHeld) {
  for (unsigned seed : {1u, 2u, 3u, 7u, 11u}) {
    PhantomOptions o;
    o.seed = seed;
    o.spacing_mm = 1.0;  // the scene only: no volume is made here
    const PhantomShape shape = phantom_shape(seed, o.center);
    const PhantomScene scene = phantom_scene(shape, o);
    const std::string text = io::phantom_metadata_json(phantom_metadata(shape, scene));
    // The session writer re-parses kept fields (ordered_json), so equal
    // documents of the same key order and number types give equal files.
    const nlohmann::ordered_json got = nlohmann::ordered_json::parse(text);
    const nlohmann::ordered_json want = nlohmann::ordered_json::parse(legacy_json(shape, scene));
    EXPECT_EQ(got.dump(), want.dump()) << "seed " << seed;
    EXPECT_EQ(text, want.dump()) << "seed " << seed;  // compact
  }
}

TEST(PhantomMetadataJson, KeysInOrderAndIntegerValuedNumbersAsIntegers) {
  PhantomMetadata m;
  m.seed = 4;
  m.volume_ml = 37.0438383312345;
  m.center = Eigen::Vector3d(12.5, -31, 46);
  m.faded_sectors.push_back({"anterior", Eigen::Vector3d(0, -1, 0), 25.123456789012, 10.0});
  m.calcifications.push_back({Eigen::Vector3d(1, 2, 3), 1.5});
  const std::string text = io::phantom_metadata_json(m);
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
  std::vector<std::string> keys;
  for (const auto& item : j.items()) keys.push_back(item.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"seed", "volume_ml", "center", "probe_origin", "probe_axis", "faded_sectors",
                                            "calcifications"}));
  EXPECT_TRUE(j["seed"].is_number_unsigned());
  EXPECT_EQ(j["volume_ml"].get<double>(), 37.04383833);  // 10 significant digits
  EXPECT_TRUE(j["center"][2].is_number_integer());       // 46, not 46.0
  EXPECT_TRUE(j["faded_sectors"][0]["edge_deg"].is_number_integer());
  EXPECT_EQ(j["faded_sectors"][0]["name"], "anterior");
  EXPECT_EQ(j["faded_sectors"][0]["half_angle_deg"].get<double>(), 25.12345679);
  EXPECT_EQ(j["calcifications"][0]["radius_mm"].get<double>(), 1.5);
  EXPECT_NE(text.find("\"edge_deg\":10}"), std::string::npos) << text;

  Session s;
  io::set_phantom_metadata(s, m);
  ASSERT_EQ(s.extra.count("phantom"), 1u);
  EXPECT_EQ(s.extra.at("phantom"), text);

  m.calcifications[0].radius_mm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(io::phantom_metadata_json(m), std::invalid_argument);
}

namespace {

/// The metadata of a clinical phantom's scene (no volume is made).
PhantomMetadata clinical_metadata(unsigned seed) {
  PhantomOptions o;
  apply_difficulty(o, PhantomDifficulty::Clinical);
  o.seed = seed;
  o.spacing_mm = 1.0;
  const PhantomShape shape = phantom_shape(seed, o.center);
  return phantom_metadata(shape, phantom_scene(shape, o), o);
}

void expect_near(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const std::string& what) {
  EXPECT_LT((a - b).norm(), 1e-8 * std::max(1.0, b.norm())) << what;
}
void expect_near(double a, double b, const std::string& what) { EXPECT_NEAR(a, b, 1e-9 * std::max(1.0, std::abs(b))) << what; }

/// What parse_phantom_metadata says about `text` (the error's message), "" if it reads.
std::string parse_error(const std::string& text) {
  try {
    io::parse_phantom_metadata(text, "/some/where/session.json");
  } catch (const io::FileError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(PhantomMetadataJson, RoundTripsWithAPreset) {
  for (unsigned seed : {1u, 5u}) {
    const PhantomMetadata m = clinical_metadata(seed);
    ASSERT_TRUE(m.visibility.has_value());
    const std::string text = io::phantom_metadata_json(m);
    const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
    EXPECT_EQ(j["difficulty"], "clinical");
    ASSERT_TRUE(j.contains("visibility"));
    EXPECT_EQ(j["visibility"]["grid"]["size"].size(), 3u);
    // the fields the phantom always wrote come first, in their order
    std::vector<std::string> keys;
    for (const auto& item : j.items()) keys.push_back(item.key());
    EXPECT_EQ(keys, (std::vector<std::string>{"seed", "volume_ml", "center", "probe_origin", "probe_axis", "faded_sectors",
                                              "calcifications", "difficulty", "visibility"}));

    const PhantomMetadata back = io::parse_phantom_metadata(text, "session.json");
    EXPECT_EQ(io::phantom_metadata_json(back), text) << "seed " << seed;  // a fixed point
    EXPECT_EQ(back.seed, m.seed);
    EXPECT_EQ(back.difficulty, m.difficulty);
    expect_near(back.volume_ml, m.volume_ml, "volume_ml");
    expect_near(back.center, m.center, "center");
    expect_near(back.probe_origin, m.probe_origin, "probe_origin");
    expect_near(back.probe_axis, m.probe_axis, "probe_axis");
    ASSERT_EQ(back.faded_sectors.size(), m.faded_sectors.size());
    for (size_t k = 0; k < m.faded_sectors.size(); ++k) {
      EXPECT_EQ(back.faded_sectors[k].name, m.faded_sectors[k].name);
      expect_near(back.faded_sectors[k].axis, m.faded_sectors[k].axis, "sector axis");
      expect_near(back.faded_sectors[k].half_angle_deg, m.faded_sectors[k].half_angle_deg, "half angle");
      expect_near(back.faded_sectors[k].edge_deg, m.faded_sectors[k].edge_deg, "edge");
    }
    ASSERT_EQ(back.calcifications.size(), m.calcifications.size());
    for (size_t k = 0; k < m.calcifications.size(); ++k) {
      expect_near(back.calcifications[k].center, m.calcifications[k].center, "calcification");
      expect_near(back.calcifications[k].radius_mm, m.calcifications[k].radius_mm, "calcification radius");
    }
    ASSERT_TRUE(back.visibility.has_value());
    const PhantomMetadata::Visibility &a = *back.visibility, &b = *m.visibility;
    expect_near(a.shape.semi_lr, b.shape.semi_lr, "semi_lr");
    expect_near(a.shape.posterior_flat, b.shape.posterior_flat, "posterior_flat");
    expect_near(a.shape.lobe_direction, b.shape.lobe_direction, "lobe_direction");
    expect_near(a.shape.scale, b.shape.scale, "scale");
    for (const Eigen::Vector3d& d : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.3, -0.8, 0.5).normalized()})
      expect_near(metadata_shape(back).radius(d), metadata_shape(m).radius(d), "radius");
    expect_near(a.grid.origin, b.grid.origin, "grid origin");
    expect_near(a.grid.spacing, b.grid.spacing, "grid spacing");
    EXPECT_EQ(a.grid.size, b.grid.size);
    EXPECT_LT((a.grid.direction - b.grid.direction).norm(), 1e-8);
    expect_near(a.probe_radius_mm, b.probe_radius_mm, "probe radius");
    expect_near(a.fan_half_angle_deg, b.fan_half_angle_deg, "fan half angle");
    expect_near(a.fan_depth_mm, b.fan_depth_mm, "fan depth");
    expect_near(a.shadow_transmission, b.shadow_transmission, "shadow transmission");
    expect_near(a.tangential_fade, b.tangential_fade, "tangential fade");
    expect_near(a.tangential_cos, b.tangential_cos, "tangential cos");
    expect_near(a.display_gamma, b.display_gamma, "display gamma");
  }
  // without a preset: no difficulty, no visibility, read back the same
  PhantomOptions o;
  o.spacing_mm = 1.0;
  const PhantomShape shape = phantom_shape(1, o.center);
  const PhantomMetadata plain = phantom_metadata(shape, phantom_scene(shape, o), o);
  const std::string text = io::phantom_metadata_json(plain);
  EXPECT_EQ(text.find("difficulty"), std::string::npos);
  EXPECT_EQ(text.find("visibility"), std::string::npos);
  const PhantomMetadata back = io::parse_phantom_metadata(text, "session.json");
  EXPECT_FALSE(back.visibility.has_value());
  EXPECT_TRUE(back.difficulty.empty());
  EXPECT_EQ(io::phantom_metadata_json(back), text);
}

TEST(PhantomMetadataJson, MalformedFieldNamesTheFileAndThePath) {
  const nlohmann::ordered_json good = nlohmann::ordered_json::parse(io::phantom_metadata_json(clinical_metadata(2)));
  ASSERT_EQ(parse_error(good.dump()), "");
  struct Case {
    const char* want;  // in the message, after the file's name
    std::function<void(nlohmann::ordered_json&)> spoil;
  };
  const std::vector<Case> cases = {
      {"phantom: missing field \"seed\"", [](auto& j) { j.erase("seed"); }},
      {"phantom.volume_ml: expected a number", [](auto& j) { j["volume_ml"] = "big"; }},
      {"phantom.probe_axis: must be a unit vector", [](auto& j) { j["probe_axis"] = {0, 0, 2}; }},
      {"phantom.faded_sectors[1].axis: expected [x, y, z]", [](auto& j) { j["faded_sectors"][1]["axis"] = {1, 2}; }},
      {"phantom.calcifications[0]: missing field \"radius_mm\"", [](auto& j) { j["calcifications"][0].erase("radius_mm"); }},
      {"phantom.calcifications[2].radius_mm: must be within", [](auto& j) { j["calcifications"][2]["radius_mm"] = -1; }},
      {"phantom.difficulty: unknown difficulty \"bogus\"", [](auto& j) { j["difficulty"] = "bogus"; }},
      {"phantom.visibility.shape: missing field \"scale\"", [](auto& j) { j["visibility"]["shape"].erase("scale"); }},
      {"phantom.visibility.grid.size[2]: must be an integer", [](auto& j) { j["visibility"]["grid"]["size"][2] = 0; }},
      {"phantom.visibility.grid.direction: must be a rotation",
       [](auto& j) {
         j["visibility"]["grid"]["direction"][0] = {1, 0, 0};
         j["visibility"]["grid"]["direction"][1] = {1, 0, 0};
       }},
      {"phantom.visibility.shadow_transmission: must be within [0, 1]",
       [](auto& j) { j["visibility"]["shadow_transmission"] = 1.5; }},
      {"phantom.visibility: expected an object", [](auto& j) { j["visibility"] = 3; }},
  };
  for (const Case& c : cases) {
    nlohmann::ordered_json j = good;
    c.spoil(j);
    const std::string e = parse_error(j.dump());
    EXPECT_EQ(e.rfind("/some/where/session.json: ", 0), 0u) << e;
    EXPECT_NE(e.find(c.want), std::string::npos) << "want \"" << c.want << "\", got: " << e;
  }
  const std::string syntax = parse_error("{\"seed\": 1,");
  EXPECT_EQ(syntax.rfind("/some/where/session.json: ", 0), 0u) << syntax;

  // from a session file: the file's path; a session without the field says so
  const std::string dir = ::testing::TempDir();
  const std::string path = dir + "/phantom_metadata_json_test_session.json";
  Session s;
  nlohmann::ordered_json bad = good;
  bad["faded_sectors"][0]["half_angle_deg"] = "wide";
  s.extra["phantom"] = bad.dump();
  io::write_session(path, s);
  try {
    io::read_phantom_metadata(path);
    ADD_FAILURE() << "no error";
  } catch (const io::FileError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(std::string(e.what()).find("phantom.faded_sectors[0].half_angle_deg: expected a number"), std::string::npos) << e.what();
  }
  io::write_session(path, Session{});
  try {
    io::read_phantom_metadata(path);
    ADD_FAILURE() << "no error";
  } catch (const io::FileError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(std::string(e.what()).find("no \"phantom\" field"), std::string::npos) << e.what();
  }
  s.extra["phantom"] = good.dump();
  io::write_session(path, s);
  EXPECT_EQ(io::read_phantom_metadata(path).difficulty, "clinical");
}

// The phantom's metadata as JSON (io/phantom_metadata_json.h): the text the
// phantom's session.json always held (the former hand-written writer, kept
// here as the reference), key order, integer-valued numbers written as
// integers, and non-finite numbers refused.
#include "io/phantom_metadata_json.h"

#include "core/phantom.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

using namespace trusmesh;

namespace {

// The writer core/phantom.cpp had before the metadata became a struct: the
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

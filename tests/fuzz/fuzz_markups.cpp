// tests/fuzz/fuzz_markups.cpp — libFuzzer target for the 3D Slicer markups
// parser (io/markups_json). Any input may be refused, but only with a
// FileError; looks_like_markups never throws; accepted markups must write
// back in LPS and in RAS and read back to the same contours bit for bit
// (ids, closed flags, planes, points: RAS is an exact negation of x and y).
#include "fuzz_common.h"
#include "io/markups_json.h"

#include <cstddef>
#include <cstdint>
#include <string>

using namespace trusmesh;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)io::looks_like_markups(text);  // noexcept in spirit: any exception escapes and is a finding
  Session s;
  try {
    s = io::parse_markups(text, "fuzz.mrk.json");
  } catch (const io::FileError&) {
    return 0;
  }
  for (io::Space space : {io::Space::LPS, io::Space::RAS}) {
    std::string written;
    try {
      written = io::serialize_markups(s, space);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "serialize_markups: %s\n", e.what());
      fuzz::broken("accepted markups cannot be written");
    }
    if (!io::looks_like_markups(written)) fuzz::broken("written markups are not recognised as markups");
    Session back;
    try {
      back = io::parse_markups(written, "fuzz-written.mrk.json");
    } catch (const io::FileError& e) {
      std::fprintf(stderr, "re-read: %s\n", e.what());
      fuzz::broken("written markups cannot be read back");
    }
    if (!fuzz::same_contours(s, back)) fuzz::broken("contours changed in a write/read round trip");
  }
  return 0;
}

// tests/fuzz/fuzz_session.cpp — libFuzzer target for the session parser
// (io/session_json). Any input may be refused, but only with a FileError;
// an accepted session must serialise (no std::invalid_argument: the parser
// accepted nothing the writer refuses) and read back to the same session
// (contours bit for bit, uncertainties, options, kept unknown fields), and the written text
// must be a fixed point (serialise(parse(serialise(s))) == serialise(s)).
#include "fuzz_common.h"
#include "io/session_json.h"

#include <cstddef>
#include <cstdint>
#include <string>

using namespace trusmesh;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Session s;
  try {
    s = io::parse_session(text, "fuzz.json");
  } catch (const io::FileError&) {
    return 0;  // refused with a message: fine
  }
  std::string once;
  try {
    once = io::serialize_session(s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "serialize_session: %s\n", e.what());
    fuzz::broken("an accepted session cannot be written");
  }
  Session back;
  try {
    back = io::parse_session(once, "fuzz-written.json");
  } catch (const io::FileError& e) {
    std::fprintf(stderr, "re-read: %s\n", e.what());
    fuzz::broken("a written session cannot be read back");
  }
  if (!fuzz::same_contours(s, back)) fuzz::broken("contours changed in a write/read round trip");
  for (size_t i = 0; i < s.contours.size(); ++i)
    if (s.contours[i].extra != back.contours[i].extra) fuzz::broken("a contour's unknown fields changed");
  if (s.extra != back.extra || s.fit_extra != back.fit_extra || s.has_fit != back.has_fit)
    fuzz::broken("unknown fields or the fit object changed");
  if (s.uncertainty_mm.has_value() != back.uncertainty_mm.has_value() ||
      (s.uncertainty_mm && !fuzz::same(*s.uncertainty_mm, *back.uncertainty_mm)))
    fuzz::broken("the session's default uncertainty changed");
  if (s.image.has_value() != back.image.has_value() || (s.image && (s.image->path != back.image->path ||
                                                                    s.image->sha256 != back.image->sha256 ||
                                                                    s.image->extra != back.image->extra)))
    fuzz::broken("the image reference changed");
  if (s.display.has_value() != back.display.has_value() ||
      (s.display && (!fuzz::same(s.display->window, back.display->window) ||
                     !fuzz::same(s.display->level, back.display->level) || s.display->speckle != back.display->speckle ||
                     s.display->extra != back.display->extra)))
    fuzz::broken("the display settings changed");
  if (io::serialize_session(back) != once) fuzz::broken("the written text is not a fixed point");
  return 0;
}

#include "app/cli/validators.h"

#include <cmath>
#include <exception>
#include <string>

namespace trusmesh::cli {
namespace {

/// A validator accepting a whole-string number v with ok(v).
template <class Ok>
CLI::Validator number_check(Ok ok, const std::string& what, const std::string& description) {
  return CLI::Validator(
      [ok, what](std::string& s) -> std::string {
        try {
          size_t used = 0;
          const double v = std::stod(s, &used);
          if (used == s.size() && std::isfinite(v) && ok(v)) return "";
        } catch (const std::exception&) {
        }
        return "'" + s + "' is not " + what;
      },
      description);
}

}  // namespace

CLI::Validator positive_mm() { return number_check([](double v) { return v > 0; }, "a length > 0 (mm)", "MM > 0"); }

CLI::Validator sigma_mm() {
  return number_check([](double v) { return v >= 0 && v <= 100; }, "a sigma from 0 to 100 (mm)", "MM >= 0");
}

}  // namespace trusmesh::cli

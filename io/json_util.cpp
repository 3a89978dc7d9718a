// io/json_util.cpp — see io/json_util.h.
#include "io/json_util.h"

#include "core/session/text.h"

#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

namespace trusmesh::io::json_detail {

/// "got <type> <short value>" for error messages.
std::string got(const json& v) {
  if (v.is_object()) return "got an object";
  if (v.is_array()) return "got an array of " + std::to_string(v.size()) + (v.size() == 1 ? " value" : " values");
  if (v.is_null()) return "got null";
  std::string text = v.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return "got " + std::string(v.is_string() ? "string " : v.is_boolean() ? "boolean " : "") + text;
}

/// Shortest text that reads back as x ("100000.5", "0.001", "0").
std::string fmt(double x) {
  if (std::floor(x) == x && std::abs(x) < 1e15) return std::to_string(static_cast<long long>(x));
  return json(x).dump();
}

namespace {

/// A second, SAX pass over text that failed to parse: finds the JSON path of
/// the failure so that the message can say where ("contours[3].points[7]").
class ErrorLocator : public nlohmann::json_sax<json> {
 public:
  explicit ErrorLocator(const std::string& text) : text_(text) {}
  std::string message;  ///< set by parse_error

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override { return open(false); }
  bool key(string_t& k) override {
    if (!stack_.empty()) stack_.back().key = k;
    return true;
  }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open(true); }
  bool end_array() override { return close(); }

  bool parse_error(std::size_t position, const std::string&, const json::exception& e) override {
    const std::string where = path();
    const std::string word = word_at(position == 0 ? 0 : position - 1);
    const std::string lower = to_lower(word);
    const bool non_finite = e.id == 406 || lower == "nan" || lower == "-nan" || lower == "infinity" ||
                            lower == "-infinity" || lower == "inf" || lower == "-inf";
    if (non_finite) {
      message = (where.empty() ? "" : where + ": ") + "not a finite number ('" + word + "' at " + line_column(position) +
                "; JSON numbers must be finite)";
      return false;
    }
    std::string what = e.what();  // "[json.exception.parse_error.101] parse error at line 2, column 7: syntax error ..."
    const auto at = what.find("at line ");
    const auto colon = what.find(": ", at == std::string::npos ? 0 : at);
    const std::string detail = colon == std::string::npos ? what : what.substr(colon + 2);
    message = "invalid JSON at " + line_column(position) + (where.empty() ? "" : " (near " + where + ")") + ": " + detail;
    return false;
  }

 private:
  struct Level {
    bool array;
    long count;       // values seen so far (arrays)
    std::string key;  // last key seen (objects)
  };
  bool value() {
    if (!stack_.empty() && stack_.back().array) ++stack_.back().count;
    return true;
  }
  bool open(bool array) {
    value();
    stack_.push_back({array, 0, {}});
    return true;
  }
  bool close() {
    if (!stack_.empty()) stack_.pop_back();
    return true;
  }
  /// The path of the value being parsed: open containers' current child,
  /// and in the innermost array the next element.
  std::string path() const {
    std::string p;
    for (size_t i = 0; i < stack_.size(); ++i) {
      const Level& l = stack_[i];
      if (l.array)
        p += "[" + std::to_string(i + 1 < stack_.size() ? l.count - 1 : l.count) + "]";
      else if (!l.key.empty())
        p += (p.empty() ? "" : ".") + l.key;
    }
    return p;
  }
  std::string line_column(std::size_t position) const {
    const std::size_t end = std::min(position == 0 ? 0 : position - 1, text_.size());
    long line = 1;
    std::size_t line_start = 0;
    for (std::size_t i = 0; i < end; ++i)
      if (text_[i] == '\n') ++line, line_start = i + 1;
    return "line " + std::to_string(line) + ", column " + std::to_string(end - line_start + 1);
  }
  /// The number-or-word around byte i.
  std::string word_at(std::size_t i) const {
    const auto part = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.'; };
    if (i >= text_.size()) return "";
    std::size_t a = i, b = i;
    while (a > 0 && part(text_[a - 1])) --a;
    while (b < text_.size() && part(text_[b])) ++b;
    return text_.substr(a, b - a);
  }

  const std::string& text_;
  std::vector<Level> stack_;
};

/// The nesting depth of JSON text (brackets outside strings) exceeds `limit`
/// at byte `at`?
bool too_deep(const std::string& text, int limit, std::size_t& at) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > limit) {
        at = i;
        return true;
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return false;
}

}  // namespace

json parse_json(const std::string& text, const std::string& source, const std::string& expected) {
  if (std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isspace(c); }))
    throw FileError(source, "the file is empty (expected " + expected + ")");
  std::size_t at = 0;
  if (too_deep(text, kMaxDepth, at)) {
    long line = 1;
    std::size_t line_start = 0;
    for (std::size_t i = 0; i < at; ++i)
      if (text[i] == '\n') ++line, line_start = i + 1;
    throw FileError(source, "JSON nested deeper than " + std::to_string(kMaxDepth) + " levels at line " +
                                std::to_string(line) + ", column " + std::to_string(at - line_start + 1) +
                                " (not " + expected + ")");
  }
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    ErrorLocator locator(text);
    json::sax_parse(text, &locator);
    throw FileError(source, locator.message.empty() ? std::string("invalid JSON: ") + e.what() : locator.message);
  }
}

}  // namespace trusmesh::io::json_detail

// io/mesh/vtp_guard.cpp — the check a VTP file passes before VTK 9.1's
// vtkXMLPolyDataReader reads it.
//
// Why a guard at all: vtkXMLPolyDataReader trusts a file. The fuzzer
// (tests/fuzz/fuzz_mesh.cpp; inputs in tests/fuzz/corpus/mesh_vtp/finding-*)
// found that a damaged size field makes it allocate whatever it says, a
// negative count or an unknown array type makes it dereference null, an
// array it cannot decode leaks, and a cell array's last offset is taken as
// the connectivity's length before the connectivity is read (a huge one
// overflows the allocation and VTK copies past its end). So VTK gets the
// bytes only after:
//  - the XML header is parsed by VTK's own vtkXMLDataParser (the parser
//    vtkXMLUtilities wraps and VTK's readers use, stopping at
//    <AppendedData> as they do): root VTKFile of type PolyData, header_type
//    UInt32 or UInt64, byte_order Little/BigEndian;
//  - every Number...="N" attribute is a count that is not negative and
//    fits in the file (times zlib's ratio for compressed data);
//  - every DataArray/Array has a known type, format ascii/binary/appended,
//    1..1024 components, and its data block is complete: for raw appended
//    data the offset lies in the appended block and the block header
//    (UInt32/UInt64 words in the file's byte order) and the data it
//    announces are inside the file; for base64 (inline binary or appended
//    encoding="base64") the same after decoding with vtkBase64Utilities;
//    for compressed blocks the block count, sizes and compressed lengths
//    are consistent;
//  - it holds at least the values the XML promises (points, point and cell
//    data, field-data tuples, cell offsets); a String array holds that
//    many NUL-terminated strings;
//  - each cell array's offsets (decoded, decompressed through VTK's own
//    vtkDataCompressor where the file is compressed) are whole numbers
//    that never decrease and never exceed the connectivity's length.
// Then <FieldData> and every String array are blanked (replaced by spaces,
// so that byte positions and appended offsets stay): the mesh needs none of
// them, and VTK 9.1's string reading is the code path with the most
// findings, so VTK never runs it. trusmesh reads the one string it needs,
// SPACE, itself (vtp_space_value).
//
// What stays hand-written, and why: only the byte-level reading of block
// headers and appended offsets. VTK exposes no function that validates a
// data block without reading it into an array of the claimed size, which is
// exactly what must not happen first.
#include "io/mesh/vtp_guard.h"

#include "io/atomic_file.h"
#include "io/mesh/common.h"
#include "io/mesh/vtk_session.h"

#include <vtkBase64Utilities.h>
#include <vtkDataCompressor.h>
#include <vtkLZ4DataCompressor.h>
#include <vtkLZMADataCompressor.h>
#include <vtkSmartPointer.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkZLibDataCompressor.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string_view>
#include <vector>

namespace trusmesh::io::mesh {
namespace {

struct TypeInfo {
  const char* name;
  size_t size;  // bytes per value (String: per character; Bit: packed, see value_count)
  bool integer;
  bool is_signed;
};
constexpr TypeInfo kTypes[] = {
    {"Int8", 1, true, true},     {"UInt8", 1, true, false},   {"Int16", 2, true, true},
    {"UInt16", 2, true, false},  {"Int32", 4, true, true},    {"UInt32", 4, true, false},
    {"Int64", 8, true, true},    {"UInt64", 8, true, false},  {"Float32", 4, false, true},
    {"Float64", 8, false, true}, {"String", 1, false, false}, {"Bit", 1, false, false},
};

const TypeInfo* type_info(const std::string& name) {
  for (const TypeInfo& t : kTypes)
    if (name == t.name) return &t;
  return nullptr;
}

std::string attr(vtkXMLDataElement* e, const char* name) {
  const char* v = e->GetAttribute(name);
  return v ? v : "";
}

bool is_array(vtkXMLDataElement* e) {
  const char* n = e->GetName();
  return n && (std::strcmp(n, "DataArray") == 0 || std::strcmp(n, "Array") == 0);
}

// An array's decoded data block: its length in bytes and, when asked for,
// its bytes (decompressed).
struct Block {
  std::uint64_t bytes = 0;
  std::string content;
};

class Guard {
 public:
  Guard(const std::string& name, const std::string& data) : name_(name), data_(data) {}

  // Parses the header and checks the root (throws FileError). `vtk`
  // captures what the parser reports.
  void parse(const VtkSession& vtk) {
    {
      parser_ = vtkSmartPointer<vtkXMLDataParser>::New();
      stream_.str(data_);
      parser_->SetStream(&stream_);
      if (!parser_->Parse()) {
        const bool vtk_file = data_.find("<VTKFile") != std::string::npos;
        std::string why = vtk.details();
        if (why.size() > 200) why = why.substr(0, 200) + " ...";
        const std::string what = "the XML does not parse" + (why.empty() ? std::string() : ": " + why);
        throw FileError(name_, vtk_file ? "damaged VTP file: " + what : "not a VTK XML file (" + what + ")");
      }
    }
    root_ = parser_->GetRootElement();
    if (!root_ || !root_->GetName() || std::strcmp(root_->GetName(), "VTKFile") != 0)
      throw FileError(name_, "not a VTK XML file (no <VTKFile> element)");
    if (attr(root_, "type") != "PolyData") throw FileError(name_, "not a VTK PolyData file");
    const std::string header_type = attr(root_, "header_type");
    const std::string byte_order = attr(root_, "byte_order");
    if (!header_type.empty() && header_type != "UInt32" && header_type != "UInt64")
      bad("header_type '" + header_type.substr(0, 40) + "'");
    if (!byte_order.empty() && byte_order != "LittleEndian" && byte_order != "BigEndian")
      bad("byte_order '" + byte_order.substr(0, 40) + "'");
    header_size_ = header_type == "UInt64" ? 8 : 4;
    big_endian_ = byte_order == "BigEndian";
    compressor_name_ = attr(root_, "compressor");
    compressed_ = !compressor_name_.empty();
    find_appended(root_);
  }

  // Every check of the file comment (throws FileError).
  void check() {
    // Compression can shrink data; zlib by at most ~1032 : 1.
    capacity_ = static_cast<double>(data_.size()) * (compressed_ ? 1100.0 : 1.0) + 1024;
    check_counts(root_);
    check_arrays(root_, nullptr, nullptr);
  }

  // The bytes with <FieldData> and String arrays blanked.
  std::string blanked() const {
    std::string out = data_;
    blank_strings(root_, out);
    return out;
  }

  // The SPACE string (see vtp_space_value), "" where there is none.
  std::string space() {
    vtkXMLDataElement* poly = root_->FindNestedElementWithName("PolyData");
    vtkXMLDataElement* fd = poly ? poly->FindNestedElementWithName("FieldData") : nullptr;
    if (!fd) return "";
    for (int i = 0; i < fd->GetNumberOfNestedElements(); ++i) {
      vtkXMLDataElement* a = fd->GetNestedElement(i);
      if (!is_array(a) || attr(a, "Name") != "SPACE") continue;
      if (attr(a, "type") != "String") return "";
      const std::string format = attr(a, "format");
      std::string value;
      if (format == "ascii") {
        std::string_view body = inline_text(a);
        for (std::string_view tok = next_token(body); !tok.empty() && value.size() < 64; tok = next_token(body)) {
          int code = 0;
          if (!parse_int(tok, code) || code <= 0 || code > 127) break;
          value += static_cast<char>(code);
        }
        return value;
      }
      // Raw appended, uncompressed only (what trusmesh and Slicer write).
      if (format != "appended" || !appended_ || appended_base64_ || compressed_) return "";
      const Block b = block(a, true);
      for (size_t k = 0; k < b.content.size() && k < 64 && b.content[k] != '\0'; ++k) value += b.content[k];
      return value;
    }
    return "";
  }

 private:
  [[noreturn]] void bad(const std::string& what) const { throw FileError(name_, "damaged VTP file: " + what); }

  static std::string label(vtkXMLDataElement* a) {
    const std::string n = attr(a, "Name").substr(0, 40);
    return n.empty() ? std::string("an array") : "array '" + n + "'";
  }

  void find_appended(vtkXMLDataElement* root) {
    vtkXMLDataElement* ad = root->FindNestedElementWithName("AppendedData");
    if (!ad) return;
    const std::string encoding = attr(ad, "encoding");
    if (encoding != "raw" && encoding != "base64") bad("<AppendedData> encoding '" + encoding.substr(0, 40) + "'");
    // As VTK finds the data: blanks after the tag, then one byte that VTK
    // skips unseen (it must be '_'; VTK would take any other byte as the
    // start of the data).
    const vtkTypeInt64 at = ad->GetXMLByteIndex();
    if (at < 0 || static_cast<std::uint64_t>(at) >= data_.size()) bad("unterminated <AppendedData>");
    const size_t tag_end = data_.find('>', static_cast<size_t>(at));
    if (tag_end == std::string::npos) bad("unterminated <AppendedData>");
    size_t start = tag_end + 1;
    while (start < data_.size() && std::strchr(" \t\r\n", data_[start]) != nullptr && data_[start] != '\0') ++start;
    if (start >= data_.size() || data_[start] != '_') bad("the appended data does not start with '_'");
    appended_ = true;
    appended_base64_ = encoding == "base64";
    base_ = start + 1;
  }

  // Every Number...="N" in every element: not negative, and fits in the file.
  void check_counts(vtkXMLDataElement* e) {
    for (int i = 0; i < e->GetNumberOfAttributes(); ++i) {
      const std::string key = e->GetAttributeName(i) ? e->GetAttributeName(i) : "";
      if (key.rfind("Number", 0) != 0) continue;
      const std::string value = e->GetAttributeValue(i) ? e->GetAttributeValue(i) : "";
      std::int64_t signed_n = 0;
      if (parse_int(std::string_view(value), signed_n) && signed_n < 0)  // VTK 9.1 dereferences null on NumberOfPoints="-4"
        bad(key + "=" + value.substr(0, 40) + " is negative");
      std::uint64_t n = 0;
      if (!parse_int(std::string_view(value), n)) continue;  // not a count
      if (static_cast<double>(n) > capacity_)
        bad(key + "=" + value.substr(0, 40) + " cannot fit in " + std::to_string(data_.size()) + " bytes");
    }
    for (int i = 0; i < e->GetNumberOfNestedElements(); ++i) check_counts(e->GetNestedElement(i));
  }

  static std::uint64_t count_attr(vtkXMLDataElement* e, const char* name) {
    std::uint64_t n = 0;
    if (e && parse_int(std::string_view(attr(e, name)), n)) return n;
    return 0;
  }

  // Walks the tree; `piece` and `parent` are the enclosing Piece and element.
  void check_arrays(vtkXMLDataElement* e, vtkXMLDataElement* piece, vtkXMLDataElement* parent) {
    const std::string element = e->GetName() ? e->GetName() : "";
    if (element == "Piece") piece = e;
    if (is_array(e)) {
      check_array(e, piece, parent);
      return;
    }
    if (piece && (element == "Verts" || element == "Lines" || element == "Strips" || element == "Polys"))
      check_cells(e, piece);
    for (int i = 0; i < e->GetNumberOfNestedElements(); ++i) check_arrays(e->GetNestedElement(i), piece, e);
  }

  // How many values (tuples x components) an array must hold, from where it is.
  std::uint64_t expected_values(vtkXMLDataElement* a, vtkXMLDataElement* piece, vtkXMLDataElement* parent,
                                std::uint64_t components) const {
    const std::string where = parent && parent->GetName() ? parent->GetName() : "";
    std::uint64_t tuples = 0;
    if (where == "FieldData") {
      tuples = count_attr(a, "NumberOfTuples");
    } else if (piece && (where == "Points" || where == "PointData")) {
      tuples = count_attr(piece, "NumberOfPoints");
    } else if (piece && where == "CellData") {
      for (const char* c : {"NumberOfVerts", "NumberOfLines", "NumberOfStrips", "NumberOfPolys"})
        tuples += count_attr(piece, c);
    } else if (piece && attr(a, "Name") == "offsets") {
      tuples = count_attr(piece, ("NumberOf" + where).c_str());
    }
    return tuples * components;  // both fit in the file (check_counts): no overflow
  }

  void check_array(vtkXMLDataElement* a, vtkXMLDataElement* piece, vtkXMLDataElement* parent) {
    const std::string type = attr(a, "type");
    const TypeInfo* t = type_info(type);
    // VTK dereferences the array it could not create for an unknown type.
    if (!t) bad("unknown array type '" + type.substr(0, 40) + "'");
    const std::string components = attr(a, "NumberOfComponents");
    int nc = 1;
    if (!components.empty() && (!parse_int(std::string_view(components), nc) || nc < 1 || nc > 1024))
      bad("bad NumberOfComponents '" + components.substr(0, 40) + "'");
    // VTK 9.1 leaks an array iterator (vtkXMLReader::ReadArrayValues) for an
    // array it cannot decode, and an unknown "format" is the simplest such
    // array (found by tests/fuzz/fuzz_mesh.cpp).
    const std::string format = attr(a, "format");
    if (format != "ascii" && format != "binary" && format != "appended")
      bad(label(a) + (format.empty() ? " has no format" : " has format '" + format.substr(0, 40) + "'") +
          " (expected ascii, binary or appended)");
    const std::uint64_t want = expected_values(a, piece, parent, static_cast<std::uint64_t>(nc));
    const bool is_string = type == "String";
    if (format == "ascii") {
      std::uint64_t tokens = 0, zeros = 0;
      std::string_view body = inline_text(a);
      for (std::string_view tok = next_token(body); !tok.empty(); tok = next_token(body)) {
        ++tokens;
        if (tok == "0") ++zeros;
      }
      if (is_string ? zeros < want : (type != "Bit" && tokens < want))
        bad(label(a) + " holds " + std::to_string(is_string ? zeros : tokens) + (is_string ? " strings" : " values") +
            ", the file says " + std::to_string(want));
      return;
    }
    const Block b = block(a, is_string);
    if (is_string) {
      const auto strings = static_cast<std::uint64_t>(std::count(b.content.begin(), b.content.end(), '\0'));
      if (strings < want)
        bad(label(a) + " holds " + std::to_string(strings) + " NUL-terminated strings in " +
            std::to_string(b.bytes) + " bytes, the file says " + std::to_string(want));
      return;
    }
    if (type == "Bit") return;  // packed bits: VTK reads what there is
    if (b.bytes / t->size < want)
      bad(label(a) + " holds " + std::to_string(b.bytes / t->size) + " values, the file says " + std::to_string(want));
  }

  // A cell array (Verts, Lines, Strips, Polys) of a piece: its offsets are
  // whole, never decrease and end within the connectivity.
  void check_cells(vtkXMLDataElement* cells, vtkXMLDataElement* piece) {
    const std::string kind = cells->GetName();
    const std::uint64_t n = count_attr(piece, ("NumberOf" + kind).c_str());
    if (n == 0) return;
    vtkXMLDataElement* offsets = nullptr;
    vtkXMLDataElement* connectivity = nullptr;
    for (int i = 0; i < cells->GetNumberOfNestedElements(); ++i) {
      vtkXMLDataElement* a = cells->GetNestedElement(i);
      if (!is_array(a)) continue;
      if (attr(a, "Name") == "offsets" && !offsets) offsets = a;
      if (attr(a, "Name") == "connectivity" && !connectivity) connectivity = a;
    }
    if (!offsets || !connectivity) bad(kind + " without " + (offsets ? "a connectivity" : "an offsets") + " array");
    const TypeInfo* ot = type_info(attr(offsets, "type"));
    const TypeInfo* ct = type_info(attr(connectivity, "type"));
    if (!ot || !ct || !ot->integer || !ct->integer) bad(kind + ": offsets and connectivity must be integer arrays");
    const std::vector<double> values = integer_values(offsets, *ot, n);
    const double ids = static_cast<double>(value_count(connectivity, *ct));
    double previous = 0;
    for (double v : values) {
      if (!(v >= previous) || v != std::floor(v) || v > ids)
        bad(kind + ": cell offset " + std::to_string(static_cast<long long>(std::max(-9e18, std::min(v, 9e18)))) +
            " is out of order or beyond the connectivity's " + std::to_string(static_cast<long long>(ids)) + " ids");
      previous = v;
    }
  }

  // The number of values of an integer array (ascii tokens, or bytes / size).
  std::uint64_t value_count(vtkXMLDataElement* a, const TypeInfo& t) {
    if (attr(a, "format") == "ascii") {
      std::string_view body = inline_text(a);
      std::uint64_t tokens = 0;
      while (!next_token(body).empty()) ++tokens;
      return tokens;
    }
    return block(a, false).bytes / t.size;
  }

  // The first n values of an integer array (already checked to hold them).
  std::vector<double> integer_values(vtkXMLDataElement* a, const TypeInfo& t, std::uint64_t n) {
    std::vector<double> out;
    out.reserve(static_cast<size_t>(std::min<std::uint64_t>(n, 1u << 20)));
    if (attr(a, "format") == "ascii") {
      std::string_view body = inline_text(a);
      for (std::string_view tok = next_token(body); !tok.empty() && out.size() < n; tok = next_token(body)) {
        double v = 0;
        if (!parse_double(tok, v)) bad(label(a) + ": '" + std::string(tok.substr(0, 40)) + "' is not a number");
        out.push_back(v);
      }
    } else {
      const Block b = block(a, true);
      for (std::uint64_t i = 0; i < n && (i + 1) * t.size <= b.content.size(); ++i)
        out.push_back(decode_integer(reinterpret_cast<const unsigned char*>(b.content.data()) + i * t.size, t));
    }
    if (out.size() < n) bad(label(a) + " holds fewer than " + std::to_string(n) + " values");
    return out;
  }

  double decode_integer(const unsigned char* p, const TypeInfo& t) const {
    std::uint64_t u = 0;
    for (size_t b = 0; b < t.size; ++b) u |= static_cast<std::uint64_t>(p[big_endian_ ? t.size - 1 - b : b]) << (8 * b);
    if (t.is_signed && t.size < 8 && (u >> (8 * t.size - 1)) != 0) u |= ~std::uint64_t{0} << (8 * t.size);  // sign-extend
    return t.is_signed ? static_cast<double>(static_cast<std::int64_t>(u)) : static_cast<double>(u);
  }

  std::uint64_t word(const unsigned char* p) const {
    std::uint64_t v = 0;
    for (size_t b = 0; b < header_size_; ++b)
      v |= static_cast<std::uint64_t>(p[b]) << (8 * (big_endian_ ? header_size_ - 1 - b : b));
    return v;
  }

  // The encoded bytes of an array: raw appended bytes from its offset to the
  // end of the file, or the base64 digits (inline: the element's text
  // without blanks; appended: from its offset on).
  struct Source {
    std::string_view text;
    bool base64 = false;
  };

  Source source(vtkXMLDataElement* a, std::string& digits) const {
    if (attr(a, "format") == "binary") {
      for (char c : inline_text(a))
        if (!std::isspace(static_cast<unsigned char>(c))) digits += c;
      return {digits, true};
    }
    if (!appended_) bad(label(a) + " is appended but the file has no <AppendedData>");
    std::uint64_t offset = 0;
    const size_t length = data_.size() - base_;
    if (!parse_int(std::string_view(attr(a, "offset")), offset) || offset > length)
      bad("an array's offset lies beyond the end of the file");
    return {std::string_view(data_).substr(base_ + static_cast<size_t>(offset)), appended_base64_};
  }

  // `n` bytes starting `at` bytes into the decoded stream of `src` whose
  // base64 stream starts at digit `from` (raw: `from` is ignored).
  std::string take(const Source& src, size_t from, std::uint64_t at, std::uint64_t n, vtkXMLDataElement* a) const {
    if (!src.base64) {
      if (at > src.text.size() || n > src.text.size() - at) bad(label(a) + " runs past the end of the file (truncated?)");
      return std::string(src.text.substr(static_cast<size_t>(at), static_cast<size_t>(n)));
    }
    // Whole groups of 4 digits -> 3 bytes, from the group holding byte `at`.
    const std::uint64_t first_group = at / 3, last_group = (at + n + 2) / 3;
    const std::uint64_t digits = (last_group - first_group) * 4;
    if (from > src.text.size() || first_group * 4 > (src.text.size() - from) ||
        digits > src.text.size() - from - first_group * 4)
      bad(label(a) + " is truncated (its base64 data ends early)");
    std::vector<unsigned char> out(static_cast<size_t>((last_group - first_group) * 3));
    const size_t got = vtkBase64Utilities::DecodeSafely(
        reinterpret_cast<const unsigned char*>(src.text.data() + from + first_group * 4), static_cast<size_t>(digits),
        out.data(), out.size());
    const std::uint64_t skip = at - first_group * 3;
    if (got < skip + n) bad(label(a) + " is truncated (its base64 data ends early or is not base64)");
    return std::string(reinterpret_cast<const char*>(out.data() + skip), static_cast<size_t>(n));
  }

  vtkDataCompressor* compressor() {
    if (!compressor_) {
      if (compressor_name_ == "vtkZLibDataCompressor") compressor_ = vtkSmartPointer<vtkZLibDataCompressor>::New();
      else if (compressor_name_ == "vtkLZ4DataCompressor") compressor_ = vtkSmartPointer<vtkLZ4DataCompressor>::New();
      else if (compressor_name_ == "vtkLZMADataCompressor") compressor_ = vtkSmartPointer<vtkLZMADataCompressor>::New();
      else bad("unknown compressor '" + compressor_name_.substr(0, 40) + "'");
    }
    return compressor_;
  }

  // The decoded block of a binary or appended array; its bytes only if
  // `want_content`.
  Block block(vtkXMLDataElement* a, bool want_content) {
    std::string digits;
    const Source src = source(a, digits);
    const auto words = [&](std::uint64_t count, std::uint64_t at = 0) {
      const std::string h = take(src, 0, at * header_size_, count * header_size_, a);
      std::vector<std::uint64_t> v(static_cast<size_t>(count));
      for (size_t i = 0; i < v.size(); ++i) v[i] = word(reinterpret_cast<const unsigned char*>(h.data()) + i * header_size_);
      return v;
    };
    Block b;
    if (!compressed_) {
      // [length] then the data, one stream (base64: encoded together).
      b.bytes = words(1)[0];
      const std::uint64_t available = src.base64 ? src.text.size() / 4 * 3 : src.text.size();
      if (b.bytes > available || header_size_ > available - b.bytes)
        bad(label(a) + " claims more data than the file holds (truncated?)");
      if (want_content) b.content = take(src, 0, header_size_, b.bytes, a);
      return b;
    }
    // Compressed: [#blocks, block size, last block size, compressed sizes...]
    // (base64: the header encoded on its own, then the blocks).
    const std::vector<std::uint64_t> head = words(3);
    const std::uint64_t blocks = head[0], block_size = head[1], last_size = head[2];
    const std::uint64_t available = src.base64 ? src.text.size() / 4 * 3 : src.text.size();
    if (blocks > available / header_size_) bad(label(a) + " has an impossible block count");
    const std::vector<std::uint64_t> all = words(3 + blocks);
    std::uint64_t packed = 0;
    for (std::uint64_t k = 0; k < blocks; ++k) {
      packed += all[static_cast<size_t>(3 + k)];
      if (packed > available) bad(label(a) + " runs past the end of the file (truncated?)");
    }
    const std::uint64_t header_bytes = (3 + blocks) * header_size_;
    const size_t data_from = src.base64 ? static_cast<size_t>((header_bytes + 2) / 3 * 4) : 0;
    const std::uint64_t data_at = src.base64 ? 0 : header_bytes;
    const double unpacked = blocks == 0 ? 0.0
                                        : static_cast<double>(block_size) * static_cast<double>(blocks - 1) +
                                              static_cast<double>(last_size == 0 ? block_size : last_size);
    if (std::max(block_size, last_size) > 1100.0 * static_cast<double>(packed) + 1e6 ||
        unpacked > 1100.0 * static_cast<double>(packed) + 1e6)
      bad(label(a) + " claims an impossible uncompressed size");
    const std::string packed_bytes = take(src, data_from, data_at, packed, a);  // also checks it is there
    b.bytes = static_cast<std::uint64_t>(unpacked);
    if (!want_content) return b;
    b.content.reserve(static_cast<size_t>(b.bytes));
    std::uint64_t at = 0;
    for (std::uint64_t k = 0; k < blocks; ++k) {
      const std::uint64_t size = all[static_cast<size_t>(3 + k)];
      const std::uint64_t want = k + 1 == blocks && last_size != 0 ? last_size : block_size;
      std::string out(static_cast<size_t>(want), '\0');
      const size_t got = compressor()->Uncompress(reinterpret_cast<const unsigned char*>(packed_bytes.data() + at),
                                                  static_cast<size_t>(size),
                                                  reinterpret_cast<unsigned char*>(out.data()), out.size());
      if (got != want) bad(label(a) + ": a compressed block does not decompress to its stated size");
      b.content += out;
      at += size;
    }
    return b;
  }

  // Replaces [from, to) of `out` by blanks.
  static void blank(std::string& out, size_t from, size_t to) {
    std::fill(out.begin() + static_cast<std::ptrdiff_t>(from), out.begin() + static_cast<std::ptrdiff_t>(to), ' ');
  }

  // The position of the '>' that ends element e's start tag (e starts at
  // its XMLByteIndex).
  size_t start_tag_end(vtkXMLDataElement* e) const {
    const std::string name = e->GetName();
    const vtkTypeInt64 index = e->GetXMLByteIndex();
    const auto at = static_cast<size_t>(std::max<vtkTypeInt64>(index, 0));
    if (index < 0 || data_.compare(at, name.size() + 1, "<" + name) != 0) bad("cannot locate <" + name + ">");
    size_t gt = at;
    char quote = 0;
    for (; gt < data_.size(); ++gt) {  // the start tag's '>', outside attribute values
      const char c = data_[gt];
      if (quote) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '>') {
        break;
      }
    }
    if (gt >= data_.size()) bad("unterminated <" + name + ">");
    return gt;
  }

  // The text inside an array element, up to the next tag: vtkXMLDataParser
  // keeps no character data of DataArray elements (VTK's reader seeks to
  // the inline data later), so it is taken from the bytes, as VTK does.
  std::string_view inline_text(vtkXMLDataElement* e) const {
    const size_t gt = start_tag_end(e);
    if (data_[gt - 1] == '/') return {};
    const size_t close = data_.find('<', gt + 1);
    if (close == std::string::npos) bad("unterminated " + label(e));
    return std::string_view(data_).substr(gt + 1, close - gt - 1);
  }

  // The end (one past '>') of element e.
  size_t element_end(vtkXMLDataElement* e) const {
    const std::string name = e->GetName();
    const size_t gt = start_tag_end(e);
    if (data_[gt - 1] == '/') return gt + 1;
    const std::string closing = "</" + name;
    const size_t c = data_.find(closing, gt);
    const size_t c_end = c == std::string::npos ? c : data_.find('>', c);
    if (c_end == std::string::npos) bad("unterminated <" + name + ">");
    return c_end + 1;
  }

  void blank_strings(vtkXMLDataElement* e, std::string& out) const {
    const std::string name = e->GetName() ? e->GetName() : "";
    if (name == "AppendedData") return;
    if (name == "FieldData" || (is_array(e) && attr(e, "type") == "String")) {
      blank(out, static_cast<size_t>(e->GetXMLByteIndex()), element_end(e));
      return;
    }
    for (int i = 0; i < e->GetNumberOfNestedElements(); ++i) blank_strings(e->GetNestedElement(i), out);
  }

  const std::string& name_;
  const std::string& data_;
  std::istringstream stream_;
  vtkSmartPointer<vtkXMLDataParser> parser_;
  vtkXMLDataElement* root_ = nullptr;
  size_t header_size_ = 4;
  bool big_endian_ = false;
  std::string compressor_name_;
  bool compressed_ = false;
  vtkSmartPointer<vtkDataCompressor> compressor_;
  bool appended_ = false, appended_base64_ = false;
  size_t base_ = 0;
  double capacity_ = 0;
};

}  // namespace

std::string checked_vtp_bytes(const std::string& name, std::string data) {
  Guard guard(name, data);
  {
    VtkSession vtk;  // the parser and the decompressors report through VTK's output window
    guard.parse(vtk);
    guard.check();
  }
  return guard.blanked();
}

std::string vtp_space_value(const std::string& data) {
  try {
    const std::string name = "(vtp)";
    Guard guard(name, data);
    VtkSession vtk;
    guard.parse(vtk);
    return guard.space();
  } catch (...) {
    return "";
  }
}

}  // namespace trusmesh::io::mesh

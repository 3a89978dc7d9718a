// Bad input, everywhere: one table per reader (images, session JSON, Slicer
// markups, mesh files), every case run through the command line that reads
// it (`info`, `fit`, `convert`, `check`, `eval`). The contract for each:
// exit code 2, nothing on stdout, one stderr line "error: FILE: ..." naming
// the file (and the JSON path where there is one), no crash or hang, and an
// existing output file left byte-for-byte as it was with no temporary file
// beside it.
//
// With TRUSMESH_BAD_INPUT_TABLE=FILE set, every case appends a Markdown row
// (reader, case, command, message) to FILE: docs/formats.md's tables are
// made from it, from the real outputs.
#include "core/session/session.h"
#include "io/markups_json.h"
#include "io/mesh_io.h"
#include "io/session_json.h"
#include "support/cli_run.h"
#include "support/sessions.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>
#include <zlib.h>

namespace fs = std::filesystem;
using trusmesh::testing::CliResult;
using trusmesh::testing::sh_quote;
using trusmesh::testing::slurp;

namespace {

/// One bad input: its file name, its bytes (absent: the file does not
/// exist) and a piece of the message it must produce.
struct Case {
  std::string what;    ///< the kind of damage, for the table
  std::string name;    ///< file name in the test folder ("" with `folder`: a folder)
  std::string bytes;
  std::string expect;  ///< a substring of the error line (after "error: FILE: ")
  bool missing = false;
  bool folder = false;
  std::string only;    ///< if set, only the commands starting with this word (e.g. "fit": convert does not fit)
};

/// A command that reads IN and, if it has one, writes OUT (an existing OUT
/// must survive): "fit {IN} -o {OUT}".
struct Command {
  std::string args;  ///< with {IN} and {OUT}
  std::string out;   ///< output file name, "" if none
};

std::string random_bytes(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::string s(n, '\0');
  for (char& c : s) c = static_cast<char>(rng());
  return s;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = 0; (at = s.find(from, at)) != std::string::npos; at += to.size()) s.replace(at, from.size(), to);
  return s;
}

std::string gzip(const std::string& bytes) {
  uLongf n = compressBound(bytes.size()) + 64;
  std::string out(n, '\0');
  z_stream z{};
  deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  z.avail_in = static_cast<uInt>(bytes.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

class BadInput : public trusmesh::testing::CliTest {
 protected:
  /// Runs every case through every command and checks the contract.
  void run_table(const std::string& reader, const std::vector<Case>& cases, const std::vector<Command>& commands) {
    const char* table = std::getenv("TRUSMESH_BAD_INPUT_TABLE");
    for (const Case& c : cases) {
      for (const Command& cmd : commands) {
        if (!c.only.empty() && cmd.args.rfind(c.only + " ", 0) != 0) continue;
        const fs::path case_dir = dir / ("case" + std::to_string(counter_++));
        fs::create_directories(case_dir);
        const std::string in = (case_dir / c.name).string();
        if (c.folder) fs::create_directories(in);
        else if (!c.missing) std::ofstream(in, std::ios::binary) << c.bytes;
        std::string out;
        const std::string precious = "precious bytes, not to be replaced\n";
        if (!cmd.out.empty()) {
          out = (case_dir / cmd.out).string();
          std::ofstream(out, std::ios::binary) << precious;
        }
        const std::string args = replace_all(replace_all(cmd.args, "{IN}", sh_quote(in)), "{OUT}", sh_quote(out));
        const CliResult r = run(args);
        const std::string label = reader + " / " + c.what + " / " + args;
        EXPECT_EQ(r.code, 2) << label << "\n" << r.err;
        EXPECT_EQ(r.out, "") << label;
        EXPECT_EQ(r.err.rfind("error: " + in + ": ", 0), 0u) << label << "\n" << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << label << "\n" << r.err;
        const std::string line = r.err.substr(0, r.err.find('\n'));
        EXPECT_TRUE(std::all_of(line.begin(), line.end(), [](char ch) { return ch >= 0x20 && ch < 0x7f; }))
            << label << ": not one printable line: " << line;  // the tests' messages are ASCII
        EXPECT_NE(r.err.find(c.expect), std::string::npos) << label << "\nexpected: " << c.expect << "\n" << r.err;
        if (!out.empty()) {
          EXPECT_EQ(slurp(out), precious) << label;
          size_t files = 0;
          for (const auto& e : fs::directory_iterator(case_dir)) files += e.path().filename().string().find(".tmp-") != std::string::npos;
          EXPECT_EQ(files, 0u) << label << ": a temporary file was left";
        }
        if (table) {
          std::string msg = r.err.substr(0, r.err.find('\n'));
          msg = replace_all(msg, case_dir.string() + "/", "");
          std::string shown = replace_all(replace_all(cmd.args, "{IN}", c.folder ? "DIR" : c.name), "{OUT}", cmd.out);
          std::ofstream(table, std::ios::app) << "| " << reader << " | " << c.what << " | `trusmesh " << shown << "` | `"
                                               << replace_all(msg, "|", "\\|") << "` | " << r.code << " |\n";
        }
      }
    }
  }

  int counter_ = 0;
};

// --------------------------------------------------------------------- images

std::string mha(const std::string& dims, const std::string& type, const std::string& extra, size_t data_bytes,
                const std::string& spacing = "1 1 1", const std::string& offset = "0 0 0", int ndims = 3) {
  return "ObjectType = Image\nNDims = " + std::to_string(ndims) +
         "\nBinaryData = True\nBinaryDataByteOrderMSB = False\nCompressedData = False\nTransformMatrix = 1 0 0 0 1 0 0 0 1\n"
         "Offset = " + offset + "\nElementSpacing = " + spacing + "\nDimSize = " + dims + "\nElementType = " + type + "\n" +
         extra + "ElementDataFile = LOCAL\n" + std::string(data_bytes, '\x01');
}

std::string nrrd(const std::string& sizes, const std::string& type, size_t data_bytes, const std::string& spacings = "1 1 1") {
  return "NRRD0004\ntype: " + type + "\ndimension: 3\nsizes: " + sizes + "\nspacings: " + spacings +
         "\nencoding: raw\nendian: little\n\n" + std::string(data_bytes, '\x01');
}

/// A NIfTI-1 header (348 bytes + 4 extension bytes) for int16 data.
std::string nifti(short nx, short ny, short nz, float dx, size_t data_bytes) {
  std::string h(352, '\0');
  auto put_i32 = [&](int at, std::int32_t v) { std::memcpy(&h[at], &v, 4); };
  auto put_i16 = [&](int at, std::int16_t v) { std::memcpy(&h[at], &v, 2); };
  auto put_f32 = [&](int at, float v) { std::memcpy(&h[at], &v, 4); };
  put_i32(0, 348);
  put_i16(40, 3);
  put_i16(42, nx);
  put_i16(44, ny);
  put_i16(46, nz);
  for (int d = 4; d <= 7; ++d) put_i16(40 + 2 * d, 1);
  put_i16(70, 4);   // datatype DT_INT16
  put_i16(72, 16);  // bitpix
  put_f32(76, 1);
  put_f32(80, dx);
  put_f32(84, 1);
  put_f32(88, 1);
  put_f32(108, 352);  // vox_offset
  put_f32(112, 1);    // scl_slope
  put_i16(252, 0);    // qform_code
  put_i16(254, 0);    // sform_code
  std::memcpy(&h[344], "n+1\0", 4);
  return h + std::string(data_bytes, '\x01');
}

TEST_F(BadInput, Images) {
  const size_t full = 10 * 10 * 10 * 2;
  const std::vector<Case> cases = {
      {"missing file", "missing.mha", "", "no such file", true},
      {"empty file", "empty.mha", "", "empty file"},
      {"a folder without DICOM files", "folder", "", "is a folder without DICOM images", false, true},
      {"unsupported extension", "image.png", "\x89PNG\r\n\x1a\n", "unsupported image format '.png'"},
      {"truncated data", "cut.mha", mha("10 10 10", "MET_SHORT", "", full / 2), "truncated: header says 10 x 10 x 10 int16"},
      {"header lies about the size", "lies.nrrd", nrrd("100 100 100", "short", full), "truncated: header says 100 x 100 x 100"},
      {"zero size", "zero.mha", mha("10 0 10", "MET_SHORT", "", 0), "size"},
      {"negative size", "negative.nrrd", nrrd("10 -5 10", "short", full), "sizes must be positive integers"},
      {"zero spacing", "spacing0.mha", mha("10 10 10", "MET_SHORT", "", full, "1 0 1"), "spacing along axis 1 is zero"},
      {"negative spacing", "spacingneg.nii", nifti(10, 10, 10, -1.0f, full), "spacing"},
      {"NaN spacing", "nan.mha", mha("10 10 10", "MET_SHORT", "", full, "nan 1 1"), "ElementSpacing = 'nan 1 1' is not a list of finite numbers"},
      {"infinite origin", "inf.mha", mha("10 10 10", "MET_SHORT", "", full, "1 1 1", "inf 0 0"), "Offset = 'inf 0 0' is not a list"},
      {"absurd origin", "far.mha", mha("10 10 10", "MET_SHORT", "", full, "1 1 1", "1e9 0 0"), "absurd"},
      {"absurd spacing", "huge.mha", mha("10 10 10", "MET_SHORT", "", full, "1e7 1 1"), "absurd"},
      {"wrong pixel type", "int64.mha", mha("10 10 10", "MET_LONG_LONG", "", 8000), "unsupported pixel type int64"},
      {"wrong type of file", "text.nii", std::string("hello, this is not an image\n") + std::string(400, ' '), "NIfTI"},
      {"random bytes", "random.mha", random_bytes(4096, 1), "MetaImage"},
      {"random bytes", "random.nrrd", random_bytes(4096, 2), "NRRD"},
      {"random bytes", "random.nii", random_bytes(4096, 3), "NIfTI"},
      {"random bytes", "random.nii.gz", random_bytes(4096, 4), "NIfTI"},
      {"truncated gzip", "cut.nii.gz", [&] {
         const std::string z = gzip(nifti(10, 10, 10, 1.0f, 0) + random_bytes(full, 11));
         return z.substr(0, z.size() / 2);
       }(), "truncated"},
      {"a 2D image", "flat.mha", mha("10 10", "MET_SHORT", "", 200, "1 1", "0 0", 2), "is a 2D image (10 x 10)"},
      {"a 4D series", "series.mha",
       "ObjectType = Image\nNDims = 4\nBinaryData = True\nCompressedData = False\nDimSize = 4 4 4 3\n"
       "ElementSpacing = 1 1 1 1\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n" + std::string(192, '\x01'),
       "a series of volumes"},
  };
  run_table("image", cases, {{"info {IN}", ""}});
}

// --------------------------------------------------------------------- sessions

std::string good_session_text() { return trusmesh::io::serialize_session(trusmesh::testing::three_axis_loops(10, 10)); }

std::string session(const std::string& contours, const std::string& extra = "", int version = 1) {
  return R"({"format": "trusmesh.session", "version": )" + std::to_string(version) + extra + R"(, "contours": )" +
         contours + "}\n";
}

TEST_F(BadInput, Sessions) {
  const std::string good = good_session_text();
  const std::string tri = "[[0, 0, 0], [10, 0, 0], [0, 10, 5]]";
  const std::vector<Case> cases = {
      {"missing file", "missing.json", "", "no such file", true},
      {"empty file", "empty.json", "", "the file is empty"},
      {"a folder", "folder.json", "", "is a folder", false, true},
      {"truncated data", "cut.json", good.substr(0, good.size() / 2), "line"},
      {"random bytes", "random.json", random_bytes(2000, 5), "syntax error"},
      {"wrong type (top level)", "array.json", "[1, 2, 3]\n", "expected a JSON object at the top level"},
      {"wrong type (contours)", "contours.json", session("{\"a\": 1}"), "contours: expected an array"},
      {"wrong type (point)", "point.json", session("[{\"points\": [[0, 0, 0], [1, \"x\", 2]]}]"),
       "contours[0].points[1][1]: expected a number"},
      {"not a session", "other.json", "{\"format\": \"something else\", \"version\": 1, \"contours\": []}\n", "format: expected"},
      {"NaN coordinate", "nan.json", session("[{\"points\": [[0, 0, 0], [1, NaN, 2]]}]"), "not a finite number"},
      {"infinite coordinate", "inf.json", session("[{\"points\": [[0, 0, 0], [1, 2, 1e999]]}, {\"points\": " + tri + "}]"),
       "contours[0].points[1][2]"},
      {"absurd coordinate", "far.json", session("[{\"points\": " + tri + "}, {\"points\": [[0, 0, 0], [1, 2, 3], [4e7, 0, 0]]}]"),
       "contours[1].points[2][0]: absurd coordinate"},
      {"a contour of one point", "one.json", session("[{\"points\": " + tri + "}, {\"points\": [[1, 2, 3]]}]"),
       "contours[1].points: a contour needs at least 2 points"},
      {"all contours on one plane", "flat.json",
       session("[{\"points\": [[0, 0, 0], [10, 0, 0], [10, 10, 0]]}, {\"points\": [[0, 5, 0], [5, 10, 0], [0, 10, 0]]}]"),
       "plane", false, false, "fit"},
      {"zero resolution", "res0.json", session("[]", ", \"fit\": {\"resolution\": 0}"), "fit.resolution"},
      {"negative spacing option", "neg.json", session("[]", ", \"fit\": {\"sample_spacing_mm\": -1}"), "fit.sample_spacing_mm"},
      {"negative contour uncertainty", "sigma.json", session("[{\"uncertainty_mm\": -0.5, \"points\": " + tri + "}]"),
       "contours[0].uncertainty_mm: must be >= 0"},
      {"duplicate contour id", "dup.json", session("[{\"id\": 3, \"points\": " + tri + "}, {\"id\": 3, \"points\": " + tri + "}]"),
       "contours[1].id: duplicate id 3"},
      {"zero plane normal", "normal.json",
       session("[{\"plane\": {\"origin\": [0, 0, 0], \"normal\": [0, 0, 0]}, \"points\": " + tri + "}]"),
       "contours[0].plane.normal: zero length"},
      {"unknown future version", "future.json", session("[]", "", 2), "version: this file is version 2, newer than this program"},
      {"deep nesting", "deep.json", std::string(5000, '[') + std::string(5000, ']'), "nest"},
  };
  run_table("session", cases, {{"fit {IN} -o {OUT}", "out.stl"}, {"convert {IN} {OUT}", "out.mrk.json"}});
}

// --------------------------------------------------------------------- markups

std::string markup(const std::string& control_points, const std::string& type = "ClosedCurve",
                   const std::string& schema = "v1.0.3", const std::string& cs = "LPS") {
  return R"({"@schema": "https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/Resources/Schema/markups-schema-)" +
         schema + R"(.json#", "markups": [{"type": ")" + type + R"(", "coordinateSystem": ")" + cs +
         R"(", "coordinateUnits": "mm", "controlPoints": )" + control_points + "}]}\n";
}

std::string points(const std::vector<std::string>& xyz) {
  std::string s = "[";
  for (size_t i = 0; i < xyz.size(); ++i) s += (i ? ", " : "") + std::string("{\"position\": [") + xyz[i] + "]}";
  return s + "]";
}

TEST_F(BadInput, Markups) {
  trusmesh::Session s = trusmesh::io::parse_session(good_session_text(), "good");
  const std::string good = trusmesh::io::serialize_markups(s);
  const std::string tri = points({"0, 0, 0", "10, 0, 0", "0, 10, 5"});
  const std::vector<Case> cases = {
      {"missing file", "missing.mrk.json", "", "no such file", true},
      {"empty file", "empty.mrk.json", "", "the file is empty"},
      {"truncated data", "cut.mrk.json", good.substr(0, good.size() / 3), "line"},
      {"random bytes", "random.mrk.json", random_bytes(2000, 6), "syntax error"},
      {"wrong type (markups)", "type.mrk.json", R"({"markups": {"type": "Curve"}})", "markups: expected an array"},
      {"wrong markup type", "fiducial.mrk.json", markup(tri, "Fiducial"), "markups[0].type"},
      {"wrong coordinate system", "xyz.mrk.json", markup(tri, "Curve", "v1.0.3", "XYZ"), "markups[0].coordinateSystem"},
      {"NaN coordinate", "nan.mrk.json", markup(points({"0, 0, 0", "1, NaN, 2", "3, 4, 5"})), "not a finite number"},
      {"infinite coordinate", "inf.mrk.json", markup(points({"0, 0, 0", "1, 1e999, 2", "3, 4, 5"})),
       "markups[0].controlPoints[1].position[1]"},
      {"absurd coordinate", "far.mrk.json", markup(points({"0, 0, 0", "1, 2, 3", "3, 4, -5e6"})),
       "markups[0].controlPoints[2].position[2]: absurd coordinate"},
      {"a contour of one point", "one.mrk.json", markup(points({"1, 2, 3"})),
       "markups[0].controlPoints: a contour needs at least 2 points"},
      {"all contours on one plane", "flat.mrk.json",
       R"({"markups": [{"type": "Curve", "controlPoints": )" + points({"0, 0, 0", "10, 0, 0", "10, 10, 0"}) +
           R"(}, {"type": "Curve", "controlPoints": )" + points({"0, 5, 0", "5, 10, 0", "0, 10, 0"}) + "}]}\n",
       "plane", false, false, "fit"},
      {"unknown future version", "future.mrk.json", markup(tri, "Curve", "v2.0.0"), "@schema: markups schema version 2.0.0 is newer"},
  };
  run_table("markups", cases, {{"fit {IN} -o {OUT}", "out.stl"}, {"convert {IN} {OUT}", "out.json"}});
}

// --------------------------------------------------------------------- meshes

std::string binary_stl(std::uint32_t claimed, std::uint32_t written, float bad = 0) {
  std::string s(80, ' ');
  s.append(reinterpret_cast<const char*>(&claimed), 4);
  for (std::uint32_t t = 0; t < written; ++t) {
    float f[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, bad};
    s.append(reinterpret_cast<const char*>(f), sizeof f);
    s.append(2, '\0');
  }
  return s;
}

TEST_F(BadInput, Meshes) {
  const std::string cube =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
      "f 1 4 3 2\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\nf 5 6 7 8\n";
  const std::string ply_head = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                               "element face 2\nproperty list uchar int vertex_indices\nend_header\n";
  const std::vector<Case> cases = {
      {"missing file", "missing.stl", "", "no such file", true},
      {"empty file", "empty.obj", "", "empty file"},
      {"unsupported extension", "mesh.off", "OFF\n", "unsupported"},
      {"truncated data", "cut.stl", binary_stl(12, 12).substr(0, 84 + 50 * 5 + 20), "not a valid STL file"},
      {"header lies about the size", "lies.stl", binary_stl(1000000, 3), "header promises 1000000"},
      {"truncated data", "cut.ply", ply_head + "0 0 0\n1 0 0\n", "PLY data ends early"},
      {"header lies about the size", "lies.ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
       "PLY"},
      {"negative count", "negative.ply", replace_all(ply_head, "element vertex 4", "element vertex -4") + "0 0 0\n", "PLY header"},
      {"zero vertices", "zero.ply", replace_all(ply_head, "element vertex 4", "element vertex 0") + "3 0 1 2\n3 0 2 3\n",
       "refers to vertex"},
      {"face index out of range", "index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "refers to vertex 9"},
      {"face index zero", "index0.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "face corner"},
      {"wrong type (text as PLY numbers)", "type.ply", ply_head + "0 0 0\n1 0 zero\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n", "is not a number"},
      {"wrong type of file", "notvtk.vtp", "<html><body>hello</body></html>\n", "not a VTK XML file"},
      {"random bytes", "random.stl", random_bytes(1000, 7), "STL"},
      {"random bytes", "random.obj", random_bytes(1000, 8), ""},
      {"random bytes", "random.ply", random_bytes(1000, 9), "not a PLY file"},
      {"random bytes", "random.vtp", random_bytes(1000, 10), "VTK"},
      {"NaN coordinate", "nan.obj", replace_all(cube, "v 1 1 1", "v 1 nan 1"), "non-finite coordinate"},
      {"infinite coordinate", "inf.stl", binary_stl(1, 1, INFINITY), "non-finite coordinate"},
      {"absurd coordinate", "far.obj", replace_all(cube, "v 1 1 1", "v 1 1 1e30"), "absurd coordinate"},
      {"no polygons", "points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no polygons"},
  };
  run_table("mesh", cases, {{"check {IN}", ""}, {"eval {IN} {IN}", ""}, {"convert {IN} {OUT}", "out.ply"}});
}

}  // namespace

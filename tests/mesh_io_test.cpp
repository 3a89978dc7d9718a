// Tests of io/mesh_io: round trips in the four formats, headers, the STL
// triangulation rule, and every way a file can be wrong.
#include "io/mesh_io.h"
#include "test_meshes.h"

#include "vspring/validate.h"
#include "support/files.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <unistd.h>
#include <utility>
#include <vector>
#include <zlib.h>

namespace {

namespace fs = std::filesystem;
using trusmesh::io::FileError;
using trusmesh::io::read_mesh;
using trusmesh::io::write_mesh;
using vspring::QuadMesh;
using vspring::TriMesh;

// A fresh folder per test.
class MeshIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("trusmesh_mesh_io_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

std::string bytes_of(const std::string& path) { return trusmesh::testing::slurp(path); }
using trusmesh::testing::put_bytes;

// A cube-sphere quad mesh with coordinates that are not short decimals, far
// from the origin (world mm, as a scanner gives them).
QuadMesh test_quads(int n = 6) {
  const Eigen::RowVector3d center(-112.0 / 3.0, 251.123456789012345, -1007.7);
  return trusmesh::testing::cube_sphere(n, std::sqrt(2.0) * 10.0, center, Eigen::RowVector3d(1.5, 1.0, 0.8));
}

using trusmesh::testing::split02;

void expect_quads_survived(const QuadMesh& q, const TriMesh& t) {
  ASSERT_EQ(t.V.rows(), q.V.rows());
  ASSERT_EQ(t.F.rows(), 2 * q.F.rows());
  EXPECT_EQ(t.F, split02(q).F);
}

// ---------------------------------------------------------------------------

TEST_F(MeshIoTest, FormatForExtension) {
  using trusmesh::io::MeshFormat;
  EXPECT_EQ(trusmesh::io::mesh_format_for("a/b.stl"), MeshFormat::STL);
  EXPECT_EQ(trusmesh::io::mesh_format_for("x.OBJ"), MeshFormat::OBJ);
  EXPECT_EQ(trusmesh::io::mesh_format_for("x.Ply"), MeshFormat::PLY);
  EXPECT_EQ(trusmesh::io::mesh_format_for("x.vtp"), MeshFormat::VTP);
  try {
    trusmesh::io::mesh_format_for("dir/mesh.xyz");
    FAIL() << "no throw";
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), "dir/mesh.xyz");
    EXPECT_NE(std::string(e.what()).find("unsupported mesh format '.xyz' (use .stl, .obj, .ply or .vtp)"),
              std::string::npos);
  }
  EXPECT_THROW(trusmesh::io::mesh_format_for("noextension"), FileError);
}

TEST_F(MeshIoTest, ObjPlyVtpRoundTripExactlyAndKeepQuads) {
  const QuadMesh q = test_quads();
  for (const char* ext : {".obj", ".ply", ".vtp", ".OBJ"}) {
    SCOPED_TRACE(ext);
    const std::string p = path(std::string("mesh") + ext);
    write_mesh(p, q, "trusmesh test header");
    const TriMesh t = read_mesh(p);
    expect_quads_survived(q, t);
    EXPECT_EQ(t.V, q.V);  // bit-exact
    EXPECT_TRUE(vspring::mesh_stats(t).watertight());
  }
  // The files themselves hold quads.
  const std::string obj = bytes_of(path("mesh.obj"));
  std::istringstream lines(obj);
  int quad_lines = 0, faces = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("f ", 0) != 0) continue;
    ++faces;
    std::istringstream ls(line.substr(2));
    int n = 0;
    for (std::string tok; ls >> tok;) ++n;
    if (n == 4) ++quad_lines;
  }
  EXPECT_EQ(faces, q.F.rows());
  EXPECT_EQ(quad_lines, q.F.rows());
  const std::string ply = bytes_of(path("mesh.ply"));
  EXPECT_NE(ply.find("element face " + std::to_string(q.F.rows()) + "\n"), std::string::npos);
  EXPECT_NE(ply.find("property double x\n"), std::string::npos);
  const std::string vtp = bytes_of(path("mesh.vtp"));
  EXPECT_NE(vtp.find("NumberOfPolys=\"" + std::to_string(q.F.rows()) + "\""), std::string::npos);
}

TEST_F(MeshIoTest, TriangleMeshRoundTrips) {
  const TriMesh t = split02(test_quads(4));
  for (const char* ext : {".obj", ".ply", ".vtp"}) {
    SCOPED_TRACE(ext);
    const std::string p = path(std::string("tri") + ext);
    write_mesh(p, t);
    const TriMesh r = read_mesh(p);
    EXPECT_EQ(r.V, t.V);
    EXPECT_EQ(r.F, t.F);
  }
}

TEST_F(MeshIoTest, HeadersAreStored) {
  const QuadMesh q = test_quads(2);
  write_mesh(path("h.stl"), q, "patient 12 prostate fit");
  const std::string stl = bytes_of(path("h.stl"));
  ASSERT_GE(stl.size(), 84u);
  EXPECT_EQ(stl.compare(0, 23, "patient 12 prostate fit"), 0);
  write_mesh(path("h.obj"), q, "patient 12 prostate fit\nsecond line");
  const std::string obj = bytes_of(path("h.obj"));
  EXPECT_EQ(obj.rfind("# patient 12 prostate fit\n# second line\n", 0), 0u);
  write_mesh(path("h.ply"), q, "patient 12 prostate fit");
  EXPECT_NE(bytes_of(path("h.ply")).find("\ncomment patient 12 prostate fit\n"), std::string::npos);
  write_mesh(path("h.vtp"), q, "patient 12 prostate fit");
  const std::string vtp = bytes_of(path("h.vtp"));
  EXPECT_NE(vtp.find("Name=\"comment\""), std::string::npos);
  EXPECT_NE(vtp.find("patient 12 prostate fit"), std::string::npos);
  // A binary STL must not start with "solid": such a header gets a leading
  // '_', and the file reads back as binary.
  write_mesh(path("solid.stl"), q, "solid but binary");
  EXPECT_EQ(bytes_of(path("solid.stl")).compare(0, 17, "_solid but binary"), 0);
  EXPECT_EQ(read_mesh(path("solid.stl")).F.rows(), 2 * q.F.rows());
  // A long header is cut to STL's 80 bytes; the file stays valid.
  write_mesh(path("long.stl"), q, std::string(200, 'x'));
  const std::string lg = bytes_of(path("long.stl"));
  EXPECT_EQ(lg.size(), 84u + 50u * 2u * static_cast<size_t>(q.F.rows()));
  EXPECT_EQ(lg.compare(0, 80, std::string(80, 'x')), 0);
  EXPECT_EQ(read_mesh(path("long.stl")).F.rows(), 2 * q.F.rows());
}

TEST_F(MeshIoTest, StlIsFloat32AndMergesVertices) {
  const QuadMesh q = test_quads();
  const std::string p = path("mesh.stl");
  write_mesh(p, q);
  const std::string bytes = bytes_of(p);
  std::uint32_t n = 0;
  std::memcpy(&n, bytes.data() + 80, 4);
  EXPECT_EQ(n, 2u * q.F.rows());
  EXPECT_EQ(bytes.size(), 84u + 50u * n);
  const TriMesh t = read_mesh(p);
  ASSERT_EQ(t.V.rows(), q.V.rows());  // STL stores 3 corners per facet: merged back
  ASSERT_EQ(t.F.rows(), 2 * q.F.rows());
  // Each read vertex is an original one, to float precision.
  std::vector<int> original(static_cast<size_t>(t.V.rows()), -1);
  for (Eigen::Index i = 0; i < t.V.rows(); ++i) {
    Eigen::Index best = 0;
    (q.V.rowwise() - t.V.row(i)).rowwise().squaredNorm().minCoeff(&best);
    const double err = (q.V.row(best) - t.V.row(i)).norm();
    EXPECT_LT(err, 1e-4 * q.V.row(best).norm()) << i;
    original[static_cast<size_t>(i)] = static_cast<int>(best);
  }
  EXPECT_TRUE(vspring::mesh_stats(t).watertight());
  EXPECT_NEAR(vspring::mesh_stats(t).signed_volume_mm3, vspring::mesh_stats(q).signed_volume_mm3,
              1e-4 * vspring::mesh_stats(q).signed_volume_mm3);
}

TEST_F(MeshIoTest, StlTriangulatesAlongTheShorterDiagonal) {
  // Separate parallelograms leaning alternately left and right: the short
  // diagonal alternates between 0-2 and 1-3 (and is never a tie).
  QuadMesh q;
  const int n = 6;
  q.V.resize(4 * n, 3);
  q.F.resize(n, 4);
  for (int i = 0; i < n; ++i) {
    const double s = (i % 2) ? 1.5 : -1.5, x = 10.0 * i;
    q.V.row(4 * i + 0) << x, 0, 0;
    q.V.row(4 * i + 1) << x + 3, 0, 0;
    q.V.row(4 * i + 2) << x + 3 + s, 2, 0.3;
    q.V.row(4 * i + 3) << x + s, 2, 0.1;
    q.F.row(i) << 4 * i, 4 * i + 1, 4 * i + 2, 4 * i + 3;
  }
  write_mesh(path("strip.stl"), q);
  const TriMesh t = read_mesh(path("strip.stl"));
  ASSERT_EQ(t.F.rows(), 2 * n);
  // Map read vertices back to the originals by position.
  auto original = [&](int v) {
    Eigen::Index best = 0;
    (q.V.rowwise() - t.V.row(v)).rowwise().squaredNorm().minCoeff(&best);
    return static_cast<int>(best);
  };
  int used02 = 0, used13 = 0;
  for (int f = 0; f < n; ++f) {
    const int a = q.F(f, 0), b = q.F(f, 1), c = q.F(f, 2), d = q.F(f, 3);
    const bool short02 = (q.V.row(a) - q.V.row(c)).norm() < (q.V.row(b) - q.V.row(d)).norm();
    (short02 ? used02 : used13)++;
    // The diagonal shows up as an edge of exactly two triangles.
    const int u = short02 ? a : b, w = short02 ? c : d;
    const int x = short02 ? b : a, y = short02 ? d : c;
    int with_diag = 0, with_other = 0;
    for (Eigen::Index k = 0; k < t.F.rows(); ++k) {
      std::set<int> corners{original(t.F(k, 0)), original(t.F(k, 1)), original(t.F(k, 2))};
      if (corners.count(u) && corners.count(w)) ++with_diag;
      if (corners.count(x) && corners.count(y)) ++with_other;
    }
    EXPECT_EQ(with_diag, 2) << "quad " << f;
    EXPECT_EQ(with_other, 0) << "quad " << f;
  }
  EXPECT_GT(used02, 0);
  EXPECT_GT(used13, 0);
}

// --- failures --------------------------------------------------------------

// Calls read_mesh and returns the FileError's message (fails if none).
std::string read_error(const std::string& p) {
  try {
    read_mesh(p);
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), p);
    EXPECT_EQ(std::string(e.what()).rfind(p + ": ", 0), 0u) << e.what();
    if (std::getenv("TRUSMESH_SHOW_ERRORS")) std::printf("[ message  ] %s\n", e.what());
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a FileError: " << e.what();
    return "";
  }
  ADD_FAILURE() << p << ": read without error";
  return "";
}

TEST_F(MeshIoTest, MissingAndEmptyFiles) {
  for (const char* ext : {".stl", ".obj", ".ply", ".vtp"}) {
    SCOPED_TRACE(ext);
    EXPECT_NE(read_error(path(std::string("missing") + ext)).find("no such file"), std::string::npos);
    put_bytes(path(std::string("empty") + ext), "");
    EXPECT_NE(read_error(path(std::string("empty") + ext)).find(": empty file"), std::string::npos);
  }
  put_bytes(path("mesh.xyz"), "whatever");
  EXPECT_NE(read_error(path("mesh.xyz")).find("unsupported mesh format"), std::string::npos);
  fs::create_directories(path("folder.stl"));
  EXPECT_NE(read_error(path("folder.stl")).find("folder"), std::string::npos);
}

TEST_F(MeshIoTest, TruncatedFiles) {
  const QuadMesh q = test_quads(3);
  write_mesh(path("t.stl"), q);
  const std::string stl = bytes_of(path("t.stl"));
  for (size_t cut : {size_t(10), size_t(49), size_t(50), stl.size() - 84, stl.size() - 83}) {
    SCOPED_TRACE(cut);
    put_bytes(path("cut.stl"), stl.substr(0, stl.size() - cut));
    read_error(path("cut.stl"));
  }
  put_bytes(path("cut.stl"), stl.substr(0, 84));  // a header announcing triangles, and nothing else
  read_error(path("cut.stl"));

  write_mesh(path("t.ply"), q);
  const std::string ply = bytes_of(path("t.ply"));
  for (size_t cut : {size_t(1), size_t(100), ply.size() / 2, ply.size() - ply.find("end_header")}) {
    SCOPED_TRACE(cut);
    put_bytes(path("cut.ply"), ply.substr(0, ply.size() - cut));
    read_error(path("cut.ply"));
  }

  write_mesh(path("t.vtp"), q);
  const std::string vtp = bytes_of(path("t.vtp"));
  for (size_t cut : {size_t(40), size_t(200), vtp.size() / 2, vtp.size() - 40}) {
    SCOPED_TRACE(cut);
    put_bytes(path("cut.vtp"), vtp.substr(0, vtp.size() - cut));
    read_error(path("cut.vtp"));
  }
}

TEST_F(MeshIoTest, RandomBytesNeverCrash) {
  std::mt19937 rng(2024);
  for (int trial = 0; trial < 40; ++trial) {
    const size_t size = 1 + rng() % (trial < 20 ? 300 : 20000);
    std::string bytes(size, '\0');
    for (char& c : bytes) c = static_cast<char>(rng() & 0xFF);
    if (trial % 4 == 1) bytes.replace(0, std::min<size_t>(6, size), std::string("solid ").substr(0, std::min<size_t>(6, size)));
    if (trial % 4 == 2) bytes.replace(0, std::min<size_t>(4, size), std::string("ply\n").substr(0, std::min<size_t>(4, size)));
    for (const char* ext : {".stl", ".obj", ".ply", ".vtp"}) {
      SCOPED_TRACE(std::string(ext) + " trial " + std::to_string(trial));
      const std::string p = path(std::string("random") + ext);
      put_bytes(p, bytes);
      read_error(p);
    }
  }
  // Printable garbage after "solid": VTK's ASCII parser must reject it.
  put_bytes(path("text.stl"), "solid x\n facet normal 0 0 1\n outer loop\n vertex 1 2\n endloop\nendsolid\n");
  read_error(path("text.stl"));
  put_bytes(path("text.stl"), "solid x\nendsolid x\n");
  EXPECT_NE(read_error(path("text.stl")).find("no polygons found"), std::string::npos);
}

TEST_F(MeshIoTest, ContentErrorsNameTheProblem) {
  put_bytes(path("nan.obj"), "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n");
  EXPECT_NE(read_error(path("nan.obj")).find("non-finite"), std::string::npos);
  put_bytes(path("range.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  EXPECT_NE(read_error(path("range.obj")).find("line 4"), std::string::npos);
  put_bytes(path("short.obj"), "v 0 0\n");
  EXPECT_NE(read_error(path("short.obj")).find("line 1"), std::string::npos);
  put_bytes(path("nofaces.obj"), "# only points\nv 0 0 0\nv 1 0 0\n");
  EXPECT_NE(read_error(path("nofaces.obj")).find("no polygons found (not a mesh, or a truncated file)"),
            std::string::npos);
  put_bytes(path("noverts.ply"), "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n");
  read_error(path("noverts.ply"));
  put_bytes(path("notxml.vtp"), "<?xml version=\"1.0\"?>\n<Other/>\n");
  read_error(path("notxml.vtp"));
  put_bytes(path("bad.ply"), "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                             "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  EXPECT_NE(read_error(path("bad.ply")).find("refers to vertex"), std::string::npos);
}

TEST_F(MeshIoTest, ReadsAsciiStl) {
  // Two facets of a square; a UTF-8 name; vertices shared by position.
  put_bytes(path("a.stl"),
            "solid Prostata_\xc3\xbc\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
            "   vertex 1 1 0\n  endloop\n endfacet\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n"
            "   vertex 1 1 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid Prostata_\xc3\xbc\n");
  const TriMesh t = read_mesh(path("a.stl"));
  EXPECT_EQ(t.V.rows(), 4);
  EXPECT_EQ(t.F.rows(), 2);
  EXPECT_NEAR(vspring::mesh_stats(t).area_mm2, 1.0, 1e-12);
}

TEST_F(MeshIoTest, ReadsObjVariants) {
  // Comments, normals, texture coordinates, slashes, negative indices, CRLF.
  put_bytes(path("v.obj"),
            "# made by hand\r\nmtllib x.mtl\r\no thing\r\nv 0 0 0\r\nv +1.5 0 0\r\nv 0 1e1 0 1.0\r\nv 0 0 -2\r\n"
            "vt 0 0\r\nvn 0 0 1\r\ns off\r\nf 1/1/1 2/1/1 3/1/1\r\nf -4//1 -1//1 -3//1\r\nl 1 2\r\n");
  const TriMesh t = read_mesh(path("v.obj"));
  ASSERT_EQ(t.V.rows(), 4);
  EXPECT_EQ(t.V(1, 0), 1.5);
  EXPECT_EQ(t.V(2, 1), 10.0);
  ASSERT_EQ(t.F.rows(), 2);
  EXPECT_EQ(t.F.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(t.F.row(1), Eigen::RowVector3i(0, 3, 1));
  // A pentagon is fanned.
  put_bytes(path("p.obj"), "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\n");
  const TriMesh p = read_mesh(path("p.obj"));
  ASSERT_EQ(p.F.rows(), 3);
  EXPECT_EQ(p.F.row(2), Eigen::RowVector3i(0, 3, 4));
}

TEST_F(MeshIoTest, ReadsPlyVariants) {
  // ASCII with float vertices, extra properties and an extra element.
  put_bytes(path("a.ply"),
            "ply\nformat ascii 1.0\ncomment hand made\nelement vertex 4\nproperty float x\nproperty float y\n"
            "property float z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\n"
            "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n"
            "0 0 0 255\n1 0 0 255\n1 1 0 255\n0 1 0.5 255\n4 0 1 2 3\n0 1\n");
  const TriMesh a = read_mesh(path("a.ply"));
  ASSERT_EQ(a.V.rows(), 4);
  EXPECT_EQ(a.V(3, 2), 0.5);
  ASSERT_EQ(a.F.rows(), 2);
  // Binary big endian, int16 count list of uint indices, double coordinates.
  std::string be = "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
                   "property double z\nelement face 1\nproperty list short uint vertex_index\nend_header\n";
  auto put_be = [&be](const void* p, size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) be += static_cast<char>(b[n - 1 - i]);
  };
  const double coords[9] = {0.1, 0.2, 0.3, 1.0 / 3.0, 0, 0, 0, M_PI, 0};
  for (double c : coords) put_be(&c, 8);
  const std::int16_t three = 3;
  put_be(&three, 2);
  for (std::uint32_t i : {0u, 1u, 2u}) put_be(&i, 4);
  put_bytes(path("be.ply"), be);
  const TriMesh b = read_mesh(path("be.ply"));
  ASSERT_EQ(b.V.rows(), 3);
  EXPECT_EQ(b.V(1, 0), 1.0 / 3.0);
  EXPECT_EQ(b.V(2, 1), M_PI);
  EXPECT_EQ(b.F.row(0), Eigen::RowVector3i(0, 1, 2));
}

// --- writing failures --------------------------------------------------------

TEST_F(MeshIoTest, FailedWriteLeavesTheFileAlone) {
  const QuadMesh good = test_quads(3);
  for (const char* ext : {".stl", ".obj", ".ply", ".vtp"}) {
    SCOPED_TRACE(ext);
    const std::string p = path(std::string("keep") + ext);
    write_mesh(p, good, "original");
    const std::string before = bytes_of(p);

    QuadMesh bad_index = good;
    bad_index.F(5, 2) = static_cast<int>(good.V.rows());
    QuadMesh bad_value = good;
    bad_value.V(3, 1) = std::numeric_limits<double>::quiet_NaN();
    for (const QuadMesh* bad : {&bad_index, &bad_value}) {
      try {
        write_mesh(p, *bad, "replacement");
        ADD_FAILURE() << "no throw";
      } catch (const FileError& e) {
        EXPECT_EQ(e.path(), p);
        EXPECT_EQ(std::string(e.what()).rfind(p + ": ", 0), 0u);
      }
      EXPECT_EQ(bytes_of(p), before);
    }
    EXPECT_THROW(write_mesh(p, QuadMesh{}), FileError);
    EXPECT_EQ(bytes_of(p), before);
  }
  // Nothing but the kept files is left in the folder (no temporaries).
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 4);
}

TEST_F(MeshIoTest, UnwritableLocations) {
  const QuadMesh q = test_quads(2);
  for (const char* ext : {".stl", ".obj", ".ply", ".vtp"}) {
    SCOPED_TRACE(ext);
    // No such folder; and a folder where nothing can be created (procfs,
    // which refuses even root): the writers' own failure to open.
    for (const std::string& p : {path("no/such/dir/m") + ext, std::string("/proc/trusmesh_test") + ext}) {
      try {
        write_mesh(p, q);
        ADD_FAILURE() << p << ": no throw";
      } catch (const FileError& e) {
        EXPECT_EQ(e.path(), p);
        EXPECT_EQ(std::string(e.what()).rfind(p + ": ", 0), 0u) << e.what();
        if (std::getenv("TRUSMESH_SHOW_ERRORS")) std::printf("[ message  ] %s\n", e.what());
      }
    }
  }
  EXPECT_THROW(write_mesh(path("m.xyz"), q), FileError);
  EXPECT_FALSE(fs::exists(path("m.xyz")));
}

// ---------------------------------------------------------------------------
// Streams: the same bytes as the files, no file needed.

TEST_F(MeshIoTest, StreamsWriteTheFilesBytesAndReadThemBack) {
  using trusmesh::io::MeshFormat;
  const QuadMesh q = test_quads(3);
  const std::pair<const char*, MeshFormat> formats[] = {
      {".stl", MeshFormat::STL}, {".obj", MeshFormat::OBJ}, {".ply", MeshFormat::PLY}, {".vtp", MeshFormat::VTP}};
  for (const auto& [ext, format] : formats) {
    SCOPED_TRACE(ext);
    const std::string header = trusmesh::io::header_with_space("stream test", trusmesh::io::Space::RAS);
    std::ostringstream out;
    write_mesh(out, format, q, header);
    write_mesh(path(std::string("m") + ext), q, header);
    EXPECT_EQ(out.str(), bytes_of(path(std::string("m") + ext)));  // one writer for both
    std::istringstream in(out.str());
    const TriMesh t = read_mesh(in, format);
    EXPECT_EQ(t.F.rows(), 2 * q.F.rows());
    EXPECT_EQ(t.V.rows(), q.V.rows());
    if (format != MeshFormat::STL) {
      EXPECT_EQ(t.V, q.V);  // STL is float32
    }
    std::istringstream again(out.str());
    EXPECT_EQ(trusmesh::io::read_mesh_space(again, format), trusmesh::io::Space::RAS);
  }
  // A triangle mesh, too.
  const TriMesh tri = split02(q);
  std::ostringstream out;
  write_mesh(out, MeshFormat::PLY, tri);
  std::istringstream in(out.str());
  const TriMesh back = read_mesh(in, MeshFormat::PLY);
  EXPECT_EQ(back.V, tri.V);
  EXPECT_EQ(back.F, tri.F);
}

TEST_F(MeshIoTest, StreamErrorsNameTheGivenName) {
  using trusmesh::io::MeshFormat;
  for (MeshFormat format : {MeshFormat::STL, MeshFormat::OBJ, MeshFormat::PLY, MeshFormat::VTP}) {
    for (const std::string& bytes : {std::string(), std::string("garbage\n")}) {
      std::istringstream in(bytes);
      try {
        read_mesh(in, format, "upload #3");
        ADD_FAILURE() << "accepted";
      } catch (const FileError& e) {
        EXPECT_EQ(e.path(), "upload #3");
        EXPECT_FALSE(e.problem().empty());
        if (bytes.empty()) {
          EXPECT_EQ(e.problem(), "empty file");
        }
      }
    }
  }
  // Writing checks the mesh first, and names the stream.
  QuadMesh bad = test_quads(2);
  bad.F(0, 0) = 1000000;
  std::ostringstream out;
  try {
    write_mesh(out, MeshFormat::OBJ, bad, "x", "memory");
    ADD_FAILURE() << "written";
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), "memory");
    EXPECT_NE(e.problem().find("refers to vertex 1000000"), std::string::npos) << e.problem();
  }
  EXPECT_EQ(out.str(), "");
}

// ---------------------------------------------------------------------------
// The VTP guard (io/mesh/vtp_guard.cpp): every encoding of every array is
// checked before VTK's reader sees it.

// A tetrahedron as VTP in one of the encodings VTK writes, the cell offsets
// (and the SPACE string array's tuple count) replaceable.
struct VtpCase {
  enum Encoding { Ascii, Base64, Base64Zlib, Raw, RawZlib, Base64Appended } encoding = Raw;
  bool uint64 = false, big_endian = false;
  std::vector<std::int64_t> offsets{3, 6, 9, 12};
  int space_tuples = 1;
};

std::string base64(const std::string& raw) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < raw.size(); i += 3) {
    std::uint32_t v = static_cast<std::uint32_t>(static_cast<unsigned char>(raw[i])) << 16;
    if (i + 1 < raw.size()) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(raw[i + 1])) << 8;
    if (i + 2 < raw.size()) v |= static_cast<unsigned char>(raw[i + 2]);
    out += digits[(v >> 18) & 63];
    out += digits[(v >> 12) & 63];
    out += i + 1 < raw.size() ? digits[(v >> 6) & 63] : '=';
    out += i + 2 < raw.size() ? digits[v & 63] : '=';
  }
  return out;
}

std::string vtp_of(const VtpCase& c) {
  const double pts[4][3] = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, 0, 10}};
  const std::int64_t conn[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  const size_t hs = c.uint64 ? 8 : 4;
  const auto put = [&](std::string& out, std::uint64_t v, size_t n) {
    for (size_t b = 0; b < n; ++b) out += static_cast<char>((v >> (8 * (c.big_endian ? n - 1 - b : b))) & 0xFF);
  };
  std::string p, k, o;
  for (const auto& v : pts)
    for (double x : v) {
      std::uint64_t bits;
      std::memcpy(&bits, &x, 8);
      put(p, bits, 8);
    }
  for (std::int64_t i : conn) put(k, static_cast<std::uint64_t>(i), 8);
  for (std::int64_t i : c.offsets) put(o, static_cast<std::uint64_t>(i), 8);
  const std::string s = "LPS";
  std::string str = s + '\0';
  const bool zlib = c.encoding == VtpCase::Base64Zlib || c.encoding == VtpCase::RawZlib;
  // One array's block: header and data (compressed: one block).
  const auto block = [&](const std::string& raw, bool text) {
    std::string head, data = raw;
    if (zlib) {
      uLongf n = compressBound(static_cast<uLong>(raw.size()));
      std::string z(n, '\0');
      compress(reinterpret_cast<Bytef*>(z.data()), &n, reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()));
      z.resize(n);
      put(head, 1, hs);
      put(head, raw.size(), hs);
      put(head, raw.size(), hs);
      put(head, z.size(), hs);
      data = z;
      return text ? base64(head) + base64(data) : head + data;
    }
    put(head, raw.size(), hs);
    return text ? base64(head + data) : head + data;
  };
  std::string xml = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"" +
                    std::string(c.big_endian ? "BigEndian" : "LittleEndian") + "\" header_type=\"" +
                    (c.uint64 ? "UInt64" : "UInt32") + "\"" + (zlib ? " compressor=\"vtkZLibDataCompressor\"" : "") +
                    ">\n<PolyData>\n";
  const std::string tuples = std::to_string(c.space_tuples);
  const std::string n = "NumberOfPoints=\"4\" NumberOfPolys=\"" + std::to_string(c.offsets.size()) + "\"";
  if (c.encoding == VtpCase::Ascii) {
    std::string ps, ks, os;
    for (const auto& v : pts)
      for (double x : v) ps += std::to_string(x) + " ";
    for (std::int64_t i : conn) ks += std::to_string(i) + " ";
    for (std::int64_t i : c.offsets) os += std::to_string(i) + " ";
    return xml + "<FieldData><Array type=\"String\" Name=\"SPACE\" NumberOfTuples=\"" + tuples +
           "\" format=\"ascii\">76 80 83 0</Array></FieldData>\n<Piece " + n + ">\n" +
           "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">" + ps +
           "</DataArray></Points>\n<Polys><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">" + ks +
           "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">" + os +
           "</DataArray></Polys>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  }
  if (c.encoding == VtpCase::Base64 || c.encoding == VtpCase::Base64Zlib) {
    const auto da = [&](const std::string& attrs, const std::string& raw) {
      return "<DataArray " + attrs + " format=\"binary\">" + block(raw, true) + "</DataArray>";
    };
    return xml + "<FieldData><Array type=\"String\" Name=\"SPACE\" NumberOfTuples=\"" + tuples +
           "\" format=\"binary\">" + block(str, true) + "</Array></FieldData>\n<Piece " + n + ">\n<Points>" +
           da("type=\"Float64\" NumberOfComponents=\"3\"", p) + "</Points>\n<Polys>" +
           da("type=\"Int64\" Name=\"connectivity\"", k) + "\n" + da("type=\"Int64\" Name=\"offsets\"", o) +
           "</Polys>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  }
  // Appended: raw (uncompressed or zlib) or base64.
  const bool text = c.encoding == VtpCase::Base64Appended;
  std::string appended;
  std::vector<size_t> at;
  for (const std::string* raw : {&p, &k, &o, &str}) {
    at.push_back(appended.size());
    appended += block(*raw, text);
  }
  const auto off = [&](int i) { return " format=\"appended\" offset=\"" + std::to_string(at[static_cast<size_t>(i)]) + "\""; };
  return xml + "<FieldData><Array type=\"String\" Name=\"SPACE\" NumberOfTuples=\"" + tuples + "\"" + off(3) +
         "/></FieldData>\n<Piece " + n + ">\n<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\"" + off(0) +
         "/></Points>\n<Polys><DataArray type=\"Int64\" Name=\"connectivity\"" + off(1) +
         "/>\n<DataArray type=\"Int64\" Name=\"offsets\"" + off(2) + "/></Polys>\n</Piece>\n</PolyData>\n" +
         "<AppendedData encoding=\"" + (text ? "base64" : "raw") + "\">\n_" + appended + "\n</AppendedData>\n</VTKFile>\n";
}

std::string vtp_problem(const VtpCase& c) {
  std::istringstream in(vtp_of(c));
  try {
    read_mesh(in, trusmesh::io::MeshFormat::VTP, "case.vtp");
  } catch (const FileError& e) {
    return e.problem();
  }
  return "";
}

const VtpCase::Encoding kEncodings[] = {VtpCase::Ascii, VtpCase::Base64, VtpCase::Base64Zlib,
                                        VtpCase::Raw,   VtpCase::RawZlib, VtpCase::Base64Appended};

TEST_F(MeshIoTest, VtpGuardAcceptsEveryEncodingVtkWrites) {
  for (VtpCase::Encoding e : kEncodings)
    for (bool uint64 : {false, true})
      for (bool big : {false, true}) {
        VtpCase c;
        c.encoding = e;
        c.uint64 = uint64;
        c.big_endian = big;
        SCOPED_TRACE(std::to_string(e) + (uint64 ? " UInt64" : " UInt32") + (big ? " BigEndian" : " LittleEndian"));
        EXPECT_EQ(vtp_problem(c), "");
        std::istringstream in(vtp_of(c));
        const TriMesh t = read_mesh(in, trusmesh::io::MeshFormat::VTP);
        EXPECT_EQ(t.V.rows(), 4);
        EXPECT_EQ(t.F.rows(), 4);
        EXPECT_EQ(t.V(3, 2), 10.0);
        // SPACE is read where trusmesh and Slicer write it: ASCII or raw appended, uncompressed.
        std::istringstream again(vtp_of(c));
        const auto space = trusmesh::io::read_mesh_space(again, trusmesh::io::MeshFormat::VTP);
        if (e == VtpCase::Ascii || e == VtpCase::Raw)
          EXPECT_EQ(space, trusmesh::io::Space::LPS);
        else
          EXPECT_EQ(space, std::nullopt);
      }
}

TEST_F(MeshIoTest, VtpGuardRefusesBadCellOffsetsInEveryEncoding) {
  // The former open finding's shape (a last offset VTK would size the
  // connectivity from), offsets running backwards, and too few of them.
  const std::vector<std::vector<std::int64_t>> bad = {
      {3, 6, 9, (std::int64_t{1} << 62) - 2}, {3, 6, 9, 13}, {3, 9, 6, 12}, {-3, 6, 9, 12}};
  for (VtpCase::Encoding e : kEncodings)
    for (const auto& offsets : bad) {
      VtpCase c;
      c.encoding = e;
      c.offsets = offsets;
      SCOPED_TRACE(std::to_string(e) + " last offset " + std::to_string(offsets.back()));
      EXPECT_NE(vtp_problem(c).find("damaged VTP file: Polys: cell offset"), std::string::npos) << vtp_problem(c);
    }
  // NumberOfPolys says 4, the offsets array holds 3.
  VtpCase c;
  c.offsets = {3, 6, 9};
  std::string bytes = vtp_of(c);
  const size_t at = bytes.find("NumberOfPolys=\"3\"");
  ASSERT_NE(at, std::string::npos);
  bytes[at + 15] = '4';
  std::istringstream in(bytes);
  try {
    read_mesh(in, trusmesh::io::MeshFormat::VTP, "short.vtp");
    ADD_FAILURE() << "accepted";
  } catch (const FileError& err) {
    EXPECT_NE(err.problem().find("array 'offsets' holds fewer than 4 values"), std::string::npos) << err.problem();
  }
}

TEST_F(MeshIoTest, VtpGuardRefusesStringArraysShorterThanTheirTupleCount) {
  for (VtpCase::Encoding e : kEncodings) {
    VtpCase c;
    c.encoding = e;
    c.space_tuples = 2;  // one string in the data
    SCOPED_TRACE(std::to_string(e));
    const std::string problem = vtp_problem(c);
    EXPECT_NE(problem.find("array 'SPACE' holds 1"), std::string::npos) << problem;
    EXPECT_NE(problem.find("the file says 2"), std::string::npos) << problem;
  }
}

TEST_F(MeshIoTest, VtpGuardRefusesDamagedBlocks) {
  VtpCase c;
  const std::string good = vtp_of(c);
  const size_t base = good.find('_', good.find("<AppendedData")) + 1;
  // The points block claims 2^32 - 1 bytes.
  std::string big = good;
  big.replace(base, 4, std::string(4, '\xff'));
  // An offset beyond the end of the file.
  std::string far = good;
  const size_t off = far.find("offset=\"", far.find("Name=\"offsets\""));
  far.replace(off, 9, "offset=\"9");
  // Not base64 in an inline binary array.
  VtpCase b;
  b.encoding = VtpCase::Base64;
  std::string junk = vtp_of(b);
  const size_t da = junk.find("format=\"binary\">", junk.find("<Points>")) + 16;
  junk.replace(da, 8, "!!!!!!!!");
  const std::pair<std::string, std::string> cases[] = {
      {big, "claims more data than the file holds"},
      {far, "an array's offset lies beyond the end of the file"},
      {junk, "is truncated (its base64 data ends early or is not base64)"},
      {good.substr(0, base + 40), "an array's offset lies beyond the end of the file"},  // cut: SPACE's block is gone
      {good.substr(0, good.rfind("LPS") + 1), "array 'SPACE' claims more data than the file holds"},
      {"<VTKFile type=\"PolyData\"><PolyData><Piece", "damaged VTP file: the XML does not parse"},
      {"<html><body>hello</body></html>", "not a VTK XML file (no <VTKFile> element)"},
  };
  for (const auto& [bytes, want] : cases) {
    std::istringstream in(bytes);
    try {
      read_mesh(in, trusmesh::io::MeshFormat::VTP, "bad.vtp");
      ADD_FAILURE() << want << ": accepted";
    } catch (const FileError& e) {
      EXPECT_NE(e.problem().find(want), std::string::npos) << e.problem();
    }
  }
}

}  // namespace

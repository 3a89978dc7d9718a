// 3D Slicer interoperability on the command line: contours drawn in Slicer
// (a Markups file as Slicer 5 writes it, curves in LPS and in RAS, open and
// closed) -> `trusmesh convert` -> session -> markups again: the same
// coordinates; `trusmesh fit` of the markups = of the session; a mesh
// exported with --ras has x and y negated and says SPACE=RAS the way Slicer
// reads it (vtkMRMLModelStorageNode: the STL header, the OBJ comment, PLY
// comments, the VTP field-data array "SPACE").
#include "core/session/session.h"
#include "io/markups_json.h"
#include "io/mesh_io.h"
#include "io/session_json.h"
#include "support/cli_run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using trusmesh::testing::slurp;

/// One contour as drawn: world LPS points, open or closed, and the system
/// the Slicer file stores it in.
struct Drawn {
  std::vector<Eigen::Vector3d> lps;
  bool closed;
  bool ras;
};

/// Partial and full loops cut from an ellipsoid (semi-axes 22, 17, 14 mm,
/// centre (8, -35, 42) mm LPS, like a gland in a TRUS volume): z = const
/// loops (closed, LPS) and x = const arcs (open, RAS), with "ugly" decimals.
std::vector<Drawn> drawn_contours() {
  std::vector<Drawn> out;
  const Eigen::Vector3d c(8.123456789, -35.987654321, 42.5), r(22, 17, 14);
  for (double z : {-9.0, -4.5, 0.0, 4.5, 9.0}) {
    Drawn d{{}, true, false};
    const double s = std::sqrt(1 - (z / r.z()) * (z / r.z()));
    for (int i = 0; i < 40; ++i) {
      const double a = 2 * M_PI * i / 40 + 0.1;
      d.lps.push_back(c + Eigen::Vector3d(r.x() * s * std::cos(a), r.y() * s * std::sin(a), z));
    }
    out.push_back(d);
  }
  for (double x : {-14.0, 0.0, 14.0}) {
    Drawn d{{}, false, true};
    const double s = std::sqrt(1 - (x / r.x()) * (x / r.x()));
    for (int i = 0; i < 25; ++i) {  // 60 % of the loop: a partial contour
      const double a = 2 * M_PI * 0.6 * i / 24 - 1.0;
      d.lps.push_back(c + Eigen::Vector3d(x, r.y() * s * std::cos(a), r.z() * s * std::sin(a)));
    }
    out.push_back(d);
  }
  return out;
}

/// A markups file as Slicer 5 writes one (vtkMRMLMarkupsJsonStorageNode:
/// every control point with id, label, description, associatedNodeID,
/// orientation, selected, locked, visibility, positionStatus; measurements;
/// display), one markup per contour, and one control point whose position is
/// undefined (Slicer writes "position": "" for it; it must be skipped).
std::string slicer_markups(const std::vector<Drawn>& contours) {
  json markups = json::array();
  int n = 0;
  for (const Drawn& d : contours) {
    json cps = json::array();
    for (size_t i = 0; i < d.lps.size(); ++i) {
      const Eigen::Vector3d& p = d.lps[i];
      const double sx = d.ras ? -1 : 1;
      cps.push_back({{"id", std::to_string(i + 1)},
                     {"label", (d.closed ? "CC-" : "OC-") + std::to_string(i + 1)},
                     {"description", ""},
                     {"associatedNodeID", "vtkMRMLScalarVolumeNode1"},
                     {"position", {sx * p.x(), sx * p.y(), p.z()}},
                     {"orientation", d.ras ? json::array({1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0})
                                           : json::array({-1.0, -0.0, -0.0, -0.0, -1.0, -0.0, 0.0, 0.0, 1.0})},
                     {"selected", true},
                     {"locked", false},
                     {"visibility", true},
                     {"positionStatus", "defined"}});
    }
    if (n == 0)  // a point being placed when the file was saved
      cps.push_back({{"id", "99"}, {"label", "CC-99"}, {"description", ""}, {"associatedNodeID", ""},
                     {"position", ""}, {"orientation", {-1.0, -0.0, -0.0, -0.0, -1.0, -0.0, 0.0, 0.0, 1.0}},
                     {"selected", true}, {"locked", false}, {"visibility", true}, {"positionStatus", "undefined"}});
    markups.push_back(
        {{"type", d.closed ? "ClosedCurve" : "Curve"},
         {"coordinateSystem", d.ras ? "RAS" : "LPS"},
         {"coordinateUnits", "mm"},
         {"locked", false},
         {"fixedNumberOfControlPoints", false},
         {"labelFormat", "%N-%d"},
         {"lastUsedControlPointNumber", d.lps.size()},
         {"controlPoints", cps},
         {"measurements", {{{"name", "length"}, {"enabled", true}, {"value", 98.7}, {"units", "mm"}, {"printFormat", "%-#4.4g%s"}}}},
         {"display", {{"visibility", true}, {"opacity", 1.0}, {"color", {0.4, 1.0, 1.0}}, {"selectedColor", {1.0, 0.5, 0.5}},
                      {"glyphType", "Sphere3D"}, {"glyphScale", 1.0}, {"lineThickness", 0.2}, {"snapMode", "toVisibleSurface"}}}});
    ++n;
  }
  json root = {{"@schema",
                "https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/Resources/Schema/"
                "markups-schema-v1.0.3.json#"},
               {"markups", markups}};
  return root.dump(4);
}

class SlicerInterop : public trusmesh::testing::CliTest {
 protected:
  /// Runs `trusmesh ARGS...`; returns the exit code (stderr shown on failure).
  int run(const std::vector<std::string>& args) {
    last = run_args(args);
    if (last.code != 0) ADD_FAILURE() << "trusmesh " << ::testing::PrintToString(args) << "\n" << last.err;
    return last.code;
  }
  trusmesh::testing::CliResult last;  ///< of the last run
};

void expect_near_points(const std::vector<Eigen::Vector3d>& got, const std::vector<Eigen::Vector3d>& want,
                        const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t i = 0; i < got.size(); ++i)
    EXPECT_LT((got[i] - want[i]).cwiseAbs().maxCoeff(), 1e-9) << what << " point " << i;
}

}  // namespace

TEST_F(SlicerInterop, MarkupsToSessionToMarkupsKeepsCoordinates) {
  const std::vector<Drawn> drawn = drawn_contours();
  std::ofstream(path("slicer.mrk.json")) << slicer_markups(drawn);
  ASSERT_EQ(run({"convert", path("slicer.mrk.json"), path("session.json")}), 0);

  // The session holds world LPS whatever the curve's system was.
  const trusmesh::Session s = trusmesh::io::read_session(path("session.json"));
  ASSERT_EQ(s.contours.size(), drawn.size());
  for (size_t k = 0; k < drawn.size(); ++k) {
    EXPECT_EQ(s.contours[k].closed, drawn[k].closed) << k;
    expect_near_points(s.contours[k].points, drawn[k].lps, "session contour " + std::to_string(k));
  }

  // Back to markups, in LPS and in RAS: positions as Slicer will read them.
  ASSERT_EQ(run({"convert", path("session.json"), path("back-lps.mrk.json")}), 0);
  ASSERT_EQ(run({"convert", path("session.json"), path("back-ras.mrk.json"), "--ras"}), 0);
  for (const bool ras : {false, true}) {
    const json back = json::parse(slurp(path(ras ? "back-ras.mrk.json" : "back-lps.mrk.json")));
    ASSERT_EQ(back.at("markups").size(), drawn.size());
    EXPECT_NE(back.at("@schema").get<std::string>().find("markups-schema-v1."), std::string::npos);
    for (size_t k = 0; k < drawn.size(); ++k) {
      const json& m = back["markups"][k];
      EXPECT_EQ(m.at("type"), drawn[k].closed ? "ClosedCurve" : "Curve");
      EXPECT_EQ(m.at("coordinateSystem"), ras ? "RAS" : "LPS");
      std::vector<Eigen::Vector3d> pts;
      for (const json& cp : m.at("controlPoints")) {
        EXPECT_EQ(cp.at("positionStatus"), "defined");
        const json& p = cp.at("position");
        const double s = ras ? -1 : 1;
        pts.emplace_back(s * p[0].get<double>(), s * p[1].get<double>(), p[2].get<double>());
      }
      expect_near_points(pts, drawn[k].lps, std::string(ras ? "RAS" : "LPS") + " markup " + std::to_string(k));
    }
  }
  // And once more through trusmesh's reader: identical sessions.
  const trusmesh::Session again = trusmesh::io::read_markups(path("back-ras.mrk.json"));
  ASSERT_EQ(again.contours.size(), s.contours.size());
  for (size_t k = 0; k < s.contours.size(); ++k) {
    EXPECT_EQ(again.contours[k].id, s.contours[k].id);
    expect_near_points(again.contours[k].points, s.contours[k].points, "re-read contour " + std::to_string(k));
  }
}

TEST_F(SlicerInterop, FitOfTheMarkupsEqualsFitOfTheSession) {
  std::ofstream(path("slicer.mrk.json")) << slicer_markups(drawn_contours());
  ASSERT_EQ(run({"convert", path("slicer.mrk.json"), path("session.json")}), 0);
  ASSERT_EQ(run({"fit", path("slicer.mrk.json"), "-o", path("from-markups.obj"), "--levels", "0"}), 0);
  ASSERT_EQ(run({"fit", path("session.json"), "-o", path("from-session.obj"), "--levels", "0"}), 0);
  const vspring::TriMesh a = trusmesh::io::read_mesh(path("from-markups.obj"));
  const vspring::TriMesh b = trusmesh::io::read_mesh(path("from-session.obj"));
  ASSERT_EQ(a.V.rows(), b.V.rows());
  ASSERT_EQ(a.F, b.F);
  EXPECT_LT((a.V - b.V).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(a.F.rows(), 100);
}

TEST_F(SlicerInterop, MeshExportedInRasIsFlippedAndSaysSo) {
  std::ofstream(path("slicer.mrk.json")) << slicer_markups(drawn_contours());
  ASSERT_EQ(run({"fit", path("slicer.mrk.json"), "-o", path("lps.obj"), "--levels", "0"}), 0);
  ASSERT_EQ(run({"fit", path("slicer.mrk.json"), "-o", path("lps.stl"), "--levels", "0"}), 0);
  // fit writes LPS and says so (Slicer's default for files, stated anyway).
  EXPECT_EQ(trusmesh::io::read_mesh_space(path("lps.obj")), trusmesh::io::Space::LPS);
  EXPECT_NE(slurp(path("lps.stl")).substr(0, 80).find("SPACE=LPS"), std::string::npos);
  const vspring::TriMesh lps = trusmesh::io::read_mesh(path("lps.obj"));

  for (const char* ext : {".obj", ".ply", ".vtp", ".stl"}) {
    const std::string out = path(std::string("ras") + ext);
    ASSERT_EQ(run({"convert", path("lps.obj"), out, "--ras"}), 0) << ext;
    const std::string bytes = slurp(out);
    // Stated where vtkMRMLModelStorageNode looks for it.
    if (std::string(ext) == ".stl") {
      EXPECT_NE(bytes.substr(0, 80).find("SPACE=RAS"), std::string::npos) << "binary STL header: " << bytes.substr(0, 80);
    } else if (std::string(ext) == ".obj") {
      EXPECT_EQ(bytes.rfind("# ", 0), 0u);
      EXPECT_NE(bytes.substr(0, bytes.find("\nv ")).find("SPACE=RAS"), std::string::npos);
    } else if (std::string(ext) == ".ply") {
      const std::string header = bytes.substr(0, bytes.find("end_header"));
      EXPECT_NE(header.find("comment "), std::string::npos);
      EXPECT_NE(header.find("SPACE=RAS"), std::string::npos);
    } else {
      EXPECT_NE(bytes.find("Name=\"SPACE\""), std::string::npos);
    }
    EXPECT_EQ(trusmesh::io::read_mesh_space(out), trusmesh::io::Space::RAS) << ext;

    const vspring::TriMesh ras = trusmesh::io::read_mesh(out);
    ASSERT_EQ(ras.F.rows(), lps.F.rows()) << ext;
    const double tol = std::string(ext) == ".stl" ? 1e-4 : 0.0;  // STL stores float32
    double worst = 0;
    for (Eigen::Index f = 0; f < lps.F.rows(); ++f)
      for (int c = 0; c < 3; ++c) {
        const Eigen::RowVector3d p = lps.V.row(lps.F(f, c)), q = ras.V.row(ras.F(f, c));
        worst = std::max({worst, std::abs(q.x() + p.x()), std::abs(q.y() + p.y()), std::abs(q.z() - p.z())});
      }
    EXPECT_LE(worst, tol) << ext << ": RAS = LPS with x and y negated";

    // And back: a file that says RAS is converted to LPS on reading.
    const std::string again = path(std::string("again") + ext);
    ASSERT_EQ(run({"convert", out, again}), 0);
    EXPECT_EQ(trusmesh::io::read_mesh_space(again), trusmesh::io::Space::LPS);
    const vspring::TriMesh back = trusmesh::io::read_mesh(again);
    ASSERT_EQ(back.F.rows(), lps.F.rows());
    double drift = 0;
    for (Eigen::Index f = 0; f < lps.F.rows(); ++f)
      for (int c = 0; c < 3; ++c)
        drift = std::max(drift, (back.V.row(back.F(f, c)) - lps.V.row(lps.F(f, c))).cwiseAbs().maxCoeff());
    EXPECT_LE(drift, tol) << ext;
  }
}

TEST_F(SlicerInterop, ContourUncertaintySurvivesMarkups) {
  // A contour's own uncertainty_mm (issue 10) is kept in the markup's
  // "trusmesh" member; `convert` warns that the session's default is not.
  trusmesh::Session s;
  s.uncertainty_mm = 0.8;
  int id = 3;
  for (const Drawn& d : drawn_contours()) {
    trusmesh::Contour c;
    c.id = id++;
    c.closed = d.closed;
    c.points = d.lps;
    s.contours.push_back(c);
  }
  s.contours[0].uncertainty_mm = 0.0;
  s.contours[2].uncertainty_mm = 1.25;
  trusmesh::io::write_session(path("session.json"), s);
  ASSERT_EQ(run({"convert", path("session.json"), path("out.mrk.json"), "--ras"}), 0);
  EXPECT_NE(last.err.find("default uncertainty"), std::string::npos) << last.err;
  const json m = json::parse(slurp(path("out.mrk.json")));
  EXPECT_EQ(m["markups"][2]["trusmesh"]["uncertainty_mm"], 1.25);
  EXPECT_FALSE(m["markups"][1]["trusmesh"].contains("uncertainty_mm"));

  const trusmesh::Session back = trusmesh::io::read_markups(path("out.mrk.json"));
  ASSERT_EQ(back.contours.size(), s.contours.size());
  for (size_t k = 0; k < s.contours.size(); ++k) EXPECT_EQ(back.contours[k].uncertainty_mm, s.contours[k].uncertainty_mm) << k;
  EXPECT_FALSE(back.uncertainty_mm);

  std::string bad = slurp(path("out.mrk.json"));
  const std::string key = "\"uncertainty_mm\": 1.25";
  ASSERT_NE(bad.find(key), std::string::npos);
  bad.replace(bad.find(key), key.size(), "\"uncertainty_mm\": -1");
  try {
    trusmesh::io::parse_markups(bad, "bad.mrk.json");
    ADD_FAILURE() << "no error";
  } catch (const trusmesh::io::FileError& e) {
    EXPECT_EQ(std::string(e.what()), "bad.mrk.json: markups[2].trusmesh.uncertainty_mm: must be >= 0, got -1");
  }
}

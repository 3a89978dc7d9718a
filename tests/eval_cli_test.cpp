// `trusmesh eval TRUTH MESH --json`: a mesh against itself scores zero;
// against a concentric sphere 1 mm larger the mean, median and Hausdorff
// distance are that 1 mm and Dice is the analytic 2 r^3 / (r^3 + R^3); and
// the distances agree with VTK's own vtkHausdorffDistancePointSetFilter
// (point-to-cell) on meshes whose distance field is not constant.
#include "support/cli_run.h"

#include "io/mesh_io.h"
#include "test_meshes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkHausdorffDistancePointSetFilter.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <Eigen/Geometry>

#include <cmath>
#include <string>
#include <vector>

using namespace trusmesh;
using trusmesh::testing::CliResult;
using trusmesh::testing::expect_bad_input;
using trusmesh::testing::sh_quote;

namespace {

class EvalCli : public trusmesh::testing::CliTest {
 protected:
  std::string save(const std::string& name, const vspring::TriMesh& m) const {
    io::write_mesh(path(name), m);
    return path(name);
  }
  nlohmann::json eval(const std::string& truth, const std::string& mesh) const {
    const CliResult r = run("eval --json " + sh_quote(truth) + " " + sh_quote(mesh));
    EXPECT_EQ(r.code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  }
};

vspring::TriMesh sphere(double radius, const Eigen::RowVector3d& center = Eigen::RowVector3d(3, -7, 40),
                        const Eigen::RowVector3d& scale = Eigen::RowVector3d::Ones(), int n = 40) {
  return trusmesh::testing::split02(trusmesh::testing::cube_sphere(n, radius, center, scale));
}

vtkSmartPointer<vtkPolyData> to_vtk(const vspring::TriMesh& m) {
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) pts->InsertNextPoint(m.V(i, 0), m.V(i, 1), m.V(i, 2));
  vtkNew<vtkCellArray> polys;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const vtkIdType ids[3] = {m.F(f, 0), m.F(f, 1), m.F(f, 2)};
    polys->InsertNextCell(3, ids);
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(pts);
  pd->SetPolys(polys);
  return pd;
}

/// Vertex weights: a third of the area of each incident triangle (so that a
/// weighted mean of per-vertex values approximates the surface mean).
std::vector<double> vertex_areas(const vspring::TriMesh& m) {
  std::vector<double> w(static_cast<size_t>(m.V.rows()), 0.0);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    const double area = 0.5 * (b - a).cross(c - a).norm();
    for (int k = 0; k < 3; ++k) w[static_cast<size_t>(m.F(f, k))] += area / 3;
  }
  return w;
}

struct VtkDistances {
  double hausdorff = 0, a_to_b_max = 0, b_to_a_max = 0, a_to_b_mean = 0, b_to_a_mean = 0;
};

/// VTK's Hausdorff filter, point-to-cell: per-vertex distances of each mesh
/// to the other; means weighted by vertex area.
VtkDistances vtk_distances(const vspring::TriMesh& a, const vspring::TriMesh& b) {
  vtkNew<vtkHausdorffDistancePointSetFilter> f;
  f->SetInputData(0, to_vtk(a));
  f->SetInputData(1, to_vtk(b));
  f->SetTargetDistanceMethodToPointToCell();
  f->Update();
  VtkDistances d;
  d.hausdorff = f->GetHausdorffDistance();
  d.a_to_b_max = f->GetRelativeDistance()[0];
  d.b_to_a_max = f->GetRelativeDistance()[1];
  auto weighted_mean = [](vtkPointSet* out, const vspring::TriMesh& m) {
    vtkDataArray* dist = out->GetPointData()->GetArray("Distance");
    if (!dist) dist = out->GetPointData()->GetArray(0);
    EXPECT_NE(dist, nullptr);
    if (!dist) return std::nan("");
    const std::vector<double> w = vertex_areas(m);
    double s = 0, ws = 0;
    for (vtkIdType i = 0; i < dist->GetNumberOfTuples(); ++i) {
      s += w[static_cast<size_t>(i)] * dist->GetTuple1(i);
      ws += w[static_cast<size_t>(i)];
    }
    return s / ws;
  };
  d.a_to_b_mean = weighted_mean(vtkPointSet::SafeDownCast(f->GetOutputDataObject(0)), a);
  d.b_to_a_mean = weighted_mean(vtkPointSet::SafeDownCast(f->GetOutputDataObject(1)), b);
  return d;
}

}  // namespace

TEST_F(EvalCli, MeshAgainstItselfIsZero) {
  const std::string truth = trusmesh::testing::repo_file("data/synthetic/phantom/truth.stl");
  const nlohmann::json j = eval(truth, truth);
  for (const char* k : {"mean_mm", "p25_mm", "p50_mm", "p75_mm", "p95_mm", "hausdorff_mm"}) EXPECT_LE(j[k].get<double>(), 1e-9) << k;
  EXPECT_LE(j["truth_to_mesh"]["hausdorff_mm"].get<double>(), 1e-9);
  EXPECT_LE(j["mesh_to_truth"]["hausdorff_mm"].get<double>(), 1e-9);
  EXPECT_NEAR(j["dice"].get<double>(), 1.0, 1e-12);
  EXPECT_EQ(j["volume_truth_ml"].get<double>(), j["volume_mesh_ml"].get<double>());
  EXPECT_GT(j["volume_truth_ml"].get<double>(), 10.0);
  EXPECT_EQ(j["volume_diff_pct"].get<double>(), 0.0);
}

TEST_F(EvalCli, ConcentricSphereOneMillimetreLargerIsOneMillimetreOff) {
  const double r = 20, R = 21;
  const std::string truth = save("r20.stl", sphere(r)), mesh = save("r21.stl", sphere(R));
  const nlohmann::json j = eval(truth, mesh);
  // Faces are chords of the sphere, inside it by ~h^2 / 8R (~0.005 mm here) on both meshes.
  for (const char* k : {"mean_mm", "p25_mm", "p50_mm", "p75_mm", "p95_mm", "hausdorff_mm"})
    EXPECT_NEAR(j[k].get<double>(), R - r, 0.01) << k;
  EXPECT_NEAR(j["truth_to_mesh"]["mean_mm"].get<double>(), 1.0, 0.01);
  EXPECT_NEAR(j["mesh_to_truth"]["mean_mm"].get<double>(), 1.0, 0.01);
  const double dice = 2 * r * r * r / (r * r * r + R * R * R);  // 0.9270
  EXPECT_NEAR(j["dice"].get<double>(), dice, 0.003);
  const double v = 4.0 / 3.0 * M_PI / 1000.0;
  EXPECT_NEAR(j["volume_truth_ml"].get<double>(), v * r * r * r, 0.005 * v * r * r * r);
  EXPECT_NEAR(j["volume_mesh_ml"].get<double>(), v * R * R * R, 0.005 * v * R * R * R);
  EXPECT_NEAR(j["volume_diff_pct"].get<double>(), 100 * (R * R * R / (r * r * r) - 1), 0.3);
  // The text form says the same.
  const CliResult t = run("eval " + sh_quote(truth) + " " + sh_quote(mesh));
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("Hausdorff: 1.0"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("Dice: 0.92"), std::string::npos) << t.out;
}

TEST_F(EvalCli, TranslatedSphereHausdorffIsTheShift) {
  // Two equal spheres 1.5 mm apart: the furthest points are on the axis, 1.5 mm off.
  const Eigen::RowVector3d c(3, -7, 40), shift = 1.5 * Eigen::RowVector3d(1, 2, -2).normalized();
  const vspring::TriMesh a = sphere(18, c), b = sphere(18, c + shift);
  const nlohmann::json j = eval(save("a.stl", a), save("b.stl", b));
  EXPECT_NEAR(j["hausdorff_mm"].get<double>(), 1.5, 0.02);
  // The mean of |1.5 cos(theta)| over the sphere is 0.75 mm (to first order in shift / radius).
  EXPECT_NEAR(j["mean_mm"].get<double>(), 0.75, 0.03);
  const VtkDistances v = vtk_distances(a, b);
  EXPECT_NEAR(j["hausdorff_mm"].get<double>(), v.hausdorff, 0.02);
  EXPECT_NEAR(j["truth_to_mesh"]["mean_mm"].get<double>(), v.a_to_b_mean, 0.02);
}

TEST_F(EvalCli, AgreesWithVtkHausdorffDistancePointSetFilter) {
  // A sphere against an ellipsoid (22, 19, 20 mm) and against a bumpy
  // sphere: distances vary over the surface, 0 to ~2 mm.
  const vspring::TriMesh truth = sphere(20);
  vspring::TriMesh bumpy = sphere(20, Eigen::RowVector3d(3, -7, 40), Eigen::RowVector3d::Ones(), 48);
  for (Eigen::Index i = 0; i < bumpy.V.rows(); ++i) {
    const Eigen::RowVector3d d = bumpy.V.row(i) - Eigen::RowVector3d(3, -7, 40);
    const Eigen::RowVector3d u = d.normalized();
    bumpy.V.row(i) += u * (1.2 * std::sin(3 * u.x()) * std::cos(2 * u.y()) + 0.4 * u.z() * u.z());
  }
  const std::vector<std::pair<std::string, vspring::TriMesh>> cases = {
      {"ellipsoid", sphere(1.0, Eigen::RowVector3d(3, -7, 40), Eigen::RowVector3d(22, 19, 20))}, {"bumpy", bumpy}};
  for (const auto& [name, mesh] : cases) {
    SCOPED_TRACE(name);
    const nlohmann::json j = eval(save("truth.stl", truth), save(name + ".stl", mesh));
    const VtkDistances v = vtk_distances(truth, mesh);
    std::printf("%s: trusmesh eval hausdorff %.4f mm (truth->mesh %.4f, mesh->truth %.4f), mean %.4f / %.4f; "
                "VTK hausdorff %.4f (%.4f, %.4f), area-weighted vertex means %.4f / %.4f\n",
                name.c_str(), j["hausdorff_mm"].get<double>(), j["truth_to_mesh"]["hausdorff_mm"].get<double>(),
                j["mesh_to_truth"]["hausdorff_mm"].get<double>(), j["truth_to_mesh"]["mean_mm"].get<double>(),
                j["mesh_to_truth"]["mean_mm"].get<double>(), v.hausdorff, v.a_to_b_max, v.b_to_a_max, v.a_to_b_mean,
                v.b_to_a_mean);
    EXPECT_GT(v.hausdorff, 0.5);  // a case where there is something to measure
    // eval's maxima come from dense surface samples, VTK's from the vertices:
    // both sample the same distance field, within a few hundredths of a mm.
    EXPECT_NEAR(j["hausdorff_mm"].get<double>(), v.hausdorff, 0.03);
    EXPECT_NEAR(j["truth_to_mesh"]["hausdorff_mm"].get<double>(), v.a_to_b_max, 0.03);
    EXPECT_NEAR(j["mesh_to_truth"]["hausdorff_mm"].get<double>(), v.b_to_a_max, 0.03);
    EXPECT_NEAR(j["truth_to_mesh"]["mean_mm"].get<double>(), v.a_to_b_mean, 0.02 + 0.02 * v.a_to_b_mean);
    EXPECT_NEAR(j["mesh_to_truth"]["mean_mm"].get<double>(), v.b_to_a_mean, 0.02 + 0.02 * v.b_to_a_mean);
  }
}

TEST_F(EvalCli, DiceIsSensible) {
  // Dice falls as the shift grows; shifted by 0 it is 1, by the diameter 0.
  const Eigen::RowVector3d c(0, 0, 0);
  const std::string a = save("a.stl", sphere(10, c, Eigen::RowVector3d::Ones(), 24));
  double last = 1.0 + 1e-9;
  for (double s : {0.0, 2.0, 5.0, 10.0, 21.0}) {
    const std::string b = save("b.stl", sphere(10, c + Eigen::RowVector3d(s, 0, 0), Eigen::RowVector3d::Ones(), 24));
    const double d = eval(a, b)["dice"].get<double>();
    // Two unit spheres a distance s apart overlap in a lens of volume pi (4 + s)(2 - s)^2 / 12 (radius 1).
    const double x = s / 10, lens = x < 2 ? M_PI * (4 + x) * (2 - x) * (2 - x) / 12 : 0;
    EXPECT_NEAR(d, lens / (4.0 / 3.0 * M_PI), 0.01) << "shift " << s;
    EXPECT_LT(d, last) << "shift " << s;
    last = d;
  }
}

TEST_F(EvalCli, BadInputExitsTwoNamingTheFile) {
  const std::string truth = save("a.stl", sphere(10));
  expect_bad_input(run("eval " + sh_quote(truth) + " " + sh_quote(path("missing.stl"))), path("missing.stl"));
  expect_bad_input(run("eval --json " + sh_quote(path("missing.stl")) + " " + sh_quote(truth)), path("missing.stl"));
}

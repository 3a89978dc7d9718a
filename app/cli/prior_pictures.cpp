// app/cli/prior_pictures.cpp — see prior_pictures.h. VTK offscreen: the
// modes as shaded surfaces (vtkRenderWindow, one renderer per panel), the
// validation table as line plots (vtkXYPlotActor, one per panel: VTK's
// ChartsCore needs MPI's C target at configure time here, the annotation
// module does not), both grabbed by vtkWindowToImageFilter into a PNG.
#include "app/cli/prior_pictures.h"

#include "io/atomic_file.h"
#include "vspring/subdivision.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkDataObject.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>
#include <vtkXYPlotActor.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace trusmesh::cli {
namespace {

/// Grabs the window's pixels into `path` (PNG, atomically).
void write_png(vtkRenderWindow* window, const std::string& path) {
  window->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  io::write_atomically(path, [&](const std::string& temp) {
    vtkNew<vtkPNGWriter> png;
    png->SetFileName(temp.c_str());
    png->SetInputConnection(grab->GetOutputPort());
    png->Write();
    if (png->GetErrorCode() != 0 || !std::filesystem::exists(temp) || std::filesystem::file_size(temp) == 0)
      throw io::FileError(path, "cannot write the PNG");
  });
}

/// A triangle mesh (model frame, mm) with one scalar per vertex.
vtkNew<vtkPolyData> to_polydata(const vspring::TriMesh& m, const Eigen::VectorXd& scalar) {
  vtkNew<vtkPolyData> pd;
  vtkNew<vtkPoints> pts;
  pts->SetNumberOfPoints(m.V.rows());
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) pts->SetPoint(i, m.V(i, 0), m.V(i, 1), m.V(i, 2));
  vtkNew<vtkCellArray> tris;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const vtkIdType ids[3] = {m.F(f, 0), m.F(f, 1), m.F(f, 2)};
    tris->InsertNextCell(3, ids);
  }
  pd->SetPoints(pts);
  pd->SetPolys(tris);
  vtkNew<vtkDoubleArray> s;
  s->SetName("displacement_mm");
  s->SetNumberOfValues(scalar.size());
  for (Eigen::Index i = 0; i < scalar.size(); ++i) s->SetValue(i, scalar(i));
  pd->GetPointData()->SetScalars(s);
  return pd;
}

/// Blue (inward) - white - red (outward), symmetric about 0.
vtkNew<vtkLookupTable> diverging(double range_mm) {
  vtkNew<vtkLookupTable> lut;
  lut->SetNumberOfTableValues(64);
  lut->SetRange(-range_mm, range_mm);
  for (int k = 0; k < 64; ++k) {
    const double t = k / 63.0 * 2 - 1;  // -1 .. 1
    const double a = std::abs(t);
    if (t < 0) lut->SetTableValue(k, 1 - 0.8 * a, 1 - 0.6 * a, 1.0, 1.0);
    else lut->SetTableValue(k, 1.0, 1 - 0.7 * a, 1 - 0.8 * a, 1.0);
  }
  lut->Build();
  return lut;
}

void add_text(vtkRenderer* ren, const std::string& text, double x, double y, int size, bool centred) {
  vtkNew<vtkTextActor> t;
  t->SetInput(text.c_str());
  t->GetTextProperty()->SetColor(0.1, 0.1, 0.1);
  t->GetTextProperty()->SetFontSize(size);
  t->GetTextProperty()->SetJustification(centred ? VTK_TEXT_CENTERED : VTK_TEXT_LEFT);
  t->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  t->GetPositionCoordinate()->SetValue(x, y);
  ren->AddActor2D(t);
}

}  // namespace

std::vector<std::string> render_mode_pictures(const vspring::ShapeModel& model, int modes, const std::string& dir) {
  if (modes < 1) throw std::invalid_argument("at least 1 mode to render");
  if (!std::filesystem::is_directory(dir)) throw io::FileError(dir, "not a folder");
  model.validate();
  const int k_max = std::min(modes, model.mode_count());
  const double total = model.variances.sum() + model.residual_variance * 3 * model.vertices();
  // Smooth surfaces: two Catmull-Clark steps of the model's quads (the fit's
  // own refinement), the same connectivity for every shape.
  const auto smooth = [&](const vspring::Points& base) {
    vspring::QuadMesh q{base, model.F};
    for (int s = 0; s < 2; ++s) q = vspring::catmull_clark(q);
    return q;
  };
  const vspring::QuadMesh mean = smooth(model.mean);
  const vspring::Points mean_normals = vspring::vertex_normals(mean);
  const Eigen::RowVector3d centre = mean.V.colwise().mean();
  // One scale for every panel: the largest half-extent of any shape shown.
  std::vector<std::array<vspring::QuadMesh, 3>> shapes;
  double half = 0;
  for (int k = 0; k < k_max; ++k) {
    std::array<vspring::QuadMesh, 3> row;
    for (int c = 0; c < 3; ++c) {
      Eigen::VectorXd b = Eigen::VectorXd::Zero(model.mode_count());
      b(k) = (c - 1) * 2.0 * std::sqrt(model.variances(k));
      row[static_cast<size_t>(c)] = smooth(model.shape(b));
      const vspring::Points rel = row[static_cast<size_t>(c)].V.rowwise() - centre;
      half = std::max(half, rel.cwiseAbs().maxCoeff());
    }
    shapes.push_back(row);
  }
  std::vector<std::string> written;
  constexpr int kPanel = 300, kBar = 110, kTitle = 40;
  for (int k = 0; k < k_max; ++k) {
    // Displacement from the mean along its outward normal, per vertex.
    std::array<Eigen::VectorXd, 3> disp;
    double range = 0;
    for (int c = 0; c < 3; ++c) {
      disp[static_cast<size_t>(c)] = (shapes[static_cast<size_t>(k)][static_cast<size_t>(c)].V - mean.V).cwiseProduct(mean_normals).rowwise().sum();
      range = std::max(range, disp[static_cast<size_t>(c)].cwiseAbs().maxCoeff());
    }
    range = std::max(range, 0.1);
    vtkNew<vtkLookupTable> lut = diverging(range);
    vtkNew<vtkRenderWindow> win;
    win->SetOffScreenRendering(1);
    win->SetMultiSamples(8);
    const int width = 3 * kPanel + kBar, height = 2 * kPanel + kTitle;
    win->SetSize(width, height);
    const double top = 1.0 - static_cast<double>(kTitle) / height, pw = static_cast<double>(kPanel) / width;
    // Title strip.
    vtkNew<vtkRenderer> title;
    title->SetViewport(0, top, 1, 1);
    title->SetBackground(1, 1, 1);
    char head[200];
    // The coefficient's SD spreads over all 3V coordinates: per vertex, 1 SD
    // moves the surface by sqrt(variance / V) mm (RMS).
    std::snprintf(head, sizeof head, "mode %d: %.1f %% of the variance; 1 SD = %.2f mm RMS per vertex, at most %.1f mm at 2 SD",
                  k + 1, 100 * model.variances(k) / total, std::sqrt(model.variances(k) / model.vertices()), range);
    add_text(title, head, 0.5 * 3 * pw, 0.3, 16, true);
    win->AddRenderer(title);
    const char* const column_names[3] = {"-2 SD", "mean", "+2 SD"};
    for (int row = 0; row < 2; ++row) {
      for (int c = 0; c < 3; ++c) {
        vtkNew<vtkRenderer> ren;
        const double y0 = top * (1 - (row + 1) * 0.5), y1 = top * (1 - row * 0.5);
        ren->SetViewport(c * pw, y0, (c + 1) * pw, y1);
        ren->SetBackground(1, 1, 1);
        vtkNew<vtkPolyData> pd =
            to_polydata(vspring::triangulate(shapes[static_cast<size_t>(k)][static_cast<size_t>(c)]), disp[static_cast<size_t>(c)]);
        vtkNew<vtkPolyDataNormals> normals;
        normals->SetInputData(pd);
        normals->SplittingOff();
        vtkNew<vtkPolyDataMapper> mapper;
        mapper->SetInputConnection(normals->GetOutputPort());
        mapper->SetLookupTable(lut);
        mapper->SetScalarRange(-range, range);
        mapper->SetScalarVisibility(c != 1);
        vtkNew<vtkActor> actor;
        actor->SetMapper(mapper);
        actor->GetProperty()->SetColor(0.85, 0.85, 0.85);
        actor->GetProperty()->SetSpecular(0.2);
        ren->AddActor(actor);
        vtkCamera* cam = ren->GetActiveCamera();
        cam->SetFocalPoint(centre(0), centre(1), centre(2));
        // LPS: anterior is -y, the patient's left +x, superior +z.
        if (row == 0) cam->SetPosition(centre(0), centre(1) - 10 * half, centre(2));
        else cam->SetPosition(centre(0) + 10 * half, centre(1), centre(2));
        cam->SetViewUp(0, 0, 1);
        cam->ParallelProjectionOn();
        cam->SetParallelScale(1.15 * half);
        ren->ResetCameraClippingRange();
        if (row == 0) add_text(ren, column_names[c], 0.5, 0.9, 16, true);
        if (c == 0) add_text(ren, row == 0 ? "anterior view" : "from the left", 0.03, 0.03, 13, false);
        win->AddRenderer(ren);
      }
    }
    vtkNew<vtkRenderer> side;
    side->SetViewport(3 * pw, 0, 1, top);
    side->SetBackground(1, 1, 1);
    vtkNew<vtkScalarBarActor> bar;
    bar->SetLookupTable(lut);
    bar->SetTitle("mm out\n");
    bar->SetNumberOfLabels(5);
    bar->SetLabelFormat("%+.1f");
    bar->GetTitleTextProperty()->SetColor(0.1, 0.1, 0.1);
    bar->GetLabelTextProperty()->SetColor(0.1, 0.1, 0.1);
    bar->GetTitleTextProperty()->SetFontSize(14);
    bar->GetLabelTextProperty()->SetFontSize(12);
    bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    bar->GetPositionCoordinate()->SetValue(0.1, 0.1);
    bar->SetWidth(0.8);
    bar->SetHeight(0.8);
    side->AddActor2D(bar);
    win->AddRenderer(side);
    const std::string path = (std::filesystem::path(dir) / ("mode" + std::to_string(k + 1) + ".png")).string();
    write_png(win, path);
    written.push_back(path);
  }
  return written;
}

// -------------------------------------------------------------------- plot

namespace {

struct Series {
  std::map<int, std::array<double, 3>> sum;  // count -> mean, hausdorff, dice sums
  std::map<int, int> n;
};

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string cell;
  while (std::getline(s, cell, ',')) out.push_back(cell);
  return out;
}

}  // namespace

void plot_validation(const std::string& csv_path, const std::string& png_path) {
  std::ifstream in(csv_path);
  if (!in) throw io::FileError(csv_path, "cannot open");
  std::string line;
  if (!std::getline(in, line)) throw io::FileError(csv_path, "empty file");
  const std::vector<std::string> head = split_csv(line);
  const auto column = [&](const std::string& name) {
    const auto it = std::find(head.begin(), head.end(), name);
    if (it == head.end()) throw io::FileError(csv_path, "no column '" + name + "' (not a `trusmesh prior validate` table)");
    return static_cast<size_t>(it - head.begin());
  };
  const size_t c_scheme = column("scheme"), c_count = column("count"), c_method = column("method"), c_status = column("status"),
               c_mean = column("mean_mm"), c_h = column("hausdorff_mm"), c_dice = column("dice");
  std::map<std::pair<std::string, int>, Series> series;  // (method, scheme)
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> f = split_csv(line);
    if (f.size() < head.size()) throw io::FileError(csv_path, "a row has fewer cells than the header: " + line);
    if (f[c_status] != "ok") continue;
    try {
      const int scheme = std::stoi(f[c_scheme]), count = std::stoi(f[c_count]);
      const std::array<double, 3> v = {std::stod(f[c_mean]), std::stod(f[c_h]), std::stod(f[c_dice])};
      if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) continue;
      Series& s = series[{f[c_method], scheme}];
      auto& acc = s.sum[count];
      for (int k = 0; k < 3; ++k) acc[static_cast<size_t>(k)] += v[static_cast<size_t>(k)];
      ++s.n[count];
      ++rows;
    } catch (const std::logic_error&) {
      throw io::FileError(csv_path, "not a number in row: " + line);
    }
  }
  if (rows == 0) throw io::FileError(csv_path, "no row with status ok");
  int lo = 1 << 30, hi = 0;
  for (const auto& [key, s] : series)
    for (const auto& [count, n] : s.n) {
      lo = std::min(lo, count);
      hi = std::max(hi, count);
    }
  if (lo == hi) {
    lo -= 1;
    hi += 1;
  }
  const char* const titles[3] = {"mean distance (mm)", "Hausdorff distance (mm)", "Dice"};
  const auto colour = [](const std::string& method, int scheme, double rgb[3]) {
    const double dim = scheme == 1 ? 0.55 : 1.0;  // scheme 1: a lighter shade of the method's colour
    const auto mix = [&](double r, double g, double b) {
      rgb[0] = 1 - dim * (1 - r);
      rgb[1] = 1 - dim * (1 - g);
      rgb[2] = 1 - dim * (1 - b);
    };
    if (method == "prior") mix(0.80, 0.15, 0.15);
    else if (method == "vspring") mix(0.10, 0.35, 0.80);
    else if (method == "rbf") mix(0.10, 0.60, 0.25);
    else mix(0.45, 0.45, 0.45);
  };
  const auto label = [](const std::string& method, int scheme) {
    const std::string m = method == "prior" ? "prior" : method == "vspring" ? "no prior" : method == "rbf" ? "RBF" :
                          method == "model" ? "model alone" : method;
    return method == "model" ? m : m + ", scheme " + std::to_string(scheme);
  };
  constexpr int kW = 520, kH = 480;
  vtkNew<vtkRenderWindow> win;
  win->SetOffScreenRendering(1);
  win->SetMultiSamples(8);
  win->SetSize(3 * kW, kH);
  for (int q = 0; q < 3; ++q) {
    vtkNew<vtkRenderer> ren;
    ren->SetViewport(q / 3.0, 0, (q + 1) / 3.0, 1);
    ren->SetBackground(1, 1, 1);
    vtkNew<vtkXYPlotActor> plot;
    plot->SetXValuesToValue();
    plot->SetTitle(titles[q]);
    plot->SetXTitle("contours");
    plot->SetYTitle("");
    // Ticks every 5 contours from 0 (VTK's own label adjustment picks odd steps).
    const int x_max = 5 * ((hi + 4) / 5 + (hi % 5 == 0 ? 1 : 0));
    plot->SetAdjustXLabels(0);
    plot->SetXRange(0, x_max);
    plot->SetNumberOfXLabels(x_max / 5 + 1);
    plot->SetXLabelFormat("%.0f");
    plot->SetYLabelFormat(q == 2 ? "%.3f" : "%.2f");
    plot->PlotPointsOn();
    plot->PlotLinesOn();
    plot->SetGlyphSize(0.012);
    plot->GetProperty()->SetColor(0.1, 0.1, 0.1);
    plot->GetProperty()->SetLineWidth(2);
    plot->GetProperty()->SetPointSize(6);
    for (vtkTextProperty* t : {plot->GetTitleTextProperty(), plot->GetAxisTitleTextProperty(), plot->GetAxisLabelTextProperty()}) {
      t->SetColor(0.1, 0.1, 0.1);
      t->ShadowOff();
      t->BoldOff();
      t->ItalicOff();
    }
    plot->GetTitleTextProperty()->SetFontSize(18);
    plot->GetAxisTitleTextProperty()->SetFontSize(14);
    plot->GetAxisLabelTextProperty()->SetFontSize(12);
    plot->GetPositionCoordinate()->SetValue(0.02, 0.02);
    plot->GetPosition2Coordinate()->SetValue(0.96, 0.96);
    plot->SetLegend(q == 0);
    plot->SetLegendPosition(0.5, 0.62);
    plot->SetLegendPosition2(0.45, 0.24);
    int index = 0;
    for (const auto& [key, s] : series) {
      const bool level = key.first == "model";  // one figure, drawn across the range
      vtkNew<vtkDoubleArray> x, y;
      x->SetName("contours");
      y->SetName("value");
      if (level) {
        double v = 0;
        int n = 0;
        for (const auto& [count, acc] : s.sum) {
          v += acc[static_cast<size_t>(q)];
          n += s.n.at(count);
        }
        for (double c : {static_cast<double>(lo), static_cast<double>(hi)}) {
          x->InsertNextValue(c);
          y->InsertNextValue(v / n);
        }
      } else {
        for (const auto& [count, acc] : s.sum) {
          x->InsertNextValue(count);
          y->InsertNextValue(acc[static_cast<size_t>(q)] / s.n.at(count));
        }
      }
      vtkNew<vtkFieldData> field;
      field->AddArray(x);
      field->AddArray(y);
      vtkNew<vtkDataObject> data;
      data->SetFieldData(field);
      plot->AddDataObjectInput(data);
      plot->SetDataObjectXComponent(index, 0);
      plot->SetDataObjectYComponent(index, 1);
      double rgb[3];
      colour(key.first, key.second, rgb);
      plot->SetPlotColor(index, rgb[0], rgb[1], rgb[2]);
      plot->SetPlotLabel(index, label(key.first, key.second).c_str());
      if (level) plot->SetPlotPoints(index, 0);
      ++index;
    }
    ren->AddActor2D(plot);
    win->AddRenderer(ren);
  }
  write_png(win, png_path);
}

}  // namespace trusmesh::cli

// The Python module `trusmesh` (issue 23): the same libraries as the
// command line (vspring, core, io), bound with pybind11. Nothing is
// re-implemented: a fit is vspring::fit_contours on core's to_fit_input, the
// report is io::fit_report_json (`trusmesh fit --report`), sessions and
// meshes are io's readers and writers. docs/python.md.
//
// Frames: every point is world LPS mm, as everywhere in trusmesh.
#include "app/cli/truth.h"
#include "core/study/evaluate.h"
#include "core/geometry/mesh_check.h"
#include "core/session/session.h"
#include "io/fit_report.h"
#include "io/markups_json.h"
#include "io/mesh_io.h"
#include "io/session_json.h"
#include "io/shape_model_io.h"
#include "vspring/deform.h"
#include "vspring/errors.h"
#include "vspring/validate.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;
using namespace trusmesh;

namespace {

/// nlohmann JSON -> a Python object (through the json module, so that
/// every report field keeps the CLI's name, type and order).
py::object to_python(const nlohmann::ordered_json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

/// An (N, 3) array of world mm, any layout or float type, checked: a
/// ValueError naming `what` for a wrong shape.
std::vector<Eigen::Vector3d> points_of(const py::handle& obj, const std::string& what) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (const py::error_already_set&) {
    a = {};
  }
  if (!a) throw py::value_error(what + ": expected an (N, 3) array of world LPS mm");
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error(what + ": expected an (N, 3) array of world LPS mm, got shape " +
                          py::str(py::tuple(py::cast(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim())))).cast<std::string>());
  std::vector<Eigen::Vector3d> out(static_cast<size_t>(a.shape(0)));
  auto r = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out[static_cast<size_t>(i)] = {r(i, 0), r(i, 1), r(i, 2)};
  return out;
}

py::array_t<double> array_of(const std::vector<Eigen::Vector3d>& pts) {
  py::array_t<double> a({static_cast<py::ssize_t>(pts.size()), py::ssize_t{3}});
  auto w = a.mutable_unchecked<2>();
  for (size_t i = 0; i < pts.size(); ++i)
    for (int k = 0; k < 3; ++k) w(static_cast<py::ssize_t>(i), k) = pts[i](k);
  return a;
}

template <class M>
py::array_t<typename M::Scalar> array_of_matrix(const M& m) {
  using S = typename M::Scalar;
  py::array_t<S> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto w = a.template mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index k = 0; k < m.cols(); ++k) w(i, k) = m(i, k);
  return a;
}

/// The contours of a fit: Contour objects as they are, arrays as open
/// contours with ids 1..N.
std::vector<Contour> contours_of(const py::handle& seq) {
  if (py::isinstance<py::array>(seq) || !py::isinstance<py::sequence>(seq))
    throw py::value_error("contours: expected a list of (N, 3) arrays or trusmesh.Contour objects");
  std::vector<Contour> out;
  int k = 0;
  for (const py::handle& item : seq) {
    ++k;
    if (py::isinstance<Contour>(item)) {
      out.push_back(item.cast<Contour>());
      if (out.back().id <= 0) out.back().id = k;
    } else {
      Contour c;
      c.id = k;
      c.points = points_of(item, "contour " + std::to_string(k));
      out.push_back(std::move(c));
    }
  }
  return out;
}

/// What a fit returns: the surface and the CLI's report.
struct Fit {
  py::array_t<double> vertices;
  py::array_t<int> quads, triangles;
  py::object report;
};

/// The fit of `session` with `options`, as `trusmesh fit` does it (GIL
/// released while it runs). InputError -> ValueError with the same message.
Fit run_fit(const Session& session, const vspring::FitOptions& options, const std::string& prior_name) {
  vspring::FitResult r;
  MeshCheck check;
  {
    py::gil_scoped_release release;
    try {
      r = vspring::fit_contours(to_fit_input(session), options);
    } catch (const vspring::InputError& e) {
      py::gil_scoped_acquire acquire;
      throw py::value_error(e.what());
    }
    check = check_mesh(r.mesh);
  }
  Fit f;
  f.vertices = array_of_matrix(r.mesh.V);
  f.quads = array_of_matrix(r.mesh.F);
  f.triangles = array_of_matrix(vspring::triangulate(r.mesh).F);
  f.report = to_python(io::fit_report_json(session, options, r, check, prior_name));
  return f;
}

/// The fit options: the session's (or the defaults) with the keywords given.
vspring::FitOptions options_of(vspring::FitOptions o, const py::object& resolution, const py::object& levels,
                               const py::object& prior, const py::object& prior_weight, const py::object& normal_spring,
                               const py::object& tangential_spring, const py::object& external_spring,
                               const py::object& robust, std::string& prior_name) {
  if (!resolution.is_none()) o.resolution = resolution.cast<int>();
  if (!levels.is_none()) o.levels = levels.cast<int>();
  if (!normal_spring.is_none()) o.normal_spring = normal_spring.cast<double>();
  if (!tangential_spring.is_none()) o.tangential_spring = tangential_spring.cast<double>();
  if (!external_spring.is_none()) o.external_spring = external_spring.cast<double>();
  if (!robust.is_none()) o.robust = robust.cast<bool>();
  if (!prior_weight.is_none()) o.prior_weight = prior_weight.cast<double>();
  prior_name = o.prior ? io::shipped_shape_model_label() + ", from the session" : "none";
  if (!prior.is_none()) {
    const std::string p = prior.cast<std::string>();
    if (p == "none") {
      o.prior = nullptr;
      prior_name = "none";
    } else if (p == "shipped") {
      o.prior = io::shipped_prior();
      prior_name = io::shipped_shape_model_label();
    } else {
      try {
        auto file = std::make_shared<const io::ShapeModelFile>(io::read_shape_model(p));
        o.prior = std::shared_ptr<const vspring::ShapeModel>(file, &file->model);
        prior_name = p;
      } catch (const std::exception& e) {
        throw py::value_error(e.what());
      }
    }
  }
  return o;
}

/// Reads with an io reader; its errors (they name the file) -> ValueError.
template <class Fn>
auto reading(Fn fn) {
  try {
    return fn();
  } catch (const py::error_already_set&) {
    throw;
  } catch (const std::exception& e) {
    throw py::value_error(e.what());
  }
}

vspring::TriMesh mesh_of(const py::handle& vertices, const py::handle& faces) {
  const std::vector<Eigen::Vector3d> v = points_of(vertices, "vertices");
  py::array_t<long long, py::array::c_style | py::array::forcecast> f;
  try {
    f = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(faces);
  } catch (const py::error_already_set&) {
    f = {};
  }
  if (!f || f.ndim() != 2 || f.shape(1) != 3) throw py::value_error("faces: expected an (M, 3) array of vertex indices");
  vspring::TriMesh m;
  m.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  m.F.resize(f.shape(0), 3);
  auto r = f.unchecked<2>();
  for (py::ssize_t i = 0; i < f.shape(0); ++i)
    for (int k = 0; k < 3; ++k) {
      const long long idx = r(i, k);
      if (idx < 0 || idx >= static_cast<long long>(v.size()))
        throw py::value_error("faces: row " + std::to_string(i) + " names vertex " + std::to_string(idx) + ", there are " +
                              std::to_string(v.size()));
      m.F(i, k) = static_cast<int>(idx);
    }
  return m;
}

}  // namespace

PYBIND11_MODULE(_trusmesh, m) {
  m.doc() = "trusmesh: watertight surfaces from 3D contour polylines (V-Spring). World LPS, mm.";
  // pybind11 keeps numpy's C API and each array type in function-local
  // statics, initialised (under the GIL, importing numpy) at first use. First
  // used by two threads at once (a thread pool's first fits), the second
  // waits on the static's guard holding the GIL the first needs: a deadlock
  // (seen). Initialise them here, on the importing thread.
  py::module_::import("numpy");
  py::module_::import("json");
  (void)py::array_t<double>(0);
  (void)py::array_t<int>(0);
  (void)py::array_t<long long>(0);
  (void)py::array_t<double, py::array::c_style | py::array::forcecast>(0);
  (void)py::array_t<long long, py::array::c_style | py::array::forcecast>(0);

  py::class_<Contour>(m, "Contour", "One drawn contour: a polyline in world LPS mm, open (partial) or closed.")
      .def(py::init([](const py::object& points, bool closed, int id, const py::object& uncertainty, const py::object& plane) {
             Contour c;
             c.points = points_of(points, "points");
             c.closed = closed;
             c.id = id;
             if (!uncertainty.is_none()) c.uncertainty_mm = uncertainty.cast<double>();
             if (!plane.is_none()) {
               const auto t = plane.cast<py::tuple>();
               if (t.size() != 2) throw py::value_error("plane: expected (origin, normal)");
               const auto o = points_of(py::array(t[0]).reshape({1, 3}), "plane origin");
               const auto n = points_of(py::array(t[1]).reshape({1, 3}), "plane normal");
               c.plane = Plane{o[0], n[0]};
             }
             return c;
           }),
           py::arg("points"), py::kw_only(), py::arg("closed") = false, py::arg("id") = 0, py::arg("uncertainty") = py::none(),
           py::arg("plane") = py::none())
      .def_property(
          "points", [](const Contour& c) { return array_of(c.points); },
          [](Contour& c, const py::object& p) { c.points = points_of(p, "points"); }, "(N, 3) world LPS mm (a copy)")
      .def_readwrite("closed", &Contour::closed)
      .def_readwrite("id", &Contour::id)
      .def_readwrite("uncertainty", &Contour::uncertainty_mm, "sigma in mm, or None (the session's / estimated)")
      .def_property(
          "plane",
          [](const Contour& c) -> py::object {
            if (!c.plane) return py::none();
            return py::make_tuple(array_of({c.plane->origin}).attr("reshape")(3), array_of({c.plane->normal}).attr("reshape")(3));
          },
          [](Contour& c, const py::object& p) {
            if (p.is_none()) {
              c.plane.reset();
              return;
            }
            const auto t = p.cast<py::tuple>();
            c.plane = Plane{points_of(py::array(t[0]).reshape({1, 3}), "plane origin")[0],
                            points_of(py::array(t[1]).reshape({1, 3}), "plane normal")[0]};
          },
          "(origin, normal) of the slice it was drawn on, or None")
      .def("__repr__", [](const Contour& c) {
        return "<trusmesh.Contour id=" + std::to_string(c.id) + ", " + std::to_string(c.points.size()) + " points, " +
               (c.closed ? "closed" : "open") + ">";
      });

  py::class_<Session>(m, "Session", "A contour session (trusmesh.session v1); unknown fields are kept on write.")
      .def(py::init<>())
      .def_property(
          "contours", [](const Session& s) { return s.contours; },
          [](Session& s, const py::object& cs) { s.contours = contours_of(cs); }, "list of Contour (copies; assign to change)")
      .def_readwrite("uncertainty", &Session::uncertainty_mm, "the session's default sigma (mm), or None")
      .def("write", [](const Session& s, const std::string& path) { reading([&] { io::write_session(path, s); return 0; }); },
           py::arg("path"), "Writes the session (v1 JSON, atomically).")
      .def("__repr__", [](const Session& s) { return "<trusmesh.Session, " + std::to_string(s.contours.size()) + " contours>"; });

  py::class_<Fit>(m, "Fit", "A fitted surface: vertices (V, 3) world LPS mm, quads (F, 4), triangles (2F, 3), report (dict).")
      .def_readonly("vertices", &Fit::vertices)
      .def_readonly("quads", &Fit::quads)
      .def_readonly("triangles", &Fit::triangles)
      .def_readonly("report", &Fit::report)
      .def("__repr__", [](const Fit& f) {
        return "<trusmesh.Fit " + std::to_string(f.vertices.shape(0)) + " vertices, " + std::to_string(f.quads.shape(0)) +
               " quads>";
      });

  m.def(
      "fit",
      [](const py::object& contours, const py::object& uncertainty, const py::object& resolution, const py::object& levels,
         const py::object& prior, const py::object& prior_weight, const py::object& normal_spring,
         const py::object& tangential_spring, const py::object& external_spring, const py::object& robust) {
        Session s;
        if (py::isinstance<Session>(contours)) s = contours.cast<Session>();
        else s.contours = contours_of(contours);
        if (!uncertainty.is_none()) s.uncertainty_mm = uncertainty.cast<double>();
        std::string prior_name;
        vspring::FitOptions o = options_of(s.fit, resolution, levels, prior, prior_weight, normal_spring, tangential_spring,
                                           external_spring, robust, prior_name);
        if (s.uncertainty_mm) o.uncertainty_mm = *s.uncertainty_mm;
        if (o.uncertainty_mm < 0 || std::isinf(o.uncertainty_mm))
          throw py::value_error("uncertainty must be a number of mm >= 0");
        return run_fit(s, o, prior_name);
      },
      py::arg("contours"), py::kw_only(), py::arg("uncertainty") = py::none(), py::arg("resolution") = py::none(),
      py::arg("levels") = py::none(), py::arg("prior") = py::none(), py::arg("prior_weight") = py::none(),
      py::arg("normal_spring") = py::none(), py::arg("tangential_spring") = py::none(), py::arg("external_spring") = py::none(),
      py::arg("robust") = py::none(),
      R"(Fits the V-Spring surface, as `trusmesh fit` does.

contours: a Session, or a list of (N, 3) arrays (world LPS mm; open contours,
ids 1..N) or Contour objects. uncertainty: the default sigma (mm) of contours
without their own (None: the session's, else estimated from the contours;
0: exact). resolution, levels, prior ('shipped', 'none' or a model file),
prior_weight and the springs: the CLI's options (None: the session's or the
default). The GIL is released while it fits. Bad input raises ValueError
with the CLI's message.)");

  m.def("read_session", [](const std::string& path) { return reading([&] { return io::read_session(path); }); },
        py::arg("path"), "Reads a trusmesh.session v1 JSON file (ValueError naming the file and field if it is bad).");
  m.def("read_markups", [](const std::string& path) { return reading([&] { return io::read_markups(path); }); },
        py::arg("path"), "Reads 3D Slicer markups curves (.mrk.json) as a Session, RAS converted to LPS.");
  m.def(
      "check",
      [](const py::object& vertices, const py::object& faces) {
        return to_python(io::mesh_check_json(check_mesh(mesh_of(vertices, faces))));
      },
      py::arg("vertices"), py::arg("faces"), "The mesh's check, as `trusmesh check --json` gives it.");
  m.def(
      "evaluate",
      [](const py::object& a, const py::object& b, const py::object& truth, double voxel) {
        vspring::TriMesh mesh;
        if (py::isinstance<Fit>(a)) {
          const Fit& f = a.cast<const Fit&>();
          mesh = mesh_of(f.vertices, f.triangles);
        } else {
          mesh = mesh_of(a, b);
        }
        const vspring::TriMesh t = reading([&] {
          if (py::isinstance<py::str>(truth)) return cli::read_truth(truth.cast<std::string>());
          const auto tt = truth.cast<py::tuple>();
          return mesh_of(tt[0], tt[1]);
        });
        EvalOptions eo;
        eo.voxel_mm = voxel;
        Evaluation e;
        {
          py::gil_scoped_release release;
          e = evaluate_surfaces(t, mesh, eo);
        }
        return to_python(cli::evaluation_json(e));
      },
      py::arg("fit_or_vertices"), py::arg("faces") = py::none(), py::kw_only(), py::arg("truth"), py::arg("voxel") = 0.25,
      "Scores a surface against its truth (a mesh or label file path, or (vertices, faces)), as `trusmesh eval --json`.");
  m.def(
      "write_mesh",
      [](const std::string& path, const py::object& vertices, const py::object& faces) {
        const vspring::TriMesh mesh = mesh_of(vertices, faces);
        reading([&] {
          io::write_mesh(path, mesh, io::header_with_space("trusmesh (Python), world LPS mm", io::Space::LPS));
          return 0;
        });
      },
      py::arg("path"), py::arg("vertices"), py::arg("faces"), "Writes .stl/.obj/.ply/.vtp (world LPS mm, atomically).");
  m.def(
      "read_mesh",
      [](const std::string& path) {
        const vspring::TriMesh mesh = reading([&] { return io::read_mesh(path); });
        return py::make_tuple(array_of_matrix(mesh.V), array_of_matrix(mesh.F));
      },
      py::arg("path"), "Reads .stl/.obj/.ply/.vtp: (vertices (V, 3), triangles (T, 3)).");
  m.attr("HAND_DRAWN_UNCERTAINTY_MM") = vspring::kHandDrawnUncertaintyMm;
}

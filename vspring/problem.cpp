// The fit's input (vspring/fit_internal.h, problem.cpp): options and
// contours checked, contours resampled into the canonical frame with their
// weights and sigmas; the public check_contours and resample_polyline.
#include "vspring/errors.h"
#include "vspring/fit_internal.h"

#include <Eigen/Geometry>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace vspring {
namespace detail {

constexpr double kAbsurdMm = kMaxCoordinateMm;  // vspring/errors.h, the bound every reader shares

std::string fmt(double x) {
  std::ostringstream s;
  s.precision(4);
  s << x;
  return s.str();
}

void check_options(const FitOptions& o) {
  auto bad = [](const std::string& m) { throw InputError(InputProblem::BadOption, m); };
  if (o.resolution < 1 || o.resolution > 64) bad("resolution must be in [1, 64], got " + std::to_string(o.resolution));
  if (o.levels < 0 || o.levels > 3) bad("levels must be in [0, 3], got " + std::to_string(o.levels));
  auto in01 = [&](double v, const char* name) {
    if (!std::isfinite(v) || v < 0 || v > 1) bad(std::string(name) + " must be in [0, 1], got " + fmt(v));
  };
  in01(o.normal_spring, "normal_spring");
  in01(o.tangential_spring, "tangential_spring");
  in01(o.external_spring, "external_spring");
  if (!(o.sample_spacing_mm > 0) || !std::isfinite(o.sample_spacing_mm)) bad("sample_spacing_mm must be > 0, got " + fmt(o.sample_spacing_mm));
  if (!(o.tolerance_mm > 0) || !std::isfinite(o.tolerance_mm)) bad("tolerance_mm must be > 0, got " + fmt(o.tolerance_mm));
  if (o.max_iterations < 1) bad("max_iterations must be >= 1, got " + std::to_string(o.max_iterations));
  if (!(o.robust_scale_mm > 0) || !std::isfinite(o.robust_scale_mm)) bad("robust_scale_mm must be > 0, got " + fmt(o.robust_scale_mm));
  // NaN: estimated from the contours (FitOptions::uncertainty_mm).
  if (!std::isnan(o.uncertainty_mm) && !(o.uncertainty_mm >= 0 && std::isfinite(o.uncertainty_mm)))
    bad("uncertainty_mm must be >= 0 (or NaN: estimated from the contours), got " + fmt(o.uncertainty_mm));
  if (!(o.prior_weight >= 0) || !std::isfinite(o.prior_weight)) bad("prior_weight must be >= 0, got " + fmt(o.prior_weight));
}


Points to_world(const Points& local, const Problem& pb) { return (local * pb.R.transpose()).rowwise() + pb.t.transpose(); }
Points to_local(const Points& world, const Problem& pb) { return (world.rowwise() - pb.t.transpose()) * pb.R; }
QuadMesh to_world(const QuadMesh& m, const Problem& pb) { return {to_world(m.V, pb), m.F}; }

int contour_id(const std::vector<Contour>& contours, size_t c) {
  return contours[c].id > 0 ? contours[c].id : static_cast<int>(c) + 1;
}

void set_contour_sigma(Problem& pb, size_t c, double sigma, const FitOptions& o) {
  pb.contour_sigma[c] = sigma;
  const double w_unit = 1.0 / (sigma * sigma + kExactSigmaMm * kExactSigmaMm);
  for (int q = pb.samples.offsets[c]; q < pb.samples.offsets[c + 1]; ++q) {
    pb.data_weight(q) = pb.ds(q) * w_unit;
    pb.robust_scale(q) = std::max(o.robust_scale_mm, kRobustSigmas * sigma);
  }
}

Problem make_problem(const std::vector<Contour>& contours, const FitOptions& o) {
  Problem pb;
  pb.warnings = check_contours(contours);
  std::vector<Points> parts;
  Eigen::Index total = 0;
  detail::Samples& S = pb.samples;
  S.offsets.push_back(0);
  for (size_t c = 0; c < contours.size(); ++c) {
    parts.push_back(resample_polyline(contours[c].points, contours[c].closed, o.sample_spacing_mm));
    total += parts.back().rows();
    S.offsets.push_back(static_cast<int>(total));
    S.closed.push_back(contours[c].closed);
    pb.ids.push_back(contour_id(contours, c));
    const double u = contours[c].uncertainty_mm;
    pb.sigma_stated.push_back(!std::isnan(u));
    // Until the estimate (run_fit) gives it its own: the hand-drawn default.
    const double fallback = std::isnan(o.uncertainty_mm) ? kHandDrawnUncertaintyMm : o.uncertainty_mm;
    pb.contour_sigma.push_back(std::isnan(u) ? fallback : u);
  }
  // Arc length of every sample and of every input point, to map samples
  // back to the points the user drew (conflict stretches, point weights).
  S.arc.resize(static_cast<size_t>(total));
  S.input_arc.resize(contours.size());
  pb.data_weight.resize(total);
  pb.ds.resize(total);
  pb.set_aside = Eigen::VectorXd::Ones(total);
  pb.contested = Eigen::VectorXd::Zero(total);
  pb.robust_scale.resize(total);
  for (size_t c = 0; c < contours.size(); ++c) {
    const Points& P = parts[c];
    const Eigen::Index n = P.rows(), o0 = S.offsets[c];
    double s = 0;
    for (Eigen::Index k = 0; k < n; ++k) {
      if (k > 0) s += (P.row(k) - P.row(k - 1)).norm();
      S.arc[static_cast<size_t>(o0 + k)] = s;
    }
    const Points& I = contours[c].points;
    std::vector<double>& ia = S.input_arc[c];
    ia.assign(static_cast<size_t>(I.rows()), 0.0);
    for (Eigen::Index k = 1; k < I.rows(); ++k) ia[static_cast<size_t>(k)] = ia[static_cast<size_t>(k) - 1] + (I.row(k) - I.row(k - 1)).norm();
    // Each sample stands for the stretch of boundary half-way to its
    // neighbours: the data term is an integral along the contour, so a dense
    // stroke does not outweigh a sparse one.
    for (Eigen::Index k = 0; k < n; ++k) {
      const Eigen::Index prev = k > 0 ? k - 1 : (contours[c].closed ? n - 1 : k);
      const Eigen::Index next = k + 1 < n ? k + 1 : (contours[c].closed ? 0 : k);
      double ds = 0.5 * ((P.row(k) - P.row(prev)).norm() + (P.row(next) - P.row(k)).norm());
      if (n == 1) ds = o.sample_spacing_mm;
      pb.ds(o0 + k) = ds;
    }
    set_contour_sigma(pb, c, pb.contour_sigma[c], o);
  }
  Points all(total, 3);
  Eigen::Index row = 0;
  for (const Points& p : parts) {
    all.middleRows(row, p.rows()) = p;
    row += p.rows();
  }
  const EllipsoidFrame world_frame = initial_frame(all);
  pb.R = world_frame.axes;
  pb.t = world_frame.center;
  pb.Q = to_local(all, pb);
  pb.local_frame.radii = world_frame.radii;
  return pb;
}

std::vector<int> nearest_samples(const Samples& s, size_t c) {
  const int a = s.offsets[c], b = s.offsets[c + 1];
  const std::vector<double>& ia = s.input_arc[c];
  std::vector<int> out(ia.size(), a);
  int k = a;
  for (size_t p = 0; p < ia.size(); ++p) {
    while (k + 1 < b && std::abs(s.arc[static_cast<size_t>(k) + 1] - ia[p]) <= std::abs(s.arc[static_cast<size_t>(k)] - ia[p])) ++k;
    out[p] = k;
  }
  return out;
}

std::vector<Eigen::Index> counting_samples(const Problem& pb) {
  std::vector<Eigen::Index> kept;
  for (Eigen::Index q = 0; q < pb.Q.rows(); ++q)
    if (pb.data_weight(q) > 0 && pb.set_aside(q) >= 1) kept.push_back(q);
  return kept;
}

}  // namespace detail

using detail::contour_id;
using detail::fmt;
using detail::kAbsurdMm;

std::vector<std::string> check_contours(const std::vector<Contour>& contours) {
  if (contours.size() < 2)
    throw InputError(InputProblem::TooFewContours,
                     "at least 2 contours are needed to fit a surface, got " + std::to_string(contours.size()));
  Eigen::Index total = 0;
  for (size_t c = 0; c < contours.size(); ++c) {
    const Points& P = contours[c].points;
    const std::string name = "contour " + std::to_string(contour_id(contours, c));
    const double u = contours[c].uncertainty_mm;
    if (!std::isnan(u) && !(u >= 0 && std::isfinite(u)))
      throw InputError(InputProblem::BadOption, name + ": uncertainty must be a finite number >= 0 mm, got " + fmt(u),
                       static_cast<int>(c));
    if (P.rows() < 2)
      throw InputError(InputProblem::TooFewPoints,
                       name + " has " + std::to_string(P.rows()) + " point(s); a contour needs at least 2",
                       static_cast<int>(c));
    for (Eigen::Index p = 0; p < P.rows(); ++p)
      for (int k = 0; k < 3; ++k) {
        const double x = P(p, k);
        if (!std::isfinite(x))
          throw InputError(InputProblem::NonFinite,
                           name + ", point " + std::to_string(p + 1) + ": coordinate is not a finite number",
                           static_cast<int>(c), static_cast<int>(p));
        if (std::abs(x) > kAbsurdMm)
          throw InputError(InputProblem::Absurd,
                           name + ", point " + std::to_string(p + 1) + ": coordinate " + fmt(x) +
                               " mm is beyond +-1e5 mm (wrong units?)",
                           static_cast<int>(c), static_cast<int>(p));
      }
    total += P.rows();
  }
  Points all(total, 3);
  Eigen::Index row = 0;
  for (const Contour& c : contours) {
    all.middleRows(row, c.points.rows()) = c.points;
    row += c.points.rows();
  }
  const Eigen::RowVector3d centroid = all.colwise().mean();
  const Points X = all.rowwise() - centroid;
  const double extent = X.rowwise().norm().maxCoeff();
  if (extent == 0) throw InputError(InputProblem::AllCollinear, "all contour points are at one position");
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(X.transpose() * X);
  const Eigen::Vector3d e_line = eig.eigenvectors().col(2), e_normal = eig.eigenvectors().col(0);
  const double off_line = (X - (X * e_line) * e_line.transpose()).rowwise().norm().maxCoeff();
  if (off_line <= 1e-6 * extent) throw InputError(InputProblem::AllCollinear, "all contour points lie on one line");
  const double off_plane = (X * e_normal).cwiseAbs().maxCoeff();
  if (off_plane <= 1e-6 * extent)
    throw InputError(InputProblem::AllCoplanar,
                     "all contours lie on one plane: draw on at least two differently placed or oriented slices");

  // Coverage: a side of the shape (seen from the centre of the points'
  // extent) with no contour point within 50 degrees of it is extrapolated.
  std::vector<std::string> warnings;
  const Eigen::RowVector3d mid = 0.5 * (all.colwise().minCoeff() + all.colwise().maxCoeff());
  const char* names[6] = {"-x (right, in LPS)", "+x (left)", "-y (anterior)", "+y (posterior)", "-z (inferior)", "+z (superior)"};
  std::string missing;
  for (int a = 0; a < 3; ++a)
    for (int s = 0; s < 2; ++s) {
      Eigen::Vector3d dir = Eigen::Vector3d::Zero();
      dir(a) = s ? 1.0 : -1.0;
      double best = -1;
      for (Eigen::Index p = 0; p < all.rows(); ++p) {
        const Eigen::Vector3d v = (all.row(p) - mid).transpose();
        const double len = v.norm();
        if (len > 0) best = std::max(best, v.dot(dir) / len);
      }
      if (best < std::cos(50.0 * 3.14159265358979 / 180.0)) missing += (missing.empty() ? "" : ", ") + std::string(names[2 * a + s]);
    }
  if (!missing.empty())
    warnings.push_back("the contours cover only part of the shape: nothing on the " + missing +
                       " side; the surface there is extrapolated");
  return warnings;
}

Points resample_polyline(const Points& points, bool closed, double spacing_mm) {
  const Eigen::Index n = points.rows();
  if (n == 0) return points;
  if (!(spacing_mm > 0)) throw std::invalid_argument("resample_polyline: spacing must be > 0");
  const Eigen::Index segs = closed ? n : n - 1;
  std::vector<double> cum(static_cast<size_t>(segs) + 1, 0.0);
  for (Eigen::Index s = 0; s < segs; ++s)
    cum[static_cast<size_t>(s) + 1] = cum[static_cast<size_t>(s)] + (points.row((s + 1) % n) - points.row(s)).norm();
  const double L = cum.back();
  if (L == 0) return points.topRows(1);
  Eigen::Index count;
  if (closed) count = std::max<Eigen::Index>(3, static_cast<Eigen::Index>(std::llround(L / spacing_mm)));
  else count = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(std::llround(L / spacing_mm)));
  const Eigen::Index out_n = closed ? count : count + 1;
  Points out(out_n, 3);
  Eigen::Index seg = 0;
  for (Eigen::Index k = 0; k < out_n; ++k) {
    const double s = L * static_cast<double>(k) / static_cast<double>(count);
    while (seg + 1 < segs && cum[static_cast<size_t>(seg) + 1] < s) ++seg;
    const double len = cum[static_cast<size_t>(seg) + 1] - cum[static_cast<size_t>(seg)];
    const double t = len > 0 ? std::clamp((s - cum[static_cast<size_t>(seg)]) / len, 0.0, 1.0) : 0.0;
    out.row(k) = (1 - t) * points.row(seg) + t * points.row((seg + 1) % n);
  }
  if (!closed) out.row(out_n - 1) = points.row(n - 1);
  return out;
}

}  // namespace vspring

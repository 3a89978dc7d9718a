// core/assist/assist.cpp — the assisted-contouring loop (core/assist/assist.h). World LPS
// mm; the detector's plane frame is the NextPlane's (e2 = the surface normal
// at the target, as the studio's N shows it).
#include "core/assist/assist.h"

#include "core/assist/contour_snap.h"
#include "core/assist/guidance.h"
#include "core/geometry/mesh_slicer.h"
#include "core/geometry/slice_plane.h"
#include "vspring/errors.h"
#include "vspring/mesh.h"
#include "vspring/validate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace trusmesh {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

AssistFit summarize(const Session& s, const vspring::FitResult& r) {
  AssistFit f;
  f.contours = static_cast<int>(s.contours.size());
  for (const Contour& c : s.contours) f.points += static_cast<long>(c.points.size());
  f.iterations = r.report.iterations;
  f.converged = r.report.converged;
  f.fit_ms = r.report.fit_ms;
  f.residual_rms_mm = r.report.residual_rms_mm;
  f.volume_ml = vspring::mesh_stats(r.mesh).volume_ml();
  f.unsupported_mm2 = unsupported_area(r.mesh, support_map(r.mesh, s.contours));
  return f;
}

double polyline_mm(const std::vector<Eigen::Vector2d>& c, bool closed) {
  double L = 0;
  for (size_t i = 0; i + 1 < c.size(); ++i) L += (c[i + 1] - c[i]).norm();
  if (closed && c.size() > 2) L += (c.front() - c.back()).norm();
  return L;
}

/// A stretch of a run kept for acceptance: world points and confidences.
double length_of(const std::vector<Eigen::Vector3d>& w) {
  double L = 0;
  for (size_t i = 0; i + 1 < w.size(); ++i) L += (w[i + 1] - w[i]).norm();
  return L;
}

}  // namespace

std::vector<ProposedRun> accepted_pieces(const ProposedRun& run, const SlicePlane& plane, const BeamModel* beam,
                                         double min_beam_cos, double trim_mm, double min_run_mm,
                                         const vspring::QuadMesh* surface, const vspring::Points* surface_normals) {
  const size_t n = run.world.size();
  std::vector<bool> keep(n, true);
  // Arc length along the run, for the trim.
  std::vector<double> s(n, 0.0);
  for (size_t i = 1; i < n; ++i) s[i] = s[i - 1] + (run.world[i] - run.world[i - 1]).norm();
  const double total = n ? s.back() : 0.0;
  for (size_t i = 0; i < n; ++i)
    if (s[i] < trim_mm - 1e-9 || s[i] > total - trim_mm + 1e-9) keep[i] = false;
  const bool with_surface = surface && surface_normals && surface->V.rows() > 0 &&
                            surface_normals->rows() == surface->V.rows();
  if (beam && min_beam_cos > 0) {
    const Eigen::Vector3d pn = plane.normal();
    for (size_t i = 0; i < n; ++i) {
      if (!keep[i]) continue;
      const Eigen::Vector3d t = run.world[std::min(i + 1, n - 1)] - run.world[i > 0 ? i - 1 : 0];
      Eigen::Vector3d n2 = pn.cross(t);  // in-plane normal (either side)
      if (n2.norm() < 1e-12) continue;
      n2.normalize();
      Eigen::Vector3d N = n2;  // without a surface: the boundary stands square to the plane
      if (with_surface) {
        // The surface's normal at its nearest vertex: how far the boundary leans out of the plane.
        Eigen::Index best = 0;
        (surface->V.rowwise() - run.world[i].transpose()).rowwise().squaredNorm().minCoeff(&best);
        const Eigen::Vector3d nm = surface_normals->row(best).transpose();
        if (n2.dot(nm) < 0) n2 = -n2;  // on the surface normal's side, so that the tilt below is the right way
        const double b = std::clamp(nm.dot(pn), -1.0, 1.0);
        N = std::sqrt(1.0 - b * b) * n2 + b * pn;
      }
      const Eigen::Vector3d dir = beam->direction(run.world[i]);
      if (dir.norm() > 0 && std::abs(dir.dot(N)) < min_beam_cos) keep[i] = false;
    }
  }
  std::vector<ProposedRun> out;
  ProposedRun cur;
  const auto flush = [&] {
    cur.length_mm = length_of(cur.world);
    if (cur.world.size() >= 2 && cur.length_mm >= min_run_mm) {
      double c = 0;
      for (double x : cur.confidence) c += x;
      cur.mean_confidence = c / static_cast<double>(cur.confidence.size());
      out.push_back(cur);
    }
    cur = ProposedRun{};
  };
  const bool has_plane = run.plane.size() == n;
  for (size_t i = 0; i < n; ++i) {
    if (keep[i]) {
      cur.world.push_back(run.world[i]);
      cur.plane.push_back(has_plane ? run.plane[i] : plane.to_plane(run.world[i]));
      cur.confidence.push_back(std::clamp(i < run.confidence.size() ? run.confidence[i] : 0.0, 0.0, 1.0));
    } else if (!cur.world.empty()) {
      flush();
    }
  }
  if (!cur.world.empty()) flush();
  return out;
}

int AssistResult::accepted_contours() const {
  int n = 0;
  for (const AssistPlane& p : planes) n += static_cast<int>(p.accepted_ids.size());
  return n;
}

double AssistResult::accepted_mm() const {
  double L = 0;
  for (const AssistPlane& p : planes) L += p.accepted_mm;
  return L;
}

BoundaryDetectorOptions assist_detector_options() { return snap_detector_options(); }

SlicePlane next_slice_plane(const Plane& plane, const Eigen::Vector3d& in_plane_up) {
  const Eigen::Vector3d n = plane.normal.normalized();
  Eigen::Vector3d up = in_plane_up - in_plane_up.dot(n) * n;  // in the plane (it is, up to rounding)
  if (up.norm() < 1e-9) up = n.unitOrthogonal();
  up.normalize();
  const Eigen::Vector3d e1 = up.cross(n);  // e1 x e2 = n with e2 = up
  return SlicePlane(plane.origin, e1, up);
}

bool plane_cuts_volume(const VoxelGrid& grid, const Plane& plane) {
  if (!(plane.normal.norm() > 0) || !plane.normal.allFinite() || !plane.origin.allFinite()) return false;
  const SlicePlane sp = SlicePlane::from_plane(Plane{plane.origin, plane.normal.normalized()});
  return plane_box_intersection(grid, sp).size() >= 3;
}

AssistResult run_assist(const Volume& volume, const Session& session, const AssistOptions& options,
                        const std::function<bool(const AssistProgress&)>& progress, const std::atomic<bool>* cancel) {
  if (options.planes < 1) throw std::invalid_argument("assist: planes must be >= 1, got " + std::to_string(options.planes));
  if (!(options.min_confidence > 0 && options.min_confidence <= 1))
    throw std::invalid_argument("assist: min confidence must be in (0, 1], got " + std::to_string(options.min_confidence));
  if (!(options.pixel_mm > 0)) throw std::invalid_argument("assist: pixel size must be > 0 mm");
  if (!(options.min_beam_cos >= 0 && options.min_beam_cos < 1)) throw std::invalid_argument("assist: min_beam_cos must be in [0, 1)");
  if (!(options.trim_mm >= 0)) throw std::invalid_argument("assist: trim_mm must be >= 0");
  if (options.proposed_uncertainty_mm < 0 || std::isinf(options.proposed_uncertainty_mm))
    throw std::invalid_argument("assist: the proposed contours' sigma must be >= 0 mm (or NaN: none)");

  AssistResult out;
  out.session = session;
  const auto cancelled = [&] { return cancel && cancel->load(); };

  vspring::FitOptions fit_options = options.fit;
  if (cancel) {
    auto user = fit_options.observer;
    fit_options.observer = [cancel, user](int level, int it, const vspring::QuadMesh& m) {
      if (cancel->load()) return false;
      return user ? user(level, it, m) : true;
    };
  }
  const auto fit = [&](const Session& s) { return vspring::fit_contours(to_fit_input(s), fit_options); };

  try {
    out.final_fit = fit(out.session);  // vspring::InputError goes to the caller
  } catch (const vspring::Cancelled&) {
    out.cancelled = true;
    return out;
  }
  out.initial_fit = summarize(out.session, out.final_fit);
  if (progress && !progress(AssistProgress{-1, options.planes, nullptr})) {
    out.cancelled = true;
    return out;
  }

  BoundaryDetectorOptions det = options.detector;
  det.min_confidence = options.min_confidence;
  const BeamModel* beam = options.beam ? &*options.beam : nullptr;
  // Guidance counts a visited plane's whole cut as support, so that a plane
  // where little could be seen is not offered again (the user would not go
  // back to it either); the session gets only the accepted runs.
  std::vector<Contour> visited;
  int next_id = 1;
  for (const Contour& c : out.session.contours) next_id = std::max(next_id, c.id + 1);
  AssistFit current = out.initial_fit;

  for (int step = 0; step < options.planes; ++step) {
    if (cancelled()) {
      out.cancelled = true;
      break;
    }
    const auto t0 = std::chrono::steady_clock::now();
    AssistPlane rec;
    rec.step = step;
    std::vector<Contour> support = out.session.contours;
    support.insert(support.end(), visited.begin(), visited.end());
    const NextPlane np = next_plane(out.final_fit.mesh, support);
    const SlicePlane plane = next_slice_plane(np.plane, np.in_plane_up);
    rec.plane = plane.plane();
    rec.e1 = plane.e1();
    rec.e2 = plane.e2();
    rec.target = np.target;
    rec.target_support_mm = np.target_support_mm;

    const MeshSlicer slicer(vspring::triangulate(out.final_fit.mesh));
    const std::vector<Eigen::Vector2d> prior = surface_prior(slicer, plane);
    rec.prior_mm = polyline_mm(prior, true);
    rec.prior = prior;
    if (!plane_cuts_volume(volume.grid, rec.plane)) {
      rec.skipped = "the plane misses the volume";
    } else if (prior.size() < 3 || rec.prior_mm < 3.0) {
      rec.skipped = "the plane misses the fitted surface";
    } else {
      Contour seen;  // the visited plane's cut, for guidance only
      seen.id = -1;
      seen.closed = true;
      for (const auto& q : prior) seen.points.push_back(plane.to_world(q));
      visited.push_back(std::move(seen));

      const SliceGrid grid = grid_around(prior, det.band_mm + det.window_mm + 1.0, options.pixel_mm);
      SliceImage im = sample_slice(volume, plane, grid);
      if (options.filter) options.filter(im.pixels, grid);
      const BoundaryProposal p = detect_boundary(im, prior, det, beam);
      const vspring::Points normals = vspring::vertex_normals(out.final_fit.mesh);
      long n = 0;
      double csum = 0;
      for (const ProposedRun& r : p.runs) {
        rec.run_mm.push_back(r.length_mm);
        rec.run_confidence.push_back(r.mean_confidence);
        for (double c : r.confidence) csum += c, ++n;
        for (ProposedRun& piece : accepted_pieces(r, plane, beam, options.min_beam_cos, options.trim_mm, det.min_run_mm,
                                                  &out.final_fit.mesh, &normals)) {
          Contour c;
          c.id = next_id++;
          c.closed = false;
          c.plane = rec.plane;
          c.points = std::move(piece.world);
          c.confidence = std::move(piece.confidence);
          c.source = ContourSource::Proposed;
          if (!std::isnan(options.proposed_uncertainty_mm)) c.uncertainty_mm = options.proposed_uncertainty_mm;
          rec.accepted_ids.push_back(c.id);
          rec.accepted_run_mm.push_back(piece.length_mm);
          rec.accepted_mm += piece.length_mm;
          out.session.contours.push_back(std::move(c));
        }
      }
      rec.mean_confidence = n ? csum / n : 0.0;
      if (p.runs.empty()) rec.skipped = "";  // ran, found nothing confident
    }
    if (!rec.accepted_ids.empty()) {
      try {
        out.final_fit = fit(out.session);
      } catch (const vspring::Cancelled&) {
        // The accepted runs stay in the session; the last fit is of the one before.
        rec.fit = current;
        rec.seconds = seconds_since(t0);
        out.planes.push_back(rec);
        out.cancelled = true;
        return out;
      }
      current = summarize(out.session, out.final_fit);
    }
    rec.fit = current;
    rec.seconds = seconds_since(t0);
    out.planes.push_back(rec);
    if (progress && !progress(AssistProgress{step, options.planes, &out.planes.back()})) {
      out.cancelled = true;
      break;
    }
  }
  return out;
}

}  // namespace trusmesh

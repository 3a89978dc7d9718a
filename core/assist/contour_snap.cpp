// core/assist/contour_snap.cpp — a stroke snapped onto the detected boundary
// (core/assist/contour_snap.h): the stroke densified, the detector run along it
// (open mode for open strokes, both sides tried unless told), the confident
// stretches found on the detector's columns, and each point pulled towards
// the detected path by a weight that is 0 wherever the detector is not
// confident and rises smoothly into the confident stretches. Plane mm
// throughout, world only at the end.
#include "core/assist/contour_snap.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace trusmesh {

namespace {

double smoothstep(double x) {
  if (!(x > 0)) return 0.0;
  if (x >= 1) return 1.0;
  return x * x * (3 - 2 * x);
}

/// Twice the signed area of a polygon (positive: counter-clockwise).
double signed_area2(const std::vector<Eigen::Vector2d>& c) {
  double a = 0;
  for (size_t i = 0, n = c.size(); i < n; ++i) {
    const Eigen::Vector2d& p = c[i];
    const Eigen::Vector2d& q = c[(i + 1) % n];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return a;
}

void check(const SnapOptions& o) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("contour snap: " + what); };
  auto pos = [&](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) bad(std::string(name) + " must be > 0");
  };
  pos(o.band_mm, "band_mm");
  pos(o.blend_mm, "blend_mm");
  pos(o.spacing_mm, "spacing_mm");
  pos(o.pixel_mm, "pixel_mm");
  if (!(o.min_confidence >= 0 && o.min_confidence <= 1)) bad("min_confidence must be in [0, 1]");
  if (!(o.min_run_mm >= 0) || !std::isfinite(o.min_run_mm)) bad("min_run_mm must be >= 0");
  if (!(o.edge_mm >= 0) || !(o.edge_mm < o.band_mm)) bad("edge_mm must be in [0, band_mm)");
}

/// The detector's columns made usable: which are confident enough to snap,
/// and where along the (oriented) stroke they lie.
struct Columns {
  const BoundaryTrace* trace = nullptr;
  bool closed = false;
  double L = 0;     ///< the oriented stroke's length
  double step = 0;  ///< arc length between columns
  std::vector<char> ok;
  std::vector<double> refused;  ///< arc positions of the columns that may not snap, ascending
  double score = 0;             ///< sum of the confidence over the columns that snap

  int count() const { return static_cast<int>(trace->prior.size()); }
};

Columns make_columns(const BoundaryTrace& tr, bool closed, double L, const SnapOptions& o) {
  Columns cols;
  cols.trace = &tr;
  cols.closed = closed;
  cols.L = L;
  const int C = static_cast<int>(tr.prior.size());
  cols.step = closed ? L / C : L / std::max(1, C - 1);
  cols.ok.assign(static_cast<size_t>(C), 0);
  for (int c = 0; c < C; ++c) {
    const size_t ci = static_cast<size_t>(c);
    cols.ok[ci] = tr.confidence[ci] >= o.min_confidence && std::abs(tr.offset[ci]) <= o.band_mm - o.edge_mm;
  }
  // Drop confident stretches shorter than min_run_mm (wrapping round a closed stroke).
  int start = 0;
  if (closed) {
    start = -1;
    for (int c = 0; c < C; ++c)
      if (!cols.ok[static_cast<size_t>(c)]) {
        start = c;
        break;
      }
  }
  if (start >= 0) {  // (closed and confident all round: all of it snaps)
    std::vector<int> run;
    auto flush = [&] {
      if (!run.empty() && (static_cast<double>(run.size()) - 1) * cols.step < o.min_run_mm)
        for (int c : run) cols.ok[static_cast<size_t>(c)] = 0;
      run.clear();
    };
    for (int k = 0; k < C; ++k) {
      const int c = closed ? (start + k) % C : k;
      if (cols.ok[static_cast<size_t>(c)]) run.push_back(c);
      else flush();
    }
    flush();
  }
  for (int c = 0; c < C; ++c) {
    if (cols.ok[static_cast<size_t>(c)]) cols.score += tr.confidence[static_cast<size_t>(c)];
    else cols.refused.push_back(c * cols.step);
  }
  return cols;
}

/// Column coordinate t (in columns) of arc position s: its bracketing columns and fraction.
void bracket(const Columns& cols, double s, int& k0, int& k1, double& f) {
  const int C = cols.count();
  double t = s / cols.step;
  if (cols.closed) {
    t = std::fmod(t, static_cast<double>(C));
    if (t < 0) t += C;
    k0 = std::min(C - 1, static_cast<int>(std::floor(t)));
    k1 = (k0 + 1) % C;
  } else {
    t = std::clamp(t, 0.0, static_cast<double>(C - 1));
    k0 = std::min(C - 2, static_cast<int>(std::floor(t)));
    k1 = k0 + 1;
  }
  f = std::clamp(t - k0, 0.0, 1.0);
}

/// The distance along the stroke from arc position s to the nearest stretch
/// that may not snap: each refused column stands for the half step either
/// side of it, so that a point between two refused columns is refused too
/// (infinite if there is none).
double distance_to_refused(const Columns& cols, double s) {
  const std::vector<double>& r = cols.refused;
  if (r.empty()) return std::numeric_limits<double>::infinity();
  const auto it = std::lower_bound(r.begin(), r.end(), s);
  double d = std::numeric_limits<double>::infinity();
  if (it != r.end()) d = std::min(d, *it - s);
  if (it != r.begin()) d = std::min(d, s - *(it - 1));
  if (cols.closed) {  // round the loop's seam
    d = std::min(d, r.front() + cols.L - s);
    d = std::min(d, s + cols.L - r.back());
  }
  return std::max(0.0, d - 0.5 * cols.step);
}

}  // namespace

BoundaryDetectorOptions snap_detector_options() {
  BoundaryDetectorOptions o;
  o.gap_mm = 1.5;
  o.window_mm = 3.0;
  o.capsule_weight = 2.0;
  return o;
}

SliceGrid snap_grid(const std::vector<Eigen::Vector2d>& stroke, const SnapOptions& options) {
  check(options);
  return grid_around(stroke, options.band_mm + options.detector.window_mm + 1.0, options.pixel_mm);
}

SnapResult snap_stroke(const SliceImage& image, const std::vector<Eigen::Vector2d>& stroke, bool closed,
                       const SnapOptions& o, const BeamModel* beam) {
  check(o);
  if (stroke.size() < (closed ? 3u : 2u))
    throw std::invalid_argument(std::string("contour snap: a ") + (closed ? "closed stroke needs >= 3" : "stroke needs >= 2") +
                                " points, got " + std::to_string(stroke.size()));
  for (const auto& p : stroke)
    if (!p.allFinite()) throw std::invalid_argument("contour snap: the stroke has a non-finite point");
  const size_t npx = static_cast<size_t>(image.grid.width) * static_cast<size_t>(image.grid.height);
  if (image.pixels.size() != npx) throw std::invalid_argument("contour snap: the image's pixels do not match its grid");

  // The drawn polyline, densified: the stroke's points plus inserted ones,
  // with their arc length s from the first point.
  SnapResult res;
  res.closed = closed;
  std::vector<double> s;
  const size_t n = stroke.size(), segments = closed ? n : n - 1;
  double L = 0;
  for (size_t i = 0; i < segments; ++i) {
    const Eigen::Vector2d& a = stroke[i];
    const Eigen::Vector2d& b = stroke[(i + 1) % n];
    const double len = (b - a).norm();
    const int k = std::max(1, static_cast<int>(std::ceil(len / o.spacing_mm - 1e-9)));
    res.drawn.push_back(a), res.from_stroke.push_back(true), s.push_back(L);
    for (int j = 1; j < k; ++j) {
      res.drawn.push_back(a + (static_cast<double>(j) / k) * (b - a));
      res.from_stroke.push_back(false);
      s.push_back(L + len * j / k);
    }
    L += len;
  }
  if (!closed) res.drawn.push_back(stroke.back()), res.from_stroke.push_back(true), s.push_back(L);
  res.length_mm = L;
  const size_t N = res.drawn.size();
  res.plane = res.drawn;
  res.confidence.assign(N, 0.0);
  res.weight.assign(N, 0.0);
  res.moved.assign(N, false);
  res.side = closed ? (signed_area2(stroke) >= 0 ? SnapSide::gland_left : SnapSide::gland_right)
                    : (o.side == SnapSide::gland_right ? SnapSide::gland_right : SnapSide::gland_left);

  BoundaryDetectorOptions dopt = o.detector;
  dopt.band_mm = o.band_mm;
  dopt.min_confidence = o.min_confidence;
  dopt.min_run_mm = o.min_run_mm;

  const bool too_short = closed ? !(L >= 3.0) : !(L >= 1.0);
  if (!too_short) {
    // Orient: the detector's outside is to the right of its direction of
    // travel. `reversed` means the detector ran along the stroke backwards,
    // its arc position L - s (mod L when closed, from the same first point).
    bool reversed = false;
    BoundaryProposal prop;
    Columns cols;
    std::vector<Eigen::Vector2d> back;
    if (closed) {
      back.push_back(stroke[0]);
      for (size_t i = n - 1; i >= 1; --i) back.push_back(stroke[i]);
    } else {
      back.assign(stroke.rbegin(), stroke.rend());
    }
    if (closed) {
      reversed = res.side == SnapSide::gland_right;  // drawn clockwise
      prop = detect_boundary(image, reversed ? back : stroke, dopt, beam);
      cols = make_columns(prop.trace, true, L, o);
    } else if (o.side != SnapSide::automatic) {
      reversed = o.side == SnapSide::gland_right;
      prop = detect_boundary_open(image, reversed ? back : stroke, dopt, beam);
      cols = make_columns(prop.trace, false, L, o);
    } else {
      BoundaryProposal left = detect_boundary_open(image, stroke, dopt, beam);
      BoundaryProposal right = detect_boundary_open(image, back, dopt, beam);
      const Columns cl = make_columns(left.trace, false, L, o), cr = make_columns(right.trace, false, L, o);
      // Ties (nothing confident either way): the concave side, where a
      // convex gland would be.
      reversed = cr.score > cl.score || (cr.score == cl.score && signed_area2(stroke) < 0);
      prop = std::move(reversed ? right : left);
      cols = make_columns(prop.trace, false, L, o);
      res.side = reversed ? SnapSide::gland_right : SnapSide::gland_left;
    }
    res.trace = std::move(prop.trace);
    cols.trace = &res.trace;
    res.detected = true;

    size_t moved = 0;
    for (size_t i = 0; i < N; ++i) {
      double si = reversed ? L - s[i] : s[i];
      if (closed && si >= L) si -= L;
      int k0, k1;
      double f;
      bracket(cols, si, k0, k1, f);
      const size_t a = static_cast<size_t>(k0), b = static_cast<size_t>(k1);
      res.confidence[i] = (1 - f) * res.trace.confidence[a] + f * res.trace.confidence[b];
      const double w = smoothstep(distance_to_refused(cols, si) / o.blend_mm);
      res.weight[i] = w;
      if (w > 0) {
        const Eigen::Vector2d target = (1 - f) * res.trace.point[a] + f * res.trace.point[b];
        res.plane[i] = res.drawn[i] + w * (target - res.drawn[i]);
        res.moved[i] = true;
        ++moved;
      }
    }
    res.moved_fraction = static_cast<double>(moved) / static_cast<double>(N);
  }
  res.world.reserve(N);
  for (const auto& p : res.plane) res.world.push_back(image.plane.to_world(p));
  return res;
}

SnapResult snap_stroke(const Volume& volume, const SlicePlane& plane, const std::vector<Eigen::Vector2d>& stroke,
                       bool closed, const SnapOptions& options, const BeamModel* beam) {
  if (stroke.empty()) throw std::invalid_argument("contour snap: the stroke is empty");
  const SliceImage image = sample_slice(volume, plane, snap_grid(stroke, options));
  return snap_stroke(image, stroke, closed, options, beam);
}

}  // namespace trusmesh

// core/study/study_runner.cpp — planning and running a validation study
// (core/study/study_runner.h).
#include "core/study/study_runner.h"

#include "core/geometry/mesh_check.h"
#include "core/parallel.h"
#include "core/synthetic/shapes.h"
#include "core/geometry/surface_distance.h"
#include "core/geometry/voxelize.h"
#include "vspring/deform.h"
#include "vspring/validate.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <mutex>
#include <random>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace trusmesh::study {

namespace {

using Clock = std::chrono::steady_clock;

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument(what); }

template <class T>
std::vector<T> unique_in_order(const std::vector<T>& v) {
  std::vector<T> out;
  for (const T& x : v)
    if (std::find(out.begin(), out.end(), x) == out.end()) out.push_back(x);
  return out;
}

/// "0,,1" -> {"0", "", "1"}; spaces dropped.
std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else if (c != ' ') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

NoiseKind to_kind(const std::string& k) { return k == "hand" ? NoiseKind::Hand : NoiseKind::White; }

}  // namespace

Axes normalised(const Axes& in) {
  Axes x = in;
  x.schemes = unique_in_order(in.schemes);
  x.counts = unique_in_order(in.counts);
  x.methods = unique_in_order(in.methods);
  x.kinds = unique_in_order(in.kinds);
  x.uncertainties = unique_in_order(in.uncertainties);
  if (x.kinds.empty()) x.kinds = {"white"};
  if (x.uncertainties.empty()) x.uncertainties = {vspring::FitOptions{}.uncertainty_mm};
  if (x.schemes.empty() || x.counts.empty() || x.methods.empty()) bad("study: no schemes, counts or methods");
  for (int s : x.schemes)
    if (s < 1 || s > 3) bad("study: " + std::to_string(s) + " is not a scheme (1, 2 or 3)");
  for (int c : x.counts)
    if (c < 2 || c > 1000) bad("study: " + std::to_string(c) + " contours: use 2 to 1000");
  for (const std::string& m : x.methods)
    if (std::find(method_names().begin(), method_names().end(), m) == method_names().end())
      bad("study: unknown method '" + m + "'");
  for (const std::string& k : x.kinds)
    if (std::find(noise_kind_names().begin(), noise_kind_names().end(), k) == noise_kind_names().end())
      bad("study: unknown noise kind '" + k + "'");
  if (!x.noise.range && x.noise.levels.empty()) bad("study: no noise level");
  return x;
}

namespace {

/// Serialised progress of one stage.
class Stage {
 public:
  Stage(const ProgressFn& fn, std::string name, long total) : fn_(fn), name_(std::move(name)), total_(total) {
    if (fn_) fn_(name_, 0, total_);
  }
  void add() {
    if (!fn_) return;
    std::lock_guard<std::mutex> lock(m_);
    fn_(name_, ++done_, total_);
  }

 private:
  const ProgressFn& fn_;
  std::string name_;
  long total_, done_ = 0;
  std::mutex m_;
};

void score(const Truth& t, const Fitted& f, const EvalOptions& eo, Row& r) {
  r.status = f.status;
  r.note = f.note;
  r.fit_ms = f.ms;
  r.converged = f.converged;
  r.iterations = f.iterations;
  r.sigma_estimated_mm = f.sigma_estimated_mm;
  r.set_aside = f.set_aside;
  r.not_reached = f.not_reached;
  r.silent_points = f.silent_points;
  if (f.status != "ok") return;
  const Evaluation e = t.ref->evaluate(f.mesh, eo);
  r.mean = e.symmetric.mean;
  r.p25 = e.symmetric.p25;
  r.p50 = e.symmetric.p50;
  r.p75 = e.symmetric.p75;
  r.p95 = e.symmetric.p95;
  r.hausdorff = e.symmetric.max;
  r.truth_to_mesh_mean = e.truth_to_mesh.mean;
  r.truth_to_mesh_max = e.truth_to_mesh.max;
  r.mesh_to_truth_mean = e.mesh_to_truth.mean;
  r.mesh_to_truth_max = e.mesh_to_truth.max;
  r.dice = e.dice;
  r.volume_truth_ml = e.volume_truth_ml;
  r.volume_mesh_ml = e.volume_mesh_ml;
  r.volume_diff_pct = e.volume_diff_pct;
  const MeshCheck c = check_mesh(f.mesh);
  r.watertight = c.stats.watertight() ? 1 : 0;
  r.self_intersections = c.self_intersections;
}

std::vector<Contour> cut(const Truth& t, int scheme, int count, unsigned seed, double noise, NoiseKind kind,
                         double noise_corr) {
  SampleOptions o;
  o.scheme = static_cast<Scheme>(scheme);
  o.count = count;
  o.seed = seed;
  o.noise_mm = noise;
  o.noise_kind = kind;
  o.noise_corr_mm = noise_corr;
  return sample_n_contours(t.mesh, o);
}

}  // namespace

std::string NoiseSpec::text() const {
  if (range) return gnum(lo) + ".." + gnum(hi);
  std::string t;
  for (double v : levels) t += (t.empty() ? "" : ",") + gnum(v);
  return t;
}

NoiseSpec parse_noise(const std::string& s) {
  auto num = [&](const std::string& t) {
    try {
      size_t used = 0;
      const double v = std::stod(t, &used);
      if (used != t.size() || !(v >= 0) || !std::isfinite(v)) throw std::invalid_argument(t);
      return v;
    } catch (const std::exception&) {
      bad("--noise: '" + s + "' is not a noise sigma >= 0 (mm), a list of them (0,0.5,1) or a range LO..HI");
    }
  };
  NoiseSpec n;
  const size_t dots = s.find("..");
  if (dots != std::string::npos) {
    if (s.find(',') != std::string::npos) bad("--noise: '" + s + "': give a list of sigmas or one range LO..HI, not both");
    n.lo = num(s.substr(0, dots));
    n.hi = num(s.substr(dots + 2));
    if (n.hi < n.lo) bad("--noise: '" + s + "': LO must not exceed HI");
    n.range = n.hi > n.lo;
    if (!n.range) n.levels = {n.lo};
    return n;
  }
  for (const std::string& item : split(s, ',')) {
    if (item.empty()) bad("--noise: empty item in '" + s + "'");
    const double v = num(item);
    if (std::find(n.levels.begin(), n.levels.end(), v) == n.levels.end()) n.levels.push_back(v);
  }
  n.lo = *std::min_element(n.levels.begin(), n.levels.end());
  n.hi = *std::max_element(n.levels.begin(), n.levels.end());
  return n;
}

std::vector<std::pair<std::string, double>> fits_of(const Axes& axes) {
  std::vector<double> us = unique_in_order(axes.uncertainties);
  if (us.empty()) us = {vspring::FitOptions{}.uncertainty_mm};
  std::vector<std::pair<std::string, double>> f;
  for (const std::string& m : unique_in_order(axes.methods)) {
    if (m == "vspring")
      for (double u : us) f.emplace_back(m, u);
    else
      f.emplace_back(m, kNaN);
  }
  return f;
}

Truth make_truth(std::string name, std::string path, bool label, vspring::TriMesh mesh, double density) {
  Truth t;
  t.name = std::move(name);
  t.path = std::move(path);
  t.label = label;
  t.mesh = std::move(mesh);
  t.ref = std::make_shared<const Reference>(t.mesh, density);
  t.volume_ml = std::abs(vspring::mesh_stats(t.mesh).volume_ml());
  return t;
}

namespace {
/// Drawn points that count less than 1/2, or lie further than max(2 mm,
/// 4 sigma) from the surface, outside every stretch the report names.
int silent_points(const std::vector<vspring::Contour>& input, const vspring::FitResult& r, const vspring::TriMesh& mesh) {
  int silent = 0;
  for (size_t c = 0; c < input.size(); ++c) {
    const std::vector<double> d = vspring::point_surface_distances(mesh, input[c].points);
    const double sigma = c < r.report.contour_uncertainty_mm.size() ? r.report.contour_uncertainty_mm[c] : 0.0;
    const double far = std::max(2.0, 4.0 * sigma);
    for (size_t p = 0; p < d.size(); ++p) {
      const double w = c < r.report.point_weights.size() && p < r.report.point_weights[c].size() ? r.report.point_weights[c][p] : 1.0;
      if (!(w < 0.5 || d[p] > far + 1e-9)) continue;
      const int pi = static_cast<int>(p);
      // A closed contour's stretch may wrap past its end (first > last).
      const auto in = [pi](int first, int last) { return first <= last ? pi >= first && pi <= last : pi >= first || pi <= last; };
      bool named = false;
      for (const vspring::SetAside& a : r.report.set_aside) named = named || (a.index == static_cast<int>(c) && in(a.first_point, a.last_point));
      for (const vspring::NotReached& n : r.report.not_reached)
        named = named || (n.index == static_cast<int>(c) && in(n.first_point, n.last_point));
      if (!named) ++silent;
    }
  }
  return silent;
}
}  // namespace

Fitted run_method(const std::string& method, const std::vector<Contour>& contours, double uncertainty_mm,
                  const RbfSurface& rbf_surface) {
  Fitted f;
  if (method == "rbf") {
    for (const Contour& c : contours)
      if (!c.closed) {
        f.status = "n/a";
        f.note = "the RBF baseline needs closed contours";
        return f;
      }
  }
  const auto t0 = Clock::now();
  try {
    if (method == "rbf") {
      if (!rbf_surface) throw std::invalid_argument("no RBF surface available");
      f.mesh = rbf_surface(contours);
    } else {
      Session s;
      s.contours = contours;
      vspring::FitOptions o;
      o.uncertainty_mm = uncertainty_mm;
      if (method == "laplacian") {
        o.smoothing = vspring::Smoothing::Laplacian;
        o.uncertainty_mm = kLaplacianUncertaintyMm;
      }
      const std::vector<vspring::Contour> input = to_fit_input(s);
      const vspring::FitResult r = vspring::fit_contours(input, o);
      f.mesh = vspring::triangulate(r.mesh);
      f.converged = r.report.converged ? 1 : 0;
      f.iterations = r.report.iterations;
      f.sigma_estimated_mm = r.report.uncertainty_estimated_mm;
      f.set_aside = static_cast<int>(r.report.set_aside.size());
      f.not_reached = static_cast<int>(r.report.not_reached.size());
      f.silent_points = silent_points(input, r, f.mesh);
    }
  } catch (const std::exception& e) {
    f.status = "failed";
    f.note = e.what();
  }
  f.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return f;
}

std::vector<Row> run_convergence(const std::vector<Truth>& truths, const StudyOptions& o) {
  if (truths.empty()) bad("study: no truths");
  if (o.seeds < 1) bad("study: seeds must be >= 1");
  const Axes x = normalised(o.axes);
  struct Job {
    int truth, scheme, count;
    unsigned seed;
    double noise;
    std::string level;               // Row::noise_level
    std::vector<size_t> kinds;       // indices into x.kinds: sigma 0 is the same contours for every kind, cut once
    size_t group, level_index;       // for the order of the rows: (truth, scheme, count, seed), level
  };
  std::vector<Job> jobs;
  std::vector<size_t> all_kinds;
  for (size_t k = 0; k < x.kinds.size(); ++k) all_kinds.push_back(k);
  for (int t = 0; t < static_cast<int>(truths.size()); ++t)
    for (int s : x.schemes)
      for (int c : x.counts)
        for (int k = 1; k <= o.seeds; ++k) {
          const size_t group = jobs.empty() ? 0 : jobs.back().group + 1;
          const unsigned seed = static_cast<unsigned>(k);
          if (x.noise.range) {  // a per-case sigma, drawn from the case's own stream (the same for every kind)
            std::mt19937 rng(static_cast<unsigned>(k) * 1000003u + static_cast<unsigned>(c) * 1009u + static_cast<unsigned>(s));
            const double nz = std::uniform_real_distribution<double>(x.noise.lo, x.noise.hi)(rng);
            for (size_t kind : all_kinds) jobs.push_back({t, s, c, seed, nz, x.noise.text(), {kind}, group, 0});
            continue;
          }
          for (size_t l = 0; l < x.noise.levels.size(); ++l) {
            const double nz = x.noise.levels[l];
            if (nz == 0) {
              jobs.push_back({t, s, c, seed, nz, gnum(nz), all_kinds, group, l});
              continue;
            }
            for (size_t kind : all_kinds) jobs.push_back({t, s, c, seed, nz, gnum(nz), {kind}, group, l});
          }
        }
  const auto fits = fits_of(x);
  EvalOptions eo;
  eo.per_mm2 = o.density;
  eo.dice = o.dice;
  eo.voxel_mm = o.voxel_mm;
  using Key = std::tuple<size_t, size_t, size_t>;  // group, kind, level
  std::vector<std::vector<std::pair<Key, Row>>> results(jobs.size());
  Stage progress(o.progress, "study", static_cast<long>(jobs.size() * fits.size()));
  parallel_for(jobs.size(), resolve_threads(o.threads), [&](size_t i) {
    const Job& j = jobs[i];
    const Truth& t = truths[static_cast<size_t>(j.truth)];
    Row base;
    base.truth = t.name;
    base.scheme = j.scheme;
    base.count = j.count;
    base.seed = j.seed;
    base.noise_mm = j.noise;
    base.noise_level = j.level;
    std::vector<Contour> cs;
    std::string cut_error;
    try {
      cs = cut(t, j.scheme, j.count, j.seed, j.noise, to_kind(x.kinds[j.kinds.front()]), o.noise_corr_mm);
    } catch (const std::exception& e) {
      cut_error = std::string("cannot cut contours: ") + e.what();
    }
    base.contours = static_cast<int>(cs.size());
    base.planes = distinct_planes(cs);
    for (const Contour& c : cs) base.points += static_cast<long>(c.points.size());
    std::vector<Row> done;
    for (const auto& [m, u] : fits) {
      Row r = base;
      r.method = m;
      r.uncertainty_mm = u;
      if (!cut_error.empty()) {
        r.status = "failed";
        r.note = cut_error;
      } else {
        score(t, run_method(m, cs, u, o.rbf_surface), eo, r);
      }
      done.push_back(std::move(r));
      progress.add();
    }
    for (size_t kind : j.kinds)
      for (Row r : done) {
        r.noise_kind = x.kinds[kind];
        results[i].emplace_back(Key{j.group, kind, j.level_index}, std::move(r));
      }
  });
  // Order: truth, scheme, count, seed, then noise kind and level as given, then the fits.
  std::vector<std::pair<Key, Row>> keyed;
  for (auto& r : results) keyed.insert(keyed.end(), std::make_move_iterator(r.begin()), std::make_move_iterator(r.end()));
  std::stable_sort(keyed.begin(), keyed.end(), [](const auto& p, const auto& q) { return p.first < q.first; });
  std::vector<Row> rows;
  rows.reserve(keyed.size());
  for (auto& [k, r] : keyed) rows.push_back(std::move(r));
  return rows;
}

std::vector<PairRow> run_repeatability(const std::vector<Truth>& truths, const StudyOptions& o) {
  if (truths.empty()) bad("study: no truths");
  if (o.users < 2) bad("study: the repeatability study needs at least 2 users");
  const Axes x = normalised(o.axes);
  const int threads = resolve_threads(o.threads);
  const std::vector<std::string>& methods = x.methods;
  const std::pair<double, double> noise{x.noise.lo, x.noise.hi};
  const NoiseKind kind = to_kind(x.kinds.front());
  const double uncertainty = x.uncertainties.front();
  const int users = o.users;
  struct Job {
    int truth, scheme, count, user;  // user 1..N
    unsigned seed;
    double noise;
  };
  struct Recon {
    std::vector<Fitted> by_method;
    std::vector<double> error_mm;  // symmetric mean distance to the truth
  };
  std::vector<Job> jobs;
  for (int t = 0; t < static_cast<int>(truths.size()); ++t)
    for (int s : x.schemes)
      for (int c : x.counts)
        for (int u = 1; u <= users; ++u) {
          const double nz = noise.first + (noise.second - noise.first) * (u - 1) / (users - 1);
          jobs.push_back({t, s, c, u, static_cast<unsigned>(u), nz});
        }
  std::vector<Recon> recon(jobs.size());
  EvalOptions eo;
  eo.per_mm2 = o.density;
  eo.dice = false;
  Stage p1(o.progress, "repeatability: reconstructions", static_cast<long>(jobs.size() * methods.size()));
  parallel_for(jobs.size(), threads, [&](size_t i) {
    const Job& j = jobs[i];
    const Truth& t = truths[static_cast<size_t>(j.truth)];
    std::vector<Contour> cs;
    std::string err;
    try {
      cs = cut(t, j.scheme, j.count, j.seed, j.noise, kind, o.noise_corr_mm);
    } catch (const std::exception& e) {
      err = std::string("cannot cut contours: ") + e.what();
    }
    for (const std::string& m : methods) {
      Fitted f;
      if (!err.empty()) {
        f.status = "failed";
        f.note = err;
      } else {
        f = run_method(m, cs, uncertainty, o.rbf_surface);
      }
      recon[i].error_mm.push_back(f.status == "ok" ? t.ref->evaluate(f.mesh, eo).symmetric.mean : kNaN);
      recon[i].by_method.push_back(std::move(f));
      p1.add();
    }
  });

  // Pairs: jobs of one group are consecutive (users innermost).
  struct PairJob {
    size_t a, b;  // job indices, a < b
    size_t method;
  };
  std::vector<PairJob> pjobs;
  for (size_t g = 0; g < jobs.size(); g += static_cast<size_t>(users))
    for (size_t m = 0; m < methods.size(); ++m)
      for (int u = 0; u < users; ++u)
        for (int v = u + 1; v < users; ++v) pjobs.push_back({g + static_cast<size_t>(u), g + static_cast<size_t>(v), m});
  std::vector<std::array<PairRow, 2>> pairs(pjobs.size());
  Stage p2(o.progress, "repeatability: pairs", static_cast<long>(pjobs.size()));
  parallel_for(pjobs.size(), threads, [&](size_t i) {
    const PairJob& pj = pjobs[i];
    const Job& ja = jobs[pj.a];
    const Job& jb = jobs[pj.b];
    const Fitted& fa = recon[pj.a].by_method[pj.method];
    const Fitted& fb = recon[pj.b].by_method[pj.method];
    std::array<PairRow, 2>& out = pairs[i];
    for (int k = 0; k < 2; ++k) {
      const Job& from = k == 0 ? ja : jb;
      const Job& to = k == 0 ? jb : ja;
      PairRow& r = out[static_cast<size_t>(k)];
      r.truth = truths[static_cast<size_t>(ja.truth)].name;
      r.scheme = ja.scheme;
      r.count = ja.count;
      r.method = methods[pj.method];
      r.from_user = from.user;
      r.to_user = to.user;
      r.from_noise_mm = from.noise;
      r.to_noise_mm = to.noise;
      r.from_seed = from.seed;
      r.to_seed = to.seed;
      r.from_error_mm = recon[k == 0 ? pj.a : pj.b].error_mm[pj.method];
    }
    if (fa.status != "ok" || fb.status != "ok") {
      const Fitted& bad_one = fa.status != "ok" ? fa : fb;
      for (auto& r : out) {
        r.status = bad_one.status;
        r.note = bad_one.note;
      }
    } else {
      out[0].directed = directed_distance(fa.mesh, fb.mesh, o.density);
      out[1].directed = directed_distance(fb.mesh, fa.mesh, o.density);
      const bool closed = vspring::mesh_stats(fa.mesh).closed_manifold && vspring::mesh_stats(fb.mesh).closed_manifold;
      const double d = closed ? dice(fa.mesh, fb.mesh, o.voxel_mm) : kNaN;
      for (auto& r : out) {
        r.status = "ok";
        r.dice = d;
      }
    }
    p2.add();
  });
  std::vector<PairRow> rows;
  for (const auto& pr : pairs) rows.insert(rows.end(), pr.begin(), pr.end());
  // Order: truth, scheme, count, method, from, to (as the jobs, then pairs).
  std::stable_sort(rows.begin(), rows.end(), [&](const PairRow& p, const PairRow& q) {
    auto key = [&](const PairRow& r) {
      size_t t = 0;
      for (size_t k = 0; k < truths.size(); ++k)
        if (truths[k].name == r.truth) t = k;
      size_t m = 0;
      for (size_t k = 0; k < methods.size(); ++k)
        if (methods[k] == r.method) m = k;
      return std::make_tuple(t, r.scheme, r.count, m, r.from_user, r.to_user);
    };
    return key(p) < key(q);
  });
  return rows;
}

std::vector<std::string> notes(const StudyOptions& o) {
  const Axes x = normalised(o.axes);
  std::vector<std::string> out;
  if (!(x.noise.hi > 0)) out.push_back("No noise: every contour point lies on the truth.");
  std::string noise = "Noise (`trusmesh sample`, core/synthetic/shapes.h): ";
  for (size_t i = 0; i < x.kinds.size(); ++i) {
    noise += i ? "; " : "";
    if (x.kinds[i] == "hand")
      noise += "hand = a smooth offset along each contour's in-plane normal, correlated along the arc (correlation "
               "length " + gnum(o.noise_corr_mm) + " mm), plus a per-contour offset; σ is the offset's standard deviation";
    else
      noise += "white = independent in-plane Gaussian noise on every point, σ per in-plane axis";
  }
  if (o.users > 0 && x.noise.range)
    noise += ". The users' σ are evenly spread over " + x.noise.text() + " mm.";
  else
    noise += x.noise.range ? ". σ is drawn per case, uniformly in " + x.noise.text() + " mm." : ".";
  if (x.noise.hi > 0) out.push_back(noise);
  if (std::find(x.methods.begin(), x.methods.end(), "vspring") != x.methods.end()) {
    std::string u = "vspring assumes a contour uncertainty σ of ";
    for (size_t i = 0; i < x.uncertainties.size(); ++i)
      u += (i ? ", " : "") + (std::isnan(x.uncertainties[i]) ? std::string("(estimated from the contours' crossings)") : gnum(x.uncertainties[i]));
    const bool named = x.uncertainties.size() > 1;  // the tables then name each: "vspring σ=0.5", "vspring exact"
    u += std::string(" mm (FitOptions::uncertainty_mm; 0 = exact interpolation") + (named ? ", \"vspring exact\")" : ")");
    if (std::find(x.methods.begin(), x.methods.end(), "laplacian") != x.methods.end())
      u += "; laplacian fits with σ " + gnum(kLaplacianUncertaintyMm) + " (exact springs)";
    out.push_back(u + ".");
  }
  return out;
}

std::vector<std::string> truth_lines(const std::vector<Truth>& truths, double sigma) {
  std::vector<std::string> out;
  for (const Truth& t : truths) {
    char b[512];
    std::snprintf(b, sizeof b, "%s: `%s`, %ld triangles, %.1f mL", t.name.c_str(), t.path.c_str(),
                  static_cast<long>(t.mesh.F.rows()), t.volume_ml);
    std::string line = b;
    if (t.label) {
      char s[96];
      std::snprintf(s, sizeof s, " (surface of label > 0, Gaussian sigma %.2g mm, 1 mm grid)", sigma);
      line += s;
    }
    out.push_back(line);
  }
  return out;
}

std::string plot_title(const std::vector<Row>& rows, const std::vector<Truth>& truths, const Axes& axes) {
  const Axes x = normalised(axes);
  std::string title = truths.size() == 1 ? truths[0].name : std::to_string(truths.size()) + " truths";
  std::string kinds;
  for (size_t k = 0; k < x.kinds.size(); ++k) kinds += (k ? " and " : "") + x.kinds[k];
  if (plot_against_noise(rows))
    title += ", " + kinds + " noise";
  else
    title += x.noise.hi > 0 ? ", " + kinds + " noise " + std::string(x.noise.range ? "" : "σ ") + x.noise.text() + " mm"
                            : ", no noise";
  if (x.counts.size() == 1 && plot_against_noise(rows)) title += ", " + std::to_string(x.counts[0]) + " contours";
  return title;
}

}  // namespace trusmesh::study

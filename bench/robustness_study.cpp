// The figures of docs/validation.md, "Noise and the uncertainty model (issue
// 10)": "How the defaults were chosen" and "Conflicts". Three parts, each a
// set of Markdown tables on stdout; deterministic (fixed seeds, one thread):
//   1. false conflicts: contours cut from one surface (the analytic shapes
//      and the glands) with noise at the
//      stated sigma must report no conflict;
//   2. displaced stretches: the second half of two arcs moved 12 mm outward
//      (without noise, and with hand noise 1 mm on every contour); the fit
//      with conflict handling (default), without it (robust = false, it
//      follows them) and without the two contours (the ideal);
//   3. the alpha sweep: normal_spring 0.15 / 0.5 / 1 at sigma 0.5 and 1, on
//      analytic shapes and on real glands (io::label_surface).
// Truths: the prostate-like shape, a rotated 45 x 35 x 30 mm ellipsoid, a
// lobed BPH-like shape, a 40 mm sphere (core/synthetic/shapes.h, meshed at n = 64);
// contours: scheme 3 (core/study/study.h sample_n_contours).
//   build/bench/robustness_study [--part 1|2|3|all] [--labels DIR]
// (run from the repository root: DIR defaults to ../shared/data/msd-prostate-labels;
// glands that are absent are skipped with a message).
#include "core/study/evaluate.h"
#include "core/session/session.h"
#include "core/synthetic/shapes.h"
#include "core/study/study.h"
#include "io/label_surface.h"
#include "vspring/deform.h"
#include "vspring/mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using trusmesh::Contour;
using trusmesh::NoiseKind;

struct Truth {
  std::string name;
  bool gland = false;
  vspring::TriMesh mesh;
  std::shared_ptr<const trusmesh::Reference> ref;
};

Truth make_truth(std::string name, bool gland, vspring::TriMesh mesh) {
  Truth t;
  t.name = std::move(name);
  t.gland = gland;
  t.mesh = std::move(mesh);
  t.ref = std::make_shared<const trusmesh::Reference>(t.mesh, 2.0);
  return t;
}

std::vector<Truth> analytic_truths() {
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, -1, 2).normalized()).toRotationMatrix();
  trusmesh::StarShape lobed{
      Eigen::Vector3d::Zero(), [](const Eigen::Vector3d& d) {
        // BPH-like: two lateral lobes and a median lobe at the base
        return 19.0 + 3.5 * std::exp(-8 * (d - Eigen::Vector3d(0.8, 0, 0.3).normalized()).squaredNorm()) +
               3.5 * std::exp(-8 * (d - Eigen::Vector3d(-0.8, 0, 0.3).normalized()).squaredNorm()) +
               4.0 * std::exp(-10 * (d - Eigen::Vector3d(0, -0.4, 1).normalized()).squaredNorm());
      }};
  std::vector<Truth> ts;
  ts.push_back(make_truth("prostate-like", false, trusmesh::shape_mesh(trusmesh::prostate_like_shape(), 64)));
  ts.push_back(
      make_truth("ellipsoid", false,
                 trusmesh::shape_mesh(trusmesh::ellipsoid_shape(Eigen::Vector3d::Zero(), {22.5, 17.5, 15}, rot), 64)));
  ts.push_back(make_truth("lobed", false, trusmesh::shape_mesh(lobed, 64)));
  ts.push_back(make_truth("sphere", false,
                          trusmesh::shape_mesh(trusmesh::ellipsoid_shape(Eigen::Vector3d::Zero(), {20, 20, 20}), 64)));
  return ts;
}

std::vector<Truth> gland_truths(const std::string& dir) {
  std::vector<Truth> ts;
  for (const char* stem : {"prostate_00", "prostate_02", "prostate_06", "prostate_14"}) {
    const std::string path = dir + "/" + stem + ".nii.gz";
    if (!std::ifstream(path).good()) {
      std::printf("(skipped %s: not found)\n", path.c_str());
      continue;
    }
    try {
      ts.push_back(make_truth(stem, true, trusmesh::io::label_surface(path, 1.5, 1.0)));
    } catch (const std::exception& e) {
      std::printf("(skipped %s: %s)\n", path.c_str(), e.what());
    }
  }
  return ts;
}

std::vector<Contour> cut(const Truth& t, int count, unsigned seed, double noise, NoiseKind kind) {
  trusmesh::SampleOptions o;
  o.scheme = trusmesh::Scheme::ObliquePartial;
  o.count = count;
  o.seed = seed;
  o.noise_mm = noise;
  o.noise_kind = kind;
  return trusmesh::study::sample_n_contours(t.mesh, o);
}

vspring::FitResult fit(const std::vector<Contour>& cs, const vspring::FitOptions& o) {
  trusmesh::Session s;
  s.contours = cs;
  return vspring::fit_contours(trusmesh::to_fit_input(s), o);
}

trusmesh::Evaluation score(const Truth& t, const vspring::FitResult& r) {
  trusmesh::EvalOptions eo;
  eo.per_mm2 = 2.0;
  eo.dice = false;
  return t.ref->evaluate(vspring::triangulate(r.mesh), eo);
}

double mean_of(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

const char* kind_name(NoiseKind k) { return k == NoiseKind::Hand ? "hand" : "white"; }

// ---------------------------------------------------------------- part 1

void part1(const std::vector<Truth>& shapes) {
  const unsigned seeds[] = {1, 2, 3, 4, 5};
  std::printf("## Part 1: false conflicts\n\n");
  std::printf(
      "30 partial contours (scheme 3) cut from each truth (the four analytic shapes and the\n"
      "four glands) with noise; seeds 1-5; conflicts\n"
      "reported by vspring::fit_contours (FitReport::conflicts, default options but\n"
      "FitOptions::uncertainty_mm = the assumed sigma). Cells: conflicts summed over the 5 seeds.\n"
      "Where the assumed sigma is the noise's, every conflict is false.\n\n");
  std::printf("| noise | assumed σ (mm) |");
  for (const Truth& t : shapes) std::printf(" %s |", t.name.c_str());
  std::printf(" total | fits with a conflict | largest gap (mm) |\n|---|---|");
  for (size_t i = 0; i < shapes.size(); ++i) std::printf("---|");
  std::printf("---|---|---|\n");
  for (NoiseKind kind : {NoiseKind::White, NoiseKind::Hand})
    for (double noise : {0.5, 1.0})
      for (double sigma : {noise, noise == 0.5 ? 1.0 : 0.5}) {
        std::printf("| %s %g | %g%s |", kind_name(kind), noise, sigma, sigma == noise ? " (= noise)" : "");
        int total = 0, with = 0, fits = 0;
        double largest = 0;
        for (const Truth& t : shapes) {
          int n = 0;
          for (unsigned seed : seeds) {
            vspring::FitOptions o;
            o.uncertainty_mm = sigma;
            const vspring::FitResult r = fit(cut(t, 30, seed, noise, kind), o);
            const int c = static_cast<int>(r.report.conflicts.size());
            n += c;
            with += c > 0;
            ++fits;
            for (const auto& k : r.report.conflicts) largest = std::max(largest, k.gap_mm);
          }
          total += n;
          std::printf(" %d |", n);
        }
        if (with)
          std::printf(" %d | %d of %d | %.1f |\n", total, with, fits, largest);
        else
          std::printf(" %d | %d of %d | – |\n", total, with, fits);
        std::fflush(stdout);
      }
  std::printf("\n");
}

// ---------------------------------------------------------------- part 2

constexpr double kDisplacementMm = 12.0;

// Moves the second half (points [P/2, P)) of contour `index` outward by
// kDisplacementMm along its in-plane normal (plane normal x tangent, signed
// to point away from the centroid of all contour points).
void displace(std::vector<Contour>& cs, size_t index, const Eigen::Vector3d& centroid) {
  Contour& c = cs[index];
  const Eigen::Vector3d n = c.plane ? c.plane->normal : Eigen::Vector3d::UnitZ();
  const size_t P = c.points.size();
  std::vector<Eigen::Vector3d> m(P);
  double side = 0;
  for (size_t i = 0; i < P; ++i) {
    const Eigen::Vector3d t = c.points[std::min(i + 1, P - 1)] - c.points[i == 0 ? 0 : i - 1];
    m[i] = n.cross(t).normalized();
    side += m[i].dot(c.points[i] - centroid);
  }
  const double s = side >= 0 ? 1.0 : -1.0;
  for (size_t i = P / 2; i < P; ++i) c.points[i] += s * kDisplacementMm * m[i];
}

// Mean distance of the points of `cs` to the surface of `r`, mm.
double contour_distance(const std::vector<Contour>& cs, const vspring::FitResult& r) {
  const vspring::TriMesh tri = vspring::triangulate(r.mesh);
  std::vector<double> d;
  for (const Contour& c : cs) {
    vspring::Points p(static_cast<Eigen::Index>(c.points.size()), 3);
    for (size_t i = 0; i < c.points.size(); ++i) p.row(static_cast<Eigen::Index>(i)) = c.points[i].transpose();
    for (double x : vspring::point_surface_distances(tri, p)) d.push_back(std::abs(x));
  }
  return mean_of(d);
}

// One table: every shape x seeds 1-3, 30 partial contours with hand noise
// `noise` (0: none), two stretches displaced.
void displaced_table(const std::vector<Truth>& shapes, double noise) {
  const unsigned seeds[] = {1, 2, 3};
  if (noise > 0)
    std::printf("### With hand noise σ %g mm on every contour (fits at the default σ 1 mm)\n\n", noise);
  else
    std::printf("### Without noise\n\n");
  std::printf(
      "| shape | seed | H follow | H robust | H ideal | robust / follow | target | mean robust / ideal | "
      "agree robust / ideal | w displaced (id 1, id 16) | w undisplaced half (1, 16) | conflicts (on displaced) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  int met = 0, cases = 0;
  double agree_max = 0;
  for (const Truth& t : shapes)
    for (unsigned seed : seeds) {
      std::vector<Contour> cs = cut(t, 30, seed, noise, NoiseKind::Hand);
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      long np = 0;
      for (const Contour& c : cs)
        for (const auto& p : c.points) centroid += p, ++np;
      centroid /= static_cast<double>(np);
      const size_t bad[2] = {0, cs.size() / 2};
      for (size_t b : bad) displace(cs, b, centroid);
      std::vector<Contour> agreeing;
      for (size_t i = 0; i < cs.size(); ++i)
        if (i != bad[0] && i != bad[1]) agreeing.push_back(cs[i]);

      const vspring::FitResult robust = fit(cs, vspring::FitOptions{});
      vspring::FitOptions fo;
      fo.robust = false;
      const vspring::FitResult follow = fit(cs, fo);
      const vspring::FitResult ideal = fit(agreeing, vspring::FitOptions{});
      const auto er = score(t, robust), ef = score(t, follow), ei = score(t, ideal);
      const double agree = contour_distance(agreeing, robust), agree_ideal = contour_distance(agreeing, ideal);
      agree_max = std::max(agree_max, agree);

      if (robust.report.point_weights.size() != cs.size()) throw std::runtime_error("no point weights in the report");
      double w_moved[2], w_kept[2];
      std::set<int> bad_ids;
      for (int k = 0; k < 2; ++k) {
        const auto& w = robust.report.point_weights[bad[k]];
        const size_t half = w.size() / 2;
        w_moved[k] = mean_of(std::vector<double>(w.begin() + static_cast<long>(half), w.end()));
        w_kept[k] = mean_of(std::vector<double>(w.begin(), w.begin() + static_cast<long>(half)));
        bad_ids.insert(cs[bad[k]].id);
      }
      if (bad_ids != std::set<int>{1, 16}) throw std::runtime_error("unexpected contour ids");
      int on_bad = 0;
      for (const auto& k : robust.report.conflicts) on_bad += bad_ids.count(k.downweighted) > 0;
      const double ratio = er.symmetric.max / ef.symmetric.max;
      const bool ok = ratio <= 0.5;
      met += ok;
      ++cases;
      std::printf(
          "| %s | %u | %.2f | %.2f | %.2f | %.2f | %s | %.3f / %.3f | %.3f / %.3f | %.2f, %.2f | %.2f, %.2f | %zu (%d) "
          "|\n",
          t.name.c_str(), seed, ef.symmetric.max, er.symmetric.max, ei.symmetric.max, ratio, ok ? "met" : "**not met**",
          er.symmetric.mean, ei.symmetric.mean, agree, agree_ideal, w_moved[0], w_moved[1], w_kept[0], w_kept[1],
          robust.report.conflicts.size(), on_bad);
      std::fflush(stdout);
    }
  std::printf(
      "\nTarget H robust <= H follow / 2 met in %d of %d cases; agreeing contours at most %.3f mm (mean) from the "
      "robust fit.\n\n",
      met, cases, agree_max);
}

void part2(const std::vector<Truth>& shapes) {
  std::printf("## Part 2: displaced stretches\n\n");
  std::printf(
      "30 partial contours (scheme 3); the second half of contours at positions 1 and 16 (ids 1 and\n"
      "16, on different planes) moved %.0f mm outward along the in-plane normal (a step at the\n"
      "midpoint). Fits at default options (σ 1 mm, robust): \"robust\"; with robust = false:\n"
      "\"follow\"; default options without the two contours: \"ideal\". H: Hausdorff distance to the\n"
      "truth (mm); mean: mean symmetric distance to the truth (mm); agree: mean distance of the\n"
      "28 other contours' points to the fit (mm); w: mean robust weight (FitReport::point_weights)\n"
      "of each displaced stretch (its moved points) and of its undisplaced half; conflicts:\n"
      "reported, and how many name a displaced contour as the one down-weighted.\n"
      "Target (issue 10): H robust <= H follow / 2.\n\n",
      kDisplacementMm);
  displaced_table(shapes, 0.0);
  displaced_table(shapes, 1.0);
}

// ---------------------------------------------------------------- part 3

void part3(const std::vector<Truth>& shapes, const std::string& labels) {
  std::vector<Truth> glands = gland_truths(labels);
  const unsigned seeds[] = {1, 2};
  const double alphas[] = {0.15, 0.5, 1.0};
  const double sigmas[] = {0.0, 0.5, 1.0};
  const double noises[] = {0.0, 1.0};
  std::printf("## Part 3: the alpha sweep\n\n");
  std::printf(
      "20 partial contours (scheme 3), seeds 1-2, clean and white noise 1 mm; default options but\n"
      "normal_spring α and uncertainty_mm σ (0: exact interpolation, at α 0.5 only). The internal energy's weight is α "
      "λ, λ = 10 /mm\n"
      "(kMembranePerAlpha), so α 0.15 / 0.5 / 1 is λ 3 / 10 / 20 at the default α 0.5.\n"
      "Cells: mean symmetric distance to the truth (mm), mean over the truths and seeds.\n");
  std::printf("Analytic shapes: %zu; glands (%s, io::label_surface(path, 1.5, 1.0)): %zu.\n\n", shapes.size(),
              labels.c_str(), glands.size());
  std::vector<const Truth*> all;
  for (const Truth& t : shapes) all.push_back(&t);
  for (const Truth& t : glands) all.push_back(&t);
  // mean[truth][noise][alpha][sigma]
  std::vector<double> cell(all.size() * 2 * 3 * 3, 0.0);
  auto at = [&](size_t t, int n, int a, int s) -> double& { return cell[((t * 2 + n) * 3 + a) * 3 + s]; };
  for (size_t ti = 0; ti < all.size(); ++ti)
    for (int ni = 0; ni < 2; ++ni)
      for (unsigned seed : seeds) {
        const std::vector<Contour> cs = cut(*all[ti], 20, seed, noises[ni], NoiseKind::White);
        for (int ai = 0; ai < 3; ++ai)
          for (int si = 0; si < 3; ++si) {
            if (sigmas[si] == 0 && alphas[ai] != 0.5) continue;  // exact: alpha hardly matters
            vspring::FitOptions o;
            o.normal_spring = alphas[ai];
            o.uncertainty_mm = sigmas[si];
            at(ti, ni, ai, si) += score(*all[ti], fit(cs, o)).symmetric.mean / static_cast<double>(std::size(seeds));
          }
      }
  auto pooled = [&](bool gland, int n, int a, int s) {
    std::vector<double> v;
    for (size_t t = 0; t < all.size(); ++t)
      if (all[t]->gland == gland) v.push_back(at(t, n, a, s));
    return mean_of(v);
  };
  auto cellf = [](double v) {
    char b[32];
    if (std::isnan(v))
      std::snprintf(b, sizeof b, "–");
    else
      std::snprintf(b, sizeof b, "%.3f", v);
    return std::string(b);
  };
  std::printf(
      "| α | σ (mm) | shapes, clean | shapes, white 1 | glands, clean | glands, white 1 "
      "|\n|---|---|---|---|---|---|\n");
  for (int ai = 0; ai < 3; ++ai)
    for (int si = 0; si < 3; ++si)
      if (sigmas[si] != 0 || alphas[ai] == 0.5)
        std::printf("| %g | %g | %s | %s | %s | %s |\n", alphas[ai], sigmas[si],
                    cellf(pooled(false, 0, ai, si)).c_str(), cellf(pooled(false, 1, ai, si)).c_str(),
                    cellf(pooled(true, 0, ai, si)).c_str(), cellf(pooled(true, 1, ai, si)).c_str());
  std::printf("\nPer truth (mean over seeds), clean / white 1:\n\n| α | σ (mm) |");
  for (const Truth* t : all) std::printf(" %s |", t->name.c_str());
  std::printf("\n|---|---|");
  for (size_t i = 0; i < all.size(); ++i) std::printf("---|");
  std::printf("\n");
  for (int ai = 0; ai < 3; ++ai)
    for (int si = 0; si < 3; ++si) {
      if (sigmas[si] == 0 && alphas[ai] != 0.5) continue;
      std::printf("| %g | %g |", alphas[ai], sigmas[si]);
      for (size_t t = 0; t < all.size(); ++t) std::printf(" %.3f / %.3f |", at(t, 0, ai, si), at(t, 1, ai, si));
      std::printf("\n");
    }
  std::printf("\n");
}

int usage(const char* why) {
  std::fprintf(stderr, "robustness_study: %s\nusage: robustness_study [--part 1|2|3|all] [--labels DIR]\n", why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string part = "all";
  std::string labels = "../shared/data/msd-prostate-labels";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--part" || a == "--labels") && i + 1 < argc) {
      (a == "--part" ? part : labels) = argv[++i];
    } else if (a == "-h" || a == "--help") {
      std::printf("usage: robustness_study [--part 1|2|3|all] [--labels DIR]\n");
      return 0;
    } else {
      return usage(("unknown or incomplete argument: " + a).c_str());
    }
  }
  if (part != "1" && part != "2" && part != "3" && part != "all")
    return usage(("--part must be 1, 2, 3 or all, not " + part).c_str());
  const auto t0 = std::chrono::steady_clock::now();
  std::string cmd = "build/bench/robustness_study";
  for (int i = 1; i < argc; ++i) cmd += std::string(" ") + argv[i];
  std::printf("# Robustness study (issue 10)\n\n`%s`\n\n", cmd.c_str());
  try {
    const std::vector<Truth> shapes = analytic_truths();
    auto timed = [](auto&& run) {
      const std::clock_t c0 = std::clock();
      run();
      std::printf("(CPU time of this part: %.0f s)\n\n", static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    };
    if (part == "1" || part == "all") timed([&] {
      std::vector<Truth> truths = shapes;  // the analytic shapes and, where the data are here, four glands
      for (Truth& g : gland_truths(labels)) truths.push_back(std::move(g));
      part1(truths);
    });
    if (part == "2" || part == "all") timed([&] { part2(shapes); });
    if (part == "3" || part == "all") timed([&] { part3(shapes, labels); });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "robustness_study: %s\n", e.what());
    return 1;
  }
  std::printf("Wall time %.0f s, CPU time %.0f s (one thread).\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              static_cast<double>(std::clock()) / CLOCKS_PER_SEC);
  return 0;
}

// core/study.cpp — CSV, Markdown and gnuplot output of a validation study.
#include "core/study.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

namespace trusmesh::study {
namespace {

std::string num(double v, int digits = 3) {
  if (!std::isfinite(v)) return "";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string md_cell(const std::string& s) {
  std::string o;
  for (char c : s) o += c == '|' ? std::string("\\|") : std::string(1, c);
  return o;
}

/// "0.23 ± 0.05" (sd omitted for a single value), "—" if nothing.
std::string pm(const MeanSd& m, int digits = 2) {
  if (m.n == 0) return "—";
  if (m.n == 1 || !std::isfinite(m.sd)) return num(m.mean, digits);
  return num(m.mean, digits) + " ± " + num(m.sd, digits);
}

const std::vector<std::string> kMethodOrder = {"vspring", "laplacian", "rbf"};

int method_rank(const std::string& m) {
  const auto it = std::find(kMethodOrder.begin(), kMethodOrder.end(), m);
  return it == kMethodOrder.end() ? 100 : static_cast<int>(it - kMethodOrder.begin());
}

/// (scheme, method) series in a fixed order: scheme, then method rank, then name.
std::vector<std::pair<int, std::string>> series_of(const std::vector<Row>& rows) {
  std::set<std::tuple<int, int, std::string>> s;
  for (const Row& r : rows) s.insert({r.scheme, method_rank(r.method), r.method});
  std::vector<std::pair<int, std::string>> out;
  for (const auto& [scheme, rank, method] : s) out.emplace_back(scheme, method);
  return out;
}

std::vector<int> counts_of(const std::vector<Row>& rows) {
  std::set<int> s;
  for (const Row& r : rows) s.insert(r.count);
  return {s.begin(), s.end()};
}

std::vector<std::string> truths_of(const std::vector<Row>& rows) {
  std::vector<std::string> t;
  for (const Row& r : rows)
    if (std::find(t.begin(), t.end(), r.truth) == t.end()) t.push_back(r.truth);
  return t;
}

using Pick = std::function<double(const Row&)>;

MeanSd collect(const std::vector<const Row*>& rows, const Pick& pick) {
  std::vector<double> v;
  for (const Row* r : rows)
    if (r->status == "ok") v.push_back(pick(*r));
  return mean_sd(v);
}

std::vector<const Row*> select(const std::vector<Row>& rows, int scheme, int count, const std::string& method,
                               const std::string* truth) {
  std::vector<const Row*> out;
  for (const Row& r : rows)
    if (r.scheme == scheme && r.count == count && r.method == method && (!truth || r.truth == *truth)) out.push_back(&r);
  return out;
}

bool any_finite(const std::vector<Row>& rows, const Pick& pick) {
  for (const Row& r : rows)
    if (r.status == "ok" && std::isfinite(pick(r))) return true;
  return false;
}

std::string series_title(int scheme, const std::string& method) {
  return "scheme " + std::to_string(scheme) + " " + method;
}

void pivot(std::ostringstream& md, const std::vector<Row>& rows, const std::string& title, const Pick& pick, int digits) {
  const auto series = series_of(rows);
  md << "### " << title << "\n\n| contours |";
  for (const auto& [s, m] : series) md << " " << s << " " << m << " |";
  md << "\n|---:|";
  for (size_t i = 0; i < series.size(); ++i) md << "---:|";
  md << "\n";
  for (int c : counts_of(rows)) {
    md << "| " << c << " |";
    for (const auto& [s, m] : series) {
      const auto sel = select(rows, s, c, m, nullptr);
      bool na = !sel.empty();
      for (const Row* r : sel) na = na && r->status == "n/a";
      md << " " << (na ? std::string("n/a") : pm(collect(sel, pick), digits)) << " |";
    }
    md << "\n";
  }
  md << "\n";
}

void long_table(std::ostringstream& md, const std::vector<Row>& rows, const std::string* truth) {
  const bool dice = any_finite(rows, [](const Row& r) { return r.dice; });
  md << "| scheme | contours | method | ok / n/a / failed | mean (mm) | p95 (mm) | Hausdorff (mm) |"
     << (dice ? " Dice |" : "") << " volume diff (%) | watertight | fit (ms) |\n";
  md << "|---:|---:|:---|:---:|---:|---:|---:|" << (dice ? "---:|" : "") << "---:|:---:|---:|\n";
  for (const auto& [s, m] : series_of(rows)) {
    for (int c : counts_of(rows)) {
      const auto sel = select(rows, s, c, m, truth);
      if (sel.empty()) continue;
      int ok = 0, na = 0, failed = 0, tight = 0;
      for (const Row* r : sel) {
        ok += r->status == "ok";
        na += r->status == "n/a";
        failed += r->status == "failed";
        tight += r->status == "ok" && r->watertight == 1;
      }
      md << "| " << s << " | " << c << " | " << m << " | " << ok << " / " << na << " / " << failed << " | ";
      if (ok == 0) {
        md << "— | — | — |" << (dice ? " — |" : "") << " — | — | — |\n";
        continue;
      }
      md << pm(collect(sel, [](const Row& r) { return r.mean; })) << " | "
         << pm(collect(sel, [](const Row& r) { return r.p95; })) << " | "
         << pm(collect(sel, [](const Row& r) { return r.hausdorff; })) << " | ";
      if (dice) md << pm(collect(sel, [](const Row& r) { return r.dice; }), 4) << " | ";
      md << pm(collect(sel, [](const Row& r) { return r.volume_diff_pct; }), 1) << " | " << tight << "/" << ok << " | "
         << num(collect(sel, [](const Row& r) { return r.fit_ms; }).mean, 0) << " |\n";
    }
  }
  md << "\n";
}

}  // namespace

std::vector<Contour> sample_n_contours(const vspring::TriMesh& truth, const SampleOptions& options) {
  std::vector<Contour> cs = sample_contours(truth, options);
  if (cs.size() > static_cast<size_t>(options.count)) cs.resize(static_cast<size_t>(options.count));
  return cs;
}

int distinct_planes(const std::vector<Contour>& contours) {
  std::vector<const Plane*> seen;
  int n = 0;
  for (const Contour& c : contours) {
    if (!c.plane) {
      ++n;
      continue;
    }
    bool dup = false;
    for (const Plane* p : seen)
      if (p->origin == c.plane->origin && p->normal == c.plane->normal) dup = true;
    if (!dup) {
      seen.push_back(&*c.plane);
      ++n;
    }
  }
  return n;
}

MeanSd mean_sd(const std::vector<double>& values) {
  MeanSd m;
  double s = 0;
  for (double v : values)
    if (std::isfinite(v)) {
      s += v;
      ++m.n;
    }
  if (m.n == 0) return m;
  m.mean = s / m.n;
  if (m.n < 2) {
    m.sd = 0;
    return m;
  }
  double q = 0;
  for (double v : values)
    if (std::isfinite(v)) q += (v - m.mean) * (v - m.mean);
  m.sd = std::sqrt(q / (m.n - 1));
  return m;
}

std::string rows_csv(const std::vector<Row>& rows) {
  std::ostringstream o;
  o << "truth,scheme,count,seed,method,noise_mm,status,contours,planes,points,mean_mm,p25_mm,p50_mm,p75_mm,p95_mm,"
       "hausdorff_mm,truth_to_mesh_mean_mm,truth_to_mesh_max_mm,mesh_to_truth_mean_mm,mesh_to_truth_max_mm,dice,"
       "volume_truth_ml,volume_mesh_ml,volume_diff_pct,watertight,self_intersections,fit_ms,note\n";
  for (const Row& r : rows) {
    o << csv_field(r.truth) << ',' << r.scheme << ',' << r.count << ',' << r.seed << ',' << csv_field(r.method) << ','
      << num(r.noise_mm, 3) << ',' << r.status << ',' << r.contours << ',' << r.planes << ',' << r.points << ','
      << num(r.mean, 4) << ',' << num(r.p25, 4) << ',' << num(r.p50, 4) << ',' << num(r.p75, 4) << ',' << num(r.p95, 4)
      << ',' << num(r.hausdorff, 4) << ',' << num(r.truth_to_mesh_mean, 4) << ',' << num(r.truth_to_mesh_max, 4) << ','
      << num(r.mesh_to_truth_mean, 4) << ',' << num(r.mesh_to_truth_max, 4) << ',' << num(r.dice, 5) << ','
      << num(r.volume_truth_ml, 3) << ',' << num(r.volume_mesh_ml, 3) << ',' << num(r.volume_diff_pct, 2) << ','
      << (r.watertight < 0 ? std::string() : std::to_string(r.watertight)) << ','
      << (r.self_intersections < 0 ? std::string() : std::to_string(r.self_intersections)) << ',' << num(r.fit_ms, 1)
      << ',' << csv_field(r.note) << '\n';
  }
  return o.str();
}

std::string study_markdown(const std::vector<Row>& rows, const RunInfo& info) {
  std::ostringstream md;
  int ok = 0, na = 0, failed = 0;
  for (const Row& r : rows) {
    ok += r.status == "ok";
    na += r.status == "n/a";
    failed += r.status == "failed";
  }
  const std::vector<std::string> truths = truths_of(rows);
  md << "# trusmesh study\n\n";
  if (!info.command.empty()) md << "```sh\n" << info.command << "\n```\n\n";
  md << rows.size() << " cases (" << ok << " ok, " << na << " n/a, " << failed << " failed) on " << truths.size()
     << (truths.size() == 1 ? " truth" : " truths") << ", " << info.threads << (info.threads == 1 ? " thread" : " threads")
     << ", " << num(info.wall_s, 1) << " s wall time" << (info.version.empty() ? "" : ", trusmesh " + info.version)
     << ".\n\n";
  if (!info.truth_lines.empty()) {
    md << "Truths:\n\n";
    for (const std::string& t : info.truth_lines) md << "- " << t << "\n";
    md << "\n";
  }
  md << "Scores are symmetric surface distances between the fitted surface and the truth (dense area-weighted samples on "
        "both, pooled; Hausdorff = largest), in mm. Cells: mean ± sample sd over all "
     << (truths.size() > 1 ? "truths and seeds" : "seeds") << " (sd omitted for a single case); n/a: the method does not "
        "apply (the RBF baseline needs closed contours).\n\n";
  md << "## Convergence\n\n";
  pivot(md, rows, "Mean distance (mm)", [](const Row& r) { return r.mean; }, 2);
  pivot(md, rows, "95th percentile (mm)", [](const Row& r) { return r.p95; }, 2);
  pivot(md, rows, "Hausdorff distance (mm)", [](const Row& r) { return r.hausdorff; }, 2);
  if (any_finite(rows, [](const Row& r) { return r.dice; }))
    pivot(md, rows, "Dice", [](const Row& r) { return r.dice; }, 3);
  pivot(md, rows, "Volume difference (%)", [](const Row& r) { return r.volume_diff_pct; }, 1);
  md << "## All scores by scheme, number of contours and method\n\n";
  long_table(md, rows, nullptr);
  if (truths.size() > 1) {
    md << "## Per truth (sd over seeds)\n\n";
    for (const std::string& t : truths) {
      md << "### " << md_cell(t) << "\n\n";
      long_table(md, rows, &t);
    }
  }
  if (failed) {
    md << "## Failed cases\n\n| truth | scheme | contours | seed | method | note |\n|:---|---:|---:|---:|:---|:---|\n";
    for (const Row& r : rows)
      if (r.status == "failed")
        md << "| " << md_cell(r.truth) << " | " << r.scheme << " | " << r.count << " | " << r.seed << " | " << r.method
           << " | " << md_cell(r.note) << " |\n";
    md << "\n";
  }
  return md.str();
}

std::vector<std::string> series_titles(const std::vector<Row>& rows) {
  std::vector<std::string> t;
  for (const auto& [s, m] : series_of(rows)) t.push_back(series_title(s, m));
  return t;
}

std::string plot_data(const std::vector<Row>& rows) {
  std::ostringstream o;
  bool first = true;
  for (const auto& [s, m] : series_of(rows)) {
    if (!first) o << "\n\n";
    first = false;
    o << "# " << series_title(s, m) << "\n# count mean_mm sd hausdorff_mm sd\n";
    int lines = 0;
    for (int c : counts_of(rows)) {
      const auto sel = select(rows, s, c, m, nullptr);
      const MeanSd a = collect(sel, [](const Row& r) { return r.mean; });
      const MeanSd b = collect(sel, [](const Row& r) { return r.hausdorff; });
      if (a.n == 0) continue;
      o << c << ' ' << num(a.mean, 5) << ' ' << num(a.sd, 5) << ' ' << num(b.mean, 5) << ' ' << num(b.sd, 5) << '\n';
      ++lines;
    }
    if (lines == 0) o << "NaN NaN NaN NaN NaN\n";  // keeps the block index of a series without data
  }
  return o.str();
}

std::string plot_script(const std::vector<Row>& rows, const std::string& data_path, const std::string& png_path,
                        const std::string& title) {
  auto q = [](const std::string& s) {
    std::string o = "'";
    for (char c : s) o += c == '\'' ? std::string("''") : std::string(1, c);
    return o + "'";
  };
  const auto series = series_of(rows);
  // Colour by scheme, dash and point type by method.
  const char* colours[] = {"#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e"};
  std::ostringstream g;
  g << "set terminal pngcairo size 1100,440 font 'Sans,10'\n"
    << "set output " << q(png_path) << "\n"
    << "set multiplot layout 1,2 title " << q(title) << "\n"
    << "set logscale y\nset grid ytics mytics xtics lc rgb '#dddddd'\nset key top right font ',9'\n"
    << "set xlabel 'number of contours'\n";
  for (int panel = 0; panel < 2; ++panel) {
    g << "set title " << q(panel == 0 ? "mean surface distance (mean over cases)" : "Hausdorff distance (mean over cases)")
      << "\nset ylabel " << q(panel == 0 ? "mm" : "mm") << "\n";
    g << "plot ";
    for (size_t i = 0; i < series.size(); ++i) {
      const int scheme = series[i].first;
      const int rank = std::min(method_rank(series[i].second), 3);
      const int dash = rank + 1;
      const int pt = std::vector<int>{7, 5, 9, 13}[static_cast<size_t>(rank)];
      g << (i ? ", \\\n     " : "") << q(data_path) << " index " << i << " using 1:" << (panel == 0 ? 2 : 4)
        << " with linespoints lw 2 dt " << dash << " pt " << pt << " ps 0.8 lc rgb '"
        << colours[static_cast<size_t>(std::max(0, scheme - 1) % 5)] << "' title " << q(series_title(scheme, series[i].second));
    }
    g << "\n";
  }
  g << "unset multiplot\nunset output\n";
  return g.str();
}

std::string pairs_csv(const std::vector<PairRow>& rows) {
  std::ostringstream o;
  o << "truth,scheme,count,method,from_user,to_user,from_noise_mm,to_noise_mm,from_seed,to_seed,status,mean_mm,p25_mm,"
       "p50_mm,p75_mm,p95_mm,hausdorff_mm,dice,from_error_mm,note\n";
  for (const PairRow& r : rows) {
    const bool ok = r.status == "ok";
    auto v = [ok](double x) { return ok ? num(x, 4) : std::string(); };
    o << csv_field(r.truth) << ',' << r.scheme << ',' << r.count << ',' << csv_field(r.method) << ',' << r.from_user << ','
      << r.to_user << ',' << num(r.from_noise_mm, 3) << ',' << num(r.to_noise_mm, 3) << ',' << r.from_seed << ','
      << r.to_seed << ',' << r.status << ',' << v(r.directed.mean) << ',' << v(r.directed.p25) << ',' << v(r.directed.p50)
      << ',' << v(r.directed.p75) << ',' << v(r.directed.p95) << ',' << v(r.directed.max) << ',' << num(r.dice, 5) << ','
      << num(r.from_error_mm, 4) << ',' << csv_field(r.note) << '\n';
  }
  return o.str();
}

std::string repeatability_markdown(const std::vector<PairRow>& rows, const RunInfo& info) {
  std::ostringstream md;
  md << "# trusmesh study: repeatability\n\n";
  if (!info.command.empty()) md << "```sh\n" << info.command << "\n```\n\n";
  md << rows.size() << " ordered pairs, " << info.threads << (info.threads == 1 ? " thread" : " threads") << ", "
     << num(info.wall_s, 1) << " s wall time" << (info.version.empty() ? "" : ", trusmesh " + info.version) << ".\n\n";
  if (!info.truth_lines.empty()) {
    md << "Truths:\n\n";
    for (const std::string& t : info.truth_lines) md << "- " << t << "\n";
    md << "\n";
  }
  md << "Each simulated user cuts the same truth with different random planes (own seed) and draws with their own "
        "in-plane noise; their reconstructions are compared pairwise. Distances are directed (samples on one user's "
        "surface, distance to the other's; Hausdorff = the largest), so N users give N(N-1) pairs; Dice is symmetric "
        "(each unordered pair counted twice). Cells: mean ± sd over the ordered pairs, mm (Dice: fraction), as in the "
        "seed paper's Table 1.\n\n";

  std::vector<std::string> truths;
  std::set<std::tuple<int, int, int, std::string>> groups;  // scheme, count, method rank, method
  for (const PairRow& r : rows) {
    if (std::find(truths.begin(), truths.end(), r.truth) == truths.end()) truths.push_back(r.truth);
    groups.insert({r.scheme, r.count, method_rank(r.method), r.method});
  }
  using PPick = std::function<double(const PairRow&)>;
  const std::vector<std::pair<std::string, PPick>> stats = {
      {"Hausdorff (mm)", [](const PairRow& r) { return r.directed.max; }},
      {"Dice", [](const PairRow& r) { return r.dice; }},
      {"mean (mm)", [](const PairRow& r) { return r.directed.mean; }},
      {"25th percentile (mm)", [](const PairRow& r) { return r.directed.p25; }},
      {"50th percentile (mm)", [](const PairRow& r) { return r.directed.p50; }},
      {"75th percentile (mm)", [](const PairRow& r) { return r.directed.p75; }},
      {"95th percentile (mm)", [](const PairRow& r) { return r.directed.p95; }},
  };
  for (const auto& [scheme, count, rank, method] : groups) {
    md << "## Scheme " << scheme << ", " << count << " contours, " << method << "\n\n| statistic |";
    for (const auto& t : truths) md << " " << md_cell(t) << " |";
    md << "\n|:---|";
    for (size_t i = 0; i < truths.size(); ++i) md << "---:|";
    md << "\n";
    auto group_rows = [&, scheme = scheme, count = count, method = method](const std::string& t) {
      std::vector<const PairRow*> out;
      for (const PairRow& r : rows)
        if (r.truth == t && r.scheme == scheme && r.count == count && r.method == method) out.push_back(&r);
      return out;
    };
    for (const auto& [name, pick] : stats) {
      md << "| " << name << " |";
      for (const auto& t : truths) {
        std::vector<double> v;
        bool na = true;
        for (const PairRow* r : group_rows(t)) {
          na = na && r->status == "n/a";
          if (r->status == "ok") v.push_back(pick(*r));
        }
        const auto rs = group_rows(t);
        md << " " << (rs.empty() ? std::string("—") : na ? std::string("n/a") : pm(mean_sd(v), name == "Dice" ? 4 : 3))
           << " |";
      }
      md << "\n";
    }
    // Users: noise, seed, error against the truth (from the pairs they start).
    md << "| users: noise σ (mm) / seed / mean error vs truth (mm) |";
    for (const auto& t : truths) {
      std::map<int, const PairRow*> users;
      for (const PairRow* r : group_rows(t)) users.emplace(r->from_user, r);
      std::string cell;
      for (const auto& [u, r] : users)
        cell += (cell.empty() ? "" : "; ") + num(r->from_noise_mm, 2) + " / " + std::to_string(r->from_seed) + " / " +
                (std::isfinite(r->from_error_mm) ? num(r->from_error_mm, 2) : std::string("—"));
      md << " " << (cell.empty() ? "—" : cell) << " |";
    }
    md << "\n\n";
  }
  return md.str();
}

}  // namespace trusmesh::study

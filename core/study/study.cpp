// core/study/study.cpp — CSV, Markdown and gnuplot output of a validation study.
#include "core/study/study.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

namespace trusmesh::study {

std::string gnum(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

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
const std::vector<std::string> kKindOrder = {"white", "hand"};

int rank_in(const std::vector<std::string>& order, const std::string& m) {
  const auto it = std::find(order.begin(), order.end(), m);
  return it == order.end() ? 100 : static_cast<int>(it - order.begin());
}
int method_rank(const std::string& m) { return rank_in(kMethodOrder, m); }

std::string level_of(const Row& r) { return r.noise_level.empty() ? gnum(r.noise_mm) : r.noise_level; }

/// The sigma of a level ("0.5" -> 0.5; "0.5..1" -> 0.5).
double level_value(const std::string& level) {
  try {
    return std::stod(level);
  } catch (const std::exception&) {
    return 0;
  }
}

bool same_u(double a, double b) { return std::isnan(a) ? std::isnan(b) : a == b; }

/// A fitted method: its name and (vspring) the uncertainty it assumed.
struct Fit {
  std::string method;
  double u = kNaN;
  bool operator==(const Fit& o) const { return method == o.method && same_u(u, o.u); }
};
Fit fit_of(const Row& r) { return {r.method, r.uncertainty_mm}; }

/// Method rank, then for one method: uncertainty > 0 ascending, 0 (exact), none.
auto fit_key(const Fit& f) {
  const int sub = std::isnan(f.u) ? 2 : f.u == 0 ? 1 : 0;
  return std::make_tuple(method_rank(f.method), f.method, sub, std::isnan(f.u) ? 0.0 : f.u);
}

/// A noise condition: kind and level.
struct Cond {
  std::string kind, level;
  bool operator==(const Cond& o) const { return kind == o.kind && level == o.level; }
};
Cond cond_of(const Row& r) { return {r.noise_kind, level_of(r)}; }
auto cond_key(const Cond& c) { return std::make_tuple(rank_in(kKindOrder, c.kind), c.kind, level_value(c.level), c.level); }
std::string cond_title(const Cond& c) { return c.kind + " noise σ " + c.level + " mm"; }

/// Distinct values of `of(row)` over the rows, sorted by `key`.
template <class T, class Of, class Key>
std::vector<T> distinct(const std::vector<Row>& rows, const Of& of, const Key& key) {
  std::vector<T> out;
  for (const Row& r : rows) {
    T v = of(r);
    if (std::find(out.begin(), out.end(), v) == out.end()) out.push_back(std::move(v));
  }
  std::stable_sort(out.begin(), out.end(), [&](const T& a, const T& b) { return key(a) < key(b); });
  return out;
}

std::vector<Fit> fits_of(const std::vector<Row>& rows) { return distinct<Fit>(rows, fit_of, fit_key); }
std::vector<Cond> conds_of(const std::vector<Row>& rows) { return distinct<Cond>(rows, cond_of, cond_key); }
std::vector<std::string> kinds_of(const std::vector<Row>& rows) {
  return distinct<std::string>(
      rows, [](const Row& r) { return r.noise_kind; },
      [](const std::string& k) { return std::make_tuple(rank_in(kKindOrder, k), k); });
}
std::vector<std::string> levels_of(const std::vector<Row>& rows) {
  return distinct<std::string>(rows, level_of, [](const std::string& l) { return std::make_tuple(level_value(l), l); });
}
std::vector<int> schemes_of(const std::vector<Row>& rows) {
  return distinct<int>(rows, [](const Row& r) { return r.scheme; }, [](int s) { return s; });
}
std::vector<int> counts_of(const std::vector<Row>& rows) {
  return distinct<int>(rows, [](const Row& r) { return r.count; }, [](int c) { return c; });
}

/// More than one vspring uncertainty among the rows.
bool several_uncertainties(const std::vector<Row>& rows) {
  std::vector<double> us;
  for (const Row& r : rows)
    if (r.method == "vspring" && std::find_if(us.begin(), us.end(), [&](double u) { return same_u(u, r.uncertainty_mm); }) == us.end())
      us.push_back(r.uncertainty_mm);
  return us.size() > 1;
}

std::string fit_label(const Fit& f, bool several) {
  if (f.method == "vspring" && several && std::isnan(f.u)) return "vspring σ estimated";
  if (f.method != "vspring" || !several || std::isnan(f.u)) return f.method;
  return f.u == 0 ? "vspring exact" : "vspring σ=" + gnum(f.u);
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

/// Which rows: every field that is set (non-zero, non-null) must match.
struct Sel {
  int scheme = 0, count = 0;
  const Fit* fit = nullptr;
  const Cond* cond = nullptr;
  const std::string* kind = nullptr;
  const std::string* truth = nullptr;
};

std::vector<const Row*> select(const std::vector<Row>& rows, const Sel& s) {
  std::vector<const Row*> out;
  for (const Row& r : rows) {
    if ((s.scheme && r.scheme != s.scheme) || (s.count && r.count != s.count)) continue;
    if ((s.fit && !(fit_of(r) == *s.fit)) || (s.cond && !(cond_of(r) == *s.cond))) continue;
    if ((s.kind && r.noise_kind != *s.kind) || (s.truth && r.truth != *s.truth)) continue;
    out.push_back(&r);
  }
  return out;
}

/// "n/a" if every selected case is n/a, else mean ± sd of the ok ones.
std::string cell(const std::vector<const Row*>& sel, const Pick& pick, int digits) {
  bool na = !sel.empty();
  for (const Row* r : sel) na = na && r->status == "n/a";
  return na ? std::string("n/a") : pm(collect(sel, pick), digits);
}

bool any_finite(const std::vector<Row>& rows, const Pick& pick) {
  for (const Row& r : rows)
    if (r.status == "ok" && std::isfinite(pick(r))) return true;
  return false;
}

/// Rows: contours; columns: scheme × method (those that occur); only the
/// rows of `cond` when given.
void pivot(std::ostringstream& md, const std::vector<Row>& rows, const std::string& title, const Pick& pick, int digits,
           const Cond* cond = nullptr) {
  const bool several = several_uncertainties(rows);
  std::vector<std::pair<int, Fit>> columns;
  for (int s : schemes_of(rows))
    for (const Fit& f : fits_of(rows))
      if (!select(rows, {s, 0, &f}).empty()) columns.emplace_back(s, f);
  md << "### " << title << "\n\n| contours |";
  for (const auto& [s, f] : columns) md << " " << s << " " << fit_label(f, several) << " |";
  md << "\n|---:|";
  for (size_t i = 0; i < columns.size(); ++i) md << "---:|";
  md << "\n";
  for (int c : counts_of(rows)) {
    md << "| " << c << " |";
    for (const auto& [s, f] : columns) md << " " << cell(select(rows, {s, c, &f, cond}), pick, digits) << " |";
    md << "\n";
  }
  md << "\n";
}

/// Rows: [scheme ×] [count ×] noise kind × sigma; columns: the methods.
void noise_table(std::ostringstream& md, const std::vector<Row>& rows, const std::string& title, const Pick& pick,
                 int digits) {
  const bool several = several_uncertainties(rows);
  const std::vector<int> schemes = schemes_of(rows), counts = counts_of(rows);
  const std::vector<Fit> fits = fits_of(rows);
  const bool by_scheme = schemes.size() > 1, by_count = counts.size() > 1;
  md << "### " << title << "\n\n|" << (by_scheme ? " scheme |" : "") << (by_count ? " contours |" : "") << " noise | σ (mm) |";
  for (const Fit& f : fits) md << " " << fit_label(f, several) << " |";
  md << "\n|" << (by_scheme ? "---:|" : "") << (by_count ? "---:|" : "") << ":---|---:|";
  for (size_t i = 0; i < fits.size(); ++i) md << "---:|";
  md << "\n";
  for (int s : schemes)
    for (int c : counts)
      for (const Cond& cond : conds_of(rows)) {
        if (select(rows, {s, c, nullptr, &cond}).empty()) continue;
        md << "|";
        if (by_scheme) md << " " << s << " |";
        if (by_count) md << " " << c << " |";
        md << " " << cond.kind << " | " << md_cell(cond.level) << " |";
        for (const Fit& f : fits) md << " " << cell(select(rows, {s, c, &f, &cond}), pick, digits) << " |";
        md << "\n";
      }
  md << "\n";
}

void long_table(std::ostringstream& md, const std::vector<Row>& rows, const std::string* truth) {
  const bool dice = any_finite(rows, [](const Row& r) { return r.dice; });
  const bool several = several_uncertainties(rows);
  const std::vector<Cond> conds = conds_of(rows);
  const bool by_cond = conds.size() > 1;
  md << "| scheme | contours |" << (by_cond ? " noise | σ (mm) |" : "")
     << " method | ok / n/a / failed | mean (mm) | p95 (mm) | Hausdorff (mm) |" << (dice ? " Dice |" : "")
     << " volume diff (%) | watertight | fit (ms) |\n";
  md << "|---:|---:|" << (by_cond ? ":---|---:|" : "") << ":---|:---:|---:|---:|---:|" << (dice ? "---:|" : "")
     << "---:|:---:|---:|\n";
  for (int s : schemes_of(rows))
    for (const Cond& cond : conds)
      for (const Fit& f : fits_of(rows))
        for (int c : counts_of(rows)) {
          Sel q{s, c, &f, &cond};
          q.truth = truth;
          const auto sel = select(rows, q);
          if (sel.empty()) continue;
          int ok = 0, na = 0, failed = 0, tight = 0;
          for (const Row* r : sel) {
            ok += r->status == "ok";
            na += r->status == "n/a";
            failed += r->status == "failed";
            tight += r->status == "ok" && r->watertight == 1;
          }
          md << "| " << s << " | " << c << " | ";
          if (by_cond) md << cond.kind << " | " << md_cell(cond.level) << " | ";
          md << fit_label(f, several) << " | " << ok << " / " << na << " / " << failed << " | ";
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
  md << "\n";
}

/// One line of the plot.
struct Series {
  int scheme = 0, count = 0;  ///< count: against the noise only
  Fit fit;
  Cond cond;                  ///< against the number of contours: the condition; against the noise: kind only
  size_t fit_index = 0, group_index = 0;  ///< for the line style
  std::string title;
  std::string legend;         ///< against the noise: the legend's title (fit, kind)
};

/// The series that have at least one scored case.
std::vector<Series> plot_series(const std::vector<Row>& rows) {
  auto scored = [](const std::vector<const Row*>& sel) {
    return std::any_of(sel.begin(), sel.end(), [](const Row* r) { return r->status == "ok"; });
  };
  const bool several = several_uncertainties(rows);
  const std::vector<int> schemes = schemes_of(rows), counts = counts_of(rows);
  const std::vector<Fit> fits = fits_of(rows);
  std::vector<Series> out;
  if (plot_against_noise(rows)) {
    const std::vector<std::string> kinds = kinds_of(rows);
    for (int s : schemes)
      for (int c : counts)
        for (size_t k = 0; k < kinds.size(); ++k)
          for (size_t i = 0; i < fits.size(); ++i) {
            Sel q{s, c, &fits[i]};
            q.kind = &kinds[k];
            if (!scored(select(rows, q))) continue;
            Series x;
            x.scheme = s;
            x.count = c;
            x.fit = fits[i];
            x.cond.kind = kinds[k];
            x.fit_index = i;
            x.group_index = k;
            x.legend = fit_label(fits[i], several) + ", " + kinds[k];
            x.title = x.legend;
            if (schemes.size() > 1) x.title += ", scheme " + std::to_string(s);
            if (counts.size() > 1) x.title += ", " + std::to_string(c) + " contours";
            out.push_back(x);
          }
    return out;
  }
  const std::vector<Cond> conds = conds_of(rows);
  for (int s : schemes)
    for (size_t k = 0; k < conds.size(); ++k)
      for (size_t i = 0; i < fits.size(); ++i) {
        if (!scored(select(rows, {s, 0, &fits[i], &conds[k]}))) continue;
        Series x;
        x.scheme = s;
        x.fit = fits[i];
        x.cond = conds[k];
        x.fit_index = i;
        // Colour by scheme (one noise condition), else by condition.
        x.group_index = conds.size() > 1 ? k : static_cast<size_t>(std::max(0, s - 1));
        x.title = "scheme " + std::to_string(s) + " " + fit_label(fits[i], several);
        if (conds.size() > 1) x.title += ", " + cond_title(conds[k]);
        out.push_back(x);
      }
  return out;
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

namespace {
/// An integer, or empty where it is unknown (< 0).
std::string opt_int(int v) { return v < 0 ? std::string() : std::to_string(v); }
}  // namespace

std::string rows_csv(const std::vector<Row>& rows) {
  std::ostringstream o;
  o << "truth,scheme,count,seed,method,noise_mm,noise_kind,uncertainty_mm,status,contours,planes,points,mean_mm,p25_mm,"
       "p50_mm,p75_mm,p95_mm,hausdorff_mm,truth_to_mesh_mean_mm,truth_to_mesh_max_mm,mesh_to_truth_mean_mm,"
       "mesh_to_truth_max_mm,dice,volume_truth_ml,volume_mesh_ml,volume_diff_pct,watertight,self_intersections,fit_ms,converged,iterations,sigma_estimated_mm,set_aside,not_reached,silent_points,note\n";
  for (const Row& r : rows) {
    o << csv_field(r.truth) << ',' << r.scheme << ',' << r.count << ',' << r.seed << ',' << csv_field(r.method) << ','
      << num(r.noise_mm, 3) << ',' << csv_field(r.noise_kind) << ',' << num(r.uncertainty_mm, 3) << ',' << r.status << ','
      << r.contours << ',' << r.planes << ',' << r.points << ',' << num(r.mean, 4) << ',' << num(r.p25, 4) << ','
      << num(r.p50, 4) << ',' << num(r.p75, 4) << ',' << num(r.p95, 4) << ',' << num(r.hausdorff, 4) << ','
      << num(r.truth_to_mesh_mean, 4) << ',' << num(r.truth_to_mesh_max, 4) << ',' << num(r.mesh_to_truth_mean, 4) << ','
      << num(r.mesh_to_truth_max, 4) << ',' << num(r.dice, 5) << ',' << num(r.volume_truth_ml, 3) << ','
      << num(r.volume_mesh_ml, 3) << ',' << num(r.volume_diff_pct, 2) << ','
      << (r.watertight < 0 ? std::string() : std::to_string(r.watertight)) << ','
      << (r.self_intersections < 0 ? std::string() : std::to_string(r.self_intersections)) << ',' << num(r.fit_ms, 1)
      << ',' << opt_int(r.converged) << ',' << opt_int(r.iterations) << ',' << num(r.sigma_estimated_mm, 3) << ','
      << opt_int(r.set_aside) << ',' << opt_int(r.not_reached) << ',' << opt_int(r.silent_points)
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
  for (const std::string& n : info.notes) md << n << "\n\n";
  md << "Scores are symmetric surface distances between the fitted surface and the truth (dense area-weighted samples on "
        "both, pooled; Hausdorff = largest), in mm. Cells: mean ± sample sd over all "
     << (truths.size() > 1 ? "truths and seeds" : "seeds") << " (sd omitted for a single case); n/a: the method does not "
        "apply (the RBF baseline needs closed contours).\n\n";
  const Pick mean = [](const Row& r) { return r.mean; };
  const Pick haus = [](const Row& r) { return r.hausdorff; };
  const Pick dice = [](const Row& r) { return r.dice; };
  const bool has_dice = any_finite(rows, dice);
  const std::vector<Cond> conds = conds_of(rows);
  if (conds.size() > 1) {
    md << "## Noise\n\n";
    noise_table(md, rows, "Mean distance (mm)", mean, 2);
    noise_table(md, rows, "Hausdorff distance (mm)", haus, 2);
    if (has_dice) noise_table(md, rows, "Dice", dice, 3);
    if (counts_of(rows).size() > 1) {
      md << "## Convergence\n\n";
      for (const Cond& c : conds) pivot(md, rows, "Mean distance (mm), " + cond_title(c), mean, 2, &c);
    }
  } else {
    md << "## Convergence\n\n";
    pivot(md, rows, "Mean distance (mm)", mean, 2);
    pivot(md, rows, "95th percentile (mm)", [](const Row& r) { return r.p95; }, 2);
    pivot(md, rows, "Hausdorff distance (mm)", haus, 2);
    if (has_dice) pivot(md, rows, "Dice", dice, 3);
    pivot(md, rows, "Volume difference (%)", [](const Row& r) { return r.volume_diff_pct; }, 1);
  }
  md << "## All scores by scheme, number of contours" << (conds.size() > 1 ? ", noise" : "") << " and method\n\n";
  long_table(md, rows, nullptr);
  if (truths.size() > 1) {
    md << "## Per truth (sd over seeds)\n\n";
    for (const std::string& t : truths) {
      md << "### " << md_cell(t) << "\n\n";
      long_table(md, rows, &t);
    }
  }
  if (failed) {
    const bool several = several_uncertainties(rows);
    md << "## Failed cases\n\n| truth | scheme | contours | seed | noise | method | note |\n"
          "|:---|---:|---:|---:|:---|:---|:---|\n";
    for (const Row& r : rows)
      if (r.status == "failed")
        md << "| " << md_cell(r.truth) << " | " << r.scheme << " | " << r.count << " | " << r.seed << " | " << r.noise_kind
           << " " << md_cell(level_of(r)) << " | " << fit_label(fit_of(r), several) << " | " << md_cell(r.note) << " |\n";
    md << "\n";
  }
  return md.str();
}

bool plot_against_noise(const std::vector<Row>& rows) { return levels_of(rows).size() > 1; }

std::vector<std::string> series_titles(const std::vector<Row>& rows) {
  std::vector<std::string> t;
  for (const Series& s : plot_series(rows)) t.push_back(s.title);
  return t;
}

std::string plot_data(const std::vector<Row>& rows) {
  const bool by_noise = plot_against_noise(rows);
  const std::vector<Cond> conds = conds_of(rows);
  std::ostringstream o;
  bool first = true;
  for (const Series& s : plot_series(rows)) {
    if (!first) o << "\n\n";
    first = false;
    o << "# " << s.title << "\n# " << (by_noise ? "noise_mm" : "count") << " mean_mm sd hausdorff_mm sd\n";
    int lines = 0;
    auto line = [&](double x, const std::vector<const Row*>& sel) {
      const MeanSd a = collect(sel, [](const Row& r) { return r.mean; });
      const MeanSd b = collect(sel, [](const Row& r) { return r.hausdorff; });
      if (a.n == 0) return;
      o << gnum(x) << ' ' << num(a.mean, 5) << ' ' << num(a.sd, 5) << ' ' << num(b.mean, 5) << ' ' << num(b.sd, 5) << '\n';
      ++lines;
    };
    if (by_noise) {
      for (const Cond& c : conds)
        if (c.kind == s.cond.kind) line(level_value(c.level), select(rows, {s.scheme, s.count, &s.fit, &c}));
    } else {
      for (int c : counts_of(rows)) line(c, select(rows, {s.scheme, c, &s.fit, &s.cond}));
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
  const std::vector<Series> series = plot_series(rows);
  // Against the contours: colour by scheme (or noise condition), dash and
  // point type by method. Against the noise: colour and point type by
  // method, dash by noise kind.
  const std::vector<std::string> colours = {"#1b9e77", "#d95f02", "#7570b3", "#e7298a",
                                            "#66a61e", "#e6ab02", "#a6761d", "#666666"};
  const std::vector<int> points = {7, 5, 9, 13, 11, 3, 1, 2};
  const char* panel_titles[] = {"mean surface distance (mean over cases)", "Hausdorff distance (mean over cases)"};
  std::ostringstream g;
  g << "set encoding utf8\n";
  if (!plot_against_noise(rows)) {
    g << "set terminal pngcairo size 1100,440 font 'Sans,10'\n"
      << "set output " << q(png_path) << "\n"
      << "set multiplot layout 1,2 title " << q(title) << "\n"
      << "set logscale y\nset grid ytics mytics xtics lc rgb '#dddddd'\nset key top right font ',9'\n"
      << "set xlabel 'number of contours'\n";
    for (int panel = 0; panel < 2; ++panel) {
      g << "set title " << q(panel_titles[panel]) << "\nset ylabel 'mm'\n";
      g << "plot ";
      for (size_t i = 0; i < series.size(); ++i) {
        const Series& s = series[i];
        g << (i ? ", \\\n     " : "") << q(data_path) << " index " << i << " using 1:" << (panel == 0 ? 2 : 4)
          << " with linespoints lw 2 dt " << s.fit_index % 5 + 1 << " pt " << points[s.fit_index % points.size()]
          << " ps 0.8 lc rgb '" << colours[s.group_index % colours.size()] << "' title " << q(s.title);
      }
      g << "\n";
    }
    g << "unset multiplot\nunset output\n";
    return g.str();
  }

  // Against the noise: one row of two panels per (scheme, count), one
  // shared legend below (fit x noise kind).
  std::vector<std::pair<int, int>> groups;
  std::vector<std::pair<size_t, size_t>> entries;  // (kind, fit) in legend order
  std::vector<std::string> entry_titles;
  for (const Series& s : series) {
    if (std::find(groups.begin(), groups.end(), std::make_pair(s.scheme, s.count)) == groups.end())
      groups.emplace_back(s.scheme, s.count);
    if (std::find(entries.begin(), entries.end(), std::make_pair(s.group_index, s.fit_index)) == entries.end()) {
      entries.emplace_back(s.group_index, s.fit_index);
      entry_titles.push_back(s.legend);
    }
  }
  const bool several_schemes = schemes_of(rows).size() > 1;
  size_t per_column = 0;  // fits per noise kind: one legend column per kind
  for (const auto& e : entries)
    per_column = std::max<size_t>(per_column, static_cast<size_t>(std::count_if(
                                                  entries.begin(), entries.end(), [&](const auto& f) { return f.first == e.first; })));
  const int title_h = 36, panel_h = 320, legend_h = 24 + 18 * static_cast<int>(std::max<size_t>(per_column, 1));
  const int height = title_h + panel_h * static_cast<int>(groups.size()) + legend_h;
  auto frac = [&](int px) { return num(static_cast<double>(px) / height, 4); };
  auto style = [&](size_t kind, size_t fit) {
    return " with linespoints lw 2 dt " + std::to_string(kind % 5 + 1) + " pt " +
           std::to_string(points[fit % points.size()]) + " ps 0.8 lc rgb '" + colours[fit % colours.size()] + "'";
  };
  g << "set terminal pngcairo size 1100," << height << " font 'Sans,10'\n"
    << "set output " << q(png_path) << "\n"
    << "set multiplot title " << q(title) << "\n"
    << "set logscale y\nset grid ytics mytics xtics lc rgb '#dddddd'\nunset key\n"
    << "set xlabel 'noise σ (mm)'\nset ylabel 'mm'\nset offsets graph 0.03, graph 0.03, 0, 0\n";
  for (size_t r = 0; r < groups.size(); ++r) {
    std::string where;
    if (groups.size() > 1)
      where = std::string(", ") + (several_schemes ? "scheme " + std::to_string(groups[r].first) + ", " : "") +
              std::to_string(groups[r].second) + " contours";
    for (int panel = 0; panel < 2; ++panel) {
      g << "set origin " << (panel == 0 ? "0" : "0.5") << "," << frac(legend_h + panel_h * static_cast<int>(groups.size() - 1 - r))
        << "\nset size 0.5," << frac(panel_h) << "\nset title " << q(panel_titles[panel] + where) << "\nplot ";
      bool first = true;
      for (size_t i = 0; i < series.size(); ++i) {
        const Series& s = series[i];
        if (s.scheme != groups[r].first || s.count != groups[r].second) continue;
        g << (first ? "" : ", \\\n     ") << q(data_path) << " index " << i << " using 1:" << (panel == 0 ? 2 : 4)
          << style(s.group_index, s.fit_index) << " notitle";
        first = false;
      }
      g << "\n";
    }
  }
  // The legend: an empty plot of the styles.
  g << "set origin 0,0\nset size 1," << frac(legend_h) << "\nunset title\nunset xlabel\nunset ylabel\nunset logscale y\n"
    << "unset border\nunset tics\nunset grid\nset offsets 0, 0, 0, 0\nset xrange [0:1]\nset yrange [0:1]\n"
    << "set key center center vertical maxrows " << std::max<size_t>(per_column, 1) << " font ',9' samplen 3\nplot ";
  for (size_t e = 0; e < entries.size(); ++e)
    g << (e ? ", \\\n     " : "") << "NaN" << style(entries[e].first, entries[e].second) << " title " << q(entry_titles[e]);
  g << "\nunset multiplot\nunset output\n";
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

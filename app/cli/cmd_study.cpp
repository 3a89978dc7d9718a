// `trusmesh study (--truth T.stl | --label L.nii.gz ...) --schemes 1,2,3
// --counts 5:40:5 --seeds K [--methods vspring,laplacian,rbf]
// [--noise MM[,MM...] | --noise LO..HI] [--noise-kind white,hand]
// [--noise-corr MM] [--uncertainty MM[,MM...]] [--dice] -o DIR`: the
// validation study of the seed paper's Sec. 3.2 (Figs. 12-13) against
// baselines. For every truth x scheme x count x seed x noise kind x noise
// sigma the truth is cut into `count` contours (core/study.h
// sample_n_contours; --noise-kind and --noise-corr as in `trusmesh sample`),
// each method fits them, and the fit is scored against the truth
// (core/evaluate.h). A noise range LO..HI draws one sigma per case instead.
// Writes DIR/study.csv (one row per case and fit), DIR/study.md (mean ± sd
// tables; pivoted by noise kind x sigma when there is more than one noise
// condition), DIR/study.png (gnuplot: against the number of contours, or
// against the noise sigma when there is more than one; DIR/study_plot.{dat,gp}
// re-draw it).
//
// `--repeat-users N` switches to the repeatability mode of the seed's Table 1:
// per truth x scheme x count (default scheme 3, 20 contours), N simulated
// users (seeds 1..N, noise evenly spread over --noise LO..HI, default
// 0.5..1 mm, one --noise-kind) reconstruct the same truth; every ordered
// pair of their surfaces is compared (directed distances, Dice). Writes
// DIR/repeatability.{csv,md}.
//
// Methods: vspring (vspring::fit_contours, default options, once per
// --uncertainty sigma: FitOptions::uncertainty_mm, default the fit's
// hand-drawn default), laplacian (the same with Smoothing::Laplacian, and
// uncertainty 0: the exact springs, so that the baseline does not change
// with the uncertainty model), rbf (io::rbf_surface; closed contours only,
// n/a otherwise). Cases run on a pool of std::thread workers (one per core by
// default); progress goes to stderr.
#include "app/cli/commands.h"
#include "app/cli/validators.h"

#include "app/cli/truth.h"
#include "core/evaluate.h"
#include "core/mesh_check.h"
#include "core/rbf_surface.h"
#include "core/session.h"
#include "core/shapes.h"
#include "core/study.h"
#include "core/surface_distance.h"
#include "core/voxelize.h"
#include "io/atomic_file.h"
#include "io/iso_surface.h"
#include "vspring/deform.h"
#include "vspring/validate.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace trusmesh::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct StudyArgs {
  std::vector<std::string> truths, labels;
  std::string schemes = "1,2,3";
  std::string counts = "5:40:5";
  int seeds = 3;
  std::string methods = "vspring,laplacian,rbf";
  std::string noise = "0";
  std::vector<std::string> noise_kinds = {"white"};
  double noise_corr = 5.0;
  std::vector<double> uncertainties;  ///< empty: the fit's default
  bool dice = false;
  double density = 2.0;
  double voxel = 0.25;
  double label_sigma = 1.5;
  int threads = 0;
  int repeat_users = 0;
  std::string out;
  CLI::Option* schemes_opt = nullptr;
  CLI::Option* counts_opt = nullptr;
  CLI::Option* noise_opt = nullptr;
  CLI::Option* kinds_opt = nullptr;
  CLI::Option* uncertainty_opt = nullptr;
};

/// The uncertainty of the laplacian baseline's fits: exact springs, as before
/// the uncertainty model (the baseline does not take one).
constexpr double kLaplacianUncertaintyMm = 0.0;

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument(what); }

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

int to_int(const std::string& s, const std::string& option) {
  try {
    size_t used = 0;
    const int v = std::stoi(s, &used);
    if (used != s.size()) throw std::invalid_argument(s);
    return v;
  } catch (const std::exception&) {
    bad(option + ": '" + s + "' is not an integer");
  }
}

/// "5,10,20" or "5:40:5" (first:last:step) or a mix "5,10:30:10".
std::vector<int> int_list(const std::string& s, const std::string& option) {
  std::vector<int> out;
  for (const std::string& item : split(s, ',')) {
    if (item.empty()) bad(option + ": empty item in '" + s + "'");
    const std::vector<std::string> r = split(item, ':');
    if (r.size() == 1) {
      out.push_back(to_int(r[0], option));
    } else if (r.size() == 2 || r.size() == 3) {
      const int a = to_int(r[0], option), b = to_int(r[1], option), step = r.size() == 3 ? to_int(r[2], option) : 1;
      if (step <= 0 || b < a) bad(option + ": '" + item + "' is not first:last:step with first <= last, step > 0");
      for (int v = a; v <= b; v += step) out.push_back(v);
    } else {
      bad(option + ": '" + item + "' is not a number or first:last:step");
    }
  }
  return out;
}

std::string gnum(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

/// The --noise axis: a list of sigmas, or one range LO..HI (LO < HI) from
/// which each case draws its own sigma.
struct NoiseSpec {
  std::vector<double> levels;  ///< list: distinct, in the order given
  bool range = false;
  double lo = 0, hi = 0;       ///< range; for a list the smallest and largest level
  /// As the command line takes it: "0,0.5,1" or "0.5..1".
  std::string text() const {
    if (range) return gnum(lo) + ".." + gnum(hi);
    std::string t;
    for (double v : levels) t += (t.empty() ? "" : ",") + gnum(v);
    return t;
  }
};

/// "0.7", "0,0.5,1" or "0.5..1".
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

template <class T>
std::vector<T> unique_in_order(const std::vector<T>& v) {
  std::vector<T> out;
  for (const T& x : v)
    if (std::find(out.begin(), out.end(), x) == out.end()) out.push_back(x);
  return out;
}

NoiseKind to_kind(const std::string& k) { return k == "hand" ? NoiseKind::Hand : NoiseKind::White; }

std::vector<std::string> parse_methods(const std::string& s) {
  std::vector<std::string> methods;
  for (const std::string& m : split(s, ',')) {
    if (m != "vspring" && m != "laplacian" && m != "rbf") bad("--methods: unknown method '" + m + "' (use vspring, laplacian, rbf)");
    if (std::find(methods.begin(), methods.end(), m) == methods.end()) methods.push_back(m);
  }
  return methods;
}

std::string quote(const std::string& s) {
  if (!s.empty() && s.find_first_of(" '\"\\$`*?&;|<>()") == std::string::npos) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string fmt_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  char b[32];
  if (t >= 3600)
    std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else
    std::snprintf(b, sizeof b, "%ld:%02ld", t / 60, t % 60);
  return b;
}

/// Cases done of total, elapsed, ETA on stderr: a rewritten line on a
/// terminal, otherwise a line every 10 % or 15 s.
class Progress {
 public:
  Progress(std::string what, long total) : what_(std::move(what)), total_(total), tty_(::isatty(2)), start_(Clock::now()) {}
  void add(long n) {
    std::lock_guard<std::mutex> lock(m_);
    done_ += n;
    const double el = seconds();
    const bool last = done_ >= total_;
    const bool due = tty_ ? el - printed_ >= 0.25 : (el - printed_ >= 15 || done_ * 10 / total_ != last_decile_);
    if (!due && !last) return;
    printed_ = el;
    last_decile_ = done_ * 10 / std::max(1L, total_);
    const double eta = done_ > 0 ? el * static_cast<double>(total_ - done_) / static_cast<double>(done_) : NAN;
    char line[200];
    std::snprintf(line, sizeof line, "%s: %ld/%ld cases (%.0f %%), elapsed %s, ETA %s", what_.c_str(), done_, total_,
                  100.0 * static_cast<double>(done_) / static_cast<double>(std::max(1L, total_)), fmt_duration(el).c_str(),
                  fmt_duration(eta).c_str());
    if (tty_)
      std::cerr << "\r" << line << "   " << (last ? "\n" : "") << std::flush;
    else
      std::cerr << line << std::endl;
  }
  double seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  std::string what_;
  long total_, done_ = 0, last_decile_ = 0;
  bool tty_;
  Clock::time_point start_;
  double printed_ = -1e9;
  std::mutex m_;
};

/// Runs job(i) for i in [0, n) on `threads` workers. The first exception a
/// job lets through is rethrown after all workers stopped.
template <class Job>
void parallel_for(size_t n, int threads, const Job& job) {
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex em;
  auto worker = [&] {
    for (;;) {
      const size_t i = next++;
      if (i >= n) return;
      try {
        job(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(em);
        if (!error) error = std::current_exception();
        next = n;
      }
    }
  };
  std::vector<std::thread> pool;
  const int t = std::max(1, std::min<int>(threads, static_cast<int>(n)));
  for (int k = 1; k < t; ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

struct Truth {
  std::string name, path;
  bool label = false;
  vspring::TriMesh mesh;
  std::unique_ptr<Reference> ref;
  double volume_ml = 0;
};

struct Fitted {
  std::string status = "ok", note;
  vspring::TriMesh mesh;
  double ms = 0;
};

/// Fits the contours by `method`; vspring assumes contour uncertainty
/// `uncertainty_mm` (FitOptions::uncertainty_mm), the other methods ignore it.
Fitted run_method(const std::string& method, const std::vector<Contour>& contours, double uncertainty_mm) {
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
      f.mesh = io::rbf_surface(contours);
    } else {
      Session s;
      s.contours = contours;
      vspring::FitOptions o;
      o.uncertainty_mm = uncertainty_mm;
      if (method == "laplacian") {
        o.smoothing = vspring::Smoothing::Laplacian;
        o.uncertainty_mm = kLaplacianUncertaintyMm;
      }
      f.mesh = vspring::triangulate(vspring::fit_contours(to_fit_input(s), o).mesh);
    }
  } catch (const std::exception& e) {
    f.status = "failed";
    f.note = e.what();
  }
  f.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return f;
}

void score(const Truth& t, const Fitted& f, const EvalOptions& eo, study::Row& r) {
  r.status = f.status;
  r.note = f.note;
  r.fit_ms = f.ms;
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
  return study::sample_n_contours(t.mesh, o);
}

/// The study's axes, parsed and checked.
struct Axes {
  std::vector<int> schemes, counts;
  std::vector<std::string> methods;
  NoiseSpec noise;
  std::vector<std::string> kinds;       ///< "white", "hand": distinct, in the order given
  std::vector<double> uncertainties;    ///< vspring's: distinct, in the order given
};

/// The fits of one set of contours: (method, uncertainty), vspring once per
/// uncertainty, the others once (uncertainty NaN: they take none).
std::vector<std::pair<std::string, double>> fits_of(const Axes& x) {
  std::vector<std::pair<std::string, double>> f;
  for (const std::string& m : x.methods) {
    if (m == "vspring")
      for (double u : x.uncertainties) f.emplace_back(m, u);
    else
      f.emplace_back(m, study::kNaN);
  }
  return f;
}

/// Paragraphs for study.md / repeatability.md: the noise model and the fits' uncertainties.
std::vector<std::string> notes(const StudyArgs& a, const Axes& x) {
  std::vector<std::string> out;
  if (!(x.noise.hi > 0)) out.push_back("No noise: every contour point lies on the truth.");
  std::string noise = "Noise (`trusmesh sample`, core/shapes.h): ";
  for (size_t i = 0; i < x.kinds.size(); ++i) {
    noise += i ? "; " : "";
    if (x.kinds[i] == "hand")
      noise += "hand = a smooth offset along each contour's in-plane normal, correlated along the arc (correlation "
               "length " + gnum(a.noise_corr) + " mm), plus a per-contour offset; σ is the offset's standard deviation";
    else
      noise += "white = independent in-plane Gaussian noise on every point, σ per in-plane axis";
  }
  if (a.repeat_users > 0 && x.noise.range)
    noise += ". The users' σ are evenly spread over " + x.noise.text() + " mm.";
  else
    noise += x.noise.range ? ". σ is drawn per case, uniformly in " + x.noise.text() + " mm." : ".";
  if (x.noise.hi > 0) out.push_back(noise);
  if (std::find(x.methods.begin(), x.methods.end(), "vspring") != x.methods.end()) {
    std::string u = "vspring assumes a contour uncertainty σ of ";
    for (size_t i = 0; i < x.uncertainties.size(); ++i) u += (i ? ", " : "") + gnum(x.uncertainties[i]);
    const bool named = x.uncertainties.size() > 1;  // the tables then name each: "vspring σ=0.5", "vspring exact"
    u += std::string(" mm (FitOptions::uncertainty_mm; 0 = exact interpolation") + (named ? ", \"vspring exact\")" : ")");
    if (std::find(x.methods.begin(), x.methods.end(), "laplacian") != x.methods.end())
      u += "; laplacian fits with σ " + gnum(kLaplacianUncertaintyMm) + " (exact springs)";
    out.push_back(u + ".");
  }
  return out;
}

/// The command line that reproduces this run (canonical form).
std::string command_line(const StudyArgs& a, const Axes& x) {
  const std::vector<int>& schemes = x.schemes;
  const std::vector<int>& counts = x.counts;
  std::ostringstream c;
  c << "trusmesh study";
  if (!a.truths.empty()) {
    c << " --truth";
    for (const auto& t : a.truths) c << " " << quote(t);
  }
  if (!a.labels.empty()) {
    c << " --label";
    for (const auto& t : a.labels) c << " " << quote(t);
  }
  auto join = [](const std::vector<int>& v) {
    std::string s;
    for (int x : v) s += (s.empty() ? "" : ",") + std::to_string(x);
    return s;
  };
  c << " --schemes " << join(schemes) << " --counts " << join(counts);
  if (a.repeat_users > 0)
    c << " --repeat-users " << a.repeat_users;
  else
    c << " --seeds " << a.seeds;
  c << " --methods " << a.methods;
  c << " --noise " << x.noise.text();
  if (x.kinds != std::vector<std::string>{"white"}) {
    c << " --noise-kind ";
    for (size_t i = 0; i < x.kinds.size(); ++i) c << (i ? "," : "") << x.kinds[i];
  }
  if (a.noise_corr != 5.0 && std::find(x.kinds.begin(), x.kinds.end(), "hand") != x.kinds.end())
    c << " --noise-corr " << gnum(a.noise_corr);
  if (a.uncertainty_opt && a.uncertainty_opt->count() > 0) {
    c << " --uncertainty ";
    for (size_t i = 0; i < x.uncertainties.size(); ++i) c << (i ? "," : "") << gnum(x.uncertainties[i]);
  }
  if (a.dice) c << " --dice";
  if (a.density != 2.0) c << " --density " << a.density;
  if (a.voxel != 0.25) c << " --voxel " << a.voxel;
  if (!a.labels.empty() && a.label_sigma != 1.5) c << " --label-sigma " << a.label_sigma;
  c << " -o " << quote(a.out);
  return c.str();
}

/// Runs gnuplot on `script`; returns an empty string or why it failed.
std::string run_gnuplot(const std::string& script, const std::string& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::string prog = "gnuplot";
  std::vector<char*> argv = {prog.data(), const_cast<char*>(script.c_str()), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "gnuplot", &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return "cannot run gnuplot (" + std::string(std::strerror(rc)) + "; install gnuplot-nox)";
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return "gnuplot did not finish";
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127) return "gnuplot not found (install gnuplot-nox)";
    return "gnuplot failed (see " + log + ")";
  }
  return "";
}

void prepare_output_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw io::FileError(dir, "cannot create the output folder" + (ec ? ": " + ec.message() : ""));
  const fs::path probe = fs::path(dir) / (".trusmesh_probe_" + std::to_string(::getpid()));
  {
    std::ofstream p(probe);
    if (!p) throw io::FileError(dir, "the output folder is not writable");
  }
  fs::remove(probe, ec);
}

std::vector<Truth> load_truths(const StudyArgs& a) {
  std::vector<Truth> truths;
  auto add = [&](const std::string& path, bool label) {
    Truth t;
    t.path = path;
    t.label = label;
    t.name = truth_name(path);
    for (const Truth& o : truths)
      if (o.name == t.name) t.name += "#" + std::to_string(truths.size() + 1);
    t.mesh = label ? read_truth(path, a.label_sigma) : read_truth(path);
    t.ref = std::make_unique<Reference>(t.mesh, a.density);
    t.volume_ml = std::abs(vspring::mesh_stats(t.mesh).volume_ml());
    std::fprintf(stderr, "study: truth %s: %ld triangles, %.1f mL%s\n", t.name.c_str(), static_cast<long>(t.mesh.F.rows()),
                 t.volume_ml, label ? " (label > 0, smoothed surface)" : "");
    truths.push_back(std::move(t));
  };
  for (const auto& p : a.truths) add(p, is_label_path(p));
  for (const auto& p : a.labels) {
    if (!is_label_path(p)) throw io::FileError(p, "not a label map (use .nii, .nii.gz, .mha, .mhd, .nrrd or .nhdr; meshes go to --truth)");
    add(p, true);
  }
  return truths;
}

std::vector<std::string> truth_lines(const std::vector<Truth>& truths, double sigma) {
  std::vector<std::string> out;
  for (const Truth& t : truths) {
    char b[512];
    std::snprintf(b, sizeof b, "%s: `%s`, %ld triangles, %.1f mL%s", t.name.c_str(), t.path.c_str(),
                  static_cast<long>(t.mesh.F.rows()), t.volume_ml, t.label ? "" : "");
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

void write_plot(const std::vector<study::Row>& rows, const std::string& dir, const std::string& title) {
  const fs::path d(dir);
  const std::string data = (d / "study_plot.dat").string(), script = (d / "study_plot.gp").string();
  const std::string png = (d / "study.png").string(), tmp_png = (d / ".study.png.tmp").string();
  io::write_text_atomically(data, study::plot_data(rows));
  // The kept script draws study.png from the data beside it; the run draws
  // into a temporary file first so that a failure leaves no half PNG.
  io::write_text_atomically(script, study::plot_script(rows, "study_plot.dat", "study.png", title));
  const std::string run_script = (d / ".study_plot_run.gp").string();
  io::write_text_atomically(run_script, study::plot_script(rows, data, tmp_png, title));
  const std::string why = run_gnuplot(run_script, (d / ".gnuplot.log").string());
  std::error_code ec;
  fs::remove(run_script, ec);
  if (!why.empty()) {
    fs::remove(tmp_png, ec);
    std::cerr << "warning: " << png << " not written: " << why << std::endl;
    return;
  }
  fs::remove(d / ".gnuplot.log", ec);
  fs::rename(tmp_png, png, ec);
  if (ec) throw io::FileError(png, "cannot write: " + ec.message());
}

int run_convergence(const StudyArgs& a, const std::vector<Truth>& truths, const Axes& x, int threads) {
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
        for (int k = 1; k <= a.seeds; ++k) {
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
  eo.per_mm2 = a.density;
  eo.dice = a.dice;
  eo.voxel_mm = a.voxel;
  using Key = std::tuple<size_t, size_t, size_t>;  // group, kind, level
  std::vector<std::vector<std::pair<Key, study::Row>>> results(jobs.size());
  Progress progress("study", static_cast<long>(jobs.size() * fits.size()));
  parallel_for(jobs.size(), threads, [&](size_t i) {
    const Job& j = jobs[i];
    const Truth& t = truths[static_cast<size_t>(j.truth)];
    study::Row base;
    base.truth = t.name;
    base.scheme = j.scheme;
    base.count = j.count;
    base.seed = j.seed;
    base.noise_mm = j.noise;
    base.noise_level = j.level;
    std::vector<Contour> cs;
    std::string cut_error;
    try {
      cs = cut(t, j.scheme, j.count, j.seed, j.noise, to_kind(x.kinds[j.kinds.front()]), a.noise_corr);
    } catch (const std::exception& e) {
      cut_error = std::string("cannot cut contours: ") + e.what();
    }
    base.contours = static_cast<int>(cs.size());
    base.planes = study::distinct_planes(cs);
    for (const Contour& c : cs) base.points += static_cast<long>(c.points.size());
    std::vector<study::Row> done;
    for (const auto& [m, u] : fits) {
      study::Row r = base;
      r.method = m;
      r.uncertainty_mm = u;
      if (!cut_error.empty()) {
        r.status = "failed";
        r.note = cut_error;
      } else {
        score(t, run_method(m, cs, u), eo, r);
      }
      done.push_back(std::move(r));
      progress.add(1);
    }
    for (size_t kind : j.kinds)
      for (study::Row r : done) {
        r.noise_kind = x.kinds[kind];
        results[i].emplace_back(Key{j.group, kind, j.level_index}, std::move(r));
      }
  });
  // Order: truth, scheme, count, seed, then noise kind and level as given, then the fits.
  std::vector<std::pair<Key, study::Row>> keyed;
  for (auto& r : results) keyed.insert(keyed.end(), std::make_move_iterator(r.begin()), std::make_move_iterator(r.end()));
  std::stable_sort(keyed.begin(), keyed.end(), [](const auto& p, const auto& q) { return p.first < q.first; });
  std::vector<study::Row> rows;
  for (auto& [k, r] : keyed) rows.push_back(std::move(r));

  study::RunInfo info;
  info.command = command_line(a, x);
  info.truth_lines = truth_lines(truths, a.label_sigma);
  info.wall_s = progress.seconds();
  info.threads = threads;
  info.version = version();
  info.notes = notes(a, x);
  const fs::path d(a.out);
  io::write_text_atomically((d / "study.csv").string(), study::rows_csv(rows));
  io::write_text_atomically((d / "study.md").string(), study::study_markdown(rows, info));
  std::string title = truths.size() == 1 ? truths[0].name : std::to_string(truths.size()) + " truths";
  std::string kinds;
  for (size_t k = 0; k < x.kinds.size(); ++k) kinds += (k ? " and " : "") + x.kinds[k];
  if (study::plot_against_noise(rows))
    title += ", " + kinds + " noise";
  else
    title += x.noise.hi > 0 ? ", " + kinds + " noise " + std::string(x.noise.range ? "" : "σ ") + x.noise.text() + " mm"
                            : ", no noise";
  if (x.counts.size() == 1 && study::plot_against_noise(rows)) title += ", " + std::to_string(x.counts[0]) + " contours";
  write_plot(rows, a.out, title);
  int ok = 0, na = 0, failed = 0;
  for (const auto& r : rows) {
    ok += r.status == "ok";
    na += r.status == "n/a";
    failed += r.status == "failed";
  }
  std::printf("study: %zu cases (%d ok, %d n/a, %d failed) in %s on %d threads -> %s/study.{csv,md,png}\n", rows.size(), ok, na,
              failed, fmt_duration(info.wall_s).c_str(), threads, a.out.c_str());
  return kExitOk;
}

int run_repeatability(const StudyArgs& a, const std::vector<Truth>& truths, const Axes& x, int threads) {
  const std::vector<int>& schemes = x.schemes;
  const std::vector<int>& counts = x.counts;
  const std::vector<std::string>& methods = x.methods;
  const std::pair<double, double> noise{x.noise.lo, x.noise.hi};
  const NoiseKind kind = to_kind(x.kinds.front());
  const double uncertainty = x.uncertainties.front();
  const int users = a.repeat_users;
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
    for (int s : schemes)
      for (int c : counts)
        for (int u = 1; u <= users; ++u) {
          const double nz = users == 1 ? noise.first : noise.first + (noise.second - noise.first) * (u - 1) / (users - 1);
          jobs.push_back({t, s, c, u, static_cast<unsigned>(u), nz});
        }
  std::vector<Recon> recon(jobs.size());
  EvalOptions eo;
  eo.per_mm2 = a.density;
  eo.dice = false;
  Progress p1("repeatability: reconstructions", static_cast<long>(jobs.size() * methods.size()));
  parallel_for(jobs.size(), threads, [&](size_t i) {
    const Job& j = jobs[i];
    const Truth& t = truths[static_cast<size_t>(j.truth)];
    std::vector<Contour> cs;
    std::string err;
    try {
      cs = cut(t, j.scheme, j.count, j.seed, j.noise, kind, a.noise_corr);
    } catch (const std::exception& e) {
      err = std::string("cannot cut contours: ") + e.what();
    }
    for (const std::string& m : methods) {
      Fitted f;
      if (!err.empty()) {
        f.status = "failed";
        f.note = err;
      } else {
        f = run_method(m, cs, uncertainty);
      }
      recon[i].error_mm.push_back(f.status == "ok" ? t.ref->evaluate(f.mesh, eo).symmetric.mean : study::kNaN);
      recon[i].by_method.push_back(std::move(f));
      p1.add(1);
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
      for (int x = 0; x < users; ++x)
        for (int y = x + 1; y < users; ++y) pjobs.push_back({g + static_cast<size_t>(x), g + static_cast<size_t>(y), m});
  std::vector<std::array<study::PairRow, 2>> pairs(pjobs.size());
  Progress p2("repeatability: pairs", static_cast<long>(pjobs.size()));
  parallel_for(pjobs.size(), threads, [&](size_t i) {
    const PairJob& pj = pjobs[i];
    const Job& ja = jobs[pj.a];
    const Job& jb = jobs[pj.b];
    const Fitted& fa = recon[pj.a].by_method[pj.method];
    const Fitted& fb = recon[pj.b].by_method[pj.method];
    std::array<study::PairRow, 2>& out = pairs[i];
    for (int k = 0; k < 2; ++k) {
      const Job& from = k == 0 ? ja : jb;
      const Job& to = k == 0 ? jb : ja;
      study::PairRow& r = out[static_cast<size_t>(k)];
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
      out[0].directed = directed_distance(fa.mesh, fb.mesh, a.density);
      out[1].directed = directed_distance(fb.mesh, fa.mesh, a.density);
      const bool closed = vspring::mesh_stats(fa.mesh).closed_manifold && vspring::mesh_stats(fb.mesh).closed_manifold;
      const double d = closed ? dice(fa.mesh, fb.mesh, a.voxel) : study::kNaN;
      for (auto& r : out) {
        r.status = "ok";
        r.dice = d;
      }
    }
    p2.add(1);
  });
  std::vector<study::PairRow> rows;
  for (const auto& pr : pairs) rows.insert(rows.end(), pr.begin(), pr.end());
  // Order: truth, scheme, count, method, from, to (as the jobs, then pairs).
  std::stable_sort(rows.begin(), rows.end(), [&](const study::PairRow& x, const study::PairRow& y) {
    auto key = [&](const study::PairRow& r) {
      size_t t = 0;
      for (size_t k = 0; k < truths.size(); ++k)
        if (truths[k].name == r.truth) t = k;
      size_t m = 0;
      for (size_t k = 0; k < methods.size(); ++k)
        if (methods[k] == r.method) m = k;
      return std::make_tuple(t, r.scheme, r.count, m, r.from_user, r.to_user);
    };
    return key(x) < key(y);
  });

  study::RunInfo info;
  info.command = command_line(a, x);
  info.truth_lines = truth_lines(truths, a.label_sigma);
  info.wall_s = p1.seconds();
  info.threads = threads;
  info.version = version();
  info.notes = notes(a, x);
  const fs::path d(a.out);
  io::write_text_atomically((d / "repeatability.csv").string(), study::pairs_csv(rows));
  io::write_text_atomically((d / "repeatability.md").string(), study::repeatability_markdown(rows, info));
  std::printf("study: repeatability, %d users, %zu ordered pairs in %s on %d threads -> %s/repeatability.{csv,md}\n", users,
              rows.size(), fmt_duration(info.wall_s).c_str(), threads, a.out.c_str());
  return kExitOk;
}

int run_study(StudyArgs& a) {
  const bool repeat = a.repeat_users > 0;
  if (repeat && a.schemes_opt->count() == 0) a.schemes = "3";
  if (repeat && a.counts_opt->count() == 0) a.counts = "20";
  if (repeat && a.noise_opt->count() == 0) a.noise = "0.5..1";
  Axes x;
  x.schemes = int_list(a.schemes, "--schemes");
  for (int s : x.schemes)
    if (s < 1 || s > 3) bad("--schemes: " + std::to_string(s) + " is not a scheme (1, 2 or 3)");
  x.counts = int_list(a.counts, "--counts");
  for (int c : x.counts)
    if (c < 2 || c > 1000) bad("--counts: " + std::to_string(c) + " contours: use 2 to 1000");
  x.methods = parse_methods(a.methods);
  x.noise = parse_noise(a.noise);
  x.kinds = unique_in_order(a.noise_kinds);
  if (x.kinds.empty()) x.kinds = {"white"};
  x.uncertainties = unique_in_order(a.uncertainties);
  if (x.uncertainties.empty()) x.uncertainties = {vspring::FitOptions{}.uncertainty_mm};
  // (the repeatability mode's single noise kind, uncertainty and noise list are checked while parsing)
  const int threads = a.threads > 0 ? a.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));

  prepare_output_dir(a.out);  // before minutes of work
  const std::vector<Truth> truths = load_truths(a);
  return repeat ? run_repeatability(a, truths, x, threads) : run_convergence(a, truths, x, threads);
}


}  // namespace

Command add_study_command(CLI::App& parent) {
  auto a = std::make_shared<StudyArgs>();
  CLI::App* app = parent.add_subcommand(
      "study", "Validation study: sample contours from true surfaces, fit (vspring, laplacian, rbf), score; or repeatability");
  app->add_option("--truth", a->truths, "True surfaces: closed meshes (.stl/.obj/.ply/.vtp) or label maps")->expected(1, -1);
  app->add_option("--label", a->labels, "Label maps (.nii.gz, .mha, .nrrd): the smoothed surface of label > 0")->expected(1, -1);
  a->schemes_opt = app->add_option("--schemes", a->schemes, "Sampling schemes, e.g. 1,2,3 (repeatability: default 3)")->capture_default_str();
  a->counts_opt = app->add_option("--counts", a->counts, "Numbers of contours: list and/or first:last:step (repeatability: default 20)")
                      ->capture_default_str();
  app->add_option("--seeds", a->seeds, "Seeds 1..K per scheme and count")->check(CLI::Range(1, 1000))->capture_default_str();
  CLI::Option* methods_opt = app->add_option("--methods", a->methods, "Comma list of vspring, laplacian, rbf")->capture_default_str();
  a->noise_opt = app->add_option("--noise", a->noise,
                                 "Noise sigmas, mm: one, a list (0,0.5,1) or a range LO..HI drawn per case "
                                 "(repeatability: one or a range, default 0.5..1)")
                     ->capture_default_str();
  a->kinds_opt = app->add_option("--noise-kind", a->noise_kinds,
                                 "Noise kinds, comma list of white (independent in-plane Gaussian per point) and hand "
                                 "(smooth offset along the in-plane normal plus a per-contour offset; see trusmesh sample)")
                     ->delimiter(',')
                     ->check(CLI::IsMember({"white", "hand"}))
                     ->capture_default_str();
  app->add_option("--noise-corr", a->noise_corr, "Hand noise: correlation length along the arc, mm (> 0)")
      ->check(positive_mm())
      ->capture_default_str();
  a->uncertainty_opt = app->add_option("--uncertainty", a->uncertainties,
                                       "Contour uncertainty sigmas (mm, >= 0; 0 = exact) the vspring fit assumes, comma "
                                       "list; vspring runs once per value (default: the fit's default, " +
                                           gnum(vspring::FitOptions{}.uncertainty_mm) + " mm)")
                           ->delimiter(',')
                           ->check(sigma_mm());
  app->add_flag("--dice", a->dice, "Also score Dice (0.25 mm voxels; slower)");
  app->add_option("--density", a->density, "Sample points per mm^2 for the distances")->check(CLI::Range(0.05, 100.0))->capture_default_str();
  app->add_option("--voxel", a->voxel, "Voxel size for Dice, mm")->check(CLI::Range(0.02, 2.0))->capture_default_str();
  app->add_option("--label-sigma", a->label_sigma, "Gaussian smoothing of label maps, mm")->check(CLI::Range(0.0, 20.0))->capture_default_str();
  app->add_option("--threads", a->threads, "Worker threads (default: one per core)")->check(CLI::Range(0, 256));
  app->add_option("--repeat-users", a->repeat_users,
                  "Repeatability mode: N simulated users per truth (noise spread over --noise, seeds 1..N), pairwise comparison")
      ->check(CLI::Range(2, 50));
  app->add_option("-o,--output", a->out, "Output folder (created)")->required();
  // Option values are checked while parsing, so that a bad one exits 2 with "error: ...".
  auto valid = [](std::function<void(const std::string&)> f) {
    return [f](const std::string& s) -> std::string {
      try {
        f(s);
        return "";
      } catch (const std::exception& e) {
        std::string m = e.what();  // CLI11 puts the option's name in front
        if (m.rfind("--", 0) == 0 && m.find(": ") != std::string::npos) m = m.substr(m.find(": ") + 2);
        return m;
      }
    };
  };
  a->schemes_opt->check(valid([](const std::string& s) {
    for (int v : int_list(s, "--schemes"))
      if (v < 1 || v > 3) bad("--schemes: " + std::to_string(v) + " is not a scheme (1, 2 or 3)");
  }));
  a->counts_opt->check(valid([](const std::string& s) {
    for (int c : int_list(s, "--counts"))
      if (c < 2 || c > 1000) bad("--counts: " + std::to_string(c) + " contours: use 2 to 1000");
  }));
  a->noise_opt->check(valid([](const std::string& s) { parse_noise(s); }));
  methods_opt->check(valid([](const std::string& s) { parse_methods(s); }));
  app->parse_complete_callback([a] {
    if (a->truths.empty() && a->labels.empty()) throw CLI::ValidationError("study", "give at least one --truth or --label");
    if (a->repeat_users > 0) {
      if (a->noise_opt->count() > 0 && parse_noise(a->noise).levels.size() > 1)
        throw CLI::ValidationError("--noise", "'" + a->noise + "': the repeatability mode takes one sigma or a range LO..HI, not a list");
      if (unique_in_order(a->noise_kinds).size() > 1)
        throw CLI::ValidationError("--noise-kind", "the repeatability mode takes one noise kind");
      if (unique_in_order(a->uncertainties).size() > 1)
        throw CLI::ValidationError("--uncertainty", "the repeatability mode takes one uncertainty");
    }
  });
  app->footer(
      "Writes DIR/study.csv, DIR/study.md, DIR/study.png (repeatability: DIR/repeatability.csv, .md).\n"
      "Exit status: 0 done (failed fits are rows, not errors), 2 bad input.");
  return {app, [a]() { return run_study(*a); }};
}

}  // namespace trusmesh::cli

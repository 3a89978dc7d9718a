// `trusmesh study (--truth T.stl | --label L.nii.gz ...) --schemes 1,2,3
// --counts 5:40:5 --seeds K [--methods vspring,laplacian,rbf]
// [--noise MM[,MM...] | --noise LO..HI] [--noise-kind white,hand]
// [--noise-corr MM] [--uncertainty MM[,MM...]] [--dice] -o DIR`: the
// validation study of the seed paper's Sec. 3.2 (Figs. 12-13) against
// baselines, planned and run by core/study/study_runner.h (which describes the
// cases and the methods). Writes DIR/study.csv (one row per case and fit),
// DIR/study.md (mean ± sd tables; pivoted by noise kind x sigma when there is
// more than one noise condition), DIR/study.png (gnuplot: against the number
// of contours, or against the noise sigma when there is more than one;
// DIR/study_plot.{dat,gp} re-draw it).
//
// `--repeat-users N` switches to the repeatability mode of the seed's Table 1:
// per truth x scheme x count (default scheme 3, 20 contours), N simulated
// users (seeds 1..N, noise evenly spread over --noise LO..HI, default
// 0.5..1 mm, one --noise-kind) reconstruct the same truth; every ordered
// pair of their surfaces is compared (directed distances, Dice). Writes
// DIR/repeatability.{csv,md}.
//
// This file parses the options (lists with CLI11's delimiter, IsMember for
// the names), loads the truths, writes the files, runs gnuplot and reports
// progress on stderr. --noise stays one text (study::parse_noise): it is a
// list or a range, and an empty item ("0,,1") must be refused, which CLI11's
// delimiter would drop silently.
#include "app/cli/commands.h"
#include "app/cli/validators.h"

#include "app/cli/truth.h"
#include "core/parallel.h"
#include "core/study/study.h"
#include "core/study/study_runner.h"
#include "io/atomic_file.h"
#include "io/iso_surface.h"
#include "vspring/deform.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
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
  std::vector<std::string> schemes = {"1", "2", "3"};
  std::vector<std::string> counts = {"5:40:5"};  ///< items N or first:last[:step]
  int seeds = 3;
  std::vector<std::string> methods = {"vspring", "laplacian", "rbf"};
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
  CLI::Option* uncertainty_opt = nullptr;
};

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument(what); }

using study::gnum;

int to_int(const std::string& s) {
  try {
    size_t used = 0;
    const int v = std::stoi(s, &used);
    if (used != s.size()) throw std::invalid_argument(s);
    return v;
  } catch (const std::exception&) {
    bad("'" + s + "' is not an integer");
  }
}

/// One --counts item: "10" or "5:40:5" (first:last[:step]), every count 2..1000.
std::vector<int> count_item(const std::string& item) {
  std::vector<std::string> r;
  std::string cur;
  for (char c : item) {
    if (c == ':') {
      r.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  r.push_back(cur);
  std::vector<int> out;
  if (r.size() == 1) {
    out.push_back(to_int(r[0]));
  } else if (r.size() == 2 || r.size() == 3) {
    const int a = to_int(r[0]), b = to_int(r[1]), step = r.size() == 3 ? to_int(r[2]) : 1;
    if (step <= 0 || b < a) bad("'" + item + "' is not first:last:step with first <= last, step > 0");
    for (int v = a; v <= b; v += step) out.push_back(v);
  } else {
    bad("'" + item + "' is not a number or first:last:step");
  }
  for (int c : out)
    if (c < 2 || c > 1000) bad(std::to_string(c) + " contours: use 2 to 1000");
  return out;
}

/// A CLI11 check from a function that throws std::invalid_argument; the
/// message may name the option ("--noise: ..."), which CLI11 adds itself.
CLI::Validator throwing_check(std::function<void(const std::string&)> f, const std::string& description) {
  return CLI::Validator(
      [f](std::string& s) -> std::string {
        try {
          f(s);
          return "";
        } catch (const std::exception& e) {
          std::string m = e.what();
          if (m.rfind("--", 0) == 0 && m.find(": ") != std::string::npos) m = m.substr(m.find(": ") + 2);
          return m;
        }
      },
      description);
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

/// Cases done of total, elapsed, ETA on stderr (study::ProgressFn): a
/// rewritten line on a terminal, otherwise a line every 10 % or 15 s.
class Progress {
 public:
  Progress() : tty_(::isatty(2)) {}
  void operator()(const std::string& stage, long done, long total) {
    if (done == 0 || stage != stage_) {  // a new stage
      stage_ = stage;
      start_ = Clock::now();
      printed_ = -1e9;
      last_decile_ = 0;
      if (done == 0) return;
    }
    const double el = std::chrono::duration<double>(Clock::now() - start_).count();
    const bool last = done >= total;
    const bool due = tty_ ? el - printed_ >= 0.25 : (el - printed_ >= 15 || done * 10 / total != last_decile_);
    if (!due && !last) return;
    printed_ = el;
    last_decile_ = done * 10 / std::max(1L, total);
    const double eta = done > 0 ? el * static_cast<double>(total - done) / static_cast<double>(done) : NAN;
    char line[200];
    std::snprintf(line, sizeof line, "%s: %ld/%ld cases (%.0f %%), elapsed %s, ETA %s", stage.c_str(), done, total,
                  100.0 * static_cast<double>(done) / static_cast<double>(std::max(1L, total)), fmt_duration(el).c_str(),
                  fmt_duration(eta).c_str());
    if (tty_)
      std::cerr << "\r" << line << "   " << (last ? "\n" : "") << std::flush;
    else
      std::cerr << line << std::endl;
  }

 private:
  bool tty_;
  std::string stage_;
  Clock::time_point start_ = Clock::now();
  double printed_ = -1e9;
  long last_decile_ = 0;
};

/// The options as the study runner takes them.
study::StudyOptions study_options(const StudyArgs& a) {
  const bool repeat = a.repeat_users > 0;
  study::StudyOptions o;
  study::Axes& x = o.axes;
  x.schemes.clear();
  for (const std::string& s : repeat && a.schemes_opt->count() == 0 ? std::vector<std::string>{"3"} : a.schemes)
    x.schemes.push_back(std::stoi(s));  // "1", "2" or "3" (checked while parsing)
  x.counts.clear();
  for (const std::string& item : repeat && a.counts_opt->count() == 0 ? std::vector<std::string>{"20"} : a.counts)
    for (int c : count_item(item)) x.counts.push_back(c);
  x.methods = a.methods;
  x.noise = study::parse_noise(repeat && a.noise_opt->count() == 0 ? std::string("0.5..1") : a.noise);
  x.kinds = a.noise_kinds;
  x.uncertainties = a.uncertainties;
  x = study::normalised(x);  // the lists distinct, in the order given; the defaults
  o.seeds = a.seeds;
  o.users = a.repeat_users;
  o.noise_corr_mm = a.noise_corr;
  o.dice = a.dice;
  o.density = a.density;
  o.voxel_mm = a.voxel;
  o.threads = resolve_threads(a.threads);
  o.rbf_surface = [](const std::vector<Contour>& contours) { return io::rbf_surface(contours); };
  return o;
}

/// The command line that reproduces this run (canonical form).
std::string command_line(const StudyArgs& a, const study::StudyOptions& o) {
  const study::Axes& x = o.axes;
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
  auto join = [](const auto& v) {
    std::ostringstream s;
    for (size_t i = 0; i < v.size(); ++i) s << (i ? "," : "") << v[i];
    return s.str();
  };
  c << " --schemes " << join(x.schemes) << " --counts " << join(x.counts);
  if (a.repeat_users > 0)
    c << " --repeat-users " << a.repeat_users;
  else
    c << " --seeds " << a.seeds;
  c << " --methods " << join(x.methods);
  c << " --noise " << x.noise.text();
  if (x.kinds != std::vector<std::string>{"white"}) c << " --noise-kind " << join(x.kinds);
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

std::vector<study::Truth> load_truths(const StudyArgs& a) {
  std::vector<study::Truth> truths;
  auto add = [&](const std::string& path, bool label) {
    std::string name = truth_name(path);
    for (const study::Truth& o : truths)
      if (o.name == name) name += "#" + std::to_string(truths.size() + 1);
    study::Truth t = study::make_truth(name, path, label, label ? read_truth(path, a.label_sigma) : read_truth(path), a.density);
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

study::RunInfo run_info(const StudyArgs& a, const study::StudyOptions& o, const std::vector<study::Truth>& truths,
                        double wall_s) {
  study::RunInfo info;
  info.command = command_line(a, o);
  info.truth_lines = study::truth_lines(truths, a.label_sigma);
  info.wall_s = wall_s;
  info.threads = o.threads;
  info.version = version();
  info.notes = study::notes(o);
  return info;
}

int run_study(const StudyArgs& a) {
  study::StudyOptions o = study_options(a);
  prepare_output_dir(a.out);  // before minutes of work
  const std::vector<study::Truth> truths = load_truths(a);
  auto progress = std::make_shared<Progress>();
  o.progress = [progress](const std::string& stage, long done, long total) { (*progress)(stage, done, total); };
  const fs::path d(a.out);
  const auto t0 = Clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };

  if (a.repeat_users > 0) {
    const std::vector<study::PairRow> rows = study::run_repeatability(truths, o);
    const study::RunInfo info = run_info(a, o, truths, seconds());
    io::write_text_atomically((d / "repeatability.csv").string(), study::pairs_csv(rows));
    io::write_text_atomically((d / "repeatability.md").string(), study::repeatability_markdown(rows, info));
    std::printf("study: repeatability, %d users, %zu ordered pairs in %s on %d threads -> %s/repeatability.{csv,md}\n",
                a.repeat_users, rows.size(), fmt_duration(info.wall_s).c_str(), o.threads, a.out.c_str());
    return kExitOk;
  }

  const std::vector<study::Row> rows = study::run_convergence(truths, o);
  const study::RunInfo info = run_info(a, o, truths, seconds());
  io::write_text_atomically((d / "study.csv").string(), study::rows_csv(rows));
  io::write_text_atomically((d / "study.md").string(), study::study_markdown(rows, info));
  write_plot(rows, a.out, study::plot_title(rows, truths, o.axes));
  int ok = 0, na = 0, failed = 0;
  for (const auto& r : rows) {
    ok += r.status == "ok";
    na += r.status == "n/a";
    failed += r.status == "failed";
  }
  std::printf("study: %zu cases (%d ok, %d n/a, %d failed) in %s on %d threads -> %s/study.{csv,md,png}\n", rows.size(), ok, na,
              failed, fmt_duration(info.wall_s).c_str(), o.threads, a.out.c_str());
  return kExitOk;
}

}  // namespace

Command add_study_command(CLI::App& parent) {
  auto a = std::make_shared<StudyArgs>();
  CLI::App* app = parent.add_subcommand(
      "study", "Validation study: sample contours from true surfaces, fit (vspring, laplacian, rbf), score; or repeatability");
  app->add_option("--truth", a->truths, "True surfaces: closed meshes (.stl/.obj/.ply/.vtp) or label maps")->expected(1, -1);
  app->add_option("--label", a->labels, "Label maps (.nii.gz, .mha, .nrrd): the smoothed surface of label > 0")->expected(1, -1);
  a->schemes_opt = app->add_option("--schemes", a->schemes, "Sampling schemes, comma list of 1, 2, 3 (repeatability: default 3)")
                       ->delimiter(',')
                       ->check(CLI::IsMember({"1", "2", "3"}))
                       ->capture_default_str();
  a->counts_opt = app->add_option("--counts", a->counts,
                                  "Numbers of contours (2 to 1000), comma list of N and/or first:last:step (repeatability: default 20)")
                      ->delimiter(',')
                      ->check(throwing_check([](const std::string& s) { count_item(s); }, "N|FIRST:LAST:STEP"))
                      ->capture_default_str();
  app->add_option("--seeds", a->seeds, "Seeds 1..K per scheme and count")->check(CLI::Range(1, 1000))->capture_default_str();
  app->add_option("--methods", a->methods, "Comma list of vspring, laplacian, rbf")
      ->delimiter(',')
      ->check(CLI::IsMember(study::method_names()))
      ->capture_default_str();
  a->noise_opt = app->add_option("--noise", a->noise,
                                 "Noise sigmas, mm: one, a list (0,0.5,1) or a range LO..HI drawn per case "
                                 "(repeatability: one or a range, default 0.5..1)")
                     ->check(throwing_check([](const std::string& s) { study::parse_noise(s); }, "MM[,MM...]|LO..HI"))
                     ->capture_default_str();
  app->add_option("--noise-kind", a->noise_kinds,
                  "Noise kinds, comma list of white (independent in-plane Gaussian per point) and hand "
                  "(smooth offset along the in-plane normal plus a per-contour offset; see trusmesh sample)")
      ->delimiter(',')
      ->check(CLI::IsMember(study::noise_kind_names()))
      ->capture_default_str();
  app->add_option("--noise-corr", a->noise_corr, "Hand noise: correlation length along the arc, mm (> 0)")
      ->check(positive_mm())
      ->capture_default_str();
  a->uncertainty_opt = app->add_option("--uncertainty", a->uncertainties,
                                       "Contour uncertainty sigmas (mm, >= 0; 0 = exact) the vspring fit assumes, comma "
                                       "list; vspring runs once per value (default: the fit's default, estimated from where the contours cross)")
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
  app->parse_complete_callback([a] {
    if (a->truths.empty() && a->labels.empty()) throw CLI::ValidationError("study", "give at least one --truth or --label");
    if (a->repeat_users > 0) {
      auto distinct = [](auto v) {
        std::sort(v.begin(), v.end());
        return static_cast<size_t>(std::unique(v.begin(), v.end()) - v.begin());
      };
      if (a->noise_opt->count() > 0 && study::parse_noise(a->noise).levels.size() > 1)
        throw CLI::ValidationError("--noise", "'" + a->noise + "': the repeatability mode takes one sigma or a range LO..HI, not a list");
      if (distinct(a->noise_kinds) > 1) throw CLI::ValidationError("--noise-kind", "the repeatability mode takes one noise kind");
      if (distinct(a->uncertainties) > 1) throw CLI::ValidationError("--uncertainty", "the repeatability mode takes one uncertainty");
    }
  });
  app->footer(
      "Writes DIR/study.csv, DIR/study.md, DIR/study.png (repeatability: DIR/repeatability.csv, .md).\n"
      "Exit status: 0 done (failed fits are rows, not errors), 2 bad input.");
  return {app, [a]() { return run_study(*a); }};
}

}  // namespace trusmesh::cli

// `trusmesh prior build|info|validate`: the anatomical prior (a statistical
// shape model on the fit's template; vspring/shape_model.h, docs/method.md
// "Shape prior").
//   prior build LABELS... -o MODEL [--modes K] [--resolution N] [--rounds R]
//       label maps (label > 0 = gland) -> surfaces (io::label_surface,
//       Gaussian sigma 1.5 mm on a 1 mm grid, as in docs/validation.md) ->
//       template fits in correspondence -> Procrustes + PCA -> MODEL
//       (atomically). The same inputs and options give the same bytes.
//   prior info MODEL [--json]   the variance of each mode and the provenance.
//   prior validate LABELS... -o DIR [--counts 5,10,15,20,30] [--seeds 2]
//       [--schemes 3,1] [--prior-weight W]   leave-one-out: for each gland, a
//       model built without it; contours cut from it; fits with the prior,
//       without it, and the RBF baseline (closed contours only); scored
//       against the gland. DIR/prior-validation.{csv,md,dat,png}.
//   prior render MODEL -o DIR [--modes 3]   DIR/modeK.png: mean -2 SD, mean,
//       mean +2 SD of the first modes (VTK offscreen; prior_pictures.h).
//   prior plot CSV -o PNG   the validation table (mean, Hausdorff, Dice vs
//       contours, per method and scheme) as a plot.
#include "app/cli/commands.h"
#include "app/cli/prior_pictures.h"

#include "core/study/evaluate.h"
#include "core/parallel.h"
#include "core/study/shape_training.h"
#include "core/synthetic/shapes.h"
#include "core/study/study.h"
#include "io/atomic_file.h"
#include "io/iso_surface.h"
#include "io/label_surface.h"
#include "io/session_json.h"
#include "io/shape_model_io.h"
#include "vspring/deform.h"
#include "vspring/subdivision.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

namespace trusmesh::cli {
namespace {

constexpr double kLabelSmoothingMm = 1.5;  // docs/validation.md: the MRI slices are 3-4 mm thick
constexpr double kLabelVoxelMm = 1.0;
const char* const kLicence = "CC-BY-SA-4.0";
const char* const kAttribution =
    "Derived from the Medical Segmentation Decathlon, Task05 Prostate (Radboud University Nijmegen Medical Centre), "
    "CC-BY-SA 4.0: Antonelli et al., The Medical Segmentation Decathlon, Nature Communications 13, 4128 (2022).";

struct BuildArgs {
  std::vector<std::string> labels;
  std::string output;
  int modes = 10, resolution = 8, rounds = 2;
  std::string name = "prostate-msd16";
};

std::string file_name(const std::string& p) { return std::filesystem::path(p).filename().string(); }

std::vector<vspring::TriMesh> read_surfaces(const std::vector<std::string>& labels, bool quiet) {
  std::vector<vspring::TriMesh> out(labels.size());
  parallel_for(labels.size(), resolve_threads(0),
               [&](size_t i) { out[i] = io::label_surface(labels[i], kLabelSmoothingMm, kLabelVoxelMm); });
  if (!quiet) std::cerr << "read " << labels.size() << " label surfaces\n";
  return out;
}

int run_build(const BuildArgs& a) {
  io::check_writable(a.output);
  if (a.labels.size() < 3) throw io::FileError(a.labels.empty() ? a.output : a.labels[0], "a shape model needs at least 3 label maps");
  const std::vector<vspring::TriMesh> surfaces = read_surfaces(a.labels, false);
  ShapeTrainingOptions to;
  to.modes = a.modes;
  to.resolution = a.resolution;
  to.rounds = a.rounds;
  to.progress = [](int round, int i, int n) {
    if (i + 1 == n) std::cerr << "round " << round << ": fitted " << n << " surfaces\n";
  };
  io::ShapeModelFile f;
  f.model = train_shape_model(surfaces, to);
  f.name = a.name;
  f.licence = kLicence;
  f.attribution = kAttribution;
  std::ostringstream how;
  how << "trusmesh prior build (label > 0, Gaussian sigma " << kLabelSmoothingMm << " mm on a " << kLabelVoxelMm
      << " mm grid; closed contours every " << to.slice_spacing_mm << " mm along x, y, z fitted exactly at resolution "
      << to.resolution << "; " << to.rounds << " correspondence rounds; generalised Procrustes; PCA, " << to.modes << " modes)";
  f.training = how.str();
  for (const std::string& l : a.labels) f.sources.push_back({file_name(l), io::sha256_file(l)});
  io::write_shape_model(a.output, f);
  std::printf("wrote %s: %d modes from %d glands, resolution %d, mean size %.1f mm\n", a.output.c_str(), f.model.mode_count(),
              f.model.training_shapes, f.model.resolution, std::exp(f.model.log_size_mean));
  return kExitOk;
}

int run_info(const std::string& path, bool as_json) {
  const io::ShapeModelFile f = io::read_shape_model(path);
  const vspring::ShapeModel& m = f.model;
  const double total = m.variances.sum() + m.residual_variance * 3 * m.vertices();
  if (as_json) {
    nlohmann::ordered_json j;
    j["model"] = path;
    j["name"] = f.name;
    j["resolution"] = m.resolution;
    j["vertices"] = m.vertices();
    j["modes"] = m.mode_count();
    j["training_shapes"] = m.training_shapes;
    j["mean_size_mm"] = std::exp(m.log_size_mean);
    j["log_size_sd"] = m.log_size_sd;
    std::vector<double> sd, frac;
    for (int k = 0; k < m.mode_count(); ++k) {
      sd.push_back(std::sqrt(m.variances(k)));
      frac.push_back(m.variances(k) / total);
    }
    j["mode_sd_mm"] = sd;
    j["variance_fraction"] = frac;
    j["licence"] = f.licence;
    j["attribution"] = f.attribution;
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::printf("%s: %s, resolution %d (%d vertices), %d modes from %d training shapes\n", path.c_str(), f.name.c_str(),
              m.resolution, m.vertices(), m.mode_count(), m.training_shapes);
  std::printf("size (RMS radius): mean %.2f mm, sd %.1f %% (its own mode)\n", std::exp(m.log_size_mean), 100 * m.log_size_sd);
  std::printf("mode  sd (mm)  variance  cumulative\n");
  double cum = 0;
  for (int k = 0; k < m.mode_count(); ++k) {
    cum += m.variances(k) / total;
    std::printf("%4d  %7.2f  %7.1f %%  %8.1f %%\n", k + 1, std::sqrt(m.variances(k)), 100 * m.variances(k) / total, 100 * cum);
  }
  std::printf("licence: %s\n%s\n", f.licence.c_str(), f.attribution.c_str());
  return kExitOk;
}

// ---------------------------------------------------------------- validate

struct ValidateArgs {
  std::vector<std::string> labels;
  std::string output;
  std::vector<int> counts{5, 10, 15, 20, 30};
  std::vector<int> schemes{3, 1};
  int seeds = 2;
  int modes = 10;
  double prior_weight = 1.0;
  bool plot = false;
};

struct Case {
  std::string gland;
  int scheme = 0, count = 0;
  unsigned seed = 0;
  std::string method;
  double mean = NAN, hausdorff = NAN, dice = NAN, ms = 0;
  std::string status = "ok";
};

int run_validate(const ValidateArgs& a) {
  if (a.labels.size() < 4) throw io::FileError(a.labels.empty() ? a.output : a.labels[0], "leave-one-out needs at least 4 label maps");
  std::filesystem::create_directories(a.output);
  const std::vector<vspring::TriMesh> surfaces = read_surfaces(a.labels, false);
  const size_t n = surfaces.size();
  // Correspondence fits do not depend on the held-out gland's absence, but
  // the second round starts from the first-round model, which does: each
  // held-out model is trained from scratch on the others.
  std::vector<std::shared_ptr<const vspring::ShapeModel>> models(n);
  std::vector<std::unique_ptr<Reference>> refs(n);
  std::vector<Case> cases;
  for (size_t g = 0; g < n; ++g)
    for (int scheme : a.schemes)
      for (int count : a.counts)
        for (int s = 1; s <= a.seeds; ++s)
          for (const char* m : {"prior", "vspring", "rbf", "model"}) {
            if (std::string(m) == "model" && (count != a.counts.front() || s != 1 || scheme != a.schemes.front())) continue;
            Case c;
            c.gland = std::filesystem::path(a.labels[g]).stem().stem().string();
            c.scheme = scheme;
            c.count = count;
            c.seed = static_cast<unsigned>(s);
            c.method = m;
            cases.push_back(c);
          }
  const int threads = resolve_threads(0);
  parallel_for(n, threads, [&](size_t g) {
    std::vector<vspring::TriMesh> train;
    for (size_t k = 0; k < n; ++k)
      if (k != g) train.push_back(surfaces[k]);
    ShapeTrainingOptions to;
    to.modes = a.modes;
    models[g] = std::make_shared<const vspring::ShapeModel>(train_shape_model(train, to));
    refs[g] = std::make_unique<Reference>(surfaces[g]);
  });
  std::cerr << "built " << n << " leave-one-out models\n";
  const size_t per_gland = cases.size() / n;  // the same cases for every gland
  parallel_for(cases.size(), threads, [&](size_t i) {
      Case& c = cases[i];
      const size_t g = i / per_gland;
      if (c.method == "rbf" && c.scheme == 3) {
        c.status = "n/a";
        return;
      }
      SampleOptions so;
      so.scheme = static_cast<Scheme>(c.scheme);
      so.count = c.count;
      so.seed = c.seed;
      try {
        const std::vector<Contour> contours = study::sample_n_contours(surfaces[g], so);
        const auto t0 = std::chrono::steady_clock::now();
        vspring::TriMesh mesh;
        if (c.method == "model") {
          // How well the model can represent the held-out gland at all: the
          // gland's own template fit, projected onto the model (no contours).
          ShapeTrainingOptions to;
          const vspring::Points X = fit_training_surface(surfaces[g], models[g].get(), to);
          const vspring::ModelFit mf =
              vspring::project_to_model(*models[g], X, Eigen::VectorXd::Ones(X.rows()), 1.0, nullptr, 10);
          mesh = vspring::triangulate(vspring::catmull_clark(vspring::QuadMesh{mf.shape, models[g]->F}));
        } else if (c.method == "rbf") {
          mesh = io::rbf_surface(contours);
        } else {
          Session s;
          s.contours = contours;
          vspring::FitOptions fo;
          fo.uncertainty_mm = 0;  // exact synthetic contours
          if (c.method == "prior") {
            fo.prior = models[g];
            fo.prior_weight = a.prior_weight;
          }
          mesh = vspring::triangulate(vspring::fit_contours(to_fit_input(s), fo).mesh);
        }
        c.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        const Evaluation e = refs[g]->evaluate(mesh);
        c.mean = e.symmetric.mean;
        c.hausdorff = e.symmetric.max;
        c.dice = e.dice;
      } catch (const std::exception& e) {
        c.status = std::string("failed: ") + e.what();
      }
  });
  // CSV
  std::ostringstream csv;
  csv << "gland,scheme,count,seed,method,status,mean_mm,hausdorff_mm,dice,fit_ms\n";
  for (const Case& c : cases) {
    char line[400];
    std::snprintf(line, sizeof line, "%s,%d,%d,%u,%s,%s,%.4f,%.4f,%.5f,%.1f\n", c.gland.c_str(), c.scheme, c.count, c.seed,
                  c.method.c_str(), c.status.c_str(), c.mean, c.hausdorff, c.dice, c.ms);
    csv << line;
  }
  io::write_text_atomically(a.output + "/prior-validation.csv", csv.str());
  // Summary: mean over glands x seeds; worst Hausdorff; least Dice.
  struct Acc { double mean = 0, haus = 0, dice = 0, worst_h = 0, least_d = 1; int n = 0; };
  std::map<std::tuple<int, int, std::string>, Acc> acc;
  for (const Case& c : cases) {
    if (c.status != "ok") continue;
    Acc& x = acc[{c.scheme, c.count, c.method}];
    x.mean += c.mean;
    x.haus += c.hausdorff;
    x.dice += c.dice;
    x.worst_h = std::max(x.worst_h, c.hausdorff);
    x.least_d = std::min(x.least_d, c.dice);
    ++x.n;
  }
  std::ostringstream md, dat;
  md << "Leave-one-out over " << n << " glands, " << a.seeds << " seeds; mean over glands x seeds (worst case in brackets).\n\n";
  md << "| scheme | contours | method | mean (mm) | Hausdorff (mm) [worst] | Dice [least] |\n|---:|---:|---|---:|---:|---:|\n";
  for (int scheme : a.schemes) {
    dat << "# scheme " << scheme << "\n# count prior_mean vspring_mean rbf_mean prior_h vspring_h rbf_h\n";
    for (int count : a.counts) {
      dat << count;
      std::string hs;
      for (const char* m : {"prior", "vspring", "rbf", "model"}) {
        const auto it = acc.find({scheme, count, m});
        if (it == acc.end() || it->second.n == 0) {
          dat << " NaN";
          hs += " NaN";
          continue;
        }
        const Acc& x = it->second;
        char line[300];
        std::snprintf(line, sizeof line, "| %d | %d | %s | %.2f | %.2f [%.1f] | %.3f [%.3f] |\n", scheme, count, m, x.mean / x.n,
                      x.haus / x.n, x.worst_h, x.dice / x.n, x.least_d);
        md << line;
        dat << " " << x.mean / x.n;
        hs += " " + std::to_string(x.haus / x.n);
      }
      dat << hs << "\n";
    }
    dat << "\n\n";
  }
  io::write_text_atomically(a.output + "/prior-validation.md", md.str());
  io::write_text_atomically(a.output + "/prior-validation.dat", dat.str());
  std::cout << md.str();
  if (a.plot) {
    plot_validation(a.output + "/prior-validation.csv", a.output + "/prior-validation.png");
    std::cerr << "wrote " << a.output << "/prior-validation.png\n";
  }
  return kExitOk;
}

int run_render(const std::string& model_path, const std::string& dir, int modes) {
  const std::shared_ptr<const io::ShapeModelFile> f =
      model_path == "shipped" ? io::shipped_shape_model() : std::make_shared<const io::ShapeModelFile>(io::read_shape_model(model_path));
  const vspring::ShapeModel& m = f->model;
  if (!std::filesystem::is_directory(dir)) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir)) throw io::FileError(dir, "cannot create the folder");
  }
  for (const std::string& p : render_mode_pictures(m, modes, dir)) std::printf("wrote %s\n", p.c_str());
  return kExitOk;
}

int run_plot(const std::string& csv, const std::string& png) {
  io::check_writable(png);
  plot_validation(csv, png);
  std::printf("wrote %s\n", png.c_str());
  return kExitOk;
}

}  // namespace

Command add_prior_command(CLI::App& parent) {
  CLI::App* app = parent.add_subcommand("prior", "The anatomical prior (statistical shape model): build, info, validate, render, plot");
  app->require_subcommand(1);
  auto build = std::make_shared<BuildArgs>();
  CLI::App* b = app->add_subcommand("build", "Build a shape model from prostate label maps (label > 0)");
  b->add_option("labels", build->labels, "Label maps (.nii.gz, .mha, .nrrd)")->required()->check(CLI::ExistingFile);
  b->add_option("-o,--output", build->output, "Model file to write (.json)")->required();
  b->add_option("--modes", build->modes, "Modes kept")->check(CLI::Range(1, 64))->capture_default_str();
  b->add_option("--resolution", build->resolution, "Template resolution (the fit's)")->check(CLI::Range(2, 32))->capture_default_str();
  b->add_option("--rounds", build->rounds, "Correspondence rounds")->check(CLI::Range(1, 5))->capture_default_str();
  b->add_option("--name", build->name, "Model name")->capture_default_str();
  auto info_path = std::make_shared<std::string>();
  auto info_json = std::make_shared<bool>(false);
  CLI::App* i = app->add_subcommand("info", "Print a shape model's modes and provenance");
  i->add_option("model", *info_path, "Model file")->required();
  i->add_flag("--json", *info_json, "JSON output");
  auto val = std::make_shared<ValidateArgs>();
  CLI::App* v = app->add_subcommand("validate", "Leave-one-out validation of the prior on label maps");
  v->add_option("labels", val->labels, "Label maps")->required()->check(CLI::ExistingFile);
  v->add_option("-o,--output", val->output, "Output folder")->required();
  v->add_option("--counts", val->counts, "Contour counts")->delimiter(',')->check(CLI::Range(2, 200))->capture_default_str();
  v->add_option("--schemes", val->schemes, "Sampling schemes")->delimiter(',')->check(CLI::IsMember({1, 2, 3}))->capture_default_str();
  v->add_option("--seeds", val->seeds, "Seeds per case")->check(CLI::Range(1, 20))->capture_default_str();
  v->add_option("--modes", val->modes, "Modes kept")->check(CLI::Range(1, 64))->capture_default_str();
  v->add_option("--prior-weight", val->prior_weight, "Prior weight")->check(CLI::Range(0.0, 100.0))->capture_default_str();
  v->add_flag("--plot", val->plot, "Also draw DIR/prior-validation.png (VTK offscreen; needs a display, e.g. xvfb-run)");
  struct RenderArgs {
    std::string model, output;
    int modes = 3;
  };
  auto ren = std::make_shared<RenderArgs>();
  CLI::App* r = app->add_subcommand("render", "Pictures of the first modes: mean -2 SD, mean, mean +2 SD (VTK offscreen)");
  r->add_option("model", ren->model, "Model file, or 'shipped'")->required();
  r->add_option("-o,--output", ren->output, "Output folder (modeK.png)")->required();
  r->add_option("--modes", ren->modes, "Modes drawn")->check(CLI::Range(1, 64))->capture_default_str();
  auto plot = std::make_shared<std::pair<std::string, std::string>>();
  CLI::App* p = app->add_subcommand("plot", "Plot a `prior validate` table (mean, Hausdorff, Dice vs contours)");
  p->add_option("csv", plot->first, "prior-validation.csv")->required();
  p->add_option("-o,--output", plot->second, "PNG to write")->required();
  return {app, [=]() {
            if (b->parsed()) return run_build(*build);
            if (i->parsed()) return run_info(*info_path, *info_json);
            if (r->parsed()) return run_render(ren->model, ren->output, ren->modes);
            if (p->parsed()) return run_plot(plot->first, plot->second);
            return run_validate(*val);
          }};
}

}  // namespace trusmesh::cli

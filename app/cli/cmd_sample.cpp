// `trusmesh sample TRUTH --scheme {1,2,3} --count N [--seed S] [--noise MM]
// -o SESSION.json`: cuts contours from a true surface by one of the seed
// paper's sampling schemes (Sec. 3.2; core/shapes.h sample_contours) and
// writes them as a session, every contour with its plane. TRUTH is a closed
// mesh (.stl .obj .ply .vtp) or a label map (.nii.gz ..., its smoothed
// surface). --count is the number of contours in every scheme: scheme 3
// draws N planes with one or two arcs each and keeps the first N arcs. The
// session records how it was made in a top-level "generated_by" object.
#include "app/cli/commands.h"

#include "app/cli/truth.h"
#include "core/session.h"
#include "core/shapes.h"
#include "core/study.h"
#include "io/atomic_file.h"
#include "io/session_json.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>

namespace trusmesh::cli {

Command add_sample_command(CLI::App& parent) {
  struct Args {
    std::string truth, out;
    int scheme = 3, count = 20;
    unsigned seed = 1;
    double noise = 0, spacing = 0.5, label_sigma = 1.5;
  };
  auto a = std::make_shared<Args>();
  CLI::App* app = parent.add_subcommand("sample", "Cut contours from a true surface by a sampling scheme (seed Sec. 3.2)");
  app->add_option("truth", a->truth, "True surface: .stl/.obj/.ply/.vtp mesh or a label map (.nii.gz, .mha, .nrrd)")->required();
  app->add_option("--scheme", a->scheme,
                  "1: full contours on parallel planes (normal x), 2: full contours on random oblique planes, "
                  "3: partial contours (25-60 % arcs) on random oblique planes")
      ->check(CLI::Range(1, 3))
      ->capture_default_str();
  app->add_option("--count", a->count, "Number of contours")->check(CLI::Range(1, 10000))->capture_default_str();
  app->add_option("--seed", a->seed, "Random seed (planes, arcs, noise)")->capture_default_str();
  app->add_option("--noise", a->noise, "In-plane Gaussian noise sigma per axis, mm")->check(CLI::Range(0.0, 100.0))->capture_default_str();
  app->add_option("--spacing", a->spacing, "Point spacing along the contours, mm")->check(CLI::Range(0.01, 100.0))->capture_default_str();
  app->add_option("--label-sigma", a->label_sigma, "Gaussian smoothing of a label map before its surface is taken, mm")
      ->check(CLI::Range(0.0, 20.0))
      ->capture_default_str();
  app->add_option("-o,--output", a->out, "Session file to write (.json)")->required();
  app->footer("Exit status: 0 written, 2 bad input (unreadable or open truth surface, bad arguments, unwritable output).");
  return {app, [a]() {
            const vspring::TriMesh truth = read_truth(a->truth, a->label_sigma);
            SampleOptions o;
            o.scheme = static_cast<Scheme>(a->scheme);
            o.count = a->count;
            o.seed = a->seed;
            o.noise_mm = a->noise;
            o.spacing_mm = a->spacing;
            Session s;
            try {
              s.contours = study::sample_n_contours(truth, o);
            } catch (const std::exception& e) {
              throw io::FileError(a->truth, std::string("cannot cut contours: ") + e.what());
            }
            nlohmann::ordered_json g;
            g["command"] = "trusmesh sample";
            g["trusmesh_version"] = version();
            g["truth"] = a->truth;
            g["scheme"] = a->scheme;
            g["count"] = a->count;
            g["seed"] = a->seed;
            g["noise_mm"] = a->noise;
            g["spacing_mm"] = a->spacing;
            if (is_label_path(a->truth)) g["label_sigma_mm"] = a->label_sigma;
            s.extra["generated_by"] = g.dump();
            io::write_session(a->out, s);
            long points = 0;
            int closed = 0;
            for (const Contour& c : s.contours) {
              points += static_cast<long>(c.points.size());
              closed += c.closed;
            }
            std::printf("sample: scheme %d, %zu contours (%d closed, %zu open) on %d planes, %ld points, noise %.2f mm, seed %u -> %s\n",
                        a->scheme, s.contours.size(), closed, s.contours.size() - static_cast<size_t>(closed),
                        study::distinct_planes(s.contours), points, a->noise, a->seed, a->out.c_str());
            return static_cast<int>(kExitOk);
          }};
}

}  // namespace trusmesh::cli

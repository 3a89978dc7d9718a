// `trusmesh sample TRUTH --scheme {1,2,3} --count N [--seed S] [--noise MM]
// [--noise-kind white|hand] [--noise-corr MM] -o SESSION.json`: cuts contours
// from a true surface by one of the seed paper's sampling schemes (Sec. 3.2;
// core/synthetic/shapes.h sample_contours) and writes them as a session, every contour
// with its plane. TRUTH is a closed mesh (.stl .obj .ply .vtp) or a label map
// (.nii.gz ..., its smoothed surface). --count is the number of contours in
// every scheme: scheme 3 draws N planes with one or two arcs each and keeps
// the first N arcs. --noise is a sigma in mm: with --noise-kind white
// (default) independent in-plane Gaussian noise per point (sigma per in-plane
// axis); with hand, the way a hand misplaces a boundary: a smooth offset along
// the contour's in-plane normal, correlated along the arc over --noise-corr mm
// (default 5), plus a per-contour offset, of total sigma --noise. The session
// records how it was made in a top-level "generated_by" object.
#include "app/cli/commands.h"
#include "app/cli/validators.h"

#include "app/cli/truth.h"
#include "core/session/session.h"
#include "core/synthetic/shapes.h"
#include "core/study/study.h"
#include "io/atomic_file.h"
#include "io/session_json.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>

namespace trusmesh::cli {

namespace {


}  // namespace

Command add_sample_command(CLI::App& parent) {
  struct Args {
    std::string truth, out;
    int scheme = 3, count = 20;
    unsigned seed = 1;
    double noise = 0, noise_corr = 5.0, spacing = 0.5, label_sigma = 1.5;
    std::string noise_kind = "white";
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
  app->add_option("--noise", a->noise, "Noise sigma, mm (white: per in-plane axis; hand: of the offset across the boundary)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  app->add_option("--noise-kind", a->noise_kind,
                  "white: independent in-plane Gaussian noise per point; hand: a smooth offset along the in-plane normal, "
                  "correlated along the arc, plus a per-contour offset")
      ->check(CLI::IsMember({"white", "hand"}))
      ->capture_default_str();
  app->add_option("--noise-corr", a->noise_corr, "Hand noise: correlation length along the arc, mm (> 0)")
      ->check(positive_mm())
      ->capture_default_str();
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
            o.noise_kind = a->noise_kind == "hand" ? NoiseKind::Hand : NoiseKind::White;
            o.noise_corr_mm = a->noise_corr;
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
            g["noise_kind"] = a->noise_kind;
            g["noise_corr_mm"] = a->noise_corr;  // used by hand noise only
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
            char noise[96];
            if (a->noise_kind == "hand")
              std::snprintf(noise, sizeof noise, "hand noise %.2f mm (correlation %.3g mm)", a->noise, a->noise_corr);
            else
              std::snprintf(noise, sizeof noise, "white noise %.2f mm", a->noise);
            std::printf("sample: scheme %d, %zu contours (%d closed, %zu open) on %d planes, %ld points, %s, seed %u -> %s\n",
                        a->scheme, s.contours.size(), closed, s.contours.size() - static_cast<size_t>(closed),
                        study::distinct_planes(s.contours), points, noise, a->seed, a->out.c_str());
            return static_cast<int>(kExitOk);
          }};
}

}  // namespace trusmesh::cli

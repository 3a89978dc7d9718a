// `trusmesh assist IMAGE --session IN.json -o OUT.json [--planes K]
// [--min-confidence C] [--speckle FILTER] [--no-beam] [--report R.json]
// [--truth TRUTH.stl]`: assisted contouring headless (issue 12,
// core/assist/assist.h). K times: fit, go to the least-supported plane (the
// studio's N), propose on it (prior: the fitted surface's cut; the slice
// speckle-reduced, io/speckle.h), accept every run whose points all pass
// the confidence, refit. OUT is IN with the accepted runs appended as
// contours (source "proposed", per-point confidence, their plane, sigma
// --proposed-sigma); its image reference is rewritten for OUT's folder.
// The beam (probe origin and axis, world) comes from the session's phantom
// metadata when it has one (`trusmesh phantom`), unless --no-beam. The fits
// use the shipped shape prior unless --prior says otherwise (from 2 partial
// contours a fit without it is far off, and so are the first priors).
// --report writes a JSON object: image, session, output, options, the
// initial fit, one entry per plane (origin, normal, e1, e2, target, its
// support, the prior's length, the runs proposed with their lengths and mean
// confidences, the accepted length and ids, the refit; with --truth each
// accepted run's fraction of points within 1 mm of the truth, and with a
// phantom session's visibility block the fraction where the boundary is
// invisible and the coverage of the plane's visible boundary), the final fit
// and, with --truth, its scores (as `trusmesh eval`: mean, Hausdorff, Dice).
// Bad input (exit 2, message naming the file): a missing or unreadable image
// or session, a session whose image checksum is not IMAGE's, a contour (or
// its plane) outside the image's volume, a session that cannot be fitted,
// bad option values, unwritable outputs. Outputs are written atomically and
// only after the loop succeeded; existing ones are otherwise left untouched.
#include "app/cli/commands.h"

#include "app/cli/truth.h"
#include "core/assist/assist.h"
#include "core/study/assist_score.h"
#include "core/study/evaluate.h"
#include "core/synthetic/phantom_visibility.h"
#include "core/geometry/slice_plane.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/phantom_metadata_json.h"
#include "io/session_image.h"
#include "io/session_json.h"
#include "io/shape_model_io.h"
#include "io/speckle.h"
#include "vspring/errors.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

namespace trusmesh::cli {
namespace {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

struct AssistArgs {
  std::string image, session, output, report, truth;
  int planes = 8;
  double min_confidence = 0.5;
  double proposed_sigma = 0.5;
  std::string speckle = "median";
  std::string prior = "shipped";
  bool no_beam = false;
};

ojson vec(const Eigen::Vector3d& v) { return ojson::array({v.x(), v.y(), v.z()}); }

ojson fit_json(const AssistFit& f) {
  ojson j;
  j["contours"] = f.contours;
  j["points"] = f.points;
  j["iterations"] = f.iterations;
  j["converged"] = f.converged;
  j["fit_ms"] = f.fit_ms;
  j["residual_rms_mm"] = f.residual_rms_mm;
  j["volume_ml"] = f.volume_ml;
  j["unsupported_mm2"] = f.unsupported_mm2;
  return j;
}

/// The session must have been drawn on IMAGE: a stored checksum must be
/// IMAGE's. Without one, a different file name is only a warning.
void check_session_image(const Session& s, const AssistArgs& a) {
  if (!s.image) return;
  if (!s.image->sha256.empty()) {
    const std::string sha = io::sha256_file(a.image);
    if (sha != s.image->sha256)
      throw io::FileError(a.session, "made on another image: its image \"" + s.image->path + "\" has SHA-256 " +
                                         s.image->sha256.substr(0, 12) + "..., " + a.image + " has " + sha.substr(0, 12) +
                                         "... (give the image the contours were drawn on)");
    return;
  }
  const std::string resolved = io::resolve_image_path(s, a.session);
  std::error_code ec;
  if (!fs::equivalent(resolved, a.image, ec) && fs::path(resolved).filename() != fs::path(a.image).filename())
    std::cerr << "warning: " << a.session << ": its image is \"" << s.image->path << "\" (no checksum stored), not "
              << a.image << "\n";
}

/// Every contour, and its plane, must lie in the image's volume (by 2 voxels).
void check_in_volume(const Session& s, const Volume& v, const AssistArgs& a) {
  const double slack = 2.0;
  for (size_t i = 0; i < s.contours.size(); ++i) {
    const Contour& c = s.contours[i];
    const std::string name = "contours[" + std::to_string(i) + "]";
    if (c.plane && !plane_cuts_volume(v.grid, *c.plane))
      throw io::FileError(a.session, name + ".plane: does not cut the volume of " + a.image);
    for (size_t k = 0; k < c.points.size(); ++k) {
      const Eigen::Vector3d ijk = v.world_to_index(c.points[k]);
      for (int d = 0; d < 3; ++d)
        if (ijk[d] < -slack || ijk[d] > v.grid.size[d] - 1 + slack)
          throw io::FileError(a.session, name + ".points[" + std::to_string(k) + "]: outside the volume of " + a.image);
    }
  }
}

int run_assist_command(const AssistArgs& a) {
  const SpeckleFilter filter = [&] {
    try {
      return parse_speckle_filter(a.speckle);
    } catch (const std::invalid_argument& e) {
      throw io::FileError("--speckle", e.what());
    }
  }();
  io::check_writable(a.output);  // nothing is replaced unless every output can be written
  if (!a.report.empty()) io::check_writable(a.report);
  if (!fs::exists(a.image)) throw io::FileError(a.image, "no such file");

  Session session = io::read_session(a.session);
  check_session_image(session, a);
  const Volume volume = io::read_image(a.image);
  check_in_volume(session, volume, a);
  std::optional<vspring::TriMesh> truth;
  if (!a.truth.empty()) truth = read_truth(a.truth);

  AssistOptions o;
  o.planes = a.planes;
  o.min_confidence = a.min_confidence;
  o.proposed_uncertainty_mm = a.proposed_sigma;
  o.fit = session.fit;
  if (session.uncertainty_mm) o.fit.uncertainty_mm = *session.uncertainty_mm;
  std::string prior_name = o.fit.prior ? io::shipped_shape_model_label() + ", from the session" : "none, from the session";
  if (a.prior == "none") {
    o.fit.prior = nullptr;
    prior_name = "none";
  } else if (a.prior == "shipped") {
    o.fit.prior = io::shipped_prior();
    prior_name = o.fit.prior ? io::shipped_shape_model_label() : "none (this build has no shipped model)";
  } else if (a.prior != "session") {
    auto f = std::make_shared<const io::ShapeModelFile>(io::read_shape_model(a.prior));
    o.fit.prior = std::shared_ptr<const vspring::ShapeModel>(f, &f->model);
    prior_name = a.prior;
  }
  if (filter != SpeckleFilter::off)
    o.filter = [filter](std::vector<float>& px, const SliceGrid& g) { reduce_speckle(filter, px, g.width, g.height, g.spacing); };
  std::optional<PhantomMetadata> md;
  if (session.extra.count("phantom")) md = io::phantom_metadata_of(session, a.session);
  if (md && !a.no_beam) o.beam = BeamModel{md->probe_origin, md->probe_axis.normalized()};
  std::unique_ptr<PhantomVisibility> vis;
  if (md && md->visibility && truth) vis = std::make_unique<PhantomVisibility>(*md);

  AssistResult r;
  try {
    r = run_assist(volume, session, o, [&](const AssistProgress& p) {
      if (p.plane)
        std::fprintf(stderr, "assist: plane %d/%d: %zu runs proposed, %.1f mm accepted%s\n", p.step + 1, p.planes,
                     p.plane->run_mm.size(), p.plane->accepted_mm,
                     p.plane->skipped.empty() ? "" : (" (" + p.plane->skipped + ")").c_str());
      return true;
    });
  } catch (const vspring::InputError& e) {
    throw io::FileError(a.session, e.what());
  }
  io::rebase_image(r.session, a.session, a.output);

  std::optional<AssistScore> score;
  std::optional<Evaluation> eval;
  if (truth) {
    score = score_assist(r, *truth, vis.get());
    eval = evaluate_surfaces(*truth, vspring::triangulate(r.final_fit.mesh));
  }

  // Outputs, atomically, only now.
  io::write_session(a.output, r.session);
  if (!a.report.empty()) {
    ojson j;
    j["image"] = a.image;
    j["session"] = a.session;
    j["output"] = a.output;
    if (truth) j["truth"] = a.truth;
    ojson opt;
    opt["planes"] = a.planes;
    opt["min_confidence"] = a.min_confidence;
    opt["proposed_uncertainty_mm"] = a.proposed_sigma;
    opt["speckle"] = speckle_filter_name(filter);
    opt["prior"] = prior_name;
    opt["min_beam_cos"] = o.min_beam_cos;
    opt["beam"] = o.beam ? ojson{{"probe_origin", vec(o.beam->probe_origin)}, {"probe_axis", vec(o.beam->probe_axis)}}
                         : ojson(nullptr);
    j["options"] = opt;
    j["initial_fit"] = fit_json(r.initial_fit);
    ojson planes = ojson::array();
    for (size_t i = 0; i < r.planes.size(); ++i) {
      const AssistPlane& p = r.planes[i];
      ojson pj;
      pj["step"] = p.step;
      pj["origin"] = vec(p.plane.origin);
      pj["normal"] = vec(p.plane.normal);
      pj["e1"] = vec(p.e1);
      pj["e2"] = vec(p.e2);
      pj["target"] = vec(p.target);
      pj["target_support_mm"] = p.target_support_mm;
      pj["prior_mm"] = p.prior_mm;
      if (!p.skipped.empty()) pj["skipped"] = p.skipped;
      ojson prop;
      prop["count"] = p.run_mm.size();
      prop["length_mm"] = p.run_mm;
      prop["mean_confidence"] = p.run_confidence;
      prop["mean_point_confidence"] = p.mean_confidence;
      pj["proposals"] = prop;
      pj["accepted_mm"] = p.accepted_mm;
      pj["accepted_length_mm"] = p.accepted_run_mm;
      pj["accepted_ids"] = p.accepted_ids;
      if (score) {
        ojson runs = ojson::array();
        for (const AssistRunScore& rs : score->planes[i].runs) {
          ojson rj;
          rj["id"] = rs.id;
          rj["points"] = rs.points;
          rj["within_1mm"] = rs.within_1mm;
          if (vis) rj["invisible"] = rs.hidden;
          runs.push_back(rj);
        }
        pj["accepted_scores"] = runs;
        pj[vis ? "visible_mm" : "cut_mm"] = score->planes[i].visible_mm;
        pj["covered_mm"] = score->planes[i].covered_mm;
      }
      pj["fit"] = fit_json(p.fit);
      pj["seconds"] = p.seconds;
      planes.push_back(pj);
    }
    j["planes"] = planes;
    ojson fin;
    fin["contours"] = r.session.contours.size();
    fin["proposed_contours"] = r.accepted_contours();
    fin["accepted_mm"] = r.accepted_mm();
    fin["fit"] = fit_json(r.planes.empty() ? r.initial_fit : r.planes.back().fit);
    if (score) {
      fin["accepted_points"] = score->points;
      fin["within_1mm"] = score->precision();
      if (vis) {
        fin["invisible"] = score->hidden_fraction();
        fin["coverage_visible"] = score->coverage();
      } else {
        fin["coverage_cut"] = score->coverage();
      }
    }
    if (eval) {
      const ojson scores = evaluation_json(*eval);  // as `trusmesh eval --json`
      for (auto it = scores.begin(); it != scores.end(); ++it) fin[it.key()] = it.value();
    }
    j["final"] = fin;
    j["cancelled"] = r.cancelled;
    j["trusmesh_version"] = version();
    io::write_text_atomically(a.report, j.dump(2) + "\n");
  }

  std::printf("assist: %d planes, %d contours proposed and accepted (%.1f mm), session %zu contours -> %s\n",
              static_cast<int>(r.planes.size()), r.accepted_contours(), r.accepted_mm(), r.session.contours.size(),
              a.output.c_str());
  if (score)
    std::printf("accepted points: %ld, %.1f%% within 1 mm of the truth%s\n", score->points, 100 * score->precision(),
                vis ? (", " + std::to_string(100 * score->hidden_fraction()).substr(0, 4) + "% invisible, coverage " +
                       std::to_string(100 * score->coverage()).substr(0, 4) + "% of the visible boundary")
                          .c_str()
                    : "");
  if (eval)
    std::printf("surface: mean %.3f mm, Hausdorff %.3f mm, Dice %.4f\n", eval->symmetric.mean, eval->symmetric.max,
                eval->dice);
  return kExitOk;
}

}  // namespace

Command add_assist_command(CLI::App& parent) {
  auto a = std::make_shared<AssistArgs>();
  CLI::App* sub = parent.add_subcommand(
      "assist", "Assisted contouring: K times fit, go to the least-supported plane, propose the boundary, accept, refit");
  sub->add_option("image", a->image, "The image the session was drawn on (.mha, .nii.gz, .nrrd, ...)")->required();
  sub->add_option("--session", a->session, "Input session (trusmesh.session JSON), at least 2 contours")->required();
  sub->add_option("-o,--output", a->output, "Output session: the input plus the accepted contours")->required();
  sub->add_option("--planes", a->planes, "Planes to visit (K)")->check(CLI::Range(1, 100))->capture_default_str();
  sub->add_option("--min-confidence", a->min_confidence, "Accept runs whose points all have at least this confidence")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            try {
              size_t used = 0;
              const double c = std::stod(text, &used);
              if (used == text.size() && c > 0 && c <= 1) return "";
            } catch (const std::exception&) {
            }
            return "must be a number in (0, 1], got '" + text + "'";
          },
          "(0,1]", "confidence"))
      ->capture_default_str();
  sub->add_option("--proposed-sigma", a->proposed_sigma, "Uncertainty sigma (mm) stored with each accepted contour")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  sub->add_option("--speckle", a->speckle, "Speckle reduction before detection: off, median, curvature-flow, anisotropic-diffusion")
      ->capture_default_str();
  sub->add_option("--prior", a->prior,
                  "Shape prior of the fits: 'shipped' (default: from a few partial contours the fit needs it), 'none', "
                  "'session' (the session's \"fit\".\"prior\"), or a model file")
      ->type_name("MODEL")
      ->capture_default_str();
  sub->add_flag("--no-beam", a->no_beam, "Ignore the probe's beam direction from the session's phantom metadata");
  sub->add_option("--report", a->report, "Also write a JSON report (per plane: proposals, accepted length, fit)");
  sub->add_option("--truth", a->truth, "True surface (mesh or label map): score the accepted runs and the final surface");
  sub->footer("Exit status: 0 done, 2 bad input.");
  return {sub, [a] { return run_assist_command(*a); }};
}

}  // namespace trusmesh::cli

// app/studio/fit/fit_worker.h — the studio's live V-Spring fit, off the GUI
// thread. request() returns at once; one worker thread fits the newest input
// and a newer request cancels an older fit in flight (through the
// FitOptions observer). For each input it delivers up to two results:
//
//   1. a preview: vspring::Solver warm-started from the previous surface
//      (only when there is one at the same resolution), at the base level
//      only and then refined by Catmull–Clark without a re-fit: a few ms,
//      but with few contours it can differ from a cold fit by several %
//      (docs/method.md);
//   2. the final result: vspring::fit_contours from scratch, with the
//      session's "fit" options exactly as `trusmesh fit SESSION` reads them,
//      so that its numbers equal the command line's on the saved session.
//
// With each surface come what the views and the panel need, computed in the
// worker too: mesh statistics (volume, area, Euler), the support map
// (core/assist/guidance.h), the unsupported area, the drawing warnings and a
// MeshSlicer for the 2D outline.
#pragma once

#include "core/session/session.h"
#include "core/synthetic/shapes.h"
#include "vspring/deform.h"
#include "vspring/validate.h"

#include <QObject>
#include <QThreadPool>

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace trusmesh::studio {

/// Distance (mm) beyond which a surface point counts as unsupported (guessed).
inline constexpr double kUnsupportedMm = 5.0;

/// Most frames kept of a cold fit's convergence (FitOutcome::convergence).
inline constexpr int kMaxConvergenceFrames = 48;

/// Keeps every stride-th of the meshes it is offered, halving the frames and
/// doubling the stride whenever they would exceed `max_frames`; the first
/// (M0) is always kept. finish() appends the final surface.
class ConvergenceRecorder {
 public:
  explicit ConvergenceRecorder(int max_frames = kMaxConvergenceFrames) : max_(max_frames < 2 ? 2 : max_frames) {}
  void offer(const vspring::QuadMesh& mesh);
  std::vector<vspring::QuadMesh> finish(const vspring::QuadMesh& final_mesh);
  int offered() const { return offered_; }

 private:
  int max_;
  int stride_ = 1;
  int offered_ = 0;
  std::vector<vspring::QuadMesh> frames_;
};

/// One delivered fit result (immutable once delivered).
struct FitOutcome {
  enum class Kind { Preview, Final, Failed };
  Kind kind = Kind::Failed;
  quint64 generation = 0;       ///< of the request it answers
  vspring::FitResult fit;       ///< mesh (refined, world mm), base mesh, report
  vspring::MeshStats stats;     ///< of fit.mesh: volume, area, Euler, watertight
  std::vector<double> support;  ///< per vertex of fit.mesh: mm to the nearest contour point
  double unsupported_mm2 = 0;   ///< area farther than kUnsupportedMm from every contour point
  std::vector<std::string> warnings;  ///< the fit's and core's drawing_warnings, in that order
  std::shared_ptr<const MeshSlicer> slicer;  ///< cuts fit.mesh by planes (null if it could not be built)
  std::vector<Contour> contours;  ///< the session contours it was fitted to
  vspring::FitOptions options;    ///< the options used (observer cleared)
  std::optional<double> uncertainty_mm;  ///< the session's default uncertainty (Session::uncertainty_mm) it was fitted with
  std::string error;              ///< Kind::Failed: why (e.g. "at least 2 contours are needed ...")
  /// Cold fits (Kind::Final): the surface as it converged, from the placed
  /// template M0 to the final, refined surface Mf (the seed's Fig. 14c), at
  /// most kMaxConvergenceFrames meshes evenly spread over the iterations.
  std::vector<vspring::QuadMesh> convergence;
  double worker_ms = 0;           ///< fit + statistics in the worker
  std::chrono::steady_clock::time_point requested;  ///< when request() was called
  bool ok() const { return kind != Kind::Failed; }
};

class FitWorker : public QObject {
  Q_OBJECT
 public:
  explicit FitWorker(QObject* parent = nullptr);
  ~FitWorker() override;  ///< cancels the fit in flight and waits for it

  /// Fits `session`'s contours with its fit options (its `fit`), off the GUI
  /// thread; returns at once. Supersedes any older request.
  void request(const Session& session);
  /// Whether `session` is the input of the latest request (contours, fit
  /// settings and the default uncertainty).
  bool isLatestInput(const Session& session) const;
  /// Forgets the warm start (a new session): the next fit starts cold.
  void reset();
  /// With false, only cold fits (no preview). Default true.
  void setWarmPreview(bool on) { warm_preview_ = on; }
  bool warmPreview() const { return warm_preview_; }

  /// The newest delivered result (preview, final or failure), or null.
  const std::shared_ptr<const FitOutcome>& current() const { return current_; }
  /// The final result of the latest request, or null while it is pending
  /// (or if that request failed).
  std::shared_ptr<const FitOutcome> finalResult() const;
  /// True until the latest request's final result (or failure) is delivered.
  bool busy() const { return requested_gen_ != done_gen_; }
  quint64 generation() const { return requested_gen_; }

 signals:
  /// A result was delivered (current() is it).
  void updated(std::shared_ptr<const trusmesh::studio::FitOutcome> outcome);
  /// The latest request is done (final result or failure delivered).
  void idle();

 private:
  struct Job;
  void deliver(std::shared_ptr<FitOutcome> outcome);

  QThreadPool pool_;  // one thread: fits run one after the other
  std::shared_ptr<std::atomic<quint64>> latest_;  // read by the worker's observer
  std::shared_ptr<std::atomic<bool>> reset_pending_;
  std::shared_ptr<vspring::Solver> solver_;  // used by the worker thread only
  quint64 requested_gen_ = 0, done_gen_ = 0;
  std::vector<Contour> last_contours_;
  vspring::FitOptions last_options_;
  std::optional<double> last_uncertainty_;
  bool has_request_ = false;
  bool warm_preview_ = true;
  std::shared_ptr<const FitOutcome> current_;
};

}  // namespace trusmesh::studio

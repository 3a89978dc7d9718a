#include "app/studio/fit/fit_worker.h"

#include "app/studio/model/fit_settings.h"
#include "core/assist/guidance.h"
#include "vspring/errors.h"
#include "vspring/subdivision.h"

#include <QtConcurrent/QtConcurrent>

namespace trusmesh::studio {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

}  // namespace

struct FitWorker::Job {
  quint64 generation = 0;
  std::vector<vspring::Contour> input;  // the fitter's form of `contours`
  std::vector<Contour> contours;
  vspring::FitOptions options;
  std::optional<double> uncertainty_mm;  // the session's default
  bool warm_preview = true;
  Clock::time_point requested;
};

FitWorker::FitWorker(QObject* parent)
    : QObject(parent),
      latest_(std::make_shared<std::atomic<quint64>>(0)),
      reset_pending_(std::make_shared<std::atomic<bool>>(false)),
      solver_(std::make_shared<vspring::Solver>()) {
  pool_.setMaxThreadCount(1);
  pool_.setExpiryTimeout(-1);  // keep the thread: no start-up cost per fit
}

FitWorker::~FitWorker() {
  latest_->store(~quint64{0});  // every job in flight or queued is now stale
  pool_.clear();
  pool_.waitForDone();
}

bool FitWorker::isLatestInput(const Session& s) const {
  return has_request_ && s.uncertainty_mm == last_uncertainty_ && same_fit_settings(s.fit, last_options_) &&
         same_fit_contours(s.contours, last_contours_);
}

void FitWorker::reset() { reset_pending_->store(true); }

std::shared_ptr<const FitOutcome> FitWorker::finalResult() const {
  if (busy() || !current_ || current_->kind != FitOutcome::Kind::Final || current_->generation != requested_gen_)
    return nullptr;
  return current_;
}

void FitWorker::request(const Session& session) {
  auto job = std::make_shared<Job>();
  job->generation = ++requested_gen_;
  job->input = to_fit_input(session);
  job->contours = session.contours;
  job->options = session.fit;
  job->options.observer = nullptr;
  job->uncertainty_mm = session.uncertainty_mm;
  job->warm_preview = warm_preview_;
  job->requested = Clock::now();
  last_contours_ = session.contours;
  last_options_ = job->options;
  last_uncertainty_ = session.uncertainty_mm;
  has_request_ = true;
  latest_->store(job->generation);
  pool_.clear();  // queued, not started: superseded

  // The worker runs only while this object exists (the destructor waits for
  // it), and Qt drops events posted to a deleted object: `self` is safe.
  FitWorker* self = this;
  auto latest = latest_;
  auto reset = reset_pending_;
  auto solver = solver_;
  QtConcurrent::run(&pool_, [self, job, latest, reset, solver] {
    const quint64 gen = job->generation;
    auto stale = [&] { return latest->load() != gen; };
    if (stale()) return;
    if (reset->exchange(false)) solver->reset();
    auto send = [&](std::shared_ptr<FitOutcome> o) {
      QMetaObject::invokeMethod(self, [self, o] { self->deliver(o); }, Qt::QueuedConnection);
    };
    auto outcome = [&](FitOutcome::Kind kind) {
      auto o = std::make_shared<FitOutcome>();
      o->kind = kind;
      o->generation = gen;
      o->contours = job->contours;
      o->options = job->options;
      o->uncertainty_mm = job->uncertainty_mm;
      o->requested = job->requested;
      return o;
    };
    // Statistics, support map, warnings and slicer of a fitted surface.
    auto finish = [&](FitOutcome& o, vspring::FitResult&& r, Clock::time_point t0) {
      o.fit = std::move(r);
      o.stats = vspring::mesh_stats(o.fit.mesh);
      o.support = support_map(o.fit.mesh, o.contours);
      o.unsupported_mm2 = unsupported_area(o.fit.mesh, o.support, kUnsupportedMm);
      o.warnings = o.fit.report.warnings;
      for (auto& w : drawing_warnings(o.fit.mesh, o.contours)) o.warnings.push_back(std::move(w));
      try {
        o.slicer = std::make_shared<const MeshSlicer>(vspring::triangulate(o.fit.mesh));
      } catch (const std::exception&) {
        o.slicer = nullptr;  // a non-manifold surface: no 2D outline
      }
      o.worker_ms = ms_since(t0);
    };

    vspring::FitOptions options = job->options;
    options.observer = [latest, gen](int, int, const vspring::QuadMesh&) { return latest->load() == gen; };
    // The options of a cold fit: also keep its convergence frames.
    auto recording = [&](ConvergenceRecorder& recorder) {
      vspring::FitOptions r = options;
      r.observer = [&recorder, latest, gen](int, int, const vspring::QuadMesh& m) {
        recorder.offer(m);
        return latest->load() == gen;
      };
      return r;
    };
    try {
      solver->set_options(options);  // a changed resolution drops the warm start
      if (!solver->last_base_mesh()) {
        // No previous surface: the solver's fit is the cold fit (the same
        // code path as fit_contours), and it primes the warm start.
        const auto t0 = Clock::now();
        ConvergenceRecorder recorder;
        solver->set_options(recording(recorder));
        struct Restore {  // the solver must not keep an observer of this scope, even on a throw
          vspring::Solver& solver;
          const vspring::FitOptions& options;
          ~Restore() { solver.set_options(options); }
        } restore{*solver, options};
        vspring::FitResult r = solver->fit(job->input);
        auto o = outcome(FitOutcome::Kind::Final);
        o->convergence = recorder.finish(r.mesh);
        finish(*o, std::move(r), t0);
        if (!stale()) send(o);
        return;
      }
      if (job->warm_preview) {
        // The preview: the warm-started base level only (384 quads at the
        // default resolution, a few ms), refined by Catmull–Clark without
        // re-fitting; the cold fit that follows replaces it.
        const auto t0 = Clock::now();
        vspring::FitOptions base = options;
        base.levels = 0;
        solver->set_options(base);
        vspring::FitResult r;
        try {
          r = solver->fit(job->input);
        } catch (...) {
          solver->set_options(options);
          throw;
        }
        solver->set_options(options);
        for (int level = 0; level < options.levels; ++level) r.mesh = vspring::catmull_clark(r.mesh);
        auto o = outcome(FitOutcome::Kind::Preview);
        finish(*o, std::move(r), t0);
        if (stale()) return;
        send(o);
      }
      const auto t0 = Clock::now();
      ConvergenceRecorder recorder;
      vspring::FitResult r = vspring::fit_contours(job->input, recording(recorder));
      auto o = outcome(FitOutcome::Kind::Final);
      o->convergence = recorder.finish(r.mesh);
      finish(*o, std::move(r), t0);
      if (!stale()) send(o);
    } catch (const vspring::Cancelled&) {
      // superseded by a newer request
    } catch (const std::exception& e) {
      if (stale()) return;
      auto o = outcome(FitOutcome::Kind::Failed);
      o->error = e.what();
      send(o);
    }
  });
}

void ConvergenceRecorder::offer(const vspring::QuadMesh& mesh) {
  if (offered_++ % stride_ != 0) return;
  frames_.push_back(mesh);
  if (static_cast<int>(frames_.size()) < max_) return;
  // Full: keep the even ones (offers 0, 2s, 4s, ...), take every 2s-th from now.
  std::vector<vspring::QuadMesh> kept;
  for (size_t i = 0; i < frames_.size(); i += 2) kept.push_back(std::move(frames_[i]));
  frames_ = std::move(kept);
  stride_ *= 2;
  // The next offer to keep is the next multiple of the new stride.
}

std::vector<vspring::QuadMesh> ConvergenceRecorder::finish(const vspring::QuadMesh& final_mesh) {
  std::vector<vspring::QuadMesh> out = std::move(frames_);
  if (static_cast<int>(out.size()) >= max_) out.pop_back();
  out.push_back(final_mesh);
  frames_.clear();
  return out;
}

void FitWorker::deliver(std::shared_ptr<FitOutcome> outcome) {
  if (outcome->generation != requested_gen_) return;  // a newer request is on its way
  current_ = std::move(outcome);
  if (current_->kind != FitOutcome::Kind::Preview) done_gen_ = current_->generation;
  emit updated(current_);
  if (!busy()) emit idle();
}

}  // namespace trusmesh::studio

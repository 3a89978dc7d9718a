// app/studio/main_window.cpp — the studio's window (app/studio/main_window.h).
// Long (about 650 lines) because it is where the parts are wired together:
// the actions and their keys, the menus, the docks, loading off the GUI
// thread and its progress, the title and the recent files. Each of those is
// a few dozen lines of Qt wiring with no logic of its own; the logic lives
// in core/, app/studio/model/ and the views and controllers it connects.
#include "app/studio/main_window.h"
#include "app/studio/panels/wheel_guard.h"

#include "app/studio/export_actions.h"
#include "app/studio/recovery.h"
#include "app/studio/views/render_setup.h"
#include "app/studio/fit/live_fit.h"
#include "app/studio/assist/proposal.h"
#include "app/studio/assist/snapping.h"
#include "core/session/contour_list.h"
#include "io/session_json.h"

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QCloseEvent>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QPainter>
#include <QPointer>
#include <QProgressBar>
#include <QScrollArea>
#include <QSettings>
#include <QSplitter>
#include <QStatusBar>
#include <QToolBar>
#include <QToolButton>
#include <QtConcurrent/QtConcurrent>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace trusmesh::studio {

namespace {
constexpr int kMaxRecent = 8;
const char* kRecentKey = "recent";
}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setObjectName("trusmeshStudio");
  configure_multisampling();  // before the first view (no-op if main() chose already)
  slice_ = new SliceViewWidget(&coord_, &model_, this);
  slice_->setObjectName("sliceView");
  volume_ = new VolumeViewWidget(&coord_, &model_, this);
  volume_->setObjectName("volumeView");
  auto* split = new QSplitter(Qt::Horizontal, this);
  split->addWidget(slice_);
  split->addWidget(volume_);
  split->setStretchFactor(0, 3);
  split->setStretchFactor(1, 2);
  split->setChildrenCollapsible(false);
  setCentralWidget(split);

  panel_ = new ContourPanel(&coord_, &model_, this);
  auto* dock = new QDockWidget(tr("Contours and display"), this);
  dock->setObjectName("panelDock");
  dock->setWidget(panel_);
  dock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
  addDockWidget(Qt::RightDockWidgetArea, dock);
  resizeDocks({dock}, {340}, Qt::Horizontal);

  // The live fit and its panel, docked below the contour panel.
  live_fit_ = new LiveFit(&coord_, &model_, slice_, volume_, this);
  {
    auto* scroll = new QScrollArea(this);
    scroll->setWidget(live_fit_->panel());
    scroll->setWidgetResizable(true);
    scroll->setFrameShape(QFrame::NoFrame);
    auto* fit_dock = new QDockWidget(tr("Fit"), this);
    fit_dock->setObjectName("fitDock");
    fit_dock->setWidget(scroll);
    fit_dock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
    splitDockWidget(dock, fit_dock, Qt::Vertical);
  }
  connect(live_fit_, &LiveFit::message, this, [this](const QString& m) { statusBar()->showMessage(m, 5000); });
  // Propose contours (P): detector runs in the 2D view until Enter / a click / Esc.
  proposals_ = new ProposalController(&coord_, &model_, live_fit_, slice_, this);
  connect(proposals_, &ProposalController::message, this, [this](const QString& m) { statusBar()->showMessage(m, 8000); });
  connect(proposals_, &ProposalController::proposalsChanged, this, [this] { updateStrokeActions(); });

  // Snapping in Draw mode (G): the slice view's finished strokes go through it.
  snap_ = new SnapController(&coord_, &model_, slice_, this);
  connect(snap_, &SnapController::message, this, [this](const QString& m) { statusBar()->showMessage(m, 5000); });

  buildActions();
  buildMenus();
  buildStatusBar();
  export_actions_ = new ExportActions(this);  // adds its actions to the File menu
  recovery_ = new Recovery(this);

  watcher_ = new QFutureWatcher<LoadedImage>(this);
  connect(watcher_, &QFutureWatcher<LoadedImage>::finished, this, [this] {
    LoadedImage r = watcher_->result();
    loading_ = false;
    progress_->hide();
    cancel_button_->hide();
    for (const char* n : {"openImage", "openSession", "openDefault"}) action(n)->setEnabled(true);
    recent_menu_->setEnabled(true);
    auto apply = std::move(pending_apply_);
    pending_apply_ = nullptr;
    if (r.cancelled) {
      statusBar()->showMessage(tr("Loading cancelled"), 4000);
      emit loaded(false);
      return;
    }
    if (!r.error.empty()) {
      showError(QString::fromStdString(r.error));
      emit loaded(false);
      return;
    }
    if (apply) apply(r);
    emit loaded(true);
  });

  connect(slice_, &SliceViewWidget::cursorInfo, this, [this](double x, double y, double z, double v) {
    pos_label_->setText(QString::asprintf("(%.2f, %.2f, %.2f) mm", x, y, z));
    value_label_->setText(std::isnan(v) ? tr("outside") : QString::asprintf("value %.4g", v));
  });
  connect(slice_, &SliceViewWidget::cursorLeft, this, [this] {
    pos_label_->setText(" ");
    value_label_->setText(" ");
  });
  connect(slice_, &SliceViewWidget::strokeChanged, this, &MainWindow::updateStrokeActions);
  connect(slice_, &SliceViewWidget::contourCommitted, this, [this](int id) {
    if (snap_->enabled() && !snap_->summary().isEmpty())
      statusBar()->showMessage(tr("Contour %1 added. %2").arg(id).arg(snap_->summary()), 8000);
    else
      statusBar()->showMessage(tr("Contour %1 added").arg(id), 3000);
  });
  connect(&coord_, &SliceCoordinator::speckleChanged, this, [this] {
    const QString name = QString::fromLatin1(speckle_filter_name(coord_.speckle()));
    for (QAction* a : findChildren<QAction*>())
      if (a->property("speckle").isValid()) a->setChecked(a->property("speckle").toString() == name);
  });
  connect(&coord_, &SliceCoordinator::planeChanged, this, &MainWindow::updatePlaneStatus);
  connect(&coord_, &SliceCoordinator::toolChanged, this, [this](StudioTool t) {
    action("navigate")->setChecked(t == StudioTool::Navigate);
    action("draw")->setChecked(t == StudioTool::Draw);
    action("windowLevel")->setChecked(t == StudioTool::WindowLevel);
    updateStrokeActions();
  });
  connect(&model_, &SessionModel::dirtyChanged, this, [this](bool d) { setWindowModified(d); });
  connect(&model_, &SessionModel::contoursChanged, this, [this] {
    action("undo")->setEnabled(model_.canUndo());
    action("redo")->setEnabled(model_.canRedo());
  });
  connect(&model_, &SessionModel::selectionChanged, this, &MainWindow::selectionMoved);
  connect(panel_, &ContourPanel::deleteRequested, this, [this] { action("delete")->trigger(); });
  connect(panel_, &ContourPanel::autoRequested, this, [this] { action("autoWL")->trigger(); });
  connect(panel_, &ContourPanel::resetRequested, this, [this] { action("resetWL")->trigger(); });

  updateTitle();
  updateStrokeActions();
  updatePlaneStatus();
  // The panels' spin boxes and sliders take the wheel only with focus: a
  // wheel over the Fit panel scrolls it (issue 20: it used to set sigma).
  guard_wheel(this);
  resize(1600, 1000);
}

MainWindow::~MainWindow() {
  if (cancel_flag_) cancel_flag_->store(true);
  if (watcher_) watcher_->waitForFinished();
}

QAction* MainWindow::makeAction(const QString& name, const QString& text, const QKeySequence& key, std::function<void()> fn) {
  auto* a = new QAction(text, this);
  a->setObjectName(name);
  if (!key.isEmpty()) a->setShortcut(key);
  a->setShortcutContext(Qt::WindowShortcut);
  connect(a, &QAction::triggered, this, [fn = std::move(fn)] { fn(); });
  addAction(a);  // shortcuts work whether or not the action is in a menu
  return a;
}

QAction* MainWindow::action(const QString& name) const { return findChild<QAction*>(name); }

void MainWindow::buildActions() {
  // Files
  makeAction("openImage", tr("Open &Image..."), QKeySequence::Open, [this] {
    if (!maybeDiscard()) return;
    const QString p = QFileDialog::getOpenFileName(this, tr("Open image"), QString(),
                                                   tr("Images (*.mha *.mhd *.nrrd *.nhdr *.nii *.nii.gz);;All files (*)"));
    if (!p.isEmpty()) openImage(p);
  });
  makeAction("openSession", tr("Open &Session..."), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_O), [this] {
    if (!maybeDiscard()) return;
    const QString p = QFileDialog::getOpenFileName(this, tr("Open session"), QString(), tr("Sessions (*.json);;All files (*)"));
    if (!p.isEmpty()) openSession(p);
  });
  makeAction("openDefault", tr("Open the &Demo Phantom"), QKeySequence(), [this] {
    if (maybeDiscard()) openDefault();
  });
  makeAction("save", tr("&Save Session"), QKeySequence::Save, [this] {
    if (doc_.session_path().empty())
      action("saveAs")->trigger();
    else
      saveSession(sessionPath());
  });
  makeAction("saveAs", tr("Save Session &As..."), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_S), [this] {
    const QString start = QString::fromStdString(doc_.save_as_start());
    const QString p = QFileDialog::getSaveFileName(this, tr("Save session"), start, tr("Sessions (*.json)"));
    if (!p.isEmpty()) saveSession(p.endsWith(".json") ? p : p + ".json");
  });
  makeAction("quit", tr("&Quit"), QKeySequence(Qt::CTRL | Qt::Key_Q), [this] { close(); });

  // Modes (explicit and exclusive)
  auto* modes = new QActionGroup(this);
  auto mode = [&](const char* name, const QString& text, Qt::Key key, StudioTool t, const QString& tip) {
    QAction* a = makeAction(name, text, QKeySequence(key), [this, t] { coord_.setTool(t); });
    a->setCheckable(true);
    a->setToolTip(tip);
    modes->addAction(a);
    return a;
  };
  mode("navigate", tr("&Navigate"), Qt::Key_V, StudioTool::Navigate,
       tr("Navigate (V): drag tilts, Shift+drag slides, wheel moves, right-drag zooms, middle-drag pans"))
      ->setChecked(true);
  mode("draw", tr("&Draw"), Qt::Key_D, StudioTool::Draw,
       tr("Draw (D): drag = freehand stroke, clicks = polyline, Enter / double-click finishes, Shift+Enter closes"));
  mode("windowLevel", tr("&Window/Level"), Qt::Key_W, StudioTool::WindowLevel,
       tr("Window/level (W): drag right widens the window, drag down raises the level"));

  // View
  makeAction("axial", tr("&Axial"), QKeySequence(Qt::Key_A), [this] { snap(Orientation::Axial); });
  makeAction("sagittal", tr("&Sagittal"), QKeySequence(Qt::Key_S), [this] { snap(Orientation::Sagittal); });
  makeAction("coronal", tr("&Coronal"), QKeySequence(Qt::Key_C), [this] { snap(Orientation::Coronal); });
  makeAction("reset", tr("&Reset View"), QKeySequence(Qt::Key_R), [this] { resetView(); });
  makeAction("nextPlane", tr("&Next Plane"), QKeySequence(Qt::Key_N), [this] { live_fit_->goToNextPlane(); })
      ->setToolTip(tr("Next plane (N): the slice through the least-supported part of the fitted surface, crossing it"));
  makeAction("propose", tr("&Propose Contours"), QKeySequence(Qt::Key_P), [this] {
    proposals_->propose();
    updateStrokeActions();
  })->setToolTip(ProposalController::actionToolTip());
  // View > Speckle reduction: exclusive, K cycles through them.
  auto* speckles = new QActionGroup(this);
  speckles->setExclusive(true);
  const std::pair<SpeckleFilter, QString> speckle_items[] = {
      {SpeckleFilter::off, tr("&Off")},
      {SpeckleFilter::median, tr("&Median")},
      {SpeckleFilter::curvature_flow, tr("&Curvature Flow")},
      {SpeckleFilter::anisotropic_diffusion, tr("&Anisotropic Diffusion")}};
  const char* speckle_names[] = {"speckleOff", "speckleMedian", "speckleCurvatureFlow", "speckleAnisotropicDiffusion"};
  for (int i = 0; i < 4; ++i) {
    const SpeckleFilter f = speckle_items[i].first;
    QAction* a = makeAction(speckle_names[i], speckle_items[i].second, QKeySequence(), [this, f] { setSpeckle(f); });
    a->setCheckable(true);
    a->setChecked(f == coord_.speckle());
    a->setProperty("speckle", QString::fromLatin1(speckle_filter_name(f)));
    speckles->addAction(a);
  }
  makeAction("speckleNext", tr("&Next Speckle Filter"), QKeySequence(Qt::Key_K), [this] {
    const std::vector<SpeckleFilter> all = speckle_filters();
    const auto it = std::find(all.begin(), all.end(), coord_.speckle());
    setSpeckle(it == all.end() || it + 1 == all.end() ? all.front() : *(it + 1));
  })->setToolTip(tr("Speckle reduction (K): off, median, curvature flow, anisotropic diffusion, in turn"));
  makeAction("autoWL", tr("A&uto Window/Level"), QKeySequence(Qt::CTRL | Qt::Key_J),
             [this] { coord_.setWindowLevel(slice_->autoWindowLevel()); });
  makeAction("resetWL", tr("Reset Window/&Level"), QKeySequence(), [this] { coord_.setWindowLevel(doc_.initial_window_level()); });

  // Drawing
  QAction* finish = makeAction("finish", tr("&Finish Contour"), QKeySequence(Qt::Key_Return), [this] {
    if (!slice_->finishStroke(false)) proposals_->acceptAll();  // no stroke to finish: accept the proposed runs
  });
  finish->setShortcuts({QKeySequence(Qt::Key_Return), QKeySequence(Qt::Key_Enter)});
  QAction* close_it = makeAction("close", tr("Finish and &Close Contour"), QKeySequence(Qt::SHIFT | Qt::Key_Return),
                                 [this] { slice_->finishStroke(true); });
  close_it->setShortcuts({QKeySequence(Qt::SHIFT | Qt::Key_Return), QKeySequence(Qt::SHIFT | Qt::Key_Enter)});
  QAction* snapping = makeAction("snapping", tr("Snap to &Boundary"), QKeySequence(Qt::Key_G),
                                 [this] { snap_->setEnabled(!snap_->enabled()); });
  snapping->setCheckable(true);
  snapping->setChecked(snap_->enabled());
  snapping->setToolTip(tr("Snap (G), in Draw mode: a finished stroke moves onto the boundary within ±2 mm where the "
                          "image shows it clearly, and stays as drawn elsewhere"));
  // The toggle's state follows the controller (triggered() flips the check first; keep them equal).
  connect(snap_, &SnapController::enabledChanged, snapping, [snapping](bool on) { snapping->setChecked(on); });
  connect(snapping, &QAction::triggered, this, [this, snapping] { snapping->setChecked(snap_->enabled()); });
  makeAction("dropLast", tr("&Remove Last Point"), QKeySequence(Qt::Key_Backspace), [this] { slice_->dropLastPoint(); });
  makeAction("cancel", tr("Ca&ncel Stroke"), QKeySequence(Qt::Key_Escape), [this] {
    if (!slice_->cancelStroke()) proposals_->discard();  // no stroke to cancel: drop the proposed runs
  });
  makeAction("delete", tr("&Delete Contour"), QKeySequence(QKeySequence::Delete), [this] {
    if (model_.selected()) model_.removeContour(model_.selected());
  });
  makeAction("undo", tr("&Undo"), QKeySequence::Undo, [this] { model_.undo(); })->setEnabled(false);
  QAction* redo = makeAction("redo", tr("&Redo"), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), [this] { model_.redo(); });
  redo->setShortcuts({QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), QKeySequence(Qt::CTRL | Qt::Key_Y)});
  redo->setEnabled(false);
}

void MainWindow::buildMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  file->addAction(action("openImage"));
  file->addAction(action("openSession"));
  recent_menu_ = file->addMenu(tr("Open &Recent"));
  file->addAction(action("openDefault"));
  file->addSeparator();
  file->addAction(action("save"));
  file->addAction(action("saveAs"));
  file->addSeparator();
  file->addAction(action("quit"));
  rebuildRecentMenu();

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  for (const char* n : {"undo", "redo"}) edit->addAction(action(n));
  edit->addSeparator();
  for (const char* n : {"finish", "close", "dropLast", "cancel"}) edit->addAction(action(n));
  edit->addSeparator();
  edit->addAction(action("delete"));

  QMenu* draw = menuBar()->addMenu(tr("&Draw"));
  draw->setObjectName("drawMenu");
  draw->addAction(action("draw"));
  draw->addAction(action("snapping"));
  draw->addSeparator();
  for (const char* n : {"finish", "close", "dropLast", "cancel"}) draw->addAction(action(n));

  QMenu* view = menuBar()->addMenu(tr("&View"));
  for (const char* n : {"navigate", "draw", "windowLevel"}) view->addAction(action(n));
  view->addSeparator();
  for (const char* n : {"axial", "sagittal", "coronal", "reset"}) view->addAction(action(n));
  view->addAction(action("nextPlane"));
  view->addAction(action("propose"));
  view->addSeparator();
  for (const char* n : {"autoWL", "resetWL"}) view->addAction(action(n));
  QMenu* speckle = view->addMenu(tr("&Speckle Reduction"));
  speckle->setObjectName("speckleMenu");
  for (const char* n : {"speckleOff", "speckleMedian", "speckleCurvatureFlow", "speckleAnisotropicDiffusion"})
    speckle->addAction(action(n));
  speckle->addSeparator();
  speckle->addAction(action("speckleNext"));

  QToolBar* tools = addToolBar(tr("Tools"));
  tools->setObjectName("toolsBar");
  tools->setMovable(false);
  for (const char* n : {"navigate", "draw", "windowLevel"}) tools->addAction(action(n));
  tools->addAction(action("snapping"));
  tools->addSeparator();
  for (const char* n : {"axial", "sagittal", "coronal", "reset"}) tools->addAction(action(n));
  tools->addAction(action("nextPlane"));
  tools->addAction(action("propose"));
  tools->addSeparator();
  tools->addAction(action("autoWL"));
  tools->addSeparator();
  for (const char* n : {"finish", "close", "undo"}) tools->addAction(action(n));
}

void MainWindow::buildStatusBar() {
  pos_label_ = new QLabel(" ", this);
  pos_label_->setMinimumWidth(230);
  value_label_ = new QLabel(" ", this);
  value_label_->setMinimumWidth(110);
  plane_label_ = new QLabel(" ", this);
  progress_ = new QProgressBar(this);
  progress_->setRange(0, 1000);
  progress_->setMaximumWidth(220);
  progress_->hide();
  cancel_button_ = new QToolButton(this);
  cancel_button_->setText(tr("Cancel"));
  cancel_button_->hide();
  connect(cancel_button_, &QToolButton::clicked, this, [this] {
    if (cancel_flag_) cancel_flag_->store(true);
  });
  statusBar()->addPermanentWidget(progress_);
  statusBar()->addPermanentWidget(cancel_button_);
  statusBar()->addPermanentWidget(pos_label_);
  statusBar()->addPermanentWidget(value_label_);
  statusBar()->addPermanentWidget(plane_label_);
}

QString MainWindow::statusPosition() const { return pos_label_->text() + " " + value_label_->text(); }
QString MainWindow::statusPlane() const { return plane_label_->text(); }

// ---- loading ------------------------------------------------------------------

void MainWindow::startLoad(const QString& what, std::function<LoadedImage(const io::Progress&)> work,
                           std::function<void(LoadedImage&)> apply) {
  if (loading_) {
    showError(tr("%1: another file is still loading").arg(what));
    return;
  }
  loading_ = true;
  pending_apply_ = std::move(apply);
  cancel_flag_ = std::make_shared<std::atomic<bool>>(false);
  progress_->setValue(0);
  progress_->setFormat(QFileInfo(what).fileName() + " %p%");
  progress_->show();
  cancel_button_->show();
  for (const char* n : {"openImage", "openSession", "openDefault"}) action(n)->setEnabled(false);
  recent_menu_->setEnabled(false);
  statusBar()->showMessage(tr("Loading %1 ...").arg(what));
  QPointer<QProgressBar> bar = progress_;
  auto flag = cancel_flag_;
  io::Progress progress = [bar, flag](double f) {
    QMetaObject::invokeMethod(
        qApp, [bar, f] { if (bar) bar->setValue(static_cast<int>(f * 1000)); }, Qt::QueuedConnection);
    return !flag->load();
  };
  watcher_->setFuture(QtConcurrent::run([work = std::move(work), progress] { return work(progress); }));
}

void MainWindow::setVolume(std::shared_ptr<const Volume> v, const std::optional<Display>& display) {
  const WindowLevel wl = opening_window_level(*v, display);
  doc_.set_initial_window_level(wl);
  coord_.setVolume(std::move(v));
  coord_.setWindowLevel(wl);
  slice_->fitToVolume();
  volume_->resetCamera();
}

void MainWindow::openImage(const QString& path) {
  const std::string p = path.toStdString();
  startLoad(path, [p](const io::Progress& pr) { return load_image(p, pr); },
            [this, path](LoadedImage& r) {
              Session s;
              applyDisplaySpeckle(std::nullopt);  // a new session: off
              model_.reset(s);
              setVolume(r.volume, std::nullopt);
              doc_.image_opened(r);
              addRecent(QFileInfo(path).absoluteFilePath());
              updateTitle();
              statusBar()->showMessage(tr("Opened %1").arg(path), 4000);
            });
}

void MainWindow::openSession(const QString& path, const QString& image_override) {
  SessionToOpen open;
  try {
    open = read_session_to_open(path.toStdString(), image_override.toStdString());
  } catch (const std::exception& e) {
    showError(QString::fromUtf8(e.what()));
    emit loaded(false);
    return;
  }
  auto finish = [this](const SessionToOpen& o, const std::string& image, const std::string& sha) {
    if (const std::optional<Display>& display = o.session.display) {
      const WindowLevel wl{display->window, display->level};
      doc_.set_initial_window_level(wl);
      coord_.setWindowLevel(wl);
    }
    applyDisplaySpeckle(o.session.display);
    model_.reset(o.session);
    doc_.session_opened(o.path, image, sha);
    addRecent(sessionPath());
    updateTitle();
    statusBar()->showMessage(tr("Opened %1").arg(sessionPath()), 4000);
  };
  if (open.image.empty()) {  // contours only: keep the current image
    finish(open, doc_.image_path(), doc_.image_sha256());
    emit loaded(true);
    return;
  }
  const std::string image = open.image;
  startLoad(QString::fromStdString(image), [image](const io::Progress& pr) { return load_image(image, pr); },
            [this, open, finish](LoadedImage& r) {
              if (const std::string warning = checksum_warning(open, r); !warning.empty())
                showWarning(QString::fromStdString(warning));
              setVolume(r.volume, open.session.display);
              finish(open, r.path, r.sha256);
            });
}

void MainWindow::openDefault() {
  const QString def = QString::fromStdString(default_session_path());
  if (QFileInfo::exists(def)) {
    openSession(def);
    return;
  }
  startLoad(tr("built-in phantom"), [](const io::Progress& pr) { return make_builtin_phantom(pr); },
            [this](LoadedImage& r) {
              setVolume(r.volume, r.session ? r.session->display : std::nullopt);
              applyDisplaySpeckle(r.session ? r.session->display : std::nullopt);
              model_.reset(r.session.value_or(Session{}));
              doc_.builtin_opened();
              updateTitle();
            });
}

bool MainWindow::saveSession(const QString& path) {
  const std::string p = QFileInfo(path).absoluteFilePath().toStdString();
  const std::string speckle = speckle_filter_name(coord_.speckle());
  if (const std::string error = doc_.save(model_.session(), p, coord_.windowLevel(), speckle); !error.empty()) {
    showError(QString::fromStdString(error));  // the file on disk is as it was (written atomically)
    return false;
  }
  model_.setDirty(false);
  addRecent(sessionPath());
  updateTitle();
  statusBar()->showMessage(tr("Saved %1").arg(sessionPath()), 4000);
  return true;
}

// ---- messages, recent files, title ---------------------------------------------

void MainWindow::showError(const QString& text) {
  last_error_ = text;
  if (batch_) {
    std::fprintf(stderr, "error: %s\n", text.toLocal8Bit().constData());
    return;
  }
  auto* box = new QMessageBox(QMessageBox::Critical, tr("trusmesh studio"), text, QMessageBox::Ok, this);
  box->setObjectName("errorDialog");
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->open();  // not exec(): the window stays live and keeps what the user had
}

void MainWindow::showWarning(const QString& text) {
  last_error_ = text;
  if (batch_) {
    std::fprintf(stderr, "warning: %s\n", text.toLocal8Bit().constData());
    return;
  }
  auto* box = new QMessageBox(QMessageBox::Warning, tr("trusmesh studio"), text, QMessageBox::Ok, this);
  box->setObjectName("warningDialog");
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->open();
}

bool MainWindow::maybeDiscard() {
  if (!confirm_discard_ || !model_.dirty() || batch_) return true;
  const auto b = QMessageBox::question(this, tr("trusmesh studio"), tr("The session has unsaved changes. Save them first?"),
                                       QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
  if (b == QMessageBox::Cancel) return false;
  if (b == QMessageBox::Save) {
    action("save")->trigger();
    return !model_.dirty();
  }
  return true;
}

void MainWindow::closeEvent(QCloseEvent* e) {
  if (maybeDiscard())
    e->accept();
  else
    e->ignore();
}

void MainWindow::addRecent(const QString& path) {
  QSettings settings;
  QStringList list = settings.value(kRecentKey).toStringList();
  list.removeAll(path);
  list.prepend(path);
  while (list.size() > kMaxRecent) list.removeLast();
  settings.setValue(kRecentKey, list);
  rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
  recent_menu_->clear();
  const QStringList list = QSettings().value(kRecentKey).toStringList();
  for (const QString& p : list) {
    QAction* a = recent_menu_->addAction(QFileInfo(p).fileName() + "  —  " + QFileInfo(p).absolutePath());
    connect(a, &QAction::triggered, this, [this, p] {
      if (!maybeDiscard()) return;
      if (is_session_file(p.toStdString()))
        openSession(p);
      else
        openImage(p);
    });
  }
  recent_menu_->setEnabled(!list.isEmpty() && !loading_);
}

void MainWindow::updateTitle() {
  setWindowTitle(tr("trusmesh studio — %1[*]").arg(QString::fromStdString(doc_.title_name())));
  setWindowModified(model_.dirty());
}

void MainWindow::updateStrokeActions() {
  const DrawingTool& d = slice_->drawingTool();
  const bool drawing = coord_.tool() == StudioTool::Draw;
  const bool proposed = proposals_ && proposals_->pending();  // Enter accepts them, Esc discards them
  action("finish")->setEnabled((drawing && d.can_finish()) || proposed);
  action("close")->setEnabled(drawing && d.can_close());
  action("dropLast")->setEnabled(drawing && d.can_drop_last());
  action("cancel")->setEnabled(d.can_cancel() || proposed || (proposals_ && proposals_->busy()));
}

void MainWindow::updatePlaneStatus() {
  const auto& v = coord_.volume();
  const SlicePlane& p = coord_.plane();
  if (!v) {
    plane_label_->setText(tr("no image"));
    return;
  }
  plane_label_->setText(QString::fromStdString(describe_plane(&v->grid, p.plane())) +
                        QString::asprintf("  rot %.1f°", p.in_plane_rotation() * 180.0 / M_PI));
}

// ---- view actions -----------------------------------------------------------

void MainWindow::snap(Orientation o) {
  const auto& v = coord_.volume();
  if (!v) return;
  coord_.setPlane(image_plane(v->grid, o, coord_.plane().origin()));
  slice_->centerOn(Eigen::Vector2d::Zero());
}

void MainWindow::resetView() {
  const auto& v = coord_.volume();
  if (!v) return;
  coord_.setPlane(default_plane(v->grid));
  slice_->fitToVolume();
  volume_->resetCamera();
}

void MainWindow::selectionMoved(int id) {
  const int i = find_contour(model_.session(), id);
  if (i < 0) return;
  const Contour& c = model_.session().contours[static_cast<std::size_t>(i)];
  try {
    coord_.setPlane(plane_for_contour(c, coord_.plane()));
    slice_->centerOn(Eigen::Vector2d::Zero());
  } catch (const std::exception& e) {
    statusBar()->showMessage(QString::fromUtf8(e.what()), 4000);
  }
}

void MainWindow::setSpeckle(SpeckleFilter f) {
  if (f == coord_.speckle()) return;
  coord_.setSpeckle(f);
  model_.setDirty(true);  // saved with the session's display settings
  statusBar()->showMessage(f == SpeckleFilter::off
                               ? tr("Speckle reduction off")
                               : tr("Speckle reduction: %1 (a quick 3x3 median while the plane moves)")
                                     .arg(QString::fromLatin1(speckle_filter_name(f))),
                           4000);
}

void MainWindow::applyDisplaySpeckle(const std::optional<Display>& display) {
  SpeckleFilter f = SpeckleFilter::off;
  if (display && display->speckle) {
    try {
      f = parse_speckle_filter(*display->speckle);
    } catch (const std::exception&) {
      f = SpeckleFilter::off;  // the reader has checked it already
    }
  }
  coord_.setSpeckle(f);
}

QImage MainWindow::grabWindow() {
  slice_->renderNow();
  volume_->renderNow();
  QApplication::processEvents();
  QImage image = grab().toImage();
  // QWidget::grab() may leave GL widgets blank on some platforms: paint their
  // framebuffers over the grab to be sure.
  QPainter painter(&image);
  for (QOpenGLWidget* w : {static_cast<QOpenGLWidget*>(slice_), static_cast<QOpenGLWidget*>(volume_)}) {
    const QImage fb = w->grabFramebuffer();
    const QPoint at = w->mapTo(this, QPoint(0, 0));
    painter.drawImage(QRect(at * image.devicePixelRatio(), fb.size()), fb);
  }
  painter.end();
  return image;
}

std::optional<vspring::QuadMesh> MainWindow::fittedMesh() const { return live_fit_->fittedMesh(); }

}  // namespace trusmesh::studio

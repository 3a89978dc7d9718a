#include "app/studio/export_actions.h"

#include "app/studio/fit/live_fit.h"
#include "app/studio/main_window.h"
#include "io/atomic_file.h"
#include "io/markups_json.h"

#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QCoreApplication>
#include <QDialog>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QImage>
#include <QLabel>
#include <QLineEdit>
#include <QMenu>
#include <QMessageBox>
#include <QProgressDialog>
#include <QPushButton>
#include <QSpinBox>
#include <QStatusBar>
#include <QtConcurrent/QtConcurrent>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace trusmesh::studio {

// ---- the dialog of the mesh export -----------------------------------------------------

namespace {

const char* kMeshFilters =
    "STL, binary (*.stl);;Wavefront OBJ (*.obj);;Stanford PLY (*.ply);;VTK PolyData (*.vtp);;All files (*)";

class MeshExportDialog : public QDialog {
 public:
  MeshExportDialog(QWidget* parent, const QString& start, const vspring::FitOptions& fit) : QDialog(parent) {
    setObjectName("meshExportDialog");
    setWindowTitle(tr("Export mesh"));
    auto* form = new QFormLayout(this);
    path_ = new QLineEdit(start, this);
    path_->setObjectName("path");
    path_->setMinimumWidth(380);
    auto* browse = new QPushButton(tr("Browse..."), this);
    auto* row = new QHBoxLayout;
    row->addWidget(path_);
    row->addWidget(browse);
    form->addRow(tr("File (.stl .obj .ply .vtp):"), row);
    levels_ = new QSpinBox(this);
    levels_->setObjectName("levels");
    levels_->setRange(0, 3);
    levels_->setValue(std::clamp(fit.levels, 0, 3));
    form->addRow(tr("Refinement levels:"), levels_);
    auto* quads = new QLabel(this);
    form->addRow(QString(), quads);
    auto update_quads = [quads, n = fit.resolution](int l) {
      quads->setText(tr("%1 quads (template %2 per face edge, %3 Catmull–Clark levels)")
                         .arg(6L * n * n * (1L << (2 * l)))
                         .arg(n)
                         .arg(l));
    };
    update_quads(levels_->value());
    connect(levels_, QOverload<int>::of(&QSpinBox::valueChanged), this, update_quads);
    space_ = new QComboBox(this);
    space_->setObjectName("space");
    space_->addItem(tr("LPS (DICOM, ITK; what 3D Slicer assumes for files)"));
    space_->addItem(tr("RAS (3D Slicer's own frame)"));
    form->addRow(tr("Coordinates (world mm):"), space_);
    auto* note = new QLabel(tr("The coordinate system is stated in the file (SPACE=LPS / SPACE=RAS) the way 3D Slicer reads "
                               "it. The surface is checked first: it is written only if it is watertight and free of "
                               "self-intersections."),
                            this);
    note->setWordWrap(true);
    form->addRow(note);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Save | QDialogButtonBox::Cancel, this);
    form->addRow(buttons);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    connect(browse, &QPushButton::clicked, this, [this] {
      const QString p = QFileDialog::getSaveFileName(this, tr("Export mesh"), path_->text(), tr(kMeshFilters));
      if (!p.isEmpty()) path_->setText(p);
    });
  }
  QString path() const { return path_->text().trimmed(); }
  MeshExportOptions options() const {
    MeshExportOptions o;
    o.levels = levels_->value();
    o.space = space_->currentIndex() == 1 ? io::Space::RAS : io::Space::LPS;
    return o;
  }

 private:
  QLineEdit* path_;
  QSpinBox* levels_;
  QComboBox* space_;
};

}  // namespace

// ---- the actions --------------------------------------------------------------------

ExportActions::ExportActions(MainWindow* window) : QObject(window), window_(window) {
  setObjectName("exportActions");
  watcher_ = new QFutureWatcher<ExportJobResult>(this);
  connect(watcher_, &QFutureWatcher<ExportJobResult>::finished, this, &ExportActions::jobDone);

  QAction* mesh = make("exportMesh", tr("&Export Mesh..."), [this] { chooseMesh(); });
  mesh->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_E));
  QAction* label = make("exportLabelMap", tr("Export &Label Map..."), [this] { chooseLabelMap(); });
  QAction* shot2 = make("screenshot2D", tr("Save Screenshot of the &2D View..."), [this] { chooseScreenshot(View::Slice2D); });
  QAction* shot3 = make("screenshot3D", tr("Save Screenshot of the &3D View..."), [this] { chooseScreenshot(View::Volume3D); });
  QAction* imp = make("importMarkups", tr("&Import Markups (3D Slicer)..."), [this] { chooseImportMarkups(); });
  QAction* exp = make("exportMarkups", tr("Export &Markups (3D Slicer)..."), [this] { chooseExportMarkups(); });

  // Into the File menu, before Quit (the menu is the one that holds "quit").
  QAction* quit = window_->action("quit");
  QMenu* file = nullptr;
  if (quit)
    for (QWidget* w : quit->associatedWidgets())
      if ((file = qobject_cast<QMenu*>(w))) break;
  if (file) {
    file->insertAction(quit, imp);
    file->insertAction(quit, exp);
    file->insertSeparator(quit);
    file->insertAction(quit, mesh);
    file->insertAction(quit, label);
    file->insertSeparator(quit);
    file->insertAction(quit, shot2);
    file->insertAction(quit, shot3);
    file->insertSeparator(quit);
  }
}

ExportActions::~ExportActions() {
  if (cancel_) cancel_->store(true);
  watcher_->disconnect(this);
  watcher_->waitForFinished();
}

QAction* ExportActions::make(const char* name, const QString& text, std::function<void()> fn) {
  auto* a = new QAction(text, this);
  a->setObjectName(name);
  a->setShortcutContext(Qt::WindowShortcut);
  connect(a, &QAction::triggered, this, [fn = std::move(fn)] { fn(); });
  window_->addAction(a);
  return a;
}

void ExportActions::fail(const QString& text) {
  last_message_ = text;
  if (window_->batchMode()) {
    std::fprintf(stderr, "error: %s\n", text.toLocal8Bit().constData());
    return;
  }
  auto* box = new QMessageBox(QMessageBox::Warning, tr("trusmesh studio"), text, QMessageBox::Ok, window_);
  box->setObjectName("exportError");
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->open();  // not exec(): the window stays as it was
}

void ExportActions::report(const QString& text) {
  last_message_ = text;
  window_->statusBar()->showMessage(text, 6000);
}

// ---- jobs in the worker thread --------------------------------------------------------

bool ExportActions::start(const QString& what, std::function<ExportJobResult(const JobProgress&)> job) {
  if (busy_) {
    fail(tr("%1: another export is still running").arg(what));
    return false;
  }
  busy_ = true;
  job_what_ = what;
  cancel_ = std::make_shared<std::atomic<bool>>(false);
  auto flag = cancel_;
  if (!window_->batchMode()) {
    progress_ = new QProgressDialog(tr("Fitting the surface for %1 ...").arg(QFileInfo(what).fileName()), tr("Cancel"), 0,
                                    1000, window_);
    progress_->setObjectName("exportProgress");
    progress_->setWindowModality(Qt::WindowModal);
    progress_->setMinimumDuration(400);
    progress_->setAutoClose(false);
    progress_->setAutoReset(false);
    progress_->setValue(0);
    connect(progress_, &QProgressDialog::canceled, this, [flag] { flag->store(true); });
  }
  QPointer<QProgressDialog> bar = progress_;
  JobProgress progress = [bar, flag](double f) {
    QMetaObject::invokeMethod(
        qApp, [bar, f] { if (bar) bar->setValue(static_cast<int>(f * 1000)); }, Qt::QueuedConnection);
    return !flag->load();
  };
  watcher_->setFuture(QtConcurrent::run([job = std::move(job), progress] { return job(progress); }));
  return true;
}

void ExportActions::jobDone() {
  const ExportJobResult r = watcher_->result();
  busy_ = false;
  if (progress_) {
    progress_->hide();
    progress_->deleteLater();
  }
  const QString message = QString::fromStdString(r.message);
  if (r.ok)
    report(message);
  else if (r.cancelled)
    report(message);
  else
    fail(message);
  emit finished(r.ok, message);
}

namespace {
/// The live fit's final surface if it is the fit the export would make
/// (reusable_surface): then the export need not fit again.
std::optional<vspring::QuadMesh> live_surface(MainWindow* w, const Session& session, int levels) {
  if (!w->liveFit()) return std::nullopt;
  const auto o = w->liveFit()->fittedOutcome();
  if (!o || !o->ok()) return std::nullopt;
  return reusable_surface(session, levels, FittedSurface{o->contours, o->options, o->uncertainty_mm, o->fit.mesh});
}
}  // namespace

bool ExportActions::exportMesh(const QString& path, const MeshExportOptions& chosen) {
  const std::string p = QFileInfo(path).absoluteFilePath().toStdString();
  MeshExportOptions options = chosen;
  if (options.version.empty()) options.version = QCoreApplication::applicationVersion().toStdString();
  try {
    check_mesh_target(p, options);  // what can be said before fitting
  } catch (const std::exception& e) {
    fail(QString::fromUtf8(e.what()));
    return false;
  }
  const Session session = window_->sessionModel()->session();
  const std::optional<vspring::QuadMesh> live = live_surface(window_, session, options.levels);
  return start(QString::fromStdString(p), [session, options, p, live](const JobProgress& progress) {
    return export_mesh_job(session, options, p, progress, live);
  });
}

bool ExportActions::exportLabelMap(const QString& path) {
  const std::string p = QFileInfo(path).absoluteFilePath().toStdString();
  const auto& volume = window_->coordinator()->volume();
  if (!volume) {
    fail(tr("%1: no image is loaded: the label map is made on the image's grid").arg(QString::fromStdString(p)));
    return false;
  }
  try {
    check_label_target(p);
  } catch (const std::exception& e) {
    fail(QString::fromUtf8(e.what()));
    return false;
  }
  const Session session = window_->sessionModel()->session();
  const VoxelGrid grid = volume->grid;
  const std::optional<vspring::QuadMesh> live = live_surface(window_, session, session.fit.levels);
  return start(QString::fromStdString(p), [session, grid, p, live](const JobProgress& progress) {
    return export_label_job(session, grid, p, progress, live);
  });
}

// ---- synchronous actions ------------------------------------------------------------

bool ExportActions::saveScreenshot(View view, const QString& path) {
  const std::string p = QFileInfo(path).absoluteFilePath().toStdString();
  QImage image;
  if (view == View::Slice2D) {
    window_->sliceView()->renderNow();
    image = window_->sliceView()->grabFramebuffer();
  } else {
    window_->volumeView()->renderNow();
    image = window_->volumeView()->grabFramebuffer();
  }
  try {
    if (image.isNull()) throw io::FileError(p, "the view could not be grabbed");
    io::write_atomically(p, [&](const std::string& temp) {
      if (!image.save(QString::fromStdString(temp), "PNG")) throw io::FileError(p, "cannot write the PNG");
    });
  } catch (const std::exception& e) {
    fail(QString::fromUtf8(e.what()));
    return false;
  }
  report(tr("Saved %1 (%2 x %3)").arg(QString::fromStdString(p)).arg(image.width()).arg(image.height()));
  return true;
}

bool ExportActions::importMarkups(const QString& path) {
  Session in;
  try {
    in = io::read_markups(path.toStdString());
    if (in.contours.empty()) throw io::FileError(path.toStdString(), "no curves with defined points to import");
  } catch (const std::exception& e) {
    fail(QString::fromUtf8(e.what()));
    return false;
  }
  const std::vector<int> ids = window_->sessionModel()->addContours(std::move(in.contours));
  report(tr("Imported %1 contour(s) from %2").arg(ids.size()).arg(path));
  return true;
}

bool ExportActions::exportMarkups(const QString& path, io::Space space) {
  const std::string p = QFileInfo(path).absoluteFilePath().toStdString();
  const Session& s = window_->sessionModel()->session();
  try {
    if (s.contours.empty()) throw io::FileError(p, "the session has no contours to export");
    io::write_markups(p, s, space);
  } catch (const std::exception& e) {
    QString text = QString::fromUtf8(e.what());
    if (!text.startsWith(QString::fromStdString(p))) text = QString::fromStdString(p) + ": " + text;
    fail(text);
    return false;
  }
  report(tr("Exported %1 contour(s) to %2 (%3)").arg(s.contours.size()).arg(QString::fromStdString(p)).arg(io::space_name(space)));
  return true;
}

// ---- the dialogs of the menu actions ----------------------------------------------------

namespace {
QString start_folder(MainWindow* w) { return QString::fromStdString(w->document().start_folder()); }
QString with_suffix(QString p, const QString& suffix) {
  if (!p.isEmpty() && QFileInfo(p).suffix().isEmpty()) p += suffix;
  return p;
}
}  // namespace

void ExportActions::chooseMesh() {
  const QString folder = start_folder(window_);
  MeshExportDialog dialog(window_, folder.isEmpty() ? QString("surface.stl") : folder + "/surface.stl",
                          window_->sessionModel()->session().fit);
  if (dialog.exec() != QDialog::Accepted || dialog.path().isEmpty()) return;
  exportMesh(with_suffix(dialog.path(), ".stl"), dialog.options());
}

void ExportActions::chooseLabelMap() {
  const QString folder = start_folder(window_);
  QString filter;
  QString p = QFileDialog::getSaveFileName(window_, tr("Export label map (on the image's grid)"),
                                           folder.isEmpty() ? QString("label.nrrd") : folder + "/label.nrrd",
                                           tr("NRRD (*.nrrd);;NIfTI (*.nii.gz *.nii)"), &filter);
  if (p.isEmpty()) return;
  exportLabelMap(with_suffix(p, filter.startsWith("NIfTI") ? ".nii.gz" : ".nrrd"));
}

void ExportActions::chooseScreenshot(View view) {
  const QString folder = start_folder(window_);
  const QString name = view == View::Slice2D ? "slice.png" : "view3d.png";
  const QString p = QFileDialog::getSaveFileName(window_, tr("Save screenshot"), folder.isEmpty() ? name : folder + "/" + name,
                                                 tr("PNG images (*.png)"));
  if (!p.isEmpty()) saveScreenshot(view, with_suffix(p, ".png"));
}

void ExportActions::chooseImportMarkups() {
  const QString p = QFileDialog::getOpenFileName(window_, tr("Import 3D Slicer markups curves"), start_folder(window_),
                                                 tr("3D Slicer markups (*.mrk.json);;JSON (*.json);;All files (*)"));
  if (!p.isEmpty()) importMarkups(p);
}

void ExportActions::chooseExportMarkups() {
  const QString folder = start_folder(window_);
  const QString lps = tr("3D Slicer markups, LPS coordinates (*.mrk.json)");
  const QString ras = tr("3D Slicer markups, RAS coordinates (*.mrk.json)");
  QString filter = lps;
  QString p = QFileDialog::getSaveFileName(window_, tr("Export contours as 3D Slicer markups curves"),
                                           folder.isEmpty() ? QString("contours.mrk.json") : folder + "/contours.mrk.json",
                                           lps + ";;" + ras, &filter);
  if (p.isEmpty()) return;
  if (!p.endsWith(".json", Qt::CaseInsensitive)) p += ".mrk.json";
  exportMarkups(p, filter == ras ? io::Space::RAS : io::Space::LPS);
}

}  // namespace trusmesh::studio

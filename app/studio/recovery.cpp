#include "app/studio/recovery.h"

#include "app/studio/model/document.h"
#include "app/studio/main_window.h"
#include "core/assist/speckle_filter.h"
#include "io/atomic_file.h"
#include "io/session_json.h"

#include <QCoreApplication>
#include <QDateTime>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonDocument>
#include <QJsonObject>
#include <QMessageBox>
#include <QPushButton>
#include <QRegularExpression>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTimer>

#include <cerrno>
#include <csignal>
#include <cstdio>

#include <signal.h>
#include <sys/types.h>

namespace trusmesh::studio {

namespace {

const char* kRecoveryField = "recovery";  // the top-level field of a recovery copy

QString canonical(const QString& path) {
  const QFileInfo f(path);
  const QString c = f.canonicalFilePath();
  return c.isEmpty() ? QDir::cleanPath(f.absoluteFilePath()) : c;
}

/// The contours and fit settings only: what a restore brings back.
std::string content_of(const Session& s) {
  Session c;
  c.contours = s.contours;
  c.fit = s.fit;
  c.has_fit = s.has_fit;
  c.fit_extra = s.fit_extra;
  try {
    return io::serialize_session(c);
  } catch (const std::exception&) {
    return {};
  }
}

}  // namespace

QString default_recovery_folder() {
  return QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/recovery";
}

QString recovery_key(const QString& session_path, const QString& image_path) {
  if (!session_path.isEmpty()) return "session:" + canonical(session_path);
  if (!image_path.isEmpty()) return "image:" + canonical(image_path);
  return "builtin";
}

QString recovery_file(const QString& folder, const QString& key) {
  QString name = "phantom";
  if (key.startsWith("session:") || key.startsWith("image:")) {
    name = QFileInfo(key.mid(key.indexOf(':') + 1)).fileName();
    for (const char* ext : {".json", ".nii.gz", ".mha", ".mhd", ".nrrd", ".nhdr", ".nii"})
      if (name.endsWith(ext, Qt::CaseInsensitive)) {
        name.chop(static_cast<int>(qstrlen(ext)));
        break;
      }
    name.replace(QRegularExpression("[^A-Za-z0-9_.-]"), "_");
    if (name.isEmpty()) name = "session";
  }
  const QString hash = QString::fromStdString(io::sha256_hex(key.toStdString())).left(12);
  return QDir(folder).filePath(name + "-" + hash + ".recovery.json");
}

bool recovery_writer_alive(qint64 pid) {
  if (pid <= 0) return false;
  if (pid == QCoreApplication::applicationPid()) return true;
  if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno != EPERM) return false;
  // Running: is it a studio (not a recycled PID)? Compare program names where /proc tells.
  const QString exe = QFileInfo(QString("/proc/%1/exe").arg(pid)).symLinkTarget();
  if (exe.isEmpty()) return QFileInfo::exists(QString("/proc/%1").arg(pid)) ? false : true;
  return QFileInfo(exe).fileName() == QFileInfo(QCoreApplication::applicationFilePath()).fileName();
}

Recovery::Recovery(MainWindow* window) : QObject(window), window_(window), folder_(default_recovery_folder()) {
  setObjectName("recovery");
  timer_ = new QTimer(this);
  timer_->setSingleShot(true);
  timer_->setInterval(0);  // right after the change, once per burst of signals
  connect(timer_, &QTimer::timeout, this, &Recovery::sync);
  SessionModel* model = window_->sessionModel();
  connect(model, &SessionModel::contoursChanged, this, &Recovery::schedule);
  connect(model, &SessionModel::dirtyChanged, this, &Recovery::schedule);
  connect(window_, &MainWindow::loaded, this, [this](bool ok) {
    if (ok && !window_->isLoading()) checkForRecovery();
  });
}

Recovery::~Recovery() {
  // Runs after the window's members are gone: touch nothing but our own state.
  if (!written_.isEmpty()) QFile::remove(written_);
}

QString Recovery::currentFile() const {
  return recovery_file(folder_, recovery_key(window_->sessionPath(), window_->imagePath()));
}

void Recovery::schedule() {
  if (!timer_->isActive()) timer_->start();
}

void Recovery::removeWritten() {
  if (written_.isEmpty()) return;
  QFile::remove(written_);
  written_.clear();
}

void Recovery::sync() {
  if (window_->batchMode() || pending_) return;
  SessionModel* model = window_->sessionModel();
  if (!model->dirty()) {  // saved, or a document opened in its place: nothing unsaved to keep
    removeWritten();
    return;
  }
  const QString file = currentFile();
  if (!written_.isEmpty() && written_ != file) removeWritten();  // the document was renamed (Save As)
  try {
    QDir().mkpath(folder_);
    Session s = session_for_saving(model->session(), file.toStdString(), window_->imagePath().toStdString(),
                                   window_->imageSha256().toStdString(), window_->coordinator()->windowLevel(),
                                   std::string(speckle_filter_name(window_->coordinator()->speckle())));
    QJsonObject meta;
    meta["key"] = recovery_key(window_->sessionPath(), window_->imagePath());
    meta["session"] = window_->sessionPath();
    meta["image"] = window_->imagePath().isEmpty() ? QString() : canonical(window_->imagePath());
    meta["pid"] = QCoreApplication::applicationPid();
    meta["written"] = QDateTime::currentDateTime().toString(Qt::ISODate);
    meta["trusmesh_version"] = QCoreApplication::applicationVersion();
    s.extra[kRecoveryField] = QJsonDocument(meta).toJson(QJsonDocument::Compact).toStdString();
    io::write_session(file.toStdString(), s);  // atomic: a kill mid-write leaves the previous copy
    written_ = file;
    failed_ = false;
    emit written(file);
  } catch (const std::exception& e) {
    if (!failed_) {  // once per run of failures, not at every stroke
      const QString text = tr("Cannot write the recovery copy: %1").arg(QString::fromUtf8(e.what()));
      std::fprintf(stderr, "warning: %s\n", text.toLocal8Bit().constData());
      window_->statusBar()->showMessage(text, 8000);
    }
    failed_ = true;
  }
}

void Recovery::checkForRecovery() {
  if (window_->batchMode() || pending_) return;
  const QString file = currentFile();
  if (file == written_ || !QFileInfo::exists(file)) return;
  Session s;
  QJsonObject meta;
  try {
    s = io::read_session(file.toStdString());
    const auto it = s.extra.find(kRecoveryField);
    if (it != s.extra.end()) meta = QJsonDocument::fromJson(QByteArray::fromStdString(it->second)).object();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "warning: ignoring an unreadable recovery copy: %s\n", e.what());
    return;  // left where it is, for a person to look at
  }
  if (recovery_writer_alive(static_cast<qint64>(meta.value("pid").toDouble()))) return;  // another studio's live copy
  s.extra.erase(kRecoveryField);
  if (content_of(s) == content_of(window_->sessionModel()->session())) {  // nothing beyond what is open
    QFile::remove(file);
    return;
  }
  emit offered(file);
  if (answer_ == Answer::Restore) return restore(file, std::move(s));
  if (answer_ == Answer::Discard) return discard(file);

  pending_ = true;
  const QString when = QDateTime::fromString(meta.value("written").toString(), Qt::ISODate).toString("yyyy-MM-dd hh:mm:ss");
  auto* box = new QMessageBox(QMessageBox::Question, tr("trusmesh studio — recover unsaved changes"),
                              tr("The studio did not end normally while this session had unsaved changes. "
                                 "A recovery copy was kept: %1 contour(s), written %2.\n\n%3\n\nRestore it?")
                                  .arg(s.contours.size())
                                  .arg(when.isEmpty() ? tr("at an unknown time") : when)
                                  .arg(file),
                              QMessageBox::NoButton, window_);
  box->setObjectName("recoveryDialog");
  QPushButton* yes = box->addButton(tr("Restore"), QMessageBox::AcceptRole);
  yes->setObjectName("restore");
  QPushButton* no = box->addButton(tr("Discard"), QMessageBox::DestructiveRole);
  no->setObjectName("discard");
  box->setDefaultButton(yes);
  box->setAttribute(Qt::WA_DeleteOnClose);
  connect(box, &QMessageBox::buttonClicked, this, [this, yes, file, s](QAbstractButton* b) mutable {
    pending_ = false;
    if (b == yes)
      restore(file, std::move(s));
    else
      discard(file);
  });
  box->open();  // window-modal: nothing changes the session until the user decides
}

void Recovery::restore(const QString& path, Session s) {
  pending_ = false;
  SessionModel* model = window_->sessionModel();
  s.image = model->session().image;  // the document's own reference (the copy's is relative to its folder)
  s.extra = model->session().extra;
  if (s.display) {
    window_->coordinator()->setWindowLevel(WindowLevel{s.display->window, s.display->level});
    if (s.display->speckle) window_->coordinator()->setSpeckle(parse_speckle_filter(*s.display->speckle));  // checked on reading
  }
  s.display = model->session().display;
  const int n = static_cast<int>(s.contours.size());
  written_ = path;  // ours now: rewritten at the next change, removed at a save or a normal end
  model->reset(std::move(s));
  model->setDirty(true);  // restored, not saved
  sync();
  window_->statusBar()->showMessage(tr("Restored %1 contour(s) from the recovery copy; save to keep them").arg(n), 8000);
  emit restored(path, n);
}

void Recovery::discard(const QString& path) {
  pending_ = false;
  QString kept = path;
  kept.replace(".recovery.json", ".discarded.json");
  QFile::remove(kept);
  if (!QFile::rename(path, kept)) QFile::remove(path);
  emit discarded(path);
}

}  // namespace trusmesh::studio

// app/studio/recovery.h — nothing lost on a crash: after each change to the
// session the studio writes a recovery copy of it, atomically (temp + fsync +
// rename, io/atomic_file.h), in the user's data folder
// (QStandardPaths::AppDataLocation/recovery, e.g.
// ~/.local/share/trusmesh/trusmesh-studio/recovery). The copy is keyed to the
// document: the session file if there is one, else the image, else the
// built-in phantom. It is a valid trusmesh session (it names the image) with
// a "recovery" object (key, original session and image, writer's PID, time).
//
// A normal end (the window closed after the unsaved-changes question, or a
// save) removes the copy; a crash or a kill leaves it. When a document is
// opened and a copy for it exists whose writer is no longer running, the
// studio offers to restore it (a window-modal question: Restore / Discard);
// Discard keeps the last discarded copy as NAME.discarded.json.
#pragma once

#include "core/session/session.h"

#include <QObject>
#include <QString>

class QTimer;

namespace trusmesh::studio {

class MainWindow;

/// The recovery folder: QStandardPaths::AppDataLocation + "/recovery".
QString default_recovery_folder();

/// What identifies a document for recovery: "session:<canonical path>",
/// else "image:<canonical path>", else "builtin".
QString recovery_key(const QString& session_path, const QString& image_path);

/// The recovery file of `key` in `folder`: "<name>-<12 hex of SHA-256(key)>.recovery.json".
QString recovery_file(const QString& folder, const QString& key);

/// Whether process `pid` is running a program of the same name as this one
/// (a live studio still owning its recovery copy). This process counts as live.
bool recovery_writer_alive(qint64 pid);

class Recovery : public QObject {
  Q_OBJECT
 public:
  enum class Answer { Ask, Restore, Discard };

  explicit Recovery(MainWindow* window);
  /// A normal end: removes the copy this window wrote.
  ~Recovery() override;

  void setFolder(const QString& folder) { folder_ = folder; }
  QString folder() const { return folder_; }
  /// How to answer the restore offer: ask (a dialog), or restore / discard
  /// without asking (tests, `--recovery restore`).
  void setAnswer(Answer a) { answer_ = a; }
  Answer answer() const { return answer_; }

  /// The recovery file of the document shown now.
  QString currentFile() const;
  /// The copy this window wrote and still owns ("" if none).
  QString writtenFile() const { return written_; }
  /// A restore offer is waiting for the user (writing is held until then).
  bool offerPending() const { return pending_; }
  /// Writes (or removes) the copy now; normally done right after each change.
  void sync();

 signals:
  void written(const QString& path);
  void offered(const QString& path);
  void restored(const QString& path, int contours);
  void discarded(const QString& path);

 private:
  void schedule();
  void checkForRecovery();
  void restore(const QString& path, Session s);
  void discard(const QString& path);
  void removeWritten();

  MainWindow* window_;
  QString folder_;
  QString written_;
  Answer answer_ = Answer::Ask;
  bool pending_ = false;
  bool failed_ = false;
  QTimer* timer_;
};

}  // namespace trusmesh::studio

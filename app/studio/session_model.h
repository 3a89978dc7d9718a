// app/studio/session_model.h — the open session (plain trusmesh::Session) with
// what the studio adds around it: which contour is selected, which are hidden,
// undo/redo (core/session/history.h History<Session>) and the unsaved-changes flag. Views observe
// its signals.
#pragma once

#include "core/session/contour_list.h"
#include "core/session/history.h"
#include "core/session/session.h"

#include <QObject>

#include <optional>
#include <set>
#include <vector>

namespace trusmesh::studio {

class SessionModel : public QObject {
  Q_OBJECT
 public:
  explicit SessionModel(QObject* parent = nullptr) : QObject(parent) {}

  const Session& session() const { return session_; }
  /// A new document: replaces the session, clears selection, hidden set and
  /// history, marks it saved.
  void reset(Session session);
  /// Adds a contour (id 0 gets next_contour_id()); returns its id. Undoable.
  int addContour(Contour c);
  /// Adds several contours as one undoable change (an import); ids as in
  /// addContour, kept where free. Returns their ids (nothing for none).
  std::vector<int> addContours(std::vector<Contour> contours);
  /// Removes the contour with `id` (no-op if absent). Undoable.
  void removeContour(int id);
  /// Replaces the session's fit settings (its "fit" object, which `trusmesh
  /// fit` reads; the observer is never kept) and marks them as stored
  /// (has_fit). No-op if they equal the current ones. Undoable.
  void setFitOptions(const vspring::FitOptions& options);
  /// Sets the session's default contour uncertainty sigma (mm, >= 0; its
  /// top-level "uncertainty_mm"); nullopt: unset, the fit's hand-drawn
  /// default. No-op if unchanged. Undoable. Throws std::invalid_argument for
  /// a negative or non-finite value.
  void setUncertainty(std::optional<double> mm);
  /// Both of the above as one undoable change (the Fit panel's Defaults).
  void setFitSettings(const vspring::FitOptions& options, std::optional<double> uncertainty_mm);
  bool undo();
  bool redo();
  bool canUndo() const { return history_.can_undo(); }
  bool canRedo() const { return history_.can_redo(); }

  void setVisible(int id, bool visible);
  bool isVisible(int id) const { return hidden_.count(id) == 0; }
  const std::set<int>& hidden() const { return hidden_; }

  int selected() const { return selected_; }  ///< 0 = none
  /// Selects contour `id` alone (0: none).
  void select(int id);
  /// Selects several contours (e.g. the two of a fit conflict), `primary`
  /// the current one (selected(): the plane goes to it, Del deletes it); ids
  /// not in the session are ignored, primary 0 or absent: the first id.
  /// One selectionChanged(primary).
  void selectContours(const std::vector<int>& ids, int primary);
  /// Every selected contour, selected() among them; empty: none.
  const std::set<int>& selection() const { return selection_; }
  bool isSelected(int id) const { return selection_.count(id) != 0; }

  bool dirty() const { return dirty_; }
  void setDirty(bool d);

 signals:
  /// The session changed: contours, or fit settings (then fitSettingsChanged() too).
  void contoursChanged();
  /// The fit settings or the default uncertainty may have changed
  /// (setFitOptions, setUncertainty, undo, redo, reset).
  void fitSettingsChanged();
  /// reset() is replacing the whole session (emitted before contoursChanged()).
  void sessionReplaced();
  /// The selection changed; `id` is selected() (the primary one).
  void selectionChanged(int id);
  void dirtyChanged(bool dirty);

 private:
  void changed();
  void dropMissingFromSelection();  // after contours went (delete, undo, redo)
  Session session_;
  History<Session> history_;
  std::set<int> hidden_;
  int selected_ = 0;
  std::set<int> selection_;  // selected_ among them (when not 0)
  bool dirty_ = false;
};

}  // namespace trusmesh::studio

// core/session/history.h — undo/redo as a capped history of plain snapshots (the 3D
// Slicer vtkSegmentationHistory pattern): push() the state a document had
// before every change, undo() / redo() walk back and forth, and a new push()
// drops the redo states. The studio keeps one History<Session>
// (app/studio/session_model.h). No Qt.
#pragma once

#include <cstddef>
#include <deque>
#include <stdexcept>
#include <utility>

namespace trusmesh {

/// A capped undo history of snapshots of T (e.g. Session). It holds the
/// states before the current one (the undo list) and the states undone from
/// it (the redo list); the current state stays with the caller, who passes it
/// to undo() and redo().
template <typename T>
class History {
 public:
  /// Keeps at most `capacity` undo states (the oldest are dropped beyond it).
  explicit History(std::size_t capacity = 50) : capacity_(capacity) {}

  /// Records `before`, the state the document had before a change; drops
  /// every redo state.
  void push(T before) {
    undo_.push_back(std::move(before));
    while (undo_.size() > capacity_) undo_.pop_front();
    redo_.clear();
  }

  bool can_undo() const { return !undo_.empty(); }
  bool can_redo() const { return !redo_.empty(); }

  /// Returns the previous state; `current` goes to the redo list. Throws
  /// std::logic_error if there is nothing to undo.
  T undo(T current) {
    if (undo_.empty()) throw std::logic_error("History::undo: nothing to undo");
    T s = std::move(undo_.back());
    undo_.pop_back();
    redo_.push_back(std::move(current));
    return s;
  }
  /// Returns the next state; `current` goes back to the undo list. Throws
  /// std::logic_error if there is nothing to redo.
  T redo(T current) {
    if (redo_.empty()) throw std::logic_error("History::redo: nothing to redo");
    T s = std::move(redo_.back());
    redo_.pop_back();
    undo_.push_back(std::move(current));
    return s;
  }

  /// Forgets every state (a newly opened document).
  void clear() {
    undo_.clear();
    redo_.clear();
  }
  std::size_t undo_size() const { return undo_.size(); }
  std::size_t redo_size() const { return redo_.size(); }

 private:
  std::size_t capacity_;
  std::deque<T> undo_, redo_;
};

}  // namespace trusmesh

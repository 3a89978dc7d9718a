// core/history.h — undo/redo as a capped history of plain snapshots (the 3D
// Slicer vtkSegmentationHistory pattern): save a state after each change,
// step back and forth, and drop the redo branch on any new change. No Qt.
#pragma once

#include <cstddef>
#include <deque>
#include <stdexcept>
#include <string>

namespace trusmesh {

/// A capped undo history of snapshots of T (e.g. Session). The history
/// always holds the current state; undo() and redo() move within it.
template <typename T>
class History {
 public:
  /// `capacity` >= 2 snapshots are kept (the oldest are dropped beyond it).
  explicit History(T initial, size_t capacity = 100) : capacity_(capacity < 2 ? 2 : capacity) {
    states_.push_back({std::move(initial), "initial"});
  }

  /// Records a new current state after a change described by `what`
  /// ("draw contour 4", "delete contour 2", "fit settings"); drops any redo.
  void commit(T state, std::string what) {
    states_.erase(states_.begin() + static_cast<long>(pos_) + 1, states_.end());
    states_.push_back({std::move(state), std::move(what)});
    ++pos_;
    while (states_.size() > capacity_) {
      states_.pop_front();
      --pos_;
    }
  }

  bool can_undo() const { return pos_ > 0; }
  bool can_redo() const { return pos_ + 1 < states_.size(); }
  /// What undo() would take back / redo() would redo ("" if nothing).
  std::string undo_text() const { return can_undo() ? states_[pos_].what : std::string(); }
  std::string redo_text() const { return can_redo() ? states_[pos_ + 1].what : std::string(); }

  /// Steps back; returns the state now current. Throws std::logic_error if
  /// there is nothing to undo.
  const T& undo() {
    if (!can_undo()) throw std::logic_error("nothing to undo");
    return states_[--pos_].state;
  }
  /// Steps forward; throws std::logic_error if there is nothing to redo.
  const T& redo() {
    if (!can_redo()) throw std::logic_error("nothing to redo");
    return states_[++pos_].state;
  }
  const T& current() const { return states_[pos_].state; }
  /// Forgets everything but `state` (a newly opened session).
  void reset(T state) {
    states_.clear();
    states_.push_back({std::move(state), "initial"});
    pos_ = 0;
  }
  size_t size() const { return states_.size(); }

 private:
  struct Entry {
    T state;
    std::string what;
  };
  std::deque<Entry> states_;
  size_t pos_ = 0;
  size_t capacity_;
};

}  // namespace trusmesh

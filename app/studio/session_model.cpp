#include "app/studio/session_model.h"

#include "app/studio/fit_settings.h"

namespace trusmesh::studio {

void SessionModel::reset(Session session) {
  session_ = std::move(session);
  history_.clear();
  hidden_.clear();
  selected_ = 0;
  emit sessionReplaced();
  emit contoursChanged();
  emit fitSettingsChanged();
  emit selectionChanged(0);
  setDirty(false);
}

void SessionModel::changed() {
  emit contoursChanged();
  setDirty(true);
}

int SessionModel::addContour(Contour c) {
  history_.push(session_);
  if (c.id <= 0 || find_contour(session_, c.id) >= 0) c.id = next_contour_id(session_);
  const int id = c.id;
  session_.contours.push_back(std::move(c));
  changed();
  return id;
}

std::vector<int> SessionModel::addContours(std::vector<Contour> contours) {
  std::vector<int> ids;
  if (contours.empty()) return ids;
  history_.push(session_);
  for (Contour& c : contours) {
    if (c.id <= 0 || find_contour(session_, c.id) >= 0) c.id = next_contour_id(session_);
    ids.push_back(c.id);
    session_.contours.push_back(std::move(c));
  }
  changed();
  return ids;
}

void SessionModel::removeContour(int id) {
  const int i = find_contour(session_, id);
  if (i < 0) return;
  history_.push(session_);
  session_.contours.erase(session_.contours.begin() + i);
  hidden_.erase(id);
  if (selected_ == id) select(0);
  changed();
}

void SessionModel::setFitOptions(const vspring::FitOptions& options) {
  if (session_.has_fit && same_fit_settings(session_.fit, options)) return;
  history_.push(session_);
  session_.fit = options;
  session_.fit.observer = nullptr;
  session_.has_fit = true;
  changed();
  emit fitSettingsChanged();
}

bool SessionModel::undo() {
  if (!history_.can_undo()) return false;
  session_ = history_.undo(session_);
  if (selected_ && find_contour(session_, selected_) < 0) select(0);
  changed();
  emit fitSettingsChanged();
  return true;
}

bool SessionModel::redo() {
  if (!history_.can_redo()) return false;
  session_ = history_.redo(session_);
  if (selected_ && find_contour(session_, selected_) < 0) select(0);
  changed();
  emit fitSettingsChanged();
  return true;
}

void SessionModel::setVisible(int id, bool visible) {
  if (visible == isVisible(id)) return;
  if (visible)
    hidden_.erase(id);
  else
    hidden_.insert(id);
  emit contoursChanged();
}

void SessionModel::select(int id) {
  if (id == selected_) return;
  selected_ = id;
  emit selectionChanged(id);
}

void SessionModel::setDirty(bool d) {
  if (d == dirty_) return;
  dirty_ = d;
  emit dirtyChanged(d);
}

}  // namespace trusmesh::studio

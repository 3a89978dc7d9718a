#include "app/studio/session_model.h"

#include "app/studio/model/fit_settings.h"

#include <cmath>
#include <stdexcept>

namespace trusmesh::studio {

void SessionModel::reset(Session session) {
  session_ = std::move(session);
  history_.clear();
  hidden_.clear();
  selected_ = 0;
  selection_.clear();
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
  dropMissingFromSelection();
  changed();
}

void SessionModel::setFitOptions(const vspring::FitOptions& options) {
  setFitSettings(options, session_.uncertainty_mm);
}

void SessionModel::setUncertainty(std::optional<double> mm) {
  if (mm && !(std::isfinite(*mm) && *mm >= 0))
    throw std::invalid_argument("the contour uncertainty must be a finite number of mm >= 0");
  if (mm == session_.uncertainty_mm) return;
  history_.push(session_);
  session_.uncertainty_mm = mm;
  changed();
  emit fitSettingsChanged();
}

void SessionModel::setFitSettings(const vspring::FitOptions& options, std::optional<double> uncertainty_mm) {
  if (uncertainty_mm && !(std::isfinite(*uncertainty_mm) && *uncertainty_mm >= 0))
    throw std::invalid_argument("the contour uncertainty must be a finite number of mm >= 0");
  const bool fit = !(session_.has_fit && same_fit_settings(session_.fit, options));
  const bool sigma = uncertainty_mm != session_.uncertainty_mm;
  if (!fit && !sigma) return;
  history_.push(session_);
  if (fit) {
    session_.fit = options;
    session_.fit.observer = nullptr;
    session_.has_fit = true;
  }
  session_.uncertainty_mm = uncertainty_mm;
  changed();
  emit fitSettingsChanged();
}

bool SessionModel::undo() {
  if (!history_.can_undo()) return false;
  session_ = history_.undo(session_);
  dropMissingFromSelection();
  changed();
  emit fitSettingsChanged();
  return true;
}

bool SessionModel::redo() {
  if (!history_.can_redo()) return false;
  session_ = history_.redo(session_);
  dropMissingFromSelection();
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
  if (id == selected_ && selection_.size() == (id ? 1u : 0u)) return;
  selected_ = id;
  selection_.clear();
  if (id) selection_.insert(id);
  emit selectionChanged(id);
}

void SessionModel::selectContours(const std::vector<int>& ids, int primary) {
  std::set<int> chosen;
  for (int id : ids)
    if (id > 0 && find_contour(session_, id) >= 0) chosen.insert(id);
  if (!chosen.count(primary)) primary = chosen.empty() ? 0 : *chosen.begin();
  if (chosen == selection_ && primary == selected_) return;
  selection_ = std::move(chosen);
  selected_ = primary;
  emit selectionChanged(primary);
}

void SessionModel::dropMissingFromSelection() {
  if (selected_ && find_contour(session_, selected_) < 0) {  // the current one went: nothing stays selected
    select(0);
    return;
  }
  std::vector<int> kept;
  for (int id : selection_)
    if (find_contour(session_, id) >= 0) kept.push_back(id);
  if (kept.size() != selection_.size()) selectContours(kept, selected_);
}

void SessionModel::setDirty(bool d) {
  if (d == dirty_) return;
  dirty_ = d;
  emit dirtyChanged(d);
}

}  // namespace trusmesh::studio

// app/studio/panels/contour_panel.h — the side panel: the contour list (id,
// open/closed, length mm, points, plane; a checkbox shows/hides; selecting a
// row selects the contour) and the display settings (window/level sliders,
// Auto, Reset). Rows come from core's contour_rows().
#pragma once

#include "app/studio/session_model.h"
#include "app/studio/views/slice_coordinator.h"

#include <QWidget>

class QDoubleSpinBox;
class QPushButton;
class QSlider;
class QTableWidget;

namespace trusmesh::studio {

class ContourPanel : public QWidget {
  Q_OBJECT
 public:
  ContourPanel(SliceCoordinator* coordinator, SessionModel* model, QWidget* parent = nullptr);
  QTableWidget* table() const { return table_; }
  QSlider* windowSlider() const { return window_slider_; }
  QSlider* levelSlider() const { return level_slider_; }
  /// The row of contour `id` (-1 if absent).
  int rowOf(int id) const;

 signals:
  void deleteRequested();
  void autoRequested();
  void resetRequested();

 private:
  void rebuild();
  void syncSelection();
  void syncWindowLevel();
  void slidersMoved();
  void spinsEdited();

  SliceCoordinator* coord_;
  SessionModel* model_;
  QTableWidget* table_;
  QPushButton* delete_button_;
  QSlider* window_slider_;
  QSlider* level_slider_;
  QDoubleSpinBox* window_spin_;
  QDoubleSpinBox* level_spin_;
  bool rebuilding_ = false;
};

}  // namespace trusmesh::studio

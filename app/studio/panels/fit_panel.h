// app/studio/panels/fit_panel.h — the Fit panel (docked below the contour panel):
//   - fit settings: resolution, refinement levels, the spring balance
//     (normal, tangential, external), the anatomical prior (the shipped
//     shape model: on/off and its weight), the session's default contour
//     uncertainty sigma (mm; unset: the hand-drawn default), Defaults. Edits
//     go to the session (settingsEdited -> SessionModel::setFitOptions,
//     uncertaintyEdited -> SessionModel::setUncertainty: undoable, saved in
//     the session's "fit" object and top-level "uncertainty_mm" that
//     `trusmesh fit` reads);
//   - the surface: state (fitting / warm preview / final / error),
//     iterations, residual RMS (mm), enclosed volume (mL), surface area
//     (mm^2), quads, watertightness, time;
//   - the fit's conflicts: pairs of contours that disagree by more than
//     their uncertainties allow, largest first ("contours 1 and 4: 12.3 mm
//     (4 counts less)"); clicking one asks to show it (conflictActivated).
//     Information, never a dialog;
//   - display: show the surface in 3D, its opacity, colour by support, the
//     2D outline;
//   - where to draw next: the unsupported area and how much the last change
//     reduced it, "Next plane (N)", and the drawing warnings (here, never in
//     a modal box).
#pragma once

#include "vspring/deform.h"

#include <QStringList>
#include <QWidget>

#include <limits>
#include <optional>
#include <string>
#include <vector>

class QCheckBox;
class QDoubleSpinBox;
class QGroupBox;
class QLabel;
class QListWidget;
class QPushButton;
class QSlider;
class QSpinBox;

namespace trusmesh::studio {

struct FitOutcome;

class FitPanel : public QWidget {
  Q_OBJECT
 public:
  explicit FitPanel(QWidget* parent = nullptr);

  /// Shows these settings (no settingsEdited()).
  void setSettings(const vspring::FitOptions& options);
  /// The settings as the widgets show them (other fields from `base`).
  vspring::FitOptions settings(const vspring::FitOptions& base) const;
  /// Shows the session's default uncertainty (no uncertaintyEdited()):
  /// `session_mm`, or when unset `fallback_mm` marked as the hand-drawn
  /// default; `own` contours state their own sigma.
  /// With `fallback_mm` NaN (the fit's default) and no session sigma, the
  /// panel is in "estimate from the contours" mode: the box is off and
  /// shows the last fit's estimate (showUncertaintyEstimate).
  void setUncertainty(std::optional<double> session_mm, double fallback_mm, int own = 0);
  /// The last fit's estimate of sigma from the contours' crossings
  /// ("estimated from the contours: 0.90 mm"), or why there is none.
  void showUncertaintyEstimate(const vspring::FitReport& report);

  /// A fit is running for the newest edit.
  void showFitting();
  /// A result (preview, final or failure); `shown_ms` = edit to surface on screen.
  void showOutcome(const FitOutcome& outcome, double shown_ms);
  /// No contours / no surface yet.
  void showNothing(const QString& why);
  /// The unsupported area and its change text ("" for none).
  void showGuidance(double unsupported_mm2, double surface_mm2, const QString& change);
  /// Lists the stretches of a result that the fit set aside, one row each
  /// ("contour 3, points 333–647: disagrees with 9 contours by up to
  /// 11.4 mm"), then those it did not reach; none: "no conflicts". No item is
  /// current afterwards. A report without set_aside entries (an older
  /// result) has its conflicts grouped by stretch (stretches_of).
  void showStretches(const vspring::FitReport& report);
  /// showStretches of a report with only these conflicts.
  void showConflicts(const std::vector<vspring::Conflict>& conflicts);
  /// Makes the row of conflict `index` the list's current item (-1: none), no conflictActivated().
  void setCurrentConflict(int index);
  /// The list's text for a pair: "contours 1 and 4: 12.3 mm (4 counts less)" (tooltips).
  static QString conflictText(const vspring::Conflict& c);
  /// The list's text for a set-aside stretch.
  static QString setAsideText(const vspring::SetAside& a);
  /// The list's text for a stretch the surface did not reach.
  static QString notReachedText(const vspring::NotReached& n);
  /// The set-aside stretches of a report: its set_aside, or (empty) its
  /// conflicts grouped by down-weighted contour and overlapping points.
  static std::vector<vspring::SetAside> stretches_of(const vspring::FitReport& report);

  QSpinBox* resolutionSpin() const { return resolution_; }
  QSpinBox* levelsSpin() const { return levels_; }
  QDoubleSpinBox* normalSpin() const { return normal_; }
  QDoubleSpinBox* tangentialSpin() const { return tangential_; }
  QDoubleSpinBox* externalSpin() const { return external_; }
  /// The anatomical prior (the shipped shape model) on or off, and its weight.
  QCheckBox* priorCheck() const { return prior_; }
  QDoubleSpinBox* priorWeightSpin() const { return prior_weight_; }
  QDoubleSpinBox* uncertaintySpin() const { return uncertainty_; }
  /// "estimated from the contours: 0.90 mm" while the session states no default sigma.
  QLabel* uncertaintyNote() const { return uncertainty_note_; }
  /// On: sigma is estimated from the contours (the session states none).
  QCheckBox* uncertaintyAutoCheck() const { return uncertainty_auto_; }
  QGroupBox* conflictsBox() const { return conflicts_box_; }
  QListWidget* conflictList() const { return conflicts_; }
  QLabel* noConflictsLabel() const { return no_conflicts_; }
  QPushButton* defaultsButton() const { return defaults_; }
  QPushButton* nextPlaneButton() const { return next_; }
  QPushButton* convergenceButton() const { return converge_; }
  /// The convergence button: enabled when there are frames; its text while playing.
  void setConvergence(bool available, bool playing);
  QCheckBox* showSurfaceBox() const { return show_surface_; }
  QCheckBox* supportBox() const { return support_; }
  QCheckBox* outlineBox() const { return outline_; }
  QSlider* opacitySlider() const { return opacity_; }
  QLabel* stateLabel() const { return state_; }
  QLabel* iterationsLabel() const { return iterations_; }
  QLabel* residualLabel() const { return residual_; }
  QLabel* volumeLabel() const { return volume_; }
  QLabel* areaLabel() const { return area_; }
  QLabel* timeLabel() const { return time_; }
  QLabel* unsupportedLabel() const { return unsupported_; }
  QLabel* changeLabel() const { return change_; }
  QLabel* warningsLabel() const { return warnings_; }

 signals:
  /// The user changed a setting (all widgets' values, other fields as last set).
  void settingsEdited(const vspring::FitOptions& options);
  /// The user changed the session's default uncertainty sigma (mm).
  void uncertaintyEdited(std::optional<double> mm);
  /// Defaults: these settings (the panel's five at their defaults) and the
  /// uncertainty unset, as one change.
  void defaultsRequested(const vspring::FitOptions& options);
  /// The user clicked (or moved the list to) a row: the set-aside stretch of
  /// conflict `index` of the shown result (index >= 0), or the stretch
  /// (contour id, drawn points first..last) with no pair behind it.
  void conflictActivated(int index);
  void stretchActivated(int contour, int first_point, int last_point);
  void nextPlaneRequested();
  /// Play (or stop) the last cold fit's convergence M0 -> Mf in the 3D view.
  void convergenceRequested();
  void surfaceVisibilityChanged(bool on);
  void opacityChanged(double opacity);
  void supportColoringChanged(bool on);
  void outlineVisibilityChanged(bool on);

 private:
  void edited();
  void clearNumbers();
  void setWarnings(const std::vector<std::string>& warnings);
  void fitConflictRows();  // item heights for the wrapped text at the list's width, and the list's height
  bool eventFilter(QObject* watched, QEvent* event) override;
  void updateUncertaintyNote();
  QStringList own_note_;
  std::vector<int> row_pairs_;  // per list row: the conflict it shows (-1: a stretch with no pair)

  vspring::FitOptions shown_;
  bool syncing_ = false;
  QSpinBox* resolution_;
  QSpinBox* levels_;
  QDoubleSpinBox* normal_;
  QDoubleSpinBox* tangential_;
  QDoubleSpinBox* external_;
  QCheckBox* prior_;
  QDoubleSpinBox* prior_weight_;
  QDoubleSpinBox* uncertainty_;
  QCheckBox* uncertainty_auto_;
  QLabel* uncertainty_note_;
  double estimate_mm_ = std::numeric_limits<double>::quiet_NaN();  // the last fit's estimate
  QString estimate_text_;
  QLabel* quads_;
  QPushButton* defaults_;
  QLabel* state_;
  QLabel* iterations_;
  QLabel* residual_;
  QLabel* volume_;
  QLabel* area_;
  QLabel* mesh_;
  QLabel* time_;
  QCheckBox* show_surface_;
  QSlider* opacity_;
  QCheckBox* support_;
  QCheckBox* outline_;
  QLabel* unsupported_;
  QLabel* change_;
  QPushButton* next_;
  QPushButton* converge_;
  QLabel* warnings_;
  QGroupBox* conflicts_box_;
  QListWidget* conflicts_;
  QLabel* no_conflicts_;
  int conflict_rows_width_ = -1;  // the list width fitConflictRows() last fitted
};

}  // namespace trusmesh::studio

#include "app/studio/panels/fit_panel.h"

#include "app/studio/fit/fit_overlays.h"
#include "app/studio/fit/fit_worker.h"
#include "io/shape_model_io.h"

#include <QCheckBox>
#include <QColor>
#include <QDoubleSpinBox>
#include <QEvent>
#include <QFontMetrics>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QScrollBar>
#include <QSlider>
#include <QSpinBox>
#include <QStyle>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace trusmesh::studio {

namespace {

QDoubleSpinBox* spring_spin(QWidget* parent, const QString& tip) {
  auto* s = new QDoubleSpinBox(parent);
  s->setRange(0.0, 1.0);
  s->setSingleStep(0.05);
  s->setDecimals(2);
  s->setKeyboardTracking(false);  // one edit (and one undo step) per Enter, arrow click or focus change
  s->setToolTip(tip);
  return s;
}

QLabel* value_label(QWidget* parent, const char* name) {
  auto* l = new QLabel(QStringLiteral("—"), parent);
  l->setObjectName(name);
  l->setTextInteractionFlags(Qt::TextSelectableByMouse);
  return l;
}

constexpr double kMaxUncertaintyMm = 5.0;  // the spin box's range (a session may state more)
constexpr int kConflictRows = 5;           // rows the conflict list shows before it scrolls

long quads_for(int resolution, int levels) {
  long q = 6L * resolution * resolution;
  for (int i = 0; i < levels; ++i) q *= 4;
  return q;
}

}  // namespace

FitPanel::FitPanel(QWidget* parent) : QWidget(parent) {
  setObjectName("fitPanel");
  auto* layout = new QVBoxLayout(this);

  // Settings
  auto* settings = new QGroupBox(tr("Fit settings"), this);
  auto* sf = new QFormLayout(settings);
  sf->setRowWrapPolicy(QFormLayout::WrapLongRows);  // a narrow dock puts a field below its label, never cuts it
  resolution_ = new QSpinBox(settings);
  resolution_->setObjectName("fitResolution");
  resolution_->setRange(1, 64);
  resolution_->setKeyboardTracking(false);
  resolution_->setToolTip(tr("Template quads per cube-face edge: 6 n² quads before refinement"));
  levels_ = new QSpinBox(settings);
  levels_->setObjectName("fitLevels");
  levels_->setRange(0, 3);
  levels_->setKeyboardTracking(false);
  levels_->setToolTip(tr("Catmull–Clark refinement levels after the base fit (each ×4 quads)"));
  quads_ = new QLabel(settings);
  auto* rrow = new QHBoxLayout;
  rrow->addWidget(resolution_);
  rrow->addWidget(new QLabel(tr("levels"), settings));
  rrow->addWidget(levels_);
  rrow->addStretch(1);
  sf->addRow(tr("Resolution"), rrow);
  sf->addRow(QString(), quads_);  // its own row: the dock stays narrow
  normal_ = spring_spin(settings, tr("α: normal V-spring (curvature equalising), Eqs. 1–2"));
  normal_->setObjectName("fitNormal");
  tangential_ = spring_spin(settings, tr("β: tangential spring (even vertex spacing), Eqs. 3–4"));
  tangential_->setObjectName("fitTangential");
  external_ = spring_spin(settings, tr("γ: external springs pulling the surface to the contours, Eqs. 5–7"));
  external_->setObjectName("fitExternal");
  sf->addRow(tr("Normal spring"), normal_);
  sf->addRow(tr("Tangential spring"), tangential_);
  sf->addRow(tr("External spring"), external_);
  prior_ = new QCheckBox(tr("Shape model"), settings);
  prior_->setObjectName("fitPrior");
  prior_->setToolTip(tr("Anatomical prior: start from the mean prostate placed on the contours, and continue the surface "
                        "with the nearest plausible gland's shape where no contour is near (contours always win where "
                        "they are drawn). Built from 16 MSD glands (CC-BY-SA 4.0)."));
  prior_->setEnabled(io::shipped_prior() != nullptr);
  prior_weight_ = new QDoubleSpinBox(settings);
  prior_weight_->setObjectName("fitPriorWeight");
  prior_weight_->setRange(0.0, 10.0);
  prior_weight_->setSingleStep(0.25);
  prior_weight_->setDecimals(2);
  prior_weight_->setKeyboardTracking(false);
  prior_weight_->setToolTip(tr("Strength of the prior in the gaps between contours (0: the mean shape only starts the fit)"));
  // Two rows, so that the dock stays narrow.
  sf->addRow(tr("Prior"), prior_);
  sf->addRow(tr("Prior weight"), prior_weight_);
  uncertainty_ = new QDoubleSpinBox(settings);
  uncertainty_->setObjectName("fitUncertainty");
  uncertainty_->setRange(0.0, kMaxUncertaintyMm);
  uncertainty_->setSingleStep(0.1);
  uncertainty_->setDecimals(2);
  uncertainty_->setSuffix(tr(" mm"));
  uncertainty_->setKeyboardTracking(false);
  uncertainty_->setToolTip(tr("σ: how far a drawn contour may be from the true boundary (the session's default; "
                              "contours may state their own). The surface passes within it, averaging where "
                              "contours disagree slightly, instead of through every point. 0 = exact interpolation."));
  uncertainty_note_ = new QLabel(settings);
  uncertainty_note_->setObjectName("fitUncertaintyNote");
  uncertainty_note_->setWordWrap(true);
  uncertainty_note_->setStyleSheet("color: #808080;");
  uncertainty_auto_ = new QCheckBox(tr("from the contours"), settings);
  uncertainty_auto_->setObjectName("fitUncertaintyAuto");
  uncertainty_auto_->setToolTip(tr("Estimate σ from the contours themselves: how far apart they pass where two contours "
                                   "on different slices cross (0 for exact cuts, about 1 mm for a hand that errs by "
                                   "1 mm). Off: the σ in the box."));
  auto* urow = new QHBoxLayout;
  urow->addWidget(uncertainty_auto_);
  urow->addWidget(uncertainty_, 1);
  sf->addRow(tr("Uncertainty σ"), urow);
  sf->addRow(QString(), uncertainty_note_);
  defaults_ = new QPushButton(tr("Defaults"), settings);
  defaults_->setObjectName("fitDefaults");
  defaults_->setToolTip(tr("Reset the fit settings and the uncertainty to the defaults (undoable)"));
  auto* drow = new QHBoxLayout;
  drow->addWidget(defaults_);
  drow->addStretch();
  sf->addRow(drow);
  layout->addWidget(settings);

  // Surface numbers
  auto* surface = new QGroupBox(tr("Surface"), this);
  auto* rf = new QFormLayout(surface);
  rf->setRowWrapPolicy(QFormLayout::WrapLongRows);
  state_ = value_label(surface, "fitState");
  state_->setWordWrap(true);
  iterations_ = value_label(surface, "fitIterations");
  residual_ = value_label(surface, "fitResidual");
  volume_ = value_label(surface, "fitVolume");
  QFont bold = volume_->font();
  bold.setBold(true);
  volume_->setFont(bold);
  volume_->setToolTip(tr("Enclosed volume (for PSA density); equals `trusmesh fit` on the saved session once final"));
  area_ = value_label(surface, "fitArea");
  mesh_ = value_label(surface, "fitMesh");
  time_ = value_label(surface, "fitTime");
  for (QLabel* l : {iterations_, residual_, area_, mesh_, time_}) l->setWordWrap(true);  // a narrow dock wraps them
  rf->addRow(tr("State"), state_);
  rf->addRow(tr("Volume"), volume_);
  rf->addRow(tr("Surface area"), area_);
  rf->addRow(tr("Residual RMS"), residual_);
  rf->addRow(tr("Iterations"), iterations_);
  rf->addRow(tr("Mesh"), mesh_);
  rf->addRow(tr("Time"), time_);
  show_surface_ = new QCheckBox(tr("Surface in 3D"), surface);
  show_surface_->setObjectName("fitShowSurface");
  show_surface_->setChecked(true);
  opacity_ = new QSlider(Qt::Horizontal, surface);
  opacity_->setObjectName("fitOpacity");
  opacity_->setRange(0, 100);
  opacity_->setValue(60);
  opacity_->setToolTip(tr("Opacity of the surface in the 3D view"));
  auto* orow = new QHBoxLayout;
  orow->addWidget(show_surface_);
  orow->addWidget(opacity_, 1);
  rf->addRow(orow);
  support_ = new QCheckBox(tr("Colour by support (mm)"), surface);
  support_->setObjectName("fitSupport");
  support_->setToolTip(tr("Colour the surface by its distance to the nearest contour point, mm (blue: on a contour; "
                          "red: %1 mm or more, guessed)").arg(kSupportRangeMm));
  support_->setChecked(true);
  rf->addRow(support_);
  outline_ = new QCheckBox(tr("Outline in the 2D view"), surface);
  outline_->setObjectName("fitOutline");
  outline_->setChecked(true);
  rf->addRow(outline_);
  converge_ = new QPushButton(tr("Play convergence M⁰ → Mᶠ"), surface);
  converge_->setObjectName("fitConvergence");
  converge_->setToolTip(tr("Replay in the 3D view how the last cold fit moved the template to the surface"));
  converge_->setEnabled(false);
  rf->addRow(converge_);
  layout->addWidget(surface);

  // Conflicts of the shown result
  conflicts_box_ = new QGroupBox(tr("Conflicts"), this);
  conflicts_box_->setObjectName("fitConflictsBox");
  conflicts_box_->setToolTip(tr("Where two contours disagree by more than their uncertainties allow, the stretch "
                                "the others contradict counts less in the fit. Click one to select both contours "
                                "and see the stretch (dashed red) on its slice and in 3D."));
  auto* cl = new QVBoxLayout(conflicts_box_);
  no_conflicts_ = new QLabel(tr("no conflicts"), conflicts_box_);
  no_conflicts_->setObjectName("fitNoConflicts");
  no_conflicts_->setWordWrap(true);
  conflicts_ = new QListWidget(conflicts_box_);
  conflicts_->setObjectName("fitConflicts");
  conflicts_->setWordWrap(true);
  conflicts_->setTextElideMode(Qt::ElideNone);
  conflicts_->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  conflicts_->setSelectionMode(QAbstractItemView::SingleSelection);
  conflicts_->setFocusPolicy(Qt::ClickFocus);  // keys stay with the studio's actions
  conflicts_->setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Fixed);
  conflicts_->installEventFilter(this);  // a new width re-wraps the rows
  cl->addWidget(no_conflicts_);
  cl->addWidget(conflicts_);
  layout->addWidget(conflicts_box_);

  // Guidance
  auto* guide = new QGroupBox(tr("Where to draw next"), this);
  auto* gl = new QVBoxLayout(guide);
  unsupported_ = value_label(guide, "fitUnsupported");
  unsupported_->setWordWrap(true);
  change_ = value_label(guide, "fitChange");
  change_->setWordWrap(true);
  change_->setText(QString());
  next_ = new QPushButton(tr("Next plane (N)"), guide);
  next_->setObjectName("fitNextPlane");
  next_->setToolTip(tr("Orient the slice through the least-supported part of the surface, crossing it"));
  next_->setEnabled(false);
  warnings_ = new QLabel(guide);
  warnings_->setObjectName("fitWarnings");
  warnings_->setWordWrap(true);
  warnings_->setStyleSheet("color: #d08000;");
  warnings_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  gl->addWidget(unsupported_);
  gl->addWidget(change_);
  gl->addWidget(next_);
  gl->addWidget(warnings_);
  layout->addWidget(guide);
  layout->addStretch();

  for (QSpinBox* s : {resolution_, levels_}) connect(s, qOverload<int>(&QSpinBox::valueChanged), this, &FitPanel::edited);
  for (QDoubleSpinBox* s : {normal_, tangential_, external_, prior_weight_})
    connect(s, qOverload<double>(&QDoubleSpinBox::valueChanged), this, &FitPanel::edited);
  connect(prior_, &QCheckBox::toggled, this, &FitPanel::edited);
  connect(uncertainty_, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this](double mm) {
    if (!syncing_ && !uncertainty_auto_->isChecked()) emit uncertaintyEdited(mm);
  });
  connect(uncertainty_auto_, &QCheckBox::toggled, this, [this](bool on) {
    uncertainty_->setEnabled(!on);
    if (syncing_) return;
    // Off: the estimate shown becomes the session's sigma (undoable); on:
    // the session states none again.
    if (on) emit uncertaintyEdited(std::nullopt);
    else emit uncertaintyEdited(uncertainty_->value());
  });
  auto activated = [this](QListWidgetItem* item) {
    if (syncing_ || !item) return;
    const int pair = item->data(Qt::UserRole).toInt();
    if (pair >= 0) emit conflictActivated(pair);
    else emit stretchActivated(item->data(Qt::UserRole + 1).toInt(), item->data(Qt::UserRole + 2).toInt(),
                               item->data(Qt::UserRole + 3).toInt());
  };
  // A click on another item, or the arrow keys, make it current; a click on
  // the current one shows it again (after the plane was moved away).
  connect(conflicts_, &QListWidget::currentItemChanged, this, [activated](QListWidgetItem* item) { activated(item); });
  connect(conflicts_, &QListWidget::itemClicked, this, activated);
  connect(defaults_, &QPushButton::clicked, this, [this] {
    vspring::FitOptions d;
    d.observer = nullptr;
    // Defaults of the fields this panel shows; the others keep their values.
    vspring::FitOptions o = shown_;
    o.resolution = d.resolution;
    o.levels = d.levels;
    o.normal_spring = d.normal_spring;
    o.tangential_spring = d.tangential_spring;
    o.external_spring = d.external_spring;
    o.prior = d.prior;
    o.prior_weight = d.prior_weight;
    setSettings(o);
    emit defaultsRequested(o);
  });
  connect(next_, &QPushButton::clicked, this, &FitPanel::nextPlaneRequested);
  connect(converge_, &QPushButton::clicked, this, &FitPanel::convergenceRequested);
  connect(show_surface_, &QCheckBox::toggled, this, &FitPanel::surfaceVisibilityChanged);
  connect(support_, &QCheckBox::toggled, this, &FitPanel::supportColoringChanged);
  connect(outline_, &QCheckBox::toggled, this, &FitPanel::outlineVisibilityChanged);
  connect(opacity_, &QSlider::valueChanged, this, [this](int v) { emit opacityChanged(v / 100.0); });

  setSettings(vspring::FitOptions{});
  setUncertainty(std::nullopt, vspring::FitOptions{}.uncertainty_mm);
  showNothing(tr("Draw at least 2 contours (on different planes) to fit a surface."));
}

void FitPanel::setUncertainty(std::optional<double> session_mm, double fallback_mm, int own) {
  syncing_ = true;
  const bool estimate = !session_mm && std::isnan(fallback_mm);
  const double shown = estimate ? (std::isfinite(estimate_mm_) ? estimate_mm_ : vspring::kHandDrawnUncertaintyMm)
                                : session_mm.value_or(fallback_mm);
  uncertainty_->setMaximum(std::max(kMaxUncertaintyMm, shown));
  uncertainty_->setValue(shown);
  uncertainty_auto_->setChecked(estimate);
  uncertainty_->setEnabled(!estimate);
  own_note_.clear();
  if (!session_mm && !estimate) own_note_ << tr("hand-drawn default");
  if (own > 0) own_note_ << (own == 1 ? tr("1 contour states its own") : tr("%1 contours state their own").arg(own));
  updateUncertaintyNote();
  syncing_ = false;
}

void FitPanel::showUncertaintyEstimate(const vspring::FitReport& r) {
  estimate_mm_ = r.uncertainty_estimated_mm;
  if (r.uncertainty_source == "estimated")
    estimate_text_ = tr("estimated from the contours: %1 mm (%2 crossings)")
                         .arg(r.uncertainty_estimated_mm, 0, 'f', 2)
                         .arg(r.uncertainty_crossings);
  else if (r.uncertainty_source == "default")
    estimate_text_ = tr("too few crossings to estimate it (%1): the hand-drawn default %2 mm")
                         .arg(r.uncertainty_crossings)
                         .arg(vspring::kHandDrawnUncertaintyMm, 0, 'f', 1);
  else if (std::isfinite(r.uncertainty_estimated_mm))
    estimate_text_ = tr("the contours' crossings suggest %1 mm").arg(r.uncertainty_estimated_mm, 0, 'f', 2);
  else
    estimate_text_.clear();
  if (uncertainty_auto_->isChecked()) {
    syncing_ = true;
    const double shown = std::isfinite(estimate_mm_) && r.uncertainty_source == "estimated" ? estimate_mm_
                                                                                             : vspring::kHandDrawnUncertaintyMm;
    uncertainty_->setMaximum(std::max(kMaxUncertaintyMm, shown));
    uncertainty_->setValue(shown);
    syncing_ = false;
  }
  updateUncertaintyNote();
}

void FitPanel::updateUncertaintyNote() {
  QStringList note = own_note_;
  if (!estimate_text_.isEmpty()) note.prepend(estimate_text_);
  else if (uncertainty_auto_->isChecked()) note.prepend(tr("estimated from the contours at the next fit"));
  uncertainty_note_->setText(note.join("; "));
  uncertainty_note_->setVisible(!note.isEmpty());
}

void FitPanel::setSettings(const vspring::FitOptions& o) {
  syncing_ = true;
  shown_ = o;
  shown_.observer = nullptr;
  resolution_->setValue(o.resolution);
  levels_->setValue(o.levels);
  normal_->setValue(o.normal_spring);
  tangential_->setValue(o.tangential_spring);
  external_->setValue(o.external_spring);
  prior_->setChecked(o.prior != nullptr);
  prior_weight_->setValue(o.prior_weight);
  prior_weight_->setEnabled(o.prior != nullptr);
  quads_->setText(tr("%1 quads").arg(quads_for(o.resolution, o.levels)));
  syncing_ = false;
}

vspring::FitOptions FitPanel::settings(const vspring::FitOptions& base) const {
  vspring::FitOptions o = base;
  o.observer = nullptr;
  o.resolution = resolution_->value();
  o.levels = levels_->value();
  o.normal_spring = normal_->value();
  o.tangential_spring = tangential_->value();
  o.external_spring = external_->value();
  o.prior = prior_->isChecked() ? io::shipped_prior() : nullptr;
  o.prior_weight = prior_weight_->value();
  return o;
}

void FitPanel::edited() {
  if (syncing_) return;
  const vspring::FitOptions o = settings(shown_);
  prior_weight_->setEnabled(o.prior != nullptr);
  quads_->setText(tr("%1 quads").arg(quads_for(o.resolution, o.levels)));
  emit settingsEdited(o);
}

void FitPanel::clearNumbers() {
  for (QLabel* l : {iterations_, residual_, volume_, area_, mesh_, time_}) l->setText(QStringLiteral("—"));
}

void FitPanel::showFitting() {
  state_->setText(tr("fitting…"));
  state_->setStyleSheet("color: #3070c0;");
}

void FitPanel::setConvergence(bool available, bool playing) {
  converge_->setEnabled(available || playing);
  converge_->setText(playing ? tr("Stop convergence") : tr("Play convergence M⁰ → Mᶠ"));
}

void FitPanel::showNothing(const QString& why) {
  clearNumbers();
  state_->setText(why);
  state_->setStyleSheet(QString());
  unsupported_->setText(QStringLiteral("—"));
  change_->setText(QString());
  next_->setEnabled(false);
  setWarnings({});
  showConflicts({});
}

void FitPanel::showOutcome(const FitOutcome& o, double shown_ms) {
  if (!o.ok()) {
    showNothing(tr("no surface: %1").arg(QString::fromStdString(o.error)));
    state_->setStyleSheet("color: #c03030;");
    return;
  }
  const auto& r = o.fit.report;
  if (o.kind == FitOutcome::Kind::Preview) {
    state_->setText(tr("preview (warm start); final fit running…"));
    state_->setStyleSheet("color: #3070c0;");
  } else {
    state_->setText(r.converged ? tr("final (cold fit, as `trusmesh fit`)") : tr("final, not converged within %1 iterations").arg(o.options.max_iterations));
    state_->setStyleSheet(r.converged ? "color: #208020;" : "color: #c07000;");
  }
  QStringList per;
  for (int n : r.iterations_per_level) per << QString::number(n);
  iterations_->setText(tr("%1 (per level %2)").arg(r.iterations).arg(per.join(" + ")));
  residual_->setText(QString::asprintf("%.2f mm (max %.2f mm)", r.residual_rms_mm, r.residual_max_mm));
  volume_->setText(QString::asprintf("%.3f mL", o.stats.volume_ml()));
  area_->setText(QString::asprintf("%.1f mm²", o.stats.area_mm2));
  mesh_->setText(tr("%1 quads, %2 vertices, %3")
                     .arg(o.fit.mesh.F.rows())
                     .arg(o.fit.mesh.V.rows())
                     .arg(o.stats.watertight() ? tr("watertight (Euler %1)").arg(o.stats.euler)
                                               : tr("NOT watertight (Euler %1)").arg(o.stats.euler)));
  time_->setText(QString::asprintf("fit %.1f ms; on screen %.0f ms after the edit", r.fit_ms, shown_ms));
  next_->setEnabled(true);
  setWarnings(o.warnings);
  showUncertaintyEstimate(r);
  showStretches(r);
}

void FitPanel::showGuidance(double unsupported_mm2, double surface_mm2, const QString& change) {
  const double pct = surface_mm2 > 0 ? 100.0 * unsupported_mm2 / surface_mm2 : 0.0;
  unsupported_->setText(tr("Unsupported (> %1 mm from every contour): %2 mm² (%3 % of the surface)")
                            .arg(kUnsupportedMm, 0, 'f', 0)
                            .arg(unsupported_mm2, 0, 'f', 0)
                            .arg(pct, 0, 'f', 0));
  change_->setText(change);
}

void FitPanel::setWarnings(const std::vector<std::string>& warnings) {
  QStringList lines;
  for (const auto& w : warnings) lines << QStringLiteral("⚠ ") + QString::fromStdString(w);
  warnings_->setText(lines.join("\n"));
  warnings_->setVisible(!lines.isEmpty());
}

QString FitPanel::conflictText(const vspring::Conflict& c) {
  return tr("contours %1 and %2: %3 mm (%4 counts less)")
      .arg(c.contour_a)
      .arg(c.contour_b)
      .arg(c.gap_mm, 0, 'f', 1)
      .arg(c.downweighted);
}

QString FitPanel::setAsideText(const vspring::SetAside& a) {
  const int n = static_cast<int>(a.against.size());
  return tr("contour %1, points %2–%3: disagrees with %4 by up to %5 mm")
      .arg(a.contour)
      .arg(a.first_point + 1)
      .arg(a.last_point + 1)
      .arg(n == 1 ? tr("contour %1").arg(a.against.front()) : tr("%1 contours").arg(n))
      .arg(a.max_gap_mm, 0, 'f', 1);
}

QString FitPanel::notReachedText(const vspring::NotReached& u) {
  return tr("contour %1, points %2–%3: not reached, %4 mm off the surface")
      .arg(u.contour)
      .arg(u.first_point + 1)
      .arg(u.last_point + 1)
      .arg(u.distance_mm, 0, 'f', 1);
}

std::vector<vspring::SetAside> FitPanel::stretches_of(const vspring::FitReport& r) {
  if (!r.set_aside.empty() || r.conflicts.empty()) return r.set_aside;
  std::vector<vspring::SetAside> out;
  for (const vspring::Conflict& c : r.conflicts) {
    const int other = c.downweighted == c.contour_a ? c.contour_b : c.contour_a;
    auto it = std::find_if(out.begin(), out.end(), [&](const vspring::SetAside& a) {
      return a.contour == c.downweighted && c.first_point <= a.last_point && c.last_point >= a.first_point;
    });
    if (it == out.end()) {
      vspring::SetAside a;
      a.contour = c.downweighted;
      a.index = c.downweighted_index;
      a.first_point = c.first_point;
      a.last_point = c.last_point;
      out.push_back(a);
      it = out.end() - 1;
    }
    it->first_point = std::min(it->first_point, c.first_point);
    it->last_point = std::max(it->last_point, c.last_point);
    it->max_gap_mm = std::max(it->max_gap_mm, c.gap_mm);
    if (std::find(it->against.begin(), it->against.end(), other) == it->against.end()) it->against.push_back(other);
  }
  for (vspring::SetAside& a : out) std::sort(a.against.begin(), a.against.end());
  return out;
}

void FitPanel::showConflicts(const std::vector<vspring::Conflict>& conflicts) {
  vspring::FitReport r;
  r.conflicts = conflicts;
  showStretches(r);
}

void FitPanel::showStretches(const vspring::FitReport& r) {
  syncing_ = true;
  conflicts_->clear();
  row_pairs_.clear();
  const std::vector<vspring::SetAside> aside = stretches_of(r);
  for (const vspring::SetAside& a : aside) {
    auto* item = new QListWidgetItem(setAsideText(a), conflicts_);
    // The pair to show for it: the largest conflict that down-weights this
    // stretch (conflicts are largest first), if any.
    int pair = -1;
    for (size_t i = 0; i < r.conflicts.size() && pair < 0; ++i) {
      const vspring::Conflict& c = r.conflicts[i];
      if (c.downweighted == a.contour && c.first_point <= a.last_point && c.last_point >= a.first_point) pair = static_cast<int>(i);
    }
    item->setData(Qt::UserRole, pair);
    item->setData(Qt::UserRole + 1, a.contour);
    item->setData(Qt::UserRole + 2, a.first_point);
    item->setData(Qt::UserRole + 3, a.last_point);
    row_pairs_.push_back(pair);
    QStringList ids;
    for (int id : a.against) ids << QString::number(id);
    QString tip = tr("Points %1–%2 of contour %3 count less in the fit: where it crosses contour(s) %4 the two pass up "
                     "to %5 mm apart, more than their uncertainties allow, and the others agree with them.")
                      .arg(a.first_point + 1)
                      .arg(a.last_point + 1)
                      .arg(a.contour)
                      .arg(ids.join(", "))
                      .arg(a.max_gap_mm, 0, 'f', 1);
    QStringList pairs;
    for (const vspring::Conflict& c : r.conflicts)
      if (c.downweighted == a.contour && c.first_point <= a.last_point && c.last_point >= a.first_point) pairs << conflictText(c);
    if (!pairs.isEmpty()) tip += "\n" + pairs.join("\n");
    item->setToolTip(tip + "\n" + tr("Click to select the contours and show the stretch."));
  }
  for (const vspring::NotReached& u : r.not_reached) {
    auto* item = new QListWidgetItem(notReachedText(u), conflicts_);
    item->setData(Qt::UserRole, -1);
    item->setData(Qt::UserRole + 1, u.contour);
    item->setData(Qt::UserRole + 2, u.first_point);
    item->setData(Qt::UserRole + 3, u.last_point);
    item->setForeground(QColor(0xc0, 0x70, 0x00));
    row_pairs_.push_back(-1);
    item->setToolTip(tr("Nothing contradicts points %1–%2 of contour %3, yet the surface passes up to %4 mm from them: %5.")
                         .arg(u.first_point + 1)
                         .arg(u.last_point + 1)
                         .arg(u.contour)
                         .arg(u.distance_mm, 0, 'f', 1)
                         .arg(QString::fromStdString(u.cause)));
  }
  const int rows = conflicts_->count();
  conflicts_box_->setTitle(rows == 0 ? tr("Conflicts") : tr("Conflicts (%1)").arg(rows));
  no_conflicts_->setVisible(rows == 0);
  conflicts_->setVisible(rows > 0);
  conflict_rows_width_ = -1;
  fitConflictRows();
  syncing_ = false;
}

void FitPanel::setCurrentConflict(int index) {
  syncing_ = true;
  // The row that shows conflict `index` (several pairs may share a row).
  int row = -1;
  for (size_t i = 0; index >= 0 && i < row_pairs_.size() && row < 0; ++i)
    if (row_pairs_[i] == index) row = static_cast<int>(i);
  if (row < 0 && index >= 0 && index < static_cast<int>(row_pairs_.size()) && row_pairs_[static_cast<size_t>(index)] < 0) row = -1;
  if (row < 0) {
    conflicts_->setCurrentRow(-1);
    conflicts_->clearSelection();
  } else {
    conflicts_->setCurrentRow(row);
  }
  syncing_ = false;
}

void FitPanel::fitConflictRows() {
  // QListView sizes items as one line whatever its word wrap: give each item
  // the height of its text wrapped at the list's width, and the list the
  // height of its first kConflictRows rows (no blank space, no cut text).
  const int n = conflicts_->count();
  conflict_rows_width_ = conflicts_->width();
  if (n == 0) return;
  const QStyle* st = conflicts_->style();
  int width = conflicts_->width() - 2 * conflicts_->frameWidth();
  if (n > kConflictRows) width -= st->pixelMetric(QStyle::PM_ScrollBarExtent, nullptr, conflicts_);
  const int margin = 2 * (st->pixelMetric(QStyle::PM_FocusFrameHMargin, nullptr, conflicts_) + 1) + 2;
  const QFontMetrics fm(conflicts_->font());
  int total = 0;
  for (int i = 0; i < n; ++i) {
    QListWidgetItem* item = conflicts_->item(i);
    const QRect text = fm.boundingRect(QRect(0, 0, std::max(width - margin, 40), 1 << 20),
                                       Qt::AlignLeft | Qt::TextWordWrap, item->text());
    const int h = text.height() + 6;
    item->setSizeHint(QSize(std::max(width, 40), h));
    if (i < kConflictRows) total += h;
  }
  conflicts_->setFixedHeight(total + 2 * conflicts_->frameWidth());
}

bool FitPanel::eventFilter(QObject* watched, QEvent* event) {
  if (watched == conflicts_ && event->type() == QEvent::Resize && conflicts_->width() != conflict_rows_width_)
    fitConflictRows();
  return QWidget::eventFilter(watched, event);
}

}  // namespace trusmesh::studio

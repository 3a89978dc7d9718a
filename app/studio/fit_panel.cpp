#include "app/studio/fit_panel.h"

#include "app/studio/fit_worker.h"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSlider>
#include <QSpinBox>
#include <QVBoxLayout>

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
  rrow->addWidget(quads_, 1);
  sf->addRow(tr("Resolution"), rrow);
  normal_ = spring_spin(settings, tr("α: normal V-spring (curvature equalising), Eqs. 1–2"));
  normal_->setObjectName("fitNormal");
  tangential_ = spring_spin(settings, tr("β: tangential spring (even vertex spacing), Eqs. 3–4"));
  tangential_->setObjectName("fitTangential");
  external_ = spring_spin(settings, tr("γ: external springs pulling the surface to the contours, Eqs. 5–7"));
  external_->setObjectName("fitExternal");
  sf->addRow(tr("Normal spring"), normal_);
  sf->addRow(tr("Tangential spring"), tangential_);
  sf->addRow(tr("External spring"), external_);
  defaults_ = new QPushButton(tr("Defaults"), settings);
  defaults_->setObjectName("fitDefaults");
  defaults_->setToolTip(tr("Reset the fit settings to the defaults (undoable)"));
  auto* drow = new QHBoxLayout;
  drow->addWidget(defaults_);
  drow->addStretch();
  sf->addRow(drow);
  layout->addWidget(settings);

  // Surface numbers
  auto* surface = new QGroupBox(tr("Surface"), this);
  auto* rf = new QFormLayout(surface);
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
  time_->setWordWrap(true);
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
  support_ = new QCheckBox(tr("Colour by support (mm to nearest contour)"), surface);
  support_->setObjectName("fitSupport");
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
  for (QDoubleSpinBox* s : {normal_, tangential_, external_})
    connect(s, qOverload<double>(&QDoubleSpinBox::valueChanged), this, &FitPanel::edited);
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
    setSettings(o);
    emit settingsEdited(o);
  });
  connect(next_, &QPushButton::clicked, this, &FitPanel::nextPlaneRequested);
  connect(converge_, &QPushButton::clicked, this, &FitPanel::convergenceRequested);
  connect(show_surface_, &QCheckBox::toggled, this, &FitPanel::surfaceVisibilityChanged);
  connect(support_, &QCheckBox::toggled, this, &FitPanel::supportColoringChanged);
  connect(outline_, &QCheckBox::toggled, this, &FitPanel::outlineVisibilityChanged);
  connect(opacity_, &QSlider::valueChanged, this, [this](int v) { emit opacityChanged(v / 100.0); });

  setSettings(vspring::FitOptions{});
  showNothing(tr("Draw at least 2 contours (on different planes) to fit a surface."));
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
  return o;
}

void FitPanel::edited() {
  if (syncing_) return;
  const vspring::FitOptions o = settings(shown_);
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

}  // namespace trusmesh::studio

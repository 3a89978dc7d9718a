#include "app/studio/panels/contour_panel.h"

#include "app/studio/views/colors.h"
#include "core/session/contour_list.h"

#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QItemSelectionModel>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSlider>
#include <QTableWidget>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

namespace trusmesh::studio {

namespace {
constexpr int kSteps = 1000;
enum Column { kShow, kId, kType, kLength, kPlane, kPoints, kColumns };  // the plane before the points: seen in a narrow panel
}  // namespace

ContourPanel::ContourPanel(SliceCoordinator* coordinator, SessionModel* model, QWidget* parent)
    : QWidget(parent), coord_(coordinator), model_(model) {
  auto* layout = new QVBoxLayout(this);

  auto* contours = new QGroupBox(tr("Contours"), this);
  auto* cl = new QVBoxLayout(contours);
  table_ = new QTableWidget(0, kColumns, contours);
  table_->setHorizontalHeaderLabels({tr("Show"), tr("Id"), tr("Type"), tr("Length (mm)"), tr("Plane"), tr("Points")});
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::SingleSelection);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->verticalHeader()->setVisible(false);
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  table_->setWordWrap(false);
  table_->setFocusPolicy(Qt::ClickFocus);
  cl->addWidget(table_);
  auto* buttons = new QHBoxLayout;
  delete_button_ = new QPushButton(tr("Delete"), contours);
  delete_button_->setToolTip(tr("Delete the selected contour (Del)"));
  auto* show_all = new QPushButton(tr("Show all"), contours);
  buttons->addWidget(delete_button_);
  buttons->addWidget(show_all);
  buttons->addStretch();
  cl->addLayout(buttons);
  layout->addWidget(contours, 1);

  auto* display = new QGroupBox(tr("Display"), this);
  auto* form = new QFormLayout(display);
  window_slider_ = new QSlider(Qt::Horizontal, display);
  level_slider_ = new QSlider(Qt::Horizontal, display);
  for (QSlider* s : {window_slider_, level_slider_}) s->setRange(0, kSteps);
  window_spin_ = new QDoubleSpinBox(display);
  level_spin_ = new QDoubleSpinBox(display);
  for (QDoubleSpinBox* s : {window_spin_, level_spin_}) {
    s->setDecimals(2);
    s->setRange(-1e9, 1e9);
    s->setKeyboardTracking(false);
  }
  window_spin_->setMinimum(1e-6);
  auto* wrow = new QHBoxLayout;
  wrow->addWidget(window_slider_, 1);
  wrow->addWidget(window_spin_);
  auto* lrow = new QHBoxLayout;
  lrow->addWidget(level_slider_, 1);
  lrow->addWidget(level_spin_);
  form->addRow(tr("Window"), wrow);
  form->addRow(tr("Level"), lrow);
  auto* wl_buttons = new QHBoxLayout;
  auto* auto_button = new QPushButton(tr("Auto (Ctrl+J)"), display);
  auto* reset_button = new QPushButton(tr("Reset"), display);
  wl_buttons->addWidget(auto_button);
  wl_buttons->addWidget(reset_button);
  wl_buttons->addStretch();
  form->addRow(wl_buttons);
  layout->addWidget(display);

  connect(delete_button_, &QPushButton::clicked, this, &ContourPanel::deleteRequested);
  connect(auto_button, &QPushButton::clicked, this, &ContourPanel::autoRequested);
  connect(reset_button, &QPushButton::clicked, this, &ContourPanel::resetRequested);
  connect(show_all, &QPushButton::clicked, this, [this] {
    for (const Contour& c : model_->session().contours) model_->setVisible(c.id, true);
  });
  connect(table_, &QTableWidget::itemSelectionChanged, this, [this] {
    if (rebuilding_) return;
    const auto rows = table_->selectionModel()->selectedRows();
    if (rows.isEmpty()) return;
    const auto* item = table_->item(rows.front().row(), kId);
    if (item) model_->select(item->data(Qt::UserRole).toInt());
  });
  connect(table_, &QTableWidget::itemChanged, this, [this](QTableWidgetItem* item) {
    if (rebuilding_ || item->column() != kShow) return;
    const int id = item->data(Qt::UserRole).toInt();
    model_->setVisible(id, item->checkState() == Qt::Checked);
  });
  connect(window_slider_, &QSlider::valueChanged, this, &ContourPanel::slidersMoved);
  connect(level_slider_, &QSlider::valueChanged, this, &ContourPanel::slidersMoved);
  connect(window_spin_, qOverload<double>(&QDoubleSpinBox::valueChanged), this, &ContourPanel::spinsEdited);
  connect(level_spin_, qOverload<double>(&QDoubleSpinBox::valueChanged), this, &ContourPanel::spinsEdited);

  connect(model_, &SessionModel::contoursChanged, this, &ContourPanel::rebuild);
  connect(model_, &SessionModel::selectionChanged, this, &ContourPanel::syncSelection);
  connect(coord_, &SliceCoordinator::volumeChanged, this, [this] {
    rebuild();
    syncWindowLevel();
  });
  connect(coord_, &SliceCoordinator::windowLevelChanged, this, &ContourPanel::syncWindowLevel);
  rebuild();
  syncWindowLevel();
}

int ContourPanel::rowOf(int id) const {
  for (int r = 0; r < table_->rowCount(); ++r)
    if (table_->item(r, kId) && table_->item(r, kId)->data(Qt::UserRole).toInt() == id) return r;
  return -1;
}

void ContourPanel::rebuild() {
  rebuilding_ = true;
  const VoxelGrid* grid = coord_->volume() ? &coord_->volume()->grid : nullptr;
  const auto rows = contour_rows(model_->session(), grid, model_->hidden());
  table_->setRowCount(static_cast<int>(rows.size()));
  for (int r = 0; r < static_cast<int>(rows.size()); ++r) {
    const ContourRow& row = rows[static_cast<std::size_t>(r)];
    auto* show = new QTableWidgetItem;
    show->setFlags(Qt::ItemIsEnabled | Qt::ItemIsUserCheckable | Qt::ItemIsSelectable);
    show->setCheckState(row.visible ? Qt::Checked : Qt::Unchecked);
    show->setData(Qt::UserRole, row.id);
    table_->setItem(r, kShow, show);
    auto* id = new QTableWidgetItem(QString::number(row.id));
    id->setData(Qt::UserRole, row.id);
    const auto c = contour_color(row.id);
    id->setBackground(QColor::fromRgbF(c[0], c[1], c[2]));
    id->setForeground(Qt::black);
    table_->setItem(r, kId, id);
    table_->setItem(r, kType, new QTableWidgetItem(row.closed ? tr("closed") : tr("open")));
    auto* len = new QTableWidgetItem(QString::number(row.length_mm, 'f', 1));
    len->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
    table_->setItem(r, kLength, len);
    auto* pts = new QTableWidgetItem(QString::number(static_cast<qulonglong>(row.points)));
    pts->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
    table_->setItem(r, kPoints, pts);
    // The kind ("axial", "oblique") in the cell; origin and normal in its tooltip.
    const QString plane = QString::fromStdString(row.plane);
    auto* plane_item = new QTableWidgetItem(plane.section(' ', 0, 0, QString::SectionSkipEmpty));
    plane_item->setToolTip(plane);
    table_->setItem(r, kPlane, plane_item);
  }
  rebuilding_ = false;
  syncSelection();
  delete_button_->setEnabled(model_->selected() != 0);
}

void ContourPanel::syncSelection() {
  rebuilding_ = true;
  const int r = rowOf(model_->selected());
  if (r < 0) {
    table_->clearSelection();
  } else if (model_->selection().size() <= 1) {
    table_->selectRow(r);
    table_->scrollToItem(table_->item(r, kId));
  } else {
    // Several (a fit conflict's two): the rows of all, the primary one current.
    // The selection model takes them whatever the table's single-selection
    // mode (which is for clicks).
    QItemSelection rows;
    for (int id : model_->selection()) {
      const int k = rowOf(id);
      if (k >= 0) rows.select(table_->model()->index(k, 0), table_->model()->index(k, kColumns - 1));
    }
    QItemSelectionModel* sm = table_->selectionModel();
    sm->setCurrentIndex(table_->model()->index(r, kId), QItemSelectionModel::NoUpdate);
    sm->select(rows, QItemSelectionModel::ClearAndSelect);
    table_->scrollToItem(table_->item(r, kId));
  }
  delete_button_->setEnabled(model_->selected() != 0);
  rebuilding_ = false;
}

void ContourPanel::syncWindowLevel() {
  const QSignalBlocker b1(window_slider_), b2(level_slider_), b3(window_spin_), b4(level_spin_);
  const auto [lo, hi] = coord_->intensityLimits();
  const double r = coord_->intensityRange();
  const WindowLevel& wl = coord_->windowLevel();
  window_slider_->setValue(static_cast<int>(std::lround(std::clamp(wl.window / (2 * r), 0.0, 1.0) * kSteps)));
  level_slider_->setValue(static_cast<int>(std::lround(std::clamp((wl.level - (lo - 0.5 * r)) / (2 * r), 0.0, 1.0) * kSteps)));
  window_spin_->setValue(wl.window);
  level_spin_->setValue(wl.level);
}

void ContourPanel::slidersMoved() {
  const auto [lo, hi] = coord_->intensityLimits();
  (void)hi;
  const double r = coord_->intensityRange();
  WindowLevel wl;
  wl.set_window(2 * r * window_slider_->value() / kSteps, 1e-3 * r);
  wl.level = lo - 0.5 * r + 2 * r * level_slider_->value() / kSteps;
  coord_->setWindowLevel(wl);
}

void ContourPanel::spinsEdited() {
  WindowLevel wl;
  wl.set_window(window_spin_->value(), 1e-6);
  wl.level = level_spin_->value();
  coord_->setWindowLevel(wl);
}

}  // namespace trusmesh::studio

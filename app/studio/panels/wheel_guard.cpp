#include "app/studio/panels/wheel_guard.h"

#include <QAbstractSlider>
#include <QAbstractSpinBox>
#include <QComboBox>
#include <QEvent>
#include <QObject>
#include <QWidget>

namespace trusmesh::studio {
namespace {

class WheelGuard : public QObject {
 public:
  using QObject::QObject;

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override {
    if (event->type() == QEvent::Wheel) {
      auto* w = qobject_cast<QWidget*>(watched);
      if (w && !w->hasFocus()) {
        // Not delivered to the widget, and not accepted: QApplication hands
        // the wheel to the parent, so the panel's scroll area scrolls.
        event->ignore();
        return true;
      }
    }
    return QObject::eventFilter(watched, event);
  }
};

}  // namespace

void guard_wheel(QWidget* root) {
  auto* guard = new WheelGuard(root);
  auto protect = [guard](QWidget* w) {
    w->setFocusPolicy(Qt::StrongFocus);
    w->installEventFilter(guard);
  };
  for (QAbstractSpinBox* w : root->findChildren<QAbstractSpinBox*>()) protect(w);
  for (QAbstractSlider* w : root->findChildren<QAbstractSlider*>()) {
    // A scroll bar is a slider that should scroll with the wheel.
    if (w->inherits("QScrollBar")) continue;
    protect(w);
  }
  for (QComboBox* w : root->findChildren<QComboBox*>()) protect(w);
}

}  // namespace trusmesh::studio

// app/studio/panels/wheel_guard.h — spin boxes, sliders and combo boxes in the
// studio's panels take the mouse wheel only when they have the keyboard
// focus (a click or Tab gives it): a wheel turned to scroll a panel scrolls
// the panel, never the value under the cursor (which would make an undo step
// and a refit per notch, silently).
#pragma once

class QWidget;

namespace trusmesh::studio {

/// Guards every QAbstractSpinBox, QAbstractSlider and QComboBox below
/// `root` (now there): Qt::StrongFocus, and an unfocused one passes the
/// wheel on to its parent (the scroll area).
void guard_wheel(QWidget* root);

}  // namespace trusmesh::studio

// core/tools/studio_tool.h — the studio's interaction modes and the one place that
// maps the current mode and a mouse button to the tool that handles the
// gesture (ITK-SNAP's SliceViewDelegateChain). The tools themselves:
// core/tools/navigation_tool.h, core/tools/drawing_tool.h, core/tools/window_level.h. No Qt.
#pragma once

namespace trusmesh {

enum class MouseButton { Left, Middle, Right };

/// Shift and Ctrl held during a gesture.
struct KeyModifiers {
  bool shift = false;
  bool ctrl = false;
};

/// The studio's interaction modes (explicit: contrast or drawing never
/// change by accident when the user means to move the slice).
enum class StudioTool { Navigate, Draw, WindowLevel };

/// The tool that handles a gesture: the mode's tool takes the left button;
/// navigation takes everything else (the fallback), so zoom and pan work in
/// every mode.
StudioTool tool_for_button(StudioTool mode, MouseButton button);

}  // namespace trusmesh

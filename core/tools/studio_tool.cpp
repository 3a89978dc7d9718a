#include "core/tools/studio_tool.h"

namespace trusmesh {

StudioTool tool_for_button(StudioTool mode, MouseButton button) {
  return button == MouseButton::Left ? mode : StudioTool::Navigate;
}

}  // namespace trusmesh

#include "app/studio/views/slice_coordinator.h"

namespace trusmesh::studio {

void SliceCoordinator::setVolume(std::shared_ptr<const Volume> volume) {
  volume_ = std::move(volume);
  range_ = volume_ ? volume_->range() : std::pair<float, float>{0.0f, 255.0f};
  if (volume_) plane_ = default_plane(volume_->grid);
  emit volumeChanged();
  emit planeChanged();
}

void SliceCoordinator::setPlane(const SlicePlane& plane) {
  plane_ = plane;
  emit planeChanged();
}

void SliceCoordinator::setWindowLevel(const WindowLevel& wl) {
  if (wl.window == wl_.window && wl.level == wl_.level) return;
  wl_ = wl;
  emit windowLevelChanged();
}

void SliceCoordinator::setSpeckle(SpeckleFilter f) {
  if (f == speckle_) return;
  speckle_ = f;
  emit speckleChanged();
}

void SliceCoordinator::setInteracting(bool on) {
  if (on == interacting_) return;
  interacting_ = on;
  emit interactionChanged(on);
}

void SliceCoordinator::setTool(Tool t) {
  if (t == tool_) return;
  tool_ = t;
  emit toolChanged(t);
}

}  // namespace trusmesh::studio

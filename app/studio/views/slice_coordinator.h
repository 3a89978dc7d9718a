// app/studio/views/slice_coordinator.h — the one plane, window/level, speckle
// filter and volume state that the 2D and 3D views share. Views observe it and never call each
// other (ITK-SNAP's SliceWindowCoordinator); tools change it through setters.
#pragma once

#include "core/tools/navigation_tool.h"
#include "core/geometry/slice_plane.h"
#include "core/geometry/volume.h"
#include "core/tools/window_level.h"
#include "io/speckle.h"

#include <QObject>

#include <memory>

namespace trusmesh::studio {

/// The interaction mode of the 2D view (core/tools/navigation_tool.h).
using Tool = trusmesh::StudioTool;

class SliceCoordinator : public QObject {
  Q_OBJECT
 public:
  explicit SliceCoordinator(QObject* parent = nullptr) : QObject(parent) {}

  const std::shared_ptr<const Volume>& volume() const { return volume_; }
  /// Replaces the volume; the plane resets to its default_plane().
  void setVolume(std::shared_ptr<const Volume> volume);

  const SlicePlane& plane() const { return plane_; }
  void setPlane(const SlicePlane& plane);

  const WindowLevel& windowLevel() const { return wl_; }
  void setWindowLevel(const WindowLevel& wl);
  /// The volume's intensity range (max - min; 255 without a volume).
  double intensityRange() const { return range_.second - range_.first > 0 ? range_.second - range_.first : 255.0; }
  std::pair<float, float> intensityLimits() const { return range_; }

  /// The speckle reduction of the 2D slice on screen (View > Speckle
  /// reduction, io/speckle.h; saved in the session's display settings).
  SpeckleFilter speckle() const { return speckle_; }
  void setSpeckle(SpeckleFilter f);

  /// True while the user drags (the 3D view then throttles its renders).
  bool interacting() const { return interacting_; }
  void setInteracting(bool on);

  Tool tool() const { return tool_; }
  void setTool(Tool t);

 signals:
  void volumeChanged();
  void planeChanged();
  void windowLevelChanged();
  void speckleChanged();
  void interactionChanged(bool interacting);
  void toolChanged(trusmesh::StudioTool tool);

 private:
  std::shared_ptr<const Volume> volume_;
  std::pair<float, float> range_{0.0f, 255.0f};
  SlicePlane plane_;
  WindowLevel wl_;
  SpeckleFilter speckle_ = SpeckleFilter::off;
  bool interacting_ = false;
  Tool tool_ = Tool::Navigate;
};

}  // namespace trusmesh::studio

// app/studio/export_actions.h — the studio's File menu exports and imports:
//   - Export Mesh: the fitted surface as STL (binary), OBJ, PLY or VTP at a
//     chosen refinement level, world mm in LPS or RAS (the space stated in
//     the file's header/comment the way 3D Slicer reads it), checked first
//     with the logic of `trusmesh check` (watertight, no self-intersections)
//     and refused with the reason otherwise;
//   - Export Label Map: the enclosed volume voxelised on the loaded image's
//     grid (NRRD or NIfTI, the image's origin, spacing and direction);
//   - Save Screenshot of the 2D / 3D view (PNG);
//   - Import / Export 3D Slicer markups curves (.mrk.json).
// The surface is the live fit's final surface when that is the fit of the
// session as it is at the chosen level (LiveFit::fittedOutcome); otherwise
// it is fitted here, off the GUI thread, exactly as `trusmesh fit` fits the
// session (its "fit" options, the chosen level): the export may use another
// level than the live fit, or run while the live fit is still working. Every write is atomic (io/atomic_file.h):
// a refused, failed or cancelled export leaves the disk as it was.
// The menu actions open dialogs; the public functions below are what they
// call once the user has chosen (tests and the command line call them too).
#pragma once

#include "core/mesh_check.h"
#include "core/session.h"
#include "core/voxelize.h"
#include "io/space.h"
#include "vspring/mesh.h"

#include <QFutureWatcher>
#include <QObject>
#include <QPointer>
#include <QString>

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>

class QAction;
class QProgressDialog;

namespace trusmesh::studio {

class MainWindow;

// ---- the parts without Qt (tested directly) -----------------------------------

/// How the mesh is exported.
struct MeshExportOptions {
  int levels = 1;                    ///< Catmull–Clark levels of the exported surface (0..3)
  io::Space space = io::Space::LPS;  ///< coordinates written in LPS (DICOM/ITK) or RAS (Slicer's frame)
};

/// Why a surface with this check may not be exported ("" if it may): the
/// `trusmesh check` criteria, e.g. "the surface is not watertight (12
/// boundary edges, 0 non-manifold edges, Euler characteristic 1)" or "the
/// surface intersects itself (3 pairs of triangles)".
std::string export_refusal(const MeshCheck& check);

/// The mesh with its coordinates in `space` (RAS: x and y negated, a
/// rotation, so the faces stay outward).
vspring::QuadMesh mesh_in_space(const vspring::QuadMesh& mesh, io::Space space);

/// The header/comment of an exported mesh: "trusmesh studio VERSION, world
/// RAS mm, SPACE=RAS" (see io::header_with_space).
std::string export_header(io::Space space);

/// What one export job did (run off the GUI thread; never throws).
struct ExportJobResult {
  bool ok = false;
  bool cancelled = false;
  bool refused = false;        ///< the surface failed its check: nothing written
  std::string message;         ///< the error or refusal, or a summary of what was written
  MeshCheck check;             ///< of the exported surface (if fitted)
  long labelled_voxels = 0;    ///< label map: voxels inside
};

/// Called with progress in [0, 1]; return false to cancel.
using JobProgress = std::function<bool(double fraction)>;

/// Fits the session's contours with its fit options at `options.levels`
/// (vspring::fit_contours, as `trusmesh fit --levels`), checks the surface
/// and, if it passes, writes it to `path` (format by extension). `fitted`,
/// if given, is that fit already made (the live fit's final surface, when
/// its contours, settings and level are the session's): it is used as is.
ExportJobResult export_mesh_job(const Session& session, const MeshExportOptions& options, const std::string& path,
                                const JobProgress& progress = {},
                                const std::optional<vspring::QuadMesh>& fitted = std::nullopt);

/// Fits as above at the session's levels (or takes `fitted`), checks the
/// surface and writes the enclosed voxels of `grid` (1 inside, 0 outside;
/// uint8) to `path` (.nrrd, .nii, .nii.gz) with the grid's geometry.
ExportJobResult export_label_job(const Session& session, const VoxelGrid& grid, const std::string& path,
                                 const JobProgress& progress = {},
                                 const std::optional<vspring::QuadMesh>& fitted = std::nullopt);

// ---- the studio's actions -------------------------------------------------------

class ExportActions : public QObject {
  Q_OBJECT
 public:
  /// Creates the actions (objectNames "exportMesh", "exportLabelMap",
  /// "screenshot2D", "screenshot3D", "importMarkups", "exportMarkups") and
  /// puts them in the window's File menu, before Quit.
  explicit ExportActions(MainWindow* window);
  ~ExportActions() override;

  enum class View { Slice2D, Volume3D };

  /// Starts a mesh export (fit in a worker thread, progress dialog with
  /// Cancel); finished() follows. Returns false (and shows why) if it could
  /// not start: an unsupported extension, a folder that does not exist, an
  /// export already running.
  bool exportMesh(const QString& path, const MeshExportOptions& options);
  /// Starts a label map export on the loaded image's grid; finished() follows.
  bool exportLabelMap(const QString& path);
  /// Writes a PNG of one view, as it is on screen. Synchronous.
  bool saveScreenshot(View view, const QString& path);
  /// Adds the curves of a Slicer markups file to the session as contours
  /// (one undo step). The file's coordinate system (LPS or RAS) is honoured.
  bool importMarkups(const QString& path);
  /// Writes the session's contours as Slicer markups curves in `space`.
  bool exportMarkups(const QString& path, io::Space space);

  bool isBusy() const { return busy_; }
  /// The last error, refusal or success message.
  QString lastMessage() const { return last_message_; }

 signals:
  /// An export started by exportMesh / exportLabelMap ended (ok = written).
  void finished(bool ok, const QString& message);

 private:
  void chooseMesh();
  void chooseLabelMap();
  void chooseScreenshot(View view);
  void chooseImportMarkups();
  void chooseExportMarkups();
  bool start(const QString& what, std::function<ExportJobResult(const JobProgress&)> job);
  void jobDone();
  void fail(const QString& text);
  void report(const QString& text);
  QAction* make(const char* name, const QString& text, std::function<void()> fn);

  MainWindow* window_;
  QFutureWatcher<ExportJobResult>* watcher_ = nullptr;
  QPointer<QProgressDialog> progress_;
  std::shared_ptr<std::atomic<bool>> cancel_;
  QString job_what_;
  QString last_message_;
  bool busy_ = false;
};

}  // namespace trusmesh::studio

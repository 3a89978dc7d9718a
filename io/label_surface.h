// io/label_surface.h — the surface of a label map (NIfTI, MetaImage, NRRD)
// as a watertight triangle mesh in world LPS mm: the real-anatomy ground
// truth for fitting studies (../shared/data/msd-prostate-labels).
#pragma once

#include "io/atomic_file.h"
#include "vspring/mesh.h"

#include <string>

namespace trusmesh::io {

/// The surface of the region label > 0 of a label image, world (LPS) mm.
///
/// Steps: read (ITK; .nii/.nii.gz, .mha/.mhd, .nrrd/.nhdr), binarise label >
/// 0 to 1.0f, resample with linear interpolation onto a `voxel_mm` isotropic
/// grid aligned with the image axes (same direction matrix) that covers the
/// label's bounding box plus a margin (so a label touching the image border
/// is still closed, and thick slices do not make the surface blocky),
/// Gaussian-smooth with `smoothing_sigma_mm` (physical units: recursive
/// Gaussian on the isotropic grid; 0 = no smoothing), extract the 0.5
/// iso-surface (vtkFlyingEdges3D) in index space and map each point to world
/// with the image's origin, direction and the grid spacing (VTK image data
/// carry no direction), keep the largest connected component, merge points,
/// keep triangles only, drop unused vertices and orient outward (positive
/// signed volume; flipped otherwise, as for a direction matrix with
/// determinant -1).
///
/// The result is a closed 2-manifold (Euler 2 for a gland without handles)
/// whose enclosed volume is close to the label's voxel-count volume (the
/// smoothing shrinks convex parts by about sigma^2 / R). Throws FileError
/// (path, problem) for a missing or unreadable file, an image that is not 3D,
/// a label with no voxel > 0, bad parameters, or no surface at level 0.5.
vspring::TriMesh label_surface(const std::string& nifti_path, double smoothing_sigma_mm = 1.5,
                               double voxel_mm = 1.0);

/// Volume of the region label > 0, mm^3: number of such voxels times the
/// voxel volume (the product of the spacings). Throws FileError like
/// label_surface.
double label_volume_mm3(const std::string& nifti_path);

}  // namespace trusmesh::io

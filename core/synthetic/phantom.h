// core/synthetic/phantom.h — ground truth: a synthetic 3D transrectal ultrasound (TRUS)
// volume of a prostate-like gland whose true surface is known exactly.
//
// The gland is a smooth star-shaped surface varied by a seed (size, posterior
// flattening, apex taper, median-lobe bulge, left-right asymmetry; 20–80 mL).
// The volume is what a rotating side-fire TRUS probe in the rectum would
// show: beams radiate from the probe's axis, which lies posterior (+y) of the
// gland; the image grid is the probe's frame (i lateral, j from anterior to
// posterior = towards the probe, k along the probe axis), tilted against the
// anatomy (a non-identity direction matrix) and placed at a non-zero origin.
// The picture: multiplicative Rayleigh speckle, a hypoechoic, mildly
// textured gland in brighter periprostatic tissue, a capsule echo as strong
// as the beam meets the surface head-on (|cos|), depth attenuation, a few
// calcifications with acoustic shadows, sectors of the boundary that fade
// out (isoechoic, no capsule echo), the bladder above the base, the probe's
// footprint with its near-field band, and black outside the imaged fan.
//
// World coordinates: LPS mm (+x left, +y posterior, +z superior). No ITK or
// VTK here; io/ writes the results (see `trusmesh phantom`).
//
// The parts: core/synthetic/phantom_shape.h (the gland), core/synthetic/phantom_options.h (every
// setting), core/synthetic/phantom_scene.h (grid, probe, fan, invisible parts),
// core/synthetic/phantom_image.h (the volume), core/synthetic/phantom_session.h (the demo
// session), core/synthetic/phantom_metadata.h (what the session records about the
// phantom), core/synthetic/phantom_visibility.h (where the boundary can be made out).
// This header includes them all and makes the whole phantom.
#pragma once

#include "core/synthetic/phantom_image.h"
#include "core/synthetic/phantom_metadata.h"
#include "core/synthetic/phantom_options.h"
#include "core/synthetic/phantom_scene.h"
#include "core/synthetic/phantom_session.h"
#include "core/synthetic/phantom_shape.h"
#include "core/synthetic/phantom_visibility.h"
#include "core/session/session.h"
#include "core/geometry/volume.h"
#include "core/geometry/voxelize.h"
#include "vspring/mesh.h"

#include <cstdint>
#include <vector>

namespace trusmesh {

/// A whole phantom with its ground truth.
struct Phantom {
  PhantomOptions options;
  PhantomShape shape;
  PhantomScene scene;
  Volume volume;                      ///< samples 0..255 on scene.grid
  vspring::TriMesh truth;             ///< shape_mesh(shape.star(), options.mesh_resolution), world mm, watertight
  std::vector<std::uint8_t> label;    ///< voxelize(truth, scene.grid): 1 inside
  Session session;                    ///< phantom_demo_session(...)
  PhantomMetadata metadata;           ///< phantom_metadata(shape, scene, options): the session's "phantom" field (io/phantom_metadata_json.h)
  double seconds = 0;                 ///< wall time of make_phantom
};

/// Shape, scene, volume, truth mesh, label map and demo session for
/// `options`. Throws std::invalid_argument for spacing outside [0.1, 2] mm,
/// threads < 1 or other out-of-range options.
Phantom make_phantom(const PhantomOptions& options = {});

}  // namespace trusmesh

// core/synthetic/phantom_image.h — the phantom's TRUS-like volume: multiplicative
// Rayleigh speckle, a hypoechoic, mildly textured gland in brighter
// periprostatic tissue, a capsule echo as strong as the beam meets the
// surface head-on (|cos|), depth attenuation, calcifications with acoustic
// shadows, faded sectors of the boundary (isoechoic, no capsule echo), the
// bladder above the base, the probe's footprint with its near-field band, and
// black outside the imaged fan. The image model is described in
// phantom_image.cpp. Part of the TRUS phantom (core/synthetic/phantom.h).
#pragma once

#include "core/synthetic/phantom_options.h"
#include "core/synthetic/phantom_scene.h"
#include "core/synthetic/phantom_shape.h"
#include "core/geometry/volume.h"

namespace trusmesh {

/// The TRUS-like volume (samples 0..255, already rounded: file_type UInt8)
/// on scene.grid. Deterministic; a few seconds at the default 0.35 mm.
Volume make_trus_volume(const PhantomShape& shape, const PhantomScene& scene, const PhantomOptions& options);
/// The same with the scene of phantom_scene(shape, options).
Volume make_trus_volume(const PhantomShape& shape, const PhantomOptions& options);

}  // namespace trusmesh

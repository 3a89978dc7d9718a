// core/synthetic/phantom.cpp — the whole phantom (core/synthetic/phantom.h): its parts are in
// core/synthetic/phantom_{shape,scene,image,session,metadata}.cpp.
#include "core/synthetic/phantom.h"

#include <chrono>

namespace trusmesh {

Phantom make_phantom(const PhantomOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  check_phantom_options(o);
  Phantom ph;
  ph.options = o;
  ph.shape = phantom_shape(o.seed, o.center);
  ph.scene = phantom_scene(ph.shape, o);
  ph.volume = make_trus_volume(ph.shape, ph.scene, o);
  ph.truth = shape_mesh(ph.shape.star(), o.mesh_resolution);
  ph.label = voxelize(ph.truth, ph.scene.grid);
  ph.session = phantom_demo_session(ph.shape, ph.scene, ph.truth, &ph.volume, o.demo_planes);
  ph.metadata = phantom_metadata(ph.shape, ph.scene, o);
  ph.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return ph;
}

}  // namespace trusmesh

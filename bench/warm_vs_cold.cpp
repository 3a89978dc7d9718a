// How far a warm-started fit (vspring::Solver) lands from a cold fit of the
// same contours (docs/method.md, "The start matters"): 12 partial-contour
// planes of the prostate-like shape added one by one, 6 seeds.
//   build/bench/warm_vs_cold
#include "core/session/session.h"
#include "core/synthetic/shapes.h"
#include "vspring/deform.h"
#include "vspring/validate.h"

#include <cmath>
#include <cstdio>

int main() {
  const vspring::TriMesh truth = trusmesh::shape_mesh(trusmesh::prostate_like_shape({10, -20, 35}), 64);
  for (unsigned seed = 1; seed <= 6; ++seed) {
    trusmesh::SampleOptions s;
    s.scheme = trusmesh::Scheme::ObliquePartial;
    s.count = 12;
    s.seed = seed;
    trusmesh::Session session;
    session.contours = trusmesh::sample_contours(truth, s);
    const auto cs = trusmesh::to_fit_input(session);
    vspring::Solver solver;
    std::vector<vspring::Contour> part;
    double worst = 0;
    std::printf("seed %u:", seed);
    for (const auto& c : cs) {
      part.push_back(c);
      if (part.size() < 3) continue;
      const double vw = vspring::mesh_stats(solver.fit(part).mesh).signed_volume_mm3;
      const double vc = vspring::mesh_stats(vspring::fit_contours(part).mesh).signed_volume_mm3;
      const double d = 100 * std::abs(vw / vc - 1);
      worst = std::max(worst, d);
      if (part.size() == 10 || part.size() == cs.size()) std::printf("  %zu contours: %.3f %%", part.size(), d);
    }
    std::printf("  worst (3+ contours): %.2f %%\n", worst);
  }
}

// core/synthetic/phantom_visibility.cpp — where the phantom's boundary is visible
// (core/synthetic/phantom_visibility.h).
#include "core/synthetic/phantom_visibility.h"

#include "core/synthetic/phantom_detail.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace trusmesh {

std::string BoundaryVisibility::why() const {
  if (visible) return "visible";
  std::string s;
  auto add = [&](const std::string& t) { s += (s.empty() ? "" : ", ") + t; };
  if (hidden_by & kHiddenOutsideFan) add("outside the imaged fan");
  if (hidden_by & kHiddenFaded) add("faded sector" + (sector.empty() ? std::string() : " (" + sector + ")"));
  if (hidden_by & kHiddenShadow) add("calcification shadow");
  if (hidden_by & kHiddenTangential) add("beam tangential to the boundary");
  return s.empty() ? "not visible" : s;
}

PhantomVisibility::PhantomVisibility(const PhantomShape& shape, const PhantomScene& scene, const PhantomOptions& options)
    : shape_(shape), scene_(scene), gamma_(options.display_gamma) {}

PhantomVisibility::PhantomVisibility(const PhantomMetadata& m)
    : shape_(metadata_shape(m)), scene_(metadata_scene(m)), gamma_(m.visibility->display_gamma) {}

BoundaryVisibility PhantomVisibility::at(const Eigen::Vector3d& p) const {
  BoundaryVisibility v;
  const Eigen::Vector3d C = shape_.center;
  Eigen::Vector3d d = p - C;
  d = d.norm() > 0 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::UnitZ();
  const double r = shape_.radius(d);
  v.boundary = C + r * d;
  v.normal = phantom_detail::shape_normal(shape_, d, r);
  // The image's weights at the boundary point (phantom_image.cpp: the beam
  // at a voxel is scene.beam_direction of it, the normal the radius table's).
  v.in_fan = scene_.in_fan(v.boundary, 1.0) && scene_.in_grid(v.boundary, 1.0);
  v.cos_incidence = std::abs(scene_.beam_direction(v.boundary).dot(v.normal));
  int sector = -1;
  v.sector_fade = scene_.fade(C, v.boundary, &sector);
  if (sector >= 0) v.sector = scene_.faded[static_cast<size_t>(sector)].name;
  v.tangential = scene_.tangential(v.cos_incidence);
  v.fade = scene_.boundary_fade(C, v.boundary, v.cos_incidence);
  v.transmission = scene_.transmission(v.boundary);
  const double shadow = std::pow(v.transmission, gamma_);
  v.contrast = v.in_fan ? (1.0 - v.fade) * shadow : 0.0;
  v.visible = v.in_fan && v.contrast >= kThreshold;
  if (v.visible) return v;
  if (!v.in_fan) v.hidden_by |= kHiddenOutsideFan;
  if (1.0 - v.sector_fade < kThreshold) v.hidden_by |= kHiddenFaded;
  if (1.0 - v.tangential < kThreshold) v.hidden_by |= kHiddenTangential;
  if (shadow < kThreshold) v.hidden_by |= kHiddenShadow;
  if (v.hidden_by == 0) {  // only together: every cause that takes part
    if (v.sector_fade > 0) v.hidden_by |= kHiddenFaded;
    if (v.tangential > 0) v.hidden_by |= kHiddenTangential;
    if (v.transmission < 1) v.hidden_by |= kHiddenShadow;
  }
  if (!(v.hidden_by & kHiddenFaded)) v.sector.clear();
  return v;
}

double PhantomVisibility::invisible_fraction(const vspring::TriMesh& m, double* hidden_by) const {
  const Eigen::Index nv = m.V.rows();
  if (nv == 0 || m.F.rows() == 0) throw std::invalid_argument("PhantomVisibility::invisible_fraction: empty surface");
  std::vector<double> area(static_cast<size_t>(nv), 0.0);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)).transpose(), b = m.V.row(m.F(f, 1)).transpose(),
                          c = m.V.row(m.F(f, 2)).transpose();
    const double third = (b - a).cross(c - a).norm() / 6.0;
    for (int k = 0; k < 3; ++k) area[static_cast<size_t>(m.F(f, k))] += third;
  }
  double total = 0, hidden = 0, by[4] = {0, 0, 0, 0};
  for (Eigen::Index i = 0; i < nv; ++i) {
    const double w = area[static_cast<size_t>(i)];
    total += w;
    const BoundaryVisibility v = at(m.V.row(i).transpose());
    if (v.visible) continue;
    hidden += w;
    for (int k = 0; k < 4; ++k)
      if (v.hidden_by & (1u << k)) by[k] += w;
  }
  if (hidden_by)
    for (int k = 0; k < 4; ++k) hidden_by[k] = total > 0 ? by[k] / total : 0.0;
  return total > 0 ? hidden / total : 0.0;
}

}  // namespace trusmesh

#include "core/geometry/plane_sampling.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace trusmesh {

namespace {

// The index interval [lo, hi] (real) of pixel i along a row where
// p + i * d stays in [a, b]; narrows lo/hi.
void narrow(double p, double d, double a, double b, double& lo, double& hi) {
  if (a > b) {  // an axis too short for the range (e.g. one voxel thick: no interior)
    hi = lo - 1;
    return;
  }
  if (d == 0) {
    if (!(p >= a && p <= b)) hi = lo - 1;
    return;
  }
  double t0 = (a - p) / d, t1 = (b - p) / d;
  if (t0 > t1) std::swap(t0, t1);
  lo = std::max(lo, t0);
  hi = std::min(hi, t1);
}

}  // namespace

void sample_plane_rows(const Volume& volume, const SlicePlane& plane, const SliceGrid& grid, int row_begin,
                       int row_end, float* out) {
  const Eigen::Matrix4d m = plane_to_index(volume.grid, plane);  // plane (u, v, w) mm -> continuous index
  const int nx = volume.grid.size[0], ny = volume.grid.size[1], nz = volume.grid.size[2];
  const int W = grid.width;
  const long sy = nx, sz = static_cast<long>(nx) * ny;
  const double ex = nx - 1, ey = ny - 1, ez = nz - 1;
  const float* data = volume.data.data();
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  // Index step per pixel along a row.
  const Eigen::Vector3d d = m.block<3, 1>(0, 0) * grid.spacing;

  for (int j = std::max(row_begin, 0); j < std::min(row_end, grid.height); ++j) {
    const Eigen::Vector2d uv = grid.point(0, j);
    const Eigen::Vector3d p = m.block<3, 1>(0, 0) * uv.x() + m.block<3, 1>(0, 1) * uv.y() + m.block<3, 1>(0, 3);
    float* row = out + static_cast<long>(j) * W;

    // Near the faces: Volume::sample's own code (allowance, clamping, cell choice).
    auto careful = [&](int i) { row[i] = volume.sample_index(p + i * d, nan); };

    // A row is [0, o0) outside | [o0, i0) careful | [i0, i1) interior |
    // [i1, o1) careful | [o1, W) outside.
    // Outer: beyond 1e-3 voxel past the faces (and one pixel more against
    // rounding) a point is outside for sure: NaN without the checks.
    double lo = 0, hi = W - 1;
    constexpr double loose = 1e-3;
    narrow(p.x(), d.x(), -loose, ex + loose, lo, hi);
    narrow(p.y(), d.y(), -loose, ey + loose, lo, hi);
    narrow(p.z(), d.z(), -loose, ez + loose, lo, hi);
    int o0 = 0, o1 = 0;
    if (lo <= hi) {
      o0 = std::max(0, static_cast<int>(std::floor(lo)) - 1);
      o1 = std::min(W, static_cast<int>(std::ceil(hi)) + 2);
    }
    // Interior: at least 1e-5 voxel inside [0, n - 1) on every axis, one
    // pixel further in on each side against rounding, so that the integer
    // part is the cell and all 8 corners exist.
    lo = 0;
    hi = W - 1;
    constexpr double margin = 1e-5;
    narrow(p.x(), d.x(), margin, ex - margin, lo, hi);
    narrow(p.y(), d.y(), margin, ey - margin, lo, hi);
    narrow(p.z(), d.z(), margin, ez - margin, lo, hi);
    int i0 = o1, i1 = o1;
    if (lo <= hi) {
      i0 = std::max(o0, static_cast<int>(std::ceil(lo)) + 1);
      i1 = std::min(o1, static_cast<int>(std::floor(hi)));
      if (i1 <= i0) i0 = i1 = o1;
    }
    for (int i = 0; i < o0; ++i) row[i] = nan;
    for (int i = o0; i < i0; ++i) careful(i);
    // The interior in 32.32 fixed point: the cell index is the integer part
    // with no float-to-int conversion per pixel (which made this loop 1.8x
    // slower in double), the weights the fraction. Stepping adds at most
    // 2^-33 voxel of error per pixel, far inside the interior's margin.
    if (i0 < i1) {
      constexpr double S = 4294967296.0;  // 2^32
      constexpr float inv = 1.0f / 4294967296.0f;
      constexpr long long frac = 0xffffffffLL;
      long long X = std::llround((p.x() + i0 * d.x()) * S), Y = std::llround((p.y() + i0 * d.y()) * S),
                Z = std::llround((p.z() + i0 * d.z()) * S);
      const long long DX = std::llround(d.x() * S), DY = std::llround(d.y() * S), DZ = std::llround(d.z() * S);
      for (int i = i0; i < i1; ++i, X += DX, Y += DY, Z += DZ) {
        const float fx = static_cast<float>(X & frac) * inv, fy = static_cast<float>(Y & frac) * inv,
                    fz = static_cast<float>(Z & frac) * inv;
        const float* a = data + (X >> 32) + (Y >> 32) * sy + (Z >> 32) * sz;
        const float* b = a + sz;
        const float c00 = a[0] + fx * (a[1] - a[0]), c10 = a[sy] + fx * (a[sy + 1] - a[sy]);
        const float c01 = b[0] + fx * (b[1] - b[0]), c11 = b[sy] + fx * (b[sy + 1] - b[sy]);
        const float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
        row[i] = c0 + fz * (c1 - c0);
      }
    }
    for (int i = i1; i < o1; ++i) careful(i);
    for (int i = o1; i < W; ++i) row[i] = nan;
  }
}

void sample_plane(const Volume& volume, const SlicePlane& plane, const SliceGrid& grid, float* out) {
  sample_plane_rows(volume, plane, grid, 0, grid.height, out);
}

}  // namespace trusmesh

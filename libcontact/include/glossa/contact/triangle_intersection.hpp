#pragma once
/// Robust triangle-triangle and segment-triangle intersection tests for contact detection.
///
/// The tests are built on orientation predicates (signs of 3 × 3 and 2 × 2 determinants, as in
/// Guigue & Devillers 2003) instead of the plane-distance intervals of Möller 1997, whose absolute
/// epsilon on unnormalised distances judges almost every pair coplanar on meshes in metres
/// (REFERENCES.md §4). A determinant counts as zero when it is below kOrientationTolerance times the
/// product of the lengths of the vectors it is made of, a bound on its rounding error that does not
/// depend on the units; so the answers are the same at every scale. Closed triangles are tested:
/// touching (a shared vertex or edge, a vertex on a face) counts as intersecting, which is the
/// conservative answer for contact.

#include <Eigen/Core>

namespace glossa::contact {

/// Relative tolerance under which an orientation determinant is treated as zero (dimensionless).
inline constexpr double kOrientationTolerance = 1e-12;

/// Sign (−1, 0, +1) of det[b − a, c − a, d − a]: +1 when d lies on the side of plane (a, b, c) that
/// its counter-clockwise normal points to; 0 within the relative tolerance.
int orientation_sign(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                     const Eigen::Vector3d& d);

/// True when the closed triangles (p0, p1, p2) and (q0, q1, q2) (points in any consistent unit) share at
/// least one point, up to the relative tolerance. Pairs that cut each other's planes are decided by the
/// interval test of Guigue & Devillers (two orientation determinants); coplanar pairs are tested in the
/// plane; zero-area triangles are tested as the segment they span.
bool triangles_intersect(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                         const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, const Eigen::Vector3d& q2);

/// True when the closed segment [a, b] meets the closed triangle (t0, t1, t2), up to the relative
/// tolerance (a segment lying in the triangle's plane is tested in the plane).
bool segment_intersects_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Eigen::Vector3d& t0, const Eigen::Vector3d& t1,
                                 const Eigen::Vector3d& t2);

}  // namespace glossa::contact

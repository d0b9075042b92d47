#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <glossa/contact/triangle_intersection.hpp>

namespace glossa::contact {

namespace {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;

constexpr double kTolerance2 = kOrientationTolerance * kOrientationTolerance;

// Sign of det, zero when |det| <= kOrientationTolerance · sqrt(magnitude2); squared to avoid square roots
// in the inner loop of every triangle test.
int sign_with_tolerance(double det, double magnitude2) {
  if (det * det <= kTolerance2 * magnitude2) return 0;
  return det > 0.0 ? 1 : -1;
}

int orient2(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 u = b - a, v = c - a;
  return sign_with_tolerance(u.x() * v.y() - u.y() * v.x(), u.squaredNorm() * v.squaredNorm());
}

// Orientation of the points d relative to a fixed plane (a, b, c): the cross product and the squared
// edge lengths are computed once.
struct PlaneOrientation {
  Vec3 a, n;
  double uv2;
  PlaneOrientation(const Vec3& a_, const Vec3& b, const Vec3& c) : a(a_) {
    const Vec3 u = b - a, v = c - a;
    n = u.cross(v);
    uv2 = u.squaredNorm() * v.squaredNorm();
  }
  int operator()(const Vec3& d) const {
    const Vec3 w = d - a;
    return sign_with_tolerance(n.dot(w), uv2 * w.squaredNorm());
  }
  // Zero area within the tolerance (the same bound as is_degenerate()).
  bool degenerate() const { return !(n.squaredNorm() > kTolerance2 * uv2); }
};

// p on the closed segment [a, b], knowing that the three points are collinear.
bool on_collinear_segment(const Vec2& a, const Vec2& b, const Vec2& p) {
  return (p - a).dot(p - b) <= kOrientationTolerance * (b - a).squaredNorm();
}

bool segments_intersect_2d(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const int d1 = orient2(c, d, a), d2 = orient2(c, d, b), d3 = orient2(a, b, c), d4 = orient2(a, b, d);
  if (d1 * d2 < 0 && d3 * d4 < 0) return true;
  if (d1 == 0 && on_collinear_segment(c, d, a)) return true;
  if (d2 == 0 && on_collinear_segment(c, d, b)) return true;
  if (d3 == 0 && on_collinear_segment(a, b, c)) return true;
  if (d4 == 0 && on_collinear_segment(a, b, d)) return true;
  return false;
}

bool point_in_triangle_2d(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  const int s0 = orient2(a, b, p), s1 = orient2(b, c, p), s2 = orient2(c, a, p);
  const bool has_neg = s0 < 0 || s1 < 0 || s2<0, has_pos = s0> 0 || s1 > 0 || s2 > 0;
  return !(has_neg && has_pos);
}

// Drops the coordinate along which `normal` is largest, so that the projection keeps orientations.
struct Projector {
  int u = 0, v = 1;
  explicit Projector(const Vec3& normal) {
    int drop = 0;
    normal.cwiseAbs().maxCoeff(&drop);
    u = (drop + 1) % 3;
    v = (drop + 2) % 3;
  }
  Vec2 operator()(const Vec3& p) const { return Vec2(p[u], p[v]); }
};

bool coplanar_triangles(const Vec3 p[3], const Vec3 q[3], const Vec3& normal) {
  const Projector proj(normal);
  const Vec2 a[3] = {proj(p[0]), proj(p[1]), proj(p[2])};
  const Vec2 b[3] = {proj(q[0]), proj(q[1]), proj(q[2])};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (segments_intersect_2d(a[i], a[(i + 1) % 3], b[j], b[(j + 1) % 3])) return true;
  return point_in_triangle_2d(a[0], b[0], b[1], b[2]) || point_in_triangle_2d(b[0], a[0], a[1], a[2]);
}

bool coplanar_segment_triangle(const Vec3& s0, const Vec3& s1, const Vec3 t[3], const Vec3& normal) {
  const Projector proj(normal);
  const Vec2 a = proj(s0), b = proj(s1);
  const Vec2 c[3] = {proj(t[0]), proj(t[1]), proj(t[2])};
  if (point_in_triangle_2d(a, c[0], c[1], c[2])) return true;
  for (int j = 0; j < 3; ++j)
    if (segments_intersect_2d(a, b, c[j], c[(j + 1) % 3])) return true;
  return false;
}

bool is_degenerate(const Vec3 t[3], Vec3* normal) {
  const Vec3 e1 = t[1] - t[0], e2 = t[2] - t[0];
  *normal = e1.cross(e2);
  return !(normal->squaredNorm() > kTolerance2 * e1.squaredNorm() * e2.squaredNorm());
}

// The two ends of the longest edge of a zero-area triangle span all of it.
void longest_edge(const Vec3 t[3], Vec3* a, Vec3* b) {
  int best = 0;
  double len = -1.0;
  for (int k = 0; k < 3; ++k) {
    const double l = (t[(k + 1) % 3] - t[k]).squaredNorm();
    if (l > len) {
      len = l;
      best = k;
    }
  }
  *a = t[best];
  *b = t[(best + 1) % 3];
}

bool segments_intersect_3d(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  // Distance between two segments by clamped parameters (both may be points).
  const Vec3 u = b - a, v = d - c, w = a - c;
  const double uu = u.dot(u), vv = v.dot(v), uv = u.dot(v), uw = u.dot(w), vw = v.dot(w);
  const double den = uu * vv - uv * uv;
  double s = 0.0, t = 0.0;
  if (den > kOrientationTolerance * uu * vv) s = std::clamp((uv * vw - vv * uw) / den, 0.0, 1.0);
  t = vv > 0.0 ? (vw + s * uv) / vv : 0.0;
  if (t < 0.0 || t > 1.0) {
    // The best t for that s is off the second segment: clamp it and take the best s for it.
    t = std::clamp(t, 0.0, 1.0);
    s = uu > 0.0 ? std::clamp((t * uv - uw) / uu, 0.0, 1.0) : 0.0;
  }
  const double scale = std::max({u.norm(), v.norm(), w.norm()});
  return (a + s * u - (c + t * v)).norm() <= kOrientationTolerance * scale;
}

// Segment [a, b] against triangle t whose plane puts a and b on sides sa and sb.
bool segment_triangle(const Vec3& a, const Vec3& b, int sa, int sb, const Vec3 t[3], const Vec3& normal) {
  if (sa * sb > 0) return false;
  if (sa == 0 && sb == 0) return coplanar_segment_triangle(a, b, t, normal);
  // The line through a and b pierces the plane once; it passes through the triangle when it turns the
  // same way around all three edges (Plücker side tests). These are orientation_sign(a, b, t[k],
  // t[k + 1]) with the differences and squared lengths they share computed once (the same arithmetic,
  // so the same signs); opposite signs on the first two edges already decide.
  const Vec3 u = b - a;
  const double uu = u.squaredNorm();
  const Vec3 d[3] = {t[0] - a, t[1] - a, t[2] - a};
  const double dd[3] = {d[0].squaredNorm(), d[1].squaredNorm(), d[2].squaredNorm()};
  auto side = [&](int k, int l) { return sign_with_tolerance(u.cross(d[k]).dot(d[l]), uu * dd[k] * dd[l]); };
  const int s0 = side(0, 1), s1 = side(1, 2);
  if (s0 * s1 < 0) return false;
  const int s2 = side(2, 0);
  if (s0 == 0 && s1 == 0 && s2 == 0) return coplanar_segment_triangle(a, b, t, normal);
  const bool has_neg = s0 < 0 || s1 < 0 || s2<0, has_pos = s0> 0 || s1 > 0 || s2 > 0;
  return !(has_neg && has_pos);
}

// Turns the corner order `order` (a cyclic rotation, so the orientation stays) so that its first corner is
// alone on its side of a plane, given the corners' sides `side` (not all equal): the one strictly above
// the other two when there is one, otherwise the one strictly below them. Returns true in the second case,
// when the other triangle's orientation must be reversed.
bool lone_corner(const int side[3], int order[3]) {
  for (int k = 0; k < 3; ++k) {
    if (side[k] > side[(k + 1) % 3] && side[k] > side[(k + 2) % 3]) {
      for (int i = 0; i < 3; ++i) order[i] = (k + i) % 3;
      return false;
    }
  }
  for (int k = 0; k < 3; ++k) {
    if (side[k] < side[(k + 1) % 3] && side[k] < side[(k + 2) % 3]) {
      for (int i = 0; i < 3; ++i) order[i] = (k + i) % 3;
      return true;
    }
  }
  return false;  // not reached: three sides that are not all equal have a strict maximum or minimum
}

bool segment_triangle(const Vec3& a, const Vec3& b, const Vec3 t[3], const Vec3& normal) {
  const PlaneOrientation plane(t[0], t[1], t[2]);
  return segment_triangle(a, b, plane(a), plane(b), t, normal);
}

}  // namespace

int orientation_sign(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 u = b - a, v = c - a, w = d - a;
  return sign_with_tolerance(u.cross(v).dot(w), u.squaredNorm() * v.squaredNorm() * w.squaredNorm());
}

bool segment_intersects_triangle(const Vec3& a, const Vec3& b, const Vec3& t0, const Vec3& t1,
                                 const Vec3& t2) {
  const Vec3 t[3] = {t0, t1, t2};
  Vec3 normal;
  if (is_degenerate(t, &normal)) {
    Vec3 c, d;
    longest_edge(t, &c, &d);
    return segments_intersect_3d(a, b, c, d);
  }
  return segment_triangle(a, b, t, normal);
}

bool triangles_intersect(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& q0, const Vec3& q1,
                         const Vec3& q2) {
  const Vec3 p[3] = {p0, p1, p2};
  const Vec3 q[3] = {q0, q1, q2};
  // Each triangle must have points on both sides of (or on) the other's plane. Most pairs that reach
  // this test are rejected here, so the planes come first and the zero-area cases after.
  int sq[3], sp[3];
  const PlaneOrientation plane_p(p0, p1, p2);
  const bool p_flat = plane_p.degenerate();
  if (!p_flat) {
    for (int i = 0; i < 3; ++i) sq[i] = plane_p(q[i]);
    if (sq[0] == sq[1] && sq[1] == sq[2] && sq[0] != 0) return false;
  }
  const PlaneOrientation plane_q(q0, q1, q2);
  const bool q_flat = plane_q.degenerate();
  if (!q_flat) {
    for (int i = 0; i < 3; ++i) sp[i] = plane_q(p[i]);
    if (sp[0] == sp[1] && sp[1] == sp[2] && sp[0] != 0) return false;
  }
  const Vec3& np = plane_p.n;
  const Vec3& nq = plane_q.n;
  if (p_flat || q_flat) {
    Vec3 a, b, c, d;
    if (p_flat && q_flat) {
      longest_edge(p, &a, &b);
      longest_edge(q, &c, &d);
      return segments_intersect_3d(a, b, c, d);
    }
    if (p_flat) {
      longest_edge(p, &a, &b);
      return segment_triangle(a, b, q, nq);
    }
    longest_edge(q, &a, &b);
    return segment_triangle(a, b, p, np);
  }
  if ((sq[0] == 0 && sq[1] == 0 && sq[2] == 0) || (sp[0] == 0 && sp[1] == 0 && sp[2] == 0))
    return coplanar_triangles(p, q, np.norm() >= nq.norm() ? np : nq);
  // Each triangle cuts the other's plane along a segment of the planes' common line; the triangles meet
  // when the two segments overlap. Following Guigue and Devillers (2003), this takes two orientation
  // determinants once each triangle is turned so that its first corner is alone on its side of the other's
  // plane, and the other triangle's orientation is reversed when that side is the negative one.
  int a[3] = {0, 1, 2}, b[3] = {0, 1, 2}, c[3] = {0, 1, 2};
  if (lone_corner(sp, a)) std::swap(b[1], b[2]);
  const int sq_b[3] = {sq[b[0]], sq[b[1]], sq[b[2]]};
  const bool flip_p = lone_corner(sq_b, c);
  const int bq[3] = {b[c[0]], b[c[1]], b[c[2]]};
  if (flip_p) std::swap(a[1], a[2]);
  const Vec3 &u0 = p[a[0]], &u1 = p[a[1]], &u2 = p[a[2]];
  const Vec3 &v0 = q[bq[0]], &v1 = q[bq[1]], &v2 = q[bq[2]];
  return orientation_sign(u1, v0, u0, v1) <= 0 && orientation_sign(u0, v0, u2, v2) <= 0;
}

}  // namespace glossa::contact

#include "glossa/vocal_tract/airway_rings.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace glossa::vocal_tract {

std::string to_string(WallSurface wall) {
  switch (wall) {
    case WallSurface::kTongue:
      return "tongue";
    case WallSurface::kPalate:
      return "palate";
    case WallSurface::kPharynx:
      return "pharynx";
    case WallSurface::kJaw:
      return "jaw";
    case WallSurface::kLips:
      return "lips";
    case WallSurface::kEnvelope:
      return "envelope";
  }
  return "?";
}

bool AirwayOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& r) {
    if (why != nullptr) *why = "AirwayOptions: " + r;
    return false;
  };
  if (ring_count < 3) return fail("ring_count must be >= 3");
  if (ring_size < 8 || ring_size % 4 != 0) return fail("ring_size must be a multiple of 4, >= 8");
  if (!(length > 0.05 && length < 0.3)) return fail("length must be in (0.05, 0.3) m");
  if (recentre_passes < 1) return fail("recentre_passes must be >= 1");
  if (envelope_lateral.size() < 2 || envelope_lateral.size() != envelope_sagittal.size()) {
    return fail("envelope_lateral and envelope_sagittal need the same number (>= 2) of values");
  }
  for (std::size_t k = 0; k < envelope_lateral.size(); ++k) {
    if (!(envelope_lateral[k] > 0.0 && envelope_sagittal[k] > 0.0))
      return fail("envelope semi-axes must be > 0");
  }
  if (why != nullptr) why->clear();
  return true;
}

namespace {

/// Piecewise-linear interpolation of equally spaced values at s ∈ [0, 1].
double interpolate(const std::vector<double>& v, double s) {
  const double x = std::clamp(s, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const std::size_t k = std::min(static_cast<std::size_t>(x), v.size() - 2);
  const double t = x - static_cast<double>(k);
  return (1.0 - t) * v[k] + t * v[k + 1];
}

std::vector<Eigen::Vector3d> resample(const std::vector<Eigen::Vector3d>& p, int n) {
  std::vector<double> s(p.size(), 0.0);
  for (std::size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + (p[i] - p[i - 1]).norm();
  std::vector<Eigen::Vector3d> out;
  std::size_t k = 0;
  for (int i = 0; i < n; ++i) {
    const double target = s.back() * i / (n - 1);
    while (k + 2 < p.size() && s[k + 1] < target) ++k;
    const double seg = std::max(s[k + 1] - s[k], 1e-15);
    const double t = std::clamp((target - s[k]) / seg, 0.0, 1.0);
    out.push_back(p[k] + t * (p[k + 1] - p[k]));
  }
  return out;
}

void smooth(std::vector<Eigen::Vector3d>& p, int iterations) {
  for (int it = 0; it < iterations; ++it) {
    std::vector<Eigen::Vector3d> q = p;
    for (std::size_t i = 1; i + 1 < p.size(); ++i) q[i] = 0.25 * p[i - 1] + 0.5 * p[i] + 0.25 * p[i + 1];
    p.swap(q);
  }
}

double polyline_length(const std::vector<Eigen::Vector3d>& p) {
  double l = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}

struct Wall {
  const TriangleMesh* mesh;
  WallSurface kind;
  std::vector<int> faces;  // candidate faces (all faces when empty and `all_faces`)
  bool all_faces = true;
};

/// Möller-Trumbore on a subset of faces (same test as ray_cast()).
double ray_cast_subset(const Wall& wall, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                       double t_min) {
  if (wall.all_faces) return ray_cast(*wall.mesh, origin, direction, t_min);
  double best = std::numeric_limits<double>::infinity();
  const TriangleMesh& mesh = *wall.mesh;
  for (int f : wall.faces) {
    const Eigen::Vector3d v0 = mesh.vertices.col(mesh.faces(0, f));
    const Eigen::Vector3d e1 = mesh.vertices.col(mesh.faces(1, f)) - v0,
                          e2 = mesh.vertices.col(mesh.faces(2, f)) - v0;
    const Eigen::Vector3d pvec = direction.cross(e2);
    const double det = e1.dot(pvec);
    if (std::abs(det) <= 1e-12 * e1.squaredNorm()) continue;
    const double inv = 1.0 / det;
    const Eigen::Vector3d tvec = origin - v0;
    const double u = tvec.dot(pvec) * inv;
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d qvec = tvec.cross(e1);
    const double v = direction.dot(qvec) * inv;
    if (v < 0.0 || u + v > 1.0) continue;
    const double t = e2.dot(qvec) * inv;
    if (t >= t_min && t < best) best = t;
  }
  return best;
}

/// First hit of a ray on any wall: distance and which wall.
double first_hit(const std::vector<Wall>& walls, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                 double t_min, WallSurface* kind, bool skip_tongue) {
  double best = std::numeric_limits<double>::infinity();
  for (const Wall& w : walls) {
    if (skip_tongue && (w.kind == WallSurface::kTongue || w.kind == WallSurface::kJaw)) continue;
    const double t = ray_cast_subset(w, o, d, t_min);
    if (t < best) {
      best = t;
      if (kind != nullptr) *kind = w.kind;
    }
  }
  return best;
}

/// Faces of `mesh` that can be hit by a ray from `centre` in the plane through `centre` with unit normal
/// `normal` within distance `radius`: faces that straddle the plane and have a vertex within `radius`
/// plus the face's own size. Rays of a ring lie in its plane, so this slice is all they can hit.
void local_faces(const TriangleMesh& mesh, const Eigen::Vector3d& centre, const Eigen::Vector3d& normal,
                 double radius, std::vector<int>& keep) {
  keep.clear();
  const double r2 = radius * radius;
  for (int f = 0; f < mesh.face_count(); ++f) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    bool near = false;
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d d = mesh.vertices.col(mesh.faces(c, f)) - centre;
      const double s = d.dot(normal);
      lo = std::min(lo, s);
      hi = std::max(hi, s);
      near = near || d.squaredNorm() < r2;
    }
    if (near && lo <= 0.0 && hi >= 0.0) keep.push_back(f);
  }
}

}  // namespace

TriangleMesh AirwayRings::surface() const {
  TriangleMesh mesh;
  mesh.vertices = vertices;
  mesh.faces.resize(3, 2 * (ring_count - 1) * ring_size);
  int f = 0;
  for (int r = 0; r + 1 < ring_count; ++r) {
    for (int k = 0; k < ring_size; ++k) {
      const int k1 = (k + 1) % ring_size;
      const int a = r * ring_size + k, b = r * ring_size + k1, c = (r + 1) * ring_size + k,
                d = (r + 1) * ring_size + k1;
      // Rings turn counter-clockwise about the tract direction, so (a, b, d) has its normal pointing out.
      mesh.faces.col(f++) << a, b, d;
      mesh.faces.col(f++) << a, d, c;
    }
  }
  return mesh;
}

AirwayRings build_airway(const AirwayWalls& walls, const AirwayGuide& guide, const AirwayOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  if (walls.tongue == nullptr) throw std::invalid_argument("build_airway: the tongue surface is required");
  std::vector<Wall> all;
  auto add_wall = [&](const TriangleMesh* mesh, WallSurface kind) {
    if (mesh != nullptr) all.push_back({mesh, kind, {}, true});
  };
  add_wall(walls.tongue, WallSurface::kTongue);
  add_wall(walls.palate, WallSurface::kPalate);
  add_wall(walls.pharynx, WallSurface::kPharynx);
  add_wall(walls.jaw, WallSurface::kJaw);
  add_wall(walls.upper_lip, WallSurface::kLips);
  add_wall(walls.lower_lip, WallSurface::kLips);

  // 1. Midsagittal fan: midpoints between the tongue and the wall facing it (palate, pharynx or lips;
  //    a ray that meets the mandible first runs under the tongue tip, not along the tract).
  std::vector<Eigen::Vector3d> fan;
  const Eigen::Vector3d& c = guide.fan_centre;
  for (double a = guide.fan_start_deg; a <= guide.fan_end_deg + 1e-9; a += guide.fan_step_deg) {
    const double rad = a * M_PI / 180.0;
    const Eigen::Vector3d d(std::cos(rad), 0.0, std::sin(rad));
    const double t_tongue = ray_cast(*walls.tongue, c, d);
    if (!std::isfinite(t_tongue)) continue;
    const Eigen::Vector3d exit = c + t_tongue * d;
    const double t_wall = first_hit(all, exit, d, 1e-6, nullptr, true);
    if (!(t_wall < guide.probe_length)) continue;
    WallSurface first = WallSurface::kEnvelope;
    if (first_hit(all, exit, d, 1e-6, &first, false) < t_wall - 1e-9 && first == WallSurface::kJaw) continue;
    const Eigen::Vector3d mid = exit + 0.5 * t_wall * d;
    if (mid.x() < guide.teeth_x + 0.004) continue;  // the lip channel is added separately
    fan.push_back(mid);
  }
  if (fan.size() < 5) {
    throw std::invalid_argument("build_airway: the fan from the tongue centre found the opposite wall only " +
                                std::to_string(fan.size()) +
                                " times (are palate and pharynx around the tongue?)");
  }
  std::vector<Eigen::Vector3d> upper = fan;
  for (int i = 0; i <= 4; ++i) {
    const double x = guide.teeth_x + (guide.lip_front_x - guide.teeth_x) * i / 4.0;
    upper.emplace_back(x, 0.0, guide.mouth_z);
  }
  const double upper_length = polyline_length(upper);
  const Eigen::Vector3d lowest = fan.front();

  AirwayRings out;
  out.ring_count = options.ring_count;
  out.ring_size = options.ring_size;
  const int n = options.ring_count, m = options.ring_size;
  out.vertices.resize(3, n * m);
  out.wall.assign(static_cast<std::size_t>(n * m), WallSurface::kEnvelope);
  out.centres.resize(3, n);
  out.tangents.resize(3, n);
  out.arc_length.resize(n);
  out.areas.resize(n);

  double vertical = std::max(options.length - upper_length, 0.01);
  std::vector<Wall> local = all;
  std::vector<Eigen::Vector3d> centres;
  std::vector<double> radius(static_cast<std::size_t>(n * m));
  for (int attempt = 0; attempt < 2; ++attempt) {
    // 2. Guide polyline glottis -> lips, smoothed and resampled.
    std::vector<Eigen::Vector3d> guide_line;
    for (int i = 0; i < 8; ++i)
      guide_line.push_back(lowest - vertical * (1.0 - i / 8.0) * Eigen::Vector3d::UnitZ());
    guide_line.insert(guide_line.end(), upper.begin(), upper.end());
    guide_line = resample(guide_line, 4 * n);
    smooth(guide_line, 30);
    centres = resample(guide_line, n);

    // 3. Rays in each ring plane, then move the centre to the middle of its sagittal extent.
    for (int pass = 0; pass < options.recentre_passes; ++pass) {
      for (int r = 0; r < n; ++r) {
        const Eigen::Vector3d t = (centres[static_cast<std::size_t>(std::min(r + 1, n - 1))] -
                                   centres[static_cast<std::size_t>(std::max(r - 1, 0))])
                                      .normalized();
        // Inside the lip channel the rings stand across the channel (the lips are sheets along x): a
        // ring tilted by the smoothed bend behind the teeth cuts the lips obliquely, and with the jaw
        // open its lower rays pass in front of the lower lip and escape to the envelope.
        const bool in_lip_channel = centres[static_cast<std::size_t>(r)].x() < guide.teeth_x;
        out.tangents.col(r) = in_lip_channel ? Eigen::Vector3d(-1.0, 0.0, 0.0) : t;
      }
      double total = 0.0;
      for (int r = 0; r < n; ++r) {
        if (r > 0)
          total += (centres[static_cast<std::size_t>(r)] - centres[static_cast<std::size_t>(r - 1)]).norm();
        out.arc_length(r) = total;
      }
      for (int r = 0; r < n; ++r) {
        const Eigen::Vector3d p = centres[static_cast<std::size_t>(r)];
        const Eigen::Vector3d t = out.tangents.col(r);
        const Eigen::Vector3d u = Eigen::Vector3d::UnitY();
        const Eigen::Vector3d w = t.cross(u).normalized();
        const double s = out.arc_length(r) / std::max(total, 1e-12);
        const double ea = interpolate(options.envelope_lateral, s),
                     eb = interpolate(options.envelope_sagittal, s);
        // Rays never go beyond the envelope, so faces farther than it (plus one face size) cannot be hit.
        for (std::size_t q = 0; q < all.size(); ++q) {
          local[q].all_faces = false;
          local_faces(*all[q].mesh, p, t, std::max(ea, eb) + 0.006, local[q].faces);
        }
        for (int k = 0; k < m; ++k) {
          const double th = 2.0 * M_PI * k / m;
          const Eigen::Vector3d d = std::cos(th) * u + std::sin(th) * w;
          // Envelope: ellipse with semi-axes ea (along u) and eb (along w).
          const double env = 1.0 / std::sqrt(std::pow(std::cos(th) / ea, 2) + std::pow(std::sin(th) / eb, 2));
          WallSurface kind = WallSurface::kEnvelope;
          const double hit = first_hit(local, p, d, 0.0, &kind, false);
          const std::size_t id = static_cast<std::size_t>(r * m + k);
          if (hit < env) {
            radius[id] = hit;
            out.wall[id] = kind;
          } else {
            radius[id] = env;
            out.wall[id] = WallSurface::kEnvelope;
          }
          out.vertices.col(r * m + k) = p + radius[id] * d;
        }
        out.centres.col(r) = p;
      }
      if (pass + 1 == options.recentre_passes) break;
      std::vector<Eigen::Vector3d> moved = centres;
      for (int r = 1; r + 1 < n; ++r) {
        const Eigen::Vector3d t = out.tangents.col(r);
        const Eigen::Vector3d w = t.cross(Eigen::Vector3d::UnitY()).normalized();
        const double up = radius[static_cast<std::size_t>(r * m + m / 4)];
        const double down = radius[static_cast<std::size_t>(r * m + 3 * m / 4)];
        moved[static_cast<std::size_t>(r)] += 0.5 * (up - down) * w;
      }
      smooth(moved, 3);
      centres = resample(moved, n);
    }
    const double error = options.length - out.arc_length(n - 1);
    if (std::abs(error) < 2e-4) break;
    vertical = std::max(vertical + error, 0.005);
  }
  // Areas of the ring polygons (star-shaped about the centre): ½ Σ r_k r_{k+1} sin(2π/m).
  for (int r = 0; r < n; ++r) {
    double a = 0.0;
    for (int k = 0; k < m; ++k) {
      a +=
          radius[static_cast<std::size_t>(r * m + k)] * radius[static_cast<std::size_t>(r * m + (k + 1) % m)];
    }
    out.areas(r) = 0.5 * a * std::sin(2.0 * M_PI / m);
  }
  return out;
}

void write_area_function_csv(const std::string& path, const AirwayRings& airway) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("write_area_function_csv: cannot open '" + path + "' for writing");
  out << "ring,arc_length_m,area_m2,x_m,z_m\n";
  out.precision(9);
  for (int r = 0; r < airway.ring_count; ++r) {
    out << r << ',' << airway.arc_length(r) << ',' << airway.areas(r) << ',' << airway.centres(0, r) << ','
        << airway.centres(2, r) << '\n';
  }
  if (!out) throw std::runtime_error("write_area_function_csv: error while writing '" + path + "'");
}

}  // namespace glossa::vocal_tract

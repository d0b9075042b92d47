#include "glossa/vocal_tract/vocal_tract_model.hpp"

#include <algorithm>
#include <stdexcept>

namespace glossa::vocal_tract {

AirwayGuide airway_guide_for(const VocalTractParameters& params) {
  AirwayGuide guide = params.airway_guide;
  guide.fan_centre = params.tongue.centre;
  guide.mouth_z = params.lips.mouth_z;
  guide.teeth_x = params.lips.teeth_x;
  // End just inside the front of both lips so that the last ring's rays still meet them. The lower lip
  // rides on the mandible: opening the jaw swings its front back (about the TMJ axis above and behind
  // it), so the tract must end behind the rearmost of the two fronts, or the last ring's lower rays
  // escape past the lower lip to the soft-tissue envelope and the mouth end looks wide open.
  const double upper_front = params.lips.front_x - params.lips.protrusion;
  const Eigen::Vector3d lower_front =
      jaw_pose(params.jaw, params.jaw_angle) *
      Eigen::Vector3d(upper_front, 0.0, params.lips.mouth_z - 0.5 * params.lips.aperture);
  guide.lip_front_x = std::max(upper_front, lower_front.x()) + 5e-4;
  return guide;
}

AirwayOptions airway_options_for(const VocalTractParameters& params) {
  AirwayOptions options = params.airway;
  // The glottis does not rise when the lips protrude: the protrusion adds to the tract length (the
  // length-lowering of all formants that rounding with protrusion relies on, Fant 1960).
  options.length += params.lips.protrusion;
  return options;
}

VocalTractModel build_vocal_tract(const VocalTractParameters& params) {
  if (!(params.jaw_angle > -0.1 && params.jaw_angle < 0.5)) {
    throw std::invalid_argument("VocalTractParameters: jaw_angle must be in (-0.1, 0.5) rad, got " +
                                std::to_string(params.jaw_angle));
  }
  VocalTractModel m{TongueShape(params.tongue), {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}};
  m.tongue_surface = m.shape.triangulate(params.tongue_surface_subdivisions);
  m.tongue_mesh = build_tongue_mesh(m.shape, params.mesh);
  m.surface_embedding = SurfaceEmbedding(m.tongue_mesh, m.tongue_surface.vertices);
  m.muscles = build_muscle_layout(m.tongue_mesh, m.shape, params.muscles);
  for (const MuscleBundle& b : m.muscles) m.tongue_mesh.element_sets[b.name] = b.elements;
  m.jaw_nodes = select_jaw_attachments(m.tongue_mesh, m.shape, params.muscles, params.jaw_attachment_radius);
  m.hyoid_nodes =
      select_hyoid_attachments(m.tongue_mesh, hyoid_path(params.hyoid), params.hyoid_attachment_radius);
  // A node near both bones (floor just in front of the hyoid) goes to the hyoid: one frame per node.
  m.jaw_nodes.erase(std::remove_if(m.jaw_nodes.begin(), m.jaw_nodes.end(),
                                   [&](int v) {
                                     return std::binary_search(m.hyoid_nodes.begin(), m.hyoid_nodes.end(), v);
                                   }),
                    m.jaw_nodes.end());
  m.palate = build_palate(params.palate);
  m.pharynx = build_pharyngeal_wall(params.pharynx);
  m.jaw_rest = build_jaw(params.jaw);
  m.jaw_pose = jaw_pose(params.jaw, params.jaw_angle);
  m.jaw = transformed(m.jaw_rest, m.jaw_pose);
  m.hyoid = build_hyoid(params.hyoid);
  m.lips = build_lips(params.lips, m.jaw_pose);
  m.airway = rebuild_airway(m, m.tongue_surface, params);
  return m;
}

AirwayRings rebuild_airway(const VocalTractModel& model, const TriangleMesh& tongue,
                           const VocalTractParameters& params) {
  AirwayWalls walls;
  walls.tongue = &tongue;
  walls.palate = &model.palate;
  walls.pharynx = &model.pharynx;
  walls.jaw = &model.jaw;
  walls.upper_lip = &model.lips.upper;
  walls.lower_lip = &model.lips.lower;
  return build_airway(walls, airway_guide_for(params), airway_options_for(params));
}

void write_model_geometry(const VocalTractModel& model, const std::string& vtk_path,
                          const std::string& svg_path) {
  const TriangleMesh airway = model.airway.surface();
  write_vtk_surfaces(vtk_path, {&model.tongue_surface, &model.palate, &model.pharynx, &model.jaw,
                                &model.hyoid, &model.lips.upper, &model.lips.lower, &airway});
  write_sagittal_svg(svg_path, {{&model.tongue_surface, "#c03030", "tongue"},
                                {&model.palate, "#3030c0", "palate, teeth ridge, velum"},
                                {&model.pharynx, "#308030", "pharyngeal wall"},
                                {&model.jaw, "#806000", "mandible"},
                                {&model.hyoid, "#a000a0", "hyoid"},
                                {&model.lips.upper, "#ff6080", "lips"},
                                {&model.lips.lower, "#ff6080", ""},
                                {&airway, "#00a0a0", "airway"}});
}

}  // namespace glossa::vocal_tract

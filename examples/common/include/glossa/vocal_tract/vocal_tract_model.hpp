#pragma once
/// @file
/// The embedded default vocal tract of Glossa: everything the vowel synthesizer needs, built
/// procedurally (no input files) in SI units, in the frame of tongue_shape.hpp (x towards the back of
/// the head, y lateral with the subject's left at −y, z up).
///
/// Usage:
/// @code
///   glossa::vocal_tract::VocalTractParameters p;   // documented defaults: adult male
///   p.jaw_angle = 0.1;                               // open the jaw by 0.1 rad
///   const auto model = glossa::vocal_tract::build_vocal_tract(p);
///   // model.tongue_mesh (hex8, element sets per muscle), model.muscles (fibres), model.jaw_nodes,
///   // model.palate / pharynx / jaw / hyoid / lips (contact surfaces), model.airway (rings, areas)
/// @endcode

#include <Eigen/Geometry>
#include <vector>

#include "glossa/fem/mesh.hpp"
#include "glossa/vocal_tract/airway_rings.hpp"
#include "glossa/vocal_tract/muscle_layout.hpp"
#include "glossa/vocal_tract/rigid_structures.hpp"
#include "glossa/vocal_tract/surface_embedding.hpp"
#include "glossa/vocal_tract/tongue_mesh.hpp"
#include "glossa/vocal_tract/tongue_shape.hpp"

namespace glossa::vocal_tract {

/// All parameters of the embedded vocal tract (each part documents its own defaults).
struct VocalTractParameters {
  TongueShapeParameters tongue;          ///< procedural tongue solid
  TongueMeshOptions mesh;                ///< hex8 mesh of the tongue
  MuscleLayoutParameters muscles;        ///< muscle regions and landmarks
  PalateParameters palate;               ///< palate, teeth ridge, velum
  PharynxParameters pharynx;             ///< pharyngeal wall
  JawParameters jaw;                     ///< mandible and temporomandibular axis
  HyoidParameters hyoid;                 ///< hyoid bone
  LipParameters lips;                    ///< lip aperture and protrusion
  AirwayGuide airway_guide;              ///< where the airway centre line runs (mouth fields follow `lips`)
  AirwayOptions airway;                  ///< rings, length and envelope of the airway
  double jaw_angle = 0.0;                ///< jaw opening about the temporomandibular axis [rad] (≥ 0 opens)
  int tongue_surface_subdivisions = 4;   ///< icosphere level of the smooth tongue surface
  double jaw_attachment_radius = 0.012;  ///< see select_jaw_attachments [m]
  double hyoid_attachment_radius = 0.011;  ///< see select_hyoid_attachments [m]
};

/// The built model.
struct VocalTractModel {
  TongueShape shape;            ///< the implicit tongue
  TriangleMesh tongue_surface;  ///< its smooth closed surface (rest)
  fem::VolumeMesh tongue_mesh;  ///< hex8 mesh; element_sets: "tongue" and one set per muscle bundle
  /// tongue_surface embedded in tongue_mesh: `surface_embedding.apply(deformed_nodes, V)` gives the
  /// smooth surface of a deformed tongue (for contact, the airway and pictures).
  SurfaceEmbedding surface_embedding;
  std::vector<MuscleBundle> muscles;  ///< 22 bundles (11 groups × left/right) with fibres
  std::vector<int>
      jaw_nodes;  // (disjoint from hyoid_nodes)         ///< tongue nodes attached to the mandible
  std::vector<int> hyoid_nodes;  ///< tongue nodes attached to the hyoid
  TriangleMesh palate;           ///< palate with teeth ridge and velum (fixed to the skull)
  TriangleMesh pharynx;          ///< pharyngeal wall (fixed)
  TriangleMesh jaw_rest;         ///< mandible at rest
  TriangleMesh jaw;              ///< mandible in the posture's pose
  TriangleMesh hyoid;            ///< hyoid (fixed)
  Lips lips;                     ///< lips in the posture
  Eigen::Isometry3d jaw_pose = Eigen::Isometry3d::Identity();  ///< rest → posed mandible
  AirwayRings airway;                                          ///< airway of the posture with the rest tongue
};

/// Builds the model. @throws std::invalid_argument naming the parameter at fault.
VocalTractModel build_vocal_tract(const VocalTractParameters& params = {});

/// The airway guide of `params` with its mouth fields (mouth height, teeth and lip front) taken from
/// the lip parameters, so that the tract ends just inside the front of the (possibly protruded) lips;
/// with the jaw open it ends behind the front of the lower lip, which the jaw swings back.
AirwayGuide airway_guide_for(const VocalTractParameters& params);

/// The airway options of `params`: `params.airway` with the lip protrusion added to the centre-line
/// length (AirwayOptions::length is the length with the lips at rest; protruding lips move the tract end
/// forward while the glottis stays).
AirwayOptions airway_options_for(const VocalTractParameters& params);

/// Rebuilds the airway around a (deformed) tongue surface, for the model's jaw and lips.
AirwayRings rebuild_airway(const VocalTractModel& model, const TriangleMesh& tongue,
                           const VocalTractParameters& params);

/// Writes all surfaces and the airway into one legacy-VTK file (cell field `part`: 0 tongue, 1 palate,
/// 2 pharynx, 3 jaw, 4 hyoid, 5 upper lip, 6 lower lip, 7 airway) and a midsagittal SVG beside it.
void write_model_geometry(const VocalTractModel& model, const std::string& vtk_path,
                          const std::string& svg_path);

}  // namespace glossa::vocal_tract

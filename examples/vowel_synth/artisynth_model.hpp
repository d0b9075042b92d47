#pragma once
/// @file
/// The forward chain of glossa-vowel-synth on the real anatomy (`--model artisynth DIR`): the
/// Gérard/Buchaillard FEM tongue of the ArtiSynth data (946 nodes, 740 hexahedra, 21 muscles in the 11
/// groups of seed 000, jaw and hyoid attachments; glossa::muscle::load_tongue_model) with its hard palate
/// (palate1.obj, which also carries the posterior pharyngeal wall down to the tongue root), the Badin
/// maxilla and mandible, and what the data lacks built procedurally and placed from landmarks measured on
/// the data: a U-shaped pharyngeal wall behind the tongue root (lateral walls and the laryngopharynx
/// below the data's wall) and lips in front of the incisors. Same stages and result type as VowelModel:
/// posture → static FEM equilibrium (activation continuation) → deformed FEM boundary surface → airway
/// rings re-cast between tongue, palate, pharynx, mandible and lips → area function → transfer-function
/// formants. The jaw opens by rotating the mandible, its attachment frame and the lower lip about a
/// temporomandibular axis through the measured condyles. Tongue–palate contact is not resolved (unlike
/// VowelModel: its penalty contact needs closed walls, and palate1 and the maxilla are open sheets): a ring
/// squeezed shut is kept at kMinArea.
///
/// The data is read from its folder (never copied into Glossa). Work based on it should cite
/// Buchaillard, Perrier & Payan, JASA 126(4):2033–2051, 2009; Gérard, Perrier & Payan 2006; Stavness
/// et al., IJNMBE 27(3):367–390, 2011.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "glossa/acoustics/transfer_function.hpp"
#include "glossa/fem/static_solver.hpp"
#include "glossa/fem/surface.hpp"
#include "glossa/muscle/tongue_model.hpp"
#include "glossa/vocal_tract/airway_rings.hpp"
#include "glossa/vocal_tract/rigid_structures.hpp"
#include "glossa/vocal_tract/triangle_mesh.hpp"
#include "vowel_model.hpp"

namespace glossa::vowel_synth {

/// Landmarks measured on the ArtiSynth / Badin surfaces when the model is built [m] (frame of the data:
/// x towards the back of the head, y lateral, z up). They place the procedural parts and the airway guide.
struct ArtisynthLandmarks {
  /// Lowest point of the maxilla (badinmaxilla.obj) within 4 mm of the midline and in front of
  /// x = 0.065 m: the upper incisor edge.
  Eigen::Vector3d upper_incisor = Eigen::Vector3d::Zero();
  /// Highest point of the mandible (badinjaw.obj) within 4 mm of the midline and in front of
  /// x = 0.07 m: the lower incisor edge.
  Eigen::Vector3d lower_incisor = Eigen::Vector3d::Zero();
  /// Most anterior (smallest) x of the incisors within 4 mm of the midline and 8 mm of the mouth slit:
  /// the labial face of the teeth, where the lip channel starts.
  double incisor_labial_x = 0.0;
  /// Temporomandibular pivot: mean of the two condyle heads of the mandible (on each side, the vertices
  /// within 8 mm of the highest point among those within 2 cm of the most posterior point), y set to 0.
  /// The hinge axis is parallel to y through this point.
  Eigen::Vector3d tmj_pivot = Eigen::Vector3d::Zero();
  /// Air-facing x of palate1.obj's posterior pharyngeal wall, largest over the midline band (|y| < 4 mm)
  /// between the lowest tongue node and the tongue centre's height.
  double pharynx_wall_x = 0.0;
  /// Highest point of that wall that is still within 5 mm of pharynx_wall_x (above it palate1 bends
  /// forward into the velum and the vault).
  double pharynx_top_z = 0.0;
  /// Lowest point of palate1.obj (the end of the data's pharyngeal wall).
  double palate_lowest_z = 0.0;
  /// Centroid of the rest FEM nodes with y = 0: the centre of the airway guide's ray fan (inside the
  /// tongue).
  Eigen::Vector3d tongue_centre = Eigen::Vector3d::Zero();
};

/// Options of ArtisynthVowelModel (defaults: seed 000 fibre muscles, Buchaillard 2009 tissue).
struct ArtisynthVowelModelOptions {
  /// The tongue's muscles and tissue (load_tongue_model): 11 bilateral exciters are required.
  muscle::TongueModelOptions tongue;
  /// Static solver: VowelModel's defaults (one load step, relative tolerance 1e-6) without its 1 mN
  /// absolute tolerance (the ArtiSynth model's results and tests predate it).
  fem::StaticSolverOptions solver = default_solver();
  /// A solve from rest ramps the activations and the jaw in this many equal fractions (halved on
  /// failure down to 1/64).
  int activation_continuation_steps = 3;

  /// VowelModelOptions::default_solver() with the absolute tolerance of fem::StaticSolverOptions.
  static fem::StaticSolverOptions default_solver() {
    fem::StaticSolverOptions o = VowelModelOptions::default_solver();
    o.absolute_tolerance = fem::StaticSolverOptions().absolute_tolerance;
    return o;
  }
  /// Largest jaw rotation of one continuation fraction [rad]: a wider opening takes more fractions (the
  /// jaw frame drags 59 floor nodes; 0.08 rad in 3 fractions needs cuts and ≈ 90 Newton iterations,
  /// in steps of 0.02 rad ≈ 40).
  double max_jaw_step = 0.02;
  /// Airway rings (≥ 40, 17 cm from the glottis to just inside the lip front with the lips at rest, 24
  /// rays per ring); a lip protrusion adds to the length.
  vocal_tract::AirwayOptions airway;
  /// Fan angles and probe length of the guide; the fan centre and the mouth fields are set from the
  /// landmarks and the lips.
  vocal_tract::AirwayGuide guide;
  /// Lip shape (half-width, height, lateral margin, resolution). mouth_z and teeth_x are replaced by the
  /// landmarks (mouth slit between the incisor edges, labial face of the incisors); front_x by
  /// teeth_x − lip_depth; aperture and protrusion come from the Posture.
  vocal_tract::LipParameters lips;
  double lip_depth = 0.011;  ///< antero-posterior depth of the lips in front of the incisors at rest [m]
  /// Pharyngeal wall shape (radius, wrap, thickness, resolution). posterior_wall_x, top_z and bottom_z
  /// are set from the landmarks: the wall lies pharynx_wall_offset behind palate1's wall (so that the
  /// data's wall is met first at the midline) from pharynx_top_z down to pharynx_depth below the lowest
  /// tongue node.
  vocal_tract::PharynxParameters pharynx = default_pharynx();
  double pharynx_wall_offset = 0.001;  ///< [m]
  double pharynx_depth = 0.07;         ///< how far the wall reaches below the lowest tongue node [m]
  /// The rings are cast in the plane y = −sagittal_offset instead of y = 0 [m]: the ArtiSynth and Badin
  /// meshes have vertices and edges exactly in y = 0, where the midsagittal rays would meet them edge-on
  /// and a 1e-10 m asymmetry of the solve would decide whether a ray hits or slips through (changing F2
  /// by 2 Hz between solves of the same posture). 10 µm keeps every such test well conditioned and
  /// moves the areas by far less than the solver tolerance does.
  double sagittal_offset = 1e-5;
  acoustics::FormantSearchOptions formant_search;  ///< formant search (physics = synthesizer's)

  /// Pharynx shape defaults here: radius 16 mm, wrap 90° (lateral walls 32 mm apart, reaching 16 mm in
  /// front of the posterior wall: an oropharynx about 3 cm wide), 6 mm thick.
  static vocal_tract::PharynxParameters default_pharynx();
  /// Whether the options are usable; `why` receives the reason.
  bool is_valid(std::string* why) const;
};

/// Builds the real-anatomy vocal tract once and evaluates postures, like VowelModel.
class ArtisynthVowelModel final : public ForwardModel {
 public:
  /// Loads the data in `data_dir` (tongue.node, tongue.elem, muscle files, attachments, palate1.obj,
  /// badinjaw.obj, badinmaxilla.obj), measures the landmarks and builds the walls (about 1 s).
  /// @throws std::invalid_argument on invalid options; std::runtime_error naming the file for missing
  /// or malformed data.
  explicit ArtisynthVowelModel(const std::filesystem::path& data_dir,
                               const ArtisynthVowelModelOptions& options = {});

  /// Full forward solve of `posture` (activations in the order of vocal_tract::all_muscle_groups(),
  /// so table1_activations() applies; jaw angle [rad]; lip aperture and protrusion [m]). With
  /// `warm_start` the FEM starts from the previous equilibrium; otherwise from rest, the activations and
  /// the jaw ramped in fractions. @throws std::invalid_argument for a bad posture, std::runtime_error
  /// when the static solve fails.
  /// A solve from rest is a function of the posture alone, so postures solved from rest before (or
  /// handed to remember()) are answered from a small store, bit for bit the same (the times are then
  /// zero: the work was counted when the posture was first solved).
  ForwardResult evaluate(const Posture& posture, bool warm_start = false) override;

  /// Stores `result`, a solve from rest of `posture` (by this or an identically built model), so that
  /// evaluate(posture) returns it without solving. Keeps the last kCacheSize postures.
  void remember(const Posture& posture, const ForwardResult& result) override;
  /// An ArtisynthVowelModel of the same data folder and options.
  std::unique_ptr<ForwardModel> make_twin() const override {
    return std::make_unique<ArtisynthVowelModel>(data_dir_, options_);
  }
  /// options().formant_search.
  const acoustics::FormantSearchOptions& formant_search() const override { return options_.formant_search; }
  /// options().lips.
  const vocal_tract::LipParameters& lip_parameters() const override { return options_.lips; }

  /// Postures kept by the store of solves from rest.
  static constexpr std::size_t kCacheSize = 12;

  /// The tongue (FEM model, muscles, jaw and hyoid frames).
  muscle::TongueModel& tongue() { return *tongue_; }
  /// The rest FEM mesh (hex8; element_sets: the 21 muscles), e.g. for writing `<vowel>.vtu` with
  /// ForwardResult::nodes.
  const fem::VolumeMesh& tongue_mesh() const override { return tongue_->fem().mesh(); }
  /// The data folder the model was loaded from (a second, independent model for another thread is
  /// `ArtisynthVowelModel(m.data_dir(), m.options())`).
  const std::filesystem::path& data_dir() const { return data_dir_; }
  /// The landmarks measured on the data.
  const ArtisynthLandmarks& landmarks() const { return landmarks_; }
  /// Boundary surface of the rest FEM mesh (triangles, outward) as used for the airway.
  const vocal_tract::TriangleMesh& rest_tongue_surface() const { return rest_surface_; }
  /// palate1.obj and the maxilla in one surface (the wall above the oral cavity and behind the tongue).
  const vocal_tract::TriangleMesh& palate() const { return palate_; }
  /// The procedural pharyngeal wall.
  const vocal_tract::TriangleMesh& pharynx() const { return pharynx_; }
  /// The mandible (badinjaw.obj in metres) in the last evaluated posture.
  const vocal_tract::TriangleMesh& jaw() const { return jaw_; }
  /// The lips of the last evaluated posture.
  const vocal_tract::Lips& lips() const { return lips_; }
  /// Rest → posed mandible of the last evaluated posture.
  const Eigen::Isometry3d& jaw_pose() const { return jaw_pose_; }
  /// Exciter index in tongue().muscles() of each entry of Posture::activations.
  const std::array<int, vocal_tract::kMuscleGroupCount>& exciter_of_group() const {
    return exciter_of_group_;
  }
  /// The options.
  const ArtisynthVowelModelOptions& options() const { return options_; }
  /// One line for progress output: mesh, muscles, airway of the rest posture's guide, data folder.
  std::string description() const override;
  /// Seconds spent loading the data and building the walls.
  double build_seconds() const override { return build_seconds_; }

  /// Writes the walls, `tongue` and `airway` into one legacy-VTK file (cell field `part`: 0 tongue,
  /// 1 palate, 2 pharynx, 3 mandible, 4 upper lip, 5 lower lip, 6 airway) and a midsagittal SVG.
  /// @throws std::runtime_error naming the file.
  void write_geometry(const std::string& vtk_path, const std::string& svg_path,
                      const vocal_tract::TriangleMesh& tongue, const vocal_tract::AirwayRings& airway) const;

 private:
  void set_jaw_and_lips(const Posture& posture);
  void set_activations(const Eigen::VectorXd& activations);
  vocal_tract::AirwayGuide guide_for(const Posture& posture) const;

  std::filesystem::path data_dir_;
  ArtisynthVowelModelOptions options_;
  std::unique_ptr<muscle::TongueModel> tongue_;
  std::unique_ptr<fem::StaticSolver> solver_;
  std::array<int, vocal_tract::kMuscleGroupCount> exciter_of_group_{};
  Eigen::VectorXd exciter_activations_;
  ArtisynthLandmarks landmarks_;
  fem::BoundarySurface boundary_;
  vocal_tract::TriangleMesh rest_surface_;
  vocal_tract::TriangleMesh palate_;
  vocal_tract::TriangleMesh pharynx_;
  vocal_tract::TriangleMesh jaw_rest_;
  vocal_tract::TriangleMesh jaw_;
  vocal_tract::Lips lips_;
  Eigen::Isometry3d cast_shift_ = Eigen::Isometry3d::Identity();  // walls → frame of the ray casts
  vocal_tract::TriangleMesh palate_cast_, pharynx_cast_, jaw_cast_, upper_lip_cast_, lower_lip_cast_;
  vocal_tract::LipParameters lip_params_;
  Eigen::Isometry3d jaw_pose_ = Eigen::Isometry3d::Identity();
  Eigen::Matrix3Xd rest_nodes_;
  Eigen::Matrix3Xd last_equilibrium_;
  RestSolveStore store_{kCacheSize};
  double build_seconds_ = 0.0;
};

/// Measures the landmarks of ArtisynthLandmarks on the rest tongue nodes (3 × n [m]), palate1.obj,
/// the maxilla and the mandible (all in metres). @throws std::runtime_error naming the surface when a
/// landmark cannot be found (e.g. the surfaces are not of this data set).
ArtisynthLandmarks measure_artisynth_landmarks(const Eigen::Matrix3Xd& tongue_nodes,
                                               const vocal_tract::TriangleMesh& palate1,
                                               const vocal_tract::TriangleMesh& maxilla,
                                               const vocal_tract::TriangleMesh& mandible);

}  // namespace glossa::vowel_synth

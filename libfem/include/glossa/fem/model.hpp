#pragma once
/// FemModel: a volumetric mesh with materials, mass, loads and kinematic boundary conditions, and the
/// assembly of its forces and tangent matrices into a sparsity pattern computed once. The integrators of
/// integrator.hpp and static_solver.hpp advance its state (positions, velocities, time).
///
/// Sign conventions: "forces" are forces acting on the nodes [N]; the stiffness is K = −∂f/∂x [N/m],
/// the damping D = −∂f/∂v [N·s/m]. Node i owns degrees of freedom 3i, 3i+1, 3i+2 (x, y, z).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "glossa/fem/force_field.hpp"
#include "glossa/fem/material.hpp"
#include "glossa/fem/mesh.hpp"

namespace glossa::fem {

/// How the volumetric law of split materials is integrated on hexahedra (and wedges/pyramids).
enum class VolumeIntegration {
  kFull,            ///< U(J) at every Gauss point: locks volumetrically as ν → 0.5
  kMeanDilatation,  ///< U(v_e / V_e) with one dilatation per element (Q1P0, Simo-Taylor-Pister 1985)
};

/// Name of a VolumeIntegration value.
std::string to_string(VolumeIntegration integration);

/// Mass matrix form.
enum class MassForm {
  kLumped,      ///< row-sum lumped consistent mass (diagonal)
  kConsistent,  ///< ∫ ρ N_a N_b dV I₃
};

/// Name of a MassForm value.
std::string to_string(MassForm form);

/// How the elements of a material layer turn positions into forces and stiffness.
enum class ElementFormulation {
  /// The layer's Material at every integration point (F, P(F), dP/dF per Gauss point). Default.
  kPointwise,
  /// Element-level corotated linear elasticity (stiffness warping, Müller & Gross 2004, seed 000): one
  /// rotation R per element, the rotation of the polar decomposition of the volume-averaged deformation
  /// gradient F̄ = (1/V) ∫ F dV, and the rest stiffness K₀ (small-strain linear elasticity with the
  /// material's Lamé parameters, 2×2×2 Gauss on hex8) computed once per element:
  ///   f_e = −R K₀ (Rᵀ x − X),  E_e = ½ (Rᵀ x − X)ᵀ K₀ (Rᵀ x − X),  K_e = R K₀ Rᵀ.
  /// K_e is the warped-stiffness tangent: it ignores ∂R/∂x, so it equals −∂f/∂x exactly at rigid
  /// configurations (x = Q X + t) and differs from it by O(strain) otherwise (symmetric positive
  /// semi-definite always). f is rotation invariant and reproduces linear elasticity for small strain,
  /// exactly for any symmetric F (R = I). Only for layers of CorotatedLinearMaterial, whose
  /// per-point variant it approximates to first order in the strain at a fraction of the cost (no SVD
  /// and no material tangent per Gauss point). Activation and fibre do not enter; stiffening does.
  kCorotatedElement,
};

/// Name of an ElementFormulation value.
std::string to_string(ElementFormulation formulation);

/// What happens to a node during a step.
enum class NodeConstraint {
  kFree,        ///< integrated
  kFixed,       ///< stays at its rest position
  kPrescribed,  ///< follows a user trajectory x(t)
  kAttached,    ///< moves with a kinematic rigid frame
};

/// Thrown by assembly when det F ≤ 0 at an integration point.
class InvertedElementError : public std::runtime_error {
 public:
  InvertedElementError(int element, int point, double det_f);
  int element() const { return element_; }  ///< element index (0-based, into VolumeMesh::elements)
  int point() const { return point_; }      ///< integration point index within the element
  double det_f() const { return det_f_; }   ///< the offending det F

 private:
  int element_;
  int point_;
  double det_f_;
};

/// Result of one evaluation of the model at positions x and velocities v.
struct Evaluation {
  Eigen::Matrix3Xd force;       ///< total nodal force [N]: elastic + gravity + external + fields
  double elastic_energy = 0.0;  ///< strain energy of all layers [J]
  int inverted_element = -1;    ///< first element with det F ≤ 0 at a point, or −1
  double min_det_f = 1.0;       ///< smallest det F over all integration points
};

/// A finite element model of a deformable body.
///
/// Typical use:
///   FemModel model(mesh, 1040.0);
///   model.add_material_layer(std::make_shared<MooneyRivlinMaterial>(...));
///   model.set_volume_integration(VolumeIntegration::kMeanDilatation);
///   model.set_gravity({0, 0, -9.81});
///   model.fix_nodes(jaw_nodes);
///   ImplicitIntegrator integrator(model); integrator.step(0.01, summary);
///
/// Configuration methods may be called at any time; those that change the sparsity pattern
/// (add_force_field, material layers over new elements) trigger a rebuild of the pattern at the next
/// assembly, and integrators then redo their symbolic analysis. Evaluation is not thread-safe (the
/// model owns its work buffers); the element loop itself is parallel with OpenMP.
class FemModel {
 public:
  /// Builds the element kinematics (reference gradients, Gauss weights) of every element of `mesh`.
  /// `density` ρ [kg/m³] > 0. Throws std::invalid_argument naming the element on a bad node index or
  /// a non-positive Jacobian at an integration point of the rest configuration.
  FemModel(VolumeMesh mesh, double density);
  ~FemModel();
  FemModel(const FemModel&) = delete;
  FemModel& operator=(const FemModel&) = delete;

  // ---- mesh and state -------------------------------------------------------------------------

  /// The rest mesh.
  const VolumeMesh& mesh() const { return mesh_; }
  /// Number of nodes n.
  int node_count() const { return mesh_.node_count(); }
  /// Number of degrees of freedom 3n.
  int dof_count() const { return 3 * mesh_.node_count(); }
  /// Rest volume of element e [m³].
  double element_volume(int e) const;
  /// Rest volume of the whole mesh [m³].
  double total_volume() const;
  /// Total mass [kg] (ρ × rest volume; identical for both mass forms).
  double total_mass() const;

  /// Current positions (3 × n) [m]; writable, e.g. to set an initial deformation.
  Eigen::Matrix3Xd& positions() { return x_; }
  const Eigen::Matrix3Xd& positions() const { return x_; }
  /// Current velocities (3 × n) [m/s]; writable.
  Eigen::Matrix3Xd& velocities() { return v_; }
  const Eigen::Matrix3Xd& velocities() const { return v_; }
  /// Simulated time t [s].
  double time() const { return time_; }
  /// Sets the simulated time [s] (integrators advance it).
  void set_time(double t) { time_ = t; }
  /// Resets positions to the rest mesh, velocities and time to zero.
  void reset_state();

  // ---- materials ------------------------------------------------------------------------------

  /// Adds a material layer over `elements` (indices into the mesh; empty means every element) with a
  /// per-element MaterialPoint (`points` empty means default points, else one per listed element).
  /// The energies of all layers of an element add. Returns the layer index. Throws
  /// std::invalid_argument on a null material, a bad element index or a size mismatch.
  int add_material_layer(std::shared_ptr<const Material> material, std::vector<int> elements = {},
                         std::vector<MaterialPoint> points = {}, std::string name = {});
  /// Number of material layers.
  int layer_count() const { return static_cast<int>(layers_.size()); }
  /// Name given to layer `layer`.
  const std::string& layer_name(int layer) const;
  /// Material of layer `layer`.
  const Material& layer_material(int layer) const;
  /// Element indices of layer `layer`.
  const std::vector<int>& layer_elements(int layer) const;
  /// MaterialPoint of the k-th element of layer `layer` (fibre, activation, stiffening); writable.
  MaterialPoint& layer_point(int layer, int k);
  /// Sets the activation of every point of layer `layer` to `activation` (no allocation).
  void set_layer_activation(int layer, double activation);
  /// Activation-stiffening (or any) scale on every layer of element e, multiplying
  /// MaterialPoint::stiffening (default 1). Throws std::out_of_range on a bad index, std::invalid_argument
  /// on a non-positive scale.
  void set_element_stiffening(int element, double scale);
  /// Chooses how layer `layer` is evaluated (default kPointwise). kCorotatedElement requires the layer's
  /// material to be a CorotatedLinearMaterial (throws std::invalid_argument naming the layer otherwise)
  /// and computes the rest stiffness K₀ of each of its elements here, once. Throws std::out_of_range on
  /// a bad layer index.
  void set_layer_formulation(int layer, ElementFormulation formulation);
  /// The formulation of layer `layer`.
  ElementFormulation layer_formulation(int layer) const;
  /// Rotation R used by ElementFormulation::kCorotatedElement for element e at positions x (3 × n): the
  /// rotation of the polar decomposition F̄ = R S of the volume-averaged deformation gradient.
  Eigen::Matrix3d element_rotation(int element, const Eigen::Matrix3Xd& x) const;
  /// The current stiffening scale of element e.
  double element_stiffening(int element) const;
  /// How split materials integrate their volumetric law (default kMeanDilatation). Tet4 elements
  /// always use their single point (for them both choices coincide).
  void set_volume_integration(VolumeIntegration integration) { volume_integration_ = integration; }
  VolumeIntegration volume_integration() const { return volume_integration_; }

  // ---- mass, damping and loads ----------------------------------------------------------------

  /// Density ρ [kg/m³] of the whole body.
  double density() const { return density_; }
  /// Mass form (default kLumped).
  void set_mass_form(MassForm form);
  MassForm mass_form() const { return mass_form_; }
  /// The mass matrix (3n × 3n) [kg] in the model's sparsity pattern.
  const Eigen::SparseMatrix<double>& mass_matrix();
  /// Rayleigh damping D = αM + βK with α [1/s] ≥ 0 and β [s] ≥ 0 (Buchaillard: α = 40, β = 0.03).
  /// K is the elastic tangent at the start of each step. Throws std::invalid_argument on negatives.
  void set_rayleigh_damping(double alpha, double beta);
  double rayleigh_alpha() const { return alpha_; }
  double rayleigh_beta() const { return beta_; }
  /// Gravitational acceleration g [m/s²] (default zero); its force is M g.
  void set_gravity(const Eigen::Vector3d& g) { gravity_ = g; }
  const Eigen::Vector3d& gravity() const { return gravity_; }
  /// Constant nodal external forces (3 × n) [N]; writable, zero by default.
  Eigen::Matrix3Xd& external_forces() { return f_ext_; }
  const Eigen::Matrix3Xd& external_forces() const { return f_ext_; }
  /// Registers a force field (muscle, spring, penalty); its pattern is merged at the next assembly.
  void add_force_field(std::shared_ptr<const ForceField> field);
  /// Number of registered force fields.
  int force_field_count() const { return static_cast<int>(fields_.size()); }

  // ---- kinematic boundary conditions ----------------------------------------------------------

  /// Fixes nodes at their rest positions. Throws std::invalid_argument on a bad index or a node that
  /// already has another constraint.
  void fix_nodes(const std::vector<int>& nodes);
  /// Makes `node` follow `trajectory(t)` [m]; evaluated at the end time of every step.
  void prescribe_node(int node, std::function<Eigen::Vector3d(double)> trajectory);
  /// Adds a kinematic rigid frame with the given pose (frame → world). Returns its index.
  int add_rigid_frame(const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity(), std::string name = {});
  /// Attaches nodes to frame `frame` at their current positions (stored in frame coordinates).
  void attach_nodes(int frame, const std::vector<int>& nodes);
  /// Sets the pose of frame `frame`; its attached nodes reach the pose at the end of the next step.
  void set_frame_pose(int frame, const Eigen::Isometry3d& pose);
  /// Current pose of frame `frame`.
  const Eigen::Isometry3d& frame_pose(int frame) const;
  /// Number of rigid frames.
  int frame_count() const { return static_cast<int>(frames_.size()); }
  /// Constraint of `node`.
  NodeConstraint node_constraint(int node) const { return node_constraint_[node]; }
  /// Whether any node is kinematically constrained.
  bool has_constrained_nodes() const;
  /// Fills `target` (3 × n, resized only if needed) with the positions of every constrained node at
  /// time t (fixed: rest, prescribed: trajectory(t), attached: pose · local); free nodes are untouched.
  void constrained_targets(double t, Eigen::Matrix3Xd& target) const;
  /// Per-DOF mask (size 3n): 1 for a constrained DOF, 0 for a free one.
  const Eigen::VectorXd& constrained_dof_mask() const { return dof_mask_; }

  // ---- evaluation and assembly ----------------------------------------------------------------

  /// The sparsity pattern (3n × 3n, both triangles, every node block full 3 × 3) of element, mass
  /// and force-field couplings; an all-zero matrix with that pattern. Rebuilt when needed.
  const Eigen::SparseMatrix<double>& pattern();
  /// Incremented every time the pattern is rebuilt (integrators redo their symbolic analysis).
  int pattern_version() const { return pattern_version_; }

  /// Elastic nodal forces of all layers at positions x (3 × n): f = −∂E/∂x [N]; when `stiffness` is
  /// not null it is set to K = ∂²E/∂x² in the pattern (values overwritten). Returns the elastic energy
  /// [J]. Throws InvertedElementError when det F ≤ 0 at an integration point.
  double elastic_forces(const Eigen::Matrix3Xd& x, Eigen::Matrix3Xd& f,
                        Eigen::SparseMatrix<double>* stiffness);
  /// Elastic force of layer `layer` alone (f overwritten, 3 × n) [N]. With a split material under
  /// mean dilatation the layer's own volumetric energy at the element mean dilatation is included.
  /// For a layer linear in its activation a, ∂f/∂a = f(a = 1) − f(a = 0).
  void layer_forces(int layer, const Eigen::Matrix3Xd& x, Eigen::Matrix3Xd& f);
  /// Adds the forces of every registered force field at (x, v) to f; when `stiffness` / `damping` are
  /// not null, adds −∂f/∂x and −∂f/∂v into them (they must have the model's pattern).
  void add_field_forces(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& v, Eigen::Matrix3Xd& f,
                        Eigen::SparseMatrix<double>* stiffness, Eigen::SparseMatrix<double>* damping);
  /// Body and external loads: M g + external_forces(), scaled by `load_scale` (f overwritten).
  void applied_loads(double load_scale, Eigen::Matrix3Xd& f);
  /// Total force at (x, v) without damping: elastic + applied loads + force fields, with inversion
  /// reported in the result instead of thrown.
  void evaluate(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& v, Evaluation& out);
  /// Smallest det F over all integration points at x, and the element where it occurs (−1 if none).
  double min_det_f(const Eigen::Matrix3Xd& x, int* element = nullptr) const;
  /// Deformation gradient at integration point q of element e for positions x.
  Eigen::Matrix3d deformation_gradient(int element, int q, const Eigen::Matrix3Xd& x) const;
  /// Number of integration points of element e.
  int element_point_count(int element) const;
  /// Cauchy stress σ [Pa] at integration point q of element e (all layers, volumetric part at the
  /// Gauss point or the element mean dilatation according to volume_integration()).
  Eigen::Matrix3d cauchy_stress(int element, int q, const Eigen::Matrix3Xd& x) const;
  /// Kinetic energy ½ vᵀ M v [J] for velocities v.
  double kinetic_energy(const Eigen::Matrix3Xd& v);

  /// Per-element data (public for the solvers in this library; not needed by users).
  struct ElementKinematics;

 private:
  struct RestStiffness;  // K₀ of one element (kCorotatedElement)
  struct Layer {
    std::shared_ptr<const Material> material;
    std::vector<int> elements;
    std::vector<MaterialPoint> points;
    std::string name;
    ElementFormulation formulation = ElementFormulation::kPointwise;
    std::vector<RestStiffness> rest_stiffness;  // one per element of the layer (kCorotatedElement)
  };
  struct Frame {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    std::vector<int> nodes;
    Eigen::Matrix3Xd local;
    std::string name;
  };
  struct Workspace;

  void check_node(int node, const char* what) const;
  void constrain(int node, NodeConstraint kind);
  void rebuild_pattern();
  void rebuild_mass();
  void rebuild_layer_index();
  double assemble_elements(const Eigen::Matrix3Xd& x, Eigen::Matrix3Xd& f, Eigen::SparseMatrix<double>* K,
                           int only_layer);

  VolumeMesh mesh_;
  double density_;
  std::vector<ElementKinematics> kin_;
  std::vector<Layer> layers_;
  std::vector<int> elem_layer_begin_;    // CSR: layers touching element e
  std::vector<int> elem_layer_entries_;  // packed (layer, k) pairs
  bool layer_index_dirty_ = true;
  std::vector<double> stiffening_;
  VolumeIntegration volume_integration_ = VolumeIntegration::kMeanDilatation;
  MassForm mass_form_ = MassForm::kLumped;
  double alpha_ = 0.0;
  double beta_ = 0.0;
  Eigen::Vector3d gravity_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3Xd f_ext_;
  std::vector<std::shared_ptr<const ForceField>> fields_;
  std::vector<NodeConstraint> node_constraint_;
  Eigen::VectorXd dof_mask_;
  std::vector<std::pair<int, std::function<Eigen::Vector3d(double)>>> prescribed_;
  std::vector<Frame> frames_;
  Eigen::Matrix3Xd x_, v_;
  double time_ = 0.0;
  Eigen::SparseMatrix<double> pattern_;
  Eigen::SparseMatrix<double> mass_;
  Eigen::Matrix3Xd gravity_load_;  // M (1 ⊗ g) for gravity_load_g_, valid until the mass changes
  Eigen::Vector3d gravity_load_g_ = Eigen::Vector3d::Zero();
  bool gravity_load_valid_ = false;
  bool pattern_dirty_ = true;
  bool mass_dirty_ = true;
  int pattern_version_ = 0;
  std::unique_ptr<Workspace> work_;
};

}  // namespace glossa::fem

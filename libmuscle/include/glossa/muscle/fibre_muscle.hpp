#pragma once
/// Fibre muscles (seed 000; Gérard et al. 2006): chains of FEM nodes whose edges carry a contractile
/// tension, and the geometry that relates fibres to the elements of their muscle (force distribution by
/// volume, per-element fibre directions for the Blemker material).

#include <glossa/fem/force_field.hpp>
#include <glossa/fem/mesh.hpp>
#include <glossa/muscle/actuator.hpp>
#include <glossa/muscle/force_law.hpp>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace glossa::muscle {
namespace detail {
struct AxialKernel;  // src/axial_kernel.hpp
}  // namespace detail

/// One fibre: consecutive node indices and its share of the muscle's maximum force. A fibre may end
/// at a fixed world point outside the mesh (a bone insertion such as the styloid process for the
/// styloglossus): then its last segment runs from the last node to `fixed_end`.
struct Fibre {
  std::vector<int> nodes;      ///< node indices (0-based, into the FEM mesh), in order along the fibre
  double max_force = 0.0;      ///< F_max of this fibre [N]
  bool has_fixed_end = false;  ///< the fibre continues to `fixed_end`
  Eigen::Vector3d fixed_end = Eigen::Vector3d::Zero();  ///< world insertion point [m]
};

/// A muscle made of fibres. Each segment (consecutive node pair) of fibre k is a two-point tension
/// element with the fibre's F_max, its own rest length (from the rest positions given at construction)
/// and the muscle's force law; with ConstantForceLaw every segment of a fibre carries the same tension
/// F_max,k a, the uniform contractile force of seed 000. One activation drives all fibres.
class FibreMuscle final : public fem::ForceField, public Actuator {
 public:
  /// Per-segment options.
  struct Options {
    double damping = 0.0;  ///< linear damping c of every segment [N·s/m], ≥ 0
    /// True when the options are usable; otherwise false and a reason in `why` (when not null).
    bool is_valid(std::string* why) const;
  };

  /// `rest_positions` (3 × n) [m] give the rest length of every segment. Throws std::invalid_argument
  /// naming the muscle, fibre and node on a fibre with fewer than two points (nodes plus fixed end), a bad
  /// node index, a repeated consecutive node, a zero-length segment, a negative max force or a null law.
  FibreMuscle(std::string name, std::vector<Fibre> fibres, const Eigen::Matrix3Xd& rest_positions,
              std::shared_ptr<const AxialForceLaw> law, const Options& options);
  /// As above with default Options (no damping).
  FibreMuscle(std::string name, std::vector<Fibre> fibres, const Eigen::Matrix3Xd& rest_positions,
              std::shared_ptr<const AxialForceLaw> law);

  /// The node blocks of every segment.
  void declare_pattern(std::vector<std::pair<int, int>>& pairs) const override;
  /// Throws std::runtime_error naming the muscle and segment when a segment collapses to zero length.
  void add_forces(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& v, Eigen::Matrix3Xd& f,
                  fem::BlockAccumulator* stiffness, fem::BlockAccumulator* damping) const override;

  /// The name given at construction.
  const std::string& name() const override { return name_; }
  /// Sets a (clamped to [0, 1]) for every fibre.
  void set_activation(double activation) override;
  /// Current activation.
  double activation() const override { return activation_; }
  /// ∂f/∂a summed over all segments at x, v.
  void add_activation_derivative(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& v,
                                 Eigen::Matrix3Xd& df_da) const override;

  /// The fibres as given.
  const std::vector<Fibre>& fibres() const { return fibres_; }
  /// Σ_k F_max,k [N].
  double total_max_force() const;
  /// Number of segments over all fibres.
  int segment_count() const { return static_cast<int>(segments_.size()); }
  /// Total current length of fibre k [m] at positions x (including a fixed-end segment).
  double fibre_length(int k, const Eigen::Matrix3Xd& x) const;
  /// The force law of every segment (shared).
  const AxialForceLaw& law() const { return *law_; }

 private:
  struct Segment {
    int a = -1;
    int b = -1;  // −1: the fibre's fixed end
    Eigen::Vector3d fixed_b = Eigen::Vector3d::Zero();
    int fibre = -1;
    double max_force = 0.0;
    double rest_length = 0.0;
  };
  // The axial kernel of segment s at x, v (its fixed end, if any, at rest).
  void evaluate_segment(const Segment& s, const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& v,
                        bool derivatives, detail::AxialKernel& k) const;

  std::string name_;
  std::vector<Fibre> fibres_;
  std::vector<Segment> segments_;
  std::shared_ptr<const AxialForceLaw> law_;
  Options options_;
  double activation_ = 0.0;
};

/// Volume of the elements around each fibre, the weights of distribute_max_force(). An element of
/// `elements` surrounds fibre k when it contains one of its segments (both ends among its nodes); an
/// element that surrounds several fibres shares its rest volume equally among them. A fibre with no
/// segment inside any listed element gets the volume of the listed elements nearest to its segments'
/// midpoints (one element per segment, shared the same way), so every fibre gets a positive weight.
/// Returns one volume [m³] per fibre.
std::vector<double> fibre_volumes(const fem::VolumeMesh& mesh, const std::vector<int>& elements,
                                  const std::vector<std::vector<int>>& fibres);

/// Splits `total_force` [N] over `fibres` in proportion to fibre_volumes() (Gérard 2006 / Buchaillard
/// 2009 practice); the result sums to total_force. Throws std::invalid_argument on an empty fibre list
/// or a negative force.
std::vector<double> distribute_max_force(const fem::VolumeMesh& mesh, const std::vector<int>& elements,
                                         const std::vector<std::vector<int>>& fibres, double total_force);

/// Unit reference fibre direction of each element of `elements` (3 × elements.size()): the mean of the
/// fibre segments lying in the element (oriented consistently), or, for an element that contains no
/// segment, the direction of the segment whose midpoint is nearest to the element centroid.
/// Throws std::invalid_argument when `fibres` has no segment.
Eigen::Matrix3Xd element_fibre_directions(const fem::VolumeMesh& mesh, const std::vector<int>& elements,
                                          const std::vector<std::vector<int>>& fibres);

/// How fibre_segments() orders fibres before cutting them into functional segments.
enum class SegmentOrder {
  /// By the angle atan2(Δz, Δx) of the first-to-last chord in the sagittal plane: for the genioglossus
  /// fan, which opens from the mandible, the posterior (horizontal) fibres come first.
  kFanAngle,
  /// By decreasing x of the fibre centroid (x points backwards): posterior fibres first.
  kPosteriorToAnterior,
};

/// String form of a SegmentOrder ("fan-angle", "posterior-to-anterior").
std::string to_string(SegmentOrder order);

/// Functional segments a..e of seeds 001-002: the segment index (0 = a, the most posterior) of every
/// fibre, the fibres ordered by `order` and cut into `count` consecutive runs of sizes differing by at
/// most one. A fixed fibre end counts as its last point. Throws std::invalid_argument when count < 1
/// or count exceeds the number of fibres.
std::vector<int> fibre_segments(const Eigen::Matrix3Xd& nodes, const std::vector<Fibre>& fibres, int count,
                                SegmentOrder order);

/// Segment of each element of `elements`: the segment with the most fibre edges inside the element
/// (ties to the lower index), or, for an element containing no edge, the segment of the fibre edge
/// whose midpoint is nearest to the element centroid. `fibre_segment` is fibre_segments()' result.
std::vector<int> element_segments(const fem::VolumeMesh& mesh, const std::vector<int>& elements,
                                  const std::vector<Fibre>& fibres, const std::vector<int>& fibre_segment);

}  // namespace glossa::muscle

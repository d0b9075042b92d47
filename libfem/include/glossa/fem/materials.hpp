#pragma once
/// The hyperelastic and linear materials of glossa::fem, all behind glossa::fem::Material.
///
/// Conventions shared by every material here:
/// - F is the 3×3 deformation gradient, P the first Piola-Kirchhoff stress [Pa], the tangent is
///   dP/dF as a 9×9 matrix on column-major vec(F) (see Matrix9d in material.hpp).
/// - MaterialPoint::stiffening multiplies the whole response (energy, stress, tangent); elements scale
///   the volumetric law by the same factor, so C10, C20 and κ are all scaled as in Buchaillard 2009.
/// - Materials with a deviatoric/volumetric split return only the deviatoric part from evaluate() and
///   expose the volumetric law through volumetric(), so that elements can integrate it at the Gauss
///   points (full integration) or at the element mean dilatation (Q1P0, no volumetric locking).

#include <memory>
#include <string>
#include <vector>

#include "glossa/fem/material.hpp"

namespace glossa::fem {

/// Lamé parameters from Young's modulus E [Pa] and Poisson's ratio ν (−1 < ν < 0.5).
struct LameParameters {
  double mu = 0.0;      ///< shear modulus μ = E / (2(1 + ν)) [Pa]
  double lambda = 0.0;  ///< first Lamé parameter λ = Eν / ((1 + ν)(1 − 2ν)) [Pa]

  /// Converts (E, ν); throws std::invalid_argument naming the parameter when E ≤ 0 or ν ∉ (−1, 0.5).
  static LameParameters from_young_poisson(double young, double poisson);
};

/// Small-strain isotropic linear elasticity: W = μ ε:ε + ½λ (tr ε)², ε = sym(F) − I, P = σ(ε).
/// Not invariant under rotation (a rigid rotation produces stress); use CorotatedLinearMaterial for
/// large rotations.
class LinearMaterial final : public Material {
 public:
  /// E [Pa] > 0, −1 < ν < 0.5; throws std::invalid_argument otherwise.
  LinearMaterial(double young, double poisson);

  void evaluate(const Eigen::Matrix3d& F, const MaterialPoint& point, bool with_tangent,
                MaterialResponse& out) const override;
  double shear_modulus() const override { return lame_.mu; }
  std::string name() const override { return "linear"; }

  /// Young's modulus E [Pa].
  double young() const { return young_; }
  /// Poisson's ratio ν.
  double poisson() const { return poisson_; }

 private:
  double young_;
  double poisson_;
  LameParameters lame_;
};

/// Corotated linear elasticity (Müller et al. 2002 stiffness warping, used by the tongue of seed 000):
/// F = R S (polar decomposition), W = μ |S − I|² + ½λ (tr(S − I))², P = R σ(S − I).
/// Invariant under rigid rotation; reduces to LinearMaterial for small F − I.
class CorotatedLinearMaterial final : public Material {
 public:
  /// How dP/dF is formed.
  enum class Tangent {
    kExact,   ///< consistent derivative including dR/dF (quadratic Newton convergence)
    kWarped,  ///< stiffness warping R C₀ Rᵀ: drops dR/dF, as in Müller 2002 and seed 000 (cheaper,
              ///< symmetric positive semi-definite, but only an approximation of the true tangent)
  };

  /// E [Pa] > 0, −1 < ν < 0.5; throws std::invalid_argument otherwise.
  CorotatedLinearMaterial(double young, double poisson, Tangent tangent = Tangent::kExact);

  void evaluate(const Eigen::Matrix3d& F, const MaterialPoint& point, bool with_tangent,
                MaterialResponse& out) const override;
  double shear_modulus() const override { return lame_.mu; }
  std::string name() const override { return "corotated-linear"; }

  /// The tangent mode chosen at construction.
  Tangent tangent_mode() const { return tangent_; }
  /// The Lamé parameters (μ, λ) [Pa] of the small-strain law; FemModel builds the rest stiffness of
  /// ElementFormulation::kCorotatedElement from them.
  const LameParameters& lame() const { return lame_; }

 private:
  LameParameters lame_;
  Tangent tangent_;
};

/// Compressible Neo-Hookean (Bonet & Wood 2008, eq. 6.28): W = ½μ(I₁ − 3) − μ ln J + ½λ (ln J)².
/// Requires J > 0 (the element reports inversion before calling it).
class NeoHookeanMaterial final : public Material {
 public:
  /// E [Pa] > 0, −1 < ν < 0.5; throws std::invalid_argument otherwise.
  NeoHookeanMaterial(double young, double poisson);

  void evaluate(const Eigen::Matrix3d& F, const MaterialPoint& point, bool with_tangent,
                MaterialResponse& out) const override;
  double shear_modulus() const override { return lame_.mu; }
  std::string name() const override { return "neo-hookean"; }

 private:
  LameParameters lame_;
};

/// Five-parameter Mooney-Rivlin on the deviatoric invariants Ī₁ = J^(−2/3) I₁, Ī₂ = J^(−4/3) I₂
/// (REFERENCES §1, Buchaillard et al. 2009):
///   W = C10(Ī₁−3) + C01(Ī₂−3) + C11(Ī₁−3)(Ī₂−3) + C20(Ī₁−3)² + C02(Ī₂−3)² + U(J).
/// evaluate() returns the deviatoric part only; U(J) is volumetric() and is added by the element.
class MooneyRivlinMaterial final : public Material {
 public:
  /// The five coefficients [Pa].
  struct Coefficients {
    double c10 = 0.0;
    double c01 = 0.0;
    double c11 = 0.0;
    double c20 = 0.0;
    double c02 = 0.0;
  };

  /// Throws std::invalid_argument when the small-strain shear modulus 2(C10 + C01) is not positive or
  /// the bulk modulus is negative.
  MooneyRivlinMaterial(const Coefficients& coefficients, const VolumetricLaw& volumetric);

  /// Buchaillard 2009 tongue tissue: C10 = 1037 Pa, C20 = 486 Pa, κ = `bulk_factor` · C10 (100 gives
  /// ν ≈ 0.49), quadratic volumetric law by default.
  static MooneyRivlinMaterial buchaillard_tongue(double bulk_factor = 100.0,
                                                 VolumetricLaw::Kind kind = VolumetricLaw::Kind::kQuadratic);

  void evaluate(const Eigen::Matrix3d& F, const MaterialPoint& point, bool with_tangent,
                MaterialResponse& out) const override;
  const VolumetricLaw* volumetric() const override { return &volumetric_; }
  double shear_modulus() const override { return 2.0 * (c_.c10 + c_.c01); }
  std::string name() const override { return "mooney-rivlin"; }

  /// The coefficients given at construction.
  const Coefficients& coefficients() const { return c_; }

 private:
  Coefficients c_;
  VolumetricLaw volumetric_;
};

/// A material that sums the responses of several materials (e.g. passive Mooney-Rivlin plus an
/// anisotropic fibre term). The volumetric laws of the parts must be of one kind; their bulk moduli add.
class CompositeMaterial final : public Material {
 public:
  /// Throws std::invalid_argument when `parts` is empty, holds a null pointer, or mixes volumetric
  /// laws of different kinds, or mixes materials with and without a volumetric split.
  explicit CompositeMaterial(std::vector<std::shared_ptr<const Material>> parts);

  void evaluate(const Eigen::Matrix3d& F, const MaterialPoint& point, bool with_tangent,
                MaterialResponse& out) const override;
  const VolumetricLaw* volumetric() const override { return has_volumetric_ ? &volumetric_ : nullptr; }
  double shear_modulus() const override;
  std::string name() const override;

  /// The summed materials.
  const std::vector<std::shared_ptr<const Material>>& parts() const { return parts_; }

 private:
  std::vector<std::shared_ptr<const Material>> parts_;
  bool has_volumetric_ = false;
  VolumetricLaw volumetric_;
};

}  // namespace glossa::fem

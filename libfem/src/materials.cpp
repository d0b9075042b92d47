#include "glossa/fem/materials.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace glossa::fem {
namespace {

// Column k + 3l of a 9×9 tangent is the directional derivative dP[E_kl], E_kl the unit matrix with a one
// at (k, l). The materials write dP[E_kl] from k and l directly: with E_kl = e_k e_lᵀ every product with
// E collapses to a row or a column (E_kl A = e_k A.row(l), A E_kl = A.col(k) e_lᵀ), which makes the
// tangent several times cheaper than multiplying 3×3 matrices for each of the nine directions.
template <typename Direction>
void fill_tangent(Matrix9d& tangent, Direction&& dP) {
  for (int l = 0; l < 3; ++l) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Matrix3d column = dP(k, l);
      tangent.col(k + 3 * l) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(column.data());
    }
  }
}

void check_young_poisson(double young, double poisson) {
  if (!(young > 0.0) || !std::isfinite(young)) {
    throw std::invalid_argument("material: Young's modulus must be positive and finite, got " +
                                std::to_string(young));
  }
  if (!(poisson > -1.0 && poisson < 0.5)) {
    throw std::invalid_argument("material: Poisson's ratio must lie in (-1, 0.5), got " +
                                std::to_string(poisson));
  }
}

// Rotation R and symmetric stretch S of F = R S with det R = +1, from the SVD; for det F < 0 the
// smallest singular value carries the reflection, which keeps R continuous through flat states.
void polar_decomposition(const Eigen::Matrix3d& F, Eigen::Matrix3d& R, Eigen::Matrix3d& S) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  const Eigen::Matrix3d V = svd.matrixV();
  Eigen::Vector3d sigma = svd.singularValues();
  if (U.determinant() * V.determinant() < 0.0) {
    U.col(2) *= -1.0;
    sigma(2) *= -1.0;
  }
  R = U * V.transpose();
  S = V * sigma.asDiagonal() * V.transpose();
}

Eigen::Vector3d axial(const Eigen::Matrix3d& A) { return Eigen::Vector3d(A(2, 1), A(0, 2), A(1, 0)); }

Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d W;
  W << 0.0, -w(2), w(1), w(2), 0.0, -w(0), -w(1), w(0), 0.0;
  return W;
}

}  // namespace

LameParameters LameParameters::from_young_poisson(double young, double poisson) {
  check_young_poisson(young, poisson);
  LameParameters p;
  p.mu = young / (2.0 * (1.0 + poisson));
  p.lambda = young * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson));
  return p;
}

// ---- linear ----------------------------------------------------------------------------------------

LinearMaterial::LinearMaterial(double young, double poisson)
    : young_(young), poisson_(poisson), lame_(LameParameters::from_young_poisson(young, poisson)) {}

void LinearMaterial::evaluate(const Eigen::Matrix3d& F, const MaterialPoint& point, bool with_tangent,
                              MaterialResponse& out) const {
  const double s = point.stiffening;
  const Eigen::Matrix3d eps = 0.5 * (F + F.transpose()) - Eigen::Matrix3d::Identity();
  const double tr = eps.trace();
  out.energy = s * (lame_.mu * eps.squaredNorm() + 0.5 * lame_.lambda * tr * tr);
  out.stress = s * (2.0 * lame_.mu * eps + lame_.lambda * tr * Eigen::Matrix3d::Identity());
  if (with_tangent) {
    fill_tangent(out.tangent, [&](int k, int l) -> Eigen::Matrix3d {
      // μ (E + Eᵀ) + λ tr E I
      Eigen::Matrix3d d = Eigen::Matrix3d::Zero();
      d(k, l) += lame_.mu;
      d(l, k) += lame_.mu;
      if (k == l) d.diagonal().array() += lame_.lambda;
      return s * d;
    });
  }
}

// ---- corotated linear ------------------------------------------------------------------------------

CorotatedLinearMaterial::CorotatedLinearMaterial(double young, double poisson, Tangent tangent)
    : lame_(LameParameters::from_young_poisson(young, poisson)), tangent_(tangent) {}

void CorotatedLinearMaterial::evaluate(const Eigen::Matrix3d& F, const MaterialPoint& point,
                                       bool with_tangent, MaterialResponse& out) const {
  const double s = point.stiffening;
  const double mu = lame_.mu;
  const double lambda = lame_.lambda;
  Eigen::Matrix3d R, S;
  polar_decomposition(F, R, S);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const double tr = S.trace() - 3.0;
  out.energy = s * (mu * (S - I).squaredNorm() + 0.5 * lambda * tr * tr);
  out.stress = s * (2.0 * mu * (F - R) + lambda * tr * R);
  if (!with_tangent) return;
  if (tangent_ == Tangent::kWarped) {
    fill_tangent(out.tangent, [&](int k, int l) -> Eigen::Matrix3d {
      // R (μ (RᵀE + EᵀR) + λ tr(RᵀE) I) = μ (E + R e_l R.row(k)) + λ R(k, l) R
      Eigen::Matrix3d d = mu * R.col(l) * R.row(k) + lambda * R(k, l) * R;
      d(k, l) += mu;
      return s * d;
    });
    return;
  }
  // dR = R [ω]× with (tr S · I − S) ω = axial(Rᵀ dF − dFᵀ R): differentiate F = R S, whose skew part
  // gives [ω]× S + S [ω]× = [(tr S · I − S) ω]×.
  const Eigen::Matrix3d G = (S.trace() * I - S).inverse();
  fill_tangent(out.tangent, [&](int k, int l) -> Eigen::Matrix3d {
    // RᵀE has R.row(k)ᵀ as its column l and zeros elsewhere.
    Eigen::Matrix3d RtE = Eigen::Matrix3d::Zero();
    RtE.col(l) = R.row(k).transpose();
    const Eigen::Vector3d omega = G * axial(RtE - RtE.transpose());
    const Eigen::Matrix3d dR = R * skew(omega);
    Eigen::Matrix3d d = -2.0 * mu * dR + lambda * R(k, l) * R + lambda * tr * dR;
    d(k, l) += 2.0 * mu;
    return s * d;
  });
}

// ---- Neo-Hookean -----------------------------------------------------------------------------------

NeoHookeanMaterial::NeoHookeanMaterial(double young, double poisson)
    : lame_(LameParameters::from_young_poisson(young, poisson)) {}

void NeoHookeanMaterial::evaluate(const Eigen::Matrix3d& F, const MaterialPoint& point, bool with_tangent,
                                  MaterialResponse& out) const {
  const double s = point.stiffening;
  const double mu = lame_.mu;
  const double lambda = lame_.lambda;
  const double J = F.determinant();
  const double lnJ = std::log(J);
  const Eigen::Matrix3d FinvT = F.inverse().transpose();
  out.energy = s * (0.5 * mu * (F.squaredNorm() - 3.0) - mu * lnJ + 0.5 * lambda * lnJ * lnJ);
  out.stress = s * (mu * (F - FinvT) + lambda * lnJ * FinvT);
  if (with_tangent) {
    fill_tangent(out.tangent, [&](int k, int l) -> Eigen::Matrix3d {
      // μ E + (μ − λ ln J) F⁻ᵀ Eᵀ F⁻ᵀ + λ (F⁻ᵀ : E) F⁻ᵀ, with F⁻ᵀ Eᵀ F⁻ᵀ = F⁻ᵀ.col(l) F⁻ᵀ.row(k)
      Eigen::Matrix3d d = (mu - lambda * lnJ) * FinvT.col(l) * FinvT.row(k) + lambda * FinvT(k, l) * FinvT;
      d(k, l) += mu;
      return s * d;
    });
  }
}

// ---- Mooney-Rivlin ---------------------------------------------------------------------------------

MooneyRivlinMaterial::MooneyRivlinMaterial(const Coefficients& coefficients, const VolumetricLaw& volumetric)
    : c_(coefficients), volumetric_(volumetric) {
  if (!(c_.c10 + c_.c01 > 0.0)) {
    throw std::invalid_argument(
        "MooneyRivlinMaterial: C10 + C01 must be positive (shear modulus 2(C10 + C01))");
  }
  if (!(volumetric_.bulk_modulus >= 0.0) || !std::isfinite(volumetric_.bulk_modulus)) {
    throw std::invalid_argument("MooneyRivlinMaterial: bulk modulus must be non-negative and finite");
  }
}

MooneyRivlinMaterial MooneyRivlinMaterial::buchaillard_tongue(double bulk_factor, VolumetricLaw::Kind kind) {
  Coefficients c;
  c.c10 = 1037.0;
  c.c20 = 486.0;
  return MooneyRivlinMaterial(c, VolumetricLaw{kind, bulk_factor * c.c10});
}

void MooneyRivlinMaterial::evaluate(const Eigen::Matrix3d& F, const MaterialPoint& point, bool with_tangent,
                                    MaterialResponse& out) const {
  const double s = point.stiffening;
  const double J = F.determinant();
  const Eigen::Matrix3d FinvT = F.inverse().transpose();
  const double I1 = F.squaredNorm();         // tr C
  const double g1 = 1.0 / std::cbrt(J * J);  // J^(−2/3); cbrt is several times cheaper than pow
  const double a = g1 * I1 - 3.0;            // Ī₁ − 3
  // ∂Ī₁/∂F, using ∂J/∂F = J F⁻ᵀ.
  const Eigen::Matrix3d dA = g1 * (2.0 * F - (2.0 / 3.0) * I1 * FinvT);
  const double W11 = 2.0 * c_.c20;
  if (c_.c01 == 0.0 && c_.c11 == 0.0 && c_.c02 == 0.0) {
    // No Ī₂ term (Buchaillard's tongue: C10, C20 only): Ī₂ and its derivatives are not needed.
    out.energy = s * (c_.c10 * a + c_.c20 * a * a);
    const double W1 = c_.c10 + 2.0 * c_.c20 * a;
    out.stress = (s * W1) * dA;
    if (!with_tangent) return;
    // The tangent s (W11 dA ⊗ dA + W1 ∂²Ī₁/∂F²) is a few outer products of vec F, vec F⁻ᵀ and vec dA,
    // with ∂²Ī₁/∂F_iJ∂F_kL = J^(−2/3) (2 δ_ik δ_JL − 4/3 (F_iJ F⁻ᵀ_kL + F⁻ᵀ_iJ F_kL)
    // + 4/9 I₁ F⁻ᵀ_iJ F⁻ᵀ_kL + 2/3 I₁ F⁻ᵀ_iL F⁻ᵀ_kJ): written out column by column instead of one
    // direction E_kL at a time.
    using Vector9d = Eigen::Matrix<double, 9, 1>;
    const Eigen::Map<const Vector9d> vF(F.data());
    const Eigen::Map<const Vector9d> vG(FinvT.data());
    const Eigen::Map<const Vector9d> vA(dA.data());
    const double w = s * W1 * g1;
    Matrix9d& T = out.tangent;
    // Column c = k + 3L is a combination of the three vectors (the outer products, column by column).
    for (int c = 0; c < 9; ++c) {
      T.col(c) = ((s * W11) * vA(c)) * vA + (-4.0 / 3.0 * w * vG(c)) * vF +
                 ((-4.0 / 3.0 * vF(c) + 4.0 / 9.0 * I1 * vG(c)) * w) * vG;
      T(c, c) += 2.0 * w;
    }
    // The term 2/3 I₁ F⁻ᵀ_iL F⁻ᵀ_kJ: block (J, L) is the outer product of columns L and J of F⁻ᵀ.
    const double t = 2.0 / 3.0 * w * I1;
    for (int L = 0; L < 3; ++L) {
      const Eigen::Vector3d tl = t * FinvT.col(L);
      for (int J = 0; J < 3; ++J) T.block<3, 3>(3 * J, 3 * L).noalias() += tl * FinvT.col(J).transpose();
    }
    return;
  }
  const Eigen::Matrix3d C = F.transpose() * F;
  const double I2 = 0.5 * (I1 * I1 - C.squaredNorm());
  const double g2 = g1 * g1;
  const double b = g2 * I2 - 3.0;  // Ī₂ − 3
  out.energy = s * (c_.c10 * a + c_.c01 * b + c_.c11 * a * b + c_.c20 * a * a + c_.c02 * b * b);
  const double W1 = c_.c10 + c_.c11 * b + 2.0 * c_.c20 * a;
  const double W2 = c_.c01 + c_.c11 * a + 2.0 * c_.c02 * b;
  const Eigen::Matrix3d dI2 = 2.0 * (I1 * F - F * C);
  // ∂Ī₂/∂F.
  const Eigen::Matrix3d dB = g2 * (dI2 - (4.0 / 3.0) * I2 * FinvT);
  out.stress = s * (W1 * dA + W2 * dB);
  if (!with_tangent) return;
  const double W22 = 2.0 * c_.c02;
  const double W12 = c_.c11;
  const Eigen::Matrix3d B = F * F.transpose();
  fill_tangent(out.tangent, [&](int k, int l) -> Eigen::Matrix3d {
    const double trFE = FinvT(k, l);                              // d(ln J)[E] = F⁻ᵀ : E
    const Eigen::Matrix3d dFinvT = -FinvT.col(l) * FinvT.row(k);  // d(F⁻ᵀ)[E] = −F⁻ᵀ Eᵀ F⁻ᵀ
    const double dI1 = 2.0 * F(k, l);                             // 2 F : E
    // d(∂I₂/∂F)[E] = 2 (dI₁ F + I₁ E − E C − F (EᵀF + FᵀE)), where E C puts C.row(l) in row k and
    // F (EᵀF + FᵀE) = F.col(l) F.row(k) + (F Fᵀ).col(k) e_lᵀ.
    Eigen::Matrix3d ddI2 = dI1 * F - F.col(l) * F.row(k);
    ddI2.row(k) -= C.row(l);
    ddI2.col(l) -= B.col(k);
    ddI2(k, l) += I1;
    ddI2 *= 2.0;
    Eigen::Matrix3d ddA = -(2.0 / 3.0) * trFE * dA - g1 * (2.0 / 3.0) * (dI1 * FinvT + I1 * dFinvT);
    ddA(k, l) += 2.0 * g1;
    const Eigen::Matrix3d ddB =
        -(4.0 / 3.0) * trFE * dB + g2 * (ddI2 - (4.0 / 3.0) * (dI2(k, l) * FinvT + I2 * dFinvT));
    const double da = dA(k, l);
    const double db = dB(k, l);
    const double dW1 = W11 * da + W12 * db;
    const double dW2 = W12 * da + W22 * db;
    return s * (W1 * ddA + W2 * ddB + dW1 * dA + dW2 * dB);
  });
}

// ---- composite -------------------------------------------------------------------------------------

CompositeMaterial::CompositeMaterial(std::vector<std::shared_ptr<const Material>> parts)
    : parts_(std::move(parts)) {
  if (parts_.empty()) throw std::invalid_argument("CompositeMaterial: no parts");
  int with_split = 0;
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    if (!parts_[i]) throw std::invalid_argument("CompositeMaterial: part " + std::to_string(i) + " is null");
    const VolumetricLaw* law = parts_[i]->volumetric();
    if (law == nullptr) continue;
    if (with_split > 0 && law->kind != volumetric_.kind) {
      throw std::invalid_argument("CompositeMaterial: part " + std::to_string(i) + " (" + parts_[i]->name() +
                                  ") has a volumetric law of another kind than the previous parts");
    }
    volumetric_.kind = law->kind;
    volumetric_.bulk_modulus += law->bulk_modulus;
    ++with_split;
  }
  // A part without a split carries its own volumetric stiffness; adding another volumetric law on top
  // would be integrated differently (mean dilatation) and is almost certainly a modelling mistake.
  if (with_split > 0 && with_split != static_cast<int>(parts_.size())) {
    bool any_positive = volumetric_.bulk_modulus > 0.0;
    for (const auto& p : parts_) {
      if (p->volumetric() == nullptr && any_positive && p->shear_modulus() > 0.0) {
        // Fibre terms (e.g. Blemker) have shear_modulus() == 0 and may be mixed freely.
        throw std::invalid_argument("CompositeMaterial: part '" + p->name() +
                                    "' has no deviatoric/volumetric split but others do");
      }
    }
  }
  has_volumetric_ = with_split > 0;
}

void CompositeMaterial::evaluate(const Eigen::Matrix3d& F, const MaterialPoint& point, bool with_tangent,
                                 MaterialResponse& out) const {
  MaterialResponse part;
  out.energy = 0.0;
  out.stress.setZero();
  if (with_tangent) out.tangent.setZero();
  for (const auto& p : parts_) {
    p->evaluate(F, point, with_tangent, part);
    out.energy += part.energy;
    out.stress += part.stress;
    if (with_tangent) out.tangent += part.tangent;
  }
}

double CompositeMaterial::shear_modulus() const {
  double mu = 0.0;
  for (const auto& p : parts_) mu += p->shear_modulus();
  return mu;
}

std::string CompositeMaterial::name() const {
  std::ostringstream s;
  s << "composite(";
  for (std::size_t i = 0; i < parts_.size(); ++i) s << (i ? "+" : "") << parts_[i]->name();
  s << ")";
  return s.str();
}

}  // namespace glossa::fem

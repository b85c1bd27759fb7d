// The stress of spec §8 by source, read from the state and the latest assembly.
#include "stress.hpp"

namespace lfdem::detail {

template <class T>
typename T::Type StressBySource::gu(const Eigen::VectorXd& U) const {
  typename T::Type S = T::zero();
  const bool use_YH = model_.rotlet_stress == RotletStressCoefficient::YH;
  const std::vector<int>& res_pair = assembly_.resisting_pairs();
  const std::vector<PairResistance>& coeff = assembly_.coefficients();
  for (size_t s = 0; s < res_pair.size(); ++s) {
    const Pair& p = pairs_[res_pair[s]];
    if (p.contact != kNoContact) continue;  // no stresslet at contact
    typename T::Type si, sj;
    gu_stresslets<T>(coeff[s], p.n, U.segment<6>(6 * p.i), U.segment<6>(6 * p.j), use_YH, si, sj);
    S += si + sj;
  }
  return S;
}

template <class T>
typename T::Type StressBySource::me() const {
  typename T::Type S = T::zero();
  const Mat3 Ehat = unit_shear_rate_tensor();
  const std::vector<int>& res_pair = assembly_.resisting_pairs();
  const std::vector<PairResistance>& coeff = assembly_.coefficients();
  for (size_t s = 0; s < res_pair.size(); ++s) {
    const Pair& p = pairs_[res_pair[s]];
    if (p.contact != kNoContact) continue;
    S += me_stresslet<T>(coeff[s], p.n, Ehat);
  }
  return S;
}

template <class T>
typename T::Type StressBySource::dashpot(const Eigen::VectorXd& U, double rate) const {
  typename T::Type S = T::zero();
  const std::vector<int>& res_pair = assembly_.resisting_pairs();
  const std::vector<Vec3>& x = particles_.x;
  for (size_t s = 0; s < res_pair.size(); ++s) {
    const Pair& p = pairs_[res_pair[s]];
    if (p.contact == kNoContact) continue;
    const PairBlocks b = assembly_.blocks(s, p);
    Vec3 f = -(b.ii.topRows<3>() * U.segment<6>(6 * p.i) + b.ij.topRows<3>() * U.segment<6>(6 * p.j));
    if (rate != 0) f += rate * dashpot_uinf_force(b, p, x[p.i], x[p.j], particles_.box.Lz);
    S += T::outer(p.rvec, f);
  }
  return S;
}

template <class T>
typename T::Type StressBySource::springs() const {
  typename T::Type S = T::zero();
  const ModelParams& m = model_;
  const std::vector<double>& a = particles_.a;
  for (const Pair& p : pairs_) {
    if (p.contact == kNoContact) continue;
    const double abar = 0.5 * (a[p.i] + a[p.j]);
    const Vec3 f = normal_spring_on_i(m.kn, abar, p.xi, p.n) + m.kt * abar * p.stretch;
    S += T::outer(p.rvec, f);
  }
  return S;
}

template <class T>
typename T::Type StressBySource::repulsion() const {
  typename T::Type S = T::zero();
  const ModelParams& m = model_;
  if (!(m.debye_length > 0 && m.repulsion_amplitude > 0)) return S;
  const std::vector<double>& a = particles_.a;
  for (const Pair& p : pairs_) {
    const double ai = a[p.i], aj = a[p.j];
    const Vec3 f = repulsion_on_i(m.repulsion_amplitude, m.debye_length, ai, aj, p.r - ai - aj, p.n);
    S += T::outer(p.rvec, f);
  }
  return S;
}

#define LFDEM_STRESS_SUMS(T)                                                    \
  template T::Type StressBySource::gu<T>(const Eigen::VectorXd&) const;          \
  template T::Type StressBySource::dashpot<T>(const Eigen::VectorXd&, double) const; \
  template T::Type StressBySource::springs<T>() const;                          \
  template T::Type StressBySource::repulsion<T>() const;                        \
  template T::Type StressBySource::me<T>() const;
LFDEM_STRESS_SUMS(WholeTensor)
LFDEM_STRESS_SUMS(ShearComponent)
#undef LFDEM_STRESS_SUMS

}  // namespace lfdem::detail
